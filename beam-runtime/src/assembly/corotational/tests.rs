use super::*;
use crate::numeric::{Membrane, NumericBeam, NumericConfig, NumericKernel, GEOMETRIC_ORDER_FULL};

fn kernel(order: u8, shear: bool, enabled: bool) -> NumericKernel {
    NumericBeam::kernel_of(&NumericConfig {
        elements: 4,
        shear,
        geometric_order: order,
        membrane: Membrane::Averaged,
        corotational: enabled,
        ..NumericConfig::default()
    })
    .unwrap()
}

/// `(geometric order, shear)` of the kernels checked.
const MODELS: [(u8, bool); 4] = [
    (0, true),
    (2, true),
    (2, false),
    (GEOMETRIC_ORDER_FULL, true),
];

fn energy(k: &NumericKernel, e: &[f64; 6]) -> f64 {
    k.inner().element(0).energy(&k.strain_coordinates(e))
}

/// An element of the 2.5 m mesh turned by 0.3 rad with a small deformation of its own, and
/// offset from the origin.
const STATE: [f64; 6] = [0.41, 1.7, 0.29, 0.41 - 0.1117, 1.7 + 0.7410, 0.31];

/// `e` turned rigidly by `angle` about node a and moved by `(dx, dy)`.
fn moved(e: &[f64; 6], l: f64, angle: f64, dx: f64, dy: f64) -> [f64; 6] {
    let (c, s) = (angle.cos(), angle.sin());
    let (bx, by) = (l + e[3] - e[0], e[4] - e[1]);
    let (rx, ry) = (c * bx - s * by, s * bx + c * by);
    let (ua, va) = (e[0] + dx, e[1] + dy);
    [ua, va, e[2] + angle, ua + rx - l, va + ry, e[5] + angle]
}

#[test]
fn a_rigid_motion_costs_no_strain_energy() {
    for (order, shear) in MODELS {
        let k = kernel(order, shear, true);
        let u = energy(&k, &STATE);
        assert!(u > 0.0);
        // Beyond half a turn and a whole one too: the chord's angle follows the sections'
        // rotations past the branch cut of `atan2`, where it jumped by 2 pi (a beam rolled up
        // by an end moment passes it).
        for angle in [-1.2, 0.4, 2.5, 3.0, -3.6, 6.5, -9.0] {
            let v = energy(&k, &moved(&STATE, 2.5, angle, 0.3, -0.7));
            // The turn's rounding (angles up to 9 rad against relative rotations of 0.02 rad)
            // leaves 1e-12 relative in the energy (measured at 3 rad).
            assert!(
                (u - v).abs() <= 1e-11 * u,
                "order {order}, {angle} rad: {u} {v}"
            );
        }
        // A purely rigid motion of the undeformed element.
        for angle in [0.9, 3.5, -4.0, 7.0] {
            let rigid = moved(&[0.0; 6], 2.5, angle, 0.2, 0.1);
            assert!(energy(&k, &rigid).abs() < 1e-20, "{angle} rad");
        }
        let rigid = moved(&[0.0; 6], 2.5, 0.9, 0.2, 0.1);
        // The floating-frame strains charge a turned element for it.
        let floating = kernel(order, shear, false);
        assert!(energy(&floating, &rigid) > 1.0);
    }
}

#[test]
fn force_and_stiffness_are_the_derivatives_of_the_energy() {
    for (order, shear) in MODELS {
        let k = kernel(order, shear, true);
        let mut f = [0.0; 6];
        k.elastic_force(1, &STATE, &mut f);
        let mut ks = [[0.0; 6]; 6];
        assert!(k.elastic_stiffness(1, &STATE, &mut ks));
        let scale = f.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let kscale = ks.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
        for j in 0..6 {
            // Central differences, truncation O(h^2) of the third derivative: with
            // h = 1e-5 about 1e-10 of the force scale, rounding about 1e-16 U / h.
            let h = 1e-5;
            let at = |s: f64| {
                let mut y = STATE;
                y[j] += s * h;
                y
            };
            let fd = (energy(&k, &at(1.0)) - energy(&k, &at(-1.0))) / (2.0 * h);
            assert!(
                (f[j] - fd).abs() <= 1e-7 * scale,
                "order {order} f[{j}] {} {fd}",
                f[j]
            );
            let (mut fp, mut fm) = ([0.0; 6], [0.0; 6]);
            k.elastic_force(1, &at(1.0), &mut fp);
            k.elastic_force(1, &at(-1.0), &mut fm);
            for i in 0..6 {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (ks[i][j] - fd).abs() <= 1e-7 * kscale,
                    "order {order} K[{i}][{j}] {} {fd}",
                    ks[i][j]
                );
            }
        }
    }
}

#[test]
fn disabled_is_the_kernel_itself() {
    let k = kernel(2, true, false);
    let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
    k.force(2, &STATE, &[0.1; 6], 3.0, 0.2, &mut a);
    k.inner().force(2, &STATE, &[0.1; 6], 3.0, 0.2, &mut b);
    assert_eq!(a, b);
}

#[test]
fn small_rotations_agree_with_the_floating_frame() {
    // The chord frame removes what the floating frame's linearised rotation leaves, terms of
    // order (rotation)^2 relative to the force: with the state scaled by 1e-4 the chord turns by
    // 3e-5 rad, so the two agree to about 1e-9 (8.7e-10 measured); the bound allows ten times.
    let small: [f64; 6] = STATE.map(|x| 1e-4 * x);
    let (cr, fl) = (kernel(2, true, true), kernel(2, true, false));
    let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
    cr.elastic_force(1, &small, &mut a);
    fl.elastic_force(1, &small, &mut b);
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = (0..6).fold(0.0f64, |m, i| m.max((a[i] - b[i]).abs() / scale));
    println!("chord against floating frame at rotations of 1e-4: {worst:.1e}");
    assert!(worst <= 1e-8, "{a:?} {b:?}");
}

#[test]
fn chord_derivatives_match_differences() {
    let l = 2.5;
    let r_of = |r: [f64; 4]| Chord::of(&state_of(&r, l), l);
    let r = [0.013, 0.31, 0.02, -0.015];
    let c = r_of(r);
    let t = c.jacobian();
    let (stretch, angle) = c.curvatures();
    let h = 1e-6;
    for k in 0..4 {
        let (mut rp, mut rm) = (r, r);
        rp[k] += h;
        rm[k] -= h;
        let (cp, cm) = (r_of(rp), r_of(rm));
        for m in 0..4 {
            let fd = (cp.local[m] - cm.local[m]) / (2.0 * h);
            assert!((t[m][k] - fd).abs() < 1e-8, "T[{m}][{k}] {} {fd}", t[m][k]);
        }
        if k < 2 {
            let tp = cp.jacobian();
            let tm = cm.jacobian();
            for a in 0..2 {
                let fd_s = (tp[0][a] - tm[0][a]) / (2.0 * h);
                // local[2] = psi_a - phi, so its r-derivative carries -dphi/dr.
                let fd_a = -(tp[2][a] - tm[2][a]) / (2.0 * h);
                assert!((stretch[a][k] - fd_s).abs() < 1e-7, "stretch {a}{k}");
                assert!((angle[a][k] - fd_a).abs() < 1e-7, "angle {a}{k}");
            }
        }
    }
}

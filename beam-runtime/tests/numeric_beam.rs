//! Checks of the numeric formalism against closed forms and theory (FORMULATION.md §2-5).

use approx::assert_relative_eq;
use beam_runtime::numeric::modal::{bending_and_axial, modes};
use beam_runtime::numeric::{Element, Membrane, NumericBeam, NumericConfig, Terms};
use beam_runtime::rotation::constant;
use beam_runtime::{BeamParams, Error};
use nalgebra::{DMatrix, DVector};

fn beam(elements: usize, shear: bool, order: u8) -> NumericBeam {
    beam_with(elements, shear, order, Membrane::Paper)
}

fn beam_with(elements: usize, shear: bool, order: u8, membrane: Membrane) -> NumericBeam {
    NumericBeam::new(NumericConfig {
        elements,
        shear,
        geometric_order: order,
        membrane,
        ..NumericConfig::default()
    })
    .unwrap()
}

fn element_matrices(p: &BeamParams, l: f64, shear: bool) -> ([[f64; 6]; 6], [[f64; 6]; 6]) {
    let el = Element::new(
        p,
        l,
        Terms {
            shear,
            order: 0,
            membrane: Membrane::Paper,
            shear_geometric: true,
        },
    );
    let (mut k, mut m) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
    el.add_tangent(&[0.0; 6], &mut k);
    el.add_mass(&mut m);
    (k, m)
}

/// Bending DOFs (v_a, psi_a, v_b, psi_b) and axial DOFs (u_a, u_b) of the element vector.
const BEND: [usize; 4] = [1, 2, 4, 5];
const AXIAL: [usize; 2] = [0, 3];

#[test]
fn euler_bernoulli_element_matrices_are_textbook() {
    let p = BeamParams::default();
    let l = 2.5;
    let (k, m) = element_matrices(&p, l, false);
    let ei = p.youngs_modulus * p.second_moment;
    let ea = p.youngs_modulus * p.area;
    let rho_a = p.mass_per_length;
    let rho_i = rho_a * p.second_moment / p.area;
    let kb = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
    ];
    let mb = [
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
    ];
    let mr = [
        [36.0, 3.0 * l, -36.0, 3.0 * l],
        [3.0 * l, 4.0 * l * l, -3.0 * l, -l * l],
        [-36.0, -3.0 * l, 36.0, -3.0 * l],
        [3.0 * l, -l * l, -3.0 * l, 4.0 * l * l],
    ];
    for (i, &gi) in BEND.iter().enumerate() {
        for (j, &gj) in BEND.iter().enumerate() {
            let k_ref = ei / l.powi(3) * kb[i][j];
            assert_relative_eq!(k[gi][gj], k_ref, epsilon = 1e-9 * ei, max_relative = 1e-12);
            let m_ref = rho_a * l / 420.0 * mb[i][j] + rho_i / (30.0 * l) * mr[i][j];
            assert_relative_eq!(m[gi][gj], m_ref, epsilon = 1e-15, max_relative = 1e-12);
        }
        for &ga in &AXIAL {
            assert_eq!(k[gi][ga], 0.0);
            assert!(m[gi][ga].abs() < 1e-16);
        }
    }
    let ka = [[1.0, -1.0], [-1.0, 1.0]];
    let ma = [[2.0, 1.0], [1.0, 2.0]];
    for (i, &gi) in AXIAL.iter().enumerate() {
        for (j, &gj) in AXIAL.iter().enumerate() {
            assert_relative_eq!(k[gi][gj], ea / l * ka[i][j], max_relative = 1e-12);
            assert_relative_eq!(m[gi][gj], rho_a * l / 6.0 * ma[i][j], max_relative = 1e-12);
        }
    }
}

#[test]
fn timoshenko_element_stiffness_is_closed_form() {
    // A stubby element so that phi is of order one.
    let p = BeamParams::default();
    let l = 0.05;
    let phi = p.phi(l);
    assert!(phi > 0.5, "phi = {phi}");
    let (k, _) = element_matrices(&p, l, true);
    let c = p.youngs_modulus * p.second_moment / ((1.0 + phi) * l.powi(3));
    let kb = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, (4.0 + phi) * l * l, -6.0 * l, (2.0 - phi) * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, (2.0 - phi) * l * l, -6.0 * l, (4.0 + phi) * l * l],
    ];
    for (i, &gi) in BEND.iter().enumerate() {
        for (j, &gj) in BEND.iter().enumerate() {
            assert_relative_eq!(
                k[gi][gj],
                c * kb[i][j],
                epsilon = 1e-9 * c,
                max_relative = 1e-11
            );
        }
    }
}

/// Linear static tip load: Timoshenko elements reproduce `P L^3 / (3 EI) + P L / (kappa G A)`
/// exactly at the nodes, Euler-Bernoulli elements `P L^3 / (3 EI)`.
#[test]
fn static_tip_load() {
    for (shear, length) in [(false, 10.0), (true, 10.0), (true, 0.5)] {
        let b = NumericBeam::new(NumericConfig {
            elements: 4,
            shear,
            geometric_order: 0,
            params: BeamParams {
                length,
                ..BeamParams::default()
            },
            ..NumericConfig::default()
        })
        .unwrap();
        let p = b.config().params;
        let n = 12;
        let k = b.tangent_stiffness(&[0.0; 12]);
        let mut f = DVector::zeros(n);
        let load = 3.0;
        f[n - 2] = load;
        let q = k.lu().solve(&f).unwrap();
        let ei = p.youngs_modulus * p.second_moment;
        let mut expected = load * length.powi(3) / (3.0 * ei);
        if shear {
            expected += load * length / (p.kappa_g() * p.area);
        }
        assert_relative_eq!(q[n - 2], expected, max_relative = 1e-10);
    }
}

fn pseudo_random_state(n: usize, seed: u64, scale: f64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            scale * (((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5)
        })
        .collect()
}

/// The rounding error of a central difference with step `h` of a quantity whose terms are of
/// size `size`: `eps size / h`, times 64 for the sums over elements and Gauss points.
fn difference_rounding(size: f64, h: f64) -> f64 {
    64.0 * f64::EPSILON * size / h
}

/// The internal force is the gradient of the assembled strain energy, and the tangent stiffness
/// its Jacobian, entry by entry to the central differences' error: their truncation, `O(h^2)`
/// times third derivatives of polynomials of low degree, is below `1e-9` of an entry, so the
/// bound is the differences' rounding (`difference_rounding`) plus `1e-9` of the entry. A
/// common floor of a fraction of the largest entry instead (the axial ones, some 1e6 N at
/// these states) checked the bending rows, some 1e3 N, only to 2e-3 of their size.
#[test]
fn internal_force_is_energy_gradient() {
    let variants = [
        (0, Membrane::Paper),
        (1, Membrane::Paper),
        (2, Membrane::Paper),
        (2, Membrane::Averaged),
    ];
    for shear in [false, true] {
        for (order, membrane) in variants {
            let b = beam_with(3, shear, order, membrane);
            let n = 9;
            // Displacements large enough for the nonlinear terms to matter (slopes ~ 0.1).
            let q = pseudo_random_state(n, 7 + order as u64, 0.4);
            let mut f = vec![0.0; n];
            b.internal_force(&q, &mut f);
            let kt = b.tangent_stiffness(&q);
            let fnorm = f.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let energy = b.strain_energy(&q).abs();
            let h = 1e-6;
            for j in 0..n {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += h;
                qm[j] -= h;
                let grad = (b.strain_energy(&qp) - b.strain_energy(&qm)) / (2.0 * h);
                let bound = difference_rounding(energy, h) + 1e-9 * f[j].abs();
                assert!(
                    (f[j] - grad).abs() <= bound,
                    "order {order}, shear {shear}: f[{j}] = {} against {grad} (bound {bound:e})",
                    f[j]
                );
                let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
                b.internal_force(&qp, &mut fp);
                b.internal_force(&qm, &mut fm);
                for i in 0..n {
                    let d = (fp[i] - fm[i]) / (2.0 * h);
                    let bound = difference_rounding(fnorm, h) + 1e-9 * kt[(i, j)].abs();
                    assert!(
                        (kt[(i, j)] - d).abs() <= bound,
                        "order {order}, shear {shear}: K[{i}, {j}] = {} against {d} (bound \
                         {bound:e})",
                        kt[(i, j)]
                    );
                }
            }
            // The nonlinear terms are present exactly when the model keeps them.
            let lin = beam(3, shear, 0);
            let mut fl = vec![0.0; n];
            lin.internal_force(&q, &mut fl);
            let diff = f
                .iter()
                .zip(&fl)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if order == 0 {
                assert_eq!(diff, 0.0);
            } else {
                assert!(diff > 1e-3 * fnorm, "order {order}: nonlinear part {diff}");
            }
        }
    }
}

fn cantilever_bending(elements: usize, shear: bool, omega: f64) -> (Vec<f64>, f64) {
    cantilever_bending_with(BeamParams::default(), elements, shear, omega)
}

fn cantilever_bending_with(
    params: BeamParams,
    elements: usize,
    shear: bool,
    omega: f64,
) -> (Vec<f64>, f64) {
    let b = NumericBeam::new(NumericConfig {
        elements,
        shear,
        geometric_order: 2,
        rotation: constant(omega),
        params,
        ..NumericConfig::default()
    })
    .unwrap();
    let m = modes(&b, omega).unwrap();
    let (bend, axial) = bending_and_axial(&m, 3);
    (bend, axial.unwrap())
}

/// Euler-Bernoulli cantilever: w_k = (beta_k L)^2 sqrt(EI / (rho A L^4)), and the axial
/// w_1 = pi/2 sqrt(EA / (rho A L^2)); the error falls as elements are added.
///
/// The section is made 100 times more slender than Table I's so that rotary inertia (which
/// Euler-Bernoulli theory leaves out, about 1e-5 relative for Table I's first mode) stays below
/// the discretization error being measured.
#[test]
fn cantilever_frequencies_converge_to_theory() {
    let p = BeamParams {
        second_moment: 2e-9,
        youngs_modulus: 7e12,
        ..BeamParams::default()
    };
    let base = (p.youngs_modulus * p.second_moment / (p.mass_per_length * p.length.powi(4))).sqrt();
    let exact: Vec<f64> = [1.875_104_07, 4.694_091_13, 7.854_757_44]
        .iter()
        .map(|b: &f64| b * b * base)
        .collect();
    let axial_exact = std::f64::consts::FRAC_PI_2
        * (p.youngs_modulus * p.area / (p.mass_per_length * p.length.powi(2))).sqrt();
    assert_relative_eq!(exact[0], 3.7977, max_relative = 1e-4);
    assert_relative_eq!(axial_exact, 7591.0, max_relative = 1e-3);
    let mut last = [f64::INFINITY; 3];
    for elements in [2, 4, 8, 16] {
        let (bend, axial) = cantilever_bending_with(p, elements, false, 0.0);
        for k in 0..3 {
            let err = (bend[k] - exact[k]).abs() / exact[k];
            assert!(
                err < last[k],
                "mode {k}: error {err} at {elements} elements"
            );
            last[k] = err;
        }
        // Linear axial elements converge from above with error ~ (pi/2)^2 / (24 n_e^2).
        let ax_err = (axial - axial_exact) / axial_exact;
        assert!(
            ax_err > 0.0 && ax_err < 0.11 / (elements * elements) as f64,
            "{ax_err}"
        );
    }
    for err in last {
        assert!(err < 1e-4, "{err}");
    }
    // Table I's beam: w_1 = 3.80 rad/s, axial 759 rad/s.
    let (bend, axial) = cantilever_bending(16, false, 0.0);
    assert_relative_eq!(bend[0], 3.7977, max_relative = 1e-4);
    assert_relative_eq!(axial, 759.1, max_relative = 2e-3);
}

/// Southwell: w^2 = w_0^2 + (K_1 - 1) Omega^2 for in-plane bending of the stiffened model;
/// K_1 = 1.193 at low speed; at Omega = 6 rad/s the exact centrifugal tension gives
/// w_1 = 4.513 rad/s; model 1 has w^2 = w_0^2 - Omega^2.
#[test]
fn southwell_coefficients() {
    let (w0, _) = cantilever_bending(16, false, 0.0);
    let omega = 0.05;
    let (w, _) = cantilever_bending(16, false, omega);
    let k1 = (w[0] * w[0] - w0[0] * w0[0]) / (omega * omega) + 1.0;
    assert_relative_eq!(k1, 1.193, max_relative = 2e-3);
    let (w6, _) = cantilever_bending(16, false, 6.0);
    assert_relative_eq!(w6[0], 4.513, max_relative = 2e-3);
    assert_relative_eq!(w6[1], 27.63, max_relative = 2e-3);

    let linear = NumericBeam::new(NumericConfig {
        elements: 16,
        shear: false,
        geometric_order: 0,
        rotation: constant(6.0),
        ..NumericConfig::default()
    })
    .unwrap();
    let (bend, _) = bending_and_axial(&modes(&linear, 6.0).unwrap(), 1);
    let expected = w0[0] * w0[0] - 36.0;
    assert!(expected < 0.0);
    assert_relative_eq!(
        bend[0].signum() * bend[0] * bend[0],
        expected,
        max_relative = 1e-6
    );
}

#[test]
fn invalid_configurations_are_typed_errors() {
    let bad = |c: NumericConfig, name: &str| match NumericBeam::new(c) {
        Err(Error::InvalidParameter { field, .. }) => assert_eq!(field, name),
        other => panic!("{name}: {other:?}"),
    };
    bad(
        NumericConfig {
            elements: 0,
            ..Default::default()
        },
        "elements",
    );
    bad(
        NumericConfig {
            // 0, 1, 2 and 3 (model 4) are the orders.
            geometric_order: 4,
            ..Default::default()
        },
        "geometric_order",
    );
    bad(
        NumericConfig {
            params: BeamParams {
                second_moment: -2e-7,
                ..Default::default()
            },
            ..Default::default()
        },
        "second_moment",
    );
    bad(
        NumericConfig {
            rotation: beam_runtime::rotation::spin_up(6.0, -1.0),
            ..Default::default()
        },
        "ts",
    );
}

/// 256 elements build and evaluate without touching the stack for large arrays.
#[test]
fn large_mesh_evaluates() {
    use beam_runtime::OdeSystem;
    let mut b = beam(256, true, 2);
    let y = pseudo_random_state(2 * 768, 3, 1e-3);
    let mut f = vec![0.0; 2 * 768];
    b.rhs(1.0, &y, &mut f);
    assert!(f.iter().all(|v| v.is_finite()));
    let mut m = DMatrix::zeros(1536, 1536);
    b.mass(0.0, &y, &mut m);
    assert!(m.clone().cholesky().is_some());
}

/// The averaged membrane strain changes only model 3's quartic term, lowers the energy
/// (Cauchy-Schwarz: (mean d^2)^2 <= mean d^4), and coincides with the paper's form when the
/// slope is constant along each element.
#[test]
fn averaged_membrane_is_consistent() {
    for shear in [false, true] {
        let paper = beam_with(2, shear, 2, Membrane::Paper);
        let averaged = beam_with(2, shear, 2, Membrane::Averaged);
        let q = pseudo_random_state(6, 11, 0.5);
        assert!(averaged.strain_energy(&q) < paper.strain_energy(&q));
        for order in [0, 1] {
            let (a, b) = (
                beam_with(2, shear, order, Membrane::Paper),
                beam_with(2, shear, order, Membrane::Averaged),
            );
            assert_eq!(a.strain_energy(&q), b.strain_energy(&q));
        }
    }
    // A constant slope s along an element (u_y = s x, psi = s, u_x = 0; exact for the
    // Euler-Bernoulli interpolation): d = s everywhere and both forms agree.
    let p = BeamParams::default();
    let (l, slope) = (2.5, 0.05);
    let make = |membrane| {
        Element::new(
            &p,
            l,
            Terms {
                shear: false,
                order: 2,
                membrane,
                shear_geometric: true,
            },
        )
    };
    let e = [0.0, 0.0, slope, 0.0, slope * l, slope];
    let (a, b) = (
        make(Membrane::Paper).energy(&e),
        make(Membrane::Averaged).energy(&e),
    );
    assert!(a > 0.0);
    assert_relative_eq!(a, b, max_relative = 1e-12);
}

/// Leaving out the shear geometric term changes only Timoshenko models 2 and 3, and the force
/// stays the gradient of the (reduced) energy.
#[test]
fn shear_geometric_term_can_be_left_out() {
    let make = |shear, order, shear_geometric| {
        NumericBeam::new(NumericConfig {
            elements: 3,
            shear,
            geometric_order: order,
            shear_geometric,
            ..NumericConfig::default()
        })
        .unwrap()
    };
    let q = pseudo_random_state(9, 5, 0.4);
    for order in 0..=2 {
        let (with, without) = (make(true, order, true), make(true, order, false));
        let (ew, eo) = (with.strain_energy(&q), without.strain_energy(&q));
        if order == 0 {
            assert_eq!(ew, eo);
        } else {
            assert!((ew - eo).abs() > 1e-6 * ew.abs(), "order {order}");
        }
        let eb = (make(false, order, true), make(false, order, false));
        assert_eq!(eb.0.strain_energy(&q), eb.1.strain_energy(&q));
        let mut f = vec![0.0; 9];
        without.internal_force(&q, &mut f);
        let (energy, h) = (without.strain_energy(&q).abs(), 1e-6);
        for j in 0..9 {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[j] += h;
            qm[j] -= h;
            let grad = (without.strain_energy(&qp) - without.strain_energy(&qm)) / (2.0 * h);
            let bound = difference_rounding(energy, h) + 1e-9 * f[j].abs();
            assert!(
                (f[j] - grad).abs() <= bound,
                "order {order}: f[{j}] = {} against {grad} (bound {bound:e})",
                f[j]
            );
        }
    }
}

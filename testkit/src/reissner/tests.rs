//! Checks of the Reissner reference against closed forms, an independently integrated elastica,
//! an inertial-frame integration of the same chain, and its own energy.

use super::*;
use beam_runtime::rotation::{constant, custom};
use beam_runtime::Kinematics;

fn beam(params: BeamParams, segments: usize) -> ReissnerBeam {
    ReissnerBeam::new(params, constant(0.0), segments).unwrap()
}

/// Tip deflection of a cantilever under a small transverse tip force `p`, from the static
/// solver (one increment: the response is linear to about `(u_y / L)^2`).
fn small_tip_deflection(params: BeamParams, law: MaterialLaw, segments: usize, p: f64) -> f64 {
    let options = StaticOptions {
        load_steps: 1,
        ..StaticOptions::default()
    };
    beam(params, segments)
        .with_law(law)
        .solve_static(0.0, TipLoad::force(0.0, p), &options)
        .unwrap()
        .tip
        .1
}

const LAWS: [MaterialLaw; 2] = [MaterialLaw::Stretch, MaterialLaw::GreenLagrange];

/// A strongly deformed, moving state of `sys`: strains of a few per cent, rotations up to a
/// radian.
fn wobbled_state(sys: &ReissnerBeam) -> Vec<f64> {
    let n = sys.coordinates();
    let mut y = BeamModel::initial_state(sys);
    for (k, yk) in y.iter_mut().enumerate() {
        let wobble = ((k * 7 + 3) as f64).sin();
        *yk += if k < n {
            if k % 3 == 2 {
                0.8 * wobble
            } else {
                0.02 * wobble
            }
        } else {
            5.0 * wobble
        };
    }
    y
}

#[test]
fn jacobian_matches_central_differences() {
    for law in LAWS {
        jacobian_matches_central_differences_with(law);
    }
}

fn jacobian_matches_central_differences_with(law: MaterialLaw) {
    let params = BeamParams {
        hub_radius: 0.5,
        ..stubby_params()
    };
    let rotation = custom(|_| Kinematics {
        theta: 0.3,
        omega: 40.0,
        alpha: 900.0,
    });
    let mut sys = ReissnerBeam::new(params, rotation, 5)
        .unwrap()
        .with_tip_load(TipLoad {
            fx: 1e5,
            fy: -3e5,
            moment: 2e4,
        })
        .with_law(law);
    let y = wobbled_state(&sys);
    let size = sys.size();
    let mut jac = DMatrix::zeros(size, size);
    sys.jacobian(0.1, &y, &mut jac);
    let (mut fp, mut fm) = (vec![0.0; size], vec![0.0; size]);
    let mut worst: f64 = 0.0;
    for c in 0..size {
        let d = 1e-6 * y[c].abs().max(1.0);
        let mut yp = y.clone();
        yp[c] += d;
        sys.rhs(0.1, &yp, &mut fp);
        yp[c] -= 2.0 * d;
        sys.rhs(0.1, &yp, &mut fm);
        for r in 0..size {
            let fd = (fp[r] - fm[r]) / (2.0 * d);
            let scale = jac.row(r).amax().max(1.0);
            worst = worst.max((fd - jac[(r, c)]).abs() / scale);
            if !sys.pattern.contains(&(r, c)) {
                assert!(
                    jac[(r, c)] == 0.0 && fd.abs() <= 1e-9 * scale,
                    "({r}, {c}) off pattern"
                );
            }
        }
    }
    // Central differences of step 1e-6 agree to 4e-11 of each row's largest entry, for both
    // laws (measured); a wrong term would show at order one.
    assert!(
        worst < 1e-9,
        "{law:?}: worst relative Jacobian error {worst:e}"
    );
}

#[test]
fn strain_energy_gradient_is_the_derivative_of_the_energy() {
    for law in LAWS {
        let sys = ReissnerBeam::new(stubby_params(), constant(0.0), 5)
            .unwrap()
            .with_law(law);
        let n = sys.coordinates();
        let q = wobbled_state(&sys)[..n].to_vec();
        let mut g = vec![0.0; n];
        sys.strain_energy_gradient(&q, &mut g);
        let scale = g.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut worst: f64 = 0.0;
        for k in 0..n {
            let d = 1e-6 * q[k].abs().max(0.1);
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += d;
            qm[k] -= d;
            let fd = (sys.strain_energy(&qp) - sys.strain_energy(&qm)) / (2.0 * d);
            worst = worst.max((fd - g[k]).abs() / scale);
        }
        // Central differences of the energy, O(d^2) truncation and rounding of U / d:
        // measured 7.5e-11 (stretch) and 1.0e-10 (Green-Lagrange) of the largest component.
        assert!(worst < 1e-8, "{law:?}: {worst:e}");
    }
}

#[test]
fn green_lagrange_energy_is_never_negative() {
    // The section integral of squares: the density at any strains is >= 0 (J_4 >= I^2 / A,
    // the default J_4 = 9 I^2 / (5 A) of a rectangle). It vanishes at rest and, as for any
    // St Venant-Kirchhoff material, at the reflected section a_1 = -1 (F^T F = 1); on this
    // grid, which misses both, the lowest is 2.5e6 J/m against EA / 8 = 1.75e8 J/m.
    let params = stubby_params();
    let sys = ReissnerBeam::new(params, constant(0.0), 1)
        .unwrap()
        .with_law(MaterialLaw::GreenLagrange);
    let mut lowest = f64::INFINITY;
    for i in 0..40 {
        for j in 0..40 {
            for k in 0..40 {
                let a1 = -1.5 + 3.0 * i as f64 / 39.0;
                let a2 = -1.5 + 3.0 * j as f64 / 39.0;
                // Curvatures up to 30 / L: the section depth times it reaches 6.
                let kappa = (-30.0 + 60.0 * k as f64 / 39.0) / params.length;
                lowest = lowest.min(sys.section.density(a1, a2, kappa).w);
            }
        }
    }
    assert!(lowest >= 0.0, "{lowest:e}");
    assert_eq!(sys.section.density(1.0, 0.0, 0.0).w, 0.0);
    assert_eq!(sys.section.density(-1.0, 0.0, 0.0).w, 0.0);
}

#[test]
fn green_lagrange_bar_under_an_end_load() {
    // A St Venant-Kirchhoff bar stretched to lambda carries N = EA lambda (lambda^2 - 1) / 2,
    // the same in every segment, so the chain is exact at any N: stretched by 5 % (where the
    // stretch law would give 5.4 %) and compressed by 10 %.
    let params = stubby_params();
    let ea = params.youngs_modulus * params.area;
    for lambda in [1.05, 0.9] {
        let load = ea * lambda * (lambda * lambda - 1.0) / 2.0;
        for (law, stretch) in [
            (MaterialLaw::GreenLagrange, lambda - 1.0),
            (MaterialLaw::Stretch, load / ea),
        ] {
            let s = beam(params, 8)
                .with_law(law)
                .solve_static(0.0, TipLoad::force(load, 0.0), &StaticOptions::default())
                .unwrap();
            assert!(
                (s.tip.0 - stretch * params.length).abs() < 1e-12,
                "{law:?} lambda {lambda}: {:?}",
                s.tip
            );
            assert!(s.tip.1 == 0.0 && s.tip_rotation == 0.0);
        }
    }
}

#[test]
fn green_lagrange_tip_moment_bends_and_shortens() {
    // Uniform curvature kappa with kappa L = pi under a tip moment. In a St Venant-Kirchhoff
    // rod the axis then shortens: N = dw/da_1 = a_1 (EA e + 3/2 EI kappa^2) = 0 needs
    // e = -3/2 I kappa^2 / A, lambda^2 = 1 - 3 I kappa^2 / A (5.1 % shorter for the stubby
    // section), and the moment is M = EI kappa (lambda^2 + e) + E J_4 kappa^3 / 2. Every
    // segment has the same strains, so the chain holds them exactly.
    let params = stubby_params();
    let (e, a, i) = (params.youngs_modulus, params.area, params.second_moment);
    let kappa = std::f64::consts::PI / params.length;
    let lambda2 = 1.0 - 3.0 * i * kappa * kappa / a;
    let axial = -1.5 * i * kappa * kappa / a;
    let moment = e * i * kappa * (lambda2 + axial)
        + 0.5 * e * params.fourth_moment_or_default() * kappa.powi(3);
    let b = beam(params, 16).with_law(MaterialLaw::GreenLagrange);
    let s = under_tip_moment(&b, moment);
    assert!((s.tip_rotation - std::f64::consts::PI).abs() < 1e-10);
    let lambda = lambda2.sqrt();
    assert!(lambda < 0.95);
    for strain in b.segment_strains(&s.q) {
        assert!((strain.axial - (lambda - 1.0)).abs() < 1e-12, "{strain:?}");
        assert!(strain.shear.abs() < 1e-12);
        assert!((strain.curvature - kappa).abs() < 1e-10 * kappa);
    }
}

#[test]
fn small_deflection_matches_timoshenko_with_its_shear_term() {
    for (name, params) in [
        ("benchmark", BeamParams::default()),
        ("stubby", stubby_params()),
    ] {
        let l = params.length;
        let ei = params.youngs_modulus * params.second_moment;
        let kga = params.kappa_g() * params.area;
        // P L^2 / EI = 1e-6: the geometric nonlinearity is a relative 1e-13.
        let p = 1e-6 * ei / (l * l);
        let bending = p * l.powi(3) / (3.0 * ei);
        let shear = p * l / kga;
        let exact = bending + shear;
        let mut errors = Vec::new();
        for n in [8, 16, 32, 64] {
            let deflection = small_tip_deflection(params, MaterialLaw::Stretch, n, p);
            // The St Venant-Kirchhoff law is the same to first order in the strains
            // (measured: equal to 3.4e-15 relative).
            let svk = small_tip_deflection(params, MaterialLaw::GreenLagrange, n, p);
            assert!(
                (svk / deflection - 1.0).abs() < 1e-11,
                "{name} N = {n}: {svk:e} against {deflection:e}"
            );
            let err = deflection - exact;
            // The one-point segment is as stiff as a Timoshenko element whose shear
            // flexibility is short by h^2 / (12 EI), which gives the error
            // -P L^3 / (12 EI N^2) = -(1 / 4 N^2) of the bending part exactly: measured
            // relative errors 3.91e-3, 9.77e-4, 2.44e-4, 6.10e-5 (benchmark) and 3.79e-3,
            // 9.47e-4, 2.37e-4, 5.92e-5 (stubby) at N = 8, 16, 32, 64, matching the formula
            // to 2e-9 of the error itself (rounding).
            let predicted = -p * l.powi(3) / (12.0 * ei * (n * n) as f64);
            assert!(
                (err / predicted - 1.0).abs() < 1e-8,
                "{name} N = {n}: error {err:e}, predicted {predicted:e}"
            );
            errors.push(err);
        }
        // Order 2 (measured 2.000000000).
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!((order - 2.0).abs() < 1e-8, "{name}: order {order}");
        }
        // So the shear term P L / (kappa_s G A), 3.12 % of the bending deflection of the
        // stubby beam, is reproduced in full: at 64 segments the whole error is 1.96e-3 of it.
        if name == "stubby" {
            assert!(shear / bending > 0.03, "shear share {}", shear / bending);
            assert!(errors[3].abs() < 2e-3 * shear);
        }
    }
}

/// The inextensible, shear-rigid elastica under a transverse tip force `P`, with
/// `load = P L^2 / EI`: `theta'' = -load cos(theta)` on `s` in `[0, 1]`, `theta(0) = 0`,
/// `theta'(1) = 0`, shot on `theta'(0)` by bisection with classical RK4 over `steps` steps.
/// Returns the tip's horizontal shortening and vertical deflection over `L`.
fn elastica_tip(load: f64, steps: usize) -> (f64, f64) {
    let field = |z: [f64; 4]| [z[1], -load * z[0].cos(), z[0].cos(), z[0].sin()];
    let shoot = |k0: f64| {
        let h = 1.0 / steps as f64;
        let mut z = [0.0, k0, 0.0, 0.0];
        let add = |z: [f64; 4], k: [f64; 4], f: f64| std::array::from_fn(|i| z[i] + f * k[i]);
        for _ in 0..steps {
            let k1 = field(z);
            let k2 = field(add(z, k1, 0.5 * h));
            let k3 = field(add(z, k2, 0.5 * h));
            let k4 = field(add(z, k3, h));
            z = std::array::from_fn(|i| {
                z[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        z
    };
    // theta'(1) < 0 for theta'(0) = 0 and > 0 for theta'(0) = load (the root moment P L is an
    // upper bound), and increases with theta'(0) in between.
    let (mut lo, mut hi) = (0.0, load);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if shoot(mid)[1] < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-15 * load {
            break;
        }
    }
    let z = shoot(0.5 * (lo + hi));
    (1.0 - z[2], z[3])
}

#[test]
fn shear_rigid_limit_matches_the_elastica() {
    // Bisshopp & Drucker (1945), Q. Appl. Math. 3, 272-275, in the five-digit form of
    // Mattiasson (1981), IJNME 17, 145-153: P L^2 / EI, horizontal, vertical tip deflection / L.
    let table = [
        (1.0, 0.05643, 0.30172),
        (2.0, 0.16064, 0.49346),
        (5.0, 0.38763, 0.71379),
        (10.0, 0.55500, 0.81061),
    ];
    // EI = 1, L = 1, EA = kappa_s G A = 1e7: stretch and shear change the tip by about 1e-6.
    let params = BeamParams {
        length: 1.0,
        youngs_modulus: 1.0,
        second_moment: 1.0,
        area: 1e7,
        shear_modulus: Some(1.2),
        ..BeamParams::default()
    };
    let options = StaticOptions {
        load_steps: 20,
        ..StaticOptions::default()
    };
    for (load, u_table, v_table) in table {
        // The shooting reference, converged in its step count to 1e-12; it reproduces the
        // table to its last digit (measured differences at most 4.4e-6).
        let (u, v) = elastica_tip(load, 4000);
        let (u2, v2) = elastica_tip(load, 2000);
        assert!((u - u2).abs() < 1e-12 && (v - v2).abs() < 1e-12);
        assert!((u - u_table).abs() <= 5e-6 && (v - v_table).abs() <= 5e-6);
        let tips: Vec<(f64, f64)> = [16, 32, 64]
            .iter()
            .map(|&n| {
                let s = beam(params, n)
                    .solve_static(0.0, TipLoad::force(0.0, load), &options)
                    .unwrap();
                (-s.tip.0, s.tip.1)
            })
            .collect();
        // Second order in h: measured orders from 16, 32, 64 segments 1.9996 / 2.0001 (load 1)
        // down to 1.9945 / 1.9834 (load 10), for the horizontal / vertical component.
        let order_u = observed_order(tips[0].0, tips[1].0, tips[2].0);
        let order_v = observed_order(tips[0].1, tips[1].1, tips[2].1);
        assert!((order_u - 2.0).abs() < 0.01 && (order_v - 2.0).abs() < 0.025);
        // At 64 segments the error is at most 2.5e-5 L (measured, load 10, horizontal);
        // extrapolated from 32 and 64 it falls to the 1e-7 .. 1e-6 L that the finite stretch
        // and shear stiffness leave (measured at most 2.5e-8 horizontal, 9.6e-7 vertical).
        let (eu, ev) = (tips[2].0 - u, tips[2].1 - v);
        assert!(
            eu.abs() < 3e-5 && ev.abs() < 2e-5,
            "load {load}: {eu:e} {ev:e}"
        );
        let ru = richardson(tips[1].0, tips[2].0, 2.0) - u;
        let rv = richardson(tips[1].1, tips[2].1, 2.0) - v;
        assert!(
            ru.abs() < 5e-8 && rv.abs() < 1.5e-6,
            "load {load}: {ru:e} {rv:e}"
        );
        // What is left is the extensible, shearable rod being the more flexible: it deflects
        // further.
        assert!(rv > 0.0);
    }
}

/// Tip stretch of a bar of length `l` from `r` to `r + l` spinning at `omega`, from
/// `EA u'' + rho A omega^2 (r + x + u) = 0`, `u(0) = 0`, `u'(l) = 0`:
/// `u = r cos kx + C sin kx - r - x`, `C = (1 + r k sin kl) / (k cos kl)`,
/// `k^2 = rho A omega^2 / EA`.
fn spinning_bar_tip(params: &BeamParams, omega: f64) -> f64 {
    let k = (params.mass_per_length * omega * omega / (params.youngs_modulus * params.area)).sqrt();
    let (r, l) = (params.hub_radius, params.length);
    let c = (1.0 + r * k * (k * l).sin()) / (k * (k * l).cos());
    r * (k * l).cos() + c * (k * l).sin() - r - l
}

#[test]
fn centrifugal_stretch_matches_the_spinning_bar() {
    // The benchmark at its final rate (tip stretch 0.51 mm), and a hub of radius 1 m at the
    // rate that makes k L = 1 (tip stretch 6.4 m, a strain of 100 % at the root: the strain
    // measure Gamma_1 and the law N = EA Gamma_1 keep the bar's equation linear at any
    // stretch).
    let benchmark = BeamParams::default();
    let big = BeamParams {
        hub_radius: 1.0,
        ..BeamParams::default()
    };
    let big_omega = (big.youngs_modulus * big.area / big.mass_per_length).sqrt() / big.length;
    for (params, omega) in [(benchmark, 6.0), (big, big_omega)] {
        let exact = spinning_bar_tip(&params, omega);
        let mut errors = Vec::new();
        for n in [8, 16, 32, 64] {
            let s = beam(params, n)
                .solve_static(omega, TipLoad::default(), &StaticOptions::default())
                .unwrap();
            assert!(s.tip.1 == 0.0 && s.tip_rotation == 0.0);
            errors.push((s.tip.0 - exact) / exact);
        }
        // Relative errors C / N^2 with C = 0.500008 (benchmark) and 0.5458, 0.5443, 0.5440,
        // 0.5439 (k L = 1) at N = 8, 16, 32, 64: the lumped centrifugal loads put each
        // segment's tension at its midpoint only to O(h^2). Order 2.000 (measured 2.0000 and
        // 2.004, 2.001, 2.0003).
        for (w, n) in errors.windows(2).zip([8.0, 16.0, 32.0]) {
            let order = (w[0] / w[1]).log2();
            assert!((order - 2.0).abs() < 5e-3, "order {order}");
            let c = w[0] * n * n;
            assert!((0.5..0.546).contains(&c), "constant {c}");
        }
        assert!(errors[3] > 0.0 && errors[3] < 1.4e-4, "{errors:?}");
    }
}

/// The static equilibrium of `beam` at rest under a tip moment alone.
fn under_tip_moment(beam: &ReissnerBeam, moment: f64) -> StaticSolution {
    let load = TipLoad {
        fx: 0.0,
        fy: 0.0,
        moment,
    };
    beam.solve_static(0.0, load, &StaticOptions::default())
        .unwrap()
}

#[test]
fn tip_moment_bends_a_half_circle() {
    // M L / EI = pi: the exact rod closes into a half circle of radius L / pi, the tip above
    // the clamp at height 2 L / pi, pointing backwards, with no stretch and no shear.
    let params = stubby_params();
    let ei = params.youngs_modulus * params.second_moment;
    let n = 16;
    let moment = std::f64::consts::PI * ei / params.length;
    let b = beam(params, n);
    let s = under_tip_moment(&b, moment);
    let l = params.length;
    // The discrete chain is the regular polygon with sides h at the midpoint angles, its tip
    // at height h / sin(pi / (2 N)) above the clamp: 2 L / pi to O(1 / N^2).
    let h = l / n as f64;
    let polygon = h / (std::f64::consts::PI / (2.0 * n as f64)).sin();
    assert!((s.tip.0 + l).abs() < 1e-12 && (s.tip.1 - polygon).abs() < 1e-12);
    assert!((s.tip_rotation - std::f64::consts::PI).abs() < 1e-12);
    assert!(((polygon - 2.0 * l / std::f64::consts::PI) / l).abs() < 2e-3);
    for e in b.segment_strains(&s.q) {
        assert!(e.axial.abs() < 1e-13 && e.shear.abs() < 1e-13);
        assert!((e.curvature * l - std::f64::consts::PI).abs() < 1e-11);
    }
}

#[test]
fn jacobi_integral_is_conserved_at_constant_rate() {
    // Released from a static deflection of a third of its length under a tip load, at half
    // its first bending frequency, the stubby beam swings through the straight position with
    // strong Coriolis coupling; the Jacobi integral of the floating frame must stay. (The
    // stubby beam, not the benchmark's: its shear and axial modes are 50, not 3e4, times
    // faster than its first bending mode, and the release excites them.)
    let params = stubby_params();
    let omega = 0.5 * 1.8751f64.powi(2) / bending_time_scale(&params);
    let mut sys = ReissnerBeam::new(params, constant(omega), 6).unwrap();
    let ei = params.youngs_modulus * params.second_moment;
    let deflected = sys
        .solve_static(
            omega,
            TipLoad::force(0.0, 3.0 * ei / params.length.powi(2)),
            &StaticOptions::default(),
        )
        .unwrap();
    assert!(deflected.tip.1 > 0.3 * params.length);
    let mut y0 = deflected.q.clone();
    y0.resize(sys.size(), 0.0);
    let h0 = sys.jacobi_integral(&y0, omega);
    let straight = sys.jacobi_integral(&BeamModel::initial_state(&sys), omega);
    let t_end = 2.0 * bending_time_scale(&params);
    let options = Options {
        rtol: 1e-10,
        atol: AbsTol::Scalar(1e-12),
        output_times: Some(uniform_grid(0.0, t_end, t_end / 50.0).unwrap()),
        ..Options::default()
    };
    let run = integrate(Method::Radau5, &mut sys, 0.0, t_end, &y0, &options).unwrap();
    let drift = run
        .y
        .iter()
        .map(|y| (sys.jacobi_integral(y, omega) - h0).abs())
        .fold(0.0, f64::max);
    let swing = run
        .y
        .iter()
        .map(|y| sys.tip(y).1)
        .fold(f64::INFINITY, f64::min);
    let scale = (h0 - straight).abs();
    // The tip swings through the straight position and back.
    assert!(swing < 0.0, "{swing}");
    // Relative to the energy that drives the motion the drift is 9e-11 (measured, rtol 1e-10).
    assert!(drift < 1e-9 * scale, "drift {drift:e} of {scale:e}");
}

/// The same chain written in the inertial frame: positions `P = R(theta_h) p` and absolute
/// section angles `Theta = theta + theta_h`, driven by the clamp's motion through the strain
/// energy alone, with no fictitious forces. A check of the rotating-frame terms.
struct Inertial {
    beam: ReissnerBeam,
    rotation: Rotation,
    q: Vec<f64>,
    g: Vec<f64>,
}

impl Inertial {
    fn floating(&self, t: f64, y: &[f64]) -> Vec<f64> {
        let k = self.rotation.at(t);
        let (s, c) = k.theta.sin_cos();
        let mut q = vec![0.0; self.beam.coordinates()];
        for j in 0..self.beam.segments {
            let (x, yy) = (y[3 * j], y[3 * j + 1]);
            q[3 * j] = c * x + s * yy;
            q[3 * j + 1] = -s * x + c * yy;
            q[3 * j + 2] = y[3 * j + 2] - k.theta;
        }
        q
    }
}

impl OdeSystem for Inertial {
    fn size(&self) -> usize {
        self.beam.size()
    }

    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        let n = self.beam.coordinates();
        self.q = self.floating(t, y);
        self.beam.strain_energy_gradient(&self.q, &mut self.g);
        let load = self.beam.tip_load();
        self.g[n - 3] -= load.fx;
        self.g[n - 2] -= load.fy;
        self.g[n - 1] -= load.moment;
        let (s, c) = self.rotation.at(t).theta.sin_cos();
        f[..n].copy_from_slice(&y[n..]);
        for j in 0..self.beam.segments {
            let (fx, fy) = (-self.g[3 * j], -self.g[3 * j + 1]);
            let m = self.beam.node_mass[j];
            f[n + 3 * j] = (c * fx - s * fy) / m;
            f[n + 3 * j + 1] = (s * fx + c * fy) / m;
            f[n + 3 * j + 2] = -self.g[3 * j + 2] / self.beam.node_inertia[j];
        }
    }
}

#[test]
fn rotating_frame_matches_an_inertial_integration() {
    // A fast spin-up of the stubby beam, so that Euler, Coriolis and centrifugal forces and the
    // rotary Euler moment all matter, with a tip load that turns with the hub.
    let params = stubby_params();
    let (rotation, t_end) = similar_spin_up(&params);
    let ei = params.youngs_modulus * params.second_moment;
    let load = TipLoad {
        fx: 0.0,
        fy: 0.3 * ei / params.length.powi(2),
        moment: 0.05 * ei / params.length,
    };
    let mut floating = ReissnerBeam::new(params, rotation.clone(), 4)
        .unwrap()
        .with_tip_load(load);
    let mut inertial = Inertial {
        beam: floating.clone(),
        rotation,
        q: vec![0.0; 12],
        g: vec![0.0; 12],
    };
    let times = uniform_grid(0.0, t_end, t_end / 20.0).unwrap();
    let options = Options {
        rtol: 1e-9,
        atol: AbsTol::Scalar(1e-11),
        output_times: Some(times.clone()),
        ..Options::default()
    };
    // Both start at rest and undeformed (the spin-up starts from rest, theta_h(0) = 0).
    let y0 = BeamModel::initial_state(&floating);
    let a = integrate(Method::Radau5, &mut floating, 0.0, t_end, &y0, &options).unwrap();
    let b = integrate(Method::Radau5, &mut inertial, 0.0, t_end, &y0, &options).unwrap();
    let mut largest: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for (k, &t) in times.iter().enumerate() {
        let qa = &a.y[k][..12];
        let qb = inertial.floating(t, &b.y[k]);
        for i in 0..12 {
            worst = worst.max((qa[i] - qb[i]).abs());
        }
        largest = largest.max(floating.tip(qa).1.abs());
    }
    // The tip deflects by a fifth of the length. The two frames agree to 5.0e-8 m at rtol
    // 1e-9 (measured), and the difference is the integrators' error: 3.4e-7, 5.0e-8, 7.2e-9,
    // 1.1e-9 at rtol 1e-8, 1e-9, 1e-10, 1e-11.
    assert!(largest > 0.2, "{largest}");
    assert!(worst < 1e-7, "{worst:e}");
}

#[test]
fn benchmark_peak_from_coarse_meshes() {
    // The benchmark's spin-up up to just past its peak (near 6.76 s) on 8 and 16 segments, at
    // a tolerance that keeps the integration error (below 1e-8 m) far under the mesh's.
    let options = PeakOptions {
        rtol: 1e-8,
        atol: 1e-10,
        ..PeakOptions::default()
    };
    let peaks: Vec<TipPeak> = [8, 16]
        .iter()
        .map(|&n| {
            spin_up_peak(
                BeamParams::default(),
                MaterialLaw::Stretch,
                benchmark_rotation(),
                n,
                7.0,
                &options,
            )
            .unwrap()
        })
        .collect();
    // The converged peak, 0.5738390 m at 6.7621 s (examples/reissner_benchmark.rs: 64 and
    // 128 segments extrapolated, which 32 and 64 reproduce to 1e-8).
    let converged = 0.5738390;
    for p in &peaks {
        // The refined peak lies above the largest 0.01 s sample, by 3.8e-7 and 9.2e-7 m here.
        assert!(p.peak >= p.sampled_peak && p.peak - p.sampled_peak < 2e-6);
        assert!((p.time - 6.7621).abs() < 0.02 && (p.time - p.sampled_time).abs() <= 0.01);
    }
    // Measured 0.5789198 (8) and 0.5751101 (16): errors 5.081e-3 and 1.271e-3 m, order 1.999;
    // extrapolated 0.5738402, 1.2e-6 m above the converged value.
    let (e8, e16) = (peaks[0].peak - converged, peaks[1].peak - converged);
    assert!((1.2e-3..1.35e-3).contains(&e16), "{e16:e}");
    assert!(((e8 / e16).log2() - 2.0).abs() < 0.01, "{e8:e} {e16:e}");
    let extrapolated = richardson(peaks[0].peak, peaks[1].peak, 2.0);
    assert!((extrapolated - converged).abs() < 3e-6, "{extrapolated}");
}

#[test]
fn peak_refinement_finds_the_vertex() {
    let (t, u) = parabola_vertex([1.0, 2.0, 3.0], [3.0, 4.0, 3.5]);
    // u = 4 + 0.25 s - 0.75 s^2: vertex at s = 1/6.
    assert!((t - (2.0 + 1.0 / 6.0)).abs() < 1e-14);
    assert!((u - (4.0 + 0.25 * 0.25 / 3.0)).abs() < 1e-14);
    assert!((richardson(1.0, 1.75, 2.0) - 2.0).abs() < 1e-15);
    assert!((observed_order(1.0, 1.75, 1.9375) - 2.0).abs() < 1e-12);
}

#[test]
fn invalid_input_is_refused() {
    assert!(ReissnerBeam::new(BeamParams::default(), constant(0.0), 0).is_err());
    let bad = BeamParams {
        area: -1.0,
        ..BeamParams::default()
    };
    assert!(ReissnerBeam::new(bad, constant(0.0), 4).is_err());
    assert!(ReissnerBeam::new(BeamParams::default(), constant(f64::NAN), 4).is_err());
}

/// The reference is a second-order system with the identity for its mass, and its velocities'
/// error weights are floored at the rounding noise of its accelerations as a generated beam's
/// are. Without the floor Radau IIA at rtol 1e-9 on the stubby beam with 128 segments took
/// 1,955 steps (`cargo run --release --example reissner_benchmark` at commit 7450dc7), and 1,790
/// and 2,233 with rtol changed by 1e-15 of itself (this test with the identity-mass floor
/// disabled; 901, 2,062 and 2,161 at commit ecc73b9): once its Newton increments stopped shrinking at the noise, after the
/// spin-up, about a thousand iterations failed. With it the three runs take 843 to 845 steps,
/// without a Newton failure (release build, `cargo test --release -p flexbeam-testkit
/// an_identity_mass -- --nocapture`), and their tips at the end agree with a run at
/// rtol 1e-10 within 20 rtol of the peak deflection (0.064 m; `tests/rounding_floor.rs` holds
/// the generated beam's tips to 20 rtol of their own size).
#[test]
fn an_identity_mass_gets_the_rounding_floor() {
    let stubby = stubby_params();
    let (rotation, t_end) = similar_spin_up(&stubby);
    let mut sys = ReissnerBeam::new(stubby, rotation, 128).unwrap();
    let y0 = BeamModel::initial_state(&sys);
    let mut run = |rtol: f64| {
        let o = Options {
            rtol,
            atol: AbsTol::Scalar(1e-11),
            ..Options::default()
        };
        let run = integrate(Method::Radau5, &mut sys, 0.0, t_end, &y0, &o).unwrap();
        let tip = sys.tip(run.y.last().unwrap()).1;
        (run.stats, tip)
    };
    let (_, reference) = run(1e-10);
    for rtol in [1e-9, 1e-9 * (1.0 + 1e-15), 1e-9 * (1.0 - 1e-15)] {
        let (stats, tip) = run(rtol);
        println!(
            "rtol {rtol:e}: {} steps, tip {tip:e} against {reference:e}",
            stats.steps
        );
        assert!(
            stats.newton_failures == 0 && stats.steps < 1000,
            "rtol {rtol:e}: {stats:?}"
        );
        assert!(
            (tip - reference).abs() <= 20.0 * 1e-9 * 0.064,
            "rtol {rtol:e}: tip {tip:e} against {reference:e}"
        );
    }
}

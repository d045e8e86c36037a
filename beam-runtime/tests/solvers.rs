//! Integrator tests: convergence orders, L-stability, mass matrices, dense output, statistics and
//! error handling, every method through the same harness.

use beam_runtime::solvers::integrate_fixed_step;
use beam_runtime::solvers::test_problems::*;
use beam_runtime::{integrate, AbsTol, Error, MassKind, Method, OdeSystem, Options, Solution};

fn opts(rtol: f64, atol: f64) -> Options {
    Options {
        rtol,
        atol: AbsTol::Scalar(atol),
        ..Default::default()
    }
}

fn max_err(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}

fn last(sol: &Solution) -> &[f64] {
    sol.y.last().unwrap()
}

/// Observed order from fixed-step errors at step counts `n, 2n, 4n, ...` (least squares slope of
/// log error against log step size).
fn observed_order<S: OdeSystem>(
    method: Method,
    max_order: usize,
    make: impl Fn() -> S,
    exact: &[f64],
    tf: f64,
    y0: &[f64],
    counts: &[usize],
) -> f64 {
    let o = Options {
        rtol: 1e-13,
        atol: AbsTol::Scalar(1e-15),
        max_order,
        ..Default::default()
    };
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for &n in counts {
        let mut sys = make();
        let h = tf / n as f64;
        let sol = integrate_fixed_step(method, &mut sys, 0.0, tf, y0, h, &o)
            .unwrap_or_else(|e| panic!("{method} n={n}: {e}"));
        assert_eq!(sol.stats.steps, n, "{method}: fixed steps");
        let e = max_err(last(&sol), exact);
        xs.push(h.ln());
        ys.push(e.ln());
    }
    slope(&xs, &ys)
}

/// The least-squares slope of `ys` against `xs`.
fn slope(xs: &[f64], ys: &[f64]) -> f64 {
    let m = xs.len() as f64;
    let (sx, sy) = (xs.iter().sum::<f64>() / m, ys.iter().sum::<f64>() / m);
    let num: f64 = xs.iter().zip(ys).map(|(x, y)| (x - sx) * (y - sy)).sum();
    let den: f64 = xs.iter().map(|x| (x - sx) * (x - sx)).sum();
    num / den
}

#[test]
fn convergence_orders_on_smooth_problems() {
    let cases: [(Method, usize, f64, &[usize]); 8] = [
        (Method::Ndf, 1, 1.0, &[40, 80, 160, 320]),
        (Method::Bdf, 1, 1.0, &[40, 80, 160, 320]),
        (Method::Ndf, 2, 2.0, &[40, 80, 160, 320]),
        (Method::Bdf, 2, 2.0, &[40, 80, 160, 320]),
        (Method::Trapezoidal, 5, 2.0, &[20, 40, 80, 160]),
        (Method::TrBdf2, 5, 2.0, &[20, 40, 80, 160]),
        (Method::Radau5, 5, 5.0, &[8, 16, 32, 64]),
        (Method::Dopri5, 5, 5.0, &[32, 64, 128, 256]),
    ];
    for (method, max_order, order, counts) in cases {
        let p = observed_order(
            method,
            max_order,
            || Spiral,
            &Spiral::exact(2.0),
            2.0,
            &[1.0, 0.0],
            counts,
        );
        assert!(
            (p - order).abs() < 0.3,
            "{method} (max order {max_order}) on the spiral: observed order {p:.3}, expected {order}"
        );
        let q = observed_order(
            method,
            max_order,
            || Logistic,
            &Logistic::exact(2.0),
            2.0,
            &[1.0],
            counts,
        );
        assert!(
            (q - order).abs() < 0.3,
            "{method} (max order {max_order}) on y' = -2ty^2: observed order {q:.3}, expected {order}"
        );
    }
}

/// Slope of `-log(error)` against `log(steps)` of adaptive runs at rtol 1e-5 ... 1e-9 to
/// `t = 10`: the order the method delivers per step.
fn work_precision_order<S: OdeSystem>(
    method: Method,
    max_order: usize,
    make: impl Fn() -> S,
    exact: &[f64],
    y0: &[f64],
) -> f64 {
    let mut pts = Vec::new();
    for rtol in [1e-5, 1e-6, 1e-7, 1e-8, 1e-9] {
        let o = Options {
            rtol,
            atol: AbsTol::Scalar(1e-3 * rtol),
            max_order,
            output_times: Some(vec![10.0]),
            ..Default::default()
        };
        let mut sys = make();
        let sol = integrate(method, &mut sys, 0.0, 10.0, y0, &o)
            .unwrap_or_else(|e| panic!("{method} (max order {max_order}) at rtol {rtol:e}: {e}"));
        let e = max_err(last(&sol), exact);
        pts.push(((sol.stats.steps as f64).ln(), e.ln()));
    }
    let m = pts.len() as f64;
    let sx = pts.iter().map(|p| p.0).sum::<f64>() / m;
    let sy = pts.iter().map(|p| p.1).sum::<f64>() / m;
    let num: f64 = pts.iter().map(|p| (p.0 - sx) * (p.1 - sy)).sum();
    let den: f64 = pts.iter().map(|p| (p.0 - sx) * (p.0 - sx)).sum();
    -num / den
}

/// NDF and BDF of orders 3 to 5 deliver their order. Fixed steps cannot show it (the run starts
/// at order 1, whose first steps then dominate the error, and every order shows 2), so the
/// order is read from the work-precision slope of adaptive runs. Measured (spiral / logistic):
/// NDF 3.09 / 3.01, 4.31 / 4.13, 5.48 / 5.48; BDF 3.07 / 3.12, 4.20 / 4.30, 5.59 / 5.71. The
/// slope exceeds `k` a little because the share of the start-up steps at lower orders shrinks
/// as the tolerance tightens; a method one order short would show `k - 1`.
#[test]
fn ndf_and_bdf_orders_three_to_five_deliver_their_order() {
    for method in [Method::Ndf, Method::Bdf] {
        for k in 3..=5 {
            for (name, p) in [
                (
                    "spiral",
                    work_precision_order(method, k, || Spiral, &Spiral::exact(10.0), &[1.0, 0.0]),
                ),
                (
                    "logistic",
                    work_precision_order(method, k, || Logistic, &Logistic::exact(10.0), &[1.0]),
                ),
            ] {
                let k = k as f64;
                assert!(
                    p > k - 0.3 && p < k + 0.8,
                    "{method} at max order {k} on the {name}: work-precision order {p:.2}"
                );
            }
        }
    }
}

#[test]
fn adaptive_error_decreases_with_tolerance() {
    for method in Method::ALL {
        let mut errs = Vec::new();
        for rtol in [1e-4, 1e-6, 1e-8] {
            let sol = integrate(
                method,
                &mut Spiral,
                0.0,
                2.0,
                &[1.0, 0.0],
                &opts(rtol, rtol * 1e-3),
            )
            .unwrap();
            errs.push(max_err(last(&sol), &Spiral::exact(2.0)));
        }
        assert!(
            errs[0] < 1e-2 && errs[1] < errs[0] && errs[2] < errs[1],
            "{method}: {errs:?}"
        );
        assert!(errs[2] < 1e-5, "{method}: {errs:?}");
    }
}

#[test]
fn prothero_robinson_stays_bounded_with_every_implicit_method() {
    let pr = ProtheroRobinson { lambda: -1e6 };
    for method in Method::IMPLICIT {
        for d in [0.0, 1.0] {
            let mut sys = pr.clone();
            let sol = integrate(method, &mut sys, 0.0, 10.0, &[d], &opts(1e-4, 1e-6))
                .unwrap_or_else(|e| panic!("{method}: {e}"));
            let worst = sol
                .t
                .iter()
                .zip(&sol.y)
                .map(|(t, y)| (y[0] - pr.exact(*t, d)).abs())
                .fold(0.0_f64, f64::max);
            assert!(worst <= 1.0 + 1e-3, "{method} d={d}: max error {worst}");
            let e = (last(&sol)[0] - pr.exact(10.0, d)).abs();
            assert!(e < 1e-3, "{method} d={d}: final error {e}");
            assert!(
                sol.stats.steps < 2000,
                "{method} d={d}: {} steps",
                sol.stats.steps
            );
        }
    }
}

#[test]
fn l_stable_methods_damp_the_stiff_component_where_the_trapezoidal_rule_does_not() {
    // h lambda = -1e4: an L-stable method removes the initial perturbation in one step, the
    // trapezoidal rule multiplies it by (1 + h lambda/2)/(1 - h lambda/2) ~ -0.9996 per step.
    let pr = ProtheroRobinson { lambda: -1e6 };
    let o = opts(1e-8, 1e-10);
    let run = |method: Method, max_order: usize| {
        let mut sys = pr.clone();
        let o = Options {
            max_order,
            ..o.clone()
        };
        let sol = integrate_fixed_step(method, &mut sys, 0.0, 1.0, &[1.0], 0.01, &o).unwrap();
        let errs: Vec<f64> = sol
            .t
            .iter()
            .zip(&sol.y)
            .map(|(t, y)| (y[0] - t.sin()).abs())
            .collect();
        errs
    };
    for (method, max_order) in [
        (Method::TrBdf2, 5),
        (Method::Radau5, 5),
        (Method::Ndf, 2),
        (Method::Bdf, 2),
    ] {
        let errs = run(method, max_order);
        let tail = errs[10..].iter().fold(0.0_f64, |m, e| m.max(*e));
        assert!(tail < 1e-3, "{method}: error after 10 steps {tail}");
    }
    let errs = run(Method::Trapezoidal, 5);
    // After the backward Euler start the perturbation is ~1/(h lambda) and then persists,
    // alternating in sign.
    let tr = run_signed_trapezoidal(&pr);
    assert!(
        errs[50] > 0.4 * errs[2] && errs[100] > 0.4 * errs[2],
        "{errs:?}"
    );
    assert!(
        tr[60] * tr[61] < 0.0,
        "the trapezoidal error alternates in sign"
    );
}

fn run_signed_trapezoidal(pr: &ProtheroRobinson) -> Vec<f64> {
    let mut sys = pr.clone();
    let o = opts(1e-8, 1e-10);
    let sol =
        integrate_fixed_step(Method::Trapezoidal, &mut sys, 0.0, 1.0, &[1.0], 0.01, &o).unwrap();
    sol.t
        .iter()
        .zip(&sol.y)
        .map(|(t, y)| y[0] - t.sin())
        .collect()
}

#[test]
fn mass_matrices_constant_and_state_dependent() {
    let exact = Spiral::exact(2.0);
    for method in Method::ALL {
        let o = opts(1e-6, 1e-9);
        let a = integrate(method, &mut ConstantMassSpiral, 0.0, 2.0, &[1.0, 0.0], &o)
            .unwrap_or_else(|e| panic!("{method} constant mass: {e}"));
        let b = integrate(method, &mut StateMassSpiral, 0.0, 2.0, &[1.0, 0.0], &o)
            .unwrap_or_else(|e| panic!("{method} state-dependent mass: {e}"));
        let c = integrate(method, &mut Spiral, 0.0, 2.0, &[1.0, 0.0], &o).unwrap();
        let (ea, eb, ec) = (
            max_err(last(&a), &exact),
            max_err(last(&b), &exact),
            max_err(last(&c), &exact),
        );
        // Measured: the constant mass's error is the identity's (9.1e-7 to 1.4e-6 at rtol
        // 1e-6 for the second-order and multistep methods, 1.1e-8 to 7.4e-8 for Radau IIA and
        // Dormand-Prince), the state-dependent mass's 5.6e-7 to 1.1e-6 and 7.4e-8 to 1.8e-7.
        println!("{method}: errors {ea:.1e} {eb:.1e} (identity: {ec:.1e})");
        assert!(
            ea <= 2.0 * ec + 1e-9 && ea < 1e-5 && eb < 1e-5,
            "{method}: errors {ea:e} {eb:e} (identity: {ec:e})"
        );
        assert!(
            a.stats.lus >= 1,
            "{method}: the constant mass is factorized"
        );
    }
    assert_eq!(ConstantMassSpiral.mass_kind(), MassKind::Constant);
}

#[test]
fn output_times_are_served_by_the_interpolants() {
    let times = vec![0.0, 0.3, 0.75, 1.2, 1.21, 1.9, 2.0];
    for method in Method::ALL {
        let o = Options {
            output_times: Some(times.clone()),
            ..opts(1e-6, 1e-9)
        };
        let sol = integrate(method, &mut Spiral, 0.0, 2.0, &[1.0, 0.0], &o).unwrap();
        assert_eq!(sol.t, times, "{method}");
        assert_eq!(sol.y.len(), times.len());
        for (t, y) in sol.t.iter().zip(&sol.y) {
            let e = max_err(y, &Spiral::exact(*t));
            assert!(e < 2e-4, "{method} at t = {t}: interpolation error {e:e}");
        }
        // Times not including t0.
        let o = Options {
            output_times: Some(vec![0.5, 1.5]),
            ..opts(1e-6, 1e-9)
        };
        let sol = integrate(method, &mut Spiral, 0.0, 2.0, &[1.0, 0.0], &o).unwrap();
        assert_eq!(sol.t, vec![0.5, 1.5], "{method}");
    }
    // Without output times: every step, starting at t0, ending at tf.
    let sol = integrate(
        Method::Ndf,
        &mut Spiral,
        0.0,
        2.0,
        &[1.0, 0.0],
        &opts(1e-4, 1e-7),
    )
    .unwrap();
    assert_eq!(sol.t.len(), sol.stats.steps + 1);
    assert_eq!(sol.t[0], 0.0);
    assert_eq!(*sol.t.last().unwrap(), 2.0);
    assert!(sol.t.windows(2).all(|w| w[1] > w[0]));
}

#[test]
fn statistics_add_up() {
    for analytic in [true, false] {
        for (mut sys, r) in stiff_test_set(analytic) {
            let n = sys.size();
            for (method, propagated) in [
                (Method::Ndf, false),
                (Method::Bdf, false),
                (Method::Ndf, true),
                (Method::Bdf, true),
            ] {
                let o = Options {
                    rtol: 1e-5,
                    atol: test_set_atol(r.name, 1e-5),
                    propagated_estimate: propagated,
                    ..Default::default()
                };
                let s = integrate(method, &mut &mut *sys, r.t0, r.tf, &r.y0, &o)
                    .unwrap()
                    .stats;
                // One LU to start, then only after a change of h or k, a failure or a restart.
                assert!(
                    s.lus <= s.steps + s.failed + 1,
                    "{} {method}: {s:?}",
                    r.name
                );
                // Every Newton iteration is one evaluation and one solve; the start costs F(t0)
                // and one more for the initial step; each later finite-difference Jacobian
                // re-evaluates F(t, y) (an analytic one does not need it) and costs n more.
                // The propagated estimate costs one solve per error test (steps and error-test
                // failures), at most one more after a failure (order k-1) and at most five more
                // per step in the order selection (orders k-1 and k+1, the stability caps).
                if propagated {
                    let tests = s.steps + s.failed - s.newton_failures;
                    let extra = s.solves - s.newton_iters;
                    assert!(
                        extra >= tests && extra <= 6 * s.steps + 2 * tests,
                        "{} {method}: {s:?}",
                        r.name
                    );
                } else {
                    assert_eq!(s.solves, s.newton_iters, "{} {method}", r.name);
                }
                // (Finite differences may retry a column whose differences are lost in rounding.)
                let base = s.newton_iters + 2;
                if analytic {
                    assert_eq!(s.fevals, base, "{} {method}: {s:?}", r.name);
                } else {
                    let base = base + (s.jacobians - 1);
                    assert!(
                        s.fevals >= base + n * s.jacobians,
                        "{} {method}: {s:?}",
                        r.name
                    );
                    assert!(
                        s.fevals <= base + 4 * n * s.jacobians,
                        "{} {method}: {s:?}",
                        r.name
                    );
                }
                assert!(s.newton_failures <= s.failed);
            }
            let o = Options {
                rtol: 1e-5,
                atol: test_set_atol(r.name, 1e-5),
                ..Default::default()
            };
            let s = integrate(Method::TrBdf2, &mut &mut *sys, r.t0, r.tf, &r.y0, &o)
                .unwrap()
                .stats;
            // Each attempt that gets through both stages solves once more for the estimate.
            assert_eq!(
                s.solves,
                s.newton_iters + s.steps + s.failed - s.newton_failures,
                "{} trbdf2: {s:?}",
                r.name
            );
            // A refreshed analytic Jacobian needs no F(t, y); a finite-difference one does.
            let base = s.newton_iters + 2;
            if analytic {
                assert_eq!(s.fevals, base, "{} trbdf2: {s:?}", r.name);
            } else {
                let base = base + (s.jacobians - 1);
                assert!(
                    s.fevals >= base + n * s.jacobians,
                    "{} trbdf2: {s:?}",
                    r.name
                );
            }
            let s = integrate(Method::Radau5, &mut &mut *sys, r.t0, r.tf, &r.y0, &o)
                .unwrap()
                .stats;
            assert_eq!(s.lus % 2, 0, "one real and one complex LU at a time");
            assert!(s.solves >= 2 * s.newton_iters + s.steps);
            assert!(s.fevals >= 3 * s.newton_iters + s.steps);
        }
    }
    // Display lists MATLAB's counters.
    let s = integrate(
        Method::Ndf,
        &mut Spiral,
        0.0,
        2.0,
        &[1.0, 0.0],
        &opts(1e-3, 1e-6),
    )
    .unwrap()
    .stats;
    let text = s.to_string();
    assert!(text.contains("successful steps") && text.contains("LU decompositions"));
}

/// NDF reaches the test set's references at rtol 1e-6 with the problems' analytic Jacobians
/// and with finite differences alike (the Jacobians themselves are compared entry by entry in
/// `problem.rs`, `differences_reproduce_the_analytic_jacobians`): a Jacobian only steers the
/// Newton iteration, so both must give the accuracy the tolerance asks, the lowest of the
/// eight runs 4.2 digits (OREGO).
#[test]
fn finite_difference_and_analytic_jacobians_both_reach_the_reference() {
    for (mut a, r) in stiff_test_set(true) {
        let (mut b, _) = stiff_test_set(false)
            .into_iter()
            .find(|(_, q)| q.name == r.name)
            .unwrap();
        let o = Options {
            rtol: 1e-6,
            atol: test_set_atol(r.name, 1e-6),
            ..Default::default()
        };
        let sa = integrate(Method::Ndf, &mut &mut *a, r.t0, r.tf, &r.y0, &o).unwrap();
        let sb = integrate(Method::Ndf, &mut &mut *b, r.t0, r.tf, &r.y0, &o).unwrap();
        let (da, db) = (r.scd(last(&sa)), r.scd(last(&sb)));
        assert!(
            da > 4.0 && db > 4.0,
            "{}: scd analytic {da:.2}, finite differences {db:.2}",
            r.name
        );
    }
}

fn invalid_field(e: Error) -> &'static str {
    match e {
        Error::InvalidInput { field, .. } => field,
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}

#[test]
fn invalid_input_is_reported_not_panicked() {
    for method in Method::ALL {
        let y0 = [1.0, 0.0];
        let run = |o: &Options, t0: f64, tf: f64, y0: &[f64]| {
            integrate(method, &mut Spiral, t0, tf, y0, o).unwrap_err()
        };
        let d = Options::default();
        for rtol in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert_eq!(
                invalid_field(run(&Options { rtol, ..d.clone() }, 0.0, 1.0, &y0)),
                "rtol"
            );
        }
        for atol in [
            AbsTol::Scalar(-1.0),
            AbsTol::Scalar(f64::NAN),
            AbsTol::Vector(vec![1e-6]),
        ] {
            assert_eq!(
                invalid_field(run(&Options { atol, ..d.clone() }, 0.0, 1.0, &y0)),
                "atol"
            );
        }
        assert_eq!(invalid_field(run(&d, 1.0, 0.0, &y0)), "tf");
        assert_eq!(invalid_field(run(&d, 1.0, 1.0, &y0)), "tf");
        assert_eq!(invalid_field(run(&d, f64::NAN, 1.0, &y0)), "t0");
        assert_eq!(invalid_field(run(&d, 0.0, 1.0, &[1.0])), "y0");
        assert_eq!(invalid_field(run(&d, 0.0, 1.0, &[f64::NAN, 0.0])), "y0");
        for ts in [vec![0.5, 0.2], vec![0.5, 2.0], vec![-0.1], vec![]] {
            let o = Options {
                output_times: Some(ts),
                ..d.clone()
            };
            assert_eq!(invalid_field(run(&o, 0.0, 1.0, &y0)), "output_times");
        }
        for max_order in [0, 6] {
            let o = Options {
                max_order,
                ..d.clone()
            };
            assert_eq!(invalid_field(run(&o, 0.0, 1.0, &y0)), "max_order");
        }
        let o = Options {
            max_step: Some(-1.0),
            ..d.clone()
        };
        assert_eq!(invalid_field(run(&o, 0.0, 1.0, &y0)), "max_step");
        let o = Options {
            initial_step: Some(0.0),
            ..d.clone()
        };
        assert_eq!(invalid_field(run(&o, 0.0, 1.0, &y0)), "initial_step");
    }
}

/// Far from the origin of time a step must be at least `16 eps |t|` (3.6e-6 at 1e9) to move
/// the time: a largest step below that, or a span shorter than it, is refused at the start
/// instead of taking steps of length zero until the step cap; a span of a few such steps
/// with the default largest step (a tenth of the span, here below the resolution) is
/// integrated.
#[test]
fn steps_the_time_cannot_resolve_are_refused() {
    let t0 = 1e9;
    for method in Method::ALL {
        let d = Options {
            max_steps: 1000,
            ..Options::default()
        };
        let y0 = Spiral::exact(0.0);
        let run = |o: &Options, tf: f64| integrate(method, &mut Spiral, t0, tf, &y0, o);
        let o = Options {
            max_step: Some(1e-8),
            ..d.clone()
        };
        let e = run(&o, t0 + 1.0).unwrap_err();
        assert!(e.to_string().contains("16 eps |t|"), "{method}: {e}");
        assert_eq!(invalid_field(e), "max_step", "{method}");
        assert_eq!(
            invalid_field(run(&d, t0 + 1e-7).unwrap_err()),
            "tf",
            "{method}"
        );
        let tf = t0 + 2e-5;
        let solution = run(&d, tf).unwrap_or_else(|e| panic!("{method}: {e}"));
        assert_eq!(*solution.t.last().unwrap(), tf, "{method}");
        assert!(solution.stats.steps < 20, "{method}: {:?}", solution.stats);
    }
}

#[test]
fn non_finite_right_hand_side_is_a_typed_error() {
    for method in Method::ALL {
        let e = integrate(
            method,
            &mut NanAfterOne,
            0.0,
            2.0,
            &[1.0],
            &opts(1e-4, 1e-7),
        )
        .unwrap_err()
        .into_cause();
        match &e {
            Error::NonFinite { what, t, stats, .. } => {
                assert_eq!(*what, "right-hand side", "{method}");
                assert!(*t >= 1.0 && *t <= 2.0, "{method}: t = {t}");
                assert!(stats.steps > 0, "{method}");
            }
            other => panic!("{method}: expected NonFinite, got {other:?}"),
        }
        assert!(e.stats().is_some() && e.time().is_some());
    }
}

/// `F` not finite anywhere.
struct NanEverywhere;

impl OdeSystem for NanEverywhere {
    fn size(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, _y: &[f64], f: &mut [f64]) {
        f[0] = f64::NAN;
    }
}

/// A right-hand side not finite at the initial point is met before any step: the message
/// says so and the error has no step size (it said "step 0e0", a step never taken).
#[test]
fn a_non_finite_start_names_no_step() {
    for method in Method::ALL {
        let e = integrate(
            method,
            &mut NanEverywhere,
            0.0,
            1.0,
            &[1.0],
            &opts(1e-4, 1e-7),
        )
        .unwrap_err();
        assert!(
            matches!(e.cause(), Error::NonFinite { t, .. } if *t == 0.0),
            "{method}: {e:?}"
        );
        assert!(e.to_string().contains("outside a step"), "{method}: {e}");
        assert_eq!(e.step_size(), None, "{method}");
    }
}

#[test]
fn step_cap_is_a_typed_error() {
    for method in Method::ALL {
        let mut sys = Hires {
            analytic_jacobian: true,
        };
        let r = Hires::reference();
        let o = Options {
            max_steps: 10,
            ..opts(1e-6, 1e-10)
        };
        match integrate(method, &mut sys, r.t0, r.tf, &r.y0, &o)
            .unwrap_err()
            .into_cause()
        {
            Error::MaxSteps {
                max_steps,
                t,
                h,
                stats,
            } => {
                assert_eq!(max_steps, 10);
                assert!(h > 0.0 && h.is_finite(), "{method}: h = {h}");
                assert!(t > r.t0 && t < r.tf, "{method}: t = {t}");
                assert!(stats.steps + stats.failed <= 10, "{method}: {stats:?}");
            }
            other => panic!("{method}: expected MaxSteps, got {other:?}"),
        }
    }
}

/// `y' = -1e-3 y`: so smooth that every method reaches the largest step, a tenth of the span.
struct SlowDecay;

impl OdeSystem for SlowDecay {
    fn size(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = -1e-3 * y[0];
    }
}

/// Ten steps of a tenth of the span can end a rounding error short of `tf`; the last step must
/// then end on `tf`, not leave a remainder below the smallest step (Radau IIA failed on 209 of
/// these 798 spans with "step size too small" before it stretched such a step by up to 0.01 %).
#[test]
fn steps_of_a_tenth_of_the_span_end_on_tf() {
    for method in Method::ALL {
        for k in 1..400 {
            for (t0, tf) in [
                (0.0, k as f64 * 0.37e-3),
                (k as f64 * 0.7, k as f64 * 0.7 + k as f64 * 1e-6),
            ] {
                let sol = integrate(method, &mut SlowDecay, t0, tf, &[1.0], &opts(1e-6, 1e-9))
                    .unwrap_or_else(|e| panic!("{method} on [{t0}, {tf}]: {e}"));
                assert_eq!(*sol.t.last().unwrap(), tf, "{method} on [{t0}, {tf}]");
                let exact = (-1e-3 * (tf - t0)).exp();
                assert!(
                    (last(&sol)[0] - exact).abs() <= 1e-8,
                    "{method} on [{t0}, {tf}]"
                );
            }
        }
    }
}

/// `x'' = -w^2 x` as a first-order system.
struct Oscillator {
    w: f64,
}

impl OdeSystem for Oscillator {
    fn size(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[1];
        f[1] = -self.w * self.w * y[0];
    }
}

/// Three periods of an oscillator started at `t0 = 1e6`, `1e9` and `1.7e9` (a clock in seconds
/// since 1970) go as from `t0 = 0`: every method finishes, within 1.25 times the error of the
/// run from 0 (measured: 0.90 to 1.03; `-- --nocapture` prints them). Far from the origin `t + h` rounds by up to half a unit
/// in the last place of `t` (6e-8 at 1e9), and a step whose formula took `h` while the time
/// moved by `(t + h) - t` put the difference into the solution. Measured before the steps were
/// made the difference the time takes: at 1.7e9 BDF's error was 3.1 and TR-BDF2's 27 times
/// that from 0, Dormand-Prince's 3.6 at 1e9; the trapezoidal rule failed from 1e6 on (its scaled
/// derivative no longer matched the step), Radau IIA from 1e9 and Dormand-Prince at 1.7e9
/// before their first step (initial guesses below the smallest step there).
#[test]
fn a_late_start_time_costs_no_accuracy() {
    let w = 6.0 * std::f64::consts::PI;
    let error = |method: Method, t0: f64| {
        let sol = integrate(
            method,
            &mut Oscillator { w },
            t0,
            t0 + 1.0,
            &[1.0, 0.0],
            &opts(1e-6, 1e-9),
        )
        .unwrap_or_else(|e| panic!("{method} from t0 = {t0:e}: {e}"));
        let y = last(&sol);
        (y[0] - 1.0).abs().max(y[1].abs() / w)
    };
    for method in Method::ALL {
        let from_zero = error(method, 0.0);
        for t0 in [1e6, 1e9, 1.7e9] {
            let late = error(method, t0);
            println!(
                "{method} from t0 = {t0:e}: {:.3} times the error from 0",
                late / from_zero
            );
            assert!(
                late <= 1.25 * from_zero,
                "{method} from t0 = {t0:e}: error {late:.3e}, from 0: {from_zero:.3e}"
            );
        }
    }
}

/// Where the time itself is too coarse for the steps a tolerance needs, the error says so: the
/// NDF starts at order 1, and from `t0 = 1e9` its smallest step, 16 eps |t0| = 3.6e-6, leaves an
/// order-1 error of 2e-9 on the oscillator, above rtol 1e-10.
#[test]
fn a_step_collapse_at_the_resolution_of_the_time_is_named() {
    let w = 6.0 * std::f64::consts::PI;
    let e = integrate(
        Method::Ndf,
        &mut Oscillator { w },
        1e9,
        1e9 + 1.0,
        &[1.0, 0.0],
        &opts(1e-10, 1e-13),
    )
    .unwrap_err();
    let message = e.to_string();
    assert!(
        matches!(e.cause(), Error::StepSizeTooSmall { .. })
            && message.contains("the step size reached the resolution of the time")
            && message.contains("no step is shorter than 3.6e-6"),
        "{message}"
    );
    // From t0 = 0 the same run finishes.
    integrate(
        Method::Ndf,
        &mut Oscillator { w },
        0.0,
        1.0,
        &[1.0, 0.0],
        &opts(1e-10, 1e-13),
    )
    .unwrap();
}

/// A purely relative tolerance (atol 1e-300) for a component that starts at 0 (the spiral's
/// `y_2`) asks the first step for an error below 1e-300. Radau IIA measures it against the
/// state at the step's start, as RADAU5 does, and near t = 0 nothing bounds its steps from
/// below: the error says the step size is too small (it said "singular iteration matrix", the
/// complex matrix's squared pivots overflowing). The trapezoidal rule creeps to the step cap
/// at times of order 1e-104, and the message writes them in scientific notation (it wrote
/// them with a hundred zeros, and the steps left with 108 digits).
#[test]
fn a_tolerance_no_step_can_meet_near_t_0_is_reported_as_such() {
    let options = Options {
        max_steps: 20_000,
        ..opts(1e-6, 1e-300)
    };
    let y0 = Spiral::exact(0.0);
    let e = integrate(Method::Radau5, &mut Spiral, 0.0, 1.0, &y0, &options).unwrap_err();
    assert!(
        matches!(e.cause(), Error::StepSizeTooSmall { t, .. } if *t == 0.0),
        "{e}"
    );
    let e = integrate(Method::Trapezoidal, &mut Spiral, 0.0, 1.0, &y0, &options).unwrap_err();
    let message = e.to_string();
    println!("{message}");
    let Error::MaxSteps { t, .. } = *e.cause() else {
        panic!("{message}");
    };
    assert!(
        t < 1e-100 && message.contains(&format!("at t = {t:e}")),
        "{message}"
    );
    assert!(!message.contains("0000000000"), "{message}");
}

/// Fixed steps that the time cannot represent exactly (0.01: `(t + h) - t` differs from `h` in
/// the last bits) are still one step size: the NDF/BDF factorize their iteration matrix at the
/// start, as the order rises to `max_order` and for the last step, which is a different size
/// (measured, printed with `-- --nocapture`: 6 LUs over 200 steps at order 5, 3 at order 2),
/// the trapezoidal rule at the
/// start, from backward Euler to the rule and for the last step (3), TR-BDF2 twice. When every
/// such step counted as a change of step size (commit de153a8), the NDF and BDF factorized on
/// 198 of 200 steps and never left order 2 (their count of constant steps was reset each time),
/// the trapezoidal rule on 199.
#[test]
fn fixed_steps_the_time_rounds_are_one_step_size() {
    let stats = |method: Method, max_order: usize| {
        let o = Options {
            max_order,
            ..opts(1e-13, 1e-15)
        };
        integrate_fixed_step(method, &mut Spiral, 0.0, 2.0, &[1.0, 0.0], 0.01, &o)
            .unwrap_or_else(|e| panic!("{method}: {e}"))
            .stats
    };
    for method in [Method::Ndf, Method::Bdf] {
        for max_order in [2, 5] {
            let s = stats(method, max_order);
            println!("{method}, order {max_order}: {} LUs", s.lus);
            assert!(s.lus <= max_order + 1, "{method}, order {max_order}: {s:?}");
        }
    }
    for method in [Method::Trapezoidal, Method::TrBdf2] {
        let s = stats(method, 5);
        println!("{method}: {} LUs", s.lus);
        assert!(s.lus <= 3, "{method}: {s:?}");
    }
}

/// `y' = y^2`, `y(0) = 1`: the solution `1/(1 - t)` blows up at `t = 1`.
struct BlowUp;

impl OdeSystem for BlowUp {
    fn size(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[0] * y[0];
    }
}

#[test]
fn finite_time_blow_up_ends_with_a_typed_error() {
    for method in Method::ALL {
        let e = integrate(method, &mut BlowUp, 0.0, 2.0, &[1.0], &opts(1e-6, 1e-9))
            .unwrap_err()
            .into_cause();
        assert!(
            matches!(
                e,
                Error::StepSizeTooSmall { .. }
                    | Error::NonFinite { .. }
                    | Error::NewtonFailure { .. }
            ),
            "{method}: {e:?}"
        );
        let t = e.time().unwrap();
        assert!(t > 0.9 && t < 1.1, "{method}: stopped at {t}");
    }
}

/// `y' = 10 y` with an analytic Jacobian.
struct Growth;

impl OdeSystem for Growth {
    fn size(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = 10.0 * y[0];
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut nalgebra::DMatrix<f64>) {
        j[(0, 0)] = 10.0;
    }
}

/// At a fixed step `h = 0.1` BDF's first iteration matrix `1 - h 10` is exactly zero: the
/// error is the singular matrix, as at a variable step, not a Newton failure.
#[test]
fn a_fixed_step_on_a_singular_iteration_matrix_says_so() {
    let e = integrate_fixed_step(
        Method::Bdf,
        &mut Growth,
        0.0,
        1.0,
        &[1.0],
        0.1,
        &opts(1e-6, 1e-9),
    )
    .unwrap_err()
    .into_cause();
    assert!(matches!(e, Error::Singular { .. }), "{e:?}");
}

/// `y' = -sqrt(y)`, defined for `y >= 0` only (NaN below): `y = (1 - t/2)^2`. Counts the
/// evaluations below zero.
#[derive(Default)]
struct SqrtDecay {
    undefined: usize,
}

impl OdeSystem for SqrtDecay {
    fn size(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        self.undefined += usize::from(y[0] < 0.0);
        f[0] = -y[0].sqrt();
    }
}

/// `y' = 1` at `t = 0` and NaN after: no step can be taken.
struct UndefinedAfterStart;

impl OdeSystem for UndefinedAfterStart {
    fn size(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _y: &[f64], f: &mut [f64]) {
        f[0] = if t > 0.0 { f64::NAN } else { 1.0 };
    }
}

/// A first step of 1.9 on `y' = -sqrt(y)` from `y = 1` overshoots below zero, where `F` is NaN
/// (every method evaluates `F` there once): each method retries it smaller, as after a
/// diverging iteration, instead of stopping at `t = 0`, and reaches `y(1.9) = 0.0025` to its
/// tolerance (at rtol 1e-6: within 1e-5). A fixed step of 1.9 cannot be retried: its NaN is
/// the error. A NaN that does not go away with the step (a law undefined from a time on) is
/// still an error naming it: `tests/failures.rs`, `non_finite_rotation_law`.
const T_UNDEFINED: f64 = 1.9;

#[test]
fn a_step_into_where_the_equations_are_undefined_is_retried_smaller() {
    for method in Method::ALL {
        let o = Options {
            initial_step: Some(T_UNDEFINED),
            max_step: Some(T_UNDEFINED),
            ..opts(1e-6, 1e-9)
        };
        let mut sys = SqrtDecay::default();
        let sol = integrate(method, &mut sys, 0.0, T_UNDEFINED, &[1.0], &o)
            .unwrap_or_else(|e| panic!("{method}: {e}"));
        let y = sol.y.last().unwrap()[0];
        let exact = (1.0 - 0.5 * T_UNDEFINED).powi(2);
        assert!(
            (y - exact).abs() < 1e-5,
            "{method}: y = {y} against {exact}"
        );
        // Before, every method stopped at t = 0 with a non-finite right-hand side.
        assert!(
            sys.undefined > 0 && sol.stats.failed > 0,
            "{method}: {:?}",
            sol.stats
        );

        // With a fixed step no smaller step can follow: the value is the error.
        let mut sys = SqrtDecay::default();
        let e = integrate_fixed_step(method, &mut sys, 0.0, T_UNDEFINED, &[1.0], T_UNDEFINED, &o)
            .expect_err("a fixed step into the undefined region");
        assert!(
            matches!(e.cause(), Error::NonFinite { .. }),
            "{method}: {e}"
        );
    }
}

/// Equations undefined from the first instant on: the retries end after a bounded number of
/// attempts (the step-size floor `16 eps |t|` is zero at `t = 0`) with the non-finite value as
/// the error, not with a zero-length step repeated up to the step cap.
#[test]
fn equations_undefined_from_the_start_are_an_error_after_bounded_retries() {
    for method in Method::ALL {
        let e = integrate(
            method,
            &mut UndefinedAfterStart,
            0.0,
            1.0,
            &[0.0],
            &opts(1e-6, 1e-9),
        )
        .expect_err("no step can be taken");
        assert!(
            matches!(e.cause(), Error::NonFinite { .. }),
            "{method}: {e}"
        );
        let stats = e.stats().unwrap();
        assert!(
            stats.steps == 0 && stats.failed <= 100,
            "{method}: {stats:?}"
        );
    }
}

/// A stepper whose step fails stands at the last point it reached: `t()`, `y()`,
/// `interpolate` and `advance_to` at that time give the state of the last accepted step (the
/// failed attempts leave the methods' buffers undefined; NDF/BDF, the trapezoidal rule and
/// TR-BDF2 iterate in the buffer that holds the new point), nothing else is served, and
/// stepping on is an error. Before the first step the stepper serves `y0` at `t0`.
#[test]
fn a_failed_stepper_stands_at_the_last_point_reached() {
    use beam_runtime::solvers::Stepper;
    for method in Method::ALL {
        let mut sys = BlowUp;
        let o = opts(1e-6, 1e-9);
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 2.0, &[1.0], &o).unwrap();
        let mut y = [0.0];
        stepper.interpolate(0.0, &mut y).unwrap();
        assert_eq!(
            (stepper.t(), stepper.y(), y),
            (0.0, &[1.0][..], [1.0]),
            "{method}"
        );
        let (mut t_last, mut y_last) = (0.0, 1.0);
        let e = loop {
            match stepper.step() {
                Ok(t) => (t_last, y_last) = (t, stepper.y()[0]),
                Err(e) => break e,
            }
        };
        assert!(t_last > 0.9 && t_last < 1.1, "{method}: {e}");
        assert_eq!(
            (stepper.t(), stepper.y()[0]),
            (t_last, y_last),
            "{method}: {e}"
        );
        assert_eq!(stepper.t_start(), t_last, "{method}");
        stepper.interpolate(t_last, &mut y).unwrap();
        assert_eq!(y[0], y_last, "{method}");
        assert_eq!(stepper.advance_to(t_last).unwrap()[0], y_last, "{method}");
        assert!(
            stepper.interpolate(0.5 * t_last, &mut y).is_err(),
            "{method}"
        );
        assert!(stepper.step().is_err(), "{method}");
    }
}

/// The error of a failed run keeps the solution up to the failure: for `y' = y^2`, every step
/// up to the blow-up, then the last accepted step, within the tolerance of `1 / (1 - t)` while
/// that is of moderate size (the relative error of a stable-step integration of `y' = y^2` grows
/// like `1 / (1 - t)`; at `y <= 10` a relative 1e-3 is a hundred times the local tolerance
/// 1e-6 times that growth; measured at most 1.8e-4, the NDF's).
#[test]
fn a_failed_run_keeps_the_solution_up_to_the_failure() {
    for method in Method::ALL {
        let e = integrate(method, &mut BlowUp, 0.0, 2.0, &[1.0], &opts(1e-6, 1e-9)).unwrap_err();
        let partial = e.partial().expect("a partial solution");
        assert_eq!(partial.stats, *e.stats().unwrap(), "{method}");
        assert_eq!(partial.t.len(), partial.stats.steps + 1, "{method}");
        assert_eq!(*partial.t.last().unwrap(), e.time().unwrap(), "{method}");
        assert!(partial.t.windows(2).all(|w| w[0] < w[1]), "{method}");
        let mut checked = 0;
        for (t, y) in partial.t.iter().zip(&partial.y) {
            let exact = 1.0 / (1.0 - t);
            if exact <= 10.0 {
                let rel = (y[0] - exact).abs() / exact;
                assert!(rel < 1e-3, "{method}: y({t}) = {} against {exact}", y[0]);
                checked += 1;
            }
        }
        assert!(checked > 10, "{method}: {checked} points checked");
        assert!(e.to_string().contains("the state grew"), "{method}: {e}");
    }
}

/// `s M y' = s F(t, y)`: the same equations with every row scaled by `s` (a constant mass
/// `s I`). The error estimates and hence the steps must not depend on `s`; before the filter of
/// TR-BDF2's estimate multiplied by `M`, `s = 1e-3` made its estimate 1000 times too large.
struct RowScaled<S> {
    inner: S,
    s: f64,
}

impl<S: OdeSystem> OdeSystem for RowScaled<S> {
    fn size(&self) -> usize {
        self.inner.size()
    }
    fn mass_kind(&self) -> MassKind {
        MassKind::Constant
    }
    fn mass(&mut self, _t: f64, _y: &[f64], m: &mut nalgebra::DMatrix<f64>) {
        m.fill(0.0);
        m.fill_diagonal(self.s);
    }
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        self.inner.rhs(t, y, f);
        f.iter_mut().for_each(|v| *v *= self.s);
    }
}

#[test]
fn steps_do_not_depend_on_the_scaling_of_the_equations() {
    let r = Hires::reference();
    for method in Method::IMPLICIT {
        let o = Options {
            rtol: 1e-6,
            atol: test_set_atol(r.name, 1e-6),
            ..Default::default()
        };
        let plain = integrate(
            method,
            &mut Hires {
                analytic_jacobian: false,
            },
            r.t0,
            r.tf,
            &r.y0,
            &o,
        )
        .unwrap();
        // A power of two keeps the scaled arithmetic exact up to the solves with M.
        let mut scaled = RowScaled {
            inner: Hires {
                analytic_jacobian: false,
            },
            s: 1.0 / 1024.0,
        };
        let sol = integrate(method, &mut scaled, r.t0, r.tf, &r.y0, &o).unwrap();
        let (a, b) = (plain.stats.steps as f64, sol.stats.steps as f64);
        assert!(
            (a - b).abs() <= 0.02 * a,
            "{method}: {a} steps for y' = F, {b} for M y' = M F"
        );
        assert!(r.scd(last(&sol)) >= 4.0, "{method}: {}", r.scd(last(&sol)));
    }
}

/// The heat equation on 200 interior nodes (a real spectrum down to about -1.6e5) with the NDF
/// at rtol 1e-7, atol 1e-10 over `[0, 0.1]`: the order control reaches orders 3-5, since the
/// stability-limit mechanism finds no eigenvalue near the imaginary axis to cap them for
/// (measured: 95 steps, as with the mechanism off; 536 steps with 132 order caps when every
/// system above 64 states was bounded by its spectral radius, which the examination of the
/// iteration matrix now uses only where it finds eigenvalues near the axis). The final state agrees with the
/// eigenvector solution of the semi-discrete system to 10 rtol relative to its peak: the
/// problem is contractive, so the global error stays of the size of the local errors the
/// control admits (measured 3.7e-8 relative).
#[test]
fn heat_equation_runs_at_high_order_with_the_stability_mechanism_on() {
    let mut heat = Heat::new(200);
    let y0 = heat.y0();
    let o = Options {
        rtol: 1e-7,
        atol: AbsTol::Scalar(1e-10),
        ..Default::default()
    };
    let sol = integrate(Method::Ndf, &mut heat, 0.0, 0.1, &y0, &o).unwrap();
    let off = integrate(
        Method::Ndf,
        &mut heat,
        0.0,
        0.1,
        &y0,
        &Options {
            stability_detection: false,
            ..o.clone()
        },
    )
    .unwrap();
    let exact = heat.exact(0.1);
    let e = max_err(last(&sol), &exact);
    let peak = exact.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    eprintln!(
        "heat: {} steps (without detection {}), order caps {}, error {e:.3e} of {peak:.3e}",
        sol.stats.steps, off.stats.steps, sol.stats.order_caps
    );
    assert!(sol.stats.steps <= 120, "{} steps", sol.stats.steps);
    assert_eq!(sol.stats.order_caps, 0);
    assert_eq!(sol.stats.steps, off.stats.steps);
    assert!(e <= 10.0 * o.rtol * peak, "error {e:.3e} of {peak:.3e}");
}

/// A spent wall-clock budget ends the run as the step cap does, with a typed error that keeps
/// the solution so far (here: a budget of zero stops every method before its first step).
#[test]
fn a_spent_wall_clock_budget_is_a_typed_error() {
    let r = Hires::reference();
    for method in Method::ALL {
        let o = Options {
            max_wall_time: Some(std::time::Duration::ZERO),
            ..opts(1e-6, 1e-10)
        };
        let mut sys = Hires {
            analytic_jacobian: true,
        };
        let e = integrate(method, &mut sys, r.t0, r.tf, &r.y0, &o).unwrap_err();
        assert!(
            matches!(e.cause(), Error::WallClock { t, .. } if *t == r.t0),
            "{method}: {e}"
        );
        assert_eq!(e.stats().unwrap().steps, 0, "{method}");
        let partial = e.partial().unwrap();
        assert_eq!(partial.t, [r.t0], "{method}");
        assert_eq!(partial.y.len(), 1, "{method}");
        assert_eq!(partial.y[0], r.y0, "{method}");
        assert!(e.to_string().contains("wall-clock budget"), "{e}");
    }
}

/// Event functions on the spiral `e^(-t/2) (cos t, sin t)`: the crossings of `y0` (either
/// direction) at `pi/2 + k pi`, of `y1` upwards at `2 pi` only, and a terminal event where `y1`
/// falls through zero at `pi`, which ends the run there. Each crossing is the root of the
/// interpolant (`g` of the reported state vanishes to rounding), so it is off the exact one by
/// the interpolated state's error over the slope of `g`, `|g'| = e^(-t/2)` at every crossing
/// (measured: at most 2e-7 s, the NDF's at `5 pi / 2`), and within 1e-6 s of it: the
/// interpolants' error at rtol 1e-8 over that slope, with a margin.
#[test]
fn events_are_located_at_the_analytic_crossings() {
    use beam_runtime::solvers::{integrate_with_events, Direction, Event};
    use std::f64::consts::PI;
    for method in Method::ALL {
        let events = vec![
            Event::new(|_, y: &[f64]| y[0]),
            Event::new(|_, y: &[f64]| y[1]).direction(Direction::Rising),
        ];
        let o = opts(1e-8, 1e-10);
        let y0 = Spiral::exact(0.0);
        let sol = integrate_with_events(method, &mut Spiral, 0.0, 10.0, &y0, &o, events).unwrap();
        let expected = [(0, 0.5 * PI), (0, 1.5 * PI), (0, 2.5 * PI), (1, 2.0 * PI)];
        let mut expected = expected.to_vec();
        expected.sort_by(|a, b| a.1.total_cmp(&b.1));
        assert_eq!(
            sol.events.len(),
            expected.len(),
            "{method}: {:?}",
            sol.events
        );
        for (hit, (index, t)) in sol.events.iter().zip(&expected) {
            assert_eq!(hit.index, *index, "{method}");
            assert!(
                hit.y[*index].abs() < 1e-13,
                "{method}: g = {}",
                hit.y[*index]
            );
            let bound = 1.1 * max_err(&hit.y, &Spiral::exact(hit.t)) / (-0.5 * t).exp() + 1e-12;
            assert!(
                (hit.t - t).abs() <= bound.min(1e-6),
                "{method}: {} against {t} (bound {bound:e})",
                hit.t
            );
        }
        assert_eq!(*sol.t.last().unwrap(), 10.0);

        let stop = Event::new(|_, y: &[f64]| y[1])
            .direction(Direction::Falling)
            .terminal();
        let sol =
            integrate_with_events(method, &mut Spiral, 0.0, 10.0, &y0, &o, vec![stop]).unwrap();
        assert_eq!(sol.events.len(), 1, "{method}");
        let hit = &sol.events[0];
        let bound = 1.1 * max_err(&hit.y, &Spiral::exact(hit.t)) / (-0.5 * PI).exp() + 1e-12;
        assert!(
            (hit.t - PI).abs() <= bound.min(1e-6),
            "{method}: {} (bound {bound:e})",
            hit.t
        );
        assert_eq!(*sol.t.last().unwrap(), hit.t);
        assert_eq!(sol.y.last().unwrap(), &hit.y);
        assert!(sol.t.iter().all(|&t| t <= hit.t));
    }
}

/// `q'' = -q` over `m` coordinates written in band form with the band `(w, w)` and `border`
/// dense leading coordinates (all of them zero off the diagonal: the band is what the system
/// declares, not what it fills).
struct DeclaredBand {
    m: usize,
    w: usize,
    border: usize,
}

impl OdeSystem for DeclaredBand {
    fn size(&self) -> usize {
        2 * self.m
    }
    fn mass_kind(&self) -> MassKind {
        MassKind::Constant
    }
    fn mass(&mut self, _t: f64, _y: &[f64], mass: &mut nalgebra::DMatrix<f64>) {
        mass.fill_with_identity();
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        let m = self.m;
        f[..m].copy_from_slice(&y[m..]);
        for i in 0..m {
            f[m + i] = -y[i];
        }
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], jac: &mut nalgebra::DMatrix<f64>) {
        jac.fill(0.0);
        for i in 0..self.m {
            jac[(i, self.m + i)] = 1.0;
            jac[(self.m + i, i)] = -1.0;
        }
    }
    fn second_order(&self) -> Option<beam_runtime::SecondOrder> {
        Some(beam_runtime::SecondOrder {
            coordinates: self.m,
        })
    }
    fn band_widths(&self) -> Option<(usize, usize)> {
        Some((self.w, self.w))
    }
    fn band_border(&self) -> usize {
        self.border
    }
    fn jacobian_bands(
        &mut self,
        _t: f64,
        _y: &[f64],
        jq: &mut beam_runtime::BandMatrix,
        _jv: &mut beam_runtime::BandMatrix,
    ) {
        for i in 0..self.m {
            jq.set(i, i, -1.0);
        }
    }
    fn mass_band(&mut self, _t: f64, _y: &[f64], mass: &mut beam_runtime::BandMatrix) {
        for i in 0..self.m {
            mass.set(i, i, 1.0);
        }
    }
}

/// A band too wide for band LU to pay (12 either side of 40 coordinates), with and without a
/// border, is integrated in the dense form: it panicked, the banded Newton matrix left unset
/// (an index out of bounds, or the bordered layout's assertion). A narrow band with a border
/// and a constant mass is integrated in band form: its mass products read an empty band (the
/// bordered factorization was filled, the band they use not), and the step size collapsed.
#[test]
fn a_declared_band_too_wide_to_pay_is_integrated_dense() {
    for (w, border) in [(12, 0), (12, 1), (3, 0), (3, 1)] {
        for method in Method::ALL {
            if method == Method::Dopri5 {
                continue;
            }
            let mut sys = DeclaredBand { m: 40, w, border };
            let mut o = opts(1e-8, 1e-10);
            o.max_steps = 20_000;
            let y0: Vec<f64> = (0..80).map(|i| if i < 40 { 1.0 } else { 0.0 }).collect();
            let sol = integrate(method, &mut sys, 0.0, 1.0, &y0, &o)
                .unwrap_or_else(|e| panic!("{method}, band {w}, border {border}: {e}"));
            let exact = 1f64.cos();
            let err = last(&sol)[..40]
                .iter()
                .fold(0.0f64, |e, q| e.max((q - exact).abs()));
            assert!(err < 1e-5, "{method}, band {w}, border {border}: {err:.1e}");
        }
    }
}

/// The NDF's error constants against the BDF's, the published figures: with equal fixed steps
/// on a linear problem the global errors of the two are in the ratio of their local error
/// constants, `(kappa_k gamma_k + 1/(k + 1)) / (1/(k + 1))` with `gamma_k = sum_{j<=k} 1/j` and
/// `ode15s`'s `kappa = -0.1850, -1/9` (Shampine & Reichelt 1997): 0.630 at order 1 and 0.500
/// at order 2. On the spiral over `[0, 40]` with `h = 0.01` the start at order 1 (for order 2)
/// adds some `C_1 / (C_2 T) = 4 %` to the error: checked within 10 % (measured 0.648 and
/// 0.498). A formula that ignored
/// `kappa` gives a ratio of 1, and every accuracy and order test passes with it.
#[test]
fn ndf_error_constants_are_klopfensteins() {
    let tf = 40.0;
    let n = 4000;
    let exact = Spiral::exact(tf);
    for (k, kappa) in [(1usize, -0.1850), (2, -1.0 / 9.0)] {
        let o = Options {
            rtol: 1e-13,
            atol: AbsTol::Scalar(1e-15),
            max_order: k,
            ..Default::default()
        };
        let error = |method| {
            let sol =
                integrate_fixed_step(method, &mut Spiral, 0.0, tf, &[1.0, 0.0], tf / n as f64, &o)
                    .unwrap();
            max_err(last(&sol), &exact)
        };
        let ratio = error(Method::Ndf) / error(Method::Bdf);
        let gamma: f64 = (1..=k).map(|j| 1.0 / j as f64).sum();
        let bdf = 1.0 / (k as f64 + 1.0);
        let expected = (kappa * gamma + bdf) / bdf;
        println!("order {k}: NDF / BDF error {ratio:.4}, error constants {expected:.4}");
        assert!(
            (ratio / expected - 1.0).abs() < 0.1,
            "order {k}: {ratio:.4} against {expected:.4}"
        );
    }
}

/// The interpolants converge at their orders: fixed steps of `h = 2 / n` on `y' = -2 t y^2`
/// (nonlinear, so that no order is gained by linearity) with the outputs at the middle of
/// every step, the largest error there falls with `h` at least at the dense output's order:
/// the NDF/BDF family at order 2 and the second-order one-step methods 2, Radau IIA's
/// collocation polynomial of degree 3 4, Dormand-Prince's continuous extension 4 (measured
/// 1.91, 1.91, 1.95, 1.98, 3.79 and 4.96). A linear interpolant between the step ends would
/// give 2 at most: the check tells Radau IIA's and Dormand-Prince's outputs from it, and for
/// the second-order methods rules out an output of lower order (held values, order 1), not a
/// linear one. Least-squares slope over `n, 2n, 4n, 8n`, at least the order less 0.3.
#[test]
fn interpolants_converge_at_their_orders() {
    let tf = 2.0;
    for (method, max_order, order, counts) in [
        (Method::Ndf, 2, 2.0, [40, 80, 160, 320]),
        (Method::Bdf, 2, 2.0, [40, 80, 160, 320]),
        (Method::Trapezoidal, 2, 2.0, [20, 40, 80, 160]),
        (Method::TrBdf2, 2, 2.0, [20, 40, 80, 160]),
        (Method::Radau5, 5, 4.0, [8, 16, 32, 64]),
        (Method::Dopri5, 5, 4.0, [16, 32, 64, 128]),
    ] {
        let (mut xs, mut ys) = (Vec::new(), Vec::new());
        for n in counts {
            let h = tf / n as f64;
            let mids: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * h).collect();
            let o = Options {
                rtol: 1e-13,
                atol: AbsTol::Scalar(1e-15),
                max_order,
                output_times: Some(mids.clone()),
                ..Default::default()
            };
            let sol = integrate_fixed_step(method, &mut Logistic, 0.0, tf, &[1.0], h, &o).unwrap();
            let e = mids
                .iter()
                .zip(&sol.y)
                .map(|(t, y)| max_err(y, &Logistic::exact(*t)))
                .fold(0.0, f64::max);
            xs.push(h.ln());
            ys.push(e.ln());
        }
        let p = slope(&xs, &ys);
        println!("{method}: interpolated outputs converge at order {p:.2}");
        assert!(p > order - 0.3, "{method}: order {p:.2}, expected {order}");
    }
}

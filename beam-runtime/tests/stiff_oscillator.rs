//! The stability-limit mechanism of the NDF/BDF family on the slowly forced stiff oscillator
//! `x'' + 2 zeta w x' + w^2 x = w^2 sin t`, `w = 1e3`, `t` in `[0, 10]`, started on the forced
//! response (the 1000 rad/s mode is not excited), `atol = rtol`.
//!
//! Measured steps (NDF / BDF, `max_order` 5 unless noted), with the default propagated error
//! estimate ([`Options::propagated_estimate`]):
//!
//! | zeta | rtol | order 2 | order 5, no detection | order 5, detection |
//! |---|---|---|---|---|
//! | 0 | 1e-3 | 167 / 222 | 61 / 16935 | 61 / 87 |
//! | 0 | 1e-4 | 505 / 668 | 95 / 11821 | 95 / 118 |
//! | 0 | 1e-5 | 1473 / 1992 | 138 / 153 | 138 / 152 |
//! | 1e-4 | 1e-3 | 167 / 222 | 61 / 16681 | 61 / 87 |
//! | 1e-4 | 1e-4 | 505 / 668 | 95 / 11543 | 95 / 118 |
//!
//! and with `ode15s`'s estimate (`propagated_estimate: false`):
//!
//! | zeta | rtol | order 2 | order 5, no detection | order 5, detection |
//! |---|---|---|---|---|
//! | 0 | 1e-3 | 507 / 828 | 705 / 853 | 672 / 918 |
//! | 0 | 1e-4 | 2816 / 6402 | 25832 / 22625 | 1486 / 1893 |
//! | 0 | 1e-5 | 13498 / 17520 | 25768 / 26602 | 13516 / 16078 |
//! | 1e-4 | 1e-3 | 673 / 744 | 726 / 855 | 676 / 554 |
//! | 1e-4 | 1e-4 | 3204 / 5175 | 25953 / 3032 | 2626 / 1976 |
//!
//! With `ode15s`'s estimate every variant, order 2 included, ends up following the fast mode at
//! rtol 1e-5 (13,000-27,000 steps), and less accurately than the propagated estimate does in
//! a tenth of the steps: the fast mode's error is then the estimate's making, not the
//! solution's. BDF5 without the stability mechanism crawls either way (unstable steps on the
//! imaginary axis); the NDF with the propagated estimate chooses orders 1 and 2 at the large
//! steps on its own, where the mechanism has nothing left to do.

use beam_runtime::solvers::test_problems::StiffOscillator;
use beam_runtime::{integrate, AbsTol, Method, Options, Stats};

/// Statistics and final errors in `x` and `x'` of one run (the final error in `x` checked).
fn run_with(
    method: Method,
    zeta: f64,
    rtol: f64,
    max_order: usize,
    detection: bool,
    propagated: bool,
) -> (Stats, f64, f64) {
    let mut sys = StiffOscillator { w: 1e3, zeta };
    let y0 = sys.y0();
    let o = Options {
        rtol,
        atol: AbsTol::Scalar(rtol),
        max_order,
        stability_detection: detection,
        propagated_estimate: propagated,
        max_steps: 200_000,
        ..Default::default()
    };
    let sol = integrate(method, &mut sys, 0.0, 10.0, &y0, &o).unwrap();
    let exact = sys.exact(10.0);
    let last = sol.y.last().unwrap();
    let e = (last[0] - exact[0]).abs();
    assert!(e < 1e-3, "{method} zeta={zeta} rtol={rtol}: error {e}");
    (sol.stats, e, (last[1] - exact[1]).abs())
}

fn run(method: Method, zeta: f64, rtol: f64, max_order: usize, detection: bool) -> Stats {
    run_with(method, zeta, rtol, max_order, detection, true).0
}

#[test]
fn order_caps_keep_order_five_near_the_order_two_cost() {
    for method in [Method::Ndf, Method::Bdf] {
        for zeta in [0.0, 1e-4] {
            for rtol in [1e-3, 1e-4] {
                let two = run(method, zeta, rtol, 2, true);
                let five = run(method, zeta, rtol, 5, true);
                assert_eq!(two.order_caps, 0, "order 2 is never capped");
                assert!(
                    five.steps <= 3000 && five.steps as f64 <= 1.5 * two.steps as f64,
                    "{method} zeta={zeta} rtol={rtol}: order 5 with detection {} steps, order 2 {}",
                    five.steps,
                    two.steps
                );
            }
        }
    }
}

#[test]
fn without_detection_bdf5_crawls() {
    for rtol in [1e-3, 1e-4] {
        let with = run(Method::Bdf, 0.0, rtol, 5, true);
        let without = run(Method::Bdf, 0.0, rtol, 5, false);
        assert!(with.order_caps > 0, "rtol {rtol}: the mechanism fired");
        assert_eq!(without.order_caps, 0);
        assert!(
            without.steps >= 50 * with.steps && without.steps > 10_000,
            "rtol {rtol}: {} steps without detection, {} with",
            without.steps,
            with.steps
        );
    }
    // With ode15s's estimate the NDF crawls too.
    for zeta in [0.0, 1e-4] {
        let with = run_with(Method::Ndf, zeta, 1e-4, 5, true, false).0;
        let without = run_with(Method::Ndf, zeta, 1e-4, 5, false, false).0;
        assert!(with.order_caps > 0);
        assert!(
            without.steps >= 5 * with.steps && without.steps > 15_000,
            "zeta {zeta}: {} steps without detection, {} with",
            without.steps,
            with.steps
        );
    }
}

#[test]
fn the_propagated_estimate_does_not_follow_the_damped_fast_mode() {
    // At rtol 1e-5 ode15s's estimate makes order 2 follow the 1000 rad/s mode; the
    // propagated estimate takes a fraction of the steps and ends closer to the exact
    // solution in both x and x'.
    for method in [Method::Ndf, Method::Bdf] {
        let (raw, raw_x, raw_v) = run_with(method, 0.0, 1e-5, 2, true, false);
        let (prop, prop_x, prop_v) = run_with(method, 0.0, 1e-5, 2, true, true);
        assert!(raw.steps > 10_000, "{method}: {raw:?}");
        assert!(5 * prop.steps <= raw.steps, "{method}: {prop:?} vs {raw:?}");
        assert!(
            prop_x <= raw_x && prop_v <= raw_v && prop_x < 1e-7,
            "{method}: errors {prop_x:e} {prop_v:e} against {raw_x:e} {raw_v:e}"
        );
    }
}

#[test]
fn detection_is_silent_without_oscillatory_modes() {
    use beam_runtime::solvers::test_problems::{stiff_test_set, test_set_atol};
    for (mut sys, r) in stiff_test_set(true) {
        let o = Options {
            rtol: 1e-6,
            atol: test_set_atol(r.name, 1e-6),
            ..Default::default()
        };
        let s = integrate(Method::Ndf, &mut &mut *sys, r.t0, r.tf, &r.y0, &o)
            .unwrap()
            .stats;
        if r.name != "vdpol" && r.name != "orego" {
            assert_eq!(s.order_caps, 0, "{}: {s:?}", r.name);
        }
    }
}

/// Forty copies of the undamped oscillator in one first-order system of 80 states, ordered
/// `(x_1, x_1', x_2, x_2', ...)` so that no second-order structure is declared or detected:
/// above 64 states the mechanism works from Ritz values, which an Arnoldi process closing on
/// the two distinct eigenvalues `+-1000 i` gives exactly, so the system runs as the single
/// oscillator does (BDF order 5 at rtol 1e-4: 118 steps; without the mechanism it crawls).
struct Copies(StiffOscillator, usize);

impl beam_runtime::OdeSystem for Copies {
    fn size(&self) -> usize {
        2 * self.1
    }
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        for (yj, fj) in y.chunks_exact(2).zip(f.chunks_exact_mut(2)) {
            self.0.rhs(t, yj, fj);
        }
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian(&mut self, t: f64, y: &[f64], j: &mut beam_runtime::__nalgebra::DMatrix<f64>) {
        let mut block = beam_runtime::__nalgebra::DMatrix::zeros(2, 2);
        self.0.jacobian(t, &y[..2], &mut block);
        j.fill(0.0);
        for b in 0..self.1 {
            j.view_mut((2 * b, 2 * b), (2, 2)).copy_from(&block);
        }
    }
}

#[test]
fn a_large_system_of_identical_modes_is_capped_as_one_mode() {
    use beam_runtime::OdeSystem;
    for method in [Method::Ndf, Method::Bdf] {
        let one = run(method, 0.0, 1e-4, 5, true);
        let osc = StiffOscillator { w: 1e3, zeta: 0.0 };
        let y0: Vec<f64> = (0..40).flat_map(|_| osc.y0()).collect();
        let mut sys = Copies(osc, 40);
        assert_eq!(sys.size(), 80);
        let o = Options {
            rtol: 1e-4,
            atol: AbsTol::Scalar(1e-4),
            max_order: 5,
            max_steps: 200_000,
            ..Default::default()
        };
        let many = integrate(method, &mut sys, 0.0, 10.0, &y0, &o).unwrap();
        assert_eq!(many.stats.steps, one.steps, "{method}");
        assert_eq!(many.stats.order_caps, one.order_caps, "{method}");
    }
}

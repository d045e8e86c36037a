//! The stability-limit mechanism of the NDF/BDF family on the slowly forced stiff oscillator
//! `x'' + 2 zeta w x' + w^2 x = w^2 sin t`, `w = 1e3`, `t` in `[0, 10]`, started on the forced
//! response (the 1000 rad/s mode is not excited), `atol = rtol`.
//!
//! Measured steps (NDF / BDF, `max_order` 5 unless noted; `print_the_measurements` prints them
//! in a release build), with the default propagated error estimate
//! ([`Options::propagated_estimate`]):
//!
//! | zeta | rtol | order 2 | order 5, no detection | order 5, detection |
//! |---|---|---|---|---|
//! | 0 | 1e-3 | 167 / 222 | 61 / 16998 | 61 / 87 |
//! | 0 | 1e-4 | 505 / 668 | 95 / 11759 | 95 / 118 |
//! | 0 | 1e-5 | 1473 / 1992 | 138 / 153 | 138 / 152 |
//! | 1e-4 | 1e-3 | 167 / 222 | 61 / 16830 | 61 / 87 |
//! | 1e-4 | 1e-4 | 505 / 668 | 95 / 11839 | 95 / 118 |
//!
//! and with `ode15s`'s estimate (`propagated_estimate: false`):
//!
//! | zeta | rtol | order 2 | order 5, no detection | order 5, detection |
//! |---|---|---|---|---|
//! | 0 | 1e-3 | 507 / 828 | 705 / 853 | 676 / 894 |
//! | 0 | 1e-4 | 1988 / 6378 | 25844 / 4018 | 1099 / 3332 |
//! | 0 | 1e-5 | 13697 / 13284 | 25684 / 25855 | 13743 / 18379 |
//! | 1e-4 | 1e-3 | 673 / 744 | 726 / 855 | 676 / 741 |
//! | 1e-4 | 1e-4 | 2393 / 4606 | 25883 / 3050 | 2050 / 3647 |
//!
//! With `ode15s`'s estimate every variant, order 2 included, ends up following the fast mode at
//! rtol 1e-5 (13,000-27,000 steps), and less accurately than the propagated estimate does in
//! a tenth of the steps: the fast mode's error is then the estimate's making, not the
//! solution's. BDF5 without the stability mechanism crawls either way (unstable steps on the
//! imaginary axis); the NDF with the propagated estimate chooses orders 1 and 2 at the large
//! steps on its own, where the mechanism has nothing left to do.

use beam_runtime::solvers::test_problems::StiffOscillator;
use beam_runtime::{integrate, AbsTol, Error, Method, Options, Solution, Stats};

/// One run on `[0, 10]` with `atol = rtol` and a step cap of 200,000.
fn solve(
    method: Method,
    zeta: f64,
    rtol: f64,
    max_order: usize,
    detection: bool,
    propagated: bool,
) -> Result<Solution, Error> {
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
    integrate(method, &mut sys, 0.0, 10.0, &y0, &o)
}

/// Statistics and final errors in `x` and `x'` of one run (the final error in `x` checked).
fn run_with(
    method: Method,
    zeta: f64,
    rtol: f64,
    max_order: usize,
    detection: bool,
    propagated: bool,
) -> (Stats, f64, f64) {
    let sol = solve(method, zeta, rtol, max_order, detection, propagated).unwrap();
    let exact = StiffOscillator { w: 1e3, zeta }.exact(10.0);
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
/// `(x_1, x_1', x_2, x_2', ...)`: above 64 states the mechanism examines the Ritz values of the
/// iteration matrix, which an Arnoldi process closing on the two distinct eigenvalues
/// `+-1000 i` gives exactly, so the system runs as the single oscillator does (BDF order 5 at
/// rtol 1e-4: 118 steps; without the mechanism it crawls).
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

/// Forty oscillators `x_j'' + 2 zeta_j w_j x_j' + w_j^2 x_j = w_j^2 sin t`, `w_j` from 1.1 to
/// 8900 rad/s evenly on a log scale, in one system of 80 states, started on the forced response.
/// Ordered `(x_1, ..., x_40, x_1', ..., x_40')`, the integrator recognises it as second order
/// (the Jacobian's upper blocks are `[0 I]`, the mass is the identity); interleaved,
/// `(x_1, x_1', x_2, ...)`, it does not.
struct Oscillators {
    modes: Vec<StiffOscillator>,
    interleaved: bool,
}

impl Oscillators {
    fn new(zeta: impl Fn(usize) -> f64, interleaved: bool) -> Self {
        let modes = (0..40)
            .map(|j| StiffOscillator {
                w: 10f64.powf((j as f64 + 0.5) / 10.0),
                zeta: zeta(j),
            })
            .collect();
        Oscillators { modes, interleaved }
    }

    /// Where `x_j` (`d = 0`) and `x_j'` (`d = 1`) are in the state.
    fn index(&self, j: usize, d: usize) -> usize {
        if self.interleaved {
            2 * j + d
        } else {
            d * self.modes.len() + j
        }
    }

    /// The state from `(x_j, x_j')` of every mode.
    fn gather(&self, per_mode: impl Fn(&StiffOscillator) -> Vec<f64>) -> Vec<f64> {
        let mut y = vec![0.0; 2 * self.modes.len()];
        for (j, mode) in self.modes.iter().enumerate() {
            let p = per_mode(mode);
            (y[self.index(j, 0)], y[self.index(j, 1)]) = (p[0], p[1]);
        }
        y
    }
}

impl beam_runtime::OdeSystem for Oscillators {
    fn size(&self) -> usize {
        2 * self.modes.len()
    }
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        for j in 0..self.modes.len() {
            let (q, v) = (self.index(j, 0), self.index(j, 1));
            let mut fj = [0.0; 2];
            self.modes[j].rhs(t, &[y[q], y[v]], &mut fj);
            (f[q], f[v]) = (fj[0], fj[1]);
        }
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut beam_runtime::__nalgebra::DMatrix<f64>) {
        let mut block = beam_runtime::__nalgebra::DMatrix::zeros(2, 2);
        jac.fill(0.0);
        for j in 0..self.modes.len() {
            let at = [self.index(j, 0), self.index(j, 1)];
            self.modes[j].jacobian(t, &[y[at[0]], y[at[1]]], &mut block);
            for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                jac[(at[r], at[c])] = block[(r, c)];
            }
        }
    }
}

/// Statistics and the largest final error of `sys` at rtol = atol = 1e-6 up to order
/// `max_order`, `t` in `[0, 10]`, with a step cap of 200,000.
fn try_oscillators(
    method: Method,
    sys: &mut Oscillators,
    max_order: usize,
    detection: bool,
) -> Result<(Stats, f64), Error> {
    let y0 = sys.gather(|m| m.y0());
    let o = Options {
        rtol: 1e-6,
        atol: AbsTol::Scalar(1e-6),
        max_order,
        stability_detection: detection,
        max_steps: 200_000,
        ..Default::default()
    };
    let sol = integrate(method, &mut *sys, 0.0, 10.0, &y0, &o)?;
    let exact = sys.gather(|m| m.exact(10.0));
    let last = sol.y.last().unwrap();
    let e = last
        .iter()
        .zip(&exact)
        .fold(0.0_f64, |e, (a, b)| e.max((a - b).abs()));
    Ok((sol.stats, e))
}

/// [`try_oscillators`], which must succeed.
fn run_oscillators(
    method: Method,
    sys: &mut Oscillators,
    max_order: usize,
    detection: bool,
) -> (Stats, f64) {
    try_oscillators(method, sys, max_order, detection).unwrap()
}

#[test]
fn a_large_overdamped_structure_runs_uncapped() {
    // zeta = 5 for every mode: a real spectrum, -w_j (zeta +- sqrt(zeta^2 - 1)) down to about
    // -9e4, so no order needs a cap, and the run takes the steps it takes without the mechanism
    // (which adds only the examination's solves). Measured (NDF / BDF): 201 / 207 steps in
    // either layout; before the examination through the iteration matrix, the spectral-radius
    // bound of second-order systems capped every step from the first ones on (4409 / 5703
    // steps with this test's system at commit 03d72c1).
    let path = |s: &Stats| (s.steps, s.failed, s.fevals, s.jacobians, s.lus);
    for method in [Method::Ndf, Method::Bdf] {
        for interleaved in [false, true] {
            let mut sys = Oscillators::new(|_| 5.0, interleaved);
            let (off, _) = run_oscillators(method, &mut sys, 5, false);
            let (on, e) = run_oscillators(method, &mut sys, 5, true);
            assert_eq!(on.order_caps, 0, "{method} {interleaved}: {on:?}");
            assert_eq!(path(&on), path(&off), "{method} {interleaved}");
            assert!(e < 1e-6, "{method} {interleaved}: error {e:e}");
        }
    }
}

#[test]
fn a_lightly_damped_mode_among_overdamped_ones_is_found() {
    // zeta = 5 except zeta = 1e-4 for the mode at 112 rad/s, which lies inside the range of
    // the real spectrum, where Ritz values of `M^-1 J` itself (this mechanism's former choice
    // for systems without second-order structure) do not see it. Measured (NDF / BDF): with
    // the mechanism 3722 / 4863 steps and final errors 9.0e-7 / 8.5e-7; without, the orders
    // 3-5 go unstable on that mode, 2686 / 2596 steps with errors 2.6e-4 / 2.4e-5.
    let zeta = |j| if j == 20 { 1e-4 } else { 5.0 };
    for method in [Method::Ndf, Method::Bdf] {
        let (_, e_off) = run_oscillators(method, &mut Oscillators::new(zeta, false), 5, false);
        for interleaved in [false, true] {
            let mut sys = Oscillators::new(zeta, interleaved);
            let (on, e) = run_oscillators(method, &mut sys, 5, true);
            assert!(
                on.order_caps > 0 && e < 2e-6 && e_off > 2e-6,
                "{method} {interleaved}: {on:?}, error {e:e} ({e_off:e} without)"
            );
        }
    }
}

#[test]
fn a_large_undamped_structure_runs_as_at_order_two() {
    // Every mode undamped: the spectrum lies along the imaginary axis from 1.1 to 8900 rad/s,
    // more eigenvalues than Arnoldi steps, so the spectral radius bounds it and every order
    // above 2 is refused: the run is the order-2 run (a refused increase takes the order-2
    // run's own choice). Measured: NDF 4871 steps, BDF 6427 (without the mechanism orders 3-5
    // crawl into the step cap; `print_the_measurements`).
    let path = |s: &Stats| (s.steps, s.failed, s.fevals, s.jacobians, s.lus);
    for method in [Method::Ndf, Method::Bdf] {
        let mut sys = Oscillators::new(|_| 0.0, false);
        let (two, e_two) = run_oscillators(method, &mut sys, 2, true);
        let (five, e_five) = run_oscillators(method, &mut sys, 5, true);
        assert_eq!(path(&five), path(&two), "{method}");
        assert_eq!(e_five, e_two, "{method}");
    }
}

/// Prints the measurements the comments of this file quote (release build):
/// `cargo test --release -p beam-runtime --test stiff_oscillator -- --ignored --nocapture`.
#[test]
#[ignore = "measurements for the comments; run on demand"]
fn print_the_measurements() {
    // The tables at the top: steps of the single stiff oscillator.
    for propagated in [true, false] {
        println!("propagated estimate: {propagated}");
        for (zeta, rtol) in [
            (0.0, 1e-3),
            (0.0, 1e-4),
            (0.0, 1e-5),
            (1e-4, 1e-3),
            (1e-4, 1e-4),
        ] {
            let mut row = format!("| {zeta} | {rtol:e} |");
            for (max_order, detection) in [(2, true), (5, false), (5, true)] {
                let steps = [Method::Ndf, Method::Bdf].map(|method| {
                    solve(method, zeta, rtol, max_order, detection, propagated)
                        .map_or("cap".to_string(), |s| s.stats.steps.to_string())
                });
                row += &format!(" {} / {} |", steps[0], steps[1]);
            }
            println!("{row}");
        }
    }
    // The 40 oscillators: with and without the mechanism (to a step cap of 200,000).
    type Damping = fn(usize) -> f64;
    let cases: [(&str, Damping); 3] = [
        ("overdamped", |_| 5.0),
        ("one light mode", |j| if j == 20 { 1e-4 } else { 5.0 }),
        ("undamped", |_| 0.0),
    ];
    for (name, zeta) in cases {
        for method in [Method::Ndf, Method::Bdf] {
            for detection in [true, false] {
                let mut sys = Oscillators::new(zeta, false);
                match try_oscillators(method, &mut sys, 5, detection) {
                    Ok((stats, e)) => println!(
                        "{name}, {method}, detection {detection}: {stats:?}, error {e:.2e}"
                    ),
                    Err(e) => println!(
                        "{name}, {method}, detection {detection}: stopped at t = {:?}",
                        e.time()
                    ),
                }
            }
        }
    }
}

//! The stepping API (`Stepper`, `Simulator::stepper`) against whole runs, and changes of the
//! system between steps.
//!
//! - Advancing to a sequence of times gives the states of one run with those output times
//!   exactly (bit for bit) and the same statistics: `integrate` is the same stepper driven to
//!   `tf`, and both serve a time from the same interpolant of the same step, so no tolerance
//!   is needed. The implicit methods on VDPOL (identity mass, finite-difference Jacobian; it is
//!   too stiff for Dormand-Prince), every method on the spiral with a state-dependent mass, and
//!   the 4-element benchmark beam through the builder.
//! - `step()` repeated reproduces a run's every-step output (times and states) and statistics.
//! - A change between steps takes effect: the decay `y' = -a y` whose rate is changed after
//!   the step that passes `t = 1`, and at exactly `t = 1` (`stop_at`), against the closed
//!   form, every method; a free-hub beam whose constant hub torque
//!   is changed at `t = 0.5` against the angular momentum the torque impulse gives (the
//!   momentum balance `dL/dt = tau` of FORMULATION.md §4, independent of the integrator).
//! - Events watched by a stepper are the run's events: the same crossings bit for bit, every
//!   method on the spiral; a terminal event ends the stepping at its crossing, where the
//!   stepper then stands, as the run ends there; an event added during the stepping counts
//!   from there on; the builder's events come with its stepper.
//! - Misuse is a typed error: stepping past `tf` or past a terminal event, advancing to a time
//!   before the last step, an event function that is not finite.
//! - Stops at sample times summed up (`t += 0.1`, clamped to `tf`) reach `tf` with every
//!   method, although the last falls closer to `tf` than any step can be; a stop within the
//!   resolution of the time takes no step, and the stepping on from it is that without it,
//!   bit for bit.

use flexbeam::prelude::*;
use flexbeam::solvers::test_problems::{Spiral, SpiralWithJacobian, StateMassSpiral, Vdpol};
use flexbeam::solvers::{integrate_with_events, Direction, Event};
use flexbeam::{integrate, AbsTol};

/// Advancing a stepper to every time of `ts` against `integrate` with those output times:
/// equal states bit for bit, equal statistics.
fn check_against_run<S: OdeSystem>(
    make: impl Fn() -> S,
    method: Method,
    (t0, tf): (f64, f64),
    y0: &[f64],
    options: &Options,
    ts: &[f64],
) {
    let mut sys = make();
    let run = integrate(
        method,
        &mut sys,
        t0,
        tf,
        y0,
        &Options {
            output_times: Some(ts.to_vec()),
            ..options.clone()
        },
    )
    .unwrap_or_else(|e| panic!("{method}: {e}"));
    let mut sys = make();
    let mut stepper = Stepper::new(method, &mut sys, t0, tf, y0, options).unwrap();
    for (k, &t) in ts.iter().enumerate() {
        let y = stepper.advance_to(t).unwrap();
        assert_eq!(y, &run.y[k][..], "{method} at t = {t}");
    }
    assert!(stepper.finished());
    assert_eq!(*stepper.stats(), run.stats, "{method}");
}

fn grid(t0: f64, tf: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|k| t0 + (tf - t0) * k as f64 / n as f64)
        .collect()
}

#[test]
fn advancing_to_times_equals_a_run_with_those_output_times() {
    let r = Vdpol::reference();
    let options = Options {
        max_order: 5,
        ..tolerances(1e-5, 1e-7)
    };
    for method in Method::IMPLICIT {
        let make = || Vdpol {
            analytic_jacobian: false,
        };
        check_against_run(
            make,
            method,
            (r.t0, r.tf),
            &r.y0,
            &options,
            &grid(0.0, 2.0, 40),
        );
    }
    let y0 = [1.0, 0.5];
    for method in Method::ALL {
        check_against_run(
            || StateMassSpiral,
            method,
            (0.0, 3.0),
            &y0,
            &Options::default(),
            &grid(0.0, 3.0, 17),
        );
    }
}

beam_system! {
    /// The paper's benchmark scene, 4 elements.
    struct Blade4 {
        elements: 4,
        geometric_order: 2,
        rotation: spin_up(6.0, 15.0),
    }
}

#[test]
fn a_beam_stepper_advanced_over_the_output_grid_equals_its_run() {
    for method in [Method::Radau5, Method::Ndf, Method::TrBdf2] {
        let mut blade = Blade4::default();
        let run = blade.simulator().solver(method).run(0.0..=3.0).unwrap();
        let mut stepper = blade.simulator().solver(method).stepper(0.0..=3.0).unwrap();
        for (&t, y) in run.times().iter().zip(run.states()) {
            assert_eq!(
                stepper.advance_to(t).unwrap(),
                &y[..],
                "{method} at t = {t}"
            );
        }
        assert_eq!(stepper.stats(), run.stats(), "{method}");
    }
}

#[test]
fn stepping_reproduces_every_step_of_a_run() {
    let r = Vdpol::reference();
    let options = Options {
        rtol: 1e-4,
        ..Options::default()
    };
    for method in Method::IMPLICIT {
        let mut sys = Vdpol {
            analytic_jacobian: true,
        };
        let run = integrate(method, &mut sys, r.t0, r.tf, &r.y0, &options).unwrap();
        let mut stepper = Stepper::new(method, &mut sys, r.t0, r.tf, &r.y0, &options).unwrap();
        let mut k = 1;
        while !stepper.finished() {
            let t = stepper.step().unwrap();
            assert_eq!(t, run.t[k], "{method} step {k}");
            assert_eq!(stepper.y(), &run.y[k][..], "{method} step {k}");
            assert_eq!(stepper.t_start(), run.t[k - 1], "{method} step {k}");
            k += 1;
        }
        assert_eq!(k, run.t.len(), "{method}");
        assert_eq!(stepper.stats().steps, k - 1, "{method}");
        assert_eq!(*stepper.stats(), run.stats, "{method}");
    }
}

/// The default options with the tolerances `rtol` and a scalar `atol`.
fn tolerances(rtol: f64, atol: f64) -> Options {
    Options {
        rtol,
        atol: AbsTol::Scalar(atol),
        ..Options::default()
    }
}

/// `y' = -a y`, with the rate `a` a parameter changed between steps.
struct Decay {
    a: f64,
}

impl OdeSystem for Decay {
    fn size(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = -self.a * y[0];
    }
}

#[test]
fn a_parameter_changed_between_steps_takes_effect() {
    // a = 1 up to the end of the step that passes t = 1, then 5.
    // With the history kept across the jump (`system_mut` alone) and with a restart there,
    // which spares the multistep methods the rejections of a history across the kink.
    let options = tolerances(1e-8, 1e-12);
    let mut failed_after_jump = Vec::new();
    for (method, restart) in Method::ALL
        .into_iter()
        .flat_map(|m| [(m, false), (m, true)])
    {
        let mut sys = Decay { a: 1.0 };
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 2.0, &[1.0], &options).unwrap();
        while stepper.t() < 1.0 {
            stepper.step().unwrap();
        }
        let (ts, ys) = (stepper.t(), stepper.y()[0]);
        let rel = (ys - (-ts).exp()).abs() / ys;
        assert!(rel < 1e-6, "{method}: y({ts}) = {ys} ({rel:.1e})");
        let before = *stepper.stats();
        stepper.system_mut().a = 5.0;
        if restart {
            stepper.restart();
        }
        let y2 = stepper.advance_to(2.0).unwrap()[0];
        let expect = ys * (-5.0 * (2.0 - ts)).exp();
        let rel = (y2 - expect).abs() / expect;
        let after = *stepper.stats();
        println!(
            "after a step: {method} (restart {restart}) relative error at t = 2: {rel:.1e}, \
             {} steps ({} failed) after the jump",
            after.steps - before.steps,
            after.failed - before.failed
        );
        // Without the change y(2) would be exp(4 (2 - ts)) times larger.
        assert!(
            rel < 1e-5,
            "{method}: y(2) = {y2}, expected {expect} ({rel:.1e})"
        );
        assert_eq!(stepper.system().a, 5.0);
        failed_after_jump.push(after.failed - before.failed);
    }
    for (method, failed) in Method::ALL.iter().zip(failed_after_jump.chunks(2)) {
        let (kept, restarted) = (failed[0], failed[1]);
        assert!(restarted <= kept, "{method}: {restarted} against {kept}");
        if matches!(method, Method::Ndf | Method::Bdf) {
            // Measured 20 and 2 (NDF), 20 and 2 (BDF).
            assert!(
                restarted <= 4 && kept >= 10,
                "{method}: {restarted}, {kept}"
            );
        }
    }
}

#[test]
fn a_change_at_a_stop_applies_from_that_time() {
    // a = 1 up to exactly t = 1 (`stop_at`), then 5: y(2) = exp(-1 - 5).
    let options = tolerances(1e-8, 1e-12);
    let exact = (-6.0_f64).exp();
    for method in Method::ALL {
        let mut sys = Decay { a: 1.0 };
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 2.0, &[1.0], &options).unwrap();
        let y1 = stepper.stop_at(1.0).unwrap()[0];
        assert_eq!(stepper.t(), 1.0, "{method}");
        let rel = (y1 - (-1.0_f64).exp()).abs() / y1;
        assert!(rel < 1e-6, "{method}: y(1) = {y1} ({rel:.1e})");
        stepper.system_mut().a = 5.0;
        stepper.restart();
        let y2 = stepper.stop_at(2.0).unwrap()[0];
        assert!(stepper.finished(), "{method}");
        let rel = (y2 - exact).abs() / exact;
        println!("stop_at: {method} relative error at t = 2: {rel:.1e}");
        assert!(
            rel < 1e-5,
            "{method}: y(2) = {y2}, expected {exact} ({rel:.1e})"
        );
    }
}

/// Handing the system out before every step (`system_mut`) without changing it refreshes the
/// mass, `F`, the Jacobian and the iteration matrices, and keeps the method's history: the
/// run takes about the steps of one without the refresh (NDF/BDF keep their order and step
/// size), and is as accurate. (A restart at every step would start each one with the initial
/// step size: 151,737 steps for NDF here against 259.)
#[test]
fn a_refresh_between_steps_keeps_the_methods_history() {
    let options = tolerances(1e-8, 1e-10);
    let y0 = Spiral::exact(0.0);
    let exact = Spiral::exact(10.0);
    let error = |y: &[f64]| (y[0] - exact[0]).hypot(y[1] - exact[1]);
    for method in Method::ALL {
        let plain = integrate(method, &mut Spiral, 0.0, 10.0, &y0, &options).unwrap();
        let mut sys = Spiral;
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 10.0, &y0, &options).unwrap();
        while !stepper.finished() {
            stepper.system_mut();
            stepper.step().unwrap();
        }
        let (s0, s1) = (plain.stats, *stepper.stats());
        let (e0, e1) = (error(plain.y.last().unwrap()), error(stepper.y()));
        println!(
            "{method}: steps (failed) plain {} ({}), refreshed {} ({}); errors {e0:.1e}, {e1:.1e}",
            s0.steps, s0.failed, s1.steps, s1.failed
        );
        let slack = s0.steps / 20 + 2;
        assert!(
            s1.steps <= s0.steps + slack,
            "{method}: {s1:?} against {s0:?}"
        );
        assert!(
            s1.failed <= s0.failed + slack,
            "{method}: {s1:?} against {s0:?}"
        );
        assert!(
            e1 <= 10.0 * e0 + 1e-9,
            "{method}: error {e1:e} against {e0:e}"
        );
    }
}

/// A refresh before every step of a linear system with an exact Jacobian takes the same
/// steps, and costs a method the evaluations of F it needs at the refreshed point: NDF, BDF
/// and Dormand-Prince one each (the derivative there), Radau IIA one in all: at a step's end
/// the refresh's evaluation is the one it makes at every new point (it made both, one more per
/// refresh), and only the refresh at the initial point, where no step has ended, adds one; the
/// trapezoidal rule and TR-BDF2 one to two (their predictors start from the refreshed
/// derivative).
#[test]
fn a_refresh_costs_only_the_evaluations_it_needs() {
    let options = tolerances(1e-8, 1e-10);
    for method in Method::ALL {
        let plain = integrate(
            method,
            &mut SpiralWithJacobian,
            0.0,
            10.0,
            &[1.0, 0.0],
            &options,
        )
        .unwrap();
        let mut sys = SpiralWithJacobian;
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 10.0, &[1.0, 0.0], &options).unwrap();
        let mut refreshes = 0;
        while !stepper.finished() {
            stepper.system_mut();
            refreshes += 1;
            stepper.step().unwrap();
        }
        let (s0, s1) = (plain.stats, *stepper.stats());
        assert_eq!(s1.steps, s0.steps, "{method}");
        let extra = s1.fevals - s0.fevals;
        println!(
            "{method}: {:.2} more evaluations per refresh",
            extra as f64 / refreshes as f64
        );
        let expected = match method {
            Method::Ndf | Method::Bdf | Method::Dopri5 => refreshes,
            // The first refresh is at the initial point, where no step has ended.
            Method::Radau5 => 1,
            // One at the refreshed point, and the predictors start from the refreshed
            // derivative: at most one more Newton iteration per step (measured: 2.00 and 1.68
            // per refresh).
            Method::Trapezoidal | Method::TrBdf2 => {
                assert!(
                    (refreshes..=2 * refreshes).contains(&extra),
                    "{method}: {extra} for {refreshes}"
                );
                continue;
            }
        };
        assert_eq!(extra, expected, "{method}: {refreshes} refreshes");
    }
}

fn no_torque(_t: f64, _y: &[f64]) -> f64 {
    0.0
}

beam_system! {
    /// Model 3 on a free hub, 2 elements, undamped: `dL/dt = tau` exactly.
    struct Hub2 {
        elements: 2,
        geometric_order: 2,
        rotation: free(hub_inertia = 2.5, torque = no_torque),
    }
}

#[test]
fn a_hub_torque_changed_between_steps_drives_the_free_hub() {
    // Torque 20 N m up to the end of the step that passes t = 0.5, then -10 N m to t = 1: the
    // angular momentum about the hub is the torque's impulse (measured within 3e-10 of it at
    // rtol 1e-7; bounded at 1e-7).
    for method in [Method::Radau5, Method::TrBdf2, Method::Ndf] {
        let mut hub = Hub2::default();
        hub.set_torque(|_t, _y| 20.0);
        let mut stepper = hub
            .simulator()
            .solver(method)
            .rtol(1e-7)
            .atol(1e-10)
            .stepper(0.0..=1.0)
            .unwrap();
        while stepper.t() < 0.5 {
            stepper.step().unwrap();
        }
        let t_switch = stepper.t();
        let l_switch = stepper.system().angular_momentum(stepper.y());
        assert!(
            (l_switch - 20.0 * t_switch).abs() < 1e-7,
            "{method}: L = {l_switch} at {t_switch}"
        );
        stepper.system_mut().set_torque(|_t, _y| -10.0);
        stepper.restart();
        let y = stepper.advance_to(1.0).unwrap().to_vec();
        let l = stepper.system().angular_momentum(&y);
        let expect = 20.0 * t_switch - 10.0 * (1.0 - t_switch);
        println!("hub: {method} L(1) = {l}, impulse {expect}, t_switch {t_switch}");
        assert!(
            (l - expect).abs() < 1e-7,
            "{method}: L(1) = {l}, expected {expect}"
        );
        // The torque in use is the new one.
        assert_eq!(stepper.system().torque(1.0, &y), -10.0);
    }
}

#[test]
fn misuse_is_a_typed_error() {
    let mut sys = Decay { a: 1.0 };
    let mut stepper = Stepper::new(
        Method::Radau5,
        &mut sys,
        0.0,
        1.0,
        &[1.0],
        &Options::default(),
    )
    .unwrap();
    stepper.advance_to(0.5).unwrap();
    for t in [-1.0, 2.0, f64::NAN] {
        assert!(matches!(
            stepper.advance_to(t),
            Err(Error::InvalidInput { field: "t", .. })
        ));
    }
    assert!(matches!(
        stepper.stop_at(0.2),
        Err(Error::InvalidInput {
            field: "t_stop",
            ..
        })
    ));
    let mut y = [0.0];
    assert!(stepper.interpolate(stepper.t() + 1.0, &mut y).is_err());
    assert!(stepper.interpolate(stepper.t(), &mut [0.0, 0.0]).is_err());
    stepper.interpolate(stepper.t_start(), &mut y).unwrap();
    stepper.advance_to(1.0).unwrap();
    assert!(matches!(
        stepper.step(),
        Err(Error::InvalidInput { field: "step", .. })
    ));
    let mut blade = Blade4::default();
    assert!(blade.simulator().stepper(1.0..=0.0).is_err());
    // Output times are a run's, not a stepper's: they are not checked against its span.
    let options = Options {
        output_times: Some(vec![0.0, 5.0]),
        ..Options::default()
    };
    let mut sys = Decay { a: 1.0 };
    assert!(Stepper::new(Method::Radau5, &mut sys, 0.0, 1.0, &[1.0], &options).is_ok());
}

/// `y' = -y` over a number of components that can be changed (wrongly) between steps.
struct Resizable {
    n: usize,
}

impl OdeSystem for Resizable {
    fn size(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        for (fi, yi) in f.iter_mut().zip(y) {
            *fi = -yi;
        }
    }
}

/// A system that changed its size between steps is refused by the next step, and by a
/// resumption after a terminal event, which sets the method up anew (it read the former
/// size), and the stepper then stands where it was.
#[test]
fn a_system_that_changed_its_size_is_refused() {
    let o = unit_steps();
    for method in Method::ALL {
        let mut sys = Resizable { n: 1 };
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 10.0, &[1.0], &o).unwrap();
        let t1 = stepper.step().unwrap();
        stepper.system_mut().n = 2;
        let e = stepper.step().unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidInput {
                    field: "system",
                    ..
                }
            ),
            "{method}: {e}"
        );
        assert_eq!(stepper.t(), t1, "{method}");
        let mut sys = Resizable { n: 1 };
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 10.0, &[1.0], &o).unwrap();
        stepper
            .add_event(Event::new(|t, _: &[f64]| t - 0.5).terminal())
            .unwrap();
        while !stepper.stopped_by_event() {
            stepper.step().unwrap();
        }
        stepper.system_mut().n = 2;
        let y = stepper.y().to_vec();
        let e = stepper.resume_from(&y).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidInput {
                    field: "system",
                    ..
                }
            ),
            "{method}: {e}"
        );
        assert_eq!(stepper.t(), 0.5, "{method}");
    }
}

/// The spiral's events: `y0` in either direction, `y1` rising (at `pi/2 + k pi` and `2 pi`).
fn spiral_events<'a>() -> Vec<Event<'a>> {
    vec![
        Event::new(|_, y: &[f64]| y[0]),
        Event::new(|_, y: &[f64]| y[1]).direction(Direction::Rising),
    ]
}

fn spiral_options() -> Options {
    tolerances(1e-8, 1e-10)
}

#[test]
fn events_watched_while_stepping_are_those_of_a_run() {
    let y0 = Spiral::exact(0.0);
    for method in Method::ALL {
        let o = spiral_options();
        let run = integrate_with_events(method, &mut Spiral, 0.0, 10.0, &y0, &o, spiral_events())
            .unwrap_or_else(|e| panic!("{method}: {e}"));
        assert_eq!(run.events.len(), 4, "{method}");
        let mut sys = Spiral;
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 10.0, &y0, &o).unwrap();
        for e in spiral_events() {
            stepper.add_event(e).unwrap();
        }
        while !stepper.finished() {
            stepper.step().unwrap();
        }
        assert_eq!(stepper.events(), &run.events[..], "{method}");
        assert_eq!(*stepper.stats(), run.stats, "{method}");
        assert!(!stepper.stopped_by_event());
    }
}

/// Three crossings of `g = (t - 0.2)(t - 0.3)(t - 0.95)` within the first step `[0, 1]` of
/// a constant solution: all three are reported in order, and a terminal event in the rising
/// direction stops at the first rising one, 0.2, not at 0.95 where a bracket over the whole
/// step can converge.
#[test]
fn of_several_crossings_within_a_step_the_first_is_found() {
    let g = |t: f64, _y: &[f64]| (t - 0.2) * (t - 0.3) * (t - 0.95);
    let options = Options {
        initial_step: Some(1.0),
        max_step: Some(1.0),
        ..Options::default()
    };
    for method in Method::ALL {
        let run = |event: Event<'static>| {
            let mut constant = Decay { a: 0.0 };
            integrate_with_events(
                method,
                &mut constant,
                0.0,
                10.0,
                &[1.0],
                &options,
                vec![event],
            )
            .unwrap()
        };
        let every = run(Event::new(g));
        assert_eq!(every.t[1], 1.0, "{method}: the first step is [0, 1]");
        let ts: Vec<f64> = every.events.iter().map(|e| e.t).collect();
        assert_eq!(ts.len(), 3, "{method}: {ts:?}");
        for (t, exact) in ts.iter().zip([0.2, 0.3, 0.95]) {
            assert!((t - exact).abs() < 1e-12, "{method}: {ts:?}");
        }
        let run = run(Event::new(g).direction(Direction::Rising).terminal());
        let end = *run.t.last().unwrap();
        assert!((end - 0.2).abs() < 1e-12, "{method}: stopped at {end}");
    }
}

#[test]
fn a_terminal_event_ends_the_stepping_at_its_crossing() {
    // `y1` falls through zero at `pi`: the run ends there, and so does the stepper, whatever
    // it was asked to reach.
    let y0 = Spiral::exact(0.0);
    let stop = || {
        Event::new(|_, y: &[f64]| y[1])
            .direction(Direction::Falling)
            .terminal()
    };
    for method in Method::ALL {
        let o = spiral_options();
        let run = integrate_with_events(method, &mut Spiral, 0.0, 10.0, &y0, &o, vec![stop()])
            .unwrap_or_else(|e| panic!("{method}: {e}"));
        // Within 2e-7 s of the exact crossing at this tolerance (as located by
        // `events_are_located_at_the_analytic_crossings` of the runtime's solver tests).
        let hit = &run.events[0];
        assert!(
            (hit.t - std::f64::consts::PI).abs() < 1e-6,
            "{method}: {}",
            hit.t
        );

        let mut sys = Spiral;
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 10.0, &y0, &o).unwrap();
        stepper.add_event(stop()).unwrap();
        let y = stepper.advance_to(5.0).unwrap().to_vec();
        assert!(stepper.finished() && stepper.stopped_by_event(), "{method}");
        assert_eq!(stepper.t(), hit.t, "{method}");
        assert_eq!(y, hit.y, "{method}");
        assert_eq!(stepper.y(), &hit.y[..], "{method}");
        assert_eq!(stepper.events(), &run.events[..], "{method}");
        assert_eq!(*stepper.stats(), run.stats, "{method}");
        // Inside the last step the interpolant still serves; beyond the crossing nothing does.
        let mut yi = [0.0; 2];
        stepper
            .interpolate(0.5 * (stepper.t_start() + hit.t), &mut yi)
            .unwrap();
        assert!(stepper.interpolate(hit.t + 1e-3, &mut yi).is_err());
        let e = stepper.step().unwrap_err();
        assert!(e.to_string().contains("terminal event"), "{e}");
        // Each error names the call's argument.
        assert!(matches!(
            stepper.advance_to(6.0),
            Err(Error::InvalidInput { field: "t", .. })
        ));
        assert!(matches!(
            stepper.stop_at(6.0),
            Err(Error::InvalidInput {
                field: "t_stop",
                ..
            })
        ));
        // `stop_at` stands at the crossing too.
        let mut sys = Spiral;
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 10.0, &y0, &o).unwrap();
        stepper.add_event(stop()).unwrap();
        stepper.stop_at(4.0).unwrap();
        assert_eq!(stepper.t(), hit.t, "{method}");

        // With output times, a run serves those before the crossing and ends at it.
        let grid: Vec<f64> = (0..=20).map(|k| 0.5 * k as f64).collect();
        let o = Options {
            output_times: Some(grid.clone()),
            ..o
        };
        let sol =
            integrate_with_events(method, &mut Spiral, 0.0, 10.0, &y0, &o, vec![stop()]).unwrap();
        let before: Vec<f64> = grid.iter().copied().filter(|&t| t < hit.t).collect();
        assert_eq!(sol.t[..sol.t.len() - 1], before[..], "{method}");
        assert_eq!(
            (*sol.t.last().unwrap(), sol.y.last().unwrap()),
            (hit.t, &hit.y)
        );
    }
}

#[test]
fn an_event_added_while_stepping_counts_from_there() {
    // `y0` crosses zero at pi/2, 3 pi/2 and 5 pi/2; watched from t >= 3 on, the last two.
    let y0 = Spiral::exact(0.0);
    let mut sys = Spiral;
    let mut stepper =
        Stepper::new(Method::Radau5, &mut sys, 0.0, 10.0, &y0, &spiral_options()).unwrap();
    while stepper.t() < 3.0 {
        stepper.step().unwrap();
    }
    stepper.add_event(Event::new(|_, y: &[f64]| y[0])).unwrap();
    stepper.advance_to(10.0).unwrap();
    let times: Vec<f64> = stepper.events().iter().map(|h| h.t).collect();
    assert_eq!(times.len(), 2, "{times:?}");
    for (t, k) in times.iter().zip([1.5, 2.5]) {
        assert!((t - k * std::f64::consts::PI).abs() < 1e-6, "{times:?}");
    }
}

/// Steps of length 1 from the first on: on `Decay { a: 0.0 }` (`y` constant, no error) every
/// method steps from one integer time to the next.
fn unit_steps() -> Options {
    Options {
        initial_step: Some(1.0),
        max_step: Some(1.0),
        ..Options::default()
    }
}

/// Crossings the sign change at a step's ends and regula falsi alone place badly, located to
/// the last places of `t` on a step of length 1 (`y` constant, `g` a function of `t` only, so
/// the interpolant plays no part): a function that reaches zero and rests there over an
/// interval (found where it got there, 0.3, not where a sample landed on the plateau: 0.375),
/// a flat crossing `(t - 0.3)^3` (regula falsi's points all fell on one side, and with
/// Radau IIA the location stopped after 100 of them 4.7e-3 late), a function that leaves a zero at the
/// step's start to the wrong side and crosses back (no sign change at the step's ends: it was
/// not seen; nor, later, a return within the first of the eight parts the step is sampled in),
/// and two events at one time, one of them terminal, both reported whichever
/// order they were given in (the one given after the terminal one was lost).
#[test]
fn events_on_plateaus_flat_crossings_zero_starts_and_ties_are_located() {
    let o = unit_steps();
    let run = |method: Method, events: Vec<Event<'static>>| {
        integrate_with_events(method, &mut Decay { a: 0.0 }, 0.0, 10.0, &[1.0], &o, events).unwrap()
    };
    let plateau = |t: f64, _: &[f64]| {
        if t < 0.3 {
            t - 0.3
        } else if t < 0.6 {
            0.0
        } else {
            t - 0.6
        }
    };
    for method in Method::ALL {
        let single = |g: fn(f64, &[f64]) -> f64| {
            let sol = run(
                method,
                vec![Event::new(g).direction(Direction::Rising).terminal()],
            );
            assert_eq!(sol.events.len(), 1, "{method}: {:?}", sol.events);
            sol.events[0].t
        };
        for (what, g, at) in [
            ("plateau", plateau as fn(f64, &[f64]) -> f64, 0.3),
            ("flat crossing", |t, _| (t - 0.3).powi(3), 0.3),
            ("zero start", |t, _| t * (t - 0.5), 0.5),
            ("zero start, zero end", |t, _| t * (t - 1.0), 1.0),
            ("zero start, early return", |t, _| t * (t - 0.01), 0.01),
        ] {
            let t = single(g);
            assert!((t - at).abs() < 1e-14, "{method}, {what}: {t}");
        }
        let stop = || Event::new(|t, _: &[f64]| t - 0.5).terminal();
        let watch = || Event::new(|t, _: &[f64]| 2.0 * t - 1.0);
        for events in [vec![stop(), watch()], vec![watch(), stop()]] {
            let sol = run(method, events);
            let hits: Vec<(usize, f64)> = sol.events.iter().map(|h| (h.index, h.t)).collect();
            assert_eq!(hits, vec![(0, 0.5), (1, 0.5)], "{method}");
            assert_eq!(*sol.t.last().unwrap(), 0.5, "{method}");
        }
    }
}

/// An event function that stops being finite after a terminal crossing in the same step does
/// not fail the run: it ends at the crossing (the whole step was refused, and the run failed at
/// the step's start), also where the crossing is the event's own, just before the point where
/// it stops being finite (no sample fell between them). One that does so before the crossing
/// is still an error.
#[test]
fn an_event_not_finite_only_past_a_terminal_crossing_ends_the_run_there() {
    let o = unit_steps();
    // sqrt(0.7 - t) is NaN past t = 0.7, within the step [0, 1] that the stop at 0.5 ends.
    let fragile = |t: f64, _: &[f64]| (0.7 - t).sqrt() - 0.1;
    for method in Method::ALL {
        let events = vec![
            Event::new(|t, _: &[f64]| t - 0.5).terminal(),
            Event::new(fragile),
        ];
        let sol =
            integrate_with_events(method, &mut Decay { a: 0.0 }, 0.0, 10.0, &[1.0], &o, events)
                .unwrap();
        let hits: Vec<(usize, f64)> = sol.events.iter().map(|h| (h.index, h.t)).collect();
        assert_eq!(hits, vec![(0, 0.5)], "{method}");
        assert_eq!(*sol.t.last().unwrap(), 0.5, "{method}");
        // The event's own crossing at 0.69, between a sample where it is finite (0.625) and
        // one where it is not (0.75), found up to where it stops being finite.
        let own = vec![Event::new(fragile).terminal()];
        let sol = integrate_with_events(method, &mut Decay { a: 0.0 }, 0.0, 10.0, &[1.0], &o, own)
            .unwrap();
        assert_eq!(sol.events.len(), 1, "{method}");
        assert!(
            (sol.events[0].t - 0.69).abs() < 1e-14,
            "{method}: {}",
            sol.events[0].t
        );
        let late = vec![
            Event::new(|t, _: &[f64]| t - 0.9).terminal(),
            Event::new(fragile),
        ];
        let e = integrate_with_events(method, &mut Decay { a: 0.0 }, 0.0, 10.0, &[1.0], &o, late)
            .unwrap_err();
        assert!(
            e.to_string().contains("event function 1 returned NaN"),
            "{method}: {e}"
        );
    }
}

/// An event function that reads a parameter changed through `system_mut` between steps starts
/// the next step from its new value at the current point: the crossing the change moved ahead
/// is found (it was lost against the value stored before the change).
#[test]
fn an_events_value_is_taken_anew_after_a_change_between_steps() {
    use std::cell::Cell;
    use std::rc::Rc;
    let o = unit_steps();
    for method in Method::ALL {
        let level = Rc::new(Cell::new(0.5));
        let read = Rc::clone(&level);
        let mut sys = Decay { a: 0.0 };
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 10.0, &[1.0], &o).unwrap();
        stepper
            .add_event(Event::new(move |t, _: &[f64]| read.get() - t))
            .unwrap();
        assert_eq!(stepper.step().unwrap(), 1.0, "{method}");
        level.set(1.5);
        stepper.system_mut();
        assert_eq!(stepper.step().unwrap(), 2.0, "{method}");
        let times: Vec<f64> = stepper.events().iter().map(|h| h.t).collect();
        assert_eq!(times.len(), 2, "{method}: {times:?}");
        assert!(
            (times[0] - 0.5).abs() < 1e-14 && (times[1] - 1.5).abs() < 1e-14,
            "{method}: {times:?}"
        );
    }
}

/// Stops closer together than the steps the error control wants (a controller's sample
/// period): NDF and BDF take one or two steps per stop and return to their step size after
/// each cut, where they held the size of the cuts (with 400 stops 0.05 apart on the spiral,
/// NDF took 992 steps and BDF 868; now 466 and 465, and a run over the span 224). The
/// solution stays that of the tolerance.
#[test]
fn stops_closer_than_the_step_size_cost_about_a_step_each() {
    let o = tolerances(1e-6, 1e-9);
    for method in [Method::Ndf, Method::Bdf] {
        let y0 = Spiral::exact(0.0);
        let mut sys = Spiral;
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 20.0, &y0, &o).unwrap();
        for k in 1..=400 {
            stepper.stop_at((f64::from(k) * 0.05).min(20.0)).unwrap();
        }
        assert_eq!(stepper.t(), 20.0);
        let steps = stepper.stats().steps;
        assert!(steps <= 500, "{method}: {steps} steps for 400 stops");
        let exact = Spiral::exact(20.0);
        let error = |y: &[f64]| (y[0] - exact[0]).abs().max((y[1] - exact[1]).abs());
        let err = error(stepper.y());
        let run = integrate(method, &mut Spiral, 0.0, 20.0, &y0, &o).unwrap();
        let run_err = error(run.y.last().unwrap());
        println!(
            "{method}: {steps} steps for 400 stops, error {err:.1e}; a run {} steps, {run_err:.1e}",
            run.stats.steps
        );
        // A run over the span is 4.9e-9 off: the stops' shorter steps are no less accurate.
        assert!(err < 1e-8, "{method}: {err:.1e}");
    }
}

/// A ball falling under gravity, `y = [height, velocity]`.
struct Ball;

impl OdeSystem for Ball {
    fn size(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[1];
        f[1] = -9.81;
    }
}

/// A stepper resumed after each terminal impact, with the velocity reversed and reduced by
/// the restitution 0.8, bounces at the closed-form times: `t_1 = sqrt(2 h / g)`, then flights
/// of `2 e^k v_1 / g`. The impact just reported does not stop the resumed stepper again (its
/// event, watched in both directions, starts from zero at the crossing: a value of rounding
/// size past it read as a new crossing at once), also when the system is changed after the
/// resumption. Each crossing is within 1e-7 s of its time
/// (the height's error at rtol 1e-8 over the impact speed, summed over the bounces: NDF at
/// order 1 after each resumption is 4.8e-9 s off at the first).
#[test]
fn a_stepper_resumed_after_a_terminal_event_bounces_at_the_closed_form_times() {
    let (g, e, h0) = (9.81, 0.8, 1.0);
    let o = tolerances(1e-8, 1e-10);
    for method in Method::ALL {
        let mut ball = Ball;
        let mut stepper = Stepper::new(method, &mut ball, 0.0, 3.0, &[h0, 0.0], &o).unwrap();
        stepper
            .add_event(Event::new(|_, y: &[f64]| y[0]).terminal())
            .unwrap();
        let err = stepper.resume().unwrap_err();
        assert!(
            matches!(
                err,
                Error::InvalidInput {
                    field: "resume",
                    ..
                }
            ),
            "{method}: not stopped yet: {err}"
        );
        let mut expected = (2.0 * h0 / g).sqrt();
        let mut speed = g * expected;
        for bounce in 0..4 {
            while !stepper.stopped_by_event() {
                stepper.step().unwrap();
            }
            let t = stepper.t();
            println!("{method}, bounce {bounce}: {:.1e} s off", t - expected);
            assert!(
                (t - expected).abs() < 1e-7,
                "{method}, bounce {bounce}: {t} against {expected}"
            );
            let v = stepper.y()[1];
            assert!(
                (v + speed).abs() < 1e-7 * speed,
                "{method}: {v} against {}",
                -speed
            );
            speed *= e;
            // The height at the crossing: zero, or a rounding just past it.
            let height = stepper.y()[0];
            assert!(height.abs() < 1e-12, "{method}: {height}");
            let e = stepper.resume_from(&[height]).unwrap_err();
            assert!(matches!(e, Error::InvalidInput { field: "y", .. }), "{e}");
            stepper.resume_from(&[height, speed]).unwrap();
            if bounce % 2 == 1 {
                // A change of the system after the resumption keeps the impact's event
                // starting from zero.
                stepper.system_mut();
            }
            expected += 2.0 * speed / g;
        }
        assert_eq!(stepper.events().len(), 4, "{method}");
        // A resumption while not stopped is refused.
        let e = stepper.resume().unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidInput {
                    field: "resume",
                    ..
                }
            ),
            "{e}"
        );
    }
}

/// A location that lands on an exact zero of a linear event function stops there: a few
/// evaluations, not a bisection of the bracket down to its last place (58 evaluations with
/// Radau IIA).
#[test]
fn a_location_that_lands_on_a_zero_stops_there() {
    let o = unit_steps();
    // From t = 0, a crossing at 0.3 that the secant hits exactly; from t = -1, one at t = 0,
    // where the last place of t is no resolution (it took all 250 bisections, 260 evaluations
    // with Radau IIA).
    for (t0, at) in [(0.0, 0.3), (-1.0, 0.0)] {
        for method in Method::ALL {
            let calls = std::cell::Cell::new(0usize);
            let g = |t: f64, _: &[f64]| {
                calls.set(calls.get() + 1);
                t - at
            };
            let events = vec![Event::new(g).terminal()];
            let mut sys = Decay { a: 0.0 };
            let sol =
                integrate_with_events(method, &mut sys, t0, 10.0, &[1.0], &o, events).unwrap();
            assert_eq!(sol.events.len(), 1, "{method}");
            assert!((sol.events[0].t - at).abs() < 1e-15, "{method}");
            // The initial point, the step's end, seven samples, and the location.
            let n = calls.get();
            assert!(n <= 16, "{method}, crossing at {at}: {n} evaluations");
        }
    }
}

#[test]
fn an_event_function_that_is_not_finite_is_an_error() {
    let y0 = Spiral::exact(0.0);
    let o = spiral_options();
    // At the initial point: refused before anything is integrated.
    let nan = vec![Event::new(|_, _: &[f64]| f64::NAN)];
    let e =
        integrate_with_events(Method::Radau5, &mut Spiral, 0.0, 10.0, &y0, &o, nan).unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidInput {
                field: "events",
                ..
            }
        ),
        "{e}"
    );
    let mut sys = Spiral;
    let mut stepper = Stepper::new(Method::Radau5, &mut sys, 0.0, 10.0, &y0, &o).unwrap();
    assert!(stepper
        .add_event(Event::new(|_, _: &[f64]| f64::INFINITY))
        .is_err());
    // During the run: the run stops with what it computed, and says which event.
    let late = || {
        vec![Event::new(
            |t, y: &[f64]| {
                if t > 1.0 {
                    f64::NAN
                } else {
                    y[0]
                }
            },
        )]
    };
    let e =
        integrate_with_events(Method::Radau5, &mut Spiral, 0.0, 10.0, &y0, &o, late()).unwrap_err();
    assert!(
        matches!(
            e.cause(),
            Error::InvalidInput {
                field: "events",
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("event function 0 returned NaN"),
        "{e}"
    );
    // The partial solution ends with the last step whose end the event could be evaluated at.
    let partial = e.partial().expect("the solution up to the failure");
    let t_end = *partial.t.last().unwrap();
    assert!(t_end > 0.5 && t_end <= 1.0, "{t_end}");
    assert_eq!(e.time(), Some(t_end));
    assert_eq!(e.stats(), Some(&partial.stats));
    // The step at whose end the event was NaN is a failed one: the every-step output has a
    // point per accepted step and the start.
    assert_eq!(partial.t.len(), partial.stats.steps + 1);
    let mut sys = Spiral;
    let mut stepper = Stepper::new(Method::Radau5, &mut sys, 0.0, 10.0, &y0, &o).unwrap();
    for e in late() {
        stepper.add_event(e).unwrap();
    }
    assert!(stepper.advance_to(10.0).is_err());
    assert!(stepper.step().is_err());
    // The stepper stands where the run's partial solution ends: at the start of the step at
    // whose end the event was NaN.
    assert_eq!(stepper.t(), t_end);
    assert_eq!(stepper.y(), &partial.y.last().unwrap()[..]);
    assert_eq!(stepper.t_start(), t_end);
}

#[test]
fn the_builders_events_come_with_its_stepper() {
    // The free hub driven by a constant torque passes 0.01 rad (at t = 0.504; 0.028 rad at
    // t = 1): the stepper stops where the builder's run does, bit for bit.
    let make = || {
        let mut hub = Hub2::default();
        hub.set_torque(|_t, _y| 20.0);
        hub
    };
    let mut hub = make();
    let run = hub
        .simulator()
        .stop_when(|_t, y| y[0] - 0.01)
        .run(0.0..=1.0)
        .unwrap();
    let hit = &run.events()[0];
    assert!(hit.t > 0.1 && hit.t < 1.0, "{}", hit.t);
    let mut hub = make();
    let mut stepper = hub
        .simulator()
        .stop_when(|_t, y| y[0] - 0.01)
        .stepper(0.0..=1.0)
        .unwrap();
    while !stepper.finished() {
        stepper.step().unwrap();
    }
    assert!(stepper.stopped_by_event());
    assert_eq!(stepper.events(), run.events());
    assert_eq!(stepper.t(), hit.t);
    assert!((stepper.y()[0] - 0.01).abs() < 1e-12);
}

#[test]
fn sample_times_summed_up_reach_the_end() {
    // `t += 0.1` falls short of these ends before it is clamped to them: by 1 to 11 units in
    // the last place up to 10, closer than any step can be (Radau IIA failed there with "step
    // size too small", Dormand-Prince on the step after such a stop), and by 1.4e-12 at 100,
    // four smallest steps: a step of its own.
    let options = tolerances(1e-6, 1e-10);
    for tf in [1.0, 5.0, 8.0, 10.0, 100.0] {
        let short = (0..(10.0 * tf) as usize).fold(0.0, |t: f64, _| t + 0.1);
        assert!(short < tf, "{tf}: {short}");
        for method in Method::ALL {
            let mut sys = Decay { a: 1.0 };
            let mut stepper = Stepper::new(method, &mut sys, 0.0, tf, &[1.0], &options).unwrap();
            let mut t = 0.0_f64;
            while !stepper.finished() {
                t = (t + 0.1_f64).min(tf);
                stepper
                    .stop_at(t)
                    .unwrap_or_else(|e| panic!("{method}, tf = {tf}, stop at {t}: {e}"));
                assert_eq!(stepper.t(), t, "{method}");
            }
            assert_eq!(stepper.t(), tf, "{method}");
            // Global error within 10 rtol of the decay's start (atol is far below): at most
            // 1.2e-6 measured (BDF, tf = 1).
            let err = (stepper.y()[0] - (-tf).exp()).abs();
            assert!(err < 1e-5, "{method}, tf = {tf}: error {err:.1e}");
        }
    }
}

#[test]
fn a_stop_within_the_resolution_of_the_time_takes_no_step() {
    // A stop one unit in the last place after another, then on to the end, against the same
    // stepping without it: the same steps and the same final state, bit for bit.
    let options = tolerances(1e-6, 1e-10);
    for method in Method::ALL {
        let mut sys = Decay { a: 1.0 };
        let mut plain = Stepper::new(method, &mut sys, 0.0, 2.0, &[1.0], &options).unwrap();
        plain.stop_at(1.0).unwrap();
        plain.stop_at(2.0).unwrap();
        let mut sys = Decay { a: 1.0 };
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 2.0, &[1.0], &options).unwrap();
        let y1 = stepper.stop_at(1.0).unwrap()[0];
        let steps = stepper.stats().steps;
        let just_after = 1.0 + f64::EPSILON;
        assert_eq!(stepper.stop_at(just_after).unwrap()[0], y1, "{method}");
        assert_eq!((stepper.t(), stepper.stats().steps), (just_after, steps));
        stepper.stop_at(2.0).unwrap();
        assert_eq!(stepper.y(), plain.y(), "{method}");
        assert_eq!(stepper.stats(), plain.stats(), "{method}");
        // Before any step, from t0 = 1: the times between the start and such a stop are the
        // start's state (there is no interpolant to extrapolate).
        let mut sys = Decay { a: 1.0 };
        let mut stepper = Stepper::new(method, &mut sys, 1.0, 2.0, &[1.0], &options).unwrap();
        stepper.stop_at(1.0 + 4.0 * f64::EPSILON).unwrap();
        assert_eq!(
            stepper.advance_to(1.0 + 2.0 * f64::EPSILON).unwrap(),
            &[1.0]
        );
        let mut y = [0.0];
        stepper.interpolate(1.0 + f64::EPSILON, &mut y).unwrap();
        assert_eq!(y, [1.0], "{method}");
    }
}

/// `M q'' = -q` over `m` coordinates with the mass `M = I + c (S + S^T)`, `S` the shift, the
/// coupling `c` a parameter changed between steps.
struct Coupled {
    m: usize,
    c: f64,
}

impl OdeSystem for Coupled {
    fn size(&self) -> usize {
        2 * self.m
    }
    fn mass_kind(&self) -> flexbeam::MassKind {
        flexbeam::MassKind::Constant
    }
    fn mass(&mut self, _t: f64, _y: &[f64], mass: &mut flexbeam::nalgebra::DMatrix<f64>) {
        let m = self.m;
        mass.fill_with_identity();
        for i in 1..m {
            mass[(m + i, m + i - 1)] = self.c;
            mass[(m + i - 1, m + i)] = self.c;
        }
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        let m = self.m;
        f[..m].copy_from_slice(&y[m..]);
        for i in 0..m {
            f[m + i] = -y[i];
        }
    }
    fn second_order(&self) -> Option<flexbeam::SecondOrder> {
        Some(flexbeam::SecondOrder {
            coordinates: self.m,
        })
    }
}

/// A constant mass changed between steps is the new mass in every product, solve and
/// iteration matrix: a coupling set after the start widens the mass's band, which was fixed at
/// the start (no coupling: diagonal). On two coordinates the new mass was taken for the
/// identity in the products and solves, and the run went on with the old equations; on twenty
/// (a banded iteration matrix) the iteration matrix kept the diagonal band, and Newton's method
/// crawled on the mass it left out.
#[test]
fn a_mass_changed_between_steps_is_used_whole() {
    let options = tolerances(1e-9, 1e-12);
    for m in [2, 20] {
        for method in Method::ALL {
            let y0: Vec<f64> = (0..2 * m).map(|i| if i < m { 1.0 } else { 0.0 }).collect();
            let mut sys = Coupled { m, c: 0.0 };
            let mut stepper = Stepper::new(method, &mut sys, 0.0, 2.0, &y0, &options).unwrap();
            let y1 = stepper.stop_at(1.0).unwrap().to_vec();
            stepper.system_mut().c = 0.45;
            stepper.restart();
            let before = stepper.stats().steps;
            let y2 = stepper.advance_to(2.0).unwrap().to_vec();
            let steps = stepper.stats().steps - before;
            let mut fresh = Coupled { m, c: 0.45 };
            let fresh = integrate(method, &mut fresh, 1.0, 2.0, &y1, &options).unwrap();
            let gap = y2
                .iter()
                .zip(fresh.y.last().unwrap())
                .fold(0.0f64, |g, (a, b)| g.max((a - b).abs()));
            assert!(gap < 1e-6, "{method}, {m} coordinates: {gap:.1e}");
            // As many steps as a run started on the new mass, give or take a few.
            let fresh_steps = fresh.stats.steps;
            assert!(
                steps <= fresh_steps + fresh_steps / 10 + 5,
                "{method}, {m} coordinates: {steps} steps against {fresh_steps}"
            );
        }
    }
}

/// No step is longer than `max_step`, also where a step is fitted to end on the span's end or
/// on a stop: the step that ends on them was stretched by up to a tenth (`ode15s`'s rule), a
/// hundredth (Dopri5) or a ten-thousandth (Radau IIA) past it, 0.0105 for a largest step of
/// 0.01 and `ode15s`'s rule; the rest is now taken in two halves. A rest that is the largest
/// step but for the rounding of the times (stops at `k 0.01`, whose differences are 0.01 give
/// or take a unit in the last place) is still one step.
#[test]
fn max_step_holds_where_a_step_is_fitted_to_an_end() {
    let o = Options {
        initial_step: Some(0.01),
        max_step: Some(0.01),
        ..Options::default()
    };
    let longest = |t: &[f64]| t.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    for method in Method::ALL {
        // Past the largest step by half of what the method stretches a step by.
        let stretch = match method {
            Method::Dopri5 => 0.01,
            Method::Radau5 => 1e-4,
            _ => 0.1,
        };
        let over = 0.01 * (1.0 + 0.5 * stretch);
        // The span's end that far after the second step.
        let tf = 0.02 + over;
        let sol = integrate(method, &mut Decay { a: 0.0 }, 0.0, tf, &[1.0], &o).unwrap();
        assert!(
            longest(&sol.t) <= 0.01 * (1.0 + 1e-12),
            "{method}: {:?}",
            sol.t
        );
        assert_eq!(*sol.t.last().unwrap(), tf, "{method}");
        // Stops that far apart: each is reached in two steps.
        let mut sys = Decay { a: 0.0 };
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 1.0, &[1.0], &o).unwrap();
        for k in 1..=10 {
            stepper.stop_at(k as f64 * over).unwrap();
        }
        let steps = stepper.stats().steps;
        assert_eq!(
            steps, 20,
            "{method}: {steps} steps to 10 stops {over} apart"
        );
        // Stops at multiples of the largest step: one step each.
        let mut sys = Decay { a: 0.0 };
        let mut stepper = Stepper::new(method, &mut sys, 0.0, 1.0, &[1.0], &o).unwrap();
        for k in 1..=50 {
            stepper.stop_at(k as f64 * 0.01).unwrap();
        }
        let steps = stepper.stats().steps;
        assert_eq!(steps, 50, "{method}: {steps} steps to 50 stops 0.01 apart");
    }
}

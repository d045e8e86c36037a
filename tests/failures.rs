//! Solver failure through the beam API: a run that cannot go on is an `Err` carrying the time
//! reached, the step size (where one applies) and the statistics so far, for a generated system
//! (`with_rotation(custom(..))`) and for the numeric formalism alike.
//!
//! | cause | rotation or torque law | error |
//! |---|---|---|
//! | step size underflow | `omega = 1/(0.1 - t)`, singular at t = 0.1 | `StepSizeTooSmall` |
//! | repeated Newton failure | `omega` jumps from 1 to 1e20 at t = 0.1 | `NewtonFailure` (Radau IIA: `StepSizeTooSmall`) |
//! | non-finite right-hand side | a law or torque that returns NaN (or infinity) from t = 0.1 | `NonFinite` |
//! | step cap | `max_steps(25)` on the 15 s spin-up | `MaxSteps` |
//!
//! Each comes as the `cause` of `Error::Stopped`, which keeps the run up to the failure
//! (`a_failed_run_keeps_its_history`: model 2 of the paper).
//!
//! With the jump, no step across t = 0.1 converges: the Jacobian (taken before the jump) misses
//! the centrifugal term `1e40 M`, so the Newton iteration diverges for every step size down to
//! the smallest the time resolves (`16 eps t`). Radau IIA's error estimate stops it first.

use flexbeam::numeric::free::{FreeHub, NumericFreeBeam};
use flexbeam::numeric::{NumericBeam, NumericConfig};
use flexbeam::prelude::*;
use flexbeam::{Damping, ElementSection};
use flexbeam_testkit::scene;

beam_system! {
    /// Model 3, two elements, any rotation law at run time.
    struct Blade {
        elements: 2,
        rotation: spin_up(6.0, 15.0),
    }
}

/// Singular at t = 0.1.
fn singular(t: f64) -> Kinematics {
    let d = 0.1 - t;
    Kinematics {
        theta: -d.abs().ln(),
        omega: 1.0 / d,
        alpha: 1.0 / (d * d),
    }
}

/// A jump of the rate from 1 to 1e20 rad/s at t = 0.1.
fn jump(t: f64) -> Kinematics {
    let omega = if t < 0.1 { 1.0 } else { 1e20 };
    Kinematics {
        theta: omega * t,
        omega,
        alpha: 0.0,
    }
}

/// The spin-up law, NaN from t = 0.1 on.
fn nan_later(t: f64) -> Kinematics {
    if t < 0.1 {
        scene::rotation().at(t)
    } else {
        Kinematics {
            theta: f64::NAN,
            omega: f64::NAN,
            alpha: f64::NAN,
        }
    }
}

/// An infinite rate from t = 0.1 on.
fn infinite_later(t: f64) -> Kinematics {
    let omega = if t < 0.1 { 1.0 } else { f64::INFINITY };
    Kinematics {
        theta: omega * t,
        omega,
        alpha: 0.0,
    }
}

fn generated(law: fn(f64) -> Kinematics) -> Blade {
    Blade::default().with_rotation(custom(law)).unwrap()
}

fn numeric(law: fn(f64) -> Kinematics) -> NumericBeam {
    NumericBeam::new(NumericConfig {
        elements: 2,
        rotation: custom(law),
        ..NumericConfig::default()
    })
    .unwrap()
}

fn run<B: BeamModel>(beam: &mut B, method: Method) -> Error {
    match beam
        .simulator()
        .solver(method)
        .max_steps(20_000)
        .run(0.0..=0.2)
    {
        Ok(run) => panic!(
            "{method}: expected a failure, got {} steps",
            run.stats().steps
        ),
        Err(e) => e.into_cause(),
    }
}

/// The time reached lies in `range`, the statistics show progress up to it, and the message
/// quotes the time.
#[track_caller]
fn reached(e: &Error, range: std::ops::Range<f64>) {
    let t = e.time().unwrap_or_else(|| panic!("no time in {e:?}"));
    assert!(range.contains(&t), "t = {t} outside {range:?}: {e}");
    let stats = e
        .stats()
        .unwrap_or_else(|| panic!("no statistics in {e:?}"));
    assert!(stats.steps > 0 && stats.fevals > stats.steps, "{stats:?}");
    assert!(e.to_string().contains(&format!("{t}")), "{e}");
}

#[test]
fn step_size_underflow_before_a_singular_law() {
    for m in Method::ALL {
        for e in [
            run(&mut generated(singular), m),
            run(&mut numeric(singular), m),
        ] {
            let Error::StepSizeTooSmall { t, h, stats } = e else {
                panic!("{m}: expected StepSizeTooSmall, got {e:?}");
            };
            assert!(
                h > 0.0 && h <= 64.0 * f64::EPSILON * t,
                "{m}: h = {h:e} at t = {t}"
            );
            assert!(stats.failed > 0, "{m}: {stats:?}");
            reached(&e, 0.0999..0.1);
        }
    }
}

#[test]
fn newton_failure_at_a_jump_of_the_rate() {
    for m in Method::IMPLICIT {
        for e in [run(&mut generated(jump), m), run(&mut numeric(jump), m)] {
            match (&e, m) {
                (Error::NewtonFailure { h, stats, .. }, _) => {
                    assert!(*h > 0.0 && *h < 1e-14, "{m}: h = {h:e}");
                    assert!(stats.newton_failures > 0, "{m}: {stats:?}");
                }
                (Error::StepSizeTooSmall { stats, .. }, Method::Radau5) => {
                    assert!(stats.newton_failures > 0, "{m}: {stats:?}");
                }
                _ => panic!("{m}: expected NewtonFailure, got {e:?}"),
            }
            reached(&e, 0.0999..0.1);
        }
    }
}

/// The diagnosis tells the singular law from the jump on the beam that starts at rest: with the
/// singular law the state grows by orders of magnitude over the last tenth of the time reached
/// (the centrifugal load grows like `1 / (0.1 - t)^2`); with the jump it had moved smoothly up
/// to the jump.
#[test]
fn the_diagnosis_tells_a_singularity_from_a_jump() {
    for m in [Method::Radau5, Method::Ndf] {
        let message = |law| {
            generated(law)
                .simulator()
                .solver(m)
                .run(0.0..=0.2)
                .expect_err("a failure")
                .to_string()
        };
        let grew = message(singular);
        assert!(grew.contains("the state grew"), "{m}: {grew}");
        let smooth = message(jump);
        assert!(
            smooth.contains("without the state growing"),
            "{m}: {smooth}"
        );
        // The diagnosis reads every step, not the output times: the same with only the ends
        // of the span asked for.
        let sparse = generated(singular)
            .simulator()
            .solver(m)
            .output_times(vec![0.0, 0.2])
            .run(0.0..=0.2)
            .expect_err("a failure")
            .to_string();
        assert!(sparse.contains("the state grew"), "{m}: {sparse}");
    }
}

#[test]
fn non_finite_rotation_law() {
    for m in Method::ALL {
        for law in [nan_later as fn(f64) -> Kinematics, infinite_later] {
            for e in [run(&mut generated(law), m), run(&mut numeric(law), m)] {
                let Error::NonFinite { what, h, .. } = e else {
                    panic!("{m}: expected NonFinite, got {e:?}");
                };
                assert!(
                    ["right-hand side", "state", "Jacobian", "error estimate"].contains(&what),
                    "{m}: {what}"
                );
                assert!(h > 0.0 && h.is_finite(), "{m}: h = {h}");
                // The failing evaluation lies at or after t = 0.1, the time reached before it.
                reached(&e, 0.0..0.2);
            }
        }
    }
}

#[test]
fn non_finite_hub_torque() {
    let hub = FreeHub::new(5.0, |t, _| if t < 0.1 { 10.0 } else { f64::NAN });
    let cfg = NumericConfig {
        elements: 2,
        ..NumericConfig::default()
    };
    for m in [Method::Ndf, Method::Radau5, Method::Dopri5] {
        let mut beam = NumericFreeBeam::new(cfg.clone(), hub.clone()).unwrap();
        let e = run(&mut beam, m);
        assert!(matches!(e, Error::NonFinite { .. }), "{m}: {e:?}");
        reached(&e, 0.0..0.2);
    }
}

#[test]
fn step_cap() {
    for m in Method::ALL {
        let mut sys = Blade::default();
        let e = sys
            .simulator()
            .solver(m)
            .max_steps(25)
            .run(0.0..=15.0)
            .map_err(Error::into_cause);
        let Err(e @ Error::MaxSteps { max_steps: 25, .. }) = e else {
            panic!("{m}: expected MaxSteps, got {e:?}");
        };
        let stats = e.stats().unwrap();
        assert!(stats.steps + stats.failed <= 25, "{m}: {stats:?}");
        assert!(e.time().unwrap() > 0.0 && e.time().unwrap() < 15.0, "{e}");
        assert!(e.to_string().contains("step cap of 25"), "{e}");
    }
}

#[test]
fn wall_clock_budget_from_the_builder() {
    let e = Blade::default()
        .simulator()
        .max_wall_time(std::time::Duration::ZERO)
        .run(0.0..=15.0)
        .expect_err("a spent budget");
    assert!(matches!(e.cause(), Error::WallClock { .. }), "{e}");
    let run = e.partial_run().expect("the run so far");
    assert_eq!(run.times(), [0.0]);
    assert_eq!(run.tip().iter().count(), 1);
}

#[test]
fn a_failed_system_runs_again_after_its_law_is_replaced() {
    let mut blade = generated(nan_later);
    assert!(blade.simulate(0.0..=0.2).is_err());
    let mut blade = blade.with_rotation(scene::rotation()).unwrap();
    let run = blade.simulate(0.0..=0.2).unwrap();
    assert!(run.stats().steps > 0);
}

beam_system! {
    /// Model 2 of the paper on the benchmark scene: its strain energy is unbounded below.
    struct Model2 {
        elements: 4,
        shear: true,
        geometric_order: 1,
        rotation: spin_up(6.0, 15.0),
    }
}

/// Model 2 breaks down near t = 1.3 s (FORMULATION.md §3): the error keeps the run up to there,
/// readable like a finished one, and says that the state grew while the step size collapsed.
#[test]
fn a_failed_run_keeps_its_history() {
    let e = Model2::default()
        .simulate(0.0..=15.2)
        .expect_err("model 2 breaks down");
    let t_fail = e.time().unwrap();
    assert!((1.2..1.4).contains(&t_fail), "{e}");
    let run = e.partial_run().expect("a partial run");
    assert_eq!(run.stats(), e.stats().unwrap());
    assert_eq!(e.partial().unwrap(), run.solution());
    // The default output grid (every 0.05 s) up to the failure, then the last accepted step,
    // at the time reached.
    let times = run.times();
    let (last, grid) = times.split_last().unwrap();
    assert_eq!(grid.len(), (t_fail / 0.05).floor() as usize + 1);
    assert!(grid
        .iter()
        .enumerate()
        .all(|(k, t)| (t - 0.05 * k as f64).abs() < 1e-12));
    assert_eq!(*last, t_fail);
    let tip = run.tip();
    assert!(tip
        .iter()
        .all(|(_, ux, uy)| ux.is_finite() && uy.is_finite()));
    // By then the tip deflection had exceeded the beam's length (10 m) by far.
    let (peak, _) = tip.peak_uy();
    assert!(peak.abs() > 10.0, "peak tip deflection {peak} m");
    // As `main` prints it (README, `Error`'s documentation).
    println!("Error: {e:?}");
    let message = e.to_string();
    assert!(
        message.contains("too small") && message.contains("the state grew"),
        "{message}"
    );
}

/// The numeric formalism's model 2 (the same 4 Timoshenko elements, default solver) breaks
/// down at the same time as the generated one: the energy unbounded below is the model's, not
/// a defect of either formalism's code.
#[test]
fn the_numeric_model_2_breaks_down_where_the_generated_one_does() {
    let generated = Model2::default()
        .simulate(0.0..=15.2)
        .expect_err("model 2 breaks down");
    let mut numeric = NumericBeam::new(NumericConfig {
        elements: 4,
        shear: true,
        geometric_order: 1,
        ..NumericConfig::default()
    })
    .unwrap();
    let e = numeric
        .simulator()
        .run(0.0..=15.2)
        .expect_err("numeric model 2 breaks down");
    let (t_generated, t_numeric) = (generated.time().unwrap(), e.time().unwrap());
    assert!((1.2..1.4).contains(&t_numeric), "{e}");
    assert!(
        (t_numeric - t_generated).abs() < 1e-2,
        "numeric {t_numeric}, generated {t_generated}"
    );
    assert!(e.to_string().contains("the state grew"), "{e}");
}

/// An event ends model 2's run where its tip deflection passes the beam's length (10 m), before
/// the breakdown: the run is `Ok`, ends at the crossing (measured t = 1.29554 s, 0.1 ms before
/// the step size collapses), and its last tip deflection is the length (the root of the
/// interpolant, to rounding).
#[test]
fn an_event_stops_model_2_where_its_tip_passes_the_beam_length() {
    let mut model = Model2::default();
    let uy = model.elastic_offset() + model.dof() - 2;
    let length = model.params().length;
    let run = model
        .simulator()
        .stop_when(move |_, y| y[uy].abs() - length)
        .run(0.0..=15.2)
        .expect("the event ends the run before the breakdown");
    assert_eq!(run.events().len(), 1);
    let hit = &run.events()[0];
    assert!((1.0..1.2956).contains(&hit.t), "t = {}", hit.t);
    assert_eq!(*run.times().last().unwrap(), hit.t);
    let (_, tip_uy) = run.tip().iter().last().map(|(_, x, y)| (x, y)).unwrap();
    assert!(
        (tip_uy.abs() - length).abs() < 1e-9 * length,
        "u_y = {tip_uy}"
    );
}

/// A kernel of no elements (a user's `ElementKernel` gone wrong).
struct NoElements(ElementSection);

impl flexbeam::ElementKernel for NoElements {
    fn elements(&self) -> usize {
        0
    }
    fn shear_parameter(&self, _k: usize) -> f64 {
        0.0
    }
    fn section(&self, _k: usize) -> &ElementSection {
        &self.0
    }
    fn mass(&self, _k: usize, _m: &mut flexbeam::assembly::Block6) {}
    fn force(
        &self,
        _k: usize,
        _e: &[f64; 6],
        _d: &[f64; 6],
        _w: f64,
        _alpha: f64,
        _out: &mut [f64; 6],
    ) {
    }
}

/// An assembly of a kernel without elements is refused when it is built (it had a length of
/// infinity per element, and setting a tip body or point masses then panicked).
#[test]
fn a_kernel_without_elements_is_refused() {
    let params = BeamParams::default();
    let kernel = NoElements(ElementSection::uniform(&params, 1.0));
    let err = flexbeam::Assembly::new(kernel, params, constant(1.0), Damping::None)
        .err()
        .expect("refused");
    assert!(
        matches!(
            err,
            Error::InvalidParameter {
                field: "elements",
                ..
            }
        ),
        "{err}"
    );
}

/// Parameters each in range that leave the element matrices out of the range of f64 together
/// (a length of 1e-300 makes `E I / l^3` infinite; a mass per length of 1e308 makes `rho A l`
/// so) are refused when the beam is built, naming the element property, for the generated and
/// the numeric formalism alike. Such a beam was built, and its first integration step failed
/// on a mass or force that was not finite.
#[test]
fn parameters_out_of_range_together_are_refused() {
    for (params, property) in [
        (
            BeamParams {
                length: 1e-300,
                ..BeamParams::default()
            },
            "E I / l^3",
        ),
        (
            // The density 1e298 and rho I in range, rho A l = 2.5e308 not.
            BeamParams {
                mass_per_length: 1e308,
                area: 1e10,
                ..BeamParams::default()
            },
            "rho A l",
        ),
        (
            // Each field in range, the density 1e313 and so rho I not: refused by the
            // parameters' own check, before the elements are built.
            BeamParams {
                mass_per_length: 1e308,
                area: 1e-5,
                ..BeamParams::default()
            },
            "rho I",
        ),
    ] {
        let generated = Blade::new(params).err().expect("refused").to_string();
        let config = NumericConfig {
            params,
            ..NumericConfig::default()
        };
        let numeric = NumericBeam::new(config).expect_err("refused").to_string();
        for err in [generated, numeric] {
            assert!(
                err.contains(property) && err.contains("out of the range of f64"),
                "{err}"
            );
        }
    }
}

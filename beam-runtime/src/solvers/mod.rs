//! Integrators for `M(t, y) y' = F(t, y)`.
//!
//! | [`Method`] | scheme | reference |
//! |---|---|---|
//! | `Ndf`, `Bdf` | variable order 1-5, quasi-constant step, backward differences (`ode15s`) | Shampine & Reichelt 1997 |
//! | `Trapezoidal` | trapezoidal rule with its free interpolant (`ode23t`) | Shampine & Hosea 1996 |
//! | `TrBdf2` | TR-BDF2, `gamma = 2 - sqrt 2` (`ode23tb`) | Bank et al. 1985; Hosea & Shampine 1996 |
//! | `Radau5` | Radau IIA order 5 (`RADAU5`) | Hairer & Wanner 1996 |
//! | `Dopri5` | explicit Dormand-Prince 5(4) (`DOPRI5`, `ode45`) | Hairer, Norsett & Wanner 1993 |
//!
//! - L. F. Shampine, M. W. Reichelt, *The MATLAB ODE Suite*, SIAM J. Sci. Comput. 18 (1997) 1-22.
//! - M. E. Hosea, L. F. Shampine, *Analysis and implementation of TR-BDF2*, Appl. Numer. Math. 20
//!   (1996) 21-37.
//! - E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II*, 2nd ed., Springer 1996.
//!
//! # Stability-limit detection (NDF/BDF)
//!
//! BDF and NDF of orders 3-5 are not A-stable, and undamped structures have eigenvalues on the
//! imaginary axis far out (the beam's axial and shear modes). When `h lambda` of such a mode lies
//! in the instability region of the order in use, the mode grows from rounding level until the
//! error test rejects steps, and the integration crawls at `h ~ 1/|lambda|`. With
//! `max_order >= 3` and [`Options::stability_detection`] (the default), the NDF/BDF code
//! computes the eigenvalues of `M^-1 J` whenever it forms a Jacobian (up to 64 states; above,
//! those near the imaginary axis are examined through the factored iteration matrix, as Ritz
//! values of `(M - c J)^-1 M` from a short Arnoldi process, and where they do not give every
//! eigenvalue near the axis, the spectral radius of `M^-1 J` bounds them) and does not use an
//! order `k >= 3` with a step `h` for which the characteristic polynomial of the order-`k`
//! formula at `h lambda` has a root outside the unit circle (decided by the Schur-Cohn test, for
//! eigenvalues at least 50 degrees from the negative real axis, with `Re lambda <= 0` and
//! `|h lambda| >= 1/2`; for a large system, Ritz values near the axis on either side of it,
//! of moduli that the steps judged can make unstable, call for the bound).
//! Every intervention is counted in [`Stats::order_caps`](crate::Stats::order_caps). Measured
//! on the paper's spin-up benchmark in the numeric formalism (4 elements, rtol 1e-3, atol 1e-6,
//! `t` in `[0, 15]`; `cargo test --release -p beam-runtime --test solvers_beam -- --ignored
//! --nocapture`): NDF of maximum order 5 takes 497 steps with detection and 184,132 without
//! (BDF: 599 and 144,126); the order-2 NDF takes 497, Radau IIA 121. Problems without such eigenvalues (ROBER, HIRES, the heat equation on 200
//! nodes of `tests/solvers.rs`: 95 steps at rtol 1e-7, as without the mechanism) are
//! unaffected.
//!
//! # Newton matrices
//!
//! Every implicit method factorizes its iteration matrix `cm M - cj J` through the `newton`
//! module: for a system with [`SecondOrder`](crate::SecondOrder) structure (mass `diag(I, M_q)`,
//! Jacobian `[[0, I], [J_q, J_v]]`, checked on the first Jacobian) the velocity block is
//! eliminated and only `cm^2 M_q - cm cj J_v - cj^2 J_q` of size `n` is factorized (Radau IIA's
//! complex system with the complex shift), dense for small systems and as a band matrix (band
//! LU with partial pivoting) where that costs less (at the beam's half-bandwidth 5, from 19
//! coordinates: 7 elements); the band comes from [`OdeSystem::jacobian_pattern`] when the system
//! offers it, otherwise from the non-zeros of `M_q` and of each new Jacobian. A free hub
//! (state-dependent mass whose angle couples to every coordinate) has that band bordered by one
//! dense row and column, factorized by the band LU of the elastic block and the Schur
//! complement of the hub entry (dense below 7 elements as well). Statistics count
//! one LU per factorization and one solve per back-substitution as before. After set-up the
//! integrators allocate nothing per step (`tests/solvers_alloc.rs`), the eigenvalues of the
//! stability mechanism included.
//!
//! A system that lists the structural non-zeros of its Jacobian and mass
//! ([`OdeSystem::jacobian_pattern`],
//! [`OdeSystem::mass_pattern`], as generated systems do) gets
//! matrices that stay zero outside them and writes only the listed entries; set-up, Jacobian
//! evaluation and the Newton matrix then cost time in proportion to the non-zeros, not to the
//! square of the state size (768 coordinates: the reduced Newton matrix factorized in 93 µs
//! banded against 3.8 ms dense; `cargo bench --bench solvers`, `report/performance.md`).
//!
//! # Tolerances of the second-order methods
//!
//! The trapezoidal rule and TR-BDF2 control the local error per step, as `ode23t` and `ode23tb`
//! do; their global error then grows like `rtol^(2/3)` and is some 30 to 600 times rtol at 1e-6
//! on the stiff test set. With [`Options::proportional_tolerance`] (the default) they control it below
//! rtol 1e-3 to `10^1.5 rtol^1.5` instead, RADAU5's device for tolerance proportionality, so
//! that the digits follow `-log10 rtol` (TR-BDF2 at rtol 1e-6: 4.3-5.6 digits on ROBER, HIRES,
//! VDPOL and OREGO, 3.2-4.6 with MATLAB's control; `tests/stiff_test_set.rs`). At rtol 1e-3 and above nothing changes.
//!
//! # Where the methods depart from MATLAB's
//!
//! Each departure is an option or a documented constant, measured on the beam and on the stiff
//! test set, and none changes a formula or its order:
//!
//! - NDF/BDF: the propagated error estimate ([`Options::propagated_estimate`], default on),
//!   the larger of `ode15s`'s and the estimate carried through the iteration matrix; it keeps
//!   a fine mesh's stiff axial coordinates from driving the order-1 rejection cascades of
//!   `ode15s` (64 elements: 94 steps instead of 161; the undamped stiff oscillator at rtol
//!   1e-5, order 2: 1,473 steps instead of 13,697, and closer to the exact solution; printed
//!   by the ignored tests of `tests/solvers_beam.rs` and `tests/stiff_oscillator.rs`).
//! - Trapezoidal rule and TR-BDF2: tolerance proportionality (above); Newton increments that
//!   stop shrinking are accepted as converged within ten times the rounding noise a step
//!   puts into a second-order system's velocities (the estimate of the `noise` module) or at
//!   `ode23t`'s rounding level of the state, and are a failure above it.
//! - TR-BDF2: both stages predicted by extrapolating the derivatives of the previous step
//!   with this one's, a fresh Jacobian after a slowly contracting step, and the BDF2 stage
//!   accepted only once its last increment is within the tolerance (see the `trbdf2`
//!   module).
//! - Every method: a step is the difference the time can take, `(t + h) - t`, before it is
//!   made, with the backward differences or scaled derivatives scaled to it (`ode15s` sets
//!   `h = tnew - t` after its differences were scaled to the step proposed), and initial step
//!   guesses are raised to the smallest step
//!   `16 eps |t0|`. Far from the origin of time (a clock in seconds since 1970) the two
//!   differ by up to half a unit in the last place of `t`; with it the runs from `t0 = 1.7e9`
//!   are as accurate as from 0 (`tests/solvers.rs`, `a_late_start_time_costs_no_accuracy`).
//!   Radau IIA also ends on `tf` a step proposed within 0.01 % of it (see the `radau5`
//!   module).
//! - Radau IIA: from the second Newton increment on, one within ten times the estimated
//!   rounding noise of a second-order system's velocities is converged, where the weights are
//!   floored at that noise and the steps are not fixed (see the `radau5` module; the
//!   trapezoidal rule's and TR-BDF2's test above applies to increments that stopped shrinking,
//!   with or without the floor); the NDF/BDF keep `ode15s`'s iteration. The velocities'
//!   weights of every implicit method are floored at that noise
//!   ([`Options::rounding_floor`]), for an identity mass too.
//!
//! # Stepping
//!
//! [`Stepper`] advances an integration one step at a time, to a time through the method's
//! dense output, or to exactly a time, lets the system be changed between steps and watches
//! event functions as [`integrate_with_events`] does (see the `stepper` and `events`
//! modules); [`integrate`] is a stepper driven to `tf`, with the same steps.
//!
//! Every method takes the same [`Options`] and returns a [`Solution`] with MATLAB statistics.
//! Jacobians are the system's own when it has one, otherwise forward differences (whose function
//! evaluations count as `fevals`). Invalid input, a non-finite state, right-hand side or Jacobian,
//! step-size underflow, repeated Newton failure and the step cap are reported as typed
//! [`Error`]s carrying the time reached and the statistics so far; nothing panics on user input.
//! A right-hand side that is not finite at a trial point of a step (a Newton iterate, a stage)
//! fails the attempt, not the run: the step is retried smaller, as after a diverging
//! iteration, so that equations defined on part of the state space only survive a step that
//! overshoots out of it. It is the error at an accepted point (where a step starts), with a
//! fixed step size, when the step size underflows on it, and after 50 such attempts in a row.

// Dense numerical kernels read best with index loops; method coefficients are quoted in full.
#![allow(clippy::needless_range_loop, clippy::excessive_precision)]

mod config;
mod control;
mod dopri5;
mod eigen;
mod events;
mod jacobian;
mod linalg;
mod mass;
mod ndf_bdf;
mod newton;
mod noise;
mod norms;
mod one_step;
mod options;
mod output;
mod problem;
mod radau5;
mod stability;
mod stage_newton;
mod stepper;
pub mod test_problems;
mod trapezoidal;
mod trbdf2;

pub use events::{Direction, Event, EventHit};
pub use options::{AbsTol, Method, Options, Solution};
pub use stepper::Stepper;

#[doc(hidden)]
pub use eigen::eigen_timing;
#[doc(hidden)]
pub use newton::newton_timing;

use crate::error::{Error, Time};
use crate::system::OdeSystem;
use config::{validate, Config};
use control::smallest_step;
pub(crate) use eigen::eigenvalues as eigen_values;
pub(crate) use linalg::{BandLu, BorderedLu};
use output::{Output, SizeHistory};

/// Integrates `system` from `t0` to `tf` starting at `y0` with `method`.
///
/// Returns the solution at every step (including `t0`), or at exactly
/// [`Options::output_times`] through the method's interpolant when those are given.
pub fn integrate<S: OdeSystem>(
    method: Method,
    system: &mut S,
    t0: f64,
    tf: f64,
    y0: &[f64],
    options: &Options,
) -> Result<Solution, Error> {
    integrate_with_events(method, system, t0, tf, y0, options, Vec::new())
}

/// [`integrate`] with event functions: the crossings of each [`Event`] are located on the
/// dense output and listed in [`Solution::events`]; a terminal event ends the run at its
/// crossing, the last point of the solution (see [`Event`]).
///
/// ```
/// use beam_runtime::solvers::{integrate_with_events, Direction, Event};
/// use beam_runtime::solvers::test_problems::Spiral;
/// use beam_runtime::{Method, Options};
///
/// // Stop where the first component falls through zero.
/// let stop = Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Falling).terminal();
/// let sol = integrate_with_events(
///     Method::Radau5, &mut Spiral, 0.0, 10.0, &Spiral::exact(0.0), &Options::default(),
///     vec![stop],
/// )
/// .unwrap();
/// let hit = &sol.events[0];
/// assert_eq!(*sol.t.last().unwrap(), hit.t);
/// assert!(hit.y[0].abs() < 1e-12);
/// ```
pub fn integrate_with_events<S: OdeSystem>(
    method: Method,
    system: &mut S,
    t0: f64,
    tf: f64,
    y0: &[f64],
    options: &Options,
    events: Vec<Event<'_>>,
) -> Result<Solution, Error> {
    let cfg = validate(system.size(), t0, tf, y0, options)?;
    run(method, system, &cfg, y0, events)
}

/// Integrates with a fixed step size `h` (rounded so that it divides the span): every step is
/// accepted and no step size control takes place. For convergence studies; the NDF/BDF family
/// still raises its order up to `max_order` during the start.
#[doc(hidden)]
pub fn integrate_fixed_step<S: OdeSystem>(
    method: Method,
    system: &mut S,
    t0: f64,
    tf: f64,
    y0: &[f64],
    h: f64,
    options: &Options,
) -> Result<Solution, Error> {
    let mut cfg = validate(system.size(), t0, tf, y0, options)?;
    if !(h.is_finite() && h > 0.0) {
        return Err(Error::InvalidInput {
            field: "h",
            reason: format!("{h} is not a positive finite number"),
        });
    }
    let steps = ((tf - t0) / h).round().max(1.0);
    cfg.fixed_step = Some((tf - t0) / steps);
    cfg.hmax = tf - t0;
    run(method, system, &cfg, y0, Vec::new())
}

/// The run: the [`Stepper`] driven to `tf` (or a terminal event), its output collected.
fn run<S: OdeSystem>(
    method: Method,
    system: &mut S,
    cfg: &Config,
    y0: &[f64],
    events: Vec<Event<'_>>,
) -> Result<Solution, Error> {
    let mut out = Output::new(cfg, y0);
    let result = match Stepper::with_config(method, system, cfg.clone(), y0) {
        // A failure in the set-up: the statistics are the error's.
        Err(e) => {
            let stats = e.stats().copied();
            Err((e, stats, Vec::new()))
        }
        Ok(mut stepper) => match events.into_iter().try_for_each(|e| stepper.add_event(e)) {
            // An event function unusable at the initial point: nothing was integrated.
            Err(e) => Err((e, None, Vec::new())),
            Ok(()) => match stepper.drive(&mut out) {
                Ok(()) => Ok((*stepper.stats(), stepper.take_events())),
                Err(e) => Err((e, Some(*stepper.stats()), stepper.take_events())),
            },
        },
    };
    match result {
        Ok((stats, hits)) => Ok(out.finish(stats, hits)),
        Err((e, None, _)) => Err(e),
        Err((e, Some(stats), hits)) => {
            let diagnosis = diagnose(&e, out.sizes(), cfg.t0, cfg.tf);
            let partial = out.partial(stats, hits);
            Err(Error::Stopped {
                cause: Box::new(e),
                diagnosis,
                partial: Box::new(partial),
                run: None,
            })
        }
    }
}

/// What the state history of a failed run suggests happened, in words: from the size of the
/// state over every step (`sizes`), whatever the output times.
fn diagnose(e: &Error, sizes: &SizeHistory, t0: f64, tf: f64) -> String {
    let t_end = sizes.last_time().unwrap_or(t0);
    let end = sizes.last_size();
    // The state's size up to nine tenths of the time reached, against its size at the end:
    // a solution running away to a singularity (`1 / (t* - t)`) grows by orders of
    // magnitude over the last tenth; one that meets a jump in the equations, or that starts
    // from rest and moves smoothly, does not. (Steady exponential growth shows only when it
    // is fast on the scale of the time reached.) A state at rest over all that time says
    // nothing either way.
    // The history is known up to the end of the last bucket by then (always some: the first
    // holds the initial state).
    let (before, t_before) = sizes
        .largest_up_to(t0 + 0.9 * (t_end - t0))
        .unwrap_or((0.0, t0));
    let grew = if !end.is_finite() {
        Some(true)
    } else if before > 0.0 {
        Some(end > 10.0 * before)
    } else if end == 0.0 {
        Some(false)
    } else {
        None
    };
    let short = |t: f64| {
        if t == 0.0 || (1e-3..1e9).contains(&t.abs()) {
            format!("{t:.4}")
        } else {
            format!("{t:.3e}")
        }
    };
    let history = format!(
        "the largest state component was {before:.3e} up to t = {} and {end:.3e} at t = {}",
        short(t_before),
        short(t_end)
    );
    let t_end_all = Time(t_end);
    // Far from the origin of time the smallest step (16 eps |t|) is coarse: a collapse to it,
    // where it exceeds a billionth of the span, may be the resolution of `t`, not the
    // equations.
    let resolution = match e {
        Error::StepSizeTooSmall { t, h, .. } | Error::NewtonFailure { t, h, .. } => {
            let floor = smallest_step(*t);
            (floor > 1e-9 * (tf - t0) && h.abs() <= 2.0 * floor).then_some((*t, floor))
        }
        _ => None,
    };
    let what = match (e, resolution) {
        (Error::StepSizeTooSmall { .. } | Error::NewtonFailure { .. }, _) if grew == Some(true) => {
            format!(
                "the step size collapsed while the state grew ({history}): the solution is likely \
             unbounded (an unstable model, energy growing without bound, or a finite-time \
             singularity)"
            )
        }
        (_, Some((t, floor))) => {
            format!(
                "the step size reached the resolution of the time ({history}): at t = {t:e} no \
                 step is shorter than {floor:.1e}, {:.1e} of the span, and the equations need \
                 shorter ones at this tolerance; with the time counted from the start of the run \
                 (t0 = 0) steps down to {:.1e} are possible",
                floor / (tf - t0),
                smallest_step(tf - t0)
            )
        }
        (Error::StepSizeTooSmall { .. } | Error::NewtonFailure { .. }, _) if grew.is_none() => {
            format!(
                "the step size collapsed as the state left rest ({history}): a singularity or a \
             discontinuity of the equations near t = {t_end_all}, or a solution growing without \
             bound"
            )
        }
        (Error::StepSizeTooSmall { .. } | Error::NewtonFailure { .. }, _) => format!(
            "the step size collapsed without the state growing ({history}): likely a \
             discontinuity or singularity of the equations near t = {t_end_all} (a jump in a \
             prescribed law or load, a singular mass)"
        ),
        (Error::MaxSteps { h, t, .. }, _) => {
            let steps = ((tf - t) / h).abs().ceil();
            let steps = if steps < 1e15 {
                format!("{steps:.0}")
            } else {
                format!("{steps:.1e}")
            };
            format!(
                "at the last step size {h:.3e} the remaining span needs about {steps} more steps: \
                 the problem is stiff for this method, the tolerance tighter than the model's \
                 rounding allows, or the solution unbounded ({history})"
            )
        }
        (Error::WallClock { .. }, _) => {
            format!("the run was stopped by its wall-clock budget ({history})")
        }
        (Error::NonFinite { .. }, _) if grew == Some(true) => {
            format!("the equations overflowed as the state grew ({history})")
        }
        (Error::NonFinite { .. }, _) => {
            format!("the equations were evaluated where they are not defined ({history})")
        }
        _ => history,
    };
    format!("{what}; the solution up to t = {t_end_all} is kept (`Error::partial`)")
}

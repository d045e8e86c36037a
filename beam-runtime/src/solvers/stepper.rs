//! Stepping: one integration advanced a step at a time.
//!
//! Every method keeps its state between steps in a type of its own that implements
//! [`Scheme`]: take one accepted step (with the rejected attempts, step-size and order choices
//! it needs), report the current point, and interpolate within the last step. [`Stepper`] owns
//! one of them together with the counted access to the system and the event functions, and is
//! both the public stepping API and the driver of [`integrate`](super::integrate): every
//! `step` locates the events' crossings on the step's interpolant, and a run is `step`
//! repeated up to `tf` or a terminal event, with the output times served from the interpolant
//! after every step ([`Stepper::drive`]), so there is one loop for both.
//!
//! What a method decides after an accepted step (NDF/BDF's order and step size, the one-step
//! methods' next step size, Radau IIA's with `F` at the new point) is made at the start of the
//! next step, not at the end of this one: a run that ends, or a stepper that is dropped, does
//! not pay for it, and a change of the system between steps ([`Stepper::system_mut`]) is seen
//! by it.

use super::config::{validate, Config};
use super::control::smallest_step;
use super::dopri5::Dopri5;
use super::events::{Event, EventHit, Events};
use super::ndf_bdf::Ndf;
use super::one_step::OneStep;
use super::options::{Method, Options};
use super::output::Output;
use super::problem::Problem;
use super::radau5::Radau5;
use super::trapezoidal::Trapezoidal;
use super::trbdf2::TrBdf2;
use crate::error::{Error, Time};
use crate::stats::Stats;
use crate::system::OdeSystem;

/// The per-method state of an integration between steps.
pub(crate) trait Scheme {
    /// Takes one accepted step from the current point (the rejected attempts included).
    fn step<S: OdeSystem>(&mut self, p: &mut Problem<'_, S>) -> Result<(), Error>;
    /// The current time: the end of the last accepted step (`t0` before the first).
    fn time(&self) -> f64;
    /// The state at [`time`](Self::time).
    fn state(&self) -> &[f64];
    /// The start of the last accepted step (`t0` before the first).
    fn t_start(&self) -> f64;
    /// The method's interpolant of the last accepted step at `t` into `y`.
    fn interpolate(&self, t: f64, y: &mut [f64]);
    /// The system changed: the next step re-evaluates what depends on it (mass, `F` and
    /// Jacobian at the current point, iteration matrices), and after a
    /// [`Change::Restart`] starts the method afresh from the current point.
    fn system_changed(&mut self, change: Change);
    /// Moves the end the steps stop at to `tf` (after the current point): the step that
    /// reaches it is shortened or stretched to end there, as at the end of the span.
    fn set_end(&mut self, tf: f64);
}

/// A change of the system between steps, as the next step must take it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Change {
    /// None since the last step.
    #[default]
    None,
    /// The equations changed at the current point but the solution stays smooth there (a
    /// parameter or an input that varies continuously): what depends on the system is
    /// re-evaluated, and the method's history (order, step size, differences) is kept.
    Refresh,
    /// The equations changed discontinuously (a switched input, a jump of a law): the method
    /// also starts afresh from the current point as from an initial one, at order 1 with an
    /// initial step size chosen there.
    Restart,
}

/// [`Scheme`]'s accessors for a method that keeps the last step's start in `t` and its end in
/// `tnew` and `ynew` (the move to the new point made at the start of the next step, while
/// `pending`), and notes a change of the system in `change`.
/// `deferred_point!(f)`: the same fields in the method's field `f`.
macro_rules! deferred_point {
    ($($f:ident)?) => {
        fn time(&self) -> f64 {
            self$(.$f)?.tnew
        }

        fn state(&self) -> &[f64] {
            &self$(.$f)?.ynew
        }

        fn t_start(&self) -> f64 {
            if self$(.$f)?.pending {
                self$(.$f)?.t
            } else {
                self$(.$f)?.tnew
            }
        }

        fn system_changed(&mut self, change: $crate::solvers::stepper::Change) {
            self$(.$f)?.change = self$(.$f)?.change.max(change);
        }
    };
}
pub(crate) use deferred_point;

/// [`Scheme`]'s accessors for a method that moves to the new point at the end of each step:
/// the current time in the field `$t`, the state in `$y`, the last step's start in `$start`,
/// and a change of the system noted in `change`.
macro_rules! current_point {
    ($t:ident, $y:ident, $start:ident) => {
        fn time(&self) -> f64 {
            self.$t
        }

        fn state(&self) -> &[f64] {
            &self.$y
        }

        fn t_start(&self) -> f64 {
            self.$start
        }

        fn system_changed(&mut self, change: $crate::solvers::stepper::Change) {
            self.change = self.change.max(change);
        }
    };
}
pub(crate) use current_point;

/// The state of one of the methods.
enum State {
    Ndf(Box<Ndf>),
    Trapezoidal(Box<Trapezoidal>),
    TrBdf2(Box<TrBdf2>),
    Radau5(Box<Radau5>),
    Dopri5(Box<Dopri5>),
}

/// `$body` with `$s` bound to the method's state.
macro_rules! dispatch {
    ($state:expr, $s:ident => $body:expr) => {
        match $state {
            State::Ndf($s) => $body,
            State::Trapezoidal($s) => $body,
            State::TrBdf2($s) => $body,
            State::Radau5($s) => $body,
            State::Dopri5($s) => $body,
        }
    };
}

/// An integration of `M(t, y) y' = F(t, y)` over `[t0, tf]` advanced one step at a time.
///
/// [`step`](Self::step) takes one step of the method's own choosing; [`advance_to`](Self::advance_to)
/// steps past a time and interpolates there; [`stop_at`](Self::stop_at) fits the last step to
/// end on a time, so that the integration stands exactly there (for a change that must apply
/// from that time on).
///
/// The stepper borrows the system mutably for its lifetime; between steps
/// [`system_mut`](Self::system_mut) gives access to it, to change parameters or inputs (a
/// controller's torque, a rotation law): the next step then re-evaluates the mass, the
/// right-hand side and the Jacobian at the current point and refactorizes the iteration
/// matrices, keeping the method's history. After a discontinuous change
/// [`restart`](Self::restart) also starts the method afresh there (NDF/BDF at order 1, the
/// trapezoidal rule with a backward Euler step, TR-BDF2 without its predictor from the
/// previous step, each with a new initial step size). Without a change, stepping takes exactly
/// the steps of
/// [`integrate`](super::integrate) with the same arguments, with the same statistics:
/// `integrate` is this stepper driven to `tf`.
///
/// ```
/// use beam_runtime::solvers::test_problems::Spiral;
/// use beam_runtime::solvers::Stepper;
/// use beam_runtime::{Method, Options};
///
/// let mut system = Spiral;
/// let y0 = Spiral::exact(0.0);
/// let mut stepper =
///     Stepper::new(Method::Radau5, &mut system, 0.0, 2.0, &y0, &Options::default()).unwrap();
/// // One step at a time ...
/// stepper.step().unwrap();
/// assert!(stepper.t() > 0.0);
/// // ... or to given times, with the state there from the method's interpolant.
/// let y = stepper.advance_to(1.0).unwrap().to_vec();
/// assert!((y[0] - Spiral::exact(1.0)[0]).abs() < 1e-3);
/// while !stepper.finished() {
///     stepper.step().unwrap();
/// }
/// assert_eq!(stepper.t(), 2.0);
/// ```
pub struct Stepper<'a, S: OdeSystem> {
    method: Method,
    p: Problem<'a, S>,
    cfg: Config,
    state: State,
    /// The state at the last time [`advance_to`](Self::advance_to) reached.
    buf: Vec<f64>,
    /// Why the stepper cannot go on (a failed step leaves a method's state undefined).
    failed: Option<String>,
    /// How the system changed since the last step (`system_mut`, `restart`).
    changed: Change,
    /// The event functions watched after every step, and their crossings so far.
    events: Events<'a>,
    /// Where the stepper stands when the method's own state no longer says: the crossing of
    /// the terminal event that ended the integration, or the last accepted point before a
    /// failed step (whose attempts leave the method's buffers undefined).
    stand: Option<(f64, Vec<f64>)>,
    /// The point at the start of the current step, for `stand` after a failure.
    start: (f64, Vec<f64>),
    /// A stop that [`stop_at`](Stepper::stop_at) reached without a step: its time, less than
    /// the smallest step after the method's own (see there), reported as the current time
    /// until the next step.
    stop: Option<f64>,
}

/// The state of `method` set up at `(cfg.t0, y0)`.
fn start<S: OdeSystem>(
    method: Method,
    p: &mut Problem<'_, S>,
    cfg: &Config,
    y0: &[f64],
) -> Result<State, Error> {
    Ok(match method {
        Method::Ndf => State::Ndf(Box::new(Ndf::new(p, cfg, y0, false)?)),
        Method::Bdf => State::Ndf(Box::new(Ndf::new(p, cfg, y0, true)?)),
        Method::Trapezoidal => {
            let (s, tr) = OneStep::start(p, cfg, y0, Trapezoidal::START_POW)?;
            State::Trapezoidal(Box::new(Trapezoidal::new(s, tr)))
        }
        Method::TrBdf2 => {
            let (s, tr) = OneStep::start(p, cfg, y0, TrBdf2::START_POW)?;
            State::TrBdf2(Box::new(TrBdf2::new(s, tr)))
        }
        Method::Radau5 => State::Radau5(Box::new(Radau5::new(p, cfg, y0)?)),
        Method::Dopri5 => State::Dopri5(Box::new(Dopri5::new(p, cfg, y0)?)),
    })
}

impl<S: OdeSystem> std::fmt::Debug for Stepper<'_, S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Stepper")
            .field("method", &self.method)
            .field("t", &self.t())
            .field("tf", &self.cfg.tf)
            .field("stats", &self.p.stats)
            .finish_non_exhaustive()
    }
}

impl<'a, S: OdeSystem> Stepper<'a, S> {
    /// A stepper of `method` for `system` from `t0` with state `y0` up to `tf`, with `options`
    /// as for [`integrate`](super::integrate) (`tf` bounds the steps and sets the default
    /// largest step, a tenth of the span; [`Options::output_times`] is not used: ask for
    /// states with [`advance_to`](Self::advance_to); [`Options::max_wall_time`] counts from
    /// here, the caller's time between steps included). The set-up at `t0` (first Jacobian,
    /// initial step size) is done here; an invalid argument or a failure there is the error.
    pub fn new(
        method: Method,
        system: &'a mut S,
        t0: f64,
        tf: f64,
        y0: &[f64],
        options: &Options,
    ) -> Result<Self, Error> {
        // The output times are not the stepper's: not checked against its span either.
        let options = Options {
            output_times: None,
            ..options.clone()
        };
        let cfg = validate(system.size(), t0, tf, y0, &options)?;
        Self::with_config(method, system, cfg, y0)
    }

    /// The stepper of a validated configuration.
    pub(crate) fn with_config(
        method: Method,
        system: &'a mut S,
        cfg: Config,
        y0: &[f64],
    ) -> Result<Self, Error> {
        let cfg_t0 = cfg.t0;
        let mut p = Problem::new(system, &cfg);
        let state = start(method, &mut p, &cfg, y0)?;
        Ok(Stepper {
            method,
            p,
            buf: y0.to_vec(),
            cfg,
            state,
            failed: None,
            changed: Change::None,
            events: Events::none(y0.len()),
            stand: None,
            start: (cfg_t0, y0.to_vec()),
            stop: None,
        })
    }

    /// Watches `event` from the current point on: after every step its crossings are located
    /// on the step's interpolant and listed in [`events`](Self::events), and a terminal event
    /// ends the integration at its crossing, which becomes the current point
    /// ([`t`](Self::t), [`y`](Self::y); [`finished`](Self::finished) is then `true`, until
    /// [`resume`](Self::resume) goes on from there). The event's value at the current point
    /// must be finite. See the `events` module.
    pub fn add_event(&mut self, event: Event<'a>) -> Result<(), Error> {
        let (t, y) = (self.t(), self.y().to_vec());
        self.events.add(event, t, &y)
    }

    /// The crossings of the events so far, in time order.
    pub fn events(&self) -> &[EventHit] {
        &self.events.hits
    }

    /// Whether a terminal event ended the integration (at [`t`](Self::t)).
    pub fn stopped_by_event(&self) -> bool {
        // A stepper that stands apart from its method's state without having failed stands at
        // a terminal crossing.
        self.stand.is_some() && self.failed.is_none()
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The current time: the end of the last step (`t0` before the first), a stop that
    /// [`stop_at`](Self::stop_at) reached without a step, the crossing of the terminal event
    /// that ended the integration, or after a failed step the last point the integration
    /// reached.
    pub fn t(&self) -> f64 {
        match (&self.stand, self.stop) {
            (Some((t, _)), _) => *t,
            (None, Some(t)) => t,
            (None, None) => dispatch!(&self.state, s => s.time()),
        }
    }

    /// The state at [`t`](Self::t).
    pub fn y(&self) -> &[f64] {
        match &self.stand {
            Some((_, y)) => y,
            None => dispatch!(&self.state, s => s.state()),
        }
    }

    /// The end of the span, `tf`.
    pub fn tf(&self) -> f64 {
        self.cfg.tf
    }

    /// The start of the last step (`t0` before the first): [`interpolate`](Self::interpolate)
    /// serves times from here to [`t`](Self::t). After a failed step it is [`t`](Self::t):
    /// only the point reached is served.
    pub fn t_start(&self) -> f64 {
        if self.failed.is_some() {
            self.t()
        } else {
            dispatch!(&self.state, s => s.t_start())
        }
    }

    /// Whether the integration has reached `tf`, or a terminal event ended it.
    pub fn finished(&self) -> bool {
        self.stopped_by_event() || self.t() >= self.cfg.tf
    }

    /// The statistics so far.
    pub fn stats(&self) -> &Stats {
        &self.p.stats
    }

    /// The system, to read.
    pub fn system(&self) -> &S {
        self.p.sys
    }

    /// The system, to change between steps (parameters, inputs, laws). Its size, the kind of
    /// its mass and whether it has an analytic Jacobian must stay as they are (checked at the
    /// next step). The next step re-evaluates everything that depends on it at the current
    /// point (mass, right-hand side, Jacobian, iteration matrices, and the event functions,
    /// which may read what changed) and keeps the method's
    /// history (order, step size, differences): right for a change under which the solution
    /// stays smooth, and a change that does not alter the equations only costs that refresh.
    /// After a discontinuous change call [`restart`](Self::restart) as well.
    pub fn system_mut(&mut self) -> &mut S {
        self.changed = self.changed.max(Change::Refresh);
        self.p.sys
    }

    /// Restarts the method at the next step from the current point as from an initial one,
    /// after a discontinuous change of the system (through [`system_mut`](Self::system_mut)):
    /// a switched input, a jump of a law. Besides the refresh of `system_mut` the history
    /// goes: NDF/BDF start at order 1, the trapezoidal rule with a backward Euler step and
    /// TR-BDF2 without its predictor, each with a step size estimated at the current point as
    /// at `t0` (not [`Options::initial_step`](super::Options::initial_step), which is the
    /// run's first); Radau IIA keeps its step size and takes the next step as a first one (no
    /// extrapolation of its last collocation polynomial, no predictive control from the errors
    /// before the jump, a rejection cutting the step tenfold); Dormand-Prince only needs the
    /// refresh of its first stage. The error
    /// control would find the kink of a history carried across the jump too, at the price of
    /// rejected steps: `y' = -a y` with `a` from 1 to 5 at t = 1 costs NDF 20 failed steps
    /// without the restart and 2 with it (rtol 1e-8; `tests/stepping.rs`,
    /// `a_parameter_changed_between_steps_takes_effect`).
    pub fn restart(&mut self) {
        self.changed = Change::Restart;
    }

    /// Takes one step and returns the time reached: the step's end, or the crossing of a
    /// terminal event within it, where the integration ends. An error ends the stepper: it
    /// then stands at the start of the step that failed, the last point reached
    /// ([`t`](Self::t), [`y`](Self::y): with what the caller collected, the solution up to the
    /// failure; a step at whose end an event function was not finite is not kept, as in a
    /// run's partial solution), and later steps return [`Error::InvalidInput`] naming the
    /// failure. Past `tf` or a terminal event it is an error too ([`resume`](Self::resume)
    /// goes on after a terminal event).
    pub fn step(&mut self) -> Result<f64, Error> {
        if let Some(why) = &self.failed {
            return Err(Error::InvalidInput {
                field: "step",
                reason: format!("the stepper cannot go on: {why}"),
            });
        }
        if self.stopped_by_event() {
            return Err(self.ended_error("step"));
        }
        if self.finished() {
            return Err(Error::InvalidInput {
                field: "step",
                reason: format!(
                    "the integration has reached the end of its span {}",
                    Time(self.cfg.tf)
                ),
            });
        }
        // A stop reached without a step stands for the method's own point, where it goes on.
        self.stop = None;
        self.start.0 = self.t();
        let y = dispatch!(&self.state, s => s.state());
        self.start.1.copy_from_slice(y);
        let change = std::mem::take(&mut self.changed);
        if change != Change::None {
            self.check_system()?;
            dispatch!(&mut self.state, s => s.system_changed(change));
            // An event function may read what changed: its values at the current point are
            // taken anew, as the ones the step starts from.
            let restarted = self.events.restart_at(self.start.0, &self.start.1);
            self.failing(restarted)?;
        }
        let mut result = dispatch!(&mut self.state, s => s.step(&mut self.p));
        if result.is_ok() && !self.events.is_empty() {
            let events = &mut self.events;
            result = match dispatch!(&self.state, s => events.step(
                s.t_start(),
                s.time(),
                s.state(),
                &mut |ti, yi| s.interpolate(ti, yi),
            )) {
                Ok(Some(te)) => {
                    let ye = events.hits.last().expect("the terminal crossing").y.clone();
                    self.stand = Some((te, ye));
                    Ok(())
                }
                Ok(None) => Ok(()),
                Err(e) => {
                    // The run ends at the step's start, without the step the method had
                    // accepted: it counts as a failed one, as its work was spent.
                    self.p.stats.steps -= 1;
                    self.p.stats.failed += 1;
                    Err(e)
                }
            };
        }
        self.failing(result)?;
        Ok(self.t())
    }

    /// The error of a call that would go past the terminal event that ended the integration.
    /// `field` the argument or call (`step`, `t`, `t_stop`) that would have gone past it.
    fn ended_error(&self, field: &'static str) -> Error {
        Error::InvalidInput {
            field,
            reason: format!(
                "a terminal event ended the integration at t = {} (`resume` goes on from there)",
                Time(self.t())
            ),
        }
    }

    /// Goes on after a terminal event ended the integration, from its crossing with the state
    /// there: [`resume_from`](Self::resume_from) with [`y`](Self::y).
    pub fn resume(&mut self) -> Result<(), Error> {
        let y = self.y().to_vec();
        self.resume_from(&y)
    }

    /// Goes on after a terminal event ended the integration, from its crossing `t` with the
    /// state `y` (a jump the event stands for: an impact's reversed velocity, a released
    /// coupling), after any change of the system through [`system_mut`](Self::system_mut).
    /// The method starts there as at an initial point (order 1, a step size estimated there;
    /// the statistics go on). The events that were reported at the crossing start from zero
    /// there, as CVODE masks the roots it has just returned: the side they leave zero to is
    /// no new crossing, a return to it is. The other events are evaluated anew at `(t, y)`.
    /// An error if the stepper was not stopped by a terminal event, or for a `y` of another
    /// length or not finite.
    pub fn resume_from(&mut self, y: &[f64]) -> Result<(), Error> {
        if !self.stopped_by_event() {
            return Err(Error::InvalidInput {
                field: "resume",
                reason: "only a stepper that a terminal event stopped resumes".into(),
            });
        }
        if y.len() != self.p.n || !y.iter().all(|v| v.is_finite()) {
            return Err(Error::InvalidInput {
                field: "y",
                reason: format!(
                    "must hold {} finite values, got {} ({} not finite)",
                    self.p.n,
                    y.len(),
                    y.iter().filter(|v| !v.is_finite()).count()
                ),
            });
        }
        if self.changed != Change::None {
            self.check_system()?;
        }
        let t = self.t();
        let cfg = Config {
            t0: t,
            // The run's first step is not this one's: estimated at the crossing.
            h0: None,
            ..self.cfg.clone()
        };
        let started = start(self.method, &mut self.p, &cfg, y);
        let state = self.failing(started)?;
        self.state = state;
        self.stand = None;
        self.stop = None;
        self.changed = Change::None;
        self.start = (t, y.to_vec());
        self.buf.copy_from_slice(y);
        let resumed = self.events.resume_at(t, y);
        self.failing(resumed)
    }

    /// That the system, changed through [`system_mut`](Self::system_mut), kept what the
    /// method was set up for: its size, the kind of its mass and of its Jacobian. Otherwise
    /// the stepper fails.
    fn check_system(&mut self) -> Result<(), Error> {
        let p = &self.p;
        if p.sys.size() != p.n
            || p.sys.mass_kind() != p.mass_kind
            || p.sys.has_jacobian() != p.analytic_jac
        {
            return self.failing(Err(Error::InvalidInput {
                field: "system",
                reason: "the system changed its size, mass kind or Jacobian kind".to_string(),
            }));
        }
        Ok(())
    }

    /// `result`, after ending the stepper (standing at the start of the current step) if it
    /// is an error.
    fn failing<T>(&mut self, result: Result<T, Error>) -> Result<T, Error> {
        if let Err(e) = &result {
            self.fail(e.to_string());
        }
        result
    }

    /// Ends the stepper for `why`, standing at the start of the step that failed.
    fn fail(&mut self, why: String) {
        self.failed = Some(why);
        if self.stand.is_none() {
            self.stand = Some(self.start.clone());
        }
    }

    /// Steps until `t` is reached and returns the state at exactly `t`: the last step's end
    /// when it is `t`, otherwise the method's interpolant (the one that serves
    /// [`Options::output_times`] in [`integrate`](super::integrate), so that advancing to
    /// a sequence of times gives that run's output). `t` must lie in `[t_start, tf]`: not
    /// before the start of the last step, not beyond the span. When a terminal event ends the
    /// integration before `t`, the state returned is the one at its crossing, where the
    /// stepper stands ([`t`](Self::t), [`stopped_by_event`](Self::stopped_by_event)); once it
    /// stands there, a later `t` is an error.
    pub fn advance_to(&mut self, t: f64) -> Result<&[f64], Error> {
        if self.stopped_by_event() && t > self.t() {
            return Err(self.ended_error("t"));
        }
        if !(t.is_finite() && t >= self.t_start() && t <= self.cfg.tf) {
            return Err(Error::InvalidInput {
                field: "t",
                reason: format!(
                    "{} is outside [{}, {}] (the start of the last step and the end of the span)",
                    Time(t),
                    Time(self.t_start()),
                    Time(self.cfg.tf)
                ),
            });
        }
        while self.t() < t && !self.stopped_by_event() {
            self.step()?;
        }
        if self.at_current_point(t) {
            // The current point (the step's end, or a terminal event's crossing before `t`).
            let y = match &self.stand {
                Some((_, y)) => y,
                None => dispatch!(&self.state, s => s.state()),
            };
            self.buf.copy_from_slice(y);
        } else {
            dispatch!(&self.state, s => s.interpolate(t, &mut self.buf));
        }
        Ok(&self.buf)
    }

    /// Steps to exactly `t_stop` (after [`t`](Self::t), at most `tf`), the last step shortened
    /// or stretched to end there as at the end of the span, and returns the state there. The
    /// stepper's current point is then `t_stop`, so that a change of the system
    /// ([`system_mut`](Self::system_mut)) applies from `t_stop` on: a sampled controller's
    /// hold, an input that jumps at a known time. (With [`advance_to`](Self::advance_to) the
    /// integration may have passed `t`, and a change applies from where it stands.) The steps
    /// then differ from those of a run over the span. A terminal event before `t_stop` ends the
    /// integration at its crossing, and the state there is returned; once it stands there,
    /// `stop_at` is an error.
    ///
    /// A `t_stop` less than the smallest step `16 eps |t|` after the method's own time (a
    /// sample time summed up as `t += 0.1`, which falls a few units in the last place short
    /// of the end `tf` before it reaches it) is reached without a step: no step could be
    /// resolved there, and a step size fitted to it would leave the integration to recover
    /// from a step of a few units in the last place. The stepper then reports `t_stop` as its
    /// time, with the state of the method's point, and the next step goes on from that point.
    pub fn stop_at(&mut self, t_stop: f64) -> Result<&[f64], Error> {
        if self.stopped_by_event() {
            return Err(self.ended_error("t_stop"));
        }
        if !(t_stop.is_finite() && t_stop > self.t() && t_stop <= self.cfg.tf) {
            return Err(Error::InvalidInput {
                field: "t_stop",
                reason: format!(
                    "{} is outside ({}, {}] (after the current time, up to the end of the span)",
                    Time(t_stop),
                    Time(self.t()),
                    Time(self.cfg.tf)
                ),
            });
        }
        let own = dispatch!(&self.state, s => s.time());
        if self.failed.is_none() && t_stop - own < smallest_step(own) {
            self.stop = Some(t_stop);
            return Ok(self.y());
        }
        dispatch!(&mut self.state, s => s.set_end(t_stop));
        let mut result = Ok(0.0);
        while result.is_ok() && self.t() < t_stop && !self.stopped_by_event() {
            result = self.step();
        }
        let tf = self.cfg.tf;
        dispatch!(&mut self.state, s => s.set_end(tf));
        result?;
        Ok(self.y())
    }

    /// The method's interpolant of the last step at `t` (in
    /// `[t_start, t]`) into `y` (of the system's size); at [`t`](Self::t) itself, the state
    /// there.
    pub fn interpolate(&self, t: f64, y: &mut [f64]) -> Result<(), Error> {
        if !(t.is_finite() && t >= self.t_start() && t <= self.t()) {
            return Err(Error::InvalidInput {
                field: "t",
                reason: format!(
                    "{} is outside the last step [{}, {}]",
                    Time(t),
                    Time(self.t_start()),
                    Time(self.t())
                ),
            });
        }
        if y.len() != self.p.n {
            return Err(Error::InvalidInput {
                field: "y",
                reason: format!(
                    "length {} differs from the system size {}",
                    y.len(),
                    self.p.n
                ),
            });
        }
        if self.at_current_point(t) {
            y.copy_from_slice(self.y());
        } else {
            dispatch!(&self.state, s => s.interpolate(t, y));
        }
        Ok(())
    }

    /// Whether `t` (at most [`t`](Self::t)) is served by the current point: `t` itself, and
    /// after a stop reached without a step every time from the method's own on (the
    /// interpolant of the last step would be extrapolated there, and before the first step
    /// there is none).
    fn at_current_point(&self, t: f64) -> bool {
        t >= self.t() || (self.stop.is_some() && t >= dispatch!(&self.state, s => s.time()))
    }

    /// The run of [`integrate`](super::integrate): steps to `tf`, recording every step or the
    /// requested times in `out`, until `tf` or a terminal event.
    pub(crate) fn drive(&mut self, out: &mut Output) -> Result<(), Error> {
        loop {
            self.step()?;
            let (t, y, terminal) = (self.t(), self.y(), self.stopped_by_event());
            dispatch!(&self.state, s => out.step(t, y, terminal, |ti, yi| s.interpolate(ti, yi)));
            if self.finished() {
                return Ok(());
            }
        }
    }

    /// The crossings of the events, handed over at the end of a run.
    pub(crate) fn take_events(&mut self) -> Vec<EventHit> {
        std::mem::take(&mut self.events.hits)
    }
}

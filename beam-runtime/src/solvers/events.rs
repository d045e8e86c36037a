//! Event functions: zero crossings of `g(t, y)` located on the integrator's dense output, as
//! MATLAB's `Events` option and CVODE's root finding do.
//!
//! After every accepted step from `t_old` to `t_new` each event function is evaluated at the
//! new state. A sign change in the event's [`Direction`] is located on the step's interpolant
//! (the one that serves [`Options::output_times`](super::Options::output_times)) by the
//! Illinois variant of regula falsi, down to a bracket of a few units in the last place of `t`:
//! the crossing is then as accurate as the interpolant, whose error is of the order of the
//! local error the step was accepted with. Several crossings within one step are reported in
//! time order. A terminal event ends the integration at its crossing, which becomes the last
//! point of the solution; the run then returns `Ok` with a shorter span. A stepper goes on
//! from there with [`Stepper::resume`](super::Stepper::resume) (or from a state the event
//! stands for, [`Stepper::resume_from`](super::Stepper::resume_from): an impact's reversed
//! velocity), the events just reported starting from zero. The same events serve
//! [`integrate_with_events`](super::integrate_with_events) and a
//! [`Stepper`](super::Stepper) ([`Stepper::add_event`](super::Stepper::add_event)), whose run
//! is the same loop.
//!
//! The signs at the ends of a step are compared, as in MATLAB and CVODE: an event function
//! that crosses zero twice within one step (out and back) shows no sign change and is not
//! reported; a [`max_step`](super::Options::max_step) below the shortest excursion expected
//! rules that out. A step whose ends do show a change is sampled in eight equal parts on its
//! interpolant and every part with a crossing is located, so that of three crossings within
//! one step the first is found, not whichever the bracket converges to (and the others, where
//! they lie in other parts); so is a step that starts at an exact zero, which shows no sign
//! change whatever `g` does within it: the side it leaves zero to is read a hundred units in
//! the last place after the start (as CVODE does), so that a return is a sign change even
//! within the first eighth. A crossing is where `g` first reaches its new sign or
//! zero (of a function resting at zero over an interval, the interval's start), located with
//! a bisection forced wherever regula falsi keeps to one side (a flat crossing). Crossings at
//! the time of a terminal one are all reported, in the order the events were given. A value
//! that is not finite (NaN, infinite) at the initial point, at a step's end, at a sample or
//! during the location is an error ([`Error::InvalidInput`] naming the event), not a crossing
//! that never happens, unless a terminal crossing earlier in the step ends the integration
//! before it (a gap function's square root past a contact). After a change of the system
//! between a [`Stepper`](super::Stepper)'s steps every event is evaluated anew at the current
//! point, since it may read what changed.

use crate::error::{Error, Time};

/// Which sign changes of an event function count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// From negative to non-negative.
    Rising,
    /// From positive to non-positive.
    Falling,
    /// Either.
    Either,
}

/// The boxed event function `g(t, y)`.
type EventFn<'a> = Box<dyn FnMut(f64, &[f64]) -> f64 + 'a>;

/// An event function `g(t, y)` with its direction and whether it ends the integration.
pub struct Event<'a> {
    g: EventFn<'a>,
    direction: Direction,
    terminal: bool,
    /// `g` at the last accepted point.
    last: f64,
    /// Whether the event starts the next step from zero whatever its value: it was reported
    /// at the crossing a resumed integration starts from.
    masked: bool,
}

impl std::fmt::Debug for Event<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Event")
            .field("direction", &self.direction)
            .field("terminal", &self.terminal)
            .finish_non_exhaustive()
    }
}

impl<'a> Event<'a> {
    /// A non-terminal event at every zero crossing of `g` in either direction.
    pub fn new(g: impl FnMut(f64, &[f64]) -> f64 + 'a) -> Self {
        Event {
            g: Box::new(g),
            direction: Direction::Either,
            terminal: false,
            last: f64::NAN,
            masked: false,
        }
    }

    /// Counts only the crossings in `direction`.
    pub fn direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    /// Ends the integration at the first crossing.
    pub fn terminal(mut self) -> Self {
        self.terminal = true;
        self
    }

    /// Whether the change from `a` to `b` is a crossing of this event.
    fn crosses(&self, a: f64, b: f64) -> bool {
        let (rising, falling) = sign_change(a, b);
        match self.direction {
            Direction::Rising => rising,
            Direction::Falling => falling,
            Direction::Either => rising || falling,
        }
    }
}

/// A located crossing.
#[derive(Clone, Debug, PartialEq)]
pub struct EventHit {
    /// Index of the event in the list the run was given.
    pub index: usize,
    /// Time of the crossing.
    pub t: f64,
    /// State at the crossing (from the interpolant).
    pub y: Vec<f64>,
}

/// The events of one run, their located crossings and scratch.
pub(crate) struct Events<'a> {
    list: Vec<Event<'a>>,
    pub(crate) hits: Vec<EventHit>,
    /// Crossings of the current step: `(t, index)`.
    found: Vec<(f64, usize)>,
    buf: Vec<f64>,
}

impl<'a> Events<'a> {
    /// No events yet, for states of `n` components.
    pub(crate) fn none(n: usize) -> Self {
        Events {
            list: Vec::new(),
            hits: Vec::new(),
            found: Vec::new(),
            buf: vec![0.0; n],
        }
    }

    /// Whether there are event functions to watch.
    pub(crate) fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Adds `event`, with its value at the current point `(t, y)`, which must be finite.
    pub(crate) fn add(&mut self, mut event: Event<'a>, t: f64, y: &[f64]) -> Result<(), Error> {
        let index = self.list.len();
        event.last = finite((event.g)(t, y), index, t)?;
        self.list.push(event);
        Ok(())
    }

    /// Takes every event's value at `(t, y)` anew as the one the next step starts from: after
    /// a change of the system between steps, whose parameters an event function may read.
    pub(crate) fn restart_at(&mut self, t: f64, y: &[f64]) -> Result<(), Error> {
        for (i, e) in self.list.iter_mut().enumerate() {
            let g = finite((e.g)(t, y), i, t)?;
            e.last = if e.masked { 0.0 } else { g };
        }
        Ok(())
    }

    /// After a terminal crossing at `t`, for a resumption from `(t, y)`: the events reported
    /// at `t` start from zero (their value there is a rounding on either side of it), the
    /// others from their value at `(t, y)`.
    pub(crate) fn resume_at(&mut self, t: f64, y: &[f64]) -> Result<(), Error> {
        for hit in self.hits.iter().rev().take_while(|h| h.t == t) {
            self.list[hit.index].masked = true;
        }
        self.restart_at(t, y)
    }

    /// Looks for crossings in the step from `t_old` to `t_new` (`interp` its interpolant) and
    /// records them; returns the time of a terminal crossing, where the integration ends. An
    /// event function that is not finite somewhere in the step is an error, unless a terminal
    /// crossing ends the step before it.
    pub(crate) fn step(
        &mut self,
        t_old: f64,
        t_new: f64,
        y_new: &[f64],
        interp: &mut impl FnMut(f64, &mut [f64]),
    ) -> Result<Option<f64>, Error> {
        if self.list.is_empty() {
            return Ok(None);
        }
        self.found.clear();
        // The earliest point where an event function is not finite: `(t, index, value)`.
        let mut bad: Option<(f64, usize, f64)> = None;
        let mut not_finite = |t: f64, i: usize, g: f64| {
            if bad.is_none_or(|(tb, _, _)| t < tb) {
                bad = Some((t, i, g));
            }
        };
        for (i, e) in self.list.iter_mut().enumerate() {
            let g_new = (e.g)(t_new, y_new);
            let g_old = e.last;
            e.last = g_new;
            e.masked = false;
            let (rising, falling) = sign_change(g_old, g_new);
            // A zero at the step's start shows no sign change whatever the step does; a
            // function leaving zero to the wrong side and crossing back (`t (t - 1)` from
            // `t = 0`) is caught by sampling that step, also when it ends at zero again. One
            // that is not finite at the end is sampled up to where it stops being finite:
            // a terminal crossing before that point ends the step there.
            if !(rising || falling) && g_old != 0.0 && g_new.is_finite() {
                continue;
            }
            // A change of sign over the step: each part of the step with a crossing in the
            // event's direction is located, in time order.
            let (mut a, mut ga) = (t_old, g_old);
            if g_old == 0.0 {
                // The side `g` leaves its zero to, read just after it (as CVODE does, a
                // hundred units in the last place on): a return within the first part is then
                // a sign change of that part. A function still at zero there rests on it.
                let tp = t_old + 100.0 * f64::EPSILON * (t_old.abs() + (t_new - t_old).abs());
                if tp < t_old + (t_new - t_old) / SAMPLES as f64 {
                    interp(tp, &mut self.buf);
                    let gp = (e.g)(tp, &self.buf);
                    if !gp.is_finite() {
                        not_finite(tp, i, gp);
                        continue;
                    }
                    if gp != 0.0 {
                        (a, ga) = (tp, gp);
                    }
                }
            }
            for j in 1..=SAMPLES {
                let (b, gb) = if j == SAMPLES {
                    (t_new, g_new)
                } else {
                    let b = t_old + (t_new - t_old) * j as f64 / SAMPLES as f64;
                    interp(b, &mut self.buf);
                    (b, (e.g)(b, &self.buf))
                };
                // Where `g` stops being finite within this part, a crossing before that point
                // is looked for up to the last finite point (bisected for).
                let (end, bad_at) = if gb.is_finite() {
                    ((b, gb), None)
                } else {
                    let (end, bad_at) = last_finite(e, interp, &mut self.buf, (a, ga), (b, gb));
                    (end, Some(bad_at))
                };
                if end.0 > a && e.crosses(ga, end.1) {
                    match locate(e, interp, &mut self.buf, (a, ga), end) {
                        Ok(t) => self.found.push((t, i)),
                        Err((tb, g)) => {
                            not_finite(tb, i, g);
                            break;
                        }
                    }
                }
                if let Some((tb, g)) = bad_at {
                    not_finite(tb, i, g);
                    break;
                }
                (a, ga) = (b, gb);
            }
        }
        self.found
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        // Up to the first terminal crossing, and every other one at the same time (which
        // then does not depend on the order the events were given in).
        let end = self
            .found
            .iter()
            .find(|&&(_, index)| self.list[index].terminal)
            .map(|&(t, _)| t);
        if let Some((tb, i, g)) = bad {
            if end.is_none_or(|end| tb <= end) {
                return Err(not_finite_error(g, i, tb));
            }
        }
        for &(t, index) in &self.found {
            if end.is_some_and(|end| t > end) {
                break;
            }
            interp(t, &mut self.buf);
            self.hits.push(EventHit {
                index,
                t,
                y: self.buf.clone(),
            });
        }
        Ok(end)
    }
}

/// Whether `g` goes from `a` to `b` from negative to non-negative, and from positive to
/// non-positive.
fn sign_change(a: f64, b: f64) -> (bool, bool) {
    (a < 0.0 && b >= 0.0, a > 0.0 && b <= 0.0)
}

/// The equal parts a step whose ends show a sign change is sampled in on its interpolant, so
/// that of an odd number of crossings within it the first is found (and every one at least
/// this fraction of the step from the next).
const SAMPLES: usize = 8;

/// `g`, the value of event `index` at `t`, when it is finite.
fn finite(g: f64, index: usize, t: f64) -> Result<f64, Error> {
    if g.is_finite() {
        Ok(g)
    } else {
        Err(not_finite_error(g, index, t))
    }
}

/// The error for event `index`'s value `g` at `t`, which is not finite.
fn not_finite_error(g: f64, index: usize, t: f64) -> Error {
    Error::InvalidInput {
        field: "events",
        reason: format!("event function {index} returned {g} at t = {}", Time(t)),
    }
}

/// Of a part of a step from `a` (where `g` is finite) to `b` (where it is not), the last
/// point where `g` is finite, to the resolution of the time, with `g` there, and the first
/// point found where it is not, with `g` there.
fn last_finite(
    e: &mut Event<'_>,
    interp: &mut impl FnMut(f64, &mut [f64]),
    buf: &mut [f64],
    (mut lo, mut glo): (f64, f64),
    (mut hi, mut ghi): (f64, f64),
) -> ((f64, f64), (f64, f64)) {
    loop {
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            return ((lo, glo), (hi, ghi));
        }
        interp(mid, buf);
        let g = (e.g)(mid, buf);
        if g.is_finite() {
            (lo, glo) = (mid, g);
        } else {
            (hi, ghi) = (mid, g);
        }
    }
}

/// The crossing of `e` between `a` and `b` (values of `g` of opposite sign, or zero at `b`):
/// the end of the final bracket on the side of `b`, where the crossing has happened. An
/// error of the time and value of `g` where the location found it not finite.
fn locate(
    e: &mut Event<'_>,
    interp: &mut impl FnMut(f64, &mut [f64]),
    buf: &mut [f64],
    (mut ta, mut ga): (f64, f64),
    (mut tb, mut gb): (f64, f64),
) -> Result<f64, (f64, f64)> {
    // Which side the crossing has reached: the sign of `g` after it. A zero is after it.
    let after = |g: f64, ga0: f64| if ga0 < 0.0 { g >= 0.0 } else { g <= 0.0 };
    let ga0 = ga;
    // A few units in the last place of the bracket's larger end as it came: a crossing at
    // `t = 0` closes at that absolute resolution too.
    let resolution = 4.0 * f64::EPSILON * ta.abs().max(tb.abs());
    let closed = |ta: f64, tb: f64| tb - ta <= resolution;
    let mut value = |t: f64, buf: &mut [f64]| {
        interp(t, buf);
        let g = (e.g)(t, buf);
        if g.is_finite() {
            Ok(g)
        } else {
            Err((t, g))
        }
    };
    // A zero at `tb` is the crossing when `g` is still before it a few units in the last
    // place earlier: the bracket closes there. Otherwise (a function resting at zero over an
    // interval) the crossing is where `g` first reached zero, the interval's start, and the
    // bracket narrows on it by bisection (the secant through a zero stays at it).
    macro_rules! settle_zero {
        () => {
            if gb == 0.0 && !closed(ta, tb) {
                let tp = (tb - resolution).max(ta);
                let gp = value(tp, buf)?;
                if after(gp, ga0) {
                    (tb, gb) = (tp, gp);
                } else {
                    (ta, ga) = (tp, gp);
                }
            }
        };
    }
    settle_zero!();
    // The side the last point fell on (-1 before the crossing, 1 after it), and how many
    // points in a row fell on it.
    let (mut side, mut run) = (0i8, 0);
    // Illinois's regula falsi converges superlinearly where its points alternate sides; where
    // they keep to one side, every fourth point is a bisection, which halves the bracket.
    for _ in 0..250 {
        if closed(ta, tb) {
            break;
        }
        let mut t = tb - gb * (tb - ta) / (gb - ga);
        // Regula falsi whose points keep falling on one side, Illinois's halving of the far
        // end's value included (a flat crossing, `(t - c)^3`, where it moves that end too
        // slowly), or a secant point outside the bracket (`g` zero at the far end):
        // bisection.
        let bisect = run >= 3 || !(t > ta && t < tb);
        if bisect {
            t = 0.5 * (ta + tb);
        }
        let g = value(t, buf)?;
        let now = if after(g, ga0) { 1 } else { -1 };
        run = match (bisect, now == side) {
            (true, _) => 0,
            (false, true) => run + 1,
            (false, false) => 1,
        };
        if now == 1 {
            tb = t;
            gb = g;
            if side == 1 {
                ga *= 0.5;
            }
            settle_zero!();
        } else {
            ta = t;
            ga = g;
            if side == -1 {
                gb *= 0.5;
            }
        }
        side = now;
    }
    Ok(tb)
}

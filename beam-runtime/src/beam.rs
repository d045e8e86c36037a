//! What every beam system offers beyond [`OdeSystem`]: its mesh, its parameters and where the tip
//! is in the state; and the simulation entry points (`simulate`, `simulator()`) that any beam
//! system, generated or numeric, gets for free: a run over a span (`Simulator::run`) or a
//! [`Stepper`] advanced by the caller (`Simulator::stepper`).
//!
//! State layout: `y = [x, x']` with coordinates `x = [q]` for a prescribed rotation and
//! `x = [theta, q]` for a free hub, `q` the `n = 3 n_e` elastic coordinates of the free nodes in
//! node order `[u, v, psi]` (axial, transverse, cross-section rotation); the hub node is clamped.

use std::fmt;
use std::ops::RangeInclusive;
use std::path::Path;

use crate::error::Error;
use crate::health::{self, Warning};
use crate::params::BeamParams;
use crate::solvers::{
    integrate_with_events, AbsTol, Event, EventHit, Method, Options, Solution, Stepper,
};
use crate::stats::Stats;
use crate::system::OdeSystem;

/// A planar beam in a floating frame, as an ODE system with state `[q, q']` (a prescribed
/// rotation) or `[theta, q, theta', q']` (a free hub).
pub trait BeamModel: OdeSystem {
    /// Number of finite elements.
    fn elements(&self) -> usize;

    /// Physical parameters in use.
    fn params(&self) -> &BeamParams;

    /// Number of elastic coordinates `n = 3 n_e`.
    fn dof(&self) -> usize {
        3 * self.elements()
    }

    /// Index of the first elastic coordinate in the state: 0 for a prescribed rotation, 1 when
    /// the hub angle theta is a coordinate.
    fn elastic_offset(&self) -> usize {
        0
    }

    /// The tip elastic displacement `(u_x, u_y)` at `x = r_hub + L` in the floating frame.
    fn tip(&self, y: &[f64]) -> (f64, f64) {
        let end = self.elastic_offset() + self.dof();
        (y[end - 3], y[end - 2])
    }

    /// The initial state; the beam starts at rest and undeformed unless a system says otherwise.
    fn initial_state(&self) -> Vec<f64> {
        vec![0.0; self.size()]
    }

    /// The loads the hub applies to the beam at the clamped root at time `t` in state `y`
    /// ([`RootLoads`](crate::assembly::RootLoads)); `None` for a system that does not provide
    /// them (every assembled system, prescribed or free hub, does).
    fn root_loads(&self, t: f64, y: &[f64]) -> Option<Result<crate::assembly::RootLoads, Error>> {
        let _ = (t, y);
        None
    }

    /// [`root_loads`](Self::root_loads) at every output of `run`: the root's load history,
    /// written by [`assembly::loads::write_csv`](crate::assembly::loads::write_csv).
    fn root_history(&self, run: &Run) -> Option<Result<Vec<crate::assembly::RootLoads>, Error>> {
        run.times()
            .iter()
            .zip(run.states())
            .map(|(&t, y)| self.root_loads(t, y))
            .collect()
    }
}

/// Extension methods that run a [`BeamModel`]. Implemented for every beam model.
pub trait Simulate: BeamModel + Sized {
    /// Simulates over `span` with the defaults: Radau IIA 5, rtol 1e-3, atol 1e-6, output every
    /// 0.05 s.
    ///
    /// Radau5 is the default because the report's error-against-run-time study shows it is the
    /// better choice here than the paper's NDF capped at order 2: at the paper's tolerances on
    /// the 4-element benchmark it costs about the same time (1.5 ms against 1.6 ms) with a tip
    /// error some 180 times smaller (9.6e-6 m against 1.7e-3 m), and on 16 elements between
    /// the same and twice the time (8.0 ms against 7.7 ms in one run, 13.8 ms against 7.5 ms in
    /// another: 112 steps with 297 LU decompositions against 378 with 194) with an error 450
    /// times smaller (4.0e-6 m against 1.8e-3 m; `cargo run --release --example paper`,
    /// `report/work_precision.csv`, medians of repeats). The paper's
    /// Table III setting is `simulator().solver(Method::Ndf)` (the order cap of 2 is the
    /// builder's default).
    fn simulate(&mut self, span: RangeInclusive<f64>) -> Result<Run, Error> {
        self.simulator().run(span)
    }

    /// A builder for a simulation with chosen solver, tolerances and output times.
    fn simulator(&mut self) -> Simulator<'_, Self> {
        Simulator::new(self)
    }
}

impl<B: BeamModel> Simulate for B {}

/// Builder of one simulation of a beam model.
pub struct Simulator<'a, B: BeamModel> {
    model: &'a mut B,
    method: Method,
    options: Options,
    output_step: Option<f64>,
    initial_state: Option<Vec<f64>>,
    events: Vec<Event<'a>>,
}

impl<'a, B: BeamModel> Simulator<'a, B> {
    /// The defaults of [`Simulate::simulate`].
    pub fn new(model: &'a mut B) -> Self {
        Simulator {
            model,
            method: Method::Radau5,
            options: Options {
                max_order: 2,
                ..Options::default()
            },
            output_step: Some(0.05),
            initial_state: None,
            events: Vec::new(),
        }
    }

    /// The integration method.
    pub fn solver(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// Relative tolerance (raised to `100 eps` if below it, as `ode15s` does).
    pub fn rtol(mut self, rtol: f64) -> Self {
        self.options.rtol = rtol;
        self
    }

    /// Absolute tolerance, the same for every component.
    pub fn atol(mut self, atol: f64) -> Self {
        self.options.atol = AbsTol::Scalar(atol);
        self
    }

    /// Largest order of the NDF/BDF family (1..=5; 2 by default, the paper's Table III setting,
    /// where `Options::default` has 5). The other methods have a fixed order and ignore it.
    pub fn max_order(mut self, order: usize) -> Self {
        self.options.max_order = order;
        self
    }

    /// Largest step size.
    pub fn max_step(mut self, h: f64) -> Self {
        self.options.max_step = Some(h);
        self
    }

    /// Cap on the number of steps.
    pub fn max_steps(mut self, n: usize) -> Self {
        self.options.max_steps = n;
        self
    }

    /// Explicit output times (must lie in the span, increasing).
    pub fn output_times(mut self, times: Vec<f64>) -> Self {
        self.options.output_times = Some(times);
        self.output_step = None;
        self
    }

    /// A uniform output grid with spacing `dt` from the start of the span (the default is 0.05 s),
    /// of at most [`MAX_OUTPUT_POINTS`] points and 8 GB of states.
    pub fn output_step(mut self, dt: f64) -> Self {
        self.output_step = Some(dt);
        self.options.output_times = None;
        self
    }

    /// Output at every accepted step instead of on a grid.
    pub fn every_step(mut self) -> Self {
        self.output_step = None;
        self.options.output_times = None;
        self
    }

    /// A non-default initial state: `[q, q']`, or `[theta, q, theta', q']` for a free hub.
    pub fn initial_state(mut self, y0: Vec<f64>) -> Self {
        self.initial_state = Some(y0);
        self
    }

    /// A wall-clock budget for the run ([`Options::max_wall_time`]).
    pub fn max_wall_time(mut self, budget: std::time::Duration) -> Self {
        self.options.max_wall_time = Some(budget);
        self
    }

    /// Ends the run where `g(t, y)` of the state first crosses zero in either direction (a
    /// terminal [`Event`]): the run is then `Ok` and ends at the crossing, listed in
    /// [`Run::events`]. The state is `y = [q, q']` for a prescribed rotation and
    /// `y = [theta, q, theta', q']` for a free hub; the tip displacement is
    /// `(y[end - 3], y[end - 2])` with `end` the offset of `q` (0 or 1) plus `dof`
    /// ([`BeamModel::tip`]).
    /// The facade crate's documentation (`flexbeam`) stops model 2 of the paper where its tip
    /// deflection passes the beam's length.
    pub fn stop_when(mut self, g: impl FnMut(f64, &[f64]) -> f64 + 'a) -> Self {
        self.events.push(Event::new(g).terminal());
        self
    }

    /// Adds an event function (terminal or not, with a direction); its crossings are listed in
    /// [`Run::events`] in time order.
    pub fn event(mut self, event: Event<'a>) -> Self {
        self.events.push(event);
        self
    }

    /// All options at once (replaces tolerances, order, steps and output times). The
    /// builder's own defaults go too: output comes at every step unless
    /// `options.output_times` says otherwise (not on the 0.05 s grid), and NDF's order cap is
    /// `options.max_order` (5 by default, not the builder's 2).
    pub fn options(mut self, options: Options) -> Self {
        self.output_step = None;
        self.options = options;
        self
    }

    /// Runs the simulation over `span`. A run that fails after the start returns
    /// [`Error::Stopped`], whose [`partial_run`](Error::partial_run) is the run up to the
    /// failure.
    pub fn run(mut self, span: RangeInclusive<f64>) -> Result<Run, Error> {
        let (t0, tf) = check_span(&span)?;
        if let Some(dt) = self.output_step {
            let grid = uniform_grid(t0, tf, dt)?;
            if dt <= 4.0 * f64::EPSILON * t0.abs().max(tf.abs()) {
                return Err(Error::InvalidParameter {
                    field: "output_step",
                    value: dt,
                    reason: "is below the resolution of the time over the span: consecutive \
                             output times would coincide",
                });
            }
            let values = grid.len() as f64 * self.model.size() as f64;
            if values > MAX_OUTPUT_VALUES {
                return Err(Error::InvalidInput {
                    field: "output_step",
                    reason: format!(
                        "{dt:e} s gives {} output points of {} states, {:.0} GB of output, more \
                         than the {:.0} GB a run keeps: take a coarser step, or the times wanted \
                         with `output_times`",
                        grid.len(),
                        self.model.size(),
                        8.0 * values / 1e9,
                        8.0 * MAX_OUTPUT_VALUES / 1e9
                    ),
                });
            }
            self.options.output_times = Some(grid);
        }
        let y0 = match self.initial_state.take() {
            Some(y0) => y0,
            None => self.model.initial_state(),
        };
        let events = std::mem::take(&mut self.events);
        match integrate_with_events(self.method, self.model, t0, tf, &y0, &self.options, events) {
            Ok(solution) => Ok(self.finish(solution)),
            Err(Error::Stopped {
                cause,
                diagnosis,
                partial,
                ..
            }) => Err(Error::Stopped {
                cause,
                diagnosis,
                run: Some(Box::new(self.finish((*partial).clone()))),
                partial,
            }),
            Err(e) => Err(e),
        }
    }

    /// A [`Stepper`] over `span` with this builder's solver, tolerances, initial state and
    /// events, to advance the model one step at a time or to chosen times, and to change it
    /// between steps ([`Stepper::system_mut`]). The output grid does not apply (the caller
    /// asks for states with [`Stepper::advance_to`]). The events' crossings are listed in
    /// [`Stepper::events`]; a terminal one ([`stop_when`](Self::stop_when)) ends the stepping
    /// at its crossing ([`Stepper::finished`]).
    ///
    /// The facade crate's documentation (`flexbeam`) steps a free-hub beam under a controller
    /// that sets its hub torque between steps, until the hub has turned by 90 degrees.
    pub fn stepper(self, span: RangeInclusive<f64>) -> Result<Stepper<'a, B>, Error> {
        let (t0, tf) = check_span(&span)?;
        let y0 = match self.initial_state {
            Some(y0) => y0,
            None => self.model.initial_state(),
        };
        let options = Options {
            output_times: None,
            ..self.options
        };
        let mut stepper = Stepper::new(self.method, self.model, t0, tf, &y0, &options)?;
        for event in self.events {
            stepper.add_event(event)?;
        }
        Ok(stepper)
    }

    /// The run of `solution`: its tip history and the place of the elastic coordinates.
    fn finish(&mut self, solution: Solution) -> Run {
        let tip = solution.y.iter().map(|y| self.model.tip(y)).collect();
        let offset = self.model.elastic_offset();
        let mut run = Run {
            method: self.method,
            solution,
            tip,
            q: offset..offset + self.model.dof(),
            warnings: Vec::new(),
        };
        run.warnings = health::check(&run.solution.t, &run.tip, self.model.params().length);
        run
    }
}

/// The ends of a simulation's span, checked: finite, increasing, of finite length.
fn check_span(span: &RangeInclusive<f64>) -> Result<(f64, f64), Error> {
    let (t0, tf) = (*span.start(), *span.end());
    if !(t0.is_finite() && tf.is_finite() && tf > t0 && (tf - t0).is_finite()) {
        return Err(Error::InvalidInput {
            field: "span",
            reason: format!("needs finite start < end and a finite length, got {t0:?}..={tf:?}"),
        });
    }
    Ok((t0, tf))
}

/// Largest number of points of a uniform output grid ([`Simulator::output_step`]).
pub const MAX_OUTPUT_POINTS: usize = 10_000_000;

/// Largest number of state values a uniform output grid may keep (8 GB): points times the
/// state's size. A finer grid is refused before the run rather than aborting it when memory
/// runs out.
const MAX_OUTPUT_VALUES: f64 = 1e9;

/// The grid `t0, t0 + dt, ...` up to `tf`, with `tf` itself always included: a point within
/// a millionth of `dt` of `tf` is `tf` (a span that misses a multiple of `dt` by rounding
/// gives no last interval of a fraction of a nanosecond), and the points are strictly
/// increasing (a `dt` below the resolution of the time gives fewer of them;
/// [`Simulator::run`] refuses such a step). An error (field `output_step`) for a `dt` that is
/// not finite and positive or gives more than [`MAX_OUTPUT_POINTS`] points, and (field `span`)
/// for a span that is not finite or ends before it starts.
pub fn uniform_grid(t0: f64, tf: f64, dt: f64) -> Result<Vec<f64>, Error> {
    if !(t0.is_finite() && tf.is_finite() && tf >= t0) {
        return Err(Error::InvalidInput {
            field: "span",
            reason: format!("must be finite and increasing, got {t0}..={tf}"),
        });
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::InvalidParameter {
            field: "output_step",
            value: dt,
            reason: "must be finite and positive",
        });
    }
    // The grid is allocated up front: refuse one that could not be held.
    if (tf - t0) / dt > MAX_OUTPUT_POINTS as f64 {
        return Err(Error::InvalidParameter {
            field: "output_step",
            value: dt,
            reason: "gives more than 10,000,000 output points over the span",
        });
    }
    let n = ((tf - t0) / dt + 1e-6).floor() as usize;
    let mut grid: Vec<f64> = Vec::with_capacity(n + 2);
    for k in 0..=n {
        let t = t0 + k as f64 * dt;
        // The bound on `n` admits one point up to a millionth of `dt` past `tf` (and the sum
        // rounds by more): those are `tf`, pushed below.
        if k > 0 && t >= tf - 1e-6 * dt {
            break;
        }
        if grid.last().is_none_or(|&last| t > last) {
            grid.push(t);
        }
    }
    // (`tf = t0` gives the one point.)
    if grid.last().is_none_or(|&last| tf > last) {
        grid.push(tf);
    }
    Ok(grid)
}

/// The outcome of a simulation: states at the output times, statistics, the tip history.
///
/// A run keeps the solution, not the model's settings: what is computed from it afterwards
/// (root and section loads, drive torque, energy balance, deformed shapes) takes the model's
/// rotation law, hub torque, gravity and loads as they are at that call. Compute those
/// outputs before changing the model; after a [`Stepper`] loop that changed
/// an input between steps, compute each output inside the loop, where the input in use is
/// the one the step took.
#[derive(Clone, Debug)]
pub struct Run {
    method: Method,
    solution: Solution,
    tip: Vec<(f64, f64)>,
    q: std::ops::Range<usize>,
    warnings: Vec<Warning>,
}

impl Run {
    /// The method that produced the run.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Integrator statistics.
    pub fn stats(&self) -> &Stats {
        &self.solution.stats
    }

    /// Output times.
    pub fn times(&self) -> &[f64] {
        &self.solution.t
    }

    /// States at the output times: `[q, q']`, or `[theta, q, theta', q']` for a free hub.
    pub fn states(&self) -> &[Vec<f64>] {
        &self.solution.y
    }

    /// Elastic coordinates `q` at output index `k`.
    pub fn q(&self, k: usize) -> &[f64] {
        &self.solution.y[k][self.q.clone()]
    }

    /// The tip elastic displacement in the floating frame at every output time.
    pub fn tip(&self) -> TipHistory<'_> {
        TipHistory {
            t: &self.solution.t,
            tip: &self.tip,
        }
    }

    /// The located crossings of the run's events ([`Simulator::stop_when`],
    /// [`Simulator::event`]).
    pub fn events(&self) -> &[EventHit] {
        &self.solution.events
    }

    /// The underlying solution.
    pub fn solution(&self) -> &Solution {
        &self.solution
    }

    /// Why the result is physically implausible, if it is (see [`health`]): empty for a
    /// plausible run. The examples print them.
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }
}

/// The tip displacement `(u_x, u_y)` against time.
#[derive(Clone, Copy, Debug)]
pub struct TipHistory<'a> {
    t: &'a [f64],
    tip: &'a [(f64, f64)],
}

impl<'a> TipHistory<'a> {
    /// Output times.
    pub fn times(&self) -> &'a [f64] {
        self.t
    }

    /// Axial tip displacements `u_x`.
    pub fn ux(&self) -> impl Iterator<Item = f64> + 'a {
        self.tip.iter().map(|p| p.0)
    }

    /// Transverse tip displacements `u_y`.
    pub fn uy(&self) -> impl Iterator<Item = f64> + 'a {
        self.tip.iter().map(|p| p.1)
    }

    /// `(t, u_x, u_y)` triples.
    pub fn iter(&self) -> impl Iterator<Item = (f64, f64, f64)> + 'a {
        self.t.iter().zip(self.tip).map(|(&t, &(x, y))| (t, x, y))
    }

    /// The largest |u_y| and the (first) time it occurs: the start of the history if the tip
    /// never moves.
    pub fn peak_uy(&self) -> (f64, f64) {
        // A run holds its initial point at least.
        self.iter()
            .map(|(t, _, uy)| (uy.abs(), t))
            .reduce(|a, b| if b.0 > a.0 { b } else { a })
            .unwrap_or((0.0, 0.0))
    }

    /// Writes CSV with the header `t,ux,uy`.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), Error> {
        crate::error::write_file(path.as_ref(), |out| write!(out, "{self}"))
    }
}

impl fmt::Display for TipHistory<'_> {
    /// CSV with the header `t,ux,uy`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "t,ux,uy")?;
        for (t, ux, uy) in self.iter() {
            writeln!(f, "{t},{ux:e},{uy:e}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::uniform_grid;

    #[test]
    fn grid_includes_both_ends() {
        let g = uniform_grid(0.0, 15.2, 0.05).unwrap();
        assert_eq!(g.len(), 305);
        assert_eq!(g[0], 0.0);
        assert_eq!(*g.last().unwrap(), 15.2);
        let g = uniform_grid(0.0, 1.0, 0.3).unwrap();
        assert_eq!(g, vec![0.0, 0.3, 0.6, 0.8999999999999999, 1.0]);
        // 10 * 0.1 rounds to 1.0000000000000000 past the end 0.9999999999: that point is the
        // end (it was kept, and the end appended after it).
        let g = uniform_grid(0.0, 0.9999999999, 0.1).unwrap();
        assert_eq!((g.len(), g[9], g[10]), (11, 0.9, 0.9999999999));
        let g = uniform_grid(0.0, 2.9999999997, 0.3).unwrap();
        assert_eq!((g.len(), *g.last().unwrap()), (11, 2.9999999997));
        // A step below the spacing of the floats near 1e9 repeats points: dropped.
        let g = uniform_grid(1e9, 1e9 + 0.05, 1e-8).unwrap();
        assert!(g.windows(2).all(|w| w[1] > w[0]) && *g.last().unwrap() == 1e9 + 0.05);
        assert_eq!(uniform_grid(2.0, 2.0, 0.1).unwrap(), vec![2.0]);
        // A span 5e-10 past a multiple of the step ends on it, not half a nanosecond later.
        let g = uniform_grid(0.0, 0.3 + 5e-10, 0.1).unwrap();
        assert_eq!(g, vec![0.0, 0.1, 0.2, 0.3 + 5e-10]);
    }

    #[test]
    fn a_grid_that_cannot_be_held_is_an_error() {
        for dt in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            let err = uniform_grid(0.0, 1.0, dt).unwrap_err();
            assert!(err.to_string().contains("output_step"), "{dt}: {err}");
        }
        let err = uniform_grid(0.0, 1.0, 1e-300).unwrap_err();
        assert!(err.to_string().contains("10,000,000"), "{err}");
        for (t0, tf) in [(1.0, 0.0), (0.0, f64::NAN), (f64::NEG_INFINITY, 0.0)] {
            let err = uniform_grid(t0, tf, 0.1).unwrap_err();
            assert!(err.to_string().contains("span"), "{t0}..={tf}: {err}");
        }
    }
}

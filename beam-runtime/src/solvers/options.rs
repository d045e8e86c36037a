//! Integrator options, the choice of method, and the solution a run returns.

use super::events::EventHit;
use crate::stats::Stats;

/// The integration methods of the crate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// Numerical differentiation formulas, variable order 1..=5 (ode15s default).
    Ndf,
    /// Backward differentiation formulas, variable order 1..=5 (ode15s with `BDF` on).
    Bdf,
    /// Trapezoidal rule with its free interpolant (ode23t).
    Trapezoidal,
    /// TR-BDF2, a trapezoidal stage then a BDF2 stage, gamma = 2 - sqrt 2 (ode23tb).
    TrBdf2,
    /// Radau IIA of order 5 (Hairer & Wanner's RADAU5).
    Radau5,
    /// Explicit Dormand-Prince 5(4) (ode45), for contrast.
    Dopri5,
}

impl Method {
    /// Every method, in the order reports list them.
    pub const ALL: [Method; 6] = [
        Method::Ndf,
        Method::Bdf,
        Method::Trapezoidal,
        Method::TrBdf2,
        Method::Radau5,
        Method::Dopri5,
    ];

    /// The implicit methods, in the order of [`ALL`](Self::ALL).
    pub const IMPLICIT: [Method; 5] = [
        Method::Ndf,
        Method::Bdf,
        Method::Trapezoidal,
        Method::TrBdf2,
        Method::Radau5,
    ];

    /// Short lowercase name (`ndf`, `bdf`, `trapezoidal`, `trbdf2`, `radau5`, `dopri5`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Ndf => "ndf",
            Method::Bdf => "bdf",
            Method::Trapezoidal => "trapezoidal",
            Method::TrBdf2 => "trbdf2",
            Method::Radau5 => "radau5",
            Method::Dopri5 => "dopri5",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Absolute tolerance: one value for all components or one per component.
#[derive(Clone, Debug, PartialEq)]
pub enum AbsTol {
    /// The same absolute tolerance for every component.
    Scalar(f64),
    /// One absolute tolerance per component.
    Vector(Vec<f64>),
}

impl AbsTol {
    /// The absolute tolerance of component `i`.
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            AbsTol::Scalar(a) => *a,
            AbsTol::Vector(v) => v[i],
        }
    }
}

/// Options of one integration (MATLAB `odeset` names where they exist).
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance (`RelTol`). Default 1e-3; raised to `100 eps` if below it, as MATLAB
    /// does.
    pub rtol: f64,
    /// Absolute tolerance (`AbsTol`). Default 1e-6.
    pub atol: AbsTol,
    /// Initial step size (`InitialStep`); chosen automatically when `None`.
    pub initial_step: Option<f64>,
    /// Largest step size (`MaxStep`); a tenth of the span when `None`, as in MATLAB. No step
    /// exceeds it: where MATLAB stretches a step by up to a tenth past it to end on the final
    /// time (or a [`Stepper::stop_at`](super::Stepper::stop_at) stop), the rest is taken in
    /// two halves instead.
    pub max_step: Option<f64>,
    /// Largest order for the NDF/BDF family (`MaxOrder`), 1..=5. Default 5.
    pub max_order: usize,
    /// Times at which the solution is wanted, served by each method's interpolant. When `None`,
    /// every step is returned.
    pub output_times: Option<Vec<f64>>,
    /// Cap on the number of steps (successful and failed). Default 1,000,000.
    pub max_steps: usize,
    /// Wall-clock budget of the run (default none): an attempt that would start after it is
    /// spent ends the run with [`Error::WallClock`](crate::Error::WallClock), as the step cap
    /// does with [`Error::MaxSteps`](crate::Error::MaxSteps); both keep the solution so far.
    pub max_wall_time: Option<std::time::Duration>,
    /// Stability-limit detection for the NDF/BDF family with `max_order` above 2 (default `true`):
    /// orders whose stability region misses `h * lambda` for an eigenvalue `lambda` of the
    /// linearization are not used (see the `ndf_bdf` module). Ignored by the other methods.
    pub stability_detection: bool,
    /// Tolerance proportionality for the second-order one-step methods, the trapezoidal rule
    /// and TR-BDF2 (default `true`). Controlling the local error per step to `rtol` leaves
    /// them a global error that grows like `rtol^(2/3)`: some 30 to 600 times `rtol` at 1e-6 on
    /// the stiff test set (`tests/stiff_test_set.rs`). Below rtol 1e-3 they then control their local error to
    /// `10^1.5 rtol^1.5` instead (atol scaled alike), so that the global error follows `rtol`;
    /// the same device as RADAU5's internal tolerance `0.1 rtol^(2/3)`. At rtol 1e-3 and above
    /// nothing changes, so the paper's ode23t/ode23tb settings are reproduced either way;
    /// `false` gives MATLAB's control at every tolerance. Ignored by the other methods.
    pub proportional_tolerance: bool,
    /// Propagated error estimate for the NDF/BDF family (default `true`). Each estimate of
    /// the local error `d` (the backward difference the step is accepted on, and those the
    /// order selection compares) is measured as the larger of `ode15s`'s `||d||` and
    /// `||(M - h/(gamma_k (1 - kappa_k)) J)^-1 M d||`, `d` carried through the iteration matrix
    /// of the step: how the error shows after one more step of the implicit formula. The
    /// operator is the error filter of RADAU5 and of Shampine's implementations of implicit
    /// formulas (L. F. Shampine, SIAM J. Sci. Stat. Comput. 1 (1980) 103-118), used here as a
    /// second measure, never to lower `ode15s`'s. It matters for stiff second-order systems: a
    /// position error in a stiff coordinate (a beam's axial stretch) is small in `d`, but the
    /// next implicit step turns it into a velocity error about `1/(h gamma_k)` times larger,
    /// which `ode15s`'s estimate only sees a step later, after the step size has grown, and
    /// answers with cascades of rejected steps at order 1. Measured on the spin-up beam in the
    /// numeric formalism (atol 1e-3 rtol; `cargo test --release -p beam-runtime --test
    /// solvers_beam -- --ignored --nocapture`, tip errors against Radau IIA at a thousandth of
    /// the tolerance): at rtol 1e-3 (order <= 2, `t` in `[0, 3]`) 64 elements take 94 steps
    /// instead of 161, with a relative tip error of 8.6e-4 instead of 1.2e-3; 16 elements over
    /// `[0, 15]` at rtol 1e-6 (order <= 5) take 5,821 steps instead of 25,213, at an error of
    /// 2.3e-3 instead of 2.9e-3. On the stiff
    /// test set the achieved digits stay within half a digit. One more linear solve per
    /// estimate. `false` gives `ode15s`'s estimate, step for step. Ignored by the other
    /// methods.
    pub propagated_estimate: bool,
    /// Rounding floor for second-order systems (default `true`): the error weight of each
    /// velocity is raised to the rounding noise a step of size `h` puts into it (with a
    /// margin of 100), estimated from the Jacobian as `|M_q^-1 eps |J| s|` with `s` the
    /// magnitudes the right-hand side rounds against (`OdeSystem::rounding_scale`, `|y|` by
    /// default; see the `noise` module), in the error tests and Newton iterations of every
    /// implicit method.
    /// A beam's rotation coordinates carry accelerations whose noise is a
    /// relative 1e-4 (large shear moments over a small rotary inertia); without the floor a
    /// tolerance below that noise makes the step size crawl, since no step passes an error
    /// test on rounding noise. Measured on the 16-element benchmark beam (`t` in `[0, 7.5]`,
    /// `tests/rounding_floor.rs`): TR-BDF2 takes 10,986 steps at rtol 1e-6 and 57,997 at rtol
    /// 1e-8 with the floor, and at rtol 1e-8 reaches a 100,000-step cap without it; the tips
    /// stay within 20 rtol of Radau IIA at rtol 1e-10. On the geometrically exact reference of the testkit
    /// (an identity mass) Radau IIA at rtol 1e-9 takes half the steps with the floor, at an
    /// error of 3.3e-9 m on a 0.57 m peak instead of 5.8e-10 (`examples/reissner_benchmark.rs`, and
    /// the same example at commit 7450dc7).
    /// Where the tolerance asks for more than the noise nothing changes, and systems without
    /// second-order structure are never affected. Ignored by Dopri5.
    pub rounding_floor: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rtol: 1e-3,
            atol: AbsTol::Scalar(1e-6),
            initial_step: None,
            max_step: None,
            max_order: 5,
            output_times: None,
            max_steps: 1_000_000,
            max_wall_time: None,
            stability_detection: true,
            proportional_tolerance: true,
            propagated_estimate: true,
            rounding_floor: true,
        }
    }
}

/// The result of an integration: of a whole one, or, in [`Error::partial`](crate::Error::partial),
/// of one up to its failure.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Output times: the requested ones (or every step), then, where a terminal event ended
    /// the run, its crossing, and for a partial solution the last accepted step when it lies
    /// beyond them.
    pub t: Vec<f64>,
    /// States at the output times.
    pub y: Vec<Vec<f64>>,
    /// The located crossings of the run's event functions, in time order (empty without
    /// events; see [`integrate_with_events`](super::integrate_with_events)).
    pub events: Vec<EventHit>,
    /// Statistics of the run.
    pub stats: Stats,
}

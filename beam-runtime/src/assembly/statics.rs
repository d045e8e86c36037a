//! Static equilibrium of a beam in the frame rotating at a constant rate (and, on a free hub,
//! of the hub angle): the deformed shape
//! `q*` with `f(q*) = 0` at `q' = q'' = 0`, `alpha = 0`, with gravity fixed in the frame (the
//! frame held at one angle) and the tip load at one instant (FORMULATION.md §4, "Static
//! equilibrium").
//!
//! Newton's method on `f(q) = 0` with the tangent `df/dq` from the kernel's analytic Jacobian
//! blocks, or for a kernel without them from its exact stiffness and central differences of
//! its inertial force element by element, with the attachments' and applied loads' terms
//! added; the loads are applied in steps of a load factor `lambda` from 0 to 1
//! (`w^2`, gravity, the tip and distributed loads and a free hub's torque law scaled by
//! `lambda`), each step started from the last
//! converged shape, halved when Newton's method does not converge and doubled again (up to
//! the initial step) after two converged steps in a row, so that one hard stretch of the load
//! path does not set the step for the rest of it (a doubled step that fails doubles the number
//! of converged steps the next doubling waits for, up to 8).

use nalgebra::DMatrix;

use super::attachments::Slot;
use super::largest_magnitude;
use super::mesh::{block_origin, for_each_entry, gather, scatter, FULL_BLOCK};
use super::prescribed::HALF_BANDWIDTH;
use super::{Assembly, ElementKernel, FreeAssembly, HubKernel};
use crate::band::BandMatrix;
use crate::error::Error;
use crate::solvers::{BandLu, BorderedLu};

/// Settings of [`Assembly::static_equilibrium`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticOptions {
    /// The constant frame rate `w` (rad/s).
    pub omega: f64,
    /// The frame's angle `theta` (rad), which fixes gravity's direction in the frame.
    pub theta: f64,
    /// The time at which the tip and distributed loads' time laws and a free hub's torque law
    /// are evaluated (s).
    pub time: f64,
    /// Number of equal load steps to start with (1 to 1,000,000); a step whose Newton
    /// iteration fails is halved, and a halved step is doubled again, up to this initial
    /// step, after two converged steps in a row (after twice as many, up to 8, each time a
    /// doubled step fails).
    pub load_steps: usize,
    /// Newton's method has converged when its step is at most `tolerance` times the largest
    /// coordinate (or the residual vanishes).
    pub tolerance: f64,
    /// Newton iterations allowed per load step.
    pub max_iterations: usize,
}

impl Default for StaticOptions {
    /// At rest (`w = 0`, `theta = 0`, `t = 0`), one load step, tolerance 1e-12, 30 iterations.
    fn default() -> Self {
        StaticOptions {
            omega: 0.0,
            theta: 0.0,
            time: 0.0,
            load_steps: 1,
            tolerance: 1e-12,
            max_iterations: 30,
        }
    }
}

impl StaticOptions {
    /// Checks that the values are finite and the counts and tolerance positive.
    pub fn validate(&self) -> Result<(), Error> {
        for (field, value) in [
            ("omega", self.omega),
            ("theta", self.theta),
            ("time", self.time),
        ] {
            if !value.is_finite() {
                return Err(Error::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite",
                });
            }
        }
        let positive = [
            ("load_steps", self.load_steps as f64),
            ("tolerance", self.tolerance),
            ("max_iterations", self.max_iterations as f64),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        // Steps below the smallest load step would stop the load factor from advancing (a
        // step below half its spacing leaves it where it is).
        if self.load_steps as f64 > 1.0 / MIN_LOAD_STEP {
            return Err(Error::InvalidParameter {
                field: "load_steps",
                value: self.load_steps as f64,
                reason: "must be at most 1,000,000 (the smallest load step is 1e-6)",
            });
        }
        Ok(())
    }
}

/// The result of [`Assembly::static_equilibrium`].
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    /// The deformed coordinates `q*` (for a free hub `[theta*, q*]`).
    pub q: Vec<f64>,
    /// Newton iterations over all load steps.
    pub iterations: usize,
    /// Load steps taken (halved steps included).
    pub load_steps: usize,
    /// The largest entry of `|f(q*)|` at the full load.
    pub residual: f64,
}

/// The most converged load steps a doubling of the step waits for (after failed doublings).
const MAX_WAIT: usize = 8;

/// The smallest load step before the solve gives up.
const MIN_LOAD_STEP: f64 = 1e-6;

/// A static problem `r(lambda, x) = 0` for the load-stepping Newton solve.
trait StaticProblem {
    /// `r(lambda, x)` into `r`.
    fn residual(&self, lambda: f64, x: &[f64], r: &mut [f64]);

    /// Solves `dr/dx dx = rhs` in place at `x`; `false` when the
    /// tangent is singular.
    fn solve_tangent(&self, lambda: f64, x: &[f64], rhs: &mut [f64]) -> bool;

    /// What a tangent that is singular before any load step has converged, down to the
    /// smallest load step, says of the problem (the `what` of [`Error::Singular`]).
    const SINGULAR: &'static str;

    /// Shortens a Newton step `dx` where one of its coordinates must not move far at once
    /// (the default leaves it).
    fn limit(&self, dx: &mut [f64]) {
        let _ = dx;
    }
}

/// The largest change of a free hub's angle in one Newton step (rad): the weight's moment is
/// periodic in the angle, and where its derivative vanishes (an arm released level) the
/// linearised step is unbounded.
const MAX_ANGLE_STEP: f64 = 0.5;

/// Newton's method with load stepping on `problem` from `x0` (FORMULATION.md §4, "Static
/// equilibrium").
fn solve<P: StaticProblem>(
    problem: &P,
    x0: Vec<f64>,
    options: &StaticOptions,
) -> Result<Equilibrium, Error> {
    options.validate()?;
    let mut out = Equilibrium {
        q: x0,
        iterations: 0,
        load_steps: 0,
        residual: 0.0,
    };
    let initial_step = 1.0 / options.load_steps as f64;
    let (mut lambda, mut step) = (0.0, initial_step);
    // Converged steps since the last failure or growth, how many in a row a growth waits for,
    // and whether the step being tried is a grown one. A grown step that fails doubles the
    // wait: on a uniformly hard stretch the growths, each a failed Newton solve, become rare
    // instead of costing one in three attempts.
    let (mut converged, mut needed, mut grown) = (0, 2, false);
    let mut r = vec![0.0; out.q.len()];
    while lambda < 1.0 {
        let target = (lambda + step).min(1.0);
        out.load_steps += 1;
        // From a converged shape the elastic and centrifugal forces are finite: a residual
        // that is not is the loads' or a free hub's torque law's (returning NaN), which no
        // smaller step mends.
        problem.residual(target, &out.q, &mut r);
        if let Some(i) = r.iter().position(|v| !v.is_finite()) {
            return Err(Error::InvalidInput {
                field: "loads",
                reason: format!(
                    "the static residual's entry {i} is {} at load factor {target} in a \
                     converged shape: a tip or distributed load law, gravity or a hub torque \
                     law is not finite at t = {}",
                    r[i], options.time
                ),
            });
        }
        match newton(problem, options, target, &out.q, &mut r) {
            Ok((q, iterations)) => {
                out.iterations += iterations;
                out.q = q;
                lambda = target;
                converged += 1;
                if grown {
                    needed = 2;
                }
                grown = false;
                // Two in a row at least, not one: the step that first converges after a
                // halving is often just at the edge of what converges, and doubling it at
                // once would fail again.
                if converged >= needed && step < initial_step {
                    step = (2.0 * step).min(initial_step);
                    converged = 0;
                    grown = true;
                }
            }
            Err((iterations, residual, singular)) => {
                out.iterations += iterations;
                if grown {
                    // At most 8: a long hard stretch must not leave a wait as long as itself
                    // for the easy rest of the path.
                    needed = (2 * needed).min(MAX_WAIT);
                }
                (converged, grown) = (0, false);
                step *= 0.5;
                // Singular from the unloaded state on: the problem, not the load, is at fault.
                if step < MIN_LOAD_STEP && singular && lambda == 0.0 {
                    return Err(Error::Singular {
                        what: P::SINGULAR,
                        t: options.time,
                        stats: Default::default(),
                    });
                }
                if step < MIN_LOAD_STEP {
                    return Err(Error::NoEquilibrium {
                        load_factor: lambda,
                        iterations: out.iterations,
                        residual,
                    });
                }
            }
        }
    }
    problem.residual(1.0, &out.q, &mut r);
    out.residual = largest_magnitude(&r);
    Ok(out)
}

/// Newton's method at load factor `lambda` from `x0`, whose residual `r` holds (and is
/// overwritten): the converged state and the iterations, or the iterations spent, the last
/// residual's largest entry and whether the tangent was singular.
fn newton(
    problem: &impl StaticProblem,
    options: &StaticOptions,
    lambda: f64,
    x0: &[f64],
    r: &mut [f64],
) -> Result<(Vec<f64>, usize), (usize, f64, bool)> {
    let mut x = x0.to_vec();
    let mut last = f64::INFINITY;
    for it in 1..=options.max_iterations {
        if it > 1 {
            problem.residual(lambda, &x, r);
        }
        last = largest_magnitude(r);
        if !last.is_finite() {
            return Err((it, last, false));
        }
        if last == 0.0 {
            return Ok((x, it));
        }
        // dr/dx dx = -r.
        let mut dx: Vec<f64> = r.iter().map(|v| -v).collect();
        if !problem.solve_tangent(lambda, &x, &mut dx) {
            return Err((it, last, true));
        }
        problem.limit(&mut dx);
        let (size, change) = (largest_magnitude(&x), largest_magnitude(&dx));
        for (a, d) in x.iter_mut().zip(&dx) {
            *a += d;
        }
        if !change.is_finite() {
            return Err((it, last, false));
        }
        if change <= options.tolerance * size {
            return Ok((x, it));
        }
    }
    Err((options.max_iterations, last, false))
}

/// The static problem of a prescribed rotation: `f(q) = 0`.
struct Prescribed<'a, K> {
    assembly: &'a Assembly<K>,
    options: &'a StaticOptions,
}

impl<K: ElementKernel> StaticProblem for Prescribed<'_, K> {
    const SINGULAR: &'static str =
        "static tangent stiffness at zero load (a coordinate without stiffness)";

    fn residual(&self, lambda: f64, q: &[f64], r: &mut [f64]) {
        self.assembly.static_residual(self.options, lambda, q, r);
    }

    fn solve_tangent(&self, lambda: f64, q: &[f64], rhs: &mut [f64]) -> bool {
        let mut lu = self.assembly.static_tangent(self.options, lambda, q);
        let ok = lu.factor();
        if ok {
            lu.solve(rhs);
        }
        ok
    }
}

impl<K: ElementKernel> Assembly<K> {
    /// The static equilibrium `f(q*) = 0` at the constant rate and the frame angle of
    /// `options`: centrifugal load, gravity, the tip load and the tip body's inertia, against
    /// the strain energy's force. Fails with [`Error::NoEquilibrium`] when Newton's method does
    /// not converge even at the smallest load step, with [`Error::Singular`] when the
    /// tangent is singular before any load step converged (a coordinate without stiffness: the
    /// free hub's angle of [`FreeAssembly::static_equilibrium`] without a restoring torque),
    /// and with [`Error::InvalidInput`] when a load (or a free hub's torque law) is not finite.
    ///
    /// At a nonzero rate with gravity or a tip load fixed in the inertial frame the result is
    /// a snapshot with the frame frozen at `options.theta`: those loads turn in a spinning
    /// frame, so the shape is not an equilibrium of the motion (the beam leaves it at once),
    /// and [`linearize_equilibrium`](Self::linearize_equilibrium) refuses the case.
    ///
    /// Newton's method finds an equilibrium near its start, stable or not: past a buckling
    /// load a perfectly straight beam stays straight (the unstable branch, returned as `Ok`),
    /// and a small imperfection (a transverse tip load) selects a buckled one.
    pub fn static_equilibrium(&self, options: &StaticOptions) -> Result<Equilibrium, Error> {
        let problem = Prescribed {
            assembly: self,
            options,
        };
        solve(&problem, vec![0.0; self.dof()], options)
    }

    /// `f(q)` at rest in the frame, with the loads scaled by `lambda`.
    fn static_residual(&self, options: &StaticOptions, lambda: f64, q: &[f64], r: &mut [f64]) {
        let zero = vec![0.0; q.len()];
        let w = options.omega * lambda.sqrt();
        self.force_at_rate(w, 0.0, q, &zero, r);
        let mut applied = vec![0.0; q.len()];
        self.attachments()
            .add_applied(options.time, options.theta, q, &mut applied);
        for (a, b) in r.iter_mut().zip(&applied) {
            *a += lambda * b;
        }
    }

    /// The band LU storage of `df/dq` at `q`, unfactorized.
    fn static_tangent(&self, options: &StaticOptions, lambda: f64, q: &[f64]) -> BandLu<f64> {
        let n = q.len();
        let zero = vec![0.0; n];
        let w = options.omega * lambda.sqrt();
        let mut jq = BandMatrix::zeros(n, HALF_BANDWIDTH, HALF_BANDWIDTH);
        // Element by element: the kernel's analytic blocks where it has them, else its exact
        // stiffness with central differences of its inertial force (linear in the coordinates
        // at a given rate), or five-point central differences of its whole force. Forward
        // differences of the assembled force lost the bending stiffness's digits to the axial
        // one's rounding, and Newton's method stalled on fine meshes (32 elements rolled up by
        // an end moment stalled at two thirds of half a turn).
        let spinning = self.spinning();
        for k in 0..self.kernel().elements() {
            let (block, _) = spinning.element_jacobians(k, w, (&gather(q, k), &[0.0; 6]), false);
            let (r0, skip) = block_origin(k);
            jq.add_block(r0, skip, &block);
        }
        self.attachments()
            .inertial_jacobian((w, 0.0), (q, &zero), false, |i, j, v| jq.add(i, j, v));
        self.attachments()
            .applied_jacobian(options.time, options.theta, q, |i, j, v| {
                jq.add(i, j, lambda * v)
            });
        let mut lu = BandLu::new(n, HALF_BANDWIDTH, HALF_BANDWIDTH);
        for i in 0..n {
            for j in jq.row_columns(i) {
                lu.set(i, j, jq.get(i, j));
            }
        }
        lu
    }
}

/// The static problem of a free hub at `x = [theta, q]`: the hub equation and `f`, at rest.
struct Free<'a, K> {
    assembly: &'a FreeAssembly<K>,
    options: &'a StaticOptions,
}

impl<K: HubKernel> StaticProblem for Free<'_, K> {
    const SINGULAR: &'static str = "static tangent: the hub angle is undetermined (no torque \
                                    law that depends on it, no gravity, no load fixed in the \
                                    inertial frame)";

    fn residual(&self, lambda: f64, x: &[f64], r: &mut [f64]) {
        self.assembly.static_residual(self.options, lambda, x, r);
    }

    fn solve_tangent(&self, lambda: f64, x: &[f64], rhs: &mut [f64]) -> bool {
        // The elastic block is banded, the hub's row and column dense: factorized as a band
        // bordered by them, in time proportional to the mesh.
        let o = x.len();
        let w = HALF_BANDWIDTH;
        let mut j = BandMatrix::bordered(o, 1, w, w);
        self.assembly
            .static_tangent_entries(self.options, lambda, x, |a, b, v| j.add(a, b, v));
        if !j.is_finite() {
            // A tangent that is not finite (a torque law undefined beside the state, say)
            // gives a step that is not: a failed load step, not a singular tangent.
            rhs.fill(f64::NAN);
            return true;
        }
        let mut lu = BorderedLu::new(o, w, w);
        for a in 0..o {
            for b in j.row_columns(a) {
                lu.set(a, b, j.get(a, b));
            }
        }
        if !lu.factor() {
            return false;
        }
        lu.solve(rhs);
        rhs.iter().all(|v| v.is_finite())
    }

    fn limit(&self, dx: &mut [f64]) {
        let turn = dx[0].abs();
        if turn > MAX_ANGLE_STEP {
            let scale = MAX_ANGLE_STEP / turn;
            dx.iter_mut().for_each(|d| *d *= scale);
        }
    }
}

impl<K: HubKernel> FreeAssembly<K> {
    /// The static equilibrium of the free hub and the beam at rest: `x* = [theta*, q*]`
    /// (returned as [`Equilibrium::q`]) where the hub equation `tau(t, y) + Q_theta + Q_load
    /// = 0` and the elastic equations `f = 0` hold with `x' = 0` and `w = 0`, from
    /// `theta = options.theta`: for instance an arm hanging under gravity against a torque law
    /// that reads the angle. The loads (gravity, the tip and distributed loads) and the
    /// torque law are stepped together: at a load factor `lambda` the hub equation is
    /// `lambda (tau + Q_theta + Q_load) = 0`, the full hub balance at the partial deflection,
    /// so that a torque holding the arm against its weight (a constant one, say) is met by
    /// all of the weight's moment at every step. A nonzero `options.omega` is an error: a hub spinning at `w` turns, so what holds
    /// its angle (gravity, a tip load fixed in the inertial plane, a torque law reading the
    /// angle) cannot stay put, and without those the angle is undetermined; the beam spinning
    /// steadily is the prescribed rotation's [`Assembly::static_equilibrium`], or the state
    /// about which [`linearize`](FreeAssembly::linearize) linearises the free rotor. The
    /// tangent is the elastic band bordered by the hub's dense row and column, factorized in
    /// time proportional to the mesh; without a torque that depends on the angle, gravity or
    /// a tip load fixed in the inertial frame, the hub angle is undetermined and the tangent
    /// singular. A Newton step turns the hub by
    /// at most half a radian (released level, where the weight's moment has no slope in the
    /// angle, the linearised step is unbounded), and
    /// the equilibrium found is the one nearest the start, stable or not: an arm released
    /// level may settle inverted.
    pub fn static_equilibrium(&self, options: &StaticOptions) -> Result<Equilibrium, Error> {
        options.validate()?;
        if options.omega != 0.0 {
            return Err(Error::InvalidInput {
                field: "omega",
                reason: format!(
                    "a free hub's static equilibrium is at rest (omega = 0): spinning at {} \
                     rad/s its angle grows, so no angle holds still; a steadily spinning beam \
                     is a prescribed rotation's static equilibrium at that rate",
                    options.omega
                ),
            });
        }
        let problem = Free {
            assembly: self,
            options,
        };
        let mut x0 = vec![0.0; self.coordinates()];
        x0[0] = options.theta;
        solve(&problem, x0, options)
    }

    /// The state `[x, w, 0]` of the coordinates `x` at rest at rate `w`.
    pub(super) fn resting(x: &[f64], w: f64) -> Vec<f64> {
        let mut y = x.to_vec();
        y.push(w);
        y.extend(std::iter::repeat_n(0.0, x.len() - 1));
        y
    }

    /// `[hub equation, f]` at `x = [theta, q]` at rest, loads and torque law scaled by
    /// `lambda`.
    fn static_residual(&self, options: &StaticOptions, lambda: f64, x: &[f64], r: &mut [f64]) {
        let (theta, q) = (x[0], &x[1..]);
        let w = options.omega * lambda.sqrt();
        let zero = vec![0.0; q.len()];
        let kernel = self.kernel();
        let elastic = &mut r[1..];
        elastic.fill(0.0);
        for k in 0..kernel.elements() {
            let mut fe = [0.0; 6];
            kernel.force(k, &gather(q, k), &[0.0; 6], w, 0.0, &mut fe);
            scatter(elastic, k, &fe);
        }
        let attachments = self.attachments();
        attachments.add_inertial((w, 0.0), q, &zero, elastic);
        let mut applied = vec![0.0; q.len()];
        attachments.add_applied(options.time, theta, q, &mut applied);
        for (a, b) in elastic.iter_mut().zip(&applied) {
            *a += lambda * b;
        }
        // The elements' and the tip body's hub forces vanish at rest (`-2 w S^T q'`): what is
        // left of the hub equation is the torque law and the applied loads' moments.
        // The torque law is stepped with the loads: a torque that holds the arm against its
        // weight must meet all of the weight's moment at every load factor, not a share of it
        // (a constant holding torque balanced by a quarter of the weight has no angle).
        let y = Self::resting(x, w);
        let moments = attachments.hub_force(options.time, theta, q, &zero, w);
        r[0] = lambda * (self.torque(options.time, &y) + moments);
    }

    /// `d[hub equation, f]/dx` at `x`, dense (see
    /// [`static_tangent_entries`](Self::static_tangent_entries)).
    pub(super) fn static_tangent(
        &self,
        options: &StaticOptions,
        lambda: f64,
        x: &[f64],
    ) -> DMatrix<f64> {
        let o = x.len();
        let mut j = DMatrix::zeros(o, o);
        self.static_tangent_entries(options, lambda, x, |a, b, v| j[(a, b)] += v);
        j
    }

    /// The entries of `d[hub equation, f]/dx` at `x`, each handed to `add` (row, column,
    /// value; an entry may come in several parts): the elements' blocks (the kernel's analytic
    /// ones, or its exact stiffness with differences of its inertial force) and the
    /// attachments' and applied loads' terms, within the elastic band, and the hub's row and
    /// column with the torque law's central differences.
    pub(super) fn static_tangent_entries(
        &self,
        options: &StaticOptions,
        lambda: f64,
        x: &[f64],
        mut add: impl FnMut(usize, usize, f64),
    ) {
        let o = x.len();
        let (theta, q) = (x[0], &x[1..]);
        let w = options.omega * lambda.sqrt();
        // The elements' blocks: analytic where the kernel has them, else from its exact
        // stiffness and central differences of its inertial force (see the prescribed case).
        let spinning = self.spinning();
        for k in 0..self.kernel().elements() {
            let (jq, _) = spinning.element_jacobians(k, w, (&gather(q, k), &[0.0; 6]), false);
            for_each_entry(k, FULL_BLOCK, |gi, gj, a, b| add(1 + gi, 1 + gj, jq[a][b]));
        }
        let attachments = self.attachments();
        let zero = vec![0.0; q.len()];
        attachments.inertial_jacobian((w, 0.0), (q, &zero), false, |a, b, v| add(1 + a, 1 + b, v));
        let index = |s: Slot| match s {
            Slot::Hub => Some(0),
            Slot::Elastic(g) => Some(1 + g),
            Slot::HubRate | Slot::ElasticRate(_) => None,
        };
        let zero = vec![0.0; q.len()];
        // At rest every remaining term is an applied load's (the tip body's vanish with q').
        attachments.add_hub_jacobian(options.time, (theta, w), (q, &zero), |a, b, v| {
            if let (Some(a), Some(b)) = (index(a), index(b)) {
                add(a, b, lambda * v);
            }
        });
        // The torque law's derivatives by central differences, as in the dynamic Jacobian.
        let mut y = Self::resting(x, w);
        self.torque_differences(options.time, &mut y, 0..o, |c, d| add(0, c, lambda * d));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `r = atan(x - s(lambda))` along a load path `s`. Newton's method on `atan` from `z0`
    /// converges only for `|z0| < 1.39`, so a load step converges only where
    /// `s(lambda + step) - s(lambda) < 1.39`: at most 0.0139 where the slope is 100.
    struct AtanPath(fn(f64) -> f64);

    impl StaticProblem for AtanPath {
        const SINGULAR: &'static str = "none";
        fn residual(&self, lambda: f64, x: &[f64], r: &mut [f64]) {
            r[0] = (x[0] - (self.0)(lambda)).atan();
        }
        fn solve_tangent(&self, lambda: f64, x: &[f64], rhs: &mut [f64]) -> bool {
            let z = x[0] - (self.0)(lambda);
            rhs[0] *= 1.0 + z * z;
            true
        }
    }

    /// Solved from 0 with one initial load step: the load steps taken.
    fn load_steps(path: fn(f64) -> f64) -> usize {
        let options = StaticOptions {
            tolerance: 1e-14,
            ..Default::default()
        };
        let solved = solve(&AtanPath(path), vec![0.0], &options).expect("converges");
        assert!((solved.q[0] - path(1.0)).abs() < 1e-10, "{:?}", solved);
        solved.load_steps
    }

    /// Steep (slope 100) up to `lambda = 0.1`, gentle (slope 1) after it: the steep stretch
    /// needs steps of 1/128 (1/64 moves `s` by 1.56), reached after seven halvings. Without
    /// growth all of the load would be applied in those steps, 128 of them, 135 attempts;
    /// with it the steep tenth takes steps of 1/128 and attempts of 1/64 in turn, and past it
    /// the step doubles back to 1: 33 attempts in all.
    #[test]
    fn a_halved_load_step_grows_again_past_the_hard_stretch() {
        let steps = load_steps(|l| 100.0 * l.min(0.1) + (l - 0.1).max(0.0));
        assert!(steps <= 40, "{steps} load steps");
    }

    /// Steep over the whole path: every step must stay at 1/128, and each doubling fails.
    /// With a doubling after every two converged steps that cost one failed Newton solve in
    /// three attempts (198 attempts, against 135 without growth); with the wait doubled after
    /// each failed doubling, up to 8 steps, 152.
    #[test]
    fn a_uniformly_hard_path_is_not_retried_at_every_other_step() {
        let steps = load_steps(|l| 100.0 * l);
        assert!(steps <= 160, "{steps} load steps");
    }

    /// Steep for half the path, gentle after: the wait the failed doublings built up is
    /// bounded, so the step grows soon after the steep half: 94 attempts (an unbounded wait
    /// grew to 64 steps of 1/128 and took 139, more than the 135 without growth).
    #[test]
    fn a_long_hard_stretch_does_not_hold_the_step_back_after_it() {
        let steps = load_steps(|l| 100.0 * l.min(0.5) + (l - 0.5).max(0.0));
        assert!(steps <= 100, "{steps} load steps");
    }

    /// Each Newton iteration evaluates the residual once, the first at the load step's start
    /// shape, which the check for finite loads has already evaluated: on a linear problem with
    /// one load step, that check, the second iteration (the residual vanishes) and the final
    /// residual of the equilibrium: three (four when the first was evaluated twice).
    #[test]
    fn each_newton_iteration_evaluates_the_residual_once() {
        struct Linear(std::cell::Cell<usize>);
        impl StaticProblem for Linear {
            const SINGULAR: &'static str = "none";
            fn residual(&self, lambda: f64, x: &[f64], r: &mut [f64]) {
                self.0.set(self.0.get() + 1);
                r[0] = 2.0 * x[0] - lambda;
            }
            fn solve_tangent(&self, _: f64, _: &[f64], rhs: &mut [f64]) -> bool {
                rhs[0] *= 0.5;
                true
            }
        }
        let problem = Linear(std::cell::Cell::new(0));
        let solved = solve(&problem, vec![0.0], &StaticOptions::default()).unwrap();
        assert_eq!(solved.q, vec![0.5]);
        assert_eq!(solved.iterations, 2);
        assert_eq!(problem.0.get(), 3);
    }

    /// A load that is not finite is reported as such, not as an equilibrium that halving the
    /// load step down to its floor could not find.
    #[test]
    fn a_load_that_is_not_finite_is_an_input_error() {
        struct NanLoad;
        impl StaticProblem for NanLoad {
            const SINGULAR: &'static str = "none";
            fn residual(&self, lambda: f64, x: &[f64], r: &mut [f64]) {
                r[0] = x[0] - lambda * f64::NAN;
            }
            fn solve_tangent(&self, _: f64, _: &[f64], _: &mut [f64]) -> bool {
                true
            }
        }
        let e = solve(&NanLoad, vec![0.0], &StaticOptions::default()).unwrap_err();
        assert!(
            matches!(e, Error::InvalidInput { field: "loads", .. }),
            "{e}"
        );
    }
}

//! Static equilibrium of a beam in the frame rotating at a constant rate: the deformed shape
//! `q*` with `f(q*) = 0` at `q' = q'' = 0`, `alpha = 0`, with gravity fixed in the frame (the
//! frame held at one angle) and the tip load at one instant (FORMULATION.md §4, "Static
//! equilibrium").
//!
//! Newton's method on `f(q) = 0` with the tangent `df/dq` from the kernel's analytic Jacobian
//! blocks (the tip body's `w^2 m B^T B` added), or from banded finite differences of `f` for a
//! kernel without them; the loads are applied in steps of a load factor `lambda` from 0 to 1
//! (`w^2`, gravity and the tip load scaled by `lambda`), each step started from the last
//! converged shape, and halved when Newton's method does not converge.

use super::prescribed::{add_force_bands, HALF_BANDWIDTH};
use super::{Assembly, ElementKernel};
use crate::band::BandMatrix;
use crate::error::Error;
use crate::solvers::BandLu;

/// Settings of [`Assembly::static_equilibrium`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticOptions {
    /// The constant frame rate `w` (rad/s).
    pub omega: f64,
    /// The frame's angle `theta` (rad), which fixes gravity's direction in the frame.
    pub theta: f64,
    /// The time at which a tip load's time law is evaluated (s).
    pub time: f64,
    /// Number of equal load steps to start with (at least 1); a step whose Newton iteration
    /// fails is halved.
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
        Ok(())
    }
}

/// The result of [`Assembly::static_equilibrium`].
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    /// The deformed coordinates `q*`.
    pub q: Vec<f64>,
    /// Newton iterations over all load steps.
    pub iterations: usize,
    /// Load steps taken (halved steps included).
    pub load_steps: usize,
    /// The largest entry of `|f(q*)|` at the full load.
    pub residual: f64,
}

/// The smallest load step before the solve gives up.
const MIN_LOAD_STEP: f64 = 1e-6;

impl<K: ElementKernel> Assembly<K> {
    /// The static equilibrium `f(q*) = 0` at the constant rate and the frame angle of
    /// `options`: centrifugal load, gravity, the tip load and the tip body's inertia, against
    /// the strain energy's force. Fails with [`Error::NoEquilibrium`] when Newton's method does
    /// not converge even at the smallest load step (for instance past a buckling load).
    pub fn static_equilibrium(&self, options: &StaticOptions) -> Result<Equilibrium, Error> {
        options.validate()?;
        let n = self.dof();
        let mut out = Equilibrium {
            q: vec![0.0; n],
            iterations: 0,
            load_steps: 0,
            residual: 0.0,
        };
        let (mut lambda, mut step) = (0.0, 1.0 / options.load_steps as f64);
        while lambda < 1.0 {
            let target = (lambda + step).min(1.0);
            out.load_steps += 1;
            match self.newton(options, target, &out.q) {
                Ok((q, iterations)) => {
                    out.iterations += iterations;
                    out.q = q;
                    lambda = target;
                }
                Err((iterations, residual)) => {
                    out.iterations += iterations;
                    step *= 0.5;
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
        let mut r = vec![0.0; n];
        self.static_residual(options, 1.0, &out.q, &mut r);
        out.residual = r.iter().fold(0.0, |m, v| m.max(v.abs()));
        Ok(out)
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

    /// Newton's method at load factor `lambda` from `q0`: the converged shape and the
    /// iterations, or the iterations spent and the last residual's largest entry.
    fn newton(
        &self,
        options: &StaticOptions,
        lambda: f64,
        q0: &[f64],
    ) -> Result<(Vec<f64>, usize), (usize, f64)> {
        let n = q0.len();
        let mut q = q0.to_vec();
        let mut r = vec![0.0; n];
        let mut last = f64::INFINITY;
        for it in 1..=options.max_iterations {
            self.static_residual(options, lambda, &q, &mut r);
            last = r.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
            if !last.is_finite() {
                return Err((it, last));
            }
            if last == 0.0 {
                return Ok((q, it));
            }
            let mut lu = self.static_tangent(options, lambda, &q, &r);
            if !lu.factor() {
                return Err((it, last));
            }
            // J dq = -r.
            r.iter_mut().for_each(|v| *v = -*v);
            lu.solve(&mut r);
            let size = q.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
            let change = r.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
            for (x, d) in q.iter_mut().zip(&r) {
                *x += d;
            }
            if !change.is_finite() {
                return Err((it, last));
            }
            if change <= options.tolerance * size {
                return Ok((q, it));
            }
        }
        Err((options.max_iterations, last))
    }

    /// The band LU storage of `df/dq` at `q` (residual `r` there), unfactorized.
    fn static_tangent(
        &self,
        options: &StaticOptions,
        lambda: f64,
        q: &[f64],
        r: &[f64],
    ) -> BandLu<f64> {
        let n = q.len();
        let mut lu = BandLu::new(n, HALF_BANDWIDTH, HALF_BANDWIDTH);
        if self.kernel().has_jacobian() {
            let mut jq = BandMatrix::zeros(n, HALF_BANDWIDTH, HALF_BANDWIDTH);
            let mut jv = jq.clone();
            let zero = vec![0.0; n];
            let w = options.omega * lambda.sqrt();
            add_force_bands(
                self.kernel(),
                (&[], self.attachments()),
                (w, 0.0),
                (q, &zero),
                0,
                &mut jq,
                &mut jv,
            );
            for i in 0..n {
                for j in jq.row_columns(i) {
                    lu.set(i, j, jq.get(i, j));
                }
            }
        } else {
            self.difference_tangent(options, lambda, q, r, &mut lu);
        }
        lu
    }

    /// `df/dq` by forward differences, columns `2 HALF_BANDWIDTH + 1` apart perturbed together
    /// (their bands do not overlap).
    fn difference_tangent(
        &self,
        options: &StaticOptions,
        lambda: f64,
        q: &[f64],
        r: &[f64],
        lu: &mut BandLu<f64>,
    ) {
        let n = q.len();
        let stride = 2 * HALF_BANDWIDTH + 1;
        let l = self.beam_params().length / self.kernel().elements() as f64;
        let (mut qp, mut rp) = (q.to_vec(), vec![0.0; n]);
        for first in 0..stride.min(n) {
            for j in (first..n).step_by(stride) {
                // Displacements scale with the element length, rotations are dimensionless.
                let unit = if j % 3 < 2 { l } else { 1.0 };
                qp[j] = q[j] + 1e-7 * q[j].abs().max(1e-2 * unit);
            }
            self.static_residual(options, lambda, &qp, &mut rp);
            for j in (first..n).step_by(stride) {
                let h = qp[j] - q[j];
                let rows = j.saturating_sub(HALF_BANDWIDTH)..(j + HALF_BANDWIDTH + 1).min(n);
                for i in rows {
                    lu.set(i, j, (rp[i] - r[i]) / h);
                }
                qp[j] = q[j];
            }
        }
    }
}

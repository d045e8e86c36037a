//! A beam on a prescribed rotation at a constant rate `w`: its steady centrifugal equilibrium
//! in the floating frame, its linearisation about it and the modes and Campbell diagram of
//! [`modal`](crate::modal), for any element kernel.
//!
//! At a constant rate the equations `M q'' = f(q, q', w)` have the steady solution `q*` with
//! `f(q*, 0, w) = 0`. A perturbation `x = q - q*` obeys, to first order,
//! `M x'' = (df/dq) x + (df/dq') x'`, so `K = -df/dq` (the tangent stiffness less the
//! centrifugal softening) and `G + C = -df/dq'` (Coriolis plus damping). The derivatives are the
//! kernel's analytic Jacobian blocks where it has them and central differences of the
//! assembled force otherwise.

use nalgebra::DMatrix;

use super::mesh::{self, for_each_entry, gather};
use super::{Assembly, Block6, ElementKernel};
use crate::beam::BeamModel;
use crate::error::Error;
use crate::modal::{self, Campbell, Linearization, ModalOptions, Mode};

/// Newton iterations per attempt at the centrifugal equilibrium.
const NEWTON_ITERATIONS: usize = 40;

/// Halvings of the squared rate allowed when Newton's method from the start fails.
const CONTINUATION_DEPTH: u32 = 8;

impl<K: ElementKernel> Assembly<K> {
    /// The steady centrifugal equilibrium `q*` at the constant rate `omega` (rad/s):
    /// `f(q*, 0, omega) = 0`, by Newton's method from the undeformed beam, with continuation in
    /// `omega^2` if that fails. An error if no equilibrium is found (a beam spun beyond the
    /// rate its model can carry).
    pub fn centrifugal_equilibrium(&self, omega: f64) -> Result<Vec<f64>, Error> {
        self.equilibrium_from(omega, &vec![0.0; self.dof()])
    }

    /// The equilibrium at `omega` from the start `q0` (a nearby rate's equilibrium, say).
    fn equilibrium_from(&self, omega: f64, q0: &[f64]) -> Result<Vec<f64>, Error> {
        if !omega.is_finite() {
            return Err(Error::InvalidParameter {
                field: "omega",
                value: omega,
                reason: "must be finite",
            });
        }
        // `from`: a rate and a start for Newton's method there (the last rate solved).
        let mut from = (0.0f64, q0.to_vec());
        let mut target = omega;
        let mut depth = 0;
        loop {
            match self.newton_equilibrium(target, &from.1) {
                Some(q) if target == omega => return Ok(q),
                Some(q) => {
                    from = (target, q);
                    target = omega;
                }
                None if depth < CONTINUATION_DEPTH => {
                    // Half of the way in the squared rate, which the centrifugal load scales with.
                    depth += 1;
                    target = (0.5 * (target * target + from.0 * from.0)).sqrt() * omega.signum();
                }
                None => {
                    return Err(Error::InvalidInput {
                        field: "omega",
                        reason: format!(
                            "no centrifugal equilibrium found at {omega} rad/s (Newton's method \
                             failed beyond {} rad/s even with continuation in the rate): the \
                             model may carry no steady state at this rate",
                            from.0
                        ),
                    })
                }
            }
        }
    }

    /// Newton's method for `f(q, 0, omega) = 0` from `q0`; `None` when it does not converge.
    fn newton_equilibrium(&self, omega: f64, q0: &[f64]) -> Option<Vec<f64>> {
        let n = self.dof();
        let zero = vec![0.0; n];
        let mut q = q0.to_vec();
        let mut f = vec![0.0; n];
        // The scale of the load: the centrifugal force on the undeformed beam.
        self.force_at_rate(omega, 0.0, &zero, &zero, &mut f);
        let load = inf_norm(&f);
        let length = self.params().length;
        for _ in 0..NEWTON_ITERATIONS {
            self.force_at_rate(omega, 0.0, &q, &zero, &mut f);
            if !f.iter().all(|v| v.is_finite()) {
                return None;
            }
            if inf_norm(&f) <= 1e-13 * load {
                return Some(q);
            }
            let (jq, _) = self.force_jacobians(omega, &q, &zero);
            let dq = jq.lu().solve(&nalgebra::DVector::from_column_slice(&f))?;
            for (x, d) in q.iter_mut().zip(dq.iter()) {
                *x -= d;
            }
            if inf_norm(dq.as_slice()) <= 1e-14 * (inf_norm(&q) + 1e-12 * length) {
                return Some(q);
            }
        }
        None
    }

    /// `df/dq` and `df/dq'` (damping included) at rate `w`, no angular acceleration, dense.
    fn force_jacobians(&self, w: f64, q: &[f64], qd: &[f64]) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.dof();
        let mut jq = DMatrix::zeros(n, n);
        let mut jd = DMatrix::zeros(n, n);
        for k in 0..self.kernel().elements() {
            let (bq, mut bd) = self.element_jacobians(k, w, &gather(q, k), &gather(qd, k));
            if let Some(c) = self.damping_block(k) {
                for (row, c_row) in bd.iter_mut().zip(c) {
                    for (x, c) in row.iter_mut().zip(c_row) {
                        *x -= c;
                    }
                }
            }
            for_each_entry(k, mesh::FULL_BLOCK, |i, j, a, b| {
                jq[(i, j)] += bq[a][b];
                jd[(i, j)] += bd[a][b];
            });
        }
        (jq, jd)
    }

    /// `df_e/de` and `df_e/de'` of element `k` at rate `w` without damping: the kernel's
    /// analytic blocks if it has them; else its exact stiffness where it provides one with
    /// central differences of the inertial force (linear in `e` and `e'` at a given rate, so the
    /// differences are exact up to rounding), or central differences of the whole force.
    fn element_jacobians(&self, k: usize, w: f64, e: &[f64; 6], d: &[f64; 6]) -> (Block6, Block6) {
        let kernel = self.kernel();
        let (mut jq, mut jd) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
        if kernel.has_jacobian() {
            kernel.jacobian(k, e, d, w, 0.0, &mut jq, &mut jd);
            return (jq, jd);
        }
        let mut stiffness = [[0.0; 6]; 6];
        let exact = kernel.elastic_stiffness(k, e, &mut stiffness);
        let force = |e: &[f64; 6], d: &[f64; 6], out: &mut [f64; 6]| {
            if exact {
                kernel.inertial_force(k, e, d, w, 0.0, out)
            } else {
                kernel.force(k, e, d, w, 0.0, out)
            }
        };
        // Five-point central differences: exact for the cubic forces of a polynomial strain
        // energy (models 1-4), so the step can be large enough for rounding not to matter.
        // Three points would leave a truncation error `h^2 f'''(e) / 6` that, the axial
        // stiffness being 1e7 times the bending stiffness, costs the lowest frequencies six
        // digits at any usable step. Steps are relative to the element length for positions,
        // to one radian for section rotations, to `(|w| + 1) l` for rates.
        let l = self.params().length / kernel.elements() as f64;
        let unit = |a: usize| if a % 3 == 2 { 1.0 } else { l };
        let column = |x: &[f64; 6], b: usize, h: f64, f: &dyn Fn(&[f64; 6], &mut [f64; 6])| {
            let mut sum = [0.0; 6];
            for (shift, weight) in [(2.0, -1.0), (1.0, 8.0), (-1.0, -8.0), (-2.0, 1.0)] {
                let mut xs = *x;
                xs[b] += shift * h;
                let mut out = [0.0; 6];
                f(&xs, &mut out);
                for (s, o) in sum.iter_mut().zip(out) {
                    *s += weight * o;
                }
            }
            sum.map(|s| s / (12.0 * h))
        };
        for b in 0..6 {
            let h = 1e-3 * e[b].abs().max(unit(b));
            let dq = column(e, b, h, &|x, out| force(x, d, out));
            let h = 1e-3 * d[b].abs().max(unit(b) * (w.abs() + 1.0));
            let dd = column(d, b, h, &|x, out| force(e, x, out));
            for a in 0..6 {
                jq[a][b] = dq[a] - stiffness[a][b];
                jd[a][b] = dd[a];
            }
        }
        (jq, jd)
    }

    /// The assembled damping matrix `C` (zero without damping), dense.
    fn damping_matrix(&self) -> DMatrix<f64> {
        let n = self.dof();
        let mut c = DMatrix::zeros(n, n);
        for k in 0..self.kernel().elements() {
            if let Some(block) = self.damping_block(k) {
                for_each_entry(k, mesh::FULL_BLOCK, |i, j, a, b| c[(i, j)] += block[a][b]);
            }
        }
        c
    }

    /// The beam linearised about its centrifugal equilibrium at the constant rate `omega`
    /// (rad/s): `M`, `K`, the Coriolis `G` and the damping `C`. The rotation law the beam was
    /// built with plays no part.
    pub fn linearize(&self, omega: f64) -> Result<Linearization, Error> {
        let q = self.centrifugal_equilibrium(omega)?;
        Ok(self.linearize_at(omega, q))
    }

    /// [`linearize`](Self::linearize) about the equilibrium `q` already found.
    fn linearize_at(&self, omega: f64, q: Vec<f64>) -> Linearization {
        let n = self.dof();
        let (jq, jd) = self.force_jacobians(omega, &q, &vec![0.0; n]);
        let damping = self.damping_matrix();
        // K is a Hessian and G skew by construction; their parts of the other symmetry are
        // rounding (or finite-difference error), removed.
        let k = -(&jq + jq.transpose()) * 0.5;
        let g_total = -jd - &damping;
        let g = (&g_total - g_total.transpose()) * 0.5;
        Linearization {
            rate: omega,
            equilibrium: q,
            mass: self.mass_matrix(),
            stiffness: k,
            gyroscopic: g,
            damping,
        }
    }

    /// The modes about the centrifugal equilibrium at the constant rate `omega` (rad/s), sorted
    /// by frequency ([`modal::quadratic_modes`]).
    ///
    /// ```
    /// use beam_runtime::modal::{ModalOptions, ModeKind};
    /// use beam_runtime::numeric::{NumericBeam, NumericConfig};
    ///
    /// // The benchmark blade on 8 elements; the rotation law it was built with plays no part.
    /// let beam = NumericBeam::new(NumericConfig { elements: 8, ..Default::default() })?;
    /// let modes = beam.assembly().modes(6.0, ModalOptions::default())?;
    /// let first = &modes[0];
    /// assert_eq!(first.kind, ModeKind::Oscillating);
    /// assert!((first.frequency - 4.51).abs() < 0.05); // rad/s, stiffened from 3.80 at rest
    /// assert!(first.axial_fraction < 1e-6); // a bending mode, Coriolis coupling small
    /// # Ok::<(), beam_runtime::Error>(())
    /// ```
    pub fn modes(&self, omega: f64, options: ModalOptions) -> Result<Vec<Mode>, Error> {
        self.linearize(omega)?.modes(options)
    }

    /// The Campbell diagram of the first `count` modes over the increasing `rates` (rad/s),
    /// modes followed by their shapes ([`modal::track`]); each rate's equilibrium starts from
    /// the previous one.
    pub fn campbell(
        &self,
        rates: &[f64],
        count: usize,
        options: ModalOptions,
    ) -> Result<Campbell, Error> {
        let mass = self.mass_matrix();
        let mut last: Option<(f64, Vec<f64>)> = None;
        modal::track(rates, count, &mass, |rate| {
            let start = match &last {
                Some((_, q)) => q.clone(),
                None => vec![0.0; self.dof()],
            };
            let q = self.equilibrium_from(rate, &start)?;
            last = Some((rate, q.clone()));
            self.linearize_at(rate, q).modes(options)
        })
    }
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

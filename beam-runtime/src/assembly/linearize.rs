//! A beam on a prescribed rotation at a constant rate `w`: its steady centrifugal equilibrium
//! in the floating frame, its linearisation about it and the modes and Campbell diagram of
//! [`modal`](crate::modal), for any element kernel; and the linearisation about a static
//! equilibrium under loads (prescribed rotation, or a free hub at rest), whose modes say
//! whether the equilibrium is stable.
//!
//! At a constant rate the equations `M q'' = f(q, q', w)` have the steady solution `q*` with
//! `f(q*, 0, w) = 0`. A perturbation `x = q - q*` obeys, to first order,
//! `M x'' = (df/dq) x + (df/dq') x'`, so `K = -df/dq` (the tangent stiffness less the
//! centrifugal softening) and `G + C = -df/dq'` (Coriolis plus damping). The derivatives are the
//! kernel's analytic Jacobian blocks where it has them and central differences of the
//! assembled force otherwise. About a loaded equilibrium `f` includes the applied loads, so `K`
//! carries their prestress (through `q*`) and their own stiffness (a follower load's
//! `dF/dpsi`, circulatory and so non-symmetric; the tip body's lever under gravity).

use nalgebra::{DMatrix, DVector};

use super::attachments::Attachments;
use super::largest_magnitude;
use super::mesh::{self, for_each_entry, gather};
use super::prescribed::{assemble_force, dense};
use super::{Assembly, Block6, ElementKernel, FreeAssembly, HubKernel, StaticOptions};
use crate::band::BandMatrix;
use crate::error::Error;
use crate::modal::{self, Campbell, Linearization, ModalOptions, Mode};
use crate::params::BeamParams;

/// Newton iterations per attempt at the centrifugal equilibrium.
const NEWTON_ITERATIONS: usize = 40;

/// Halvings of the squared rate allowed when Newton's method from the start fails.
const CONTINUATION_DEPTH: u32 = 8;

/// What the linearisation needs of an assembled beam, prescribed or free hub: its kernel,
/// parameters, damping, attachments (tip body, point masses, the elements' tension blocks) and
/// mass. Gravity and the tip
/// and distributed loads are not part of it: the equilibrium is the steady one of the spinning
/// beam, which gravity, turning in the frame, does not have.
pub(super) struct Spinning<'a, K> {
    pub(super) kernel: &'a K,
    pub(super) params: &'a BeamParams,
    pub(super) damping: &'a [Block6],
    pub(super) attachments: &'a Attachments,
    pub(super) mass: &'a BandMatrix,
}

impl<K: ElementKernel> Spinning<'_, K> {
    fn dof(&self) -> usize {
        3 * self.kernel.elements()
    }

    /// The force `f(q, q', w)` of the motion at no angular acceleration: elements, damping and
    /// the attachments' inertial terms.
    fn force(&self, w: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        assemble_force(self.kernel, self.damping, (w, 0.0), (q, qd), out);
        self.attachments.add_inertial((w, 0.0), q, qd, out);
    }
}

impl<K: ElementKernel> Spinning<'_, K> {
    /// The equilibrium at `omega` from `(rate, q0)`: `q0` the equilibrium at `rate` (a nearby
    /// rate's in a sweep, or the undeformed beam at rate 0), where a continuation in the rate
    /// starts from.
    pub(super) fn equilibrium_from(
        &self,
        omega: f64,
        (rate, q0): (f64, &[f64]),
    ) -> Result<Vec<f64>, Error> {
        if !omega.is_finite() {
            return Err(Error::InvalidParameter {
                field: "omega",
                value: omega,
                reason: "must be finite",
            });
        }
        // `from`: a rate and a start for Newton's method there (the last rate solved).
        let mut from = (rate, q0.to_vec());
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
        self.force(omega, &zero, &zero, &mut f);
        let load = largest_magnitude(&f);
        let length = self.params.length;
        for _ in 0..NEWTON_ITERATIONS {
            self.force(omega, &q, &zero, &mut f);
            if !f.iter().all(|v| v.is_finite()) {
                return None;
            }
            if largest_magnitude(&f) <= 1e-13 * load {
                return Some(q);
            }
            let (jq, _) = self.force_jacobians(omega, &q, &zero);
            let dq = jq.lu().solve(&nalgebra::DVector::from_column_slice(&f))?;
            for (x, d) in q.iter_mut().zip(dq.iter()) {
                *x -= d;
            }
            if largest_magnitude(dq.as_slice()) <= 1e-14 * (largest_magnitude(&q) + 1e-12 * length)
            {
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
        for k in 0..self.kernel.elements() {
            let (bq, mut bd) = self.element_jacobians(k, w, (&gather(q, k), &gather(qd, k)), true);
            if let Some(c) = self.damping.get(k) {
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
        self.attachments
            .inertial_jacobian((w, 0.0), (q, qd), false, |i, j, v| jq[(i, j)] += v);
        self.attachments
            .inertial_jacobian((w, 0.0), (q, qd), true, |i, j, v| jd[(i, j)] += v);
        (jq, jd)
    }

    /// `df_e/de` and, with `rates`, `df_e/de'` (else zeros) of element `k` at rate `w`
    /// without damping: the kernel's analytic blocks if it has them; else its exact stiffness
    /// where it provides one with central differences of the inertial force (linear in `e` and
    /// `e'` at a given rate, so the differences are exact up to rounding), or central
    /// differences of the whole force.
    pub(super) fn element_jacobians(
        &self,
        k: usize,
        w: f64,
        (e, d): (&[f64; 6], &[f64; 6]),
        rates: bool,
    ) -> (Block6, Block6) {
        let kernel = self.kernel;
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
        // digits at any usable step. Steps are the element length for positions and one radian
        // for section rotations (a thousandth of them: the forces do not change under a
        // translation, so a displacement's size says nothing of their scale), and relative to
        // `(|w| + 1) l` for rates.
        let l = self.params.length / kernel.elements() as f64;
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
            let h = 1e-3 * unit(b);
            let dq = column(e, b, h, &|x, out| force(x, d, out));
            let dd = if rates {
                let h = 1e-3 * d[b].abs().max(unit(b) * (w.abs() + 1.0));
                column(d, b, h, &|x, out| force(e, x, out))
            } else {
                [0.0; 6]
            };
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
        for k in 0..self.kernel.elements() {
            if let Some(block) = self.damping.get(k) {
                for_each_entry(k, mesh::FULL_BLOCK, |i, j, a, b| c[(i, j)] += block[a][b]);
            }
        }
        c
    }

    /// The Campbell diagram of `modes(rate, q*)` over `rates`, each rate's equilibrium `q*`
    /// found from the previous one's; shapes tracked in the metric of the elastic mass at the
    /// undeformed state (one metric for the whole sweep).
    fn campbell(
        &self,
        rates: &[f64],
        count: usize,
        modes: impl Fn(f64, Vec<f64>) -> Result<Vec<Mode>, Error>,
    ) -> Result<Campbell, Error> {
        let mut start = (0.0, vec![0.0; self.dof()]);
        modal::track(rates, count, &dense(self.mass), |rate| {
            let q = self.equilibrium_from(rate, (start.0, &start.1))?;
            start = (rate, q.clone());
            modes(rate, q)
        })
    }

    /// The linearisation of a beam on a prescribed rotation about the equilibrium `q`.
    pub(super) fn linearize_at(&self, omega: f64, q: Vec<f64>) -> Linearization {
        let n = self.dof();
        let (jq, jd) = self.force_jacobians(omega, &q, &vec![0.0; n]);
        let damping = self.damping_matrix();
        // K is a Hessian and G skew by construction; their parts of the other symmetry are
        // rounding (or finite-difference error), removed.
        let k = -(&jq + jq.transpose()) * 0.5;
        let g_total = -jd - &damping;
        let g = (&g_total - g_total.transpose()) * 0.5;
        let mut mass = dense(self.mass);
        self.attachments
            .add_lever_mass(&q, |i, j, v| mass[(i, j)] += v);
        Linearization {
            rate: omega,
            equilibrium: q,
            mass,
            stiffness: k,
            gyroscopic: g,
            damping,
            hub_angle: false,
        }
    }
}

impl<K: ElementKernel> Assembly<K> {
    /// The beam linearised about its static equilibrium under the rate, loads and frame angle
    /// of `options` ([`static_equilibrium`](Self::static_equilibrium)): the prestress of the
    /// loads and their own stiffness are in `K`, so the modes say whether the equilibrium is
    /// stable and how the loads shift the frequencies. `K = -df/dq` at `q*` (the elements, the
    /// centrifugal and attachments' terms, a follower load's `dF/dpsi` and the tip body's
    /// lever under gravity), `G` and `C` as in [`linearize`](Self::linearize).
    ///
    /// - A dead compressive tip load lowers the first frequency to zero at Euler's load
    ///   `pi^2 E I / (4 L^2)`; past it the straight equilibrium has a
    ///   [`Divergent`](crate::modal::ModeKind::Divergent) mode.
    /// - A compressive [`Follower`](super::LoadFrame::Follower) load (Beck's column) makes
    ///   `K` non-symmetric: the first two frequencies approach each other and merge at
    ///   `20.051 E I / L^2`, past which a mode grows while it oscillates (flutter: its eigenvalue
    ///   has a positive real part, a negative [`damping_ratio`](crate::modal::Mode::damping_ratio)).
    ///
    /// The loads are held at their values at `options.time`. Gravity and a tip load fixed in
    /// the inertial plane turn in a spinning frame, which then has no steady state: with
    /// either, a nonzero `options.omega` is an error. Checked in `tests/loaded_modes.rs` against
    /// Euler's, Greenhill's and Beck's critical loads.
    pub fn linearize_equilibrium(&self, options: &StaticOptions) -> Result<Linearization, Error> {
        options.validate()?;
        if options.omega != 0.0 {
            if let Some(load) = self.attachments().turning_load() {
                return Err(Error::InvalidInput {
                    field: "omega",
                    reason: format!(
                        "{load} turns in a frame spinning at {} rad/s, which then has no steady \
                         state to linearise about: linearise at omega = 0, or without it",
                        options.omega
                    ),
                });
            }
        }
        let equilibrium = self.static_equilibrium(options)?;
        let mut lin = self.spinning().linearize_at(options.omega, equilibrium.q);
        // The loads' own stiffness, unsymmetrised: a follower load's is circulatory.
        self.attachments().applied_jacobian(
            options.time,
            options.theta,
            &lin.equilibrium,
            |i, j, v| lin.stiffness[(i, j)] -= v,
        );
        Ok(lin)
    }

    /// The modes about the static equilibrium under `options`
    /// ([`linearize_equilibrium`](Self::linearize_equilibrium)), in the
    /// [`mode order`](crate::modal::ModeKind#the-order-of-the-modes).
    pub fn equilibrium_modes(
        &self,
        options: &StaticOptions,
        modal: ModalOptions,
    ) -> Result<Vec<Mode>, Error> {
        self.linearize_equilibrium(options)?.modes(modal)
    }

    /// The steady centrifugal equilibrium `q*` at the constant rate `omega` (rad/s):
    /// `f(q*, 0, omega) = 0`, by Newton's method from the undeformed beam, with continuation in
    /// `omega^2` if that fails. An error if no equilibrium is found (a beam spun beyond the
    /// rate its model can carry).
    pub fn centrifugal_equilibrium(&self, omega: f64) -> Result<Vec<f64>, Error> {
        self.spinning()
            .equilibrium_from(omega, (0.0, &vec![0.0; self.dof()]))
    }

    /// The beam linearised about its centrifugal equilibrium at the constant rate `omega`
    /// (rad/s): `M`, `K`, the Coriolis `G` and the damping `C`. The rotation law the beam was
    /// built with plays no part, nor do the applied loads (gravity, tip and distributed
    /// loads): their prestress and load stiffness are not in `K` (the first mode of a beam
    /// hanging under its weight is stiffer, of one under an axial compression softer, than
    /// these modes say). [`linearize_equilibrium`](Self::linearize_equilibrium) keeps them.
    pub fn linearize(&self, omega: f64) -> Result<Linearization, Error> {
        let q = self.centrifugal_equilibrium(omega)?;
        Ok(self.spinning().linearize_at(omega, q))
    }

    /// The modes about the centrifugal equilibrium at the constant rate `omega` (rad/s), in
    /// the [`mode order`](crate::modal::ModeKind#the-order-of-the-modes)
    /// ([`modal::quadratic_modes`]).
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
        let spinning = self.spinning();
        spinning.campbell(rates, count, |rate, q| {
            spinning.linearize_at(rate, q).modes(options)
        })
    }
}

impl<K: HubKernel> FreeAssembly<K> {
    /// The steady centrifugal equilibrium `q*` of the beam spinning freely at the rate `omega`
    /// (rad/s), as [`Assembly::centrifugal_equilibrium`].
    pub fn centrifugal_equilibrium(&self, omega: f64) -> Result<Vec<f64>, Error> {
        self.spinning()
            .equilibrium_from(omega, (0.0, &vec![0.0; self.dof()]))
    }

    /// The free-hub beam spinning freely at the rate `omega` (rad/s), linearised about its
    /// centrifugal equilibrium, with the hub's motion eliminated at constant angular momentum
    /// (FORMULATION.md §5): its vibrations leave the angular momentum unchanged, so the hub's
    /// rate follows the beam's coordinates, `J_t dw = -(2 omega S^T x + R^T x')` with
    /// `J_t = J_hub + m_tt(q*)`. That gives
    ///
    /// ```text
    /// M_eff = M - R R^T / J_t
    /// G_eff = G_c + 2 omega (S R^T - R S^T) / J_t
    /// K_eff = K + 4 omega^2 S S^T / J_t
    /// ```
    ///
    /// with `M`, `G_c`, `K` those of the clamped beam on a prescribed rotation at the same rate
    /// and `R`, `S` the hub terms at `q*`. The hub's torque law plays no part (a freely
    /// spinning rotor); an infinitely heavy hub gives the prescribed rotation's linearisation.
    pub fn linearize(&self, omega: f64) -> Result<Linearization, Error> {
        let q = self.centrifugal_equilibrium(omega)?;
        Ok(self.linearize_at(omega, q))
    }

    /// [`linearize`](Self::linearize) about the equilibrium `q` already found.
    fn linearize_at(&self, omega: f64, q: Vec<f64>) -> Linearization {
        let n = self.dof();
        let kernel = self.kernel();
        let mut r = vec![0.0; n];
        let j_t = self.hub().hub_inertia + self.hub_coupling(&q, &mut r);
        // S(q), the centrifugal force at unit rate (the inertial force at rest): S0 + M q for
        // the beam, the tip body's exactly turned lever included.
        let mut s = vec![0.0; n];
        for k in 0..kernel.elements() {
            let mut se = [0.0; 6];
            kernel.inertial_force(k, &gather(&q, k), &[0.0; 6], 1.0, 0.0, &mut se);
            super::mesh::scatter(&mut s, k, &se);
        }
        self.spinning()
            .attachments
            .add_inertial((1.0, 0.0), &q, &vec![0.0; n], &mut s);
        let (r, s) = (DVector::from_vec(r), DVector::from_vec(s));
        let mut lin = self.spinning().linearize_at(omega, q);
        lin.mass -= &r * r.transpose() / j_t;
        lin.gyroscopic += (&s * r.transpose() - &r * s.transpose()) * (2.0 * omega / j_t);
        lin.stiffness += &s * s.transpose() * (4.0 * omega * omega / j_t);
        lin
    }

    /// The free hub and the beam at rest linearised about their static equilibrium under the
    /// loads of `options` ([`static_equilibrium`](Self::static_equilibrium), `options.omega`
    /// zero): an arm hanging under gravity, or held by a torque law that reads the angle. The
    /// coordinates are `[theta, q]` ([`Linearization::hub_angle`]): `M` with the hub row
    /// `[J_hub + m_tt(q*), R(q*)^T]`, `K = -d[hub equation, f]/d[theta, q]` (the torque law's
    /// and the loads' terms included, the elements' part symmetrised), and in `C` the
    /// structural damping and the torque law's rate terms (a controller's damping;
    /// `-dtau/dw` and `-dtau/dq'` in the hub row). The equilibrium's stability shows in the
    /// modes: hanging, the hub's mode is a pendulum's; inverted, it is
    /// [`Divergent`](crate::modal::ModeKind::Divergent).
    ///
    /// A hub spinning freely has no such equilibrium (its angle grows): see
    /// [`linearize`](Self::linearize); a nonzero `options.omega` is an error.
    pub fn linearize_equilibrium(&self, options: &StaticOptions) -> Result<Linearization, Error> {
        options.validate()?;
        if options.omega != 0.0 {
            return Err(Error::InvalidInput {
                field: "omega",
                reason: format!(
                    "a free hub is linearised about a loaded equilibrium at rest (omega = 0), \
                     held by its torque law and the loads; at {} rad/s it spins and its angle \
                     has no equilibrium: the freely spinning rotor is `linearize(omega)`",
                    options.omega
                ),
            });
        }
        let x = self.static_equilibrium(options)?.q;
        let (n, o) = (self.dof(), self.coordinates());
        let q = x[1..].to_vec();
        let elastic = self.spinning().linearize_at(0.0, q.clone());
        // K: the hub row and column of the tangent, the elastic block as for a prescribed
        // rotation (symmetrised elements' and attachments' part, the loads' own unsymmetrised).
        let mut stiffness = -self.static_tangent(options, 1.0, &x);
        let mut elastic_k = elastic.stiffness.clone();
        self.attachments()
            .applied_jacobian(options.time, x[0], &q, |i, j, v| elastic_k[(i, j)] -= v);
        stiffness.view_mut((1, 1), (n, n)).copy_from(&elastic_k);
        let mut r = vec![0.0; n];
        let mut mass = DMatrix::zeros(o, o);
        mass[(0, 0)] = self.hub().hub_inertia + self.hub_coupling(&q, &mut r);
        for (g, v) in r.iter().enumerate() {
            mass[(0, 1 + g)] = *v;
            mass[(1 + g, 0)] = *v;
        }
        mass.view_mut((1, 1), (n, n)).copy_from(&elastic.mass);
        // At rest the Coriolis and the hub's rate terms vanish: what depends on the rates is
        // the structural damping and the torque law (central differences, as in the dynamic
        // Jacobian).
        let mut damping = DMatrix::zeros(o, o);
        damping.view_mut((1, 1), (n, n)).copy_from(&elastic.damping);
        let mut y = Self::resting(&x, 0.0);
        self.torque_differences(options.time, &mut y, o..2 * o, |j, d| {
            damping[(0, j - o)] -= d
        });
        Ok(Linearization {
            rate: 0.0,
            equilibrium: x,
            mass,
            stiffness,
            gyroscopic: DMatrix::zeros(o, o),
            damping,
            hub_angle: true,
        })
    }

    /// The modes about the static equilibrium under `options`
    /// ([`linearize_equilibrium`](Self::linearize_equilibrium)), in the
    /// [`mode order`](crate::modal::ModeKind#the-order-of-the-modes).
    pub fn equilibrium_modes(
        &self,
        options: &StaticOptions,
        modal: ModalOptions,
    ) -> Result<Vec<Mode>, Error> {
        self.linearize_equilibrium(options)?.modes(modal)
    }

    /// The modes of the freely spinning beam at the rate `omega` (rad/s)
    /// ([`linearize`](Self::linearize)), in the
    /// [`mode order`](crate::modal::ModeKind#the-order-of-the-modes).
    pub fn modes(&self, omega: f64, options: ModalOptions) -> Result<Vec<Mode>, Error> {
        self.linearize(omega)?.modes(options)
    }

    /// The Campbell diagram of the freely spinning beam (see [`Assembly::campbell`]).
    pub fn campbell(
        &self,
        rates: &[f64],
        count: usize,
        options: ModalOptions,
    ) -> Result<Campbell, Error> {
        self.spinning().campbell(rates, count, |rate, q| {
            self.linearize_at(rate, q).modes(options)
        })
    }
}

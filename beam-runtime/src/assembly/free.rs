//! A beam on a freely rotating hub: the hub angle theta is a coordinate driven by a torque law,
//! and the mass matrix depends on the state (FORMULATION.md §4, paper Eqs. 4, 15-19).
//!
//! With `x = [theta, q]`, `w = theta'`, `R(q) = R0 + Gh q`, `S(q) = S0 + M q`,
//! `m_tt(q) = ∫rho |s|^2 dV` (plus the lumped points' and, with the linear tension, the
//! elements' `e^T C_e e`, FORMULATION.md §3; a tip body's lever adds terms of its exact turn
//! to `R`, `S` and `m_tt`, FORMULATION.md §4):
//!
//! ```text
//! [ J_hub + m_tt(q)   R(q)^T ] [ theta'' ]   [ tau(t, y) - 2 w S(q)^T q'          ]
//! [ R(q)              M      ] [ q''     ] = [ w^2 S(q) - 2 w Gh q' - dU/dq - C q' ]
//! ```
//!
//! and the first-order system is `diag(I, M_x(q)) [x, x']' = [x', F]`. The elastic rows are the
//! element forces at the current rate `w` with `alpha = 0`: the angular acceleration is an
//! unknown, on the left-hand side through `R(q)`.

use std::fmt;
use std::sync::Arc;

use nalgebra::DMatrix;

use super::attachments::{
    Attachments, DistributedLoad, Gravity, PointMass, Slot, TipBody, TipLoad,
};
use super::mesh::{self, gather};
use super::prescribed::{add_force_bands, assemble_mass, damping_blocks, dense, HALF_BANDWIDTH};
use super::{Assembly, Block6, Damping, HubKernel};
use crate::band::BandMatrix;
use crate::beam::BeamModel;
use crate::error::Error;
use crate::params::BeamParams;
use crate::rotation::Kinematics;
use crate::solvers::BorderedLu;
use crate::system::{MassKind, OdeSystem, SecondOrder};

/// A hub torque law `tau(t, y)` (N m), `y` the full state `[theta, q, w, q']`.
pub type TorqueLaw = Arc<dyn Fn(f64, &[f64]) -> f64 + Send + Sync>;

/// The rigid hub of a freely rotating beam.
#[derive(Clone)]
pub struct FreeHub {
    /// Moment of inertia of the hub about its axis (kg m^2), non-negative.
    pub hub_inertia: f64,
    /// Applied hub torque.
    pub torque: TorqueLaw,
    /// Initial hub angle (rad).
    pub theta0: f64,
    /// Initial hub rate (rad/s).
    pub omega0: f64,
}

impl fmt::Debug for FreeHub {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FreeHub")
            .field("hub_inertia", &self.hub_inertia)
            .field("theta0", &self.theta0)
            .field("omega0", &self.omega0)
            .finish_non_exhaustive()
    }
}

impl FreeHub {
    /// A hub of inertia `hub_inertia` driven by `torque`, starting at rest at theta = 0.
    pub fn new(
        hub_inertia: f64,
        torque: impl Fn(f64, &[f64]) -> f64 + Send + Sync + 'static,
    ) -> Self {
        FreeHub {
            hub_inertia,
            torque: Arc::new(torque),
            theta0: 0.0,
            omega0: 0.0,
        }
    }

    /// Checks the inertia (finite, non-negative) and the initial angle and rate (finite).
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.hub_inertia.is_finite() && self.hub_inertia >= 0.0) {
            return Err(Error::InvalidParameter {
                field: "hub_inertia",
                value: self.hub_inertia,
                reason: "must be finite and non-negative",
            });
        }
        for (field, value) in [("theta0", self.theta0), ("omega0", self.omega0)] {
            if !value.is_finite() {
                return Err(Error::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite",
                });
            }
        }
        Ok(())
    }
}

/// A beam on a freely rotating hub, assembled from the element kernel `K`. State
/// `[theta, q, w, q']`.
#[derive(Clone, Debug)]
pub struct FreeAssembly<K> {
    kernel: K,
    params: BeamParams,
    hub: FreeHub,
    damping: Damping,
    damping_blocks: Vec<Block6>,
    /// The tip body, gravity and tip load.
    attachments: Attachments,
    /// The constant elastic block `M` of the mass matrix.
    mass: BandMatrix,
    jacobian_pattern: Vec<(usize, usize)>,
    mass_pattern: Vec<(usize, usize)>,
    /// A copy of the state for the torque row's differences (no allocation per Jacobian).
    scratch: Vec<f64>,
}

/// What a free hub's state holds, for the errors of its outputs.
const STATE: &str = "the state [theta, q, w, q'] of this assembly";

impl<K: HubKernel> FreeAssembly<K> {
    /// Assembles the free-hub beam of `kernel` with parameters `params` on `hub`. An error for
    /// invalid parameters and for a kernel of no elements or more than 4096.
    pub fn new(
        kernel: K,
        params: BeamParams,
        hub: FreeHub,
        damping: Damping,
    ) -> Result<Self, Error> {
        params.validate()?;
        super::check_kernel(&kernel, &params)?;
        hub.validate()?;
        damping.validate()?;
        let attachments = Attachments::new(&params, &kernel);
        let damping_blocks = damping_blocks(&kernel, &attachments, damping)?;
        let mut assembly = FreeAssembly {
            mass: assemble_mass(&kernel, &attachments),
            mass_pattern: mesh::free_mass_pattern(kernel.elements()),
            jacobian_pattern: Vec::new(),
            scratch: Vec::new(),
            attachments,
            kernel,
            params,
            hub,
            damping,
            damping_blocks,
        };
        assembly.lay_out_jacobian();
        Ok(assembly)
    }

    /// The Jacobian pattern of the kernel's blocks, damping, the lumped masses' element blocks,
    /// a follower tip load's block, gravity's and an inertial tip load's hub-angle column.
    fn lay_out_jacobian(&mut self) {
        let (lq, lqd) = self.kernel.local_patterns();
        let damped = !self.damping_blocks.is_empty();
        let (n, o) = (self.dof(), self.coordinates());
        let mut pattern = mesh::free_jacobian_pattern(self.kernel.elements(), lq, lqd, damped);
        let (follower, inertial) = self.attachments.applied_pattern();
        for k in self.attachments.full_block_elements().chain(follower) {
            pattern = mesh::with_element_block(pattern, k, (o + 1, 1, o + 1));
        }
        if self.attachments.gravity().is_some() {
            pattern = mesh::with_column(pattern, o + 1..o + 1 + n, 0);
        }
        if inertial {
            pattern = mesh::with_column(pattern, o + 1 + n - 3..o + 1 + n, 0);
        }
        self.jacobian_pattern = pattern;
    }

    super::attachments::attachment_api!();

    /// The tip body, gravity and tip load.
    pub(super) fn attachments(&self) -> &Attachments {
        &self.attachments
    }

    /// Clamps `tip` to the tip node (validated; [`TipBody::default`] removes it). Reassembles
    /// the mass and the Jacobian pattern: set it before an integration, not during one.
    pub fn set_tip_body(&mut self, tip: TipBody) -> Result<(), Error> {
        self.attachments.set_tip_body(tip)?;
        self.relayout();
        Ok(())
    }

    /// The mass, its damping and the Jacobian pattern assembled again after a change of the
    /// lumped masses.
    fn relayout(&mut self) {
        self.mass = assemble_mass(&self.kernel, &self.attachments);
        self.damping_blocks = damping_blocks(&self.kernel, &self.attachments, self.damping)
            .expect("the damping was accepted for this kernel");
        self.lay_out_jacobian();
    }

    /// Places `masses` on the beam's axis, replacing those set before (see
    /// [`Assembly::set_point_masses`]): they join the hub row of the mass too. Set them before
    /// an integration, not during one.
    pub fn set_point_masses(&mut self, masses: Vec<PointMass>) -> Result<(), Error> {
        self.attachments.set_point_masses(masses, &self.params)?;
        self.relayout();
        Ok(())
    }

    /// Sets gravity, fixed in the inertial frame (validated; zero removes it): a load on the
    /// beam that turns with `-theta` and a moment about the hub. Lays out the Jacobian pattern
    /// again (its hub-angle column): set it before an integration, not during one.
    pub fn set_gravity(&mut self, gravity: Gravity) -> Result<(), Error> {
        self.attachments.set_gravity(gravity)?;
        self.lay_out_jacobian();
        Ok(())
    }

    /// The element kernel.
    pub fn kernel(&self) -> &K {
        &self.kernel
    }

    /// Number of elastic coordinates `n = 3 n_e`.
    pub fn dof(&self) -> usize {
        3 * self.kernel.elements()
    }

    /// Number of coordinates `x = [theta, q]`, `n + 1`.
    pub fn coordinates(&self) -> usize {
        self.dof() + 1
    }

    /// The hub.
    pub fn hub(&self) -> &FreeHub {
        &self.hub
    }

    /// Replaces the hub (validated).
    pub fn set_hub(&mut self, hub: FreeHub) -> Result<(), Error> {
        hub.validate()?;
        self.hub = hub;
        Ok(())
    }

    /// The view of this beam that its linearisation works on.
    pub(super) fn spinning(&self) -> super::linearize::Spinning<'_, K> {
        super::linearize::Spinning {
            kernel: &self.kernel,
            params: &self.params,
            damping: &self.damping_blocks,
            attachments: &self.attachments,
            mass: &self.mass,
        }
    }

    /// The damping matrix `C_e` of element `k`, if the beam is damped.
    pub(super) fn damping_block(&self, k: usize) -> Option<&Block6> {
        self.damping_blocks.get(k)
    }

    /// The hub's angular acceleration and the elastic accelerations `(alpha, q'')` of the state
    /// `y = [theta, q, w, q']` at time `t`: the coupled mass system
    /// `[[J_hub + m_tt, R^T], [R, M]] [alpha, q''] = [tau + g, f]`, solved as the band `M` (the
    /// tip body's lever turned with the tip) bordered by the hub's row and column, in time
    /// proportional to the mesh.
    pub fn accelerations(&self, t: f64, y: &[f64]) -> Result<(f64, Vec<f64>), Error> {
        super::check_length("y", y, 2 * self.coordinates(), STATE)?;
        let (n, o) = (self.dof(), self.coordinates());
        let (q, w, qd) = (&y[1..o], y[o], &y[o + 1..]);
        let mut f = vec![0.0; n];
        let g = self.elastic_force(t, (y[0], w), q, qd, &mut f);
        let mut r = vec![0.0; n];
        let m_tt = self.hub_coupling(q, &mut r);
        // A state that is not finite gives a mass (and forces) that are not: said as such,
        // not as a singular mass.
        let finite = m_tt.is_finite() && g.is_finite() && r.iter().chain(&f).all(|v| v.is_finite());
        if !finite {
            return Err(super::loads::not_finite("accelerations", t));
        }
        let mq = self.lever_mass(q);
        let (kl, ku) = mq.widths();
        let mut lu = BorderedLu::new(o, kl, ku);
        for (i, &ri) in r.iter().enumerate() {
            for j in mq.row_columns(i) {
                lu.set(i + 1, j + 1, mq.get(i, j));
            }
            lu.set(0, i + 1, ri);
            lu.set(i + 1, 0, ri);
        }
        lu.set(0, 0, self.hub.hub_inertia + m_tt);
        if !lu.factor() {
            return Err(Error::Singular {
                what: "mass matrix",
                t,
                stats: Default::default(),
            });
        }
        let mut a = Vec::with_capacity(o);
        a.push(self.torque(t, y) + g);
        a.extend_from_slice(&f);
        lu.solve(&mut a);
        if a.iter().any(|v| !v.is_finite()) {
            return Err(super::loads::not_finite("accelerations", t));
        }
        let alpha = a.remove(0);
        Ok((alpha, a))
    }

    /// The loads through every node at time `t` in the state `y` (see
    /// [`Assembly::section_loads`]): the frame's rate and angular acceleration are the hub's.
    pub fn section_loads(&self, t: f64, y: &[f64]) -> Result<Vec<super::SectionLoads>, Error> {
        self.loads_through(t, y, 0..=self.kernel.elements())
    }

    /// The root loads at time `t` in the state `y` (node 0 of
    /// [`section_loads`](Self::section_loads)).
    pub fn root_loads(&self, t: f64, y: &[f64]) -> Result<super::RootLoads, Error> {
        Ok(self.loads_through(t, y, 0..=0)?[0].at(t))
    }

    /// The loads through the nodes `nodes` at time `t` in the state `y`.
    fn loads_through(
        &self,
        t: f64,
        y: &[f64],
        nodes: std::ops::RangeInclusive<usize>,
    ) -> Result<Vec<super::SectionLoads>, Error> {
        let o = self.coordinates();
        let (alpha, qdd) = self.accelerations(t, y)?;
        let (kernel, w) = (&self.kernel, y[o]);
        // The element forces at alpha = 0, as in the equations of motion, plus the Euler
        // forces -alpha R_e(e) of the hub's coupling row: a kernel derived for a free hub has
        // no alpha terms of its own.
        let force = |k: usize, e: &[f64; 6], d: &[f64; 6], out: &mut [f64; 6]| {
            kernel.force(k, e, d, w, 0.0, out);
            let mut r = [0.0; 6];
            kernel.hub_mass(k, e, &mut r);
            for (f, r) in out.iter_mut().zip(r) {
                *f -= alpha * r;
            }
        };
        super::loads::finite(
            t,
            super::loads::sections(
                (kernel, &self.attachments, t, y[0]),
                force,
                |k| {
                    super::loads::tip_free_damping(
                        self.damping_block(k),
                        self.damping,
                        &self.attachments,
                        k,
                    )
                },
                &self.params,
                ((y[o], alpha), (&y[1..o], &y[o + 1..], &qdd)),
                nodes,
            ),
        )
    }

    /// Replaces the hub's torque law, keeping its inertia and initial angle and rate: a run-time
    /// input such as a controller's output, changed between the steps of a
    /// [`Stepper`](crate::solvers::Stepper) through its `system_mut`.
    pub fn set_torque(&mut self, torque: impl Fn(f64, &[f64]) -> f64 + Send + Sync + 'static) {
        self.hub.torque = Arc::new(torque);
    }

    super::prescribed::damping_api!();

    /// The constant elastic block `M` of the mass matrix (`n x n`), dense: `O(n^2)` memory, for
    /// analysis of small systems (see [`mass_band`](Self::mass_band)).
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        dense(&self.mass)
    }

    /// The elastic block `M(q)` of the mass matrix at the coordinates `q`, dense: the constant
    /// [`mass_matrix`](Self::mass_matrix), which holds a tip body's lever at the undeformed
    /// tip, with the lever turned by the tip rotation of `q` (the same matrix without a lever).
    ///
    /// # Panics
    ///
    /// If `q` is not of the elastic coordinates' size [`dof`](Self::dof).
    pub fn mass_matrix_at(&self, q: &[f64]) -> DMatrix<f64> {
        super::assert_length("q", q, self.dof(), super::COORDINATES);
        let mut m = self.mass_matrix();
        self.attachments.add_lever_mass(q, |i, j, v| m[(i, j)] += v);
        m
    }

    /// The elastic block `M(q)` of the mass matrix in band form: the constant `M` with a tip
    /// body's lever turned with the tip.
    fn lever_mass(&self, q: &[f64]) -> BandMatrix {
        let mut mq = self.mass.clone();
        self.attachments
            .add_lever_mass(q, |i, j, v| mq.add(i, j, v));
        mq
    }

    /// The constant elastic block `M` of the mass matrix in band form (a tip body's lever at
    /// the undeformed tip, see [`mass_matrix_at`](Self::mass_matrix_at)).
    pub fn mass_band(&self) -> &BandMatrix {
        &self.mass
    }

    /// The hub torque `tau(t, y)` of the hub's law.
    #[inline]
    pub fn torque(&self, t: f64, y: &[f64]) -> f64 {
        (self.hub.torque)(t, y)
    }

    /// The hub's share `m_tt(q)` of the mass (returned): the polar moment of inertia
    /// `∫rho |s|^2 dV` of the deformed beam about the hub axis with the attachments' share (see
    /// [`Assembly::polar_inertia`]), writing `R(q)` (`R0 + Gh q` for the beam and point
    /// masses) into `r` (length `n`).
    ///
    /// # Panics
    ///
    /// If `q` or `r` is not of the elastic coordinates' size [`dof`](Self::dof).
    pub fn hub_coupling(&self, q: &[f64], r: &mut [f64]) -> f64 {
        super::assert_length("q", q, self.dof(), super::COORDINATES);
        super::assert_length("r", r, self.dof(), super::COORDINATES);
        r.fill(0.0);
        self.hub_row(q, 0.0, |g, x| r[g] += x)
    }

    /// `start + m_tt(q)` (returned) and the entries of `R(q)`, handed to `add(g, value)`
    /// element by element (`g` the elastic coordinate).
    fn hub_row(&self, q: &[f64], start: f64, add: impl FnMut(usize, f64)) -> f64 {
        super::hub_row((&self.kernel, &self.attachments), q, start, add)
    }

    /// Angular momentum about the hub axis, `(J_hub + m_tt(q)) w + R(q)^T q'`, of a state
    /// `[theta, q, w, q']` (conserved without torque, damping, gravity, tip or distributed load).
    ///
    /// # Panics
    ///
    /// If `y` is not such a state (twice [`coordinates`](Self::coordinates)), as the other
    /// energy outputs below.
    pub fn angular_momentum(&self, y: &[f64]) -> f64 {
        super::assert_length("y", y, 2 * self.coordinates(), STATE);
        let o = self.coordinates();
        let (q, w, qd) = (&y[1..o], y[o], &y[o + 1..]);
        let mut rq = 0.0;
        let m = self.hub_row(q, self.hub.hub_inertia, |g, x| rq += x * qd[g]);
        m * w + rq
    }

    /// The kinetic energy of hub, beam and tip body in the state `y = [theta, q, w, q']`:
    /// `1/2 (J_hub + m_tt(q)) w^2 + w R(q)^T q' + 1/2 q'^T M q'`.
    pub fn kinetic_energy(&self, y: &[f64]) -> f64 {
        super::assert_length("y", y, 2 * self.coordinates(), STATE);
        let o = self.coordinates();
        let (q, w, qd) = (&y[1..o], y[o], &y[o + 1..]);
        let mut rq = 0.0;
        let m = self.hub_row(q, self.hub.hub_inertia, |g, x| rq += x * qd[g]);
        let mut relative = 0.0;
        for i in 0..qd.len() {
            for j in self.mass.row_columns(i) {
                relative += qd[i] * self.mass.get(i, j) * qd[j];
            }
        }
        self.attachments
            .add_lever_mass(q, |i, j, v| relative += qd[i] * v * qd[j]);
        0.5 * m * w * w + w * rq + 0.5 * relative
    }

    /// The strain energy `U(q)`, if the kernel provides it.
    pub fn strain_energy(&self, q: &[f64]) -> Option<f64> {
        super::assert_length("q", q, self.dof(), super::COORDINATES);
        (0..self.kernel.elements())
            .map(|k| self.kernel.strain_energy(k, &gather(q, k)))
            .sum()
    }

    /// Gravity's potential `V(theta, q)` of beam and tip body in the state `y` (0 without).
    pub fn gravity_potential(&self, y: &[f64]) -> f64 {
        super::assert_length("y", y, 2 * self.coordinates(), STATE);
        self.attachments.potential(y[0], &y[1..self.coordinates()])
    }

    /// Kinetic plus strain energy plus gravity's potential of the state `y`, conserved without
    /// torque, damping, tip or distributed load (`None` when the kernel has no strain energy).
    pub fn energy(&self, y: &[f64]) -> Option<f64> {
        super::assert_length("y", y, 2 * self.coordinates(), STATE);
        let q = &y[1..self.coordinates()];
        Some(self.kinetic_energy(y) + self.strain_energy(q)? + self.gravity_potential(y))
    }

    /// `d tau / dy_j` of the torque law by central differences, handed to `add(j, value)` for
    /// every `j` where it is not zero (none for an open-loop law).
    fn torque_row(&mut self, t: f64, y: &[f64], add: impl FnMut(usize, f64)) {
        let mut yp = std::mem::take(&mut self.scratch);
        yp.clear();
        yp.extend_from_slice(y);
        self.torque_differences(t, &mut yp, 0..y.len(), add);
        self.scratch = yp;
    }

    /// `d tau / dy_j` of the torque law at the state `y` by central differences (steps
    /// `6e-6 max(|y_j|, 1)`) for the `j` in `columns`, handed to `add(j, value)` where it is not
    /// zero; `y` is as given on return. The dynamic Jacobian, the static tangent and the
    /// linearisation at rest share it.
    pub(super) fn torque_differences(
        &self,
        t: f64,
        y: &mut [f64],
        columns: std::ops::Range<usize>,
        mut add: impl FnMut(usize, f64),
    ) {
        for j in columns {
            let yj = y[j];
            let h = 6.0e-6 * yj.abs().max(1.0);
            let (up, dn) = (yj + h, yj - h);
            y[j] = up;
            let tp = self.torque(t, y);
            y[j] = dn;
            let tm = self.torque(t, y);
            y[j] = yj;
            if tp != tm {
                add(j, (tp - tm) / (up - dn));
            }
        }
    }

    /// The elastic rows' force at time `t`, hub angle `theta` and rate `w` (alpha on the
    /// left-hand side) into `out`; returns the hub equation's right-hand side without the
    /// torque law.
    fn elastic_force(
        &self,
        t: f64,
        (theta, w): (f64, f64),
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
    ) -> f64 {
        super::prescribed::assemble_force(
            &self.kernel,
            &self.damping_blocks,
            (w, 0.0),
            (q, qd),
            out,
        );
        self.attachments.add_inertial((w, 0.0), q, qd, out);
        self.attachments.add_applied(t, theta, q, out);
        super::hub_force((&self.kernel, &self.attachments), (t, theta, w), q, qd)
    }

    /// Inverse dynamics: the hub torque that gives the hub the rate `kin.omega` and angular
    /// acceleration `kin.alpha` when the beam is in the state `(q, q')`. Solves the elastic
    /// equations `M q'' = f(w, q, q') - alpha R(q)` for `q''`, then the hub equation for the
    /// torque. A tip load's time law is taken at `t = 0` (see
    /// [`torque_for_at`](Self::torque_for_at)).
    pub fn torque_for(&self, kin: Kinematics, q: &[f64], qd: &[f64]) -> Result<f64, Error> {
        self.torque_for_at(0.0, kin, q, qd)
    }

    /// [`torque_for`](Self::torque_for) at time `t` (for a tip load's time law).
    pub fn torque_for_at(
        &self,
        t: f64,
        kin: Kinematics,
        q: &[f64],
        qd: &[f64],
    ) -> Result<f64, Error> {
        let n = self.dof();
        super::check_length("q", q, n, super::COORDINATES)?;
        super::check_length("qd", qd, n, super::COORDINATES)?;
        let inputs = [t, kin.theta, kin.omega, kin.alpha];
        if !inputs.iter().chain(q).chain(qd).all(|v| v.is_finite()) {
            return Err(Error::InvalidInput {
                field: "torque_for",
                reason: format!(
                    "the time, the kinematics and the state must be finite, got t = {t}, {kin:?} \
                     and a state with {} entries that are not finite",
                    q.iter().chain(qd).filter(|v| !v.is_finite()).count()
                ),
            });
        }
        let mut f = vec![0.0; n];
        let mut r = vec![0.0; n];
        let g = self.elastic_force(t, (kin.theta, kin.omega), q, qd, &mut f);
        let m_tt = self.hub_coupling(q, &mut r);
        // `M(q) q'' = f - alpha R` in the band of `M`, in time proportional to the mesh.
        let Some(lu) = super::prescribed::factor_mass(&self.mass, &self.attachments, Some(q))
        else {
            return Err(Error::Singular {
                what: "mass matrix",
                t,
                stats: Default::default(),
            });
        };
        let mut qdd: Vec<f64> = f.iter().zip(&r).map(|(f, r)| f - r * kin.alpha).collect();
        lu.solve(&mut qdd);
        let rq: f64 = r.iter().zip(&qdd).map(|(a, b)| a * b).sum();
        let torque = (self.hub.hub_inertia + m_tt) * kin.alpha + rq - g;
        if !torque.is_finite() {
            return Err(super::loads::not_finite("hub torque", t));
        }
        Ok(torque)
    }
}

impl<K: HubKernel> OdeSystem for FreeAssembly<K> {
    fn size(&self) -> usize {
        2 * self.coordinates()
    }

    fn mass_kind(&self) -> MassKind {
        MassKind::StateDependent
    }

    /// `diag(I, [[J_hub + m_tt(q), R(q)^T], [R(q), M]])` over the mass pattern (the matrix is
    /// zero elsewhere): `M` copied, the hub row and column from the kernels at `q`.
    fn mass(&mut self, _t: f64, y: &[f64], m: &mut DMatrix<f64>) {
        let o = self.coordinates();
        let q = &y[1..o];
        for &(i, j) in &self.mass_pattern {
            m[(i, j)] = if i < o {
                1.0
            } else if i == o || j == o {
                0.0
            } else {
                self.mass.get(i - o - 1, j - o - 1)
            };
        }
        let m_tt = self.hub_row(q, self.hub.hub_inertia, |g, x| {
            m[(o, o + 1 + g)] += x;
            m[(o + 1 + g, o)] += x;
        });
        m[(o, o)] = m_tt;
        self.attachments
            .add_lever_mass(q, |i, j, v| m[(o + 1 + i, o + 1 + j)] += v);
    }

    /// `[x', tau(t, y) + sum_e g_e, sum_e f_e(e, e', w, 0) - C q']`.
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        let o = self.coordinates();
        let (q, w, qd) = (&y[1..o], y[o], &y[o + 1..]);
        f[..o].copy_from_slice(&y[o..]);
        let tau = self.torque(t, y);
        let (head, elastic) = f.split_at_mut(o + 1);
        let g = self.elastic_force(t, (y[0], w), q, qd, elastic);
        head[o] = tau + g;
    }

    fn has_jacobian(&self) -> bool {
        self.kernel.has_jacobian()
    }

    /// `dF/dy`, analytic except for the torque law, whose derivative is taken by central
    /// differences (exactly zero for a law that does not read the state). The mass matrix's
    /// own state dependence is not part of it: the integrators' Newton matrix `M(y) - h g dF/dy`
    /// freezes `M(y)` over a step (leaving out `d(M(y) v)/dy`, as ode15s does for weak state
    /// dependence); the step's residual uses the exact `M(y)`.
    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut DMatrix<f64>) {
        let o = self.coordinates();
        let (q, w, qd) = (&y[1..o], y[o], &y[o + 1..]);
        for &(i, j) in &self.jacobian_pattern {
            jac[(i, j)] = 0.0;
        }
        for i in 0..o {
            jac[(i, o + i)] = 1.0;
        }
        Assembly::<K>::add_force_jacobian(
            &self.kernel,
            (&self.damping_blocks, &self.attachments),
            (w, 0.0),
            (q, qd),
            (o + 1, 1, o + 1),
            jac,
        );
        for k in 0..self.kernel.elements() {
            let (e, d) = (gather(q, k), gather(qd, k));
            let (mut fw, mut ge, mut gd) = ([0.0; 6], [0.0; 6], [0.0; 6]);
            jac[(o, o)] += self
                .kernel
                .hub_jacobian(k, &e, &d, w, &mut fw, &mut ge, &mut gd);
            for a in 0..6 {
                if let Some(g) = mesh::global(k, a) {
                    jac[(o + 1 + g, o)] += fw[a];
                    jac[(o, 1 + g)] += ge[a];
                    jac[(o, o + 1 + g)] += gd[a];
                }
            }
        }
        let index = |s: Slot| match s {
            Slot::Hub => (o, 0),
            Slot::HubRate => (o, o),
            Slot::Elastic(g) => (o + 1 + g, 1 + g),
            Slot::ElasticRate(g) => (o + 1 + g, o + 1 + g),
        };
        self.attachments
            .add_hub_jacobian(t, (y[0], w), (q, qd), |r, c, v| {
                jac[(index(r).0, index(c).1)] += v
            });
        self.torque_row(t, y, |j, d| jac[(o, j)] += d);
    }

    fn second_order(&self) -> Option<SecondOrder> {
        Some(SecondOrder {
            coordinates: self.coordinates(),
        })
    }

    fn jacobian_pattern(&self) -> Option<&[(usize, usize)]> {
        Some(&self.jacobian_pattern)
    }

    fn mass_pattern(&self) -> Option<&[(usize, usize)]> {
        Some(&self.mass_pattern)
    }

    fn band_widths(&self) -> Option<(usize, usize)> {
        self.kernel
            .has_jacobian()
            .then_some((HALF_BANDWIDTH, HALF_BANDWIDTH))
    }

    /// The hub angle couples to every coordinate.
    fn band_border(&self) -> usize {
        1
    }

    /// As for a prescribed rotation, after the hub angle and rate (taken as they are).
    fn rounding_scale(&self, y: &[f64], scale: &mut [f64]) -> bool {
        let o = self.coordinates();
        let l = self.params.length / self.kernel.elements() as f64;
        scale[0] = y[0].abs();
        mesh::relative_scale(&y[1..o], l, &mut scale[1..o]);
        for (s, v) in scale[o..].iter_mut().zip(&y[o..]) {
            *s = v.abs();
        }
        true
    }

    /// The blocks of [`jacobian`](OdeSystem::jacobian) over the coordinates `x = [theta, q]`:
    /// the elastic element blocks after the hub angle, the hub row and the hub rate column.
    fn jacobian_bands(&mut self, t: f64, y: &[f64], jq: &mut BandMatrix, jv: &mut BandMatrix) {
        let o = self.coordinates();
        let (q, w, qd) = (&y[1..o], y[o], &y[o + 1..]);
        add_force_bands(
            &self.kernel,
            (&self.damping_blocks, &self.attachments),
            (w, 0.0),
            (q, qd),
            1,
            jq,
            jv,
        );
        for k in 0..self.kernel.elements() {
            let (e, d) = (gather(q, k), gather(qd, k));
            let (mut fw, mut ge, mut gd) = ([0.0; 6], [0.0; 6], [0.0; 6]);
            let gw = self
                .kernel
                .hub_jacobian(k, &e, &d, w, &mut fw, &mut ge, &mut gd);
            jv.add(0, 0, gw);
            for a in 0..6 {
                if let Some(g) = mesh::global(k, a) {
                    jv.add(1 + g, 0, fw[a]);
                    jq.add(0, 1 + g, ge[a]);
                    jv.add(0, 1 + g, gd[a]);
                }
            }
        }
        // Rows and columns over x = [theta, q]; rate columns go to `jv`.
        self.attachments
            .add_hub_jacobian(t, (y[0], w), (q, qd), |r, c, v| {
                let row = match r {
                    Slot::Elastic(g) => 1 + g,
                    _ => 0,
                };
                match c {
                    Slot::Hub => jq.add(row, 0, v),
                    Slot::Elastic(g) => jq.add(row, 1 + g, v),
                    Slot::HubRate => jv.add(row, 0, v),
                    Slot::ElasticRate(g) => jv.add(row, 1 + g, v),
                }
            });
        self.torque_row(t, y, |j, d| {
            if j < o {
                jq.add(0, j, d)
            } else {
                jv.add(0, j - o, d)
            }
        });
    }

    /// `[[J_hub + m_tt(q), R(q)^T], [R(q), M]]` over the coordinates `x = [theta, q]`.
    fn mass_band(&mut self, _t: f64, y: &[f64], m: &mut BandMatrix) {
        let o = self.coordinates();
        let q = &y[1..o];
        let n = self.dof();
        for j in 0..n {
            let (lo, col) = self.mass.column(j);
            for (r, v) in col.iter().enumerate() {
                m.set(1 + lo + r, 1 + j, *v);
            }
        }
        let m_tt = self.hub_row(q, self.hub.hub_inertia, |g, x| {
            m.add(0, 1 + g, x);
            m.add(1 + g, 0, x);
        });
        m.set(0, 0, m_tt);
        self.attachments
            .add_lever_mass(q, |i, j, v| m.add(1 + i, 1 + j, v));
    }
}

impl<K: HubKernel> BeamModel for FreeAssembly<K> {
    fn elements(&self) -> usize {
        self.kernel.elements()
    }

    fn params(&self) -> &BeamParams {
        &self.params
    }

    fn elastic_offset(&self) -> usize {
        1
    }

    fn root_loads(&self, t: f64, y: &[f64]) -> Option<Result<super::RootLoads, Error>> {
        Some(FreeAssembly::root_loads(self, t, y))
    }

    fn initial_state(&self) -> Vec<f64> {
        let mut y = vec![0.0; self.size()];
        y[0] = self.hub.theta0;
        y[self.coordinates()] = self.hub.omega0;
        y
    }
}

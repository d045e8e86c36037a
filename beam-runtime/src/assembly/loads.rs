//! The loads at the clamped root of a beam on a prescribed rotation, the generalized forces the
//! hub applies to the beam through the clamp, from the finite-element equations themselves; and
//! the drive torque and the kinetic energy of the motion.
//!
//! The clamp removes node 0's coordinates `(u_0, v_0, psi_0)` from the system; their equations,
//! the node-a rows of element 0, are what the clamp's reaction must satisfy:
//!
//! ```text
//! R = M_e0[a, :] e0'' - f_e0[a](e0, e0', w, alpha) - P_e0[a](theta) + C_e0[a, :] e0'
//! ```
//!
//! with the accelerations `q''` of the run's state (`M q'' = f`) and `P_e0[a]` gravity's
//! consistent load on the clamped node (zero without gravity). `R = (R_u, R_v, R_psi)` are the
//! axial force, the shear force and the bending moment that the hub exerts on the beam at the
//! root, in floating-frame components (`R_psi` conjugate to the section rotation, counter-
//! clockwise positive); the beam loads the hub with `-R`. They satisfy the beam's overall balance
//! exactly, whatever the mesh: a small static tip load `P` is met by `R_v = -P` and
//! `R_psi = -P L`, the beam's own weight `rho A g L` by `R_v = rho A g L` and
//! `R_psi = rho A g L^2 / 2`. Those moments are the balance on the undeformed lever, which is
//! what models 1-3 in the floating frame give under a transverse tip load at any size (it
//! leaves them no axial force); a strain measure that (nearly)
//! ignores rigid rotations (the chord frames, model 4) takes the deformed lever, `L + u_tip`
//! with `u_tip` the tip's axial displacement, which at large deflection is shorter.
//!
//! The same reading of element `k`'s node-a equations gives the loads through node `k`
//! ([`SectionLoads`]): what the inboard part of the beam applies to the outboard part, in
//! equilibrium with the outboard part's inertia and applied loads, so under the static tip
//! load `R_v = -P` and `R_psi = -P (r_hub + L - x_k)` at every node, `x_k` the node's distance
//! from the hub axis ([`SectionLoads::x`]).

use super::attachments::{Attachments, Lumped};
use super::mesh::gather;
use super::{Assembly, Block6, Damping, ElementKernel, HubKernel, StaticOptions};
use crate::beam::{BeamModel, Run};
use crate::error::{Error, Time};
use crate::params::BeamParams;
use crate::rotation::Kinematics;

/// The generalized forces the hub applies to the beam through the clamp, floating frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RootLoads {
    /// Time (s).
    pub t: f64,
    /// Axial force `R_u` along the frame's x axis (N).
    pub axial: f64,
    /// Shear force `R_v` along the frame's y axis (N).
    pub shear: f64,
    /// Bending moment `R_psi` (N m), counter-clockwise positive.
    pub moment: f64,
}

/// The generalized forces transmitted through one node of the beam, floating frame: those the
/// inboard part applies to the outboard part (the signs of [`RootLoads`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionLoads {
    /// The node's undeformed station `x` (m from the hub axis).
    pub x: f64,
    /// Axial force along the frame's x axis (N).
    pub axial: f64,
    /// Shear force along the frame's y axis (N).
    pub shear: f64,
    /// Bending moment (N m), counter-clockwise positive.
    pub moment: f64,
}

impl SectionLoads {
    /// These loads as the [`RootLoads`] at time `t` (the station dropped).
    pub fn at(&self, t: f64) -> RootLoads {
        RootLoads {
            t,
            axial: self.axial,
            shear: self.shear,
            moment: self.moment,
        }
    }
}

/// The error of an output that came out NaN or infinite at `t`.
pub(super) fn not_finite(what: &str, t: f64) -> Error {
    Error::InvalidInput {
        field: "y",
        reason: format!(
            "the {what} at t = {} is not finite: the state (or the accelerations given), the \
             rotation law or a load law is not finite there",
            Time(t)
        ),
    }
}

/// `loads` if all are finite, otherwise the error of [`not_finite`].
pub(super) fn finite(t: f64, loads: Vec<SectionLoads>) -> Result<Vec<SectionLoads>, Error> {
    let ok = |v: &SectionLoads| v.axial.is_finite() && v.shear.is_finite() && v.moment.is_finite();
    if loads.iter().all(ok) {
        Ok(loads)
    } else {
        Err(not_finite("section loads", t))
    }
}

impl<K: ElementKernel> Assembly<K> {
    /// The root loads at time `t` in the state `y = [q, q']`.
    pub fn root_loads(&self, t: f64, y: &[f64]) -> Result<RootLoads, Error> {
        self.root_loads_with(t, y, &self.accelerations(t, y)?)
    }

    /// `Ok` when `y` has the length of a state `[q, q']`.
    fn check_state(&self, y: &[f64]) -> Result<(), Error> {
        super::check_length("y", y, 2 * self.dof(), super::PRESCRIBED_STATE)
    }

    /// `Ok` when `y` is a state `[q, q']` and `qdd` accelerations `q''`.
    fn check_state_and(&self, y: &[f64], qdd: &[f64]) -> Result<(), Error> {
        self.check_state(y)?;
        super::check_length("qdd", qdd, self.dof(), "q'' of this assembly")
    }

    /// The accelerations `q''` of the state `y = [q, q']` at time `t`: `M q'' = f`.
    fn accelerations(&self, t: f64, y: &[f64]) -> Result<Vec<f64>, Error> {
        self.check_state(y)?;
        let (q, qd) = y.split_at(self.dof());
        let mut qdd = vec![0.0; q.len()];
        self.force(t, q, qd, &mut qdd);
        if !self.solve_mass(q, &mut qdd) {
            return Err(Error::Singular {
                what: "mass matrix",
                t,
                stats: Default::default(),
            });
        }
        Ok(qdd)
    }

    /// The root loads at time `t` in the state `y = [q, q']` with the accelerations `qdd` given
    /// rather than solved for: at a static equilibrium under loads the system does not contain
    /// (a tip load, say), `qdd = 0` gives the reaction to them. The frame's rate and angle are
    /// the rotation law's at `t`; for an equilibrium found at another rate
    /// ([`StaticOptions::omega`]) take [`static_section_loads`](Self::static_section_loads).
    /// An error if `y` or `qdd` is not of this assembly's size.
    pub fn root_loads_with(&self, t: f64, y: &[f64], qdd: &[f64]) -> Result<RootLoads, Error> {
        self.check_state_and(y, qdd)?;
        let kin = self.rotation().at(t);
        Ok(self.loads_through((t, kin), y, qdd, 0..=0)?[0].at(t))
    }

    /// The loads at every node `j = 0 ..= n_e` at time `t` in the state `y = [q, q']`: the
    /// generalized forces the part of the beam inboard of the node applies to the part outboard
    /// of it, in floating-frame components. Node 0 is the root ([`root_loads`](Self::root_loads));
    /// at the free tip they vanish (to rounding: they are the tip node's equation) unless a tip
    /// body or tip load acts there, whose inertia, damping, weight and load they then balance.
    pub fn section_loads(&self, t: f64, y: &[f64]) -> Result<Vec<SectionLoads>, Error> {
        self.section_loads_with(t, y, &self.accelerations(t, y)?)
    }

    /// [`section_loads`](Self::section_loads) with the accelerations `qdd` given (see
    /// [`root_loads_with`](Self::root_loads_with)).
    pub fn section_loads_with(
        &self,
        t: f64,
        y: &[f64],
        qdd: &[f64],
    ) -> Result<Vec<SectionLoads>, Error> {
        self.check_state_and(y, qdd)?;
        let kin = self.rotation().at(t);
        self.loads_through((t, kin), y, qdd, 0..=self.kernel().elements())
    }

    /// The loads at every node of the static equilibrium `q` found with `options`
    /// ([`static_equilibrium`](Self::static_equilibrium)): at the options' constant rate,
    /// frame angle and time, with `q' = q'' = 0`. Node 0 is the root. (The other outputs take
    /// the frame's rate and angle from the rotation law at their time, which need not be the
    /// options'.) An error if `q` is not of this assembly's size.
    pub fn static_section_loads(
        &self,
        q: &[f64],
        options: &StaticOptions,
    ) -> Result<Vec<SectionLoads>, Error> {
        let n = self.dof();
        super::check_length("q", q, n, "q of this assembly")?;
        let mut y = q.to_vec();
        y.resize(2 * n, 0.0);
        let qdd = vec![0.0; n];
        let kin = Kinematics {
            theta: options.theta,
            omega: options.omega,
            alpha: 0.0,
        };
        self.loads_through((options.time, kin), &y, &qdd, 0..=self.kernel().elements())
    }

    /// The loads through the nodes `nodes`, the accelerations `qdd` given.
    fn loads_through(
        &self,
        (t, kin): (f64, Kinematics),
        y: &[f64],
        qdd: &[f64],
        nodes: std::ops::RangeInclusive<usize>,
    ) -> Result<Vec<SectionLoads>, Error> {
        let (q, qd) = y.split_at(self.dof());
        let kernel = self.kernel();
        finite(
            t,
            sections(
                (kernel, self.attachments(), t, kin.theta),
                |k, e, d, out| kernel.force(k, e, d, kin.omega, kin.alpha, out),
                |k| tip_free_damping(self.damping_block(k), self.damping(), self.attachments(), k),
                self.params(),
                ((kin.omega, kin.alpha), (q, qd, qdd)),
                nodes,
            ),
        )
    }

    /// [`section_loads`](Self::section_loads) at every output of `run`.
    pub fn section_history(&self, run: &Run) -> Result<Vec<Vec<SectionLoads>>, Error> {
        run.times()
            .iter()
            .zip(run.states())
            .map(|(&t, y)| self.section_loads(t, y))
            .collect()
    }
}

impl<K: ElementKernel> Assembly<K> {
    /// The strain energy `U(q)` of the elastic coordinates `q`, if the kernel provides it
    /// (generated and numeric kernels do).
    ///
    /// # Panics
    ///
    /// If `q` is not of the assembly's size [`dof`](Self::dof), as
    /// [`polar_inertia`](Self::polar_inertia), [`gravity_potential`](Self::gravity_potential) and
    /// [`kinetic_energy`](Self::kinetic_energy) (whose state is `2 dof` long).
    pub fn strain_energy(&self, q: &[f64]) -> Option<f64> {
        super::assert_length("q", q, self.dof(), super::COORDINATES);
        let kernel = self.kernel();
        (0..kernel.elements())
            .map(|k| kernel.strain_energy(k, &gather(q, k)))
            .sum()
    }
}

impl<K: HubKernel> Assembly<K> {
    /// The hub terms at `q`: `m_tt(q)` (returned) and `R(q)` (into `r`), the coefficients of
    /// `w^2 / 2` and `w` in the kinetic energy.
    fn hub_terms(&self, q: &[f64], r: &mut [f64]) -> f64 {
        r.fill(0.0);
        super::hub_row((self.kernel(), self.attachments()), q, 0.0, |g, x| {
            r[g] += x
        })
    }

    /// The coefficient `m_tt(q)` of `w^2 / 2` in the kinetic energy: the polar moment of inertia
    /// `int rho |s|^2 dV` of the deformed beam, the tip body and the point masses about the hub
    /// axis, plus, with [`linear_tension`](Self::linear_tension), the elements' `e^T C_e e`
    /// (a small correction of either sign, FORMULATION.md §3).
    pub fn polar_inertia(&self, q: &[f64]) -> f64 {
        super::assert_length("q", q, self.dof(), super::COORDINATES);
        super::hub_row((self.kernel(), self.attachments()), q, 0.0, |_, _| {})
    }

    /// The torque the drive applies to the beam at time `t` in state `y = [q, q']` to impose the
    /// prescribed rotation: `m_tt(q) alpha + R(q)^T q'' + 2 w S(q)^T q'` from the hub-angle
    /// equation of FORMULATION.md §4 (a free hub's inverse dynamics), with the accelerations
    /// `q''` of the state. The hub's own inertia `J_hub alpha` comes on top. With a tip body,
    /// gravity or a tip load, their hub terms enter as in the free hub's equation: the body's
    /// inertia, and minus the moments of gravity and of the tip load about the hub.
    pub fn drive_torque(&self, t: f64, y: &[f64]) -> Result<f64, Error> {
        let n = self.dof();
        let qdd = self.accelerations(t, y)?;
        let (q, qd) = y.split_at(n);
        let kin = self.rotation().at(t);
        let mut r = vec![0.0; n];
        let m_tt = self.hub_terms(q, &mut r);
        let g = super::hub_force(
            (self.kernel(), self.attachments()),
            (t, kin.theta, kin.omega),
            q,
            qd,
        );
        let rq: f64 = r.iter().zip(&qdd).map(|(a, b)| a * b).sum();
        let torque = m_tt * kin.alpha + rq - g;
        if !torque.is_finite() {
            return Err(not_finite("drive torque", t));
        }
        Ok(torque)
    }

    /// [`drive_torque`](Self::drive_torque) at every output of `run`: `(t, torque)`.
    pub fn drive_torque_history(&self, run: &Run) -> Result<Vec<(f64, f64)>, Error> {
        run.times()
            .iter()
            .zip(run.states())
            .map(|(&t, y)| Ok((t, self.drive_torque(t, y)?)))
            .collect()
    }

    /// The kinetic energy `T = 1/2 q'^T M q' + w R(q)^T q' + 1/2 w^2 m_tt(q)` at time `t` in
    /// state `y` (the beam's and the tip body's; the hub's `1/2 J_hub w^2` not included).
    ///
    /// # Panics
    ///
    /// If `y` is not a state `[q, q']` of this assembly (twice [`dof`](Self::dof)).
    pub fn kinetic_energy(&self, t: f64, y: &[f64]) -> f64 {
        super::assert_length("y", y, 2 * self.dof(), super::PRESCRIBED_STATE);
        let n = self.dof();
        let (q, qd) = y.split_at(n);
        let w = self.rotation().at(t).omega;
        let mut r = vec![0.0; n];
        let m_tt = self.hub_terms(q, &mut r);
        let m = self.mass_band();
        let mut relative = 0.0;
        for i in 0..n {
            for j in m.row_columns(i) {
                relative += qd[i] * m.get(i, j) * qd[j];
            }
        }
        self.attachments()
            .add_lever_mass(q, |i, j, v| relative += qd[i] * v * qd[j]);
        let coupling: f64 = r.iter().zip(qd).map(|(a, b)| a * b).sum();
        0.5 * relative + w * coupling + 0.5 * w * w * m_tt
    }

    /// Gravity's potential `V = -int rho g . r dV` of the beam and the tip body at time `t`
    /// (the frame at the law's angle) and coordinates `q`; 0 without gravity.
    pub fn gravity_potential(&self, t: f64, q: &[f64]) -> f64 {
        super::assert_length("q", q, self.dof(), super::COORDINATES);
        self.attachments().potential(self.rotation().at(t).theta, q)
    }
}

/// The energy account of a run on a prescribed rotation at one output time: what the drive put
/// in, what damping took out, and where the rest is.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyBalance {
    /// Time (s).
    pub t: f64,
    /// Kinetic energy `T` of the beam (J; the hub's own not included).
    pub kinetic: f64,
    /// Strain energy `U` (J).
    pub strain: f64,
    /// Gravity's potential `V` (J; zero without gravity).
    pub gravity: f64,
    /// Drive power `tau w` (W).
    pub drive_power: f64,
    /// Power of the tip load on the tip node's inertial velocity and of the distributed load on
    /// the beam's (W; zero without them).
    pub load_power: f64,
    /// Damping power `q'^T C q'` (W).
    pub damping_power: f64,
    /// The drive's work since the run's first output, `int tau w dt` (J, trapezoidal rule
    /// over the outputs).
    pub drive_work: f64,
    /// The tip and distributed loads' work since the first output (J, trapezoidal).
    pub load_work: f64,
    /// The energy dissipated since the first output, `int q'^T C q' dt` (J, trapezoidal).
    pub dissipated: f64,
    /// `E - E_0 - drive work - load work + dissipated` with `E = T + U + V` (J): zero for the
    /// exact solution; the integration error plus the trapezoidal rule's over the output grid.
    pub residual: f64,
}

impl<K: HubKernel> Assembly<K> {
    /// The energy account at every output of `run` ([`EnergyBalance`]); an error if the
    /// kernel provides no strain energy.
    pub fn energy_balance(&self, run: &Run) -> Result<Vec<EnergyBalance>, Error> {
        let n = self.dof();
        let mut out: Vec<EnergyBalance> = Vec::with_capacity(run.times().len());
        for (&t, y) in run.times().iter().zip(run.states()) {
            self.check_state(y)?;
            let strain = self.strain_energy(&y[..n]).ok_or(Error::InvalidInput {
                field: "kernel",
                reason: "provides no strain energy for the energy balance".into(),
            })?;
            let kinetic = self.kinetic_energy(t, y);
            let gravity = self.gravity_potential(t, &y[..n]);
            let drive_power = self.drive_torque(t, y)? * self.rotation().at(t).omega;
            let theta = self.rotation().at(t).theta;
            let load_power = self
                .attachments()
                .tip_force(t, theta, &y[..n])
                .map_or(0.0, |f| self.tip_load_power(t, f, y))
                + self.attachments().distributed_power(
                    t,
                    y.split_at(n),
                    self.rotation().at(t).omega,
                );
            let damping_power = self.damping_power(&y[n..]);
            let mut now = EnergyBalance {
                t,
                kinetic,
                strain,
                gravity,
                drive_power,
                load_power,
                damping_power,
                ..EnergyBalance::default()
            };
            if let (Some(first), Some(last)) = (out.first(), out.last()) {
                let trapezoid = |a: f64, b: f64| 0.5 * (t - last.t) * (a + b);
                now.drive_work = last.drive_work + trapezoid(last.drive_power, drive_power);
                now.load_work = last.load_work + trapezoid(last.load_power, load_power);
                now.dissipated = last.dissipated + trapezoid(last.damping_power, damping_power);
                let energy = |b: &EnergyBalance| b.kinetic + b.strain + b.gravity;
                now.residual =
                    energy(&now) - energy(first) - now.drive_work - now.load_work + now.dissipated;
            }
            out.push(now);
        }
        Ok(out)
    }

    /// The power of the tip load `[F_u, F_v, M]` (floating-frame components, whatever the
    /// load's frame) in the state `y`: on the
    /// tip node's velocity in the inertial frame, its elastic rates plus the frame's rotation
    /// `w` about the hub, `F . q'_tip + w ((x_tip + u) F_v - v F_u + M)`.
    fn tip_load_power(&self, t: f64, [fu, fv, m]: [f64; 3], y: &[f64]) -> f64 {
        let n = self.dof();
        let (u, v) = (y[n - 3], y[n - 2]);
        let (du, dv, dpsi) = (y[2 * n - 3], y[2 * n - 2], y[2 * n - 1]);
        let x = self.params().hub_radius + self.params().length + u;
        let w = self.rotation().at(t).omega;
        fu * du + fv * dv + m * dpsi + w * (x * fv - v * fu + m)
    }

    /// `q'^T C q'`, element by element.
    fn damping_power(&self, qd: &[f64]) -> f64 {
        (0..self.kernel().elements())
            .filter_map(|k| {
                let c = self.damping_block(k)?;
                let d = gather(qd, k);
                Some(
                    (0..6)
                        .map(|i| d[i] * super::mesh::dot6(&c[i], &d))
                        .sum::<f64>(),
                )
            })
            .sum()
    }
}

/// Element `k`'s damping block `block` as its section loads take it: without the tip body's
/// share of `a M`, which damps the tip body, outboard of the tip section (the element's
/// equations leave the body's inertia out too).
pub(super) fn tip_free_damping(
    block: Option<&Block6>,
    damping: Damping,
    attachments: &Attachments,
    k: usize,
) -> Option<Block6> {
    let mut c = *block?;
    if let Damping::Rayleigh { a, .. } = damping {
        let body = attachments.element_mass(k, Lumped::TipBody);
        for (row, add) in c.iter_mut().zip(&body) {
            for (v, m) in row.iter_mut().zip(add) {
                *v -= a * m;
            }
        }
    }
    Some(c)
}

/// The residual `M_e e'' - f_e(e, e', w, alpha) + C_e e'` of element `k`'s six equations: the
/// generalized forces its nodes receive from the rest of the beam. `force` writes `f_e` at the
/// frame's rates (its Euler forces included).
fn element_residual<K: ElementKernel>(
    (kernel, damping, attachments): (&K, Option<Block6>, &Attachments),
    force: &impl Fn(usize, &[f64; 6], &[f64; 6], &mut [f64; 6]),
    (t, theta): (f64, f64),
    k: usize,
    rates: Rates,
    (q, qd, qdd): States<'_>,
) -> [f64; 6] {
    let (e, d, a) = (gather(q, k), gather(qd, k), gather(qdd, k));
    let mut me = [[0.0; 6]; 6];
    kernel.mass(k, &mut me);
    let mut fe = [0.0; 6];
    force(k, &e, &d, &mut fe);
    let attached = attachments.element_residual((k, t, theta), rates, (&e, &d, &a));
    std::array::from_fn(|i| {
        let mut v = attached[i] - fe[i];
        for j in 0..6 {
            v += me[i][j] * a[j] + damping.map_or(0.0, |c| c[i][j] * d[j]);
        }
        v
    })
}

/// The frame's rate and angular acceleration `(w, alpha)`.
type Rates = (f64, f64);

/// The elastic coordinates, their rates and accelerations `(q, q', q'')`.
type States<'a> = (&'a [f64], &'a [f64], &'a [f64]);

/// The loads through the nodes `nodes` (within `0 ..= n_e`) of a beam whose frame turns at `w`
/// with acceleration `alpha`, at angle `theta`, each element with what its attachments add
/// (gravity's consistent load, its point masses): element `k`'s node-a equations for node `k`,
/// minus the last element's node-b equations at the tip. `force` writes element `k`'s force
/// `f_e(e, e')` at these rates, its Euler forces included.
pub(super) fn sections<K: ElementKernel>(
    (kernel, attachments, t, theta): (&K, &Attachments, f64, f64),
    force: impl Fn(usize, &[f64; 6], &[f64; 6], &mut [f64; 6]),
    damping: impl Fn(usize) -> Option<Block6>,
    params: &BeamParams,
    (rates, states): (Rates, States<'_>),
    nodes: std::ops::RangeInclusive<usize>,
) -> Vec<SectionLoads> {
    let ne = kernel.elements();
    let l = params.length / ne as f64;
    nodes
        .map(|j| {
            // The tip's from the inboard side: minus the last element's node-b equations.
            let (k, first, sign) = if j < ne {
                (j, 0, 1.0)
            } else {
                (ne - 1, 3, -1.0)
            };
            let r = element_residual(
                (kernel, damping(k), attachments),
                &force,
                (t, theta),
                k,
                rates,
                states,
            );
            SectionLoads {
                x: params.hub_radius + j as f64 * l,
                axial: sign * r[first],
                shear: sign * r[first + 1],
                moment: sign * r[first + 2],
            }
        })
        .collect()
}

/// Writes the root loads as CSV with the header `t,axial_n,shear_n,moment_nm`.
pub fn write_csv(loads: &[RootLoads], path: impl AsRef<std::path::Path>) -> Result<(), Error> {
    crate::error::write_file(path.as_ref(), |out| {
        writeln!(out, "t,axial_n,shear_n,moment_nm")?;
        for l in loads {
            writeln!(out, "{},{:e},{:e},{:e}", l.t, l.axial, l.shear, l.moment)?;
        }
        Ok(())
    })
}

/// Writes a history of section loads ([`Assembly::section_history`] with the run's times) as
/// CSV with the header `t,x_m,axial_n,shear_n,moment_nm`, one row per node and time.
pub fn write_sections_csv(
    times: &[f64],
    history: &[Vec<SectionLoads>],
    path: impl AsRef<std::path::Path>,
) -> Result<(), Error> {
    if times.len() != history.len() {
        return Err(Error::InvalidInput {
            field: "history",
            reason: format!("has {} entries for {} times", history.len(), times.len()),
        });
    }
    crate::error::write_file(path.as_ref(), |out| {
        writeln!(out, "t,x_m,axial_n,shear_n,moment_nm")?;
        for (t, sections) in times.iter().zip(history) {
            for s in sections {
                writeln!(
                    out,
                    "{t},{},{:e},{:e},{:e}",
                    s.x, s.axial, s.shear, s.moment
                )?;
            }
        }
        Ok(())
    })
}

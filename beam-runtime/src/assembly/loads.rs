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
//! exactly, whatever the mesh: a static tip load `P` is met by `R_v = -P` and `R_psi = -P L`,
//! the beam's own weight `rho A g L` by `R_v = rho A g L` and `R_psi = rho A g L^2 / 2`.

use super::mesh::gather;
use super::{Assembly, ElementKernel, HubKernel};
use crate::beam::Run;
use crate::error::Error;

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

impl<K: ElementKernel> Assembly<K> {
    /// The root loads at time `t` in the state `y = [q, q']`.
    pub fn root_loads(&self, t: f64, y: &[f64]) -> Result<RootLoads, Error> {
        Ok(self.root_loads_with(t, y, &self.accelerations(t, y)?))
    }

    /// The accelerations `q''` of the state `y = [q, q']` at time `t`: `M q'' = f`.
    fn accelerations(&self, t: f64, y: &[f64]) -> Result<Vec<f64>, Error> {
        let (q, qd) = y.split_at(self.dof());
        let mut qdd = vec![0.0; q.len()];
        self.force(t, q, qd, &mut qdd);
        if !self.solve_mass(&mut qdd) {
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
    /// (a tip load, say), `qdd = 0` gives the reaction to them.
    pub fn root_loads_with(&self, t: f64, y: &[f64], qdd: &[f64]) -> RootLoads {
        let (q, qd) = y.split_at(self.dof());
        let kin = self.rotation().at(t);
        let (w, alpha) = (kin.omega, kin.alpha);
        let kernel = self.kernel();
        let (e, d, a) = (gather(q, 0), gather(qd, 0), gather(qdd, 0));
        let mut me = [[0.0; 6]; 6];
        kernel.mass(0, &mut me);
        let mut fe = [0.0; 6];
        kernel.force(0, &e, &d, w, alpha, &mut fe);
        let damping = self.damping_block(0);
        // Gravity's consistent load on the clamped node is carried by the clamp too.
        let weight = self.attachments().root_weight(kin.theta);
        let r = |i: usize| {
            let mut v = -fe[i] - weight[i];
            for j in 0..6 {
                v += me[i][j] * a[j] + damping.map_or(0.0, |c| c[i][j] * d[j]);
            }
            v
        };
        RootLoads {
            t,
            axial: r(0),
            shear: r(1),
            moment: r(2),
        }
    }
}

impl<K: ElementKernel> Assembly<K> {
    /// The strain energy `U(q)` of the elastic coordinates `q`, if the kernel provides it
    /// (generated and numeric kernels do).
    pub fn strain_energy(&self, q: &[f64]) -> Option<f64> {
        let kernel = self.kernel();
        (0..kernel.elements())
            .map(|k| kernel.strain_energy(k, &gather(q, k)))
            .sum()
    }
}

impl<K: HubKernel> Assembly<K> {
    /// The hub terms at `q`: `m_tt(q) = int rho |s|^2 dV` (returned) and `R(q)` (into `r`), the
    /// coefficients of `w^2 / 2` and `w` in the kinetic energy.
    fn hub_terms(&self, q: &[f64], r: &mut [f64]) -> f64 {
        r.fill(0.0);
        super::hub_row((self.kernel(), self.attachments()), q, 0.0, |g, x| {
            r[g] += x
        })
    }

    /// The polar moment of inertia `m_tt(q) = int rho |s|^2 dV` of the deformed beam and the
    /// tip body about the hub axis.
    pub fn polar_inertia(&self, q: &[f64]) -> f64 {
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
        let (q, qd) = y.split_at(n);
        let kin = self.rotation().at(t);
        let qdd = self.accelerations(t, y)?;
        let mut r = vec![0.0; n];
        let m_tt = self.hub_terms(q, &mut r);
        let g = super::hub_force(
            (self.kernel(), self.attachments()),
            (t, kin.theta, kin.omega),
            q,
            qd,
        );
        let rq: f64 = r.iter().zip(&qdd).map(|(a, b)| a * b).sum();
        Ok(m_tt * kin.alpha + rq - g)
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
    pub fn kinetic_energy(&self, t: f64, y: &[f64]) -> f64 {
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
        let coupling: f64 = r.iter().zip(qd).map(|(a, b)| a * b).sum();
        0.5 * relative + w * coupling + 0.5 * w * w * m_tt
    }

    /// Gravity's potential `V = -int rho g . r dV` of the beam and the tip body at time `t`
    /// (the frame at the law's angle) and coordinates `q`; 0 without gravity.
    pub fn gravity_potential(&self, t: f64, q: &[f64]) -> f64 {
        self.attachments().potential(self.rotation().at(t).theta, q)
    }
}

/// Writes the root loads as CSV with the header `t,axial_n,shear_n,moment_nm`.
pub fn write_csv(loads: &[RootLoads], path: impl AsRef<std::path::Path>) -> Result<(), Error> {
    use std::io::Write;
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "t,axial_n,shear_n,moment_nm")?;
    for l in loads {
        writeln!(out, "{},{:e},{:e},{:e}", l.t, l.axial, l.shear, l.moment)?;
    }
    out.flush()?;
    Ok(())
}

//! What the trapezoidal rule and TR-BDF2 share (`ode23t`, `ode23tb`): the set-up at the initial
//! point, the refresh policy of the Jacobian and the iteration matrix before each attempt, and
//! the restart after a change of the system.
//!
//! The Jacobian is re-evaluated only when flagged (a Newton failure with a stale one, or a slow
//! contraction in TR-BDF2); the iteration matrix `M - c h J` is factorized when flagged (a new
//! step size or Jacobian), with a state-dependent mass evaluated at the step's start first.

use super::common::{Config, Mass, Problem};
use super::control::{attempt, rescale};
use super::jacobian::Jacobian;
use super::newton::NewtonMatrix;
use super::noise::AccelNoise;
use super::trbdf2::{initial_step, IterBufs};
use crate::error::Error;
use crate::system::{MassKind, OdeSystem};

/// The iteration state of a one-step method.
pub(crate) struct OneStep {
    /// `F` at the step's start (refreshed with the Jacobian).
    pub f0: Vec<f64>,
    pub mass: Mass,
    pub state_mass: bool,
    pub jac: Jacobian,
    pub noise: AccelNoise,
    /// Error weights and the thresholds `atol / rtol` under them.
    pub wt: Vec<f64>,
    pub threshold: Vec<f64>,
    pub lu: NewtonMatrix<f64>,
    pub lu_ok: bool,
    /// The Newton contraction rate, when measured with the current iteration matrix.
    pub rate: Option<f64>,
    /// Whether the Jacobian and the mass are those of the current step's start.
    pub jcurrent: bool,
    pub mcurrent: bool,
    pub need_new_j: bool,
    pub need_new_lu: bool,
    pub bufs: IterBufs,
}

impl OneStep {
    /// The set-up at `(t0, y0)` for the (local) configuration `cfg` and a method whose first
    /// and second step sizes are chosen for orders `1/pow - 1`: the state, `y0'` and the
    /// initial step size.
    pub(crate) fn new<S: OdeSystem>(
        p: &mut Problem<'_, S>,
        cfg: &Config,
        y0: &[f64],
        pow_first: f64,
        pow_second: f64,
    ) -> Result<(Self, Vec<f64>, f64), Error> {
        let n = p.n;
        let t0 = cfg.t0;
        let threshold: Vec<f64> = cfg.atol.iter().map(|a| a / cfg.rtol).collect();
        let mut f0 = vec![0.0; n];
        p.rhs(t0, y0, &mut f0, 0.0)?;
        let mass = Mass::setup(p, t0, y0)?;
        let state_mass = mass.kind == MassKind::StateDependent;
        let mut yp = f0.clone();
        mass.solve(p, &mut yp);
        let mut jac = Jacobian::for_system(&*p.sys);
        p.jacobian(t0, y0, &f0, &mut jac, 0.0)?;
        let mut noise = AccelNoise::new(&mass, cfg.rounding_floor && cfg.fixed_step.is_none());
        noise.update(p, &jac, y0, &mass);
        let wt: Vec<f64> = (0..n).map(|i| y0[i].abs().max(threshold[i])).collect();
        let absh = initial_step(
            p, cfg, &mass, t0, y0, &f0, &yp, &jac, &wt, pow_first, pow_second,
        )?;
        let lu = NewtonMatrix::new(&*p.sys, mass.matrix(), &jac, p.stats.jacobians);
        let bufs = IterBufs::new(n, &mass);
        let state = OneStep {
            f0,
            mass,
            state_mass,
            jac,
            noise,
            wt,
            threshold,
            lu,
            lu_ok: false,
            rate: None,
            jcurrent: true,
            mcurrent: true,
            need_new_j: false,
            need_new_lu: true,
            bufs,
        };
        Ok((state, yp, absh))
    }

    /// The next attempt from `t` with the step size `absh` proposed (`control::attempt`): sets
    /// `absh` and `h` and, when it ends on `tf`, `done`; rescales the scaled derivatives `z`
    /// and flags the iteration matrix when the step size changed. Returns `hmin`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn next_attempt(
        &mut self,
        t: f64,
        tf: f64,
        hmax: f64,
        fixed: Option<f64>,
        absh: &mut f64,
        h: &mut f64,
        done: &mut bool,
        z: &mut [f64],
    ) -> f64 {
        let abshlast = *absh;
        let next = attempt(t, tf, *absh, hmax, fixed);
        (*absh, *h) = (next.absh, next.h);
        *done |= next.last;
        if *absh != abshlast {
            rescale(z, *absh / abshlast);
            self.need_new_lu = true;
        }
        next.hmin
    }

    /// After a change of the system: its mass, `F` and Jacobian at `(t, y)`, and the scaled
    /// derivative `z = absh y'` of the changed system; the iteration matrix is flagged.
    pub(crate) fn restart<S: OdeSystem>(
        &mut self,
        p: &mut Problem<'_, S>,
        t: f64,
        y: &[f64],
        absh: f64,
        z: &mut [f64],
    ) -> Result<(), Error> {
        self.mass.refresh(p, t, y)?;
        self.mcurrent = true;
        p.rhs(t, y, &mut self.f0, 0.0)?;
        z.copy_from_slice(&self.f0);
        self.mass.solve(p, z);
        z.iter_mut().for_each(|v| *v *= absh);
        p.jacobian(t, y, &self.f0, &mut self.jac, absh)?;
        self.noise.update(p, &self.jac, y, &self.mass);
        self.jcurrent = true;
        self.need_new_j = false;
        self.need_new_lu = true;
        Ok(())
    }

    /// Before an attempt from `(t, y)` with step `h` at tolerance `rtol`: the weights (with the
    /// rounding floor), then the Jacobian and the iteration matrix `M - c h J` where flagged.
    pub(crate) fn prepare<S: OdeSystem>(
        &mut self,
        p: &mut Problem<'_, S>,
        t: f64,
        y: &[f64],
        h: f64,
        rtol: f64,
        c: f64,
    ) -> Result<(), Error> {
        for ((w, yi), th) in self.wt.iter_mut().zip(y).zip(&self.threshold) {
            *w = yi.abs().max(*th);
        }
        self.noise.floor_weights(&mut self.wt, h, rtol);
        if self.need_new_j {
            p.refresh_jacobian(t, y, &mut self.f0, &mut self.jac, h)?;
            self.noise.update(p, &self.jac, y, &self.mass);
            self.jcurrent = true;
            self.need_new_j = false;
            self.need_new_lu = true;
        }
        if self.need_new_lu {
            if self.state_mass && !self.mcurrent {
                self.mass.evaluate(p, t, y, h)?;
                self.mcurrent = true;
            }
            p.stats.lus += 1;
            self.lu_ok =
                self.lu
                    .factor(p.stats.jacobians, self.mass.matrix(), 1.0, &self.jac, c * h);
            self.rate = None;
            self.need_new_lu = false;
        }
        Ok(())
    }
}

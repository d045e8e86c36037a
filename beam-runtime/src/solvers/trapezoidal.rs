//! The trapezoidal rule as MATLAB's `ode23t`.
//!
//! L. F. Shampine, M. E. Hosea, *Analysis and implementation of TR-BDF2*, Appl. Numer. Math. 20
//! (1996) 21-37 (where the trapezoidal rule with this error estimate and interpolant is the
//! reference implementation); L. F. Shampine, M. W. Reichelt, *The MATLAB ODE Suite*, SIAM J.
//! Sci. Comput. 18 (1997).
//!
//! The first step is backward Euler; then the trapezoidal rule, written for the scaled derivative
//! `z = h y'` as `M znew = h F(tnew, y + znew/2)` and solved by the simplified Newton iteration
//! shared with TR-BDF2, predicted from the quadratic through the last three solution values.
//! The local error `-(1/12) h^3 y'''` is estimated from the cubic through the last four values.
//! After three Newton failures in one step with a fresh Jacobian the integration restarts with
//! backward Euler. The free interpolant is the cubic Hermite polynomial through both ends of the
//! step. The trapezoidal rule is A-stable but not L-stable: stiff components are not damped
//! (their amplification factor tends to -1).

use super::common::{Config, Problem};
use super::control::{after_rejection, after_success, rescale};
use super::one_step::OneStep;
use super::stepper::{deferred_point, Scheme};
use super::trbdf2::itsolve;
use crate::error::Error;
use crate::system::OdeSystem;

/// The state of a trapezoidal-rule integration between steps.
pub(crate) struct Trapezoidal {
    n: usize,
    /// The configuration of the local error control (tolerance proportionality).
    cfg: Config,
    pow: f64,
    gamma: f64,
    start: bool,
    t: f64,
    y: Vec<f64>,
    s: OneStep,
    absh: f64,
    h: f64,
    z: Vec<f64>,
    ynew: Vec<f64>,
    znew: Vec<f64>,
    y1: Vec<f64>,
    y2: Vec<f64>,
    t1: f64,
    t2: f64,
    tnew: f64,
    done: bool,
    err: f64,
    nofailed: bool,
    /// Whether the update after the last accepted step is still to be made (at the start of
    /// the next step).
    pending: bool,
    /// Whether the system changed since the last step.
    restart: bool,
}

impl Trapezoidal {
    /// The set-up at `(t0, y0)`.
    pub(crate) fn new<S: OdeSystem>(
        p: &mut Problem<'_, S>,
        cfg: &Config,
        y0: &[f64],
    ) -> Result<Self, Error> {
        let n = p.n;
        let cfg = cfg.second_order_local();
        let (s, yp, absh) = OneStep::new(p, &cfg, y0, 0.5, 0.5)?;
        let h = absh;
        let z: Vec<f64> = yp.iter().map(|v| h * v).collect();
        Ok(Trapezoidal {
            n,
            pow: 0.5,
            gamma: 1.0,
            start: true,
            t: cfg.t0,
            y: y0.to_vec(),
            s,
            absh,
            h,
            z,
            ynew: y0.to_vec(),
            znew: vec![0.0; n],
            y1: vec![0.0; n],
            y2: vec![0.0; n],
            t1: cfg.t0,
            t2: cfg.t0,
            tnew: cfg.t0,
            done: false,
            err: 0.0,
            nofailed: true,
            pending: false,
            restart: false,
            cfg,
        })
    }

    /// The update after an accepted step: the history of the predictor, then the next step
    /// size.
    fn advance(&mut self) {
        let Trapezoidal {
            s,
            y,
            ynew,
            z,
            znew,
            y1,
            y2,
            ..
        } = self;
        let (t, h, tnew) = (self.t, self.h, self.tnew);
        let fixed = self.cfg.fixed_step;
        if self.start {
            // Generate a "previous" solution by interpolation.
            self.t1 = t + 0.5 * h;
            hermite(self.t1, t, h, y, ynew, z, znew, y1);
            self.t2 = t;
            y2.copy_from_slice(y);
        } else {
            self.t2 = self.t1;
            std::mem::swap(y2, y1);
            self.t1 = t;
            y1.copy_from_slice(y);
        }
        self.t = tnew;
        y.copy_from_slice(ynew);
        z.copy_from_slice(znew);
        s.jcurrent = false;
        s.mcurrent = false;
        if self.start {
            // Backward Euler to the trapezoidal rule: doubling h keeps the iteration matrix.
            self.start = false;
            self.pow = 1.0 / 3.0;
            self.gamma = 0.5;
            if fixed.is_none() {
                self.absh *= 2.0;
                z.iter_mut().for_each(|v| *v *= 2.0);
            } else {
                s.need_new_lu = true;
            }
        } else {
            let (rtol, hmax) = (self.cfg.rtol, self.cfg.hmax);
            if self.nofailed
                && fixed.is_none()
                && after_success(self.err, rtol, self.pow, hmax, &mut self.absh, z)
            {
                s.need_new_lu = true;
            }
        }
    }
}

impl Scheme for Trapezoidal {
    fn step<S: OdeSystem>(&mut self, p: &mut Problem<'_, S>) -> Result<(), Error> {
        if self.pending {
            self.advance();
            self.pending = false;
        }
        if self.restart {
            // The system changed: a restart with backward Euler from the current point (the
            // predictor's history is the former system's solution).
            self.restart = false;
            self.s.restart(p, self.t, &self.y, self.absh, &mut self.z)?;
            self.start = true;
            self.pow = 0.5;
            self.gamma = 1.0;
        }
        let n = self.n;
        let cfg = &self.cfg;
        let rtol = cfg.rtol;
        let (tf, hmax) = (cfg.tf, cfg.hmax);
        let fixed = cfg.fixed_step;
        let (t, t1, t2) = (self.t, self.t1, self.t2);
        let mut pow = self.pow;
        let mut gamma = self.gamma;
        let mut start = self.start;
        let mut absh = self.absh;
        let mut h = self.h;
        let mut done = self.done;
        let mut err;
        let Trapezoidal {
            s,
            y,
            z,
            ynew,
            znew,
            y1,
            y2,
            ..
        } = self;
        let hmin = s.next_attempt(t, tf, hmax, fixed, &mut absh, &mut h, &mut done, z);
        let mut nofailed = true;
        let mut itfailed = 0;
        let mut tnew;
        loop {
            p.check_budget(cfg, t, h)?;
            s.prepare(p, t, y, h, rtol, gamma)?;
            tnew = if done { tf } else { t + h };
            h = tnew - t;
            if start {
                znew.copy_from_slice(z);
                for i in 0..n {
                    ynew[i] = y[i] + z[i];
                }
            } else {
                let a1 = ((tnew - t2) * (tnew - t1)) / ((t - t2) * (t - t1));
                let a2 = ((tnew - t2) * (tnew - t)) / ((t1 - t2) * (t1 - t));
                let a3 = ((tnew - t1) * (tnew - t)) / ((t2 - t1) * (t2 - t));
                for i in 0..n {
                    ynew[i] = a1 * y[i] + a2 * y1[i] + a3 * y2[i];
                    znew[i] = 2.0 * (ynew[i] - y[i]) - z[i];
                }
            }
            let ok = s.lu_ok
                && itsolve(
                    p,
                    s,
                    tnew,
                    ynew,
                    znew,
                    gamma,
                    h,
                    rtol,
                    f64::INFINITY,
                    fixed.is_some(),
                )?;
            if !ok {
                nofailed = false;
                p.stats.failed += 1;
                p.stats.newton_failures += 1;
                itfailed += 1;
                if s.jcurrent {
                    if fixed.is_some() || absh <= hmin {
                        return Err(p.iteration_failure(s.lu_ok, t, h));
                    }
                    let last = absh;
                    if itfailed == 3 && !start {
                        // Restart with backward Euler; its error 0.5 h^2 y'' from the quadratic.
                        start = true;
                        pow = 0.5;
                        gamma = 1.0;
                        let mut e = 0.0_f64;
                        for i in 0..n {
                            let d1 = y[i] / ((t - t1) * (t - t2));
                            let d2 = y1[i] / ((t1 - t) * (t1 - t2));
                            let d3 = y2[i] / ((t2 - t) * (t2 - t1));
                            e = e.max(((d1 + d2 + d3) / s.wt[i]).abs());
                        }
                        let e = e * absh * absh;
                        let q = (e / rtol).sqrt();
                        let mut ratio = hmax / absh;
                        if 0.7 < q * ratio {
                            ratio = 0.7 / q;
                        }
                        absh = (ratio * absh).max(hmin);
                    } else {
                        absh = (0.3 * absh).max(hmin);
                    }
                    rescale(z, absh / last);
                    h = absh;
                    s.need_new_lu = true;
                    done = false;
                } else {
                    s.need_new_j = true;
                }
                continue;
            }
            for i in 0..n {
                s.wt[i] = s.wt[i].max(ynew[i].abs());
            }
            if start {
                let mut e = 0.0_f64;
                for i in 0..n {
                    e = e.max((0.5 * (znew[i] - z[i]) / s.wt[i]).abs());
                }
                err = e;
            } else {
                let mut e = 0.0_f64;
                for i in 0..n {
                    let c1 = ynew[i] / ((tnew - t2) * (tnew - t1) * (tnew - t));
                    let c2 = y[i] / ((t - tnew) * (t - t2) * (t - t1));
                    let c3 = y1[i] / ((t1 - tnew) * (t1 - t) * (t1 - t2));
                    let c4 = y2[i] / ((t2 - t) * (t2 - t1) * (t2 - tnew));
                    e = e.max(((c1 + c2 + c3 + c4) / 2.0 / s.wt[i]).abs());
                }
                err = e * absh.powi(3);
            }
            if fixed.is_some() || err <= rtol {
                break;
            }
            p.stats.failed += 1;
            absh = after_rejection(p, t, absh, hmin, err, rtol, pow, z)?;
            h = absh;
            nofailed = false;
            s.need_new_lu = true;
            done = false;
        }
        p.stats.steps += 1;
        self.pow = pow;
        self.gamma = gamma;
        self.start = start;
        self.absh = absh;
        self.h = h;
        self.done = done;
        self.err = err;
        self.nofailed = nofailed;
        self.tnew = tnew;
        self.pending = true;
        Ok(())
    }

    deferred_point!();

    fn interpolate(&self, ti: f64, yi: &mut [f64]) {
        hermite(
            ti, self.t, self.h, &self.y, &self.ynew, &self.z, &self.znew, yi,
        )
    }

    fn set_end(&mut self, tf: f64) {
        self.cfg.tf = tf;
        self.done = false;
    }
}

/// The free interpolant of `ode23t` (`ntrp23t`): the cubic Hermite polynomial through
/// `(t, y, z/h)` and `(t + h, ynew, znew/h)`.
#[allow(clippy::too_many_arguments)]
fn hermite(
    ti: f64,
    t: f64,
    h: f64,
    y: &[f64],
    ynew: &[f64],
    z: &[f64],
    znew: &[f64],
    yi: &mut [f64],
) {
    let s = (ti - t) / h;
    let s2 = s * s;
    let s3 = s2 * s;
    for i in 0..y.len() {
        let v1 = ynew[i] - y[i] - z[i];
        let v2 = znew[i] - z[i];
        yi[i] = y[i] + z[i] * s + (3.0 * v1 - v2) * s2 + (v2 - 2.0 * v1) * s3;
    }
}

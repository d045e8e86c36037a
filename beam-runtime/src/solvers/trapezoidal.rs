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

use super::one_step::{end_of_step, OneStep, Track};
use super::problem::Problem;
use super::stage_newton::itsolve;
use super::stepper::{deferred_point, Change, Scheme};
use crate::error::Error;
use crate::system::OdeSystem;

/// The state of a trapezoidal-rule integration between steps.
pub(crate) struct Trapezoidal {
    n: usize,
    pow: f64,
    gamma: f64,
    start: bool,
    s: OneStep,
    tr: Track,
    /// The solution at the two points before `t`, for the predictor and the error estimate.
    y1: Vec<f64>,
    y2: Vec<f64>,
    t1: f64,
    t2: f64,
}

impl Trapezoidal {
    /// The exponent of the initial step size (`OneStep::start`): backward Euler first, order 1.
    pub(crate) const START_POW: f64 = 0.5;

    /// The integration from the set-up of [`OneStep::start`].
    pub(crate) fn new(s: OneStep, tr: Track) -> Self {
        let n = tr.y.len();
        Trapezoidal {
            n,
            pow: Self::START_POW,
            gamma: 1.0,
            start: true,
            y1: vec![0.0; n],
            y2: vec![0.0; n],
            t1: tr.t,
            t2: tr.t,
            s,
            tr,
        }
    }

    /// The update after an accepted step: the history of the predictor, then the next step
    /// size.
    fn advance(&mut self) {
        let Trapezoidal { s, tr, y1, y2, .. } = self;
        let Track {
            ref mut y,
            ref mut ynew,
            ref mut z,
            ref znew,
            ..
        } = *tr;
        let (t, h, tnew) = (tr.t, tr.h, tr.tnew);
        let fixed = tr.cfg.fixed_step;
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
        tr.t = tnew;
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
                tr.absh *= 2.0;
                tr.zh *= 2.0;
                z.iter_mut().for_each(|v| *v *= 2.0);
            } else {
                s.need_new_lu = true;
            }
        } else {
            s.resize(tr, self.pow);
        }
    }
}

impl Scheme for Trapezoidal {
    fn step<S: OdeSystem>(&mut self, p: &mut Problem<'_, S>) -> Result<(), Error> {
        if std::mem::take(&mut self.tr.pending) {
            self.advance();
        }
        if self
            .s
            .refresh_if_changed(p, &mut self.tr, Self::START_POW)?
            == Change::Restart
        {
            // A restart with backward Euler from the current point (the predictor's history
            // is the solution before the jump).
            self.start = true;
            self.pow = 0.5;
            self.gamma = 1.0;
        }
        let n = self.n;
        let (t1, t2) = (self.t1, self.t2);
        let mut pow = self.pow;
        let mut gamma = self.gamma;
        let mut start = self.start;
        let Trapezoidal { s, tr, y1, y2, .. } = self;
        let hmin = s.next_attempt(tr);
        let (t, mut absh, mut h, mut done) = (tr.t, tr.absh, tr.h, tr.done);
        let (cfg, y, mut zs, ynew, znew) = tr.parts();
        let (rtol, tf, hmax, fixed) = (cfg.rtol, cfg.tf, cfg.hmax, cfg.fixed_step);
        let mut err;
        let mut nofailed = true;
        let mut itfailed = 0;
        let mut tnew;
        loop {
            p.check_budget(cfg, t, h)?;
            s.prepare(p, t, y, h, rtol, gamma)?;
            tnew = end_of_step(t, tf, done, &mut h, &mut zs);
            let z = &*zs.z;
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
                itfailed += 1;
                let shrink = |absh: f64, wt: &[f64]| {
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
                            e = e.max(((d1 + d2 + d3) / wt[i]).abs());
                        }
                        let e = e * absh * absh;
                        let q = (e / rtol).sqrt();
                        let mut ratio = hmax / absh;
                        if 0.7 < q * ratio {
                            ratio = 0.7 / q;
                        }
                        (ratio * absh).max(hmin)
                    } else {
                        (0.3 * absh).max(hmin)
                    }
                };
                let fixed = fixed.is_some();
                s.newton_failed(
                    p, t, hmin, fixed, &mut absh, &mut h, &mut done, &mut zs, shrink,
                )?;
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
                err = e * h.abs().powi(3);
            }
            if fixed.is_some() || err <= rtol {
                break;
            }
            p.stats.failed += 1;
            nofailed = false;
            let e = (err, rtol, pow);
            s.error_failed(p, t, hmin, e, &mut absh, &mut h, &mut done, &mut zs)?;
        }
        p.stats.steps += 1;
        tr.accepted(absh, h, done, tnew, err, nofailed);
        self.pow = pow;
        self.gamma = gamma;
        self.start = start;
        Ok(())
    }

    deferred_point!(tr);

    fn interpolate(&self, ti: f64, yi: &mut [f64]) {
        let tr = &self.tr;
        hermite(ti, tr.t, tr.h, &tr.y, &tr.ynew, &tr.z, &tr.znew, yi)
    }

    fn set_end(&mut self, tf: f64) {
        self.tr.set_end(tf);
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

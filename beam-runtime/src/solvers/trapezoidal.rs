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

use super::common::{Config, Output, Problem};
use super::control::{after_rejection, after_success, rescale};
use super::one_step::OneStep;
use super::options::Solution;
use super::trbdf2::itsolve;
use crate::error::Error;
use crate::system::OdeSystem;

/// Integrates with the trapezoidal rule.
pub(crate) fn solve<S: OdeSystem>(
    p: &mut Problem<'_, S>,
    cfg: &Config,
    y0: &[f64],
    out: &mut Output<'_>,
) -> Result<Solution, Error> {
    let n = p.n;
    // The tolerances of the local error control (tolerance proportionality).
    let cfg = &cfg.second_order_local();
    let rtol = cfg.rtol;
    let (t0, tf, hmax) = (cfg.t0, cfg.tf, cfg.hmax);
    let fixed = cfg.fixed_step;
    let mut pow = 0.5;
    let mut gamma = 1.0;
    let mut start = true;

    let mut t = t0;
    let mut y = y0.to_vec();
    let (mut s, yp, mut absh) = OneStep::new(p, cfg, y0, 0.5, 0.5)?;
    let mut h = absh;
    let mut z: Vec<f64> = yp.iter().map(|v| h * v).collect();
    let mut ynew = vec![0.0; n];
    let mut znew = vec![0.0; n];
    let mut y1 = vec![0.0; n];
    let mut y2 = vec![0.0; n];
    let (mut t1, mut t2) = (t, t);
    let mut done = false;
    let mut err;
    loop {
        let hmin = s.next_attempt(t, tf, hmax, fixed, &mut absh, &mut h, &mut done, &mut z);
        let mut nofailed = true;
        let mut itfailed = 0;
        let mut tnew;
        loop {
            p.check_budget(cfg, t, h)?;
            s.prepare(p, t, &y, h, rtol, gamma)?;
            tnew = if done { tf } else { t + h };
            h = tnew - t;
            if start {
                znew.copy_from_slice(&z);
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
                    &mut s,
                    tnew,
                    &mut ynew,
                    &mut znew,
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
                    rescale(&mut z, absh / last);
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
            absh = after_rejection(p, t, absh, hmin, err, rtol, pow, &mut z)?;
            h = absh;
            nofailed = false;
            s.need_new_lu = true;
            done = false;
        }
        p.stats.steps += 1;
        let stop = {
            let (y_old, z_old, zn) = (&y, &z, &znew);
            let ynr = &ynew;
            out.step(tnew, &ynew, |ti, yi| {
                hermite(ti, t, h, y_old, ynr, z_old, zn, yi)
            })
        };
        if done || stop {
            break;
        }
        if start {
            // Generate a "previous" solution by interpolation.
            t1 = t + 0.5 * h;
            hermite(t1, t, h, &y, &ynew, &z, &znew, &mut y1);
            t2 = t;
            y2.copy_from_slice(&y);
            t = tnew;
            y.copy_from_slice(&ynew);
            z.copy_from_slice(&znew);
            s.jcurrent = false;
            s.mcurrent = false;
            // Backward Euler to the trapezoidal rule: doubling h keeps the iteration matrix.
            start = false;
            pow = 1.0 / 3.0;
            gamma = 0.5;
            if fixed.is_none() {
                absh *= 2.0;
                z.iter_mut().for_each(|v| *v *= 2.0);
            } else {
                s.need_new_lu = true;
            }
        } else {
            t2 = t1;
            std::mem::swap(&mut y2, &mut y1);
            t1 = t;
            y1.copy_from_slice(&y);
            t = tnew;
            y.copy_from_slice(&ynew);
            z.copy_from_slice(&znew);
            s.jcurrent = false;
            s.mcurrent = false;
            if nofailed && fixed.is_none() && after_success(err, rtol, pow, hmax, &mut absh, &mut z)
            {
                s.need_new_lu = true;
            }
        }
    }
    Ok(out.finish(p.stats))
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

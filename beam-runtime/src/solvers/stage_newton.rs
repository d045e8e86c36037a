//! The simplified Newton iteration of the one-step methods' stages (the trapezoidal rule and
//! both stages of TR-BDF2), as `ode23t` and `ode23tb` iterate: `M z = h F(t, v + d z)` for the
//! scaled derivative `z`, with the iteration matrix, weights, contraction rate and rounding-noise
//! estimate of the method's [`OneStep`] state.

use nalgebra::DMatrix;

use super::mass::{Mass, MassStore};
use super::noise::STAGNATION_MARGIN;
use super::norms::{norm_inf_div, norm_inf_div_max};
use super::one_step::OneStep;
use super::problem::Problem;
use crate::error::Error;
use crate::system::{MassKind, OdeSystem};

/// Scratch of the stage iteration.
pub(crate) struct IterBufs {
    /// Set when an iteration was accepted after its first increment on the strength of the
    /// rate estimate alone (reset by the caller).
    pub(crate) first_iterate: bool,
    f: Vec<f64>,
    rhs: Vec<f64>,
    mstage: MassStore,
}

impl IterBufs {
    pub(crate) fn new(n: usize, mass: &Mass) -> Self {
        IterBufs {
            first_iterate: false,
            f: vec![0.0; n],
            rhs: vec![0.0; n],
            mstage: if mass.kind == MassKind::StateDependent {
                mass.stage()
            } else {
                MassStore::Dense(DMatrix::zeros(0, 0))
            },
        }
    }
}

/// Solves `M z = h F(t, v + d z)`, `y = v + d z` (with `v` folded into the predicted `y`) by
/// the simplified Newton iteration of `ode23t`/`ode23tb`. Returns whether it converged.
///
/// The iteration matrix, the weights, the contraction rate and the noise estimate (which bounds
/// the increments accepted once they stop shrinking) are those of `s`; `rtol` is the local
/// error tolerance the iteration converges to;
/// `cap` bounds, in units of `rtol`, the last increment of an accepted iteration
/// (`f64::INFINITY`: `ode23tb`'s test alone).
#[allow(clippy::too_many_arguments)]
pub(crate) fn itsolve<S: OdeSystem>(
    p: &mut Problem<'_, S>,
    s: &mut OneStep,
    t: f64,
    y: &mut [f64],
    z: &mut [f64],
    d: f64,
    h: f64,
    rtol: f64,
    cap: f64,
    fixed: bool,
) -> Result<bool, Error> {
    let OneStep {
        mass,
        lu,
        noise,
        wt,
        rate,
        bufs: b,
        ..
    } = s;
    let n = y.len();
    // Fixed steps (convergence studies) iterate to the tolerance without giving up early.
    let maxiter: usize = if fixed { 12 } else { 5 };
    let kappa = 0.5;
    let minnrm = 100.0 * f64::EPSILON * norm_inf_div(y, wt);
    let state_mass = mass.kind == MassKind::StateDependent;
    let mut oldnrm = 0.0;
    for iter in 1..=maxiter {
        p.stats.newton_iters += 1;
        if state_mass {
            b.mstage.evaluate(p, t, y, h)?;
        }
        if !p.rhs_trial(t, y, &mut b.f, h)? {
            return Ok(false);
        }
        if state_mass {
            b.mstage.mul(mass.coordinates(), z, &mut b.rhs);
        } else {
            mass.mul(z, &mut b.rhs);
        }
        for i in 0..n {
            b.rhs[i] = h * b.f[i] - b.rhs[i];
        }
        lu.solve(&mut b.rhs);
        p.stats.solves += 1;
        for i in 0..n {
            let del = b.rhs[i];
            z[i] += del;
            y[i] += d * del;
        }
        let newnrm = norm_inf_div_max(&b.rhs, wt, y);
        if !newnrm.is_finite() {
            return Ok(false);
        }
        if newnrm <= minnrm {
            return Ok(true);
        } else if iter == 1 {
            match *rate {
                Some(r) => {
                    let errit = newnrm * r / (1.0 - r);
                    if errit <= 0.1 * kappa * rtol && newnrm <= cap * rtol {
                        b.first_iterate = true;
                        return Ok(true);
                    }
                }
                None => *rate = Some(0.0),
            }
        } else if newnrm > 0.9 * oldnrm {
            // An increment that no longer shrinks at the level of the rounding noise in the
            // residual (large cancelling stiffness forces over small inertias, as the shear
            // moments on a beam's rotations) is not divergence: the iterate is as converged
            // as the arithmetic allows. Above that level it is a failure.
            let floor = minnrm.max(STAGNATION_MARGIN * noise.increment_norm(h, wt, y));
            return Ok(newnrm <= floor);
        } else {
            let r = (0.9 * rate.unwrap_or(0.0)).max(newnrm / oldnrm);
            *rate = Some(r);
            let errit = newnrm * r / (1.0 - r);
            if errit <= kappa * rtol && newnrm <= cap * rtol {
                return Ok(true);
            } else if iter == maxiter
                || (!fixed && kappa * rtol < errit * r.powi((maxiter - iter) as i32))
            {
                return Ok(false);
            }
        }
        oldnrm = newnrm;
    }
    Ok(false)
}

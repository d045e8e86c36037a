//! Step-size control shared by the methods: the clamp of the next attempt (every implicit
//! multistep and one-step method of `ode15s`, `ode23t` and `ode23tb`), and for the trapezoidal
//! rule and TR-BDF2 the step changes after an error-test failure and after a success, as
//! `ode23t`/`ode23tb` make them.

use super::jacobian::Jacobian;
use super::mass::Mass;
use super::norms::norm_inf_div;
use super::problem::Problem;
use crate::error::Error;
use crate::system::OdeSystem;

/// `||y''||` in the weights `wt` at `(t, y)` with `F = f0` and `y' = yp`, for the initial step
/// sizes of `ode15s`, `ode23t` and `ode23tb`: a difference of `F` in `t` over a step of about
/// `sqrt(eps) |t|` (at most `absh`, the first estimate) plus `J y'`, through the mass.
pub(crate) fn second_derivative_norm<S: OdeSystem>(
    p: &mut Problem<'_, S>,
    mass: &Mass,
    jac: &Jacobian,
    (t, y): (f64, &[f64]),
    (f0, yp): (&[f64], &[f64]),
    wt: &[f64],
    absh: f64,
) -> Result<f64, Error> {
    let n = y.len();
    let tdel = (t + (f64::EPSILON.sqrt() * t.abs().max((t + absh).abs())).min(absh)) - t;
    let mut f1 = vec![0.0; n];
    p.rhs(t + tdel, y, &mut f1, absh)?;
    let mut v: Vec<f64> = (0..n).map(|i| (f1[i] - f0[i]) / tdel).collect();
    p.jac_mul_add(jac, yp, &mut v);
    mass.solve(p, &mut v);
    Ok(norm_inf_div(&v, wt))
}

/// The next attempt from a time `t`.
pub(crate) struct Attempt {
    /// The smallest step the time resolves, `16 eps |t|`.
    pub hmin: f64,
    /// The step size.
    pub absh: f64,
    /// The signed step.
    pub h: f64,
    /// Whether the attempt ends on `tf`.
    pub last: bool,
}

/// The smallest step size from `t`, `16 eps |t|` (`ode15s`'s `hmin`; shorter steps would
/// not move `t` by more than a few units in its last place) as the time can take it: steps are
/// made the difference `(t + h) - t` before they are taken, and a step size that stopped at
/// the bare `16 eps |t|` would round to a step just above it again and again.
pub(crate) fn smallest_step(t: f64) -> f64 {
    (t + 16.0 * f64::EPSILON * t.abs()) - t
}

/// Whether the `rest` of the span from `t` to `tf` may be one step under the largest step
/// `hmax`: up to a few units in the last place of the times over it, so that a rest that is
/// `hmax` but for the rounding of the times (stops `k hmax` apart summed up) is one step.
pub(crate) fn within_max(rest: f64, hmax: f64, t: f64, tf: f64) -> bool {
    rest.abs() <= hmax + 4.0 * f64::EPSILON * t.abs().max(tf.abs())
}

/// The step from `t` once a method's step reaches the end `tf` (each method has its own
/// reach: 1.1 steps in `ode15s`'s family, 1.01 in Dormand-Prince, 1.0001 in Radau IIA): to
/// `tf` itself where that is within the largest step `hmax` ([`within_max`]) or the step size
/// is `fixed`, else half the rest, so that no step exceeds `max_step`. Whether the step ends
/// on `tf`.
pub(crate) fn toward_end(t: f64, tf: f64, hmax: f64, fixed: bool) -> (f64, bool) {
    if fixed || within_max(tf - t, hmax, t, tf) {
        (tf - t, true)
    } else {
        (0.5 * (tf - t), false)
    }
}

/// The attempt from `t` with step size `absh`: clamped to `[hmin, hmax]` (or the fixed step),
/// and stretched or cut to end on `tf` when `tf` is within 1.1 of it; where that stretch would
/// exceed `hmax` ([`within_max`]), the rest of the span is taken in two halves instead, so
/// that no step exceeds `max_step` (`ode15s` stretches by up to a tenth past it).
pub(crate) fn attempt(t: f64, tf: f64, absh: f64, hmax: f64, fixed: Option<f64>) -> Attempt {
    let hmin = smallest_step(t);
    let mut absh = hmax.min(hmin.max(absh));
    if let Some(hf) = fixed {
        absh = hf;
    }
    let mut h = absh;
    let mut last = false;
    let rest = (tf - t).abs();
    if 1.1 * absh >= rest {
        (h, last) = toward_end(t, tf, hmax, fixed.is_some());
        absh = h.abs();
    }
    Attempt {
        hmin,
        absh,
        h,
        last,
    }
}

/// Scales the scaled derivatives `z = h y'` to a new step size, `ratio` times the old.
pub(crate) fn rescale(z: &mut [f64], ratio: f64) {
    z.iter_mut().for_each(|v| *v *= ratio);
}

/// The step size after an error-test failure with error `err` (in units of `rtol`, a method
/// whose error goes as `h^(1/pow)`): `0.7 (rtol/err)^pow` of it, at least a tenth and `hmin`;
/// the step-size underflow error at `hmin`.
pub(crate) fn after_rejection<S: OdeSystem>(
    p: &Problem<'_, S>,
    t: f64,
    absh: f64,
    hmin: f64,
    err: f64,
    rtol: f64,
    pow: f64,
) -> Result<f64, Error> {
    if absh <= hmin {
        return Err(p.too_small(t, absh));
    }
    Ok((absh * 0.1_f64.max(0.7 * (rtol / err).powf(pow))).max(hmin))
}

/// After a successful step with error `err`: the step grows or shrinks by `0.7 (rtol/err)^pow`
/// within `[0.2, 5]` and up to `hmax`, unless that is within 20 % of the step. Whether the step
/// size changed.
pub(crate) fn after_success(err: f64, rtol: f64, pow: f64, hmax: f64, absh: &mut f64) -> bool {
    let q = (err / rtol).powf(pow);
    let mut ratio = hmax / *absh;
    if 0.7 < q * ratio {
        ratio = 0.7 / q;
    }
    ratio = ratio.clamp(0.2, 5.0);
    if (ratio - 1.0).abs() > 0.2 {
        *absh *= ratio;
        true
    } else {
        false
    }
}

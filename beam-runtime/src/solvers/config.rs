//! The validated configuration of a run: the options checked against the system and the span,
//! in the form the methods read them.

use super::control::smallest_step;
use super::options::{AbsTol, Options};
use crate::error::{Error, Time};

/// Validated options of one run.
#[derive(Clone, Debug)]
pub(crate) struct Config {
    pub t0: f64,
    pub tf: f64,
    pub rtol: f64,
    pub atol: Vec<f64>,
    pub hmax: f64,
    pub h0: Option<f64>,
    pub max_order: usize,
    pub max_steps: usize,
    pub max_wall_time: Option<std::time::Duration>,
    pub output_times: Option<Vec<f64>>,
    /// Fixed step size (testing mode): every step is accepted, no step size control.
    pub fixed_step: Option<f64>,
    pub stability_detection: bool,
    pub proportional_tolerance: bool,
    pub propagated_estimate: bool,
    pub rounding_floor: bool,
}

impl Config {
    /// The configuration a second-order one-step method (trapezoidal rule, TR-BDF2) controls
    /// its local error with: with [`Options::proportional_tolerance`], below rtol 1e-3 the
    /// tolerances are tightened to `rtol_loc = 10^1.5 rtol^1.5` (atol by the same factor).
    /// Local errors of `rtol_loc` on steps `h ~ rtol_loc^(1/3)` add up to a global error of
    /// order `h^2 ~ rtol_loc^(2/3) ~ rtol`; the anchor leaves rtol 1e-3 itself unchanged.
    pub(crate) fn second_order_local(&self) -> Config {
        let mut c = self.clone();
        if self.proportional_tolerance && self.fixed_step.is_none() {
            let local = self.rtol.min(10f64.powf(1.5) * self.rtol.powf(1.5));
            let local = local.max(100.0 * f64::EPSILON);
            let scale = local / self.rtol;
            c.rtol = local;
            c.atol.iter_mut().for_each(|a| *a *= scale);
        }
        c
    }
}

fn invalid(field: &'static str, reason: impl Into<String>) -> Error {
    Error::InvalidInput {
        field,
        reason: reason.into(),
    }
}

/// Checks the arguments of an integration and turns them into a [`Config`].
pub(crate) fn validate(
    n: usize,
    t0: f64,
    tf: f64,
    y0: &[f64],
    options: &Options,
) -> Result<Config, Error> {
    if !t0.is_finite() {
        return Err(invalid("t0", format!("initial time {t0} is not finite")));
    }
    if !tf.is_finite() {
        return Err(invalid("tf", format!("final time {tf} is not finite")));
    }
    if tf <= t0 {
        return Err(invalid(
            "tf",
            format!(
                "the span [{}, {}] is empty or reversed (only forward integration)",
                Time(t0),
                Time(tf)
            ),
        ));
    }
    if !(tf - t0).is_finite() {
        return Err(invalid(
            "tf",
            format!("the length of the span [{t0:?}, {tf:?}] overflows"),
        ));
    }
    // The smallest step the time resolves anywhere on the span, at its end of larger size:
    // a shorter largest step would leave the time where it is.
    let resolution = smallest_step(t0).max(smallest_step(tf));
    if tf - t0 < resolution {
        return Err(invalid(
            "tf",
            format!(
                "the span [{t0:?}, {tf:?}] is shorter than the smallest step the methods take \
                 there, {resolution:e} (16 eps |t|, the resolution of the time)"
            ),
        ));
    }
    if n == 0 {
        return Err(invalid("y0", "the system has no state"));
    }
    if y0.len() != n {
        return Err(invalid(
            "y0",
            format!("length {} differs from the system size {n}", y0.len()),
        ));
    }
    if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
        return Err(invalid("y0", format!("component {i} is {}", y0[i])));
    }
    let rtol = options.rtol;
    if !(rtol.is_finite() && rtol > 0.0) {
        return Err(invalid(
            "rtol",
            format!("{rtol} is not a positive finite number"),
        ));
    }
    if rtol >= 1.0 {
        return Err(invalid("rtol", format!("{rtol} is not below 1")));
    }
    // MATLAB raises tolerances below 100 eps to 100 eps.
    let rtol = rtol.max(100.0 * f64::EPSILON);
    let atol = match &options.atol {
        AbsTol::Scalar(a) => vec![*a; n],
        AbsTol::Vector(v) => {
            if v.len() != n {
                return Err(invalid(
                    "atol",
                    format!("length {} differs from the system size {n}", v.len()),
                ));
            }
            v.clone()
        }
    };
    if let Some(i) = atol.iter().position(|a| !(a.is_finite() && *a > 0.0)) {
        let which = match &options.atol {
            AbsTol::Scalar(_) => String::new(),
            AbsTol::Vector(_) => format!("component {i} "),
        };
        return Err(invalid(
            "atol",
            format!("{which}is {}, not a positive finite number", atol[i]),
        ));
    }
    let span = tf - t0;
    let hmax = match options.max_step {
        None => (0.1 * span).max(resolution).min(span),
        Some(h) if h.is_finite() && h > 0.0 && h < resolution => {
            return Err(invalid(
                "max_step",
                format!(
                    "{h:e} is below the smallest step the methods take on the span [{t0:?}, \
                     {tf:?}], {resolution:e} (16 eps |t|, the resolution of the time there)"
                ),
            ))
        }
        Some(h) if h.is_finite() && h > 0.0 => h.min(span),
        Some(h) => {
            return Err(invalid(
                "max_step",
                format!("{h} is not a positive finite number"),
            ))
        }
    };
    let h0 = match options.initial_step {
        None => None,
        Some(h) if h.is_finite() && h > 0.0 => Some(h.min(span)),
        Some(h) => {
            return Err(invalid(
                "initial_step",
                format!("{h} is not a positive finite number"),
            ))
        }
    };
    if !(1..=5).contains(&options.max_order) {
        return Err(invalid(
            "max_order",
            format!("{} is not in 1..=5", options.max_order),
        ));
    }
    if options.max_steps == 0 {
        return Err(invalid("max_steps", "must be at least 1"));
    }
    if let Some(ts) = &options.output_times {
        if ts.is_empty() {
            return Err(invalid("output_times", "no output time given"));
        }
        for (i, &t) in ts.iter().enumerate() {
            if !t.is_finite() || t < t0 || t > tf {
                return Err(invalid(
                    "output_times",
                    format!(
                        "time {} (index {i}) is outside the span [{}, {}]",
                        Time(t),
                        Time(t0),
                        Time(tf)
                    ),
                ));
            }
            if i > 0 && t <= ts[i - 1] {
                return Err(invalid(
                    "output_times",
                    format!("times are not strictly increasing at index {i} ({t})"),
                ));
            }
        }
    }
    Ok(Config {
        t0,
        tf,
        rtol,
        atol,
        hmax,
        h0,
        max_order: options.max_order,
        max_steps: options.max_steps,
        max_wall_time: options.max_wall_time,
        output_times: options.output_times.clone(),
        fixed_step: None,
        stability_detection: options.stability_detection,
        proportional_tolerance: options.proportional_tolerance,
        propagated_estimate: options.propagated_estimate,
        rounding_floor: options.rounding_floor,
    })
}

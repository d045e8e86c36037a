//! Explicit Dormand-Prince 5(4) as Hairer's `DOPRI5` (and MATLAB's `ode45`).
//!
//! J. R. Dormand, P. J. Prince, *A family of embedded Runge-Kutta formulae*, J. Comput. Appl.
//! Math. 6 (1980) 19-26; E. Hairer, S. P. Norsett, G. Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., Springer 1993, Section II.5 (code `DOPRI5`).
//!
//! Seven stages with the first-same-as-last property, local extrapolation (the 5th-order result
//! is propagated), an RMS error norm with `sk = atol + rtol max(|y|, |ynew|)`, the PI step-size
//! controller of `DOPRI5` (`beta = 0.04`, factors in `[0.2, 10]`, safety 0.9) and the
//! 4th-order dense output of Dormand and Prince (Shampine's coefficients). With a constant mass
//! matrix the stages solve `M k = F` with one factorization of `M`; with a state-dependent one
//! `M` is evaluated and factorized at every stage. Meant as the explicit contrast: on stiff
//! problems its step size is bounded by stability and the step cap ends the run.

use super::config::Config;
use super::control::{smallest_step, toward_end};
use super::mass::Mass;
use super::problem::Problem;
use super::stepper::{current_point, Change, Scheme};
use crate::error::Error;
use crate::system::{MassKind, OdeSystem};

/// The step-size control of `DOPRI5`: safety factor, bounds of the step-size ratio (as
/// `1/FAC1` and `1/FAC2` of the error factor) and the PI exponent.
const SAFE: f64 = 0.9;
const FAC1: f64 = 0.2;
const FAC2: f64 = 10.0;
const BETA: f64 = 0.04;

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// `k = M(t, y)^-1 F(t, y)`; with `trial` (a stage of an attempt), `Ok(false)` when `F` is
/// not finite there (see `Problem::rhs_trial`).
fn deriv<S: OdeSystem>(
    p: &mut Problem<'_, S>,
    mass: &mut Mass,
    (t, y, h): (f64, &[f64], f64),
    k: &mut [f64],
    trial: bool,
) -> Result<bool, Error> {
    if trial {
        if !p.rhs_trial(t, y, k, h)? {
            return Ok(false);
        }
    } else {
        p.rhs(t, y, k, h)?;
    }
    if mass.kind == MassKind::StateDependent {
        mass.evaluate(p, t, y, h)?;
        mass.factor(p, t)?;
    }
    mass.solve(p, k);
    Ok(true)
}

/// The state of a Dormand-Prince integration between steps.
pub(crate) struct Dopri5 {
    n: usize,
    cfg: Config,
    mass: Mass,
    x: f64,
    y: Vec<f64>,
    k: Vec<Vec<f64>>,
    ys: Vec<f64>,
    y1: Vec<f64>,
    /// The dense output's coefficients of the last step, its start and size.
    rc: [Vec<f64>; 5],
    xold: f64,
    hlast: f64,
    h: f64,
    facold: f64,
    reject: bool,
    last: bool,
    /// How the system changed since the last step.
    change: Change,
}

impl Dopri5 {
    /// The set-up at `(t0, y0)`: the first stage and the initial step size.
    pub(crate) fn new<S: OdeSystem>(
        p: &mut Problem<'_, S>,
        cfg: &Config,
        y0: &[f64],
    ) -> Result<Self, Error> {
        let (t0, hmax) = (cfg.t0, cfg.hmax);
        let n = p.n;
        let rtol = cfg.rtol;
        let atol = &cfg.atol;
        let fixed = cfg.fixed_step;

        let mut mass = Mass::setup(p, t0, y0)?;
        let x = t0;
        let y = y0.to_vec();
        let mut k: Vec<Vec<f64>> = (0..7).map(|_| vec![0.0; n]).collect();
        let mut ys = vec![0.0; n];
        deriv(p, &mut mass, (x, &y, 0.0), &mut k[0], false)?;

        let h = if let Some(hf) = fixed {
            hf
        } else if let Some(h0) = cfg.h0 {
            h0.min(hmax)
        } else {
            let mut dnf = 0.0;
            let mut dny = 0.0;
            for i in 0..n {
                let s = atol[i] + rtol * y[i].abs();
                dnf += (k[0][i] / s).powi(2);
                dny += (y[i] / s).powi(2);
            }
            let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
                1e-6
            } else {
                (dny / dnf).sqrt() * 0.01
            };
            h = h.min(hmax);
            for i in 0..n {
                ys[i] = y[i] + h * k[0][i];
            }
            let (head, tail) = k.split_at_mut(1);
            deriv(p, &mut mass, (x + h, &ys, h), &mut tail[0], false)?;
            let mut der2 = 0.0;
            for i in 0..n {
                let s = atol[i] + rtol * y[i].abs();
                der2 += ((tail[0][i] - head[0][i]) / s).powi(2);
            }
            let der2 = der2.sqrt() / h;
            let der12 = der2.abs().max(dnf.sqrt());
            let h1 = if der12 <= 1e-15 {
                1e-6_f64.max(h.abs() * 1e-3)
            } else {
                (0.01 / der12).powf(0.2)
            };
            (100.0 * h.abs()).min(h1).min(hmax)
        };
        // The initial guess (the user's or the estimate) is raised to the smallest step from
        // `t0`: far from the origin of time a guess below it would end the run before a step.
        let h = if fixed.is_none() {
            h.max(smallest_step(t0)).min(hmax).min(cfg.tf - t0)
        } else {
            h
        };
        let v = || vec![0.0; n];
        Ok(Dopri5 {
            n,
            cfg: cfg.clone(),
            mass,
            x,
            y,
            k,
            ys,
            y1: v(),
            rc: [v(), v(), v(), v(), v()],
            xold: x,
            hlast: h,
            h,
            facold: 1e-4,
            reject: false,
            last: false,
            change: Change::None,
        })
    }
}

impl Scheme for Dopri5 {
    fn step<S: OdeSystem>(&mut self, p: &mut Problem<'_, S>) -> Result<(), Error> {
        let n = self.n;
        let Dopri5 {
            cfg,
            mass,
            y,
            k,
            ys,
            y1,
            rc,
            ..
        } = self;
        if std::mem::take(&mut self.change) != Change::None {
            // The system changed: its mass and the first stage at the current point.
            mass.refresh(p, self.x, y)?;
            deriv(p, mass, (self.x, y, 0.0), &mut k[0], false)?;
        }
        let (tf, hmax) = (cfg.tf, cfg.hmax);
        let rtol = cfg.rtol;
        let atol = &cfg.atol;
        let fixed = cfg.fixed_step;
        let expo1 = 0.2 - BETA * 0.75;
        let facc1 = 1.0 / FAC1;
        let facc2 = 1.0 / FAC2;
        let sk = |i: usize, a: f64, b: f64| atol[i] + rtol * a.abs().max(b.abs());
        let (mut x, mut h) = (self.x, self.h);
        let (mut facold, mut reject, mut last) = (self.facold, self.reject, self.last);
        loop {
            p.check_budget(cfg, x, h)?;
            if 0.1 * h.abs() <= x.abs() * f64::EPSILON {
                return Err(p.too_small(x, h));
            }
            if x + 1.01 * h - tf > 0.0 {
                (h, last) = toward_end(x, tf, hmax, fixed.is_some());
                if !last {
                    h = (x + h) - x;
                }
            } else {
                // The step the time can take: far from the origin of time `x + h` rounds by
                // up to half a unit in the last place of `x`.
                h = (x + h) - x;
            }
            let mut defined = true;
            for s in 1..7 {
                for i in 0..n {
                    let mut acc = 0.0;
                    for j in 0..s {
                        acc += A[s][j] * k[j][i];
                    }
                    ys[i] = y[i] + h * acc;
                }
                if s == 6 {
                    y1.copy_from_slice(ys);
                }
                let ts = if s == 6 && last { tf } else { x + C[s] * h };
                let (_, tail) = k.split_at_mut(s);
                if !deriv(p, mass, (ts, ys, h), &mut tail[0], true)? {
                    if fixed.is_some() {
                        return Err(p.undefined(x, h));
                    }
                    defined = false;
                    break;
                }
            }
            let err = if defined {
                let mut err = 0.0;
                for i in 0..n {
                    let mut e = 0.0;
                    for (s, es) in E.iter().enumerate() {
                        e += es * k[s][i];
                    }
                    err += (h * e / sk(i, y[i], y1[i])).powi(2);
                }
                (err / n as f64).sqrt()
            } else {
                // F undefined at a stage: the step is rejected as too long.
                f64::INFINITY
            };
            if defined && !err.is_finite() {
                return Err(p.non_finite("error estimate", x, h));
            }
            let fac11 = err.powf(expo1);
            let fac = (fac11 / facold.powf(BETA) / SAFE).clamp(facc2, facc1);
            let mut hnew = h / fac;
            if err <= 1.0 || fixed.is_some() {
                facold = err.max(1e-4);
                p.stats.steps += 1;
                // Dense output coefficients.
                for i in 0..n {
                    let ydiff = y1[i] - y[i];
                    let bspl = h * k[0][i] - ydiff;
                    rc[0][i] = y[i];
                    rc[1][i] = ydiff;
                    rc[2][i] = bspl;
                    rc[3][i] = ydiff - h * k[6][i] - bspl;
                    let mut d = 0.0;
                    for (s, ds) in D.iter().enumerate() {
                        d += ds * k[s][i];
                    }
                    rc[4][i] = h * d;
                }
                self.xold = x;
                self.hlast = h;
                x = if last { tf } else { x + h };
                y.copy_from_slice(y1);
                k.swap(0, 6);
                // The next step size (unused when the run has ended).
                if let Some(hf) = fixed {
                    hnew = hf;
                }
                if hnew.abs() > hmax {
                    hnew = hmax;
                }
                if reject {
                    hnew = hnew.abs().min(h.abs());
                }
                reject = false;
                h = hnew;
                break;
            } else {
                hnew = h / facc1.min(fac11 / SAFE);
                reject = true;
                last = false;
                p.stats.failed += 1;
            }
            h = hnew;
        }
        (self.x, self.h) = (x, h);
        (self.facold, self.reject, self.last) = (facold, reject, last);
        Ok(())
    }

    current_point!(x, y, xold);

    fn interpolate(&self, ti: f64, yi: &mut [f64]) {
        // The 4th-order dense output of Dormand and Prince.
        let r = &self.rc;
        let th = (ti - self.xold) / self.hlast;
        let th1 = 1.0 - th;
        for i in 0..yi.len() {
            yi[i] = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
        }
    }

    fn set_end(&mut self, tf: f64) {
        self.cfg.tf = tf;
        self.last = false;
    }
}

//! Radau IIA of order 5 as Hairer & Wanner's `RADAU5`.
//!
//! E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II. Stiff and
//! Differential-Algebraic Problems*, 2nd ed., Springer 1996, Section IV.8.
//!
//! The three-stage collocation method is solved in the variables `W = T^-1 Z` that
//! block-diagonalize `A^-1`, so that the simplified Newton iteration needs one real LU of
//! `(gamma/h) M - J` and one complex LU of `((alpha + i beta)/h) M - J` per step size. The
//! iteration starts from the extrapolated collocation polynomial of the previous step and stops by
//! the Hairer-Wanner criterion `eta ||dW|| <= kappa_newt` with `eta = Theta / (1 - Theta)` from
//! the observed contraction `Theta`; a predicted failure shortens the step at once. The error
//! estimate `(gamma/h M - J)^-1 (F(t, y) + M (e1 Z1 + e2 Z2 + e3 Z3)/h)` is filtered through the
//! real iteration matrix (and after a rejected first step evaluated once more at the estimate),
//! which keeps it bounded for stiff components. The step size uses Gustafsson's predictive
//! controller. Tolerances are transformed as in `RADAU5` (`rtol' = 0.1 rtol^(2/3)`), which makes
//! the code usable down to `rtol = 1e-12` for reference solutions. Dense output is the
//! collocation polynomial. A state-dependent mass matrix is evaluated at each stage in the
//! residual and frozen at the step's start in the iteration matrices.
//!
//! Two departures from `RADAU5`. Where the velocities' weights are floored at the rounding
//! noise a step puts into a second-order system's velocities (the `noise` module; not with
//! fixed steps), a Newton increment from the second on whose stage increments `T dW` are all
//! within ten times that noise of their scales counts as converged, whatever its contraction, as an increment that stops
//! shrinking there does in the trapezoidal rule and TR-BDF2: it is at most a tenth of the error
//! test's tolerance, and the iteration has converged as far as the arithmetic allows (`RADAU5`
//! fails it, halves the step and takes a new Jacobian, again and again). And the step proposed
//! after an accepted step ends on `tf` when it is within 0.01 % of it, as `RADAU5` does for the
//! first step only. Otherwise, where steps of the largest size divide
//! the span, their sum can fall a rounding error short of `tf` and leave a last step below the
//! smallest step size, which ends the run with "step size too small" (209 of the 798 spans of
//! `tests/solvers.rs::steps_of_a_tenth_of_the_span_end_on_tf` did).

use nalgebra::DMatrix;

use super::config::Config;
use super::control::{smallest_step, toward_end};
use super::jacobian::Jacobian;
use super::mass::{Mass, MassStore};
use super::newton::{ComplexNewton, NewtonMatrix};
use super::noise::{AccelNoise, STAGNATION_MARGIN};
use super::problem::Problem;
use super::stepper::{current_point, Change, Scheme};
use crate::error::Error;
use crate::system::{MassKind, OdeSystem};

const T11: f64 = 9.123_239_487_089_294_279_2e-2;
const T12: f64 = -0.141_255_295_020_954_208_43;
const T13: f64 = -3.002_919_410_514_742_449_2e-2;
const T21: f64 = 0.241_717_932_707_107_018_96;
const T22: f64 = 0.204_129_352_293_799_931_99;
const T23: f64 = 0.382_942_112_757_261_937_79;
const T31: f64 = 0.966_048_182_615_092_936_19;
const TI11: f64 = 4.325_579_890_063_155_351_0;
const TI12: f64 = 0.339_199_251_815_809_869_54;
const TI13: f64 = 0.541_770_539_935_874_871_19;
const TI21: f64 = -4.178_718_591_551_904_727_3;
const TI22: f64 = -0.327_682_820_761_062_387_08;
const TI23: f64 = 0.476_623_554_500_550_451_96;
const TI31: f64 = -0.502_872_634_945_786_875_95;
const TI32: f64 = 2.571_926_949_855_605_429_2;
const TI33: f64 = -0.596_039_204_828_224_924_97;

/// The shortest step attempted: below it the complex iteration matrix overflows (see its
/// factorization in `step`). Only near `t = 0`, where the resolution of the time does not
/// bound the step, can a step get there, after the error test has failed again and again.
const TINY_STEP: f64 = 1e-150;

/// Whether the increments `dw` of the transformed stage variables, taken back to the stages
/// (`dZ = T dW`), are all within `level` of the scales `scal`.
fn stage_increment_within(dw: &[Vec<f64>; 3], scal: &[f64], level: f64) -> bool {
    (0..scal.len()).all(|i| {
        let (f1, f2, f3) = (dw[0][i], dw[1][i], dw[2][i]);
        let dz = [
            T11 * f1 + T12 * f2 + T13 * f3,
            T21 * f1 + T22 * f2 + T23 * f3,
            T31 * f1 + f2,
        ];
        dz.iter().all(|d| d.abs() <= level * scal[i])
    })
}

/// Method constants (Hairer & Wanner's `RADAU5` set-up).
struct Consts {
    c1: f64,
    c2: f64,
    c1m1: f64,
    c2m1: f64,
    c1mc2: f64,
    dd: [f64; 3],
    u1: f64,
    alph: f64,
    beta: f64,
}

impl Consts {
    fn new() -> Self {
        let sq6 = 6.0_f64.sqrt();
        let c1 = (4.0 - sq6) / 10.0;
        let c2 = (4.0 + sq6) / 10.0;
        let cbrt81 = 81.0_f64.cbrt();
        let cbrt9 = 9.0_f64.cbrt();
        let u1 = (6.0 + cbrt81 - cbrt9) / 30.0;
        let alph = (12.0 - cbrt81 + cbrt9) / 60.0;
        let beta = (cbrt81 + cbrt9) * 3.0_f64.sqrt() / 60.0;
        let cno = alph * alph + beta * beta;
        Consts {
            c1,
            c2,
            c1m1: c1 - 1.0,
            c2m1: c2 - 1.0,
            c1mc2: c1 - c2,
            dd: [
                -(13.0 + 7.0 * sq6) / 3.0,
                (-13.0 + 7.0 * sq6) / 3.0,
                -1.0 / 3.0,
            ],
            u1: 1.0 / u1,
            alph: alph / cno,
            beta: beta / cno,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Next {
    Jacobian,
    Decompose,
    Step,
}

fn rms(v: &[f64], scal: &[f64]) -> f64 {
    let s: f64 = v.iter().zip(scal).map(|(a, b)| (a / b) * (a / b)).sum();
    (s / v.len() as f64).sqrt()
}

/// The error estimate `rms(v / scal)` floored at 1e-10 as in `RADAU5`, a NaN kept (`f64::max`
/// would turn it into the floor, and the step be accepted on it).
fn estimate(v: &[f64], scal: &[f64]) -> f64 {
    let e = rms(v, scal);
    if e.is_nan() {
        e
    } else {
        e.max(1e-10)
    }
}

/// The state of a Radau IIA integration between steps.
pub(crate) struct Radau5 {
    n: usize,
    k: Consts,
    cfg: Config,
    /// The transformed tolerances of `RADAU5`.
    rtol: f64,
    atol: Vec<f64>,
    nit: usize,
    fnewt: f64,
    cfac: f64,
    x: f64,
    /// The start of the last accepted step.
    x_old: f64,
    y: Vec<f64>,
    fx: Vec<f64>,
    mass: Mass,
    state_mass: bool,
    mcurrent: bool,
    scal: Vec<f64>,
    h: f64,
    last: bool,
    jac: Jacobian,
    noise: AccelNoise,
    e1: NewtonMatrix<f64>,
    e2: ComplexNewton,
    mstage: MassStore,
    z: [Vec<f64>; 3],
    w: [Vec<f64>; 3],
    fs: [Vec<f64>; 3],
    dw: [Vec<f64>; 3],
    cont: [Vec<f64>; 4],
    ystage: Vec<f64>,
    tmp: Vec<f64>,
    tmp2: Vec<f64>,
    first: bool,
    reject: bool,
    caljac: bool,
    nsing: usize,
    faccon: f64,
    theta: f64,
    hold: f64,
    hacc: f64,
    erracc: f64,
    naccpt: usize,
    fac1: f64,
    hnew: f64,
    next: Next,
    /// Whether the step-size decision after the last accepted step is still to be made (at the
    /// start of the next step, with `F` at the new point).
    pending: bool,
    /// How the system changed since the last step.
    change: Change,
}

const THET: f64 = 0.001;
const SAFE: f64 = 0.9;
const FACL: f64 = 5.0;
const FACR: f64 = 1.0 / 8.0;
const QUOT1: f64 = 1.0;
const QUOT2: f64 = 1.2;

impl Radau5 {
    /// The set-up at `(t0, y0)`: the transformed tolerances, the initial step size and the
    /// first Jacobian.
    pub(crate) fn new<S: OdeSystem>(
        p: &mut Problem<'_, S>,
        cfg: &Config,
        y0: &[f64],
    ) -> Result<Self, Error> {
        let n = p.n;
        let (t0, tf) = (cfg.t0, cfg.tf);
        let fixed = cfg.fixed_step;
        let eps = f64::EPSILON;
        // Tolerance transformation of RADAU5.
        let rtol = 0.1 * cfg.rtol.powf(2.0 / 3.0);
        let atol: Vec<f64> = cfg.atol.iter().map(|a| rtol * a / cfg.rtol).collect();
        // Fixed steps (convergence studies) may need more iterations from a poor Jacobian.
        let nit: usize = if fixed.is_some() { 30 } else { 7 };
        let fnewt = (10.0 * eps / rtol).max(0.03_f64.min(rtol.sqrt()));
        let cfac = SAFE * (1 + 2 * nit) as f64;
        let hmaxn = cfg.hmax;

        let x = t0;
        let y = y0.to_vec();
        let mut fx = vec![0.0; n];
        p.rhs(x, &y, &mut fx, 0.0)?;
        let mass = Mass::setup(p, t0, y0)?;
        let state_mass = mass.kind == MassKind::StateDependent;
        let scal: Vec<f64> = (0..n).map(|i| atol[i] + rtol * y[i].abs()).collect();

        let mut h = if let Some(hf) = fixed {
            hf
        } else if let Some(h0) = cfg.h0 {
            h0.min(hmaxn)
        } else {
            let mut yp = fx.clone();
            mass.solve(p, &mut yp);
            let d0 = rms(&y, &scal);
            let d1 = rms(&yp, &scal);
            let h0 = if d0 < 1e-5 || d1 < 1e-5 {
                1e-6
            } else {
                0.01 * d0 / d1
            };
            h0.min(hmaxn).min(tf - t0)
        };
        // The initial guess (the user's or the estimate) is raised to the smallest step from
        // `t0`: far from the origin of time a guess below it would end the run before a step.
        if fixed.is_none() {
            h = h.max(smallest_step(t0)).min(hmaxn).min(tf - t0);
        }
        let mut last = false;
        if x + h * 1.0001 >= tf {
            (h, last) = toward_end(x, tf, hmaxn, fixed.is_some());
        }

        let mut jac = Jacobian::for_system(&*p.sys);
        p.jacobian(x, &y, &fx, &mut jac, h)?;
        let mut noise = AccelNoise::new(&*p.sys, &mass, cfg.rounding_floor && fixed.is_none());
        noise.update(p, &jac, &y, &mass);
        let e1 = NewtonMatrix::<f64>::new(&*p.sys, mass.matrix(), &jac, p.stats.jacobians);
        let e2 = ComplexNewton::new(&*p.sys, mass.matrix(), &jac, p.stats.jacobians);
        let mstage = if state_mass {
            mass.stage()
        } else {
            MassStore::Dense(DMatrix::zeros(0, 0))
        };
        let v = || vec![0.0; n];
        Ok(Radau5 {
            n,
            k: Consts::new(),
            cfg: cfg.clone(),
            rtol,
            atol,
            nit,
            fnewt,
            cfac,
            x,
            x_old: x,
            y,
            fx,
            mass,
            state_mass,
            mcurrent: true,
            scal,
            h,
            last,
            jac,
            noise,
            e1,
            e2,
            mstage,
            z: [v(), v(), v()],
            w: [v(), v(), v()],
            fs: [v(), v(), v()],
            dw: [v(), v(), v()],
            cont: [v(), v(), v(), v()],
            ystage: v(),
            tmp: v(),
            tmp2: v(),
            first: true,
            reject: false,
            // The Jacobian of the first step is formed above, with the iteration matrices'
            // layout.
            caljac: true,
            nsing: 0,
            faccon: 1.0,
            theta: THET,
            hold: h,
            hacc: h,
            erracc: 1e-2,
            naccpt: 0,
            fac1: 0.0,
            hnew: h,
            next: Next::Decompose,
            pending: false,
            change: Change::None,
        })
    }
}

impl Scheme for Radau5 {
    fn step<S: OdeSystem>(&mut self, p: &mut Problem<'_, S>) -> Result<(), Error> {
        let n = self.n;
        let (tf, fixed, hmaxn) = (self.cfg.tf, self.cfg.fixed_step, self.cfg.hmax);
        // Whether Newton increments at the rounding noise count as converged: only where the
        // weights are floored at it (never with fixed steps, which no error test checks).
        let floored = self.noise.floors();
        let (rtol, nit, fnewt, cfac, state_mass) =
            (self.rtol, self.nit, self.fnewt, self.cfac, self.state_mass);
        let eps = f64::EPSILON;
        let (thet, safe, facl, facr, quot1, quot2) = (THET, SAFE, FACL, FACR, QUOT1, QUOT2);
        let mut x = self.x;
        let mut mcurrent = self.mcurrent;
        let mut h = self.h;
        let mut last = self.last;
        let mut first = self.first;
        let mut reject = self.reject;
        let mut caljac = self.caljac;
        let mut nsing = self.nsing;
        let mut faccon = self.faccon;
        let mut theta = self.theta;
        let mut hold = self.hold;
        let mut hacc = self.hacc;
        let mut erracc = self.erracc;
        let mut naccpt = self.naccpt;
        let mut fac1 = self.fac1;
        let mut hnew = self.hnew;
        let mut next = self.next;
        let Radau5 {
            k,
            cfg,
            atol,
            y,
            fx,
            mass,
            scal,
            jac,
            noise,
            e1,
            e2,
            mstage,
            z,
            w,
            fs,
            dw,
            cont,
            ystage,
            tmp,
            tmp2,
            ..
        } = self;

        if self.pending {
            // The step size after the last accepted step, with F at the new point.
            self.pending = false;
            // After a change of the system F at the new point is the changed system's, which
            // the refresh below evaluates.
            if self.change == Change::None {
                p.rhs(x, y, fx, h)?;
            }
            if let Some(hf) = fixed {
                h = hf;
                if x + h * (1.0 + 1e-8) >= tf {
                    h = tf - x;
                    last = true;
                }
                next = if theta <= thet {
                    Next::Decompose
                } else {
                    Next::Jacobian
                };
                if !last && next == Next::Decompose {
                    next = Next::Step;
                }
                reject = false;
            } else {
                hnew = hnew.abs().min(hmaxn);
                if reject {
                    hnew = hnew.min(h);
                }
                reject = false;
                let mut keep = false;
                // Within 0.01 % of `tf` the step ends there: a step that would stop short by
                // rounding (`hmax` dividing the span) would leave a remainder below the
                // smallest step.
                if x + hnew / quot1 * 1.0001 >= tf {
                    (h, last) = toward_end(x, tf, hmaxn, false);
                } else {
                    let qt = hnew / h;
                    if theta <= thet && (quot1..=quot2).contains(&qt) {
                        next = Next::Step;
                        keep = true;
                    } else {
                        h = hnew;
                    }
                }
                if !keep {
                    next = if theta <= thet {
                        Next::Decompose
                    } else {
                        Next::Jacobian
                    };
                }
            }
        }
        let change = std::mem::take(&mut self.change);
        if change != Change::None {
            // The system changed: its mass, F and Jacobian at the current point, and new
            // iteration matrices. After a jump the next step is a first one: no extrapolation
            // of the last collocation polynomial (the former system's), the first step's error
            // estimate and rejection, and no predictive control from the errors before it.
            if change == Change::Restart {
                first = true;
                naccpt = 0;
            }
            mass.refresh(p, x, y)?;
            mcurrent = true;
            p.rhs(x, y, fx, h)?;
            // The iteration matrices' layout follows the new mass and Jacobian (a coupling the
            // change introduced widens their band).
            p.jacobian(x, y, fx, jac, h)?;
            noise.update(p, jac, y, mass);
            *e1 = NewtonMatrix::<f64>::new(&*p.sys, mass.matrix(), jac, p.stats.jacobians);
            *e2 = ComplexNewton::new(&*p.sys, mass.matrix(), jac, p.stats.jacobians);
            caljac = true;
            next = Next::Decompose;
        }

        loop {
            match next {
                Next::Jacobian => {
                    p.jacobian(x, y, fx, jac, h)?;
                    noise.update(p, jac, y, mass);
                    caljac = true;
                    mass.make_current(p, (x, y, h), &mut mcurrent)?;
                    next = Next::Decompose;
                    continue;
                }
                Next::Decompose => {
                    // Near t = 0 no resolution of the time bounds the step from below, and
                    // the complex iteration matrix, whose pivots are compared by their
                    // squared modulus, overflows where `1 / h` is of the order of 1e150: a
                    // step that short is too small, not a matrix singular.
                    if h.abs() < TINY_STEP {
                        return Err(p.too_small(x, h));
                    }
                    mass.make_current(p, (x, y, h), &mut mcurrent)?;
                    fac1 = k.u1 / h;
                    let alphn = k.alph / h;
                    let betan = k.beta / h;
                    p.stats.lus += 2;
                    let jc = p.stats.jacobians;
                    let ok = e1.factor(jc, mass.matrix(), fac1, jac, 1.0)
                        && e2.factor(jc, mass.matrix(), alphn, betan, jac);
                    if !ok {
                        nsing += 1;
                        if nsing >= 5 || fixed.is_some() {
                            return Err(p.singular("iteration matrix", x));
                        }
                        // As the other methods count it: a step whose iteration could not run.
                        p.stats.failed += 1;
                        p.stats.newton_failures += 1;
                        h *= 0.5;
                        reject = true;
                        last = false;
                        continue;
                    }
                    next = Next::Step;
                    continue;
                }
                Next::Step => {}
            }

            // One step attempt.
            p.check_budget(cfg, x, h)?;
            // The last step ends on `tf` exactly, however short the remainder.
            if !last && 0.1 * h.abs() <= x.abs() * eps {
                return Err(p.too_small(x, h));
            }
            // Scales of this attempt: the velocities' floored at the rounding noise of a step h
            // (the scales are absolute, the error test `rms(err / scal) <= 1`).
            for i in 0..n {
                scal[i] = atol[i] + rtol * y[i].abs();
            }
            noise.floor_weights(scal, h, 1.0);
            // The step the time can take: far from the origin of time `x + h` rounds by up to
            // half a unit in the last place of `x`, and the stages are those of the step made.
            let xph = if last { tf } else { x + h };
            if xph - x != h {
                h = xph - x;
                fac1 = k.u1 / h;
            }
            let alphn = k.alph / h;
            let betan = k.beta / h;
            // The stage increments' rounding noise of this step, for the Newton test below
            // (only where the weights are floored at it).
            let noise_level = if floored {
                STAGNATION_MARGIN * noise.increment_in_scales(h, scal)
            } else {
                0.0
            };
            if first {
                for i in 0..3 {
                    z[i].iter_mut().for_each(|v| *v = 0.0);
                    w[i].iter_mut().for_each(|v| *v = 0.0);
                }
            } else {
                let c3q = h / hold;
                let c1q = k.c1 * c3q;
                let c2q = k.c2 * c3q;
                for i in 0..n {
                    let (ak1, ak2, ak3) = (cont[1][i], cont[2][i], cont[3][i]);
                    let z1i = c1q * (ak1 + (c1q - k.c2m1) * (ak2 + (c1q - k.c1m1) * ak3));
                    let z2i = c2q * (ak1 + (c2q - k.c2m1) * (ak2 + (c2q - k.c1m1) * ak3));
                    let z3i = c3q * (ak1 + (c3q - k.c2m1) * (ak2 + (c3q - k.c1m1) * ak3));
                    z[0][i] = z1i;
                    z[1][i] = z2i;
                    z[2][i] = z3i;
                    w[0][i] = TI11 * z1i + TI12 * z2i + TI13 * z3i;
                    w[1][i] = TI21 * z1i + TI22 * z2i + TI23 * z3i;
                    w[2][i] = TI31 * z1i + TI32 * z2i + TI33 * z3i;
                }
            }

            // Simplified Newton iteration.
            let mut newt = 0;
            faccon = faccon.max(eps).powf(0.8);
            theta = thet;
            let mut dynold = 0.0;
            let mut thqold = 0.0;
            // Outcome: None = converged; Some(true) = predicted slow convergence (h already
            // reduced); Some(false) = unexpected failure.
            let mut outcome: Option<bool> = None;
            loop {
                if newt >= nit {
                    outcome = Some(false);
                    break;
                }
                let ts = [x + k.c1 * h, x + k.c2 * h, xph];
                let mut defined = true;
                for s in 0..3 {
                    for i in 0..n {
                        ystage[i] = y[i] + z[s][i];
                    }
                    if !p.rhs_trial(ts[s], ystage, &mut fs[s], h)? {
                        defined = false;
                        break;
                    }
                }
                if !defined {
                    outcome = Some(false);
                    break;
                }
                p.stats.newton_iters += 1;
                // Right-hand sides of the transformed systems.
                if state_mass {
                    // R_i = F_i - M(Y_i) (T Lambda W)_i / h, then T^-1 R.
                    for i in 0..n {
                        let lw1 = k.u1 * w[0][i];
                        let lw2 = k.alph * w[1][i] - k.beta * w[2][i];
                        let lw3 = k.beta * w[1][i] + k.alph * w[2][i];
                        dw[0][i] = (T11 * lw1 + T12 * lw2 + T13 * lw3) / h;
                        dw[1][i] = (T21 * lw1 + T22 * lw2 + T23 * lw3) / h;
                        dw[2][i] = (T31 * lw1 + lw2) / h;
                    }
                    for s in 0..3 {
                        for i in 0..n {
                            ystage[i] = y[i] + z[s][i];
                        }
                        mstage.evaluate(p, ts[s], ystage, h)?;
                        mstage.mul(mass.coordinates(), &dw[s], tmp);
                        for i in 0..n {
                            fs[s][i] -= tmp[i];
                        }
                    }
                    for i in 0..n {
                        let (a1, a2, a3) = (fs[0][i], fs[1][i], fs[2][i]);
                        dw[0][i] = TI11 * a1 + TI12 * a2 + TI13 * a3;
                        dw[1][i] = TI21 * a1 + TI22 * a2 + TI23 * a3;
                        dw[2][i] = TI31 * a1 + TI32 * a2 + TI33 * a3;
                    }
                } else {
                    for i in 0..n {
                        let (a1, a2, a3) = (fs[0][i], fs[1][i], fs[2][i]);
                        dw[0][i] = TI11 * a1 + TI12 * a2 + TI13 * a3;
                        dw[1][i] = TI21 * a1 + TI22 * a2 + TI23 * a3;
                        dw[2][i] = TI31 * a1 + TI32 * a2 + TI33 * a3;
                    }
                    for s in 0..3 {
                        mass.mul(&w[s], &mut fs[s]);
                    }
                    for i in 0..n {
                        dw[0][i] -= fac1 * fs[0][i];
                        dw[1][i] -= alphn * fs[1][i] - betan * fs[2][i];
                        dw[2][i] -= betan * fs[1][i] + alphn * fs[2][i];
                    }
                }
                e1.solve(&mut dw[0]);
                {
                    let (a, b) = dw.split_at_mut(2);
                    e2.solve(&mut a[1], &mut b[0]);
                }
                p.stats.solves += 2;
                newt += 1;
                let mut sum = 0.0;
                for s in 0..3 {
                    for i in 0..n {
                        let q = dw[s][i] / scal[i];
                        sum += q * q;
                    }
                }
                let dyno = (sum / (3 * n) as f64).sqrt();
                if !dyno.is_finite() {
                    outcome = Some(false);
                    break;
                }
                // From the second increment on, one within the rounding noise of the residual
                // (a second-order system's cancelling stiffness forces over small inertias) has
                // converged as far as the arithmetic allows: taken, whatever its contraction.
                // Under the floor of the velocities' weights it is at most a tenth of the error
                // test's tolerance.
                let at_noise = newt > 1 && floored && stage_increment_within(dw, scal, noise_level);
                if newt > 1 && newt < nit && !at_noise {
                    let thq = dyno / dynold;
                    theta = if newt == 2 {
                        thq
                    } else {
                        (thq * thqold).sqrt()
                    };
                    thqold = thq;
                    if theta < 0.99 {
                        faccon = theta / (1.0 - theta);
                        let dyth = faccon * dyno * theta.powi((nit - 1 - newt) as i32) / fnewt;
                        if dyth >= 1.0 && fixed.is_none() {
                            let qnewt = dyth.clamp(1e-4, 20.0);
                            let hhfac = 0.8 * qnewt.powf(-1.0 / (4 + nit - 1 - newt) as f64);
                            h *= hhfac;
                            outcome = Some(true);
                            break;
                        }
                    } else {
                        outcome = Some(false);
                        break;
                    }
                }
                dynold = dyno.max(eps);
                for s in 0..3 {
                    for i in 0..n {
                        w[s][i] += dw[s][i];
                    }
                }
                for i in 0..n {
                    let (f1, f2, f3) = (w[0][i], w[1][i], w[2][i]);
                    z[0][i] = T11 * f1 + T12 * f2 + T13 * f3;
                    z[1][i] = T21 * f1 + T22 * f2 + T23 * f3;
                    z[2][i] = T31 * f1 + f2;
                }
                if faccon * dyno <= fnewt || at_noise {
                    break;
                }
            }
            if let Some(predicted) = outcome {
                p.stats.failed += 1;
                p.stats.newton_failures += 1;
                if fixed.is_some() && caljac {
                    return Err(p.newton_failure(x, h));
                }
                if !predicted && fixed.is_none() {
                    h *= 0.5;
                }
                reject = true;
                last = false;
                next = if caljac {
                    Next::Decompose
                } else {
                    Next::Jacobian
                };
                continue;
            }

            // Error estimate.
            let hee = [k.dd[0] / h, k.dd[1] / h, k.dd[2] / h];
            for i in 0..n {
                tmp[i] = hee[0] * z[0][i] + hee[1] * z[1][i] + hee[2] * z[2][i];
            }
            mass.mul(tmp, tmp2);
            for i in 0..n {
                tmp[i] = tmp2[i] + fx[i];
            }
            e1.solve(tmp);
            p.stats.solves += 1;
            let mut err = estimate(tmp, scal);
            let mut undefined = false;
            if err >= 1.0 && (first || reject) {
                for i in 0..n {
                    ystage[i] = y[i] + tmp[i];
                }
                if p.rhs_trial(x, ystage, tmp, h)? {
                    for i in 0..n {
                        tmp[i] += tmp2[i];
                    }
                    e1.solve(tmp);
                    p.stats.solves += 1;
                    err = estimate(tmp, scal);
                } else if fixed.is_some() {
                    return Err(p.undefined(x, h));
                } else {
                    // F undefined at the estimate's point: the step is rejected as too long.
                    undefined = true;
                    err = f64::INFINITY;
                }
            }
            if !err.is_finite() && !undefined {
                return Err(p.non_finite("error estimate", x, h));
            }
            let fac = safe.min(cfac / (newt + 2 * nit) as f64);
            let mut quot = facr.max(facl.min(err.powf(0.25) / fac));
            hnew = h / quot;

            if err < 1.0 || fixed.is_some() {
                first = false;
                naccpt += 1;
                p.stats.steps += 1;
                if naccpt > 1 {
                    let facgus =
                        ((hacc / h) * (err * err / erracc).powf(0.25) / safe).clamp(facr, facl);
                    quot = quot.max(facgus);
                    hnew = h / quot;
                }
                hacc = h;
                erracc = err.max(1e-2);
                hold = h;
                x = xph;
                for i in 0..n {
                    y[i] += z[2][i];
                    let z1i = z[0][i];
                    let z2i = z[1][i];
                    cont[1][i] = (z2i - z[2][i]) / k.c2m1;
                    let ak = (z1i - z2i) / k.c1mc2;
                    let mut acont3 = z1i / k.c1;
                    acont3 = (ak - acont3) / k.c2;
                    cont[2][i] = (ak - cont[1][i]) / k.c1m1;
                    cont[3][i] = cont[2][i] - acont3;
                    cont[0][i] = y[i];
                }
                caljac = false;
                mcurrent = false;
                break;
            } else {
                reject = true;
                last = false;
                p.stats.failed += 1;
                if first {
                    h *= 0.1;
                } else {
                    h = hnew;
                }
                next = if caljac {
                    Next::Decompose
                } else {
                    Next::Jacobian
                };
            }
        }
        self.x_old = self.x;
        self.x = x;
        self.mcurrent = mcurrent;
        self.h = h;
        self.last = last;
        self.first = first;
        self.reject = reject;
        self.caljac = caljac;
        self.nsing = nsing;
        self.faccon = faccon;
        self.theta = theta;
        self.hold = hold;
        self.hacc = hacc;
        self.erracc = erracc;
        self.naccpt = naccpt;
        self.fac1 = fac1;
        self.hnew = hnew;
        self.next = next;
        self.pending = true;
        Ok(())
    }

    current_point!(x, y, x_old);

    fn interpolate(&self, ti: f64, yi: &mut [f64]) {
        // The collocation polynomial of the last step.
        let (c, k) = (&self.cont, &self.k);
        let s = (ti - self.x) / self.hold;
        for i in 0..yi.len() {
            yi[i] = c[0][i] + s * (c[1][i] + (s - k.c2m1) * (c[2][i] + (s - k.c1m1) * c[3][i]));
        }
    }

    fn set_end(&mut self, tf: f64) {
        self.cfg.tf = tf;
        self.last = false;
        // After a step the pending step-size decision fits the step to the end; before the
        // first, the initial step is fitted here, as in the set-up.
        if !self.pending && self.x + self.h * 1.0001 >= tf {
            let fixed = self.cfg.fixed_step.is_some();
            (self.h, self.last) = toward_end(self.x, tf, self.cfg.hmax, fixed);
            if self.next == Next::Step {
                self.next = Next::Decompose;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A NaN error estimate stays NaN, so the step ends with a non-finite-estimate error
    /// instead of being accepted on the floor of 1e-10 with the largest growth of the step.
    #[test]
    fn a_nan_error_estimate_is_not_floored() {
        assert!(estimate(&[f64::NAN, 1.0], &[1.0, 1.0]).is_nan());
        assert!(estimate(&[f64::INFINITY - f64::INFINITY], &[1.0]).is_nan());
        assert_eq!(estimate(&[0.0, 0.0], &[1.0, 1.0]), 1e-10);
        assert_eq!(estimate(&[3.0, 4.0], &[1.0, 1.0]), (12.5f64).sqrt());
    }

    #[test]
    fn transformation_block_diagonalizes_inverse_of_a() {
        let s6 = 6.0_f64.sqrt();
        let a = nalgebra::Matrix3::new(
            (88.0 - 7.0 * s6) / 360.0,
            (296.0 - 169.0 * s6) / 1800.0,
            (-2.0 + 3.0 * s6) / 225.0,
            (296.0 + 169.0 * s6) / 1800.0,
            (88.0 + 7.0 * s6) / 360.0,
            (-2.0 - 3.0 * s6) / 225.0,
            (16.0 - s6) / 36.0,
            (16.0 + s6) / 36.0,
            1.0 / 9.0,
        );
        let t = nalgebra::Matrix3::new(T11, T12, T13, T21, T22, T23, T31, 1.0, 0.0);
        let ti = nalgebra::Matrix3::new(TI11, TI12, TI13, TI21, TI22, TI23, TI31, TI32, TI33);
        let id = ti * t;
        assert!((id - nalgebra::Matrix3::identity()).norm() < 1e-12);
        let k = Consts::new();
        let lam = ti * a.try_inverse().unwrap() * t;
        let expect =
            nalgebra::Matrix3::new(k.u1, 0.0, 0.0, 0.0, k.alph, -k.beta, 0.0, k.beta, k.alph);
        assert!((lam - expect).norm() < 1e-10, "{lam}");
    }
}

//! Variable-order NDF and BDF in backward-difference form, as MATLAB's `ode15s`.
//!
//! L. F. Shampine and M. W. Reichelt, *The MATLAB ODE Suite*, SIAM J. Sci. Comput. 18 (1997)
//! 1-22. Orders 1..=`max_order` (at most 5); quasi-constant step size: the backward differences
//! `dif` of the solution are kept for the current step size and, when it changes, transformed by
//! `difRU = cumprod((kI - 1 - kJ r) ./ kI) * difU` (`r` the ratio of the step sizes). The
//! numerical differentiation formulas (NDF, Klopfenstein-Shampine, `kappa = [-37/200, -1/9,
//! -0.0823, -0.0415, 0]`) are the default; `kappa = 0` gives the BDF. Each step predicts
//! `pred = y + sum(dif)` and corrects with a simplified Newton iteration on
//! `(M - h invGa(k) J) del = h invGa(k) F - M (psi + difkp1)`, at most 4 iterations with a rate
//! estimate; the error estimate is `erconst(k) ||difkp1 ./ wt||_inf` against `rtol` with
//! `wt = max(|y|, |pred|, atol/rtol)`; with
//! [`Options::propagated_estimate`](super::Options::propagated_estimate) (the default) every
//! such norm is the larger of `||d||` and `||(M - h invGa(k) J)^-1 M d||`, so that an error a
//! stiff coordinate will show one step later counts now, and with
//! [`Options::rounding_floor`](super::Options::rounding_floor) the velocities of a
//! second-order system are not weighted beyond the rounding noise of a step. After a failed
//! step the step is reduced (possibly with a lower order); after `k + 2` successful steps at
//! the same `h` and `k`, orders `k-1, k, k+1` are compared with safety factors 1.3, 1.2, 1.4.
//! A step cut to end on a stop ([`Stepper::stop_at`](super::Stepper::stop_at)) is a detour:
//! the step after it returns to the size proposed before the cut, and neither counts as a
//! change of the step size for that rule, so that stops closer together than `k + 2` steps do
//! not hold the step size at the cuts (on `tests/stepping.rs`'s spiral with a stop every
//! 0.05, 992 steps before, 466 after, against 400 stops).
//! Iteration matrices are decomposed only when `h` or `k` changes; the Jacobian is re-evaluated
//! only when the Newton iteration fails with a stale one. For a state-dependent mass matrix
//! `M(t, y)` is evaluated at every iterate of the residual and at `(t_n, y_n)` in the iteration
//! matrix, neglecting `dM/dy` (MATLAB's `MStateDependence` `weak`). Output between steps uses
//! the backward-difference interpolant (`ntrp15s`).
//!
//! # Stability-limit detection
//!
//! Orders above 2 are not A-stable. With `max_order >= 3` and
//! [`Options::stability_detection`](super::Options::stability_detection) on, the order is
//! capped whenever the spectrum of the linearization (recomputed with each Jacobian; for a large
//! system examined through the iteration matrix at each factorization that needs it) has
//! eigenvalues `lambda` near the imaginary axis for which `h lambda` lies outside the stability
//! region of the order (see the `stability` module): at the start of every step, after every
//! step-size change and in the order selection. There a refused order increase gives way to the
//! order and step chosen among the current order and the one below, as if no increase had been
//! proposed; otherwise a lower order gets the step its own error estimate allows. A new
//! examination of a large system's spectrum applies to the step it is made for: an order it
//! refuses is capped there, and the iteration matrix factored again. Each intervention is counted in
//! [`Stats::order_caps`]. On problems without such eigenvalues (chemical kinetics, diffusion)
//! nothing changes. Measured (the ignored `print_the_measurements` of
//! `tests/stiff_oscillator.rs` and `print_the_table` of `tests/solvers_beam.rs`, release
//! builds): on the undamped stiff oscillator `x'' + 10^6 x = 10^6 sin t` at rtol 1e-4, BDF
//! order 5 takes 118 steps with the caps and 11,759 without (order 2: 668); on the spin-up
//! beam benchmark at rtol 1e-3, NDF order 5 takes the 497 steps of order 2, against 184,132
//! without.
//!
//! [`Stats::order_caps`]: crate::stats::Stats::order_caps

use nalgebra::DMatrix;

use super::config::Config;
use super::control::{attempt, second_derivative_norm, smallest_step};
use super::jacobian::Jacobian;
use super::mass::{Mass, MassStore};
use super::newton::{jacobian_bandwidth, NewtonMatrix};
use super::noise::AccelNoise;
use super::norms::{mat_vec, norm_inf_div, norm_inf_mul};
use super::problem::Problem;
use super::stability::{Examination, Spectrum, G, KAPPA};
use super::stepper::{deferred_point, Change, Scheme};
use crate::error::Error;
use crate::system::{MassKind, OdeSystem};

const DIF_U: [[f64; 5]; 5] = [
    [-1.0, -2.0, -3.0, -4.0, -5.0],
    [0.0, 1.0, 3.0, 6.0, 10.0],
    [0.0, 0.0, -1.0, -4.0, -10.0],
    [0.0, 0.0, 0.0, 1.0, 5.0],
    [0.0, 0.0, 0.0, 0.0, -1.0],
];

/// `dif(:, 1:k) = dif(:, 1:k) * difRU` for the step-size ratio `ratio`.
fn rescale(dif: &mut [f64], n: usize, k: usize, ratio: f64) {
    let mut r = [[0.0; 5]; 5];
    for j in 0..k {
        let mut c = 1.0;
        for (i, row) in r.iter_mut().enumerate().take(k) {
            c *= (i as f64 - (j + 1) as f64 * ratio) / (i + 1) as f64;
            row[j] = c;
        }
    }
    let mut ru = [[0.0; 5]; 5];
    for i in 0..k {
        for j in 0..k {
            let mut s = 0.0;
            for m in 0..k {
                s += r[i][m] * DIF_U[m][j];
            }
            ru[i][j] = s;
        }
    }
    let mut old = [0.0; 5];
    for p in 0..n {
        for (c, o) in old.iter_mut().enumerate().take(k) {
            *o = dif[c * n + p];
        }
        for j in 0..k {
            let mut s = 0.0;
            for i in 0..k {
                s += old[i] * ru[i][j];
            }
            dif[j * n + p] = s;
        }
    }
}

/// Spectrum of `M^-1 J` for the stability mechanism, from a new Jacobian: its eigenvalues, up to
/// [`DENSE_MAX`](super::stability::DENSE_MAX) states (a larger system's spectrum is examined at
/// the next factorization instead, by [`examine_spectrum`]). For a state-dependent mass
/// `mass.m` must hold `M(t, y)`; its LU is refreshed here (not counted: diagnostic only).
fn update_spectrum(spec: &mut Spectrum, jac: &Jacobian, mass: &mut Mass) {
    if spec.uses_krylov() {
        return;
    }
    if mass.kind == MassKind::StateDependent && !mass.factor_uncounted() {
        spec.known = false;
        return;
    }
    let Jacobian::Dense(jac) = jac else {
        // The band form is used only above the size of the dense spectrum (`uses_krylov`).
        spec.known = false;
        return;
    };
    let n = jac.nrows();
    let a = spec.matrix_mut();
    a.copy_from_slice(jac.as_slice());
    if mass.kind != MassKind::Identity {
        for col in a.chunks_exact_mut(n) {
            mass.solve_uncounted(col);
        }
    }
    spec.update();
}

/// A large system's spectrum near the imaginary axis, examined through the iteration matrix
/// just factored (`lu`, `M - c J` with `c = hinvgak` and the current Jacobian `jac`) when the
/// last examination is out of date, and the spectral radius of `M^-1 J` where the bound waits
/// for it. Returns whether the verdict is new (examined, kept for a new Jacobian, or given a
/// radius). The examination's solves with the iteration matrix count in the statistics (the
/// mass solves of the spectral radius, like those of a small system's eigenvalues, are
/// diagnostics and do not).
fn examine_spectrum<S: OdeSystem>(
    spec: &mut Spectrum,
    lu: &mut NewtonMatrix<f64>,
    mass: &mut Mass,
    jac: &Jacobian,
    c: f64,
    p: &mut Problem<'_, S>,
) -> bool {
    let jacobian = p.stats.jacobians;
    match spec.examination_due(c, jacobian) {
        Examination::Current if !spec.radius_pending() => return false,
        Examination::Current | Examination::Renewed => {}
        Examination::Due => {
            p.stats.solves += spec.examine(c, jacobian, |x, bx| {
                mass.mul(x, bx);
                lu.solve(bx);
            });
        }
    }
    if spec.radius_pending() {
        spectral_radius(spec, jac, p.analytic_pattern(), mass);
    }
    true
}

/// The spectral radius of a large system's `M^-1 J` for the bound of [`Spectrum`], from
/// products that use the second-order block structure and the band of its Jacobian blocks
/// where there is one (`O(n)` each).
fn spectral_radius(
    spec: &mut Spectrum,
    jac: &Jacobian,
    pattern: Option<&[(usize, usize)]>,
    mass: &mut Mass,
) {
    if mass.kind == MassKind::StateDependent && !mass.factor_uncounted() {
        // Orders above 2 refused until a later factorization estimates the radius.
        spec.radius_unknown();
        return;
    }
    let jac = match jac {
        Jacobian::Dense(d) => d,
        Jacobian::Bands { m, jq, jv } => {
            let m = *m;
            spec.update_radius(|x, ax| {
                ax[..m].copy_from_slice(&x[m..]);
                ax[m..].iter_mut().for_each(|v| *v = 0.0);
                if jq.border() > 0 {
                    Jacobian::lower_mul_add(m, jq, jv, x, ax);
                } else {
                    for j in 0..m {
                        let (xq, xv) = (x[j], x[m + j]);
                        let ((lq, cq), (lv, cv)) = (jq.column(j), jv.column(j));
                        debug_assert_eq!(lq, lv);
                        for (k, (a, b)) in cq.iter().zip(cv).enumerate() {
                            ax[m + lq + k] += a * xq + b * xv;
                        }
                    }
                }
                mass.solve_uncounted(ax);
            });
            return;
        }
    };
    let n = jac.nrows();
    let coords = mass.coordinates().or_else(|| {
        let m = n / 2;
        let top = (0..n).all(|j| (0..m).all(|i| jac[(i, j)] == if j == m + i { 1.0 } else { 0.0 }));
        (mass.kind == MassKind::Identity && n % 2 == 0 && top).then_some(m)
    });
    match coords {
        Some(m) => {
            let (kl, ku) = jacobian_bandwidth(jac, pattern, m);
            spec.update_radius(|x, ax| {
                ax[..m].copy_from_slice(&x[m..]);
                ax[m..].iter_mut().for_each(|v| *v = 0.0);
                for j in 0..m {
                    let lo = j.saturating_sub(ku);
                    let hi = (j + kl).min(m - 1);
                    let (xq, xv) = (x[j], x[m + j]);
                    let (cq, cv) = (jac.column(j), jac.column(m + j));
                    for i in lo..=hi {
                        ax[m + i] += cq[m + i] * xq + cv[m + i] * xv;
                    }
                }
                mass.solve_uncounted(ax);
            });
        }
        None => spec.update_radius(|x, ax| {
            mat_vec(jac, x, ax);
            mass.solve_uncounted(ax);
        }),
    }
}

/// The state of an NDF (`bdf == false`) or BDF integration between steps.
pub(crate) struct Ndf {
    n: usize,
    maxk: usize,
    rtol: f64,
    tf: f64,
    hmax: f64,
    fixed: Option<f64>,
    cfg: Config,
    threshold: Vec<f64>,
    ndf: bool,
    invga: [f64; 5],
    erconst: [f64; 5],
    maxit: usize,
    t: f64,
    y: Vec<f64>,
    f0: Vec<f64>,
    mass: Mass,
    state_mass: bool,
    mnew: MassStore,
    jac: Jacobian,
    noise: AccelNoise,
    jcurrent: bool,
    mcurrent: bool,
    use_stability: bool,
    spec: Spectrum,
    absh: f64,
    h: f64,
    k: usize,
    klast: usize,
    abshlast: f64,
    dif: Vec<f64>,
    /// The step the differences are scaled to: `absh`, or the step the time took
    /// (`(t + h) - t`, which differs from `absh` by rounding far from the origin of time).
    hdif: f64,
    hinvgak: f64,
    nconhk: usize,
    lu: NewtonMatrix<f64>,
    lu_ok: bool,
    havrate: bool,
    rate: f64,
    psi: Vec<f64>,
    pred: Vec<f64>,
    ynew: Vec<f64>,
    difkp1: Vec<f64>,
    invwt: Vec<f64>,
    fnew: Vec<f64>,
    rhs: Vec<f64>,
    tmp: Vec<f64>,
    propagated: bool,
    fbuf: Vec<f64>,
    done: bool,
    tnew: f64,
    err: f64,
    /// Whether the order and step selection after the last accepted step is still to be made
    /// (it is made at the start of the next step, so that a run that ends does not make it).
    pending: bool,
    /// The step size the error control proposed for the last accepted step where that step
    /// was cut to end on the end of the span, and a stop moved that end: the next step's size.
    fitted_from: Option<f64>,
    /// How the system changed since the last step.
    change: Change,
}

impl Ndf {
    /// The set-up at `(t0, y0)`: `y0'`, the Jacobian, the spectrum, the initial step size and
    /// the first iteration matrix.
    pub(crate) fn new<S: OdeSystem>(
        p: &mut Problem<'_, S>,
        cfg: &Config,
        y0: &[f64],
        bdf: bool,
    ) -> Result<Self, Error> {
        let n = p.n;
        let maxk = cfg.max_order;
        let rtol = cfg.rtol;
        let (t0, tf) = (cfg.t0, cfg.tf);
        let hmax = cfg.hmax;
        let fixed = cfg.fixed_step;
        let threshold: Vec<f64> = cfg.atol.iter().map(|a| a / rtol).collect();
        let ndf = !bdf;
        let mut invga = [0.0; 5];
        let mut erconst = [0.0; 5];
        for k in 0..5 {
            let kap = if bdf { 0.0 } else { KAPPA[k] };
            invga[k] = 1.0 / (G[k] * (1.0 - kap));
            erconst[k] = kap * G[k] + 1.0 / (k + 2) as f64;
        }
        // Fixed steps (convergence studies) iterate to the tolerance without giving up early.
        let maxit: usize = if cfg.fixed_step.is_some() { 12 } else { 4 };

        let t = t0;
        let y = y0.to_vec();
        let mut f0 = vec![0.0; n];
        p.rhs(t, &y, &mut f0, 0.0)?;
        let mut mass = Mass::setup(p, t0, y0)?;
        let state_mass = mass.kind == MassKind::StateDependent;
        let mnew = if state_mass {
            mass.stage()
        } else {
            MassStore::Dense(DMatrix::zeros(0, 0))
        };
        let mut yp = f0.clone();
        mass.solve(p, &mut yp);
        let mut jac = Jacobian::for_system(&*p.sys);
        p.jacobian(t, &y, &f0, &mut jac, 0.0)?;
        let mut noise = AccelNoise::new(
            &*p.sys,
            &mass,
            cfg.rounding_floor && cfg.fixed_step.is_none(),
        );
        noise.update(p, &jac, &y, &mass);

        let use_stability = cfg.stability_detection && maxk >= 3 && fixed.is_none();
        let mut spec = Spectrum::new(if use_stability { n } else { 0 });
        if use_stability {
            update_spectrum(&mut spec, &jac, &mut mass);
        }

        let absh = match (fixed, cfg.h0) {
            (Some(h), _) => h,
            (None, Some(h0)) => hmax.min(smallest_step(t).max(h0)),
            (None, None) => initial_step(p, cfg, &mass, (t, &y), (&f0, &yp), &jac)?,
        };
        let h = absh;

        let mut dif = vec![0.0; n * (maxk + 2)];
        for i in 0..n {
            dif[i] = h * yp[i];
        }
        let hinvgak = h * invga[0];
        let mut lu = NewtonMatrix::new(&*p.sys, mass.matrix(), &jac, p.stats.jacobians);
        p.stats.lus += 1;
        let lu_ok = lu.factor(p.stats.jacobians, mass.matrix(), 1.0, &jac, hinvgak);
        if lu_ok && use_stability {
            examine_spectrum(&mut spec, &mut lu, &mut mass, &jac, hinvgak, p);
        }
        let propagated = cfg.propagated_estimate;
        Ok(Ndf {
            n,
            maxk,
            rtol,
            tf,
            hmax,
            fixed,
            cfg: cfg.clone(),
            threshold,
            ndf,
            invga,
            erconst,
            maxit,
            t,
            ynew: y.clone(),
            y,
            f0,
            mass,
            state_mass,
            mnew,
            jac,
            noise,
            jcurrent: true,
            mcurrent: true,
            use_stability,
            spec,
            absh,
            h,
            k: 1,
            klast: 1,
            abshlast: absh,
            dif,
            hdif: absh,
            hinvgak,
            nconhk: 0,
            lu,
            lu_ok,
            havrate: false,
            rate: 0.0,
            psi: vec![0.0; n],
            pred: vec![0.0; n],
            difkp1: vec![0.0; n],
            invwt: vec![0.0; n],
            fnew: vec![0.0; n],
            rhs: vec![0.0; n],
            tmp: vec![0.0; n],
            propagated,
            fbuf: vec![0.0; if propagated { n } else { 0 }],
            done: false,
            tnew: t0,
            err: 0.0,
            pending: false,
            fitted_from: None,
            change: Change::None,
        })
    }
}

/// `ode15s`'s initial step size at `(t, y)` with `F = f0` and `y' = yp` (for the span left
/// to `tf`): from the sizes of `y'` and of `y''` (a difference of `F` in `t` plus `J y'`)
/// for the first-order error `h^2 |y''| / 2 = rtol`.
fn initial_step<S: OdeSystem>(
    p: &mut Problem<'_, S>,
    cfg: &Config,
    mass: &Mass,
    (t, y): (f64, &[f64]),
    (f0, yp): (&[f64], &[f64]),
    jac: &Jacobian,
) -> Result<f64, Error> {
    let (n, rtol, hmax) = (y.len(), cfg.rtol, cfg.hmax);
    let hmin = smallest_step(t);
    let span = cfg.tf - t;
    let wt: Vec<f64> = (0..n).map(|i| y[i].abs().max(cfg.atol[i] / rtol)).collect();
    let rh = 1.25 * norm_inf_div(yp, &wt) / rtol.sqrt();
    let mut absh = hmax.min(span);
    if absh * rh > 1.0 {
        absh = 1.0 / rh;
    }
    absh = absh.max(hmin);
    let ypp = second_derivative_norm(p, mass, jac, (t, y), (f0, yp), &wt, absh)?;
    let rh = 1.25 * (0.5 * ypp / rtol).sqrt();
    absh = hmax.min(span);
    if absh * rh > 1.0 {
        absh = 1.0 / rh;
    }
    Ok(absh.max(hmin))
}

impl Scheme for Ndf {
    fn step<S: OdeSystem>(&mut self, p: &mut Problem<'_, S>) -> Result<(), Error> {
        let (n, maxk, rtol, tf, hmax, fixed, maxit, ndf, propagated) = (
            self.n,
            self.maxk,
            self.rtol,
            self.tf,
            self.hmax,
            self.fixed,
            self.maxit,
            self.ndf,
            self.propagated,
        );
        let (invga, erconst, state_mass, use_stability) = (
            self.invga,
            self.erconst,
            self.state_mass,
            self.use_stability,
        );
        let mut t = self.t;
        let mut jcurrent = self.jcurrent;
        let mut mcurrent = self.mcurrent;
        let hmin;
        let mut absh = self.absh;
        let mut h;
        let mut k = self.k;
        let mut klast = self.klast;
        let mut abshlast = self.abshlast;
        let mut hdif = self.hdif;
        let mut hinvgak = self.hinvgak;
        let mut nconhk = self.nconhk;
        let mut lu_ok = self.lu_ok;
        let mut havrate = self.havrate;
        let mut rate = self.rate;
        let mut done = self.done;
        let mut tnew = self.tnew;
        let mut err = self.err;
        let mut force_lu = false;
        let Ndf {
            cfg,
            threshold,
            y,
            f0,
            mass,
            mnew,
            jac,
            noise,
            spec,
            dif,
            lu,
            psi,
            pred,
            ynew,
            difkp1,
            invwt,
            fnew,
            rhs,
            tmp,
            fbuf,
            ..
        } = self;

        macro_rules! form_lu {
            () => {{
                mass.make_current(p, (t, &y, h), &mut mcurrent)?;
                p.stats.lus += 1;
                lu_ok = lu.factor(p.stats.jacobians, mass.matrix(), 1.0, &jac, hinvgak);
                let examined =
                    lu_ok && use_stability && examine_spectrum(spec, lu, mass, jac, hinvgak, p);
                if examined && k >= 3 {
                    // The new examination applies to this step already: an order it refuses is
                    // capped, and the matrix factored again (`c` moves by less than the window).
                    let kst = spec.max_stable_order(k, absh, ndf);
                    if kst < k {
                        k = kst;
                        p.stats.order_caps += 1;
                        hinvgak = h * invga[k - 1];
                        nconhk = 0;
                        p.stats.lus += 1;
                        lu_ok = lu.factor(p.stats.jacobians, mass.matrix(), 1.0, &jac, hinvgak);
                    }
                }
                havrate = false;
            }};
        }
        // The weighted norm of an error estimate `d` (a backward difference); when `propagated`,
        // the larger of it and that of d propagated through the current iteration matrix,
        // ||(M - hinvgak J)^-1 M d||.
        macro_rules! est_norm {
            ($d:expr) => {{
                let d: &[f64] = $d;
                let raw = norm_inf_mul(d, &invwt);
                if propagated {
                    mass.mul(d, fbuf);
                    lu.solve(fbuf);
                    p.stats.solves += 1;
                    norm_inf_mul(&fbuf, &invwt).max(raw)
                } else {
                    raw
                }
            }};
        }
        macro_rules! cap_order {
            () => {{
                if spec.known && k >= 3 {
                    let kst = spec.max_stable_order(k, absh, ndf);
                    if kst < k {
                        k = kst;
                        p.stats.order_caps += 1;
                    }
                }
            }};
        }
        // A retry with the smaller step `absh`: the differences rescaled to it, the order
        // checked against the stability limit, the iteration matrix's factor renewed (the
        // caller factorizes it).
        macro_rules! retry_with_absh {
            () => {{
                h = absh;
                rescale(dif, n, k, absh / hdif);
                hdif = absh;
                cap_order!();
                hinvgak = h * invga[k - 1];
                nconhk = 0;
            }};
        }

        let mut restored = false;
        if self.pending {
            // The order and step size after the last accepted step.
            klast = k;
            abshlast = absh;
            nconhk = (nconhk + 1).min(maxk + 2);
            if fixed.is_some() {
                if nconhk >= k + 2 && k < maxk {
                    k += 1;
                }
            } else if nconhk >= k + 2 {
                let temp = 1.2 * (err / rtol).powf(1.0 / (k + 1) as f64);
                let mut hopt = if temp > 0.1 { absh / temp } else { 10.0 * absh };
                let mut kopt = k;
                if k > 1 {
                    let errkm1 = est_norm!(&dif[(k - 1) * n..k * n]) * erconst[k - 2];
                    let temp = 1.3 * (errkm1 / rtol).powf(1.0 / k as f64);
                    let hkm1 = if temp > 0.1 { absh / temp } else { 10.0 * absh };
                    if hkm1 > hopt {
                        hopt = hkm1;
                        kopt = k - 1;
                    }
                }
                // The order and step chosen without the increase, for when the stability limit
                // refuses it.
                let (kcur, without_increase) =
                    (k, if hopt > absh { (kopt, hopt) } else { (k, absh) });
                if k < maxk {
                    let errkp1 = est_norm!(&dif[(k + 1) * n..(k + 2) * n]) * erconst[k];
                    let temp = 1.4 * (errkp1 / rtol).powf(1.0 / (k + 2) as f64);
                    let hkp1 = if temp > 0.1 { absh / temp } else { 10.0 * absh };
                    if hkp1 > hopt {
                        hopt = hkp1;
                        kopt = k + 1;
                    }
                }
                if hopt > absh {
                    absh = hopt;
                    k = kopt;
                }
                if spec.known && k >= 3 && !spec.stable(k, absh, ndf) {
                    p.stats.order_caps += 1;
                    let (kw, hw) = without_increase;
                    if k > kcur && (kw <= 2 || spec.stable(kw, hw, ndf)) {
                        // An increase refused: the choice among the other orders.
                        (k, absh) = (kw, hw);
                    } else {
                        // Cap the order and give the capped order the step its own estimate
                        // allows.
                        let mut kc = k - 1;
                        loop {
                            let errj = est_norm!(&dif[kc * n..(kc + 1) * n]) * erconst[kc - 1];
                            let temp = 1.3 * (errj / rtol).powf(1.0 / (kc + 1) as f64);
                            let hj = if temp > 0.1 {
                                abshlast / temp
                            } else {
                                10.0 * abshlast
                            };
                            if kc <= 2 || spec.stable(kc, hj, ndf) {
                                k = kc;
                                absh = hj;
                                break;
                            }
                            kc -= 1;
                        }
                    }
                }
            }

            // A step cut to end on a stop leaves the size the error control chose for the
            // steps after it: the step size and the differences follow that choice, instead of
            // growing back from the cut over `k + 2` steps at a time (its differences describe
            // the same interpolating polynomial at another spacing).
            if let Some(proposed) = self.fitted_from.take() {
                if absh < proposed {
                    absh = proposed;
                    restored = true;
                }
            }
            t = tnew;
            y.copy_from_slice(ynew);
            jcurrent = false;
            mcurrent = false;
            self.pending = false;
        }
        let change = std::mem::take(&mut self.change);
        if change != Change::None {
            // The system changed: its mass, derivative and Jacobian at the current point.
            spec.forget_examination();
            mass.refresh(p, t, y)?;
            mcurrent = true;
            p.rhs(t, y, f0, 0.0)?;
            p.jacobian(t, y, f0, jac, absh)?;
            noise.update(p, jac, y, mass);
            jcurrent = true;
            if use_stability {
                update_spectrum(spec, jac, mass);
            }
            // The iteration matrix's layout follows the new mass and Jacobian (a coupling the
            // change introduced widens their band).
            *lu = NewtonMatrix::new(&*p.sys, mass.matrix(), jac, p.stats.jacobians);
            force_lu = true;
        }
        if change == Change::Restart {
            // A restart at order 1 from the current point, as at the initial point (the
            // backward differences describe the solution before the jump).
            tmp.copy_from_slice(f0);
            mass.solve(p, tmp);
            if fixed.is_none() {
                absh = initial_step(p, cfg, mass, (t, y), (f0, tmp), jac)?;
            }
            k = 1;
            klast = 1;
            abshlast = absh;
            for i in 0..n {
                dif[i] = absh * tmp[i];
            }
            hdif = absh;
            nconhk = 0;
        }

        let proposed = absh;
        let next = attempt(t, tf, absh, hmax, fixed);
        (hmin, absh, h) = (next.hmin, next.absh, next.h);
        done |= next.last;
        cap_order!();
        // A step cut to end on a stop, and the return to the size before it, leave the count of
        // steps at the size the error control chose.
        let detour = k == klast && (restored || (next.last && absh < proposed));
        // The order's count of constant steps and the iteration matrix follow a change of the
        // step size, not the rounding of a step the time took; the differences are scaled to
        // the step taken, below. A refresh of the system forms the iteration matrix anew but
        // is not a change of the step.
        if (absh != abshlast || k != klast) && !detour {
            nconhk = 0;
        }
        if absh != abshlast || k != klast || force_lu {
            hinvgak = h * invga[k - 1];
            form_lu!();
        }

        let mut nofailed = true;
        loop {
            let mut gotynew = false;
            while !gotynew {
                p.check_budget(cfg, t, h)?;
                // The step the time can take, with the differences scaled to it (`ode15s`
                // purifies `h` before predicting but keeps the differences scaled to the step
                // proposed): far from the origin of time the two differ by up to half a unit in
                // the last place of `t`. The iteration matrix keeps the step it was formed for.
                tnew = if done { tf } else { t + h };
                h = tnew - t;
                if h.abs() != hdif {
                    rescale(dif, n, k, h.abs() / hdif);
                    hdif = h.abs();
                }
                hinvgak = h * invga[k - 1];
                let c = invga[k - 1];
                for i in 0..n {
                    let mut s = 0.0;
                    let mut sp = 0.0;
                    for j in 0..k {
                        let d = dif[j * n + i];
                        s += d * G[j];
                        sp += d;
                    }
                    psi[i] = s * c;
                    pred[i] = y[i] + sp;
                }
                ynew.copy_from_slice(pred);
                difkp1.iter_mut().for_each(|v| *v = 0.0);
                for i in 0..n {
                    invwt[i] = 1.0 / y[i].abs().max(ynew[i].abs()).max(threshold[i]);
                }
                noise.floor_inverse_weights(invwt, h, rtol);
                let minnrm = 100.0 * f64::EPSILON * norm_inf_mul(ynew, invwt);

                let mut tooslow = !lu_ok;
                let mut oldnrm = 0.0;
                if lu_ok {
                    for iter in 1..=maxit {
                        p.stats.newton_iters += 1;
                        if state_mass {
                            mnew.evaluate(p, tnew, ynew, h)?;
                        }
                        if !p.rhs_trial(tnew, ynew, fnew, h)? {
                            tooslow = true;
                            break;
                        }
                        for i in 0..n {
                            tmp[i] = psi[i] + difkp1[i];
                        }
                        if state_mass {
                            mnew.mul(mass.coordinates(), tmp, rhs);
                        } else {
                            mass.mul(tmp, rhs);
                        }
                        for i in 0..n {
                            rhs[i] = hinvgak * fnew[i] - rhs[i];
                        }
                        lu.solve(rhs);
                        p.stats.solves += 1;
                        let newnrm = norm_inf_mul(rhs, invwt);
                        for i in 0..n {
                            difkp1[i] += rhs[i];
                            ynew[i] = pred[i] + difkp1[i];
                        }
                        if !newnrm.is_finite() {
                            tooslow = true;
                            break;
                        }
                        if newnrm <= minnrm {
                            gotynew = true;
                            break;
                        } else if iter == 1 {
                            if havrate {
                                let errit = newnrm * rate / (1.0 - rate);
                                if errit <= 0.05 * rtol {
                                    gotynew = true;
                                    break;
                                }
                            } else {
                                rate = 0.0;
                            }
                        } else if newnrm > 0.9 * oldnrm {
                            tooslow = true;
                            break;
                        } else {
                            rate = (0.9 * rate).max(newnrm / oldnrm);
                            havrate = true;
                            let errit = newnrm * rate / (1.0 - rate);
                            if errit <= 0.5 * rtol {
                                gotynew = true;
                                break;
                            } else if iter == maxit
                                || (fixed.is_none()
                                    && 0.5 * rtol < errit * rate.powi((maxit - iter) as i32))
                            {
                                tooslow = true;
                                break;
                            }
                        }
                        oldnrm = newnrm;
                    }
                    if !gotynew {
                        tooslow = true;
                    }
                }

                if tooslow {
                    p.stats.failed += 1;
                    p.stats.newton_failures += 1;
                    // A non-finite F at the iterate is not cured by a fresh Jacobian: a
                    // smaller step at once.
                    if !jcurrent && !p.trial_undefined() {
                        p.refresh_jacobian(t, y, f0, jac, h)?;
                        noise.update(p, jac, y, mass);
                        jcurrent = true;
                        mass.make_current(p, (t, y, h), &mut mcurrent)?;
                        if use_stability {
                            update_spectrum(spec, jac, mass);
                            let kold = k;
                            cap_order!();
                            if k != kold {
                                hinvgak = h * invga[k - 1];
                                nconhk = 0;
                            }
                        }
                    } else if fixed.is_some() || absh <= hmin {
                        return Err(p.iteration_failure(lu_ok, t, h));
                    } else {
                        abshlast = absh;
                        absh = (0.3 * absh).max(hmin);
                        done = false;
                        retry_with_absh!();
                    }
                    form_lu!();
                }
            }

            // difkp1 is the backward difference of ynew of order k+1.
            err = est_norm!(difkp1) * erconst[k - 1];
            if fixed.is_some() || err <= rtol {
                break;
            }
            p.stats.failed += 1;
            if absh <= hmin {
                return Err(p.too_small(t, absh));
            }
            abshlast = absh;
            if nofailed {
                nofailed = false;
                let mut hopt = absh * 0.1_f64.max(0.833 * (rtol / err).powf(1.0 / (k + 1) as f64));
                if k > 1 {
                    for i in 0..n {
                        tmp[i] = dif[(k - 1) * n + i] + difkp1[i];
                    }
                    let errkm1 = est_norm!(tmp) * erconst[k - 2];
                    let hkm1 = absh * 0.1_f64.max(0.769 * (rtol / errkm1).powf(1.0 / k as f64));
                    if hkm1 > hopt {
                        hopt = absh.min(hkm1);
                        k -= 1;
                    }
                }
                absh = hmin.max(hopt);
            } else {
                absh = hmin.max(0.5 * absh);
            }
            if absh < abshlast {
                done = false;
            }
            retry_with_absh!();
            form_lu!();
        }
        p.stats.steps += 1;
        self.fitted_from = (done && absh < proposed).then_some(proposed);

        // Update the differences to those of ynew.
        for i in 0..n {
            let dk = dif[k * n + i];
            dif[(k + 1) * n + i] = difkp1[i] - dk;
            dif[k * n + i] = difkp1[i];
        }
        for j in (0..k).rev() {
            for i in 0..n {
                dif[j * n + i] += dif[(j + 1) * n + i];
            }
        }

        self.t = t;
        self.jcurrent = jcurrent;
        self.mcurrent = mcurrent;
        self.absh = absh;
        self.h = h;
        self.k = k;
        self.klast = klast;
        self.abshlast = abshlast;
        self.hdif = hdif;
        self.hinvgak = hinvgak;
        self.nconhk = nconhk;
        self.lu_ok = lu_ok;
        self.havrate = havrate;
        self.rate = rate;
        self.done = done;
        self.tnew = tnew;
        self.err = err;
        self.pending = true;
        Ok(())
    }

    deferred_point!();

    fn interpolate(&self, ti: f64, yi: &mut [f64]) {
        interpolate(ti, self.tnew, &self.ynew, self.h, &self.dif, self.k, yi)
    }

    fn set_end(&mut self, tf: f64) {
        self.tf = tf;
        self.cfg.tf = tf;
        self.done = false;
    }
}

/// The backward-difference interpolant of `ode15s` (`ntrp15s`).
fn interpolate(ti: f64, tnew: f64, ynew: &[f64], h: f64, dif: &[f64], k: usize, yi: &mut [f64]) {
    let n = ynew.len();
    let s = (ti - tnew) / h;
    yi.copy_from_slice(ynew);
    let mut c = 1.0;
    for j in 0..k {
        c *= (s + j as f64) / (j + 1) as f64;
        for i in 0..n {
            yi[i] += dif[j * n + i] * c;
        }
    }
}

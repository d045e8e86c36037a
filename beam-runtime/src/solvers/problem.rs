//! The counted, checked access to the system: right-hand side, Jacobian (the system's own or
//! forward differences), mass evaluations and the step and wall-clock budgets, each call counted
//! in the run's statistics and each result checked to be finite.

use nalgebra::DMatrix;

use super::config::Config;
use super::jacobian::Jacobian;
use super::norms::mat_vec_add;
use crate::error::Error;
use crate::stats::Stats;
use crate::system::{MassKind, OdeSystem};

/// A forward difference below this fraction of the function's size is taken as lost in
/// rounding, and its increment grown: `eps^(7/8)`, MATLAB `numjac`'s `br`.
const ROUNDING_LOST: f64 = 2.0e-14;

/// Counted, checked access to a system, with the scratch a finite-difference Jacobian needs.
pub(crate) struct Problem<'a, S: OdeSystem> {
    pub sys: &'a mut S,
    pub n: usize,
    pub mass_kind: MassKind,
    pub analytic_jac: bool,
    pub stats: Stats,
    /// Finite-difference thresholds (the absolute tolerances, as MATLAB's `odenumjac` uses).
    thresh: Vec<f64>,
    fd_y: Vec<f64>,
    /// The entries analytic Jacobian evaluations into a dense matrix may have left non-zero.
    jac_written: WrittenEntries,
    /// The entries mass evaluations into a dense matrix may have left non-zero.
    mass_written: WrittenEntries,
    fd_f: Vec<f64>,
    /// When the run started (for the wall-clock budget).
    start: std::time::Instant,
    /// The last evaluation at a trial point of a step, when `F` was not finite there: what,
    /// where and with which step. A step-size underflow or a Newton failure after it reports
    /// it as the cause.
    trial_non_finite: Option<(&'static str, f64, f64)>,
    /// Trial evaluations in a row at which `F` was not finite.
    trial_failures: usize,
}

/// The entries that evaluations of a matrix with a declared pattern (the mass, an analytic
/// Jacobian) may have left non-zero in the run's dense matrices of it (for the mass, the
/// current point's and the stages'). The trait promises a matrix zero outside the pattern;
/// after the pattern narrows between steps each matrix must find the former entries zero
/// again, and each holds those of every pattern it was written with: the union of the
/// patterns seen, cleared before every evaluation once it is larger than the current
/// pattern. A pattern that never changes costs one comparison per evaluation.
struct WrittenEntries {
    /// The pattern of the last evaluation, as the system lists it (`None`: none yet, or the
    /// system wrote the whole matrix).
    seen: Option<Vec<(usize, usize)>>,
    /// The union of the patterns written, sorted (`None`: possibly the whole matrix).
    written: Option<Vec<(usize, usize)>>,
    /// Whether `written` holds entries outside the current pattern.
    clear: bool,
}

impl WrittenEntries {
    /// Nothing written yet: the run's matrices start zero (or, for a system without a
    /// pattern, are written whole).
    fn new() -> Self {
        WrittenEntries {
            seen: None,
            written: Some(Vec::new()),
            clear: false,
        }
    }

    /// Makes `m` zero where the system's `pattern` will not write it.
    fn prepare(&mut self, pattern: Option<&[(usize, usize)]>, m: &mut DMatrix<f64>) {
        let Some(pattern) = pattern else {
            // The system writes every entry.
            self.seen = None;
            self.written = None;
            return;
        };
        if self.seen.as_deref() != Some(pattern) {
            let mut current = pattern.to_vec();
            current.sort_unstable();
            current.dedup();
            if let Some(written) = &mut self.written {
                written.extend_from_slice(&current);
                written.sort_unstable();
                written.dedup();
            }
            self.clear = self.written.as_ref() != Some(&current);
            self.seen = Some(pattern.to_vec());
        }
        if self.clear {
            match &self.written {
                Some(written) => written.iter().for_each(|&(i, j)| m[(i, j)] = 0.0),
                None => m.fill(0.0),
            }
        }
    }
}

/// Trial evaluations in a row with a non-finite `F` after which it is the error: the methods
/// cut the step by a factor of 0.2 to 0.5 per failed attempt, so that fifty attempts have
/// reduced it by `2^-50 = 9e-16` or more. The bound ends the retries where the step-size floor
/// does not (at `t = 0` the floor `16 eps |t|` is zero).
const TRIAL_FAILURES: usize = 50;

impl<'a, S: OdeSystem> Problem<'a, S> {
    pub(crate) fn new(sys: &'a mut S, cfg: &Config) -> Self {
        let n = sys.size();
        let mass_kind = sys.mass_kind();
        let analytic_jac = sys.has_jacobian();
        Problem {
            sys,
            n,
            mass_kind,
            analytic_jac,
            stats: Stats::default(),
            thresh: cfg.atol.clone(),
            fd_y: vec![0.0; n],
            jac_written: WrittenEntries::new(),
            mass_written: WrittenEntries::new(),
            fd_f: vec![0.0; n],
            start: std::time::Instant::now(),
            trial_non_finite: None,
            trial_failures: 0,
        }
    }

    /// The error for a non-finite quantity at `(t, h)`.
    pub(crate) fn non_finite(&self, what: &'static str, t: f64, h: f64) -> Error {
        Error::NonFinite {
            what,
            t,
            h,
            stats: self.stats,
        }
    }

    /// `f = F(t, y)`, counted, with a check for non-finite values.
    pub(crate) fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64], h: f64) -> Result<(), Error> {
        self.stats.fevals += 1;
        self.sys.rhs(t, y, f);
        if f.iter().all(|v| v.is_finite()) {
            Ok(())
        } else if y.iter().all(|v| v.is_finite()) {
            Err(self.non_finite("right-hand side", t, h))
        } else {
            Err(self.non_finite("state", t, h))
        }
    }

    /// `f = F(t, y)` at a trial point of a step (a Newton iterate, a stage), counted:
    /// `Ok(false)` when `F` is not finite there. That fails the attempt, not the run: the step
    /// is retried smaller, as after a diverging iteration, for equations defined only on part
    /// of the state space (a square root of a coordinate a large step overshoots below zero).
    /// Should the step size then underflow, or [`TRIAL_FAILURES`] trials in a row fail, the
    /// error names the non-finite value.
    pub(crate) fn rhs_trial(
        &mut self,
        t: f64,
        y: &[f64],
        f: &mut [f64],
        h: f64,
    ) -> Result<bool, Error> {
        match self.rhs(t, y, f, h) {
            Ok(()) => {
                self.trial_non_finite = None;
                self.trial_failures = 0;
                Ok(true)
            }
            Err(e @ Error::NonFinite { .. }) if self.trial_failures + 1 >= TRIAL_FAILURES => Err(e),
            Err(Error::NonFinite { what, t, h, .. }) => {
                self.trial_non_finite = Some((what, t, h));
                self.trial_failures += 1;
                Ok(false)
            }
            Err(e) => Err(e),
        }
    }

    /// The non-finite right-hand side of the last trial evaluation, as an error, when that is
    /// what made the step size underflow or the iteration fail.
    fn trial_cause(&self) -> Option<Error> {
        self.trial_non_finite
            .map(|(what, t, h)| self.non_finite(what, t, h))
    }

    /// Whether the last trial evaluation found `F` not finite (so that a retry at the same
    /// step size, with a fresh Jacobian, would find it again).
    pub(crate) fn trial_undefined(&self) -> bool {
        self.trial_non_finite.is_some()
    }

    /// The error of an attempt that met a non-finite `F` where no smaller step can follow (a
    /// fixed step size): that value.
    pub(crate) fn undefined(&self, t: f64, h: f64) -> Error {
        self.trial_cause()
            .unwrap_or_else(|| self.non_finite("right-hand side", t, h))
    }

    /// `M(t, y)` into `m` (state-dependent or constant mass only), checked.
    pub(crate) fn mass(
        &mut self,
        t: f64,
        y: &[f64],
        m: &mut DMatrix<f64>,
        h: f64,
    ) -> Result<(), Error> {
        self.mass_written.prepare(self.sys.mass_pattern(), m);
        self.sys.mass(t, y, m);
        let finite = match self.sys.mass_pattern() {
            Some(pattern) => pattern.iter().all(|&(i, j)| m[(i, j)].is_finite()),
            None => m.iter().all(|v| v.is_finite()),
        };
        if finite {
            Ok(())
        } else {
            Err(self.non_finite("mass matrix", t, h))
        }
    }

    /// The Jacobian `dF/dy (t, y)` into `jac`: analytic when the system has one, otherwise
    /// forward differences, column by column, with increments
    /// `del_j = sqrt(eps) max(|y_j|, atol_j)` signed like `y_j` (MATLAB `numjac`'s scaling); when
    /// a column's differences are lost in rounding the increment grows (by up to `1e12`, at most
    /// to `sqrt(eps) max(|y_j|, 1)`), as `numjac` adapts its factors.
    /// `f0` must hold `F(t, y)`.
    pub(crate) fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        f0: &[f64],
        jac: &mut Jacobian,
        h: f64,
    ) -> Result<(), Error> {
        self.stats.jacobians += 1;
        let jac = match jac {
            Jacobian::Dense(d) => d,
            Jacobian::Bands { jq, jv, .. } => {
                jq.clear();
                jv.clear();
                self.sys.jacobian_bands(t, y, jq, jv);
                return if jq.is_finite() && jv.is_finite() {
                    Ok(())
                } else {
                    Err(self.non_finite("Jacobian", t, h))
                };
            }
        };
        if self.analytic_jac {
            // A system with a pattern writes only its entries: the rest must be zero, also
            // where an earlier pattern (before a change between steps) had entries.
            self.jac_written.prepare(self.sys.jacobian_pattern(), jac);
            self.sys.jacobian(t, y, jac);
        } else {
            let n = self.n;
            let sq = f64::EPSILON.sqrt();
            self.fd_y.copy_from_slice(y);
            for j in 0..n {
                let yj = y[j];
                let mut scale = yj.abs().max(self.thresh[j]);
                let cap = yj.abs().max(1.0);
                let mut tries = 0;
                loop {
                    let mut del = sq * scale;
                    if yj < 0.0 {
                        del = -del;
                    }
                    // Make the increment exactly representable.
                    let mut ydel = yj + del;
                    del = ydel - yj;
                    if del == 0.0 {
                        del = self.thresh[j].max(f64::MIN_POSITIVE);
                        ydel = yj + del;
                        del = ydel - yj;
                    }
                    self.fd_y[j] = ydel;
                    self.stats.fevals += 1;
                    self.sys.rhs(t, &self.fd_y, &mut self.fd_f);
                    self.fd_y[j] = yj;
                    // As numjac, retry with a larger increment when the difference is lost in
                    // rounding: every row changed by at most `eps^(7/8)` of its size (numjac's
                    // `br`), where a difference of `sqrt(eps)` relative increments is some
                    // 1e-8 of it.
                    let resolved = self.fd_f.iter().zip(f0).any(|(a, b)| {
                        let d = (a - b).abs();
                        d > ROUNDING_LOST * a.abs().max(b.abs())
                    });
                    if resolved || tries == 3 || scale >= cap {
                        let inv = 1.0 / del;
                        for i in 0..n {
                            jac[(i, j)] = (self.fd_f[i] - f0[i]) * inv;
                        }
                        break;
                    }
                    tries += 1;
                    scale = (scale * 1e4).min(cap);
                }
            }
        }
        let finite = match self.sys.jacobian_pattern() {
            Some(pattern) if self.analytic_jac => {
                pattern.iter().all(|&(i, j)| jac[(i, j)].is_finite())
            }
            // `0 * v` is NaN exactly for a non-finite `v`; the sum vectorizes.
            _ => jac
                .as_slice()
                .iter()
                .fold(0.0_f64, |acc, &v| acc + 0.0 * v)
                .is_finite(),
        };
        if finite {
            Ok(())
        } else {
            Err(self.non_finite("Jacobian", t, h))
        }
    }

    /// A fresh Jacobian at `(t, y)`: with finite differences `F(t, y)` is evaluated into `f0`
    /// first (the differences need it), with an analytic Jacobian it is not (MATLAB's suite
    /// evaluates it only for `numjac` too), so no function evaluation is spent on it.
    pub(crate) fn refresh_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        f0: &mut [f64],
        jac: &mut Jacobian,
        h: f64,
    ) -> Result<(), Error> {
        if !self.analytic_jac {
            self.rhs(t, y, f0, h)?;
        }
        self.jacobian(t, y, f0, jac, h)
    }

    /// The system's Jacobian pattern when its Jacobian is analytic (finite differences fill
    /// the whole matrix).
    pub(crate) fn analytic_pattern(&self) -> Option<&[(usize, usize)]> {
        if self.analytic_jac {
            self.sys.jacobian_pattern()
        } else {
            None
        }
    }

    /// `out += jac x`: over the system's Jacobian pattern when the Jacobian is analytic (the
    /// matrix is zero elsewhere), otherwise column by column over the dense matrix. Each
    /// `out[i]` is summed in increasing `j` either way.
    pub(crate) fn jac_mul_add(&self, jac: &Jacobian, x: &[f64], out: &mut [f64]) {
        let jac = match jac {
            Jacobian::Dense(d) => d,
            Jacobian::Bands { m, jq, jv } => return Jacobian::bands_mul_add(*m, jq, jv, x, out),
        };
        match self.analytic_pattern() {
            Some(pattern) => {
                for &(i, j) in pattern {
                    out[i] += jac[(i, j)] * x[j];
                }
            }
            None => mat_vec_add(jac, x, out),
        }
    }

    /// The step cap and the wall-clock budget at an attempt from `t` with step `h`.
    pub(crate) fn check_budget(&self, cfg: &Config, t: f64, h: f64) -> Result<(), Error> {
        if self.stats.steps + self.stats.failed >= cfg.max_steps {
            return Err(self.max_steps(cfg.max_steps, t, h));
        }
        if let Some(budget) = cfg.max_wall_time {
            if self.start.elapsed() >= budget {
                return Err(Error::WallClock {
                    seconds: budget.as_secs_f64(),
                    t,
                    h: h.abs(),
                    stats: self.stats,
                });
            }
        }
        Ok(())
    }

    /// The step-cap error at `(t, h)`.
    pub(crate) fn max_steps(&self, max_steps: usize, t: f64, h: f64) -> Error {
        Error::MaxSteps {
            max_steps,
            t,
            h: h.abs(),
            stats: self.stats,
        }
    }

    /// The step-size underflow error at `(t, h)` (or the non-finite right-hand side at the
    /// last trial point, which made the steps shrink).
    pub(crate) fn too_small(&self, t: f64, h: f64) -> Error {
        self.trial_cause().unwrap_or(Error::StepSizeTooSmall {
            t,
            h,
            stats: self.stats,
        })
    }

    /// The repeated Newton failure error at `(t, h)` (or the non-finite right-hand side at
    /// the last trial point, which failed the iteration).
    pub(crate) fn newton_failure(&self, t: f64, h: f64) -> Error {
        self.trial_cause().unwrap_or(Error::NewtonFailure {
            t,
            h,
            stats: self.stats,
        })
    }

    /// The error of an iteration that cannot go on at `(t, h)`: a Newton failure, or the
    /// singular iteration matrix (`lu_ok` false) it stopped on.
    pub(crate) fn iteration_failure(&self, lu_ok: bool, t: f64, h: f64) -> Error {
        if lu_ok {
            self.newton_failure(t, h)
        } else {
            self.singular("iteration matrix", t)
        }
    }

    /// The singular-matrix error.
    pub(crate) fn singular(&self, what: &'static str, t: f64) -> Error {
        Error::Singular {
            what,
            t,
            stats: self.stats,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solvers::config::validate;
    use crate::solvers::test_problems::{Hires, Orego, Rober, Vdpol};
    use crate::solvers::{AbsTol, Options};

    /// The largest ratio of the error of the forward-difference Jacobian of `fd` (against the
    /// analytic one of `exact`) at `y` to what a forward difference with the increment
    /// `del_j = sqrt(eps) max(|y_j|, atol)` is expected to err by: its rounding, `2 eps |f_i| /
    /// del_j` (with a margin of 10), and a truncation of `1e-6 |J_ij|`.
    fn difference_error<S: OdeSystem>(mut fd: S, mut exact: S, y: &[f64], atol: f64) -> f64 {
        let n = y.len();
        let options = Options {
            atol: AbsTol::Scalar(atol),
            ..Options::default()
        };
        let cfg = validate(n, 0.0, 1.0, y, &options).unwrap();
        let mut p = Problem::new(&mut fd, &cfg);
        assert!(!p.analytic_jac);
        let mut f0 = vec![0.0; n];
        p.rhs(0.0, y, &mut f0, 0.0).unwrap();
        let mut jac = Jacobian::Dense(DMatrix::zeros(n, n));
        p.jacobian(0.0, y, &f0, &mut jac, 0.0).unwrap();
        let Jacobian::Dense(differences) = jac else {
            unreachable!("a dense Jacobian stays dense")
        };
        let mut analytic = DMatrix::zeros(n, n);
        exact.jacobian(0.0, y, &mut analytic);
        let eps = f64::EPSILON;
        let mut worst = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                let del = eps.sqrt() * y[j].abs().max(atol);
                let expected = 20.0 * eps * f0[i].abs() / del + 1e-6 * analytic[(i, j)].abs();
                let error = (differences[(i, j)] - analytic[(i, j)]).abs();
                worst = worst.max(error / expected.max(f64::MIN_POSITIVE));
            }
        }
        worst
    }

    /// `y' = A y` with `A` full or diagonal, declaring the pattern it writes.
    struct Narrowing {
        full: bool,
        pattern: Vec<(usize, usize)>,
    }

    impl Narrowing {
        /// Full (coupled) at first.
        fn coupled() -> Self {
            let mut sys = Narrowing {
                full: true,
                pattern: Vec::new(),
            };
            sys.set(true);
            sys
        }

        fn set(&mut self, full: bool) {
            self.full = full;
            self.pattern = (0..2)
                .flat_map(|i| (0..2).map(move |j| (i, j)))
                .filter(|&(i, j)| full || i == j)
                .collect();
        }
    }

    impl OdeSystem for Narrowing {
        fn size(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
            let c = if self.full { 1.0 } else { 0.0 };
            f[0] = -y[0] + c * y[1];
            f[1] = c * y[0] - y[1];
        }
        fn has_jacobian(&self) -> bool {
            true
        }
        fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut DMatrix<f64>) {
            for &(r, c) in &self.pattern {
                j[(r, c)] = if r == c { -1.0 } else { 1.0 };
            }
        }
        fn jacobian_pattern(&self) -> Option<&[(usize, usize)]> {
            Some(&self.pattern)
        }
        fn mass_kind(&self) -> MassKind {
            MassKind::StateDependent
        }
        fn mass(&mut self, _t: f64, _y: &[f64], m: &mut DMatrix<f64>) {
            for &(r, c) in &self.pattern {
                m[(r, c)] = if r == c { 2.0 } else { 0.5 };
            }
        }
        fn mass_pattern(&self) -> Option<&[(usize, usize)]> {
            Some(&self.pattern)
        }
    }

    /// A mass whose declared pattern narrows between steps is found without the former
    /// entries in every matrix the run evaluates it into: the one written just before the
    /// change and one written with the wider pattern earlier (a stage's), which a
    /// clearing of only the last-written entries would miss. Both kept the 0.5 couplings.
    #[test]
    fn a_narrowed_mass_pattern_leaves_no_former_entries() {
        let mut sys = Narrowing::coupled();
        let cfg = validate(2, 0.0, 1.0, &[1.0, 1.0], &Options::default()).unwrap();
        let mut p = Problem::new(&mut sys, &cfg);
        let y = [1.0, 1.0];
        let (mut current, mut stage) = (DMatrix::zeros(2, 2), DMatrix::zeros(2, 2));
        p.mass(0.0, &y, &mut stage, 0.0).unwrap();
        p.mass(0.0, &y, &mut current, 0.0).unwrap();
        assert_eq!(
            current,
            DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 2.0])
        );
        p.sys.set(false);
        let diagonal = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 2.0]);
        p.mass(0.0, &y, &mut current, 0.0).unwrap();
        assert_eq!(current, diagonal);
        p.mass(0.0, &y, &mut stage, 0.0).unwrap();
        assert_eq!(stage, diagonal);
        // The coupling switched on again is written whole.
        p.sys.set(true);
        p.mass(0.0, &y, &mut stage, 0.0).unwrap();
        assert_eq!(stage, DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 2.0]));
    }

    /// A system whose declared pattern narrows between two evaluations (a coupling switched
    /// off between steps) gets a Jacobian without the former pattern's entries: they stayed.
    #[test]
    fn a_narrowed_pattern_leaves_no_former_entries() {
        let mut sys = Narrowing::coupled();
        let cfg = validate(2, 0.0, 1.0, &[1.0, 1.0], &Options::default()).unwrap();
        let mut p = Problem::new(&mut sys, &cfg);
        let mut jac = Jacobian::Dense(DMatrix::zeros(2, 2));
        let f0 = [0.0; 2];
        p.jacobian(0.0, &[1.0, 1.0], &f0, &mut jac, 0.0).unwrap();
        p.sys.set(false);
        p.jacobian(0.0, &[1.0, 1.0], &f0, &mut jac, 0.0).unwrap();
        let Jacobian::Dense(j) = jac else {
            unreachable!("a dense Jacobian stays dense")
        };
        assert_eq!(j, DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -1.0]));
    }

    /// `Narrowing` writing the whole matrix without declaring a pattern, until it declares one.
    struct Declaring(Narrowing, bool);

    impl OdeSystem for Declaring {
        fn size(&self) -> usize {
            2
        }
        fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
            self.0.rhs(t, y, f);
        }
        fn has_jacobian(&self) -> bool {
            true
        }
        fn jacobian(&mut self, t: f64, y: &[f64], j: &mut DMatrix<f64>) {
            self.0.jacobian(t, y, j);
        }
        fn jacobian_pattern(&self) -> Option<&[(usize, usize)]> {
            self.1.then_some(&self.0.pattern[..])
        }
    }

    /// A system that wrote its whole Jacobian and then declares a narrower pattern finds the
    /// entries outside it zero.
    #[test]
    fn a_pattern_declared_after_a_full_matrix_leaves_no_former_entries() {
        let mut sys = Declaring(Narrowing::coupled(), false);
        let cfg = validate(2, 0.0, 1.0, &[1.0, 1.0], &Options::default()).unwrap();
        let mut p = Problem::new(&mut sys, &cfg);
        let mut jac = Jacobian::Dense(DMatrix::zeros(2, 2));
        let f0 = [0.0; 2];
        p.jacobian(0.0, &[1.0, 1.0], &f0, &mut jac, 0.0).unwrap();
        p.sys.0.set(false);
        p.sys.1 = true;
        p.jacobian(0.0, &[1.0, 1.0], &f0, &mut jac, 0.0).unwrap();
        let Jacobian::Dense(j) = jac else {
            unreachable!("a dense Jacobian stays dense")
        };
        assert_eq!(j, DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -1.0]));
    }

    /// The forward differences of `numjac`'s scaling reproduce the stiff test set's analytic
    /// Jacobians at states off the initial point (every component non-zero, entries over
    /// eight decades in ROBER and VDPOL) within what a forward difference errs by (see
    /// `difference_error`). An increment grown where the difference was not lost (a test of
    /// a change below 1e-6 of the row's size, where `sqrt(eps)` increments change it by some
    /// 1e-8) made ROBER's `df_2/dy_2` 0.134 off of 2800, some 50 times the bound there (the
    /// worst entry over the set at 65 times it; now 1.8e-2 of it).
    #[test]
    fn differences_reproduce_the_analytic_jacobians() {
        let cases: [(f64, f64); 4] = [
            (
                difference_error(
                    Rober {
                        analytic_jacobian: false,
                    },
                    Rober {
                        analytic_jacobian: true,
                    },
                    &[0.9, 3.0e-5, 0.1],
                    1e-10,
                ),
                1.0,
            ),
            (
                difference_error(
                    Hires {
                        analytic_jacobian: false,
                    },
                    Hires {
                        analytic_jacobian: true,
                    },
                    &[0.7, 0.15, 0.2, 0.4, 0.1, 0.3, 0.005, 0.0052],
                    1e-7,
                ),
                1.0,
            ),
            (
                difference_error(
                    Vdpol {
                        analytic_jacobian: false,
                    },
                    Vdpol {
                        analytic_jacobian: true,
                    },
                    &[1.5, -0.7],
                    1e-6,
                ),
                1.0,
            ),
            (
                difference_error(
                    Orego {
                        analytic_jacobian: false,
                    },
                    Orego {
                        analytic_jacobian: true,
                    },
                    &[1.2, 1500.0, 1.0e4],
                    1e-6,
                ),
                1.0,
            ),
        ];
        for (i, (error, bound)) in cases.iter().enumerate() {
            println!("problem {i}: {error:.1e} of the expected error");
            assert!(
                error < bound,
                "problem {i}: {error:.1e} of the expected error"
            );
        }
    }
}

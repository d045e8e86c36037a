//! The error type of the run-time crate: invalid input is named with its field and value, and a
//! failed integration reports where it stopped and what it had spent.
//!
//! `Debug` prints the same readable message as `Display` (followed, for a failed integration, by
//! its statistics), because that is what a `main` returning `Result<(), flexbeam::Error>`
//! shows the user. A run (`integrate`, the beam simulator's `simulate`) that fails after its
//! start returns [`Error::Stopped`]: the failure (its `cause`), a diagnosis from the state
//! history, and the solution up to the failure
//! ([`Error::partial`]; from the beam simulator also the partial run, [`Error::partial_run`],
//! with its tip history). Model 2 on the paper's benchmark scene, whose strain energy is
//! unbounded below, ends with (`cargo test --test failures a_failed_run_keeps_its_history --
//! --nocapture` prints it)
//!
//! ```text
//! Error: step size 2.773983109908229e-15 too small at t = 1.295633469307173 (after 236 steps);
//! the step size collapsed while the state grew (the largest state component was 1.424e-1 up to
//! t = 1.1615 and 5.773e34 at t = 1.2956): the solution is likely unbounded (an unstable model,
//! energy growing without bound, or a finite-time singularity); the solution up to
//! t = 1.295633469307173 is kept (`Error::partial`)
//! 236 successful steps
//! 12 failed attempts
//! 1752 function evaluations
//! ...
//! ```
//!
//! (the first message is one line, wrapped here). The fields are public for code that needs
//! them: match on the variant of [`Error::cause`].

use std::fmt;

use crate::beam::Run;
use crate::solvers::Solution;
use crate::stats::Stats;

/// Everything that can go wrong at run time.
#[derive(thiserror::Error)]
pub enum Error {
    /// A physical parameter or configuration value is outside its meaningful range.
    #[error("invalid parameter `{field}` = {}: {reason}", Time(*value))]
    InvalidParameter {
        /// Name of the offending field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        reason: &'static str,
    },
    /// An integrator option, time span, output grid or initial state is unusable.
    #[error("invalid input `{field}`: {reason}")]
    InvalidInput {
        /// Name of the offending option.
        field: &'static str,
        /// What was wrong.
        reason: String,
    },
    /// The step size fell below the smallest step resolvable at the current time.
    #[error("step size {} too small at t = {} (after {} steps)", StepSize(*h), Time(*t), stats.steps)]
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// Step size attempted.
        h: f64,
        /// Statistics so far.
        stats: Stats,
    },
    /// The Newton iteration failed repeatedly even with a fresh Jacobian and smaller steps.
    #[error(
        "Newton iteration failed repeatedly at t = {} with step {}",
        Time(*t),
        StepSize(*h)
    )]
    NewtonFailure {
        /// Time reached.
        t: f64,
        /// Step size attempted.
        h: f64,
        /// Statistics so far.
        stats: Stats,
    },
    /// The state, right-hand side or Jacobian became NaN or infinite.
    #[error("non-finite {what} at t = {} ({})", Time(*t), TrialStep(*h))]
    NonFinite {
        /// Which quantity was non-finite (`"state"`, `"right-hand side"`, `"Jacobian"`, ...).
        what: &'static str,
        /// Where it was: for a right-hand side evaluated at a trial point of a step, that
        /// point's time, which can lie past the last accepted point (the end of the partial
        /// solution).
        t: f64,
        /// Step size at failure; 0 for a value met outside a step (at the start, or where the
        /// run re-evaluates after a change of the system).
        h: f64,
        /// Statistics so far.
        stats: Stats,
    },
    /// The mass matrix or an iteration matrix could not be factorized.
    #[error("singular {what} at t = {}", Time(*t))]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Time reached.
        t: f64,
        /// Statistics so far.
        stats: Stats,
    },
    /// The cap on the number of steps was reached before the end of the span.
    #[error("step cap of {max_steps} reached at t = {}", Time(*t))]
    MaxSteps {
        /// The cap.
        max_steps: usize,
        /// Time reached.
        t: f64,
        /// Step size at the cap.
        h: f64,
        /// Statistics so far.
        stats: Stats,
    },
    /// The wall-clock budget ([`Options::max_wall_time`](crate::Options::max_wall_time)) was
    /// spent before the end of the span.
    #[error("wall-clock budget of {seconds} s spent at t = {} (after {} steps)", Time(*t), stats.steps)]
    WallClock {
        /// The budget in seconds.
        seconds: f64,
        /// Time reached.
        t: f64,
        /// Step size of the next attempt.
        h: f64,
        /// Statistics so far.
        stats: Stats,
    },
    /// A static equilibrium could not be found: Newton's method did not converge even with the
    /// smallest load step ([`Assembly::static_equilibrium`](crate::Assembly::static_equilibrium)).
    #[error(
        "no static equilibrium found beyond the load factor {load_factor} (after {iterations} \
         Newton iterations; largest residual {residual:e})"
    )]
    NoEquilibrium {
        /// The largest load factor (0..1) at which an equilibrium was found.
        load_factor: f64,
        /// Newton iterations spent.
        iterations: usize,
        /// The largest residual entry of the last iteration.
        residual: f64,
    },
    /// Writing output failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// Writing an output file failed (`write_csv` and the like): which file, and why.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// An integration that stopped before the end of its span (`cause` says why), with what it
    /// computed up to there: [`partial`](Self::partial) and, from the beam simulator,
    /// [`partial_run`](Self::partial_run). Every failure of a run after its start comes
    /// wrapped this way; [`cause`](Self::cause) gives the failure itself to match on. A
    /// [`Stepper`](crate::Stepper)'s `step` returns the failure itself: the stepper keeps the
    /// last point reached, and the caller what it collected.
    #[error("{cause}; {diagnosis}")]
    Stopped {
        /// The failure (in the message itself, so not also a `source()`: an error chain's
        /// report would print it twice).
        cause: Box<Error>,
        /// What the state history suggests happened.
        diagnosis: String,
        /// The solution up to the failure: the output times reached, then the last accepted
        /// step when it lies beyond them.
        partial: Box<Solution>,
        /// The partial run of a beam simulation, when the failure came from
        /// [`Simulator::run`](crate::Simulator::run).
        run: Option<Box<Run>>,
    },
}

/// Writes the file at `path` through `write` (buffered, flushed), an error naming the file.
pub(crate) fn write_file(
    path: &std::path::Path,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<(), Error> {
    let named = |source| Error::Write {
        path: path.to_path_buf(),
        source,
    };
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).map_err(named)?);
    write(&mut out).map_err(named)?;
    std::io::Write::flush(&mut out).map_err(named)
}

/// A time (or another value) in a message: every digit, as `Display` writes an `f64`, where
/// that is short, and in scientific notation far from 1 (`Display` never uses an exponent:
/// `1e-104` would be written with 103 zeros).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Time(pub f64);

impl fmt::Display for Time {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = self.0;
        if t == 0.0 || !t.is_finite() || (1e-4..1e12).contains(&t.abs()) {
            write!(f, "{t}")
        } else {
            write!(f, "{t:e}")
        }
    }
}

/// A step size in messages: scientific notation, and a step that shrank to zero says so, where
/// `{:e}` would print a bare "0e0".
pub(crate) struct StepSize(pub f64);

impl fmt::Display for StepSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0 == 0.0 {
            write!(f, "0 (it underflowed)")
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// The step of a non-finite value: its size, or that there was none.
pub(crate) struct TrialStep(pub f64);

impl fmt::Display for TrialStep {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0 == 0.0 {
            write!(
                f,
                "outside a step: at the start or after a change of the system"
            )
        } else {
            write!(f, "step {:e}", self.0)
        }
    }
}

impl fmt::Debug for Error {
    /// The `Display` message, and for a solver error its statistics on the following lines.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self}")?;
        if let Some(stats) = self.stats() {
            write!(f, "\n{stats}")?;
        }
        Ok(())
    }
}

impl Error {
    /// The failure itself: for [`Error::Stopped`] its cause, otherwise `self`.
    pub fn cause(&self) -> &Error {
        match self {
            Error::Stopped { cause, .. } => cause,
            e => e,
        }
    }

    /// The failure itself, by value: for [`Error::Stopped`] its cause, otherwise `self`.
    pub fn into_cause(self) -> Error {
        match self {
            Error::Stopped { cause, .. } => *cause,
            e => e,
        }
    }

    /// The solution computed before an integration failed.
    pub fn partial(&self) -> Option<&Solution> {
        match self {
            Error::Stopped { partial, .. } => Some(partial),
            _ => None,
        }
    }

    /// The partial run of a failed beam simulation ([`Simulator::run`](crate::Simulator::run)):
    /// its [`tip`](Run::tip) history, states and statistics up to the failure.
    pub fn partial_run(&self) -> Option<&Run> {
        match self {
            Error::Stopped { run, .. } => run.as_deref(),
            _ => None,
        }
    }

    /// The statistics at failure, for solver errors and for any integration that stopped
    /// (an event function that was not finite: those of the partial solution).
    pub fn stats(&self) -> Option<&Stats> {
        match self.cause() {
            Error::StepSizeTooSmall { stats, .. }
            | Error::NewtonFailure { stats, .. }
            | Error::NonFinite { stats, .. }
            | Error::Singular { stats, .. }
            | Error::MaxSteps { stats, .. }
            | Error::WallClock { stats, .. } => Some(stats),
            _ => self.partial().map(|p| &p.stats),
        }
    }

    /// The step size at failure, for solver errors that have one (not for a non-finite value
    /// met outside a step).
    pub fn step_size(&self) -> Option<f64> {
        match self.cause() {
            Error::NonFinite { h, .. } if *h == 0.0 => None,
            Error::StepSizeTooSmall { h, .. }
            | Error::NewtonFailure { h, .. }
            | Error::NonFinite { h, .. }
            | Error::MaxSteps { h, .. }
            | Error::WallClock { h, .. } => Some(*h),
            _ => None,
        }
    }

    /// The time reached, for solver errors and for any integration that stopped (the end of
    /// the partial solution when the cause has no time of its own). For
    /// [`Error::NonFinite`] it is where the value was found, possibly a trial point past the
    /// partial solution's end.
    pub fn time(&self) -> Option<f64> {
        match self.cause() {
            Error::StepSizeTooSmall { t, .. }
            | Error::NewtonFailure { t, .. }
            | Error::NonFinite { t, .. }
            | Error::Singular { t, .. }
            | Error::MaxSteps { t, .. }
            | Error::WallClock { t, .. } => Some(*t),
            _ => self.partial().and_then(|p| p.t.last().copied()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_far_from_1_are_written_with_an_exponent() {
        let shown = |t: f64| Time(t).to_string();
        assert_eq!(shown(1.31), "1.31");
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(-2.5e-3), "-0.0025");
        assert_eq!(shown(1e11), "100000000000");
        assert_eq!(shown(1.7e12), "1.7e12");
        assert_eq!(shown(1.1555044467941426e-104), "1.1555044467941426e-104");
    }

    /// A file that cannot be created is named in the error (the operating system's message
    /// alone, "No such file or directory", said not which).
    #[test]
    fn a_failed_write_names_its_file() {
        let path = std::env::temp_dir()
            .join("flexbeam-no-such-directory")
            .join("tip.csv");
        let e = write_file(&path, |out| writeln!(out, "t")).unwrap_err();
        assert!(
            matches!(&e, Error::Write { path: p, .. } if *p == path),
            "{e}"
        );
        assert!(e.to_string().contains("tip.csv"), "{e}");
        // And a file that can be is written whole.
        let ok = std::env::temp_dir().join("flexbeam-write-file.csv");
        write_file(&ok, |out| writeln!(out, "t,ux")).unwrap();
        assert_eq!(std::fs::read_to_string(&ok).unwrap(), "t,ux\n");
        let _ = std::fs::remove_file(ok);
    }

    #[test]
    fn debug_is_the_readable_message() {
        let invalid = Error::InvalidParameter {
            field: "length",
            value: -1.0,
            reason: "must be finite and positive",
        };
        assert_eq!(format!("{invalid:?}"), invalid.to_string());
        assert_eq!(
            format!("{invalid:?}"),
            "invalid parameter `length` = -1: must be finite and positive"
        );

        let stats = Stats {
            steps: 812,
            failed: 97,
            ..Stats::default()
        };
        let failed = Error::StepSizeTooSmall {
            t: 1.31,
            h: 1.2e-14,
            stats,
        };
        let debug = format!("{failed:?}");
        assert!(debug.starts_with(&failed.to_string()), "{debug}");
        assert_eq!(
            failed.to_string(),
            "step size 1.2e-14 too small at t = 1.31 (after 812 steps)"
        );
        assert!(debug.ends_with(&format!("\n{stats}")), "{debug}");
        assert!(
            debug.contains("812 successful steps\n97 failed attempts"),
            "{debug}"
        );
        assert!(!debug.contains("StepSizeTooSmall"));
    }

    #[test]
    fn a_step_that_underflowed_says_so() {
        let failed = Error::StepSizeTooSmall {
            t: 0.0,
            h: 0.0,
            stats: Stats::default(),
        };
        assert_eq!(
            failed.to_string(),
            "step size 0 (it underflowed) too small at t = 0 (after 0 steps)"
        );
    }
}

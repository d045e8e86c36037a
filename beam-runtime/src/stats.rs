//! Per-run integrator statistics, counted and printed as the MATLAB ODE suite does (`odeset`
//! `Stats`, and the rows of the paper's Tables II and IV).

use std::fmt;

/// Counters of one integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Successful steps.
    pub steps: usize,
    /// Failed attempts (error test or Newton failure forcing a smaller step, or a step at
    /// whose end an event function could not be evaluated, which ends the run).
    pub failed: usize,
    /// Evaluations of the right-hand side, including those spent on finite-difference Jacobians.
    pub fevals: usize,
    /// Jacobian evaluations ("partial derivatives"), analytic or by finite differences.
    pub jacobians: usize,
    /// LU decompositions.
    pub lus: usize,
    /// Solutions of linear systems (forward and back substitutions with an LU).
    pub solves: usize,
    /// Newton iterations.
    pub newton_iters: usize,
    /// Newton iterations that did not converge.
    pub newton_failures: usize,
    /// Times the NDF/BDF stability-limit mechanism lowered the order or kept it from rising,
    /// because an order above 2 would have been unstable for an eigenvalue of the linearization
    /// close to the imaginary axis (always 0 for the other methods).
    pub order_caps: usize,
}

impl fmt::Display for Stats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} successful steps", self.steps)?;
        writeln!(f, "{} failed attempts", self.failed)?;
        writeln!(f, "{} function evaluations", self.fevals)?;
        writeln!(f, "{} partial derivatives", self.jacobians)?;
        writeln!(f, "{} LU decompositions", self.lus)?;
        writeln!(f, "{} solutions of linear systems", self.solves)?;
        write!(
            f,
            "{} Newton iterations, {} Newton failures",
            self.newton_iters, self.newton_failures
        )?;
        if self.order_caps > 0 {
            write!(f, "\n{} order caps for stability", self.order_caps)?;
        }
        Ok(())
    }
}

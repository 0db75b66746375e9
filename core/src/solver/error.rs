//! Integration failures as values.

use std::fmt;

/// Why [`Radau5::advance`](super::Radau5::advance) (or a related call) stopped.
///
/// On every error the caller's `t` and `x` are left at the last accepted step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverError {
    /// The error test kept failing until the step size fell below the smallest
    /// allowed value (`h_min`, or about ten units in the last place of `t`).
    StepSizeUnderflow {
        /// Time of the last accepted step.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The simplified Newton iteration kept diverging (or the iteration matrix
    /// was singular) even with a fresh Jacobian and ever smaller steps.
    NewtonDivergence {
        /// Time of the last accepted step.
        t: f64,
    },
    /// The right-hand side (or the Jacobian) kept returning NaN or infinity,
    /// even for ever smaller steps, or the state handed in was not finite.
    NonFinite {
        /// Time of the last accepted step.
        t: f64,
    },
    /// More than `max_steps` step attempts within one call.
    TooManySteps {
        /// Time of the last accepted step.
        t: f64,
    },
    /// The arguments were unusable (dimension mismatch, end time before the
    /// current time, non-finite time, invalid options); nothing was changed.
    InvalidInput {
        /// What was wrong.
        what: &'static str,
    },
}

impl fmt::Display for SolverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            SolverError::StepSizeUnderflow { t, h } => {
                write!(f, "step size {h:e} too small at t = {t} (error test keeps failing)")
            }
            SolverError::NewtonDivergence { t } => {
                write!(f, "Newton iteration does not converge at t = {t}, even for tiny steps")
            }
            SolverError::NonFinite { t } => {
                write!(f, "right-hand side or Jacobian not finite (NaN or infinity) at t = {t}")
            }
            SolverError::TooManySteps { t } => {
                write!(f, "too many steps within one call, stopped at t = {t}")
            }
            SolverError::InvalidInput { what } => write!(f, "invalid solver input: {what}"),
        }
    }
}

impl std::error::Error for SolverError {}

impl SolverError {
    /// Time of the last accepted step, if the error carries one.
    pub fn time(&self) -> Option<f64> {
        match *self {
            SolverError::StepSizeUnderflow { t, .. }
            | SolverError::NewtonDivergence { t }
            | SolverError::NonFinite { t }
            | SolverError::TooManySteps { t } => Some(t),
            SolverError::InvalidInput { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages() {
        let e = SolverError::StepSizeUnderflow { t: 1.5, h: 1e-20 };
        assert!(e.to_string().contains("1e-20"));
        assert!(e.to_string().contains("1.5"));
        assert!(SolverError::NewtonDivergence { t: 2.0 }.to_string().contains("Newton"));
        assert!(SolverError::NonFinite { t: 2.0 }.to_string().contains("NaN"));
        assert!(SolverError::TooManySteps { t: 3.0 }.to_string().contains("too many"));
        assert!(SolverError::InvalidInput { what: "x" }.to_string().contains("invalid"));
        assert_eq!(SolverError::TooManySteps { t: 3.0 }.time(), Some(3.0));
    }
}

//! A failed simulation call, typed from its source to the FMI layer.

use super::ModelError;
use crate::solver::SolverError;

/// What made a simulation call fail.
#[derive(Clone, Debug, PartialEq)]
pub enum Cause {
    /// The model refused the parameters or found no steady state.
    Model(ModelError),
    /// The integrator stopped (its error says why and where).
    Solver(SolverError),
    /// The call's arguments were unusable; nothing changed.
    Argument(String),
}

/// A failed simulation call: why, and the time the simulation stays at.
#[derive(Clone, Debug, PartialEq)]
pub struct SimError {
    /// Why.
    pub cause: Cause,
    /// Time of the last good state, where the simulation now is.
    pub time: f64,
}

impl SimError {
    /// An error of `cause` with the simulation at `time`.
    pub fn new(cause: Cause, time: f64) -> SimError {
        SimError { cause, time }
    }
}

impl std::fmt::Display for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cause::Model(e) => write!(f, "{e}"),
            Cause::Solver(e) => write!(f, "{e}"),
            Cause::Argument(what) => f.write_str(what),
        }
    }
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.cause.fmt(f)
    }
}

impl std::error::Error for SimError {}

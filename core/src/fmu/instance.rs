//! The instance both standards wrap, written once: the importer's logger, the interface,
//! the state of the standard's state machine and the model it drives; running a call
//! (state checked first, the model's warnings logged, failures logged and turned into the
//! error status, logCalls), marking an instance broken after a panic, and taking and
//! restoring FMU states. What differs between FMI 2.0 and FMI 3.0 is a [`Standard`]: its
//! states, its functions and its names. Each standard's instance (`fmi2::Instance`,
//! `fmi3::Instance`) is this type with its standard, plus its own functions.

use std::fmt::{Debug, Display};

use super::handle::{Handle, Kind};
use super::logger::{number, Category, Logger};
use super::model::FmuModel;
use super::Interface;

/// A status as both standards number it (fmi2Status and fmi3Status are the same values).
pub type Status = u32;
/// fmi2OK, fmi3OK.
pub const OK: Status = 0;
/// fmi2Warning, fmi3Warning.
pub const WARNING: Status = 1;
/// fmi2Discard, fmi3Discard.
pub const DISCARD: Status = 2;
/// fmi2Error, fmi3Error.
pub const ERROR: Status = 3;

/// What an instance needs to know of its standard.
pub trait Standard: 'static {
    /// The state machine's states.
    type State: Copy + PartialEq + Debug + Display + Send;
    /// The functions, as the state machine tells them apart.
    type Call: Copy;
    /// Tags the instance pointers handed to the importer, so that a wrong pointer passed
    /// back is recognised (in as far as reading it is possible at all).
    const INSTANCE_TAG: u64;
    /// The state of a new instance.
    const INSTANTIATED: Self::State;
    /// The state a panic leaves an instance in.
    const ERROR_STATE: Self::State;
    /// The state after Terminate.
    const TERMINATED: Self::State;
    /// The prefix of its functions' C names, "fmi2" or "fmi3".
    const PREFIX: &'static str;
    /// Which registry its FMU states live in, and what the standard calls them.
    const HANDLE: Kind;
    /// "FMUstate", "FMUState".
    const STATE_NAME: &'static str;
    /// The names of its status values OK, Warning and Discard.
    const STATUS_NAMES: [&'static str; 3];
    /// The C name of a function, for messages.
    fn name(call: Self::Call) -> impl Display;
    /// The state ExitInitializationMode leads to for `interface`.
    fn initialized(interface: Interface) -> Self::State;
    /// `Err` with the reason where `call` is not legal in `state` for `interface`.
    fn check(call: Self::Call, state: Self::State, interface: Interface) -> Result<(), String>;
    /// The interface an instance in `state` was made for, where the state tells.
    fn interface_of(state: Self::State) -> Option<Interface>;
}

/// An FMU instance of the standard `S`.
pub struct Instance<M, S: Standard> {
    pub(crate) tag: u64,
    /// The importer's logger.
    pub logger: Logger,
    /// Co-simulation or Model Exchange.
    pub(crate) interface: Interface,
    pub(crate) state: S::State,
    pub(crate) model: M,
    /// The call being run has sent its logCalls message (see [`Instance::trace`]).
    pub(crate) traced: bool,
}

/// A saved FMU state: a deep copy of everything that evolves. The importer gets it as a
/// pointer that [`handle`](super::handle) registers.
pub struct Snapshot<M, S: Standard> {
    pub(crate) state: S::State,
    pub(crate) model: M,
}

impl<M: Clone, S: Standard> Clone for Snapshot<M, S> {
    fn clone(&self) -> Self {
        Snapshot { state: self.state, model: self.model.clone() }
    }
}

impl<M, S: Standard> Handle for Snapshot<M, S> {
    const KIND: Kind = S::HANDLE;
    const NAME: &'static str = S::STATE_NAME;
}

impl<M: FmuModel, S: Standard> Instance<M, S> {
    /// A new instance in state Instantiated.
    pub fn new(logger: Logger, interface: Interface) -> Self {
        Instance { tag: S::INSTANCE_TAG, logger, interface, state: S::INSTANTIATED, model: M::new(), traced: false }
    }

    /// The interface it was instantiated for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// The state.
    pub fn state(&self) -> S::State {
        self.state
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Runs `f` if `call` is legal in the current state; logs and returns the error status
    /// if not or if `f` fails. Warnings the model raised go out under logStatusWarning and
    /// turn OK into Warning. Under logCalls, every call that succeeds sends one message:
    /// the one the method gave [`trace`](Self::trace), or else the status returned.
    pub fn run(&mut self, call: S::Call, f: impl FnOnce(&mut Self) -> Result<Status, String>) -> Status {
        self.traced = false;
        let result = S::check(call, self.state, self.interface).and_then(|()| f(self));
        let warnings = self.model.take_warnings();
        match result {
            Ok(status) => {
                for warning in &warnings {
                    self.logger.log(WARNING, &format!("{}: {warning}", S::name(call)));
                }
                let status = if status == OK && !warnings.is_empty() { WARNING } else { status };
                if !self.traced && self.logger.is_enabled(Category::Calls) {
                    let name = S::STATUS_NAMES.get(status as usize).unwrap_or(&"?");
                    self.logger.log_as(OK, Category::Calls, &format!("{} returned {name}", S::name(call)));
                }
                status
            }
            Err(message) => {
                self.logger.log(ERROR, &format!("{}: {message}", S::name(call)));
                ERROR
            }
        }
    }

    /// Marks the instance broken after a panic inside `call`.
    pub fn poison(&mut self, call: S::Call, message: &str) {
        self.state = S::ERROR_STATE;
        self.logger.log(ERROR, &format!("{}: internal error: {message}", S::name(call)));
    }

    /// A message under logEvents: a handful per run.
    pub(crate) fn event(&self, message: impl FnOnce() -> String) {
        if self.logger.is_enabled(Category::Events) {
            self.logger.log_as(OK, Category::Events, &message());
        }
    }

    /// The call's one message under logCalls (verbose), with its arguments.
    pub(crate) fn trace(&mut self, message: impl FnOnce() -> String) {
        if self.logger.is_enabled(Category::Calls) {
            self.logger.log_as(OK, Category::Calls, &message());
            self.traced = true;
        }
    }

    /// SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<Status, String> {
        self.logger.set_debug_logging(on, categories)?;
        Ok(OK)
    }

    /// ExitInitializationMode: the model checks its parameters and computes its initial
    /// state; then Event Mode (Model Exchange) or the state of a finished step
    /// (co-simulation).
    pub fn exit_initialization_mode(&mut self) -> Result<Status, String> {
        self.model.initialize(self.interface)?;
        self.state = S::initialized(self.interface);
        self.event(|| {
            format!(
                "{}ExitInitializationMode: initialized for {} at time {} s",
                S::PREFIX,
                self.interface.name(),
                number(self.model.time())
            )
        });
        Ok(OK)
    }

    /// Terminate.
    pub fn terminate(&mut self) -> Result<Status, String> {
        self.state = S::TERMINATED;
        self.event(|| format!("{}Terminate: terminated at time {} s", S::PREFIX, number(self.model.time())));
        Ok(OK)
    }

    /// Reset: start values, state Instantiated; the logger settings stay.
    pub fn reset(&mut self) -> Result<Status, String> {
        self.model = M::new();
        self.state = S::INSTANTIATED;
        self.event(|| format!("{}Reset: back to the start values, state Instantiated", S::PREFIX));
        Ok(OK)
    }

    /// GetFMUstate.
    pub fn snapshot(&self) -> Snapshot<M, S> {
        Snapshot { state: self.state, model: self.model.clone() }
    }

    /// SetFMUstate (`call` names it): a state of an instance of the same interface.
    pub fn restore(&mut self, call: S::Call, snapshot: &Snapshot<M, S>) -> Result<Status, String> {
        if let Some(other) = snapshot.interface().filter(|&i| i != self.interface) {
            return Err(format!(
                "the FMU state was taken from a {} instance, and this one is for {}",
                other.name(),
                self.interface.name()
            ));
        }
        self.state = snapshot.state;
        self.model = snapshot.model.clone();
        self.event(|| {
            format!("{}: restored a state {} at time {} s", S::name(call), self.state, number(self.model.time()))
        });
        Ok(OK)
    }
}

impl<M: FmuModel, S: Standard> Snapshot<M, S> {
    /// The interface of the instance it was taken from, as far as its state tells.
    pub(crate) fn interface(&self) -> Option<Interface> {
        S::interface_of(self.state).or_else(|| self.model.interface())
    }
}

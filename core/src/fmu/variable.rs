//! What the FMI layer knows about a variable: the static description that `build.rs`
//! generates from the model description source (a model crate's `interface::VARIABLES`).

use super::logger::{number, quantity};

/// The FMI get/set functions a variable goes through; value references are unique
/// within a base type. Enumerations are accessed as Integer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BaseType {
    /// fmi2GetReal / fmi2SetReal
    Real,
    /// fmi2GetInteger / fmi2SetInteger (Integer and Enumeration variables)
    Integer,
    /// fmi2GetBoolean / fmi2SetBoolean
    Boolean,
}

impl BaseType {
    /// "Real", "Integer", "Boolean".
    pub fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
        }
    }
}

/// FMI causality (only those this generator supports).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    /// Set before initialization, fixed afterwards.
    Parameter,
    /// Set by the importer between steps.
    Input,
    /// Computed by the model.
    Output,
    /// Computed by the model from its parameters, fixed after initialization; read like an
    /// output (a field of the model's outputs), never set.
    CalculatedParameter,
    /// Computed by the model, for inspection only (continuous states and their
    /// derivatives, for example); never set by the importer.
    Local,
}

/// FMI variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// A parameter the importer may change between steps (in state StepComplete); it
    /// takes effect from the current communication point on.
    Tunable,
    /// Changes only at events or communication points.
    Discrete,
    /// Changes continuously in time.
    Continuous,
}

/// One variable of the model description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VariableInfo {
    /// 1-based index in `ModelVariables` (what `ModelStructure` refers to).
    pub index: u32,
    /// FMI name (`torque_motor.Kt`).
    pub name: &'static str,
    /// Value reference within [`base`](Self::base).
    pub vr: u32,
    /// The functions it is accessed with.
    pub base: BaseType,
    /// "Real", "Integer", "Boolean" or the enumeration's declared type name.
    pub type_name: &'static str,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Unit (Real only).
    pub unit: Option<&'static str>,
    /// Display unit (Real only).
    pub display_unit: Option<&'static str>,
    /// Start value (Integer, Enumeration and Boolean as f64; none for outputs).
    pub start: Option<f64>,
    /// Lower bound (an Enumeration's smallest item).
    pub min: Option<f64>,
    /// Upper bound (an Enumeration's largest item).
    pub max: Option<f64>,
    /// Nominal value (Real only).
    pub nominal: Option<f64>,
    /// One-line description.
    pub description: &'static str,
    /// Where the value comes from (parameters): "Table 1", "chosen: why", ...
    pub source: Option<&'static str>,
    /// Outputs: value references of the inputs with direct feedthrough and of the states it
    /// is computed from (ModelStructure `dependencies`).
    pub depends_on: &'static [u32],
    /// A state derivative: the value reference of its state (the `derivative` attribute).
    pub derivative: Option<u32>,
}

impl VariableInfo {
    /// `Err` with a message naming the variable and its bounds when `value` lies outside
    /// `[min, max]`.
    pub fn check_bounds(&self, value: f64) -> Result<(), String> {
        let below = self.min.is_some_and(|m| value < m);
        let above = self.max.is_some_and(|m| value > m);
        if below || above {
            let lo = self.min.map_or_else(|| "-inf".to_string(), number);
            let hi = self.max.map_or_else(|| "inf".to_string(), number);
            return Err(format!("{} = {} is outside [{lo}, {hi}]", self.name, quantity(value, self.unit)));
        }
        Ok(())
    }

    /// `Err` unless `value` may be set for this variable (both standards' Set functions): it
    /// is finite and, for an input, within bounds. Parameters may pass through out-of-range
    /// values while several are set before initialization ends; the model checks them when
    /// it is built from them (at ExitInitializationMode, or at once for tunable ones).
    pub fn check_value(&self, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err(format!("{} = {value} is not finite; nothing was set", self.name));
        }
        if self.causality == Causality::Input {
            self.check_bounds(value).map_err(|e| format!("{e}; nothing was set"))?;
        }
        Ok(())
    }
}

//! The interface an instance was instantiated for, in either standard.

/// Co-simulation or Model Exchange (fmi2Instantiate's `fmuType`; FMI 3.0's
/// fmi3InstantiateCoSimulation or fmi3InstantiateModelExchange).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Interface {
    /// The importer integrates.
    ModelExchange,
    /// The FMU integrates between communication points.
    CoSimulation,
}

impl Interface {
    /// "Model Exchange", "co-simulation".
    pub fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "co-simulation",
        }
    }
}

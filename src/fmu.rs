//! The valve as an FMU: what the generic FMI layer needs to know of it, all from the
//! tables `build.rs` generates from the model description ([`crate::interface`]), and the
//! shared library's FMI 2.0 and FMI 3.0 symbols for co-simulation and Model Exchange.

use crate::interface::{self, vr, Inputs, Outputs, STATES};
use crate::model::Valve;
use fmu_core::fmu::variable::{BaseType, VariableInfo};
use fmu_core::fmu::Exported;
use fmu_core::fmu::OdeFmu;

crate::export_fmi2!(OdeFmu<Valve>);
crate::export_fmi3!(OdeFmu<Valve>);

impl Exported for Valve {
    const MODEL_IDENTIFIER: &'static str = interface::MODEL_IDENTIFIER;
    const GUID: &'static str = interface::GUID;
    const DEFAULT_START_TIME: f64 = interface::DEFAULT_START_TIME;
    const INPUTS: &'static [u32] = &Inputs::VRS;
    const OUTPUTS: &'static [u32] = &Outputs::VRS;
    const TOLERANCE: Option<u32> = Some(vr::SOLVER_RTOL);
    const MAX_STEPS: Option<u32> = Some(vr::SOLVER_MAX_STEPS);
    const STATES: usize = STATES.len();
    const TIME_VR: u32 = interface::TIME_VR;
    const FMI3_ARRAYS: &'static [(u32, usize)] = interface::FMI3_ARRAYS;

    fn variables() -> &'static [VariableInfo] {
        interface::VARIABLES
    }
    fn variable(base: BaseType, vr: u32) -> Option<&'static VariableInfo> {
        interface::variable(base, vr)
    }
    fn state_nominal(k: usize) -> f64 {
        STATES[k].nominal
    }
    fn state_index(vr: u32) -> Option<usize> {
        interface::state(vr).map(|s| (s.vr - STATES[0].vr) as usize)
    }
    fn derivative_index(vr: u32) -> Option<usize> {
        interface::state_of_derivative(vr).map(|s| (s.vr - STATES[0].vr) as usize)
    }
    fn state_position(&self, k: usize) -> Option<usize> {
        STATES.get(k).and_then(|s| self.layout.index(s.group, s.element))
    }
}

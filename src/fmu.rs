//! The valve as an FMU: what the generic FMI layer needs to know of it, all from the
//! tables `build.rs` generates from the model description ([`crate::interface`]), and the
//! shared library's FMI 2.0 and FMI 3.0 symbols for co-simulation and Model Exchange.

use crate::interface::{self, STATES};
use crate::model::Valve;
use fmu_core::fmu::{Exported, OdeFmu};

crate::export_fmi2!(OdeFmu<Valve>);
crate::export_fmi3!(OdeFmu<Valve>);

impl Exported for Valve {
    type Tables = interface::Tables;

    fn state_position(&self, k: usize) -> Option<usize> {
        STATES.get(k).and_then(|s| self.layout.index(s.group, s.element))
    }
}

//! The brake as an FMU: what the generic FMI layers need to know of it, all from the
//! tables `build.rs` generates from the model description ([`crate::interface`]), and the
//! shared library's FMI 2.0 and FMI 3.0 symbols for co-simulation and Model Exchange.

use crate::interface::{self, STATES};
use crate::model::{Brake, Layout};
use fmu_core::fmu::{Exported, OdeFmu};

fmu_core::export_fmi2!(OdeFmu<Brake>);
fmu_core::export_fmi3!(OdeFmu<Brake>);

impl Exported for Brake {
    type Tables = interface::Tables;

    fn state_position(&self, k: usize) -> Option<usize> {
        STATES.get(k).and_then(|s| Layout::index(s.group, s.element))
    }
}

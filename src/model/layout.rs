//! Where each state lives in the state vector.

use crate::interface::{StateGroup, STATES};

/// Indices of the states. The lumped states come first at fixed places; the
/// lines follow, their length set by the number of segments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Segments of the brake line.
    pub nb: usize,
    /// Segments of the return line.
    pub nr: usize,
    /// First of the `nb + 1` brake-line node pressures (port B first, actuator chamber last).
    pub brake_p: usize,
    /// First of the `nb` brake-line segment flows.
    pub brake_q: usize,
    /// First of the `nr + 1` return-line node pressures (port H first, relief inlet last).
    pub return_p: usize,
    /// First of the `nr` return-line segment flows.
    pub return_q: usize,
    /// Number of states.
    pub dim: usize,
}

impl Layout {
    /// Armature angle θ [rad] (Eq 2).
    pub const THETA: usize = 0;
    /// Armature angular velocity [rad/s].
    pub const OMEGA: usize = 1;
    /// Pilot load pressure pL [Pa] (Eq 4).
    pub const P_PILOT: usize = 2;
    /// Spool position xv (or xc of the prototype) [m] (Eq 5, 17).
    pub const X_SPOOL: usize = 3;
    /// Spool velocity [m/s].
    pub const V_SPOOL: usize = 4;
    /// Piston position y [m] (Eq 9).
    pub const Y_PISTON: usize = 5;
    /// Piston velocity [m/s].
    pub const V_PISTON: usize = 6;
    /// Relief cone lift xj [m] (Eq 13).
    pub const X_RELIEF: usize = 7;
    /// Relief cone velocity [m/s].
    pub const V_RELIEF: usize = 8;
    /// Relief control chamber pressure pcj [Pa] (Eq 12).
    pub const P_CONTROL: usize = 9;
    const LUMPED: usize = 10;

    /// The layout for lines of `nb` and `nr` segments.
    pub fn new(nb: usize, nr: usize) -> Layout {
        let brake_p = Self::LUMPED;
        let brake_q = brake_p + nb + 1;
        let return_p = brake_q + nb;
        let return_q = return_p + nr + 1;
        Layout { nb, nr, brake_p, brake_q, return_p, return_q, dim: return_q + nr }
    }

    /// Position in the state vector of entry `k` of a state group of the interface
    /// (`crate::interface::STATES`); `None` for an entry beyond the configured number of
    /// segments, which the interface declares for the largest lines.
    pub fn index(&self, group: StateGroup, k: usize) -> Option<usize> {
        let entry = |first: usize, len: usize| (k < len).then_some(first + k);
        match group {
            StateGroup::Theta => entry(Self::THETA, 1),
            StateGroup::Omega => entry(Self::OMEGA, 1),
            StateGroup::PPilot => entry(Self::P_PILOT, 1),
            StateGroup::XSpool => entry(Self::X_SPOOL, 1),
            StateGroup::VSpool => entry(Self::V_SPOOL, 1),
            StateGroup::YPiston => entry(Self::Y_PISTON, 1),
            StateGroup::VPiston => entry(Self::V_PISTON, 1),
            StateGroup::XRelief => entry(Self::X_RELIEF, 1),
            StateGroup::VRelief => entry(Self::V_RELIEF, 1),
            StateGroup::PControl => entry(Self::P_CONTROL, 1),
            StateGroup::BrakeP => entry(self.brake_p, self.nb + 1),
            StateGroup::BrakeQ => entry(self.brake_q, self.nb),
            StateGroup::ReturnP => entry(self.return_p, self.nr + 1),
            StateGroup::ReturnQ => entry(self.return_q, self.nr),
        }
    }

    /// Name of state `i` as the model description declares it (`spool.x`,
    /// `brake_line.q[1]`), for messages.
    pub fn name(&self, i: usize) -> String {
        STATES
            .iter()
            .find(|s| self.index(s.group, s.element) == Some(i))
            .map_or_else(|| format!("state {i}"), |s| s.name.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_are_named_as_the_model_description_declares_them() {
        let l = Layout::new(4, 2);
        assert_eq!(l.name(Layout::X_SPOOL), "spool.x");
        assert_eq!(l.name(Layout::P_CONTROL), "relief_valve.p_cj");
        assert_eq!(l.name(l.brake_p), "brake_line.p[0]");
        assert_eq!(l.name(l.brake_q), "brake_line.q[1]", "segment flows count from 1");
        assert_eq!(l.name(l.return_q + 1), "return_line.q[2]");
        assert_eq!(l.name(l.dim), format!("state {}", l.dim));
        let names: std::collections::BTreeSet<String> = (0..l.dim).map(|i| l.name(i)).collect();
        assert_eq!(names.len(), l.dim, "every state has its own name");
    }
}

//! Where each state lives in the state vector: the `layout` names of
//! `modelDescription/MainGearBrake.xml`'s `<States>`.

use crate::interface::StateGroup;

/// The state vector's positions (one vector for both couplings: in rig coupling the
/// hydraulic states rest, their derivatives 0).
pub struct Layout;

impl Layout {
    pub const V: usize = 0;
    pub const OMEGA: usize = 1;
    pub const X: usize = 2;
    pub const E_BRAKE: usize = 3;
    pub const E_TYRE: usize = 4;
    pub const E_DRAG: usize = 5;
    pub const W: usize = 6;
    pub const Y: usize = 7;
    pub const VP: usize = 8;
    pub const V_IN: usize = 9;
    pub const V_LEAK: usize = 10;
    pub const E_IN: usize = 11;
    /// Number of states.
    pub const DIM: usize = 12;

    /// The position of a state group's element (every group is a single state).
    pub fn index(group: StateGroup, element: usize) -> Option<usize> {
        if element != 0 {
            return None;
        }
        Some(match group {
            StateGroup::V => Self::V,
            StateGroup::Omega => Self::OMEGA,
            StateGroup::X => Self::X,
            StateGroup::EBrake => Self::E_BRAKE,
            StateGroup::ETyre => Self::E_TYRE,
            StateGroup::EDrag => Self::E_DRAG,
            StateGroup::W => Self::W,
            StateGroup::Y => Self::Y,
            StateGroup::Vp => Self::VP,
            StateGroup::VIn => Self::V_IN,
            StateGroup::VLeak => Self::V_LEAK,
            StateGroup::EIn => Self::E_IN,
        })
    }
}

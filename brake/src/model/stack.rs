//! The heat-sink stack: past the running clearance the pistons compress it (one stiffness
//! and damping for the whole stack), and its clamp force gives the friction torque of its
//! faces (cosim/Wheel.py, cosim/AircraftBrake.py):
//!
//! ```text
//! F_clamp = max(k·(y − clearance) + d·v, 0) for y > clearance, else 0   (the clamp never pulls)
//! T_brake = n_faces·μ·r_mean·F_clamp·tanh(ω/ω_eps)
//! ```
//!
//! Both kinks (contact at the clearance, the clamp's release) are rounded with
//! [`pos`](hydraulics::smooth::pos): the contact over 1 µm of stroke, the release over the force
//! of 1 µm of compression, weighted by the contact's ramp (out of contact exactly 0). The torque fades below `ω_eps` so that the wheel does not turn
//! backwards under a held clamp (a dry-friction stick modelled as a steep viscous law).

use crate::interface::StackParameters;
use hydraulics::smooth::{pos, pos_dz};

/// Width of the contact's rounding [m].
pub const CONTACT_WIDTH: f64 = 1e-6;

/// The stack's clamp force and its rate at the held velocity (`dF/dt` with `dv/dt = 0`,
/// what `F_reaction_dot` tells the valve), at stroke `y`, velocity `v`, the clearance `c`.
#[inline]
pub fn clamp(p: &StackParameters, clearance: f64, y: f64, v: f64) -> (f64, f64) {
    let pen = y - clearance;
    let contact = pos_dz(pen, CONTACT_WIDTH);
    let push = p.k * pos(pen, CONTACT_WIDTH) + p.d * v * contact;
    let release = p.k * CONTACT_WIDTH;
    // The release's rounding weighted by the contact, so that out of contact the clamp is 0.
    let held = pos(push, release);
    let ramp = if pen.abs() < CONTACT_WIDTH { v / (2.0 * CONTACT_WIDTH) } else { 0.0 };
    (held * contact, pos_dz(push, release) * p.k * contact * contact * v + held * ramp)
}

/// Torque per newton of clamp force [m]: `n_faces·μ·r_mean`.
#[inline]
pub fn torque_arm(p: &StackParameters) -> f64 {
    f64::from(p.n_faces) * p.mu * p.r_mean
}

/// The brake torque of the clamp force `f` on the wheel turning at `omega`.
#[inline]
pub fn torque(p: &StackParameters, f: f64, omega: f64, omega_eps: f64) -> f64 {
    torque_arm(p) * f * (omega / omega_eps).tanh()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Parameters;

    #[test]
    fn the_clamp_is_the_stack_spring_past_the_clearance_and_never_pulls() {
        let p = Parameters::default().stack;
        let c = 5e-4;
        assert_eq!(clamp(&p, c, 0.0, 0.0), (0.0, 0.0));
        let (f, df) = clamp(&p, c, c + 1e-4, 1e-3);
        assert!((f - (p.k * 1e-4 + p.d * 1e-3)).abs() < 1e-9 * f, "{f}");
        assert!((df - p.k * 1e-3).abs() < 1e-9 * df, "{df}");
        // Retracting fast: the damper would pull; the clamp is 0.
        assert_eq!(clamp(&p, c, c + 1e-5, -1.0).0, 0.0);
        assert_eq!(torque_arm(&p), 8.0 * 0.35 * 0.17);
        assert!((torque(&p, 1e4, 1e3, 0.5) - 1e4 * torque_arm(&p)).abs() < 1e-9);
        assert_eq!(torque(&p, 1e4, 0.0, 0.5), 0.0);
    }
}

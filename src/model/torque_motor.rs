//! Permanent-magnet torque motor with the armature / jet-pipe assembly (Eq 1-2).

use super::smooth::{lower_stop, saturate, upper_stop};
use crate::interface::TorqueMotorParameters;

/// Pole-piece contact stiffness [N·m/rad] and its regularisation width [rad].
const STOP_STIFFNESS: f64 = 50.0 * 21.5;
const STOP_WIDTH: f64 = 1e-8;

/// Current the magnetic circuit turns into torque: linear up to about the rated
/// current, then smoothly saturating at 1.5 × `i_max` (beyond the rated range
/// the pole pieces saturate; departs from Eq 1, which is linear).
pub fn effective_current(p: &TorqueMotorParameters, current: f64) -> f64 {
    saturate(current, 1.5 * p.i_max)
}

/// Angular acceleration of the armature (Eq 1 into Eq 2):
/// `Ja·θ'' = Kt·Δi + Km·θ − Ba·θ' − Ka·θ − T_fb`, plus the pole-piece stops at
/// ±`theta_max`. `feedback_torque` is the torque of the prototype's feedback
/// spring (Eq 17); 0 for the TSBPSV.
/// `stop_damping` is [`stop_damping`]`(p)`, which the caller computes once.
pub fn acceleration(
    p: &TorqueMotorParameters,
    current: f64,
    theta: f64,
    omega: f64,
    feedback_torque: f64,
    stop_damping: f64,
    smoothing: f64,
) -> f64 {
    let electromagnetic = p.Kt * effective_current(p, current) + p.Km * theta; // Eq 1
    let w = STOP_WIDTH * smoothing;
    let stops = upper_stop(theta, omega, p.theta_max, STOP_STIFFNESS, stop_damping, w)
        + lower_stop(theta, omega, -p.theta_max, STOP_STIFFNESS, stop_damping, w);
    (electromagnetic - p.Ba * omega - p.Ka * theta - feedback_torque + stops) / p.Ja
    // Eq 2
}

/// Critical damping of the pole-piece contact, `2·√(k·Ja)` [N·m·s/rad].
pub fn stop_damping(p: &TorqueMotorParameters) -> f64 {
    2.0 * (STOP_STIFFNESS * p.Ja).sqrt()
}

/// Static deflection for a current, with no feedback torque: `θ = Kt·Δi/(Ka − Km)`.
pub fn static_angle(p: &TorqueMotorParameters, current: f64, feedback_stiffness: f64) -> f64 {
    p.Kt * effective_current(p, current) / (p.Ka - p.Km + feedback_stiffness)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Parameters;
    use crate::model::test_support::{close, slope};

    /// Eq 1 into Eq 2 off the pole pieces and below saturation, term by term.
    #[test]
    fn the_armature_accelerates_by_eq_1_and_eq_2() {
        let p = Parameters::default().torque_motor;
        let c = stop_damping(&p);
        let (i, th, om, tf) = (0.1 * p.i_max, 0.2 * p.theta_max, 3.0, 1e-3);
        let a = |i: f64, th: f64, om: f64, tf: f64| acceleration(&p, i, th, om, tf, c, 1.0);
        let expected = (p.Kt * effective_current(&p, i) + p.Km * th - p.Ba * om - p.Ka * th - tf) / p.Ja;
        assert!(
            (a(i, th, om, tf) - expected).abs() < 1e-12 * (p.Ka * th / p.Ja),
            "{} against {expected}",
            a(i, th, om, tf)
        );
        // Below a tenth of the rated current the magnetic circuit is linear (Eq 1).
        close(slope(|i| a(i, th, om, tf), i, 1e-6), p.Kt / p.Ja, "d/di");
        close(slope(|t| a(i, t, om, tf), th, 1e-7), (p.Km - p.Ka) / p.Ja, "d/dtheta");
        close(slope(|w| a(i, th, w, tf), om, 1e-3), -p.Ba / p.Ja, "d/domega");
        close(slope(|f| a(i, th, om, f), tf, 1e-5), -1.0 / p.Ja, "d/dT_fb");
        // At rest at the static angle nothing moves, with and without a feedback spring
        // (the prototype's, Eq 17: its torque k·θ).
        for k in [0.0, 4.0] {
            let th0 = static_angle(&p, i, k);
            assert!(a(i, th0, 0.0, k * th0).abs() < 1e-9 * (p.Ka * th0 / p.Ja).abs(), "feedback {k}");
        }
        // Saturation: within 0.1 % of linear at the rated current's half, bounded at 1.5 i_max.
        assert!((effective_current(&p, 0.5 * p.i_max) / (0.5 * p.i_max) - 1.0).abs() < 1e-3);
        assert!(effective_current(&p, 100.0 * p.i_max) <= 1.5 * p.i_max);
        assert_eq!(effective_current(&p, -0.3 * p.i_max), -effective_current(&p, 0.3 * p.i_max));
    }

    /// The pole pieces: critically damped, pushing back with their stiffness.
    #[test]
    fn the_pole_pieces_stop_the_armature() {
        let p = Parameters::default().torque_motor;
        let c = stop_damping(&p);
        assert!((c * c - 4.0 * STOP_STIFFNESS * p.Ja).abs() < 1e-12 * c * c);
        for (th, push) in [(p.theta_max + 1e-5, -STOP_STIFFNESS * 1e-5), (-p.theta_max - 1e-5, STOP_STIFFNESS * 1e-5)] {
            let free = (p.Km - p.Ka) * th / p.Ja;
            let contact = (acceleration(&p, 0.0, th, 0.0, 0.0, c, 1.0) - free) * p.Ja;
            assert!((contact - push).abs() < 1e-3 * push.abs(), "at {th} rad: {contact} against {push}");
        }
        // Against 0.1 N·m, more than the saturated motor's 1.5·Kt·i_max, the armature
        // stays within 1 % of the gap beyond the pole piece (static balance by bisection).
        let torque = 0.1;
        assert!(torque > 1.5 * p.Kt * p.i_max);
        let (mut lo, mut hi) = (p.theta_max, 2.0 * p.theta_max);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if acceleration(&p, 0.0, mid, 0.0, -torque, c, 1.0) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!(lo - p.theta_max < 0.01 * p.theta_max, "{} rad beyond the pole piece", lo - p.theta_max);
    }
}

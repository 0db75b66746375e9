//! Jet-pipe amplifier: the pilot stage (Eq 3-4) and the jet nozzle flow (Eq 16).

use super::smooth::{orifice, pos, saturate};
use crate::interface::JetPipeParameters;

/// Flow and pressure coefficients at a supply pressure `p_supply`.
///
/// Table 1 gives `kq` and `kc` at the rig's 15 MPa (`p_ref`). The jet velocity
/// scales with √ps and the recovered pressure with ps, so `kq ∝ √ps` and
/// `kc ∝ 1/√ps`; the blocked load pressure at a given angle is then
/// proportional to supply pressure (departure: the paper keeps both constant,
/// having run at one supply pressure only).
fn coefficients(p: &JetPipeParameters, p_supply: f64) -> (f64, f64) {
    let floor = 0.02 * p.p_ref;
    let ratio = pos(p_supply - floor, 0.01 * floor) + floor;
    let s = (ratio / p.p_ref).sqrt();
    (p.kq * s, p.kc / s)
}

/// Load flow of the jet-pipe amplifier (Eq 3): `Qf = kq·r·θ − kc·pL`.
///
/// The jet displacement term saturates so that the blocked load pressure
/// `kq·r·θ/kc` cannot exceed `recovery · ps`: once the jet is fully over one
/// receiver, more deflection gives no more pressure.
pub fn load_flow(p: &JetPipeParameters, p_supply: f64, theta: f64, p_load: f64) -> f64 {
    let (kq, kc) = coefficients(p, p_supply);
    let limit = kc * p.recovery * p_supply.max(0.0) + 1e-30;
    saturate(kq * p.r * theta, limit) - kc * p_load
}

/// Blocked load pressure: the pilot pressure at which `Qf = 0`.
pub fn blocked_pressure(p: &JetPipeParameters, p_supply: f64, theta: f64) -> f64 {
    let (_, kc) = coefficients(p, p_supply);
    load_flow(p, p_supply, theta, 0.0) / kc
}

/// Rate of change of the pilot load pressure (Eq 4, with the derivatives the
/// extraction lost): `pL' = β/Vcv · (Qf − A1·xv')`.
pub fn load_pressure_rate(p: &JetPipeParameters, beta: f64, q_load: f64, a1: f64, v_spool: f64) -> f64 {
    beta / p.Vcv * (q_load - a1 * v_spool)
}

/// Jet nozzle flow `Qs` (Eq 16): from supply through the nozzle, always
/// discharging to the return chamber at `p_return`.
pub fn nozzle_flow(p: &JetPipeParameters, rho: f64, p_supply: f64, p_return: f64) -> f64 {
    let area = std::f64::consts::FRAC_PI_4 * p.d_nozzle * p.d_nozzle;
    orifice(p.Cd_nozzle * area, p_supply - p_return, rho, 1e4)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Parameters;

    /// Eq 3 at Table 1's supply pressure, `Qf = kq·r·θ − kc·pL`, and its scaling with the
    /// supply: `kq ∝ √ps`, `kc ∝ 1/√ps`, the blocked pressure ∝ ps.
    #[test]
    fn the_pilot_stage_passes_eq_3s_flow_scaled_with_the_supply() {
        let p = Parameters::default().jet_pipe;
        let (th, pl) = (1e-5, 0.5e6);
        let q = load_flow(&p, p.p_ref, th, pl);
        let expected = p.kq * p.r * th - p.kc * pl;
        assert!((q - expected).abs() < 1e-9 * (p.kq * p.r * th).abs(), "{q} against {expected}");
        for ratio in [0.25, 2.0] {
            let ps = ratio * p.p_ref;
            let s = ratio.sqrt();
            let q = load_flow(&p, ps, th, pl);
            let expected = p.kq * s * p.r * th - p.kc / s * pl;
            assert!((q - expected).abs() < 1e-9 * (p.kq * p.r * th).abs(), "ps {ps}: {q} against {expected}");
            let blocked = blocked_pressure(&p, ps, th) / blocked_pressure(&p, p.p_ref, th);
            assert!((blocked - ratio).abs() < 1e-9, "blocked pressure ratio {blocked} at {ratio} ps");
        }
        // Fully over one receiver: no more than the recovered share of the supply.
        let full = blocked_pressure(&p, p.p_ref, 1.0);
        assert!(full <= p.recovery * p.p_ref * (1.0 + 1e-12) && full > 0.99 * p.recovery * p.p_ref, "{full}");
        assert_eq!(load_flow(&p, p.p_ref, -th, -pl), -load_flow(&p, p.p_ref, th, pl));
    }

    /// A collapsing supply: below 2 % of `p_ref` the coefficients stop scaling (`kc` stays
    /// finite), through a corner 1 % of that floor wide.
    #[test]
    fn the_coefficients_stop_scaling_below_the_supply_floor() {
        let p = Parameters::default().jet_pipe;
        let floor = 0.02 * p.p_ref;
        let kc_at = |ps: f64| -load_flow(&p, ps, 0.0, 1.0);
        // At the floor itself the corner adds a quarter of its width (`pos(0, w) = w/4`).
        let at_floor = p.kc / (1.0025 * floor / p.p_ref).sqrt();
        assert!((kc_at(floor) - at_floor).abs() < 1e-9 * at_floor, "{} against {at_floor}", kc_at(floor));
        // Below it (beyond the corner), the floor's value; above, the plain scaling.
        let below = p.kc / (0.02f64).sqrt();
        for ps in [0.0, -1e6] {
            assert!((kc_at(ps) - below).abs() < 1e-12 * below, "ps {ps}: {} against {below}", kc_at(ps));
        }
        let above = p.kc / (0.1f64).sqrt();
        assert!((kc_at(0.1 * p.p_ref) - above).abs() < 1e-6 * above);
        assert!(load_flow(&p, 0.0, 1e-3, 0.0).abs() <= 1e-20, "no supply, no drive");
    }

    /// Eq 4 and Eq 16.
    #[test]
    fn the_pilot_chamber_and_the_nozzle() {
        let p = Parameters::default().jet_pipe;
        let (beta, q, a1, v) = (1.2e9, 2e-7, 3e-5, 0.004);
        let rate = load_pressure_rate(&p, beta, q, a1, v);
        assert!((rate - beta / p.Vcv * (q - a1 * v)).abs() < 1e-12 * rate.abs());
        assert!(load_pressure_rate(&p, beta, 0.0, a1, v) < 0.0);
        let (rho, dp): (f64, f64) = (850.0, 14.4e6);
        let area = std::f64::consts::PI / 4.0 * p.d_nozzle * p.d_nozzle;
        let expected = p.Cd_nozzle * area * (2.0 * dp / rho).sqrt();
        let qs = nozzle_flow(&p, rho, dp + 0.6e6, 0.6e6);
        assert!((qs - expected).abs() < 1e-6 * expected, "{qs} against {expected}");
    }
}

//! Power spool of the TSBPSV with feedback channels at both ends (Eq 5), and
//! the metering edges shared by both valves (Eq 6-7).

use super::smooth::{lower_stop, pos, upper_stop};
use crate::interface::SpoolParameters;

/// End-stop contact stiffness [N/m] and regularisation width [m] of the spool.
pub const STOP_STIFFNESS: f64 = 2e7;
const STOP_WIDTH: f64 = 1e-9;
/// Width [m] of the smooth positive part used for the metering openings.
const OPENING_WIDTH: f64 = 1e-8;

/// Critical damping `2·√(k·m)` [N·s/m] of the end-stop contact of a spool of mass `mass`.
pub fn stop_damping(mass: f64) -> f64 {
    2.0 * (STOP_STIFFNESS * mass).sqrt()
}

/// Contact force of the spool's end stops at ±`x_max`, damped by `damping`
/// ([`stop_damping`] of the spool's mass: critically).
/// `smoothing` scales the regularisation widths (1 by default; see [`crate::model::Valve::smoothing`]).
pub fn stop_force(x_max: f64, damping: f64, x: f64, v: f64, smoothing: f64) -> f64 {
    let w = STOP_WIDTH * smoothing;
    upper_stop(x, v, x_max, STOP_STIFFNESS, damping, w) + lower_stop(x, v, -x_max, STOP_STIFFNESS, damping, w)
}

/// Spool acceleration (Eq 5):
/// `Mv·xv'' = pL·A1 + ph·A2 − pb·A2 − Bv·xv' − K·(xv + xv0) + F_flow`, plus the end stops.
/// `p_b` and `p_h` are the pressures at the valve's ports B and H, which the
/// feedback channels connect to the two spool ends; `flow_force` is the steady flow
/// force `F_flow` of the metering jets ([`MeteringFlows::flow_force`]), of which Eq 5's
/// `−Kf·xv` is the linearisation; `stop_damping` is [`stop_damping`]`(p.Mv)`.
#[allow(clippy::too_many_arguments)]
pub fn acceleration(
    p: &SpoolParameters,
    p_load: f64,
    p_b: f64,
    p_h: f64,
    flow_force: f64,
    x: f64,
    v: f64,
    stop_damping: f64,
    smoothing: f64,
) -> f64 {
    let hydraulic = p_load * p.A1 + (p_h - p_b) * p.A2 + flow_force;
    let springs = p.K * (x + p.x_v0);
    (hydraulic - p.Bv * v - springs + stop_force(p.x_max, stop_damping, x, v, smoothing)) / p.Mv
}

/// Flows through the two metering edges of the middle land (Eq 7, regularised).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeteringFlows {
    /// P1 → B, through the edge that opens for `xv > 0` [m³/s].
    pub supply_to_brake: f64,
    /// B → H, through the edge that opens for `xv < 0` [m³/s].
    pub brake_to_return: f64,
    /// Steady flow force of both jets on the spool, positive in `+xv` [N]: each jet
    /// pulls its edge shut with `2·Cd·Cv·cos θ·A·Δp` (Merritt 1967, §4.7).
    pub flow_force: f64,
}

/// Metering flows for spool position `x` (Eq 6-7).
///
/// Eq 7 switches the square-root law between the P1→B edge (`xv > 0`) and the
/// B→H edge (`xv < 0`) with `sign(xv)`. Here both edges are computed at once
/// with an underlap `u`: openings `W·(u + xv)⁺` and `W·(u − xv)⁺`, so near null
/// both are slightly open, the centre leakage of a real pressure-control spool,
/// and the pressure gain is finite. Each edge uses the orifice law with a
/// laminar region (`dp_tr`). With `u = 0` and away from null this is Eq 7.
///
/// The jet leaving each edge at the angle θ (`jet_angle`, 69° for a sharp edge) carries
/// the momentum flux `ρ·Q²/(Cc·A)·cos θ = 2·Cd·Cv·cos θ·A·Δp`, whose axial reaction
/// pulls the edge shut (Merritt 1967, §4.7): the P1→B jet towards `−xv`, the B→H jet
/// towards `+xv`. Eq 5 lumps this force as the stiffness `Kf·xv`; here it is computed, so
/// it grows with the opening *and* the pressure drop across the edge: during a step it is
/// strongest when the target is low and the supply edge sees most of the supply pressure.
/// `jet` is [`flow_force_coefficient`]`(p)`, computed once per valve.
// The arguments are the equation's quantities, each named as in MODEL.md.
#[allow(clippy::too_many_arguments)]
pub fn metering(
    p: &SpoolParameters,
    jet: f64,
    rho: f64,
    x: f64,
    p_s: f64,
    p_b: f64,
    p_h: f64,
    smoothing: f64,
) -> MeteringFlows {
    let w = OPENING_WIDTH * smoothing;
    let open_pb = p.W * pos(p.underlap + x, w);
    let open_bh = p.W * pos(p.underlap - x, w);
    let (supply_to_brake, drop_pb) = edge(p.Cd * open_pb, p_s - p_b, rho, p.dp_tr);
    let (brake_to_return, drop_bh) = edge(p.Cd * open_bh, p_b - p_h, rho, p.dp_tr);
    MeteringFlows { supply_to_brake, brake_to_return, flow_force: jet * (open_bh * drop_bh - open_pb * drop_pb) }
}

/// `k_f = 2·Cd·Cv·cos θ` of the steady flow force `k_f·A·Δp` of a metering jet.
pub fn flow_force_coefficient(p: &SpoolParameters) -> f64 {
    2.0 * p.Cd * p.Cv * p.jet_angle.cos()
}

/// One edge of effective area `cd_a` under the drop `dp`: its flow ([`orifice`](super::smooth::orifice), the same
/// operations) and the drop that drives its jet, `dp²/sqrt(dp² + dp_tr²)`: `|dp|` in the
/// turbulent range, falling off as `dp²/dp_tr` in the laminar one, where the jet's
/// momentum vanishes (the steady flow force is `ρ·Q²·cos θ/(Cc·A)`). One square root
/// serves both.
#[inline]
fn edge(cd_a: f64, dp: f64, rho: f64, dp_tr: f64) -> (f64, f64) {
    let r = (dp * dp + dp_tr * dp_tr).sqrt();
    (cd_a * (2.0 / rho).sqrt() * dp / r.sqrt(), dp * dp / r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_support::{close, slope};

    /// The end stops are critically damped springs: `c² = 4·k·m`, and 1 µm beyond either
    /// end the spool is pushed back by the stiffness alone when at rest.
    #[test]
    fn the_end_stops_push_back_critically_damped() {
        for mass in [1e-3, 0.02] {
            let c = stop_damping(mass);
            assert!((c * c - 4.0 * STOP_STIFFNESS * mass).abs() < 1e-12 * c * c, "mass {mass}: damping {c}");
        }
        let (x_max, c) = (0.3e-3, stop_damping(0.01));
        for (x, push) in [(x_max + 1e-6, -STOP_STIFFNESS * 1e-6), (-x_max - 1e-6, STOP_STIFFNESS * 1e-6)] {
            let f = stop_force(x_max, c, x, 0.0, 1.0);
            assert!((f - push).abs() < 1e-3 * push.abs(), "at {x} m: {f} N against {push} N");
            // Moving further in, the damping adds to it.
            let v = -push.signum() * 0.01;
            let moving = stop_force(x_max, c, x, v, 1.0);
            assert!((moving - f + c * v).abs() < 1e-3 * c * 0.01, "at {x} m moving: {moving} N");
        }
        assert_eq!(stop_force(x_max, c, 0.5 * x_max, 0.1, 1.0), 0.0);
    }

    /// Eq 5 off the stops, term by term: the value and each partial derivative against the
    /// force balance written out here.
    #[test]
    fn the_spool_accelerates_by_its_force_balance_eq_5() {
        let p = crate::interface::Parameters::default().spool;
        let c = stop_damping(p.Mv);
        let (pl, pb, ph, ff, x, v) = (0.3e6, 5e6, 0.6e6, -2.0, 0.3 * p.x_max, 0.05);
        let a = |pl: f64, pb: f64, ph: f64, ff: f64, x: f64, v: f64| acceleration(&p, pl, pb, ph, ff, x, v, c, 1.0);
        let expected = (pl * p.A1 + ph * p.A2 - pb * p.A2 - p.Bv * v - p.K * (x + p.x_v0) + ff) / p.Mv;
        let value = a(pl, pb, ph, ff, x, v);
        assert!((value - expected).abs() < 1e-12 * (pb * p.A2 / p.Mv), "{value} against {expected}");
        close(slope(|v| a(pl, pb, ph, ff, x, v), v, 1e-3), -p.Bv / p.Mv, "d/dv");
        close(slope(|q| a(q, pb, ph, ff, x, v), pl, 1e3), p.A1 / p.Mv, "d/dpL");
        close(slope(|q| a(pl, q, ph, ff, x, v), pb, 1e3), -p.A2 / p.Mv, "d/dpb");
        close(slope(|q| a(pl, pb, q, ff, x, v), ph, 1e3), p.A2 / p.Mv, "d/dph");
        close(slope(|f| a(pl, pb, ph, f, x, v), ff, 1e-2), 1.0 / p.Mv, "d/dF");
        close(slope(|y| a(pl, pb, ph, ff, y, v), x, 1e-8), -p.K / p.Mv, "d/dx");
    }

    /// One edge open wide in the turbulent range: its jet pulls it shut with Merritt's
    /// `2·Cd·Cv·cos θ·A·Δp` (Merritt 1967, §4.7), `A = W·(u + xv)`, and it passes
    /// `Cd·A·sqrt(2Δp/ρ)` (Eq 7).
    #[test]
    fn an_open_edge_passes_eq_7s_flow_and_feels_merritts_flow_force() {
        let p = crate::interface::Parameters::default().spool;
        let (rho, ps, pb, ph) = (850.0, 15e6, 5e6, 0.6e6);
        let k = flow_force_coefficient(&p);
        assert!((k - 2.0 * p.Cd * p.Cv * p.jet_angle.cos()).abs() < 1e-15, "k_f {k}");
        for x in [0.5 * p.x_max, -0.5 * p.x_max] {
            let m = metering(&p, k, rho, x, ps, pb, ph, 1.0);
            let (area, dp, sign) =
                if x > 0.0 { (p.W * (p.underlap + x), ps - pb, -1.0) } else { (p.W * (p.underlap - x), pb - ph, 1.0) };
            let q = p.Cd * area * (2.0 * dp / rho).sqrt();
            let flow = if x > 0.0 { m.supply_to_brake } else { m.brake_to_return };
            assert!((flow - q).abs() < 1e-4 * q, "x {x}: {flow} against {q} m3/s");
            let force = sign * 2.0 * p.Cd * p.Cv * p.jet_angle.cos() * area * dp;
            assert!((m.flow_force - force).abs() < 1e-4 * force.abs(), "x {x}: {} against {force} N", m.flow_force);
        }
        // In the laminar range the jet's momentum vanishes: the drop that drives it falls
        // off as dp²/dp_tr (`edge`), so the pull does.
        let x = 0.5 * p.x_max;
        let dp = 0.01 * p.dp_tr;
        let m = metering(&p, k, rho, x, pb + dp, pb, ph, 1.0);
        let area = p.W * (p.underlap + x);
        let laminar = -k * area * dp * dp / (dp * dp + p.dp_tr * p.dp_tr).sqrt();
        assert!((m.flow_force - laminar).abs() < 1e-6 * laminar.abs() + 1e-12, "{} against {laminar} N", m.flow_force);
        assert!(m.flow_force.abs() < 0.02 * k * area * dp, "laminar pull {} N", m.flow_force);
    }
}

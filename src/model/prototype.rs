//! Power stage of the prototype brake pressure servo valve (Eq 17, 19).
//!
//! The extracted Eq 17 reads `(pb2 − ph)·Ac − Kfg·(r·ψ + xc) − 2·Kc·xc = Mc·xc'' + Bc·xc'`.
//! Written as a force balance on the spool in the opening direction, with the
//! pilot drive the prototype shares with the TSBPSV (same torque motor and jet
//! pipe) and the return-oil positive feedback the paper blames for the steady
//! error:
//!
//! `Mc·xc'' = A1·pL − (pb − ph)·Ac + A_h·ph − Kfg·(r_f·θ + xc) − 2·Kc·xc − Bc·xc' + F_flow`
//!
//! - the brake pressure feeds back on the stepped shoulder `Ac` (no separate end
//!   channels), against the pilot drive;
//! - the feedback spring between armature and spool (stiffness `Kfg`, length
//!   `r_f`) pushes the spool back and puts the torque `Kfg·r_f·(r_f·θ + xc)` on
//!   the armature (Eq 2);
//! - return pressure acts on an unbalanced area `A_h` in the opening direction:
//!   a rise of `ph` opens P1→B further (positive feedback), so the steady brake
//!   pressure depends on the back pressure;
//! - the steady flow force `F_flow` of the metering jets, computed as for the TSBPSV
//!   (the two valves share the metering edges, `spool::metering`).
//!
//! The sign of the `(pb − ph)·Ac` term is the one that makes the pressure loop
//! stable; the extraction lost it. Steady state (Eq 19):
//! `pb = ph + (A1·pL + A_h·ph − Kfg·(r_f·θ + xc) − 2·Kc·xc)/Ac`.

use super::spool::stop_force;
use crate::interface::{PrototypeParameters, SpoolParameters};

/// Torque of the feedback spring on the armature (opposes θ) [N·m].
pub fn feedback_torque(p: &PrototypeParameters, theta: f64, x: f64) -> f64 {
    p.Kfg * p.r_f * (p.r_f * theta + x)
}

/// Prototype spool acceleration (Eq 17 reconstructed, see the module docs).
/// The spool bore, pilot area `A1` and travel `x_max` are those of `spool`;
/// `stop_damping` is `spool::stop_damping(p.Mc)`.
#[allow(clippy::too_many_arguments)]
pub fn acceleration(
    p: &PrototypeParameters,
    spool: &SpoolParameters,
    p_load: f64,
    p_b: f64,
    p_h: f64,
    flow_force: f64,
    theta: f64,
    x: f64,
    v: f64,
    stop_damping: f64,
    smoothing: f64,
) -> f64 {
    let hydraulic = spool.A1 * p_load - (p_b - p_h) * p.Ac + p.A_h * p_h + flow_force;
    let springs = p.Kfg * (p.r_f * theta + x) + 2.0 * p.Kc * x;
    (hydraulic - springs - p.Bc * v + stop_force(spool.x_max, stop_damping, x, v, smoothing)) / p.Mc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Parameters;
    use crate::model::test_support::{close, slope};

    /// Eq 17 as reconstructed (module docs), term by term off the stops, and the
    /// feedback spring's torque on the armature.
    #[test]
    fn the_prototype_spool_accelerates_by_eq_17() {
        let params = Parameters::default();
        let (p, s) = (&params.prototype, &params.spool);
        let c = crate::model::spool::stop_damping(p.Mc);
        let (pl, pb, ph, ff, th, x, v) = (0.3e6, 5e6, 0.6e6, -2.0, 1e-3, 0.3 * s.x_max, 0.05);
        let a = |pl: f64, pb: f64, ph: f64, ff: f64, th: f64, x: f64, v: f64| {
            acceleration(p, s, pl, pb, ph, ff, th, x, v, c, 1.0)
        };
        let expected =
            (s.A1 * pl - (pb - ph) * p.Ac + p.A_h * ph - p.Kfg * (p.r_f * th + x) - 2.0 * p.Kc * x - p.Bc * v + ff)
                / p.Mc;
        let value = a(pl, pb, ph, ff, th, x, v);
        assert!((value - expected).abs() < 1e-12 * pb * p.Ac / p.Mc, "{value} against {expected}");
        close(slope(|q| a(q, pb, ph, ff, th, x, v), pl, 1e3), s.A1 / p.Mc, "d/dpL");
        close(slope(|q| a(pl, q, ph, ff, th, x, v), pb, 1e3), -p.Ac / p.Mc, "d/dpb");
        close(slope(|q| a(pl, pb, q, ff, th, x, v), ph, 1e3), (p.Ac + p.A_h) / p.Mc, "d/dph");
        close(slope(|f| a(pl, pb, ph, f, th, x, v), ff, 1e-2), 1.0 / p.Mc, "d/dF");
        close(slope(|t| a(pl, pb, ph, ff, t, x, v), th, 1e-6), -p.Kfg * p.r_f / p.Mc, "d/dtheta");
        close(slope(|y| a(pl, pb, ph, ff, th, y, v), x, 1e-8), -(p.Kfg + 2.0 * p.Kc) / p.Mc, "d/dx");
        close(slope(|w| a(pl, pb, ph, ff, th, x, w), v, 1e-3), -p.Bc / p.Mc, "d/dv");
        let torque = feedback_torque(p, th, x);
        assert!((torque - p.Kfg * p.r_f * (p.r_f * th + x)).abs() < 1e-15 * torque.abs().max(1e-12));
        assert!(feedback_torque(p, th, 0.0) > 0.0 && feedback_torque(p, 0.0, x) > 0.0, "it opposes both");
    }
}

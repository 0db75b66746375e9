//! The oil volume balance at every state, not only over a run: the rate of change of the
//! stored volume along the model's own derivatives is the net flow across the circuit's
//! boundary, `d/dt stored = Q_supply − Q_relief − Q_leak`. Each internal flow (metering
//! edges, segments, the relief valve's inlet and control chamber) leaves one volume and
//! enters another, so a flow with a wrong sign or a lost term anywhere in the derivatives
//! breaks it, where a run that starts and ends at rest can hide it.

use super::*;
use crate::interface::ValveType;

/// States about the equilibrium at `current`, every pressure, lift and velocity moved by
/// a different deterministic amount, so that every flow and every chamber is active.
fn stirred_states(v: &Valve, current: f64) -> Vec<Vec<f64>> {
    let x0 = v.equilibrium(&inputs(current, 15e6)).unwrap();
    let nominal = v.nominal();
    (1..=4)
        .map(|k| {
            x0.iter()
                .zip(&nominal)
                .enumerate()
                .map(|(i, (x, n))| {
                    let phase = (1.7 * (i + 3 * k) as f64).sin();
                    x + 0.05 * phase * (x.abs() + *n)
                })
                .collect()
        })
        .collect()
}

/// `d/dt stored_volume` along the derivatives at `x`, by central differences in time.
fn stored_rate(v: &Valve, x: &[f64], dx: &[f64]) -> f64 {
    let eps = 1e-8;
    let along = |s: f64| v.stored_volume(&x.iter().zip(dx).map(|(x, d)| x + s * d).collect::<Vec<_>>());
    (along(eps) - along(-eps)) / (2.0 * eps)
}

#[test]
fn the_volume_balance_holds_at_every_state_of_both_valves() {
    for valve in [ValveType::Tsbpsv, ValveType::Prototype] {
        let v = Valve::new(params(valve)).unwrap();
        for current in [0.0, 0.02, -0.01] {
            for x in stirred_states(&v, current) {
                let u = inputs(current, 15e6);
                let mut dx = vec![0.0; v.dim()];
                v.derivatives(&x, &u, &mut dx);
                let (o, f) = (v.outputs(&x, &u), v.flows(&x, &u));
                let net = o.Q_supply - o.Q_relief - f.actuator_leakage;
                let rate = stored_rate(&v, &x, &dx);
                // The flows' scale: the largest across the boundary or inside.
                let scale = [o.Q_supply, o.Q_relief, f.supply_to_brake, f.brake_to_return, f.control, f.pilot]
                    .iter()
                    .fold(0.0f64, |m, q| m.max(q.abs()));
                // Measured 4.5e-9 of the scale at most (the central difference's error).
                assert!(
                    (rate - net).abs() < 5e-8 * scale,
                    "{valve:?} at {current} A: d/dt stored {rate:e}, net inflow {net:e} m3/s"
                );
            }
        }
    }
}

//! Checks of the RK4 implementation on the valve: its observed order, and the switching
//! points of the model's regularised non-smooth terms that a fixed step crosses.

use brake_pressure_servo_valve::interface::Inputs;
use brake_pressure_servo_valve::model::Valve;

use super::integrators::Rk4;

/// In the 40 mA step (RK4 at `h` over `t_max`): the first time each switching point of the
/// model's regularised non-smooth terms (metering edges, end stops, relief seat) is crossed.
pub fn switch_crossings(valve: &Valve, x0: &[f64], h: f64, t_max: f64) -> Vec<(String, f64)> {
    use brake_pressure_servo_valve::model::Layout as L;
    let n = x0.len();
    let u = Inputs { current: 0.04, ..Inputs::default() };
    let p = &valve.params;
    let switches: Vec<(&str, usize, f64)> = vec![
        ("x_spool = +underlap (B→H metering edge opens/closes)", L::X_SPOOL, p.spool.underlap),
        ("x_spool = −underlap (P→B metering edge opens/closes)", L::X_SPOOL, -p.spool.underlap),
        ("x_spool = x_max (upper end stop)", L::X_SPOOL, p.spool.x_max),
        ("x_spool = −x_max (lower end stop)", L::X_SPOOL, -p.spool.x_max),
        ("theta = theta_max (armature stop)", L::THETA, p.torque_motor.theta_max),
        ("theta = −theta_max (armature stop)", L::THETA, -p.torque_motor.theta_max),
        ("y_piston = 0 (piston rest stop)", L::Y_PISTON, 0.0),
        ("y_piston = y_max (full stroke)", L::Y_PISTON, p.actuator.y_max),
        ("x_relief = 0 (relief seat)", L::X_RELIEF, 0.0),
        ("x_relief = x_max (relief full lift)", L::X_RELIEF, p.relief_valve.x_max),
    ];
    let side = |x: &[f64]| -> Vec<bool> { switches.iter().map(|&(_, i, v)| x[i] >= v).collect() };
    let mut x = x0.to_vec();
    let start = side(&x);
    let mut found: Vec<Option<f64>> = vec![None; switches.len()];
    let mut rk4 = Rk4::new(n);
    let steps = (t_max / h).ceil() as u64;
    for s in 0..steps {
        rk4.step(valve, &mut x, |_| u, s as f64 * h, h);
        for (k, now) in side(&x).into_iter().enumerate() {
            if found[k].is_none() && now != start[k] {
                found[k] = Some((s + 1) as f64 * h);
            }
        }
    }
    switches.iter().zip(found).filter_map(|(sw, t)| t.map(|t| (sw.0.to_string(), t))).collect()
}

/// Convergence of RK4 on the valve over the first `win` seconds of the 40 mA step at h, h/2
/// and h/4: errors (max over the states of |x_i − ref_i| / nominal_i at `win`) against RK4
/// at h/32, and the two observed orders.
fn rk4_orders(valve: &Valve, x0: &[f64], h: f64, win: f64) -> (Vec<(f64, f64)>, f64, f64) {
    let n = x0.len();
    let u = Inputs { current: 0.04, ..Inputs::default() };
    let run = |h_request: f64| -> (f64, Vec<f64>) {
        let nsub = (win / h_request).ceil() as u64;
        let h = win / nsub as f64;
        let mut x = x0.to_vec();
        let mut rk4 = Rk4::new(n);
        for j in 0..nsub {
            rk4.step(valve, &mut x, |_| u, j as f64 * h, h);
        }
        (h, x)
    };
    let nominal = valve.nominal();
    let (_, fine) = run(h / 32.0);
    let err = |x: &[f64]| (0..n).map(|i| (x[i] - fine[i]).abs() / nominal[i]).fold(0.0, f64::max);
    let runs: Vec<(f64, f64)> = [1.0, 2.0, 4.0]
        .iter()
        .map(|d| {
            let (h, x) = run(h / d);
            (h, err(&x))
        })
        .collect();
    let q1 = (runs[0].1 / runs[1].1).ln() / (runs[0].0 / runs[1].0).ln();
    let q2 = (runs[1].1 / runs[2].1).ln() / (runs[1].0 / runs[2].0).ln();
    (runs, q1, q2)
}

/// Check of the RK4 implementation: order ≈ 4 over the first 0.3 ms of the 40 mA step (the
/// fastest part of the transient, before the spool crosses a switching point of the
/// model's regularised non-smooth terms); panics unless both observed orders are within
/// 3..5.5. For contrast, the same over the first 1 ms (not asserted).
pub fn order_of(valve: &Valve, x0: &[f64], h: f64) -> String {
    let (runs, q1, q2) = rk4_orders(valve, x0, h, 3e-4);
    assert!(
        q1 > 3.0 && q1 < 5.5 && q2 > 3.0 && q2 < 5.5,
        "RK4 does not converge with order 4 on the valve: (h, error) {runs:?}"
    );
    let (long, l1, l2) = rk4_orders(valve, x0, h, 1e-3);
    format!(
        "Check of the RK4 implementation (asserted): over the first 0.3 ms of the step at h = {:.3e} s (an eighth of the measured stability limit), h/2 and h/4, the largest nominal-scaled state error at 0.3 ms against RK4 at h/32 is {:.3e}, {:.3e}, {:.3e}: observed orders {q1:.2} and {q2:.2}. The same over the first 1 ms: {:.3e}, {:.3e}, {:.3e}, orders {l1:.2} and {l2:.2}.",
        runs[0].0, runs[0].1, runs[1].1, runs[2].1, long[0].1, long[1].1, long[2].1
    )
}

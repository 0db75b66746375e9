//! The brake and wheel integrated by the core's simulation: equilibria, balances, the
//! clearance's closing and a locked wheel, each against a hand formula.

use super::*;
use crate::interface::{AircraftParameters, Runway};
use fmu_core::simulation::Simulation;

/// The default brake in port coupling.
fn port_params() -> Parameters {
    Parameters { coupling: Coupling::Port, ..Parameters::default() }
}

/// Run `params` from rest at the wave `c0`, then at the held wave `c` (port) or the held
/// rig inputs `u`, for `t_end` in steps of 1 ms; returns the outputs at every step.
fn run(params: Parameters, u0: Inputs, u: Inputs, t_end: f64) -> Vec<(f64, Outputs)> {
    let mut sim = Simulation::<Brake>::new(params).expect("parameters");
    sim.initialize(0.0, u0).expect("initial state");
    let mut out = vec![(0.0, sim.outputs())];
    let n = (t_end / 1e-3).round() as usize;
    for k in 1..=n {
        sim.set_inputs(u, Inputs::ZERO);
        let t = k as f64 * 1e-3;
        sim.advance(t).expect("integration");
        out.push((t, sim.outputs()));
    }
    out
}

fn wave(c: f64) -> Inputs {
    Inputs { brake_port_c: c, ..Inputs::default() }
}

#[test]
fn at_rest_under_a_held_wave_the_port_balances_the_leakage_and_the_springs_the_pressure() {
    let p = port_params();
    let b = Brake::new(p.clone()).unwrap();
    let c = 8e6;
    let out = run(p.clone(), wave(c), wave(c), 0.2);
    let (_, o) = out.last().unwrap();
    let pr = c / (1.0 + p.brake_port.Zc * p.housing.C_leak);
    let k = &b.pistons;
    let y = (k.area * pr - k.preload + p.stack.k * p.pistons.clearance) / (k.stiffness + p.stack.k);
    // Measured: p within 2e-9 Pa, q within 1e-20 m3/s, y within 1e-16 m of the hand values.
    assert!((o.brake_port_p - pr).abs() < 1e-3, "p = {} against {pr}", o.brake_port_p);
    assert!((o.brake_port_q - p.housing.C_leak * pr).abs() < 1e-18, "q = {}", o.brake_port_q);
    assert!((o.stroke - y).abs() < 1e-12, "y = {} against {y}", o.stroke);
    assert!(o.stroke_rate.abs() < 1e-12 && (pr - c).abs() / c < 1e-3);
}

#[test]
fn the_volume_balance_closes_and_the_energy_in_is_the_work_of_the_pressure() {
    let out = run(port_params(), wave(0.0), wave(10e6), 0.5);
    let (_, o) = out.last().unwrap();
    let gap = o.V_in - o.V_leak - o.V_stored;
    // Measured 4e-21 m3 of 2.2e-5 m3: the integrator keeps the linear invariant to rounding.
    assert!(gap.abs() < 1e-18, "V_in - V_leak - V_stored = {gap} of {}", o.V_in);
    assert!(o.V_in > 2e-5 && o.stroke > 1e-3, "{o:?}");
    // E_in = ∫p·q dt by the trapezoidal rule on the 1 ms samples (measured 0.4 %).
    let trapezoid: f64 = out
        .windows(2)
        .map(|w| 0.5 * (w[0].1.brake_port_p * w[0].1.brake_port_q + w[1].1.brake_port_p * w[1].1.brake_port_q) * 1e-3)
        .sum();
    assert!((o.E_in / trapezoid - 1.0).abs() < 0.05, "E_in {} against {trapezoid}", o.E_in);
}

#[test]
fn the_clearance_closes_in_the_time_of_the_quasi_static_hand_formula() {
    let p = port_params();
    let b = Brake::new(p.clone()).unwrap();
    let c = 3e6;
    let out = run(p.clone(), wave(0.0), wave(c), 1.5);
    let closed = out.iter().find(|(_, o)| o.stroke >= p.pistons.clearance).map(|(t, _)| *t).expect("closes");
    // Fill to the breakout pressure (springs' preload and Coulomb friction), then stroke
    // with the flow (c − p)/Zc that the springs' rise leaves: t = Zc·A²/K·ln(...).
    let (k, zc, h) = (&b.pistons, p.brake_port.Zc, &b.housing);
    let f_eff = k.preload + k.coulomb;
    let p1 = f_eff / k.area;
    let n = 2000;
    // The fill: the oil's compliance, and below the preload the adjusters' stop unloading
    // (the pistons start F0/k_s into it).
    let fill: f64 = (0..n)
        .map(|i| {
            let pr = (i as f64 + 0.5) / n as f64 * p1;
            let stop = if k.area * pr < k.preload { k.area * k.area / pistons::STOP_STIFFNESS } else { 0.0 };
            zc * (h.v0 * h.oil.compliance(pr) + stop) / (c - pr) * p1 / n as f64
        })
        .sum();
    let a = c * k.area - f_eff;
    let stroke = zc * k.area * k.area / k.stiffness * (a / (a - k.stiffness * p.pistons.clearance)).ln();
    let hand = fill + stroke;
    // Measured: closed at 0.196 s (1 ms samples), hand formula 0.1945 s.
    assert!((closed / hand - 1.0).abs() < 0.02, "closed at {closed} s, hand formula {hand} s");
}

/// The rig coupling with the wheel of cosim/Wheel.py and a held piston position.
fn rig_params(runway: Runway) -> Parameters {
    let mut p = Parameters { runway, ..Parameters::default() };
    p.pistons.n = 1;
    p.pistons.A = 6.15e-4;
    p.pistons.clearance = 1e-3;
    (p.pistons.F_return0, p.pistons.k_return) = (500.0, 1e5);
    (p.stack.k, p.stack.d, p.stack.mu, p.stack.r_mean) = (2e6, 2e3, 0.45, 0.2);
    (p.wheel.J, p.wheel.R) = (3.0, 0.3);
    p.aircraft = AircraftParameters { m: 1500.0, CdA: 1.5, ..p.aircraft };
    p
}

#[test]
fn kinetic_energy_lost_is_what_brake_tyre_and_drag_dissipate() {
    for coupling in [Coupling::Rig, Coupling::Port] {
        let (p, u) = match coupling {
            Coupling::Rig => (rig_params(Runway::Wet), Inputs { y_piston: 2.5e-3, ..Inputs::default() }),
            Coupling::Port => (port_params(), wave(6e6)),
        };
        let u0 = Inputs { brake_port_c: 0.0, ..u };
        let out = run(p, u0, u, 8.0);
        let (first, last) = (&out[0].1, &out.last().unwrap().1);
        let lost = first.E_kin - last.E_kin;
        let dissipated = last.E_brake + last.E_tyre + last.E_drag;
        // Measured 1.2e-7 (rig) and 1.3e-8 (port) of the energy lost at rtol 1e-6.
        assert!((lost - dissipated).abs() < 1e-6 * lost, "{coupling:?}: lost {lost} J, dissipated {dissipated} J");
        assert!(last.v < 0.5 * first.v && last.v >= 0.0, "{coupling:?}: v = {}", last.v);
    }
}

#[test]
fn a_locked_wheel_decelerates_at_mu_of_full_slip_times_g_and_does_not_roll_back() {
    for runway in [Runway::Dry, Runway::Wet] {
        let mut p = rig_params(runway);
        p.aircraft.CdA = 0.0;
        // Far past the clearance: a clamp torque no tyre can carry.
        let out = run(
            p.clone(),
            Inputs { y_piston: 0.02, ..Inputs::default() },
            Inputs { y_piston: 0.02, ..Inputs::default() },
            16.0,
        );
        let c = tyre::coefficients(runway);
        let mu1 = c.0 * (1.0 - (-c.1).exp()) - c.2;
        let (a, b) = (&out[1000].1, &out[1500].1);
        assert!(a.slip > 0.999 && a.v > 5.0, "{runway:?}: slip {} at v {}", a.slip, a.v);
        let decel = (a.v - b.v) / 0.5;
        // Measured 2e-4 above mu(1)·g (dry): the wheel creeps at the omega where the faded
        // torque tanh(omega/omega_eps) balances the tyre's, a slip 1 - omega·R/v just below 1.
        assert!(
            (decel / (mu1 * p.aircraft.g) - 1.0).abs() < 2e-3,
            "{runway:?}: {decel} against {}",
            mu1 * p.aircraft.g
        );
        // Stopped: v at 0 within the integrator's absolute tolerance (rtol·nominal = 1e-5 m/s;
        // measured -2.8e-6 m/s), held there (below 0 the tyre force pushes forward), and the
        // distance falls back by no more than its absolute tolerance (1e-4 m; measured 1.6 µm).
        let stopped = &out.last().unwrap().1;
        let lowest = out.iter().map(|(_, o)| o.v).fold(f64::INFINITY, f64::min);
        let farthest = out.iter().map(|(_, o)| o.x).fold(0.0, f64::max);
        assert!(lowest > -1e-5 && stopped.v.abs() < 1e-5, "{runway:?}: v = {}, lowest {lowest}", stopped.v);
        assert!(farthest - stopped.x < 1e-4, "{runway:?}: rolled back {} m", farthest - stopped.x);
    }
}

//! Pressures stay physical in the three transients that drive a node towards absolute
//! zero, for both valves: a supply collapse while braking, a current reversal, and an
//! external brake model shoving the piston back followed by a reversal. Every pressure
//! state (brake line nodes, return line nodes, relief control chamber) stays above
//! absolute zero (gauge > −p_atm) and the vapour pressure less a margin, below 1.5 × the
//! supply, finite, and the integrator never fails; with the default entrained air, less,
//! and almost none.
//!
//! `cargo test --release --test physical_pressures -- --nocapture` prints the lowest
//! absolute pressure of every node in each case (the figures of validation/MODEL.md,
//! "Air release and cavitation").

#![allow(clippy::neg_cmp_op_on_partial_ord)] // NaN-aware: a NaN pressure fails the check

use brake_pressure_servo_valve::interface::{Inputs, Parameters, ValveType};
use brake_pressure_servo_valve::model::Layout;
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;

const P_SUPPLY: f64 = 15e6;
/// How far below the vapour pressure a node may go (the compliance grows without bound
/// there, but the integrator's error control lets a node undershoot by a little).
const MARGIN: f64 = 1e3;

/// An input history: piecewise linear, as corners `(t, current, p_supply, F_load)`.
struct Case {
    name: &'static str,
    corners: Vec<(f64, f64, f64, f64)>,
}

fn cases() -> Vec<Case> {
    vec![
        // Braking at 40 mA; the supply falls to 0 within 10 ms, stays off for 0.3 s and
        // comes back within 10 ms.
        Case {
            name: "supply collapse",
            corners: vec![
                (0.0, 0.04, P_SUPPLY, 0.0),
                (0.05, 0.04, P_SUPPLY, 0.0),
                (0.06, 0.04, 0.0, 0.0),
                (0.36, 0.04, 0.0, 0.0),
                (0.37, 0.04, P_SUPPLY, 0.0),
                (0.7, 0.04, P_SUPPLY, 0.0),
            ],
        },
        // Braking at 40 mA, then a −40 mA step.
        Case {
            name: "current reversal",
            corners: vec![
                (0.0, 0.04, P_SUPPLY, 0.0),
                (0.05, 0.04, P_SUPPLY, 0.0),
                (0.05, -0.04, P_SUPPLY, 0.0),
                (0.5, -0.04, P_SUPPLY, 0.0),
            ],
        },
        // Braking at 40 mA; the brake model pushes the piston back with 20 kN reached
        // within 0.1 s, then the current is reversed.
        Case {
            name: "load shove",
            corners: vec![
                (0.0, 0.04, P_SUPPLY, 0.0),
                (0.05, 0.04, P_SUPPLY, 0.0),
                (0.15, 0.04, P_SUPPLY, 20e3),
                (0.25, 0.04, P_SUPPLY, 20e3),
                (0.25, -0.04, P_SUPPLY, 20e3),
                (0.7, -0.04, P_SUPPLY, 20e3),
            ],
        },
    ]
}

/// Inputs at `t` and their slopes until the next corner (the value after a jump at `t`).
fn inputs_at(case: &Case, t: f64) -> (Inputs, Inputs) {
    let c = &case.corners;
    let k = c.iter().rposition(|k| k.0 <= t).unwrap();
    let a = c[k];
    let b = c.get(k + 1).copied().unwrap_or(a);
    let dt = b.0 - a.0;
    let s = |x0: f64, x1: f64| if dt > 0.0 { (x1 - x0) / dt } else { 0.0 };
    let u = Inputs {
        current: a.1 + s(a.1, b.1) * (t - a.0),
        p_supply: a.2 + s(a.2, b.2) * (t - a.0),
        F_load: a.3 + s(a.3, b.3) * (t - a.0),
        ..Inputs::default()
    };
    (u, Inputs { current: s(a.1, b.1), p_supply: s(a.2, b.2), F_load: s(a.3, b.3), ..Inputs::ZERO })
}

/// Indices of every pressure state in the line groups and the control chamber, with names.
fn pressure_states(l: &Layout) -> Vec<(usize, String)> {
    let mut v: Vec<(usize, String)> = (0..=l.nb).map(|k| (l.brake_p + k, format!("brake_line.p[{k}]"))).collect();
    v.extend((0..=l.nr).map(|k| (l.return_p + k, format!("return_line.p[{k}]"))));
    v.push((Layout::P_CONTROL, "relief_valve.p_cj".into()));
    v
}

/// Runs `case` with 0.1 ms communication steps; lowest and highest gauge pressure per
/// pressure state (sampled at every communication point).
fn run(valve: ValveType, air_fraction: f64, case: &Case) -> Vec<(String, f64, f64)> {
    let mut p = Parameters { valve, ..Parameters::default() };
    p.oil.air_fraction = air_fraction;
    let mut sim = Simulation::<Valve>::new(p).unwrap();
    sim.initialize(0.0, inputs_at(case, 0.0).0).unwrap();
    let states = pressure_states(&sim.model().layout);
    let mut ext: Vec<(f64, f64)> = states.iter().map(|&(i, _)| (sim.state()[i], sim.state()[i])).collect();
    let t_end = case.corners.last().unwrap().0;
    let dt = 1e-4;
    let n = (t_end / dt).round() as usize;
    for k in 0..n {
        let t = k as f64 * dt;
        let (u, s) = inputs_at(case, t);
        sim.set_inputs(u, s);
        sim.advance((k + 1) as f64 * dt)
            .unwrap_or_else(|e| panic!("{valve:?}, {}: integrator failed at t = {t}: {e}", case.name));
        let x = sim.state();
        assert!(x.iter().all(|v| v.is_finite()), "{valve:?}, {}: non-finite state at t = {t}", case.name);
        for (e, &(i, _)) in ext.iter_mut().zip(&states) {
            e.0 = e.0.min(x[i]);
            e.1 = e.1.max(x[i]);
        }
    }
    states.into_iter().zip(ext).map(|((_, name), (lo, hi))| (name, lo, hi)).collect()
}

#[test]
fn no_pressure_falls_below_absolute_zero_or_rises_beyond_the_supply() {
    // Gauge pressure + p_atm is absolute.
    let (p_atm, p_vapour) = (Parameters::default().oil.p_atm, Parameters::default().oil.p_vapour);
    let mut failures = Vec::new();
    // The default entrained air, the low end of the typical range, and an almost degassed oil
    // (in which the return line's column separates in the load shove: a cavity at the vapour
    // pressure).
    for air_fraction in [Parameters::default().oil.air_fraction, 0.001, 1e-5] {
        for valve in [ValveType::Tsbpsv, ValveType::Prototype] {
            for case in cases() {
                let ext = run(valve, air_fraction, &case);
                let (lowest, name) = ext.iter().map(|(n, lo, _)| (lo + p_atm, n)).fold((f64::MAX, ""), |a, (v, n)| {
                    if v < a.0 {
                        (v, n.as_str())
                    } else {
                        a
                    }
                });
                let highest = ext.iter().map(|e| e.2).fold(f64::MIN, f64::max);
                eprintln!("air {air_fraction}, {valve:?}, {}: lowest absolute pressure {:.1} kPa ({name}), highest gauge {:.2} MPa", case.name, lowest / 1e3, highest / 1e6);
                for (n, lo, _) in &ext {
                    eprintln!("    {n:<20} min absolute {:9.1} kPa", (lo + p_atm) / 1e3);
                }
                if !(lowest >= p_vapour - MARGIN) {
                    failures.push(format!(
                        "air {air_fraction}, {valve:?}, {}: {name} at {:.1} kPa absolute",
                        case.name,
                        lowest / 1e3
                    ));
                }
                if !(highest < 1.5 * P_SUPPLY) {
                    failures.push(format!(
                        "air {air_fraction}, {valve:?}, {}: {:.2} MPa gauge",
                        case.name,
                        highest / 1e6
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "pressures outside [p_vapour - {MARGIN} Pa, 1.5 p_supply]: {failures:?}");
}

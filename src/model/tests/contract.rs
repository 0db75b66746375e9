//! What the valve tells the simulation about itself ([`Model`]): which inputs it reads,
//! the port's delay and its first samples, what may be retuned, its Jacobian's structure;
//! and the port's outputs by the wave relations of the transmission line.

use super::*;
use crate::interface::{LoadType, Outputs, VARIABLES};
use crate::simulation::Model;

/// Position of the variable `name` among the fields of `vrs` (the inputs or outputs).
fn field(vrs: &[u32], name: &str) -> usize {
    let vr = VARIABLES.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}")).vr;
    vrs.iter().position(|&r| r == vr).unwrap_or_else(|| panic!("{name} is not among these fields"))
}

fn with_load(load: LoadType) -> Valve {
    Valve::new(Parameters { load, ..Parameters::default() }).unwrap()
}

#[test]
fn each_load_reads_its_own_inputs_and_the_port_delays_them_by_the_line() {
    let input = |name| field(&Inputs::VRS, name);
    let (rig, port) = (with_load(LoadType::Rig), with_load(LoadType::Port));
    for name in ["current", "p_supply"] {
        assert!(rig.reads_input(input(name)) && port.reads_input(input(name)), "{name}");
    }
    assert!(rig.reads_input(input("F_load")) && !port.reads_input(input("F_load")));
    for name in ["brake_port.p", "brake_port.q"] {
        assert!(!rig.reads_input(input(name)) && port.reads_input(input(name)), "{name}");
    }
    assert!(rig.delay().is_none());
    let delay = port.delay().expect("the port's delay");
    let x = port.equilibrium(&Inputs::default()).unwrap();
    let o = port.outputs(&x, &Inputs::default());
    assert_eq!(delay.time, o.brake_port_T);
    // Table 3's line: L/a with a about 1.4 km/s, about a millisecond.
    assert!(delay.time > 0.5e-3 && delay.time < 2e-3, "T = {} s", delay.time);
    assert_eq!(delay.inputs, [input("brake_port.p"), input("brake_port.q")]);
    assert_eq!(delay.outputs, [field(&Outputs::VRS, "brake_port.c")]);
}

#[test]
fn before_its_first_sample_the_brake_rests_at_the_port_pressure() {
    let port = with_load(LoadType::Port);
    let u = Inputs { current: 0.02, p_supply: 14e6, F_load: 5.0, brake_port_p: 1e6, brake_port_q: 1e-5 };
    let x = port.equilibrium(&u).unwrap();
    let steady = port.steady_delayed_inputs(&x, &u);
    let expected = Inputs { brake_port_p: port.outputs(&x, &u).p_port_B, brake_port_q: 0.0, ..u };
    assert_eq!(steady, expected);
    assert!(steady.brake_port_p > 1e5, "port B at {} Pa", steady.brake_port_p);
}

#[test]
fn the_port_answers_the_arriving_wave_through_the_lines_impedance() {
    let port = with_load(LoadType::Port);
    let x = port.equilibrium(&inputs(0.02, 15e6)).unwrap();
    let p_b = x[port.layout.brake_p];
    let (p, q) = (2e6, 3e-5);
    let u = Inputs { brake_port_p: p, brake_port_q: q, ..inputs(0.02, 15e6) };
    let o = port.outputs(&x, &u);
    // The importer's brake's own pressure is the brake pressure; no piston of ours moves.
    assert_eq!(o.p_brake, p);
    assert_eq!((o.y_piston, o.v_piston), (x[Layout::Y_PISTON], x[Layout::V_PISTON]));
    let zc = o.brake_port_Zc;
    let c1 = p - zc * q;
    // Port B above the arriving wave pushes oil into the line: the wave sent back is the
    // arriving one plus 2·Zc·q₁, with 0 < q₁ <= (p_B − c₁)/Zc (the wall resistance in
    // series).
    assert!(p_b > c1, "p_B {p_b} Pa, c1 {c1} Pa");
    let sent = o.brake_port_c - c1;
    assert!(sent > 0.0 && sent <= 2.0 * (p_b - c1) * (1.0 + 1e-12), "c - c1 = {sent} Pa, p_B - c1 = {} Pa", p_b - c1);
    // The line's wall resistance is small against its impedance: measured
    // c − c₁ = 1.971 (p_B − c₁) here, the resistance 1.5 % of Zc at this flow.
    assert!(sent > 1.95 * (p_b - c1), "c - c1 = {sent} Pa against 2 (p_B - c1) = {} Pa", 2.0 * (p_b - c1));
    // A wave arriving at port B's own pressure takes no flow and is sent back unchanged.
    let u = Inputs { brake_port_p: p_b + zc * q, brake_port_q: q, ..u };
    assert!((port.outputs(&x, &u).brake_port_c - p_b).abs() < 1e-9 * p_b);
    // The rig has no port: its wave reads 0, its brake pressure is the actuator chamber's.
    let rig = with_load(LoadType::Rig);
    let x = rig.equilibrium(&inputs(0.02, 15e6)).unwrap();
    let o = rig.outputs(&x, &u);
    assert_eq!(o.brake_port_c, 0.0);
    assert_eq!(o.p_brake, x[rig.layout.brake_p + rig.layout.nb]);
}

#[test]
fn tunable_parameters_retune_and_the_layout_does_not() {
    let v = Valve::new(Parameters::default()).unwrap();
    let base = Parameters::default();
    type Change = fn(&mut Parameters);
    let changes: [(&str, Change); 4] = [
        ("valve", |p| p.valve = ValveType::Prototype),
        ("load", |p| p.load = LoadType::Port),
        ("brake_line.segments", |p| p.brake_line.segments += 1),
        ("return_line.segments", |p| p.return_line.segments += 1),
    ];
    for (name, change) in changes {
        let mut p = base.clone();
        change(&mut p);
        assert!(Valve::new(p.clone()).is_ok(), "{name}: a valid valve of its own");
        assert!(v.retune(p).is_err(), "{name} changed during a simulation");
    }
    let mut p = base.clone();
    p.torque_motor.Kt *= 1.1;
    let mut smoothed = v.clone();
    smoothed.smoothing *= 0.5;
    let retuned = smoothed.retune(p.clone()).unwrap();
    assert_eq!(retuned.params(), &p);
    assert_eq!(retuned.smoothing, smoothed.smoothing, "the regularisation scale carries over");
    assert_eq!(v.params(), &base);
}

#[test]
fn the_declared_structure_factors_without_a_dense_fallback() {
    let (_, _, sim) = run(with_rtol(1e-6), 0.4, 1e-3, step40);
    let stats = sim.stats();
    assert!(stats.lu_factorizations > 10, "{stats:?}");
    assert_eq!(stats.dense_fallbacks, 0, "{stats:?}");
}

#[test]
fn the_work_of_an_equilibrium_is_reported_in_its_own_words() {
    let work = crate::model::equilibrium::EquilibriumWork {
        newton_iterations: 7,
        residual_evaluations: 123,
        settle_steps: 45,
        settled_for: 2.0,
    };
    assert_eq!(
        work.to_string(),
        "work: 7 Newton iterations, 123 residuals, 45 integrator steps settling for 2.000e0 s"
    );
}

/// From a state near it, Newton alone finds the same equilibrium; from a state it cannot
/// reach within the budget, it says why.
#[test]
fn an_equilibrium_from_a_nearby_state_is_the_same_one() {
    let v = Valve::new(Parameters::default()).unwrap();
    let u = inputs(0.02, 15e6);
    let x = v.equilibrium(&u).unwrap();
    let near: Vec<f64> = x.iter().zip(v.nominal()).map(|(x, n)| x + 1e-4 * n).collect();
    let again = v.equilibrium_from(near, &u).unwrap();
    assert_eq!(again.len(), x.len());
    for (i, (a, b)) in again.iter().zip(&x).enumerate() {
        assert!((a - b).abs() < 1e-7 * v.nominal()[i], "state {i}: {a} against {b}");
    }
    let far = vec![1e300; x.len()];
    let e = v.equilibrium_from(far, &u).unwrap_err();
    assert!(e.0.starts_with("equilibrium: Newton "), "{}", e.0);
}

/// A budget too small for the search: the error names the inputs, both Newton attempts
/// and the settling, and reports the work as `EquilibriumWork` counts it.
#[test]
fn an_equilibrium_search_out_of_budget_says_what_it_did() {
    use crate::model::EquilibriumBudget;
    let v = Valve::new(Parameters::default()).unwrap();
    let u = inputs(0.02, 15e6);
    let (_, full) = v.equilibrium_with_work(&u, &crate::model::EQUILIBRIUM_BUDGET);
    assert!(full.newton_iterations > 2, "{full}");
    let budget = EquilibriumBudget { newton_iterations: 2, settle_steps: 3 };
    let (result, work) = v.equilibrium_with_work(&u, &budget);
    let message = result.unwrap_err().0;
    assert_eq!(work.newton_iterations, 2, "{work}");
    assert!(work.residual_evaluations > 2 && work.settle_steps >= 1 && work.settle_steps <= 3, "{work}");
    for part in [
        "equilibrium not found at current = 0.02 A, p_supply = 15000000 Pa, F_load = 0 N",
        "Newton from the analytic estimate stopped after 2 iterations: the budget of 2 Newton iterations is used up",
        "largest in der(",
        "settling",
    ] {
        assert!(message.contains(part), "{part:?} not in {message}");
    }
    assert!(message.ends_with(&format!("[{work}]")), "{message}");
}

/// Beyond the rated current, in either direction, the importer is told that the torque
/// motor saturates; within it, nothing is said.
#[test]
fn a_current_beyond_the_rated_one_is_warned_about() {
    let v = Valve::new(Parameters::default()).unwrap();
    let i_max = v.params.torque_motor.i_max;
    for current in [0.0, 0.5 * i_max, i_max, -i_max] {
        assert_eq!(v.input_warning(&inputs(current, 15e6)), None, "{current} A");
    }
    for current in [1.01 * i_max, -1.5 * i_max] {
        let w = v.input_warning(&inputs(current, 15e6)).expect("a warning");
        assert_eq!(
            w,
            format!("current = {current} A exceeds the rated current torque_motor.i_max = {i_max} A: the torque motor saturates")
        );
    }
}

/// The solver settings are the parameters'.
#[test]
fn the_solver_settings_are_the_parameters() {
    use crate::interface::CommunicationPoints;
    let mut p = Parameters::default();
    p.solver.rtol = 3e-7;
    p.solver.max_steps = 0;
    p.solver.communication_points = CommunicationPoints::Land;
    // Below the parameter's bound (min 1): refused with its name.
    let e = Valve::new(p.clone()).unwrap_err();
    assert!(e.0.contains("solver.max_steps"), "{}", e.0);
    p.solver.max_steps = 1;
    let s = Valve::new(p.clone()).unwrap().solver_settings();
    assert_eq!((s.rtol, s.max_steps, s.land_on_communication_points), (3e-7, 1, true));
    p.solver.max_steps = 500;
    p.solver.communication_points = CommunicationPoints::Interpolate;
    let s = Valve::new(p).unwrap().solver_settings();
    assert_eq!((s.rtol, s.max_steps, s.land_on_communication_points), (3e-7, 500, false));
}

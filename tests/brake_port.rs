//! The hydraulic brake port (`load = port`) through the packaged FMU's C ABI: the line's
//! constants, the delay held exactly (nothing the brake does reaches the valve before `T`),
//! the rig's inputs and outputs ignored where they do not apply, a brake that is the rig's
//! actuator on the far side giving the rig's steady pressure and overshoot, bad input
//! refused with nothing changed, a step beyond `T` warned once, Model Exchange refused, and
//! the history part of the FMU state, bit for bit.

mod common;
#[macro_use]
mod harness;

use brake_pressure_servo_valve::interface::Parameters;
use brake_pressure_servo_valve::model::actuator::PortActuator;
use harness::*;

const RHO: f64 = 850.0;
const D: f64 = 0.006;
const L: f64 = 1.5;

/// A co-simulation instance initialized at t = 0 with `load` (1 rig, 2 port).
fn instance(load: i32) -> Inst {
    let inst = Inst::new().keep_all();
    assert_eq!(call!(fmi2SetupExperiment(inst.c, 0, 0.0, 0.0, 0, 0.0)), OK);
    assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK);
    assert_eq!(inst.set_int("load", load), OK, "{:?}", inst.last());
    assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), OK, "{:?}", inst.last());
    inst
}

/// The rig's actuator on the far side of the port, at rest at the wave after initialization.
fn actuator_brake(inst: &Inst) -> PortActuator {
    PortActuator::new(&Parameters::default(), inst.get("brake_port.Zc"), inst.get("brake_port.c"))
}

/// The 40 mA step at `t_step` for `n` steps of `h` with the actuator brake on the port:
/// the brake's pressure after each step.
fn port_step(inst: &Inst, h: f64, n: usize, t_step: f64) -> Vec<f64> {
    let mut brake = actuator_brake(inst);
    let mut p = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * h;
        inst.set("current", if t >= t_step - 1e-12 { 0.04 } else { 0.0 });
        inst.set("brake_port.p", brake.p);
        inst.set("brake_port.q", brake.q);
        brake.step(inst.get("brake_port.c"), h);
        assert_eq!(inst.step(t, h), OK, "{:?}", inst.last());
        p.push(brake.p);
    }
    p
}

#[test]
fn the_line_has_its_wave_delay_and_impedance_in_both_loads() {
    for load in [1, 2] {
        let inst = instance(load);
        let (zc, t) = (inst.get("brake_port.Zc"), inst.get("brake_port.T"));
        // a = Zc·A/ρ = L/T: one wave speed behind both, 1.2 to 1.45 km/s for this oil.
        let a = zc * std::f64::consts::FRAC_PI_4 * D * D / RHO;
        assert!((a * t / L - 1.0).abs() < 1e-12, "Zc = {zc}, T = {t}");
        assert!(a > 1200.0 && a < 1450.0, "a = {a} m/s");
        // Before the first sample the brake rests at the port's pressure.
        if load == 2 {
            assert_eq!(inst.get("brake_port.c"), inst.get("p_port_B"));
        } else {
            assert_eq!(inst.get("brake_port.c"), 0.0, "rig: nothing on the port");
        }
    }
}

#[test]
fn nothing_the_brake_does_reaches_the_valve_before_the_line_delay() {
    let (h, t_jump) = (1e-4, 0.02);
    let run = |jump: f64| {
        let inst = instance(2);
        let p0 = inst.get("brake_port.c");
        let t_delay = inst.get("brake_port.T");
        let mut trace = Vec::new();
        for k in 0..400 {
            let t = k as f64 * h;
            inst.set("brake_port.p", if t >= t_jump - 1e-12 { p0 + jump } else { p0 });
            assert_eq!(inst.step(t, h), OK);
            trace.push((t + h, inst.get("p_port_B")));
        }
        (trace, t_delay)
    };
    let (quiet, t_delay) = run(0.0);
    let (pushed, _) = run(1e6);
    // The jump between the samples at t_jump − h and t_jump is a ramp between them, which
    // reaches the valve T later. Before that the two runs differ only where one integrator
    // step of the pushed run already spans the ramp's start (its collocation polynomial), far
    // below the tolerance.
    let arrival = t_jump - h + t_delay;
    let early = quiet
        .iter()
        .zip(&pushed)
        .filter(|((t, _), _)| *t < arrival)
        .map(|((_, a), (_, b))| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(early < 1.0, "the valve felt the brake before the wave arrived: {early} Pa");
    for ((t, a), (_, b)) in quiet.iter().zip(&pushed) {
        if *t < t_jump + h {
            assert_eq!(a.to_bits(), b.to_bits(), "t = {t}: no step can span the ramp yet");
        }
    }
    let after = |t_after: f64| {
        let i = quiet.iter().position(|(t, _)| *t >= t_jump + t_delay + t_after).unwrap();
        pushed[i].1 - quiet[i].1
    };
    // The wave of 1 MPa doubles on the port's small volume (closed end) within a few 0.1 ms.
    assert!(after(3e-4) > 0.5e6, "{} Pa", after(3e-4));
}

#[test]
fn inputs_that_do_not_apply_are_ignored() {
    // Rig mode with and without the port's inputs set: the same outputs, bit for bit.
    let rig_outputs = |port_inputs: bool| {
        let inst = instance(1);
        let mut bits = Vec::new();
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            inst.set("current", if k >= 20 { 0.04 } else { 0.0 });
            if port_inputs {
                inst.set("brake_port.p", 3e6 + 1e4 * k as f64);
                inst.set("brake_port.q", 1e-5);
            }
            assert_eq!(inst.step(t, 1e-3), OK);
            bits.extend(inst.output_bits());
        }
        bits
    };
    assert_eq!(rig_outputs(false), rig_outputs(true), "rig mode reads brake_port.p and brake_port.q");
    // Port mode with F_load: p_brake reads the brake_port.p set, so compare the rest.
    let inst_a = instance(2);
    let inst_b = instance(2);
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        for (inst, f) in [(&inst_a, 0.0), (&inst_b, 5e4)] {
            inst.set("current", if k >= 20 { 0.04 } else { 0.0 });
            inst.set("F_load", f);
            assert_eq!(inst.step(t, 1e-3), OK);
        }
        assert_eq!(inst_a.output_bits(), inst_b.output_bits(), "port mode reads F_load at t = {t}");
    }
}

#[test]
fn the_rigs_actuator_on_the_port_gives_the_rigs_response() {
    let (h, n) = (5e-4, 1200);
    let rig = instance(1);
    let mut p_rig = Vec::new();
    for k in 0..n {
        let t = k as f64 * h;
        rig.set("current", if t >= 0.1 - 1e-12 { 0.04 } else { 0.0 });
        assert_eq!(rig.step(t, h), OK);
        p_rig.push(rig.get("p_brake"));
    }
    let p_port = port_step(&instance(2), h, n, 0.1);
    let (end_rig, end_port) = (p_rig[n - 1], p_port[n - 1]);
    assert!((end_port / end_rig - 1.0).abs() < 1e-3, "steady {end_port} against the rig's {end_rig}");
    let peak = |p: &[f64], end: f64| p.iter().cloned().fold(0.0, f64::max) / end - 1.0;
    let (os_rig, os_port) = (peak(&p_rig, end_rig), peak(&p_port, end_port));
    assert!((os_port - os_rig).abs() < 0.01, "overshoot {os_port} against the rig's {os_rig}");
}

#[test]
fn a_step_longer_than_the_delay_is_warned_once_and_goes_on() {
    let inst = instance(2);
    let t_delay = inst.get("brake_port.T");
    let h = 2.0 * t_delay;
    assert_eq!(inst.step(0.0, h), WARNING);
    let (_, _, message) = inst.last();
    assert!(message.contains("exceeds") && message.contains("brake_port.T"), "{message}");
    assert_eq!(inst.step(h, h), OK, "once per instance: {:?}", inst.last());
    let mut brake = actuator_brake(&inst);
    for k in 2..500 {
        inst.set("current", 0.04);
        inst.set("brake_port.p", brake.p);
        inst.set("brake_port.q", brake.q);
        brake.step(inst.get("brake_port.c"), h);
        assert_eq!(inst.step(k as f64 * h, h), OK);
    }
    assert!(brake.p > 9e6 && brake.p < 11e6, "extrapolated but bounded: {} Pa", brake.p);
}

#[test]
fn bad_port_input_is_refused_and_changes_nothing() {
    let inst = instance(2);
    port_step(&inst, 5e-4, 300, 0.05);
    let before = inst.serialized();
    for (name, value) in
        [("brake_port.p", f64::NAN), ("brake_port.q", f64::INFINITY), ("brake_port.p", -2e5), ("brake_port.p", 5e8)]
    {
        assert_eq!(inst.set(name, value), ERROR, "{name} = {value}");
        let (_, _, message) = inst.last();
        assert!(message.contains(name) && message.contains("nothing was set"), "{message}");
        assert_eq!(inst.serialized(), before, "{name} = {value} changed the state");
    }
    assert_eq!(inst.set_int("load", 1), ERROR, "load is fixed after initialization");
    assert!(inst.last().2.contains("load"), "{:?}", inst.last());
    assert_eq!(inst.serialized(), before);
}

#[test]
fn model_exchange_refuses_the_port_with_a_reason() {
    let inst = Inst::model_exchange();
    assert_eq!(call!(fmi2SetupExperiment(inst.c, 0, 0.0, 0.0, 0, 0.0)), OK);
    assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK);
    assert_eq!(inst.set_int("load", 2), OK);
    assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), ERROR);
    let (_, _, message) = inst.last();
    assert!(message.contains("Model Exchange") && message.contains("co-simulation"), "{message}");
}

#[test]
fn the_history_is_part_of_the_fmu_state_bit_for_bit() {
    let inst = instance(2);
    let mut brake = actuator_brake(&inst);
    let h = 2.5e-4;
    let run = |inst: &Inst, brake: &mut PortActuator, from: usize, n: usize| {
        let mut bits = Vec::new();
        for k in from..from + n {
            inst.set("current", 0.03);
            inst.set("brake_port.p", brake.p);
            inst.set("brake_port.q", brake.q);
            brake.step(inst.get("brake_port.c"), h);
            assert_eq!(inst.step(k as f64 * h, h), OK);
            bits.extend(inst.output_bits());
        }
        bits
    };
    run(&inst, &mut brake, 0, 120);
    let saved = inst.serialized();
    let mut again = brake.clone();
    let first = run(&inst, &mut brake, 120, 80);
    inst.restore(&saved);
    let second = run(&inst, &mut again, 120, 80);
    assert_eq!(first, second, "the restored instance delivers other waves");
}

#[test]
fn the_waves_time_derivative_is_the_slope_of_what_arrives() {
    let inst = instance(2);
    let mut brake = actuator_brake(&inst);
    let h = 2.5e-4;
    let c_vr = var("brake_port.c").vr;
    let (mut previous, mut checked) = (None, 0);
    for k in 0..400 {
        let t = k as f64 * h;
        // A slow ramp of the current: the wave changes smoothly.
        inst.set("current", 0.04 * (t / 0.1).min(1.0));
        inst.set("brake_port.p", brake.p);
        inst.set("brake_port.q", brake.q);
        let c = inst.get("brake_port.c");
        let mut dc = f64::NAN;
        assert_eq!(call!(fmi2GetRealOutputDerivatives(inst.c, &c_vr, 1, &1, &mut dc)), OK, "{:?}", inst.last());
        if let Some((c0, dc0)) = previous {
            // Between two points the wave follows the history's slopes: the difference
            // quotient lies between the derivatives at both ends (to rounding).
            let quotient: f64 = (c - c0) / h;
            let (lo, hi) = (f64::min(dc0, dc), f64::max(dc0, dc));
            if hi.abs() > 1e6 {
                assert!(
                    quotient >= lo - 1e-6 * hi.abs() && quotient <= hi + 1e-6 * hi.abs(),
                    "t = {t}: {quotient} not in [{lo}, {hi}]"
                );
                checked += 1;
            }
        }
        previous = Some((c, dc));
        brake.step(c, h);
        assert_eq!(inst.step(t, h), OK);
    }
    assert!(checked > 100, "only {checked} points with a changing wave");
}

/// The paper's 40 mA ramp (up over 1.5 s, held 1.5 s, down over 1.5 s) through the port
/// follows the rig within 0.5 % of its span at 0.5 and 1 ms (measured 0.37 and 0.36 %: the
/// transmission line against the lumped segments, and the brake holding the wave over the
/// step). A history that forgot the samples an integrator's catch-up needs gave 11 %.
#[test]
fn the_ramp_through_the_port_follows_the_rigs() {
    let current = |t: f64| 0.04 * if t < 3.0 { (t / 1.5).min(1.0) } else { (1.0 - (t - 3.0) / 1.5).max(0.0) };
    for h in [5e-4, 1e-3] {
        let n = (4.5 / h) as usize;
        let rig = instance(1);
        let port = instance(2);
        let mut brake = actuator_brake(&port);
        let (mut worst, mut lo, mut hi) = (0.0f64, f64::INFINITY, 0.0f64);
        for k in 0..n {
            let t = k as f64 * h;
            for inst in [&rig, &port] {
                inst.set("current", current(t));
            }
            port.set("brake_port.p", brake.p);
            port.set("brake_port.q", brake.q);
            brake.step(port.get("brake_port.c"), h);
            assert_eq!(rig.step(t, h), OK);
            assert_eq!(port.step(t, h), OK);
            let p = rig.get("p_brake");
            (lo, hi) = (lo.min(p), hi.max(p));
            worst = worst.max((brake.p - p).abs());
        }
        assert!(worst < 5e-3 * (hi - lo), "h = {h}: {:.3} % of the span", 100.0 * worst / (hi - lo));
    }
}

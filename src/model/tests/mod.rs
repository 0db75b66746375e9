//! Physics tests of the assembled model, through the integrator.

use super::*;
use crate::interface::{Inputs, Parameters};
use crate::simulation::{InputRamp, Simulation};
use crate::solver::{OdeSystem, Options, Radau5};

fn inputs(current: f64, p_supply: f64) -> Inputs {
    Inputs { current, p_supply, F_load: 0.0, ..Inputs::default() }
}

fn params(valve: ValveType) -> Parameters {
    Parameters { valve, ..Parameters::default() }
}

/// The TSBPSV's parameters with the integrator's relative tolerance `rtol`.
fn with_rtol(rtol: f64) -> Parameters {
    let mut p = params(ValveType::Tsbpsv);
    p.solver.rtol = rtol;
    p
}

/// Range of a sampled signal.
fn range(y: &[f64]) -> f64 {
    y.iter().cloned().fold(f64::MIN, f64::max) - y.iter().cloned().fold(f64::MAX, f64::min)
}

/// Largest difference between two sampled signals.
fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Brake pressure sampled every `dt` while `current(t)` drives the valve.
fn run(p: Parameters, t_end: f64, dt: f64, current: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>, Simulation<Valve>) {
    run_smoothed(p, 1.0, t_end, dt, current)
}

fn run_smoothed(
    p: Parameters,
    smoothing: f64,
    t_end: f64,
    dt: f64,
    current: impl Fn(f64) -> f64,
) -> (Vec<f64>, Vec<f64>, Simulation<Valve>) {
    let mut valve = Valve::new(p).unwrap();
    valve.smoothing = smoothing;
    let mut sim = Simulation::from_model(valve).unwrap();
    sim.initialize(0.0, inputs(current(0.0), 15e6)).unwrap();
    let (mut t, mut pb) = (vec![0.0], vec![sim.outputs().p_brake]);
    let steps = (t_end / dt).round() as usize;
    for k in 1..=steps {
        let t1 = k as f64 * dt;
        let t0 = t1 - dt;
        // Piecewise-linear current: value at t0 and slope over the step.
        let (i0, i1) = (current(t0), current(t1));
        sim.set_inputs(inputs(i0, 15e6), Inputs { current: (i1 - i0) / dt, ..Inputs::ZERO });
        sim.advance(t1).unwrap();
        t.push(t1);
        pb.push(sim.outputs().p_brake);
    }
    (t, pb, sim)
}

fn step40(t: f64) -> f64 {
    if t < 0.2 {
        0.0
    } else {
        0.04
    }
}

/// The paper's 40 mA ramp: 0 → 40 mA over 1.5 s, hold 1.5 s, back over 1.5 s.
pub(crate) fn ramp40(t: f64) -> f64 {
    0.04 * if t < 1.5 {
        t / 1.5
    } else if t < 3.0 {
        1.0
    } else if t < 4.5 {
        (4.5 - t) / 1.5
    } else {
        0.0
    }
}

/// Local extrema of `y` whose prominence (rise and fall around them) exceeds `threshold`.
pub(crate) fn oscillations(y: &[f64], threshold: f64) -> usize {
    // Turning points of the signal with hysteresis `threshold`.
    let mut count = 0;
    let mut direction = 0i8;
    let mut extreme = y[0];
    for &v in &y[1..] {
        match direction {
            0 => {
                if v > extreme + threshold {
                    direction = 1;
                    extreme = v;
                } else if v < extreme - threshold {
                    direction = -1;
                    extreme = v;
                }
            }
            1 => {
                if v > extreme {
                    extreme = v;
                } else if v < extreme - threshold {
                    count += 1;
                    direction = -1;
                    extreme = v;
                }
            }
            _ => {
                if v < extreme {
                    extreme = v;
                } else if v > extreme + threshold {
                    count += 1;
                    direction = 1;
                    extreme = v;
                }
            }
        }
    }
    count
}

#[test]
fn equilibrium_matches_the_analytic_steady_state() {
    for valve in [ValveType::Tsbpsv, ValveType::Prototype] {
        let v = Valve::new(params(valve)).unwrap();
        for i in [0.01, 0.02, 0.03, 0.04] {
            let u = inputs(i, 15e6);
            let x = v.equilibrium(&u).unwrap();
            let o = v.outputs(&x, &u);
            let s = v.analytic_steady_state(&u);
            let p = &v.params;
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
            // Armature and pilot (Eq 1-4 at rest): exact up to the solver-free Newton residual
            // (measured 3.9e-16 at most).
            if valve == ValveType::Tsbpsv {
                // The analytic state is Eq 18 with xv = 0 (written out here).
                let eq18 = s.p_return + (p.spool.A1 * s.p_pilot - p.spool.K * p.spool.x_v0) / p.spool.A2;
                assert!(rel(s.p_brake, eq18) < 1e-14, "analytic pb {} vs Eq 18 {eq18}", s.p_brake);
                assert!(rel(o.theta, s.theta) < 4e-15, "theta {} vs {}", o.theta, s.theta);
                assert!(rel(o.p_pilot, s.p_pilot) < 4e-15, "pL {} vs {}", o.p_pilot, s.p_pilot);
                // Eq 18 at rest, corrected for leakage: the spool sits off null by the
                // opening that feeds the actuator leakage, and the return pressure at
                // port H is what the feedback channel sees.
                let flow_force = v.flows(&x, &u).spool_flow_force;
                let corrected = o.p_return
                    + (p.spool.A1 * o.p_pilot - p.spool.K * (o.x_spool + p.spool.x_v0) + flow_force) / p.spool.A2;
                // Measured 1.335e-4 at every current (for both valves: a term common to them).
                assert!(rel(o.p_brake, corrected) < 1e-3, "pb {} vs corrected analytic {}", o.p_brake, corrected);
                // The leakage correction itself is small: within 1 % of the plain Eq 18 (a
                // claim, not a tolerance: measured 1.6e-3 at 10 mA to 6.4e-3 at 40 mA).
                assert!(rel(o.p_brake, s.p_brake) < 1e-2, "pb {} vs analytic {}", o.p_brake, s.p_brake);
                // The spool feeds exactly the actuator leakage (measured 3.6e-16).
                assert!(rel(o.Q_brake, p.actuator.Cb * o.p_brake) < 4e-15);
            } else {
                let q = &p.prototype;
                // The analytic state is Eq 19 with xc = 0 (written out here).
                let eq19 = s.p_return + (p.spool.A1 * s.p_pilot + q.A_h * s.p_return - q.Kfg * q.r_f * s.theta) / q.Ac;
                assert!(rel(s.p_brake, eq19) < 1e-14, "analytic pb {} vs Eq 19 {eq19}", s.p_brake);
                // The feedback spring's torque of the off-null spool shifts θ slightly
                // (measured 4.6e-4 at 10 mA to 1.14e-3 at 40 mA).
                assert!(rel(o.theta, s.theta) < 1.2e-2, "prototype theta {} vs {}", o.theta, s.theta);
                let flow_force = v.flows(&x, &u).spool_flow_force;
                let corrected = o.p_return
                    + (p.spool.A1 * o.p_pilot + q.A_h * o.p_return
                        - q.Kfg * (q.r_f * o.theta + o.x_spool)
                        - 2.0 * q.Kc * o.x_spool
                        + flow_force)
                        / q.Ac;
                assert!(
                    rel(o.p_brake, corrected) < 1e-3,
                    "prototype pb {} vs corrected Eq 19 {}",
                    o.p_brake,
                    corrected
                );
                // Measured 1.4e-4 at 10 mA to 1.5e-3 at 40 mA.
                assert!(rel(o.p_brake, s.p_brake) < 1.5e-2, "prototype pb {} vs Eq 19 {}", o.p_brake, s.p_brake);
            }
            // Back pressure held by the relief valve at its set value (Table 3) within its
            // override (measured 3.8e-4 of p_set at most, at 10 mA).
            assert!((o.p_relief - p.relief_valve.p_set).abs() < 4e-3 * p.relief_valve.p_set, "p_relief {}", o.p_relief);
        }
    }
}

#[test]
fn simulation_settles_in_the_equilibrium() {
    let (_, pb, sim) = run(params(ValveType::Tsbpsv), 1.5, 1e-2, step40);
    let v = sim.model();
    let x = v.equilibrium(&inputs(0.04, 15e6)).unwrap();
    let target = v.outputs(&x, &inputs(0.04, 15e6)).p_brake;
    let last = *pb.last().unwrap();
    // Measured 2.3e-10 of the equilibrium pressure.
    assert!((last - target).abs() < 3e-9 * target, "after 1.3 s at 40 mA: {last} Pa, equilibrium {target} Pa");
}

/// The valve plus one state: the integral of the net oil flow into the circuit.
struct WithVolumeIntegral<'a>(InputRamp<'a, Valve>);

impl OdeSystem for WithVolumeIntegral<'_> {
    fn dim(&self) -> usize {
        self.0.dim() + 1
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let n = self.0.dim();
        let u = self.0.inputs_at(t);
        self.0.model.derivatives(&x[..n], &u, &mut dx[..n]);
        let f = self.0.model.flows(&x[..n], &u);
        dx[n] = f.supply_to_brake + f.nozzle - f.relief - f.actuator_leakage;
    }
}

#[test]
fn oil_volume_balance_closes_over_a_40_ma_step() {
    let v = Valve::new(params(ValveType::Tsbpsv)).unwrap();
    let n = v.dim();
    let mut x = v.equilibrium(&inputs(0.0, 15e6)).unwrap();
    x.push(0.0);
    let stored0 = v.stored_volume(&x[..n]);
    let mut nominal = v.nominal();
    nominal.push(1e-6);
    let mut solver = Radau5::new(n + 1, Options::from_nominals(1e-9, &nominal)).unwrap();
    let frozen = InputRamp { model: &v, inputs: inputs(0.04, 15e6), slopes: Inputs::ZERO, t0: 0.0, delay: None };
    let mut t = 0.0;
    solver.advance(&WithVolumeIntegral(frozen), &mut t, &mut x, 0.5).unwrap();
    let stored = v.stored_volume(&x[..n]) - stored0;
    let net_in = x[n];
    // The brake took about 4 cm³; the balance closes to the integration tolerance
    // (measured 6.6e-12 of the volume stored, at rtol 1e-9).
    assert!(stored > 3e-6, "stored {stored}");
    assert!((net_in - stored).abs() < 7e-11 * stored, "net inflow {net_in} m3, stored {stored} m3");
}

#[test]
fn tolerances_1e6_and_1e9_agree() {
    for current in [step40 as fn(f64) -> f64, ramp40] {
        let t_end = if current(4.0) > 0.0 { 1.0 } else { 4.6 };
        let (_, a, _) = run(with_rtol(1e-6), t_end, 1e-3, current);
        let (_, b, _) = run(with_rtol(1e-9), t_end, 1e-3, current);
        let (worst, range) = (max_difference(&a, &b), range(&b));
        // Measured 4.5e-7 (step) and 7.1e-7 (ramp) of the range.
        assert!(worst < 7e-6 * range, "rtol 1e-6 vs 1e-9: {worst} Pa of {range} Pa");
    }
}

/// The ramp as an importer without input derivatives sends it: the value at the
/// start of each 1 ms step, held (a jump at every communication point).
fn run_held_ramp(rtol: f64) -> (Vec<f64>, Simulation<Valve>) {
    let mut sim = Simulation::<Valve>::new(with_rtol(rtol)).unwrap();
    sim.initialize(0.0, inputs(0.0, 15e6)).unwrap();
    let mut pb = vec![sim.outputs().p_brake];
    for k in 1..=4600 {
        let t1 = k as f64 * 1e-3;
        sim.set_inputs(inputs(ramp40(t1 - 1e-3), 15e6), Inputs::ZERO);
        sim.advance(t1).unwrap();
        pb.push(sim.outputs().p_brake);
    }
    (pb, sim)
}

#[test]
fn held_inputs_jumping_at_every_step_are_integrated_accurately_without_restarts() {
    let (a, sim) = run_held_ramp(1e-6);
    let (b, _) = run_held_ramp(1e-9);
    let (worst, range) = (max_difference(&a, &b), range(&b));
    // Measured 1.4e-7 of the range.
    assert!(worst < 1e-6 * range, "rtol 1e-6 vs 1e-9: {worst} Pa of {range} Pa");
    // Each jump is a discontinuity, not a restart: the Jacobian survives it
    // (a restart at each of the 4600 jumps evaluated about 3000).
    let stats = sim.stats();
    assert!(stats.jacobian_evaluations < 100, "{stats:?}");
    assert_eq!(stats.dense_fallbacks, 0, "{stats:?}");
}

/// The first 0.3 s of the ramp held over 0.1 ms steps (a jump of 2.7e-3 mA at each of
/// the 3000 points): p_brake at each 1 ms point, and the simulation.
fn run_held_ramp_fine(rtol: f64) -> (Vec<f64>, Simulation<Valve>) {
    let mut sim = Simulation::<Valve>::new(with_rtol(rtol)).unwrap();
    sim.initialize(0.0, inputs(0.0, 15e6)).unwrap();
    let mut pb = vec![sim.outputs().p_brake];
    for k in 1..=3000 {
        let t1 = k as f64 * 1e-4;
        sim.set_inputs(inputs(ramp40(t1 - 1e-4), 15e6), Inputs::ZERO);
        sim.advance(t1).unwrap();
        if k % 10 == 0 {
            pb.push(sim.outputs().p_brake);
        }
    }
    (pb, sim)
}

#[test]
fn small_held_jumps_are_carried_at_the_step_size() {
    let (a, sim) = run_held_ramp_fine(1e-6);
    let (b, _) = run_held_ramp_fine(1e-10);
    let worst = max_difference(&a, &b);
    // Measured 0.075 Pa.
    assert!(worst < 1.0, "rtol 1e-6 vs 1e-10: {worst} Pa");
    // One step per communication step, on the same factors: measured 3002 steps and
    // 5 LU (restarting each jump from the first step accepted after the previous one
    // took 5999 steps and 4373 LU).
    let stats = sim.stats();
    assert!(stats.accepted_steps < 3150, "{stats:?}");
    assert!(stats.lu_factorizations < 100, "{stats:?}");
}

#[test]
fn communication_points_passed_by_a_step_report_its_dense_output_accurately() {
    // Constant inputs after the step, and the ramp with its slopes: the integrator
    // steps past most 1 ms points and interpolates there.
    for (current, t_end) in [(step40 as fn(f64) -> f64, 3.0), (ramp40, 4.6)] {
        let (_, a, sim) = run(with_rtol(1e-6), t_end, 1e-3, current);
        let (_, b, _) = run(with_rtol(1e-10), t_end, 1e-3, current);
        let (worst, range) = (max_difference(&a, &b), range(&b));
        // Measured 4e-7 (step) and 1.3e-6 (ramp) of the range.
        assert!(worst < 5e-6 * range, "rtol 1e-6 vs 1e-10: {worst} Pa of {range} Pa");
        // Far fewer steps than communication points.
        let steps = sim.stats().accepted_steps as f64;
        assert!(steps < 0.5 * t_end / 1e-3, "{steps} steps for {} points", t_end / 1e-3);
    }
}

#[test]
fn solver_communication_points_land_ends_a_step_on_every_point() {
    let mut land = with_rtol(1e-6);
    land.solver.communication_points = crate::interface::CommunicationPoints::Land;
    let (_, a, sim) = run(land, 3.0, 1e-3, step40);
    let (_, i, _) = run(with_rtol(1e-6), 3.0, 1e-3, step40);
    let (_, b, _) = run(with_rtol(1e-10), 3.0, 1e-3, step40);
    assert!(sim.stats().accepted_steps >= 3000, "{:?}", sim.stats());
    // Step ends are more accurate than the dense output between them (measured
    // about 2 Pa against 4 Pa).
    let (landed, interpolated) = (max_difference(&a, &b), max_difference(&i, &b));
    assert!(landed < interpolated && landed < 5e-6 * range(&b), "landed {landed} Pa, interpolated {interpolated} Pa");
}

#[test]
fn inputs_changed_after_the_integrator_passed_the_point_continue_from_the_integrated_state() {
    // A: 1 ms points to 0.5 s (the integrator runs ahead); B: one call to 0.5 s,
    // which lands there. Then both switch to 20 mA at 0.5 s.
    let u = |i: f64| inputs(i, 15e6);
    let mut a = Simulation::<Valve>::new(with_rtol(1e-8)).unwrap();
    let mut b = Simulation::<Valve>::new(with_rtol(1e-8)).unwrap();
    for sim in [&mut a, &mut b] {
        sim.initialize(0.0, u(0.0)).unwrap();
        sim.set_inputs(u(0.04), Inputs::ZERO);
    }
    for k in 1..=500 {
        a.set_inputs(u(0.04), Inputs::ZERO);
        a.advance(k as f64 * 1e-3).unwrap();
    }
    b.advance(0.5).unwrap();
    let ahead = a.state().to_vec();
    a.set_inputs(u(0.02), Inputs::ZERO);
    b.set_inputs(u(0.02), Inputs::ZERO);
    assert_eq!(a.time(), 0.5);
    // The state at 0.5 s integrated again from the last step's start agrees
    // with the interpolated one and with B's to the tolerance.
    let nominal = a.model().nominal();
    let scaled = |x: &[f64], y: &[f64]| {
        x.iter().zip(y).zip(&nominal).map(|((p, q), n)| (p - q).abs() / n.max(p.abs())).fold(0.0, f64::max)
    };
    assert!(scaled(a.state(), &ahead) < 1e-5, "{}", scaled(a.state(), &ahead));
    assert!(scaled(a.state(), b.state()) < 1e-5, "{}", scaled(a.state(), b.state()));
    let (mut pa, mut pb) = (Vec::new(), Vec::new());
    for k in 501..=1000 {
        let t = k as f64 * 1e-3;
        a.advance(t).unwrap();
        b.advance(t).unwrap();
        pa.push(a.outputs().p_brake);
        pb.push(b.outputs().p_brake);
    }
    let (worst, range) = (max_difference(&pa, &pb), range(&pb));
    assert!(worst < 1e-6 * range.max(1e6), "after the change: {worst} Pa");
}

#[test]
fn states_stay_finite_over_currents_and_supply_pressures() {
    for valve in [ValveType::Tsbpsv, ValveType::Prototype] {
        for &i in &[0.0, 0.02, -0.02, 0.04, -0.04] {
            for &ps in &[5e6, 10e6, 15e6, 21e6] {
                let mut sim = Simulation::<Valve>::new(params(valve)).unwrap();
                sim.initialize(0.0, inputs(0.0, ps)).unwrap();
                sim.set_inputs(inputs(i, ps), Inputs::ZERO);
                for k in 1..=10 {
                    sim.advance(0.05 * k as f64).unwrap_or_else(|e| panic!("{valve:?} i = {i} ps = {ps}: {e}"));
                    assert!(sim.state().iter().all(|v| v.is_finite()));
                    let o = sim.outputs();
                    assert!(
                        o.p_brake > -0.2e6 && o.p_brake <= ps * 1.05 + 1e6,
                        "{valve:?} i={i} ps={ps}: pb {}",
                        o.p_brake
                    );
                }
            }
        }
    }
}

#[test]
fn tsbpsv_step_settles_without_oscillation_and_the_prototype_overshoots_more() {
    let overshoot = |valve| {
        let (_, pb, _) = run(params(valve), 2.0, 1e-3, step40);
        let last = *pb.last().unwrap();
        let (i_peak, peak) =
            pb.iter().cloned().enumerate().fold((0, f64::MIN), |a, (i, p)| if p > a.1 { (i, p) } else { a });
        // After the peak: at most the one undershoot of a well-damped response. Measured
        // for the TSBPSV: the undershoot 5.2 % of the final value, the rebound after it
        // 0.42 %; the threshold (1 %, what counts as ringing) is below ten times that, so
        // the rebound is held to 2.4 times what it is.
        let wiggles = oscillations(&pb[i_peak..], 0.01 * last);
        ((peak - last) / last, wiggles)
    };
    let (tsb, tsb_wiggles) = overshoot(ValveType::Tsbpsv);
    let (proto, _) = overshoot(ValveType::Prototype);
    // Paper, Section 5.3: 5 % against 20 %.
    assert!(tsb < 0.08, "TSBPSV overshoot {tsb}");
    assert!(tsb_wiggles <= 1, "TSBPSV rings: {tsb_wiggles} turning points above 1 %");
    assert!(proto > tsb + 0.08, "prototype overshoot {proto} vs TSBPSV {tsb}");
}

/// σp = (C(tp) − C(∞))/C(∞) (paper, Section 5.3) of the step 0 → `current` at 0.2 s,
/// C(∞) the mean of the last 10 % of 1.5 s.
fn step_overshoot(valve: ValveType, current: f64) -> f64 {
    let (_, pb, _) = run(params(valve), 1.5, 1e-3, |t| if t < 0.2 { 0.0 } else { current });
    let tail = &pb[pb.len() - pb.len() / 10..];
    let steady = tail.iter().sum::<f64>() / tail.len() as f64;
    (pb.iter().cloned().fold(f64::MIN, f64::max) - steady) / steady
}

#[test]
fn overshoot_is_small_at_every_step_size_and_the_prototype_overshoots_more() {
    // validation/MODEL.md, "What sets the step response": the paper's 5 % and 20 % at 40 mA,
    // "no obvious overshoot" below it, the prototype above the TSBPSV at every size.
    for current in [0.01, 0.02, 0.03, 0.04] {
        let tsb = step_overshoot(ValveType::Tsbpsv, current);
        let proto = step_overshoot(ValveType::Prototype, current);
        if current < 0.035 {
            assert!(tsb <= 0.07, "TSBPSV overshoot {tsb} at {current} A");
        } else {
            assert!((0.03..=0.07).contains(&tsb), "TSBPSV overshoot {tsb} at 40 mA (paper: 5 %)");
            assert!((0.18..=0.22).contains(&proto), "prototype overshoot {proto} at 40 mA (paper: 20 %)");
        }
        assert!(proto > tsb + 0.05, "prototype {proto} against TSBPSV {tsb} at {current} A");
    }
}

#[test]
fn ramp_shows_no_oscillation_on_either_side() {
    for valve in [ValveType::Tsbpsv, ValveType::Prototype] {
        let (t, pb, sim) = run(params(valve), 4.6, 1e-3, ramp40);
        let range = pb.iter().cloned().fold(f64::MIN, f64::max) - pb[0];
        let side = |a: f64, b: f64| {
            let y: Vec<f64> = t.iter().zip(&pb).filter(|(t, _)| **t >= a && **t <= b).map(|(_, p)| *p).collect();
            oscillations(&y, 0.002 * range)
        };
        assert_eq!(side(0.0, 1.5), 0, "{valve:?} rising side");
        assert_eq!(side(3.0, 4.5), 0, "{valve:?} falling side");
        // The edge switching near null costs the integrator no flood of steps.
        assert!(sim.stats().accepted_steps < 50_000, "{valve:?}: {:?}", sim.stats());
    }
}

#[test]
fn regularisation_effect_is_below_the_integration_tolerance() {
    let (tight, loose) = (with_rtol(1e-10), with_rtol(1e-6));
    for current in [step40 as fn(f64) -> f64, ramp40] {
        let t_end = if current(4.0) > 0.0 { 0.6 } else { 4.6 };
        // Ten times sharper corners stand in for the ideal, non-smooth model.
        let (_, reference, _) = run_smoothed(tight.clone(), 0.1, t_end, 1e-3, current);
        let (_, default, _) = run_smoothed(tight.clone(), 1.0, t_end, 1e-3, current);
        let (_, at_tolerance, _) = run_smoothed(loose.clone(), 1.0, t_end, 1e-3, current);
        let range = range(&reference);
        let dev = |a: &[f64]| max_difference(a, &reference) / range;
        let (smoothing_effect, tolerance_effect) = (dev(&default), dev(&at_tolerance));
        // The default smoothing changes the result less than integrating at rtol = 1e-6 does.
        assert!(
            smoothing_effect < tolerance_effect,
            "smoothing: {smoothing_effect:.2e} of range, rtol 1e-6: {tolerance_effect:.2e}"
        );
    }
}

#[test]
fn parameters_outside_their_bounds_are_refused_not_panicked_on() {
    let mut p = params(ValveType::Tsbpsv);
    p.actuator.y_max = -0.41;
    let e = Valve::new(p).unwrap_err();
    assert!(e.0.contains("actuator.y_max"), "{e}");
    let mut p = params(ValveType::Tsbpsv);
    p.oil.beta = f64::NAN;
    assert!(Valve::new(p).is_err());
}

#[test]
fn equilibrium_exists_over_the_whole_current_range() {
    // Coarse over ±100 mA, fine around the thresholds where the brake port's closing edge
    // passes through its smoothing corner.
    let coarse = (-50..=50).map(|k| k as f64 * 2e-3);
    let fine = (-10..=30).map(|k| k as f64 * 1e-4);
    let currents: Vec<f64> = coarse.chain(fine).collect();
    for valve in [ValveType::Tsbpsv, ValveType::Prototype] {
        let v = Valve::new(params(valve)).unwrap();
        for ps in [10e6, 15e6, 21e6] {
            for &i in &currents {
                let u = inputs(i, ps);
                let x = v.equilibrium(&u).unwrap_or_else(|e| panic!("{valve:?} i = {i} A, ps = {ps} Pa: {e}"));
                let o = v.outputs(&x, &u);
                assert!(
                    o.p_brake.is_finite() && o.p_brake <= ps && o.p_brake > 0.0,
                    "{valve:?} i = {i}: pb {}",
                    o.p_brake
                );
            }
        }
    }
}

#[test]
fn integrator_memory_stays_encodable_after_integrating_to_the_largest_time() {
    // At rest the step size grows by up to 8 per step; towards t = f64::MAX its proposal
    // must stay finite, or the memory would no longer decode.
    let mut p = params(ValveType::Tsbpsv);
    p.solver.max_steps = 3000;
    let mut sim = Simulation::<Valve>::new(p.clone()).unwrap();
    sim.initialize(0.0, Inputs::default()).unwrap();
    sim.advance(f64::MAX).unwrap();
    let mut bytes = Vec::new();
    sim.encode(&mut bytes);
    let decoded = Simulation::<Valve>::decode(&bytes, &p).expect("the memory decodes");
    assert_eq!(decoded, sim);
}

#[test]
fn oil_volume_balance_closes_when_the_return_line_column_separates() {
    // Braking at 40 mA, then 20 kN on the piston and the current reversed at once: in an
    // almost degassed oil the return line's column separates at port H (a cavity near the
    // vapour pressure, where the compliance is a thousand times the liquid's).
    for air in [Parameters::default().oil.air_fraction, 1e-5] {
        let mut p = params(ValveType::Tsbpsv);
        p.oil.air_fraction = air;
        let v = Valve::new(p).unwrap();
        let n = v.dim();
        let mut x = v.equilibrium(&inputs(0.04, 15e6)).unwrap();
        x.push(0.0);
        let stored0 = v.stored_volume(&x[..n]);
        let mut nominal = v.nominal();
        nominal.push(1e-6);
        let mut solver = Radau5::new(n + 1, Options::from_nominals(1e-9, &nominal)).unwrap();
        let u = Inputs { current: -0.04, p_supply: 15e6, F_load: 20e3, ..Inputs::default() };
        let frozen = InputRamp { model: &v, inputs: u, slopes: Inputs::ZERO, t0: 0.0, delay: None };
        let system = WithVolumeIntegral(frozen);
        let (mut t, mut lowest) = (0.0, f64::MAX);
        for k in 1..=400 {
            solver.advance(&system, &mut t, &mut x, k as f64 * 1e-3).unwrap();
            lowest = lowest.min(x[v.layout.return_p]);
        }
        let stored = v.stored_volume(&x[..n]) - stored0;
        let net_in = x[n];
        // The brake gave back about 4 cm³.
        assert!(stored < -3e-6, "stored {stored}");
        assert!((net_in - stored).abs() < 1e-6 * stored.abs(), "air {air}: net inflow {net_in} m3, stored {stored} m3");
        let absolute = lowest + v.params.oil.p_atm;
        eprintln!("air {air}: port H down to {:.1} kPa absolute", absolute / 1e3);
        if air < 1e-4 {
            assert!(absolute < 10e3, "air {air}: port H only down to {absolute} Pa absolute");
        }
        assert!(absolute > v.params.oil.p_vapour - 1e3);
    }
}

#[test]
fn equilibrium_without_supply_is_at_tank_pressure_not_in_a_vacuum() {
    // Near the vapour pressure every pressure rate vanishes with the growing compliance; the
    // equilibrium must balance the flows, not just the rates.
    for valve in [ValveType::Tsbpsv, ValveType::Prototype] {
        let v = Valve::new(params(valve)).unwrap();
        for i in [0.0, 0.04] {
            let u = inputs(i, 0.0);
            let x = v.equilibrium(&u).unwrap();
            let l = &v.layout;
            for k in (l.brake_p..=l.brake_p + l.nb).chain(l.return_p..=l.return_p + l.nr).chain([Layout::P_CONTROL]) {
                assert!(x[k].abs() < 1e3, "{valve:?}, {i} A without supply: {} = {} Pa", l.name(k), x[k]);
            }
        }
    }
}

mod balance;
mod contract;

//! The importer's settings through the packaged FMU's C ABI: the tolerance of
//! fmi2SetupExperiment as the integrator's relative tolerance, and the log categories
//! (a handful of messages under logEvents, one per call under logCalls, plain sentences).
//! Tunable parameters are in `tests/tunable.rs`.

mod common;
#[macro_use]
mod harness;

use std::ffi::CStr;

use harness::*;

/// fmi2SetupExperiment at t = 0 with this tolerance (None: not defined).
fn setup(inst: &Inst, tolerance: Option<f64>) -> u32 {
    call!(fmi2SetupExperiment(inst.c, tolerance.is_some() as i32, tolerance.unwrap_or(0.0), 0.0, 1, 0.4))
}

/// solver.rtol in initialization mode, after the calls `before` made in Instantiated.
fn rtol_after(before: impl FnOnce(&Inst)) -> f64 {
    let inst = Inst::new();
    before(&inst);
    assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK, "{:?}", inst.last());
    inst.get("solver.rtol")
}

fn initialize(inst: &Inst) {
    assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK, "{:?}", inst.last());
    assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), OK, "{:?}", inst.last());
}

/// p_brake every 1 ms over 0.4 s, the current stepping to 40 mA at 50 ms.
fn step_response(inst: &Inst) -> Vec<f64> {
    (0..400)
        .map(|k| {
            let t = k as f64 * 1e-3;
            if k == 50 {
                assert_eq!(inst.set("current", 0.04), OK);
            }
            assert_eq!(inst.step(t, 1e-3), OK, "{:?}", inst.last());
            inst.get("p_brake")
        })
        .collect()
}

/// The step response at the importer's tolerance (None: none defined) or, with `rtol`,
/// at solver.rtol set with fmi2SetReal.
fn run(tolerance: Option<f64>, rtol: Option<f64>) -> Vec<f64> {
    let inst = Inst::new();
    assert_eq!(setup(&inst, tolerance), OK, "{:?}", inst.last());
    if let Some(r) = rtol {
        assert_eq!(inst.set("solver.rtol", r), OK);
    }
    initialize(&inst);
    step_response(&inst)
}

fn worst(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn the_experiments_tolerance_is_the_integrators() {
    let reference = run(None, Some(1e-12));
    let range = reference.iter().fold(0.0, |m: f64, p| m.max(p.abs()));
    let loose = worst(&run(Some(1e-3), None), &reference) / range;
    let tight = worst(&run(Some(1e-9), None), &reference) / range;
    let default = worst(&run(None, None), &reference) / range;
    println!(
        "largest error of p_brake over its range: 1e-3: {loose:.2e}, 1e-9: {tight:.2e}, none (1e-6): {default:.2e}"
    );
    // The tolerance bounds the local error of each step; the global error of p_brake over
    // the run stays within twice it (measured: 1.0e-9 at 1e-9, 3.4e-5 at 1e-3).
    assert!(tight <= 2e-9, "at 1e-9 within its tolerance of the reference: {tight:e}");
    assert!(loose <= 2e-3, "at 1e-3 within its tolerance: {loose:e}");
    assert!(loose > 1e3 * tight, "1e-3 and 1e-9 differ as they should: {loose:e}, {tight:e}");
    assert!(default > tight && default < loose, "no tolerance: solver.rtol's start value 1e-6: {default:e}");
    assert_eq!(
        run(Some(1e-6), None),
        run(None, None),
        "the default experiment's tolerance is solver.rtol's start value"
    );
}

#[test]
fn solver_rtol_set_by_the_importer_wins_over_the_experiments_tolerance() {
    for set_first in [false, true] {
        let inst = Inst::new().keep_all();
        assert_eq!(call!(fmi2SetDebugLogging(inst.c, 1, 1, &c"logEvents".as_ptr())), OK);
        if set_first {
            assert_eq!(inst.set("solver.rtol", 1e-8), OK);
        }
        assert_eq!(setup(&inst, Some(1e-3)), OK);
        let message = inst.last_message();
        if set_first {
            assert_eq!(
                message,
                "fmi2SetupExperiment: start time 0 s, stop time 0.4 s, relative tolerance 0.001 not used: \
                 solver.rtol = 1e-8 was set with fmi2SetReal and wins"
            );
        } else {
            assert_eq!(message, "fmi2SetupExperiment: start time 0 s, stop time 0.4 s, relative tolerance 0.001 (used by the integrator as solver.rtol)");
            assert_eq!(inst.set("solver.rtol", 1e-8), OK);
        }
        initialize(&inst);
        assert_eq!(inst.get("solver.rtol"), 1e-8, "set first: {set_first}");
    }
    assert_eq!(rtol_after(|i| assert_eq!(setup(i, Some(1e-3)), OK)), 1e-3);
    assert_eq!(run(Some(1e-3), Some(1e-8)), run(None, Some(1e-8)));
}

#[test]
fn tolerances_outside_the_integrators_range() {
    let inst = Inst::new();
    for bad in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
        assert_eq!(setup(&inst, Some(bad)), ERROR, "{bad}");
        assert!(
            inst.last_message()
                .starts_with(&format!("fmi2SetupExperiment: the tolerance {bad} is not a positive number")),
            "{}",
            inst.last_message()
        );
    }
    assert_eq!(setup(&inst, Some(0.5)), WARNING);
    assert_eq!(
        inst.last(),
        (WARNING, "logStatusWarning".into(), "fmi2SetupExperiment: the relative tolerance 0.5 is outside the integrator's range [1e-12, 0.01] (solver.rtol's bounds); it uses 0.01".into())
    );
    assert!(inst.violations().is_empty(), "{:?}", inst.violations());
    assert_eq!(rtol_after(|i| assert_eq!(setup(i, Some(0.5)), WARNING)), 1e-2);
    assert_eq!(rtol_after(|i| assert_eq!(setup(i, Some(1e-15)), WARNING)), 1e-12);
    assert_eq!(rtol_after(|i| assert_eq!(setup(i, None), OK)), 1e-6, "no tolerance: solver.rtol's start value");
    let kept = |i: &Inst| {
        assert_eq!(setup(i, Some(1e-4)), OK);
        assert_eq!(setup(i, None), OK);
    };
    assert_eq!(rtol_after(kept), 1e-4, "a later call without a tolerance keeps the one set");
}

/// The messages of a 3000-step closed loop (set the current, step 1 ms, read p_brake)
/// with `categories` enabled, and the number of calls made after enabling them.
fn closed_loop(categories: &[&CStr], current_above_rating: bool) -> (Vec<(u32, String, String)>, usize) {
    let inst = Inst::new().keep_all();
    let names: Vec<_> = categories.iter().map(|c| c.as_ptr()).collect();
    assert_eq!(call!(fmi2SetDebugLogging(inst.c, 1, names.len(), names.as_ptr())), OK);
    let mut calls = 1;
    assert_eq!(setup(&inst, Some(1e-6)), OK);
    initialize(&inst);
    calls += 3;
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        let current = if current_above_rating && k == 1000 { 0.06 } else { 0.04 * (k as f64 / 3000.0) };
        let status = inst.set("current", current);
        assert!(status == OK || status == WARNING);
        assert_eq!(inst.step(t, 1e-3), OK, "{:?}", inst.last());
        inst.get("p_brake");
        calls += 3;
    }
    if current_above_rating {
        assert_eq!(inst.set("actuator.Kg", 2e6), OK);
        calls += 1;
    }
    assert_eq!(call!(fmi2Terminate(inst.c)), OK);
    calls += 1;
    assert!(inst.violations().is_empty(), "{:?}", inst.violations());
    (inst.messages(), calls)
}

fn plain(messages: &[(u32, String, String)]) {
    for (_, _, m) in messages {
        assert!(!m.contains("Some(") && !m.contains("None"), "Rust notation in {m:?}");
    }
}

#[test]
fn log_events_are_a_handful_and_log_calls_one_per_call() {
    let (events, _) = closed_loop(&[c"logEvents"], false);
    let texts: Vec<&str> = events.iter().map(|m| m.2.as_str()).collect();
    assert_eq!(
        texts,
        [
            "fmi2SetupExperiment: start time 0 s, stop time 0.4 s, relative tolerance 1e-6 (used by the integrator as solver.rtol)",
            "fmi2EnterInitializationMode: initialization mode entered",
            "fmi2ExitInitializationMode: initialized for co-simulation at time 0 s",
            texts[3],
        ]
    );
    assert!(
        texts[3].starts_with("fmi2Terminate: terminated at time 2.99")
            || texts[3].starts_with("fmi2Terminate: terminated at time 3"),
        "{}",
        texts[3]
    );
    plain(&events);

    let (calls, n) = closed_loop(&[c"logCalls"], false);
    assert_eq!(calls.len(), n, "one message per call");
    assert!(calls.iter().all(|m| m.0 == OK && m.1 == "logCalls"));
    assert_eq!(calls[0].2, "fmi2SetDebugLogging returned fmi2OK");
    assert_eq!(calls[4].2, "fmi2SetReal: current = 0 A");
    assert_eq!(calls[5].2, "fmi2DoStep: from 0 s to 0.001 s");
    assert!(calls[6].2.starts_with("fmi2GetReal: p_brake = ") && calls[6].2.ends_with(" Pa"), "{}", calls[6].2);
    plain(&calls);

    // Everything: a warning goes out as a warning, a tuned parameter as an event.
    let (all, n) = closed_loop(&[c"logAll"], true);
    plain(&all);
    let warnings: Vec<_> = all.iter().filter(|m| m.0 == WARNING).collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert_eq!(warnings[0].1, "logStatusWarning");
    assert!(warnings[0].2.starts_with("fmi2SetReal: current = 0.06 A exceeds the rated current"), "{}", warnings[0].2);
    let events: Vec<_> = all.iter().filter(|m| m.1 == "logEvents").map(|m| m.2.as_str()).collect();
    assert_eq!(events.len(), 5, "{events:?}");
    assert!(
        events[3].starts_with("fmi2SetReal: actuator.Kg = 2e6 N/m from time ") && events[3].ends_with(" s on"),
        "{}",
        events[3]
    );
    assert_eq!(all.iter().filter(|m| m.1 == "logCalls").count(), n);
}

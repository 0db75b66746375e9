//! Tests of the integrator against problems with known solutions.

use super::test_problems::{LinearTest, Robertson, VanDerPol};
use super::*;

/// Integrate `sys` from `x0` at 0 to `t_end` in one call.
fn solve<S: OdeSystem>(sys: &S, x0: &[f64], t_end: f64, options: Options) -> (Vec<f64>, Statistics) {
    let mut solver = Radau5::new(sys.dim(), options).unwrap();
    let (mut t, mut x) = (0.0, x0.to_vec());
    solver.advance(sys, &mut t, &mut x, t_end).unwrap();
    assert_eq!(t, t_end);
    (x, solver.statistics())
}

fn max_rel_err(x: &[f64], reference: &[f64], floor: f64) -> f64 {
    x.iter().zip(reference).map(|(a, b)| (a - b).abs() / b.abs().max(floor)).fold(0.0, f64::max)
}

/// Least-squares slope of log(err) against log(h).
fn slope(hs: &[f64], errs: &[f64]) -> f64 {
    let lx: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let ly: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// Nonlinear, non-autonomous x' = -2 t x^2, x(0) = 1: x = 1 / (1 + t^2).
/// Newton really iterates; the Jacobian is left to finite differences.
struct Riccati;
impl OdeSystem for Riccati {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = -2.0 * t * x[0] * x[0];
    }
}

fn fixed_step_error<S: OdeSystem>(sys: &S, x0: &[f64], t_end: f64, steps: usize, exact: &[f64]) -> f64 {
    let mut solver = Radau5::new(sys.dim(), Options::new(sys.dim(), 1e-13, 1e-15)).unwrap();
    let (mut t, mut x) = (0.0, x0.to_vec());
    let h = t_end / steps as f64;
    for _ in 0..steps {
        solver.step_fixed(sys, &mut t, &mut x, h).unwrap();
    }
    assert!((t - t_end).abs() < 1e-12);
    x.iter().zip(exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
}

#[test]
fn fixed_step_order_is_five() {
    // Linear, non-autonomous, non-stiff (the lag's rate is 1).
    let lin = LinearTest::new(0.5, 2.0, 1.0);
    let x0 = [1.0, 0.5, 2.0];
    let exact = lin.exact(2.0, &x0);
    let steps = [4usize, 8, 16, 32];
    let hs: Vec<f64> = steps.iter().map(|&s| 2.0 / s as f64).collect();
    let errs: Vec<f64> = steps.iter().map(|&s| fixed_step_error(&lin, &x0, 2.0, s, &exact)).collect();
    let p = slope(&hs, &errs);
    println!("linear: errors {errs:?}, slope {p:.3}");
    assert!((4.5..=5.6).contains(&p), "observed order {p}");

    // Nonlinear, finite-difference Jacobian.
    let errs: Vec<f64> = steps.iter().map(|&s| fixed_step_error(&Riccati, &[1.0], 2.0, s, &[1.0 / 5.0])).collect();
    let p = slope(&hs, &errs);
    println!("riccati: errors {errs:?}, slope {p:.3}");
    assert!((4.5..=5.6).contains(&p), "observed order {p}");
}

#[test]
fn adaptive_error_falls_with_tolerance() {
    // Stiff lag (rate 1e4) plus smooth rotation.
    let lin = LinearTest::new(0.3, 3.0, 1e4);
    let x0 = [1.0, 0.0, 2.0];
    let exact = lin.exact(5.0, &x0);
    let mut last = f64::INFINITY;
    let mut steps_last = 0;
    for rtol in [1e-3, 1e-5, 1e-7, 1e-9, 1e-11] {
        let (x, st) = solve(&lin, &x0, 5.0, Options::new(3, rtol, rtol));
        let err = max_rel_err(&x, &exact, 1.0);
        println!("rtol {rtol:e}: error {err:e}, {st:?}");
        assert!(err < last, "error {err} did not fall below {last}");
        assert!(err < 20.0 * rtol, "error {err} not consistent with rtol {rtol}");
        assert!(st.accepted_steps > steps_last);
        last = err;
        steps_last = st.accepted_steps;
    }
}

#[test]
fn robertson_to_40_matches_reference() {
    for analytic in [true, false] {
        let sys = Robertson { analytic_jacobian: analytic, ..Robertson::new() };
        let rtol = 1e-8;
        // atol per state from nominal magnitudes (1, 1e-5, 1).
        let opts = Options::from_nominals(rtol, &[1.0, 1e-5, 1.0]);
        let (x, st) = solve(&sys, &Robertson::X0, 40.0, opts);
        let err = max_rel_err(&x, &Robertson::REF_T40, 0.0);
        println!("analytic {analytic}: rel. error {err:e}, {st:?}");
        assert!(err < 100.0 * rtol, "relative error {err}");
        assert!((x.iter().sum::<f64>() - 1.0).abs() < 1e-12, "mass not conserved");
        assert!(st.accepted_steps < 500);
    }
}

#[test]
fn robertson_to_1e11_matches_reference() {
    let sys = Robertson::new();
    let rtol = 1e-8;
    // x2 falls to 1e-13 at the end: give it an absolute floor well below that.
    let opts = Options::with_atol(rtol, vec![1e-20, 1e-24, 1e-20]);
    let (x, st) = solve(&sys, &Robertson::X0, 1e11, opts);
    let err = max_rel_err(&x, &Robertson::REF_T1E11, 0.0);
    println!("rel. error {err:e}, {st:?}");
    assert!(err < 1000.0 * rtol, "relative error {err}");
}

#[test]
fn van_der_pol_mu_1000_matches_reference() {
    for analytic in [true, false] {
        let sys = VanDerPol { analytic_jacobian: analytic, ..VanDerPol::with_mu(1000.0) };
        let rtol = 1e-8;
        let (x, st) = solve(&sys, &VanDerPol::X0, 2.0, Options::new(2, rtol, rtol));
        let err = max_rel_err(&x, &VanDerPol::REF_T2_MU1000, 0.0);
        println!("analytic {analytic}: rel. error {err:e}, {st:?}");
        assert!(err < 1000.0 * rtol, "relative error {err}");
    }
}

#[test]
fn lands_exactly_and_continues_without_restart() {
    let sys = Robertson::new();
    let opts = Options::from_nominals(1e-6, &[1.0, 1e-5, 1.0]);
    let (_, single) = solve(&sys, &Robertson::X0, 40.0, opts.clone());

    let mut solver = Radau5::new(3, opts).unwrap();
    let (mut t, mut x) = (0.0, Robertson::X0.to_vec());
    let points = 4000;
    for k in 1..=points {
        let t_end = 40.0 * k as f64 / points as f64;
        let before = solver.statistics();
        solver.advance(&sys, &mut t, &mut x, t_end).unwrap();
        assert_eq!(t, t_end, "must land exactly on the communication point");
        let after = solver.statistics();
        // A call only evaluates a Jacobian if a step needed one.
        assert!(
            after.jacobian_evaluations - before.jacobian_evaluations
                <= after.accepted_steps - before.accepted_steps + after.rejected_steps - before.rejected_steps
        );
    }
    let comm = solver.statistics();
    println!("single call {single:?}\n{points} points {comm:?}");
    assert!(max_rel_err(&x, &Robertson::REF_T40, 0.0) < 1e-4);
    // The Jacobian count does not grow with the number of communication points.
    assert!(comm.jacobian_evaluations < 2 * single.jacobian_evaluations + 20, "{comm:?} vs {single:?}");
    assert!(comm.jacobian_evaluations < points / 10);
}

#[test]
fn equal_communication_steps_reuse_the_lu() {
    // Linear problem: Newton converges at once, so Jacobian and LU stay valid.
    let sys = LinearTest::new(0.1, 1.0, 1e5);
    let x0 = [1.0, 0.0, 0.0];
    let mut solver = Radau5::new(3, Options::new(3, 1e-6, 1e-9)).unwrap();
    let (mut t, mut x) = (0.0, x0.to_vec());
    // Let the step size settle, then take many equal communication steps that
    // are shorter than the natural step.
    solver.advance(&sys, &mut t, &mut x, 1.0).unwrap();
    let before = solver.statistics();
    let dt = 1e-3;
    for k in 1..=1000 {
        solver.advance(&sys, &mut t, &mut x, 1.0 + dt * k as f64).unwrap();
    }
    let after = solver.statistics();
    println!("{before:?}\n{after:?}");
    assert_eq!(after.jacobian_evaluations, before.jacobian_evaluations);
    assert!(after.lu_factorizations - before.lu_factorizations <= 2, "{before:?} {after:?}");
    let exact = sys.exact(t, &x0);
    assert!(max_rel_err(&x, &exact, 1.0) < 1e-6);
}

/// Advance through a few communication points, returning the states.
fn run_points<S: OdeSystem>(solver: &mut Radau5, sys: &S, t: &mut f64, x: &mut [f64], points: &[f64]) -> Vec<Vec<f64>> {
    points
        .iter()
        .map(|&p| {
            solver.advance(sys, t, x, p).unwrap();
            x.to_vec()
        })
        .collect()
}

fn bits(v: &[Vec<f64>]) -> Vec<Vec<u64>> {
    v.iter().map(|x| x.iter().map(|a| a.to_bits()).collect()).collect()
}

#[test]
fn restored_copies_continue_bit_identically() {
    let sys = VanDerPol { analytic_jacobian: false, ..VanDerPol::with_mu(1000.0) };
    let mut solver = Radau5::new(2, Options::new(2, 1e-6, 1e-6)).unwrap();
    let (mut t, mut x) = (0.0, VanDerPol::X0.to_vec());
    run_points(&mut solver, &sys, &mut t, &mut x, &[0.3, 0.55, 0.8]);

    // Snapshot: clone, and encode/decode.
    let clone = solver.clone();
    let mut bytes = Vec::new();
    solver.encode(&mut bytes);
    let mut slice = bytes.as_slice();
    let decoded = Radau5::decode(&mut slice).unwrap();
    assert!(slice.is_empty(), "decode must consume exactly the encoding");
    assert_eq!(decoded, solver);
    let mut again = Vec::new();
    decoded.encode(&mut again);
    assert_eq!(again, bytes);
    let (t0, x0) = (t, x.clone());

    let later = [0.81, 0.9, 1.3, 2.0];
    let reference = run_points(&mut solver, &sys, &mut t, &mut x, &later);
    for mut copy in [clone, decoded] {
        let (mut tc, mut xc) = (t0, x0.clone());
        let states = run_points(&mut copy, &sys, &mut tc, &mut xc, &later);
        assert_eq!(bits(&states), bits(&reference));
        assert_eq!(copy, solver);
        assert_eq!(copy.statistics(), solver.statistics());
    }
}

#[test]
fn decode_rejects_corrupt_input_without_panicking() {
    let mut solver = Radau5::new(3, Options::new(3, 1e-6, 1e-9)).unwrap();
    let (mut t, mut x) = (0.0, Robertson::X0.to_vec());
    solver.advance(&Robertson::new(), &mut t, &mut x, 1.0).unwrap();
    let mut bytes = Vec::new();
    solver.encode(&mut bytes);
    for len in 0..bytes.len() {
        let mut s = &bytes[..len];
        assert!(Radau5::decode(&mut s).is_err(), "truncated at {len}");
    }
    // Huge dimension.
    let mut huge = bytes.clone();
    huge[..8].copy_from_slice(&u64::MAX.to_le_bytes());
    assert!(Radau5::decode(&mut huge.as_slice()).is_err());
    // Bad flag byte (the predictor's comes right after the options and the step size:
    // dimension, rtol, atol, h_init, h_max, h_min, max_steps, theta_jac, pattern flag, h).
    let flag_at = 8 + 8 + 3 * 8 + 3 * 8 + 8 + 8 + 1 + 8;
    let mut bad = bytes.clone();
    bad[flag_at] = 7;
    assert!(Radau5::decode(&mut bad.as_slice()).is_err());
}

/// Exponential decay that turns into NaN after t = 1.
struct PoisonedAfter(f64);
impl OdeSystem for PoisonedAfter {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = -x[0];
        dx[1] = if t > self.0 { f64::NAN } else { -2.0 * x[1] };
    }
}

#[test]
fn persistent_nan_is_an_error_at_the_last_good_step() {
    let sys = PoisonedAfter(1.0);
    let mut solver = Radau5::new(2, Options::new(2, 1e-6, 1e-9)).unwrap();
    let (mut t, mut x) = (0.0, vec![1.0, 1.0]);
    solver.advance(&sys, &mut t, &mut x, 0.5).unwrap();
    let err = solver.advance(&sys, &mut t, &mut x, 2.0).unwrap_err();
    println!("{err} ({t}, {x:?}) {:?}", solver.statistics());
    assert!(matches!(err, SolverError::NonFinite { .. }), "{err:?}");
    assert_eq!(err.time(), Some(t));
    assert!(t <= 1.0 && t > 0.5);
    assert!(x.iter().all(|v| v.is_finite()));
    // The state is the solution at the returned time, not a half-updated one.
    assert!((x[0] - (-t).exp()).abs() < 1e-5 && (x[1] - (-2.0 * t).exp()).abs() < 1e-5);
    // The integrator can still be driven (and fails the same way).
    assert!(solver.advance(&sys, &mut t, &mut x, 2.0).is_err());
}

/// Transient NaN: the right-hand side fails for stage points with x far from
/// the solution; must only cause rejections.
struct NanAboveOne;
impl OdeSystem for NanAboveOne {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        // x' = -50 (x - 0.99): approaches 0.99 from 0 quickly; NaN beyond 1.
        dx[0] = if x[0] > 1.0 { f64::NAN } else { -50.0 * (x[0] - 0.99) };
    }
}

#[test]
fn transient_nan_causes_rejection_not_failure() {
    let mut opts = Options::new(1, 1e-3, 1e-6);
    opts.h_init = 1.0; // far too large: stage values overshoot into the NaN region
    let mut solver = Radau5::new(1, opts).unwrap();
    let (mut t, mut x) = (0.0, vec![0.0]);
    solver.advance(&NanAboveOne, &mut t, &mut x, 5.0).unwrap();
    assert_eq!(t, 5.0);
    assert!((x[0] - 0.99).abs() < 1e-6);
    assert!(solver.statistics().rejected_steps > 0);
}

#[test]
fn other_failures_are_values() {
    let sys = Robertson::new();
    // Too many steps.
    let mut opts = Options::new(3, 1e-10, 1e-14);
    opts.max_steps = 5;
    let mut solver = Radau5::new(3, opts).unwrap();
    let (mut t, mut x) = (0.0, Robertson::X0.to_vec());
    let err = solver.advance(&sys, &mut t, &mut x, 40.0).unwrap_err();
    assert!(matches!(err, SolverError::TooManySteps { .. }));
    assert_eq!(err.time(), Some(t));
    // Newton cannot converge with a wrong (zero) Jacobian on a stiff problem
    // unless the step is tiny, which h_min forbids.
    struct WrongJacobian(LinearTest);
    impl OdeSystem for WrongJacobian {
        fn dim(&self) -> usize {
            3
        }
        fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
            self.0.rhs(t, x, dx)
        }
        fn jacobian(&self, _t: f64, _x: &[f64], jac: &mut [f64]) -> bool {
            jac.iter_mut().for_each(|v| *v = 0.0);
            true
        }
    }
    let mut opts = Options::new(3, 1e-6, 1e-9);
    opts.h_min = 1e-3;
    let mut solver = Radau5::new(3, opts).unwrap();
    let (mut t, mut x) = (0.0, vec![1.0, 0.0, 3.0]);
    let err = solver.advance(&WrongJacobian(LinearTest::new(0.1, 1.0, 1e6)), &mut t, &mut x, 1.0).unwrap_err();
    assert!(matches!(err, SolverError::NewtonDivergence { .. }), "{err:?}");
    assert_eq!((t, x.as_slice()), (0.0, [1.0, 0.0, 3.0].as_slice()));
    // The error test can not be met with h >= h_min on a fast oscillation
    // (linear, so Newton converges at once).
    let mut opts = Options::new(3, 1e-10, 1e-14);
    opts.h_min = 0.5;
    let mut solver = Radau5::new(3, opts).unwrap();
    let (mut t, mut x) = (0.0, vec![1.0, 0.0, 0.0]);
    let err = solver.advance(&LinearTest::new(0.0, 100.0, 1.0), &mut t, &mut x, 40.0).unwrap_err();
    assert!(matches!(err, SolverError::StepSizeUnderflow { .. }), "{err:?}");
    println!("{err}");
    // Bad arguments.
    let mut solver = Radau5::new(3, Options::new(3, 1e-6, 1e-9)).unwrap();
    let (mut t, mut x) = (1.0, Robertson::X0.to_vec());
    assert!(matches!(solver.advance(&sys, &mut t, &mut x, 0.5), Err(SolverError::InvalidInput { .. })));
    assert!(matches!(solver.advance(&sys, &mut t, &mut x, f64::NAN), Err(SolverError::InvalidInput { .. })));
    assert!(matches!(solver.advance(&sys, &mut t, &mut x[..2], 2.0), Err(SolverError::InvalidInput { .. })));
    assert!(matches!(
        solver.advance(&VanDerPol::with_mu(1.0), &mut t, &mut x[..2], 2.0),
        Err(SolverError::InvalidInput { .. })
    ));
    x[1] = f64::INFINITY;
    assert!(matches!(solver.advance(&sys, &mut t, &mut x, 2.0), Err(SolverError::NonFinite { .. })));
    assert!(Radau5::new(2, Options::new(3, 1e-6, 1e-9)).is_err());
    assert!(Radau5::new(MAX_DIM + 1, Options::new(MAX_DIM + 1, 1e-6, 1e-9)).is_err());
    assert!(solver.step_fixed(&sys, &mut t, &mut x, -1.0).is_err());
    assert_eq!(t, 1.0);
}

#[test]
fn reset_restarts_cold_and_same_time_is_a_no_op() {
    let sys = VanDerPol::with_mu(10.0);
    let mut solver = Radau5::new(2, Options::new(2, 1e-6, 1e-6)).unwrap();
    let (mut t, mut x) = (0.0, VanDerPol::X0.to_vec());
    solver.advance(&sys, &mut t, &mut x, 1.0).unwrap();
    let st = solver.statistics();
    solver.advance(&sys, &mut t, &mut x, 1.0).unwrap();
    assert_eq!(solver.statistics(), st);
    assert!(solver.step_size() > 0.0);
    solver.reset();
    assert_eq!(solver.step_size(), 0.0);
    solver.advance(&sys, &mut t, &mut x, 1.5).unwrap();
    let after = solver.statistics();
    assert!(after.jacobian_evaluations > st.jacobian_evaluations);
    // Reference in one go (the reset changes the step sequence, not the solution).
    let (xr, _) = solve(&sys, &VanDerPol::X0, 1.5, Options::new(2, 1e-10, 1e-10));
    assert!(max_rel_err(&x, &xr, 1.0) < 1e-4);
    // invalidate_jacobian forces one evaluation at the next step.
    solver.invalidate_jacobian();
    solver.advance(&sys, &mut t, &mut x, 1.50001).unwrap();
    assert!(solver.statistics().jacobian_evaluations > after.jacobian_evaluations);
}

#[test]
fn states_changed_by_the_caller_are_picked_up() {
    let sys = LinearTest::new(0.0, 1.0, 1.0);
    let mut solver = Radau5::new(3, Options::new(3, 1e-9, 1e-12)).unwrap();
    let (mut t, mut x) = (0.0, vec![1.0, 0.0, 0.0]);
    solver.advance(&sys, &mut t, &mut x, 1.0).unwrap();
    // Jump the state (as an event would), without reset.
    let x1 = [0.0, 2.0, 1.0];
    x.copy_from_slice(&x1);
    solver.advance(&sys, &mut t, &mut x, 2.0).unwrap();
    // Compare with a fresh solve of the shifted problem: x(t) from x1 at t = 1.
    let mut fresh = Radau5::new(3, Options::new(3, 1e-9, 1e-12)).unwrap();
    let (mut tf, mut xf) = (1.0, x1.to_vec());
    fresh.advance(&sys, &mut tf, &mut xf, 2.0).unwrap();
    assert!(max_rel_err(&x, &xf, 1.0) < 1e-7, "{x:?} vs {xf:?}");
}

#[test]
fn dense_output_interpolates_the_last_step() {
    let sys = LinearTest::new(0.2, 1.0, 2.0);
    let x0 = [1.0, 0.0, 0.5];
    let mut solver = Radau5::new(3, Options::new(3, 1e-10, 1e-12)).unwrap();
    let (mut t, mut x) = (0.0, x0.to_vec());
    let mut out = [0.0; 3];
    assert!(!solver.interpolate(0.0, &mut out));
    solver.advance(&sys, &mut t, &mut x, 1.0).unwrap();
    assert!(solver.interpolate(1.0, &mut out));
    assert_eq!(out.to_vec(), x);
    let ts = 1.0 - 0.3 * solver.step_size().min(0.01);
    assert!(solver.interpolate(ts, &mut out));
    assert!(max_rel_err(&out, &sys.exact(ts, &x0), 1.0) < 1e-8);
    assert!(!solver.interpolate(1.5, &mut out));
}

/// `x' = 3 t²` (and `y' = 2 t`): the collocation polynomial of degree 3 is the solution
/// itself, so the dense output is exact anywhere in the last step, not only near its end.
struct Cubic;
impl OdeSystem for Cubic {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, _x: &[f64], dx: &mut [f64]) {
        dx[0] = 3.0 * t * t;
        dx[1] = 2.0 * t;
    }
}

#[test]
fn dense_output_is_the_collocation_polynomial_across_the_whole_step() {
    let mut options = Options::new(2, 1e-3, 1e-3);
    options.h_init = 0.5;
    let mut solver = Radau5::new(2, options).unwrap();
    let (mut t, mut x) = (0.0, vec![0.0, 0.0]);
    solver.advance(&Cubic, &mut t, &mut x, 1.0).unwrap();
    assert!((x[0] - 1.0).abs() < 1e-14 && (x[1] - 1.0).abs() < 1e-14, "{x:?}");
    let mut out = [0.0; 2];
    let mut inside = 0;
    for k in 1..20 {
        let ts = 1.0 - 0.05 * k as f64;
        if solver.interpolate(ts, &mut out) {
            inside += 1;
            assert!((out[0] - ts.powi(3)).abs() < 1e-14, "x({ts}) = {} against {}", out[0], ts.powi(3));
            assert!((out[1] - ts * ts).abs() < 1e-14, "y({ts}) = {} against {}", out[1], ts * ts);
        }
    }
    assert!(inside >= 3, "the last step spans {inside} of the points");
}

#[test]
fn zero_dimensional_system() {
    struct Empty;
    impl OdeSystem for Empty {
        fn dim(&self) -> usize {
            0
        }
        fn rhs(&self, _t: f64, _x: &[f64], _dx: &mut [f64]) {}
    }
    let mut solver = Radau5::new(0, Options::new(0, 1e-6, 1e-6)).unwrap();
    let (mut t, mut x) = (0.0, Vec::<f64>::new());
    solver.advance(&Empty, &mut t, &mut x, 3.0).unwrap();
    assert_eq!(t, 3.0);
    let mut bytes = Vec::new();
    solver.encode(&mut bytes);
    assert_eq!(Radau5::decode(&mut bytes.as_slice()).unwrap(), solver);
}

#[test]
fn tiny_intervals_and_step_limits() {
    let sys = LinearTest::new(0.5, 2.0, 1e3);
    let x0 = [1.0, 0.5, 2.0];
    let mut solver = Radau5::new(3, Options::new(3, 1e-8, 1e-10)).unwrap();
    let (mut t, mut x) = (0.0, x0.to_vec());
    solver.advance(&sys, &mut t, &mut x, 1.0).unwrap();
    // Intervals of one and a few units in the last place still land exactly.
    for _ in 0..3 {
        let t_end = f64::from_bits(t.to_bits() + 1);
        solver.advance(&sys, &mut t, &mut x, t_end).unwrap();
        assert_eq!(t, t_end);
    }
    let t_end = t + 1e-14;
    solver.advance(&sys, &mut t, &mut x, t_end).unwrap();
    assert_eq!(t, t_end);
    assert!(max_rel_err(&x, &sys.exact(t, &x0), 1.0) < 1e-7);
    // h_max bounds every step.
    let mut opts = Options::new(3, 1e-6, 1e-9);
    opts.h_max = 0.01;
    let (_, st) = solve(&sys, &x0, 1.0, opts);
    assert!(st.accepted_steps >= 100, "{st:?}");
    // A given first step is used (and corrected if too large).
    let mut opts = Options::new(3, 1e-6, 1e-9);
    opts.h_init = 0.5;
    let (x, st) = solve(&sys, &x0, 1.0, opts);
    assert!(st.rejected_steps >= 1, "{st:?}");
    assert!(max_rel_err(&x, &sys.exact(1.0, &x0), 1.0) < 1e-4);
}

/// The integrator's own state (`set_state`, `integrate_to`, `integrate_past`,
/// `rewind_to_last_step_start`) integrates bit for bit as a caller's `t` and `x` through
/// `advance` and `advance_past`, with the same work.
#[test]
fn the_integrators_own_state_integrates_as_a_callers() {
    let sys = VanDerPol::with_mu(100.0);
    let opts = || Options::new(2, 1e-7, 1e-7);
    let (mut theirs, mut ours) = (Radau5::new(2, opts()).unwrap(), Radau5::new(2, opts()).unwrap());
    let (mut t, mut x) = (0.0, VanDerPol::X0);
    ours.set_state(0.0, &VanDerPol::X0).unwrap();
    for k in 1..=20 {
        // Landing on the points, then stepping past them (the later points a no-op while
        // the last step covers them).
        let t_end = 0.05 * k as f64;
        if k > 12 {
            theirs.advance_past(&sys, &mut t, &mut x, t_end).unwrap();
            ours.integrate_past(&sys, t_end).unwrap();
        } else {
            theirs.advance(&sys, &mut t, &mut x, t_end).unwrap();
            ours.integrate_to(&sys, t_end).unwrap();
        }
        assert_eq!((ours.time().to_bits(), ours.state()), (t.to_bits(), &x[..]), "at {t_end}");
    }
    assert_eq!(ours.statistics(), theirs.statistics());
    // Back to the start of the last step, from its dense output, and on again.
    let t0 = ours.last_step_start().unwrap();
    let mut start = [0.0; 2];
    assert!(theirs.interpolate(t0, &mut start));
    assert!(ours.rewind_to_last_step_start());
    assert_eq!((ours.time(), ours.state()), (t0, &start[..]));
    let (mut t, mut x) = (t0, start);
    theirs.advance(&sys, &mut t, &mut x, 1.5).unwrap();
    ours.integrate_to(&sys, 1.5).unwrap();
    assert_eq!(ours.state(), &x[..]);
    assert!(ours.set_state(1.5, &[f64::NAN, 0.0]).is_err(), "a non-finite state is refused");
    assert!(ours.integrate_to(&sys, 1.0).is_err(), "no end before the state's time");
}

//! Radau5's coefficients against the Radau IIA tableau.

use super::*;

/// The Radau IIA Butcher matrix.
fn butcher() -> [[f64; 3]; 3] {
    let s6 = 6f64.sqrt();
    [
        [(88.0 - 7.0 * s6) / 360.0, (296.0 - 169.0 * s6) / 1800.0, (-2.0 + 3.0 * s6) / 225.0],
        [(296.0 + 169.0 * s6) / 1800.0, (88.0 + 7.0 * s6) / 360.0, (-2.0 - 3.0 * s6) / 225.0],
        [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
    ]
}

fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

#[test]
fn coefficients_are_consistent() {
    let s6 = 6f64.sqrt();
    assert!((C1 - (4.0 - s6) / 10.0).abs() < 1e-16);
    assert!((C2 - (4.0 + s6) / 10.0).abs() < 1e-16);
    assert!((GAMMA - (3.0 + 3f64.powf(2.0 / 3.0) - 3f64.powf(1.0 / 3.0))).abs() < 1e-14);
    assert!((E1 - (-13.0 - 7.0 * s6) / 3.0).abs() < 1e-14);
    assert!((E2 - (-13.0 + 7.0 * s6) / 3.0).abs() < 1e-14);
    let a = butcher();
    // Row sums are the nodes.
    for (row, c) in a.iter().zip([C1, C2, 1.0]) {
        assert!((row.iter().sum::<f64>() - c).abs() < 1e-15);
    }
    // TI T = I.
    let id = mul(&TI, &T);
    for i in 0..3 {
        for j in 0..3 {
            assert!((id[i][j] - f64::from(u8::from(i == j))).abs() < 1e-14);
        }
    }
    // TI A^{-1} T = blockdiag(GAMMA, [[ALPHA, BETA], [-BETA, ALPHA]]), i.e.
    // A T Lambda = T.
    let lambda = [[GAMMA, 0.0, 0.0], [0.0, ALPHA, BETA], [0.0, -BETA, ALPHA]];
    let lhs = mul(&mul(&a, &T), &lambda);
    for i in 0..3 {
        for j in 0..3 {
            assert!((lhs[i][j] - T[i][j]).abs() < 1e-14, "({i},{j})");
        }
    }
}

/// A slow state driven by a held input and a stiff one following both:
/// x0' = u - x0, x1' = 1e4 (x0 + u - x1).
struct Driven {
    u: f64,
}
impl OdeSystem for Driven {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = self.u - x[0];
        dx[1] = 1e4 * (x[0] + self.u - x[1]);
    }
}

/// The staircase u_k = 1 + `rise` k held over 100 steps of 10 ms, each jump through
/// `Radau5::jump`: the final state, the counters and how many jumps were carried.
fn staircase(rise: f64, rtol: f64) -> (Vec<f64>, Statistics, usize) {
    let mut solver = Radau5::new(2, Options::new(2, rtol, rtol)).unwrap();
    solver.set_state(0.0, &[1.0, 2.0]).unwrap();
    solver.integrate_to(&Driven { u: 1.0 }, 0.5).unwrap();
    let mut carried = 0;
    for k in 1..=100 {
        let sys = Driven { u: 1.0 + rise * k as f64 };
        carried += usize::from(solver.jump(&sys));
        solver.integrate_to(&sys, 0.5 + 0.01 * k as f64).unwrap();
    }
    (solver.state().to_vec(), solver.statistics(), carried)
}

#[test]
fn small_jumps_are_carried_at_the_step_size_and_large_ones_restart() {
    let (x, stats, carried) = staircase(1e-4, 1e-6);
    let (reference, ..) = staircase(1e-4, 1e-10);
    assert_eq!(carried, 100);
    // About one step per held interval, the factors kept: measured 112 steps and 13 LU
    // against 108 and 8 without the jumps (each restarting from a small step: 404 and 401).
    let before = staircase(0.0, 1e-6).1;
    assert!(stats.accepted_steps <= before.accepted_steps + 20, "{stats:?} vs {before:?}");
    assert!(stats.lu_factorizations <= before.lu_factorizations + 20, "{stats:?} vs {before:?}");
    assert_eq!(stats.rejected_steps, before.rejected_steps, "{stats:?} vs {before:?}");
    // Measured 2.6e-6 (the states about 1 and 2): the stiff state's kick, damped by the
    // L-stable step to R(-100) of it, within what rtol 1e-6 allows.
    let err = x.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(err < 2e-5, "error {err:e}");
    // Jumps of 10 % of the state: transients the error control cannot take in stride at
    // the step size of the held intervals (measured: 6 of 100 carried, those that find
    // the short steps of the previous restart).
    let (_, _, carried) = staircase(0.1, 1e-6);
    assert!(carried <= 20, "{carried} of 100 large jumps carried");
}

/// A lightly damped fast mode (4 kHz, ζ = 0.2, as the valve's pilot stage) driven by a
/// held input, with a slow state behind it: each jump of the input rings the mode, which
/// the error control has to follow over several steps of each held interval.
struct Kicked {
    u: f64,
}
impl OdeSystem for Kicked {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let w = 2.0 * std::f64::consts::PI * 4000.0;
        dx[0] = x[1];
        dx[1] = w * w * (self.u - x[0]) - 2.0 * 0.2 * w * x[1];
        dx[2] = (x[0] - x[2]) / 0.01;
    }
}

/// `Kicked` from rest at u = 1, the input rising by `rise` at each of `n` intervals of
/// 1 ms; the final state and the counters.
fn kicked_staircase(rise: f64, n: usize, rtol: f64) -> (Vec<f64>, Statistics, usize) {
    // Nominals in the valve's ratio of the spool's velocity to its travel (1e3 /s).
    let mut solver = Radau5::new(3, Options::from_nominals(rtol, &[1.0, 1e3, 1.0])).unwrap();
    solver.set_state(0.0, &[1.0, 0.0, 1.0]).unwrap();
    solver.integrate_to(&Kicked { u: 1.0 }, 0.01).unwrap();
    let mut carried = 0;
    for k in 1..=n {
        let sys = Kicked { u: 1.0 + rise * k as f64 };
        carried += usize::from(solver.jump(&sys));
        solver.integrate_to(&sys, 0.01 + 1e-3 * k as f64).unwrap();
    }
    (solver.state().to_vec(), solver.statistics(), carried)
}

#[test]
fn the_step_after_a_carried_jump_starts_where_the_error_control_left_the_last_one() {
    let (x, stats, carried) = kicked_staircase(1e-4, 200, 1e-6);
    let (reference, ..) = kicked_staircase(1e-4, 200, 1e-10);
    let (_, first, _) = kicked_staircase(1e-4, 100, 1e-6);
    assert_eq!(carried, 200);
    // The second hundred intervals, each a ring of the fast mode: measured 1400 steps, 179
    // rejected, 1312 LU (7 steps of each 1 ms); with the predictor kept across the jumps
    // and the cut first step repeated, 1580, 309 and 1549.
    let steps = stats.accepted_steps - first.accepted_steps;
    let rejected = stats.rejected_steps - first.rejected_steps;
    let lu = stats.lu_factorizations - first.lu_factorizations;
    assert!(steps <= 1480 && rejected <= 220 && lu <= 1400, "{steps} steps, {rejected} rejected, {lu} LU");
    // Measured 2.9e-6 of the nominals (the velocity's), within what rtol 1e-6 allows.
    let err = x.iter().zip(&reference).zip([1.0, 1e3, 1.0]).map(|((a, b), n)| (a - b).abs() / n).fold(0.0, f64::max);
    assert!(err < 3e-5, "error {err:e} of the nominals");
}

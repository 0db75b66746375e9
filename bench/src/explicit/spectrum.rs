//! The Jacobian's eigenvalues at states along the reference trajectory: the predicted
//! stability limits of the explicit integrators and the states of their limiting modes.

use brake_pressure_servo_valve::interface::Inputs;
use brake_pressure_servo_valve::model::Valve;
use nalgebra::{Complex, DMatrix, DVector};

use super::integrators::Method;

/// A state along a reference trajectory, with its time in s and inputs.
pub struct Sample {
    pub t: f64,
    pub x: Vec<f64>,
    pub u: Inputs,
}

/// Central-difference Jacobian of the RHS at `x` (column-major).
fn jacobian(valve: &Valve, x: &[f64], u: &Inputs) -> DMatrix<f64> {
    let n = x.len();
    let nominal = valve.nominal();
    let mut jac = DMatrix::zeros(n, n);
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let mut xp = x.to_vec();
    for j in 0..n {
        let d = f64::EPSILON.cbrt() * x[j].abs().max(nominal[j]);
        xp[j] = x[j] + d;
        valve.derivatives(&xp, u, &mut fp);
        xp[j] = x[j] - d;
        valve.derivatives(&xp, u, &mut fm);
        xp[j] = x[j];
        for i in 0..n {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * d);
        }
    }
    jac
}

/// The Jacobian in nominal-scaled states, D⁻¹ J D with D = diag(nominal): the same
/// eigenvalues, entries of comparable size (the unscaled matrix spans some 30 orders of
/// magnitude, on which the Schur iteration loses the eigenvalues), eigenvectors in
/// nominal units.
fn scaled_jacobian(valve: &Valve, x: &[f64], u: &Inputs) -> DMatrix<f64> {
    let nominal = valve.nominal();
    let mut jac = jacobian(valve, x, u);
    let n = x.len();
    for j in 0..n {
        for i in 0..n {
            jac[(i, j)] *= nominal[j] / nominal[i];
        }
    }
    jac
}

/// Largest h with |R(hλ)| <= 1 on (0, h] along the ray of λ (None: no limit or Re λ >= 0).
fn ray_limit(method: Method, lambda: Complex<f64>) -> Option<f64> {
    let r = lambda.norm();
    if r < 1e-9 || lambda.re >= 0.0 {
        return None;
    }
    let dir = lambda / r;
    let bad = |s: f64| method.amplification(dir * s) > 1.0 + 1e-12;
    // |z| up to 3 covers both stability regions (Euler: 2, RK4: < 2.9).
    let mut s = 0.0;
    let ds = 1e-4;
    while s < 3.0 && !bad(s + ds) {
        s += ds;
    }
    if s >= 3.0 {
        return None;
    }
    let (mut a, mut b) = (s, s + ds);
    for _ in 0..50 {
        let m = 0.5 * (a + b);
        if bad(m) {
            b = m;
        } else {
            a = m;
        }
    }
    Some(a / r)
}

/// The predicted stability limit of an integrator and the eigenvalue that sets it.
pub struct Limit {
    pub h: f64,
    pub lambda: Complex<f64>,
    pub t: f64,
    /// State with the largest nominal-scaled share of the eigenvector, and that share.
    pub state: String,
    pub share: f64,
}

/// Eigenvector of `jac` for `lambda` by inverse iteration; the state with the largest
/// |v_i| / nominal_i and its share of the sum of those.
fn dominant_state(valve: &Valve, jac: &DMatrix<f64>, lambda: Complex<f64>) -> (String, f64) {
    let n = jac.nrows();
    let mu = lambda * (1.0 + 1e-9) + Complex::new(0.0, 1e-9 * lambda.norm());
    let a = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(jac[(i, j)], 0.0) - if i == j { mu } else { Complex::new(0.0, 0.0) }
    });
    let lu = a.lu();
    let mut v = DVector::from_element(n, Complex::new(1.0, 0.0));
    for _ in 0..3 {
        if let Some(w) = lu.solve(&v) {
            let norm = w.norm();
            v = w / Complex::new(norm, 0.0);
        }
    }
    let w: Vec<f64> = (0..n).map(|i| v[i].norm()).collect();
    let sum: f64 = w.iter().sum();
    let (imax, wmax) = w.iter().enumerate().fold((0, 0.0), |a, (i, &x)| if x > a.1 { (i, x) } else { a });
    (valve.layout.name(imax), wmax / sum)
}

/// Smallest stable step over the states sampled along a reference trajectory.
pub fn predicted_limit(valve: &Valve, method: Method, samples: &[Sample]) -> Limit {
    let mut best = Limit { h: f64::INFINITY, lambda: Complex::new(0.0, 0.0), t: 0.0, state: String::new(), share: 0.0 };
    let mut best_jac = None;
    for Sample { t, x, u } in samples {
        let jac = scaled_jacobian(valve, x, u);
        let eig = jac.complex_eigenvalues();
        for &l in eig.iter() {
            if let Some(h) = ray_limit(method, l) {
                if h < best.h {
                    best = Limit { h, lambda: l, t: *t, state: String::new(), share: 0.0 };
                    best_jac = Some(jac.clone());
                }
            }
        }
    }
    if let Some(jac) = best_jac {
        let (s, w) = dominant_state(valve, &jac, best.lambda);
        best.state = s;
        best.share = w;
    }
    best
}

/// For `--spectrum`: at each sample, the eigenvalues that limit the steps most (stderr).
pub fn dump_spectrum(valve: &Valve, samples: &[Sample]) {
    for Sample { t, x, u } in samples {
        let jac = scaled_jacobian(valve, x, u);
        let mut eig: Vec<Complex<f64>> = jac.complex_eigenvalues().iter().copied().filter(|l| l.im >= 0.0).collect();
        eig.sort_by(|a, b| a.norm().partial_cmp(&b.norm()).unwrap().reverse());
        eprintln!("t = {t} s:");
        for l in eig {
            let (st, w) = dominant_state(valve, &jac, l);
            let fmt = |h: Option<f64>| h.map_or("-".to_string(), |h| format!("{h:.2e}"));
            eprintln!(
                "  {:10.3e} {:+10.3e}i  |λ| {:9.2e}  zeta {:8.1e}  Euler {:>9}  RK4 {:>9}  {st} ({:.0} %)",
                l.re,
                l.im,
                l.norm(),
                -l.re / l.norm(),
                fmt(ray_limit(Method::Euler, l)),
                fmt(ray_limit(Method::Rk4, l)),
                w * 100.0
            );
        }
    }
}

/// Eigenvalues with Re λ >= 0 (beyond round-off) at the samples: (count, largest Re).
pub fn unstable_modes(valve: &Valve, samples: &[Sample]) -> (usize, f64) {
    let mut count = 0;
    let mut max_re = f64::NEG_INFINITY;
    for Sample { x, u, .. } in samples {
        for l in scaled_jacobian(valve, x, u).complex_eigenvalues().iter() {
            max_re = max_re.max(l.re);
            if l.re > 1e-6 * l.norm().max(1.0) {
                count += 1;
            }
        }
    }
    (count, max_re)
}

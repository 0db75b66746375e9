//! The iteration matrices against their definition: `fr I - J` and `fc I - J` times the
//! solution is the right-hand side, on the structure, densely and in the fallback.

use super::*;

/// The shifts of a step (any real and complex pair with an imaginary part will do).
const FR: f64 = 2.0;
const FC: Complex<f64> = Complex::new(1.5, -3.0);

/// A 5 x 5 column-major Jacobian on a chain with one cycle (fill), and its pattern.
fn chain() -> (Vec<f64>, Vec<(usize, usize)>) {
    let n = 5;
    let mut pattern: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
    pattern.extend((1..n).flat_map(|i| [(i - 1, i), (i, i - 1)]));
    pattern.push((0, n - 1));
    let mut jac = vec![0.0; n * n];
    for (k, &(i, j)) in pattern.iter().enumerate() {
        jac[i + j * n] = if i == j { -3.0 - 0.5 * k as f64 } else { 0.3 + 0.1 * k as f64 };
    }
    (jac, pattern)
}

/// `max |(shift I - J) x - b|` for the column-major `jac` (real systems as complex ones).
fn residual(jac: &[f64], shift: Complex<f64>, x: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let n = x.len();
    (0..n)
        .map(|i| {
            let mut r = shift * x[i] - b[i];
            for j in 0..n {
                r -= x[j] * jac[i + j * n];
            }
            r.norm()
        })
        .fold(0.0, f64::max)
}

fn real_residual(jac: &[f64], shift: f64, x: &[f64], b: &[f64]) -> f64 {
    let c = |v: &[f64]| v.iter().map(|&r| Complex::new(r, 0.0)).collect::<Vec<_>>();
    residual(jac, Complex::new(shift, 0.0), &c(x), &c(b))
}

fn right_hand_sides(n: usize) -> (Vec<f64>, Vec<Complex<f64>>) {
    let real: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
    let cplx = (0..n).map(|i| Complex::new(0.5 - i as f64, 0.25 * i as f64)).collect();
    (real, cplx)
}

/// Solves with each factor alone and with both in one pass; all must be the solution.
fn assert_solves(m: &IterationMatrices, jac: &[f64]) {
    let n = m.n;
    let (b, c) = right_hand_sides(n);
    let (mut x, mut y) = (b.clone(), c.clone());
    m.solve_real(&mut x);
    m.solve_complex(&mut y);
    let r = real_residual(jac, FR, &x, &b);
    assert!(r < 1e-13, "real residual {r}");
    assert!(residual(jac, FC, &y, &c) < 1e-13, "complex residual {}", residual(jac, FC, &y, &c));
    let (mut x2, mut y2) = (b.clone(), c.clone());
    m.solve_both(&mut x2, &mut y2);
    assert_eq!((x, y), (x2, y2), "the paired solve is both solves");
}

#[test]
fn factors_on_the_structure_and_dense_ones_solve_the_iteration_systems() {
    let (jac, pattern) = chain();
    let w = [1.0; 5];
    let mut sparse = IterationMatrices::new(5, Some(&pattern)).unwrap();
    assert_eq!(sparse.factor(&jac, FR, FC, &w), Ok(Factored { dense_fallbacks: 0 }));
    assert!(!sparse.real_dense && !sparse.cplx_dense);
    assert_solves(&sparse, &jac);
    let mut dense = IterationMatrices::new(5, None).unwrap();
    assert_eq!(dense.factor(&jac, FR, FC, &w), Ok(Factored { dense_fallbacks: 0 }));
    assert!(dense.real_dense && dense.cplx_dense);
    assert_solves(&dense, &jac);
    // Singular: FR on the whole diagonal and nothing else.
    let singular: Vec<f64> = (0..25).map(|k| if k % 6 == 0 { FR } else { 0.0 }).collect();
    assert!(dense.factor(&singular, FR, FC, &w).is_err());
}

#[test]
fn a_factor_the_structure_cannot_take_falls_back_to_dense_lu_alone() {
    let pattern = [(0, 0), (0, 1), (1, 0), (1, 1)];
    let w = [1.0; 2];
    // J00 = FR: a zero real pivot on the diagonal; the complex one, FC - FR, is fine.
    let jac = [FR, 1.0, 1.0, 0.0];
    let mut m = IterationMatrices::new(2, Some(&pattern)).unwrap();
    assert_eq!(m.factor(&jac, FR, FC, &w), Ok(Factored { dense_fallbacks: 1 }));
    assert!(m.real_dense && !m.cplx_dense);
    assert_solves(&m, &jac);
    // Large couplings besides: the complex factor would grow by 1e18 as well.
    let jac = [FR, 1e9, 1e9, 0.0];
    assert_eq!(m.factor(&jac, FR, FC, &w), Ok(Factored { dense_fallbacks: 2 }));
    assert!(m.real_dense && m.cplx_dense);
    let (b, c) = right_hand_sides(2);
    let (mut x, mut y) = (b.clone(), c.clone());
    m.solve_both(&mut x, &mut y);
    assert!(real_residual(&jac, FR, &x, &b) < 1e-9 && residual(&jac, FC, &y, &c) < 1e-9);
    // And back on the structure when the Jacobian allows it.
    let jac = [-1.0, 1.0, 1.0, -1.0];
    assert_eq!(m.factor(&jac, FR, FC, &w), Ok(Factored { dense_fallbacks: 0 }));
    assert_solves(&m, &jac);
}

/// Encode, then decode into fresh storage of the same shape.
fn round_trip(m: &IterationMatrices, pattern: Option<&[(usize, usize)]>) -> IterationMatrices {
    let mut bytes = Vec::new();
    m.encode(&mut bytes);
    let mut copy = IterationMatrices::new(m.n, pattern).unwrap();
    copy.decode(&mut Reader::new(&bytes)).unwrap();
    copy
}

#[test]
fn the_factors_in_use_round_trip_and_decide_equality() {
    let (jac, pattern) = chain();
    let w = [1.0; 5];
    for structure in [Some(&pattern[..]), None] {
        let mut m = IterationMatrices::new(5, structure).unwrap();
        m.factor(&jac, FR, FC, &w).unwrap();
        let copy = round_trip(&m, structure);
        assert!(copy == m);
        assert_solves(&copy, &jac);
        // Another complex shift only: the real factors agree, the complex ones do not.
        let mut other = m.clone();
        other.factor(&jac, FR, Complex::new(1.5, -2.0), &w).unwrap();
        assert!(other != m);
        // Another real shift only.
        let mut other = m.clone();
        other.factor(&jac, 2.5, FC, &w).unwrap();
        assert!(other != m);
    }
    // Dense factors with the same entries but other pivots are other factors.
    let mut m = IterationMatrices::new(5, None).unwrap();
    m.factor(&jac, FR, FC, &w).unwrap();
    let mut other = m.clone();
    other.piv_real[0] = 1;
    assert!(other != m);
    let mut other = m.clone();
    other.piv_cplx[0] = 1;
    assert!(other != m);
    // Of the unused kind only the kind counts: scratch differences are equal.
    let mut other = m.clone();
    other.sp_real.push(1.0);
    assert!(other == m);
    // A sparse factor against a dense one of the same matrix: not equal.
    let mut sparse = IterationMatrices::new(5, Some(&pattern)).unwrap();
    sparse.factor(&jac, FR, FC, &w).unwrap();
    let mut fallback = sparse.clone();
    fallback.real_dense = true;
    assert!(fallback != sparse);
    let mut fallback = sparse.clone();
    fallback.cplx_dense = true;
    assert!(fallback != sparse);
    // Bytes of a sparse factor cannot enter storage without a structure.
    let mut bytes = Vec::new();
    sparse.encode(&mut bytes);
    let mut unstructured = IterationMatrices::new(5, None).unwrap();
    assert!(unstructured.decode(&mut Reader::new(&bytes)).is_err());
}

//! Tests of the sparse factorisation and the column groups.

use super::*;
use nalgebra::Complex;

/// Dense reference: y = A x for a matrix given by pattern values.
fn matvec(n: usize, a: &[(usize, usize, f64)], x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; n];
    for &(i, j, v) in a {
        y[i] += v * x[j];
    }
    y
}

/// A deterministic pseudo-random sequence in [-1, 1).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn tree_structures_eliminate_without_fill() {
    // A star (one hub, five leaves) and a chain: leaves first, no fill.
    let star: Vec<(usize, usize)> = (1..6).flat_map(|l| [(0, l), (l, 0)]).collect();
    assert_eq!(Symbolic::new(6, &star).unwrap().fill_in(), 0);
    let chain: Vec<(usize, usize)> = (1..20).map(|i| (i - 1, i)).collect();
    let s = Symbolic::new(20, &chain).unwrap();
    assert_eq!(s.fill_in(), 0);
    assert_eq!(s.slots(), 20 + 2 * 19);
    // A cycle needs fill: eliminating one node joins its two neighbours.
    let mut cycle = chain.clone();
    cycle.push((19, 0));
    assert!(Symbolic::new(20, &cycle).unwrap().fill_in() > 0);
}

#[test]
fn solves_random_diagonally_weighted_systems_like_dense_lu() {
    let mut seed = 7u64;
    for n in [1usize, 2, 5, 12, 30] {
        // Random unsymmetric pattern with a cycle or two (fill), values with a
        // strong diagonal so static pivoting is fine.
        let mut pattern = Vec::new();
        let mut a = Vec::new();
        for i in 0..n {
            a.push((i, i, 4.0 + lcg(&mut seed)));
            pattern.push((i, i));
            for _ in 0..2 {
                let j = ((lcg(&mut seed) + 1.0) * 0.5 * n as f64) as usize % n;
                if j != i && !pattern.contains(&(i, j)) {
                    pattern.push((i, j));
                    a.push((i, j, lcg(&mut seed)));
                }
            }
        }
        let s = Symbolic::new(n, &pattern).unwrap();
        let mut vals = vec![0.0; s.slots()];
        for &(i, j, v) in &a {
            vals[s.slot(i, j).unwrap()] = v;
        }
        let mut work = vec![0.0; 2 * n];
        s.factor(&mut vals, &vec![1.0; n], &mut work).unwrap();
        let x: Vec<f64> = (0..n).map(|_| lcg(&mut seed)).collect();
        let mut b = matvec(n, &a, &x);
        s.solve(&vals, &mut b);
        for (xi, bi) in x.iter().zip(&b) {
            assert!((xi - bi).abs() < 1e-12, "n = {n}: {xi} vs {bi}");
        }
        // The same matrix as complex numbers with an imaginary shift.
        let mut cv = vec![Complex::new(0.0, 0.0); s.slots()];
        for &(i, j, v) in &a {
            cv[s.slot(i, j).unwrap()] = Complex::new(v, if i == j { 2.0 } else { 0.0 });
        }
        s.factor(&mut cv, &vec![1.0; n], &mut work).unwrap();
        let xc: Vec<Complex<f64>> = x.iter().map(|&v| Complex::new(v, -v)).collect();
        let mut bc = vec![Complex::new(0.0, 0.0); n];
        for &(i, j, v) in &a {
            bc[i] += Complex::new(v, if i == j { 2.0 } else { 0.0 }) * xc[j];
        }
        let mut bc2 = bc.clone();
        s.solve(&cv, &mut bc);
        for (xi, bi) in xc.iter().zip(&bc) {
            assert!((xi - bi).norm() < 1e-12);
        }
        // Both at once, bit for bit as one at a time.
        let mut b2 = matvec(n, &a, &x);
        s.solve_pair(&vals, &mut b2, &cv, &mut bc2);
        assert_eq!(b2, b);
        assert_eq!(bc2, bc);
    }
}

#[test]
fn column_groups_share_no_row() {
    // Tridiagonal: three groups (columns j, j + 3, j + 6, ...).
    let n = 10;
    let pattern: Vec<(usize, usize)> =
        (0..n).flat_map(|i: usize| [(i, i), (i, i.saturating_sub(1)), (i, (i + 1).min(n - 1))]).collect();
    let g = ColumnGroups::new(n, &pattern);
    assert_eq!(g.len(), 3);
    let mut seen = vec![false; n];
    for k in 0..g.len() {
        let mut rows = vec![false; n];
        for j in g.group(k) {
            assert!(!seen[j]);
            seen[j] = true;
            for i in g.rows(j) {
                assert!(!rows[i], "row {i} twice in group {k}");
                rows[i] = true;
            }
        }
    }
    assert!(seen.iter().all(|&s| s));
}

#[test]
fn growing_factors_and_zero_pivots_are_refused() {
    let pattern = [(0, 0), (0, 1), (1, 0), (1, 1)];
    let s = Symbolic::new(2, &pattern).unwrap();
    let mut work = [0.0; 4];
    let factor = |a: [f64; 4], work: &mut [f64]| {
        let mut vals = vec![0.0; s.slots()];
        for (&(i, j), v) in pattern.iter().zip(a) {
            vals[s.slot(i, j).unwrap()] = v;
        }
        s.factor(&mut vals, &[1.0, 1.0], work)
    };
    // [[1e-9, 1], [1, 1]]: the multiplier 1e9 makes |L||U| 1e9 times |A| in row 2;
    // partial pivoting would swap the rows.
    assert!(factor([1e-9, 1.0, 1.0, 1.0], &mut work).is_err());
    // [[1e-3, 1], [1, 1]] grows by 1e3 only: accepted, and solves accurately.
    assert!(factor([1e-3, 1.0, 1.0, 1.0], &mut work).is_ok());
    // A zero on the diagonal.
    assert!(factor([0.0, 1.0, 1.0, 1.0], &mut work).is_err());
    // A nearly singular matrix is not the factorisation's fault: no growth, accepted.
    assert!(factor([1.0, 1.0, 1.0, 1.0 + 1e-9], &mut work).is_ok());
    // Wrong lengths, bad indices.
    assert!(s.factor(&mut [0.0; 3], &[1.0, 1.0], &mut work).is_err());
    assert!(s.factor(&mut [0.0; 4], &[1.0, 1.0], &mut [0.0; 3]).is_err());
    assert!(Symbolic::new(2, &[(0, 2)]).is_err());
}

#[test]
fn factor_pair_is_both_factors_bit_for_bit_and_keeps_one_when_the_other_fails() {
    let mut seed = 11u64;
    let n = 12;
    let mut pattern: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
    for i in 0..n {
        for _ in 0..2 {
            let j = ((lcg(&mut seed) + 1.0) * 0.5 * n as f64) as usize % n;
            pattern.push((i, j));
        }
    }
    let s = Symbolic::new(n, &pattern).unwrap();
    assert!(s.fill_in() > 0);
    let w: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
    let real: Vec<f64> = (0..s.slots()).map(|k| if k < n { 5.0 + lcg(&mut seed) } else { lcg(&mut seed) }).collect();
    let cplx: Vec<Complex<f64>> = real.iter().map(|&v| Complex::new(v, 0.5 * lcg(&mut seed))).collect();
    let (mut r1, mut c1) = (real.clone(), cplx.clone());
    let mut work = vec![0.0; 4 * n];
    assert!(s.factor(&mut r1, &w, &mut work).is_ok());
    assert!(s.factor(&mut c1, &w, &mut work).is_ok());
    let (mut r2, mut c2) = (real.clone(), cplx.clone());
    let (a, b) = s.factor_pair(&mut r2, &mut c2, &w, &mut work);
    assert!(a.is_ok() && b.is_ok());
    assert_eq!(r1, r2);
    assert_eq!(c1, c2);
    // A zero pivot in the real matrix: the complex one is still factored exactly.
    let mut r3 = real.clone();
    r3[0] = 0.0;
    let mut c3 = cplx.clone();
    let (a, b) = s.factor_pair(&mut r3, &mut c3, &w, &mut work);
    let alone = s.factor(
        &mut real.clone().into_iter().enumerate().map(|(k, v)| if k == 0 { 0.0 } else { v }).collect::<Vec<_>>(),
        &w,
        &mut work,
    );
    assert_eq!(a, alone);
    assert!(a.is_err() && b.is_ok());
    assert_eq!(c3, c1);
    // Short scratch: refused.
    assert!(s.factor_pair(&mut r2, &mut c2, &w, &mut work[..4 * n - 1]).0.is_err());
}

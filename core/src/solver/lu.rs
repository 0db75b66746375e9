//! In-place dense LU factorisation with partial pivoting, one code path for real and
//! complex matrices ([`Scalar`]: `f64` and `Complex<f64>`, as nalgebra's `LU`).
//!
//! Matrices are square, stored column-major in a flat slice (`a[i + j * n]` is
//! row `i`, column `j`), the same layout as [`OdeSystem::jacobian`](super::OdeSystem::jacobian)
//! and nalgebra's `DMatrix`. The factorisation overwrites the matrix with the unit
//! lower triangle `L` (below the diagonal) and `U` (on and above it) of `P A = L U`;
//! `piv[k]` is the row swapped with row `k` at elimination step `k` (LAPACK `getrf`
//! convention, zero-based). Neither routine allocates, so both are usable inside
//! the integrator's step loop.
//!
//! The algorithm is the unblocked right-looking variant (LAPACK `getf2`): it is
//! the right choice for the small dense matrices (tens of unknowns) of a lumped
//! model, where blocking buys nothing. Pivots are chosen by [`Scalar::modulus`]
//! (`|re| + |im|` for complex entries).

// Index loops mirror the textbook (and LAPACK) formulation.
#![allow(clippy::needless_range_loop)]

pub use super::scalar::Scalar;

/// The matrix is singular to working precision: at elimination step `column`
/// every candidate pivot was zero or not finite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Singular {
    /// Zero-based column where elimination broke down.
    pub column: usize,
}

/// Check the shapes shared by both routines; `false` means "do nothing".
fn shapes_ok(len: usize, n: usize, piv: usize) -> bool {
    n.checked_mul(n) == Some(len) && piv == n
}

/// Factor the `n x n` column-major matrix `a` in place as `P A = L U`.
///
/// Returns [`Singular`] if a pivot is exactly zero, or it or its inverse is not finite
/// (the content of `a` is then unspecified), or if the slice lengths do not match `n`.
pub fn factor<T: Scalar>(a: &mut [T], n: usize, piv: &mut [usize]) -> Result<(), Singular> {
    if !shapes_ok(a.len(), n, piv.len()) {
        return Err(Singular { column: 0 });
    }
    for k in 0..n {
        // Pivot search in column k, rows k..n.
        let col_k = k * n;
        let mut p = k;
        let mut pmax = a[col_k + k].modulus();
        for i in (k + 1)..n {
            let v = a[col_k + i].modulus();
            if v > pmax {
                pmax = v;
                p = i;
            }
        }
        piv[k] = p;
        let pivot = a[col_k + p];
        if pivot == T::ZERO || !pivot.is_finite() {
            return Err(Singular { column: k });
        }
        if p != k {
            for j in 0..n {
                a.swap(j * n + k, j * n + p);
            }
        }
        let inv = pivot.inv();
        if !inv.is_finite() {
            return Err(Singular { column: k });
        }
        for i in (k + 1)..n {
            a[col_k + i] *= inv;
        }
        // Rank-one update of the trailing block, column by column.
        for j in (k + 1)..n {
            let col_j = j * n;
            let akj = a[col_j + k];
            if akj != T::ZERO {
                for i in (k + 1)..n {
                    let l = a[col_k + i];
                    a[col_j + i] -= l * akj;
                }
            }
        }
    }
    Ok(())
}

/// Solve `A x = b` in place (`b` becomes `x`) with the factors from [`factor`].
///
/// Does nothing if the slice lengths do not match `n`.
pub fn solve<T: Scalar>(lu: &[T], n: usize, piv: &[usize], b: &mut [T]) {
    if !shapes_ok(lu.len(), n, piv.len()) || b.len() != n {
        return;
    }
    for k in 0..n {
        let p = piv[k];
        if p != k && p < n {
            b.swap(k, p);
        }
    }
    // Forward substitution with the unit lower triangle, column-oriented.
    for k in 0..n {
        let bk = b[k];
        if bk != T::ZERO {
            let col_k = k * n;
            for i in (k + 1)..n {
                let l = lu[col_k + i];
                b[i] -= l * bk;
            }
        }
    }
    // Back substitution with the upper triangle, column-oriented.
    for k in (0..n).rev() {
        let col_k = k * n;
        b[k] /= lu[col_k + k];
        let bk = b[k];
        if bk != T::ZERO {
            for i in 0..k {
                let u = lu[col_k + i];
                b[i] -= u * bk;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    /// Deterministic pseudo-random numbers in [-1, 1) (no dependency needed).
    fn lcg(state: &mut u64) -> f64 {
        *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    #[test]
    fn real_solve_matches_product() {
        let mut s = 7u64;
        for &n in &[1usize, 2, 3, 7, 30] {
            let a: Vec<f64> = (0..n * n).map(|_| lcg(&mut s)).collect();
            let x: Vec<f64> = (0..n).map(|_| lcg(&mut s)).collect();
            let mut b = vec![0.0; n];
            for j in 0..n {
                for i in 0..n {
                    b[i] += a[i + j * n] * x[j];
                }
            }
            let mut lu = a.clone();
            let mut piv = vec![0; n];
            factor(&mut lu, n, &mut piv).unwrap();
            solve(&lu, n, &piv, &mut b);
            for i in 0..n {
                assert!((b[i] - x[i]).abs() < 1e-9, "n={n} i={i}: {} vs {}", b[i], x[i]);
            }
        }
    }

    #[test]
    fn real_pivoting_needed() {
        // Zero leading entry: fails without row exchanges.
        let mut a = vec![0.0, 1.0, 1.0, 0.0]; // [[0, 1], [1, 0]] column-major
        let mut piv = vec![0; 2];
        factor(&mut a, 2, &mut piv).unwrap();
        let mut b = vec![2.0, 3.0];
        solve(&a, 2, &piv, &mut b);
        assert_eq!(b, vec![3.0, 2.0]);
    }

    #[test]
    fn singular_and_bad_shapes_are_errors() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        let mut piv = vec![0; 2];
        assert_eq!(factor(&mut a, 2, &mut piv), Err(Singular { column: 1 }));
        let mut a = vec![f64::NAN; 4];
        assert!(factor(&mut a, 2, &mut piv).is_err());
        let mut a = vec![1.0; 3];
        assert!(factor(&mut a, 2, &mut piv).is_err());
        let mut c = vec![Complex::new(0.0, 0.0); 4];
        assert!(factor(&mut c, 2, &mut piv).is_err());
        // Mismatched solve is a no-op, not a panic.
        let mut b = vec![1.0; 5];
        solve(&[1.0], 1, &[0], &mut b);
        assert_eq!(b, vec![1.0; 5]);
    }

    #[test]
    fn complex_solve_matches_product() {
        let mut s = 11u64;
        for &n in &[1usize, 2, 5, 30] {
            let a: Vec<Complex<f64>> = (0..n * n).map(|_| Complex::new(lcg(&mut s), lcg(&mut s))).collect();
            let x: Vec<Complex<f64>> = (0..n).map(|_| Complex::new(lcg(&mut s), lcg(&mut s))).collect();
            let mut b = vec![Complex::new(0.0, 0.0); n];
            for j in 0..n {
                for i in 0..n {
                    b[i] += a[i + j * n] * x[j];
                }
            }
            let mut lu = a.clone();
            let mut piv = vec![0; n];
            factor(&mut lu, n, &mut piv).unwrap();
            solve(&lu, n, &piv, &mut b);
            for i in 0..n {
                assert!((b[i] - x[i]).norm() < 1e-9);
            }
        }
    }

    /// Partial pivoting as LAPACK's getf2 does it: each pivot the first entry of largest
    /// modulus in its column, so every multiplier of L is at most 1 and `piv[k] >= k`.
    #[test]
    fn pivots_are_the_first_largest_entries_and_bound_the_multipliers() {
        let mut s = 5u64;
        for n in [3usize, 8, 20] {
            let mut lu: Vec<f64> = (0..n * n).map(|_| lcg(&mut s)).collect();
            let mut piv = vec![0; n];
            factor(&mut lu, n, &mut piv).unwrap();
            for k in 0..n {
                assert!(piv[k] >= k && piv[k] < n, "n={n}: piv[{k}] = {}", piv[k]);
                for i in (k + 1)..n {
                    assert!(lu[k * n + i].abs() <= 1.0, "n={n}: |L[{i},{k}]| = {}", lu[k * n + i].abs());
                }
            }
        }
        // A tie in the first column: the first of the largest rows, as idamax chooses.
        let mut a = vec![1.0, -1.0, 2.0, 3.0];
        let mut piv = vec![9; 2];
        factor(&mut a, 2, &mut piv).unwrap();
        assert_eq!(piv, [0, 1]);
        // The largest entry below the diagonal.
        let mut a = vec![1.0, 3.0, -4.0, 2.0, 1.0, 0.5, 0.0, 1.0, 1.0];
        let mut piv = vec![9; 3];
        factor(&mut a, 3, &mut piv).unwrap();
        assert_eq!(piv[0], 2);
    }

    /// Pivots that no factorisation wrote (out of range, or b of another length) leave
    /// b alone instead of indexing out of bounds.
    #[test]
    fn a_solve_with_foreign_pivots_or_lengths_does_not_panic() {
        let lu = [2.0, 0.5, 1.0, 3.0];
        for bad in [2usize, 3, usize::MAX] {
            let mut b = vec![1.0, 1.0];
            solve(&lu, 2, &[bad, 1], &mut b);
            assert!(b.iter().all(|v| v.is_finite()), "piv {bad}: {b:?}");
        }
        let mut b = vec![1.0, 1.0, 1.0];
        solve(&lu, 2, &[0, 1], &mut b);
        assert_eq!(b, [1.0, 1.0, 1.0]);
        let mut b = vec![1.0];
        solve(&lu, 2, &[0, 1], &mut b);
        assert_eq!(b, [1.0]);
    }
}

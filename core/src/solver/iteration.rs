//! The iteration matrices of a Radau IIA step and their factors.
//!
//! One step size needs `GAMMA/h I - J` (real) and `(ALPHA - i BETA)/h I - J`
//! (complex). When the system declares the structure of its Jacobian they
//! are factored on it ([`super::sparse`]); a factorisation whose diagonal
//! pivots are unsuitable, and every factorisation of a system without a
//! declared structure, uses dense LU with partial pivoting ([`super::lu`]).
//! Which of the two holds each factor is recorded, so the solves and the
//! serialized memory follow it.

use nalgebra::Complex;

use super::lu;
use super::sparse::Symbolic;
use crate::codec::{Put, Reader};

/// Factors of the real and the complex iteration matrix.
#[derive(Clone, Debug)]
pub(crate) struct IterationMatrices {
    n: usize,
    sparse: Option<Symbolic>,
    sp_real: Vec<f64>,
    sp_cplx: Vec<Complex<f64>>,
    dense_real: Vec<f64>,
    piv_real: Vec<usize>,
    dense_cplx: Vec<Complex<f64>>,
    piv_cplx: Vec<usize>,
    /// The real (complex) factor is the dense one.
    real_dense: bool,
    cplx_dense: bool,
    /// Scratch of the sparse growth tests (both factors).
    work: Vec<f64>,
}

/// Outcome of [`IterationMatrices::factor`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Factored {
    /// Factors that needed dense LU although a structure is known (0, 1 or 2).
    pub dense_fallbacks: u32,
}

impl IterationMatrices {
    /// Storage for `n` unknowns; with `pattern` (the Jacobian's structure) the
    /// factorisations are sparse.
    pub fn new(n: usize, pattern: Option<&[(usize, usize)]>) -> Result<Self, &'static str> {
        let sparse = pattern.map(|p| Symbolic::new(n, p)).transpose()?;
        let slots = sparse.as_ref().map_or(0, Symbolic::slots);
        // Until the first factorisation the factors are the (empty) sparse ones, which
        // keeps a serialized fresh integrator small.
        let dense = sparse.is_none();
        Ok(IterationMatrices {
            n,
            sparse,
            sp_real: vec![0.0; slots],
            sp_cplx: vec![Complex::new(0.0, 0.0); slots],
            dense_real: vec![0.0; n * n],
            piv_real: vec![0; n],
            dense_cplx: vec![Complex::new(0.0, 0.0); n * n],
            piv_cplx: vec![0; n],
            real_dense: dense,
            cplx_dense: dense,
            work: vec![0.0; 4 * n],
        })
    }

    /// Form and factor `fr I - J` and `fc I - J` from the column-major
    /// Jacobian `jac`; `weights` are the unknowns' typical magnitudes, for the
    /// sparse factorisation's growth test. `Err` if either is singular (also
    /// densely).
    pub fn factor(&mut self, jac: &[f64], fr: f64, fc: Complex<f64>, weights: &[f64]) -> Result<Factored, ()> {
        let n = self.n;
        let mut fallbacks = 0;
        self.real_dense = true;
        self.cplx_dense = true;
        if let Some(s) = &self.sparse {
            for (i, j, slot) in s.entries() {
                let v = -jac[i + j * n];
                self.sp_real[slot] = v;
                self.sp_cplx[slot] = Complex::new(v, 0.0);
            }
            for i in 0..n {
                self.sp_real[s.diag_slot(i)] += fr;
                self.sp_cplx[s.diag_slot(i)] += fc;
            }
            let (real, cplx) = s.factor_pair(&mut self.sp_real, &mut self.sp_cplx, weights, &mut self.work);
            self.real_dense = real.is_err();
            self.cplx_dense = cplx.is_err();
            fallbacks = u32::from(self.real_dense) + u32::from(self.cplx_dense);
        }
        if self.real_dense {
            for (r, j) in self.dense_real.iter_mut().zip(jac) {
                *r = -j;
            }
            for i in 0..n {
                self.dense_real[i * n + i] += fr;
            }
            lu::factor(&mut self.dense_real, n, &mut self.piv_real).map_err(|_| ())?;
        }
        if self.cplx_dense {
            for (c, j) in self.dense_cplx.iter_mut().zip(jac) {
                *c = Complex::new(-j, 0.0);
            }
            for i in 0..n {
                self.dense_cplx[i * n + i] += fc;
            }
            lu::factor(&mut self.dense_cplx, n, &mut self.piv_cplx).map_err(|_| ())?;
        }
        Ok(Factored { dense_fallbacks: fallbacks })
    }

    /// Solve with the real factor, in place.
    pub fn solve_real(&self, b: &mut [f64]) {
        match &self.sparse {
            Some(s) if !self.real_dense => s.solve(&self.sp_real, b),
            _ => lu::solve(&self.dense_real, self.n, &self.piv_real, b),
        }
    }

    /// Solve with the complex factor, in place.
    pub fn solve_complex(&self, b: &mut [Complex<f64>]) {
        match &self.sparse {
            Some(s) if !self.cplx_dense => s.solve(&self.sp_cplx, b),
            _ => lu::solve(&self.dense_cplx, self.n, &self.piv_cplx, b),
        }
    }

    /// Solve with both factors, in place (one pass when both are sparse).
    pub fn solve_both(&self, real: &mut [f64], cplx: &mut [Complex<f64>]) {
        match &self.sparse {
            Some(s) if !self.real_dense && !self.cplx_dense => s.solve_pair(&self.sp_real, real, &self.sp_cplx, cplx),
            _ => {
                self.solve_real(real);
                self.solve_complex(cplx);
            }
        }
    }

    /// Append the factors in use (not the scratch of the other kind).
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_bool(self.real_dense);
        if self.real_dense {
            out.put_f64s(&self.dense_real);
            out.put_indices(&self.piv_real);
        } else {
            out.put_f64s(&self.sp_real);
        }
        out.put_bool(self.cplx_dense);
        if self.cplx_dense {
            out.put_complexes(&self.dense_cplx);
            out.put_indices(&self.piv_cplx);
        } else {
            out.put_complexes(&self.sp_cplx);
        }
    }

    /// Read what [`encode`](Self::encode) wrote into storage made by [`new`](Self::new)
    /// for the same dimension and pattern.
    pub fn decode(&mut self, r: &mut Reader<'_>) -> Result<(), String> {
        let n = self.n;
        self.real_dense = r.bool()?;
        if !self.real_dense && self.sparse.is_none() {
            return Err("solver state: sparse factor for a system without structure".into());
        }
        if self.real_dense {
            self.dense_real = r.f64s(n * n, "real LU")?;
            self.piv_real = r.indices(n, n, "real pivots")?;
        } else {
            self.sp_real = r.f64s(self.sp_real.len(), "sparse real LU")?;
        }
        self.cplx_dense = r.bool()?;
        if !self.cplx_dense && self.sparse.is_none() {
            return Err("solver state: sparse factor for a system without structure".into());
        }
        if self.cplx_dense {
            self.dense_cplx = r.complexes(n * n, "complex LU")?;
            self.piv_cplx = r.indices(n, n, "complex pivots")?;
        } else {
            self.sp_cplx = r.complexes(self.sp_cplx.len(), "sparse complex LU")?;
        }
        Ok(())
    }
}

impl PartialEq for IterationMatrices {
    /// Equal if the factors in use are equal (the unused kind is scratch).
    fn eq(&self, o: &Self) -> bool {
        let real = self.real_dense == o.real_dense
            && if self.real_dense {
                self.dense_real == o.dense_real && self.piv_real == o.piv_real
            } else {
                self.sp_real == o.sp_real
            };
        let cplx = self.cplx_dense == o.cplx_dense
            && if self.cplx_dense {
                self.dense_cplx == o.dense_cplx && self.piv_cplx == o.piv_cplx
            } else {
                self.sp_cplx == o.sp_cplx
            };
        self.n == o.n && self.sparse == o.sparse && real && cplx
    }
}

#[cfg(test)]
mod tests;

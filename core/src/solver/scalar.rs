//! The matrix entry types of the factorisations, real and complex: the dense LU
//! ([`super::lu`]) and the sparse one ([`super::sparse`]) are each written once for both.

use std::ops::{DivAssign, Mul, MulAssign, Sub, SubAssign};

use nalgebra::Complex;

/// Matrix entry types of the factorisations (`f64` and `Complex<f64>`).
pub trait Scalar:
    Copy + PartialEq + Mul<Output = Self> + Sub<Output = Self> + MulAssign + SubAssign + DivAssign
{
    /// Additive identity.
    const ZERO: Self;
    /// Modulus used for the pivot test (`|re| + |im|` for complex numbers, LINPACK's
    /// `cabs1`: as good a pivot criterion as the true modulus and cheaper).
    fn modulus(self) -> f64;
    /// Every part finite.
    fn is_finite(self) -> bool;
    /// Multiplicative inverse with one division (`conj(z) * (1 / |z|^2)`), as the sparse
    /// factorisation stores its pivots.
    fn recip(self) -> Self;
    /// Multiplicative inverse with each part divided by `|z|^2` (nalgebra's
    /// `Complex::inv`), as the dense factorisation scales its multipliers. It rounds
    /// differently from [`recip`](Self::recip); each factorisation keeps its own.
    fn inv(self) -> Self;
}

impl Scalar for f64 {
    const ZERO: Self = 0.0;
    #[inline]
    fn modulus(self) -> f64 {
        self.abs()
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn recip(self) -> Self {
        1.0 / self
    }
    #[inline]
    fn inv(self) -> Self {
        1.0 / self
    }
}

impl Scalar for Complex<f64> {
    const ZERO: Self = Complex { re: 0.0, im: 0.0 };
    #[inline]
    fn modulus(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    #[inline]
    fn is_finite(self) -> bool {
        self.re.is_finite() && self.im.is_finite()
    }
    #[inline]
    fn recip(self) -> Self {
        let r = 1.0 / (self.re * self.re + self.im * self.im);
        Complex::new(self.re * r, -self.im * r)
    }
    #[inline]
    fn inv(self) -> Self {
        Complex::inv(&self)
    }
}

//! What the components' term-by-term tests share: a central difference and a relative
//! comparison of a partial derivative with the one the equation gives.

/// `(f(y + e) - f(y - e)) / 2e`.
pub fn slope(f: impl Fn(f64) -> f64, y: f64, e: f64) -> f64 {
    (f(y + e) - f(y - e)) / (2.0 * e)
}

/// `got` agrees with `want` to 1e-6 relative (a central difference of a smooth term).
pub fn close(got: f64, want: f64, what: &str) {
    assert!((got - want).abs() < 1e-6 * want.abs(), "{what}: {got} against {want}");
}

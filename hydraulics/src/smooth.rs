//! Smooth building blocks for the non-smooth parts of hydraulics.
//!
//! Edge switching, end stops and the relief-valve seat are regularised with
//! C¹ functions of compact support whose width is far below anything the model
//! resolves, so the
//! integrator's step size never collapses at a switching point and no event
//! handling is needed (validation/MODEL.md, "Regularisation", shows the effect
//! on results is below the tolerance).

/// Positive part `max(z, 0)` rounded within `|z| < eps` by the parabola
/// `(z + eps)²/(4·eps)`: continuous with its first derivative, and exact
/// outside `(-eps, eps)`, so it changes nothing unless a variable is within
/// `eps` of its switching point.
///
/// ```
/// use hydraulics::smooth::pos;
/// assert_eq!(pos(1.0, 1e-6), 1.0);
/// assert_eq!(pos(-1.0, 1e-6), 0.0);
/// assert_eq!(pos(0.0, 1e-6), 0.25e-6);
/// ```
#[inline]
pub fn pos(z: f64, eps: f64) -> f64 {
    if z >= eps {
        z
    } else if z <= -eps {
        0.0
    } else {
        (z + eps) * (z + eps) / (4.0 * eps)
    }
}

/// Derivative of [`pos`] with respect to `z`: a ramp from 0 to 1 over `(-eps, eps)`.
#[inline]
pub fn pos_dz(z: f64, eps: f64) -> f64 {
    if z >= eps {
        1.0
    } else if z <= -eps {
        0.0
    } else {
        (z + eps) / (2.0 * eps)
    }
}

/// `max(z, lower)` rounded as [`pos`].
#[inline]
pub fn at_least(z: f64, lower: f64, eps: f64) -> f64 {
    lower + pos(z - lower, eps)
}

/// Turbulent orifice flow with a laminar region near `dp = 0`.
///
/// `Q = cd_a · sqrt(2/ρ) · dp / (dp² + dp_tr²)^¼`: for `|dp| ≫ dp_tr` this is the
/// square-root law `cd_a·sqrt(2|dp|/ρ)·sign(dp)` (Eq 6, 7, 10); for `|dp| ≪ dp_tr`
/// the flow is linear in `dp` with the finite slope `cd_a·sqrt(2/ρ)/sqrt(dp_tr)`,
/// the laminar behaviour of a small opening. At `dp = dp_tr` the flow is
/// `2^-¼ ≈ 0.84` of the turbulent value.
///
/// ```
/// use hydraulics::smooth::orifice;
/// let q = orifice(1e-6, 1e7, 850.0, 1e4);
/// let turbulent = 1e-6 * (2.0 * 1e7 / 850.0_f64).sqrt();
/// assert!((q / turbulent - 1.0).abs() < 1e-5);
/// assert_eq!(orifice(1e-6, 0.0, 850.0, 1e4), 0.0);
/// ```
#[inline]
pub fn orifice(cd_a: f64, dp: f64, rho: f64, dp_tr: f64) -> f64 {
    cd_a * (2.0 / rho).sqrt() * dp / (dp * dp + dp_tr * dp_tr).sqrt().sqrt()
}

/// Contact force of an end stop at `limit` approached from below (`x > limit`
/// penetrates): a stiff spring with damping acting only while in contact.
/// `width` is the regularisation width of the contact onset.
#[inline]
pub fn upper_stop(x: f64, v: f64, limit: f64, stiffness: f64, damping: f64, width: f64) -> f64 {
    let d = x - limit;
    -(stiffness * pos(d, width) + damping * v * pos_dz(d, width))
}

/// Contact force of an end stop at `limit` approached from above (`x < limit` penetrates).
#[inline]
pub fn lower_stop(x: f64, v: f64, limit: f64, stiffness: f64, damping: f64, width: f64) -> f64 {
    -upper_stop(-x, -v, -limit, stiffness, damping, width)
}

/// Smooth saturation `z / (1 + (z/limit)⁸)^⅛`: linear for `|z| ≪ limit`, tends to
/// `±limit`; 0.1 % below linear at 55 % of the limit, 9 % at the limit.
///
/// ```
/// use hydraulics::smooth::saturate;
/// assert!((saturate(0.5, 1.0) / 0.5 - 1.0).abs() < 1e-3);
/// assert!((saturate(100.0, 1.0) - 1.0).abs() < 1e-12);
/// ```
#[inline]
pub fn saturate(z: f64, limit: f64) -> f64 {
    let r = z / limit;
    let r2 = r * r;
    let r4 = r2 * r2;
    // The eighth root as three square roots (several times cheaper than powf).
    z / (1.0 + r4 * r4).sqrt().sqrt().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_outside_the_width_and_continuous_with_its_slope_inside() {
        assert_eq!(pos(2e-3, 1e-3), 2e-3);
        assert_eq!(pos(-2e-3, 1e-3), 0.0);
        assert_eq!(at_least(0.5, 1.0, 1e-2), 1.0);
        assert_eq!(at_least(1.5, 1.0, 1e-2), 1.5);
        for z in [-1e-3, 1e-3] {
            assert!((pos(z + 1e-12, 1e-3) - pos(z - 1e-12, 1e-3)).abs() < 1e-11);
            assert!((pos_dz(z + 1e-12, 1e-3) - pos_dz(z - 1e-12, 1e-3)).abs() < 1e-8);
        }
        let h = 1e-9;
        let numeric = (pos(3e-4 + h, 1e-3) - pos(3e-4 - h, 1e-3)) / (2.0 * h);
        assert!((numeric - pos_dz(3e-4, 1e-3)).abs() < 1e-6);
    }
}

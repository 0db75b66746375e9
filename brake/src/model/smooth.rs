//! The regularisation of the brake's kinks, after the valve's `src/model/smooth.rs`: the
//! positive part rounded by a parabola within `|z| < eps`, C¹ and exact outside, so that the
//! integrator's step never collapses at a contact and no event handling is needed.

/// `max(z, 0)`, rounded within `|z| < eps` by `(z + eps)²/(4·eps)`.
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

/// The derivative of [`pos`]: a ramp from 0 to 1 over `(-eps, eps)`.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_outside_the_width_and_continuous_with_its_slope_inside() {
        assert_eq!(pos(2e-3, 1e-3), 2e-3);
        assert_eq!(pos(-2e-3, 1e-3), 0.0);
        assert_eq!(at_least(0.5, 1.0, 1e-2), 1.0);
        for z in [-1e-3, 1e-3] {
            assert!((pos(z + 1e-12, 1e-3) - pos(z - 1e-12, 1e-3)).abs() < 1e-11);
            assert!((pos_dz(z + 1e-12, 1e-3) - pos_dz(z - 1e-12, 1e-3)).abs() < 1e-8);
        }
        let h = 1e-9;
        let numeric = (pos(3e-4 + h, 1e-3) - pos(3e-4 - h, 1e-3)) / (2.0 * h);
        assert!((numeric - pos_dz(3e-4, 1e-3)).abs() < 1e-6);
    }
}

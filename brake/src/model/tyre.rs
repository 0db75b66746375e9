//! The tyre: longitudinal slip and Burckhardt's friction law (Burckhardt, *Fahrwerktechnik:
//! Radschlupf-Regelsysteme*, Vogel 1993; the sets of `cosim/Wheel.py`).
//!
//! ```text
//! s = (v − ω·R)/max(v, v_min),    μ(s) = sign(s)·(c1·(1 − exp(−c2·|s|)) − c3·|s|),    F = μ(s)·m·g
//! ```
//!
//! μ is odd in s and C¹ at 0 (slope c1·c2 − c3 on both sides). The denominator's kink at
//! `v = v_min` is rounded over 1 % of `v_min` (within it the slip differs from the hard
//! maximum's by at most 0.25 %). Below `v_min` the slip is the slip speed over `v_min`: the
//! tyre force of a locked wheel is then proportional to v and the aircraft's speed decays
//! exponentially to 0 without crossing it (at v = 0 with ω ≥ 0 the force is ≤ 0: it cannot
//! push the aircraft backwards).

use crate::interface::Runway;
use hydraulics::smooth::at_least;

/// Burckhardt's coefficients `(c1, c2, c3)` of a runway.
pub fn coefficients(runway: Runway) -> (f64, f64, f64) {
    match runway {
        Runway::Dry => (1.2801, 23.99, 0.52),
        Runway::Wet => (0.857, 33.822, 0.347),
        Runway::Snow => (0.1946, 94.129, 0.0646),
        Runway::Icy => (0.05, 306.39, 0.0),
    }
}

/// Relative width of the rounding of `max(v, v_min)`.
const ROUNDING: f64 = 0.01;

/// Longitudinal slip at ground speed `v` and wheel circumferential speed `v_wheel`.
#[inline]
pub fn slip(v: f64, v_wheel: f64, v_min: f64) -> f64 {
    (v - v_wheel) / at_least(v, v_min, ROUNDING * v_min)
}

/// The friction coefficient `μ(s)`.
#[inline]
pub fn mu(c: (f64, f64, f64), s: f64) -> f64 {
    let a = s.abs();
    (c.0 * (1.0 - (-c.1 * a).exp()) - c.2 * a).copysign(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_peaks_are_burckhardts() {
        // Peak at s* = ln(c1·c2/c3)/c2 (dμ/ds = 0), the values validation/COSIMULATION.md quotes.
        for (runway, peak, at) in [(Runway::Dry, 1.17, 0.17), (Runway::Wet, 0.80, 0.13), (Runway::Snow, 0.19, 0.06)] {
            let c = coefficients(runway);
            let s = (c.0 * c.1 / c.2).ln() / c.1;
            assert!((mu(c, s) - peak).abs() < 0.005 && (s - at).abs() < 0.005, "{runway:?}: {} at {s}", mu(c, s));
            assert_eq!(mu(c, -s), -mu(c, s));
        }
        assert!((mu(coefficients(Runway::Icy), 1.0) - 0.05).abs() < 1e-12);
    }

    #[test]
    fn slip_is_regularised_below_v_min() {
        assert_eq!(slip(10.0, 9.0, 1.0), 0.1);
        assert_eq!(slip(0.5, 0.0, 1.0), 0.5);
        assert!((slip(1.0, 0.0, 1.0) - 1.0 / 1.0025).abs() < 1e-12);
    }
}

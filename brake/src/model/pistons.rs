//! The brake pistons (port coupling): `n` pistons moving together, lumped into one of `n`
//! times the area, mass, friction and springs, as cosim/AircraftBrake.py:
//!
//! ```text
//! M·dv/dt = A·p − F0 − K·y − B·v − Fs·tanh(v/v_seal) − F_clamp(y, v) + F_stops(y, v),   dy/dt = v
//! ```
//!
//! `A = n·A₁, M = n·m₁, B = n·b₁, Fs = n·F_seal₁, F0 = n·F_return0₁, K = n·k_return₁`. The
//! wear adjusters hold the retracted position y = 0 at the running clearance (a stop the
//! return springs push the pistons onto below the retraction pressure F0/A); the stroke
//! limit y_max is the other stop. The stops are the valve's actuator's: a stiff spring
//! (1e9 N/m) critically damped (`2·√(k_s·M)`), their onset rounded over 0.1 µm.

use super::stack;
use crate::interface::Parameters;
use hydraulics::smooth::{pos, pos_dz};

/// Stop contact stiffness [N/m] and the width of its rounding [m].
pub const STOP_STIFFNESS: f64 = 1e9;
const STOP_WIDTH: f64 = 1e-7;

/// The pistons lumped, with what the stops need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pistons {
    /// Total area [m²], mass [kg], viscous friction [N·s/m], Coulomb friction [N].
    pub area: f64,
    pub mass: f64,
    pub viscous: f64,
    pub coulomb: f64,
    /// Velocity scale of the Coulomb friction [m/s].
    pub v_seal: f64,
    /// Total return-spring preload [N] and stiffness [N/m].
    pub preload: f64,
    pub stiffness: f64,
    /// Running clearance and stroke limit [m].
    pub clearance: f64,
    pub y_max: f64,
    /// The stops' damping [N·s/m].
    pub stop_damping: f64,
}

impl Pistons {
    pub fn new(p: &Parameters) -> Pistons {
        let q = &p.pistons;
        let n = f64::from(q.n);
        Pistons {
            area: n * q.A,
            mass: n * q.m,
            viscous: n * q.b,
            coulomb: n * q.F_seal,
            v_seal: q.v_seal,
            preload: n * q.F_return0,
            stiffness: n * q.k_return,
            clearance: q.clearance,
            y_max: q.y_max,
            stop_damping: 2.0 * (STOP_STIFFNESS * n * q.m).sqrt(),
        }
    }

    /// Contact force of the adjusters' stop at 0 and the stroke limit.
    #[inline]
    pub fn stops(&self, y: f64, v: f64) -> f64 {
        let (low, high) = (-y, y - self.y_max);
        STOP_STIFFNESS * (pos(low, STOP_WIDTH) - pos(high, STOP_WIDTH))
            - self.stop_damping * v * (pos_dz(low, STOP_WIDTH) + pos_dz(high, STOP_WIDTH))
    }

    /// The return springs' force against the stroke.
    #[inline]
    pub fn springs(&self, y: f64) -> f64 {
        self.preload + self.stiffness * y
    }

    /// Net force on the pistons in the stroke's direction at pressure `p`, with the clamp
    /// force `clamp` of the stack.
    #[inline]
    pub fn force(&self, p: f64, y: f64, v: f64, clamp: f64) -> f64 {
        self.area * p - self.springs(y) - self.viscous * v - self.coulomb * (v / self.v_seal).tanh() - clamp
            + self.stops(y, v)
    }

    /// The position at rest under the pressure `p` (`force = 0` at `v = 0`; the force falls
    /// strictly with y): bisection to the last bit over the whole stroke and its stops.
    pub fn static_position(&self, stack: &crate::interface::StackParameters, p: f64) -> f64 {
        let f = |y: f64| self.force(p, y, 0.0, stack::clamp(stack, self.clearance, y, 0.0).0);
        let (mut lo, mut hi) = (-1.0, self.y_max + 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if f(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_rest_on_the_stop_below_the_preload_against_the_springs_above() {
        let p = Parameters::default();
        let k = Pistons::new(&p);
        // Below the retraction pressure F0/A the springs hold the pistons on the stop.
        let y = k.static_position(&p.stack, 0.5 * k.preload / k.area);
        assert!(y < 0.0 && y > -1e-5, "{y}");
        // Between the preload and the stack: the spring law.
        let pr = (k.preload + 0.5 * k.stiffness * k.clearance) / k.area;
        let y = k.static_position(&p.stack, pr);
        assert!((y - 0.5 * k.clearance).abs() < 1e-12, "{y}");
        // Past the clearance: springs and stack, (A·p − F0 + k_s·c)/(K + k_s).
        let pr = 10e6;
        let y = k.static_position(&p.stack, pr);
        let hand = (k.area * pr - k.preload + p.stack.k * k.clearance) / (k.stiffness + p.stack.k);
        assert!((y - hand).abs() < 1e-12, "{y} against {hand}");
    }
}

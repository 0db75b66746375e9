//! The slip-based anti-skid law of `cosim/antiskid_law.py` (`AntiSkidLaw`), the same law
//! line for line: the same parameters and defaults, the same state (the pressure bias and
//! the end of the current release), the same operations in the same order, so that both give
//! the same current, bit for bit, on the same input sequence (tested against the Python law
//! in `tests/python/test_rollout.py` through `brake-rollout law`). Python's `min` and `max`
//! of two floats are [`py_min`] and [`py_max`] here (the first argument unless the second is
//! strictly smaller or larger), not `f64::min`/`f64::max`, which may differ on signed zeros.

use serde::Deserialize;

/// The law's parameters (`AntiSkidLaw.PARAMETERS`), with its defaults.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Gains {
    /// A: the pilot's full demand.
    pub i_max: f64,
    /// The slip held.
    pub s_target: f64,
    /// A slip above this releases.
    pub s_release: f64,
    /// A/s: the bias integrator's gain.
    pub k_i: f64,
    /// A: the proportional gain on the slip error.
    pub k_p: f64,
    /// m/s²: a wheel deceleration beyond this (with some slip) releases.
    pub a_release: f64,
    /// s: how long a release holds the current at zero.
    pub t_hold: f64,
    /// s: the pilot's ramp to full demand.
    pub t_pedal: f64,
    /// m/s: below this aircraft speed the anti-skid is off.
    pub v_off: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Gains {
            i_max: 0.04,
            s_target: 0.12,
            s_release: 0.2,
            k_i: 0.6,
            k_p: 0.1,
            a_release: 30.0,
            t_hold: 0.02,
            t_pedal: 0.3,
            v_off: 3.0,
        }
    }
}

/// Python's `max(a, b)` of two floats: `a` unless `b > a`.
pub fn py_max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// Python's `min(a, b)` of two floats: `a` unless `b < a`.
pub fn py_min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// The law with its state.
#[derive(Clone, Debug)]
pub struct AntiSkidLaw {
    pub gains: Gains,
    /// A: the pressure bias (integrator), `i_max` at the start.
    pub bias: f64,
    /// s: the end of the current release, −1 before the first.
    pub t_release_end: f64,
}

impl AntiSkidLaw {
    pub fn new(gains: Gains) -> Self {
        AntiSkidLaw { gains, bias: gains.i_max, t_release_end: -1.0 }
    }

    /// The pilot's brake application: full demand after a ramp over `t_pedal`.
    pub fn pedal(&self, t: f64) -> f64 {
        self.gains.i_max * py_min(1.0, t / self.gains.t_pedal)
    }

    /// The current for the step from t to t + h, from the wheel's slip, deceleration and the
    /// aircraft speed at t; advances the bias and the release timer (`AntiSkidLaw.__call__`).
    pub fn command(&mut self, t: f64, h: f64, slip: f64, a_wheel: f64, v: f64) -> f64 {
        let g = self.gains;
        let pedal = self.pedal(t);
        if v < g.v_off {
            return pedal;
        }
        let e = g.s_target - slip;
        self.bias = py_min(g.i_max, py_max(0.0, self.bias + g.k_i * e * h));
        if slip > g.s_release || (a_wheel < -g.a_release && slip > 0.5 * g.s_target) {
            if t >= self.t_release_end {
                self.bias *= 0.8;
            }
            self.t_release_end = t + g.t_hold;
        }
        if t < self.t_release_end {
            return 0.0;
        }
        py_min(pedal, py_max(0.0, self.bias + g.k_p * e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pedal_ramps_then_holds() {
        let law = AntiSkidLaw::new(Gains::default());
        assert_eq!(law.pedal(0.0), 0.0);
        assert_eq!(law.pedal(0.15), 0.04 * (0.15 / 0.3));
        assert_eq!(law.pedal(1.0), 0.04);
    }

    #[test]
    fn a_skid_releases_for_t_hold_and_lowers_the_bias_once() {
        let mut law = AntiSkidLaw::new(Gains::default());
        let h = 1e-3;
        // held slip at the target: full pedal once the ramp is over, the bias untouched
        assert_eq!(law.command(0.5, h, 0.12, 0.0, 50.0), 0.04);
        // the slip past s_release: released, the bias lowered by 0.8 once
        assert_eq!(law.command(0.501, h, 0.3, 0.0, 50.0), 0.0);
        let lowered = law.bias;
        assert!((lowered - 0.8 * (0.04 + 0.6 * (0.12 - 0.3) * h)).abs() < 1e-15, "{lowered}");
        // still skidding within the hold: no second lowering
        assert_eq!(law.command(0.502, h, 0.3, 0.0, 50.0), 0.0);
        assert!(law.bias > 0.79 * lowered && law.bias < lowered);
        // after t_hold the current comes back at bias + k_p e
        let i = law.command(0.53, h, 0.12, 0.0, 50.0);
        assert!(i > 0.0 && i < 0.04, "{i}");
        // below v_off the pilot's demand alone
        assert_eq!(law.command(0.531, h, 0.5, -100.0, 2.0), 0.04);
    }
}

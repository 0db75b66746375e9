//! The benchmark problems: the 40 mA step with communication steps of 1 ms, 0.1 ms or one of
//! 3 s, and the 40 mA ramp with 1 ms steps, the current extrapolated linearly within each.

use brake_pressure_servo_valve::interface::Inputs;

use crate::ramp;

/// A benchmark problem from the equilibrium at 0 mA (15 MPa supply, no load).
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Problem {
    /// 0 -> 40 mA at t = 0, to 3 s, in `n` equal communication steps.
    Step(usize),
    /// 0 -> 40 mA over 1.5 s, hold 1.5 s, back over 1.5 s; 1 ms communication steps with
    /// the current's slope set (linear extrapolation within each step).
    Ramp,
}

impl Problem {
    pub fn name(self) -> String {
        match self {
            Problem::Step(1) => "40 mA step, 1 call of 3 s".into(),
            Problem::Step(n) => format!("40 mA step, {n} × {} ms", 3000.0 / n as f64),
            Problem::Ramp => "40 mA ramp, 4500 × 1 ms, slope set".into(),
        }
    }
    pub fn t_end(self) -> f64 {
        match self {
            Problem::Step(_) => 3.0,
            Problem::Ramp => 4.5,
        }
    }
    pub fn comm_steps(self) -> usize {
        match self {
            Problem::Step(n) => n,
            Problem::Ramp => 4500,
        }
    }
    pub fn h_comm(self) -> f64 {
        self.t_end() / self.comm_steps() as f64
    }
    /// Communication steps within a window of `window` seconds from t = 0 (all of them for
    /// a single call).
    pub fn comm_steps_in(self, window: f64) -> usize {
        ((window / self.h_comm()).round() as usize).clamp(1, self.comm_steps())
    }
    /// Inputs at the start of communication step `k` and the current's slope within it.
    pub fn inputs(self, k: usize) -> (Inputs, f64) {
        match self {
            Problem::Step(_) => (Inputs { current: 0.04, ..Inputs::default() }, 0.0),
            Problem::Ramp => {
                let (i, s) = ramp(k as f64 * self.h_comm());
                (Inputs { current: i, ..Inputs::default() }, s)
            }
        }
    }
    /// The 1 ms point (index in ms) that the end of communication step `k` falls on, if any.
    pub fn ms_point(self, k: usize) -> Option<usize> {
        let per_ms = 1e-3 / self.h_comm();
        if per_ms >= 1.0 {
            let per = per_ms.round() as usize;
            (k + 1).is_multiple_of(per).then_some((k + 1) / per)
        } else {
            Some(((k + 1) as f64 * self.h_comm() * 1e3).round() as usize)
        }
    }
}

//! The housing and hose: the oil volume `V0 + A·y` (passages, cavities, hose, and the
//! pistons' swept volume) filled with the valve's oil (crate `hydraulics`), leakage to
//! the drain and the port (cosim/AircraftBrake.py):
//!
//! ```text
//! w = (V0 + A·y)·S(p) + A·y,    dw/dt = q − C_leak·p,    q = (c − p)/Zc
//! ```
//!
//! The state is the stored volume `w` (from p = 0, y = 0), not p: p follows from w and y by
//! inverting S ([`Oil::pressure`]), and the volume balance `V_in − V_leak = w − w(0)` is a
//! linear invariant that the integrator (Radau IIA, a collocation method) keeps to rounding.

use hydraulics::oil::{Oil, Properties};

use crate::interface::{OilParameters, Parameters};

impl From<&OilParameters> for Properties {
    fn from(p: &OilParameters) -> Properties {
        Properties {
            beta: p.beta,
            air_fraction: p.air_fraction,
            polytropic_index: p.polytropic_index,
            p_atm: p.p_atm,
            p_vapour: p.p_vapour,
        }
    }
}

/// The oil volume behind the port.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Housing {
    /// The oil law.
    pub oil: Oil,
    /// Volume at the stop [m³], pistons' area [m²], leakage conductance [m³/(s·Pa)],
    /// the port's impedance [Pa·s/m³].
    pub v0: f64,
    pub area: f64,
    pub leak: f64,
    pub zc: f64,
}

impl Housing {
    pub fn new(p: &Parameters, area: f64) -> Housing {
        Housing { oil: Oil::new(&p.oil), v0: p.housing.V0, area, leak: p.housing.C_leak, zc: p.brake_port.Zc }
    }

    /// The oil volume at stroke `y` (never below 1 % of V0, should a stop be overrun).
    #[inline]
    fn volume(&self, y: f64) -> f64 {
        (self.v0 + self.area * y).max(0.01 * self.v0)
    }

    /// The stored volume at pressure `p` and stroke `y`.
    #[inline]
    pub fn stored(&self, p: f64, y: f64) -> f64 {
        self.volume(y) * self.oil.stored(p) + self.area * y
    }

    /// The pressure at which the oil holds the stored volume `w` with the pistons at `y`.
    #[inline]
    pub fn pressure(&self, w: f64, y: f64) -> f64 {
        self.oil.pressure((w - self.area * y) / self.volume(y))
    }

    /// The flow into the brake through the port facing the wave `c` at the pressure `p`.
    #[inline]
    pub fn port_flow(&self, c: f64, p: f64) -> f64 {
        (c - p) / self.zc
    }

    /// The pressure at which a held wave `c` balances the leakage: `q = C_leak·p`.
    pub fn rest_pressure(&self, c: f64) -> f64 {
        c / (1.0 + self.zc * self.leak)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pressure_and_stored_volume_are_inverse() {
        let p = Parameters::default();
        let h = Housing::new(&p, 7.0 * p.pistons.A);
        for (pr, y) in [(0.0, 0.0), (1e7, 1.1e-3), (-9e4, -1e-6), (2e6, 5e-4)] {
            let back = h.pressure(h.stored(pr, y), y);
            assert!((back - pr).abs() < 1e-9 * pr.abs().max(1e3), "{pr} {y}: {back}");
        }
        let c = 1e7;
        let pr = h.rest_pressure(c);
        assert!((h.port_flow(c, pr) - h.leak * pr).abs() < 1e-12 * h.leak * pr);
    }
}

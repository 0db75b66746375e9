//! The wheel and the aircraft's share per braked wheel (cosim/Wheel.py):
//!
//! ```text
//! m·dv/dt = −F_tyre − F_drag,    J·dω/dt = F_tyre·R − T_brake,    dx/dt = v
//! F_tyre = μ(s)·m·g,    F_drag = ½·ρ·CdA·v·|v|
//! dE_brake/dt = T_brake·ω,   dE_tyre/dt = F_tyre·(v − ω·R),   dE_drag/dt = F_drag·v
//! ```
//!
//! so that `d/dt(½·m·v² + ½·J·ω²) = −(dE_brake + dE_tyre + dE_drag)/dt` exactly: the energy
//! lost equals the energies dissipated to the integrator's accuracy.

use super::stack;
use super::tyre;
use crate::interface::Parameters;

/// The rates of the wheel's states and what the outputs show of them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelRates {
    pub dv: f64,
    pub domega: f64,
    pub slip: f64,
    pub f_tyre: f64,
    pub f_drag: f64,
    pub t_brake: f64,
    /// Power into the heat sink, tyre slip and drag [W].
    pub p_brake: f64,
    pub p_tyre: f64,
    pub p_drag: f64,
}

/// The wheel's rates at ground speed `v`, wheel speed `omega` and clamp force `clamp`.
#[inline]
pub fn rates(p: &Parameters, c: (f64, f64, f64), v: f64, omega: f64, clamp: f64) -> WheelRates {
    let (a, w) = (&p.aircraft, &p.wheel);
    let v_wheel = omega * w.R;
    let slip = tyre::slip(v, v_wheel, p.tyre.v_min);
    let f_tyre = tyre::mu(c, slip) * a.m * a.g;
    let f_drag = 0.5 * a.rho * a.CdA * v * v.abs();
    let t_brake = stack::torque(&p.stack, clamp, omega, w.omega_eps);
    WheelRates {
        dv: -(f_tyre + f_drag) / a.m,
        domega: (f_tyre * w.R - t_brake) / w.J,
        slip,
        f_tyre,
        f_drag,
        t_brake,
        p_brake: t_brake * omega,
        p_tyre: f_tyre * (v - v_wheel),
        p_drag: f_drag * v,
    }
}

/// Kinetic energy of the aircraft's share and the wheel.
#[inline]
pub fn kinetic_energy(p: &Parameters, v: f64, omega: f64) -> f64 {
    0.5 * p.aircraft.m * v * v + 0.5 * p.wheel.J * omega * omega
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Runway;

    #[test]
    fn the_power_balance_closes_and_a_locked_wheel_decelerates_at_mu_g() {
        let p = Parameters::default();
        let c = tyre::coefficients(Runway::Wet);
        let (v, omega, clamp) = (50.0, 60.0, 8e4);
        let r = rates(&p, c, v, omega, clamp);
        let de_kin = p.aircraft.m * v * r.dv + p.wheel.J * omega * r.domega;
        assert!((de_kin + r.p_brake + r.p_tyre + r.p_drag).abs() < 1e-9 * r.p_brake, "{de_kin} {r:?}");
        let locked = rates(
            &Parameters { aircraft: crate::interface::AircraftParameters { CdA: 0.0, ..p.aircraft }, ..p.clone() },
            c,
            v,
            0.0,
            clamp,
        );
        let mu1 = c.0 * (1.0 - (-c.1).exp()) - c.2;
        assert!((locked.dv + mu1 * p.aircraft.g).abs() < 1e-12, "{}", locked.dv);
        assert_eq!(locked.t_brake, 0.0);
    }
}

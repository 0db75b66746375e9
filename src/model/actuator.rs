//! Brake actuator: piston, load spring and stroke limits (Eq 8-9).

use super::oil::Oil;
use super::smooth::{lower_stop, upper_stop};
use crate::interface::{ActuatorParameters, Parameters};

/// Stroke-end contact stiffness [N/m] and regularisation width [m].
const STOP_STIFFNESS: f64 = 1e9;
const STOP_WIDTH: f64 = 1e-9;

/// Critical damping `2·√(k·Mg)` [N·s/m] of the stroke-end contacts.
pub fn stop_damping(p: &ActuatorParameters) -> f64 {
    2.0 * (STOP_STIFFNESS * p.Mg).sqrt()
}

/// Piston acceleration (Eq 9 with the external load):
/// `Mg·y'' = Ag·pb − F_load − (Bg + B_seal)·y' − Kg·y`, plus the stroke-end stops at 0 and `y_max`.
/// `Bg` is the load damping of Table 3; `B_seal` the seals' viscous friction, which the
/// paper leaves out and without which the piston rings on its oil column at about 100 Hz.
/// `F_load` is the force of a coupled brake model on the piston against its stroke
/// (0 on the paper's rig, where `Kg` and `Bg` are the load).
/// `stop_damping` is [`stop_damping`]`(p)`.
pub fn acceleration(
    p: &ActuatorParameters,
    p_brake: f64,
    f_load: f64,
    y: f64,
    v: f64,
    stop_damping: f64,
    smoothing: f64,
) -> f64 {
    let w = STOP_WIDTH * smoothing;
    let stops = upper_stop(y, v, p.y_max, STOP_STIFFNESS, stop_damping, w)
        + lower_stop(y, v, 0.0, STOP_STIFFNESS, stop_damping, w);
    (p.Ag * p_brake - f_load - (p.Bg + p.B_seal) * v - p.Kg * y + stops) / p.Mg
}

/// Flow the actuator chamber takes from the line besides compression (Eq 8):
/// piston displacement `Ag·y'` and leakage `Cb·pb` (to the drain).
pub fn consumed_flow(p: &ActuatorParameters, p_brake: f64, v: f64) -> f64 {
    p.Ag * v + p.Cb * p_brake
}

/// Static piston position under a brake pressure and load (Eq 9 at rest), within the stroke.
pub fn static_position(p: &ActuatorParameters, p_brake: f64, f_load: f64) -> f64 {
    if p.Kg > 0.0 {
        ((p.Ag * p_brake - f_load) / p.Kg).min(p.y_max).max(0.0)
    } else {
        0.0
    }
}

/// The rig's actuator (Eq 8-9, this module's equations with the oil's compressibility) as a
/// brake model on the far side of the brake port (`load = port`), the brake line's volume
/// taken out of `Vgb` as the rig does: what the benchmark and the tests put on the port to
/// compare it with the rig. Its inlet answers `p = c − Zc·q`; it integrates by semi-implicit
/// Euler in sub-steps of at most 25 µs (the oil column on the piston rings at about 90 Hz,
/// the stroke stops at about 1.4 kHz).
#[derive(Clone, Debug)]
pub struct PortActuator {
    params: ActuatorParameters,
    oil: Oil,
    /// The line's characteristic impedance [Pa·s/m³] and the chamber's volume [m³].
    impedance: f64,
    volume: f64,
    stop_damping: f64,
    /// Chamber pressure [Pa], piston position [m] and velocity [m/s].
    pub p: f64,
    pub y: f64,
    pub v: f64,
    /// Flow it takes from the line at the end of the last step [m³/s].
    pub q: f64,
}

impl PortActuator {
    /// At rest at the pressure `p0` (the wave `brake_port.c` after initialization).
    pub fn new(params: &Parameters, impedance: f64, p0: f64) -> PortActuator {
        let a = &params.actuator;
        let line = std::f64::consts::FRAC_PI_4 * params.brake_line.d.powi(2) * params.brake_line.L;
        PortActuator {
            params: a.clone(),
            oil: Oil::new(&params.oil),
            impedance,
            volume: a.Vgb - line,
            stop_damping: stop_damping(a),
            p: p0,
            y: static_position(a, p0, 0.0),
            v: 0.0,
            q: 0.0,
        }
    }

    /// Advance by `h` with the arriving wave `c` held.
    pub fn step(&mut self, c: f64, h: f64) {
        let n = (h / 25e-6).ceil().max(1.0);
        let dt = h / n;
        for _ in 0..n as usize {
            let q = (c - self.p) / self.impedance;
            self.v += acceleration(&self.params, self.p, 0.0, self.y, self.v, self.stop_damping, 1.0) * dt;
            self.y += self.v * dt;
            let stored = q - consumed_flow(&self.params, self.p, self.v);
            self.p += self.oil.bulk_modulus(self.p) / self.volume * stored * dt;
        }
        self.q = (c - self.p) / self.impedance;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_support::{close, slope};

    /// Eq 9 inside the stroke, term by term; the stroke ends push back; Eq 8's flow.
    #[test]
    fn the_piston_moves_by_eq_9_and_takes_eq_8s_flow() {
        let p = Parameters::default().actuator;
        let c = stop_damping(&p);
        let (pb, fl, y, v) = (5e6, 100.0, 0.5 * p.y_max, 0.01);
        let a = |pb: f64, fl: f64, y: f64, v: f64| acceleration(&p, pb, fl, y, v, c, 1.0);
        let expected = (p.Ag * pb - fl - (p.Bg + p.B_seal) * v - p.Kg * y) / p.Mg;
        assert!(
            (a(pb, fl, y, v) - expected).abs() < 1e-12 * p.Ag * pb / p.Mg,
            "{} against {expected}",
            a(pb, fl, y, v)
        );
        close(slope(|q| a(q, fl, y, v), pb, 1e3), p.Ag / p.Mg, "d/dpb");
        close(slope(|f| a(pb, f, y, v), fl, 1.0), -1.0 / p.Mg, "d/dF");
        close(slope(|w| a(pb, fl, y, w), v, 1e-3), -(p.Bg + p.B_seal) / p.Mg, "d/dv");
        if p.Kg > 0.0 {
            close(slope(|z| a(pb, fl, z, v), y, 1e-6), -p.Kg / p.Mg, "d/dy");
        }
        assert!((c * c - 4.0 * STOP_STIFFNESS * p.Mg).abs() < 1e-12 * c * c);
        for (y, push) in [(-1e-7, STOP_STIFFNESS * 1e-7), (p.y_max + 1e-7, -STOP_STIFFNESS * 1e-7)] {
            let free = (p.Ag * pb - p.Kg * y) / p.Mg;
            let contact = (acceleration(&p, pb, 0.0, y, 0.0, c, 1.0) - free) * p.Mg;
            assert!((contact - push).abs() < 1e-3 * push.abs(), "at {y} m: {contact} against {push} N");
        }
        let q = consumed_flow(&p, pb, v);
        assert!((q - (p.Ag * v + p.Cb * pb)).abs() < 1e-15 * q.abs());
        assert!(consumed_flow(&p, pb, 0.0) > 0.0, "the leakage drains the chamber at rest");
    }

    /// Eq 9 at rest within the stroke, clamped at its ends; the port actuator settles there.
    #[test]
    fn at_rest_the_piston_balances_pressure_against_spring_and_load() {
        let params = Parameters::default();
        let p = &params.actuator;
        let y = static_position(p, 3e6, 50.0);
        if p.Kg > 0.0 {
            assert!((p.Ag * 3e6 - 50.0 - p.Kg * y).abs() < 1e-9 * p.Ag * 3e6, "{y} m");
        }
        assert_eq!(static_position(p, -1e6, 0.0), 0.0);
        // Without a load spring (Kg = 0, the brake's own model on the rig) it rests at 0.
        let springless = ActuatorParameters { Kg: 0.0, ..p.clone() };
        assert_eq!(static_position(&springless, 3e6, 0.0), 0.0);
        assert_eq!(static_position(p, 1e12, 0.0), p.y_max);
        // The port actuator facing a held wave: its chamber reaches the wave's pressure
        // less the leakage's drop across the line impedance, and its piston that pressure's
        // static position.
        let zc = 4.2e10;
        // Its sub-steps of 25 µs: one call of 1 ms is two of 0.5 ms, bit for bit, and
        // 1 ms is not enough to fill the chamber through the line's impedance.
        let (mut one, mut two) = (PortActuator::new(&params, zc, 1e6), PortActuator::new(&params, zc, 1e6));
        one.step(3e6, 1e-3);
        two.step(3e6, 5e-4);
        two.step(3e6, 5e-4);
        assert_eq!((one.p, one.y, one.v, one.q), (two.p, two.y, two.v, two.q));
        assert!(one.p > 1e6 && one.p < 2.9e6, "after 1 ms: {} Pa", one.p);
        let mut act = PortActuator::new(&params, zc, 1e6);
        for _ in 0..400 {
            act.step(3e6, 1e-3);
        }
        let p_rest = 3e6 / (1.0 + zc * p.Cb);
        assert!((act.p - p_rest).abs() < 1e-6 * p_rest, "chamber {} Pa against {p_rest}", act.p);
        assert!((act.y - static_position(p, act.p, 0.0)).abs() < 1e-9, "piston {} m", act.y);
        assert!((act.q - p.Cb * act.p).abs() < 1e-6 * p.Cb * act.p, "flow {} m3/s", act.q);
    }
}

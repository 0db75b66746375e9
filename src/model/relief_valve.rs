//! DBD direct-acting relief valve holding the return back pressure (Eq 10-16).

use super::smooth::{lower_stop, orifice, pos, upper_stop};
use crate::interface::ReliefValveParameters;

/// Seat and limit-slot contact stiffness [N/m] and regularisation width [m].
const STOP_STIFFNESS: f64 = 1e7;
const STOP_WIDTH: f64 = 1e-9;
/// Width [m] of the smooth positive part of the lift in the flow area.
const LIFT_WIDTH: f64 = 1e-8;

/// Flow area of the cone seat (Eq 11):
/// `A(xj) = π·(D − xj·sinα·cosα)·xj·sinα = π·D·xj·sinα·(1 − xj·sin2α/(2D))`.
/// The extracted Eq 11 shows `sin2α` without the factor 1/2, which the frustum
/// geometry of Figure 6 gives; the small-lift form is `π·D·xj·sinα`.
/// `cone` is [`cone_angle`]`(p)`.
pub fn flow_area(p: &ReliefValveParameters, cone: (f64, f64), x: f64, smoothing: f64) -> f64 {
    let h = pos(x, LIFT_WIDTH * smoothing);
    let (s, c) = cone;
    std::f64::consts::PI * (p.D - h * s * c).max(0.0) * h * s
}

/// `(sin α, cos α)` of the cone's half angle, which the caller computes once.
pub fn cone_angle(p: &ReliefValveParameters) -> (f64, f64) {
    p.alpha.sin_cos()
}

/// Flow through the cone to the tank (Eq 10), the tank at 0 Pa gauge.
pub fn cone_flow(p: &ReliefValveParameters, cone: (f64, f64), rho: f64, x: f64, p_in: f64, smoothing: f64) -> f64 {
    orifice(p.Cdj * flow_area(p, cone, x, smoothing), p_in, rho, p.dp_tr)
}

/// Critical damping `2·√(k·Mj)` [N·s/m] of the seat and limit-slot contacts.
pub fn stop_damping(p: &ReliefValveParameters) -> f64 {
    2.0 * (STOP_STIFFNESS * p.Mj).sqrt()
}

/// Conductance of the laminar damping orifice (Eq 15): `Rc = π·δ⁴/(128·μ·l)`.
pub fn damping_conductance(p: &ReliefValveParameters, mu: f64) -> f64 {
    std::f64::consts::PI * p.delta.powi(4) / (128.0 * mu * p.l)
}

/// Cone acceleration (Eq 13):
/// `Mj·xj'' = pcj·Aj − Kj·(xj + xj0) − ks·xj·ph − Bj·xj'`, plus the seat at 0
/// and the limit slot at `x_max`.
/// `c` is [`stop_damping`]`(p)`.
#[allow(clippy::too_many_arguments)]
pub fn acceleration(
    p: &ReliefValveParameters,
    x_j0: f64,
    p_in: f64,
    p_cj: f64,
    x: f64,
    v: f64,
    c: f64,
    smoothing: f64,
) -> f64 {
    let w = STOP_WIDTH * smoothing;
    let stops = lower_stop(x, v, 0.0, STOP_STIFFNESS, c, w) + upper_stop(x, v, p.x_max, STOP_STIFFNESS, c, w);
    let flow_force = p.ks * pos(x, LIFT_WIDTH * smoothing) * p_in;
    (p_cj * p.Aj - p.Kj * (x + x_j0) - flow_force - p.Bj * v + stops) / p.Mj
}

/// Control chamber pressure rate (Eq 12): `pcj' = β/Vcj·(Qc − Aj·xj')`.
pub fn control_pressure_rate(p: &ReliefValveParameters, beta: f64, q_c: f64, v: f64) -> f64 {
    beta / p.Vcj * (q_c - p.Aj * v)
}

/// Spring preload `xj0` that holds `p_set` at the steady flow `q` (Table 3), and the lift.
///
/// At rest `pcj = ph` and Eq 13 gives `p_set·Aj = Kj·(xj + xj0) + ks·xj·p_set`,
/// with `xj` the lift that passes `q` at `p_set` (Eq 10-11).
pub fn preload_for(p: &ReliefValveParameters, rho: f64, q: f64, smoothing: f64) -> Result<(f64, f64), String> {
    let cone = cone_angle(p);
    let q_max = cone_flow(p, cone, rho, p.x_max, p.p_set, smoothing);
    if !(q >= 0.0 && q < q_max) {
        return Err(format!(
            "relief valve: quiescent flow {q:.3e} m3/s needs more than the lift limit x_max = {:.3e} m passes at p_set ({q_max:.3e} m3/s)",
            p.x_max
        ));
    }
    // The flow rises monotonically with lift: bisection to machine precision.
    let (mut lo, mut hi) = (0.0, p.x_max);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cone_flow(p, cone, rho, mid, p.p_set, smoothing) < q {
            lo = mid
        } else {
            hi = mid
        }
        if hi - lo <= 1e-16 {
            break;
        }
    }
    let x = 0.5 * (lo + hi);
    let x_j0 = (p.p_set * p.Aj - p.ks * pos(x, LIFT_WIDTH * smoothing) * p.p_set) / p.Kj - x;
    if x_j0 <= 0.0 {
        return Err(format!(
            "relief valve: p_set = {} Pa needs a negative spring preload with Kj = {} N/m",
            p.p_set, p.Kj
        ));
    }
    Ok((x_j0, x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Parameters;
    use crate::model::test_support::{close, slope};

    /// Eq 13 off the stops, term by term: the value and each partial derivative against
    /// the force balance written out here.
    #[test]
    fn the_cone_accelerates_by_its_force_balance_eq_13() {
        let p = Parameters::default().relief_valve;
        let c = stop_damping(&p);
        let (x0, p_in, p_cj, x, v) = (2e-3, 0.7e6, 0.65e6, 0.4 * p.x_max, 0.02);
        let a = |p_in: f64, p_cj: f64, x: f64, v: f64| acceleration(&p, x0, p_in, p_cj, x, v, c, 1.0);
        let expected = (p_cj * p.Aj - p.Kj * (x + x0) - p.ks * x * p_in - p.Bj * v) / p.Mj;
        let value = a(p_in, p_cj, x, v);
        assert!(
            (value - expected).abs() < 1e-12 * expected.abs().max(p_cj * p.Aj / p.Mj),
            "{value} against {expected}"
        );
        close(slope(|v| a(p_in, p_cj, x, v), v, 1e-3), -p.Bj / p.Mj, "d/dv");
        close(slope(|q| a(p_in, q, x, v), p_cj, 1e3), p.Aj / p.Mj, "d/dpcj");
        close(slope(|q| a(q, p_cj, x, v), p_in, 1e3), -p.ks * x / p.Mj, "d/dph");
        close(slope(|y| a(p_in, p_cj, y, v), x, 1e-7), -(p.Kj + p.ks * p_in) / p.Mj, "d/dx");
    }

    /// Pressed 1 µm into the seat, or beyond the limit slot, the contact pushes the cone
    /// back with its stiffness (the regularisation's width is 1e-9 m).
    #[test]
    fn the_seat_and_the_limit_slot_push_the_cone_back() {
        let p = Parameters::default().relief_valve;
        let c = stop_damping(&p);
        assert!((c * c - 4.0 * STOP_STIFFNESS * p.Mj).abs() < 1e-12 * c * c, "critically damped: {c}");
        let free = |x: f64| (-p.Kj * (x + 2e-3) - p.ks * x.max(0.0) * 0.7e6) / p.Mj;
        for (x, push) in [(-1e-6, STOP_STIFFNESS * 1e-6), (p.x_max + 1e-6, -STOP_STIFFNESS * 1e-6)] {
            let a = acceleration(&p, 2e-3, 0.7e6, 0.0, x, 0.0, c, 1.0);
            let contact = (a - free(x)) * p.Mj;
            assert!((contact - push).abs() < 0.01 * push.abs(), "at {x} m: contact {contact} N against {push} N");
        }
        // Moving into the seat, its damping adds to the stiffness.
        let moving = acceleration(&p, 2e-3, 0.7e6, 0.0, -1e-6, -0.01, c, 1.0);
        let resting = acceleration(&p, 2e-3, 0.7e6, 0.0, -1e-6, 0.0, c, 1.0);
        assert!(((moving - resting) * p.Mj - (c + p.Bj) * 0.01).abs() < 0.01 * c * 0.01, "seat damping");
    }

    /// Eq 15: the damping orifice is a Hagen-Poiseuille capillary.
    #[test]
    fn the_damping_orifice_conducts_as_a_capillary_eq_15() {
        let p = Parameters::default().relief_valve;
        let mu = 850.0 * 1.4e-5;
        let expected = std::f64::consts::PI * p.delta.powi(4) / (128.0 * mu * p.l);
        let got = damping_conductance(&p, mu);
        assert!((got - expected).abs() < 1e-12 * expected, "{got} against {expected}");
    }

    /// Eq 11, the frustum between cone and seat, and Eq 10 through it.
    #[test]
    fn the_cone_opens_eq_11s_area_and_passes_eq_10s_flow() {
        let p = Parameters::default().relief_valve;
        let (sa, ca) = p.alpha.sin_cos();
        let x = 0.5 * p.x_max;
        let area = std::f64::consts::PI * (p.D - x * sa * ca) * x * sa;
        let got = flow_area(&p, cone_angle(&p), x, 1.0);
        assert!((got - area).abs() < 1e-12 * area, "{got} against {area} m2");
        assert_eq!(flow_area(&p, cone_angle(&p), -1e-6, 1.0), 0.0, "seated");
        let (rho, dp): (f64, f64) = (850.0, 0.6e6);
        let q = cone_flow(&p, cone_angle(&p), rho, x, dp, 1.0);
        // Turbulent, with the orifice law's laminar blend below dp_tr (Eq 10 regularised).
        let expected = p.Cdj * area * (2.0 / rho).sqrt() * dp / (dp * dp + p.dp_tr * p.dp_tr).sqrt().sqrt();
        assert!((q - expected).abs() < 1e-12 * expected, "{q} against {expected} m3/s");
        assert!((q / (p.Cdj * area * (2.0 * dp / rho).sqrt()) - 1.0).abs() < 1e-3, "turbulent at 0.6 MPa");
    }

    /// The preload solves Eq 13 at rest (`pcj = ph = p_set`) at the lift that passes the
    /// quiescent flow by Eq 10-11; no preload for a flow the lift limit cannot pass.
    #[test]
    fn the_preload_holds_p_set_at_the_quiescent_flow() {
        let p = Parameters::default().relief_valve;
        let (rho, cone) = (850.0, cone_angle(&p));
        let q_max = cone_flow(&p, cone, rho, p.x_max, p.p_set, 1.0);
        for q in [0.3 * q_max, 0.9 * q_max] {
            let (x0, x) = preload_for(&p, rho, q, 1.0).unwrap();
            assert!(x0 > 0.0 && x > 0.0 && x < p.x_max, "preload {x0} m, lift {x} m");
            let passed = cone_flow(&p, cone, rho, x, p.p_set, 1.0);
            assert!((passed - q).abs() < 1e-12 * q, "the lift passes {passed} m3/s, not {q}");
            let balance = p.p_set * p.Aj - p.Kj * (x + x0) - p.ks * x * p.p_set;
            assert!(balance.abs() < 1e-9 * p.p_set * p.Aj, "Eq 13 at rest: {balance} N left");
            let a = acceleration(&p, x0, p.p_set, p.p_set, x, 0.0, stop_damping(&p), 1.0);
            assert!(a.abs() < 1e-9 * p.p_set * p.Aj / p.Mj, "at rest the cone accelerates at {a} m/s2");
        }
        for q in [q_max, 1.1 * q_max, -1e-9, f64::NAN] {
            assert!(preload_for(&p, rho, q, 1.0).is_err(), "flow {q}");
        }
    }

    /// The valve at 0 mA with the supply at the pressure of Table 1's coefficients: the
    /// relief valve passes the nozzle's flow less the actuator's leakage (which the
    /// return chamber feeds through edge B-H) and holds p_set, below it by that share.
    #[test]
    fn the_valve_at_rest_holds_the_back_pressure_p_set() {
        let params = Parameters::default();
        let v = crate::model::Valve::new(params.clone()).unwrap();
        let u = crate::interface::Inputs { p_supply: params.jet_pipe.p_ref, ..Default::default() };
        let x = v.equilibrium(&u).unwrap();
        let (o, f) = (v.outputs(&x, &u), v.flows(&x, &u));
        let p_set = params.relief_valve.p_set;
        assert!((f.relief - (f.nozzle - f.actuator_leakage)).abs() < 1e-9 * f.nozzle, "{f:?}");
        assert!((f.nozzle - v.quiescent_flow).abs() < 1e-3 * v.quiescent_flow, "{f:?}");
        // Measured: the leakage 2.0 % of the flow, p_relief 4.5e-4 below p_set.
        let deficit = (p_set - o.p_relief) / p_set;
        assert!(deficit > 0.0 && deficit < 2e-3, "p_relief {} Pa against p_set {p_set} Pa", o.p_relief);
    }

    /// Eq 12: the chamber's pressure rises with the inflow and falls as the cone lifts
    /// out of it (its volume grows by Aj·xj').
    #[test]
    fn the_control_chamber_fills_by_the_flow_and_empties_by_the_cone() {
        let p = Parameters::default().relief_valve;
        let beta = 1.2e9;
        let (q, v) = (2e-7, 0.003);
        let rate = control_pressure_rate(&p, beta, q, v);
        let expected = beta / p.Vcj * (q - p.Aj * v);
        assert!((rate - expected).abs() < 1e-12 * expected.abs(), "{rate} against {expected}");
        assert!(control_pressure_rate(&p, beta, 0.0, v) < 0.0);
        assert!(control_pressure_rate(&p, beta, q, 0.0) > 0.0);
    }
}

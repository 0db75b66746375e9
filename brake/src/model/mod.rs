//! The main-gear brake and its wheel, one component per module; this module assembles them
//! into the state vector and the right-hand side (validation/COSIMULATION.md, "The compiled
//! brake and wheel"):
//!
//! | module | what |
//! |---|---|
//! | [`pistons`] | the pistons lumped, seal friction, return springs, adjusters' stop, stroke limit |
//! | [`stack`] | the heat-sink stack: clamp force past the clearance, friction torque |
//! | [`housing`] | housing and hose oil volume (the valve's oil law), leakage, the port |
//! | [`tyre`] | slip and Burckhardt's friction law |
//! | [`wheel`] | the wheel and the aircraft's share, the dissipated energies |
//!
//! `coupling = rig`: the valve's rig piston is the brake's (inputs `y_piston`, `v_piston`,
//! `p_brake`; output `F_reaction` to its `F_load`); the hydraulic states rest.
//! `coupling = port`: pistons and oil are here, the port closed by `p = c − Zc·q`.

pub mod housing;
pub mod layout;
pub mod pistons;
pub mod stack;
pub mod tyre;
pub mod wheel;

#[cfg(test)]
mod tests;

pub use fmu_core::simulation::ModelError;
pub use layout::Layout;

use crate::interface::{vr, Coupling, Inputs, Outputs, Parameters, STATES};
use fmu_core::simulation::{Model, Signals, SolverSettings};
use housing::Housing;
use pistons::Pistons;

/// The assembled brake and wheel: parameters and what is derived from them.
#[derive(Clone, Debug, PartialEq)]
pub struct Brake {
    /// The parameters, as set by the user.
    pub params: Parameters,
    /// `coupling = port`: the pistons and the oil are this model's.
    pub port: bool,
    /// The pistons lumped.
    pub pistons: Pistons,
    /// The oil volume behind the port.
    pub housing: Housing,
    /// Burckhardt's coefficients of the runway.
    tyre: (f64, f64, f64),
}

/// Where the pistons are, how fast they move and the pressure on them.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Hydraulics {
    y: f64,
    v: f64,
    p: f64,
    /// Flow in through the port [m³/s] (port coupling).
    q: f64,
}

impl Brake {
    /// Assemble the brake from its parameters, checking bounds and consistency.
    pub fn new(params: Parameters) -> Result<Brake, ModelError> {
        params.check_bounds().map_err(ModelError)?;
        let p = &params;
        if p.oil.p_vapour >= p.oil.p_atm {
            return Err(ModelError(format!(
                "oil.p_vapour = {} Pa must be below oil.p_atm = {} Pa",
                p.oil.p_vapour, p.oil.p_atm
            )));
        }
        if p.pistons.clearance >= p.pistons.y_max {
            return Err(ModelError(format!(
                "pistons.clearance = {} m must be below the stroke limit pistons.y_max = {} m",
                p.pistons.clearance, p.pistons.y_max
            )));
        }
        let pistons = Pistons::new(p);
        Ok(Brake {
            port: p.coupling == Coupling::Port,
            housing: Housing::new(p, pistons.area),
            pistons,
            tyre: tyre::coefficients(p.runway),
            params,
        })
    }

    /// The pistons' state and pressure: the valve's in rig coupling, this model's in port.
    #[inline]
    fn hydraulics(&self, x: &[f64], u: &Inputs) -> Hydraulics {
        if self.port {
            let (y, v) = (x[Layout::Y], x[Layout::VP]);
            let p = self.housing.pressure(x[Layout::W], y);
            Hydraulics { y, v, p, q: self.housing.port_flow(u.brake_port_c, p) }
        } else {
            Hydraulics { y: u.y_piston, v: u.v_piston, p: u.p_brake, q: 0.0 }
        }
    }

    /// The clamp force and its rate at the held velocity.
    #[inline]
    fn clamp(&self, h: &Hydraulics) -> (f64, f64) {
        stack::clamp(&self.params.stack, self.params.pistons.clearance, h.y, h.v)
    }

    /// Right-hand side `dx = f(x, u)`.
    pub fn derivatives(&self, x: &[f64], u: &Inputs, dx: &mut [f64]) {
        let h = self.hydraulics(x, u);
        let (clamp, _) = self.clamp(&h);
        let (v, omega) = (x[Layout::V], x[Layout::OMEGA]);
        let r = wheel::rates(&self.params, self.tyre, v, omega, clamp);
        dx[Layout::V] = r.dv;
        dx[Layout::OMEGA] = r.domega;
        dx[Layout::X] = v;
        dx[Layout::E_BRAKE] = r.p_brake;
        dx[Layout::E_TYRE] = r.p_tyre;
        dx[Layout::E_DRAG] = r.p_drag;
        if self.port {
            let leak = self.housing.leak * h.p;
            dx[Layout::W] = h.q - leak;
            dx[Layout::Y] = h.v;
            dx[Layout::VP] = self.pistons.force(h.p, h.y, h.v, clamp) / self.pistons.mass;
            dx[Layout::V_IN] = h.q;
            dx[Layout::V_LEAK] = leak;
            dx[Layout::E_IN] = h.p * h.q;
        } else {
            dx[Layout::W..].fill(0.0);
        }
    }

    /// Outputs at state `x` and inputs `u`.
    pub fn outputs(&self, x: &[f64], u: &Inputs) -> Outputs {
        let prm = &self.params;
        let h = self.hydraulics(x, u);
        let (clamp, clamp_rate) = self.clamp(&h);
        let (v, omega) = (x[Layout::V], x[Layout::OMEGA]);
        let r = wheel::rates(prm, self.tyre, v, omega, clamp);
        // Rig: the return springs act from the piston's zero on (cosim/Wheel.py), the stack past the clearance.
        let (f_reaction, f_reaction_dot) = if self.port {
            (0.0, 0.0)
        } else {
            let k = &self.pistons;
            let spring_rate = if h.y > 0.0 { k.stiffness * h.v } else { 0.0 };
            (k.preload + k.stiffness * h.y.max(0.0) + clamp, spring_rate + clamp_rate)
        };
        let stored = if self.port { x[Layout::W] - self.rest_stored(x) } else { 0.0 };
        Outputs {
            F_reaction: f_reaction,
            F_reaction_dot: f_reaction_dot,
            brake_port_p: h.p,
            brake_port_q: h.q,
            v,
            omega,
            x: x[Layout::X],
            slip: r.slip,
            wheel_speed: omega * prm.wheel.R,
            a_wheel: r.domega * prm.wheel.R,
            F_clamp: clamp,
            T_brake: r.t_brake,
            F_tyre: r.f_tyre,
            F_piston: self.pistons.area * h.p,
            E_brake: x[Layout::E_BRAKE],
            E_tyre: x[Layout::E_TYRE],
            E_drag: x[Layout::E_DRAG],
            E_kin: wheel::kinetic_energy(prm, v, omega),
            stroke: h.y,
            stroke_rate: h.v,
            p_housing: h.p,
            V_in: x[Layout::V_IN],
            V_leak: x[Layout::V_LEAK],
            V_stored: stored,
            E_in: x[Layout::E_IN],
        }
    }

    /// The stored volume at t = 0: the volume balance's reference, `w(0) = w − (V_in − V_leak)`
    /// as the state holds it (the quadratures start at 0 with the simulation).
    #[inline]
    fn rest_stored(&self, x: &[f64]) -> f64 {
        x[Layout::W] - (x[Layout::V_IN] - x[Layout::V_LEAK])
    }

    /// The initial state at the inputs `u`: the aircraft at `v0` with the wheel rolling,
    /// nothing dissipated yet; in port coupling the brake at rest under the held wave
    /// `brake_port.c` (the flow in balancing the leakage).
    pub fn initial_state(&self, u: &Inputs) -> Result<Vec<f64>, ModelError> {
        let p = &self.params;
        let mut x = vec![0.0; Layout::DIM];
        x[Layout::V] = p.aircraft.v0;
        x[Layout::OMEGA] = p.aircraft.v0 / p.wheel.R;
        if self.port {
            if !u.brake_port_c.is_finite() {
                return Err(ModelError(format!("brake_port.c = {} is not a pressure", u.brake_port_c)));
            }
            let pr = self.housing.rest_pressure(u.brake_port_c);
            let y = self.pistons.static_position(&p.stack, pr);
            x[Layout::W] = self.housing.stored(pr, y);
            x[Layout::Y] = y;
        }
        Ok(x)
    }

    /// Positions `(row, column)` where `df/dx` may be nonzero (the diagonal always).
    pub fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        use Layout as L;
        let mut pattern: Vec<(usize, usize)> = (0..L::DIM).map(|i| (i, i)).collect();
        let wheel = [L::V, L::OMEGA];
        let pistons = [L::Y, L::VP];
        let oil = [L::W, L::Y];
        for row in [L::V, L::OMEGA, L::E_BRAKE, L::E_TYRE] {
            pattern.extend(wheel.iter().map(|&c| (row, c)));
        }
        pattern.extend([(L::X, L::V), (L::E_DRAG, L::V), (L::Y, L::VP)]);
        if self.port {
            for row in [L::OMEGA, L::E_BRAKE] {
                pattern.extend(pistons.iter().map(|&c| (row, c)));
            }
            for row in [L::W, L::VP, L::V_IN, L::V_LEAK, L::E_IN] {
                pattern.extend(oil.iter().map(|&c| (row, c)));
            }
            pattern.push((L::VP, L::VP));
        }
        pattern.sort_unstable();
        pattern.dedup();
        pattern
    }

    /// Nominal magnitude of each state: the `nominal` its `<State>` declares.
    pub fn nominal(&self) -> Vec<f64> {
        let mut n = vec![1.0; Layout::DIM];
        for s in STATES {
            if let Some(i) = Layout::index(s.group, s.element) {
                n[i] = s.nominal;
            }
        }
        n
    }
}

/// Position of a value reference in a signal table.
const fn position(vrs: &[u32], vr: u32) -> usize {
    let mut i = 0;
    while vrs[i] != vr {
        i += 1;
    }
    i
}
const PORT_INPUT: usize = position(&Inputs::VRS, vr::BRAKE_PORT_C);

impl Model for Brake {
    type Params = Parameters;
    type Inputs = Inputs;
    type Outputs = Outputs;

    fn new(params: Parameters) -> Result<Brake, ModelError> {
        Brake::new(params)
    }
    fn params(&self) -> &Parameters {
        &self.params
    }
    /// The coupling sets the equations' structure: it cannot change during a simulation.
    fn retune(&self, params: Parameters) -> Result<Brake, ModelError> {
        if params.coupling != self.params.coupling || params.runway != self.params.runway {
            return Err(ModelError("the coupling and the runway cannot change during a simulation".into()));
        }
        Brake::new(params)
    }
    /// The rig reads the valve's piston, the port the wave.
    fn reads_input(&self, i: usize) -> bool {
        (i == PORT_INPUT) == self.port
    }
    fn dim(&self) -> usize {
        Layout::DIM
    }
    fn derivatives(&self, x: &[f64], u: &Inputs, dx: &mut [f64]) {
        Brake::derivatives(self, x, u, dx)
    }
    fn outputs(&self, x: &[f64], u: &Inputs) -> Outputs {
        Brake::outputs(self, x, u)
    }
    fn nominal(&self) -> Vec<f64> {
        Brake::nominal(self)
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        Brake::jacobian_pattern(self)
    }
    /// The initial state (the wheel is not at rest: a landing starts at `v0`).
    fn equilibrium(&self, u: &Inputs) -> Result<Vec<f64>, ModelError> {
        self.initial_state(u)
    }
    fn solver_settings(&self) -> SolverSettings {
        let s = &self.params.solver;
        SolverSettings { rtol: s.rtol, max_steps: s.max_steps.max(1) as u64, land_on_communication_points: false }
    }
}

/// The outputs' length, checked against the generated table.
const _: () = assert!(<Outputs as Signals>::LEN == 25);

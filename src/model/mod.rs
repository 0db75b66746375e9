//! The valve, its test rig and the return line (Zhang et al. 2021, Section 3).
//!
//! One component per module, each with its own parameters and equations; this
//! module assembles them into the state vector and the right-hand side:
//!
//! | module | paper | what |
//! |---|---|---|
//! | [`torque_motor`] | Eq 1-2 | armature / jet-pipe rotation |
//! | [`jet_pipe`] | Eq 3-4, 16 | pilot load flow, pilot chamber, nozzle flow |
//! | [`spool`] | Eq 5-7 | TSBPSV power spool with end feedback channels, metering edges |
//! | [`prototype`] | Eq 17, 19 | the prototype's power stage |
//! | [`actuator`] | Eq 8-9 | brake piston and load |
//! | [`line`] | Table 3 | brake and return lines, lumped segments |
//! | [`transmission_line`] | | the brake line to the importer's brake (`load = port`) |
//! | [`relief_valve`] | Eq 10-16 | DBD relief valve, back pressure |
//! | [`oil`] | | compressibility with entrained air, down to the vapour pressure |
//!
//! Pressures are gauge pressures [Pa], the tank at 0. Everything is SI.

pub mod actuator;
pub mod jet_pipe;
pub mod line;
pub mod prototype;
pub mod relief_valve;
pub mod spool;
pub mod torque_motor;
pub mod transmission_line;

/// The oil's compressibility law, shared with the brake (the workspace crate `hydraulics/`).
pub use hydraulics::{oil, smooth};

mod equilibrium;
mod layout;
mod structure;
#[cfg(test)]
mod test_support;
#[cfg(test)]
mod tests;

pub use equilibrium::{EquilibriumBudget, EquilibriumWork, EQUILIBRIUM_BUDGET};
pub use layout::Layout;

pub use crate::simulation::ModelError;

use crate::interface::{
    vr, CommunicationPoints, Inputs, LoadType, OilParameters, Outputs, Parameters, ValveType, STATES,
};
use crate::simulation::{Delay, Model, SolverSettings};
use line::Line;
use oil::Oil;
use transmission_line::TransmissionLine;

/// The oil law of the valve's `oil.*` parameters.
impl From<&OilParameters> for oil::Properties {
    fn from(p: &OilParameters) -> oil::Properties {
        oil::Properties {
            beta: p.beta,
            air_fraction: p.air_fraction,
            polytropic_index: p.polytropic_index,
            p_atm: p.p_atm,
            p_vapour: p.p_vapour,
        }
    }
}

/// The assembled valve-actuator-return-line system: parameters and what is derived from them.
#[derive(Clone, Debug, PartialEq)]
pub struct Valve {
    /// The parameters, as set by the user. What is derived from them is computed in
    /// [`Valve::new`]: for other parameters build a new `Valve`.
    pub params: Parameters,
    /// Where each state lives in the state vector.
    pub layout: Layout,
    /// Brake line from port B to the actuator chamber (`load = rig`), or port B's node alone
    /// where the line is a transmission line to the importer's brake (`load = port`).
    pub brake_line: Line,
    /// The brake line as a transmission line: its constants for `brake_port.Zc` and
    /// `brake_port.T` (both loads), the port's equations where `port` is set.
    pub transmission_line: TransmissionLine,
    /// `load = port`: the brake line ends at the importer's brake model.
    pub port: bool,
    /// Return line from port H to the relief valve inlet.
    pub return_line: Line,
    /// Relief valve spring preload holding `p_set` at the quiescent flow [m].
    pub relief_preload: f64,
    /// Conductance of the relief valve's damping orifice, Eq 15 [m³/(s·Pa)].
    pub relief_conductance: f64,
    /// Quiescent return flow the preload is set for (jet nozzle flow at `p_ref`) [m³/s].
    pub quiescent_flow: f64,
    /// Scale of every regularisation width (metering openings, relief lift, end stops);
    /// 1 by default. The tests change it to show that the smoothing is below the tolerance.
    pub smoothing: f64,
    /// Constants of the right-hand side that depend on parameters only.
    derived: Derived,
}

/// What the right-hand side needs of the parameters beyond their values, computed once
/// in [`Valve::new`] instead of at every evaluation (square roots, a sine and a cosine).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Derived {
    /// Critical damping of the contacts: armature [N·m·s/rad], power spool (the
    /// prototype's when it is the prototype), piston, relief cone [N·s/m].
    armature_stop: f64,
    spool_stop: f64,
    piston_stop: f64,
    cone_stop: f64,
    /// sin α, cos α of the relief cone.
    cone: (f64, f64),
    /// The oil's compressibility law (entrained air, vapour pressure).
    oil: Oil,
    /// `2·Cd·Cv·cos θ` of the metering jets' steady flow force.
    jet: f64,
}

/// Every flow of the circuit at one instant [m³/s]; for balances and outputs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Flows {
    /// Metering edge P1 → B.
    pub supply_to_brake: f64,
    /// Metering edge B → H.
    pub brake_to_return: f64,
    /// Jet nozzle, supply → return chamber (Qs, Eq 16).
    pub nozzle: f64,
    /// Pilot load flow (Eq 3).
    pub pilot: f64,
    /// Through the relief valve cone to tank (Eq 10).
    pub relief: f64,
    /// Into the relief valve control chamber (Eq 14).
    pub control: f64,
    /// Actuator leakage to drain (Eq 8).
    pub actuator_leakage: f64,
    /// Steady flow force of the metering jets on the power spool, positive in `+xv` [N].
    pub spool_flow_force: f64,
}

impl Valve {
    /// Assemble the system from its parameters, checking physical consistency.
    pub fn new(params: Parameters) -> Result<Valve, ModelError> {
        let p = &params;
        let err = |m: String| Err(ModelError(m));
        // Every parameter within the bounds of the model description, before anything is derived.
        p.check_bounds().map_err(ModelError)?;
        if p.torque_motor.Ka - p.torque_motor.Km <= 0.0 {
            return err(format!(
                "torque_motor: Ka = {} N.m/rad must exceed the magnetic spring Km = {} N.m/rad, or the armature is unstable",
                p.torque_motor.Ka, p.torque_motor.Km
            ));
        }
        if !(1..=16).contains(&p.brake_line.segments) || !(1..=16).contains(&p.return_line.segments) {
            return err(
                "brake_line.segments and return_line.segments must be between 1 and 16 (validation/MODEL.md, Lines)"
                    .into(),
            );
        }
        if p.oil.p_vapour >= p.oil.p_atm {
            return err(format!("oil.p_vapour = {} Pa must be below oil.p_atm = {} Pa", p.oil.p_vapour, p.oil.p_atm));
        }
        let port = p.load == LoadType::Port;
        let (nb, nr) = (if port { 0 } else { p.brake_line.segments as usize }, p.return_line.segments as usize);
        let brake_line = if port {
            Line::port_node(p.brake_line.d, p.brake_line.V_port)
        } else {
            let brake_pipe_volume = std::f64::consts::FRAC_PI_4 * p.brake_line.d.powi(2) * p.brake_line.L;
            let chamber = p.actuator.Vgb - brake_pipe_volume;
            if chamber <= 0.05 * p.actuator.Vgb {
                return err(format!(
                    "actuator.Vgb = {:.3e} m3 is the brake cavity including the brake line, whose own volume is {:.3e} m3: it must be larger",
                    p.actuator.Vgb, brake_pipe_volume
                ));
            }
            Line::new(nb, p.brake_line.d, p.brake_line.L, p.brake_line.V_port, chamber)
        };
        let oil = Oil::new(&p.oil);
        let transmission_line = TransmissionLine::new(&p.brake_line, &p.oil, &oil);
        let return_line = Line::new(nr, p.return_line.d, p.return_line.L, p.return_line.V_port, p.relief_valve.Vh);
        let quiescent_flow = jet_pipe::nozzle_flow(&p.jet_pipe, p.oil.rho, p.jet_pipe.p_ref, p.relief_valve.p_set);
        let (relief_preload, _) =
            relief_valve::preload_for(&p.relief_valve, p.oil.rho, quiescent_flow, 1.0).map_err(ModelError)?;
        let relief_conductance = relief_valve::damping_conductance(&p.relief_valve, p.oil.rho * p.oil.nu);
        Ok(Valve {
            layout: Layout::new(nb, nr),
            brake_line,
            transmission_line,
            port,
            return_line,
            relief_preload,
            relief_conductance,
            quiescent_flow,
            smoothing: 1.0,
            derived: Derived {
                armature_stop: torque_motor::stop_damping(&p.torque_motor),
                spool_stop: spool::stop_damping(match p.valve {
                    ValveType::Tsbpsv => p.spool.Mv,
                    ValveType::Prototype => p.prototype.Mc,
                }),
                piston_stop: actuator::stop_damping(&p.actuator),
                cone_stop: relief_valve::stop_damping(&p.relief_valve),
                cone: relief_valve::cone_angle(&p.relief_valve),
                oil,
                jet: spool::flow_force_coefficient(&p.spool),
            },
            params,
        })
    }

    /// Number of states.
    pub fn dim(&self) -> usize {
        self.layout.dim
    }

    /// Nominal magnitude of each state, for absolute tolerances (`atol = rtol·nominal`):
    /// the `nominal` the model description declares for it.
    pub fn nominal(&self) -> Vec<f64> {
        let mut n = vec![0.0; self.layout.dim];
        for s in STATES {
            if let Some(i) = self.layout.index(s.group, s.element) {
                n[i] = s.nominal;
            }
        }
        n
    }

    /// All flows of the circuit at state `x`.
    pub fn flows(&self, x: &[f64], u: &Inputs) -> Flows {
        let p = &self.params;
        let l = &self.layout;
        let p_b = x[l.brake_p];
        let p_h = x[l.return_p];
        let p_relief = x[l.return_p + l.nr];
        let m = spool::metering(
            &p.spool,
            self.derived.jet,
            p.oil.rho,
            x[Layout::X_SPOOL],
            u.p_supply,
            p_b,
            p_h,
            self.smoothing,
        );
        Flows {
            supply_to_brake: m.supply_to_brake,
            brake_to_return: m.brake_to_return,
            nozzle: jet_pipe::nozzle_flow(&p.jet_pipe, p.oil.rho, u.p_supply, p_h),
            pilot: jet_pipe::load_flow(&p.jet_pipe, u.p_supply, x[Layout::THETA], x[Layout::P_PILOT]),
            relief: relief_valve::cone_flow(
                &p.relief_valve,
                self.derived.cone,
                p.oil.rho,
                x[Layout::X_RELIEF],
                p_relief,
                self.smoothing,
            ),
            control: self.relief_conductance * (p_relief - x[Layout::P_CONTROL]),
            actuator_leakage: if self.port { 0.0 } else { p.actuator.Cb * x[l.brake_p + l.nb] },
            spool_flow_force: m.flow_force,
        }
    }

    /// Right-hand side `dx = f(x, u)`.
    pub fn derivatives(&self, x: &[f64], u: &Inputs, dx: &mut [f64]) {
        let p = &self.params;
        let l = &self.layout;
        let d = &self.derived;
        // The pilot load pressure is a difference of two receiver pressures: constant β (MODEL.md).
        let beta = p.oil.beta;
        let (rho, nu) = (p.oil.rho, p.oil.nu);
        let theta = x[Layout::THETA];
        let (xv, vv) = (x[Layout::X_SPOOL], x[Layout::V_SPOOL]);
        let (y, vy) = (x[Layout::Y_PISTON], x[Layout::V_PISTON]);
        let (xj, vj) = (x[Layout::X_RELIEF], x[Layout::V_RELIEF]);
        let p_b = x[l.brake_p];
        let p_brake = x[l.brake_p + l.nb];
        let p_h = x[l.return_p];
        let p_relief = x[l.return_p + l.nr];
        let f = self.flows(x, u);

        // Torque motor (Eq 1-2) and power stage (Eq 5 or Eq 17).
        let (feedback_torque, spool_acc) = match p.valve {
            ValveType::Tsbpsv => (
                0.0,
                spool::acceleration(
                    &p.spool,
                    x[Layout::P_PILOT],
                    p_b,
                    p_h,
                    f.spool_flow_force,
                    xv,
                    vv,
                    d.spool_stop,
                    self.smoothing,
                ),
            ),
            ValveType::Prototype => (
                prototype::feedback_torque(&p.prototype, theta, xv),
                prototype::acceleration(
                    &p.prototype,
                    &p.spool,
                    x[Layout::P_PILOT],
                    p_b,
                    p_h,
                    f.spool_flow_force,
                    theta,
                    xv,
                    vv,
                    d.spool_stop,
                    self.smoothing,
                ),
            ),
        };
        dx[Layout::THETA] = x[Layout::OMEGA];
        dx[Layout::OMEGA] = torque_motor::acceleration(
            &p.torque_motor,
            u.current,
            theta,
            x[Layout::OMEGA],
            feedback_torque,
            d.armature_stop,
            self.smoothing,
        );
        // Pilot chamber (Eq 4).
        dx[Layout::P_PILOT] = jet_pipe::load_pressure_rate(&p.jet_pipe, beta, f.pilot, p.spool.A1, vv);
        dx[Layout::X_SPOOL] = vv;
        dx[Layout::V_SPOOL] = spool_acc;
        // Brake actuator (Eq 8-9): its chamber is the brake line's last node. With the
        // importer's brake on the port its states rest at 0.
        let (dy, dvy) = if self.port {
            (0.0, 0.0)
        } else {
            (vy, actuator::acceleration(&p.actuator, p_brake, u.F_load, y, vy, d.piston_stop, self.smoothing))
        };
        dx[Layout::Y_PISTON] = dy;
        dx[Layout::V_PISTON] = dvy;
        // Relief valve (Eq 12-13).
        dx[Layout::X_RELIEF] = vj;
        dx[Layout::V_RELIEF] = relief_valve::acceleration(
            &p.relief_valve,
            self.relief_preload,
            p_relief,
            x[Layout::P_CONTROL],
            xj,
            vj,
            d.cone_stop,
            self.smoothing,
        );
        dx[Layout::P_CONTROL] = relief_valve::control_pressure_rate(
            &p.relief_valve,
            d.oil.bulk_modulus(x[Layout::P_CONTROL]),
            f.control,
            vj,
        );

        // Brake line: load flow QL in at port B (Eq 7), actuator flow out (Eq 8), or the
        // flow into the transmission line to the importer's brake.
        let (bp, bq) = (l.brake_p, l.brake_q);
        let q_actuator = if self.port {
            self.transmission_line.flow_into_line(p_b, self.arriving_wave(u))
        } else {
            actuator::consumed_flow(&p.actuator, p_brake, vy)
        };
        let (dbp, rest) = dx[bp..].split_at_mut(l.nb + 1);
        self.brake_line.rates(
            &d.oil,
            rho,
            nu,
            &x[bp..bp + l.nb + 1],
            &x[bq..bq + l.nb],
            f.supply_to_brake - f.brake_to_return,
            q_actuator,
            dbp,
            &mut rest[..l.nb],
        );
        // Return line: B→H flow and jet nozzle flow in at port H, relief valve out (Eq 10, 16).
        let (rp, rq) = (l.return_p, l.return_q);
        let (drp, rest) = dx[rp..].split_at_mut(l.nr + 1);
        self.return_line.rates(
            &d.oil,
            rho,
            nu,
            &x[rp..rp + l.nr + 1],
            &x[rq..rq + l.nr],
            f.brake_to_return + f.nozzle,
            f.relief + f.control,
            drp,
            &mut rest[..l.nr],
        );
    }

    /// Outputs at state `x` and inputs `u`.
    pub fn outputs(&self, x: &[f64], u: &Inputs) -> Outputs {
        let l = &self.layout;
        let f = self.flows(x, u);
        let tl = &self.transmission_line;
        Outputs {
            // With the importer's brake on the port, its own pressure.
            p_brake: if self.port { u.brake_port_p } else { x[l.brake_p + l.nb] },
            p_port_B: x[l.brake_p],
            p_return: x[l.return_p],
            p_relief: x[l.return_p + l.nr],
            p_pilot: x[Layout::P_PILOT],
            x_spool: x[Layout::X_SPOOL],
            theta: x[Layout::THETA],
            y_piston: x[Layout::Y_PISTON],
            v_piston: x[Layout::V_PISTON],
            Q_brake: f.supply_to_brake - f.brake_to_return,
            Q_relief: f.relief,
            x_relief: x[Layout::X_RELIEF],
            Q_supply: f.supply_to_brake + f.nozzle,
            // The wave leaving the valve end now; the simulation delivers it T later.
            brake_port_c: if self.port { tl.leaving_wave(x[l.brake_p], self.arriving_wave(u)) } else { 0.0 },
            brake_port_Zc: tl.impedance,
            brake_port_T: tl.delay,
        }
    }

    /// The wave arriving at the valve end of the transmission line, from the brake's
    /// pressure and flow as the model sees them (`T` late, `load = port`).
    fn arriving_wave(&self, u: &Inputs) -> f64 {
        self.transmission_line.arriving_wave(u.brake_port_p, u.brake_port_q)
    }

    /// Oil volume stored in the circuit beyond its volume at 0 Pa [m³]: compression
    /// of every volume (`V·S(p)`, [`Oil::stored`]: the liquid's `p/β` and the entrained
    /// air's) plus the piston displacement. With [`Flows`] it closes the volume balance
    /// `d/dt stored = Q_supply − Q_relief − Q_leak`. (The pilot chamber exchanges no oil
    /// with the circuit.)
    pub fn stored_volume(&self, x: &[f64]) -> f64 {
        let p = &self.params;
        let l = &self.layout;
        let oil = &self.derived.oil;
        let mut v = if self.port { 0.0 } else { p.actuator.Ag * x[Layout::Y_PISTON] };
        for k in 0..=l.nb {
            v += self.brake_line.node_volume[k] * oil.stored(x[l.brake_p + k]);
        }
        for k in 0..=l.nr {
            v += self.return_line.node_volume[k] * oil.stored(x[l.return_p + k]);
        }
        // The control chamber grows with the cone lift (Eq 12).
        v + p.relief_valve.Vcj * oil.stored(x[Layout::P_CONTROL]) + p.relief_valve.Aj * x[Layout::X_RELIEF]
    }
}

/// Position of the input or output of value reference `vr` in its signals.
const fn position(vrs: &[u32], vr: u32) -> usize {
    let mut i = 0;
    while vrs[i] != vr {
        i += 1;
    }
    i
}

/// The port's inputs the model sees delayed (`brake_port.p`, `brake_port.q`).
const PORT_INPUTS: [usize; 2] = [position(&Inputs::VRS, vr::BRAKE_PORT_P), position(&Inputs::VRS, vr::BRAKE_PORT_Q)];
/// The rig's piston force (`F_load`).
const F_LOAD: usize = position(&Inputs::VRS, vr::F_LOAD);
/// The port's output the importer sees delayed (`brake_port.c`).
const PORT_OUTPUTS: [usize; 1] = [position(&Outputs::VRS, vr::BRAKE_PORT_C)];

impl Model for Valve {
    type Params = Parameters;
    type Inputs = Inputs;
    type Outputs = Outputs;

    fn new(params: Parameters) -> Result<Valve, ModelError> {
        Valve::new(params)
    }
    fn params(&self) -> &Parameters {
        &self.params
    }
    /// The valve type and the segment counts set the state vector's layout and the
    /// equations' structure: they cannot change during a simulation. The regularisation
    /// scale carries over.
    fn retune(&self, params: Parameters) -> Result<Valve, ModelError> {
        let old = &self.params;
        if params.valve != old.valve
            || params.load != old.load
            || params.brake_line.segments != old.brake_line.segments
            || params.return_line.segments != old.return_line.segments
        {
            return Err(ModelError(
                "the valve type, the load and the segment counts cannot change during a simulation".into(),
            ));
        }
        let mut valve = Valve::new(params)?;
        valve.smoothing = self.smoothing;
        Ok(valve)
    }
    /// The rig reads `F_load` and not the port's inputs; the port the other way round.
    fn reads_input(&self, i: usize) -> bool {
        match i {
            F_LOAD => !self.port,
            i if PORT_INPUTS.contains(&i) => self.port,
            _ => true,
        }
    }
    /// With the importer's brake on the port, the brake line's wave delay: the model sees
    /// the brake's `brake_port.p` and `brake_port.q` `T` late, and the importer the wave
    /// `brake_port.c` `T` after the valve end sent it.
    fn delay(&self) -> Option<Delay> {
        self.port.then_some(Delay {
            time: self.transmission_line.delay,
            inputs: &PORT_INPUTS,
            outputs: &PORT_OUTPUTS,
            what: "the brake line as a transmission line (load = port) with the wave delay brake_port.T",
            remedy: "take communication steps of at most brake_port.T, or lengthen the line (brake_line.L)",
        })
    }
    /// Before the first sample the brake rests at the valve's port pressure, taking no flow.
    fn steady_delayed_inputs(&self, x: &[f64], u: &Inputs) -> Inputs {
        Inputs { brake_port_p: x[self.layout.brake_p], brake_port_q: 0.0, ..*u }
    }
    fn dim(&self) -> usize {
        self.layout.dim
    }
    fn derivatives(&self, x: &[f64], u: &Inputs, dx: &mut [f64]) {
        Valve::derivatives(self, x, u, dx)
    }
    fn outputs(&self, x: &[f64], u: &Inputs) -> Outputs {
        Valve::outputs(self, x, u)
    }
    fn nominal(&self) -> Vec<f64> {
        Valve::nominal(self)
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        Valve::jacobian_pattern(self)
    }
    /// With the importer's brake on the port: the steady state with the brake at rest,
    /// taking no flow from the line.
    fn equilibrium(&self, u: &Inputs) -> Result<Vec<f64>, ModelError> {
        if self.port {
            let mut at_rest = self.clone();
            at_rest.transmission_line.at_rest = true;
            return Valve::equilibrium(&at_rest, u);
        }
        Valve::equilibrium(self, u)
    }
    fn solver_settings(&self) -> SolverSettings {
        let s = &self.params.solver;
        SolverSettings {
            rtol: s.rtol,
            max_steps: s.max_steps.max(1) as u64,
            land_on_communication_points: s.communication_points == CommunicationPoints::Land,
        }
    }
    /// Beyond the rated current the torque motor saturates (the model departs from the
    /// linear Eq 1 there).
    fn input_warning(&self, u: &Inputs) -> Option<String> {
        let i_max = self.params.torque_motor.i_max;
        (u.current.abs() > i_max).then(|| {
            format!(
                "current = {} A exceeds the rated current torque_motor.i_max = {i_max} A: the torque motor saturates",
                u.current
            )
        })
    }
}

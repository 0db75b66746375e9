//! The layer's behaviour on a toy model that fails where told to, independent of any
//! physics: `x' = u`, one input, one output, one parameter `limit`: a step past
//! `t = limit` fails half way.

use super::*;

/// A Real variable of the toy model: no unit, nominal, description or dependencies.
const fn real(
    index: u32,
    name: &'static str,
    causality: Causality,
    variability: Variability,
    bounds: [Option<f64>; 3],
) -> VariableInfo {
    let [start, min, max] = bounds;
    VariableInfo {
        index,
        name,
        vr: index - 1,
        base: BaseType::Real,
        type_name: "Real",
        causality,
        variability,
        unit: None,
        display_unit: None,
        start,
        min,
        max,
        nominal: None,
        description: "",
        source: None,
        depends_on: &[],
        derivative: None,
    }
}

const VARS: &[VariableInfo] = &[
    real(1, "u", Causality::Input, Variability::Continuous, [Some(0.0), Some(-1.0), Some(1.0)]),
    real(2, "x", Causality::Output, Variability::Continuous, [None, None, None]),
    real(3, "limit", Causality::Parameter, Variability::Fixed, [Some(1.0), Some(0.0), None]),
];

#[derive(Clone)]
struct Toy {
    t: f64,
    x: f64,
    u: f64,
    limit: f64,
    initialized: Option<Interface>,
}

impl FmuModel for Toy {
    const MODEL_IDENTIFIER: &'static str = "Toy";
    const GUID: &'static str = "{toy}";
    const STATES: usize = 1;
    fn variables() -> &'static [VariableInfo] {
        VARS
    }
    fn variable(base: BaseType, vr: u32) -> Option<&'static VariableInfo> {
        VARS.iter().find(|v| v.base == base && v.vr == vr)
    }
    fn new() -> Self {
        Toy { t: 0.0, x: 0.0, u: 0.0, limit: 1.0, initialized: None }
    }
    fn set_start_time(&mut self, t0: f64) {
        self.t = t0;
    }
    /// The model checks its parameters' bounds, as a real one does when it is built.
    fn initialize(&mut self, interface: Interface) -> Result<(), String> {
        VARS[2].check_bounds(self.limit)?;
        self.initialized = Some(interface);
        Ok(())
    }
    fn interface(&self) -> Option<Interface> {
        self.initialized
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn do_step(&mut self, t_end: f64) -> Result<(), Failure> {
        if t_end > self.limit {
            let reached = 0.5 * (self.t + t_end);
            self.x += self.u * (reached - self.t);
            self.t = reached;
            let error = crate::simulation::SimError::new(
                crate::simulation::Cause::Solver(crate::solver::SolverError::StepSizeUnderflow {
                    t: reached,
                    h: 1e-20,
                }),
                reached,
            );
            return Err(Failure::Stopped { error, advice: None });
        }
        self.x += self.u * (t_end - self.t);
        self.t = t_end;
        Ok(())
    }
    fn set_time(&mut self, t: f64) -> Result<(), String> {
        self.t = t;
        Ok(())
    }
    fn continuous_states(&mut self, x: &mut [f64]) -> Result<(), String> {
        x[0] = self.x;
        Ok(())
    }
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.x = x[0];
        Ok(())
    }
    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        dx[0] = self.u;
        Ok(())
    }
    fn nominals(&self, nominal: &mut [f64]) {
        nominal[0] = 1.0;
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String> {
        for (&vr, v) in vrs.iter().zip(values) {
            *v = [self.u, self.x, self.limit][vr as usize];
        }
        Ok(())
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        for (&vr, &v) in vrs.iter().zip(values) {
            *[&mut self.u, &mut self.x, &mut self.limit][vr as usize] = v;
        }
        Ok(())
    }
    fn get_integer(&mut self, _: &[u32], _: &mut [i32]) -> Result<(), String> {
        Err("none".into())
    }
    fn set_integer(&mut self, _: &[u32], _: &[i32]) -> Result<(), String> {
        Err("none".into())
    }
    fn get_boolean(&mut self, _: &[u32], _: &mut [bool]) -> Result<(), String> {
        Err("none".into())
    }
    fn set_boolean(&mut self, _: &[u32], _: &[bool]) -> Result<(), String> {
        Err("none".into())
    }
    fn set_input_derivatives(&mut self, _: &[u32], _: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn get_output_derivatives(&mut self, _: &[u32], values: &mut [f64]) -> Result<(), String> {
        values.fill(self.u);
        Ok(())
    }
    fn directional_derivative(&mut self, _: &[u32], _: &[u32], _: &[f64], out: &mut [f64]) -> Result<(), String> {
        out.fill(0.0);
        Ok(())
    }
    fn encode(&self, out: &mut Vec<u8>) {
        for v in [self.t, self.x, self.u, self.limit] {
            out.put_f64(v);
        }
        out.put_u8(match self.initialized {
            None => 0,
            Some(Interface::CoSimulation) => 1,
            Some(Interface::ModelExchange) => 2,
        });
    }
    fn decode(bytes: &[u8]) -> Result<Self, String> {
        let mut r = Reader::new(bytes);
        let (t, x, u, limit) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?);
        let initialized = match r.u8()? {
            0 => None,
            1 => Some(Interface::CoSimulation),
            _ => Some(Interface::ModelExchange),
        };
        let toy = Toy { t, x, u, limit, initialized };
        r.finish()?;
        Ok(toy)
    }
}

fn instance(interface: Interface) -> Instance<Toy> {
    Instance::<Toy>::new(Logger::new(None, std::ptr::null_mut(), "toy", false), interface)
}

fn initialized() -> Instance<Toy> {
    let mut inst = instance(Interface::CoSimulation);
    assert_eq!(inst.run(Call::EnterInitializationMode, |i| i.enter_initialization_mode()), OK);
    assert_eq!(inst.run(Call::ExitInitializationMode, |i| i.exit_initialization_mode()), OK);
    inst
}

#[test]
fn failed_step_is_a_discard_at_the_last_good_time() {
    let mut inst = initialized();
    assert_eq!(inst.run(Call::SetReal, |i| i.set_real(&[0], &[0.5])), OK);
    assert_eq!(inst.run(Call::DoStep, |i| i.do_step(0.0, 0.8)), OK);
    let before = inst.snapshot();
    assert_eq!(inst.run(Call::DoStep, |i| i.do_step(0.8, 0.4)), DISCARD);
    assert_eq!(inst.state(), State::StepFailed);
    let (mut t, mut terminated) = (0.0, false);
    assert_eq!(
        inst.run(Call::GetRealStatus, |i| i.real_status(sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut t)),
        OK
    );
    assert_eq!(
        inst.run(Call::GetBooleanStatus, |i| i.boolean_status(sys::fmi2StatusKind_fmi2Terminated, &mut terminated)),
        OK
    );
    assert_eq!((t, terminated), (1.0, true));
    assert_eq!(inst.run(Call::DoStep, |i| i.do_step(1.0, 0.1)), ERROR, "no step after a failed one");
    let mut x = [0.0];
    assert_eq!(inst.run(Call::GetReal, |i| i.get_real(&[1], &mut x)), OK, "values stay readable");
    assert_eq!(x[0], 0.5);
    // Back to the state before the failure, with a smaller step.
    assert_eq!(inst.run(Call::SetFMUstate, |i| i.restore(&before)), OK);
    assert_eq!(inst.state(), State::StepComplete);
    assert_eq!(inst.run(Call::DoStep, |i| i.do_step(0.8, 0.2)), OK);
    assert_eq!(inst.run(Call::Terminate, |i| i.terminate()), OK);
}

#[test]
fn parameter_bounds_are_checked_when_initialization_ends() {
    let mut inst = instance(Interface::CoSimulation);
    assert_eq!(inst.run(Call::EnterInitializationMode, |i| i.enter_initialization_mode()), OK);
    assert_eq!(inst.run(Call::SetReal, |i| i.set_real(&[2], &[-1.0])), OK);
    let e = inst.exit_initialization_mode().unwrap_err();
    assert_eq!(e, "limit = -1 is outside [0, inf]");
    assert_eq!(inst.state(), State::InitializationMode, "the importer may correct it");
}

#[test]
fn serialized_states_no_instance_can_be_in_are_refused() {
    let inst = initialized();
    let good = inst.snapshot();
    let forge = |state: State, initialized: bool| {
        let mut s = good.clone();
        s.state = state;
        s.model.initialized = initialized.then_some(Interface::CoSimulation);
        Snapshot::<Toy>::deserialize(&s.serialize()).map(|s| s.state)
    };
    for state in [State::StepInProgress, State::StepCanceled, State::Fatal] {
        assert!(forge(state, true).unwrap_err().contains("no FMU state is taken"), "{state}");
    }
    assert!(forge(State::StepComplete, false).unwrap_err().contains("inconsistent"));
    assert!(forge(State::Instantiated, true).unwrap_err().contains("inconsistent"));
    assert!(forge(State::EventMode, true).unwrap_err().contains("inconsistent"), "a co-simulation model in Event Mode");
    for (state, initialized) in
        [(State::Instantiated, false), (State::Terminated, true), (State::Error, true), (State::Error, false)]
    {
        assert!(forge(state, initialized).is_ok(), "{state}");
    }
}

#[test]
fn serialized_snapshot_round_trips() {
    let mut inst = initialized();
    assert_eq!(inst.run(Call::SetReal, |i| i.set_real(&[0], &[0.25])), OK);
    assert_eq!(inst.run(Call::DoStep, |i| i.do_step(0.0, 0.5)), OK);
    let bytes = inst.snapshot().serialize();
    let back = Snapshot::<Toy>::deserialize(&bytes).unwrap();
    assert_eq!(back.serialize(), bytes);
    let mut bad = bytes.clone();
    bad.truncate(bytes.len() - 1);
    assert!(Snapshot::<Toy>::deserialize(&bad).is_err());
}

#[test]
fn model_exchange_runs_through_its_modes() {
    let mut inst = instance(Interface::ModelExchange);
    assert_eq!(inst.run(Call::EnterInitializationMode, |i| i.enter_initialization_mode()), OK);
    assert_eq!(inst.run(Call::ExitInitializationMode, |i| i.exit_initialization_mode()), OK);
    assert_eq!(inst.state(), State::EventMode);
    assert_eq!(inst.run(Call::DoStep, |i| i.do_step(0.0, 0.1)), ERROR, "no co-simulation step in Model Exchange");
    assert_eq!(inst.run(Call::SetContinuousStates, |i| i.set_continuous_states(&[1.0])), ERROR, "not in Event Mode");
    assert_eq!(inst.run(Call::EnterContinuousTimeMode, |i| i.enter_continuous_time_mode()), OK);
    assert_eq!(inst.run(Call::SetReal, |i| i.set_real(&[0], &[0.5])), OK, "inputs in Continuous-Time Mode");
    assert_eq!(inst.run(Call::SetReal, |i| i.set_real(&[2], &[2.0])), ERROR, "no parameter in Continuous-Time Mode");
    assert_eq!(inst.run(Call::SetTime, |i| i.set_time(0.25)), OK);
    assert_eq!(inst.run(Call::SetContinuousStates, |i| i.set_continuous_states(&[3.0])), OK);
    assert_eq!(inst.run(Call::SetContinuousStates, |i| i.set_continuous_states(&[f64::NAN])), ERROR);
    assert_eq!(inst.run(Call::SetContinuousStates, |i| i.set_continuous_states(&[1.0, 2.0])), ERROR, "nx");
    let mut dx = [0.0];
    assert_eq!(inst.run(Call::GetDerivatives, |i| i.get_derivatives(&mut dx)), OK);
    assert_eq!(dx, [0.5]);
    let mut x = [0.0];
    assert_eq!(inst.run(Call::GetContinuousStates, |i| i.get_continuous_states(&mut x)), OK);
    assert_eq!(x, [3.0], "the state set, unchanged by the failed calls");
    assert_eq!(inst.run(Call::GetEventIndicators, |i| i.get_event_indicators(&mut [])), OK);
    assert_eq!(inst.run(Call::GetEventIndicators, |i| i.get_event_indicators(&mut [0.0])), ERROR);
    let snapshot = inst.snapshot();
    let mut cs = initialized();
    assert_eq!(cs.run(Call::SetFMUstate, |i| i.restore(&snapshot)), ERROR, "a Model Exchange state in co-simulation");
    assert_eq!(inst.run(Call::EnterEventMode, |i| i.enter_event_mode()), OK);
    assert_eq!(inst.run(Call::Terminate, |i| i.terminate()), OK);
}

//! An FMI 2.0 co-simulation FMU as `cosim/master.py`'s `Slave` sees it: imported by the `fmi`
//! crate (unzipped once, its model description parsed, its binary loaded), instantiated any
//! number of times, its variables by name. The calls go through the crate's raw binding of
//! the loaded binary, the functions of the standard one for one, as fmpy's `FMU2Slave` makes
//! them: the crate's instance API has no `fmi2SetRealInputDerivatives`, which the master's
//! coupling needs, and does not give out the instance handle to call it beside the API.
//!
//! The FMUs' messages reach the `fmi` crate's logger, which forwards them to the `log`
//! facade; [`Messages`] collects them as "instance: message", the master's form.

use std::collections::HashMap;
use std::ffi::CString;
use std::path::Path;
use std::sync::Mutex;

use fmi::fmi2::binding::{self, Fmi2Binding};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::schema::ScalarVariableElement;
use fmi::fmi2::CallbackFunctions;
use fmi::traits::FmiImport;

/// The FMUs' log messages since the last [`Messages::take`], in the order they came.
pub struct Messages;

static MESSAGES: Mutex<Vec<String>> = Mutex::new(Vec::new());

impl log::Log for Messages {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        if record.module_path() == Some("logger") {
            MESSAGES.lock().unwrap_or_else(|e| e.into_inner()).push(format!("{}: {}", record.target(), record.args()));
        }
    }
    fn flush(&self) {}
}

impl Messages {
    /// Installs the collector as the process's logger (once; later calls do nothing).
    pub fn install() {
        if log::set_logger(&Messages).is_ok() {
            log::set_max_level(log::LevelFilter::Trace);
        }
    }
    /// The messages collected so far, removed.
    pub fn take() -> Vec<String> {
        std::mem::take(&mut *MESSAGES.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

/// A variable of the model description: value reference, whether it is a Real (else set
/// as an Integer: Integer, Enumeration, as fmpy's `setInteger`), its start value if a Real.
#[derive(Clone, Copy, Debug)]
pub struct Variable {
    pub vr: u32,
    pub real: bool,
    pub start: Option<f64>,
}

/// An imported FMU: its files, its binary loaded, its variables.
pub struct Fmu {
    import: Fmi2Import,
    binding: Fmi2Binding,
    guid: CString,
    resources: CString,
    variables: HashMap<String, Variable>,
}

impl Fmu {
    /// Imports the .fmu file at `path` (unzipped to a temporary directory that lives as long
    /// as this value).
    pub fn load(path: &Path) -> Result<Fmu, String> {
        let what = |e: fmi::Error| format!("{}: {e}", path.display());
        let import: Fmi2Import = fmi::import::from_path(path).map_err(what)?;
        let md = import.model_description();
        let cs = md.co_simulation.as_ref().ok_or_else(|| format!("{}: no co-simulation interface", path.display()))?;
        let binding = import.binding(&cs.model_identifier).map_err(what)?;
        let variables = md
            .model_variables
            .variables
            .iter()
            .map(|v| {
                let (real, start) = match &v.elem {
                    ScalarVariableElement::Real(r) => (true, r.start),
                    _ => (false, None),
                };
                (v.name.clone(), Variable { vr: v.value_reference, real, start })
            })
            .collect();
        let guid = CString::new(md.guid.as_str()).map_err(|e| e.to_string())?;
        let resources = CString::new(import.canonical_resource_path_string()).map_err(|e| e.to_string())?;
        Ok(Fmu { import, binding, guid, resources, variables })
    }

    /// The variable `name`, or an error naming it and the FMU.
    pub fn variable(&self, name: &str) -> Result<Variable, String> {
        self.variables
            .get(name)
            .copied()
            .ok_or_else(|| format!("{} has no variable {name:?}", self.import.model_description().model_name))
    }

    /// A new co-simulation instance `name` (not visible, logging off: fmpy's defaults).
    pub fn instantiate(&self, name: &str) -> Result<Instance<'_>, String> {
        let callbacks = Box::<CallbackFunctions>::default();
        let cname = CString::new(name).map_err(|e| e.to_string())?;
        let component = unsafe {
            self.binding.fmi2Instantiate(
                cname.as_ptr(),
                binding::fmi2Type_fmi2CoSimulation,
                self.guid.as_ptr(),
                self.resources.as_ptr(),
                &*callbacks as *const CallbackFunctions as _,
                0,
                0,
            )
        };
        if component.is_null() {
            return Err(format!("fmi2Instantiate of {name} failed"));
        }
        Ok(Instance { fmu: self, component, _callbacks: callbacks, name: name.to_string() })
    }
}

/// One instance of an [`Fmu`]; terminated (whatever that returns, as the master's `free`)
/// and freed when dropped.
pub struct Instance<'a> {
    pub fmu: &'a Fmu,
    component: binding::fmi2Component,
    _callbacks: Box<CallbackFunctions>,
    pub name: String,
}

const STATUS: [&str; 6] = ["ok", "warning", "discard", "error", "fatal", "pending"];

impl Instance<'_> {
    /// OK and Warning pass, as fmpy lets them; anything else is an error naming the call.
    fn check(&mut self, call: &str, status: binding::fmi2Status) -> Result<(), String> {
        if status <= binding::fmi2Status_fmi2Warning {
            return Ok(());
        }
        let text = STATUS.get(status as usize).copied().unwrap_or("unknown");
        Err(format!("{call} of {} failed with status {status} ({text})", self.name))
    }

    pub fn setup_experiment(&mut self, start: f64) -> Result<(), String> {
        let s = unsafe { self.fmu.binding.fmi2SetupExperiment(self.component, 0, 0.0, start, 0, 0.0) };
        self.check("fmi2SetupExperiment", s)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), String> {
        let s = unsafe { self.fmu.binding.fmi2EnterInitializationMode(self.component) };
        self.check("fmi2EnterInitializationMode", s)
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), String> {
        let s = unsafe { self.fmu.binding.fmi2ExitInitializationMode(self.component) };
        self.check("fmi2ExitInitializationMode", s)
    }

    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), String> {
        assert_eq!(vr.len(), values.len());
        let s = unsafe { self.fmu.binding.fmi2SetReal(self.component, vr.as_ptr(), vr.len(), values.as_ptr()) };
        self.check("fmi2SetReal", s)
    }

    pub fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), String> {
        assert_eq!(vr.len(), values.len());
        let s = unsafe { self.fmu.binding.fmi2SetInteger(self.component, vr.as_ptr(), vr.len(), values.as_ptr()) };
        self.check("fmi2SetInteger", s)
    }

    pub fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), String> {
        assert_eq!(vr.len(), values.len());
        let s = unsafe { self.fmu.binding.fmi2GetReal(self.component, vr.as_ptr(), vr.len(), values.as_mut_ptr()) };
        self.check("fmi2GetReal", s)
    }

    /// The first derivative of the Real input `vr` for the next step.
    pub fn set_real_input_derivative(&mut self, vr: u32, value: f64) -> Result<(), String> {
        let s = unsafe { self.fmu.binding.fmi2SetRealInputDerivatives(self.component, &vr, 1, &1, &value) };
        self.check("fmi2SetRealInputDerivatives", s)
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let s = unsafe { self.fmu.binding.fmi2DoStep(self.component, t, h, 1) };
        self.check("fmi2DoStep", s)
    }

    /// Named parameters or inputs of any Real or Integer-like type: the Reals in one
    /// fmi2SetReal, then the others in one fmi2SetInteger (`Slave.set_values`).
    pub fn set_values<'n>(&mut self, values: impl IntoIterator<Item = (&'n str, f64)>) -> Result<(), String> {
        let (mut reals, mut ints) = ((Vec::new(), Vec::new()), (Vec::new(), Vec::new()));
        for (name, value) in values {
            let v = self.fmu.variable(name)?;
            if v.real {
                reals.0.push(v.vr);
                reals.1.push(value);
            } else {
                ints.0.push(v.vr);
                ints.1.push(value as i32);
            }
        }
        if !reals.0.is_empty() {
            self.set_real(&reals.0, &reals.1)?;
        }
        if !ints.0.is_empty() {
            self.set_integer(&ints.0, &ints.1)?;
        }
        Ok(())
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe {
            self.fmu.binding.fmi2Terminate(self.component);
            self.fmu.binding.fmi2FreeInstance(self.component);
        }
    }
}

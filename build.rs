//! Generates the FMU's interface from its one source,
//! `modelDescription/BrakePressureServoValve.xml` (format in its header comment):
//!
//! - `OUT_DIR/variables.rs`: `Inputs`, `Outputs`, `Parameters` (one nested struct per
//!   component), enumerations, value references, the variable table, accessors by value
//!   reference, `GUID`, `MODEL_DESCRIPTION_XML`, `DOCUMENTATION_HTML`;
//! - `OUT_DIR/modelDescription.xml`: the FMI 2.0 model description;
//! - `OUT_DIR/index.html`: the FMU's `documentation/index.html`.
//!
//! A malformed source (duplicate name, unknown unit, start outside its bounds, parameter
//! without source, ...) fails the build with a message naming the line.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[path = "build/parse.rs"]
mod parse;
#[path = "build/rust_code.rs"]
mod rust_code;
#[path = "build/units.rs"]
mod units;
#[path = "build/xml.rs"]
mod xml;

use parse::*;
use rust_code::*;
use units::*;
use xml::*;

const SOURCE: &str = "modelDescription/BrakePressureServoValve.xml";
const GENERATION_TOOL: &str = "brake-pressure-servo-valve build.rs";

fn main() {
    println!("cargo:rerun-if-changed={SOURCE}");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=build");
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let text =
        std::fs::read_to_string(manifest.join(SOURCE)).unwrap_or_else(|e| fail(&format!("cannot read {SOURCE}: {e}")));
    let mut model = parse(&text).unwrap_or_else(|e| fail(&e));
    println!("cargo:rerun-if-env-changed={VALVE_DEFAULT}");
    if let Ok(item) = std::env::var(VALVE_DEFAULT) {
        default_valve(&mut model, &item).unwrap_or_else(|e| fail(&e));
    }
    let guid = guid(&model);
    let xml = model_description(&model, &guid);
    let html = documentation(&model, &guid);
    write(&out.join("modelDescription.xml"), &xml);
    write(&out.join("index.html"), &html);
    write(&out.join("variables.rs"), &rust_code(&model, &guid));
}

/// Environment variable naming the item of `valve` that is the start value instead of the
/// model description's (`prototype`): the FMI Cross-Check folder holds one FMU per valve,
/// because its format carries no parameter values (`cargo xtask compat`). The start value
/// is part of the interface, so the GUID differs from the default build's.
const VALVE_DEFAULT: &str = "BPSV_VALVE";

/// Sets the start of the enumeration `valve` to its item named `item`.
fn default_valve(model: &mut Model, item: &str) -> Result<(), String> {
    let (types, variables) = (&model.types, &mut model.variables);
    let valve = variables.iter_mut().find(|v| v.name == "valve").ok_or("no variable `valve`")?;
    let ty = valve.declared_type.map(|t| &types[t]).ok_or("`valve` has no declared type")?;
    let found = ty.items.iter().find(|i| i.name == item);
    let value = found.map(|i| i.value).ok_or_else(|| {
        let names: Vec<&str> = ty.items.iter().map(|i| i.name.as_str()).collect();
        format!("{VALVE_DEFAULT}={item}: `valve` has the items {}", names.join(", "))
    })?;
    valve.start = Some(f64::from(value));
    Ok(())
}

fn fail(message: &str) -> ! {
    // `cargo:warning` shows the message even when the build output is filtered.
    for line in message.lines() {
        println!("cargo:warning={SOURCE}: {line}");
    }
    eprintln!("error: {SOURCE}: {message}");
    std::process::exit(1);
}

fn write(path: &Path, contents: &str) {
    // Leave an unchanged file alone so that nothing downstream rebuilds for nothing.
    if std::fs::read_to_string(path).ok().as_deref() != Some(contents) {
        std::fs::write(path, contents).unwrap_or_else(|e| fail(&format!("cannot write {}: {e}", path.display())));
    }
}

// ---------------------------------------------------------------------------------------
// Source model
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Type {
    Real,
    Integer,
    Boolean,
    Enumeration,
}

impl Type {
    fn name(self) -> &'static str {
        match self {
            Type::Real => "Real",
            Type::Integer => "Integer",
            Type::Boolean => "Boolean",
            Type::Enumeration => "Enumeration",
        }
    }
    /// The FMI get/set functions a variable of this type goes through, which also
    /// selects its value-reference space (Enumerations use the Integer functions).
    fn base(self) -> Type {
        match self {
            Type::Enumeration => Type::Integer,
            t => t,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Causality {
    Parameter,
    Input,
    Output,
    /// States and state derivatives (declared by `<State>`, not by `<Variable>`).
    Local,
}

impl Causality {
    fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

struct Item {
    name: String,
    value: i32,
    description: String,
}

struct EnumType {
    name: String,
    description: String,
    items: Vec<Item>,
}

impl EnumType {
    fn min(&self) -> i32 {
        self.items.iter().map(|i| i.value).min().unwrap_or(0)
    }
    fn max(&self) -> i32 {
        self.items.iter().map(|i| i.value).max().unwrap_or(0)
    }
}

struct Variable {
    line: usize,
    name: String,
    ty: Type,
    declared_type: Option<usize>,
    causality: Causality,
    variability: &'static str,
    unit: Option<String>,
    display_unit: Option<String>,
    start: Option<f64>,
    min: Option<f64>,
    max: Option<f64>,
    nominal: Option<f64>,
    description: String,
    source: Option<String>,
    depends_on: Vec<usize>,
    /// Value reference: the position in the source, unique over all types.
    vr: u32,
    /// States and their derivatives: the `<State>` (index into `Model::states`) and the
    /// element of its array (0 for a single state).
    state: Option<(usize, usize)>,
    /// A state derivative: the index of its state in `Model::variables`.
    derivative_of: Option<usize>,
}

impl Variable {
    /// `torque_motor.Kt` -> (Some("torque_motor"), "Kt").
    fn split(&self) -> (Option<&str>, &str) {
        match self.name.split_once('.') {
            Some((c, f)) => (Some(c), f),
            None => (None, &self.name),
        }
    }
    /// `torque_motor.Kt` -> `TORQUE_MOTOR_KT`, `der(brake_line.p[3])` -> `DER_BRAKE_LINE_P_3`.
    fn const_name(&self) -> String {
        self.name.replace("der(", "der_").replace(['.', '['], "_").replace([']', ')'], "").to_uppercase()
    }
    fn is_state(&self) -> bool {
        self.state.is_some() && self.derivative_of.is_none()
    }
    fn rust_type(&self, model: &Model) -> String {
        match self.ty {
            Type::Real => "f64".into(),
            Type::Integer => "i32".into(),
            Type::Boolean => "bool".into(),
            Type::Enumeration => camel(&model.types[self.declared_type.unwrap_or(0)].name),
        }
    }
}

struct DefaultExperiment {
    start: f64,
    stop: f64,
    tolerance: f64,
    step: f64,
}

struct DisplayUnitDef {
    unit: String,
    name: String,
    factor: f64,
    offset: f64,
}

/// A `<State>`: one continuous state, or an array of them sized for the largest model.
struct StateDecl {
    line: usize,
    name: String,
    unit: String,
    derivative_unit: String,
    nominal: f64,
    description: String,
    /// Where it lives in the model's state vector (`THETA`, `brake_p`, ...).
    layout: String,
    /// Arrays: number of elements and index of the first.
    array: Option<(usize, usize)>,
}

impl StateDecl {
    fn len(&self) -> usize {
        self.array.map_or(1, |(count, _)| count)
    }
    /// The FMI name of element `k` (from 0): `spool.x`, `brake_line.q[1]`.
    fn element_name(&self, k: usize) -> String {
        match self.array {
            None => self.name.clone(),
            Some((_, first)) => format!("{}[{}]", self.name, first + k),
        }
    }
    /// The first and last element names, for documentation.
    fn range_name(&self) -> String {
        match self.array {
            None => self.name.clone(),
            Some((count, first)) => format!("{}[{first}..{}]", self.name, first + count - 1),
        }
    }
}

struct Model {
    name: String,
    identifier: String,
    version: String,
    description: String,
    experiment: DefaultExperiment,
    types: Vec<EnumType>,
    variables: Vec<Variable>,
    states: Vec<StateDecl>,
    /// unit -> display units used with it (name, factor, offset), both as FMI defines them.
    units: UnitTable,
}

/// Unit name -> its dimensions and its display units (name -> factor, offset).
type UnitTable = BTreeMap<String, (Dims, BTreeMap<String, (f64, f64)>)>;

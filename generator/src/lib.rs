//! The generator of the FMU's interface from its one source,
//! `modelDescription/BrakePressureServoValve.xml` (format in its header comment):
//!
//! - `variables.rs`: `Inputs`, `Outputs`, `Parameters` (one nested struct per component),
//!   enumerations, value references, the variable table, accessors by value reference, the
//!   state table, `GUID`, `MODEL_DESCRIPTION_XML`, `DOCUMENTATION_HTML`;
//! - `modelDescription.xml`: the FMI 2.0 model description;
//! - `modelDescription3.xml`: the FMI 3.0 model description ([`xml3`], the same binary);
//! - `index.html`: the FMU's `documentation/index.html`;
//! - `terminalsAndIcons.xml`: the FMU's terminals ([`terminals`]), where the source has them.
//!
//! A malformed source (duplicate name, unknown unit, start outside its bounds, parameter
//! without source, ...) is refused with a message naming the line. The crate's build script
//! (`build.rs` of the FMU) calls [`generate`]; its parts: [`parse`] (the source and its
//! checks), [`units`] (unit strings), [`xml`] (GUID, model description, documentation),
//! [`rust_code`] (the Rust tables).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

pub mod parse;
pub mod rust_code;
pub mod states;
pub mod terminals;
pub mod units;
pub mod xml;
pub mod xml3;

use parse::*;
use rust_code::*;
use states::*;
use terminals::*;
use units::*;
use xml::*;
use xml3::*;

/// Where a model description comes from: its source file, relative to the model's crate
/// (for messages and the generated code's header), and the `generationTool` it names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Origin<'a> {
    /// Path of the source, relative to the model's crate.
    pub source: &'a str,
    /// The model description's `generationTool`.
    pub tool: &'a str,
}

/// The valve's source (the workspace's root crate).
pub const VALVE: Origin<'static> =
    Origin { source: "modelDescription/BrakePressureServoValve.xml", tool: "brake-pressure-servo-valve build.rs" };
/// Path of the valve's source, relative to its crate.
pub const SOURCE: &str = VALVE.source;

/// Environment variable naming the item of `valve` that is the start value instead of the
/// model description's (`prototype`): the FMI Cross-Check folder holds one FMU per valve,
/// because its format carries no parameter values (`cargo xtask compat`). The start value
/// is part of the interface, so the GUID differs from the default build's.
pub const VALVE_DEFAULT: &str = "BPSV_VALVE";

/// What the generator writes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Generated {
    /// The GUID, a hash of the interface.
    pub guid: String,
    /// The FMI 2.0 `modelDescription.xml`.
    pub model_description: String,
    /// The FMI 3.0 `modelDescription.xml`.
    pub model_description3: String,
    /// The FMU's `documentation/index.html`.
    pub documentation: String,
    /// `terminalsAndIcons/terminalsAndIcons.xml`, where the source declares terminals.
    pub terminals_and_icons: Option<String>,
    /// `variables.rs`, included by the FMU's `src/interface.rs`.
    pub rust_code: String,
}

/// Everything generated from the valve's source `text`, with the start of `valve` set to the
/// item `valve_default` if given (see [`VALVE_DEFAULT`]).
pub fn generate(text: &str, valve_default: Option<&str>) -> Result<Generated, String> {
    generate_from(text, VALVE, valve_default)
}

/// Everything generated from the source `text` of `origin`, with the start of `valve` set
/// to the item `valve_default` if given (a model with a `valve` enumeration).
pub fn generate_from(text: &str, origin: Origin<'_>, valve_default: Option<&str>) -> Result<Generated, String> {
    let mut model = parse(text)?;
    model.source = origin.source.to_string();
    model.tool = origin.tool.to_string();
    if let Some(item) = valve_default {
        default_valve(&mut model, item)?;
    }
    let guid = guid(&model);
    Ok(Generated {
        model_description: model_description(&model, &guid),
        model_description3: model_description3(&model, &guid),
        documentation: documentation(&model, &guid),
        terminals_and_icons: terminals_and_icons(&model.terminals),
        rust_code: rust_code(&model, &guid)?,
        guid,
    })
}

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
    /// A constant the model computes from its parameters (initial="calculated"), read
    /// like an output; a field of the `Outputs` struct.
    CalculatedParameter,
    /// States and state derivatives (declared by `<State>`, not by `<Variable>`).
    Local,
}

impl Causality {
    /// Computed by the model (an output or a calculated parameter): no start value, a
    /// field of `Outputs`.
    fn is_computed(self) -> bool {
        matches!(self, Causality::Output | Causality::CalculatedParameter)
    }
    fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::CalculatedParameter => "calculatedParameter",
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
    /// The Rust field of an input or output: `brake_port.q` -> `brake_port_q`.
    fn field(&self) -> String {
        self.name.replace('.', "_")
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
    /// The connectors (`<Terminals>`).
    terminals: Vec<Terminal>,
    /// unit -> display units used with it (name, factor, offset), both as FMI defines them.
    units: UnitTable,
    /// The source's path ([`Origin::source`]).
    source: String,
    /// The `generationTool` ([`Origin::tool`]).
    tool: String,
}

/// Unit name -> its dimensions and its display units (name -> factor, offset).
type UnitTable = BTreeMap<String, (Dims, BTreeMap<String, (f64, f64)>)>;

/// What a model crate's `build.rs` does: reads the source of `origin` (relative to the
/// crate), generates everything into `OUT_DIR` (`variables.rs`, `modelDescription.xml`,
/// `modelDescription3.xml`, `index.html`, `terminalsAndIcons.xml`, empty where the source
/// declares no terminal) and tells Cargo when to run again. A malformed source fails the
/// build with a message naming the line. `valve_default`: see [`generate_from`].
pub fn build_script(origin: Origin<'_>, valve_default: Option<&str>) {
    let source = origin.source;
    println!("cargo:rerun-if-changed={source}");
    println!("cargo:rerun-if-changed=build.rs");
    let fail = |message: &str| -> ! {
        // `cargo:warning` shows the message even when the build output is filtered.
        for line in message.lines() {
            println!("cargo:warning={source}: {line}");
        }
        eprintln!("error: {source}: {message}");
        std::process::exit(1);
    };
    let manifest = std::path::PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let text =
        std::fs::read_to_string(manifest.join(source)).unwrap_or_else(|e| fail(&format!("cannot read {source}: {e}")));
    let generated = generate_from(&text, origin, valve_default).unwrap_or_else(|e| fail(&e));
    let files = [
        ("modelDescription.xml", generated.model_description.as_str()),
        ("modelDescription3.xml", &generated.model_description3),
        ("index.html", &generated.documentation),
        ("variables.rs", &generated.rust_code),
        ("terminalsAndIcons.xml", generated.terminals_and_icons.as_deref().unwrap_or("")),
    ];
    for (name, contents) in files {
        let path = out.join(name);
        // Leave an unchanged file alone so that nothing downstream rebuilds for nothing.
        if std::fs::read_to_string(&path).ok().as_deref() != Some(contents) {
            std::fs::write(&path, contents).unwrap_or_else(|e| fail(&format!("cannot write {}: {e}", path.display())));
        }
    }
}

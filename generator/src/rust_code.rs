//! `variables.rs`: the Rust code generated from the model description. Part of the build script (`build.rs`).

use super::*;

// ---------------------------------------------------------------------------------------
// variables.rs
// ---------------------------------------------------------------------------------------

/// `torque_motor` -> `TorqueMotor`, `TSBPSV` -> `Tsbpsv`, `prototype` -> `Prototype`,
/// `ValveType` -> `ValveType`.
pub(crate) fn camel(s: &str) -> String {
    s.split('_')
        .filter(|p| !p.is_empty())
        .map(|p| {
            // An all-capitals part is an acronym and reads as a word; otherwise keep the
            // part's own capitals (`ValveType` stays `ValveType`).
            let acronym = p.chars().all(|ch| !ch.is_ascii_lowercase());
            let mut c = p.chars();
            let first = c.next().map(|f| f.to_ascii_uppercase()).into_iter();
            first.chain(c.map(|ch| if acronym { ch.to_ascii_lowercase() } else { ch })).collect::<String>()
        })
        .collect()
}

pub(crate) fn rust_f64(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains(['.', 'e']) {
        s
    } else {
        format!("{s}.0")
    }
}

pub(crate) fn rust_str(s: &str) -> String {
    format!("{s:?}")
}

pub(crate) fn doc(v: &Variable) -> String {
    let mut d = v.description.clone();
    if let Some(u) = &v.unit {
        let _ = write!(d, " [{u}]");
    }
    if let Some(s) = &v.source {
        let _ = write!(d, " ({s})");
    }
    d.replace("*/", "* /")
}

pub(crate) fn start_literal(v: &Variable, model: &Model) -> String {
    let s = v.start.unwrap_or(0.0);
    match v.ty {
        Type::Real => rust_f64(s),
        Type::Integer => format!("{}", s as i64),
        Type::Boolean => format!("{}", s != 0.0),
        Type::Enumeration => {
            let t = &model.types[v.declared_type.unwrap_or(0)];
            let item = t.items.iter().find(|i| i.value as f64 == s).unwrap_or(&t.items[0]);
            format!("{}::{}", camel(&t.name), camel(&item.name))
        }
    }
}

/// `StateGroup`, `StateVariable`, `STATES` and their lookups.
pub(crate) fn state_code(r: &mut String, model: &Model) -> Result<(), String> {
    let _ = writeln!(
        r,
        "/// Where a state variable lives in the model's state vector: the `layout` of its `<State>`\n\
         /// (a `model::Layout` constant for a single state, a line group for an array).\n\
         #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]\npub enum StateGroup {{"
    );
    for s in &model.states {
        let _ = writeln!(
            r,
            "    /// `{}` (`{}`): {}\n    {},",
            s.range_name(),
            s.layout,
            s.description.replace("*/", "* /"),
            camel(&s.layout)
        );
    }
    let _ = writeln!(
        r,
        "}}\n\n\
         /// A state variable and its derivative variable `der(name)`.\n\
         #[derive(Debug, Clone, Copy, PartialEq)]\n\
         pub struct StateVariable {{\n\
         \x20   /// FMI name (`spool.x`, `brake_line.p[3]`).\n    pub name: &'static str,\n\
         \x20   /// Value reference of the state.\n    pub vr: u32,\n\
         \x20   /// Value reference of `der(name)`.\n    pub derivative_vr: u32,\n\
         \x20   /// Where it lives in the model's state vector.\n    pub group: StateGroup,\n\
         \x20   /// Entry of the group, from 0 (`brake_line.q[1]` is entry 0 of `BrakeQ`).\n    pub element: usize,\n\
         \x20   /// Nominal value of the state.\n    pub nominal: f64,\n\
         }}\n"
    );
    let states: Vec<&Variable> = model.variables.iter().filter(|v| v.is_state()).collect();
    let _ = writeln!(r, "/// Every state variable, in value-reference order (states and derivatives each have\n/// consecutive value references).\npub static STATES: &[StateVariable] = &[");
    for v in &states {
        let (d, k) = v.state.unwrap_or_default();
        let derivative =
            model.variables.iter().find(|x| x.derivative_of.is_some_and(|s| model.variables[s].vr == v.vr));
        let derivative = derivative.ok_or_else(|| format!("{} has no derivative", v.name))?;
        let _ = writeln!(
            r,
            "    StateVariable {{ name: {}, vr: vr::{}, derivative_vr: vr::{}, group: StateGroup::{}, element: {k}, nominal: {} }},",
            rust_str(&v.name),
            v.const_name(),
            derivative.const_name(),
            camel(&model.states[d].layout),
            rust_f64(v.nominal.unwrap_or(1.0)),
        );
    }
    let _ = writeln!(r, "];\n");
    // Both kinds have consecutive value references in the same order (`parse` appends them
    // so), which the lookups rely on.
    let first = states.first().map_or(0, |v| v.vr);
    let derivatives: Vec<&Variable> = model.variables.iter().filter(|v| v.derivative_of.is_some()).collect();
    let first_derivative = derivatives.first().map_or(0, |v| v.vr);
    for (i, (v, d)) in states.iter().zip(&derivatives).enumerate() {
        let state_of_d = d.derivative_of.map(|s| model.variables[s].vr);
        if v.vr != first + i as u32 || d.vr != first_derivative + i as u32 || state_of_d != Some(v.vr) {
            return Err("states and their derivatives must have consecutive value references in the same order".into());
        }
    }
    let _ = writeln!(
        r,
        "/// The state variable with this value reference.\n\
         pub fn state(vr: u32) -> Option<&'static StateVariable> {{\n    STATES.get(usize::try_from(vr.checked_sub({first})?).ok()?)\n}}\n\n\
         /// The state variable whose derivative `der(name)` has this value reference.\n\
         pub fn state_of_derivative(vr: u32) -> Option<&'static StateVariable> {{\n    STATES.get(usize::try_from(vr.checked_sub({first_derivative})?).ok()?)\n}}\n"
    );
    Ok(())
}
pub(crate) fn rust_code(model: &Model, guid: &str) -> Result<String, String> {
    let mut r = String::new();
    header(&mut r, model, guid);
    enumerations(&mut r, model);
    signal_structs(&mut r, model);
    parameter_structs(&mut r, model);
    parameter_accessors(&mut r, model);
    parameter_table(&mut r);
    value_references(&mut r, model);
    variable_table(&mut r, model);
    state_code(&mut r, model)?;
    variable_lookup(&mut r, model);
    tables(&mut r, model);
    Ok(r)
}

/// `Tables`: everything above as the core's `fmu::Tables`, so that a model's `impl
/// Exported` names its tables and says only where each state lives.
fn tables(r: &mut String, model: &Model) {
    let parameter = |name: &str| match model.variables.iter().find(|v| v.name == name) {
        Some(v) => format!("Some(vr::{})", v.const_name()),
        None => "None".to_string(),
    };
    let _ = write!(
        r,
        "\n/// The tables above as the core's `fmu::Tables`.\npub struct Tables;\n\n\
         impl ::fmu_core::fmu::Tables for Tables {{\n\
         \x20   const MODEL_IDENTIFIER: &'static str = MODEL_IDENTIFIER;\n\
         \x20   const GUID: &'static str = GUID;\n\
         \x20   const DEFAULT_START_TIME: f64 = DEFAULT_START_TIME;\n\
         \x20   const INPUTS: &'static [u32] = &Inputs::VRS;\n\
         \x20   const OUTPUTS: &'static [u32] = &Outputs::VRS;\n\
         \x20   const TOLERANCE: Option<u32> = {};\n\
         \x20   const MAX_STEPS: Option<u32> = {};\n\
         \x20   const STATES: usize = STATES.len();\n\
         \x20   const TIME_VR: u32 = TIME_VR;\n\
         \x20   const FMI3_ARRAYS: &'static [(u32, usize)] = FMI3_ARRAYS;\n\n\
         \x20   fn variables() -> &'static [VariableInfo] {{\n        VARIABLES\n    }}\n\
         \x20   fn variable(base: BaseType, vr: u32) -> Option<&'static VariableInfo> {{\n        variable(base, vr)\n    }}\n\
         \x20   fn state_nominal(k: usize) -> f64 {{\n        STATES[k].nominal\n    }}\n\
         \x20   fn state_index(vr: u32) -> Option<usize> {{\n        state(vr).map(|s| (s.vr - STATES[0].vr) as usize)\n    }}\n\
         \x20   fn derivative_index(vr: u32) -> Option<usize> {{\n        state_of_derivative(vr).map(|s| (s.vr - STATES[0].vr) as usize)\n    }}\n\
         }}\n",
        parameter("solver.rtol"),
        parameter("solver.max_steps"),
    );
}

/// The generated accessors as the core's `ParameterTable`, which `OdeFmu` reads and sets
/// parameters through.
fn parameter_table(r: &mut String) {
    r.push_str(
        "impl ::fmu_core::fmu::ParameterTable for Parameters {\n\
         \x20   fn real(&self, vr: u32) -> Option<f64> {\n        Parameters::real(self, vr)\n    }\n\
         \x20   fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {\n        Parameters::set_real(self, vr, value)\n    }\n\
         \x20   fn integer(&self, vr: u32) -> Option<i32> {\n        Parameters::integer(self, vr)\n    }\n\
         \x20   fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String> {\n        Parameters::set_integer(self, vr, value)\n    }\n\
         \x20   fn boolean(&self, vr: u32) -> Option<bool> {\n        Parameters::boolean(self, vr)\n    }\n\
         \x20   fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String> {\n        Parameters::set_boolean(self, vr, value)\n    }\n\
         }\n\n",
    );
}

/// The file's header: identifier, GUID, the model description and documentation, the
/// default experiment.
fn header(r: &mut String, model: &Model, guid: &str) {
    let e = &model.experiment;
    let _ = write!(
        r,
        "// Generated by build.rs from {}. Do not edit.\n\n\
         use ::fmu_core::fmu::variable::{{BaseType, Causality, Variability, VariableInfo}};\n\n\
         /// FMI model identifier: name of the shared library and of the `.fmu`.\n\
         pub const MODEL_IDENTIFIER: &str = {};\n\
         /// Model name.\n\
         pub const MODEL_NAME: &str = {};\n\
         /// GUID: a hash of the interface, changes whenever the interface changes.\n\
         pub const GUID: &str = {};\n\
         /// The FMI 2.0 `modelDescription.xml`.\n\
         pub const MODEL_DESCRIPTION_XML: &str = include_str!(concat!(env!(\"OUT_DIR\"), \"/modelDescription.xml\"));\n\
         /// The FMI 3.0 `modelDescription.xml` (generator/src/xml3.rs).\n\
         pub const MODEL_DESCRIPTION_XML_FMI3: &str = include_str!(concat!(env!(\"OUT_DIR\"), \"/modelDescription3.xml\"));\n\
         /// FMI 3.0: the value reference of the independent variable `time`.\n\
         pub const TIME_VR: u32 = {};\n\
         /// FMI 3.0: the state arrays and their derivatives, as (value reference of the first\n\
         /// element, number of elements); an FMI 3.0 array stands for those FMI 2.0 variables.\n\
         pub const FMI3_ARRAYS: &[(u32, usize)] = &{:?};\n\
         /// The FMU's `documentation/index.html`.\n\
         pub const DOCUMENTATION_HTML: &str = include_str!(concat!(env!(\"OUT_DIR\"), \"/index.html\"));\n\
         /// DefaultExperiment: start time [s].\n\
         pub const DEFAULT_START_TIME: f64 = {};\n\
         /// DefaultExperiment: stop time [s].\n\
         pub const DEFAULT_STOP_TIME: f64 = {};\n\
         /// DefaultExperiment: relative tolerance.\n\
         pub const DEFAULT_TOLERANCE: f64 = {};\n\
         /// DefaultExperiment: communication step [s].\n\
         pub const DEFAULT_STEP_SIZE: f64 = {};\n\n",
        model.source,
        rust_str(&model.identifier),
        rust_str(&model.name),
        rust_str(guid),
        time_vr(model),
        fmi3_arrays(model),
        rust_f64(e.start),
        rust_f64(e.stop),
        rust_f64(e.tolerance),
        rust_f64(e.step),
    );
}

/// One Rust enum per enumeration type, with conversions from and to its items' values.
fn enumerations(r: &mut String, model: &Model) {
    for t in &model.types {
        let name = camel(&t.name);
        let _ = writeln!(
            r,
            "/// {}\n#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]\n#[repr(i32)]\npub enum {name} {{",
            t.description
        );
        for i in &t.items {
            let _ = writeln!(r, "    /// {}\n    {} = {},", i.description, camel(&i.name), i.value);
        }
        let _ = writeln!(r, "}}\n\nimpl TryFrom<i32> for {name} {{\n    type Error = String;\n    fn try_from(value: i32) -> Result<Self, String> {{\n        match value {{");
        for i in &t.items {
            let _ = writeln!(r, "            {} => Ok({name}::{}),", i.value, camel(&i.name));
        }
        let values: Vec<String> = t.items.iter().map(|i| format!("{} = {}", i.value, i.name)).collect();
        let _ = writeln!(
            r,
            "            _ => Err(format!(\"{{value}} is no {} ({})\")),\n        }}\n    }}\n}}\n\nimpl From<{name}> for i32 {{\n    fn from(value: {name}) -> i32 {{\n        value as i32\n    }}\n}}\n",
            t.name,
            values.join(", ")
        );
    }
}

/// `Inputs` and `Outputs`: one field per Real input or output, their value references,
/// accessors and `impl Signals`.
fn signal_structs(r: &mut String, model: &Model) {
    for (sname, causality, what) in [
        ("Inputs", Causality::Input, "Real inputs, one field per FMI input (Default: start values)."),
        (
            "Outputs",
            Causality::Output,
            "Real outputs, one field per FMI output and calculated parameter (Default: zeros).",
        ),
    ] {
        let vars: Vec<&Variable> = model
            .variables
            .iter()
            .filter(|v| v.causality == causality || (causality.is_computed() && v.causality.is_computed()))
            .collect();
        let _ = writeln!(
            r,
            "/// {what}\n#[allow(non_snake_case)]\n#[derive(Debug, Clone, Copy, PartialEq)]\npub struct {sname} {{"
        );
        for v in &vars {
            let _ = writeln!(r, "    /// {}\n    pub {}: f64,", doc(v), v.field());
        }
        let _ = writeln!(r, "}}\n\nimpl Default for {sname} {{\n    fn default() -> Self {{\n        {sname} {{");
        for v in &vars {
            let _ = writeln!(r, "            {}: {},", v.field(), rust_f64(v.start.unwrap_or(0.0)));
        }
        let _ = writeln!(r, "        }}\n    }}\n}}\n\n#[allow(non_snake_case)]\nimpl {sname} {{");
        let _ = writeln!(r, "    /// Number of fields.\n    pub const LEN: usize = {};", vars.len());
        let vrs: Vec<String> = vars.iter().map(|v| format!("vr::{}", v.const_name())).collect();
        let _ = writeln!(
            r,
            "    /// Value references of the fields, in field order.\n    pub const VRS: [u32; {}] = [{}];",
            vars.len(),
            vrs.join(", ")
        );
        let zeros: Vec<String> = vars.iter().map(|v| format!("{}: 0.0", v.field())).collect();
        let _ =
            writeln!(r, "    /// All fields zero.\n    pub const ZERO: {sname} = {sname} {{ {} }};", zeros.join(", "));
        let fields: Vec<String> = vars.iter().map(|v| v.field()).collect();
        let names: Vec<&str> = fields.iter().map(String::as_str).collect();
        let _ = writeln!(
            r,
            "    /// The fields in field order.\n    pub fn to_array(&self) -> [f64; {n}] {{\n        [{}]\n    }}\n    /// From the fields in field order.\n    pub fn from_array(a: [f64; {n}]) -> Self {{\n        let [{}] = a;\n        {sname} {{ {} }}\n    }}",
            names.iter().map(|n| format!("self.{n}")).collect::<Vec<_>>().join(", "),
            names.join(", "),
            names.join(", "),
            n = vars.len(),
        );
        let _ = writeln!(
            r,
            "    /// Field by value reference.\n    pub fn get(&self, vr: u32) -> Option<f64> {{\n        match vr {{"
        );
        for v in &vars {
            let _ = writeln!(r, "            vr::{} => Some(self.{}),", v.const_name(), v.field());
        }
        let _ = writeln!(r, "            _ => None,\n        }}\n    }}\n    /// Mutable field by value reference.\n    pub fn get_mut(&mut self, vr: u32) -> Option<&mut f64> {{\n        match vr {{");
        for v in &vars {
            let _ = writeln!(r, "            vr::{} => Some(&mut self.{}),", v.const_name(), v.field());
        }
        let _ = writeln!(r, "            _ => None,\n        }}\n    }}\n}}\n");
        signals_impl(r, sname, &names);
    }
}

/// `Parameters`: one struct per component, in order of first appearance.
fn parameter_structs(r: &mut String, model: &Model) {
    let params: Vec<&Variable> = model.variables.iter().filter(|v| v.causality == Causality::Parameter).collect();
    let mut components: Vec<&str> = Vec::new();
    for v in &params {
        if let (Some(c), _) = v.split() {
            if !components.contains(&c) {
                components.push(c);
            }
        }
    }
    for c in &components {
        let sname = format!("{}Parameters", camel(c));
        let _ = writeln!(r, "/// Parameters `{c}.*`.\n#[allow(non_snake_case)]\n#[derive(Debug, Clone, PartialEq)]\npub struct {sname} {{");
        for v in params.iter().filter(|v| v.split().0 == Some(c)) {
            let _ = writeln!(r, "    /// {}\n    pub {}: {},", doc(v), v.split().1, v.rust_type(model));
        }
        let _ = writeln!(r, "}}\n\nimpl Default for {sname} {{\n    fn default() -> Self {{\n        {sname} {{");
        for v in params.iter().filter(|v| v.split().0 == Some(c)) {
            let _ = writeln!(r, "            {}: {},", v.split().1, start_literal(v, model));
        }
        let _ = writeln!(r, "        }}\n    }}\n}}\n");
    }
    let _ = writeln!(r, "/// All parameters (Default: start values).\n#[allow(non_snake_case)]\n#[derive(Debug, Clone, PartialEq)]\npub struct Parameters {{");
    for v in params.iter().filter(|v| v.split().0.is_none()) {
        let _ = writeln!(r, "    /// {}\n    pub {}: {},", doc(v), v.name, v.rust_type(model));
    }
    for c in &components {
        let _ = writeln!(r, "    /// Parameters `{c}.*`.\n    pub {c}: {}Parameters,", camel(c));
    }
    let _ = writeln!(r, "}}\n\nimpl Default for Parameters {{\n    fn default() -> Self {{\n        Parameters {{");
    for v in params.iter().filter(|v| v.split().0.is_none()) {
        let _ = writeln!(r, "            {}: {},", v.name, start_literal(v, model));
    }
    for c in &components {
        let _ = writeln!(r, "            {c}: {}Parameters::default(),", camel(c));
    }
    let _ = writeln!(r, "        }}\n    }}\n}}\n");
}

/// Parameters by value reference, and the one check of their bounds.
fn parameter_accessors(r: &mut String, model: &Model) {
    let params: Vec<&Variable> = model.variables.iter().filter(|v| v.causality == Causality::Parameter).collect();
    let field = |v: &Variable| v.name.clone();
    let _ = writeln!(r, "impl Parameters {{");
    let _ = writeln!(r, "    /// Real parameter by value reference.\n    pub fn real(&self, vr: u32) -> Option<f64> {{\n        match vr {{");
    for v in params.iter().filter(|v| v.ty == Type::Real) {
        let _ = writeln!(r, "            vr::{} => Some(self.{}),", v.const_name(), field(v));
    }
    let _ = writeln!(r, "            _ => None,\n        }}\n    }}");
    let _ = writeln!(r, "    /// Sets a Real parameter by value reference; `Err` for an unknown one.\n    pub fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {{\n        match vr {{");
    for v in params.iter().filter(|v| v.ty == Type::Real) {
        let _ = writeln!(r, "            vr::{} => self.{} = value,", v.const_name(), field(v));
    }
    let _ = writeln!(r, "            _ => return Err(format!(\"no Real parameter has value reference {{vr}}\")),\n        }}\n        Ok(())\n    }}");
    let _ = writeln!(r, "    /// Integer or Enumeration parameter by value reference.\n    pub fn integer(&self, vr: u32) -> Option<i32> {{\n        match vr {{");
    for v in params.iter().filter(|v| v.ty.base() == Type::Integer) {
        let conv = if v.ty == Type::Enumeration { " as i32" } else { "" };
        let _ = writeln!(r, "            vr::{} => Some(self.{}{conv}),", v.const_name(), field(v));
    }
    let _ = writeln!(r, "            _ => None,\n        }}\n    }}");
    let _ = writeln!(r, "    /// Sets an Integer or Enumeration parameter by value reference; `Err` for an unknown\n    /// one or a value that is no item of the enumeration.\n    #[allow(clippy::unit_arg)]\n    pub fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String> {{\n        match vr {{");
    for v in params.iter().filter(|v| v.ty.base() == Type::Integer) {
        if v.ty == Type::Enumeration {
            let _ = writeln!(
                r,
                "            vr::{} => self.{} = {}::try_from(value)?,",
                v.const_name(),
                field(v),
                v.rust_type(model)
            );
        } else {
            let _ = writeln!(r, "            vr::{} => self.{} = value,", v.const_name(), field(v));
        }
    }
    let _ = writeln!(r, "            _ => return Err(format!(\"no Integer parameter has value reference {{vr}}\")),\n        }}\n        #[allow(unreachable_code)]\n        Ok(())\n    }}");
    let _ = writeln!(r, "    /// Boolean parameter by value reference.\n    pub fn boolean(&self, vr: u32) -> Option<bool> {{\n        match vr {{");
    for v in params.iter().filter(|v| v.ty == Type::Boolean) {
        let _ = writeln!(r, "            vr::{} => Some(self.{}),", v.const_name(), field(v));
    }
    let _ = writeln!(r, "            _ => {{ let _ = vr; None }}\n        }}\n    }}");
    let _ = writeln!(r, "    /// Sets a Boolean parameter by value reference; `Err` for an unknown one.\n    pub fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String> {{\n        match vr {{");
    for v in params.iter().filter(|v| v.ty == Type::Boolean) {
        let _ = writeln!(r, "            vr::{} => self.{} = value,", v.const_name(), field(v));
    }
    let _ = writeln!(r, "            _ => {{ let _ = value; return Err(format!(\"no Boolean parameter has value reference {{vr}}\")) }}\n        }}\n        #[allow(unreachable_code)]\n        Ok(())\n    }}");
    let _ = writeln!(
        r,
        "    /// `Err` naming the first parameter that is not finite or lies outside its declared\n    \
         /// bounds: the one check of the parameters' bounds (the model calls it when it is built).\n    \
         pub fn check_bounds(&self) -> Result<(), String> {{\n        \
         for v in VARIABLES.iter().filter(|v| v.causality == Causality::Parameter) {{\n            \
         let value = match v.base {{\n                \
         BaseType::Real => self.real(v.vr),\n                \
         BaseType::Integer => self.integer(v.vr).map(f64::from),\n                \
         BaseType::Boolean => None,\n            }};\n            \
         if let Some(x) = value {{\n                \
         if !x.is_finite() {{\n                    \
         return Err(format!(\"{{}} = {{x}} is not finite\", v.name));\n                }}\n                \
         v.check_bounds(x)?;\n            }}\n        }}\n        Ok(())\n    }}\n}}\n"
    );
}

/// `mod vr`: one constant per variable.
fn value_references(r: &mut String, model: &Model) {
    let _ = writeln!(r, "/// Value references, one constant per variable, unique over all types (Enumerations\n/// are accessed with the Integer functions).\npub mod vr {{");
    for v in &model.variables {
        let _ = writeln!(
            r,
            "    /// `{}` ({}).\n    pub const {}: u32 = {};",
            v.name,
            v.ty.base().name(),
            v.const_name(),
            v.vr
        );
    }
    let _ = writeln!(r, "}}\n");
}

/// `VARIABLES`: every variable, in ModelVariables order.
fn variable_table(r: &mut String, model: &Model) {
    let _ = writeln!(r, "/// Every variable, in the order of `ModelVariables` (index = position + 1).\npub static VARIABLES: &[VariableInfo] = &[");
    let opt = |x: Option<f64>| x.map(|x| format!("Some({})", rust_f64(x))).unwrap_or_else(|| "None".into());
    let opt_str =
        |x: &Option<String>| x.as_ref().map(|x| format!("Some({})", rust_str(x))).unwrap_or_else(|| "None".into());
    for (i, v) in model.variables.iter().enumerate() {
        let depends: Vec<String> =
            v.depends_on.iter().map(|&d| format!("vr::{}", model.variables[d].const_name())).collect();
        let base = match v.ty.base() {
            Type::Real => "Real",
            Type::Integer => "Integer",
            _ => "Boolean",
        };
        let _ = writeln!(
            r,
            "    VariableInfo {{ index: {}, name: {}, vr: vr::{}, base: BaseType::{base}, type_name: {}, causality: Causality::{:?}, variability: Variability::{}, unit: {}, display_unit: {}, start: {}, min: {}, max: {}, nominal: {}, description: {}, source: {}, depends_on: &[{}], derivative: {} }},",
            i + 1,
            rust_str(&v.name),
            v.const_name(),
            rust_str(match v.declared_type { Some(t) => &model.types[t].name, None => v.ty.name() }),
            v.causality,
            camel(v.variability),
            opt_str(&v.unit),
            opt_str(&v.display_unit),
            opt(v.start),
            opt(v.min),
            opt(v.max),
            opt(v.nominal),
            rust_str(&v.description),
            opt_str(&v.source),
            depends.join(", "),
            v.derivative_of.map(|s| format!("Some(vr::{})", model.variables[s].const_name())).unwrap_or_else(|| "None".into()),
        );
    }
    let _ = writeln!(r, "];\n");
}

/// `variable(base, vr)`: value references are dense per base type.
fn variable_lookup(r: &mut String, model: &Model) {
    let _ = writeln!(r, "/// The variable with this base type and value reference.\npub fn variable(base: BaseType, vr: u32) -> Option<&'static VariableInfo> {{\n    let index = match (base, vr) {{");
    for (i, v) in model.variables.iter().enumerate() {
        let base = match v.ty.base() {
            Type::Real => "Real",
            Type::Integer => "Integer",
            _ => "Boolean",
        };
        let _ = writeln!(r, "        (BaseType::{base}, {}) => {i},", v.vr);
    }
    let _ = writeln!(r, "        _ => return None,\n    }};\n    Some(&VARIABLES[index])\n}}");
}

/// `impl Signals` for the generated `Inputs` or `Outputs` (fields by position).
fn signals_impl(r: &mut String, sname: &str, names: &[&str]) {
    let _ = writeln!(
        r,
        "impl ::fmu_core::simulation::Signals for {sname} {{\n    const LEN: usize = {sname}::LEN;\n    const ZERO: Self = {sname}::ZERO;\n    fn at(&self, i: usize) -> f64 {{\n        match i {{"
    );
    for (i, n) in names.iter().enumerate() {
        let _ = writeln!(r, "            {i} => self.{n},");
    }
    let _ = writeln!(
        r,
        "            _ => panic!(\"{sname} has {{}} signals, not {{}}\", {sname}::LEN, i + 1),\n        }}\n    }}\n    fn at_mut(&mut self, i: usize) -> &mut f64 {{\n        match i {{"
    );
    for (i, n) in names.iter().enumerate() {
        let _ = writeln!(r, "            {i} => &mut self.{n},");
    }
    let _ = writeln!(
        r,
        "            _ => panic!(\"{sname} has {{}} signals, not {{}}\", {sname}::LEN, i + 1),\n        }}\n    }}\n}}\n"
    );
}

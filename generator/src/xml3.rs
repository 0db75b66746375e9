//! The FMI 3.0 model description, from the same source as the FMI 2.0 one. Part of the
//! generator.
//!
//! The variables are those of the FMI 2.0 description with their value references (unique
//! over all types already), typed as FMI 3.0 types them (Real as Float64, Integer as Int32,
//! Enumeration accessed through the Int64 functions), except that each state array of the
//! source (`brake_line.p`, 17 entries) is one array variable with a `<Dimension>`, and so is
//! its derivative; an array keeps the value reference of its first element, the FMI 2.0
//! references of its other elements are not used. `time` is the independent variable,
//! with the value reference after all others.

use super::*;

/// The FMI 3.0 text of a description written for FMI 2.0: the functions it names.
fn fmi3_text(s: &str) -> String {
    const RENAMED: [(&str, &str); 6] = [
        ("fmi2SetReal", "fmi3SetFloat64"),
        ("fmi2SetInteger", "fmi3SetInt32"),
        ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
        ("fmi2SetRealInputDerivatives", "fmi3 input derivatives"),
        ("fmi2DoStep", "fmi3DoStep"),
        ("fmi2", "fmi3"),
    ];
    RENAMED.iter().fold(s.to_string(), |s, (from, to)| s.replace(from, to))
}

/// The value reference of the independent variable `time`: after every other one.
pub(crate) fn time_vr(model: &Model) -> u32 {
    model.variables.len() as u32
}

/// The FMI 3.0 variable a source variable belongs to: itself, or for an element of a state
/// array the array, named by the value reference of its first element. `None` for array
/// elements after the first, which the array stands for.
fn fmi3_vr(model: &Model, v: &Variable) -> u32 {
    match v.state {
        Some((d, k)) if model.states[d].array.is_some() => v.vr - k as u32,
        _ => v.vr,
    }
}

/// The arrays of the FMI 3.0 description as (value reference of the first element, number
/// of elements), for the generated Rust table.
pub(crate) fn fmi3_arrays(model: &Model) -> Vec<(u32, usize)> {
    model
        .variables
        .iter()
        .filter_map(|v| match v.state {
            Some((d, 0)) => model.states[d].array.map(|(count, _)| (v.vr, count)),
            _ => None,
        })
        .collect()
}

/// The FMI 3.0 `modelDescription.xml`.
pub(crate) fn model_description3(model: &Model, guid: &str) -> String {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{guid}" description="{}" version="{}" generationTool="{}" variableNamingConvention="structured">"#,
        esc(&model.name),
        esc(&model.description),
        esc(&model.version),
        esc(&model.tool),
    );
    // Capabilities: what the layer (core/src/fmi3/) really provides; no event mode in
    // co-simulation, no intermediate update, no early return.
    let common = r#"canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true""#;
    let _ = writeln!(
        x,
        r#"  <ModelExchange modelIdentifier="{}" needsCompletedIntegratorStep="false" {common}/>"#,
        model.identifier
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="1" {common} hasEventMode="false"/>"#,
        model.identifier
    );
    unit_definitions(&mut x, model);
    type_definitions(&mut x, model);
    x.push_str("  <LogCategories>\n");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(x, "    <Category name=\"{name}\" description=\"{}\"/>", esc(&fmi3_text(description)));
    }
    x.push_str("  </LogCategories>\n");
    let e = &model.experiment;
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" tolerance="{}" stepSize="{}"/>"#,
        real(e.start),
        real(e.stop),
        real(e.tolerance),
        real(e.step)
    );
    x.push_str("  <ModelVariables>\n");
    let _ = writeln!(
        x,
        r#"    <Float64 name="time" valueReference="{}" causality="independent" variability="continuous" description="simulation time"/>"#,
        time_vr(model)
    );
    for v in &model.variables {
        if v.vr == fmi3_vr(model, v) {
            variable(&mut x, model, v);
        }
    }
    x.push_str("  </ModelVariables>\n");
    model_structure(&mut x, model);
    x.push_str("</fmiModelDescription>\n");
    x
}

fn type_definitions(x: &mut String, model: &Model) {
    if model.types.is_empty() {
        return;
    }
    x.push_str("  <TypeDefinitions>\n");
    for t in &model.types {
        let _ = writeln!(x, "    <EnumerationType name=\"{}\" description=\"{}\">", esc(&t.name), esc(&t.description));
        for i in &t.items {
            let _ = writeln!(
                x,
                "      <Item name=\"{}\" value=\"{}\" description=\"{}\"/>",
                esc(&i.name),
                i.value,
                esc(&i.description)
            );
        }
        x.push_str("    </EnumerationType>\n");
    }
    x.push_str("  </TypeDefinitions>\n");
}

/// One `<Float64>`, `<Int32>`, `<Boolean>` or `<Enumeration>`; a state array (and its
/// derivative) with its `<Dimension>`.
fn variable(x: &mut String, model: &Model, v: &Variable) {
    let element = match v.ty {
        Type::Real => "Float64",
        Type::Integer => "Int32",
        Type::Boolean => "Boolean",
        Type::Enumeration => "Enumeration",
    };
    let array = v.state.and_then(|(d, _)| model.states[d].array.map(|a| (&model.states[d], a)));
    let (name, description) = match array {
        None => (v.name.clone(), v.description.clone()),
        Some((decl, (_, first))) => {
            let name = if v.derivative_of.is_some() { format!("der({})", decl.name) } else { decl.name.clone() };
            let description = if v.derivative_of.is_some() {
                format!("derivative of {}", decl.name)
            } else {
                decl.description.clone()
            };
            let entries = if first == 0 { String::new() } else { format!("; entry i is {}[i + {first}]", decl.name) };
            (name, format!("{description}{entries}"))
        }
    };
    let _ = write!(x, "    <{element} name=\"{}\" valueReference=\"{}\"", esc(&name), v.vr);
    if !description.is_empty() {
        let _ = write!(x, " description=\"{}\"", esc(&fmi3_text(&description)));
    }
    let _ = write!(x, " causality=\"{}\" variability=\"{}\"", v.causality.name(), v.variability);
    if matches!(v.causality, Causality::Local | Causality::CalculatedParameter) {
        // The initial state is the equilibrium at the inputs and parameters; calculated
        // parameters follow from the parameters.
        x.push_str(" initial=\"calculated\"");
    }
    if let Some(t) = v.declared_type {
        let _ = write!(x, " declaredType=\"{}\"", esc(&model.types[t].name));
    }
    if let Some(u) = &v.unit {
        let _ = write!(x, " unit=\"{}\"", esc(u));
    }
    if let Some(u) = &v.display_unit {
        let _ = write!(x, " displayUnit=\"{}\"", esc(u));
    }
    let num = |n: f64| if v.ty == Type::Real { real(n) } else { format!("{}", n as i64) };
    if v.declared_type.is_none() {
        for (attribute, bound) in [("min", v.min), ("max", v.max)] {
            if let Some(m) = bound {
                let _ = write!(x, " {attribute}=\"{}\"", num(m));
            }
        }
    }
    if let Some(n) = v.nominal {
        let _ = write!(x, " nominal=\"{}\"", real(n));
    }
    if let Some(state) = v.derivative_of {
        let _ = write!(x, " derivative=\"{}\"", model.variables[state].vr);
    }
    if let Some(s) = v.start {
        let s = if v.ty == Type::Boolean { (s != 0.0).to_string() } else { num(s) };
        let _ = write!(x, " start=\"{s}\"");
    }
    match array {
        None => x.push_str("/>\n"),
        Some((_, (count, _))) => {
            let _ = write!(x, ">\n      <Dimension start=\"{count}\"/>\n    </{element}>\n");
        }
    }
}

/// Outputs with their dependencies (value references; an array element stands for its
/// array), continuous state derivatives, initial unknowns.
fn model_structure(x: &mut String, model: &Model) {
    x.push_str("  <ModelStructure>\n");
    for v in model.variables.iter().filter(|v| v.causality == Causality::Output) {
        let mut deps: Vec<u32> = Vec::new();
        for &d in &v.depends_on {
            let vr = fmi3_vr(model, &model.variables[d]);
            if !deps.contains(&vr) {
                deps.push(vr);
            }
        }
        let _ = write!(x, "    <Output valueReference=\"{}\"", v.vr);
        let list: Vec<String> = deps.iter().map(u32::to_string).collect();
        let _ = write!(x, " dependencies=\"{}\"", list.join(" "));
        if !deps.is_empty() {
            let _ = write!(x, " dependenciesKind=\"{}\"", vec!["dependent"; deps.len()].join(" "));
        }
        x.push_str("/>\n");
    }
    // Derivatives and initial unknowns: no dependencies attribute, each may depend on every
    // known (which states are coupled depends on the number of line segments).
    let first_elements = || model.variables.iter().filter(|v| v.vr == fmi3_vr(model, v));
    for v in first_elements().filter(|v| v.derivative_of.is_some()) {
        let _ = writeln!(x, "    <ContinuousStateDerivative valueReference=\"{}\"/>", v.vr);
    }
    for v in first_elements()
        .filter(|v| matches!(v.causality, Causality::Output | Causality::CalculatedParameter | Causality::Local))
    {
        let _ = writeln!(x, "    <InitialUnknown valueReference=\"{}\"/>", v.vr);
    }
    x.push_str("  </ModelStructure>\n");
}

//! The GUID, the FMI 2.0 model description and the HTML documentation. Part of the build script (`build.rs`).

use super::*;

// ---------------------------------------------------------------------------------------
// GUID: FNV-1a (128 bit) of the interface-relevant content, so that any change of names,
// types, causalities, variabilities, units, starts or bounds gives another GUID, while a
// reworded description does not.
// ---------------------------------------------------------------------------------------

pub(crate) fn guid(model: &Model) -> String {
    let mut canon = format!("fmi2;{};{}\n", model.identifier, model.name);
    for t in &model.types {
        let _ = write!(canon, "type {}", t.name);
        for i in &t.items {
            let _ = write!(canon, ";{}={}", i.name, i.value);
        }
        canon.push('\n');
    }
    for v in &model.variables {
        // States: where each lives in the model (layout, element) and which is whose derivative.
        let state = v.state.map(|(d, k)| format!("{}[{k}]", model.states[d].layout)).unwrap_or_default();
        let _ = writeln!(
            canon,
            "{};{};{};{};{};{};{};{};{};{};{};{:?};{state};{:?}",
            v.name,
            v.ty.name(),
            v.ty.base().name(),
            v.vr,
            v.causality.name(),
            v.variability,
            v.unit.as_deref().unwrap_or(""),
            v.display_unit.as_deref().unwrap_or(""),
            fmt_opt(v.start),
            fmt_opt(v.min),
            fmt_opt(v.max),
            v.depends_on,
            v.derivative_of,
        );
    }
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for b in canon.bytes() {
        h ^= b as u128;
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    let x = format!("{h:032x}");
    format!("{{{}-{}-{}-{}-{}}}", &x[0..8], &x[8..12], &x[12..16], &x[16..20], &x[20..32])
}

// ---------------------------------------------------------------------------------------
// modelDescription.xml
// ---------------------------------------------------------------------------------------

pub(crate) fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c => o.push(c),
        }
    }
    o
}

/// Shortest text that reads back as the same f64.
pub(crate) fn real(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

pub(crate) fn model_description(model: &Model, guid: &str) -> String {
    let mut x = String::new();
    header(&mut x, model, guid);
    unit_definitions(&mut x, model);
    type_definitions(&mut x, model);
    log_categories_and_experiment(&mut x, model);
    x.push_str("  <ModelVariables>\n");
    for (i, v) in model.variables.iter().enumerate() {
        scalar_variable(&mut x, model, i, v);
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    model_structure(&mut x, model);
    x
}

/// The root element and the interfaces, with their capability flags.
fn header(x: &mut String, model: &Model, guid: &str) {
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{guid}" description="{}" version="{}" generationTool="{}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        esc(&model.name),
        esc(&model.description),
        esc(&model.version),
        esc(&model.tool),
    );
    let _ = writeln!(
        x,
        r#"  <ModelExchange modelIdentifier="{}" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>"#,
        model.identifier
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>"#,
        model.identifier
    );
}

/// `<UnitDefinitions>`: every unit used, with its display units.
pub(crate) fn unit_definitions(x: &mut String, model: &Model) {
    x.push_str("  <UnitDefinitions>\n");
    for (name, (dims, displays)) in &model.units {
        let _ = write!(x, "    <Unit name=\"{}\">\n      <BaseUnit", esc(name));
        for (i, b) in BASE.iter().enumerate() {
            if dims.exponents[i] != 0 {
                let _ = write!(x, " {b}=\"{}\"", dims.exponents[i]);
            }
        }
        x.push_str("/>\n");
        for (d, (factor, offset)) in displays {
            let _ = write!(x, "      <DisplayUnit name=\"{}\" factor=\"{}\"", esc(d), real(*factor));
            if *offset != 0.0 {
                let _ = write!(x, " offset=\"{}\"", real(*offset));
            }
            x.push_str("/>\n");
        }
        x.push_str("    </Unit>\n");
    }
    x.push_str("  </UnitDefinitions>\n");
}

/// `<TypeDefinitions>`: the enumerations.
fn type_definitions(x: &mut String, model: &Model) {
    if !model.types.is_empty() {
        x.push_str("  <TypeDefinitions>\n");
        for t in &model.types {
            let _ = writeln!(
                x,
                "    <SimpleType name=\"{}\" description=\"{}\">\n      <Enumeration>",
                esc(&t.name),
                esc(&t.description)
            );
            for i in &t.items {
                let _ = writeln!(
                    x,
                    "        <Item name=\"{}\" value=\"{}\" description=\"{}\"/>",
                    esc(&i.name),
                    i.value,
                    esc(&i.description)
                );
            }
            x.push_str("      </Enumeration>\n    </SimpleType>\n");
        }
        x.push_str("  </TypeDefinitions>\n");
    }
}

/// `<LogCategories>` and `<DefaultExperiment>`.
fn log_categories_and_experiment(x: &mut String, model: &Model) {
    let e = &model.experiment;
    x.push_str("  <LogCategories>\n");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(x, "    <Category name=\"{name}\" description=\"{}\"/>", esc(description));
    }
    x.push_str("  </LogCategories>\n");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" tolerance="{}" stepSize="{}"/>"#,
        real(e.start),
        real(e.stop),
        real(e.tolerance),
        real(e.step)
    );
}

/// One `<ScalarVariable>`, `i` its position in ModelVariables.
fn scalar_variable(x: &mut String, model: &Model, i: usize, v: &Variable) {
    let _ = writeln!(x, "    <!-- index {} -->", i + 1);
    let _ = write!(x, "    <ScalarVariable name=\"{}\" valueReference=\"{}\"", esc(&v.name), v.vr);
    if !v.description.is_empty() {
        let _ = write!(x, " description=\"{}\"", esc(&v.description));
    }
    let _ = write!(x, " causality=\"{}\" variability=\"{}\"", v.causality.name(), v.variability);
    if matches!(v.causality, Causality::Local | Causality::CalculatedParameter) {
        // The initial state is the equilibrium at the inputs and parameters; calculated
        // parameters follow from the parameters.
        x.push_str(" initial=\"calculated\"");
    }
    x.push_str(">\n");
    let _ = write!(x, "      <{}", v.ty.name());
    if let Some(t) = v.declared_type {
        let _ = write!(x, " declaredType=\"{}\"", esc(&model.types[t].name));
    }
    if let Some(u) = &v.unit {
        let _ = write!(x, " unit=\"{}\"", esc(u));
    }
    if let Some(u) = &v.display_unit {
        let _ = write!(x, " displayUnit=\"{}\"", esc(u));
    }
    let int = |x: f64| format!("{}", x as i64);
    let num = |x: f64| if v.ty == Type::Real { real(x) } else { int(x) };
    if v.declared_type.is_none() {
        if let Some(m) = v.min {
            let _ = write!(x, " min=\"{}\"", num(m));
        }
        if let Some(m) = v.max {
            let _ = write!(x, " max=\"{}\"", num(m));
        }
    }
    if let Some(n) = v.nominal {
        let _ = write!(x, " nominal=\"{}\"", real(n));
    }
    if let Some(state) = v.derivative_of {
        let _ = write!(x, " derivative=\"{}\"", state + 1);
    }
    if let Some(s) = v.start {
        let s = match v.ty {
            Type::Boolean => (if s != 0.0 { "true" } else { "false" }).to_string(),
            _ => num(s),
        };
        let _ = write!(x, " start=\"{s}\"");
    }
    x.push_str("/>\n    </ScalarVariable>\n");
}

/// `<ModelStructure>` after `<Outputs>` is opened: outputs with their dependencies,
/// derivatives, initial unknowns.
fn model_structure(x: &mut String, model: &Model) {
    let outputs: Vec<usize> =
        (0..model.variables.len()).filter(|&i| model.variables[i].causality == Causality::Output).collect();
    for &i in &outputs {
        let deps = &model.variables[i].depends_on;
        let indices: Vec<String> = deps.iter().map(|d| (d + 1).to_string()).collect();
        let _ = write!(x, "      <Unknown index=\"{}\" dependencies=\"{}\"", i + 1, indices.join(" "));
        if !deps.is_empty() {
            let _ = write!(x, " dependenciesKind=\"{}\"", vec!["dependent"; deps.len()].join(" "));
        }
        x.push_str("/>\n");
    }
    // Derivatives: no dependencies attribute, each may depend on every known (which states
    // are coupled depends on the number of line segments).
    x.push_str("    </Outputs>\n");
    let derivatives: Vec<usize> =
        (0..model.variables.len()).filter(|&i| model.variables[i].derivative_of.is_some()).collect();
    if !derivatives.is_empty() {
        x.push_str("    <Derivatives>\n");
        for i in derivatives {
            let _ = writeln!(x, "      <Unknown index=\"{}\"/>", i + 1);
        }
        x.push_str("    </Derivatives>\n");
    }
    // Outputs, states and derivatives are initial="calculated" (the equilibrium at the inputs
    // and parameters), so all of them are initial unknowns; no dependencies attribute: each
    // may depend on every known.
    x.push_str("    <InitialUnknowns>\n");
    for (i, _) in
        model.variables.iter().enumerate().filter(|(_, v)| {
            matches!(v.causality, Causality::Output | Causality::CalculatedParameter | Causality::Local)
        })
    {
        let _ = writeln!(x, "      <Unknown index=\"{}\"/>", i + 1);
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
}

/// Must match the categories the FMI layer logs under (`fmu_core::fmu::logger::Category`).
pub(crate) const LOG_CATEGORIES: [(&str, &str); 7] = [
    ("logEvents", "a handful of messages per run: the experiment (start, stop, tolerance), state machine transitions, tunable parameters changed between steps, FMU states restored"),
    ("logCalls", "verbose: every call that succeeded, with its arguments and values, one message per call"),
    ("logStatusWarning", "calls that returned fmi2Warning"),
    ("logStatusDiscard", "calls that returned fmi2Discard (for example an integrator failure)"),
    ("logStatusError", "calls that returned fmi2Error"),
    ("logStatusFatal", "calls that returned fmi2Fatal"),
    ("logAll", "all of the above"),
];

// ---------------------------------------------------------------------------------------
// documentation/index.html
// ---------------------------------------------------------------------------------------

pub(crate) fn documentation(model: &Model, guid: &str) -> String {
    let mut h = String::new();
    documentation_intro(&mut h, model, guid);
    variable_tables(&mut h, model);
    state_table(&mut h, model);
    enumeration_tables(&mut h, model);
    h.push_str("<h2>Log categories</h2>\n<ul>\n");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(h, "<li><code>{name}</code>: {}</li>", esc(description));
    }
    h.push_str("</ul>\n<p>Messages of calls that return fmi2Warning, fmi2Discard, fmi2Error or fmi2Fatal are always logged.</p>\n</body>\n</html>\n");
    h
}

/// The page's head and what the FMU does in each interface.
fn documentation_intro(h: &mut String, model: &Model, guid: &str) {
    let e = &model.experiment;
    let _ = write!(
        h,
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{name}</title>
<style>
body {{ font-family: sans-serif; max-width: 80em; margin: 2em auto; }}
table {{ border-collapse: collapse; }}
th, td {{ border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }}
td.num {{ text-align: right; font-family: monospace; }}
code {{ font-family: monospace; }}
</style>
</head>
<body>
<h1>{name}</h1>
<p>{description}</p>
<p>FMI 2.0 Co-Simulation and Model Exchange, model identifier <code>{id}</code>, version {version}, GUID <code>{guid}</code>.
The same binary is packaged as an FMI 3.0 FMU (Co-Simulation and Model Exchange, instantiation token the GUID), whose
model description gives the line states as arrays (<code>brake_line.p</code>, ...) and the types as FMI 3.0 has them
(Float64, Int32, Enumerations through <code>fmi3GetInt64</code>); function names below are FMI 2.0's.</p>
<p>Co-simulation: the FMU integrates its equations internally with an error-controlled stiff integrator
(relative tolerance <code>solver.rtol</code>) to exactly the end of each communication step.
A tolerance defined in <code>fmi2SetupExperiment</code> sets <code>solver.rtol</code>, unless the
importer sets <code>solver.rtol</code> with <code>fmi2SetReal</code>, which wins.
Tunable parameters (variability "tunable", said in their description) may be set between
steps; they take effect from that communication point on, the state continuous.
Inputs are held over a step, or extrapolated linearly when the importer sets input
derivatives (<code>fmi2SetRealInputDerivatives</code>, order 1; they apply to the next step only).
At <code>fmi2ExitInitializationMode</code> the model starts in equilibrium at its inputs.
When the integrator fails, <code>fmi2DoStep</code> returns <code>fmi2Discard</code> and the
instance stays at the last time it reached (<code>fmi2LastSuccessfulTime</code>).
The FMU state can be saved, restored and serialized; restoring it and repeating the same
steps reproduces the results bit for bit.</p>
<p>Model Exchange: the importer integrates the continuous states (below) with its own solver,
setting them with <code>fmi2SetContinuousStates</code> and reading <code>fmi2GetDerivatives</code>;
their nominal values come from <code>fmi2GetNominalsOfContinuousStates</code>. Inputs may be
set in Continuous-Time Mode, tunable parameters in Event Mode. There are no event indicators:
every non-smooth point of the physics is regularised below the tolerance.
An input (or a tunable parameter) set in Event Mode to a value other than the one it had
before is reported by <code>fmi2NewDiscreteStates</code> (FMI 3.0: <code>fmi3UpdateDiscreteStates</code>)
as <code>valuesOfContinuousStatesChanged = true</code>: the right-hand side jumps there, and an
importer that restarts its integrator only when told so (a multistep solver that has already
stepped past the event would go on with the old input until its own time is passed) restarts it.
Where the importer's solver tries a state at which the derivatives or outputs are not finite,
<code>fmi2GetDerivatives</code>, <code>fmi2GetReal</code> and <code>fmi2GetDirectionalDerivative</code>
return <code>fmi2Discard</code> (try a smaller step), the state unchanged.</p>
<p>Default experiment: {start} s to {stop} s, tolerance {tol}, step {step} s.</p>
"#,
        name = esc(&model.name),
        description = esc(&model.description),
        id = esc(&model.identifier),
        version = esc(&model.version),
        start = real(e.start),
        stop = real(e.stop),
        tol = real(e.tolerance),
        step = real(e.step),
    );
}

/// One table each of the inputs, outputs and parameters.
fn variable_tables(h: &mut String, model: &Model) {
    for (title, causality) in [
        ("Inputs", Causality::Input),
        ("Outputs", Causality::Output),
        ("Parameters", Causality::Parameter),
        ("Calculated parameters", Causality::CalculatedParameter),
    ] {
        let _ = write!(
            h,
            "<h2>{title}</h2>\n<table>\n<tr><th>name</th><th>type</th><th>unit</th><th>start</th><th>min</th><th>max</th><th>description</th><th>source</th></tr>\n"
        );
        for v in model.variables.iter().filter(|v| v.causality == causality) {
            let ty = match v.declared_type {
                Some(t) => model.types[t].name.clone(),
                None => v.ty.name().to_string(),
            };
            let cell = |x: Option<f64>| x.map(real).unwrap_or_default();
            let mut description = esc(&v.description);
            let inputs: Vec<&str> = v
                .depends_on
                .iter()
                .map(|&d| &model.variables[d])
                .filter(|d| d.causality == Causality::Input)
                .map(|d| d.name.as_str())
                .collect();
            if !inputs.is_empty() {
                let _ = write!(description, " (direct feedthrough from {})", inputs.join(", "));
            }
            let _ = writeln!(
                h,
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>",
                esc(&v.name),
                esc(&ty),
                esc(v.unit.as_deref().unwrap_or("")),
                cell(v.start),
                cell(v.min),
                cell(v.max),
                description,
                esc(v.source.as_deref().unwrap_or("")),
            );
        }
        h.push_str("</table>\n");
    }
}

/// The continuous states.
fn state_table(h: &mut String, model: &Model) {
    if !model.states.is_empty() {
        let count: usize = model.states.iter().map(StateDecl::len).sum();
        let _ = write!(
            h,
            "<h2>States</h2>\n<p>The {count} continuous states are local variables (<code>initial=\"calculated\"</code>: the \
             equilibrium at the inputs), each with its time derivative <code>der(name)</code>, so that \
             <code>fmi2GetDirectionalDerivative</code> gives the linearisation: partial derivatives of the \
             outputs and the state derivatives with respect to the inputs and the states (central differences \
             at the current state and inputs). The line arrays are sized for the largest number of segments; \
             entries beyond <code>brake_line.segments</code> and <code>return_line.segments</code> are inactive: \
             value 0, derivative 0 and all their partial derivatives 0. In co-simulation the states are read only; \
             in Model Exchange the importer sets them (an inactive entry's value is ignored).</p>\n\
             <table>\n<tr><th>name</th><th>unit</th><th>nominal</th><th>derivative unit</th><th>description</th></tr>\n"
        );
        for s in &model.states {
            let _ = writeln!(
                h,
                "<tr><td><code>{}</code></td><td>{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>",
                esc(&s.range_name()),
                esc(&s.unit),
                real(s.nominal),
                esc(&s.derivative_unit),
                esc(&s.description),
            );
        }
        h.push_str("</table>\n");
    }
}

/// One table per enumeration type.
fn enumeration_tables(h: &mut String, model: &Model) {
    for t in &model.types {
        let _ = writeln!(
            h,
            "<h2>{}</h2>\n<p>{}</p>\n<table>\n<tr><th>value</th><th>name</th><th>description</th></tr>",
            esc(&t.name),
            esc(&t.description)
        );
        for i in &t.items {
            let _ = writeln!(
                h,
                "<tr><td class=\"num\">{}</td><td><code>{}</code></td><td>{}</td></tr>",
                i.value,
                esc(&i.name),
                esc(&i.description)
            );
        }
        h.push_str("</table>\n");
    }
}

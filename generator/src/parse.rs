//! Parsing of the model description's source and its checks. Part of the build script (`build.rs`).

use super::*;

// ---------------------------------------------------------------------------------------
// Parsing and checks
// ---------------------------------------------------------------------------------------

pub(crate) struct Elem {
    pub(crate) name: String,
    pub(crate) line: usize,
    pub(crate) attrs: Vec<(String, String)>,
    pub(crate) children: Vec<Elem>,
}

impl Elem {
    pub(crate) fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
    pub(crate) fn req(&self, key: &str) -> Result<&str, String> {
        self.attr(key).ok_or_else(|| format!("line {}: <{}> needs attribute {key}", self.line, self.name))
    }
    pub(crate) fn child(&self, name: &str) -> Option<&Elem> {
        self.children.iter().find(|c| c.name == name)
    }
    pub(crate) fn err(&self, what: impl std::fmt::Display) -> String {
        let who = self.attr("name").map(|n| format!(" \"{n}\"")).unwrap_or_default();
        format!("line {}: <{}{who}>: {what}", self.line, self.name)
    }
}

pub(crate) fn tree(text: &str) -> Result<Elem, String> {
    use quick_xml::events::{BytesStart, Event};
    let mut reader = quick_xml::Reader::from_str(text);
    let line_of = |pos: u64| text[..(pos as usize).min(text.len())].matches('\n').count() + 1;
    let elem = |e: &BytesStart, line: usize| -> Result<Elem, String> {
        let mut attrs = Vec::new();
        for a in e.attributes() {
            let a = a.map_err(|err| format!("line {line}: {err}"))?;
            let value =
                a.normalized_value(quick_xml::XmlVersion::Implicit1_0).map_err(|err| format!("line {line}: {err}"))?;
            attrs.push((a.key.as_ref().to_string(), value.into_owned()));
        }
        Ok(Elem { name: e.name().as_ref().to_string(), line, attrs, children: Vec::new() })
    };
    let mut stack: Vec<Elem> = Vec::new();
    loop {
        let pos = reader.buffer_position();
        let event = reader.read_event().map_err(|e| format!("line {}: {e}", line_of(pos)))?;
        let line = line_of(pos)
            + text[pos as usize..].chars().take_while(|c| c.is_whitespace()).filter(|&c| c == '\n').count();
        match event {
            Event::Start(e) => stack.push(elem(&e, line)?),
            Event::Empty(e) => {
                let el = elem(&e, line)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => return Ok(el),
                }
            }
            Event::End(_) => {
                let el = stack.pop().ok_or("unbalanced end tag")?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => return Ok(el),
                }
            }
            Event::Eof => return Err("no root element".into()),
            _ => {}
        }
    }
}

pub(crate) fn number(e: &Elem, key: &str) -> Result<Option<f64>, String> {
    match e.attr(key) {
        None => Ok(None),
        Some(s) => {
            let v: f64 = s.trim().parse().map_err(|_| e.err(format!("{key}=\"{s}\" is not a number")))?;
            if v.is_finite() {
                Ok(Some(v))
            } else {
                Err(e.err(format!("{key}=\"{s}\" is not finite")))
            }
        }
    }
}

pub(crate) fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

pub(crate) const RUST_KEYWORDS: &[&str] = &[
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for", "if", "impl", "in",
    "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "Self", "static", "struct", "super",
    "trait", "true", "type", "unsafe", "use", "where", "while", "async", "await", "dyn", "abstract", "become", "box",
    "do", "final", "macro", "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen", "vr",
];

pub(crate) fn parse(text: &str) -> Result<Model, String> {
    let root = tree(text)?;
    if root.name != "Model" {
        return Err(format!("the root element is <{}>, expected <Model>", root.name));
    }
    let identifier = root.req("modelIdentifier")?.to_string();
    if !is_identifier(&identifier) {
        return Err(root.err("modelIdentifier must be a C identifier"));
    }
    let experiment = default_experiment(&root)?;
    let types = enumeration_types(&root)?;
    let display_defs = display_units(&root)?;
    let vars = root.child("Variables").ok_or_else(|| root.err("needs <Variables>"))?;
    let mut variables: Vec<Variable> = Vec::new();
    let mut names = BTreeSet::new();
    let mut units: UnitTable = BTreeMap::new();
    let mut pending_depends: Vec<(usize, Vec<String>)> = Vec::new();
    for v in &vars.children {
        let declared = Declared { types: &types, display_defs: &display_defs };
        let (variable, depends_names) = variable(v, &declared, &mut names, &mut units, variables.len() as u32)?;
        variables.push(variable);
        // Resolved below, once all inputs and states are known.
        pending_depends.push((variables.len() - 1, depends_names));
    }
    let states = parse_states(&root, &names, &mut units)?;
    append_states(&mut variables, &states);
    resolve_dependencies(&mut variables, pending_depends, &states)?;
    check_model(&variables, &units, &display_defs, &experiment)?;
    let terminals = parse_terminals(&root, &variables)?;
    Ok(Model {
        name: root.req("modelName")?.to_string(),
        identifier,
        version: root.attr("version").unwrap_or("0").to_string(),
        description: root.attr("description").unwrap_or_default().to_string(),
        experiment,
        types,
        variables,
        states,
        terminals,
        units,
        source: String::new(),
        tool: String::new(),
    })
}

/// `<DefaultExperiment>`.
fn default_experiment(root: &Elem) -> Result<DefaultExperiment, String> {
    Ok(match root.child("DefaultExperiment") {
        Some(e) => DefaultExperiment {
            start: number(e, "startTime")?.unwrap_or(0.0),
            stop: number(e, "stopTime")?.unwrap_or(1.0),
            tolerance: number(e, "tolerance")?.unwrap_or(1e-6),
            step: number(e, "stepSize")?.unwrap_or(1e-3),
        },
        None => return Err(root.err("needs a <DefaultExperiment>")),
    })
}

/// `<Types>`: the enumerations.
fn enumeration_types(root: &Elem) -> Result<Vec<EnumType>, String> {
    let mut types = Vec::new();
    for t in root.child("Types").map(|t| t.children.as_slice()).unwrap_or_default() {
        let name = t.req("name")?.to_string();
        if !is_identifier(&name) || types.iter().any(|x: &EnumType| x.name == name) {
            return Err(t.err("type names must be unique identifiers"));
        }
        let mut items: Vec<Item> = Vec::new();
        for i in &t.children {
            let item = Item {
                name: i.req("name")?.to_string(),
                value: i.req("value")?.parse().map_err(|_| i.err("value must be an integer"))?,
                description: i.attr("description").unwrap_or_default().to_string(),
            };
            if !is_identifier(&item.name)
                || items.iter().any(|x| x.value == item.value || camel(&x.name) == camel(&item.name))
            {
                return Err(i.err("item names and values must be unique"));
            }
            items.push(item);
        }
        if items.is_empty() {
            return Err(t.err("an enumeration needs at least one <Item>"));
        }
        types.push(EnumType { name, description: t.attr("description").unwrap_or_default().into(), items });
    }
    Ok(types)
}

/// `<DisplayUnits>`.
fn display_units(root: &Elem) -> Result<Vec<DisplayUnitDef>, String> {
    let mut display_defs = Vec::new();
    for d in root.child("DisplayUnits").map(|t| t.children.as_slice()).unwrap_or_default() {
        display_defs.push(DisplayUnitDef {
            unit: d.req("unit")?.to_string(),
            name: d.req("name")?.to_string(),
            factor: number(d, "factor")?.ok_or_else(|| d.err("needs factor"))?,
            offset: number(d, "offset")?.unwrap_or(0.0),
        });
    }
    Ok(display_defs)
}

/// What a variable may refer to: the enumerations and the declared display units.
pub(crate) struct Declared<'a> {
    types: &'a [EnumType],
    display_defs: &'a [DisplayUnitDef],
}

/// One `<Variable>`, with value reference `vr`, and the names its `dependsOn` lists.
fn variable(
    v: &Elem,
    declared: &Declared<'_>,
    names: &mut BTreeSet<String>,
    units: &mut UnitTable,
    vr: u32,
) -> Result<(Variable, Vec<String>), String> {
    if v.name != "Variable" {
        return Err(v.err("expected <Variable>"));
    }
    let name = variable_name(v, names)?;
    let (ty, causality, variability) = type_and_causality(v)?;
    let declared_type = declared_type(v, ty, declared.types)?;
    let (unit, display_unit) = unit_and_display_unit(v, ty, declared.display_defs, units)?;
    let (start, min, max, nominal) = start_and_bounds(v, ty, causality, declared_type.map(|t| &declared.types[t]))?;
    let source = v.attr("source").map(str::to_string);
    if matches!(causality, Causality::Parameter | Causality::CalculatedParameter)
        && source.as_deref().is_none_or(|s| s.trim().is_empty())
    {
        return Err(v.err("a parameter needs a source (\"Table 1\", \"Eq 5\", \"chosen: why\")"));
    }
    let depends_names: Vec<String> =
        v.attr("dependsOn").unwrap_or_default().split_whitespace().map(str::to_string).collect();
    if !depends_names.is_empty() && causality != Causality::Output {
        return Err(v.err("dependsOn is for outputs"));
    }
    let description = v.attr("description").unwrap_or_default().to_string();
    if description.contains(['\n', '\r', '\t']) {
        return Err(v.err("the description must be one line"));
    }
    // `vr`: unique over all types (FMI only needs it per base type, but some importers
    // key variables by value reference alone), increasing in file order.
    let variable = Variable {
        line: v.line,
        name,
        ty,
        declared_type,
        causality,
        variability,
        unit,
        display_unit,
        start,
        min,
        max,
        nominal,
        description,
        source,
        depends_on: Vec::new(),
        vr,
        state: None,
        derivative_of: None,
    };
    Ok((variable, depends_names))
}

/// The name: `symbol` or `component.symbol`, unique.
fn variable_name(v: &Elem, names: &mut BTreeSet<String>) -> Result<String, String> {
    let name = v.req("name")?.to_string();
    let parts: Vec<&str> = name.split('.').collect();
    if parts.len() > 2 || !parts.iter().all(|p| is_identifier(p)) {
        return Err(v.err("names are `symbol` or `component.symbol`, each an identifier"));
    }
    if let Some(k) = parts.iter().find(|p| RUST_KEYWORDS.contains(p)) {
        return Err(v.err(format!("`{k}` is a Rust keyword; choose another name")));
    }
    if !names.insert(name.clone()) {
        return Err(v.err("duplicate variable name"));
    }
    Ok(name)
}

/// Type, causality and variability, and the combinations the generator supports.
fn type_and_causality(v: &Elem) -> Result<(Type, Causality, &'static str), String> {
    let ty = match v.req("type")? {
        "Real" => Type::Real,
        "Integer" => Type::Integer,
        "Boolean" => Type::Boolean,
        "Enumeration" => Type::Enumeration,
        other => return Err(v.err(format!("unknown type \"{other}\" (Real, Integer, Boolean, Enumeration)"))),
    };
    let causality = match v.req("causality")? {
        "parameter" => Causality::Parameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "calculatedParameter" => Causality::CalculatedParameter,
        other => {
            return Err(v.err(format!("unknown causality \"{other}\" (parameter, calculatedParameter, input, output)")))
        }
    };
    let variability: &'static str = match (causality, v.attr("variability")) {
        (Causality::Parameter, None | Some("fixed")) => "fixed",
        // Tunable: changed between steps, from that communication point on. What sets the
        // state layout or the model's structure must stay fixed.
        (Causality::Parameter, Some("tunable")) if matches!(ty, Type::Real | Type::Integer) => "tunable",
        // Computed from fixed parameters once, at initialization.
        (Causality::CalculatedParameter, None | Some("fixed")) if ty == Type::Real => "fixed",
        (_, Some("continuous")) if ty == Type::Real => "continuous",
        (_, Some("discrete")) if ty != Type::Real => "discrete",
        (_, None) if ty == Type::Real => "continuous",
        (_, None) => "discrete",
        (c, Some(other)) => {
            return Err(v.err(format!("variability \"{other}\" is not allowed for a {} {}", ty.name(), c.name())))
        }
    };
    if ty == Type::Boolean && causality != Causality::Parameter {
        // The glue keeps Inputs and Outputs all-Real; add Boolean fields there first.
        return Err(v.err("Boolean inputs and outputs are not supported by the generator"));
    }
    if causality != Causality::Parameter && ty != Type::Real {
        return Err(v.err("inputs and outputs must be Real"));
    }
    Ok((ty, causality, variability))
}

/// The enumeration type of an Enumeration variable.
fn declared_type(v: &Elem, ty: Type, types: &[EnumType]) -> Result<Option<usize>, String> {
    Ok(match (ty, v.attr("declaredType")) {
        (Type::Enumeration, Some(d)) => {
            Some(types.iter().position(|t| t.name == d).ok_or_else(|| v.err(format!("unknown declaredType \"{d}\"")))?)
        }
        (Type::Enumeration, None) => return Err(v.err("an Enumeration needs declaredType")),
        (_, Some(_)) => return Err(v.err("declaredType is only for Enumeration variables")),
        (_, None) => None,
    })
}

/// Unit and display unit, entered in the unit table with the display unit's conversion.
fn unit_and_display_unit(
    v: &Elem,
    ty: Type,
    display_defs: &[DisplayUnitDef],
    units: &mut UnitTable,
) -> Result<(Option<String>, Option<String>), String> {
    let unit = v.attr("unit").map(str::to_string);
    let display_unit = v.attr("displayUnit").map(str::to_string);
    if ty != Type::Real && (unit.is_some() || display_unit.is_some() || v.attr("nominal").is_some()) {
        return Err(v.err("unit, displayUnit and nominal are for Real variables"));
    }
    if display_unit.is_some() && unit.is_none() {
        return Err(v.err("displayUnit needs a unit"));
    }
    if let Some(u) = &unit {
        let dims = parse_unit(u).map_err(|e| v.err(format!("unit \"{u}\": {e}")))?;
        if dims.factor != 1.0 || dims.offset != 0.0 {
            return Err(
                v.err(format!("unit \"{u}\" is not coherent SI (factor {}); use SI and a displayUnit", dims.factor))
            );
        }
        let entry = units.entry(u.clone()).or_insert_with(|| (dims.clone(), BTreeMap::new()));
        if let Some(d) = &display_unit {
            let conv = match display_defs.iter().find(|x| &x.unit == u && &x.name == d) {
                Some(x) => (x.factor, x.offset),
                None => {
                    let dd = parse_unit(d).map_err(|e| {
                        v.err(format!("displayUnit \"{d}\": {e} (declare it in <DisplayUnits> as <DisplayUnit unit=\"{u}\" name=\"{d}\" factor=\"...\"/>)"))
                    })?;
                    if dd.exponents != dims.exponents {
                        return Err(v.err(format!("displayUnit \"{d}\" is not a unit of the same quantity as \"{u}\"")));
                    }
                    // FMI 2.0: value_display = factor * value_unit + offset.
                    (1.0 / dd.factor, -dd.offset / dd.factor)
                }
            };
            entry.1.insert(d.clone(), conv);
        }
    }
    Ok((unit, display_unit))
}

/// A variable's start, min, max and nominal.
type Bounds = (Option<f64>, Option<f64>, Option<f64>, Option<f64>);

/// Start, min, max and nominal, checked against each other, the type and the causality.
fn start_and_bounds(
    v: &Elem,
    ty: Type,
    causality: Causality,
    enumeration: Option<&EnumType>,
) -> Result<Bounds, String> {
    let mut start = number(v, "start")?;
    let mut min = number(v, "min")?;
    let mut max = number(v, "max")?;
    let nominal = number(v, "nominal")?;
    if let Some(n) = nominal {
        if n <= 0.0 {
            return Err(v.err("nominal must be positive"));
        }
    }
    if matches!(ty, Type::Integer | Type::Enumeration) {
        for (k, x) in [("start", start), ("min", min), ("max", max)] {
            if let Some(x) = x {
                if x.fract() != 0.0 || x.abs() > i32::MAX as f64 {
                    return Err(v.err(format!("{k} must be a 32-bit integer")));
                }
            }
        }
    }
    if ty == Type::Boolean {
        start = match v.attr("start") {
            Some("true") | Some("1") => Some(1.0),
            Some("false") | Some("0") => Some(0.0),
            None => None,
            Some(s) => return Err(v.err(format!("start=\"{s}\" is not a Boolean"))),
        };
        if min.is_some() || max.is_some() {
            return Err(v.err("a Boolean has no min/max"));
        }
    }
    if let Some(t) = enumeration {
        if min.is_some() || max.is_some() {
            return Err(v.err("an Enumeration takes its bounds from its items"));
        }
        if let Some(s) = start {
            if !t.items.iter().any(|i| i.value as f64 == s) {
                return Err(v.err(format!("start={s} is no item of {}", t.name)));
            }
        }
        min = Some(t.min() as f64);
        max = Some(t.max() as f64);
    }
    match causality {
        c if c.is_computed() => {
            if start.is_some() {
                return Err(v.err(format!("a {} is calculated: no start value", c.name())));
            }
        }
        _ => {
            if start.is_none() {
                return Err(v.err(format!("a {} needs a start value", causality.name())));
            }
        }
    }
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            return Err(v.err(format!("min={lo} > max={hi}")));
        }
    }
    if let Some(s) = start {
        if min.is_some_and(|lo| s < lo) || max.is_some_and(|hi| s > hi) {
            return Err(v.err(format!("start={s} is outside [{}, {}]", fmt_opt(min), fmt_opt(max))));
        }
    }
    Ok((start, min, max, nominal))
}

/// `dependsOn` names resolved to variable indices, sorted, each once.
fn resolve_dependencies(
    variables: &mut [Variable],
    pending: Vec<(usize, Vec<String>)>,
    states: &[StateDecl],
) -> Result<(), String> {
    for (i, deps) in pending {
        let mut resolved = Vec::new();
        for d in &deps {
            let (line, name) = (variables[i].line, &variables[i].name);
            let found = dependency(d, variables, states)
                .map_err(|e| format!("line {line}: \"{name}\": dependsOn names \"{d}\", {e}"))?;
            for j in found {
                if resolved.contains(&j) {
                    return Err(format!("line {line}: \"{name}\": \"{}\" twice in dependsOn", variables[j].name));
                }
                resolved.push(j);
            }
        }
        resolved.sort_unstable();
        variables[i].depends_on = resolved;
    }
    Ok(())
}

/// What holds across variables: Rust names unique, components distinct from variables,
/// every display unit used, an output, the experiment's tolerance as solver.rtol's start.
fn check_model(
    variables: &[Variable],
    units: &UnitTable,
    display_defs: &[DisplayUnitDef],
    experiment: &DefaultExperiment,
) -> Result<(), String> {
    let mut const_names = BTreeSet::new();
    for v in variables {
        if !const_names.insert(v.const_name()) {
            return Err(format!(
                "line {}: \"{}\": its Rust constant vr::{} is taken by another variable",
                v.line,
                v.name,
                v.const_name()
            ));
        }
    }
    // A component struct and a top-level field of the same name would collide.
    for v in variables.iter().filter(|v| v.causality != Causality::Local) {
        if let (Some(c), _) = v.split() {
            if variables.iter().any(|x| x.name == c) {
                return Err(format!("line {}: \"{c}\" is both a variable and a component", v.line));
            }
        }
    }
    for d in display_defs {
        if !units.get(&d.unit).is_some_and(|u| u.1.contains_key(&d.name)) {
            return Err(format!("<DisplayUnit unit=\"{}\" name=\"{}\"> is used by no variable", d.unit, d.name));
        }
    }
    if !variables.iter().any(|v| v.causality == Causality::Output) {
        return Err("the model has no output".into());
    }
    // The experiment's tolerance sets solver.rtol (unless the importer sets that): with the
    // default experiment the integrator must run at solver.rtol's start value.
    if let Some(rtol) = variables.iter().find(|v| v.name == "solver.rtol") {
        if rtol.start != Some(experiment.tolerance) {
            return Err(format!(
                "solver.rtol's start {:?} must equal the DefaultExperiment's tolerance {}",
                rtol.start, experiment.tolerance
            ));
        }
    }
    Ok(())
}

/// unit -> (its dimensions, display units used with it: name -> (factor, offset)).
pub(crate) type Units = BTreeMap<String, (Dims, BTreeMap<String, (f64, f64)>)>;

pub(crate) fn fmt_opt(x: Option<f64>) -> String {
    x.map(|x| format!("{x:?}")).unwrap_or_else(|| "-".into())
}

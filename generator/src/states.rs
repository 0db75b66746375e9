//! The continuous states of the source: `<States>`, their local variables and derivatives,
//! and the state names an output's `dependsOn` may use.

use super::*;

/// Every state element, then every derivative, after the variables.
pub(crate) fn append_states(variables: &mut Vec<Variable>, states: &[StateDecl]) {
    let mut state_index = Vec::new();
    for (d, s) in states.iter().enumerate() {
        for k in 0..s.len() {
            state_index.push(variables.len());
            variables.push(local(
                variables.len(),
                s.line,
                s.element_name(k),
                &s.unit,
                Some(s.nominal),
                &s.description,
                (d, k),
                None,
            ));
        }
    }
    let mut i = 0;
    for (d, s) in states.iter().enumerate() {
        for k in 0..s.len() {
            let description = format!("time derivative of {}", s.element_name(k));
            let name = format!("der({})", s.element_name(k));
            variables.push(local(
                variables.len(),
                s.line,
                name,
                &s.derivative_unit,
                None,
                &description,
                (d, k),
                Some(state_index[i]),
            ));
            i += 1;
        }
    }
}

/// A state or state derivative variable.
#[allow(clippy::too_many_arguments)]
pub(crate) fn local(
    vr: usize,
    line: usize,
    name: String,
    unit: &str,
    nominal: Option<f64>,
    description: &str,
    state: (usize, usize),
    derivative_of: Option<usize>,
) -> Variable {
    Variable {
        line,
        name,
        ty: Type::Real,
        declared_type: None,
        causality: Causality::Local,
        variability: "continuous",
        unit: Some(unit.to_string()),
        display_unit: None,
        start: None,
        min: None,
        max: None,
        nominal,
        description: description.to_string(),
        source: None,
        depends_on: Vec::new(),
        vr: vr as u32,
        state: Some(state),
        derivative_of,
    }
}

/// The `<State>`s; their units are added to `units`.
pub(crate) fn parse_states(root: &Elem, names: &BTreeSet<String>, units: &mut Units) -> Result<Vec<StateDecl>, String> {
    let mut states: Vec<StateDecl> = Vec::new();
    let Some(section) = root.child("States") else { return Ok(states) };
    for e in &section.children {
        if e.name != "State" {
            return Err(e.err("expected <State>"));
        }
        let name = e.req("name")?.to_string();
        let parts: Vec<&str> = name.split('.').collect();
        if parts.len() != 2 || !parts.iter().all(|p| is_identifier(p)) {
            return Err(e.err("state names are `component.symbol`, each an identifier"));
        }
        if let Some(k) = parts.iter().find(|p| RUST_KEYWORDS.contains(p)) {
            return Err(e.err(format!("`{k}` is a Rust keyword; choose another name")));
        }
        let layout = e.req("layout")?.to_string();
        if !is_identifier(&layout) {
            return Err(e.err("layout must be an identifier"));
        }
        if states.iter().any(|s| s.name == name || s.layout == layout) {
            return Err(e.err("state names and layouts must be unique"));
        }
        let integer = |key: &str| -> Result<Option<usize>, String> {
            e.attr(key)
                .map(|s| s.trim().parse::<usize>().map_err(|_| e.err(format!("{key}=\"{s}\" is not a count"))))
                .transpose()
        };
        let array = match (integer("count")?, integer("first")?) {
            (Some(0), _) => return Err(e.err("count must be at least 1")),
            (Some(count), first) => Some((count, first.unwrap_or(0))),
            (None, Some(_)) => return Err(e.err("first is for arrays (with count)")),
            (None, None) => None,
        };
        let unit = e.req("unit")?.to_string();
        let dims = parse_unit(&unit).map_err(|err| e.err(format!("unit \"{unit}\": {err}")))?;
        if dims.factor != 1.0 || dims.offset != 0.0 {
            return Err(e.err(format!("unit \"{unit}\" is not coherent SI")));
        }
        let derivative_unit = per_second(&unit);
        let ddims =
            parse_unit(&derivative_unit).map_err(|err| e.err(format!("unit of der: \"{derivative_unit}\": {err}")))?;
        let mut expected = dims.exponents;
        expected[2] -= 1;
        if ddims.exponents != expected || ddims.factor != 1.0 {
            return Err(e.err(format!("cannot write the unit of der({name}) as \"{unit}\" per second")));
        }
        let nominal = number(e, "nominal")?.ok_or_else(|| e.err("needs a nominal"))?;
        if nominal <= 0.0 {
            return Err(e.err("nominal must be positive"));
        }
        let description = e.attr("description").unwrap_or_default().to_string();
        if description.contains(['\n', '\r', '\t']) {
            return Err(e.err("the description must be one line"));
        }
        let decl = StateDecl { line: e.line, name, unit, derivative_unit, nominal, description, layout, array };
        for k in 0..decl.len() {
            let n = decl.element_name(k);
            if names.contains(&n) || names.contains(&format!("der({n})")) {
                return Err(e.err(format!("\"{n}\" is also a <Variable>")));
            }
        }
        for u in [&decl.unit, &decl.derivative_unit] {
            let dims = parse_unit(u).map_err(|err| e.err(err))?;
            units.entry(u.clone()).or_insert_with(|| (dims, BTreeMap::new()));
        }
        states.push(decl);
    }
    Ok(states)
}

/// `unit` divided by seconds, written as the source writes units: `Pa` -> `Pa/s`,
/// `m/s` -> `m/s2`, `m3/s` -> `m3/s2`.
pub(crate) fn per_second(unit: &str) -> String {
    if unit == "1" {
        return "1/s".into();
    }
    match unit.split_once('/') {
        None => format!("{unit}/s"),
        Some((num, "s")) => format!("{num}/s2"),
        Some((num, den)) => match den.strip_prefix('s').and_then(|e| e.parse::<i32>().ok()) {
            Some(e) => format!("{num}/s{}", e + 1),
            None => match den.strip_prefix('(').and_then(|d| d.strip_suffix(')')) {
                Some(inner) => format!("{num}/({inner}.s)"),
                None => format!("{num}/({den}.s)"),
            },
        },
    }
}

/// The variables a `dependsOn` entry names: an input, a state element (`spool.x`,
/// `brake_line.p[0]`), a range of an array's elements (`brake_line.p[1..16]`) or a whole
/// array (`brake_line.p`).
pub(crate) fn dependency(entry: &str, variables: &[Variable], states: &[StateDecl]) -> Result<Vec<usize>, String> {
    if let Some(j) = variables.iter().position(|x| x.name == entry && (x.causality == Causality::Input || x.is_state()))
    {
        return Ok(vec![j]);
    }
    let (base, range) = match entry.split_once('[') {
        Some((base, rest)) => {
            let r = rest.strip_suffix(']').and_then(|r| r.split_once("..")).ok_or("which is no input or state")?;
            let index = |s: &str| s.trim().parse::<usize>().map_err(|_| format!("\"{s}\" is no index"));
            (base, Some((index(r.0)?, index(r.1)?)))
        }
        None => (entry, None),
    };
    let (d, decl) = states
        .iter()
        .enumerate()
        .find(|(_, s)| s.name == base && s.array.is_some())
        .ok_or("which is no input or state")?;
    let (count, first) = decl.array.unwrap_or((1, 0));
    let (lo, hi) = range.unwrap_or((first, first + count - 1));
    if lo > hi || lo < first || hi >= first + count {
        return Err(format!("a range outside {}", decl.range_name()));
    }
    (lo - first..=hi - first)
        .map(|k| {
            variables
                .iter()
                .position(|v| v.is_state() && v.state == Some((d, k)))
                .ok_or_else(|| "an undeclared element".to_string())
        })
        .collect()
}

//! The variables, read from the FMU's own model description.

use std::sync::OnceLock;

use crate::common;

/// The get/set functions of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Base {
    Real,
    /// Integer and Enumeration.
    Integer,
    Boolean,
    String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Other,
}

/// One ScalarVariable.
#[derive(Debug, Clone)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub base: Base,
    pub causality: Causality,
    /// variability="tunable": a parameter that may be set between steps.
    pub tunable: bool,
    /// variability="continuous".
    pub continuous: bool,
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
}

impl Var {
    /// Whether `x` lies within the declared bounds.
    pub fn in_bounds(&self, x: f64) -> bool {
        self.min.is_none_or(|m| x >= m) && self.max.is_none_or(|m| x <= m)
    }
}

fn attribute<'a>(element: &'a str, attr: &str) -> Option<&'a str> {
    let key = format!(" {attr}=\"");
    let start = element.find(&key)? + key.len();
    Some(&element[start..start + element[start..].find('"')?])
}

/// Every ScalarVariable of the model description, in order.
pub fn variables() -> &'static [Var] {
    static VARS: OnceLock<Vec<Var>> = OnceLock::new();
    VARS.get_or_init(|| {
        let xml = common::model_description();
        let mut vars = Vec::new();
        let mut rest = xml.as_str();
        while let Some(i) = rest.find("<ScalarVariable ") {
            rest = &rest[i..];
            let end = rest.find("</ScalarVariable>").expect("closed ScalarVariable");
            let element = &rest[..end];
            let head = &element[..element.find('>').unwrap()];
            let body = &element[head.len()..];
            let base = if body.contains("<Real") {
                Base::Real
            } else if body.contains("<Integer") || body.contains("<Enumeration") {
                Base::Integer
            } else if body.contains("<Boolean") {
                Base::Boolean
            } else {
                Base::String
            };
            let causality = match attribute(head, "causality") {
                Some("parameter") => Causality::Parameter,
                Some("input") => Causality::Input,
                Some("output") => Causality::Output,
                _ => Causality::Other,
            };
            let num = |a: &str| attribute(body, a).and_then(|v| v.parse::<f64>().ok());
            vars.push(Var {
                name: attribute(head, "name").unwrap().to_string(),
                vr: attribute(head, "valueReference").unwrap().parse().unwrap(),
                base,
                causality,
                tunable: attribute(head, "variability") == Some("tunable"),
                continuous: attribute(head, "variability") == Some("continuous"),
                start: num("start"),
                min: num("min"),
                max: num("max"),
                nominal: num("nominal"),
            });
            rest = &rest[end..];
        }
        assert!(vars.len() > 50, "read {} variables", vars.len());
        vars
    })
}

/// The variable `name`.
pub fn var(name: &str) -> &'static Var {
    variables().iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}"))
}

/// The variable with this base type and value reference.
pub fn var_by_vr(base: Base, vr: u32) -> Option<&'static Var> {
    variables().iter().find(|v| v.base == base && v.vr == vr)
}

/// Value references of every output, in model description order.
pub fn output_vrs() -> &'static [u32] {
    static VRS: OnceLock<Vec<u32>> = OnceLock::new();
    VRS.get_or_init(|| variables().iter().filter(|v| v.causality == Causality::Output).map(|v| v.vr).collect())
}

/// The number of continuous states (`nx`): the unknowns of ModelStructure's <Derivatives>.
pub fn number_of_states() -> usize {
    static NX: OnceLock<usize> = OnceLock::new();
    *NX.get_or_init(|| {
        let xml = common::model_description();
        let start = xml.find("<Derivatives>").expect("ModelStructure declares the derivatives");
        let end = start + xml[start..].find("</Derivatives>").expect("closed Derivatives");
        xml[start..end].matches("<Unknown ").count()
    })
}

/// The number of event indicators (`ni`), from the root element.
pub fn number_of_event_indicators() -> usize {
    let xml = common::model_description();
    let root = &xml[xml.find("<fmiModelDescription").expect("root element")..];
    attribute(&root[..root.find('>').unwrap()], "numberOfEventIndicators").map_or(0, |n| n.parse().unwrap())
}

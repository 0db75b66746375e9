//! `<Terminals>` of the source: the FMU's physical and signal connectors, written as the FMI
//! 3.0 `terminalsAndIcons/terminalsAndIcons.xml` (schema `fmi3TerminalsAndIcons.xsd`), which
//! both FMUs carry (FMI 2.0.4 allows the folder; the file keeps `fmiVersion="3.0"`).
//!
//! Source format, one `<Terminal>` per connector:
//!
//! ```xml
//! <Terminals>
//!   <Terminal name="brake_port" matchingRule="plug" kind="_bpsv.HydraulicTransmissionLine" description="...">
//!     <Member variable="brake_port.p" member="p" kind="signal"/>
//!     <Member variable="brake_port.q" member="q" kind="inflow"/>
//!   </Terminal>
//! </Terminals>
//! ```
//!
//! Every member names an input or output of the source; `kind` is `signal`, `inflow` or
//! `outflow` (a flow member must be a Real input or output).

use super::*;

/// One `<Terminal>`.
pub(crate) struct Terminal {
    name: String,
    matching_rule: String,
    kind: Option<String>,
    description: String,
    members: Vec<Member>,
}

/// One `<Member>` of a terminal.
struct Member {
    variable: String,
    member: String,
    kind: String,
}

/// The terminals of the source (none without a `<Terminals>` section), checked against the
/// variables.
pub(crate) fn parse_terminals(root: &Elem, variables: &[Variable]) -> Result<Vec<Terminal>, String> {
    let mut terminals: Vec<Terminal> = Vec::new();
    for t in root.child("Terminals").map(|t| t.children.as_slice()).unwrap_or_default() {
        let name = t.req("name")?.to_string();
        if t.name != "Terminal" || !is_identifier(&name) || terminals.iter().any(|x| x.name == name) {
            return Err(t.err("expected <Terminal> with a unique identifier as name"));
        }
        let matching_rule = t.req("matchingRule")?.to_string();
        if !["plug", "bus", "sequence", "none"].contains(&matching_rule.as_str()) {
            return Err(t.err("matchingRule is plug, bus, sequence or none"));
        }
        let members = t.children.iter().map(|m| member(m, variables)).collect::<Result<Vec<_>, _>>()?;
        if members.is_empty() {
            return Err(t.err("a terminal needs at least one <Member>"));
        }
        terminals.push(Terminal {
            name,
            matching_rule,
            kind: t.attr("kind").map(str::to_string),
            description: t.attr("description").unwrap_or_default().to_string(),
            members,
        });
    }
    Ok(terminals)
}

/// A `<Member>`, naming an input or an output.
fn member(m: &Elem, variables: &[Variable]) -> Result<Member, String> {
    if m.name != "Member" {
        return Err(m.err("expected <Member>"));
    }
    let variable = m.req("variable")?.to_string();
    let v = variables
        .iter()
        .find(|v| v.name == variable)
        .ok_or_else(|| m.err(format!("variable \"{variable}\" is not declared")))?;
    if !matches!(v.causality, Causality::Input | Causality::Output) {
        return Err(m.err(format!("\"{variable}\" is a {}: members are inputs or outputs", v.causality.name())));
    }
    let kind = m.req("kind")?.to_string();
    if !["signal", "inflow", "outflow"].contains(&kind.as_str()) {
        return Err(m.err("kind is signal, inflow or outflow"));
    }
    let member = m.attr("member").unwrap_or(v.split().1).to_string();
    Ok(Member { variable, member, kind })
}

/// `terminalsAndIcons.xml`; `None` where the source declares no terminal.
pub(crate) fn terminals_and_icons(terminals: &[Terminal]) -> Option<String> {
    if terminals.is_empty() {
        return None;
    }
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(x, "<fmiTerminalsAndIcons fmiVersion=\"3.0\">\n  <Terminals>");
    for t in terminals {
        let _ = write!(x, "    <Terminal name=\"{}\" matchingRule=\"{}\"", esc(&t.name), esc(&t.matching_rule));
        if let Some(k) = &t.kind {
            let _ = write!(x, " terminalKind=\"{}\"", esc(k));
        }
        if !t.description.is_empty() {
            let _ = write!(x, " description=\"{}\"", esc(&t.description));
        }
        x.push_str(">\n");
        for m in &t.members {
            let _ = writeln!(
                x,
                "      <TerminalMemberVariable variableName=\"{}\" memberName=\"{}\" variableKind=\"{}\"/>",
                esc(&m.variable),
                esc(&m.member),
                esc(&m.kind)
            );
        }
        x.push_str("    </Terminal>\n");
    }
    x.push_str("  </Terminals>\n</fmiTerminalsAndIcons>\n");
    Some(x)
}

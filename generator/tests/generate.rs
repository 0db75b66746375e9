//! The generator against golden files and on sources it must refuse.
//!
//! The golden files are the generated outputs of the FMU's own source
//! (`modelDescription/BrakePressureServoValve.xml`), committed under `tests/golden/`: a
//! change of the source or of the generator shows in review as a change of them.
//! `BPSV_BLESS=1 cargo test -p bpsv-generator` rewrites them.

use std::path::PathBuf;

use bpsv_generator::generate;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn source() -> String {
    std::fs::read_to_string(repo().join(bpsv_generator::SOURCE)).expect("the model description source")
}

#[test]
fn the_fmus_source_generates_the_golden_files() {
    let g = generate(&source(), None).expect("the source is valid");
    let golden = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("golden");
    for (name, text) in [
        ("modelDescription.xml", &g.model_description),
        ("modelDescription3.xml", &g.model_description3),
        ("index.html", &g.documentation),
        ("variables.rs", &g.rust_code),
        ("terminalsAndIcons.xml", g.terminals_and_icons.as_ref().expect("the FMU declares terminals")),
    ] {
        let path = golden.join(name);
        if std::env::var_os("BPSV_BLESS").is_some() {
            std::fs::write(&path, text).unwrap();
            continue;
        }
        let expected = std::fs::read_to_string(&path).unwrap_or_default();
        if &expected != text {
            let line = expected.lines().zip(text.lines()).position(|(a, b)| a != b).unwrap_or(0) + 1;
            panic!("{name} differs from tests/golden/{name} from line {line} on (BPSV_BLESS=1 to accept)");
        }
    }
}

#[test]
fn the_guid_is_a_hash_of_the_interface() {
    let text = source();
    let a = generate(&text, None).unwrap().guid;
    assert_eq!(a, generate(&text, None).unwrap().guid, "deterministic");
    let reworded = text.replacen("electromagnetic torque coefficient (Eq 1)", "torque coefficient (Eq 1)", 1);
    assert_ne!(reworded, text, "the edit applies");
    assert_eq!(generate(&reworded, None).unwrap().guid, a, "a reworded description is the same interface");
    let restarted = text.replacen(r#"unit="N.m/A" start="0.9""#, r#"unit="N.m/A" start="1.1""#, 1);
    assert_ne!(restarted, text, "the edit applies");
    assert_ne!(generate(&restarted, None).unwrap().guid, a, "another start value is another interface");
    let prototype = generate(&text, Some("prototype")).unwrap();
    assert_ne!(prototype.guid, a, "another start value of `valve` is another interface");
    assert!(prototype.model_description.contains(r#"name="valve""#));
    let e = generate(&text, Some("no_such_valve")).unwrap_err();
    assert!(e.contains("`valve` has the items"), "{e}");
}

/// A minimal valid source with one input, one output and one parameter; `extra` is
/// inserted among the variables.
fn minimal(extra: &str) -> String {
    format!(
        r#"<Model modelName="M" modelIdentifier="M" version="1">
  <DefaultExperiment startTime="0" stopTime="1" tolerance="1e-6" stepSize="1e-3"/>
  <Variables>
    <Variable name="u" type="Real" causality="input" unit="A" displayUnit="mA" start="0" min="-1" max="1"/>
    <Variable name="y" type="Real" causality="output" unit="Pa" dependsOn="u"/>
    <Variable name="c.k" type="Real" causality="parameter" unit="N/m" start="2" min="0" source="chosen: test"/>
    {extra}
  </Variables>
</Model>
"#
    )
}

#[test]
fn a_minimal_source_generates_units_display_units_and_dependencies() {
    let g = generate(&minimal(""), None).expect("valid");
    let md = &g.model_description;
    assert!(md.contains(r#"<Unit name="A">"#) && md.contains(r#"<BaseUnit A="1"/>"#), "{md}");
    assert!(md.contains(r#"<DisplayUnit name="mA" factor="1000"/>"#), "mA from the prefix: {md}");
    assert!(md.contains(r#"<Unit name="N/m">"#) && md.contains(r#"<BaseUnit kg="1" s="-2"/>"#), "{md}");
    assert!(md.contains(r#"<Unknown index="2" dependencies="1" dependenciesKind="dependent"/>"#), "{md}");
    assert!(md.contains("<ModelExchange ") && md.contains("<CoSimulation "), "both interfaces");
    assert!(g.rust_code.contains("pub struct CParameters") && g.rust_code.contains("pub k: f64"));
}

/// `minimal` with a `<Terminals>` section after the variables.
fn with_terminals(terminals: &str) -> String {
    minimal("").replace("</Variables>", &format!("</Variables>\n  <Terminals>{terminals}</Terminals>"))
}

#[test]
fn calculated_parameters_and_terminals_are_generated() {
    let extra = r#"<Variable name="c.z" type="Real" causality="calculatedParameter" unit="N" source="chosen: test"/>"#;
    let g = generate(&minimal(extra), None).expect("valid");
    let md = &g.model_description;
    assert!(md.contains(r#"causality="calculatedParameter" variability="fixed" initial="calculated""#), "{md}");
    // A calculated parameter is an initial unknown (index 4), not an output.
    assert!(
        md.contains(
            r#"<InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="4"/>"#
        ),
        "{md}"
    );
    assert!(!md.contains(r#"<Unknown index="4" dependencies"#), "{md}");
    assert!(g.rust_code.contains("pub c_z: f64"), "a field of Outputs");
    assert!(g.terminals_and_icons.is_none(), "no terminals declared");
    let t = with_terminals(
        r#"<Terminal name="port" matchingRule="plug" kind="_test.Kind"><Member variable="u" kind="inflow"/><Member variable="y" member="p" kind="signal"/></Terminal>"#,
    );
    let x = generate(&t, None).expect("valid").terminals_and_icons.expect("terminals");
    assert!(x.contains(r#"<fmiTerminalsAndIcons fmiVersion="3.0">"#), "{x}");
    assert!(x.contains(r#"<Terminal name="port" matchingRule="plug" terminalKind="_test.Kind">"#), "{x}");
    assert!(x.contains(r#"<TerminalMemberVariable variableName="u" memberName="u" variableKind="inflow"/>"#), "{x}");
    assert!(x.contains(r#"variableName="y" memberName="p" variableKind="signal""#), "{x}");
}

#[test]
fn malformed_terminals_are_refused_with_the_line() {
    for (terminal, expected) in [
        (
            r#"<Terminal name="t" matchingRule="plug"><Member variable="nothing" kind="signal"/></Terminal>"#,
            "not declared",
        ),
        (
            r#"<Terminal name="t" matchingRule="plug"><Member variable="c.k" kind="signal"/></Terminal>"#,
            "members are inputs or outputs",
        ),
        (r#"<Terminal name="t" matchingRule="glue"><Member variable="u" kind="signal"/></Terminal>"#, "matchingRule"),
        (
            r#"<Terminal name="t" matchingRule="plug"><Member variable="u" kind="sideways"/></Terminal>"#,
            "kind is signal",
        ),
        (r#"<Terminal name="t" matchingRule="plug"></Terminal>"#, "at least one"),
    ] {
        let e = generate(&with_terminals(terminal), None).expect_err(terminal);
        assert!(e.contains(expected) && e.contains("line "), "{terminal}: {e}");
    }
}

#[test]
fn malformed_sources_are_refused_with_the_line() {
    let cases: [(&str, &str); 9] = [
        (r#"<Variable name="u" type="Real" causality="input" start="0"/>"#, "duplicate variable name"),
        (r#"<Variable name="v" type="Real" causality="input" unit="furlong" start="0"/>"#, "unit \"furlong\""),
        (r#"<Variable name="v" type="Real" causality="input" unit="mm" start="0"/>"#, "not coherent SI"),
        (r#"<Variable name="v" type="Real" causality="input" start="5" max="1"/>"#, "start=5 is outside"),
        (r#"<Variable name="p" type="Real" causality="parameter" start="1"/>"#, "needs a source"),
        (r#"<Variable name="v" type="Real" causality="output" start="1"/>"#, "no start value"),
        (r#"<Variable name="v" type="Integer" causality="parameter" start="1.5" source="x"/>"#, "32-bit integer"),
        (r#"<Variable name="type" type="Real" causality="input" start="0"/>"#, "Rust keyword"),
        (r#"<Variable name="w" type="Real" causality="output" dependsOn="nothing"/>"#, "dependsOn names \"nothing\""),
    ];
    for (extra, expected) in cases {
        let e = generate(&minimal(extra), None).expect_err(extra);
        assert!(e.contains(expected), "{extra}: {e}");
        assert!(e.contains("line "), "{extra}: the message names the line: {e}");
    }
}

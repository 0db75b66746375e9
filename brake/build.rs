//! Generates the brake FMU's interface from its one source (`modelDescription/MainGearBrake.xml`)
//! into `OUT_DIR` with the generator the valve uses (`generator/`): `variables.rs`,
//! `modelDescription.xml` (FMI 2.0), `modelDescription3.xml` (FMI 3.0) and `index.html`.

use std::path::{Path, PathBuf};

use bpsv_generator::generate;

/// The source, relative to this crate.
const SOURCE: &str = "modelDescription/MainGearBrake.xml";

fn main() {
    println!("cargo:rerun-if-changed={SOURCE}");
    println!("cargo:rerun-if-changed=build.rs");
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let text =
        std::fs::read_to_string(manifest.join(SOURCE)).unwrap_or_else(|e| fail(&format!("cannot read {SOURCE}: {e}")));
    let generated = generate(&text, None).unwrap_or_else(|e| fail(&e));
    write(&out.join("modelDescription.xml"), &generated.model_description);
    write(&out.join("modelDescription3.xml"), &generated.model_description3);
    write(&out.join("index.html"), &generated.documentation);
    write(&out.join("variables.rs"), &generated.rust_code);
    // Empty where the source declares no terminal: xtask packages the file only if it has content.
    write(&out.join("terminalsAndIcons.xml"), generated.terminals_and_icons.as_deref().unwrap_or(""));
}

fn fail(message: &str) -> ! {
    for line in message.lines() {
        println!("cargo:warning={SOURCE}: {line}");
    }
    eprintln!("error: {SOURCE}: {message}");
    std::process::exit(1);
}

fn write(path: &Path, contents: &str) {
    if std::fs::read_to_string(path).ok().as_deref() != Some(contents) {
        std::fs::write(path, contents).unwrap_or_else(|e| fail(&format!("cannot write {}: {e}", path.display())));
    }
}

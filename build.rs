//! Generates the FMU's interface from its one source (`modelDescription/`) into `OUT_DIR`
//! with the `bpsv-generator` crate (`generator/`): `variables.rs`, `modelDescription.xml`
//! (FMI 2.0), `modelDescription3.xml` (FMI 3.0), `index.html` and `terminalsAndIcons.xml`.
//! A malformed source fails the build with a message naming the line.

use bpsv_generator::{build_script, VALVE, VALVE_DEFAULT};

fn main() {
    println!("cargo:rerun-if-env-changed={VALVE_DEFAULT}");
    build_script(VALVE, std::env::var(VALVE_DEFAULT).ok().as_deref());
}

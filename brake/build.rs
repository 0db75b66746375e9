//! Generates the brake FMU's interface from its one source (`modelDescription/MainGearBrake.xml`)
//! into `OUT_DIR` with the generator the valve uses (`generator/`): `variables.rs`,
//! `modelDescription.xml` (FMI 2.0), `modelDescription3.xml` (FMI 3.0) and `index.html`.

use bpsv_generator::{build_script, Origin};

fn main() {
    build_script(Origin { source: "modelDescription/MainGearBrake.xml", tool: "main-gear-brake build.rs" }, None);
}

//! Shared by the integration tests: the packaged FMU, unpacked once per test process.
//!
//! The FMU is built by `cargo xtask fmu` (which `cargo xtask test` runs first); the tests
//! read it from `$BPSV_FMU` or `target/fmu/BrakePressureServoValve.fmu`.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The `.fmu` file; panics with what to do when it is missing.
pub fn fmu_path() -> PathBuf {
    let path = std::env::var_os("BPSV_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu/BrakePressureServoValve.fmu"));
    assert!(
        path.is_file(),
        "{} is missing: build it with `cargo xtask fmu` (or run all tests with `cargo xtask test`)",
        path.display()
    );
    path
}

/// The FMU unpacked into a fresh directory (once per process).
pub fn unpacked() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let fmu = fmu_path();
        // Under target/tmp, one directory per test process; those of finished processes
        // are removed (a test process has no teardown to remove its own).
        let root = Path::new(env!("CARGO_TARGET_TMPDIR"));
        for entry in std::fs::read_dir(root).into_iter().flatten().flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if let Some(pid) = name.strip_prefix("fmu-") {
                if !Path::new("/proc").join(pid).exists() {
                    let _ = std::fs::remove_dir_all(entry.path());
                }
            }
        }
        let dir = root.join(format!("fmu-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let file = std::fs::File::open(&fmu).expect("open the FMU");
        let mut zip = zip::ZipArchive::new(file).expect("the FMU is a zip file");
        zip.extract(&dir).expect("unzip the FMU");
        dir
    })
}

/// `modelDescription.xml` of the unpacked FMU.
pub fn model_description() -> String {
    std::fs::read_to_string(unpacked().join("modelDescription.xml")).expect("modelDescription.xml")
}

/// Value of the attribute `attr` of `element` (the text of one start tag).
pub fn attribute<'a>(element: &'a str, attr: &str) -> Option<&'a str> {
    let key = format!(" {attr}=\"");
    let start = element.find(&key)? + key.len();
    Some(&element[start..start + element[start..].find('"')?])
}

/// The value reference of `name`, read from the model description.
pub fn vr(name: &str) -> u32 {
    let xml = model_description();
    let key = format!("<ScalarVariable name=\"{name}\"");
    let start = xml.find(&key).unwrap_or_else(|| panic!("no variable {name} in the model description"));
    let element = &xml[start..start + xml[start..].find('>').expect("closed element")];
    attribute(element, "valueReference").and_then(|v| v.parse().ok()).expect("valueReference")
}

/// The GUID from the model description.
pub fn guid() -> String {
    let xml = model_description();
    let start = xml.find("<fmiModelDescription").expect("root element");
    attribute(&xml[start..], "guid").expect("guid").to_string()
}

/// The shared library inside the unpacked FMU.
pub fn binary() -> PathBuf {
    unpacked().join("binaries/linux64/BrakePressureServoValve.so")
}

//! Build tasks.
//!
//! - `cargo xtask fmu`: builds the release shared library and packages it twice
//!   (deterministic: same sources, same bytes): `target/fmu/BrakePressureServoValve.fmu`
//!   (FMI 2.0) and `target/fmu/fmi3/BrakePressureServoValve.fmu` (FMI 3.0). FMUs written
//!   after the library, the build script's files and this program are left as they are (every
//!   task that needs the FMU calls this; packaging takes seconds, cargo's no-op build does not).
//!   Also `target/fmu/MainGearBrake.fmu` (and `fmi3/`), the compiled brake, and
//!   `target/release/brake-rollout`, the campaigns' compiled rollout (`rollout/`).
//! - `cargo xtask test`: checks the formatting (`cargo fmt --check`), sets up the Python
//!   environment if needed, lints the Python (`ruff check`, ruff.toml), runs clippy
//!   (`--workspace --all-targets -- -D warnings`), builds the FMU (and the prototype-default FMU
//!   of `compat`), runs the Rust tests and the Python (fmpy) tests; fails if any fails.
//! - `cargo xtask validate`: builds the FMU and runs the validation through it with fmpy
//!   (`validation/validate.py`, and `validation/model_exchange.py` for
//!   `validation/INTERFACES.md`): regenerates `validation/REPORT.md`, `validation/figures/` and
//!   `validation/reference/`, and prints the key figures.
//! - `cargo xtask demo`: the same as `validate` (the paper's experiments and the report).
//! - `cargo xtask calibrate --data RIG.csv [--data ...] --fit NAME[,NAME...] [--start NAME=VALUE,...]
//!   [--set NAME=VALUE,...] [--input-hold] [--fit-delay | --no-fit-delay] [--delay SECONDS]
//!   [--targets TARGETS.toml] --out FIT.ssv`: builds the FMU and fits its parameters to rig
//!   data and step-metric targets (`validation/calibrate.py`, arguments passed through; exits
//!   with its exit code, 2 for bad input).
//! - `cargo xtask campaign --spec SPEC.toml --out RESULTS.parquet [--scheduler ADDRESS]
//!   [--workers N] [--rerun-failed]`: builds the FMU and runs the landing campaign of the spec
//!   on Dask, the code and FMUs shipped to the workers (`cosim/campaign.py`, arguments passed
//!   through; exits with its exit code, 2 for a bad spec, 3 for a cluster that cannot run it).
//! - `cargo xtask bench-campaign [--quick]`: builds the FMUs and the compiled rollout and runs
//!   the campaign benchmark (`cosim/campaign_bench.py`: the same campaign with the pythonfmu
//!   wheel, the compiled brake in master.py's loop and with the compiled rollout, on 1 and 2
//!   local workers), written into `validation/BENCHMARKS.md` as its last section (`cargo
//!   xtask bench` keeps that section as it is).
//! - `cargo xtask compat`: builds the FMU and the same source with the prototype as its
//!   default valve (`BPSV_VALVE=prototype`, `target/fmu/prototype/`), writes the
//!   compatibility folder in the FMI Cross-Check layout,
//!   `target/compat/fmus/2.0/<cs|me>/linux64/BrakePressureServoValve-rs/<crate version>/<model>/`
//!   (`validation/compat.py`: FMU, `_in.csv`, `_ref.csv`, `_ref.opt` and `ReadMe.txt` per
//!   experiment of the paper, valve and interface), and checks it with fmpy's
//!   `validate_vendor_repo`; fails if it finds a problem.
//! - `cargo xtask venv`: only the Python environment.
//!
//! `fmi-sys` runs bindgen, which needs libclang: the PyPI package `libclang` in
//! `<repo>/.venv` provides it, and every cargo invocation made here gets `LIBCLANG_PATH`
//! and `BINDGEN_EXTRA_CLANG_ARGS` pointing at it.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};

mod bench;
use bench::{bench, bench_campaign};

const PACKAGE: &str = "brake-pressure-servo-valve";
const MODEL_IDENTIFIER: &str = "BrakePressureServoValve";
/// Every FMU of the workspace: (package, model identifier), the valve first.
const FMUS: &[(&str, &str)] = &[(PACKAGE, MODEL_IDENTIFIER), ("main-gear-brake", "MainGearBrake")];
/// Packages excluded from `cargo xtask test` (benchmarks are run on their own).
const EXCLUDED_FROM_TESTS: &[&str] = &["bpsv-bench"];
/// PyPI packages of the test environment (fmpy pinned: the tests rely on its behaviour).
const PYTHON_PACKAGES: &[(&str, &str)] = &[
    ("libclang", "clang"),
    ("fmpy==0.3.32", "fmpy"),
    ("pytest", "pytest"),
    ("scipy", "scipy"),
    ("matplotlib", "matplotlib"),
    ("pythonfmu", "pythonfmu"),
    ("ruff", "ruff"),
    ("dask", "dask"),
    ("distributed", "distributed"),
    ("pandas", "pandas"),
    ("pyarrow", "pyarrow"),
    ("tqdm", "tqdm"),
];
/// Shared libraries the FMU binary may need: those of every Linux system.
const ALLOWED_NEEDED: &[&str] =
    &["libc.so.6", "libm.so.6", "libgcc_s.so.1", "libpthread.so.0", "libdl.so.2", "ld-linux-x86-64.so.2"];

type Result<T> = std::result::Result<T, String>;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result =
        match args.first().map(String::as_str) {
            Some("fmu") => build_fmu().map(|p| println!("{}", p.display())),
            Some("test") => test(),
            Some("demo") | Some("validate") => validate(),
            Some("bench") => bench(),
            Some("bench-campaign") => bench_campaign(),
            Some("venv") => venv().map(|v| println!("{}", v.root.display())),
            Some("calibrate") => return python_driver(&["validation", "calibrate.py"], &args[1..]),
            Some("campaign") => return python_driver(&["cosim", "campaign.py"], &args[1..]),
            Some("compat") => compat(),
            _ => Err("usage: cargo xtask <fmu|demo|validate|bench|bench-campaign|test|venv|calibrate|campaign|compat>"
                .into()),
        };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."))
}

/// Where the FMU is written; the tests read it from here (or from `$BPSV_FMU`).
fn fmu_path() -> PathBuf {
    repo().join("target").join("fmu").join(format!("{MODEL_IDENTIFIER}.fmu"))
}

fn run(cmd: &mut Command) -> Result<()> {
    let status = cmd.status().map_err(|e| format!("cannot run {cmd:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{cmd:?} failed ({status})"))
    }
}

fn output(cmd: &mut Command) -> Result<String> {
    let out = cmd.output().map_err(|e| format!("cannot run {cmd:?}: {e}"))?;
    if !out.status.success() {
        return Err(format!("{cmd:?} failed ({}): {}", out.status, String::from_utf8_lossy(&out.stderr)));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

// --- Python environment ------------------------------------------------------------------

struct Venv {
    root: PathBuf,
    python: PathBuf,
}

/// `<repo>/.venv` with the test packages, created or completed as needed.
fn venv() -> Result<Venv> {
    let root = repo().join(".venv");
    let python = root.join("bin").join("python");
    if !python.exists() {
        let base = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
        eprintln!("xtask: creating {}", root.display());
        run(Command::new(&base).args(["-m", "venv"]).arg(&root))?;
    }
    // One interpreter looks for every module (without importing it): a process per module,
    // each importing pandas or dask, took seconds on every call.
    let modules: Vec<&str> = PYTHON_PACKAGES.iter().map(|(_, module)| *module).collect();
    let found = output(
        Command::new(&python)
            .args([
                "-c",
                "import importlib.util, sys; print(' '.join(m for m in sys.argv[1:] if importlib.util.find_spec(m)))",
            ])
            .args(&modules),
    )
    .unwrap_or_default();
    let found: Vec<&str> = found.split_whitespace().collect();
    let missing: Vec<&str> =
        PYTHON_PACKAGES.iter().filter(|(_, module)| !found.contains(module)).map(|(package, _)| *package).collect();
    if !missing.is_empty() {
        eprintln!("xtask: installing {}", missing.join(" "));
        run(Command::new(&python).args(["-m", "pip", "install", "--quiet"]).args(&missing))?;
    }
    Ok(Venv { root, python })
}

impl Venv {
    /// `LIBCLANG_PATH` and `BINDGEN_EXTRA_CLANG_ARGS` for bindgen (fmi-sys).
    fn bindgen_env(&self) -> Result<Vec<(String, String)>> {
        let mut env = Vec::new();
        let lib = self.root.join("lib");
        let native = std::fs::read_dir(&lib)
            .map_err(|e| format!("{}: {e}", lib.display()))?
            .filter_map(|e| e.ok())
            .map(|e| e.path().join("site-packages").join("clang").join("native"))
            .find(|p| p.is_dir())
            .ok_or_else(|| format!("no clang/native in {} (PyPI package libclang)", lib.display()))?;
        env.push(("LIBCLANG_PATH".into(), native.display().to_string()));
        // The libclang wheel lacks the compiler's own headers (stddef.h): use gcc's.
        if let Ok(libgcc) = output(Command::new("gcc").arg("-print-libgcc-file-name")) {
            if let Some(dir) = Path::new(libgcc.trim()).parent() {
                let mut args = format!("-I{}", dir.join("include").display());
                if let Ok(extra) = std::env::var("BINDGEN_EXTRA_CLANG_ARGS") {
                    args = format!("{extra} {args}");
                }
                env.push(("BINDGEN_EXTRA_CLANG_ARGS".into(), args));
            }
        }
        Ok(env)
    }
}

fn cargo(env: &[(String, String)]) -> Command {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(repo());
    cmd.envs(env.iter().map(|(k, v)| (k, v)));
    cmd
}

// --- validate (and demo) -----------------------------------------------------------------

/// The FMU, then the validation through it with fmpy: the paper's experiments and the
/// characteristics beyond them, written to `validation/REPORT.md`, `validation/figures/` and
/// `validation/reference/`; both interfaces compared in `validation/INTERFACES.md`.
fn validate() -> Result<()> {
    let venv = venv()?;
    let fmu = build_fmu_with(&venv.bindgen_env()?)?;
    println!("{}", fmu.display());
    let validation = repo().join("validation");
    run(Command::new(&venv.python).arg(validation.join("validate.py")).arg(&fmu).current_dir(repo()))?;
    run(Command::new(&venv.python)
        .arg(validation.join("model_exchange.py"))
        .arg(&fmu)
        .arg(validation.join("INTERFACES.md"))
        .current_dir(repo()))
}

// --- compat ------------------------------------------------------------------------------

/// The FMU, then `validation/compat.py --fmu <it> --out target/compat`: the FMI Cross-Check
/// folder of the paper's experiments, checked with fmpy's `validate_vendor_repo` (its exit
/// code is the number of problems found).
fn compat() -> Result<()> {
    let venv = venv()?;
    let env = venv.bindgen_env()?;
    let fmu = build_fmu_with(&env)?;
    let prototype = build_prototype_fmu(&env)?;
    let out = repo().join("target").join("compat");
    run(Command::new(&venv.python)
        .arg(repo().join("validation").join("compat.py"))
        .arg("--fmu")
        .arg(&fmu)
        .arg("--prototype-fmu")
        .arg(&prototype)
        .arg("--out")
        .arg(&out)
        .current_dir(repo()))?;
    println!("{}", out.display());
    Ok(())
}

// --- calibrate and campaign -------------------------------------------------------------

/// The FMU, then `<script> --fmu <it> <args>` with the venv's Python, in the caller's
/// directory (so relative paths work); its exit code is ours. For `validation/calibrate.py`
/// and `cosim/campaign.py`.
fn python_driver(script: &[&str], args: &[String]) -> ExitCode {
    let prepared = venv().and_then(|venv| {
        let fmu = build_fmu_with(&venv.bindgen_env()?)?;
        Ok((venv, fmu))
    });
    let (venv, fmu) = match prepared {
        Ok(p) => p,
        Err(e) => {
            eprintln!("xtask: {e}");
            return ExitCode::FAILURE;
        }
    };
    let script = script.iter().fold(repo(), |path, part| path.join(part));
    match Command::new(&venv.python).arg(script).arg("--fmu").arg(&fmu).args(args).status() {
        Ok(status) => ExitCode::from(status.code().map_or(1, |c| u8::try_from(c).unwrap_or(1))),
        Err(e) => {
            eprintln!("xtask: cannot run {}: {e}", venv.python.display());
            ExitCode::FAILURE
        }
    }
}

// --- FMU ---------------------------------------------------------------------------------

/// Builds the release library and packages the FMU; returns its path.
fn build_fmu() -> Result<PathBuf> {
    let env = venv()?.bindgen_env()?;
    build_fmu_with(&env)
}

/// Builds every FMU of the workspace ([`FMUS`]) into `target/fmu/`, and the compiled rollout
/// of the campaigns (`target/release/brake-rollout`); returns the valve's FMU.
fn build_fmu_with(env: &[(String, String)]) -> Result<PathBuf> {
    let dir = fmu_path().parent().ok_or("no FMU directory")?.to_path_buf();
    for &(package, identifier) in &FMUS[1..] {
        let fmu = build_fmu_to(env, package, identifier, dir.join(format!("{identifier}.fmu")))?;
        eprintln!("{}", fmu.display());
    }
    run(cargo(env).args(["build", "--release", "-p", "brake-rollout", "--bin", "brake-rollout"]))?;
    build_fmu_to(env, PACKAGE, MODEL_IDENTIFIER, fmu_path())
}

/// The FMU with the prototype as its default valve (`BPSV_VALVE=prototype`, build.rs), in
/// its own target directory so that the default build is left alone, written to
/// `target/fmu/prototype/`: for the FMI Cross-Check folder, whose format carries no
/// parameter values.
fn build_prototype_fmu(env: &[(String, String)]) -> Result<PathBuf> {
    let mut env = env.to_vec();
    env.push(("BPSV_VALVE".into(), "prototype".into()));
    env.push(("CARGO_TARGET_DIR".into(), repo().join("target").join("prototype").display().to_string()));
    let fmu = fmu_path().parent().ok_or("no FMU directory")?.join("prototype").join(format!("{MODEL_IDENTIFIER}.fmu"));
    build_fmu_to(&env, PACKAGE, MODEL_IDENTIFIER, fmu)
}

/// Builds the release library of `package` with `env` and packages it as `fmu`, the FMU of
/// the model `identifier`.
fn build_fmu_to(env: &[(String, String)], package: &str, identifier: &str, fmu: PathBuf) -> Result<PathBuf> {
    let mut child = cargo(env)
        .args(["build", "--release", "--lib", "-p", package, "--message-format=json-render-diagnostics"])
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    let stdout = child.stdout.take().ok_or("no stdout")?;
    let (mut library, mut out_dir) = (None, None);
    for line in BufReader::new(stdout).lines() {
        let line = line.map_err(|e| e.to_string())?;
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(&line) else { continue };
        let ours = msg
            .get("package_id")
            .and_then(serde_json::Value::as_str)
            .is_some_and(|id| id.contains(&format!("#{package}@")) || id.starts_with(&format!("{package} ")));
        if !ours {
            continue;
        }
        match msg.get("reason").and_then(serde_json::Value::as_str) {
            Some("compiler-artifact") => {
                let files =
                    msg.get("filenames").and_then(serde_json::Value::as_array).map(Vec::as_slice).unwrap_or_default();
                if let Some(so) = files.iter().filter_map(serde_json::Value::as_str).find(|f| f.ends_with(".so")) {
                    library = Some(PathBuf::from(so));
                }
            }
            Some("build-script-executed") => {
                out_dir = msg.get("out_dir").and_then(serde_json::Value::as_str).map(PathBuf::from);
            }
            _ => {}
        }
    }
    let status = child.wait().map_err(|e| e.to_string())?;
    if !status.success() {
        return Err(format!("cargo build --release failed ({status})"));
    }
    let library = library.ok_or("cargo reported no cdylib")?;
    let out_dir = out_dir.ok_or("cargo reported no build script output directory")?;

    let binary = std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
    let needed = needed_libraries(&binary).map_err(|e| format!("{}: {e}", library.display()))?;
    let foreign: Vec<&String> = needed.iter().filter(|n| !ALLOWED_NEEDED.contains(&n.as_str())).collect();
    if !foreign.is_empty() {
        return Err(format!("{} needs {foreign:?}; an FMU may only need {ALLOWED_NEEDED:?}", library.display()));
    }
    let read = |name: &str| {
        let p = out_dir.join(name);
        std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))
    };
    // One binary, two FMUs: FMI 2.0 and, beside it in fmi3/, FMI 3.0 (the platform folder
    // named as each standard names it).
    let fmi3 = fmi3_path(&fmu)?;
    let sources = [
        library.clone(),
        out_dir.join("index.html"),
        out_dir.join("modelDescription.xml"),
        out_dir.join("modelDescription3.xml"),
        out_dir.join("terminalsAndIcons.xml"),
        std::env::current_exe().map_err(|e| e.to_string())?,
    ];
    if up_to_date(&[&fmu, &fmi3], &sources) {
        return Ok(fmu);
    }
    for (path, platform, description) in
        [(&fmu, "linux64", "modelDescription.xml"), (&fmi3, "x86_64-linux", "modelDescription3.xml")]
    {
        let mut entries = vec![
            (format!("binaries/{platform}/{identifier}.so"), binary.clone(), 0o755),
            ("documentation/index.html".to_string(), read("index.html")?, 0o644),
            ("modelDescription.xml".to_string(), read(description)?, 0o644),
        ];
        // The FMI 3.0 terminals file in both FMUs (FMI 2.0.4 allows the folder), where the
        // model description's source declares terminals.
        let terminals = read("terminalsAndIcons.xml")?;
        if !terminals.is_empty() {
            entries.push(("terminalsAndIcons/terminalsAndIcons.xml".to_string(), terminals, 0o644));
        }
        entries.sort_by(|a, b| a.0.cmp(&b.0));
        write_zip(path, &entries)?;
    }
    Ok(fmu)
}

/// Whether every FMU in `fmus` exists and was written after every file in `sources` was
/// (the library, the files the build script generated, this program, which packages them):
/// then packaging again would write the same bytes, and is skipped. Cargo rewrites the
/// library only when it rebuilds it.
fn up_to_date(fmus: &[&Path], sources: &[PathBuf]) -> bool {
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let Some(newest) =
        sources.iter().map(|p| modified(p)).collect::<Option<Vec<_>>>().and_then(|t| t.into_iter().max())
    else {
        return false;
    };
    fmus.iter().all(|f| modified(f).is_some_and(|t| t > newest))
}

/// The FMI 3.0 FMU beside the FMI 2.0 one `fmu`: `fmi3/` in its directory.
fn fmi3_path(fmu: &Path) -> Result<PathBuf> {
    let dir = fmu.parent().ok_or("no FMU directory")?;
    Ok(dir.join("fmi3").join(fmu.file_name().ok_or("no FMU file name")?))
}

/// The `DT_NEEDED` entries of an ELF shared library: the libraries it needs at load time
/// (what `ldd` resolves), read without running anything.
fn needed_libraries(binary: &[u8]) -> Result<Vec<String>> {
    let elf = goblin::elf::Elf::parse(binary).map_err(|e| format!("not a readable ELF file: {e}"))?;
    Ok(elf.libraries.iter().map(|l| l.to_string()).collect())
}

/// A zip with fixed timestamps and permissions, entries in the given order.
fn write_zip(path: &Path, entries: &[(String, Vec<u8>, u32)]) -> Result<()> {
    use zip::write::SimpleFileOptions;
    let dir = path.parent().ok_or("no parent directory")?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let tmp = path.with_extension("fmu.tmp");
    let file = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    for (name, data, mode) in entries {
        let options = SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .compression_level(Some(6))
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(*mode);
        zip.start_file(name.as_str(), options).map_err(|e| e.to_string())?;
        zip.write_all(data).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    // Readers never see a half-written FMU.
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

// --- tests -------------------------------------------------------------------------------

/// Runs `cmd`, echoing its output, and returns whether it succeeded and the lines for
/// which `keep` is true.
fn run_echo(cmd: &mut Command, keep: impl Fn(&str) -> bool) -> Result<(bool, Vec<String>)> {
    let mut child = cmd.stdout(Stdio::piped()).spawn().map_err(|e| format!("cannot run {cmd:?}: {e}"))?;
    let stdout = child.stdout.take().ok_or("no stdout")?;
    let mut kept = Vec::new();
    for line in BufReader::new(stdout).lines() {
        let line = line.map_err(|e| e.to_string())?;
        println!("{line}");
        if keep(&line) {
            kept.push(line);
        }
    }
    let status = child.wait().map_err(|e| e.to_string())?;
    Ok((status.success(), kept))
}

/// Whether this is a CI run (`CI=true`, as GitHub, GitLab and `.ci/run`'s callers set it).
fn on_ci() -> bool {
    std::env::var("CI").as_deref() == Ok("true")
}

/// A check whose tool is missing: an error on CI (where nothing is skipped in silence:
/// `.ci/run` installs the tool), a notice that the check did not run elsewhere.
fn tool_missing(what: &str) -> Result<()> {
    if on_ci() {
        return Err(format!("{what} and CI=true: the check cannot be skipped"));
    }
    println!("xtask: NOT RUN: {what}");
    Ok(())
}

/// `cargo fmt --check` over the workspace (rustfmt.toml): an error naming the command to
/// run when the sources are not formatted; when rustfmt is not installed, an error under
/// `CI=true` and a notice otherwise.
fn check_format() -> Result<()> {
    let installed = cargo(&[]).args(["fmt", "--version"]).stdout(Stdio::null()).stderr(Stdio::null()).status();
    if !installed.is_ok_and(|s| s.success()) {
        return tool_missing("rustfmt is not installed (rustup component add rustfmt): formatting not checked");
    }
    let status = cargo(&[]).args(["fmt", "--all", "--check"]).stdout(Stdio::null()).status();
    match status {
        Ok(s) if s.success() => Ok(()),
        _ => Err("the sources are not formatted as rustfmt.toml says: run `cargo fmt --all`".into()),
    }
}

/// `ruff check` over the repository's Python (ruff.toml): an error when it finds anything.
fn check_python(venv: &Venv) -> Result<()> {
    let status = Command::new(&venv.python).args(["-m", "ruff", "check", "--quiet", "."]).current_dir(repo()).status();
    match status {
        Ok(s) if s.success() => Ok(()),
        Ok(_) => Err("ruff check found problems in the Python (listed above; ruff.toml)".into()),
        Err(e) => Err(format!("cannot run ruff: {e}")),
    }
}

/// `cargo clippy --workspace --all-targets -- -D warnings` (release profile, whose build the
/// tests reuse); when clippy is not installed, an error under `CI=true` and a notice otherwise.
fn check_lints(env: &[(String, String)]) -> Result<()> {
    let installed = cargo(&[]).args(["clippy", "--version"]).stdout(Stdio::null()).stderr(Stdio::null()).status();
    if !installed.is_ok_and(|s| s.success()) {
        return tool_missing("clippy is not installed (rustup component add clippy): lints not checked");
    }
    let status =
        cargo(env).args(["clippy", "--release", "--workspace", "--all-targets", "--", "-D", "warnings"]).status();
    match status {
        Ok(s) if s.success() => Ok(()),
        _ => Err("clippy found warnings (cargo clippy --workspace --all-targets -- -D warnings)".into()),
    }
}

fn test() -> Result<()> {
    check_format()?;
    let venv = venv()?;
    check_python(&venv)?;
    let mut env = venv.bindgen_env()?;
    check_lints(&env)?;
    let fmu = build_fmu_with(&env)?;
    println!("xtask: FMU {} (FMI 3.0: {})", fmu.display(), fmi3_path(&fmu)?.display());
    let prototype = build_prototype_fmu(&env)?;
    println!("xtask: FMU with the prototype as default valve {}", prototype.display());
    env.push(("BPSV_FMU".into(), fmu.display().to_string()));
    env.push(("BPSV_FMU3".into(), fmi3_path(&fmu)?.display().to_string()));
    env.push(("BPSV_FMU_PROTOTYPE".into(), prototype.display().to_string()));

    // One profile for the FMU and the tests: the release build above is reused.
    let mut cmd = cargo(&env);
    cmd.args(["test", "--release", "--workspace"]);
    let members = output(cargo(&env).args(["metadata", "--no-deps", "--format-version", "1"]))?;
    for p in EXCLUDED_FROM_TESTS {
        if members.contains(&format!("\"name\":\"{p}\"")) {
            cmd.args(["--exclude", p]);
        }
    }
    let (rust_ok, rust_summary) = run_echo(&mut cmd, |l| l.starts_with("test result:"))?;

    let (py_ok, py_summary) = run_echo(
        Command::new(&venv.python)
            .args(["-m", "pytest", "tests/python", "-q", "-rfE"])
            .current_dir(repo())
            .envs(env.iter().map(|(k, v)| (k, v))),
        |l| l.contains(" passed") || l.contains(" failed") || l.contains(" error") || l.contains("no tests ran"),
    )?;

    // Closing lines in the plain "N passed, N failed" form.
    let mut rust = Counts::default();
    for l in &rust_summary {
        rust.add(l);
    }
    let mut python = Counts::default();
    for l in &py_summary {
        python.add(l);
    }
    println!("\n==== cargo test: {} test binaries ====", rust_summary.len());
    println!("rust: {}", rust.line());
    println!("==== pytest ====");
    println!("python: {}", python.line());
    match (rust_ok, py_ok) {
        (true, true) => Ok(()),
        (false, true) => Err("cargo test failed".into()),
        (true, false) => Err("pytest failed".into()),
        (false, false) => Err("cargo test and pytest failed".into()),
    }
}

/// Test counts read from the closing lines of cargo test ("test result: ok. 5 passed; 0
/// failed; ...") and pytest ("12 passed, 1 skipped in 4.47s").
#[derive(Default)]
struct Counts {
    passed: u64,
    failed: u64,
    skipped: u64,
}

impl Counts {
    fn add(&mut self, line: &str) {
        let words: Vec<&str> =
            line.split(|c: char| c == ',' || c == ';' || c.is_whitespace()).filter(|w| !w.is_empty()).collect();
        for pair in words.windows(2) {
            let Ok(n) = pair[0].parse::<u64>() else { continue };
            match pair[1] {
                "passed" => self.passed += n,
                "failed" | "error" | "errors" => self.failed += n,
                "skipped" | "ignored" => self.skipped += n,
                _ => {}
            }
        }
    }

    fn line(&self) -> String {
        format!("{} passed, {} failed, {} skipped", self.passed, self.failed, self.skipped)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn needed_libraries_of_this_test_binary_include_libc() {
        let binary = std::fs::read(std::env::current_exe().unwrap()).unwrap();
        let needed = super::needed_libraries(&binary).unwrap();
        assert!(needed.iter().any(|n| n == "libc.so.6"), "{needed:?}");
        assert!(super::needed_libraries(b"\x7fELF not really").is_err());
    }
}

//! `brake-rollout --valve VALVE.fmu --brake BRAKE.fmu`: one closed-loop landing per line of
//! standard input (a JSON object, the fields of `brake_rollout::rollout::Run`), one row per
//! line on standard output (a JSON object, `brake_rollout::rollout::row`), in order, flushed
//! after each: a campaign's worker keeps one such process and feeds it run after run. The
//! FMUs are unzipped and loaded once; every run instantiates them afresh. A run that fails
//! gives a row with its status; the process goes on. Exit code 2 for FMUs that cannot be
//! loaded or bad arguments.
//!
//! `brake-rollout law`: the anti-skid law alone, for the comparison with the Python law: one
//! JSON object `{"gains": {...}, "inputs": [[t, h, slip, a_wheel, v], ...]}` in, `{"current":
//! [...]}` out.

use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use brake_rollout::antiskid::{AntiSkidLaw, Gains};
use brake_rollout::fmu::{Fmu, Messages};
use brake_rollout::rollout::row;

const USAGE: &str =
    "usage: brake-rollout --valve VALVE.fmu --brake BRAKE.fmu < runs.jsonl | brake-rollout law < law.json";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = if args.first().map(String::as_str) == Some("law") { law() } else { rollouts(&args) };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("brake-rollout: {e}");
            ExitCode::from(2)
        }
    }
}

fn rollouts(args: &[String]) -> Result<(), String> {
    let (mut valve, mut brake) = (None, None);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let slot = match a.as_str() {
            "--valve" => &mut valve,
            "--brake" => &mut brake,
            _ => return Err(format!("unknown argument {a:?}; {USAGE}")),
        };
        *slot = Some(PathBuf::from(it.next().ok_or(USAGE)?));
    }
    let (Some(valve), Some(brake)) = (valve, brake) else { return Err(USAGE.into()) };
    Messages::install();
    let valve = Fmu::load(&valve)?;
    let brake = Fmu::load(&brake)?;
    let stdout = std::io::stdout();
    for line in std::io::stdin().lock().lines() {
        let line = line.map_err(|e| e.to_string())?;
        if line.trim().is_empty() {
            continue;
        }
        let out = row(&valve, &brake, &line);
        let mut lock = stdout.lock();
        writeln!(lock, "{out}").and_then(|()| lock.flush()).map_err(|e| e.to_string())?;
    }
    Ok(())
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct LawInput {
    #[serde(default)]
    gains: Gains,
    inputs: Vec<[f64; 5]>,
}

fn law() -> Result<(), String> {
    let input: LawInput = serde_json::from_reader(std::io::stdin().lock()).map_err(|e| e.to_string())?;
    let mut law = AntiSkidLaw::new(input.gains);
    let current: Vec<f64> = input.inputs.iter().map(|&[t, h, s, a, v]| law.command(t, h, s, a, v)).collect();
    println!("{}", serde_json::json!({ "current": current }));
    Ok(())
}

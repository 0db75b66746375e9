"""The validation report: the paper's experiments (Zhang et al. 2021, Table 2, Figures 8,
10, 11, rig of Table 3) and the characteristics beyond them, through the packaged FMU with
fmpy. Regenerates validation/REPORT.md, validation/figures/*.png and
validation/reference/*.csv; prints progress and the key figures.

    python validation/validate.py [path/to/BrakePressureServoValve.fmu]

(`cargo xtask validate` builds the FMU and runs this.) Each study runs the FMU
(report/experiments.py), measures the runs (report/metrics.py), draws its figure
(report/figures.py) and writes its section (report/markdown.py).
"""

import os
import sys
import time
from typing import Any

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fmpy  # noqa: E402

import demo  # noqa: E402
from report import experiments, figures, markdown, port  # noqa: E402
from report import metrics as measure  # noqa: E402
from report.figures import FIGURES, PAPER_OVERSHOOT  # noqa: E402
from report.numbers import hz  # noqa: E402
from rig import FMU, REFERENCE, REPO, STATIC_CURRENTS, TITLES, VALVES, Rig  # noqa: E402

REPORT = os.path.join(HERE, "REPORT.md")
SPOOL = ("A1", "A2", "K", "x_v0", "x_max")  # the spool's parameters in Eq 18


class Progress:
    """Prints a message with the seconds since the start."""

    def __init__(self) -> None:
        self.t0 = time.perf_counter()

    def __call__(self, msg: str) -> None:
        print(f"[{time.perf_counter() - self.t0:6.1f} s] {msg}", flush=True)


def static_study(rig: Rig, log: Progress) -> tuple[str, dict[str, Any]]:
    data, fallback = experiments.static_equilibria(rig, log)
    experiments.write_static_reference(data)
    static_figures = {key: measure.static_figures(STATIC_CURRENTS, d["p_brake"]) for key, d in data.items()}
    fine = experiments.fine_characteristic(rig)
    path = figures.static_characteristic(STATIC_CURRENTS, data, static_figures, rig.p_supply)
    section = markdown.static_section(static_figures, fallback, len(data), path, rig.p_supply)
    return section, {"data": data, "figures": static_figures, "fine": fine, "fallback": fallback}


def paper_study(rig: Rig, static: dict[str, Any], log: Progress) -> tuple[str, dict[str, Any]]:
    runs, accuracy = experiments.paper_runs(rig, log)
    steps = {key: measure.step_metrics(runs[key], p) for key, p in experiments.step_statics(rig).items()}
    sizes = experiments.step_sizes(rig, log)
    fine_i, fine = static["fine"]
    ramp = {
        valve: measure.ramp_metrics(
            runs[("ramp_40mA", valve)], fine_i, fine[valve], static["figures"][(valve, rig.p_supply)]["slope"], statics
        )
        for valve, statics in experiments.ramp_statics(rig).items()
    }
    paths = {name: figures.step(name, runs, steps) for name in ("step_20mA", "step_40mA")}
    paths["ramp_40mA"] = figures.ramp(runs, ramp)
    # the overview figure of validation/demo.py, kept current
    demo_keys = {"step_20mA": 0.02, "step_40mA": 0.04, "ramp_40mA": "ramp"}
    demo.plot({(demo_keys[n], v): r for (n, v), r in runs.items()})
    paper = {"runs": runs, "accuracy": accuracy, "steps": steps, "ramp": ramp, "sizes": sizes}
    return markdown.paper_section(paper, static, paths, rig.parameter("spool.x_max"), rig.p_supply), paper


def frequency_study(rig: Rig, static: dict[str, Any], log: Progress) -> tuple[str, dict[int, dict[str, Any]]]:
    out = experiments.frequency_runs(rig, log)
    for entry in out.values():
        measure.frequency_metrics(entry)
    path = figures.frequency_response(out)
    return markdown.frequency_section(out, static, path, rig.parameter("spool.underlap"), rig.p_supply), out


def a2_study(rig: Rig, log: Progress) -> str:
    cases = experiments.a2_runs(rig, log)
    spool = {n: rig.parameter(f"spool.{n}") for n in SPOOL}
    for row in cases:
        measure.a2_metrics(row, spool, rig.p_supply)
    path = figures.a2_sweep(cases, rig.p_supply)
    return markdown.a2_section(cases, path, spool, rig.p_supply)


def sensitivity_study(rig: Rig, steps: dict, log: Progress) -> str:
    chosen, reread = experiments.sensitivity_parameters()
    results = experiments.sensitivity_runs(rig, chosen, reread, log)
    for (valve, _), entry in results.items():
        entry["influence"] = measure.influence(entry["cases"], steps[("step_40mA", valve)])
    most_influential = {
        valve: [(p["name"], results[(valve, p["name"])]) for p in measure.ranked(chosen, results, valve)[:12]]
        for valve in VALVES
    }
    path = figures.sensitivity(most_influential, steps)
    return markdown.sensitivity_section(chosen, reread, results, steps, path)


def print_summary(steps: dict, ramp: dict, static: dict, freq: dict, p_supply: float) -> None:
    """The demonstration's summary (validation/demo.py) on the console."""
    print()
    print("| experiment | valve | steady pb [MPa] | overshoot | paper | rise 10-90 % [ms] | peak time [ms] "
          "| settling 2 % [ms] |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for (name, valve), f in steps.items():
        paper_value = f"{PAPER_OVERSHOOT[valve] * 100:.0f} %" if name == "step_40mA" else "-"
        print(f"| {TITLES[name]} | {VALVES[valve]} | {f['steady'] / 1e6:.3f} | {f['overshoot'] * 100:.1f} % "
              f"| {paper_value} | {f['rise_time'] * 1e3:.1f} | {f['peak_time'] * 1e3:.0f} "
              f"| {f['settling_time'] * 1e3:.0f} |")
    print()
    for valve, q in ramp.items():
        print(f"40 mA ramp, {VALVES[valve]}: peak {q['peak'] / 1e6:.3f} MPa, turning points rising / falling "
              f"{q['osc'][0]} / {q['osc'][1]}")
    for valve in VALVES:
        f = static["figures"][(valve, p_supply)]
        e = freq[valve]
        print(f"{VALVES[valve]}: static slope {f['slope'] / 1e9:.4f} MPa/mA, threshold {f['threshold'] * 1e3:.2f} mA, "
              f"linearity {f['linearity'] * 100:.2f} %; -3 dB {hz(e['bw'])} Hz, -90 deg {hz(e['f90'])} Hz "
              "(linearisation)")


def main() -> None:
    fmu = sys.argv[1] if len(sys.argv) > 1 else FMU
    log = Progress()
    os.makedirs(REFERENCE, exist_ok=True)
    os.makedirs(FIGURES, exist_ok=True)
    rig = Rig(fmu)
    log(f"FMU {os.path.relpath(fmu, REPO)} (GUID {rig.md.guid})")
    try:
        static_md, static = static_study(rig, log)
        paper_md, paper = paper_study(rig, static, log)
        freq_md, freq = frequency_study(rig, static, log)
        a2_md = a2_study(rig, log)
        sens_md = sensitivity_study(rig, paper["steps"], log)
        probes = experiments.regression_probes(rig, paper["runs"][("step_40mA", 1)], log)
        ref_md = markdown.reference_section(paper["accuracy"], probes)
    finally:
        rig.close()
    port_md = port.port_study(fmu, log)
    steps, ramp = paper["steps"], paper["ramp"]
    summary = markdown.summary_rows(steps, ramp, static, freq, rig.p_supply)
    sections = [paper_md, static_md, freq_md, a2_md, sens_md, ref_md]
    with open(REPORT, "w") as f:
        f.write(markdown.report(rig.md.guid, fmpy.__version__, summary, sections) + "\n" + port_md)
    print_summary(steps, ramp, static, freq, rig.p_supply)
    figure_count, csv_count = len(os.listdir(FIGURES)), len(os.listdir(REFERENCE))
    log(f"wrote {os.path.relpath(REPORT, REPO)}, {figure_count} figures, {csv_count} reference CSVs")


if __name__ == "__main__":
    main()

"""The campaign benchmark (`cargo xtask bench-campaign`, into validation/BENCHMARKS.md): one
spec run side by side with the pythonfmu wheel in master.py's loop, the compiled brake in
master.py's loop and the compiled brake in the compiled rollout, on a LocalCluster of 1 and
of 2 workers; runs per second, CPU seconds per run (the worker processes and, for the
compiled rollout, their brake-rollout processes), the time split inside the runs. Prints a
Markdown section.

    python cosim/campaign_bench.py [--quick] [--fmu VALVE.fmu]
"""
import argparse
import os
import platform
import sys
import tempfile
import time

import pandas as pd

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import campaign  # noqa: E402
import campaign_report  # noqa: E402
import master  # noqa: E402
from campaign_spec import COMPILED_BRAKE_FMU, load_spec  # noqa: E402

# campaign_throughput.toml's runs (TSBPSV, wet, 40 m/s: stops of 5.3 s), twice as many samples
SPEC = """valves = ["TSBPSV"]
runways = ["wet"]
speeds = [40.0]
samples = {samples}
seed = 1
"""
CONFIGURATIONS = (
    ("pythonfmu wheel, master.py", 'brake = "python"\n'),
    ("compiled brake, master.py", 'brake = "fmu"\nrollout = "python"\n'),
    ("compiled brake, compiled rollout", 'brake = "fmu"\nrollout = "compiled"\n'),
)
COMPILED_SUMMARY = os.path.join(HERE, "results", "campaign_compiled.summary.md")


def cpu_seconds() -> float:
    """User and system CPU seconds of this process and of its live child processes (a
    worker's brake-rollout); run on each worker."""
    import os as _os

    def of(pid: int) -> float:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / _os.sysconf("SC_CLK_TCK")

    total = of(_os.getpid())
    for task in _os.listdir(f"/proc/{_os.getpid()}/task"):
        try:
            with open(f"/proc/{_os.getpid()}/task/{task}/children") as f:
                total += sum(of(int(p)) for p in f.read().split())
        except OSError:
            pass
    return total


def measure(spec_text: str, workers: int, valve_fmu: str, wheel: str, tmp: str, tag: str) -> dict:
    """One campaign of the spec on a new LocalCluster: runs/s from the first submission to the
    last row (the cluster's start-up left out), CPU seconds per run, the rows."""
    path = os.path.join(tmp, f"{tag}.toml")
    with open(path, "w") as f:
        f.write(spec_text)
    spec = load_spec(path, valve_fmu)
    out = os.path.join(tmp, f"{tag}.parquet")
    client = campaign.connect(None, workers)
    try:
        client.wait_for_workers(workers)
        cpu0 = sum(client.run(cpu_seconds).values())
        t0 = time.perf_counter()
        counts = campaign.run_campaign(spec, out, client, valve_fmu, wheel, brake_fmu=COMPILED_BRAKE_FMU)
        wall = time.perf_counter() - t0
        cpu = sum(client.run(cpu_seconds).values()) - cpu0
    finally:
        client.close()
        client.cluster.close()
    rows = pd.read_parquet(out)
    assert counts["ok"] == len(rows), rows["status"].tolist()
    return dict(rate=len(rows) / wall, cpu=cpu / len(rows), rows=rows, wall=wall)


def section(results: dict, runs: int, repeats: int, load: list[str]) -> str:
    """The Markdown section: per configuration and number of workers the best of the
    repetitions (the highest rate, the least CPU per run, the rows of that one)."""
    best = {k: {**min(r, key=lambda m: m["cpu"]), "rate": max(m["rate"] for m in r)} for k, r in results.items()}
    base = CONFIGURATIONS[0][0]
    lines = [
        "## Landing campaigns: the pythonfmu wheel against the compiled brake and rollout",
        "",
        f"`cosim/campaign_bench.py` (`cargo xtask bench-campaign`): {runs} rollouts of the same spec (TSBPSV, wet, "
        "40 m/s, stops of 5.3 s at 1 ms, samples drawn from the default tolerance table) as a campaign "
        "(`cosim/campaign.py`'s `run_campaign`) on a Dask LocalCluster of 1 and of 2 worker processes (one thread "
        f"each); best of {repeats}. Runs/s from the first submission to the last row (the cluster's start-up left "
        "out, the compiled rollout's process start and FMU extraction in); CPU s per run: the worker processes' "
        "and their brake-rollout processes' user + system time over the runs (the per-core cost, less noisy than "
        "wall time on a shared machine). The three give the same stop distances within 0.5 % (pythonfmu wheel "
        "against the compiled brake) and bit for bit (master.py against the compiled rollout).",
        "",
        "| brake and loop | runs/s, 1 worker | CPU s per run | runs per CPU s | vs. pythonfmu wheel "
        "| runs/s, 2 workers | 2 workers / 1 |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, _ in CONFIGURATIONS:
        one, two = best[(name, 1)], best[(name, 2)]
        gain = best[(base, 1)]["cpu"] / one["cpu"]
        lines.append(f"| {name} | {one['rate']:.2f} | {one['cpu']:.3f} | {1 / one['cpu']:.2f} | {gain:.1f}× "
                     f"| {two['rate']:.2f} | {two['rate'] / one['rate']:.2f} |")
    lines += ["", "Time inside the runs (the rows' `time_valve`, `time_wheel`, `time_master`; 1 worker), "
              "mean per run:", "", "| brake and loop | valve FMU | brake / wheel FMU | master | "
              "valve | brake | master |", "|---|---:|---:|---:|---:|---:|---:|"]
    for name, _ in CONFIGURATIONS:
        rows = best[(name, 1)]["rows"]
        split = campaign_report.time_split(rows)
        mean = {k: rows[f"time_{k}"].mean() for k in ("valve", "wheel", "master")}
        lines.append(f"| {name} | {mean['valve'] * 1e3:.0f} ms | {mean['wheel'] * 1e3:.0f} ms "
                     f"| {mean['master'] * 1e3:.0f} ms | {100 * split['valve']:.0f} % | {100 * split['wheel']:.0f} % "
                     f"| {100 * split['master']:.0f} % |")
    lines += ["", f"Load average before and after: {load[0]} and {load[1]} "
              f"({os.cpu_count()} logical cores, {platform.processor() or platform.machine()})."]
    if os.path.isfile(COMPILED_SUMMARY):
        with open(COMPILED_SUMMARY) as f:
            last = [line for line in f.read().splitlines() if "runs/s" in line]
        if last:
            lines += ["", "The 360-run campaign of `cosim/campaign_compiled.toml` (run on its own, not here: "
                      "`cosim/results/campaign_compiled.summary.md`): " + last[-1]]
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="one repetition of 8 runs")
    ap.add_argument("--fmu", default=master.VALVE_FMU)
    a = ap.parse_args()
    samples, repeats = (8, 1) if a.quick else (24, 2)
    tmp = tempfile.mkdtemp()
    wheel = master.build_wheel(tmp)
    results: dict = {}
    load = [" ".join(f"{x:.1f}" for x in os.getloadavg())]
    for k in range(repeats):
        for workers in (1, 2):
            for c, (name, keys) in enumerate(CONFIGURATIONS):
                tag = f"r{k}w{workers}c{c}"
                m = measure(SPEC.format(samples=samples) + keys, workers, os.path.abspath(a.fmu), wheel, tmp, tag)
                results.setdefault((name, workers), []).append(m)
                print(f"{name}, {workers} workers: {m['rate']:.2f} runs/s, {m['cpu']:.3f} CPU s per run",
                      file=sys.stderr, flush=True)
    load.append(" ".join(f"{x:.1f}" for x in os.getloadavg()))
    print(section(results, samples, repeats, load))


if __name__ == "__main__":
    main()

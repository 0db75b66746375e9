"""Landing campaigns: every combination of valve, runway, speed, mass, anti-skid gains and
valve sample of SPEC.toml is one closed-loop rollout (cosim/master.py), each a task on Dask.
Results go to RESULTS.parquet as runs finish; a rerun runs only what is missing.

    python cosim/campaign.py --spec SPEC.toml --out RESULTS.parquet [--scheduler tcp://host:8786] [--workers N]
                             [--rerun-failed]

(`cargo xtask campaign ...` builds the valve FMU first and runs this with the project's venv.)
The code and the FMUs travel to the cluster with the campaign (cosim/campaign_cluster.py),
and with rollout = "compiled" (the default for the compiled brake) the
compiled rollout, target/release/brake-rollout (`cargo xtask fmu` builds it; this command
runs `cargo build --release -p brake-rollout` when it is missing; --rollout-bin for another).
--rerun-failed runs again the runs RESULTS.parquet holds as failed, and only those.
Writes beside RESULTS.parquet: RESULTS.summary.md (per valve and runway) and the plots
RESULTS.stop_distance.png and RESULTS.efficiency.png. Exit code 2 for a bad spec, 3 for a
cluster that cannot run the campaign.
"""
import argparse
import os
import subprocess
import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
from tqdm import tqdm

if TYPE_CHECKING:
    from dask.distributed import Client

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import brake_port  # noqa: E402
import campaign_cluster  # noqa: E402
import campaign_report  # noqa: E402
import compiled_rollout  # noqa: E402
import master  # noqa: E402
from campaign_cluster import ClusterError  # noqa: E402
from campaign_spec import COMPILED_BRAKE_FMU, Spec, SpecError, load_spec  # noqa: E402

FINGERPRINT = b"campaign_fingerprint"


class ResultsError(RuntimeError):
    """RESULTS.parquet exists but was written by a spec that gives other numbers."""


def read_results(out: str, spec: Spec) -> pd.DataFrame:
    """The rows already in `out` (none if it does not exist); ResultsError if they were
    computed with another seed, tolerance table, parameters, gains or rollout settings."""
    if not os.path.exists(out):
        return pd.DataFrame()
    table = pq.read_table(out)
    written = (table.schema.metadata or {}).get(FINGERPRINT, b"").decode()
    if written != spec.fingerprint():
        raise ResultsError(f"{out} holds results of another spec (fingerprint {written or 'none'}, this spec "
                           f"{spec.fingerprint()}): give another --out or remove it")
    return table.to_pandas()


def write_results(out: str, rows: pd.DataFrame, spec: Spec) -> None:
    """All rows so far, written to a temporary file and renamed over `out`: a reader, or a
    rerun after the command was killed, always finds a complete file."""
    table = pa.Table.from_pandas(rows.reset_index(drop=True), preserve_index=False)
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), FINGERPRINT: spec.fingerprint().encode()})
    tmp = out + ".tmp"
    pq.write_table(table, tmp)
    os.replace(tmp, out)


def connect(scheduler: str | None, workers: int | None) -> "Client":
    """campaign_cluster.connect: the cluster at `scheduler`, or a LocalCluster."""
    return campaign_cluster.connect(scheduler, workers)


def _todo(rows: pd.DataFrame, spec: Spec, rerun_failed: bool) -> tuple[list, dict]:
    """The runs to submit, and the counts before any runs: the spec's runs missing from
    `rows`, or (rerun_failed) those `rows` holds as failed."""
    keys = set(rows["key"]) if len(rows) else set()
    failed = set(rows.loc[rows["status"] != "ok", "key"]) if len(rows) else set()
    runs = spec.runs()
    if rerun_failed:
        todo = [r for r in runs if r.key in failed]
    else:
        todo = [r for r in runs if r.key not in keys]
    missing = sum(r.key not in keys for r in runs)
    counts = dict(total=len(keys) + missing, skipped=len(keys) - len(todo) if rerun_failed else len(keys),
                  submitted=len(todo), ok=0, failed=0, rerun=len(todo) if rerun_failed else 0,
                  missing=missing if rerun_failed else 0)
    return todo, counts


def _plain(value: object) -> int | float:
    """A number of the standard library (a draw is a numpy float, which the scheduler would
    need numpy to unpickle); a whole-number parameter stays an int."""
    return value if isinstance(value, int) else float(value)


def _submit(client: "Client", spec: Spec, todo: list, out: str, fmus: dict[str, str]) -> list:
    """Ship the bundle of code and FMUs (campaign_cluster.py) and submit one task per run of
    `todo`: a task names the bundle's entry, the run as plain values and the FMUs by hash,
    so that neither the scheduler nor a worker needs anything of this checkout."""
    bundle_dir = os.path.join(os.path.dirname(os.path.abspath(out)), os.path.basename(out) + ".fmus")
    os.makedirs(bundle_dir, exist_ok=True)
    bundle, entry, shas = campaign_cluster.write_bundle(fmus, bundle_dir)
    worker = campaign_cluster.ship(client, bundle, entry)
    plain = [dict(valve=r.valve, runway=r.runway, speed=float(r.speed), mass=float(r.mass), gains=r.gains,
                  sample=r.sample, valve_parameters={k: _plain(v) for k, v in r.valve_parameters.items()},
                  antiskid_gains=dict(r.antiskid_gains), t_max=float(r.t_max)) for r in todo]
    return client.map(worker.run_task, plain, fmus=shas, valve_items=spec.valve_items, h=spec.h,
                      v_stop=spec.v_stop, coupling=spec.coupling, brake=spec.brake, rollout=spec.rollout,
                      key=[f"rollout-{spec.fingerprint()}-{r.key}" for r in todo], pure=False)


def run_campaign(
    spec: Spec, out: str, client: "Client", valve_fmu: str, wheel_fmu: str,
    on_row: Callable[[dict, "Client"], None] | None = None, brake_fmu: str | None = None,
    rerun_failed: bool = False, rollout_bin: str | None = None,
) -> dict:
    """Submit every run of `spec` that `out` lacks (rerun_failed: every run it holds as
    failed, whose rows the new ones replace), append each row as it arrives and rewrite
    `out`. on_row(row, client), if given, is called after each row is written (an exception
    from it stops the campaign, which a rerun resumes). brake_fmu is the brake FMU the spec
    needs: the aircraft brake of coupling = "port" with brake = "python", the compiled
    MainGearBrake.fmu with brake = "fmu"; rollout_bin the compiled rollout of rollout =
    "compiled" (compiled_rollout.BINARY if None). The FMUs and the binary are read here and
    shipped as bytes.
    Returns counts; ClusterError if the cluster cannot run the campaign."""
    from dask.distributed import as_completed

    rows = read_results(out, spec)
    todo, counts = _todo(rows, spec, rerun_failed)
    if not todo:
        return counts
    fmus = {"valve": valve_fmu, "wheel": wheel_fmu, **({"brake": brake_fmu} if brake_fmu else {})}
    if spec.rollout == "compiled":
        fmus["rollout"] = rollout_bin or compiled_rollout.BINARY
    futures = _submit(client, spec, todo, out, fmus)
    bar = tqdm(total=len(todo) if rerun_failed else counts["total"], initial=0 if rerun_failed else len(rows),
               unit="run", desc="rerun failed" if rerun_failed else "campaign", dynamic_ncols=True)
    try:
        for future in as_completed(futures):
            try:
                row = future.result()
            except Exception as e:  # run_one records a run's own failures: this is the cluster's
                raise ClusterError(f"the cluster lost {future.key}: {campaign_cluster.one_line(e)}; {out} "
                                   "holds the runs that finished, rerun to complete it") from None
            if rerun_failed:
                rows = rows[rows["key"] != row["key"]]
            rows = pd.concat([rows, pd.DataFrame([row])], ignore_index=True)
            write_results(out, rows, spec)
            counts["ok" if row["status"] == "ok" else "failed"] += 1
            bar.set_postfix(done=counts["ok"], failed=counts["failed"], remaining=bar.total - bar.n - 1,
                            refresh=False)
            bar.update(1)
            if on_row is not None:
                on_row(row, client)
    finally:
        bar.close()
        client.cancel(futures)
    return counts


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", required=True, help="campaign specification (TOML)")
    ap.add_argument("--out", required=True, help="results file (parquet)")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786)")
    ap.add_argument("--workers", type=int, help="worker processes of the LocalCluster (default: one per core)")
    ap.add_argument("--rerun-failed", action="store_true",
                    help="run again the runs that RESULTS.parquet holds as failed, and only those")
    ap.add_argument("--fmu", default=master.VALVE_FMU, help="the valve FMU")
    ap.add_argument("--brake-fmu", default=COMPILED_BRAKE_FMU, help='the compiled brake FMU of brake = "fmu"')
    ap.add_argument("--rollout-bin", default=compiled_rollout.BINARY,
                    help='the compiled rollout of rollout = "compiled" (built if it is the default and missing)')
    return ap.parse_args(argv)


def ensure_rollout(binary: str) -> str | None:
    """None if the compiled rollout `binary` exists or, being the default, could be built
    with `cargo build --release -p brake-rollout` now; else the one line that refuses."""
    if os.path.isfile(binary):
        return None
    how = '`cargo xtask fmu` builds it, or give rollout = "python"'
    if os.path.abspath(binary) != os.path.abspath(compiled_rollout.BINARY):
        return f"the compiled rollout {binary} is missing: {how}"
    print(f"campaign: building the compiled rollout {binary}", file=sys.stderr)
    try:
        built = subprocess.run(["cargo", "build", "--release", "-p", "brake-rollout"], cwd=os.path.dirname(HERE),
                               capture_output=True, text=True).returncode == 0
    except OSError:
        built = False
    return None if built and os.path.isfile(binary) else f"the compiled rollout {binary} is missing and " \
        f"`cargo build --release -p brake-rollout` failed: {how}"


def check(a: argparse.Namespace) -> tuple[Spec | None, str | None]:
    """The spec, or the one line that refuses the command before anything runs."""
    try:
        spec = load_spec(a.spec, a.fmu, a.brake_fmu)
        read_results(a.out, spec)
    except SpecError as e:
        return None, f"{a.spec}: {e}"
    except ResultsError as e:
        return None, str(e)
    if a.workers is not None and a.workers < 1:
        return None, "--workers must be at least 1"
    if a.rerun_failed and not os.path.exists(a.out):
        return None, f"--rerun-failed: {a.out} does not exist, there is nothing to rerun"
    if spec.rollout == "compiled":
        missing = ensure_rollout(a.rollout_bin)
        if missing:
            return None, missing
    return spec, None


def main(argv: list[str] | None = None) -> int:
    a = parse_args(argv)
    spec, refused = check(a)
    if refused:
        print(f"campaign: {refused}", file=sys.stderr)
        return 2
    fmu_dir = os.path.join(os.path.dirname(os.path.abspath(a.out)), os.path.basename(a.out) + ".fmus")
    os.makedirs(fmu_dir, exist_ok=True)
    wheel_fmu = master.build_wheel(fmu_dir)
    brake_fmu = (os.path.abspath(a.brake_fmu) if spec.brake == "fmu"
                 else brake_port.build_brake(fmu_dir) if spec.coupling == "port" else None)
    try:
        client = connect(a.scheduler, a.workers)
    except ClusterError as e:
        print(f"campaign: {e}", file=sys.stderr)
        return 3
    t0 = time.perf_counter()
    try:
        counts = run_campaign(spec, a.out, client, os.path.abspath(a.fmu), wheel_fmu, brake_fmu=brake_fmu,
                              rerun_failed=a.rerun_failed, rollout_bin=os.path.abspath(a.rollout_bin))
    except ClusterError as e:
        print(f"campaign: {e}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print(f"campaign: interrupted; {a.out} holds the runs that finished, rerun to complete it", file=sys.stderr)
        return 130
    finally:
        client.close()
    wall = time.perf_counter() - t0
    rows = pd.read_parquet(a.out)
    print(campaign_report.write(rows, a.out, wall, counts))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Landing campaigns: every combination of valve, runway, speed, mass, anti-skid gains and
valve sample of SPEC.toml is one closed-loop rollout (cosim/master.py), each a task on Dask.
Results go to RESULTS.parquet as runs finish; a rerun runs only what is missing.

    python cosim/campaign.py --spec SPEC.toml --out RESULTS.parquet [--scheduler tcp://host:8786] [--workers N]

(`cargo xtask campaign ...` builds the valve FMU first and runs this with the project's venv.)
Writes beside RESULTS.parquet: RESULTS.summary.md (per valve and runway) and the plots
RESULTS.stop_distance.png and RESULTS.efficiency.png. Exit code 2 for a bad spec.
"""
import argparse
import os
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
import campaign_report  # noqa: E402
import master  # noqa: E402
from campaign_run import run_one  # noqa: E402
from campaign_spec import Spec, SpecError, load_spec  # noqa: E402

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
    """A client of the cluster at `scheduler`, or of a new LocalCluster with one worker
    process of one thread per core (or `workers`)."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler)
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                           env={"PYTHONPATH": HERE})
    return Client(cluster)


def run_campaign(
    spec: Spec, out: str, client: "Client", valve_fmu: str, wheel_fmu: str,
    on_row: Callable[[dict, "Client"], None] | None = None, brake_fmu: str | None = None,
) -> dict:
    """Submit every run of `spec` that `out` lacks, append each row as it arrives and
    rewrite `out`. on_row(row, client), if given, is called after each row is written (an
    exception from it stops the campaign, which a rerun resumes). brake_fmu is the aircraft
    brake FMU of a spec with coupling = "port". Returns counts."""
    from dask.distributed import as_completed

    rows = read_results(out, spec)
    done = set(rows["key"]) if len(rows) else set()
    todo = [r for r in spec.runs() if r.key not in done]
    total = len(done) + len(todo)
    counts = dict(total=total, skipped=len(done), submitted=len(todo), ok=0, failed=0)
    futures = client.map(run_one, todo, valve_fmu=valve_fmu, wheel_fmu=wheel_fmu,
                         valve_items=spec.valve_items, h=spec.h, v_stop=spec.v_stop, coupling=spec.coupling,
                         brake_fmu=brake_fmu,
                         key=[f"rollout-{spec.fingerprint()}-{r.key}" for r in todo], pure=False)
    bar = tqdm(total=total, initial=len(done), unit="run", desc="campaign", dynamic_ncols=True)
    try:
        for future in as_completed(futures):
            row = future.result()
            rows = pd.concat([rows, pd.DataFrame([row])], ignore_index=True)
            write_results(out, rows, spec)
            counts["ok" if row["status"] == "ok" else "failed"] += 1
            bar.set_postfix(done=counts["ok"], failed=counts["failed"], remaining=total - bar.n - 1, refresh=False)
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
    ap.add_argument("--fmu", default=master.VALVE_FMU, help="the valve FMU")
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    a = parse_args(argv)
    try:
        spec = load_spec(a.spec, a.fmu)
        read_results(a.out, spec)
    except (SpecError, ResultsError) as e:
        print(f"campaign: {a.spec}: {e}" if isinstance(e, SpecError) else f"campaign: {e}", file=sys.stderr)
        return 2
    if a.workers is not None and a.workers < 1:
        print("campaign: --workers must be at least 1", file=sys.stderr)
        return 2
    wheel_dir = os.path.join(os.path.dirname(os.path.abspath(a.out)), os.path.basename(a.out) + ".fmus")
    os.makedirs(wheel_dir, exist_ok=True)
    wheel_fmu = master.build_wheel(wheel_dir)
    brake_fmu = brake_port.build_brake(wheel_dir) if spec.coupling == "port" else None
    client = connect(a.scheduler, a.workers)
    t0 = time.perf_counter()
    try:
        counts = run_campaign(spec, a.out, client, os.path.abspath(a.fmu), wheel_fmu, brake_fmu=brake_fmu)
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

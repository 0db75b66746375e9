"""A campaign on a Dask cluster that shares nothing with the checkout (cosim/campaign_cluster.py):
`dask scheduler` and `dask worker` started on 127.0.0.1 in an empty directory, with no
PYTHONPATH, where nothing of the checkout can be imported (checked). The campaign gives the
rows of the same runs one after another here, bit for bit, the workers having extracted
each FMU once into their own directories; a worker that lacks fmpy, and a scheduler that
does not answer, end the command with one line that names what is missing and exit code 3.
A few stops from 12 and 15 m/s keep it to about 20-30 s.
"""

import contextlib
import glob
import hashlib
import os
import socket
import subprocess
import sys
import time

import numpy as np
import pandas as pd

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "cosim"))
import master  # noqa: E402
from campaign_run import METRICS, run_one  # noqa: E402
from campaign_spec import load_spec  # noqa: E402

SPEC = """
brake = "python"
valves = ["TSBPSV"]
runways = ["dry"]
speeds = [12.0]
samples = 3
seed = 5
"""
# the compiled brake on the compiled rollout (the binary shipped with the tasks)
COMPILED_SPEC = SPEC.replace('brake = "python"', 'brake = "fmu"').replace("samples = 3", "samples = 2")
PORT_SPEC = SPEC.replace("samples = 3", "samples = 1").replace("[12.0]", "[15.0]") + 'coupling = "port"\n'
# a worker's preload that makes fmpy unimportable, as on a machine without it
HIDE_FMPY = """
import sys


class HideFmpy:
    def find_spec(self, name, path=None, target=None):
        if name == "fmpy" or name.startswith("fmpy."):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


sys.meta_path.insert(0, HideFmpy())
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bare_env() -> dict:
    """This environment without anything that points into the checkout."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "BPSV_FMU")}
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def stop(process: subprocess.Popen) -> None:
    process.terminate()
    try:
        process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


@contextlib.contextmanager
def cluster(directory, preload: str | None = None):
    """A scheduler and a worker of two processes (one thread each), as subprocesses in
    `directory`, the workers' local directory inside it; yields the scheduler's address."""
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    os.makedirs(directory, exist_ok=True)
    scheduler = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                                  "--port", str(port), "--no-dashboard"], cwd=directory, env=bare_env(),
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = None
    try:
        deadline = time.monotonic() + 30
        while True:
            with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=1):
                break
            assert time.monotonic() < deadline and scheduler.poll() is None, "the scheduler did not start"
            time.sleep(0.2)
        worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers", "2",
                                   "--nthreads", "1", "--no-dashboard", "--local-directory", "workers"]
                                  + (["--preload", preload] if preload else []),
                                  cwd=directory, env=bare_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        yield address
    finally:
        if worker is not None:
            stop(worker)
        stop(scheduler)


def campaign(spec: str, out: str, address: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, os.path.join(REPO, "cosim", "campaign.py"), "--spec", spec, "--out", out,
                           "--scheduler", address], capture_output=True, text=True, timeout=180, env=env)


def sha(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def test_the_bare_environment_cannot_import_the_checkout(tmp_path):
    p = subprocess.run([sys.executable, "-c", "import campaign_run"], cwd=tmp_path, env=bare_env(),
                       capture_output=True, text=True, timeout=60)
    assert p.returncode != 0 and "No module named 'campaign_run'" in p.stderr, p.stderr


def test_campaign_on_a_cluster_that_shares_nothing(tmp_path):
    """Rig, port and compiled-rollout campaigns against the bare cluster: the rows of the runs
    one after another here, and on each worker one extracted directory per FMU, named by its
    SHA-256 (the compiled rollout's files, binary and FMUs, in campaign-files/)."""
    specs = {name: tmp_path / f"{name}.toml" for name in ("rig", "port", "compiled")}
    specs["rig"].write_text(SPEC)
    specs["port"].write_text(PORT_SPEC)
    specs["compiled"].write_text(COMPILED_SPEC)
    space = tmp_path / "cluster"
    with cluster(str(space)) as address:
        done = {name: campaign(str(path), str(tmp_path / f"{name}.parquet"), address) for name, path in specs.items()}
        # the workers remove their directories when they stop
        per_worker = {os.path.dirname(d): set(os.listdir(d)) for d in glob.glob(str(space / "workers" / "**" /
                                                                                "campaign-fmus"), recursive=True)}
    for name, p in done.items():
        assert p.returncode == 0, f"{name}: {p.stderr[-2000:]}"
        assert " runs/s. " in p.stdout
    fmus = str(tmp_path / "rig.parquet.fmus")
    spec = load_spec(str(specs["rig"]), master.VALVE_FMU)
    got = pd.read_parquet(tmp_path / "rig.parquet").set_index("key").sort_index()
    want = pd.DataFrame([run_one(r, master.VALVE_FMU, os.path.join(fmus, "Wheel.fmu"), spec.valve_items, spec.h,
                                 spec.v_stop) for r in spec.runs()]).set_index("key").sort_index()
    columns = list(METRICS) + [t.parameter for t in spec.tolerances]
    assert (got["status"] == "ok").all() and len(got) == 3
    assert np.array_equal(got[columns].to_numpy(), want[columns].to_numpy())
    compiled_spec = load_spec(str(specs["compiled"]), master.VALVE_FMU)
    compiled = pd.read_parquet(tmp_path / "compiled.parquet").set_index("key").sort_index()
    reference = pd.DataFrame([run_one(r, master.VALVE_FMU, os.path.join(fmus, "Wheel.fmu"), spec.valve_items, spec.h,
                                      spec.v_stop, brake="fmu", brake_fmu=master.BRAKE_FMU)
                              for r in compiled_spec.runs()]).set_index("key").sort_index()
    assert compiled_spec.rollout == "compiled" and (compiled["status"] == "ok").all() and len(compiled) == 2
    assert np.array_equal(compiled[list(METRICS)].to_numpy(), reference[list(METRICS)].to_numpy())
    port = pd.read_parquet(tmp_path / "port.parquet")
    assert (port["status"] == "ok").all() and port["time_brake"].iloc[0] > 0.0
    shipped = {sha(master.VALVE_FMU), sha(os.path.join(fmus, "Wheel.fmu"))} | {
        sha(str(tmp_path / "port.parquet.fmus" / name)) for name in ("Wheel.fmu", "AircraftBrake.fmu")}
    assert per_worker and all(names <= shipped for names in per_worker.values()), per_worker  # no leftovers
    assert set.union(*per_worker.values()) == shipped  # each FMU of both campaigns on some worker


def test_a_worker_without_fmpy_is_named_in_one_line(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    preload = tmp_path / "hide_fmpy.py"
    preload.write_text(HIDE_FMPY)
    out = tmp_path / "r.parquet"
    with cluster(str(tmp_path / "cluster"), preload=str(preload)) as address:
        p = campaign(str(spec), str(out), address)
    assert p.returncode == 3, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert lines[0].startswith("campaign: worker tcp://127.0.0.1:") and "No module named 'fmpy'" in lines[0], lines
    assert not out.exists()


def test_an_unreachable_scheduler_is_named_in_one_line(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    address = f"tcp://127.0.0.1:{free_port()}"
    p = campaign(str(spec), str(tmp_path / "r.parquet"), address,
                 env={**os.environ, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "2s"})
    assert p.returncode == 3, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert lines[0].startswith(f"campaign: cannot reach the Dask scheduler at {address}"), lines

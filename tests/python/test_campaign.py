"""Landing campaigns on Dask (cosim/campaign.py): a campaign on a 2-worker LocalCluster equals
the same runs one after another, a worker process killed mid-campaign loses and duplicates
nothing, an interrupted campaign resumes with only the missing runs, a failing run is
recorded with its message, and a bad spec is refused before anything runs. Short stops
(12-20 m/s) keep the rollouts under a second each.
"""

import os
import signal
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "cosim"))
import campaign  # noqa: E402
import master  # noqa: E402
from campaign_run import METRICS, antiskid_efficiency, run_one  # noqa: E402
from campaign_spec import G, SpecError, load_spec, peak_friction  # noqa: E402

SMALL = """
valves = ["TSBPSV", "prototype"]
runways = ["dry"]
speeds = [12.0]
samples = 2
seed = 11
"""


def write_spec(tmp_path, text, name="spec.toml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    assert os.path.isfile(master.VALVE_FMU), f"{master.VALVE_FMU} is missing: build it with `cargo xtask fmu`"
    return master.build_wheel(str(tmp_path_factory.mktemp("wheel")))


@pytest.fixture(scope="module")
def client():
    c = campaign.connect(None, 2)
    yield c
    c.close()
    c.cluster.close()


def sequential(spec, wheel):
    return pd.DataFrame([run_one(r, master.VALVE_FMU, wheel, spec.valve_items, spec.h, spec.v_stop)
                         for r in spec.runs()])


def by_key(rows):
    return rows.set_index("key").sort_index()


def test_efficiency_is_achieved_over_peak_friction():
    """Constant achieved friction of half the wet peak over the controlled window gives 0.5;
    the pedal ramp before t_pedal and the taxi phase below v_off do not count."""
    t = np.arange(0.0, 5.0, 1e-3)
    mass = 1500.0
    F_tyre = np.where((t >= 0.3) & (t <= 4.0), 0.5 * peak_friction("wet") * mass * G, 0.0)
    v = np.where(t <= 4.0, 30.0 - 5.0 * t, 2.0)
    r = {"time": t, "v": v, "F_tyre": F_tyre}
    assert antiskid_efficiency(r, len(t) - 1, "wet", mass, {}) == pytest.approx(0.5, rel=1e-3)
    assert peak_friction("dry") == pytest.approx(1.17, abs=0.005)
    assert peak_friction("wet") == pytest.approx(0.80, abs=0.005)


def test_cluster_equals_sequential(tmp_path, client, wheel):
    spec = load_spec(write_spec(tmp_path, SMALL), master.VALVE_FMU)
    out = str(tmp_path / "r.parquet")
    counts = campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel)
    assert counts == dict(total=4, skipped=0, submitted=4, ok=4, failed=0)
    got = by_key(pd.read_parquet(out))
    want = by_key(sequential(spec, wheel))
    assert list(got.index) == sorted(r.key for r in spec.runs())
    columns = list(METRICS) + [t.parameter for t in spec.tolerances]
    assert np.array_equal(got[columns].to_numpy(), want[columns].to_numpy())
    # sample 0 is the nominal valve, sample 1 a drawn one; the same draw on every runway
    nominal = got.loc["TSBPSV/dry/v12/m1500/g0/s0"]
    drawn = got.loc["TSBPSV/dry/v12/m1500/g0/s1"]
    assert nominal["spool.W"] == spec.nominal["spool.W"]
    assert 0 < abs(drawn["spool.W"] / spec.nominal["spool.W"] - 1) <= 0.02
    assert abs(drawn["spool.underlap"] - spec.nominal["spool.underlap"]) <= 1e-6
    # 12 m/s on a dry runway: brake-limited, about 10 MPa, no lock, 10-15 m
    assert got["locked_fraction"].max() == 0.0
    assert (got["p_brake_max"].between(8e6, 11e6)).all()
    assert (got["stop_distance"].between(10.0, 15.0)).all()
    # brake-limited on dry: the more friction a valve achieves, the shorter its stop
    ranked = got.sort_values("antiskid_efficiency")
    assert ranked["stop_distance"].is_monotonic_decreasing
    assert (got["antiskid_efficiency"].between(0.5, 0.95)).all()


class Stop(Exception):
    pass


def test_resume_runs_only_what_is_missing(tmp_path, client, wheel):
    path = write_spec(tmp_path, SMALL)
    spec = load_spec(path, master.VALVE_FMU)
    out = str(tmp_path / "r.parquet")

    def interrupt(row, client):
        raise Stop

    with pytest.raises(Stop):
        campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel, on_row=interrupt)
    first = pd.read_parquet(out)
    assert len(first) == 1
    counts = campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel)
    assert (counts["skipped"], counts["submitted"]) == (1, 3)
    rows = pd.read_parquet(out)
    assert sorted(rows["key"]) == sorted(r.key for r in spec.runs())
    pd.testing.assert_series_equal(by_key(rows).loc[first["key"][0]], by_key(first).iloc[0])
    assert campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel)["submitted"] == 0
    # another seed draws other valves: its runs are not these
    other = load_spec(write_spec(tmp_path, SMALL.replace("seed = 11", "seed = 12"), "other.toml"), master.VALVE_FMU)
    with pytest.raises(campaign.ResultsError, match="another spec"):
        campaign.run_campaign(other, out, client, master.VALVE_FMU, wheel)


def test_failing_run_is_recorded_and_the_campaign_goes_on(tmp_path, client, wheel):
    """Sample 1 draws an underlap far outside its bounds (the FMU refuses it with fmi2Error);
    sample 0, the nominal valve, runs."""
    text = SMALL.replace('"prototype"', "").replace(", ]", "]") + """
[[tolerance]]
parameter = "spool.underlap"
distribution = "uniform"
absolute = 1.0
"""
    spec = load_spec(write_spec(tmp_path, text), master.VALVE_FMU)
    out = str(tmp_path / "r.parquet")
    counts = campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel)
    assert (counts["ok"], counts["failed"]) == (1, 1)
    rows = by_key(pd.read_parquet(out))
    failed = rows.loc["TSBPSV/dry/v12/m1500/g0/s1"]
    assert failed["status"].startswith("failed: ") and "spool.underlap" in failed["status"], failed["status"]
    assert np.isnan(failed["stop_distance"])
    assert rows.loc["TSBPSV/dry/v12/m1500/g0/s0", "status"] == "ok"


def test_fmu_discard_is_recorded(tmp_path, wheel):
    spec = load_spec(write_spec(tmp_path, SMALL + '\n[parameters]\n"solver.max_steps" = 2\n'), master.VALVE_FMU)
    row = run_one(spec.runs()[0], master.VALVE_FMU, wheel, spec.valve_items, spec.h, spec.v_stop)
    assert row["status"].startswith("failed: ") and "discard" in row["status"], row["status"]
    assert "solver.max_steps" in row["status"]


@pytest.mark.parametrize("change, message", [
    (('"prototype"', '"prototyp"'), "unknown valve 'prototyp'"),
    (('["dry"]', '["dry", "gravel"]'), "unknown runway 'gravel'"),
    (("[12.0]", "[-12.0]"), "'speeds' must be positive"),
    (("samples = 2", "samples = 0"), "'samples' must be an integer of at least 1"),
    (("seed = 11", 'seed = 11\n[[tolerance]]\nparameter = "spool.Wx"\nrelative = 0.02'),
     "unknown valve parameter 'spool.Wx'"),
    (("samples = 2", "samples = [2"), "not valid TOML"),
    (("seed = 11", 'seed = 11\n[[antiskid]]\nk_q = 1.0'), "unknown anti-skid parameter 'k_q'"),
])
def test_bad_spec_is_refused(tmp_path, change, message):
    with pytest.raises(SpecError, match=message.replace("[", r"\[")):
        load_spec(write_spec(tmp_path, SMALL.replace(*change)), master.VALVE_FMU)


def test_bad_spec_on_the_command_line(tmp_path):
    """Exit code 2 and the reason, before a cluster is started or a file written."""
    path = write_spec(tmp_path, SMALL.replace('["dry"]', '["dry", "gravel"]'))
    out = tmp_path / "r.parquet"
    p = subprocess.run([sys.executable, os.path.join(REPO, "cosim", "campaign.py"), "--spec", path, "--out",
                        str(out)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    assert "unknown runway 'gravel'" in p.stderr and path in p.stderr
    assert not out.exists() and not (tmp_path / "r.parquet.fmus").exists()


def test_killed_worker_loses_and_duplicates_nothing(tmp_path, client, wheel):
    """Last in the file: the cluster's nanny replaces the killed worker process."""
    spec = load_spec(write_spec(tmp_path, SMALL.replace("[12.0]", "[15.0]").replace("samples = 2", "samples = 3")),
                     master.VALVE_FMU)
    out = str(tmp_path / "r.parquet")
    killed = []

    def kill_a_busy_worker(row, c):
        if killed:
            return
        busy = {w: keys for w, keys in c.processing().items() if keys}
        pids = c.run(os.getpid)
        worker = next(iter(busy))
        killed.append((pids[worker], busy[worker]))
        os.kill(pids[worker], signal.SIGKILL)

    counts = campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel, on_row=kill_a_busy_worker)
    pids_after = set(client.run(os.getpid).values())
    assert killed, "no worker was busy"
    pid, lost = killed[0]
    assert pid not in pids_after  # the worker process died (its nanny started another)
    rows = pd.read_parquet(out)
    keys = sorted(r.key for r in spec.runs())
    assert sorted(rows["key"]) == keys  # every run once
    assert counts["ok"] == len(keys) and (rows["status"] == "ok").all()
    # the runs the killed worker held were run again elsewhere, to the same numbers
    prefix = f"rollout-{spec.fingerprint()}-"
    assert lost and all(k.startswith(prefix) and k[len(prefix):] in keys for k in lost)
    again = by_key(pd.DataFrame([run_one(r, master.VALVE_FMU, wheel, spec.valve_items, spec.h, spec.v_stop)
                                 for r in spec.runs() if prefix + r.key in lost]))
    assert np.array_equal(by_key(rows).loc[again.index, list(METRICS)].to_numpy(), again[list(METRICS)].to_numpy())

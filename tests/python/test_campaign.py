"""Landing campaigns on Dask (cosim/campaign.py): a campaign on a 2-worker LocalCluster equals
the same runs one after another, a worker process killed mid-campaign loses and duplicates
nothing, an interrupted campaign resumes with only the missing runs, a failing run is
recorded with its message, failed runs are rerun (and only they) with --rerun-failed, the
spec's brake key, and a bad spec is refused before anything runs. Short stops (12-20 m/s)
keep the rollouts under a second each. On a cluster that shares nothing with the
checkout: tests/python/test_campaign_cluster.py.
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
import campaign_report  # noqa: E402
import master  # noqa: E402
from campaign_run import METRICS, antiskid_efficiency, run_one  # noqa: E402
from campaign_spec import COMPILED_BRAKE_FMU, DEFAULT_BRAKE, G, SpecError, load_spec, peak_friction  # noqa: E402
from compiled_rollout import BINARY  # noqa: E402

SMALL = """
brake = "python"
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
    assert counts == dict(total=4, skipped=0, submitted=4, ok=4, failed=0, rerun=0, missing=0)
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


def guid_mismatch_copy(fmu, out):
    """A copy of the valve FMU whose model description gives another GUID: the FMU refuses to
    instantiate (fmi2Instantiate returns NULL, 'GUID ... does not match'), every run fails."""
    import re
    import zipfile

    with zipfile.ZipFile(fmu) as zi, zipfile.ZipFile(out, "w") as zo:
        for item in zi.infolist():
            data = zi.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = re.sub(rb'guid="[^"]*"', b'guid="{00000000-0000-0000-0000-000000000000}"', data, count=1)
            zo.writestr(item, data)
    return out


def test_rerun_failed_reruns_only_the_failed_runs(tmp_path, client, wheel):
    """One run done, the other three failed (a valve FMU that refuses to instantiate): a plain
    rerun submits nothing (failed runs count as done), --rerun-failed with the same broken
    FMU reruns the three and they still fail, with the fixed FMU it reruns the three, the
    done run untouched, and the rows then equal the runs one after another."""
    spec = load_spec(write_spec(tmp_path, SMALL), master.VALVE_FMU)
    out = str(tmp_path / "r.parquet")
    broken = guid_mismatch_copy(master.VALVE_FMU, str(tmp_path / "broken.fmu"))

    def interrupt(row, client):
        raise Stop

    with pytest.raises(Stop):
        campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel, on_row=interrupt)
    done = pd.read_parquet(out)
    assert campaign.run_campaign(spec, out, client, broken, wheel)["failed"] == 3
    failed = by_key(pd.read_parquet(out))
    assert (failed.drop(done["key"])["status"].str.contains("Failed to instantiate")).all()
    assert campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel)["submitted"] == 0
    counts = campaign.run_campaign(spec, out, client, broken, wheel, rerun_failed=True)
    assert counts == dict(total=4, skipped=1, submitted=3, ok=0, failed=3, rerun=3, missing=0)
    assert len(pd.read_parquet(out)) == 4
    counts = campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel, rerun_failed=True)
    assert counts == dict(total=4, skipped=1, submitted=3, ok=3, failed=0, rerun=3, missing=0)
    rows = pd.read_parquet(out)
    assert sorted(rows["key"]) == sorted(r.key for r in spec.runs()) and (rows["status"] == "ok").all()
    pd.testing.assert_series_equal(by_key(rows).loc[done["key"][0]], by_key(done).iloc[0])
    columns = list(METRICS) + [t.parameter for t in spec.tolerances]
    assert np.array_equal(by_key(rows)[columns].to_numpy(), by_key(sequential(spec, wheel))[columns].to_numpy())
    said = campaign_report.provenance(rows, counts)
    assert "1 from an earlier command, 3 failed runs rerun now: 3 ok, 0 still failing" in said, said
    assert campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel, rerun_failed=True)["submitted"] == 0


def test_rerun_failed_on_the_command_line(tmp_path):
    """--rerun-failed without a results file is refused (exit code 2, nothing written)."""
    out = tmp_path / "r.parquet"
    p = subprocess.run([sys.executable, os.path.join(REPO, "cosim", "campaign.py"), "--spec",
                        write_spec(tmp_path, SMALL), "--out", str(out), "--rerun-failed"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "nothing to rerun" in p.stderr and len(p.stderr.splitlines()) == 1, p.stderr
    assert not out.exists()


def test_brake_key(tmp_path):
    """brake = "python" is the pythonfmu wheel with the fingerprint of the campaigns before the
    key; "fmu" (and no key: DEFAULT_BRAKE) needs the compiled brake FMU, refused in one line
    naming `cargo xtask fmu` where it is missing, and changes the fingerprint; a missing
    valve FMU is refused the same way."""
    python = load_spec(write_spec(tmp_path, SMALL), master.VALVE_FMU)
    assert python.brake == "python"
    no_key = SMALL.replace('brake = "python"\n', "")
    absent = str(tmp_path / "MainGearBrake.fmu")
    for text in (no_key, SMALL.replace('"python"', '"fmu"')):
        assert DEFAULT_BRAKE == "fmu"
        with pytest.raises(SpecError, match=r"needs the compiled brake .*MainGearBrake.fmu.*`cargo xtask fmu`"):
            load_spec(write_spec(tmp_path, text), master.VALVE_FMU, absent)
        # the check is for the file only: any file stands in for it here
        fmu = load_spec(write_spec(tmp_path, text), master.VALVE_FMU, master.VALVE_FMU)
        assert fmu.brake == "fmu" and fmu.fingerprint() != python.fingerprint()
    with pytest.raises(SpecError, match=r"the valve FMU .*none.fmu is missing: build it with `cargo xtask fmu`"):
        load_spec(write_spec(tmp_path, SMALL), str(tmp_path / "none.fmu"))
    with pytest.raises(SpecError, match=r"unknown brake 'rust'; known: \['fmu', 'python'\]"):
        load_spec(write_spec(tmp_path, SMALL.replace('"python"', '"rust"')), master.VALVE_FMU)
    # the rig fingerprint of the results written before the brake and coupling keys existed
    assert python.fingerprint() == load_spec(write_spec(tmp_path, SMALL + 'coupling = "rig"\n'),
                                             master.VALVE_FMU).fingerprint()


def test_compiled_brake_campaign(tmp_path, client, wheel):
    """brake = "fmu": the campaign with the compiled brake and wheel (MainGearBrake.fmu, from
    `cargo xtask fmu`) against the same runs with the pythonfmu wheel. Skipped only where the
    FMU is absent outside CI; under CI=true an absent FMU fails the test. The bound is issue
    24's agreement of the compiled brake with the pythonfmu wheel (stop distance within 0.5 %)."""
    if not os.path.isfile(COMPILED_BRAKE_FMU):
        if os.environ.get("CI") == "true":
            pytest.fail(f"{COMPILED_BRAKE_FMU} is missing: `cargo xtask fmu` builds it")
        pytest.skip(f"{COMPILED_BRAKE_FMU} is missing: `cargo xtask fmu` builds it")
    python = load_spec(write_spec(tmp_path, SMALL, "python.toml"), master.VALVE_FMU)
    fmu = load_spec(write_spec(tmp_path, SMALL.replace('"python"', '"fmu"'), "fmu.toml"), master.VALVE_FMU)
    out = {b: str(tmp_path / f"{b}.parquet") for b in ("python", "fmu")}
    assert campaign.run_campaign(python, out["python"], client, master.VALVE_FMU, wheel)["ok"] == 4
    counts = campaign.run_campaign(fmu, out["fmu"], client, master.VALVE_FMU, wheel, brake_fmu=COMPILED_BRAKE_FMU)
    rows = {b: by_key(pd.read_parquet(path)) for b, path in out.items()}
    assert counts["ok"] == 4, rows["fmu"]["status"].tolist()
    ratio = rows["fmu"]["stop_distance"] / rows["python"]["stop_distance"]
    assert (abs(ratio - 1.0) < 5e-3).all(), ratio


def test_rollout_key(tmp_path):
    """rollout: compiled by default for the compiled brake (rig and port), python otherwise;
    compiled refused in one line with the pythonfmu wheel; the key leaves the fingerprint
    alone (both rollouts give the same numbers)."""
    fmu = SMALL.replace('"python"', '"fmu"')
    spec = {name: load_spec(write_spec(tmp_path, text), master.VALVE_FMU, master.VALVE_FMU) for name, text in (
        ("default", fmu), ("python", fmu + 'rollout = "python"\n'), ("wheel", SMALL),
        ("port", fmu + 'coupling = "port"\n'))}
    assert [spec[n].rollout for n in spec] == ["compiled", "python", "python", "compiled"]
    assert spec["default"].fingerprint() == spec["python"].fingerprint()
    for text, message in ((SMALL + 'rollout = "compiled"\n', 'runs the compiled brake only: give brake = "fmu"'),
                          (fmu + 'rollout = "rust"\n', r"unknown rollout 'rust'; known: \['compiled', 'python'\]")):
        with pytest.raises(SpecError, match=message) as e:
            load_spec(write_spec(tmp_path, text), master.VALVE_FMU, master.VALVE_FMU)
        assert len(str(e.value).splitlines()) == 1


def test_compiled_rollout_campaign_equals_the_python_rollout(tmp_path, client, wheel):
    """rollout = "compiled" on the 2-worker cluster (the binary shipped with the tasks, one
    process per worker) against master.run(brake="fmu") one after another: every metric bit
    for bit (measured: equal), the time split in the rows."""
    for path in (BINARY, COMPILED_BRAKE_FMU):
        assert os.path.isfile(path), f"{path} is missing: `cargo xtask fmu` builds it"
    spec = load_spec(write_spec(tmp_path, SMALL.replace('"python"', '"fmu"')), master.VALVE_FMU)
    assert spec.rollout == "compiled"
    out = str(tmp_path / "r.parquet")
    counts = campaign.run_campaign(spec, out, client, master.VALVE_FMU, wheel, brake_fmu=COMPILED_BRAKE_FMU)
    rows = by_key(pd.read_parquet(out))
    assert counts["ok"] == 4, rows["status"].tolist()
    python = by_key(pd.DataFrame([run_one(r, master.VALVE_FMU, wheel, spec.valve_items, spec.h, spec.v_stop,
                                          brake="fmu", brake_fmu=COMPILED_BRAKE_FMU) for r in spec.runs()]))
    assert (python["status"] == "ok").all()
    assert np.array_equal(rows[list(METRICS)].to_numpy(), python[list(METRICS)].to_numpy(), equal_nan=True)
    assert (rows["time_valve"] > 0).all() and (rows["time_wheel"] > 0).all() and (rows["time_master"] > 0).all()


def test_compiled_brake_port_campaign(tmp_path, client, wheel):
    """brake = "fmu" with coupling = "port": the campaign ships MainGearBrake.fmu to the
    workers, which run it through the valve's port as brake and wheel in one
    (brake_port.CompiledBrake; in the compiled rollout, bit for bit master.py's loop), against
    the same run with the pythonfmu pair
    (AircraftBrake.fmu + Wheel.fmu) one after the other: a dry stop from 15 m/s, the
    transport wheel's 16 t. Measured: stop distance 14.925 m against the pair's 14.932 m
    (-5.0e-4: the Jacobi coupling of the pair's brake and wheel, validation/COSIMULATION.md);
    bound 5e-3."""
    import brake_port

    if not os.path.isfile(COMPILED_BRAKE_FMU):
        if os.environ.get("CI") == "true":
            pytest.fail(f"{COMPILED_BRAKE_FMU} is missing: `cargo xtask fmu` builds it")
        pytest.skip(f"{COMPILED_BRAKE_FMU} is missing: `cargo xtask fmu` builds it")
    text = PORT_SPEC
    fmu = load_spec(write_spec(tmp_path, text.replace('"python"', '"fmu"'), "fmu.toml"), master.VALVE_FMU)
    out = str(tmp_path / "fmu.parquet")
    counts = campaign.run_campaign(fmu, out, client, master.VALVE_FMU, wheel, brake_fmu=COMPILED_BRAKE_FMU)
    row = pd.read_parquet(out).iloc[0]
    assert counts["ok"] == 1 and row["status"] == "ok", row["status"]
    assert row["mass"] == 16000.0 and row["time_brake"] > 0.0
    python = load_spec(write_spec(tmp_path, text, "python.toml"), master.VALVE_FMU)
    pair = run_one(python.runs()[0], master.VALVE_FMU, wheel, python.valve_items, python.h, python.v_stop,
                   coupling="port", brake_fmu=brake_port.build_brake(str(tmp_path)), brake="python")
    assert pair["status"] == "ok", pair["status"]
    assert abs(row["stop_distance"] / pair["stop_distance"] - 1.0) < 5e-3, (row["stop_distance"], pair)
    # the campaign ran the compiled rollout (the default): master.py's loop gives the same row
    assert fmu.rollout == "compiled"
    loop = run_one(fmu.runs()[0], master.VALVE_FMU, wheel, fmu.valve_items, fmu.h, fmu.v_stop, coupling="port",
                   brake_fmu=COMPILED_BRAKE_FMU, brake="fmu")
    assert [loop[m] for m in METRICS] == [row[m] for m in METRICS]


PORT_SPEC = """
brake = "python"
coupling = "port"
valves = ["TSBPSV"]
runways = ["dry"]
speeds = [15.0]
samples = 1
seed = 11
"""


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

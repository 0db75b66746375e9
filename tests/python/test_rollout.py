"""The compiled rollout (rollout/, brake-rollout) against the reference, cosim/master.py with
the compiled brake: the anti-skid law gives the same currents as antiskid_law.py on the same
inputs; the closed loop on dry and wet, in rig coupling and through the port, gives every
signal of master.run(brake="fmu") bit for bit (measured: equal, no tolerance); runs in one
process do not see each other; a Discard is a row with the FMU's message and the process
goes on. Short stops (15-25 m/s) keep it to a few seconds."""
import os
import sys

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "cosim"))
import compiled_rollout  # noqa: E402
import master  # noqa: E402
from antiskid_law import AntiSkidLaw  # noqa: E402


def _need(path: str) -> None:
    """A missing build is a failure that names the command (TESTING.md), never a skip."""
    assert os.path.isfile(path), f"{path} is missing: `cargo xtask fmu` builds it"


@pytest.fixture(scope="module")
def rollouts():
    for path in (compiled_rollout.BINARY, master.BRAKE_FMU, master.VALVE_FMU):
        _need(path)
    r = compiled_rollout.Rollouts(compiled_rollout.BINARY, master.VALVE_FMU, master.BRAKE_FMU)
    yield r
    r.close()


def test_law_gives_the_python_currents():
    """20000 steps of random slips, decelerations and speeds (releases, holds, the taxi
    speed) with the default gains and another set: the same currents bit for bit."""
    _need(compiled_rollout.BINARY)
    import json
    import subprocess

    rng = np.random.default_rng(25)
    n, h = 20000, 1e-3
    t = np.arange(n) * h
    slip = np.clip(0.12 + 0.035 * rng.standard_normal(n), -0.05, 1.0)
    a_wheel = np.where(rng.random(n) < 0.005, -60.0, -20.0 * rng.random(n))
    v = np.maximum(60.0 - 3e-3 * np.arange(n), 0.0)
    inputs = np.column_stack([t, np.full(n, h), slip, a_wheel, v])
    for gains in ({}, {"k_i": 1.3, "k_p": 0.05, "t_hold": 0.05, "s_target": 0.1, "v_off": 5.0}):
        law = AntiSkidLaw(**gains)
        python = [law(*row) for row in inputs.tolist()]
        law_input = json.dumps({"gains": gains, "inputs": inputs.tolist()})
        p = subprocess.run([compiled_rollout.BINARY, "law"], input=law_input, capture_output=True, text=True,
                           check=True)
        compiled = json.loads(p.stdout)["current"]
        assert compiled == python
        # releases, and the bias at work between them (measured: 2000-11000 zeros, thousands of levels)
        assert 0 < python.count(0.0) < n - 2000 and len(set(python)) > 1000


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    return master.build_wheel(str(tmp_path_factory.mktemp("wheel")))


@pytest.mark.parametrize("coupling, surface, v0", [("rig", 1, 20.0), ("rig", 2, 25.0), ("port", 1, 15.0),
                                                   ("port", 2, 20.0)])
def test_closed_loop_equals_master_bit_for_bit(rollouts, wheel, coupling, surface, v0):
    """Rig (CompiledWheel) and port (brake_port.CompiledBrake, the 16 t transport wheel)."""
    mass = {"m": 16000.0} if coupling == "port" else None
    ref = master.run(h=1e-3, t_end=6.0, v0=v0, surface=surface, brake="fmu", v_stop=0.1, load=coupling,
                     wheel_fmu=wheel, wheel_parameters=mass)
    run = compiled_rollout.run_input(h=1e-3, t_end=6.0, v0=v0, surface=surface, v_stop=0.1, coupling=coupling,
                                     wheel_parameters=mass)
    row = rollouts.run({**run, "signals": True})
    assert row["status"] == "ok" and row["samples"] == len(ref["time"])
    assert ref["v"][-1] <= 0.1  # stopped
    for name, values in row["signals"].items():  # the port's extra columns are the rig's names' sources
        assert np.array_equal(np.array(values), ref[name]), name
    if surface == 2:
        assert (ref["current"][ref["time"] > 0.3] == 0.0).any()  # the anti-skid released


def test_runs_in_one_process_are_independent(rollouts):
    """The same run after another (and after a failed one) gives the same row; a Discard is a
    row with the valve's message; the process answers on."""
    run = compiled_rollout.run_input(t_end=3.0, v0=15.0, surface=2, v_stop=0.1)
    run["metrics"] = {"mass": 1500.0, "g": 9.81, "mu_peak": 0.8}
    first = rollouts.run(run)
    failed = rollouts.run({**run, "valve_parameters": {"solver.max_steps": 2}, "key": "bad"})
    assert failed["key"] == "bad" and failed["status"].startswith("failed: FmiError: fmi2DoStep of valve")
    assert "discard" in failed["status"] and "solver.max_steps" in failed["status"], failed["status"]
    bad_input = rollouts.run({**run, "valve_parameters": {"no.such": 1.0}})
    assert "no variable \"no.such\"" in bad_input["status"]
    again = rollouts.run(run)
    assert first["status"] == "ok" and 0.0 < first["stop_time"] < 3.0
    for m in compiled_rollout.METRICS:
        assert again[m] == first[m], m

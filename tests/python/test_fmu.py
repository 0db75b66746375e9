"""The packaged FMU through fmpy: validation, the paper's step and ramp experiments for
both valves, agreement across communication steps, FMU state, and the fmi2Discard path.

The FMU is built by `cargo xtask fmu`; its path is $BPSV_FMU or
target/fmu/BrakePressureServoValve.fmu.
"""

import os
import re
import sys
from typing import Any

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.model_description import ModelDescription
from fmpy.validation import validate_fmu

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "validation"))
from fmpy_inputs import input_signal  # noqa: E402
from metrics import step_figures, turning_points  # noqa: E402

FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))

T_STEP = 0.2  # s, time of the current step (paper, Figure 8a/b)
T_END = 3.0  # s


@pytest.fixture(scope="session")
def fmu():
    assert os.path.isfile(FMU), f"{FMU} is missing: build it with `cargo xtask fmu`"
    return FMU


@pytest.fixture(scope="session")
def md(fmu):
    return read_model_description(fmu)


def signal(points: list[tuple[float, float]]) -> np.ndarray:
    """fmpy input table from (t, current) pairs, a repeated time being a step; the other
    inputs at their start values."""
    return input_signal(FMU, points)


def step(current: float) -> np.ndarray:
    return signal([(0.0, 0.0), (T_STEP, 0.0), (T_STEP, current), (T_END, current)])


def simulate(
    fmu: str, inp: np.ndarray, stop_time: float, valve: int = 1, interval: float = 1e-3, **kwargs: Any
) -> np.ndarray:
    return simulate_fmu(
        fmu,
        fmi_type="CoSimulation",
        input=inp,
        start_values={"valve": valve, **kwargs.pop("start_values", {})},
        output=["p_brake", "current", "x_spool", "Q_brake"],
        stop_time=stop_time,
        output_interval=interval,
        **kwargs,
    )


def at(result: np.ndarray, t: float) -> np.void:
    """The sample at time t (the last one recorded there: after an input event)."""
    i = np.flatnonzero(np.isclose(result["time"], t, rtol=0, atol=1e-9))
    assert i.size, f"no sample at t = {t}"
    return result[i[-1]]


def equilibrium(fmu: str, valve: int, current: float) -> float:
    """p_brake of the initial state: the model starts in equilibrium at its inputs."""
    r = simulate(fmu, signal([(0.0, current), (1e-3, current)]), 1e-3, valve=valve)
    return r["p_brake"][0]


def test_validate_fmu_finds_no_problem(fmu):
    assert validate_fmu(fmu) == []


def test_model_description(md):
    assert md.fmiVersion == "2.0"
    assert re.fullmatch(r"\{[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\}", md.guid)
    cs = md.coSimulation
    assert cs.modelIdentifier == "BrakePressureServoValve"
    assert cs.canHandleVariableCommunicationStepSize and cs.canInterpolateInputs
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.providesDirectionalDerivative
    assert cs.maxOutputDerivativeOrder == 1
    units = {u.name: u for u in md.unitDefinitions}
    ma = {d.name: d for d in units["A"].displayUnits}["mA"]
    assert ma.factor == 1000  # value in mA = 1000 * value in A
    assert units["Pa"].baseUnit.kg == 1 and units["Pa"].baseUnit.m == -1 and units["Pa"].baseUnit.s == -2
    names = [v.name for v in md.modelVariables]
    assert len(names) == len(set(names))
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert inputs == {"current", "p_supply", "F_load", "brake_port.p", "brake_port.q"}


@pytest.mark.parametrize("valve", [1, 2])
@pytest.mark.parametrize("current", [0.02, 0.04])
def test_step_rises_and_settles_at_the_equilibrium(fmu, valve, current):
    r = simulate(fmu, step(current), T_END, valve=valve)
    p0, p1 = equilibrium(fmu, valve, 0.0), equilibrium(fmu, valve, current)
    assert p1 > p0 + 1e6, "more current, more brake pressure"
    before = at(r, T_STEP - 1e-3)["p_brake"]
    assert abs(before - p0) <= 1e-9 * abs(p0), "at rest before the step"
    end = r["p_brake"][-1]
    assert r["time"][-1] == pytest.approx(T_END)
    assert abs(end - p1) <= 1e-5 * p1, f"settled at {end} Pa, equilibrium {p1} Pa"
    assert abs(at(r, 2.5)["p_brake"] - end) <= 1e-5 * p1


@pytest.mark.parametrize("valve", [1, 2])
def test_results_agree_across_communication_steps(fmu, valve):
    runs = {h: simulate(fmu, step(0.04), T_END, valve=valve, interval=h) for h in (1e-4, 1e-3, 1e-2)}
    reference = runs[1e-4]
    scale = np.max(np.abs(reference["p_brake"]))
    grid = np.arange(0.0, T_END + 1e-9, 0.01)
    ref = np.array([at(reference, t)["p_brake"] for t in grid])
    for h, r in runs.items():
        p = np.array([at(r, t)["p_brake"] for t in grid])
        worst = np.max(np.abs(p - ref)) / scale
        # The integrator's tolerance is 1e-6; communication points only cut its steps.
        assert worst <= 1e-5, f"communication step {h} s differs by {worst:.2e} of {scale:.3e} Pa"


RAMP = [(0.0, 0.0), (1.5, 0.04), (3.0, 0.04), (4.5, 0.0)]  # Figure 8c, from t = 0


@pytest.mark.parametrize("valve", [1, 2])
def test_ramp_of_40_ma(fmu, valve):
    # 0 -> 40 mA over 1.5 s, hold 1.5 s, back to 0 over 1.5 s.
    r = simulate(fmu, signal(RAMP), 4.5, valve=valve)
    assert r["time"][-1] == pytest.approx(4.5)
    # fmpy holds the input over each step: it lags the ramp by one step.
    assert at(r, 0.75)["current"] == pytest.approx(0.02 - 0.04 / 1.5 * 1e-3, abs=1e-12)
    assert at(r, 3.0)["current"] == pytest.approx(0.04, abs=1e-12)
    p40 = equilibrium(fmu, valve, 0.04)
    assert abs(at(r, 3.0)["p_brake"] - p40) <= 1e-2 * p40
    assert np.all(np.isfinite(r["p_brake"]))
    # Section 4: no oscillation on the rising and the falling side (turning points of the
    # brake pressure larger than 0.2 % of its range).
    t, pb = r["time"], r["p_brake"]
    threshold = 2e-3 * (pb.max() - pb.min())
    for a, b in ((0.0, 1.5), (3.0, 4.5)):
        assert turning_points(pb[(t >= a) & (t <= b)], threshold) == 0, f"oscillation in {a}..{b} s"
    # The pressure follows the current: up on the rising side, down on the falling side.
    assert at(r, 1.5)["p_brake"] > at(r, 0.75)["p_brake"] > at(r, 0.1)["p_brake"]
    assert at(r, 4.4)["p_brake"] < at(r, 3.75)["p_brake"] < at(r, 3.1)["p_brake"]


def analytic_brake_pressure(md: ModelDescription, valve: int, current: float) -> float:
    """Eq 18 (TSBPSV) or Eq 19 (prototype) with the spool at null, from the parameters'
    start values: theta from Eq 1-2, the blocked pilot pressure from Eq 3 at p_ref."""
    p = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.start is not None}
    k_net = p["torque_motor.Ka"] - p["torque_motor.Km"]
    if valve == 2:
        k_net += p["prototype.Kfg"] * p["prototype.r_f"] ** 2
    theta = p["torque_motor.Kt"] * current / k_net
    p_pilot = p["jet_pipe.kq"] * p["jet_pipe.r"] * theta / p["jet_pipe.kc"]
    ph = p["relief_valve.p_set"]
    if valve == 1:
        return ph + (p["spool.A1"] * p_pilot - p["spool.K"] * p["spool.x_v0"]) / p["spool.A2"]
    feedback = p["prototype.Kfg"] * p["prototype.r_f"] * theta
    return ph + (p["spool.A1"] * p_pilot + p["prototype.A_h"] * ph - feedback) / p["prototype.Ac"]


@pytest.mark.parametrize("valve", [1, 2])
@pytest.mark.parametrize("current", [0.01, 0.02, 0.03, 0.04])
def test_steady_pressure_follows_the_analytic_characteristic(fmu, md, valve, current):
    # The leakage the spool feeds at rest moves it off null by a few um: under 1 %.
    expected = analytic_brake_pressure(md, valve, current)
    assert equilibrium(fmu, valve, current) == pytest.approx(expected, rel=1e-2)


def test_prototype_overshoots_more_than_the_tsbpsv(fmu):
    # Section 5.3: 5 % (TSBPSV) against 20 % (prototype) for the 40 mA step.
    figures = {}
    for valve in (1, 2):
        r = simulate(fmu, step(0.04), T_END, valve=valve)
        figures[valve] = step_figures(r["time"], r["p_brake"], T_STEP)
    tsb, proto = figures[1], figures[2]
    assert 0.02 < tsb["overshoot"] < 0.08, tsb
    assert tsb["oscillations"] <= 1, tsb
    assert proto["overshoot"] > tsb["overshoot"] + 0.08, (tsb, proto)


@pytest.mark.parametrize("current", [0.01, 0.02, 0.03, 0.04])
def test_overshoot_is_small_at_every_step_size(fmu, current):
    # validation/MODEL.md, "What sets the step response": the TSBPSV at most 7 % below 40 mA
    # and 5 +- 2 % at 40 mA (measured, Section 5.3), the prototype 20 +- 2 % at 40 mA and
    # above the TSBPSV at every step size.
    inp = signal([(0.0, 0.0), (T_STEP, 0.0), (T_STEP, current), (1.5, current)])
    tsb, proto = (step_figures(r["time"], r["p_brake"], T_STEP, steady_tail=0.1)["overshoot"]
                  for r in (simulate(fmu, inp, 1.5, valve=v) for v in (1, 2)))
    if current < 0.04:
        assert tsb <= 0.07, tsb
    else:
        assert 0.03 <= tsb <= 0.07, tsb
        assert 0.18 <= proto <= 0.22, proto
    assert proto > tsb + 0.05, (tsb, proto)


def slave(fmu: str, md: ModelDescription, name: str) -> FMU2Slave:
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier="BrakePressureServoValve",
                  instanceName=name)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return s


def test_ramp_with_input_derivatives_follows_the_ramp(fmu, md):
    # fmpy's own set_input_derivatives needs exactly 9 inputs (fmpy 0.3.32), so a small
    # master drives the FMU: the same ramp, held or extrapolated over each 1 ms step.
    vr = {v.name: v.valueReference for v in md.modelVariables}
    h, n = 1e-3, 1500

    def run(derivatives: bool) -> tuple[np.ndarray, np.ndarray]:
        s = slave(fmu, md, "ramp")
        p, u = [], []
        for k in range(n):
            t = k * h
            s.setReal([vr["current"]], [0.04 * t / 1.5])
            if derivatives:
                s.setRealInputDerivatives([vr["current"]], [1], [0.04 / 1.5])
            s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            p.append(s.getReal([vr["p_brake"]])[0])
            u.append(s.getReal([vr["current"]])[0])
        s.terminate()
        s.freeInstance()
        return np.array(p), np.array(u)

    (p_held, u_held), (p_ramp, u_ramp) = run(False), run(True)
    t_end = h * np.arange(1, n + 1)
    assert np.allclose(u_ramp, 0.04 * t_end / 1.5, rtol=0, atol=1e-15), "extrapolated to the step's end"
    assert np.allclose(u_held, 0.04 * (t_end - h) / 1.5, rtol=0, atol=1e-15), "held over the step"
    scale = np.max(np.abs(p_ramp))
    difference = np.max(np.abs(p_held - p_ramp))
    # Holding lags the ramp by one step: a small difference, but not none.
    assert 0 < difference <= 1e-2 * scale, f"{difference:.3e} Pa of {scale:.3e} Pa"


def test_serialized_fmu_state_continues_identically(fmu, md):
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = slave(fmu, md, "state")
    s.setReal([vr["current"]], [0.04])

    def run(t: float) -> list[list[float]]:
        values = []
        for _ in range(100):
            s.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
            t += 1e-3
            values.append(s.getReal([vr["p_brake"], vr["x_spool"]]))
        return values

    state = s.getFMUstate()
    data = s.serializeFMUstate(state)
    first = run(0.0)
    restored = s.deSerializeFMUstate(data)
    s.setFMUstate(restored)
    assert run(0.0) == first
    s.freeFMUstate(state)
    s.freeFMUstate(restored)
    s.terminate()
    s.freeInstance()


def test_integrator_failure_stops_the_simulation_cleanly(fmu, md):
    # Three integrator steps per communication step cannot reach t = 1 s: fmi2Discard.
    messages = []

    def logger(component: object, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        messages.append((status, category.decode(), message.decode()))

    r = simulate(fmu, step(0.04), T_END, interval=1.0, start_values={"solver.max_steps": 3}, logger=logger)
    assert r["time"][-1] < T_END, "fmpy stopped at the last successful time"
    assert np.all(np.isfinite(r["p_brake"]))
    # The FMU said why, once, under logStatusDiscard, and where it stopped.
    discards = [m for m in messages if m[0] == 2]
    assert len(discards) == 1, messages
    _, category, message = discards[0]
    assert category == "logStatusDiscard"
    found = re.match(
        r"fmi2DoStep: the step from 0 s to (\S+) s failed at (\S+) s: too many steps.*solver.max_steps = 3", message
    )
    assert found, message
    end, reached = float(found.group(1)), float(found.group(2))
    assert 0 < reached < end <= 1
    # fmpy asked fmi2GetBooleanStatus(fmi2Terminated), then recorded its last sample at
    # fmi2GetRealStatus(fmi2LastSuccessfulTime): the time in the message.
    assert r["time"][-1] == reached
    assert not [m for m in messages if m[0] == 3], "no error: fmi2Terminate after the discard is legal"

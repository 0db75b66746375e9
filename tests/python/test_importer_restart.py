"""Model Exchange with an importer that restarts its integrator only when the FMU says so, as
the Reference-FMUs' fmusim 0.0.39 does with CVODE: at an input event it enters Event Mode,
sets the new inputs, calls fmi2NewDiscreteStates (fmi3UpdateDiscreteStates) until nothing
more is needed, enters Continuous-Time Mode, and reinitializes CVODE only if
valuesOfContinuousStatesChanged or nominalsOfContinuousStatesChanged. CVODE (BDF, normal
mode, fmpy's CVodeSolver) has by then stepped far past the event in the quiet equilibrium
before it: without the FMU's flag it keeps interpolating the trajectory of the old input.

The FMU reports the jump of the current as changed state values, so the 40 mA step at
0.2 s is under way by 0.202 s (the torque motor at 98 % of its new angle, the spool moved by
0.23 mm, the brake pressure starting to rise), in both standards, as with fmpy's own loop
(which restarts CVode at every event) and in co-simulation.
"""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model
from fmpy.sundials import CVodeSolver

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "validation"))
from fmpy_inputs import input_signal  # noqa: E402

FMU2 = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))
FMU3 = os.environ.get("BPSV_FMU3", os.path.join(os.path.dirname(FMU2), "fmi3", "BrakePressureServoValve.fmu"))
FMUS = {"2.0": FMU2, "3.0": FMU3}
T_STEP, STOP, CURRENT = 0.2, 0.25, 0.04
CHECK = T_STEP + 2e-3  # where the step must be under way
OUTPUTS = ["theta", "x_spool", "p_brake"]


class _NoInput:
    """fmpy's solver applies inputs in its root function; this importer sets them itself."""

    def apply(self, time: float) -> None:
        pass


def _instance(fmu: str, version: str):
    md = read_model_description(fmu)
    cls = FMU2Model if version == "2.0" else FMU3Model
    model = cls(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier=md.modelExchange.modelIdentifier,
                instanceName="fmusim-like")
    model.instantiate()
    if version == "2.0":
        model.setupExperiment(startTime=0.0)
        model.enterInitializationMode()
    else:
        model.enterInitializationMode(startTime=0.0)
    model.exitInitializationMode()
    return md, model


def _event(model, version: str, vr: int, value: float) -> tuple[bool, bool]:
    """Event Mode, the new input, the discrete-state loop, Continuous-Time Mode: whether the
    FMU reported new state values and new nominals."""
    model.enterEventMode()
    if version == "2.0":
        model.setReal([vr], [value])
    else:
        model.setFloat64([vr], [value])
    values = nominals = False
    while True:
        info = model.newDiscreteStates() if version == "2.0" else model.updateDiscreteStates()
        needed, terminate, nominals_changed, values_changed = info[:4]
        assert not terminate
        values, nominals = values or values_changed, nominals or nominals_changed
        if not needed:
            break
    model.enterContinuousTimeMode()
    return values, nominals


def fmusim_like(version: str, reset_on_flags: bool = True, interval: float = 1e-3) -> dict[str, np.ndarray]:
    """{"time", OUTPUTS...} every `interval` from fmusim's loop with CVODE (rtol 1e-6); the
    current steps to 40 mA at T_STEP. `reset_on_flags=False`: an importer that never
    restarts its integrator (what fmusim did with an FMU that reported nothing)."""
    md, model = _instance(FMUS[version], version)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    if version == "2.0":
        model.newDiscreteStates()
    else:
        model.updateDiscreteStates()
    model.enterContinuousTimeMode()
    get_dx = model.getDerivatives if version == "2.0" else model.getContinuousStateDerivatives
    get = model.getReal if version == "2.0" else model.getFloat64
    solver = CVodeSolver(nx=md.numberOfContinuousStates, nz=0, get_x=model.getContinuousStates,
                         set_x=model.setContinuousStates, get_dx=get_dx, get_z=model.getEventIndicators,
                         get_nominals=model.getNominalsOfContinuousStates, set_time=model.setTime, input=_NoInput(),
                         startTime=0.0, relativeTolerance=1e-6, maxNumSteps=100000)
    outputs = [vrs[n] for n in OUTPUTS]
    t, rows, stepped = 0.0, [[0.0, *get(outputs)]], False
    while t < STOP - 1e-12:
        t_next = min(t + interval, STOP)
        if not stepped and t < T_STEP < t_next + 1e-12:
            t_next = T_STEP
        _, _, t = solver.step(t, t_next)
        model.setTime(t)
        model.completedIntegratorStep()
        if not stepped and abs(t - T_STEP) < 1e-12:
            stepped = True
            values, nominals = _event(model, version, vrs["current"], CURRENT)
            assert values and not nominals, "the jump of the current is reported as new state values"
            if reset_on_flags and (values or nominals):
                solver.reset(t)
        rows.append([t, *get(outputs)])
    model.terminate()
    model.freeInstance()
    table = np.array(rows)
    return {n: table[:, k] for k, n in enumerate(["time", *OUTPUTS])}


@pytest.fixture(scope="module")
def co_simulation() -> dict[str, np.ndarray]:
    """The reference: the FMI 2.0 co-simulation of the same step, every millisecond."""
    inp = input_signal(FMU2, [(0.0, 0.0), (T_STEP, 0.0), (T_STEP, CURRENT), (STOP, CURRENT)])
    return simulate_fmu(FMU2, input=inp, stop_time=STOP, output_interval=1e-3, output=OUTPUTS)


def rise(r, name: str, t: float = CHECK) -> float:
    """`name` at `t` minus its value at the step."""
    i, j = (int(np.argmin(np.abs(r["time"] - s))) for s in (t, T_STEP))
    assert abs(r["time"][i] - t) < 1e-9 and abs(r["time"][j] - T_STEP) < 1e-9, "samples at the step and at t"
    return float(r[name][i] - r[name][j])


def assert_under_way(r, cs) -> None:
    """At 0.202 s the torque motor's angle and the spool's travel since the step within 1 %
    of the co-simulation's (clear motions: 4 mrad, 0.23 mm), the brake pressure's rise by
    0.21 s within 1 % of its (1.2 MPa over the first 5 ms), and the pressure within 0.5 %
    of its range over the whole run."""
    assert rise(cs, "theta") > 4e-3 and rise(cs, "x_spool") > 2e-4 and rise(cs, "p_brake", 0.205) > 1e6
    for name, t in (("theta", CHECK), ("x_spool", CHECK), ("p_brake", 0.205)):
        assert abs(rise(r, name, t) - rise(cs, name, t)) <= 0.01 * rise(cs, name, t), (name, rise(r, name, t))
    deviation = np.max(np.abs(np.interp(cs["time"], r["time"], r["p_brake"]) - cs["p_brake"]))
    assert deviation <= 5e-3 * np.ptp(cs["p_brake"]), deviation


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_an_importer_that_restarts_only_when_told_answers_at_once(version, co_simulation):
    assert_under_way(fmusim_like(version), co_simulation)


def test_without_the_flag_that_importer_answers_late(co_simulation):
    """The same loop ignoring the flag, as fmusim met an FMU that reported nothing: CVODE
    interpolates the old trajectory past the step (the case the flag exists for): nothing
    moves by the end of the run, 50 ms after the step."""
    r = fmusim_like("2.0", reset_on_flags=False)
    for name in OUTPUTS:
        assert abs(rise(r, name, STOP)) <= 1e-6 * abs(rise(co_simulation, name, STOP)), name


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_fmpy_cvode_answers_at_once(version, co_simulation):
    """fmpy's simulate_fmu (CVode, restarting at every input event) in Model Exchange."""
    fmu = FMUS[version]
    inp = input_signal(fmu, [(0.0, 0.0), (T_STEP, 0.0), (T_STEP, CURRENT), (STOP, CURRENT)])
    r = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-6, input=inp,
                     stop_time=STOP, output_interval=1e-3, output=OUTPUTS)
    assert_under_way(r, co_simulation)

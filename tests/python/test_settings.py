"""The importer's settings through fmpy: simulate_fmu's relative_tolerance is the
integrator's (fmpy passes it to fmi2SetupExperiment for co-simulation, the default
experiment's 1e-6 when not given), an explicit solver.rtol wins over it, and with debug
logging the messages are plain sentences under the declared categories."""

import os
from typing import Any

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))

STEP = np.array([(0.0, 0.0), (0.05, 0.0), (0.05, 0.04), (0.4, 0.04)], dtype=[("time", float), ("current", float)])


@pytest.fixture(scope="session")
def fmu():
    assert os.path.isfile(FMU), f"{FMU} is missing: build it with `cargo xtask fmu`"
    return FMU


def p_brake(fmu: str, **kwargs: Any) -> np.ndarray:
    r = simulate_fmu(
        fmu, fmi_type="CoSimulation", input=STEP, output=["p_brake"], stop_time=0.4, output_interval=1e-3, **kwargs
    )
    return r["p_brake"]


def test_relative_tolerance_is_the_integrators(fmu):
    reference = p_brake(fmu, start_values={"solver.rtol": 1e-12})
    scale = np.abs(reference).max()
    error = {tol: np.abs(p_brake(fmu, relative_tolerance=tol) - reference).max() / scale for tol in (1e-3, 1e-9)}
    assert error[1e-9] <= 2e-9, error
    assert error[1e-3] <= 2e-3, error
    assert error[1e-3] > 1e3 * error[1e-9], error
    assert np.array_equal(p_brake(fmu), p_brake(fmu, relative_tolerance=1e-6)), "the default is the experiment's 1e-6"
    explicit = p_brake(fmu, start_values={"solver.rtol": 1e-8})
    overridden = p_brake(fmu, relative_tolerance=1e-3, start_values={"solver.rtol": 1e-8})
    assert np.array_equal(overridden, explicit), "solver.rtol wins"


def test_tunable_parameters_and_log_categories_are_declared(fmu):
    md = read_model_description(fmu)
    tunable = sorted(v.name for v in md.modelVariables if v.variability == "tunable")
    assert tunable == [
        "actuator.B_seal", "actuator.Bg", "actuator.Kg", "relief_valve.p_set", "solver.max_steps", "solver.rtol"
    ]
    for v in md.modelVariables:
        if v.variability == "tunable":
            assert v.causality == "parameter" and v.start is not None and v.initial in (None, "exact"), v.name
    rtol = next(v for v in md.modelVariables if v.name == "solver.rtol")
    assert float(rtol.start) == float(md.defaultExperiment.tolerance)
    names = [c.name for c in md.logCategories]
    assert "logEvents" in names and "logCalls" in names


def test_debug_logging_messages_are_plain_sentences(fmu):
    messages = []

    def logger(component: object, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        messages.append((status, category.decode(), message.decode()))

    p_brake(fmu, debug_logging=True, logger=logger, relative_tolerance=1e-6)
    categories = {c for _, c, _ in messages}
    assert categories <= {"logEvents", "logCalls"}, categories
    events = [m for _, c, m in messages if c == "logEvents"]
    assert len(events) <= 6, events
    assert events[0] == (
        "fmi2SetupExperiment: start time 0 s, stop time 0.4 s, relative tolerance 1e-6 "
        "(used by the integrator as solver.rtol)"
    ), events
    assert not [m for _, _, m in messages if "Some(" in m or "None" in m]

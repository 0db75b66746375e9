"""The exposed states through fmpy: the model description still validates, states and
their derivatives are what fmpy reads, and fmi2GetDirectionalDerivative answers for an
output with respect to a state.

The FMU is built by `cargo xtask fmu`; its path is $BPSV_FMU or
target/fmu/BrakePressureServoValve.fmu.
"""

import os
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.model_description import ModelDescription
from fmpy.validation import validate_fmu

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))


@pytest.fixture(scope="module")
def md():
    assert os.path.isfile(FMU), f"{FMU} is missing: build it with `cargo xtask fmu`"
    return read_model_description(FMU)


@pytest.fixture(scope="module")
def unzipped():
    d = extract(FMU)
    yield d
    shutil.rmtree(d, ignore_errors=True)


def slave(
    md: ModelDescription, unzipped: str, current: float, segments: int = 4
) -> tuple[FMU2Slave, dict[str, int]]:
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(
        guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="lin"
    )
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setInteger([vr["brake_line.segments"]], [segments])
    s.setReal([vr["current"]], [current])
    s.exitInitializationMode()
    return s, vr


def test_validate_fmu_is_clean_with_states():
    assert validate_fmu(FMU) == []


def test_states_and_derivatives_are_declared(md):
    states = [v for v in md.modelVariables if v.causality == "local" and v.derivative is None]
    derivatives = [v for v in md.modelVariables if v.derivative is not None]
    assert len(states) == len(derivatives) == 76
    assert [d.derivative.name for d in derivatives] == [s.name for s in states]
    assert all(d.name == f"der({d.derivative.name})" for d in derivatives)
    assert {u.variable.name for u in md.derivatives} == {d.name for d in derivatives}
    names = [s.name for s in states]
    assert names[:10] == [
        "torque_motor.theta", "torque_motor.omega", "jet_pipe.p_L", "spool.x", "spool.v",
        "actuator.y", "actuator.v", "relief_valve.x", "relief_valve.v", "relief_valve.p_cj",
    ]
    assert names[10] == "brake_line.p[0]" and names[26] == "brake_line.p[16]" and names[27] == "brake_line.q[1]"
    units = {s.name: s.unit for s in states}
    assert units["spool.x"] == "m" and units["brake_line.q[1]"] == "m3/s" and units["torque_motor.omega"] == "rad/s"
    assert {d.name: d.unit for d in derivatives}["der(brake_line.q[1])"] == "m3/s2"
    # ModelStructure: p_brake is computed from the brake-line node pressures only.
    p_brake = next(o for o in md.outputs if o.variable.name == "p_brake")
    assert {d.name for d in p_brake.dependencies} == {f"brake_line.p[{k}]" for k in range(1, 17)}


def test_directional_derivative_of_an_output_with_respect_to_a_state(md, unzipped):
    s, vr = slave(md, unzipped, 0.04)
    try:
        # p_brake is the last brake-line node: p[4] with 4 segments.
        assert s.getDirectionalDerivative([vr["p_brake"]], [vr["brake_line.p[4]"]], [1.0]) == [1.0]
        assert s.getDirectionalDerivative([vr["p_brake"]], [vr["brake_line.p[3]"]], [1.0]) == [0.0]
        # Q_brake through the metering edges falls as the port pressure rises.
        dq = s.getDirectionalDerivative([vr["Q_brake"], vr["p_port_B"]], [vr["brake_line.p[0]"]], [1.0])
        assert dq[0] < 0.0 and dq[1] == 1.0
        # A state derivative with respect to a state, and an inactive state's derivative.
        d_velocity = s.getDirectionalDerivative([vr["der(spool.x)"]], [vr["spool.v"]], [1.0])
        assert d_velocity == pytest.approx([1.0], rel=1e-8)
        assert s.getDirectionalDerivative([vr["der(brake_line.p[9])"]], [vr["brake_line.p[9]"]], [1.0]) == [0.0]
        # The states read through fmi2GetReal: the actuator chamber carries p_brake.
        p_brake, p4, p9 = s.getReal([vr["p_brake"], vr["brake_line.p[4]"], vr["brake_line.p[9]"]])
        assert p4 == p_brake and p9 == 0.0
    finally:
        s.terminate()
        s.freeInstance()


def test_linearisation_through_fmpy_gives_the_static_gain(md, unzipped):
    """D - C A^-1 B from current to p_brake equals the slope of the static characteristic."""
    s, vr = slave(md, unzipped, 0.04, segments=6)
    try:
        states = [v.valueReference for v in md.modelVariables if v.causality == "local" and v.derivative is None]
        derivatives = [v.valueReference for v in md.modelVariables if v.derivative is not None]
        a = np.array([s.getDirectionalDerivative(derivatives, [x], [1.0]) for x in states]).T
        active = [i for i in range(len(states)) if a[i].any() or a[:, i].any()]
        assert len(active) == 10 + 7 + 6 + 5 + 4
        a = a[np.ix_(active, active)]
        b = np.array(s.getDirectionalDerivative([derivatives[i] for i in active], [vr["current"]], [1.0]))
        c = np.array([s.getDirectionalDerivative([vr["p_brake"]], [states[i]], [1.0])[0] for i in active])
        d = s.getDirectionalDerivative([vr["p_brake"]], [vr["current"]], [1.0])[0]
        gain = d - c @ np.linalg.solve(a, b)
    finally:
        s.terminate()
        s.freeInstance()
    p = []
    for current in (0.039, 0.041):
        t, _ = slave(md, unzipped, current, segments=6)
        p.append(t.getReal([vr["p_brake"]])[0])
        t.terminate()
        t.freeInstance()
    slope = (p[1] - p[0]) / 0.002
    assert gain == pytest.approx(slope, rel=1e-2)


def test_simulate_fmu_records_states(md):
    step = np.array([(0.0, 0.0), (0.05, 0.0), (0.05, 0.04), (0.2, 0.04)], dtype=[("time", float), ("current", float)])
    outputs = ["p_brake", "brake_line.p[4]", "der(spool.x)", "spool.v"]
    r = simulate_fmu(FMU, input=step, output=outputs, stop_time=0.2, output_interval=1e-3)
    assert np.array_equal(r["p_brake"], r["brake_line.p[4]"])
    assert np.allclose(r["der(spool.x)"], r["spool.v"], rtol=0, atol=1e-15)
    assert r["p_brake"][-1] > 8e6

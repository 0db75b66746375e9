"""The compiled brake and wheel, MainGearBrake.fmu (brake/, `cargo xtask fmu`), through fmpy:
its model description valid, non-finite input refused, and in rig coupling the closed loop
with the valve FMU and the anti-skid against the same loop with the pythonfmu wheel
(cosim/Wheel.py, the foreign model) on the same parameters (master.run(brake="fmu")).

The FMUs are $BPSV_FMU and $MAIN_GEAR_BRAKE_FMU, or target/fmu/.
"""

import os
import sys

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "cosim"))
import master  # noqa: E402

DRY, WET = 1, 2


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    for fmu in (master.VALVE_FMU, master.BRAKE_FMU):
        assert os.path.isfile(fmu), f"{fmu} is missing: build it with `cargo xtask fmu`"
    return master.build_wheel(str(tmp_path_factory.mktemp("wheel")))


def test_the_model_description_is_valid():
    assert os.path.isfile(master.BRAKE_FMU), f"{master.BRAKE_FMU} is missing: build it with `cargo xtask fmu`"
    assert validate_fmu(master.BRAKE_FMU) == []
    md = read_model_description(master.BRAKE_FMU)
    names = {v.name for v in md.modelVariables}
    assert {"coupling", "runway", "brake_port.c", "brake_port.p", "brake_port.q", "F_reaction", "E_kin"} <= names
    assert md.modelExchange is not None and md.coSimulation is not None


def test_non_finite_input_is_an_error_and_leaves_no_nan():
    fmu = master.Slave(master.BRAKE_FMU, "brake")
    try:
        fmu.fmu.setupExperiment(startTime=0.0)
        fmu.fmu.enterInitializationMode()
        fmu.fmu.exitInitializationMode()
        with pytest.raises(FMICallException) as error:
            fmu.set({"y_piston": float("nan")})
        assert error.value.status == 3  # fmi2Error
        fmu.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        out = fmu.get(master.WHEEL_OUTPUTS)
        assert all(np.isfinite(list(out.values()))), out
    finally:
        fmu.free()


def releases(r: dict[str, np.ndarray]) -> np.ndarray:
    """The instants the anti-skid releases the brake (current 0 after 0.1 s)."""
    released = (r["current"] == 0.0) & (r["time"] > 0.1)
    return r["time"][np.flatnonzero(released[1:] & ~released[:-1]) + 1]


@pytest.mark.parametrize("surface", [DRY, WET])
def test_the_compiled_wheel_stops_where_the_python_wheel_stops(wheel, surface):
    """From 70 m/s to the stop at 1 ms: the stop distance agrees within 1e-7 (measured
    2e-11 dry, 6.5e-9 wet; the issue asks 0.5 %) and the releases are the same (none dry,
    four wet), each at the same step."""
    python = master.run(h=1e-3, t_end=15.0, v0=70.0, surface=surface, wheel_fmu=wheel, brake="python")
    compiled = master.run(h=1e-3, t_end=15.0, v0=70.0, surface=surface, wheel_fmu=wheel, brake="fmu")
    assert python["v"][-1] < 1e-6 and abs(compiled["v"][-1]) < 1e-5
    assert abs(compiled["x"][-1] / python["x"][-1] - 1.0) < 1e-7, (compiled["x"][-1], python["x"][-1])
    a, b = releases(python), releases(compiled)
    assert a.size == b.size == (0 if surface == DRY else 4), (a, b)
    assert np.array_equal(a, b), (a, b)
    lost = compiled["E_kin"][0] - compiled["E_kin"][-1]
    dissipated = compiled["E_brake"][-1] + compiled["E_tyre"][-1] + compiled["E_drag"][-1]
    assert abs(lost - dissipated) < 1e-5 * lost


def test_the_compiled_wheel_is_for_the_rig():
    with pytest.raises(ValueError):
        master.run(load="port", brake="fmu")

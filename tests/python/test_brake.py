"""The compiled brake and wheel, MainGearBrake.fmu (brake/, `cargo xtask fmu`), through fmpy:
its model descriptions valid (FMI 2.0 and 3.0), non-finite input refused; in rig coupling
the closed loop with the valve FMU and the anti-skid against the same loop with the
pythonfmu wheel (cosim/Wheel.py, the foreign model) on the same parameters
(master.run(brake="fmu")); through the valve's hydraulic port against the pythonfmu pair
AircraftBrake.fmu + Wheel.fmu (master.run(load="port", brake="fmu")), and as the rig's
actuator on the port against the rig mode; Model Exchange and FMI 3.0 against the FMI 2.0
co-simulation; validation/COSIMULATION.md's parameter table against the model description.

The FMUs are $BPSV_FMU, $MAIN_GEAR_BRAKE_FMU and $MAIN_GEAR_BRAKE_FMU3, or target/fmu/.
About 26 s on the 2-core development machine (37 s while it is shared), 14 s of it the four
port rollouts (most of it the pair's two).
"""

import os
import sys

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "cosim"))
sys.path.insert(0, os.path.join(REPO, "validation"))
import brake_port  # noqa: E402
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
    """From 70 m/s to the stop at 1 ms: the stop distance agrees within 1.5e-6 (measured
    1.4e-10 dry, 1.5e-7 wet, both integrated at rtol 1e-6; the issue asks 0.5 %) and the
    releases are the same (none dry, four wet), each at the same step."""
    python = master.run(h=1e-3, t_end=15.0, v0=70.0, surface=surface, wheel_fmu=wheel, brake="python")
    compiled = master.run(h=1e-3, t_end=15.0, v0=70.0, surface=surface, wheel_fmu=wheel, brake="fmu")
    assert python["v"][-1] < 1e-6 and abs(compiled["v"][-1]) < 1e-5
    assert abs(compiled["x"][-1] / python["x"][-1] - 1.0) < 1.5e-6, (compiled["x"][-1], python["x"][-1])
    a, b = releases(python), releases(compiled)
    assert a.size == b.size == (0 if surface == DRY else 4), (a, b)
    assert np.array_equal(a, b), (a, b)
    lost = compiled["E_kin"][0] - compiled["E_kin"][-1]
    dissipated = compiled["E_brake"][-1] + compiled["E_tyre"][-1] + compiled["E_drag"][-1]
    assert abs(lost - dissipated) < 1e-5 * lost


def test_an_unknown_brake_is_refused():
    with pytest.raises(ValueError, match="brake = 'matlab'"):
        master.run(load="port", brake="matlab")


# --- through the hydraulic port: the compiled brake against the pythonfmu pair ----------------


def test_the_compiled_defaults_are_the_pairs():
    """CompiledBrake runs the compiled FMU on its own start values for the brake: they are
    AircraftBrake.py's (through master.AIRCRAFT_TO_BRAKE; Zc is set from the valve in both),
    and its wheel's are TRANSPORT_WHEEL's, so that the comparison below is on one set."""
    from AircraftBrake import AircraftBrake

    pair = AircraftBrake(instance_name="defaults", resources=None, visible=False)
    start = {v.name: v.start for v in read_model_description(master.BRAKE_FMU).modelVariables}
    parameters = [n for n in master.AIRCRAFT_TO_BRAKE if n not in ("c", "p", "q", "y_piston", "v_piston", "Zc")]
    assert len(parameters) == 19
    for name in parameters:
        assert float(start[master.AIRCRAFT_TO_BRAKE[name]]) == float(getattr(pair, name)), name
    for name, value in brake_port.TRANSPORT_WHEEL.items():
        if name not in master.WHEEL_NUMERICS:
            assert float(start[master.WHEEL_TO_BRAKE[name]]) == value, name


@pytest.fixture(scope="module")
def pair_brake(tmp_path_factory):
    """AircraftBrake.fmu, the pythonfmu brake of the pair."""
    return brake_port.build_brake(str(tmp_path_factory.mktemp("brake")))


@pytest.fixture(scope="module")
def port_rollouts(wheel, pair_brake):
    """From 70 m/s to 0.01 m/s at 1 ms through the port, dry and wet: the pythonfmu pair
    (AircraftBrake.fmu + Wheel.fmu) and the compiled brake and wheel in one."""
    out = {}
    for surface in (DRY, WET):
        for brake, fmu in (("python", pair_brake), ("fmu", master.BRAKE_FMU)):
            out[surface, brake] = master.run(h=1e-3, t_end=12.0, v0=70.0, surface=surface, wheel_fmu=wheel,
                                             load="port", brake=brake, brake_fmu=fmu, v_stop=0.01)
    return out


@pytest.mark.parametrize("surface", [DRY, WET])
def test_the_compiled_brake_on_the_port_stops_where_the_pair_stops(port_rollouts, surface):
    """The compiled brake and wheel against the pair through the port on the same
    parameters. Measured at 1 ms: stop distance dry 258.545 against 258.578 m (-1.26e-4),
    wet 332.82 against 335.06 m (-6.7e-3); the peak brake pressure (10.03 MPa) within 1.4e-9
    dry and 1.4e-7 wet; no release dry, wet 23 against 25, the first at the same step, the
    first ten within 4 ms. The pair couples brake and wheel by a Jacobi exchange (the wheel
    takes the brake's stroke at t, held over the step: its clamp force lags the compiled
    model's by up to one step); the difference falls with the step, dry -6.3e-5 at 0.5 ms,
    -3.1e-5 at 0.25 ms, wet -5.5e-3 and -7.5e-4 (validation/COSIMULATION.md). Bounds about
    ten times these; the compiled model's energy balance within 1.5e-7 of the kinetic
    energy lost (measured 1.5e-8 dry, 2.1e-10 wet) and its volume balance to rounding."""
    pair, compiled = port_rollouts[surface, "python"], port_rollouts[surface, "fmu"]
    for r in (pair, compiled):
        assert r["v"][-1] <= 0.01 and r["v"][-2] > 0.01
    ratio = compiled["x"][-1] / pair["x"][-1] - 1.0
    assert abs(ratio) < (1.5e-3 if surface == DRY else 5e-2), (compiled["x"][-1], pair["x"][-1])
    peak = compiled["p_brake"].max() / pair["p_brake"].max() - 1.0
    assert abs(peak) < (2e-8 if surface == DRY else 2e-6), peak
    assert 1.0e7 < compiled["p_brake"].max() < 1.01e7
    a, b = releases(pair), releases(compiled)
    if surface == DRY:
        assert a.size == b.size == 0, (a, b)
    else:
        assert a.size > 15 and abs(a.size - b.size) <= 5, (a, b)
        assert a[0] == b[0] and np.abs(a[:10] - b[:10]).max() < 0.04, (a[:10], b[:10])
    lost = compiled["E_kin"][0] - compiled["E_kin"][-1]
    dissipated = compiled["E_brake"][-1] + compiled["E_tyre"][-1] + compiled["E_drag"][-1]
    assert abs(lost - dissipated) < 1.5e-7 * lost
    volume = compiled["brake.V_in"] - compiled["brake.V_leak"] - compiled["brake.V_stored"]
    assert np.abs(volume).max() < 1e-12 * compiled["brake.V_stored"].max()


@pytest.fixture(scope="module")
def rig_steps(pair_brake):
    """The paper's 20 and 40 mA steps (to 1 s) at 1 ms: the valve in rig mode, and through
    the port the rig's actuator as the compiled brake (compiled_rig_parameters) and as
    AircraftBrake.fmu (rig_brake_parameters)."""
    from rig import EXPERIMENTS

    out = {}
    for name in ("step_20mA", "step_40mA"):
        points = EXPERIMENTS[name][0]
        out[name] = (brake_port.step_response(points, 1.0, 1e-3, "rig"),
                     brake_port.step_response(points, 1.0, 1e-3, "port", brake_type="fmu"),
                     brake_port.step_response(points, 1.0, 1e-3, "port", brake_fmu=pair_brake))
    return out


@pytest.mark.parametrize("name", ["step_20mA", "step_40mA"])
def test_the_compiled_brake_as_the_rigs_actuator_is_the_rig(rig_steps, name):
    """The compiled brake with the rig's actuator on the far side of the port against the
    rig mode: steady pressure within 3e-9 (measured 8e-11 at 20 mA, 3.2e-10 at 40 mA),
    overshoot within 0.4 point of the rig's as issue 20's port test (measured 6.770 -> 6.930 %
    and 4.791 -> 4.986 %: the wave held over the step) and within 0.1 point of
    AircraftBrake.fmu's in the same place (measured 0.008 and 0.001 point: the same brake)."""
    from metrics import step_figures
    from rig import T_STEP

    rig, compiled, pair = (step_figures(r["time"], r["p_brake"], T_STEP, interpolate=True) for r in rig_steps[name])
    assert abs(compiled["steady"] / rig["steady"] - 1.0) < 3e-9
    assert abs(compiled["overshoot"] - rig["overshoot"]) < 4e-3
    assert abs(compiled["overshoot"] - pair["overshoot"]) < 1e-3
    assert rig_steps[name][1]["y_piston"].max() < 0.01  # the stack 20 mm out is never touched


# --- Model Exchange and FMI 3.0 through fmpy -------------------------------------------------

FMU3 = os.environ.get("MAIN_GEAR_BRAKE_FMU3", os.path.join(REPO, "target", "fmu", "fmi3", "MainGearBrake.fmu"))
COMPARED = ["v", "omega", "x", "F_clamp", "brake_port.p", "E_brake", "stroke"]
# the wave at the brake's port held at 0 and from 0.1 s at 5 MPa (a step: the time repeated),
# the rig's inputs at 0
HELD_WAVE = np.array([(t, c, 0.0, 0.0, 0.0) for t, c in ((0.0, 0.0), (0.1, 0.0), (0.1, 5e6), (3.0, 5e6))],
                     dtype=[("time", float), ("brake_port.c", float), ("y_piston", float), ("v_piston", float),
                            ("p_brake", float)])
CASES = {"free-rolling": ({}, None, 5.0), "braked": ({"coupling": 2}, HELD_WAVE, 3.0)}


def test_the_fmi3_model_description_is_valid():
    assert os.path.isfile(FMU3), f"{FMU3} is missing: build it with `cargo xtask fmu`"
    assert validate_fmu(FMU3) == []
    md = read_model_description(FMU3)
    assert md.fmiVersion == "3.0" and md.modelExchange is not None and md.coSimulation is not None


def on_grid(r: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The rows of r at the times t, the last of each time (Model Exchange records both sides
    of the input's step)."""
    r = r[np.r_[r["time"][1:] != r["time"][:-1], True]]
    assert np.allclose(r["time"], t, rtol=0.0, atol=1e-9)
    return r


@pytest.mark.parametrize("case", CASES)
def test_model_exchange_and_fmi3_are_the_cosimulation(case):
    """fmpy's simulate_fmu at 1 ms output: the FMI 2.0 FMU as Model Exchange (fmpy's CVode at
    the DefaultExperiment tolerance 1e-6) and the FMI 3.0 FMU in co-simulation against the
    FMI 2.0 co-simulation, free-rolling from 70 m/s for 5 s (rig coupling, no input) and
    braked by the wave held at 5 MPa from 0.1 s for 3 s (port coupling: the clearance
    closes, the stack clamps). The largest difference over the run, relative to the
    output's largest value, measured free-rolling 1.5e-5 (omega, the wheel's spin-up from
    v0/R at the start; v 8.8e-8, x 1.6e-7), braked 9.3e-5 (brake_port.p, the fill after the
    step; F_clamp 8.7e-6, omega 1.5e-5); bounds 10 times. FMI 3.0 co-simulation is the same
    core and integrator: bit for bit."""
    start, signal, stop = CASES[case]
    runs = {kind: simulate_fmu(fmu, fmi_type=fmi_type, start_values=start, input=signal, stop_time=stop,
                               output_interval=1e-3, output=COMPARED)
            for kind, fmu, fmi_type in (("cs2", master.BRAKE_FMU, "CoSimulation"),
                                        ("me2", master.BRAKE_FMU, "ModelExchange"),
                                        ("cs3", FMU3, "CoSimulation"))}
    cs = runs["cs2"]
    me = on_grid(runs["me2"], cs["time"])
    bound = 2e-4 if case == "free-rolling" else 1e-3
    for name in COMPARED:
        scale = max(np.abs(cs[name]).max(), 1e-30)
        assert np.abs(me[name] - cs[name]).max() < bound * scale, name
        assert np.array_equal(runs["cs3"][name], cs[name]), name
    assert cs["v"][-1] < 70.0 and (case == "free-rolling") == (cs["F_clamp"].max() == 0.0)


# --- the docs against the model description --------------------------------------------------


def test_cosimulation_md_lists_every_parameter():
    """validation/COSIMULATION.md's section on the compiled brake has a row for every
    parameter of MainGearBrake's model description with its start value, and no row for a
    name that is not one (as the valve's src/interface.rs does for MODEL.md)."""
    with open(os.path.join(REPO, "validation", "COSIMULATION.md")) as f:
        section = f.read().split("## The compiled brake and wheel", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        if line.startswith("| `"):
            cells = [c.strip() for c in line.split("|")]
            rows[cells[1].strip("`")] = cells[2]
    md = read_model_description(master.BRAKE_FMU)
    parameters = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    assert len(parameters) == 36
    assert set(rows) == set(parameters), set(rows) ^ set(parameters)
    for name, start in parameters.items():
        assert float(rows[name]) == float(start), f"COSIMULATION.md: {name} is {rows[name]}, the model says {start}"

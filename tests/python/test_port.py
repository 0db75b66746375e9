"""The valve's hydraulic brake port (load = port) from the Python side: the aircraft brake FMU
(cosim/AircraftBrake.py) alone, the rig's actuator on the far side of the port against the
rig itself, anti-skid rollouts with the aircraft brake at communication steps up to 2T with
the inputs held, the same through fmpy's simulate_ssp and through FMI 3.0, and the valve's
answers to bad port input.

About 45 s on the 2-core development machine: the rollouts (10 s at 1 ms and at 2T, 2 s at
0.25 and 0.5 ms) 19 s, the equivalence runs 15 s.
"""

import math
import os
import shutil
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "cosim"))
sys.path.insert(0, os.path.join(REPO, "validation"))
import brake_port  # noqa: E402
import master  # noqa: E402
from AircraftBrake import Housing  # noqa: E402
from metrics import step_figures  # noqa: E402
from rig import EXPERIMENTS, T_STEP  # noqa: E402

FMU3 = os.path.join(REPO, "target", "fmu", "fmi3", "BrakePressureServoValve.fmu")
WET, DRY = 2, 1
STEPS = (2.5e-4, 5e-4, 1e-3)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    assert os.path.isfile(master.VALVE_FMU), f"{master.VALVE_FMU} is missing: build it with `cargo xtask fmu`"
    d = str(tmp_path_factory.mktemp("port"))
    return {"wheel": master.build_wheel(d), "brake": brake_port.build_brake(d), "dir": d}


@pytest.fixture(scope="module")
def port():
    """brake_port.Zc, .T and .c of the valve at rest in port mode."""
    return brake_port.port_at_rest(master.VALVE_FMU)


# --- the brake alone -------------------------------------------------------------------------


def housing(**changes: float) -> Housing:
    from AircraftBrake import AircraftBrake

    brake = AircraftBrake(instance_name="defaults", resources=None, visible=False)
    for name, value in changes.items():
        setattr(brake, name, value)
    return Housing(brake)


def test_brake_alone_fills_to_the_wave_and_keeps_its_volume_balance():
    """Driven by a held wave c = 10 MPa (an ideal source behind the line's impedance), the
    brake takes up the clearance, compresses the stack, settles where the port's flow is the
    leakage (p = c - Zc C_leak p), and the volume that entered less the leakage is its stored
    volume to rounding."""
    from AircraftBrake import ros2_step

    h = housing()
    y0 = h.static_position(0.0)
    x, quad = [h.stored(0.0, y0), y0, 0.0], [0.0, 0.0, 0.0]
    w0 = x[0]
    f = h.rates(1e7)
    for _ in range(10000):  # 1 s in 0.1 ms substeps
        ros2_step(f, x, quad, 1e-4)
    p = h.pressure(x[0], x[1])
    assert abs(p - 1e7 / (1 + h.Zc * h.Cl)) < 10.0
    assert abs(x[1] - h.static_position(p)) < 1e-9
    assert h.clamp(x[1], 0.0) > 1.5e5  # past the clearance: the stack holds most of the force
    assert abs((x[0] - w0) - (quad[0] - quad[1])) < 1e-12 * (x[0] - w0)


def test_oil_law_inverts():
    o = housing().oil
    for p in (-1e5, -5e4, 0.0, 1e3, 1e6, 2e7):
        assert abs(o.pressure(o.law(p)[0]) - p) < 1e-6 * max(abs(p), 1e3)
    adiabatic = housing(polytropic_index=1.4).oil
    for p in (-5e4, 0.0, 1e6, 2e7):
        assert abs(adiabatic.pressure(adiabatic.law(p)[0]) - p) < 1e-6 * max(abs(p), 1e3)


def test_rig_configuration_is_the_rigs_actuator():
    v = read_model_description(master.VALVE_FMU)
    start = {x.name: x.start for x in v.modelVariables}
    prm = brake_port.rig_brake_parameters(start)
    h = housing(**prm)
    line = math.pi / 4 * float(start["brake_line.d"]) ** 2 * float(start["brake_line.L"])
    assert h.A == float(start["actuator.Ag"]) and h.M == float(start["actuator.Mg"])
    assert h.V0 == pytest.approx(float(start["actuator.Vgb"]) - line, rel=1e-15)
    assert h.static_position(5e6) == pytest.approx(float(start["actuator.Ag"]) * 5e6 / float(start["actuator.Kg"]))


# --- equivalence with the rig ----------------------------------------------------------------


@pytest.fixture(scope="module")
def equivalence(fmus):
    """(rig, port) responses of the paper's steps (to 1 s: settled within 0.1 s) and ramp."""
    out = {}
    for name in EXPERIMENTS:
        points, stop = EXPERIMENTS[name]
        stop = 1.0 if name.startswith("step") else stop
        for h in STEPS:
            out[name, h] = (brake_port.step_response(points, stop, h, "rig"),
                            brake_port.step_response(points, stop, h, "port", brake_fmu=fmus["brake"]))
    return out


@pytest.mark.parametrize("h", STEPS)
@pytest.mark.parametrize("name", ["step_20mA", "step_40mA"])
def test_steps_through_the_port_agree_with_the_rig(equivalence, name, h):
    """The rig's actuator as the brake FMU on the far side of the port against the rig mode:
    the same steady pressure (the same static balance: measured within 3.2e-10), overshoot
    within 0.4 point (measured: 20 mA 6.77 % rig against 6.72, 6.79, 6.94 % at 0.25, 0.5,
    1 ms; 40 mA 4.79 % against 4.72, 4.81, 4.99 %), rise time within 4 % (20 mA +1.5, +1.8,
    +2.5 %; 40 mA +1.7, +1.7, +1.5 %). The port's overshoot grows with the step: the brake
    sees the wave held over the step, a delay of up to h on top of the line's."""
    rig, port = equivalence[name, h]
    fr = step_figures(rig["time"], rig["p_brake"], T_STEP, interpolate=True)
    fp = step_figures(port["time"], port["p_brake"], T_STEP, interpolate=True)
    assert abs(fp["steady"] / fr["steady"] - 1) < 2e-8
    assert abs(fp["overshoot"] - fr["overshoot"]) < 4e-3
    assert abs(fp["rise_time"] / fr["rise_time"] - 1) < 0.04


@pytest.mark.parametrize("h", STEPS)
def test_ramp_through_the_port_agrees_with_the_rig(equivalence, h):
    """The 40 mA ramp: the same pressure at the top (3 s) and back at 0 mA (5 s) within 1e-7
    (measured 2e-8), and nowhere more than 0.3 % of the ramp's span apart (measured 0.05 to
    0.07 %)."""
    rig, port = equivalence["ramp_40mA", h]
    t = rig["time"]
    for at in (3.0, 5.0):
        k = int(np.argmin(np.abs(t - at)))
        assert abs(port["p_brake"][k] / rig["p_brake"][k] - 1) < 1e-7
    span = rig["p_brake"].max() - rig["p_brake"].min()
    assert np.abs(port["p_brake"] - rig["p_brake"]).max() < 3e-3 * span


# --- stability with the aircraft brake -------------------------------------------------------


def windows(t: np.ndarray, power: np.ndarray, width: float = 0.5) -> np.ndarray:
    """The integral of `power` over consecutive windows of `width` seconds."""
    edges = np.arange(0.0, t[-1] + 1e-9, width)
    return np.array([np.trapezoid(power[(t >= a) & (t <= a + width)], t[(t >= a) & (t <= a + width)])
                     for a in edges[:-1]])


def assert_stable_and_balanced(r: dict, p_supply: float, sampled: float = 1e-3) -> None:
    """Bounded pressures; no growth of the energy exchanged through the port (|p q| over
    half-second windows: none in the run's second half above the largest in its first, where
    the brake is applied) nor of the step-to-step roughness of p; the brake's volume balance
    (the integral of its port flow q less the leakage against its stored volume change) to
    rounding; the exchanged samples' integral of q (trapezoidal, as the valve interpolates
    them) within `sampled` of the gross volume that crossed the port."""
    t, p, q = r["time"], r["brake.p"], r["brake.q"]
    assert np.all(np.isfinite(p)) and p.min() > -1e5 and p.max() < p_supply
    e = windows(t, np.abs(p * q))
    half = len(e) // 2
    assert e[half:].max() <= e[:half].max(), e
    rough = np.abs(np.diff(p, 2))
    quarter = len(rough) // 4
    assert rough[-quarter:].max() <= 1.5 * rough[:quarter].max()
    volume = r["brake.V_stored"][-1]
    assert abs(r["brake.V_in"][-1] - r["brake.V_leak"][-1] - volume) < 1e-9 * abs(volume)
    assert abs(np.trapezoid(q, t) - r["brake.V_in"][-1]) < sampled * np.trapezoid(np.abs(q), t)


@pytest.fixture(scope="module")
def rollouts(fmus, port):
    """Wet anti-skid rollouts from 70 m/s with the aircraft brake, inputs held: 10 s (a stop)
    at 1 ms and at 2T, 2 s at 0.25 and 0.5 ms; with the FMUs' log."""
    out = {}
    for h, t_end in ((1e-3, 10.0), (2 * port["brake_port.T"], 10.0), (2.5e-4, 2.0), (5e-4, 2.0)):
        log = []
        r = master.run(h=h, t_end=t_end, v0=70.0, surface=WET, wheel_fmu=fmus["wheel"], load="port",
                       brake_fmu=fmus["brake"], log=log)
        out[h] = (r, log)
    return out


def test_rollouts_through_the_port_are_stable(rollouts):
    """Measured: pressures 0.60 to 10.03 MPa; the largest |p q| over a half second in the
    second half 100 J (1 ms) and 143 J (2T) against 231 and 240 J in the first; volume balance
    to 5e-18 m3 of 2.3e-5; the samples' integral of q 0.05 % (1 ms) and 0.07 % (2T) of the
    2.0e-4 and 3.3e-4 m3 that crossed the port (0.5 % and 1.0 % of the net volume, which is 9
    to 14 times smaller: the brake sees the wave held over the step, the samples miss what q
    does inside it); 0.02 % at 0.25 ms."""
    supply = float({v.name: v.start for v in read_model_description(master.VALVE_FMU).modelVariables}["p_supply"])
    for h, (r, log) in rollouts.items():
        assert not [m for m in log if "exceeds" in m] or h > 1.5e-3, (h, log)
        assert_stable_and_balanced(r, supply)


def test_the_wet_stop_through_the_port(rollouts):
    """The transport wheel on a wet runway from 70 m/s: the anti-skid holds the slip near its
    target and the aircraft stops within 10 s at 1 ms (measured 335 m); at 2T the loop
    degrades but stops within 8 % of that distance (measured 354 m, 5.5 % longer)."""
    r = rollouts[1e-3][0]
    late = (r["time"] > 4.0) & (r["v"] > 5.0)
    assert abs(np.median(r["slip"][late]) - 0.12) < 0.02
    assert r["v"][-1] < 0.1 and 300.0 < r["x"][-1] < 400.0
    coarse = [v for h, v in rollouts.items() if h > 1.5e-3][0][0]
    assert abs(coarse["x"][-1] - r["x"][-1]) < 0.08 * r["x"][-1]


def test_a_step_above_T_warns_once(rollouts, port):
    """At 2T the valve says once what the step and the delay are and what to do."""
    log = [v for h, v in rollouts.items() if h > 1.5e-3][0][1]
    warned = [m for m in log if "exceeds" in m]
    assert len(warned) == 1, log
    assert "brake_port.T" in warned[0] and "brake_line.L" in warned[0]


# --- through fmpy's simulate_ssp -------------------------------------------------------------


def test_ssp_through_the_port_agrees_with_the_master(fmus):
    """Valve, aircraft brake and wheel as an SSP package (BrakeRolloutPort.ssp) through
    fmpy.ssp.simulate_ssp (Jacobi, every connector 0 before the first step: the brake's first
    step sees c = 0), open loop at 20 mA, dry, from 30 m/s for 2 s at 1 ms, against the
    master: measured speed within 1e-4 m/s, distance within 0.030 m (one step's shift at the
    start), the brake pressure at 2 s the same to 3e-14; stable, and the brake's volume balance
    to rounding. The exchanged samples' integral of q misses 0.33 % of the volume that crossed
    the port (tested within 1 %): the open-loop application is one fast fill, during which
    the wave the brake holds over each step changes most, and the first step draws oil out
    of the brake against c = 0."""
    import ssp

    path = ssp.build_ssp(fmus["dir"], fmus["wheel"], port=True, brake_fmu=fmus["brake"])
    r = ssp.run_ssp(path, current=0.02, v0=30.0, surface=DRY, t_end=2.0, h=1e-3, port=True)
    m = master.run(h=1e-3, t_end=2.0, v0=30.0, surface=DRY, wheel_fmu=fmus["wheel"], load="port",
                   brake_fmu=fmus["brake"], fixed_current=0.02)
    assert abs(r["wheel.v"][-1] - m["v"][-1]) < 1e-3
    assert abs(r["wheel.x"][-1] - m["x"][-1]) < 0.1
    assert abs(r["brake.p"][-1] / m["brake.p"][-1] - 1) < 1e-6
    assert r["wheel.F_clamp"][-1] == pytest.approx(r["brake.F_clamp"][-1], rel=1e-12)
    as_master = {n: r[n] for n in ("brake.p", "brake.q", "brake.V_in", "brake.V_leak", "brake.V_stored")}
    # fmpy labels each row with its step's start; the start itself (at rest, q = 0) is not a row
    as_master = {k: np.concatenate([[0.0], v]) for k, v in as_master.items()}
    as_master["brake.p"][0] = as_master["brake.p"][1]
    as_master["time"] = np.concatenate([[0.0], r["time"] + 1e-3])
    assert_stable_and_balanced(as_master, 15e6, sampled=0.01)


# --- FMI 3.0 ---------------------------------------------------------------------------------


class Fmi3Valve:
    """The FMI 3.0 valve behind master.Slave's interface (get, set, set_values, start, free,
    and .fmu with the FMI 2.0 calls brake_port makes)."""

    def __init__(self, path: str, name: str, log: list[str] | None = None) -> None:
        md = read_model_description(path)
        self.unzipped = extract(path)
        self.slave = FMU3Slave(guid=md.guid, unzipDirectory=self.unzipped,
                               modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.ref = {v.name: v.valueReference for v in md.modelVariables}
        self.type = {v.name: v.type for v in md.modelVariables}
        self.start = {v.name: v.start for v in md.modelVariables}
        self.log = log

        def message(env: object, status: int, category: bytes, text: bytes) -> None:
            if log is not None:
                log.append(f"{name}: {text.decode(errors='replace')}")

        self.slave.instantiate(loggingOn=log is not None, logMessage=message if log is not None else None)
        self.fmu = self

    def setupExperiment(self, startTime: float) -> None:
        self.t0 = startTime

    def enterInitializationMode(self) -> None:
        self.slave.enterInitializationMode(startTime=self.t0)

    def exitInitializationMode(self) -> None:
        self.slave.exitInitializationMode()

    def doStep(self, currentCommunicationPoint: float, communicationStepSize: float) -> None:
        self.slave.doStep(currentCommunicationPoint, communicationStepSize)

    def get(self, names: list[str]) -> dict[str, float]:
        return dict(zip(names, self.slave.getFloat64([self.ref[n] for n in names]), strict=True))

    def set(self, values: dict[str, float]) -> None:
        self.slave.setFloat64([self.ref[n] for n in values], list(values.values()))

    def set_values(self, values: dict[str, float]) -> None:
        floats = {n: v for n, v in values.items() if self.type[n] == "Float64"}
        ints = {n: v for n, v in values.items() if self.type[n] != "Float64"}
        if floats:
            self.set(floats)
        if ints:
            self.slave.setInt64([self.ref[n] for n in ints], [int(v) for v in ints.values()])

    def free(self) -> None:
        self.slave.terminate()
        self.slave.freeInstance()
        shutil.rmtree(self.unzipped, ignore_errors=True)


def test_fmi3_port_is_the_fmi2_port(fmus):
    """The 40 mA step through the FMI 3.0 valve's port with the same brake, at 1 ms: the same
    pressures as through the FMI 2.0 valve's port, bit for bit."""
    points, _ = EXPERIMENTS["step_40mA"]
    two = brake_port.step_response(points, 0.5, 1e-3, "port", brake_fmu=fmus["brake"])
    valve = Fmi3Valve(FMU3, "valve")
    brake = master.Slave(fmus["brake"], "brake")
    try:
        at_rest = brake_port.initialise_port_valve(valve, 1, None, None)
        brake_port.initialise_brake(brake, at_rest, brake_port.rig_brake_parameters(valve.start))
        three = brake_port._step_loop(valve, brake, lambda t: brake_port.corner_value(points, t), 0.5, 1e-3)
    finally:
        valve.free()
        brake.free()
    assert np.array_equal(three["p_brake"], two["p_brake"])
    assert np.array_equal(three["valve.brake_port.c"], two["valve.brake_port.c"])


def test_fmi3_rollout_through_the_port(fmus, port):
    """Two seconds of the wet anti-skid rollout with the FMI 3.0 valve at 2T: stable, balanced,
    one warning, and the same as with the FMI 2.0 valve. The samples' integral of q misses
    0.15 % of the gross volume here (tested within 0.3 %): two seconds are mostly the brake's
    application, one fast fill."""
    h = 2 * port["brake_port.T"]
    log = []
    valve, brake, wheel = Fmi3Valve(FMU3, "valve", log), master.Slave(fmus["brake"], "brake"), \
        master.Slave(fmus["wheel"], "wheel")
    try:
        at_rest = brake_port.initialise_port_valve(valve, 1, None, None)
        brake_port.initialise_brake(brake, at_rest, None)
        master.initialise_wheel(wheel, 70.0, WET, brake_port.wheel_parameters_for(brake.start, None))
        r = brake_port.PortRollout(valve, brake, wheel, {}).run(master.AntiSkid(), h, 2.0, True, None, 1, 0.0)
    finally:
        for s in (valve, brake, wheel):
            s.free()
    assert_stable_and_balanced(r, 15e6, sampled=3e-3)
    assert len([m for m in log if "exceeds" in m]) == 1, log
    two = master.run(h=h, t_end=2.0, v0=70.0, surface=WET, wheel_fmu=fmus["wheel"], load="port",
                     brake_fmu=fmus["brake"])
    assert np.array_equal(r["brake.p"], two["brake.p"])


# --- bad input from the brake side -----------------------------------------------------------


@pytest.fixture
def at_rest(fmus):
    """Two valves in port mode at rest, stepped alike, and a log of what they say."""
    log = []
    valves = [master.Slave(master.VALVE_FMU, f"valve{k}", log) for k in (0, 1)]
    for v in valves:
        brake_port.initialise_port_valve(v, 1, None, None)
    yield valves, log
    for v in valves:
        v.free()


def steps_alike(valves: list, t0: float, n: int, p: float) -> list[dict[str, float]]:
    out = []
    for valve in valves:
        for k in range(n):
            valve.set({"current": 0.02, "brake_port.p": p, "brake_port.q": 0.0})
            valve.fmu.doStep(currentCommunicationPoint=t0 + k * 1e-3, communicationStepSize=1e-3)
        out.append(valve.get(["brake_port.c", "p_port_B", "Q_brake"]))
    return out


@pytest.mark.parametrize("value", [math.nan, math.inf, 5e8, -2e5])
def test_port_pressure_no_oil_can_have_is_refused(at_rest, value):
    """A non-finite brake_port.p, one of hundreds of MPa or one below the vapour pressure:
    fmi2Error with a message naming the variable, nothing set, the valve goes on as if the
    call had not been made."""
    (bad, good), log = at_rest
    p = good.get(["brake_port.c"])["brake_port.c"]
    steps_alike([bad, good], 0.0, 5, p)
    with pytest.raises(FMICallException):
        bad.set({"brake_port.p": value})
    assert any("brake_port.p" in m for m in log), log
    after = steps_alike([bad, good], 5e-3, 5, p)
    assert after[0] == after[1]


def test_port_flow_not_finite_is_refused(at_rest):
    (bad, good), log = at_rest
    with pytest.raises(FMICallException):
        bad.set({"brake_port.q": math.nan})
    p = good.get(["brake_port.c"])["brake_port.c"]
    after = steps_alike([bad, good], 0.0, 5, p)
    assert after[0] == after[1]


def test_load_changed_after_initialization_is_refused(at_rest):
    (bad, good), log = at_rest
    with pytest.raises(FMICallException):
        bad.fmu.setInteger([bad.ref["load"]], [1])
    assert any("load" in m for m in log), log
    p = good.get(["brake_port.c"])["brake_port.c"]
    after = steps_alike([bad, good], 0.0, 5, p)
    assert after[0] == after[1]


# --- campaigns -------------------------------------------------------------------------------

SPEC = """
valves = ["TSBPSV"]
runways = ["dry"]
speeds = [15.0]
samples = 1
seed = 11
brake = "python"
"""


def test_campaign_coupling_key(tmp_path, fmus):
    """coupling = "port" runs the campaign's rollouts through the port (a transport wheel of
    16 t by default); "rig", or no key, is the campaign as before, with its fingerprint; any
    other value is refused with its reason."""
    from campaign_run import run_one
    from campaign_spec import SpecError, load_spec

    def spec(text: str):
        path = tmp_path / "spec.toml"
        path.write_text(text)
        return load_spec(str(path), master.VALVE_FMU)

    rig, port = spec(SPEC), spec(SPEC + 'coupling = "port"\n')
    assert spec(SPEC + 'coupling = "rig"\n').fingerprint() == rig.fingerprint() != port.fingerprint()
    assert rig.masses == [1500.0] and port.masses == [16000.0]
    with pytest.raises(SpecError, match="unknown coupling 'pipe'"):
        spec(SPEC + 'coupling = "pipe"\n')
    with pytest.raises(SpecError, match="unknown valve parameter 'load'"):
        spec(SPEC + '[parameters]\nload = 2\n')
    run = port.runs()[0]
    row = run_one(run, master.VALVE_FMU, fmus["wheel"], port.valve_items, port.h, port.v_stop, coupling="port",
                  brake_fmu=fmus["brake"])
    assert row["status"] == "ok", row["status"]
    assert 5.0 < row["stop_distance"] < 30.0 and 8e6 < row["p_brake_max"] < 1.1e7
    assert row["time_brake"] > 0.0


def test_the_readme_brake_runs():
    """The example brake of the README's "Coupling your brake through the hydraulic port"
    runs as printed and settles at the valve's 40 mA pressure (measured 10.03 MPa)."""
    import re
    import subprocess

    with open(os.path.join(REPO, "README.md")) as f:
        text = f.read().split("## Coupling your brake through the hydraulic port", 1)[1]
    code = text.split("```python\n", 1)[1].split("```", 1)[0]
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    p = float(re.search(r"brake pressure ([0-9.]+) MPa", out.stdout).group(1))
    assert 9.9 < p < 10.1, out.stdout

"""Coupling through the valve's hydraulic brake port (load = port): the valve FMU with its
brake line ending at the port, the aircraft brake FMU (cosim/AircraftBrake.py) on the other
side, and the wheel driven by the brake.

The port is a transmission line (TLM): the valve delivers the wave brake_port.c and takes
the brake's p and q; the brake closes the port with p = c - Zc*q. Per communication step
all three take their inputs at t and step to t + h with them held (Jacobi): the valve keeps
the history of p and q and evaluates it at t - T itself, so nothing here interpolates.

The brake is either the aircraft brake of AircraftBrake.py or, for the equivalence with the
rig (load = rig), the rig's actuator of the valve FMU: one piston of actuator.Ag, mass Mg,
spring Kg, damping Bg + B_seal, leakage Cb, stops at 0 and y_max, and the chamber
actuator.Vgb less the brake line's own volume (rig_brake_parameters).

With brake "fmu" the compiled brake and wheel MainGearBrake.fmu (brake/, coupling = port)
takes the place of both AircraftBrake.fmu and Wheel.fmu (CompiledBrake, the names mapped in
master.AIRCRAFT_TO_BRAKE and master.WHEEL_TO_BRAKE): one FMU, its brake and wheel in one
model and one integrator, coupled to the valve by the same Jacobi exchange; as the rig's
actuator with compiled_rig_parameters.
"""
import math
import os
import subprocess
import sys
import time
from collections.abc import Callable

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import master  # noqa: E402
from antiskid_law import AntiSkidLaw  # noqa: E402

LOADS = {"rig": 1, "port": 2}  # the valve FMU's enumeration `load`
VALVE_PORT_OUTPUTS = ["p_brake", "Q_brake", "brake_port.c"]
BRAKE_OUTPUTS = ["p", "q", "y_piston", "v_piston", "F_clamp", "V_in", "V_leak", "V_stored", "E_in"]
OIL = ("beta", "air_fraction", "polytropic_index", "p_atm", "p_vapour")

# The wheel of a transport aircraft for the aircraft brake (validation/COSIMULATION.md, "The
# aircraft brake"): an A320-class main-gear wheel, one of four braked wheels at 64 t.
TRANSPORT_WHEEL = {"m": 16000.0, "R": 0.56, "J": 30.0, "CdA": 4.0, "n_faces": 8, "mu_brake": 0.35,
                   "r_mean": 0.17, "h_max": 4e-5}


def build_brake(out_dir: str) -> str:
    """Build AircraftBrake.fmu with pythonfmu."""
    exe = os.path.join(os.path.dirname(sys.executable), "pythonfmu")
    subprocess.run([exe, "build", "-f", os.path.join(master.ROOT, "cosim", "AircraftBrake.py"), "-d", out_dir],
                   check=True, capture_output=True)
    return os.path.join(out_dir, "AircraftBrake.fmu")


def rig_brake_parameters(valve_start: dict[str, str]) -> dict[str, float]:
    """The brake FMU's parameters that make it the valve's rig actuator (the valve FMU's start
    values): one piston, no seal breakout, no return-spring preload, no stack, the oil of the
    valve, the chamber Vgb less the brake line's volume."""
    s = {name: float(value) for name, value in valve_start.items() if value is not None and _number(value)}
    line = math.pi / 4.0 * s["brake_line.d"] ** 2 * s["brake_line.L"]
    return {"n_pistons": 1, "A_piston": s["actuator.Ag"], "m_piston": s["actuator.Mg"],
            "b_piston": s["actuator.Bg"] + s["actuator.B_seal"], "F_seal": 0.0, "F_return0": 0.0,
            "k_return": s["actuator.Kg"], "clearance": s["actuator.y_max"], "k_stack": 0.0, "d_stack": 0.0,
            "y_max": s["actuator.y_max"], "V0": s["actuator.Vgb"] - line, "C_leak": s["actuator.Cb"],
            **{name: s[f"oil.{name}"] for name in OIL}}


def _number(value: str) -> bool:
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True


def wheel_parameters_for(brake_start: dict[str, str], brake_parameters: dict[str, float] | None) -> dict[str, float]:
    """The transport wheel, its stack law the brake's (clearance, k_stack, d_stack, the total
    piston area) so that its F_clamp is the brake's, and no return springs of its own (the
    brake holds them): the wheel's F_reaction is then its clamp force, and unused."""
    b = {name: float(brake_start[name]) for name in ("n_pistons", "A_piston", "clearance", "k_stack", "d_stack")}
    b.update({k: float(v) for k, v in (brake_parameters or {}).items() if k in b})
    return {**TRANSPORT_WHEEL, "A_piston": b["n_pistons"] * b["A_piston"], "clearance": b["clearance"],
            "k_stack": b["k_stack"], "d_stack": b["d_stack"], "F_return0": 0.0, "k_return": 0.0}


def initialise_port_valve(valve: master.Slave, valve_type: int, p_supply: float | None,
                          parameters: dict[str, float] | None) -> dict[str, float]:
    """The valve in port mode at rest, then its port: Zc, T and the wave c it starts with."""
    valve.fmu.setupExperiment(startTime=0.0)
    valve.fmu.enterInitializationMode()
    valve.set_values({"valve": valve_type, "load": LOADS["port"]})
    supply = float(valve.start["p_supply"]) if p_supply is None else p_supply
    valve.set({"p_supply": supply, "current": 0.0})
    valve.set_values(parameters or {})
    valve.fmu.exitInitializationMode()
    return valve.get(["brake_port.Zc", "brake_port.T", "brake_port.c"])


def port_at_rest(valve_fmu: str, valve_type: int = 1, parameters: dict[str, float] | None = None) -> dict[str, float]:
    """brake_port.Zc, brake_port.T and brake_port.c of the valve in port mode after its
    initialization (one instance, freed again): what a master that cannot read them between
    the valve's initialization and the brake's (fmpy's simulate_ssp) gives the brake."""
    valve = master.Slave(valve_fmu, "valve")
    try:
        return initialise_port_valve(valve, valve_type, None, parameters)
    finally:
        valve.free()


def initialise_brake(brake: master.Slave, port: dict[str, float], parameters: dict[str, float] | None) -> None:
    """The brake at rest at the valve's initial wave, with the line's Zc: AircraftBrake.fmu at
    p0 = c (q = 0), the compiled brake (CompiledBrake) at rest under its input c held (q the
    leakage: p = c/(1 + Zc*C_leak))."""
    brake.fmu.setupExperiment(startTime=0.0)
    brake.fmu.enterInitializationMode()
    brake.set_values({"Zc": port["brake_port.Zc"], "p0": port["brake_port.c"], **(parameters or {})})
    brake.set({"c": port["brake_port.c"]})
    brake.fmu.exitInitializationMode()


class CompiledBrake(master.Slave):
    """MainGearBrake.fmu in port coupling as the aircraft brake and the wheel in one, behind
    AircraftBrake.py's names (master.AIRCRAFT_TO_BRAKE) and Wheel.py's (master.WHEEL_TO_BRAKE,
    those that are not the brake's): a drop-in for both FMUs of the pair. The brake's
    parameters are the compiled FMU's start values (the transport brake, the same as
    AircraftBrake.py's: tests/python/test_brake.py); with `wheel_fmu`, the wheel's are its
    start values (Wheel.py's) with TRANSPORT_WHEEL on top, as the pair's wheel gets them."""

    def __init__(self, path: str, wheel_fmu: str | None, name: str, log: list[str] | None = None) -> None:
        super().__init__(path, name, log)
        wheel_only = {w: b for w, b in master.WHEEL_TO_BRAKE.items() if w not in master.AIRCRAFT_TO_BRAKE}
        for alias, name_here in {**wheel_only, **master.AIRCRAFT_TO_BRAKE}.items():
            self.ref[alias], self.type[alias] = self.ref[name_here], self.type[name_here]
            self.start[alias] = self.start[name_here]
        wheel = {}
        if wheel_fmu is not None:
            wheel_start = {v.name: v.start for v in master.read_model_description(wheel_fmu).modelVariables}
            wheel = {w: float(wheel_start[w]) for w in wheel_only}
        self.set_values({"coupling": 2, **wheel, **(TRANSPORT_WHEEL if wheel_fmu is not None else {})})

    def set_values(self, values: dict[str, float]) -> None:
        super().set_values({n: v for n, v in values.items() if n not in master.WHEEL_NUMERICS})


def compiled_rig_parameters(valve_start: dict[str, str]) -> dict[str, float]:
    """rig_brake_parameters for the compiled brake, whose bounds want a stack (stack.k at
    least 1e3 N/m) behind a clearance of at most 20 mm (pistons.clearance): the weakest stack
    at the largest clearance, which the rig's piston does not come near (6.2 mm at 10 MPa
    against actuator.Kg; its stop at actuator.y_max = 30 mm), so that it never touches; the
    wheel does not turn (v0 = 0)."""
    prm = rig_brake_parameters(valve_start)
    return {**prm, "clearance": 0.02, "k_stack": 1e3, "v0": 0.0}


def exchange(valve: master.Slave, brake: master.Slave, valve_out: dict[str, float],
             brake_out: dict[str, float], h: float, t: float, current: float) -> None:
    """One Jacobi step of the port: both sides take the other's values at t, held."""
    brake.set({"c": valve_out["brake_port.c"]})
    brake.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    valve.set({"current": current, "brake_port.p": brake_out["p"], "brake_port.q": brake_out["q"]})
    valve.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)


def port_rows(valve_out: dict[str, float], brake_out: dict[str, float]) -> list[float]:
    return [valve_out[n] for n in VALVE_PORT_OUTPUTS] + [brake_out[n] for n in BRAKE_OUTPUTS]


PORT_NAMES = ["valve." + n for n in VALVE_PORT_OUTPUTS] + ["brake." + n for n in BRAKE_OUTPUTS]


class PortRollout:
    """The coupled steps of one rollout through the port: the controller on the wheel's state
    at t, the wheel on the brake's pistons at t, brake and valve on each other's port values
    at t. wheel None: the brake carries the wheel (CompiledBrake), one FMU whose step takes
    both, its time the brake's."""

    def __init__(self, valve: master.Slave, brake: master.Slave, wheel: master.Slave | None,
                 timing: dict[str, float]) -> None:
        self.valve, self.brake, self.wheel, self.timing = valve, brake, wheel, timing
        for part in ("valve", "wheel", "brake"):
            self.timing.setdefault(part, 0.0)

    def run(self, controller: AntiSkidLaw, h: float, t_end: float, antiskid: bool, fixed_current: float | None,
            record_every: int, v_stop: float) -> dict[str, np.ndarray]:
        valve, brake, wheel, timing = self.valve, self.brake, self.wheel, self.timing
        n = int(round(t_end / h))
        rows = []
        valve_out, brake_out, wheel_out = valve.get(VALVE_PORT_OUTPUTS), brake.get(BRAKE_OUTPUTS), \
            (wheel or brake).get(master.WHEEL_OUTPUTS)
        for k in range(n + 1):
            t = k * h
            i_cmd = (controller(t, h, wheel_out["slip"], wheel_out["a_wheel"], wheel_out["v"]) if antiskid
                     else controller.pedal(t))
            if fixed_current is not None:
                i_cmd = fixed_current
            if k % record_every == 0:
                rows.append([t, i_cmd, brake_out["p"], brake_out["y_piston"], brake_out["v_piston"],
                             valve_out["Q_brake"]] + [wheel_out[c] for c in master.WHEEL_OUTPUTS]
                            + port_rows(valve_out, brake_out))
            if k == n or wheel_out["v"] <= v_stop:
                break
            t0 = time.perf_counter()
            if wheel is not None:
                wheel.set({"p_brake": brake_out["p"], "y_piston": brake_out["y_piston"],
                           "v_piston": brake_out["v_piston"]})
                wheel.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                wheel_out = wheel.get(master.WHEEL_OUTPUTS)
            t1 = time.perf_counter()
            brake.set({"c": valve_out["brake_port.c"]})
            brake.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            if wheel is None:
                wheel_out = brake.get(master.WHEEL_OUTPUTS)
            t2 = time.perf_counter()
            valve.set({"current": i_cmd, "brake_port.p": brake_out["p"], "brake_port.q": brake_out["q"]})
            valve.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            valve_out, brake_out = valve.get(VALVE_PORT_OUTPUTS), brake.get(BRAKE_OUTPUTS)
            t3 = time.perf_counter()
            timing["wheel"] += t1 - t0
            timing["brake"] += t2 - t1
            timing["valve"] += t3 - t2
        names = ["time", "current", "p_brake", "y_piston", "v_piston", "Q_brake"] + master.WHEEL_OUTPUTS + PORT_NAMES
        table = np.array(rows)
        return {name: table[:, j] for j, name in enumerate(names)}


def corner_value(points: list[tuple[float, float]], t: float) -> float:
    """The value at t of a signal given by (t, value) corners, a repeated time being a step
    (the value after it from that time on), linear between corners, the last value after them."""
    for (ta, va), (tb, vb) in zip(points, points[1:], strict=False):
        if ta <= t < tb:
            return va + (vb - va) * (t - ta) / (tb - ta)
    return points[-1][1] if t >= points[-1][0] else points[0][1]


def step_response(points: list[tuple[float, float]], t_end: float, h: float, load: str,
                  valve_fmu: str | None = None, brake_fmu: str | None = None, valve_type: int = 1,
                  log: list[str] | None = None, brake_type: str = "python") -> dict[str, np.ndarray]:
    """The valve on its own test rig (load = "rig": the paper's actuator inside the FMU) or
    through the port with the brake FMU configured as that actuator (load = "port";
    brake_type "python" AircraftBrake.fmu at brake_fmu, "fmu" the compiled brake at brake_fmu
    or master.BRAKE_FMU, compiled_rig_parameters), the current following the corners `points`
    at every communication point: time, current, p_brake and y_piston (the actuator's: the
    brake FMU's own in port mode), and in port mode the port's exchange."""
    valve = master.Slave(valve_fmu or master.VALVE_FMU, "valve", log)
    brake = None
    try:
        if load == "port":
            compiled = brake_type == "fmu"
            brake = (CompiledBrake(brake_fmu or master.BRAKE_FMU, None, "brake", log) if compiled
                     else master.Slave(brake_fmu, "brake", log))
            port = initialise_port_valve(valve, valve_type, None, None)
            initialise_brake(brake, port, (compiled_rig_parameters if compiled else rig_brake_parameters)(valve.start))
        else:
            valve.fmu.setupExperiment(startTime=0.0)
            valve.fmu.enterInitializationMode()
            valve.set_values({"valve": valve_type})
            valve.fmu.exitInitializationMode()
        return _step_loop(valve, brake, lambda t: corner_value(points, t), t_end, h)
    finally:
        for slave in (valve, brake):
            if slave is not None:
                slave.free()


def _step_loop(valve: master.Slave, brake: master.Slave | None, current: Callable[[float], float], t_end: float,
               h: float) -> dict[str, np.ndarray]:
    n = int(round(t_end / h))
    rows = []
    valve_out = valve.get(VALVE_PORT_OUTPUTS if brake else ["p_brake", "y_piston", "Q_brake"])
    brake_out = brake.get(BRAKE_OUTPUTS) if brake else {}
    for k in range(n + 1):
        t = k * h
        if brake:
            rows.append([t, current(t), brake_out["p"], brake_out["y_piston"]] + port_rows(valve_out, brake_out))
        else:
            rows.append([t, current(t), valve_out["p_brake"], valve_out["y_piston"]])
        if k == n:
            break
        if brake:
            exchange(valve, brake, valve_out, brake_out, h, t, current(t))
            valve_out, brake_out = valve.get(VALVE_PORT_OUTPUTS), brake.get(BRAKE_OUTPUTS)
        else:
            valve.set({"current": current(t)})
            valve.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            valve_out = valve.get(["p_brake", "y_piston", "Q_brake"])
    names = ["time", "current", "p_brake", "y_piston"] + (PORT_NAMES if brake else [])
    table = np.array(rows)
    return {name: table[:, j] for j, name in enumerate(names)}


def run(h: float, t_end: float, v0: float, surface: int, valve: int, antiskid: bool, wheel_fmu: str,
        brake_fmu: str | None, p_supply: float | None, record_every: int, fixed_current: float | None,
        valve_fmu: str | None, valve_parameters: dict[str, float] | None,
        wheel_parameters: dict[str, float] | None, brake_parameters: dict[str, float] | None,
        antiskid_gains: dict[str, float] | None, v_stop: float, timing: dict[str, float],
        log: list[str] | None, brake_type: str = "python") -> dict[str, np.ndarray]:
    """master.run with load = "port": the rollout with the valve in port mode, the aircraft
    brake (brake_fmu, built here if None; brake_parameters by name) and the transport wheel
    (wheel_parameters on top); brake_type "fmu" the compiled brake and wheel in one
    (CompiledBrake, brake_fmu or master.BRAKE_FMU; the same parameter names). The result has
    master.run's columns (p_brake, y_piston, v_piston the brake's) and the port's, "valve.*"
    and "brake.*"."""
    build_dir = None
    if brake_fmu is None and brake_type == "python":
        build_dir = master.tempfile.mkdtemp()
        brake_fmu = build_brake(build_dir)
    slaves = [master.Slave(valve_fmu or master.VALVE_FMU, "valve", log)]
    if brake_type == "fmu":
        slaves.append(CompiledBrake(brake_fmu or master.BRAKE_FMU, wheel_fmu, "brake", log))
    else:
        slaves += [master.Slave(brake_fmu, "brake", log), master.Slave(wheel_fmu, "wheel", log)]
    valve_slave, brake, wheel = (slaves + [None])[:3]
    try:
        port = initialise_port_valve(valve_slave, valve, p_supply, valve_parameters)
        if wheel is None:  # one initialization for brake and wheel
            initialise_brake(brake, port, {"v0": v0, "surface": surface, **(wheel_parameters or {}),
                                           **(brake_parameters or {})})
        else:
            initialise_brake(brake, port, brake_parameters)
            master.initialise_wheel(wheel, v0, surface, {**wheel_parameters_for(brake.start, brake_parameters),
                                                         **(wheel_parameters or {})})
        controller = AntiSkidLaw(**(antiskid_gains or {}))
        return PortRollout(valve_slave, brake, wheel, timing).run(controller, h, t_end, antiskid, fixed_current,
                                                                  record_every, v_stop)
    except Exception as e:
        if log:
            e.add_note(" | ".join(log))
        raise
    finally:
        for slave in slaves:
            slave.free()
        if build_dir:
            master.shutil.rmtree(build_dir, ignore_errors=True)

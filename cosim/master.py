"""Co-simulation of the brake pressure servo valve FMU with the wheel FMU and an anti-skid
controller, through fmpy's FMU2Slave at a fixed communication step.

Coupling per step (Gauss-Seidel, wheel first): the valve's y_piston, v_piston, p_brake at t
go into the wheel; the wheel steps to t + h and gives the stack's reaction force on the
piston (and its rate), which the valve takes as F_load (with its derivative, order 1) for
its step to t + h. The controller reads wheel speed and aircraft speed at t and sets the
valve current for the step.

With --load port the valve's brake line ends at its hydraulic port, coupled to the aircraft
brake FMU (cosim/AircraftBrake.py) that drives a transport aircraft's wheel
(cosim/brake_port.py). With --brake fmu the compiled brake and wheel MainGearBrake.fmu
(brake/, `cargo xtask fmu`) takes the place of the pythonfmu models, in either load.

    python cosim/master.py [--surface 2] [--valve 1] [--v0 70] [--t-end 10] [--h 1e-3] [--load port] [--brake fmu]
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from ctypes import byref

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from antiskid_law import AntiSkidLaw  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VALVE_FMU = os.environ.get("BPSV_FMU", os.path.join(ROOT, "target", "fmu", "BrakePressureServoValve.fmu"))
# The compiled brake and wheel (brake/, `cargo xtask fmu`), in place of Wheel.fmu with brake="fmu"
BRAKE_FMU = os.environ.get("MAIN_GEAR_BRAKE_FMU", os.path.join(ROOT, "target", "fmu", "MainGearBrake.fmu"))

# Wheel.py's parameter names -> MainGearBrake.fmu's (coupling = rig): the one place they are
# mapped. The inputs p_brake, y_piston, v_piston and every output have the same names in both.
WHEEL_TO_BRAKE = {
    "A_piston": "pistons.A", "clearance": "pistons.clearance", "F_return0": "pistons.F_return0",
    "k_return": "pistons.k_return", "k_stack": "stack.k", "d_stack": "stack.d", "n_faces": "stack.n_faces",
    "mu_brake": "stack.mu", "r_mean": "stack.r_mean", "J": "wheel.J", "R": "wheel.R", "omega_eps": "wheel.omega_eps",
    "v_min": "tyre.v_min", "m": "aircraft.m", "g": "aircraft.g", "rho": "aircraft.rho", "CdA": "aircraft.CdA",
    "v0": "aircraft.v0", "surface": "runway",
}
# AircraftBrake.py's names (the pythonfmu brake of cosim/brake_port.py) -> MainGearBrake.fmu's
# (coupling = port): the one place they are mapped. F_clamp, V_in, V_leak, V_stored and E_in
# have the same names in both; the wheel's names are WHEEL_TO_BRAKE's, those that are not
# also the brake's (the stack law, the springs: the brake's through the port).
AIRCRAFT_TO_BRAKE = {
    "c": "brake_port.c", "p": "brake_port.p", "q": "brake_port.q", "y_piston": "stroke", "v_piston": "stroke_rate",
    "Zc": "brake_port.Zc", "n_pistons": "pistons.n", "A_piston": "pistons.A", "m_piston": "pistons.m",
    "b_piston": "pistons.b", "F_seal": "pistons.F_seal", "v_seal": "pistons.v_seal", "F_return0": "pistons.F_return0",
    "k_return": "pistons.k_return", "clearance": "pistons.clearance", "y_max": "pistons.y_max", "k_stack": "stack.k",
    "d_stack": "stack.d", "V0": "housing.V0", "C_leak": "housing.C_leak", "beta": "oil.beta",
    "air_fraction": "oil.air_fraction", "polytropic_index": "oil.polytropic_index", "p_atm": "oil.p_atm",
    "p_vapour": "oil.p_vapour",
}
# Wheel.py's and AircraftBrake.py's substeps (the compiled FMU's integrator controls its own
# error) and AircraftBrake.py's p0 (the compiled brake starts at rest under the wave
# brake_port.c it is given at initialization): names with no counterpart
WHEEL_NUMERICS = ("h_max", "p0")


def build_wheel(out_dir: str) -> str:
    """Build Wheel.fmu with pythonfmu, the way its users would."""
    exe = os.path.join(os.path.dirname(sys.executable), "pythonfmu")
    subprocess.run([exe, "build", "-f", os.path.join(ROOT, "cosim", "Wheel.py"), "-d", out_dir],
                   check=True, capture_output=True)
    return os.path.join(out_dir, "Wheel.fmu")


def build_antiskid(out_dir: str) -> str:
    """Build AntiSkid.fmu (the controller law of antiskid_law.py) with pythonfmu."""
    exe = os.path.join(os.path.dirname(sys.executable), "pythonfmu")
    here = os.path.join(ROOT, "cosim")
    subprocess.run([exe, "build", "-f", os.path.join(here, "AntiSkid.py"), os.path.join(here, "antiskid_law.py"),
                    "-d", out_dir], check=True, capture_output=True)
    return os.path.join(out_dir, "AntiSkid.fmu")


# the controller of the Python master: the same law as the AntiSkid FMU
AntiSkid = AntiSkidLaw


STATUS = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}
VALVE_OUTPUTS = ["p_brake", "y_piston", "v_piston", "Q_brake"]
WHEEL_OUTPUTS = ["v", "omega", "x", "slip", "wheel_speed", "a_wheel", "F_reaction", "F_reaction_dot",
                 "F_clamp", "T_brake", "F_tyre", "E_brake", "E_tyre", "E_drag", "E_kin"]


def _collecting_callbacks(log: list[str] | None) -> fmi2CallbackFunctions:
    """fmpy's default callbacks with a logger that appends to `log`, or (None) prints like
    fmpy's own (fmpy's logger proxy formats the message). The proxy is one per process and
    forwards to the callbacks it was added to last, so every instance gets fresh ones: an
    instance on fmpy's default callbacks after one with a log would log into the freed
    logger of that one."""
    def logger(env: object, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        line = f"{instance.decode(errors='replace')}: {message.decode(errors='replace')}"
        if log is None:
            print(f"[{STATUS.get(status, status)}] {line}")
        else:
            log.append(line)

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    return callbacks


class Slave:
    """An instantiated co-simulation FMU with its value references, types and start values by
    name, and the directory it was extracted to; with a list `log`, its log messages are
    appended to it ("instance: message") instead of printed. `path` is the .fmu file, or
    the directory of an FMU already extracted (kept when the instance is freed: a campaign's
    worker extracts each FMU once, cosim/campaign_worker.py)."""

    def __init__(self, path: str, name: str, log: list[str] | None = None) -> None:
        md = read_model_description(path)
        self.owns_directory = not os.path.isdir(path)
        self.unzipped = extract(path) if self.owns_directory else path
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzipped,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.ref = {v.name: v.valueReference for v in md.modelVariables}
        self.type = {v.name: v.type for v in md.modelVariables}
        self.start = {v.name: v.start for v in md.modelVariables}
        self.fmu.instantiate(callbacks=_collecting_callbacks(log))

    def get(self, names: list[str]) -> dict[str, float]:
        return dict(zip(names, self.fmu.getReal([self.ref[n] for n in names]), strict=True))

    def set(self, values: dict[str, float]) -> None:
        self.fmu.setReal([self.ref[n] for n in values], list(values.values()))

    def set_values(self, values: dict[str, float]) -> None:
        """Set named parameters or inputs of any Real or Integer-like type (from the model
        description), e.g. {"solver.max_steps": 100, "spool.W": 2.55e-3}."""
        reals = {n: v for n, v in values.items() if self.type[n] == "Real"}
        ints = {n: v for n, v in values.items() if self.type[n] != "Real"}
        if reals:
            self.fmu.setReal([self.ref[n] for n in reals], [float(v) for v in reals.values()])
        if ints:
            self.fmu.setInteger([self.ref[n] for n in ints], [int(v) for v in ints.values()])

    def free(self) -> None:
        """Terminate (if it can still be: not after an error) and free the instance, remove the
        files it extracted."""
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        self.fmu.freeInstance()
        if self.owns_directory:
            shutil.rmtree(self.unzipped, ignore_errors=True)


class CompiledWheel(Slave):
    """MainGearBrake.fmu in rig coupling behind Wheel.fmu's names (WHEEL_TO_BRAKE), with
    Wheel.py's parameter values: the start values of the model description of `wheel_fmu`,
    one piston (the valve's)."""

    def __init__(self, path: str, wheel_fmu: str, name: str, log: list[str] | None = None) -> None:
        super().__init__(path, name, log)
        wheel_start = {v.name: v.start for v in read_model_description(wheel_fmu).modelVariables}
        for wheel_name, name_here in WHEEL_TO_BRAKE.items():
            self.ref[wheel_name], self.type[wheel_name] = self.ref[name_here], self.type[name_here]
        self.start = {**self.start, **wheel_start}
        self.set_values({"coupling": 1, "pistons.n": 1, **{w: float(wheel_start[w]) for w in WHEEL_TO_BRAKE}})

    def set_values(self, values: dict[str, float]) -> None:
        super().set_values({n: v for n, v in values.items() if n not in WHEEL_NUMERICS})


def initialise_valve(valve_fmu: Slave, wheel: Slave, valve: int, p_supply: float | None,
                     parameters: dict[str, float] | None) -> None:
    """The valve into its initial state: no internal load spring (the wheel's springs and
    stack are the load), the wheel's return-spring preload as its load, its start supply
    unless `p_supply` is given, then `parameters` by name."""
    valve_fmu.fmu.setupExperiment(startTime=0.0)
    valve_fmu.fmu.enterInitializationMode()
    valve_fmu.fmu.setInteger([valve_fmu.ref["valve"]], [valve])
    supply = float(valve_fmu.start["p_supply"]) if p_supply is None else p_supply
    preload = float(wheel.start["F_return0"])
    valve_fmu.set({"actuator.Kg": 0.0, "p_supply": supply, "current": 0.0, "F_load": preload})
    valve_fmu.set_values(parameters or {})
    valve_fmu.fmu.exitInitializationMode()


def initialise_wheel(wheel: Slave, v0: float, surface: int, parameters: dict[str, float] | None) -> None:
    """The wheel at the aircraft speed v0 on the runway `surface`, then `parameters` by name."""
    wheel.fmu.setupExperiment(startTime=0.0)
    wheel.fmu.enterInitializationMode()
    wheel.set({"v0": v0})
    wheel.fmu.setInteger([wheel.ref["surface"]], [surface])
    wheel.set_values(parameters or {})
    wheel.fmu.exitInitializationMode()


def run(h: float = 1e-3, t_end: float = 5.0, v0: float = 70.0, surface: int = 1, valve: int = 1,
        antiskid: bool = True, wheel_fmu: str | None = None, p_supply: float | None = None, record_every: int = 1,
        fixed_current: float | None = None, valve_fmu: str | None = None,
        valve_parameters: dict[str, float] | None = None, wheel_parameters: dict[str, float] | None = None,
        antiskid_gains: dict[str, float] | None = None, v_stop: float = 0.0, timing: dict[str, float] | None = None,
        log: list[str] | None = None, load: str = "rig", brake_fmu: str | None = None,
        brake_parameters: dict[str, float] | None = None, brake: str = "python") -> dict[str, np.ndarray]:
    """Run the rollout; returns a dict of arrays (time, the wheel's and valve's outputs,
    the current). fixed_current replaces pilot and anti-skid by a constant current;
    p_supply None keeps the valve's start supply. valve_parameters and wheel_parameters set
    parameters of the two FMUs by name, antiskid_gains those of AntiSkidLaw; the run ends at
    t_end or once the aircraft speed is at or below v_stop. timing, a dict, gets the seconds
    spent in the valve's and the wheel's doStep added to "valve" and "wheel". log, a list,
    collects the FMUs' log messages. load "rig" is the valve's own actuator with the wheel's
    stack force as F_load; "port" couples the valve's brake port to the aircraft brake FMU
    (brake_fmu, built if None; brake_parameters by name) driving a transport wheel
    (cosim/brake_port.py). brake "python" is the wheel of Wheel.fmu (and through the port
    the aircraft brake AircraftBrake.fmu), "fmu" the compiled MainGearBrake.fmu (brake_fmu,
    or BRAKE_FMU if None): in rig coupling on Wheel.py's parameters (CompiledWheel), through
    the port as brake and wheel in one (brake_port.CompiledBrake; brake_parameters by
    AircraftBrake.py's names, wheel_parameters by Wheel.py's)."""
    if load not in ("rig", "port"):
        raise ValueError(f"load = {load!r}: \"rig\" or \"port\"")
    if brake not in ("python", "fmu"):
        raise ValueError(f"brake = {brake!r}: \"python\" or \"fmu\"")
    build_dir = None
    if wheel_fmu is None:
        build_dir = tempfile.mkdtemp()
        wheel_fmu = build_wheel(build_dir)
    if load == "port":
        import brake_port

        try:
            return brake_port.run(h, t_end, v0, surface, valve, antiskid, wheel_fmu, brake_fmu, p_supply,
                                  record_every, fixed_current, valve_fmu, valve_parameters, wheel_parameters,
                                  brake_parameters, antiskid_gains, v_stop, timing if timing is not None else {}, log,
                                  brake)
        finally:
            if build_dir:
                shutil.rmtree(build_dir, ignore_errors=True)
    valve_slave = Slave(valve_fmu or VALVE_FMU, "valve", log)
    if brake == "python":
        wheel = Slave(wheel_fmu, "wheel", log)
    else:
        wheel = CompiledWheel(brake_fmu or BRAKE_FMU, wheel_fmu, "wheel", log)
    try:
        initialise_valve(valve_slave, wheel, valve, p_supply, valve_parameters)
        initialise_wheel(wheel, v0, surface, wheel_parameters)
        controller = AntiSkid(**(antiskid_gains or {}))
        loop = Rollout(valve_slave, wheel, timing if timing is not None else {})
        return loop.run(controller, h, t_end, antiskid, fixed_current, record_every, v_stop)
    except Exception as e:
        if log:  # what the FMUs said up to the failure, before the clean-up below adds to it
            e.add_note(" | ".join(log))
        raise
    finally:
        for slave in (valve_slave, wheel):
            slave.free()
        if build_dir:
            shutil.rmtree(build_dir, ignore_errors=True)


class Rollout:
    """The coupled steps of one rollout (Gauss-Seidel, wheel first)."""

    def __init__(self, valve: Slave, wheel: Slave, timing: dict[str, float]) -> None:
        self.valve, self.wheel, self.timing = valve, wheel, timing
        self.timing.setdefault("valve", 0.0)
        self.timing.setdefault("wheel", 0.0)

    def run(self, controller: AntiSkidLaw, h: float, t_end: float, antiskid: bool, fixed_current: float | None,
            record_every: int, v_stop: float) -> dict[str, np.ndarray]:
        valve, wheel, timing = self.valve, self.wheel, self.timing
        n = int(round(t_end / h))
        rows = []
        valve_out = valve.get(VALVE_OUTPUTS)
        wheel_out = wheel.get(WHEEL_OUTPUTS)
        for k in range(n + 1):
            t = k * h
            if antiskid:
                i_cmd = controller(t, h, wheel_out["slip"], wheel_out["a_wheel"], wheel_out["v"])
            else:
                i_cmd = controller.pedal(t)
            if fixed_current is not None:  # open loop, as in the SSP run
                i_cmd = fixed_current
            if k % record_every == 0:
                rows.append([t, i_cmd] + [valve_out[c] for c in VALVE_OUTPUTS] + [wheel_out[c] for c in WHEEL_OUTPUTS])
            if k == n or wheel_out["v"] <= v_stop:
                break
            t0 = time.perf_counter()
            wheel.set({name: valve_out[name] for name in ("p_brake", "y_piston", "v_piston")})
            wheel.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            wheel_out = wheel.get(WHEEL_OUTPUTS)
            t1 = time.perf_counter()
            valve.set({"current": i_cmd, "F_load": wheel_out["F_reaction"]})
            valve.fmu.setRealInputDerivatives([valve.ref["F_load"]], [1], [wheel_out["F_reaction_dot"]])
            valve.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            valve_out = valve.get(VALVE_OUTPUTS)
            timing["wheel"] += t1 - t0
            timing["valve"] += time.perf_counter() - t1
        names = ["time", "current"] + VALVE_OUTPUTS + WHEEL_OUTPUTS
        table = np.array(rows)
        return {name: table[:, j] for j, name in enumerate(names)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--surface", type=int, default=1)
    ap.add_argument("--valve", type=int, default=1)
    ap.add_argument("--v0", type=float, default=70.0)
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--h", type=float, default=1e-3)
    ap.add_argument("--no-antiskid", action="store_true")
    ap.add_argument("--load", choices=("rig", "port"), default="rig")
    ap.add_argument("--brake", choices=("python", "fmu"), default="python",
                    help="python: the pythonfmu wheel (and aircraft brake); fmu: the compiled MainGearBrake.fmu")
    args = ap.parse_args()
    r = run(h=args.h, t_end=args.t_end, v0=args.v0, surface=args.surface, valve=args.valve,
            antiskid=not args.no_antiskid, load=args.load, brake=args.brake)
    t = r["time"]
    for tt in np.linspace(0, t[-1], 11):
        j = np.searchsorted(t, tt)
        j = min(j, len(t) - 1)
        print(f"t={t[j]:6.3f} v={r['v'][j]:6.2f} ws={r['wheel_speed'][j]:6.2f} slip={r['slip'][j]:6.3f} "
              f"i={r['current'][j]*1e3:5.1f}mA pb={r['p_brake'][j]/1e6:6.3f}MPa y={r['y_piston'][j]*1e3:5.2f}mm "
              f"Fr={r['F_reaction'][j]:7.0f}N x={r['x'][j]:7.1f}m")
    lost = r["E_kin"][0] - r["E_kin"][-1]
    dissipated = r["E_brake"][-1] + r["E_tyre"][-1] + r["E_drag"][-1]
    print(f"energy: lost {lost:.1f} J, dissipated {dissipated:.1f} J, rel. error {(lost - dissipated) / lost:.2e}")


if __name__ == "__main__":
    main()

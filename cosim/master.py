"""Co-simulation of the brake pressure servo valve FMU with the wheel FMU and an anti-skid
controller, through fmpy's FMU2Slave at a fixed communication step.

Coupling per step (Gauss-Seidel, wheel first): the valve's y_piston, v_piston, p_brake at t
go into the wheel; the wheel steps to t + h and gives the stack's reaction force on the
piston (and its rate), which the valve takes as F_load (with its derivative, order 1) for
its step to t + h. The controller reads wheel speed and aircraft speed at t and sets the
valve current for the step.

    python cosim/master.py [--surface 2] [--valve 1] [--v0 70] [--t-end 10] [--h 1e-3]
"""
import argparse
import functools
import os
import shutil
import subprocess
import sys
import tempfile
import time
from ctypes import byref

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE)
from fmpy.logging import addLoggerProxy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from antiskid_law import AntiSkidLaw  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VALVE_FMU = os.environ.get("BPSV_FMU", os.path.join(ROOT, "target", "fmu", "BrakePressureServoValve.fmu"))


def build_wheel(out_dir):
    """Build Wheel.fmu with pythonfmu, the way its users would."""
    exe = os.path.join(os.path.dirname(sys.executable), "pythonfmu")
    subprocess.run([exe, "build", "-f", os.path.join(ROOT, "cosim", "Wheel.py"), "-d", out_dir],
                   check=True, capture_output=True)
    return os.path.join(out_dir, "Wheel.fmu")


def build_antiskid(out_dir):
    """Build AntiSkid.fmu (the controller law of antiskid_law.py) with pythonfmu."""
    exe = os.path.join(os.path.dirname(sys.executable), "pythonfmu")
    here = os.path.join(ROOT, "cosim")
    subprocess.run([exe, "build", "-f", os.path.join(here, "AntiSkid.py"), os.path.join(here, "antiskid_law.py"),
                    "-d", out_dir], check=True, capture_output=True)
    return os.path.join(out_dir, "AntiSkid.fmu")


# the controller of the Python master: the same law as the AntiSkid FMU
AntiSkid = AntiSkidLaw


def instantiate(path, name, log=None):
    """Extract and instantiate an FMU; with a list `log`, its log messages are appended to
    it ("instance: message") instead of printed."""
    md = read_model_description(path)
    unzip = extract(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.instantiate(callbacks=None if log is None else _collecting_callbacks(log))
    return fmu, vr, unzip


def _collecting_callbacks(log):
    """fmpy's default callbacks with a logger that appends to `log` (fmpy's logger proxy
    formats the message)."""
    def logger(env, instance, status, category, message):
        log.append(f"{instance.decode(errors='replace')}: {message.decode(errors='replace')}")

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    return callbacks


@functools.lru_cache(maxsize=8)
def variable_types(path):
    """Name -> FMI type ("Real", "Integer", "Enumeration", ...) of an FMU's variables."""
    return {v.name: v.type for v in read_model_description(path).modelVariables}


def set_values(fmu, path, vr, values):
    """Set named parameters or inputs of any Real or Integer-like type (from the model
    description), e.g. {"solver.max_steps": 100, "spool.W": 2.55e-3}."""
    types = variable_types(path)
    reals = {n: v for n, v in values.items() if types[n] == "Real"}
    ints = {n: v for n, v in values.items() if types[n] != "Real"}
    if reals:
        fmu.setReal([vr[n] for n in reals], [float(v) for v in reals.values()])
    if ints:
        fmu.setInteger([vr[n] for n in ints], [int(v) for v in ints.values()])


VALVE_OUTPUTS = ["p_brake", "y_piston", "v_piston", "Q_brake"]
WHEEL_OUTPUTS = ["v", "omega", "x", "slip", "wheel_speed", "a_wheel", "F_reaction", "F_reaction_dot",
                 "F_clamp", "T_brake", "F_tyre", "E_brake", "E_tyre", "E_drag", "E_kin"]


def _initialize_valve(V, vv, valve_fmu, valve, p_supply, valve_parameters):
    V.setupExperiment(startTime=0.0)
    V.enterInitializationMode()
    V.setInteger([vv["valve"]], [valve])
    V.setReal([vv["actuator.Kg"], vv["p_supply"], vv["current"], vv["F_load"]], [0.0, p_supply, 0.0, 500.0])
    set_values(V, valve_fmu, vv, valve_parameters or {})
    V.exitInitializationMode()


def _initialize_wheel(W, wv, wheel_fmu, v0, surface, wheel_parameters):
    W.setupExperiment(startTime=0.0)
    W.enterInitializationMode()
    W.setReal([wv["v0"]], [v0])
    W.setInteger([wv["surface"]], [surface])
    set_values(W, wheel_fmu, wv, wheel_parameters or {})
    W.exitInitializationMode()


def run(h=1e-3, t_end=5.0, v0=70.0, surface=1, valve=1, antiskid=True, wheel_fmu=None,
        p_supply=15e6, record_every=1, fixed_current=None, valve_fmu=None, valve_parameters=None,
        wheel_parameters=None, antiskid_gains=None, v_stop=0.0, timing=None, log=None):
    """Run the rollout; returns a dict of arrays (time, the wheel's and valve's outputs,
    the current). fixed_current replaces pilot and anti-skid by a constant current.
    valve_parameters and wheel_parameters set parameters of the two FMUs by name,
    antiskid_gains those of AntiSkidLaw; the run ends at t_end or once the aircraft speed is
    at or below v_stop. timing, a dict, gets the seconds spent in the valve's and the wheel's
    doStep added to "valve" and "wheel". log, a list, collects the FMUs' log messages."""
    tmp = None
    if wheel_fmu is None:
        tmp = tempfile.mkdtemp()
        wheel_fmu = build_wheel(tmp)
    valve_fmu = valve_fmu or VALVE_FMU
    V, vv, uv = instantiate(valve_fmu, "valve", log)
    W, wv, uw = instantiate(wheel_fmu, "wheel", log)
    try:
        _initialize_valve(V, vv, valve_fmu, valve, p_supply, valve_parameters)
        _initialize_wheel(W, wv, wheel_fmu, v0, surface, wheel_parameters)
        ctl = AntiSkid(**(antiskid_gains or {}))
        loop = _Loop(V, vv, W, wv, timing if timing is not None else {})
        return loop.run(ctl, h, t_end, antiskid, fixed_current, record_every, v_stop)
    except Exception as e:
        if log:  # what the FMUs said up to the failure, before the clean-up below adds to it
            e.add_note(" | ".join(log))
        raise
    finally:
        for f in (V, W):
            try:
                f.terminate()
            except Exception:
                pass
            f.freeInstance()
        for d in (uv, uw, tmp):
            if d:
                shutil.rmtree(d, ignore_errors=True)


class _Loop:
    """The coupled steps of one rollout (Gauss-Seidel, wheel first)."""

    def __init__(self, V, vv, W, wv, timing):
        self.V, self.vv, self.W, self.wv, self.timing = V, vv, W, wv, timing
        self.vref = [vv[n] for n in VALVE_OUTPUTS]
        self.wref = [wv[n] for n in WHEEL_OUTPUTS]
        self.win = [wv["p_brake"], wv["y_piston"], wv["v_piston"]]
        self.timing.setdefault("valve", 0.0)
        self.timing.setdefault("wheel", 0.0)

    def run(self, ctl, h, t_end, antiskid, fixed_current, record_every, v_stop):
        V, vv, W, timing = self.V, self.vv, self.W, self.timing
        n = int(round(t_end / h))
        rows = []
        y = dict(zip(VALVE_OUTPUTS, V.getReal(self.vref)))
        w = dict(zip(WHEEL_OUTPUTS, W.getReal(self.wref)))
        for k in range(n + 1):
            t = k * h
            i_cmd = ctl(t, h, w["slip"], w["a_wheel"], w["v"]) if antiskid else ctl.pedal(t)
            if fixed_current is not None:  # open loop, as in the SSP run
                i_cmd = fixed_current
            if k % record_every == 0:
                rows.append([t, i_cmd] + [y[c] for c in VALVE_OUTPUTS] + [w[c] for c in WHEEL_OUTPUTS])
            if k == n or w["v"] <= v_stop:
                break
            t0 = time.perf_counter()
            W.setReal(self.win, [y["p_brake"], y["y_piston"], y["v_piston"]])
            W.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            w = dict(zip(WHEEL_OUTPUTS, W.getReal(self.wref)))
            t1 = time.perf_counter()
            V.setReal([vv["current"], vv["F_load"]], [i_cmd, w["F_reaction"]])
            V.setRealInputDerivatives([vv["F_load"]], [1], [w["F_reaction_dot"]])
            V.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            y = dict(zip(VALVE_OUTPUTS, V.getReal(self.vref)))
            timing["wheel"] += t1 - t0
            timing["valve"] += time.perf_counter() - t1
        names = ["time", "current"] + VALVE_OUTPUTS + WHEEL_OUTPUTS
        arr = np.array(rows)
        return {nm: arr[:, j] for j, nm in enumerate(names)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--surface", type=int, default=1)
    ap.add_argument("--valve", type=int, default=1)
    ap.add_argument("--v0", type=float, default=70.0)
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--h", type=float, default=1e-3)
    ap.add_argument("--no-antiskid", action="store_true")
    a = ap.parse_args()
    r = run(h=a.h, t_end=a.t_end, v0=a.v0, surface=a.surface, valve=a.valve, antiskid=not a.no_antiskid)
    t = r["time"]
    for tt in np.linspace(0, t[-1], 11):
        j = np.searchsorted(t, tt)
        j = min(j, len(t) - 1)
        print(f"t={t[j]:6.3f} v={r['v'][j]:6.2f} ws={r['wheel_speed'][j]:6.2f} slip={r['slip'][j]:6.3f} "
              f"i={r['current'][j]*1e3:5.1f}mA pb={r['p_brake'][j]/1e6:6.3f}MPa y={r['y_piston'][j]*1e3:5.2f}mm "
              f"Fr={r['F_reaction'][j]:7.0f}N x={r['x'][j]:7.1f}m")
    dE = r["E_kin"][0] - r["E_kin"][-1]
    diss = r["E_brake"][-1] + r["E_tyre"][-1] + r["E_drag"][-1]
    print(f"energy: lost {dE:.1f} J, dissipated {diss:.1f} J, rel. error {(dE - diss) / dE:.2e}")


if __name__ == "__main__":
    main()

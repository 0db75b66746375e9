"""One run of a campaign, as a Dask task: the closed-loop rollout of cosim/master.py with the
run's valve, runway, speed, mass, anti-skid gains and drawn valve parameters, reduced to
one row of results; or (rollout = "compiled") the same rollout and row from the compiled
rollout (cosim/compiled_rollout.py, the same numbers). A run that fails (an FMU error or
Discard, a wheel model error, no stop within t_max) gives a row with status "failed: ..." instead of raising.
"""
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compiled_rollout  # noqa: E402
import master  # noqa: E402
from antiskid_law import AntiSkidLaw  # noqa: E402
from campaign_spec import SURFACES, G, Run, peak_friction  # noqa: E402

LOCKED_SLIP = 0.9
METRICS = ("stop_distance", "stop_time", "antiskid_efficiency", "p_brake_max", "locked_fraction")
TIMES = ("time_valve", "time_wheel", "time_master")


def stop_index(r: dict, v_stop: float) -> int | None:
    """The first sample at which the aircraft speed is at or below v_stop."""
    stopped = np.flatnonzero(r["v"] <= v_stop)
    return int(stopped[0]) if stopped.size else None


def antiskid_efficiency(r: dict, j: int, runway: str, mass: float, gains: dict) -> float:
    """AIR1739 / AMC 25.109: the mean friction coefficient achieved, F_tyre / (m g), over the
    mean of the maximum available one (the peak of the runway's mu-slip curve, the same at
    every instant in this wheel model), time-averaged (trapezoidal rule) over the stop while
    the anti-skid controls: from the end of the pilot's brake application (t_pedal) until
    the aircraft speed falls to v_off, where the anti-skid switches off."""
    law = AntiSkidLaw(**gains)
    t, v = r["time"][: j + 1], r["v"][: j + 1]
    window = (t >= law.t_pedal) & (v >= law.v_off)
    if window.sum() < 2:
        return float("nan")
    mu = r["F_tyre"][: j + 1][window] / (mass * G)
    tw = t[window]
    return float(np.trapezoid(mu, tw) / (tw[-1] - tw[0]) / peak_friction(runway))


def metrics(r: dict, run: Run, v_stop: float) -> dict:
    """The row's figures from the rollout's signals up to the stop."""
    j = stop_index(r, v_stop)
    if j is None:
        raise RuntimeError(f"not stopped within t_max = {run.t_max:.1f} s: {r['v'][-1]:.2f} m/s "
                           f"after {r['x'][-1]:.1f} m")
    return dict(stop_distance=float(r["x"][j]), stop_time=float(r["time"][j]),
                antiskid_efficiency=antiskid_efficiency(r, j, run.runway, run.mass, run.antiskid_gains),
                p_brake_max=float(r["p_brake"][: j + 1].max()),
                locked_fraction=float(np.mean(r["slip"][: j + 1] > LOCKED_SLIP)))


def compiled_input(run: Run, valve_items: dict, h: float, v_stop: float, coupling: str = "rig") -> dict:
    """The compiled rollout's input for `run`: master.run's arguments as run_one gives them,
    and what the metrics need (the mass, the wheel model's g, the runway's peak friction)."""
    return dict(compiled_rollout.run_input(
        h=h, t_end=run.t_max, v0=run.speed, surface=SURFACES[run.runway], valve=valve_items[run.valve],
        valve_parameters=run.valve_parameters, wheel_parameters={"m": run.mass}, antiskid_gains=run.antiskid_gains,
        v_stop=v_stop, coupling=coupling), key=run.key,
        metrics=dict(mass=run.mass, g=G, mu_peak=peak_friction(run.runway)))


def run_compiled(run: Run, valve_fmu: str, brake_fmu: str, valve_items: dict, h: float, v_stop: float,
                 binary: str, coupling: str = "rig") -> dict:
    """The row of run_one(brake="fmu") from the compiled rollout `binary` (this process's,
    started on first use) on the .fmu files valve_fmu and brake_fmu (MainGearBrake.fmu); a
    port run's time_brake is the brake's time (its time_wheel 0, as run_one's)."""
    row = dict(key=run.key, valve=run.valve, runway=run.runway, speed=run.speed, mass=run.mass,
               gains=run.gains, sample=run.sample, **run.valve_parameters)
    t0 = time.perf_counter()
    try:
        runs = compiled_rollout.rollouts(binary, valve_fmu, brake_fmu)
        out = runs.run(compiled_input(run, valve_items, h, v_stop, coupling))
        row.update({m: out.get(m, float("nan")) for m in METRICS}, status=out["status"])
        valve_s, wheel_s = out["time_valve"], out["time_wheel"]
    except Exception as e:  # the process could not start or died: the run's failure
        row.update({m: float("nan") for m in METRICS}, status=f"failed: {type(e).__name__}: {e}")
        valve_s = wheel_s = 0.0
    wall = time.perf_counter() - t0
    row.update(time_valve=valve_s, time_wheel=wheel_s, time_master=wall - valve_s - wheel_s)
    if coupling != "rig":  # the compiled brake carries the wheel: its time is the brake's
        row.update(time_wheel=0.0, time_brake=wheel_s)
    return row


def run_one(run: Run, valve_fmu: str, wheel_fmu: str, valve_items: dict, h: float, v_stop: float,
            coupling: str = "rig", brake_fmu: str | None = None, brake: str = "python") -> dict:
    """The results row of one run: its key and settings, the valve parameters it used, the
    metrics (NaN when failed), the status and where the run's wall time went. coupling
    "port" runs it through the valve's brake port (and adds the brake's time, time_brake).
    brake "python" is the pythonfmu wheel (wheel_fmu) and, through the port, the aircraft
    brake FMU brake_fmu; "fmu" the compiled brake and wheel, brake_fmu = MainGearBrake.fmu.
    The paths are .fmu files or directories of extracted FMUs."""
    row = dict(key=run.key, valve=run.valve, runway=run.runway, speed=run.speed, mass=run.mass,
               gains=run.gains, sample=run.sample, **run.valve_parameters)
    timing, log = {}, []
    t0 = time.perf_counter()
    try:
        r = master.run(h=h, t_end=run.t_max, v0=run.speed, surface=SURFACES[run.runway],
                       valve=valve_items[run.valve], wheel_fmu=wheel_fmu, valve_fmu=valve_fmu,
                       valve_parameters=run.valve_parameters, wheel_parameters={"m": run.mass},
                       antiskid_gains=run.antiskid_gains, v_stop=v_stop, timing=timing, log=log,
                       load=coupling, brake=brake, brake_fmu=brake_fmu)
        row.update(metrics(r, run, v_stop), status="ok")
    except Exception as e:  # an FMU's error status, a wheel model error, no stop: recorded
        said = "".join(f" ({note})" for note in getattr(e, "__notes__", []))
        row.update({m: float("nan") for m in METRICS}, status=f"failed: {type(e).__name__}: {e}{said}")
    wall = time.perf_counter() - t0
    valve_s, wheel_s, brake_s = timing.get("valve", 0.0), timing.get("wheel", 0.0), timing.get("brake", 0.0)
    row.update(time_valve=valve_s, time_wheel=wheel_s, time_master=wall - valve_s - wheel_s - brake_s)
    if coupling != "rig":
        row.update(time_brake=brake_s)
    return row

"""The compiled rollout (crate rollout/, binary brake-rollout) from Python: the closed loop of
cosim/master.py's run(brake="fmu"), in rig coupling (CompiledWheel, master.Rollout) or
through the port (brake_port.CompiledBrake, PortRollout), the same calls to the same FMUs
with the same anti-skid law, without Python in the loop. master.py stays the readable reference;
tests/python/test_rollout.py holds the two to the same numbers.

A Rollouts object is one running brake-rollout process with the valve FMU and the compiled
brake FMU loaded once: run after run goes in as a JSON line, the row comes back as one.
rollouts() keeps one per binary and FMUs in this process (a campaign's worker reuses it for
every task).

    python cosim/compiled_rollout.py [--surface 2] [--v0 70] [--t-end 15]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import threading

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import brake_port  # noqa: E402
import master  # noqa: E402
from campaign_spec import SURFACES, peak_friction, wheel_default  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# `cargo xtask fmu` builds it beside the FMUs' libraries
BINARY = os.environ.get("BRAKE_ROLLOUT", os.path.join(ROOT, "target", "release", "brake-rollout"))
METRICS = ("stop_distance", "stop_time", "antiskid_efficiency", "p_brake_max", "locked_fraction")


class RolloutError(RuntimeError):
    """The brake-rollout process cannot be started or ended without answering."""


# CompiledBrake's names (port coupling): Wheel.py's that are not the brake's, AircraftBrake.py's
PORT_NAMES = {**{w: b for w, b in master.WHEEL_TO_BRAKE.items() if w not in master.AIRCRAFT_TO_BRAKE},
              **master.AIRCRAFT_TO_BRAKE}


def brake_parameters(coupling: str = "rig") -> dict[str, float]:
    """What master.py sets on MainGearBrake.fmu after instantiation: in rig coupling
    CompiledWheel's (one piston, Wheel.py's parameter values under the compiled names,
    master.WHEEL_TO_BRAKE), through the port CompiledBrake's (Wheel.py's values of the
    wheel with brake_port.TRANSPORT_WHEEL on top; the brake's its start values)."""
    if coupling == "rig":
        return {"coupling": 1, "pistons.n": 1,
                **{name: wheel_default(wheel) for wheel, name in master.WHEEL_TO_BRAKE.items()}}
    wheel = {w: wheel_default(w) for w in master.WHEEL_TO_BRAKE if w not in master.AIRCRAFT_TO_BRAKE}
    values = {**wheel, **brake_port.TRANSPORT_WHEEL}
    return {"coupling": 2, **{PORT_NAMES[n]: float(v) for n, v in values.items() if n not in master.WHEEL_NUMERICS}}


def run_input(h: float = 1e-3, t_end: float = 5.0, v0: float = 70.0, surface: int = 1, valve: int = 1,
              antiskid: bool = True, p_supply: float | None = None, fixed_current: float | None = None,
              valve_parameters: dict | None = None, wheel_parameters: dict | None = None,
              antiskid_gains: dict | None = None, v_stop: float = 0.0, record_every: int = 1,
              coupling: str = "rig") -> dict:
    """The JSON object of one run, from master.run's arguments (load = coupling;
    wheel_parameters by Wheel.py's names, or through the port also AircraftBrake.py's, as
    master.run takes them; the numerics h_max and p0 dropped as master.py drops them)."""
    names = master.WHEEL_TO_BRAKE if coupling == "rig" else PORT_NAMES
    wheel = {names[n]: float(v) for n, v in (wheel_parameters or {}).items() if n not in master.WHEEL_NUMERICS}
    return dict(h=h, t_end=t_end, v0=v0, surface=surface, valve=valve, coupling=coupling, antiskid=antiskid,
                p_supply=p_supply,
                fixed_current=fixed_current, record_every=record_every,
                valve_parameters={n: float(v) for n, v in (valve_parameters or {}).items()},
                brake_parameters=brake_parameters(coupling), wheel_parameters=wheel,
                antiskid_gains={n: float(v) for n, v in (antiskid_gains or {}).items()}, v_stop=v_stop)


class Rollouts:
    """One brake-rollout process on the valve FMU and the compiled brake FMU (.fmu files)."""

    def __init__(self, binary: str, valve_fmu: str, brake_fmu: str) -> None:
        if not os.path.isfile(binary):
            raise RolloutError(f"the compiled rollout {binary} is missing: build it with `cargo xtask fmu`")
        self.lock = threading.Lock()
        self.proc = subprocess.Popen([binary, "--valve", valve_fmu, "--brake", brake_fmu], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1)

    def run(self, run: dict) -> dict:
        """The row of one run; NaN for null metrics (JSON has no NaN)."""
        with self.lock:
            try:
                self.proc.stdin.write(json.dumps(run, allow_nan=False) + "\n")
                self.proc.stdin.flush()
                line = self.proc.stdout.readline()
            except OSError:
                line = ""
            if not line:
                self.proc.kill()
                said = self.proc.stderr.read().strip().splitlines()
                raise RolloutError(f"brake-rollout ended with exit code {self.proc.wait()}"
                                   + (f": {said[-1]}" if said else ""))
        row = json.loads(line)
        for m in METRICS:
            if m in row and row[m] is None:
                row[m] = math.nan
        return row

    def alive(self) -> bool:
        return self.proc.poll() is None

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait(timeout=10)


_running: dict[tuple[str, str, str], Rollouts] = {}
_lock = threading.Lock()


def rollouts(binary: str, valve_fmu: str, brake_fmu: str) -> Rollouts:
    """The process's brake-rollout on these files, started on first use (again if it died);
    one on other files (an earlier campaign's) is ended."""
    key = (binary, valve_fmu, brake_fmu)
    with _lock:
        for other in [k for k in _running if k != key]:
            _running.pop(other).close()
        r = _running.get(key)
        if r is None or not r.alive():
            r = _running[key] = Rollouts(binary, valve_fmu, brake_fmu)
        return r


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--surface", type=int, default=1)
    ap.add_argument("--valve", type=int, default=1)
    ap.add_argument("--v0", type=float, default=70.0)
    ap.add_argument("--t-end", type=float, default=15.0)
    a = ap.parse_args()
    r = Rollouts(BINARY, master.VALVE_FMU, master.BRAKE_FMU)
    run = run_input(t_end=a.t_end, v0=a.v0, surface=a.surface, valve=a.valve, v_stop=0.1)
    runway = {number: name for name, number in SURFACES.items()}[a.surface]
    run["metrics"] = dict(mass=wheel_default("m"), g=wheel_default("g"), mu_peak=peak_friction(runway))
    row = r.run(run)
    r.close()
    print(json.dumps(row, indent=1))


if __name__ == "__main__":
    main()

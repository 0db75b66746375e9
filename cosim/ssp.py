"""The valve and the wheel as an SSP (System Structure and Parameterization) package, run by
fmpy.ssp.simulate_ssp, open loop (a constant current from the system input,
BrakeRollout.ssp) or closed loop with the anti-skid FMU (cosim/AntiSkid.py) between the
wheel and the valve (BrakeRolloutAntiSkid.ssp). fmpy's SSP runner steps the components side
by side (Jacobi) with the previous step's outputs, every connection starting at 0, without
input derivatives. Compares with cosim/master.py run the same way.

    python cosim/ssp.py [--current 0.02] [--v0 30] [--t-end 3] [--h 1e-3]
    python cosim/ssp.py --closed [--surface 2] [--v0 40] [--t-end 2]
"""
import argparse
import os
import sys
import tempfile
import types
import zipfile

import numpy as np
from fmpy.ssp.simulation import simulate_ssp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import master  # noqa: E402

VALVE_TO_WHEEL = ["p_brake", "y_piston", "v_piston"]


def connector(name: str, kind: str) -> str:
    return f'        <ssd:Connector name="{name}" kind="{kind}"><ssc:Real/></ssd:Connector>\n'


WHEEL_TO_ANTISKID = ["slip", "a_wheel", "v"]


def component(name: str, fmu: str, inputs: list[str], outputs: list[str]) -> str:
    conns = "".join(connector(n, "input") for n in inputs) + "".join(connector(n, "output") for n in outputs)
    return f"""      <ssd:Component name="{name}" source="resources/{fmu}" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
{conns}        </ssd:Connectors>
      </ssd:Component>
"""


def connection(a: str | None, ca: str, b: str | None, cb: str) -> str:
    start = f'startElement="{a}" ' if a else ""
    return f'      <ssd:Connection {start}startConnector="{ca}" endElement="{b}" endConnector="{cb}"/>\n'


def ssd(closed: bool = False) -> str:
    """The system: valve and wheel, the current from the system input (open loop) or from
    the anti-skid component fed by the wheel (closed loop)."""
    name = "BrakeRolloutAntiSkid" if closed else "BrakeRollout"
    elements = component("valve", "BrakePressureServoValve.fmu", ["current", "F_load"], VALVE_TO_WHEEL + ["Q_brake"])
    elements += component("wheel", "Wheel.fmu", VALVE_TO_WHEEL,
                          ["F_reaction", "v", "wheel_speed", "slip", "x", "T_brake", "a_wheel"])
    conns = [connection("wheel", "F_reaction", "valve", "F_load")]
    conns += [connection("valve", n, "wheel", n) for n in VALVE_TO_WHEEL]
    if closed:
        system_connectors = ""  # no system input: an empty Connectors element is invalid
        elements += component("antiskid", "AntiSkid.fmu", WHEEL_TO_ANTISKID, ["current", "bias"])
        conns += [connection("wheel", n, "antiskid", n) for n in WHEEL_TO_ANTISKID]
        conns.append(connection("antiskid", "current", "valve", "current"))
    else:
        system_connectors = f"    <ssd:Connectors>\n{connector('current', 'input')}    </ssd:Connectors>\n"
        conns.append(connection(None, "current", "valve", "current"))
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="{name}">
  <ssd:System name="{name}">
{system_connectors}    <ssd:Elements>
{elements}    </ssd:Elements>
    <ssd:Connections>
{"".join(conns)}    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"""


def build_ssp(
    out_dir: str, wheel_fmu: str | None = None, antiskid_fmu: str | None = None, closed: bool = False
) -> str:
    """Pack the SSP; closed=True adds the anti-skid FMU (built here unless given)."""
    wheel_fmu = wheel_fmu or master.build_wheel(out_dir)
    path = os.path.join(out_dir, "BrakeRolloutAntiSkid.ssp" if closed else "BrakeRollout.ssp")
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd(closed))
        z.write(master.VALVE_FMU, "resources/BrakePressureServoValve.fmu")
        z.write(wheel_fmu, "resources/Wheel.fmu")
        if closed:
            z.write(antiskid_fmu or master.build_antiskid(out_dir), "resources/AntiSkid.fmu")
    return path


def run_ssp(
    ssp: str, current: float = 0.02, v0: float = 30.0, surface: int = 1, t_end: float = 3.0, h: float = 1e-3
) -> np.ndarray:
    """Run either package; current is the system input of the open-loop one (ignored by
    the closed-loop one, which has no system input). The result's row at time t holds the
    outputs after the step from t to t + h (fmpy records them so)."""
    # the valve's own load spring off: the wheel's brake stack and return springs are the load
    params = types.SimpleNamespace(parameters=[
        types.SimpleNamespace(name="valve.actuator.Kg", value=0.0),
        # the initial state with the return springs' preload (fmpy starts every connector
        # at 0, so the first step still sees F_load = 0)
        types.SimpleNamespace(name="valve.F_load", value=500.0),
        types.SimpleNamespace(name="wheel.v0", value=v0),
        types.SimpleNamespace(name="wheel.surface", value=surface)])
    # the closed-loop package has no system input "current": fmpy skips the entry
    return simulate_ssp(ssp, stop_time=t_end, step_size=h, parameter_set=params,
                        input={"current": lambda t: current})


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--current", type=float, default=0.02)
    ap.add_argument("--closed", action="store_true", help="closed loop with the anti-skid FMU")
    ap.add_argument("--surface", type=int, default=None)
    ap.add_argument("--v0", type=float, default=None)
    ap.add_argument("--t-end", type=float, default=None)
    ap.add_argument("--h", type=float, default=1e-3)
    a = ap.parse_args()
    surface = a.surface or (2 if a.closed else 1)
    v0 = a.v0 or (40.0 if a.closed else 30.0)
    t_end = a.t_end or (2.0 if a.closed else 3.0)
    d = tempfile.mkdtemp()
    wheel = master.build_wheel(d)
    r = run_ssp(build_ssp(d, wheel, closed=a.closed), a.current, v0, surface, t_end, a.h)
    if a.closed:
        m = master.run(h=a.h, t_end=t_end, v0=v0, surface=surface, wheel_fmu=wheel)
    else:
        m = master.run(h=a.h, t_end=t_end, v0=v0, surface=surface, wheel_fmu=wheel, fixed_current=a.current)
    print(f"SSP: v={r['wheel.v'][-1]:.4f} m/s x={r['wheel.x'][-1]:.3f} m; "
          f"master: v={m['v'][-1]:.4f} m/s x={m['x'][-1]:.3f} m")
    cur = "antiskid.current" if a.closed else "valve.current"
    for k in np.linspace(0, len(r) - 1, 7).astype(int):
        print(f"t={r['time'][k]:.3f} v={r['wheel.v'][k]:.3f} slip={r['wheel.slip'][k]:.4f} i={r[cur][k]*1e3:.1f} mA "
              f"pb={r['valve.p_brake'][k]/1e6:.3f} MPa F_load={r['valve.F_load'][k]:.0f} N x={r['wheel.x'][k]:.2f} m")


if __name__ == "__main__":
    main()

"""The valve and the wheel as an SSP (System Structure and Parameterization) package, run by
fmpy.ssp.simulate_ssp, open loop (a constant current from the system input,
BrakeRollout.ssp) or closed loop with the anti-skid FMU (cosim/AntiSkid.py) between the
wheel and the valve (BrakeRolloutAntiSkid.ssp). fmpy's SSP runner steps the components side
by side (Jacobi) with the previous step's outputs, every connection starting at 0, without
input derivatives. Compares with cosim/master.py run the same way.

With --port the valve's brake line ends at its hydraulic port (valve.load = 2) and the
aircraft brake FMU (cosim/AircraftBrake.py) is the third component (BrakeRolloutPort.ssp,
BrakeRolloutPortAntiSkid.ssp): valve.brake_port.c -> brake.c, brake.p -> valve.brake_port.p,
brake.q -> valve.brake_port.q, and the brake's pistons drive the wheel. The line's Zc and
the brake's initial pressure are parameters of the brake, read from a valve instance in
port mode before the run (SSP 1.0 has no calculated-parameter binding fmpy applies, and
fmpy sets every connector to 0 before the first step).

    python cosim/ssp.py [--current 0.02] [--v0 30] [--t-end 3] [--h 1e-3] [--port]
    python cosim/ssp.py --closed [--surface 2] [--v0 40] [--t-end 2] [--port]
"""
import argparse
import os
import sys
import tempfile
import types
import zipfile

import numpy as np
from fmpy import read_model_description
from fmpy.ssp.simulation import simulate_ssp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import brake_port  # noqa: E402
import master  # noqa: E402

VALVE_TO_WHEEL = ["p_brake", "y_piston", "v_piston"]
# the port: (from, connector, to, connector)
PORT = [("valve", "brake_port.c", "brake", "c"), ("brake", "p", "valve", "brake_port.p"),
        ("brake", "q", "valve", "brake_port.q")]
BRAKE_TO_WHEEL = [("p", "p_brake"), ("y_piston", "y_piston"), ("v_piston", "v_piston")]
BRAKE_OUTPUTS = ["p", "q", "y_piston", "v_piston", "F_clamp", "V_in", "V_leak", "V_stored", "E_in"]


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


def ssd(closed: bool = False, port: bool = False) -> str:
    """The system: valve and wheel (port: valve, brake and wheel), the current from the system
    input (open loop) or from the anti-skid component fed by the wheel (closed loop)."""
    name = "BrakeRollout" + ("Port" if port else "") + ("AntiSkid" if closed else "")
    elements, conns = _hydraulics(port)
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


def _hydraulics(port: bool) -> tuple[str, list[str]]:
    """The components and connections between the valve's current input and the wheel:
    valve -> wheel with the force back (rig), or valve <-> brake through the port and brake ->
    wheel (port)."""
    wheel = component("wheel", "Wheel.fmu", VALVE_TO_WHEEL, ["F_reaction", "v", "wheel_speed", "slip", "x",
                                                              "T_brake", "a_wheel"] + (["F_clamp"] if port else []))
    if not port:
        elements = component("valve", "BrakePressureServoValve.fmu", ["current", "F_load"],
                             VALVE_TO_WHEEL + ["Q_brake"]) + wheel
        conns = [connection("wheel", "F_reaction", "valve", "F_load")]
        return elements, conns + [connection("valve", n, "wheel", n) for n in VALVE_TO_WHEEL]
    elements = component("valve", "BrakePressureServoValve.fmu", ["current", "brake_port.p", "brake_port.q"],
                         ["brake_port.c", "p_brake", "Q_brake"])
    elements += component("brake", "AircraftBrake.fmu", ["c"], BRAKE_OUTPUTS) + wheel
    conns = [connection(*c) for c in PORT]
    return elements, conns + [connection("brake", a, "wheel", b) for a, b in BRAKE_TO_WHEEL]


def build_ssp(
    out_dir: str, wheel_fmu: str | None = None, antiskid_fmu: str | None = None, closed: bool = False,
    port: bool = False, brake_fmu: str | None = None,
) -> str:
    """Pack the SSP; closed=True adds the anti-skid FMU (built here unless given), port=True
    the aircraft brake FMU at the valve's brake port (built here unless given)."""
    wheel_fmu = wheel_fmu or master.build_wheel(out_dir)
    name = "BrakeRollout" + ("Port" if port else "") + ("AntiSkid" if closed else "")
    path = os.path.join(out_dir, name + ".ssp")
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd(closed, port))
        z.write(master.VALVE_FMU, "resources/BrakePressureServoValve.fmu")
        z.write(wheel_fmu, "resources/Wheel.fmu")
        if closed:
            z.write(antiskid_fmu or master.build_antiskid(out_dir), "resources/AntiSkid.fmu")
        if port:
            z.write(brake_fmu or brake_port.build_brake(out_dir), "resources/AircraftBrake.fmu")
    return path


def parameter_set(v0: float, surface: int, port: dict[str, float] | None = None,
                  brake_start: dict[str, str] | None = None) -> types.SimpleNamespace:
    """The parameters fmpy applies before each component's initialization. Rig: the valve's
    own load spring off (the wheel's brake stack and return springs are the load) and its
    initial state with the return springs' preload (fmpy starts every connector at 0, so the
    first step still sees F_load = 0). Port (`port`: the valve's brake_port.Zc and .c at rest,
    `brake_start`: the brake FMU's start values): the valve in port mode, the brake's Zc and
    initial pressure, the transport wheel with the brake's stack law."""
    values = {"wheel.v0": v0, "wheel.surface": surface}
    if port is None:
        values.update({"valve.actuator.Kg": 0.0, "valve.F_load": 500.0})
    else:
        values.update({"valve.load": brake_port.LOADS["port"], "brake.Zc": port["brake_port.Zc"],
                       "brake.p0": port["brake_port.c"]})
        values.update({f"wheel.{k}": v for k, v in brake_port.wheel_parameters_for(brake_start, None).items()})
    return types.SimpleNamespace(parameters=[types.SimpleNamespace(name=k, value=v) for k, v in values.items()])


def run_ssp(
    ssp: str, current: float = 0.02, v0: float = 30.0, surface: int = 1, t_end: float = 3.0, h: float = 1e-3,
    port: bool = False,
) -> np.ndarray:
    """Run any of the packages (port: one with the aircraft brake at the valve's port);
    current is the system input of the open-loop ones (ignored by the closed-loop ones,
    which have no system input). The result's row at time t holds the outputs after the step
    from t to t + h (fmpy records them so)."""
    if port:
        with zipfile.ZipFile(ssp) as z, tempfile.TemporaryDirectory() as d:
            brake_start = {v.name: v.start for v in read_model_description(z.extract("resources/AircraftBrake.fmu", d))
                           .modelVariables}
        params = parameter_set(v0, surface, brake_port.port_at_rest(master.VALVE_FMU), brake_start)
    else:
        params = parameter_set(v0, surface)
    # the closed-loop package has no system input "current": fmpy skips the entry
    return simulate_ssp(ssp, stop_time=t_end, step_size=h, parameter_set=params,
                        input={"current": lambda t: current})


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--current", type=float, default=0.02)
    ap.add_argument("--closed", action="store_true", help="closed loop with the anti-skid FMU")
    ap.add_argument("--port", action="store_true", help="the aircraft brake FMU at the valve's brake port")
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
    brake = brake_port.build_brake(d) if a.port else None
    r = run_ssp(build_ssp(d, wheel, closed=a.closed, port=a.port, brake_fmu=brake), a.current, v0, surface, t_end,
                a.h, port=a.port)
    load = "port" if a.port else "rig"
    m = master.run(h=a.h, t_end=t_end, v0=v0, surface=surface, wheel_fmu=wheel, load=load, brake_fmu=brake,
                   fixed_current=None if a.closed else a.current)
    print(f"SSP: v={r['wheel.v'][-1]:.4f} m/s x={r['wheel.x'][-1]:.3f} m; "
          f"master: v={m['v'][-1]:.4f} m/s x={m['x'][-1]:.3f} m")
    cur = "antiskid.current" if a.closed else "valve.current"
    pressure = "brake.p" if a.port else "valve.p_brake"
    for k in np.linspace(0, len(r) - 1, 7).astype(int):
        print(f"t={r['time'][k]:.3f} v={r['wheel.v'][k]:.3f} slip={r['wheel.slip'][k]:.4f} i={r[cur][k]*1e3:.1f} mA "
              f"pb={r[pressure][k]/1e6:.3f} MPa x={r['wheel.x'][k]:.2f} m")


if __name__ == "__main__":
    main()

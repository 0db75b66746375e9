"""The section "Coupling through the brake port" of the validation report: the valve in port
mode (load = port) with the rig's actuator as a brake FMU on the far side of the port against
the rig itself (the paper's steps and ramp at three communication steps), and anti-skid
rollouts with the aircraft brake of cosim/AircraftBrake.py at 1 ms and at twice the line's
delay. The runs are cosim/brake_port.py's, the step figures validation/metrics.py's.
"""

import os
import shutil
import sys
import tempfile
from collections.abc import Callable
from typing import Any

import numpy as np

from metrics import step_figures
from rig import EXPERIMENTS, REPO, T_STEP, TITLES

sys.path.insert(0, os.path.join(REPO, "cosim"))
import brake_port  # noqa: E402
import master  # noqa: E402

STEPS = (2.5e-4, 5e-4, 1e-3)  # s, the communication steps of the equivalence
STEP_RUN = 1.0  # s, the steps' runs (settled 0.1 s after the step)
ROLLOUT = 10.0  # s of the wet anti-skid rollout from 70 m/s


def equivalence(fmu: str, brake_fmu: str) -> list[dict[str, Any]]:
    """Per experiment and step: the rig's and the port's figures."""
    rows = []
    for name, (points, stop) in EXPERIMENTS.items():
        stop = STEP_RUN if name.startswith("step") else stop
        for h in STEPS:
            rig = brake_port.step_response(points, stop, h, "rig", valve_fmu=fmu)
            port = brake_port.step_response(points, stop, h, "port", valve_fmu=fmu, brake_fmu=brake_fmu)
            rows.append({"name": name, "h": h, **compare(name, rig, port)})
    return rows


def compare(name: str, rig: dict[str, np.ndarray], port: dict[str, np.ndarray]) -> dict[str, float]:
    """Steps: steady value, overshoot and rise time of both. Ramp: the pressures at 3 s and
    5 s and the largest difference over the ramp's span."""
    if name.startswith("step"):
        fr = step_figures(rig["time"], rig["p_brake"], T_STEP, interpolate=True)
        fp = step_figures(port["time"], port["p_brake"], T_STEP, interpolate=True)
        return {"steady": fp["steady"] / fr["steady"] - 1, "os_rig": fr["overshoot"], "os_port": fp["overshoot"],
                "rise_rig": fr["rise_time"], "rise_port": fp["rise_time"]}
    t, pr, pp = rig["time"], rig["p_brake"], port["p_brake"]
    at = {s: int(np.argmin(np.abs(t - s))) for s in (3.0, 5.0)}
    return {"top": pp[at[3.0]] / pr[at[3.0]] - 1, "end": pp[at[5.0]] / pr[at[5.0]] - 1,
            "largest": float(np.abs(pp - pr).max() / (pr.max() - pr.min()))}


def rollout(fmu: str, brake_fmu: str, wheel_fmu: str, h: float) -> dict[str, Any]:
    """The wet rollout with the aircraft brake at h, inputs held: its figures, or why it failed."""
    log: list[str] = []
    try:
        r = master.run(h=h, t_end=ROLLOUT, v0=70.0, surface=2, wheel_fmu=wheel_fmu, valve_fmu=fmu, load="port",
                       brake_fmu=brake_fmu, log=log)
    except Exception as e:  # reported, not raised: the section says what the FMUs said
        said = " | ".join(getattr(e, "__notes__", []))
        return {"h": h, "failed": f"{type(e).__name__}: {e} ({said})"}
    t, p, q = r["time"], r["brake.p"], r["brake.q"]
    half = t[-1] / 2
    power = np.abs(p * q)
    windows = [np.trapezoid(power[(t >= a) & (t <= a + 0.5)], t[(t >= a) & (t <= a + 0.5)])
               for a in np.arange(0.0, t[-1] - 1e-9, 0.5)]
    n = len(windows) // 2
    net = r["brake.V_stored"][-1]
    return {"h": h, "p_min": p.min(), "p_max": p.max(), "x": r["x"][-1], "v": r["v"][-1],
            "e_first": max(windows[:n]), "e_second": max(windows[n:]), "half": half,
            "balance": abs(r["brake.V_in"][-1] - r["brake.V_leak"][-1] - net) / abs(net),
            "sampled": abs(np.trapezoid(q, t) - r["brake.V_in"][-1]) / np.trapezoid(np.abs(q), t),
            "warnings": sum("exceeds" in m for m in log)}


def port_study(fmu: str, log: Callable[[str], None]) -> str:
    """Build the brake and wheel FMUs, run the comparisons, write the section."""
    build = tempfile.mkdtemp()
    try:
        brake_fmu, wheel_fmu = brake_port.build_brake(build), master.build_wheel(build)
        log("brake port: rig against port, steps and ramp at 0.25, 0.5, 1 ms")
        rows = equivalence(fmu, brake_fmu)
        at_rest = brake_port.port_at_rest(fmu)
        log("brake port: wet anti-skid rollouts with the aircraft brake at 1 ms and 2T")
        runs = [rollout(fmu, brake_fmu, wheel_fmu, h) for h in (1e-3, 2 * at_rest["brake_port.T"])]
    finally:
        shutil.rmtree(build, ignore_errors=True)
    return section(rows, runs, at_rest)


def section(rows: list[dict[str, Any]], runs: list[dict[str, Any]], at_rest: dict[str, float]) -> str:
    steps = ["| experiment | h [ms] | steady p_brake, port/rig − 1 | overshoot rig → port [%] "
             "| rise time 10-90 % rig → port [ms] |", "|---|---:|---:|---:|---:|"]
    ramps = ["| h [ms] | p_brake at 3 s, port/rig − 1 | at 5 s | largest difference / span |", "|---:|---:|---:|---:|"]
    for r in rows:
        ms = f"{r['h'] * 1e3:g}"
        if r["name"].startswith("step"):
            steps.append(f"| {TITLES[r['name']]} | {ms} | {r['steady']:.1e} | {r['os_rig'] * 100:.2f} → "
                         f"{r['os_port'] * 100:.2f} | {r['rise_rig'] * 1e3:.2f} → {r['rise_port'] * 1e3:.2f} "
                         f"({(r['rise_port'] / r['rise_rig'] - 1) * 100:+.1f} %) |")
        else:
            ramps.append(f"| {ms} | {r['top']:.1e} | {r['end']:.1e} | {r['largest'] * 100:.3f} % |")
    verdict = limits_verdict(rows)
    worst_os = max(abs(r["os_port"] - r["os_rig"]) for r in rows if "os_rig" in r) * 100
    worst_rise = max(abs(r["rise_port"] / r["rise_rig"] - 1) for r in rows if "rise_rig" in r) * 100
    delay, zc = at_rest["brake_port.T"] * 1e3, at_rest["brake_port.Zc"] / 1e10
    return f"""## Coupling through the brake port

The valve with `load` = 2 (port): the brake line a transmission line (delay `brake_port.T` =
{delay:.3f} ms, impedance `brake_port.Zc` = {zc:.3f}e10 Pa·s/m³ for the rig's 1.5 m, 6 mm
line) ending at the hydraulic port, and a brake FMU on the far side
(`cosim/AircraftBrake.py`, pythonfmu) answering p = c − Zc·q; the master holds every input
over the step (`cosim/brake_port.py`; validation/COSIMULATION.md, "Coupling a brake through
the hydraulic port").

**Equivalence with the rig.** The brake FMU configured as the rig's actuator (one piston of
`actuator.Ag`, mass `actuator.Mg`, spring `actuator.Kg`, damping `actuator.Bg` +
`actuator.B_seal`, leakage `actuator.Cb`, the chamber `actuator.Vgb` less the line's own
volume), against the rig mode with the same master loop and the current set at every
communication point; the paper's steps at {T_STEP} s (run to {STEP_RUN:g} s) and the 40 mA ramp:

{chr(10).join(steps)}

{chr(10).join(ramps)}

{verdict} The steady pressures are the same static balance. The overshoot differs by at most
{worst_os:.2f} point and the rise time by at most {worst_rise:.1f} % (issue 20 asks for 1 point and
10 %): the brake holds the wave over the communication step, a delay of up to h on top of
the line's, so the overshoot's difference grows with h; what is left at 0.25 ms, and most
of the rise time's difference, is the transmission line against the rig's lumped segments.

**Stability with the aircraft brake.** Wet anti-skid rollouts from 70 m/s with the aircraft
brake of `cosim/AircraftBrake.py` and the transport wheel, {ROLLOUT:g} s, inputs held:

{rollout_table(runs)}

"No growth" compares the largest energy exchanged through the port, |p·q| over half-second
windows, in the run's second half with that in its first (where the brake is applied). The
volume balance is the brake's own (∫q dt less its leakage against its stored volume change);
"sampled ∫q" is the trapezoidal integral of the exchanged samples of q, which the valve's
interpolation delivers, against the brake's ∫q, over the gross volume that crossed the port.
"""


def limits_verdict(rows: list[dict[str, Any]]) -> str:
    """Which runs are outside issue 20's limits: steady value 0.5 %, overshoot 1 point, rise
    time 10 %, and (for the ramp) 0.5 % of its span anywhere."""
    outside = []
    for r in rows:
        ms = f"{r['h'] * 1e3:g} ms"
        if "os_rig" in r:
            if (abs(r["steady"]) > 5e-3 or abs(r["os_port"] - r["os_rig"]) > 1e-2
                    or abs(r["rise_port"] / r["rise_rig"] - 1) > 0.1):
                outside.append(f"{TITLES[r['name']]} at {ms}")
        elif r["largest"] > 5e-3 or max(abs(r["top"]), abs(r["end"])) > 5e-3:
            outside.append(f"{TITLES[r['name']]} at {ms}")
    if not outside:
        return "Every run is within issue 20's limits (steady 0.5 %, overshoot 1 point, rise time 10 %)."
    return (f"**Outside issue 20's limits** (steady 0.5 %, overshoot 1 point, rise time 10 %, the ramp 0.5 % of "
            f"its span): {', '.join(outside)}.")


def rollout_table(runs: list[dict[str, Any]]) -> str:
    lines = ["| h [ms] | p_brake [MPa] | stop distance [m] (speed left [m/s]) | largest window energy, "
             "first → second half [J] | volume balance (relative) | sampled ∫q | warnings |",
             "|---:|---|---:|---:|---:|---:|---:|"]
    for r in runs:
        ms = f"{r['h'] * 1e3:.3g}"
        if "failed" in r:
            lines.append(f"| {ms} | failed: {r['failed']} | | | | | |")
            continue
        lines.append(f"| {ms} | {r['p_min'] / 1e6:.2f} to {r['p_max'] / 1e6:.2f} | {r['x']:.1f} ({r['v']:.2f}) "
                     f"| {r['e_first']:.0f} → {r['e_second']:.0f} | {r['balance']:.0e} | "
                     f"{r['sampled'] * 100:.3f} % | {r['warnings']} |")
    return "\n".join(lines)

"""The paper's experiments through the packaged FMU with fmpy: 20 mA and 40 mA current
steps at t = 0.2 s and the 40 mA ramp (0 -> 40 mA over 1.5 s, hold 1.5 s, back over
1.5 s), supply 15 MPa, for the TSBPSV and the prototype valve (Zhang et al. 2021,
Table 2, Figures 8, 10, 11). Prints the key figures and, where matplotlib is
installed, writes plots to validation/figures/.

    python validation/demo.py [path/to/BrakePressureServoValve.fmu]
"""

import os
import sys

import numpy as np
from fmpy import simulate_fmu

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fmpy_inputs import input_signal  # noqa: E402
from metrics import step_figures, turning_points  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
VALVES = {1: "TSBPSV", 2: "prototype"}


# (t, current) corners, a repeated time being a step; the other inputs at their start values.
RAMP = [(0.0, 0.0), (1.5, 0.04), (3.0, 0.04), (4.5, 0.0), (5.0, 0.0)]


def step(amplitude: float, t_end: float = 3.0) -> list[tuple[float, float]]:
    return [(0.0, 0.0), (0.2, 0.0), (0.2, amplitude), (t_end, amplitude)]


def simulate(fmu: str, corners: list[tuple[float, float]], valve: int, stop_time: float) -> np.ndarray:
    return simulate_fmu(
        fmu,
        fmi_type="CoSimulation",
        input=input_signal(fmu, corners),
        start_values={"valve": valve},
        output=["current", "p_brake", "p_return", "p_pilot", "x_spool", "Q_brake"],
        stop_time=stop_time,
        output_interval=1e-3,
    )


def main() -> None:
    fmu = sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu")
    results = {}
    print(f"FMU: {fmu}\n")
    print("| experiment | valve | steady pb [MPa] | overshoot | rise 10-90 % [ms] | peak time [ms] "
          "| settling 2 % [ms] |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for amplitude in (0.02, 0.04):
        for valve, name in VALVES.items():
            r = simulate(fmu, step(amplitude), valve, 3.0)
            results[(amplitude, valve)] = r
            f = step_figures(r["time"], r["p_brake"], 0.2)
            print(f"| {amplitude * 1e3:.0f} mA step | {name} | {f['steady'] / 1e6:.3f} | {f['overshoot'] * 100:.1f} % "
                  f"| {f['rise_time'] * 1e3:.1f} | {f['peak_time'] * 1e3:.1f} | {f['settling_time'] * 1e3:.0f} |")
    print()
    print("| 40 mA ramp | valve | peak pb [MPa] | turning points rising / falling (> 0.2 % of range) |")
    print("|---|---|---:|---|")
    for valve, name in VALVES.items():
        r = simulate(fmu, RAMP, valve, 5.0)
        results[("ramp", valve)] = r
        t, pb = r["time"], r["p_brake"]
        thr = 0.002 * (pb.max() - pb.min())
        rising = turning_points(pb[(t >= 0) & (t <= 1.5)], thr)
        falling = turning_points(pb[(t >= 3.0) & (t <= 4.5)], thr)
        print(f"| 40 mA ramp | {name} | {pb.max() / 1e6:.3f} | {rising} / {falling} |")
    plot(results)


def plot(results: dict) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("\n(matplotlib not installed: no plots)")
        return
    out = os.path.join(HERE, "figures")
    os.makedirs(out, exist_ok=True)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    panels = ((0.02, "20 mA step"), (0.04, "40 mA step"), ("ramp", "40 mA ramp"))
    for ax, (key, title) in zip(axes, panels, strict=True):
        for valve, name in VALVES.items():
            r = results[(key, valve)]
            ax.plot(r["time"], r["p_brake"] / 1e6, label=name)
        ax.set_title(title)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("brake pressure [MPa]")
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    path = os.path.join(out, "demo_brake_pressure.png")
    fig.savefig(path, dpi=110)
    print(f"\nplot: {os.path.relpath(path, REPO)}")


if __name__ == "__main__":
    main()

"""The paper's experiments with the independent scipy model and with the FMU (fmpy), and
their comparison.

    .venv/bin/python validation/independent/experiments.py [--rtol 1e-10] [--fmu PATH]

With --hold the scipy model gets the input exactly as fmpy feeds it to the FMU (the value
at the start of each 1 ms step, held): this separates the ramp's input lag from the model.

Experiments (supply 15 MPa, F_load = 0, start in the equilibrium at 0 mA), both valves:
20 mA and 40 mA current steps at t = 0.2 s to t = 3 s; the 40 mA ramp 0 -> 40 mA over
1.5 s from t = 0, hold to 3 s, back to 0 at 4.5 s, run to 5 s.
"""

import argparse
import os
import sys
import time
from collections.abc import Sequence

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(1, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from fmpy_inputs import input_signal, simulate_fmu_interpolated  # noqa: E402
from model import REPO, Model, read_inputs  # noqa: E402

FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))
P_SUPPLY = read_inputs()["p_supply"]  # Pa, the start value of the input (Table 3)
DT = 1e-3  # output interval [s]
VALVES = {1: "TSBPSV", 2: "prototype"}

# (t, current) corner points; a repeated time is a step. The model is integrated piecewise
# between the corners, the current linear within each piece.
EXPERIMENTS = {
    "step20": [(0.0, 0.0), (0.2, 0.0), (0.2, 0.02), (3.0, 0.02)],
    "step40": [(0.0, 0.0), (0.2, 0.0), (0.2, 0.04), (3.0, 0.04)],
    "ramp40": [(0.0, 0.0), (1.5, 0.04), (3.0, 0.04), (4.5, 0.0), (5.0, 0.0)],
}
Corners = Sequence[tuple[float, float]]


def pieces(points: Corners) -> list[tuple[float, float, float, float]]:
    """(t0, t1, i0, i1) for every piece of positive length."""
    return [(t0, t1, i0, i1) for (t0, i0), (t1, i1) in zip(points[:-1], points[1:], strict=True) if t1 > t0]


def current_after(points: Corners, t: float) -> float:
    """The current just after time t (after a step at t)."""
    for t0, t1, i0, i1 in pieces(points):
        if t0 <= t < t1:
            return i0 + (i1 - i0) * (t - t0) / (t1 - t0)
    return points[-1][1]


def held(points: Corners) -> list[tuple[float, float]]:
    """The input as fmpy feeds it to a co-simulation FMU: the value at the start of each
    1 ms communication step, held over the step (a staircase lagging the ramp)."""
    k_end = int(round(points[-1][0] / DT))
    out = []
    for k in range(k_end):
        i = current_after(points, k * DT)
        out += [(k * DT, i), ((k + 1) * DT, i)]
    return out


def simulate_scipy(
    valve: int,
    experiment: str,
    rtol: float = 1e-10,
    atol_factor: float | None = None,
    method: str = "Radau",
    hold: bool = False,
) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, float]]:
    """The experiment with solve_ivp, piecewise between the input's corners (with
    hold=True: over every 1 ms step with the input held, as fmpy drives the FMU). Returns
    (time grid k*DT, {output: array}, stats)."""
    points = EXPERIMENTS[experiment]
    if hold:
        points = held(points)
    m = Model(valve)
    atol = (rtol if atol_factor is None else atol_factor) * m.nominal
    x0 = m.equilibrium(points[0][1], P_SUPPLY)
    t_end = points[-1][0]
    k_end = int(round(t_end / DT))
    grid = np.arange(k_end + 1) * DT
    states = np.empty((m.n, k_end + 1))
    stats = {"nfev": 0, "njev": 0, "nlu": 0}
    wall = time.perf_counter()
    x = x0
    for t0, t1, i0, i1 in pieces(points):
        slope = (i1 - i0) / (t1 - t0)

        def fun(t: float, y: np.ndarray, t0: float = t0, i0: float = i0, slope: float = slope) -> list[float]:
            return m.rhs(t, y, i0 + slope * (t - t0), P_SUPPLY)

        def jac(t: float, y: np.ndarray, t0: float = t0, i0: float = i0, slope: float = slope) -> np.ndarray:
            return m.jacobian(t, y, i0 + slope * (t - t0), P_SUPPLY)

        ka, kb = int(round(t0 / DT)), int(round(t1 / DT))
        t_eval = grid[ka : kb + 1].copy()
        t_eval[0], t_eval[-1] = t0, t1
        sol = solve_ivp(fun, (t0, t1), x, method=method, t_eval=t_eval, rtol=rtol, atol=atol, jac=jac)
        if sol.status != 0:
            raise RuntimeError(f"{VALVES[valve]} {experiment}: {sol.message}")
        states[:, ka : kb + 1] = sol.y
        x = sol.y[:, -1]
        stats["nfev"] += sol.nfev
        stats["njev"] += sol.njev
        stats["nlu"] += sol.nlu
    stats["wall"] = time.perf_counter() - wall
    out = m.outputs(states, P_SUPPLY)
    return grid, {k: np.asarray(v) for k, v in out.items()}, stats


def fmu_outputs(fmu: str = FMU) -> list[str]:
    """The names of every output in the FMU's model description."""
    from fmpy import read_model_description

    return [v.name for v in read_model_description(fmu).modelVariables if v.causality == "output"]


def simulate_fmu(
    valve: int, experiment: str, fmu: str = FMU, start_values: dict[str, float] | None = None
) -> tuple[np.ndarray, float]:
    """The experiment through the FMU with fmpy (CoSimulation, 1 ms output interval),
    recording every output of its model description. The input's derivative is set at
    every communication point (fmpy_inputs.py), so the FMU follows the ramp itself, not
    fmpy's staircase of it: the input both models see is the same."""
    points = EXPERIMENTS[experiment]
    wall = time.perf_counter()
    r = simulate_fmu_interpolated(
        fmu,
        fmi_type="CoSimulation",
        input=input_signal(fmu, points, p_supply=P_SUPPLY),
        start_values={"valve": valve, **(start_values or {})},
        output=fmu_outputs(fmu),
        stop_time=points[-1][0],
        output_interval=DT,
    )
    return r, time.perf_counter() - wall


def deviations(
    grid: np.ndarray, ref: dict[str, np.ndarray], fmu_result: np.ndarray
) -> dict[str, tuple[float, float, float]]:
    """The worst deviation of every output the scipy model computes from the FMU's, over
    every FMU output sample, as a fraction of that output's range in the scipy run:
    {name: (worst fraction, time of the worst, range)}."""
    t = fmu_result["time"]
    k = np.rint(t / DT).astype(int)
    assert np.allclose(t, k * DT, rtol=0, atol=1e-9), "FMU samples off the 1 ms grid"
    out = {}
    for name, r in ref.items():
        scale = float(np.ptp(r))
        dev = np.abs(np.asarray(fmu_result[name]) - r[k])
        j = int(np.argmax(dev))
        out[name] = (float(dev[j]) / scale, float(t[j]), scale)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--fmu", default=FMU)
    ap.add_argument("--fmu-rtol", type=float, default=None, help="solver.rtol of the FMU (default: its own)")
    ap.add_argument("--hold", action="store_true", help="scipy input held over each 1 ms step, as fmpy feeds it")
    args = ap.parse_args()
    sv = {} if args.fmu_rtol is None else {"solver.rtol": args.fmu_rtol}
    print(f"scipy Radau rtol {args.rtol:g}, atol {args.rtol:g} x nominal, input "
          f"{'held over 1 ms steps' if args.hold else 'exact'}; FMU {args.fmu} {sv}\n")
    runs = [(exp, valve) for exp in EXPERIMENTS for valve in VALVES]
    table: dict[str, list[str]] = {}
    for exp, valve in runs:
        grid, ref, st = simulate_scipy(valve, exp, rtol=args.rtol, hold=args.hold)
        r, fmu_wall = simulate_fmu(valve, exp, args.fmu, sv)
        print(f"{exp} {VALVES[valve]}: scipy {st['wall']:.1f} s ({st['nfev']} evaluations), FMU {fmu_wall:.2f} s",
              flush=True)
        for name, (w, _, rng) in deviations(grid, ref, r).items():
            table.setdefault(name, []).append(f"{w:.2e} of {rng:.3g}")
    print("\nworst |FMU - scipy| / range of the output in the run\n")
    print("| output | " + " | ".join(f"{e} {VALVES[v]}" for e, v in runs) + " |")
    print("|---|" + "---:|" * len(runs))
    for name, cells in table.items():
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

"""Wall time of the independent scipy implementation (validation/independent/model.py) on
the problems of fmu_bench, and its ratio to the FMU, at the same rtol and at equal accuracy.
Called by `cargo xtask bench`:

    .venv/bin/python bench/scipy_bench.py FMU_TIMES [--quick]

FMU_TIMES holds lines "key value" written by fmu_bench: best wall times through the C ABI
(step_1, step_3000, step_30000, ramp_slope, seconds) and the FMU's error at rtol 1e-6 on the
metric below (err_step_1, ..., Pa). solve_ivp with Radau and BDF, atol = rtol * each state's
nominal value, the model's grouped central-difference Jacobian passed as jac= (the
convention of validation/independent).

Accuracy metric: the error of a run is the largest |p_brake - p_brake_ref| [Pa] over the
1 ms output points (for the one call to 3 s: the final value; for the 0.1 ms problem: every
10th point), the reference being the same implementation at rtol 1e-10: here scipy Radau,
for the FMU the FMU (measured by fmu_bench). The equal-accuracy run is the loosest rtol of
RTOL_GRID whose error is at most the FMU's error at rtol 1e-6.

The FMU lands on every communication point; solve_ivp integrates through and interpolates
at t_eval (dense output), which is cheaper: the ratios favour scipy. Prints a Markdown
section.
"""

import os
import sys
import time
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "validation", "independent"))
from model import Model, read_inputs  # noqa: E402

P_SUPPLY = read_inputs()["p_supply"]  # Pa, the start value of the input (Table 3)
RTOL = 1e-6
RTOL_REF = 1e-10
RTOL_GRID = [1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8]
METRIC_DT = 1e-3  # the error is taken at the 1 ms output points
BDF_POINTS = 3  # BDF: at most this many grid points per problem, 1e-6 included
BDF_BUDGET = 60.0  # BDF: no further run once this many seconds are spent on a problem
Pieces = list[tuple[float, float, float, float]]  # (t0, t1, i0, i1), the current linear within each


def run(
    m: Model, x0: np.ndarray, pieces: Pieces, dt: float | None, method: str, rtol: float
) -> dict[str, Any]:
    """Integrate over (t0, t1, i0, i1) pieces (current linear within each), output every dt
    (None: only the end). Returns a dict: wall seconds, nfev, njev, nlu and p_brake at the
    metric's points (every 1 ms, one point per time, or only the end if dt is None)."""
    atol = rtol * m.nominal
    every = None if dt is None else int(round(METRIC_DT / dt))
    wall = time.perf_counter()
    x = x0
    nfev = njev = nlu = 0
    states = []
    for k, (t0, t1, i0, i1) in enumerate(pieces):
        slope = (i1 - i0) / (t1 - t0)

        def fun(t: float, y: np.ndarray, t0: float = t0, i0: float = i0, slope: float = slope) -> list[float]:
            return m.rhs(t, y, i0 + slope * (t - t0), P_SUPPLY)

        def jac(t: float, y: np.ndarray, t0: float = t0, i0: float = i0, slope: float = slope) -> np.ndarray:
            return m.jacobian(t, y, i0 + slope * (t - t0), P_SUPPLY)

        t_eval = None
        if dt is not None:
            n = int(round((t1 - t0) / dt))
            t_eval = t0 + np.arange(n + 1) * dt
            t_eval[-1] = t1
        sol = solve_ivp(fun, (t0, t1), x, method=method, t_eval=t_eval, rtol=rtol, atol=atol, jac=jac)
        if sol.status != 0:
            raise RuntimeError(sol.message)
        x = sol.y[:, -1]
        if every is not None:
            ys = sol.y[:, ::every]
            states.append(ys if k == 0 else ys[:, 1:])  # a piece's start is the last one's end
        nfev += sol.nfev
        njev += sol.njev
        nlu += sol.nlu
    wall = time.perf_counter() - wall
    y = np.hstack(states) if states else x[:, None]
    return dict(rtol=rtol, wall=wall, nfev=nfev, njev=njev, nlu=nlu, pb=np.asarray(m.outputs(y)["p_brake"], float))


def read_fmu(path: str) -> dict[str, float]:
    vals = {}
    with open(path) as f:
        for line in f:
            if line.strip():
                k, v = line.split()
                vals[k] = float(v)
    return vals


def fmt_rtol(r: float) -> str:
    return f"{r:.0e}".replace("e-0", "e-")


def fmt_ratio(r: float) -> str:
    return f"{r:.0f}" if r >= 10 else f"{r:.1f}"


class Runs:
    """The model, its initial state and the references (Radau at RTOL_REF with output every
    1 ms, each computed once; solve_ivp's steps do not depend on t_eval, so this run's final
    value is also the reference of the one call to 3 s, and its 1 ms points those of the
    0.1 ms problem)."""

    def __init__(self, quick: bool) -> None:
        self.quick = quick
        self.reps = 1 if quick else 3  # Radau: best of reps; BDF (10-20 s a run) always once
        self.m = Model(1)
        self.x0 = self.m.equilibrium(0.0, P_SUPPLY)
        self.refs: dict[str, np.ndarray] = {}

    def reference(self, pieces: Pieces) -> np.ndarray:
        key = repr(pieces)
        if key not in self.refs:
            self.refs[key] = run(self.m, self.x0, pieces, METRIC_DT, "Radau", RTOL_REF)["pb"]
        return self.refs[key]

    def error(self, r: dict[str, Any], pieces: Pieces, dt: float | None) -> float:
        ref = self.reference(pieces)
        if dt is None:
            ref = ref[-1:]
        assert r["pb"].shape == ref.shape, (r["pb"].shape, ref.shape)
        return float(np.max(np.abs(r["pb"] - ref)))

    def timed(self, pieces: Pieces, dt: float | None, method: str, rtol: float, n: int) -> dict[str, Any]:
        """The best of n runs, with its error."""
        best = None
        for _ in range(n):
            r = run(self.m, self.x0, pieces, dt, method, rtol)
            if best is None or r["wall"] < best["wall"]:
                best = r
        best["err"] = self.error(best, pieces, dt)
        return best


class Problem:
    """One problem of fmu_bench: its name, key, input pieces and output interval, with the
    FMU's time and error on it."""

    def __init__(self, name: str, key: str, pieces: Pieces, dt: float | None, fmu: dict[str, float]) -> None:
        self.name, self.key, self.pieces, self.dt = name, key, pieces, dt
        self.t_fmu, self.e_fmu = fmu.get(key), fmu.get("err_" + key)
        self.fmu_ms = f"{self.t_fmu * 1e3:.3f}" if self.t_fmu else "-"
        self.fmu_err = f"{self.e_fmu:.3g}" if self.e_fmu is not None else "-"

    def row(self, method: str, r: dict[str, Any], label: str) -> None:
        ratio = fmt_ratio(r["wall"] / self.t_fmu) if self.t_fmu else "-"
        print(
            f"| {self.name} | {method} | {fmt_rtol(r['rtol'])} {label} | {r['err']:.3g} | {r['wall'] * 1e3:.1f} | "
            f"{r['nfev']} | {r['njev']} | {r['nlu']} | {self.fmu_ms} | {self.fmu_err} | {ratio} |"
        )
        sys.stdout.flush()

    def note(self, method: str, text: str) -> None:
        print(f"| {self.name} | {method} | {text} | | | | | | {self.fmu_ms} | {self.fmu_err} | |")
        sys.stdout.flush()


def radau_equal_accuracy(
    runs: Runs, problem: Problem, base: dict[str, Any], tried: dict[float, dict[str, Any]]
) -> tuple[dict[str, Any] | None, str]:
    """Radau from the loosest rtol of the grid to the first whose error is at most the
    FMU's, timed again (best of reps) if it is not the base run."""
    chosen, why = None, ""
    for rtol in RTOL_GRID:
        r = tried.get(rtol) or runs.timed(problem.pieces, problem.dt, "Radau", rtol, 1)
        tried[rtol] = r
        if r["err"] <= problem.e_fmu:
            chosen = r
            break
    if chosen is None:
        why = f"not reached at rtol {fmt_rtol(RTOL_GRID[-1])}"
    elif chosen is not base and runs.reps > 1:
        again = runs.timed(problem.pieces, problem.dt, "Radau", chosen["rtol"], runs.reps - 1)
        if again["wall"] < chosen["wall"]:
            tried[chosen["rtol"]] = chosen = again
    return chosen, why


def bdf_equal_accuracy(
    runs: Runs, problem: Problem, base: dict[str, Any], tried: dict[float, dict[str, Any]], spent: float
) -> tuple[dict[str, Any] | None, str]:
    """BDF from RTOL towards the FMU's error, at most BDF_POINTS grid points and BDF_BUDGET
    seconds (counted from `spent`)."""
    j = RTOL_GRID.index(RTOL)
    looser = base["err"] <= problem.e_fmu
    chosen, why = (base if looser else None), ""
    order = RTOL_GRID[j - 1::-1] if looser else RTOL_GRID[j + 1:]
    for rtol in order[: BDF_POINTS - 1]:
        if time.perf_counter() - spent >= BDF_BUDGET:
            why = "not reached within budget" if chosen is None else "looser not tried (budget)"
            break
        r = runs.timed(problem.pieces, problem.dt, "BDF", rtol, 1)
        tried[rtol] = r
        if r["err"] <= problem.e_fmu:
            chosen = r
            if not looser:
                break
        elif looser:
            break
    else:
        if chosen is None:
            why = f"not reached within {BDF_POINTS} grid points"
    return chosen, why


def bench_problem(runs: Runs, problem: Problem, summary: list[str], scanned: list[tuple]) -> None:
    """Both methods on one problem at RTOL and at equal accuracy: the table's rows, a line of
    the summary, the runs by rtol."""
    scan_eq = problem.e_fmu is not None and not (runs.quick and problem.key == "step_30000")
    for method in ("Radau", "BDF"):
        tried = {}  # rtol -> run, every run of this problem and method
        spent = time.perf_counter()
        base = runs.timed(problem.pieces, problem.dt, method, RTOL, runs.reps if method == "Radau" else 1)
        tried[RTOL] = base
        problem.row(method, base, "(same rtol)")
        if problem.e_fmu is None:
            problem.note(method, "no FMU error given: same rtol only")
            continue
        if not scan_eq or (method == "BDF" and runs.quick):
            continue
        if method == "Radau":
            chosen, why = radau_equal_accuracy(runs, problem, base, tried)
        else:
            chosen, why = bdf_equal_accuracy(runs, problem, base, tried, spent)
        if chosen is not None:
            problem.row(method, chosen, "(equal accuracy)" + (f", {why}" if why else ""))
        else:
            problem.note(method, why)
        scanned.append((problem.name, method, sorted(tried.values(), key=lambda r: -r["rtol"])))
        if method == "Radau":
            if chosen is not None and problem.t_fmu:
                summary.append(
                    f"- {problem.name}: Radau at rtol {fmt_rtol(chosen['rtol'])} (error {chosen['err']:.3g} Pa ≤ "
                    f"the FMU's {problem.e_fmu:.3g} Pa) takes {chosen['wall'] * 1e3:.1f} ms, "
                    f"{fmt_ratio(chosen['wall'] / problem.t_fmu)} × the FMU."
                )
            else:
                summary.append(f"- {problem.name}: Radau {why or 'no FMU time'}.")
    if problem.e_fmu is None:
        summary.append(f"- {problem.name}: no FMU error given, compared at the same rtol only.")
    elif not scan_eq:
        summary.append(f"- {problem.name}: no equal-accuracy scan in quick mode.")


def print_intro(runs: Runs, rtol_chk: float, d_ref: float, d_ref_end: float) -> None:
    """The section's heading, how it measures, and the table's header."""
    print(f"## The independent scipy implementation (solve_ivp, atol = rtol × nominal, jac= its grouped FD Jacobian), "
          f"at rtol {fmt_rtol(RTOL)} and at equal accuracy\n")
    print(
        "Accuracy metric: the error of a run is the largest |p_brake − p_brake_ref| in Pa over the 1 ms output points "
        "(one call to 3 s: the final value only; the 0.1 ms problem: every 10th point), with the reference the same "
        f"implementation at rtol {fmt_rtol(RTOL_REF)} on the same problem: scipy Radau for scipy, the FMU for the FMU "
        f"(FMU error = the FMU's at rtol {fmt_rtol(RTOL)}). "
        f"The scipy reference is converged: on the 1 ms step problem it differs from Radau at rtol "
        f"{fmt_rtol(rtol_chk)} by {d_ref:.2g} Pa at most ({d_ref_end:.2g} Pa at t = 3 s). Each problem is run at "
        f"rtol {fmt_rtol(RTOL)} and at the loosest rtol of the grid "
        f"{', '.join(fmt_rtol(r) for r in RTOL_GRID)} whose error is at most the FMU's (Radau scans from the loosest; "
        f"BDF, one run of 10-20 s, tries at most {BDF_POINTS} grid points from {fmt_rtol(RTOL)} and stops once "
        f"{BDF_BUDGET:.0f} s are spent on a problem). "
        f"Radau: best of {runs.reps} runs; BDF: one run. The FMU time is section 1's C ABI time for the same problem "
        "(step at t = 0; the ramp with its slope set). scipy interpolates at the output points instead of landing on "
        "them, which favours it."
        + (" Quick mode: no BDF equal-accuracy scan, none for the 0.1 ms problem." if runs.quick else "")
        + "\n"
    )
    print("| problem | method | rtol | p_brake error [Pa] | wall [ms] | RHS | Jacobians | LU | FMU [ms] "
          "| FMU error [Pa] | scipy / FMU |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    sys.stdout.flush()


def main() -> None:
    fmu = read_fmu(sys.argv[1])
    runs = Runs("--quick" in sys.argv)
    step = [(0.0, 3.0, 0.04, 0.04)]
    ramp = [(0.0, 1.5, 0.0, 0.04), (1.5, 3.0, 0.04, 0.04), (3.0, 4.5, 0.04, 0.0)]
    problems = [
        Problem("40 mA step, one call to 3 s", "step_1", step, None, fmu),
        Problem("40 mA step, output every 1 ms", "step_3000", step, 1e-3, fmu),
        Problem("40 mA step, output every 0.1 ms", "step_30000", step, 1e-4, fmu),
        Problem("40 mA ramp, output every 1 ms", "ramp_slope", ramp, 1e-3, fmu),
    ]
    t_script = time.perf_counter()
    ref_step = runs.reference(step)
    runs.reference(ramp)
    # Is the reference converged? Compare it with one a decade tighter (looser in --quick).
    rtol_chk = RTOL_REF / 10 if not runs.quick else RTOL_REF * 10
    chk = run(runs.m, runs.x0, step, METRIC_DT, "Radau", rtol_chk)
    d_ref = float(np.max(np.abs(chk["pb"] - ref_step)))
    d_ref_end = abs(float(chk["pb"][-1] - ref_step[-1]))
    print_intro(runs, rtol_chk, d_ref, d_ref_end)
    summary, scanned = [], []
    for problem in problems:
        bench_problem(runs, problem, summary, scanned)
    print()
    if summary:
        print("Equal accuracy, Radau:\n")
        print("\n".join(summary) + "\n")
    if scanned:
        print("p_brake error [Pa] of every run, by rtol:\n")
        for name, method, rs in scanned:
            print(f"- {name}, {method}: " + ", ".join(f"{fmt_rtol(r['rtol'])}: {r['err']:.3g}" for r in rs))
        print()
    print(f"(scipy section: {time.perf_counter() - t_script:.0f} s)\n")


if __name__ == "__main__":
    main()

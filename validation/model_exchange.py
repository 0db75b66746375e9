"""The FMU's two interfaces side by side: fmpy's Model Exchange with CVode (the importer
integrates) against co-simulation (the FMU's own Radau IIA integrates), on the paper's
experiments, with what each costs.

`simulate_model_exchange` runs fmpy's simulate_fmu with fmi_type="ModelExchange" and
counts CVode's work (steps, right-hand sides, Jacobians: fmpy gives CVode no Jacobian, so
each is `nx` more right-hand sides by finite differences) through the SUNDIALS library
fmpy loads. `python validation/model_exchange.py [FMU [OUT.md]]` prints the comparison as Markdown,
with this machine's wall times, and writes OUT.md without them (so that a run on another
machine leaves it as it is); `cargo xtask validate` writes validation/INTERFACES.md.
"""

from __future__ import annotations

import contextlib
import ctypes
import gc
import os
import sys
import time
from collections.abc import Iterator

import fmpy.sundials
import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.sundials.libraries import sundials_cvode

from fmpy_inputs import input_signal

HERE = os.path.dirname(os.path.abspath(__file__))
FMU = os.path.join(HERE, "..", "target", "fmu", "BrakePressureServoValve.fmu")
T_STEP = 0.2  # s, time of the current step (paper, Figure 8a/b)
RTOL = 1e-6  # the model description's default tolerance


# CVodeReInit sets the integrator's counters back to zero, not the linear solver's.
INTEGRATOR_COUNTERS = (
    ("steps", "CVodeGetNumSteps"),
    ("rhs", "CVodeGetNumRhsEvals"),
    ("error_test_failures", "CVodeGetNumErrTestFails"),
)
LINEAR_SOLVER_COUNTERS = (
    ("jacobians", "CVodeGetNumJacEvals"),
    ("jacobian_rhs", "CVodeGetNumLinRhsEvals"),
)


def cvode_counters(cvode_mem: ctypes.c_void_p, counters: tuple[tuple[str, str], ...]) -> dict[str, int]:
    """CVode's work counters (the integrator's: since its last (re)initialization)."""
    out = {}
    for key, name in counters:
        value = ctypes.c_long(0)
        getattr(sundials_cvode, name)(ctypes.c_void_p(cvode_mem), ctypes.byref(value))
        out[key] = value.value
    return out


@contextlib.contextmanager
def counted_cvode(totals: dict[str, int]) -> Iterator[None]:
    """fmpy's CVodeSolver, counting its work into `totals` across re-initializations
    (fmpy re-initializes CVode after every input event)."""
    base = fmpy.sundials.CVodeSolver

    class Counted(base):  # type: ignore[misc, valid-type]
        def _add(self) -> None:
            for key, value in cvode_counters(self.cvode_mem, INTEGRATOR_COUNTERS).items():
                totals[key] = totals.get(key, 0) + value

        def reset(self, t: float) -> None:
            self._add()
            super().reset(t)

        def __del__(self) -> None:
            self._add()
            totals.update(cvode_counters(self.cvode_mem, LINEAR_SOLVER_COUNTERS))
            super().__del__()

    fmpy.sundials.CVodeSolver = Counted
    try:
        yield
    finally:
        fmpy.sundials.CVodeSolver = base


Corners = list[tuple[float, float]]  # (t, current), a repeated time being a step


def experiments() -> dict[str, tuple[Corners, float]]:
    """The paper's step and ramp experiments: name -> (current corners, stop time); the other
    inputs at their start values (fmpy_inputs.input_signal)."""
    steps = {
        f"{ma} mA step": ([(0.0, 0.0), (T_STEP, 0.0), (T_STEP, ma * 1e-3), (1.5, ma * 1e-3)], 1.5) for ma in (20, 40)
    }
    ramp = [(0.0, 0.0), (1.5, 0.04), (3.0, 0.04), (4.5, 0.0)]
    return {**steps, "40 mA ramp": (ramp, 4.5)}


def simulate(
    fmu: str, kind: str, corners: Corners, stop_time: float, valve: int, outputs: list[str]
) -> tuple[np.ndarray, dict[str, float]]:
    """One run through fmpy at 1 ms samples over the current's corners; its result and what it cost."""
    totals: dict[str, int] = {}
    extra = {"solver": "CVode", "relative_tolerance": RTOL} if kind == "ModelExchange" else {}
    start = time.perf_counter()
    with counted_cvode(totals) if kind == "ModelExchange" else contextlib.nullcontext():
        result = simulate_fmu(
            fmu,
            fmi_type=kind,
            input=input_signal(fmu, corners),
            start_values={"valve": valve},
            output=outputs,
            stop_time=stop_time,
            output_interval=1e-3,
            **extra,
        )
    gc.collect()  # the solver's counters are read when it is freed
    return result, {"wall": time.perf_counter() - start, **totals}


def samples(result: np.ndarray, name: str) -> dict[float, float]:
    """Value at each sample time (the last one recorded there: after an input event)."""
    return {round(float(t), 9): float(v) for t, v in zip(result["time"], result[name], strict=True)}


def deviation(a: np.ndarray, b: np.ndarray, name: str) -> tuple[float, float, int]:
    """Largest |a - b| over the samples both have, as a fraction of a's range; where; how
    many samples."""
    sa, sb = samples(a, name), samples(b, name)
    common = sorted(set(sa) & set(sb))
    span = float(np.ptp(a[name]))
    worst = max(common, key=lambda t: abs(sa[t] - sb[t]))
    return abs(sa[worst] - sb[worst]) / span, worst, len(common)


def comparison(fmu: str = FMU) -> list[dict[str, object]]:
    """Both interfaces on every experiment and both valves."""
    nx = read_model_description(fmu).numberOfContinuousStates
    rows = []
    for name, (inp, stop_time) in experiments().items():
        for valve, label in ((1, "TSBPSV"), (2, "prototype")):
            cs, cs_cost = simulate(fmu, "CoSimulation", inp, stop_time, valve, ["p_brake"])
            me, me_cost = simulate(fmu, "ModelExchange", inp, stop_time, valve, ["p_brake"])
            dev, worst, n = deviation(cs, me, "p_brake")
            rows.append(
                {"experiment": name, "valve": label, "deviation": dev, "at": worst, "samples": n, "nx": nx,
                 "cs_wall": cs_cost["wall"], **{f"me_{k}": v for k, v in me_cost.items()}}
            )
    return rows


def markdown(rows: list[dict[str, object]], walls: bool = False) -> str:
    """The comparison as a Markdown table; with this machine's wall times if `walls` (not in
    the tracked document, which a run on another machine would rewrite)."""
    wall = " ME wall [s] | CS wall [s] |" if walls else ""
    lines = [
        "| experiment | valve | max \\|ME − CS\\| / range (at) | CVode steps | RHS (of them for Jacobians) | "
        "Jacobians |" + wall,
        "|---|---|---:|---:|---:|---:|" + ("---:|---:|" if walls else ""),
    ]
    for r in rows:
        times = f" {r['me_wall']:.2f} | {r['cs_wall']:.2f} |" if walls else ""
        lines.append(
            f"| {r['experiment']} | {r['valve']} | {r['deviation']:.1e} ({r['at']:.3f} s) | {r['me_steps']} | "
            f"{r['me_rhs'] + r['me_jacobian_rhs']} ({r['me_jacobian_rhs']}) | {r['me_jacobians']} |" + times
        )
    return "\n".join(lines) + "\n"


def max_order_two(fmu: str = FMU) -> dict[str, float]:
    """CVode's work on the 40 mA step (TSBPSV) with BDF limited to order 2 (A-stable)."""
    base = fmpy.sundials.CVodeSolver

    class OrderTwo(base):  # type: ignore[misc, valid-type]
        def __init__(self, *args: object, **kwargs: object) -> None:
            super().__init__(*args, **kwargs)
            sundials_cvode.CVodeSetMaxOrd(ctypes.c_void_p(self.cvode_mem), 2)

    fmpy.sundials.CVodeSolver = OrderTwo
    try:
        inp, stop_time = experiments()["40 mA step"]
        _, cost = simulate(fmu, "ModelExchange", inp, stop_time, 1, ["p_brake"])
    finally:
        fmpy.sundials.CVodeSolver = base
    return cost


def document(rows: list[dict[str, object]], order_two: dict[str, float]) -> str:
    """validation/INTERFACES.md."""
    step = next(r for r in rows if r["experiment"] == "40 mA step" and r["valve"] == "TSBPSV")
    return f"""# Co-simulation and Model Exchange compared

Generated by `validation/model_exchange.py` (`cargo xtask validate`): the same FMU through
fmpy, once as co-simulation (the FMU's Radau IIA integrates, 1 ms communication steps, inputs
held over each step) and once as Model Exchange (fmpy's CVode, BDF with a finite-difference
Jacobian, relative tolerance {RTOL:g}, absolute tolerances from the states' nominal values, the
same 1 ms samples, inputs held the same way). The deviation is the largest difference of the
brake pressure at a common sample, as a fraction of its range in the co-simulation. CVode's
counters come from the SUNDIALS library fmpy loads; its right-hand sides for the Jacobian are
{step["nx"]} per Jacobian (one per declared continuous state). The counters are the same on
every machine; the wall times are not, and `python validation/model_exchange.py` prints them
beside the table (on the 2-core development machine, fmpy's Python loop included: 0.7-0.9 s
for a step through Model Exchange, 4.3-4.5 s for the ramp; 0.08-0.22 s through co-simulation).

{markdown(rows)}
What the importer's solver pays: CVode takes {step["me_steps"]} steps for the 40 mA step over
1.5 s, where the FMU's own Radau IIA takes 1402 accepted and 143 rejected steps for the same
step over 3 s (validation/BENCHMARKS.md), and CVode keeps a step of about 4e-5 s even at steady
state. BDF of order 3 to 5 is not A-stable: the
lightly damped fast modes of the lines and the relief valve lie close to the imaginary axis,
where those orders are unstable for larger steps, so CVode's error and stability control holds
the step down. Limited to order 2 (A-stable; `CVodeSetMaxOrd`), the same run takes
{order_two["steps"]} steps and {order_two["rhs"] + order_two["jacobian_rhs"]} right-hand sides
instead of {step["me_steps"]} and {step["me_rhs"] + step["me_jacobian_rhs"]} (and 0.30 s instead
of 0.77 s on the development machine).

Which to use: co-simulation where the tool allows it (fmpy, a co-simulation master, SSP): the
FMU integrates with a method suited to this stiff, oscillatory system, carries its Jacobian
across communication points, and needs no solver settings. Model Exchange where the valve
must sit inside one equation system with the importer's own model (its brake line or wheel
integrated by the same solver, with no communication-step delay in the loop), or where the
tool imports nothing else; then prefer an A-stable or L-stable method (Radau IIA, BDF limited
to order 2, an implicit Runge-Kutta) and give it the directional derivatives
(`fmi2GetDirectionalDerivative` of the derivatives with respect to the states) for its Newton
iteration. The FMU has no event indicators: every non-smooth point of the physics is
regularised below the tolerance (validation/MODEL.md), so a variable-step solver steps
through them.
"""


if __name__ == "__main__":
    fmu = sys.argv[1] if len(sys.argv) > 1 else FMU
    rows = comparison(fmu)
    if len(sys.argv) > 2:
        with open(sys.argv[2], "w", encoding="utf-8") as f:
            f.write(document(rows, max_order_two(fmu)))
    print(markdown(rows, walls=True), end="")

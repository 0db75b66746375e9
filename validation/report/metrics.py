"""What the validation report measures in the runs of report/experiments.py: the figures of
the static characteristic, of the steps and of the ramp, of the frequency response, of the
feedback-area sweep and the influence of each parameter. The step-response figures
themselves are validation/metrics.py's.
"""

from typing import Any

import numpy as np

from metrics import (
    best_line,
    first_crossing,
    onset,
    side_oscillations,
    steady_state_error,
    step_figures,
    turning_point_indices,
)
from report.experiments import F_LINEARISATION, linear_response
from rig import DT, T_STEP

RAMP_SIDES = [(0.0, 1.5), (3.0, 4.5)]  # s, the rising and the falling side of the 40 mA ramp


def value_at(result: np.ndarray, t: float) -> np.void:
    """The sample of a 1 ms result at time t."""
    i = int(round(t / DT))
    assert abs(result["time"][i] - t) < 1e-9
    return result[i]


# --- static characteristic ------------------------------------------------------------------


def static_figures(current: np.ndarray, p: np.ndarray) -> dict[str, float]:
    """Floor (p at -40 mA), rated rise, best line over 5 ... 40 mA and its linearity,
    threshold, onset, dip below the floor, pressure at 0 mA and at 40 mA."""
    floor = p[0]  # -40 mA: brake port open to return
    rated = p[-1] - floor
    lin = current >= 5e-3 - 1e-12
    slope, intercept, dev = best_line(current[lin], p[lin])
    return {
        "floor": floor, "p40": p[-1], "rated": rated, "slope": slope, "intercept": intercept,
        "linearity": dev / rated, "threshold": (floor - intercept) / slope,
        "onset": onset(current, p, floor, 0.01 * rated), "dip": floor - p.min(),
        "p0": p[np.argmin(np.abs(current))],
    }  # fmt: skip


# --- the paper's experiments -------------------------------------------------------------------


def step_metrics(result: np.ndarray, static_p: float) -> dict[str, Any]:
    """The step figures of p_brake, with the static pressure at the final current, the
    steady-state error against it, the peak, the overshoot in Pa and the largest spool
    opening."""
    f = step_figures(result["time"], result["p_brake"], T_STEP, interpolate=True)
    f["static"] = static_p
    f["sse"] = steady_state_error(f["steady"], static_p)
    f["peak"] = f["steady"] * (1 + f["overshoot"])
    f["abs_overshoot"] = f["peak"] - f["steady"]
    f["opening"] = float(np.max(result["x_spool"]))
    return f


def ramp_metrics(
    r: np.ndarray, fine_i: np.ndarray, fine: np.ndarray, slope: float, statics: tuple[float, float]
) -> dict[str, Any]:
    """The 40 mA ramp against the static characteristic `fine` (p_brake over the currents
    `fine_i`, best-line `slope`): turning points per side, deviation from the static
    characteristic, hysteresis, the pressures at 3 s and 5 s against the equilibria at 40 mA
    and 0 mA (`statics`)."""
    t, pb, cur = r["time"], r["p_brake"], r["current"]
    rng = pb.max() - pb.min()
    err = pb - np.interp(cur, fine_i, fine)
    rise, fall = (t >= 0) & (t <= 1.5), (t >= 3.0) & (t <= 4.5)
    linear = (cur >= 5e-3) & (cur <= 38e-3)
    k_rise = np.flatnonzero(rise)[np.argmax(np.abs(err[rise]))]
    k_fall = np.flatnonzero(fall)[np.argmax(np.abs(err[fall]))]
    fine_tp = [
        t[(t >= a) & (t <= b)][k]
        for (a, b) in RAMP_SIDES
        for k in turning_point_indices(pb[(t >= a) & (t <= b)], 2e-4 * rng)
    ]
    grid = np.linspace(5e-3, 38e-3, 331)
    p_up = np.interp(grid, cur[rise], pb[rise])
    order = np.argsort(cur[fall])
    p_down = np.interp(grid, cur[fall][order], pb[fall][order])
    static40, static0 = statics
    hold = value_at(r, 3.0)["p_brake"]
    return {
        "range": rng, "peak": pb.max(),
        "osc": side_oscillations(t, pb, RAMP_SIDES, 2e-3 * rng),
        "osc_fine": side_oscillations(t, pb, RAMP_SIDES, 2e-4 * rng),
        "fine_tp": [(tt, float(np.interp(tt, t, cur))) for tt in fine_tp],
        "err_rise_lin": float(np.max(np.abs(err[rise & linear]))),
        "err_fall_lin": float(np.max(np.abs(err[fall & linear]))),
        "err_rise": (err[k_rise], cur[k_rise]), "err_fall": (err[k_fall], cur[k_fall]),
        "hysteresis": float(np.max(np.abs(p_up - p_down))), "err": err,
        "rate": 0.04 / 1.5 * slope,
        "hold": hold, "static40": static40, "end": pb[-1], "static0": static0,
        "sse_hold": steady_state_error(hold, static40),
    }  # fmt: skip


# --- frequency response ------------------------------------------------------------------------


def frequency_metrics(entry: dict[str, Any]) -> None:
    """Adds to a valve's frequency-response entry (report/experiments.frequency_runs) the
    linearisation's -3 dB and -90° frequencies, its resonances and lowest modes, and each
    sweep's largest difference to it."""
    f_lin, db, ph = F_LINEARISATION, entry["db"], entry["phase"]
    entry["bw"] = first_crossing(f_lin, db, -3.0)
    entry["f90"] = first_crossing(f_lin, ph, -90.0)
    entry["peak_db"] = float(db[f_lin < 60].max())
    entry["peak_f"] = float(f_lin[f_lin < 60][np.argmax(db[f_lin < 60])])
    eigenvalues = entry["lin"].eigenvalues()
    entry["modes"] = sorted((abs(e.imag) / 2 / np.pi, -e.real / abs(e)) for e in eigenvalues if e.imag > 0)
    hi = (f_lin > 60) & (f_lin < 200)
    entry["res2_db"], entry["res2_f"] = float(db[hi].max()), float(f_lin[hi][np.argmax(db[hi])])
    for s in entry["sweeps"].values():
        s["ddb"] = np.max(np.abs(s["db"] - s["lin_db"]))
        s["dph"] = np.max(np.abs(s["phase"] - s["lin_ph"]))


# --- feedback area A2 ----------------------------------------------------------------------------


def a2_metrics(row: dict[str, Any], spool: dict[str, float], p_supply: float) -> None:
    """Adds to a case of the A2 sweep the pressure of Eq 18 at 40 mA (spool at null), whether
    the valve regulates at 40 mA and at 20 mA (below 98 % of the supply, the spool off its
    stops) and, where it regulates at 20 mA, the linearisation's bandwidth, -90° frequency
    and resonance peak."""
    if "error" in row:
        return
    eq, eq20, x_max = row["eq40"], row["eq20"], spool["x_max"]
    row["eq18"] = (
        eq["p_return"] + (spool["A1"] * eq["p_pilot"] - spool["K"] * spool["x_v0"]) / row["A2"]
        if row["factor"] > 0
        else None
    )
    row["regulates40"] = eq["p_brake"] < 0.98 * p_supply and abs(eq["x_spool"]) < 0.95 * x_max
    row["regulates20"] = eq20["p_brake"] < 0.98 * p_supply and abs(eq20["x_spool"]) < 0.95 * x_max
    if "lin" not in row:
        return
    row["g0"], db, ph = linear_response(row["lin"])
    if row["regulates20"]:
        row["bw"] = first_crossing(F_LINEARISATION, db, -3.0)
        row["f90"] = first_crossing(F_LINEARISATION, ph, -90.0)
        row["peak_db"] = float(db[F_LINEARISATION < 60].max())


def smallest_regulating_a2(nominal: dict[str, Any], spool: dict[str, float], p_supply: float) -> float:
    """Eq 18 at the supply pressure: the smallest area that still regulates at 40 mA, with
    the pilot and return pressures of the nominal case."""
    eq = nominal["eq40"]
    return (spool["A1"] * eq["p_pilot"] - spool["K"] * spool["x_v0"]) / (p_supply - eq["p_return"])


# --- sensitivity ---------------------------------------------------------------------------------


def influence(cases: dict[float, Any], nominal: dict[str, Any]) -> float | None:
    """The largest relative change of the steady pressure, the overshoot or the rise time
    over the cases the FMU ran (None if it refused every one)."""
    changes = []
    for f in cases.values():
        if isinstance(f, dict):
            changes += [
                abs(f["steady"] / nominal["steady"] - 1),
                abs(f["overshoot"] / nominal["overshoot"] - 1),
                abs(f["rise_time"] / nominal["rise_time"] - 1),
            ]
    return max(changes) if changes else None


def ranked(parameters: list[dict], results: dict, valve: int) -> list[dict]:
    """The parameters by decreasing influence on the valve's 40 mA step."""
    return sorted(parameters, key=lambda p: -(results[(valve, p["name"])]["influence"] or 0))


def worst_column(worst: dict[str, float]) -> str:
    """The column with the largest deviation."""
    return max(worst, key=worst.get)

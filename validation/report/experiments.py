"""The runs of the validation report through the packaged FMU (one `Rig`): equilibria of the
static characteristic, the paper's experiments and their reference CSVs, the step sizes, the
linearisation and sine sweeps, the feedback-area sweep, the sensitivity runs and the probes
of the regression tolerance. Each returns the raw results; report/metrics.py measures them.
"""

import os
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import brentq

from metrics import first_crossing, step_figures
from rig import (
    EXPERIMENTS,
    OUTPUTS,
    REFERENCE,
    STATIC_CURRENTS,
    STATIC_OUTPUTS,
    STATIC_SUPPLIES,
    T_STEP,
    TITLES,
    VALVES,
    FmuRefused,
    Linear,
    Rig,
    interface_parameters,
    reference_times,
    rows_at,
    write_csv,
)

Log = Callable[[str], None]

BIAS = 0.02  # A, operating point of the frequency response
AMPLITUDES = (0.5e-3, 0.02e-3)  # A, sine amplitudes of the sweeps
STEP_SIZES = (0.01, 0.02, 0.03, 0.04)  # A: the step sizes of the overshoot targets (MODEL.md)
F_LINEARISATION = np.geomspace(0.5, 500, 700)  # Hz, where the linearisation is evaluated
F_SWEEP = np.geomspace(1, 300, 22)  # Hz, the sine sweeps' frequencies
A2_FACTORS = (0.0, 0.1, 0.25, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.25, 1.5, 1.75, 2.0)
SENSITIVITY_FACTORS = (0.5, 1.5)
NUMERICAL = ("solver.rtol", "solver.max_steps", "brake_line.segments", "return_line.segments")
FINE_CURRENTS = np.round(np.arange(0, 40.05, 0.1) * 1e-3, 6)  # A, the ramp's static characteristic


# --- static characteristic ------------------------------------------------------------------


def static_equilibria(rig: Rig, log: Log) -> tuple[dict, list]:
    """{(valve, supply): {output: array over STATIC_CURRENTS}} and the (valve, supply,
    current) points at which the FMU found no initial equilibrium (run to steady state)."""
    log("static characteristic: equilibria -40 ... +40 mA, supply 10 / 15 / 21 MPa, both valves")
    data, fallback = {}, []
    for valve in VALVES:
        for ps in STATIC_SUPPLIES:
            cols = {o: [] for o in STATIC_OUTPUTS}
            for i in STATIC_CURRENTS:
                values, how = rig.equilibrium(valve, i, ps, outputs=STATIC_OUTPUTS)
                if how != "initial":
                    fallback.append((valve, ps, i))
                for o in STATIC_OUTPUTS:
                    cols[o].append(values[o])
            data[(valve, ps)] = {o: np.array(v) for o, v in cols.items()}
    return data, fallback


def write_static_reference(data: dict) -> None:
    """validation/reference/static_characteristic.csv: a row per valve, supply and current."""
    columns = ["valve", "p_supply", "current", *STATIC_OUTPUTS]
    rows = {c: [] for c in columns}
    for (valve, ps), d in data.items():
        rows["valve"] += [valve] * len(STATIC_CURRENTS)
        rows["p_supply"] += [ps] * len(STATIC_CURRENTS)
        rows["current"] += list(STATIC_CURRENTS)
        for o in STATIC_OUTPUTS:
            rows[o] += list(d[o])
    write_csv(os.path.join(REFERENCE, "static_characteristic.csv"), columns, rows, digits=8)


def fine_characteristic(rig: Rig) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """p_brake of the equilibria over 0 ... 40 mA in 0.1 mA, per valve, at the start supply
    (what the ramp is compared with)."""
    return FINE_CURRENTS, {
        valve: np.array([rig.equilibrium(valve, c)[0]["p_brake"] for c in FINE_CURRENTS]) for valve in VALVES
    }


# --- the paper's experiments -------------------------------------------------------------------


def paper_runs(rig: Rig, log: Log) -> tuple[dict, dict]:
    """Every experiment for both valves, {(name, valve): result}, and its integration error
    {(name, valve): {column: largest |difference| to solver.rtol 1e-9, of scale}} at the
    reference samples; writes each reference CSV."""
    runs, accuracy = {}, {}
    for name in EXPERIMENTS:
        for valve in VALVES:
            log(f"{TITLES[name]}, {VALVES[valve]}")
            r = rig.experiment(name, valve)
            runs[(name, valve)] = r
            fine = rig.experiment(name, valve, params={"solver.rtol": 1e-9})
            idx = rows_at(r, reference_times(name))
            worst = {}
            for c in OUTPUTS[1:]:
                scale = np.max(np.abs(r[c][idx]))
                worst[c] = float(np.max(np.abs(r[c][idx] - fine[c][idx])) / scale)
            accuracy[(name, valve)] = worst
            cols = ["time", *OUTPUTS]
            write_csv(
                os.path.join(REFERENCE, f"{name}_{VALVES[valve]}.csv"), cols, {c: r[c][idx] for c in cols}, digits=8
            )
    return runs, accuracy


def step_statics(rig: Rig) -> dict[tuple[str, int], float]:
    """p_brake of the equilibrium at each step's final current, {(name, valve): Pa}."""
    return {
        (name, valve): rig.equilibrium(valve, EXPERIMENTS[name][0][-1][1])[0]["p_brake"]
        for name in ("step_20mA", "step_40mA")
        for valve in VALVES
    }


def ramp_statics(rig: Rig) -> dict[int, tuple[float, float]]:
    """p_brake of the equilibria at 40 mA and at 0 mA, {valve: (Pa, Pa)}."""
    return {valve: (rig.equilibrium(valve, 0.04)[0]["p_brake"], rig.equilibrium(valve, 0.0)[0]["p_brake"])
            for valve in VALVES}


def step_sizes(rig: Rig, log: Log) -> dict[tuple[float, int], dict]:
    """Overshoot and largest spool opening of the steps 0 -> i at T_STEP for every valve and
    step size, run to 1.5 s (settled well before)."""
    sizes = {}
    for i in STEP_SIZES:
        for valve in VALVES:
            log(f"{i * 1e3:.0f} mA step, {VALVES[valve]}")
            r = rig.simulate([(0.0, 0.0), (T_STEP, 0.0), (T_STEP, i), (1.5, i)], 1.5, valve)
            f = step_figures(r["time"], r["p_brake"], T_STEP, interpolate=True)
            opening = float(np.max(r["x_spool"]))
            sizes[(i, valve)] = {"overshoot": f["overshoot"], "steady": f["steady"], "opening": opening}
    return sizes


# --- frequency response ------------------------------------------------------------------------


def linear_response(lin: Linear) -> tuple[float, np.ndarray, np.ndarray]:
    """Static gain and the gain [dB] and unwrapped phase [deg] relative to it over
    F_LINEARISATION."""
    g0 = lin.static_gain()
    g = lin.response(F_LINEARISATION) / g0
    return g0, 20 * np.log10(np.abs(g)), np.degrees(np.unwrap(np.angle(g)))


class SineSweep:
    """Sine responses of one valve around BIAS, relative to the linearisation's static gain,
    the phase unwrapped to the linearisation's."""

    def __init__(self, rig: Rig, valve: int, g0: float, phase: np.ndarray, settle: float) -> None:
        self.rig, self.valve, self.g0, self.phase, self.settle = rig, valve, g0, phase, settle

    def lin_phase(self, f: float) -> float:
        return float(np.interp(np.log(f), np.log(F_LINEARISATION), self.phase))

    def point(self, f: float, amp: float) -> tuple[float, float, float, float]:
        """Gain [dB], phase [deg], harmonic residual and spool amplitude [m] at f."""
        cycles = max(4, int(np.ceil(0.2 * f)))
        gs, resid, x_amp = self.rig.sine_response(self.valve, BIAS, amp, f, self.settle, cycles)
        gs = gs / self.g0
        p = np.degrees(np.angle(gs))
        p += 360 * np.round((self.lin_phase(f) - p) / 360)
        return 20 * np.log10(abs(gs)), p, resid, x_amp

    def crossing(self, amp: float, values: np.ndarray, level: float, index: int) -> float | None:
        """Where the sweep itself crosses `level` (root finding between the grid points
        around the first crossing on F_SWEEP); None if it does not."""
        x = first_crossing(F_SWEEP, values, level)
        if x is None:
            return None
        k = int(np.searchsorted(F_SWEEP, x)) - 1
        return brentq(lambda f: self.point(f, amp)[index] - level, F_SWEEP[k], F_SWEEP[k + 1], xtol=1e-3, rtol=1e-4)

    def run(self, amp: float) -> dict[str, Any]:
        pts = [self.point(f, amp) for f in F_SWEEP]
        sdb = np.array([p[0] for p in pts])
        sph = np.array([p[1] for p in pts])
        return {
            "db": sdb, "phase": sph, "resid": np.array([p[2] for p in pts]), "x_amp": np.array([p[3] for p in pts]),
            "bw": self.crossing(amp, sdb, -3.0, 0), "f90": self.crossing(amp, sph, -90.0, 1),
        }


def frequency_runs(rig: Rig, log: Log) -> dict[int, dict[str, Any]]:
    """Per valve: the linearisation at BIAS (its response over F_LINEARISATION) and the
    sine sweeps at each of AMPLITUDES over F_SWEEP."""
    out = {}
    for valve, name in VALVES.items():
        lin = rig.linearise(valve, BIAS)
        g0, db, ph = linear_response(lin)
        slowest = float(np.min(np.abs(lin.eigenvalues().real)))
        settle = max(0.2, 10.0 / slowest)
        sweep = SineSweep(rig, valve, g0, ph, settle)
        entry = {"lin": lin, "g0": g0, "db": db, "phase": ph, "settle": settle, "sweeps": {}}
        exact = lin.response(F_SWEEP) / g0
        lin_db, lin_ph = 20 * np.log10(np.abs(exact)), np.array([sweep.lin_phase(f) for f in F_SWEEP])
        for amp in AMPLITUDES:
            log(f"frequency response {name}: sine sweep ±{amp * 1e3:g} mA around {BIAS * 1e3:.0f} mA, "
                f"{len(F_SWEEP)} frequencies")
            entry["sweeps"][amp] = {**sweep.run(amp), "lin_db": lin_db, "lin_ph": lin_ph}
        out[valve] = entry
    return out


# --- feedback area A2 ----------------------------------------------------------------------------


def a2_case(rig: Rig, a2: float, factor: float) -> dict[str, Any]:
    """The TSBPSV with spool.A2 = factor * a2: the steps, the equilibria at 40 mA and at
    BIAS, the linearisation at BIAS (or the FMU's message where it refuses)."""
    params = {"spool.A2": factor * a2}
    row = {"factor": factor, "A2": factor * a2}
    try:
        for name in ("step_20mA", "step_40mA"):
            r = rig.experiment(name, 1, params, outputs=["p_brake", "x_spool"])
            row[name] = r
            row[name + "_fig"] = step_figures(r["time"], r["p_brake"], T_STEP, interpolate=True)
        row["eq40"], _ = rig.equilibrium(1, 0.04, params=params, outputs=("p_brake", "p_pilot", "p_return", "x_spool"))
        row["eq20"], _ = rig.equilibrium(1, BIAS, params=params, outputs=("p_brake", "x_spool"))
    except FmuRefused as e:
        row["error"] = str(e)
        return row
    try:
        row["lin"] = rig.linearise(1, BIAS, params=params)
    except FmuRefused as e:
        row["lin_error"] = str(e)
    return row


def a2_runs(rig: Rig, log: Log) -> list[dict[str, Any]]:
    a2 = rig.parameter("spool.A2")
    log(f"feedback area spool.A2: {len(A2_FACTORS)} values from 0 to 2 × {a2:g} m2 (TSBPSV)")
    return [a2_case(rig, a2, factor) for factor in A2_FACTORS]


# --- sensitivity to the chosen parameters ------------------------------------------------------


def sensitivity_parameters() -> tuple[list[dict], list[dict]]:
    """The physical Real parameters the paper did not give (source "chosen ...") and the
    Table 1 values whose unit or exponent was reinterpreted ("... chosen", "read as")."""
    chosen, reread = [], []
    for p in interface_parameters():
        src = p["source"] or ""
        if p["name"] in NUMERICAL or p["type"] != "Real":
            continue
        if src.startswith("chosen"):
            chosen.append(p)
        elif "chosen" in src or "read as" in src:
            reread.append(p)
    return chosen, reread


def sensitivity_runs(rig: Rig, chosen: list[dict], reread: list[dict], log: Log) -> dict[tuple[int, str], dict]:
    """{(valve, name): {"start": start value, "cases": {factor: step figures of the 40 mA
    step, or the FMU's message where it refused the value}}}."""
    log(
        f"sensitivity of the 40 mA step: {len(chosen)} chosen + {len(reread)} reinterpreted parameters at ±50 %, "
        "both valves"
    )
    results = {}
    for valve in VALVES:
        for p in chosen + reread:
            start = float(p["start"])
            entry = {"start": start, "cases": {}}
            for fac in SENSITIVITY_FACTORS:
                try:
                    r = rig.experiment("step_40mA", valve, {p["name"]: start * fac}, outputs=["p_brake"])
                    entry["cases"][fac] = step_figures(r["time"], r["p_brake"], T_STEP, interpolate=True)
                except FmuRefused as e:
                    entry["cases"][fac] = str(e)
            results[(valve, p["name"])] = entry
    return results


# --- regression data ---------------------------------------------------------------------------


def regression_probes(rig: Rig, reference: dict, log: Log) -> list[tuple[str, dict[str, float]]]:
    """(label, {column: largest deviation from `reference`, of scale}) for small changes of
    the 40 mA step of the TSBPSV."""
    log("regression tolerance: how far small changes move the reference")
    idx = rows_at(reference, reference_times("step_40mA"))
    probes = []
    for label, params in (
        ("`spool.W` × 1.001", {"spool.W": rig.parameter("spool.W") * 1.001}),
        ("`relief_valve.Kj` × 1.01", {"relief_valve.Kj": rig.parameter("relief_valve.Kj") * 1.01}),
        ("`solver.rtol` = 1e-7", {"solver.rtol": 1e-7}),
        ("`solver.rtol` = 1e-5", {"solver.rtol": 1e-5}),
    ):
        r = rig.experiment("step_40mA", 1, params)
        probes.append((label, {
            c: float(np.max(np.abs(r[c][idx] - reference[c][idx])) / np.max(np.abs(reference[c][idx])))
            for c in OUTPUTS[1:]
        }))
    return probes

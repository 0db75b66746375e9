"""The FMU against the independent scipy implementation of the model
(validation/independent/, written from validation/MODEL.md alone): for every experiment
of the paper and both valves, every output of the FMU's model description agrees with
the scipy model at every 1 ms output sample, within about ten times the agreement
measured (table BOUNDS). The same comparison fails for the FMU with one parameter
changed by a fraction of a percent (MUTATIONS), so the bounds are tight enough to see a
wrong model, not only a broken one. Also checks the independent model itself against
figures derived here by formulas (steady pressures, Eq 18/19) or stated by MODEL.md
(preload, rest state, overshoots).

The scipy runs (Radau, rtol 1e-8) take 4 - 10 s each and are cached for the session.
"""

import math
import os
import sys

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "validation", "independent"))

from experiments import DT, EXPERIMENTS, FMU, P_SUPPLY, deviations, fmu_outputs, simulate_fmu, simulate_scipy  # noqa: E402
from model import PROTOTYPE, TSBPSV, Model, read_parameters  # noqa: E402

# rtol 1e-8: the FMU's own error (its solver.rtol 1e-6) sets the agreement; at rtol 1e-10
# every figure of the table below is the same to three digits, at three times the cost.
RTOL = 1e-8

# Worst |FMU - scipy| over every 1 ms sample, as a fraction of the output's range in the
# scipy run (python validation/independent/experiments.py --rtol 1e-8 prints it per run):
# the largest over the four steps (20 and 40 mA, both valves) and over the two ramps, and
# the bound, about ten times it. The ramp's return-side ranges are small (p_return
# 7.5 - 9.2 kPa, Q_relief 2.6 - 3.0e-6 m3/s), so their fractions are larger.
#
#   output       steps measured  bound   ramp measured  bound
BOUNDS = {
    "p_brake":   (6.1e-7, 7e-6, 2.3e-6, 3e-5),
    "p_port_B":  (2.7e-5, 3e-4, 1.3e-5, 2e-4),
    "p_return":  (4.1e-5, 5e-4, 5.4e-4, 6e-3),
    "p_relief":  (4.9e-5, 5e-4, 9.4e-4, 1e-2),
    "p_pilot":   (2.2e-5, 3e-4, 1.2e-5, 2e-4),
    "x_spool":   (1.3e-6, 2e-5, 3.6e-5, 4e-4),
    "theta":     (5.6e-8, 6e-7, 8.6e-7, 9e-6),
    "y_piston":  (1.5e-7, 2e-6, 2.4e-6, 3e-5),
    "v_piston":  (7.5e-7, 8e-6, 4.2e-5, 5e-4),
    "Q_brake":   (2.2e-6, 3e-5, 4.2e-5, 5e-4),
    "Q_relief":  (2.8e-6, 3e-5, 1.1e-4, 2e-3),
    "x_relief":  (2.8e-6, 3e-5, 1.1e-4, 2e-3),
    "Q_supply":  (2.7e-6, 3e-5, 5.9e-5, 6e-4),
}  # fmt: skip

# Outputs the scipy model cannot compute, and why.
NOT_COMPARED = {
    "brake_port.c": "the wave of the brake port's transmission line (load = port, MODEL.md 'Brake port'), which "
    "the independent model does not implement; in the rig mode compared here it reads 0 (checked)",
}

# One parameter changed in the FMU only (start values), the scipy model unchanged: each
# must fail the comparison. (valve, experiment, parameter, factor); the four.
MUTATIONS = [
    (TSBPSV, "step40", "torque_motor.Kt", 1.004),
    (TSBPSV, "step40", "spool.A2", 1.003),
    (TSBPSV, "step40", "relief_valve.Kj", 1.3),
    (TSBPSV, "ramp40", "spool.Bv", 2.0),
]


@pytest.fixture(scope="session")
def fmu():
    assert os.path.isfile(FMU), f"{FMU} is missing: build it with `cargo xtask fmu`"
    return FMU


_scipy_cache = {}


def scipy_run(valve: int, experiment: str) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, float]]:
    key = (valve, experiment)
    if key not in _scipy_cache:
        _scipy_cache[key] = simulate_scipy(valve, experiment, rtol=RTOL)
    return _scipy_cache[key]


def violations(experiment: str, grid: np.ndarray, ref: dict[str, np.ndarray], r: np.ndarray) -> list[str]:
    """Every output whose worst deviation exceeds its bound, with the figures."""
    column = 3 if experiment.startswith("ramp") else 1
    return [
        f"{name}: {w:.2e} of its range {rng:.3e} at t = {t:.3f} s (bound {BOUNDS[name][column]:.0e})"
        for name, (w, t, rng) in deviations(grid, ref, r).items()
        if not w <= BOUNDS[name][column]
    ]


# --- the independent model against figures derived here or stated by MODEL.md ----------


def test_every_output_is_compared(fmu):
    outputs = fmu_outputs(fmu)
    assert set(outputs) == set(BOUNDS) | set(NOT_COMPARED), "a new output needs a bound or a reason"
    assert not set(BOUNDS) & set(NOT_COMPARED)
    m = Model(TSBPSV)
    assert set(m.outputs(m.equilibrium(0.02, P_SUPPLY))) == set(BOUNDS)


def test_relief_preload_and_quiescent_flow():
    m = Model(TSBPSV)
    assert m.nozzle_flow(15e6, 0.6e6) == pytest.approx(7.2e-6, rel=0.01)  # 0.43 L/min
    assert m.xj0 == pytest.approx(4.15e-3, abs=0.005e-3)
    assert m.V_act == pytest.approx(2e-4 - 42.4e-6, rel=1e-3)
    assert m.n == 28


@pytest.mark.parametrize("valve", [TSBPSV, PROTOTYPE])
def test_sparsity_pattern_is_complete(valve):
    """Every entry the right-hand side actually depends on is in the pattern (exact test:
    any change in a derivative outside the pattern fails), at perturbed states."""
    m = Model(valve)
    S = m.sparsity()
    x = m.equilibrium(0.04, P_SUPPLY)
    rng = np.random.default_rng(1)
    for _ in range(5):
        xx = x + 0.3 * m.nominal * rng.standard_normal(m.n)
        f0 = np.array(m.rhs(0.0, xx, 0.03, P_SUPPLY))
        for j in range(m.n):
            xp = xx.copy()
            xp[j] += 1e-6 * m.nominal[j]
            d = np.array(m.rhs(0.0, xp, 0.03, P_SUPPLY)) - f0
            assert not np.any((d != 0) & ~S[:, j]), f"column {j}: rows {np.flatnonzero((d != 0) & ~S[:, j])}"


def test_rest_state_at_zero_current():
    # MODEL.md, "Initial state": the TSBPSV spool at -99 um, brake pressure = back pressure.
    m = Model(TSBPSV)
    x = m.equilibrium(0.0, P_SUPPLY)
    o = m.outputs(x)
    assert o["x_spool"] == pytest.approx(-99e-6, abs=1e-6)
    assert o["p_brake"] == pytest.approx(o["p_return"], abs=5e3)
    assert o["p_relief"] == pytest.approx(0.6e6, abs=2e3)
    assert np.max(np.abs(np.array(m.rhs(0.0, x, 0.0, P_SUPPLY)) / m.nominal)) <= 1e-9


def static_port_pressure(valve: int, current: float, p_h: float) -> tuple[float, float]:
    """(port B pressure, spool position) at rest from Eq 18 (TSBPSV) or Eq 19 (prototype)
    in MODEL.md's corrected form, evaluated here from the parameters: theta from Eq 1-2,
    pL the blocked load pressure of Eq 3-4 (Qf = 0; the current's and the jet's saturation
    as MODEL.md states them), the spool's steady opening from the edges' flow balance
    (Q_PB - Q_BH = Cb*pb, the actuator leakage; pure square-root laws, 2-bracket
    bisection), and the steady flow force of the open edge (Merritt). Fixed point in pb."""
    p = read_parameters()
    assert P_SUPPLY == p["jet_pipe.p_ref"]  # kq, kc as in Table 1: no supply scaling
    ie = current / (1.0 + (current / (1.5 * p["torque_motor.i_max"])) ** 8) ** 0.125
    kq, kc, a1 = p["jet_pipe.kq"], p["jet_pipe.kc"], p["spool.A1"]
    w, u, cd, sq = p["spool.W"], p["spool.underlap"], p["spool.Cd"], math.sqrt(2.0 / p["oil.rho"])
    kf = 2.0 * cd * p["spool.Cv"] * math.cos(p["spool.jet_angle"])
    kfg, rf = p["prototype.Kfg"], p["prototype.r_f"]

    def edges(xv: float, pb: float) -> tuple[float, float]:  # (Q_PB - Q_BH, flow force)
        a_pb, a_bh = w * max(u + xv, 0.0), w * max(u - xv, 0.0)
        dp1, dp2 = P_SUPPLY - pb, pb - p_h
        return cd * sq * (a_pb * math.sqrt(dp1) - a_bh * math.sqrt(dp2)), kf * (a_bh * dp2 - a_pb * dp1)

    pb = p_h
    for _ in range(30):
        lo, hi = -u, p["spool.x_max"]
        for _ in range(100):
            xv = 0.5 * (lo + hi)
            lo, hi = (xv, hi) if edges(xv, pb)[0] < p["actuator.Cb"] * pb else (lo, xv)
        f_flow = edges(xv, pb)[1]
        stiff = p["torque_motor.Ka"] - p["torque_motor.Km"]
        torque = p["torque_motor.Kt"] * ie
        if valve == PROTOTYPE:
            stiff, torque = stiff + kfg * rf * rf, torque - kfg * rf * xv
        theta = torque / stiff
        z, lim = kq * p["jet_pipe.r"] * theta, kc * p["jet_pipe.recovery"] * P_SUPPLY
        p_l = z / (1.0 + (z / lim) ** 8) ** 0.125 / kc
        if valve == TSBPSV:
            pb = p_h + (a1 * p_l - p["spool.K"] * (p["spool.x_v0"] + xv) + f_flow) / p["spool.A2"]
        else:
            drive = a1 * p_l + p["prototype.A_h"] * p_h - kfg * (rf * theta + xv) - 2 * p["prototype.Kc"] * xv
            pb = p_h + (drive + f_flow) / p["prototype.Ac"]
    return pb, xv


@pytest.mark.parametrize("valve", [TSBPSV, PROTOTYPE])
@pytest.mark.parametrize("current", [0.02, 0.04])
def test_steady_brake_pressure_from_eq_18_19(valve, current):
    """The independent model's equilibrium against Eq 18/19 evaluated here, with the return
    pressure of the equilibrium (what sets it is checked in test_physics_facts.py).
    Measured (10 - 40 mA): p_port_B within 8.4e-7 relative, x_spool within 3.2e-4 relative
    (the orifice laws' laminar term and the opening's rounding, left out here); bounds 1e-5
    and 4e-3. (Eq 18/19 with the spool at null, as the paper writes them, are 0.2 - 0.7 %
    high: the spool's steady opening and its flow force.)"""
    m = Model(valve)
    o = m.outputs(m.equilibrium(current, P_SUPPLY), P_SUPPLY)
    pb, xv = static_port_pressure(valve, current, float(o["p_return"]))
    assert o["p_port_B"] == pytest.approx(pb, rel=1e-5)
    assert o["x_spool"] == pytest.approx(xv, rel=4e-3)


@pytest.mark.parametrize(
    "valve, experiment, overshoot",
    [(TSBPSV, "step40", 4.8), (TSBPSV, "step20", 6.8), (PROTOTYPE, "step40", 20.6), (PROTOTYPE, "step20", 27.9)],
)
def test_overshoot_as_in_model_md(valve, experiment, overshoot):
    # sigma_p = (C(t_p) - C(inf)) / C(inf) (paper, Section 5.3). The figures are MODEL.md's
    # (the model's own output, not an independent value): this checks that the scipy
    # model is the model MODEL.md describes. Measured within 0.05 points.
    _, out, _ = scipy_run(valve, experiment)
    pb = out["p_brake"]
    assert 100 * (pb.max() - pb[-1]) / pb[-1] == pytest.approx(overshoot, abs=0.1)


# --- the FMU against the independent model ---------------------------------------------


@pytest.mark.parametrize("valve", [TSBPSV, PROTOTYPE])
@pytest.mark.parametrize("experiment", list(EXPERIMENTS))
def test_fmu_agrees_with_independent_model_in_every_output(fmu, valve, experiment):
    grid, ref, _ = scipy_run(valve, experiment)
    r, _ = simulate_fmu(valve, experiment, fmu)
    assert r["time"][-1] == pytest.approx(EXPERIMENTS[experiment][-1][0])
    assert r["time"].size >= grid.size, "a sample every 1 ms"
    assert violations(experiment, grid, ref, r) == []
    assert np.all(r["brake_port.c"] == 0.0)
    # sample 0 is the initial state: both start in the same equilibrium
    assert abs(r["p_brake"][0] - ref["p_brake"][0]) <= 1e-6 * np.ptp(ref["p_brake"])
    assert DT == 1e-3


@pytest.mark.parametrize("valve, experiment, name, factor", MUTATIONS)
def test_comparison_fails_for_a_wrong_model(fmu, valve, experiment, name, factor):
    """The FMU with one parameter changed (start value, FMU side only) fails the
    comparison above; the message of the failure lists what exceeded its bound."""
    start = read_parameters()[name]
    grid, ref, _ = scipy_run(valve, experiment)
    r, _ = simulate_fmu(valve, experiment, fmu, {name: start * factor})
    failed = violations(experiment, grid, ref, r)
    assert failed, f"{name} x {factor} passes the comparison"

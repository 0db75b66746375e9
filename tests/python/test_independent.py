"""The FMU against the independent scipy implementation of the model
(validation/independent/, written from validation/MODEL.md alone): for every experiment
of the paper and both valves, p_brake agrees within 0.5 % of the experiment's range at
every 1 ms output sample. Also checks the independent model itself against the figures
MODEL.md states (equilibria, preload, overshoots), so that agreement means agreement with
the written model.

The scipy runs (Radau, rtol 1e-10) take about 5 s each and are cached for the session.
"""

import os
import sys

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "validation", "independent"))

from experiments import DT, EXPERIMENTS, FMU, P_SUPPLY, compare, simulate_fmu, simulate_scipy  # noqa: E402
from model import PROTOTYPE, TSBPSV, Model  # noqa: E402

TOLERANCE = 0.5  # percent of the experiment's p_brake range
RTOL = 1e-10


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


# --- the independent model against MODEL.md's own figures ------------------------------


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


@pytest.mark.parametrize(
    "valve, current, steady",
    [(TSBPSV, 0.04, 9.966e6), (TSBPSV, 0.02, 5.065e6), (PROTOTYPE, 0.04, 8.922e6), (PROTOTYPE, 0.02, 4.821e6)],
)
def test_steady_brake_pressure_as_in_model_md(valve, current, steady):
    p = Model(valve).outputs(Model(valve).equilibrium(current, P_SUPPLY))["p_brake"]
    assert p == pytest.approx(steady, abs=0.006e6)


@pytest.mark.parametrize(
    "valve, experiment, overshoot",
    [(TSBPSV, "step40", 4.8), (TSBPSV, "step20", 6.8), (PROTOTYPE, "step40", 20.6), (PROTOTYPE, "step20", 27.9)],
)
def test_overshoot_as_in_model_md(valve, experiment, overshoot):
    # sigma_p = (C(t_p) - C(inf)) / C(inf) (paper, Section 5.3)
    _, out, _ = scipy_run(valve, experiment)
    pb = out["p_brake"]
    assert 100 * (pb.max() - pb[-1]) / pb[-1] == pytest.approx(overshoot, abs=0.1)


# --- the FMU against the independent model ---------------------------------------------


@pytest.mark.parametrize("valve", [TSBPSV, PROTOTYPE])
@pytest.mark.parametrize("experiment", list(EXPERIMENTS))
def test_fmu_p_brake_agrees_with_independent_model(fmu, valve, experiment):
    grid, ref, _ = scipy_run(valve, experiment)
    r, _ = simulate_fmu(valve, experiment, fmu)
    assert r["time"][-1] == pytest.approx(EXPERIMENTS[experiment][-1][0])
    assert r["time"].size >= grid.size, "a sample every 1 ms"
    worst, t, rng, dev = compare(grid, ref, r)
    assert worst <= TOLERANCE, (
        f"p_brake differs by {dev:.4e} Pa = {worst:.3f} % of its range {rng:.4e} Pa at t = {t:.3f} s"
    )
    # sample 0 is the initial state: both start in the same equilibrium
    assert abs(r["p_brake"][0] - ref["p_brake"][0]) <= 1e-6 * rng
    assert DT == 1e-3

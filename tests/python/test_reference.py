"""Regression against validation/reference/: the FMU reproduces every reference CSV that
`cargo xtask validate` (validation/validate.py) wrote, the paper's steps and ramp for both
valves and the static characteristic.

Tolerance: 1e-4 of each column's scale (its largest absolute value) at every sample. The
FMU integrates at solver.rtol = 1e-6; the references differ from runs at rtol = 1e-9 by at
most about 2e-5 of scale (validation/REPORT.md, "Reference data and regression test"), so
a change that keeps the integration within its tolerance passes and a change of the model's
physics, parameters or initial state fails. The equilibria of the static characteristic
are solved to a residual of 1e-9 (or run to a drift below 1e-7).

One simulation per experiment; the FMU is $BPSV_FMU or target/fmu/BrakePressureServoValve.fmu.
"""

import os
import sys

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "validation"))
from rig import EXPERIMENTS, FMU, REFERENCE, STATIC_OUTPUTS, VALVES, Rig, read_csv, rows_at  # noqa: E402

TOLERANCE = 1e-4  # of each column's scale


@pytest.fixture(scope="module")
def rig():
    assert os.path.isfile(FMU), f"{FMU} is missing: build it with `cargo xtask fmu`"
    r = Rig(FMU)
    yield r
    r.close()


def compare(reference: dict[str, np.ndarray], computed: dict[str, np.ndarray], what: str) -> None:
    for column, ref in reference.items():
        scale = np.max(np.abs(ref))
        worst = np.max(np.abs(computed[column] - ref))
        assert worst <= TOLERANCE * scale, (
            f"{what}: {column} differs by {worst:.3e} (tolerance {TOLERANCE:g} of {scale:.3e}) "
            f"at {np.argmax(np.abs(computed[column] - ref))}")


@pytest.mark.parametrize("valve", list(VALVES))
@pytest.mark.parametrize("experiment", list(EXPERIMENTS))
def test_experiment_reproduces_its_reference(rig, experiment, valve):
    path = os.path.join(REFERENCE, f"{experiment}_{VALVES[valve]}.csv")
    reference = read_csv(path)
    columns = [c for c in reference if c != "time"]
    result = rig.experiment(experiment, valve, outputs=columns)
    idx = rows_at(result, reference["time"])
    assert result["time"][-1] == pytest.approx(reference["time"][-1])
    compare({c: reference[c] for c in columns}, {c: result[c][idx] for c in columns}, os.path.basename(path))


def test_static_characteristic_reproduces_its_reference(rig):
    reference = read_csv(os.path.join(REFERENCE, "static_characteristic.csv"))
    assert set(STATIC_OUTPUTS) <= set(reference)
    computed = {o: np.empty_like(reference["current"]) for o in STATIC_OUTPUTS}
    points = zip(reference["valve"], reference["p_supply"], reference["current"], strict=True)
    for k, (valve, ps, current) in enumerate(points):
        values, _ = rig.equilibrium(int(valve), current, ps, outputs=STATIC_OUTPUTS)
        for o in STATIC_OUTPUTS:
            computed[o][k] = values[o]
    for valve in VALVES:
        for ps in np.unique(reference["p_supply"]):
            rows = (reference["valve"] == valve) & (reference["p_supply"] == ps)
            assert rows.sum() > 50
            compare({o: reference[o][rows] for o in STATIC_OUTPUTS}, {o: computed[o][rows] for o in STATIC_OUTPUTS},
                    f"static characteristic, valve {valve}, {ps / 1e6:g} MPa")

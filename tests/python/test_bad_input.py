"""Physically bad input through fmpy's simulate_fmu: a current beyond the rated range
(a warning, once), supply pressure at zero and at its maximum (finite results), beyond it
and parameters outside their bounds (the simulation stops with the FMU's message naming
the variable and its bounds), never a NaN in the results.

The FMU is built by `cargo xtask fmu`; its path is $BPSV_FMU or
target/fmu/BrakePressureServoValve.fmu.
"""

import os
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "validation"))
from fmpy_inputs import input_signal, real_inputs  # noqa: E402

FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))

WARNING, DISCARD, ERROR = 1, 2, 3
OUTPUTS = ["p_brake", "p_port_B", "p_return", "x_spool", "theta", "Q_brake", "Q_supply"]


@pytest.fixture(scope="session")
def fmu():
    assert os.path.isfile(FMU), f"{FMU} is missing: build it with `cargo xtask fmu`"
    return FMU


class Log:
    """The FMU's messages, as fmpy's logger proxy formats them."""

    def __init__(self) -> None:
        self.messages = []

    def __call__(self, component: object, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        self.messages.append((status, category.decode(), message.decode()))

    def of(self, status: int) -> list[tuple[int, str, str]]:
        return [m for m in self.messages if m[0] == status]


def signal(rows: list[tuple[float, ...]], columns: tuple[str, ...] = ("current", "p_supply")) -> np.ndarray:
    """fmpy input table from (t, value of each of `columns`) rows, a repeated time being a
    step; the other inputs at their start values."""
    return input_signal(FMU, rows, columns)


P_SUPPLY = real_inputs(FMU)["p_supply"]  # Pa, the start value


def run(
    fmu: str, inp: np.ndarray, stop_time: float, log: Log, start_values: dict | None = None, interval: float = 1e-3
) -> np.ndarray:
    return simulate_fmu(
        fmu,
        fmi_type="CoSimulation",
        input=inp,
        start_values=start_values or {},
        output=OUTPUTS,
        stop_time=stop_time,
        output_interval=interval,
        logger=log,
    )


def assert_finite(r: np.ndarray) -> None:
    for name in OUTPUTS:
        assert np.all(np.isfinite(r[name])), name


def test_current_beyond_the_rated_range_warns_once(fmu):
    # 0 -> 80 mA (1.6 times the rated 50 mA) -> -80 mA -> 1 A, the end of the input range.
    rows = [(0.0, 0.0), (0.1, 0.0), (0.1, 0.08), (0.3, 0.08), (0.3, -0.08), (0.5, -0.08), (0.5, 1.0), (0.6, 1.0)]
    log = Log()
    r = run(fmu, signal(rows, ("current",)), 0.6, log)
    assert r["time"][-1] == pytest.approx(0.6)
    assert_finite(r)
    warnings = log.of(WARNING)
    assert len(warnings) == 1, warnings
    status, category, message = warnings[0]
    assert category == "logStatusWarning"
    assert message.startswith("fmi2SetReal: current = 0.08 A exceeds"), message
    assert "torque_motor.i_max = 0.05 A" in message, message
    assert not log.of(ERROR) and not log.of(DISCARD)
    # Saturated: 80 mA moves the armature hardly more than 1.5 times the rated current
    # would, and 1 A keeps it within its travel stop.
    theta = r["theta"]
    assert abs(theta[np.searchsorted(r["time"], 0.29)]) < 1.01 * 0.01


@pytest.mark.parametrize("p_supply", [0.0, 1.0, 35e6])
def test_supply_pressure_at_the_ends_of_its_range(fmu, p_supply):
    # From the start, and as a step from the start supply during a 40 mA brake application.
    for rows in (
        [(0.0, 0.04, p_supply), (0.3, 0.04, p_supply)],
        [(0.0, 0.04, P_SUPPLY), (0.1, 0.04, P_SUPPLY), (0.1, 0.04, p_supply), (0.3, 0.04, p_supply)],
    ):
        log = Log()
        r = run(fmu, signal(rows), 0.3, log)
        assert r["time"][-1] == pytest.approx(0.3)
        assert_finite(r)
        assert not log.of(ERROR) and not log.of(DISCARD), log.messages
        # No more brake pressure than the supply (and the return's back pressure) gives;
        # at no supply the brake pressure settles to the return's.
        assert r["p_brake"][-1] <= max(p_supply, 0.6e6) * 1.05 + 1e5


def test_supply_pressure_beyond_its_maximum_stops_the_simulation_with_the_bounds(fmu):
    log = Log()
    rows = [(0.0, 0.04, P_SUPPLY), (0.1, 0.04, P_SUPPLY), (0.1, 0.04, 40e6), (0.3, 0.04, 40e6)]
    with pytest.raises(FMICallException) as e:
        run(fmu, signal(rows), 0.3, log)
    assert "fmi2SetReal" in str(e.value)
    errors = log.of(ERROR)
    assert errors and errors[-1][1] == "logStatusError"
    message = errors[-1][2]
    assert message.startswith("fmi2SetReal: p_supply = 4e7 Pa is outside [0, 3.5e7]"), message


@pytest.mark.parametrize(
    "name, value, expected",
    [
        ("solver.rtol", 0.5, "solver.rtol = 0.5 is outside [1e-12, 0.01]"),
        ("actuator.Ag", -1.0, "actuator.Ag = -1 m2 is outside"),
        ("torque_motor.i_max", 5.0, "torque_motor.i_max = 5 A is outside"),
        ("brake_line.segments", 17, "brake_line.segments = 17 is outside [1, 16]"),
    ],
)
def test_parameters_outside_their_bounds_stop_at_initialization(fmu, name, value, expected):
    log = Log()
    with pytest.raises(FMICallException) as e:
        run(fmu, signal([(0.0, 0.04), (0.1, 0.04)], ("current",)), 0.1, log, start_values={name: value})
    assert "fmi2ExitInitializationMode" in str(e.value)
    message = log.of(ERROR)[-1][2]
    assert message.startswith("fmi2ExitInitializationMode: ") and expected in message, message


def test_unknown_valve_type_is_refused_when_set(fmu):
    log = Log()
    with pytest.raises(FMICallException) as e:
        run(fmu, signal([(0.0, 0.0), (0.1, 0.0)], ("current",)), 0.1, log, start_values={"valve": 3})
    assert "fmi2SetInteger" in str(e.value)
    message = log.of(ERROR)[-1][2]
    assert message.startswith("fmi2SetInteger: valve") and "ValveType" in message, message


def test_huge_brake_force_gives_no_nan(fmu):
    # A coupled brake model gone wild: +-1 MN on the piston.
    rows = [(0.0, 0.04, 0.0), (0.1, 0.04, 0.0), (0.1, 0.04, 1e6), (0.2, 0.04, 1e6), (0.2, 0.04, -1e6),
            (0.3, 0.04, -1e6)]
    log = Log()
    r = run(fmu, signal(rows, ("current", "F_load")), 0.3, log)
    assert_finite(r)
    assert r["time"][-1] == pytest.approx(0.3) or log.of(DISCARD), "finished, or stopped with a discarded step"

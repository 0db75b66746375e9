"""Input interpolation for fmpy's simulate_fmu: the inputs' first derivatives set with
fmi2SetRealInputDerivatives at every communication point, so that a co-simulation FMU
that can interpolate inputs (this one) follows a piecewise-linear input table exactly
instead of holding each sample over the step.

fmpy has the option (checked in 0.3.32; reported for 0.3.23 to 0.3.32), `simulate_fmu(..., set_input_derivatives=True)`,
but its `Input` class allocates the derivative buffer for exactly 9 real inputs
(`derivatives=(value_type * 9)()` in fmpy/simulation.py), so for any other number of real
inputs (this FMU has 3) the first call fails with "ValueError: Can only assign sequence
of same size". Its derivative at a corner of the table is also the slope of the segment
*before* the corner, while the step that starts there runs along the segment after it.

`simulate_fmu_interpolated` runs fmpy's own simulate_fmu with a subclass of `Input` that
sizes the buffer to the FMU's real inputs and takes the slope of the segment that starts
at the communication point (after an event: the segment after the jump). Everything else
(start values, outputs, events at repeated times, the result array) is fmpy's.

`input_signal` builds the input table itself from the FMU's model description: a column
per Real input, named as there, the ones not given held at their start values.

The file depends only on fmpy and numpy: copy it into your project.

    from fmpy_inputs import input_signal, simulate_fmu_interpolated
    table = input_signal("BrakePressureServoValve.fmu", [(0.0, 0.0), (1.5, 0.04), (5.0, 0.04)])
    r = simulate_fmu_interpolated("BrakePressureServoValve.fmu", input=table,
                                  output=["p_brake"], stop_time=5.0, output_interval=1e-3)
"""

import contextlib
import ctypes
import threading
from collections.abc import Iterator, Sequence
from math import isclose
from typing import Any

import fmpy
import fmpy.simulation
import numpy as np
from fmpy.fmi2 import _FMU2
from fmpy.model_description import ModelDescription

_patch_lock = threading.Lock()


def model_description_of(fmu: ModelDescription | str) -> ModelDescription:
    """The model description itself, or read from an FMU file or its extracted directory."""
    return fmu if isinstance(fmu, ModelDescription) else fmpy.read_model_description(fmu)


# The type of a real variable: FMI 2.0 Real, FMI 3.0 Float64 or Float32.
REAL_TYPES = ("Real", "Float64", "Float32")


def real_inputs(fmu: ModelDescription | str) -> dict[str, float]:
    """{name: start value} of every continuous real input (FMI 2.0 or 3.0), in the order
    of the model description (0 where it declares no start)."""
    return {
        v.name: float(v.start or 0.0)
        for v in model_description_of(fmu).modelVariables
        if v.causality == "input" and v.type in REAL_TYPES
    }


def input_signal(
    fmu: ModelDescription | str,
    rows: Sequence[Sequence[float]],
    columns: Sequence[str] = ("current",),
    **held: float,
) -> np.ndarray:
    """fmpy input table over the FMU's Real inputs: each row is (t, value of each of
    `columns`), a repeated time being a jump; every other input is held constant at
    `held[name]` if given, else at its start value."""
    starts = real_inputs(fmu)
    unknown = [n for n in (*columns, *held) if n not in starts]
    if unknown:
        raise KeyError(f"not a Real input of the FMU: {', '.join(unknown)} (inputs: {', '.join(starts)})")
    constant = {**starts, **held}
    column = {n: 1 + columns.index(n) for n in columns}  # position in a row
    table = [(row[0], *(row[column[n]] if n in column else constant[n] for n in starts)) for row in rows]
    return np.array(table, dtype=[(n, np.float64) for n in ("time", *starts)])


class InterpolatingInput(fmpy.simulation.Input):
    """fmpy's Input, with the first derivatives of the continuous Real inputs set (FMI 2.0
    co-simulation) from the slope of the input table's segment ahead of `time`."""

    def __init__(
        self,
        fmu: _FMU2,
        modelDescription: ModelDescription,  # fmpy passes it by this name
        signals: np.ndarray | None,
        set_input_derivatives: bool = False,
    ) -> None:
        # fmpy's own derivative code stays off; apply() sets them instead.
        super().__init__(fmu, modelDescription, signals, set_input_derivatives=False)
        self.interpolate_inputs = bool(set_input_derivatives) and signals is not None
        if self.interpolate_inputs and not isinstance(fmu, _FMU2):
            raise NotImplementedError("input derivatives are set for FMI 2.0 FMUs only")

    def slope(self, time: float, table: np.ndarray) -> np.ndarray:
        """d(input)/dt over the segment that starts at `time` (0 before the first and
        after the last sample)."""
        t = self.t
        i = int(np.searchsorted(t, time, side="right"))
        while i < len(t) and isclose(t[i], time, rel_tol=1e-9, abs_tol=1e-12):
            i += 1  # on a corner or a jump: take the segment that follows it
        if i == 0 or i >= len(t):
            return np.zeros(table.shape[0])
        return (table[:, i] - table[:, i - 1]) / (t[i] - t[i - 1])

    def nextEvent(self, time: float) -> float:  # noqa: N802 (fmpy's name)
        """The first input event after `time`, as fmpy's Input.nextEvent finds it, by
        bisection instead of a scan of every event (quadratic in a table with an event at
        each of thousands of samples)."""
        if self.t is None:
            return float("inf")
        events = self.t_events
        i = int(np.searchsorted(events, time, side="right"))
        while i < len(events) and isclose(events[i], time, rel_tol=1e-9):
            i += 1
        return float(events[i]) if i < len(events) else float("inf")

    def apply(self, time: float, continuous: bool = True, discrete: bool = True, after_event: bool = False) -> None:
        super().apply(time, continuous=continuous, discrete=discrete, after_event=after_event)
        if not (continuous and self.interpolate_inputs):
            return
        for info in self.continuous:
            n = len(info.vrs)
            order = (ctypes.c_int * n)(*([1] * n))
            derivatives = (ctypes.c_double * n)(*self.slope(time, info.table))
            self.fmu.fmi2SetRealInputDerivatives(self.fmu.component, info.vrs, n, order, derivatives)


@contextlib.contextmanager
def interpolating_inputs() -> Iterator[None]:
    """While active, simulate_fmu(..., set_input_derivatives=True) uses InterpolatingInput.
    It replaces fmpy.simulation.Input for the whole process: one such call at a time."""
    with _patch_lock:
        original = fmpy.simulation.Input
        fmpy.simulation.Input = InterpolatingInput
        try:
            yield
        finally:
            fmpy.simulation.Input = original


def simulate_fmu_interpolated(filename: str, input: np.ndarray, **kwargs: Any) -> np.ndarray:  # noqa: A002
    """fmpy.simulate_fmu(filename, input=input, **kwargs) with the inputs interpolated
    linearly between the samples of `input` (a structured array, time first, a repeated
    time being a jump) instead of held over each communication step."""
    with interpolating_inputs():
        return fmpy.simulate_fmu(filename, input=input, set_input_derivatives=True, **kwargs)

"""Step-response figures as the paper defines them (Section 5.3) and as servo-valve
test standards use them: steady value, rise time 10-90 %, overshoot
sigma_p = (C(t_p) - C(inf)) / C(inf), peak time, 2 % settling time, and a count of
oscillations (turning points with a hysteresis). C(inf) is the last sample, or with
steady_tail the mean of that last fraction of the samples after the step (the paper's
steady value of a record that still carries noise or a small ripple)."""

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike


def step_figures(
    t: ArrayLike,
    y: ArrayLike,
    t_step: float,
    settle_band: float = 0.02,
    interpolate: bool = False,
    steady_tail: float | None = None,
) -> dict[str, float]:
    """Figures of the response y(t) to a step at t_step, measured from the value before it.
    With interpolate=True the 10 % and 90 % crossings (rise time) are interpolated
    linearly between samples instead of taken at the first sample beyond them. The steady
    value C(inf) is the last sample, or with steady_tail (e.g. 0.1) the mean of that
    fraction of the samples after the step, the last ones."""
    t = np.asarray(t)
    y = np.asarray(y)
    before = y[t <= t_step][-1]
    after = t >= t_step
    ta, ya = t[after], y[after]
    final = y[-1] if steady_tail is None else float(np.mean(ya[-max(1, int(round(steady_tail * len(ya)))):]))
    span = final - before
    i_peak = int(np.argmax(ya))
    t10 = _crossing_time(ta, ya, before + 0.1 * span, interpolate)
    t90 = _crossing_time(ta, ya, before + 0.9 * span, interpolate)
    outside = np.flatnonzero(np.abs(ya - final) > settle_band * abs(span))
    t_settle = ta[outside[-1] + 1] - t_step if len(outside) and outside[-1] + 1 < len(ta) else 0.0
    return {
        "steady": final,
        "overshoot": (ya[i_peak] - final) / final,
        "peak_time": ta[i_peak] - t_step,
        "rise_time": t90 - t10,
        "settling_time": t_settle,
        "oscillations": turning_points(ya[i_peak:], 0.01 * abs(final)),
    }


def _crossing_time(t: np.ndarray, y: np.ndarray, level: float, interpolate: bool) -> float:
    k = int(np.argmax(y >= level))
    if not interpolate or k == 0:
        return t[k]
    return t[k - 1] + (t[k] - t[k - 1]) * (level - y[k - 1]) / (y[k] - y[k - 1])


def turning_points(y: Sequence[float], threshold: float) -> int:
    """Turning points of y with hysteresis `threshold` (a rise or fall smaller than it is noise)."""
    return len(turning_point_indices(y, threshold))


def turning_point_indices(y: Sequence[float], threshold: float) -> list[int]:
    """Indices of the extremes that turning_points counts: each is a maximum followed by a
    fall of more than `threshold`, or a minimum followed by such a rise."""
    found, direction, extreme, at = [], 0, y[0], 0
    for k, v in enumerate(y[1:], 1):
        if direction == 0:
            if v > extreme + threshold:
                direction, extreme, at = 1, v, k
            elif v < extreme - threshold:
                direction, extreme, at = -1, v, k
        elif direction == 1:
            if v > extreme:
                extreme, at = v, k
            elif v < extreme - threshold:
                found.append(at)
                direction, extreme, at = -1, v, k
        else:
            if v < extreme:
                extreme, at = v, k
            elif v > extreme + threshold:
                found.append(at)
                direction, extreme, at = 1, v, k
    return found


def steady_state_error(final: float, static: float) -> float:
    """Relative deviation of a settled value from the static characteristic at the same
    input: (final - static) / static."""
    return (final - static) / static


def side_oscillations(t: ArrayLike, y: ArrayLike, sides: Sequence[tuple[float, float]], threshold: float) -> list[int]:
    """Turning points of y (hysteresis `threshold`) within each (t_start, t_end) side of a
    ramp, e.g. the rising and the falling side."""
    t = np.asarray(t)
    y = np.asarray(y)
    return [turning_points(y[(t >= a) & (t <= b)], threshold) for a, b in sides]


def fundamental(t: ArrayLike, y: ArrayLike, frequency: float) -> tuple[complex, float]:
    """Least-squares fit y = a sin(w t) + b cos(w t) + c0 + c1 (t - mean t) over whole
    periods. Returns the complex amplitude a + j b (for a sine input of unit amplitude and
    zero phase, the complex gain) and the rms of the residual relative to the rms of the
    fundamental (harmonics, noise and what is left of a transient)."""
    t = np.asarray(t)
    y = np.asarray(y)
    w = 2 * np.pi * frequency
    m = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t), t - t.mean()])
    coef, *_ = np.linalg.lstsq(m, y, rcond=None)
    c = coef[0] + 1j * coef[1]
    residual = y - m @ coef
    return c, float(np.sqrt(np.mean(residual**2)) / (abs(c) / np.sqrt(2)))


def first_crossing(x: ArrayLike, y: ArrayLike, level: float, log_x: bool = True) -> float | None:
    """The first x at which y falls through `level` (y[k] > level >= y[k + 1]),
    interpolated linearly (in log x); None if it never does."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    for k in range(len(x) - 1):
        if y[k] > level >= y[k + 1]:
            u = (level - y[k]) / (y[k + 1] - y[k])
            if log_x:
                return float(np.exp(np.log(x[k]) + u * (np.log(x[k + 1]) - np.log(x[k]))))
            return float(x[k] + u * (x[k + 1] - x[k]))
    return None


def best_line(x: ArrayLike, y: ArrayLike) -> tuple[float, float, float]:
    """Least-squares straight line through (x, y): slope, intercept, largest absolute
    deviation of y from it."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    slope, intercept = np.polyfit(x, y, 1)
    return float(slope), float(intercept), float(np.max(np.abs(y - (slope * x + intercept))))


def onset(x: ArrayLike, y: ArrayLike, floor: float, rise: float) -> float | None:
    """The smallest x (x ascending) above which y stays more than `rise` above `floor`,
    interpolated between samples."""
    x = np.asarray(x, dtype=float)
    above = np.asarray(y, dtype=float) - floor - rise
    below = np.flatnonzero(above <= 0)
    if not len(below):
        return float(x[0])
    k = below[-1]
    if k + 1 >= len(x):
        return None
    return float(x[k] + (x[k + 1] - x[k]) * (0 - above[k]) / (above[k + 1] - above[k]))

"""What `validation/calibrate.py` checks in the data and the residuals: unit slips that the
record's magnitudes and the model's outputs at the start values make evident (before the
fit), a fit whose residual is far above the data's range (after it), and the whiteness of
the residuals (Ljung-Box), without which the intervals of the fit understate the
uncertainty.
"""

import math

import numpy as np
from scipy import stats

from calibration import Experiment, InputError, Model

LAGS = 20  # autocorrelation lags of the whiteness test (fewer for short records: a fifth of the samples)
WHITENESS_P = 1e-3  # p-value of the Ljung-Box test below which the residuals are clearly correlated
MAGNITUDE = 10.0  # data and model apart by more than this factor in peak value: a unit slip
FAST = 4.0  # the model changes this many times more per sample than the data: time not in s
RMS_LIMIT = 1.0  # a fitted residual rms above this fraction of the data's range is no fit
# Units that a record in the wrong unit would be in, by the SI unit of the model: factor to SI.
SLIPS = {"Pa": {"kPa": 1e3, "MPa": 1e6, "bar": 1e5, "psi": 6894.757},
         "m": {"mm": 1e-3, "µm": 1e-6}, "m3/s": {"l/min": 1e-3 / 60}, "A": {"mA": 1e-3}}


def autocorrelation(e: np.ndarray, lags: int) -> np.ndarray:
    """Sample autocorrelation of e at lags 0 … lags (the mean removed; 1 at lag 0)."""
    d = e - e.mean()
    c0 = float(d @ d)
    if c0 == 0:
        return np.r_[1.0, np.zeros(lags)]
    return np.array([1.0] + [float(d[:-k] @ d[k:]) / c0 for k in range(1, lags + 1)])


def lags_for(n: int) -> int:
    return max(1, min(LAGS, n // 5))


def ljung_box(e: np.ndarray) -> tuple[float, float, int]:
    """Ljung-Box statistic Q = n (n + 2) Σ r_k² / (n - k) over lags_for(n) lags, its p-value
    (χ² with that many degrees of freedom) and the number of lags."""
    n = len(e)
    h = lags_for(n)
    r = autocorrelation(e, h)[1:]
    q = n * (n + 2) * float(np.sum(r ** 2 / (n - np.arange(1, h + 1))))
    return q, float(stats.chi2.sf(q, h)), h


def whiteness_warnings(experiments: list[Experiment], fitted: list[dict[str, np.ndarray]]) -> list[str]:
    """A warning for every file and output whose residual is clearly correlated."""
    out = []
    for exp, y in zip(experiments, fitted, strict=True):
        for o, meas in exp.measured.items():
            q, p, h = ljung_box(meas - y[o])
            if p < WHITENESS_P:
                out.append(f"warning: {exp.name} {o}: the residuals are correlated (Ljung-Box Q = {q:.4g} over "
                           f"{h} lags, p = {p:.2g}): the model does not explain the data to the noise level, and the "
                           "95 % intervals understate the uncertainty")
    return out


def slip(unit: str, ratio: float) -> str:
    """The unit a column apparently is in, from the ratio data / model of its magnitudes."""
    candidates = SLIPS.get(unit, {})
    if not candidates:
        return ""
    name, factor = min(candidates.items(), key=lambda kv: abs(math.log(ratio * kv[1])))
    return f"looks like {name}; " if abs(math.log10(ratio * factor)) < 0.5 else ""


def check_magnitudes(model: Model, exp: Experiment, start: dict[str, np.ndarray]) -> None:
    """InputError where a measured output's peak value is MAGNITUDE times the model's at the
    start values or more (or less): a column in kPa, MPa, mm, ..."""
    for o, meas in exp.measured.items():
        m, s = float(np.max(np.abs(meas))), float(np.max(np.abs(start[o])))
        if s == 0 or m == 0:
            continue
        ratio = m / s
        if not 1 / MAGNITUDE < ratio < MAGNITUDE:
            unit = model.unit(o)
            raise InputError(f"{exp.path}: column {o!r}: its largest value {m:.4g} is {ratio:.3g} times the model's "
                             f"({s:.4g} {unit} at the start values): {slip(unit, ratio)}the data must be SI ({unit})")


def check_time_scale(exp: Experiment, start: dict[str, np.ndarray]) -> None:
    """InputError where the model at the start values changes from one sample to the next
    FAST times more (as a fraction of its range) than the data: the samples are far
    further apart for the model than on the rig, as with time in ms."""
    step = np.diff(exp.time) > 0
    for o, meas in exp.measured.items():
        span = float(np.ptp(start[o]))
        if span == 0 or not step.any():
            continue
        data = float(np.max(np.abs(np.diff(meas))[step])) / exp.range[o]
        model = float(np.max(np.abs(np.diff(start[o]))[step])) / span
        if model > 0.3 and model > FAST * data:
            spacing = float(np.median(np.diff(exp.time)[step]))
            raise InputError(f"{exp.path}: column 'time': samples {spacing:g} s apart, and the model changes "
                             f"{o} by up to {100 * model:.0f} % of its range from one sample to the next where the "
                             f"data change by {100 * data:.0f} %: is the time in ms? It must be in s")


def check_start(model: Model, experiments: list[Experiment], start: list[dict[str, np.ndarray]]) -> None:
    """The unit checks of every rig file against the model at the start values."""
    for exp, y in zip(experiments, start, strict=True):
        check_magnitudes(model, exp, y)
        check_time_scale(exp, y)


def check_fit(model: Model, experiments: list[Experiment], fitted: list[dict[str, np.ndarray]]) -> str | None:
    """A message where a fitted residual's rms is above RMS_LIMIT of the data's range."""
    for exp, y in zip(experiments, fitted, strict=True):
        for o, meas in exp.measured.items():
            rms = float(np.sqrt(np.mean((y[o] - meas) ** 2)))
            if rms > RMS_LIMIT * exp.range[o]:
                return (f"the fit does not reproduce {exp.path}: the residual rms of {o} is {rms / exp.range[o]:.3g} "
                        f"times its range: check the file's units (SI: {model.unit(o)}) and columns; no .ssv written")
    return None

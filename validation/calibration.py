"""The parts of `validation/calibrate.py`: the model's interface read from the FMU, rig CSV
files and step-metric targets read and checked, the experiments simulated with fmpy, the
weighted residual vector, its Jacobian by forward differences on all cores, and the
statistics at the optimum (covariance, intervals, correlations).

Bad input raises InputError with a one-line message naming the file, line or column;
calibrate.py prints it and exits with code 2.
"""

import math
import os
import tomllib
from collections.abc import Callable, Collection, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.model_description import ScalarVariable

from fmpy_inputs import input_signal, real_inputs, simulate_fmu_interpolated
from metrics import step_figures

METRICS = {  # target metric -> key of metrics.step_figures
    "overshoot": "overshoot",
    "rise_time": "rise_time",
    "peak_time": "peak_time",
    "settling_time": "settling_time",
    "steady_pressure": "steady",
}
# Keys of a [[target]] other than parameter names, with their defaults (None: required).
# The inputs of HELD_INPUTS default to the FMU's start value.
TARGET_KEYS = {"current": None, "metric": None, "value": None, "tolerance": None,
               "t_step": 0.2, "t_end": 3.0, "interval": 1e-3, "output": "p_brake"}
HELD_INPUTS = ("p_supply",)  # inputs a target may set, held over its step
STEADY_TAIL = 0.1  # C(inf): mean of the last 10 % of the samples after the step
FD_STEP = 1e-3  # relative forward-difference step of the Jacobian
FAILED = 1e3  # residual norm of an experiment whose simulation failed
DELAY = "delay"  # the name of the fitted time offset in the reports
SNAP = 2e-9  # relative: times closer than this are one time (fmpy: math.isclose, 1e-9)


class InputError(Exception):
    """Bad input: the message names the file, line or column."""


class SimulationFailed(Exception):
    """The FMU refused the parameters or stopped early; the message says why."""


# --- the model -----------------------------------------------------------------------------

class Model:
    """The FMU's interface from its modelDescription.xml: variables by name, the real
    parameters, inputs and outputs, units."""

    def __init__(self, fmu: str) -> None:
        if not os.path.isfile(fmu):
            raise InputError(f"{fmu}: no such FMU (build it with `cargo xtask fmu`)")
        self.fmu = fmu
        self.md = read_model_description(fmu)
        self.var = {v.name: v for v in self.md.modelVariables}
        self.inputs = [v.name for v in self.md.modelVariables if v.causality == "input"]
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output"]
        self.units = {u.name: u for u in self.md.unitDefinitions}
        self.settings: dict[str, float] = {}  # --set: parameters and inputs fixed for every experiment

    def unit(self, name: str) -> str:
        v = self.var[name]
        return v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""

    def start(self, name: str) -> float:
        """The value set by --set, else the start value of the model description."""
        return self.settings[name] if name in self.settings else float(self.var[name].start)

    def items(self, name: str) -> dict[str, int]:
        """An enumeration's items, name -> value (empty for other types)."""
        v = self.var[name]
        if v.type != "Enumeration" or v.declaredType is None:
            return {}
        return {i.name: int(i.value) for i in v.declaredType.items}

    def setting(self, name: str, text: str, where: str) -> float:
        """`text` as a value of the parameter or input `name` (an enumeration's item by its
        value or its name), checked against the model description."""
        v = self.var.get(name)
        if v is None or v.causality != "input":
            v = self.parameter(name, where, real=False)
        items = self.items(name)
        if text in items:
            return items[text]
        try:
            value = float(text)
        except ValueError:
            names = f" or one of {', '.join(items)}" if items else ""
            raise InputError(f"{where}: {name}: not a number{names} ({text!r})") from None
        return self.check_value(name, value, where)

    def bounds(self, name: str) -> tuple[float, float]:
        v = self.var[name]
        lo = float(v.min) if v.min is not None else -math.inf
        hi = float(v.max) if v.max is not None else math.inf
        return lo, hi

    def parameter(self, name: str, where: str, real: bool = True) -> ScalarVariable:
        """Checks that `name` is a parameter (a real one if `real`); returns it."""
        v = self.var.get(name)
        if v is None or v.causality != "parameter":
            kind = f" (it is {'an' if v.causality[0] in 'aeiou' else 'a'} {v.causality})" if v is not None else ""
            raise InputError(f"{where}: unknown parameter {name!r}{kind}")
        if real and v.type != "Real":
            raise InputError(f"{where}: {name} is not a real parameter ({v.type}); only real parameters can be fitted")
        return v

    def check_value(self, name: str, value: float, where: str) -> float:
        """A value for `name` within its bounds (an integer where the variable is one)."""
        v = self.var[name]
        if v.type in ("Integer", "Enumeration"):
            if value != int(value):
                raise InputError(f"{where}: {name} = {value:g} is not an integer")
            if v.type == "Enumeration" and v.declaredType is not None:
                items = [int(i.value) for i in v.declaredType.items]
                if int(value) not in items:
                    raise InputError(f"{where}: {name} = {value:g} is not one of {items}")
                return int(value)
        lo, hi = self.bounds(name)
        if not lo <= value <= hi:
            bounds = f"[{lo:g}, {hi:g}] {self.unit(name)}".rstrip()
            raise InputError(f"{where}: {name} = {value:g} is outside its bounds {bounds}")
        return int(value) if v.type in ("Integer", "Enumeration") else float(value)


def parse_assignments(text: str, where: str, numbers: bool = True) -> dict[str, Any]:
    """`name=value,name=value` as a dict of name -> float (or -> the value's text)."""
    out = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        name, eq, value = item.partition("=")
        if not eq or not name.strip():
            raise InputError(f"{where}: expected name=value, found {item!r}")
        if not numbers:
            out[name.strip()] = value.strip()
            continue
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"{where}: {name.strip()}: not a number ({value.strip()!r})") from None
    return out


# --- rig data ------------------------------------------------------------------------------

class Experiment:
    """One rig file: sample times, the inputs at them, the measured outputs, fixed values."""

    def __init__(
        self,
        path: str,
        time: np.ndarray,
        inputs: dict[str, np.ndarray],
        measured: dict[str, np.ndarray],
        fixed: dict[str, float],
    ) -> None:
        self.path, self.name = path, os.path.splitext(os.path.basename(path))[0]
        self.time, self.inputs, self.measured, self.fixed = time, inputs, measured, fixed
        self.range = {o: float(np.ptp(y)) for o, y in measured.items()}


def read_lines(path: str) -> list[str]:
    try:
        with open(path, encoding="utf-8-sig") as f:
            return f.read().splitlines()
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read it ({e})") from None


def read_header(path: str, lines: list[str], model: Model) -> tuple[dict[str, float], list[str], int]:
    """The optional `# name=value,...` line and the column names; returns (fixed values,
    columns, index of the header line)."""
    fixed, k = {}, 0
    if lines and lines[0].lstrip().startswith("#"):
        fixed = parse_assignments(lines[0].lstrip()[1:], f"{path}: line 1")
        k = 1
    if k >= len(lines) or not lines[k].strip():
        raise InputError(f"{path}: line {k + 1}: no header row")
    columns = [c.strip().strip('"').strip() for c in lines[k].split(",")]
    if columns[0] != "time":
        if "time" in columns:
            found = f"is column {columns.index('time') + 1}"
        else:
            found = f"missing (first column {columns[0]!r})"
        raise InputError(f"{path}: line {k + 1}: the first column must be `time`; it {found}")
    for j, c in enumerate(columns[1:], 2):
        if c not in model.inputs and c not in model.outputs:
            raise InputError(f"{path}: line {k + 1}, column {j} {c!r}: not an input or output of the FMU "
                             f"(inputs {', '.join(model.inputs)}; outputs {', '.join(model.outputs)})")
        if columns.index(c) != j - 1:
            raise InputError(f"{path}: line {k + 1}, column {j} {c!r}: repeated column")
    if "current" not in columns:
        raise InputError(f"{path}: line {k + 1}: no `current` column")
    if not any(c in model.outputs for c in columns):
        raise InputError(f"{path}: line {k + 1}: no measured output column ({', '.join(model.outputs)})")
    return fixed, columns, k


def read_table(path: str, lines: list[str], columns: list[str], first: int) -> tuple[np.ndarray, list[int]]:
    """The numbers below the header as a (rows, columns) array; the line number of each row."""
    rows, numbers = [], []
    for i, line in enumerate(lines[first:], first + 1):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != len(columns):
            raise InputError(f"{path}: line {i}: {len(cells)} cells, the header has {len(columns)}")
        row = []
        for name, cell in zip(columns, cells, strict=True):
            cell = cell.strip()
            if not cell:
                raise InputError(f"{path}: line {i}, column {name!r}: empty cell")
            try:
                value = float(cell)
            except ValueError:
                raise InputError(f"{path}: line {i}, column {name!r}: not a number ({cell!r})") from None
            if not math.isfinite(value):
                raise InputError(f"{path}: line {i}, column {name!r}: {cell} is not a finite number")
            row.append(value)
        rows.append(row)
        numbers.append(i)
    if len(rows) < 2:
        raise InputError(f"{path}: fewer than two rows of data")
    return np.array(rows), numbers


def check_columns(path: str, data: np.ndarray, columns: list[str], lines_of_rows: list[int], model: Model) -> None:
    """Time not decreasing, inputs within their bounds, outputs varying (the outputs' units
    are checked against the model's outputs: residuals.check_start)."""
    t = data[:, 0]
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        k = back[0] + 1
        raise InputError(f"{path}: line {lines_of_rows[k]}: time {t[k]:g} s is before the previous row's "
                         f"{t[k - 1]:g} s (time must increase; a repeated time is a step)")
    for j, name in enumerate(columns[1:], 1):
        y = data[:, j]
        if name in model.inputs:
            lo, hi = model.bounds(name)
            bad = np.flatnonzero((y < lo) | (y > hi))
            if bad.size:
                raise InputError(f"{path}: line {lines_of_rows[bad[0]]}, column {name!r}: {y[bad[0]]:g} is outside the "
                                 f"input's bounds [{lo:g}, {hi:g}] {model.unit(name)} (the data must be SI)")
        elif np.ptp(y) == 0:
            raise InputError(f"{path}: column {name!r}: constant; its residual has no range to be scaled by")


def read_rig(path: str, model: Model, fitted: Collection[str]) -> Experiment:
    """A rig CSV file as an Experiment; `fitted` names the fitted parameters, which a
    file may not fix."""
    lines = read_lines(path)
    fixed, columns, k = read_header(path, lines, model)
    for name, value in list(fixed.items()):
        if name in model.inputs and name not in columns:
            fixed[name] = model.check_value(name, value, f"{path}: line 1")
            continue
        model.parameter(name, f"{path}: line 1", real=False)
        if name in fitted:
            raise InputError(f"{path}: line 1: {name} is fitted; a file cannot also fix it")
        fixed[name] = model.check_value(name, value, f"{path}: line 1")
    data, rows = read_table(path, lines, columns, k + 1)
    check_columns(path, data, columns, rows, model)
    col = {c: data[:, j] for j, c in enumerate(columns)}
    inputs = {}
    for name in model.inputs:
        inputs[name] = col[name] if name in col else np.full(len(data), fixed.pop(name, model.start(name)))
    measured = {c: col[c] for c in columns if c in model.outputs}
    return Experiment(path, col["time"], inputs, measured, fixed)


# --- targets -------------------------------------------------------------------------------

class Target:
    """A step metric to reach: the step experiment (a hashable key) and metric, value, tolerance."""

    def __init__(
        self, index: int, experiment: tuple, metric: str, value: float, tolerance: float, output: str
    ) -> None:
        self.index, self.experiment, self.metric = index, experiment, metric
        self.value, self.tolerance, self.output = value, tolerance, output

    def label(self) -> str:
        e = dict(self.experiment)
        fixed = ", ".join(f"{k}={v:g}" for k, v in e["fixed"])
        return f"{self.metric} of {self.output}, {e['current'] * 1e3:g} mA step" + (f" ({fixed})" if fixed else "")


def flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """TOML tables flattened to dotted keys: {spool: {W: 1}} -> {"spool.W": 1}."""
    out = {}
    for k, v in table.items():
        if isinstance(v, dict):
            out.update(flatten(v, f"{prefix}{k}."))
        else:
            out[prefix + k] = v
    return out


def read_targets(path: str, model: Model, fitted: Collection[str]) -> list[Target]:
    """The [[target]] entries of a TOML file as Targets."""
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{path}: malformed TOML: {e}") from None
    extra = [k for k in doc if k != "target"]
    if extra or not isinstance(doc.get("target"), list) or not doc["target"]:
        raise InputError(f"{path}: expected [[target]] tables only" + (f" (found {extra[0]!r})" if extra else ""))
    return [read_target(f"{path}: target {i}", i, flatten(t), model, fitted) for i, t in enumerate(doc["target"], 1)]


def read_target(where: str, index: int, entry: dict[str, Any], model: Model, fitted: Collection[str]) -> Target:
    """One [[target]]: the known keys and any parameter names, as fixed values of its experiment."""
    defaults = {**TARGET_KEYS, **{n: model.start(n) for n in HELD_INPUTS}}
    keys = {k: entry.pop(k, d) for k, d in defaults.items()}
    missing = [k for k, v in keys.items() if v is None]
    if missing:
        raise InputError(f"{where}: missing {', '.join(missing)}")
    if keys["metric"] not in METRICS:
        raise InputError(f"{where}: unknown metric {keys['metric']!r} (one of {', '.join(METRICS)})")
    if keys["output"] not in model.outputs:
        raise InputError(f"{where}: unknown output {keys['output']!r}")
    for k in ("current", "value", "tolerance", "p_supply", "t_step", "t_end", "interval"):
        if isinstance(keys[k], bool) or not isinstance(keys[k], (int, float)):
            raise InputError(f"{where}: {k} must be a number")
    if keys["tolerance"] <= 0 or keys["interval"] <= 0 or not 0 < keys["t_step"] < keys["t_end"]:
        raise InputError(f"{where}: need tolerance > 0, interval > 0 and 0 < t_step < t_end")
    model.check_value("current", keys["current"], where)
    model.check_value("p_supply", keys["p_supply"], where)
    fixed = {}
    for name, value in entry.items():
        model.parameter(name, where, real=False)
        if name in fitted:
            raise InputError(f"{where}: {name} is fitted; a target cannot also fix it")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"{where}: {name} must be a number")
        fixed[name] = model.check_value(name, value, where)
    experiment = tuple(sorted({"current": float(keys["current"]), "p_supply": float(keys["p_supply"]),
                               "t_step": float(keys["t_step"]), "t_end": float(keys["t_end"]),
                               "interval": float(keys["interval"]), "fixed": tuple(sorted(fixed.items()))}.items()))
    return Target(index, experiment, keys["metric"], float(keys["value"]), float(keys["tolerance"]), keys["output"])


# --- simulation ----------------------------------------------------------------------------

def extract_fmu(fmu: str) -> str:
    """The FMU unzipped into a temporary directory (the caller removes it)."""
    return extract(fmu)


def corners(exp: Experiment, hold: bool) -> tuple[np.ndarray, np.ndarray]:
    """The record's inputs as the corners (times, values[input, corner]) of a piecewise-linear
    function, a repeated time being a jump: the samples themselves (linear interpolation
    between them) or, held, each sample's value up to the next sample and a jump there."""
    t, u = exp.time, np.array([exp.inputs[n] for n in exp.inputs])
    if not hold:
        return t, u
    return np.repeat(t, 2)[1:], np.repeat(u, 2, axis=1)[:, :-1]


def values_at(ct: np.ndarray, cu: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The piecewise-linear function of corners (ct, cu) just before and just after each
    time of `g` (they differ at a jump); held at its first and last values outside."""
    lo, hi = np.searchsorted(ct, g, "left"), np.searchsorted(ct, g, "right")
    i = np.clip(lo, 1, len(ct) - 1)
    dt = ct[i] - ct[i - 1]
    w = np.clip(np.divide(g - ct[i - 1], dt, out=np.zeros_like(g), where=dt > 0), 0.0, 1.0)
    between = cu[:, i - 1] * (1 - w) + cu[:, i] * w
    between = np.where(g <= ct[0], cu[:, :1], np.where(g >= ct[-1], cu[:, -1:], between))
    exact = hi > lo
    left = np.where(exact, cu[:, np.minimum(lo, len(ct) - 1)], between)
    right = np.where(exact, cu[:, np.maximum(hi - 1, 0)], between)
    return left, right


def input_table(exp: Experiment, delay: float, hold: bool) -> np.ndarray:
    """fmpy's input table for a rig record: the inputs reconstructed between the samples
    (corners), delayed by `delay`, at every sample time and every corner within the record.
    Each time is written twice, (value before, value after), so that fmpy makes it an event
    and lands on it: every sample and corner is a communication point, and the slope set as
    the input derivative there is that of the segment after it. Corners within SNAP of a
    sample time are put on it, so that fmpy does not see two events 1e-9 apart."""
    ct, cu = corners(exp, hold)
    ct = ct + delay
    t = exp.time
    k = np.clip(np.searchsorted(t, ct), 1, len(t) - 1)
    nearest = np.where(np.abs(t[k] - ct) < np.abs(ct - t[k - 1]), t[k], t[k - 1])
    ct = np.where(np.abs(ct - nearest) <= SNAP * np.maximum(1.0, np.abs(ct)), nearest, ct)
    g = np.unique(np.concatenate([t, ct[(ct > t[0]) & (ct < t[-1])]]))
    left, right = values_at(ct, cu, g)
    rows = np.empty(2 * len(g), dtype=[("time", np.float64)] + [(n, np.float64) for n in exp.inputs])
    rows["time"] = np.repeat(g, 2)
    for j, n in enumerate(exp.inputs):
        rows[n][0::2], rows[n][1::2] = left[j], right[j]
    return rows


class Simulator:
    """Runs experiments with fmpy's simulate_fmu on the unzipped FMU."""

    def __init__(self, unzipped: str) -> None:
        self.md = read_model_description(os.path.join(unzipped, "modelDescription.xml"))
        self.unzipped = unzipped
        self.messages = []

    def _log(self, component: object, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        if status >= 2:
            self.messages.append(message.decode(errors="replace"))

    def run(
        self,
        table: np.ndarray,
        stop: float,
        start_values: dict[str, float],
        outputs: Sequence[str],
        interval: float,
        interpolate: bool = False,
    ) -> np.ndarray:
        """simulate_fmu from table['time'][0] to stop (with the inputs' derivatives set from
        the table if `interpolate`); SimulationFailed if the FMU refuses or stops early."""
        self.messages.clear()
        simulate = simulate_fmu_interpolated if interpolate else simulate_fmu
        try:
            r = simulate(self.unzipped, model_description=self.md, fmi_type="CoSimulation", input=table,
                         start_time=float(table["time"][0]), stop_time=stop, start_values=dict(start_values),
                         output=list(outputs), output_interval=interval, logger=self._log)
        except FMICallException as e:
            raise SimulationFailed(f"{e}: {self.messages[-1] if self.messages else 'no message'}") from None
        if r["time"][-1] < stop - 1e-9 * max(1.0, abs(stop)):
            last = self.messages[-1] if self.messages else "no message"
            raise SimulationFailed(f"stopped at t = {r['time'][-1]:.6g} s: {last}")
        return r

    def rig(
        self, exp: Experiment, params: dict[str, float], delay: float = 0.0, hold: bool = False
    ) -> dict[str, np.ndarray]:
        """The outputs at the experiment's sample times, its inputs reconstructed between
        the samples and shifted by `delay` (input_table)."""
        table = input_table(exp, delay, hold)
        t0, t1 = float(exp.time[0]), float(exp.time[-1])
        r = self.run(table, t1, params, exp.measured, max(t1 - t0, 1e-12), interpolate=True)
        idx = np.searchsorted(r["time"], exp.time, side="right") - 1
        if np.any(idx < 0) or not np.allclose(r["time"][idx], exp.time, rtol=1e-9, atol=1e-12):
            raise SimulationFailed("fmpy did not stop at every sample time")
        return {o: np.asarray(r[o][idx], dtype=float) for o in exp.measured}

    def step(
        self, experiment: tuple, params: dict[str, float], outputs: Sequence[str]
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """The step experiment of a target: time and outputs. Inputs among `params` (from
        --set) are held at their values, unless the target gives them."""
        e = dict(experiment)
        t_step, t_end, current = e["t_step"], e["t_end"], e["current"]
        rows = [(0.0, 0.0), (t_step, 0.0), (t_step, current), (t_end, current)]
        inputs = real_inputs(self.md)
        held = {**{n: v for n, v in params.items() if n in inputs}, **{n: e[n] for n in HELD_INPUTS}}
        table = input_signal(self.md, rows, **held)
        start = {n: v for n, v in {**dict(e["fixed"]), **params}.items() if n not in inputs}
        r = self.run(table, t_end, start, outputs, e["interval"])
        return r["time"], {o: np.asarray(r[o], dtype=float) for o in outputs}


def step_metrics(t: np.ndarray, y: np.ndarray, t_step: float) -> dict[str, float]:
    figures = step_figures(t, y, t_step, steady_tail=STEADY_TAIL)
    return {m: float(figures[key]) for m, key in METRICS.items()}


# --- the residual vector -------------------------------------------------------------------

class Problem:
    """The weighted residual vector of the experiments and the targets as a function of the
    fitted parameters; one task per rig file and per target experiment.

    `names` are the fitted parameters of the FMU, `fixed` the parameters and inputs set for
    every simulation (--set; a rig file's column of an input takes precedence). The rig
    records' inputs are reconstructed between their samples by linear interpolation, or held
    (`hold`), and delayed by `delay`: a time offset between the recorded inputs and outputs,
    fitted as the last element of x if `fit_delay`."""

    def __init__(
        self,
        names: list[str],
        experiments: list[Experiment],
        targets: list[Target],
        fixed: dict[str, float] | None = None,
        hold: bool = False,
        fit_delay: bool = False,
        delay: float = 0.0,
    ) -> None:
        self.parameters, self.experiments, self.targets = names, experiments, targets
        self.fixed, self.hold, self.fit_delay, self.delay = dict(fixed or {}), hold, fit_delay, delay
        self.names = names + ([DELAY] if fit_delay else [])
        self.steps = list(dict.fromkeys(t.experiment for t in targets))
        self.sizes = [sum(len(e.time) for _ in e.measured) for e in experiments]
        self.sizes += [sum(t.experiment == s for t in targets) for s in self.steps]

    def tasks(self) -> int:
        return len(self.experiments) + len(self.steps)

    def split(self, x: np.ndarray) -> tuple[dict[str, float], float]:
        """The FMU's parameter values and the delay at x."""
        params = dict(zip(self.parameters, map(float, x[:len(self.parameters)]), strict=True))
        return params, float(x[-1]) if self.fit_delay else self.delay

    def residual(self, sim: Simulator, task: int, x: np.ndarray) -> tuple[np.ndarray, dict[str, Any]]:
        """Task `task`'s part of the residual vector at x, and its curves: data files
        (simulated - measured) / (range * sqrt(samples)), targets (achieved - value) / tolerance."""
        params, delay = self.split(x)
        if task < len(self.experiments):
            exp = self.experiments[task]
            fixed = {n: v for n, v in self.fixed.items() if n not in exp.inputs}  # inputs: in the table
            y = sim.rig(exp, {**fixed, **exp.fixed, **params}, delay, self.hold)
            w = 1.0 / math.sqrt(len(exp.time))
            r = np.concatenate([(y[o] - exp.measured[o]) / exp.range[o] * w for o in exp.measured])
            return r, y
        step = self.steps[task - len(self.experiments)]
        targets = [t for t in self.targets if t.experiment == step]
        outputs = list(dict.fromkeys(t.output for t in targets))
        t, y = sim.step(step, {**self.fixed, **params}, outputs)
        achieved = {o: step_metrics(t, y[o], dict(step)["t_step"]) for o in outputs}
        r = np.array([(achieved[g.output][g.metric] - g.value) / g.tolerance for g in targets])
        return r, {"time": t, **y, "achieved": [achieved[g.output][g.metric] for g in targets]}

    def simulated(self, r: np.ndarray) -> list[dict[str, np.ndarray]]:
        """The simulated outputs of each rig file, recovered from its part of a residual vector."""
        out, k = [], 0
        for exp in self.experiments:
            n, y = len(exp.time), {}
            for o, meas in exp.measured.items():
                y[o] = meas + r[k:k + n] * exp.range[o] * math.sqrt(n)
                k += n
            out.append(y)
        return out


# --- evaluation on all cores ---------------------------------------------------------------

_WORKER = {}


def _init_worker(unzipped: str, problem: Problem) -> None:
    _WORKER["sim"] = Simulator(unzipped)
    _WORKER["problem"] = problem


def _evaluate(task: int, x: np.ndarray) -> tuple[np.ndarray | None, str | None]:
    """(residual part, None) or (None, failure message) in a worker."""
    try:
        r, _ = _WORKER["problem"].residual(_WORKER["sim"], task, x)
        return r, None
    except SimulationFailed as e:
        return None, str(e)


class Evaluator:
    """Residual vectors of many parameter points at once, each point's tasks spread over a
    process pool with one worker per core; failures reported with their parameters."""

    def __init__(self, unzipped: str, problem: Problem, report: Callable[[str], None]) -> None:
        self.problem, self.report = problem, report
        self.pool = ProcessPoolExecutor(max_workers=os.cpu_count() or 1, initializer=_init_worker,
                                        initargs=(unzipped, problem))
        self.evaluations = 0

    def close(self) -> None:
        self.pool.shutdown()

    def many(self, points: list[np.ndarray]) -> list[np.ndarray | None]:
        """For each point: the residual vector, or None if a simulation failed there."""
        jobs = [[self.pool.submit(_evaluate, k, x) for k in range(self.problem.tasks())] for x in points]
        out = []
        for x, point in zip(points, jobs, strict=True):
            parts = [f.result() for f in point]
            failed = [msg for _, msg in parts if msg is not None]
            if failed:
                values = ", ".join(f"{n}={v:.9g}" for n, v in zip(self.problem.names, x, strict=True))
                self.report(f"simulation failed at {values}: {failed[0]}")
            out.append(None if failed else np.concatenate([r for r, _ in parts]))
        self.evaluations += len(points)
        return out

    def failed_residual(self) -> np.ndarray:
        """A large finite residual for a point where a simulation failed, so the optimizer backs off."""
        return np.concatenate([np.full(n, FAILED / math.sqrt(n)) for n in self.problem.sizes])


def fd_steps(x: np.ndarray, scale: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Forward-difference steps: FD_STEP of each parameter (of its scale where it is 0),
    backwards where the forward step would leave the upper bound."""
    h = FD_STEP * np.where(x != 0, np.abs(x), scale)
    h = np.where(x + h > upper, -h, h)
    h = np.where(x + h < lower, (upper - x) / 2, h)
    return (x + h) - x


def jacobian(
    evaluator: Evaluator, x: np.ndarray, r0: np.ndarray, scale: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> np.ndarray:
    """Forward differences, all columns at once; a column whose point fails is retried in
    the other direction, and left 0 if that fails too."""
    h = fd_steps(x, scale, lower, upper)
    points = [x + h[j] * np.eye(len(x))[j] for j in range(len(x))]
    values = evaluator.many(points)
    for j, r in enumerate(values):
        back = x[j] - h[j]
        if r is None and lower[j] <= back <= upper[j]:
            h[j] = -h[j]
            values[j] = evaluator.many([x + h[j] * np.eye(len(x))[j]])[0]
    cols = [np.zeros_like(r0) if r is None else (r - r0) / h[j] for j, r in enumerate(values)]
    for j, r in enumerate(values):
        if r is None:
            evaluator.report(f"Jacobian column of {evaluator.problem.names[j]} set to 0 (simulation failed both ways)")
    return np.column_stack(cols)


# --- statistics at the optimum -------------------------------------------------------------

def rank_tolerance(rtol: float) -> float:
    """Fraction of the largest singular value of the scaled Jacobian below which a direction
    is not identifiable: each forward-difference column carries the simulation's error,
    about the integrator's relative tolerance `rtol` of the outputs, divided by the relative
    step FD_STEP; a singular value within three times that is indistinguishable from it."""
    return max(1e-8, 3.0 * rtol / FD_STEP)


def statistics(
    jac: np.ndarray, residual: np.ndarray, scale: np.ndarray, known_scale: bool, rank_tol: float
) -> dict[str, Any]:
    """Covariance of the fitted parameters, s^2 (J^T J)^-1 with s^2 = RSS / (m - n) (or 1
    when the residuals' scales are known: targets alone), through the pseudo-inverse of the
    Jacobian in units of `scale`; the parameters along its singular directions (not
    identifiable); correlations; the 95 % quantile (Student t, or normal with known scales)."""
    from scipy import stats

    m, n = jac.shape
    js = jac * scale
    _, sv, vt = np.linalg.svd(js, full_matrices=False)
    keep = sv > rank_tol * (sv[0] if sv.size and sv[0] > 0 else 1.0)
    dof = m - n
    known = known_scale or dof <= 0
    if known:
        s2, quantile = 1.0, float(stats.norm.ppf(0.975))
    else:
        s2, quantile = float(residual @ residual) / dof, float(stats.t.ppf(0.975, dof))
    inv = (vt[keep].T / sv[keep] ** 2) @ vt[keep]
    cov = s2 * inv * np.outer(scale, scale)
    null = vt[~keep]
    singular = np.any(np.abs(null) > 1e-3, axis=0) if null.size else np.zeros(n, bool)
    # Correlations from the inverse with the singular directions' variances bounded (not
    # dropped), so that parameters along such a direction show |r| = 1 with its sign.
    floor = np.maximum(sv, rank_tol * (sv[0] if sv.size and sv[0] > 0 else 1.0))
    bounded = (vt.T / floor ** 2) @ vt
    d = np.sqrt(np.diag(bounded))
    corr = bounded / np.outer(d, d)
    return {"cov": cov, "corr": corr, "singular": singular, "quantile": quantile, "s2": s2, "dof": dof, "known": known}

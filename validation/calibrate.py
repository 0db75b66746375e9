"""Fit parameters of the packaged FMU to rig data and to step-metric targets.

    python validation/calibrate.py --data RIG.csv [--data MORE.csv ...] --fit NAME[,NAME...]
        [--start NAME=VALUE,...] [--set NAME=VALUE,...] [--input-hold] [--fit-delay | --no-fit-delay]
        [--delay SECONDS] [--targets TARGETS.toml] --out FIT.ssv [--fmu PATH] [--max-evaluations N]

(`cargo xtask calibrate ...` builds the FMU and runs this with the same arguments.)

Bounded nonlinear least squares (scipy.optimize.least_squares, 'trf') on fmpy simulations of
the FMU, within the parameters' min/max of its modelDescription.xml, from their start values
or --start; --set fixes parameters of any type and inputs for every experiment. Each file is
one experiment, its inputs reconstructed between the samples by linear interpolation (the
FMU's input derivatives) or held (--input-hold), and delayed against the outputs by a fitted
offset (by default where an input jumps between two samples). Each output's residual is
divided by its measured range and by the square root of the file's number of samples, each
target's by its tolerance. The Jacobian is taken by forward differences, its columns on all
cores.

Prints the fitted values with 95 % intervals, the correlations (a warning for every pair
above 0.95), the residual rms per output, a warning for every file and output whose
residuals are not white, and the targets reached; writes FIT.ssv (SSP 1.0 parameter values,
the --set ones beside the fitted, the delay in an annotation), FIT.png (measured against
fitted, the residuals' autocorrelation) and, for each rig file, FIT.<file>.csv (the measured
and the fitted outputs at its sample times). The file formats are described in README.md
("Calibrating to your rig data"). Bad input, and units the model's outputs show to be wrong:
a one-line message, exit code 2.
"""

import argparse
import math
import os
import shutil
import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NoReturn
from xml.sax.saxutils import quoteattr

import numpy as np
from scipy.optimize import OptimizeResult, least_squares

if TYPE_CHECKING:
    from matplotlib.axes import Axes

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import calibration as C  # noqa: E402
import residuals as R  # noqa: E402

FMU = os.environ.get("BPSV_FMU", os.path.join(os.path.dirname(HERE), "target", "fmu", "BrakePressureServoValve.fmu"))
CORRELATION_WARNING = 0.95
DELAY_SAMPLES = 5  # the fitted delay's bounds, in sample spacings either way
STEP_FRACTION = 0.1  # an input changing by this fraction of its range between two samples has a step there
SI_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")  # the exponents of an SSP BaseUnit
SI_DEFAULTS = (("factor", 1.0), ("offset", 0.0))  # a BaseUnit's other attributes, written where they differ
ANNOTATION = "org.brake-pressure-servo-valve.calibration"  # the type of the .ssv's annotation
ANNOTATION_NS = "urn:brake-pressure-servo-valve:calibration"  # the namespace of its element


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise C.InputError(message)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = Parser(prog="calibrate", description="Fit FMU parameters to rig data and step-metric targets.")
    ap.add_argument("--data", action="append", default=[], metavar="RIG.csv", help="a rig file (repeatable)")
    ap.add_argument("--fit", action="append", required=True, metavar="NAME[,NAME...]", help="parameters to fit")
    ap.add_argument("--start", action="append", default=[], metavar="NAME=VALUE,...",
                    help="start values of fitted parameters")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE,...",
                    help="parameters (any type; an enumeration by value or item name) and inputs fixed for every "
                         "experiment")
    ap.add_argument("--input-hold", action="store_true",
                    help="hold each sample's inputs to the next sample (default: linear interpolation between samples)")
    ap.add_argument("--fit-delay", action=argparse.BooleanOptionalAction, default=None,
                    help="fit a time offset of the inputs against the outputs (default: when an input jumps "
                         "between two samples)")
    ap.add_argument("--delay", type=float, default=0.0, metavar="SECONDS",
                    help="that offset, or its start value when fitted (default 0)")
    ap.add_argument("--targets", metavar="TARGETS.toml", help="step-metric targets")
    ap.add_argument("--out", required=True, metavar="FIT.ssv", help="the fitted parameters (SSP parameter values)")
    ap.add_argument("--fmu", default=FMU, help=f"the FMU (default {FMU})")
    ap.add_argument("--max-evaluations", type=int, default=60,
                    help="largest number of residual evaluations (not counting the Jacobian's)")
    args = ap.parse_args(argv)
    if not args.data and not args.targets:
        raise C.InputError("nothing to fit to: give --data and/or --targets")
    if not args.out.endswith(".ssv"):
        raise C.InputError(f"--out {args.out}: the file name must end in .ssv")
    return args


def fitted_parameters(
    args: argparse.Namespace, model: C.Model
) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Names, start vector, bounds and scales of the fitted parameters."""
    names = [n.strip() for item in args.fit for n in item.split(",") if n.strip()]
    if not names or len(set(names)) != len(names):
        raise C.InputError("--fit: give each parameter once")
    for n in names:
        model.parameter(n, "--fit", real=True)
        if n in model.settings:
            raise C.InputError(f"--fit: {n} is also given by --set")
    start = {n: model.start(n) for n in names}
    for item in args.start:
        for n, v in C.parse_assignments(item, "--start").items():
            model.parameter(n, "--start", real=True)
            if n not in names:
                raise C.InputError(f"--start: {n} is not fitted (name it in --fit)")
            start[n] = model.check_value(n, v, "--start")
    x0 = np.array([start[n] for n in names])
    lower, upper = (np.array(b) for b in zip(*(model.bounds(n) for n in names), strict=True))
    span = np.where(np.isfinite(upper - lower), upper - lower, 1.0)
    scale = np.where(x0 != 0, np.abs(x0), np.where(np.abs(upper) < np.inf, 1e-3 * span, 1.0))
    return names, x0, lower, upper, scale


def settings(args: argparse.Namespace, model: C.Model) -> dict[str, float]:
    """--set NAME=VALUE,...: values checked against the model description."""
    out = {}
    for item in args.set:
        for n, text in C.parse_assignments(item, "--set", numbers=False).items():
            if n in out:
                raise C.InputError(f"--set: {n} given twice")
            out[n] = model.setting(n, text, "--set")
    return out


def check_not_set(model: C.Model, experiments: list[C.Experiment], targets: list[C.Target], toml: str) -> None:
    """A file's first line and a target may fix what --set does not."""
    for exp in experiments:
        for n in exp.fixed:
            if n in model.settings:
                raise C.InputError(f"{exp.path}: line 1: {n} is also given by --set")
    for t in targets:
        for n, _ in dict(t.experiment)["fixed"]:
            if n in model.settings:
                raise C.InputError(f"{toml}: target {t.index}: {n} is also given by --set")


def steps_between_samples(exp: C.Experiment) -> bool:
    """Whether an input jumps (by STEP_FRACTION of its range or more) between two samples."""
    dt = np.diff(exp.time)
    for u in exp.inputs.values():
        span = float(np.ptp(u))
        if span > 0 and np.any((dt > 0) & (np.abs(np.diff(u)) >= STEP_FRACTION * span)):
            return True
    return False


def delay_parameter(args: argparse.Namespace, experiments: list[C.Experiment]) -> tuple[bool, float, float]:
    """Whether the delay is fitted, its bound (DELAY_SAMPLES sample spacings, the largest
    median spacing of the files) and its scale (that spacing)."""
    spacing = max((float(np.median(d[d > 0])) for d in (np.diff(e.time) for e in experiments) if np.any(d > 0)),
                  default=0.0)
    fitted = args.fit_delay if args.fit_delay is not None else any(map(steps_between_samples, experiments))
    if fitted and not experiments:
        raise C.InputError("--fit-delay: the delay is that of rig records; give --data")
    bound = DELAY_SAMPLES * spacing
    if fitted and not -bound <= args.delay <= bound:
        raise C.InputError(f"--delay {args.delay:g}: outside the bounds of the fitted delay [{-bound:g}, {bound:g}] s "
                           f"({DELAY_SAMPLES} samples)")
    return fitted, bound, spacing


def progress_printer() -> Callable[..., None]:
    """Prints one line per iteration; on a terminal the line is overwritten."""
    tty = sys.stdout.isatty()

    def show(line: str, final: bool = False) -> None:
        if tty:
            print("\r" + line.ljust(100), end="\n" if final else "", flush=True)
        else:
            print(line, flush=True)
    return show


def fit(
    evaluator: C.Evaluator,
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    scale: np.ndarray,
    max_evaluations: int,
    on_start: Callable[[np.ndarray], None] | None = None,
) -> tuple[OptimizeResult, np.ndarray]:
    """least_squares from x0 with the parallel Jacobian; the start point must simulate (its
    residual is given to `on_start`, which may refuse the problem)."""
    names, show = evaluator.problem.names, progress_printer()
    cache = {}

    def residual(x: np.ndarray) -> np.ndarray:
        key = x.tobytes()
        if key not in cache:
            r = evaluator.many([x])[0]
            cache.clear()
            cache[key] = evaluator.failed_residual() if r is None else r
        return cache[key]

    iteration, last = [0], {}

    def jac(x: np.ndarray) -> np.ndarray:
        r0 = residual(x)
        values = " ".join(f"{n}={v:.6g}" for n, v in zip(names, x, strict=True))
        show(f"iteration {iteration[0]}: {evaluator.evaluations} evaluations, cost {0.5 * r0 @ r0:.6g}, {values}")
        iteration[0] += 1
        last["x"], last["J"] = x.copy(), C.jacobian(evaluator, x, r0, scale, lower, upper)
        return last["J"]

    r_start = evaluator.many([x0])[0]
    if r_start is None:
        raise StartFailed("the start point fails to simulate (see above); choose other --start values")
    if on_start is not None:
        on_start(r_start)
    cache[x0.tobytes()] = r_start
    result = least_squares(residual, x0, jac=jac, bounds=(lower, upper), method="trf", x_scale=scale,
                           max_nfev=max_evaluations)
    show(f"done after {iteration[0] - 1} iterations, {evaluator.evaluations} evaluations: {result.message}", final=True)
    if not np.array_equal(last.get("x"), result.x):  # the statistics need the Jacobian at the optimum
        last["J"] = C.jacobian(evaluator, result.x, result.fun, scale, lower, upper)
    return result, last["J"]


class StartFailed(Exception):
    pass


# --- reporting -----------------------------------------------------------------------------

def report_parameters(model: C.Model, names: list[str], x0: np.ndarray, x: np.ndarray, st: dict[str, Any]) -> None:
    """Name, unit, start, fitted and the 95 % interval (or 'not identifiable')."""
    print(f"\n{'parameter':<24} {'unit':<10} {'start':>14} {'fitted':>16}   95 % interval")
    for k, n in enumerate(names):
        half = st["quantile"] * math.sqrt(max(st["cov"][k, k], 0.0))
        if st["singular"][k]:
            interval = "not identifiable"
        else:
            rel = f"{100 * half / abs(x[k]):.3g} %" if x[k] != 0 else "-"
            interval = f"±{half:.6g} ({rel})  [{x[k] - half:.9g}, {x[k] + half:.9g}]"
        unit = "s" if n == C.DELAY else model.unit(n) or "-"
        print(f"{n:<24} {unit:<10} {x0[k]:>14.6g} {x[k]:>16.9g}   {interval}")
    if st["known"]:
        print("(intervals with the targets' tolerances taken as standard deviations)")


def report_correlations(names: list[str], st: dict[str, Any]) -> None:
    """The correlation matrix and a warning for each pair above CORRELATION_WARNING."""
    corr, n = st["corr"], len(names)
    if n < 2:
        return
    print("\ncorrelations")
    for i in range(n):
        print(f"{i + 1:>3} {names[i]:<24} " + " ".join(f"{corr[i, j]:>6.3f}" for j in range(i + 1)))
    for i in range(n):
        for j in range(i):
            if abs(corr[i, j]) > CORRELATION_WARNING:
                print(f"warning: {names[j]} and {names[i]} are not identifiable separately from these data "
                      f"(correlation {corr[i, j]:.3f})")


def report_residuals(model: C.Model, experiments: list[C.Experiment], fitted: list[dict[str, Any]]) -> None:
    """Residual rms per file and output, in the output's unit and relative to its range."""
    if not experiments:
        return
    print(f"\n{'file':<24} {'output':<12} {'rms':>12} {'unit':<6} {'rms / range':>12}")
    for exp, y in zip(experiments, fitted, strict=True):
        for o, meas in exp.measured.items():
            rms = float(np.sqrt(np.mean((y[o] - meas) ** 2)))
            print(f"{exp.name:<24} {o:<12} {rms:>12.5g} {model.unit(o):<6} {rms / exp.range[o]:>12.3e}")


def report_targets(problem: C.Problem, start: list[dict[str, Any]], fitted: list[dict[str, Any]]) -> None:
    """Each target: value, tolerance, achieved at the start and after the fit."""
    if not problem.targets:
        return
    print(f"\n{'target':<56} {'value':>12} {'tolerance':>10} {'start':>12} {'fitted':>12}")
    for target in problem.targets:
        k = problem.steps.index(target.experiment)
        group = [t for t in problem.targets if t.experiment == target.experiment]
        i = group.index(target)
        print(f"{target.index:>2} {target.label():<53} {target.value:>12.6g} {target.tolerance:>10.3g} "
              f"{start[k]['achieved'][i]:>12.6g} {fitted[k]['achieved'][i]:>12.6g}")


# --- files ---------------------------------------------------------------------------------

def ssv_value(model: C.Model, name: str, value: float, units: list[str]) -> str:
    """The ssv element of a value: Real (with its unit), Integer or Enumeration (by item name)."""
    v = model.var[name]
    if v.type == "Enumeration":
        item = {k: n for n, k in model.items(name).items()}.get(int(value), str(int(value)))
        return f"<ssv:Enumeration value={quoteattr(item)}/>"
    if v.type == "Integer":
        return f'<ssv:Integer value="{int(value)}"/>'
    unit = f" unit={quoteattr(model.unit(name))}" if model.unit(name) in units else ""
    return f'<ssv:Real value="{float(value)!r}"{unit}/>'


def write_ssv(path: str, model: C.Model, values: dict[str, float], note: dict[str, str]) -> None:
    """SSP 1.0 System Structure Parameter Values: the fitted and the --set values with their
    units; `note` (the record's delay, how the inputs were reconstructed) as an annotation."""
    real = [n for n in values if model.var[n].type == "Real"]
    units = [u for u in dict.fromkeys(model.unit(n) for n in real) if u in model.units]
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"',
             '    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0"'
             f' name={quoteattr(os.path.splitext(os.path.basename(path))[0])}>',
             "  <ssv:Parameters>"]
    for n, v in values.items():
        lines.append(f"    <ssv:Parameter name={quoteattr(n)}>{ssv_value(model, n, v, units)}</ssv:Parameter>")
    lines.append("  </ssv:Parameters>")
    if units:
        lines.append("  <ssv:Units>")
        for u in units:
            b = model.units[u].baseUnit
            exps = " ".join(f'{k}="{getattr(b, k)}"' for k in SI_BASE if getattr(b, k))
            extra = "".join(f' {k}="{getattr(b, k)!r}"' for k, d in SI_DEFAULTS if getattr(b, k) != d)
            unit = f"    <ssc:Unit name={quoteattr(u)}><ssc:BaseUnit {exps}{extra}/></ssc:Unit>"
            lines.append(unit.replace(" />", "/>"))
        lines.append("  </ssv:Units>")
    if note:
        attrs = " ".join(f"{k}={quoteattr(v)}" for k, v in note.items())
        lines += ["  <ssv:Annotations>", f'    <ssc:Annotation type="{ANNOTATION}">',
                  f'      <cal:Experiment xmlns:cal="{ANNOTATION_NS}" {attrs}/>', "    </ssc:Annotation>",
                  "  </ssv:Annotations>"]
    lines.append("</ssv:ParameterSet>")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def read_fit(path: str, fmu: str = FMU) -> tuple[dict[str, float], dict[str, str]]:
    """A .ssv written here, as fmpy start values (an enumeration's item name as its value),
    and its annotation (inputs: linear or hold, delay in s; empty if it has none)."""
    import xml.etree.ElementTree as ET

    from fmpy.ssp.ssd import read_ssv

    model = C.Model(fmu)
    values = {}
    for p in read_ssv(path).parameters:
        items = model.items(p.name) if p.name in model.var else {}
        values[p.name] = items[p.value] if p.value in items else int(p.value) if p.type == "Integer" else float(p.value)
    note = ET.parse(path).getroot().find(f".//{{{ANNOTATION_NS}}}Experiment")
    return values, dict(note.attrib) if note is not None else {}


def curve_path(out: str, exp: C.Experiment) -> str:
    return f"{os.path.splitext(out)[0]}.{exp.name}.csv"


def write_curves(out: str, experiments: list[C.Experiment], fitted: list[dict[str, Any]]) -> None:
    """For each rig file: time, the measured outputs and the fitted ones (name_fitted)."""
    for exp, y in zip(experiments, fitted, strict=True):
        cols = ["time"] + [c for o in exp.measured for c in (o, o + "_fitted")]
        data = [exp.time] + [a for o in exp.measured for a in (exp.measured[o], y[o])]
        with open(curve_path(out, exp), "w") as f:
            f.write(",".join(cols) + "\n")
            for row in zip(*data, strict=True):
                f.write(",".join(repr(float(v)) for v in row) + "\n")


def plot(
    path: str, model: C.Model, problem: C.Problem, start: list[dict[str, Any]], fitted: list[dict[str, Any]]
) -> None:
    """Measured against fitted and the residual's autocorrelation, a pair of panels per file
    and output; the step responses of the targets."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [(kind, k, o) for k, e in enumerate(problem.experiments) for o in e.measured for kind in ("data", "acf")]
    panels += [("target", len(problem.experiments) + k, None) for k in range(len(problem.steps))]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.8 * len(panels)), squeeze=False)
    for ax, (kind, task, output) in zip(axes[:, 0], panels, strict=True):
        if kind == "data":
            plot_data(ax, model, problem.experiments[task], output, start[task], fitted[task])
        elif kind == "acf":
            plot_autocorrelation(ax, problem.experiments[task], output, fitted[task])
        else:
            plot_targets(ax, problem, task - len(problem.experiments), start[task], fitted[task])
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_autocorrelation(ax: "Axes", exp: C.Experiment, output: str, fitted: dict[str, Any]) -> None:
    """The residual's autocorrelation with the 95 % band of white noise, ±1.96/√n."""
    e = exp.measured[output] - fitted[output]
    lags = R.lags_for(len(e))
    r = R.autocorrelation(e, lags)
    _, p, _ = R.ljung_box(e)
    ax.bar(np.arange(1, lags + 1), r[1:], width=0.6, color="C2")
    band = 1.96 / math.sqrt(len(e))
    ax.axhspan(-band, band, color="0.85", zorder=0, label="white noise, 95 %")
    ax.axhline(0.0, color="0.3", lw=0.8)
    ax.set(title=f"{exp.name}: autocorrelation of the {output} residual (Ljung-Box p = {p:.2g})",
           xlabel="lag [samples]", ylabel="r", ylim=(min(-0.3, r[1:].min() - 0.05), 1.0))
    ax.title.set_fontsize(9)
    ax.legend(fontsize=8)


def scaled(model: C.Model, name: str) -> tuple[float, str]:
    return (1e-6, "MPa") if model.unit(name) == "Pa" else (1.0, model.unit(name))


def plot_data(
    ax: "Axes", model: C.Model, exp: C.Experiment, output: str, start: dict[str, Any], fitted: dict[str, Any]
) -> None:
    f, unit = scaled(model, output)
    ax.plot(exp.time, exp.measured[output] * f, ".", ms=2, color="0.5", label="measured")
    ax.plot(exp.time, start[output] * f, "--", lw=1, label="start")
    ax.plot(exp.time, fitted[output] * f, lw=1.2, label="fitted")
    ax.set(title=f"{exp.name}: {output}", xlabel="time [s]", ylabel=f"{output} [{unit}]")
    ax.legend(fontsize=8)


def plot_targets(ax: "Axes", problem: C.Problem, k: int, start: dict[str, Any], fitted: dict[str, Any]) -> None:
    targets = [t for t in problem.targets if t.experiment == problem.steps[k]]
    for o in dict.fromkeys(t.output for t in targets):
        ax.plot(start["time"], start[o] * 1e-6, "--", lw=1, label=f"{o} start")
        ax.plot(fitted["time"], fitted[o] * 1e-6, lw=1.2, label=f"{o} fitted")
    reached = zip(targets, fitted["achieved"], strict=True)
    text = "; ".join(f"{t.metric} {a:.4g} (target {t.value:.4g})" for t, a in reached)
    e = dict(problem.steps[k])
    ax.set_xlim(max(0.0, e["t_step"] - 0.05), min(e["t_end"], e["t_step"] + 0.5))
    ax.set(title=f"{targets[0].label().split(', ', 1)[1]}: {text}", xlabel="time [s]", ylabel="[MPa]")
    ax.title.set_fontsize(9)
    ax.legend(fontsize=8)


# --- main ----------------------------------------------------------------------------------

def setup(
    args: argparse.Namespace,
) -> tuple[C.Model, C.Problem, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    model = C.Model(args.fmu)
    model.settings = settings(args, model)
    names, x0, lower, upper, scale = fitted_parameters(args, model)
    experiments = [C.read_rig(p, model, names) for p in args.data]
    targets = C.read_targets(args.targets, model, names) if args.targets else []
    check_not_set(model, experiments, targets, args.targets or "")
    fit_delay, bound, spacing = delay_parameter(args, experiments)
    if fit_delay:
        x0, lower, upper = np.r_[x0, args.delay], np.r_[lower, -bound], np.r_[upper, bound]
        scale = np.r_[scale, spacing]
    problem = C.Problem(names, experiments, targets, model.settings, hold=args.input_hold, fit_delay=fit_delay,
                        delay=args.delay)
    return model, problem, x0, lower, upper, scale


def curves(sim: C.Simulator, problem: C.Problem, x: np.ndarray) -> list[dict[str, Any]]:
    return [problem.residual(sim, k, x)[1] for k in range(problem.tasks())]


def run(args: argparse.Namespace) -> int:
    model, problem, x0, lower, upper, scale = setup(args)
    unzipped = C.extract_fmu(args.fmu)
    report = lambda line: print(line, file=sys.stderr, flush=True)  # noqa: E731
    evaluator = C.Evaluator(unzipped, problem, report)
    try:
        print(f"fitting {', '.join(problem.names)} to {len(problem.experiments)} rig file(s) and "
              f"{len(problem.targets)} target(s) on {os.cpu_count()} cores; inputs "
              f"{'held' if problem.hold else 'interpolated linearly'} between samples", flush=True)
        t0 = time.time()
        on_start = lambda r: R.check_start(model, problem.experiments, problem.simulated(r))  # noqa: E731
        result, jac = fit(evaluator, x0, lower, upper, scale, args.max_evaluations, on_start)
        print(f"{time.time() - t0:.1f} s, {evaluator.evaluations} evaluations, "
              f"{sum(problem.sizes)} residuals", flush=True)
        x = result.x
        st = C.statistics(jac, result.fun, scale, known_scale=not problem.experiments,
                          rank_tol=C.rank_tolerance(model.start("solver.rtol")))
        sim = C.Simulator(unzipped)
        start, fitted = curves(sim, problem, x0), curves(sim, problem, x)
    finally:
        evaluator.close()
        shutil.rmtree(unzipped, ignore_errors=True)
    n_exp = len(problem.experiments)
    report_parameters(model, problem.names, x0, x, st)
    report_correlations(problem.names, st)
    report_residuals(model, problem.experiments, fitted[:n_exp])
    for line in R.whiteness_warnings(problem.experiments, fitted[:n_exp]):
        print(line)
    report_targets(problem, start[n_exp:], fitted[n_exp:])
    failed = R.check_fit(model, problem.experiments, fitted[:n_exp])
    write_curves(args.out, problem.experiments, fitted[:n_exp])
    plot(os.path.splitext(args.out)[0] + ".png", model, problem, start, fitted)
    if failed:
        print(f"calibrate: {failed}", file=sys.stderr)
        return 1
    params, delay = problem.split(x)
    write_ssv(args.out, model, {**params, **model.settings}, experiment_note(problem, delay))
    print(f"\nwrote {args.out}, {os.path.splitext(args.out)[0]}.png" +
          "".join(f", {curve_path(args.out, e)}" for e in problem.experiments))
    return 0


def experiment_note(problem: C.Problem, delay: float) -> dict[str, str]:
    """What the .ssv records beside the values to reproduce the fitted curves: how the
    inputs were reconstructed between the samples and the delay of the inputs."""
    if not problem.experiments:
        return {}
    return {"inputs": "hold" if problem.hold else "linear", "delay": repr(delay),
            "delayFitted": "true" if problem.fit_delay else "false"}


def main(argv: list[str] | None = None) -> int:
    try:
        return run(parse_args(sys.argv[1:] if argv is None else argv))
    except C.InputError as e:
        print(f"calibrate: {e}", file=sys.stderr)
        return 2
    except (StartFailed, C.SimulationFailed) as e:
        print(f"calibrate: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

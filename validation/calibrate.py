"""Fit parameters of the packaged FMU to rig data and to step-metric targets.

    python validation/calibrate.py --data RIG.csv [--data MORE.csv ...] --fit NAME[,NAME...]
        [--start NAME=VALUE,...] [--targets TARGETS.toml] --out FIT.ssv [--fmu PATH]
        [--max-evaluations N]

(`cargo xtask calibrate ...` builds the FMU and runs this with the same arguments.)

Bounded nonlinear least squares (scipy.optimize.least_squares, 'trf') on fmpy simulations of
the FMU, within the parameters' min/max of its modelDescription.xml, from their start values
or --start. Each file is one experiment; each output's residual is divided by its measured
range and by the square root of the file's number of samples, each target's by its
tolerance. The Jacobian is taken by forward differences, its columns on all cores.

Prints the fitted values with 95 % intervals, the correlations (a warning for every pair
above 0.95), the residual rms per output and the targets reached; writes FIT.ssv (SSP 1.0
parameter values), FIT.png (measured against fitted) and, for each rig file, FIT.<file>.csv
(the measured and the fitted outputs at its sample times). The file formats are described in
README.md ("Calibrating to your rig data"). Bad input: a one-line message, exit code 2.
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

FMU = os.environ.get("BPSV_FMU", os.path.join(os.path.dirname(HERE), "target", "fmu", "BrakePressureServoValve.fmu"))
CORRELATION_WARNING = 0.95
SI_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")  # the exponents of an SSP BaseUnit
SI_DEFAULTS = (("factor", 1.0), ("offset", 0.0))  # a BaseUnit's other attributes, written where they differ


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise C.InputError(message)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = Parser(prog="calibrate", description="Fit FMU parameters to rig data and step-metric targets.")
    ap.add_argument("--data", action="append", default=[], metavar="RIG.csv", help="a rig file (repeatable)")
    ap.add_argument("--fit", action="append", required=True, metavar="NAME[,NAME...]", help="parameters to fit")
    ap.add_argument("--start", action="append", default=[], metavar="NAME=VALUE,...",
                    help="start values of fitted parameters")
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
) -> tuple[OptimizeResult, np.ndarray]:
    """least_squares from x0 with the parallel Jacobian; the start point must simulate."""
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
        print(f"{n:<24} {model.unit(n) or '-':<10} {x0[k]:>14.6g} {x[k]:>16.9g}   {interval}")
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

def write_ssv(path: str, model: C.Model, names: list[str], x: np.ndarray) -> None:
    """SSP 1.0 System Structure Parameter Values: the fitted parameters with their units."""
    units = [u for u in dict.fromkeys(model.unit(n) for n in names) if u in model.units]
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"',
             '    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0"'
             f' name={quoteattr(os.path.splitext(os.path.basename(path))[0])}>',
             "  <ssv:Parameters>"]
    for n, v in zip(names, x, strict=True):
        unit = f" unit={quoteattr(model.unit(n))}" if model.unit(n) in units else ""
        lines.append(f"    <ssv:Parameter name={quoteattr(n)}><ssv:Real value=\"{float(v)!r}\"{unit}/></ssv:Parameter>")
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
    lines.append("</ssv:ParameterSet>")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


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
    """Measured against fitted, one panel per file and output; the step responses of the targets."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [(k, o) for k, e in enumerate(problem.experiments) for o in e.measured]
    panels += [(len(problem.experiments) + k, None) for k in range(len(problem.steps))]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.8 * len(panels)), squeeze=False)
    for ax, (task, output) in zip(axes[:, 0], panels, strict=True):
        if output is not None:
            plot_data(ax, model, problem.experiments[task], output, start[task], fitted[task])
        else:
            plot_targets(ax, problem, task - len(problem.experiments), start[task], fitted[task])
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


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
    names, x0, lower, upper, scale = fitted_parameters(args, model)
    experiments = [C.read_rig(p, model, names) for p in args.data]
    targets = C.read_targets(args.targets, model, names) if args.targets else []
    return model, C.Problem(names, experiments, targets), x0, lower, upper, scale


def curves(sim: C.Simulator, problem: C.Problem, x: np.ndarray) -> list[dict[str, Any]]:
    return [problem.residual(sim, k, x)[1] for k in range(problem.tasks())]


def run(args: argparse.Namespace) -> None:
    model, problem, x0, lower, upper, scale = setup(args)
    unzipped = C.extract_fmu(args.fmu)
    report = lambda line: print(line, file=sys.stderr, flush=True)  # noqa: E731
    evaluator = C.Evaluator(unzipped, problem, report)
    try:
        print(f"fitting {', '.join(problem.names)} to {len(problem.experiments)} rig file(s) and "
              f"{len(problem.targets)} target(s) on {os.cpu_count()} cores", flush=True)
        t0 = time.time()
        result, jac = fit(evaluator, x0, lower, upper, scale, args.max_evaluations)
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
    report_targets(problem, start[n_exp:], fitted[n_exp:])
    write_ssv(args.out, model, problem.names, x)
    write_curves(args.out, problem.experiments, fitted[:n_exp])
    plot(os.path.splitext(args.out)[0] + ".png", model, problem, start, fitted)
    print(f"\nwrote {args.out}, {os.path.splitext(args.out)[0]}.png" +
          "".join(f", {curve_path(args.out, e)}" for e in problem.experiments))


def main(argv: list[str] | None = None) -> int:
    try:
        run(parse_args(sys.argv[1:] if argv is None else argv))
    except C.InputError as e:
        print(f"calibrate: {e}", file=sys.stderr)
        return 2
    except (StartFailed, C.SimulationFailed) as e:
        print(f"calibrate: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

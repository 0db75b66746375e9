"""The FMU's compatibility folder in the FMI Cross-Check layout (FMI-CROSS-CHECK-RULES.md of
modelica/fmi-cross-check, 9.1.4-9.1.5 and Appendix B):

    <out>/fmus/2.0/<cs|me>/linux64/BrakePressureServoValve-rs/<crate version>/<model>/
        <model>.fmu  <model>_in.csv  <model>_ref.csv  <model>_ref.opt  ReadMe.txt

one <model> per experiment of the paper (validation/rig.py EXPERIMENTS) and valve, for
co-simulation (cs/) and Model Exchange (me/), the same FMU in both. The layout has FMI 1.0
and 2.0 only (fmpy's validate_vendor_repo skips any other version): the FMI 3.0 FMU has no
place in it. The format
has no place for parameter values (the opt file holds StartTime, StopTime, StepSize, RelTol;
the input file only inputs), so each valve is an FMU whose default is that valve: the
project's FMU for the TSBPSV (`valve` = 1), and for the prototype the same source built with
the prototype as the start value of `valve` (`BPSV_VALVE=prototype`, build.rs; its own GUID).
ReadMe.txt says which.

The reference of each model is the FMU itself simulated by fmpy from that model's own
_in.csv and _ref.opt, so any importer reading the two files the same way reproduces it: in
co-simulation the inputs linear between the samples, sampled at each communication step of
StepSize and held over it, the FMU's default start values; in Model Exchange fmpy's CVode
(relative tolerance RelTol) integrating the FMU's derivatives, the inputs linear between the
samples, a repeated time an input event, a row every StepSize. StepSize is the interval at
which fmpy's own cross-check runner samples the FMU (step_size below).

    python validation/compat.py [--fmu FMU] --prototype-fmu FMU [--out DIR]     (cargo xtask compat)

checks the folder with fmpy.cross_check.validate_vendor_repo and exits with the number of
problems it found.
"""

import argparse
import os
import shutil
import sys
import textwrap
import tomllib
from collections.abc import Sequence

import fmpy
import numpy as np
from fmpy.util import read_csv as read_cross_check_csv
from fmpy.util import read_ref_opt_file

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from fmpy_inputs import input_signal, simulate_fmu_interpolated  # noqa: E402
from rig import EXPERIMENTS, FMU, REPO, TITLES, write_csv  # noqa: E402

TOOL = "BrakePressureServoValve-rs"
# The interfaces: the layout's folder and fmpy's fmi_type.
INTERFACES = {"cs": "CoSimulation", "me": "ModelExchange"}
VALVES = {1: "TSBPSV", 2: "prototype"}  # the items of `valve`: the default of each FMU
# At most 10 columns (the rules' recommendation): time and nine outputs.
OUTPUTS = ["p_brake", "p_port_B", "p_return", "p_relief", "p_pilot", "x_spool", "theta", "y_piston", "Q_brake"]
REL_TOL = 1e-6  # the FMU's solver.rtol start value (it uses its own tolerance)


def crate_version() -> str:
    with open(os.path.join(REPO, "Cargo.toml"), "rb") as f:
        return tomllib.load(f)["package"]["version"]


def tool_dir(out: str, interface: str = "cs", version: str | None = None) -> str:
    """<out>/fmus/2.0/<interface>/linux64/<tool>/<version>."""
    return os.path.join(out, "fmus", "2.0", interface, "linux64", TOOL, version or crate_version())


def interface_of(model_dir: str) -> str:
    """"cs" or "me": the layout's folder the model is in (six levels up)."""
    return os.path.normpath(model_dir).split(os.sep)[-5]


def model_name(valve: int, experiment: str) -> str:
    return f"{VALVES[valve]}_{experiment}"


def default_valve(fmu: str) -> int:
    """The start value of the FMU's `valve`, the valve its runs simulate."""
    v = next(v for v in fmpy.read_model_description(fmu).modelVariables if v.name == "valve")
    return int(v.start)


def resimulate(fmu: str, model_dir: str, outputs: Sequence[str] = OUTPUTS) -> np.ndarray:
    """The FMU simulated by fmpy from the model folder's _in.csv and _ref.opt, through the
    folder's interface: start and stop time, output interval (and in co-simulation the
    communication step) StepSize, tolerance RelTol (in Model Exchange CVode's)."""
    name = os.path.basename(model_dir)
    opt = read_ref_opt_file(os.path.join(model_dir, f"{name}_ref.opt"))
    inputs = read_cross_check_csv(os.path.join(model_dir, f"{name}_in.csv"))
    fmi_type = INTERFACES[interface_of(model_dir)]
    solver = {"solver": "CVode"} if fmi_type == "ModelExchange" else {}
    return fmpy.simulate_fmu(fmu, fmi_type=fmi_type, input=inputs, output=list(outputs),
                             start_time=opt["StartTime"], stop_time=opt["StopTime"],
                             output_interval=opt["StepSize"], relative_tolerance=opt["RelTol"], **solver)


def step_size(fmu: str, stop: float) -> float:
    """The communication step: the interval at which fmpy's cross-check runner samples a
    co-simulation FMU whatever StepSize says (simulate_fmu without output_interval: the
    DefaultExperiment's stepSize, doubled until at most 1000 intervals; 4 ms over 3 s, 8 ms
    over 5 s). Held over each step, the ramp's input and so its result depend on the step
    (a step input's do not): this way importers that follow StepSize and that runner agree."""
    interval = float(fmpy.read_model_description(fmu).defaultExperiment.stepSize)
    while stop / interval > 1000:
        interval *= 2
    return interval


def write_opt(path: str, stop: float, step: float) -> None:
    with open(path, "w") as f:
        f.write(f"StartTime, 0.0\nStopTime, {stop!r}\nStepSize, {step!r}\nRelTol, {REL_TOL!r}\n")


def write_model(fmu: str, tool: str, experiment: str) -> str:
    """One model folder under `tool` (of cs/ or me/): FMU, input, options, reference (every
    communication point, or every StepSize), ReadMe.txt."""
    valve = default_valve(fmu)
    name = model_name(valve, experiment)
    folder = os.path.join(tool, name)
    os.makedirs(folder)
    shutil.copyfile(fmu, os.path.join(folder, f"{name}.fmu"))
    points, stop = EXPERIMENTS[experiment]
    inputs = input_signal(fmu, points)
    write_csv(os.path.join(folder, f"{name}_in.csv"), inputs.dtype.names, inputs)
    step = step_size(fmu, stop)
    write_opt(os.path.join(folder, f"{name}_ref.opt"), stop, step)
    result = resimulate(fmu, folder)
    write_csv(os.path.join(folder, f"{name}_ref.csv"), ["time"] + OUTPUTS, result, digits=12)
    with open(os.path.join(folder, "ReadMe.txt"), "w") as f:
        if interface_of(folder) == "me":
            f.write(readme_me(name, valve, experiment, step))
        else:
            f.write(readme(name, valve, experiment, step, staircase_difference(fmu, experiment, result, step)))
    return folder


def staircase_difference(fmu: str, experiment: str, held: np.ndarray, step: float) -> dict[str, float]:
    """How far the reference (inputs held over each step) lies from the same run with the
    inputs interpolated (fmi2SetRealInputDerivatives): {output: largest |difference| as a
    fraction of the output's range}."""
    points, stop = EXPERIMENTS[experiment]
    smooth = simulate_fmu_interpolated(fmu, input=input_signal(fmu, points), output=OUTPUTS, stop_time=stop,
                                       output_interval=step, relative_tolerance=REL_TOL)
    return {n: float(np.max(np.abs(smooth[n] - held[n])) / max(np.ptp(smooth[n]), 1e-300)) for n in OUTPUTS}


def paragraphs(*texts: str) -> str:
    return "\n\n".join(textwrap.fill(" ".join(t.split()), 88) for t in texts) + "\n"


def interpolation_note(difference: dict[str, float]) -> str:
    if max(difference.values()) < 1e-12:
        return """The inputs are constant between their steps: an importer that sets the input
        derivatives (fmi2SetRealInputDerivatives) gets the same result."""
    worst = max(difference, key=difference.get)
    return f"""An importer that sets the input derivatives (fmi2SetRealInputDerivatives, order
    1) runs the inputs exactly as the table gives them instead of as a staircase whose
    every jump starts a transient: its p_brake differs from this reference by up to
    {100 * difference["p_brake"]:.2g} % of p_brake's range, its {worst} by up to
    {100 * difference[worst]:.2g} % of {worst}'s range. This reference is the staircase's
    result, the one importers that hold the inputs compute; it is not the response to the
    smooth ramp."""


def common_paragraphs(name: str, valve: int, experiment: str, interface: str) -> tuple[str, str, str]:
    """What the ReadMe.txt of both interfaces says: who exported the FMU, the experiment,
    the parameters."""
    points, stop = EXPERIMENTS[experiment]
    corners = ", ".join(f"({t:g} s, {1e3 * i:g} mA)" for t, i in points)
    return (
        f"""Exported by {TOOL} {crate_version()}, the reference FMU (FMI 2.0 {interface},
        linux64) of the two-stage jet-pipe brake pressure servo valve of Zhang et al.,
        Processes 2021, 9, 979. {name}.fmu is {fmu_origin(valve)}, byte for byte, under this
        model's name; its modelIdentifier is BrakePressureServoValve. It provides
        co-simulation and Model Exchange; this folder is for {interface}.""",
        f"""Experiment: supply 15 MPa (p_supply), no load (F_load = 0), the current (A) through
        the corners {corners}, linear between them, a repeated time being a step; 0 to
        {stop:g} s. The FMU starts in the equilibrium of its start inputs.""",
        f"""Parameters: none are set; the FMU runs with its start values. The valve type is the
        parameter `valve` (1 = TSBPSV, 2 = prototype), here {valve} = {VALVES[valve]} by its
        start value. The cross-check format has no place for parameter values (_ref.opt
        holds StartTime, StopTime, StepSize and RelTol, _in.csv only inputs), so each valve
        has its own FMU whose default it is.""",
    )


def title_of(name: str, valve: int, experiment: str) -> str:
    title = f"{name}: {TITLES[experiment]} of the {VALVES[valve]} valve"
    return title + "\n" + "=" * len(title) + "\n\n"


def readme_me(name: str, valve: int, experiment: str, step: float) -> str:
    return title_of(name, valve, experiment) + paragraphs(
        *common_paragraphs(name, valve, experiment, "Model Exchange"),
        f"""Reference ({name}_ref.csv): computed with FMPy {fmpy.__version__} (simulate_fmu,
        fmi_type ModelExchange, solver CVode: BDF, relative tolerance RelTol = {REL_TOL:g},
        absolute tolerances RelTol times the nominal values of the continuous states) from
        {name}_in.csv and {name}_ref.opt alone: the inputs linear between the samples, each
        repeated time an input event (Event Mode, the new inputs, CVode restarted), a row
        every StepSize = {1e3 * step:g} ms. The FMU has 76 continuous states and no event
        indicators; an input set in Event Mode to a new value is reported by
        fmi2NewDiscreteStates as valuesOfContinuousStatesChanged, so importers that restart
        their integrator only when told so restart it at the steps. The inputs being
        continuous between the samples, the ramp's result is the response to the smooth
        ramp, not to the staircase of the co-simulation folder's reference.""",
        """Produced by `cargo xtask compat` (validation/compat.py) in the project's
        repository and checked with `python -m fmpy.cross_check.validate_vendor_repo`.""")


def readme(name: str, valve: int, experiment: str, step: float, difference: dict[str, float]) -> str:
    return title_of(name, valve, experiment) + paragraphs(
        *common_paragraphs(name, valve, experiment, "co-simulation"),
        f"""Reference ({name}_ref.csv): computed with FMPy {fmpy.__version__} (simulate_fmu)
        from {name}_in.csv and {name}_ref.opt alone: communication step and output interval
        StepSize = {1e3 * step:g} ms, each input interpolated linearly at the start of a communication
        step and held over it (no input derivatives), input steps landed on exactly; the
        FMU's own integrator (Radau IIA, order 5, error-controlled, rtol = RelTol =
        solver.rtol = {REL_TOL:g}); a row at every communication point. StepSize is the
        interval at which FMPy's cross-check runner (python -m fmpy.cross_check
        --simulate) samples this FMU whatever the opt file says, so that it and importers
        that communicate every StepSize compute the same result.""",
        interpolation_note(difference),
        """Produced by `cargo xtask compat` (validation/compat.py) in the project's
        repository and checked with `python -m fmpy.cross_check.validate_vendor_repo`.""")


def fmu_origin(valve: int) -> str:
    if valve == 1:
        return "the project's BrakePressureServoValve.fmu"
    return ("the project's BrakePressureServoValve.fmu built with the prototype as the start value "
            "of `valve` (BPSV_VALVE=prototype, target/fmu/prototype/; its own GUID)")


def produce(fmus: list[str], out: str, me_experiments: Sequence[str] = tuple(EXPERIMENTS)) -> list[str]:
    """The compatibility folder under `out` for every experiment of every FMU in `fmus` (one
    per valve, each with that valve as its default), in co-simulation and, for
    `me_experiments` (all but in the tests: 4 to 7 s of CVode each), Model Exchange;
    returns the model folders."""
    valves = [default_valve(f) for f in fmus]
    if len(set(valves)) != len(valves):
        raise ValueError(f"two FMUs with the same default valve: {fmus}")
    models = []
    for interface, experiments in (("cs", tuple(EXPERIMENTS)), ("me", me_experiments)):
        tool = tool_dir(out, interface)
        shutil.rmtree(tool, ignore_errors=True)
        os.makedirs(tool)
        models += [write_model(fmu, tool, experiment) for fmu in fmus for experiment in experiments]
    return models


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu", default=FMU, help="the FMU (default valve: TSBPSV)")
    parser.add_argument("--prototype-fmu", required=True, help="the FMU built with BPSV_VALVE=prototype")
    parser.add_argument("--out", default=os.path.join(REPO, "target", "compat"))
    args = parser.parse_args(argv)
    for folder in produce([args.fmu, args.prototype_fmu], args.out):
        print(folder)
    from fmpy.cross_check.validate_vendor_repo import validate_repo

    fmus, results, problems = validate_repo(args.out)
    print(f"validate_vendor_repo: {len(problems)} problems in {fmus} FMUs and {results} results")
    for p in problems:
        print(p)
    return min(len(problems), 255)


if __name__ == "__main__":
    sys.exit(main())

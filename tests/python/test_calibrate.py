"""validation/calibrate.py (`cargo xtask calibrate`): parameters recovered from rig data
made with the FMU itself at known perturbed values plus seeded noise, an unidentifiable
pair reported, SSP parameter values that reproduce the fitted curve through fmpy, a
targets-only fit, the FMU failing during a fit, and every kind of bad input.

The truth is always a perturbation of the FMU's own start values, so that retuning the
model does not invalidate the tests. The FMU is $BPSV_FMU or target/fmu/BrakePressureServoValve.fmu.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.ssp.ssd import read_ssv

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "validation"))
import calibrate  # noqa: E402
import calibration  # noqa: E402
from fmpy_inputs import input_signal, simulate_fmu_interpolated  # noqa: E402
from metrics import step_figures  # noqa: E402

FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))
CALIBRATE = os.path.join(REPO, "validation", "calibrate.py")
T_STEP, T_END, DT = 0.05, 0.8, 1e-3  # s: short experiments
NOISE = 0.005  # of the range of p_brake


@pytest.fixture(scope="module")
def start():
    assert os.path.isfile(FMU), f"{FMU} is missing: build it with `cargo xtask fmu`"
    md = read_model_description(FMU)
    return {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"}


def step_table(current: float, t_step: float = T_STEP, t_end: float = T_END) -> np.ndarray:
    return input_signal(FMU, [(0.0, 0.0), (t_step, 0.0), (t_step, current), (t_end, current)])


def simulate_step(params: dict[str, float], current: float, t_step: float = T_STEP, t_end: float = T_END) -> np.ndarray:
    return simulate_fmu(FMU, fmi_type="CoSimulation", input=step_table(current, t_step, t_end), start_values=params,
                        output=["p_brake"], stop_time=t_end, output_interval=DT)


def write_rig(path: Path, params: dict[str, float], current: float, seed: int, repeated_time: bool = True) -> Path:
    """A rig file of a step at T_STEP made with the FMU at `params`, noise NOISE of the range.
    The step as a repeated time (current before and after it), or as a jump between samples."""
    r = simulate_step(params, current)
    rng = np.random.default_rng(seed)
    p = r["p_brake"] + rng.normal(0.0, NOISE * np.ptp(r["p_brake"]), len(r))
    with open(path, "w") as f:
        f.write("time,current,p_brake\n")
        for t, pb in zip(r["time"].tolist(), p.tolist(), strict=True):
            if abs(t - T_STEP) < 1e-9 and repeated_time:
                f.write(f"{t!r},0.0,{pb!r}\n")
            f.write(f"{t!r},{current if t >= T_STEP - 1e-9 else 0.0!r},{pb!r}\n")
    return path


def run(*args: object, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, CALIBRATE, "--fmu", FMU, *map(str, args)],
                          capture_output=True, text=True, timeout=timeout)


def intervals(stdout: str) -> dict[str, tuple[float, float | None]]:
    """{name: (fitted, half width)} from the printed table; half width None if not identifiable."""
    out = {}
    for line in stdout.splitlines():
        m = re.match(r"^(\S+)\s+\S+\s+\S+\s+(\S+)\s+(?:±(\S+) \(|(not identifiable))", line)
        if m:
            out[m.group(1)] = (float(m.group(2)), float(m.group(3)) if m.group(3) else None)
    return out


def fitted_values(ssv: Path) -> dict[str, float]:
    return {p.name: float(p.value) for p in read_ssv(str(ssv)).parameters}


def check_recovered(result: subprocess.CompletedProcess, truth: dict[str, float], ssv: Path) -> None:
    assert result.returncode == 0, result.stderr
    printed, values = intervals(result.stdout), fitted_values(ssv)
    assert set(printed) == set(truth) == set(values), result.stdout
    for name, true in truth.items():
        fitted, half = printed[name]
        assert fitted == pytest.approx(values[name], rel=1e-8)
        assert half is not None and 0 < half < 0.2 * abs(values[name]), (name, result.stdout)
        assert abs(values[name] - true) <= half, (name, true, values[name], half, result.stdout)


def rms_per_range(stdout: str) -> list[float]:
    """rms / range of each file's p_brake residual, from the printed table."""
    return [float(m.group(1)) for m in re.finditer(r"^\S+\s+p_brake\s+\S+\s+Pa\s+(\S+)$", stdout, re.M)]


@pytest.fixture(scope="module")
def two_parameter_fit(start, tmp_path_factory):
    d = tmp_path_factory.mktemp("two")
    truth = {"spool.W": 1.15 * start["spool.W"], "actuator.B_seal": 0.8 * start["actuator.B_seal"]}
    rig = write_rig(d / "step40.csv", truth, 0.04, seed=1)
    result = run("--data", rig, "--fit", "spool.W,actuator.B_seal", "--out", d / "fit.ssv")
    return truth, d, result


def test_two_parameters_from_one_experiment(two_parameter_fit):
    truth, d, result = two_parameter_fit
    check_recovered(result, truth, d / "fit.ssv")
    # at the noise floor, with one progress line per iteration
    assert rms_per_range(result.stdout) == [pytest.approx(NOISE, rel=0.15)]
    assert re.search(r"^iteration 1: \d+ evaluations, cost ", result.stdout, re.M)
    assert (d / "fit.png").stat().st_size > 10_000


def test_four_parameters_from_two_experiments(start, tmp_path):
    factors = {"spool.W": 1.15, "actuator.B_seal": 0.8, "jet_pipe.r": 1.05, "spool.K": 0.9}
    truth = {n: f * start[n] for n, f in factors.items()}
    # 20 mA with the step as a jump to the new value at the sample of the step, 40 mA with
    # it as a repeated time: held inputs reconstruct both exactly (no delay to fit)
    a = write_rig(tmp_path / "step20.csv", truth, 0.02, seed=2, repeated_time=False)
    b = write_rig(tmp_path / "step40.csv", truth, 0.04, seed=3)
    result = run("--data", a, "--data", b, "--fit", ",".join(truth), "--input-hold", "--no-fit-delay",
                 "--out", tmp_path / "fit.ssv")
    check_recovered(result, truth, tmp_path / "fit.ssv")
    assert rms_per_range(result.stdout) == [pytest.approx(NOISE, rel=0.15)] * 2


def test_product_kq_r_is_reported_as_not_identifiable(start, tmp_path):
    # jet_pipe.kq and jet_pipe.r enter the model only as their product
    truth = {"jet_pipe.kq": 1.05 * start["jet_pipe.kq"], "spool.W": 1.1 * start["spool.W"]}
    rig = write_rig(tmp_path / "step40.csv", truth, 0.04, seed=4)
    result = run("--data", rig, "--fit", "jet_pipe.kq,jet_pipe.r,spool.W", "--out", tmp_path / "fit.ssv")
    assert result.returncode == 0, result.stderr
    assert re.search(r"^warning: jet_pipe.kq and jet_pipe.r are not identifiable separately from these data "
                     r"\(correlation -?\d\.\d+\)$", result.stdout, re.M), result.stdout
    assert result.stdout.count("not identifiable separately") == 1, result.stdout
    printed = intervals(result.stdout)
    assert printed["jet_pipe.kq"][1] is None and printed["jet_pipe.r"][1] is None, result.stdout
    fitted, half = printed["spool.W"]
    assert abs(fitted - truth["spool.W"]) <= half < 0.2 * fitted
    values = fitted_values(tmp_path / "fit.ssv")
    product = truth["jet_pipe.kq"] * start["jet_pipe.r"]
    assert values["jet_pipe.kq"] * values["jet_pipe.r"] == pytest.approx(product, rel=0.01)


def test_fit_ssv_applied_with_fmpy_reproduces_the_fitted_curve(two_parameter_fit):
    _, d, result = two_parameter_fit
    assert result.returncode == 0, result.stderr
    ssv = read_ssv(str(d / "fit.ssv"))  # validates against the SSP 1.0 schema
    assert all(p.type == "Real" and p.unit for p in ssv.parameters)
    start_values, note = calibrate.read_fit(str(d / "fit.ssv"), FMU)
    # a step at a repeated time: the delay is not fitted, the inputs are interpolated
    assert note == {"inputs": "linear", "delay": "0.0", "delayFitted": "false"}
    # the rig file's rows as fmpy's input table (a repeated time is a step), as README shows
    rig = np.genfromtxt(d / "step40.csv", delimiter=",", names=True)
    table = input_signal(FMU, list(zip(rig["time"], rig["current"], strict=True)))
    r = simulate_fmu_interpolated(FMU, input=table, start_values=start_values, output=["p_brake"],
                                  stop_time=rig["time"][-1], output_interval=DT)
    curve = np.genfromtxt(d / "fit.step40.csv", delimiter=",", names=True)
    times, keep = np.unique(curve["time"], return_index=True)
    np.testing.assert_allclose(r["time"], times, rtol=0, atol=1e-12)
    fitted = curve["p_brake_fitted"][keep]
    assert np.max(np.abs(r["p_brake"] - fitted)) <= 1e-9 * np.ptp(fitted)


def overshoot(params: dict[str, float], current: float = 0.04) -> float:
    r = simulate_step(params, current, t_step=0.2, t_end=3.0)
    return step_figures(r["time"], r["p_brake"], 0.2, steady_tail=0.1)["overshoot"]


def test_targets_alone_reach_an_overshoot(tmp_path):
    goal = float(overshoot({"valve": 1}) + 0.01)
    toml = tmp_path / "targets.toml"
    toml.write_text(f'[[target]]\nvalve = 1\ncurrent = 0.04\nmetric = "overshoot"\nvalue = {goal!r}\n'
                    'tolerance = 0.002\n')
    result = run("--targets", toml, "--fit", "spool.W", "--out", tmp_path / "fit.ssv")
    assert result.returncode == 0, result.stderr
    values = fitted_values(tmp_path / "fit.ssv")
    assert overshoot({"valve": 1, **values}) == pytest.approx(goal, abs=2e-4)
    assert (tmp_path / "fit.png").is_file()


def test_a_start_point_the_fmu_cannot_simulate_is_an_error(tmp_path, start):
    rig = write_rig(tmp_path / "step40.csv", {}, 0.04, seed=5)
    text = rig.read_text()
    rig.write_text("# solver.max_steps=3\n" + text)
    result = run("--data", rig, "--fit", "spool.W", "--out", tmp_path / "fit.ssv")
    assert result.returncode == 1
    assert re.search(r"simulation failed at spool.W=\S+: ", result.stderr), result.stderr
    assert result.stderr.strip().splitlines()[-1].startswith("calibrate: the start point fails")


class StubEvaluator:
    """A residual r(x) = x - 1 that cannot be evaluated above x = 1.5 (like an FMU failing there)."""

    def __init__(self) -> None:
        self.problem = type("P", (), {"names": ["a"], "sizes": [1]})()
        self.evaluations, self.messages = 0, []

    def report(self, line: str) -> None:
        self.messages.append(line)

    def many(self, points: list[np.ndarray]) -> list[np.ndarray | None]:
        self.evaluations += len(points)
        return [None if x[0] > 1.5 else np.array([x[0] - 1.0]) for x in points]

    def failed_residual(self) -> np.ndarray:
        return np.array([calibration.FAILED])


def test_failures_during_the_fit_are_backed_off_from():
    ev = StubEvaluator()
    x = np.array([1.5 - 1e-4])
    jac = calibration.jacobian(ev, x, np.array([x[0] - 1]), np.array([1.0]), np.array([0.0]), np.array([10.0]))
    assert jac[0, 0] == pytest.approx(1.0)  # the forward point failed, the backward one did not
    result, _ = calibrate.fit(ev, np.array([0.2]), np.array([0.0]), np.array([10.0]), np.array([0.2]), 60)
    assert result.x[0] == pytest.approx(1.0, abs=1e-6)


GOOD = "time,current,p_brake\n0,0,6e5\n0.001,0.04,6.5e5\n0.002,0.04,7e5\n"


@pytest.mark.parametrize("name, text, args, expected", [
    ("no_time", "t,current,p_brake\n0,0,6e5\n0.001,0,6e5\n", [],
     r"no_time.csv: line 1: the first column must be `time`"),
    ("time_second", "current,time,p_brake\n0,0,6e5\n", [], r"time_second.csv: line 1: .*`time`; it is column 2"),
    ("time_back", GOOD + "0.0015,0.04,7e5\n", [], r"time_back.csv: line 5: time 0.0015 s is before"),
    ("unknown_column", "time,current,p_brak\n0,0,6e5\n", [], r"unknown_column.csv: line 1, column 3 'p_brak'"),
    ("nan", GOOD.replace("6.5e5", "nan"), [], r"nan.csv: line 3, column 'p_brake': nan is not a finite number"),
    ("empty", GOOD.replace("6.5e5", " "), [], r"empty.csv: line 3, column 'p_brake': empty cell"),
    ("mpa", "time,current,p_brake\n0,0,0.6\n0.001,0.04,0.65\n", [],
     r"mpa.csv: column 'p_brake': .*looks like MPa; the data must be SI \(Pa\)"),
    ("ma", GOOD.replace("0.04", "40"), [], r"ma.csv: line 3, column 'current': 40 is outside"),
    ("comment", "# spool.WW=1\n" + GOOD, [], r"comment.csv: line 1: unknown parameter 'spool.WW'"),
    ("fit_unknown", GOOD, ["--fit", "spool.WW"], r"--fit: unknown parameter 'spool.WW'"),
    ("fit_input", GOOD, ["--fit", "p_supply"], r"--fit: unknown parameter 'p_supply' \(it is an input\)"),
    ("fit_enum", GOOD, ["--fit", "valve"], r"--fit: valve is not a real parameter \(Enumeration\)"),
    ("fit_integer", GOOD, ["--fit", "brake_line.segments"],
     r"--fit: brake_line.segments is not a real parameter \(Integer\)"),
    ("start_unknown", GOOD, ["--start", "spool.WW=1"], r"--start: unknown parameter 'spool.WW'"),
    ("start_bounds", GOOD, ["--start", "spool.W=1"], r"--start: spool.W = 1 is outside its bounds \[0.0001, 0.1\] m"),
    ("start_nan", GOOD, ["--start", "spool.W=abc"], r"--start: spool.W: not a number \('abc'\)"),
    ("set_enum", GOOD, ["--set", "valve=3"], r"--set: valve = 3 is not one of \[1, 2\]"),
    ("set_item", GOOD, ["--set", "valve=proto"], r"--set: valve: not a number or one of TSBPSV, prototype \('proto'\)"),
    ("set_integer", GOOD, ["--set", "brake_line.segments=2.5"], r"--set: brake_line.segments = 2.5 is not an integer"),
    ("set_unknown", GOOD, ["--set", "spool.WW=1"], r"--set: unknown parameter 'spool.WW'"),
    ("set_output", GOOD, ["--set", "p_brake=1"], r"--set: unknown parameter 'p_brake' \(it is an output\)"),
    ("set_bounds", GOOD, ["--set", "p_supply=1e9"], r"--set: p_supply = 1e\+09 is outside its bounds"),
    ("set_fitted", GOOD, ["--set", "spool.W=0.003"], r"--fit: spool.W is also given by --set"),
    ("set_twice", GOOD, ["--set", "valve=1", "--set", "valve=2"], r"--set: valve given twice"),
    ("set_and_file", "# valve=1\n" + GOOD, ["--set", "valve=2"],
     r"set_and_file.csv: line 1: valve is also given by --set"),
    ("delay_bounds", GOOD, ["--fit-delay", "--delay", "0.01"],
     r"--delay 0.01: outside the bounds of the fitted delay \[-0.005, 0.005\] s \(5 samples\)"),
    ("missing", None, [], r"missing.csv: no such file"),
    ("toml_bad", GOOD, ["--targets", "{dir}/bad.toml"], r"bad.toml: malformed TOML: .*line 2"),
    ("toml_metric", GOOD, ["--targets", "{dir}/metric.toml"], r"metric.toml: target 1: unknown metric 'overshot'"),
    ("toml_param", GOOD, ["--targets", "{dir}/param.toml"], r"param.toml: target 1: unknown parameter 'spool.WW'"),
])
def test_bad_input_is_one_line_and_exit_code_2(tmp_path, name, text, args, expected):
    (tmp_path / "bad.toml").write_text('[[target]]\ncurrent = = 0.04\n')
    (tmp_path / "metric.toml").write_text(
        '[[target]]\ncurrent = 0.04\nmetric = "overshot"\nvalue = 0.05\ntolerance = 0.01\n'
    )
    (tmp_path / "param.toml").write_text('[[target]]\ncurrent = 0.04\nmetric = "overshoot"\nvalue = 0.05\n'
                                         'tolerance = 0.01\nspool.WW = 1\n')
    rig = tmp_path / f"{name}.csv"
    if text is not None:
        rig.write_text(text)
    args = [a.replace("{dir}", str(tmp_path)) for a in args]
    if "--fit" not in args:
        args += ["--fit", "spool.W"]
    result = run("--data", rig, *args, "--out", tmp_path / "fit.ssv", timeout=60)
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("calibrate: "), result.stderr
    assert re.search(expected, lines[0]), lines[0]
    assert not (tmp_path / "fit.ssv").exists()

"""Calibration on records as a data-acquisition system makes them: made by the FMU itself,
the current's step between two samples (the record shows the old value at the sample before
the step, the new one at the sample after it), the outputs delayed by ACQUISITION_DELAY
against the inputs, sampled at 1 kHz or 5 kHz, with NOISE of the range on p_brake. The
parameters are recovered within their printed intervals (and within 3 % for spool.W and
actuator.Kg), and the delay with them; the whiteness warning appears where a parameter left
out of the fit is far from the truth, and not otherwise; `--set valve=2` calibrates the
prototype. Then the reconstruction of the inputs between the samples, the whiteness test
and the unit checks on their own.
"""

import os
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from test_calibrate import FMU, NOISE, intervals, rms_per_range, run

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                                "validation"))
import calibrate  # noqa: E402
import calibration  # noqa: E402
import residuals  # noqa: E402
from fmpy_inputs import input_signal, simulate_fmu_interpolated  # noqa: E402

ACQUISITION_DELAY = 7e-4  # s, of the outputs against the inputs
T_STEP = 0.0503  # s: between two samples at 1 kHz (0.3 of the way) and at 5 kHz (half way)
WARNING = "the residuals are correlated"


def write_record(path: Path, params: dict[str, float], current: float, rate: float, seed: int,
                 t_end: float = 0.3, header: str = "") -> Path:
    """A record of a step to `current` at T_STEP made with the FMU at `params`: the FMU's
    output on a 0.1 ms grid, read ACQUISITION_DELAY late at the samples of `rate`."""
    table = input_signal(FMU, [(0.0, 0.0), (T_STEP, 0.0), (T_STEP, current), (t_end, current)])
    r = simulate_fmu(FMU, fmi_type="CoSimulation", input=table, start_values=params, output=["p_brake"],
                     stop_time=t_end, output_interval=1e-4)
    fine, last = np.unique(r["time"][::-1], return_index=True)  # after the event at the step
    t = np.arange(round(t_end * rate) + 1) / rate
    p = np.interp(t - ACQUISITION_DELAY, fine, r["p_brake"][::-1][last])
    p += np.random.default_rng(seed).normal(0.0, NOISE * np.ptp(p), len(p))
    with open(path, "w") as f:
        f.write(header + "time,current,p_brake\n")
        for row in zip(t.tolist(), np.where(t >= T_STEP, current, 0.0).tolist(), p.tolist(), strict=True):
            f.write(",".join(map(repr, row)) + "\n")
    return path


def expected_delay(rate: float) -> float:
    """The delay that centres the reconstructed ramp of the current on the recorded step:
    the ramp runs from the sample before T_STEP to the one after it."""
    before = np.floor(T_STEP * rate) / rate
    return ACQUISITION_DELAY + T_STEP - (before + 0.5 / rate)


def check(result, truth: dict[str, float], ssv: Path, close: float = 0.03) -> dict[str, tuple[float, float]]:
    """Each parameter within its interval and within `close` of the truth (spool.W and
    actuator.Kg), the delay printed with its interval; no whiteness warning."""
    assert result.returncode == 0, result.stderr
    printed, (values, _) = intervals(result.stdout), calibrate.read_fit(str(ssv), FMU)
    assert set(printed) == set(truth) | {"delay"}, result.stdout
    for name, true in truth.items():
        fitted, half = printed[name]
        assert fitted == pytest.approx(values[name], rel=1e-8)
        assert half is not None and abs(fitted - true) <= half, (name, true, fitted, half, result.stdout)
        if name in ("spool.W", "actuator.Kg"):
            assert fitted == pytest.approx(true, rel=close), (name, result.stdout)
    assert WARNING not in result.stdout, result.stdout
    return printed


@pytest.fixture(scope="module")
def start() -> dict[str, float]:
    md = read_model_description(FMU)
    return {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"}


@pytest.fixture(scope="module")
def truth(start):
    return {"spool.W": 1.2 * start["spool.W"], "actuator.Kg": 0.8 * start["actuator.Kg"]}


@pytest.fixture(scope="module")
def record_1khz(truth, tmp_path_factory):
    return write_record(tmp_path_factory.mktemp("rig") / "step40.csv", truth, 0.04, 1000, seed=11)


def test_two_parameters_and_the_delay_from_a_1khz_record(truth, record_1khz, tmp_path):
    result = run("--data", record_1khz, "--fit", "spool.W,actuator.Kg", "--out", tmp_path / "fit.ssv")
    printed = check(result, truth, tmp_path / "fit.ssv")
    delay, half = printed["delay"]
    assert abs(delay - expected_delay(1000)) <= half < 2e-4, result.stdout  # fitted by default: a step between samples
    assert rms_per_range(result.stdout) == [pytest.approx(NOISE, rel=0.15)]
    start_values, note = calibrate.read_fit(str(tmp_path / "fit.ssv"), FMU)
    assert note["inputs"] == "linear" and float(note["delay"]) == pytest.approx(delay, rel=1e-6)
    # applied as README says, the .ssv reproduces the fitted curve
    exp = calibration.read_rig(str(record_1khz), calibration.Model(FMU), [])
    table = calibration.input_table(exp, float(note["delay"]), note["inputs"] == "hold")
    r = simulate_fmu_interpolated(FMU, input=table, start_values=start_values, output=["p_brake"],
                                  stop_time=exp.time[-1], output_interval=exp.time[-1] - exp.time[0])
    curve = np.genfromtxt(tmp_path / "fit.step40.csv", delimiter=",", names=True)
    at_samples = r["p_brake"][np.searchsorted(r["time"], exp.time, side="right") - 1]
    np.testing.assert_array_equal(at_samples, curve["p_brake_fitted"])


def test_four_parameters_from_records_at_5khz_and_1khz(start, tmp_path):
    factors = {"spool.W": 1.2, "actuator.Kg": 0.8, "actuator.B_seal": 0.8, "jet_pipe.r": 1.05}
    truth = {n: f * start[n] for n, f in factors.items()}
    a = write_record(tmp_path / "step20.csv", truth, 0.02, 5000, seed=12, t_end=0.15)
    b = write_record(tmp_path / "step40.csv", truth, 0.04, 1000, seed=13)
    result = run("--data", a, "--data", b, "--fit", ",".join(truth), "--out", tmp_path / "fit.ssv")
    printed = check(result, truth, tmp_path / "fit.ssv")
    delay, half = printed["delay"]
    # one delay for both files, between the one of each
    assert expected_delay(1000) - half <= delay <= expected_delay(5000) + half, result.stdout


def test_a_parameter_left_far_from_the_truth_makes_the_residuals_correlated(truth, record_1khz, tmp_path):
    # actuator.Kg not fitted, at half its true value: spool.W alone cannot make up for it
    result = run("--data", record_1khz, "--fit", "spool.W", "--set", f"actuator.Kg={0.5 * truth['actuator.Kg']!r}",
                 "--out", tmp_path / "fit.ssv")
    assert result.returncode == 0, result.stderr
    assert re.search(r"^warning: step40 p_brake: the residuals are correlated \(Ljung-Box Q = \S+ over 20 lags, "
                     r"p = \S+\): the model does not explain the data to the noise level, and the 95 % intervals "
                     r"understate the uncertainty$", result.stdout, re.M), result.stdout
    values, _ = calibrate.read_fit(str(tmp_path / "fit.ssv"), FMU)
    assert values["actuator.Kg"] == 0.5 * truth["actuator.Kg"]  # recorded beside the fitted one


def test_held_inputs_and_the_delay_together(truth, record_1khz, tmp_path):
    # held, the recorded step is at the first sample after it, 0.051 s: with the acquisition
    # delay that is where the step is in the outputs' time, and the fitted delay is 0
    result = run("--data", record_1khz, "--fit", "spool.W,actuator.Kg", "--input-hold", "--out", tmp_path / "fit.ssv")
    printed = check(result, truth, tmp_path / "fit.ssv")
    delay, half = printed["delay"]
    assert abs(delay - (T_STEP + ACQUISITION_DELAY - 0.051)) <= half < 2e-4, result.stdout
    _, note = calibrate.read_fit(str(tmp_path / "fit.ssv"), FMU)
    assert note["inputs"] == "hold"


def test_set_valve_2_calibrates_the_prototype(start, tmp_path):
    truth = {"spool.W": 1.15 * start["spool.W"]}
    rig = write_record(tmp_path / "proto.csv", {"valve": 2, **truth}, 0.04, 1000, seed=14, t_end=0.25)
    result = run("--data", rig, "--fit", "spool.W", "--set", "valve=prototype", "--out", tmp_path / "fit.ssv")
    check(result, truth, tmp_path / "fit.ssv", close=0.01)
    ssv = (tmp_path / "fit.ssv").read_text()
    assert '<ssv:Parameter name="valve"><ssv:Enumeration value="prototype"/></ssv:Parameter>' in ssv
    values, _ = calibrate.read_fit(str(tmp_path / "fit.ssv"), FMU)
    assert values["valve"] == 2
    # the TSBPSV cannot explain the prototype's record
    wrong = run("--data", rig, "--fit", "spool.W", "--set", "valve=1", "--out", tmp_path / "wrong.ssv")
    assert WARNING in wrong.stdout, wrong.stdout


# --- the parts on their own ----------------------------------------------------------------

def experiment(time: list[float], current: list[float]) -> calibration.Experiment:
    t = np.array(time)
    inputs = {"current": np.array(current), "p_supply": np.full(len(t), 15e6)}
    return calibration.Experiment("x.csv", t, inputs, {"p_brake": np.linspace(0.0, 1.0, len(t))}, {})


@pytest.mark.parametrize("hold, delay, rows", [
    # a jump between samples: a ramp across them; a repeated time: a step there
    (False, 0.0, [(0, 0, 0), (1, 0, 0), (2, 4, 4), (3, 4, 8), (4, 8, 8)]),
    # held: each value to the next sample, a step there
    (True, 0.0, [(0, 0, 0), (1, 0, 0), (2, 0, 4), (3, 4, 8), (4, 8, 8)]),
    # delayed by 0.5: the corners half-way, the samples interpolated
    (False, 0.5, [(0, 0, 0), (0.5, 0, 0), (1, 0, 0), (1.5, 0, 0), (2, 2, 2), (2.5, 4, 4), (3, 4, 4),
                  (3.5, 4, 8), (4, 8, 8)]),
])
def test_inputs_between_samples(hold, delay, rows):
    exp = experiment([0, 1, 2, 3, 3, 4], [0, 0, 4, 4, 8, 8])
    table = calibration.input_table(exp, delay, hold)
    assert np.all(table["p_supply"] == 15e6)
    got = [(a["time"], a["current"], b["current"]) for a, b in zip(table[0::2], table[1::2], strict=True)]
    assert np.all(table["time"][0::2] == table["time"][1::2])
    np.testing.assert_allclose(np.array(got), np.array(rows, dtype=float), atol=1e-12)


def test_ljung_box_tells_white_noise_from_a_correlated_residual():
    rng = np.random.default_rng(3)
    white = rng.normal(size=800)
    smooth = np.convolve(white, np.ones(5) / 5, mode="same")
    assert residuals.ljung_box(white)[1] > 0.01
    assert residuals.ljung_box(smooth)[1] < 1e-10
    assert residuals.ljung_box(white[:40])[2] == 8  # a fifth of the samples for short records


@pytest.mark.parametrize("scale, column, expected", [
    (1e-3, "p_brake", r"column 'p_brake': its largest value \S+ is 0.00\d* times the model's .*: looks like kPa; "
                      r"the data must be SI \(Pa\)"),
    (1e-5, "p_brake", r"looks like bar; the data must be SI \(Pa\)"),
    (1e3, "time", r"column 'time': samples 1 s apart, and the model changes p_brake by up to \d+ % .*: "
                  r"is the time in ms\? It must be in s"),
])
def test_unit_slips_are_caught(truth, record_1khz, tmp_path, scale, column, expected):
    data = np.genfromtxt(record_1khz, delimiter=",", names=True)
    data[column] *= scale
    slip = tmp_path / "slip.csv"
    np.savetxt(slip, np.column_stack([data[n] for n in data.dtype.names]), delimiter=",",
               header=",".join(data.dtype.names), comments="")
    result = run("--data", slip, "--fit", "spool.W", "--out", tmp_path / "fit.ssv", timeout=120)
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and re.search(expected, lines[0]), lines
    assert not (tmp_path / "fit.ssv").exists()


def test_a_fit_far_above_the_range_is_no_fit():
    exp = experiment([0, 1, 2, 3], [0, 0, 4, 4])
    model = calibration.Model(FMU)
    assert residuals.check_fit(model, [exp], [{"p_brake": exp.measured["p_brake"] + 0.5}]) is None
    message = residuals.check_fit(model, [exp], [{"p_brake": exp.measured["p_brake"] + 3.0}])
    assert message is not None and "the residual rms of p_brake is 3 times its range" in message


def test_an_input_set_for_every_experiment_is_the_default_of_the_targets():
    model = calibration.Model(FMU)
    model.settings = {"p_supply": 10e6}
    toml = Path(os.environ.get("TMPDIR", "/tmp")) / f"set_input_{os.getpid()}.toml"
    toml.write_text('[[target]]\ncurrent = 0.04\nmetric = "steady_pressure"\nvalue = 1e7\ntolerance = 1e5\n'
                    't_end = 0.5\n')
    try:
        targets = calibration.read_targets(str(toml), model, [])
    finally:
        toml.unlink()
    assert dict(targets[0].experiment)["p_supply"] == 10e6  # the target's default is the --set value
    unzipped = calibration.extract_fmu(FMU)
    try:
        sim = calibration.Simulator(unzipped)
        steady = {}
        for supply in (10e6, 15e6):
            experiment = tuple(sorted({**dict(targets[0].experiment), "p_supply": supply}.items()))
            _, y = sim.step(experiment, {}, ["p_brake"])
            steady[supply] = y["p_brake"][-1]
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    assert steady[10e6] < 0.8 * steady[15e6]

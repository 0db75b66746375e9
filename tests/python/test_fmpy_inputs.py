"""Input interpolation in fmpy (validation/fmpy_inputs.py): fmpy 0.3.32's own
set_input_derivatives fails for this FMU's three real inputs; the helper sets them, follows
the 40 mA ramp as the integrator-exact solution does (a master loop setting the exact
slope, at rtol 1e-9) far better than fmpy's held-input staircase (the time spent in doStep
is printed, not asserted), and changes nothing where the inputs are constant between jumps.
"""

import os
import sys
import time
from collections.abc import Sequence

import numpy as np
import pytest
from fmpy import extract, instantiate_fmu, read_model_description, simulate_fmu
from fmpy.model_description import ModelDescription

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "validation"))
from fmpy_inputs import InterpolatingInput, input_signal, simulate_fmu_interpolated  # noqa: E402
from rig import EXPERIMENTS, Rig  # noqa: E402

FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))
H = 1e-3  # s, communication step and output interval


@pytest.fixture(scope="module")
def fmu():
    assert os.path.isfile(FMU), f"{FMU} is missing: build it with `cargo xtask fmu`"
    md = read_model_description(FMU)
    return md, extract(FMU)


def run(
    fmu: tuple[ModelDescription, str],
    interpolate: bool,
    experiment: str,
    outputs: Sequence[str] = ("p_brake", "current"),
) -> tuple[np.ndarray, float, float]:
    """One simulate_fmu run (with the helper or fmpy's staircase) on a fresh instance whose
    doStep is timed; returns the result, the seconds spent in doStep and in the whole run."""
    md, unzipped = fmu
    instance = instantiate_fmu(unzipped, md, "CoSimulation")
    spent = [0.0]
    do_step = instance.doStep

    def timed(**kwargs: float) -> int:
        t0 = time.perf_counter()
        status = do_step(**kwargs)
        spent[0] += time.perf_counter() - t0
        return status

    instance.doStep = timed
    points, stop = EXPERIMENTS[experiment]
    simulate = simulate_fmu_interpolated if interpolate else simulate_fmu
    t0 = time.perf_counter()
    try:
        r = simulate(unzipped, input=input_signal(md, points), output=list(outputs), stop_time=stop, output_interval=H,
                     model_description=md, fmu_instance=instance)
    finally:
        instance.freeInstance()
    return r, spent[0], time.perf_counter() - t0


def exact_ramp() -> np.ndarray:
    """p_brake on the 1 ms grid over the 40 mA ramp, the FMU given the exact slope of each
    segment (fmi2SetRealInputDerivatives) at solver.rtol 1e-9."""
    points, stop = EXPERIMENTS["ramp_40mA"]
    tc, ic = (np.array(c) for c in zip(*points, strict=True))
    rig = Rig(FMU)
    s = rig.instance(1, 0.0, params={"solver.rtol": 1e-9})
    cur, pb = rig.vr["current"], rig.vr["p_brake"]
    out = [s.getReal([pb])[0]]
    try:
        for k in range(int(round(stop / H))):
            t = k * H
            seg = min(np.searchsorted(tc, t + 0.5 * H) - 1, len(tc) - 2)
            s.setReal([cur], [float(np.interp(t, tc, ic))])
            s.setRealInputDerivatives([cur], [1], [(ic[seg + 1] - ic[seg]) / (tc[seg + 1] - tc[seg])])
            s.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            out.append(s.getReal([pb])[0])
    finally:
        rig.release(s)
        rig.close()
    return np.array(out)


def test_fmpy_own_input_derivatives_fail_for_three_real_inputs(fmu):
    """The fmpy bug the helper works around (fmpy 0.3.23 ... 0.3.32, pinned in xtask)."""
    md, unzipped = fmu
    points, stop = EXPERIMENTS["ramp_40mA"]
    with pytest.raises(ValueError, match="same size"):
        simulate_fmu(unzipped, model_description=md, input=input_signal(md, points), output=["p_brake"], stop_time=stop,
                     output_interval=H, set_input_derivatives=True)


def test_slope_of_the_segment_ahead():
    inp = InterpolatingInput.__new__(InterpolatingInput)
    inp.t = np.array([0.0, 1.0, 1.0, 2.0, 4.0])
    table = np.array([[0.0, 0.0, 1.0, 3.0, 3.0]])
    assert [inp.slope(t, table)[0] for t in (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0)] == [0, 0, 2, 2, 0, 0, 0, 0]
    assert inp.slope(2.0 - 1e-15, table)[0] == 0.0  # a corner reached with round-off


def test_ramp_interpolated_agrees_with_the_exact_solution(fmu):
    """The errors are asserted; the times in doStep are printed (`-s`), not asserted: a wall
    clock is a benchmark's (README's table), not a test's."""
    exact = exact_ramp()
    span = np.ptp(exact)
    best = {}
    for interpolate in (True, False):
        runs = [run(fmu, interpolate, "ramp_40mA") for _ in range(2)]
        r = runs[0][0]
        assert len(r) == len(exact)
        error = np.max(np.abs(r["p_brake"] - exact))
        best[interpolate] = (error, min(s for _, s, _ in runs), min(w for _, _, w in runs))
        if interpolate:
            points, _ = EXPERIMENTS["ramp_40mA"]
            corner_times, corner_currents = zip(*points, strict=True)
            assert np.allclose(r["current"], np.interp(r["time"], corner_times, corner_currents), rtol=0, atol=1e-12)
    (err_i, time_i, wall_i), (err_h, time_h, wall_h) = best[True], best[False]
    print(f"\n40 mA ramp, 1 ms: interpolated error {err_i:.3g} Pa, {1e3 * time_i:.1f} ms in doStep, "
          f"{1e3 * wall_i:.0f} ms in all; "
          f"held {err_h:.3g} Pa, {1e3 * time_h:.1f} ms in doStep, {1e3 * wall_h:.0f} ms in all (range {span:.4g} Pa)")
    assert err_i < 1e-5 * span
    assert err_h > 20 * err_i


def test_steps_unchanged(fmu):
    """Between the jumps of a step input the slope is 0: the helper's run is fmpy's."""
    a, b = run(fmu, True, "step_40mA")[0], run(fmu, False, "step_40mA")[0]
    assert np.max(np.abs(a["p_brake"] - b["p_brake"])) <= 1e-9 * np.ptp(b["p_brake"])

"""The compatibility folder in the FMI Cross-Check layout (validation/compat.py, `cargo xtask
compat`), co-simulation (cs/) and Model Exchange (me/): fmpy's checker of vendor
repositories finds no problem in it, and fmpy, simulating each FMU from nothing but its
folder's _in.csv and _ref.opt, reproduces its _ref.csv. Also the way fmpy's own cross-check
runner simulates it (which ignores StepSize for co-simulation and picks its own output
interval) passes the cross-check comparison, and the Model Exchange references of the steps
pass it against the co-simulation ones.
"""

import os
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.cross_check import validate_result
from fmpy.cross_check.validate_vendor_repo import read_csv as read_checked_csv
from fmpy.cross_check.validate_vendor_repo import validate_repo
from fmpy.util import read_csv, read_ref_opt_file

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "validation"))
import compat  # noqa: E402
from fmpy_inputs import input_signal  # noqa: E402
from rig import EXPERIMENTS  # noqa: E402

FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))
# The same source built with the prototype as the default valve (BPSV_VALVE=prototype).
PROTOTYPE_FMU = os.environ.get("BPSV_FMU_PROTOTYPE",
                               os.path.join(REPO, "target", "fmu", "prototype", "BrakePressureServoValve.fmu"))
FMUS = {"TSBPSV": FMU, "prototype": PROTOTYPE_FMU}
# Model Exchange's folders in the tests (`cargo xtask compat` writes every experiment): the
# 40 mA step (CVode takes 4 s of the 3 s step, 7 s of the 5 s ramp).
ME_EXPERIMENTS = ("step_40mA",)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    for f in FMUS.values():
        assert os.path.isfile(f), f"{f} is missing: build both with `cargo xtask compat` (or `cargo xtask test`)"
    out = tmp_path_factory.mktemp("compat")
    models = compat.produce(list(FMUS.values()), str(out), ME_EXPERIMENTS)
    return out, models


def test_each_fmu_defaults_to_its_valve_and_differs_only_there():
    """The prototype's FMU is the same binary interface but for the start of `valve`: the
    same variables in the same order, every other start value equal, its own GUID."""
    a, b = (read_model_description(FMUS[k]) for k in ("TSBPSV", "prototype"))
    assert (compat.default_valve(FMU), compat.default_valve(PROTOTYPE_FMU)) == (1, 2)
    assert a.guid != b.guid
    assert [v.name for v in a.modelVariables] == [v.name for v in b.modelVariables]
    differ = [v.name for v, w in zip(a.modelVariables, b.modelVariables, strict=True) if v.start != w.start]
    assert differ == ["valve"]
    # and it runs the prototype: as the default FMU does when given valve = 2, bit for bit
    inp = input_signal(FMU, [(0.0, 0.04), (0.2, 0.04)])
    run = lambda f, **kw: simulate_fmu(f, input=inp, stop_time=0.2, output=["p_brake", "x_spool"], **kw)  # noqa: E731
    mine, given = run(PROTOTYPE_FMU), run(FMU, start_values={"valve": 2})
    assert np.array_equal(mine["p_brake"], given["p_brake"]) and np.array_equal(mine["x_spool"], given["x_spool"])
    assert not np.array_equal(mine["p_brake"], run(FMU)["p_brake"])


def files(model_dir: str) -> dict[str, str]:
    name = os.path.basename(model_dir)
    return {k: os.path.join(model_dir, name + k) for k in (".fmu", "_in.csv", "_ref.csv", "_ref.opt")}


def in_interface(models: list[str], interface: str) -> list[str]:
    return [m for m in models if compat.interface_of(m) == interface]


def test_layout(folder):
    out, models = folder
    assert sorted(os.listdir(os.path.join(out, "fmus", "2.0"))) == ["cs", "me"]
    for interface in ("cs", "me"):
        tool = os.path.join(out, "fmus", "2.0", interface, "linux64", "BrakePressureServoValve-rs",
                            compat.crate_version())
        experiments = EXPERIMENTS if interface == "cs" else ME_EXPERIMENTS
        assert sorted(os.listdir(tool)) == sorted(f"{v}_{e}" for v in FMUS for e in experiments)
        assert len(in_interface(models, interface)) == len(FMUS) * len(experiments)
    for m in models:
        name = os.path.basename(m)
        assert sorted(os.listdir(m)) == sorted(["ReadMe.txt"] + [name + k for k in files(m)])
        with open(FMUS[name.split("_")[0]], "rb") as a, open(files(m)[".fmu"], "rb") as b:
            assert a.read() == b.read()


def test_validate_vendor_repo_finds_no_problem(folder):
    out, _ = folder
    fmus, results, problems = validate_repo(str(out))
    assert (fmus, results, problems) == (len(FMUS) * (len(EXPERIMENTS) + len(ME_EXPERIMENTS)), 0, [])
    run = subprocess.run([sys.executable, "-m", "fmpy.cross_check.validate_vendor_repo", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0 and "0 problems found" in run.stdout, run.stdout + run.stderr


def test_csv_and_opt_follow_the_rules(folder):
    """Appendix B of the rules: quoted names of the model description, time first and
    rising, at most 10 columns, covering StartTime to StopTime, below 1 MB; the opt file
    holds exactly the four required keys, one `key, value` per line."""
    _, models = folder
    md = read_model_description(FMU)
    causality = {v.name: v.causality for v in md.modelVariables}
    for m in models:
        f = files(m)
        with open(f["_ref.opt"]) as opt:
            keys = [line.split(",")[0] for line in opt.read().splitlines()]
        assert keys == ["StartTime", "StopTime", "StepSize", "RelTol"]
        opt = read_ref_opt_file(f["_ref.opt"])
        for key, wanted in (("_in.csv", "input"), ("_ref.csv", "output")):
            with open(f[key]) as csv:
                header = csv.readline().rstrip("\n").split(",")
            assert all(h.startswith('"') and h.endswith('"') for h in header)
            names = [h.strip('"') for h in header]
            assert names[0] == "time" and all(causality[n] == wanted for n in names[1:])
            assert os.path.getsize(f[key]) < 1e6
            t = read_checked_csv(f[key], variable_names=list(causality))["time"]
            assert np.all(np.diff(t) >= 0) and t[0] == opt["StartTime"]
        assert len(names) <= 10 and t[-1] == opt["StopTime"]
        assert sorted(names[1:]) == sorted(compat.OUTPUTS)


def test_fmpy_reproduces_each_reference_from_its_files(folder):
    """simulate_fmu from the folder's _in.csv and _ref.opt (StepSize as communication step,
    RelTol as tolerance; in me/ CVode's), compared with _ref.csv at its rows: within 1e-6 of
    each variable's range. Of Model Exchange (4 s of CVode per run) the TSBPSV's."""
    _, models = folder
    me = [m for m in in_interface(models, "me") if os.path.basename(m).startswith("TSBPSV_")]
    assert len(me) == len(ME_EXPERIMENTS)
    for m in in_interface(models, "cs") + me:
        f = files(m)
        opt = read_ref_opt_file(f["_ref.opt"])
        ref = read_csv(f["_ref.csv"])
        names = ref.dtype.names[1:]
        me = {"fmi_type": "ModelExchange", "solver": "CVode"} if compat.interface_of(m) == "me" else {}
        r = simulate_fmu(f[".fmu"], input=read_csv(f["_in.csv"]), output=list(names), start_time=opt["StartTime"],
                         stop_time=opt["StopTime"], output_interval=opt["StepSize"], relative_tolerance=opt["RelTol"],
                         **me)
        idx = np.searchsorted(r["time"], ref["time"] - 1e-9)
        assert np.allclose(r["time"][idx], ref["time"], rtol=0, atol=1e-9)
        for n in names:
            span = max(np.ptp(ref[n]), 1e-300)
            assert np.max(np.abs(r[n][idx] - ref[n])) <= 1e-6 * span, (m, n)


def test_fmpy_cross_check_runner_passes(folder):
    """The simulation of `python -m fmpy.cross_check --simulate` (simulate_fmu with
    step_size, no output_interval: 4 ms over the steps, 8 ms over the ramp) lies within
    the cross-check's epsilon band of every co-simulation reference. (For an FMU with both
    interfaces that runner simulates co-simulation, in me/ too.)"""
    _, models = folder
    for m in in_interface(models, "cs"):
        f = files(m)
        opt = read_ref_opt_file(f["_ref.opt"])
        ref = read_checked_csv(f["_ref.csv"])
        r = simulate_fmu(f[".fmu"], validate=False, step_size=opt["StepSize"], stop_time=opt["StopTime"],
                         input=read_csv(f["_in.csv"]), output=list(ref.dtype.names[1:]))
        assert validate_result(result=r, reference=ref, t_start=opt["StartTime"], t_stop=opt["StopTime"]) is None, m


def test_model_exchange_references_pass_against_the_co_simulation_ones(folder):
    """The cross-check comparison of each step's Model Exchange reference (fmpy's CVode)
    with its co-simulation reference (the FMU's Radau IIA): passed. (The ramp's are
    different experiments: the co-simulation's inputs are held over each step, a staircase.)"""
    _, models = folder
    steps = [m for m in in_interface(models, "me") if "_step_" in m]
    assert len(steps) == len(FMUS) * len(ME_EXPERIMENTS)
    for m in steps:
        cs = m.replace(os.sep + "me" + os.sep, os.sep + "cs" + os.sep)
        opt = read_ref_opt_file(files(m)["_ref.opt"])
        me_ref, cs_ref = read_checked_csv(files(m)["_ref.csv"]), read_checked_csv(files(cs)["_ref.csv"])
        problem = validate_result(result=me_ref, reference=cs_ref, t_start=opt["StartTime"], t_stop=opt["StopTime"])
        assert problem is None, (m, problem)

"""The valve FMU leaves a Python process cleanly: loaded, instantiated, run and freed by fmpy
(FMI 2.0 co-simulation and Model Exchange, FMI 3.0 co-simulation, FMU states left live at
fmi2FreeInstance, logging on), then the interpreter exits normally, with glibc's and
Python's heap checks on, and under valgrind no error has a frame in the FMU's library.

This is the regression test of the abort at interpreter shutdown that conftest.py's
os._exit works around: TESTING.md ("The shutdown abort") shows that abort to come from the
pythonfmu FMUs of test_cosim.py, not from this library; these tests keep it so.
"""

import os
import re
import shutil
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FMU2 = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))
FMU3 = os.environ.get("BPSV_FMU3", os.path.join(os.path.dirname(FMU2), "fmi3", "BrakePressureServoValve.fmu"))

# The child: every way fmpy loads and unloads the library, then a normal exit (no os._exit).
CHILD = r"""
import sys
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

fmu2, fmu3 = sys.argv[1], sys.argv[2]
for fmu, kinds in ((fmu2, ("CoSimulation", "ModelExchange")), (fmu3, ("CoSimulation",))):
    md = read_model_description(fmu)
    unzipped = extract(fmu)
    for kind in kinds:
        r = simulate_fmu(unzipped, model_description=md, fmi_type=kind, stop_time=0.05, output_interval=1e-3,
                         output=["p_brake"], start_values={"current": 0.04})
        assert r["p_brake"][-1] > 1e6, (fmu, kind, r["p_brake"][-1])
md = read_model_description(fmu2)
s = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu2), modelIdentifier=md.coSimulation.modelIdentifier,
              instanceName="shutdown", fmiCallLogger=None)
s.instantiate(loggingOn=True)
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.exitInitializationMode()
state = s.getFMUstate()
blob = s.serializeFMUstate(state)
s.doStep(0.0, 1e-3)
s.setFMUstate(s.deSerializeFMUstate(blob))  # this state stays live in the registry at exit
s.terminate()
s.freeInstance()
s.freeLibrary()
print("done")
"""


def child(prefix: list[str], env: dict[str, str]) -> subprocess.CompletedProcess:
    for fmu in (FMU2, FMU3):
        assert os.path.isfile(fmu), f"{fmu} is missing: build it with `cargo xtask fmu`"
    return subprocess.run([*prefix, sys.executable, "-c", CHILD, FMU2, FMU3], capture_output=True, text=True,
                          env={**os.environ, **env}, timeout=1200)


@pytest.mark.parametrize("run", range(3))
def test_the_valve_fmu_alone_exits_cleanly_under_heap_checks(run):
    r = child([], {"MALLOC_CHECK_": "3", "PYTHONMALLOC": "debug"})
    assert r.returncode == 0 and r.stdout.strip().endswith("done"), f"exit status {r.returncode}:\n{r.stderr[-4000:]}"
    for word in ("corrupted", "double free", "free(): invalid", "Fatal Python error", "Debug memory block"):
        assert word not in r.stderr, r.stderr[-4000:]


def test_valgrind_finds_no_error_in_the_valve_fmu_library():
    """The Python interpreter and glibc's loader have errors of their own under memcheck
    (the same 52 contexts with and without the FMU loaded: TESTING.md); none may have a
    frame in the FMU's library, and no block the library allocated may be misused."""
    valgrind = shutil.which("valgrind")
    if valgrind is None:
        assert os.environ.get("CI") != "true", "valgrind is not installed and CI=true (apt-get install -y valgrind)"
        pytest.skip("NOT RUN: valgrind is not installed (apt-get install valgrind)")
    r = child([valgrind, "--num-callers=40"], {"PYTHONMALLOC": "malloc"})
    assert r.returncode == 0 and r.stdout.strip().endswith("done"), f"exit status {r.returncode}:\n{r.stderr[-4000:]}"
    assert "ERROR SUMMARY" in r.stderr, r.stderr[-2000:]
    # A frame of an error's stack (where it happened, where the block was freed or allocated)
    # in the FMU's library names the library (without debug information), a function of the
    # crate (with it: the binary has it) or an exported fmi2/fmi3 function; valgrind prints
    # frames only for errors (and leaks, which are not asked for here).
    ours = re.compile(r"BrakePressureServoValve\.so|brake_pressure_servo_valve|\bfmi[23][A-Z]\w*")
    lines = [line for line in r.stderr.splitlines() if ours.search(line) and "Command:" not in line]
    assert lines == [], "\n".join(lines[:40]) + "\n" + r.stderr[-6000:]

"""Model Exchange through fmpy: its CVode integrates the FMU's derivatives and reproduces the
co-simulation of the paper's experiments; the fixed state vector, its nominals, the
directional derivatives of the derivatives and the FMU state as an importer's solver uses
them."""

from __future__ import annotations

import ctypes
import os
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "validation"))
import model_exchange  # noqa: E402

NX = 76  # continuous states the model description declares
FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))

# The largest |p_brake(CVode) - p_brake(co-simulation)| over the 1 ms samples, as a fraction
# of the co-simulation's range, measured (fmpy 0.3.32's CVode at the model description's
# tolerance 1e-6): the bound is ten times it. The ramp's valve 2 is largest at 8 ms, where
# the pressure has hardly moved from its equilibrium.
MEASURED = {
    ("20 mA step", 1): 6.5e-6,
    ("20 mA step", 2): 3.4e-6,
    ("40 mA step", 1): 2.9e-6,
    ("40 mA step", 2): 1.6e-6,
    ("40 mA ramp", 1): 2.3e-5,
    ("40 mA ramp", 2): 2.6e-4,
}


@pytest.fixture(scope="module")
def md():
    return read_model_description(FMU)


@pytest.fixture(scope="module")
def unzipped():
    return extract(FMU)


@pytest.mark.parametrize("experiment", list(model_exchange.experiments()))
@pytest.mark.parametrize("valve", [1, 2])
def test_cvode_reproduces_the_co_simulation(experiment, valve):
    """Within ten times the measured deviation (MEASURED) at every 1 ms sample, both valves."""
    inp, stop_time = model_exchange.experiments()[experiment]
    cs, _ = model_exchange.simulate(FMU, "CoSimulation", inp, stop_time, valve, ["p_brake"])
    me, cost = model_exchange.simulate(FMU, "ModelExchange", inp, stop_time, valve, ["p_brake"])
    deviation, at, samples = model_exchange.deviation(cs, me, "p_brake")
    assert samples == round(stop_time / 1e-3) + 1, "a sample at every millisecond"
    bound = 10 * MEASURED[experiment, valve]
    assert deviation <= bound, f"{experiment}, valve {valve}: {deviation:.2e} of range at {at} s (bound {bound:.1e})"
    assert np.ptp(cs["p_brake"]) > 4e6, "the experiment moves the pressure by MPa"
    assert cost["steps"] > 0 and cost["rhs"] > cost["steps"], cost


def instance(md, unzipped, name="me"):
    fmu = FMU2Model(
        guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.modelExchange.modelIdentifier, instanceName=name
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    info = fmu.newDiscreteStates()
    assert not info[0] and not info[1], "no discrete state to update, no termination"
    fmu.enterContinuousTimeMode()
    return fmu


def read(function, nx: int) -> np.ndarray:
    """A vector from one of fmpy's ctypes-level Model Exchange getters."""
    buffer = (ctypes.c_double * nx)()
    function(buffer, nx)
    return np.array(buffer[:])


def write(fmu, x: np.ndarray) -> None:
    fmu.setContinuousStates((ctypes.c_double * len(x))(*x), len(x))


def states_and_derivatives(md):
    derivatives = [u.variable for u in md.derivatives]
    return [d.derivative for d in derivatives], derivatives


def test_unused_line_segments_are_inert_and_nominals_are_declared(md, unzipped):
    fmu = instance(md, unzipped)
    states, derivatives = states_and_derivatives(md)
    nx = md.numberOfContinuousStates
    assert nx == len(states) == NX and md.numberOfEventIndicators == 0
    segments = {v.name: int(v.start) for v in md.modelVariables if v.name.endswith(".segments")}
    fmu.setReal([md.modelVariables[0].valueReference], [0.03])  # current: the state moves
    x = read(fmu.getContinuousStates, NX)
    dx = read(fmu.getDerivatives, NX)
    used = np.ones(nx, dtype=bool)
    for k, s in enumerate(states):
        line, _, entry = s.name.partition(".")[2].partition("[")
        if line in ("p", "q") and s.name.split(".")[0] in ("brake_line", "return_line"):
            n = segments[s.name.split(".")[0] + ".segments"]
            index = int(entry.rstrip("]"))
            used[k] = index <= n if line == "p" else 1 <= index <= n
    active_lines = sum(2 * segments[f"{line}.segments"] + 1 for line in ("brake_line", "return_line"))
    assert (~used).sum() == 76 - 10 - active_lines, "inactive count"
    assert np.all(x[~used] == 0) and np.all(dx[~used] == 0), "inactive states are decoupled constants"
    assert np.count_nonzero(dx[used]) > 5, "the current step drives the active states"
    nominal = read(fmu.getNominalsOfContinuousStates, NX)
    assert list(nominal) == [float(s.nominal) for s in states]
    fmu.terminate()
    fmu.freeInstance()


def test_directional_derivatives_of_the_derivatives_match_finite_differences(md, unzipped):
    """The Jacobian an importer's Newton iteration asks for, entry by entry, against central
    differences of fmi2GetDerivatives at states set with fmi2SetContinuousStates: the same
    entries zero, and every other one within a relative 4e-8 (measured worst 3.7e-9, median
    7.8e-12, over the 75 nonzero entries at 20 mA) plus ten times the differences' round-off
    (eps |der x| / h: what makes an entry "tiny"; at this point none is)."""
    fmu = instance(md, unzipped)
    states, derivatives = states_and_derivatives(md)
    fmu.setReal([md.modelVariables[0].valueReference], [0.02])
    x0 = read(fmu.getContinuousStates, NX)
    nominal = read(fmu.getNominalsOfContinuousStates, NX)
    unknowns = [d.valueReference for d in derivatives]
    nonzero = 0
    for k in range(len(states)):
        column = np.array(fmu.getDirectionalDerivative(unknowns, [states[k].valueReference], [1.0]))
        h = 1e-6 * max(abs(x0[k]), nominal[k])
        rates = []
        for sign in (1, -1):
            x = x0.copy()
            x[k] += sign * h
            write(fmu, x)
            rates.append(read(fmu.getDerivatives, NX))
        write(fmu, x0)
        fd = (rates[0] - rates[1]) / (2 * h)
        round_off = np.finfo(float).eps * np.maximum(np.abs(rates[0]), np.abs(rates[1])) / h
        name = states[k].name
        assert np.array_equal(column == 0, fd == 0), f"column {name}: zeros differ from the differences'"
        bound = 4e-8 * np.abs(fd) + 10 * round_off
        i = np.argmax(np.abs(column - fd) - bound)
        assert np.all(np.abs(column - fd) <= bound), f"d {derivatives[i].name} / d {name}: {column[i]} vs {fd[i]}"
        nonzero += np.count_nonzero(fd)
    assert nonzero >= 75, f"{nonzero} nonzero entries checked"
    fmu.terminate()
    fmu.freeInstance()


def test_fmu_state_restores_time_states_and_derivatives(md, unzipped):
    fmu = instance(md, unzipped)
    fmu.setReal([md.modelVariables[0].valueReference], [0.04])
    fmu.setTime(0.01)
    x = read(fmu.getContinuousStates, NX)
    x[3] += 1e-5  # the spool displaced: the derivatives differ from equilibrium
    write(fmu, x)
    before = read(fmu.getDerivatives, NX)
    state = fmu.getFMUstate()
    serialized = fmu.serializeFMUstate(state)
    write(fmu, np.zeros_like(x))
    fmu.setReal([md.modelVariables[0].valueReference], [0.0])
    assert not np.array_equal(read(fmu.getDerivatives, NX), before)
    fmu.setFMUstate(state)
    assert np.array_equal(read(fmu.getContinuousStates, NX), x)
    assert np.array_equal(read(fmu.getDerivatives, NX), before), "bit for bit"
    other = instance(md, unzipped, "restored")
    other.setFMUstate(other.deSerializeFMUstate(serialized))
    assert np.array_equal(read(other.getDerivatives, NX), before), "bit for bit through the bytes"
    fmu.freeFMUstate(state)
    for f in (fmu, other):
        f.terminate()
        f.freeInstance()

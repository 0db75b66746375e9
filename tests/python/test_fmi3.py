"""The FMI 3.0 FMU (target/fmu/fmi3/, the same binary as the FMI 2.0 FMU under an FMI 3.0
model description): fmpy validates it and simulates both of its interfaces; its
co-simulation reproduces the FMI 2.0 FMU's paper experiments bit for bit; its FMU state
survives serialization and a corrupted one is refused; its directional and adjoint
derivatives agree with finite differences and with each other."""

from __future__ import annotations

import ctypes
import os
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import _FMU3, FMU3Model, FMU3Slave
from fmpy.model_description import ModelDescription, ModelVariable
from fmpy.validation import validate_fmu

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "validation"))
import model_exchange  # noqa: E402

FMU2 = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))
FMU3 = os.environ.get("BPSV_FMU3", os.path.join(os.path.dirname(FMU2), "fmi3", "BrakePressureServoValve.fmu"))


@pytest.fixture(scope="module")
def md():
    return read_model_description(FMU3)


@pytest.fixture(scope="module")
def unzipped():
    return extract(FMU3)


def variable(md: ModelDescription, name: str) -> ModelVariable:
    return next(v for v in md.modelVariables if v.name == name)


def vrs(md: ModelDescription, *names: str) -> list[int]:
    return [variable(md, n).valueReference for n in names]


def test_fmpy_validates_the_fmi3_fmu_with_no_problems(md):
    assert validate_fmu(FMU3) == []
    assert md.fmiVersion == "3.0"
    assert md.guid == read_model_description(FMU2).guid, "one interface, one token"
    assert md.numberOfContinuousStates == 76 == read_model_description(FMU2).numberOfContinuousStates


def test_capability_flags_are_only_what_is_provided():
    """Read from the XML itself: fmpy 0.3.32 reads some FMI 3.0 flags under their FMI 2.0
    names."""
    with zipfile.ZipFile(FMU3) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    provided = ["canGetAndSetFMUState", "canSerializeFMUState", "providesDirectionalDerivatives",
                "providesAdjointDerivatives"]
    for interface in ("ModelExchange", "CoSimulation"):
        flags = root.find(interface).attrib
        assert all(flags[f] == "true" for f in provided), interface
        true = {k for k, v in flags.items() if v == "true"}
        assert true <= set(provided) | {"canHandleVariableCommunicationStepSize"}, f"{interface}: {true}"
    assert root.find("CoSimulation").get("hasEventMode") == "false"


def test_the_binary_exports_every_function_of_the_fmi3_header(unzipped):
    """The functions fmpy binds (one per declaration of fmi3Functions.h) are all there, beside
    the FMI 2.0 ones, in the FMI 3.0 platform folder."""
    header = [name for name in dir(_FMU3) if name.startswith("fmi3")]
    assert len(header) == 75
    library = ctypes.CDLL(os.path.join(unzipped, "binaries", "x86_64-linux", "BrakePressureServoValve.so"))
    assert [name for name in header if not hasattr(library, name)] == []
    assert hasattr(library, "fmi2DoStep"), "one library for both standards"
    library.fmi3GetVersion.restype = ctypes.c_char_p
    assert library.fmi3GetVersion() == b"3.0"


def test_types_units_and_arrays_as_fmi3_has_them(md):
    assert variable(md, "p_brake").type == "Float64" and variable(md, "p_brake").displayUnit == "MPa"
    assert variable(md, "valve").type == "Enumeration" and variable(md, "valve").declaredType.name == "ValveType"
    assert variable(md, "solver.max_steps").type == "Int32"
    assert variable(md, "time").causality == "independent"
    for name, n in [("brake_line.p", 17), ("brake_line.q", 16), ("return_line.p", 17), ("return_line.q", 16)]:
        state, der = variable(md, name), variable(md, f"der({name})")
        assert state.shape == (n,) and der.shape == (n,), name
        assert der.derivative is state
    assert not any("[" in v.name for v in md.modelVariables), "no scalarised array element"
    assert len(md.derivatives) == 14, "10 lumped states and 4 line arrays"


def run(fmu, experiment, valve, outputs, kind="CoSimulation"):
    inp, stop_time = model_exchange.experiments()[experiment]
    result, _ = model_exchange.simulate(fmu, kind, inp, stop_time, valve, outputs)
    return result


OUTPUTS = ["p_brake", "p_port_B", "p_return", "x_spool", "Q_brake", "x_relief"]


@pytest.mark.parametrize("experiment", list(model_exchange.experiments()))
@pytest.mark.parametrize("valve", [1, 2])
def test_co_simulation_reproduces_the_fmi2_fmu_bit_for_bit(experiment, valve):
    fmi2 = run(FMU2, experiment, valve, OUTPUTS)
    fmi3 = run(FMU3, experiment, valve, OUTPUTS)
    assert np.array_equal(fmi2["time"], fmi3["time"])
    for name in OUTPUTS:
        assert np.array_equal(fmi2[name], fmi3[name]), f"{experiment}, valve {valve}: {name} differs"
    assert np.ptp(fmi3["p_brake"]) > 4e6, "the experiment moves the pressure by MPa"


@pytest.mark.parametrize("valve", [1, 2])
def test_model_exchange_through_cvode_follows_the_co_simulation(valve):
    """fmpy's CVode on the FMI 3.0 derivatives, within 0.5 % of range at every sample (as
    for FMI 2.0, tests/python/test_model_exchange.py)."""
    cs = run(FMU3, "40 mA step", valve, ["p_brake"])
    me = run(FMU3, "40 mA step", valve, ["p_brake"], kind="ModelExchange")
    deviation, at, samples = model_exchange.deviation(cs, me, "p_brake")
    assert samples == 1501
    assert deviation <= 5e-3, f"valve {valve}: {deviation:.2e} of range at {at} s"


def slave(md, unzipped, name="cs"):
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    fmu.instantiate()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    return fmu


def steps(fmu, md, t, n, h=1e-3):
    """`n` steps of `h` from `t` at 40 mA; p_brake after each."""
    fmu.setFloat64(vrs(md, "current"), [0.04])
    out = []
    for k in range(n):
        fmu.doStep(t + k * h, h)
        out.append(fmu.getFloat64(vrs(md, "p_brake"))[0])
    return np.array(out)


def test_serialized_state_continues_bit_for_bit_in_another_instance(md, unzipped):
    fmu = slave(md, unzipped)
    steps(fmu, md, 0.0, 50)
    state = fmu.getFMUState()
    data = fmu.serializeFMUState(state)
    after = steps(fmu, md, 0.05, 50)
    assert np.ptp(after) > 1e5, "the pressure moves over the continued steps"
    other = slave(md, unzipped, "restored")
    other.setFMUState(other.deserializeFMUState(data))
    assert other.getFloat64(vrs(md, "time")) == pytest.approx([0.05], abs=1e-15), "time restored"
    assert np.array_equal(steps(other, md, 0.05, 50), after), "bit for bit through the bytes"
    fmu.setFMUState(state)
    assert np.array_equal(steps(fmu, md, 0.05, 50), after), "bit for bit after fmi3SetFMUState"
    fmu.freeFMUState(state)
    for f in (fmu, other):
        f.terminate()
        f.freeInstance()


def test_corrupted_truncated_and_fmi2_states_are_refused(md, unzipped):
    fmu = slave(md, unzipped)
    steps(fmu, md, 0.0, 10)
    data = fmu.serializeFMUState(fmu.getFMUState())
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0x10
    for bad in (bytes(flipped), data[:-9], data + b"\0"):
        with pytest.raises(FMICallException):
            fmu.deserializeFMUState(bad)
    fmi2 = read_model_description(FMU2)
    from fmpy.fmi2 import FMU2Slave

    two = FMU2Slave(guid=fmi2.guid, unzipDirectory=extract(FMU2), modelIdentifier=fmi2.coSimulation.modelIdentifier,
                    instanceName="fmi2")
    two.instantiate()
    two.setupExperiment(startTime=0.0)
    two.enterInitializationMode()
    two.exitInitializationMode()
    with pytest.raises(FMICallException):
        fmu.deserializeFMUState(two.serializeFMUstate(two.getFMUstate()))
    assert steps(fmu, md, 0.01, 1)[0] > 0, "the instance goes on after the refusals"
    two.terminate()
    two.freeInstance()
    fmu.terminate()
    fmu.freeInstance()


NX = 76


def model(md, unzipped, current=0.02):
    fmu = FMU3Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.modelExchange.modelIdentifier,
                    instanceName="me")
    fmu.instantiate()
    fmu.setFloat64(vrs(md, "current"), [current])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()
    return fmu


def vector(get, n=NX):
    buffer = (ctypes.c_double * n)()
    get(buffer, n)
    return np.array(buffer[:])


def set_states(fmu, x):
    fmu.setContinuousStates((ctypes.c_double * NX)(*x), NX)


def jacobian_by_differences(fmu):
    """d(der x)/dx by central differences of fmi3GetContinuousStateDerivatives, and each
    entry's round-off (eps |der x| / h)."""
    x0 = vector(fmu.getContinuousStates)
    nominal = vector(fmu.getNominalsOfContinuousStates)
    columns, round_off = [], []
    for k in range(NX):
        h = 1e-6 * max(abs(x0[k]), nominal[k])
        rates = []
        for sign in (1, -1):
            x = x0.copy()
            x[k] += sign * h
            set_states(fmu, x)
            rates.append(vector(fmu.getContinuousStateDerivatives))
        columns.append((rates[0] - rates[1]) / (2 * h))
        round_off.append(np.finfo(float).eps * np.maximum(np.abs(rates[0]), np.abs(rates[1])) / h)
    set_states(fmu, x0)
    return np.array(columns).T, np.array(round_off).T


def test_directional_and_adjoint_derivatives_match_differences_and_each_other(md, unzipped):
    """The Jacobian entry by entry, read as directional derivatives (seed e_k) and as adjoint
    ones (seed e_i), against central differences; then random directions of the states'
    scales. Measured at 20 mA: both readings bit for bit the same; the same entries zero;
    the 72 nonzero entries within 3.2e-9 relative (median 1.5e-11) of the differences,
    bound 4e-8 plus ten times the differences' round-off (what makes an entry tiny; none
    is here); J w and J^T v against the matrix's products to round-off (1.3e-16 and 2.2e-16
    of |J| |w| and |J^T| |v|, bound 2e-15); v^T (J w) against (J^T v)^T w 2.7e-16 of
    |v| |J| |w|, bound 3e-15."""
    fmu = model(md, unzipped)
    states = [d.variable.derivative for d in md.derivatives]
    knowns = [s.valueReference for s in states]
    unknowns = [d.variable.valueReference for d in md.derivatives]
    fd, round_off = jacobian_by_differences(fmu)
    # The states are arrays: one seed over all of them per column or row.
    unit = np.eye(NX)
    jacobian = np.array([fmu.getDirectionalDerivative(unknowns, knowns, list(e), NX) for e in unit]).T
    adjoint = np.array([fmu.getAdjointDerivative(unknowns, knowns, list(e), NX) for e in unit])
    assert np.array_equal(adjoint, jacobian), "the same matrix read by columns and by rows"
    assert np.array_equal(jacobian == 0, fd == 0), "the same entries zero as the differences'"
    assert np.count_nonzero(fd) >= 72
    bound = 4e-8 * np.abs(fd) + 10 * round_off
    i, k = np.unravel_index(np.argmax(np.abs(jacobian - fd) - bound), fd.shape)
    assert np.all(np.abs(jacobian - fd) <= bound), f"entry ({i}, {k}): {jacobian[i, k]} vs {fd[i, k]}"
    rng = np.random.default_rng(16)
    nominal = vector(fmu.getNominalsOfContinuousStates)
    for _ in range(4):
        w = rng.standard_normal(NX) * nominal  # a direction of the states' own scale
        v = rng.standard_normal(NX)
        jw = np.array(fmu.getDirectionalDerivative(unknowns, knowns, list(w), NX))
        jtv = np.array(fmu.getAdjointDerivative(unknowns, knowns, list(v), NX))
        assert np.all(np.abs(jw - jacobian @ w) <= 2e-15 * (np.abs(jacobian) @ np.abs(w))), "J w"
        assert np.all(np.abs(jtv - jacobian.T @ v) <= 2e-15 * (np.abs(jacobian.T) @ np.abs(v))), "J^T v"
        scale = np.abs(v) @ np.abs(jacobian) @ np.abs(w)
        assert abs(v @ jw - jtv @ w) <= 3e-15 * scale, "v^T (J w) = (J^T v)^T w"
    fmu.terminate()
    fmu.freeInstance()


def test_output_sensitivities_to_the_inputs_match_differences(md, unzipped):
    """The D matrix's p_supply column, as a directional derivative and as adjoint rows,
    against differences of the outputs at perturbed inputs."""
    fmu = model(md, unzipped)
    outputs = [o.variable.valueReference for o in md.outputs]
    inputs = vrs(md, "p_supply")
    d = np.array(fmu.getDirectionalDerivative(outputs, inputs, [1.0], len(outputs)))
    adjoint = np.array([fmu.getAdjointDerivative(outputs, inputs, list(e), 1)[0] for e in np.eye(len(outputs))])
    assert np.array_equal(d, adjoint), "one column read both ways"
    p0 = fmu.getFloat64(inputs)[0]
    values = []
    for p in (p0 * (1 + 1e-6), p0 * (1 - 1e-6)):
        fmu.setFloat64(inputs, [p])
        values.append(np.array(fmu.getFloat64(outputs)))
    fd = (values[0] - values[1]) / (2e-6 * p0)
    assert np.abs(fd).max() > 0, "an output feeds through from the supply pressure"
    # Entry by entry: the same zeros, the others within 5e-10 relative (measured 4.3e-11).
    assert np.array_equal(d == 0, fd == 0)
    nonzero = fd != 0
    assert np.all(np.abs(d - fd)[nonzero] <= 5e-10 * np.abs(fd[nonzero])), (d, fd)
    fmu.terminate()
    fmu.freeInstance()

"""The terminals of both FMUs (terminalsAndIcons/terminalsAndIcons.xml, FMI 3.0 format, which
FMI 2.0.4 allows in an FMI 2.0 FMU too): valid against the FMI 3.0 schema that fmpy ships,
the same file in both, each member an input or output of the model description with the
causality its kind implies, and the brake port one plug terminal of p, q and c."""

from __future__ import annotations

import os
import zipfile

import fmpy
import pytest
from fmpy import read_model_description
from lxml import etree

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FMU2 = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))
FMU3 = os.path.join(os.path.dirname(FMU2), "fmi3", "BrakePressureServoValve.fmu")
ENTRY = "terminalsAndIcons/terminalsAndIcons.xml"
SCHEMA = os.path.join(os.path.dirname(fmpy.__file__), "schema", "fmi3", "fmi3TerminalsAndIcons.xsd")


def terminals_file(fmu: str) -> bytes:
    with zipfile.ZipFile(fmu) as z:
        return z.read(ENTRY)


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_terminals_are_valid_against_the_fmi3_schema(fmu: str) -> None:
    schema = etree.XMLSchema(etree.parse(SCHEMA))
    doc = etree.fromstring(terminals_file(fmu))
    assert schema.validate(doc), schema.error_log
    assert doc.get("fmiVersion") == "3.0"


def test_both_fmus_carry_the_same_terminals() -> None:
    assert terminals_file(FMU2) == terminals_file(FMU3)


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_every_member_is_a_variable_of_the_kind_it_claims(fmu: str) -> None:
    causality = {v.name: v.causality for v in read_model_description(fmu).modelVariables}
    doc = etree.fromstring(terminals_file(fmu))
    members = doc.findall(".//TerminalMemberVariable")
    assert len(members) >= 9
    for m in members:
        name, kind = m.get("variableName"), m.get("variableKind")
        assert causality.get(name) in ("input", "output"), name
        if kind == "inflow":
            assert causality[name] == "input", f"{name}: the flow the FMU is given"
        if kind == "outflow":
            assert causality[name] == "output", f"{name}: the flow the FMU draws"


def test_the_brake_port_is_one_plug_of_pressure_flow_and_wave() -> None:
    doc = etree.fromstring(terminals_file(FMU2))
    (port,) = [t for t in doc.iter("Terminal") if t.get("name") == "brake_port"]
    assert port.get("matchingRule") == "plug"
    assert port.get("terminalKind", "").startswith("_")
    members = {m.get("memberName"): (m.get("variableName"), m.get("variableKind")) for m in port}
    assert members == {
        "p": ("brake_port.p", "signal"),
        "q": ("brake_port.q", "inflow"),
        "c": ("brake_port.c", "signal"),
    }
    names = {t.get("name") for t in doc.iter("Terminal")}
    assert {"brake_port", "torque_motor", "supply", "piston"} <= names

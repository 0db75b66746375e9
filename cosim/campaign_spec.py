"""The campaign specification (SPEC.toml): what to run, checked in full before anything runs,
and the runs it stands for, each with its valve parameters drawn from the tolerance table.

A run's draws depend only on the spec's seed, the valve and the sample number: sample k of
a valve is the same manufactured valve on every runway, speed, mass and gain set, and the
numbers do not depend on which worker runs it or in which order.
"""
import dataclasses
import hashlib
import json
import math
import os
import sys
import tomllib
import zlib
from collections.abc import Collection
from typing import Any

import numpy as np
from fmpy import read_model_description
from fmpy.model_description import ScalarVariable

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from antiskid_law import AntiSkidLaw  # noqa: E402
from Wheel import BURCKHARDT, SURFACES, Wheel  # noqa: E402

G = 9.81  # m/s2, as the wheel model's g

# (parameter, distribution, spread, relative): orifice widths and diameters +-2 %, the
# spool's underlap +-1 um, springs +-5 %; normal draws take the spread as 3 sigma.
DEFAULT_TOLERANCES = (
    ("spool.W", "normal", 0.02, True),
    ("jet_pipe.d_nozzle", "normal", 0.02, True),
    ("relief_valve.D", "normal", 0.02, True),
    ("relief_valve.delta", "normal", 0.02, True),
    ("spool.underlap", "uniform", 1e-6, False),
    ("spool.K", "normal", 0.05, True),
    ("torque_motor.Ka", "normal", 0.05, True),
    ("relief_valve.Kj", "normal", 0.05, True),
    ("prototype.Kc", "normal", 0.05, True),
    ("prototype.Kfg", "normal", 0.05, True),
)
DISTRIBUTIONS = ("normal", "uniform")
KEYS = {"valves", "runways", "speeds", "samples", "seed", "masses", "antiskid", "tolerance", "parameters",
        "h", "t_max", "v_stop", "coupling", "brake", "rollout"}
# rig: the valve's own actuator with the light wheel (cosim/master.py); port: the valve's
# hydraulic brake port, the aircraft brake FMU and the transport wheel (cosim/brake_port.py)
COUPLINGS = ("rig", "port")
# fmu: the compiled brake and wheel (MainGearBrake.fmu, built by `cargo xtask fmu`); python: the
# pythonfmu models, Wheel.py (and AircraftBrake.py through the port). Issue 25 makes the
# compiled one the default: this constant is the one place that says so.
BRAKES = ("fmu", "python")
DEFAULT_BRAKE = "fmu"
COMPILED_BRAKE_FMU = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "target", "fmu",
                                  "MainGearBrake.fmu")
# compiled: the closed loop of master.py compiled (rollout/, brake-rollout), with the compiled
# brake only (rig or port); python: master.py's loop. The default is compiled where it can run.
# Both give the same numbers bit for bit (tests/python/test_rollout.py), so the fingerprint
# leaves the key out: a campaign may be resumed with either.
ROLLOUTS = ("compiled", "python")
TRANSPORT_MASS = 16000.0  # kg, brake_port.TRANSPORT_WHEEL["m"], the default mass of a port campaign


class SpecError(ValueError):
    """A spec that cannot be run, with the reason (the file is named by the caller)."""


@dataclasses.dataclass(frozen=True)
class Tolerance:
    parameter: str
    distribution: str
    spread: float
    relative: bool

    def draw(self, nominal: float, rng: np.random.Generator) -> float:
        """One value about nominal: uniform within +-spread, or normal with sigma = spread / 3
        drawn again until it falls within +-spread."""
        half = self.spread * abs(nominal) if self.relative else self.spread
        if self.distribution == "uniform":
            return nominal + rng.uniform(-half, half)
        while True:
            d = rng.normal(0.0, half / 3.0)
            if abs(d) <= half:
                return nominal + d


@dataclasses.dataclass(frozen=True)
class Run:
    """One closed-loop rollout of the campaign."""
    valve: str
    runway: str
    speed: float
    mass: float
    gains: int
    sample: int
    valve_parameters: dict
    antiskid_gains: dict
    t_max: float

    @property
    def key(self) -> str:
        return f"{self.valve}/{self.runway}/v{self.speed:g}/m{self.mass:g}/g{self.gains}/s{self.sample}"


@dataclasses.dataclass(frozen=True)
class Spec:
    valves: list
    runways: list
    speeds: list
    samples: int
    seed: int
    masses: list
    antiskid: list
    tolerances: list
    parameters: dict
    h: float
    t_max: float | None
    v_stop: float
    valve_items: dict  # valve name -> value of the FMU's enumeration
    nominal: dict  # parameter name -> start value in the FMU's model description
    coupling: str = "rig"
    brake: str = "python"
    rollout: str = "python"

    def fingerprint(self) -> str:
        """A hash of everything that decides a run's numbers besides its key: results written
        under another fingerprint are not those of this spec."""
        what = dict(seed=self.seed, tolerances=[dataclasses.astuple(t) for t in self.tolerances],
                    parameters=self.parameters, antiskid=self.antiskid, h=self.h, t_max=self.t_max,
                    v_stop=self.v_stop)
        if self.coupling != "rig":  # rig campaigns keep the fingerprint they had before the key existed
            what["coupling"] = self.coupling
        if self.brake != "python":  # results written before the key were all the pythonfmu models'
            what["brake"] = self.brake
        return hashlib.sha256(json.dumps(what, sort_keys=True).encode()).hexdigest()[:16]

    def draws(self, valve: str, sample: int) -> dict:
        """The tolerance parameters of sample `sample` of `valve`: nominal for sample 0."""
        values = {t.parameter: self.nominal[t.parameter] for t in self.tolerances}
        if sample == 0:
            return values
        rng = np.random.default_rng([self.seed, zlib.crc32(valve.encode()), sample])
        return {t.parameter: t.draw(self.nominal[t.parameter], rng) for t in self.tolerances}

    def runs(self) -> list:
        """Every run, in a fixed order."""
        out = []
        for valve in self.valves:
            for sample in range(self.samples):
                drawn = self.draws(valve, sample)
                for runway in self.runways:
                    for speed in self.speeds:
                        for mass in self.masses:
                            for g, gains in enumerate(self.antiskid):
                                out.append(Run(valve, runway, speed, mass, g, sample,
                                               {**self.parameters, **drawn}, gains, self.stop_limit(runway, speed)))
        return out

    def stop_limit(self, runway: str, speed: float) -> float:
        """t_max of the spec, else twice the time of a stop at the runway's peak friction,
        plus 5 s."""
        if self.t_max is not None:
            return self.t_max
        return 2.0 * speed / (peak_friction(runway) * G) + 5.0


def wheel_default(name: str) -> float:
    """The start value of a wheel model parameter (cosim/Wheel.py)."""
    return float(getattr(Wheel(instance_name="defaults", resources=None, visible=False), name))


def peak_friction(runway: str) -> float:
    """The maximum of the runway's Burckhardt curve mu(s) = c1 (1 - exp(-c2 s)) - c3 s over
    0 <= s <= 1 (at s = ln(c1 c2 / c3) / c2, or s = 1 where the curve still rises)."""
    c1, c2, c3 = BURCKHARDT[SURFACES[runway]]
    s = min(1.0, math.log(c1 * c2 / c3) / c2) if c3 > 0 else 1.0
    return c1 * (1.0 - math.exp(-c2 * s)) - c3 * s


def load_spec(path: str, valve_fmu: str, brake_fmu: str = COMPILED_BRAKE_FMU) -> Spec:
    """Read and check SPEC.toml against the valve FMU's model description, and that the
    compiled brake FMU `brake_fmu` exists if the spec's brake is "fmu"; SpecError says what
    is wrong."""
    try:
        with open(path, "rb") as f:
            raw = tomllib.load(f)
    except OSError as e:
        raise SpecError(f"cannot read it: {e.strerror}") from e
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"not valid TOML: {e}") from e
    if not os.path.isfile(valve_fmu):
        raise SpecError(f"the valve FMU {valve_fmu} is missing: build it with `cargo xtask fmu`")
    md = read_model_description(valve_fmu)
    variables = {v.name: v for v in md.modelVariables}
    items = {i.name: int(i.value) for t in md.typeDefinitions if t.name == "ValveType" for i in t.items}
    unknown = sorted(set(raw) - KEYS)
    if unknown:
        raise SpecError(f"unknown keys {unknown}; known: {sorted(KEYS)}")
    for key in ("valves", "runways", "speeds", "samples", "seed"):
        if key not in raw:
            raise SpecError(f"'{key}' is missing")
    valves = _names(raw, "valves", items)
    runways = _names(raw, "runways", SURFACES)
    speeds = _positive_list(raw, "speeds", "m/s")
    coupling = raw.get("coupling", "rig")
    if coupling not in COUPLINGS:
        raise SpecError(f"unknown coupling {coupling!r}; known: {list(COUPLINGS)}")
    brake = _brake(raw, brake_fmu)
    rollout = _rollout(raw, brake)
    default_mass = TRANSPORT_MASS if coupling == "port" else wheel_default("m")
    masses = _positive_list(raw, "masses", "kg") if "masses" in raw else [default_mass]
    samples, seed = _integer(raw, "samples", 1), _integer(raw, "seed", 0)
    h, v_stop = _positive(raw, "h", 1e-3), _positive(raw, "v_stop", 0.1)
    t_max = _positive(raw, "t_max", None)
    antiskid = _antiskid(raw.get("antiskid", [{}]))
    parameters = _parameters(raw.get("parameters", {}), variables)
    tolerances = _tolerances(raw["tolerance"], variables) if "tolerance" in raw else [
        Tolerance(*t) for t in DEFAULT_TOLERANCES]
    nominal = {t.parameter: float(variables[t.parameter].start) for t in tolerances}
    nominal.update({n: v for n, v in parameters.items() if n in nominal})
    return Spec(valves, runways, speeds, samples, seed, masses, antiskid, tolerances, parameters, h, t_max,
                v_stop, items, nominal, coupling, brake, rollout)


def _brake(raw: dict[str, Any], brake_fmu: str) -> str:
    brake = raw.get("brake", DEFAULT_BRAKE)
    if brake not in BRAKES:
        raise SpecError(f"unknown brake {brake!r}; known: {list(BRAKES)}")
    if brake == "fmu" and not os.path.isfile(brake_fmu):
        how = "" if "brake" in raw else f" (brake = {DEFAULT_BRAKE!r} is the default)"
        raise SpecError(f"brake = \"fmu\" needs the compiled brake {brake_fmu}{how}: build it with "
                        f"`cargo xtask fmu`, or give brake = \"python\"")
    return brake


def default_rollout(brake: str) -> str:
    """compiled for the compiled brake, else python."""
    return "compiled" if brake == "fmu" else "python"


def _rollout(raw: dict[str, Any], brake: str) -> str:
    rollout = raw.get("rollout", default_rollout(brake))
    if rollout not in ROLLOUTS:
        raise SpecError(f"unknown rollout {rollout!r}; known: {list(ROLLOUTS)}")
    if rollout == "compiled" and brake != "fmu":
        raise SpecError('rollout = "compiled" runs the compiled brake only: give brake = "fmu", or rollout = "python"')
    return rollout


def _names(raw: dict[str, Any], key: str, known: Collection[str]) -> list[str]:
    values = raw[key]
    if not isinstance(values, list) or not values:
        raise SpecError(f"'{key}' must be a non-empty list of names from {sorted(known)}")
    for v in values:
        if v not in known:
            raise SpecError(f"unknown {key[:-1]} {v!r} in '{key}'; known: {sorted(known)}")
    if len(set(values)) != len(values):
        raise SpecError(f"'{key}' names one twice: {values}")
    return list(values)


def _is_number(x: object) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _positive_list(raw: dict[str, Any], key: str, unit: str) -> list[float]:
    values = raw[key]
    if not isinstance(values, list) or not values or not all(_is_number(v) for v in values):
        raise SpecError(f"'{key}' must be a non-empty list of numbers in {unit}")
    for v in values:
        if v <= 0:
            raise SpecError(f"'{key}' must be positive, got {v} {unit}")
    if len(set(values)) != len(values):
        raise SpecError(f"'{key}' names one value twice: {values}")
    return [float(v) for v in values]


def _integer(raw: dict[str, Any], key: str, least: int) -> int:
    v = raw[key]
    if not isinstance(v, int) or isinstance(v, bool) or v < least:
        raise SpecError(f"'{key}' must be an integer of at least {least}, got {v!r}")
    return v


def _positive(raw: dict[str, Any], key: str, default: float) -> float:
    if key not in raw:
        return default
    v = raw[key]
    if not _is_number(v) or v <= 0:
        raise SpecError(f"'{key}' must be a positive number, got {v!r}")
    return float(v)


def _antiskid(sets: object) -> list[dict[str, float]]:
    if not isinstance(sets, list) or not sets or not all(isinstance(s, dict) for s in sets):
        raise SpecError("'antiskid' must be a list of tables ([[antiskid]]) of AntiSkidLaw parameters")
    for s in sets:
        for name, value in s.items():
            if name not in AntiSkidLaw.PARAMETERS:
                raise SpecError(f"unknown anti-skid parameter {name!r}; known: {list(AntiSkidLaw.PARAMETERS)}")
            if not _is_number(value) or value < 0:
                raise SpecError(f"anti-skid parameter {name} must be a number >= 0, got {value!r}")
    return [{k: float(v) for k, v in s.items()} for s in sets]


def _check_parameter(name: str | None, variables: dict[str, ScalarVariable], where: str) -> ScalarVariable:
    v = variables.get(name)
    if v is None or v.causality != "parameter" or name in ("valve", "load"):
        raise SpecError(f"unknown valve parameter {name!r} in {where} (not a parameter of the valve FMU)")
    return v


def _parameters(table: object, variables: dict[str, ScalarVariable]) -> dict[str, float]:
    if not isinstance(table, dict):
        raise SpecError("'parameters' must be a table of valve parameter names and values")
    for name, value in table.items():
        v = _check_parameter(name, variables, "'parameters'")
        if not _is_number(value) or (v.type != "Real" and value != int(value)):
            raise SpecError(f"parameter {name} must be a {'number' if v.type == 'Real' else 'whole number'}")
    return dict(table)


def _tolerances(entries: object, variables: dict[str, ScalarVariable]) -> list[Tolerance]:
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise SpecError("'tolerance' must be a list of tables ([[tolerance]])")
    out = []
    for e in entries:
        name = e.get("parameter")
        v = _check_parameter(name, variables, "'tolerance'")
        if v.type != "Real":
            raise SpecError(f"tolerance parameter {name} is not a Real")
        dist = e.get("distribution", "normal")
        if dist not in DISTRIBUTIONS:
            raise SpecError(f"unknown distribution {dist!r} of {name}; known: {list(DISTRIBUTIONS)}")
        if ("relative" in e) == ("absolute" in e):
            raise SpecError(f"tolerance of {name}: give exactly one of 'relative' and 'absolute'")
        relative = "relative" in e
        spread = e["relative" if relative else "absolute"]
        if not _is_number(spread) or spread < 0:
            raise SpecError(f"tolerance of {name}: the spread must be a number >= 0, got {spread!r}")
        unknown = sorted(set(e) - {"parameter", "distribution", "relative", "absolute"})
        if unknown:
            raise SpecError(f"tolerance of {name}: unknown keys {unknown}")
        out.append(Tolerance(name, dist, float(spread), relative))
    if len({t.parameter for t in out}) != len(out):
        raise SpecError("'tolerance' names a parameter twice")
    return out

"""The test rig of the validation, through the packaged FMU with fmpy: the paper's
experiments (Table 2, Figures 8, 10, 11; rig of Table 3), equilibria (the static
characteristic), the linearisation from fmi2GetDirectionalDerivative and sine responses.

One `Rig` extracts the FMU once and runs every experiment from that directory. Used by
validation/validate.py and tests/python/test_reference.py, so that both run the same
experiments with the same inputs.
"""

import ctypes
import os
import shutil
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from fmpy import calloc, extract, free, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from fmpy_inputs import input_signal, real_inputs
from metrics import fundamental

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))
INTERFACE = os.path.join(REPO, "modelDescription", "BrakePressureServoValve.xml")

VALVES = {1: "TSBPSV", 2: "prototype"}
T_STEP = 0.2  # s, the steps of Figure 8a/b
SETTLE_RUN = 120.0  # s, run to steady state where the FMU finds no initial equilibrium
DT = 1e-3  # s, communication step and output interval of the time-domain experiments

# The paper's experiments: (t, current) corners, a repeated time being a step; stop time.
EXPERIMENTS = {
    "step_20mA": ([(0.0, 0.0), (T_STEP, 0.0), (T_STEP, 0.02), (3.0, 0.02)], 3.0),
    "step_40mA": ([(0.0, 0.0), (T_STEP, 0.0), (T_STEP, 0.04), (3.0, 0.04)], 3.0),
    "ramp_40mA": ([(0.0, 0.0), (1.5, 0.04), (3.0, 0.04), (4.5, 0.0), (5.0, 0.0)], 5.0),
}
TITLES = {"step_20mA": "20 mA step", "step_40mA": "40 mA step", "ramp_40mA": "40 mA ramp"}
# The columns of the reference CSVs, named as in the model description.
OUTPUTS = ["current", "p_brake", "p_return", "p_pilot", "x_spool", "Q_brake"]
Corners = Sequence[tuple[float, float]]  # (t, current), a repeated time being a step
Params = Mapping[str, float]  # parameter values by name


def _callbacks(log: Callable[..., None]) -> fmi2CallbackFunctions:
    """FMI callbacks with the Python logger `log`. The FMU logs with the format "%s" and
    the message as argument, which fmpy's native proxy formats. The proxy forwards to the
    logger of the most recent callbacks it was added to (simulate_fmu adds its own), so
    every instance gets fresh callbacks, made just before it is instantiated."""
    from fmpy.logging import addLoggerProxy

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(log)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(ctypes.byref(cb))
    return cb


class FmuRefused(Exception):
    """The FMU refused a parameter or input, or could not initialise or step; the message
    is what it logged."""


class Rig:
    def __init__(self, fmu: str = FMU) -> None:
        if not os.path.isfile(fmu):
            raise FileNotFoundError(f"{fmu} is missing: build it with `cargo xtask fmu`")
        self.fmu = fmu
        self.md = read_model_description(fmu)
        self.unzipped = extract(fmu)
        variables = self.md.modelVariables
        self.vr = {v.name: v.valueReference for v in variables}
        self.var = {v.name: v for v in variables}
        self.state_names = [v.name for v in variables if v.causality == "local" and v.derivative is None]
        self.states = [self.vr[n] for n in self.state_names]
        self.derivatives = [v.valueReference for v in variables if v.derivative is not None]
        # The experiments' supply (Table 3) is the start value of the FMU's input.
        self.p_supply = real_inputs(self.md)["p_supply"]
        self.messages = []
        self._live_callbacks = None

    def _log(self, component: object, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        """Logger: (status, category, message) into self.messages, nothing printed."""
        self.messages.append((status, category.decode(errors="replace"), message.decode(errors="replace")))

    def close(self) -> None:
        shutil.rmtree(self.unzipped, ignore_errors=True)

    def parameter(self, name: str) -> float:
        """Start value of a parameter (as float)."""
        return float(self.var[name].start)

    def _last_error(self, since: int) -> str:
        errors = [m for s, _, m in self.messages[since:] if s >= 2]
        return errors[-1] if errors else "no message"

    # --- time-domain experiments through simulate_fmu ----------------------------------

    def simulate(
        self,
        points: Corners,
        stop_time: float,
        valve: int = 1,
        params: Params | None = None,
        outputs: Sequence[str] = OUTPUTS,
        interval: float = DT,
        p_supply: float | None = None,
    ) -> np.ndarray:
        """simulate_fmu over the input corners `points`, the FMU starting in the equilibrium of
        its start inputs; `p_supply` held (None: its start value). Raises FmuRefused with the
        FMU's message when it refuses a parameter or stops early."""
        since = len(self.messages)
        start = {"valve": valve, **(params or {})}
        try:
            r = simulate_fmu(
                self.unzipped,
                model_description=self.md,
                fmi_type="CoSimulation",
                input=input_signal(self.md, points, p_supply=self.supply(p_supply)),
                start_values=start,
                output=list(outputs),
                stop_time=stop_time,
                output_interval=interval,
                logger=self._log,
            )
        except FMICallException as e:  # an error status of the FMU
            raise FmuRefused(f"{self._last_error(since)} ({type(e).__name__})") from None
        if r["time"][-1] < stop_time - 1e-9:
            raise FmuRefused(f"stopped at t = {r['time'][-1]:.4f} s: {self._last_error(since)}")
        return r

    def experiment(
        self, name: str, valve: int, params: Params | None = None, outputs: Sequence[str] = OUTPUTS
    ) -> np.ndarray:
        points, stop = EXPERIMENTS[name]
        return self.simulate(points, stop, valve, params, outputs)

    # --- one instance, driven directly --------------------------------------------------

    def supply(self, p_supply: float | None) -> float:
        """The supply pressure given, or (None) the start value of the FMU's input."""
        return self.p_supply if p_supply is None else p_supply

    def instance(
        self, valve: int, current: float, p_supply: float | None = None, params: Params | None = None, name: str = "rig"
    ) -> FMU2Slave:
        """An initialised slave in the equilibrium at (current, p_supply); None: the start supply."""
        since = len(self.messages)
        s = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipped,
                      modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self._live_callbacks = _callbacks(self._log)
        s.instantiate(callbacks=self._live_callbacks)
        try:
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.setInteger([self.vr["valve"]], [valve])
            for k, v in (params or {}).items():
                if self.var[k].type == "Integer":
                    s.setInteger([self.vr[k]], [int(v)])
                else:
                    s.setReal([self.vr[k]], [float(v)])
            s.setReal([self.vr["current"], self.vr["p_supply"]], [current, self.supply(p_supply)])
            s.exitInitializationMode()
        except FMICallException:
            s.freeInstance()
            raise FmuRefused(self._last_error(since)) from None
        return s

    @staticmethod
    def release(s: FMU2Slave) -> None:
        s.terminate()
        s.freeInstance()

    def equilibrium(
        self,
        valve: int,
        current: float,
        p_supply: float | None = None,
        params: Params | None = None,
        outputs: Sequence[str] = ("p_brake",),
    ) -> tuple[dict[str, float], str]:
        """Outputs in the equilibrium at `current`: the FMU's initial state. Where the FMU
        finds no initial state there, run to steady state instead: start at 0 mA, step to
        `current`, run 120 s (near the threshold the brake volume settles through the actuator
        leakage, with time constants of seconds to tens of seconds). Returns ({output: value}, "initial" |
        "run"); raises FmuRefused if the run has not settled."""
        refs = [self.vr[o] for o in outputs]
        try:
            s = self.instance(valve, current, p_supply, params)
        except FmuRefused:
            points = [(0.0, 0.0), (1.0, 0.0), (1.0, current), (SETTLE_RUN, current)]
            r = self.simulate(points, SETTLE_RUN, valve, params, list(dict.fromkeys(("p_brake",) + tuple(outputs))),
                              interval=1.0, p_supply=p_supply)
            drift = np.ptp(r["p_brake"][-21:])
            if drift > 1e-7 * max(abs(r["p_brake"][-1]), 1e5):
                raise FmuRefused(
                    f"no initial state, and not settled after {SETTLE_RUN:g} s (drift {drift:.3g} Pa in 20 s)"
                ) from None
            return {o: float(r[o][-1]) for o in outputs}, "run"
        values = s.getReal(refs)
        self.release(s)
        return dict(zip(outputs, values, strict=True)), "initial"

    def linearise(
        self,
        valve: int,
        current: float,
        p_supply: float | None = None,
        params: Params | None = None,
        output: str = "p_brake",
    ) -> "Linear":
        """A, B, C, D of current -> output at the equilibrium, over the active states
        (fmi2GetDirectionalDerivative; inactive line states have all partials 0)."""
        s = self.instance(valve, current, p_supply, params, name="linearise")
        try:
            a = np.array([s.getDirectionalDerivative(self.derivatives, [x], [1.0]) for x in self.states]).T
            active = [i for i in range(len(self.states)) if a[i].any() or a[:, i].any()]
            a = a[np.ix_(active, active)]
            b = np.array(s.getDirectionalDerivative([self.derivatives[i] for i in active], [self.vr["current"]], [1.0]))
            c = np.array([s.getDirectionalDerivative([self.vr[output]], [self.states[i]], [1.0])[0] for i in active])
            d = s.getDirectionalDerivative([self.vr[output]], [self.vr["current"]], [1.0])[0]
        finally:
            self.release(s)
        return Linear(a, b, c, d, [self.state_names[i] for i in active])

    def sine_response(
        self,
        valve: int,
        bias: float,
        amplitude: float,
        frequency: float,
        settle: float,
        cycles: int,
        points_per_period: int = 100,
        params: Params | None = None,
    ) -> tuple[complex, float, float]:
        """The FMU from the equilibrium at `bias`, driven by bias + amplitude*sin(2 pi f t),
        the current continuous and piecewise linear between communication points (value and
        fmi2SetRealInputDerivatives). After `settle` seconds (rounded up to whole periods)
        the fundamental of p_brake is fitted over `cycles` periods. Returns the complex
        gain [Pa/A], the rms of the fit residual relative to the rms of the fundamental
        (harmonics and what is left of the transient) and the spool's half peak-to-peak
        excursion over the fitted periods [m]."""
        s = self.instance(valve, bias, params=params, name="sine")
        n = points_per_period
        h = 1.0 / (frequency * n)
        w = 2 * np.pi * frequency
        n_settle = int(np.ceil(settle * frequency)) * n
        n_fit = cycles * n
        cur, pb, xv = self.vr["current"], self.vr["p_brake"], self.vr["x_spool"]
        t_fit, p_fit, x_fit = [], [], []
        try:
            for k in range(n_settle + n_fit):
                t = k * h
                u0 = bias + amplitude * np.sin(w * t)
                u1 = bias + amplitude * np.sin(w * (t + h))
                s.setReal([cur], [u0])
                s.setRealInputDerivatives([cur], [1], [(u1 - u0) / h])
                s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                if k >= n_settle:
                    p, x = s.getReal([pb, xv])
                    t_fit.append(t + h)
                    p_fit.append(p)
                    x_fit.append(x)
        finally:
            self.release(s)
        c, residual = fundamental(np.array(t_fit), np.array(p_fit), frequency)
        # The input is the linear interpolation of the sine's samples: its fundamental is
        # the sine's times sinc^2(f h), in phase.
        return c / (amplitude * np.sinc(frequency * h) ** 2), residual, (max(x_fit) - min(x_fit)) / 2


class Linear:
    """x' = A x + B u, y = C x + D u (deviations from the equilibrium)."""

    def __init__(self, a: np.ndarray, b: np.ndarray, c: np.ndarray, d: float, names: list[str]) -> None:
        self.a, self.b, self.c, self.d, self.names = a, b, c, d, names

    def response(self, frequencies: np.ndarray) -> np.ndarray:
        n = len(self.b)
        eye = np.eye(n)
        return np.array([self.c @ np.linalg.solve(2j * np.pi * f * eye - self.a, self.b) + self.d for f in frequencies])

    def static_gain(self) -> float:
        return self.d - self.c @ np.linalg.solve(self.a, self.b)

    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.a)


def interface_parameters() -> list[dict[str, str | None]]:
    """Every parameter of modelDescription/BrakePressureServoValve.xml (the one source of
    the interface) with type, start, min, max and source."""
    root = ET.parse(INTERFACE).getroot()
    out = []
    for v in root.iter("Variable"):
        if v.get("causality") != "parameter":
            continue
        out.append({k: v.get(k) for k in ("name", "type", "start", "min", "max", "source")})
    return out


# --- reference CSVs -------------------------------------------------------------------------

REFERENCE = os.path.join(HERE, "reference")


def reference_times(name: str) -> np.ndarray:
    """The sample times kept in a reference CSV: 1 ms over the steps' transient
    (0.19 ... 0.5 s), 10 ms elsewhere; 10 ms over the slow ramp."""
    _, stop = EXPERIMENTS[name]
    k = np.arange(int(round(stop / DT)) + 1)
    keep = k % 10 == 0
    if name.startswith("step"):
        keep |= (k >= 190) & (k <= 500)
    return k[keep] * DT


def write_csv(
    path: str, columns: Sequence[str], data: Mapping[str, Sequence[float]] | np.ndarray, digits: int = 9
) -> None:
    """CSV with quoted headers (variable names) and unquoted numbers."""
    with open(path, "w") as f:
        f.write(",".join(f'"{c}"' for c in columns) + "\n")
        for row in zip(*(data[c] for c in columns), strict=True):
            f.write(",".join(f"{v:.{digits}g}" for v in row) + "\n")


def read_csv(path: str) -> dict[str, np.ndarray]:
    with open(path) as f:
        header = [h.strip().strip('"') for h in f.readline().split(",")]
    values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: values[:, i] for i, h in enumerate(header)}


def rows_at(result: np.ndarray, times: Sequence[float] | np.ndarray) -> np.ndarray:
    """Indices of the samples of `result` at `times` (the 1 ms grid)."""
    idx = np.rint(np.asarray(times) / DT).astype(int)
    assert np.allclose(result["time"][idx], times, rtol=0, atol=1e-9)
    return idx


# Static characteristic: currents [A] and supply pressures [Pa] of the reference.
STATIC_CURRENTS = np.round(np.concatenate([
    np.arange(-40, -5, 5), np.arange(-5, 6, 0.25), np.arange(6, 40.5, 1)]) * 1e-3, 6)
STATIC_SUPPLIES = (10e6, 15e6, 21e6)
STATIC_OUTPUTS = ("p_brake", "x_spool", "p_pilot", "p_return")

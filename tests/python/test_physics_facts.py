"""Physics facts computed here from the parameters (the start values of the FMU's model
description) by formulas written in this file, not by calling a model, and compared with
the FMU through fmpy: its outputs, its equilibria, its state derivatives at states set
through Model Exchange, and its linearisation (fmi2GetDirectionalDerivative). Each test
states the agreement measured and its bound (about ten times it, or the formula's known
approximation). validation/PHYSICS-FACTS.md explains each fact and its source.

The FMU is built by `cargo xtask fmu`; its path is $BPSV_FMU or
target/fmu/BrakePressureServoValve.fmu.
"""

import ctypes
import math
import os
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave
from scipy.optimize import brentq, newton

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FMU = os.environ.get("BPSV_FMU", os.path.join(REPO, "target", "fmu", "BrakePressureServoValve.fmu"))
TSBPSV, PROTOTYPE = 1, 2


@pytest.fixture(scope="module")
def md():
    assert os.path.isfile(FMU), f"{FMU} is missing: build it with `cargo xtask fmu`"
    return read_model_description(FMU)


@pytest.fixture(scope="module")
def unzipped(md):
    d = extract(FMU)
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="module")
def par(md):
    """{name: start value} of every parameter of the model description."""
    out = {}
    for v in md.modelVariables:
        if v.causality == "parameter":
            out[v.name] = float(v.start) if v.type == "Real" else int(v.start)
    return out


def vrs(md) -> dict[str, int]:
    return {v.name: v.valueReference for v in md.modelVariables}


def started(md, unzipped, current, valve=TSBPSV, segments=4, me=False):
    """An instance initialised in the equilibrium at `current` (15 MPa supply)."""
    cls = FMU2Model if me else FMU2Slave
    ident = (md.modelExchange if me else md.coSimulation).modelIdentifier
    s = cls(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=ident, instanceName="facts")
    vr = vrs(md)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setInteger([vr["valve"], vr["brake_line.segments"], vr["return_line.segments"]], [valve, segments, segments])
    s.setReal([vr["current"]], [current])
    s.exitInitializationMode()
    if me:
        s.enterContinuousTimeMode()
    return s


def freed(s) -> None:
    s.terminate()
    s.freeInstance()


def jacobian(md, s, names: list[str]) -> np.ndarray:
    """d der(x_i) / d x_j for the states `names`, column by column."""
    vr, der = vrs(md), {v.derivative.name: v.name for v in md.modelVariables if v.derivative is not None}
    rows = [vr[der[n]] for n in names]
    return np.array([s.getDirectionalDerivative(rows, [vr[n]], [1.0]) for n in names]).T


def active_states(md, segments=4) -> list[str]:
    """The states in use with `segments` segments per line (MODEL.md, 'System and states')."""
    names = [v.name for v in md.modelVariables if v.causality == "local" and v.derivative is None]

    def used(n: str) -> bool:
        if "_line." not in n:
            return True
        k = int(n.split("[")[1][:-1])
        return k <= segments if ".p[" in n else 1 <= k <= segments

    return [n for n in names if used(n)]


def bulk_modulus(par, p: float) -> float:
    """1/c(p) of the oil with entrained air (MODEL.md, 'Air release and cavitation')."""
    a, n = par["oil.air_fraction"], par["oil.polytropic_index"]
    z0 = par["oil.p_atm"] - par["oil.p_vapour"]
    z = p + z0
    return 1.0 / ((1.0 - a) / par["oil.beta"] + a / (n * z) * (z0 / z) ** (1.0 / n))


# --- Eq 18 and Eq 19: the static pressure gain -------------------------------------------


def gain_formula(par, valve: int, i: float) -> float:
    """d pb / d i of Eq 18 (TSBPSV) or Eq 19 (prototype) with the spool at null: the
    armature's static angle (Eq 1-2), the blocked pilot pressure kq*r*theta/kc (Eq 3-4),
    times the slopes of the current's and the jet's saturation (MODEL.md)."""
    s_i = (i / (1.5 * par["torque_motor.i_max"])) ** 8
    die = (1.0 + s_i) ** -1.125  # d/di of i/(1 + (i/1.5 i_max)^8)^(1/8)
    ie = i / (1.0 + s_i) ** 0.125
    kq, kc, r = par["jet_pipe.kq"], par["jet_pipe.kc"], par["jet_pipe.r"]
    stiff = par["torque_motor.Ka"] - par["torque_motor.Km"]
    kfg, rf = par["prototype.Kfg"], par["prototype.r_f"]
    if valve == PROTOTYPE:
        stiff += kfg * rf * rf
    dtheta = par["torque_motor.Kt"] * die / stiff
    z = kq * r * par["torque_motor.Kt"] * ie / stiff
    s_j = (z / (kc * par["jet_pipe.recovery"] * 15e6)) ** 8
    dpl = kq * r / kc * (1.0 + s_j) ** -1.125 * dtheta
    if valve == TSBPSV:
        return par["spool.A1"] / par["spool.A2"] * dpl
    return (par["spool.A1"] * dpl - kfg * rf * dtheta) / par["prototype.Ac"]


@pytest.mark.parametrize(
    "valve, current, bound",
    # measured (FMU / formula - 1): TSBPSV 20 mA -0.69 %, 40 mA -1.37 %; prototype
    # -0.21 %, -0.27 %. Eq 18/19 at null leave out the spool's steady opening (it feeds
    # the leakage Cb*pb, so it grows with pb, and K*xv with it) and the flow force of the
    # open edge; in the level these are 0.40 % and 0.67 % of pb for the TSBPSV
    # (test_independent.py evaluates them), twice that in the slope. Bounds: the
    # approximation's error, 1.5 % and 3 %; 0.5 % for the prototype (its Ac is larger
    # relative to the neglected forces).
    [(TSBPSV, 0.02, 0.015), (TSBPSV, 0.04, 0.03), (PROTOTYPE, 0.02, 0.005), (PROTOTYPE, 0.04, 0.005)],
)
def test_static_pressure_gain_of_eq_18_19(md, unzipped, par, valve, current, bound):
    """D - C A^-1 B from the current to p_brake, the FMU's linearisation in its equilibrium."""
    vr = vrs(md)
    s = started(md, unzipped, current, valve)
    try:
        names = active_states(md)
        a = jacobian(md, s, names)
        rows = [vr[f"der({n})"] for n in names]
        b = np.array(s.getDirectionalDerivative(rows, [vr["current"]], [1.0]))
        c = np.array([s.getDirectionalDerivative([vr["p_brake"]], [vr[n]], [1.0])[0] for n in names])
        d = s.getDirectionalDerivative([vr["p_brake"]], [vr["current"]], [1.0])[0]
        gain = d - c @ np.linalg.solve(a, b)
    finally:
        freed(s)
    assert gain == pytest.approx(gain_formula(par, valve, current), rel=bound)


# --- Eq 1-4: torque motor and jet pipe, small signal --------------------------------------


def nearest(eigs: np.ndarray, target: complex) -> complex:
    return complex(eigs[np.argmin(np.abs(eigs - target))])


def test_torque_motor_and_jet_pipe_small_signal(md, unzipped, par):
    """Eq 1-2 linearised: Ja s^2 + Ba s + (Ka - Km) = 0 (TSBPSV: no feedback spring, so the
    armature's rows hold only theta and omega and its roots are eigenvalues of the whole
    linearisation). Eq 3-4 with the spool (Eq 5) and the ports held: (s + beta kc/Vcv)
    (Mv s^2 + Bv s + K_s) + beta A1^2/Vcv s = 0, K_s = K + k_f W (p_s - p_B) the spring and
    the open edge's flow-force stiffness. Measured: armature roots within 2.1e-10 relative
    (the eigenvalue solver on the whole, badly scaled matrix; bound 2e-9); the pilot-spool
    pair within 1e-7 of the FMU's Jacobian block (bound
    1e-5), and the whole linearisation's nearest mode 0.11 % in |lambda| and 1.0 % in
    zeta from it (the port pressures do move; bounds 1 % and 10 %)."""
    ja, ba, k = par["torque_motor.Ja"], par["torque_motor.Ba"], par["torque_motor.Ka"] - par["torque_motor.Km"]
    wn, zeta = math.sqrt(k / ja), ba / (2.0 * math.sqrt(k * ja))  # 622 Hz, 1.16: overdamped
    roots = [-wn * (zeta + math.sqrt(zeta * zeta - 1.0)), -wn * (zeta - math.sqrt(zeta * zeta - 1.0))]
    s = started(md, unzipped, 0.04)
    try:
        names = active_states(md)
        eigs = np.linalg.eigvals(jacobian(md, s, names))
        block = ["jet_pipe.p_L", "spool.x", "spool.v"]
        pilot = np.linalg.eigvals(jacobian(md, s, block))
        p_b = s.getReal([vrs(md)["p_port_B"]])[0]
    finally:
        freed(s)
    for r in roots:
        assert nearest(eigs, r) == pytest.approx(r, rel=2e-9)
    beta, kc, vcv, a1 = par["oil.beta"], par["jet_pipe.kc"], par["jet_pipe.Vcv"], par["spool.A1"]
    kf = 2.0 * par["spool.Cd"] * par["spool.Cv"] * math.cos(par["spool.jet_angle"])
    k_s = par["spool.K"] + kf * par["spool.W"] * (15e6 - p_b)
    poly = np.polymul([1.0, beta * kc / vcv], [par["spool.Mv"], par["spool.Bv"], k_s]) + [0, 0, beta * a1**2 / vcv, 0]
    pair = max(np.roots(poly), key=lambda z: z.imag)
    assert nearest(pilot, pair) == pytest.approx(pair, rel=1e-5)
    mode = nearest(eigs, pair)
    assert abs(mode) == pytest.approx(abs(pair), rel=0.01)
    assert -mode.real / abs(mode) == pytest.approx(-pair.real / abs(pair), rel=0.1)


# --- Lines: wave speed and first resonance -------------------------------------------------


def line_mode(par, line: str, p: float, g_end: float) -> complex:
    """First mode of a lossless line (wave speed a from the oil law at pressure p) closed at
    both ends by the volumes it connects to, the far end leaking with conductance g_end.
    With the line's transfer matrix and the end admittances Y = j*omega*C + G (flow into
    the end volume per pressure; Y0 at the valve's port, YL at the far end):
    sin(th)/Zc - j (Y0 + YL) cos(th) + Zc Y0 YL sin(th) = 0, th = omega L / a, Zc = rho a/A.
    Closed ends without volumes give the half wave a/2L; a large far volume (the actuator
    chamber, 3.7 line volumes) turns it towards the quarter wave a/4L of an open end. The
    root is sought from the quarter wave (brake line) or the half wave (return line).
    Returns (lambda = j*omega, a)."""
    k = bulk_modulus(par, p)
    a = math.sqrt(k / par["oil.rho"])
    area, length = math.pi * par[line + ".d"] ** 2 / 4.0, par[line + ".L"]
    zc = par["oil.rho"] * a / area
    v_far = par["actuator.Vgb"] - area * length if line == "brake_line" else par["relief_valve.Vh"]
    c0, cl = par[line + ".V_port"] / k, v_far / k

    def f(w: complex) -> complex:
        th, y0, yl = w * length / a, 1j * w * c0, 1j * w * cl + g_end
        return np.sin(th) / zc - 1j * (y0 + yl) * np.cos(th) + zc * y0 * yl * np.sin(th)

    start = 2 * math.pi * a / (4 * length if line == "brake_line" else 2 * length)
    return 1j * complex(newton(f, start + 0j, tol=1e-9, maxiter=200)), a


def test_line_wave_speed_and_first_resonance(md, unzipped, par):
    """Each line's block of the FMU's Jacobian at the 40 mA equilibrium (its node pressures
    and segment flows; the valve's, the piston's and the relief valve's states held, so its
    ends are the volumes they are, plus the conductances on the end nodes' diagonal) with
    16 segments, against the distributed line of line_mode. The far-end conductances: the
    actuator leakage Cb (Eq 8); at the relief valve the cone orifice dQa/dp = Qa/(2 p_in)
    at a held lift (Eq 10) and the damping orifice Rc = pi delta^4/(128 mu l) to the held
    control chamber (Eq 14-15). The brake line's damping is its wall friction, left out of
    the formula. Measured: brake line 247.67 against 247.80 Hz (-0.05 %), return line
    366.73 against 366.63 Hz (+0.03 %), its damping ratio 0.3094 against 0.3058 (+1.2 %);
    bounds 0.5 % and 12 %. With 4 segments the lumping costs -0.9 % and -3.6 %."""
    vr, seg = vrs(md), 16
    s = started(md, unzipped, 0.04, segments=seg)
    try:
        names = active_states(md, seg)
        out = dict(zip(["p_brake", "p_return", "p_relief", "Q_relief"],
                       s.getReal([vr[n] for n in ["p_brake", "p_return", "p_relief", "Q_relief"]]), strict=True))
        blocks = {ln: np.linalg.eigvals(jacobian(md, s, [n for n in names if n.startswith(ln + ".")]))
                  for ln in ("brake_line", "return_line")}
    finally:
        freed(s)
    mu = par["oil.rho"] * par["oil.nu"]
    r_c = math.pi * par["relief_valve.delta"] ** 4 / (128.0 * mu * par["relief_valve.l"])
    g_relief = out["Q_relief"] / (2.0 * out["p_relief"]) + r_c
    for line, p, g, zeta_bound in [("brake_line", out["p_brake"], par["actuator.Cb"], None),
                                   ("return_line", 0.5 * (out["p_return"] + out["p_relief"]), g_relief, 0.12)]:
        lam, a = line_mode(par, line, p, g)
        fmu = nearest(blocks[line], lam)
        assert abs(fmu) == pytest.approx(abs(lam), rel=5e-3), f"{line}: a = {a:.1f} m/s"
        if zeta_bound is not None:
            assert -fmu.real / abs(fmu) == pytest.approx(-lam.real / abs(lam), rel=zeta_bound)
        else:
            assert 0 < -fmu.real / abs(fmu) < 0.02  # friction alone: zeta 0.009
    # the wave speed itself: at 10 MPa within 0.4 % of the air-free sqrt(beta/rho) (Table 1's E)
    assert math.sqrt(bulk_modulus(par, out["p_brake"]) / par["oil.rho"]) == pytest.approx(
        math.sqrt(par["oil.beta"] / par["oil.rho"]), rel=4e-3)


# --- states set through Model Exchange ----------------------------------------------------


class MeState:
    """A Model Exchange instance in the 40 mA equilibrium whose states are set by name, and
    whose derivatives and outputs are read at them."""

    def __init__(self, md, unzipped) -> None:
        self.md, self.vr = md, vrs(md)
        self.s = started(md, unzipped, 0.04, me=True)
        self.names = [v.name for v in md.modelVariables if v.causality == "local" and v.derivative is None]
        self.x = np.zeros(len(self.names))
        self.s.getContinuousStates(self.x.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), self.x.size)

    def set(self, **states: float) -> None:
        for n, v in states.items():
            self.x[self.names.index(n.replace("__", "."))] = v
        self.s.setContinuousStates(self.x.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), self.x.size)

    def get(self, name: str) -> float:
        return self.s.getReal([self.vr[name]])[0]


@pytest.fixture
def me(md, unzipped):
    m = MeState(md, unzipped)
    yield m
    freed(m.s)


def relief_preload(par) -> float:
    """x_j0 from the quiescent flow (MODEL.md, 'Preload'): the nozzle flow at p_ref into
    p_set (Eq 16), the lift that passes it at p_set (Eq 10-11, square-root laws), Eq 13 at
    rest with pcj = p_set."""
    sq, p_set = math.sqrt(2.0 / par["oil.rho"]), par["relief_valve.p_set"]
    q = par["jet_pipe.Cd_nozzle"] * math.pi / 4 * par["jet_pipe.d_nozzle"] ** 2 * sq * math.sqrt(
        par["jet_pipe.p_ref"] - p_set)
    x = brentq(lambda x: relief_flow(par, x, p_set) - q, 1e-9, par["relief_valve.x_max"], xtol=1e-15)
    return (p_set * par["relief_valve.Aj"] - par["relief_valve.ks"] * x * p_set) / par["relief_valve.Kj"] - x


def relief_flow(par, x: float, p: float) -> float:
    """Eq 10-11: Cdj * pi (D - x sin(a) cos(a)) x sin(a) * sqrt(2 p / rho)."""
    al = par["relief_valve.alpha"]
    area = math.pi * (par["relief_valve.D"] - x * math.sin(al) * math.cos(al)) * x * math.sin(al)
    return par["relief_valve.Cdj"] * area * math.sqrt(2.0 * p / par["oil.rho"])


def test_relief_valve_cracking_pressure_and_flow_at_a_lift(me, par):
    """Cracking: at a lift of 2 nm (off the seat's contact, whose onset is 1 nm) with the
    inlet and control chamber at p, the cone's acceleration (Eq 13) changes sign at
    p_crack = Kj x_j0 / Aj (less the 2 nm of spring and the flow force ks*x*p there,
    5e-7 of it) and the pure square-root laws in x_j0, where the model takes the regularised
    ones (3e-8 m, 4 Pa: validation/independent/README.md). Measured -4.9e-6 relative
    (-2.9 Pa); bound 5e-5. Flow: at 0.2 mm lift and
    1 MPa, Q_relief against Eq 10-11 with the square-root law (the laminar transition
    dp_tr = 20 kPa takes (dp_tr/p)^2/4 = 1e-4 off it). Measured -1.0e-4; bound 1e-3."""
    n_in = "return_line.p[4]"
    p_crack = par["relief_valve.Kj"] * relief_preload(par) / par["relief_valve.Aj"]
    acc = []
    for p in (0.9 * p_crack, 1.1 * p_crack):
        me.set(relief_valve__x=2e-9, relief_valve__v=0.0, relief_valve__p_cj=p, **{n_in.replace(".", "__"): p})
        acc.append(me.get("der(relief_valve.v)"))
    assert acc[0] < 0 < acc[1]
    measured = 0.9 * p_crack + 0.2 * p_crack * acc[0] / (acc[0] - acc[1])  # linear in p
    assert measured == pytest.approx(p_crack, rel=5e-5)
    assert p_crack == pytest.approx(0.6e6 - 0.014e6, rel=0.01)  # 0.586 MPa: 14 kPa below p_set
    me.set(relief_valve__x=0.2e-3, **{n_in.replace(".", "__"): 1e6})
    assert me.get("Q_relief") == pytest.approx(relief_flow(par, 0.2e-3, 1e6), rel=1e-3)


def test_steady_flow_force_on_the_metering_edge(me, par):
    """Merritt (1967, 4.7): a jet through an edge opened x at pressure drop dp pulls the
    edge shut with F = 2 Cd Cv W x dp cos(theta), theta = 69 deg. At xv = 200 um (the P1->B
    edge open by xv + underlap, B->H shut) and port B at 5 MPa the force is the part of the
    spool's acceleration (Eq 5) that the other terms do not explain: Mv*der(v) - (A1 pL +
    A2 (pH - pB) - Bv v - K (xv + xv0)). Measured: +7.1e-4 relative against theta = 69 deg
    exactly, which is the parameter's rounding (1.204 rad, 7.2e-4 in cos theta; bound
    2e-3); with cos(spool.jet_angle) -1.2e-5, the laminar transition dp_tr = 50 kPa in
    J(dp), (dp_tr/dp)^2/2 = 1.25e-5 (bound 1e-4). Merritt's expression without Cv, as
    2 Cd W x dp cos(theta), would be 2 % lower."""
    xv, p_b, v = 200e-6, 5e6, 0.0
    me.set(spool__x=xv, spool__v=v, **{"brake_line__p[0]": p_b})
    p_l, p_h = me.get("p_pilot"), me.get("p_return")
    f_rest = (par["spool.A1"] * p_l + par["spool.A2"] * (p_h - p_b) - par["spool.Bv"] * v
              - par["spool.K"] * (xv + par["spool.x_v0"]))
    f_flow = par["spool.Mv"] * me.get("der(spool.v)") - f_rest
    merritt = 2 * par["spool.Cd"] * par["spool.Cv"] * par["spool.W"] * (xv + par["spool.underlap"]) * (
        15e6 - p_b) * math.cos(math.radians(69.0))
    assert -f_flow == pytest.approx(merritt, rel=2e-3)
    rounding = math.cos(par["spool.jet_angle"]) / math.cos(math.radians(69.0))
    assert -f_flow == pytest.approx(merritt * rounding, rel=1e-4)


# --- balances over a step run ----------------------------------------------------------------


def stored_per_volume(par, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(S(p), E(p)) per unit node volume: the oil stored beyond 0 Pa gauge and the
    compression energy int_0^p p' c(p') dp' of the oil law (MODEL.md, n = 1 closed form)."""
    assert par["oil.polytropic_index"] == 1
    a, z0 = par["oil.air_fraction"], par["oil.p_atm"] - par["oil.p_vapour"]
    cl, z = (1.0 - a) / par["oil.beta"], p + z0
    return cl * p + a * (1.0 - z0 / z), 0.5 * cl * p * p + a * z0 * (np.log(z / z0) - p / z)


def node_volumes(par, line: str) -> np.ndarray:
    """MODEL.md, 'Lines': half a segment at each end, whole ones inside, plus the port
    volume at the valve end and the actuator chamber (Vgb less the line) or Vh at the far end."""
    n, area = par[line + ".segments"], math.pi * par[line + ".d"] ** 2 / 4.0
    v = np.full(n + 1, area * par[line + ".L"] / n)
    v[0] = 0.5 * v[0] + par[line + ".V_port"]
    far = par["actuator.Vgb"] - area * par["brake_line.L"] if line == "brake_line" else par["relief_valve.Vh"]
    v[-1] = 0.5 * v[-1] + far
    return v


@pytest.fixture(scope="module")
def step_run(md):
    """The 40 mA step at 20 ms, to 0.2 s, sampled every 0.1 ms (TSBPSV)."""
    from fmpy import simulate_fmu

    names = ([f"brake_line.p[{k}]" for k in range(5)] + [f"return_line.p[{k}]" for k in range(5)]
             + [f"brake_line.q[{k}]" for k in range(1, 5)] + [f"return_line.q[{k}]" for k in range(1, 5)]
             + ["relief_valve.p_cj", "relief_valve.v", "x_relief", "y_piston", "v_piston", "p_brake", "Q_supply",
                "Q_relief", "Q_brake"])
    step = np.array([(0.0, 0.0, 15e6, 0.0, 0.0, 0.0), (0.02, 0.0, 15e6, 0.0, 0.0, 0.0),
                     (0.02, 0.04, 15e6, 0.0, 0.0, 0.0), (0.2, 0.04, 15e6, 0.0, 0.0, 0.0)],
                    dtype=[(n, float) for n in ("time", "current", "p_supply", "F_load", "brake_port.p",
                                                "brake_port.q")])
    return simulate_fmu(FMU, input=step, output=names, stop_time=0.2, output_interval=1e-4)


def integral(t: np.ndarray, y: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def test_volume_balance_over_a_step(step_run, par):
    """Every node's stored oil V_k S(p_k) (line nodes, the relief control chamber), the
    piston's and the cone's displaced volumes Ag y and Aj xj, against what came in and
    went out: Q_supply - Q_relief - Cb p_brake (the actuator's leakage to the drain), by the
    trapezoidal rule on the 0.1 ms samples. Measured: the change of 4.79 cm3 matched within
    2.3e-6 of it (the trapezoidal rule's error); bound 2.5e-5."""
    r = step_run
    s_b = sum(v * stored_per_volume(par, r[f"brake_line.p[{k}]"])[0] for k, v in
              enumerate(node_volumes(par, "brake_line")))
    s_r = sum(v * stored_per_volume(par, r[f"return_line.p[{k}]"])[0] for k, v in
              enumerate(node_volumes(par, "return_line")))
    s_c = par["relief_valve.Vcj"] * stored_per_volume(par, r["relief_valve.p_cj"])[0]
    stored = s_b + s_r + s_c + par["actuator.Ag"] * r["y_piston"] + par["relief_valve.Aj"] * r["x_relief"]
    net = r["Q_supply"] - r["Q_relief"] - par["actuator.Cb"] * r["p_brake"]
    change, inflow = stored[-1] - stored[0], integral(r["time"], net)
    assert inflow == pytest.approx(change, rel=2.5e-5)


def line_friction_power(par, line: str, r) -> tuple[np.ndarray, np.ndarray]:
    """(friction power, kinetic energy) of a line's segments from their flows: the laminar
    law blended into Blasius (MODEL.md, 'Lines'), dp_f = (f Re) mu l v / (2 d^2)."""
    n, d = par[line + ".segments"], par[line + ".d"]
    area, seg, mu = math.pi * d * d / 4.0, par[line + ".L"] / n, par["oil.rho"] * par["oil.nu"]
    power, kinetic = 0.0, 0.0
    for k in range(1, n + 1):
        q = r[f"{line}.q[{k}]"]
        v = q / area
        f_re = (64.0**4 + (0.316 * (np.abs(v) * d / par["oil.nu"]) ** 0.75) ** 4) ** 0.25
        power = power + q * f_re * mu * seg * v / (2.0 * d * d)
        kinetic = kinetic + par["oil.rho"] * seg * q * q / (2.0 * area)
    return power, kinetic


def test_energy_balance_over_a_step(step_run, par):
    """Hydraulic power supplied, p_s Q_supply, against what the orifices dissipate (the two
    metering edges Eq 7, the jet nozzle Eq 16, the cone Eq 10 and the damping orifice Eq 14,
    the leakage Cb pb^2, the lines' wall friction), the work done on the piston (Ag pb v)
    and on the cone (Aj pcj vj), and the change of the oil's compression energy and the
    lines' kinetic energy. The flows not among the outputs from their laws: Qs (Eq 16),
    Q_PB = Q_supply - Qs, Q_BH = Q_PB - Q_brake, Qc = Rc (p_in - pcj). The pilot stage is
    outside: Eq 3 takes its flow from no supply. Measured: within 6.8e-8 of the 101.8 J
    supplied (bound 7e-7); the 22.0 J of work on the piston against its damping, spring
    and kinetic energy (Eq 9) within 1.4e-9 (bound 1.5e-8)."""
    r, ps, sq = step_run, 15e6, math.sqrt(2.0 / par["oil.rho"])
    p_b, p_h, p_in, p_cj = r["brake_line.p[0]"], r["return_line.p[0]"], r["return_line.p[4]"], r["relief_valve.p_cj"]
    dp = ps - p_h
    q_s = par["jet_pipe.Cd_nozzle"] * math.pi / 4 * par["jet_pipe.d_nozzle"] ** 2 * sq * dp / (dp * dp + 1e8) ** 0.25
    q_pb = r["Q_supply"] - q_s
    q_bh = q_pb - r["Q_brake"]
    r_c = math.pi * par["relief_valve.delta"] ** 4 / (128.0 * par["oil.rho"] * par["oil.nu"] * par["relief_valve.l"])
    q_c = r_c * (p_in - p_cj)
    fb, kb = line_friction_power(par, "brake_line", r)
    fr, kr = line_friction_power(par, "return_line", r)
    lost = (q_pb * (ps - p_b) + q_bh * (p_b - p_h) + q_s * dp + r["Q_relief"] * p_in + q_c * (p_in - p_cj)
            + par["actuator.Cb"] * r["p_brake"] ** 2 + fb + fr)
    work = par["actuator.Ag"] * r["p_brake"] * r["v_piston"] + par["relief_valve.Aj"] * p_cj * r["relief_valve.v"]
    compression = sum(v * stored_per_volume(par, r[f"{ln}.p[{k}]"])[1] for ln in ("brake_line", "return_line")
                      for k, v in enumerate(node_volumes(par, ln)))
    stored = compression + par["relief_valve.Vcj"] * stored_per_volume(par, p_cj)[1] + kb + kr
    t = r["time"]
    supplied = integral(t, ps * r["Q_supply"])
    accounted = integral(t, lost + work) + stored[-1] - stored[0]
    piston = integral(t, par["actuator.Ag"] * r["p_brake"] * r["v_piston"])
    mech = (integral(t, (par["actuator.Bg"] + par["actuator.B_seal"]) * r["v_piston"] ** 2)
            + 0.5 * par["actuator.Kg"] * (r["y_piston"][-1] ** 2 - r["y_piston"][0] ** 2)
            + 0.5 * par["actuator.Mg"] * (r["v_piston"][-1] ** 2 - r["v_piston"][0] ** 2))
    assert accounted == pytest.approx(supplied, rel=7e-7)
    assert mech == pytest.approx(piston, rel=1.5e-8)

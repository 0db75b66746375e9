"""Aircraft brake housing at the far end of the valve's hydraulic brake port, as an FMI 2.0
co-simulation FMU.

Build: pythonfmu build -f AircraftBrake.py -d <out>

The brake side of the transmission-line (TLM) port: the valve FMU delivers the wave c
(its output brake_port.c) and the line's characteristic impedance Zc (its calculated
parameter brake_port.Zc, set here as the parameter Zc); the brake closes the port with

    p = c - Zc*q

and its own dynamics behind it: n_pistons pistons (each of area A_piston and mass
m_piston, with viscous and Coulomb seal friction, a return spring with preload held back by
the wear adjuster at the running clearance), the heat-sink stack past the clearance (one
stiffness and damping for the whole stack), stroke stops at 0 and y_max, the housing and
hose volume V0 (plus the pistons' swept volume) filled with oil whose compressibility is
the valve's law (liquid bulk modulus with entrained air down to the vapour pressure), and
leakage C_leak*p to the drain. Outputs p and q go to the valve's brake_port.p and
brake_port.q; y_piston, v_piston, p and F_clamp to the wheel. The equations and default
values are in validation/COSIMULATION.md ("The aircraft brake").

c is held over the step (the valve keeps the history and the interpolation of the port);
inside the step a two-stage L-stable Rosenbrock method (ROS2) with substeps of at most
h_max integrates the stored volume w (the oil's compression plus the pistons' displacement;
p follows from it through the oil's law), y and v: the oil column under light pistons rings
at kHz, well above what an explicit substep of 0.1 ms could carry. The volume that entered
(V_in = integral of q dt), the volume leaked (V_leak) and the energy that entered (E_in =
integral of p*q dt) are integrated with the same stages, so V_in - V_leak = V_stored (w's
change since t = 0) holds to rounding, a linear invariant of the method.
"""
import math
from collections.abc import Callable
from typing import Any

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

# Stroke-stop contact, as the valve's actuator: a stiff spring, critically damped.
STOP_STIFFNESS = 1e9  # N/m
GAMMA = 1.0 + 1.0 / math.sqrt(2.0)  # ROS2 (Verwer et al. 1999), L-stable
NOMINAL = (1e-9, 1e-4, 1e-3)  # m3, m, m/s: the finite-difference scale of the Jacobian's columns
FLOOR = 1.0  # Pa of air partial pressure below which the gas law continues linearly (the valve's)

PARAMETERS = ("Zc", "p0", "A_piston", "m_piston", "b_piston", "F_seal", "v_seal", "F_return0", "k_return",
              "clearance", "k_stack", "d_stack", "y_max", "V0", "C_leak", "beta", "air_fraction",
              "polytropic_index", "p_atm", "p_vapour", "h_max")
OUTPUTS = ("p", "q", "y_piston", "v_piston", "F_clamp", "V_in", "V_leak", "V_stored", "E_in")


class Oil:
    """The valve's compressibility law (hydraulics/src/oil.rs, the crate hydraulics): per unit volume the stored oil
    S(p) = (1 - a) p / beta + a (1 - (z0/z)^(1/n)), z = p + p_atm - p_vapour, and its
    compliance c(p) = dS/dp, continued linearly below z = 1 Pa."""

    def __init__(self, beta: float, air: float, n: float, p_atm: float, p_vapour: float) -> None:
        self.liquid, self.air, self.z0, self.inv_n = (1.0 - air) / beta, air, p_atm - p_vapour, 1.0 / n
        g = (self.z0 / FLOOR) ** self.inv_n
        self.c_floor = air * self.inv_n * g / FLOOR
        self.slope_floor = (1.0 + self.inv_n) / FLOOR
        self.s_floor = air * (1.0 - g)

    def law(self, p: float) -> tuple[float, float]:
        """(S(p), c(p))."""
        z = p + self.z0
        if z >= FLOOR:
            e = (self.z0 / z) ** self.inv_n
            return self.liquid * p + self.air * (1.0 - e), self.liquid + self.air * self.inv_n * e / z
        d = FLOOR - z
        return (self.liquid * p + self.s_floor - self.c_floor * d * (1.0 + 0.5 * self.slope_floor * d),
                self.liquid + self.c_floor * (1.0 + self.slope_floor * d))

    def pressure(self, s: float) -> float:
        """The gauge pressure p at which S(p) = s (S rises monotonically)."""
        L, a, z0 = self.liquid, self.air, self.z0
        if a == 0.0:
            return s / L
        if self.inv_n == 1.0:  # isothermal: L z^2 + b z - a z0 = 0 for z >= FLOOR
            b = a - L * z0 - s
            root = math.sqrt(b * b + 4.0 * L * a * z0)
            z = (root - b) / (2.0 * L) if b < 0.0 else 2.0 * a * z0 / (b + root)
        else:
            z = self._newton(s)
        if z >= FLOOR:
            return z - z0
        # below the floor S is quadratic in d = FLOOR - z
        k = 0.5 * self.c_floor * self.slope_floor
        rest = s - L * (FLOOR - z0) - self.s_floor
        d = 2.0 * -rest / ((L + self.c_floor) + math.sqrt((L + self.c_floor) ** 2 - 4.0 * k * rest))
        return FLOOR - d - z0

    def _newton(self, s: float) -> float:
        """z >= FLOOR with S(z - z0) = s by Newton's method (S is concave there: from above
        the iterates fall monotonically), or FLOOR if s lies below S there."""
        if s <= self.law(FLOOR - self.z0)[0]:
            return FLOOR - 1e-300
        z = max(self.z0 + s / self.liquid, FLOOR)
        for _ in range(100):
            value, slope = self.law(z - self.z0)
            step = (value - s) / slope
            z = max(z - step, FLOOR)
            if abs(step) <= 1e-12 * z:
                break
        return z


class Housing:
    """The brake's equations for a set of parameters (attributes named as PARAMETERS, plus
    n_pistons): the pistons lumped into one of n times the area, mass, friction and springs."""

    def __init__(self, prm: object) -> None:
        n = int(prm.n_pistons)
        self.A, self.M = n * prm.A_piston, n * prm.m_piston
        self.B, self.Fc, self.vc = n * prm.b_piston, n * prm.F_seal, prm.v_seal
        self.F0, self.K = n * prm.F_return0, n * prm.k_return
        self.clearance, self.ks, self.ds, self.y_max = prm.clearance, prm.k_stack, prm.d_stack, prm.y_max
        self.V0, self.Cl, self.Zc = prm.V0, prm.C_leak, prm.Zc
        self.stop_damping = 2.0 * math.sqrt(STOP_STIFFNESS * self.M)
        self.oil = Oil(prm.beta, prm.air_fraction, prm.polytropic_index, prm.p_atm, prm.p_vapour)

    def clamp(self, y: float, v: float) -> float:
        """The stack's clamp force past the running clearance, never pulling."""
        if y <= self.clearance:
            return 0.0
        return max(self.ks * (y - self.clearance) + self.ds * v, 0.0)

    def stops(self, y: float, v: float) -> float:
        """Contact force of the stroke stops at 0 (the adjuster's) and y_max."""
        if y < 0.0:
            return -STOP_STIFFNESS * y - self.stop_damping * v
        if y > self.y_max:
            return -STOP_STIFFNESS * (y - self.y_max) - self.stop_damping * v
        return 0.0

    def stored(self, p: float, y: float) -> float:
        """Stored volume change from p = 0, y = 0: the oil compressed in the housing, hose and
        swept volume, plus the pistons' displacement."""
        return (self.V0 + self.A * y) * self.oil.law(p)[0] + self.A * y

    def pressure(self, w: float, y: float) -> float:
        """The pressure at which the oil in the housing, hose and swept volume holds the stored
        volume w (from p = 0, y = 0) with the pistons at y."""
        return self.oil.pressure((w - self.A * y) / (self.V0 + self.A * y))

    def rates(self, c: float) -> Callable[[float, float, float], tuple[float, ...]]:
        """The right-hand side for a wave c held over the step: f(w, y, v) gives the rates
        of the stored volume w, of y and v, then those of V_in, V_leak, E_in. With w as the
        state, the volume balance w - w0 = V_in - V_leak is a linear invariant, which the
        Rosenbrock steps keep to rounding."""
        A, M, B, Fc, vc, F0, K, Cl, Zc = self.A, self.M, self.B, self.Fc, self.vc, self.F0, self.K, self.Cl, \
            self.Zc
        pressure, clamp, stops, tanh = self.pressure, self.clamp, self.stops, math.tanh

        def f(w: float, y: float, v: float) -> tuple[float, ...]:
            p = pressure(w, y)
            q = (c - p) / Zc  # the port: p = c - Zc q
            leak = Cl * p
            force = A * p - F0 - K * y - B * v - Fc * tanh(v / vc) - clamp(y, v) + stops(y, v)
            return q - leak, v, force / M, q, leak, p * q

        return f

    def static_position(self, p: float) -> float:
        """Piston position at rest under the pressure p: on the adjuster's stop below the
        return springs' preload, else against the springs (and the stack past the clearance)."""
        net = self.A * p - self.F0
        if net <= 0.0:
            return net / STOP_STIFFNESS
        y = net / self.K if self.K > 0.0 else math.inf
        if y > self.clearance and self.ks > 0.0:
            y = (net + self.ks * self.clearance) / (self.K + self.ks)
        return min(y, self.y_max)


def _inverse3(m: list[list[float]]) -> list[list[float]]:
    (a, b, c), (d, e, f), (g, h, i) = m
    co = (e * i - f * h, f * g - d * i, d * h - e * g)
    det = a * co[0] + b * co[1] + c * co[2]
    return [[co[0] / det, (c * h - b * i) / det, (b * f - c * e) / det],
            [co[1] / det, (a * i - c * g) / det, (c * d - a * f) / det],
            [co[2] / det, (b * g - a * h) / det, (a * e - b * d) / det]]


def ros2_step(f: Callable[[float, float, float], tuple[float, ...]], x: list[float], q: list[float],
              h: float) -> None:
    """One ROS2 step of length h, in place: x the states (w, y, v), q the quadratures
    (V_in, V_leak, E_in), integrated with the same stages (their Jacobian rows by the same
    finite differences)."""
    f0 = f(*x)
    jac = []
    for j in range(3):
        d = 1e-7 * max(abs(x[j]), NOMINAL[j])
        xp = list(x)
        xp[j] += d
        fj = f(*xp)
        jac.append([(fj[i] - f0[i]) / d for i in range(6)])  # column j
    gh = GAMMA * h
    w = _inverse3([[(1.0 if i == j else 0.0) - gh * jac[j][i] for j in range(3)] for i in range(3)])
    k1 = [sum(w[i][j] * f0[j] for j in range(3)) for i in range(3)]
    kq1 = [f0[3 + i] + gh * sum(jac[j][3 + i] * k1[j] for j in range(3)) for i in range(3)]
    f1 = f(*(x[i] + h * k1[i] for i in range(3)))
    r = [f1[i] - 2.0 * k1[i] for i in range(3)]
    k2 = [sum(w[i][j] * r[j] for j in range(3)) for i in range(3)]
    kq2 = [f1[3 + i] - 2.0 * kq1[i] + gh * sum(jac[j][3 + i] * k2[j] for j in range(3)) for i in range(3)]
    for i in range(3):
        x[i] += h * (1.5 * k1[i] + 0.5 * k2[i])
        q[i] += h * (1.5 * kq1[i] + 0.5 * kq2[i])


class AircraftBrake(Fmi2Slave):
    author = "brake pressure servo valve project"
    description = "Aircraft brake housing (pistons, return springs, clearance, stack, oil volume) at a TLM port"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.c = 0.0
        # the port (set Zc from the valve's brake_port.Zc, p0 from its brake_port.c after its initialization)
        self.Zc, self.p0 = 4.2e10, 0.0
        # pistons: one of the two sets of seven of an A320-class main-gear brake (COSIMULATION.md)
        self.n_pistons, self.A_piston, self.m_piston = 7, 2.83e-3, 0.3
        self.b_piston, self.F_seal, self.v_seal = 1.0e3, 200.0, 1e-3
        self.F_return0, self.k_return, self.clearance = 2000.0, 2.0e5, 0.5e-3
        self.k_stack, self.d_stack, self.y_max = 3.0e8, 2.0e4, 0.025
        self.V0, self.C_leak = 2.5e-5, 1e-14
        # the valve's oil (oil.* of the valve FMU)
        self.beta, self.air_fraction, self.polytropic_index, self.p_atm, self.p_vapour = 1.7e9, 0.005, 1.0, \
            101325.0, 1000.0
        self.h_max = 1e-4
        for name in OUTPUTS:
            setattr(self, name, 0.0)
        self._x, self._quad, self._stored0 = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0
        self._housing: Housing | None = None
        self.register_variable(Real("c", causality=Fmi2Causality.input))
        for name in PARAMETERS:
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Integer("n_pistons", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed))
        for name in OUTPUTS:
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def exit_initialization_mode(self) -> None:
        """At rest at p0 with the port closed (q = 0), as the valve's history before its first sample."""
        self._housing = h = Housing(self)
        p = float(self.p0)
        y = h.static_position(p)
        self._x = [h.stored(p, y), y, 0.0]
        self._quad = [0.0, 0.0, 0.0]
        self._stored0 = self._x[0]
        self.c = p
        self._outputs()

    def do_step(self, current_time: float, step_size: float) -> bool:
        if not (math.isfinite(self.c) and step_size > 0.0):
            return False
        n = max(1, math.ceil(step_size / self.h_max - 1e-9))
        f = self._housing.rates(float(self.c))
        for _ in range(n):
            ros2_step(f, self._x, self._quad, step_size / n)
        self._outputs()
        return all(math.isfinite(v) for v in self._x)

    def _outputs(self) -> None:
        h, (w, y, v) = self._housing, self._x
        p = h.pressure(w, y)
        self.p, self.y_piston, self.v_piston = p, y, v
        self.q = (float(self.c) - p) / h.Zc
        self.F_clamp = h.clamp(y, v)
        self.V_in, self.V_leak, self.E_in = self._quad
        self.V_stored = w - self._stored0

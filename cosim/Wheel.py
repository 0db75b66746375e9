"""Braked main-gear wheel of a landing aircraft, as an FMI 2.0 co-simulation FMU.

Build: pythonfmu build -f Wheel.py -d <out>

Brake stack: the brake piston (position y_piston from the valve model) closes a running
clearance against return springs, then compresses the stack (stiffness k_stack, damping
d_stack). The stack's clamp force gives the friction torque n_faces * mu_brake * r_mean *
F_clamp; the return springs plus the clamp force push back on the piston (output
F_reaction, the valve's F_load). Wheel and rotors with inertia J turn on a tyre whose
longitudinal friction follows Burckhardt's slip curve (surface 1 = dry asphalt, 2 = wet
asphalt, 3 = snow, 4 = ice). The aircraft mass share per braked wheel decelerates under tyre force and
aerodynamic drag. The energies dissipated by the brake, in tyre slip and by drag are
integrated with the states (RK4 substeps), so an energy balance can be checked.
"""
import math
from collections.abc import Callable
from typing import Any

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

# Burckhardt: mu(s) = c1 (1 - exp(-c2 s)) - c3 s; Burckhardt's sets for dry and wet asphalt,
# snow and ice, by the runway names of the parameter surface
BURCKHARDT = {1: (1.2801, 23.99, 0.52), 2: (0.857, 33.822, 0.347), 3: (0.1946, 94.129, 0.0646), 4: (0.05, 306.39, 0.0)}
SURFACES = {"dry": 1, "wet": 2, "snow": 3, "icy": 4}


class Wheel(Fmi2Slave):
    author = "brake pressure servo valve project"
    description = "Braked main-gear wheel, brake stack, tyre and aircraft share"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        # inputs
        self.p_brake = 0.0
        self.y_piston = 0.0
        self.v_piston = 0.0
        # parameters
        self.A_piston = 6.15e-4
        self.clearance = 1.0e-3
        self.F_return0 = 500.0
        self.k_return = 1.0e5
        self.k_stack = 2.0e6
        self.d_stack = 2.0e3
        self.n_faces = 8
        self.mu_brake = 0.45
        self.r_mean = 0.2
        self.J = 3.0
        self.R = 0.3
        self.m = 1500.0
        self.g = 9.81
        self.rho = 1.225
        self.CdA = 1.5
        self.v0 = 70.0
        self.surface = 1
        self.v_min = 1.0
        self.omega_eps = 0.5
        self.h_max = 1e-4
        # states and outputs
        self.v = 70.0
        self.omega = 70.0 / 0.3
        self.x = 0.0
        self.E_brake = 0.0
        self.E_tyre = 0.0
        self.E_drag = 0.0
        self.F_reaction = 0.0
        self.F_reaction_dot = 0.0
        self.F_clamp = 0.0
        self.F_piston = 0.0
        self.T_brake = 0.0
        self.F_tyre = 0.0
        self.slip = 0.0
        self.wheel_speed = 0.0
        self.a_wheel = 0.0
        self.E_kin = 0.0
        for name in ("p_brake", "y_piston", "v_piston"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in ("A_piston", "clearance", "F_return0", "k_return", "k_stack", "d_stack",
                     "mu_brake", "r_mean", "J", "R", "m", "g", "rho", "CdA", "v0", "v_min",
                     "omega_eps", "h_max"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))
        for name in ("n_faces", "surface"):
            self.register_variable(Integer(name, causality=Fmi2Causality.parameter,
                                           variability=Fmi2Variability.tunable))
        for name in ("v", "omega", "x", "E_brake", "E_tyre", "E_drag", "F_reaction",
                     "F_reaction_dot", "F_clamp", "F_piston", "T_brake", "F_tyre", "slip",
                     "wheel_speed", "a_wheel", "E_kin"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def exit_initialization_mode(self) -> None:
        self.v = self.v0
        self.omega = self.v0 / self.R
        self._outputs(0.0)

    def _clamp(self) -> tuple[float, float]:
        pen = self.y_piston - self.clearance
        if pen > 0.0:
            f = self.k_stack * pen + self.d_stack * self.v_piston
            df = self.k_stack * self.v_piston
            if f < 0.0:
                f, df = 0.0, 0.0
        else:
            f, df = 0.0, 0.0
        return f, df

    def _stage_function(self, Fc: float) -> Callable[[float, float], tuple[float, ...]]:
        """The right-hand side for a clamp force held over the step, with the parameters
        bound once (the RK4 substeps spend most of a rollout's time here): f(v, omega) gives
        the derivatives of v, omega, x, E_brake, E_tyre, E_drag, then the slip, the tyre
        force and the brake torque."""
        v_min, R, m, g, J, omega_eps = self.v_min, self.R, self.m, self.g, self.J, self.omega_eps
        c1, c2, c3 = BURCKHARDT[int(self.surface)]
        torque = self.n_faces * self.mu_brake * self.r_mean * Fc
        drag = 0.5 * self.rho * self.CdA
        exp, tanh, copysign = math.exp, math.tanh, math.copysign

        def f(v: float, omega: float) -> tuple[float, ...]:
            slip_speed = v - omega * R
            s = slip_speed / (v if v > v_min else v_min)
            a = abs(s)
            Tb = torque * tanh(omega / omega_eps)
            if v <= 0.0:  # stopped: the aircraft does not roll back
                Ft = Fd = dv = 0.0
            else:
                Ft = copysign(c1 * (1.0 - exp(-c2 * a)) - c3 * a, s) * m * g
                Fd = drag * v * abs(v)
                dv = -(Ft + Fd) / m
            return dv, (Ft * R - Tb) / J, v, Tb * omega, Ft * slip_speed, Fd * v, s, Ft, Tb

        return f

    def do_step(self, current_time: float, step_size: float) -> bool:
        Fc, _ = self._clamp()
        n = max(1, math.ceil(step_size / self.h_max - 1e-9))
        h = step_size / n
        f = self._stage_function(Fc)
        h2, h6 = 0.5 * h, h / 6.0
        v, omega, x, Eb, Et, Ed = self.v, self.omega, self.x, self.E_brake, self.E_tyre, self.E_drag
        for _ in range(n):
            a1, b1, c1, d1, e1, f1, _, _, _ = f(v, omega)
            a2, b2, c2, d2, e2, f2, _, _, _ = f(v + h2 * a1, omega + h2 * b1)
            a3, b3, c3, d3, e3, f3, _, _, _ = f(v + h2 * a2, omega + h2 * b2)
            a4, b4, c4, d4, e4, f4, _, _, _ = f(v + h * a3, omega + h * b3)
            v = max(v + h6 * (a1 + 2 * a2 + 2 * a3 + a4), 0.0)
            omega = max(omega + h6 * (b1 + 2 * b2 + 2 * b3 + b4), 0.0)
            x += h6 * (c1 + 2 * c2 + 2 * c3 + c4)
            Eb += h6 * (d1 + 2 * d2 + 2 * d3 + d4)
            Et += h6 * (e1 + 2 * e2 + 2 * e3 + e4)
            Ed += h6 * (f1 + 2 * f2 + 2 * f3 + f4)
        self.v, self.omega, self.x, self.E_brake, self.E_tyre, self.E_drag = v, omega, x, Eb, Et, Ed
        self._outputs(Fc)
        return True

    def _outputs(self, Fc_step: float) -> None:
        Fc, dFc = self._clamp()
        out = self._stage_function(Fc)(self.v, self.omega)
        self.a_wheel = out[1] * self.R
        self.slip = out[6]
        self.F_tyre = out[7]
        self.T_brake = out[8]
        self.F_clamp = Fc
        self.F_piston = self.p_brake * self.A_piston
        self.F_reaction = self.F_return0 + self.k_return * max(self.y_piston, 0.0) + Fc
        self.F_reaction_dot = self.k_return * self.v_piston + dFc
        self.wheel_speed = self.omega * self.R
        self.E_kin = 0.5 * self.m * self.v ** 2 + 0.5 * self.J * self.omega ** 2

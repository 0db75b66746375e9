"""Slip-based anti-skid controller as an FMI 2.0 co-simulation FMU: the law of
cosim/antiskid_law.py (the same as the Python master's), its bias integrator and release
timer advanced in doStep.

Build: pythonfmu build -f AntiSkid.py antiskid_law.py -d <out>

Inputs slip, a_wheel (wheel deceleration, m/s2), v (aircraft speed) from the wheel; output
current (the valve's input). doStep(t, h) evaluates the law at t with the inputs held over
the step and sets current for the step t to t + h; the pilot's demand is a function of the
communication time.
"""
from typing import Any

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

from antiskid_law import AntiSkidLaw


class AntiSkid(Fmi2Slave):
    author = "brake pressure servo valve project"
    description = "Slip-based anti-skid controller with pilot demand ramp"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.slip = 0.0
        self.a_wheel = 0.0
        self.v = 0.0
        self.current = 0.0
        self.bias = 0.0
        self.law = AntiSkidLaw()
        for name in AntiSkidLaw.PARAMETERS:
            setattr(self, name, getattr(self.law, name))
        for name in ("slip", "a_wheel", "v"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in AntiSkidLaw.PARAMETERS:
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))
        self.register_variable(Real("current", causality=Fmi2Causality.output))
        self.register_variable(Real("bias", causality=Fmi2Causality.output))

    def exit_initialization_mode(self) -> None:
        for name in AntiSkidLaw.PARAMETERS:
            setattr(self.law, name, float(getattr(self, name)))
        self.law.reset()
        self.bias = self.law.bias
        self.current = 0.0

    def do_step(self, current_time: float, step_size: float) -> bool:
        self.current = self.law(current_time, step_size, self.slip, self.a_wheel, self.v)
        self.bias = self.law.bias
        return True

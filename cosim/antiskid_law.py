"""The slip-based anti-skid law, shared by the Python master (cosim/master.py) and the
AntiSkid FMU (cosim/AntiSkid.py, which packs this file with it)."""


class AntiSkidLaw:
    """Slip-based anti-skid: the pilot demands full current; a pressure-bias integrator
    holds the slip near its target, and a release is commanded while the wheel decelerates
    much faster than the aircraft can (the skid onset) or the slip exceeds a limit. The
    pilot's demand ramps to full current over t_pedal. State: the bias (integrator) and the
    end of the current release."""

    PARAMETERS = ("i_max", "s_target", "s_release", "k_i", "k_p", "a_release", "t_hold",
                  "t_pedal", "v_off")

    def __init__(self, i_max: float = 0.04, s_target: float = 0.12, s_release: float = 0.2, k_i: float = 0.6,
                 k_p: float = 0.1, a_release: float = 30.0, t_hold: float = 0.02, t_pedal: float = 0.3,
                 v_off: float = 3.0) -> None:
        self.i_max, self.s_target, self.s_release = i_max, s_target, s_release
        self.k_i, self.k_p, self.a_release, self.t_hold = k_i, k_p, a_release, t_hold
        self.t_pedal, self.v_off = t_pedal, v_off
        self.reset()

    def reset(self) -> None:
        self.bias = self.i_max
        self.t_release_end = -1.0

    def pedal(self, t: float) -> float:
        return self.i_max * min(1.0, t / self.t_pedal)  # the pilot's brake application

    def __call__(self, t: float, h: float, slip: float, a_wheel: float, v: float) -> float:
        """The current for the step from t to t + h, from the wheel's slip, deceleration
        and the aircraft speed at t; advances the bias and the release timer."""
        pedal = self.pedal(t)
        if v < self.v_off:  # anti-skid off at taxi speed
            return pedal
        e = self.s_target - slip
        self.bias = min(self.i_max, max(0.0, self.bias + self.k_i * e * h))
        if slip > self.s_release or (a_wheel < -self.a_release and slip > 0.5 * self.s_target):
            if t >= self.t_release_end:  # a new release: lower the bias once
                self.bias *= 0.8
            self.t_release_end = t + self.t_hold
        if t < self.t_release_end:
            return 0.0
        return min(pedal, max(0.0, self.bias + self.k_p * e))

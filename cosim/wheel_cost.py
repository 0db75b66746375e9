"""What one 1 ms communication step of the wheel costs, in microseconds: its Python doStep alone
(cosim/Wheel.py, and another version of the file given as an argument), the same through
pythonfmu and fmpy with the master's setReal and getReal, those two calls alone, and the
same two calls on the compiled valve FMU (what the calls of a compiled wheel would cost).
Best of three repetitions of 3000 steps, braking on a wet runway from 50 m/s.

    python cosim/wheel_cost.py [OTHER_WHEEL.py]
"""
import importlib.util
import os
import sys
import tempfile
import time
from collections.abc import Callable

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import master  # noqa: E402

STEPS, H = 3000, 1e-3


def best(f: Callable[[], object], repeat: int = 3) -> float:
    """The smallest of `repeat` timings of f(), per step, in microseconds."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append((time.perf_counter() - t0) / STEPS * 1e6)
    return min(times)


def python_do_step(path: str) -> float:
    spec = importlib.util.spec_from_file_location(f"wheel_{abs(hash(path))}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    w = module.Wheel(instance_name="w", resources=None, visible=False)
    w.surface, w.v0 = 2, 50.0
    w.exit_initialization_mode()
    w.y_piston, w.p_brake = 1.3e-3, 8e6
    return best(lambda: [w.do_step(k * H, H) for k in range(STEPS)])


def wheel_through_fmpy() -> tuple:
    wheel = master.Slave(master.build_wheel(tempfile.mkdtemp()), "wheel")
    W, wv = wheel.fmu, wheel.ref
    W.setupExperiment(startTime=0.0)
    W.enterInitializationMode()
    W.setReal([wv["v0"]], [50.0])
    W.setInteger([wv["surface"]], [2])
    W.exitInitializationMode()
    ins, outs = [wv["p_brake"], wv["y_piston"], wv["v_piston"]], [wv[n] for n in master.WHEEL_OUTPUTS]

    def steps(do_step: bool) -> None:
        for k in range(STEPS):
            W.setReal(ins, [8e6, 1.3e-3, 0.0])
            if do_step:
                W.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
            W.getReal(outs)

    return best(lambda: steps(True)), best(lambda: steps(False))


def valve_calls() -> float:
    """setReal of 3 and getReal of 15 variables on the compiled valve FMU."""
    valve = master.Slave(master.VALVE_FMU, "valve")
    V, vv = valve.fmu, valve.ref
    V.setupExperiment(startTime=0.0)
    V.enterInitializationMode()
    V.exitInitializationMode()
    ins = [vv["current"], vv["F_load"], vv["p_supply"]]
    outs = [v for n, v in vv.items() if n.startswith(("p_", "x_", "Q_", "y_", "v_", "theta"))][:15]

    def calls() -> None:
        for _ in range(STEPS):
            V.setReal(ins, [0.02, 500.0, 15e6])
            V.getReal(outs)

    return best(calls)


def main() -> None:
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "Wheel.py")
    print(f"Wheel.do_step in Python: {python_do_step(here):.1f} us")
    if len(sys.argv) > 1:
        print(f"Wheel.do_step in Python, {sys.argv[1]}: {python_do_step(sys.argv[1]):.1f} us")
    full, calls = wheel_through_fmpy()
    print(f"wheel FMU through fmpy, setReal + doStep + getReal: {full:.1f} us; setReal + getReal alone: {calls:.1f} us")
    print(f"valve FMU (compiled), setReal of 3 + getReal of 15: {valve_calls():.1f} us")


if __name__ == "__main__":
    main()

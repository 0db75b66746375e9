"""Full rollouts from 70 m/s: TSBPSV against the prototype, dry and wet, and the
communication-step study (0.1-5 ms). Writes cosim/results/rollout.md and figures; with
--load port through the valve's hydraulic brake port with the aircraft brake FMU and the
transport wheel (cosim/brake_port.py), rollout_port.md and rollout_port_*.png.

    python cosim/rollout.py [--load port]
"""
import argparse
import os
import sys
import tempfile
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import master  # noqa: E402

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
NAMES = {1: "TSBPSV", 2: "prototype"}
SURF = {1: "dry", 2: "wet"}


def summary(r: dict[str, np.ndarray]) -> dict[str, float]:
    t = r["time"]
    j = np.argmax(r["v"] < 0.1) if (r["v"] < 0.1).any() else len(t) - 1
    lost = r["E_kin"][0] - r["E_kin"][j]
    diss = r["E_brake"][j] + r["E_tyre"][j] + r["E_drag"][j]
    fast = (t > 0.2) & (r["v"] > 3.0)
    return dict(t_stop=t[j], x_stop=r["x"][j], slip_max=r["slip"][fast].max(),
                slip_rms=np.sqrt(np.mean((r["slip"][fast & (t > 1.0)] - 0.12) ** 2)),
                E_brake=r["E_brake"][j], err=(lost - diss) / lost)


def row(s: dict[str, float], wall: float) -> str:
    """The cells of a rollout after valve, runway and step."""
    return (f"{s['t_stop']:.3f} | {s['x_stop']:.2f} | {s['slip_max']:.3f} | {s['slip_rms']:.4f} | "
            f"{s['E_brake']/1e6:.3f} | {s['err']:.1e} | {wall:.1f} |")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--load", choices=("rig", "port"), default="rig")
    load = ap.parse_args().load
    suffix = "" if load == "rig" else "_" + load
    os.makedirs(OUT, exist_ok=True)
    build = tempfile.mkdtemp()
    wheel = master.build_wheel(build)
    coupling = dict(load=load, brake_fmu=None)
    if load == "port":
        import brake_port

        coupling["brake_fmu"] = brake_port.build_brake(build)
    title, option = ("", "") if load == "rig" else (", through the brake port", " --load port")
    lines = [f"# Rollouts from 70 m/s{title} (cosim/rollout.py{option})", "",
             "| valve | runway | h [ms] | stop time [s] | stop distance [m] | max slip after 0.2 s "
             "| rms(slip - 0.12) after 1 s | brake energy [MJ] | energy balance error | wall [s] |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    runs = {}
    for surface in (1, 2):
        for valve in (1, 2):
            t0 = time.time()
            r = master.run(h=1e-3, t_end=15.0, v0=70.0, surface=surface, valve=valve, wheel_fmu=wheel, **coupling)
            wall = time.time() - t0
            runs[surface, valve] = r
            s = summary(r)
            lines.append(f"| {NAMES[valve]} | {SURF[surface]} | 1 | {row(s, wall)}")
            print(lines[-1], flush=True)
    for h in (5e-3, 2e-3, 5e-4, 2e-4, 1e-4):
        t0 = time.time()
        every = max(1, int(round(1e-3 / h)))
        r = master.run(h=h, t_end=15.0, v0=70.0, surface=2, valve=1, wheel_fmu=wheel, record_every=every,
                       **coupling)
        wall = time.time() - t0
        s = summary(r)
        lines.append(f"| TSBPSV | wet | {h*1e3:g} | {row(s, wall)}")
        print(lines[-1], flush=True)
    with open(os.path.join(OUT, f"rollout{suffix}.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    for surface in (1, 2):
        fig, ax = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
        for valve in (1, 2):
            r = runs[surface, valve]
            t = r["time"]
            ax[0].plot(t, r["v"], label=f"{NAMES[valve]} aircraft")
            ax[0].plot(t, r["wheel_speed"], "--", label=f"{NAMES[valve]} wheel")
            ax[1].plot(t, r["slip"], label=NAMES[valve])
            ax[2].plot(t, r["p_brake"] / 1e6, label=NAMES[valve])
            ax[3].plot(t, r["current"] * 1e3, label=NAMES[valve])
        ax[0].set_ylabel("speed [m/s]")
        ax[1].set_ylabel("slip")
        ax[1].set_ylim(-0.05, 0.4)
        ax[2].set_ylabel("p_brake [MPa]")
        ax[3].set_ylabel("current [mA]")
        ax[3].set_xlabel("time [s]")
        for a in ax:
            a.grid(True)
            a.legend(fontsize=8)
        fig.suptitle(f"Rollout from 70 m/s, {SURF[surface]} runway, anti-skid, h = 1 ms{title}")
        fig.tight_layout()
        fig.savefig(os.path.join(OUT, f"rollout{suffix}_{SURF[surface]}.png"), dpi=100)


if __name__ == "__main__":
    main()

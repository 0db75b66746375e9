"""The figures of the validation report, written to validation/figures/ (matplotlib, Agg).
Each function draws one figure from the runs and their metrics and returns its path
relative to validation/, as the report links it.
"""

import os

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from report.experiments import AMPLITUDES, BIAS, F_LINEARISATION, F_SWEEP  # noqa: E402
from rig import HERE, STATIC_SUPPLIES, TITLES, VALVES  # noqa: E402

FIGURES = os.path.join(HERE, "figures")
COLOURS = {1: "tab:blue", 2: "tab:red"}
# Section 5.3: measured overshoot of the 40 mA step (Figure 11).
PAPER_OVERSHOOT = {1: 0.05, 2: 0.20}
NOTE_BOX = {"facecolor": "white", "alpha": 0.8, "edgecolor": "0.8"}


def save(fig: Figure, name: str) -> str:
    os.makedirs(FIGURES, exist_ok=True)
    fig.savefig(os.path.join(FIGURES, name), dpi=100)
    plt.close(fig)
    return f"figures/{name}"


# --- static characteristic ------------------------------------------------------------------


def static_characteristic(current: np.ndarray, data: dict, figures: dict, p_supply: float) -> str:
    fig, ax = plt.subplots(2, 2, figsize=(12, 8.5))
    i = current
    for valve, name in VALVES.items():
        d = data[(valve, p_supply)]
        f = figures[(valve, p_supply)]
        ax[0, 0].plot(i * 1e3, d["p_brake"] / 1e6, "-", color=COLOURS[valve], label=name)
        ax[0, 1].plot(i * 1e3, d["p_brake"] / 1e6, ".-", color=COLOURS[valve], label=name)
        ax[0, 1].axvline(f["threshold"] * 1e3, color=COLOURS[valve], ls=":", lw=1)
        lin = i >= 5e-3 - 1e-12
        ax[1, 0].plot(i[lin] * 1e3, (d["p_brake"][lin] - (f["slope"] * i[lin] + f["intercept"])) / 1e3, ".-",
                      color=COLOURS[valve], label=f"{name}: max {f['linearity'] * 100:.2f} % of rated")
        for ps, ls in zip(STATIC_SUPPLIES, (":", "-", "--"), strict=True):
            ax[1, 1].plot(i * 1e3, data[(valve, ps)]["p_brake"] / 1e6, ls, color=COLOURS[valve],
                          label=f"{name}, {ps / 1e6:.0f} MPa")
    ax[0, 0].set_title("static characteristic, supply 15 MPa")
    ax[0, 1].set_title("near the threshold (dotted: threshold of the best line)")
    ax[0, 1].set_xlim(-5, 6)
    ax[0, 1].set_ylim(0.5, 1.6)
    ax[1, 0].set_title("deviation from the best straight line over 5 ... 40 mA")
    ax[1, 0].set_ylabel("deviation [kPa]")
    ax[1, 1].set_title("dependence on supply pressure")
    for a in ax.flat:
        a.set_xlabel("current [mA]")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
        if a is not ax[1, 0]:
            a.set_ylabel("brake pressure [MPa]")
    fig.tight_layout()
    return save(fig, "static_characteristic.png")


# --- the paper's experiments -------------------------------------------------------------------


def step(name: str, runs: dict, steps: dict) -> str:
    """A step of both valves, whole and its transient (in the spirit of Figures 8 and 11)."""
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.6), gridspec_kw={"width_ratios": [1.2, 1]})
    for valve, vname in VALVES.items():
        r, f = runs[(name, valve)], steps[(name, valve)]
        label = f"{vname}: overshoot {f['overshoot'] * 100:.1f} %"
        if name == "step_40mA":
            label += f" (paper, measured: {PAPER_OVERSHOOT[valve] * 100:.0f} %)"
        for a in ax:
            a.plot(r["time"], r["p_brake"] / 1e6, color=COLOURS[valve], label=label)
            a.axhline(f["static"] / 1e6, color=COLOURS[valve], ls=":", lw=1)
    ax[1].set_xlim(0.15, 0.55)
    ax[0].set_title(f"{TITLES[name]} at t = 0.2 s, supply 15 MPa (dotted: static characteristic)")
    ax[1].set_title("transient")
    for a in ax:
        a.set_xlabel("time [s]")
        a.set_ylabel("brake pressure [MPa]")
        a.grid(True, alpha=0.3)
    ax[0].legend(fontsize=8, loc="lower right")
    if name == "step_20mA":
        note = "paper: no overshoot figure for 20 mA;\n\"no obvious overshoot\" in its simulation (Sec. 4)"
        ax[1].text(0.98, 0.04, note, transform=ax[1].transAxes, ha="right", va="bottom", fontsize=8, bbox=NOTE_BOX)
    fig.tight_layout()
    return save(fig, f"{name}.png")


def ramp(runs: dict, ramps: dict) -> str:
    """The 40 mA ramp of both valves and its deviation from the static characteristic (in the
    spirit of Figure 10)."""
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.6))
    for valve, vname in VALVES.items():
        r = runs[("ramp_40mA", valve)]
        ax[0].plot(r["time"], r["p_brake"] / 1e6, color=COLOURS[valve], label=vname)
        t, e = r["time"], ramps[valve]["err"]
        up, down = (t >= 0) & (t <= 1.5), (t >= 3.0) & (t <= 4.5)
        ax[1].plot(r["current"][up] * 1e3, e[up] / 1e3, color=COLOURS[valve], label=f"{vname}, rising")
        ax[1].plot(r["current"][down] * 1e3, e[down] / 1e3, "--", color=COLOURS[valve], label=f"{vname}, falling")
    tw = ax[0].twinx()
    tw.plot(runs[("ramp_40mA", 1)]["time"], runs[("ramp_40mA", 1)]["current"] * 1e3, color="0.6", lw=1, ls="--")
    tw.set_ylabel("current [mA] (dashed)")
    ax[0].set_title("40 mA ramp: 0 → 40 mA over 1.5 s, hold 1.5 s, back over 1.5 s")
    ax[0].set_xlabel("time [s]")
    ax[1].set_title("p_brake − static characteristic at the same current")
    ax[1].set_xlabel("current [mA]")
    ax[1].set_ylabel("deviation [kPa]")
    ax[0].text(0.98, 0.04, "paper: no oscillation on either side (Sec. 4)", transform=ax[0].transAxes,
               ha="right", va="bottom", fontsize=8, bbox=NOTE_BOX)
    ax[0].set_ylabel("brake pressure [MPa]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8, loc="upper left" if a is ax[0] else "upper right")
    fig.tight_layout()
    return save(fig, "ramp_40mA.png")


# --- frequency response ------------------------------------------------------------------------


def frequency_response(out: dict) -> str:
    """Bode plot of the linearisation and of the sine sweeps, both valves."""
    fig, ax = plt.subplots(2, 1, figsize=(10, 8), sharex=True)
    for valve, name in VALVES.items():
        e = out[valve]
        ax[0].semilogx(F_LINEARISATION, e["db"], color=COLOURS[valve], label=f"{name}: linearisation")
        ax[1].semilogx(F_LINEARISATION, e["phase"], color=COLOURS[valve])
        for amp, marker in zip(AMPLITUDES, ("o", "x"), strict=True):
            s = e["sweeps"][amp]
            ax[0].semilogx(F_SWEEP, s["db"], marker, color=COLOURS[valve], ms=6 if marker == "o" else 7,
                           mfc="none", label=f"{name}: sine sweep ±{amp * 1e3:g} mA")
            ax[1].semilogx(F_SWEEP, s["phase"], marker, color=COLOURS[valve], ms=6 if marker == "o" else 7, mfc="none")
    ax[0].axhline(-3, color="k", lw=0.8, ls=":")
    ax[1].axhline(-90, color="k", lw=0.8, ls=":")
    ax[0].set_ylabel("|p_brake / current| relative to static gain [dB]")
    ax[1].set_ylabel("phase [deg]")
    ax[1].set_xlabel("frequency [Hz]")
    ax[0].set_ylim(-45, 12)
    ax[0].set_title(f"current → p_brake around {BIAS * 1e3:.0f} mA, supply 15 MPa")
    ax[0].legend(fontsize=8, ncol=2, loc="lower left")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return save(fig, "frequency_response.png")


# --- feedback area A2 ----------------------------------------------------------------------------


def _a2_steps(ax: Axes, cases: list[dict]) -> None:
    cmap = plt.get_cmap("viridis")
    for row in cases:
        if "step_40mA" in row:
            r = row["step_40mA"]
            ax.plot(r["time"], r["p_brake"] / 1e6, color=cmap(row["factor"] / 2),
                    lw=2.2 if row["factor"] == 1.0 else 1, label=f"{row['factor']:g} × A2")
    ax.set_xlim(0.15, 0.6)
    ax.set_title("40 mA step against the feedback area (TSBPSV)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("brake pressure [MPa]")
    ax.legend(fontsize=7, ncol=2)


def _a2_overshoot(ax: Axes, ok: list[dict], fx: np.ndarray) -> None:
    for name, marker in (("step_20mA", "s"), ("step_40mA", "o")):
        reg = np.array([r["regulates40"] if name == "step_40mA" else r["regulates20"] for r in ok])
        ov = np.array([r[name + "_fig"]["overshoot"] * 100 for r in ok])
        ax.plot(fx[reg], ov[reg], marker + "-", label=f"{TITLES[name]}")
        ax.plot(fx[~reg], ov[~reg], marker, mfc="none", color="0.5")
    ax.plot([], [], "o", mfc="none", color="0.5", label="saturated at supply (no regulation)")
    ax.axhline(5, color="k", ls=":", lw=1)
    ax.set_title("overshoot (dotted: paper's measured 5 % at 1 × A2, 40 mA)")
    ax.set_ylabel("overshoot σp [%]")


def a2_sweep(cases: list[dict], p_supply: float) -> str:
    """The 40 mA steps, overshoots, steady pressures and bandwidths over the feedback area."""
    fig, ax = plt.subplots(2, 2, figsize=(12, 8.5))
    _a2_steps(ax[0, 0], cases)
    ok = [r for r in cases if "error" not in r]
    fx = np.array([r["factor"] for r in ok])
    _a2_overshoot(ax[0, 1], ok, fx)
    steady = np.array([r["eq40"]["p_brake"] / 1e6 for r in ok])
    eq18 = np.array([np.nan if r["eq18"] is None else r["eq18"] / 1e6 for r in ok])
    ax[1, 0].plot(fx, steady, "o-", label="model, 40 mA")
    ax[1, 0].plot(fx, eq18, "k--", lw=1, label="Eq 18, spool at null")
    ax[1, 0].axhline(p_supply / 1e6, color="0.5", ls=":", label="supply")
    ax[1, 0].set_ylim(0, 30)
    ax[1, 0].set_title("steady brake pressure at 40 mA")
    ax[1, 0].set_ylabel("brake pressure [MPa]")
    bw = np.array([r.get("bw") or np.nan for r in ok], dtype=float)
    f90 = np.array([r.get("f90") or np.nan for r in ok], dtype=float)
    ax[1, 1].plot(fx, bw, "o-", label="−3 dB bandwidth")
    ax[1, 1].plot(fx, f90, "s-", label="−90° frequency")
    ax[1, 1].set_title(f"linearisation at {BIAS * 1e3:.0f} mA (regulating cases)")
    ax[1, 1].set_ylabel("frequency [Hz]")
    for a in (ax[0, 1], ax[1, 0], ax[1, 1]):
        a.set_xlabel("spool.A2 / 1.25e-5 m²")
        a.legend(fontsize=8)
    for a in ax.flat:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    return save(fig, "a2_sweep.png")


# --- sensitivity ---------------------------------------------------------------------------------


def sensitivity(most_influential: dict[int, list[tuple[str, dict]]], steps: dict) -> str:
    """Per valve, the overshoot of the 40 mA step at 0.5 and 1.5 times each of the most
    influential chosen parameters."""
    fig, ax = plt.subplots(1, 2, figsize=(13, 5.5))
    for a, (valve, vname) in zip(ax, VALVES.items(), strict=True):
        nominal = steps[("step_40mA", valve)]["overshoot"] * 100
        names = [n for n, _ in most_influential[valve]][::-1]
        for y, (_, e) in enumerate(most_influential[valve][::-1]):
            for fac, colour in ((0.5, "tab:orange"), (1.5, "tab:green")):
                f = e["cases"][fac]
                if isinstance(f, dict):
                    a.barh(y + (0.2 if fac == 1.5 else -0.2), f["overshoot"] * 100 - nominal, height=0.4, color=colour,
                           left=nominal, label=f"{'−' if fac == 0.5 else '+'}50 %" if y == len(names) - 1 else None)
                else:
                    a.text(nominal, y + (0.2 if fac == 1.5 else -0.2), " refused (bounds)", va="center", fontsize=7)
        a.axvline(nominal, color="k", lw=1)
        a.set_yticks(range(len(names)))
        a.set_yticklabels(names, fontsize=8)
        a.set_xlabel("overshoot of the 40 mA step [%]")
        a.set_title(f"{vname}: the 12 most influential chosen parameters")
        a.grid(True, axis="x", alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, "sensitivity.png")

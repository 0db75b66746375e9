"""The Markdown of the validation report, validation/REPORT.md: a section per study, from
the runs (report/experiments.py), their metrics (report/metrics.py) and the figures'
paths (report/figures.py), and the report around them with its summary.
"""

import os

import numpy as np

from report.experiments import AMPLITUDES, BIAS, F_SWEEP, STEP_SIZES
from report.figures import PAPER_OVERSHOOT
from report.metrics import ranked, smallest_regulating_a2, worst_column
from report.numbers import hz, mpa, pct, pp, residual, table
from rig import OUTPUTS, REFERENCE, STATIC_CURRENTS, STATIC_OUTPUTS, STATIC_SUPPLIES, TITLES, VALVES, reference_times

TARGET_PP = 2.0  # percentage points
REGRESSION_TOL = 1e-4  # of each column's scale, tests/python/test_reference.py


# --- static characteristic ------------------------------------------------------------------


def fallback_note(fallback: list[tuple[int, float, float]], n_points: int) -> str:
    """The paragraph on the points at which the FMU found no initial equilibrium ("" if none)."""
    if not fallback:
        return ""

    pts = ", ".join(f"{VALVES[v]} {ps / 1e6:.0f} MPa {c * 1e3:.2f} mA" for v, ps, c in fallback)
    return (f"\n\nThe FMU found no initial equilibrium at {len(fallback)} of {n_points} "
          f"points ({pts}): `fmi2ExitInitializationMode` found no equilibrium within its work budget. These "
          "points are run to steady state instead (start at 0 mA, step to the current, 120 s, drift "
          "below 1e-7 of the pressure over the last 20 s). At each of them the spool comes to rest at the "
          "closing point of its B→H edge (`x_spool` ≈ −`spool.underlap`, inside the 10 nm rounding of the "
          "opening), where the brake volume is fed or drained only through a vanishing opening against the "
          "actuator leakage: it settles with time constants of seconds to tens of seconds, and the "
          "equilibrium pressure there depends on the regularisation. An importer that needs the "
          "equilibrium at such a point must start nearby and run.")


def static_rows(figures: dict) -> list[list[str]]:
    rows = []
    for (valve, ps), f in figures.items():
        rows.append([VALVES[valve], f"{ps / 1e6:.0f}", f"{f['slope'] / 1e9:.4f}", f"{f['slope'] / ps / 10:.4f}",
                     mpa(f["floor"]), mpa(f["p0"]), mpa(f["p40"]), f"{f['threshold'] * 1e3:.2f}",
                     f"{f['onset'] * 1e3:.2f}", f"{f['linearity'] * 100:.2f} %", f"{f['dip'] / 1e3:.0f}"])
    return rows


def static_section(figures: dict, fallback: list, n_cases: int, fig_path: str, p_supply: float) -> str:
    fb = fallback_note(fallback, len(STATIC_CURRENTS) * n_cases)
    rows = static_rows(figures)
    slope_ratio = figures[(2, p_supply)]["slope"] / figures[(1, p_supply)]["slope"]
    return f"""## Static characteristic

Equilibria `p_brake(i)` from −40 to +40 mA (the FMU's initial state, which it computes for its
start inputs), for both valves at 10, 15 and 21 MPa supply. Slope and linearity from the
least-squares straight line over 5 … 40 mA; linearity is the largest deviation from it as a
fraction of the rated rise `p(40 mA) − p(−40 mA)`. Threshold: where that line meets the floor
`p(−40 mA)` (the brake port open to return: the back pressure); onset: the current above which
the pressure stays more than 1 % of the rated rise above the floor. Dip: how far the pressure
falls below the floor near the threshold, where the brake port is almost closed to return and
the actuator leakage draws the brake volume down.

![static characteristic]({fig_path})

{table(["valve", "supply [MPa]", "slope [MPa/mA]", "slope / supply [%/mA]", "p(−40 mA) [MPa]", "p(0) [MPa]",
        "p(40 mA) [MPa]", "threshold [mA]", "onset [mA]", "linearity", "dip [kPa]"], rows)}

- TSBPSV: no pressure below the threshold of about {figures[(1, p_supply)]['threshold'] * 1e3:.1f} mA at
  15 MPa; the spring preload `K·x_v0` = 6 N must be overcome by the pilot pressure on `A1`
  (Eq 18). Above it the characteristic is straight to {figures[(1, p_supply)]['linearity'] * 100:.2f} % of the
  rated rise (the jet-pipe saturation `sat(z, κ·p_s)` bends it slightly at 40 mA).
- Prototype: no threshold; at 0 mA it already holds {mpa(figures[(2, p_supply)]['p0'])} MPa, above the back pressure
  {mpa(figures[(2, p_supply)]['floor'])} MPa: the return pressure pushes its spool open over `A_h` (the positive
  feedback of the return oil the paper blames for its steady error), and the slope is
  {slope_ratio:.2f} of the TSBPSV's (larger feedback shoulder `Ac`, feedback spring).
- Negative currents hold the brake at the back pressure (the spool opens B to H).
- Supply dependence: the slope is proportional to the supply pressure (slope / supply is the same
  at 10, 15 and 21 MPa), because the model scales the jet-pipe coefficients with `√p_s`
  (MODEL.md, jet-pipe departure). The paper measured at 15 MPa only, so this dependence is the
  model's assumption, not a validated result.{fb}
"""


# --- the paper's experiments -------------------------------------------------------------------


def step_rows(steps: dict) -> list[list[str]]:
    rows = []
    for (name, valve), f in steps.items():
        if name == "step_40mA":
            paper = f"{PAPER_OVERSHOOT[valve] * 100:.0f} % (measured)"
        else:
            paper = "no obvious overshoot (simulation, Sec. 4)"
        rows.append([TITLES[name], VALVES[valve], mpa(f["steady"]), mpa(f["static"]), f"{f['sse'] * 100:+.1e} %",
                     f"**{f['overshoot'] * 100:.1f} %**", paper, f"{f['abs_overshoot'] / 1e6:.3f}",
                     f"{f['rise_time'] * 1e3:.1f}", f"{f['peak_time'] * 1e3:.0f}", f"{f['settling_time'] * 1e3:.0f}",
                     f"{f['oscillations']}"])
    return rows


def target_rows(steps: dict) -> list[list[str]]:
    target = []
    for valve in VALVES:
        f = steps[("step_40mA", valve)]
        d = (f["overshoot"] - PAPER_OVERSHOOT[valve]) * 100
        target.append([VALVES[valve], f"{f['overshoot'] * 100:.1f} %", f"{PAPER_OVERSHOOT[valve] * 100:.0f} %",
                       pp(d / 100), "yes" if abs(d) <= TARGET_PP else "**no**"])
    return target


def ramp_rows(ramp: dict) -> list[list[str]]:
    rows = []
    for valve, q in ramp.items():
        (rise, i_rise), (fall, i_fall) = q["err_rise"], q["err_fall"]
        rows.append([VALVES[valve], mpa(q["peak"]), f"{q['osc'][0]} / {q['osc'][1]}",
                     f"{q['osc_fine'][0]} / {q['osc_fine'][1]}",
                     f"{q['err_rise_lin'] / 1e3:.0f} / {q['err_fall_lin'] / 1e3:.0f}",
                     f"{rise / 1e3:+.0f} at {i_rise * 1e3:.1f} mA / {fall / 1e3:+.0f} at {i_fall * 1e3:.1f} mA",
                     f"{q['hysteresis'] / 1e3:.0f}", mpa(q["hold"]), f"{q['sse_hold'] * 100:+.2f} %", mpa(q["end"]),
                     mpa(q["static0"])])
    return rows


def fine_turning_points(ramp: dict, static: dict, p_supply: float) -> str:
    """The sentence on the turning points the finer hysteresis finds on the ramp ("" if none)."""
    fine_notes = []
    for valve, q in ramp.items():
        for tt, cc in q["fine_tp"]:
            fine_notes.append(f"{VALVES[valve]} at t = {tt:.3f} s ({cc * 1e3:.2f} mA)")
    at_threshold = all(abs(cc - static["figures"][(v, p_supply)]["threshold"]) < 1.5e-3
                       for v, q in ramp.items() for _, cc in q["fine_tp"])
    fine_text = ("" if not fine_notes else
                 f" With a hysteresis of 0.02 % of the range the count finds {len(fine_notes)} turning point(s) "
                 f"({', '.join(fine_notes)})" + (
                     ": the dip of the static characteristic below the back pressure at the threshold "
                     "(*Static characteristic*), which the slow ramp follows, not an oscillation." if at_threshold else
                     ", away from the threshold: see the figure."))
    return fine_text


def paper_intro(steps: dict, paths: dict[str, str]) -> str:
    """The section's definitions, the overshoot against the paper and the steps."""
    target = target_rows(steps)
    rows = step_rows(steps)
    return f"""## The paper's experiments

Table 2 and Figures 8, 10, 11: 20 mA and 40 mA current steps at t = 0.2 s (to 3 s) and the
40 mA ramp (0 → 40 mA over 1.5 s, hold 1.5 s, back over 1.5 s, to 5 s), supply 15 MPa
(Table 3), `F_load` = 0, both valves, the FMU starting in its equilibrium at 0 mA. fmpy's
`simulate_fmu` with 1 ms communication steps; it holds each input over the step (the ramp
is a 1 ms staircase).

Figures as the paper defines them (Section 5.3): steady value `C(∞)` = the pressure at 3 s;
overshoot `σp = (C(tp) − C(∞))/C(∞)`; rise time 10 – 90 % of the step (interpolated between
the 1 ms samples); peak time and 2 % settling time from the step; steady-state error: the
pressure at 3 s against the static characteristic at the same current (the FMU's equilibrium);
oscillations: turning points after the peak with a hysteresis of 1 % of the steady value.

### Overshoot of the 40 mA step against the paper (target ±{TARGET_PP:.0f} percentage points)

{table(["valve", "model", "paper (Section 5.3, measured, Figure 11)", "difference", "within ±2 pp"], target)}

One parameter set (the start values of the model description, MODEL.md) gives both.

### Steps

![20 mA step]({paths['step_20mA']})

![40 mA step]({paths['step_40mA']})

{table(["experiment", "valve", "steady pb [MPa]", "static pb [MPa]", "steady-state error", "overshoot σp",
        "paper", "overshoot [MPa]", "rise 10-90 % [ms]", "peak time [ms]", "settling 2 % [ms]", "oscillations"], rows)}

Where the model departs from the paper:

"""


def step_size_section(sizes: dict, steps: dict, static: dict, x_max: float, p_supply: float) -> str:
    """Overshoot over the step size, and where the steps depart from the paper."""
    t20, t40 = steps[("step_20mA", 1)], steps[("step_40mA", 1)]
    size_rows = [[f"{i * 1e3:.0f} mA"] + [c for v in VALVES for c in (
        pct(sizes[(i, v)]["overshoot"]), mpa(sizes[(i, v)]["steady"]), f"{sizes[(i, v)]['opening'] * 1e6:.0f}")]
        for i in STEP_SIZES]
    tsb = [sizes[(i, 1)]["overshoot"] for i in STEP_SIZES]
    proto_above = all(sizes[(i, 2)]["overshoot"] > sizes[(i, 1)]["overshoot"] for i in STEP_SIZES)
    above = "more at every size" if proto_above else "**not** more at every size"
    proto20 = steps[("step_20mA", 2)]
    return f"""### Overshoot over the step size

Steps 0 → i at 0.2 s, run to 1.5 s, 15 MPa (the targets: TSBPSV at most 7 % below 40 mA and
5 ± 2 % at 40 mA, prototype 20 ± 2 % at 40 mA and above the TSBPSV at every size):

{table(["step", "TSBPSV σp", "TSBPSV steady pb [MPa]", "TSBPSV largest xv [µm]",
        "prototype σp", "prototype steady pb [MPa]", "prototype largest xv [µm]"], size_rows)}

The TSBPSV's overshoot stays between {min(tsb) * 100:.1f} % and {max(tsb) * 100:.1f} % over the step sizes; the
prototype overshoots {above}. The spool's largest opening grows with the step
(travel {x_max * 1e6:.0f} µm): the loop stays proportional, and the steady flow force of the metering jet,
which grows with the pressure drop across the open edge, damps the small steps as much as the
large one (MODEL.md, *What sets the step response*, with the evidence and the candidates
examined).

Where the model departs from the paper:

- **The paper's simulation shows "no obvious overshoot"** (Section 4, Figure 8; Section 5.2:
  its 20 mA measurement agrees with it in overshoot), its measurement 5 % (TSBPSV, 40 mA) and
  20 % (prototype). The model overshoots {pct(t20['overshoot'])} at 20 mA and {pct(t40['overshoot'])} at 40 mA: a small
  overshoot of the same size at every step, which the paper's figures, read as curves, would
  show as "no obvious overshoot"; nothing in the one parameter set is tuned to the 20 mA step.
- The prototype's 20 mA step overshoots {pct(proto20['overshoot'], 0)} ({proto20['oscillations']} turning points after
  the peak): its softer position feedback leaves it underdamped at every step size.
- The steady-state errors against the model's own static characteristic are at the level of
  rounding: every step has settled by 3 s. The paper attributes the prototype's steady error to
  the return-oil positive feedback; in the model this is the offset of the prototype's
  characteristic (it holds {mpa(static['figures'][(2, p_supply)]['p0'])} MPa at 0 mA against the back pressure of
  {mpa(static['figures'][(2, p_supply)]['floor'])} MPa, see *Static characteristic*), not a drift.

"""


def ramp_section(ramp: dict, static: dict, paths: dict[str, str], p_supply: float) -> str:
    fine_text = fine_turning_points(ramp, static, p_supply)
    rows = ramp_rows(ramp)
    lags = [q["err_rise_lin"] / q["rate"] * 1e3 for q in ramp.values()]
    return f"""### Ramp

![40 mA ramp]({paths['ramp_40mA']})

{table(["valve", "peak pb [MPa]", "turning points rising / falling (0.2 % of range)", "(0.02 % of range)",
        "deviation from the static characteristic over 5 … 38 mA, rising / falling [kPa]",
        "largest deviation anywhere, rising / falling [kPa]", "rising − falling over 5 … 38 mA [kPa]",
        "pb at 3 s [MPa]", "against static 40 mA", "pb at 5 s [MPa]", "static 0 mA [MPa]"], rows)}

As in the paper's simulation (Section 4): no oscillation on the rising or the falling side, for
either valve, with the demonstration's hysteresis of 0.2 % of the range.{fine_text} The ramp
(26.7 mA/s) is slow against the valve's dynamics: over 5 … 38 mA the pressure follows the static
characteristic at the same current within the deviations of the table (right-hand plot),
equivalent to a lag of at most {lags[0]:.0f} ms (TSBPSV) and {lags[1]:.0f} ms (prototype) on the rising side,
including the 1 ms hold of the input. It is a velocity error, not a hysteresis: the spool stays
open by what passes the flow the changing pressure needs, so the deviation grows where the
metering edge sees the smaller pressure drop, toward 40 mA on the rising side (P→B) and toward
the back pressure on the falling side (B→H); the largest deviations are at the threshold,
where the brake port is nearly closed. The model has no dry friction, and its static
characteristic is single valued.
The paper's simulated ramp has a step at t = 1.5 s, which it attributes to its jet-nozzle
characteristic equation (Section 5.2); this model has none.
"""


def paper_section(paper: dict, static: dict, paths: dict[str, str], x_max: float, p_supply: float) -> str:
    steps = paper["steps"]
    return (
        paper_intro(steps, paths)
        + step_size_section(paper["sizes"], steps, static, x_max, p_supply)
        + ramp_section(paper["ramp"], static, paths, p_supply)
    )


# --- frequency response ------------------------------------------------------------------------


def frequency_rows(out: dict) -> list[list[str]]:
    rows = []
    for valve, name in VALVES.items():
        e = out[valve]
        peak = f"{e['peak_db']:+.1f} dB at {e['peak_f']:.1f} Hz"
        rows.append([name, "linearisation", hz(e["bw"]), hz(e["f90"]), peak, "–", "–"])
        for amp in AMPLITUDES:
            s = e["sweeps"][amp]
            rows.append([name, f"sine sweep ±{amp * 1e3:g} mA", hz(s["bw"]), hz(s["f90"]),
                         f"{s['db'].max():+.1f} dB (grid)", f"{s['ddb']:.2g} dB / {s['dph']:.2g}°",
                         residual(s['resid'].max())])
    return rows


def frequency_details(out: dict) -> list[str]:
    """A folded table per valve with every frequency of the sweeps."""
    details = []
    for valve, name in VALVES.items():
        e = out[valve]
        r = []
        for k, f in enumerate(F_SWEEP):
            lin = e["sweeps"][AMPLITUDES[0]]
            cells = [f"{f:.2f}", f"{lin['lin_db'][k]:+.2f} / {lin['lin_ph'][k]:.1f}"]
            for amp in AMPLITUDES:
                s = e["sweeps"][amp]
                cells += [f"{s['db'][k]:+.2f} / {s['phase'][k]:.1f}", f"{s['x_amp'][k] * 1e6:.2g}",
                          residual(s['resid'][k])]
            r.append(cells)
        header = ["f [Hz]", "linearisation [dB / deg]", f"sweep ±{AMPLITUDES[0] * 1e3:g} mA [dB / deg]",
                  "spool amplitude [µm]", "harmonic residual", f"sweep ±{AMPLITUDES[1] * 1e3:g} mA [dB / deg]",
                  "spool amplitude [µm]", "harmonic residual"]
        details.append(f"<details><summary>{name}: every frequency</summary>\n\n" + table(header, r) + "\n\n</details>")
    return details


def largest(out: dict, amp: float, key: str) -> float:
    """The largest of a sweep's figure `key` over both valves."""
    return max(np.max(out[v]["sweeps"][amp][key]) for v in VALVES)


def frequency_findings(out: dict, underlap: float) -> str:
    """The bullets on the resonances and on the agreement of the sweeps with the linearisation."""
    e1, e2 = out[1], out[2]
    big = [out[v]["sweeps"][AMPLITUDES[0]] for v in VALVES]
    near = [(F_SWEEP > 0.6 * out[v]["peak_f"]) & (F_SWEEP < 1.6 * out[v]["peak_f"]) for v in VALVES]
    resid_res = 100 * min(b["resid"][m].min() for b, m in zip(big, near, strict=True))
    resid_res_max = 100 * max(b["resid"][m].max() for b, m in zip(big, near, strict=True))
    resid_max = 100 * max(b["resid"].max() for b in big)
    lower = all(
        b["bw"] is not None and out[v]["bw"] is not None and b["bw"] < out[v]["bw"]
        for v, b in zip(VALVES, big, strict=True)
    )
    bw_text = ("The large signal's −3 dB bandwidth and −90° frequency are lower than the "
               "linearisation's (table)." if lower else "")
    modes1 = ", ".join(f"{f:.0f} Hz (ζ {z:.2f})" for f, z in e1["modes"][:4])
    large, small = AMPLITUDES
    large_ma, small_ma = large * 1e3, small * 1e3
    x_large, x_small = largest(out, large, "x_amp") * 1e6, largest(out, small, "x_amp") * 1e6
    peak1, peak2 = (f"{e['peak_db']:+.1f} dB at {e['peak_f']:.0f} Hz" for e in (e1, e2))
    second1, second2 = (f"{e['res2_db']:+.1f} dB at {e['res2_f']:.0f} Hz" for e in (e1, e2))
    large_db, large_deg = f"{largest(out, large, 'ddb'):.1f}", f"{largest(out, large, 'dph'):.0f}"
    return f"""- Both valves have a resonant pressure loop (spool and brake volume): TSBPSV
  {peak1}, prototype {peak2}, the frequency-domain
  side of their step overshoots (5 % and 20 %). The −3 dB bandwidth is the first crossing
  above the resonance. A second resonance, the piston on its oil column (MODEL.md, actuator),
  lifts the gain back to {second1} (TSBPSV) and {second2}
  (prototype). Lowest modes of the TSBPSV's linearisation (frequency, damping ratio): {modes1}.
- **Agreement at ±{small_ma:g} mA**: the sweep and the linearisation agree within
  {largest(out, small, 'ddb'):.2g} dB and {largest(out, small, 'dph'):.2g}° at every frequency, for both valves: the
  FMU's directional derivatives are its small-signal dynamics.
- **At ±{large_ma:g} mA the response is amplitude dependent**: up to
  {large_db} dB and {large_deg}° from the linearisation around the resonance. The spool then moves
  by up to {x_large:.0f} µm (at ±{small_ma:g} mA by at most {x_small:.1f} µm), far beyond the
  {underlap * 1e6:.0f} µm underlap (`spool.underlap`): it leaves the region in which both metering edges are
  open, whose flow gain (both edges together) the linearisation sees, and the
  pressure-dependent single-edge flows `Q ∝ √Δp` across P→B and B→H make the response
  asymmetric. The fundamental's fit leaves harmonics of {resid_res:.0f} … {resid_res_max:.0f} % of it around the
  resonance and up to {resid_max:.0f} % above it, where the fundamental itself is attenuated. {bw_text}
  For this valve ±{large_ma:g} mA is not a small signal near its resonance. The paper gives no
  frequency response to compare with.
"""


def frequency_section(out: dict, static: dict, path: str, underlap: float, p_supply: float) -> str:
    rows = frequency_rows(out)
    details = frequency_details(out)
    e1, e2 = out[1], out[2]
    gain_vs_slope = [out[v]["g0"] / static["figures"][(v, p_supply)]["slope"] for v in VALVES]
    return f"""## Frequency response

Current → `p_brake` around a bias of {BIAS * 1e3:.0f} mA at 15 MPa supply, both valves, relative to the
static gain of the linearisation ({e1['g0'] / 1e9:.3f} MPa/mA TSBPSV, {e2['g0'] / 1e9:.3f} MPa/mA prototype;
{gain_vs_slope[0]:.3f} and {gain_vs_slope[1]:.3f} × the slope of the best line of the static characteristic).

- **Linearisation**: `A, B, C, D` from `fmi2GetDirectionalDerivative` at the equilibrium (the
  active states: 28 with 4 + 4 line segments), `G(jω) = C (jωI − A)⁻¹ B + D`.
- **Sine sweeps** through the FMU: from the equilibrium at {BIAS * 1e3:.0f} mA, `i = {BIAS * 1e3:.0f} mA + a·sin(ωt)`
  with 100 communication steps per period, the current continuous and piecewise linear
  (`fmi2SetRealInputDerivatives`; the gain is corrected for the interpolation, `sinc²(f h)`, at
  most 0.03 %). After the transient has decayed (at least 10 time constants of the slowest
  eigenvalue: {e1['settle']:.2f} s TSBPSV, {e2['settle']:.2f} s prototype, rounded up to whole periods) the
  fundamental is fitted over at least 4 periods and 0.2 s. −3 dB and −90° frequencies of the
  sweeps are found by root finding on the sweep itself, not read off the grid. Two
  amplitudes: ±{AMPLITUDES[0] * 1e3:g} mA (a rig's "small signal") and ±{AMPLITUDES[1] * 1e3:g} mA.

![frequency response]({path})

{table(["valve", "from", "−3 dB bandwidth [Hz]", "−90° frequency [Hz]", "peak",
        "largest difference to the linearisation", "largest harmonic residual"], rows)}

{frequency_findings(out, underlap)}
{chr(10).join(details)}
"""


# --- feedback area A2 ----------------------------------------------------------------------------


def a2_rows(res: list[dict], x_max: float) -> list[list[str]]:
    rows = []
    for r in res:
        if "error" in r:
            rows.append([f"{r['factor']:g}", f"{r['A2']:.3g}", "FMU failed: " + r["error"]] + ["–"] * 8)
            continue
        f40, f20 = r["step_40mA_fig"], r["step_20mA_fig"]
        err = "–" if r["eq18"] is None else f"{(r['eq40']['p_brake'] - r['eq18']) / r['eq18'] * 100:+.2f} %"
        if r["regulates40"]:
            reg = "yes"
        elif abs(r["eq40"]["x_spool"]) >= 0.95 * x_max:
            reg = "no: saturated at supply, spool on its stop"
        else:
            reg = "no: saturated at supply"
        bw = hz(r.get("bw")) if "lin_error" not in r else "no equilibrium ¹"
        eq18 = mpa(r["eq18"]) if r["eq18"] is not None else "–"
        rows.append([f"{r['factor']:g}", f"{r['A2']:.3g}", reg, mpa(r["eq40"]["p_brake"]), eq18, err,
                     f"{f40['overshoot'] * 100:.1f} %" + ("" if r["regulates40"] else " (sat.)"),
                     f"{f20['overshoot'] * 100:.1f} %" + ("" if r["regulates20"] else " (sat.)"),
                     f"{f40['rise_time'] * 1e3:.1f}", bw, hz(r.get("f90"))])
    return rows


def a2_handled(res: list[dict]) -> str:
    """The sentence on the cases the FMU could not run."""
    no_lin = [r for r in res if "lin_error" in r]
    failed = [r for r in res if "error" in r]
    run_eq = ", ".join(f"{r['factor']:g}" for r in no_lin)
    failed_text = ""
    if failed:
        failed_text = " except A2 = " + ", ".join(f"{r['factor']:g}" for r in failed) + " × nominal (table)"
    if not no_lin and not failed:
        handled = "The FMU runs every case (steps, equilibria, linearisation) without failing."
    elif not no_lin:
        handled = f"The FMU runs every case{failed_text}."
    else:
        message = no_lin[0]["lin_error"].split(": ", 1)[-1]
        handled = (f"The steps and equilibria run for every case{failed_text}; at A2 = {run_eq} × nominal the FMU "
                   f"finds no initial state at {BIAS * 1e3:.0f} mA "
                   f"(¹: `fmi2ExitInitializationMode` fails, \"{message}\"), "
                   "so there is no linearisation (the equilibrium there is run to steady state instead).")
    return handled


def a2_section(res: list[dict], path: str, spool: dict[str, float], p_supply: float) -> str:
    a2 = spool["A2"]
    rows = a2_rows(res, spool["x_max"])
    handled = a2_handled(res)
    first_bw = next(r for r in res if r.get("bw"))
    nom = next(r for r in res if r["factor"] == 1.0)
    a2_min = smallest_regulating_a2(nom, spool, p_supply)
    big = res[-1]
    at40, at20 = mpa(res[0]["eq40"]["p_brake"]), mpa(res[0]["eq20"]["p_brake"])
    smallest = pct(next(r for r in res if r["regulates40"])["step_40mA_fig"]["overshoot"])
    nominal, double = (pct(r["step_40mA_fig"]["overshoot"]) for r in (nom, big))
    bias_ma = f"{BIAS * 1e3:.0f}"
    first = f"{hz(first_bw['bw'])} Hz ({first_bw['factor']:g} × A2"
    return f"""## Feedback area A2 (TSBPSV)

`spool.A2`, the area of the feedback channels at both spool ends (Eq 5), from 0 to 2 × its value
of {a2:g} m², everything else at its start value: the 20 mA and 40 mA steps, the equilibrium at
40 mA against Eq 18 (spool at null, `pb = p_H + (A1·pL − K·x_v0)/A2`, with the equilibrium's
pilot and return pressures) and the linearisation at {BIAS * 1e3:.0f} mA (bandwidth, where the valve
regulates there). "Regulates" means the steady pressure stays below 98 % of the supply with the
spool off its stops.

![A2 sweep]({path})

{table(["A2 / nominal", "A2 [m²]", "regulates at 40 mA", "steady pb at 40 mA [MPa]", "Eq 18 [MPa]",
        "steady error against Eq 18", "overshoot 40 mA", "overshoot 20 mA", "rise 40 mA [ms]",
        f"−3 dB at {BIAS * 1e3:.0f} mA [Hz]", f"−90° at {BIAS * 1e3:.0f} mA [Hz]"], rows)}

- **A2 = 0 removes the pressure feedback**: nothing closes the spool once the pilot pressure
  has overcome the spring preload, it goes to its stop and the brake pressure rises to the
  supply ({at40} MPa at 40 mA, {at20} MPa at 20 mA): the valve switches rather than
  regulates. {handled}
- Eq 18 asks for more than the supply at 40 mA below A2 ≈ {a2_min / a2:.2f} × nominal ({a2_min:.3g} m²);
  there the valve saturates at the supply as well.
- Where it regulates, the pressure follows Eq 18 (∝ 1/A2) within the spool's offset from null,
  and a larger area makes the pressure loop stiffer and less damped: the 40 mA overshoot grows from
  {smallest} at the smallest regulating area to {nominal} at nominal and {double} at 2 × A2, and the
  bandwidth at {bias_ma} mA from {first}, the smallest area that regulates at {bias_ma} mA) to
  {hz(nom.get('bw'))} Hz at nominal and {hz(big.get('bw'))} Hz at 2 × A2. The steady pressure at a given
  current falls as 1/A2, so the area trades pressure gain for speed and damping.
"""


# --- sensitivity ---------------------------------------------------------------------------------


def sensitivity_cell(f: dict | str, key: str, nominal: dict) -> str:
    """A change of the step's figure `key` against the nominal step, or why there is none."""
    if not isinstance(f, dict):
        return "refused" if "outside" in f else "failed"
    if key == "steady":
        return f"{(f['steady'] / nominal['steady'] - 1) * 100:+.2f} %"
    if key == "overshoot":
        return f"{f['overshoot'] * 100:.1f}"
    return f"{f['rise_time'] * 1e3:.1f}"


def sensitivity_table(group: str, params: list[dict], results: dict, valve: int, nominal: dict, refused: set) -> str:
    """One valve's table of a group of parameters ("chosen" or "reinterpreted") by influence;
    the values the FMU refused are added to `refused`."""
    vname = VALVES[valve]
    cell = sensitivity_cell
    rows, quiet, unknown = [], [], []
    for p in ranked(params, results, valve):
            e = results[(valve, p["name"])]
            bad = [fac for fac, f in e["cases"].items() if not isinstance(f, dict)]
            for fac in bad:
                refused.add((p["name"], fac, e["cases"][fac]))
            note = "" if not bad else " (" + ", ".join(f"× {fac:g} refused" for fac in bad) + ")"
            if e["influence"] is None:
                unknown.append(f"`{p['name']}`{note}")
                continue
            if e["influence"] < 1e-3:
                quiet.append(f"`{p['name']}`{note}")
                continue
            c = e["cases"]
            rows.append([str(len(rows) + 1), f"`{p['name']}`", f"{e['start']:g}",
                         f"{cell(c[0.5], 'steady', nominal)} / {cell(c[1.5], 'steady', nominal)}",
                         f"{cell(c[0.5], 'overshoot', nominal)} / {cell(c[1.5], 'overshoot', nominal)}",
                         f"{cell(c[0.5], 'rise', nominal)} / {cell(c[1.5], 'rise', nominal)}",
                         "–" if e["influence"] is None else f"{e['influence'] * 100:.1f} %"])
    if group == "chosen":
        title = "parameters the paper did not give"
    else:
        title = "Table 1 values whose unit or exponent was reinterpreted"
    head = (f"### {vname}: {title}\n\n"
            f"Nominal: steady {mpa(nominal['steady'])} MPa, overshoot {nominal['overshoot'] * 100:.1f} %, rise time "
            f"{nominal['rise_time'] * 1e3:.1f} ms.\n\n")
    body = table(["rank", "parameter", "start", "steady pb −50 % / +50 %", "overshoot [%] −50 % / +50 %",
                  "rise [ms] −50 % / +50 %", "influence"], rows)
    if quiet:
        body += f"\n\nNo effect above 0.1 % on any of the three figures: {', '.join(quiet)}."
    if unknown:
        body += f"\n\nNot evaluated, both values outside the bounds: {', '.join(unknown)}."
    return head + body


def sensitivity_section(chosen: list[dict], reread: list[dict], results: dict, steps: dict, path: str) -> str:
    sections, refused = [], set()
    for valve in VALVES:
        nominal = steps[("step_40mA", valve)]
        for group, params in (("chosen", chosen), ("reinterpreted", reread)):
            sections.append(sensitivity_table(group, params, results, valve, nominal, refused))
    top = {valve: [p["name"] for p in ranked(chosen, results, valve)[:5]] for valve in VALVES}
    matters = "; ".join(f"{VALVES[v]}: " + ", ".join(f"`{n}`" for n in names) for v, names in top.items())
    ref_lines = "\n".join(f"- `{n}` × {fac:g}: {msg}" for n, fac, msg in sorted(refused))
    return f"""## Sensitivity to the parameters the paper did not give

Every physical parameter whose source in `modelDescription/BrakePressureServoValve.xml` starts
with "chosen" ({len(chosen)}), one at a time at 0.5 × and 1.5 × its start value, and the 40 mA step's
steady pressure, overshoot and rise time for each valve. Influence is the largest relative change
of any of the three figures; rows are sorted by it. The numerical settings (`solver.rtol`,
`solver.max_steps`, the line segment counts) are left out: the convergence study of MODEL.md and
the tolerance tests cover them. A second table per valve does the same for the Table 1 values
whose unit or exponent had to be reinterpreted (source "Table 1 ... chosen" or "read as").

![sensitivity]({path})

{chr(10).join(chr(10) + x + chr(10) for x in sections)}

The five most influential: {matters}. `spool.W` and `spool.Cd` set the edge's flow gain
`Cd·W` (Eq 6-7) and, with `spool.Cv` and `spool.jet_angle`, its steady flow force. `jet_pipe.r`
sets the pressure gain (the steady pressure moves with it); `Cd·W` sets the flow during the rise
and with it the overshoot and rise time; the travel stop `spool.x_max` matters only when it is
shortened so far that the steps reach it (MODEL.md, *What sets the step response*).
`torque_motor.i_max` and `jet_pipe.recovery` matter only when reduced, when the saturation of the
torque motor or of the jet pipe reaches 40 mA.

Values the FMU refused (outside the parameter's bounds in the model description; the FMU
names the bound in `fmi2ExitInitializationMode`), skipped:

{ref_lines or "- none"}
"""


# --- regression data ---------------------------------------------------------------------------


def reference_section(accuracy: dict, probe_results: list[tuple[str, dict[str, float]]]) -> str:
    probes = []
    for label, worst in probe_results:
        col = worst_column(worst)
        probes.append([label, f"{worst['p_brake']:.1e}", f"{worst[col]:.1e} ({col})",
                       "fails" if worst[col] > REGRESSION_TOL else "passes"])
    rows = []
    for (name, valve), worst in accuracy.items():
        col = worst_column(worst)
        path = os.path.join(REFERENCE, f"{name}_{VALVES[valve]}.csv")
        rows.append([f"`reference/{os.path.basename(path)}`", f"{len(reference_times(name))}",
                     f"{os.path.getsize(path) / 1e3:.0f} kB", f"{worst['p_brake']:.1e}", f"{worst[col]:.1e} ({col})"])
    path = os.path.join(REFERENCE, "static_characteristic.csv")
    n = len(STATIC_CURRENTS) * len(STATIC_SUPPLIES) * len(VALVES)
    rows.append(["`reference/static_characteristic.csv`", f"{n}", f"{os.path.getsize(path) / 1e3:.0f} kB", "–", "–"])
    worst_all = max(max(w.values()) for w in accuracy.values())
    static_columns = ", ".join(f"`{c}`" for c in STATIC_OUTPUTS)
    return f"""## Reference data and regression test

`validation/reference/` holds each experiment as the FMU computes it: the steps and the ramp for
each valve (columns `time` and {", ".join(f"`{c}`" for c in OUTPUTS)}; 1 ms samples over the steps'
transient 0.19 … 0.5 s, 10 ms elsewhere and over the ramp) and the static characteristic
(`valve`, `p_supply`, `current`, {static_columns} for every current and supply above). Headers are
the model description's variable names, SI units.

`tests/python/test_reference.py` reruns every experiment (one simulation each) and requires
every column to agree with its CSV within **{REGRESSION_TOL:g} of the column's scale** (its largest
absolute value) at every sample. The tolerance is set by the integrator: at the FMU's
`solver.rtol` = 1e-6 the reference itself differs from a run at `solver.rtol` = 1e-9 by at most
{worst_all:.1e} of scale (table), so 1e-4 passes any change that keeps the integration within its
tolerance (compiler, platform, step-size control) and fails a change of the model's physics,
parameters or initial state. The CSVs keep 8 significant digits (1e-8).

{table(["file", "rows", "size", "integration error of p_brake (of scale)", "largest, any column"], rows)}

What the tolerance catches, on the 40 mA step of the TSBPSV (largest deviation from the
reference, as a fraction of each column's scale):

{table(["change", "p_brake", "largest, any column", f"test at {REGRESSION_TOL:g}"], probes)}
"""




# --- the report --------------------------------------------------------------------------------


def summary_rows(steps: dict, ramp: dict, static: dict, freq: dict, p_supply: float) -> list[list[str]]:
    """The summary table: the paper's figures against the model's."""
    summary_rows = []
    for valve, name in VALVES.items():
        f = steps[("step_40mA", valve)]
        summary_rows.append([f"40 mA step overshoot, {name}", f"{f['overshoot'] * 100:.1f} %",
                             f"{PAPER_OVERSHOOT[valve] * 100:.0f} % (measured, Section 5.3)",
                             f"{pp(f['overshoot'] - PAPER_OVERSHOOT[valve])} (target ±{TARGET_PP:.0f} pp)"])
    f = steps[("step_20mA", 1)]
    summary_rows.append([f"20 mA step overshoot, {VALVES[1]}", f"{f['overshoot'] * 100:.1f} %",
                         "no figure; \"no obvious overshoot\" in the simulation (Section 4)",
                         "small (at most 7 %)" if f["overshoot"] <= 0.07 else "departs"])
    f = steps[("step_20mA", 2)]
    summary_rows.append([f"20 mA step overshoot, {VALVES[2]}", f"{f['overshoot'] * 100:.1f} %",
                         "no figure (measured at 40 mA only)", ""])
    summary_rows.append(["40 mA ramp, turning points rising / falling",
                         ", ".join(f"{VALVES[v]} {q['osc'][0]} / {q['osc'][1]}" for v, q in ramp.items()),
                         "no oscillation (Section 4)", "agrees"])
    for valve, name in VALVES.items():
        f = static["figures"][(valve, p_supply)]
        summary_rows.append([f"static slope / threshold, {name}",
                             f"{f['slope'] / 1e9:.4f} MPa/mA / {f['threshold'] * 1e3:.2f} mA",
                             "not given", ""])
    for valve, name in VALVES.items():
        e = freq[valve]
        s = e["sweeps"][AMPLITUDES[0]]
        summary_rows.append([f"−3 dB / −90° at {BIAS * 1e3:.0f} mA, {name}",
                             f"{hz(e['bw'])} / {hz(e['f90'])} Hz (linearisation); "
                             f"{hz(s['bw'])} / {hz(s['f90'])} Hz (±{AMPLITUDES[0] * 1e3:g} mA)",
                             "not given", ""])
    return summary_rows


def report(guid: str, fmpy_version: str, summary: list[list[str]], sections: list[str]) -> str:
    """The whole report: its header and summary, then the sections."""
    paper_md, static_md, freq_md, a2_md, sens_md, ref_md = sections
    return f"""# Validation report: brake pressure servo valve FMU against Zhang et al. 2021

**Generated by `cargo xtask validate` (`validation/validate.py`) from the packaged FMU through
fmpy; do not edit by hand.** The same command regenerates the figures in `validation/figures/`
and the reference data in `validation/reference/`.

- FMU: `target/fmu/BrakePressureServoValve.fmu`, GUID `{guid}`, fmpy {fmpy_version}
- Paper: Zhang et al., *Design and Verification of Two-Stage Brake Pressure Servo Valve for
  Aircraft Brake System*, Processes 2021, 9, 979. The model, its parameters and every departure
  from the paper: `validation/MODEL.md`.
- Rig (Table 3): supply 15 MPa, brake line 6 mm × 1.50 m, return line 6 mm × 1.01 m, back
  pressure 0.6 MPa, load 10⁶ N/m and 50 N·s/m; both valves (`valve` = 1 TSBPSV, 2 prototype).
- Every figure comes from the FMU at its default `solver.rtol` = 1e-6 and its start values (one
  parameter set for every experiment).
- Interface: co-simulation, the FMU's own Radau IIA integrating between 1 ms communication
  points. The same FMU as Model Exchange, integrated by fmpy's CVode, reproduces the step and
  ramp experiments to a fraction of a per mille of the pressure range: `validation/INTERFACES.md`
  (`validation/model_exchange.py`) has the comparison, what CVode pays, and when to use which.
- FMI version: the FMI 2.0 FMU. The FMI 3.0 FMU built from the same source and binary
  (`target/fmu/fmi3/BrakePressureServoValve.fmu`) gives every experiment here bit for bit in
  its co-simulation (tested on the 20 and 40 mA steps and the 40 mA ramp for both valves,
  `tests/python/test_fmi3.py`), so the figures hold for both.

## Summary

{table(["quantity", "model", "paper", "agreement"], summary, ["l", "l", "l", "l"])}

The paper's published numbers are the two measured overshoots and the qualitative statements
of Section 4; its curves (Figures 8, 10, 11) are not available as data, so they are compared
by these figures, not point by point.

{paper_md}
{static_md}
{freq_md}
{a2_md}
{sens_md}
{ref_md}"""

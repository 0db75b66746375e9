"""The campaign's summary (per valve and runway) and its plots, written beside RESULTS.parquet."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402


def beside(out: str, suffix: str) -> str:
    """RESULTS.parquet -> RESULTS<suffix>."""
    stem = out[: -len(".parquet")] if out.endswith(".parquet") else out
    return stem + suffix


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    """Per valve and runway: runs, failures, stop distance mean, min, max, efficiency mean
    and min, over the runs that finished."""
    ok = rows[rows["status"] == "ok"]
    groups = ["valve", "runway"]  # in the order they first appear
    table = ok.groupby(groups, sort=False).agg(
        stop_mean=("stop_distance", "mean"), stop_min=("stop_distance", "min"), stop_max=("stop_distance", "max"),
        efficiency_mean=("antiskid_efficiency", "mean"), efficiency_min=("antiskid_efficiency", "min"))
    counts = rows.groupby(groups, sort=False).agg(runs=("status", "size"),
                                                  failed=("status", lambda s: int((s != "ok").sum())))
    return counts.join(table).reset_index()


def by_speed(rows: pd.DataFrame) -> pd.DataFrame:
    """Per valve, runway and speed, over the runs that finished: stop distance mean and
    standard deviation, efficiency mean and min, the largest brake pressure, the mean
    locked fraction."""
    ok = rows[rows["status"] == "ok"]
    table = ok.groupby(["valve", "runway", "speed"], sort=False).agg(
        runs=("key", "size"), stop_mean=("stop_distance", "mean"), stop_std=("stop_distance", "std"),
        efficiency_mean=("antiskid_efficiency", "mean"), efficiency_min=("antiskid_efficiency", "min"),
        p_brake_max=("p_brake_max", "max"), locked=("locked_fraction", "mean")).reset_index()
    first = {c: {v: k for k, v in enumerate(dict.fromkeys(rows[c]))} for c in ("valve", "runway")}
    return table.sort_values(["valve", "runway", "speed"], key=lambda c: c.map(first[c.name]) if c.name in first else c)


def time_split(rows: pd.DataFrame) -> dict:
    """Shares of the runs' wall time spent in the valve FMU, the wheel FMU, the brake FMU (a
    port campaign's) and the master."""
    total = rows[[c for c in ("time_valve", "time_wheel", "time_brake", "time_master") if c in rows]].sum()
    return {k.removeprefix("time_"): float(v / total.sum()) for k, v in total.items()}


def provenance(rows: pd.DataFrame, counts: dict) -> str:
    """Where the rows come from: an earlier command, this one, reruns of failed runs; and
    what is left to do."""
    failed = int((rows["status"] != "ok").sum())
    if counts.get("rerun"):
        text = (f"{counts['skipped']} from an earlier command, {counts['rerun']} failed runs rerun now: "
                f"{counts['ok']} ok, {counts['failed']} still failing")
    else:
        text = f"{counts['skipped']} from an earlier command, {counts['submitted']} now"
    if counts.get("missing"):
        text += f"; {counts['missing']} runs of the spec not run yet, a run without --rerun-failed runs them"
    elif failed and not counts.get("rerun"):
        text += f"; {failed} failed, --rerun-failed runs them again"
    return text


def markdown(rows: pd.DataFrame, wall: float, counts: dict) -> str:
    lines = ["| valve | runway | runs | failed | stop distance mean [m] | min [m] | max [m] "
             "| efficiency mean | efficiency min |", "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in summary(rows).itertuples():
        lines.append(f"| {r.valve} | {r.runway} | {r.runs} | {r.failed} | {r.stop_mean:.1f} | {r.stop_min:.1f} "
                     f"| {r.stop_max:.1f} | {r.efficiency_mean:.3f} | {r.efficiency_min:.3f} |")
    lines += ["", "| valve | runway | speed [m/s] | runs ok | stop distance mean [m] | std [m] | efficiency mean "
              "| efficiency min | p_brake max [MPa] | locked fraction mean |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in by_speed(rows).itertuples():
        lines.append(f"| {r.valve} | {r.runway} | {r.speed:g} | {r.runs} | {r.stop_mean:.1f} | {r.stop_std:.1f} "
                     f"| {r.efficiency_mean:.3f} | {r.efficiency_min:.3f} | {r.p_brake_max / 1e6:.2f} "
                     f"| {r.locked:.3f} |")
    split = time_split(rows)
    ran = counts["submitted"]
    rate = ran / wall if wall > 0 else 0.0
    lines += ["", f"{len(rows)} runs ({provenance(rows, counts)}) in {wall:.1f} s of "
              f"wall time: {rate:.3f} runs/s. Time inside a run: valve FMU {100 * split['valve']:.0f} %, "
              f"wheel FMU {100 * split['wheel']:.0f} %, "
              + (f"brake FMU {100 * split['brake']:.0f} %, " if "brake" in split else "")
              + f"master {100 * split['master']:.0f} %."]
    failed = rows[rows["status"] != "ok"]
    for r in failed.head(10).itertuples():
        lines.append(f"- {r.key}: {r.status}")
    return "\n".join(lines) + "\n"


def plot(rows: pd.DataFrame, column: str, label: str, path: str) -> None:
    """Box plots of `column` per runway (panels) and valve and speed (boxes)."""
    ok = rows[rows["status"] == "ok"]
    runways = list(dict.fromkeys(rows["runway"]))
    fig, axes = plt.subplots(1, len(runways), figsize=(4.2 * len(runways), 3.6), squeeze=False)
    for ax, runway in zip(axes[0], runways, strict=True):
        part = ok[ok["runway"] == runway]
        groups = [(f"{v}\n{s:g} m/s", g[column].to_numpy()) for (v, s), g in part.groupby(["valve", "speed"])]
        if groups:
            ax.boxplot([g for _, g in groups], tick_labels=[n for n, _ in groups])
        ax.set_title(f"{runway} runway")
        ax.set_ylabel(label)
        ax.tick_params(axis="x", labelsize=7)
        ax.grid(True, axis="y")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def write(rows: pd.DataFrame, out: str, wall: float, counts: dict) -> str:
    """Writes RESULTS.summary.md and the two plots; returns the summary."""
    text = markdown(rows, wall, counts)
    with open(beside(out, ".summary.md"), "w") as f:
        f.write(text)
    plot(rows, "stop_distance", "stop distance [m]", beside(out, ".stop_distance.png"))
    plot(rows, "antiskid_efficiency", "anti-skid efficiency", beside(out, ".efficiency.png"))
    return text + "\n" + "\n".join(os.path.abspath(beside(out, s)) for s in
                                   (".summary.md", ".stop_distance.png", ".efficiency.png"))

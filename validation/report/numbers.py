"""How the validation report writes its numbers and tables (Markdown)."""

from typing import Any


def table(header: list[str], rows: list[list[Any]], align: list[str] | None = None) -> str:
    """A Markdown table; the first column left-aligned and the others right-aligned unless `align` says."""
    align = align or ["l"] + ["r"] * (len(header) - 1)
    sep = ["---:" if a == "r" else "---" for a in align]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(sep) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def pct(x: float | None, digits: int = 1) -> str:
    return "–" if x is None else f"{100 * x:.{digits}f} %"


# A sine fit's harmonic residual below this is the integration error at the small-signal
# amplitude (a fundamental of some kPa against rtol 1e-6 of pressures of MPa): its digits
# change with the machine's floating-point paths (0.0061 % here, 0.006 % there), so the report
# gives only the bound and stays the same wherever it is generated.
RESIDUAL_FLOOR = 5e-4


def residual(x: float) -> str:
    """A harmonic residual (fraction of the fundamental) in %, or below RESIDUAL_FLOOR as a bound."""
    return f"< {100 * RESIDUAL_FLOOR:g} %" if x < RESIDUAL_FLOOR else f"{100 * x:.2g} %"


def pp(x: float) -> str:
    """A difference of two fractions in percentage points, signed, no "-0.0"."""
    v = round(100 * x, 1)
    return f"{v + 0.0:+.1f} pp" if v != 0 else "0.0 pp"


def mpa(x: float | None, digits: int = 3) -> str:
    return "–" if x is None else f"{x / 1e6:.{digits}f}"


def hz(x: float | None, digits: int = 1) -> str:
    return "–" if x is None else f"{x:.{digits}f}"

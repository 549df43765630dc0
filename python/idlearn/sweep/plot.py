"""A study's summary as a figure: the mean RMS tool error against one parameter, one line per
case and controller, one panel per value of a second parameter (matplotlib, Agg backend)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
from matplotlib.ticker import NullFormatter

from .table import read_rows


def plot_summary(
    out: str | os.PathLike[str],
    x: str,
    panel: str | None = None,
    path: str | os.PathLike[str] | None = None,
) -> Path:
    """Draws ``out/summary.csv``: mean RMS tool error (mm, log scale) against parameter ``x``,
    one panel per value of ``panel`` (if given); writes ``path`` (default
    ``out/summary.png``) and returns it."""
    rows = read_rows(Path(out) / "summary.csv")
    if not rows:
        raise ValueError(f"{out}/summary.csv has no rows")
    for name in (x, panel):
        if name is not None and name not in rows[0]:
            raise ValueError(f"`{name}` is not a column of {out}/summary.csv")
    panels = sorted({r[panel] for r in rows}, key=float) if panel else [None]
    figure, axes = plt.subplots(
        1, len(panels), figsize=(4.2 * len(panels), 3.6), sharey=True, squeeze=False
    )
    for ax, value in zip(axes[0], panels, strict=True):
        lines: dict[str, list[tuple[float, float]]] = {}
        for r in rows:
            if panel is None or r[panel] == value:
                mean = float(r["rms_tool_error_m_mean"])
                if math.isfinite(mean):
                    label = f"{r['case']} {r['controller']}"
                    lines.setdefault(label, []).append((float(r[x]), mean * 1e3))
        for label, points in lines.items():
            points.sort()
            ax.plot([p[0] for p in points], [p[1] for p in points], marker="o", label=label)
        ax.set_xscale("log")
        ax.set_yscale("log")
        values = sorted({p[0] for points in lines.values() for p in points})
        ax.set_xticks(values, [f"{v:g}" for v in values])
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel(x)
        ax.set_title(f"{panel} = {value}" if panel else "")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("mean RMS tool error (mm)")
    axes[0][-1].legend(fontsize="small")
    figure.tight_layout()
    target = Path(path) if path is not None else Path(out) / "summary.png"
    figure.savefig(target, dpi=110)
    plt.close(figure)
    return target

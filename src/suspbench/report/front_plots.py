"""``suspbench plot DIR --kind front``: two-objective fronts, one panel per (road, x metric, y metric).

The damper's front (structure ``passive``: k_r || c_r with c_r tuned) is the reference curve (dashed
black, drawn on top); every other structure is a curve with markers at its epsilon points; a
positive-real family (``family`` positive_real*) is the bound of its degree: the lower edge of a shaded
region (no passive strut of that degree lies below it). NSGA-II's non-dominated sets, where the folder
has them, are small dots in each structure's colour. Axes: the RMS in SI with units; the x axis is the
limited metric.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from suspbench.errors import ResultsError
from suspbench.physics.metrics import LABELS
from suspbench.report import results
from suspbench.report.figures import pyplot as _pyplot
from suspbench.report.figures import save as _save

__all__ = ["plot_front"]

MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "h")


def _label(metric: str, unit: str) -> str:
    name = LABELS.get(metric, metric.replace("_", " "))
    return f"RMS {name} ({unit.replace('^2', '²')})"


def plot_front(results_dir: str | Path, out: Path, dpi: int = 150) -> Path:
    """Write the front figure of ``results_dir`` to ``out``; returns ``out``."""
    from suspbench.report.compare import front_points, nsga_points

    res = results.load_results(results_dir)
    pts = front_points(res)
    if pts.empty:
        raise ResultsError(str(results_dir), "no front points", "the results of a config with optimise.front")
    ns = nsga_points(res)
    panels = list(pts.groupby(["road", "x_metric", "y_metric"], sort=True).groups)
    plt = _pyplot()
    n = len(panels)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.0 * cols, 4.0 * rows), squeeze=False)
    structures = sorted(s for s in pts["structure"].unique() if s != "passive")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    style = {s: (colours[i % len(colours)], MARKERS[i % len(MARKERS)]) for i, s in enumerate(structures)}
    for ax, (road, xm, ym) in zip(axes.flat, panels, strict=False):
        sub = pts[(pts["road"] == road) & (pts["x_metric"] == xm) & (pts["y_metric"] == ym) & pts["feasible"]]
        nsub = ns[(ns["road"] == road) & (ns["x_metric"] == xm) & (ns["y_metric"] == ym)]
        for s in nsub["structure"].unique():
            g = nsub[nsub["structure"] == s]
            colour = "0.45" if s == "passive" else style.get(s, ("0.6",))[0]
            ax.plot(g["x"], g["y"], ".", color=colour, alpha=0.35, markersize=2.5, zorder=1)
        if len(nsub):
            ax.plot([], [], ".", color="0.5", label="NSGA-II sets (each structure's colour)")
        for s in structures:
            g = sub[sub["structure"] == s].sort_values("x")
            if g.empty:
                continue
            colour, marker = style[s]
            pr = str(g["family"].iloc[0] or "").startswith("positive_real")
            if pr:
                top = ax.get_ylim()[1] if ax.has_data() else float(g["y"].max())
                ax.fill_between(
                    g["x"],
                    g["y"],
                    np.full(len(g), max(top, float(sub["y"].max()))),
                    color=colour,
                    alpha=0.12,
                    linewidth=0,
                    zorder=2,
                )
            ax.plot(
                g["x"],
                g["y"],
                "-",
                marker=marker,
                color=colour,
                markersize=4.5,
                linewidth=1.3,
                label=f"{s} (bound)" if pr else s,
                zorder=4,
            )
        ref = sub[sub["structure"] == "passive"].sort_values("x")
        if len(ref):
            ax.plot(
                ref["x"],
                ref["y"],
                color="k",
                linestyle=(0, (5, 3)),
                linewidth=1.6,
                marker="o",
                markersize=3.5,
                markerfacecolor="white",
                label="passive, c_r tuned",
                zorder=10,
            )
        unit_x, unit_y = sub["x_unit"].iloc[0], sub["y_unit"].iloc[0]
        ax.set_xlabel(_label(xm, unit_x))
        ax.set_ylabel(_label(ym, unit_y))
        ax.set_title(f"{ym} against {xm}, {road}", fontsize=10)
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.legend(fontsize=7.5, frameon=True, framealpha=0.85, loc="upper right")
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.tight_layout()
    return _save(fig, out, dpi)

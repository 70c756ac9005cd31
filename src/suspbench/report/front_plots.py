"""``suspbench plot DIR --kind front``: two-objective fronts, one panel per (road, x metric, y metric).

The damper's front (structure ``passive``: k_r || c_r with c_r tuned) is the reference curve (dashed
black, drawn on top); every other structure is a curve through its non-dominated epsilon points (a
point that another of its points dominates, an optimiser's shortfall at that limit, is a hollow
marker off the curve, as the report's envelopes leave it out); a
positive-real family (``family`` positive_real*) is the bound of its degree, and the highest degree of
the panel the lower edge of a shaded region (no passive strut of that degree lies below it). NSGA-II's
non-dominated sets, where the folder has them, are small dots in each structure's colour (not for a
family, whose points the second evaluator checks one by one: :mod:`suspbench.report.front_check`).
Axes: the RMS in SI with units; the x axis is the limited metric. Each panel shows the window a
damper user trades in (up to 1.15 times the damper's largest y); a family's points beyond it (e.g. a
locked strut: no working space at an unbounded acceleration) are in the tables.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from suspbench.errors import ResultsError
from suspbench.optimise.front import split_front
from suspbench.physics.metrics import LABELS
from suspbench.report import results
from suspbench.report.figures import DPI, PASSIVE_STYLE
from suspbench.report.figures import pyplot as _pyplot
from suspbench.report.figures import save as _save
from suspbench.report.front_check import family_degree, is_family, verified_points

__all__ = ["plot_front"]

#: The colour of the positive-real bounds (no network uses it).
FAMILY_COLOUR = "#c00000"
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "h")


#: The legend entry of the hollow markers.
DOMINATED_LABEL = "epsilon point above its own front (not joined)"


def _split(g) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """A structure's finite points as (its front: the non-dominated points sorted by x, the rest)."""
    front, rest = split_front(g["x"], g["y"])
    return (front[:, 0], front[:, 1]), (rest[:, 0], rest[:, 1])


def _hollow(ax, x, y, marker: str, colour, size: float | None, **style) -> None:
    """Unjoined hollow markers: the points that another point of the same front dominates."""
    size_kw = {} if size is None else {"markersize": size}
    ax.plot(x, y, linestyle="none", marker=marker, color=colour, markerfacecolor="none", **size_kw, **style)


def _label(metric: str, unit: str) -> str:
    name = LABELS.get(metric, metric.replace("_", " "))
    return f"RMS {name} ({unit.replace('^2', '²')})"


def plot_front(results_dir: str | Path, out: Path, dpi: int = DPI) -> Path:
    """Write the front figure of ``results_dir`` to ``out``; returns ``out``."""
    res = results.load_results(results_dir)
    pts, ns, _ = verified_points(res)
    if pts.empty:
        raise ResultsError(str(results_dir), "no front points", "the results of a config with optimise.front")
    ns = ns[~ns["family"].map(is_family)]  # a family's NSGA-II set is not checked by the second evaluator
    panels = list(pts.groupby(["road", "x_metric", "y_metric"], sort=True).groups)
    plt = _pyplot()
    n = len(panels)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.0 * cols, 4.0 * rows), squeeze=False)
    structures = sorted(s for s in pts["structure"].unique() if s != "passive")

    networks = [s for s in structures if not is_family(pts.loc[pts["structure"] == s, "family"].iloc[0])]
    # the networks' colours: the default cycle, or tab20 for more networks; never the bounds' red
    colours = [c for c in plt.rcParams["axes.prop_cycle"].by_key()["color"] if str(c).lower() != "#d62728"]
    if len(networks) > len(colours):
        cmap = plt.get_cmap("tab20")
        colours = [cmap(i) for i in range(20) if i not in (6, 7)]
    style = {s: (colours[i % len(colours)], MARKERS[i % len(MARKERS)]) for i, s in enumerate(networks)}
    for i, s in enumerate(structures):
        style.setdefault(s, (FAMILY_COLOUR, MARKERS[(len(networks) + i) % len(MARKERS)]))
    for ax, (road, xm, ym) in zip(axes.flat, panels, strict=False):
        sub = pts[(pts["road"] == road) & (pts["x_metric"] == xm) & (pts["y_metric"] == ym) & pts["feasible"]]
        nsub = ns[(ns["road"] == road) & (ns["x_metric"] == xm) & (ns["y_metric"] == ym)]
        for s in nsub["structure"].unique():
            g = nsub[nsub["structure"] == s]
            colour = "0.45" if s == "passive" else style.get(s, ("0.6",))[0]
            ax.plot(g["x"], g["y"], ".", color=colour, alpha=0.35, markersize=2.5, zorder=1)
        if len(nsub):
            ax.plot([], [], ".", color="0.5", label="NSGA-II sets (each structure's colour)")
        fams = [
            s for s in structures if is_family(sub.loc[sub["structure"] == s, "family"].head(1).squeeze())
        ]
        bound = max(fams, key=family_degree) if fams else None
        shade = None
        dominated = False
        ref_x = sub.loc[sub["structure"] == "passive", "x"]
        width = (1.25 * float(ref_x.max()) - float(sub["x"].min())) if len(ref_x) else math.inf
        for s in structures:
            g = sub[sub["structure"] == s].sort_values("x")
            if g.empty:
                continue
            colour, marker = style[s]
            pr = is_family(g["family"].iloc[0])
            if pr:  # the bounds: one colour, the highest degree solid and heavier, a lower one dash-dotted
                colour = FAMILY_COLOUR
            (gx, gy), (hx, hy) = _split(g)
            if hx.size:  # points another of the structure's points dominates: shown, not joined
                _hollow(ax, hx, hy, marker, colour, 4.5, markeredgewidth=0.9, alpha=0.8, zorder=3)
                dominated = True
            if pr:  # no chord across a gap wider than a fifth of the window: sparse limits, not a front
                gap = np.flatnonzero(np.diff(gx) > 0.2 * width) + 1
                gx, gy = np.insert(gx, gap, np.nan), np.insert(gy, gap, np.nan)
            if pr and s == bound:  # the highest degree: the lower edge of what any strut can reach
                shade = (gx, gy, colour)
            heavy = pr and s == bound
            label = f"any passive strut, degree <= {family_degree(s)} (bound)" if pr else s
            line = {"marker": marker, "color": colour, "markersize": 4.5, "label": label, "zorder": 4}
            ax.plot(gx, gy, "-" if not pr or heavy else "-.", linewidth=2.0 if heavy else 1.3, **line)
        ref = sub[sub["structure"] == "passive"].sort_values("x")
        if len(ref):
            (rx, ry), (hx, hy) = _split(ref)
            if hx.size:
                _hollow(ax, hx, hy, "o", "k", 3.5, zorder=9)
                dominated = True
            marks = {"marker": "o", "markersize": 3.5, "markerfacecolor": "white"}
            ax.plot(rx, ry, label="passive, c_r tuned", **marks, **PASSIVE_STYLE)
        if len(ref):  # the window a damper user trades in: up to 1.15 x the damper's largest y
            top = 1.15 * float(ref["y"].max())
            seen = sub[sub["y"] <= top]
            lo_y = float(seen["y"].min())
            ax.set_ylim(lo_y - 0.05 * (top - lo_y), top)
            # x: the points in that window, up to 1.25 x the damper's largest x (a stiff family strut
            # reaches far beyond it; its points there are in the tables)
            right = min(float(seen["x"].max()), 1.25 * float(ref["x"].max()))
            left = float(seen["x"].min())
            span = (right - left) or abs(right) or 1.0
            ax.set_xlim(left - 0.03 * span, right + 0.03 * span)
        if shade is not None:  # the region above the bound, up to the panel's top (limits set first)
            gx, gy, colour = shade
            ax.set_ylim(*ax.get_ylim())
            top = np.full(len(gx), ax.get_ylim()[1])
            where = np.isfinite(gy)
            ax.fill_between(gx, gy, top, where=where, color=colour, alpha=0.12, linewidth=0, zorder=2)
        if dominated:
            _hollow(ax, [], [], "o", "0.4", None, label=DOMINATED_LABEL)
        unit_x, unit_y = sub["x_unit"].iloc[0], sub["y_unit"].iloc[0]
        ax.set_xlabel(_label(xm, unit_x))
        ax.set_ylabel(_label(ym, unit_y))
        ax.set_title(f"{ym} against {xm}, {road}", fontsize=10)
        ax.grid(True, linewidth=0.4, alpha=0.5)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    handles: dict[str, object] = {}  # one legend for the figure: every structure once, in drawing order
    for ax in list(axes.flat)[:n]:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    if len(handles) <= 4 and n == 1:
        axes.flat[0].legend(handles.values(), handles.keys(), fontsize=7.5, framealpha=0.85)
        fig.tight_layout()
    else:
        ncol = min(4, len(handles))
        nrow = -(-len(handles) // ncol)
        fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=ncol, fontsize=8, frameon=False)
        fig.tight_layout(rect=(0, min(0.3, 0.2 * nrow / (4.0 * rows)), 1, 1))
    return _save(fig, out, dpi)

"""PARETO.md: each structure's two-objective front against the tuned damper's and the bound's.

For every panel of a front study (road x limited metric x minimised metric), the reference is the
damper's front (structure ``passive``: k_r || c_r with c_r tuned), the lower envelope of its epsilon
points and NSGA-II points, piecewise linear in x. For each other structure the report gives

* whether it dominates the damper anywhere: a point of its front whose y lies below the damper's front
  at the same x by more than :data:`DOMINANCE_RTOL` (relative);
* the largest improvement of y at equal x, in % of the damper's y there, and the x where it is;
* the hypervolume gain over the damper's front, in % of the damper's hypervolume, with one reference
  point per panel (:func:`reference_point`);
* the gap to the bound: the largest excess of its y over the front of the highest-degree positive-real
  family of the panel at the same x, in %.

Everything is read from the study's folder (:func:`suspbench.report.compare.front_points`,
:func:`~suspbench.report.compare.nsga_points`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from suspbench.errors import ResultsError
from suspbench.optimise.front import hypervolume_2d, pareto_mask, split_front
from suspbench.report import results
from suspbench.report.front_check import GRID_RTOL, family_degree, is_family, verified_points
from suspbench.report.front_plots import plot_front
from suspbench.report.tables import (
    Column,
    Table,
    check_report_file,
    columns,
    markdown_body,
    relative_link,
    section,
    write_report,
)

__all__ = [
    "DOMINANCE_RTOL",
    "envelope",
    "front_at",
    "pareto_frame",
    "agreement_frame",
    "bound_excess",
    "build_pareto_report",
    "reference_point",
    "answer",
    "summary_frame",
    "write_pareto_report",
]

#: A structure dominates the damper at a point when its y is below the damper's front there by more
#: than this (relative): above the epsilon points' own tolerance (1e-9) and the polish's (1e-6).
DOMINANCE_RTOL = 1e-4
#: The structure whose front is the reference curve.
DAMPER = "passive"
#: The hypervolume's reference point: this factor times the damper's largest x and y in the panel.
REFERENCE_MARGIN = 1.05


def envelope(x, y) -> tuple[np.ndarray, np.ndarray]:
    """The non-dominated points of (x, y) (both minimised), sorted by x: y then falls with x.

    >>> envelope([1.0, 2.0, 3.0, 2.5], [3.0, 2.0, 1.0, 2.5])
    (array([1., 2., 3.]), array([3., 2., 1.]))
    """
    front, _ = split_front(x, y)
    return front[:, 0], front[:, 1]


def front_at(xs: np.ndarray, ys: np.ndarray, x: float) -> float:
    """The front (xs, ys) (:func:`envelope`) at x: linear between its points, NaN outside its x range.

    >>> front_at(np.array([1.0, 3.0]), np.array([4.0, 2.0]), 2.0)
    3.0
    >>> math.isnan(front_at(np.array([1.0, 3.0]), np.array([4.0, 2.0]), 0.5))
    True
    """
    if not len(xs) or x < xs[0] or x > xs[-1]:
        return math.nan
    return float(np.interp(x, xs, ys))


def reference_point(panel: pd.DataFrame) -> tuple[float, float]:
    """The hypervolume reference of a panel: :data:`REFERENCE_MARGIN` times the largest x and y of the
    damper's front (the reference curve), or of the whole panel when it has no damper. Anchored on the
    damper, the gains measure the region a damper user trades in, not the extremes a family reaches
    (a locked strut: working space ~0 at an unbounded acceleration)."""
    d = panel[panel["structure"] == DAMPER]
    src = d if len(d) else panel
    return (
        REFERENCE_MARGIN * float(src["x"].max()),
        REFERENCE_MARGIN * float(src["y"].max()),
    )


def _points(res: results.Results) -> pd.DataFrame:
    """The feasible epsilon points and NSGA-II sets of every front, with ``source``, as
    :func:`suspbench.report.front_check.verified_points` keeps them (a positive-real family's points
    the dense grid rejects are left out)."""
    return _merged(*verified_points(res)[:2])


def _merged(eps: pd.DataFrame, nsga: pd.DataFrame) -> pd.DataFrame:
    cols = ["structure", "family", "road", "x_metric", "y_metric", "x", "y", "source"]
    return pd.concat(
        [eps.assign(source="epsilon")[cols], nsga.assign(source="nsga2")[cols]], ignore_index=True
    )


def _fronts(pts: pd.DataFrame) -> pd.DataFrame:
    """The points that draw the fronts: every point of the networks and the damper, and only the
    (grid-confirmed) epsilon points of a positive-real family."""
    return pts[~(pts["family"].map(is_family) & (pts["source"] == "nsga2"))]


def pareto_frame(res: results.Results, pts: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per (road, x metric, y metric, structure): ``points``, ``dominates`` (bool),
    ``improvement_pct`` and ``at_x`` (SI), ``hv_gain_pct``, ``bound`` (the panel's bound structure) and
    ``gap_to_bound_pct``; the damper's own row has zero improvement and gain."""
    pts = _fronts(_points(res) if pts is None else pts)
    rows = []
    for (road, xm, ym), panel in pts.groupby(["road", "x_metric", "y_metric"], sort=True):
        damper = panel[panel["structure"] == DAMPER]
        dx, dy = envelope(damper["x"], damper["y"])
        ref = reference_point(panel)
        hv_d = hypervolume_2d(np.column_stack([dx, dy]), ref) if len(dx) else math.nan
        fams = panel[panel["family"].fillna("").str.startswith("positive_real")]["structure"].unique()
        bound = max(fams, key=family_degree) if len(fams) else None
        bx, by = envelope(*panel[panel["structure"] == bound][["x", "y"]].T.values) if bound else ([], [])
        for structure, g in panel.groupby("structure", sort=True):
            sx, sy = envelope(g["x"], g["y"])
            gains = [(front_at(dx, dy, x) - y) / front_at(dx, dy, x) for x, y in zip(sx, sy, strict=True)]
            gains = np.array([v if math.isfinite(v) else -math.inf for v in gains])
            k = int(np.argmax(gains)) if len(gains) else -1
            best = float(gains[k]) if k >= 0 and math.isfinite(gains[k]) else math.nan
            hv = hypervolume_2d(np.column_stack([sx, sy]), ref) if len(sx) else math.nan
            gaps = [(y - front_at(bx, by, x)) / front_at(bx, by, x) for x, y in zip(sx, sy, strict=True)]
            gaps = [v for v in gaps if math.isfinite(v)]
            rows.append(
                {
                    "road": road,
                    "x_metric": xm,
                    "y_metric": ym,
                    "structure": structure,
                    "points": len(g),
                    "dominates": bool(best > DOMINANCE_RTOL) if math.isfinite(best) else False,
                    "improvement_pct": 100.0 * best,
                    "at_x": float(sx[k]) if k >= 0 and math.isfinite(best) else math.nan,
                    # no point inside the reference box: no hypervolume to compare (not a loss of 100 %)
                    "hv_gain_pct": 100.0 * (hv - hv_d) / hv_d if hv_d and hv > 0 else math.nan,
                    "bound": bound,
                    "gap_to_bound_pct": 100.0 * max(gaps) if gaps else math.nan,
                }
            )
    return pd.DataFrame(rows)


def pareto_table(df: pd.DataFrame) -> Table:
    """:func:`pareto_frame` as a table."""
    cols = [
        *columns("text", "road", "front (y against x)", "structure"),
        Column("points"),
        Column("dominates the damper", "text"),
        Column("largest improvement of y at equal x %", digits=3),
        Column("at x (SI)", digits=4),
        *columns("value", "hypervolume gain %", "gap to the bound %", digits=3),
    ]
    rows = [
        [r.road, f"{r.y_metric} against {r.x_metric}", r.structure, r.points, "yes" if r.dominates else "no"]
        + [r.improvement_pct, r.at_x, r.hv_gain_pct, r.gap_to_bound_pct]
        for r in df.itertuples()
    ]
    notes = [
        "the damper: k_r || c_r with c_r tuned (structure passive); its front is the lower envelope of its "
        "epsilon and NSGA-II points, linear between them",
        f"dominates: some point lies below the damper's front at the same x by more than "
        f"{DOMINANCE_RTOL:g} (relative)",
        "improvement = (y_damper(x) - y) / y_damper(x) at the structure's own points within the damper's x "
        "range; negative: every point lies above the damper's front",
        f"hypervolume: one reference point per panel ({REFERENCE_MARGIN:g} x the largest x and y of the "
        "damper's front); gain relative to the damper's",
        "gap to the bound: the largest excess of y over the front of the panel's highest-degree "
        "positive-real family at the same x (no passive strut of that degree lies below that front; a "
        "network strut is of higher degree, so its gap can be negative)",
    ]
    return Table("Fronts against the tuned damper", cols, rows, notes)


def _bound_structures(structures) -> list[str]:
    """The positive-real families among ``structures``, lowest degree first."""
    return sorted((s for s in structures if str(s).startswith("positive_real")), key=family_degree)


def _panel_label(road: str, xm: str, ym: str) -> str:
    return f"{ym} against {xm}, {road}"


def summary_frame(df: pd.DataFrame) -> pd.DataFrame:
    """The opening answer, one row per panel: the largest improvement of y at equal x over the damper
    (%) of the paper's device (bridge (a)), of the best network (and which), and of each positive-real
    family (the bound of its degree)."""
    rows = []
    fams = _bound_structures(df["structure"].unique())
    for (road, xm, ym), g in df.groupby(["road", "x_metric", "y_metric"], sort=True):
        nets = g[~g["structure"].isin(fams) & (g["structure"] != DAMPER)]
        dev = nets[nets["structure"].str.split(" ").str[0] == PAPER_DEVICE]
        best = nets.loc[nets["improvement_pct"].idxmax()] if nets["improvement_pct"].notna().any() else None
        row = {
            "panel": _panel_label(road, xm, ym),
            "device_pct": float(dev["improvement_pct"].max()) if len(dev) else math.nan,
            "best_network": None if best is None else str(best["structure"]),
            "best_network_pct": math.nan if best is None else float(best["improvement_pct"]),
        }
        for f in fams:
            r = g[g["structure"] == f]
            row[f"deg{family_degree(f)}_pct"] = float(r["improvement_pct"].max()) if len(r) else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def answer(sf: pd.DataFrame) -> str:
    """The opening paragraph: the question answered in numbers from :func:`summary_frame`, for the
    paper's device, the best network and each positive-real family (the range over the fronts, and the
    front of the largest)."""

    def span(col: str) -> str:
        v = sf[col].astype(float)
        ok = v.notna()
        if not ok.any():
            return "nowhere computed"
        k = v[ok].idxmax()
        rng = f"{v[ok].min():.3g} % to {v[ok].max():.3g} %"
        missing = int((~ok).sum())
        tail = f"; on {missing} of {len(v)} fronts it has no point in the damper's range" if missing else ""
        return f"{rng} over the fronts, the most on {sf.loc[k, 'panel']}{tail}"

    best = (
        sf.loc[sf["best_network_pct"].astype(float).idxmax()]
        if sf["best_network_pct"].notna().any()
        else None
    )
    parts = [
        "Against a damper tuned for the same trade-off, the largest improvement of the minimised RMS at "
        f"equal limited RMS is, for the paper's device (bridge (a) with c_r tuned), {span('device_pct')}; "
        f"for the best network with one L and one C, {span('best_network_pct')}"
        + (f" ({best['best_network']} there)" if best is not None else "")
    ]
    for c in [c for c in sf.columns if c.startswith("deg") and c.endswith("_pct")]:
        parts.append(f"for any passive rear strut of degree <= {c[3:-4]}, {span(c)}")
    return "; ".join(parts) + "."


def summary_table(sf: pd.DataFrame) -> Table:
    degs = [c for c in sf.columns if c.startswith("deg") and c.endswith("_pct")]
    cols = [
        Column("front", "text"),
        *columns("value", "bridge (a), the paper's device %", "best network %", digits=3),
    ]
    cols.append(Column("best network", "text"))
    cols += columns("value", *(f"any passive strut, degree <= {c[3:-4]} %" for c in degs), digits=3)
    rows = [
        [r["panel"], r["device_pct"], r["best_network_pct"], r["best_network"], *[r[c] for c in degs]]
        for _, r in sf.iterrows()
    ]
    notes = [
        "the largest improvement of the minimised RMS at equal limited RMS over the damper tuned for the "
        "same trade-off (k_r || c_r, c_r tuned), in % of the damper's value there; <= 0: nowhere better",
        "networks: the paper's six and the best of the structure search (one L, one C, up to three R), "
        "each with c_r tuned as well; any passive strut: the whole rear strut as a positive-real "
        "admittance of that degree with the static spring kept (the bound of that degree)",
        "the bound of degree n contains the tuned damper (degree 1) but not the network struts: the inerter "
        "b, c_r in series and the network's L and C each add to a network strut's degree, so a network can "
        "lie below a low-degree bound",
    ]
    if any(pd.isna(v) for row in rows for v in row[1:]):
        notes.insert(
            2,
            "-: no point of that front lies within the damper's range of the limited metric (a front's "
            "limits are spaced over its own range, which a stiff family strut makes many times wider than "
            "the damper's, unless optimise.front.span is baseline: its points are in the table below)",
        )
    return Table("The answer: the best improvement over the tuned damper", cols, rows, notes)


def agreement_frame(res: results.Results, pts: pd.DataFrame | None = None) -> pd.DataFrame:
    """The two routes on each front (structure x panel): the largest gaps of the epsilon points above
    and below NSGA-II's set (% of the front's least y), and each route's hypervolume with the panel's
    reference point."""
    from suspbench.optimise.front import vertical_gap

    pts = _points(res) if pts is None else pts
    rows = []
    for (road, xm, ym), panel in pts.groupby(["road", "x_metric", "y_metric"], sort=True):
        ref = reference_point(panel)
        for structure, g in panel.groupby("structure", sort=True):
            e = g[g["source"] == "epsilon"][["x", "y"]].to_numpy()
            n = g[g["source"] == "nsga2"][["x", "y"]].to_numpy()
            if not len(e) or not len(n):
                continue
            above, below, _ = vertical_gap(e, n)
            y0 = float(np.min(e[:, 1]))
            rows.append(
                {
                    "panel": _panel_label(road, xm, ym),
                    "structure": structure,
                    "above_pct": 100.0 * above / y0,
                    "below_pct": 100.0 * below / y0,
                    "hv_epsilon": hypervolume_2d(e[pareto_mask(e)], ref),
                    "hv_nsga2": hypervolume_2d(n[pareto_mask(n)], ref),
                }
            )
    return pd.DataFrame(rows)


def agreement_table(af: pd.DataFrame) -> Table:
    cols = [
        *columns("text", "front", "structure"),
        *columns("value", "epsilon above NSGA-II %", "epsilon below NSGA-II %", digits=3),
    ]
    cols += columns("value", "hypervolume, epsilon (SI)", "hypervolume, NSGA-II (SI)", digits=6)
    rows = [
        [r.panel, r.structure, r.above_pct, r.below_pct, r.hv_epsilon, r.hv_nsga2] for r in af.itertuples()
    ]
    notes = [
        "the largest vertical gaps between the epsilon points and the line through NSGA-II's "
        "non-dominated set, over their common x range, in % of the front's least y; an epsilon point "
        "above NSGA-II's set by more than the front's tolerance was rerun (the best run is shown)",
        "hypervolume: the area each route's points dominate up to the panel's reference point "
        "(product of the two metrics' units)",
    ]
    return Table("The two routes: epsilon-constraint points and NSGA-II", cols, rows, notes)


def bound_excess(res: results.Results, pts: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per panel and positive-real family: the largest excess of the family's epsilon points over the
    damper's front at the same x (% of the damper's y there; <= 0: nowhere above), over the family's
    points within the damper's x range. The damper's front is drawn linear between its points, above
    the true (convex) front, so a positive excess is a family point above the damper's front, which
    the family contains: a failed optimisation."""
    pts = _fronts(_points(res) if pts is None else pts)
    rows = []
    for (road, xm, ym), panel in pts.groupby(["road", "x_metric", "y_metric"], sort=True):
        dx, dy = envelope(*panel[panel["structure"] == DAMPER][["x", "y"]].T.values)
        for fam in _bound_structures(panel["structure"].unique()):
            f = panel[(panel["structure"] == fam) & (panel["source"] == "epsilon")]
            ex = [
                (y - front_at(dx, dy, x)) / front_at(dx, dy, x) for x, y in zip(f["x"], f["y"], strict=True)
            ]
            ex = [v for v in ex if math.isfinite(v)]
            rows.append(
                {
                    "panel": _panel_label(road, xm, ym),
                    "structure": fam,
                    "excess_pct": 100.0 * max(ex) if ex else math.nan,
                    "points": len(ex),
                }
            )
    return pd.DataFrame(rows)


def _grid_lines(checked: pd.DataFrame) -> list[str]:
    """The dense grid's verdict on the family points: how many it confirms, and every one it rejects."""
    if checked.empty:
        return ["No positive-real family points to check."]
    bad = checked[~checked["grid_ok"].astype(bool)]
    dev = np.maximum(
        (checked["x_grid"] - checked["x"]).abs() / checked["x"].abs(),
        (checked["y_grid"] - checked["y"]).abs() / checked["y"].abs(),
    )
    good = dev[checked["grid_ok"].astype(bool)]
    lines = [
        f"Every epsilon point of a positive-real family is evaluated again on the dense frequency grid "
        f"(a route sharing no realisation or modal sum with the exact evaluator): {len(checked) - len(bad)} "
        f"of {len(checked)} agree within {GRID_RTOL:g} (largest difference "
        f"{(good.max() if len(good) else float('nan')):.2g}); the {len(bad)} others are left out of every "
        "front above: where the two disagree, neither value is published (on denser grids than the "
        "referee's, every point listed here converges to the exact value: docs/pareto.md).",
    ]
    if len(bad):
        cols = columns("text", "structure", "road", "front")
        cols += columns(
            "value", "epsilon (SI)", "y exact (SI)", "y grid (SI)", "x exact (SI)", "x grid (SI)", digits=6
        )
        cols.append(Column("job", "text"))
        rows = [
            [r.structure, r.road, f"{r.y_metric} against {r.x_metric}"]
            + [r.epsilon, r.y, r.y_grid, r.x, r.x_grid, r.job_id]
            for r in bad.sort_values(["structure", "road", "x_metric", "y_metric", "epsilon"]).itertuples()
        ]
        table = Table("Family points the dense grid rejects", cols, rows, [])
        lines += ["", markdown_body(table)]
    return lines


#: The paper's proposed device: the bridge network (a).
PAPER_DEVICE = "bridge_a"
#: The figure that ``write_pareto_report`` writes into the results folder and links from PARETO.md.
FIGURE = "fronts.png"


def build_pareto_report(results_dir: str | Path, figure: str | None = None) -> str:
    """The text of PARETO.md for the folder of a front study (``configs/pareto.yaml``); ``figure``: the
    relative link of the front figure, when written."""
    folder = Path(results_dir)
    res = results.load_results(folder)
    eps, nsga, checked = verified_points(res)
    pts = _merged(eps, nsga)
    df = pareto_frame(res, pts)
    if df.empty:
        raise ResultsError("RESULTS_DIR", str(folder), "the results of a config with optimise.front")
    label = str(folder)
    sf = summary_frame(df)
    excess = bound_excess(res, pts)
    worst = excess["excess_pct"].max() if len(excess) and excess["excess_pct"].notna().any() else math.nan
    check = (
        f"No bound front lies above the damper's: the largest excess of a positive-real family's point over "
        f"the damper's front at the same x is {worst:+.3g} % (<= 0: nowhere above)."
        if not (worst > 100.0 * DOMINANCE_RTOL)
        else f"WARNING: a bound front lies above the damper's by up to {worst:.3g} % (a failed optimisation: "
        "the family contains the damper)."
    )
    fig = [f"![every front, the damper's dashed, the bound shaded]({figure})", ""] if figure else []
    return "\n".join(
        [
            "# Pareto fronts against the tuned damper",
            "",
            f"Generated by `suspbench report pareto {label} --out PARETO.md` from the results; do not edit "
            "by hand.",
            "",
            answer(sf),
            "",
            "Could a passive network on the motor, or any passive rear strut, help this car, and by how "
            "much at best, against a conventional damper tuned for the same trade-off? Per front: the "
            "largest improvement of the minimised RMS at equal limited RMS (percent of the tuned damper's "
            "value there; <= 0: never better than the damper).",
            "",
            markdown_body(summary_table(sf)),
            check,
            "",
            *fig,
            *results.provenance_lines(res, label),
            "",
            *section("Every structure", "", pareto_table(df)),
            *section("The two routes", "", agreement_table(agreement_frame(res, pts))),
            "## The two evaluators",
            "",
            *_grid_lines(checked),
            "",
            "## Commands",
            "",
            f"- the fronts: `suspbench compare {label} --table front`",
            f"- the figure: `suspbench plot {label} --kind front --out pareto.png`",
            f"- this file: `suspbench report pareto {label} --out PARETO.md`",
            "",
        ]
    )


def write_pareto_report(results_dir: str | Path, out: str | Path, figure: bool = True) -> Path:
    """Write PARETO.md (``out``) for the folder ``results_dir`` and, with ``figure``,
    ``<results_dir>/fronts.png`` linked from it."""
    out, results_dir = check_report_file(out), Path(results_dir)
    link = relative_link(plot_front(results_dir, results_dir / FIGURE), out) if figure else None
    return write_report(out, build_pareto_report(results_dir, link))

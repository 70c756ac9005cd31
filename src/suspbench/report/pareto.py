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
from suspbench.optimise.front import hypervolume_2d, pareto_mask
from suspbench.report import results
from suspbench.report.tables import Column, Table, render_markdown

__all__ = [
    "DOMINANCE_RTOL",
    "envelope",
    "front_at",
    "pareto_frame",
    "build_pareto_report",
    "reference_point",
    "write_pareto_report",
]

#: A structure dominates the damper at a point when its y is below the damper's front there by more
#: than this (relative): above the epsilon points' own tolerance (1e-9) and the polish's (1e-6).
DOMINANCE_RTOL = 1e-4
#: The structure whose front is the reference curve.
DAMPER = "passive"
#: The hypervolume's reference point: this factor times the panel's largest x and y.
REFERENCE_MARGIN = 1.05


def envelope(x, y) -> tuple[np.ndarray, np.ndarray]:
    """The non-dominated points of (x, y) (both minimised), sorted by x: y then falls with x.

    >>> envelope([1.0, 2.0, 3.0, 2.5], [3.0, 2.0, 1.0, 2.5])
    (array([1., 2., 3.]), array([3., 2., 1.]))
    """
    pts = np.column_stack([np.asarray(x, float), np.asarray(y, float)])
    pts = pts[np.isfinite(pts).all(axis=1)]
    if not len(pts):
        return np.array([]), np.array([])
    pts = pts[pareto_mask(pts)]
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
    return pts[:, 0], pts[:, 1]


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
    """The hypervolume reference of a panel: :data:`REFERENCE_MARGIN` times its largest x and y."""
    return (
        REFERENCE_MARGIN * float(panel["x"].max()),
        REFERENCE_MARGIN * float(panel["y"].max()),
    )


def _points(res: results.Results) -> pd.DataFrame:
    from suspbench.report.compare import front_points, nsga_points

    eps = front_points(res)
    eps = eps[eps["feasible"].astype(bool)].assign(source="epsilon")
    nsga = nsga_points(res).assign(source="nsga2")
    fam = eps.drop_duplicates("structure").set_index("structure")["family"].to_dict()
    nsga = nsga.assign(family=nsga["structure"].map(fam))
    cols = ["structure", "family", "road", "x_metric", "y_metric", "x", "y", "source"]
    return pd.concat([eps[cols], nsga[cols]], ignore_index=True)


def _degree(structure: str) -> int:
    """The degree of a positive-real family's structure label (``positive_real_deg3_spring``)."""
    for part in structure.split("_"):
        if part.startswith("deg") and part[3:].isdigit():
            return int(part[3:])
    return -1


def pareto_frame(res: results.Results) -> pd.DataFrame:
    """One row per (road, x metric, y metric, structure): ``points``, ``dominates`` (bool),
    ``improvement_pct`` and ``at_x`` (SI), ``hv_gain_pct``, ``bound`` (the panel's bound structure) and
    ``gap_to_bound_pct``; the damper's own row has zero improvement and gain."""
    pts = _points(res)
    rows = []
    for (road, xm, ym), panel in pts.groupby(["road", "x_metric", "y_metric"], sort=True):
        damper = panel[panel["structure"] == DAMPER]
        dx, dy = envelope(damper["x"], damper["y"])
        ref = reference_point(panel)
        hv_d = hypervolume_2d(np.column_stack([dx, dy]), ref) if len(dx) else math.nan
        fams = panel[panel["family"].fillna("").str.startswith("positive_real")]["structure"].unique()
        bound = max(fams, key=_degree) if len(fams) else None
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
                    "hv_gain_pct": 100.0 * (hv - hv_d) / hv_d if hv_d else math.nan,
                    "bound": bound,
                    "gap_to_bound_pct": 100.0 * max(gaps) if gaps else math.nan,
                }
            )
    return pd.DataFrame(rows)


def pareto_table(df: pd.DataFrame) -> Table:
    """:func:`pareto_frame` as a table."""
    cols = [
        Column("road", "text"),
        Column("front (y against x)", "text"),
        Column("structure", "text"),
        Column("points"),
        Column("dominates the damper", "text"),
        Column("largest improvement of y at equal x %", digits=3),
        Column("at x (SI)", digits=4),
        Column("hypervolume gain %", digits=3),
        Column("gap to the bound %", digits=3),
    ]
    rows = [
        [
            r.road,
            f"{r.y_metric} against {r.x_metric}",
            r.structure,
            r.points,
            "yes" if r.dominates else "no",
            r.improvement_pct,
            r.at_x,
            r.hv_gain_pct,
            r.gap_to_bound_pct,
        ]
        for r in df.itertuples()
    ]
    notes = [
        "the damper: k_r || c_r with c_r tuned (structure passive); its front is the lower envelope of its "
        "epsilon and NSGA-II points, linear between them",
        f"dominates: some point lies below the damper's front at the same x by more than "
        f"{DOMINANCE_RTOL:g} (relative)",
        "improvement = (y_damper(x) - y) / y_damper(x) at the structure's own points within the damper's x "
        "range; negative: every point lies above the damper's front",
        f"hypervolume: one reference point per panel ({REFERENCE_MARGIN:g} x its largest x and y); gain "
        "relative to the damper's",
        "gap to the bound: the largest excess of y over the front of the panel's highest-degree "
        "positive-real family at the same x (no passive strut of that degree lies below that front)",
    ]
    return Table("Fronts against the tuned damper", cols, rows, notes)


def _summary(df: pd.DataFrame) -> list[str]:
    """The opening answer: per panel, the best improvement of the paper's networks, of any other
    network and of the bound."""
    from suspbench.paper import PAPER_NETWORKS

    def best(g: pd.DataFrame) -> str:
        if g.empty or not g["improvement_pct"].notna().any():
            return "none computed"
        r = g.loc[g["improvement_pct"].idxmax()]
        return f"{r.improvement_pct:+.3g} % ({r.structure})"

    lines = []
    for (road, xm, ym), g in df.groupby(["road", "x_metric", "y_metric"], sort=True):
        paper = g[g["structure"].str.split(" ").str[0].isin(PAPER_NETWORKS)]
        pr = g[g["structure"].str.startswith("positive_real")]
        other = g[~g.index.isin(paper.index) & ~g.index.isin(pr.index) & (g["structure"] != DAMPER)]
        lines.append(
            f"- {road}, {ym} against {xm}: the paper's networks at best {best(paper)}; the other networks "
            f"{best(other)}; any passive rear strut of the bound's degree {best(pr)}"
        )
    return lines


def build_pareto_report(results_dir: str | Path) -> str:
    """The text of PARETO.md for the folder of a front study (``configs/pareto.yaml``)."""
    folder = Path(results_dir)
    res = results.load_results(folder)
    df = pareto_frame(res)
    if df.empty:
        raise ResultsError("RESULTS_DIR", str(folder), "the results of a config with optimise.front")
    label = str(folder)
    return "\n".join(
        [
            "# Pareto fronts against the tuned damper",
            "",
            f"Generated by `suspbench report pareto {label} --out PARETO.md` from the results; do not edit "
            "by hand.",
            "",
            "How much can a passive rear strut give this car, against a conventional damper tuned for the "
            "same trade-off? The largest improvement of the minimised RMS at equal limited RMS, per front "
            "(percent of the damper's value there; negative: never better than the damper):",
            "",
            *_summary(df),
            "",
            *results.provenance_lines(res, label),
            "",
            "## Every structure",
            "",
            render_markdown(pareto_table(df)).split("\n", 2)[2],
            "## Commands",
            "",
            f"- the fronts: `suspbench compare {label} --table front`",
            f"- the figure: `suspbench plot {label} --kind front --out pareto.png`",
            f"- this file: `suspbench report pareto {label} --out PARETO.md`",
            "",
        ]
    )


def write_pareto_report(results_dir: str | Path, out: str | Path) -> Path:
    """Write PARETO.md (``out``) for the folder ``results_dir``."""
    out = Path(out)
    if not out.parent.is_dir():
        raise ResultsError("--out", str(out), "a file in an existing directory")
    out.write_text(build_pareto_report(results_dir), encoding="utf-8")
    return out

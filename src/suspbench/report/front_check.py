"""The second evaluator on a front study's family points: the dense frequency grid.

A positive-real family can reach coefficients (a pole near 1e8 rad/s, a near short) where the exact
evaluator's modal sum is off, and an optimiser seeks such points out. Every epsilon point of a family is
therefore evaluated again on the referee's dense frequency grid
(:data:`suspbench.optimise.objective.REFEREE_GRID_HZ`, :func:`suspbench.physics.spectral.rms`), a route
that shares no realisation, modal sum, Lyapunov solve or grid node with the exact evaluator, and kept
only where both routes agree. The networks and the damper are realised from their netlists within their
element bounds and are not re-checked point by point; the NSGA-II sets of a family (thousands of points)
are not checked either, so they serve only the two routes' agreement, never a front. The report
(:mod:`suspbench.report.pareto`) and the figure (:mod:`suspbench.report.front_plots`) read the points
from here.
"""

from __future__ import annotations

import pandas as pd

from suspbench.report import results
from suspbench.report.bound_check import on_grid
from suspbench.report.compare import front_points, nsga_points

__all__ = ["GRID_RTOL", "family_degree", "grid_check", "is_family", "verified_points"]

#: A family's epsilon point is kept only where the dense grid gives both of its metrics within this
#: relative tolerance of the exact route's.
GRID_RTOL = 1e-4


def family_degree(structure: str) -> int:
    """The degree in a family's structure label (``positive_real_deg3_spring``), -1 for none.

    >>> family_degree("positive_real_deg3_spring"), family_degree("bridge_a + c_r")
    (3, -1)
    """
    for part in str(structure).split("_"):
        if part.startswith("deg") and part[3:].isdigit():
            return int(part[3:])
    return -1


def is_family(family) -> bool:
    return isinstance(family, str) and family.startswith("positive_real")


def grid_check(res: results.Results, eps: pd.DataFrame) -> pd.DataFrame:
    """The positive-real family points of ``eps`` (:func:`suspbench.report.compare.front_points`) with
    ``x_grid`` and ``y_grid`` (SI), their metrics on the dense frequency grid
    (:data:`suspbench.optimise.objective.REFEREE_GRID_HZ`), and ``grid_ok``: both within :data:`GRID_RTOL`."""
    import json

    from suspbench.optimise.objective import REFEREE_GRID_HZ
    from suspbench.physics import spectral

    fam = eps[eps["family"].map(is_family)].copy()
    if fam.empty:
        return fam.assign(x_grid=[], y_grid=[], grid_ok=[])
    jobs = res.jobs.set_index("job_id")
    lo, hi, n = REFEREE_GRID_HZ
    grid = spectral.log_grid(lo, hi, int(n))
    axes = {
        j: (str(x), str(y)) for j, x, y in zip(fam["job_id"], fam["x_metric"], fam["y_metric"], strict=True)
    }
    groups = [list(g["job_id"]) for _, g in fam.groupby("base", sort=False)]
    configs = {j: jobs.loc[j, "config_json"] for j in fam["job_id"]}

    def config_of(j: str) -> dict:
        return json.loads(configs[j])

    def check(exp, ids, chunk, params):
        xm, ym = axes[ids[0]]
        extra = [m for m in (xm, ym) if m not in spectral_metrics()]
        out = spectral.rms(exp.car, exp.road, params, grid=grid, metrics=extra or None)
        return [(float(out[xm][i]), float(out[ym][i])) for i in range(len(chunk))]

    on = on_grid("front_check.grid_check", res, groups, config_of, check, [list(axes[g[0]]) for g in groups])
    fam["x_grid"] = fam["job_id"].map({j: xy[0] for j, xy in on.items()})
    fam["y_grid"] = fam["job_id"].map({j: xy[1] for j, xy in on.items()})
    fam["grid_ok"] = (
        ((fam["x_grid"] - fam["x"]).abs() <= GRID_RTOL * fam["x"].abs())
        & ((fam["y_grid"] - fam["y"]).abs() <= GRID_RTOL * fam["y"].abs())
    ).astype(bool)
    return fam


def spectral_metrics() -> tuple[str, ...]:
    """The metrics every evaluator computes without being asked (the 11 outputs)."""
    from suspbench.physics.metrics import METRICS

    return tuple(METRICS)


def verified_points(
    res: results.Results, checked: pd.DataFrame | None = None
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """``(eps, nsga, checked)``: the feasible epsilon points of every front without the family points
    the dense grid rejects, every NSGA-II set with its structure's ``family``, and the check itself
    (:func:`grid_check`; computed when not given)."""
    every = front_points(res)
    fam = every.drop_duplicates("structure").set_index("structure")["family"].to_dict()
    eps = every[every["feasible"].astype(bool)]
    checked = grid_check(res, eps) if checked is None else checked
    rejected = set(checked.loc[~checked["grid_ok"].astype(bool), "job_id"]) if len(checked) else set()
    eps = eps[~eps["job_id"].isin(rejected)]
    nsga = nsga_points(res)
    nsga = nsga.assign(family=nsga["structure"].map(fam))
    return eps, nsga, checked

"""The positive-real bound's published values, checked by a second evaluator.

Every bound reference row of the ranking (:func:`suspbench.report.ranking.ranking_frame`: the best run
of each bound, network level and whole strut) is rebuilt from its committed config and values and its
objective is computed again on the dense frequency grid
(:func:`suspbench.optimise.objective.dense_grid_objective`), a route that shares no strut realisation,
modal sum or Lyapunov solve with the exact evaluator that the optimiser used. Where the two differ by
more than :data:`GRID_TOL` the row says which way; in the series layout under Eq. 15 the exact route
puts nearly shorted ports a little below the passive plateau (README, "Known defects" (4)), and this
table is where the published bound is corrected to the grid's value.
"""

from __future__ import annotations

import json
import math

import pandas as pd

from suspbench.report import ranking, results
from suspbench.report.tables import Column, Table

#: The two evaluators agree when the objectives differ by at most this (the dense grid's own error on
#: the committed optima is below 1e-5, tests/test_bound_seeds.py); it is below the rankings' 1e-4.
GRID_TOL = 2e-5


def _grid_objective(res: results.Results, job_id: str) -> tuple[float, float]:
    """(objective, Eq. 15 violation) of one committed job's optimum on the dense grid."""
    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config
    from suspbench.optimise.objective import dense_grid_objective

    job = res.jobs[res.jobs["job_id"] == job_id].iloc[0]
    cfg = Config.model_validate(json.loads(job["config_json"]))
    exp = build_experiment(cfg)
    p = res.parameters[res.parameters["job_id"] == job_id]
    car = exp.car.with_values({str(r.element): float(r.value) for r in p.itertuples()})
    opt = cfg.optimise
    return dense_grid_objective(car, exp.passive, exp.road, dict(opt.objective.terms), opt.constraints)


def verdict(exact_f: float, grid_f: float, tol: float = GRID_TOL) -> str:
    """``agree`` when the two objectives differ by at most ``tol``, else which route is lower.

    Examples
    --------
    >>> verdict(4.999916, 5.0)
    'exact route 8.4e-05 too low'
    >>> verdict(5.712926, 5.712931)
    'agree'
    """
    d = grid_f - exact_f
    if not (math.isfinite(exact_f) and math.isfinite(grid_f)):
        return "not finite"
    if abs(d) <= tol:
        return "agree"
    return f"exact route {abs(d):.2g} too {'low' if d > 0 else 'high'}"


def bound_grid_frame(res: results.Results, frame: pd.DataFrame) -> pd.DataFrame:
    """One row per bound run that the ranking publishes: its exact and dense-grid objectives.

    Columns: ``label``, ``level`` (network | strut | strut_spring), ``layout`` (the network level's;
    ``whole strut`` otherwise), ``b`` (kg), ``constraints``, ``exact`` and ``grid`` (objective, 1),
    ``feasible`` (the exact route's Eq. 15), ``grid_violation`` (Eq. 15's violation on the grid, 1),
    ``difference`` (grid minus exact, to 1e-12), ``verdict``, ``beats_passive_grid`` (Eq. 15's
    violation on the grid at most :data:`GRID_TOL`, and below 5 by more than the ranking's tolerance)
    and ``job_id``.
    """
    jobs = ranking.job_frame(res).set_index("job_id")
    bounds = frame[frame["kind"] == "pr_bound"].drop_duplicates("job_id")
    rows = []
    for r in bounds.itertuples(index=False):
        level = str(jobs.loc[r.job_id, "pr_level"])
        g, gv = _grid_objective(res, r.job_id)
        f = float(r.objective)
        rows.append(
            {
                "label": r.label,
                "level": level,
                "layout": r.layout if level == "network" else "whole strut",
                "b": float(r.b),
                "constraints": r.constraints,
                "exact": f,
                "grid": g,
                "feasible": bool(r.feasible),
                "grid_violation": gv,
                "difference": round(g - f, 12),  # rounding below 1e-12 differs with the BLAS threads
                "verdict": verdict(f, g),
                "beats_passive_grid": bool(gv <= GRID_TOL and g < 5.0 - ranking.BEAT_TOL),
                "job_id": r.job_id,
            }
        )
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    return out.sort_values(["level", "layout", "b", "constraints", "label"], kind="stable").reset_index(
        drop=True
    )


def _yes(x: bool) -> str:
    return "yes" if x else "no"


def bound_grid_table(res: results.Results, frame: pd.DataFrame) -> Table | None:
    """:func:`bound_grid_frame` as a table (None when the ranking has no bound rows)."""
    df = bound_grid_frame(res, frame)
    if df.empty:
        return None
    cols = [
        Column("bound", "text"),
        Column("layout", "text"),
        Column("b kg"),
        Column("constraints", "text"),
        Column("f, exact route (published)", digits=7),
        Column("f, dense grid", digits=7),
        Column("grid - exact", digits=2),
        Column(f"Eq. 15 holds: exact / grid (violation <= {GRID_TOL:g})", "text"),
        Column(f"verdict (tolerance {GRID_TOL:g})", "text"),
        Column(f"beats passive on the grid (by > {ranking.BEAT_TOL:g})", "text"),
    ]
    rows = [
        [
            r.label,
            r.layout,
            r.b,
            "Eq. 15" if r.constraints == "paper" else str(r.constraints),
            r.exact,
            r.grid,
            r.difference,
            "-" if r.constraints != "paper" else f"{_yes(r.feasible)} / {_yes(r.grid_violation <= GRID_TOL)}",
            r.verdict,
            _yes(r.beats_passive_grid),
        ]
        for r in df.itertuples(index=False)
    ]
    n_bad = int((df["verdict"] != "agree").sum())
    notes = [
        "the dense grid: suspbench.physics.spectral.rms on "
        "suspbench.physics.exact.DENSE_GRID_HZ, the car and the passive car on the same nodes; it shares "
        "no realisation, modal sum or Lyapunov solve with the exact route",
        f"{len(df) - n_bad} of {len(df)} published bound values agree; where they do not, the grid's value "
        'is the bound\'s (README, "Known defects" (4))',
    ]
    return Table("The positive-real bound on a second evaluator", cols, rows, notes)

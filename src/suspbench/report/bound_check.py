"""The positive-real bound's published values, checked by a second evaluator.

Every bound reference row of the ranking (:func:`suspbench.report.ranking.ranking_frame`: the best run
of each bound, network level and whole strut) is rebuilt from its committed config and values and its
objective is computed again on the dense frequency grid
(:func:`suspbench.optimise.objective.dense_grid_objective`), a route that shares no strut realisation,
modal sum or Lyapunov solve with the exact evaluator that the optimiser used. Where the two differ by
more than :data:`GRID_TOL` the row says which way, and a run that the grid puts above its exact value
is left out of the published bound (:func:`rejected_runs`). The exact evaluator sends the sets it
cannot vouch for to a grid of its own (docs/evaluators.md); this referee uses another one.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd

from suspbench.report import ranking, results
from suspbench.report.memo import memo
from suspbench.report.tables import Column, Table, columns

#: The two evaluators agree when the objectives differ by at most this (:data:`.ranking.GRID_TOL`).
GRID_TOL = ranking.GRID_TOL


#: Bound runs evaluated on the dense grid in one batch (spectral.rms is vectorised over them).
GRID_BATCH = 16


def grid_batches(res: results.Results, groups: list[list[str]], config_of):
    """Per group of jobs of one car, strut family and road: ``(exp, ids, chunk, params)`` for each batch
    ``chunk`` of :data:`GRID_BATCH` of its jobs ``ids``, ``exp`` built from ``config_of(ids[0])`` (a
    resolved config) and ``params`` the chunk's tuned values, one array per parameter."""
    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config

    value = {(str(r.job_id), str(r.element)): float(r.value) for r in res.parameters.itertuples()}
    for ids in groups:
        exp = build_experiment(Config.model_validate(config_of(ids[0])))
        family = exp.car.struts[exp.car.tuned[0]].family
        names = family.names if family is not None else ()
        for k in range(0, len(ids), GRID_BATCH):
            chunk = ids[k : k + GRID_BATCH]
            yield exp, ids, chunk, {nm: np.array([value[(j, nm)] for j in chunk]) for nm in names}


def on_grid(
    kind: str, res: results.Results, groups: list[list[str]], config_of, evaluate, extra=None
) -> dict:
    """``{job id: pair}``: ``evaluate(exp, ids, chunk, params)`` gives one pair of numbers per job of each
    batch of :func:`grid_batches`. Recalled (:mod:`.memo`) under ``kind``, the JSON-able ``extra`` and what
    the batches read: per job its id, config and tuned values."""
    value: dict[str, list] = {}
    for r in res.parameters.itertuples():
        value.setdefault(str(r.job_id), []).append((str(r.element), float(r.value)))
    inputs = [[[j, config_of(j), sorted(value.get(j, []))] for j in ids] for ids in groups]

    def compute() -> dict:
        out = {}
        for exp, ids, chunk, params in grid_batches(res, groups, config_of):
            out.update(zip(chunk, evaluate(exp, ids, chunk, params), strict=True))
        return out

    return memo(kind, [extra, inputs], compute)


def with_grid(res: results.Results, job_ids) -> pd.DataFrame:
    """``res.jobs`` rows of ``job_ids`` with ``grid_objective`` and ``grid_violation`` (1): each job's
    optimum on the dense grid, as :func:`suspbench.optimise.objective.dense_grid_objective` gives it, but
    batched: jobs of one car, strut family and road (their configs differ only in ``optimise``) are
    evaluated together (:func:`suspbench.optimise.objective.dense_grid_ratios`)."""
    from suspbench.optimise.objective import dense_grid_ratios, objective_of_ratios

    jobs = res.jobs[res.jobs["job_id"].isin(list(job_ids))].copy()
    cfgs = {j: json.loads(c) for j, c in zip(jobs["job_id"], jobs["config_json"], strict=True)}
    groups: dict[str, list[str]] = {}
    for j, c in cfgs.items():
        key = json.dumps(
            {k: v for k, v in c.items() if k not in ("optimise", "name", "evaluate")}, sort_keys=True
        )
        groups.setdefault(key, []).append(j)

    def grade(exp, _, chunk, params):
        ratios = dense_grid_ratios(exp.car, exp.passive, exp.road, params)
        for i, j in enumerate(chunk):
            opt = cfgs[j]["optimise"]
            terms, constraints = opt["objective"]["terms"], opt["constraints"]
            yield objective_of_ratios({t: r[i] for t, r in ratios.items()}, terms, constraints)

    graded = on_grid("bound_check.with_grid", res, list(groups.values()), cfgs.get, grade)
    jobs["grid_objective"] = [graded[j][0] for j in jobs["job_id"]]
    jobs["grid_violation"] = [graded[j][1] for j in jobs["job_id"]]
    return jobs


def rejected_runs(res: results.Results) -> pd.DataFrame:
    """The bound runs that :func:`suspbench.report.ranking.grid_rejected` keeps out of the ranking:
    ``label``, ``layout``, ``constraints``, ``seed``, ``config`` (its config's name), ``exact``, ``grid``."""
    jobs = ranking.bound_jobs(res)
    bad = jobs[ranking.grid_rejected(jobs)]
    ids = set(bad["job_id"])
    names = {
        r.job_id: json.loads(r.config_json).get("name", "?") for r in res.jobs.itertuples() if r.job_id in ids
    }
    return pd.DataFrame(
        [
            {
                "label": ranking.bound_label(r.pr_level, int(r.pr_degree)),
                "layout": r.layout if r.pr_level == "network" else "whole strut",
                "constraints": r.constraints,
                "seed": r.seed,
                "config": names.get(r.job_id, "?"),
                "exact": float(r.objective),
                "grid": float(r.grid_objective),
            }
            for r in bad.itertuples()
        ]
    )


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
    jobs = ranking.job_frame(res).drop_duplicates("job_id").set_index("job_id")
    bounds = frame[frame["kind"] == "pr_bound"].drop_duplicates("job_id")
    rows = []
    for r in bounds.itertuples(index=False):
        level = str(jobs.loc[r.job_id, "pr_level"])
        g, gv = (float(jobs.loc[r.job_id, c]) for c in ("grid_objective", "grid_violation"))
        if not math.isfinite(g):  # not evaluated by with_bound(..., verify=True)
            row = with_grid(res, [r.job_id]).iloc[0]
            g, gv = float(row["grid_objective"]), float(row["grid_violation"])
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


def bound_key_columns() -> list[Column]:
    """The leading columns of every table of bound runs: which bound, layout, inertance, constraints."""
    return [*columns("text", "bound", "layout"), Column("b kg"), Column("constraints", "text")]


def bound_key_cells(level: str, layout: str, b: float, constraints: str, degree) -> list:
    """The leading cells of a row of bound runs (:func:`bound_key_columns`)."""
    label = ranking.bound_label(level, int(degree))
    return [
        label,
        layout if level == "network" else "whole strut",
        float(b),
        ranking.constraints_label(constraints),
    ]


def bound_grid_table(res: results.Results, frame: pd.DataFrame) -> Table | None:
    """:func:`bound_grid_frame` as a table (None when the ranking has no bound rows)."""
    df = bound_grid_frame(res, frame)
    if df.empty:
        return None
    cols = [
        *bound_key_columns(),
        *columns("value", "f, exact route (published)", "f, dense grid", digits=7),
        Column("grid - exact", digits=2),
        Column(f"Eq. 15 holds: exact / grid (violation <= {GRID_TOL:g})", "text"),
        Column(f"verdict (tolerance {GRID_TOL:g})", "text"),
        Column(f"beats passive on the grid (by > {ranking.BEAT_TOL:g})", "text"),
    ]
    rows = [
        [r.label, r.layout, r.b, ranking.constraints_label(r.constraints), r.exact, r.grid, r.difference]
        + ["-" if r.constraints != "paper" else f"{_yes(r.feasible)} / {_yes(r.grid_violation <= GRID_TOL)}"]
        + [r.verdict, _yes(r.beats_passive_grid)]
        for r in df.itertuples(index=False)
    ]
    n_bad = int((df["verdict"] != "agree").sum())
    notes = [
        "the dense grid: suspbench.physics.spectral.rms on "
        "suspbench.optimise.objective.REFEREE_GRID_HZ, the car and the passive car on the same nodes; it "
        "shares no realisation, modal sum, Lyapunov solve or grid node with the exact route",
        f"{len(df) - n_bad} of {len(df)} published bound values agree",
    ]
    rej = rejected_runs(res)
    if len(rej):
        notes.append(
            f"not published: {len(rej)} bound runs whose optimum the grid puts more than {GRID_TOL:g} above "
            "the exact route's value (the two evaluators disagree there; docs/evaluators.md); "
            "each row above is the best of the other runs: "
            + "; ".join(
                f"{r.label}, {r.layout}, {'Eq. 15' if r.constraints == 'paper' else 'no constraints'}, "
                f"seed {int(r.seed)} ({r.config}): {r.exact:.7g} exact, {r.grid:.7g} on the grid"
                for r in rej.sort_values(["layout", "constraints", "label", "seed"]).itertuples()
            )
        )
    return Table("The positive-real bound on a second evaluator", cols, rows, notes)

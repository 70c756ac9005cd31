"""The published positive-real bound on a second evaluator (SEARCH.md's "Is the bound's value
right?" and REPRODUCTION.md's line about it).

Known answers: the dense grid reproduces the exact objective of a smooth car (the paper's bridge (a) with
Table 2's values) to its discretisation error, and a car against itself to rounding; on the committed
results every published bound agrees with the grid except the series Eq. 15 network rows that the
exact route puts below the passive plateau (README, "Known defects" (4)), which the grid puts on it.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from suspbench.report.bound_check import GRID_TOL, verdict
from tests.report_fixtures import BOUND_RESULTS

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    ("exact_f", "grid_f", "expected"),
    [
        (5.0, 5.0, "agree"),
        (5.712926, 5.712926 + 0.9 * GRID_TOL, "agree"),
        (5.712926, 5.712926 - 0.9 * GRID_TOL, "agree"),
        (4.999916, 5.0, "exact route 8.4e-05 too low"),
        (5.0, 4.9, "exact route 0.1 too high"),
        (math.nan, 5.0, "not finite"),
        (5.0, math.inf, "not finite"),
    ],
)
def test_verdict(exact_f, grid_f, expected):
    assert verdict(exact_f, grid_f) == expected


def test_the_dense_grid_objective_is_the_exact_one_on_a_smooth_car():
    """Bridge (a) with Table 2's values, on the paper's optimisation road: the two routes agree within
    GRID_TOL on Eq. 13 and term by term on Eq. 15's sign (its violation, 0 when every term holds)."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import load_config
    from suspbench.optimise.objective import PAPER_TERMS, dense_grid_objective
    from suspbench.physics import exact

    exp = build_experiment(load_config(ROOT / "configs" / "bridge_a.yaml"))
    ex, ref = exact.rms(exp.car, exp.road), exact.rms(exp.passive, exp.road)
    ratios = {t: float(ex[t][0] / ref[t][0]) for t in PAPER_TERMS}
    f_exact = sum(ratios.values())
    v_exact = sum(max(0.0, r - 1.0 - 1e-9) for r in ratios.values())
    f_grid, v_grid = dense_grid_objective(exp.car, exp.passive, exp.road)
    assert abs(f_grid - f_exact) < GRID_TOL, (f_grid, f_exact)
    assert v_exact > 1e-3  # Table 2's values worsen the rear working space (REPRODUCTION.md)
    assert abs(v_grid - v_exact) < GRID_TOL
    f_none, v_none = dense_grid_objective(exp.car, exp.passive, exp.road, constraints="none")
    assert f_none == f_grid and v_none == 0.0
    f_self, v_self = dense_grid_objective(exp.car, exp.car, exp.road, {"body_acc": 2.0, "sws_rr": 1.0})
    assert f_self == pytest.approx(3.0, abs=1e-12) and v_self == 0.0


@pytest.mark.skipif(
    not (ROOT / "results" / "search" / "jobs.parquet").exists(), reason="results/search not committed"
)
def test_the_committed_bounds_on_the_grid():
    """Every bound run is evaluated again on the dense grid (``with_bound(verify=True)``). The grid
    rejects none (none lies more than GRID_TOL above its exact value): the exact evaluator sends the
    sets it cannot vouch for to its own grid, so no run of the study sits below the passive plateau
    where a nearly shorted port would put it, and every published value agrees with the grid within
    GRID_TOL. The batched grid values are the one-job route's (dense_grid_objective)."""
    from suspbench.report import ranking, results
    from suspbench.report.bound_check import bound_grid_frame, rejected_runs
    from suspbench.report.search import with_bound

    res = results.load_results(results.route_path(ROOT / "results" / "search", "pso"))
    bound = [ROOT / "results" / d for d in BOUND_RESULTS if (ROOT / "results" / d / "jobs.parquet").exists()]
    res = with_bound(res, bound, verify=True)
    frame = ranking.ranking_frame(res)
    df = bound_grid_frame(res, frame)
    assert len(df) >= 28 and set(df["level"]) == {"network", "strut_spring"}
    assert (df["verdict"] == "agree").all() and (df["difference"].abs() <= GRID_TOL).all()
    assert len(rejected_runs(res)) == 0
    jobs = ranking.job_frame(res)
    jobs = jobs[jobs["kind"] == "pr_bound"].drop_duplicates("job_id")
    assert not ranking.grid_rejected(jobs).any()
    # no network-level run in series under Eq. 15 lies below the passive car (f = 5), by either route
    plateau = jobs[(jobs["layout"] == "series") & (jobs["constraints"] == "paper") & jobs["feasible"]]
    assert len(plateau) >= 15 and (plateau["objective"] >= 5.0 - GRID_TOL).all()
    assert (plateau["grid_objective"] >= 5.0 - GRID_TOL).all()
    for j in list(jobs["job_id"])[::25]:  # the batched route against the one-job route
        f, v = _one_job_grid_objective(res, j)
        row = jobs[jobs["job_id"] == j].iloc[0]
        assert abs(f - row["grid_objective"]) < 1e-9 and abs(v - row["grid_violation"]) < 1e-9, j
    # no published network bound beats passive under Eq. 15 on the grid; without constraints in series
    # the bound does (4.99511), and the whole strut does in both
    net_paper = df[(df["level"] == "network") & (df["constraints"] == "paper")]
    assert not net_paper["beats_passive_grid"].any()
    assert df[(df["level"] == "network") & (df["layout"] == "series") & (df["constraints"] == "none")][
        "beats_passive_grid"
    ].any()


def _one_job_grid_objective(res, job_id: str) -> tuple[float, float]:
    """One committed job's optimum, rebuilt alone from its config and values, on the dense grid."""
    import json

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


@pytest.mark.skipif(not (ROOT / "results" / "bound" / "jobs.parquet").exists(), reason="no results/bound")
def test_a_repeated_grid_check_is_recalled_with_the_same_numbers_and_a_changed_value_is_not(monkeypatch):
    """The second with_grid of the same runs evaluates nothing and gives the same frame, bit for bit;
    the same runs with one value changed are evaluated again."""
    import pandas as pd

    from suspbench.optimise import objective
    from suspbench.report import memo, results
    from suspbench.report.bound_check import with_grid

    memo.clear()
    res = results.load_results(ROOT / "results" / "bound")
    ids = list(res.done["job_id"][:3])
    calls = []
    real = objective.dense_grid_ratios
    monkeypatch.setattr(objective, "dense_grid_ratios", lambda *a: calls.append(1) or real(*a))
    first = with_grid(res, ids)
    n = len(calls)
    again = with_grid(res, ids)
    assert n >= 1 and len(calls) == n
    pd.testing.assert_frame_equal(first, again, check_exact=True)
    params = res.parameters.copy()
    row = params.index[(params["job_id"] == ids[0]) & (params["element"] == "g")][0]  # the family's gain
    params.loc[row, "value"] *= 1.5
    changed = with_grid(results.Results(res.path, res.jobs, res.metrics, params, res.history), ids)
    assert len(calls) > n
    assert changed["grid_objective"].iloc[0] != first["grid_objective"].iloc[0]
    assert list(changed["grid_objective"].iloc[1:]) == list(first["grid_objective"].iloc[1:])

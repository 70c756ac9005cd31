"""The positive-real bound study (configs/bound.yaml -> results/bound) and its seeds.

``report.bound.bound_seed_table`` lines up each bound's runs from different seeds; its verdict must follow
the spread (reached within SEED_TOL, not reached beyond it, and never "reached" when only some seeds are
feasible). Built on the first seed's jobs of the committed results/bound, with copies of its strut jobs
under other seeds and known changes to their objectives. Then the committed study itself: every run
re-evaluated by the exact evaluator and by the dense grid (a second evaluator), the bound never rising
with the degree (the nested ladder), the degree-1 strut bound equal to the tuned damper of the structure
search (a second route: the passive layout with c_r tuned), and every published row reached by two
independent runs.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from suspbench.report import ranking, results
from suspbench.report.bound import SEED_TOL, bound_seed_table

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "results" / "bound"
SEARCH = ROOT / "results" / "search"

pytestmark = pytest.mark.skipif(not (STUDY / "jobs.parquet").exists(), reason="results/bound not committed")


def _first_seed() -> results.Results:
    """The committed study's first route in its first pass: one run per row, from seed 0."""
    res = results.load_results(STUDY)
    jobs = res.jobs
    ids = jobs.loc[(jobs["route"] == "seed0") & (jobs["round"] == 0), "job_id"]
    return results.filter_jobs(res, set(ids))


def _with_seed(res: results.Results, seed: int, shift: dict[int, float], infeasible: int | None = None):
    """``res`` plus copies of its strut-bound jobs under ``seed``, objective shifted per degree."""
    jobs = res.jobs
    strut = jobs[jobs["family"] == "positive_real_strut"].copy()
    strut["job_id"] = strut["job_id"] + f"-s{seed}"
    strut["seed"] = seed
    strut["objective"] = strut["objective"] + strut["pr_degree"].map(lambda d: shift.get(int(d), 0.0))
    if infeasible is not None:
        strut.loc[strut["pr_degree"] == infeasible, "feasible"] = False
    return replace(res, jobs=pd.concat([jobs, strut], ignore_index=True))


RESTARTS, PER_SEED, SPREAD, GAP, AT_BEST, REACHED = 4, 5, 7, 8, 9, 10  # columns of bound_seed_table


def _rows(table):
    return {(r[0], r[3]): r for r in table.rows}


def _restarts(row) -> int:
    """The restarts of a row's budget label ("PSO: 8 restarts + nested searches (...)")."""
    return int(row[RESTARTS].split(": ", 1)[1].split()[0])


def test_one_seed_gives_no_table():
    assert bound_seed_table(_first_seed()) is None


def test_verdict_follows_the_spread():
    res = _with_seed(_first_seed(), 1, {1: 0.0, 2: 0.3 * SEED_TOL, 3: 3 * SEED_TOL}, infeasible=4)
    t = bound_seed_table(res)
    rows = _rows(t)
    lab = ranking.bound_label("strut_spring", 2)
    assert rows[(lab, "Eq. 15")][REACHED] == "yes"
    assert rows[(lab, "Eq. 15")][SPREAD] == pytest.approx(0.3 * SEED_TOL, rel=1e-6)
    assert rows[(lab, "Eq. 15")][AT_BEST] == "2 of 2"
    three = rows[(ranking.bound_label("strut_spring", 3), "none")]
    assert three[REACHED] == "no" and three[AT_BEST] == "1 of 2"  # seed 1 lies 3 SEED_TOL above seed 0
    four = rows[(ranking.bound_label("strut_spring", 4), "Eq. 15")]
    assert four[REACHED] == "no" and np.isinf(four[SPREAD])  # feasible from one seed only: never "reached"
    assert four[AT_BEST] == "1 of 2"  # the one feasible seed is the best; the infeasible one is not counted
    assert (
        all(r[1] == "whole strut" for r in t.rows) and len(t.rows) == 8
    )  # the 8 strut jobs, not the 20 network ones


def test_each_budget_is_a_row_of_its_own():
    """Runs at another number of restarts (the study's recheck rounds) are not mixed with the bound's
    own budget: the same bound from two seeds at 24 restarts is a second row, judged on its own seeds."""
    base = _first_seed()
    res = _with_seed(base, 1, {3: 5 * SEED_TOL})  # at 8 restarts seed 1 misses degree 3 ...
    strut = base.jobs[base.jobs["family"] == "positive_real_strut"]
    at24 = [strut.assign(job_id=strut["job_id"] + f"-r24s{sd}", seed=sd, restarts=24) for sd in (0, 1)]
    jobs = pd.concat([res.jobs, *at24], ignore_index=True)  # ... at 24 both seeds end at seed 0's value
    t = bound_seed_table(replace(res, jobs=jobs))
    lab = ranking.bound_label("strut_spring", 3)
    rows = [r for r in t.rows if r[0] == lab and r[3] == "none"]
    by_budget = {_restarts(r): r for r in rows}
    assert sorted(by_budget) == [8, 24]
    assert by_budget[8][REACHED] == "no" and by_budget[8][AT_BEST] == "1 of 2"
    assert by_budget[24][REACHED] == "yes" and by_budget[24][AT_BEST] == "2 of 2"


def test_seeds_that_agree_above_the_bound_have_not_reached_it():
    """A row whose seeds agree (spread 0) on a value that another route beats by more than SEED_TOL is
    not "reached": at 8 restarts both seeds end on seed 0's value, at 24 restarts both end 5 SEED_TOL
    lower; the 8-restart row says so and gives the gap, the 24-restart row is the bound (gap 0)."""
    base = _first_seed()
    res = _with_seed(base, 1, {})
    strut = base.jobs[base.jobs["family"] == "positive_real_strut"]
    at24 = [
        strut.assign(
            job_id=strut["job_id"] + f"-r24s{sd}",
            seed=sd,
            restarts=24,
            objective=strut["objective"] - 5 * SEED_TOL,
        )
        for sd in (0, 1)
    ]
    t = bound_seed_table(replace(res, jobs=pd.concat([res.jobs, *at24], ignore_index=True)))
    lab = ranking.bound_label("strut_spring", 3)
    by_budget = {_restarts(r): r for r in t.rows if r[0] == lab and r[3] == "none"}
    eight, many = by_budget[8], by_budget[24]
    assert eight[SPREAD] == 0.0 and eight[GAP] == pytest.approx(5 * SEED_TOL, rel=1e-9)
    assert eight[REACHED].startswith("no") and eight[AT_BEST] == "2 of 2"
    assert many[GAP] == 0.0 and many[REACHED] == "yes"
    infeasible = [r for r in t.rows if r[5].count("(infeasible)") == r[5].count(":")]
    assert all(np.isnan(r[GAP]) for r in infeasible)  # no feasible run: no bound to compare with


def test_a_multistart_run_is_a_row_of_its_own():
    """The referee's runs of a bound (multistart local search) are judged apart from PSO's,
    under a label that names the method and its budget."""
    import json

    base = _first_seed()
    strut = base.jobs[base.jobs["family"] == "positive_real_strut"]

    def as_multistart(cfg_json: str, nested: bool, starts: int) -> str:
        cfg = json.loads(cfg_json)
        ms = {"samples": 2048, "starts": starts}
        cfg["optimise"].update(method="multistart", restarts=1, multistart=ms, nested=nested)
        cfg["optimise"]["nested_searches"] = []  # the label then names the method and budget alone
        return json.dumps(cfg)

    ms = [
        strut.assign(
            job_id=strut["job_id"] + f"-ms{sd}-{nested}",
            seed=sd,
            restarts=1,
            config_json=strut["config_json"].map(lambda c, n=nested, k=starts: as_multistart(c, n, k)),
        )
        for sd in (0, 1)
        for nested, starts in ((True, 16), (False, 64))
    ]
    t = bound_seed_table(replace(base, jobs=pd.concat([base.jobs, *ms], ignore_index=True)))
    labels = [r[RESTARTS] for r in t.rows]
    # seed 0 of PSO alone is not a table row; each multistart budget is one, the ladder's first
    assert set(labels) == {
        "multistart: 2048 points, 16 searches",
        "multistart: 2048 points, 64 searches (top degree only)",
    }
    assert labels[:2] == [
        "multistart: 2048 points, 16 searches",
        "multistart: 2048 points, 64 searches (top degree only)",
    ]
    assert all(r[PER_SEED].count(":") == 2 for r in t.rows)


# ------------------------------------------------------------------------- the committed study itself
TERMS = ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")


@pytest.fixture(scope="module")
def study():
    from suspbench.report.bound import bound_frame

    res = results.load_results(STUDY)
    return res, bound_frame(res)


def _published(jobs: pd.DataFrame) -> pd.DataFrame:
    """The bound of each row: its best feasible run that the dense grid does not reject."""
    ok = jobs[jobs["feasible"].astype(bool) & ~jobs["rejected"].astype(bool)]
    keys = ["pr_level", "layout", "b", "constraints", "pr_degree"]
    return ok.sort_values("objective").drop_duplicates(keys).set_index(keys)["objective"].sort_index()


def test_every_committed_run_reevaluates_by_both_evaluators(study):
    """Each run of every route and round, rebuilt from its committed config and values: the exact
    evaluator gives the committed objective (it is batch-independent: 1e-9; a member it sends to the
    dense grid, 2e-6), Eq. 15 holds term by term where it was imposed and met, and the dense grid (which
    shares no realisation, modal sum or Lyapunov solve with it) agrees within GRID_TOL, except where it
    puts the optimum higher: such a run is rejected and no row publishes it."""
    import json

    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config
    from suspbench.physics import exact
    from suspbench.report.bound_check import GRID_TOL

    res, jobs = study
    values = {}
    for r in res.parameters.itertuples():
        values.setdefault(r.job_id, {})[str(r.element)] = float(r.value)
    cfgs = dict(zip(res.jobs["job_id"], res.jobs["config_json"], strict=True))
    for r in jobs.itertuples():
        cfg = Config.model_validate(json.loads(cfgs[r.job_id]))
        exp = build_experiment(cfg)
        family = exp.car.struts[exp.car.tuned[0]].family
        car = exp.car.with_values({n: values[r.job_id][n] for n in family.names})
        out, ref = exact.rms(car, exp.road), exact.rms(exp.passive, exp.road)
        ratios = np.array([float(out[t][0] / ref[t][0]) for t in TERMS])
        routed = exact._variances_flagged(car, exp.road)[1][0] == exact.DENSE_GRID
        assert abs(ratios.sum() - r.objective) < (2e-6 if routed else 1e-9), (r.job_id, ratios.sum())
        if cfg.optimise.constraints == "paper" and r.feasible:
            assert np.all(ratios <= 1 + 1e-8), (r.job_id, ratios - 1)
        assert r.rejected or abs(r.grid_objective - r.objective) <= GRID_TOL or r.grid_objective < r.objective
    assert len(jobs) >= 84 and jobs["rejected"].sum() <= len(jobs) // 10


def test_the_bound_never_rises_with_the_degree(study):
    """The nested ladder: degree n starts from the degree n - 1 optimum, so the published bound of a row
    never lies above the one a degree lower (feasible rows, every level and layout)."""
    bound = _published(study[1])
    n = 0
    for (level, layout, b, cons, deg), f in bound.items():
        lower = (level, layout, b, cons, deg - 1)
        if lower in bound.index:
            assert f <= bound[lower] + 1e-9, (lower, bound[lower], f)
            n += 1
    assert n >= 10


@pytest.mark.skipif(not (SEARCH / "jobs.parquet").exists(), reason="results/search not committed")
def test_the_degree1_strut_bound_is_the_tuned_damper_of_the_search(study):
    """Two routes to one number: the whole-strut family of degree 1 with k_r kept (k_r/s + c, c free) and
    the structure search's best passive strut (the passive layout with c_r tuned in 0.1-10 kN*s/m, its
    own PSO): without constraints they agree within 1e-6; under Eq. 15 both are the passive plateau."""
    bound = _published(study[1])
    frame = ranking.ranking_frame(results.load_results(SEARCH))
    dampers = frame[(frame["kind"] == "damper") & (frame["b"] == 308.0)]
    for cons, expected in (("none", None), ("paper", 5.0)):
        row = bound.xs(("strut_spring", cons, 1), level=["pr_level", "constraints", "pr_degree"])
        f = float(row.iloc[0])
        tuned = float(dampers[dampers["constraints"] == cons]["objective"].min())
        assert abs(f - tuned) < 1e-6, (cons, f, tuned)
        if expected is not None:
            assert abs(f - expected) < 1e-6


def test_every_published_row_is_reached_by_two_runs(study):
    """A bound is published where two independent runs reach it: for every feasible row, at least two
    runs of the study (different seeds, or a seed and the referee) end within the study's confirm
    tolerance (1e-4) of the published value, and no rejected run is published."""
    from suspbench.report.bound import AT_BOUND

    jobs = study[1]
    bound = _published(jobs)
    keys = ["pr_level", "layout", "b", "constraints", "pr_degree"]
    ok = jobs[jobs["feasible"].astype(bool) & ~jobs["rejected"].astype(bool)]
    for key, g in ok.groupby(keys):
        at = g[g["objective"] <= bound[key] + AT_BOUND[0]]
        assert at[["route", "seed"]].drop_duplicates().shape[0] >= 2, (key, g["objective"].tolist())

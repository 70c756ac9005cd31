"""The positive-real bound from several seeds, and every committed bound run re-evaluated.

``report.search.bound_seed_table`` lines up each bound's runs from different seeds; its verdict must follow
the spread (reached within SEED_TOL, not reached beyond it, and never "reached" when only some seeds are
feasible). Built on the first seed of the committed results/bound with copies of its strut jobs under
other seeds and known changes to their objectives. Then every committed run, rebuilt from its config and
values, gives its committed objective again, and the dense frequency grid (a second evaluator) agrees.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from suspbench.optimise.job import NESTED_VIOLATION_FLOOR
from suspbench.optimise.objective import FEAS_TOL
from suspbench.report import ranking, results
from suspbench.report.search import SEED_TOL, _budget, bound_seed_table

ROOT = Path(__file__).resolve().parents[1]
BOUND = ROOT / "results" / "bound"
TERMS = ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")

pytestmark = pytest.mark.skipif(not (BOUND / "jobs.parquet").exists(), reason="results/bound not committed")


@pytest.fixture(scope="module")
def committed():
    return results.load_results(BOUND)


@pytest.fixture(scope="module")
def one_seed(committed):
    """The study's first pass from seed 0 alone: one run per row, as a single-seed bound would be."""
    ids = set(
        committed.jobs.loc[(committed.jobs["route"] == "seed0") & (committed.jobs["round"] == 0), "job_id"]
    )
    keep = lambda t: t[t["job_id"].isin(ids)] if "job_id" in t else t  # noqa: E731
    return results.Results(
        committed.path,
        keep(committed.jobs),
        keep(committed.metrics),
        keep(committed.parameters),
        committed.history,
    )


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


def _label(res: results.Results, restarts: int | None = None) -> str:
    """The budget label of the strut runs of ``res`` (at ``restarts`` restarts)."""
    job = ranking.job_frame(res)
    job = job[(job["kind"] == "pr_bound") & job["pr_level"].str.startswith("strut")].iloc[0].copy()
    if restarts is not None:
        job["restarts"] = restarts
    return _budget(job)


def test_one_seed_gives_no_table(one_seed):
    assert bound_seed_table(one_seed) is None


def test_verdict_follows_the_spread(one_seed):
    res = _with_seed(one_seed, 1, {1: 0.0, 2: 0.3 * SEED_TOL, 3: 3 * SEED_TOL}, infeasible=4)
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
    assert all(r[1] == "whole strut" for r in t.rows) and len(t.rows) == 8  # the 8 strut rows, not the 20


def test_each_budget_is_a_row_of_its_own(one_seed):
    """Runs at another number of restarts are not mixed with the first pass's budget: the same bound
    from two seeds at 24 restarts is a second row, judged on its own seeds."""
    res = _with_seed(one_seed, 1, {3: 5 * SEED_TOL})  # at 8 restarts seed 1 misses degree 3 ...
    strut = one_seed.jobs[one_seed.jobs["family"] == "positive_real_strut"]
    at24 = [strut.assign(job_id=strut["job_id"] + f"-r24s{sd}", seed=sd, restarts=24) for sd in (0, 1)]
    jobs = pd.concat([res.jobs, *at24], ignore_index=True)  # ... at 24 both seeds end at seed 0's value
    t = bound_seed_table(replace(res, jobs=jobs))
    lab = ranking.bound_label("strut_spring", 3)
    by_budget = {r[RESTARTS]: r for r in t.rows if r[0] == lab and r[3] == "none"}
    eight, many = _label(one_seed), _label(one_seed, 24)
    assert sorted(by_budget) == sorted([eight, many])
    assert by_budget[eight][REACHED] == "no" and by_budget[eight][AT_BEST] == "1 of 2"
    assert by_budget[many][REACHED] == "yes" and by_budget[many][AT_BEST] == "2 of 2"


def test_seeds_that_agree_above_the_bound_have_not_reached_it(one_seed):
    """A row whose seeds agree (spread 0) on a value that another route beats by more than SEED_TOL is
    not "reached": at 8 restarts both seeds end on seed 0's value, at 24 restarts both end 5 SEED_TOL
    lower; the 8-restart row says so and gives the gap, the 24-restart row is the bound (gap 0)."""
    res = _with_seed(one_seed, 1, {})
    strut = one_seed.jobs[one_seed.jobs["family"] == "positive_real_strut"]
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
    by_budget = {r[RESTARTS]: r for r in t.rows if r[0] == lab and r[3] == "none"}
    eight, many = by_budget[_label(one_seed)], by_budget[_label(one_seed, 24)]
    assert eight[SPREAD] == 0.0 and eight[GAP] == pytest.approx(5 * SEED_TOL, rel=1e-9)
    assert eight[REACHED].startswith("no") and eight[AT_BEST] == "2 of 2"
    assert many[GAP] == 0.0 and many[REACHED] == "yes"
    infeasible = [r for r in t.rows if r[5].count("(infeasible)") == r[5].count(":")]
    assert all(np.isnan(r[GAP]) for r in infeasible)  # no feasible run: no bound to compare with


def test_a_multistart_run_is_a_row_of_its_own(one_seed):
    """The referee's runs of a bound (multistart local search) are judged apart from PSO's, under a
    label that names the method and its budget."""
    strut = one_seed.jobs[one_seed.jobs["family"] == "positive_real_strut"]

    def as_multistart(cfg_json: str, nested: bool, starts: int) -> str:
        cfg = json.loads(cfg_json)
        ms = {"samples": 2048, "starts": starts}
        cfg["optimise"].update(method="multistart", restarts=1, multistart=ms, nested=nested)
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
    t = bound_seed_table(replace(one_seed, jobs=pd.concat([one_seed.jobs, *ms], ignore_index=True)))
    labels = [r[RESTARTS] for r in t.rows]
    # seed 0 of PSO alone is not a table row; each multistart budget is one, the ladder's first
    assert [lab.split(" + ")[0] for lab in labels[:2]] == [
        "multistart: 2048 points, 16 searches",
        "multistart: 2048 points, 64 searches",
    ]
    assert labels[1].endswith("(top degree only)") and not labels[0].endswith("(top degree only)")
    assert len(set(labels)) == 2 and all(r[PER_SEED].count(":") == 2 for r in t.rows)


# --------------------------------------------------------------------------- every run re-evaluated


def _cars(res: results.Results, family: str):
    """(job row, config, experiment, optimised car) of each committed bound run of ``family``."""
    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config

    for r in res.done[res.done["family"] == family].itertuples():
        cfg = Config.model_validate(json.loads(r.config_json))
        exp = build_experiment(cfg)
        p = res.parameters[res.parameters["job_id"] == r.job_id]
        yield r, cfg, exp, exp.car.with_values({str(x.element): float(x.value) for x in p.itertuples()})


def _ratios(car, exp) -> np.ndarray:
    from suspbench.physics import exact

    got, ref = exact.rms(car, exp.road), exact.rms(exp.passive, exp.road)
    return np.array([float(got[t][0] / ref[t][0]) for t in TERMS])


@pytest.mark.parametrize("family", ["positive_real_strut", "positive_real"])
def test_every_committed_bound_run_gives_its_objective_again(committed, family):
    """Each run, rebuilt from its committed config and values alone: the exact evaluator gives the
    committed objective (each set is solved on its own, so alone and inside its swarm's batch are the
    same), and Eq. 15 holds term by term where it was imposed."""
    n = 0
    for r, cfg, exp, car in _cars(committed, family):
        ratios = _ratios(car, exp)
        assert abs(ratios.sum() - r.objective) < 1e-9, (r.job_id, ratios.sum(), r.objective)
        if cfg.optimise.constraints == "paper" and r.feasible:
            # feasible within the optimiser's tolerance on each term (objective.FEAS_TOL), and the nested
            # search's floor on their sum (optimise.job.NESTED_VIOLATION_FLOOR)
            excess = np.maximum(0.0, ratios - 1.0 - FEAS_TOL).sum()
            assert excess <= NESTED_VIOLATION_FLOOR * (1 + 1e-6), (r.job_id, ratios - 1)
        n += 1
    assert n >= (24 if family == "positive_real_strut" else 60)


def test_every_strut_optimum_is_solved_by_the_modal_sum_and_confirmed_by_the_frequency_grid(committed):
    """The whole-strut optima sit where the modal sum vouches for itself (no near short, no realisation
    losing digits), and the frequency-grid evaluator, an independent route, agrees within its
    discretisation error."""
    from suspbench.physics import exact, spectral
    from suspbench.report.bound import bound_frame

    frame = bound_frame(committed)
    rejected = set(frame.loc[frame["rejected"].astype(bool), "job_id"])
    for r, _cfg, exp, car in _cars(committed, "positive_real_strut"):
        if r.job_id in rejected:  # the report leaves these out (test_bound_results checks why)
            continue
        grid = spectral.rms_ratio(car, exp.passive, exp.road)
        ratios_grid = np.array([float(grid[t][0]) for t in TERMS])
        assert np.max(np.abs(ratios_grid - _ratios(car, exp))) < 2e-4, r.job_id
        assert exact._variances_flagged(car, exp.road)[1][0] == exact.MODAL, r.job_id


def test_a_rejected_run_that_breaks_eq15_on_the_grid_counts_as_infeasible(one_seed):
    """A run whose exact value the dense grid rejects counts with the grid's value and the grid's
    Eq. 15: an optimum that the exact route found feasible but that breaks a term on the grid is no
    candidate for the row's best (it would otherwise look better than the bound)."""
    res = _with_seed(one_seed, 1, {})
    jobs = res.jobs.copy()
    jobs["grid_objective"], jobs["grid_violation"] = jobs["objective"], 0.0
    row = (
        (jobs["family"] == "positive_real_strut")
        & (jobs["pr_degree"] == 4)
        & jobs["job_id"].str.endswith("-s1")
    )
    row &= jobs["config_json"].map(lambda c: json.loads(c)["optimise"]["constraints"] == "paper")
    assert row.sum() == 1
    true_f = float(jobs.loc[row, "objective"].iloc[0])
    jobs.loc[row, "objective"] = true_f - 0.08  # the exact route fooled ...
    jobs.loc[row, "grid_objective"] = true_f - 0.03  # ... and the grid's value, lower than the bound,
    jobs.loc[row, "grid_violation"] = 0.0159  # breaks Eq. 15 on the grid
    t = bound_seed_table(replace(res, jobs=jobs))
    four = _rows(t)[(ranking.bound_label("strut_spring", 4), "Eq. 15")]
    assert "(infeasible) (grid; exact route" in four[PER_SEED]
    assert four[6] == pytest.approx(true_f) and four[AT_BEST] == "1 of 2"  # the best is seed 0's run

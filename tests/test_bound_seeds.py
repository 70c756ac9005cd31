"""The positive-real bound from several seeds (issue 10: "with several seeds, the bound is reached reliably").

``report.search.bound_seed_table`` lines up each bound's runs from different seeds; its verdict must follow
the spread (reached within SEED_TOL, not reached beyond it, and never "reached" when only some seeds are
feasible). Built on the committed results/pr_bound with copies of its strut jobs under other seeds and
known changes to their objectives.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from suspbench.report import ranking, results
from suspbench.report.search import SEED_TOL, bound_seed_table

ROOT = Path(__file__).resolve().parents[1]
BOUND = ROOT / "results" / "pr_bound"
SEEDS = ROOT / "results" / "pr_bound_seeds"

pytestmark = pytest.mark.skipif(
    not (BOUND / "jobs.parquet").exists(), reason="results/pr_bound not committed"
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


def _rows(table):
    return {(r[0], r[3]): r for r in table.rows}


def test_one_seed_gives_no_table():
    assert bound_seed_table(results.load_results(BOUND)) is None


def test_verdict_follows_the_spread():
    res = _with_seed(
        results.load_results(BOUND), 1, {1: 0.0, 2: 0.3 * SEED_TOL, 3: 3 * SEED_TOL}, infeasible=4
    )
    t = bound_seed_table(res)
    rows = _rows(t)
    lab = ranking.bound_label("strut_spring", 2)
    assert rows[(lab, "Eq. 15")][-1] == "yes"
    assert rows[(lab, "Eq. 15")][-2] == pytest.approx(0.3 * SEED_TOL, rel=1e-6)
    assert rows[(ranking.bound_label("strut_spring", 3), "none")][-1] == "no"
    four = rows[(ranking.bound_label("strut_spring", 4), "Eq. 15")]
    assert four[-1] == "no" and np.isinf(four[-2])  # feasible from one seed only: never "reached"
    assert (
        all(r[1] == "whole strut" for r in t.rows) and len(t.rows) == 8
    )  # the 8 strut jobs, not the 20 network ones


@pytest.mark.skipif(not (SEEDS / "jobs.parquet").exists(), reason="results/pr_bound_seeds not committed")
def test_committed_seed_runs_are_the_strut_bound_jobs_of_other_seeds():
    """Each seed run is the strut job of results/pr_bound under another seed: same family, degree and
    constraints, and the table covers all 8 strut bounds with three seeds each."""
    from suspbench.report.search import with_bound

    res = with_bound(results.load_results(BOUND), [SEEDS])
    t = bound_seed_table(res)
    assert t is not None and len(t.rows) == 8
    for r in t.rows:
        assert r[4].count(":") == 3, r  # seeds 0, 1, 2
        spread_ok = r[-2] <= SEED_TOL
        assert (r[-1] == "yes") == spread_ok

"""The positive-real bound from several seeds (issue 10: "with several seeds, the bound is reached reliably").

``report.search.bound_seed_table`` lines up each bound's runs from different seeds; its verdict must follow
the spread (reached within SEED_TOL, not reached beyond it, and never "reached" when only some seeds are
feasible). Built on the committed results/pr_bound with copies of its strut jobs under other seeds and
known changes to their objectives.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from suspbench.report import ranking, results
from suspbench.report.search import SEED_TOL, bound_seed_table
from tests.report_fixtures import BOUND_RESULTS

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


RESTARTS, PER_SEED, SPREAD, GAP, AT_BEST, REACHED = 4, 5, 7, 8, 9, 10  # columns of bound_seed_table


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


@pytest.mark.skipif(not (SEEDS / "jobs.parquet").exists(), reason="results/pr_bound_seeds not committed")
def test_committed_seed_runs_are_the_strut_bound_jobs_of_other_seeds():
    """Each seed run is the strut job of results/pr_bound under another seed: same family, degree and
    constraints, and the table covers all 8 strut bounds with five seeds each."""
    from suspbench.report.search import with_bound

    res = with_bound(results.load_results(BOUND), [SEEDS])
    t = bound_seed_table(res)
    assert t is not None and len(t.rows) == 8
    for r in t.rows:
        assert r[PER_SEED].count(":") == 5, r  # seeds 0 to 4
        assert r[RESTARTS] == "PSO: 8 restarts"  # the bound's own budget
        spread_ok = r[SPREAD] <= SEED_TOL
        assert (r[REACHED] == "yes") == (spread_ok and not r[GAP] > SEED_TOL)
        assert (r[AT_BEST] == "5 of 5") == spread_ok


def test_each_budget_is_a_row_of_its_own():
    """Runs at another number of restarts (configs/pr_bound_budget.yaml) are not mixed with the bound's
    own budget: the same bound from two seeds at 24 restarts is a second row, judged on its own seeds."""
    base = results.load_results(BOUND)
    res = _with_seed(base, 1, {3: 5 * SEED_TOL})  # at 8 restarts seed 1 misses degree 3 ...
    strut = base.jobs[base.jobs["family"] == "positive_real_strut"]
    at24 = [strut.assign(job_id=strut["job_id"] + f"-r24s{sd}", seed=sd, restarts=24) for sd in (0, 1)]
    jobs = pd.concat([res.jobs, *at24], ignore_index=True)  # ... at 24 both seeds end at seed 0's value
    t = bound_seed_table(replace(res, jobs=jobs))
    lab = ranking.bound_label("strut_spring", 3)
    rows = [r for r in t.rows if r[0] == lab and r[3] == "none"]
    by_budget = {r[RESTARTS]: r for r in rows}
    assert sorted(by_budget) == ["PSO: 24 restarts", "PSO: 8 restarts"]
    assert by_budget["PSO: 8 restarts"][REACHED] == "no" and by_budget["PSO: 8 restarts"][AT_BEST] == "1 of 2"
    assert (
        by_budget["PSO: 24 restarts"][REACHED] == "yes" and by_budget["PSO: 24 restarts"][AT_BEST] == "2 of 2"
    )


def test_seeds_that_agree_above_the_bound_have_not_reached_it():
    """A row whose seeds agree (spread 0) on a value that another route beats by more than SEED_TOL is
    not "reached": at 8 restarts both seeds end on seed 0's value, at 24 restarts both end 5 SEED_TOL
    lower; the 8-restart row says so and gives the gap, the 24-restart row is the bound (gap 0)."""
    base = results.load_results(BOUND)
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
    by_budget = {r[RESTARTS]: r for r in t.rows if r[0] == lab and r[3] == "none"}
    eight, many = by_budget["PSO: 8 restarts"], by_budget["PSO: 24 restarts"]
    assert eight[SPREAD] == 0.0 and eight[GAP] == pytest.approx(5 * SEED_TOL, rel=1e-9)
    assert eight[REACHED].startswith("no") and eight[AT_BEST] == "2 of 2"
    assert many[GAP] == 0.0 and many[REACHED] == "yes"
    infeasible = [r for r in t.rows if r[5].count("(infeasible)") == r[5].count(":")]
    assert all(np.isnan(r[GAP]) for r in infeasible)  # no feasible run: no bound to compare with


BOUND_RUNS = [ROOT / "results" / d for d in BOUND_RESULTS]  # results/pr_bound and every other bound run


def _committed_bound_cars(family: str):
    """(results dir, job row, config, experiment, optimised car) of each committed bound run of ``family``."""
    import json

    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config

    for d in (p for p in BOUND_RUNS if (p / "jobs.parquet").exists()):
        res = results.load_results(d)
        for r in res.done[res.done["family"] == family].itertuples():
            cfg = Config.model_validate(json.loads(r.config_json))
            exp = build_experiment(cfg)
            p = res.parameters[res.parameters["job_id"] == r.job_id]
            car = exp.car.with_values({str(x.element): float(x.value) for x in p.itertuples()})
            yield d, r, cfg, exp, car


def test_every_committed_strut_bound_reevaluates_by_both_evaluators():
    """Each strut-bound run (every seed and budget: the published bound is the best of them), rebuilt
    from its committed config and values: the exact evaluator gives the committed objective, Eq. 15 holds
    term by term where it was imposed, and the frequency-grid evaluator (an independent route) agrees
    within its discretisation error."""
    from suspbench.physics import exact, spectral

    terms = ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")
    n = 0
    for d, r, cfg, exp, car in _committed_bound_cars("positive_real_strut"):
        ex, ref = exact.rms(car, exp.road), exact.rms(exp.passive, exp.road)
        ratios = np.array([float(ex[t][0] / ref[t][0]) for t in terms])
        grid = spectral.rms_ratio(car, exp.passive, exp.road)
        ratios_grid = np.array([float(grid[t][0]) for t in terms])
        # the committed runs evaluated each member inside its swarm's batch, with a padded realisation:
        # up to 8.6e-9 off (measured), where the exact evaluator agrees with the independent Lyapunov
        # solve to 5e-10 (tests/test_exact.py's reference)
        assert abs(ratios.sum() - r.objective) < 2e-8, (d.name, r.job_id)
        if cfg.optimise.constraints == "paper":
            # on the active constraint: the committed runs' batch effect (above) moves a ratio by up to
            # 2.8e-9 (measured), so a committed optimum can sit that far past FEAS_TOL (1e-9) here
            assert np.all(ratios <= 1 + 1e-8), (d.name, r.job_id, ratios - 1)
        assert np.max(np.abs(ratios_grid - ratios)) < 2e-4, (d.name, r.job_id)
        # the modal sum vouches for it: no optimum sits where the realisation loses digits or next to
        # a near short (tests/test_exact_guarantees.py)
        assert exact._variances_flagged(car, exp.road)[1][0] == exact.MODAL, (d.name, r.job_id)
        n += 1
    assert n >= 8


def test_a_multistart_run_is_a_row_of_its_own():
    """The second route's runs of a bound (configs/pr_bound_multistart.yaml) are judged apart from PSO's,
    under a label that names the method and its budget."""
    import json

    base = results.load_results(BOUND)
    strut = base.jobs[base.jobs["family"] == "positive_real_strut"]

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


NESTED = ROOT / "results" / "pr_bound_nested"


def _degree4_runs(family: str, degree: int = 4) -> pd.DataFrame:
    """Every committed bound run of ``family`` (``positive_real``: network level; ``positive_real_strut``:
    the strut) and ``degree``: dir, layout, constraints, seed, objective, feasible, job_id."""
    import json

    rows = []
    for d in (p for p in BOUND_RUNS if (p / "jobs.parquet").exists()):
        done = results.load_results(d).done
        for r in done[(done["family"] == family) & (done["pr_degree"] == degree)].itertuples():
            cons = json.loads(r.config_json)["optimise"]["constraints"]
            rows.append((d.name, r.layout, cons, int(r.seed), float(r.objective), bool(r.feasible), r.job_id))
    cols = ["dir", "layout", "constraints", "seed", "objective", "feasible", "job_id"]
    return pd.DataFrame(rows, columns=cols)


@pytest.mark.skipif(not (NESTED / "jobs.parquet").exists(), reason="results/pr_bound_nested not committed")
def test_the_nested_searches_reach_the_degree4_strut_bound_from_every_seed():
    """Issue 10, "with several seeds, the bound is reached reliably": every seed of
    configs/pr_bound_nested.yaml (2 PSO restarts per degree, plus the local searches from the degree-3
    optimum plus an inerter-like branch) ends feasible within SEED_TOL of the best of every committed
    run of its row (degree 4, static spring, with and without Eq. 15), and no committed run (PSO at 8 and
    24 restarts, multistart) is lower than the nested runs' best by more than SEED_TOL."""
    df = _degree4_runs("positive_real_strut")
    df = df[df["layout"] == "positive_real_deg4_spring"]
    for cons in ("paper", "none"):
        cell = df[(df["constraints"] == cons) & df["feasible"]]
        nested = cell[cell["dir"] == NESTED.name]
        assert nested["seed"].nunique() >= 5, cons
        best = cell["objective"].min()
        assert nested["objective"].max() <= best + SEED_TOL, (cons, nested["objective"].tolist(), best)
        assert nested["objective"].min() <= best + SEED_TOL
        others = cell[cell["dir"] != NESTED.name]
        assert (others["objective"] > best + SEED_TOL).any(), cons  # the older routes did miss it


#: Eq. 15 cells whose committed network-bound optima lie below the passive plateau only on the exact
#: route: on the dense grid each of them is the passive car (README, "Known defects" (4)).
PLATEAU_CELLS = {("series", "paper")}
#: How close to the passive plateau (f = 5) the dense grid puts those optima: within 1e-9 for every run of
#: exact and exact-checked; runs of exact-guarded end up to 1.1e-8 below it (measured:
#: configs/pr_bound_network_guarded.yaml seed 4, 8.9e-9; configs/pr_bound_network_seeds_guarded.yaml,
#: degree 3, seed 1, 1.1e-8), where the two evaluators agree to 1e-11: a real, negligible difference
#: from the passive car, 1e4 times below the rankings' tolerance.
PLATEAU_TOL = 1e-7
#: A member the exact evaluator sends to the dense grid gets the grid's RMS, 2e-7 (relative) off the exact
#: one, so its objective against the exact passive reference is up to 9.2e-7 off (measured).
GRID_TOL = 2e-6


def test_every_committed_network_bound_reevaluates_by_the_exact_evaluator():
    """Each network-level bound run (results/pr_bound and the other seeds), rebuilt from its committed
    config and values: the exact evaluator gives the committed objective (no invalid variance; a few
    members on the dense grid), except in the cells where the committed value is the modal sum's
    artefact next to a near short (f up to 8.4e-5 below the passive plateau): there it gives the
    plateau, f = 5 within PLATEAU_TOL, as the dense grid does."""
    from suspbench.physics import exact

    terms = ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")
    from tests.exact_reference import conditioning_tol
    from tests.test_exact import lyapunov_reference

    n = flagged = moved = 0
    for d, r, cfg, exp, car in _committed_bound_cars("positive_real"):
        _, route = exact._variances_flagged(car, exp.road)
        out = exact.rms(car, exp.road)
        ref = exact.rms(exp.passive, exp.road)
        f = sum(float(out[t][0] / ref[t][0]) for t in terms)
        assert np.isfinite(f) and r.objective > 1.0, (d.name, r.job_id)
        if route[0] == exact.DENSE_GRID:  # the grid's value: the passive car at a near short
            assert abs(f - 5.0) < GRID_TOL or abs(f - r.objective) < GRID_TOL, (d.name, r.job_id, f)
            flagged += 1
        elif (r.layout, cfg.optimise.constraints) in PLATEAU_CELLS:  # committed up to 8.4e-5 below 5
            tol = max(PLATEAU_TOL, conditioning_tol(car))
            assert abs(f - 5.0) < tol or abs(f - r.objective) < 1e-8, (d.name, r.job_id, f)
        else:
            # the independent Lyapunov solve (tests/test_exact.py) agrees; the committed value within
            # 1e-8 (its run's batch and padded realisation), or within the dense grid's error where the
            # committed run's realisation check sent it to the grid (measured: 7.8e-6, one member)
            ly, ly_ref = lyapunov_reference(car, exp.road), lyapunov_reference(exp.passive, exp.road)
            f_ly = sum(ly[t] / ly_ref[t] for t in terms)
            assert abs(f - f_ly) < 10 * conditioning_tol(car), (d.name, r.job_id, f, f_ly)
            assert abs(f - r.objective) < 1e-5, (d.name, r.job_id, f, r.objective)
            moved += abs(f - r.objective) >= 1e-8
        n += 1
    assert n >= 20 and 1 <= flagged <= 20 and moved <= 2  # measured: 16 and 1


NETWORK_NESTED = ROOT / "results" / "pr_bound_network_nested"


@pytest.mark.skipif(
    not (NETWORK_NESTED / "jobs.parquet").exists(), reason="results/pr_bound_network_nested not committed"
)
def test_the_degree4_network_bound_under_eq15_is_reached_from_every_seed():
    """Issue 10 at the network level, the paper's conditions (Eq. 15), degree 4: in series, every run of
    every route (PSO at 8 restarts from seeds 0-2; the nested ladder at 2 restarts from seeds 0-4) ends
    feasible within SEED_TOL of the best of them all, and that best is not below the passive plateau by
    more than SEED_TOL (no network of degree <= 4 beats passive under Eq. 15); in parallel no run of any
    route finds a feasible point."""
    df = _degree4_runs("positive_real")
    series = df[(df["layout"] == "series") & (df["constraints"] == "paper")]
    assert series["dir"].nunique() >= 3 and series["seed"].nunique() >= 5
    assert series["feasible"].all()
    best = series["objective"].min()
    assert series["objective"].max() <= best + SEED_TOL, series.sort_values("objective").to_string()
    assert best > 5.0 - SEED_TOL
    parallel = df[(df["layout"] == "parallel") & (df["constraints"] == "paper")]
    assert len(parallel) >= 8 and not parallel["feasible"].any()


@pytest.mark.skipif(
    not (NETWORK_NESTED / "jobs.parquet").exists(), reason="results/pr_bound_network_nested not committed"
)
def test_the_published_degree4_network_bound_without_constraints_is_reached_by_two_runs():
    """Without constraints no route reaches the degree-4 network bound from every seed (SEARCH.md's seed
    table says "no"; the nested ladder at 2 restarts ends in other basins). The published value, the
    best of every run, is nonetheless not one run's accident: at least two runs (different seeds or
    routes) reach it within SEED_TOL, and some run misses it by more (the table's "no" is earned)."""
    df = _degree4_runs("positive_real")
    for layout in ("series", "parallel"):
        cell = df[(df["layout"] == layout) & (df["constraints"] == "none") & df["feasible"]]
        best = cell["objective"].min()
        at_best = cell[cell["objective"] <= best + SEED_TOL]
        assert len(at_best) >= 2, (layout, cell.sort_values("objective").to_string())
        assert (cell["objective"] > best + SEED_TOL).any(), layout


def _dense_grid_objective(car, exp) -> float:
    """The objective on the dense frequency grid (exact.DENSE_GRID_HZ): a route that solves each
    frequency directly and shares no realisation, modal sum or Lyapunov solve with the exact route."""
    from suspbench.physics import exact, spectral

    lo, hi, n = exact.DENSE_GRID_HZ
    grid = spectral.log_grid(lo, hi, int(n))
    out, ref = spectral.rms(car, exp.road, grid=grid), spectral.rms(exp.passive, exp.road, grid=grid)
    return sum(float(out[t][0] / ref[t][0]) for t in ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr"))


def test_every_committed_network_bound_agrees_with_the_dense_grid():
    """The second route for every network-level bound optimum (every seed, route and budget): the
    dense grid gives the committed objective within 2e-5 (measured: 8.9e-6 in parallel, 8e-8 in series
    without constraints), except in series under Eq. 15, where every optimum, however far the exact
    route puts it below 5 (up to 8.4e-5), is the passive plateau on the grid, f = 5 within PLATEAU_TOL: no
    network of degree <= 4 beats passive there, by either route. The exact evaluator gives the grid's
    value at every one of them (a mode above FAST_POLE_LIMIT sends each artefact to the dense grid)."""
    from suspbench.physics import exact

    n = plateau = false_low = guarded = 0
    terms = ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")
    for d, r, cfg, exp, car in _committed_bound_cars("positive_real"):
        f = _dense_grid_objective(car, exp)
        # the exact evaluator: the grid's value within 2e-5 at every optimum, the modal sum's artefacts
        # included (they go to the dense grid)
        ref = exact.rms(exp.passive, exp.road)
        out = exact.rms(car, exp.road)
        f_exact = sum(float(out[t][0] / ref[t][0]) for t in terms)
        assert abs(f_exact - f) < 2e-5, (d.name, r.job_id, f_exact, f)
        fast = exact._variances_flagged(car, exp.road)[1][0] == exact.DENSE_GRID
        guarded += fast
        if (r.layout, cfg.optimise.constraints) in PLATEAU_CELLS:
            assert abs(f - 5.0) < PLATEAU_TOL, (d.name, r.job_id, f, r.objective)
            assert r.objective > 5.0 - SEED_TOL  # the exact route's artefact stays below the tolerance
            plateau += 1
        elif abs(f - r.objective) >= 2e-5:
            # the same artefact far below the plateau (tests/test_exact_checked.py FALSE_LOW: the degree-3
            # rung of the series ladder from seed 1, 4.771492): the passive car on the grid; the reports
            # leave such a run out (ranking.grid_rejected)
            assert abs(f - 5.0) < 1e-9 and r.objective < 5.0 - 0.1, (d.name, r.job_id, f, r.objective)
            false_low += 1
        n += 1
    assert n >= 56 and plateau >= 14 and false_low <= 1
    assert 1 <= guarded <= plateau + false_low + 1  # measured: 16 (the degree-0 series short among them)


def test_the_exact_route_gives_the_plateau_at_a_nearly_shorted_port():
    from suspbench.physics import exact

    worst = 0.0
    for _, r, cfg, exp, car in _committed_bound_cars("positive_real"):
        if (r.layout, cfg.optimise.constraints) in PLATEAU_CELLS:
            out = exact.rms(car, exp.road)
            ref = exact.rms(exp.passive, exp.road)
            f = sum(
                float(out[t][0] / ref[t][0]) for t in ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")
            )
            worst = max(worst, 5.0 - f)
    assert worst < 1e-6, worst


NETWORK_BUDGET = ROOT / "results" / "pr_bound_network_nested_budget"


@pytest.mark.skipif(
    not (NETWORK_BUDGET / "jobs.parquet").exists(),
    reason="results/pr_bound_network_nested_budget not committed",
)
def test_the_nested_ladder_at_the_bounds_budget_reaches_the_degree4_network_bound():
    """Issue 10 at the network level without constraints: the nested ladder at 8 restarts per degree
    with both kinds of nested search (configs/pr_bound_network_nested_budget.yaml) ends within SEED_TOL
    of the best of every committed run from every seed in parallel (where PSO alone reached it from 2 of
    3 seeds and the ladder at 2 restarts from none) and from 4 of 5 in series (seed 2 ends at the
    degree-2 value, 4.99547)."""
    df = _degree4_runs("positive_real")
    need = {"parallel": 5, "series": 4}
    for layout, k in need.items():
        cell = df[(df["layout"] == layout) & (df["constraints"] == "none") & df["feasible"]]
        best = cell["objective"].min()
        runs = cell[cell["dir"] == NETWORK_BUDGET.name]
        assert runs["seed"].nunique() == 5, layout
        assert (runs["objective"] <= best + SEED_TOL).sum() >= k, (layout, runs["objective"].tolist(), best)
        plain = cell[cell["dir"] == NETWORK_NESTED.name]  # the same ladder at 2 restarts per degree
        assert (plain["objective"] <= best + SEED_TOL).sum() < k, layout


NETWORK_RESONANCE = ROOT / "results" / "pr_bound_network_resonance"
NETWORK_GUARDED = ROOT / "results" / "pr_bound_network_guarded"


@pytest.mark.skipif(
    not (NETWORK_RESONANCE / "jobs.parquet").exists(),
    reason="results/pr_bound_network_resonance not committed",
)
def test_the_resonance_searches_reach_the_network_bound_from_every_seed():
    """Issue 10 at the network level without constraints, series layout: with the third kind of nested
    search (a resonant branch on the optimum two degrees lower, tuned to its car's modes;
    configs/pr_bound_network_resonance.yaml) the degree-4 row is reached from 5 of 5 seeds (the ladder
    without it: 4 of 5) and the degree-3 row from every seed whose run the dense grid confirms, where no
    earlier run of any route came within SEED_TOL at degree 3 (they all ended in the degree-2 basin).
    The one degree-3 run the grid rejects (seed 1, the exact route's artefact at a nearly shorted port,
    4.771492; the passive car on the grid) is the run the reports leave out. In parallel the new kind
    changes nothing: every run (degree 3 from seeds 0-2, degree 4 from seed 0) ends at the committed
    bounds."""
    from suspbench.report import ranking

    grid: dict[str, float] = {}
    for _, r, _, exp, car in _committed_bound_cars("positive_real"):
        if r.job_id not in grid and r.layout == "series" and r.pr_degree in (3, 4):
            grid[r.job_id] = _dense_grid_objective(car, exp)
    for degree, reached in ((3, 4), (4, 5)):
        df = _degree4_runs("positive_real", degree)
        cell = df[(df["layout"] == "series") & (df["constraints"] == "none") & df["feasible"]].copy()
        cell["grid"] = cell["job_id"].map(grid)
        artefact = (cell["grid"] - cell["objective"]) > ranking.GRID_TOL
        assert ((cell.loc[artefact, "grid"] - 5.0).abs() < 1e-9).all()
        real = cell[~artefact]
        best = real["objective"].min()
        runs = real[real["dir"] == NETWORK_RESONANCE.name]
        assert (runs["objective"] <= best + SEED_TOL).sum() == reached, (degree, runs["objective"].tolist())
        assert runs["objective"].min() == best  # the published bound comes from these runs
        new = cell["dir"] == NETWORK_RESONANCE.name
        assert int((artefact & new).sum()) == 5 - reached, degree
        if degree == 3:  # every earlier route (the guarded ladder below is this one again)
            others = real[~real["dir"].isin([NETWORK_RESONANCE.name, NETWORK_GUARDED.name])]
            assert len(others) >= 1 and (others["objective"] > best + 3 * SEED_TOL).all(), others
    for degree, n_runs in ((3, 3), (4, 1)):  # parallel: degree 3 from seeds 0-2, degree 4 from seed 0
        df = _degree4_runs("positive_real", degree)
        cell = df[(df["layout"] == "parallel") & (df["constraints"] == "none") & df["feasible"]]
        runs = cell[cell["dir"] == NETWORK_RESONANCE.name]
        assert len(runs) == n_runs and runs["objective"].max() <= cell["objective"].min() + SEED_TOL, degree


@pytest.mark.skipif(
    not (NETWORK_GUARDED / "jobs.parquet").exists(), reason="results/pr_bound_network_guarded not committed"
)
def test_the_guarded_ladder_reaches_the_series_bound_from_every_seed():
    """Issue 10, series layout, with the ``exact-guarded`` evaluator (configs/pr_bound_network_guarded.yaml:
    the resonance ladder again, with the fast-pole guard against defect (4)). Without constraints the
    degree-3 row is reached from 5 of 5 seeds (under exact-checked seed 1 ended on the artefact,
    4.771492), and the best guarded run is the published bound within SEED_TOL. Under Eq. 15 every
    degree-4 run ends feasible on the passive plateau by the optimiser's own evaluator: none below 5 by
    more than the dense grid's error (1e-6), where 6 of the 8 earlier runs (exact, exact-checked) ended
    more than 1e-5 below it, down to 8.4e-5.
    Every guarded optimum is confirmed by the dense grid within GRID_TOL (the second route)."""
    from suspbench.report import ranking

    guarded = results.load_results(NETWORK_GUARDED).done
    assert len(guarded) == 10
    grid = {
        r.job_id: _dense_grid_objective(car, exp)
        for d, r, _, exp, car in _committed_bound_cars("positive_real")
        if r.layout == "series" and (d == NETWORK_GUARDED or r.pr_degree == 3)
    }
    assert all(abs(grid[r.job_id] - r.objective) <= ranking.GRID_TOL for r in guarded.itertuples())
    df = _degree4_runs("positive_real", 3)
    cell = df[(df["layout"] == "series") & (df["constraints"] == "none") & df["feasible"]]
    confirmed = cell[(cell["job_id"].map(grid) - cell["objective"]).abs() <= ranking.GRID_TOL]
    assert len(confirmed) == len(cell) - 1  # the artefact of exact-checked (resonance dir, seed 1)
    best = confirmed["objective"].min()
    runs = cell[cell["dir"] == NETWORK_GUARDED.name]
    assert runs["seed"].nunique() == 5
    assert (runs["objective"] <= best + SEED_TOL).all(), runs["objective"].tolist()
    eq15 = _degree4_runs("positive_real", 4)
    eq15 = eq15[(eq15["dir"] == NETWORK_GUARDED.name) & (eq15["constraints"] == "paper")]
    assert len(eq15) == 5 and eq15["feasible"].all()
    assert (eq15["objective"] > 5.0 - 1e-6).all() and (eq15["objective"] < 5.0 + SEED_TOL).all()


NETWORK_SEEDS_GUARDED = ROOT / "results" / "pr_bound_network_seeds_guarded"


@pytest.mark.skipif(
    not (NETWORK_SEEDS_GUARDED / "jobs.parquet").exists(),
    reason="results/pr_bound_network_seeds_guarded not committed",
)
def test_the_degree1_and_degree3_network_rows_from_three_seeds():
    """Issue 10, the network rows that configs/pr_bound.yaml ran from seed 0 only (degrees 1 and 3, both
    layouts, with and without Eq. 15), from seeds 0-2 with exact-guarded
    (configs/pr_bound_network_seeds_guarded.yaml): every optimum is confirmed by the dense grid within
    GRID_TOL; at degree 1 every feasible cell is reached from 3 of 3 seeds, within SEED_TOL of the seed-0
    run of the other evaluator (exact); no run beats the best of every other route by more than SEED_TOL
    (the published bound stands); in parallel under Eq. 15 no run of any seed is feasible."""
    from suspbench.report import ranking

    new = results.load_results(NETWORK_SEEDS_GUARDED).done
    assert len(new) == 24
    grid = {
        r.job_id: _dense_grid_objective(car, exp)
        for d, r, _, exp, car in _committed_bound_cars("positive_real")
        if d == NETWORK_SEEDS_GUARDED
    }
    assert all(abs(grid[r.job_id] - r.objective) <= ranking.GRID_TOL for r in new.itertuples())
    for degree in (1, 3):
        df = _degree4_runs("positive_real", degree)
        for (layout, cons), cell in df.groupby(["layout", "constraints"]):
            mine = cell[cell["dir"] == NETWORK_SEEDS_GUARDED.name]
            others = cell[cell["dir"] != NETWORK_SEEDS_GUARDED.name]
            assert sorted(mine["seed"]) == [0, 1, 2] and len(others) >= 1, (degree, layout, cons)
            if layout == "parallel" and cons == "paper":
                assert not cell["feasible"].any(), (degree, layout, cons)
                continue
            assert mine["feasible"].all(), (degree, layout, cons)
            rest = others[others["feasible"]]["objective"]
            assert mine["objective"].min() >= rest.min() - SEED_TOL, (degree, layout, cons)
            if degree == 1:
                spread = mine["objective"].max() - mine["objective"].min()
                assert spread <= SEED_TOL and abs(mine["objective"].min() - rest.min()) <= SEED_TOL


def test_a_rejected_run_that_breaks_eq15_on_the_grid_counts_as_infeasible():
    """A run whose exact value the dense grid rejects counts with the grid's value and the grid's
    Eq. 15: an optimum that the exact route found feasible but that breaks a term on the grid is no
    candidate for the row's best (it would otherwise look better than the bound)."""
    base = results.load_results(BOUND)
    res = _with_seed(base, 1, {})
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

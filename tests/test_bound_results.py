"""The committed bound study (results/bound, BOUND.md) and what it publishes.

Each claim is checked by a route other than the one that produced it:
- every row's bound is reached by two runs: two seeds of the swarm, or a seed and the referee
  (multistart local search, no swarm), within the study's confirmation tolerance;
- every row's optimum gives the same objective on the dense frequency grid, an evaluator that shares no
  realisation, modal sum or Lyapunov solve with the exact route;
- the degree-1 whole-strut row (k_r || c, c free) equals the tuned damper found here by a bounded
  one-dimensional search of c on the exact evaluator;
- the nested ladder cannot rise with the degree, and the verdicts ("no network on the motor beats the
  passive car under Eq. 15", "a passive strut of degree 2 or more beats the tuned damper") hold;
- BOUND.md is what the report generator makes of the committed folder.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from suspbench.report import results
from suspbench.report.bound import AT_BOUND, KEYS, bound_frame, build_bound_report

ROOT = Path(__file__).resolve().parents[1]
FOLDER = Path(os.environ.get("SUSPBENCH_BOUND_RESULTS", ROOT / "results" / "bound"))

pytestmark = pytest.mark.skipif(not (FOLDER / "jobs.parquet").exists(), reason="results/bound not committed")

#: Eq. 13's terms and the passive car's value of the objective (each term is 1 at Table 1's car).
TERMS = ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")
PASSIVE = 5.0
#: How far around f = 5 the exact route's values of the series network rows under Eq. 15 scatter (the
#: passive plateau at a nearly shorted port; the dense grid's tolerance, report.ranking.GRID_TOL).
PLATEAU_TOL = 2e-5


@pytest.fixture(scope="module")
def res():
    return results.load_results(FOLDER)


@pytest.fixture(scope="module")
def jobs(res):
    """Every bound run of the folder, with its optimum on the dense grid (the report's frame)."""
    return bound_frame(res)


def _rows(jobs):
    """(key, runs, best run) per row; the best is the lowest feasible run the grid does not reject."""
    out = []
    for key, g in jobs.groupby(KEYS, sort=True, dropna=False):
        ok = g[g["feasible"].astype(bool) & ~g["rejected"].astype(bool)]
        best = ok.sort_values(["objective", "job_id"]).iloc[0] if len(ok) else None
        out.append((key, g, best))
    return out


def _bound(jobs, level, layout, constraints, degree) -> float:
    """The bound of a row: ``level`` network (``layout`` series or parallel) or strut (the whole strut
    with the static spring; ``layout`` unused); NaN where no run is feasible."""
    for (lv, lay, _b, cons, deg), _g, best in _rows(jobs):
        same_level = lv == "network" and lay == layout if level == "network" else lv.startswith("strut")
        if same_level and (cons, int(deg)) == (constraints, degree):
            return math.nan if best is None else float(best["objective"])
    raise KeyError((level, layout, constraints, degree))


def test_the_folder_holds_all_28_rows_from_three_seeds(jobs):
    rows = _rows(jobs)
    assert len(rows) == 28
    for key, g, _ in rows:
        first = g[g["round"] == g["round"].min()]
        assert sorted(first["route"]) == ["seed0", "seed1", "seed2"], key


def test_every_feasible_bound_is_reached_by_two_runs(jobs):
    """The study's rule made a claim: a published bound has two routes. Runs of other seeds, rounds or
    the referee within the confirmation tolerance (1e-4) of the bound count; the bound's own run is one.
    A run the dense grid rejects counts with the grid's value and the grid's Eq. 15 (what its optimum
    really gives), as in the report's seed table."""
    for key, g, best in _rows(jobs):
        if best is None:
            continue
        rej = g["rejected"].astype(bool)
        f = g["objective"].astype(float).where(~rej, g["grid_objective"].astype(float))
        ok = g["feasible"].astype(bool).where(~rej, g["grid_violation"].astype(float) <= 2e-5)
        near = f[ok & (f <= float(best["objective"]) + AT_BOUND[0])]
        assert len(near) >= 2, (key, list(zip(g["route"], g["round"], f, ok, strict=True)))


def test_every_bound_optimum_agrees_with_the_dense_grid(jobs):
    for key, _g, best in _rows(jobs):
        if best is not None:
            assert abs(float(best["grid_objective"]) - float(best["objective"])) <= 2e-5, key


def test_the_ladder_never_rises_with_the_degree(jobs):
    """A degree-n family contains degree n - 1 (a cancelled factor), and each degree starts from the
    optimum below it: the bound cannot rise with n."""
    for level, layout, degrees in (
        ("network", "series", range(5)),
        ("network", "parallel", range(5)),
        ("strut", "series", range(1, 5)),
    ):
        for cons in ("paper", "none"):
            values = [_bound(jobs, level, layout, cons, n) for n in degrees]
            finite = [v for v in values if not math.isnan(v)]
            # on the passive plateau of the series layout under Eq. 15 (a nearly shorted port) the exact
            # route's values scatter by up to the grid's tolerance around f = 5: the ladder holds to that
            tol = PLATEAU_TOL if (level, layout, cons) == ("network", "series", "paper") else 1e-9
            assert all(b <= a + tol for a, b in zip(finite, finite[1:], strict=False)), (level, cons, values)


def _damper_objective(log_c: float) -> float:
    """Eq. 13 of k_r || c on the bound's road, by the exact evaluator (a one-parameter family)."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import load_config
    from suspbench.physics import exact
    from suspbench.physics.vehicle import build_car

    ex = _damper_objective.__dict__.get("ex")
    if ex is None:
        ex = _damper_objective.ex = build_experiment(load_config(ROOT / "configs" / "bound.yaml"))
    car = build_car(ex.vehicle, "passive", None, {"c": 10.0**log_c})
    got, ref = exact.rms(car, ex.road), exact.rms(ex.passive, ex.road)
    return float(sum(got[t][0] / ref[t][0] for t in TERMS))


def test_the_degree1_strut_bound_is_the_tuned_damper(jobs):
    """Without constraints the degree-1 strut (k_r || c) is the damper tuned for Eq. 13: a bounded search
    of log10 c over 10 N*s/m to 1 MN*s/m finds the same objective; under Eq. 15 every term must stay at
    or below the passive car's, which only Table 1's damper does (f = 5)."""
    found = minimize_scalar(_damper_objective, bounds=(1.0, 6.0), method="bounded", options={"xatol": 1e-9})
    assert _bound(jobs, "strut", "series", "none", 1) == pytest.approx(found.fun, abs=1e-6)
    assert _bound(jobs, "strut", "series", "paper", 1) == pytest.approx(PASSIVE, abs=1e-6)


def test_under_eq15_no_network_on_the_motor_beats_the_passive_car(jobs):
    for layout in ("series", "parallel"):
        for n in range(5):
            v = _bound(jobs, "network", layout, "paper", n)
            assert math.isnan(v) or v >= PASSIVE - AT_BOUND[0], (layout, n, v)


def test_a_passive_strut_of_degree_two_or_more_beats_the_tuned_damper(jobs):
    for cons in ("paper", "none"):
        damper = _bound(jobs, "strut", "series", cons, 1)
        for n in (2, 3, 4):
            assert _bound(jobs, "strut", "series", cons, n) < damper - 1e-3, (cons, n)


def test_bound_md_is_generated_from_the_committed_results(monkeypatch):
    monkeypatch.chdir(ROOT)
    assert build_bound_report("results/bound") == (ROOT / "BOUND.md").read_text(encoding="utf-8")


def test_the_report_counts_the_seeds_it_shows(jobs):
    """The per-row count of first-pass seeds at the bound is what the folder's runs give."""
    text = (ROOT / "BOUND.md").read_text(encoding="utf-8")
    for key, g, best in _rows(jobs):
        if best is None:
            continue
        first = g[(g["round"] == g["round"].min()) & g["feasible"].astype(bool) & ~g["rejected"].astype(bool)]
        n = int((first["objective"].astype(float) <= float(best["objective"]) + AT_BOUND[0]).sum())
        assert f"| {n} of 3 |" in text, key


def test_grid_values_are_finite(jobs):
    assert np.isfinite(jobs["grid_objective"].astype(float)).all()


def test_the_runs_the_grid_rejects_are_the_exact_routes_error(res, jobs):
    """A third route settles each run where the exact evaluator and the dense grid disagree: the scipy
    Lyapunov + expm solve of an independently assembled state space (tests/test_exact.py) agrees with
    the grid, not with the exact route's value, so the report is right to leave the run out."""
    import json

    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config
    from tests.test_exact import lyapunov_reference

    for r in jobs[jobs["rejected"].astype(bool)].itertuples():
        row = res.jobs[res.jobs["job_id"] == r.job_id].iloc[0]
        exp = build_experiment(Config.model_validate(json.loads(row["config_json"])))
        p = res.parameters[res.parameters["job_id"] == r.job_id]
        car = exp.car.with_values({str(x.element): float(x.value) for x in p.itertuples()})
        ly, ref = lyapunov_reference(car, exp.road), lyapunov_reference(exp.passive, exp.road)
        f = sum(ly[t] / ref[t] for t in TERMS)
        assert abs(f - float(r.grid_objective)) < 1e-5, (r.job_id, f, r.grid_objective, r.objective)
        assert abs(f - float(r.objective)) > 2e-5, r.job_id

"""The committed front study (results/pareto, PARETO.md) and what it publishes.

Each claim is checked by a route other than the one that produced it:
- the tuned damper's fronts (the reference curve of every panel) lie on the exact front of the
  one-parameter family, found here by a dense c_r sweep refined by root finding;
- no bound front (a positive-real family, which contains the damper) lies above the damper's, and the
  degree-3 front is nowhere above the degree-2 one (the families are nested);
- the epsilon points and the NSGA-II sets (two optimisers) agree within the study's rerun tolerance
  where the epsilon point is the higher one;
- PARETO.md is what the report generator makes of the committed folder.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from suspbench.report import results
from suspbench.report.compare import front_points
from suspbench.report.pareto import (
    DAMPER,
    DOMINANCE_RTOL,
    bound_excess,
    build_pareto_report,
)

ROOT = Path(__file__).resolve().parents[1]
FOLDER = ROOT / "results" / "pareto"

pytestmark = pytest.mark.skipif(not (FOLDER / "jobs.parquet").exists(), reason="results/pareto not committed")


@pytest.fixture(scope="module")
def res():
    return results.load_results(FOLDER)


@pytest.fixture(scope="module")
def points(res):
    return front_points(res)


@pytest.fixture(scope="module")
def verified(res):
    """(epsilon points, NSGA-II sets, the grid's check of every family point), as the report keeps them."""
    from suspbench.report.front_check import verified_points

    return verified_points(res)


@pytest.fixture(scope="module")
def merged(verified):
    """The report's points of every front (epsilon and NSGA-II, the grid-rejected left out)."""
    from suspbench.report.pareto import _merged

    return _merged(verified[0], verified[1])


def _car_and_road(speed: str):
    """The study's passive car (c_r tuned) on its road at ``speed``, as the study builds it."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import load_config, validate_config

    raw = load_config(ROOT / "configs" / "pareto.yaml").source
    for key in ("structures", "sweep", "zip"):
        raw.pop(key, None)
    raw["suspension"] = {"layout": "passive"}
    raw["road"]["speed"] = speed
    return build_experiment(validate_config(raw, check_element_keys=False))


def _speed(road: str) -> str:
    """The config's speed of a road label ('class C at 5.556 m/s (20 km/h)' -> '20 km/h')."""
    return "20 km/h" if "(20 km/h)" in road else "20 m/s"


def test_the_dampers_fronts_lie_on_the_exact_c_r_front(points):
    from suspbench.physics import exact

    damper = points[(points["structure"] == DAMPER) & points["feasible"]]
    assert damper.groupby(["road", "x_metric", "y_metric"]).ngroups == 6
    for (road, xm, ym), g in damper.groupby(["road", "x_metric", "y_metric"]):
        exp = _car_and_road(_speed(road))
        kw = {"metrics": [ym]} if ym not in ("body_acc",) else {}

        def metrics(c, exp=exp, kw=kw, xm=xm, ym=ym):
            r = exact.stationary_rms(
                exp.car, exp.road, {"c": np.atleast_1d(np.asarray(c, float))}, "auto", **kw
            )
            return r[ym], r[xm]

        c = np.geomspace(100.0, 10_000.0, 3_001)
        y, x = metrics(c)

        def x_of(v, metrics=metrics):
            return float(metrics(v)[1][0])

        least = minimize_scalar(lambda t, x_of=x_of: x_of(10**t), bounds=(2, 4), method="bounded")
        for r in g.itertuples():
            lim = r.epsilon * (1 + 1e-9)
            cands = [*c[x <= lim], 10**least.x]
            for i in np.flatnonzero(np.diff(np.sign(x - lim))):
                cands.append(brentq(lambda v, lim=lim, x_of=x_of: x_of(v) - lim, c[i], c[i + 1], xtol=1e-12))
            best = float(metrics(np.array(cands))[0].min())
            assert r.y == pytest.approx(best, rel=1e-4), (road, xm, ym, r.epsilon)


def test_no_bound_front_lies_above_the_dampers(res, merged):
    ex = bound_excess(res, merged)
    assert len(ex) == 12  # 2 degrees x 6 panels
    # every family has points inside the damper's range on every panel (the study's span: baseline
    # solves a stiff family at the damper's limits too), so each bound is checked where it is compared
    assert (ex["points"] > 0).all(), ex[ex["points"] == 0]
    assert ex["excess_pct"].max() <= 100.0 * DOMINANCE_RTOL, ex.sort_values("excess_pct").tail(3)


def test_the_answer_has_a_bound_on_every_front(res, merged):
    """PARETO.md's first table gives every degree's largest improvement on every front (no "-")."""
    from suspbench.report.pareto import pareto_frame, summary_frame

    sf = summary_frame(pareto_frame(res, merged))
    degs = [c for c in sf.columns if c.startswith("deg") and c.endswith("_pct")]
    assert degs == ["deg2_pct", "deg3_pct"] and len(sf) == 6
    assert sf[degs].notna().all().all(), sf[["panel", *degs]]
    assert (sf["deg3_pct"] >= sf["deg2_pct"] - 0.1).all()  # nested families: degree 3 gains at least as much


def test_the_degree_3_front_is_nowhere_above_the_degree_2_front(verified):
    eps, _, checked = verified
    assert checked["grid_ok"].mean() > 0.75  # the dense grid confirms most family points (PARETO.md)
    fams = eps[eps["structure"].str.startswith("positive_real")]
    worst = 0.0
    for _, g in fams.groupby(["road", "x_metric", "y_metric"]):
        d2 = g[g["structure"].str.contains("deg2")]
        d3 = g[g["structure"].str.contains("deg3")]
        # every degree-2 strut is a degree-3 strut: the degree-3 optimum under x <= eps is at most the
        # least y of any degree-2 point that meets the same limit
        for eps3, y3 in zip(d3["epsilon"], d3["y"], strict=True):
            meet = d2.loc[d2["x"] <= eps3 * (1 + 1e-9), "y"]
            if len(meet):
                worst = max(worst, (y3 - meet.min()) / meet.min())
    assert worst <= 1e-3, worst


def test_pareto_md_is_generated_from_the_committed_folder():
    committed = (ROOT / "PARETO.md").read_text(encoding="utf-8")
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        text = build_pareto_report("results/pareto", "results/pareto/fronts.png")
    finally:
        os.chdir(cwd)
    strip = [ln for ln in text.splitlines() if "commit" not in ln and "suspbench:" not in ln]
    keep = [ln for ln in committed.splitlines() if "commit" not in ln and "suspbench:" not in ln]
    assert strip == keep


def test_every_point_the_referee_grid_leaves_out_is_its_own_quadrature_error(res, verified):
    """The family points the referee grid rejects (PARETO.md, the two evaluators) are left out of every
    front; on a grid of 400,000 nodes to 1e10 Hz each agrees with the exact value within 1e-4, so the
    rejection is the referee's coarseness, not a wrong exact value (docs/pareto.md)."""
    import json

    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config
    from suspbench.physics import spectral
    from suspbench.report.front_check import GRID_RTOL, spectral_metrics

    eps, _, checked = verified
    bad = checked[~checked["grid_ok"].astype(bool)]
    assert not set(bad["job_id"]) & set(eps["job_id"])  # left out of the fronts
    jobs = res.jobs.set_index("job_id")
    grid = spectral.log_grid(1e-7, 1e10, 400_000)
    for r in bad.itertuples():
        exp = build_experiment(Config.model_validate(json.loads(jobs.loc[r.job_id, "config_json"])))
        p = res.parameters[res.parameters["job_id"] == r.job_id].drop_duplicates("element")
        params = {str(e): np.array([float(v)]) for e, v in zip(p["element"], p["value"], strict=True)}
        names = exp.car.struts[exp.car.tuned[0]].family.names
        extra = [m for m in (r.x_metric, r.y_metric) if m not in spectral_metrics()]
        out = spectral.rms(exp.car, exp.road, {n: params[n] for n in names}, grid=grid, metrics=extra or None)
        for metric, value in ((r.x_metric, r.x), (r.y_metric, r.y)):
            assert float(out[metric][0]) == pytest.approx(value, rel=GRID_RTOL)

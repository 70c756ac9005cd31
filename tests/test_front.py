"""The front machinery (optimise/front.py) on known answers: an analytic two-objective toy problem,
hand-computed hypervolumes, and the passive car's c_r-only front against a dense sweep of c_r."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from suspbench.config.schema import OptimiseConfig
from suspbench.optimise.front import LIMIT_RTOL, epsilon_front, epsilon_levels, hypervolume_2d, pareto_mask
from suspbench.optimise.space import SearchSpace

SETTINGS = OptimiseConfig.model_validate(
    {"method": "pso", "seed": 0, "restarts": 1, "polish": True, "pso": {"particles": 12, "iterations": 25}}
)


def test_the_toy_front_lies_on_its_analytic_curve():
    """y = (u - 2)^2, x = u^2 on [0, 2]: the front is y = (sqrt(x) - 2)^2 from (0, 4) to (4, 0)."""

    def metrics(X):
        u = X[:, 0]
        return (u - 2) ** 2, u**2, np.zeros(len(u))

    front = epsilon_front(metrics, SearchSpace([0.0], [2.0], "linear"), SETTINGS, points=5)
    assert [p.eps for p in front] == pytest.approx([0.0, 1.0, 2.0, 3.0, 4.0], abs=1e-9)
    for p in front:  # on the curve, at its limit (the limit is active: y falls as x grows)
        assert p.feasible and abs(p.x - p.eps) <= 1e-8
        assert p.y == pytest.approx((np.sqrt(p.x) - 2) ** 2, abs=1e-9)


def test_pareto_mask_and_hypervolume_known_answers():
    pts = np.array([[0.0, 4.0], [1.0, 1.0], [4.0, 0.0], [2.0, 2.0], [1.0, 1.0]])
    assert pareto_mask(pts).tolist() == [True, True, True, False, True]  # a duplicate is kept
    front = pts[[0, 1, 2]]
    assert hypervolume_2d(front, (5.0, 5.0)) == pytest.approx(1 * 1 + 3 * 4 + 1 * 5)
    assert hypervolume_2d(pts, (5.0, 5.0)) == pytest.approx(18.0)  # dominated points add nothing
    assert hypervolume_2d([[6.0, 1.0]], (5.0, 5.0)) == 0.0  # beyond the reference
    assert hypervolume_2d([[1.0, 1.0]], (3.0, 2.0)) == pytest.approx(2.0)
    with pytest.raises(ValueError):
        epsilon_levels(2.0, 1.0, 3)


def test_the_passive_cars_c_r_front_is_the_swept_curves_lower_edge():
    """body_acc against dtl_rr for k_r || c_r with c_r in [0.1, 10] kN*s/m: each epsilon-constraint
    optimum equals the least body_acc over a dense sweep of c_r among the c_r meeting the limit."""
    from suspbench.physics import exact
    from suspbench.physics.road import ISO_CLASSES, RoadSpec
    from suspbench.physics.vehicle import PAPER_VEHICLE, build_car

    car = build_car(PAPER_VEHICLE, "passive", None, {})
    road = RoadSpec("filtered", ISO_CLASSES["C"], 20 / 3.6)

    def metrics(X):
        r = exact.rms(car, road, {"c": X[:, 0]})
        return r["body_acc"], r["dtl_rr"], np.zeros(len(X))

    space = SearchSpace([100.0], [10_000.0], "log")
    front = epsilon_front(metrics, space, SETTINGS, points=5)
    c = np.geomspace(100.0, 10_000.0, 4_001)
    y, x, _ = metrics(c[:, None])
    assert front[0].eps == pytest.approx(x.min(), rel=1e-6)  # the least dtl_rr anchors the range

    def x_of(v: float) -> float:
        return float(metrics(np.array([[v]]))[1][0])

    from scipy.optimize import minimize_scalar

    least = minimize_scalar(
        lambda t: x_of(10**t), bounds=(2.0, 4.0), method="bounded", options={"xatol": 1e-10}
    )
    # the same problem: the limit with the front's slack (near the least x, where x is flat in c_r, a
    # slack of 1e-9 of the range moves c_r, and y, visibly)
    slack = LIMIT_RTOL * max(abs(front[0].eps), abs(front[-1].eps))
    for p in front:  # the second route: the sweep, refined by root finding on x(c_r) = eps
        lim = p.eps + slack
        cands = [*c[x <= lim], 10**least.x]
        for i in np.flatnonzero(np.diff(np.sign(x - lim))):
            cands.append(brentq(lambda v, lim=lim: x_of(v) - lim, c[i], c[i + 1], xtol=1e-13, rtol=1e-15))
        best = float(metrics(np.array(cands)[:, None])[0].min())
        assert p.feasible and p.x <= p.eps * (1 + 1e-8)
        assert p.y == pytest.approx(best, rel=1e-6), p.eps
    ys = [p.y for p in front]
    assert all(a >= b - 1e-12 for a, b in zip(ys, ys[1:], strict=False))  # a looser limit never hurts


def test_pareto_mask_agrees_with_the_definition_on_random_sets_with_ties():
    """The sweep against the definition checked pair by pair (ties and duplicates included)."""
    from suspbench.optimise.front import pareto_mask

    rng = np.random.default_rng(0)
    for _ in range(300):
        p = rng.integers(0, 6, size=(int(rng.integers(1, 40)), 2)).astype(float)
        brute = [not np.any(np.all(p <= p[i], axis=1) & np.any(p < p[i], axis=1)) for i in range(len(p))]
        assert pareto_mask(p).tolist() == brute

"""Two-objective trade-offs: epsilon-constraint fronts, non-dominated filtering and the hypervolume.

A front of two metrics y (minimised) and x (limited) over a family of designs is traced by the
epsilon-constraint method: for each limit eps between the two anchors (the least x over the family, and
x at the minimiser of y), minimise y subject to x <= eps and the problem's own constraints. Each point is
one constrained optimisation by the configured optimiser (:func:`suspbench.optimise.solve.solve`), so a
front inherits its restarts, polish and seeds. Everything here works on batched functions
``metrics(X) -> (y, x, violation)`` and knows nothing of the car.

Examples
--------
The toy problem y = (u - 2)^2, x = u^2 on u in [0, 2] has the front y = (sqrt(x) - 2)^2:

>>> import numpy as np
>>> pts = np.array([[0.0, 4.0], [1.0, 1.0], [4.0, 0.0], [2.0, 2.0]])  # (x, y) pairs
>>> pareto_mask(pts).tolist()
[True, True, True, False]
>>> hypervolume_2d(pts[pareto_mask(pts)], reference=(5.0, 5.0))  # 1 x 1 + 3 x 4 + 1 x 5
18.0
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from suspbench.optimise.space import SearchSpace

__all__ = [
    "FrontPoint",
    "epsilon_front",
    "epsilon_levels",
    "hypervolume_2d",
    "pareto_mask",
    "split_front",
    "vertical_gap",
]

#: The slack of a limit, relative to the range of the limited metric (a limit at the least x is met
#: only to rounding).
LIMIT_RTOL = 1e-9
#: ``metrics(X) -> (y, x, violation)``: the minimised metric, the limited one, the problem's violation.
MetricsFun = Callable[[NDArray[np.float64]], tuple[NDArray, NDArray, NDArray]]


def epsilon_levels(lo: float, hi: float, points: int) -> NDArray[np.float64]:
    """``points`` limits evenly spaced from ``lo`` to ``hi`` (both included).

    >>> epsilon_levels(1.0, 2.0, 3).tolist()
    [1.0, 1.5, 2.0]
    """
    if points < 1:
        raise ValueError(f"points: got {points}, expected at least 1")
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi < lo:
        raise ValueError(f"range: got [{lo}, {hi}], expected finite lo <= hi")
    return np.linspace(lo, hi, points) if points > 1 else np.array([hi])


def pareto_mask(points: ArrayLike) -> NDArray[np.bool_]:
    """Which of the (x, y) points (both minimised) no other point dominates (at least as good in both,
    better in one). Duplicates are all kept; a point with a NaN coordinate is kept and dominates none.

    One sweep in order of x (then y): a point is dominated exactly when a point of smaller x has a y
    at most its own, or a point of its own x has a smaller y.

    >>> pareto_mask([[1.0, 2.0], [1.0, 2.0], [1.0, 3.0], [0.5, 2.0]]).tolist()
    [False, False, False, True]
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    out = np.ones(len(p), dtype=bool)
    ok = np.flatnonzero(~np.isnan(p).any(axis=1))
    q = p[ok]
    order = ok[np.lexsort((q[:, 1], q[:, 0]))]
    best = np.inf  # the least y over points of smaller x
    i = 0
    while i < len(order):
        x = p[order[i], 0]
        j = i
        while j < len(order) and p[order[j], 0] == x:
            j += 1
        group = order[i:j]  # one x, sorted by y
        y_min = p[group[0], 1]
        out[group] = (p[group, 1] == y_min) & (y_min < best)
        best = min(best, y_min)
        i = j
    return out


def split_front(x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The finite points (x, y) (both minimised) as (the non-dominated ones, sorted by x then y; the
    dominated ones), each an array of (x, y) rows: a front and what lies above it.

    >>> front, rest = split_front([1.0, 2.0, 3.0, 2.5], [3.0, 2.0, 1.0, 2.5])
    >>> front.tolist(), rest.tolist()
    ([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]], [[2.5, 2.5]])
    """
    pts = np.column_stack([np.asarray(x, float).ravel(), np.asarray(y, float).ravel()])
    pts = pts[np.isfinite(pts).all(axis=1)]
    keep = pareto_mask(pts)
    front = pts[keep]
    return front[np.lexsort((front[:, 1], front[:, 0]))], pts[~keep]


def hypervolume_2d(points: ArrayLike, reference: tuple[float, float]) -> float:
    """The area dominated by the (x, y) points (both minimised) and bounded by ``reference``: the
    hypervolume indicator in two dimensions (points beyond the reference add nothing)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    rx, ry = reference
    p = p[(p[:, 0] < rx) & (p[:, 1] < ry)]
    if not len(p):
        return 0.0
    p = p[np.argsort(p[:, 0], kind="stable")]
    area, y_best = 0.0, ry
    for i, (x, y) in enumerate(p):
        x_next = p[i + 1, 0] if i + 1 < len(p) else rx
        y_best = min(y_best, y)
        area += (x_next - x) * (ry - y_best)
    return float(area)


@dataclass(frozen=True)
class FrontPoint:
    """One epsilon-constraint optimum: the limit, the point (physical units), its two metrics, and
    whether it met the limit and the problem's constraints."""

    eps: float
    values: NDArray[np.float64]
    x: float
    y: float
    feasible: bool


def _limited(metrics: MetricsFun, eps: float, which: int) -> Callable[[NDArray], tuple[NDArray, NDArray]]:
    """The batched objective of one front point: metric ``which`` (0 = y, 1 = x) minimised, with
    max(0, x - eps) added to the violation (``eps`` = inf: no limit)."""

    def fun(X: NDArray) -> tuple[NDArray, NDArray]:
        y, x, viol = (np.asarray(a, dtype=float) for a in metrics(X))
        over = np.maximum(x - eps, 0.0) if np.isfinite(eps) else np.zeros_like(x)
        return (y if which == 0 else x), viol + over

    return fun


def epsilon_front(
    metrics: MetricsFun,
    space: SearchSpace,
    settings: Any,
    points: int,
    range_: tuple[float, float] | None = None,
) -> list[FrontPoint]:
    """The epsilon-constraint front of ``metrics`` over ``space``: ``points`` optima of y subject to
    x <= eps, for eps evenly spaced between the anchors (or over ``range_``).

    The anchors are two optimisations by the same optimiser: the least x (under the problem's own
    constraints), and the minimiser of y, whose x closes the range. ``settings`` is an
    :class:`~suspbench.config.schema.OptimiseConfig` (method, seed, restarts, polish ...); each point
    is solved with that seed, so a front is reproducible point by point.
    """
    from suspbench.optimise.solve import solve

    def metrics_at(v: NDArray) -> tuple[float, float, float]:
        y, x, viol = (float(np.asarray(a, dtype=float).reshape(-1)[0]) for a in metrics(v[None, :]))
        return y, x, viol

    if range_ is None:
        least_x = solve(_limited(metrics, np.inf, 1), space, settings)
        best_y = solve(_limited(metrics, np.inf, 0), space, settings)
        lo = metrics_at(least_x.x)[1]
        hi = max(lo, metrics_at(best_y.x)[1])
    else:
        lo, hi = map(float, range_)
    out = []
    slack = LIMIT_RTOL * max(abs(lo), abs(hi), np.finfo(float).tiny)
    for eps in epsilon_levels(lo, hi, points):
        # a limit exactly at the least x is met only to rounding: the limit gets a relative slack
        res = solve(_limited(metrics, float(eps) + slack, 0), space, settings)
        y, x, viol = metrics_at(res.x)
        out.append(FrontPoint(float(eps), np.asarray(res.x, dtype=float), x, y, bool(res.feasible)))
    return out


def vertical_gap(a: ArrayLike, b: ArrayLike) -> tuple[float, float, float]:
    """The largest vertical gaps between two fronts of (x, y) points over their common x range, at the
    points of ``a`` (an epsilon front: exact points, few of them) against ``b`` drawn as the line through
    its non-dominated points sorted by x (a dense set, e.g. NSGA-II's): ``(above, below, at)``, the most
    by which ``a`` lies above ``b`` (>= 0), the most by which it lies below (>= 0), and the x of the
    larger. NaN if the ranges do not overlap.

    >>> vertical_gap([[0, 2], [1, 1.2], [2, 0]], [[0, 1.5], [1, 1], [2, 0.5]])
    (0.5, 0.5, 0.0)
    """
    fa, fb = (np.asarray(p, dtype=float).reshape(-1, 2) for p in (a, b))
    fa, fb = (f[pareto_mask(f)] for f in (fa, fb))
    fa, fb = (f[np.lexsort((f[:, 1], f[:, 0]))] for f in (fa, fb))
    if not len(fa) or not len(fb):
        return (np.nan, np.nan, np.nan)
    lo, hi = max(fa[0, 0], fb[0, 0]), min(fa[-1, 0], fb[-1, 0])
    inside = (fa[:, 0] >= lo) & (fa[:, 0] <= hi)
    if lo > hi or not inside.any():  # no point of a within b's range
        return (np.nan, np.nan, np.nan)
    xs, ya = fa[inside, 0], fa[inside, 1]
    d = ya - np.interp(xs, fb[:, 0], fb[:, 1])
    above, below = float(max(d.max(), 0.0)) + 0.0, float(max(-d.min(), 0.0)) + 0.0
    at = float(xs[np.argmax(d)] if above >= below else xs[np.argmin(d)])
    return (above, below, at)

"""The second route of a two-objective front: NSGA-II (pymoo) on (x, y) under the problem's constraints.

The epsilon-constraint route (:mod:`suspbench.optimise.front`) solves one constrained problem per limit
with our own optimisers; NSGA-II evolves one population towards the whole non-dominated set, with its
own selection, crossover and mutation (pymoo's defaults: SBX and polynomial mutation) and its own
constraint handling (a single inequality, the problem's violation). The two share only the metrics
function. The search runs in the unit cube of the :class:`~suspbench.optimise.space.SearchSpace` (log
coordinates where the space is log-scaled), so both routes see the same parametrisation.

Reproducible: the run is seeded with ``seed`` (pymoo seeds its own generator from it) and nothing else
is random, so the same seed gives the same set in any process.

Examples
--------
The toy problem y = (u - 2)^2, x = u^2 on u in [0, 2]: every point of its set lies on y = (sqrt(x) - 2)^2.

>>> import numpy as np
>>> from suspbench.optimise.space import SearchSpace
>>> def metrics(X):
...     u = X[:, 0]
...     return (u - 2) ** 2, u**2, np.zeros(len(u))
>>> out = nsga2_front(metrics, SearchSpace([0.0], [2.0], "linear"), population=20, generations=30, seed=1)
>>> bool(np.all(np.abs(out.y - (np.sqrt(out.x) - 2) ** 2) < 1e-12)), len(out.x) > 10
(True, True)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from suspbench.optimise.front import pareto_mask
from suspbench.optimise.space import SearchSpace

__all__ = ["NSGAFront", "nsga2_front"]


@dataclass
class NSGAFront:
    """The non-dominated feasible set of one NSGA-II run, sorted by x: limited metric ``x``, minimised
    metric ``y`` (the metrics function's units), the points ``values`` (physical, (n, d)), the objective
    evaluations and one history row per generation."""

    x: NDArray[np.float64]
    y: NDArray[np.float64]
    values: NDArray[np.float64]
    evaluations: int
    history: list[dict[str, Any]] = field(default_factory=list)


def nsga2_front(
    metrics: Callable[[NDArray], tuple[NDArray, NDArray, NDArray]],
    space: SearchSpace,
    *,
    population: int = 40,
    generations: int = 60,
    seed: int = 0,
) -> NSGAFront:
    """NSGA-II on ``metrics(X) -> (y, x, violation)`` over ``space``: ``population`` individuals for
    ``generations`` generations; the non-dominated feasible points of everything evaluated are returned
    (an archive: a point that left the population is not lost)."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    seen: list[tuple[NDArray, NDArray, NDArray, NDArray]] = []
    history: list[dict[str, Any]] = []
    count = [0]

    class _Front(Problem):
        def __init__(self) -> None:
            super().__init__(n_var=space.dim, n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)

        def _evaluate(self, U, out, *args, **kwargs):  # noqa: ANN001 - pymoo's signature
            U = np.clip(np.atleast_2d(np.asarray(U, dtype=float)), 0.0, 1.0)
            X = np.array([space.to_physical(u) for u in U])
            y, x, viol = (np.asarray(a, dtype=float).reshape(-1) for a in metrics(X))
            bad = ~(np.isfinite(y) & np.isfinite(x) & np.isfinite(viol))
            y, x = np.where(bad, 1e300, y), np.where(bad, 1e300, x)
            viol = np.where(bad, 1e300, viol)
            count[0] += len(U)
            seen.append((X, x, y, viol))
            feas = viol <= 0.0
            history.append(
                {
                    "evaluations": count[0],
                    "best_y": float(np.min(y[feas])) if feas.any() else np.nan,
                    "best_violation": float(np.min(viol)),
                    "feasible_fraction": float(np.mean(feas)),
                }
            )
            out["F"] = np.column_stack([x, y])
            out["G"] = viol[:, None]

    minimize(
        _Front(),
        NSGA2(pop_size=int(population)),
        ("n_gen", int(generations)),
        seed=int(seed),
        verbose=False,
        save_history=False,
    )
    X = np.vstack([s[0] for s in seen])
    x = np.concatenate([s[1] for s in seen])
    y = np.concatenate([s[2] for s in seen])
    viol = np.concatenate([s[3] for s in seen])
    feas = viol <= 0.0
    X, x, y = X[feas], x[feas], y[feas]
    if len(x):
        keep = pareto_mask(np.column_stack([x, y]))
        X, x, y = X[keep], x[keep], y[keep]
        # one point per (x, y): duplicates of the archive add nothing
        _, first = np.unique(np.column_stack([x, y]), axis=0, return_index=True)
        first = np.sort(first)
        X, x, y = X[first], x[first], y[first]
        order = np.lexsort((y, x))
        X, x, y = X[order], x[order], y[order]
    return NSGAFront(x, y, X.reshape(len(x), space.dim), count[0], history)

"""A third route: multistart local search from a space-filling design (``optimise.method: multistart``).

:func:`minimise_multistart` has the signature of :func:`suspbench.optimise.pso.minimise` and returns the
same :class:`~suspbench.optimise.result.OptimiseResult` (``method == "multistart"``). It has no swarm and
no population, so its global phase shares nothing with PSO's or DE's:

1. **Design.** ``samples`` points of a scrambled Sobol sequence (``scipy.stats.qmc.Sobol``, seeded) in
   the unit cube, evaluated in batches of ``batch`` (one history row each, ``stage = "sample"``). The
   design covers every coordinate's zero band (an absent element) in proportion to its width.
2. **Starts.** The design points ranked by Deb's rules (feasible by objective, then infeasible by
   violation); up to ``starts`` of them are taken greedily, each at least ``spacing`` (unit-cube
   distance divided by sqrt(d)) from every start taken before, so that the starts lie in different
   regions rather than in one basin.
3. **Local searches.** Each start is optimised locally by :func:`suspbench.optimise.polish.polish` (the
   discrete absent/present moves and the continuous SLSQP search: the local phase is the PSO polish's,
   so this route is independent of PSO's *global* phase and of all of DE), one history row each
   (``stage = "local"``). The best under Deb's rules of the design and of every local search is the
   result, so a start in the feasible slab of a constrained problem is never lost.

This is multi-level single linkage in its simplest form (Rinnooy Kan & Timmer 1987): the design finds
the basins, the local searches their bottoms. On landscapes whose optima sit at element bounds (the
structure search under Eq. 15) it tests whether the corner that PSO or DE settled on is the best one.
``x0``, when given, is added to the design (never worse than ``x0``).

Where it is weak (measured, tests/test_multistart.py): on landscapes of many narrow basins whose bottoms
differ little, such as Rastrigin's, the best design points lie in the broad neighbouring basins, not in
the narrow global one (2-D Rastrigin, 1024 points, 8 starts: the global minimum from 4 of 10 seeds; 3-D,
4096 points: from none); there the swarm is the better global phase. On a few broad basins of different
depth (Shekel-10, Hartmann-3: the classic multistart benchmarks of Dixon & Szego) it finds the global
minimum from every seed with a few hundred points, and so it does on the structure search's networks.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from suspbench.errors import ConfigError
from suspbench.optimise.polish import polish
from suspbench.optimise.result import (
    BatchFun,
    OptimiseResult,
    Seed,
    deb_argbest,
    deb_better,
    history_record,
    sanitise,
)
from suspbench.optimise.space import SearchSpace

__all__ = ["DESIGN_BATCH", "minimise_multistart", "pick_starts"]

#: Design points per evaluation call (and per history row) by default.
DESIGN_BATCH = 128


def pick_starts(
    U: NDArray[np.float64], obj: NDArray[np.float64], viol: NDArray[np.float64], starts: int, spacing: float
) -> list[int]:
    """Indices of up to ``starts`` design points: Deb-best first, each ``spacing`` apart from the others.

    The distance is Euclidean in the unit cube divided by sqrt(d) (so ``spacing`` is a fraction of the
    cube's diagonal). Invalid points (non-finite objective) are never taken.

    Examples
    --------
    >>> U = np.array([[0.0, 0.0], [0.01, 0.0], [1.0, 1.0], [0.5, 0.5]])
    >>> pick_starts(U, np.array([1.0, 0.5, 3.0, 2.0]), np.zeros(4), 3, 0.1)
    [1, 3, 2]
    """
    order = np.lexsort((obj, viol))  # violation first, then objective: Deb's rules on a sanitised batch
    d = U.shape[1]
    taken: list[int] = []
    for i in order:
        if not np.isfinite(obj[i]) or not np.isfinite(viol[i]):
            continue
        if taken and np.min(np.linalg.norm(U[taken] - U[i], axis=1)) / math.sqrt(d) < spacing:
            continue
        taken.append(int(i))
        if len(taken) == starts:
            break
    return taken


def minimise_multistart(
    fun: BatchFun,
    space: SearchSpace,
    *,
    seed: Seed,
    samples: int = 1024,
    starts: int = 16,
    spacing: float = 0.1,
    batch: int = DESIGN_BATCH,
    polish_method: str = "slsqp",
    constraint_fn: BatchFun | None = None,
    callback: Callable[[dict[str, Any]], bool | None] | None = None,
    x0: NDArray[np.float64] | None = None,
) -> OptimiseResult:
    """Minimise ``fun`` over ``space`` by local searches from the best points of a Sobol design.

    Parameters
    ----------
    fun : batched ``fun(X) -> (objective, violation)``, X of shape (n, d) in physical units.
    space : the search space.
    seed : seeds the scrambling of the Sobol sequence (an int, a SeedSequence or a Generator).
    samples : design size (a power of 2 keeps the Sobol sequence balanced; others are allowed).
    starts : local searches at most.
    spacing : least distance between two starts, as a fraction of the unit cube's diagonal.
    batch : design points per evaluation call (and per history row).
    polish_method : the continuous local method (:data:`suspbench.optimise.polish.POLISH_METHODS`).
    constraint_fn : optional cheap extra violation.
    callback : called with each history record; returning True stops the run.
    x0 : optional physical point (d,) added to the design.

    Returns
    -------
    OptimiseResult
        ``method = "multistart"``; ``iterations`` is the number of local searches run;
        ``settings["local_funs"]`` holds every local search's final objective (its spread across the
        starts shows how many basins the design found).

    Examples
    --------
    Himmelblau's function (four global minima, f = 0, one of them at (3, 2)):

    >>> space = SearchSpace([-5.0, -5.0], [5.0, 5.0], "linear")
    >>> def himmelblau(X):
    ...     x, y = X[:, 0], X[:, 1]
    ...     return (x**2 + y - 11) ** 2 + (x + y**2 - 7) ** 2, np.zeros(len(X))
    >>> r = minimise_multistart(himmelblau, space, seed=0, samples=64, starts=4)
    >>> r.method, bool(r.fun < 1e-10), r.iterations
    ('multistart', True, 4)
    """
    for name, value, least in (("samples", samples, 1), ("starts", starts, 1), ("batch", batch, 1)):
        if int(value) != value or value < least:
            raise ConfigError(f"optimise.multistart.{name}", value, f"an integer >= {least}")
    if not 0.0 <= spacing < 1.0:
        raise ConfigError("optimise.multistart.spacing", spacing, "0 <= spacing < 1")
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    d = space.dim
    from scipy.stats import qmc  # here: importing scipy.stats costs a third of a second

    sampler = qmc.Sobol(d, scramble=True, seed=rng)
    with warnings.catch_warnings():  # "balance properties ... require n to be a power of 2"
        warnings.simplefilter("ignore", UserWarning)
        U = sampler.random(int(samples))
    if x0 is not None:
        U = np.vstack([space.to_unit(np.asarray(x0, dtype=float))[None, :], U])
    history: list[dict[str, Any]] = []
    objs, viols = np.empty(len(U)), np.empty(len(U))
    best = (math.inf, math.inf)
    best_u = U[0].copy()
    evaluations = n_invalid = n_infeasible = 0
    stopped = False

    def notify() -> bool:  # the callback sees the history row plus the best point, as PSO's does
        if callback is None:
            return False
        return bool(callback({**history[-1], "x": space.to_physical(best_u), "violation": best[1]}))

    for lo in range(0, len(U), int(batch)):
        chunk = U[lo : lo + int(batch)]
        X = space.to_physical(chunk)
        extra = constraint_fn(X) if constraint_fn is not None else None
        obj, viol, invalid = sanitise(fun(X), len(chunk), extra)
        objs[lo : lo + len(chunk)], viols[lo : lo + len(chunk)] = obj, viol
        evaluations += len(chunk)
        n_invalid += int(invalid.sum())
        n_infeasible += int(np.sum(~invalid & (viol > 0.0)))
        j = deb_argbest(obj, viol)  # the chunk's first best, if strictly better: a scan in order ends there
        if deb_better(obj[j], viol[j], *best):
            best, best_u = (float(obj[j]), float(viol[j])), chunk[j].copy()
        history.append(history_record(len(history), best, obj, viol, invalid, evaluations, stage="sample"))
        if notify():
            stopped = True
            break
    constrained = n_infeasible > 0
    local_funs: list[float] = []
    chosen = [] if stopped else pick_starts(U, objs, viols, int(starts), float(spacing))
    for i in chosen:
        out = polish(
            fun,
            space,
            U[i],
            start=(float(objs[i]), float(viols[i])),
            constrained=constrained,
            method=polish_method,
            constraint_fn=constraint_fn,
        )
        evaluations += out.evaluations
        n_invalid += out.n_invalid
        n_infeasible += out.n_infeasible
        local_funs.append(float(out.fun) if out.violation <= 0.0 else math.nan)
        if deb_better(out.fun, out.violation, *best):
            best, best_u = (float(out.fun), float(out.violation)), out.unit_x.copy()
        history.append(
            history_record(
                len(history), best, out.objectives, out.violations, out.invalid, evaluations, stage="local"
            )
        )
        if notify():
            stopped = True
            break
    x = space.to_physical(best_u)
    return OptimiseResult(
        x=x,
        fun=best[0],
        violation=best[1],
        feasible=bool(best[1] <= 0.0),
        evaluations=evaluations,
        iterations=len(local_funs),
        history=history,
        message="callback" if stopped else "starts",
        method="multistart",
        wall_s=time.perf_counter() - t0,
        at_bounds=space.at_bounds(x),
        unit_x=best_u,
        n_invalid=n_invalid,
        n_infeasible=n_infeasible,
        settings={
            "samples": int(samples),
            "starts": int(starts),
            "spacing": float(spacing),
            "polish_method": polish_method,
            "local_funs": local_funs,
        },
    )

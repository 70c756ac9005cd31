"""Cross-check optimiser: ``scipy.optimize.differential_evolution`` on the same unit cube and rules as PSO.

:func:`minimise_de` takes the same ``fun(X) -> (objective, violation)`` and
:class:`~suspbench.optimise.space.SearchSpace` as :func:`suspbench.optimise.pso.minimise` and returns the
same :class:`~suspbench.optimise.result.OptimiseResult` (``method == "de"``).

How it maps onto scipy
----------------------
* DE searches the unit cube ``[0, 1]^d`` (``bounds = [(0, 1)] * d``); ``space.to_physical`` turns each
  trial into physical values, so log scaling and the zero floor behave exactly as in PSO.
* ``vectorized=True`` (with ``updating="deferred"``): scipy hands over the whole trial population as an
  array of shape ``(d, S)``; it is transposed to ``(S, d)`` and ``fun`` is called **once per generation**.
* Constraints: the violation is passed to scipy as one ``NonlinearConstraint(violation, -inf, 0)``.
  scipy then applies Lampinen's rule, which for a single constraint component is exactly Deb's
  feasibility rule used by PSO (feasible beats infeasible, feasible by objective, infeasible by
  violation). No penalty weight has to be chosen, and objective and violation are never mixed.
  scipy asks for constraints and objective in separate calls (the objective only for the feasible
  trials), so both are served from a memo of one ``fun`` evaluation keyed by the exact unit-cube trial
  vector: ``fun`` is evaluated once per distinct point, in one batched call per generation (a trial that
  repeats an evaluated point is not re-evaluated, so a batch can be shorter than the population). The
  memo lives for one run and grows with the number of evaluations (~200 bytes each). scipy's one-point
  probe of the constraint at start-up (it only learns the output size) is answered without evaluating.
* Non-finite objectives/violations are sanitised as in PSO (:func:`~suspbench.optimise.result.sanitise`):
  they become infeasible with the worst violation.
* ``polish=True`` (``optimise.polish``) keeps **scipy's own polish**, deliberately not the PSO polish
  (:mod:`suspbench.optimise.polish`), so that the two optimisers of the cross-check share the objective
  but not a local-search code path: scipy's rule (``L-BFGS-B`` without constraints, ``trust-constr``
  with them), with scipy's finite differences, one point at a time, from DE's best member. The one
  change: the constraint counts as absent when no evaluated point violated it (``constraints: none``),
  so ``L-BFGS-B`` is used there (scipy would take ``trust-constr`` because a constraint object exists).
  scipy keeps the polished point only if it lowers the objective; here it must also win under Deb's
  rules against the best DE member. DE's population, not its polish, decides which elements are
  exactly 0 (the polish moves in the box and sees a flat gradient on the zero band); the polish
  evaluations are counted and get one ``history`` row (``stage = "polish"``).
* ``seed`` seeds a ``numpy.random.Generator`` passed to scipy (``rng=`` on scipy >= 1.15); the same
  seed gives the same result.
* Population size is scipy's: ``popsize * d`` members. ``tol``/``atol`` are scipy's convergence test
  on the spread of population energies (only active once every member is feasible).

History: one record per generation (``iteration`` 0 = initial population), with the same keys as PSO;
``best_objective`` is the best-so-far under Deb's rules, ``mean_objective`` and ``feasible_fraction``
refer to that generation's trial population.
"""

from __future__ import annotations

import inspect
import math
import time
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import NonlinearConstraint, differential_evolution, minimize

from suspbench.errors import ConfigError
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

__all__ = ["minimise_de"]

_HAS_RNG_KW = "rng" in inspect.signature(differential_evolution).parameters


class _Memo:
    """Evaluates ``fun`` once per distinct unit-cube point and serves objective and violation from it."""

    def __init__(self, fun: BatchFun, space: SearchSpace, constraint_fn: BatchFun | None):
        self.fun = fun
        self.space = space
        self.constraint_fn = constraint_fn
        self.cache: dict[bytes, tuple[float, float, bool]] = {}  # grows with the number of evaluations
        self.evaluations = 0
        self.n_invalid = 0
        self.n_infeasible = 0
        self.history: list[dict[str, Any]] = []
        self.best = (math.inf, math.inf)  # (objective, violation) of the Deb-best so far
        self.best_u: NDArray[np.float64] | None = None
        self.started = False  # set by the first batched (2-D) call
        self.log: list[tuple[float, float, bool]] = []  # every new evaluation, in order (for the polish row)

    def lookup(self, U: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
        """``U`` of shape (S, d) -> objective, violation, invalid (S,); evaluates only the misses."""
        keys = [row.tobytes() for row in U]
        miss = [i for i, k in enumerate(keys) if k not in self.cache]
        if miss:
            # de-duplicate within the batch, keep first occurrence order (deterministic)
            seen: dict[bytes, int] = {}
            for i in miss:
                seen.setdefault(keys[i], i)
            idx = np.fromiter(seen.values(), dtype=int)
            X = self.space.to_physical(U[idx])
            raw = self.fun(X)
            extra = self.constraint_fn(X) if self.constraint_fn is not None else None
            obj, viol, invalid = sanitise(raw, idx.size, extra)
            self.evaluations += idx.size
            self.n_invalid += int(invalid.sum())
            self.n_infeasible += int(np.sum(~invalid & (viol > 0.0)))
            for j, i in enumerate(idx):
                self.cache[keys[i]] = (float(obj[j]), float(viol[j]), bool(invalid[j]))
                self.log.append(self.cache[keys[i]])
            # the batch's first Deb-best replaces the best so far if strictly better: what a scan in
            # order, replacing on every strict improvement, ends with
            j = deb_argbest(obj, viol)
            if self.best_u is None or deb_better(obj[j], viol[j], *self.best):
                self.best = (float(obj[j]), float(viol[j]))
                self.best_u = U[idx[j]].copy()
        hits = [self.cache[k] for k in keys]
        obj = np.array([h[0] for h in hits], dtype=float)
        viol = np.array([h[1] for h in hits], dtype=float)
        invalid = np.array([h[2] for h in hits], dtype=bool)
        return obj, viol, invalid

    def record(self, obj, viol, invalid, stage: str = "swarm") -> None:
        self.history.append(
            history_record(len(self.history), self.best, obj, viol, invalid, self.evaluations, stage=stage)
        )

    # scipy-facing callables: x has shape (d, S) when vectorised, (d,) for single points
    def constraint(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:
            if not self.started:
                # scipy's constraint wrapper probes one point only to learn the number of constraint
                # components; answer without spending an evaluation (the value is not used).
                return np.zeros(1)
            _, viol, _ = self.lookup(x[None, :])
            return viol
        self.started = True
        U = np.ascontiguousarray(x.T)
        obj, viol, invalid = self.lookup(U)
        if U.shape[0]:
            self.record(obj, viol, invalid)  # one batched constraint call = one generation's trials
        return viol[None, :]

    def objective(self, x: NDArray[np.float64]) -> NDArray[np.float64] | float:
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:
            obj, _, _ = self.lookup(x[None, :])
            return float(obj[0])
        obj, _, _ = self.lookup(np.ascontiguousarray(x.T))
        return obj


def minimise_de(
    fun: BatchFun,
    space: SearchSpace,
    *,
    seed: Seed,
    maxiter: int = 1000,
    popsize: int = 15,
    tol: float = 0.01,
    atol: float = 0.0,
    mutation: float | tuple[float, float] = (0.5, 1.0),
    recombination: float = 0.7,
    strategy: str = "best1bin",
    init: str = "latinhypercube",
    polish: bool = False,
    constraint_fn: BatchFun | None = None,
    callback: Callable[[dict[str, Any]], bool | None] | None = None,
    bound_tol: float = 1e-3,
    x0: NDArray[np.float64] | None = None,
) -> OptimiseResult:
    """Minimise ``fun`` over ``space`` with scipy's differential evolution (see module docstring).

    The second, independent optimiser: the same problem interface and result type as
    :func:`suspbench.optimise.pso.minimise`, so that an optimum can be confirmed by two methods.

    Parameters
    ----------
    fun, space, constraint_fn, bound_tol
        As in :func:`suspbench.optimise.pso.minimise` (batched ``fun(X) -> (objective, violation)``).
    seed : int or SeedSequence
        Seed of the generator passed to scipy; the same seed gives the same result.
    maxiter, popsize, tol, atol, mutation, recombination, strategy, init
        Passed to ``scipy.optimize.differential_evolution`` (``vectorized=True``: one call of ``fun`` per
        generation).
    polish : bool
        scipy's own polish (L-BFGS-B, or trust-constr when a constraint ever bit); the project's polish
        is :func:`suspbench.optimise.polish.polish`, run by :func:`suspbench.optimise.solve.solve`.
    callback : callable, optional
        Receives the generation's history record plus ``"x"`` and ``"violation"`` of the best point;
        returning True stops the run.
    x0 : array, optional
        A physical point ``(d,)`` put into the initial population (scipy's ``x0``); the result is
        never worse than it.

    Returns
    -------
    OptimiseResult
        With ``method = "de"`` and scipy's stop message; the best point by Deb's rules over every
        evaluated point (not only scipy's final population).

    Examples
    --------
    The shifted sphere of :func:`suspbench.optimise.pso.minimise`: the same minimum.

    >>> space = SearchSpace([-1.0, -1.0], [1.0, 1.0], "linear", names=("x", "y"))
    >>> sphere = lambda X: ((X - [0.3, -0.2]) ** 2).sum(axis=1)
    >>> res = minimise_de(sphere, space, seed=1, maxiter=60, popsize=10)
    >>> res.method, res.x.round(6).tolist(), bool(res.fun < 1e-12)
    ('de', [0.3, -0.2], True)
    """
    if not (isinstance(maxiter, int | np.integer) and maxiter >= 0):
        raise ConfigError("maxiter", maxiter, "an integer >= 0")
    if not (isinstance(popsize, int | np.integer) and popsize >= 1):
        raise ConfigError("popsize", popsize, "an integer >= 1")
    t0 = time.perf_counter()
    memo = _Memo(fun, space, constraint_fn)
    d = space.dim
    polish_info: dict[str, Any] = {}

    def de_callback(intermediate_result=None) -> bool:  # scipy introspects this parameter name
        if callback is None or memo.best_u is None:
            return False
        rec = dict(memo.history[-1])
        rec["x"] = space.to_physical(memo.best_u)
        rec["violation"] = memo.best[1]
        return bool(callback(rec))

    def scipy_polish(func, x0, bounds, constraints):
        """scipy's own polish rule, with a constraint that never bit counted as absent."""
        memo.log.clear()
        before = memo.evaluations
        method = "trust-constr" if memo.n_infeasible else "L-BFGS-B"
        kw = {"constraints": constraints} if method == "trust-constr" else {}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # trust-constr's quasi-Newton / SVD notices
            res = minimize(func, x0, method=method, bounds=bounds, **kw)
        polish_info.update(method=f"scipy {method}", evaluations=memo.evaluations - before)
        polish_info["message"] = str(res.message)
        return res

    rng = np.random.default_rng(seed)
    rng_kw = {"rng": rng} if _HAS_RNG_KW else {"seed": rng}
    res = differential_evolution(
        memo.objective,
        bounds=[(0.0, 1.0)] * d,
        strategy=strategy,
        maxiter=int(maxiter),
        popsize=int(popsize),
        tol=tol,
        atol=atol,
        mutation=mutation,
        recombination=recombination,
        init=init,
        x0=None if x0 is None else space.to_unit(np.asarray(x0, dtype=float)),
        polish=scipy_polish if polish else False,
        updating="deferred",
        vectorized=True,
        constraints=NonlinearConstraint(memo.constraint, -np.inf, 0.0),
        callback=de_callback if callback is not None else None,
        **rng_kw,
    )
    swarm_best = memo.history[-1]["best_objective"] if memo.history else math.nan
    if polish:
        log = np.array(memo.log, dtype=float).reshape(-1, 3)
        memo.record(log[:, 0], log[:, 1], log[:, 2].astype(bool), stage="polish")
        polish_info["improvement"] = float(swarm_best - memo.history[-1]["best_objective"])
    # the memo's Deb-best covers every evaluated point, DE members and polish alike (scipy's own pick
    # may be a polished point that is infeasible or only better by objective)
    u = memo.best_u if memo.best_u is not None else np.clip(np.asarray(res.x, float), 0.0, 1.0)
    obj_u, viol_u = memo.best
    x_best = space.to_physical(u)
    return OptimiseResult(
        x=x_best,
        fun=float(obj_u),
        violation=float(viol_u),
        feasible=bool(viol_u <= 0.0),
        history=memo.history,
        evaluations=memo.evaluations,
        iterations=int(res.nit),
        wall_s=time.perf_counter() - t0,
        at_bounds=space.at_bounds(x_best, bound_tol),
        unit_x=np.asarray(u, dtype=float).copy(),
        n_invalid=memo.n_invalid,
        n_infeasible=memo.n_infeasible,
        message=str(res.message),
        method="de",
        polish=polish_info or None,
        settings={
            "seed": seed if isinstance(seed, int | None) else repr(seed),
            "maxiter": int(maxiter),
            "popsize": int(popsize),
            "tol": float(tol),
            "atol": float(atol),
            "mutation": mutation,
            "recombination": float(recombination),
            "strategy": strategy,
            "init": init,
            "polish": bool(polish),
        },
    )

"""The configured optimisation: restarts of PSO, DE or multistart, each polished, the best kept.

:func:`solve` takes the settings model (:class:`~suspbench.config.schema.OptimiseConfig`) and returns one
:class:`~suspbench.optimise.result.OptimiseResult` with the evidence of optimality attached:

* ``optimise.restarts`` independent runs, run ``k`` seeded with child ``k`` of
  ``numpy.random.SeedSequence(optimise.seed)`` (so restarts = 4 contains the runs of restarts = 2, and
  the same seed gives the same result however many workers the runner uses: the restarts of a job run
  one after the other inside it);
* each run polished when ``optimise.polish`` is true: PSO by :func:`suspbench.optimise.polish.polish`,
  DE by scipy's own polish (the cross-check shares the objective, not the local search); a multistart
  run (:mod:`suspbench.optimise.multistart`) is local searches already, and nothing is added to it;
* the best run under Deb's rules is the result; ``restart_funs`` / ``restart_violations`` keep every
  run's final point, from which ``objective_spread``, ``agreement`` and the one-line ``optimality`` note
  are derived;
* the history is one curve: the runs' rows one after another (``restart``, ``stage``), the iteration
  and evaluation counts running on, ``best_objective`` / ``best_violation`` the best over everything
  so far (so they never rise).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from suspbench.errors import ConfigError
from suspbench.optimise.polish import polish
from suspbench.optimise.profile import Profile
from suspbench.optimise.result import BatchFun, OptimiseResult, deb_argbest, history_record, sanitise
from suspbench.optimise.space import SearchSpace

__all__ = ["restart_seeds", "solve"]


def restart_seeds(seed: int, restarts: int) -> list[np.random.SeedSequence]:
    """Seeds of the independent runs: the first ``restarts`` children of ``SeedSequence(seed)``."""
    return np.random.SeedSequence(int(seed)).spawn(int(restarts))


def _polish_pso(fun: BatchFun, space: SearchSpace, run: OptimiseResult, method: str) -> OptimiseResult:
    """Polish one PSO run's best point and fold the polish into the run (evaluations, history, x)."""
    p = polish(
        fun,
        space,
        run.unit_x,
        start=(run.fun, run.violation),
        constrained=run.n_infeasible > 0,
        method=method,
    )
    evaluations = run.evaluations + p.evaluations
    row = history_record(
        run.history[-1]["iteration"] + 1 if run.history else 0,
        (p.fun, p.violation),
        p.objectives,
        p.violations,
        p.invalid,
        evaluations,
        stage="polish",
    )
    x = space.to_physical(p.unit_x)
    before = run.history[-1]["best_objective"] if run.history else math.nan
    run.polish = {
        "method": method,
        "evaluations": p.evaluations,
        "calls": p.calls,
        "improvement": float(before - row["best_objective"]),
        "message": p.message,
    }
    run.x, run.unit_x, run.fun, run.violation = x, p.unit_x, p.fun, p.violation
    run.feasible = bool(p.violation <= 0.0)
    run.at_bounds = space.at_bounds(x)
    run.evaluations = evaluations
    run.n_invalid += p.n_invalid
    run.n_infeasible += p.n_infeasible
    run.history = [*run.history, row]
    return run


def _profile(fun: BatchFun, space: SearchSpace, settings: Any, constraint_fn: BatchFun | None):
    """The :class:`~suspbench.optimise.profile.Profile` of ``settings.profile`` (a name), or None."""
    name = getattr(settings, "profile", None)
    if name is None or (space.dim == 1 and tuple(space.names or ()) == (name,)):
        return None  # nothing to profile, or the whole search is that coordinate (e.g. the tuned damper)
    names = tuple(space.names or ())
    if name not in names:
        raise ConfigError("optimise.profile", name, f"one of the tuned coordinates ({', '.join(names)})")
    if settings.method != "pso":
        raise ConfigError(
            "optimise.profile",
            name,
            "optimise.method: pso (DE and multistart stay in the full space: other routes)",
        )
    return Profile(fun, space, names.index(name), constraint_fn=constraint_fn)


def _unprofile(prof: Profile, fun: BatchFun, space: SearchSpace, run: OptimiseResult) -> OptimiseResult:
    """A run over the profiled space, put back into the full space: the inner optimum of its best point,
    its evaluations counted as the inner search's (``prof.cost`` per candidate), its history likewise."""
    x = prof.full(run.x)
    extra = prof.constraint_fn(x[None, :]) if prof.constraint_fn is not None else None
    obj, viol, _ = sanitise(fun(x[None, :]), 1, extra)
    run.x, run.unit_x = x, space.to_unit(x)
    run.fun, run.violation = float(obj[0]), float(viol[0])
    run.feasible = bool(run.violation <= 0.0)
    run.at_bounds = space.at_bounds(x)
    run.evaluations = run.evaluations * prof.cost + 1
    run.history = [{**h, "evaluations": h["evaluations"] * prof.cost} for h in run.history]
    run.settings = {
        **run.settings,
        "profile": {
            "coordinate": prof.name,
            "coarse": prof.coarse,
            "iterations": prof.iterations,
            "evaluations_per_candidate": prof.cost,
        },
    }
    # the counts of the inner search (the swarm saw only each line's best)
    run.n_invalid, run.n_infeasible = prof.take_counts()
    return run


def solve(
    fun: BatchFun,
    space: SearchSpace,
    settings: Any,
    *,
    callback: Callable[[dict[str, Any]], bool | None] | None = None,
    constraint_fn: BatchFun | None = None,
    x0: Any = None,
) -> OptimiseResult:
    """Run ``settings.restarts`` polished PSO or DE runs on ``fun`` over ``space``; keep the best.

    Parameters
    ----------
    fun : batched ``fun(X) -> (objective, violation)`` (see :func:`suspbench.optimise.pso.minimise`).
    space : the search space.
    settings : an :class:`~suspbench.config.schema.OptimiseConfig` (``method``, ``seed``, ``restarts``,
        ``polish``, ``polish_method``, ``pso``, ``de``); its ``pso`` / ``de`` fields are passed to the
        optimiser as they are.
    callback : called after every swarm evaluation of every run with its history record (``restart``
        says which run); returning True stops the run and skips the remaining restarts.
    constraint_fn : optional cheap extra violation.
    x0 : optional physical point (d,) put into the first run's initial swarm / population only (the
        other restarts stay independent evidence); the result is never worse than ``x0``. The nested
        positive-real search seeds degree n with the degree n - 1 optimum this way.

    Returns
    -------
    OptimiseResult
        The best run, with ``restarts``, ``restart_funs``, ``restart_violations``, ``best_restart`` and
        the combined ``history`` and ``evaluations`` of all runs.
    """
    from suspbench.optimise.de import minimise_de
    from suspbench.optimise.multistart import minimise_multistart
    from suspbench.optimise.pso import minimise

    t0 = time.perf_counter()
    prof = _profile(fun, space, settings, constraint_fn)
    run_fun, run_space = (prof, prof.reduced) if prof is not None else (fun, space)
    runs: list[OptimiseResult] = []
    for k, ss in enumerate(restart_seeds(settings.seed, settings.restarts)):

        def cb(rec: dict[str, Any], k: int = k) -> bool | None:
            return callback({**rec, "restart": k}) if callback is not None else None

        kw = {"callback": cb if callback is not None else None, "constraint_fn": constraint_fn}
        if prof is not None:  # the profiled function adds constraint_fn itself
            kw["constraint_fn"] = None
        kw["x0"] = None if k > 0 or x0 is None else x0 if prof is None else prof.reduce(x0)
        if settings.method == "pso":
            run = minimise(run_fun, run_space, seed=ss, **kw, **settings.pso.model_dump())
            if prof is not None:
                run = _unprofile(prof, fun, space, run)
            if settings.polish:
                run = _polish_pso(fun, space, run, settings.polish_method)
        elif settings.method == "multistart":  # its local searches are the polish: nothing added
            ms = settings.multistart.model_dump()
            run = minimise_multistart(fun, space, seed=ss, polish_method=settings.polish_method, **kw, **ms)
        else:
            run = minimise_de(fun, space, seed=ss, polish=settings.polish, **kw, **settings.de.model_dump())
        runs.append(run)
        if run.message == "callback":
            break

    history: list[dict[str, Any]] = []
    evaluations = n_invalid = n_infeasible = 0
    best_f, best_v = math.nan, math.inf
    for k, run in enumerate(runs):
        offset = len(history)
        for rec in run.history:
            f = rec["best_objective"]
            best_f = f if math.isnan(best_f) else (best_f if math.isnan(f) else min(best_f, f))
            best_v = min(best_v, rec["best_violation"])
            history.append(
                {
                    **rec,
                    "iteration": offset + rec["iteration"],
                    "restart": k,
                    "evaluations": evaluations + rec["evaluations"],
                    "best_objective": best_f,
                    "best_violation": best_v,
                }
            )
        evaluations += run.evaluations
        n_invalid += run.n_invalid
        n_infeasible += run.n_infeasible
    funs = [float(r.fun) for r in runs]
    viols = [float(r.violation) for r in runs]
    b = deb_argbest(funs, viols)
    best = runs[b]
    return OptimiseResult(
        x=best.x,
        fun=best.fun,
        violation=best.violation,
        feasible=best.feasible,
        evaluations=evaluations,
        iterations=best.iterations,
        history=history,
        message=best.message,
        method=best.method,
        wall_s=time.perf_counter() - t0,
        at_bounds=best.at_bounds,
        unit_x=best.unit_x,
        n_invalid=n_invalid,
        n_infeasible=n_infeasible,
        settings={
            **best.settings,
            "seed": int(settings.seed),
            "restarts": int(settings.restarts),
            "polish": bool(settings.polish),
            "polish_method": settings.polish_method if settings.method != "de" else "scipy",
            "restart_seed": f"SeedSequence({int(settings.seed)}).spawn({int(settings.restarts)})[{b}]",
        },
        restarts=len(runs),
        restart_funs=funs,
        restart_violations=viols,
        best_restart=b,
        polish=best.polish,
    )

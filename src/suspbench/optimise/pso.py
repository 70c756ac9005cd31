"""Particle swarm optimisation (paper Section 3, Eqs. 11-12) in the unit cube, with Deb's feasibility rules.

The optimiser knows nothing of what it optimises. It sees a :class:`~suspbench.optimise.space.SearchSpace`
and a *batched* function ``fun(X) -> (objective, violation)`` with ``X`` the whole swarm in physical units,
shape ``(n, d)``; it is called once for the initial swarm and once per iteration.

Algorithm (gbest PSO, synchronous update)
-----------------------------------------
Positions ``X`` and velocities ``V`` live in ``[0, 1]^d`` (so one velocity clamp fits every parameter,
whatever its physical range or scaling). Per iteration::

    V <- inertia * V + d1 * r1 * (Pbest - X) + d2 * r2 * (Gbest - X)      (Eq. 11)
    V <- clip(V, -velocity_clamp, +velocity_clamp)
    X <- X + V                                                             (Eq. 12)
    X <- boundary(X)                     # reflect | clip | random
    objective, violation <- fun(space.to_physical(X))
    Pbest, Gbest <- Deb-better of old and new

``r1``, ``r2`` are drawn per particle and per dimension from ``numpy.random.default_rng(seed)``; no
global random state is touched, so a seed gives a bit-identical run.

Defaults
--------
* ``inertia = 0.7298``, ``d1 = d2 = 1.49618``: the constriction coefficients of Clerc & Kennedy (2002),
  the reference [42] the paper cites without giving values (chi = 0.72984 for phi = 4.1, d = chi*phi/2).
* ``velocity_clamp = 0.2``: at most a fifth of each range per step.
* ``boundary = "reflect"``: see :func:`minimise`.
* ``init = "lhs"``: Latin hypercube, one particle per stratum of every coordinate, so even 40 particles
  cover every part of each range (uniform sampling leaves gaps and clumps at this swarm size).

Comparison
----------
Deb's feasibility rules and the sanitising of non-finite values live in
:mod:`suspbench.optimise.result` (shared with DE, the polish and the restarts driver). The result is an
:class:`~suspbench.optimise.result.OptimiseResult`. Restarts and the local polish are the driver's
business (:func:`suspbench.optimise.solve.solve`); :func:`minimise` is one swarm.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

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

__all__ = ["BOUNDARY_POLICIES", "INIT_METHODS", "latin_hypercube", "minimise"]

BOUNDARY_POLICIES = ("reflect", "clip", "random")
INIT_METHODS = ("lhs", "uniform")


def latin_hypercube(rng: np.random.Generator, n: int, d: int) -> NDArray[np.float64]:
    """``n`` points in ``[0, 1)^d``, exactly one in each of the ``n`` strata of every coordinate."""
    strata = rng.permuted(np.tile(np.arange(n, dtype=float), (d, 1)), axis=1).T
    return (strata + rng.random((n, d))) / n


def _improved(new: tuple[float, float], ref: tuple[float, float], tol: float) -> bool:
    """Stall test: has (objective, violation) improved on ``ref`` by more than ``tol`` (Deb-aware)?"""
    (fo, fv), (ro, rv) = new, ref
    if fv <= 0.0 and rv > 0.0:
        return True
    if fv <= 0.0:
        return ro - fo > tol
    if rv <= 0.0:
        return False
    return rv - fv > tol


def _check_settings(particles, iterations, inertia, d1, d2, velocity_clamp, boundary, init, stall_iterations):
    if not (isinstance(particles, int | np.integer) and particles >= 1):
        raise ConfigError("particles", particles, "an integer >= 1")
    if not (isinstance(iterations, int | np.integer) and iterations >= 0):
        raise ConfigError("iterations", iterations, "an integer >= 0")
    for name, v in (("inertia", inertia), ("d1", d1), ("d2", d2)):
        if not (np.isfinite(v) and v >= 0):
            raise ConfigError(name, v, "a finite number >= 0")
    if velocity_clamp is not None and not (np.isfinite(velocity_clamp) and velocity_clamp > 0):
        raise ConfigError("velocity_clamp", velocity_clamp, "a positive fraction of the range, or None")
    if boundary not in BOUNDARY_POLICIES:
        raise ConfigError("boundary", boundary, " | ".join(BOUNDARY_POLICIES))
    if init not in INIT_METHODS:
        raise ConfigError("init", init, " | ".join(INIT_METHODS))
    if stall_iterations is not None and not (
        isinstance(stall_iterations, int | np.integer) and stall_iterations >= 1
    ):
        raise ConfigError("stall_iterations", stall_iterations, "an integer >= 1, or None")


# ---------------------------------------------------------------------------------------------------------
def minimise(
    fun: BatchFun,
    space: SearchSpace,
    *,
    seed: Seed,
    particles: int = 40,
    iterations: int = 100,
    inertia: float = 0.7298,
    d1: float = 1.49618,
    d2: float = 1.49618,
    velocity_clamp: float | None = 0.2,
    boundary: Literal["reflect", "clip", "random"] = "reflect",
    init: Literal["lhs", "uniform"] = "lhs",
    stall_iterations: int | None = None,
    stall_tol: float = 0.0,
    constraint_fn: BatchFun | None = None,
    callback: Callable[[dict[str, Any]], bool | None] | None = None,
    bound_tol: float = 1e-3,
    constraint_handling: Literal["epsilon", "deb"] = "epsilon",
    epsilon_fraction: float = 0.5,
    x0: NDArray[np.float64] | None = None,
) -> OptimiseResult:
    """Minimise ``fun`` over ``space`` with a gbest particle swarm.

    Parameters
    ----------
    fun : ``fun(X) -> objective`` or ``-> (objective, violation)``, with ``X`` of shape
        ``(particles, d)`` in physical units and returns of shape ``(particles,)``; ``violation >= 0``,
        0 meaning feasible. Called exactly ``iterations + 1`` times (initial swarm + each iteration),
        fewer on an early stop.
    space : the bounds and scaling; the swarm moves in its unit cube.
    seed : seed of the ``numpy.random.default_rng`` that drives everything (initial positions and
        velocities, r1/r2, random re-draws). The same seed gives a bit-identical result.
    particles, iterations : swarm size and number of velocity/position updates.
    inertia, d1, d2 : lambda, d1, d2 of Eq. 11 (defaults: Clerc & Kennedy 2002 constriction values).
    velocity_clamp : max |V| per step as a fraction of each (unit) range; ``None`` disables it. Initial
        velocities are uniform in ``[-velocity_clamp, velocity_clamp]`` (``[-1, 1]`` if ``None``).
    boundary : what happens to a coordinate that leaves ``[0, 1]``.

        * ``"reflect"`` (default): mirrored back into the cube, velocity component reversed. It keeps
          the particle inside without losing its step length, so particles do not pile up *on* the
          bound (as with ``"clip"``, which would fake at-bound optima and collapse diversity, and for a
          zero-floor log parameter would park particles on "element absent"), yet a particle attracted
          to a bound keeps bouncing in the region next to it and can converge there (unlike
          ``"random"``, which throws it anywhere each time it overshoots). Measured (tests and 30
          seeds): with an interior optimum 0.5 % of the range below a bound, reflect finds it and
          ``"clip"`` reports a false at-bound optimum in 27 of 30 runs. The price: when the optimum is
          exactly on a bound, reflect approaches it (and the interior coordinates) more slowly than
          clip; the bound is still flagged, and 200 iterations make up the difference.
        * ``"clip"``: put on the bound, velocity component set to 0.
        * ``"random"``: re-drawn uniformly in ``[0, 1]``, velocity component set to 0.
    init : ``"lhs"`` (Latin hypercube, default) or ``"uniform"`` initial positions.
    x0 : optional physical point ``(d,)`` that replaces the first particle of the initial swarm (drawn
        as usual, so the random stream is the same with or without it). The result is then never worse
        than ``x0`` under Deb's rules (the archive keeps every evaluated point).
    stall_iterations, stall_tol : optional early stop when the best point has not improved by more
        than ``stall_tol`` (objective if feasible, violation if not; becoming feasible always counts)
        for ``stall_iterations`` consecutive iterations.
    constraint_fn : optional cheap ``constraint_fn(X) -> violation (n,)``, added to ``fun``'s violation.
    callback : called after each swarm evaluation with the history record plus ``"x"`` (physical best)
        and ``"violation"``; returning True stops the run.
    bound_tol : tolerance of :attr:`OptimiseResult.at_bounds` (default 0.1 % of each search-coordinate range).
    constraint_handling : how particles compare (the returned optimum always obeys Deb's rules on the
        true violation, taken from an archive of every evaluated point).

        * ``"epsilon"`` (default): the epsilon-constrained method (Takahama & Sakai 2005). Violations up
          to a level eps(t) count as feasible, eps(0) = the median violation of the initial swarm and
          eps(t) = eps(0) (1 - t/T_c)^2 down to 0 at T_c = ``epsilon_fraction`` x iterations; plain
          Deb's rules after that. This lets the swarm cross slightly infeasible ground instead of
          collapsing onto the first feasible plateau (for the paper's problem: the shorted network,
          which is exactly passive and exactly feasible).
        * ``"deb"``: Deb's feasibility rules throughout.

    Returns
    -------
    OptimiseResult
        The best point found (Deb's rules over every evaluated point), its objective and violation,
        evaluations, per-iteration history, the parameters at a bound and why the run stopped.

    Raises
    ------
    ConfigError
        A setting out of range (one line naming it).

    Notes
    -----
    The paper's Eqs. 11-12: ``V <- lambda V + d1 r1 (P_best - X) + d2 r2 (G_best - X)``, ``X <- X + V``
    in the unit cube of ``space`` (log scaling where the space says so). The swarm is evaluated as one
    batch per iteration: ``fun`` sees ``(particles, d)`` arrays, so a vectorised model is called
    ``iterations + 1`` times.

    Examples
    --------
    A shifted sphere: the minimum (0.3, -0.2) is found, and the same seed gives the same result.

    >>> space = SearchSpace([-1.0, -1.0], [1.0, 1.0], "linear", names=("x", "y"))
    >>> sphere = lambda X: ((X - [0.3, -0.2]) ** 2).sum(axis=1)
    >>> res = minimise(sphere, space, seed=1, particles=20, iterations=60)
    >>> res.x.round(3).tolist(), bool(res.fun < 1e-6), res.feasible, res.evaluations
    ([0.3, -0.2], True, True, 1220)
    >>> bool(minimise(sphere, space, seed=1, particles=20, iterations=60).fun == res.fun)
    True

    With the constraint x + y >= 0.5 (violation ``max(0, 0.5 - x - y)``) the optimum is the projection
    of (0.3, -0.2) on the line: (0.5, 0), objective 0.08.

    >>> cons = lambda X: (sphere(X), np.maximum(0.0, 0.5 - X[:, 0] - X[:, 1]))
    >>> res = minimise(cons, space, seed=1, particles=20, iterations=80)
    >>> res.x.round(2).tolist(), round(res.fun, 3), res.violation
    ([0.5, 0.0], 0.08, 0.0)
    """
    _check_settings(particles, iterations, inertia, d1, d2, velocity_clamp, boundary, init, stall_iterations)
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    n, d = int(particles), space.dim
    vmax = float(velocity_clamp) if velocity_clamp is not None else None

    def evaluate(U: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
        X = space.to_physical(U)
        raw = fun(X)
        extra = constraint_fn(X) if constraint_fn is not None else None
        return sanitise(raw, n, extra)

    # -- initial swarm ---------------------------------------------------------------------------------
    X = latin_hypercube(rng, n, d) if init == "lhs" else rng.random((n, d))
    v0 = vmax if vmax is not None else 1.0
    V = rng.uniform(-v0, v0, size=(n, d))
    if x0 is not None:
        X[0] = space.to_unit(np.asarray(x0, dtype=float))
    obj, viol, invalid = evaluate(X)
    evaluations, n_invalid = n, int(invalid.sum())
    n_infeasible = int(np.sum(~invalid & (viol > 0.0)))
    P, P_obj, P_viol = X.copy(), obj.copy(), viol.copy()
    if constraint_handling not in ("epsilon", "deb"):
        raise ConfigError("constraint_handling", constraint_handling, "'epsilon' or 'deb'")
    eps0 = float(np.median(viol[~invalid])) if constraint_handling == "epsilon" and (~invalid).any() else 0.0
    t_c = max(1.0, float(epsilon_fraction) * int(iterations))

    def eps_level(it: int) -> float:
        return eps0 * max(0.0, 1.0 - it / t_c) ** 2 if eps0 > 0 else 0.0

    def relaxed(v: NDArray, it: int) -> NDArray:
        e = eps_level(it)
        return np.where(v <= e, 0.0, v) if e > 0 else v

    a_best = deb_argbest(obj, viol)  # archive: best evaluated point under Deb's rules on the true violation
    A, A_obj, A_viol = X[a_best].copy(), float(obj[a_best]), float(viol[a_best])
    g = deb_argbest(P_obj, relaxed(P_viol, 0))
    history = [history_record(0, (A_obj, A_viol), obj, viol, invalid, evaluations)]

    def notify(it: int) -> bool:
        if callback is None:
            return False
        rec = dict(history[-1])
        rec["x"] = space.to_physical(A)
        rec["violation"] = float(A_viol)
        return bool(callback(rec))

    stop_reason = "iterations"
    ref = (A_obj, A_viol)
    since = 0
    done = 0
    if notify(0):
        stop_reason = "callback"
    else:
        for it in range(1, int(iterations) + 1):
            r1 = rng.random((n, d))
            r2 = rng.random((n, d))
            V = inertia * V + d1 * r1 * (P - X) + d2 * r2 * (P[g] - X)
            if vmax is not None:
                np.clip(V, -vmax, vmax, out=V)
            X = X + V
            if boundary == "reflect":
                y = np.mod(X, 2.0)
                flip = y > 1.0
                X = np.where(flip, 2.0 - y, y)
                V = np.where(flip, -V, V)
            else:
                out = (X < 0.0) | (X > 1.0)
                if out.any():
                    if boundary == "clip":
                        X = np.clip(X, 0.0, 1.0)
                    else:
                        X = np.where(out, rng.random((n, d)), X)
                    V = np.where(out, 0.0, V)

            obj, viol, invalid = evaluate(X)
            evaluations += n
            n_invalid += int(invalid.sum())
            n_infeasible += int(np.sum(~invalid & (viol > 0.0)))
            better = deb_better(obj, relaxed(viol, it), P_obj, relaxed(P_viol, it))
            P[better] = X[better]
            P_obj[better] = obj[better]
            P_viol[better] = viol[better]
            g = deb_argbest(P_obj, relaxed(P_viol, it))
            j = deb_argbest(obj, viol)
            if deb_better(obj[j], viol[j], A_obj, A_viol):
                A, A_obj, A_viol = X[j].copy(), float(obj[j]), float(viol[j])
            history.append(history_record(it, (A_obj, A_viol), obj, viol, invalid, evaluations))
            done = it
            if notify(it):
                stop_reason = "callback"
                break
            if stall_iterations is not None:
                cur = (A_obj, A_viol)
                if _improved(cur, ref, stall_tol):
                    ref, since = cur, 0
                else:
                    since += 1
                    if since >= stall_iterations:
                        stop_reason = "stall"
                        break

    if deb_better(P_obj[g], P_viol[g], A_obj, A_viol):
        A, A_obj, A_viol = P[g].copy(), float(P_obj[g]), float(P_viol[g])
    x_best = space.to_physical(A)
    return OptimiseResult(
        x=x_best,
        fun=A_obj,
        violation=A_viol,
        feasible=bool(A_viol <= 0.0),
        history=history,
        evaluations=evaluations,
        iterations=done,
        wall_s=time.perf_counter() - t0,
        at_bounds=space.at_bounds(x_best, bound_tol),
        unit_x=A.copy(),
        n_invalid=n_invalid,
        n_infeasible=n_infeasible,
        message=stop_reason,
        method="pso",
        settings={
            "seed": seed if isinstance(seed, int | None) else repr(seed),
            "particles": n,
            "iterations": int(iterations),
            "inertia": float(inertia),
            "d1": float(d1),
            "d2": float(d2),
            "velocity_clamp": vmax,
            "boundary": boundary,
            "init": init,
            "stall_iterations": stall_iterations,
            "stall_tol": float(stall_tol),
            "constraint_handling": constraint_handling,
            "epsilon_fraction": float(epsilon_fraction),
        },
    )

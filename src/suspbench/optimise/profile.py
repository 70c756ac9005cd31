"""Profiling one coordinate out of the search: an exact inner 1-D search for every candidate.

``optimise.profile: c`` makes the outer optimiser (PSO or DE) search the other coordinates only. For
each candidate it sees, the profiled coordinate is set by a deterministic inner search along that
coordinate, and the candidate scores the best (objective, violation) of that search under Deb's rules:

    F(x_rest) = best over u_k in [0, 1] of fun(x_rest, u_k)          (Deb's rules)

Why: with the rear damper ``c`` tuned together with a network under Eq. 15, every constraint is active
at Table 1's damper (ratio 1 by definition), so the feasible set is a thin slab across ``c``: measured
on the search's network 02b044ba5a789ab2 (b = 30 kg), 5 of 40,000 Latin-hypercube points are
feasible, all with ``c``'s unit coordinate in [0.590, 0.595]. A 20 x 40 or 40 x 100 x 4 swarm then never
evaluates a feasible point and stops next to the passive plateau; DE's coordinate-wise crossover
finds the slab. The inner search finds it for every candidate, because the violation along ``c`` at a
fixed network falls to the slab and rises after it (the body acceleration grows with ``c``, the
working space and tyre load fall).

Inner search (vectorised over the batch, a fixed cost per candidate)
--------------------------------------------------------------------
1. ``coarse`` equally spaced points in the unit coordinate, ends included; the Deb-best of them.
2. A golden-section search of ``iterations`` steps on the bracket of its two neighbours, comparing
   points by Deb's rules (a unimodal violation, then a unimodal objective inside the feasible part).
3. The best point seen is the candidate's value.

Cost: ``coarse + 2 + iterations`` evaluations per candidate (31 at the defaults), always the same, so
an optimiser's evaluation count is its candidate count times :attr:`Profile.cost`. The outer run is
followed by the ordinary polish in the full space (:mod:`suspbench.optimise.solve`), so the result is a
point of the original problem, never worse than the profile's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from suspbench.errors import ConfigError
from suspbench.optimise.result import BatchFun, deb_better, sanitise
from suspbench.optimise.space import SearchSpace

__all__ = ["COARSE", "DEFAULT_COST", "ITERATIONS", "Profile"]

_G = (np.sqrt(5.0) - 1.0) / 2.0
#: default inner search: coarse grid points, golden-section steps, evaluations per candidate
COARSE, ITERATIONS = 9, 20
DEFAULT_COST = COARSE + 2 + ITERATIONS


@dataclass
class Profile:
    """The profiled problem: ``fun`` over ``space`` with coordinate ``index`` set by an inner search.

    Parameters
    ----------
    fun : batched ``fun(X) -> (objective, violation)`` over the full space (physical units).
    space : the full search space.
    index : the profiled coordinate.
    constraint_fn : optional cheap extra violation (as in :func:`suspbench.optimise.pso.minimise`).
    coarse : points of the inner coarse grid (>= 3).
    iterations : golden-section steps after it (>= 0).

    Examples
    --------
    A thin feasible slab across x: feasible only for 0.49 <= x <= 0.51, objective (y - 0.3)^2 - x. The
    profiled problem is 1-D in y; the inner search puts x on the slab's upper edge.

    >>> space = SearchSpace([0.0, 0.0], [1.0, 1.0], "linear", names=("x", "y"))
    >>> def fun(X):
    ...     x, y = X[:, 0], X[:, 1]
    ...     return (y - 0.3) ** 2 - x, np.maximum(0.0, np.abs(x - 0.5) - 0.01)
    >>> prof = Profile(fun, space, index=0)
    >>> prof.reduced.names, prof.cost
    (('y',), 31)
    >>> obj, viol = prof(np.array([[0.3], [0.8]]))
    >>> obj.round(4).tolist(), viol.tolist()
    ([-0.51, -0.26], [0.0, 0.0])
    >>> prof.full(np.array([0.3])).round(4).tolist()
    [0.51, 0.3]
    """

    fun: BatchFun
    space: SearchSpace
    index: int
    coarse: int = COARSE
    iterations: int = ITERATIONS
    constraint_fn: BatchFun | None = None
    reduced: SearchSpace = field(init=False, repr=False)
    #: evaluations of non-finite (invalid) and of infeasible points since the last :meth:`take_counts`
    n_invalid: int = field(default=0, init=False)
    n_infeasible: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        d = self.space.dim
        if d < 2:  # solve() does not profile a one-coordinate search (the swarm is 1-D already)
            raise ConfigError("optimise.profile", self.index, "a search with at least two coordinates")
        if not 0 <= self.index < d:
            raise ConfigError("optimise.profile", self.index, f"a coordinate index in 0..{d - 1}")
        if self.coarse < 3 or self.iterations < 0:
            raise ConfigError(
                "optimise.profile", (self.coarse, self.iterations), "coarse >= 3, iterations >= 0"
            )
        self._keep = np.array([i for i in range(d) if i != self.index])
        self.reduced = self.space.subspace(self._keep)

    @property
    def cost(self) -> int:
        """Evaluations of ``fun`` per candidate."""
        return self.coarse + 2 + self.iterations

    @property
    def name(self) -> str | None:
        names = self.space.names
        return names[self.index] if names is not None else None

    def _units(self, U_rest: NDArray[np.float64], u_k: NDArray[np.float64]) -> NDArray[np.float64]:
        """Full unit points from the other coordinates' unit values (n, d - 1) and u_k (n,)."""
        U = np.empty((U_rest.shape[0], self.space.dim))
        U[:, self._keep] = U_rest
        U[:, self.index] = u_k
        return U

    def search(self, X_rest: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
        """Inner search for every row of ``X_rest`` (n, d - 1): objective, violation and the unit
        coordinate ``u_k`` of the best point, each (n,)."""
        X_rest = np.atleast_2d(np.asarray(X_rest, dtype=float))
        n = X_rest.shape[0]
        rows = np.arange(n)
        U_rest = self.reduced.to_unit(X_rest)  # once per search, not once per inner step

        def ev(u: NDArray) -> tuple[NDArray, NDArray]:
            """(objective, violation) at the unit coordinates ``u`` (m, n) of the profiled coordinate."""
            m = u.shape[0]
            X = self.space.to_physical(self._units(np.tile(U_rest, (m, 1)), u.reshape(-1)))
            extra = self.constraint_fn(X) if self.constraint_fn is not None else None
            obj, viol, invalid = sanitise(self.fun(X), m * n, extra)
            self.n_invalid += int(invalid.sum())
            self.n_infeasible += int(np.sum(~invalid & (viol > 0.0)))
            return obj.reshape(m, n), viol.reshape(m, n)

        grid = np.linspace(0.0, 1.0, self.coarse)
        O, V = ev(np.repeat(grid[:, None], n, axis=1))  # the coarse grid: one batch
        best = np.zeros(n, dtype=int)
        for i in range(1, self.coarse):
            best = np.where(deb_better(O[i], V[i], O[best, rows], V[best, rows]), i, best)
        bo, bv, bu = O[best, rows], V[best, rows], grid[best]

        def keep_best(u, o, v):
            nonlocal bo, bv, bu
            imp = deb_better(o, v, bo, bv)
            bo, bv, bu = np.where(imp, o, bo), np.where(imp, v, bv), np.where(imp, u, bu)

        a = grid[np.maximum(best - 1, 0)]
        b = grid[np.minimum(best + 1, self.coarse - 1)]
        x1, x2 = b - _G * (b - a), a + _G * (b - a)
        o12, v12 = ev(np.stack([x1, x2]))
        (o1, o2), (v1, v2) = o12, v12
        for _ in range(self.iterations):
            keep_best(x1, o1, v1)
            keep_best(x2, o2, v2)
            # the left point at least as good: the minimum lies in [a, x2]; else in [x1, b]
            left = ~deb_better(o2, v2, o1, v1)
            a, b = np.where(left, a, x1), np.where(left, x2, b)
            new = np.where(left, b - _G * (b - a), a + _G * (b - a))
            on, vn = (r[0] for r in ev(new[None, :]))
            x1, x2 = np.where(left, new, x2), np.where(left, x1, new)
            o1, o2 = np.where(left, on, o2), np.where(left, o1, on)
            v1, v2 = np.where(left, vn, v2), np.where(left, v1, vn)
        keep_best(x1, o1, v1)
        keep_best(x2, o2, v2)
        return bo, bv, bu

    def __call__(self, X_rest: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """The profiled batch function: ``(objective, violation)`` of each row's inner optimum."""
        obj, viol, _ = self.search(X_rest)
        return obj, viol

    def reduce(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """A full physical point (d,) without the profiled coordinate (d - 1,)."""
        return np.delete(np.asarray(x, dtype=float), self.index)

    def take_counts(self) -> tuple[int, int]:
        """``(n_invalid, n_infeasible)`` evaluations since the last call, and reset them."""
        out = (self.n_invalid, self.n_infeasible)
        self.n_invalid = self.n_infeasible = 0
        return out

    def full(self, x_rest: NDArray[np.float64]) -> NDArray[np.float64]:
        """The full physical point (d,) of one reduced point (d - 1,): the inner optimum put back."""
        x_rest = np.asarray(x_rest, dtype=float)[None, :]
        _, _, u_k = self.search(x_rest)
        return self.space.to_physical(self._units(self.reduced.to_unit(x_rest), u_k))[0]

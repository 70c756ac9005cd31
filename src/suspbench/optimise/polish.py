"""Local polish of a swarm's best point, in the unit cube of :mod:`suspbench.optimise.space`.

Like the polish of ``scipy.optimize.differential_evolution``, but aware of two things scipy's is not:
the batched objective and the *zero band* of a zero-floor log parameter (``u < zero_width`` maps to
exactly 0: the element is absent). On the band the objective is flat, and between 0 and the floor
(``upper * 1e-4``) the element changes state (short/open), so a gradient method can neither reach
"absent" nor leave it. The polish therefore alternates two kinds of move:

1. **Discrete moves** (one batched call per round): every present zero-floor element switched off
   (``u = 0``), every pair of them switched off together (a port is shorted only when two branches
   are, e.g. R1 = R2 = 0 in bridge (a)), and every absent element switched back on at five points of
   its log range (the floor, 1/4, 1/2, 3/4, the upper bound). The Deb-best candidate replaces the
   point if it is strictly better; rounds repeat until none is.
2. **A continuous local search** over the present elements, with the absent ones held at 0 and each
   present zero-floor element confined to its log segment ``[zero_width, 1]`` (the floor is a bound;
   reaching it hands the element to the next discrete round, which tries exactly 0).

and, on a constrained problem, a walk to the feasibility boundary (:func:`_boundary`: the aggregated
violation is a hinge with no gradient inside the feasible set, so the gradient method stops short of
a boundary optimum); then a final discrete round. Every evaluated point enters an archive under Deb's rules
(:mod:`suspbench.optimise.result`); the result is the archive's best, so the polish can never make
the point worse, and a constrained problem (Eq. 15) returns a feasible point whenever one was seen.

The continuous search is SLSQP by default (``method``): bounds, the constraints (only when the swarm
ever met a positive violation: with ``constraints: none`` there is none to pass) as one smooth
inequality per term when the objective gives its per-term margins (``fun.with_margins``, (n, c),
>= 0 satisfied: Eq. 15's 1 - ratio_i) and otherwise the aggregated violation as one inequality (a
hinge with no gradient inside the feasible set: SLSQP zigzags along a boundary optimum, 100 iterations
and ~1,000 evaluations where the per-term form takes ~10), and second-order finite-difference
gradients (central; three-point one-sided next to a bound) computed in **one batched call** of
``2d + 1`` points (the evaluator's cost per call is dominated by its overhead, so a gradient costs
little more than one point). ``"trust-constr"``
(same gradients, BFGS Hessian) and ``"nelder-mead"`` (bounded, derivative-free; a constraint is added
as an exact penalty) are options; see the README ("Optimiser") for the measurements behind the
default.
"""

from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import BFGS, NonlinearConstraint, minimize

from suspbench.errors import ConfigError
from suspbench.optimise.result import BatchFun, deb_argbest, deb_better, sanitise
from suspbench.optimise.space import SearchSpace

__all__ = ["POLISH_METHODS", "PolishOutcome", "polish"]

POLISH_METHODS = ("slsqp", "trust-constr", "nelder-mead")
#: Unit-coordinate positions (within the log segment) at which an absent element is switched back on.
SWITCH_ON_AT = (0.0, 0.25, 0.5, 0.75, 1.0)


@dataclass
class PolishOutcome:
    """What :func:`polish` did.

    Attributes
    ----------
    unit_x : the polished point (unit cube), the Deb-best of the start and every polish evaluation.
    fun, violation : its objective and violation.
    evaluations, n_invalid, n_infeasible : points evaluated by the polish, and how many were
        invalid (non-finite) / valid but infeasible.
    objectives, violations, invalid : every polish evaluation, in order (for the history row).
    calls : batched calls made to ``fun``.
    method : the continuous method used.
    message : the local method's message, with the number of discrete moves taken.
    """

    unit_x: NDArray[np.float64]
    fun: float
    violation: float
    evaluations: int
    n_invalid: int
    n_infeasible: int
    objectives: NDArray[np.float64]
    violations: NDArray[np.float64]
    invalid: NDArray[np.bool_]
    calls: int
    method: str
    message: str
    info: dict[str, Any] = field(default_factory=dict)


class _Archive:
    """Batched evaluation in the unit cube, a memo of recent points and the Deb-best of all of them."""

    def __init__(self, fun: BatchFun, space: SearchSpace, constraint_fn: BatchFun | None):
        self.fun, self.space, self.constraint_fn = fun, space, constraint_fn
        self.memo: dict[bytes, tuple[float, float]] = {}
        self.points: list[NDArray] = []
        self.obj: list[NDArray] = []
        self.viol: list[NDArray] = []
        self.invalid: list[NDArray] = []
        self.calls = 0
        #: per-term constraint margins (>= 0: satisfied) of each evaluated point, when ``fun`` gives them
        #: (``fun.with_margins(X) -> (objective, violation, margins)``, as
        #: :class:`suspbench.optimise.objective.Objective` does); None otherwise
        with_margins = getattr(fun, "with_margins", None)
        self._with_margins = with_margins if constraint_fn is None else None
        self.margin_memo: dict[bytes, NDArray] | None = {} if self._with_margins is not None else None
        self.best_u: NDArray[np.float64] | None = None
        self.best = (np.inf, np.inf)

    def offer(self, u: NDArray[np.float64], obj: float, viol: float) -> None:
        """Enter an already evaluated point (the start) without spending an evaluation."""
        if self.margin_memo is None:  # (with margins, the start is evaluated again for its margins)
            self.memo[np.ascontiguousarray(u).tobytes()] = (obj, viol)
        if self.best_u is None or deb_better(obj, viol, *self.best):
            self.best_u, self.best = u.copy(), (float(obj), float(viol))

    def __call__(self, U: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        U = np.clip(np.atleast_2d(np.asarray(U, dtype=float)), 0.0, 1.0)
        keys = [np.ascontiguousarray(row).tobytes() for row in U]
        miss = list(dict.fromkeys(k for k in keys if k not in self.memo))
        if miss:
            idx = [keys.index(k) for k in miss]
            X = self.space.to_physical(U[idx])
            extra = self.constraint_fn(X) if self.constraint_fn is not None else None
            if self._with_margins is not None:
                *raw, margins = self._with_margins(X)
                obj, viol, invalid = sanitise(tuple(raw), len(idx), extra)
            else:
                obj, viol, invalid = sanitise(self.fun(X), len(idx), extra)
                margins = None
            if self.margin_memo is not None:
                if margins is None or np.shape(margins)[0] != len(idx):
                    self.margin_memo = None  # not available: the local method falls back to the violation
                else:
                    for j, i in enumerate(idx):
                        self.margin_memo[keys[i]] = np.asarray(margins[j], dtype=float)
            self.calls += 1
            self.points.append(U[idx])
            self.obj.append(obj)
            self.viol.append(viol)
            self.invalid.append(invalid)
            for j, i in enumerate(idx):
                self.memo[keys[i]] = (float(obj[j]), float(viol[j]))
            j = deb_argbest(obj, viol)
            if self.best_u is None or deb_better(obj[j], viol[j], *self.best):
                self.best_u, self.best = U[idx[j]].copy(), (float(obj[j]), float(viol[j]))
        o = np.array([self.memo[k][0] for k in keys])
        v = np.array([self.memo[k][1] for k in keys])
        return o, v

    def margins(self, U: NDArray[np.float64]) -> NDArray[np.float64] | None:
        """Per-term constraint margins (n, c) of already evaluated points, or None if ``fun`` gives none."""
        if self.margin_memo is None:
            return None
        U = np.clip(np.atleast_2d(np.asarray(U, dtype=float)), 0.0, 1.0)
        rows = [self.margin_memo.get(np.ascontiguousarray(row).tobytes()) for row in U]
        if any(r is None for r in rows):
            return None
        return np.array(rows)

    def log(self) -> tuple[NDArray, NDArray, NDArray]:
        if not self.obj:
            return np.zeros(0), np.zeros(0), np.zeros(0, dtype=bool)
        return np.concatenate(self.obj), np.concatenate(self.viol), np.concatenate(self.invalid)


def _discrete_round(ev: _Archive, u: NDArray, z: NDArray, log0: NDArray) -> bool:
    """One batched round of switch-off / switch-on moves from ``u``; True if it moved ``ev.best_u``."""
    present = np.flatnonzero(log0 & (u >= z))
    absent = np.flatnonzero(log0 & (u < z))
    cands = []
    for r in (1, 2):
        for idx in itertools.combinations(present, r):
            c = u.copy()
            c[list(idx)] = 0.0
            cands.append(c)
    for i in absent:
        for t in SWITCH_ON_AT:
            c = u.copy()
            c[i] = z[i] + t * (1.0 - z[i])
            cands.append(c)
    if not cands:
        return False
    before = ev.best
    ev(np.array(cands))
    return bool(deb_better(ev.best[0], ev.best[1], *before))


def _boundary(ev: _Archive, rounds: int = 5, n: int = 16) -> bool:
    """Walk from the best feasible point towards the least-violating infeasible point of lower objective,
    to the feasibility boundary (batched bisection, ``n`` points per round). True if it improved.

    A hinge violation has no gradient inside the feasible set, so a gradient method stops short of a
    constraint boundary; the objective still falls along the segment, which this search exploits.
    """
    if ev.best[1] > 0.0 or not ev.points:
        return False
    U = np.concatenate(ev.points)
    obj, viol, _ = ev.log()
    lower = (viol > 0.0) & (viol < 1e200) & (obj < ev.best[0])
    if not lower.any():
        return False
    target = U[np.flatnonzero(lower)[np.argmin(viol[lower])]]
    start, before = ev.best_u.copy(), ev.best
    a, b = 0.0, 1.0  # feasible at a (start), infeasible at b (target)
    for _ in range(rounds):
        t = np.linspace(a, b, n + 2)[1:-1]
        _, v = ev(start + t[:, None] * (target - start))
        feas = np.flatnonzero(v <= 0.0)
        k = feas.max() if feas.size else -1
        a, b = (t[k] if k >= 0 else a), (t[k + 1] if k + 1 < t.size else b)
    return bool(deb_better(ev.best[0], ev.best[1], *before))


def _continuous(
    ev: _Archive,
    u: NDArray,
    z: NDArray,
    log0: NDArray,
    constrained: bool,
    method: str,
    maxiter: int,
    fd_step: float,
    ftol: float,
) -> str:
    """Local search over the present coordinates of ``u`` (absent ones fixed at 0). Returns a message."""
    free = np.flatnonzero(~(log0 & (u < z)))
    if free.size == 0:
        return "nothing to polish (every element absent)"
    lo = np.where(log0, z, 0.0)[free]  # a present zero-floor element stays on its log segment

    def to_u(y: NDArray) -> NDArray:
        out = u.copy()
        out[free] = lo + np.clip(y, 0.0, 1.0) * (1.0 - lo)
        return out

    def grad_batch(y: NDArray) -> tuple:
        """Objective, violation and their gradients at y: second-order finite differences (central, or
        one-sided three-point next to a bound), all 2k + 1 points in one batched call. With per-term
        margins (``_Archive.margins``) also their values and Jacobian (c, k), else None, None."""
        k = y.size
        h = fd_step
        lo_side, hi_side = y - h < 0.0, y + h > 1.0
        a = np.where(lo_side, h, np.where(hi_side, -h, h))  # first offset
        b = np.where(lo_side, 2 * h, np.where(hi_side, -2 * h, -h))  # second offset
        E = np.eye(k)
        U = np.array([to_u(row) for row in np.vstack([y, y + E * a, y + E * b])])
        o, v = ev(U)
        m = ev.margins(U)

        def grad(f: NDArray) -> NDArray:  # f (2k + 1,) or (2k + 1, c) -> (k,) or (k, c)
            f0, fa, fb = f[0], f[1 : k + 1], f[k + 1 :]
            side = (lo_side | hi_side).reshape((k,) + (1,) * (f.ndim - 1))
            step = a.reshape(side.shape)
            central = (fa - fb) / (2 * h)
            one_sided = (4 * fa - fb - 3 * f0) / (2 * step)  # exact for quadratics, either side
            return np.where(side, one_sided, central)

        if m is None:
            return o[0], v[0], grad(o), grad(v), None, None
        return o[0], v[0], grad(o), grad(v), m[0], grad(m).T

    cache: dict[bytes, tuple] = {}

    def at(y: NDArray) -> tuple:
        key = np.ascontiguousarray(y).tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = grad_batch(np.asarray(y, dtype=float))
        return cache[key]

    def value(y: NDArray) -> tuple[float, float]:
        key = np.ascontiguousarray(y).tobytes()
        if key in cache:
            return cache[key][:2]
        o, v = ev(to_u(np.asarray(y, dtype=float))[None, :])
        return float(o[0]), float(v[0])

    def margins(y: NDArray) -> NDArray:
        key = np.ascontiguousarray(y).tobytes()
        if key in cache:
            return cache[key][4]
        U = to_u(np.asarray(y, dtype=float))[None, :]
        ev(U)
        return ev.margins(U)[0]

    y0 = (u[free] - lo) / (1.0 - lo)
    bounds = [(0.0, 1.0)] * free.size
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scipy's warnings about bounds/approximations; the archive decides
        if method in ("slsqp", "trust-constr"):  # gradient-based: one batched call per gradient
            if method == "slsqp":
                if constrained and at(y0)[4] is not None:
                    # one smooth inequality per constrained term (Eq. 15: 1 - ratio_i >= 0): SLSQP
                    # converges in a few steps to a boundary optimum, where the hinge sum zigzags
                    cons = [{"type": "ineq", "fun": lambda y: margins(y), "jac": lambda y: at(y)[5]}]
                else:
                    cons = [{"type": "ineq", "fun": lambda y: -value(y)[1], "jac": lambda y: -at(y)[3]}]
                extra = {"method": "SLSQP", "options": {"maxiter": maxiter, "ftol": ftol}}
            else:
                jac_v = lambda y: at(y)[3][None, :]  # noqa: E731
                cons = [NonlinearConstraint(lambda y: value(y)[1], -np.inf, 0.0, jac=jac_v, hess=BFGS())]
                extra = {
                    "method": "trust-constr",
                    "hess": BFGS(),
                    "options": {"maxiter": maxiter, "gtol": ftol, "xtol": ftol},
                }
            res = minimize(
                lambda y: value(y)[0],
                y0,
                jac=lambda y: at(y)[2],
                bounds=bounds,
                constraints=cons if constrained else [],
                **extra,
            )
        else:  # nelder-mead: derivative-free; a constraint enters as an exact penalty

            def scalar(y: NDArray) -> float:
                o, v = value(y)
                return o + 1e3 * v if constrained else o

            res = minimize(
                scalar,
                y0,
                method="Nelder-Mead",
                bounds=bounds,
                options={"maxiter": maxiter * free.size, "xatol": 1e-8, "fatol": ftol},
            )
    return str(res.message)


def polish(
    fun: BatchFun,
    space: SearchSpace,
    unit_x: NDArray[np.float64],
    *,
    start: tuple[float, float] | None = None,
    constrained: bool = True,
    method: str = "slsqp",
    constraint_fn: BatchFun | None = None,
    maxiter: int = 100,
    fd_step: float = 1e-5,
    ftol: float = 1e-12,
    max_rounds: int = 3,
) -> PolishOutcome:
    """Polish ``unit_x`` locally (see the module docstring).

    Parameters
    ----------
    fun : the batched ``fun(X) -> (objective, violation)`` the swarm minimised (physical units).
    space : its search space.
    unit_x : the starting point (unit cube), e.g. the swarm's best.
    start : its ``(objective, violation)`` if already known (saves one evaluation).
    constrained : pass the violation to the local method as a constraint. False when no evaluated point
        ever had a positive violation (the constraint never bites; SLSQP would see a constant).
    method : ``"slsqp"`` (default), ``"trust-constr"`` or ``"nelder-mead"``.
    constraint_fn : optional cheap extra violation, as in :func:`suspbench.optimise.pso.minimise`.
    maxiter : iteration limit of the local method (Nelder-Mead: per free coordinate).
    fd_step : finite-difference step in unit coordinates (second-order differences: error ~ step^2).
    ftol : the local method's tolerance on the objective.
    max_rounds : discrete + continuous rounds at most.

    Returns
    -------
    PolishOutcome
        The best point of everything evaluated (Deb's rules; never worse than ``unit_x``), its
        objective and violation, the evaluations spent and the local method's messages.

    Notes
    -----
    Rounds of discrete moves (switching a zero-floor element between absent and present, stepping
    onto a bound) alternate with a continuous local search over the present coordinates, with
    second-order finite-difference gradients taken in one batched call.

    Examples
    --------
    From (0.45, 0) to the constrained optimum (0.5, 0) of a shifted sphere with x + y >= 0.5:

    >>> space = SearchSpace([-1.0, -1.0], [1.0, 1.0], "linear")
    >>> def fun(X):
    ...     return ((X - [0.3, -0.2]) ** 2).sum(axis=1), np.maximum(0.0, 0.5 - X[:, 0] - X[:, 1])
    >>> out = polish(fun, space, space.to_unit(np.array([0.45, 0.0])))
    >>> space.to_physical(out.unit_x).round(6).tolist(), round(out.fun, 9), out.violation
    ([0.5, 0.0], 0.08, 0.0)
    """
    if method not in POLISH_METHODS:
        raise ConfigError("optimise.polish_method", method, " | ".join(POLISH_METHODS))
    u = np.clip(np.asarray(unit_x, dtype=float).copy(), 0.0, 1.0)
    ev = _Archive(fun, space, constraint_fn)
    if start is None:
        ev(u[None, :])
    else:
        ev.offer(u, *start)
    z = np.nan_to_num(space.zero_width)
    log0 = np.isfinite(space.decades) & (z > 0)
    moves, messages = 0, []
    for _ in range(max_rounds):
        while moves < 4 * space.dim and _discrete_round(ev, ev.best_u, z, log0):
            moves += 1
        before = ev.best
        messages.append(
            _continuous(ev, ev.best_u.copy(), z, log0, constrained, method, maxiter, fd_step, ftol)
        )
        if constrained:
            _boundary(ev)
        if not deb_better(ev.best[0], ev.best[1], *before):
            break
    if _discrete_round(ev, ev.best_u, z, log0):
        moves += 1
    obj, viol, invalid = ev.log()
    return PolishOutcome(
        unit_x=ev.best_u.copy(),
        fun=ev.best[0],
        violation=ev.best[1],
        evaluations=int(obj.size),
        n_invalid=int(invalid.sum()),
        n_infeasible=int(np.sum(~invalid & (viol > 0.0))),
        objectives=obj,
        violations=viol,
        invalid=invalid,
        calls=ev.calls,
        method=method,
        message=f"{messages[-1]}; {moves} discrete moves",
    )

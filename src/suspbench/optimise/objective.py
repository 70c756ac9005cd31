"""The paper's objective (Eq. 13) and constraints (Eq. 15) on the stationary-RMS evaluator.

The RMS values come from the exact evaluator (:mod:`suspbench.physics.exact`) on a rational road
(``filtered``, ``eq17``) and from the frequency grid (:mod:`suspbench.physics.spectral`) on ``iso8608``
or when ``evaluator = "grid"`` (see the README's Evaluators section).

    f(P) = sum_i w_i * RMS_i(P) / RMS_i,passive       (default: BA, LR SWS, LR DTL, RR SWS, RR DTL, w = 1)
    s.t.  RMS_i(P) <= RMS_i,passive  for every term   (constraints = "paper")

The violation handed to the optimiser (Deb's feasibility rules) is ``sum_i max(0, ratio_i - 1 - 1e-9)``,
so a candidate that matches passive to rounding is feasible (the paper's strict "<" cannot be told
apart from "<=" in floating point). Non-finite candidates (e.g. a lossless L-C network whose
undamped resonance gives an infinite RMS) get the finite worst values ``WORST_OBJECTIVE`` /
``WORST_VIOLATION``, never NaN.

Positive-real families (``suspension.network`` or ``suspension.layout`` ``{positive_real: {degree: n}}``):
every candidate admittance is tested exactly (:func:`suspbench.physics.positive_real.pr_deficit`); a
non-PR candidate gets ``WORST_OBJECTIVE`` and the violation ``PR_VIOLATION + deficit`` (graded, so
the swarm is led back to the PR set; above any Eq. 15 violation of a PR candidate).

Stability: every element value is >= 0 (the bounds are checked), so each strut is a passive network
and its admittance is positive-real; a positive-real strut on the passive vehicle cannot put a pole
in the right half-plane. The objective still checks every candidate and gives any right-half-plane
root the worst values: the exact evaluator finds the car's modes itself (an unstable or marginal set
has a non-finite RMS, :mod:`suspbench.physics.exact`); on the grid, ``spectral.is_stable`` (batched
companion matrices) does.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from suspbench.physics import exact, spectral
from suspbench.physics.metrics import EXTRA_METRICS, METRICS, extra_metrics
from suspbench.physics.positive_real import PR_VIOLATION
from suspbench.physics.vehicle import CarModel

#: Eq. 13: body acceleration and the rear-left/right working space and tyre load, weight 1 each.
PAPER_TERMS: dict[str, float] = {"body_acc": 1.0, "sws_lr": 1.0, "dtl_lr": 1.0, "sws_rr": 1.0, "dtl_rr": 1.0}
WORST_OBJECTIVE = 1e6
WORST_VIOLATION = 1e6
FEAS_TOL = 1e-9


@dataclass
class Objective:
    """Batched f(X) -> (objective, violation) for a swarm X (n, d) of element values in SI."""

    car: CarModel
    road: object  # RoadSpec
    names: tuple[str, ...]
    passive_rms: Mapping[str, float]
    terms: Mapping[str, float] = field(default_factory=lambda: dict(PAPER_TERMS))
    constraints: str = "paper"
    check_stability: bool = True
    #: the passive car: on the grid, ratios are then integrated on the same nodes as the candidate
    #: (spectral.rms_ratio); the exact evaluator needs no such care
    reference: CarModel | None = None
    #: auto (exact on a rational road) | exact | grid
    evaluator: str = "auto"
    evaluations: int = 0
    #: violations up to this count as 0 (default 0: none). The nested positive-real search sets 1e-12:
    #: a lower-degree optimum on an active Eq. 15 constraint, re-evaluated through the cancelled
    #: factor of its embedding, differs by rounding (~1e-15) and must stay feasible
    violation_floor: float = 0.0
    #: extra upper bounds ``{metric: RMS in SI}`` (a front's limit x <= epsilon): each adds
    #: ``max(0, rms / bound - 1 - FEAS_TOL)`` to the violation and its margin ``1 + FEAS_TOL - rms /
    #: bound`` to the margins, whatever ``constraints`` says. Empty (the default): nothing changes
    limits: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        known = METRICS + EXTRA_METRICS  # the eleven, and the ISO 2631-1 weighted ones on request
        unknown = [t for t in self.terms if t not in known]
        if unknown:
            raise ValueError(f"objective term {unknown[0]!r}: expected one of {', '.join(known)}")
        unknown = [m for m in self.limits if m not in known]
        if unknown:
            raise ValueError(f"limited metric {unknown[0]!r}: expected one of {', '.join(known)}")
        #: the on-request metrics a term or a limit names: computed only then
        self._extra = extra_metrics([t for t, w in self.terms.items() if w != 0] + list(self.limits))
        self._passive = dict(self.passive_rms)
        missing = [m for m in self._extra if m not in self._passive]
        if missing:  # a passive RMS of the eleven only: the weighted ones from the reference car
            if self.reference is None:
                raise ValueError(f"metric {missing[0]!r}: needs its passive RMS or a reference car")
            r = exact.stationary_rms(self.reference, self.road, None, self.evaluator, metrics=missing)
            self._passive.update({m: float(r[m][0]) for m in missing})
        self._limits = [(m, float(b)) for m, b in self.limits.items()]
        self.exact = exact.use_exact(self.road, self.evaluator)
        self.grid = None if self.exact else spectral.default_grid(self.road)
        self._terms = [(t, float(w), float(self._passive[t])) for t, w in self.terms.items() if w != 0]

    def params(self, X: np.ndarray) -> dict[str, np.ndarray]:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        return {name: X[:, j] for j, name in enumerate(self.names)}

    def ratios(self, X: np.ndarray, polys=None) -> dict[str, np.ndarray]:
        return self._ratios_and_limits(X, polys)[0]

    def limited_rms(self, X: np.ndarray) -> dict[str, np.ndarray]:
        """The RMS (SI) of each metric of :attr:`limits` at X (n, d)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        return self._ratios_and_limits(X, spectral.strut_polys(self.car, self.params(X)))[1]

    def _ratios_and_limits(self, X: np.ndarray, polys=None) -> tuple[dict, dict]:
        """The terms' RMS ratios to passive, and the RMS (SI) of the :attr:`limits` metrics."""
        params = self.params(X)
        lim = [m for m, _ in self._limits]
        extra = {"metrics": self._extra} if self._extra else {}
        if self.exact:
            r = exact.stationary_rms(
                self.car, self.road, params, evaluator=self.evaluator, polys=polys, **extra
            )
            return {t: r[t] / p for t, _, p in self._terms}, {m: r[m] for m in lim}
        if self.reference is not None:
            r = spectral.rms_ratio(
                self.car, self.reference, self.road, params, grid=self.grid, polys=polys, **extra
            )
            return {t: r[t] for t, _, _ in self._terms}, {m: r[m] * self._passive[m] for m in lim}
        r = spectral.rms(self.car, self.road, params, grid=self.grid, **extra)
        return {t: r[t] / p for t, _, p in self._terms}, {m: r[m] for m in lim}

    def __call__(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Objective (n,) and violation (n,) of the swarm X (n, d)."""
        obj, viol, _ = self.with_margins(X)
        return obj, viol

    def with_margins(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """As :meth:`__call__`, plus the per-term margins ``1 + FEAS_TOL - ratio_i`` (n, terms) under
        ``constraints: paper`` (>= 0: that Eq. 15 term holds; the smooth constraints of the local
        polish, :mod:`suspbench.optimise.polish`), else None."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        self.evaluations += X.shape[0]
        polys = spectral.strut_polys(self.car, self.params(X))  # shared by the RMS and the stability check
        with np.errstate(all="ignore"):
            ratios, limited = self._ratios_and_limits(X, polys)
            obj = np.zeros(X.shape[0])
            viol = np.zeros(X.shape[0])
            for t, w, _ in self._terms:
                obj += w * ratios[t]
                if self.constraints == "paper":
                    viol += np.maximum(0.0, ratios[t] - 1.0 - FEAS_TOL)
            over = {m: limited[m] / b for m, b in self._limits}
            for q in over.values():
                viol += np.maximum(0.0, q - 1.0 - FEAS_TOL)
        if self.violation_floor > 0.0:
            viol = np.where(viol <= self.violation_floor, 0.0, viol)
        bad = ~np.isfinite(obj) | ~np.isfinite(viol)
        if self.check_stability and not self.exact:  # the exact evaluator flags unstable sets itself
            bad |= ~spectral.is_stable(self.car, polys=polys)
        obj[bad] = WORST_OBJECTIVE
        viol[bad] = WORST_VIOLATION
        margins = None
        if self.constraints == "paper" or self._limits:
            paper = self.constraints == "paper"
            cols = [1.0 + FEAS_TOL - ratios[t] for t, _, _ in self._terms] if paper else []
            cols += [1.0 + FEAS_TOL - q for q in over.values()]
            margins = np.stack(cols, axis=1)
            margins[bad] = -WORST_VIOLATION
        family = self.car.struts[self.car.tuned[0]].family
        if family is not None:
            params = self.params(X)
            deficit = family.deficit({n: params[n] for n in family.names})
            nonpr = deficit > 0
            obj[nonpr] = WORST_OBJECTIVE
            viol[nonpr] = PR_VIOLATION + np.minimum(deficit[nonpr], 1e3)
            if margins is not None:
                margins[nonpr] = -viol[nonpr, None]
        return obj, viol, margins


#: The referee's frequency grid (Hz: from, to, points): a dense grid on other nodes and a wider band
#: than the exact evaluator's own (:data:`suspbench.physics.exact.DENSE_GRID_HZ`, which it sends the sets
#: its modal sum cannot vouch for to), so that such a set is checked by another quadrature, not by the
#: same computation again.
REFEREE_GRID_HZ = (1e-5, 1e8, 60000)


def dense_grid_objective(
    car: CarModel,
    reference: CarModel,
    road,
    terms: Mapping[str, float] | None = None,
    constraints: str = "paper",
) -> tuple[float, float]:
    """Eq. 13's objective and Eq. 15's violation of one configured ``car`` on the dense frequency grid.

    A second route for a published optimum: :func:`suspbench.physics.spectral.rms` on
    :data:`REFEREE_GRID_HZ` solves the car at each frequency directly and shares no strut realisation,
    modal sum, Lyapunov solve or grid node with the exact evaluator; ``car`` and ``reference`` (the
    passive car) are integrated on the same nodes. The violation is the optimiser's,
    ``sum_i max(0, ratio_i - 1 - FEAS_TOL)`` under ``constraints = "paper"``, else 0.

    Examples
    --------
    >>> from suspbench.physics.road import ISO_CLASSES, RoadSpec
    >>> from suspbench.physics.vehicle import passive_car
    >>> car, road = passive_car(), RoadSpec("filtered", gd0=ISO_CLASSES["C"], speed=20.0)
    >>> f, v = dense_grid_objective(car, car, road)  # the passive car against itself: 5 terms of 1
    >>> round(f, 12), v
    (5.0, 0.0)
    """
    ratios = dense_grid_ratios(car, reference, road)
    return objective_of_ratios({t: float(r[0]) for t, r in ratios.items()}, terms, constraints)


def dense_grid_ratios(car: CarModel, reference: CarModel, road, params=None) -> dict[str, np.ndarray]:
    """RMS ratios (B,) of ``car`` (with ``params``, batched) to ``reference`` on the referee's dense
    frequency grid (:data:`REFEREE_GRID_HZ`, both on the same nodes): the route of
    :func:`dense_grid_objective`, for a batch of parameter sets."""
    lo, hi, n = REFEREE_GRID_HZ
    grid = spectral.log_grid(lo, hi, int(n))
    out = spectral.rms(car, road, params, grid=grid)
    ref = spectral.rms(reference, road, grid=grid)
    return {t: out[t] / ref[t][0] for t in out}


def objective_of_ratios(
    ratios: Mapping[str, float], terms: Mapping[str, float] | None = None, constraints: str = "paper"
) -> tuple[float, float]:
    """Eq. 13's objective ``sum_i w_i ratio_i`` and Eq. 15's violation ``sum_i max(0, ratio_i - 1 -
    FEAS_TOL)`` (under ``constraints = "paper"``, else 0) of one candidate's RMS ratios."""
    f = viol = 0.0
    for t, w in (PAPER_TERMS if terms is None else terms).items():
        ratio = float(ratios[t])
        f += float(w) * ratio
        if constraints == "paper" and w != 0:
            viol += max(0.0, ratio - 1.0 - FEAS_TOL)
    return f, viol


def degeneracy(
    car: CarModel, passive: CarModel, values: Mapping[str, float], rtol: float = 1e-3
) -> str | None:
    """Say when an 'optimal' network is a degenerate one, or None.

    * the network's port is shorted (Z_e = 0): the motor locks the inerter;
    * the port is open (no current): the mechatronic element does nothing;
    * the optimised strut's admittance is within ``rtol`` of the passive strut's over 0.1-30 Hz:
      the strut has reduced to the passive k || c damper ("switched off").
    """
    strut = car.struts[car.tuned[0]]
    notes = []
    if strut.network is not None and strut.has_mechatronic:
        ny, dy = strut.network_polys(values)
        if not np.any(dy):
            notes.append("network port shorted (Z_e = 0): the motor locks the inerter")
        elif not np.any(ny):
            notes.append("network port open (no current): the motor adds nothing")
    s = 2j * np.pi * np.geomspace(0.1, 30, 60)
    y = strut.admittance(s, values)[0]
    yp = passive.struts[car.tuned[0]].admittance(s)[0]
    if np.all(np.abs(y - yp) <= rtol * np.abs(yp)):
        notes.append("strut equivalent to the passive k || c damper within 0.1 % over 0.1-30 Hz")
    return "; ".join(notes) or None

"""One job of a two-objective front (``optimise.front``): config in, the result tables of
:func:`suspbench.optimise.job.run_job` out.

The job's ``optimise.front.point`` (set by :mod:`suspbench.frontstudy`) says what it is:

* ``least_x`` / ``least_y``: an anchor, the limited metric x or the minimised metric y alone;
* ``point``: y minimised subject to x <= ``epsilon`` (SI) and the config's constraints;
* ``nsga2``: the population route (:mod:`suspbench.optimise.nsga`) on (x, y).

The optimiser sees the minimised metric as its RMS ratio to passive (well scaled; the same minimiser);
the job's ``objective`` column is that metric's RMS in SI. The config's ``constraints: paper`` stay Eq. 15
(each objective term at most its passive RMS), as upper bounds of the objective
(:attr:`suspbench.optimise.objective.Objective.limits`), with ``x <= epsilon`` added to them.

A point's own rows: ``jobs`` (network, layout, ``objective`` = y in SI, ``feasible``), the front's spec in
``config_json`` (``optimise.front``: the metrics, the role and epsilon), ``metrics`` (x and y on the
``optimisation`` condition, case ``optimised``, with every other metric) and ``parameters`` (the values).
An NSGA-II job's non-dominated set is in ``metrics``: condition :data:`NSGA_CONDITION`, case
``point_<k>``, one row for x and one for y per point.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from suspbench.optimise.job import (
    NESTED_VIOLATION_FLOOR,
    _f,
    _now,
    evaluate_conditions,
    optimum_parameters,
    tuned_names,
)
from suspbench.optimise.space import SearchSpace, family_space
from suspbench.physics import exact, spectral
from suspbench.physics.metrics import METRICS, UNITS, extra_metrics

__all__ = ["NSGA_CONDITION", "front_metrics", "front_problem", "run_front_job"]

#: The ``metrics`` condition of an NSGA-II job's non-dominated set (case ``point_<k>``).
NSGA_CONDITION = "front_nsga2"


def _unit(metric: str) -> str:
    return UNITS.get(metric, "m/s^2")


def front_problem(exp, cfg):
    """(names, space, passive RMS, paper limits) of a front job: the tuned coordinates, their search space,
    the passive car's RMS of every metric (SI) and the Eq. 15 bounds ``{term: passive RMS}`` under
    ``constraints: paper`` (else empty)."""
    opt = cfg.optimise
    family = exp.car.struts[exp.car.tuned[0]].family
    bounds = opt.active_bounds
    names = family.names if family is not None else tuned_names(exp.car, bounds)
    if family is not None:
        space = family_space(family)
    else:
        space = SearchSpace(
            [bounds[n][0] for n in names],
            [bounds[n][1] for n in names],
            [opt.scaling.get(n, "log") for n in names],
            names=names,
        )
    front = opt.front
    extra = extra_metrics([front.minimise, front.limit]) if front is not None else ()
    kw = {"metrics": list(extra)} if extra else {}
    passive = {
        k: float(v[0]) for k, v in exact.stationary_rms(exp.passive, exp.road, None, cfg.evaluator).items()
    }
    if extra:  # the on-request metrics of the front (e.g. body_acc_wk)
        r = exact.stationary_rms(exp.passive, exp.road, None, cfg.evaluator, **kw)
        passive.update({m: float(r[m][0]) for m in extra})
    paper = {}
    if opt.constraints == "paper":
        paper = {t: passive[t] for t, w in opt.objective.terms.items() if w != 0}
    return tuple(names), space, passive, paper


def _objective(exp, cfg, names, passive, minimise: str, limits: dict[str, float]):
    from suspbench.optimise.objective import Objective

    family = exp.car.struts[exp.car.tuned[0]].family
    return Objective(
        exp.car,
        exp.road,
        names,
        passive,
        {minimise: 1.0},
        constraints="none",
        reference=exp.passive,
        evaluator=cfg.evaluator,
        violation_floor=NESTED_VIOLATION_FLOOR if (family is not None and cfg.optimise.nested) else 0.0,
        limits=limits,
    )


def front_metrics(exp, cfg, names, passive, paper) -> Callable[[np.ndarray], tuple]:
    """``metrics(X) -> (y, x, violation)`` of a front (both RMS in SI; the violation of the config's
    constraints), batched over X (n, d) in physical units: what :func:`suspbench.optimise.front.
    epsilon_front` and the NSGA-II route take."""
    front = cfg.optimise.front
    obj = _objective(exp, cfg, names, passive, front.minimise, dict(paper))
    probe = _objective(exp, cfg, names, passive, front.minimise, {front.limit: np.inf})

    def metrics(X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        f, viol = obj(X)
        with np.errstate(all="ignore"):
            x = probe.limited_rms(X)[front.limit]
        y = np.where(viol >= 1e5, np.inf, f * passive[front.minimise])
        return y, np.where(np.isfinite(x), x, np.inf), viol

    return metrics


def _point_values(exp, cfg, names, passive, values: np.ndarray) -> tuple[float, float]:
    front = cfg.optimise.front
    probe = _objective(exp, cfg, names, passive, front.minimise, {front.limit: np.inf})
    X = np.asarray(values, dtype=float)[None, :]
    with np.errstate(all="ignore"):
        y = probe.ratios(X, spectral.strut_polys(exp.car, probe.params(X)))[front.minimise]
        x = probe.limited_rms(X)[front.limit]
    return float(y[0]) * passive[front.minimise], float(x[0])


def _extra_rows(exp, cfg, names, passive, values: np.ndarray) -> list[dict]:
    """``metrics`` rows of a front metric outside :data:`METRICS` (computed by the objective): passive and
    optimised on the optimisation road."""
    from suspbench.config.build import road_class_label

    front = cfg.optimise.front
    rows = []
    y, x = _point_values(exp, cfg, names, passive, values)
    for m, v in ((front.minimise, y), (front.limit, x)):
        if m in METRICS:
            continue
        for case, val in (("passive", passive.get(m)), ("optimised", v)):
            rows.append(
                {
                    "case": case,
                    "condition": "optimisation",
                    "excitation": "random",
                    "road_class": road_class_label(cfg),
                    "speed_mps": float(exp.road.speed),
                    "metric": m,
                    "statistic": "rms",
                    "unit": _unit(m),
                    "value": None if val is None else _f(val),
                    "change_pct": None,
                }
            )
    return rows


def _history(res) -> list[dict]:
    return [
        {
            "iteration": int(h["iteration"]),
            "restart": int(h["restart"]),
            "stage": h["stage"],
            "evaluations": int(h["evaluations"]),
            "best_objective": _f(h["best_objective"]),
            "best_violation": _f(h["best_violation"]),
            "mean_objective": _f(h["mean_objective"]),
            "feasible_fraction": _f(h["feasible_fraction"]),
        }
        for h in res.history
    ]


def _head(job, cfg, exp, started, t0, **fields) -> dict:
    from suspbench.config.search import network_info

    strut = exp.car.struts[exp.car.tuned[0]]
    head = {
        "job_id": job["job_id"],
        "status": "done",
        "error": None,
        "wall_s": time.perf_counter() - t0,
        "seed": int(cfg.optimise.seed),
        "method": cfg.optimise.method,
        "network": exp.network,
        "layout": exp.layout,
        **network_info(strut.network if strut.has_mechatronic else None),
        "objective": None,
        "feasible": None,
        "evaluations": None,
        "restarts": None,
        "objective_spread": None,
        "agreement": None,
        "optimality": None,
        "degenerate": None,
        "at_bounds": "",
        "started": started,
        "finished": _now(),
    }
    head.update(fields)
    return head


def front_optimise(exp, cfg, progress: Callable[[dict], None] | None = None, ladder: str | None = None):
    """The optimum of one front point (an anchor or an epsilon point): ``(names, res, objective,
    passive, lower)`` as :func:`suspbench.optimise.job._optimise` gives them. A nested positive-real
    family starts from the same point's optimum one degree lower (itself nested; kept in ``ladder``,
    so the jobs of one front share their rungs) and runs the nested searches from it, as the bound does."""
    from suspbench.optimise.job import _lower_degree_optimum, _nested_searches, _rung_record, _write_rung
    from suspbench.optimise.solve import solve

    front = cfg.optimise.front
    opt = cfg.optimise
    names, space, passive, paper = front_problem(exp, cfg)
    role = front.point.role
    minimise = front.limit if role == "least_x" else front.minimise
    limits = dict(paper)
    if role == "point":
        eps = float(front.point.epsilon)
        limits[front.limit] = min(eps, limits.get(front.limit, np.inf))
    objective = _objective(exp, cfg, names, passive, minimise, limits)
    family = exp.car.struts[exp.car.tuned[0]].family
    x0, lower = None, None
    if family is not None and opt.nested and family.degree > family.min_degree:
        lower = _lower_degree_optimum(cfg, ladder, front_optimise)
        x0 = np.array([family.embed(lower["values"])[n] for n in names])
    res = solve(objective, space, opt, callback=progress, x0=x0)
    if lower is not None:
        res.settings["nested_from"] = {"degree": family.degree - 1, "objective": lower["objective"]}
        if opt.nested_searches:
            constrained = bool(limits) or opt.constraints == "paper"
            _nested_searches(objective, space, family, lower, opt, res, constrained=constrained)
    if ladder and family is not None and opt.nested:  # this optimum is a rung of the higher degrees
        _write_rung(ladder, cfg, _rung_record(exp, cfg, names, res, lower))
    return names, res, objective, passive, lower


def run_front_job(job: dict, progress: Callable[[dict], None] | None = None) -> dict:
    """Run one front job ``{"job_id", "config", "swept"}``; returns the result tables (plain data) in the
    shape of :func:`suspbench.optimise.job.run_job`."""
    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config
    from suspbench.optimise.objective import degeneracy

    started = _now()
    t0 = time.perf_counter()
    cfg = Config.model_validate(job["config"])
    front = cfg.optimise.front
    if front is None or front.point is None:
        raise ValueError("optimise.front.point: a front job needs its point (set by suspbench.frontstudy)")
    exp = build_experiment(cfg)
    names, space, passive, paper = front_problem(exp, cfg)
    if not names:
        raise ValueError("optimise.bounds: a front needs at least one tuned element")
    role = front.point.role
    if role == "nsga2":
        return _run_nsga(job, cfg, exp, names, space, passive, paper, started, t0)
    minimise = front.limit if role == "least_x" else front.minimise
    names, res, _, _, _ = front_optimise(exp, cfg, progress, job.get("ladder"))
    values = {n: float(v) for n, v in zip(names, res.x, strict=True)}
    y, x = _point_values(exp, cfg, names, passive, res.x)
    strut = exp.car.struts[exp.car.tuned[0]]
    all_values = {n: float(strut.values[n]) for n in strut.parameter_names if n in strut.values}
    all_values.update(values)
    degenerate = degeneracy(exp.car, exp.passive, all_values)
    stable = bool(spectral.is_stable(exp.car, {k: np.array([v]) for k, v in values.items()})[0])
    if not stable:
        degenerate = "; ".join(filter(None, [degenerate, "UNSTABLE: a pole in the right half-plane"]))
    at_bounds = [(names[b.dim], b.bound) for b in res.at_bounds]
    parameters, pr_head = optimum_parameters(exp, cfg, names, values, dict(at_bounds), name_network=False)
    metrics = evaluate_conditions(exp, values) + _extra_rows(exp, cfg, names, passive, res.x)
    scale = passive[minimise]
    head = _head(
        job,
        cfg,
        exp,
        started,
        t0,
        objective=_f(y if minimise == front.minimise else x),
        feasible=bool(res.feasible),
        evaluations=int(res.evaluations),
        restarts=res.restarts,
        objective_spread=None if res.objective_spread is None else _f(res.objective_spread * scale),
        agreement=res.agreement,
        optimality=res.optimality,
        degenerate=degenerate,
        at_bounds=",".join(f"{n}:{b}" for n, b in at_bounds),
        **pr_head,
    )
    return {"job": head, "metrics": metrics, "parameters": parameters, "history": _history(res)}


def _run_nsga(job, cfg, exp, names, space, passive, paper, started, t0) -> dict:
    from suspbench.config.build import road_class_label
    from suspbench.optimise.nsga import nsga2_front

    front = cfg.optimise.front
    metrics_fun = front_metrics(exp, cfg, names, passive, paper)
    out = nsga2_front(
        metrics_fun,
        space,
        population=front.nsga2.population,
        generations=front.nsga2.generations,
        seed=int(cfg.optimise.seed),
    )
    rows = []
    for k, (x, y) in enumerate(zip(out.x, out.y, strict=True)):
        for m, v in ((front.limit, x), (front.minimise, y)):
            rows.append(
                {
                    "case": f"point_{k:03d}",
                    "condition": NSGA_CONDITION,
                    "excitation": "random",
                    "road_class": road_class_label(cfg),
                    "speed_mps": float(exp.road.speed),
                    "metric": m,
                    "statistic": "rms",
                    "unit": _unit(m),
                    "value": _f(v),
                    "change_pct": None,
                }
            )
    _, pr_head = ({}, {"family": cfg.suspension.family, "pr_degree": None, "positive_real": None})
    head = _head(
        job,
        cfg,
        exp,
        started,
        t0,
        method="nsga2",
        objective=_f(min(out.y)) if len(out.y) else None,
        feasible=bool(len(out.y)),
        evaluations=int(out.evaluations),
        restarts=1,
        optimality=f"NSGA-II: {len(out.y)} non-dominated feasible points",
        **pr_head,
    )
    history = [
        {
            "iteration": i,
            "restart": 0,
            "stage": "swarm",
            "evaluations": int(h["evaluations"]),
            "best_objective": _f(h["best_y"]),
            "best_violation": _f(h["best_violation"]),
            "mean_objective": None,
            "feasible_fraction": _f(h["feasible_fraction"]),
        }
        for i, h in enumerate(out.history)
    ]
    return {"job": head, "metrics": rows, "parameters": [], "history": history}

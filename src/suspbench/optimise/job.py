"""One optimisation job: config in, plain tables out (the job result contract in docs/DESIGN.md).

``run_job(job)`` is what the runner calls in a worker process: it validates the resolved config,
builds the physics, optimises the network element values on the config's ``road`` (paper: class C at
20 km/h), then evaluates passive and optimised on every ``evaluate`` condition (random road RMS by
the spectral evaluator, pulse peak-to-peak by the time-domain evaluator).
"""

from __future__ import annotations

import datetime as _dt
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from suspbench.optimise.space import family_space
from suspbench.physics import exact, spectral, timedomain
from suspbench.physics.metrics import METRICS, UNITS, change_pct_or_none
from suspbench.physics.netlist import UNITS as ELEMENT_UNITS


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="microseconds")


def _f(x: Any) -> float | None:
    """A plain float for JSON (None for NaN/inf)."""
    x = float(x)
    return x if np.isfinite(x) else None


def tuned_names(car, bounds: dict[str, tuple[float, float]]) -> tuple[str, ...]:
    """Elements of the tuned strut that have bounds, in the order of ``bounds`` (Eq. 14: C1 L1 R1 R2 R3)."""
    have = set(car.struts[car.tuned[0]].parameter_names)
    return tuple(n for n in bounds if n in have)


#: rounding-level violations that a nested positive-real run counts as feasible (see Objective)
NESTED_VIOLATION_FLOOR = 1e-12


def optimise(exp, cfg, progress: Callable[[dict], None] | None = None, ladder: str | None = None):
    """Run the configured optimiser (restarts, polish).

    ``ladder``: a folder where a nested positive-real run keeps each rung's optimum
    (:func:`_lower_degree_optimum`), so that the jobs of one ladder share their lower degrees.

    Returns (names, OptimiseResult, Objective, passive_rms)."""
    return _optimise(exp, cfg, progress, ladder)[:4]


def build_objective(exp, names):
    """The optimiser's objective of experiment ``exp`` over the parameters ``names`` (the passive RMS,
    terms, constraints, reference car, evaluator and violation floor of its config), and the passive
    RMS it divides by."""
    from suspbench.optimise.objective import Objective

    opt = exp.config.optimise
    family = exp.car.struts[exp.car.tuned[0]].family
    evaluator = exp.config.evaluator
    passive_rms = {
        k: float(v[0]) for k, v in exact.stationary_rms(exp.passive, exp.road, None, evaluator).items()
    }
    objective = Objective(
        exp.car,
        exp.road,
        tuple(names),
        passive_rms,
        dict(opt.objective.terms),
        constraints=opt.constraints,
        reference=exp.passive,
        evaluator=evaluator,
        violation_floor=NESTED_VIOLATION_FLOOR if (family is not None and opt.nested) else 0.0,
    )
    return objective, passive_rms


def objective_names(exp) -> tuple[str, ...]:
    """The parameters the optimiser of experiment ``exp`` tunes, in its order: a positive-real family's
    coordinates, else the tuned strut's elements with bounds in ``optimise.bounds``."""
    family = exp.car.struts[exp.car.tuned[0]].family
    if family is not None:
        return tuple(family.names)
    return tuned_names(exp.car, exp.config.optimise.active_bounds)


def objective_at(config: dict, points: list[dict[str, float]]) -> list[tuple[float, bool] | None]:
    """The optimiser's objective and feasibility of the resolved job config ``config`` at each point
    (parameter name -> SI value), in one batched call; None for a point that does not name every tuned
    parameter or lies outside the config's bounds (``optimise.bounds``), which the optimiser never
    leaves.

    Examples
    --------
    >>> from suspbench.config.loader import validate_config
    >>> from suspbench.config.sweep import expand_jobs
    >>> cfg = validate_config({"name": "x", "vehicle": "paper",
    ...                        "suspension": {"layout": "series", "network": "bridge_a"},
    ...                        "road": {"model": "filtered", "class": "C", "speed": "20 km/h"},
    ...                        "optimise": {"constraints": "none"}})
    >>> job = expand_jobs(cfg)[0]
    >>> from suspbench.paper import table2_values
    >>> values = table2_values()["bridge_a"]
    >>> points = [values, {"R1": 1.0}, values | {"R1": -1.0}]
    >>> (f, feasible), missing, outside = objective_at(job["config"], points)
    >>> round(f, 3), feasible, missing, outside  # Table 2's bridge (a) is worse than passive (f = 5) here
    (5.276, True, None, None)
    """
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import validate_config

    exp = build_experiment(validate_config(config, check_element_keys=False))
    names = objective_names(exp)
    family = exp.car.struts[exp.car.tuned[0]].family
    bounds = {} if family is not None else exp.config.optimise.active_bounds

    def inside(p: dict[str, float]) -> bool:
        return all(n in p and (n not in bounds or bounds[n][0] <= p[n] <= bounds[n][1]) for n in names)

    rows = [i for i, p in enumerate(points) if inside(p)]
    out: list[tuple[float, bool] | None] = [None] * len(points)
    if not rows or not names:
        return out
    objective, _ = build_objective(exp, names)
    X = np.array([[float(points[i][n]) for n in names] for i in rows])
    f, viol = objective(X)
    for k, i in enumerate(rows):
        out[i] = (float(f[k]), bool(viol[k] == 0))
    return out


def _optimise(exp, cfg, progress: Callable[[dict], None] | None = None, ladder: str | None = None):
    """:func:`optimise`, plus the nested ladder's lower-degree optimum (:func:`_lower_degree_optimum`,
    or None when not nested)."""
    from suspbench.optimise.space import SearchSpace

    opt = cfg.optimise
    bounds = opt.active_bounds
    family = exp.car.struts[exp.car.tuned[0]].family
    names = objective_names(exp)
    objective, passive_rms = build_objective(exp, names)
    if not names:
        return names, None, objective, passive_rms, None
    if family is not None:  # a positive-real family: its own coordinates; element bounds do not apply
        space = family_space(family)
    else:
        space = SearchSpace(
            [bounds[n][0] for n in names],
            [bounds[n][1] for n in names],
            [opt.scaling.get(n, "log") for n in names],
            names=names,
        )
    from suspbench.optimise.solve import solve

    x0, lower = None, None
    if family is not None and opt.nested and family.degree > family.min_degree:
        lower = _lower_degree_optimum(cfg, ladder)
        x0 = np.array([family.embed(lower["values"])[n] for n in names])
    res = solve(objective, space, opt, callback=progress, x0=x0)
    if lower is not None:
        res.settings["nested_from"] = {"degree": family.degree - 1, "objective": lower["objective"]}
        if opt.nested_searches:
            _nested_searches(objective, space, family, lower, opt, res)
    if ladder and family is not None and opt.nested:  # this optimum is a rung of the higher degrees
        _write_rung(ladder, cfg, _rung_record(exp, cfg, names, res, lower))
    return names, res, objective, passive_rms, lower


#: Sizes of the branch added by ``optimise.nested_searches``: a fraction of |Y_pr(j w0)| at w0 (1 Hz).
NESTED_FRACTIONS = (1e-3, 1e-2, 1e-1)

#: ``resonance``: the branch's size at its resonance, as a fraction of |Y_pr(j w)|, and its damping ratio
RESONANCE_FRACTIONS = (1e-2, 1e-1)
RESONANCE_ZETA = 0.2
#: ``resonance``: the modes a branch is tuned to: oscillatory, damping ratio below this, in this band
#: (Hz), one per group of modes within 5 % of each other in frequency
RESONANCE_MAX_ZETA = 0.5
RESONANCE_BAND_HZ = (0.5, 50.0)


def resonance_frequencies(lam: np.ndarray) -> list[float]:
    """The mode frequencies (rad/s) a ``resonance`` branch is tuned to, from one car's modes ``lam``
    (rad/s, :func:`suspbench.physics.exact.modes`): oscillatory modes of damping ratio below
    :data:`RESONANCE_MAX_ZETA` with a frequency in :data:`RESONANCE_BAND_HZ`, ascending, one per group
    within 5 %.

    Examples
    --------
    >>> lam = np.array([-1.5 + 7.0j, -1.5 - 7.0j, -1.6 + 7.1j, -20.0 + 0.0j, -3.8 + 130.0j, -60.0 + 10.0j])
    >>> [round(w, 2) for w in resonance_frequencies(lam)]
    [7.16, 130.06]
    """
    lam = np.asarray(lam, dtype=complex)
    lam = lam[np.isfinite(lam) & (lam.imag > 0)]
    w = np.abs(lam)
    zeta = -lam.real / w
    lo, hi = (2.0 * np.pi * f for f in RESONANCE_BAND_HZ)
    out: list[float] = []
    for wk in np.sort(w[(zeta < RESONANCE_MAX_ZETA) & (w >= lo) & (w <= hi)]):
        if not out or wk > 1.05 * out[-1]:
            out.append(float(wk))
    return out


def _branch_starts(family, lower: dict, kind: str):
    """(row fields, coordinates) of each start of a nested search of ``kind`` (see
    :func:`_nested_searches`); a lower optimum with no branch to add (an open, a short) gives none."""
    if kind == "resonance":
        low2 = lower.get("lower")
        if low2 is None:  # the rung above the lowest: no optimum two degrees down
            return
        for w in low2["modes"]:
            for frac in RESONANCE_FRACTIONS:
                try:
                    x = family.add_resonance(low2["values"], w, RESONANCE_ZETA, frac)
                except ValueError:
                    return
                yield {"kind": kind, "fraction": frac, "frequency_hz": w / (2.0 * np.pi)}, x
        return
    for frac in NESTED_FRACTIONS:
        try:
            x = family.raise_degree(lower["values"], kind, frac)
        except ValueError:  # an open or shorted lower optimum: there is no branch to add to it
            return
        yield {"kind": kind, "fraction": frac}, x


def _nested_searches(objective, space, family, lower, opt, res, constrained: bool | None = None) -> None:
    """Local searches from the lower-degree optimum plus a small branch (``optimise.nested_searches``),
    the best replacing ``res``'s point when it is better under Deb's rules:
    :meth:`PositiveRealFamily.raise_degree` (``pole_at_infinity``, ``pole_at_zero``) from the degree-
    (n - 1) optimum at each :data:`NESTED_FRACTIONS` size, :meth:`PositiveRealFamily.add_resonance`
    (``resonance``) from the degree-(n - 2) optimum at each of its car's modes
    (:func:`resonance_frequencies`) and :data:`RESONANCE_FRACTIONS` size. ``res.settings
    ["nested_searches"]`` keeps every search's end point (the optimality note counts them).
    ``constrained``: whether the polish treats the violation as a constraint (default: under Eq. 15;
    a front point's limit is one as well)."""
    from suspbench.optimise.polish import polish
    from suspbench.optimise.result import deb_better

    rows = []
    for kind in opt.nested_searches:
        for row, start in _branch_starts(family, lower, kind):
            u = space.to_unit(np.array([start[n] for n in space.names]))
            con = opt.constraints == "paper" if constrained is None else constrained
            p = polish(objective, space, u, constrained=con, method=opt.polish_method)
            res.evaluations += p.evaluations
            rows.append({**row, "objective": float(p.fun), "violation": float(p.violation)})
            if bool(deb_better(p.fun, p.violation, res.fun, res.violation)):
                res.x, res.unit_x, res.fun, res.violation = (
                    space.to_physical(p.unit_x),
                    p.unit_x,
                    p.fun,
                    p.violation,
                )
                res.feasible = bool(p.violation <= 0.0)
                res.at_bounds = space.at_bounds(res.x)
                for r in rows:
                    r.pop("best", None)
                rows[-1]["best"] = True  # the search that gave the result (only the last improvement)
    res.settings["nested_searches"] = rows


def ladder_key(cfg) -> str:
    """The id of a nested rung: its resolved config without ``evaluate`` (which does not change the
    optimum), hashed as a job id."""
    from suspbench.config.sweep import job_id

    data = cfg.model_dump(mode="json")
    data.pop("evaluate", None)
    return job_id(data)


def _lower_degree_optimum(cfg, ladder: str | None = None, solver: Callable | None = None) -> dict:
    """The optimum of the same job one positive-real degree lower (itself nested): ``values``
    (coordinates of the lower family), ``objective``, ``lower`` (its own lower optimum, or None) and,
    with ``nested_searches: [resonance]``, ``modes`` (:func:`resonance_frequencies` of its car).

    With ``ladder`` (a folder), the optimum is read from ``ladder/<key>.json`` when a run of the same
    rung (:func:`ladder_key`) left it there, and written there otherwise. It is the same number either
    way (the same config and seed give the same optimum), so the rung is solved once per folder instead
    of once per higher degree. ``solver`` (default :func:`_optimise`) solves a rung: a front point's
    ladder solves the same point one degree lower.
    """
    import json
    from pathlib import Path

    from suspbench.config.build import build_experiment
    from suspbench.config.schema import PositiveRealSpec

    sus = cfg.suspension
    field = "layout" if isinstance(sus.layout, PositiveRealSpec) else "network"
    spec = getattr(sus, field)
    opts = spec.positive_real.model_copy(update={"degree": spec.positive_real.degree - 1})
    lower_cfg = cfg.model_copy(
        update={"suspension": sus.model_copy(update={field: spec.model_copy(update={"positive_real": opts})})}
    )
    path = Path(ladder) / f"{ladder_key(lower_cfg)}.json" if ladder else None
    if path is not None and path.is_file():
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError):  # a torn or unreadable file: solve the rung again
            pass
    lower_exp = build_experiment(lower_cfg)
    solve_rung = _optimise if solver is None else solver
    names, res, _, _, below = solve_rung(lower_exp, lower_cfg, None, ladder)  # writes the rung's file
    return _rung_record(lower_exp, lower_cfg, names, res, below)


def _rung_record(exp, cfg, names, res, below) -> dict:
    """What :func:`_lower_degree_optimum` returns for the optimum ``res`` of the rung ``cfg``."""
    values = dict(zip(names, (float(v) for v in res.x), strict=True))
    out = {"values": values, "objective": float(res.fun), "lower": below}
    if "resonance" in cfg.optimise.nested_searches:  # the modes of the optimum's car
        car = exp.car.with_values(values)
        out["modes"] = resonance_frequencies(exact.modes(car)[0])
    return out


def _write_rung(ladder: str, cfg, record: dict) -> None:
    """Keep ``record`` as ``<ladder>/<ladder_key(cfg)>.json``, for every job of the folder whose ladder
    passes through this rung (the finished job of a lower degree, or a rung solved inside a higher one)."""
    import json
    import os
    from pathlib import Path

    path = Path(ladder) / f"{ladder_key(cfg)}.json"
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(record) + "\n")
        os.replace(tmp, path)  # atomic: a reader sees the whole file or none
    except OSError:  # a folder this worker cannot write (e.g. a remote Dask worker): no sharing
        tmp.unlink(missing_ok=True)


def optimum_parameters(
    exp, cfg, names, values: dict[str, float], flags: dict, name_network: bool = True
) -> tuple[list[dict], dict]:
    """The parameters rows of an optimum ``values`` (``flags``: element -> the bound it sits at) and
    the job fields of a positive-real family (``family``, ``pr_degree``, ``positive_real``: its
    summary, with ``name_network`` the realisation of a degree-2 network-level optimum as a network)."""
    strut = exp.car.struts[exp.car.tuned[0]]
    family = strut.family
    pr_head: dict = {"family": cfg.suspension.family, "pr_degree": None, "positive_real": None}
    if family is not None:
        import json

        from suspbench.physics import positive_real

        parameters = positive_real.parameter_rows(family, values, flags)
        pr = positive_real.optimum_summary(family, values, exp.vehicle.motor_gain)
        pr_head["pr_degree"] = pr.pop("pr_degree")
        if name_network and family.level == "network" and family.degree == 2:  # the paper's class
            from suspbench.physics.realisation import realisation_summary

            pr["realisation"] = realisation_summary(pr["admittance"]["num"], pr["admittance"]["den"])
        pr_head["positive_real"] = json.dumps(pr, sort_keys=True)
        return parameters, pr_head
    bounds = cfg.optimise.active_bounds
    parameters = []
    for n in names:
        kind = (
            strut.network.element(n).kind if strut.network is not None and n in strut.network.names else None
        )
        kind = kind or strut.layout.element(n).kind
        parameters.append(
            {
                "element": n,
                "value": values[n],
                "unit": ELEMENT_UNITS[kind],
                "lower": float(bounds[n][0]),
                "upper": float(bounds[n][1]),
                "at_bound": flags.get(n),
            }
        )
    return parameters, pr_head


def evaluate_conditions(exp, values: dict[str, float], configured: bool = False) -> list[dict]:
    """Metric rows on the optimisation road and each evaluate condition.

    Cases: ``passive``, ``optimised`` (the car with ``values``) and, with ``configured``, the car with
    the config's own ``suspension.values`` (e.g. the paper's Table 2), so published and optimised
    networks are both evaluated in our model. ``change_pct`` is against passive.
    """
    from suspbench.config.build import road_class_label

    cars = [("optimised", exp.car.with_values(values))]
    if configured:
        cars.append(("configured", exp.car))
    rows: list[dict] = []

    def add(condition, excitation, road_class, speed, stat, results):
        pas = results["passive"]
        for m in METRICS:
            p = float(pas[m])
            for case, res in results.items():
                v = float(res[m])
                ch = None if case == "passive" else change_pct_or_none(v, p)
                rows.append(
                    {
                        "case": case,
                        "condition": condition,
                        "excitation": excitation,
                        "road_class": road_class,
                        "speed_mps": float(speed),
                        "metric": m,
                        "statistic": stat,
                        "unit": UNITS[m],
                        "value": _f(v),
                        "change_pct": ch,
                    }
                )

    def random(name, road, road_class):
        ev = exp.config.evaluator
        results = {"passive": {k: v[0] for k, v in exact.stationary_rms(exp.passive, road, None, ev).items()}}
        for case, car in cars:
            results[case] = {k: v[0] for k, v in exact.stationary_rms(car, road, None, ev).items()}
        add(name, "random", road_class, road.speed, "rms", results)

    random("optimisation", exp.road, road_class_label(exp.config))
    for cond in exp.conditions:
        if cond.excitation == "random":
            random(cond.name, cond.road, cond.road_class)
        else:
            results = {"passive": timedomain.pulse_p2p(exp.passive, cond.pulse, cond.dt)}
            for case, car in cars:
                results[case] = timedomain.pulse_p2p(car, cond.pulse, cond.dt)
            add(cond.name, "pulse", None, cond.speed_mps, "p2p", results)
    return rows


def run_job(job: dict, progress: Callable[[dict], None] | None = None) -> dict:
    """Run one job dict ``{"job_id", "config", "swept"}`` and return the result tables (plain data)."""
    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config
    from suspbench.config.search import network_info
    from suspbench.optimise.objective import degeneracy

    started = _now()
    t0 = time.perf_counter()
    cfg = Config.model_validate(job["config"])
    exp = build_experiment(cfg)
    names, res, objective, _ = optimise(exp, cfg, progress, job.get("ladder"))
    strut = exp.car.struts[exp.car.tuned[0]]
    if res is None:  # nothing to tune: evaluate the configured values
        values = {}
        obj, viol = objective(np.zeros((1, 0)))
        best_obj, feasible, history, evaluations, at_bounds = float(obj[0]), bool(viol[0] == 0), [], 1, []
        restarts, spread, agreement, optimality = 0, None, None, "nothing to optimise"
    else:
        values = {n: float(x) for n, x in zip(names, res.x, strict=True)}
        best_obj, feasible = float(res.objective), bool(res.feasible)
        history = [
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
        evaluations = int(res.evaluations)
        at_bounds = [(names[b.dim], b.bound) for b in res.at_bounds]
        restarts, spread, agreement, optimality = (
            res.restarts,
            res.objective_spread,
            res.agreement,
            res.optimality,
        )
    all_values = {n: float(strut.values[n]) for n in strut.parameter_names if n in strut.values}
    all_values.update(values)
    degenerate = degeneracy(exp.car, exp.passive, all_values)
    stable = bool(spectral.is_stable(exp.car, {k: np.array([v]) for k, v in values.items()})[0])
    if not stable:
        degenerate = "; ".join(filter(None, [degenerate, "UNSTABLE: a pole in the right half-plane"]))
    parameters, pr_head = optimum_parameters(exp, cfg, names, values, dict(at_bounds))
    configured = bool(names) and all(n in strut.values for n in names)
    metrics = evaluate_conditions(exp, values, configured)
    wall = time.perf_counter() - t0
    return {
        "job": {
            "job_id": job["job_id"],
            "status": "done",
            "error": None,
            "wall_s": wall,
            "seed": int(cfg.optimise.seed),
            "method": cfg.optimise.method,
            "network": exp.network,
            "layout": exp.layout,
            **network_info(strut.network if strut.has_mechatronic else None),
            "objective": _f(best_obj),
            "feasible": feasible,
            "evaluations": evaluations,
            "restarts": restarts,
            "objective_spread": None if spread is None else _f(spread),
            "agreement": agreement,
            "optimality": optimality,
            "degenerate": degenerate,
            "at_bounds": ",".join(f"{n}:{b}" for n, b in at_bounds),
            "started": started,
            "finished": _now(),
            **pr_head,
        },
        "metrics": metrics,
        "parameters": parameters,
        "history": history,
    }


def run_job_with_progress(job: dict) -> dict:
    """``run_job`` with a tqdm bar over optimiser iterations (for a single job run in-process).

    The bar goes to stderr and only appears when stderr is a terminal.
    """
    import sys

    from tqdm import tqdm

    cfg = job["config"]["optimise"]
    if cfg["method"] == "multistart":  # a row per design batch and per local search
        from suspbench.config.schema import MultistartConfig
        from suspbench.optimise.multistart import DESIGN_BATCH

        ms = MultistartConfig(**cfg.get("multistart", {}))
        total = -(-ms.samples // DESIGN_BATCH) + ms.starts
    else:
        total = cfg["pso"]["iterations"] if cfg["method"] == "pso" else cfg["de"]["maxiter"]
    total *= int(cfg.get("restarts", 1))
    with tqdm(total=total, desc="iterations", unit="it", disable=not sys.stderr.isatty(), leave=False) as bar:

        def progress(rec: dict) -> None:
            if rec.get("iteration", 0) > 0:
                bar.update(1)
            bar.set_postfix(
                restart=rec.get("restart", 0),
                best=f"{rec['best_objective']:.6g}",
                feasible=rec["violation"] == 0,
            )

        return run_job(job, progress)


def summary(part: dict) -> dict:
    """The ``optimise --json`` object of one job part: objective, feasibility, values (SI) and metrics."""
    res = part.get("result", part)
    job = res["job"]
    out: dict = {
        "job_id": job["job_id"],
        "status": job["status"],
        "objective": job.get("objective"),
        "feasible": job.get("feasible"),
        "restarts": job.get("restarts"),
        "objective_spread": job.get("objective_spread"),
        "agreement": job.get("agreement"),
        "optimality": job.get("optimality"),
        "degenerate": job.get("degenerate"),
        "values": {p["element"]: p["value"] for p in res.get("parameters", [])},
        "units": {p["element"]: p["unit"] for p in res.get("parameters", [])},
        "bounds": {p["element"]: [p.get("lower"), p.get("upper")] for p in res.get("parameters", [])},
        "at_bound": {p["element"]: p["at_bound"] for p in res.get("parameters", []) if p.get("at_bound")},
        "family": job.get("family"),
        "metrics": {"passive": {"rms": {}, "p2p": {}}, "candidate": {"rms": {}, "p2p": {}}},
        "conditions": {},
    }
    out["metrics"]["change_pct"] = {"rms": {}, "p2p": {}}
    if job.get("positive_real"):  # the PR family: the optimal admittance, its checks, the bounds note
        import json

        out["pr_degree"] = job.get("pr_degree")
        out.update(json.loads(job["positive_real"]))
    first_pulse = next((r["condition"] for r in res.get("metrics", []) if r["excitation"] == "pulse"), None)
    for r in res.get("metrics", []):
        cond = out["conditions"].setdefault(
            r["condition"],
            {"excitation": r["excitation"], "speed_mps": r["speed_mps"], "road_class": r["road_class"]},
        )
        if r["case"] == "configured":  # the config's own values (e.g. the paper's Table 2)
            cond.setdefault("configured", {})[r["metric"]] = r["value"]
            continue
        case = "passive" if r["case"] == "passive" else "candidate"
        cond.setdefault(case, {})[r["metric"]] = r["value"]
        if case == "candidate":
            cond.setdefault("change_pct", {})[r["metric"]] = r["change_pct"]
        if r["condition"] == "optimisation" or r["condition"] == first_pulse:
            out["metrics"][case][r["statistic"]][r["metric"]] = r["value"]
            if case == "candidate":
                out["metrics"]["change_pct"][r["statistic"]][r["metric"]] = r["change_pct"]
    return out

"""What one optimisation job costs, estimated from its config alone: objective evaluations at most.

:func:`job_evaluations` is the estimate of ``suspbench plan`` (:mod:`suspbench.plan` adds the
measured rate and the time); :func:`job_cost` is the same number for a runner's job dict, the key by which
the runner submits jobs longest first (:func:`suspbench.runner.run.dispatch_order`).

The count is an upper bound of the optimiser's budget (a stall stops a run early; the polish adds a few
hundred), not a time: jobs of one budget on different networks cost the same here, although the time per
evaluation differs with the candidates the search visits (on configs/paper.yaml's six networks, at 1000
PSO iterations, the same 40,143 evaluations took 2.2 to 4.9 s).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

#: modes in band of a typical car (body, wheels, the strut's own): the ``resonance`` searches per rung
RESONANCE_MODES = 4
#: Evaluations of one local search of a multistart run, about (the polish: SLSQP with batched finite
#: differences, its discrete moves and boundary walk; measured 300-4,300 under Eq. 15, from design points
#: that are still infeasible).
LOCAL_SEARCH_EVALUATIONS = 4000


def per_candidate(opt: Any) -> int:
    """Objective evaluations per candidate point of optimiser settings ``opt`` (``cfg.optimise``): a
    profiled PSO (``optimise.profile``) runs its inner 1-D search for every candidate, else 1."""
    from suspbench.optimise.profile import DEFAULT_COST

    return DEFAULT_COST if getattr(opt, "profile", None) else 1


def job_evaluations(cfg: Any) -> tuple[int, int]:
    """(objective evaluations at most, points per batch) of one job's resolved config."""
    from suspbench.config.build import build_experiment
    from suspbench.optimise.job import NESTED_FRACTIONS, RESONANCE_FRACTIONS, tuned_names

    opt = cfg.optimise
    car = build_experiment(cfg).car
    family = car.struts[car.tuned[0]].family
    d = len(family.names) if family is not None else len(tuned_names(car, opt.active_bounds))
    if d == 0:
        return 0, 0
    runs = int(getattr(opt, "restarts", 1))  # independent restarts, each polished (a few hundred more)
    searches = 0
    if family is not None and opt.nested:  # the nested ladder solves every lower degree once more
        rungs = family.degree - family.min_degree + 1
        runs *= rungs
        # optimise.nested_searches: len(NESTED_FRACTIONS) local searches per kind on each raised rung;
        # resonance: len(RESONANCE_FRACTIONS) per mode of the car two rungs down (about 4 in band)
        kinds = list(getattr(opt, "nested_searches", []))
        searches = (rungs - 1) * len([k for k in kinds if k != "resonance"]) * len(NESTED_FRACTIONS)
        if "resonance" in kinds:
            searches += max(0, rungs - 2) * RESONANCE_MODES * len(RESONANCE_FRACTIONS)
    extra = searches * LOCAL_SEARCH_EVALUATIONS
    if opt.method == "pso":
        per = per_candidate(opt)
        return runs * opt.pso.particles * (opt.pso.iterations + 1) * per + extra, opt.pso.particles
    if opt.method == "multistart":  # the design, then the local searches, which dominate: their
        ms = opt.multistart  # batches are finite-difference gradients of 2d + 1 points (the probe's)
        return runs * (ms.samples + ms.starts * LOCAL_SEARCH_EVALUATIONS) + extra, 2 * d + 1
    batch = opt.de.popsize * d
    return runs * batch * (opt.de.maxiter + 1) + extra, batch


def job_cost(job: Mapping[str, Any]) -> float:
    """:func:`job_evaluations` of a runner job dict ``{"job_id", "config", "swept"}`` (its config as
    JSON data): the runner's dispatch key. Raises what validating or building the config raises."""
    from suspbench.config.schema import Config

    return float(job_evaluations(Config.model_validate(job["config"]))[0])

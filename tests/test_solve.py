"""Local polish, restarts and the shared result type: known answers on test problems."""

from __future__ import annotations

import math

import numpy as np
import pytest

from suspbench.config.schema import OptimiseConfig
from suspbench.optimise.polish import polish
from suspbench.optimise.pso import minimise
from suspbench.optimise.result import AGREEMENT_TOL, OptimiseResult, deb_argbest, optimality_note
from suspbench.optimise.solve import restart_seeds, solve
from suspbench.optimise.space import SearchSpace

pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

from tests.optim_problems import (  # noqa: E402
    Recorder,
    box,
    disc_constrained,
    port,
    rastrigin,
    rosenbrock,
    sphere,
    zero_floor_space,
)

DEFAULT_RESTARTS = OptimiseConfig().restarts


def settings(**kw) -> OptimiseConfig:
    return OptimiseConfig.model_validate(kw)


def log_target(X):
    """x0 wants 0 (absent), x1 wants 5 = 5000 * 1e-3; x1 = 0 is invalid (log10(0))."""
    with np.errstate(divide="ignore"):
        return X[:, 0] / 5000.0 + (np.log10(X[:, 1]) - np.log10(5.0)) ** 2


# ---------------------------------------------------------------------------------------------------------
# polish
# ---------------------------------------------------------------------------------------------------------
def test_polish_converges_on_smooth_problems_and_counts_evaluations():
    sp = box(3)
    rec = Recorder(rosenbrock)
    p = polish(rec, sp, sp.to_unit(np.array([0.5, 0.3, -0.2])), constrained=False)
    np.testing.assert_allclose(sp.to_physical(p.unit_x), [1.0, 1.0, 1.0], atol=1e-5)
    assert p.fun < 1e-10
    assert p.evaluations == sum(len(c) for c in rec.calls) == p.objectives.size
    assert p.calls == len(rec.calls) and p.calls < p.evaluations  # gradients are batched


@pytest.mark.parametrize("start", [[0.2, 0.5], [0.99, 0.99], [1.5, 0.6]], ids=["inside", "near", "outside"])
def test_polish_reaches_a_constrained_optimum_on_the_boundary(start):
    """The hinge violation gives no gradient inside the feasible set: the boundary walk finishes the job."""
    sp = box(2)
    p = polish(disc_constrained, sp, sp.to_unit(np.array(start)), constrained=True)
    assert p.violation == 0.0 and p.fun == pytest.approx(2.0, abs=1e-9)
    np.testing.assert_allclose(sp.to_physical(p.unit_x), [1.0, 1.0], atol=1e-5)


@pytest.mark.parametrize(
    "start",
    [[0.5, 0.5], [0.06, 0.0], [0.01, 0.9]],
    ids=["both present", "x0 at the floor, x1 absent", "x0 absent"],
)
def test_polish_reaches_and_leaves_the_zero_band(start):
    """x0 must go to exactly 0 (reach the band) and x1 from absent to 5 (leave it)."""
    sp = zero_floor_space()
    p = polish(log_target, sp, np.array(start), constrained=False)
    x = sp.to_physical(p.unit_x)
    assert x[0] == 0.0
    assert x[1] == pytest.approx(5.0, rel=1e-5)


def test_polish_shorts_the_port_under_the_constraint():
    """Feasible only with both elements exactly 0: two switch-offs at once, from a point with both present."""
    sp = zero_floor_space()
    start = np.array([0.5, 0.4])
    f0, v0 = port(sp.to_physical(start[None, :]))
    p = polish(port, sp, start, start=(float(f0[0]), float(v0[0])), constrained=True)
    assert p.violation == 0.0 and p.fun == 5.0
    assert sp.to_physical(p.unit_x).tolist() == [0.0, 0.0]


@pytest.mark.parametrize("method", ["slsqp", "trust-constr", "nelder-mead"])
def test_polish_methods_never_worsen_the_start(method):
    sp = box(5, -5.12, 5.12)
    rng = np.random.default_rng(0)
    for u in rng.random((3, 5)):
        f0 = float(rastrigin(sp.to_physical(u[None, :]))[0])
        p = polish(rastrigin, sp, u, start=(f0, 0.0), constrained=False, method=method)
        assert p.fun <= f0


# ---------------------------------------------------------------------------------------------------------
# restarts
# ---------------------------------------------------------------------------------------------------------
def test_restart_seeds_are_spawned_and_prefix_stable():
    a, b = restart_seeds(3, 2), restart_seeds(3, 4)
    assert [s.spawn_key for s in a] == [(0,), (1,)]
    assert all(
        np.array_equal(x.generate_state(4), y.generate_state(4)) for x, y in zip(a, b[:2], strict=True)
    )


def test_rastrigin_5d_global_minimum_with_default_settings():
    res = solve(rastrigin, box(5, -5.12, 5.12), settings(seed=0))
    assert isinstance(res, OptimiseResult)
    assert res.fun < 1e-8 and np.all(np.abs(res.x) < 1e-4)
    # single runs end in local minima (f = 0.995 k): the restarts say so instead of claiming optimality
    assert res.restarts == DEFAULT_RESTARTS and len(res.restart_funs) == DEFAULT_RESTARTS
    assert res.agreement < res.restarts and "disagree" in res.optimality
    assert res.objective_spread == pytest.approx(max(res.restart_funs) - min(res.restart_funs))


@pytest.mark.parametrize(
    "fun, d, answer",
    [(sphere, 5, 0.0), (rosenbrock, 2, 0.0), (disc_constrained, 2, 2.0)],
    ids=["sphere", "rosenbrock", "disc"],
)
def test_known_answers_with_default_settings(fun, d, answer):
    res = solve(fun, box(d), settings(seed=1))
    assert res.feasible and res.fun == pytest.approx(answer, abs=1e-9)
    assert res.agreement == res.restarts == DEFAULT_RESTARTS
    assert res.optimality.startswith(f"PSO+polish and {DEFAULT_RESTARTS} restarts agree")


def test_result_is_the_best_restart_and_counts_everything():
    rec = Recorder(rastrigin)
    res = solve(
        rec, box(3, -5.12, 5.12), settings(seed=2, restarts=3, pso={"particles": 10, "iterations": 20})
    )
    assert res.evaluations == sum(len(c) for c in rec.calls)
    assert res.best_restart == deb_argbest(res.restart_funs, res.restart_violations)
    assert res.fun == min(res.restart_funs)
    h = res.history
    assert [r["iteration"] for r in h] == list(range(len(h)))
    assert [r["stage"] for r in h].count("polish") == 3
    assert [r["restart"] for r in h if r["stage"] == "polish"] == [0, 1, 2]
    assert h[-1]["evaluations"] == res.evaluations
    assert h[-1]["best_objective"] == res.fun
    # each restart's own run: restart k is seeded with child k
    alone = minimise(rastrigin, box(3, -5.12, 5.12), seed=restart_seeds(2, 3)[1], particles=10, iterations=20)
    assert [r for r in h if r["restart"] == 1][0]["mean_objective"] == alone.history[0]["mean_objective"]


def test_same_seed_same_result_and_polish_off():
    kw = {"seed": 5, "restarts": 2, "pso": {"particles": 10, "iterations": 15}}
    a, b = solve(sphere, box(2), settings(**kw)), solve(sphere, box(2), settings(**kw))
    assert np.array_equal(a.x, b.x) and a.history == b.history and a.restart_funs == b.restart_funs
    off = solve(sphere, box(2), settings(**kw, polish=False))
    assert off.polish is None and all(r["stage"] == "swarm" for r in off.history)
    assert off.evaluations == 2 * 10 * 16 < a.evaluations
    assert a.fun <= off.fun


def test_history_best_never_rises_when_the_first_feasible_point_is_worse():
    """The first feasible point has a higher objective than the infeasible incumbent.

    f = x0 is minimised; only a 0.02 x 0.02 square around (4, 4) is feasible, so the initial swarm is all
    infeasible and its least-violating point has x0 < 4. Reporting the objective of the Deb-best point
    made the curve jump up when the swarm became feasible.
    """

    def fun(X):
        return X[:, 0], np.maximum(np.abs(X[:, 0] - 4.0) - 0.01, 0) + np.maximum(
            np.abs(X[:, 1] - 4.0) - 0.01, 0
        )

    res = solve(fun, box(2), settings(seed=0, restarts=2))
    assert res.feasible and res.fun == pytest.approx(3.99, abs=1e-6)
    h = res.history
    first = next(i for i, r in enumerate(h) if r["best_violation"] == 0.0)
    assert first > 0 and all(math.isnan(r["best_objective"]) for r in h[:first])
    best = [r["best_objective"] for r in h[first:]]
    assert all(b1 <= b0 for b0, b1 in zip(best, best[1:], strict=False))
    viol = [r["best_violation"] for r in h]
    assert all(v1 <= v0 for v0, v1 in zip(viol, viol[1:], strict=False))


def test_de_restarts_and_scipy_polish():
    res = solve(disc_constrained, box(2), settings(method="de", seed=0, restarts=2, de={"maxiter": 60}))
    assert res.method == "de" and res.restarts == 2 and res.polish["method"] == "scipy trust-constr"
    assert res.feasible and res.fun == pytest.approx(2.0, abs=1e-6)
    assert [r["stage"] for r in res.history].count("polish") == 2
    free = solve(sphere, box(3), settings(method="de", seed=0, restarts=2, de={"maxiter": 60}))
    assert free.polish["method"] == "scipy L-BFGS-B" and free.fun < 1e-10  # no constraint ever bit


def test_optimality_note_and_agreement():
    funs, viols = [4.99790, 4.99791, 5.0], [0.0, 0.0, 0.0]
    r = OptimiseResult(x=np.zeros(1), fun=4.9979, violation=0.0, feasible=True, evaluations=1, iterations=1,
                       history=[], restarts=3, restart_funs=funs, restart_violations=viols)  # fmt: skip
    assert r.agreement == 2 and r.objective_spread == pytest.approx(0.0021)
    assert r.optimality.startswith("restarts disagree by 0.0021 (2 of 3 within 1e-04")
    assert optimality_note("pso", True, [1.0, 1.0 + AGREEMENT_TOL / 2], [0, 0]).startswith(
        "PSO+polish and 2 restarts agree"
    )
    assert "infeasible" in optimality_note("de", True, [1.0, 0.5], [0.0, 0.3])


def test_settings_reach_the_optimisers_unchanged():
    """job.optimise passes the settings model: each PSOConfig / DEConfig field is an optimiser keyword."""
    import inspect

    from suspbench.optimise.de import minimise_de

    pso_kw = set(inspect.signature(minimise).parameters)
    de_kw = set(inspect.signature(minimise_de).parameters)
    assert set(OptimiseConfig().pso.model_dump()) <= pso_kw
    assert set(OptimiseConfig().de.model_dump()) <= de_kw
    sp = SearchSpace([0.0], [1.0], "linear")
    rec = Recorder(sphere)
    solve(rec, sp, settings(restarts=1, polish=False, pso={"particles": 7, "iterations": 3}))
    assert [len(c) for c in rec.calls] == [7] * 4

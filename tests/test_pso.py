"""Search-space scaling and the particle swarm optimiser (paper Eqs. 11-12)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from suspbench.errors import UserError
from suspbench.optimise.pso import latin_hypercube, minimise
from suspbench.optimise.result import WORST, OptimiseResult, deb_better, sanitise
from suspbench.optimise.space import AtBound, SearchSpace

pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")


from tests.optim_problems import Recorder, box, disc_constrained, rosenbrock, sphere  # noqa: E402


# ---------------------------------------------------------------------------------------------------------
# building blocks
# ---------------------------------------------------------------------------------------------------------
def test_deb_rules():
    # a vs b: feasible beats infeasible; feasible by objective; infeasible by violation; ties keep b
    oa = np.array([5.0, 1.0, 2.0, 9.0, 0.0, 3.0, 3.0])
    va = np.array([0.0, 0.0, 0.0, 0.5, 0.1, 0.2, 0.0])
    ob = np.array([1.0, 2.0, 2.0, 0.0, 0.0, 3.0, 3.0])
    vb = np.array([0.1, 0.0, 0.0, 0.6, 0.0, 0.2, 0.0])
    assert deb_better(oa, va, ob, vb).tolist() == [True, True, False, True, False, False, False]


def test_sanitise_handles_nonfinite_and_negative():
    obj, viol, bad = sanitise((np.array([1.0, np.nan, np.inf, 2.0, -np.inf]), [0.0, 0.0, 0.0, -1.0, 0.0]), 5)
    assert bad.tolist() == [False, True, True, False, True]
    assert obj.tolist() == [1.0, WORST, WORST, 2.0, WORST]
    assert viol.tolist() == [0.0, WORST, WORST, 0.0, WORST]
    obj, viol, bad = sanitise(np.array([1.0, 2.0]), 2, extra_violation=[np.nan, 0.5])
    assert obj.tolist() == [WORST, 2.0] and viol.tolist() == [WORST, 0.5]
    with pytest.raises(ValueError):
        sanitise(np.zeros(3), 4)
    with pytest.raises(ValueError):
        sanitise((np.zeros(4), np.zeros(3)), 4)


def test_latin_hypercube_is_stratified():
    U = latin_hypercube(np.random.default_rng(3), 40, 5)
    assert U.shape == (40, 5) and U.min() >= 0.0 and U.max() < 1.0
    for j in range(5):
        assert sorted(np.floor(U[:, j] * 40).astype(int)) == list(range(40))


# ---------------------------------------------------------------------------------------------------------
# known answers
# ---------------------------------------------------------------------------------------------------------
def test_sphere_defaults():
    res = minimise(sphere, box(5), seed=1)
    assert isinstance(res, OptimiseResult)
    assert res.objective < 1e-6 and np.all(np.abs(res.x) < 1e-3)
    assert res.feasible and res.violation == 0.0
    assert res.iterations == 100 and res.evaluations == 40 * 101 and len(res.history) == 101
    assert res.stop_reason == "iterations" and res.method == "pso" and res.at_bounds == []
    assert res.settings["inertia"] == 0.7298 and res.settings["d1"] == res.settings["d2"] == 1.49618


def test_rosenbrock_2d():
    res = minimise(rosenbrock, box(2), seed=2, iterations=200)
    assert res.objective < 1e-6
    np.testing.assert_allclose(res.x, [1.0, 1.0], atol=1e-2)


def test_constrained_optimum_on_the_boundary():
    res = minimise(disc_constrained, box(2), seed=3, iterations=200)
    assert res.feasible and res.violation == 0.0
    assert abs(res.objective - 2.0) < 1e-3
    np.testing.assert_allclose(res.x, [1.0, 1.0], atol=2e-2)
    assert res.x.sum() <= 2.0
    # the swarm starts mostly infeasible-free but the history must track feasibility
    assert all(0.0 <= h["feasible_fraction"] <= 1.0 for h in res.history)
    best = [h["best_objective"] for h in res.history]
    assert all(b1 <= b0 for b0, b1 in zip(best, best[1:], strict=False))  # feasible from iteration 0 on


def test_no_feasible_point_is_reported_explicitly():
    def impossible(X):  # wants x0 = 10, outside [-5, 5]; violation decreases towards x0 = 5
        return X[:, 1] ** 2, np.abs(X[:, 0] - 10.0)

    res = minimise(impossible, box(2), seed=4, iterations=60)
    assert not res.feasible and res.violation > 0.0
    assert res.violation == pytest.approx(5.0, abs=1e-2)
    assert AtBound(0, "upper") in res.at_bounds
    assert all(h["feasible_fraction"] == 0.0 for h in res.history)


def test_at_bounds_flags_optimum_on_a_bound():
    def f(X):  # x0 wants 2 (upper is 1), x1 wants -3 (lower is -1), x2 interior at 0.3
        return (X[:, 0] - 2.0) ** 2 + (X[:, 1] + 3.0) ** 2 + (X[:, 2] - 0.3) ** 2

    res = minimise(f, SearchSpace([-1] * 3, [1] * 3, "linear", names=["a", "b", "c"]), seed=5, iterations=200)
    assert res.at_bounds == [AtBound(0, "upper"), AtBound(1, "lower")]
    assert res.x[2] == pytest.approx(0.3, abs=1e-3)


def test_log_zero_floor_reaches_exact_zero_and_three_decades_below_upper():
    sp = SearchSpace([0.0, 0.0], [5000.0, 5000.0], "log")  # floor 0.5

    def f(X):
        with np.errstate(divide="ignore"):  # x1 = 0 -> log10(0) = -inf -> treated as invalid
            return X[:, 0] / 5000.0 + (np.log10(X[:, 1]) - np.log10(5.0)) ** 2

    res = minimise(f, sp, seed=6)
    assert res.x[0] == 0.0  # exact zero, not "a small number"
    assert res.x[1] == pytest.approx(5.0, rel=1e-4)  # 5 = 5000 * 10**-3
    assert res.at_bounds == [AtBound(0, "lower")]
    assert res.objective < 1e-10 and res.n_invalid > 0


# ---------------------------------------------------------------------------------------------------------
# robustness, reproducibility, mechanics
# ---------------------------------------------------------------------------------------------------------
def test_nan_and_inf_for_part_of_the_swarm():
    def f(X):
        o = np.sum((X - 1.0) ** 2, axis=1)
        o[X[:, 0] > 1.5] = np.nan
        o[X[:, 1] < -2.0] = np.inf
        return o

    res = minimise(f, box(4), seed=7)
    assert math.isfinite(res.objective) and res.objective < 1e-6 and res.feasible
    assert res.n_invalid > 0
    assert all(math.isfinite(h["best_objective"]) and math.isfinite(h["mean_objective"]) for h in res.history)


def test_all_nan_does_not_break():
    res = minimise(lambda X: np.full(len(X), np.nan), box(3), seed=0, iterations=5)
    assert res.objective == WORST and res.violation == WORST and not res.feasible
    assert res.n_invalid == res.evaluations == 6 * 40
    assert all(math.isnan(h["mean_objective"]) and h["feasible_fraction"] == 0.0 for h in res.history)
    assert np.all(np.isfinite(res.x))


def test_same_seed_bit_identical_different_seed_differs():
    a = minimise(disc_constrained, box(2), seed=11, iterations=30)
    b = minimise(disc_constrained, box(2), seed=11, iterations=30)
    c = minimise(disc_constrained, box(2), seed=12, iterations=30)
    assert np.array_equal(a.x, b.x) and a.objective == b.objective and a.history == b.history
    assert a.evaluations == b.evaluations
    assert not np.array_equal(a.x, c.x) and a.history != c.history


def test_global_random_state_is_untouched():
    np.random.seed(0)  # noqa: NPY002 - the legacy global state is what is being checked
    state = np.random.get_state()[1].copy()  # noqa: NPY002
    a = minimise(sphere, box(3), seed=5, iterations=10)
    assert np.array_equal(np.random.get_state()[1], state)  # noqa: NPY002
    np.random.seed(99)  # noqa: NPY002
    b = minimise(sphere, box(3), seed=5, iterations=10)
    assert np.array_equal(a.x, b.x)


@pytest.mark.parametrize("boundary", ["reflect", "clip", "random"])
def test_one_batched_call_per_iteration_inside_bounds(boundary):
    sp = SearchSpace([-1.0, 0.0, 0.0], [2.0, 5000.0, 1e-2], ["linear", "log", "log"])
    rec = Recorder(lambda X: (X[:, 0] - 2.0) ** 2 + X[:, 1] / 5000 + (X[:, 2] - 1e-3) ** 2 * 1e4)
    res = minimise(rec, sp, seed=8, particles=12, iterations=25, boundary=boundary)
    assert len(rec.calls) == 26 and all(c.shape == (12, 3) for c in rec.calls)
    allx = np.concatenate(rec.calls)
    assert np.all(allx >= sp.lower) and np.all(allx <= sp.upper)
    assert res.evaluations == 12 * 26
    assert res.objective < 1e-2


def test_reflect_does_not_fake_an_at_bound_optimum():
    # interior optimum 0.5 % of the range below the upper bound: reflect finds it; clip parks particles
    # on the bound and reports a spurious at-bound optimum (the reason reflect is the default)
    sp = box(4, 0.0, 1.0)

    def f(X):
        return np.sum((X - 0.995) ** 2, axis=1)

    refl = minimise(f, sp, seed=0)
    assert refl.objective < 1e-9 and refl.at_bounds == []
    clip = minimise(f, sp, seed=0, boundary="clip")
    assert clip.objective > 1e-5 and any(h.bound == "upper" for h in clip.at_bounds)


@pytest.mark.parametrize("boundary", ["reflect", "clip", "random"])
def test_boundary_policies_solve_sphere(boundary):
    res = minimise(sphere, box(3), seed=9, boundary=boundary)
    assert res.objective < 1e-6


def test_velocity_clamp_limits_the_step_in_the_unit_cube():
    sp = box(3)
    rec = Recorder(sphere)
    minimise(rec, sp, seed=10, particles=10, iterations=20, velocity_clamp=0.05)
    U = np.stack([sp.to_unit(c) for c in rec.calls])  # (iter, n, d)
    assert np.abs(np.diff(U, axis=0)).max() <= 0.05 + 1e-12


@pytest.mark.parametrize("init", ["lhs", "uniform"])
def test_initial_sampling(init):
    sp = box(4, 0.0, 1.0)
    rec = Recorder(sphere)
    minimise(rec, sp, seed=11, particles=20, iterations=0, init=init)
    strata = [sorted(np.floor(rec.calls[0][:, j] * 20).astype(int)) for j in range(4)]
    stratified = all(s == list(range(20)) for s in strata)
    assert stratified == (init == "lhs")


def test_stall_stop_and_callback_stop():
    res = minimise(lambda X: np.ones(len(X)), box(2), seed=0, stall_iterations=5)
    assert res.stop_reason == "stall" and res.iterations == 5 and len(res.history) == 6

    seen = []

    def cb(rec):
        seen.append(rec)
        return rec["iteration"] == 3

    res = minimise(sphere, box(2), seed=0, callback=cb)
    assert res.stop_reason == "callback" and res.iterations == 3 and len(seen) == 4
    assert set(seen[0]) >= {"iteration", "best_objective", "mean_objective", "feasible_fraction", "x"}
    assert np.array_equal(seen[-1]["x"], res.x)


def test_constraint_fn_adds_violation():
    # unconstrained objective, a separate cheap constraint x0 >= 1
    res = minimise(
        sphere, box(2), seed=12, iterations=150, constraint_fn=lambda X: np.maximum(1.0 - X[:, 0], 0)
    )
    assert res.feasible and res.x[0] >= 1.0
    np.testing.assert_allclose(res.x, [1.0, 0.0], atol=1e-2)


@pytest.mark.parametrize(
    "kw",
    [{"particles": 0}, {"iterations": -1}, {"boundary": "wrap"}, {"init": "sobol"}, {"velocity_clamp": 0.0},
     {"inertia": np.nan}, {"stall_iterations": 0}],
)  # fmt: skip
def test_rejects_bad_settings(kw):
    with pytest.raises(UserError):
        minimise(sphere, box(2), seed=0, **kw)


def test_bad_return_shape_is_an_error():
    with pytest.raises(ValueError):
        minimise(lambda X: np.zeros(len(X) + 1), box(2), seed=0, iterations=1)

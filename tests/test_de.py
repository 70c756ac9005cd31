"""Cross-check optimiser: scipy differential evolution on the same unit cube and Deb rules."""

from __future__ import annotations

import numpy as np
import pytest

from suspbench.errors import UserError
from suspbench.optimise.de import minimise_de
from suspbench.optimise.pso import minimise
from suspbench.optimise.result import OptimiseResult
from suspbench.optimise.space import AtBound, SearchSpace

pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")


from tests.optim_problems import Recorder, box, disc_constrained, sphere  # noqa: E402


def test_de_sphere():
    res = minimise_de(sphere, box(5), seed=1, maxiter=400, tol=1e-12)
    assert isinstance(res, OptimiseResult) and res.method == "de"
    assert res.objective < 1e-6 and res.feasible


def test_de_constrained_matches_closed_form_and_pso():
    res = minimise_de(disc_constrained, box(2), seed=2, maxiter=500, tol=1e-8)
    assert res.feasible and res.violation == 0.0
    assert abs(res.objective - 2.0) < 1e-6
    np.testing.assert_allclose(res.x, [1.0, 1.0], atol=1e-3)
    pso = minimise(disc_constrained, box(2), seed=2, iterations=200)
    assert abs(pso.objective - res.objective) < 1e-3


def test_de_one_vectorised_call_per_generation_and_counts():
    rec = Recorder(disc_constrained)
    res = minimise_de(rec, box(2), seed=3, maxiter=20, popsize=10, tol=0.0)
    S = 10 * 2
    # initial population + one call per generation, each the whole trial population in physical units;
    # a trial identical to an already evaluated point is served from the memo, so a batch may be short
    assert len(rec.calls) == res.iterations + 1 == len(res.history)
    assert rec.calls[0].shape == (S, 2)
    assert all(c.ndim == 2 and c.shape[1] == 2 and 0 < c.shape[0] <= S for c in rec.calls)
    assert res.evaluations == sum(len(c) for c in rec.calls)
    assert [h["iteration"] for h in res.history] == list(range(len(res.history)))
    allx = np.concatenate(rec.calls)
    assert np.all(allx >= -5.0) and np.all(allx <= 5.0)


def test_de_same_seed_identical_different_seed_differs():
    a = minimise_de(disc_constrained, box(2), seed=4, maxiter=30, tol=0.0)
    b = minimise_de(disc_constrained, box(2), seed=4, maxiter=30, tol=0.0)
    c = minimise_de(disc_constrained, box(2), seed=5, maxiter=30, tol=0.0)
    assert np.array_equal(a.x, b.x) and a.history == b.history and a.evaluations == b.evaluations
    assert not np.array_equal(a.x, c.x)


def test_de_log_zero_floor_and_nonfinite():
    sp = SearchSpace([0.0, 0.0], [5000.0, 5000.0], "log")

    def f(X):
        with np.errstate(divide="ignore"):
            return X[:, 0] / 5000.0 + (np.log10(X[:, 1]) - np.log10(5.0)) ** 2

    res = minimise_de(f, sp, seed=6, maxiter=300, tol=1e-10)
    assert res.x[0] == 0.0 and res.x[1] == pytest.approx(5.0, rel=1e-4)
    assert res.at_bounds == [AtBound(0, "lower")] and res.n_invalid > 0 and res.feasible


def test_de_no_feasible_point_reported():
    res = minimise_de(lambda X: (X[:, 1] ** 2, np.abs(X[:, 0] - 10.0)), box(2), seed=7, maxiter=40)
    assert not res.feasible and res.violation == pytest.approx(5.0, abs=1e-2)
    assert AtBound(0, "upper") in res.at_bounds


def test_de_callback_can_stop():
    seen = []
    res = minimise_de(sphere, box(2), seed=8, maxiter=100, tol=0.0,
                      callback=lambda r: seen.append(r) or r["iteration"] >= 5)  # fmt: skip
    assert res.iterations == 5 and len(seen) == 5 and "x" in seen[-1]


def test_de_rejects_bad_settings():
    with pytest.raises(UserError):
        minimise_de(sphere, box(2), seed=0, popsize=0)

"""The search space (optimise/space.py): linear and log scaling, the zero floor of a log bound, at-bound
flags and bad input (paper Eq. 11's bounds)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from suspbench.errors import UserError
from suspbench.optimise.space import AtBound, SearchSpace


def test_linear_and_log_round_trip_vectorised():
    sp = SearchSpace([-2.0, 1e-3, 10.0], [3.0, 1e2, 1e4], ["linear", "log", "log"])
    u = np.random.default_rng(0).random((7, 3))
    x = sp.to_physical(u)
    assert x.shape == (7, 3)
    np.testing.assert_allclose(sp.to_unit(x), u, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sp.to_physical(sp.to_unit(x)), x, rtol=1e-12)
    # log is log-uniform: the geometric midpoint sits at u = 0.5
    np.testing.assert_allclose(sp.to_physical([0.5, 0.5, 0.5]), [0.5, 10**-0.5, 10**2.5], rtol=1e-12)
    # (d,) and (a, b, d) shapes work too
    assert sp.to_physical(u[0]).shape == (3,)
    assert sp.to_physical(u.reshape(7, 1, 3)).shape == (7, 1, 3)


def test_end_points_are_exact_and_out_of_range_is_clipped():
    sp = SearchSpace([0.0, 1e-3, -1.0], [5000.0, 7.0, 1.0], ["log", "log", "linear"])
    assert np.array_equal(sp.to_physical([0.0, 0.0, 0.0]), [0.0, 1e-3, -1.0])
    assert np.array_equal(sp.to_physical([1.0, 1.0, 1.0]), [5000.0, 7.0, 1.0])
    assert np.array_equal(sp.to_physical([-0.5, -3.0, 9.0]), [0.0, 1e-3, 1.0])
    assert np.array_equal(sp.to_unit([1e9, 1e9, -1e9]), [1.0, 1.0, 0.0])


def test_log_with_zero_lower_bound_uses_documented_floor():
    sp = SearchSpace([0.0, 0.0], [5000.0, 0.01], "log", decades=[4, 2], zero_width=0.1)
    np.testing.assert_allclose(sp.floor, [0.5, 1e-4], rtol=1e-15)
    # [0, u0) -> exactly 0
    u = np.array([[0.0, 0.0], [0.05, 0.05], [0.0999999, 0.0999999]])
    assert np.array_equal(sp.to_physical(u), np.zeros((3, 2)))
    # u0 -> floor, 1 -> upper, log-uniform in between
    assert np.array_equal(sp.to_physical([0.1, 0.1]), sp.floor)
    assert np.array_equal(sp.to_physical([1.0, 1.0]), [5000.0, 0.01])
    mid = sp.to_physical([0.55, 0.55])
    np.testing.assert_allclose(mid, [0.5 * 1e2, 1e-4 * 10.0], rtol=1e-12)
    # inverse: 0 -> 0, below the floor -> floor, else exact round trip
    assert np.array_equal(sp.to_unit([0.0, 0.0]), [0.0, 0.0])
    np.testing.assert_allclose(sp.to_unit([0.01, 1e-6]), [0.1, 0.1], atol=1e-15)
    x = np.array([[0.5, 1e-4], [3.0, 2e-3], [4999.0, 0.0099], [0.0, 0.0]])
    np.testing.assert_allclose(sp.to_physical(sp.to_unit(x)), x, rtol=1e-12)


def test_zero_floor_defaults():
    sp = SearchSpace([0.0], [10e-3], "log")
    assert sp.decades[0] == 4.0 and sp.zero_width[0] == 0.05
    np.testing.assert_allclose(sp.floor, [1e-6])
    assert sp.to_physical([0.049])[0] == 0.0 and sp.to_physical([0.05])[0] == pytest.approx(1e-6)


@settings(max_examples=60, deadline=None)
@given(
    u=st.lists(st.floats(0.0, 1.0), min_size=3, max_size=3),
    decades=st.floats(0.5, 12.0),
    zero_width=st.floats(0.0, 0.5),
)
def test_round_trip_property(u, decades, zero_width):
    sp = SearchSpace([0.0, 1e-6, -3.0], [5000.0, 1.0, 4.0], ["log", "log", "linear"], decades=decades,
                     zero_width=zero_width)  # fmt: skip
    u = np.array(u)
    x = sp.to_physical(u)
    assert np.all((x >= sp.lower) & (x <= sp.upper))
    back = sp.to_unit(x)
    if u[0] < zero_width:
        assert x[0] == 0.0 and back[0] == 0.0
        u, back = u[1:], back[1:]
    np.testing.assert_allclose(back, u, atol=1e-9)


@pytest.mark.parametrize(
    ("lower", "upper", "scaling"),
    [([-1.0], [1.0], "log"), ([1.0], [1.0], "linear"), ([2.0], [1.0], "linear"), ([0.0], [1.0], "cubic"),
     ([0.0, 0.0], [1.0], "linear"), ([0.0], [np.inf], "linear"), ([0.0, 1.0], [1.0, 2.0], ["linear"])],
)  # fmt: skip
def test_space_rejects_bad_input(lower, upper, scaling):
    with pytest.raises(UserError):
        SearchSpace(lower, upper, scaling)


def test_space_rejects_bad_floor_settings():
    with pytest.raises(UserError):
        SearchSpace([0.0], [1.0], "log", decades=0)
    with pytest.raises(UserError):
        SearchSpace([0.0], [1.0], "log", zero_width=1.0)
    with pytest.raises(ValueError):
        SearchSpace([0.0], [1.0], "linear").to_physical(np.zeros((3, 2)))


def test_at_bounds_semantics():
    sp = SearchSpace([-1, -1, 0, 0, 0, 1e-3], [1, 1, 5000, 5000, 5000, 1.0], ["linear"] * 2 + ["log"] * 4)
    x = np.array([-0.9995, 0.9999, 0.0, 0.5, 5.0, 1e-3])
    hits = sp.at_bounds(x)
    assert hits == [AtBound(0, "lower"), AtBound(1, "upper"), AtBound(2, "lower"), AtBound(3, "floor"),
                    AtBound(5, "lower")]  # fmt: skip
    # 5 (three decades below 5000) is a live value, not "at the lower bound"
    assert 4 not in [h.dim for h in hits]
    assert sp.at_bounds(np.array([0.5, 0.0, 2.0, 4999.99, 100.0, 0.5])) == [AtBound(3, "upper")]

"""The compiled first-order recursions against scipy.signal.lfilter, the filter they replace: the same
arithmetic, so the same numbers to the last bit, real and complex, with and without an initial state."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import lfilter

from suspbench.physics.recursion import ar1, first_order


@pytest.mark.parametrize("pole", [0.0, 0.3, -0.97, 0.999999, 1.0 + 1e-9])
def test_a_real_mode_is_lfilter_to_the_last_bit(pole):
    rng = np.random.default_rng(0)
    x = rng.standard_normal(5000) * 10.0 ** rng.uniform(-8, 8, 5000)
    y0 = float(rng.standard_normal())
    ref = lfilter([0.0, 1.0], [1.0, -pole], x, zi=[y0])[0]
    assert np.array_equal(first_order(pole, x, y0), ref)


@pytest.mark.parametrize("pole", [0.5j, 0.9 * np.exp(0.3j), 0.99999 * np.exp(-2.1j), -0.2 + 0.0j])
def test_a_complex_mode_is_lfilter_to_the_last_bit(pole):
    rng = np.random.default_rng(1)
    x = rng.standard_normal(4000) + 1j * rng.standard_normal(4000)
    y0 = complex(rng.standard_normal(), rng.standard_normal())
    ref = lfilter([0.0, 1.0], [1.0, -pole], x, zi=[y0])[0]
    assert np.array_equal(first_order(pole, x, y0), ref)


def test_the_ar1_is_lfilter_to_the_last_bit_and_its_closed_form():
    rng = np.random.default_rng(2)
    x = rng.standard_normal(10_000)
    a = float(np.exp(-0.37))
    got = ar1(a, x)
    assert np.array_equal(got, lfilter([1.0], [1.0, -a], x))
    # closed form on a short record: g[n] = sum_k a^(n-k) x[k]
    n = np.arange(12)
    closed = np.array([np.sum(a ** (m - n[: m + 1]) * x[: m + 1]) for m in n])
    assert got[:12] == pytest.approx(closed, rel=1e-12)
    assert ar1(a, np.array([])).shape == (0,)

"""The compiled loops of the positive-real test and the constant repair give the same numbers, to the
last bit, as the array formulation they replace (written out here as the reference: numpy operations on
whole batches), on random polynomials with exact zeros, leading and trailing zeros, mixed signs and
coefficients spanning many decades, alone and inside batches.

Powers with a non-trivial exponent are taken elementwise by the C library's ``pow`` (:func:`_pow`), as
the compiled loops take them: numpy's own ``**`` on arrays runs SIMD routines on some CPUs (AVX-512),
which differ from ``pow`` in the last bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from suspbench.physics import positive_real as pr
from suspbench.physics.netlist import polymul

# --------------------------------------------------------------------------- the array reference


def _pow(x, e):
    """``x ** e`` elementwise (broadcast) with numpy's exact cases (exponents 0, 1, 2, -1 and 0.5) and the C
    library's ``pow`` (``math.pow``) for every other exponent; inf where it overflows."""

    def one(a: float, b: float) -> float:
        if b in (0.0, 1.0, 2.0, -1.0, 0.5):
            return float(np.float64(a) ** b)
        try:
            return math.pow(a, b)
        except OverflowError:
            return math.inf

    x, e = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(e, dtype=float))
    return np.array([one(a, b) for a, b in zip(x.ravel(), e.ravel(), strict=True)]).reshape(x.shape)


def _polymul_ref(a, b):
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    out = np.zeros((max(a.shape[0], b.shape[0]), a.shape[1] + b.shape[1] - 1))
    for j in range(b.shape[1]):
        out[:, j : j + a.shape[1]] += a * b[:, j : j + 1]
    return out


def _reflect(c):
    return c * (-1.0) ** np.arange(c.shape[1] - 1, -1, -1)


def _lead_trail(c):
    nz = c != 0
    anyz = nz.any(axis=1)
    first = np.where(anyz, nz.argmax(axis=1), c.shape[1])
    last = np.where(anyz, c.shape[1] - 1 - nz[:, ::-1].argmax(axis=1), -1)
    return first, last


def _roots(c):
    c = np.atleast_2d(c)
    width = c.shape[1]
    out = np.full((c.shape[0], max(width - 1, 1)), np.nan, dtype=complex)
    first, last = _lead_trail(c)
    for lead in np.unique(first):
        for tail in np.unique(last[first == lead]):
            rows = np.flatnonzero((first == lead) & (last == tail))
            if tail < lead:
                continue
            zeros_at_0 = width - 1 - tail
            p = c[rows, lead : tail + 1]
            deg = p.shape[1] - 1
            if deg >= 1:
                w = _pow(np.abs(p[:, -1]) / np.abs(p[:, 0]), 1.0 / deg)
                scaled = p * _pow(w[:, None], np.arange(deg, -1, -1)[None, :])
                comp = np.zeros((len(rows), deg, deg))
                comp[:, 0, :] = -scaled[:, 1:] / scaled[:, :1]
                if deg > 1:
                    comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
                out[rows, :deg] = np.linalg.eigvals(comp) * w[:, None]
            if zeros_at_0:
                out[rows, deg : deg + zeros_at_0] = 0.0
    return out


def _polyval(c, x):
    out = np.broadcast_to(c[:, :1], x.shape).astype(float)
    for j in range(1, c.shape[1]):
        out = out * x + c[:, j : j + 1]
    return out


def _even_part(num, den):
    p = _polymul_ref(num, _reflect(den))
    powers = np.arange(p.shape[1] - 1, -1, -1)
    return p[:, powers % 2 == 0] * ((-1.0) ** (powers[powers % 2 == 0] // 2))[None, :]


def _halfline(e, scale, rtol):
    bsz, width = e.shape
    first, _ = _lead_trail(e)
    zero = first >= width
    lead = np.where(zero, 0.0, e[np.arange(bsz), np.minimum(first, width - 1)])
    cands = [np.zeros((bsz, 1))]
    if width > 2:
        r = _roots(e[:, :-1] * np.arange(width - 1, 0, -1)[None, :])
        real = np.abs(r.imag) <= 1e-6 * np.maximum(np.abs(r), 1e-300)
        cands.append(np.where(real & (r.real > 0), r.real, 0.0))
    x = np.concatenate(cands, axis=1)
    val = _polyval(e, x)
    nor = _polyval(np.abs(e), x)
    val = np.where(np.abs(val) <= rtol * nor, 0.0, val)
    sc = scale(x)
    ratio = np.where(sc > 0, val / np.where(sc > 0, sc, 1.0), np.sign(val))
    ratio = np.where(np.isfinite(ratio), ratio, np.sign(val))
    margin = np.minimum(np.where(lead < 0, -1.0, 1.0), np.clip(ratio, -1.0, 1.0).min(axis=1))
    return np.where(zero, 0.0, margin)


def _even_margin(num, den):
    nn, dd = _even_part(num, num), _even_part(den, den)

    def scale(x):
        return np.sqrt(np.maximum(_polyval(nn, x), 0.0) * np.maximum(_polyval(dd, x), 0.0))

    return _halfline(_even_part(num, den), scale, 64 * np.finfo(float).eps)


def _hurwitz(p):
    first, last = _lead_trail(p)
    allzero = first >= p.shape[1]
    r = _roots(p)
    ratio = np.where(np.isnan(r), -1.0, r.real / np.maximum(np.abs(r), 1e-300))
    m = np.where(np.isnan(r), -1.0, ratio).max(axis=1)
    m = np.where(last < p.shape[1] - 1, np.maximum(m, 0.0), m)
    sgn = np.sign(p)
    lead_sign = np.where(allzero, 1.0, sgn[np.arange(p.shape[0]), np.minimum(first, p.shape[1] - 1)])
    cols = np.arange(p.shape[1])[None, :]
    inside = (cols >= first[:, None]) & (cols <= last[:, None])
    mixed = np.any(inside & (sgn * lead_sign[:, None] <= 0), axis=1)
    m = np.where(mixed, np.maximum(m, 0.0), m)
    return np.where(allzero, 1.0, m)


def _deficit(num, den, tol=pr.PR_TOL):
    nn = np.sqrt((num * num).sum(axis=1))
    nd = np.sqrt((den * den).sum(axis=1))
    open_, short = nn == 0, nd == 0
    lam = np.where(open_ | short, 1.0, nn / np.where(nd > 0, nd, 1.0))
    width = max(num.shape[1], den.shape[1])
    pad = lambda c: np.pad(c, ((0, 0), (width - c.shape[1], 0)))  # noqa: E731
    d = np.maximum(0.0, _hurwitz(pad(num) + lam[:, None] * pad(den)) + tol)
    d = d + np.maximum(0.0, -_even_margin(num, den) - tol)
    d = np.where(open_ & ~short, 0.0, d)
    d = np.where(short & ~open_, 0.0, d)
    return np.where(open_ & short, 2.0, d)


def _shift(num, den):
    e, dd = _even_part(num, den), _even_part(den, den)
    width = max(e.shape[1], dd.shape[1])
    e = np.pad(e, ((0, 0), (width - e.shape[1], 0)))
    dd = np.pad(dd, ((0, 0), (width - dd.shape[1], 0)))
    bsz = e.shape[0]
    strict = _hurwitz(den) < -pr.PR_TOL
    cands = [np.zeros((bsz, 1))]
    if width > 1:
        k = np.arange(width - 1, 0, -1)[None, :]
        crit = _polymul_ref(e[:, :-1] * k, dd) - _polymul_ref(e, dd[:, :-1] * k)
        r = _roots(crit)
        real = np.abs(r.imag) <= 1e-6 * np.maximum(np.abs(r), 1e-300)
        cands.append(np.where(real & (r.real > 0), r.real, 0.0))
    x = np.concatenate(cands, axis=1)
    ratio = _polyval(e, x) / _polyval(dd, x)
    m = np.nanmin(np.where(np.isfinite(ratio), ratio, np.inf), axis=1)
    fe, _ = _lead_trail(e)
    fd, _ = _lead_trail(dd)
    idx = np.arange(bsz)
    le = np.where(fe < width, e[idx, np.minimum(fe, width - 1)], 0.0)
    ld = np.where(fd < width, dd[idx, np.minimum(fd, width - 1)], 1.0)
    inf_ratio = np.where(fe < fd, -np.inf * (le < 0) + 0.0, np.where(fe == fd, le / ld, 0.0))
    inf_ratio = np.where((fe < fd) & (le > 0), np.inf, inf_ratio)
    inf_ratio = np.where(fe > fd, 0.0, inf_ratio)
    m = np.minimum(m, inf_ratio)
    return np.where(strict & np.isfinite(m), np.maximum(0.0, -m), 0.0)


# --------------------------------------------------------------------------- the corpus


def _corpus(rng, n, width, signed):
    """n rows of ``width`` coefficients: magnitudes over 24 decades, exact zeros anywhere (leading,
    trailing, inside, whole rows), negative ones when ``signed``."""
    c = 10.0 ** rng.uniform(-12, 12, (n, width))
    if signed:
        c *= np.where(rng.uniform(size=(n, width)) < 0.25, -1.0, 1.0)
    c[rng.uniform(size=(n, width)) < 0.2] = 0.0
    c[:: max(n // 10, 1)] = 0.0  # whole zero rows
    c[1 :: max(n // 7, 1), 0] = 0.0  # a leading zero
    c[2 :: max(n // 5, 1), -1] = 0.0  # a root at 0
    return c


def _same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


CASES = [(w1, w2, signed) for w1 in (1, 2, 3, 4, 5, 6) for w2 in (1, 2, 3, 5, 6) for signed in (False, True)]


@pytest.mark.parametrize(("wn", "wd", "signed"), CASES)
def test_compiled_loops_equal_the_array_code(wn, wd, signed):
    rng = np.random.default_rng(1000 * wn + 10 * wd + signed)
    num, den = _corpus(rng, 60, wn, signed), _corpus(rng, 60, wd, signed)
    with np.errstate(all="ignore"):
        assert _same(pr._roots(den), _roots(den))
        assert _same(pr.hurwitz_margin(den), _hurwitz(den))
        assert _same(pr.even_part(num, den), _even_part(num, den))
        assert _same(pr.even_margin(num, den), _even_margin(num, den))
        assert _same(pr.pr_deficit(num, den), _deficit(num, den))
        assert _same(pr.constant_shift(num, den), _shift(num, den))
        assert _same(polymul(num, den), _polymul_ref(num, den))
        # each row alone gives what it gives inside the batch
        for i in (0, 3, 17, 59):
            assert _same(pr.pr_deficit(num[i : i + 1], den[i : i + 1]), _deficit(num, den)[i : i + 1])
            assert _same(pr.constant_shift(num[i : i + 1], den[i : i + 1]), _shift(num, den)[i : i + 1])


def test_the_reference_would_see_a_changed_result():
    """The comparison above is strict: one ulp in one coefficient changes the deficit's margins."""
    rng = np.random.default_rng(7)
    num, den = _corpus(rng, 40, 4, True), _corpus(rng, 40, 4, True)
    with np.errstate(all="ignore"):
        base = pr.even_margin(num, den)
        nudged = pr.even_margin(np.where(num != 0, np.nextafter(num, np.inf), 0.0), den)
    assert not _same(base, nudged)


def test_known_answers_survive():
    """(s + 1)/(s + 2) is PR, (s - 1)/(s + 2) is not; 1/(s^2 + s + 1) needs a shift of 1/3 to be PR
    (min over w of Re 1/(1 - w^2 + j w) = -1/3 at w^2 = 2)."""
    assert pr.pr_deficit([[1.0, 1.0]], [[1.0, 2.0]])[0] == 0.0
    assert pr.pr_deficit([[1.0, -1.0]], [[1.0, 2.0]])[0] > 0.0
    assert pr.constant_shift([[0.0, 0.0, 1.0]], [[1.0, 1.0, 1.0]])[0] == pytest.approx(1.0 / 3.0, rel=1e-12)

"""Compiled row loops of the exact positive-real test and the constant repair
(:mod:`suspbench.physics.positive_real`).

The local searches of a positive-real family test one candidate at a time, where numpy's cost per call
(about a microsecond for each of the hundred-odd array operations of one test) is nearly all of the
work. These loops do the same arithmetic per row, in the same order, with numpy's rules for NaN,
infinities and signed zeros (``np.maximum``, ``np.minimum``, ``np.clip``, ``np.sign``; a division by
zero gives inf or NaN), so a row's result is the same to the last bit as the array code's, at any batch
size. Three operations stay in numpy, because their compiled counterparts round differently: the
companion eigenvalues (``np.linalg.eigvals``, numpy's LAPACK), the modulus of a complex root
(``np.abs``) and the rescaling of the roots (complex times real); the sums of squares of
:func:`suspbench.physics.positive_real.pr_deficit` stay numpy reductions too (pairwise summation).
Powers follow numpy's ``array ** scalar``: an exponent of 0.5 is a square root.

Compiled by numba with ``cache=True`` (a few seconds on first use, then loaded from the on-disk cache).
"""

from __future__ import annotations

import numba as nb
import numpy as np

_OPT = {"cache": True, "error_model": "numpy"}
_INNER = {"cache": True, "error_model": "numpy", "no_cpython_wrapper": True, "no_cfunc_wrapper": True}


@nb.njit(**_INNER)
def _maximum(a, b):
    """``np.maximum`` of two floats (NaN propagates)."""
    return a if (a >= b or a != a) else b


@nb.njit(**_INNER)
def _minimum(a, b):
    """``np.minimum`` of two floats (NaN propagates)."""
    return a if (a <= b or a != a) else b


@nb.njit(**_INNER)
def _sign(x):
    """``np.sign`` of a float (NaN stays NaN; both zeros give +0)."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    if x == 0.0:
        return 0.0
    return x


@nb.njit(**_INNER)
def _scalar_power(x, e):
    """``x ** e`` as numpy computes it for an array and a float scalar exponent."""
    if e == 0.5:
        return np.sqrt(x)
    if e == 1.0:
        return x
    if e == 2.0:
        return x * x
    if e == -1.0:
        return 1.0 / x
    if e == 0.0:
        return 1.0
    return x**e


@nb.njit(**_OPT)
def lead_trail(c):
    """Index of the first and last non-zero coefficient per row (width / -1 for all-zero rows)."""
    bsz, width = c.shape
    first = np.full(bsz, width, np.int64)
    last = np.full(bsz, -1, np.int64)
    for i in range(bsz):
        for j in range(width):
            if c[i, j] != 0.0:
                first[i] = j
                break
        for j in range(width - 1, -1, -1):
            if c[i, j] != 0.0:
                last[i] = j
                break
    return first, last


@nb.njit(**_OPT)
def companions(c):
    """Per row of ``c`` (B, width): the degree after trimming (-1 for an all-zero row), the root scale w,
    the number of roots at 0 and the companion matrix (B, m, m) of q(x) = p(w x) in its top-left corner
    (m = max(width - 1, 1))."""
    bsz, width = c.shape
    m = max(width - 1, 1)
    first, last = lead_trail(c)
    deg = np.full(bsz, -1, np.int64)
    scale = np.ones(bsz)
    zeros = np.zeros(bsz, np.int64)
    comp = np.zeros((bsz, m, m))
    for i in range(bsz):
        lead, tail = first[i], last[i]
        if tail < lead:
            continue
        d = tail - lead
        deg[i] = d
        zeros[i] = width - 1 - tail
        if d >= 1:
            w = _scalar_power(abs(c[i, tail]) / abs(c[i, lead]), 1.0 / d)
            scale[i] = w
            s0 = c[i, lead] * w ** float(d)
            for k in range(1, d + 1):
                comp[i, 0, k - 1] = -(c[i, lead + k] * w ** float(d - k)) / s0
            for k in range(1, d):
                comp[i, k, k - 1] = 1.0
    return deg, scale, zeros, comp


@nb.njit(**_OPT)
def polymul(a, b):
    """Batched polynomial product (rows broadcast), highest power first, in the order of
    :func:`suspbench.physics.netlist.polymul`."""
    bsz = max(a.shape[0], b.shape[0])
    pa, qb = a.shape[1], b.shape[1]
    out = np.zeros((bsz, pa + qb - 1))
    for i in range(bsz):
        ia = min(i, a.shape[0] - 1)
        ib = min(i, b.shape[0] - 1)
        for j in range(qb):
            bj = b[ib, j]
            for k in range(pa):
                out[i, j + k] += a[ia, k] * bj
    return out


@nb.njit(**_OPT)
def even_part(num, den):
    """E(x), x = w**2, of Y = num/den: the even part of num(s) den(-s) at s = jw (highest power first)."""
    wd = den.shape[1]
    refl = np.empty(den.shape)
    for i in range(den.shape[0]):
        for t in range(wd):
            refl[i, t] = den[i, t] * (-1.0 if (wd - 1 - t) % 2 == 1 else 1.0)
    p = polymul(num, refl)
    width = p.shape[1]
    deg = width - 1
    n_even = deg // 2 + 1
    out = np.empty((p.shape[0], n_even))
    for i in range(p.shape[0]):
        k = 0
        for t in range(width):
            power = deg - t
            if power % 2 == 0:
                out[i, k] = p[i, t] * (-1.0 if (power // 2) % 2 == 1 else 1.0)
                k += 1
    return out


@nb.njit(**_OPT)
def derivative(c):
    """c[:, :-1] times the powers (width - 1 ... 1): the derivative's coefficients."""
    bsz, width = c.shape
    out = np.empty((bsz, width - 1))
    for i in range(bsz):
        for t in range(width - 1):
            out[i, t] = c[i, t] * float(width - 1 - t)
    return out


@nb.njit(**_OPT)
def hurwitz_rest(p, r, absr):
    """:func:`suspbench.physics.positive_real.hurwitz_margin` from the roots ``r`` of ``p`` and their
    moduli ``absr``."""
    bsz, width = p.shape
    first, last = lead_trail(p)
    out = np.empty(bsz)
    for i in range(bsz):
        if first[i] >= width:
            out[i] = 1.0
            continue
        m = -np.inf
        started = False
        for k in range(r.shape[1]):
            z = r[i, k]
            if z.real != z.real or z.imag != z.imag:
                v = -1.0
            else:
                v = z.real / _maximum(absr[i, k], 1e-300)
            if not started:
                m = v
                started = True
            elif v != v or m != m:
                m = np.nan
            elif v > m:
                m = v
        if last[i] < width - 1:
            m = _maximum(m, 0.0)
        lead_sign = _sign(p[i, first[i]])
        mixed = False
        for j in range(first[i], last[i] + 1):
            if _sign(p[i, j]) * lead_sign <= 0.0:
                mixed = True
                break
        if mixed:
            m = _maximum(m, 0.0)
        out[i] = m
    return out


@nb.njit(**_OPT)
def real_candidates(r, absr):
    """The real positive roots of each row (others 0), with a leading 0: the candidate points x >= 0."""
    bsz, m = r.shape
    x = np.zeros((bsz, m + 1))
    for i in range(bsz):
        for k in range(m):
            z = r[i, k]
            if abs(z.imag) <= 1e-6 * _maximum(absr[i, k], 1e-300) and z.real > 0.0:
                x[i, k + 1] = z.real
    return x


@nb.njit(**_INNER)
def _polyval(c, i, xv):
    v = c[i, 0]
    for j in range(1, c.shape[1]):
        v = v * xv + c[i, j]
    return v


@nb.njit(**_OPT)
def halfline_rest(e, x, nn, dd, scaled, rtol):
    """:func:`suspbench.physics.positive_real.halfline_margin` at the candidate points ``x``; the scale
    is ``sqrt(max(nn(x), 0) max(dd(x), 0))`` when ``scaled``, else the sum of absolute terms."""
    bsz, width = e.shape
    first, _ = lead_trail(e)
    absn = np.abs(e)
    out = np.empty(bsz)
    for i in range(bsz):
        if first[i] >= width:
            out[i] = 0.0
            continue
        lead = e[i, first[i]]
        low = np.inf
        started = False
        for k in range(x.shape[1]):
            xv = x[i, k]
            val = _polyval(e, i, xv)
            nor = _polyval(absn, i, xv)
            if abs(val) <= rtol * nor:
                val = 0.0
            if scaled:
                sc = np.sqrt(_maximum(_polyval(nn, i, xv), 0.0) * _maximum(_polyval(dd, i, xv), 0.0))
            else:
                sc = nor
            if sc > 0.0:
                ratio = val / sc
            else:
                ratio = _sign(val)
            if not np.isfinite(ratio):
                ratio = _sign(val)
            if ratio != ratio:
                clipped = ratio
            else:
                clipped = _minimum(_maximum(ratio, -1.0), 1.0)
            if not started:
                low = clipped
                started = True
            elif clipped != clipped or low != low:
                low = np.nan
            elif clipped < low:
                low = clipped
        out[i] = _minimum(-1.0 if lead < 0.0 else 1.0, low)
    return out


@nb.njit(**_OPT)
def pad_sum(num, den, lam):
    """num + lam den, both right-aligned at the width of the wider (rows broadcast)."""
    bsz = lam.shape[0]
    width = max(num.shape[1], den.shape[1])
    out = np.zeros((bsz, width))
    on, od = width - num.shape[1], width - den.shape[1]
    for i in range(bsz):
        a = np.zeros(width)
        b = np.zeros(width)
        for t in range(num.shape[1]):
            a[on + t] = num[min(i, num.shape[0] - 1), t]
        for t in range(den.shape[1]):
            b[od + t] = den[min(i, den.shape[0] - 1), t]
        for t in range(width):
            out[i, t] = a[t] + lam[i] * b[t]
    return out


@nb.njit(**_OPT)
def shift_parts(e, dd):
    """E and D right-aligned at a common width and the numerator of (E/D)': E' D - E D'."""
    width = max(e.shape[1], dd.shape[1])
    bsz = max(e.shape[0], dd.shape[0])
    ep = np.zeros((bsz, width))
    dp = np.zeros((bsz, width))
    for i in range(bsz):
        for t in range(e.shape[1]):
            ep[i, width - e.shape[1] + t] = e[min(i, e.shape[0] - 1), t]
        for t in range(dd.shape[1]):
            dp[i, width - dd.shape[1] + t] = dd[min(i, dd.shape[0] - 1), t]
    if width <= 1:
        return ep, dp, np.zeros((bsz, 0))
    de = derivative(ep)
    dD = derivative(dp)
    a = polymul(de, dp)
    b = polymul(ep, dD)
    return ep, dp, a - b


@nb.njit(**_OPT)
def shift_rest(e, dd, x, strict):
    """:func:`suspbench.physics.positive_real.constant_shift` from the candidate points ``x``."""
    bsz, width = e.shape
    fe, _ = lead_trail(e)
    fd, _ = lead_trail(dd)
    out = np.empty(bsz)
    for i in range(bsz):
        m = np.inf
        for k in range(x.shape[1]):
            ratio = _polyval(e, i, x[i, k]) / _polyval(dd, i, x[i, k])
            if not np.isfinite(ratio):
                ratio = np.inf
            if ratio < m:
                m = ratio
        le = e[i, min(fe[i], width - 1)] if fe[i] < width else 0.0
        ld = dd[i, min(fd[i], width - 1)] if fd[i] < width else 1.0
        if fe[i] < fd[i]:
            inf_ratio = -np.inf * (1.0 if le < 0.0 else 0.0) + 0.0
            if le > 0.0:
                inf_ratio = np.inf
        elif fe[i] == fd[i]:
            inf_ratio = le / ld
        else:
            inf_ratio = 0.0
        m = _minimum(m, inf_ratio)
        out[i] = _maximum(0.0, -m) if (strict[i] and np.isfinite(m)) else 0.0
    return out


@nb.njit(**_OPT)
def deficit_rest(hur, ev, nn, nd, tol):
    """:func:`suspbench.physics.positive_real.pr_deficit` from its two margins and the norms."""
    bsz = hur.shape[0]
    out = np.empty(bsz)
    for i in range(bsz):
        open_, short = nn[i] == 0.0, nd[i] == 0.0
        d = _maximum(0.0, hur[i] + tol) + _maximum(0.0, -ev[i] - tol)
        if open_ and short:
            d = 2.0
        elif open_ or short:
            d = 0.0
        out[i] = d
    return out

"""The compiled core of the exact evaluator: strut realisation, assembly and modal variance per set.

One call of :func:`car_variances` solves a batch of parameter sets, each set on its own, at its own
state dimension: no padding, no shared work, so a set's numbers do not depend on the rest of its batch
(the batch loop is a plain loop over independent sets).

Per parameter set and track part (the symmetric and antisymmetric halves of a left/right-symmetric
car, or the whole car):

1. each strut's admittance Y = num/den becomes k(s) = s Y(s) = a2 s^2 + a1 s + a0 + R(s)/D(s)
   (common powers of s cancelled exactly, D monic, a controllable-form filter scaled by
   omega = |D(0)|^(1/n)), and the division is checked against s num/den in the band;
2. the part's state matrix A, inputs B_F, B_R and outputs C, D_F, D_R are assembled;
3. A is balanced and reduced to Hessenberg form (B and C carried along), its eigenvalues found by the
   Francis double-shift QR iteration, and each mode's right and left eigenvectors by one inverse
   iteration with the exact shift on the Hessenberg form (O(n^2) per mode). An own solver: for these
   11 x 11 matrices LAPACK's ``dgeev`` (eigenvalues only, called from compiled code) measured 27-32 us
   against 15-18 us for this one, both compiled, on the same matrices;
4. the variance is the modal double sum with the Cauchy matrix P_kl = -1 / (mu_k + mu_l) and the rear
   delay as e^{mu tau} (see :mod:`suspbench.physics.exact`).

Each set also gets a rank (:data:`RANK`): the modal sum vouches for it, or the caller re-solves it (a
Lyapunov solve that must pass an a-posteriori check, else the dense frequency grid; or the grid at once),
or it is infinite or NaN. The functions are compiled by numba with ``cache=True``: the
first call in a fresh environment compiles them (about 20 s of one core on the reference machine, most
of it numba's typing and lowering and LLVM building each function's machine code, once for itself and
again inside every caller; the 7-DOF model's part tuples are a second signature of
:func:`car_variances`, about 5 s more) and stores the machine code next to this file (or in
``NUMBA_CACHE_DIR``), where every later process, the worker processes of a run included, loads it in
about half a second.
"""

from __future__ import annotations

import numba as nb
import numpy as np

#: Status codes of a parameter set (the kernel's second output).
OK, UNREALISABLE, UNSTABLE, ILL_CONDITIONED, FAST_MODE, NEGATIVE = 0, 1, 2, 3, 4, 5

#: Compile options of the two entry points (:func:`car_variances`, :func:`strut_polys`): cached on disk,
#: numpy's floating-point semantics (a division by zero gives inf or NaN, never an exception), and no C
#: callback wrapper (only Python calls them).
_ENTRY = {"cache": True, "error_model": "numpy", "no_cfunc_wrapper": True}
#: The same for the functions only compiled code calls: no Python wrapper either. Each compiled
#: function's machine code is built once for itself and again inside every caller's; a wrapper that is
#: never called would only add to that. Helpers take no constant arguments (a literal int argument would
#: type, and compile, a helper once per value).
_HELPER = {"cache": True, "error_model": "numpy", "no_cpython_wrapper": True, "no_cfunc_wrapper": True}


# ------------------------------------------------------------------------- eigenvalues (own)
@nb.njit(**_HELPER)
def balance(a):
    """Diagonal similarity scaling (powers of 2) of ``a`` in place (Parlett-Reinsch, as EISPACK's
    ``balanc``); returns the scale d with a_new = D^-1 a D."""
    n = a.shape[0]
    d = np.zeros(n)
    for i in range(n):
        d[i] = 1.0
    radix = 2.0
    sqrdx = radix * radix
    done = False
    sweeps = 0
    while not done and sweeps < 100:
        done = True
        sweeps += 1
        for i in range(n):
            r = 0.0
            c = 0.0
            for j in range(n):
                if j != i:
                    c += abs(a[j, i])
                    r += abs(a[i, j])
            if c != 0.0 and r != 0.0:
                g = r / radix
                f = 1.0
                tot = c + r
                while c < g:
                    f *= radix
                    c *= sqrdx
                g = r * radix
                while c > g:
                    f /= radix
                    c /= sqrdx
                if (c + r) / f < 0.95 * tot:
                    done = False
                    g = 1.0 / f
                    d[i] *= f
                    for j in range(n):
                        a[i, j] *= g
                    for j in range(n):
                        a[j, i] *= f
    return d


@nb.njit(**_HELPER)
def hessenberg(a0, B, C):
    """Upper Hessenberg form H = Q^T a0 Q by Householder reflections (EISPACK's ``orthes``; an orthogonal
    similarity, so no eigenvector loses digits to it), 1-based in an (n + 1, n + 1) array with zeros below
    the subdiagonal; ``B`` (n, k) becomes Q^T B and ``C`` (p, n) becomes C Q, in place (a similarity
    leaves every transfer function as it is)."""
    n = a0.shape[0]
    a = a0.copy()
    v = np.zeros(n)
    fr = np.zeros(n)
    for m in range(1, n - 1):
        scale = 0.0
        for i in range(m, n):
            scale += abs(a[i, m - 1])
        if scale == 0.0:
            continue
        h = 0.0
        for i in range(m, n):
            v[i] = a[i, m - 1] / scale
            h += v[i] * v[i]
        g = np.sqrt(h)
        if v[m] > 0.0:
            g = -g
        h -= v[m] * g
        v[m] -= g  # P = I - v v^T / h
        for j in range(m - 1, n):  # rows: P a, fr = v^T a / h (accumulated in the order of i)
            fr[j] = 0.0
        for i in range(m, n):
            for j in range(m - 1, n):
                fr[j] += v[i] * a[i, j]
        for j in range(m - 1, n):
            fr[j] /= h
        for i in range(m, n):
            for j in range(m - 1, n):
                a[i, j] -= fr[j] * v[i]
        for j in range(B.shape[1]):  # P B
            f = 0.0
            for i in range(m, n):
                f += v[i] * B[i, j]
            f /= h
            for i in range(m, n):
                B[i, j] -= f * v[i]
        for i in range(n):  # columns: a P
            f = 0.0
            for j in range(m, n):
                f += a[i, j] * v[j]
            f /= h
            for j in range(m, n):
                a[i, j] -= f * v[j]
        for i in range(C.shape[0]):  # C P
            f = 0.0
            for j in range(m, n):
                f += C[i, j] * v[j]
            f /= h
            for j in range(m, n):
                C[i, j] -= f * v[j]
        a[m, m - 1] = scale * g
        for i in range(m + 1, n):
            a[i, m - 1] = 0.0
    out = np.zeros((n + 1, n + 1))  # 1-based, as the classical formulation of the QR iteration
    for i in range(n):
        for j in range(max(i - 1, 0), n):
            out[i + 1, j + 1] = a[i, j]
    return out


@nb.njit(**_ENTRY)
def hessenberg_eigenvalues(a0, wr, wi):
    """Eigenvalues of the real matrix ``a0`` (not modified) into ``wr``, ``wi``: :func:`hessenberg`, then
    the Francis double-shift QR iteration (:func:`hqr`). Complex pairs come in adjacent positions.
    Returns 0, or 1 if an eigenvalue did not converge in 60 iterations."""
    n = a0.shape[0]
    return hqr(hessenberg(a0, np.zeros((n, 0)), np.zeros((0, n))), n, wr, wi)


@nb.njit(**_HELPER)
def hqr(a, n, wr, wi):
    """The Francis double-shift QR iteration (EISPACK's ``hqr``) on the 1-based upper Hessenberg ``a``
    (destroyed): eigenvalues into ``wr``, ``wi``; 0, or 1 if one did not converge in 60 iterations."""
    anorm = 0.0
    for i in range(1, n + 1):
        for j in range(max(i - 1, 1), n + 1):
            anorm += abs(a[i, j])
    nn = n
    t = 0.0
    x = y = z = w = p = q = r = 0.0
    while nn >= 1:
        its = 0
        while True:
            l = 1
            for ll in range(nn, 1, -1):
                s = abs(a[ll - 1, ll - 1]) + abs(a[ll, ll])
                if s == 0.0:
                    s = anorm
                if abs(a[ll, ll - 1]) + s == s:
                    a[ll, ll - 1] = 0.0
                    l = ll
                    break
            x = a[nn, nn]
            if l == nn:
                wr[nn - 1] = x + t
                wi[nn - 1] = 0.0
                nn -= 1
            else:
                y = a[nn - 1, nn - 1]
                w = a[nn, nn - 1] * a[nn - 1, nn]
                if l == nn - 1:
                    p = 0.5 * (y - x)
                    q = p * p + w
                    z = np.sqrt(abs(q))
                    x += t
                    if q >= 0.0:
                        z = p + (z if p >= 0.0 else -z)
                        wr[nn - 2] = wr[nn - 1] = x + z
                        if z != 0.0:
                            wr[nn - 1] = x - w / z
                        wi[nn - 2] = wi[nn - 1] = 0.0
                    else:
                        wr[nn - 2] = wr[nn - 1] = x + p
                        wi[nn - 2] = -z
                        wi[nn - 1] = z
                    nn -= 2
                else:
                    if its == 60:
                        return 1
                    if its == 10 or its == 20 or its == 40:
                        t += x
                        for i in range(1, nn + 1):
                            a[i, i] -= x
                        s = abs(a[nn, nn - 1]) + abs(a[nn - 1, nn - 2])
                        y = x = 0.75 * s
                        w = -0.4375 * s * s
                    its += 1
                    m = nn - 2
                    while m >= l:
                        z = a[m, m]
                        r = x - z
                        s = y - z
                        p = (r * s - w) / a[m + 1, m] + a[m, m + 1]
                        q = a[m + 1, m + 1] - z - r - s
                        r = a[m + 2, m + 1]
                        s = abs(p) + abs(q) + abs(r)
                        p /= s
                        q /= s
                        r /= s
                        if m == l:
                            break
                        u = abs(a[m, m - 1]) * (abs(q) + abs(r))
                        v = abs(p) * (abs(a[m - 1, m - 1]) + abs(z) + abs(a[m + 1, m + 1]))
                        if u + v == v:
                            break
                        m -= 1
                    for i in range(m + 2, nn + 1):
                        a[i, i - 2] = 0.0
                        if i != m + 2:
                            a[i, i - 3] = 0.0
                    for k in range(m, nn):
                        if k != m:
                            p = a[k, k - 1]
                            q = a[k + 1, k - 1]
                            r = 0.0
                            if k != nn - 1:
                                r = a[k + 2, k - 1]
                            x = abs(p) + abs(q) + abs(r)
                            if x != 0.0:
                                p /= x
                                q /= x
                                r /= x
                        s = np.sqrt(p * p + q * q + r * r)
                        if p < 0.0:
                            s = -s
                        if s != 0.0:
                            if k == m:
                                if l != m:
                                    a[k, k - 1] = -a[k, k - 1]
                            else:
                                a[k, k - 1] = -s * x
                            p += s
                            x = p / s
                            y = q / s
                            z = r / s
                            q /= p
                            r /= p
                            for j in range(k, nn + 1):
                                p = a[k, j] + q * a[k + 1, j]
                                if k != nn - 1:
                                    p += r * a[k + 2, j]
                                    a[k + 2, j] -= p * z
                                a[k + 1, j] -= p * y
                                a[k, j] -= p * x
                            mmin = nn if nn < k + 3 else k + 3
                            for i in range(l, mmin + 1):
                                p = x * a[i, k] + y * a[i, k + 1]
                                if k != nn - 1:
                                    p += z * a[i, k + 2]
                                    a[i, k + 2] -= p * r
                                a[i, k + 1] -= p * q
                                a[i, k] -= p
            if not (l < nn - 1):
                break
    return 0


# ---------------------------------------------------------------------------------- realisation
@nb.njit(**_HELPER)
def _low_zeros(p, tol):
    big = 0.0
    for x in p:
        big = max(big, abs(x))
    for i in range(p.size):
        if abs(p[i]) > tol * big:
            return i
    return p.size


@nb.njit(**_HELPER)
def _degree(p):
    for i in range(p.size - 1, -1, -1):
        if p[i] != 0.0:
            return i
    return -1


@nb.njit(**_HELPER)
def realise(num, den, zero_tol, check_hz):
    """k(s) = s num/den (coefficients highest power first) as (ok, a2, a1, a0, A, b, c, err).

    ``ok`` False: not realisable (non-finite coefficients, an identically zero denominator, a pole of
    k at s = 0, or Y growing faster than s). ``err``: the largest relative error at ``check_hz`` of
    a2 s^2 + a1 s + a0 + R(s)/D(s) against s num(s)/den(s) (the division's loss of digits)."""
    width = max(num.size, den.size) + 1
    kn = np.zeros(width + 3)  # ascending coefficients of s * num, with room for the quotient
    kd = np.zeros(width + 3)
    for i in range(num.size):
        kn[1 + i] = num[num.size - 1 - i]
    for i in range(den.size):
        kd[i] = den[den.size - 1 - i]
    empty = np.zeros((0, 0))
    none = np.zeros(0)
    for i in range(width):
        if not (np.isfinite(kn[i]) and np.isfinite(kd[i])):
            return False, 0.0, 0.0, 0.0, empty, none, none, 0.0
    zn = _low_zeros(kn[:width], zero_tol)
    zd = _low_zeros(kd[:width], zero_tol)
    if zd >= width or zd > zn:  # a rigid strut, or k(s) with a pole at s = 0
        return False, 0.0, 0.0, 0.0, empty, none, none, 0.0
    t = min(zn, zd)
    if t:
        for i in range(width):
            kn[i] = kn[i + t] if i + t < width else 0.0
            kd[i] = kd[i + t] if i + t < width else 0.0
    dd = _degree(kd[:width])
    dn = _degree(kn[:width])
    if dn > dd + 2:
        return False, 0.0, 0.0, 0.0, empty, none, none, 0.0
    n = dd
    lead = kd[n]
    for i in range(width + 3):
        kn[i] /= lead
        kd[i] /= lead
    quo = np.zeros(3)
    for j in (2, 1, 0):
        q = kn[n + j]
        quo[j] = q
        for i in range(n + 1):
            kn[j + i] -= q * kd[i]
    err = _division_error(num, den, quo, kn, kd, n, check_hz)
    A = np.zeros((n, n))
    b = np.zeros(n)
    c = np.zeros(n)
    if n:
        omega = abs(kd[0]) ** (1.0 / n)
        if not (np.isfinite(omega) and omega > 0.0):
            omega = 1.0
        for i in range(n - 1):
            A[i, i + 1] = omega
        for i in range(n):
            pw = omega ** (i - n)
            A[n - 1, i] = -kd[i] * pw * omega
            c[i] = kn[i] * pw
        b[n - 1] = omega
    return True, quo[2], quo[1], quo[0], A, b, c, err


@nb.njit(**_HELPER)
def _division_error(num, den, quo, rem, monic, n, check_hz):
    err = 0.0
    for f in check_hz:
        s = 2j * np.pi * f
        pn = 0j
        for x in num:
            pn = pn * s + x
        pd = 0j
        for x in den:
            pd = pd * s + x
        if pd == 0:
            continue
        direct = s * pn / pd
        if not (np.isfinite(direct.real) and np.isfinite(direct.imag)) or direct == 0:
            continue
        r = 0j
        for i in range(n - 1, -1, -1):
            r = r * s + rem[i]
        d = 0j
        for i in range(n, -1, -1):
            d = d * s + monic[i]
        k = quo[2] * s * s + quo[1] * s + quo[0]
        if n:
            if d == 0:
                return np.inf
            k += r / d
        e = abs(k / direct - 1.0)
        if not np.isfinite(e):
            return np.inf
        err = max(err, e)
    return err


# -------------------------------------------------------------------------------- small algebra
@nb.njit(**_HELPER)
def _inverse(m):
    """Inverse of a small real matrix by Gauss-Jordan with partial pivoting."""
    n = m.shape[0]
    a = m.copy()
    inv = np.zeros((n, n))
    for i in range(n):
        inv[i, i] = 1.0
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[p, k]):
                p = i
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
                inv[k, j], inv[p, j] = inv[p, j], inv[k, j]
        d = a[k, k]
        for j in range(n):
            a[k, j] /= d
            inv[k, j] /= d
        for i in range(n):
            if i != k and a[i, k] != 0.0:
                f = a[i, k]
                for j in range(n):
                    a[i, j] -= f * a[k, j]
                    inv[i, j] -= f * inv[k, j]
    return inv


# ---------------------------------------------------------------------------------- the part
@nb.njit(**_HELPER)
def assemble(
    masses, levers, corners, kt, channel, rear, acc, mix, a2, a1, a0, fA, fb, fc, strut_of, member, order
):
    """A, BF, BR, C, DF, DR of one part for parameter set ``member``.

    ``masses`` (nq,), ``levers`` (nc, nq), ``corners`` (nc,) wheel coordinate of each corner,
    ``channel`` (nc,) road channel, ``rear`` (nc,) bool, ``acc`` (na,) coordinates whose acceleration is
    an output, ``mix`` (nch, nind) the channels in terms of independent tracks (the inputs' columns);
    per corner the strut terms ``a2, a1, a0`` (nc,) and its filter of ``order`` (nc,): strut
    ``s = strut_of[j]``'s ``fA[s, member]``, ``fb[s, member]``, ``fc[s, member]``. Outputs: the
    accelerations, then per corner (sws, dtl)."""
    nq = masses.size
    nc = corners.size
    mass = np.zeros((nq, nq))
    damp = np.zeros((nq, nq))
    stiff = np.zeros((nq, nq))
    for i in range(nq):
        mass[i, i] = masses[i]
    for j in range(nc):
        for u in range(nq):
            for v in range(nq):
                e = levers[j, u] * levers[j, v]
                mass[u, v] += a2[j] * e
                damp[u, v] += a1[j] * e
                stiff[u, v] += a0[j] * e
        stiff[corners[j], corners[j]] += kt
    minv = _inverse(mass)
    n = 2 * nq
    for j in range(nc):
        n += order[j]
    A = np.zeros((n, n))
    for i in range(nq):
        A[i, nq + i] = 1.0
    for u in range(nq):
        for v in range(nq):
            sk = 0.0
            sc = 0.0
            for w in range(nq):
                sk += minv[u, w] * stiff[w, v]
                sc += minv[u, w] * damp[w, v]
            A[nq + u, v] = -sk
            A[nq + u, nq + v] = -sc
    ml = np.zeros((nq, nc))
    for u in range(nq):
        for j in range(nc):
            for w in range(nq):
                ml[u, j] += minv[u, w] * levers[j, w]
    k = 2 * nq
    for j in range(nc):
        o = order[j]
        st = strut_of[j]
        for r in range(o):
            for v in range(nq):
                A[k + r, v] = fb[st, member, r] * levers[j, v]
            for s in range(o):
                A[k + r, k + s] = fA[st, member, r, s]
        for u in range(nq):
            for s in range(o):
                A[nq + u, k + s] = -ml[u, j] * fc[st, member, s]
        k += o
    nind = mix.shape[1]
    BF = np.zeros((n, nind))
    BR = np.zeros((n, nind))
    for j in range(nc):
        for u in range(nq):
            g = kt * minv[u, corners[j]]
            for w in range(nind):
                if rear[j]:
                    BR[nq + u, w] += g * mix[channel[j], w]
                else:
                    BF[nq + u, w] += g * mix[channel[j], w]
    na = acc.size
    p = na + 2 * nc
    C = np.zeros((p, n))
    DF = np.zeros((p, nind))
    DR = np.zeros((p, nind))
    for q in range(na):
        row = nq + acc[q]
        for i in range(n):
            C[q, i] = A[row, i]
        for w in range(nind):
            DF[q, w] = BF[row, w]
            DR[q, w] = BR[row, w]
    for j in range(nc):
        for u in range(nq):
            C[na + 2 * j, u] = levers[j, u]
        C[na + 2 * j + 1, corners[j]] = -kt
        for w in range(nind):
            if rear[j]:
                DR[na + 2 * j + 1, w] = kt * mix[channel[j], w]
            else:
                DF[na + 2 * j + 1, w] = kt * mix[channel[j], w]
    return A, BF, BR, C, DF, DR


@nb.njit(cache=True, error_model="numpy", inline="always")
def _l1(z):
    """|Re z| + |Im z|: within a factor sqrt(2) of |z|, without the square root."""
    return abs(z.real) + abs(z.imag)


@nb.njit(**_HELPER)
def _hess_lu(h, lam, tiny, m, swap, mult, dinv):
    """LU of the upper Hessenberg (h - lam I) (h 1-based real, m 0-based complex) with partial pivoting
    between adjacent rows: G (h - lam I) = U with G = L_{n-2} P_{n-2} ... L_0 P_0, and ``dinv`` the
    reciprocals of U's diagonal (one complex division per row for the factorisation and every solve).
    Only the Hessenberg band of ``m`` is written (zero below it, as the elimination keeps it); a pivot
    below ``tiny`` is raised to it (an exact shift makes U singular: the solves then return the
    eigenvector)."""
    n = m.shape[0]
    for i in range(n):
        for j in range(max(i - 1, 0), n):
            m[i, j] = h[i + 1, j + 1]
        m[i, i] -= lam
    for k in range(n - 1):
        swap[k] = _l1(m[k + 1, k]) > _l1(m[k, k])
        if swap[k]:
            for j in range(k, n):
                m[k, j], m[k + 1, j] = m[k + 1, j], m[k, j]
        if _l1(m[k, k]) < tiny:
            m[k, k] = tiny
        piv = 1.0 / m[k, k]
        dinv[k] = piv
        f = m[k + 1, k] * piv
        mult[k] = f
        if f != 0:
            for j in range(k + 1, n):
                m[k + 1, j] -= f * m[k, j]
    if _l1(m[n - 1, n - 1]) < tiny:
        m[n - 1, n - 1] = tiny
    dinv[n - 1] = 1.0 / m[n - 1, n - 1]


@nb.njit(**_HELPER)
def _hess_right(m, swap, mult, dinv, x):
    """x <- (h - lam I)^-1 x from :func:`_hess_lu`."""
    n = m.shape[0]
    for k in range(n - 1):
        if swap[k]:
            x[k], x[k + 1] = x[k + 1], x[k]
        x[k + 1] -= mult[k] * x[k]
    for i in range(n - 1, -1, -1):
        t = x[i]
        for j in range(i + 1, n):
            t -= m[i, j] * x[j]
        x[i] = t * dinv[i]


@nb.njit(**_HELPER)
def _hess_left(m, swap, mult, dinv, w):
    """w <- w (h - lam I)^-1 for a row vector w (w^T M^-1 = w^T U^-1 G) from :func:`_hess_lu`."""
    n = m.shape[0]
    for j in range(n):  # z U = w: forward over the columns of U
        t = w[j]
        for i in range(j):
            t -= w[i] * m[i, j]
        w[j] = t * dinv[j]
    for k in range(n - 2, -1, -1):  # then times G = L_{n-2} P_{n-2} ... L_0 P_0, from the left factor on
        w[k] -= w[k + 1] * mult[k]
        if swap[k]:
            w[k], w[k + 1] = w[k + 1], w[k]


#: A marginal mode whose residues are below this fraction of the largest residue of every output is
#: hidden (uncontrollable from the road or unobservable in the outputs): it is left out of the sum.
HIDDEN = 1e-11


@nb.njit(**_HELPER)
def modal_variance(A, BF, BR, C, DF, DR, alpha, beta, tau, amp_limit, fast_limit, stiff_limit, marginal):
    """Output variances (p,) and a status for one part: the modal double sum. A mode faster than
    ``fast_limit`` is FAST_MODE (the dense grid), one faster than ``stiff_limit`` ILL_CONDITIONED (the
    caller's checked Lyapunov route)."""
    n = A.shape[0]
    m = BF.shape[1]
    p = C.shape[0]
    var = np.zeros(p)
    # a diagonal similarity first (stiff strut poles make the raw system badly scaled): D^-1 A D, D^-1 B, C D
    A = A.copy()
    d = balance(A)
    BF = BF.copy()
    BR = BR.copy()
    C = C.copy()
    for i in range(n):
        for c in range(m):
            BF[i, c] /= d[i]
            BR[i, c] /= d[i]
        for q in range(p):
            C[q, i] *= d[i]
    # Hessenberg form (B and C carried along), eigenvalues by the QR iteration on a copy
    Bc = np.zeros((n, 2 * m))
    for i in range(n):
        for c in range(m):
            Bc[i, c] = BF[i, c]
            Bc[i, m + c] = BR[i, c]
    H = hessenberg(A, Bc, C)
    wr = np.zeros(n)
    wi = np.zeros(n)
    if n and hqr(H.copy(), n, wr, wi) != 0:  # no convergence: the Lyapunov route
        return var, ILL_CONDITIONED
    lam = np.zeros(n, np.complex128)
    big = 0.0
    for k in range(n):
        lam[k] = complex(wr[k], wi[k])
        big = max(big, abs(lam[k]))
    if big > fast_limit:  # checked first: next to such a mode no slow mode's damping is resolved
        return var, FAST_MODE
    for k in range(n):
        if wr[k] > marginal * big:  # growing
            return var, UNSTABLE
    # residues: r[p, c, k] = (C v_k)(w_k B_c) / (lambda_k + alpha); c < m front, c >= m rear; the
    # eigenvectors by one inverse iteration on the Hessenberg form (an exact shift: O(n^2) per mode)
    r = np.zeros((p, 2 * m, n + 1), np.complex128)
    scale = 0.0
    for i in range(1, n + 1):
        for j in range(max(i - 1, 1), n + 1):
            scale = max(scale, abs(H[i, j]))
    tiny = 1e-300 if scale == 0.0 else scale * 1e-17  # the pivot floor of the shifted LU
    mm = np.zeros((n, n), np.complex128)
    swap = np.zeros(max(n - 1, 1), np.bool_)
    mult = np.zeros(max(n - 1, 1), np.complex128)
    dinv = np.zeros(max(n, 1), np.complex128)
    x = np.zeros(n, np.complex128)
    y = np.zeros(n, np.complex128)
    cv = np.zeros(p, np.complex128)
    k = 0
    while k < n:
        _hess_lu(H, lam[k], tiny, mm, swap, mult, dinv)
        for i in range(n):
            x[i] = 1.0
            y[i] = 1.0
        for _ in range(2):  # two steps of inverse iteration (the second settles near-repeated modes)
            _hess_right(mm, swap, mult, dinv, x)  # right eigenvector (unnormalised)
            _hess_left(mm, swap, mult, dinv, y)  # left eigenvector as a row: y (H - lambda) = 0
            nx = 0.0
            ny = 0.0
            for i in range(n):
                nx = max(nx, _l1(x[i]))
                ny = max(ny, _l1(y[i]))
            if nx > 0.0 and ny > 0.0 and np.isfinite(nx) and np.isfinite(ny):
                for i in range(n):
                    x[i] = complex(x[i].real / nx, x[i].imag / nx)
                    y[i] = complex(y[i].real / ny, y[i].imag / ny)
        yx = 0j
        for i in range(n):
            yx += y[i] * x[i]
        for q in range(p):
            acc = 0j
            for i in range(n):
                acc += C[q, i] * x[i]
            cv[q] = acc
        den = yx * (lam[k] + alpha)
        if den == 0:  # a defective mode, or a mode on the road pole: the modal sum does not exist
            return var, ILL_CONDITIONED
        for c in range(2 * m):
            wb = 0j
            for i in range(n):
                wb += y[i] * Bc[i, c]
            wb /= den
            for q in range(p):
                r[q, c, k] = cv[q] * wb
        pair = wi[k] != 0.0 and k + 1 < n and wi[k + 1] == -wi[k] and wr[k + 1] == wr[k]
        if pair:  # the conjugate mode: conjugate residues
            for q in range(p):
                for c in range(2 * m):
                    r[q, c, k + 1] = np.conj(r[q, c, k])
            k += 2
        else:
            k += 1
    # modes whose damping the eigenvalues do not resolve (below the rounding of the fastest mode): left
    # out if hidden; a visible one is undamped at double precision, its variance infinite
    use = np.zeros(n + 1, np.bool_)
    for kk in range(n + 1):
        use[kk] = True
    top = np.zeros(p)
    for q in range(p):
        for c in range(2 * m):
            for kk in range(n):
                top[q] = max(top[q], _l1(r[q, c, kk]))
    status = OK
    for kk in range(n):
        if wr[kk] < -marginal * big:
            continue
        hidden = True
        for q in range(p):
            for c in range(2 * m):
                if _l1(r[q, c, kk]) > HIDDEN * top[q]:
                    hidden = False
        if not hidden:
            return var, UNSTABLE
        use[kk] = False
        for q in range(p):
            for c in range(2 * m):
                r[q, c, kk] = 0.0
    mu = np.zeros(n + 1, np.complex128)
    for kk in range(n):
        mu[kk] = lam[kk]
    mu[n] = -alpha
    for q in range(p):
        for c in range(2 * m):
            sr = 0j
            for kk in range(n):
                sr += r[q, c, kk]
            dq = DF[q, c] if c < m else DR[q, c - m]
            r[q, c, n] = dq - sr
    for q in range(p):
        for c in range(2 * m):
            for kk in range(n + 1):
                r[q, c, kk] *= beta
    P = np.zeros((n + 1, n + 1), np.complex128)
    for a in range(n + 1):
        if not use[a]:
            continue
        for b in range(a, n + 1):
            if not use[b]:
                continue
            dm = mu[a] + mu[b]
            if dm == 0:
                return var, ILL_CONDITIONED
            P[a, b] = -1.0 / dm
            P[b, a] = P[a, b]
    E = np.zeros(n + 1, np.complex128)
    half = np.zeros(n + 1)
    for a in range(n + 1):
        E[a] = np.exp(mu[a] * tau)
        if use[a]:
            half[a] = (0.5 / abs(mu[a].real)) ** 0.5
    pf = np.zeros(n + 1, np.complex128)
    pr = np.zeros(n + 1, np.complex128)
    for q in range(p):
        total = 0.0
        bound = 0.0
        for c in range(m):
            for a in range(n + 1):
                sf = 0j
                sr = 0j
                for b in range(n + 1):
                    sf += r[q, c, b] * P[b, a]
                    sr += r[q, m + c, b] * P[b, a]
                pf[a] = sf
                pr[a] = sr
            t = 0j
            for a in range(n + 1):
                rf = r[q, c, a]
                rr = r[q, m + c, a]
                t += rf * pf[a] + rr * pr[a] + 2.0 * (E[a] * rf) * pr[a]
            total += t.real
            w = 0.0
            for a in range(n + 1):
                w += (_l1(r[q, c, a]) + _l1(r[q, m + c, a])) * half[a]
            bound += w * w
        var[q] = total
        if not np.isfinite(total) or not (bound <= amp_limit * abs(total)):
            if total != 0.0 or bound != 0.0:
                status = ILL_CONDITIONED
    if status == OK and big > stiff_limit:  # stable and visible, but beyond the modal sum's accuracy
        status = ILL_CONDITIONED
    return var, status


@nb.njit(**_HELPER)
def realise_batch(nums, dens, zero_tol, check_hz):
    """Realisations of S distinct struts over a batch: ``nums``, ``dens`` (S, B, L) admittance
    coefficients (highest power first, zero-padded on the left). Returns ok (S, B), err (S, B),
    quo (S, B, 3) = (a0, a1, a2), order (S, B), fA (S, B, N, N), fb and fc (S, B, N)."""
    ns, bsz = nums.shape[0], nums.shape[1]
    ok = np.zeros((ns, bsz), np.bool_)
    err = np.zeros((ns, bsz))
    quo = np.zeros((ns, bsz, 3))
    order = np.zeros((ns, bsz), np.int64)
    nmax = nums.shape[2] + 1
    fA = np.zeros((ns, bsz, nmax, nmax))
    fb = np.zeros((ns, bsz, nmax))
    fc = np.zeros((ns, bsz, nmax))
    for j in range(ns):
        for i in range(bsz):
            good, q2, q1, q0, A, b, c, e = realise(nums[j, i], dens[j, i], zero_tol, check_hz)
            ok[j, i] = good
            err[j, i] = e
            quo[j, i, 0], quo[j, i, 1], quo[j, i, 2] = q0, q1, q2
            o = A.shape[0]
            order[j, i] = o
            for r in range(o):
                fb[j, i, r] = b[r]
                fc[j, i, r] = c[r]
                for s in range(o):
                    fA[j, i, r, s] = A[r, s]
    return ok, err, quo, order, fA, fb, fc


#: Precedence of the parts' statuses for a set (the higher wins): the modal sum, the Lyapunov route,
#: the dense grid, infinite (a growing or marginal mode), NaN (an unrealisable strut). Indexed by status.
RANK_MODAL, RANK_LYAPUNOV, RANK_GRID, RANK_INFINITE, RANK_NAN = 0, 1, 2, 3, 4
RANK = np.array([RANK_MODAL, RANK_NAN, RANK_INFINITE, RANK_LYAPUNOV, RANK_GRID, RANK_LYAPUNOV])  # by status


@nb.njit(**_ENTRY)
def car_variances(
    nums, dens, strut_of, masses, levers, corners, channel, rear, acc, cols, mix, nmetrics, mirror_to,
    mirror_from, kt, alpha, beta, tau, zero_tol, amp_limit, fast_limit, stiff_limit, marginal, real_tol,
    check_hz,
):  # fmt: skip
    """Variances (B, nmetrics) and the rank (B,) (:data:`RANK`) of a batch of parameter sets.

    ``nums``, ``dens`` (S, B, L): the admittance coefficients of the S distinct struts (highest power
    first, zero-padded on the left); ``strut_of`` (nc,) the strut of each corner. Each part (the
    symmetric and antisymmetric halves of a left/right-symmetric car, or the whole car) is one entry of
    the tuples ``masses`` (nq,), ``levers`` (nc, nq), ``corners``, ``channel``, ``rear`` (nc,), ``acc``
    (na,) (as :func:`assemble`), ``cols`` (p,) the metric column of each of its outputs and ``mix``
    (nch, nind) its road channels in terms of independent unit tracks (a part with mix 0 has no input).
    Columns ``mirror_to`` then take the values of ``mirror_from`` (the right side of a symmetric car)."""
    ok, err, quo, order, fA, fb, fc = realise_batch(nums, dens, zero_tol, check_hz)
    bsz = nums.shape[1]
    nc = strut_of.size
    total = np.zeros((bsz, nmetrics))
    rank = np.zeros(bsz, np.int64)
    a2 = np.zeros(nc)
    a1 = np.zeros(nc)
    a0 = np.zeros(nc)
    orders = np.zeros(nc, np.int64)
    for i in range(bsz):
        good = True
        worst = 0.0
        for j in range(nc):
            st = strut_of[j]
            good = good and ok[st, i]
            worst = max(worst, err[st, i])
            a0[j], a1[j], a2[j] = quo[st, i, 0], quo[st, i, 1], quo[st, i, 2]
            orders[j] = order[st, i]
        if not good:
            rank[i] = RANK[UNREALISABLE]
            continue
        for k in range(len(masses)):
            mx = mix[k]
            silent = True
            for u in range(mx.shape[0]):
                for w in range(mx.shape[1]):
                    if mx[u, w] != 0.0:
                        silent = False
            if silent:
                continue
            A, BF, BR, C, DF, DR = assemble(
                masses[k], levers[k], corners[k], kt, channel[k], rear[k], acc[k], mx, a2, a1, a0, fA, fb, fc,
                strut_of, i, orders,
            )  # fmt: skip
            v, st = modal_variance(
                A, BF, BR, C, DF, DR, alpha, beta, tau, amp_limit, fast_limit, stiff_limit, marginal
            )
            if st == OK:
                for q in range(v.size):
                    if v[q] < 0.0:
                        st = NEGATIVE
            # a realisation off its admittance: no solve of that realisation can vouch for the set
            if worst > real_tol and (st == OK or st == ILL_CONDITIONED or st == NEGATIVE):
                st = FAST_MODE
            rank[i] = max(rank[i], RANK[st])
            cc = cols[k]
            for q in range(v.size):
                total[i, cc[q]] += v[q]
        for j in range(mirror_to.size):
            total[i, mirror_to[j]] = total[i, mirror_from[j]]
    return total, rank


# ------------------------------------------------------------------------ strut polynomials


@nb.njit(**_HELPER)
def _all_zero(p, n):
    """Whether the first ``n`` coefficients of ``p`` are all zero."""
    for i in range(n):
        if p[i] != 0.0:
            return False
    return True


@nb.njit(**_HELPER)
def _monomial_sum(v, lo, uses, power, width, out):
    """out (width,) += sum over terms t of prod_{e: uses[t, e]} v[lo + e] at coefficient index
    power[t] (highest power first)."""
    for t in range(uses.shape[0]):
        x = 1.0
        for e in range(uses.shape[1]):
            if uses[t, e]:
                x *= v[lo + e]
        out[width - 1 - power[t]] += x


@nb.njit(**_HELPER)
def _polymul_add(a, na, b, nb_, out):
    """out += a[:na] * b[:nb_] (polynomials, highest power first; ``out`` of length na + nb_ - 1)."""
    for i in range(na):
        if a[i] != 0.0:
            for j in range(nb_):
                out[i + j] += a[i] * b[j]


@nb.njit(**_HELPER)
def _layout_sum(sums, w_in, w_out, k, yn, nyn, yd, nyd, target, i):
    """target[i] += inside * yn + outside * yd, right-aligned (highest power first), with inside and
    outside the rows ``k`` and ``k + 1`` of ``sums`` (``w_in`` and ``w_out`` coefficients)."""
    w = target.shape[1]
    t1 = np.zeros(w_in + nyn - 1)
    _polymul_add(sums[k], w_in, yn, nyn, t1)
    t2 = np.zeros(w_out + nyd - 1)
    _polymul_add(sums[k + 1], w_out, yd, nyd, t2)
    for j in range(t1.size):
        target[i, w - t1.size + j] += t1[j]
    for j in range(t2.size):
        target[i, w - t2.size + j] += t2[j]


@nb.njit(**_ENTRY)
def strut_polys(vals, e1, prog_uses, prog_power, widths, gain, winding_l, winding_r, wn, wd):
    """Admittance (num, den) (B, wn) and (B, wd) of a strut whose layout holds one mechatronic element
    on a network of monomial elements, for the values ``vals`` (B, E): the layout's first (``e1`` of
    them), then the network's. Also returns ``valid`` (every value finite and >= 0; else nothing is
    computed) and ``degenerate`` (B,): the members whose sums both vanish (a loop of shorts, a port cut
    off by opens), left all zero for the caller's general route.
    ``prog_*``: the six monomial sums (network trees, network forests; layout trees with the
    element inside and outside, layout forests inside and outside), each as ``uses`` (T, E) and
    ``power`` (T,) in one padded array, ``widths`` (6,) their coefficient counts. A member whose
    network port is exactly shorted or open gets the element as a rigid link or an open
    (:func:`suspbench.physics.vehicle._exact_limits`)."""
    bsz = vals.shape[0]
    num = np.zeros((bsz, wn))
    den = np.zeros((bsz, wd))
    degenerate = np.zeros(bsz, np.bool_)
    for i in range(bsz):
        for j in range(vals.shape[1]):
            if not (np.isfinite(vals[i, j]) and vals[i, j] >= 0.0):
                return num, den, False, degenerate
    nw = 1
    for k in range(6):
        nw = max(nw, widths[k])
    sums = np.zeros((6, nw))
    wpn = widths[0]
    wpd = max(widths[1], wpn + 1)
    pn = np.zeros(wpn)
    pd = np.zeros(wpd)
    one = np.zeros(1)
    one[0] = 1.0
    zero = np.zeros(1)
    zw = np.zeros(2)
    zw[0] = winding_l
    zw[1] = winding_r
    tmp = np.zeros(wpn + 1)
    first = np.zeros(6, np.int64)  # the first value of each sum's elements: the network's, the layout's
    first[0] = first[1] = e1
    for i in range(bsz):
        for k in range(6):
            for t in range(widths[k]):
                sums[k, t] = 0.0
            _monomial_sum(vals[i], first[k], prog_uses[k], prog_power[k], widths[k], sums[k])
        if _all_zero(sums[0], widths[0]) and _all_zero(sums[1], widths[1]):
            degenerate[i] = True  # a degenerate network: left all zero
            continue
        # Y_m = K ny / (dy + (R_w + s L_w) ny) with ny, dy = sums[0], sums[1]
        for t in range(wpn):
            pn[t] = gain * sums[0, t]
        for t in range(wpd):
            pd[t] = 0.0
        off = wpd - widths[1]
        for t in range(widths[1]):
            pd[off + t] += sums[1, t]
        for t in range(wpn + 1):
            tmp[t] = 0.0
        _polymul_add(zw, zw.size, sums[0], wpn, tmp)
        off = wpd - (wpn + 1)
        for t in range(wpn + 1):
            pd[off + t] += tmp[t]
        if _all_zero(pd, wpd):  # Y_m = 1 / 0: the element is a rigid link
            yn, nyn, yd, nyd = one, 1, zero, 1
        elif _all_zero(pn, wpn):  # Y_m = 0: the element is an open
            yn, nyn, yd, nyd = zero, 1, one, 1
        else:
            yn, nyn, yd, nyd = pn, wpn, pd, wpd
        for k in range(2, 6, 2):  # the numerator (trees), then the denominator (forests)
            _layout_sum(sums, widths[k], widths[k + 1], k, yn, nyn, yd, nyd, num if k == 2 else den, i)
    for i in range(bsz):
        if _all_zero(num[i], wn) and _all_zero(den[i], wd):
            degenerate[i] = True
    return num, den, True, degenerate

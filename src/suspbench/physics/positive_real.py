"""Positive-real (PR) admittances: an exact test, and a searchable family of McMillan degree <= n.

Every passive network of resistors, inductors and capacitors (springs, dampers, inerters) has a
positive-real driving-point admittance, and every PR function is realisable by one (Bott-Duffin). So
the best objective over *all* PR admittances of degree <= n bounds every passive network whose
admittance has degree <= n, whatever its topology or number of resistors.

Conventions: ``Y(s) = num(s) / den(s)``, batched coefficient arrays ``(B, p)``, highest power first
(:mod:`suspbench.physics.netlist`). All functions are pure and vectorised over the batch.

The exact test
--------------
:func:`is_positive_real` uses the classical characterisation (e.g. Baher, *Synthesis of Electrical
Networks*; Anderson & Vongpanitlerd, Sec. 5.1): for ``num``, ``den`` without a common root in the
closed right half-plane,

    Y PR  <=>  (i) num + lam*den is strictly Hurwitz (any lam > 0), and
               (ii) E(x) = Re[num(jw) den(-jw)] >= 0 for every x = w**2 >= 0.

(i) is the Hurwitz condition on numerator and denominator *with* the imaginary-axis rule built in:
``(Y - lam)/(Y + lam)`` is then analytic in the closed right half-plane, so poles and zeros of Y on the
jw axis (including s = 0 and s = infinity: a spring k/s, an inerter b s) are allowed exactly when they are
simple with positive residues, and forbidden otherwise (1/s**2, 1/(s**2 + 1) fail). (ii) is a polynomial
in x, and ``E >= 0`` on ``[0, inf)`` is decided exactly by its values at x = 0, at its real critical
points (the real positive roots of E') and by its leading sign: no frequency grid. The tolerance is
on ``Re Y / |Y|`` (default 1e-9), and a value of E below its own round-off (64 eps relative to its terms)
counts as zero: exact up to double precision (a pole/zero pair so close that E's sign is lost in the
round-off of its coefficients, ~1e-8 relative in frequency, is accepted).

A common factor on the closed right half-plane (e.g. ``s/s``, a cancelled unstable mode) is *rejected*:
the car would carry that hidden mode. The reduced function is always reachable with other coefficients.
Degenerate limits are PR: ``num == 0`` (open, Y = 0) and ``den == 0`` (short, Y = infinity).

For degree <= 2 :func:`pr_biquadratic` gives the closed form: non-negative coefficients and
``a1 d1 >= (sqrt(a0 d2) - sqrt(a2 d0))**2`` (tested against the general test).

The searchable family (:class:`PositiveRealFamily`)
----------------------------------------------------
Coordinates: the coefficients themselves,

    Y(s) = (a_n s^n + ... + a_1 s + a_0) / (d_n s^n + ... + d_1 s + d_0),   2n + 2 parameters,

each searched on a logarithmic scale with an exact-zero floor (:mod:`suspbench.optimise.space`):
``a_k`` in ``{0} U [A w0^-k 10^-Da, A w0^-k]`` and ``d_k`` in ``{0} U [w0^-k 10^-Dd, w0^-k]`` with a
frequency scale ``w0`` (default 2 pi rad/s) and an admittance scale ``A``. Every coefficient can be
exactly 0, so the degenerate limits are reachable: ``d == 0`` a short, ``a == 0`` an open, only
``a_0, d_0`` a pure resistor (degree 0), ``a_1, d_0`` a capacitor / inerter-like branch (a pole at
infinity), ``a_0, d_1`` an inductor / spring (a pole at s = 0). The overall scale of num and den is
redundant (one flat direction; harmless for the optimisers). Every candidate is tested exactly
(:func:`pr_deficit`); a non-PR candidate is infeasible, with a graded violation
``PR_VIOLATION + deficit`` that leads the swarm back to the PR set (see
:mod:`suspbench.optimise.objective`). Non-negative coefficients are necessary for PR, so nothing is lost
by the positive coordinates.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

from suspbench.lazy import LazyModule
from suspbench.physics.netlist import polymul

#: The compiled loops (numba), imported on first use.
prk = LazyModule("suspbench.physics.pr_kernel", globals(), "prk")

__all__ = [
    "BOUNDS_NOTE",
    "FREE_STRUT_WARNING",
    "PR_VIOLATION",
    "PositiveRealFamily",
    "even_part",
    "format_rational",
    "constant_shift",
    "even_margin",
    "halfline_margin",
    "hurwitz_margin",
    "is_positive_real",
    "monic",
    "optimum_summary",
    "parameter_rows",
    "pr_biquadratic",
    "pr_deficit",
]

#: Relative tolerance of the exact test (round-off of coefficient products is ~1e-16 relative).
PR_TOL = 1e-9
#: Violation of a non-PR candidate is PR_VIOLATION + deficit: above any Eq. 15 violation of a PR one.
PR_VIOLATION = 10.0


# --------------------------------------------------------------------------- polynomial helpers


def _as2d(c) -> np.ndarray:
    return np.atleast_2d(np.asarray(c, dtype=float))


def _reflect(c: np.ndarray) -> np.ndarray:
    """Coefficients of p(-s) from those of p(s) (highest power first)."""
    deg = c.shape[1] - 1
    sign = (-1.0) ** np.arange(deg, -1, -1)
    return c * sign


def _lead_trail(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the first and last non-zero coefficient per row (-1 / width for all-zero rows)."""
    return prk.lead_trail(np.ascontiguousarray(c, dtype=float))


def _roots(c: np.ndarray) -> np.ndarray:
    """(B, m) roots per row, NaN-padded; rows trimmed of leading zeros, trailing zeros give roots 0.

    Each row is rescaled (s = w x with w from its outer coefficients) before the batched companion
    eigenvalue solve, so coefficients spanning many decades keep their accuracy.
    """
    c = np.ascontiguousarray(_as2d(c))
    deg, w, zeros, comp = prk.companions(c)
    out = np.full((c.shape[0], comp.shape[1]), np.nan, dtype=complex)
    if c.shape[0] == 1:
        d = int(deg[0])
        if d >= 1:
            out[0, :d] = np.linalg.eigvals(comp[:, :d, :d])[0] * w[0]
    else:
        for d in np.unique(deg[deg >= 1]):
            rows = np.flatnonzero(deg == d)
            out[rows, :d] = np.linalg.eigvals(comp[rows, :d, :d]) * w[rows, None]
    for i in np.flatnonzero(zeros):
        out[i, deg[i] : deg[i] + zeros[i]] = 0.0
    return out


def _polyval_real(c: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Row-wise Horner at real points x (B, k) -> (B, k)."""
    out = np.broadcast_to(c[:, :1], x.shape).astype(float)
    for j in range(1, c.shape[1]):
        out = out * x + c[:, j : j + 1]
    return out


def _rows(c) -> np.ndarray:
    return np.ascontiguousarray(_as2d(c))


def even_part(num, den) -> np.ndarray:
    """E(x), x = w**2: ``Re Y(jw) = E(w**2) / |den(jw)|**2``. Coefficients (B, m), highest power first."""
    return prk.even_part(_rows(num), _rows(den))


def _candidates(p: np.ndarray) -> np.ndarray:
    """x = 0 and the real positive roots of ``p`` (B, k): where a function of x >= 0 has its extrema."""
    if p.shape[1] < 2:
        return np.zeros((p.shape[0], 1))
    r = _roots(p)
    return prk.real_candidates(r, np.abs(r))


def _halfline(e, nn, dd, scaled: bool, rtol: float) -> np.ndarray:
    e = _rows(e)
    x = _candidates(prk.derivative(e)) if e.shape[1] > 2 else np.zeros((e.shape[0], 1))
    return prk.halfline_rest(e, x, nn, dd, scaled, float(rtol))


def halfline_margin(e, scale=None, rtol: float = 0.0) -> np.ndarray:
    """min over x >= 0 of E(x) / S(x) over the exact candidate set (B,), in [-1, 1] for S >= |E|.

    The minimum of a polynomial on [0, inf) is at x = 0, at a real critical point, or it is -inf when
    the leading coefficient is negative (margin -1). ``scale`` gives S(x) as a callable of x (B, k);
    default ``sum_k |e_k| x**k``. A value with ``|E| <= rtol * sum_k |e_k| x**k`` (below round-off) counts
    as 0. An identically zero E gives margin 0 (a lossless function).
    """
    if scale is None:
        empty = np.zeros((1, 1))
        return _halfline(e, empty, empty, False, rtol)
    e = _rows(e)
    bsz, width = e.shape
    first, _ = _lead_trail(e)
    zero = first >= width
    lead = np.where(zero, 0.0, e[np.arange(bsz), np.minimum(first, width - 1)])
    absn = np.abs(e)
    x = _candidates(prk.derivative(e)) if width > 2 else np.zeros((bsz, 1))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        val = _polyval_real(e, x)
        nor = _polyval_real(absn, x)
        val = np.where(np.abs(val) <= rtol * nor, 0.0, val)
        sc = scale(x)
        ratio = np.where(sc > 0, val / np.where(sc > 0, sc, 1.0), np.sign(val))
        ratio = np.where(np.isfinite(ratio), ratio, np.sign(val))
        margin = np.minimum(np.where(lead < 0, -1.0, 1.0), np.clip(ratio, -1.0, 1.0).min(axis=1))
    return np.where(zero, 0.0, margin)


def even_margin(num, den) -> np.ndarray:
    """min over w of Re Y(jw) / |Y(jw)| on E's exact candidate set (B,): >= 0 iff Re Y >= 0 for all w.

    Values of E below round-off (64 eps relative to its terms) count as 0.
    """
    num, den = _rows(num), _rows(den)
    nn, dd = prk.even_part(num, num), prk.even_part(den, den)
    return _halfline(prk.even_part(num, den), nn, dd, True, 64 * np.finfo(float).eps)


def hurwitz_margin(p) -> np.ndarray:
    """max_i Re(r_i)/|r_i| over the roots of each row (B,): < 0 iff strictly Hurwitz.

    Rows with a root at s = 0 (zero constant term) get 0; rows of degree 0 (a non-zero constant) are
    strictly Hurwitz (margin -1); an all-zero row gets +1. Mixed-sign coefficients are not Hurwitz:
    at least 0.
    """
    p = _rows(p)
    r = _roots(p)
    return prk.hurwitz_rest(p, r, np.abs(r))


def pr_deficit(num, den, tol: float = PR_TOL) -> np.ndarray:
    """How far Y = num/den is from positive-real: 0 iff PR (the exact test), else > 0.

    Parameters
    ----------
    num, den : array_like, shape (B, p) and (B, q) or 1-D
        Coefficients, highest power first.
    tol : float
        Relative tolerance (default :data:`PR_TOL`).

    Returns
    -------
    ndarray of shape (B,)
        ``max(0, hurwitz_margin(num + lam den) + tol)`` (graded by the worst root's angle) +
        ``max(0, -even_margin(num, den) - tol)``, with ``lam = |num| / |den|`` (any lam > 0 is exact;
        this one balances the two). The optimisers use it as a graded violation.

    Notes
    -----
    Open (num == 0) and short (den == 0) are PR; num == den == 0 has deficit 2.

    Examples
    --------
    (s + 1)/(s + 2) is PR, an open (Y = 0) too, and 0/0 is not a function:

    >>> pr_deficit([[1.0, 1.0], [0.0, 0.0], [0.0, 0.0]], [[1.0, 2.0], [0.0, 1.0], [0.0, 0.0]]).tolist()
    [0.0, 0.0, 2.0]
    >>> bool(pr_deficit([1.0, -1.0], [1.0, 2.0])[0] > 0)  # a right-half-plane zero
    True
    """
    num, den = _as2d(num), _as2d(den)
    bsz = max(num.shape[0], den.shape[0])
    num = np.ascontiguousarray(np.broadcast_to(num, (bsz, num.shape[1])))
    den = np.ascontiguousarray(np.broadcast_to(den, (bsz, den.shape[1])))
    nn = np.sqrt((num * num).sum(axis=1))
    nd = np.sqrt((den * den).sum(axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = np.where((nn == 0) | (nd == 0), 1.0, nn / np.where(nd > 0, nd, 1.0))
    hur = hurwitz_margin(prk.pad_sum(num, den, lam))  # strict: a root within tol of the axis fails
    return prk.deficit_rest(hur, even_margin(num, den), nn, nd, float(tol))


def is_positive_real(num, den, tol: float = PR_TOL) -> np.ndarray:
    """Whether Y = num/den is positive-real: the exact test of the module docstring.

    Parameters
    ----------
    num, den : array_like, shape (B, p) and (B, q) or 1-D
        Coefficients, highest power first.
    tol : float
        Relative tolerance on ``Re Y / |Y|`` (default :data:`PR_TOL`).

    Returns
    -------
    ndarray of bool, shape (B,)
        ``pr_deficit(num, den, tol) == 0``.

    Notes
    -----
    Y is PR iff num + lam den is strictly Hurwitz (lam > 0) and ``Re[num(jw) den(-jw)] >= 0`` for every
    w, decided exactly on the polynomial in w**2 (no frequency grid). Every passive R, L, C (spring,
    damper, inerter) network has a PR admittance; every PR function is realisable by one.

    Examples
    --------
    (s + 1)/(s + 2) is PR, (s - 1)/(s + 2) is not; a spring k/s and an inerter b s are, but a double
    pole 1/s**2 is not.

    >>> is_positive_real([[1.0, 1.0], [1.0, -1.0]], [[1.0, 2.0]]).tolist()
    [True, False]
    >>> num = [[0.0, 1.0], [1.0, 0.0], [0.0, 1.0]]  # 1, s, 1 (a batch: rows padded with leading zeros)
    >>> is_positive_real(num, [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]).tolist()  # s, 1, s**2
    [True, True, False]
    """
    return pr_deficit(num, den, tol) == 0.0


def pr_biquadratic(num, den, tol: float = PR_TOL) -> np.ndarray:
    """Closed form for degree <= 2: (a2 s^2 + a1 s + a0)/(d2 s^2 + d1 s + d0) is PR iff every coefficient
    is >= 0 and ``a1 d1 >= (sqrt(a0 d2) - sqrt(a2 d0))**2`` (and the num + den Hurwitz caveats:
    a1 = d1 = 0 with both quadratics present is lossless and PR only if the jw-axis roots interlace,
    i.e. the same; a common root at s = 0 (a0 = d0 = 0) or at infinity (a2 = d2 = 0) is not cancelled
    here, it simply reduces the degree)."""
    num, den = _as2d(num), _as2d(den)
    num = np.pad(num, ((0, 0), (3 - num.shape[1], 0)))
    den = np.pad(den, ((0, 0), (3 - den.shape[1], 0)))
    a2, a1, a0 = num.T
    d2, d1, d0 = den.T
    nonneg = (num >= 0).all(axis=1) & (den >= 0).all(axis=1)
    with np.errstate(invalid="ignore"):
        x, y = np.sqrt(np.maximum(a0 * d2, 0)), np.sqrt(np.maximum(a2 * d0, 0))
    rhs = (x - y) ** 2
    # relative to the compared terms, plus the round-off of the square-root difference
    eps = np.finfo(float).eps
    slack = tol * np.maximum(a1 * d1, rhs) + 8 * eps * ((x + y) * np.abs(x - y) + a1 * d1)
    return nonneg & (a1 * d1 - rhs >= -slack)


# --------------------------------------------------------------------------- the constant repair


def constant_shift(num, den) -> np.ndarray:
    """delta >= 0 (B,) such that Y + delta has Re >= 0 on the jw axis, when den is strictly Hurwitz.

    ``delta = max(0, -min_{x >= 0} E(x) / D(x))`` with ``D(x) = |den(jw)|**2``, taken exactly over
    x = 0, the real positive critical points of E/D (roots of E'D - ED') and x = infinity. Rows whose
    den is not strictly Hurwitz, or whose E/D is unbounded below (it is then not repairable by a
    constant), get 0. For a PR function delta = 0: the shift is the identity on the PR set.
    """
    num, den = _rows(num), _rows(den)
    e, dd, crit = prk.shift_parts(prk.even_part(num, den), prk.even_part(den, den))
    strict = hurwitz_margin(den) < -PR_TOL
    x = _candidates(crit) if e.shape[1] > 1 else np.zeros((e.shape[0], 1))
    return prk.shift_rest(e, dd, x, np.broadcast_to(strict, (e.shape[0],)).copy())


# --------------------------------------------------------------------------- the searchable family

#: The last :meth:`PositiveRealFamily.polys` call of this process: its key (the family and the bytes of
#: every coordinate), its result, and the family itself (so that its id cannot be reused while kept).
_LAST_POLYS: dict[str, object] = {}


def _polys_key(family, values) -> tuple | None:
    """The cache key of ``family.polys(values)``, or None when a value is not a plain float array."""
    if not values:
        return None
    parts = [id(family)]
    for n in family.names:
        v = values.get(n)
        if v is None:
            return None
        a = np.asarray(v)
        if a.dtype != np.float64:
            return None
        parts.append((n, a.shape, a.tobytes()))
    return tuple(parts)


Level = Literal["network", "strut"]
Parametrisation = Literal["factors", "coefficients"]


def _factor_shape(degree: int) -> list[int]:
    """Factor degrees of a degree-n polynomial: n // 2 quadratics, then a linear one if n is odd."""
    return [2] * (degree // 2) + [1] * (degree % 2)


#: The branches :meth:`PositiveRealFamily.raise_degree` can add to a lower-degree member.
RAISE_KINDS = ("pole_at_infinity", "pole_at_zero")
RaiseKind = Literal["pole_at_infinity", "pole_at_zero"]


def _factorise(p: np.ndarray, shapes: list[int], w0: float) -> tuple[list[np.ndarray], float]:
    """A Hurwitz polynomial p(s) (highest first, degree <= sum(shapes)) as factors in s' = s / w0 of
    the degrees ``shapes`` (a factor may have lower degree: leading zeros), each scaled to a largest
    |coefficient| of 1 and clipped at 0 (rounding of a Hurwitz factor), and the scale: p = scale * prod."""
    p = np.trim_zeros(np.asarray(p, dtype=float), "f")
    roots = np.roots(p) if p.size > 1 else np.array([])
    pairs = [np.real(np.poly([z, np.conj(z)])) for z in roots if z.imag > 1e-12 * max(1.0, abs(z))]
    real = sorted(float(z.real) for z in roots if abs(z.imag) <= 1e-12 * max(1.0, abs(z)))
    factors, scale = [], float(p[0])
    for fd in shapes:
        if fd == 2 and pairs:
            f = pairs.pop(0)
        elif fd == 2 and len(real) >= 2:
            f = np.poly([real.pop(0), real.pop(0)])
        elif real:
            f = np.poly([real.pop(0)])
        else:
            f = np.array([1.0])
        f = np.pad(np.asarray(f, dtype=float), (fd + 1 - len(f), 0))
        f = np.maximum(f * w0 ** np.arange(fd, -1, -1), 0.0)  # coefficient of s'^q is c_q w0^q
        top = float(np.max(np.abs(f)))
        factors.append(f / top)
        scale *= top
    if pairs or real:
        raise ValueError(f"a polynomial of degree {p.size - 1} does not fit factors of degrees {shapes}")
    return factors, scale


@dataclass(frozen=True)
class PositiveRealFamily:
    """All PR admittances of McMillan degree <= ``degree``, as a searchable family.

    ``level = "network"``: the electrical admittance Y_e(s) of the motor terminals [S] (the mechatronic
    element is K Y_e through the motor/winding path). ``level = "strut"``: the whole strut's mechanical
    admittance Y(s) [N s/m] (k, c, b and the network together; no ball screw).

    ``parametrisation = "factors"`` (default, degree >= 1): ``Y = g N(s)/D(s) + delta`` where N and D are
    products of n // 2 quadratic factors ``x2 (s/w0)^2 + x1 (s/w0) + x0`` and, for odd n, one linear
    factor ``x1 (s/w0) + x0``, every coefficient in ``{0} U [10^-factor_decades, 1]`` (log, exact zero
    floor), and the gain ``g in {0} U [A 10^-gain_decades, A]``. A product of such factors is
    Hurwitz (closed left half-plane) and every Hurwitz polynomial of degree <= n is one, so N and D
    range over all numerators and denominators of PR functions. ``delta = constant_shift(gN, D)`` is
    the smallest constant making Re Y(jw) >= 0 when D is strictly Hurwitz (0 for a PR candidate: the
    map is onto the PR set). Candidates still failing the exact test (jw-axis poles with a wrong
    residue) are infeasible. Names: ``g``, ``num1_s2, num1_s1, num1_s0, ...``, ``den1_s2, ...`` (factor j,
    coefficient of (s/w0)^p).

    ``parametrisation = "coefficients"``: ``Y = sum a_k s^k / sum d_k s^k`` searched directly,
    ``a_k in {0} U [A w0^-k 10^-num_decades, A w0^-k]``, ``d_k in {0} U [w0^-k 10^-den_decades, w0^-k]``,
    every candidate tested exactly and a non-PR one infeasible (the second route; simple, but for
    n >= 3 most of the box is not PR). Degree 0 always uses ``a0, d0``.

    These are search bounds, not element bounds: ``optimise.bounds`` does not apply.
    """

    degree: int
    level: Level = "network"
    parametrisation: Parametrisation = "factors"
    w0: float = 2.0 * math.pi  # rad/s: the frequency scale of the coordinates (1 Hz)
    scale: float | None = None  # A; default 10 S (network) or 1e7 N s/m (strut)
    num_decades: float = 10.0
    den_decades: float = 8.0
    factor_decades: float = 8.0
    #: strut level: a fixed static spring k [N/m] in parallel, Y = k/s + Y_pr(s) with Y_pr PR of degree
    #: <= degree - 1 (0: no static spring imposed)
    static_stiffness: float = 0.0

    def __post_init__(self) -> None:
        if not (isinstance(self.degree, int) and 0 <= self.degree <= 8):
            raise ValueError(f"degree: got {self.degree!r}, expected an integer 0..8")
        if self.static_stiffness:
            if not (self.static_stiffness > 0 and math.isfinite(self.static_stiffness)):
                raise ValueError(f"static_stiffness: got {self.static_stiffness!r}, expected > 0 N/m")
            if self.level != "strut" or self.degree < 1 or self.parametrisation != "factors":
                raise ValueError(
                    "static: spring needs the strut level, degree >= 1 and the 'factors' parametrisation"
                )

    @property
    def min_degree(self) -> int:
        """The lowest degree of this kind of family: 1 with a static spring (k/s), else 0."""
        return 1 if self.static_stiffness else 0

    @property
    def _pr(self) -> int:
        """Degree of the searched PR part (the whole Y, or Y - k/s with a static spring)."""
        return self.degree - self.min_degree

    @property
    def admittance_scale(self) -> float:
        if self.scale is not None:
            return float(self.scale)
        return 10.0 if self.level == "network" else 1e7

    @property
    def label(self) -> str:
        """``positive_real_deg2``: the network (or layout) name in the results tables."""
        return f"positive_real_deg{self.degree}" + ("_spring" if self.static_stiffness else "")

    @property
    def family(self) -> str:
        return "positive_real" if self.level == "network" else "positive_real_strut"

    @property
    def unit(self) -> str:
        """Unit of Y: S (network) or N*s/m (strut)."""
        return "S" if self.level == "network" else "N*s/m"

    @property
    def _factored(self) -> bool:
        return self.parametrisation == "factors" and (self._pr >= 1 or bool(self.static_stiffness))

    @property
    def names(self) -> tuple[str, ...]:
        """Search coordinates (the tuned parameter names)."""
        if not self._factored:
            return self.coefficient_names
        out = ["g"]
        for part in ("num", "den"):
            for j, fd in enumerate(_factor_shape(self._pr), start=1):
                out += [f"{part}{j}_s{p}" for p in range(fd, -1, -1)]
        return tuple(out)

    @property
    def coefficient_names(self) -> tuple[str, ...]:
        n = self.degree
        return tuple(f"a{k}" for k in range(n + 1)) + tuple(f"d{k}" for k in range(n + 1))

    @property
    def elements(self) -> tuple:
        """No circuit elements (the family is not a netlist)."""
        return ()

    def _coef_unit(self, part: str, k: int) -> str:
        if part == "d":
            return "1" if k == 0 else ("s" if k == 1 else f"s^{k}")
        if self.level == "network":
            return "S" if k == 0 else ("S*s" if k == 1 else f"S*s^{k}")
        return "N*s/m" if k == 0 else f"N*s^{k + 1}/m"

    def units(self) -> dict[str, str]:
        """SI unit of every search coordinate and coefficient (a_k in S*s^k or N*s^(k+1)/m, d_k in s^k;
        factor coefficients are dimensionless (they multiply (s/w0)^p); the gain g in S or N*s/m)."""
        out = {}
        for k in range(self.degree + 1):
            out[f"a{k}"] = self._coef_unit("a", k)
            out[f"d{k}"] = self._coef_unit("d", k)
        if self._factored:
            out["g"] = self.unit
            out.update({n: "1" for n in self.names if n != "g"})
        return out

    def bounds(self) -> dict[str, tuple[float, float, float]]:
        """name -> (lower, upper, decades) of the log search with an exact-zero floor."""
        a_scale = self.admittance_scale
        if self._factored:
            out = {"g": (0.0, a_scale, self.num_decades)}
            out.update({n: (0.0, 1.0, self.factor_decades) for n in self.names if n != "g"})
            return out
        out = {}
        for k in range(self.degree + 1):
            out[f"a{k}"] = (0.0, a_scale * self.w0**-k, self.num_decades)
        for k in range(self.degree + 1):
            out[f"d{k}"] = (0.0, self.w0**-k, self.den_decades)
        return out

    def _columns(self, values: Mapping[str, object] | None) -> tuple[dict[str, np.ndarray], int]:
        values = values or {}
        missing = [n for n in self.names if n not in values]
        if missing:
            from suspbench.physics.netlist import NetlistError

            raise NetlistError(missing[0], None, f"a value for coordinate {missing[0]} ({self.label})")
        cols = {n: np.asarray(values[n], dtype=float).reshape(-1) for n in self.names}
        bsz = max(v.shape[0] for v in cols.values())
        return {n: np.broadcast_to(v, (bsz,)) for n, v in cols.items()}, bsz

    def _pr_polys(self, values: Mapping[str, object] | None) -> tuple[np.ndarray, np.ndarray]:
        """(num, den) of the searched PR part: Y itself, or Y - k/s with a static spring."""
        cols, bsz = self._columns(values)
        n = self.degree
        if not self._factored:
            num = np.stack([cols[f"a{k}"] for k in range(n, -1, -1)], axis=1)
            den = np.stack([cols[f"d{k}"] for k in range(n, -1, -1)], axis=1)
            return num, den
        polys = {}
        for part in ("num", "den"):
            p = np.ones((bsz, 1))
            for j, fd in enumerate(_factor_shape(self._pr), start=1):
                f = np.stack([cols[f"{part}{j}_s{q}"] * self.w0**-q for q in range(fd, -1, -1)], axis=1)
                p = polymul(p, f)
            polys[part] = p
        num = polys["num"] * cols["g"][:, None]
        den = polys["den"]
        delta = constant_shift(num, den)
        num = num + delta[:, None] * den
        return num, den

    def polys(self, values: Mapping[str, object] | None) -> tuple[np.ndarray, np.ndarray]:
        """(num, den) of Y, batched (B, n + 1), highest power first, from the coordinates ``values``.

        The last call's result is kept (:data:`_LAST_POLYS`): an objective asks for the same member's
        polynomials twice, for the RMS and for the PR test, and the constant shift is the costly part.
        The same coordinates give the same arrays either way (copies of the kept ones)."""
        key = _polys_key(self, values)
        if key is not None and _LAST_POLYS.get("key") == key:
            num, den = _LAST_POLYS["value"]
            return num.copy(), den.copy()
        num, den = self._polys(values)
        if key is not None:
            _LAST_POLYS.update(key=key, value=(num.copy(), den.copy()), family=self)
        return num, den

    def _polys(self, values: Mapping[str, object] | None) -> tuple[np.ndarray, np.ndarray]:
        num, den = self._pr_polys(values)  # a static spring needs the factors (__post_init__)
        if self.static_stiffness:  # Y = k/s + num/den = (s num + k den) / (s den)
            sden = np.pad(den, ((0, 0), (0, 1)))
            num = np.pad(num, ((0, 0), (0, 1))) + self.static_stiffness * np.pad(den, ((0, 0), (1, 0)))
            den = sden
        return num, den

    def coefficients(self, values: Mapping[str, object]) -> dict[str, np.ndarray]:
        """The coefficients ``a_k``, ``d_k`` of Y (name -> (B,)) for the coordinates ``values``."""
        num, den = self.polys(values)
        n = self.degree
        out = {f"a{k}": num[:, n - k] for k in range(n + 1)}
        out.update({f"d{k}": den[:, n - k] for k in range(n + 1)})
        return out

    def deficit(self, values: Mapping[str, object]) -> np.ndarray:
        """:func:`pr_deficit` of the family member(s) ``values``: 0 iff PR."""
        return pr_deficit(*self.polys(values))

    def lower(self) -> PositiveRealFamily:
        """The same family one degree lower (degree >= 1)."""
        from dataclasses import replace

        if self._pr < 1:
            raise ValueError(f"the degree-{self.degree} family has no lower degree")
        return replace(self, degree=self.degree - 1)

    def embed(self, lower_values: Mapping[str, float]) -> dict[str, float]:
        """Coordinates of this family for the same admittance as ``lower_values`` of :meth:`lower`.

        The degree-(n-1) member Y is written with a cancelling left-half-plane factor ``(s/w0 + 1)``
        in numerator and denominator, which changes nothing in Y(s) (the factor's root s = -w0 is
        strictly stable, so no hidden unstable mode either) and lies inside this family's box:

        * n odd: the lower member's factors are kept and the linear factor ``s/w0 + 1`` is added to
          both N and D;
        * n even: the lower member's linear factors ``x1 s' + x0`` (num and den) become the quadratics
          ``(x1 s'^2 + (x1 + x0) s' + x0) / 2`` (coefficients stay <= 1; the common 1/2 cancels);
        * n = 1 from the degree-0 resistor ``a0 / d0``: ``g = a0`` and ``(s'+1) / (d0 (s'+1))`` (a short,
          ``d0 = 0``, keeps the denominator 0; an open, ``a0 = 0``, the gain 0).

        The nested search (``optimise.nested``) seeds the degree-n optimisation with this point, so
        the degree-n bound can never come out above the degree-(n-1) one. Only the ``factors``
        parametrisation nests (``coefficients`` would need a rescaled box).

        Examples
        --------
        >>> fam = PositiveRealFamily(2, level="strut")
        >>> low = {"g": 2.0e4, "num1_s1": 0.3, "num1_s0": 1.0, "den1_s1": 0.5, "den1_s0": 0.02}
        >>> up = fam.embed(low)
        >>> s = 1j * np.array([0.3, 3.0, 30.0])
        >>> yl = np.polyval(fam.lower().polys(low)[0][0], s) / np.polyval(fam.lower().polys(low)[1][0], s)
        >>> yu = np.polyval(fam.polys(up)[0][0], s) / np.polyval(fam.polys(up)[1][0], s)
        >>> bool(np.allclose(yl, yu, rtol=1e-12))
        True
        """
        if not self._factored:
            raise ValueError("nesting needs the 'factors' parametrisation")
        low = self.lower()
        vals = {n: float(lower_values[n]) for n in low.names}
        n = self._pr
        out: dict[str, float] = {}
        if n == 1 and self.static_stiffness:  # from Y_pr = g
            return {"g": vals["g"], "num1_s1": 1.0, "num1_s0": 1.0, "den1_s1": 1.0, "den1_s0": 1.0}
        if n == 1:
            a0, d0 = vals["a0"], vals["d0"]
            out.update({"g": a0, "num1_s1": 1.0, "num1_s0": 1.0, "den1_s1": d0, "den1_s0": d0})
            return out
        out["g"] = vals["g"]
        shapes = _factor_shape(n)
        last = len(shapes)
        for part in ("num", "den"):
            for j, fd in enumerate(_factor_shape(n - 1), start=1):
                if fd == 2 or n % 2 == 1:  # kept as it is
                    out.update({f"{part}{j}_s{p}": vals[f"{part}{j}_s{p}"] for p in range(fd + 1)})
                else:  # the linear factor times (s' + 1) / 2
                    x1, x0 = vals[f"{part}{j}_s1"], vals[f"{part}{j}_s0"]
                    out.update(
                        {f"{part}{j}_s2": x1 / 2, f"{part}{j}_s1": (x1 + x0) / 2, f"{part}{j}_s0": x0 / 2}
                    )
            if n % 2 == 1:
                out.update({f"{part}{last}_s1": 1.0, f"{part}{last}_s0": 1.0})
        return {name: out[name] for name in self.names}

    def raise_degree(
        self, lower_values: Mapping[str, float], kind: RaiseKind, fraction: float
    ) -> dict[str, float]:
        """Coordinates of this family for the :meth:`lower` member ``lower_values`` plus a small branch.

        ``kind``: ``"pole_at_infinity"`` adds ``eps s`` in parallel (an inerter-like branch; ``eps =
        fraction |Y_pr(j w0)| / w0``) to the searched PR part ``Y_pr`` (Y, or Y - k/s with a static
        spring); ``"pole_at_zero"`` adds ``eps / s`` (a spring-like branch, at the network level an
        inductor; ``eps = fraction |Y_pr(j w0)| w0``; not with a static spring, whose k/s is fixed). Either
        is PR (a sum of PR functions), of degree one higher, and tends to the lower member as
        ``fraction -> 0``: another way, besides :meth:`embed`'s cancelled factor, in which a degree-n
        admittance contains a degree-(n-1) one. The nested search (``optimise.nested_searches``) starts
        local searches from it: the degree-4 strut bound under Eq. 15 is the degree-3 optimum plus a
        small inerter branch, a basin the swarm seeded with :meth:`embed`'s point rarely finds (SEARCH.md);
        the degree-4 network bound without constraints in the parallel layout is reached from the
        degree-3 optimum plus a small inductor.

        The polynomials are factored by their roots (complex pairs and pairs of real roots into the
        quadratic factors, a real root into the linear one), each factor scaled to a largest coefficient
        of 1, the scales collected in ``g``. A lower member near the top of its gain range can give a
        ``g`` above the box; a search from it starts at the box's edge (a smaller admittance).

        Examples
        --------
        >>> fam = PositiveRealFamily(3, level="strut")
        >>> low = {"g": 2.0e4, "num1_s2": 0.1, "num1_s1": 0.3, "num1_s0": 1.0,
        ...        "den1_s2": 0.2, "den1_s1": 0.5, "den1_s0": 0.02}
        >>> up = fam.raise_degree(low, "pole_at_infinity", 1e-2)
        >>> s = 1j * np.array([0.3, 3.0, 30.0])
        >>> nl, dl = (p[0] for p in fam.lower().polys(low))
        >>> nu, du = (p[0] for p in fam.polys(up))
        >>> eps = 1e-2 * abs(np.polyval(nl, 1j * fam.w0) / np.polyval(dl, 1j * fam.w0)) / fam.w0
        >>> yl, yu = np.polyval(nl, s) / np.polyval(dl, s), np.polyval(nu, s) / np.polyval(du, s)
        >>> bool(np.allclose(yu, yl + eps * s))
        True
        """
        if not self._factored or self._pr < 1:
            raise ValueError("raising the degree needs the 'factors' parametrisation and degree >= 1")
        if kind not in RAISE_KINDS:
            raise ValueError(f"kind {kind!r}: expected one of {', '.join(RAISE_KINDS)}")
        low = self.lower()
        num, den = (np.trim_zeros(p[0], "f") for p in low._pr_polys({n: lower_values[n] for n in low.names}))
        if not num.size or not den.size:
            raise ValueError("the lower member is an open or a short: no branch to add")
        mag = abs(np.polyval(num, 1j * self.w0) / np.polyval(den, 1j * self.w0))
        if kind == "pole_at_infinity":
            eps = fraction * mag / self.w0  # Y + eps s = (num + eps s den) / den
            num = np.polyadd(num, eps * np.polymul([1.0, 0.0], den))
        else:
            if self.static_stiffness:
                raise ValueError("pole_at_zero: the static spring is fixed (its k/s is not searched)")
            if den[-1] == 0.0:
                raise ValueError("pole_at_zero: the lower member has a pole at s = 0 already")
            eps = fraction * mag * self.w0  # Y + eps / s = (s num + eps den) / (s den)
            num = np.polyadd(np.polymul([1.0, 0.0], num), eps * den)
            den = np.polymul([1.0, 0.0], den)
        return self._coordinates(num, den)

    def add_resonance(
        self, lower2_values: Mapping[str, float], w: float, zeta: float = 0.2, fraction: float = 0.1
    ) -> dict[str, float]:
        """Coordinates of this family for the member two degrees lower plus a small resonant branch.

        The branch ``eps s / (s^2 + 2 zeta w s + w^2)`` in parallel with the searched PR part (at the
        network level a series R-L-C across the motor terminals), ``eps = fraction |Y_pr(j w)| 2 zeta w``:
        at its resonance ``w`` (rad/s) the branch is ``fraction`` of the lower member's admittance. It is
        PR (a sum of PR functions), two degrees higher, and tends to the lower member as ``fraction ->
        0``. The nested search (``optimise.nested_searches: [resonance]``) tunes such branches to the
        lower optimum's modes: the degree-4 network bound without constraints in the series layout is
        the degree-2 optimum with a zero-pole pair near 121 rad/s, beside the strut's own 20.7 Hz mode.

        Examples
        --------
        >>> fam = PositiveRealFamily(4)
        >>> low2 = {"g": 0.3, "num1_s2": 0.01, "num1_s1": 0.2, "num1_s0": 1.0,
        ...         "den1_s2": 0.02, "den1_s1": 0.5, "den1_s0": 0.1}
        >>> up = fam.add_resonance(low2, w=2 * np.pi * 20.0, zeta=0.2, fraction=0.1)
        >>> s = 1j * np.array([3.0, 2 * np.pi * 20.0, 600.0])
        >>> nl, dl = (p[0] for p in PositiveRealFamily(2).polys(low2))
        >>> nu, du = (p[0] for p in fam.polys(up))
        >>> w, z = 2 * np.pi * 20.0, 0.2
        >>> eps = 0.1 * abs(np.polyval(nl, 1j * w) / np.polyval(dl, 1j * w)) * 2 * z * w
        >>> yl, yu = np.polyval(nl, s) / np.polyval(dl, s), np.polyval(nu, s) / np.polyval(du, s)
        >>> bool(np.allclose(yu, yl + eps * s / (s * s + 2 * z * w * s + w * w)))
        True
        """
        if not self._factored or self._pr < 2:
            raise ValueError(
                "a resonant branch needs the 'factors' parametrisation and a degree >= 2 above it"
            )
        if not (w > 0 and zeta > 0 and fraction > 0):
            raise ValueError(f"w, zeta and fraction must be > 0, got {w}, {zeta}, {fraction}")
        low2 = self.lower().lower()
        num, den = (
            np.trim_zeros(p[0], "f") for p in low2._pr_polys({n: lower2_values[n] for n in low2.names})
        )
        if not num.size or not den.size:
            raise ValueError("the lower member is an open or a short: no branch to add")
        q = np.array([1.0, 2.0 * zeta * w, w * w])
        eps = fraction * abs(np.polyval(num, 1j * w) / np.polyval(den, 1j * w)) * 2.0 * zeta * w
        num = np.polyadd(np.polymul(num, q), eps * np.polymul([1.0, 0.0], den))
        return self._coordinates(num, np.polymul(den, q))

    def _coordinates(self, num: np.ndarray, den: np.ndarray) -> dict[str, float]:
        """This family's coordinates of the searched PR part ``num / den`` (Hurwitz, degree <= ``_pr``):
        each polynomial factored by its roots (:func:`_factorise`), the scales collected in ``g``."""
        shapes = _factor_shape(self._pr)
        out: dict[str, float] = {}
        gain = 1.0
        for part, p in (("num", num), ("den", den)):
            factors, scale = _factorise(p, shapes, self.w0)
            gain = gain * scale if part == "num" else gain / scale
            for j, (fd, f) in enumerate(zip(shapes, factors, strict=True), start=1):
                out.update({f"{part}{j}_s{q}": float(f[fd - q]) for q in range(fd + 1)})
        out["g"] = float(gain)
        return {name: out[name] for name in self.names}

    def with_parametrisation(self, parametrisation: Parametrisation) -> PositiveRealFamily:
        from dataclasses import replace

        return replace(self, parametrisation=parametrisation)

    def values_from(self, num, den) -> dict[str, float]:
        """Coefficient values ``a_k, d_k`` (name -> float) of one Y = num/den (1-D, highest first);
        the coordinates of the ``coefficients`` parametrisation."""
        n = self.degree
        num = np.trim_zeros(np.asarray(num, dtype=float), "f")
        den = np.trim_zeros(np.asarray(den, dtype=float), "f")
        if len(num) > n + 1 or len(den) > n + 1:
            raise ValueError(f"degree above {n}")
        num = np.pad(num, (n + 1 - len(num), 0))
        den = np.pad(den, (n + 1 - len(den), 0))
        out = {f"a{k}": float(num[n - k]) for k in range(n + 1)}
        out.update({f"d{k}": float(den[n - k]) for k in range(n + 1)})
        return out


# --------------------------------------------------------------------------- results


def monic(num, den) -> tuple[np.ndarray, np.ndarray]:
    """One Y = num/den (1-D) with leading zeros trimmed and den's leading coefficient 1 (num's when
    den == 0, a short)."""
    num = np.trim_zeros(np.asarray(num, dtype=float), "f")
    den = np.trim_zeros(np.asarray(den, dtype=float), "f")
    num = num if num.size else np.array([0.0])
    den = den if den.size else np.array([0.0])
    lead = den[0] if den[0] != 0 else (num[0] if num[0] != 0 else 1.0)
    return num / lead, den / lead


def format_poly(c, var: str = "s") -> str:
    """``1.5 s^2 + 2 s + 3`` from coefficients, highest power first."""
    c = np.asarray(c, dtype=float)
    deg = len(c) - 1
    terms = []
    for i, x in enumerate(c):
        p = deg - i
        if x == 0 and len(c) > 1:
            continue
        pw = "" if p == 0 else (f" {var}" if p == 1 else f" {var}^{p}")
        terms.append(f"{x:.6g}{pw}")
    return " + ".join(terms).replace("+ -", "- ") if terms else "0"


def format_rational(num, den, var: str = "s") -> str:
    return f"({format_poly(num, var)}) / ({format_poly(den, var)})"


def parameter_rows(family: PositiveRealFamily, values: Mapping[str, float], flags=None) -> list[dict]:
    """``parameters.parquet`` rows of an optimum: the search coordinates (with their search bounds)
    and, for the factored parametrisation, the resulting coefficients ``a_k``, ``d_k`` of Y (no bounds)."""
    flags = flags or {}
    units = family.units()
    b = family.bounds()
    rows = [
        {
            "element": n,
            "value": float(values[n]),
            "unit": units[n],
            "lower": b[n][0],
            "upper": b[n][1],
            "at_bound": flags.get(n),
        }
        for n in family.names
    ]
    if family.names != family.coefficient_names:
        coefs = family.coefficients({k: np.array([v]) for k, v in values.items() if k in family.names})
        rows += [
            {
                "element": n,
                "value": float(coefs[n][0]),
                "unit": units[n],
                "lower": None,
                "upper": None,
                "at_bound": None,
            }
            for n in family.coefficient_names
        ]
    return rows


FREE_STRUT_WARNING = (
    "suspension.layout positive_real without 'static: spring' searches every PR strut, including struts "
    "with no static stiffness (they could not carry the car's weight) and body modes with none, which "
    "the stationary RMS cannot see: an optimistic, possibly meaningless bound; set static: spring"
)

BOUNDS_NOTE = (
    "element bounds (optimise.bounds) do not apply to the positive_real family: it searches every "
    "positive-real admittance of degree <= {n} ({parametrisation} coordinates)"
)


def optimum_summary(family: PositiveRealFamily, values: Mapping[str, float], motor_gain: float) -> dict:
    """What ``optimise --json`` reports for a PR optimum: Y (num/den, highest first, monic den), its
    mechanical equivalent K Y_e (network level), and the exact PR check with an independent one."""
    num, den = family.polys({k: np.array([v]) for k, v in values.items() if k in family.names})
    exact = float(pr_deficit(num, den)[0])
    n1, d1 = monic(num[0], den[0])
    out: dict = {
        "pr_degree": family.degree,
        "admittance": {"num": n1.tolist(), "den": d1.tolist(), "unit": family.unit},
        "pr_check": {"positive_real": exact == 0.0, "deficit": exact},
        "bounds_note": BOUNDS_NOTE.format(n=family.degree, parametrisation=family.parametrisation),
    }
    if family.level == "network":
        out["mechanical_admittance"] = {
            "num": (motor_gain * n1).tolist(),
            "den": d1.tolist(),
            "unit": "N*s/m",
            "motor_gain": motor_gain,
        }
    return out

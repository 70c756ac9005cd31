"""The exact evaluator: stationary RMS on a rational road spectrum, with no frequency grid.

For the ``filtered`` and ``eq17`` roads each track is an Ornstein-Uhlenbeck process
z' = -alpha z + beta w (unit-intensity white noise w, :meth:`RoadSpec.ou_parameters`). Appending it
as a state, every output is y(t) = g_F * w (t) + g_R * w (t - tau): the response through the front
wheels plus the undelayed response through the rear wheels, shifted by the rear delay tau. With
the car's modes lambda_k (eigenvalues of its state matrix A = V diag(lambda) V^-1) and the road pole
mu_0 = -alpha, each impulse response is a sum of exponentials,

    g(t) = sum_k r_k e^{mu_k t},   r_k = beta (C v_k)(w_k B) / (lambda_k + alpha),
                                   r_0 = beta (D - sum_k (C v_k)(w_k B) / (lambda_k + alpha)),

(v_k the eigenvectors, w_k the rows of V^-1; r_0 = beta H(-alpha)), so the variance is a finite
double sum with the Cauchy matrix P_kl = -1 / (mu_k + mu_l):

    Var y = r_F P r_F + r_R P r_R + 2 (e^{mu tau} r_F) P r_R.

This is the Lyapunov result Var y = C_F S C_F' + C_R S C_R' + 2 C_F e^{A tau} S C_R' written in the
modal basis: exact for any damping (a Q ~ 1800 resonance, a 0.07 s delay at 40 m/s).

A left/right-symmetric car splits into a symmetric part (heave, pitch, one front and one rear wheel,
their strut states) and an antisymmetric part (roll, two wheels, strut states); the coherence rho
weights them, Var = (1 + rho)/2 Var_s + (1 - rho)/2 Var_a. Any other car is solved as one 7-DOF
system with two road channels (left, right), decorrelated the same way.

The work per parameter set is compiled (:mod:`suspbench.physics.kernel`, numba): each set is realised,
assembled and solved on its own, at its own state dimension, so its numbers do not depend on its batch.
Each set's result is the modal sum where the modal sum can vouch for it, and otherwise a robust route:

* an ill-conditioned modal sum (repeated or defective modes, a mode on the road pole, large cancelling
  residues: :data:`AMPLIFICATION_LIMIT`; a mode faster than :data:`STIFF_POLE_LIMIT`) or a negative
  variance is solved again by a Schur / Bartels-Stewart Lyapunov solve of the augmented system
  (``scipy.linalg.solve_continuous_lyapunov`` and ``scipy.linalg.expm``), twice, in two coordinate
  systems; the answer stands only if the two agree (:data:`LYAPUNOV_SPREAD`), are not negative and do
  not cancel (:data:`LYAPUNOV_CANCELLATION`). Where the realisation's conditioning is what failed the
  modal sum, one Schur solve returns wrong variances without a warning (measured on optima of the bound
  study: 4.64 against 5.00 on the grid); the check catches it, and such a set goes to the dense grid;
* a strut realisation off its admittance (poles spanning many decades: :data:`REALISATION_TOL`), a
  mode faster than :data:`FAST_POLE_LIMIT` (a near short) or a Lyapunov solve that fails its check
  goes to the dense frequency grid (:data:`DENSE_GRID_HZ`), which solves each frequency directly and
  shares nothing with the realisation, the eigenvalues or the Lyapunov solve; nothing is clipped;
* a strut that cannot be realised (an identically zero denominator: a rigid strut; a pole of
  k(s) = s Y(s) at s = 0) is NaN; a growing mode, or a visible mode whose damping is below the
  eigenvalues' rounding (:data:`MARGINAL`), is infinite; such a mode that is hidden (a cancelled
  factor) is left out.

:func:`_variances_flagged` says which route each set took. Exact shorts and opens (an R or L at 0, a C at
0) are solved on the reduced network (:func:`suspbench.physics.netlist.admittance_polys`), so they give
their limit with no cancelled mode left over.

Strut realisation: each strut admittance Y = num/den (``StrutModel.polys``, any layout or network)
becomes its dynamic stiffness k(s) = s Y(s) = a2 s^2 + a1 s + a0 + R(s)/D(s) (inerter, damper,
spring, a filter of order N), common powers of s cancelled exactly.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from suspbench.physics.metrics import CORNERS, METRICS, WEIGHTED, extra_metrics

#: Road models with a rational spectrum, evaluated exactly.
RATIONAL_MODELS: tuple[str, ...] = ("filtered", "eq17")

#: A modal variance whose sum of absolute terms (bounded above: ``modal_variance``) exceeds this multiple
#: of the result is re-solved by the checked Schur / Bartels-Stewart route (rounding is amplified by about
#: this factor; on the paper's model it is below 25).
AMPLIFICATION_LIMIT = 1e6

#: The warning of the Lyapunov route when scipy's solver meets two modes with lambda_i + lambda_j ~ 0 (a
#: pole next to the origin, e.g. a positive-real strut admittance with a near-integrator) and solves a
#: perturbed equation; the route's check (:data:`LYAPUNOV_SPREAD`) then decides whether the value
#: stands. The warning says what it means here.
NEAR_SINGULAR = (
    "exact evaluator: a candidate's state matrix has two modes with lambda_i + lambda_j ~ 0 (a pole next "
    "to the origin); its Lyapunov solve solved a slightly perturbed equation, and the value stands only "
    "if the same solve in other coordinates agrees (else the dense grid decides; shown once per process)"
)
_NEAR_SINGULAR_SEEN: list[bool] = []

#: The Lyapunov route's a-posteriori check: the same solve in a second coordinate system (the augmented
#: state in reverse order, a non-power-of-two diagonal rescaling on top of the balancing) must give every
#: variance to this relative spread (an estimate of the forward error; the residual of a Schur solve is
#: small even where its answer is wrong).
LYAPUNOV_SPREAD = 1e-9
#: ... and no variance may be this many times smaller than the sum of its terms' magnitudes
#: (C_F S C_F' + C_R S C_R' + 2 |C_F e^{M tau} S C_R'|).
LYAPUNOV_CANCELLATION = 1e4
#: The second coordinate system's diagonal factors (cycled over the augmented state).
_SECOND_FACTORS = 1.3 ** (np.arange(5) - 2.0)

#: Relative size below which a trailing (low-order) coefficient of a strut polynomial is an exact zero.
ZERO_TOL = 1e-12

#: Dummy poles -gamma_j (rad/s) used to pad a lower-degree strut filter (exactly cancelled).
_GAMMA = 1.0e3 * 1.618 ** np.arange(12)


def supports(road) -> bool:
    """True if ``road`` has a rational spectrum (``filtered``, ``eq17``): the exact evaluator applies."""
    return getattr(road, "model", None) in RATIONAL_MODELS


# ------------------------------------------------------------------------------- strut realisation
@dataclass(frozen=True)
class StrutRealisation:
    """k(s) = a2 s^2 + a1 s + a0 + c (sI - A)^-1 b for a batch: force per relative displacement.

    ``a2, a1, a0`` (B,), ``A`` (B, N, N), ``b`` (B, N), ``c`` (B, N); ``bad`` (B,) marks parameter
    sets that cannot be realised (rigid strut, k with a pole at s = 0, Y growing faster than s,
    non-finite coefficients).
    """

    a2: np.ndarray
    a1: np.ndarray
    a0: np.ndarray
    A: np.ndarray
    b: np.ndarray
    c: np.ndarray
    bad: np.ndarray

    @property
    def order(self) -> int:
        return self.A.shape[-1]

    def __call__(self, s) -> np.ndarray:
        """k(s) at complex s (F,), shape (B, F) (a check of the realisation); NaN where s I - A is
        singular or not finite (a realised pole on a check frequency, an unrealisable member)."""
        s = np.asarray(s, dtype=complex)
        n = self.order
        out = self.a2[:, None] * s * s + self.a1[:, None] * s + self.a0[:, None]
        if n:
            eye = np.eye(n)
            m = s[None, :, None, None] * eye - self.A[:, None]
            rhs = np.broadcast_to(self.b[:, None, :, None], m.shape[:-1] + (1,))
            try:
                x = np.linalg.solve(m, rhs)[..., 0]
            except np.linalg.LinAlgError:  # one singular member fails the whole stack: solve one by one
                x = np.full(m.shape[:-1], np.nan, dtype=complex)
                for i, j in np.ndindex(*m.shape[:2]):
                    try:
                        x[i, j] = np.linalg.solve(m[i, j], rhs[i, j])[..., 0]
                    except np.linalg.LinAlgError:
                        pass
            out = out + np.einsum("bn,bfn->bf", self.c, x)
        return out


def _low_zeros(p: np.ndarray) -> np.ndarray:
    """Number of (numerically) zero low-order coefficients of each ascending row."""
    big = np.max(np.abs(p), axis=1, keepdims=True)
    nz = np.abs(p) > ZERO_TOL * big
    return np.where(nz.any(axis=1), nz.argmax(axis=1), p.shape[1])


def _degree(p: np.ndarray) -> np.ndarray:
    """Degree of each ascending row (-1 for a zero row)."""
    nz = p != 0
    return np.where(nz.any(axis=1), p.shape[1] - 1 - nz[:, ::-1].argmax(axis=1), -1)


def realise_strut(num, den) -> StrutRealisation:
    """Realise the batched admittances Y = num/den (coefficients highest power first, (B, L))."""
    num = np.atleast_2d(np.asarray(num, dtype=float))
    den = np.atleast_2d(np.asarray(den, dtype=float))
    bsz = max(num.shape[0], den.shape[0])
    width = max(num.shape[1], den.shape[1]) + 1
    kn = np.zeros((bsz, width))  # ascending coefficients of s * num
    kd = np.zeros((bsz, width))
    kn[:, 1 : num.shape[1] + 1] = num[:, ::-1]
    kd[:, : den.shape[1]] = den[:, ::-1]
    bad = ~(np.isfinite(kn).all(axis=1) & np.isfinite(kd).all(axis=1))
    kn[bad], kd[bad] = 0.0, 0.0
    kd[bad, 0] = 1.0
    # cancel common powers of s (exactly): shift both down by the smaller count of zero low coefficients
    zn, zd = _low_zeros(kn), _low_zeros(kd)
    bad |= zd >= width  # identically zero denominator: a rigid strut
    t = np.minimum(zn, zd)
    if np.any(t):
        idx = np.arange(width)[None, :] + t[:, None]
        ok = idx < width
        idx = np.minimum(idx, width - 1)
        kn = np.where(ok, np.take_along_axis(kn, idx, axis=1), 0.0)
        kd = np.where(ok, np.take_along_axis(kd, idx, axis=1), 0.0)
    bad |= zd > zn  # k(s) has a pole at s = 0 (Y ~ 1/s^2): not realisable
    kd[bad], kn[bad] = 0.0, 0.0
    kd[bad, 0] = 1.0
    dd, dn = _degree(kd), _degree(kn)
    bad |= dn > dd + 2  # Y grows faster than s
    kn[bad] = 0.0
    n = int(dd.max()) if bsz else 0
    # pad lower-degree filters with exactly cancelled stable factors (s + gamma_j)
    wide = max(width, n + 3)
    if wide > width:
        kn = np.pad(kn, ((0, 0), (0, wide - width)))
        kd = np.pad(kd, ((0, 0), (0, wide - width)))
    short = n - dd
    for j in range(int(short.max()) if bsz else 0):
        rows = short > j
        g = _GAMMA[j]
        for p in (kn, kd):
            q = p[rows]
            q[:, 1:] = q[:, 1:] + q[:, :-1] / g  # p (1 + s/gamma): keeps the scale of the coefficients
            p[rows] = q
    lead = kd[:, n : n + 1]
    kn, kd = kn / lead, kd / lead
    # k = a2 s^2 + a1 s + a0 + R / D with D monic of degree n
    quo = np.zeros((bsz, 3))
    for j in (2, 1, 0):
        if n + j < wide:
            q = kn[:, n + j].copy()
            quo[:, j] = q
            kn[:, j : j + n + 1] -= q[:, None] * kd[:, : n + 1]
    rem = kn[:, :n]
    a_f = np.zeros((bsz, n, n))
    b_f = np.zeros((bsz, n))
    c_f = np.zeros((bsz, n))
    if n:
        # states xi_i = w^(i) omega^(n - i) with D(d/dt) w = x: xi_i' = omega xi_{i+1},
        # xi_{n-1}' = omega x - sum_i d_i omega^(1 - n + i) xi_i, filter force = sum_i R_i omega^(i - n) xi_i
        d = kd[:, :n]
        with np.errstate(divide="ignore"):
            omega = np.abs(d[:, 0]) ** (1.0 / n)
        omega = np.where(np.isfinite(omega) & (omega > 0), omega, 1.0)
        powers = omega[:, None] ** (np.arange(n)[None, :] - n)
        i = np.arange(n - 1)
        a_f[:, i, i + 1] = omega[:, None]
        a_f[:, n - 1, :] = -d * powers * omega[:, None]
        b_f[:, n - 1] = omega
        c_f[:] = rem * powers
    return StrutRealisation(quo[:, 2], quo[:, 1], quo[:, 0], a_f, b_f, c_f, bad)


# ------------------------------------------------------------------------------------ assembly
@dataclass(frozen=True)
class PartModel:
    """One track part (or the whole car): x' = A x + B_F u_F + B_R u_R, y = C x + D_F u_F + D_R u_R.

    u_F, u_R: the road at the front and rear wheels per road channel (m); ``A`` (B, n, n),
    ``BF``/``BR`` (B, n, m), ``C`` (B, p, n), ``DF``/``DR`` (B, p, m); ``outputs`` names the p rows;
    ``bad`` (B,) marks unrealisable parameter sets.
    """

    A: np.ndarray
    BF: np.ndarray
    BR: np.ndarray
    C: np.ndarray
    DF: np.ndarray
    DR: np.ndarray
    outputs: tuple[str, ...]
    bad: np.ndarray


def _assemble(masses, levers, corners, reals, kt, channel, rear, acc_outputs, names) -> PartModel:
    """State space of a mechanical system of rigid bodies + wheels with strut realisations.

    ``masses`` (nq,) diagonal mass matrix; ``levers`` (nc, nq) rows e_j with relative displacement
    x_j = e_j . q; ``corners`` (nc,) wheel coordinate index of each corner; ``reals`` one
    StrutRealisation per corner; ``channel`` (nc,) road channel of each corner, ``rear`` (nc,) bool;
    ``acc_outputs`` [(name, coordinate)] of accelerations; ``names`` [(sws name, dtl name)] per corner.
    """
    nq, nc = len(masses), len(corners)
    bsz = max(r.a0.shape[0] for r in reals)
    m = int(max(channel)) + 1
    levers = np.asarray(levers, dtype=float)
    outer = (levers[:, :, None] * levers[:, None, :]).reshape(nc, nq * nq)
    coef = np.empty((3, bsz, nc))  # a2, a1, a0 per corner
    for j, r in enumerate(reals):
        coef[0, :, j], coef[1, :, j], coef[2, :, j] = r.a2, r.a1, r.a0
    # mass, damping and stiffness: diagonal + sum_j a_j e_j e_j'
    damp = (coef[1] @ outer).reshape(bsz, nq, nq)
    stiff = (coef[2] @ outer).reshape(bsz, nq, nq)
    stiff[:, corners, corners] += kt
    inertance = [j for j in range(nc) if np.any(coef[0, :, j])]
    if inertance:  # M^-1 by Sherman-Morrison over the corners with an inerter term
        minv = np.broadcast_to(np.diag(1.0 / np.asarray(masses, dtype=float)), (bsz, nq, nq)).copy()
        for j in inertance:
            u = minv @ levers[j]  # (B, nq)
            den = 1.0 + coef[0, :, j] * (u @ levers[j])
            minv -= (coef[0, :, j] / den)[:, None, None] * u[:, :, None] * u[:, None, :]
        mk, mc, ml = -minv @ stiff, -minv @ damp, minv @ levers.T  # ml (B, nq, nc)
        mw = minv[:, :, corners]  # (B, nq, nc)
    else:  # diagonal: scale rows
        inv = 1.0 / np.asarray(masses, dtype=float)
        mk, mc = -stiff * inv[:, None], -damp * inv[:, None]
        ml = np.broadcast_to(levers.T * inv[:, None], (bsz, nq, nc))
        mw = np.broadcast_to(np.diag(inv)[:, corners], (bsz, nq, nc))
    orders = [r.order for r in reals]
    n = 2 * nq + sum(orders)
    A = np.zeros((bsz, n, n))
    A[:, :nq, nq : 2 * nq] = np.eye(nq)
    A[:, nq : 2 * nq, :nq] = mk
    A[:, nq : 2 * nq, nq : 2 * nq] = mc
    k = 2 * nq
    for j, r in enumerate(reals):
        o = orders[j]
        if o:
            # filter driven by x_j, its force enters like the strut force: generalised force -e_j F
            A[:, k : k + o, :nq] = r.b[:, :, None] * levers[j][None, None, :]
            A[:, k : k + o, k : k + o] = r.A
            A[:, nq : 2 * nq, k : k + o] = -ml[:, :, j, None] * r.c[:, None, :]
            k += o
    rear = np.asarray(rear, dtype=bool)
    BF = np.zeros((bsz, n, m))
    BR = np.zeros((bsz, n, m))
    for j in range(nc):
        (BR if rear[j] else BF)[:, nq : 2 * nq, channel[j]] += kt * mw[:, :, j]
    na = len(acc_outputs)
    p = na + 2 * nc
    acc = [nq + qi for _, qi in acc_outputs]
    C = np.zeros((bsz, p, n))
    DF = np.zeros((bsz, p, m))
    DR = np.zeros((bsz, p, m))
    C[:, :na] = A[:, acc]
    DF[:, :na], DR[:, :na] = BF[:, acc], BR[:, acc]
    outs = [nm for nm, _ in acc_outputs]
    for j in range(nc):
        C[:, na + 2 * j, :nq] = levers[j]
        C[:, na + 2 * j + 1, corners[j]] = -kt
        (DR if rear[j] else DF)[:, na + 2 * j + 1, channel[j]] = kt
        outs += list(names[j])
    bad = np.zeros(bsz, dtype=bool)
    for r in reals:
        bad = bad | r.bad
    return PartModel(A, BF, BR, C, DF, DR, tuple(outs), bad)


def strut_realisations(car, params=None, polys=None) -> dict[str, StrutRealisation]:
    """The realisation of each corner's strut (each distinct strut realised once)."""
    from suspbench.physics.spectral import strut_polys

    polys = polys if polys is not None else strut_polys(car, params)
    out: dict[str, StrutRealisation] = {}
    done: dict[int, StrutRealisation] = {}
    for c in CORNERS:
        num, den = polys[c]
        if id(num) not in done:
            memo = _MEMO.get(id(num))
            if memo is not None and memo[0] is num and memo[1] is den:
                done[id(num)] = memo[2]  # a fixed strut's memoised polys (StrutModel.polys(None))
            else:
                done[id(num)] = realise_strut(num, den)
                if c not in car.tuned or params is None:
                    if len(_MEMO) > 256:
                        _MEMO.clear()
                    _MEMO[id(num)] = (num, den, done[id(num)])
        out[c] = done[id(num)]
    return out


#: id(num) -> (num, den, realisation) of fixed struts; the arrays are kept so that ids stay unique
_MEMO: dict[int, tuple[np.ndarray, np.ndarray, StrutRealisation]] = {}


def symmetric_parts(car, params=None, polys=None, reals=None) -> tuple[PartModel, PartModel]:
    """(symmetric, antisymmetric) part models of a left/right-symmetric car (left-side outputs).

    ``reals``: the struts' realisations if already made (:func:`strut_realisations`)."""
    if not car.symmetric:
        raise ValueError("the symmetric split needs a left/right-symmetric car; use full_model")
    v = car.vehicle
    re = reals if reals is not None else strut_realisations(car, params, polys)
    reals = [re["lf"], re["lr"]]
    names = [("sws_lf", "dtl_lf"), ("sws_lr", "dtl_lr")]
    # per side: heave z, pitch phi, front wheel, rear wheel (both sides alike)
    sym = _assemble(
        [v.ms / 2, v.Iy / 2, v.mu_f, v.mu_r],
        [[-1.0, v.l1, 1.0, 0.0], [-1.0, -v.l2, 0.0, 1.0]],
        [2, 3],
        reals,
        v.kt,
        [0, 0],
        [False, True],
        [("body_acc", 0), ("pitch_acc", 1)],
        names,
    )
    # roll theta, left wheels +Z, right wheels -Z: x_left = Z + (d/2) theta
    half = 0.5 * v.track
    anti = _assemble(
        [v.Ix / 2, v.mu_f, v.mu_r],
        [[half, 1.0, 0.0], [half, 0.0, 1.0]],
        [1, 2],
        reals,
        v.kt,
        [0, 0],
        [False, True],
        [("roll_acc", 0)],
        names,
    )
    return sym, anti


def full_model(car, params=None, polys=None, reals=None) -> PartModel:
    """The 7-DOF model (z, roll, pitch, four wheels) with road channels (left, right); ``reals`` as
    :func:`symmetric_parts`."""
    v = car.vehicle
    re = reals if reals is not None else strut_realisations(car, params, polys)
    levers = np.zeros((4, 7))
    for i, c in enumerate(CORNERS):
        side, axle = v.lever(c)
        levers[i, :3] = (-1.0, -side, -axle)
        levers[i, 3 + i] = 1.0
    return _assemble(
        [v.ms, v.Ix, v.Iy] + [v.unsprung(c) for c in CORNERS],
        levers,
        [3, 4, 5, 6],
        [re[c] for c in CORNERS],
        v.kt,
        [0, 1, 0, 1],
        [False, False, True, True],
        [("body_acc", 0), ("roll_acc", 1), ("pitch_acc", 2)],
        [(f"sws_{c}", f"dtl_{c}") for c in CORNERS],
    )


# ------------------------------------------------------------------------------------ variance
def _mix(part: PartModel, mix: np.ndarray) -> tuple[np.ndarray, ...]:
    """Input matrices for independent unit channels: u = mix @ (independent channels)."""
    return part.BF @ mix, part.BR @ mix, part.DF @ mix, part.DR @ mix


def _augmented(part: PartModel, i: int, alpha: float, beta: float, mix: np.ndarray):
    """M, Q, C_F, C_R of parameter set ``i``: the augmented state [z (m road channels), x_F (car driven by
    the front road), x_R (car driven by the undelayed rear road)], xi' = M xi + noise of intensity Q."""
    BF, BR, DF, DR = (x[i] for x in _mix(part, mix))
    A, C = part.A[i], part.C[i]
    n, m = A.shape[0], BF.shape[1]
    na = m + 2 * n
    M = np.zeros((na, na))
    M[:m, :m] = -alpha * np.eye(m)
    M[m : m + n, :m] = BF
    M[m : m + n, m : m + n] = A
    M[m + n :, :m] = BR
    M[m + n :, m + n :] = A
    Q = np.zeros((na, na))
    Q[:m, :m] = beta**2 * np.eye(m)
    CF = np.concatenate([DF, C, np.zeros_like(C)], axis=1)
    CR = np.concatenate([DR, np.zeros_like(C), C], axis=1)
    return M, Q, CF, CR


def _lyapunov_solve(M, Q, CF, CR, tau: float, order: np.ndarray, factors: np.ndarray):
    """Variances (p,) and the sums of their terms' magnitudes (p,) from one Schur / Bartels-Stewart solve
    in the coordinates xi~ = T^-1 P xi (P the permutation ``order``, T the balancing times ``factors``):
    Var y = C_F S C_F' + C_R S C_R' + 2 C_F e^{M tau} S C_R'."""
    from scipy import linalg

    Mp, Qp = M[np.ix_(order, order)], Q[np.ix_(order, order)]
    # a diagonal similarity (balancing) first: stiff strut poles make the raw system badly scaled
    _, (t, _) = linalg.matrix_balance(Mp, permute=False, separate=True)
    t = t * factors
    Mb = Mp * t[None, :] / t[:, None]
    Qb = Qp / t[:, None] / t[None, :]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        S = linalg.solve_continuous_lyapunov(Mb, -Qb)
    for w in caught:  # scipy's note on a near-singular Sylvester operator, in the terms of this model
        if "eigenvalue pair" in str(w.message):
            if not _NEAR_SINGULAR_SEEN:  # once per process (catch_warnings resets the registry)
                _NEAR_SINGULAR_SEEN.append(True)
                warnings.warn(NEAR_SINGULAR, RuntimeWarning, stacklevel=3)
        else:
            warnings.warn(w.message, w.category, stacklevel=3)
    cf, cr = CF[:, order] * t, CR[:, order] * t
    lag = linalg.expm(Mb * tau) @ S
    front = np.einsum("pi,ij,pj->p", cf, S, cf)
    rear = np.einsum("pi,ij,pj->p", cr, S, cr)
    cross = np.einsum("pi,ij,pj->p", cf, lag, cr)
    return front + rear + 2.0 * cross, np.abs(front) + np.abs(rear) + 2.0 * np.abs(cross)


def lyapunov_variance(part: PartModel, i: int, alpha: float, beta: float, mix: np.ndarray, tau: float):
    """Variances (p,) of parameter set ``i`` by one Schur / Bartels-Stewart Lyapunov solve of the
    augmented system (inf if a mode is not in the open left half-plane), with no check of its answer
    (:func:`checked_lyapunov_variance` checks it)."""
    M, Q, CF, CR = _augmented(part, i, alpha, beta, mix)
    A = part.A[i]
    if not np.all(np.isfinite(M)) or np.any(np.linalg.eigvals(A).real >= 0):
        return np.full(CF.shape[0], np.inf)
    return _lyapunov_solve(M, Q, CF, CR, tau, np.arange(M.shape[0]), np.ones(M.shape[0]))[0]


def checked_lyapunov_variance(
    part: PartModel, i: int, alpha: float, beta: float, mix: np.ndarray, tau: float
) -> np.ndarray | None:
    """Variances (p,) of parameter set ``i`` by the Lyapunov route, or None where its check fails.

    The solve of :func:`lyapunov_variance`, and the same solve in a second coordinate system (the state
    in reverse order, diagonal factors :data:`_SECOND_FACTORS` on top of the balancing). The answer
    stands if it is finite and not negative, the two agree to :data:`LYAPUNOV_SPREAD` relative and no
    variance is :data:`LYAPUNOV_CANCELLATION` times smaller than the sum of its terms' magnitudes; an
    output whose terms all vanish (below 1e-20 of the largest output's: zero by symmetry) is 0. None also
    where a mode is not in the open left half-plane (a hidden mode the modal sum left out).
    """
    M, Q, CF, CR = _augmented(part, i, alpha, beta, mix)
    if not np.all(np.isfinite(M)) or np.any(np.linalg.eigvals(part.A[i]).real >= 0):
        return None  # a mode the modal sum left out as hidden: no Lyapunov solve exists, the grid decides
    na = M.shape[0]
    var, size = _lyapunov_solve(M, Q, CF, CR, tau, np.arange(na), np.ones(na))
    again, _ = _lyapunov_solve(M, Q, CF, CR, tau, np.arange(na)[::-1], np.resize(_SECOND_FACTORS, na))
    if not (np.all(np.isfinite(var)) and np.all(np.isfinite(again)) and np.all(np.isfinite(size))):
        return None
    live = size > 1e-20 * (size.max() if size.size else 0.0)  # not zero by symmetry
    with np.errstate(divide="ignore", invalid="ignore"):
        spread = np.abs(var - again)[live] / np.abs(var[live])
        cancel = size[live] / np.abs(var[live])
    if not (
        np.all(var[live] >= 0.0)
        and np.all(spread <= LYAPUNOV_SPREAD)
        and np.all(cancel <= LYAPUNOV_CANCELLATION)
    ):
        return None
    return np.where(live, var, 0.0)


def _method(car, method: str) -> str:
    """``split`` or ``full`` for ``method`` (``auto``: the split for a left/right-symmetric car)."""
    if method == "auto":
        return "split" if car.symmetric else "full"
    if method not in ("split", "full"):
        raise ValueError(f"method {method!r}: expected auto, split or full")
    return method


def modes(car, params: Mapping[str, object] | None = None, method: str = "auto") -> np.ndarray:
    """The car's modes: the eigenvalues (rad/s) of its state matrix, (B, N) complex.

    Parameters
    ----------
    car : the car (:class:`~suspbench.physics.vehicle.CarModel`), with ``params`` for its tuned struts.
    params : element values (name -> (B,) array), or None for the car's own values.
    method : ``auto`` (both parts of the symmetric split for a left/right-symmetric car, else the 7-DOF
        model), ``split`` or ``full``.

    Returns
    -------
    (B, N) complex: the eigenvalues of each parameter set's A (both parts side by side under the
    split), including the struts' internal modes; an unrealisable set gives NaN.

    Examples
    --------
    >>> from suspbench.physics.vehicle import passive_car
    >>> lam = modes(passive_car())[0]
    >>> hz = np.sort(np.abs(lam[lam.imag > 0]) / (2 * np.pi))
    >>> [round(float(f), 1) for f in hz]  # body (heave, pitch, roll), then the wheels
    [1.1, 1.1, 1.1, 10.6, 10.7, 11.2, 11.2]
    """
    method = _method(car, method)
    parts = symmetric_parts(car, params) if method == "split" else (full_model(car, params),)
    out = []
    for part in parts:
        lam = np.linalg.eigvals(part.A).astype(complex) if part.A.shape[-1] else np.zeros((len(part.bad), 0))
        lam[part.bad] = np.nan
        out.append(lam)
    return np.concatenate(out, axis=1)


def variances(car, road, params: Mapping[str, object] | None = None, polys=None, method: str = "auto"):
    """Exact stationary variances of the 11 outputs, each (B,), for a rational road.

    ``method``: ``auto`` (symmetric split for a left/right-symmetric car, else the 7-DOF model),
    ``split`` or ``full``.
    """
    return _variances_flagged(car, road, params, polys, method)[0]


def _part_specs(car, method: str) -> dict:
    """The parts to solve, as :func:`suspbench.physics.kernel.car_variances` takes them (tuples over the
    parts), made once per vehicle and method."""
    return _part_specs_of(car.vehicle, method)


@functools.lru_cache(maxsize=64)
def _part_specs_of(v, method: str) -> dict:
    if method == "split":
        half = 0.5 * v.track
        parts = [
            (  # symmetric: heave, pitch, front and rear wheel (per side)
                [v.ms / 2, v.Iy / 2, v.mu_f, v.mu_r],
                [[-1.0, v.l1, 1.0, 0.0], [-1.0, -v.l2, 0.0, 1.0]],
                [2, 3],
                [0, 1],
                ("body_acc", "pitch_acc", "sws_lf", "dtl_lf", "sws_lr", "dtl_lr"),
            ),
            (  # antisymmetric: roll, left wheels +Z, right wheels -Z (x_left = Z + (d/2) theta)
                [v.Ix / 2, v.mu_f, v.mu_r],
                [[half, 1.0, 0.0], [half, 0.0, 1.0]],
                [1, 2],
                [0],
                ("roll_acc", "sws_lf", "dtl_lf", "sws_lr", "dtl_lr"),
            ),
        ]
        struts, channel, rear = ("lf", "lr"), [0, 0], [False, True]
        mirror_to, mirror_from = _MIRRORED, _MIRROR_OF
    else:
        levers = np.zeros((4, 7))
        for i, c in enumerate(CORNERS):
            side, axle = v.lever(c)
            levers[i, :3] = (-1.0, -side, -axle)
            levers[i, 3 + i] = 1.0
        outs = ["body_acc", "roll_acc", "pitch_acc"]
        for c in CORNERS:
            outs += [f"sws_{c}", f"dtl_{c}"]
        parts = [
            ([v.ms, v.Ix, v.Iy] + [v.unsprung(c) for c in CORNERS], levers, [3, 4, 5, 6], [0, 1, 2], outs)
        ]
        struts, channel, rear = tuple(CORNERS), [0, 1, 0, 1], [False, False, True, True]
        mirror_to = mirror_from = np.zeros(0, dtype=np.int64)
    return {
        "struts": struts,
        "masses": tuple(np.array(p[0], dtype=float) for p in parts),
        "levers": tuple(np.ascontiguousarray(p[1], dtype=float) for p in parts),
        "corners": tuple(np.array(p[2], dtype=np.int64) for p in parts),
        "channel": tuple(np.array(channel, dtype=np.int64) for _ in parts),
        "rear": tuple(np.array(rear, dtype=bool) for _ in parts),
        "acc": tuple(np.array(p[3], dtype=np.int64) for p in parts),
        "cols": tuple(_cols(p[4]) for p in parts),
        "mirror_to": mirror_to,
        "mirror_from": mirror_from,
    }


def _cols(names) -> np.ndarray:
    return np.array([METRICS.index(n) for n in names], dtype=np.int64)


_MIRRORED = _cols(("sws_rf", "sws_rr", "dtl_rf", "dtl_rr"))
_MIRROR_OF = _cols(("sws_lf", "sws_lr", "dtl_lf", "dtl_lr"))


def _stack_polys(polys, corners):
    """(S, B, L) num and den arrays of the distinct struts at ``corners`` and each corner's index."""
    uniq: list[tuple[np.ndarray, np.ndarray]] = []
    seen: list[np.ndarray] = []
    strut_of = np.empty(len(corners), dtype=np.int64)
    bsz = width = 0
    for k, c in enumerate(corners):
        num, den = polys[c]
        for j, n in enumerate(seen):
            if n is num:
                strut_of[k] = j
                break
        else:
            strut_of[k] = len(uniq)
            seen.append(num)
            num, den = np.asanyarray(num), np.asanyarray(den)
            num = num if num.ndim >= 2 else num.reshape(1, -1)  # as np.atleast_2d
            den = den if den.ndim >= 2 else den.reshape(1, -1)
            bsz = max(bsz, num.shape[0], den.shape[0])
            width = max(width, num.shape[1], den.shape[1])
            uniq.append((num, den))
    nums = np.zeros((len(uniq), bsz, width))
    dens = np.zeros((len(uniq), bsz, width))
    for j, (n, d) in enumerate(uniq):
        nums[j, :, width - n.shape[1] :] = n
        dens[j, :, width - d.shape[1] :] = d
    return nums, dens, strut_of


#: Status of a member after :func:`_variances_flagged`: solved by the modal sum, re-solved by the
#: Schur / Lyapunov route, re-solved on the dense frequency grid.
MODAL, LYAPUNOV, DENSE_GRID = 0, 1, 2


@functools.lru_cache(maxsize=64)
def _track_mix(method: str, rho: float) -> tuple[np.ndarray, ...]:
    """Each part's road channels in terms of independent unit tracks at coherence ``rho`` (shared: not
    to be written to)."""
    if method == "full":
        s, d = np.sqrt(0.5 * (1.0 + rho)), np.sqrt(0.5 * (1.0 - rho))
        mix = (np.array([[s, d], [s, -d]]),)
    else:
        mix = (np.array([[np.sqrt(0.5 * (1.0 + rho))]]), np.array([[np.sqrt(0.5 * (1.0 - rho))]]))
    return mix


def _matrix_flagged(car, road, params=None, polys=None, method: str = "auto"):
    """Variances (B, 11) in :data:`METRICS` order and the route (B,) of each member."""
    from suspbench.physics import kernel, spectral

    if not supports(road):
        raise ValueError(
            f"the exact evaluator needs a rational road ({', '.join(RATIONAL_MODELS)}), got {road.model!r}"
        )
    alpha, beta = road.ou_parameters()
    rho = float(road.coherence)
    tau = float(road.delay)
    method = _method(car, method)
    polys = polys if polys is not None else spectral.strut_polys(car, params)
    spec = _part_specs(car, method)
    nums, dens, strut_of_corner = _stack_polys(polys, spec["struts"])
    mix = _track_mix(method, rho)
    total, rank = kernel.car_variances(
        nums, dens, strut_of_corner, spec["masses"], spec["levers"], spec["corners"], spec["channel"],
        spec["rear"], spec["acc"], spec["cols"], mix, len(METRICS), spec["mirror_to"], spec["mirror_from"],
        float(car.vehicle.kt), float(alpha), float(beta), tau, ZERO_TOL, AMPLIFICATION_LIMIT, FAST_POLE_LIMIT,
        STIFF_POLE_LIMIT, MARGINAL, REALISATION_TOL, CHECK_FREQUENCIES_HZ,
    )  # fmt: skip
    route = np.full(len(rank), MODAL)
    if not rank.any():
        return total, route
    grid = rank == kernel.RANK_GRID
    for i in np.flatnonzero(rank == kernel.RANK_LYAPUNOV):
        alone = _lyapunov_member(car, road, params, polys, int(i), method)
        if alone is None:  # the check failed: the dense grid decides
            grid[i] = True
        else:
            route[i] = LYAPUNOV
            total[i] = [alone[name] for name in METRICS]
    to_grid = np.flatnonzero(grid)
    if len(to_grid):
        lo, hi, n = DENSE_GRID_HZ
        dense = spectral.rms(car, road, _subset(params, to_grid), grid=spectral.log_grid(lo, hi, int(n)))
        route[to_grid] = DENSE_GRID
        for j, name in enumerate(METRICS):
            total[to_grid, j] = dense[name] ** 2
    total[rank == kernel.RANK_INFINITE] = np.inf
    total[rank == kernel.RANK_NAN] = np.nan
    return total, route


def _variances_flagged(car, road, params=None, polys=None, method: str = "auto"):
    """:func:`variances`, plus (B,) int: the route each member was solved by (:data:`MODAL`,
    :data:`LYAPUNOV`, :data:`DENSE_GRID`)."""
    total, route = _matrix_flagged(car, road, params, polys, method)
    return {name: total[:, j] for j, name in enumerate(METRICS)}, route


def _lyapunov_member(car, road, params, polys, i: int, method: str) -> dict[str, float] | None:
    """Variances of member ``i`` alone by the checked Lyapunov route (:func:`checked_lyapunov_variance`,
    every part); None where a part's check fails (the caller then uses the dense grid)."""
    alpha, beta = road.ou_parameters()
    rho = float(road.coherence)
    tau = float(road.delay)
    sub = {
        c: (
            np.atleast_2d(n)[min(i, np.atleast_2d(n).shape[0] - 1)][None],
            np.atleast_2d(d)[min(i, np.atleast_2d(d).shape[0] - 1)][None],
        )
        for c, (n, d) in polys.items()
    }
    # keep the identity of shared struts (one realisation per distinct strut)
    seen: dict[int, tuple] = {}
    for c, (n, _) in polys.items():
        seen.setdefault(id(n), sub[c])
        sub[c] = seen[id(n)]
    reals = {}
    done: dict[int, StrutRealisation] = {}
    for c, (n, d) in sub.items():
        if id(n) not in done:
            done[id(n)] = realise_strut(n, d)
        reals[c] = done[id(n)]
    out: dict[str, float] = {}
    if method == "split":
        parts = symmetric_parts(car, None, None, reals)
        for part, w in zip(parts, (0.5 * (1.0 + rho), 0.5 * (1.0 - rho)), strict=True):
            if w == 0.0:
                var = np.zeros(len(part.outputs))
            else:
                var = checked_lyapunov_variance(part, 0, alpha, beta, np.array([[np.sqrt(w)]]), tau)
                if var is None:
                    return None
            for j, name in enumerate(part.outputs):
                out[name] = out.get(name, 0.0) + float(var[j])
        out.setdefault("roll_acc", 0.0)
        for side in ("f", "r"):
            for kind in ("sws", "dtl"):
                out[f"{kind}_r{side}"] = out[f"{kind}_l{side}"]
    else:
        part = full_model(car, None, None, reals)
        s, d = np.sqrt(0.5 * (1.0 + rho)), np.sqrt(0.5 * (1.0 - rho))
        var = checked_lyapunov_variance(part, 0, alpha, beta, np.array([[s, d], [s, -d]]), tau)
        if var is None:
            return None
        out = {name: float(var[j]) for j, name in enumerate(part.outputs)}
    return out


def rms(
    car, road, params: Mapping[str, object] | None = None, polys=None, method: str = "auto", metrics=None
):
    """Exact stationary RMS of the 11 outputs on a rational random road (``filtered``, ``eq17``).

    Parameters
    ----------
    car : CarModel
    road : RoadSpec
        A road whose PSD is rational (:func:`supports`): its shaping filter augments the state.
    params : mapping of str to array of shape (B,), optional
        Batched values of the tuned struts' elements (one swarm); None: the car's own values (B = 1).
    polys : dict, optional
        Strut admittance coefficients already computed (:func:`suspbench.physics.spectral.strut_polys`).
    method : {"auto", "split", "full"}
        How the Lyapunov problem is solved (see the module docstring); ``auto`` picks per batch.
    metrics : iterable of str, optional
        On-request metrics to compute as well (:data:`~suspbench.physics.metrics.EXTRA_METRICS`:
        ``body_acc_wk``, ``roll_acc_we``, ``pitch_acc_we``), by :func:`weighted_variances`; names of
        :data:`~suspbench.physics.metrics.METRICS` are allowed and change nothing. Default: none, and
        the eleven are computed exactly as without the argument.

    Returns
    -------
    dict of str to ndarray of shape (B,)
        One entry per :data:`~suspbench.physics.metrics.METRICS` name, SI units (m/s², rad/s², m, N),
        then one per requested extra metric; NaN or inf for an unrealisable or unstable parameter set.

    Notes
    -----
    The output variances are the solution of the Lyapunov equation of the vehicle, struts and road
    filter, with the front-to-rear delay entering as ``e^{mu tau}`` on the lag term: no frequency
    grid, no quadrature error. The frequency grid (:func:`suspbench.physics.spectral.rms`) is the
    second route and agrees to about 5e-4.

    Examples
    --------
    The passive car on an ISO class C road at 20 m/s: RMS is linear in the road's amplitude, in-phase
    tracks give no roll, and the grid agrees to 0.05 %.

    >>> from dataclasses import replace
    >>> from suspbench.physics import spectral
    >>> from suspbench.physics.road import ISO_CLASSES, RoadSpec
    >>> from suspbench.physics.vehicle import passive_car
    >>> car, road = passive_car(), RoadSpec("filtered", gd0=ISO_CLASSES["C"], speed=20.0)
    >>> out = rms(car, road)
    >>> round(float(out["body_acc"][0]), 4), round(float(out["dtl_lr"][0]), 1)  # m/s², N
    (0.8239, 809.4)
    >>> float(rms(car, replace(road, scale=2.0))["sws_lr"][0] / out["sws_lr"][0])
    2.0
    >>> float(rms(car, replace(road, coherence=1.0))["roll_acc"][0])
    0.0
    >>> bool(abs(spectral.rms(car, road)["body_acc"][0] / out["body_acc"][0] - 1) < 5e-4)
    True

    The ISO 2631-1 W_k-weighted body acceleration, on request (the eleven are unchanged):

    >>> wk = rms(car, road, metrics=["body_acc_wk"])
    >>> round(float(wk["body_acc_wk"][0]), 4), bool(wk["body_acc"][0] == out["body_acc"][0])
    (0.6748, True)
    """
    extra = extra_metrics(metrics)
    if extra and polys is None:
        from suspbench.physics import spectral

        polys = spectral.strut_polys(car, params)
    total, route = _matrix_flagged(car, road, params, polys, method)
    with np.errstate(invalid="ignore"):
        out = np.sqrt(total)  # a negative variance (never expected: the routes refuse it) is NaN
    result = {name: out[:, j] for j, name in enumerate(METRICS)}
    if extra:
        var = weighted_variances(car, road, extra, params, polys, method, total, route)
        with np.errstate(invalid="ignore"):
            result.update({name: np.sqrt(v) for name, v in var.items()})
    return result


# ------------------------------------------------------------------------- weighted outputs
def weighted_part(part: PartModel, output: str, weighting: str) -> PartModel:
    """``part`` with one output passed through an ISO 2631-1 weighting: the filter's states appended.

    Parameters
    ----------
    part : PartModel
        A batched part model (:func:`symmetric_parts`, :func:`full_model`).
    output : str
        The name of one of ``part.outputs`` (e.g. ``body_acc``).
    weighting : str
        A key of :data:`suspbench.physics.weighting.WEIGHTINGS`.

    Returns
    -------
    PartModel
        States [x, x_w] with x_w' = A_w x_w + B_w y (y = C_j x + D_Fj u_F + D_Rj u_R, the output
        ``output``), and the single output ``output + "_" + weighting.lower()``: C_w x_w (D_w = 0, every
        weighting is strictly proper). The A matrix is block lower triangular, so its modes are the
        car's and the filter's (:func:`suspbench.physics.weighting.state_space`).
    """
    from suspbench.physics import weighting as iso

    aw, bw, cw, dw = iso.state_space(weighting)
    if np.any(dw):
        raise ValueError(f"weighting {weighting!r} is not strictly proper")
    j = part.outputs.index(output)
    bsz, n, _ = part.A.shape
    nw = aw.shape[0]
    A = np.zeros((bsz, n + nw, n + nw))
    A[:, :n, :n] = part.A
    A[:, n:, :n] = bw[None, :, :] * part.C[:, j, None, :]
    A[:, n:, n:] = aw
    BF = np.concatenate([part.BF, bw[None, :, :] * part.DF[:, j, None, :]], axis=1)
    BR = np.concatenate([part.BR, bw[None, :, :] * part.DR[:, j, None, :]], axis=1)
    C = np.zeros((bsz, 1, n + nw))
    C[:, 0, n:] = cw[0]
    m = part.DF.shape[2]
    zero = np.zeros((bsz, 1, m))
    return PartModel(A, BF, BR, C, zero, zero.copy(), (f"{output}_{weighting.lower()}",), part.bad)


def modal_variance_batch(part: PartModel, alpha: float, beta: float, mix: np.ndarray, tau: float):
    """Variance (B,) of the first output of a strictly proper part (D = 0), by the modal sum, batched.

    Parameters
    ----------
    part : PartModel
        Batched, with ``DF`` and ``DR`` zero (as :func:`weighted_part` makes it).
    alpha, beta : float
        The road's Ornstein-Uhlenbeck parameters (:meth:`RoadSpec.ou_parameters`).
    mix : ndarray, shape (m, c)
        Road channels from independent unit channels (u = mix @ w).
    tau : float
        The rear delay, s.

    Returns
    -------
    var : ndarray, shape (B,)
        sum over the channels of r_F P r_F + r_R P r_R + 2 (e^{mu tau} r_F) P r_R (module docstring),
        r_k = beta (C v_k)(w_k b) / (lambda_k + alpha) and r_0 = -sum_k r_k (D = 0).
    trusted : ndarray of bool, shape (B,)
        Where the sum can vouch for its value: every mode in the open left half-plane, the result
        finite and >= 0, and its sum of absolute terms at most :data:`AMPLIFICATION_LIMIT` times it.
    """
    bsz, n, _ = part.A.shape
    bf, br = part.BF @ mix, part.BR @ mix  # (B, n, c)
    c = part.C[:, 0, :]
    finite = np.isfinite(part.A).all(axis=(1, 2)) & ~part.bad
    a = np.where(finite[:, None, None], part.A, 0.0)
    lam, vec = np.linalg.eig(a)  # (B, n), (B, n, n)
    try:
        winv = np.linalg.inv(vec)
        inverted = np.ones(bsz, dtype=bool)
    except np.linalg.LinAlgError:  # a singular eigenvector matrix (defective): one by one
        winv = np.zeros_like(vec)
        inverted = np.zeros(bsz, dtype=bool)
        for i in range(bsz):
            try:
                winv[i] = np.linalg.inv(vec[i])
                inverted[i] = True
            except np.linalg.LinAlgError:
                pass
    cv = np.einsum("bn,bnk->bk", c, vec)  # (B, n)
    mu = np.concatenate([lam, np.full((bsz, 1), -alpha)], axis=1)  # (B, n + 1)
    p = -1.0 / (mu[:, :, None] + mu[:, None, :])
    lag = np.exp(mu * tau)
    var = np.zeros(bsz)
    size = np.zeros(bsz)
    for ch in range(mix.shape[1]):
        rs = []
        for b in (bf, br):
            wb = np.einsum("bkn,bn->bk", winv, b[:, :, ch])
            r = beta * cv * wb / (lam + alpha)
            rs.append(np.concatenate([r, -r.sum(axis=1, keepdims=True)], axis=1))
        r_f, r_r = rs
        lf = lag * r_f
        terms = (
            np.einsum("bk,bkl,bl->b", r_f, p, r_f)
            + np.einsum("bk,bkl,bl->b", r_r, p, r_r)
            + 2.0 * np.einsum("bk,bkl,bl->b", lf, p, r_r)
        )
        var += terms.real
        ap = np.abs(p)
        size += (
            np.einsum("bk,bkl,bl->b", np.abs(r_f), ap, np.abs(r_f))
            + np.einsum("bk,bkl,bl->b", np.abs(r_r), ap, np.abs(r_r))
            + 2.0 * np.einsum("bk,bkl,bl->b", np.abs(lf), ap, np.abs(r_r))
        )
    trusted = (
        finite
        & inverted
        & np.all(lam.real < 0.0, axis=1)
        & np.isfinite(var)
        & (var >= 0.0)
        & np.isfinite(size)
        & (size <= AMPLIFICATION_LIMIT * var)
    )
    return var, trusted


def weighted_variances(
    car, road, metrics, params=None, polys=None, method: str = "auto", total=None, route=None
) -> dict[str, np.ndarray]:
    """Exact stationary variances (B,) of ISO 2631-1 weighted outputs, one Lyapunov solve per set.

    Parameters
    ----------
    car, road, params, polys, method
        As in :func:`rms`.
    metrics : iterable of str
        Names of :data:`~suspbench.physics.metrics.WEIGHTED` (e.g. ``body_acc_wk``).
    total, route : ndarray, optional
        The eleven variances (B, 11) and the route (B,) of each set from the plain evaluation
        (:func:`_matrix_flagged`); computed here when not given.

    Returns
    -------
    dict of str to ndarray of shape (B,)
        The variance of each requested metric (SI units squared).

    Notes
    -----
    The weighted output is the output of the car, struts and road filter cascaded with the weighting's
    state space (:func:`weighted_part`): its variance is that of the augmented Lyapunov problem of
    :func:`lyapunov_variance` (front and undelayed rear copies, the delay as e^{M tau} on the lag term),
    exact, with no frequency grid. Under the symmetric split a weighted metric lives in one part
    (``body_acc`` and ``pitch_acc`` in the symmetric part, ``roll_acc`` in the antisymmetric part),
    weighted by (1 + rho)/2 or (1 - rho)/2.

    The whole batch is assembled and solved at once by the modal sum of the module docstring
    (:func:`modal_variance_batch`: batched eigendecompositions of the cascaded state matrix); a set
    whose modal sum cannot vouch for itself (a sum of absolute terms above :data:`AMPLIFICATION_LIMIT`
    times the result, a mode not in the open left half-plane, a non-finite or negative result) is
    solved on its own by the checked Schur / Bartels-Stewart route (:func:`checked_lyapunov_variance`:
    ``scipy.linalg.solve_continuous_lyapunov`` and ``scipy.linalg.expm``, in two coordinate systems),
    and on the dense grid where that check fails.

    Each set follows the route of its plain evaluation: an infinite or NaN plain variance of the metric
    it weights stays infinite or NaN; a set that went to the dense frequency grid (:data:`DENSE_GRID`)
    is weighted on that grid (:func:`suspbench.physics.spectral.rms`), and so is a set whose weighted
    Lyapunov route fails its check, or is not finite or negative, while its plain variance is finite.
    """
    from suspbench.physics import spectral

    names = extra_metrics(metrics)
    polys = polys if polys is not None else spectral.strut_polys(car, params)
    if total is None or route is None:
        total, route = _matrix_flagged(car, road, params, polys, method)
    method = _method(car, method)
    alpha, beta = road.ou_parameters()
    rho = float(road.coherence)
    tau = float(road.delay)
    reals = strut_realisations(car, params, polys)
    if method == "split":
        sym, anti = symmetric_parts(car, None, None, reals)
        parts = [(sym, 0.5 * (1.0 + rho)), (anti, 0.5 * (1.0 - rho))]
    else:
        parts = [(full_model(car, None, None, reals), None)]
    s, d = np.sqrt(0.5 * (1.0 + rho)), np.sqrt(0.5 * (1.0 - rho))
    out: dict[str, np.ndarray] = {}
    on_grid: dict[str, np.ndarray] = {}
    for name in names:
        base, weighting = WEIGHTED[name]
        plain = total[:, METRICS.index(base)]
        solve = np.isfinite(plain) & (route != DENSE_GRID)
        var = np.where(solve, 0.0, plain)
        to_grid = np.isfinite(plain) & (route == DENSE_GRID)
        for part, w in parts:
            if base not in part.outputs or w == 0.0:
                continue
            mix = np.array([[s, d], [s, -d]]) if w is None else np.array([[np.sqrt(w)]])
            aug = weighted_part(part, base, weighting)
            with np.errstate(all="ignore"):
                modal, trusted = modal_variance_batch(aug, alpha, beta, mix, tau)
            trusted &= route == MODAL  # a set the plain sum did not vouch for (a fast mode) is not left to it
            var = np.where(solve & trusted, var + modal, var)
            for i in np.flatnonzero(solve & ~trusted):
                alone = checked_lyapunov_variance(aug, int(i), alpha, beta, mix, tau)
                if alone is None:  # the check failed: the dense grid decides
                    to_grid[i] = True
                else:
                    var[i] += float(alone[0])
        failed = solve & ~(np.isfinite(var) & (var >= 0.0))
        on_grid[name] = to_grid | failed
        out[name] = var
    idx = np.flatnonzero(np.any(list(on_grid.values()), axis=0)) if on_grid else np.zeros(0, int)
    if len(idx):
        lo, hi, n = DENSE_GRID_HZ
        grid = spectral.log_grid(lo, hi, int(n))
        dense = spectral.rms(car, road, _subset(params, idx), grid=grid, metrics=names)
        for name in names:  # each metric takes the grid where its own route sent it, no further
            take = on_grid[name][idx]
            out[name][idx[take]] = dense[name][take] ** 2
    return out


# ------------------------------------------------------------------- what the modal sum vouches for
#: Frequencies (Hz) at which each strut's realisation is compared with its admittance s num(s)/den(s):
#: the band that carries the RMS (below it the relative error of any strut with a fast pole grows as 1/f,
#: on a part of k(s) that no RMS sees).
CHECK_FREQUENCIES_HZ = np.geomspace(1e-2, 1e3, 6)
#: Largest relative error of a realisation that the modal sum is trusted on; a member above it goes to the
#: dense grid. Measured on degree-4 PR struts (SEARCH.md): the objective's error is about 400 times the
#: realisation's (1.3e-5 -> 4.9e-3, 1.2e-6 -> 1.0e-4, 7.4e-11 -> below 1e-6), so this keeps it below
#: about 1e-6.
REALISATION_TOL = 1e-9
#: The dense frequency grid (Hz: from, to, points) of the members the modal sum cannot vouch for. Measured
#: on committed search optima that take this route (near-shorted ports, strut poles of 3e7-2e8 rad/s),
#: against 800,000 points from 1e-6 to 1e9 Hz: at most 4.8e-7 relative on every Eq. 13 term, 40 times
#: below the tightest tolerance a verdict uses (1.2e-7 with 40,000 points, 5e-8 with 60,000, at twice
#: and three times the cost; with 20,000 points up to 1e5 Hz, 3e-6, most of it the body acceleration's
#: high-frequency tail of such struts).
DENSE_GRID_HZ = (1e-4, 1e8, 20000)
#: A member with a mode faster than this (rad/s) goes to the dense grid. Such a mode is a numerically
#: near-shorted port (|Y_e| ~ 1e12 S and more) or a near-rigid strut: it sits 10 or more decades above the
#: car's modes (1-100 rad/s), and next to it the eigenvalues' rounding (~1e-16 of the fastest mode) swamps
#: the slow modes' damping, so the modal sum and the Schur solve lose their digits. Measured on the
#: network-level bound runs: every optimum with a strut pole above this limit has one at 3.2e12 rad/s or
#: more and is the passive car on the dense grid (FALSE_LOW: tests/test_exact_guarantees.py).
FAST_POLE_LIMIT = 1e10
#: A member with a mode faster than this (rad/s), and none above :data:`FAST_POLE_LIMIT`, is not left to
#: the modal sum: it takes the checked Lyapunov route (and the dense grid where that check fails).
#: Measured on the committed search and bound optima with a mode above 1e6 rad/s (about 120, against
#: 200,000 grid points from 1e-5 to 1e8 Hz, whose own error is ~5e-9): up to a fastest mode of 7.4e8
#: rad/s the modal sum is within 4e-8 of the grid on every Eq. 13 term; from 1.7e9 rad/s on it is off by
#: up to 9e-5 without flagging itself (a near-shorted port at the passive plateau). A permanent-magnet
#: motor's winding (R/L up to ~1e6 rad/s) stays well below this limit.
STIFF_POLE_LIMIT = 1e9
#: A mode with Re(lambda) >= -MARGINAL |lambda|_max (its damping below the eigenvalues' rounding) is
#: marginal at double precision: left out of the modal sum if it is hidden (its residues vanish:
#: uncontrollable from the road or unobservable in the outputs, as a cancelled factor), otherwise the
#: RMS is infinite. The dense grid is no way out for it: on FALSE_ZERO (tests/test_exact_guarantees.py)
#: it gives body_acc 99 x passive on the dense grid's 20,000 nodes and 255 x on 40,000.
MARGINAL = 1e-13


def _subset(params: Mapping[str, object] | None, idx: np.ndarray):
    """The members ``idx`` of a batched parameter mapping (None stays None: the car's own values)."""
    if params is None:
        return None
    return {
        k: (np.asarray(v, dtype=float).reshape(-1)[idx] if np.size(v) > 1 else v) for k, v in params.items()
    }


# ---------------------------------------------------------------------------------- dispatch
#: ``evaluator`` options: ``auto`` (exact for rational roads, the grid for ``iso8608``), ``exact`` and
#: ``grid``.
EVALUATORS: tuple[str, ...] = ("auto", "exact", "grid")
#: The evaluators that need a rational road.
EXACT_EVALUATORS: tuple[str, ...] = ("exact",)


def use_exact(road, evaluator: str = "auto") -> bool:
    """Whether ``evaluator`` on ``road`` means the exact evaluator (ValueError for exact on iso8608)."""
    if evaluator not in EVALUATORS:
        raise ValueError(f"evaluator {evaluator!r}: expected one of {', '.join(EVALUATORS)}")
    if evaluator == "grid":
        return False
    if supports(road):
        return True
    if evaluator in EXACT_EVALUATORS:
        raise ValueError(
            f"evaluator {evaluator!r} needs a rational road ({', '.join(RATIONAL_MODELS)}), "
            f"got {road.model!r}"
        )
    return False


def stationary_rms(
    car, road, params=None, evaluator: str = "auto", polys=None, metrics=None
) -> dict[str, np.ndarray]:
    """RMS of the 11 outputs by the configured evaluator: exact for rational roads, else the grid.

    Parameters
    ----------
    car, road, params, polys
        As in :func:`rms`.
    evaluator : {"auto", "exact", "grid"}
        ``auto``: :func:`rms` for a rational road (``filtered``, ``eq17``) and the frequency grid
        (:func:`suspbench.physics.spectral.rms`) for ``iso8608``; ``exact`` on ``iso8608`` is an
        error.
    metrics : iterable of str, optional
        Extra metrics, computed only when named here: the ISO 2631-1 weighted accelerations of
        :data:`~suspbench.physics.metrics.EXTRA_METRICS` (``body_acc_wk``, ``roll_acc_we``,
        ``pitch_acc_we``). Names of :data:`~suspbench.physics.metrics.METRICS` are allowed (they are
        always returned); an unknown name is a ValueError. Default: none (the eleven only, exactly as
        computed without this argument).

    Returns
    -------
    dict of str to ndarray of shape (B,)
        As in :func:`rms`: the eleven, then the requested extra metrics.

    Raises
    ------
    ValueError
        An unknown evaluator, or ``exact`` on a road whose PSD is not rational.

    Examples
    --------
    >>> from suspbench.physics.road import ISO_CLASSES, RoadSpec
    >>> from suspbench.physics.vehicle import passive_car
    >>> car, road = passive_car(), RoadSpec("filtered", gd0=ISO_CLASSES["C"], speed=20.0)
    >>> bool(stationary_rms(car, road)["sws_lr"][0] == rms(car, road)["sws_lr"][0])  # auto: exact
    True
    >>> iso = RoadSpec("iso8608", gd0=ISO_CLASSES["C"], speed=20.0)
    >>> from suspbench.physics import spectral
    >>> bool(stationary_rms(car, iso)["body_acc"][0] == spectral.rms(car, iso)["body_acc"][0])  # the grid
    True
    >>> stationary_rms(car, iso, evaluator="exact")
    Traceback (most recent call last):
    ...
    ValueError: evaluator 'exact' needs a rational road (filtered, eq17), got 'iso8608'
    >>> sorted(set(stationary_rms(car, road, metrics=["body_acc_wk"])) - set(stationary_rms(car, road)))
    ['body_acc_wk']
    """
    if use_exact(road, evaluator):
        if metrics is None:
            return rms(car, road, params, polys)
        return rms(car, road, params, polys, metrics=metrics)
    from suspbench.physics import spectral

    if metrics is None:
        return spectral.rms(car, road, params)
    return spectral.rms(car, road, params, metrics=metrics)


def warm_up() -> None:
    """Compile the kernel (:mod:`suspbench.physics.kernel`) into its on-disk cache: one evaluation of the
    paper's car with bridge (a) on the optimisation road, by the symmetric split and by the 7-DOF model
    (``make install`` calls it, so that no later process compiles). The compiled loops of the exact
    positive-real test (:mod:`suspbench.physics.pr_kernel`) and the frequency-grid evaluator's compiled
    responses (:mod:`suspbench.physics.frf_kernel`) are compiled or loaded too: one test of a
    positive-real function, one constant repair and one evaluation on a small grid."""
    from suspbench.physics import spectral
    from suspbench.physics.positive_real import constant_shift, pr_deficit
    from suspbench.physics.road import ISO_CLASSES, RoadSpec
    from suspbench.physics.vehicle import PAPER_VEHICLE, build_car

    pr_deficit([[1.0, 1.0]], [[1.0, 2.0]])  # (s + 1) / (s + 2)
    constant_shift([[1.0]], [[1.0, 1.0, 1.0]])  # 1 / (s^2 + s + 1)

    values = {"C1": 8e-3, "L1": 18.8e-3, "R1": 2908.0, "R2": 2984.0, "R3": 2992.0}  # Table 2, (a)
    car = build_car(PAPER_VEHICLE, "series", "bridge_a", values)
    road = RoadSpec("filtered", ISO_CLASSES["C"], 20.0 / 3.6)
    for method in ("split", "full"):
        rms(car, road, method=method)
    spectral.rms(car, road, grid=spectral.log_grid(0.1, 10.0, 8))

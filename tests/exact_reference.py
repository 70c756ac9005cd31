"""An independent reference for the exact evaluator (``suspbench.physics.exact``): one parameter set at a
time, a Schur / Bartels-Stewart Lyapunov solve of the augmented system and a matrix exponential for the
front-to-rear delay, with an explicit verdict on whether that solve is well conditioned.

What is shared with the evaluator: only the part state-space models (``exact.symmetric_parts`` /
``exact.full_model``: the car, the strut realisations, the outputs). Everything after that is written
here from the model's definition, without calling any of ``exact``'s variance functions:

* the road: each independent unit track is an Ornstein-Uhlenbeck state z' = -alpha z + beta w
  (``RoadSpec.ou_parameters``); the road channels of a part are u = mix @ z. For the symmetric split
  (a left/right-symmetric car) the symmetric part sees its single channel with weight (1 + rho) / 2 and
  the antisymmetric part with (1 - rho) / 2 (Var = w_s Var_s + w_a Var_a, so mix = [[sqrt(w)]]); the
  7-DOF model sees left/right channels u = [[s, d], [s, -d]] z with s = sqrt((1 + rho)/2),
  d = sqrt((1 - rho)/2);
* the augmented state xi = [z, x_F, x_R] (x_F: the car driven by the front road, x_R: the car driven by
  the undelayed rear road) with xi' = M xi + [beta I; 0; 0] w; its covariance S solves
  M S + S M' + Q = 0, Q = blockdiag(beta^2 I, 0, 0) (``scipy.linalg.solve_continuous_lyapunov``, after a
  diagonal balancing similarity, which changes nothing in the answer);
* y(t) = y_F(t) + y_R(t - tau): Var y = C_F S C_F' + C_R S C_R' + 2 C_F e^{M tau} S C_R'
  (``scipy.linalg.expm``), C_F = [D_F mix, C, 0], C_R = [D_R mix, 0, C].

"Well conditioned" (:attr:`Verdict.well_conditioned`; all of these, for every part with a non-zero
weight; the limits are the module constants):

1. every mode lambda of the part's A has Re lambda < -STABILITY_MARGIN |lambda| (damping ratio above
   1e-6: clear of the imaginary axis and of s = 0);
2. the (column-normalised) eigenvector matrix of the balanced A has a 2-norm condition number below
   EIGVEC_COND_LIMIT = 1e8 (no repeated / defective modes, no near-parallel eigenvectors);
3. the Lyapunov operator is well conditioned: ||A~||_2 / sep(A~) < LYAPUNOV_COND_LIMIT = 1e10, with
   sep = sigma_min(I (x) A~ + A~ (x) I) (A~ the balanced A; a slow, lightly damped mode next to a fast
   one makes it large: such a solve loses digits in any coordinates);
4. the Lyapunov residual ||M S + S M' + Q||_F / (2 ||M||_F ||S||_F + ||Q||_F) is below
   RESIDUAL_LIMIT = 1e-12 (the solver's answer is backward stable to rounding);
5. the answer does not depend on the coordinates: the same solve with the augmented state in reverse
   order and a non-power-of-two diagonal rescaling gives every variance to SPREAD_LIMIT = 1e-10
   relative (an a-posteriori estimate of the forward error);
6. the stiffness max|lambda| / min|lambda| of A is below STIFFNESS_LIMIT = 1e9 (a strut pole many
   decades above the car's modes, a numerically near-shorted port: README "Known defects" (4));
7. no cancellation: (C_F S C_F' + C_R S C_R' + 2 |C_F e^{M tau} S C_R'|) / Var y < CANCELLATION_LIMIT =
   1e4 for every output whose variance is not zero by symmetry.

Unstable / marginal (for the "never finite" property): a mode with Re lambda > +UNSTABLE_TOL |lambda|
(clearly growing), or with |Re lambda| <= MARGINAL_TOL max(|lambda|, 1 rad/s) (on the axis to rounding,
lambda = 0 included). Such a mode makes an output's stationary variance infinite when it is
controllable from the road and observable in that output: PBH tests in the balanced coordinates,
sigma_min([A - lambda I, B]) and sigma_min([A - lambda I; c_p]) above COUPLING_TOL relative (valid for
a Jordan block too). ``PartVerdict.diverging`` lists those outputs; a mode that is not controllable or
not observable anywhere is ``hidden_unstable`` (the LC loop of a shorted port: Y's unreduced
polynomials share the factor s^2 + 1/(L C); a body free to pivot about the front axle when the rear
strut is absent): the stationary variance of the outputs stays finite, and the property asserts
nothing about the outputs it does not reach. The reference solve itself is not defined there (inf).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

from suspbench.physics import exact
from suspbench.physics.metrics import METRICS

STABILITY_MARGIN = 1e-6
EIGVEC_COND_LIMIT = 1e8
RESIDUAL_LIMIT = 1e-12
STIFFNESS_LIMIT = 1e9
CANCELLATION_LIMIT = 1e4
LYAPUNOV_COND_LIMIT = 1e10
SPREAD_LIMIT = 1e-10
#: clearly unstable: Re lambda > UNSTABLE_TOL * |lambda|
UNSTABLE_TOL = 1e-9
#: marginal: |Re lambda| <= MARGINAL_TOL * max(|lambda|, 1 rad/s)
MARGINAL_TOL = 1e-13
#: a mode is coupled (controllable and observable) above this relative size
COUPLING_TOL = 1e-8


@dataclass
class PartVerdict:
    """Diagnostics of one part's reference solve."""

    name: str
    weight_zero: bool = False
    bad: bool = False  # the part model marks the member unrealisable
    unstable: bool = False  # a coupled mode clearly in the right half-plane
    marginal: bool = False  # a coupled mode on the imaginary axis (to rounding)
    hidden_unstable: bool = False  # an unstable or marginal mode, not coupled (or not clearly)
    diverging: set[str] = field(default_factory=set)  # outputs with an infinite variance (this part's names)
    min_damping: float = np.nan  # min over modes of -Re lambda / |lambda|
    eigvec_cond: float = np.nan
    residual: float = np.nan
    stiffness: float = np.nan
    cancellation: float = np.nan
    lyapunov_cond: float = np.nan
    spread: float = np.nan
    reasons: list[str] = field(default_factory=list)


@dataclass
class Verdict:
    parts: list[PartVerdict]

    @property
    def unstable(self) -> bool:
        return any(p.unstable for p in self.parts if not p.weight_zero)

    @property
    def marginal(self) -> bool:
        return any(p.marginal for p in self.parts if not p.weight_zero)

    @property
    def bad(self) -> bool:
        return any(p.bad for p in self.parts)

    @property
    def well_conditioned(self) -> bool:
        return all(not p.reasons for p in self.parts if not p.weight_zero)

    def __str__(self) -> str:
        out = []
        for p in self.parts:
            out.append(
                f"{p.name}: bad={p.bad} unstable={p.unstable} marginal={p.marginal} "
                f"hidden_unstable={p.hidden_unstable} "
                f"min_damping={p.min_damping:.3g} eigvec_cond={p.eigvec_cond:.3g} residual={p.residual:.3g} "
                f"stiffness={p.stiffness:.3g} lyapunov_cond={p.lyapunov_cond:.3g} "
                f"cancellation={p.cancellation:.3g} "
                f"spread={p.spread:.3g} diverging={sorted(p.diverging)} reasons={p.reasons}"
            )
        return "; ".join(out)


def _take(part: exact.PartModel, i: int):
    return part.A[i], part.BF[i], part.BR[i], part.C[i], part.DF[i], part.DR[i], bool(part.bad[i])


def _pbh(Ab: np.ndarray, lam: complex, other: np.ndarray, side: str) -> float:
    """PBH distance of mode ``lam``: sigma_min([A - lam I, B]) (``side="b"``) or of [A - lam I; c]
    (``side="c"``), relative to the norm of the stacked matrix; ~0 for an uncontrollable /
    unobservable mode (exactly so for a Jordan block too: no eigenvectors needed)."""
    n = Ab.shape[0]
    shifted = Ab - lam * np.eye(n)
    stacked = np.hstack([shifted, other]) if side == "b" else np.vstack([shifted, other])
    sv = np.linalg.svd(stacked, compute_uv=False)
    top = np.linalg.norm(np.hstack([Ab, other]) if side == "b" else np.vstack([Ab, other]), 2)
    return float(sv[-1] / top) if top > 0 else 0.0


def _solve(M, Q, CF, CR, tau, order, factors):
    """The variances (p,) and the relative residual of one Lyapunov solve in the coordinates
    xi~ = diag(1/d) P xi (P the permutation ``order``, d = balancing x ``factors``)."""
    Mp = M[np.ix_(order, order)]
    Qp = Q[np.ix_(order, order)]
    Mb, (t, _) = linalg.matrix_balance(Mp, permute=False, separate=True)
    t = t * factors
    Mb = Mp * t[None, :] / t[:, None]  # T^-1 M T with T = diag(t)
    Qb = Qp / t[:, None] / t[None, :]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        Sb = linalg.solve_continuous_lyapunov(Mb, -Qb)
    Sb = 0.5 * (Sb + Sb.T)
    res = Mb @ Sb + Sb @ Mb.T + Qb
    denom = 2 * np.linalg.norm(Mb) * np.linalg.norm(Sb) + np.linalg.norm(Qb)
    residual = float(np.linalg.norm(res) / denom) if denom > 0 else 0.0
    cf, cr = CF[:, order] * t, CR[:, order] * t
    lag = linalg.expm(Mb * tau) @ Sb
    front = np.einsum("pi,ij,pj->p", cf, Sb, cf)
    rear = np.einsum("pi,ij,pj->p", cr, Sb, cr)
    cross = np.einsum("pi,ij,pj->p", cf, lag, cr)
    return front + rear + 2.0 * cross, front + rear + 2.0 * np.abs(cross), residual


def part_reference(
    part: exact.PartModel, i: int, alpha: float, beta: float, mix: np.ndarray, tau: float, name: str = "part"
) -> tuple[np.ndarray, PartVerdict]:
    """Variances (p,) of member ``i`` of ``part`` for road channels u = mix @ z (z independent OU tracks),
    and the verdict on the solve. NaN for an unrealisable member, inf for an unstable or marginal one."""
    A, BF, BR, C, DF, DR, bad = _take(part, i)
    verdict = PartVerdict(name)
    p = C.shape[0]
    if bad or not (np.all(np.isfinite(A)) and np.all(np.isfinite(BF)) and np.all(np.isfinite(BR))):
        verdict.bad = True
        verdict.diverging = set(part.outputs)
        verdict.reasons.append("unrealisable")
        return np.full(p, np.nan), verdict
    n = A.shape[0]
    m = mix.shape[1]
    Ab, (sa, _) = linalg.matrix_balance(A, permute=False, separate=True)
    lam, vec = np.linalg.eig(Ab)
    mag = np.abs(lam)
    growing = lam.real > UNSTABLE_TOL * mag
    on_axis = np.abs(lam.real) <= MARGINAL_TOL * np.maximum(mag, 1.0)
    not_stable = growing | on_axis | (lam.real >= 0)
    if np.any(not_stable):
        # which outputs diverge: a mode controllable from the road and observable in that output (PBH
        # tests in the balanced coordinates: B~ = T^-1 B, C~ = C T)
        bb = np.hstack([BF, BR]) / sa[:, None]
        cc = C * sa[None, :]
        for k in np.flatnonzero(not_stable):
            if _pbh(Ab, lam[k], bb, "b") <= COUPLING_TOL:
                verdict.hidden_unstable = True
                continue
            seen = False
            for j, out in enumerate(part.outputs):
                if _pbh(Ab, lam[k], cc[j : j + 1], "c") > COUPLING_TOL:
                    verdict.diverging.add(out)
                    seen = True
                    verdict.unstable |= bool(growing[k])
                    verdict.marginal |= bool(on_axis[k])
            verdict.hidden_unstable |= not seen
        verdict.reasons.append("not stable")
        return np.full(p, np.inf), verdict
    with np.errstate(divide="ignore", invalid="ignore"):
        damping = np.where(mag > 0, -lam.real / mag, -np.inf)
    verdict.min_damping = float(np.min(damping)) if n else np.inf
    if verdict.min_damping <= STABILITY_MARGIN:
        verdict.reasons.append("near the imaginary axis")
    vn = vec / np.linalg.norm(vec, axis=0, keepdims=True)
    sv = np.linalg.svd(vn, compute_uv=False)
    verdict.eigvec_cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else np.inf
    if not verdict.eigvec_cond < EIGVEC_COND_LIMIT:
        verdict.reasons.append("eigenvectors ill-conditioned (repeated / defective modes)")
    verdict.stiffness = float(mag.max() / mag.min()) if n else 1.0
    if not verdict.stiffness < STIFFNESS_LIMIT:
        verdict.reasons.append("stiff (modes spanning more than 9 decades)")
    if n:
        kron = np.kron(np.eye(n), Ab) + np.kron(Ab, np.eye(n))
        sep = np.linalg.svd(kron, compute_uv=False)[-1]
        verdict.lyapunov_cond = float(np.linalg.norm(Ab, 2) / sep) if sep > 0 else np.inf
    else:
        verdict.lyapunov_cond = 1.0
    if not verdict.lyapunov_cond < LYAPUNOV_COND_LIMIT:
        verdict.reasons.append("Lyapunov operator ill-conditioned")

    # augmented system [z (m), x_F (n), x_R (n)]
    bf, br = BF @ mix, BR @ mix
    df, dr = DF @ mix, DR @ mix
    na = m + 2 * n
    M = np.zeros((na, na))
    M[:m, :m] = -alpha * np.eye(m)
    M[m : m + n, :m] = bf
    M[m : m + n, m : m + n] = A
    M[m + n :, :m] = br
    M[m + n :, m + n :] = A
    Q = np.zeros((na, na))
    Q[:m, :m] = beta**2 * np.eye(m)
    CF = np.hstack([df, C, np.zeros_like(C)])
    CR = np.hstack([dr, np.zeros_like(C), C])
    var, absolute, verdict.residual = _solve(M, Q, CF, CR, tau, np.arange(na), np.ones(na))
    # the same solve in other coordinates (reversed state order, non-power-of-two diagonal scaling):
    # the spread of the two answers estimates the forward error
    factors = 1.3 ** ((np.arange(na) % 5) - 2.0)
    var2, _, res2 = _solve(M, Q, CF, CR, tau, np.arange(na)[::-1], factors)
    verdict.residual = max(verdict.residual, res2)
    if not verdict.residual < RESIDUAL_LIMIT:
        verdict.reasons.append("Lyapunov residual")
    scale = np.max(absolute) if absolute.size else 0.0
    live = absolute > 1e-20 * scale  # an output that is zero by symmetry is not a cancellation
    with np.errstate(divide="ignore", invalid="ignore"):
        canc = np.where(live, absolute / np.abs(var), 1.0)
        spread = np.where(live, np.abs(var - var2) / np.abs(var), 0.0)
    verdict.cancellation = float(np.max(canc)) if canc.size else 1.0
    verdict.spread = float(np.max(spread)) if spread.size else 0.0
    if not verdict.cancellation < CANCELLATION_LIMIT:
        verdict.reasons.append("cancellation in the variance")
    if not verdict.spread < SPREAD_LIMIT:
        verdict.reasons.append("the answer depends on the coordinates")
    if not np.all(np.isfinite(var)):
        verdict.reasons.append("non-finite reference")
    return var, verdict


def reference_variances(car, road, params=None) -> tuple[dict[str, np.ndarray], list[Verdict]]:
    """Variances of the 11 outputs (metric -> (B,)) and one :class:`Verdict` per member, each member
    solved alone (its part models built from its own parameters only: no batch padding)."""
    alpha, beta = road.ou_parameters()
    rho = float(road.coherence)
    tau = float(road.delay)
    if params is None:
        members = [None]
    else:
        cols = {k: np.atleast_1d(np.asarray(v, dtype=float)).reshape(-1) for k, v in params.items()}
        bsz = max(len(v) for v in cols.values())
        members = [{k: (v[i : i + 1] if len(v) > 1 else v) for k, v in cols.items()} for i in range(bsz)]
    out = {name: np.zeros(len(members)) for name in METRICS}
    verdicts = []
    for i, prm in enumerate(members):
        parts = []
        if car.symmetric:
            sym, anti = exact.symmetric_parts(car, prm)
            var_i: dict[str, float] = {}
            for part, w, nm in (
                (sym, 0.5 * (1.0 + rho), "symmetric"),
                (anti, 0.5 * (1.0 - rho), "antisymmetric"),
            ):
                var, v = part_reference(part, 0, alpha, beta, np.array([[np.sqrt(w)]]), tau, nm)
                if w == 0.0:
                    v.weight_zero = True
                    var = np.where(v.bad, np.nan, 0.0) * np.ones_like(var)
                parts.append(v)
                for j, name in enumerate(part.outputs):
                    var_i[name] = var_i.get(name, 0.0) + var[j]
            var_i.setdefault("roll_acc", 0.0)
            for side in ("f", "r"):
                for kind in ("sws", "dtl"):
                    var_i[f"{kind}_r{side}"] = var_i[f"{kind}_l{side}"]
        else:
            full = exact.full_model(car, prm)
            s, d = np.sqrt(0.5 * (1.0 + rho)), np.sqrt(0.5 * (1.0 - rho))
            var, v = part_reference(full, 0, alpha, beta, np.array([[s, d], [s, -d]]), tau, "full")
            parts.append(v)
            var_i = {name: var[j] for j, name in enumerate(full.outputs)}
        for name in METRICS:
            out[name][i] = var_i[name]
        verdicts.append(Verdict(parts))
    return out, verdicts


def reference_rms(car, road, params=None) -> tuple[dict[str, np.ndarray], list[Verdict]]:
    """:func:`reference_variances` as RMS (a negative variance stays NaN: never clipped to 0)."""
    var, verdicts = reference_variances(car, road, params)
    with np.errstate(invalid="ignore"):
        return {k: np.where(v >= 0, np.sqrt(np.abs(v)), np.nan) for k, v in var.items()}, verdicts


def conditioning_tol(car, params=None, floor: float = 1e-9) -> float:
    """The relative precision to expect of any evaluator on this car: ``floor`` plus 100 eps times the
    spread of its modes (max |lambda| / min |lambda|). A strut pole at 1e8 rad/s next to the car's 7 rad/s
    modes perturbs the slow modes' eigenvalues by ~eps |lambda|_max, so two correct routes differ by that
    much (measured: 2.4e-8 at a spread of 4.7e7, committed network bound 0e834ba76737)."""
    lam = np.abs(exact.modes(car, params)[0])
    lam = lam[np.isfinite(lam) & (lam > 0)]
    if not lam.size:
        return floor
    return floor + 100 * np.finfo(float).eps * float(lam.max() / lam.min())

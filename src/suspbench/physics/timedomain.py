"""The ``time`` evaluator: a state-space model of the 7-DOF car, simulated with exact discretisation.

State space
-----------
Generalised coordinates q = [z, theta (roll), phi (pitch), Z_lf, Z_rf, Z_lr, Z_rr].  Corner i's attachment
point moves as Z_i0 = z + a_i . (theta, phi) (lever arms from :meth:`VehicleParams.lever`, paper Eq. 4), and
its relative displacement is x_i = Z_i - Z_i0 = e_i . q.  The strut force F_i = Y_i(s) x_i' acts -F_i on the
wheel and +F_i (with its lever arms) on the body, i.e. the generalised force is -e_i F_i (Eqs. 1-6).

Each strut admittance Y(s) (force / relative velocity, from ``StrutModel.rational``) is split exactly as

    Y(s) = q1 s + q0 + r / s + R(s) / D'(s),      R / D' strictly proper, D'(0) != 0,

by polynomial division and extraction of the simple pole at s = 0: q1 (inerter-like) joins the mass matrix,
q0 the damping, r (parallel springs) the stiffness, and R/D' becomes filter states driven by the relative
velocity (a balanced controllable-canonical realisation).  The tyre adds K_t (Q_i - Z_i) on wheel i.  With
x = [q, q', xi]:

    M q'' + C q' + K q + sum_i e_i c_i xi_i = K_t G Q,      xi_i' = A_i xi_i + b_i e_i . q'.

Outputs (paper metrics, order of :data:`METRICS`): body_acc = z'', roll_acc = theta'', pitch_acc = phi''
(the acceleration rows of A, B), sws_i = e_i . q, dtl_i = K_t (Q_i - Z_i).

Simulation
----------
:func:`simulate` discretises exactly.  ``hold="foh"`` (default) is exact for a road that is linear between
its samples; ``"zoh"`` holds each sample (at 5 ms it inflates the tyre-load RMS by several %).  The
recursion x_{k+1} = Ad x_k + Bd u_k runs per eigen-mode of Ad (:mod:`suspbench.physics.recursion`, one
conjugate of each complex pair), falling back to a plain recursion if Ad's eigenvectors are ill-conditioned.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

from suspbench.physics.metrics import CORNERS, METRICS
from suspbench.physics.metrics import p2p as _p2p
from suspbench.physics.metrics import rms as _rms

INPUTS: tuple[str, ...] = ("q_lf", "q_rf", "q_lr", "q_rr")
COORDS: tuple[str, ...] = ("z", "theta", "phi", "Z_lf", "Z_rf", "Z_lr", "Z_rr")

#: Condition number of Ad's eigenvector matrix above which simulate() uses the plain recursion.
MODAL_COND_LIMIT = 1e8


@dataclass(frozen=True)
class StateSpace:
    """x' = A x + B u, y = C x + D u; u = road displacement (m) at lf rf lr rr, y = :data:`METRICS`."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    outputs: tuple[str, ...] = METRICS
    inputs: tuple[str, ...] = INPUTS
    states: tuple[str, ...] = field(default=())

    @property
    def n_states(self) -> int:
        return self.A.shape[0]


@dataclass(frozen=True)
class StrutSplit:
    """Y(s) = q1 s + q0 + r/s + num(s)/den(s), ``den`` monic with den(0) != 0, deg num < deg den."""

    q1: float
    q0: float
    r: float
    num: np.ndarray
    den: np.ndarray

    @property
    def order(self) -> int:
        return len(self.den) - 1

    def __call__(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = self.q1 * s + self.q0 + self.r / s
            if self.order:
                out = out + np.polyval(self.num, s) / np.polyval(self.den, s)
        return out


def _trim(c, tol: float = 0.0) -> np.ndarray:
    c = np.atleast_1d(np.asarray(c, dtype=float)).ravel()
    if c.size == 0:
        return np.array([0.0])
    big = np.max(np.abs(c))
    nz = np.flatnonzero(np.abs(c) > tol * big)
    return c[nz[0] :] if nz.size else np.array([0.0])


def split_admittance(num, den, ztol: float = 1e-12) -> StrutSplit:
    """Split the rational Y = num/den into inerter, damper, spring and a strictly proper filter (exact).

    A trailing coefficient below ``ztol`` times the polynomial's largest is treated as an exact zero
    (a pole or zero at s = 0).  Raises ValueError for |Y| growing faster than s or a multiple pole at 0.
    """
    num = _trim(num)
    den = _trim(den)
    if not np.any(den):
        raise ValueError("strut admittance has a zero denominator")
    if not np.any(num):
        return StrutSplit(0.0, 0.0, 0.0, np.array([0.0]), np.array([1.0]))
    num, den = num.copy(), den.copy()
    for p in (num, den):
        if p.size > 1 and abs(p[-1]) <= ztol * np.max(np.abs(p)):
            p[-1] = 0.0
    # cancel common powers of s
    while num.size > 1 and den.size > 1 and num[-1] == 0.0 and den[-1] == 0.0:
        num, den = num[:-1], den[:-1]
    scale = den[0]
    num, den = num / scale, den / scale
    nd = den.size - 1
    if num.size - den.size > 1:
        raise ValueError(
            "strut admittance grows faster than s (not realisable with masses, dampers, springs)"
        )
    if num.size >= den.size:
        quo, rem = np.polydiv(num, den)
    else:
        quo, rem = np.array([0.0]), num
    quo = _pad(quo, 2)
    q1, q0 = float(quo[-2]), float(quo[-1])
    if nd == 0:
        return StrutSplit(q1, q0, 0.0, np.array([0.0]), np.array([1.0]))
    rem = _pad(rem, nd)  # degree <= nd - 1
    r = 0.0
    if den[-1] == 0.0:  # Y has a pole at s = 0: den = s dp
        dp = den[:-1]
        if dp.size > 1 and dp[-1] == 0.0:
            raise ValueError("strut admittance has a multiple pole at s = 0")
        r = float(rem[-1] / dp[-1])
        if dp.size == 1:
            return StrutSplit(q1, q0, r, np.array([0.0]), np.array([1.0]))
        diff = rem - r * dp  # rem/(s dp) - r/s = diff/(s dp), diff(0) = 0
        filt_num, filt_den = diff[:-1], dp
    else:
        filt_num, filt_den = rem, den
    if not np.any(filt_num):
        return StrutSplit(q1, q0, r, np.array([0.0]), np.array([1.0]))
    lead = filt_den[0]
    return StrutSplit(q1, q0, r, filt_num / lead, filt_den / lead)


def _pad(c: np.ndarray, n: int) -> np.ndarray:
    """The last ``n`` coefficients of ``c``, left-padded with zeros (c must not be longer in substance)."""
    c = np.asarray(c, dtype=float)
    if c.size >= n:
        return c[c.size - n :].copy()
    return np.concatenate([np.zeros(n - c.size), c])


def _filter_realisation(sp: StrutSplit) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Af, bf, cf) with cf (sI - Af)^-1 bf = num/den: controllable canonical form, diagonally balanced."""
    n = sp.order
    if n == 0:
        return np.zeros((0, 0)), np.zeros(0), np.zeros(0)
    a = np.zeros((n, n))
    a[0, :] = -sp.den[1:]
    if n > 1:
        a[1:, :-1] = np.eye(n - 1)
    b = np.zeros(n)
    b[0] = 1.0
    c = np.asarray(sp.num, dtype=float).copy()
    ab, (sc, _) = linalg.matrix_balance(a, permute=False, separate=True)
    return ab, b / sc, c * sc


def _lever(vehicle, corner: str) -> tuple[float, float]:
    if hasattr(vehicle, "lever"):
        return tuple(vehicle.lever(corner))
    side = -0.5 * vehicle.track if corner[0] == "l" else 0.5 * vehicle.track
    axle = -vehicle.l1 if corner[1] == "f" else vehicle.l2
    return side, axle


def _unsprung(vehicle, corner: str) -> float:
    return vehicle.mu_f if corner[1] == "f" else vehicle.mu_r


def relative_vectors(vehicle) -> np.ndarray:
    """(4, 7) rows e_i with x_i = Z_i - Z_i0 = e_i . q."""
    e = np.zeros((4, 7))
    for i, c in enumerate(CORNERS):
        side, axle = _lever(vehicle, c)
        e[i, 0:3] = (-1.0, -side, -axle)
        e[i, 3 + i] = 1.0
    return e


def strut_splits(car, params: Mapping[str, float] | None = None) -> dict[str, StrutSplit]:
    """The split admittance of each corner's strut (computed once per distinct strut object)."""
    out: dict[str, StrutSplit] = {}
    seen: dict[int, StrutSplit] = {}
    for c in CORNERS:
        strut = car.struts[c]
        if id(strut) not in seen:
            rat = strut.rational(params)
            seen[id(strut)] = split_admittance(rat.num, rat.den)
        out[c] = seen[id(strut)]
    return out


def state_space(car, params: Mapping[str, float] | None = None) -> StateSpace:
    """The car's state-space model from road displacement (lf rf lr rr) to the eleven :data:`METRICS`."""
    veh = car.vehicle
    splits = strut_splits(car, params)
    e = relative_vectors(veh)
    kt = float(veh.kt)
    mass = np.diag([veh.ms, veh.Ix, veh.Iy] + [_unsprung(veh, c) for c in CORNERS]).astype(float)
    damp = np.zeros((7, 7))
    stiff = np.zeros((7, 7))
    stiff[3:, 3:] = kt * np.eye(4)
    g = np.zeros((7, 4))
    g[3:, :] = kt * np.eye(4)
    filt = [_filter_realisation(splits[c]) for c in CORNERS]
    nf = sum(f[0].shape[0] for f in filt)
    n = 14 + nf
    cpl = np.zeros((7, nf))  # generalised force = -cpl @ xi
    af = np.zeros((nf, nf))
    bf = np.zeros((nf, 7))  # xi' = af xi + bf q'
    states = list(COORDS) + [f"d{x}" for x in COORDS]
    j = 0
    for i, c in enumerate(CORNERS):
        sp = splits[c]
        ee = np.outer(e[i], e[i])
        mass += sp.q1 * ee
        damp += sp.q0 * ee
        stiff += sp.r * ee
        a_i, b_i, c_i = filt[i]
        m = a_i.shape[0]
        if m:
            af[j : j + m, j : j + m] = a_i
            bf[j : j + m, :] = np.outer(b_i, e[i])
            cpl[:, j : j + m] = np.outer(e[i], c_i)
            states += [f"xi_{c}_{k}" for k in range(m)]
            j += m
    minv = linalg.inv(mass)
    A = np.zeros((n, n))
    A[0:7, 7:14] = np.eye(7)
    A[7:14, 0:7] = -minv @ stiff
    A[7:14, 7:14] = -minv @ damp
    A[7:14, 14:] = -minv @ cpl
    A[14:, 7:14] = bf
    A[14:, 14:] = af
    B = np.zeros((n, 4))
    B[7:14, :] = minv @ g
    C = np.zeros((len(METRICS), n))
    D = np.zeros((len(METRICS), 4))
    C[0:3] = A[7:10]
    D[0:3] = B[7:10]
    C[3:7, 0:7] = e
    C[7:11, 3:7] = -kt * np.eye(4)
    D[7:11, :] = kt * np.eye(4)
    return StateSpace(A, B, C, D, METRICS, INPUTS, tuple(states))


def frequency_response(ss: StateSpace, f) -> np.ndarray:
    """H(j 2 pi f) = C (jwI - A)^-1 B + D, shape (F, n_outputs, n_inputs)."""
    f = np.atleast_1d(np.asarray(f, dtype=float))
    a, b, c = _balanced(ss)
    n = a.shape[0]
    s = 2j * np.pi * f
    mats = s[:, None, None] * np.eye(n)[None] - a[None]
    x = np.linalg.solve(mats, np.broadcast_to(b.astype(complex), (f.size, *b.shape)))
    return np.einsum("ij,fjk->fik", c, x) + ss.D[None]


def _balanced(ss: StateSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Diagonal similarity balancing of (A, B, C) (same transfer function, better conditioning)."""
    ab, (sc, _) = linalg.matrix_balance(ss.A, permute=False, separate=True)
    return ab, ss.B / sc[:, None], ss.C * sc[None, :]


# ---------------------------------------------------------------------------------------------- simulate
@dataclass(frozen=True)
class DiscreteModel:
    """x~_{k+1} = Ad x~_k + Bd u_k, y_k = Cd x~_k + Dd u_k, with x_k = x~_k + G1 u_k (G1 = 0 for zoh)."""

    Ad: np.ndarray
    Bd: np.ndarray
    Cd: np.ndarray
    Dd: np.ndarray
    G1: np.ndarray
    dt: float
    hold: str


def discretise(ss: StateSpace, dt: float, hold: str = "foh") -> DiscreteModel:
    """Exact discretisation for a piecewise-linear (``foh``) or piecewise-constant (``zoh``) input."""
    if hold not in ("foh", "zoh"):
        raise ValueError(f"hold must be 'foh' or 'zoh', got {hold!r}")
    if not dt > 0:
        raise ValueError(f"dt must be > 0, got {dt!r}")
    a, b, c = _balanced(ss)
    n, m = b.shape
    em = np.zeros((n + 2 * m, n + 2 * m))
    em[:n, :n] = a * dt
    em[:n, n : n + m] = b * dt
    em[n : n + m, n + m :] = np.eye(m)
    ex = linalg.expm(em)
    phi, g0, g1 = ex[:n, :n], ex[:n, n : n + m], ex[:n, n + m :]
    if hold == "zoh":
        return DiscreteModel(phi, g0, c, ss.D.copy(), np.zeros((n, m)), dt, hold)
    return DiscreteModel(phi, g0 - g1 + phi @ g1, c, ss.D + c @ g1, g1, dt, hold)


def _static_state(ss: StateSpace, u0: np.ndarray) -> np.ndarray:
    """Balanced-coordinate state at rest for the constant input u0 (A x + B u0 = 0)."""
    a, b, _ = _balanced(ss)
    rhs = -b @ u0
    try:
        x = linalg.solve(a, rhs)
        if np.all(np.isfinite(x)):
            return x
    except (linalg.LinAlgError, ValueError):
        pass
    return linalg.lstsq(a, rhs)[0]


def simulate(ss: StateSpace, q, dt: float, hold: str = "foh", x0="static") -> np.ndarray:
    """Outputs (n_outputs, N) for road samples ``q`` (4, N) at spacing ``dt``.

    ``x0``: ``"static"`` (at rest for the first road sample; default), ``"zero"``, or a state vector
    in the coordinates of ``ss``.
    """
    dm = discretise(ss, dt, hold)
    return simulate_discrete(ss, dm, q, x0)


def simulate_discrete(ss: StateSpace, dm: DiscreteModel, q, x0="static") -> np.ndarray:
    """:func:`simulate` with a precomputed :class:`DiscreteModel` (reuse it across many roads)."""
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[0] != dm.Bd.shape[1]:
        raise ValueError(f"road input must have shape ({dm.Bd.shape[1]}, N), got {q.shape}")
    nsteps = q.shape[1]
    n = dm.Ad.shape[0]
    if nsteps == 0:
        return np.zeros((dm.Cd.shape[0], 0))
    if isinstance(x0, str):
        if x0 == "static":
            xb = _static_state(ss, q[:, 0])
        elif x0 == "zero":
            xb = np.zeros(n)
        else:
            raise ValueError(f"x0 must be 'static', 'zero' or a state vector, got {x0!r}")
    else:
        _, (sc, _) = linalg.matrix_balance(ss.A, permute=False, separate=True)
        xb = np.asarray(x0, dtype=float) / sc
    xt0 = xb - dm.G1 @ q[:, 0]
    y = _wide_matmul(dm.Dd, q)
    lam, vec = np.linalg.eig(dm.Ad)
    cond = np.linalg.cond(vec) if n else 1.0
    if np.isfinite(cond) and cond < MODAL_COND_LIMIT:
        y += _modal_run(dm, lam, vec, q, xt0)
    else:
        y += _plain_run(dm, q, xt0)
    return y


def _modal_run(dm: DiscreteModel, lam, vec, q, xt0) -> np.ndarray:
    """Run each eigen-mode of Ad as a first-order recursion (:func:`suspbench.physics.recursion.first_order`);
    one conjugate per complex pair.

    The modal sequences are stacked as real rows [real modes, Re(complex), Im(complex)] so the outputs
    are one real matrix product.
    """
    from suspbench.physics.recursion import first_order

    vinv = np.linalg.inv(vec)
    gin = vinv @ dm.Bd  # (n, m) modal input matrix
    w0 = vinv @ xt0
    cv = dm.Cd @ vec  # (p, n) modal output matrix
    real = np.flatnonzero(lam.imag == 0.0)  # LAPACK returns real eigenvalues with exactly zero imag
    cplx = np.flatnonzero(lam.imag > 0.0)  # one of each conjugate pair: 2 Re(.) of its contribution
    nr, nc = real.size, cplx.size
    # LAPACK's eigenvectors of real eigenvalues are real, so those rows are real up to rounding
    gmat = np.concatenate([gin[real].real, gin[cplx].real, gin[cplx].imag])
    drive = _wide_matmul(gmat, q)  # (nr + 2 nc, N)
    w = np.empty_like(drive)
    for r, j in enumerate(real):
        lr, wj = lam[j].real, w0[j].real
        if abs(lr) < 1e-14:  # a very fast mode: w_{k+1} = drive_k
            w[r, 0] = wj
            w[r, 1:] = drive[r, :-1]
        else:
            w[r] = first_order(lr, drive[r], wj)
    for r, j in enumerate(cplx):
        d = drive[nr + r] + 1j * drive[nr + nc + r]
        wc = first_order(complex(lam[j]), d, complex(w0[j]))
        w[nr + r] = wc.real
        w[nr + nc + r] = wc.imag
    cc = 2.0 * cv[:, cplx]
    cmat = np.concatenate([cv[:, real].real, cc.real, -cc.imag], axis=1)
    return _wide_matmul(cmat, w)


def _wide_matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b for a small ``a`` and a long ``b`` (k, N), in column blocks.

    Block-wise products stay below OpenBLAS's multithreading threshold; a threaded GEMM of these thin
    shapes is ~10x slower than single-threaded ones on a loaded machine.
    """
    out = np.empty((a.shape[0], b.shape[1]), dtype=np.result_type(a, b))
    step = max(256, 200_000 // max(1, a.shape[0] * a.shape[1]))  # OpenBLAS threads above M N K = 262144
    if step >= b.shape[1]:
        return np.matmul(a, b, out=out)
    for s in range(0, b.shape[1], step):
        np.matmul(a, b[:, s : s + step], out=out[:, s : s + step])
    return out


def _plain_run(dm: DiscreteModel, q, xt0) -> np.ndarray:
    nsteps = q.shape[1]
    bu = dm.Bd @ q
    xs = np.empty((dm.Ad.shape[0], nsteps))
    x = xt0.copy()
    ad = dm.Ad
    for k in range(nsteps):
        xs[:, k] = x
        x = ad @ x + bu[:, k]
    return _wide_matmul(dm.Cd, xs)


# ---------------------------------------------------------------------------------------------- evaluators
def road_record(road, duration: float, dt: float, seed=0, discard: float = 0.0) -> tuple[np.ndarray, int]:
    """The seeded road (4, N) for ``discard + duration`` seconds, and the number of samples to discard."""
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    n_skip = int(round(discard / dt))
    n_keep = max(1, int(round(duration / dt)))
    q = road.generate((n_skip + n_keep) * dt, dt, rng)
    return q, n_skip


def random_rms(
    car,
    road,
    duration: float = 10.0,
    dt: float = 5e-3,
    seed=0,
    params: Mapping[str, float] | None = None,
    discard: float = 2.0,
    hold: str = "foh",
    solver: str = "discrete",
    rtol: float = 1e-6,
    atol: float = 1e-9,
    metrics=None,
) -> dict[str, float]:
    """RMS of each metric over ``duration`` s of a seeded random road, after ``discard`` s of warm-up.

    The state starts at rest for the first road sample; the warm-up removes the remaining transient.
    ``solver="discrete"`` runs the exact discretisation (:func:`simulate`, with ``hold``); a
    ``scipy.integrate.solve_ivp`` method name (``"RK45"``, ``"LSODA"``, ...) integrates the same model
    with that general ODE solver instead (``rtol``, ``atol``), see :func:`solve_ivp_rms`.

    ``metrics``: on-request metrics to add (:data:`~suspbench.physics.metrics.EXTRA_METRICS`, e.g.
    ``body_acc_wk``): the simulated output they weight is filtered over the whole record, warm-up
    included, by :func:`suspbench.physics.weighting.filter_signal` (from rest, at the sampling rate
    1/``dt``), and the RMS taken after ``discard`` like the others. The filter's discretisation (bilinear)
    puts |W| at f where the analogue weighting has it at (1/(pi dt)) tan(pi f dt): within 0.3 % of it up
    to 10 Hz at dt = 5 ms. Default: none.
    """
    from suspbench.physics.metrics import WEIGHTED, extra_metrics

    extra = extra_metrics(metrics)
    ss = state_space(car, params)
    q, n_skip = road_record(road, duration, dt, seed, discard)
    if solver == "discrete":
        y = simulate(ss, q, dt, hold=hold)
    else:
        y = _solve_ivp_outputs(ss, q, dt, solver, rtol, atol)
    out = {m: float(v) for m, v in zip(ss.outputs, _rms(y[:, n_skip:], axis=1), strict=True)}
    if extra:
        from suspbench.physics import weighting

        for name in extra:
            base, w = WEIGHTED[name]
            yw = weighting.filter_signal(w, y[ss.outputs.index(base)], 1.0 / dt)
            out[name] = float(_rms(yw[n_skip:]))
    return out


def solve_ivp_rms(car, road, method: str = "RK45", **run) -> dict[str, float]:
    """Baseline: :func:`random_rms` (same model, road and ``run`` keywords) by ``scipy.integrate.solve_ivp``.

    The road is linearly interpolated between its samples (as with ``hold="foh"``), the state starts at
    rest for the first road sample, outputs are taken at the sample times.  This is how a general ODE
    solver (the paper's Simulink-style time-domain method) does it; it is slow because the network's
    fast poles make RK45 take tiny steps.
    """
    return random_rms(car, road, solver=method, **run)


def _solve_ivp_outputs(ss: StateSpace, q: np.ndarray, dt: float, method: str, rtol: float, atol: float):
    """The outputs (n_out, N) at the road's sample times, integrated by ``solve_ivp`` from rest."""
    from scipy.integrate import solve_ivp

    nsteps = q.shape[1]
    a, b, c = ss.A, ss.B, ss.C  # physical coordinates, so that atol means metres and m/s
    last = nsteps - 2

    def rhs(t, x):
        pos = t / dt
        k = min(max(int(pos), 0), last)
        w = pos - k
        u = q[:, k] * (1.0 - w) + q[:, k + 1] * w
        return a @ x + b @ u

    t_eval = np.arange(nsteps) * dt
    _, (sc, _) = linalg.matrix_balance(ss.A, permute=False, separate=True)
    x0 = _static_state(ss, q[:, 0]) * sc  # balanced -> physical coordinates
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), x0, method=method, t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return c @ sol.y + ss.D @ q


def pulse_response(
    car, pulse, dt: float = 1e-3, params: Mapping[str, float] | None = None, hold: str = "foh"
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Time histories of the metrics over a pulse (t from 0 to ``pulse.duration``)."""
    ss = state_space(car, params)
    t = np.arange(int(round(pulse.duration / dt)) + 1) * dt
    y = simulate(ss, pulse.profile(t), dt, hold=hold)
    return t, {m: y[i] for i, m in enumerate(ss.outputs)}


def pulse_p2p(
    car, pulse, dt: float = 1e-3, params: Mapping[str, float] | None = None, hold: str = "foh"
) -> dict[str, float]:
    """Peak-to-peak of each metric over the pulse."""
    _, ys = pulse_response(car, pulse, dt, params, hold)
    return {m: float(_p2p(v)) for m, v in ys.items()}


__all__ = [
    "COORDS",
    "INPUTS",
    "DiscreteModel",
    "StateSpace",
    "StrutSplit",
    "discretise",
    "frequency_response",
    "pulse_p2p",
    "pulse_response",
    "random_rms",
    "relative_vectors",
    "simulate",
    "solve_ivp_rms",
    "split_admittance",
    "state_space",
    "strut_splits",
]

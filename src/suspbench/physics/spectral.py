"""Exact stationary RMS of the 11 outputs on a random road, in the frequency domain.

For a stationary road with one-sided temporal PSD G(f) per track, left/right cross-spectral
coefficient rho (S_LR = rho G) and front-to-rear delay tau, an output y with responses H_L, H_R to the
left and right *tracks* (front wheel plus the rear wheel delayed by e^{-j w tau}) has

    S_y(f) = G(f) [ |H_L|^2 + |H_R|^2 + 2 rho Re(H_L conj(H_R)) ]
           = G(f) [ (1 + rho)/2 |H_s|^2 + (1 - rho)/2 |H_a|^2 ],

with H_s = H_L + H_R (both tracks equal) and H_a = H_L - H_R (opposite). RMS = sqrt(int S_y df).

Two solvers:

* ``track_frf`` (fast path, left/right-symmetric car): the wheels are eliminated per corner
  (Schur complement), the symmetric input drives heave + pitch (2x2, closed form), the antisymmetric
  input drives roll (1x1). Exact.
* ``wheel_frf`` (general): the full 7-DOF dynamic-stiffness solve per frequency with the four wheel
  inputs; needed for asymmetric cars, and the cross-check of the fast path.

Everything is vectorised over a batch of parameter sets (one swarm per call).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from suspbench.lazy import LazyModule
from suspbench.physics.metrics import CORNERS, METRICS, WEIGHTED, extra_metrics
from suspbench.physics.netlist import polyval
from suspbench.physics.vehicle import CarModel

#: The compiled frequency responses (numba), imported on first use.
_frf = LazyModule("suspbench.physics.frf_kernel", globals(), "_frf")

#: Default frequency grid: log-spaced, 0.005 .. 1000 Hz. Within 0.5 % of a 40,000-point grid (tested).
GRID_FMIN = 0.005
GRID_FMAX = 1000.0
GRID_POINTS = 240


def log_grid(fmin: float = GRID_FMIN, fmax: float = GRID_FMAX, n: int = GRID_POINTS, extra=()) -> tuple:
    """(f, w): frequencies and trapezoid weights so that sum(w * g(f)) ~ int g df."""
    f = np.geomspace(fmin, fmax, n)
    if len(extra):
        f = np.unique(np.concatenate([f, [x for x in extra if fmin < x < fmax]]))
    return f, trapezoid_weights(f)


def trapezoid_weights(f: np.ndarray, use=None) -> np.ndarray:
    """Trapezoid weights along the last axis; ``use`` (same shape as diff) selects intervals."""
    f = np.asarray(f, dtype=float)
    df = np.diff(f, axis=-1)
    if use is not None:  # only these intervals (a union of disjoint segments)
        df = df * use
    w = np.zeros_like(f)
    w[..., :-1] += 0.5 * df
    w[..., 1:] += 0.5 * df
    return w


def default_grid(road=None) -> tuple[np.ndarray, np.ndarray]:
    """The default grid, with any PSD discontinuities of the road (band edges) added as nodes."""
    edges = []
    if road is not None and hasattr(road, "band_hz"):
        band = road.band_hz()
        if band is not None:
            lo, hi = band
            edges = [lo * (1 - 1e-9), lo, hi, hi * (1 + 1e-9)]
    return log_grid(extra=edges)


def strut_polys(car: CarModel, params) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(num, den) of each corner's strut admittance, each distinct strut computed once."""
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    done: dict[tuple[int, bool], tuple[np.ndarray, np.ndarray]] = {}
    for c in CORNERS:
        key = (id(car.struts[c]), c in car.tuned)
        if key not in done:
            done[key] = car.struts[c].polys(params if c in car.tuned else None)
        out[c] = done[key]
    return out


def _corner_terms(car: CarModel, s: np.ndarray, params, polys=None):
    """Per corner: k(s), den = m s^2 + Kt + k, T = k Kt / den, E = k (m s^2 + Kt) / den. Each (B, F)."""
    v = car.vehicle
    polys = polys if polys is not None else strut_polys(car, params)
    out = {}
    cache: dict[int, np.ndarray] = {}
    for c in CORNERS:
        num, den_y = polys[c]
        key = id(num)
        if key not in cache:
            cache[key] = s * polyval(num, s) / polyval(den_y, s)
        k = cache[key]
        ms2 = v.unsprung(c) * s * s
        den = ms2 + v.kt + k
        out[c] = (k, den, k * v.kt / den, k * (ms2 + v.kt) / den, ms2)
    return out


#: The outputs that are independent for a symmetric car; right-side ones mirror the left.
_UNIQUE = ("body_acc", "roll_acc", "pitch_acc", "sws_lf", "sws_lr", "dtl_lf", "dtl_lr")
_MIRROR = {"sws_rf": "sws_lf", "sws_rr": "sws_lr", "dtl_rf": "dtl_lf", "dtl_rr": "dtl_lr"}


def _track_frf_parts(car: CarModel, s: np.ndarray, params, polys=None):
    """Symmetric / antisymmetric responses of the left-side outputs to the front and rear inputs.

    Returns (hs, ha): dicts metric -> (front, rear) pair of (B, F) arrays, or None where identically
    zero. Every output is affine in the two inputs, y = front + rear * e^{-s tau}; keeping the parts
    apart lets ``rms`` integrate the oscillating cross term exactly (Filon) instead of sampling it.
    """
    if not car.symmetric:
        raise ValueError("the fast path needs a left/right-symmetric car; use wheel_frf")
    v = car.vehicle
    polys = polys if polys is not None else strut_polys(car, params)
    rows = [np.ascontiguousarray(np.atleast_2d(x), dtype=float) for c in ("lf", "lr") for x in polys[c]]
    s2d = np.ascontiguousarray(np.atleast_2d(s), dtype=complex)
    hs_all, ha_all = _frf.track_frf(
        *rows, s2d, v.unsprung("lf"), v.unsprung("lr"), v.kt, v.ms, v.Iy, v.Ix, v.l1, v.l2, v.track
    )
    sym = {m: (hs_all[0, j], hs_all[1, j]) for j, m in enumerate(_frf.SYMMETRIC)}
    anti = {m: (ha_all[0, j], ha_all[1, j]) for j, m in enumerate(_frf.ANTISYMMETRIC)}
    return {m: sym.get(m) for m in _UNIQUE}, {m: anti.get(m) for m in _UNIQUE}


def _track_frf_unique(car: CarModel, s: np.ndarray, params, delay: float):
    """Symmetric / antisymmetric responses of the left-side outputs (None where identically zero)."""
    hs, ha = _track_frf_parts(car, s, params)
    e = np.exp(-s * delay)
    comb = {}
    for part in (hs, ha):
        comb[id(part)] = {m: None if v is None else v[0] + v[1] * e for m, v in part.items()}
    return comb[id(hs)], comb[id(ha)]


def filon_weights(f: np.ndarray, tau: float, use=None) -> np.ndarray:
    """Complex weights W with sum(W * g(f)) = int g(f) e^{-j 2 pi f tau} df for piecewise-linear g.

    Exact for the oscillation (Filon's method): the delay term e^{-j w tau} oscillates with period
    1/tau Hz, far faster than a log grid resolves at high frequency, while g (a product of smooth
    responses and the road PSD) is resolved. tau = 0 gives the trapezoid weights.
    """
    f = np.asarray(f, dtype=float)
    theta = -2.0 * np.pi * tau
    h = np.diff(f, axis=-1)
    ea, eb = np.exp(1j * theta * f[..., :-1]), np.exp(1j * theta * f[..., 1:])
    x = theta * h
    small = np.abs(x) < 0.05
    # wL = E_a h [ i/x - (e^{ix} - 1)/x^2 ],  wR = E_b h [ -i/x + (1 - e^{-ix})/x^2 ]; a series for small x
    x2 = x * x
    cl = 0.5 + 1j * x / 6 - x2 / 24 - 1j * x * x2 / 120
    cr = 0.5 - 1j * x / 6 - x2 / 24 + 1j * x * x2 / 120
    big = ~small
    if big.any():
        xb = x[big]
        cl[big] = 1j / xb - np.expm1(1j * xb) / xb**2
        cr[big] = -1j / xb - np.expm1(-1j * xb) / xb**2
    wl = ea * h * cl
    wr = eb * h * cr
    if use is not None:  # only these intervals (a union of disjoint segments)
        wl, wr = wl * use, wr * use
    w = np.zeros(f.shape, dtype=complex)
    w[..., :-1] += wl
    w[..., 1:] += wr
    return w


def track_frf(car: CarModel, f: np.ndarray, params: Mapping[str, object] | None = None, delay: float = 0.0):
    """Fast path: responses to a unit symmetric and a unit antisymmetric track input.

    Returns (H_s, H_a) as dicts metric -> (B, F) complex (all 11 metrics). The rear wheels see the
    input delayed by ``delay`` seconds. Requires a left/right-symmetric car.
    """
    s = 2j * np.pi * np.asarray(f, dtype=float)
    hs, ha = _track_frf_unique(car, s, params, delay)
    ref = next(x for x in hs.values() if x is not None)
    zero = np.zeros_like(ref)
    out_s, out_a = {}, {}
    for name in METRICS:
        if name in _MIRROR:
            out_s[name] = hs[_MIRROR[name]]
            out_a[name] = -ha[_MIRROR[name]]
        else:
            out_s[name] = zero if hs[name] is None else hs[name]
            out_a[name] = zero if ha[name] is None else ha[name]
    return out_s, out_a


def wheel_frf(car: CarModel, f: np.ndarray, params: Mapping[str, object] | None = None) -> np.ndarray:
    """General 7-DOF solve: responses of the 11 outputs to unit inputs at each wheel.

    Returns (B, F, 11, 4) complex, inputs in CORNERS order (Q_lf, Q_rf, Q_lr, Q_rr).
    """
    v = car.vehicle
    s = 2j * np.pi * np.asarray(f, dtype=float)
    ct = _corner_terms(car, s, params)
    bsz = max(x[0].shape[0] for x in ct.values())
    nf = s.shape[0]
    s2 = s * s
    dyn = np.zeros((bsz, nf, 7, 7), dtype=complex)
    dyn[:, :, 0, 0] = v.ms * s2
    dyn[:, :, 1, 1] = v.Ix * s2
    dyn[:, :, 2, 2] = v.Iy * s2
    evecs = {}
    for i, c in enumerate(CORNERS):
        roll, pitch = v.lever(c)
        e = np.zeros(7)
        e[3 + i] = 1.0
        e[:3] = (-1.0, -roll, -pitch)  # relative displacement = wheel - attachment
        evecs[c] = e
        k = np.broadcast_to(ct[c][0], (bsz, nf))
        dyn += k[:, :, None, None] * np.outer(e, e)
        dyn[:, :, 3 + i, 3 + i] += v.unsprung(c) * s2 + v.kt
    rhs = np.zeros((bsz, nf, 7, 4), dtype=complex)
    for i in range(4):
        rhs[:, :, 3 + i, i] = v.kt
    q = np.linalg.solve(dyn, rhs)  # (B, F, 7, 4)
    out = np.zeros((bsz, nf, len(METRICS), 4), dtype=complex)
    out[:, :, 0] = s2[None, :, None] * q[:, :, 0]
    out[:, :, 1] = s2[None, :, None] * q[:, :, 1]
    out[:, :, 2] = s2[None, :, None] * q[:, :, 2]
    for i, c in enumerate(CORNERS):
        sws = np.einsum("j,bfjk->bfk", evecs[c], q)
        out[:, :, METRICS.index(f"sws_{c}")] = sws
        unit = np.zeros(4)
        unit[i] = 1.0
        out[:, :, METRICS.index(f"dtl_{c}")] = v.kt * (unit[None, None, :] - q[:, :, 3 + i])
    return out


def rms(
    car: CarModel, road, params=None, grid=None, method: str = "auto", refine: bool = True, metrics=None
) -> dict[str, np.ndarray]:
    """Stationary RMS of the 11 outputs on a random road, by quadrature of the output PSD.

    The frequency-grid evaluator: any road model (the only one for ``iso8608``, whose band-limited PSD
    is not rational), and the cross-check of :func:`suspbench.physics.exact.rms` on the others.

    Parameters
    ----------
    car : CarModel
    road : RoadSpec
        One-sided PSD, speed, left/right coherence and the rear delay.
    params : mapping of str to array of shape (B,), optional
        Batched values of the tuned struts' elements (one swarm); None: the car's own values (B = 1).
    grid : (f, weights), optional
        Frequencies in Hz and trapezoid weights; default :func:`default_grid` (240 log-spaced points,
        0.005 to 1000 Hz, Filon weights for the delay term, a closed-form tyre-load tail).
    method : {"auto", "fast", "general"}
        ``fast`` eliminates the wheels per corner (left/right-symmetric car); ``general`` solves the
        full 7-DOF system per frequency; ``auto`` picks ``fast`` when the car is symmetric.
    refine : bool
        Parameter sets whose struts have a lightly damped pole or zero (a sharp resonance, e.g. a
        high-Q parallel L-C network) get a local correction: on each window around such a root the
        integral is taken again on the grid's nodes plus 81 extra points, and the difference to the
        grid's own integral over that window is added. Without this an optimiser finds and exploits
        the quadrature error.
    metrics : iterable of str, optional
        On-request metrics to compute as well (:data:`~suspbench.physics.metrics.EXTRA_METRICS`, e.g.
        ``body_acc_wk``); names of :data:`~suspbench.physics.metrics.METRICS` are allowed and change
        nothing. Default: none.

    Returns
    -------
    dict of str to ndarray of shape (B,)
        One entry per :data:`~suspbench.physics.metrics.METRICS` name, SI units (m/s², rad/s², m, N),
        then one per requested extra metric.

    Notes
    -----
    A weighted metric (:data:`~suspbench.physics.metrics.WEIGHTED`) is the quadrature of
    |W(j 2 pi f)|^2 S_y(f), S_y the PSD of the metric it weights, on the same nodes and with the same
    refinement windows (the weighting multiplies the road PSD G in both the smooth and the Filon term).

    The grid agrees with the exact evaluator to about 5e-4 relative. For ratios to a reference car
    (Eq. 13) use :func:`rms_ratio`, which integrates both on the same nodes so that the grid's error
    cancels (to ~1e-5).

    Examples
    --------
    The passive car on an ISO class C road at 20 m/s: the grid agrees with the closed form to 0.05 %,
    RMS is linear in the road's amplitude, and in-phase tracks (coherence 1) give no roll.

    >>> from dataclasses import replace
    >>> from suspbench.physics import exact
    >>> from suspbench.physics.road import ISO_CLASSES, RoadSpec
    >>> from suspbench.physics.vehicle import passive_car
    >>> car, road = passive_car(), RoadSpec("filtered", gd0=ISO_CLASSES["C"], speed=20.0)
    >>> grid, closed = rms(car, road), exact.rms(car, road)
    >>> round(float(grid["body_acc"][0]), 3), round(float(grid["sws_lr"][0]) * 1e3, 2)  # m/s², mm
    (0.824, 11.86)
    >>> bool(abs(grid["body_acc"][0] / closed["body_acc"][0] - 1) < 5e-4)
    True
    >>> float(rms(car, replace(road, scale=2.0))["dtl_lr"][0] / grid["dtl_lr"][0])
    2.0
    >>> float(rms(car, replace(road, coherence=1.0))["roll_acc"][0])
    0.0
    """
    var, _ = _variance_pair(car, None, road, params, grid, method, refine, extra=extra_metrics(metrics))
    return {name: np.sqrt(np.maximum(v, 0.0)) for name, v in var.items()}


def rms_ratio(
    car: CarModel,
    reference: CarModel,
    road,
    params=None,
    grid=None,
    method: str = "auto",
    refine: bool = True,
    polys=None,
    metrics=None,
) -> dict[str, np.ndarray]:
    """RMS of ``car`` divided by the RMS of ``reference`` (e.g. passive), each (B,).

    Both are integrated on the same nodes (the grid plus each parameter set's refinement windows), so
    the quadrature error of the smooth vehicle modes cancels in the ratio: to ~1e-5 where separate
    evaluations agree only to ~5e-4. This is what an objective of RMS ratios (Eq. 13) should call.
    ``metrics``: on-request metrics whose ratios are returned as well, as in :func:`rms`.
    """
    extra = extra_metrics(metrics)
    var, ref = _variance_pair(car, reference, road, params, grid, method, refine, polys, extra)
    with np.errstate(divide="ignore", invalid="ignore"):
        return {name: np.sqrt(np.maximum(var[name], 0.0) / ref[name]) for name in METRICS + extra}


def _variance_pair(car, reference, road, params, grid, method, refine, polys=None, extra=()):
    """Variances (B,) per metric of ``car`` and, if given, of ``reference`` on the same nodes;
    ``extra``: weighted metrics (:data:`~suspbench.physics.metrics.WEIGHTED`) to add."""
    var, ref = _variance_pair_of(car, reference, road, params, grid, method, refine, polys, None)
    done: dict[str, tuple] = {}
    for name in extra:
        base, weighting = WEIGHTED[name]
        if weighting not in done:  # one pass per weighting (W_e serves roll and pitch)
            done[weighting] = _variance_pair_of(
                car, reference, road, params, grid, method, refine, polys, weighting
            )
        v, r = done[weighting]
        var[name] = v[base]
        if ref is not None:
            ref[name] = r[base]
    return var, ref


def _variance_pair_of(car, reference, road, params, grid, method, refine, polys, weighting):
    """:func:`_variance_pair` of the eleven metrics, each output PSD weighted by ``weighting`` (a key
    of :data:`~suspbench.physics.weighting.WEIGHTINGS`, or None: unweighted, with the tyre-load tail)."""
    f, w = grid if grid is not None else default_grid(road)
    if method == "auto":
        method = "fast" if car.symmetric else "general"
    rmethod = "fast" if reference is None or reference.symmetric else "general"
    polys = polys if polys is not None else strut_polys(car, params)
    W, WE = w[:, None], _grid_filon(f, road.delay)[:, None]
    var = {n: v[:, 0] for n, v in _variances(car, road, params, f, W, WE, method, polys, weighting).items()}
    bsz = len(var["body_acc"])
    ref = None
    if reference is not None:
        rpolys = strut_polys(reference, None)
        ref = {
            n: np.repeat(v[:, 0], bsz)
            for n, v in _variances(reference, road, None, f, W, WE, rmethod, rpolys, weighting).items()
        }
    if refine:
        sharp = sharp_windows(car, params, f, polys)
        if sharp:
            idx = np.array(sorted(sharp))
            nodes, Wn, WEn = _window_rules_batch(f, [sharp[i] for i in idx], road.delay)
            if method == "fast":
                d = _variances(
                    car,
                    road,
                    _member(params, idx),
                    nodes,
                    Wn,
                    WEn,
                    method,
                    _member_polys(car, polys, idx),
                    weighting,
                )
            else:  # the general solve takes one frequency vector: one set at a time
                parts = [
                    _variances(
                        car, road, _member(params, i), nodes[k], Wn[k], WEn[k], method, None, weighting
                    )
                    for k, i in enumerate(idx)
                ]
                d = {n: np.concatenate([p[n] for p in parts]) for n in METRICS}
            for name in METRICS:
                var[name][idx] += d[name][:, 0] - d[name][:, 1]
            if ref is not None:
                if rmethod == "fast":
                    dr = _variances(
                        reference,
                        road,
                        None,
                        nodes,
                        Wn,
                        WEn,
                        rmethod,
                        strut_polys(reference, None),
                        weighting,
                    )
                else:
                    parts = [
                        _variances(reference, road, None, nodes[k], Wn[k], WEn[k], rmethod, None, weighting)
                        for k in range(len(idx))
                    ]
                    dr = {n: np.concatenate([p[n] for p in parts]) for n in METRICS}
                for name in METRICS:
                    ref[name][idx] += dr[name][:, 0] - dr[name][:, 1]
    if weighting is not None:  # the weightings fall as f^-3 above 100 Hz: no tail beyond the grid
        return var, ref
    tail = _tail_variance(car, road, float(f[-1]))
    for name in _DTL:
        var[name] = var[name] + tail
        if ref is not None:
            ref[name] = ref[name] + _tail_variance(reference, road, float(f[-1]))
    return var, ref


_FILON_CACHE: dict[tuple[bytes, float], np.ndarray] = {}


def _grid_filon(f: np.ndarray, tau: float) -> np.ndarray:
    """Filon weights of a (re-used) grid, memoised: an optimiser calls rms on one grid and delay."""
    key = (np.ascontiguousarray(f, dtype=float).tobytes(), float(tau))
    w = _FILON_CACHE.get(key)
    if w is None:
        if len(_FILON_CACHE) > 64:
            _FILON_CACHE.clear()
        w = _FILON_CACHE[key] = filon_weights(f, tau)
    return w


def _window_rules_batch(f: np.ndarray, members: list, tau: float):
    """For each refined parameter set, two node sets over its windows, padded into (B, N) arrays:
    fine = the grid nodes in the windows plus the extra points, base = those grid nodes alone, each
    with trapezoid and Filon weights restricted to the windows' intervals (gaps between windows and
    the padding get zero weight). The correction is integral(fine) - integral(base)."""

    def pad(rows, fill_last=True):
        n = max(len(r) for r in rows)
        out = np.zeros((len(rows), n))
        for k, r in enumerate(rows):
            out[k, : len(r)] = r
            if fill_last:
                out[k, len(r) :] = r[-1]
        return out

    fines, bases, use_f, use_b = [], [], [], []
    for windows in members:
        lo = np.array([f[a] for a, _, _ in windows])
        hi = np.array([f[b] for _, b, _ in windows])
        base = np.unique(np.concatenate([f[a : b + 1] for a, b, _ in windows]))
        extra = np.concatenate([e for _, _, e in windows])
        fine = np.unique(np.concatenate([base, extra[(extra > lo.min()) & (extra < hi.max())]]))
        for nodes, uses, out in ((fine, use_f, fines), (base, use_b, bases)):
            mid = 0.5 * (nodes[1:] + nodes[:-1])
            uses.append(((mid[:, None] > lo) & (mid[:, None] < hi)).any(axis=1).astype(float))
            out.append(nodes)
    F, U = pad(fines), pad(use_f, fill_last=False)
    B, UB = pad(bases), pad(use_b, fill_last=False)
    wb_pad, eb_pad = trapezoid_weights(B, UB), filon_weights(B, tau, UB)
    # the base rule expressed on the fine nodes (the grid nodes are a subset of them)
    W = np.zeros(F.shape + (2,))
    WE = np.zeros(F.shape + (2,), dtype=complex)
    W[..., 0], WE[..., 0] = trapezoid_weights(F, U), filon_weights(F, tau, U)
    for k, (fine, base) in enumerate(zip(fines, bases, strict=True)):
        pos = np.searchsorted(fine, base)
        W[k, pos, 1] = wb_pad[k, : len(base)]
        WE[k, pos, 1] = eb_pad[k, : len(base)]
    return F, W, WE


def _member_polys(car: CarModel, polys, i):
    """The strut polynomials of the parameter sets i (tuned corners sliced, the others shared)."""
    rows = np.atleast_1d(i)
    out, done = {}, {}
    for c, (num, den) in polys.items():
        if c in car.tuned and num.shape[0] > 1:
            if id(num) not in done:
                done[id(num)] = (num[rows], den[rows])
            out[c] = done[id(num)]
        else:
            out[c] = (num, den)
    return out


def _member(params, i):
    """The parameter sets with index (or index array) i."""
    if not params:
        return params
    rows = np.atleast_1d(i)
    return {
        k: np.asarray(v, dtype=float).reshape(-1)[rows] if np.size(v) > 1 else v for k, v in params.items()
    }


#: A strut root with damping ratio below this is "sharp" on the default grid (4 % steps) and refined.
SHARP_ZETA = 0.08


_SINH_U = np.linspace(-1.0, 1.0, 81)


def sharp_frequencies(car: CarModel, params, fmin: float, fmax: float, polys=None) -> dict[int, np.ndarray]:
    """Per parameter-set index, extra frequencies around the struts' lightly damped poles and zeros.

    Roots r = -zeta w0 + j w0 sqrt(1 - zeta^2) of the strut admittance (common factors of the cleared
    form excluded) with zeta < SHARP_ZETA and w0 / 2 pi inside [fmin, fmax] get 81 points
    f0 (1 + zeta t), t sinh-spaced over +-max(10, 0.5/zeta): out to where the grid resolves the flank.
    """
    extra: dict[int, list[np.ndarray]] = {}
    polys = polys if polys is not None else strut_polys(car, params)
    for num, den in _distinct(polys):
        rn, rd = _padded_roots(num), _padded_roots(den)
        # a numerator root that sits on a denominator root is a common factor, not a feature
        with np.errstate(invalid="ignore"):
            close = np.abs(rn[:, :, None] - rd[:, None, :]) <= 1e-6 * np.abs(rn)[:, :, None]
        roots = np.concatenate(
            [np.where(close.any(axis=2), np.nan, rn), np.where(close.any(axis=1), np.nan, rd)], axis=1
        )
        w0 = np.abs(roots)
        with np.errstate(invalid="ignore", divide="ignore"):
            zeta = -roots.real / w0
        f0 = w0 / (2 * np.pi)
        with np.errstate(invalid="ignore"):
            sel = (roots.imag > 0) & (zeta < SHARP_ZETA) & (f0 >= fmin) & (f0 <= fmax)  # one of each pair
        rows, cols = np.nonzero(sel)
        if rows.size == 0:
            continue
        z = np.maximum(np.abs(zeta[rows, cols]), 1e-12)
        span = np.maximum(10.0, 0.5 / z)
        t = np.sinh(np.arcsinh(span)[:, None] * _SINH_U[None, :])
        pts = f0[rows, cols][:, None] * (1.0 + z[:, None] * t)
        for r, p in zip(rows, pts, strict=True):
            extra.setdefault(int(r), []).append(p[(p > fmin) & (p < fmax)])
    return {i: np.concatenate(v) for i, v in extra.items()}


def _distinct(polys: dict[str, tuple[np.ndarray, np.ndarray]]):
    """The (num, den) of each distinct strut, in corner order (mirror struts share their arrays)."""
    seen: set[int] = set()
    for c in CORNERS:
        num, den = polys[c]
        if id(num) not in seen:
            seen.add(id(num))
            yield num, den


def _padded_roots(poly: np.ndarray) -> np.ndarray:
    """(B, n) roots of each row (NaN-padded), via batched companion matrices."""
    poly = np.atleast_2d(np.asarray(poly, dtype=float))
    out = np.full((poly.shape[0], max(poly.shape[1] - 1, 1)), np.nan, dtype=complex)
    for rows, vals in _companion_blocks(poly):
        out[rows, : vals.shape[1]] = vals
    return out


def sharp_windows(car: CarModel, params, f: np.ndarray, polys=None) -> dict[int, list]:
    """Per parameter-set index, disjoint windows (ka, kb, extra points) of grid-node index ranges that
    enclose the extra points of :func:`sharp_frequencies` (overlapping windows merged)."""
    out: dict[int, list] = {}
    for i, pts in sharp_frequencies(car, params, f[0], f[-1], polys).items():
        pts = np.sort(pts)
        # split the points where they leave a grid interval gap, then snap each run outward to nodes
        ka = np.clip(np.searchsorted(f, pts, side="right") - 1, 0, len(f) - 1)
        kb = np.clip(np.searchsorted(f, pts, side="left"), 0, len(f) - 1)
        start = np.ones(len(pts), dtype=bool)
        start[1:] = ka[1:] > np.maximum.accumulate(kb)[:-1]
        group = np.cumsum(start) - 1
        firsts = np.flatnonzero(start)
        lo = ka[firsts]
        hi = np.maximum.reduceat(kb, firsts)
        out[i] = [
            (int(a), int(b), pts[group == g]) for g, (a, b) in enumerate(zip(lo, hi, strict=True)) if b > a
        ]
    return out


def _companion_blocks(poly: np.ndarray):
    nz = poly != 0
    first = np.where(nz.any(axis=1), nz.argmax(axis=1), poly.shape[1])
    last = np.where(nz.any(axis=1), poly.shape[1] - 1 - nz[:, ::-1].argmax(axis=1), -1)
    for lead in np.unique(first):
        for tail in np.unique(last[first == lead]):
            rows = np.flatnonzero((first == lead) & (last == tail))
            c = poly[rows, lead : tail + 1]  # trailing zeros are roots at s = 0: dropped
            deg = c.shape[1] - 1
            if deg < 1:
                continue
            comp = np.zeros((len(rows), deg, deg))
            comp[:, 0, :] = -c[:, 1:] / c[:, :1]
            if deg > 1:
                comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
            yield rows, np.linalg.eigvals(comp)


def _tail_variance(car: CarModel, road, fmax: float) -> float:
    """Variance of a tyre load above the grid's last frequency, in closed form.

    Far above wheel hop the wheel no longer follows the road, so dtl -> K_t Q and its PSD -> K_t^2 G(f)
    (both tracks alike, whatever the coherence); every other output falls off at least as f^-2 faster.
    ``road.band_variance`` integrates G exactly. Without this the 1/f^2 road tail truncated at fmax
    costs ~0.1 % of the tyre-load RMS.
    """
    if not hasattr(road, "band_variance"):
        return 0.0
    return float(car.vehicle.kt**2 * road.band_variance(fmax, np.inf))


_DTL = tuple(m for m in METRICS if m.startswith("dtl_"))


def _variances(
    car: CarModel, road, params, f, W, WE, method: str, polys, weighting: str | None = None
) -> dict[str, np.ndarray]:
    """Variance contributions of the 11 outputs, (B, K) each, for K quadrature rules on the nodes f:
    W (F, K) real weights for the smooth part of |H|^2 G, WE (F, K) complex Filon weights for the
    front/rear cross term. No tail correction. ``weighting``: G is multiplied by |W(j 2 pi f)|^2 of
    that ISO 2631-1 weighting (:mod:`suspbench.physics.weighting`)."""
    g = np.asarray(road.psd(f), dtype=float)
    if weighting is not None:
        from suspbench.physics import weighting as iso

        g = g * iso.magnitude(weighting, f) ** 2
    gw, gwe = g[..., None] * W, g[..., None] * WE
    rho = float(road.coherence)
    per_row = gw.ndim == 3  # (B, F, K): each parameter set on its own nodes

    def contract(x, wk):
        return np.einsum("bf,bfk->bk", x, wk) if per_row else x @ wk

    if method == "general":
        h = wheel_frf(car, f, params)  # (B, F, 11, 4): lf rf lr rr
        pl, pr, ql, qr = h[..., 0], h[..., 1], h[..., 2], h[..., 3]
        smooth = (
            np.abs(pl) ** 2
            + np.abs(ql) ** 2
            + np.abs(pr) ** 2
            + np.abs(qr) ** 2
            + 2 * rho * np.real(pl * np.conj(pr) + ql * np.conj(qr))
        )
        cross = np.conj(pl) * ql + np.conj(pr) * qr + rho * (ql * np.conj(pr) + np.conj(pl) * qr)
        var = np.einsum("bfm,fk->bmk", smooth, gw) + 2.0 * np.real(np.einsum("bfm,fk->bmk", cross, gwe))
        return {name: var[:, j, :] for j, name in enumerate(METRICS)}
    if method != "fast":
        raise ValueError(f"method {method!r}: expected auto, fast or general")
    cs, ca = 0.5 * (1 + rho), 0.5 * (1 - rho)
    s = 2j * np.pi * np.asarray(f, dtype=float)
    hs, ha = _track_frf_parts(car, s, params, polys)
    zero = np.zeros((hs["body_acc"][0].shape[0], W.shape[-1]))
    out: dict[str, np.ndarray] = {}
    for name in _UNIQUE:
        var = zero
        for part, c in ((hs[name], cs), (ha[name], ca)):
            if part is None or c == 0:
                continue
            p, q = part  # y = p + q e^{-j w tau}: |y|^2 = |p|^2 + |q|^2 + 2 Re(conj(p) q e^{-j w tau})
            smooth = p.real**2 + p.imag**2 + q.real**2 + q.imag**2
            cross = np.conj(p) * q
            var = var + c * (contract(smooth, gw) + 2.0 * np.real(contract(cross, gwe)))
        out[name] = var
    for right, left in _MIRROR.items():
        out[right] = out[left].copy()
    return {name: out[name] for name in METRICS}


def is_stable(car: CarModel, params=None, polys=None) -> np.ndarray:
    """(B,) bool: every strut admittance has its poles and zeros in the closed left half-plane.

    A strut of passive elements (all values >= 0, which the netlists enforce) is positive-real, and a
    positive-real strut on the passive vehicle cannot destabilise it; this check makes that explicit
    (roots with real part > 1e-9 max(|root|, 1) fail). Vectorised: batched companion matrices.
    """
    polys = polys if polys is not None else strut_polys(car, params)
    ok = None
    for num, den in _distinct(polys):
        good = np.ones(max(num.shape[0], den.shape[0]), dtype=bool)
        for poly in (num, den):
            r = _padded_roots(poly)
            with np.errstate(invalid="ignore"):
                bad = r.real > 1e-9 * np.maximum(np.abs(r), 1.0)
            good &= ~np.any(bad, axis=1)
        ok = good if ok is None else ok & good
    return ok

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

from suspbench.physics.metrics import CORNERS, METRICS
from suspbench.physics.vehicle import CarModel

#: Default frequency grid: log-spaced, 0.005 .. 1000 Hz. Within 0.5 % of a 40,000-point grid (tested).
GRID_FMIN = 0.005
GRID_FMAX = 1000.0
GRID_POINTS = 500


def log_grid(fmin: float = GRID_FMIN, fmax: float = GRID_FMAX, n: int = GRID_POINTS, extra=()) -> tuple:
    """(f, w): frequencies and trapezoid weights so that sum(w * g(f)) ~ int g df."""
    f = np.geomspace(fmin, fmax, n)
    if len(extra):
        f = np.unique(np.concatenate([f, [x for x in extra if fmin < x < fmax]]))
    return f, trapezoid_weights(f)


def trapezoid_weights(f: np.ndarray) -> np.ndarray:
    df = np.diff(f)
    w = np.zeros_like(f)
    w[:-1] += 0.5 * df
    w[1:] += 0.5 * df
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


def _corner_terms(car: CarModel, s: np.ndarray, params):
    """Per corner: k(s), den = m s^2 + Kt + k, T = k Kt / den, E = k (m s^2 + Kt) / den. Each (B, F)."""
    v = car.vehicle
    out = {}
    cache: dict[int, np.ndarray] = {}
    for c in CORNERS:
        strut = car.struts[c]
        key = (id(strut), c in car.tuned)
        if key not in cache:
            cache[key] = strut.dynamic_stiffness(s, params if c in car.tuned else None)
        k = cache[key]
        ms2 = v.unsprung(c) * s * s
        den = ms2 + v.kt + k
        out[c] = (k, den, k * v.kt / den, k * (ms2 + v.kt) / den, ms2)
    return out


#: The outputs that are independent for a symmetric car; right-side ones mirror the left.
_UNIQUE = ("body_acc", "roll_acc", "pitch_acc", "sws_lf", "sws_lr", "dtl_lf", "dtl_lr")
_MIRROR = {"sws_rf": "sws_lf", "sws_rr": "sws_lr", "dtl_rf": "dtl_lf", "dtl_rr": "dtl_lr"}


def _track_frf_unique(car: CarModel, s: np.ndarray, params, delay: float):
    """Symmetric / antisymmetric responses of the left-side outputs (None where identically zero)."""
    if not car.symmetric:
        raise ValueError("the fast path needs a left/right-symmetric car; use wheel_frf")
    v = car.vehicle
    ct = _corner_terms(car, s, params)
    _, denf, Tf, Ef, msf = ct["lf"]
    _, denr, Tr, Er, msr = ct["lr"]
    qr = np.exp(-s * delay)
    s2 = s * s
    l1, l2, d, kt = v.l1, v.l2, v.track, v.kt

    # symmetric input (both tracks equal): heave z and pitch phi, 2x2 by Cramer's rule
    a11 = v.ms * s2 + 2 * Ef + 2 * Er
    a12 = -2 * l1 * Ef + 2 * l2 * Er
    a22 = v.Iy * s2 + 2 * l1 * l1 * Ef + 2 * l2 * l2 * Er
    b1 = 2 * Tf + 2 * Tr * qr
    b2 = 2 * l2 * Tr * qr - 2 * l1 * Tf
    det = a11 * a22 - a12 * a12
    z = (b1 * a22 - a12 * b2) / det
    phi = (a11 * b2 - a12 * b1) / det
    zb_f = z - l1 * phi
    zb_r = z + l2 * phi
    sws_f = (kt - (msf + kt) * zb_f) / denf
    sws_r = (kt * qr - (msr + kt) * zb_r) / denr
    hs = {
        "body_acc": s2 * z,
        "roll_acc": None,
        "pitch_acc": s2 * phi,
        "sws_lf": sws_f,
        "sws_lr": sws_r,
        "dtl_lf": kt * (1.0 - zb_f - sws_f),
        "dtl_lr": kt * (qr - zb_r - sws_r),
    }
    # antisymmetric input (left +1, right -1): roll theta only
    theta = -d * (Tf + Tr * qr) / (v.Ix * s2 + 0.5 * d * d * (Ef + Er))
    zb_l = -0.5 * d * theta  # left attachment points; the right ones are the negatives
    sws_af = (kt - (msf + kt) * zb_l) / denf
    sws_ar = (kt * qr - (msr + kt) * zb_l) / denr
    ha = {
        "body_acc": None,
        "roll_acc": s2 * theta,
        "pitch_acc": None,
        "sws_lf": sws_af,
        "sws_lr": sws_ar,
        "dtl_lf": kt * (1.0 - zb_l - sws_af),
        "dtl_lr": kt * (qr - zb_l - sws_ar),
    }
    return hs, ha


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


def track_frf_general(car: CarModel, f, params=None, delay: float = 0.0):
    """(H_L, H_R): (B, F, 11) responses to the left and right tracks from the general solve."""
    h = wheel_frf(car, f, params)
    s = 2j * np.pi * np.asarray(f, dtype=float)
    e = np.exp(-s * delay)[None, :, None]
    hl = h[..., 0] + h[..., 2] * e
    hr = h[..., 1] + h[..., 3] * e
    return hl, hr


def output_psd(car: CarModel, road, f: np.ndarray, params=None, method: str = "auto") -> np.ndarray:
    """One-sided PSD of the 11 outputs, shape (B, F, 11), in METRICS order."""
    g = np.asarray(road.psd(f), dtype=float)
    rho = float(road.coherence)
    if method == "auto":
        method = "fast" if car.symmetric else "general"
    if method == "fast":
        hs, ha = track_frf(car, f, params, road.delay)
        bsz = max(np.shape(x)[0] for x in hs.values())
        out = np.empty((bsz, len(f), len(METRICS)))
        for j, name in enumerate(METRICS):
            a = np.abs(hs[name]) ** 2
            b = np.abs(ha[name]) ** 2
            out[:, :, j] = (0.5 * (1 + rho)) * a + (0.5 * (1 - rho)) * b
    elif method == "general":
        hl, hr = track_frf_general(car, f, params, road.delay)
        out = np.abs(hl) ** 2 + np.abs(hr) ** 2 + 2 * rho * np.real(hl * np.conj(hr))
    else:
        raise ValueError(f"method {method!r}: expected auto, fast or general")
    return out * g[None, :, None]


def rms(car: CarModel, road, params=None, grid=None, method: str = "auto") -> dict[str, np.ndarray]:
    """Exact stationary RMS of the 11 outputs, each (B,). ``grid`` = (f, weights) or None (default)."""
    f, w = grid if grid is not None else default_grid(road)
    if method == "auto":
        method = "fast" if car.symmetric else "general"
    if method != "fast":
        psd = output_psd(car, road, f, params, method)
        var = np.einsum("bfk,f->bk", psd, w)
        return {name: np.sqrt(var[:, j]) for j, name in enumerate(METRICS)}
    gw = np.asarray(road.psd(f), dtype=float) * w
    rho = float(road.coherence)
    ws, wa = 0.5 * (1 + rho) * gw, 0.5 * (1 - rho) * gw
    s = 2j * np.pi * np.asarray(f, dtype=float)
    hs, ha = _track_frf_unique(car, s, params, road.delay)
    out: dict[str, np.ndarray] = {}
    for name in _UNIQUE:
        var = 0.0
        if hs[name] is not None:
            var = var + (hs[name].real ** 2 + hs[name].imag ** 2) @ ws
        if ha[name] is not None:
            var = var + (ha[name].real ** 2 + ha[name].imag ** 2) @ wa
        out[name] = np.sqrt(var)
    for right, left in _MIRROR.items():
        out[right] = out[left]
    return {name: out[name] for name in METRICS}


def is_stable(car: CarModel, params=None) -> np.ndarray:
    """(B,) bool: every strut admittance has its poles in the closed left half-plane and the
    vehicle is then passive (a positive-real strut on a passive vehicle is stable).

    Checked on the strut admittance denominators (poles of Y); roots with real part > 1e-9 |root| are
    unstable. Used by the optimiser to give unstable candidates a worst objective.
    """
    ok = None
    for c in CORNERS:
        num, den = car.struts[c].polys(params if c in car.tuned else None)
        good = np.array([_lhp(den[i]) and _lhp(num[i]) for i in range(den.shape[0])])
        ok = good if ok is None else ok & good
    return ok


def _lhp(c: np.ndarray) -> bool:
    c = np.trim_zeros(np.asarray(c, dtype=float), "f")
    if c.size <= 1:
        return True
    c = np.trim_zeros(c, "b")
    if c.size <= 1:
        return True
    r = np.roots(c)
    return bool(np.all(r.real <= 1e-9 * np.maximum(np.abs(r), 1.0)))

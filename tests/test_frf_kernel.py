"""The compiled frequency responses of the frequency-grid evaluator equal the array formulation they
replace (written out here as the reference) to the last bit: on every kind of strut (networks on the
motor, positive-real families with exact zeros, whole struts), on one grid for the batch and on a grid
per set, and through the whole dense-grid RMS."""

from __future__ import annotations

import numpy as np
import pytest

from suspbench.config.build import build_experiment
from suspbench.config.schema import Config
from suspbench.physics import spectral
from suspbench.physics.metrics import CORNERS
from suspbench.physics.netlist import polyval
from suspbench.physics.spectral import _UNIQUE, strut_polys

# --------------------------------------------------------------------------- the array reference


def _corner_reference(car, s, params, polys=None):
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


def _reference(car, s, params, polys=None):
    """Symmetric / antisymmetric responses of the left-side outputs to the front and rear inputs.

    Returns (hs, ha): dicts metric -> (front, rear) pair of (B, F) arrays, or None where identically
    zero. Every output is affine in the two inputs, y = front + rear * e^{-s tau}; keeping the parts
    apart lets ``rms`` integrate the oscillating cross term exactly (Filon) instead of sampling it.
    """
    if not car.symmetric:
        raise ValueError("the fast path needs a left/right-symmetric car; use wheel_frf")
    v = car.vehicle
    ct = _corner_reference(car, s, params, polys)
    _, denf, Tf, Ef, msf = ct["lf"]
    _, denr, Tr, Er, msr = ct["lr"]
    s2 = s * s
    l1, l2, d, kt = v.l1, v.l2, v.track, v.kt

    # symmetric input (both tracks equal): heave z and pitch phi, 2x2 by Cramer's rule
    a11 = v.ms * s2 + 2 * Ef + 2 * Er
    a12 = -2 * l1 * Ef + 2 * l2 * Er
    a22 = v.Iy * s2 + 2 * l1 * l1 * Ef + 2 * l2 * l2 * Er
    det = a11 * a22 - a12 * a12
    # antisymmetric input (left +1, right -1): roll theta only
    droll = v.Ix * s2 + 0.5 * d * d * (Ef + Er)

    # reciprocals once: divisions are the expensive part of the complex arithmetic
    inv_det, inv_f, inv_r, inv_roll = 1.0 / det, 1.0 / denf, 1.0 / denr, 1.0 / droll
    cf_, cr_ = (msf + kt) * inv_f, (msr + kt) * inv_r

    def outputs(qf: float, qr: float):
        b1 = 2 * Tf * qf + 2 * Tr * qr
        b2 = 2 * l2 * Tr * qr - 2 * l1 * Tf * qf
        z = (b1 * a22 - a12 * b2) * inv_det
        phi = (a11 * b2 - a12 * b1) * inv_det
        zb_f = z - l1 * phi
        zb_r = z + l2 * phi
        sws_f = (kt * qf) * inv_f - cf_ * zb_f
        sws_r = (kt * qr) * inv_r - cr_ * zb_r
        hs = {
            "body_acc": s2 * z,
            "pitch_acc": s2 * phi,
            "sws_lf": sws_f,
            "sws_lr": sws_r,
            "dtl_lf": kt * (qf - zb_f - sws_f),
            "dtl_lr": kt * (qr - zb_r - sws_r),
        }
        theta = -d * (Tf * qf + Tr * qr) * inv_roll
        zb_l = -0.5 * d * theta  # left attachment points; the right ones are the negatives
        sws_af = (kt * qf) * inv_f - cf_ * zb_l
        sws_ar = (kt * qr) * inv_r - cr_ * zb_l
        ha = {
            "roll_acc": s2 * theta,
            "sws_lf": sws_af,
            "sws_lr": sws_ar,
            "dtl_lf": kt * (qf - zb_l - sws_af),
            "dtl_lr": kt * (qr - zb_l - sws_ar),
        }
        return hs, ha

    hs_f, ha_f = outputs(1.0, 0.0)
    hs_r, ha_r = outputs(0.0, 1.0)
    hs = {m: (hs_f[m], hs_r[m]) if m in hs_f else None for m in _UNIQUE}
    ha = {m: (ha_f[m], ha_r[m]) if m in ha_f else None for m in _UNIQUE}
    return hs, ha


# --------------------------------------------------------------------------- the comparison

CASES = {
    "bridge (a), Table 2 values": {},
    "degree-3 admittance, series layout": {
        "suspension": {"layout": "series", "network": {"positive_real": {"degree": 3}}}
    },
    "degree-2 admittance, parallel layout": {
        "suspension": {"layout": "parallel", "network": {"positive_real": {"degree": 2}}}
    },
    "degree-4 whole strut": {"suspension": {"layout": {"positive_real": {"degree": 4, "static": "spring"}}}},
}


def _members(ex, rng, n):
    strut = ex.car.struts["rr"]
    fam = strut.family
    if fam is None:
        return {k: strut.values[k] * rng.uniform(0.5, 1.5, n) for k in strut.parameter_names}
    out = {}
    for name, (_, hi, dec) in fam.bounds().items():
        v = hi * 10.0 ** (-dec * rng.uniform(size=n))
        out[name] = np.where(rng.uniform(size=n) < 0.1, 0.0, v)  # exact zeros: shorts, opens
    return out


def _bits(a) -> bytes:
    return np.ascontiguousarray(a).tobytes()


@pytest.mark.parametrize("case", list(CASES))
def test_compiled_responses_equal_the_array_code(case):
    ex = build_experiment(Config.model_validate(CASES[case]))
    rng = np.random.default_rng(len(case))
    params = _members(ex, rng, 9)
    f = np.geomspace(1e-3, 1e4, 701)
    for s in (2j * np.pi * f, 2j * np.pi * np.sort(rng.uniform(0.01, 100.0, (9, 57)), axis=1)):
        with np.errstate(all="ignore"):
            got = spectral._track_frf_parts(ex.car, s, params)
            ref = _reference(ex.car, s, params)
        for g, r in zip(got, ref, strict=True):
            assert set(g) == set(r) == set(_UNIQUE)
            for m in _UNIQUE:
                assert (g[m] is None) == (r[m] is None), m
                if g[m] is not None:
                    for x, y in zip(g[m], r[m], strict=True):
                        assert x.shape == y.shape and x.flags.c_contiguous
                        assert _bits(x) == _bits(np.broadcast_to(y, x.shape)), m


def test_a_changed_operation_order_would_show():
    """The comparison is strict: (a b) c and a (b c) differ in the last bit on most of these numbers."""
    rng = np.random.default_rng(3)
    a, b, c = (rng.standard_normal(400) + 1j * rng.standard_normal(400) for _ in range(3))
    assert _bits((a * b) * c) != _bits(a * (b * c))


def test_the_dense_grid_rms_is_unchanged_in_its_closed_form_check():
    """The passive car on the dense grid still agrees with the closed-form (exact) evaluator."""
    from suspbench.physics import exact

    ex = build_experiment(Config.model_validate({}))
    lo, hi, n = exact.DENSE_GRID_HZ
    grid = spectral.rms(ex.passive, ex.road, grid=spectral.log_grid(lo, hi, int(n)))
    closed = exact.rms(ex.passive, ex.road)
    for m in ("body_acc", "sws_lr", "dtl_lr", "roll_acc"):
        assert grid[m][0] == pytest.approx(closed[m][0], rel=1e-6)

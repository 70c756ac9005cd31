"""Road models: classes, closed forms, generated statistics (variance, spectrum, coherence, delay), pulses."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import csd, welch

from suspbench.physics.road import (
    EQ17_WARNING,
    ISO_BAND,
    ISO_CLASSES,
    PulseSpec,
    RoadSpec,
    resolve_delay,
)

GC = 256e-6


def _road(model, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return RoadSpec(model, **kw)


# ------------------------------------------------------------------------------------------- classes
def test_iso_classes_are_geometric_means():
    expected = {"A": 16, "B": 64, "C": 256, "D": 1024, "E": 4096, "F": 16384, "G": 65536, "H": 262144}
    assert list(ISO_CLASSES) == list("ABCDEFGH")
    for k, v in expected.items():
        assert ISO_CLASSES[k] == pytest.approx(v * 1e-6, rel=1e-15)
    assert ISO_CLASSES["C"] != 512e-6  # the class's upper bound (geometric mean x 2), a common mistake


# ------------------------------------------------------------------------------------- closed forms
def test_filtered_psd_is_iso_consistent():
    r = RoadSpec("filtered", gd0=GC, speed=20.0)
    n = np.array([0.05, 0.1, 0.5, 2.0])
    expected = GC * 0.1**2 / (n**2 + 0.011**2)
    assert np.allclose(r.spatial_psd(n), expected, rtol=1e-12)
    assert np.allclose(r.psd(n * 20.0), expected / 20.0, rtol=1e-12)
    # far above n00 it is ISO 8608's Gd0 (n/n0)^-2
    assert r.spatial_psd(1.0) == pytest.approx(GC * (1.0 / 0.1) ** -2, rel=2e-4)


def test_filtered_variance_closed_form_and_textbook_factor_two():
    r = RoadSpec("filtered", gd0=GC, speed=20.0)
    var = math.pi * GC * 0.1**2 / (2 * 0.011)
    assert r.variance() == pytest.approx(var, rel=1e-12)
    assert math.sqrt(r.variance()) == pytest.approx(0.0191, abs=5e-5)  # 19.1 mm
    # integral of the PSD
    num = quad(r.psd, 0, np.inf, limit=400)[0]
    assert num == pytest.approx(var, rel=1e-8)
    # the textbook OU form dz = -2 pi n00 u z + 2 pi n0 sqrt(Gd0 u) w has twice this variance (27.0 mm)
    alpha = 2 * math.pi * 0.011 * 20.0
    beta_textbook = 2 * math.pi * 0.1 * math.sqrt(GC * 20.0)
    assert beta_textbook**2 / (2 * alpha) == pytest.approx(2 * var, rel=1e-12)
    assert math.sqrt(beta_textbook**2 / (2 * alpha)) == pytest.approx(0.0270, abs=5e-5)
    a, b = r.ou_parameters()
    assert a == pytest.approx(alpha)
    assert b**2 / (2 * a) == pytest.approx(var, rel=1e-12)
    # the OU's one-sided PSD 2 b^2 / (a^2 + w^2) is the filtered PSD
    f = np.logspace(-2, 2, 9)
    assert np.allclose(2 * b**2 / (a**2 + (2 * np.pi * f) ** 2), r.psd(f), rtol=1e-12)


def test_iso8608_psd_band_and_variance():
    r = RoadSpec("iso8608", gd0=GC, speed=15.0)
    lo, hi = ISO_BAND
    n = np.array([0.005, 0.02, 0.1, 1.0, 2.5, 3.0])
    expected = np.where((n >= lo) & (n <= hi), GC * (n / 0.1) ** -2, 0.0)
    assert np.allclose(r.spatial_psd(n), expected, rtol=1e-12)
    var = GC * 0.01 * (1 / lo - 1 / hi)
    assert r.variance() == pytest.approx(var, rel=1e-12)
    num = quad(r.psd, lo * 15.0, hi * 15.0, limit=400)[0]
    assert num == pytest.approx(var, rel=1e-8)


def test_eq17_closed_form_and_warning():
    with pytest.warns(UserWarning, match="does not balance dimensionally"):
        r = RoadSpec("eq17", gd0=GC, speed=20.0)
    assert r.warnings == (EQ17_WARNING,)
    assert RoadSpec("filtered").warnings == ()
    u = 20.0
    alpha, beta = 0.111 * u, 0.111 * 40 * math.sqrt(GC) * u
    assert r.ou_parameters() == pytest.approx((alpha, beta), rel=1e-14)
    f = np.logspace(-2, 2, 13)
    w = 2 * np.pi * f
    assert np.allclose(r.psd(f), 2 * beta**2 / (alpha**2 + w**2), rtol=1e-12)
    # the variance of the OU is beta^2 / (2 alpha), and that is the integral of the one-sided PSD
    assert r.variance() == pytest.approx(beta**2 / (2 * alpha), rel=1e-12)
    assert r.variance() == pytest.approx(88.8 * GC * u, rel=1e-12)
    assert quad(r.psd, 0, np.inf, limit=400)[0] == pytest.approx(r.variance(), rel=1e-8)
    # 0.111*40 ~ pi*sqrt(2) ~ 7.07 x the ISO factor 2 pi n0
    assert 0.111 * 40 / (2 * math.pi * 0.1) == pytest.approx(7.07, abs=0.01)


@pytest.mark.parametrize("model", ["filtered", "iso8608", "eq17"])
def test_scale_enters_squared(model):
    a = _road(model, speed=12.0)
    b = _road(model, speed=12.0, scale=0.5)
    f = np.array([0.3, 1.0, 5.0])
    assert np.allclose(b.psd(f), 0.25 * a.psd(f), rtol=1e-14)
    assert b.variance() == pytest.approx(0.25 * a.variance(), rel=1e-14)
    assert b.band_variance(0.5, 3.0) == pytest.approx(quad(b.psd, 0.5, 3.0)[0], rel=1e-9)


def test_bad_specs_raise():
    with pytest.raises(ValueError):
        RoadSpec("nope")
    with pytest.raises(ValueError):
        RoadSpec(speed=0.0)
    with pytest.raises(ValueError):
        RoadSpec(coherence=1.5)
    with pytest.raises(ValueError):
        RoadSpec(gd0=-1.0)


# ------------------------------------------------------------------------------ generated statistics
@pytest.mark.parametrize("model", ["filtered", "iso8608", "eq17"])
def test_generated_variance_matches_closed_form(model):
    r = _road(model, gd0=GC, speed=20.0, coherence=0.3, delay=2.71 / 20.0)
    # OU models: a long record (40 000 s, statistical error ~0.5 %); iso8608: 2000 s resolving the band
    duration, dt = (2000.0, 0.005) if model == "iso8608" else (40_000.0, 0.02)
    x = r.generate(duration, dt, np.random.default_rng(11))
    rel = x.var(axis=1) / r.variance() - 1.0
    # iso8608 is exact up to the sub-window; the OU models have a statistical error of ~0.5 % (1 sigma)
    assert np.all(np.abs(rel) < 0.025), rel
    assert np.abs(x.mean(axis=1)).max() < 0.02 * math.sqrt(r.variance())


@pytest.mark.parametrize("model", ["filtered", "iso8608", "eq17"])
def test_generated_spectrum_matches_psd(model):
    r = _road(model, gd0=GC, speed=20.0, delay=0.1234)
    fs = 200.0
    x = r.generate(4000.0, 1 / fs, np.random.default_rng(5))
    for row in (0, 2):
        f, p = welch(x[row], fs=fs, nperseg=8192)
        for lo, hi in [(0.5, 2.0), (2.0, 8.0), (8.0, 20.0)]:
            sel = (f >= lo) & (f < hi)
            ratio = np.mean(p[sel]) / np.mean(r.psd(f[sel]))
            assert abs(ratio - 1) < 0.05, (row, lo, hi, ratio)


@pytest.mark.parametrize("model", ["filtered", "iso8608"])
@pytest.mark.parametrize("rho", [0.0, 0.6, 0.996])
def test_left_right_coherence(model, rho):
    r = _road(model, speed=20.0, coherence=rho)
    x = r.generate(20_000.0, 0.01, np.random.default_rng(3))
    assert np.corrcoef(x[0], x[1])[0, 1] == pytest.approx(rho, abs=0.02)
    assert np.corrcoef(x[2], x[3])[0, 1] == pytest.approx(rho, abs=0.02)
    f, s_lr = csd(x[0], x[1], fs=100.0, nperseg=4096)
    _, s_ll = welch(x[0], fs=100.0, nperseg=4096)
    sel = (f > 0.5) & (f < 10)
    assert np.mean(s_lr[sel].real) / np.mean(s_ll[sel]) == pytest.approx(rho, abs=0.03)
    # the right track keeps the one-track variance
    assert x[1].var() / x[0].var() == pytest.approx(1.0, abs=0.05)


def _peak_lag(a, b, max_lag):
    """Lag (samples) maximising the cross-correlation of b against a (b(t) ~ a(t - lag))."""
    n = a.size
    fa = np.fft.rfft(a - a.mean(), 2 * n)
    fb = np.fft.rfft(b - b.mean(), 2 * n)
    xc = np.fft.irfft(np.conj(fa) * fb, 2 * n)
    lags = np.arange(0, max_lag + 1)
    return lags[np.argmax(xc[lags])], xc


@pytest.mark.parametrize("model", ["filtered", "iso8608", "eq17"])
def test_rear_delay_integer(model):
    dt = 0.005
    r = _road(model, speed=20.0, delay=0.15, coherence=0.5)  # 30 samples exactly
    x = r.generate(300.0, dt, np.random.default_rng(8))
    assert np.allclose(x[2, 30:], x[0, :-30], rtol=1e-9, atol=1e-12 * np.abs(x).max())
    assert np.allclose(x[3, 30:], x[1, :-30], rtol=1e-9, atol=1e-12 * np.abs(x).max())
    lag, _ = _peak_lag(x[0], x[2], 200)
    assert lag == 30


@pytest.mark.parametrize("model", ["filtered", "iso8608"])
def test_rear_delay_fractional(model):
    dt = 0.005
    delay = 2.71 / 20.0  # 27.1 samples
    r = _road(model, speed=20.0, delay=delay)
    x = r.generate(2000.0, dt, np.random.default_rng(9))
    lag, xc = _peak_lag(x[0], x[2], 200)
    assert lag in (27, 28)
    # parabolic interpolation of the peak recovers the fractional delay
    y0, y1, y2 = xc[lag - 1], xc[lag], xc[lag + 1]
    frac = lag + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    assert frac * dt == pytest.approx(delay, abs=0.3 * dt)
    # the exact bridge / phase shift keeps the rear's variance (no interpolation loss)
    assert x[2].var() / x[0].var() == pytest.approx(1.0, abs=0.02)


def test_generation_is_seeded():
    r = RoadSpec(speed=20.0, coherence=0.5, delay=0.1)
    a = r.generate(10.0, 0.01, np.random.default_rng(1))
    b = r.generate(10.0, 0.01, np.random.default_rng(1))
    c = r.generate(10.0, 0.01, np.random.default_rng(2))
    assert a.shape == (4, 1000)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_resolve_delay():
    assert resolve_delay("wheelbase", 1.28, 1.43, 1.62, 20.0) == pytest.approx(2.71 / 20.0)
    assert resolve_delay("track", 1.28, 1.43, 1.62, 20.0) == pytest.approx(1.62 / 20.0)
    assert resolve_delay("none", 1.28, 1.43, 1.62, 20.0) == 0.0

    class V:
        l1, l2, track = 1.0, 1.5, 1.6

    assert resolve_delay("wheelbase", V(), 10.0) == pytest.approx(0.25)
    assert resolve_delay("track", V(), speed=10.0) == pytest.approx(0.16)
    with pytest.raises(ValueError):
        resolve_delay("axle", 1.28, 1.43, 1.62, 20.0)
    with pytest.raises(ValueError):
        resolve_delay("wheelbase", 1.28, 1.43, 1.62, 0.0)


# --------------------------------------------------------------------------------------------- pulse
@pytest.mark.parametrize("shape", ["cosine", "triangle"])
def test_pulse_profile(shape):
    p = PulseSpec(shape, height=0.05, length=5.0, speed=20 / 3.6, delay=0.4)
    assert p.duration == pytest.approx(0.5 + 5.0 / (20 / 3.6) + 0.4 + 3.0)
    dt = 1e-4
    t = np.arange(int(p.duration / dt) + 1) * dt
    z = p.profile(t)
    assert z.shape == (4, t.size)
    assert np.array_equal(z[0], z[1]) and np.array_equal(z[2], z[3])
    assert z.max() == pytest.approx(0.05, rel=1e-6)
    t_peak_front = 0.5 + 0.5 * p.traverse_time
    assert t[np.argmax(z[0])] == pytest.approx(t_peak_front, abs=dt)
    assert t[np.argmax(z[2])] == pytest.approx(t_peak_front + 0.4, abs=dt)
    assert np.all(z[:, t < 0.5] == 0) and np.all(z[:, t > 0.5 + p.traverse_time + 0.4] == 0)
    # area under the bump: h L / 2 for both shapes (cosine and triangle)
    area = np.trapezoid(z[0], t) * p.speed
    assert area == pytest.approx(0.05 * 5.0 / 2, rel=1e-4)


def test_pulse_defaults_and_errors():
    p = PulseSpec()
    assert (p.shape, p.height, p.length, p.lead_in, p.settle) == ("cosine", 0.05, 5.0, 0.5, 3.0)
    assert p.speed == pytest.approx(20 / 3.6)
    with pytest.raises(ValueError):
        PulseSpec("square")
    with pytest.raises(ValueError):
        PulseSpec(length=0.0)


def test_band_hz():
    assert RoadSpec("filtered").band_hz() is None
    lo, hi = RoadSpec("iso8608", speed=20.0).band_hz()
    assert (lo, hi) == pytest.approx((0.22, 56.6))

"""Spectral evaluator and struts: fast path vs general 7-DOF solve, closed forms, grid accuracy."""

from __future__ import annotations

import numpy as np
import pytest

from suspbench.physics import spectral
from suspbench.physics.metrics import METRICS
from suspbench.physics.netlist import parse_netlist
from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
from suspbench.physics.vehicle import PAPER_VEHICLE, build_car, passive_car
from tests import psd_oracle

TABLE2_A = {"C1": 8e-3, "L1": 18.8e-3, "R1": 2908.0, "R2": 2984.0, "R3": 2992.0}
V = PAPER_VEHICLE


def road(speed=20.0, coherence=0.0, model="filtered", cls="C"):
    return RoadSpec(
        model=model,
        gd0=ISO_CLASSES[cls],
        speed=speed,
        coherence=coherence,
        delay=resolve_delay("wheelbase", V.l1, V.l2, V.track, speed),
    )


def cars():
    return {
        "passive": passive_car(),
        "series_a": build_car(V, "series", "bridge_a", TABLE2_A),
        "parallel_d": build_car(V, "parallel", "sp_d", TABLE2_A),
    }


@pytest.mark.parametrize("name", ["passive", "series_a", "parallel_d"])
@pytest.mark.parametrize("rho", [0.0, 0.6, 0.996])
def test_fast_path_equals_general_solve(name, rho):
    car = cars()[name]
    r = road(coherence=rho)
    a = spectral.rms(car, r, method="fast")
    b = spectral.rms(car, r, method="general")
    for m in METRICS:
        np.testing.assert_allclose(a[m], b[m], rtol=1e-9, err_msg=m)


def test_track_frf_matches_general_per_track():
    car = cars()["series_a"]
    f = np.geomspace(0.05, 80, 40)
    hs, ha = spectral.track_frf(car, f, None, 0.1355)
    hl, hr = psd_oracle.track_frf_general(car, f, None, 0.1355)
    for j, m in enumerate(METRICS):
        scale = np.max(np.abs(hl[..., j])) + 1e-300
        np.testing.assert_allclose((hs[m] + ha[m]) / 2, hl[..., j], atol=1e-10 * scale, err_msg=m)
        np.testing.assert_allclose((hs[m] - ha[m]) / 2, hr[..., j], atol=1e-10 * scale, err_msg=m)


def test_low_frequency_limit_body_follows_road():
    """Quasi-static: a slow road lift moves the whole car; working space and tyre load vanish."""
    car = cars()["series_a"]
    f = np.array([1e-5])
    h = spectral.wheel_frf(car, f)[0, 0]  # (11, 4)
    s2 = (2j * np.pi * f[0]) ** 2
    # equal lift at all four wheels: body heave displacement -> 1
    assert abs(h[METRICS.index("body_acc")].sum() / s2 - 1) < 1e-6
    for m in ("sws_lf", "sws_rr", "dtl_lr"):
        assert abs(h[METRICS.index(m)].sum()) < 1e-6 * (V.kt if m.startswith("dtl") else 1)


def test_asymmetric_car_general_path_mirror_symmetry():
    """Swap the rear-left and rear-right struts: mirrored outputs swap, symmetric ones stay."""
    base = build_car(V, "series", "bridge_a", TABLE2_A)
    other = build_car(
        V, "series", "bridge_c", {"C1": 8.4e-3, "L1": 3.5e-3, "R1": 857, "R2": 3000, "R3": 1350}
    )
    car1 = base.replace_strut(["rr"], other.struts["rr"])
    car2 = base.replace_strut(["lr"], other.struts["lr"])
    assert not car1.symmetric
    r = road(coherence=0.3)
    a = spectral.rms(car1, r)
    b = spectral.rms(car2, r)
    for m in ("body_acc", "roll_acc", "pitch_acc"):
        assert a[m][0] == pytest.approx(b[m][0], rel=1e-10)
    for left, right in (("sws_lr", "sws_rr"), ("dtl_lr", "dtl_rr"), ("sws_lf", "sws_rf")):
        assert a[left][0] == pytest.approx(b[right][0], rel=1e-10)
    assert a["sws_lr"][0] != pytest.approx(a["sws_rr"][0], rel=1e-3)


def test_passive_equals_parallel_with_no_inerter_and_open_network():
    open_net = parse_netlist("C1 a b 0")
    car = build_car(V, "parallel", open_net, {"b": 0.0})
    a = spectral.rms(car, road(coherence=0.5))
    p = spectral.rms(passive_car(), road(coherence=0.5))
    for m in METRICS:
        np.testing.assert_allclose(a[m], p[m], rtol=1e-12, err_msg=m)


def test_shorted_network_reduces_series_strut_to_passive():
    """R1 = R2 = 0 shorts the port: infinite motor damping locks the inerter, strut = k || c."""
    car = build_car(V, "series", "bridge_a", dict(TABLE2_A, R1=0.0, R2=0.0))
    a = spectral.rms(car, road())
    p = spectral.rms(passive_car(), road())
    for m in METRICS:
        np.testing.assert_allclose(a[m], p[m], rtol=1e-12, err_msg=m)


def test_batch_equals_individual_evaluations():
    car = cars()["series_a"]
    rng = np.random.default_rng(5)
    params = {k: v * rng.uniform(0.2, 2, 6) for k, v in TABLE2_A.items()}
    params["R2"][2] = 0.0
    batch = spectral.rms(car, road(), params)
    for i in range(6):
        one = spectral.rms(car, road(), {k: v[i] for k, v in params.items()})
        for m in METRICS:
            assert batch[m][i] == pytest.approx(one[m][0], rel=1e-12)


def test_params_apply_to_rear_struts_only():
    car = cars()["series_a"]
    a = spectral.rms(car, road(), {"c": np.array([900.0])})  # rear c_r only
    front = spectral.rms(car.replace_strut(["lr", "rr"], car.struts["lr"].with_values({"c": 900.0})), road())
    assert a["sws_lr"][0] == pytest.approx(front["sws_lr"][0], rel=1e-12)


def test_rms_scales_with_amplitude_and_is_linear_in_coherence_power():
    car = cars()["series_a"]
    r1 = spectral.rms(car, road())
    from dataclasses import replace

    r2 = spectral.rms(car, replace(road(), scale=2.5))
    for m in METRICS:
        assert r2[m][0] == pytest.approx(2.5 * r1[m][0], rel=1e-12)
    p0, p1, ph = (spectral.rms(car, road(coherence=c)) for c in (0.0, 1.0, 0.5))
    for m in METRICS:
        assert ph[m][0] ** 2 == pytest.approx(0.5 * (p0[m][0] ** 2 + p1[m][0] ** 2), rel=1e-10)
    # identical tracks: no roll at all
    assert p1["roll_acc"][0] == 0.0


def dense_reference(car, r, params=None, n=200_000):
    """Independent reference: the output PSD sampled pointwise (|H|^2 with the delay inside) on a dense
    log grid, trapezoid rule, no Filon weights, no refinement, no tail correction (grid to 1e5 Hz)."""
    f = np.geomspace(1e-4, 1e5, n)
    band = r.band_hz()
    if band is not None:
        f = np.unique(np.concatenate([f, band]))
    psd = psd_oracle.output_psd(car, r, f, params)
    var = np.einsum("bfk,f->bk", psd, spectral.trapezoid_weights(f))
    return {m: np.sqrt(var[:, j]) for j, m in enumerate(METRICS)}


@pytest.mark.parametrize("model", ["filtered", "iso8608", "eq17"])
@pytest.mark.parametrize("speed", [20 / 3.6, 20.0])
@pytest.mark.parametrize("name", ["passive", "series_a"])
def test_default_grid_within_half_percent_of_40000_points(model, speed, name):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = road(speed=speed, coherence=0.9, model=model)
    car = cars()[name]
    ref = dense_reference(car, r, n=40_000)
    fast = spectral.rms(car, r)
    for m in METRICS:
        assert fast[m][0] == pytest.approx(ref[m][0], rel=5e-3), m


@pytest.mark.parametrize("speed", [20 / 3.6, 20.0])
def test_accuracy_on_sharp_and_oscillating_integrands(speed):
    """The cases an optimiser exploits when the quadrature is poor: a high-Q parallel L-C network
    (Q ~ 1800, a 0.006 Hz wide resonance at 10.5 Hz) and the front/rear delay oscillation (period
    1/tau = 2 Hz at 20 km/h, unresolved by a 4 % log grid above ~25 Hz). Ratios to passive must be
    right to 1e-4 (rms_ratio, measured <= 2.3e-5), each RMS to 0.1 %."""
    car = cars()["series_a"]
    pas = passive_car()
    r = road(speed=speed, coherence=0.0)
    params = {
        "C1": np.array([5.40301e-3, 2.53766e-4, 8e-3]),
        "L1": np.array([42.3067e-3, 35.1141e-3, 18.8e-3]),
        "R1": np.array([0.0, 0.0, 2908.0]),
        "R2": np.array([4983.5, 60.6401, 2984.0]),
        "R3": np.array([0.0, 0.0, 2992.0]),
    }
    ref = dense_reference(car, r, params)
    ref_p = dense_reference(pas, r)
    ratio = spectral.rms_ratio(car, pas, r, params)
    got, got_p = spectral.rms(car, r, params), spectral.rms(pas, r)
    for m in ("body_acc", "pitch_acc", "roll_acc", "sws_lr", "dtl_lr", "sws_lf", "dtl_lf"):
        want = ref[m] / ref_p[m][0]
        # the ratio on shared nodes: the vehicle modes' quadrature error cancels
        np.testing.assert_allclose(ratio[m], want, rtol=1e-4, err_msg=m)
        # separate evaluations: each RMS within 0.1 %
        np.testing.assert_allclose(got[m], ref[m], rtol=1e-3, err_msg=m)
        np.testing.assert_allclose(got_p[m], ref_p[m], rtol=1e-3, err_msg=m)


def test_filon_weights_known_integrals():
    """int_a^b g(f) e^{-j 2 pi f tau} df, g linear, on an uneven grid: exact; tau = 0: trapezoid."""
    f = np.sort(np.concatenate([[0.0, 7.0], np.random.default_rng(0).uniform(0, 7, 50)]))
    tau = 0.37
    t = -2 * np.pi * tau  # e^{i t f}
    g = 2.0 + 3.0 * f
    # int (2 + 3 f) e^{i t f} df = [(2 + 3f) e^{itf} / (it)] - 3 [e^{itf} / (it)^2]
    F = lambda x: (2 + 3 * x) * np.exp(1j * t * x) / (1j * t) - 3 * np.exp(1j * t * x) / (1j * t) ** 2  # noqa: E731
    np.testing.assert_allclose(spectral.filon_weights(f, tau) @ g, F(7.0) - F(0.0), rtol=1e-8)
    np.testing.assert_allclose(spectral.filon_weights(f, 0.0), spectral.trapezoid_weights(f), rtol=1e-12)
    tiny = spectral.filon_weights(f, 1e-9) @ g  # the small-x series branch
    np.testing.assert_allclose(tiny, np.trapezoid(g, f), rtol=1e-6)


def test_passive_networks_are_stable():
    """Positive R, L, C and k, c, b give a positive-real strut: every pole in the left half-plane."""
    car = cars()["series_a"]
    rng = np.random.default_rng(2)
    params = {k: v * rng.uniform(0, 3, 50) for k, v in TABLE2_A.items()}
    params["R1"][:5] = 0.0
    assert spectral.is_stable(car, params).all()

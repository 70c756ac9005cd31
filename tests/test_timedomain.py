"""The time evaluator: state space vs the spectral solver, exact discretisation, statics, pulses."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from suspbench.physics import timedomain as td
from suspbench.physics.metrics import METRICS
from suspbench.physics.road import PulseSpec, RoadSpec, resolve_delay
from suspbench.physics.timedomain import (
    frequency_response,
    pulse_p2p,
    pulse_response,
    random_rms,
    simulate,
    solve_ivp_rms,
    split_admittance,
    state_space,
)
from suspbench.physics.vehicle import PAPER_VEHICLE, build_car, passive_car

TABLE2_A = {"C1": 8e-3, "L1": 18.8e-3, "R1": 2908.0, "R2": 2984.0, "R3": 2992.0}


def _car(layout: str, network: str = "bridge_a", values=None):
    if layout == "passive":
        return passive_car(PAPER_VEHICLE)
    return build_car(PAPER_VEHICLE, layout, network, dict(TABLE2_A if values is None else values))


def _road(speed=20.0, coherence=0.5, model="filtered"):
    return RoadSpec(
        model, speed=speed, coherence=coherence, delay=resolve_delay("wheelbase", PAPER_VEHICLE, speed)
    )


# ------------------------------------------------------------------------------------------- split
def test_split_simple_struts():
    sp = split_admittance([1800.0, 25000.0], [1.0, 0.0])  # c + k/s
    assert (sp.q1, sp.q0, sp.r, sp.order) == (0.0, 1800.0, 25000.0, 0)
    sp = split_admittance([308.0, 1500.0, 22000.0], [1.0, 0.0])  # b s + c + k/s
    assert sp.q1 == pytest.approx(308.0) and sp.q0 == pytest.approx(1500.0) and sp.r == pytest.approx(22000.0)
    # k || (c in series with k2): k/s + c k2 / (c s + k2)
    k, c, k2 = 2e4, 1e3, 5e4
    num = np.polyadd(np.polymul([k], [c, k2]), np.polymul([c * k2], [1.0, 0.0]))
    sp = split_admittance(num, np.polymul([1.0, 0.0], [c, k2]))
    assert sp.r == pytest.approx(k) and sp.q0 == pytest.approx(0.0, abs=1e-9) and sp.order == 1
    s = 2j * np.pi * np.logspace(-2, 3, 50)
    assert np.allclose(sp(s), k / s + c * k2 / (c * s + k2), rtol=1e-12)


def test_split_rejects_unrealisable():
    with pytest.raises(ValueError, match="faster than s"):
        split_admittance([1.0, 0.0, 0.0], [1.0])
    with pytest.raises(ValueError, match="multiple pole"):
        split_admittance([1.0, 1.0], [1.0, 0.0, 0.0])


@pytest.mark.parametrize("layout", ["series", "parallel"])
@pytest.mark.parametrize("network", ["bridge_a", "bridge_b", "bridge_c", "sp_d", "sp_e", "sp_f"])
def test_split_reproduces_strut_admittance(layout, network):
    strut = _car(layout, network).struts["lr"]
    rat = strut.rational()
    sp = split_admittance(rat.num, rat.den)
    s = 2j * np.pi * np.logspace(-3, 3.5, 200)
    y = strut.admittance(s)[0]
    assert np.max(np.abs(sp(s) - y) / np.abs(y)) < 1e-10
    assert sp.r == pytest.approx(PAPER_VEHICLE.kr, rel=1e-9)  # the parallel spring k_r
    if layout == "parallel":
        assert sp.q1 >= PAPER_VEHICLE.b * (1 - 1e-12)  # inerter b (+ any inerter-like network part)


# ------------------------------------------------------------------------------ frequency response
def _frf_cases():
    asym = _car("series")
    asym = asym.replace_strut(["rr"], _car("parallel", "bridge_b").struts["rr"])
    return {
        "passive": _car("passive"),
        "series_a": _car("series"),
        "parallel_a": _car("parallel"),
        "series_sp_d": _car("series", "sp_d"),
        "asymmetric": asym,
    }


@pytest.mark.parametrize("name", list(_frf_cases()))
def test_frequency_response_matches_spectral_wheel_frf(name):
    spectral = pytest.importorskip("suspbench.physics.spectral")
    car = _frf_cases()[name]
    f = np.geomspace(0.01, 500.0, 400)
    h_ss = frequency_response(state_space(car), f)
    h_nodal = spectral.wheel_frf(car, f)[0]
    assert h_ss.shape == h_nodal.shape == (f.size, len(METRICS), 4)
    rel = np.abs(h_ss - h_nodal) / np.abs(h_nodal)
    assert np.max(rel) < 1e-8, np.max(rel)


def test_state_space_structure():
    ss = state_space(_car("series"))
    assert ss.outputs == METRICS and ss.inputs == ("q_lf", "q_rf", "q_lr", "q_rr")
    assert ss.A.shape == (ss.n_states, ss.n_states) and ss.B.shape == (ss.n_states, 4)
    assert ss.C.shape == (11, ss.n_states) and ss.D.shape == (11, 4)
    assert ss.n_states > 14  # the network adds filter states
    assert np.all(np.linalg.eigvals(ss.A).real < 0)
    assert state_space(_car("passive")).n_states == 14


def test_params_override_network_values():
    car = _car("series")
    f = np.array([0.5, 2.0, 9.0])
    over = {"R2": 300.0, "R3": 300.0}
    values = dict(TABLE2_A, **over)
    h1 = frequency_response(state_space(car, over), f)
    h2 = frequency_response(state_space(_car("series", values=values)), f)
    assert np.allclose(h1, h2, rtol=1e-12)
    assert not np.allclose(h1, frequency_response(state_space(car), f), rtol=1e-3)


# ------------------------------------------------------------------------------ exact discretisation
@pytest.mark.parametrize("hold", ["foh", "zoh"])
def test_discretisation_is_exact(hold):
    """A coarse-step run equals a 50x finer run of the same (interpolated / held) input."""
    ss = state_space(_car("series"))
    rng = np.random.default_rng(0)
    dt, k = 5e-3, 50
    q = np.cumsum(rng.standard_normal((4, 400)), axis=1) * 1e-3
    coarse = simulate(ss, q, dt, hold=hold, x0="zero")
    t_c = np.arange(q.shape[1]) * dt
    t_f = np.arange((q.shape[1] - 1) * k + 1) * (dt / k)
    if hold == "foh":
        q_f = np.stack([np.interp(t_f, t_c, row) for row in q])
    else:
        q_f = np.repeat(q, k, axis=1)[:, : t_f.size]
    fine = simulate(ss, q_f, dt / k, hold=hold, x0="zero")[:, ::k]
    # outputs with a direct feed-through (accelerations, tyre load) sample the fine input identically
    scale = np.abs(coarse).max(axis=1, keepdims=True)
    assert np.max(np.abs(coarse - fine) / scale) < 1e-8


def test_modal_and_plain_recursion_agree(monkeypatch):
    ss = state_space(_car("series"))
    q = _road().generate(4.0, 1e-3, np.random.default_rng(1))
    y_modal = simulate(ss, q, 1e-3)
    monkeypatch.setattr(td, "MODAL_COND_LIMIT", 0.0)
    y_plain = simulate(ss, q, 1e-3)
    scale = np.abs(y_plain).max(axis=1, keepdims=True)
    assert np.max(np.abs(y_modal - y_plain) / scale) < 1e-9


# ----------------------------------------------------------------------------------------- statics
@pytest.mark.parametrize("layout", ["passive", "series", "parallel"])
def test_constant_road_lift_gives_no_working_space_or_tyre_load(layout):
    ss = state_space(_car(layout))
    idx_sws = [METRICS.index(f"sws_{c}") for c in ("lf", "rf", "lr", "rr")]
    idx_dtl = [METRICS.index(f"dtl_{c}") for c in ("lf", "rf", "lr", "rr")]
    lift = np.full((4, 2000), 0.03)
    y = simulate(ss, lift, 5e-3)  # starting at rest on the lifted road
    assert np.max(np.abs(y[idx_sws])) < 1e-12
    assert np.max(np.abs(y[idx_dtl])) < 1e-7  # N (K_t = 192 kN/m times rounding)
    assert np.max(np.abs(y[:3])) < 1e-9
    # a road plane (heave + roll + pitch of the ground) also leaves the struts and tyres unloaded
    v = PAPER_VEHICLE
    plane = np.array([0.02 + v.lever(c)[0] * 0.01 + v.lever(c)[1] * 0.005 for c in ("lf", "rf", "lr", "rr")])
    y = simulate(ss, np.repeat(plane[:, None], 200, axis=1), 5e-3)
    assert np.max(np.abs(y[idx_sws])) < 1e-12 and np.max(np.abs(y[idx_dtl])) < 1e-7
    # a step lift from rest settles to zero working space and tyre load
    step = np.zeros((4, 6000))
    step[:, 10:] = 0.03
    y = simulate(ss, step, 5e-3, x0="zero")
    assert np.max(np.abs(y[idx_sws, -1])) < 1e-6 and np.max(np.abs(y[idx_dtl, -1])) < 1e-2
    assert np.max(np.abs(y[idx_sws])) > 1e-3  # it did move


# ------------------------------------------------------------------------------ random-road RMS
@pytest.mark.parametrize("layout", ["passive", "series"])
def test_random_rms_matches_spectral_rms(layout):
    spectral = pytest.importorskip("suspbench.physics.spectral")
    car = _car(layout)
    road = _road(coherence=0.5)
    ref = spectral.rms(car, road)
    # 3 x 600 s at 2 ms: the statistical scatter of the mean square is ~0.7 % (1 sigma) for the
    # working spaces; dt = 2 ms keeps the sampled-road bias (a sinc^2 spectral factor) below 0.3 %
    runs = [random_rms(car, road, duration=600.0, dt=2e-3, seed=s) for s in range(3)]
    for m in METRICS:
        t_rms = math.sqrt(np.mean([r[m] ** 2 for r in runs]))
        assert t_rms == pytest.approx(float(ref[m][0]), rel=0.02), m


def test_random_rms_iso8608_matches_spectral_rms():
    spectral = pytest.importorskip("suspbench.physics.spectral")
    car = _car("series")
    road = _road(coherence=0.9, model="iso8608")
    ref = spectral.rms(car, road)
    t = random_rms(car, road, duration=600.0, dt=2e-3, seed=4)
    for m in METRICS:
        assert t[m] == pytest.approx(float(ref[m][0]), rel=0.02), m


def test_zoh_inflates_tyre_load_at_5ms_and_foh_does_not():
    spectral = pytest.importorskip("suspbench.physics.spectral")
    car = _car("series")
    road = _road(coherence=0.5)
    ref = spectral.rms(car, road)
    foh = random_rms(car, road, duration=600.0, dt=5e-3, seed=7, hold="foh")
    zoh = random_rms(car, road, duration=600.0, dt=5e-3, seed=7, hold="zoh")
    for m in ("dtl_lf", "dtl_lr"):
        assert zoh[m] / foh[m] > 1.03, (m, zoh[m] / foh[m])
        assert foh[m] == pytest.approx(float(ref[m][0]), rel=0.02)


def test_random_rms_is_seeded_and_discards_warmup():
    car, road = _car("passive"), _road()
    a = random_rms(car, road, duration=2.0, dt=5e-3, seed=3)
    b = random_rms(car, road, duration=2.0, dt=5e-3, seed=3)
    c = random_rms(car, road, duration=2.0, dt=5e-3, seed=4)
    assert a == b and a != c
    assert set(a) == set(METRICS)


def test_solve_ivp_baseline_agrees_with_simulate():
    car, road = _car("passive"), _road()
    a = random_rms(car, road, duration=2.0, dt=5e-3, seed=2, discard=0.5)
    b = solve_ivp_rms(car, road, duration=2.0, dt=5e-3, seed=2, discard=0.5)
    for m in METRICS:
        assert b[m] == pytest.approx(a[m], rel=1e-4), m


def test_solve_ivp_rms_is_random_rms_with_an_ode_solver():
    """One road run, two solvers: the baseline is random_rms(solver=<solve_ivp method>), to the bit."""
    car, road = _car("passive"), _road()
    run = dict(duration=0.5, dt=5e-3, seed=5, discard=0.1)
    assert solve_ivp_rms(car, road, method="LSODA", **run) == random_rms(car, road, solver="LSODA", **run)
    assert random_rms(car, road, solver="LSODA", **run) != random_rms(car, road, **run)


# --------------------------------------------------------------------------------------------- pulse
def _quarter_car_vehicle():
    """A 7-DOF car that under equal inputs at all wheels is four copies of one quarter car."""
    v = PAPER_VEHICLE
    return dataclasses.replace(v, l1=1.35, l2=1.35, mu_r=v.mu_f, kr=v.kf, cr=v.cf)


@pytest.mark.parametrize("shape", ["cosine", "triangle"])
def test_pulse_p2p_quarter_car_limit(shape):
    v = _quarter_car_vehicle()
    car = passive_car(v)
    pulse = PulseSpec(shape, height=0.05, length=5.0, speed=20 / 3.6, delay=0.0)
    p2p = pulse_p2p(car, pulse, dt=1e-3)
    assert p2p["roll_acc"] < 1e-9 and p2p["pitch_acc"] < 1e-6
    assert p2p["sws_lf"] == pytest.approx(p2p["sws_rr"], rel=1e-9)

    # reference: the 2-DOF quarter car (ms/4) integrated to tight tolerance on the continuous bump
    m, mu, k, c, kt = v.ms / 4, v.mu_f, v.kf, v.cf, v.kt
    tb = pulse.traverse_time

    def road(t):
        return float(pulse.bump(np.array((t - pulse.lead_in) * pulse.speed)))

    def rhs(t, x):
        z, zu, dz, dzu = x
        f = k * (zu - z) + c * (dzu - dz)
        return [dz, dzu, f / m, (kt * (road(t) - zu) - f) / mu]

    t_eval = np.arange(0.0, pulse.duration, 2.5e-4)
    sol = solve_ivp(
        rhs,
        (0, t_eval[-1]),
        [0, 0, 0, 0],
        method="DOP853",
        rtol=1e-11,
        atol=1e-13,
        t_eval=t_eval,
        max_step=tb / 400,
    )
    z, zu, dz, dzu = sol.y
    qr = pulse.bump((t_eval - pulse.lead_in) * pulse.speed)
    acc = (k * (zu - z) + c * (dzu - dz)) / m
    ref = {"body_acc": np.ptp(acc), "sws_lf": np.ptp(zu - z), "dtl_lf": np.ptp(kt * (qr - zu))}
    for name, val in ref.items():
        assert p2p[name] == pytest.approx(val, rel=5e-4), name
    assert p2p["body_acc"] > 1.0  # a real bump response


def test_pulse_response_shapes_and_rear_delay():
    car = _car("series")
    delay = resolve_delay("wheelbase", PAPER_VEHICLE, 20 / 3.6)
    pulse = PulseSpec(speed=20 / 3.6, delay=delay)
    t, ys = pulse_response(car, pulse, dt=1e-3)
    assert set(ys) == set(METRICS) and all(v.shape == t.shape for v in ys.values())
    assert t[-1] == pytest.approx(pulse.duration, abs=1e-3)
    # the rear working space starts moving about `delay` after the front one
    t_front = t[np.argmax(np.abs(ys["sws_lf"]) > 1e-4)]
    t_rear = t[np.argmax(np.abs(ys["sws_lr"]) > 1e-4)]
    assert t_rear - t_front == pytest.approx(delay, abs=0.05)
    # at rest again at the end
    assert abs(ys["sws_lr"][-1]) < 0.1 * np.ptp(ys["sws_lr"])

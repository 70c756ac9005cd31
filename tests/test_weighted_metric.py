"""The ISO 2631-1 weighted metrics (``body_acc_wk``, ``roll_acc_we``, ``pitch_acc_we``), computed on request.

* the exact route (the car's state space cascaded with the weighting's, modal sum / Lyapunov) against
  the dense frequency grid (|W|^2 times the output PSD) and a long time-domain run (filter_signal);
* a white-noise known answer against ``weighting.weighted_rms_from_psd``;
* the direction of the weighting on the paper's car (W_k attenuates its body-mode band);
* opt-in: the eleven metrics are unchanged and returned alone unless an extra metric is asked for;
* the objective, ``suspbench evaluate --json`` and ``suspbench metrics`` on a measured record.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from suspbench import measured
from suspbench.cli import app
from suspbench.config.build import build_experiment
from suspbench.config.loader import load_config
from suspbench.optimise.objective import Objective
from suspbench.physics import exact, spectral, timedomain, weighting
from suspbench.physics.metrics import EXTRA_METRICS, METRICS
from suspbench.physics.road import ISO_CLASSES, RoadSpec
from suspbench.physics.vehicle import passive_car

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
TABLE2_A = {"C1": 8e-3, "L1": 18.8e-3, "R1": 2908.0, "R2": 2984.0, "R3": 2992.0}
DENSE = spectral.log_grid(1e-4, 1e5, 20000)


@pytest.fixture(scope="module")
def bridge():
    """configs/bridge_a.yaml: its car (bridge (a) rear struts, Table 2), passive car and road."""
    return build_experiment(load_config(str(CONFIGS / "bridge_a.yaml"), []))


def _cars(bridge):
    return {"passive": bridge.passive, "bridge_a": bridge.car}


@pytest.mark.parametrize("which", ["passive", "bridge_a"])
@pytest.mark.parametrize("coherence", [0.0, 0.6])
def test_exact_route_equals_the_grid(bridge, which, coherence):
    car = _cars(bridge)[which]
    road = RoadSpec("filtered", ISO_CLASSES["C"], 20 / 3.6, coherence=coherence, delay=bridge.road.delay)
    grid = spectral.rms(car, road, grid=DENSE, metrics=EXTRA_METRICS)
    for method in ("split", "full"):
        ex = exact.rms(car, road, method=method, metrics=EXTRA_METRICS)
        for m in EXTRA_METRICS:
            assert ex[m][0] > 0
            assert ex[m][0] == pytest.approx(grid[m][0], rel=1e-4), (method, m)
    # the weighting matters: the weighted and the plain metric differ well beyond that tolerance
    assert abs(grid["body_acc_wk"][0] / grid["body_acc"][0] - 1) > 0.05


def test_exact_route_batched_equals_one_by_one_and_lyapunov(bridge, monkeypatch):
    rng = np.random.default_rng(5)
    params = {k: v * rng.uniform(0.3, 2.0, 12) for k, v in TABLE2_A.items()}
    batch = exact.rms(bridge.car, bridge.road, params, metrics=["body_acc_wk"])
    for i in (0, 7):
        alone = exact.rms(
            bridge.car, bridge.road, {k: v[i : i + 1] for k, v in params.items()}, metrics=["body_acc_wk"]
        )
        assert batch["body_acc_wk"][i] == pytest.approx(alone["body_acc_wk"][0], rel=1e-12)
    # every set by the Schur / Bartels-Stewart route instead of the modal sum: the same numbers
    monkeypatch.setattr(
        exact,
        "modal_variance_batch",
        lambda part, *a: (np.zeros(len(part.bad)), np.zeros(len(part.bad), bool)),
    )
    lyap = exact.rms(bridge.car, bridge.road, params, metrics=["body_acc_wk"])
    np.testing.assert_allclose(lyap["body_acc_wk"], batch["body_acc_wk"], rtol=1e-9)


def test_unrealisable_set_is_nan_in_the_weighted_metric_too(bridge):
    params = {k: np.array([v, v]) for k, v in TABLE2_A.items()}
    polys = spectral.strut_polys(bridge.car, params)
    polys["lr"][1][1] = 0.0  # second set: an identically zero denominator (a rigid strut)
    out = exact.rms(bridge.car, bridge.road, params, polys=polys, metrics=["body_acc_wk"])
    assert np.isfinite(out["body_acc_wk"][0]) and np.isnan(out["body_acc_wk"][1])
    assert np.isnan(out["body_acc"][1])


@pytest.mark.parametrize("which", ["passive", "bridge_a"])
def test_time_domain_agrees(bridge, which):
    """filter_signal on the simulated accelerations: 200 s at 2 ms (statistical tolerance; the ratio to
    the unweighted RMS of the same record scatters far less than either)."""
    car = _cars(bridge)[which]
    ex = exact.rms(car, bridge.road, metrics=EXTRA_METRICS)
    td = timedomain.random_rms(car, bridge.road, duration=200.0, dt=2e-3, seed=11, metrics=EXTRA_METRICS)
    assert td["body_acc_wk"] == pytest.approx(ex["body_acc_wk"][0], rel=0.03)
    ratio_td = td["body_acc_wk"] / td["body_acc"]
    ratio_ex = ex["body_acc_wk"][0] / ex["body_acc"][0]
    assert ratio_td == pytest.approx(ratio_ex, rel=0.01)
    for m in ("roll_acc_we", "pitch_acc_we"):
        assert td[m] == pytest.approx(ex[m][0], rel=0.1)
    assert set(td) == set(METRICS) | set(EXTRA_METRICS)
    plain = timedomain.random_rms(car, bridge.road, duration=20.0, dt=2e-3, seed=11)
    assert list(plain) == list(METRICS)


def test_white_noise_known_answer():
    """A flat acceleration PSD through the exact route: (1/2 pi) int |W_k(j w)|^2 S dw.

    The input is an Ornstein-Uhlenbeck process with a pole at 1e5 rad/s (16 kHz), flat to 1e-6 over
    the band where W_k is not negligible; as the output of a part with no state (y = u), it goes
    through the cascaded W_k states and the modal sum of the exact evaluator."""
    alpha = 1e5
    beta = alpha  # one-sided PSD 2 beta^2/(alpha^2 + w^2): 2 per Hz (unit-intensity white) below alpha
    bsz, m = 1, 1
    part = exact.PartModel(
        np.zeros((bsz, 0, 0)),
        np.zeros((bsz, 0, m)),
        np.zeros((bsz, 0, m)),
        np.zeros((bsz, 1, 0)),
        np.ones((bsz, 1, m)),
        np.zeros((bsz, 1, m)),
        ("acc",),
        np.zeros(bsz, dtype=bool),
    )
    aug = exact.weighted_part(part, "acc", "Wk")
    mix = np.array([[1.0]])
    var, trusted = exact.modal_variance_batch(aug, alpha, beta, mix, 0.3)
    assert trusted[0]
    lyap = exact.lyapunov_variance(aug, 0, alpha, beta, mix, 0.3)[0]
    assert var[0] == pytest.approx(lyap, rel=1e-9)
    # one-sided PSD per Hz of the input: 2 beta^2 / (alpha^2 + (2 pi f)^2), flat (= 2) in W_k's band
    f = np.geomspace(1e-4, 1e5, 200001)
    psd = 2.0 * beta**2 / (alpha**2 + (2 * np.pi * f) ** 2)
    quad = weighting.weighted_rms_from_psd("Wk", f, psd)
    assert math.sqrt(var[0]) == pytest.approx(quad, rel=1e-5)
    white = weighting.weighted_rms_from_psd("Wk", f, np.full(f.size, 2.0))
    assert math.sqrt(var[0]) == pytest.approx(white, rel=1e-5)
    # and a plainly wrong weighting is told apart
    assert abs(math.sqrt(var[0]) / weighting.weighted_rms_from_psd("Wd", f, psd) - 1) > 0.1


def test_wk_attenuates_the_paper_cars_body_acceleration():
    """Class C at 20 km/h: the body acceleration is dominated by the body modes near 1.1 Hz, where
    |W_k| = 0.48 (Table 3); |W_k| exceeds 1 only a little (max 1.04, near 6 Hz) and falls below 0.5 Hz
    and above 12.5 Hz, so the weighted RMS is the smaller."""
    f = np.geomspace(0.01, 1000, 20001)
    mag = weighting.magnitude("Wk", f)
    assert 1.0 < mag.max() < 1.06 and 3.0 < f[mag.argmax()] < 10.0
    assert weighting.magnitude("Wk", 1.1) < 0.5
    car = passive_car()
    road = RoadSpec("filtered", ISO_CLASSES["C"], 20 / 3.6)
    out = exact.stationary_rms(car, road, metrics=["body_acc_wk"])
    assert 0.0 < out["body_acc_wk"][0] < out["body_acc"][0]
    assert out["body_acc_wk"][0] / out["body_acc"][0] < 0.95


def test_the_extra_metrics_are_opt_in():
    car = passive_car()
    road = RoadSpec("filtered", ISO_CLASSES["C"], 20 / 3.6, delay=0.5)
    iso = RoadSpec("iso8608", ISO_CLASSES["C"], 20 / 3.6, delay=0.5)
    for r, ev in ((road, "auto"), (road, "grid"), (iso, "auto")):
        plain = exact.stationary_rms(car, r, evaluator=ev)
        assert list(plain) == list(METRICS)
        both = exact.stationary_rms(car, r, evaluator=ev, metrics=["body_acc_wk", "sws_lr"])
        assert list(both) == list(METRICS) + ["body_acc_wk"]
        for m in METRICS:
            assert both[m].tobytes() == plain[m].tobytes()
    with pytest.raises(ValueError, match="body_acc_wx"):
        exact.stationary_rms(car, road, metrics=["body_acc_wx"])


def test_objective_takes_the_weighted_metric(bridge):
    names = tuple(TABLE2_A)
    passive_rms = {k: float(v[0]) for k, v in exact.stationary_rms(bridge.passive, bridge.road).items()}
    assert "body_acc_wk" not in passive_rms
    obj = Objective(
        bridge.car, bridge.road, names, passive_rms, {"body_acc_wk": 1.0}, reference=bridge.passive
    )
    X = np.array([[TABLE2_A[n] for n in names]])
    f, viol = obj(X)
    want = (
        exact.rms(bridge.car, bridge.road, metrics=["body_acc_wk"])["body_acc_wk"][0]
        / exact.rms(bridge.passive, bridge.road, metrics=["body_acc_wk"])["body_acc_wk"][0]
    )
    assert f[0] == pytest.approx(want, rel=1e-12)
    assert viol[0] == pytest.approx(max(0.0, want - 1 - 1e-9), abs=1e-15)
    grid = Objective(
        bridge.car,
        bridge.road,
        names,
        passive_rms,
        {"body_acc_wk": 1.0},
        reference=bridge.passive,
        evaluator="grid",
    )
    assert grid(X)[0][0] == pytest.approx(want, rel=1e-3)
    with pytest.raises(ValueError, match="needs its passive RMS"):
        Objective(bridge.car, bridge.road, names, passive_rms, {"body_acc_wk": 1.0})
    with pytest.raises(ValueError, match="objective term"):
        Objective(bridge.car, bridge.road, names, passive_rms, {"body_acc_wx": 1.0})


def test_evaluate_json_has_the_weighted_rms():
    res = CliRunner().invoke(app, ["evaluate", str(CONFIGS / "bridge_a.yaml"), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    for case in ("passive", "candidate"):
        v = out[case]["rms"]["body_acc_wk"]
        assert v is not None and math.isfinite(v) and 0 < v < out[case]["rms"]["body_acc"]
        assert "body_acc_wk" not in out[case]["p2p"]
    p, c = out["passive"]["rms"]["body_acc_wk"], out["candidate"]["rms"]["body_acc_wk"]
    assert out["change_pct"]["rms"]["body_acc_wk"] == pytest.approx(100 * (c - p) / p, rel=1e-12)
    table = CliRunner().invoke(app, ["evaluate", str(CONFIGS / "bridge_a.yaml")])
    assert table.exit_code == 0 and "body_acc_wk" in table.stdout


def test_measured_record_gets_the_weighted_rms(tmp_path):
    fs, n = 200.0, 4000
    t = np.arange(n) / fs
    rng = np.random.default_rng(9)
    acc = np.sin(2 * np.pi * 1.0 * t) + 0.3 * rng.standard_normal(n)
    path = tmp_path / "m.csv"
    lines = ["time,body_acc,sws_lr"] + [
        f"{a:.12g},{b:.12g},{c:.12g}" for a, b, c in zip(t, acc, 0.01 * acc, strict=True)
    ]
    path.write_text("\n".join(lines) + "\n")
    m = measured.measure(path)
    assert [s.metric for s in m.series] == ["body_acc", "sws_lr"]
    (wk,) = m.weighted
    assert wk.metric == "body_acc_wk" and wk.unit == "m/s^2" and wk.column == "body_acc"
    want = weighting.filter_signal("Wk", acc, fs, initial="steady")
    assert wk.rms == pytest.approx(float(np.sqrt(np.mean(want**2))), rel=1e-9)
    assert wk.rms < m.series[0].rms  # 1 Hz: |W_k| = 0.48
    assert [r[0] for r in measured.measured_table(m).rows] == ["body_acc", "sws_lr", "body_acc_wk"]
    assert m.to_dict()["metrics"]["body_acc_wk"]["rms"] == wk.rms
    assert not measured.measure(path, weighted=False).weighted
    no_acc = tmp_path / "n.csv"
    no_acc.write_text(
        "\n".join(["time,sws_lr"] + [f"{a:.12g},{b:.12g}" for a, b in zip(t, acc, strict=True)])
    )
    assert not measured.measure(no_acc).weighted
    res = CliRunner().invoke(app, ["metrics", str(path), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["metrics"]["body_acc_wk"]["rms"] == pytest.approx(wk.rms, rel=1e-12)


def test_filter_signal_steady_start():
    """``initial="steady"``: a constant record gives zero (the high-pass's steady state), from rest it
    gives the start-up step; both agree once the transient has decayed."""
    fs = 200.0
    x = np.full(4000, 3.0) + np.sin(2 * np.pi * 2.0 * np.arange(4000) / fs)
    steady = weighting.filter_signal("Wk", np.full(400, 3.0), fs, initial="steady")
    assert np.max(np.abs(steady)) < 1e-9
    rest = weighting.filter_signal("Wk", np.full(400, 3.0), fs)
    assert np.max(np.abs(rest)) > 0.1
    a, b = weighting.filter_signal("Wk", x, fs), weighting.filter_signal("Wk", x, fs, initial="steady")
    np.testing.assert_allclose(a[-1000:], b[-1000:], atol=1e-6)
    two = weighting.filter_signal("Wk", np.stack([x, 2 * x], axis=1), fs, axis=0, initial="steady")
    np.testing.assert_allclose(two[:, 1], 2 * b, rtol=1e-12, atol=1e-12)

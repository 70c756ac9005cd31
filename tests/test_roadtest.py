"""The virtual road test: spatial road, the scatter of a 10 s RMS against its closed form, pairing,
the power formula, runner reproducibility, the CLI and the claim evidence."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy import linalg
from typer.testing import CliRunner

from suspbench import roadtest as rr
from suspbench.cli import app
from suspbench.errors import UserError
from suspbench.physics import roadtest as rt
from suspbench.physics import spectral
from suspbench.physics import timedomain as td
from suspbench.physics.metrics import METRICS
from suspbench.physics.road import PulseSpec, RoadSpec, resolve_delay
from suspbench.physics.vehicle import PAPER_VEHICLE, build_car, passive_car

runner = CliRunner()
TABLE2_A = {"C1": 8e-3, "L1": 18.8e-3, "R1": 2908.0, "R2": 2984.0, "R3": 2992.0}
V = 20.0 / 3.6
DT = 0.005


def _road(delay: str = "wheelbase", coherence: float = 0.0, model: str = "filtered") -> RoadSpec:
    return RoadSpec(model, speed=V, coherence=coherence, delay=resolve_delay(delay, PAPER_VEHICLE, V))


@pytest.fixture(scope="module")
def passive():
    return rt.prepare_car(passive_car(PAPER_VEHICLE), DT)


@pytest.fixture(scope="module")
def bridge():
    return rt.prepare_car(build_car(PAPER_VEHICLE, "series", "bridge_a", TABLE2_A), DT)


# ----------------------------------------------------------------------------------------- the road
def test_ou_at_matches_the_plain_recursion_across_blocks():
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.uniform(0.01, 3.0, 2000))  # a * x reaches ~3000: several re-referenced blocks
    a, sigma = 1.0, 0.02
    eps = rng.standard_normal(x.size)
    z = rt.ou_at(x, a, sigma, eps)
    ref = np.empty_like(z)
    ref[0] = sigma * eps[0]
    for i in range(1, x.size):
        phi = math.exp(-a * (x[i] - x[i - 1]))
        ref[i] = phi * ref[i - 1] + sigma * math.sqrt(1 - phi * phi) * eps[i]
    np.testing.assert_allclose(z, ref, rtol=1e-10, atol=1e-15)


def test_spatial_ou_covariance():
    """The OU field at two points 7 m apart: variance and correlation exp(-2 pi n00 dx)."""
    road = _road()
    rng = np.random.default_rng(0)
    x = np.array([0.0, 7.0])
    z = np.array([rt.track_heights(road, x, rng) for _ in range(4000)])
    var = road.variance()
    assert z.var(axis=0) == pytest.approx([var, var], rel=0.1)
    rho = np.corrcoef(z.T)[0, 1]
    assert rho == pytest.approx(math.exp(-2 * math.pi * road.n00 * 7.0), abs=0.05)


def test_iso8608_spatial_variance():
    road = _road(model="iso8608")
    rng = np.random.default_rng(1)
    x = np.linspace(0.0, 300.0, 3001)
    v = np.mean([np.var(rt.track_heights(road, x, rng)) for _ in range(40)])
    # variance of the band seen over a 300 m window (the record misses wavelengths > 300 m)
    band = road.band_variance(1 / 300 * road.speed, 2.83 * road.speed)
    assert v == pytest.approx(float(band), rel=0.15)


def test_same_section_shifted_start_sees_the_same_road():
    """A car starting k samples further along the section sees the first car's road k samples later."""
    road = _road()
    k = 37
    t = np.arange(500) * DT
    f1 = V * t
    f2 = V * t + k * V * DT
    q1, q2 = rt.road_inputs(road, [f1, f2], np.random.default_rng(5))
    np.testing.assert_array_equal(q2[:, :-k], q1[:, k:])
    # the rear axle runs the front's road at the wheelbase: delay (l1 + l2) / u = 0.4878 s, not a grid
    # multiple, so compare on a common grid by construction: the rear at t equals the front at t - delay
    gap = rt.axle_gap(road)
    assert gap == pytest.approx(PAPER_VEHICLE.l1 + PAPER_VEHICLE.l2)
    (q3,) = rt.road_inputs(road, [np.array([0.0, gap])], np.random.default_rng(5))
    assert q3[2, 1] == q3[0, 0] and q3[3, 1] == q3[1, 0]  # rear at x = gap is the front at x = 0


# -------------------------------------------------------------------------- closed-form scatter
def _closed_form_mean_square(car: rt.PreparedCar, road: RoadSpec, n: int, dt: float):
    """E and Var of the sample mean of y^2 over n samples, from the stationary autocovariance of the
    car + road-filter system (white-noise input, no rear delay): Lyapunov + R(l dt) = H e^{F l dt} S H'."""
    ss = car.ss
    alpha, beta = road.ou_parameters()
    m = ss.n_states
    tracks = np.array([[1, 0], [0, 1], [1, 0], [0, 1]], float)  # lf rf lr rr from left, right
    F = np.zeros((m + 2, m + 2))
    F[:2, :2] = -alpha * np.eye(2)
    F[2:, :2] = ss.B @ tracks
    F[2:, 2:] = ss.A
    G = np.zeros((m + 2, 2))
    G[:2] = beta * np.eye(2)
    H = np.hstack([ss.D @ tracks, ss.C])
    S = linalg.solve_continuous_lyapunov(F, -G @ G.T)
    phi = linalg.expm(F * dt)
    X = S @ H.T
    R = np.empty((n, H.shape[0]))
    for lag in range(n):
        R[lag] = np.einsum("ij,ji->i", H, X)
        X = phi @ X
    w = (n - np.arange(n)).astype(float)
    w[1:] *= 2.0
    return R[0], 2.0 * (w[:, None] * R**2).sum(axis=0) / n**2  # Gaussian: Var(y_j^2 ...) = 2 R^2


def test_rms_scatter_matches_the_closed_form(passive):
    """Monte-Carlo mean and sd of the 10 s mean square (and the RMS sd by the delta method) against the
    closed form, within sampling error: this checks the stationary start, the road and the simulation."""
    road = _road(delay="none")
    proto = rt.Protocol(duration=10.0, rate=200.0, run_in=10.0)
    runs = 300
    ms = np.array(
        [rt.random_pair([passive], road, proto, rt.run_streams(11, r))["rms"][0] for r in range(runs)]
    )
    mean, var = _closed_form_mean_square(passive, road, proto.samples, proto.dt)
    sq = ms**2
    se_mean = np.sqrt(var / runs)
    assert np.all(np.abs(sq.mean(axis=0) - mean) < 4 * se_mean)
    sd_ratio = sq.std(axis=0, ddof=1) / np.sqrt(var)
    # relative standard error of a sample sd: sqrt((kurtosis - 1) / (4 n)), kurtosis of the sample
    kurt = np.mean((sq - sq.mean(axis=0)) ** 4, axis=0) / sq.var(axis=0) ** 2
    se_sd = np.sqrt((kurt - 1) / (4 * runs))
    assert np.all(np.abs(sd_ratio - 1) < 4 * se_sd), dict(zip(METRICS, sd_ratio.round(3), strict=True))
    rms_sd = np.sqrt(var) / (2 * np.sqrt(mean))  # delta method
    assert np.all(np.abs(ms.std(axis=0, ddof=1) / rms_sd - 1) < 4 * se_sd + 0.02)
    # the expected RMS is the spectral evaluator's stationary value
    sp = spectral.rms(passive_car(PAPER_VEHICLE), road)
    np.testing.assert_allclose(np.sqrt(mean), [float(sp[m][0]) for m in METRICS], rtol=2e-3)


def test_run_in_removes_the_start_transient(bridge):
    """With the Table 2 network (slowest mode ~10.8 s) the 10 s RMS after 10 s of run-in is within 1e-4
    of the one after 80 s; starting the log from rest is off by > 1 %."""
    road = _road()
    # one long realisation; each run-in starts the simulation n_in samples before the same window
    q = rt.road_inputs(road, [V * (np.arange(18000 + 2000) - 18000) * DT], np.random.default_rng(9))[0]
    rms = {}
    for ri in (0, 10, 80):
        n_in = int(ri / DT)
        y = td.simulate_discrete(bridge.ss, bridge.dm, q[:, 18000 - n_in :])[:, n_in:]
        rms[ri] = np.sqrt(np.mean(y**2, axis=1))
    assert np.max(np.abs(rms[10] / rms[80] - 1)) < 1e-4
    assert np.max(np.abs(rms[0] / rms[80] - 1)) > 1e-2


# ------------------------------------------------------------------------------------------ pairing
def test_identical_cars_same_section_no_jitter_give_exactly_zero_difference(passive):
    road = _road()
    pulse = PulseSpec(delay=resolve_delay("wheelbase", PAPER_VEHICLE, V))
    proto = rt.Protocol(pairing="same-section")
    for r in range(3):
        out = rt.simulate_pair([passive, passive], road, pulse, proto, 4, r)
        assert np.array_equal(out["random"]["rms"][0], out["random"]["rms"][1])
        assert np.array_equal(out["pulse"]["p2p"][0], out["pulse"]["p2p"][1])
        assert np.all(out["random"]["rms"][0] > 0)


def test_jitter_noise_and_independent_sections_break_the_pairing(passive):
    road = _road()
    for proto in (
        rt.Protocol(pairing="independent"),
        rt.Protocol(speed_jitter=1 / 3.6),
        rt.Protocol(offset_jitter=2.0),
        rt.Protocol(sensor_noise={"body_acc": 0.01}),
    ):
        out = rt.simulate_pair([passive, passive], road, None, proto, 4, 0)["random"]["rms"]
        assert out[0, 0] != out[1, 0], proto


def test_sensor_noise_adds_its_variance_and_leaves_the_road(passive):
    road = _road()
    sd = 0.05
    clean, noisy = [], []
    for r in range(30):
        clean.append(rt.random_pair([passive], road, rt.Protocol(), rt.run_streams(1, r))["rms"][0, 0])
        p = rt.Protocol(sensor_noise={"body_acc": sd})
        noisy.append(rt.random_pair([passive], road, p, rt.run_streams(1, r))["rms"][0, 0])
    extra = np.array(noisy) ** 2 - np.array(clean) ** 2  # same road: only the noise differs
    # E = sd^2; the cross term 2<y, n>/N has sd 2 rms sd / sqrt(N)
    tol = 4 * 2 * np.mean(clean) * sd / math.sqrt(2000 * 30) + 4 * sd**2 * math.sqrt(2 / 2000 / 30)
    assert abs(extra.mean() - sd**2) < tol


def test_protocol_validation():
    with pytest.raises(ValueError, match="pairing"):
        rt.Protocol(pairing="same")
    with pytest.raises(ValueError, match="sensor_noise"):
        rt.Protocol(sensor_noise={"bogus": 1.0})
    with pytest.raises(ValueError, match="rate"):
        rt.Protocol(rate=0.0)


# -------------------------------------------------------------------------------------------- power
@pytest.mark.parametrize(("d", "n"), [(0.5, 34), (0.8, 15), (1.0, 10), (0.2, 199)])
def test_runs_for_power_known_values(d, n):
    """One-sample two-sided t-test at 5 %, 80 % power: Cohen's / G*Power's sample sizes."""
    assert rr.runs_for_power(d * 3.0, 3.0) == n
    assert rr.runs_for_power(-d * 3.0, 3.0) == n


def test_runs_for_power_edges():
    assert rr.runs_for_power(0.0, 1.0) is None
    assert rr.runs_for_power(1.0, 0.0) == 1
    assert rr.runs_for_power(None, 1.0) is None
    n = rr.runs_for_power(0.01, 1.0)  # huge: the normal approximation
    assert n == pytest.approx((1.959964 + 0.841621) ** 2 / 1e-4, rel=1e-3)


def test_metric_stats():
    imp = np.array([-1.0, 0.0, 1.0, 2.0, 3.0])
    st = rr.metric_stats(imp, expected_pct=1.0, paper_pct=2.0)
    assert st["mean_pct"] == 1.0 and st["sd_pct"] == pytest.approx(np.std(imp, ddof=1))
    assert st["sign_probability"] == pytest.approx(0.6)
    assert st["paper_percentile"] == pytest.approx(70.0)  # 3 below, one tie counted half
    assert st["runs_for_power80"] == rr.runs_for_power(1.0, st["sd_pct"])
    assert set(rr.FIELDS) <= set(st)


# -------------------------------------------------------------------------------- runner and CLI
@pytest.fixture(scope="module")
def spec():
    proto = rr.make_protocol(duration="2 s", run_in="2 s", speed_jitter="1 km/h", offset_jitter="2 m")
    s, _ = rr.prepare("configs/bridge_a.yaml", protocol=proto, seed=3)
    return s


def _values(d) -> pd.DataFrame:
    m = pd.read_parquet(d / "metrics.parquet")
    return m.sort_values(["job_id", "excitation", "case", "metric"]).reset_index(drop=True)


def test_same_results_with_one_and_two_workers_and_resume(tmp_path, spec):
    s1 = rr.run(spec, 4, tmp_path / "w1", workers=1, quiet=True)
    s2 = rr.run(spec, 4, tmp_path / "w2", workers=2, quiet=True)
    assert s1.ok and s2.ok and s1.done == s2.done == 4
    a, b = _values(tmp_path / "w1"), _values(tmp_path / "w2")
    assert len(a) == 4 * 2 * 2 * len(METRICS)
    pd.testing.assert_frame_equal(a, b)
    more = rr.run(spec, 6, tmp_path / "w1", workers=1, quiet=True)  # resume: only runs 4, 5
    assert (more.done, more.skipped) == (2, 4)
    assert _values(tmp_path / "w1").merge(a, how="inner").shape[0] == len(a)  # old runs unchanged
    s = rr.summarise(tmp_path / "w1")
    assert s["runs"] == 6 and rr.summarise(tmp_path / "w1", runs=4)["runs"] == 4
    other = dict(spec, seed=99)
    with pytest.raises(UserError, match="other road tests"):
        rr.run(other, 2, tmp_path / "w1", workers=1, quiet=True)


def test_cli_json_shape(tmp_path):
    out = tmp_path / "rt"
    r = runner.invoke(
        app,
        [
            "roadtest",
            "configs/bridge_a.yaml",
            "--runs",
            "3",
            "--duration",
            "2s",
            "--run-in",
            "1 s",
            "--out",
            str(out),
            "--json",
            "-w",
            "1",
            "--sensor-noise",
            "body_acc=0.01 m/s^2,sws_lr=1 mm",
        ],
    )
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert set(data["metrics"]) == set(METRICS)
    for name in ("body_acc", "sws_lr"):
        st = data["metrics"][name]
        assert set(rr.FIELDS[:7]) <= set(st)
        assert st["expected_pct"] == pytest.approx(
            100 * (st["expected_passive"] - st["expected_candidate"]) / st["expected_passive"]
        )
    assert data["metrics"]["body_acc"]["paper_pct"] == 1.8  # Table 6, from paper_tables.csv
    assert data["pulse"]["metrics"]["roll_acc"]["expected_pct"] is None  # equal tracks: zero roll
    assert data["protocol"]["sensor_noise"] == {"body_acc": 0.01, "sws_lr": 0.001}
    assert data["runs"] == 3 and data["candidate"]["case"] == "configured"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--pairing", "paired"], "--pairing"),
        (["--rate", "-5 Hz"], "--rate"),
        (["--duration", "10 m"], "--duration"),
        (["--speed-jitter", "1 m"], "--speed-jitter"),
        (["--sensor-noise", "body_acc=1 m"], "--sensor-noise body_acc"),
        (["--sensor-noise", "bogus=1"], "--sensor-noise"),
        (["--network", "bridge_b"], "--network"),
    ],
)
def test_cli_bad_options(tmp_path, args, needle):
    r = runner.invoke(app, ["roadtest", "configs/bridge_a.yaml", "--out", str(tmp_path / "x"), *args])
    assert r.exit_code == 2, r.output
    assert needle in r.output and "Traceback" not in r.output
    assert len(r.output.strip().splitlines()) == 1


def test_cli_sweep_config_needs_a_job(tmp_path):
    r = runner.invoke(app, ["roadtest", "configs/paper.yaml", "--out", str(tmp_path / "x")])
    assert r.exit_code == 2 and "--job" in r.output


def test_plot_roadtest(tmp_path, spec):
    pytest.importorskip("matplotlib")
    from suspbench.report import plots

    rr.run(spec, 3, tmp_path / "rt", workers=1, quiet=True)
    path = plots.plot(tmp_path / "rt", "roadtest", out=tmp_path / "rt.png")
    assert path.stat().st_size > 10_000
    import matplotlib.image as mpimg

    img = mpimg.imread(path)
    assert img.shape[0] > img.shape[1] > 500  # two columns (random, pulse), five metric rows
    with pytest.raises(UserError, match="road test"):
        plots.plot(tmp_path, "roadtest", out=tmp_path / "x.png")


# ------------------------------------------------------------------------------- claim evidence
def test_paper_claim_evidence_for_every_road_test_claim():
    from suspbench import paper

    t6 = paper.paper_table(6).set_index(["network", "metric"])["improvement_pct"]
    t7 = paper.paper_table(7).set_index(["network", "metric"])["improvement_pct"]
    for claim, (table, metrics) in rr.CLAIMS.items():
        ev = rr.paper_claim_evidence(claim)
        assert ev["table"] == table and set(ev["metrics"]) == set(metrics)
        assert ev["text"].startswith("virtual road test in our model") and ev["runs"] >= 100
        for m, st in ev["metrics"].items():
            claimed = (t6 if table == 6 else t7)[("bridge_a", m)]
            assert st["paper_pct"] == pytest.approx(claimed)
            if st["expected_pct"] is None:  # roll on the pulse: both tracks get the bump
                assert table == 7 and m == "roll_acc"
                continue
            assert st["p05_pct"] <= st["mean_pct"] <= st["p95_pct"]
            assert set(st["sd_by_scenario"]) == set(rr.SCENARIOS)
            assert st["paper_in_p05_p95"] == (st["p05_pct"] <= claimed <= st["p95_pct"])
    with pytest.raises(UserError):
        rr.paper_claim_evidence("S4.1")


def test_committed_evidence_matches_the_current_physics():
    """The committed evidence was computed with today's physics: its expected improvements equal the
    spectral evaluator's, and a small fresh Monte-Carlo agrees with its mean and sd (else regenerate with
    `make roadtest-evidence`)."""
    ev = rr.evidence_table()
    proto = rr.make_protocol(speed_jitter="0 km/h", offset_jitter="0 m")
    spec, _ = rr.prepare(rr.EVIDENCE_CONFIG, protocol=proto, seed=0)
    exp = rr.expected(spec)["random"]
    paired = ev[(ev["scenario"] == "paired") & (ev["excitation"] == "random")].set_index("metric")
    experiment, protocol, cars = rr._prepared(rr.canonical(spec))
    fresh = np.array(
        [rt.simulate_pair(cars, experiment.road, None, protocol, 0, r)["random"]["rms"] for r in range(30)]
    )
    imp = 100 * (fresh[:, 0] - fresh[:, 1]) / fresh[:, 0]  # runs 0-29 of the evidence's 400
    for m in ("body_acc", "sws_lr", "dtl_lr"):
        e = 100 * (exp["passive"][m] - exp["candidate"][m]) / exp["passive"][m]
        assert paired.loc[m, "expected_pct"] == pytest.approx(e, rel=1e-4, abs=1e-6)
        i = METRICS.index(m)
        sd = paired.loc[m, "sd_pct"]
        assert abs(imp[:, i].mean() - paired.loc[m, "mean_pct"]) < 4 * sd / math.sqrt(30)
        assert 0.5 < imp[:, i].std(ddof=1) / sd < 1.6


def test_candidate_from_an_optimised_results_directory():
    proto = rr.make_protocol()
    spec, cfg = rr.prepare("configs/paper.yaml", protocol=proto, job="bridge_a", from_dir="results/paper")
    assert spec["candidate"]["case"] == "optimised" and cfg.suspension.network_name == "bridge_a"
    values, jid = rr.optimised_values("results/paper", "bridge_a")
    assert spec["candidate"]["values"] == values and set(values) == {"C1", "L1", "R1", "R2", "R3"}
    configured, _ = rr.prepare("configs/paper.yaml", protocol=proto, job="bridge_a")
    assert rr.road_test_key(configured) != rr.road_test_key(spec)
    with pytest.raises(UserError, match="--network"):
        rr.prepare("configs/bridge_a.yaml", protocol=proto, from_dir="results/paper", network="sp_d")


def test_tests_of_other_settings_get_their_own_default_folder(tmp_path, monkeypatch):
    """A test at the default settings writes results/<name>-roadtest; one at other settings (here
    independent sections) does not meet that folder but its own, named by the test's key, and a rerun
    of either finds its own results again."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    monkeypatch.chdir(tmp_path)
    cfg = str(root / "configs" / "bridge_a.yaml")
    fast = ["--runs", "2", "--duration", "2 s", "--run-in", "1 s", "--json", "--workers", "1"]
    a = runner.invoke(app, ["roadtest", cfg, *fast[:6], *fast[6:]])
    assert a.exit_code == 0, a.output
    b = runner.invoke(app, ["roadtest", cfg, *fast, "--pairing", "independent"])
    assert b.exit_code == 0, b.output
    da, db = (json.loads(r.stdout)["results_dir"] for r in (a, b))
    assert da != db and db.startswith("results/bridge_a-roadtest-")
    # the defaults: only when every test setting is left at its default
    c = runner.invoke(app, ["roadtest", cfg, "--runs", "2", "--json", "--workers", "1"])
    assert c.exit_code == 0 and json.loads(c.stdout)["results_dir"] == "results/bridge_a-roadtest"


def test_runs_per_car_is_a_bound_when_nothing_is_detectable():
    """A change of about 0 needs millions of test pairs: the table shows a bound, not the count."""
    n = rr.runs_for_power(0.001, 3.0)
    assert n > rr.RUNS_SHOWN_MAX
    assert rr.runs_text(n) == f"> {rr.RUNS_SHOWN_MAX:,}" and rr.runs_text(None) == "-"
    assert rr.runs_text(rr.runs_for_power(1.0, 1.0)) == "10"  # Cohen's d = 1: 10 pairs


def test_a_candidate_is_named_not_printed_as_a_mapping():
    assert rr._network_label({"name": "mine", "netlist": "R1 a b\n"}) == "mine"
    assert rr._network_label({"netlist": "R1 a c\nL1 c b\n"}) == "R1 a c; L1 c b"
    assert rr._network_label("bridge_a") == "bridge_a"


def test_the_papers_bridge_a_columns_are_only_for_bridge_a(tmp_path, monkeypatch):
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    monkeypatch.chdir(tmp_path)
    fast = ["--runs", "2", "--duration", "2 s", "--run-in", "1 s", "--workers", "1"]
    for net, has in (("bridge_b", False), ("bridge_a", True)):
        one = ["--set", f"suspension.network={net}", "--set", "suspension.values=paper"]
        r = runner.invoke(app, ["roadtest", str(root / "configs" / "bridge_a.yaml"), *one, *fast, "--json"])
        assert r.exit_code == 0, r.output
        s = json.loads(r.stdout)
        assert any(st["paper_pct"] is not None for st in s["metrics"].values()) is has
        tables = rr.summary_tables(s)
        assert any(c.name == "paper %" for c in tables[0].columns) is has

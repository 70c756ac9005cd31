"""suspbench metrics: RMS / peak-to-peak of measured time series, preprocessing, and bad files."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from suspbench import measured
from suspbench.cli import app
from suspbench.errors import UserError
from tests.report_fixtures import factor, passive_value, synthetic_results

runner = CliRunner()
FS = 200.0  # the paper's 0.005 s
N = 2000  # 10 s


def write_csv(path: Path, columns: dict[str, np.ndarray], fmt: str = "{:.12g}") -> Path:
    names = list(columns)
    lines = [",".join(names)]
    for i in range(len(next(iter(columns.values())))):
        lines.append(",".join(fmt.format(columns[n][i]) for n in names))
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def t() -> np.ndarray:
    return np.arange(N) / FS


def test_sine_rms_and_p2p(tmp_path, t):
    a = 1.7
    f = write_csv(
        tmp_path / "s.csv", {"az": a * np.sin(2 * np.pi * 1.0 * t), "sws": 0.02 * np.cos(2 * np.pi * 2 * t)}
    )
    m = measured.measure(f, {"body_acc": "az", "sws_lr": "sws"})
    v = {s.metric: s for s in m.series}
    assert v["body_acc"].rms == pytest.approx(a / math.sqrt(2), rel=1e-9)
    assert v["body_acc"].p2p == pytest.approx(2 * a, rel=1e-9)
    assert v["sws_lr"].rms == pytest.approx(0.02 / math.sqrt(2), rel=1e-9)
    assert v["sws_lr"].unit == "m"
    assert m.dt == pytest.approx(0.005)
    assert m.duration == pytest.approx(10.0)
    assert "default rate" in m.dt_source
    assert any("no detrending" in s for s in m.preprocessing)


def test_mean_and_linear_trend_removal(tmp_path, t):
    a, c, b = 0.8, 0.3, 0.05
    x = a * np.cos(2 * np.pi * 1.5 * t) + c + b * t
    f = write_csv(tmp_path / "s.csv", {"time": t, "body_acc": x})
    raw = measured.measure(f, detrend="none").series[0]
    assert raw.rms == pytest.approx(float(np.sqrt(np.mean(x * x))), rel=1e-12)
    assert raw.mean == pytest.approx(float(x.mean()))
    mean = measured.measure(f, detrend="mean").series[0]
    assert mean.rms == pytest.approx(float(np.std(x)), rel=1e-12)
    assert mean.p2p == pytest.approx(raw.p2p, rel=1e-12)  # a constant does not change peak-to-peak
    lin = measured.measure(f, detrend="linear")
    s = lin.series[0]
    # the least-squares line (the cosine leaks -2.4e-4 /s into it over a finite record)
    assert s.slope == pytest.approx(np.polyfit(t, x, 1)[0], rel=1e-9)
    assert s.slope == pytest.approx(b, abs=5e-4)
    assert s.rms == pytest.approx(a / math.sqrt(2), rel=1e-4)
    assert s.p2p == pytest.approx(2 * a, rel=5e-3)
    assert s.removed == "linear trend"
    assert any("least-squares line" in p for p in lin.preprocessing)
    assert lin.dt_source == "column 'time'"


def test_default_mapping_uses_metric_named_columns(tmp_path, t):
    f = write_csv(
        tmp_path / "s.csv", {"time": t, "roll_acc": np.sin(t), "dtl_lr": 900 * np.sin(3 * t), "x": t}
    )
    m = measured.measure(f)
    assert [s.metric for s in m.series] == ["roll_acc", "dtl_lr"]
    assert [s.unit for s in m.series] == ["rad/s^2", "N"]


def test_rate_option_and_time_column_agree(tmp_path, t):
    f = write_csv(tmp_path / "s.csv", {"body_acc": np.sin(t)})
    assert measured.measure(f, rate=100.0).dt == pytest.approx(0.01)
    g = write_csv(tmp_path / "g.csv", {"time": t, "body_acc": np.sin(t)}, fmt="{:.3f}")
    assert measured.measure(g, rate=200.0).dt == pytest.approx(0.005)  # times printed with 3 decimals
    with pytest.raises(UserError, match="--rate"):
        measured.measure(g, rate=100.0)


@pytest.mark.parametrize(
    ("content", "mapping", "pattern"),
    [
        ("", None, "empty file"),
        ("body_acc\n", None, "0 rows of samples"),
        (
            "a,b\n1,2\n3,4\n",
            {"body_acc": "c"},
            r"column for body_acc: got 'c', expected one of the columns: a, b",
        ),
        ("a,b\n1,2\n3,4\n", None, "columns named like metrics"),
        (
            "body_acc,x\n1,2\n3,oops\n5,6\n",
            {"body_acc": "body_acc", "sws_lr": "x"},
            r"line 3, column 'x': got 'oops'",
        ),
        ("body_acc\n1\n\n2\nnan\n", None, r"line 5, column 'body_acc': got 'nan', expected a finite number"),
        ("body_acc,x\n1,2\n3\n", None, r"line 3: got '1 fields', expected 2 fields"),
        (
            "time,body_acc\n0,1\n0.005,2\n0.010,3\n0.020,4\n0.025,5\n",
            None,
            r"line 5, column 'time'.*interval 0.01 s",
        ),
        ("time,body_acc\n0,1\n0.005,2\n0.005,3\n", None, r"line 4, column 'time'.*expected a time after"),
    ],
)
def test_bad_files(tmp_path, content, mapping, pattern):
    f = tmp_path / "bad.csv"
    f.write_text(content)
    with pytest.raises(UserError, match=pattern):
        measured.measure(f, mapping)


def test_bad_options(tmp_path):
    f = tmp_path / "s.csv"
    f.write_text("body_acc\n1\n2\n")
    with pytest.raises(UserError, match="--detrend"):
        measured.measure(f, detrend="quadratic")
    with pytest.raises(UserError, match="--rate"):
        measured.measure(f, rate=0.0)
    with pytest.raises(UserError, match="--map"):
        measured.parse_map(["speed=v"])
    with pytest.raises(UserError, match="--map"):
        measured.parse_map(["body_acc"])
    assert measured.parse_map(["body_acc=a,sws_lr=b", "dtl_lr=c"]) == {
        "body_acc": "a",
        "sws_lr": "b",
        "dtl_lr": "c",
    }


def test_cli_json_and_table(tmp_path, t):
    f = write_csv(tmp_path / "m.csv", {"time": t, "az": 2.0 * np.sin(2 * np.pi * t)})
    r = runner.invoke(app, ["metrics", str(f), "--map", "body_acc=az", "--json", "--detrend", "mean"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["metrics"]["body_acc"]["rms"] == pytest.approx(math.sqrt(2), rel=1e-9)
    assert out["metrics"]["body_acc"]["p2p"] == pytest.approx(4.0, rel=1e-9)
    assert out["detrend"] == "mean" and out["samples"] == N and out["rate_hz"] == pytest.approx(200)
    assert any("mean removed" in p for p in out["preprocessing"])
    r = runner.invoke(app, ["metrics", str(f), "--map", "body_acc=az"])
    assert r.exit_code == 0
    assert "body_acc" in r.stdout and "1.4142" in r.stdout and "note: sampling interval 0.005 s" in r.stdout


def test_cli_errors_are_one_line_exit_2(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("body_acc,x\n1,2\n3,oops\n")
    r = runner.invoke(app, ["metrics", str(f), "--map", "sws_lr=x"])
    assert r.exit_code == 2
    assert r.stderr.count("\n") == 1 and "line 3, column 'x'" in r.stderr
    r = runner.invoke(app, ["metrics", str(tmp_path / "missing.csv")])
    assert r.exit_code == 2 and "missing file" in r.stderr


def test_compare_with_simulated(tmp_path, t):
    res = synthetic_results(tmp_path)
    target = 0.9
    f = write_csv(tmp_path / "m.csv", {"time": t, "body_acc": target * math.sqrt(2) * np.sin(2 * np.pi * t)})
    m = measured.measure(f)
    tab = measured.measured_vs_simulated(m, res)
    row = dict(zip(tab.names, tab.rows[0], strict=True))
    # the paper's road test condition: random road at 20 km/h
    pas = passive_value("random_20kmh", "body_acc")
    assert row["sim passive"] == pytest.approx(pas)
    assert row["sim bridge_a"] == pytest.approx(pas * factor("bridge_a", 1, "body_acc"))
    assert row["measured / sim passive"] == pytest.approx(target / pas, rel=1e-9)
    assert any("random_20kmh" in n for n in tab.notes)
    r = runner.invoke(app, ["metrics", str(f), "--compare", str(res), "--network", "sp_d", "--format", "csv"])
    assert r.exit_code == 0, r.output
    assert "sim sp_d" in r.stdout


# ------------------------------------------------------------------------------ confidence intervals
def _ar1(n_rec: int, n: int, phi: float, seed: int) -> np.ndarray:
    from scipy.signal import lfilter

    rng = np.random.default_rng(seed)
    e = rng.standard_normal((n_rec, n))
    e[:, 0] /= math.sqrt(1 - phi * phi)  # stationary start
    return lfilter([1.0], [1.0, -phi], e, axis=1)


def test_mean_square_variance_of_ar1_against_its_closed_form():
    """AR(1) (R(l) = phi^|l| / (1 - phi^2)): the record-based Var(m) against the closed form. The wide
    lag window makes it biased high for short correlations (documented: it offsets the uncertainty of
    estimating the variance from the same record)."""
    phi, n = 0.97, 2000
    x = _ar1(200, n, phi, 0)
    lags = np.arange(n)
    r = phi**lags / (1 - phi * phi)
    w = (n - lags).astype(float)
    w[1:] *= 2
    exact = 2 * np.sum(w * r**2) / n**2
    est = np.array([measured.mean_square_variance(xi) for xi in x])
    assert exact < est.mean() < 1.4 * exact
    mc = np.var(np.mean(x * x, axis=1), ddof=1)  # Monte-Carlo, 200 records
    assert mc == pytest.approx(exact, rel=0.3)


@pytest.mark.parametrize("phi", [0.9, 0.99])
def test_rms_interval_coverage(phi):
    """The 95 % intervals of 300 AR(1) records cover the true RMS in 88-99 % of them (measured: 97 % for
    phi = 0.9, 91 % for phi = 0.99, a correlation over 100 samples)."""
    x = _ar1(300, 2000, phi, 1)
    true = 1 / math.sqrt(1 - phi * phi)
    hits = 0
    for xi in x:
        lo, hi, nu, _ = measured.rms_interval(xi)
        assert lo < math.sqrt(np.mean(xi * xi)) < hi and nu > 2
        hits += lo <= true <= hi
    assert 0.88 <= hits / len(x) <= 0.99


def test_interval_in_table_and_json(tmp_path, t):
    rng = np.random.default_rng(2)
    f = write_csv(tmp_path / "m.csv", {"time": t, "body_acc": rng.standard_normal(N)})
    m = measured.measure(f)
    s = m.series[0]
    assert s.rms_lo < s.rms < s.rms_hi
    assert (s.rms_hi - s.rms_lo) / s.rms == pytest.approx(2 * 1.96 / math.sqrt(2 * N), rel=0.15)  # white
    out = m.to_dict()
    assert (
        out["metrics"]["body_acc"]["rms_ci95"] == [s.rms_lo, s.rms_hi]
        and "autocovariance" in out["ci_method"]
    )
    assert "rms 95 % lo" in measured.measured_table(m).names


def test_map_keeps_the_columns_named_like_metrics(tmp_path, t):
    f = write_csv(
        tmp_path / "m.csv", {"time": t, "az": np.sin(t), "sws_lr": 0.01 * np.cos(t), "dtl_lr": np.cos(t)}
    )
    m = measured.measure(f, {"body_acc": "az"})
    assert [s.metric for s in m.series] == ["body_acc", "sws_lr", "dtl_lr"]
    m = measured.measure(f, {"body_acc": "sws_lr"})  # the column is taken: not also sws_lr by name
    assert [(s.metric, s.column) for s in m.series] == [("body_acc", "sws_lr"), ("dtl_lr", "dtl_lr")]


def test_compare_with_simulated_prints_the_measured_table_once(tmp_path, t):
    res = synthetic_results(tmp_path)
    f = write_csv(tmp_path / "m.csv", {"time": t, "body_acc": np.sin(2 * np.pi * t)})
    r = runner.invoke(app, ["metrics", str(f), "--compare", str(res)])
    assert r.exit_code == 0, r.output
    assert r.stdout.count("Measured metrics") == 1 and r.stdout.count("read 2000 samples") == 1
    assert "in 95 %" in r.stdout


def test_compare_two_records(tmp_path, t):
    rng = np.random.default_rng(3)
    x = rng.standard_normal(N)
    a = write_csv(tmp_path / "a.csv", {"time": t, "body_acc": x})
    b = write_csv(tmp_path / "b.csv", {"time": t, "body_acc": 0.5 * rng.standard_normal(N)})
    ma, mb = measured.measure(a), measured.measure(b)
    same = dict(
        zip(*(measured.compare_records(ma, ma).names, measured.compare_records(ma, ma).rows[0]), strict=True)
    )
    assert same["significant"] == "no" and same["p-value"] == pytest.approx(1.0)
    half = dict(
        zip(measured.compare_records(ma, mb).names, measured.compare_records(ma, mb).rows[0], strict=True)
    )
    assert half["significant"] == "yes" and half["impr. %"] == pytest.approx(50.0, abs=3.0)
    r = runner.invoke(app, ["metrics", str(a), "--compare", str(b), "--format", "csv"])
    assert r.exit_code == 0, r.output and "significant" in r.stdout


def test_shipped_example_records():
    """examples/measured_*.csv: one simulated 10 s road test each; the README's commands run on them."""
    root = Path(__file__).resolve().parents[1]
    a, b = root / "examples" / "measured_passive.csv", root / "examples" / "measured_bridge_a.csv"
    ma = measured.measure(a)
    assert ma.n == 2000 and ma.dt == pytest.approx(0.005) and len(ma.series) == 7
    r = runner.invoke(app, ["metrics", str(a), "--compare", str(b)])
    assert r.exit_code == 0, r.output
    assert "Measured records compared" in r.stdout
    readme = (root / "README.md").read_text(encoding="utf-8")
    assert "examples/measured_passive.csv" in readme

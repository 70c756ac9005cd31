"""suspbench calibrate: fit road.scale and road.coherence to passive RMS values (log-ratio least squares)."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace

import pytest
from typer.testing import CliRunner

from suspbench import calibrate
from suspbench.cli import app
from suspbench.errors import UserError
from suspbench.physics.metrics import PAPER_METRICS

runner = CliRunner()
CONFIG = "name: cal\nsuspension:\n  network: bridge_a\n  layout: series\n"


@pytest.fixture
def config(tmp_path):
    p = tmp_path / "cal.yaml"
    p.write_text(CONFIG)
    return p


def simulated_passive(config, scale: float, coherence: float) -> dict[str, float]:
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import load_config
    from suspbench.physics import exact

    exp = build_experiment(load_config(config))
    road = next(c.road for c in exp.conditions if c.name == "random_20mps")
    r = exact.rms(exp.passive, replace(road, scale=scale, coherence=coherence))
    return {m: float(r[m][0]) for m in PAPER_METRICS}


def test_recovers_known_scale_and_coherence(config, tmp_path):
    truth = simulated_passive(config, 0.7, 0.9)
    ref = tmp_path / "ref.csv"
    with ref.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["metric", "value", "unit"])
        for m, v in truth.items():
            # tyre loads in kN and working spaces in mm: units are converted
            if m.startswith("dtl"):
                w.writerow([m, v / 1e3, "kN"])
            elif m.startswith("sws"):
                w.writerow([m, v * 1e3, "mm"])
            else:
                w.writerow([m, v, ""])
    fit = calibrate.calibrate(config, str(ref), condition="random_20mps")
    assert fit.success
    assert fit.scale == pytest.approx(0.7, rel=1e-6)
    assert fit.coherence == pytest.approx(0.9, abs=1e-6)
    assert max(abs(r) for r in fit.residuals.values()) < 1e-8
    # RMS is linear in the scale: the closed form at the fitted coherence agrees
    assert fit.closed_form_scale == pytest.approx(fit.scale, rel=1e-8)
    assert fit.linearity < 1e-12


def test_paper_table3(config):
    fit = calibrate.calibrate(config, "paper")
    assert fit.road.startswith("evaluate condition 'random_20mps'")
    # Table 3's roll RMS implies nearly identical left and right tracks
    assert 0.98 < fit.coherence < 1.0
    assert fit.scale > 0
    assert all(abs(r) < 0.1 for r in fit.residuals.values())
    assert fit.closed_form_scale == pytest.approx(fit.scale, rel=1e-6)
    snippet = calibrate.yaml_snippet(fit, "cfg.yaml", "paper")
    assert "calibration" in snippet and f"scale: {fit.scale:.6g}" in snippet


def test_yaml_and_json_references(config, tmp_path):
    truth = simulated_passive(config, 1.3, 0.5)
    y = tmp_path / "ref.yaml"
    y.write_text(
        "\n".join(f"{m}: {v!r}" for m, v in truth.items() if m != "dtl_lf")
        + f"\ndtl_lf: '{truth['dtl_lf'] / 1e3!r} kN'\n"
    )
    fit = calibrate.calibrate(config, str(y), condition="random_20mps")
    assert fit.scale == pytest.approx(1.3, rel=1e-6) and fit.coherence == pytest.approx(0.5, abs=1e-6)
    j = tmp_path / "ref.json"
    j.write_text(json.dumps({"body_acc": truth["body_acc"], "sws_lr": truth["sws_lr"]}))
    fit = calibrate.calibrate(config, str(j), condition="random_20mps")
    assert any("poorly determined" in n for n in fit.notes)
    assert math.isfinite(fit.cost)


@pytest.mark.parametrize(
    ("content", "suffix", "pattern"),
    [
        ("metric,value\nspeed,3\nbody_acc,1\n", ".csv", "a metric name"),
        ("metric,value,unit\nbody_acc,1,g\nsws_lr,1,m\n", ".csv", "a unit of m/s\\^2"),
        ("metric,value\nbody_acc,1\n", ".csv", "at least two metrics"),
        ("metric,value\nbody_acc,-1\nsws_lr,0.1\n", ".csv", "positive finite"),
        ("a,b\n1,2\n", ".csv", "metric,value"),
        ("[1, 2]", ".yaml", "a mapping"),
    ],
)
def test_bad_references(config, tmp_path, content, suffix, pattern):
    ref = tmp_path / f"ref{suffix}"
    ref.write_text(content)
    with pytest.raises(UserError, match=pattern):
        calibrate.calibrate(config, str(ref))


def test_bad_options(config):
    with pytest.raises(UserError, match="--reference"):
        calibrate.calibrate(config, "nofile.csv")
    with pytest.raises(UserError, match="--reference"):
        calibrate.calibrate(config, "paper:7")
    with pytest.raises(UserError, match="--condition"):
        calibrate.calibrate(config, "paper", condition="nope")
    with pytest.raises(UserError, match="--metrics"):
        calibrate.calibrate(config, "paper", metrics=["dtl_rr"])


def test_cli(config):
    r = runner.invoke(app, ["calibrate", str(config), "--reference", "paper", "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert set(out["metrics"]) == set(PAPER_METRICS)
    assert out["checks"]["closed_form_rel_diff"] < 1e-6
    r = runner.invoke(app, ["calibrate", str(config), "--reference", "paper"])
    assert r.exit_code == 0
    assert "road.scale" in r.stdout and "# calibration" in r.stdout
    r = runner.invoke(app, ["calibrate", str(config), "--reference", "missing.csv"])
    assert r.exit_code == 2 and r.stderr.count("\n") == 1


def test_the_shipped_calibration_is_what_calibrate_gives():
    """One source: every shipped config's calibration condition carries the values that
    ``suspbench calibrate configs/paper.yaml --reference paper`` prints (6 significant digits)."""
    from pathlib import Path

    import yaml

    root = Path(__file__).resolve().parents[1]
    fit = calibrate.calibrate(root / "configs" / "paper.yaml", "paper")
    want = {"scale": float(f"{fit.scale:.6g}"), "coherence": float(f"{fit.coherence:.6g}")}
    seen = set()
    for path in sorted((root / "configs").glob("*.yaml")):
        for cond in yaml.safe_load(path.read_text()).get("evaluate") or []:
            if str(cond.get("name", "")).startswith("calibration"):
                road = cond["road"]
                assert {"scale": road["scale"], "coherence": road["coherence"]} == want, path.name
                seen.add(path.name)
    assert {"paper.yaml", "bridge_a.yaml"} <= seen

"""The config-facing CLI: `schema`, `plan`, `evaluate`; bad input -> one line, exit code 2, no traceback."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from suspbench.cli import app
from suspbench.physics.metrics import EXTRA_METRICS, METRICS

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
runner = CliRunner()


def run(*args: str):
    return runner.invoke(app, list(args))


def write(tmp_path: Path, text: str, name: str = "c.yaml") -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_schema_is_json_schema_of_the_config():
    res = run("schema")
    assert res.exit_code == 0, res.output
    schema = json.loads(res.stdout)
    assert schema["title"] == "Config"
    assert schema["additionalProperties"] is False
    assert "road" in schema["properties"] and "RoadConfig" in schema["$defs"]


def test_plan_lists_jobs():
    res = run("plan", str(CONFIGS / "paper.yaml"))
    assert res.exit_code == 0, res.output
    assert "paper: a study of 1 stage(s)" in res.stdout and "first pass  de, pso  12" in res.stdout
    stages = json.loads(run("plan", str(CONFIGS / "paper.yaml"), "--json").stdout)
    (first,) = stages
    for route in ("pso", "de"):
        nets = [j["swept"]["suspension.network"] for j in first["jobs"] if j["route"] == route]
        assert nets == ["bridge_a", "bridge_b", "bridge_c", "sp_d", "sp_e", "sp_f"]
    res = run("plan", str(CONFIGS / "sweep_roads.yaml"), "--json", "--set", "sweep.road.class=[B, C]")
    assert res.exit_code == 0, res.output
    jobs = json.loads(res.stdout)
    assert len(jobs) == 6 * 2 * 3
    assert set(jobs[0]) == {"job_id", "swept"}
    assert jobs[0]["swept"] == {"suspension.network": "bridge_a", "road.class": "B", "road.speed": 20 / 3.6}


def test_road_class_in_either_case_at_the_cli(tmp_path):
    res = run("plan", write(tmp_path, "road: {class: c}\n"), "--json", "--set", "sweep.road.class=[b, D]")
    assert res.exit_code == 0, res.output
    assert [j["swept"]["road.class"] for j in json.loads(res.stdout)] == ["B", "D"]


def _check_metrics_object(out: dict) -> None:
    assert list(out) == ["passive", "candidate", "change_pct"]
    for case in out.values():
        assert list(case) == ["rms", "p2p"]
        # the stationary RMS also gives the ISO 2631-1 weighted accelerations; a pulse's p2p does not
        assert list(case["rms"]) == [*METRICS, *EXTRA_METRICS]
        assert list(case["p2p"]) == list(METRICS)
    for stat, names in (("rms", METRICS + EXTRA_METRICS), ("p2p", METRICS)):
        for m in names:
            p, c, ch = (out[k][stat][m] for k in ("passive", "candidate", "change_pct"))
            assert p is not None and c is not None and p >= 0 and c >= 0
            if ch is not None:
                assert ch == pytest.approx(100 * (c - p) / p, rel=1e-12)


def test_evaluate_json(tmp_path):
    res = run("evaluate", str(CONFIGS / "bridge_a.yaml"), "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    _check_metrics_object(out)
    rms_p, rms_c = out["passive"]["rms"], out["candidate"]["rms"]
    assert rms_c["sws_lr"] != rms_p["sws_lr"]  # the rear strut changed
    assert rms_c["sws_lr"] == rms_c["sws_rr"] and rms_p["dtl_lf"] == pytest.approx(rms_c["dtl_lf"], rel=0.05)
    # numerically zero roll on a pulse both tracks get: no meaningless change %
    assert out["passive"]["p2p"]["roll_acc"] < 1e-9
    assert out["change_pct"]["p2p"]["roll_acc"] is None
    # --set reaches the evaluation: a faster road is rougher
    res2 = run("evaluate", str(CONFIGS / "bridge_a.yaml"), "--json", "--set", "road.speed=72 km/h")
    out2 = json.loads(res2.stdout)
    assert out2["passive"]["rms"]["body_acc"] > 1.5 * rms_p["body_acc"]
    assert out2["passive"]["p2p"] == out["passive"]["p2p"]  # the pulse did not change
    assert all(math.isfinite(v) for v in out2["candidate"]["rms"].values())


def test_evaluate_table_and_sweep_job_pick(tmp_path):
    res = run("evaluate", str(CONFIGS / "bridge_a.yaml"))
    assert res.exit_code == 0, res.output
    assert "impr. %" in res.stdout and "candidate" in res.stdout
    for m in METRICS:
        assert m in res.stdout
    (first,) = json.loads(run("plan", str(CONFIGS / "paper.yaml"), "--json").stdout)
    pso = [j for j in first["jobs"] if j["route"] == "pso"]
    sp_d = next(j["job_id"] for j in pso if j["swept"]["suspension.network"] == "sp_d")
    picked = run("evaluate", str(CONFIGS / "paper.yaml"), "--json", "--job", sp_d[:8])
    assert picked.exit_code == 0, picked.output
    one = ("--set", "suspension.network=sp_d", "--set", "suspension.values=paper")
    alone = run("evaluate", str(CONFIGS / "bridge_a.yaml"), *one, "--json")
    assert json.loads(picked.stdout) == json.loads(alone.stdout)


BAD_CLI = [
    ("road: {speed: -20 km/h}", (), "road.speed"),
    ("suspension: {network: bridge_q}", (), "suspension.network"),
    ("road: {class: Z}", (), "road.class"),
    ("road: {coherence: 1.01}", (), "road.coherence"),
    ("vehicle: {ms: 3 m/s}", (), "vehicle.ms"),
    ("road:\n  speed: 1\n class: C\n", (), "c.yaml:3"),
    ("road: {colour: red}", (), "road.colour"),
    ("suspension: {network: {netlist: 'Q1 a b 1k'}}", (), "suspension.network.netlist, line 1"),
    (
        "{suspension: {network: {netlist: 'R1 a b'}}, optimise: {bounds: {R1: null}}}",
        (),
        "suspension.values.R1",
    ),
    ("{}", ("--set", "road.coherence=2"), "road.coherence"),
    ("{}", ("--set", "road.class=Z"), "road.class"),
    ("{}", ("--set", "road.speed=20 kg"), "road.speed"),
    ("{}", ("--set", "nonsense"), "--set"),
    ("sweep: {road.speed: [1, -1]}", (), "sweep.road.speed[1]"),
    ("{}", ("--set", "suspension.values.C1=8 MF"), "suspension.values.C1: got '8 MF'"),
    ("suspension: {values: {L1: 100 MH}}", (), "did you mean '100 mH'?"),
    ("optimise: {bounds: {R9: [0, 1 kohm]}}", (), "optimise.bounds.R9: got [0, '1 kohm']"),
    ("{}", ("--set", "optimise.bounds.r1=[0, 5000]"), "did you mean 'R1'?"),
    ("sweep: {suspension.network: [sp_d, sp_e]}", ("--set", "optimise.scaling.L9=linear"), "L9"),
    ("", (), "c.yaml: got '', expected config sections, but the file is empty"),
    ("# only a comment\n", ("--set", "road.class=D"), "the file is empty"),
]


@pytest.mark.parametrize("command", ["evaluate", "plan"])
@pytest.mark.parametrize(("text", "extra", "path"), BAD_CLI)
def test_bad_input_exit_2_one_line(tmp_path, command, text, extra, path):
    res = run(command, write(tmp_path, text), *extra)
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    assert res.stdout == ""
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("error: ")
    assert path in lines[0]


def test_missing_file_exit_2(tmp_path):
    res = run("evaluate", str(tmp_path / "nope.yaml"))
    assert res.exit_code == 2
    assert "nope.yaml" in res.stderr and "Traceback" not in res.output


def test_real_process_exit_code_and_no_traceback(tmp_path):
    cfg = write(tmp_path, "road: {coherence: 1.5}\n")
    proc = subprocess.run(
        [sys.executable, "-c", "from suspbench.cli import main; main()", "evaluate", cfg],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr + proc.stdout
    assert proc.stderr.strip().splitlines() == [
        "error: road.coherence: got 1.5, expected a left/right coherence in [0, 1]"
    ]

"""Epsilon-constraint fronts as runner jobs (suspbench.frontstudy), on known answers: the passive car's
c_r front (one parameter: its exact front is the c_r sweep refined by root finding, as in
tests/test_front.py), resumption, worker-count independence, the NSGA-II route and the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.optimize import brentq, minimize_scalar
from typer.testing import CliRunner

from suspbench.cli import app
from suspbench.config.loader import load_config
from suspbench.frontstudy import FrontState, front_stages, run_front_study
from suspbench.optimise.front import vertical_gap
from suspbench.runner.store import TABLES

runner = CliRunner()

#: The passive car with c_r tuned in [0.1, 10] kN*s/m: body_acc minimised, dtl_rr limited, 9 points.
CONFIG = {
    "name": "front_passive",
    "vehicle": "paper",
    "suspension": {"layout": "passive"},
    "road": {
        "model": "filtered",
        "class": "C",
        "speed": "20 km/h",
        "coherence": 0,
        "rear_delay": "wheelbase",
    },
    "evaluate": [],
    "optimise": {
        "method": "pso",
        "seed": 0,
        "restarts": 1,
        "polish": True,
        "pso": {"particles": 12, "iterations": 25},
        "bounds": {"c": ["0.1 kN*s/m", "10 kN*s/m"]},
        "constraints": "none",
        "front": {
            "minimise": "body_acc",
            "limit": "dtl_rr",
            "points": 9,
            "nsga2": {"population": 20, "generations": 30},
        },
    },
}
#: measured: the NSGA-II set lies at most 5.7e-6 (relative to y) above the epsilon points and never below
NSGA_RTOL = 1e-4


def _write(tmp: Path, data: dict) -> Path:
    path = tmp / "front.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def _run(tmp_path_factory, data: dict):
    tmp = tmp_path_factory.mktemp("front")
    cfg = load_config(_write(tmp, data), [])
    out = tmp / "out"
    summary = run_front_study(cfg, out, workers=1, quiet=True)
    assert summary.ok
    return cfg, out, summary


@pytest.fixture(scope="module")
def front_run(tmp_path_factory):
    return _run(tmp_path_factory, CONFIG)


@pytest.fixture(scope="module")
def front_run_wk(tmp_path_factory):
    """The same front with the ISO 2631-1 W_k-weighted body acceleration minimised."""
    data = json.loads(json.dumps(CONFIG))
    data["optimise"]["front"]["minimise"] = "body_acc_wk"
    data["optimise"]["front"].pop("nsga2")
    return _run(tmp_path_factory, data)


def _points(out: Path):
    from suspbench.report.compare import front_points, nsga_points
    from suspbench.report.results import load_results

    res = load_results(out)
    return front_points(res), nsga_points(res)


def _exact_front(cfg):
    """x(c), y(c) of the one-parameter family, and y* at a limit: the least y over the dense sweep's
    c meeting it, its root-refined crossings and the least-x c."""
    from suspbench.config.build import build_experiment
    from suspbench.physics import exact

    exp = build_experiment(cfg)
    ym = cfg.optimise.front.minimise
    kw = {} if ym == "body_acc" else {"metrics": [ym]}

    def metrics(c):
        c = {"c": np.atleast_1d(np.asarray(c, dtype=float))}
        r = exact.stationary_rms(exp.car, exp.road, c, "auto", **kw)
        return r[ym], r["dtl_rr"]

    c = np.geomspace(100.0, 10_000.0, 4_001)
    y, x = metrics(c)

    def x_of(v):
        return float(metrics(v)[1][0])

    least = minimize_scalar(lambda t: x_of(10**t), bounds=(2, 4), method="bounded", options={"xatol": 1e-10})

    def best(eps: float) -> float:
        lim = eps * (1 + 1e-9)  # the limit's relative slack (objective.FEAS_TOL)
        cands = [*c[x <= lim], 10**least.x]
        for i in np.flatnonzero(np.diff(np.sign(x - lim))):
            cands.append(brentq(lambda v: x_of(v) - lim, c[i], c[i + 1], xtol=1e-13, rtol=1e-15))
        return float(metrics(np.array(cands))[0].min())

    return c, x, y, x_of(10**least.x), best


@pytest.mark.parametrize("run", ["front_run", "front_run_wk"])
def test_the_runners_front_lies_on_the_exact_c_r_front_and_spans_it(run, request):
    cfg, out, _ = request.getfixturevalue(run)
    pts, _ = _points(out)
    assert len(pts) == 9 and pts["feasible"].all()
    c, x, y, least_x, best = _exact_front(cfg)
    for r in pts.itertuples():
        assert r.x <= r.epsilon * (1 + 1e-8)
        assert r.y == pytest.approx(best(r.epsilon), rel=1e-4), r.epsilon
    # the span: from the least x of the family to x at the least y (y is flat there: compare y)
    assert pts["x"].min() == pytest.approx(least_x, rel=1e-6)
    assert pts["y"].min() == pytest.approx(y.min(), rel=1e-6)
    assert pts["epsilon"].max() > x[np.argmin(y)] * (1 - 1e-3)
    ys = pts.sort_values("epsilon")["y"].to_numpy()
    assert np.all(np.diff(ys) <= 1e-12)


def test_a_second_run_computes_nothing_and_leaves_the_tables_byte_identical(front_run):
    cfg, out, _ = front_run
    before = {t: (out / f"{t}.parquet").read_bytes() for t in TABLES}
    again = run_front_study(cfg, out, workers=1, quiet=True)
    assert again.ok and sum(s.done for _, s in again.stages) == 0
    assert {t: (out / f"{t}.parquet").read_bytes() for t in TABLES} == before
    assert all(s.decided for s in front_stages(cfg, FrontState.read(out)))


@pytest.mark.slow
def test_one_and_two_workers_give_identical_tables(front_run, tmp_path):
    cfg, out, _ = front_run
    two = tmp_path / "two"
    assert run_front_study(cfg, two, workers=2, quiet=True).ok
    for t in TABLES:
        assert (two / f"{t}.parquet").read_bytes() == (out / f"{t}.parquet").read_bytes(), t


def test_nsga2_agrees_with_the_epsilon_front(front_run):
    _, out, _ = front_run
    pts, ns = _points(out)
    assert len(ns) > 20
    above, below, _ = vertical_gap(pts[["x", "y"]].to_numpy(), ns[["x", "y"]].to_numpy())
    y0 = pts["y"].min()
    assert above / y0 <= NSGA_RTOL and below / y0 <= NSGA_RTOL
    # no NSGA-II point beats an epsilon point: no rerun round was needed
    assert pts["round"].eq(0).all()


def test_compare_table_front_has_the_columns(front_run):
    _, out, _ = front_run
    res = runner.invoke(app, ["compare", str(out), "--table", "front", "--format", "json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    table = data[0] if isinstance(data, list) else data
    rows = table["rows"]
    assert len(rows) == 9
    need = {"structure", "road", "x_metric", "x", "x_unit", "y_metric", "y", "y_unit", "feasible", "values"}
    assert need <= set(rows[0])
    assert (
        rows[0]["structure"] == "passive" and rows[0]["x_unit"] == "N" and rows[0]["values"].startswith("c=")
    )
    csv = runner.invoke(app, ["compare", str(out), "--table", "front", "--format", "csv"])
    assert csv.exit_code == 0 and csv.stdout.splitlines()[0].startswith("structure,road,x_metric")


def test_a_bad_front_limit_is_a_one_line_error_naming_its_key(tmp_path):
    bad = json.loads(json.dumps(CONFIG))
    bad["optimise"]["front"]["limit"] = "dtl_rx"
    res = runner.invoke(app, ["optimise", str(_write(tmp_path, bad)), "--out", str(tmp_path / "o"), "-q"])
    assert res.exit_code == 2
    err = res.stderr.strip() if res.stderr else res.output.strip()
    assert len(err.splitlines()) == 1 and "optimise.front.limit" in err and "dtl_rx" in err
    assert not (tmp_path / "o").exists()


def test_report_pareto_puts_the_damper_on_its_own_front(front_run, tmp_path):
    """The damper against itself: no improvement, no hypervolume gain, never dominating; the file is
    written from the folder alone."""
    from suspbench.report.pareto import pareto_frame
    from suspbench.report.results import load_results

    _, out, _ = front_run
    df = pareto_frame(load_results(out))
    assert list(df["structure"]) == ["passive"]
    row = df.iloc[0]
    assert row["improvement_pct"] == 0.0 and row["hv_gain_pct"] == 0.0 and not row["dominates"]
    md = tmp_path / "PARETO.md"
    res = runner.invoke(app, ["report", "pareto", str(out), "--out", str(md)])
    assert res.exit_code == 0, res.output
    assert "| passive |" in md.read_text(encoding="utf-8")


def test_a_study_does_not_call_its_own_earlier_stages_earlier_runs(front_run, tmp_path, capsys):
    cfg, _, _ = front_run
    assert run_front_study(cfg, tmp_path / "fresh", workers=1, quiet=False, progress=False).ok
    said = capsys.readouterr()
    assert "already done" in said.out + said.err
    assert "earlier runs" not in said.out + said.err

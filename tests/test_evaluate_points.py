"""``suspbench evaluate CONFIG --points FILE``: many parameter sets in one batch (suspbench.points).

(a) the metrics are the library's stationary RMS of each row and the objective is the optimiser's own
objective function; (b) rows keep their order; (c) the committed optimum of results/paper (bridge (a))
reproduces its stored objective; (d) bad input is one line naming the file/column, exit code 2;
(e) a Parquet file and a CSV file of the same points give the same output.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from suspbench import points
from suspbench.cli import app
from suspbench.config.build import build_experiment
from suspbench.config.loader import load_config
from suspbench.physics import exact
from suspbench.physics.metrics import METRICS

ROOT = Path(__file__).resolve().parents[1]
BRIDGE_A = str(ROOT / "configs" / "bridge_a.yaml")
PAPER = str(ROOT / "configs" / "paper.yaml")
NAMES = ("C1", "L1", "R1", "R2", "R3")
runner = CliRunner()


def run(*args: str):
    return runner.invoke(app, list(args))


def sample(n: int = 7, seed: int = 3) -> np.ndarray:
    """n parameter sets of bridge (a) inside Eq. 16's bounds; the first is Table 2's."""
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(0, 1e-2, n), rng.uniform(0, 0.1, n), rng.uniform(0, 5000, (n, 3))])
    X[0] = [8e-3, 18.8e-3, 2908.0, 2984.0, 2992.0]
    return X


def write_csv(tmp_path: Path, X: np.ndarray, names=NAMES, name: str = "p.csv") -> str:
    path = tmp_path / name
    pd.DataFrame(X, columns=list(names)).to_csv(path, index=False, float_format="%.17g")
    return str(path)


def points_json(*args: str) -> dict:
    res = run("evaluate", *args, "--json")
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def optimiser_objective(cfg):
    """The Objective the optimiser builds (suspbench.optimise.job.optimise), captured at its solve."""
    import suspbench.optimise.solve as solve_module
    from suspbench.optimise import job

    captured = {}

    class Captured(Exception):
        pass

    def fake_solve(objective, space, opt, callback=None, x0=None):
        captured["objective"] = objective
        raise Captured

    real = solve_module.solve
    solve_module.solve = fake_solve
    try:
        with pytest.raises(Captured):
            job.optimise(build_experiment(cfg), cfg)
    finally:
        solve_module.solve = real
    return captured["objective"]


# ----------------------------------------------------------------------------------------------- (a)
def test_metrics_are_the_batched_library_call_and_the_objective_the_optimisers(tmp_path):
    X = sample()
    out = points_json(BRIDGE_A, "--points", write_csv(tmp_path, X))["points"]
    cfg = load_config(BRIDGE_A, [])
    exp = build_experiment(cfg)
    params = {n: X[:, j] for j, n in enumerate(NAMES)}
    batch = exact.stationary_rms(exp.car, exp.road, params, cfg.evaluator)
    f, viol = optimiser_objective(cfg)(X)
    assert len(out) == len(X)
    for i, p in enumerate(out):
        assert [p["values"][n] for n in NAMES] == X[i].tolist()  # the CSV round trip is exact
        assert p["metrics"] == {m: float(batch[m][i]) for m in METRICS}  # bit for bit
        assert p["objective"] == float(f[i])  # bit for bit: the optimiser's objective function
        assert p["feasible"] is bool(viol[i] == 0)
    assert any(p["feasible"] for p in out) or not any(viol == 0)


def test_each_row_matches_the_evaluate_command_on_that_row_alone(tmp_path):
    """Each row against ``suspbench evaluate`` of the config with that row's values (``--set``), and
    against the optimiser's objective of that row alone: bit for bit (the batch does not change a row)."""
    X = sample(4)
    out = points_json(BRIDGE_A, "--points", write_csv(tmp_path, X))["points"]
    cfg = load_config(BRIDGE_A, [])
    objective = optimiser_objective(cfg)
    for i, p in enumerate(out):
        sets = [
            a
            for n, v in zip(NAMES, X[i].tolist(), strict=True)
            for a in ("--set", f"suspension.values.{n}={v!r}")
        ]
        alone = points_json(BRIDGE_A, *sets)["candidate"]["rms"]
        for m in METRICS:
            assert p["metrics"][m] == alone[m], m
        f, _ = objective(X[i : i + 1])
        assert p["objective"] == float(f[0])


def test_batched_metrics_bit_for_bit_equal_each_row_evaluated_alone():
    cfg = load_config(BRIDGE_A, [])
    exp = build_experiment(cfg)
    X = sample()
    batch = exact.stationary_rms(exp.car, exp.road, {n: X[:, j] for j, n in enumerate(NAMES)}, cfg.evaluator)
    for i in range(len(X)):
        car = exp.car.with_values(dict(zip(NAMES, X[i], strict=True)))
        alone = exact.stationary_rms(car, exp.road, None, cfg.evaluator)
        assert all(float(batch[m][i]) == float(alone[m][0]) for m in METRICS)


def test_without_an_optimise_section_no_objective(tmp_path):
    text = Path(BRIDGE_A).read_text()
    head = text.split("\noptimise:")[0]
    tail = "\nevaluate:" + text.split("\nevaluate:")[1]
    cfg = tmp_path / "no_opt.yaml"
    cfg.write_text(head + tail)
    X = sample(3)
    out = points_json(str(cfg), "--points", write_csv(tmp_path, X))["points"]
    assert [set(p) for p in out] == [{"values", "metrics"}] * 3
    with_opt = points_json(BRIDGE_A, "--points", write_csv(tmp_path, X))["points"]
    assert [p["metrics"] for p in out] == [p["metrics"] for p in with_opt]


def test_units_in_cells(tmp_path):
    path = tmp_path / "u.csv"
    path.write_text("C1,L1,R1,R2,R3\n8 mF,18.8 mH,2.908 kohm,2984,2992\n0.008,0.0188,2908,2984,2992\n")
    out = points_json(BRIDGE_A, "--points", str(path))["points"]
    assert out[0] == out[1]


def test_non_finite_metrics_are_null_and_the_objective_the_optimisers_worst(monkeypatch):
    from suspbench.optimise.objective import WORST_OBJECTIVE

    real = exact.stationary_rms

    def second_row_diverges(*args, **kwargs):
        r = real(*args, **kwargs)
        return {m: np.where(np.arange(v.size) == 1, np.inf, v) for m, v in r.items()}

    monkeypatch.setattr(exact, "stationary_rms", second_row_diverges)
    exp = build_experiment(load_config(BRIDGE_A, []))
    out = points.evaluate_points(exp, NAMES, sample(3))["points"]
    assert all(v is None for v in out[1]["metrics"].values())
    assert out[1]["objective"] == WORST_OBJECTIVE and out[1]["feasible"] is False
    assert all(v is not None for p in (out[0], out[2]) for v in p["metrics"].values())
    json.dumps(out, allow_nan=False)  # plain JSON


# ----------------------------------------------------------------------------------------------- (b)
def test_row_order_is_the_files(tmp_path):
    X = sample(6, seed=11)
    fwd = points_json(BRIDGE_A, "--points", write_csv(tmp_path, X, name="f.csv"))["points"]
    rev = points_json(BRIDGE_A, "--points", write_csv(tmp_path, X[::-1], name="r.csv"))["points"]
    assert [p["values"] for p in fwd] == [dict(zip(NAMES, x.tolist(), strict=True)) for x in X]
    assert [p["values"] for p in rev] == [p["values"] for p in fwd[::-1]]
    objectives = [p["objective"] for p in fwd]
    assert len(set(objectives)) == len(objectives)  # distinct rows: order is observable
    assert [p["objective"] for p in rev] == objectives[::-1]
    # columns in another order than the tuned parameters' are still read by name
    shuffled = tmp_path / "s.csv"
    pd.DataFrame(X, columns=list(NAMES))[["R3", "C1", "R2", "L1", "R1"]].to_csv(
        shuffled, index=False, float_format="%.17g"
    )
    assert points_json(BRIDGE_A, "--points", str(shuffled)) == {"points": fwd}


# ----------------------------------------------------------------------------------------------- (c)
def test_committed_paper_optimum_of_bridge_a_reproduces_its_objective(tmp_path):
    from suspbench.report.results import load_view, objective_long

    res, _ = load_view(ROOT / "results" / "paper")  # the study's primary route (PSO)
    stored = objective_long(res, networks=["bridge_a"]).iloc[0]  # as `compare --table objective` reads it
    job_id = str(stored["best_job"])
    p = res.parameters[res.parameters["job_id"] == job_id].set_index("element")["value"]
    path = tmp_path / "opt.parquet"
    pd.DataFrame([{n: float(p[n]) for n in NAMES}]).to_parquet(path)
    out = points_json(PAPER, "--job", job_id, "--points", str(path))["points"]
    assert len(out) == 1
    assert out[0]["objective"] == pytest.approx(float(stored["objective"]), rel=1e-9, abs=0.0)
    assert out[0]["feasible"] is bool(stored["feasible"])
    # the stored metrics of the optimisation road agree too
    m = res.metrics
    rows = m[(m["job_id"] == job_id) & (m["case"] == "optimised") & (m["condition"] == "optimisation")]
    for metric, value in zip(rows["metric"], rows["value"], strict=True):
        assert out[0]["metrics"][metric] == pytest.approx(value, rel=1e-9)


# ----------------------------------------------------------------------------------------------- (d)
BAD = [
    ("extra.csv", "C1,L1,R1,R2,R3,X9\n0.008,0.0188,2908,2984,2992,1\n", ["X9"]),
    ("missing.csv", "C1,L1,R1,R2\n0.008,0.0188,2908,2984\n", ["R3", "missing"]),
    ("text.csv", "C1,L1,R1,R2,R3\n0.008,abc,2908,2984,2992\n", ["L1", "abc", "row 1", "inductance"]),
    (
        "inf.csv",
        "C1,L1,R1,R2,R3\n0.008,0.0188,2908,2984,2992\n0.008,0.0188,inf,2984,2992\n",
        ["R1", "inf", "row 2", "finite"],
    ),
    ("nan.csv", "C1,L1,R1,R2,R3\nnan,0.0188,2908,2984,2992\n", ["C1", "nan", "finite"]),
    ("empty_cell.csv", "C1,L1,R1,R2,R3\n0.008,,2908,2984,2992\n", ["L1", "''"]),
    ("unit.csv", "C1,L1,R1,R2,R3\n0.008,20 kg,2908,2984,2992\n", ["L1", "20 kg", "mass"]),
    ("negative.csv", "C1,L1,R1,R2,R3\n0.008,0.0188,-5,2984,2992\n", ["R1", "-5", ">= 0"]),
    ("header_only.csv", "C1,L1,R1,R2,R3\n", ["header_only.csv", "row"]),
    ("empty.csv", "", ["empty.csv", "CSV"]),
    ("bad.parquet", "not a parquet file", ["bad.parquet", "Parquet"]),
    ("points.txt", "C1,L1,R1,R2,R3\n", ["points.txt", ".csv or .parquet"]),
]


@pytest.mark.parametrize(("name", "text", "needles"), BAD, ids=[b[0] for b in BAD])
def test_bad_points_exit_2_one_line(tmp_path, name, text, needles):
    path = tmp_path / name
    path.write_text(text)
    res = run("evaluate", BRIDGE_A, "--points", str(path))
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and res.stdout == ""
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert name in lines[0]
    for needle in needles:
        assert needle in lines[0], lines[0]


def test_bad_parquet_cells_and_missing_file_exit_2(tmp_path):
    path = tmp_path / "b.parquet"
    df = pd.DataFrame({"C1": [8e-3], "L1": [True], "R1": [2908.0], "R2": [2984.0], "R3": [2992.0]})
    df.to_parquet(path)
    res = run("evaluate", BRIDGE_A, "--points", str(path))
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert len(res.stderr.strip().splitlines()) == 1 and "L1" in res.stderr and "True" in res.stderr
    res = run("evaluate", BRIDGE_A, "--points", str(tmp_path / "nope.csv"))
    assert res.exit_code == 2 and "nope.csv" in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_a_sweep_needs_one_job(tmp_path):
    res = run("evaluate", PAPER, "--points", write_csv(tmp_path, sample(1)))
    assert res.exit_code == 2 and "--points" in res.stderr and "--job" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


# ----------------------------------------------------------------------------------------------- (e)
def test_parquet_and_csv_give_identical_output(tmp_path):
    X = sample(5, seed=7)
    csv = write_csv(tmp_path, X)
    pq = tmp_path / "p.parquet"
    pd.DataFrame(X, columns=list(NAMES)).to_parquet(pq)
    a = run("evaluate", BRIDGE_A, "--points", csv, "--json")
    b = run("evaluate", BRIDGE_A, "--points", str(pq), "--json")
    assert a.exit_code == b.exit_code == 0
    assert a.stdout == b.stdout
    table_csv = run("evaluate", BRIDGE_A, "--points", csv)
    table_pq = run("evaluate", BRIDGE_A, "--points", str(pq))
    assert table_csv.exit_code == 0, table_csv.output
    assert table_csv.stdout.splitlines()[2:] == table_pq.stdout.splitlines()[2:]  # titles name the file
    assert "objective" in table_csv.stdout and "feasible" in table_csv.stdout


def test_the_library_reads_tuned_parameters_as_the_optimiser_searches_them():
    cfg = load_config(BRIDGE_A, [])
    exp = build_experiment(cfg)
    tuned = points.tuned_parameters(exp)
    assert tuple(p.name for p in tuned) == NAMES == tuple(optimiser_objective(cfg).names)
    assert [p.unit for p in tuned] == ["F", "H", "ohm", "ohm", "ohm"]

"""Eq. 13/15 objective, PSO vs DE cross-check, the optimisation job and the optimise CLI."""

from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest

from suspbench.optimise import pso
from suspbench.optimise.de import minimise_de
from suspbench.optimise.objective import PAPER_TERMS, Objective, degeneracy
from suspbench.optimise.space import SearchSpace
from suspbench.paper import PAPER_VALUES
from suspbench.physics import exact
from suspbench.physics.metrics import ZERO_TOL
from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
from suspbench.physics.vehicle import PAPER_VEHICLE as V
from suspbench.physics.vehicle import build_car, passive_car

NAMES = ("C1", "L1", "R1", "R2", "R3")
UPPER = [10e-3, 100e-3, 5000.0, 5000.0, 5000.0]
U = 20 / 3.6  # Section 3: the optimisation runs at 20 km/h


@pytest.fixture(scope="module")
def problem():
    road = RoadSpec("filtered", ISO_CLASSES["C"], U, delay=resolve_delay("wheelbase", V.l1, V.l2, V.track, U))
    car = build_car(V, "series", "bridge_a", {})
    passive = {k: float(v[0]) for k, v in exact.rms(passive_car(V), road).items()}
    return car, road, passive


def point(values):
    return np.array([[values[n] for n in NAMES]])


def test_shorted_network_is_exactly_passive_and_feasible(problem):
    car, road, passive = problem
    obj = Objective(car, road, NAMES, passive)
    f, v = obj(point({"C1": 1e-3, "L1": 1e-2, "R1": 0.0, "R2": 0.0, "R3": 100.0}))
    assert f[0] == pytest.approx(5.0, abs=1e-12)  # five ratios of exactly 1
    assert v[0] == 0.0
    assert degeneracy(car, passive_car(V), {"C1": 1e-3, "L1": 1e-2, "R1": 0.0, "R2": 0.0, "R3": 100.0})


def test_objective_is_the_sum_of_rms_ratios(problem):
    car, road, passive = problem
    obj = Objective(car, road, NAMES, passive)
    x = point(PAPER_VALUES["bridge_a"])
    rms = exact.rms(car, road, {n: x[:, j] for j, n in enumerate(NAMES)})
    expect = sum(rms[t][0] / passive[t] for t in PAPER_TERMS)
    f, v = obj(x)
    assert f[0] == pytest.approx(expect, rel=1e-12)
    # Table 2's bridge (a) in the series layout is WORSE than passive on the paper's own objective
    assert f[0] > 5.0 and v[0] > 0
    weighted = Objective(car, road, NAMES, passive, terms={"body_acc": 2.0})
    assert weighted(x)[0][0] == pytest.approx(2 * rms["body_acc"][0] / passive["body_acc"], rel=1e-12)
    free = Objective(car, road, NAMES, passive, constraints="none")
    assert free(x)[1][0] == 0.0


def test_every_element_at_zero_is_finite(problem):
    car, road, passive = problem
    f, v = Objective(car, road, NAMES, passive)(np.zeros((1, 5)))
    assert np.isfinite(f).all() and np.isfinite(v).all()


def test_pso_and_de_agree_on_the_resonator_subspace(problem):
    """R1 = R3 = 0, R2 = 5000: the network is C1 || L1 || R2. Both optimisers tune C1 and L1."""
    car, road, passive = problem
    base = Objective(car, road, NAMES, passive)

    def sub(X):
        full = np.column_stack(
            [X[:, 0], X[:, 1], np.zeros(len(X)), np.full(len(X), 5000.0), np.zeros(len(X))]
        )
        return base(full)

    space = SearchSpace([1e-4, 1e-3], [10e-3, 100e-3], "log", names=("C1", "L1"))
    r_pso = pso.minimise(sub, space, seed=0)
    r_de = minimise_de(sub, space, seed=0, maxiter=200, popsize=20, tol=1e-10)
    # exact evaluator: no point of this subspace is feasible (body acceleration stays >= 4.9e-6 above
    # passive; the grid's "feasible" points were quadrature error); both optimisers agree on that
    assert r_de.feasible == r_pso.feasible
    assert abs(r_pso.objective - r_de.objective) < 1e-3
    assert not r_de.feasible or r_de.objective <= 5.0 + 1e-9


SMALL = textwrap.dedent(
    """
    name: small
    suspension: {layout: series, network: bridge_a}
    road: {class: C, speed: 20 km/h}
    optimise:
      seed: SEED
      restarts: 2
      pso: {particles: 8, iterations: 5}
    evaluate:
      - {name: random_20mps, road: {speed: 20 m/s}}
      - {name: pulse_20kmh, pulse: {speed: 20 km/h}}
    """
)


def small_job(tmp_path, seed=1):
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand_jobs

    p = tmp_path / f"small{seed}.yaml"
    p.write_text(SMALL.replace("SEED", str(seed)))
    return expand_jobs(load_config(p))[0]


def test_run_job_contract_and_determinism(tmp_path):
    from suspbench.optimise.job import run_job

    job = small_job(tmp_path)
    a, b = run_job(job), run_job(job)
    assert a["job"]["status"] == "done"
    # two restarts of 8 particles x (1 + 5 iterations), each followed by its polish (one history row each)
    assert [h["stage"] for h in a["history"]] == (["swarm"] * 6 + ["polish"]) * 2
    assert [h["restart"] for h in a["history"]] == [0] * 7 + [1] * 7
    assert a["history"][5]["evaluations"] == 8 * 6
    assert a["job"]["evaluations"] == a["history"][-1]["evaluations"] > 2 * 8 * 6
    assert a["job"]["restarts"] == 2 and 1 <= a["job"]["agreement"] <= 2
    assert a["job"]["objective_spread"] >= 0 and a["job"]["optimality"]
    best = [h["best_objective"] for h in a["history"] if h["best_objective"] is not None]
    assert best[-1] == a["job"]["objective"] and all(y <= x for x, y in zip(best, best[1:], strict=False))
    assert [p["element"] for p in a["parameters"]] == ["C1", "L1", "R1", "R2", "R3"]  # Eq. 14 order
    assert {p["unit"] for p in a["parameters"]} == {"ohm", "F", "H"}
    conds = {(r["condition"], r["excitation"], r["statistic"]) for r in a["metrics"]}
    assert conds == {
        ("optimisation", "random", "rms"),
        ("random_20mps", "random", "rms"),
        ("pulse_20kmh", "pulse", "p2p"),
    }
    assert (
        a["parameters"] == b["parameters"] and a["metrics"] == b["metrics"] and a["history"] == b["history"]
    )
    c = run_job(small_job(tmp_path, seed=2))
    assert c["history"] != a["history"]
    # the passive rows really are the passive car, and change_pct is signed (optimised - passive)
    for r in a["metrics"]:
        if r["case"] == "optimised" and r["value"]:
            pas = next(
                q["value"]
                for q in a["metrics"]
                if q["case"] == "passive" and q["condition"] == r["condition"] and q["metric"] == r["metric"]
            )
            if abs(pas) <= ZERO_TOL:  # e.g. the pulse roll (~1e-13): one rule, no change %
                assert r["change_pct"] is None, r
                continue
            assert r["change_pct"] == pytest.approx(100 * (r["value"] - pas) / pas, rel=1e-9, abs=1e-9)
    roll = [r for r in a["metrics"] if r["condition"] == "pulse_20kmh" and r["metric"] == "roll_acc"]
    assert roll and all(
        r["value"] < ZERO_TOL and r["change_pct"] is None for r in roll
    )  # a value at 0 has no percent change


def test_optimise_cli_json(tmp_path):
    from typer.testing import CliRunner

    from suspbench.cli import app

    cfg = tmp_path / "small.yaml"
    cfg.write_text(SMALL.replace("SEED", "1"))
    res = CliRunner().invoke(app, ["optimise", str(cfg), "--out", str(tmp_path / "out"), "--json", "--quiet"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output[res.output.index("{") :])
    assert set(out) >= {"objective", "feasible", "values", "metrics"}
    assert set(out["values"]) == set(NAMES)
    assert set(out["metrics"]) == {"passive", "candidate", "change_pct"}
    assert len(out["metrics"]["candidate"]["rms"]) == 11 and len(out["metrics"]["candidate"]["p2p"]) == 11
    assert (tmp_path / "out" / "metrics.parquet").is_file()


def test_real_jobs_identical_with_one_and_two_workers(tmp_path):
    """The real job function through the runner: 1 worker (in-process) and 2 (spawned processes)."""
    import pandas as pd

    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand_jobs
    from suspbench.runner.run import run_jobs

    cfg = tmp_path / "two.yaml"
    cfg.write_text(SMALL.replace("SEED", "1") + "sweep: {suspension.network: [bridge_a, sp_d]}\n")
    jobs = expand_jobs(load_config(cfg))
    for n in (1, 2):
        s = run_jobs(jobs, tmp_path / f"w{n}", workers=n, quiet=True, progress=False)
        assert s.ok
    for table in ("metrics", "parameters", "history"):
        a = pd.read_parquet(tmp_path / "w1" / f"{table}.parquet")
        b = pd.read_parquet(tmp_path / "w2" / f"{table}.parquet")
        pd.testing.assert_frame_equal(a, b)

"""The runner's dispatch order: longest first by the job's cost estimate, nested positive-real ladders in
their given order, and results that do not depend on the order (or on the number of workers)."""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Iterator
from pathlib import Path

import pytest

from suspbench.optimise.cost import job_cost, job_evaluations
from suspbench.runner.executors import Executor, ProcessExecutor, execute
from suspbench.runner.run import DEFAULT_FN, dispatch_order, keeps_order, run_jobs
from tests import runner_fake_jobs as fake

DET = "tests.runner_fake_jobs:deterministic_job"
COST_PATH = "tests.test_dispatch:_cost_of_seed"  # a cost given by its import string
ROOT = Path(__file__).resolve().parents[1]
#: the tables whose bytes must not depend on the order (provenance.parquet holds the wall times)
TABLES = ("jobs", "metrics", "parameters", "history")


def _ids(jobs):
    return [j["job_id"] for j in jobs]


def _cost_of_seed(job):
    return job["config"]["seed"]


def _pr_job(jid, degree, *, nested=True, where="network", layout="series", cost=0):
    sus = {"layout": layout, "network": "bridge_a"}
    sus[where] = {"positive_real": {"degree": degree}}
    return {"job_id": jid, "config": {"suspension": sus, "optimise": {"nested": nested}, "seed": cost}}


def test_plain_jobs_go_longest_first_and_ties_keep_their_order():
    costs = [3, 9, 1, 9, 4, 1]
    jobs = [fake.make_job(i, seed=c) for i, c in enumerate(costs)]
    order = dispatch_order(jobs, _cost_of_seed)
    assert [j["config"]["seed"] for j in order] == [9, 9, 4, 3, 1, 1]
    assert _ids(order) == ["job001", "job003", "job004", "job000", "job002", "job005"]  # stable on ties
    assert dispatch_order(jobs, None) == jobs  # no cost: the given order


def test_a_cost_that_raises_counts_as_zero():
    jobs = [fake.make_job(i, seed=s) for i, s in enumerate([1, -1, 2])]

    def cost(job):
        if job["config"]["seed"] < 0:
            raise ValueError("no such network")
        return job["config"]["seed"]

    assert _ids(dispatch_order(jobs, cost)) == ["job002", "job000", "job001"]


def test_nested_positive_real_ladders_keep_their_places_lowest_degree_first():
    # rungs cost more with the degree, so a longest-first sort would put degree 3 before degree 1
    jobs = [
        fake.make_job(0, seed=1),
        _pr_job("net_d1", 1, cost=10),
        _pr_job("net_d2", 2, cost=20),
        fake.make_job(3, seed=5),
        _pr_job("strut_d1", 1, where="layout", cost=11),
        _pr_job("net_d3", 3, cost=30),
        _pr_job("strut_d2", 2, where="layout", cost=21),
        _pr_job("free_d1", 1, nested=False, cost=2),  # not nested: no ladder, sorted like the others
        _pr_job("free_d2", 2, nested=False, cost=4),
        fake.make_job(9, seed=3),
    ]
    order = dispatch_order(jobs, _cost_of_seed)
    assert _ids(order) == [
        "job003",  # 5
        "net_d1",  # the nested places, lowest degree first (stable within a degree)
        "strut_d1",
        "free_d2",  # 4
        "net_d2",
        "strut_d2",
        "net_d3",
        "job009",  # 3
        "free_d1",  # 2
        "job000",  # 1
    ]
    assert [keeps_order(j) for j in jobs] == [False, True, True, False, True, True, True, False, False, False]
    unset = _pr_job("default", 2, nested=None)  # unset: the family's default, the nested ladder
    assert keeps_order(unset)
    assert not keeps_order({"job_id": "x", "config": {"suspension": "bridge_a"}})


def test_a_real_positive_real_study_runs_its_degrees_ascending():
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand

    jobs = [j.to_dict() for j in expand(load_config(ROOT / "configs" / "bound.yaml"))]
    assert all(keeps_order(j) for j in jobs)
    costs = [job_cost(j) for j in jobs]
    assert costs != sorted(costs, reverse=True)  # longest first would reorder them
    order = dispatch_order(jobs, job_cost)
    assert sorted(j["job_id"] for j in order) == sorted(j["job_id"] for j in jobs)
    degrees = [_degree(j) for j in order]
    assert degrees == sorted(degrees) and degrees != [_degree(j) for j in jobs]


def _degree(job) -> int:
    sus = job["config"]["suspension"]
    spec = sus["layout"] if isinstance(sus["layout"], dict) else sus["network"]
    return spec["positive_real"]["degree"]


def test_job_cost_is_the_plan_estimate():
    from suspbench import plan
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand

    assert plan.job_evaluations is job_evaluations  # one estimate, defined below the runner
    (job,) = expand(load_config(ROOT / "configs" / "bridge_a.yaml", ["optimise.restarts=2"]))
    assert job_cost(job.to_dict()) == float(job_evaluations(job.config)[0]) > 0


class _Recorder(Executor):
    """Runs jobs in this process and records the order they were handed over."""

    def __init__(self):
        self.seen: list[str] = []

    def map_unordered(self, fn_path: str, jobs: Iterable) -> Iterator:
        for job in jobs:
            self.seen.append(job["job_id"])
            yield job, execute(fn_path, job)


def test_run_jobs_submits_longest_first(tmp_path):
    jobs = [fake.make_job(i, seed=s) for i, s in enumerate([2, 7, 5])]
    rec = _Recorder()
    run_jobs(jobs, tmp_path / "a", fn=DET, executor=rec, quiet=True, cost=_cost_of_seed)
    assert rec.seen == ["job001", "job002", "job000"]
    rec = _Recorder()
    run_jobs(jobs, tmp_path / "b", fn=DET, executor=rec, quiet=True)  # another job function: given order
    assert rec.seen == ["job000", "job001", "job002"]
    for cost, want in (
        ("given", ["job000", "job001", "job002"]),
        (COST_PATH, ["job001", "job002", "job000"]),
    ):
        rec = _Recorder()
        run_jobs(jobs, tmp_path / cost.replace(":", "_"), fn=DET, executor=rec, quiet=True, cost=cost)
        assert rec.seen == want


def _tiny_jobs():
    """Four quick jobs of configs/paper.yaml, two budgets (the longer ones are given last)."""
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand

    small = ["optimise.pso.particles=4", "optimise.restarts=1"]
    out = []
    for iterations in (2, 5):
        cfg = load_config(ROOT / "configs" / "paper.yaml", [*small, f"optimise.pso.iterations={iterations}"])
        out += [j.to_dict() for j in expand(cfg)[:2]]
    return out


def _digests(out_dir: Path) -> dict[str, str]:
    return {t: hashlib.sha256((out_dir / f"{t}.parquet").read_bytes()).hexdigest() for t in TABLES}


def _reversed_cost(job):
    return -job_cost(job)


@pytest.mark.slow
def test_tables_are_byte_identical_across_orders_and_workers(tmp_path):
    jobs = _tiny_jobs()
    assert _ids(dispatch_order(jobs, job_cost)) == _ids(jobs[2:] + jobs[:2])  # the default reorders them
    orders = {"lpt": None, "given": "given", "reversed": _reversed_cost}

    # in this process, one job after the other
    serial = set()
    for name, cost in orders.items():
        s = run_jobs(jobs, tmp_path / f"serial-{name}", fn=DEFAULT_FN, workers=1, quiet=True, cost=cost)
        assert s.ok and s.done == 4
        serial.add(tuple(_digests(tmp_path / f"serial-{name}").values()))
    assert len(serial) == 1

    # process pools of 1 and 2 workers, one BLAS thread per worker (a run in this process uses this
    # process's BLAS threads, whose rounding may differ in the last digits: compared among themselves)
    pooled = set()
    for workers, name in ((1, "given"), (2, "lpt"), (2, "reversed")):
        d = tmp_path / f"pool{workers}-{name}"
        with ProcessExecutor(workers) as ex:
            s = run_jobs(jobs, d, fn=DEFAULT_FN, executor=ex, quiet=True, cost=orders[name])
        assert s.ok and s.done == 4
        pooled.add(tuple(_digests(d).values()))
    assert len(pooled) == 1

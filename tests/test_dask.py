"""The Dask executor on a real LocalCluster (2 worker processes, 1 thread each), one per module."""

from __future__ import annotations

import pyarrow.parquet as pq
import pytest

from tests import runner_fake_jobs as fake

pytest.importorskip("dask.distributed")

from suspbench.runner import DaskExecutor, run_jobs  # noqa: E402

DET = "tests.runner_fake_jobs:deterministic_job"


@pytest.fixture(scope="module")
def cluster():
    """A DaskExecutor that started its own LocalCluster (the ``--executor dask`` path without address)."""
    ex = DaskExecutor(workers=2, dashboard_address=None)
    ex.start()
    try:
        info = ex.client.scheduler_info()
        assert len(info["workers"]) == 2
        assert all(w["nthreads"] == 1 for w in info["workers"].values())
        yield ex
    finally:
        ex.close()


def jobs_(n, **cfg):
    return [fake.make_job(i, **cfg) for i in range(n)]


def test_dask_equals_serial_and_two_processes(tmp_path, cluster):
    jobs = jobs_(6)
    assert run_jobs(jobs, tmp_path / "dask", fn=DET, executor=cluster, quiet=True).ok
    assert run_jobs(jobs, tmp_path / "serial", fn=DET, workers=1, quiet=True).ok
    assert run_jobs(jobs, tmp_path / "procs", fn=DET, workers=2, quiet=True).ok
    fake.assert_same_tables(tmp_path / "dask", tmp_path / "serial")
    fake.assert_same_tables(tmp_path / "dask", tmp_path / "procs")


def test_dask_failing_job_and_resume_via_scheduler_address(tmp_path, cluster):
    jobs = jobs_(4)
    jobs[1] = fake.make_job(1, fail=True)
    # the --scheduler ADDRESS path: a new client joins the running cluster
    s = run_jobs(
        jobs,
        tmp_path,
        fn="tests.runner_fake_jobs:failing_job",
        executor="dask",
        scheduler=cluster.address,
        quiet=True,
    )
    assert s.failed == [("job001", "ValueError: boom in job001 second line")] and s.done == 3
    jt = pq.read_table(tmp_path / "jobs.parquet").to_pandas().set_index("job_id")
    assert list(jt.status) == ["done", "failed", "done", "done"]
    assert jt.loc["job001", "error"] == "ValueError: boom in job001 second line"
    again = run_jobs(jobs, tmp_path, fn=DET, executor=cluster, quiet=True)
    assert (again.done, again.skipped, again.failed) == (1, 3, [])


def test_dask_workers_pin_threads(cluster):
    with_env = list(cluster.map_unordered("tests.runner_fake_jobs:env_job", jobs_(2)))
    assert len(with_env) == 2
    assert all(r["job"]["method"].split(";")[0] == "1,1,1" for _, r in with_env)

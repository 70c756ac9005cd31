"""run_jobs and the process/serial executors: failures, resume, --force, determinism, thread pinning."""

from __future__ import annotations

import json
import os
import time

import pyarrow.parquet as pq
import pytest

from suspbench.runner import ProcessExecutor, SerialExecutor, run_jobs, store
from suspbench.runner.executors import THREAD_VARS, execute, load_function, make_executor
from tests import runner_fake_jobs as fake

DET = "tests.runner_fake_jobs:deterministic_job"


def jobs_(n, **cfg):
    return [fake.make_job(i, **cfg) for i in range(n)]


@pytest.mark.parametrize("workers", [1, 2])
def test_failing_job_is_recorded_and_others_finish(tmp_path, workers):
    jobs = jobs_(5)
    jobs[2] = fake.make_job(2, fail=True)
    s = run_jobs(jobs, tmp_path, fn="tests.runner_fake_jobs:failing_job", workers=workers, quiet=True)
    msg = "ValueError: boom in job002 second line"
    assert s.failed == [("job002", msg)]
    assert (s.done, s.skipped, s.interrupted, s.ok) == (4, 0, False, False)
    jt = pq.read_table(tmp_path / "jobs.parquet").to_pandas().set_index("job_id")
    assert jt.loc["job002", "status"] == "failed" and jt.loc["job002", "error"] == msg
    pt = pq.read_table(tmp_path / "provenance.parquet").to_pandas().set_index("job_id")
    assert pt.loc["job002", "wall_s"] >= 0 and pt.loc["job002", "started"] <= pt.loc["job002", "finished"]
    assert (jt.drop(index="job002").status == "done").all() and jt.drop(index="job002").error.isna().all()
    part = json.loads((tmp_path / "parts" / "job002.json").read_text())
    assert "Traceback" in part["traceback"] and "boom in job002" in part["traceback"]
    metrics = pq.read_table(tmp_path / "metrics.parquet").to_pandas()
    assert "job002" not in set(metrics.job_id) and metrics.job_id.nunique() == 4


def test_failed_jobs_run_again_on_rerun(tmp_path):
    jobs = jobs_(3)
    jobs[1] = fake.make_job(1, fail=True)
    run_jobs(jobs, tmp_path, fn="tests.runner_fake_jobs:failing_job", workers=1, quiet=True)
    s = run_jobs(jobs, tmp_path, fn=DET, workers=1, quiet=True)  # "fixed" job function
    assert (s.done, s.skipped, s.failed) == (1, 2, [])
    assert set(pq.read_table(tmp_path / "jobs.parquet").column("status").to_pylist()) == {"done"}


def test_bad_result_becomes_failure(tmp_path):
    s = run_jobs(jobs_(2), tmp_path, fn="tests.runner_fake_jobs:bad_result_job", workers=1, quiet=True)
    assert [jid for jid, _ in s.failed] == ["job000", "job001"]
    assert all("result.metrics[0].value" in err and "expected float64" in err for _, err in s.failed)


def test_skip_on_rerun_and_force(tmp_path):
    jobs = jobs_(4)
    first = run_jobs(jobs, tmp_path, fn=DET, workers=1, quiet=True)
    assert (first.done, first.skipped) == (4, 0)
    before = pq.read_table(tmp_path / "provenance.parquet").column("started").to_pylist()
    again = run_jobs(jobs, tmp_path, fn=DET, workers=1, quiet=True)
    assert (again.done, again.skipped, again.failed) == (0, 4, [])
    assert pq.read_table(tmp_path / "provenance.parquet").column("started").to_pylist() == before
    more = run_jobs(jobs_(6), tmp_path, fn=DET, workers=1, quiet=True)  # a bigger matrix: only new jobs run
    assert (more.done, more.skipped) == (2, 4)
    forced = run_jobs(jobs, tmp_path, fn=DET, workers=1, quiet=True, force=True)
    assert (forced.done, forced.skipped) == (4, 0)
    after = pq.read_table(tmp_path / "provenance.parquet").column("started").to_pylist()
    # the tables keep the two jobs of the bigger matrix; the four forced ones were run again
    assert len(after) == 6 and all(a > b for a, b in zip(after[:4], before, strict=True))


def test_tables_keep_the_jobs_of_earlier_runs(tmp_path, capsys):
    run_jobs(jobs_(3), tmp_path, fn=DET, workers=1, quiet=True)
    run_jobs(jobs_(2), tmp_path, fn=DET, workers=1)
    assert pq.read_table(tmp_path / "jobs.parquet").column("job_id").to_pylist() == [
        "job000",
        "job001",
        "job002",
    ]
    err = capsys.readouterr().err
    assert "2 jobs: 0 run, 2 already done, 0 failed" in err and "also keep 1 job of earlier runs" in err


def test_one_vs_two_workers_identical(tmp_path):
    jobs = jobs_(6)
    s1 = run_jobs(jobs, tmp_path / "w1", fn=DET, workers=1, quiet=True)
    s2 = run_jobs(jobs, tmp_path / "w2", fn=DET, workers=2, quiet=True)
    assert s1.ok and s2.ok and s1.done == s2.done == 6
    fake.assert_same_tables(tmp_path / "w1", tmp_path / "w2")
    # and the part files agree apart from timing
    for jid in (j["job_id"] for j in jobs):
        a, b = (json.loads((tmp_path / w / "parts" / f"{jid}.json").read_text()) for w in ("w1", "w2"))
        for p in (a, b):
            for k in store.TIMING_COLUMNS:
                p["job"].pop(k)
        assert a == b


def test_process_workers_pin_threads_and_env_is_restored(tmp_path, monkeypatch):
    monkeypatch.setenv("OMP_NUM_THREADS", "7")
    monkeypatch.delenv("MKL_NUM_THREADS", raising=False)
    jobs = jobs_(4)
    with ProcessExecutor(2) as ex:
        assert os.environ["OMP_NUM_THREADS"] == "1"
        results = list(ex.map_unordered("tests.runner_fake_jobs:env_job", jobs))
    assert sorted(j["job_id"] for j, _ in results) == [j["job_id"] for j in jobs]
    pids = set()
    for _, r in results:
        env, pid = r["job"]["method"].split(";")
        assert env == "1,1,1"
        pids.add(int(pid))
    assert os.getpid() not in pids
    assert os.environ["OMP_NUM_THREADS"] == "7" and "MKL_NUM_THREADS" not in os.environ
    assert {v: os.environ.get(v) for v in THREAD_VARS}["OMP_NUM_THREADS"] == "7"


@pytest.mark.parametrize("workers", [1, 2])
def test_a_job_runs_on_one_blas_thread_in_the_calling_process_as_on_a_worker(tmp_path, workers):
    """A threaded BLAS sums in another order: a job run in the calling process (1 worker) must see the
    single BLAS thread a worker process has, or the same seed gives other numbers with 1 worker than
    with 2 (seen: a road test's peak-to-peak changes by 65 % points between the two)."""
    from threadpoolctl import threadpool_limits

    from suspbench.runner.run import run_jobs

    with threadpool_limits(limits=2, user_api="blas"):  # the caller's BLAS is threaded
        run_jobs(
            jobs_(2), tmp_path, fn="tests.runner_fake_jobs:blas_threads_job", workers=workers, quiet=True
        )
    import pandas as pd

    assert set(pd.read_parquet(tmp_path / "jobs.parquet")["method"]) == {"1"}


def test_closing_early_cancels_and_does_not_wait(tmp_path):
    jobs = [fake.make_job(0, sleep_s=0.0)] + [fake.make_job(i, sleep_s=30) for i in range(1, 6)]
    with ProcessExecutor(2) as ex:
        gen = ex.map_unordered("tests.runner_fake_jobs:sleepy_job", jobs)
        job, result = next(gen)
        assert job["job_id"] == "job000" and result["job"]["status"] == "done"
        t0 = time.monotonic()
        gen.close()
    assert time.monotonic() - t0 < 10  # the 30 s jobs in flight were stopped, not awaited


def test_crashed_worker_fails_its_jobs_and_pool_recovers(tmp_path):
    jobs = [fake.make_job(0, crash=True)] + [fake.make_job(i, sleep_s=0.3) for i in range(1, 8)]
    s = run_jobs(jobs, tmp_path, fn="tests.runner_fake_jobs:crash_job", workers=2, quiet=True)
    failed = dict(s.failed)
    assert "worker process died" in failed["job000"]
    assert all("worker process died" in e for e in failed.values())
    assert s.done + len(s.failed) == 8
    assert "job007" not in failed  # submitted after the pool was replaced
    s2 = run_jobs(jobs, tmp_path, fn=DET, workers=2, quiet=True)
    assert s2.ok and s2.done == len(failed)


def test_serial_executor_catches_errors_like_the_pool():
    job = fake.make_job(0, fail=True)
    with SerialExecutor() as ex:
        ((j, r),) = list(ex.map_unordered("tests.runner_fake_jobs:failing_job", [job]))
    assert r["job"]["status"] == "failed" and r["job"]["error"].startswith("ValueError: boom")
    assert r == {**r, **{"metrics": [], "parameters": [], "history": []}}
    assert execute("tests.runner_fake_jobs:failing_job", job)["job"]["error"] == r["job"]["error"]


def test_make_executor_and_validation(tmp_path):
    assert isinstance(make_executor("process", 1), SerialExecutor)
    assert isinstance(make_executor("process", 3), ProcessExecutor)
    for bad in [dict(kind="spark"), dict(workers=0), dict(kind="process", scheduler="tcp://x:1")]:
        with pytest.raises(ValueError):
            make_executor(**bad)
    with pytest.raises(ValueError, match="module:function|package.module:function"):
        load_function("no_colon_here")
    with pytest.raises(ImportError):
        run_jobs(jobs_(1), tmp_path, fn="no_such_module_xyz:run", quiet=True)
    with pytest.raises(ValueError, match="twice"):
        run_jobs([fake.make_job(1), fake.make_job(1)], tmp_path, fn=DET, quiet=True)
    with pytest.raises(ValueError, match="job_id"):
        run_jobs([{"job_id": "../evil", "config": {}, "swept": {}}], tmp_path, fn=DET, quiet=True)


def test_empty_job_list_writes_empty_tables(tmp_path):
    s = run_jobs([], tmp_path, fn=DET, quiet=True)
    assert (s.done, s.skipped, s.failed, s.interrupted) == (0, 0, [], False)
    assert all(pq.read_table(tmp_path / f"{t}.parquet").num_rows == 0 for t in store.TABLES)
    info = json.loads((tmp_path / "run.json").read_text())
    assert info["jobs"] == 0 and info["provenance"]["python_version"]


def test_provenance_columns(tmp_path):
    import platform

    import numpy
    import scipy

    import suspbench

    run_jobs(jobs_(1), tmp_path, fn=DET, workers=1, quiet=True)
    row = pq.read_table(tmp_path / "jobs.parquet").to_pylist()[0]
    assert not set(store.VOLATILE_COLUMNS) & set(row)  # jobs.parquet is the same on every run
    row.update(pq.read_table(tmp_path / "provenance.parquet").to_pylist()[0])
    assert row["suspbench_version"] == suspbench.__version__
    assert row["physics_version"] == suspbench.PHYSICS_VERSION
    assert row["numpy_version"] == numpy.__version__ and row["scipy_version"] == scipy.__version__
    assert row["python_version"] == platform.python_version()
    assert row["platform"] == platform.platform()
    assert row["git_commit"] is None or len(row["git_commit"]) == 40


def test_git_commit_never_fails(tmp_path):
    from suspbench.runner.provenance import git_commit

    assert git_commit(tmp_path) is None  # not a checkout
    assert git_commit(tmp_path / "missing") is None


# ---------------------------------------------------------------------------------------------- CLI


@pytest.fixture
def fake_config(monkeypatch):
    """``suspbench optimise`` with the config loader and sweep expansion replaced by fakes."""
    import types

    import suspbench.config.loader as loader
    import suspbench.config.sweep as sweep

    seen = {}

    def load_config(path, overrides=()):
        seen["args"] = (path, list(overrides))
        return types.SimpleNamespace(
            name="fakecfg",
            routes=None,
            optimise=types.SimpleNamespace(front=None),
            fail=any(o == "fail=1" for o in overrides),
        )

    def expand_jobs(cfg):
        jobs = jobs_(3)
        if cfg.fail:
            jobs[1] = fake.make_job(1, fail=True)
        return jobs

    monkeypatch.setattr(loader, "load_config", load_config)
    monkeypatch.setattr(sweep, "expand_jobs", expand_jobs)
    return seen


def _cli(*args):
    from typer.testing import CliRunner

    from suspbench.cli import app

    return CliRunner().invoke(app, ["optimise", *args])


def test_cli_optimise_runs_and_lists_failures(tmp_path, fake_config, monkeypatch):
    fn = ["--job-fn", "tests.runner_fake_jobs:failing_job", "--workers", "1"]
    ok = _cli("cfg.yaml", "--out", str(tmp_path / "a"), "--quiet", *fn)
    assert ok.exit_code == 0, ok.output
    assert pq.read_table(tmp_path / "a" / "jobs.parquet").num_rows == 3
    bad = _cli("cfg.yaml", "--out", str(tmp_path / "b"), "--set", "fail=1", "--quiet", *fn)
    assert bad.exit_code == 1
    assert "1 of 3 jobs failed" in bad.output and "job001: ValueError: boom in job001" in bad.output
    assert fake_config["args"] == ("cfg.yaml", ["fail=1"])
    monkeypatch.chdir(tmp_path)  # default --out: results/<name>
    assert _cli("cfg.yaml", "--quiet", *fn).exit_code == 0
    assert (tmp_path / "results" / "fakecfg" / "jobs.parquet").is_file()


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--executor", "spark"], "--executor: got 'spark'"),
        (["--scheduler", "tcp://localhost:1"], "--scheduler"),
    ],
)
def test_cli_optimise_bad_options(tmp_path, fake_config, args, expected):
    r = _cli("cfg.yaml", "--out", str(tmp_path), *args)
    assert r.exit_code == 2 and expected in r.output


def test_a_passive_strut_is_not_labelled_with_a_network():
    from suspbench.runner.run import job_label

    job = {"job_id": "abc123abc123", "swept": {"vehicle.b": 30.0}}
    assert (
        job_label(job, {"network": "bridge_a", "layout": "passive"}) == "passive vehicle.b=30 (abc123abc123)"
    )
    assert job_label(job, {"network": "bridge_a", "layout": "series"}).startswith("bridge_a series ")


def test_workers_do_not_run_the_parent_main_module_again(tmp_path):
    """The fork server imports the parent's main module once (as multiprocessing's own default does), so
    that a worker does not import it again before its first job: a script that logs each import of
    itself is imported once by the run's process and once by the fork server, never by the 2 workers."""
    import subprocess
    import sys

    log = tmp_path / "imports.log"
    script = tmp_path / "main_script.py"
    script.write_text(
        "import os\n"
        f"with open({str(log)!r}, 'a') as f:\n"
        "    f.write(f'{__name__} {os.getpid()}\\n')\n"
        "if __name__ == '__main__':\n"
        "    from suspbench.runner import run_jobs\n"
        "    from tests import runner_fake_jobs as fake\n"
        f"    s = run_jobs([fake.make_job(i) for i in range(4)], {str(tmp_path / 'out')!r},\n"
        f"                 fn={DET!r}, workers=2, quiet=True)\n"
        "    assert s.done == 4, s\n"
    )
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root), str(root / "src")])}
    res = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True, cwd=root)
    assert res.returncode == 0, res.stderr
    names = [line.split()[0] for line in log.read_text().splitlines()]
    assert names.count("__main__") == 1 and names.count("__mp_main__") == 1, names

"""Real kills: SIGKILL mid-run loses only jobs in flight and a re-run completes to the same tables;
Ctrl-C (SIGINT to the process group) and SIGTERM stop cleanly with the resume message."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from suspbench.runner import run_jobs, store
from tests import runner_fake_jobs as fake

SLEEPY = "tests.runner_fake_jobs:sleepy_job"

SCRIPT = """
import signal
import sys
from tests.runner_fake_jobs import make_job
from suspbench.runner import run_jobs

def main():
    # Ctrl-C in a terminal reaches a foreground process whose SIGINT is at its default. A suite started
    # in the background by a non-interactive shell (`cmd &`) inherits SIGINT *ignored*, and an ignored
    # signal stays ignored across exec: the run would never see the interrupt this test sends.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    out, sleeps = sys.argv[1], [float(x) for x in sys.argv[2].split(",")]
    jobs = [make_job(i, sleep_s=s) for i, s in enumerate(sleeps)]
    s = run_jobs(jobs, out, fn={fn!r}, workers=2, quiet=True)
    sys.exit(130 if s.interrupted else (1 if s.failed else 0))

if __name__ == "__main__":
    main()
"""


def sleepy_jobs(sleeps):
    return [fake.make_job(i, sleep_s=s) for i, s in enumerate(sleeps)]


def start_run(tmp_path, out, sleeps):
    script = tmp_path / "run_script.py"
    script.write_text(SCRIPT.format(fn=SLEEPY))
    env = dict(os.environ)  # PYTHONPATH holds the repository root (tests/conftest.py)
    return subprocess.Popen(
        [sys.executable, str(script), str(out), ",".join(map(str, sleeps))],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,  # its own process group: a signal to the group reaches the workers too
    )


def wait_for_parts(proc, out, n=1, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if len(store.iter_part_paths(out)) >= n:
            return
        if proc.poll() is not None:
            pytest.fail(f"run ended before a part was written: {proc.communicate()}")
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    pytest.fail("no part was written in time")


def group_gone(pgid, timeout=10.0):
    """True once no process of the group is left (the workers did not outlive the run)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


def all_parts_complete(out):
    paths = sorted((Path(out) / "parts").glob("*.json"))
    for p in paths:
        part = json.loads(p.read_text())  # raises on a half-written part
        assert part["job_id"] == p.stem and part["job"]["status"] == "done"
    return {p.stem for p in paths}


def test_sigkill_then_resume_equals_uninterrupted_run(tmp_path):
    sleeps = [0.3] * 12
    out = tmp_path / "killed"
    proc = start_run(tmp_path, out, sleeps)
    try:
        wait_for_parts(proc, out)
        os.killpg(proc.pid, signal.SIGKILL)
        assert proc.wait(timeout=30) == -signal.SIGKILL
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
    assert group_gone(proc.pid)
    survived = all_parts_complete(out)  # every final part parses: nothing half-written
    assert 1 <= len(survived) < len(sleeps)
    assert store.done_ids(out) == survived
    assert not (out / "jobs.parquet").exists()  # killed before assembling

    jobs = sleepy_jobs(sleeps)
    resumed = run_jobs(jobs, out, fn=SLEEPY, workers=2, quiet=True)
    assert resumed.ok and resumed.skipped == len(survived) and resumed.done == len(sleeps) - len(survived)
    assert all_parts_complete(out) == {j["job_id"] for j in jobs}

    ref = tmp_path / "uninterrupted"
    assert run_jobs(jobs, ref, fn=SLEEPY, workers=2, quiet=True).ok
    fake.assert_same_tables(out, ref)
    assert pq.read_table(out / "jobs.parquet").num_rows == len(sleeps)


@pytest.mark.parametrize("how", ["sigint-group", "sigterm-main"])
def test_interrupt_stops_cleanly_and_keeps_parts(tmp_path, how):
    # two quick jobs, then long ones that must be abandoned rather than awaited
    sleeps = [0.2, 0.2] + [30.0] * 6
    out = tmp_path / "interrupted"
    proc = start_run(tmp_path, out, sleeps)
    try:
        wait_for_parts(proc, out)
        t0 = time.monotonic()
        if how == "sigint-group":  # what Ctrl-C in a terminal does
            os.killpg(proc.pid, signal.SIGINT)
        else:  # a batch system's time limit
            os.kill(proc.pid, signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=30)
        elapsed = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 130, stderr
    assert elapsed < 15, "the run waited for jobs in flight"
    assert "Traceback" not in stderr, stderr
    kept = all_parts_complete(out)
    assert 1 <= len(kept) <= 2
    assert f"interrupted: {len(kept)} of {len(sleeps)} jobs done and kept; re-run the same command" in stderr
    assert "run from the start (a job stopped mid-way is not resumed)" in stderr  # what really happens
    jt = pq.read_table(out / "jobs.parquet")  # the tables of what is done were assembled
    assert sorted(jt.column("job_id").to_pylist()) == sorted(kept)
    assert json.loads((out / "run.json").read_text())["interrupted"] is True
    assert group_gone(proc.pid), "worker processes outlived the interrupted run"

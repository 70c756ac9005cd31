"""suspbench bench: the speed-up is the median of several runs, with its range (no timing is tested)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from suspbench import bench

ROOT = Path(__file__).resolve().parents[1]


def test_speedup_summary_is_the_median_with_its_range():
    s = bench.speedup_summary([(100.0, 50.0), (90.0, 60.0), (100.0, 40.0)])
    assert s["speedup_2_workers"] == pytest.approx(2.0)  # median of 2.0, 1.5, 2.5
    assert (s["speedup_2_workers_min"], s["speedup_2_workers_max"]) == pytest.approx((1.5, 2.5))
    assert s["speedup_2_workers_runs"] == 3
    assert (s["sweep6_1_worker_s"], s["sweep6_2_workers_s"]) == (100.0, 50.0)


def test_bench_sweep_runs_the_matrix_several_times_in_alternating_order(monkeypatch):
    """Three 1-/2-worker pairs (orders 2-1, 1-2, 2-1), the JSON keys kept, the median reported."""
    from suspbench.runner import run

    clock, calls = [0.0], []
    cost_2 = iter([50.0, 60.0, 40.0])

    def fake_run_jobs(jobs, out_dir, workers, **kw):
        name = os.path.basename(out_dir)
        if name == "paper":
            clock[0] += 10.0
            return None
        calls.append(workers)
        clock[0] += 100.0 if workers == 1 else next(cost_2)

    monkeypatch.setattr(run, "run_jobs", fake_run_jobs)
    monkeypatch.setattr(bench.time, "perf_counter", lambda: clock[0])
    monkeypatch.chdir(ROOT)
    notes = []
    out = bench.bench_sweep(note=notes.append)
    assert len(notes) == 7 and notes[1] == "speed-up run 1/3: 6 long jobs on 2 workers"
    assert calls == [2, 1, 1, 2, 2, 1]
    assert out["paper_sweep_s"] == 10.0
    assert out["speedup_2_workers"] == pytest.approx(2.0)
    assert (out["speedup_2_workers_min"], out["speedup_2_workers_max"]) == pytest.approx((100 / 60, 2.5))
    assert out["speedup_2_workers_runs"] == bench.SPEEDUP_RUNS == 3
    assert {"sweep6_1_worker_s", "sweep6_2_workers_s"} <= set(out)


def test_bench_command_shows_progress_within_a_part(monkeypatch):
    """``suspbench bench`` says which part runs and, within a long part, each step (on stderr)."""
    from typer.testing import CliRunner

    from suspbench.cli import app

    def fake_sweep(note):
        note("step one")
        return {"speedup_2_workers": 1.9}

    monkeypatch.setitem(bench.BENCHMARKS, "sweep", fake_sweep)
    r = CliRunner().invoke(app, ["bench", "--only", "sweep", "--json"])
    assert r.exit_code == 0, r.output
    assert r.stderr.splitlines() == ["[1/1] sweep ...", "      step one ..."]
    assert '"speedup_2_workers": 1.9' in r.stdout

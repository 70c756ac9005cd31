"""suspbench bench: the speed-up is the median of several runs, with its range (no timing is tested)."""

from __future__ import annotations

import os
import time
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


def test_best_makespan_tries_every_split():
    assert bench.best_makespan([3.0, 3.0, 2.0, 2.0, 2.0]) == 6.0  # longest first would give 7
    # {2.51, 2.31, 1.96} and {2.77, 2.09, 1.77}: 6.78 against the even 6.705
    assert bench.best_makespan([2.77, 1.96, 2.51, 2.31, 1.77, 2.09]) == pytest.approx(6.78)
    assert bench.best_makespan([5.0]) == 5.0 and bench.best_makespan([]) == 0.0
    with pytest.raises(ValueError, match="at most 20"):
        bench.best_makespan([1.0] * 21)


def test_the_speedup_factors_multiply_to_the_speedup():
    """Known answer: four jobs of 3 s alone take 4, 5, 4.5 and 3 s side by side."""
    import pandas as pd

    t0 = pd.Timestamp("2026-01-01", tz="UTC")
    sec = pd.Timedelta(seconds=1)
    jobs1 = pd.DataFrame({"wall_s": [3.0, 3.0, 3.0, 3.0]})
    starts = [t0 + 0.5 * sec, t0 + 0.5 * sec, t0 + 4.5 * sec, t0 + 5.5 * sec]
    walls = [4.0, 5.0, 4.5, 3.0]
    jobs2 = pd.DataFrame(
        {
            "wall_s": walls,
            "started": starts,
            "finished": [s + w * sec for s, w in zip(starts, walls, strict=True)],
        }
    )
    f = bench.speedup_factors(13.0, 10.0, jobs1, jobs2)
    assert f["contention"] == pytest.approx(12.0 / 16.5)
    assert f["packing"] == pytest.approx(8.25 / 8.5)  # first start 0.5 s, last finish 9.0 s
    assert f["packing_best"] == pytest.approx(8.25 / 8.5)  # {4, 4.5} and {5, 3}
    assert (f["pool"], f["serial"]) == pytest.approx((8.5 / 10.0, 13.0 / 12.0))
    product = 2.0 * f["contention"] * f["packing"] * f["pool"] * f["serial"]
    assert product == pytest.approx(13.0 / 10.0)
    s = bench.speedup_summary([(13.0, 10.0), (13.0, 10.0)], [(jobs1, jobs2), (jobs1, jobs2)])
    assert s["speedup_2_workers_packing"] == pytest.approx(8.25 / 8.5)
    assert "speedup_2_workers_pool" not in bench.speedup_summary([(13.0, 10.0)], [None])


def test_bench_sweep_runs_the_matrix_several_times_in_alternating_order(monkeypatch):
    """Three 1-/2-worker pairs (orders 2-1, 1-2, 2-1), the JSON keys kept, the median reported."""
    from suspbench.runner import run

    clock, calls, warm = [0.0], [], []
    cost_2 = iter([50.0, 60.0, 40.0])

    def fake_run_jobs(jobs, out_dir, workers, **kw):
        name = os.path.basename(out_dir)
        if name == "paper":
            clock[0] += 10.0
            return None
        if name == "warm-1":  # the untimed in-process warm-up before the timed pairs
            assert not calls
            warm.append((workers, jobs[0].config.optimise.pso.iterations))
            return None
        calls.append(workers)
        clock[0] += 100.0 if workers == 1 else next(cost_2)

    monkeypatch.setattr(run, "run_jobs", fake_run_jobs)
    monkeypatch.setattr(bench.time, "perf_counter", lambda: clock[0])
    refs = iter([(2.0, 1.0), (2.0, 1.25), (2.0, 1.6)])
    monkeypatch.setattr(bench, "reference_speedup", lambda: next(refs))
    monkeypatch.chdir(ROOT)
    notes = []
    out = bench.bench_sweep(note=notes.append)
    assert len(notes) == 10 and notes[1] == "speed-up run 1/3: 6 long jobs on 2 workers"
    assert notes[3] == "speed-up run 1/3: the reference workload on 1 and 2 processes"
    # reference ratios 2.0, 1.6, 1.25; the matrix's 2.0, 100/60, 2.5 over them: 1.0, 1.04, 2.0
    assert out["speedup_2_workers_reference"] == pytest.approx(1.6)
    assert (out["speedup_2_workers_reference_min"], out["speedup_2_workers_reference_max"]) == (1.25, 2.0)
    assert out["speedup_2_workers_of_reference"] == pytest.approx((100 / 60) / 1.6)
    assert calls == [2, 1, 1, 2, 2, 1] and warm == [(1, 5)]
    assert out["paper_sweep_s"] == 10.0
    assert out["speedup_2_workers"] == pytest.approx(2.0)
    assert (out["speedup_2_workers_min"], out["speedup_2_workers_max"]) == pytest.approx((100 / 60, 2.5))
    assert out["speedup_2_workers_runs"] == bench.SPEEDUP_RUNS == 3
    assert {"sweep6_1_worker_s", "sweep6_2_workers_s"} <= set(out)


def test_the_reference_workload_is_two_shares_in_turn_then_two_at_once(monkeypatch, tmp_path):
    """reference_speedup runs two shares of the given size in this process, one after the other, then
    two at once in two other processes; each share is reference_work's (here a 0.2 s sleep that logs
    its process, so the times have known lower bounds and no CPU noise)."""

    log = tmp_path / "shares"

    def share(eigs, loop):
        with open(log, "a") as f:
            f.write(f"{os.getpid()} {eigs} {loop}\n")
        time.sleep(0.2)
        return 0.2

    monkeypatch.setattr(bench, "reference_work", share)
    t1, t2 = bench.reference_speedup(eigs=7, loop=9)
    rows = [line.split() for line in log.read_text().splitlines()]
    assert [r[1:] for r in rows] == [["7", "9"]] * 4
    me = str(os.getpid())
    assert rows[0][0] == rows[1][0] == me and len({rows[2][0], rows[3][0]} - {me}) == 2
    assert t1 >= 0.4 and 0.2 <= t2 < t1  # in turn: both sleeps; at once: one sleep and the forks
    assert bench.reference_work(eigs=10, loop=10) > 0  # the real share runs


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


# ------------------------------------------------------------------------ the exact part (no timing)

BATCH_KEYS = [str(b) for b in bench.EXACT_BATCHES]


def test_exact_batches_are_the_documented_ones():
    assert BATCH_KEYS == ["1", "6", "40", "640"]
    assert bench.BASELINE_COMMIT == "8c858e1"


def test_exact_rate_summary_gives_medians_ranges_and_speedups():
    cur = [{"1": 10.0, "6": 60.0}, {"1": 30.0, "6": 50.0}, {"1": 20.0, "6": 70.0}]
    base = [{"1": 10.0, "6": 20.0}, {"1": 5.0, "6": 30.0}, {"1": 20.0, "6": 10.0}]
    s = bench.exact_rate_summary({"current": cur, "baseline": base}, "abc")
    assert s["exact_evals_per_s"] == {"1": 20.0, "6": 60.0}
    assert s["exact_evals_per_s_range"] == {"1": [10.0, 30.0], "6": [50.0, 70.0]}
    assert s["baseline_exact_evals_per_s"] == {"1": 10.0, "6": 20.0}
    assert s["exact_speedup"] == {"1": 2.0, "6": 3.0}
    assert s["exact_speedup_range"]["6"] == pytest.approx([50 / 30, 70 / 10])
    assert s["baseline_commit"] == "abc" and s["exact_repeats"] == 3
    # each repeat's own ratio (1: 1, 6, 1; 6: 3, 5/3, 7), their median and range; the best rates' ratio
    assert s["exact_speedup_paired"] == pytest.approx({"1": 1.0, "6": 3.0})
    assert s["exact_speedup_paired_range"]["1"] == pytest.approx([1.0, 6.0])
    assert s["exact_speedup_paired_range"]["6"] == pytest.approx([5 / 3, 7.0])
    assert s["exact_speedup_best"] == pytest.approx({"1": 30 / 20, "6": 70 / 30})
    only = bench.exact_rate_summary({"current": cur})
    assert set(only) == {"exact_evals_per_s", "exact_evals_per_s_range", "exact_repeats"}


def test_the_rate_summary_example_holds():
    import doctest

    runner = doctest.DocTestRunner()
    for test in doctest.DocTestFinder().find(bench.exact_rate_summary, "exact_rate_summary"):
        runner.run(test)
    assert runner.tries > 0 and runner.failures == 0


def test_the_timing_workload_is_configs_bridge_a():
    """The timing program builds bridge (a), series, Table 2, on this road: configs/bridge_a.yaml's."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import load_config
    from suspbench.paper import PAPER_VALUES
    from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
    from suspbench.physics.vehicle import PAPER_VEHICLE as V

    exp = build_experiment(load_config(ROOT / "configs" / "bridge_a.yaml"))
    u = 20.0 / 3.6
    assert exp.road == RoadSpec(
        "filtered",
        ISO_CLASSES["C"],
        u,
        coherence=0.0,
        delay=resolve_delay("wheelbase", V.l1, V.l2, V.track, u),
    )
    assert (exp.network, exp.layout, exp.vehicle) == ("bridge_a", "series", V)
    assert dict(exp.config.suspension.values) == pytest.approx(PAPER_VALUES["bridge_a"])
    for text in (
        'build_car(V, "series", "bridge_a", table2)',
        "rng.uniform(0.5, 1.5, b)",
        "exact.rms(car, road",
    ):
        assert text in bench._EXACT_PROGRAM


def test_an_unknown_baseline_commit_is_a_one_line_error_before_anything_runs(monkeypatch):
    from typer.testing import CliRunner

    from suspbench.cli import app

    def no(*a, **k):
        raise AssertionError("nothing may be measured")

    monkeypatch.setattr(bench, "bench_exact_rates", no)
    res = CliRunner().invoke(app, ["bench", "--only", "exact", "--baseline", "no-such-commit-0"])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "--baseline" in lines[0] and "no-such-commit-0" in lines[0]
    assert "Traceback" not in res.output


@pytest.fixture(scope="module")
def baseline_src():
    """The baseline worktree (made once, reused; the real cache place unless SUSPBENCH_BENCH_CACHE)."""
    sha, path = bench.baseline_tree(bench.BASELINE_COMMIT)
    assert sha.startswith("8c858e1") and (path / "src" / "suspbench" / "physics" / "exact.py").is_file()
    assert bench.baseline_tree(bench.BASELINE_COMMIT) == (sha, path)  # reused
    return path / "src"


def test_the_baseline_path_works_on_a_tiny_repeat_count(monkeypatch, baseline_src):
    """Both timers run (here both on the baseline tree, which needs no numba compilation), in turns;
    each subprocess imports the tree it was given, and the JSON has every key, per batch size."""
    monkeypatch.setattr(bench, "_current_src", lambda: baseline_src)
    notes = []
    out = bench.bench_exact_rates(repeats=2, min_time=0.0, note=notes.append)
    assert notes[0] == "starting the timers (current and baseline)" and len(notes) == 3
    for key in ("exact_evals_per_s", "baseline_exact_evals_per_s", "exact_speedup"):
        assert list(out[key]) == BATCH_KEYS and all(v > 0 for v in out[key].values())
    for key in ("exact_evals_per_s_range", "baseline_exact_evals_per_s_range", "exact_speedup_range"):
        assert list(out[key]) == BATCH_KEYS and all(lo <= hi for lo, hi in out[key].values())
    for key in ("exact_speedup_paired", "exact_speedup_best"):
        assert list(out[key]) == BATCH_KEYS and all(v > 0 for v in out[key].values())
    assert out["baseline_commit"].startswith("8c858e1") and len(out["baseline_commit"]) == 40
    assert out["exact_repeats"] == 2


def test_a_timer_refuses_a_tree_it_did_not_import(tmp_path):
    with pytest.raises(RuntimeError, match="timer"):
        bench._ExactTimer(tmp_path / "src", [1], 0, 0.0)


def test_bench_only_exact_json_keys(monkeypatch, baseline_src):
    """``bench --only exact --json --no-baseline``: the rates keyed by batch size and the compile keys
    (the current tree swapped for the baseline's so that nothing compiles; one repeat each)."""
    import json

    from typer.testing import CliRunner

    from suspbench.cli import app

    monkeypatch.setattr(bench, "_current_src", lambda: baseline_src)
    monkeypatch.setattr(bench, "EXACT_MIN_TIME", 0.0)
    monkeypatch.setattr(bench, "COMPILE_REPEATS", 1)
    real = bench.bench_exact
    monkeypatch.setitem(
        bench.BENCHMARKS,
        "exact",
        lambda note, **opts: real(note=note, **{**opts, "exact_min_time": 0.0, "compile_repeats": 1}),
    )
    res = CliRunner().invoke(app, ["bench", "--only", "exact", "--json", "--no-baseline", "--repeats", "1"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout[res.stdout.index("{") :])
    assert list(out["exact_evals_per_s"]) == BATCH_KEYS
    assert "baseline_exact_evals_per_s" not in out and "exact_speedup" not in out
    for kind in ("cold", "warm"):
        assert out[f"exact_compile_{kind}_s"] > 0 and len(out[f"exact_compile_{kind}_s_range"]) == 2
        assert set(out["exact_compile_detail"][kind]) == {"import_s", "first_call_s", "second_call_s"}


def test_the_search_job_is_the_series_eq15_c_tuned_cell_of_configs_search():
    job = bench.search_job()
    cfg = job["config"]
    assert job["swept"] == {"suspension.network": "bridge_a"}
    assert (cfg["suspension"]["layout"], cfg["suspension"]["network"]) == ("series", "bridge_a")
    opt = cfg["optimise"]
    assert opt["constraints"] == "paper" and opt["profile"] == "c" and opt["polish"] is True
    assert opt["bounds"]["c"] == pytest.approx([100.0, 10_000.0]) and opt["restarts"] == 2
    assert "search_job" in bench.PARTS and "exact" in bench.PARTS


def test_bench_e2e_alternates_the_trees_and_reports_the_ratio_of_medians(monkeypatch, tmp_path):
    """One untimed run per tree, then the trees in turns (current first, then baseline first); the
    speed-up is the ratio of the medians, its range the per-turn ratios."""
    runs = []
    cost = {
        "current": iter([9.0, 2.0, 3.0, 4.0]),
        "fixed": iter([9.0, 1.0, 2.5, 2.0]),
        "baseline": iter([99.0, 12.0, 6.0, 8.0]),
    }
    base_root = tmp_path / "base"

    def fake_once(root, out, overrides=()):
        name = "baseline" if root == base_root else "fixed" if overrides else "current"
        assert not overrides or tuple(overrides) == bench.E2E_FIXED_SET
        runs.append(name)
        return next(cost[name])

    monkeypatch.setattr(bench, "_e2e_once", fake_once)
    monkeypatch.setattr(bench, "baseline_tree", lambda commit: ("f" * 40, base_root))
    out = bench.bench_e2e(baseline="8c858e1", repeats=3)
    warm = ["current", "fixed", "baseline"]
    turns = [*warm, *warm, *reversed(warm), *warm]
    assert runs == turns
    assert out["e2e_fixed_s"] == 2.0 and out["e2e_fixed_s_range"] == [1.0, 2.5]
    assert out["e2e_speedup_ceiling"] == pytest.approx(8.0 / 2.0)
    assert out["e2e_bridge_a_s"] == 3.0 and out["e2e_bridge_a_s_range"] == [2.0, 4.0]
    assert out["baseline_e2e_bridge_a_s"] == 8.0
    assert out["e2e_speedup"] == pytest.approx(8.0 / 3.0)
    assert out["e2e_speedup_range"] == pytest.approx([2.0, 6.0])
    assert out["e2e_baseline_commit"] == "f" * 40 and out["e2e_repeats"] == 3


def test_bench_e2e_without_a_baseline_times_this_tree_alone(monkeypatch):
    monkeypatch.setattr(bench, "_e2e_once", lambda root, out, overrides=(): 3.0 if overrides else 5.0)
    out = bench.bench_e2e(baseline=None, repeats=2)
    assert out["e2e_bridge_a_s"] == 5.0 and "e2e_speedup" not in out and out["e2e_repeats"] == 2
    assert out["e2e_fixed_s"] == 3.0 and "e2e_speedup_ceiling" not in out


def test_a_failed_end_to_end_run_is_one_line_naming_the_tree(tmp_path):
    """A tree without the command's config fails; the error names the tree and the CLI's last line."""
    (tmp_path / "src").mkdir()
    with pytest.raises(RuntimeError, match="end-to-end run on") as err:
        bench._e2e_once(tmp_path, tmp_path / "out")
    assert "\n" not in str(err.value)


def test_bench_bound_job_times_both_trees_in_turns_and_checks_they_agree(monkeypatch, tmp_path):
    """The bound job: one untimed run per tree, then turns; the speed-up is the ratio of the medians,
    and the trees agree only when every run gives the same objective (its repr) and evaluation count."""
    base_root = tmp_path / "base"
    walls = {"current": iter([9.0, 2.0, 4.0]), "baseline": iter([99.0, 8.0, 6.0])}
    same = {"objective": "4.956400000000001", "evaluations": 1234}

    def fake_once(root):
        name = "baseline" if root == base_root else "current"
        return {"wall_s": next(walls[name]), **same}

    monkeypatch.setattr(bench, "_bound_job_once", fake_once)
    monkeypatch.setattr(bench, "baseline_tree", lambda commit: ("e" * 40, base_root))
    out = bench.bench_bound_job(baseline="56a16ad", repeats=2)
    assert out["bound_job_s"] == 3.0 and out["baseline_bound_job_s"] == 7.0
    assert out["bound_job_speedup"] == pytest.approx(7.0 / 3.0)
    assert out["bound_job_speedup_range"] == pytest.approx([1.5, 4.0])
    assert out["bound_job_identical"] is True and out["bound_job_objective"] == 4.956400000000001
    assert out["bound_job_baseline_commit"] == "e" * 40 and "bound_job" in bench.ON_REQUEST

    walls = {"current": iter([9.0, 2.0, 4.0]), "baseline": iter([99.0, 8.0, 6.0])}
    outs = iter([same, same, same, {"objective": "4.9564", "evaluations": 1234}, same, same])
    monkeypatch.setattr(bench, "_bound_job_once", lambda root: {"wall_s": 1.0, **next(outs)})
    assert bench.bench_bound_job(baseline="56a16ad", repeats=2)["bound_job_identical"] is False


def test_a_failed_bound_job_is_one_line_naming_the_tree(tmp_path):
    (tmp_path / "src").mkdir()
    with pytest.raises(RuntimeError, match="bound job on") as err:
        bench._bound_job_once(tmp_path)
    assert "\n" not in str(err.value)

"""Running the same jobs again leaves a checkout clean: every file that git tracks comes out byte for
byte the same, and what differs (timing, commit, platform) lands in git-ignored files.

The committed results keep only the deterministic tables (jobs, metrics, parameters, history); wall
times, start and end times, git commits, library versions and platforms are in ``provenance.parquet``,
``run.json`` and ``runs.jsonl`` next to them, which are ignored. Readers work with tables of both
layouts (volatile columns in ``jobs.parquet`` or in ``provenance.parquet``) and without the provenance.
"""

from __future__ import annotations

import io
import json
import os
import platform
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from suspbench.cli import app
from suspbench.plan import measured_rate, plan_cost
from suspbench.report import results
from suspbench.runner import store

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
#: The tiniest budget the tests run the paper's config with (tests/test_cli_ux.py).
TINY = ["optimise.pso.iterations=2", "optimise.pso.particles=4", "optimise.restarts=1"]
VOLATILE_FILES = ("provenance.parquet", "run.json", "runs.jsonl")
runner = CliRunner()


def _git(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, check=False, **kw)


@pytest.fixture(scope="module")
def checkout():
    if shutil.which("git") is None or _git("rev-parse", "--show-toplevel").returncode != 0:
        pytest.skip("not a git checkout")
    return ROOT


def ignored(paths: list[str]) -> set[str]:
    """Those of ``paths`` (relative to the checkout) that its ignore rules cover, tracked or not."""
    res = _git("check-ignore", "--no-index", "--stdin", input="\n".join(paths) + "\n")
    assert res.returncode in (0, 1), res.stderr
    return set(res.stdout.split())


def test_ignore_rules_cover_what_changes_on_every_run(checkout):
    folders = sorted({Path(p).parent.as_posix() for p in _git("ls-files", "results").stdout.split()})
    assert "results/paper" in folders
    for folder in folders:
        volatile = [f"{folder}/{name}" for name in VOLATILE_FILES]
        tables = [f"{folder}/{t}.parquet" for t in store.TABLES]
        assert ignored(volatile + tables + [f"{folder}/parts/x.json"]) == {
            *volatile,
            f"{folder}/parts/x.json",
        }
    tracked = _git("ls-files", "results").stdout.split()
    assert not [p for p in tracked if Path(p).name in VOLATILE_FILES]


def _run_and_report(where: Path, monkeypatch) -> None:
    monkeypatch.chdir(where)
    args = ["optimise", str(CONFIGS / "paper.yaml"), "--out", "results/paper", "--workers", "1", "-q"]
    res = runner.invoke(app, [*args, *(a for s in TINY for a in ("-s", s))])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["report", "reproduction", "results/paper", "--out", "REPRODUCTION.md"])
    assert res.exit_code == 0, res.output


def test_two_runs_give_the_same_tracked_files(checkout, tmp_path, monkeypatch):
    """`make reproduce` in miniature, twice: every file outside the ignore rules is the same bytes."""
    a, b = tmp_path / "a", tmp_path / "b"
    for where in (a, b):
        where.mkdir()
        _run_and_report(where, monkeypatch)
    files = {w: sorted(p.relative_to(w).as_posix() for p in w.rglob("*") if p.is_file()) for w in (a, b)}
    assert files[a] == files[b]
    skip = ignored(files[a])
    kept = [f for f in files[a] if f not in skip]
    # the check is not vacuous: the tables and the report are compared, the volatile files are not
    assert {f"results/paper/{t}.parquet" for t in store.TABLES} | {"REPRODUCTION.md"} <= set(kept)
    assert {f"results/paper/{name}" for name in VOLATILE_FILES} <= skip
    differ = [f for f in kept if (a / f).read_bytes() != (b / f).read_bytes()]
    assert not differ, f"tracked files that differ between two runs of the same jobs: {differ}"
    # and the volatile values did differ, so they are where they belong
    pa_, pb = (pd.read_parquet(w / "results/paper/provenance.parquet") for w in (a, b))
    assert list(pa_["job_id"]) == list(pb["job_id"]) and (pa_["started"] != pb["started"]).all()
    report = (a / "REPRODUCTION.md").read_text(encoding="utf-8")
    assert "git commit" not in report and "last job finished" not in report


# ------------------------------------------------------------------------- readers, old and new layouts
@pytest.fixture
def old_layout(tmp_path):
    """The committed results/paper as a fresh clone has them (no parts, no provenance.parquet)."""
    out = tmp_path / "old"
    out.mkdir()
    for t in store.TABLES:
        shutil.copy(ROOT / "results" / "paper" / f"{t}.parquet", out)
    return out


def test_readers_take_the_volatile_columns_from_either_file(old_layout):
    in_jobs = set(store.VOLATILE_COLUMNS) & set(pq.read_schema(old_layout / "jobs.parquet").names)
    old = results.load_results(old_layout).jobs
    rate = measured_rate(old_layout)
    store.assemble(old_layout)  # what a re-run does with tables that have no parts
    assert not set(store.VOLATILE_COLUMNS) & set(pq.read_schema(old_layout / "jobs.parquet").names)
    new = results.load_results(old_layout).jobs
    assert set(store.VOLATILE_COLUMNS) <= set(new.columns)
    cols = ["job_id", *store.VOLATILE_COLUMNS]
    pd.testing.assert_frame_equal(old[cols], new[cols])
    assert measured_rate(old_layout) == rate
    if in_jobs:  # tables written while jobs.parquet had the columns keep their values
        assert new["wall_s"].notna().all() and rate is not None and rate > 0
        prov = pq.read_table(old_layout / "provenance.parquet")
        assert prov.schema.field("wall_s").metadata[b"unit"] == b"s"
        assert prov.schema.field("started").metadata[b"unit"] == store.UTC.encode()
    for t in ("metrics", "parameters", "history"):  # rebuilt from the tables: the same bytes
        assert (old_layout / f"{t}.parquet").read_bytes() == (
            ROOT / "results/paper" / f"{t}.parquet"
        ).read_bytes()


def test_readers_without_provenance(old_layout):
    store.assemble(old_layout)
    (old_layout / "provenance.parquet").unlink()
    res = results.load_results(old_layout)
    assert len(res.jobs) and set(store.VOLATILE_COLUMNS) <= set(res.jobs.columns)
    assert res.jobs["wall_s"].isna().all() and res.jobs["started"].isna().all()
    err = io.StringIO()
    lines = results.provenance_lines(res, "r", echo=err)
    assert err.getvalue() == "" and any("provenance.parquet" in line for line in lines)
    assert measured_rate(old_layout) is None  # no wall times: plan has no rate from earlier jobs
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand

    jobs = expand(load_config(str(CONFIGS / "paper.yaml"), TINY))
    cost = plan_cost(jobs, old_layout, workers=2, measure=False)
    assert cost.rate_per_s is None and "time: unknown" in cost.lines()[1]


# ------------------------------------------------------------------ a committed job, run again
_RERUN = r"""
import json, sys
import suspbench.cli  # the command line's settings, as `make reproduce` runs with them
from suspbench.config.loader import load_config
from suspbench.optimise.job import run_job
from suspbench.study import first_pass
job_id, path = sys.argv[1:]
job = next(j for j in first_pass(load_config(path)) if j["job_id"] == job_id)
res = run_job(job)
hist = [[h["evaluations"], h["mean_objective"]] for h in res["history"]]
head = res["job"]
print(json.dumps({"objective": head["objective"], "evaluations": head["evaluations"], "history": hist}))
"""


@pytest.mark.skipif(platform.machine().lower() not in ("x86_64", "amd64"), reason="tables made on x86-64")
def test_a_committed_de_job_runs_again_to_the_same_numbers():
    """The cheapest DE job of results/paper, expanded again from configs/paper.yaml and run in a fresh
    process as the command line runs it, gives the committed objective, evaluation count and history,
    to the last bit. The DE route's convergence test stops on the population's spread, so a last-bit
    difference anywhere in the evaluator (numpy's AVX-512 math on a CPU that has it, say) shows as
    another evaluation count."""
    jobs = pd.read_parquet(ROOT / "results" / "paper" / "jobs.parquet")
    row = jobs[jobs["method"] == "de"].sort_values(["evaluations", "job_id"]).iloc[0]
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    args = [sys.executable, "-c", _RERUN, str(row["job_id"]), str(CONFIGS / "paper.yaml")]
    out = subprocess.run(args, env=env, capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-2000:]
    got = json.loads(out.stdout.strip().splitlines()[-1])
    hist = pd.read_parquet(ROOT / "results" / "paper" / "history.parquet")
    hist = hist[hist["job_id"] == row["job_id"]].sort_values(["restart", "iteration"])
    assert got["objective"] == float(row["objective"])
    assert got["evaluations"] == int(row["evaluations"])
    assert [h[0] for h in got["history"]] == [int(e) for e in hist["evaluations"]]
    assert [h[1] for h in got["history"]] == [float(m) for m in hist["mean_objective"]]

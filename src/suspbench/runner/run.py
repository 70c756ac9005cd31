"""``run_jobs``: run a job matrix into a results directory, resumably.

Each finished job is written as its own part as soon as it arrives, so a run stopped at any moment (Ctrl-C,
SIGTERM, SIGKILL) loses at most the jobs in flight; re-running the same jobs skips those already done.
The Parquet tables are (re)assembled from the parts at the end of every run, including an interrupted one;
they hold every job ever finished in the directory (results accumulate: a run of another config, or with
other ``--set`` values, adds its jobs under their own ids and drops none).
"""

from __future__ import annotations

import contextlib
import json
import math
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm import tqdm

from suspbench.errors import ResultsError
from suspbench.runner import provenance
from suspbench.runner.executors import Executor, default_workers, load_function, make_executor
from suspbench.runner.store import (
    assemble,
    atomic_write_bytes,
    atomic_write_json,
    check_job_id,
    job_stage,
    load_parts,
    make_part,
    parts_dir,
    unwritable_reason,
    write_part,
)

#: The job function of suspbench's optimisation experiments.
DEFAULT_FN = "suspbench.optimise.job:run_job"
#: The cost estimate of :data:`DEFAULT_FN`'s jobs (objective evaluations at most, from the config alone):
#: the key of the longest-first dispatch (:func:`dispatch_order`).
DEFAULT_COST = "suspbench.optimise.cost:job_cost"

RESUME_HINT = "re-run the same command to resume"
#: One JSON line per run (``run.json`` is the last run that computed something). Both are logs of when,
#: where and from which commit a run ran: nothing reads them back (resuming reads ``parts/``), and like
#: ``provenance.parquet`` they differ on every run, so they are not meant to be committed.
RUN_HISTORY = "runs.jsonl"


@dataclass
class RunSummary:
    """What a :func:`run_jobs` call did.

    ``done``: jobs completed successfully in this call; ``skipped``: jobs already done before it;
    ``failed``: ``(job_id, error)`` of jobs that failed in this call, sorted by id; ``interrupted``: the run
    was stopped by Ctrl-C / SIGTERM before all jobs ran.
    """

    done: int
    skipped: int
    failed: list[tuple[str, str]] = field(default_factory=list)
    interrupted: bool = False
    total: int = 0
    out_dir: Path | None = None

    @property
    def ok(self) -> bool:
        return not self.failed and not self.interrupted


def _check_jobs(jobs: Iterable[Any]) -> list[Mapping[str, Any]]:
    """Job dicts (objects with ``to_dict()``, like ``config.sweep.Job``, are converted), unique valid ids."""
    jobs = [j.to_dict() if not isinstance(j, Mapping) and hasattr(j, "to_dict") else j for j in jobs]
    seen: set[str] = set()
    for i, job in enumerate(jobs):
        if not isinstance(job, Mapping) or "job_id" not in job:
            raise ValueError(f"jobs[{i}]: expected a dict with 'job_id', 'config' and 'swept'")
        jid = check_job_id(job["job_id"])
        if jid in seen:
            raise ValueError(f"jobs[{i}].job_id: {jid!r} occurs twice")
        seen.add(jid)
    return jobs


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """Treat SIGTERM (e.g. a batch system's time limit) like Ctrl-C while the run is in progress."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


#: Swept paths not shown in a job's label: the network's zipped starting values say nothing new.
_UNLABELLED = ("suspension.network", "suspension.layout", "suspension.values")


def job_label(job: Mapping[str, Any], head: Mapping[str, Any] | None = None) -> str:
    """A job named by its sweep point: network, layout and the other swept values, then its id."""
    head = head or {}
    # a passive strut has no network (the config's network is not part of the job's car)
    keys = ("layout",) if head.get("layout") == "passive" else ("network", "layout")
    parts = [str(head[k]) for k in keys if head.get(k)]
    for path, value in job.get("swept", {}).items():
        if path.startswith(_UNLABELLED):
            continue
        shown = f"{value:.4g}" if isinstance(value, float) else str(value)
        parts.append(f"{path.split('.')[-1] if path.startswith('road.') else path}={shown}")
    extra = ""
    if isinstance(head.get("objective"), int | float):
        extra = f", objective {head['objective']:.6g}"
    if isinstance(head.get("wall_s"), int | float):
        extra += f", {head['wall_s']:.1f} s"
    return f"{' '.join(parts) or 'job'} ({job['job_id']}{extra})"


def keeps_order(job: Mapping[str, Any]) -> bool:
    """Whether ``job`` is a rung of a nested positive-real ladder: its config's ``suspension.layout`` or
    ``suspension.network`` is a ``{positive_real: ...}`` family and ``optimise.nested`` is not false (unset
    means the family's default, the ladder). A degree-n rung may reuse the degree-(n-1) optimum of the same
    settings when that job finished first, so such jobs are never moved ahead of each other."""
    cfg = job.get("config")
    if not isinstance(cfg, Mapping):
        return False
    sus = cfg.get("suspension")
    opt = cfg.get("optimise")
    if not isinstance(sus, Mapping):
        return False
    family = any(isinstance(sus.get(k), Mapping) and "positive_real" in sus[k] for k in ("layout", "network"))
    return family and (opt.get("nested") if isinstance(opt, Mapping) else None) is not False


def _ladder_degree(job: Mapping[str, Any]) -> float:
    """The positive-real degree of a nested job (:func:`keeps_order`); inf when its config has none."""
    sus = job["config"]["suspension"]
    for k in ("layout", "network"):
        spec = sus.get(k)
        if isinstance(spec, Mapping) and isinstance(spec.get("positive_real"), Mapping):
            degree = spec["positive_real"].get("degree")
            return float(degree) if isinstance(degree, int | float) else math.inf
    return math.inf


def _cost_of(cost: Callable[[Mapping[str, Any]], float], job: Mapping[str, Any]) -> float:
    try:
        return float(cost(job))
    except Exception:  # noqa: BLE001 - a job whose config does not build fails in its worker, with its error
        return 0.0


def dispatch_order(
    jobs: Sequence[Mapping[str, Any]], cost: Callable[[Mapping[str, Any]], float] | None
) -> list[Mapping[str, Any]]:
    """The order in which ``jobs`` are submitted: longest first by ``cost(job)`` (LPT), so that the jobs
    left when the pool's queue runs dry are the short ones and the workers finish close together.

    Jobs of equal cost keep their given order (the sort is stable). Nested positive-real jobs
    (:func:`keeps_order`) keep their places in the sequence and fill them lowest degree first (stable
    within a degree): a degree-n job then finds the degree-(n - 1) optimum of its ladder kept by the
    finished lower job (suspbench.optimise.job) instead of solving that rung again. The other jobs are
    sorted into the remaining places. ``cost`` None, or a cost that raises (such a job counts as 0),
    changes nothing else. The results do not depend on the order: every job's seed and settings are
    its own, a rung's optimum is the same whoever solves it, and the tables are sorted.
    """
    jobs = list(jobs)
    if cost is None:
        return jobs
    free = [i for i, job in enumerate(jobs) if not keeps_order(job)]
    key = {i: _cost_of(cost, jobs[i]) for i in free}
    out = list(jobs)
    for slot, i in zip(free, sorted(free, key=lambda i: -key[i]), strict=True):
        out[slot] = jobs[i]
    fixed = [i for i, job in enumerate(jobs) if keeps_order(job)]
    for slot, i in zip(fixed, sorted(fixed, key=lambda i: _ladder_degree(jobs[i])), strict=True):
        out[slot] = jobs[i]
    return out


def _resolve_cost(
    cost: str | Callable[[Mapping[str, Any]], float] | None, fn: str
) -> Callable[[Mapping[str, Any]], float] | None:
    if cost is None:
        cost = DEFAULT_COST if fn == DEFAULT_FN else None
    if cost is None or cost == "given":
        return None
    return load_function(cost) if isinstance(cost, str) else cost


def _say(message: str) -> None:
    tqdm.write(message, file=sys.stderr)


def run_jobs(
    jobs: Iterable[Mapping[str, Any]] | Iterable[Any],
    out_dir: str | Path,
    *,
    fn: str = DEFAULT_FN,
    workers: int | None = None,
    executor: str | Executor = "process",
    scheduler: str | None = None,
    force: bool = False,
    quiet: bool = False,
    progress: bool = True,
    cost: str | Callable[[Mapping[str, Any]], float] | None = None,
    study_jobs: Iterable[str] | None = None,
) -> RunSummary:
    """Run ``fn`` (``"module:function"``) on every job and store the results in ``out_dir``.

    ``jobs`` are plain dicts ``{"job_id", "config", "swept"}`` (see docs/DESIGN.md; ``config.sweep.Job``
    objects are converted with their ``to_dict()``). Jobs with a ``done`` part in ``out_dir/parts`` are
    skipped unless ``force`` (failed jobs are always run again; with ``force`` old parts are kept until
    replaced). ``workers`` defaults to the CPUs available; ``executor`` is
    ``"process"`` (a process pool, in-process when ``workers == 1``), ``"dask"`` (a LocalCluster, or the
    cluster at ``scheduler``), or an already started :class:`Executor` (not closed here).

    A job that raises is recorded as failed and the others go on. Ctrl-C (or SIGTERM) stops the run: no
    new job starts, jobs in flight are abandoned, finished parts are kept, the tables are assembled from
    what is done and a message tells how to resume. The tables are assembled at the end of every run.
    The progress bar (to stderr) is shown only if ``progress``, not ``quiet`` and stdout is a terminal.

    Jobs are submitted longest first by ``cost`` (a callable of the job dict, or its import string; see
    :func:`dispatch_order`); the default is :data:`DEFAULT_COST` for :data:`DEFAULT_FN`'s jobs and the
    given order for other job functions; ``"given"`` keeps the given order. The results do not depend on it.
    ``study_jobs``: ids of the other jobs of the same study (its earlier stages), which the closing note
    does not count among the folder's jobs of earlier runs.
    """
    jobs = _check_jobs(jobs)
    out_dir = Path(out_dir)
    for d in (out_dir, parts_dir(out_dir)):  # before any job runs, not after the first one finishes
        reason = unwritable_reason(d)
        if reason:
            raise ResultsError(str(out_dir), reason, "a results directory that can be written to")
    parts_dir(out_dir).mkdir(parents=True, exist_ok=True)
    load_function(fn)  # a bad import string fails here, once, not in every job

    parts = {} if force else load_parts(out_dir)
    done_before = {jid for jid, p in parts.items() if p["job"]["status"] == "done"}
    for j in jobs:  # a finished job that a study now places in a route and round keeps that place
        if j["job_id"] in done_before and j.get("stage") and job_stage(parts[j["job_id"]]) != job_stage(j):
            write_part(out_dir, {**parts[j["job_id"]], "stage": job_stage(j)})
    todo = [j for j in jobs if j["job_id"] not in done_before]
    cost_fn = _resolve_cost(cost, fn)  # a bad import string fails here, before any job runs
    todo = dispatch_order(todo, cost_fn)
    summary = RunSummary(done=0, skipped=len(jobs) - len(todo), total=len(jobs), out_dir=out_dir)
    started = provenance.utc_now()

    owned = not isinstance(executor, Executor)
    if owned:
        n = min(workers or default_workers(), max(len(todo), 1))
        ex = make_executor(str(executor), n, scheduler)
    else:
        ex = executor
    show = progress and not quiet and sys.stdout.isatty()
    bar = tqdm(
        total=len(jobs),
        initial=summary.skipped,
        unit="job",
        desc=out_dir.name or "jobs",
        disable=not show,
        dynamic_ncols=True,
        file=sys.stderr,
        postfix={"failed": 0},
    )
    try:
        with _sigterm_as_interrupt():
            if todo:
                ctx = ex if owned else contextlib.nullcontext(ex)
                with ctx, contextlib.closing(ex.map_unordered(fn, todo)) as results:
                    for job, result in results:
                        write_part(out_dir, make_part(job, result))
                        head = result["job"]
                        if head["status"] == "done":
                            summary.done += 1
                            if not quiet:
                                n_now = summary.skipped + summary.done + len(summary.failed)
                                _say(f"[{n_now}/{len(jobs)}] done: {job_label(job, head)}")
                        else:
                            summary.failed.append((job["job_id"], head.get("error") or "failed"))
                            bar.set_postfix(failed=len(summary.failed))
                            if not quiet:
                                _say(f"failed: {job_label(job, head)}: {head.get('error')}")
                        bar.update(1)
    except KeyboardInterrupt:
        summary.interrupted = True
    finally:
        bar.close()
    summary.failed.sort()

    tables = assemble(out_dir, jobs)
    _write_run_json(out_dir, summary, ex, fn, started)

    ids = {j["job_id"] for j in jobs}
    have = sum(  # what is on disk, not a tally
        1
        for jid, status in zip(
            tables["jobs"].column("job_id").to_pylist(),
            tables["jobs"].column("status").to_pylist(),
            strict=True,
        )
        if jid in ids and status == "done"
    )
    if summary.interrupted:
        left = len(jobs) - have
        _say(
            f"interrupted: {have} of {len(jobs)} jobs done and kept; {RESUME_HINT}: the {left} other "
            f"job{'s' if left != 1 else ''} then run from the start (a job stopped mid-way is not resumed)"
        )
    elif not quiet:
        own = ids | set(study_jobs or ())
        others = tables["jobs"].num_rows - sum(
            1 for jid in tables["jobs"].column("job_id").to_pylist() if jid in own
        )
        _say(
            f"{len(jobs)} jobs: {summary.done} run, {summary.skipped} already done, "
            f"{len(summary.failed)} failed -> {out_dir}"
        )
        if others:
            _say(
                f"note: the tables also keep {others} job{'s' if others != 1 else ''} of earlier runs in "
                f"{out_dir} (other configs or --set values), each under its own id"
            )
    return summary


def _write_run_json(out_dir: Path, s: RunSummary, ex: Executor, fn: str, started: Any) -> None:
    info = {
        "started": started.isoformat(),
        "finished": provenance.utc_now().isoformat(),
        "fn": fn,
        "executor": type(ex).__name__,
        "workers": ex.workers,
        "jobs": s.total,
        "done": s.done,
        "skipped": s.skipped,
        "failed": [list(f) for f in s.failed],
        "interrupted": s.interrupted,
        "provenance": provenance.collect(),
    }
    # every run is appended to the history; run.json keeps the last run that computed something, so a
    # re-run that only skips finished jobs does not overwrite the record of the real run
    history = out_dir / RUN_HISTORY
    old = history.read_bytes() if history.exists() else b""
    atomic_write_bytes(history, old + (json.dumps(info, sort_keys=False) + "\n").encode())
    if s.done or s.failed or s.interrupted or not (out_dir / "run.json").exists():
        atomic_write_json(out_dir / "run.json", info)

"""``suspbench optimise CONFIG``: run a config's job matrix in parallel into ``results/<name>/``.

CONFIG -> ``config.loader.load_config`` (with ``--set``) -> ``config.sweep.expand_jobs`` ->
``runner.run.run_jobs``. Exit codes: 0 all jobs done, 1 some job failed (they are listed), 2 bad input,
130 interrupted (re-run the same command to resume).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from suspbench.cli.common import ConfigArg, SetOption, app, print_json, user_errors
from suspbench.errors import UsageError

DEFAULT_FN = "suspbench.optimise.job:run_job"


@app.command("optimise")
@user_errors
def optimise_command(
    config: ConfigArg,
    workers: Annotated[
        int | None,
        typer.Option("--workers", "-w", min=1, help="Parallel workers (default: the CPUs available)."),
    ] = None,
    executor: Annotated[
        str, typer.Option("--executor", "-e", help="'process' (a local process pool) or 'dask'.")
    ] = "process",
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Dask scheduler address, e.g. tcp://host:8786 (with --executor dask; without it a "
            "LocalCluster of --workers processes is started).",
        ),
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Results directory (results/<name>).")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Recompute jobs that are already done.")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar or summary.")] = False,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print each job's objective, feasibility, values (SI) and metrics.")
    ] = False,
    sets: SetOption = None,
    job_fn: Annotated[
        str, typer.Option("--job-fn", hidden=True, help="Job function 'module:function' (advanced).")
    ] = DEFAULT_FN,
) -> None:
    """Optimise every job of CONFIG's sweep matrix; results go to Parquet tables in results/<name>/.

    Jobs already done there are skipped, so re-running after Ctrl-C (or a crash) resumes.
    """
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand_jobs
    from suspbench.plan import plan_cost
    from suspbench.report.summary import job_summaries, summary_text
    from suspbench.runner.executors import default_workers
    from suspbench.runner.run import run_jobs
    from suspbench.runner.store import done_ids, record_last

    if executor not in ("process", "dask"):
        raise UsageError("--executor", executor, "'process' or 'dask'")
    if scheduler and executor != "dask":
        raise UsageError("--scheduler", scheduler, "to be used with --executor dask")
    if executor == "dask":
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise UsageError(
                "--executor", "dask", "the dask extra to be installed: pip install 'suspbench[dask]'"
            ) from None
    cfg = load_config(config, sets or [])
    front = cfg.optimise.front is not None  # a two-objective front: suspbench.frontstudy runs it
    if front:
        from suspbench.frontstudy import check_front_metrics, front_plan_jobs

        check_front_metrics(cfg)
        jobs = front_plan_jobs(cfg)
    elif cfg.routes is not None:
        from suspbench.study import first_pass

        jobs = first_pass(cfg)
    else:
        jobs = expand_jobs(cfg)
    out_dir = out if out is not None else Path("results") / cfg.name
    if out_dir.exists() and not out_dir.is_dir():
        raise UsageError("--out", str(out_dir), "a directory, not a file")
    if job_fn == DEFAULT_FN:  # the cost of suspbench's own optimisation jobs, before they start
        cost = plan_cost(jobs, out_dir, workers or default_workers(), measure=False)
        for w in cost.warnings():
            typer.echo(f"warning: {w} (see `suspbench plan {config}`)", err=True)

    done = set() if force else done_ids(out_dir)  # once: it reads every part file
    todo = len([j for j in jobs if j["job_id"] not in done])
    single = cfg.routes is None and not front
    if todo == 1 and job_fn == DEFAULT_FN and not quiet and executor == "process" and single:
        job_fn = "suspbench.optimise.job:run_job_with_progress"  # in-process, with a bar over iterations
    run = dict(fn=job_fn, workers=workers, executor=executor, scheduler=scheduler, force=force, quiet=quiet)
    try:
        if front:  # anchors, epsilon points, NSGA-II and reruns, into this one folder
            from suspbench.frontstudy import run_front_study

            say = (lambda m: None) if quiet else (lambda m: typer.echo(m, err=True))
            summary = run_front_study(cfg, out_dir, say=say, **run)
            jobs = summary.jobs
        elif cfg.routes is not None:  # every route and round of the study, into this one folder
            from suspbench.study import run_study

            say = (lambda m: None) if quiet else (lambda m: typer.echo(m, err=True))
            summary = run_study(cfg, out_dir, say=say, **run)
            jobs = summary.jobs
        else:
            summary = run_jobs(jobs, out_dir, **run)
    except ConnectionError as err:
        raise UsageError("--scheduler", scheduler, f"a reachable dask scheduler ({err})") from None
    record_last(out_dir)  # what `suspbench compare` reads by default
    if summary.interrupted:
        raise typer.Exit(130)
    if as_json or not quiet:
        sums = job_summaries(out_dir, [j["job_id"] for j in jobs])
        if as_json:
            print_json(sums[0] if len(sums) == 1 else sums)
        else:
            typer.echo(summary_text(sums), nl=False)
    if summary.failed:
        typer.echo(f"{len(summary.failed)} of {len(jobs)} jobs failed:", err=True)
        for job_id, error in summary.failed:
            typer.echo(f"  {job_id}: {error}", err=True)
        typer.echo(
            f"tracebacks are in {out_dir / 'parts'}/<job_id>.json; re-run the command to retry failed jobs",
            err=True,
        )
        raise typer.Exit(1)

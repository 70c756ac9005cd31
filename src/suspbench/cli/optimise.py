"""``suspbench optimise CONFIG``: run a config's job matrix in parallel into ``results/<name>/``.

CONFIG -> ``config.loader.load_config`` (with ``--set``) -> ``config.sweep.expand_jobs`` ->
``runner.run.run_jobs``. Exit codes: 0 all jobs done, 1 some job failed (they are listed), 2 bad input,
130 interrupted (re-run the same command to resume).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from suspbench.cli.common import app, user_errors
from suspbench.errors import UserError

SetOption = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        "-s",
        help="Override a config value: dotted.path=value, e.g. --set road.class=D --set optimise.seed=2.",
    ),
]


@app.command("optimise")
@user_errors
def optimise_command(
    config: Annotated[str, typer.Argument(help="YAML config file, e.g. configs/paper.yaml.")],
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
    sets: SetOption = None,
    job_fn: Annotated[
        str, typer.Option("--job-fn", hidden=True, help="Job function 'module:function' (advanced).")
    ] = "suspbench.optimise.job:run_job",
) -> None:
    """Optimise every job of CONFIG's sweep matrix; results go to Parquet tables in results/<name>/.

    Jobs already done there are skipped, so re-running after Ctrl-C (or a crash) resumes.
    """
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand_jobs
    from suspbench.runner.run import run_jobs

    if executor not in ("process", "dask"):
        raise UserError("--executor", executor, "'process' or 'dask'")
    if scheduler and executor != "dask":
        raise UserError("--scheduler", scheduler, "to be used with --executor dask")
    if executor == "dask":
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise UserError(
                "--executor", "dask", "the dask extra to be installed: pip install 'suspbench[dask]'"
            ) from None
    cfg = load_config(config, sets or [])
    jobs = expand_jobs(cfg)
    out_dir = out if out is not None else Path("results") / cfg.name
    if out_dir.exists() and not out_dir.is_dir():
        raise UserError("--out", str(out_dir), "a directory, not a file")
    try:
        summary = run_jobs(
            jobs,
            out_dir,
            fn=job_fn,
            workers=workers,
            executor=executor,
            scheduler=scheduler,
            force=force,
            quiet=quiet,
        )
    except ConnectionError as err:
        raise UserError("--scheduler", scheduler, f"a reachable dask scheduler ({err})") from None
    if summary.interrupted:
        raise typer.Exit(130)
    if summary.failed:
        typer.echo(f"{len(summary.failed)} of {summary.total} jobs failed:", err=True)
        for job_id, error in summary.failed:
            typer.echo(f"  {job_id}: {error}", err=True)
        typer.echo(
            f"tracebacks are in {out_dir / 'parts'}/<job_id>.json; re-run the command to retry failed jobs",
            err=True,
        )
        raise typer.Exit(1)

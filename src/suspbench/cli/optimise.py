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
    as_json: Annotated[
        bool, typer.Option("--json", help="Print each job's objective, feasibility, values (SI) and metrics.")
    ] = False,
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
    from suspbench.runner.store import done_ids

    todo = len(jobs) if force else len([j for j in jobs if j["job_id"] not in done_ids(out_dir)])
    if todo == 1 and job_fn == "suspbench.optimise.job:run_job" and not quiet and executor == "process":
        job_fn = "suspbench.optimise.job:run_job_with_progress"  # in-process, with a bar over iterations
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
    if as_json or not quiet:
        _report(out_dir, [j["job_id"] for j in jobs], as_json)
    if summary.failed:
        typer.echo(f"{len(summary.failed)} of {summary.total} jobs failed:", err=True)
        for job_id, error in summary.failed:
            typer.echo(f"  {job_id}: {error}", err=True)
        typer.echo(
            f"tracebacks are in {out_dir / 'parts'}/<job_id>.json; re-run the command to retry failed jobs",
            err=True,
        )
        raise typer.Exit(1)


def _report(out_dir: Path, job_ids: list[str], as_json: bool) -> None:
    """Print the optimised values with units, objective, feasibility and the metric table per job."""
    from suspbench.cli.common import print_json
    from suspbench.optimise.job import summary
    from suspbench.physics.metrics import METRICS, UNITS
    from suspbench.runner.store import load_parts

    parts = load_parts(out_dir)
    sums = [summary(parts[j]) for j in job_ids if j in parts]
    if as_json:
        print_json(sums[0] if len(sums) == 1 else sums)
        return
    detailed = len(sums) <= 6
    for s in sums:
        head = f"job {s['job_id']}: {s['status']}"
        if s["status"] != "done":
            typer.echo(head)
            continue
        feas = "feasible" if s["feasible"] else "NOT feasible (no point met every Eq. 15 constraint)"
        typer.echo(f"{head}  objective f = {s['objective']:.6f}  ({feas})")
        vals = "  ".join(f"{k} = {v:.6g} {s['units'][k]}" for k, v in s["values"].items())
        typer.echo(f"  values: {vals}")
        if s["degenerate"]:
            typer.echo(f"  degenerate: {s['degenerate']}")
        if not detailed:
            continue
        for name, cond in s["conditions"].items():
            stat = "RMS" if cond["excitation"] == "random" else "peak-to-peak"
            where = f"class {cond['road_class']}, " if cond["road_class"] else ""
            typer.echo(f"  {name} ({cond['excitation']}, {where}{cond['speed_mps']:.4g} m/s): {stat}")
            conf = cond.get("configured")
            extra = f" {'configured':>12s}" if conf else ""
            typer.echo(
                f"    {'metric':10s} {'unit':8s} {'passive':>12s} {'optimised':>12s} {'change %':>9s}{extra}"
            )
            for m in METRICS:
                ch = cond["change_pct"].get(m)
                chs = "" if ch is None else f"{ch:+9.3f}"
                c = f" {conf[m]:12.6g}" if conf else ""
                pas, opt = cond["passive"][m], cond["candidate"][m]
                typer.echo(f"    {m:10s} {UNITS[m]:8s} {pas:12.6g} {opt:12.6g} {chs}{c}")
        if any(c.get("configured") for c in s["conditions"].values()):
            typer.echo("  (configured = the config's own suspension.values, e.g. the paper's Table 2)")

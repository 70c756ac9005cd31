"""``suspbench schema``, ``suspbench plan`` and ``suspbench evaluate``.

* ``schema``: the JSON Schema of the config (for editors' completion and checking of YAML).
* ``plan CONFIG [--set ...] [--json]``: the jobs of a config's ``sweep``/``zip`` matrix and their ids.
* ``evaluate CONFIG [--set ...] [--json] [--job ID]``: the passive baseline against the configured strut
  (:mod:`suspbench.report.evaluate`). A config with a sweep evaluates every job (or the one picked with
  ``--job``).
* ``evaluate CONFIG --points FILE [--json] [--job ID]``: many parameter sets (a CSV or Parquet file, a
  column per tuned parameter) in one batched evaluation, with the optimiser's objective
  (:mod:`suspbench.points`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from suspbench.cli.common import ConfigArg, SetOption, app, print_json, user_errors
from suspbench.errors import UsageError


def _jobs(config: str, overrides: list[str] | None):
    """The loaded config and its jobs (the sweep/zip matrix)."""
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand

    cfg = load_config(config, overrides or [])
    return cfg, expand(cfg)


@app.command("schema")
@user_errors
def schema_command() -> None:
    """Print the JSON Schema of the config file format."""
    from suspbench.config.schema import Config

    print_json(Config.model_json_schema(mode="validation"))


@app.command("plan")
@user_errors
def plan_command(
    config: ConfigArg,
    overrides: SetOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print [{job_id, swept}] as JSON.")] = False,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Results directory to count done jobs in (results/<name>)."),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option("--workers", "-w", min=1, help="Workers for the time estimate (default: CPUs)."),
    ] = None,
    measure: Annotated[
        bool, typer.Option("--measure/--no-measure", help="Time a few evaluations when no earlier run did.")
    ] = True,
) -> None:
    """List the jobs of a config (its sweep/zip matrix), their ids and what running them costs.

    The cost: jobs already done in the results directory, objective evaluations (at most), and a time
    estimated from the evaluation rate of earlier jobs there or, failing that, measured now.
    """
    from suspbench import plan
    from suspbench.report.tables import render

    cfg, jobs = _jobs(config, overrides)
    from suspbench.runner.executors import default_workers

    out_dir = out if out is not None else Path("results") / cfg.name
    front = cfg.optimise is not None and cfg.optimise.front is not None
    if cfg.routes is not None or front:  # a study: every stage, and its cost
        as_plan = (
            (plan.front_plan, plan.front_plan_json) if front else (plan.study_plan, plan.study_plan_json)
        )
        if as_json:
            print_json(as_plan[1](cfg, out_dir))
            return
        table, lines = as_plan[0](cfg, out_dir, workers or default_workers(), measure)
        typer.echo(render(table), nl=False)
        for line in lines:
            typer.echo(line)
        return
    if as_json:
        print_json([{"job_id": j.job_id, "swept": j.swept} for j in jobs])
        return
    typer.echo(render(plan.plan_table(cfg.name, jobs)), nl=False)
    for line in plan.plan_cost(jobs, out_dir, workers or default_workers(), measure).lines():
        typer.echo(line)


@app.command("evaluate")
@user_errors
def evaluate_command(
    config: ConfigArg,
    overrides: SetOption = None,
    job: Annotated[
        str | None,
        typer.Option("--job", help="With a sweep: evaluate only the job with this id (or id prefix)."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the metrics as JSON (SI units).")] = False,
    points: Annotated[
        Path | None,
        typer.Option(
            "--points",
            help="CSV or Parquet file, a row per parameter set, a column per tuned parameter (SI, or "
            "strings with units): RMS on `road` of every row in one batch, and the optimiser's objective.",
        ),
    ] = None,
) -> None:
    """Evaluate the passive baseline and the configured strut: RMS on `road`, peak-to-peak on `pulse`."""
    from suspbench import plan
    from suspbench.report import evaluate
    from suspbench.report.tables import render

    cfg, jobs = _jobs(config, overrides)
    ids = ", ".join(j.job_id for j in jobs[:10]) + (" ..." if len(jobs) > 10 else "")
    if job is not None:
        picked = [j for j in jobs if j.job_id.startswith(job)]
        if len(picked) != 1:
            raise UsageError("--job", job, f"the id (or a unique prefix) of one job: {ids}")
        jobs = picked
    if points is not None:
        from suspbench.points import evaluate_points_file

        if len(jobs) != 1:
            raise UsageError("--points", str(points), f"one job: pick it with --job ({ids})")
        result, table = evaluate_points_file(jobs[0].config, points)
        if as_json:
            print_json(result)
        else:
            typer.echo(render(table), nl=False)
        return
    results = [(j, evaluate.evaluate_experiment(j.config)) for j in jobs]
    if as_json:
        if len(results) == 1:
            print_json(results[0][1])
        else:
            print_json({"jobs": [{"job_id": j.job_id, "swept": j.swept, **res} for j, res in results]})
        return
    for n, (j, res) in enumerate(results):
        if n:
            typer.echo("")
        title = f"{cfg.name} job {j.job_id}" + (f" ({plan.swept_text(j.given)})" if j.given else "")
        table = evaluate.metrics_table(res, title)
        table.notes[:0] = evaluate.describe(j.config)
        typer.echo(render(table), nl=False)

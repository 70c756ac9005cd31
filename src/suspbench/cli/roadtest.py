"""``suspbench roadtest CONFIG``: what a 10 s vehicle test can and cannot show (a virtual road test).

Parses the options and dispatches to :mod:`suspbench.roadtest` (statistics, jobs) and
:mod:`suspbench.physics.roadtest` (one test run).  Exit codes: 0 done, 1 some run failed, 2 bad input,
130 interrupted (re-run the same command to resume).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from suspbench.cli.common import app, print_json, user_errors


@app.command("roadtest")
@user_errors
def roadtest_command(
    ctx: typer.Context,
    config: Annotated[str, typer.Argument(help="YAML config: the car, the candidate strut, road and pulse.")],
    runs: Annotated[int, typer.Option("--runs", "-n", min=1, help="Simulated test pairs.")] = 200,
    duration: Annotated[str, typer.Option(help="Logged time per run, e.g. '10 s'.")] = "10 s",
    rate: Annotated[
        str, typer.Option(help="Logger sampling rate, e.g. '200 Hz' (the paper's 0.005 s).")
    ] = "200 Hz",
    pairing: Annotated[
        str, typer.Option(help="same-section (both cars on one road realisation) | independent.")
    ] = "same-section",
    speed_jitter: Annotated[str, typer.Option(help="sd of each run's speed, e.g. '1 km/h'.")] = "1 km/h",
    offset_jitter: Annotated[str, typer.Option(help="sd of each run's start position, e.g. '2 m'.")] = "2 m",
    sensor_noise: Annotated[
        list[str] | None,
        typer.Option(
            help="White noise sd per channel, METRIC=SD (repeat or comma-separate), e.g. body_acc=0.01 m/s^2."
        ),
    ] = None,
    run_in: Annotated[
        str, typer.Option(help="Driving time before the logger starts (stationary start).")
    ] = "10 s",
    seed: Annotated[int, typer.Option(help="Seed of the road realisations, jitters and noise.")] = 0,
    workers: Annotated[
        int | None, typer.Option("--workers", "-w", min=1, help="Parallel workers (default: the CPUs).")
    ] = None,
    from_: Annotated[
        Path | None,
        typer.Option("--from", help="Results directory: test its optimised values instead of the config's."),
    ] = None,
    network: Annotated[
        str | None, typer.Option(help="With --from: the network to take (default the config's).")
    ] = None,
    job: Annotated[
        str | None, typer.Option(help="With a sweep config: the job id (prefix) or network to test.")
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            help="Results directory (default results/<name>-roadtest; a test at other settings: "
            "results/<name>-roadtest-<test key>, so that different tests never share a folder).",
        ),
    ] = None,
    sets: Annotated[
        list[str] | None, typer.Option("--set", "-s", help="Config override PATH=VALUE (repeat).")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the statistics as JSON.")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar or run summary.")] = False,
) -> None:
    """Simulate N road-test pairs (passive vs candidate) and say what a single test can show.

    Per metric: the expected (stationary) improvement, the measured improvement's mean, sd, 5th and 95th
    percentiles, the probability that one test shows the true sign, and the runs per car needed to
    detect the expected and the paper's claimed improvement (80 % power, two-sided 5 %). Random road
    (RMS) and pulse (peak-to-peak). Runs are resumable: re-running adds only missing runs.
    """
    from suspbench import roadtest
    from suspbench.report.tables import emit

    protocol = roadtest.make_protocol(
        duration, rate, pairing, speed_jitter, offset_jitter, sensor_noise, run_in
    )
    spec, cfg = roadtest.prepare(
        config, sets or [], protocol=protocol, seed=seed, job=job, from_dir=from_, network=network
    )
    settings = ("duration", "rate", "pairing", "speed_jitter", "offset_jitter", "sensor_noise", "run_in")
    settings += ("seed", "from_", "network", "job", "sets")
    standard = all(getattr(ctx.get_parameter_source(p), "name", None) == "DEFAULT" for p in settings)
    out_dir = out if out is not None else roadtest.default_out(cfg, None if standard else spec)
    if out is None and not standard:
        typer.echo(f"results: {out_dir} (this test's own folder)", err=True)
    summary = roadtest.run(spec, runs, out_dir, workers=workers, quiet=quiet or as_json)
    if summary.interrupted:
        raise typer.Exit(130)
    if summary.failed:
        typer.echo(f"{len(summary.failed)} of {summary.total} runs failed:", err=True)
        for job_id, error in summary.failed[:5]:
            typer.echo(f"  {job_id}: {error}", err=True)
        raise typer.Exit(1)
    result = roadtest.summarise(out_dir, roadtest.road_test_key(spec), runs)
    result["results_dir"] = str(out_dir)
    if as_json:
        print_json(result)
        return
    emit(roadtest.summary_tables(result), "table")

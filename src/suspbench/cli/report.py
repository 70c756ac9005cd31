"""Reading and reporting commands: metrics (measured data), compare, plot, calibrate, report reproduction."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from suspbench.cli.common import (
    FORMAT_HELP,
    SetOption,
    app,
    check_format,
    check_output_file,
    command_group,
    parse_list,
    parse_metrics,
    parse_speed,
    print_json,
    user_errors,
)

report_app = command_group("report", "Generated reports.")


@app.command("metrics")
@user_errors
def metrics_cmd(
    file: Annotated[Path, typer.Argument(help="CSV of measured time series, one column per signal.")],
    map_: Annotated[
        list[str] | None,
        typer.Option(
            "--map", help="METRIC=COLUMN (repeat or comma-separate); default: columns named like metrics."
        ),
    ] = None,
    rate: Annotated[
        float | None, typer.Option(help="Sampling rate in Hz when there is no 'time' column (default 200).")
    ] = None,
    detrend: Annotated[str, typer.Option(help="none | mean | linear, removed before RMS and p2p.")] = "none",
    json_: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
    compare: Annotated[
        Path | None,
        typer.Option(
            "--compare",
            help="Results directory (simulated RMS next to the measured) or a second CSV record (is the "
            "difference significant?).",
        ),
    ] = None,
    condition: Annotated[str | None, typer.Option(help="Simulated condition for --compare.")] = None,
    network: Annotated[
        str | None, typer.Option(help="Simulated network for --compare (default bridge_a).")
    ] = None,
    fmt: Annotated[str, typer.Option("--format", help=FORMAT_HELP)] = "table",
) -> None:
    """RMS and peak-to-peak of measured signals (the paper's road test sampled 0.005 s for 10 s)."""
    from suspbench import measured
    from suspbench.report.tables import emit

    check_format(fmt)
    m = measured.measure(file, measured.parse_map(map_), rate, detrend)
    if compare is not None and not compare.is_dir():  # a second record
        other = measured.measure(compare, measured.parse_map(map_), rate, detrend)
        cmp = measured.compare_records(m, other)
    else:
        cmp = measured.measured_vs_simulated(m, compare, condition, network) if compare else None
    if json_ or fmt == "json":
        out = m.to_dict()
        if cmp is not None:
            out["compare"] = cmp.to_dict()
        print_json(out)
        return
    emit([measured.measured_table(m)] + ([cmp] if cmp is not None else []), fmt)


@app.command("compare")
@user_errors
def compare_cmd(
    dirs: Annotated[
        list[Path] | None,
        typer.Argument(
            help="Results directories (default: the folder `optimise` last wrote under --root, else "
            "results/paper). Two or more: side by side."
        ),
    ] = None,
    table: Annotated[
        str | None,
        typer.Option(
            help="parameters | rms | p2p | objective | ranking | front (default rms, or p2p with "
            "--excitation pulse; ranking: a structure search, one row per network and cell; front: one "
            "row per epsilon point of a front)."
        ),
    ] = None,
    excitation: Annotated[str | None, typer.Option(help="random | pulse.")] = None,
    speed: Annotated[str | None, typer.Option(help="Condition speed, e.g. 20, '20 m/s', '20 km/h'.")] = None,
    condition: Annotated[str | None, typer.Option(help="Condition name, e.g. random_20mps.")] = None,
    fmt: Annotated[str, typer.Option("--format", help=FORMAT_HELP)] = "table",
    metrics: Annotated[
        list[str] | None,
        typer.Option(help="Metric names (repeat or comma-separate); default the paper's seven."),
    ] = None,
    aggregate: Annotated[str, typer.Option(help="best | mean | median over seeds.")] = "best",
    networks: Annotated[
        list[str] | None, typer.Option(help="Only these networks (repeat or comma-separate).")
    ] = None,
    paper: Annotated[
        bool, typer.Option("--paper", help="Put the paper's published values first, side by side.")
    ] = False,
    case: Annotated[
        str, typer.Option(help="optimised | configured (the config's own values, e.g. Table 2).")
    ] = "optimised",
    root: Annotated[
        Path, typer.Option(help="Where the default folder is looked for (its .last, else its paper/).")
    ] = Path("results"),
    digits: Annotated[
        int | None, typer.Option(min=0, max=12, help="Decimals of percentages in text formats (default 2).")
    ] = None,
) -> None:
    """Paper-shaped tables (Table 2, Tables 3/4, Table 7) from results; improvement % positive = better."""
    from suspbench.report import compare, results
    from suspbench.report.tables import emit

    check_format(fmt)
    if dirs:
        paths = list(dirs)
    else:
        chosen, why = results.default_results(root)
        typer.echo(f"reading {chosen}: {why}", err=True)
        paths = [chosen]
    loaded, notes = [], []
    for p in paths:
        res, note = results.load_view(p)
        notes += [note] if note else []
        loaded.append(res)
    kind = table or ("p2p" if excitation == "pulse" else "rms")
    tables = compare.compare_tables(
        loaded,
        kind=kind,
        excitation=excitation,
        speed=parse_speed(speed) if speed is not None else None,
        condition=condition,
        metrics=parse_metrics(metrics),
        aggregate=aggregate,
        networks=parse_list(networks) or None,
        with_paper=paper,
        case=case,
    )
    if digits is not None:
        for t in tables:
            t.digits["pct"] = digits
    emit(tables, fmt)
    for note in notes:  # after the tables: an error above leaves one line
        typer.echo(f"note: {note}", err=True)


@app.command("plot")
@user_errors
def plot_cmd(
    results_dir: Annotated[Path, typer.Argument(help="Results directory.")],
    kind: Annotated[
        str, typer.Option(help="frequency | pulse | convergence | impedance | roadtest | front.")
    ] = "convergence",
    networks: Annotated[
        list[str] | None, typer.Option(help="Only these networks (repeat or comma-separate).")
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(help="Output file: .png, or .pdf / .svg for vector output; default <dir>/<kind>.png."),
    ] = None,
    metrics: Annotated[
        list[str] | None,
        typer.Option(help="Outputs to draw (frequency, pulse, roadtest), e.g. body_acc,pitch_acc."),
    ] = None,
    condition: Annotated[
        str | None, typer.Option(help="Random-road (frequency) or pulse condition, e.g. random_20mps.")
    ] = None,
    case: Annotated[
        str, typer.Option(help="optimised | configured (the config's values, e.g. Table 2) | both.")
    ] = "optimised",
    dpi: Annotated[int, typer.Option(help="Resolution of a PNG, dots per inch.")] = 150,
) -> None:
    """Plots from results: frequency responses, pulse responses, convergence, network impedance."""
    from suspbench.report import plots

    written = plots.plot(
        results_dir,
        kind,
        parse_list(networks) or None,
        out,
        metrics=parse_list(metrics) or None,
        condition=condition,
        case=case,
        dpi=dpi,
    )
    typer.echo(str(written))


@app.command("calibrate")
@user_errors
def calibrate_cmd(
    config: Annotated[Path, typer.Argument(help="Experiment config (YAML).")],
    reference: Annotated[
        str,
        typer.Option(help="Published passive RMS: CSV (metric,value[,unit]), YAML/JSON mapping, or 'paper'."),
    ],
    set_: SetOption = None,
    metrics: Annotated[list[str] | None, typer.Option(help="Fit only these metrics.")] = None,
    condition: Annotated[
        str | None, typer.Option(help="Fit on this random-road evaluate condition, not the config road.")
    ] = None,
    json_: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Fit road.scale and road.coherence to published passive RMS values (least squares on log ratios)."""
    from suspbench import calibrate
    from suspbench.report.tables import emit

    fit = calibrate.calibrate(config, reference, list(set_ or []), parse_list(metrics) or None, condition)
    if json_:
        print_json(fit.to_dict())
        return
    emit(calibrate.fit_table(fit), "table")
    typer.echo(calibrate.yaml_snippet(fit, str(config), reference))


@report_app.command("reproduction")
@user_errors
def reproduction_cmd(
    results_dir: Annotated[Path, typer.Argument(help="Results of configs/paper.yaml (e.g. results/paper).")],
    out: Annotated[Path, typer.Option(help="Markdown file to write.")] = Path("REPRODUCTION.md"),
) -> None:
    """Write REPRODUCTION.md: paper tables vs ours, interpretations, and a verdict per claim.

    Every route of the study is read from RESULTS_DIR; the structure search and the positive-real bound
    from their folders next to it (results/search, and every folder with bound jobs).
    """
    from suspbench.report import reproduction

    check_output_file(out)
    text = reproduction.build_report(results_dir)
    out.write_text(text, encoding="utf-8")
    typer.echo(str(out))


@report_app.command("bound")
@user_errors
def bound_cmd(
    results_dir: Annotated[Path, typer.Argument(help="Results of configs/bound.yaml (e.g. results/bound).")],
    out: Annotated[Path, typer.Option(help="Markdown file to write.")] = Path("BOUND.md"),
) -> None:
    """Write BOUND.md: the positive-real bound per row, the seeds that reached it, the dense grid's value
    at each optimum and the referee's. Every route and round is read from RESULTS_DIR."""
    from suspbench.report import bound

    typer.echo(str(bound.write_bound_report(results_dir, out)))


@report_app.command("pareto")
@user_errors
def pareto_cmd(
    results_dir: Annotated[Path, typer.Argument(help="Results of a front study (e.g. results/pareto).")],
    out: Annotated[Path, typer.Option(help="Markdown file to write.")] = Path("PARETO.md"),
) -> None:
    """Write PARETO.md: each structure's front against the tuned damper's (dominance, the largest
    improvement at equal x, the hypervolume gain) and its gap to the bound."""
    from suspbench.report import pareto

    typer.echo(str(pareto.write_pareto_report(results_dir, out)))


@report_app.command("search")
@user_errors
def search_cmd(
    results_dir: Annotated[
        Path, typer.Argument(help="Results of configs/search.yaml (e.g. results/search).")
    ],
    out: Annotated[Path, typer.Option(help="Markdown file to write.")] = Path("SEARCH.md"),
    top: Annotated[int, typer.Option(min=1, help="Networks shown per cell in the top-rows tables.")] = 5,
    figure: Annotated[
        bool, typer.Option(help="Also write <results_dir>/ranking.png and link it (needs the plot extra).")
    ] = True,
) -> None:
    """Write SEARCH.md: the structure search's counts, its routes' agreement, top rows per cell and the
    paper's networks' ranks. Every route and round is read from RESULTS_DIR; the positive-real bound from
    the folders next to it that hold bound jobs."""
    from suspbench.report import search

    typer.echo(str(search.write_search_report(results_dir, out, top, figure)))

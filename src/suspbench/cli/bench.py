"""``suspbench bench``: speed targets measured as benchmarks (the bodies are in :mod:`suspbench.bench`)."""

from __future__ import annotations

import typer

from suspbench.bench import PARTS, TARGETS, run_benchmarks
from suspbench.cli.common import app, print_json, user_errors


@app.command("bench")
@user_errors
def bench(
    as_json: bool = typer.Option(False, "--json", help="print the measurements as JSON"),
    only: list[str] = typer.Option([], "--only", help=f"run only these parts: {', '.join(PARTS)}"),
) -> None:
    """Measure the evaluators' rates, the PSO wall time and the paper sweep (targets in the README)."""

    def progress(part: str, i: int, n: int) -> None:
        typer.echo(f"[{i + 1}/{n}] {part} ...", err=True)

    def note(text: str) -> None:
        typer.echo(f"      {text} ...", err=True)

    res = run_benchmarks(only or None, progress=progress, note=note)
    if as_json:
        print_json(res)
        return
    for k, v in res.items():
        typer.echo(f"{k:24s} {v:12.4g}   {TARGETS.get(k, '')}")

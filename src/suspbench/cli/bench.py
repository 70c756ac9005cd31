"""``suspbench bench``: speed targets measured as benchmarks (the bodies are in :mod:`suspbench.bench`)."""

from __future__ import annotations

import json

import typer

from suspbench.bench import BASELINE_COMMIT, COMPILE_REPEATS, EXACT_REPEATS, PARTS, TARGETS, run_benchmarks
from suspbench.cli.common import app, print_json, user_errors


def _shown(value: object) -> str:
    if isinstance(value, float):
        return f"{value:12.4g}"
    if isinstance(value, dict | list):
        return json.dumps(value, default=lambda v: round(v, 4) if isinstance(v, float) else str(v))
    return f"{value!s:>12}"


@app.command("bench")
@user_errors
def bench(
    as_json: bool = typer.Option(False, "--json", help="print the measurements as JSON"),
    only: list[str] = typer.Option([], "--only", help=f"run only these parts: {', '.join(PARTS)}"),
    baseline: str = typer.Option(
        BASELINE_COMMIT,
        "--baseline",
        metavar="COMMIT",
        help="the commit whose exact evaluator the 'exact' part compares with (a git worktree of it is "
        "kept in ~/.cache/suspbench-bench)",
    ),
    no_baseline: bool = typer.Option(False, "--no-baseline", help="the 'exact' part without the baseline"),
    repeats: int = typer.Option(
        EXACT_REPEATS, "--repeats", min=1, help="measurements of each exact-evaluator rate (median, range)"
    ),
    compile_repeats: int = typer.Option(
        COMPILE_REPEATS, "--compile-repeats", min=1, help="fresh-process pairs of the compile times"
    ),
) -> None:
    """Measure the evaluators' rates, the PSO wall time and the paper sweep (targets in the README)."""

    def progress(part: str, i: int, n: int) -> None:
        typer.echo(f"[{i + 1}/{n}] {part} ...", err=True)

    def note(text: str) -> None:
        typer.echo(f"      {text} ...", err=True)

    res = run_benchmarks(
        only or None,
        progress=progress,
        note=note,
        baseline=None if no_baseline else baseline,
        exact_repeats=repeats,
        compile_repeats=compile_repeats,
    )
    if as_json:
        print_json(res)
        return
    for k, v in res.items():
        typer.echo(f"{k:26s} {_shown(v)}   {TARGETS.get(k, '')}")

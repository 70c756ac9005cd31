"""``suspbench structures list``: every network structure of an element budget (physics/structures.py)."""

from __future__ import annotations

import typer

from suspbench.cli.common import JsonOption, command_group, print_json, user_errors
from suspbench.errors import UsageError
from suspbench.physics.structures import BudgetError, enumerate_structures, parse_budget

structures_app = command_group("structures", "Enumerate network structures of an element budget.")


@structures_app.command("list")
@user_errors
def list_(
    elements: str = typer.Option(
        None,
        "--elements",
        help="count per kind, exact or a range, e.g. 'L=1,C=1,R=0..3' (kinds not named: none)",
    ),
    max_elements: str = typer.Option(None, "--max-elements", help="largest total number of elements"),
    max_reactive: str = typer.Option(None, "--max-reactive", help="largest number of L + C"),
    as_json: JsonOption = False,
) -> None:
    """List every proper, not trivially reducible R/L/C network of the budget, once up to equivalence.

    With no budget: at most 5 elements, at most 2 reactive (Morelli & Smith's 148 networks).
    """
    try:
        budget = parse_budget(elements) if elements is not None else None
        found = enumerate_structures(
            budget, _count(max_elements, "--max-elements"), _count(max_reactive, "--max-reactive")
        )
    except BudgetError as err:  # name the flag, not the library argument
        raise UsageError(f"--{err.path.replace('_', '-')}", err.value, err.expected) from None
    if as_json:
        print_json([s.to_dict() for s in found])
        return
    row = "{:<16}  {:<15}  {:>2} {:>2} {:>2}  {:>6}  {:>10}  {:<8}  {}"
    typer.echo(row.format("id", "class", "R", "L", "C", "degree", "parameters", "builtin", "netlist"))
    for s in found:
        c = s.counts
        netlist = s.netlist.strip().replace("\n", "; ")
        typer.echo(
            row.format(s.id, s.cls, c["R"], c["L"], c["C"], s.degree, s.parameters, s.builtin or "-", netlist)
        )
    typer.echo(f"{len(found)} networks")


def _count(text: str | None, flag: str) -> int | None:
    if text is None:
        return None
    try:
        return int(text)
    except ValueError:
        raise UsageError(flag, text, "an integer >= 0") from None

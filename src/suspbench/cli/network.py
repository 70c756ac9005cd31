"""``suspbench network show``: a netlist, its Z(s) unreduced and reduced, degree, mechanical equivalents."""

from __future__ import annotations

import typer

from suspbench.cli.common import JsonOption, command_group, print_json, user_errors
from suspbench.errors import UsageError

network_app = command_group("network", "Inspect electrical networks (netlists).")


@network_app.command("show")
@user_errors
def show(
    name: str = typer.Argument(
        ..., help="built-in network (bridge_a ... sp_f), a netlist file, or a YAML {netlist, port} file"
    ),
    set_: list[str] = typer.Option([], "--set", "-s", help="element value, NAME=VALUE (R1=2.9k, C1='8 mF')"),
    port: str = typer.Option("a,b", "--port", help="port nodes of a netlist file, comma separated"),
    freq: list[float] = typer.Option([], "--freq", help="frequency in Hz at which to print Z (repeatable)"),
    as_json: JsonOption = False,
) -> None:
    """Print a netlist, Z(s) unreduced and reduced with its degree, and its mechanical equivalents."""
    from suspbench.physics.vehicle import PAPER_VEHICLE
    from suspbench.report import networks

    ports = tuple(p.strip() for p in port.split(","))
    if len(ports) != 2:
        raise UsageError("--port", port, "two node names separated by a comma, e.g. a,b")
    net, values = networks.load_network(name, ports)  # type: ignore[arg-type]
    values.update(networks.parse_element_sets(set_, net))
    for e in net.elements:
        if e.value is None and e.name not in values:
            raise UsageError(f"{name}: {e.name}", None, f"a value for {e.name} (give --set {e.name}=...)")
    for f in freq:
        if not f > 0 or f == float("inf"):
            raise UsageError("--freq", f, "a frequency in Hz, > 0 and finite")
    gain = PAPER_VEHICLE.motor_gain
    info = networks.network_info(net, values, list(freq) or [0.1, 1.0, 10.0], gain)
    if as_json:
        print_json(info)
        return
    unreduced = info["unreduced"]
    typer.echo(f"network {name}  (port {net.port[0]}-{net.port[1]})")
    for e in net.elements:
        typer.echo(f"  {e.name} {e.n1} {e.n2} {values.get(e.name, e.value):.6g}")
    typer.echo(
        f"Z(s) unreduced: ({networks.poly_text(unreduced['numerator'])}) / "
        f"({networks.poly_text(unreduced['denominator'])})"
    )
    typer.echo(
        f"Z(s) reduced:   ({networks.poly_text(info['numerator'])}) / "
        f"({networks.poly_text(info['denominator'])})"
    )
    typer.echo(f"degree: {info['degree']}")
    typer.echo(f"through the ball screw (K = (2 pi/P)^2 kt ke = {gain:.6g} N*s/m per S):")
    for row in info["mechanical"]:
        typer.echo(f"  {row['element']}: {row['as']} {row['value']:.6g} {row['unit']}")
    typer.echo("Z at:")
    for f, z in info["impedance"].items():
        typer.echo(f"  {f} Hz: |Z| = {z['abs']:.6g} ohm, phase {z['phase_deg']:.4g} deg")

"""``suspbench network show``: a netlist, its Z(s) unreduced and reduced, degree, mechanical equivalents."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer

from suspbench.cli.common import app, print_json, user_errors
from suspbench.errors import UserError
from suspbench.physics import library
from suspbench.physics.netlist import Netlist, parse_netlist, rational_impedance
from suspbench.physics.vehicle import PAPER_VEHICLE

network_app = typer.Typer(help="Inspect electrical networks (netlists).", no_args_is_help=True)
app.add_typer(network_app, name="network")


def _value_parser(text: str, kind: str, path: str) -> float:
    from suspbench.config.quantities import parse_spice_value

    return parse_spice_value(text, kind, path)


def load_network(name_or_file: str, port: tuple[str, str] = ("a", "b")) -> tuple[Netlist, dict[str, float]]:
    """A built-in network (with the paper's Table 2 values as defaults) or a netlist file."""
    if name_or_file in library.NETWORKS:
        nd = library.NETWORKS[name_or_file]
        net = parse_netlist(nd.netlist, nd.port, value_parser=_value_parser)
        return net, dict(library.PAPER_VALUES.get(name_or_file, {}))
    path = Path(name_or_file)
    if not path.is_file():
        raise UserError(
            "NAME", name_or_file, f"a built-in network ({', '.join(library.NETWORKS)}) or a netlist file"
        )
    try:
        net = parse_netlist(path.read_text(), port, value_parser=_value_parser)
    except UserError as err:
        raise err.with_prefix(str(path)) from None
    return net, {}


def parse_sets(sets: list[str], net: Netlist) -> dict[str, float]:
    out = {}
    for item in sets:
        if "=" not in item:
            raise UserError("--set", item, "NAME=VALUE, e.g. R1=2.9k or C1='8 mF'")
        name, text = item.split("=", 1)
        name = name.strip()
        if name not in net.names:
            raise UserError(f"--set {name}", text, f"an element of the netlist ({', '.join(net.names)})")
        out[name] = _value_parser(text.strip().strip("'\""), net.element(name).kind, f"--set {name}")
    return out


def _poly_text(c: np.ndarray) -> str:
    n = len(c) - 1
    terms = []
    for i, x in enumerate(c):
        p = n - i
        if x == 0:
            continue
        terms.append(f"{x:.6g}" + ("" if p == 0 else " s" if p == 1 else f" s^{p}"))
    return " + ".join(terms) if terms else "0"


def mechanical_equivalents(net: Netlist, values: dict[str, float], gain: float) -> list[dict]:
    """Each element as seen through the ball screw: R -> damper K/R, L -> spring K/L, C -> inerter K C."""
    rows = []
    for e in net.elements:
        v = values.get(e.name, e.value)
        if v is None:
            continue
        with np.errstate(divide="ignore"):
            if e.kind == "R":
                rows.append(
                    {"element": e.name, "as": "damper", "value": gain / v if v else np.inf, "unit": "N*s/m"}
                )
            elif e.kind == "L":
                rows.append(
                    {"element": e.name, "as": "spring", "value": gain / v if v else np.inf, "unit": "N/m"}
                )
            else:
                rows.append({"element": e.name, "as": "inerter", "value": gain * v, "unit": "kg"})
    return rows


@network_app.command("show")
@user_errors
def show(
    name: str = typer.Argument(..., help="built-in network (bridge_a ... sp_f) or a netlist file"),
    set_: list[str] = typer.Option([], "--set", help="element value, NAME=VALUE (e.g. R1=2.9k, C1='8 mF')"),
    port: str = typer.Option("a,b", "--port", help="port nodes of a netlist file, comma separated"),
    freq: list[float] = typer.Option([], "--freq", help="frequency in Hz at which to print Z (repeatable)"),
    as_json: bool = typer.Option(False, "--json", help="machine-readable output"),
) -> None:
    """Print a netlist, Z(s) unreduced and reduced with its degree, and its mechanical equivalents."""
    ports = tuple(p.strip() for p in port.split(","))
    if len(ports) != 2:
        raise UserError("--port", port, "two node names separated by a comma, e.g. a,b")
    net, values = load_network(name, ports)  # type: ignore[arg-type]
    values.update(parse_sets(set_, net))
    for e in net.elements:
        if e.value is None and e.name not in values:
            raise UserError(f"{name}: {e.name}", None, f"a value for {e.name} (give --set {e.name}=...)")
    z = rational_impedance(net, values)
    zr = z.reduced()
    scale = zr.den[0] if zr.den[0] != 0 else 1.0
    num_n, den_n = zr.num / scale, zr.den / scale
    freqs = list(freq) or [0.1, 1.0, 10.0]
    s = 2j * np.pi * np.asarray(freqs)
    zf = zr(s)
    gain = PAPER_VEHICLE.motor_gain
    if as_json:
        print_json(
            {
                "impedance": {
                    f"{f:g}": [float(v.real), float(v.imag)] for f, v in zip(freqs, zf, strict=True)
                },
                "degree": zr.degree,
                "numerator": num_n.tolist(),
                "denominator": den_n.tolist(),
                "unreduced": {"numerator": z.num.tolist(), "denominator": z.den.tolist()},
                "mechanical": mechanical_equivalents(net, values, gain),
            }
        )
        return
    typer.echo(f"network {name}  (port {net.port[0]}-{net.port[1]})")
    for e in net.elements:
        v = values.get(e.name, e.value)
        typer.echo(f"  {e.name} {e.n1} {e.n2} {v:.6g}")
    typer.echo(f"Z(s) unreduced: ({_poly_text(z.num)}) / ({_poly_text(z.den)})")
    typer.echo(f"Z(s) reduced:   ({_poly_text(num_n)}) / ({_poly_text(den_n)})")
    typer.echo(f"degree: {zr.degree}")
    typer.echo(f"through the ball screw (K = (2 pi/P)^2 kt ke = {gain:.6g} N*s/m per S):")
    for row in mechanical_equivalents(net, values, gain):
        typer.echo(f"  {row['element']}: {row['as']} {row['value']:.6g} {row['unit']}")
    typer.echo("Z at:")
    for f, v in zip(freqs, zf, strict=True):
        typer.echo(f"  {f:g} Hz: |Z| = {abs(v):.6g} ohm, phase {np.degrees(np.angle(v)):.4g} deg")

"""Electrical networks as a user sees them: ``suspbench network show`` and the report's network facts.

:func:`load_network` reads a built-in network or a netlist file; :func:`network_info` gives its Z(s)
unreduced and reduced, its degree, its impedance at given frequencies and :func:`mechanical_equivalents`,
each element as seen through the ball screw.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from suspbench.config.quantities import parse_spice_value as value_parser  # 2.9k, 8m or 8 mF
from suspbench.errors import NetlistError, UsageError
from suspbench.paper import PAPER_VALUES
from suspbench.physics import library
from suspbench.physics.netlist import Netlist, parse_netlist, rational_impedance

#: What an element is through the ball screw (gain K = (2 pi / lead)^2 kt ke, N*s/m per siemens).
MECHANICAL_ROLES: dict[str, tuple[str, str]] = {
    "R": ("damper", "N*s/m"),
    "L": ("spring", "N/m"),
    "C": ("inerter", "kg"),
}


def load_network(name_or_file: str, port: tuple[str, str] = ("a", "b")) -> tuple[Netlist, dict[str, float]]:
    """A built-in network (with the paper's Table 2 values as defaults), a netlist file, or a YAML file
    holding the ``{netlist, port}`` mapping of a config's ``suspension.network``."""
    if name_or_file in library.NETWORKS:
        nd = library.NETWORKS[name_or_file]
        net = parse_netlist(nd.netlist, nd.port, value_parser=value_parser)
        return net, dict(PAPER_VALUES.get(name_or_file, {}))
    path = Path(name_or_file)
    if not path.is_file():
        raise UsageError(
            "NAME", name_or_file, f"a built-in network ({', '.join(library.NETWORKS)}) or a netlist file"
        )
    text = path.read_text()
    if path.suffix.lower() in (".yaml", ".yml"):  # the {netlist, port} mapping of suspension.network
        text, port = _netlist_mapping(text, str(path))
    try:
        net = parse_netlist(text, port, value_parser=value_parser)
    except NetlistError as err:
        raise err.with_prefix(str(path)) from None
    return net, {}


def _netlist_mapping(text: str, source: str) -> tuple[str, tuple[str, str]]:
    """``netlist`` and ``port`` of a YAML file written like a config's ``suspension.network`` mapping."""
    from pydantic import ValidationError

    from suspbench.config.loader import format_validation_error, read_yaml
    from suspbench.config.schema import NetworkNetlist

    data = read_yaml(text, source)
    if not isinstance(data, dict):
        raise UsageError(source, data, "a YAML mapping {netlist: ..., port: [a, b]} like suspension.network")
    try:
        spec = NetworkNetlist.model_validate(data)
    except ValidationError as exc:
        raise format_validation_error(exc, source) from None
    return spec.netlist, tuple(spec.port)


def parse_element_sets(sets: Sequence[str], net: Netlist) -> dict[str, float]:
    """``NAME=VALUE`` items (``R1=2.9k``, ``C1='8 mF'``) -> element values in SI."""
    out = {}
    for item in sets:
        if "=" not in item:
            raise UsageError("--set", item, "NAME=VALUE, e.g. R1=2.9k or C1='8 mF'")
        name, text = item.split("=", 1)
        name = name.strip()
        if name not in net.names:
            raise UsageError(f"--set {name}", text, f"an element of the netlist ({', '.join(net.names)})")
        out[name] = value_parser(text.strip().strip("'\""), net.element(name).kind, f"--set {name}")
    return out


def poly_text(c: np.ndarray) -> str:
    """Polynomial coefficients (highest power first) as ``a s^2 + b s + c``."""
    n = len(c) - 1
    terms = []
    for i, x in enumerate(c):
        p = n - i
        if x == 0:
            continue
        terms.append(f"{x:.6g}" + ("" if p == 0 else " s" if p == 1 else f" s^{p}"))
    return " + ".join(terms) if terms else "0"


def mechanical_equivalents(net: Netlist, values: Mapping[str, float], gain: float) -> list[dict]:
    """Each element through the ball screw: R -> damper K/R, L -> spring K/L, C -> inerter K C.

    Examples
    --------
    >>> net = parse_netlist("R1 a b 2000\\nC1 a b 8m")
    >>> rows = mechanical_equivalents(net, {}, 1000.0)
    >>> [(r["element"], r["as"], round(r["value"], 6), r["unit"]) for r in rows]
    [('R1', 'damper', 0.5, 'N*s/m'), ('C1', 'inerter', 8.0, 'kg')]
    """
    rows = []
    for e in net.elements:
        v = values.get(e.name, e.value)
        if v is None or e.kind not in MECHANICAL_ROLES:
            continue
        role, unit = MECHANICAL_ROLES[e.kind]
        value = gain * v if e.kind == "C" else (gain / v if v else np.inf)
        rows.append({"element": e.name, "as": role, "value": float(value), "unit": unit})
    return rows


def network_info(net: Netlist, values: Mapping[str, float], freqs: Sequence[float], gain: float) -> dict:
    """Z(s) unreduced and reduced (monic denominator), degree, Z at ``freqs`` (Hz), mechanical equivalents.

    ``impedance`` maps each frequency to ``{"re", "im", "abs", "phase_deg"}`` of Z in ohm.
    """
    z = rational_impedance(net, dict(values))
    zr = z.reduced()
    scale = zr.den[0] if zr.den[0] != 0 else 1.0
    zf = zr(2j * np.pi * np.asarray(freqs, dtype=float))
    return {
        "impedance": {
            f"{f:g}": {
                "re": float(v.real),
                "im": float(v.imag),
                "abs": float(abs(v)),
                "phase_deg": float(np.degrees(np.angle(v))),
            }
            for f, v in zip(freqs, zf, strict=True)
        },
        "impedance_unit": "ohm",
        "degree": zr.degree,
        "numerator": (zr.num / scale).tolist(),
        "denominator": (zr.den / scale).tolist(),
        "unreduced": {"numerator": z.num.tolist(), "denominator": z.den.tolist()},
        "mechanical": mechanical_equivalents(net, values, gain),
    }

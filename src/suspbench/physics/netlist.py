"""Netlists of two-terminal elements, electrical or mechanical, solved by nodal analysis.

One solver serves both domains (force-current analogy: force <-> current, velocity <-> voltage):

========  ==========  =======================  ======================
domain    letter      element                  admittance y(s)
========  ==========  =======================  ======================
electric  R           resistor  [ohm]          1 / R
electric  L           inductor  [H]            1 / (s L)
electric  C           capacitor [F]            s C
mech      k           spring    [N/m]          k / s
mech      c           damper    [N s/m]        c
mech      b           inerter   [kg]           b s
mech      m           mechatronic element      supplied by the caller (ball screw + motor + network)
========  ==========  =======================  ======================

Method. The driving-point admittance of a port (a, b) is, by Kirchhoff's matrix-tree theorem,
``Y = T(G) / T(G/ab)``: the weighted sum over spanning trees of the graph divided by the sum over
spanning trees of the graph with a and b merged (= two-forests separating a from b). Each element
admittance is a ratio of polynomials ``n_k(s)/d_k(s)``; multiplying through by ``prod_k d_k`` gives the
*cleared* form

    T~(G) = sum_T  prod_{k in T} n_k  prod_{k not in T} d_k ,

a polynomial in s. Y = T~(G) / T~(G/ab) exactly. Shorts (R = 0, L = 0: d_k = 0) and opens (C = 0:
n_k = 0) are then exact, with no epsilon. Only when both sums vanish identically (a loop of shorts, or
a node isolated by opens) is the network rebuilt with the shorts merged and the opens removed.

Everything is vectorised over a batch of parameter sets: polynomial coefficients are arrays of shape
(batch, degree + 1), highest power first (numpy.polyval order), and evaluation at F complex
frequencies gives (batch, F).

``impedance_nodal`` is an independent second method (a dense nodal-admittance solve per frequency),
used by the tests to cross-check the tree formula.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from suspbench.errors import NetlistError
from suspbench.lazy import LazyModule

ELECTRICAL_KINDS = ("R", "L", "C")
MECHANICAL_KINDS = ("k", "c", "b", "m")
UNITS = {"R": "ohm", "L": "H", "C": "F", "k": "N/m", "c": "N*s/m", "b": "kg", "m": ""}


@dataclass(frozen=True)
class Element:
    name: str
    kind: str  # one of ELECTRICAL_KINDS or MECHANICAL_KINDS
    n1: str
    n2: str
    value: float | None = None


# --------------------------------------------------------------------------- values

_SPICE_SUFFIX = {
    "meg": 1e6,
    "f": 1e-15,
    "p": 1e-12,
    "n": 1e-9,
    "u": 1e-6,
    "µ": 1e-6,
    "m": 1e-3,
    "k": 1e3,
    "g": 1e9,
    "t": 1e12,
}
_SPICE_RE = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)(meg|[fpnuµmkgt])?([a-zΩ]*)$", re.I)


def parse_spice_number(text: str) -> float:
    """Parse a SPICE value: ``2.9k``, ``8m``, ``18.8m``, ``1meg``, ``10u``, ``3.3e-3``.

    Trailing unit letters after the suffix are ignored as SPICE does (``8mF`` = 8e-3). Raises
    ValueError on anything else.
    """
    t = text.strip().replace(" ", "")
    m = _SPICE_RE.match(t)
    if not m:
        raise ValueError(text)
    number, suffix, _unit = m.groups()
    scale = _SPICE_SUFFIX[suffix.lower()] if suffix else 1.0
    return float(number) * scale


ValueParser = Callable[[str, str, str], float]  # (text, kind letter, path) -> SI float


def _default_value_parser(text: str, kind: str, path: str) -> float:
    try:
        return parse_spice_number(text)
    except ValueError:
        expected = f"a number with an optional SPICE suffix for {kind} (e.g. 8m, 2.9k)"
        raise NetlistError(path, text, expected) from None


# --------------------------------------------------------------------------- netlist


@dataclass(frozen=True)
class Netlist:
    """A parsed, validated netlist with a port. Element order is the text order."""

    elements: tuple[Element, ...]
    port: tuple[str, str] = ("a", "b")
    domain: str = "electrical"
    text: str = field(default="", compare=False)

    @cached_property
    def names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.elements)

    @property
    def nodes(self) -> tuple[str, ...]:
        seen: dict[str, None] = {self.port[0]: None, self.port[1]: None}
        for e in self.elements:
            seen.setdefault(e.n1, None)
            seen.setdefault(e.n2, None)
        return tuple(seen)

    def element(self, name: str) -> Element:
        for e in self.elements:
            if e.name == name:
                return e
        raise KeyError(name)

    def with_values(self, values: Mapping[str, float]) -> Netlist:
        """A copy with element values set or overridden by name (unknown names are an error)."""
        unknown = set(values) - set(self.names)
        if unknown:
            name = sorted(unknown)[0]
            raise NetlistError(name, values[name], f"an element of this netlist ({', '.join(self.names)})")
        els = tuple(
            Element(e.name, e.kind, e.n1, e.n2, float(values[e.name])) if e.name in values else e
            for e in self.elements
        )
        return Netlist(els, self.port, self.domain, self.text)

    def to_text(self) -> str:
        lines = []
        for e in self.elements:
            v = "" if e.value is None else f" {e.value:.6g}"
            lines.append(f"{e.name} {e.n1} {e.n2}{v}")
        return "\n".join(lines)

    @cached_property
    def topology(self) -> _Topology:
        return _Topology.build(self)


def element_items(text: str) -> list[tuple[str, str]]:
    """The element items of netlist text as ``(where, item)``, comments and blanks left out.

    Items are separated by newlines and by ``;``; a line whose first non-blank character is ``*`` or
    ``#`` is a comment. ``where`` is ``line N``, or ``line N item K`` on a line holding several items.

    >>> element_items("* rc\\nR1 a c; C1 c b;\\n\\nL1 a b")
    [('line 2 item 1', 'R1 a c'), ('line 2 item 2', 'C1 c b'), ('line 4', 'L1 a b')]
    """
    out: list[tuple[str, str]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line[0] in "*#":
            continue
        items = [item.strip() for item in line.split(";")]
        several = sum(1 for item in items if item) > 1
        for k, item in enumerate((i for i in items if i), start=1):
            out.append((f"line {lineno} item {k}" if several else f"line {lineno}", item))
    return out


def parse_netlist(
    text: str,
    port: tuple[str, str] | list[str] = ("a", "b"),
    domain: str = "electrical",
    value_parser: ValueParser | None = None,
) -> Netlist:
    """Parse SPICE-style element lines ``NAME NODE1 NODE2 [VALUE]``.

    Parameters
    ----------
    text : str
        One element a line, or several on one line separated by ``;`` (``"R1 a b 1k; L1 a b 20m"`` is
        the same netlist as the two lines). Electrical names start with R, L or C (case-insensitive);
        mechanical names with k, c, b or m. A comment is a whole line whose first non-blank character is
        ``*`` or ``#`` (a ``;`` inside it separates nothing); blank lines and empty ``;`` items are skipped.
    port : pair of str
        The two terminal nodes (default ``("a", "b")``).
    domain : {"electrical", "mechanical"}
        Which element letters are allowed.
    value_parser : callable, optional
        ``value_parser(text, kind, path) -> float`` (SI). VALUE may hold spaces ("8 mF") when it
        understands units; the default takes SPICE suffixes (``8m``, ``2.9k``, ``1meg``).

    Returns
    -------
    Netlist
        Elements in text order; a missing VALUE is ``None`` (to be given at evaluation).

    Raises
    ------
    NetlistError
        Unknown element letter, duplicate name, element shorted on itself, dangling node, port node
        absent, port not connected, a value that is negative or not a number (one line: where, what,
        what was expected).

    Examples
    --------
    >>> net = parse_netlist("* a series RC\\nR1 a x 2.9k; C1 x b 8m")
    >>> net.names, net.nodes, net.element("C1").value
    (('R1', 'C1'), ('a', 'b', 'x'), 0.008)
    >>> parse_netlist("R1 a b\\nQ1 a b")
    Traceback (most recent call last):
    ...
    suspbench.errors.NetlistError: line 2: got 'Q1', expected an element name starting with one of R, L, C
    """
    if domain not in ("electrical", "mechanical"):
        raise NetlistError("domain", domain, "'electrical' or 'mechanical'")
    if not isinstance(text, str):
        raise NetlistError("", text, "netlist text: element lines 'NAME NODE1 NODE2 [VALUE]'")
    kinds = ELECTRICAL_KINDS if domain == "electrical" else MECHANICAL_KINDS
    parse_value = value_parser or _default_value_parser
    port_t = tuple(str(p) for p in port)
    if len(port_t) != 2 or port_t[0] == port_t[1]:
        raise NetlistError("port", list(port), "two different node names")
    elements: list[Element] = []
    seen: set[str] = set()
    for path, line in element_items(text):
        parts = line.split()
        if len(parts) < 3:
            raise NetlistError(path, line, "'NAME NODE1 NODE2 [VALUE]'")
        name, n1, n2 = parts[0], parts[1], parts[2]
        letter = name[0]
        kind = next((k for k in kinds if k.lower() == letter.lower()), None)
        if kind is None:
            raise NetlistError(path, name, f"an element name starting with one of {', '.join(kinds)}")
        if name in seen:
            raise NetlistError(path, name, "a unique element name")
        if n1 == n2:
            raise NetlistError(path, line, "two different nodes")
        value: float | None = None
        if len(parts) > 3:
            value = parse_value(" ".join(parts[3:]), kind, f"{path} ({name})")
            if not math.isfinite(value) or value < 0:
                raise NetlistError(f"{path} ({name})", parts[3], "a finite value >= 0")
        seen.add(name)
        elements.append(Element(name, kind, n1, n2, value))
    if not elements:
        raise NetlistError("", text.strip()[:40], "at least one element line 'NAME NODE1 NODE2 [VALUE]'")
    degree: dict[str, int] = {}
    for e in elements:
        degree[e.n1] = degree.get(e.n1, 0) + 1
        degree[e.n2] = degree.get(e.n2, 0) + 1
    for p in port_t:
        if p not in degree:
            raise NetlistError("port", p, f"a node of the netlist ({', '.join(sorted(degree))})")
    for node, deg in degree.items():
        if deg < 2 and node not in port_t:
            lineno = next(i for i, e in enumerate(elements) if node in (e.n1, e.n2))
            raise NetlistError(
                f"element {elements[lineno].name}",
                node,
                "no dangling node: every internal node joins 2+ elements",
            )
    net = Netlist(tuple(elements), port_t, domain, text)
    if not net.topology.connected:
        raise NetlistError("port", list(port_t), "port nodes connected through the network")
    return net


# --------------------------------------------------------------------------- topology


@dataclass(frozen=True)
class _Topology:
    """Spanning trees of G and of G/ab, as boolean element masks (n_trees, n_elements)."""

    nodes: tuple[str, ...]
    trees: np.ndarray
    forests: np.ndarray
    connected: bool

    @staticmethod
    def build(net: Netlist) -> _Topology:
        nodes = net.nodes
        edges = [(e.n1, e.n2) for e in net.elements]
        trees = _spanning_trees(nodes, edges)
        a, b = net.port
        merged = {n: (a if n == b else n) for n in nodes}
        m_nodes = tuple(dict.fromkeys(merged[n] for n in nodes))
        m_edges = [(merged[u], merged[v]) for u, v in edges]
        forests = _spanning_trees(m_nodes, m_edges)
        # a and b connected <=> some spanning forest of the a/b component exists; we require full connectivity
        return _Topology(nodes, trees, forests, connected=len(trees) > 0)


def _find(parent, x):
    """Union-find root (parent is a list or dict)."""
    while parent[x] != x:
        x = parent[x]
    return x


def _spanning_trees(nodes: tuple[str, ...], edges: list[tuple[str, str]]) -> np.ndarray:
    n, m = len(nodes), len(edges)
    idx = {v: i for i, v in enumerate(nodes)}
    masks = []
    if n == 1:
        return np.zeros((1, m), dtype=bool)
    for combo in itertools.combinations(range(m), n - 1):
        parent = list(range(n))
        ok = True
        for k in combo:
            u, v = idx[edges[k][0]], idx[edges[k][1]]
            if u == v:  # self-loop after merging
                ok = False
                break
            ru, rv = _find(parent, u), _find(parent, v)
            if ru == rv:
                ok = False
                break
            parent[ru] = rv
        if ok:
            mask = np.zeros(m, dtype=bool)
            mask[list(combo)] = True
            masks.append(mask)
    return np.array(masks, dtype=bool).reshape(len(masks), m)


# --------------------------------------------------------------------------- batched polynomials


def polymul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Batched polynomial product: (B, p) x (B, q) -> (B, p + q - 1), highest power first."""
    a = np.atleast_2d(a)
    b = np.atleast_2d(b)
    if a.dtype == np.float64 and b.dtype == np.float64 and a.ndim == 2 and b.ndim == 2:
        if a.shape[0] == b.shape[0] or a.shape[0] == 1 or b.shape[0] == 1:
            return _prk.polymul(a, b)  # compiled: the same products, added in the same order
    bsz = max(a.shape[0], b.shape[0])
    out = np.zeros((bsz, a.shape[1] + b.shape[1] - 1), dtype=np.result_type(a, b))
    for j in range(b.shape[1]):
        out[:, j : j + a.shape[1]] += a * b[:, j : j + 1]
    return out


#: The compiled loops (numba), imported on first use.
_prk = LazyModule("suspbench.physics.pr_kernel", globals(), "_prk")


def polyadd(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Batched polynomial sum, aligning the lowest powers."""
    a = np.atleast_2d(a)
    b = np.atleast_2d(b)
    if a.shape[1] < b.shape[1]:
        a, b = b, a
    out = np.array(np.broadcast_to(a, (max(a.shape[0], b.shape[0]), a.shape[1])), dtype=np.result_type(a, b))
    out[:, a.shape[1] - b.shape[1] :] += b
    return out


def polyval(c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Batched Horner: coefficients (B, p), points (F,) or per row (B, F) -> (B, F)."""
    c = np.atleast_2d(c)
    shape = np.broadcast_shapes((c.shape[0], 1), s.shape if s.ndim == 2 else (1, s.shape[0]))
    out = np.broadcast_to(c[:, :1], shape).astype(np.result_type(c, s))
    for j in range(1, c.shape[1]):
        out = out * s + c[:, j : j + 1]
    return out


def _is_zero(c: np.ndarray) -> np.ndarray:
    return ~np.any(c != 0, axis=1)


PolyPair = tuple[np.ndarray, np.ndarray]  # (num (B,p), den (B,q))


def element_polys(kind: str, value: np.ndarray) -> PolyPair:
    """Admittance of one element as (num, den) coefficient arrays over the batch."""
    v = np.asarray(value, dtype=float).reshape(-1, 1)
    one = np.ones_like(v)
    zero = np.zeros_like(v)
    if kind in ("R", "c"):
        # R: y = 1/R ; c: y = c
        return (one, v) if kind == "R" else (v, one)
    if kind == "L":
        return one, np.hstack([v, zero])  # 1 / (L s)
    if kind in ("C", "b"):
        return np.hstack([v, zero]), one  # C s
    if kind == "k":
        return v, np.hstack([one, zero])  # k / s
    raise ValueError(f"element kind {kind!r} has no intrinsic admittance")


# --------------------------------------------------------------------------- the solver


def _values_for(net: Netlist, values: Mapping[str, object] | None, skip: set[str]) -> dict[str, np.ndarray]:
    vals = {}
    values = values or {}
    for e in net.elements:
        if e.name in skip:
            continue
        v = values.get(e.name, e.value)
        if v is None:
            raise NetlistError(e.name, None, f"a value for element {e.name} ({UNITS[e.kind]})")
        vals[e.name] = np.asarray(v, dtype=float).reshape(-1)
    if vals:
        cat = np.concatenate(list(vals.values()))
        if not (np.isfinite(cat) & (cat >= 0.0)).all():
            for name, arr in vals.items():
                wrong = ~np.isfinite(arr) | (arr < 0)
                if wrong.any():
                    raise NetlistError(name, float(arr[wrong][0]), "a finite value >= 0")
    return vals


def admittance_polys(
    net: Netlist,
    values: Mapping[str, object] | None = None,
    extra: Mapping[str, PolyPair] | None = None,
) -> PolyPair:
    """Driving-point admittance Y(s) = num/den as batched polynomial coefficients (cleared form).

    Parameters
    ----------
    net : Netlist
    values : mapping of str to float or array of shape (B,), optional
        Element values in SI, overriding the netlist's own; a (B,) array gives a batch.
    extra : mapping of str to (num, den), optional
        Coefficient arrays (B, p) for elements without an intrinsic admittance (kind ``m``).

    Returns
    -------
    num, den : ndarray of shape (B, p) and (B, q)
        Coefficients, highest power first (``numpy.polyval`` order). The unreduced cleared form of the
        matrix-tree formula (see the module docstring): exact for elements at 0 (shorts and opens).

    Examples
    --------
    R || C: Y = 1/R + s C = (R C s + 1) / R.

    >>> num, den = admittance_polys(parse_netlist("R1 a b\\nC1 a b"), {"R1": 2.0, "C1": 0.5})
    >>> num.tolist(), den.tolist()
    ([[1.0, 1.0]], [[2.0]])
    """
    extra = dict(extra or {})
    vals = _values_for(net, values, skip=set(extra))
    zeros = _zero_elements(net, vals, extra)
    if zeros is not None:
        return _reduced_polys(net, vals, extra, zeros)
    polys = None
    if len(extra) <= 1 and all(e.kind in _MONOMIAL or e.name in extra for e in net.elements):
        num, den = _monomial_polys(net, vals, extra)
    else:
        polys = _element_pairs(net, vals, extra)
        num, den = _tree_sum(net.topology.trees, polys), _tree_sum(net.topology.forests, polys)
    bad = _is_zero(num) & _is_zero(den)
    if np.any(bad):
        polys = polys if polys is not None else _element_pairs(net, vals, extra)
        num, den = _repair_degenerate(net, polys, num, den, np.flatnonzero(bad))
    return num, den


#: Element kinds that are a short at value 0 (y = 1/R, 1/(s L)) and an open at value 0 (y = s C, c, b s,
#: k / s).
_SHORT_AT_ZERO = frozenset("RL")
_OPEN_AT_ZERO = frozenset("Ccbk")


def _zero_elements(net: Netlist, vals: Mapping[str, np.ndarray], extra: Mapping[str, PolyPair]):
    """(B, E) int codes (0 none, 1 short, 2 open) of the elements that are exactly a short or an open in
    each member (an element at 0; an ``extra`` admittance with an identically zero den or num), or None
    when no member has one."""
    cols = []
    bsz = 1
    for e in net.elements:
        if e.name in extra:
            n, d = (np.atleast_2d(x) for x in extra[e.name])
            short = ~np.any(d != 0, axis=1)
            code = np.where(short, 1, np.where(~np.any(n != 0, axis=1), 2, 0))
        else:
            v = vals[e.name]
            at0 = v == 0.0
            code = np.where(at0, 1 if e.kind in _SHORT_AT_ZERO else 2 if e.kind in _OPEN_AT_ZERO else 0, 0)
        cols.append(code)
        bsz = max(bsz, code.shape[0])
    if not any(np.any(c) for c in cols):
        return None
    return np.stack([np.broadcast_to(c, (bsz,)) for c in cols], axis=1)


def _port_paths(net: Netlist, keep: list[int], parent: dict[str, str]) -> set[int]:
    """The elements among ``keep`` (indices, nodes merged by ``parent``) that lie on a simple path
    between the port's two nodes: the only ones that carry the port's current."""
    find = lambda x: _find(parent, x)  # noqa: E731
    a, b = find(net.port[0]), find(net.port[1])
    adj: dict[str, list[tuple[int, str]]] = {}
    for k in keep:
        u, v = find(net.elements[k].n1), find(net.elements[k].n2)
        if u != v:
            adj.setdefault(u, []).append((k, v))
            adj.setdefault(v, []).append((k, u))
    used: set[int] = set()

    def walk(node: str, seen: set[str], path: list[int]) -> None:
        if node == b:
            used.update(path)
            return
        for k, nxt in adj.get(node, ()):
            if nxt not in seen:
                seen.add(nxt)
                path.append(k)
                walk(nxt, seen, path)
                path.pop()
                seen.discard(nxt)

    walk(a, {a}, [])
    return used


def _reduced_netlist(net: Netlist, code: np.ndarray):
    """The network with the shorts (code 1) merged, the opens (code 2) removed and only the elements on
    a path between the port's nodes kept; "short" or "open" where the port itself is. Memoised per
    pattern on the netlist (with its topology and monomial sums)."""
    memo = net.__dict__.setdefault("_reduced_memo", {})
    key = code.tobytes()
    if key in memo:
        return memo[key]
    parent = {n: n for n in net.nodes}
    keep = []
    for k, e in enumerate(net.elements):
        if code[k] == 1:
            parent[_find(parent, e.n1)] = _find(parent, e.n2)
        elif code[k] == 0:
            keep.append(k)
    a, b = _find(parent, net.port[0]), _find(parent, net.port[1])
    if a == b:
        out = "short"
    else:
        on_path = sorted(_port_paths(net, keep, parent))
        if not on_path:
            out = "open"
        else:
            els = tuple(
                Element(
                    net.elements[k].name,
                    net.elements[k].kind,
                    _find(parent, net.elements[k].n1),
                    _find(parent, net.elements[k].n2),
                    net.elements[k].value,
                )
                for k in on_path
            )
            out = Netlist(els, (a, b), net.domain)
    memo[key] = out
    return out


def _reduced_polys(net: Netlist, vals, extra, zeros: np.ndarray) -> PolyPair:
    """:func:`admittance_polys` of a batch in which some members have exact shorts or opens: each such
    member is solved on its reduced network (shorts merged, opens removed, and only the elements on a
    path between the port's nodes kept). Its polynomials are then the limit with no cancelled factor
    left over: a part of the network that the port does not see (a loop left hanging from one node by a
    short) would otherwise stay as a common factor of num and den, an exactly cancelled mode."""
    bsz = zeros.shape[0]
    rows_of: dict[bytes, list[int]] = {}
    for i in range(bsz):
        rows_of.setdefault(zeros[i].tobytes(), []).append(i)
    parts = []
    for rows in rows_of.values():
        idx = np.array(rows)
        code = zeros[rows[0]]
        sub_vals = {k: (v[idx] if v.shape[0] > 1 else v) for k, v in vals.items()}
        sub_extra = {
            k: tuple(
                np.atleast_2d(x)[idx] if np.atleast_2d(x).shape[0] > 1 else np.atleast_2d(x) for x in pair
            )
            for k, pair in extra.items()
        }
        if not code.any():
            num, den = admittance_polys(net, sub_vals, sub_extra)
        else:
            reduced = _reduced_netlist(net, code)
            if reduced == "short":  # the port is shorted: Y infinite
                num, den = np.ones((1, 1)), np.zeros((1, 1))
            elif reduced == "open":  # the port is open: Y = 0
                num, den = np.zeros((1, 1)), np.ones((1, 1))
            else:
                names = set(reduced.names)
                num, den = admittance_polys(
                    reduced,
                    {k: v for k, v in sub_vals.items() if k in names},
                    {k: v for k, v in sub_extra.items() if k in names},
                )
        parts.append((idx, np.atleast_2d(num), np.atleast_2d(den)))
    wn = max(p[1].shape[1] for p in parts)
    wd = max(p[2].shape[1] for p in parts)
    num = np.zeros((bsz, wn))
    den = np.zeros((bsz, wd))
    for idx, n, d in parts:
        num[idx, wn - n.shape[1] :] = n
        den[idx, wd - d.shape[1] :] = d
    return num, den


def _element_pairs(
    net: Netlist, vals: Mapping[str, np.ndarray], extra: Mapping[str, PolyPair]
) -> list[PolyPair]:
    """Each element's admittance (num, den), broadcast to one batch size."""
    polys: list[PolyPair] = []
    for e in net.elements:
        if e.name in extra:
            n, d = extra[e.name]
            polys.append((np.atleast_2d(n), np.atleast_2d(d)))
        elif e.kind == "m":
            raise NetlistError(e.name, None, "a mechatronic element with a network attached")
        else:
            polys.append(element_polys(e.kind, vals[e.name]))
    bsz = max(p[0].shape[0] for p in polys)
    return [(np.broadcast_to(n, (bsz, n.shape[1])), np.broadcast_to(d, (bsz, d.shape[1]))) for n, d in polys]


#: Element kinds whose admittance num and den are monomials: kind -> ((num has v, num degree),
#: (den has v, den degree)), as in :func:`element_polys`.
_MONOMIAL: dict[str, tuple[tuple[bool, int], tuple[bool, int]]] = {
    "R": ((False, 0), (True, 0)),
    "c": ((True, 0), (False, 0)),
    "L": ((False, 0), (True, 1)),
    "C": ((True, 1), (False, 0)),
    "b": ((True, 1), (False, 0)),
    "k": ((True, 0), (False, 1)),
}


@dataclass(frozen=True)
class _MonomialSum:
    """sum over masks of prod_e (num_e if inside else den_e) for monomial elements, precomputed.

    Each term is a product of element values (``uses`` (T, E)) times s^power; ``scatter`` (T, W) adds
    the terms into the coefficients (highest power first), W = max power + 1 as in :func:`_tree_sum`.
    """

    uses: np.ndarray
    scatter: np.ndarray

    @staticmethod
    def build(masks: np.ndarray, kinds: tuple[str, ...]) -> _MonomialSum:
        masks = np.asarray(masks, dtype=bool).reshape(len(masks), len(kinds))
        has = np.array([[_MONOMIAL[k][i][0] for k in kinds] for i in (0, 1)], dtype=bool)
        deg = np.array([[_MONOMIAL[k][i][1] for k in kinds] for i in (0, 1)], dtype=int)
        uses = np.where(masks, has[0], has[1])
        power = np.where(masks, deg[0], deg[1]).sum(axis=1)
        width = int(power.max()) + 1 if len(masks) else 1
        scatter = np.zeros((len(masks), width))
        scatter[np.arange(len(masks)), width - 1 - power] = 1.0
        return _MonomialSum(uses, scatter)

    def __call__(self, v: np.ndarray) -> np.ndarray:
        """Coefficients (B, W) for element values ``v`` (B, E)."""
        if not len(self.uses):
            return np.zeros((v.shape[0], 1))
        terms = np.prod(np.where(self.uses[None], v[:, None, :], 1.0), axis=2)
        return terms @ self.scatter


def _monomial_polys(
    net: Netlist, vals: Mapping[str, np.ndarray], extra: Mapping[str, PolyPair] | None = None
) -> PolyPair:
    """The tree sums of :func:`admittance_polys` for a netlist of R, L, C, c, b, k elements and at most one
    element with a polynomial admittance (``extra``, e.g. the mechatronic 'm'): the common cases,
    precomputed (the caller repairs degenerate members).

    With a polynomial element P = n_P/d_P, the tree sum splits into the trees that hold it and those
    that don't: num = A(s) n_P(s) + B(s) d_P(s), A and B monomial sums over the other elements.
    """
    extra = dict(extra or {})
    names = [e.name for e in net.elements]
    poly_at = [j for j, n in enumerate(names) if n in extra]
    cache = net.__dict__.get("_monomial_sums")
    if cache is None or cache[0] != tuple(poly_at):
        topo = net.topology
        kinds = tuple(e.kind for j, e in enumerate(net.elements) if j not in poly_at)
        sums = []
        for masks in (topo.trees, topo.forests):
            masks = np.asarray(masks, dtype=bool).reshape(len(masks), len(names))
            if not poly_at:
                sums.append((_MonomialSum.build(masks, kinds),))
                continue
            j = poly_at[0]
            rest = np.delete(masks, j, axis=1)
            inside = masks[:, j]
            sums.append((_MonomialSum.build(rest[inside], kinds), _MonomialSum.build(rest[~inside], kinds)))
        cache = (tuple(poly_at), sums)
        object.__setattr__(net, "_monomial_sums", cache)  # frozen dataclass: a private memo
    arrs = [vals[n] for j, n in enumerate(names) if j not in poly_at]
    pn = pd = None
    if poly_at:
        pn, pd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in extra[names[poly_at[0]]])
    bsz = max([a.shape[0] for a in arrs] + ([pn.shape[0], pd.shape[0]] if poly_at else []))
    v = np.empty((bsz, len(arrs)))
    for j, a in enumerate(arrs):
        v[:, j] = a
    out = []
    for parts in cache[1]:
        if not poly_at:
            out.append(parts[0](v))
            continue
        terms = [polymul(f(v), p) for f, p in zip(parts, (pn, pd), strict=True) if len(f.uses)]
        width = max(t.shape[1] for t in terms) if terms else 1
        total = np.zeros((bsz, width))
        for t in terms:
            total[:, width - t.shape[1] :] += t
        out.append(total)
    return out[0], out[1]


def _tree_sum(masks: np.ndarray, polys: list[PolyPair]) -> np.ndarray:
    """sum over masks of prod_e (num_e if inside else den_e), vectorised over the masks.

    The same products and sums in the same order as a term-by-term loop (zero padding adds exact
    zeros), so the result is bit-identical; only the Python overhead is gone.
    """
    if len(masks) == 0:  # no tree at all
        bsz = polys[0][0].shape[0]
        return np.zeros((bsz, 1))
    masks = np.asarray(masks, dtype=bool)
    bsz = polys[0][0].shape[0]
    dtype = np.result_type(*[p for pair in polys for p in pair])
    term = None
    lengths = np.zeros(len(masks), dtype=int)
    for k, (n, d) in enumerate(polys):
        width = max(n.shape[1], d.shape[1])
        choice = np.zeros((len(masks), bsz, width), dtype=dtype)
        inside = masks[:, k]
        choice[inside, :, width - n.shape[1] :] = n
        choice[~inside, :, width - d.shape[1] :] = d
        lengths += np.where(inside, n.shape[1], d.shape[1]) - (1 if k else 0)
        if term is None:
            term = choice
        else:  # batched polymul over (masks x batch)
            out = np.zeros((len(masks), bsz, term.shape[2] + width - 1), dtype=dtype)
            for j in range(width):
                out[:, :, j : j + term.shape[2]] += term * choice[:, :, j : j + 1]
            term = out
    keep = int(lengths.max())
    term = term[:, :, term.shape[2] - keep :]
    total = term[0].copy()
    for t in term[1:]:
        total += t
    return total


def _repair_degenerate(
    net: Netlist, polys: list[PolyPair], num: np.ndarray, den: np.ndarray, rows: np.ndarray
) -> PolyPair:
    """Members whose cleared sums vanish identically: merge shorts, drop opens, recompute."""
    nums = [num[i] for i in range(num.shape[0])]
    dens = [den[i] for i in range(den.shape[0])]
    a, b = net.port
    for i in rows:
        parent = {v: v for v in net.nodes}

        def find(x: str, parent=parent) -> str:
            return _find(parent, x)

        keep = []
        for k, e in enumerate(net.elements):
            n, d = polys[k][0][i], polys[k][1][i]
            if not np.any(n != 0):
                continue  # open
            if not np.any(d != 0):
                parent[find(e.n1)] = find(e.n2)  # short: merge
                continue
            keep.append(k)
        ra, rb = find(a), find(b)
        if ra == rb:
            nums[i], dens[i] = np.array([1.0]), np.array([0.0])  # port shorted: Y infinite
            continue
        edges = [(find(net.elements[k].n1), find(net.elements[k].n2)) for k in keep]
        edges_keep = [(k, u, v) for k, (u, v) in zip(keep, edges, strict=True) if u != v]
        # restrict to the component(s) reachable from the port
        comp = {ra, rb}
        grown = True
        while grown:
            grown = False
            for _, u, v in edges_keep:
                if (u in comp) != (v in comp):
                    comp.update((u, v))
                    grown = True
        edges_keep = [(k, u, v) for k, u, v in edges_keep if u in comp]
        if not edges_keep:
            nums[i], dens[i] = np.array([0.0]), np.array([1.0])
            continue
        sub = Netlist(
            tuple(Element(f"x{j}", "R", u, v, 1.0) for j, (_, u, v) in enumerate(edges_keep)),
            (ra, rb),
        )
        topo = sub.topology
        if not topo.connected:
            nums[i], dens[i] = np.array([0.0]), np.array([1.0])  # port open: Y = 0
            continue
        sub_polys = [(polys[k][0][i : i + 1], polys[k][1][i : i + 1]) for k, _, _ in edges_keep]
        nums[i] = _tree_sum(topo.trees, sub_polys)[0]
        dens[i] = _tree_sum(topo.forests, sub_polys)[0]
    width_n = max(len(x) for x in nums)
    width_d = max(len(x) for x in dens)
    num = np.array([np.pad(x, (width_n - len(x), 0)) for x in nums])
    den = np.array([np.pad(x, (width_d - len(x), 0)) for x in dens])
    return num, den


def admittance(net: Netlist, values=None, s=None, extra=None) -> np.ndarray:
    """Driving-point admittance Y(s) at complex points.

    Parameters
    ----------
    net : Netlist
    values : mapping of str to float or array of shape (B,), optional
        Element values in SI (see :func:`admittance_polys`).
    s : array_like of complex, shape (F,)
        Laplace variable, e.g. ``2j * pi * f``.
    extra : mapping, optional
        As in :func:`admittance_polys`.

    Returns
    -------
    ndarray of complex, shape (B, F)
        Y in S (electrical) or N s/m (mechanical). A shorted port gives inf.

    Examples
    --------
    A pure resistor: Y = 1/R at every frequency.

    >>> admittance(parse_netlist("R1 a b 100"), None, [1j, 10j]).tolist()
    [[(0.01+0j), (0.01+0j)]]
    """
    num, den = admittance_polys(net, values, extra)
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    with np.errstate(divide="ignore", invalid="ignore"):
        return polyval(num, s) / polyval(den, s)


def impedance(net: Netlist, values=None, s=None, extra=None) -> np.ndarray:
    """Driving-point impedance Z(s) = 1/Y(s) at complex points.

    Parameters
    ----------
    net, values, s, extra
        As in :func:`admittance`.

    Returns
    -------
    ndarray of complex, shape (B, F)
        Z in ohm (electrical). R = 0 or L = 0 shorts and C = 0 opens are exact: a shorted port gives 0.

    Examples
    --------
    R || C at s = 0 is R, for a batch of two resistances; R1 = 0 shorts the port.

    >>> rc = parse_netlist("R1 a b\\nC1 a b")
    >>> impedance(rc, {"R1": [1.0, 2.0], "C1": 0.5}, [0.0]).real.tolist()
    [[1.0], [2.0]]
    >>> impedance(rc, {"R1": 0.0, "C1": 0.5}, [1j]).tolist()
    [[0j]]
    """
    num, den = admittance_polys(net, values, extra)
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    with np.errstate(divide="ignore", invalid="ignore"):
        return polyval(den, s) / polyval(num, s)


def element_admittance_values(kind: str, value: np.ndarray, s: np.ndarray) -> np.ndarray:
    v = np.asarray(value, dtype=float).reshape(-1, 1)
    with np.errstate(divide="ignore"):
        if kind in ("R",):
            return np.broadcast_to(1.0 / v, (v.shape[0], s.shape[0])).astype(complex)
        if kind == "c":
            return np.broadcast_to(v, (v.shape[0], s.shape[0])).astype(complex)
        if kind == "L":
            return 1.0 / (v * s)
        if kind in ("C", "b"):
            return v * s
        if kind == "k":
            return v / s
    raise ValueError(kind)


def impedance_nodal(net: Netlist, values=None, s=None) -> np.ndarray:
    """Independent check: dense nodal analysis, solving Y_nodal V = I per frequency.

    Only for finite, non-zero element values (no shorts): used to cross-check the tree formula.
    """
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    vals = _values_for(net, values, skip=set())
    bsz = max(v.shape[0] for v in vals.values())
    a, b = net.port
    free = [n for n in net.nodes if n != b]  # b is the reference node
    idx = {n: i for i, n in enumerate(free)}
    ymat = np.zeros((bsz, s.shape[0], len(free), len(free)), dtype=complex)
    for e in net.elements:
        y = np.broadcast_to(element_admittance_values(e.kind, vals[e.name], s), (bsz, s.shape[0]))
        for u, v, sign in ((e.n1, e.n1, 1), (e.n2, e.n2, 1), (e.n1, e.n2, -1), (e.n2, e.n1, -1)):
            if u in idx and v in idx:
                ymat[:, :, idx[u], idx[v]] += sign * y
    rhs = np.zeros((bsz, s.shape[0], len(free), 1), dtype=complex)
    rhs[:, :, idx[a], 0] = 1.0
    volts = np.linalg.solve(ymat, rhs)
    return volts[:, :, idx[a], 0]


# --------------------------------------------------------------------------- rational functions


@dataclass(frozen=True)
class Rational:
    """A rational function num(s)/den(s), coefficients highest power first (1-D)."""

    num: np.ndarray
    den: np.ndarray

    def __call__(self, s):
        s = np.asarray(s, dtype=complex)
        return np.polyval(self.num, s) / np.polyval(self.den, s)

    @property
    def degree(self) -> int:
        """McMillan degree of the (reduced) function: max of numerator and denominator degrees."""
        r = self.reduced()
        return max(len(r.num) - 1, len(r.den) - 1)

    def trimmed(self) -> Rational:
        return Rational(_trim(self.num), _trim(self.den))

    def reduced(self, rtol: float = 1e-6) -> Rational:
        """Cancel common factors (common roots matched to ``rtol`` relative distance)."""
        num, den = _trim(self.num), _trim(self.den)
        if not np.any(num) or not np.any(den):
            return Rational(num if np.any(num) else np.array([0.0]), den if np.any(den) else np.array([0.0]))
        # exact common powers of s
        while num.size > 1 and den.size > 1 and num[-1] == 0 and den[-1] == 0:
            num, den = num[:-1], den[:-1]
        scale = _root_scale(num, den)
        ns, ds = _scaled(num, scale), _scaled(den, scale)
        rn = list(np.roots(ns)) if ns.size > 1 else []
        rd = list(np.roots(ds)) if ds.size > 1 else []
        common = []
        for r in list(rn):
            if not rd:
                break
            dist = [abs(r - q) for q in rd]
            j = int(np.argmin(dist))
            if dist[j] <= rtol * max(abs(r), abs(rd[j]), 1e-300) + 1e-12:
                common.append(0.5 * (r + rd[j]))
                rd.pop(j)
                rn.remove(r)
        if not common:
            return Rational(num, den)
        g = np.real_if_close(np.poly(common), tol=1e6).real
        qn, _ = np.polydiv(ns, g)
        qd, _ = np.polydiv(ds, g)
        return Rational(_unscaled(qn, scale), _unscaled(qd, scale))

    def normalised(self) -> Rational:
        """Scale so that the denominator's leading coefficient is 1."""
        lead = self.den[0]
        return Rational(self.num / lead, self.den / lead)

    def inverse(self) -> Rational:
        return Rational(self.den, self.num)


def _trim(c: np.ndarray) -> np.ndarray:
    c = np.asarray(c, dtype=float).ravel()
    nz = np.flatnonzero(c)
    return c[nz[0] :] if nz.size else np.array([0.0])


def _root_scale(num: np.ndarray, den: np.ndarray) -> float:
    """A frequency scale w0 so that s = w0 * x makes the coefficients comparable."""
    logs = []
    for c in (num, den):
        nz = np.flatnonzero(c)
        if nz.size >= 2:
            hi, lo = nz[0], nz[-1]
            deg_span = lo - hi
            logs.append((math.log10(abs(c[lo])) - math.log10(abs(c[hi]))) / deg_span)
    return 10 ** float(np.mean(logs)) if logs else 1.0


def _scaled(c: np.ndarray, w0: float) -> np.ndarray:
    n = len(c) - 1
    return c * w0 ** np.arange(n, -1, -1.0)


def _unscaled(c: np.ndarray, w0: float) -> np.ndarray:
    n = len(c) - 1
    return np.asarray(c, dtype=float) / w0 ** np.arange(n, -1, -1.0)


def rational_admittance(net: Netlist, values: Mapping[str, float] | None = None, extra=None) -> Rational:
    """Y(s) of one parameter set as an (unreduced) Rational."""
    num, den = admittance_polys(net, values, extra)
    if num.shape[0] != 1:
        raise ValueError("rational_admittance takes one parameter set; use admittance_polys for a batch")
    return Rational(_trim(num[0]), _trim(den[0]))


def rational_impedance(net: Netlist, values: Mapping[str, float] | None = None, extra=None) -> Rational:
    """Z(s) of one parameter set as a rational function.

    Parameters
    ----------
    net : Netlist
    values : mapping of str to float, optional
        One value per element (SI), overriding the netlist's own.
    extra : mapping, optional
        As in :func:`admittance_polys`.

    Returns
    -------
    Rational
        The unreduced cleared form; ``.reduced()`` cancels common factors, ``.degree`` is the McMillan
        degree of the reduced function.

    Examples
    --------
    R || C: Z = R / (R C s + 1), degree 1, Z(0) = R.

    >>> z = rational_impedance(parse_netlist("R1 a b\\nC1 a b"), {"R1": 2.0, "C1": 0.5})
    >>> z.num.tolist(), z.den.tolist(), z.degree, complex(z(0.0))
    ([2.0], [1.0, 1.0], 1, (2+0j))
    """
    return rational_admittance(net, values, extra).inverse()

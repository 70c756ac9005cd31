"""The 7-DOF vehicle of the paper (Eqs. 1-6) and its struts.

Degrees of freedom: body heave z, roll theta, pitch phi, and the four unsprung masses Z_lf, Z_rf,
Z_lr, Z_rr (paper wheels 1, 2, 3, 4). The body attachment point of corner i moves as
``Z_i0 = z + a_i . (theta, phi)`` with lever arms (Eq. 4):

    lf: (-d/2, -l1)   rf: (+d/2, -l1)   lr: (-d/2, +l2)   rr: (+d/2, +l2)

where d is the *track width* (the paper calls it "wheelbase" but uses it as the lateral lever arm of
Eq. 2). A strut force F_i = Y_i(s) (dZ_i - dZ_i0)/dt acts +F on the body and -F on the wheel.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace

import numpy as np

from suspbench.physics import library
from suspbench.physics.metrics import CORNERS
from suspbench.physics.netlist import (
    _MONOMIAL,
    Netlist,
    NetlistError,
    Rational,
    _MonomialSum,
    _trim,
    admittance_polys,
    parse_netlist,
    polyadd,
    polymul,
    polyval,
)
from suspbench.physics.positive_real import PositiveRealFamily

#: numpy's float64 dtype (a column that already is one is used as it is)
_F8 = np.dtype(np.float64)


@dataclass(frozen=True)
class VehicleParams:
    """Vehicle parameters in SI. Defaults: the paper's Table 1 plus Table 5 (lead, motor constants)."""

    ms: float = 1659.0  # sprung mass [kg]
    mu_f: float = 47.5  # unsprung mass per front wheel [kg]
    mu_r: float = 42.5  # unsprung mass per rear wheel [kg]
    kf: float = 25e3  # front spring [N/m]
    kr: float = 22e3  # rear spring [N/m]
    cf: float = 1.8e3  # front damper [N s/m]
    cr: float = 1.5e3  # rear damper [N s/m]
    kt: float = 192e3  # tyre stiffness K_t [N/m]
    l1: float = 1.28  # front axle to CoG [m]
    l2: float = 1.43  # rear axle to CoG [m]
    track: float = 1.62  # track width d [m] (the paper's "wheelbase" d)
    b: float = 308.0  # inertance of the rear inerter [kg]
    Ix: float = 1088.0  # roll inertia [kg m^2]
    Iy: float = 3032.0  # pitch inertia [kg m^2]
    lead: float = 5e-3  # ball-screw lead P [m]
    motor_kt: float = 0.98  # torque constant [N m/A]
    motor_ke: float = 0.98  # voltage constant [V s/rad]
    winding_r: float = 0.0  # motor winding resistance, in series with the network [ohm]
    winding_l: float = 0.0  # motor winding inductance, in series with the network [H]

    @property
    def motor_gain(self) -> float:
        """K = (2 pi / P)^2 kt ke [N s/m per siemens]: force = K * Y_e(s) * relative velocity."""
        return (2.0 * math.pi / self.lead) ** 2 * self.motor_kt * self.motor_ke

    @property
    def wheelbase(self) -> float:
        return self.l1 + self.l2

    def lever(self, corner: str) -> tuple[float, float]:
        """(roll, pitch) lever arms of a corner's attachment point."""
        side = -0.5 * self.track if corner[0] == "l" else 0.5 * self.track
        axle = -self.l1 if corner[1] == "f" else self.l2
        return side, axle

    def unsprung(self, corner: str) -> float:
        return self.mu_f if corner[1] == "f" else self.mu_r


PAPER_VEHICLE = VehicleParams()
VEHICLE_FIELDS = tuple(f.name for f in fields(VehicleParams))


@dataclass(frozen=True)
class StrutModel:
    """A strut: a mechanical layout netlist, its values, and the electrical network of its 'm' elements.

    The layout may instead be a :class:`~suspbench.physics.positive_real.PositiveRealFamily` (level
    ``strut``: the strut admittance itself is tuned), and the network one of level ``network`` (the
    network admittance Y_e is tuned); their parameters are the family's coordinates.
    """

    layout: Netlist | PositiveRealFamily
    values: Mapping[str, float] = field(default_factory=dict)
    network: Netlist | PositiveRealFamily | None = None
    motor_gain: float = PAPER_VEHICLE.motor_gain
    winding_r: float = 0.0
    winding_l: float = 0.0

    @property
    def has_mechatronic(self) -> bool:
        return any(e.kind == "m" for e in self.layout.elements)

    @property
    def family(self) -> PositiveRealFamily | None:
        """The positive-real family tuned in this strut (its layout or its network), else None."""
        if isinstance(self.layout, PositiveRealFamily):
            return self.layout
        if isinstance(self.network, PositiveRealFamily) and self.has_mechatronic:
            return self.network
        return None

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Names of the strut's valued elements: layout elements (not 'm') and network elements (or the
        coordinates of a positive-real family)."""
        if isinstance(self.layout, PositiveRealFamily):
            return self.layout.names
        names = [e.name for e in self.layout.elements if e.kind != "m"]
        if self.network is not None and self.has_mechatronic:
            names += list(self.network.names)
        return tuple(names)

    def network_polys(self, params: Mapping[str, object] | None = None):
        """The network's admittance Y_e(s) = num/den [S] as batched coefficient arrays."""
        _, elec = self._split(params)
        if isinstance(self.network, PositiveRealFamily):
            return self.network.polys(elec)
        return admittance_polys(self.network, elec)

    def _split(self, params: Mapping[str, object] | None):
        merged: dict[str, object] = dict(self.values)
        if params:
            merged.update(params)
        layout_names = set(self.layout.names)
        mech = {k: v for k, v in merged.items() if k in layout_names}
        elec = {}
        if self.network is not None:
            network_names = set(self.network.names)
            elec = {k: v for k, v in merged.items() if k in network_names}
        return mech, elec

    def polys(self, params: Mapping[str, object] | None = None):
        """Strut admittance Y(s) = num/den as batched coefficient arrays (cached when params is None)."""
        if not params:
            cached = self.__dict__.get("_polys_memo")
            if cached is None:
                cached = self._polys(None)
                object.__setattr__(self, "_polys_memo", cached)  # frozen dataclass: a private memo
            return cached
        return self._polys(params)

    def _polys(self, params):
        fast = self._compiled_polys(params)
        return fast if fast is not None else self._general_polys(params)

    def _general_polys(self, params):
        """:meth:`_polys` by the netlist solver (any strut; exact limits at shorts and opens)."""
        mech, _ = self._split(params)
        if isinstance(self.layout, PositiveRealFamily):
            return self.layout.polys(mech)
        extra = {}
        if self.has_mechatronic:
            if self.network is None:
                raise NetlistError("suspension.network", None, "a network for the mechatronic element(s) 'm'")
            ny, dy = self.network_polys(params)  # Y_e = ny/dy  =>  Z_e = dy/ny
            # Y_m = K / (Z_e + R_w + s L_w) = K ny / (dy + (R_w + s L_w) ny)
            zw = np.array([[self.winding_l, self.winding_r]])
            den = polyadd(dy, polymul(np.broadcast_to(zw, (ny.shape[0], 2)), ny))
            m_poly = _exact_limits(self.motor_gain * ny, den)
            extra = {e.name: m_poly for e in self.layout.elements if e.kind == "m"}
        return admittance_polys(self.layout, mech, extra)

    def _compiled_polys(self, params):
        """:meth:`_polys` by the compiled program (:func:`suspbench.physics.kernel.strut_polys`) for the
        common strut: a netlist layout with one mechatronic element on a netlist network, every value
        finite and > 0. None for any other strut or member (an element at 0, a bad value): the
        general route handles them (exact limits, the one-line errors)."""
        prog = self._program
        if prog is None:
            return None
        values = self.values
        get = params.get if params else values.get
        cols = []
        bsz = 1
        for name in prog["names"]:
            v = get(name)
            if v is None:
                v = values.get(name)
                if v is None:
                    return None
            if isinstance(v, float | int):  # a fixed value: broadcast over the batch below
                cols.append(v)
                continue
            # an optimiser's column (a 1-D float array) as it is, anything else as one
            column = type(v) is np.ndarray and v.ndim == 1 and v.dtype == _F8
            a = v if column else np.asarray(v, float).reshape(-1)
            n = a.shape[0]
            if n != 1:
                if bsz != 1 and bsz != n:
                    return None
                bsz = n
            cols.append(a)
        vals = np.empty((bsz, len(cols)))
        for j, a in enumerate(cols):
            vals[:, j] = a
        from suspbench.physics import kernel

        num, den, valid, degenerate = kernel.strut_polys(
            vals, prog["n_mech"], prog["uses"], prog["power"], prog["widths"], self.motor_gain,
            self.winding_l, self.winding_r, prog["wn"], prog["wd"],
        )  # fmt: skip
        if not valid:
            return None  # the general route gives the one-line error
        # an element at 0 is exact in the cleared form (a short's or an open's factor is 0), except where
        # both sums vanish (a loop of shorts, a node cut off by opens): those members by the general route
        if degenerate.any():
            if params is None:
                return None
            return self._mixed_polys(params, vals, ~degenerate)
        return num, den

    def _mixed_polys(self, params, vals: np.ndarray, positive: np.ndarray):
        """A batch with some members at exact 0: the others by the compiled program, these by the
        general route (reduced networks), assembled with their coefficients aligned."""
        from suspbench.physics import kernel

        prog = self._program
        fast = kernel.strut_polys(
            np.ascontiguousarray(vals[positive]), prog["n_mech"], prog["uses"], prog["power"], prog["widths"],
            self.motor_gain, self.winding_l, self.winding_r, prog["wn"], prog["wd"],
        )[:2]  # fmt: skip
        idx = np.flatnonzero(~positive)
        sub = {
            k: (np.asarray(v, dtype=float).reshape(-1)[idx] if np.size(v) > 1 else v)
            for k, v in params.items()
        }
        slow = self._general_polys(sub)
        out = []
        for f, s in zip(fast, slow, strict=True):
            width = max(f.shape[1], s.shape[1])
            arr = np.zeros((len(positive), width))
            arr[positive, width - f.shape[1] :] = f
            arr[idx, width - s.shape[1] :] = s
            out.append(arr)
        return out[0], out[1]

    @property
    def _program(self):
        """The compiled program's arrays (memoised), or None if this strut is not of its kind."""
        memo = self.__dict__.get("_program_memo", False)
        if memo is not False:
            return memo
        object.__setattr__(self, "_program_memo", None)  # frozen dataclass: a private memo
        lay, net = self.layout, self.network
        if not (isinstance(lay, Netlist) and isinstance(net, Netlist)):
            return None
        m_at = [j for j, e in enumerate(lay.elements) if e.kind == "m"]
        if len(m_at) != 1 or any(e.kind not in _MONOMIAL for e in net.elements):
            return None
        if any(e.kind not in _MONOMIAL for j, e in enumerate(lay.elements) if j != m_at[0]):
            return None
        j = m_at[0]
        kinds = tuple(e.kind for k, e in enumerate(lay.elements) if k != j)
        sums = []
        nk = tuple(e.kind for e in net.elements)
        for masks in (net.topology.trees, net.topology.forests):
            sums.append(_MonomialSum.build(np.asarray(masks, dtype=bool).reshape(len(masks), len(nk)), nk))
        for masks in (lay.topology.trees, lay.topology.forests):
            masks = np.asarray(masks, dtype=bool).reshape(len(masks), len(lay.elements))
            rest = np.delete(masks, j, axis=1)
            inside = masks[:, j]
            sums += [_MonomialSum.build(rest[inside], kinds), _MonomialSum.build(rest[~inside], kinds)]
        t = max(max(len(x.uses) for x in sums), 1)
        e = max(x.uses.shape[1] if x.uses.ndim == 2 else 0 for x in sums)
        uses = np.zeros((6, t, max(e, 1)), dtype=bool)
        power = np.full((6, t), -1, dtype=np.int64)
        widths = np.zeros(6, dtype=np.int64)
        for k, x in enumerate(sums):
            n = len(x.uses)
            width = x.scatter.shape[1]
            widths[k] = width
            if n:
                uses[k, :n, : x.uses.shape[1]] = x.uses
                power[k, :n] = width - 1 - np.argmax(x.scatter, axis=1)
        if np.any(widths == 0) or any(len(x.uses) == 0 for x in sums[:2]):
            return None
        wpn = int(widths[0])
        wpd = max(int(widths[1]), wpn + 1)
        wn = max(int(widths[2]) + wpn, int(widths[3]) + wpd) - 1
        wd = max(int(widths[4]) + wpn, int(widths[5]) + wpd) - 1
        memo = {
            "names": [e.name for k, e in enumerate(lay.elements) if k != j] + list(net.names),
            "n_mech": len(kinds),
            "uses": tuple(
                np.ascontiguousarray(uses[k, : len(x.uses), : len(kinds) if k >= 2 else len(net.elements)])
                for k, x in enumerate(sums)
            ),
            "power": tuple(np.ascontiguousarray(power[k, : len(x.uses)]) for k, x in enumerate(sums)),
            "widths": widths,
            "wn": wn,
            "wd": wd,
        }
        object.__setattr__(self, "_program_memo", memo)
        return memo

    def admittance(self, s: np.ndarray, params: Mapping[str, object] | None = None) -> np.ndarray:
        """Y(s) = force / relative velocity at complex s (F,), shape (B, F)."""
        num, den = self.polys(params)
        with np.errstate(divide="ignore", invalid="ignore"):
            return polyval(num, np.asarray(s, dtype=complex)) / polyval(den, np.asarray(s, dtype=complex))

    def dynamic_stiffness(self, s: np.ndarray, params: Mapping[str, object] | None = None) -> np.ndarray:
        """k(s) = s Y(s): force / relative displacement, shape (B, F)."""
        num, den = self.polys(params)
        s = np.asarray(s, dtype=complex)
        return s * polyval(num, s) / polyval(den, s)

    def rational(self, params: Mapping[str, float] | None = None) -> Rational:
        """Y(s) of one parameter set (unreduced cleared form)."""
        num, den = self.polys(params)
        if num.shape[0] != 1:
            raise ValueError("rational() takes one parameter set")
        return Rational(_trim(num[0]), _trim(den[0]))

    def with_values(self, values: Mapping[str, float]) -> StrutModel:
        merged = dict(self.values)
        merged.update(values)
        return replace(self, values=merged)


def _exact_limits(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The mechatronic element's admittance K / Z_port with its exact limits: a member whose port is
    exactly shorted (den identically 0: Y_m infinite, the element is a rigid link) becomes (1, 0), one
    whose port is exactly open (num identically 0) becomes (0, 1).

    Left as they are, the cleared form keeps the network's polynomial as a common factor of the whole
    strut's numerator and denominator (an exactly cancelled, possibly undamped mode), e.g. the L-C loop
    left when both resistors of ``R1 a c; R2 b c; L1 a d; C1 c d`` are 0."""
    short = ~np.any(den != 0, axis=1)
    opened = ~np.any(num != 0, axis=1) & ~short
    if not (short.any() or opened.any()):
        return num, den
    num, den = num.copy(), den.copy()
    num[short], den[short] = 0.0, 0.0
    num[short, -1] = 1.0
    num[opened], den[opened] = 0.0, 0.0
    den[opened, -1] = 1.0
    return num, den


@dataclass(frozen=True)
class CarModel:
    """A vehicle with one strut per corner (lf rf lr rr)."""

    vehicle: VehicleParams
    struts: Mapping[str, StrutModel]
    #: corners whose struts take the batched ``params`` overrides (the optimised struts)
    tuned: tuple[str, ...] = ("lr", "rr")

    @property
    def symmetric(self) -> bool:
        """Left/right mirror symmetry (same strut on both sides of each axle): enables the fast path."""
        return self.struts["lf"] == self.struts["rf"] and self.struts["lr"] == self.struts["rr"]

    def with_values(self, values: Mapping[str, float]) -> CarModel:
        """A copy whose tuned struts take ``values`` (element name -> SI value)."""
        if not values:
            return self
        new = dict(self.struts)
        done: dict[int, StrutModel] = {}
        for c in self.tuned:
            key = id(self.struts[c])
            if key not in done:
                done[key] = self.struts[c].with_values(values)
            new[c] = done[key]
        return CarModel(self.vehicle, new, self.tuned)

    def replace_strut(self, corners, strut: StrutModel) -> CarModel:
        new = dict(self.struts)
        for c in corners:
            new[c] = strut
        return CarModel(self.vehicle, new, self.tuned)


def layout_netlist(layout: str | Netlist | PositiveRealFamily) -> Netlist | PositiveRealFamily:
    """A built-in layout by name, or a given mechanical Netlist (or positive-real family)."""
    if isinstance(layout, Netlist | PositiveRealFamily):
        return layout
    if layout not in library.LAYOUTS:
        raise NetlistError("suspension.layout", layout, f"one of {', '.join(library.LAYOUTS)} or a netlist")
    return parse_netlist(library.LAYOUTS[layout], port=library.LAYOUT_PORT, domain="mechanical")


def network_netlist(
    network: str | Netlist | PositiveRealFamily | None,
) -> Netlist | PositiveRealFamily | None:
    """A built-in network by name, or a given electrical Netlist (or positive-real family)."""
    if network is None or isinstance(network, Netlist | PositiveRealFamily):
        return network
    if network not in library.NETWORKS:
        raise NetlistError(
            "suspension.network", network, f"one of {', '.join(library.NETWORKS)} or a netlist"
        )
    nd = library.NETWORKS[network]
    return parse_netlist(nd.netlist, port=nd.port)


def _strut(
    vehicle: VehicleParams, layout: Netlist, defaults: Mapping[str, str], values, network
) -> StrutModel:
    vals: dict[str, float] = {}
    for name, attr in defaults.items():
        if name in layout.names:
            vals[name] = getattr(vehicle, attr)
    vals.update(values or {})
    known = set(layout.names) | (set(network.names) if network is not None else set())
    for name in vals:
        if name not in known:
            raise NetlistError(
                f"suspension.values.{name}", vals[name], f"an element name ({', '.join(sorted(known))})"
            )
    if network is not None and set(layout.names) & set(network.names):
        clash = sorted(set(layout.names) & set(network.names))[0]
        raise NetlistError("suspension.values", clash, "element names unique across layout and network")
    return StrutModel(layout, vals, network, vehicle.motor_gain, vehicle.winding_r, vehicle.winding_l)


def build_car(
    vehicle: VehicleParams = PAPER_VEHICLE,
    rear_layout: str | Netlist | PositiveRealFamily = "series",
    network: str | Netlist | PositiveRealFamily | None = "bridge_a",
    values: Mapping[str, float] | None = None,
) -> CarModel:
    """A car with passive front struts (k_f || c_f) and the given rear layout on both rear corners."""
    front = _strut(vehicle, layout_netlist("passive"), library.FRONT_DEFAULTS, {}, None)
    rear_net = layout_netlist(rear_layout)
    net = network_netlist(network) if any(e.kind == "m" for e in rear_net.elements) else None
    rear = _strut(vehicle, rear_net, library.REAR_DEFAULTS, values, net)
    return CarModel(vehicle, {"lf": front, "rf": front, "lr": rear, "rr": rear})


def passive_car(vehicle: VehicleParams = PAPER_VEHICLE) -> CarModel:
    """The paper's passive baseline: k ∥ c at all four corners."""
    return build_car(vehicle, "passive", None, None)


__all__ = [
    "CORNERS",
    "CarModel",
    "PAPER_VEHICLE",
    "StrutModel",
    "VehicleParams",
    "build_car",
    "passive_car",
]

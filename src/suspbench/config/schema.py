"""The experiment config: pydantic v2 models, strict (``extra="forbid"``) at every level.

Every physical value is read through :func:`suspbench.config.quantities.parse_quantity` (bare SI numbers or
strings with units) and stored as an SI float, so ``cfg.model_dump(mode="json")`` is the fully resolved
config (aliases ``class`` and ``zip`` are used on output too).

Sections: ``name``, ``vehicle``, ``suspension``, ``road``, ``pulse``, ``optimise``, ``evaluate``, ``sweep``,
``zip``. Errors raised inside validators are ``PydanticCustomError("suspbench", ...)`` whose context carries
``expected`` (what was expected), and optionally ``subpath`` (a key below the error location) and ``value``;
:mod:`suspbench.config.loader` turns them into one-line :class:`~suspbench.errors.UserError` messages.
"""

from __future__ import annotations

import copy
import difflib
import functools
import hashlib
import re
from typing import Annotated, Any, Literal, NoReturn

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    PrivateAttr,
    Tag,
    WithJsonSchema,
    field_validator,
    model_serializer,
    model_validator,
)
from pydantic_core import PydanticCustomError

from suspbench.config.quantities import (
    EXAMPLES,
    KIND_DIMENSIONS,
    SI_UNITS,
    expected_text,
    parse_quantity,
    parse_spice_value,
)
from suspbench.errors import ConfigError, UserError
from suspbench.paper import PAPER_VALUES
from suspbench.physics import library
from suspbench.physics import metrics as _metric_names
from suspbench.physics.exact import EXACT_EVALUATORS
from suspbench.physics.metrics import METRICS
from suspbench.physics.netlist import Netlist, element_items, parse_netlist
from suspbench.physics.road import PulseSpec
from suspbench.physics.vehicle import PAPER_VEHICLE, VEHICLE_FIELDS

# --------------------------------------------------------------------------- error helpers

_NO_VALUE = object()


def fail(expected: str, *, subpath: str = "", value: Any = _NO_VALUE) -> NoReturn:
    """Raise the error that the loader formats as ``<loc>.<subpath>: got <value>, expected <expected>``."""
    ctx: dict[str, Any] = {"expected": expected, "subpath": subpath}
    if value is not _NO_VALUE:
        ctx["value"] = value
    raise PydanticCustomError("suspbench", "{expected}", ctx)


def _reraise(err: UserError, subpath_prefix: str = "") -> NoReturn:
    sub = ".".join(p for p in (subpath_prefix, err.path) if p)
    fail(err.expected, subpath=sub, value=err.value)


# --------------------------------------------------------------------------- quantity types


def _quantity(
    dimension: str,
    *,
    positive: bool = False,
    nonnegative: bool = True,
    optional: bool = False,
    low: float | None = None,
    high: float | None = None,
    what: str | None = None,
) -> Any:
    """An ``Annotated[float]`` that accepts SI numbers or strings with units of ``dimension``."""

    def check(v: Any) -> float | None:
        if v is None and optional:
            return None
        try:
            si = parse_quantity(v, dimension, "", positive=positive, nonnegative=nonnegative and not positive)
        except UserError as err:
            fail(f"{what}: {err.expected}" if what else err.expected)
        if (low is not None and si < low) or (high is not None and si > high):
            fail(what or f"{expected_text(dimension)} in [{low}, {high}]")
        return si

    unit = SI_UNITS[dimension]
    number: dict[str, Any] = {"type": "number"}
    if positive:
        number["exclusiveMinimum"] = 0
    elif nonnegative:
        number["minimum"] = 0
    if low is not None:
        number["minimum"] = low
    if high is not None:
        number["maximum"] = high
    desc = (what + ": " if what else "") + (
        f"{dimension.replace('_', ' ')}: an SI number"
        + (f" ({unit})" if unit else "")
        + f" or a string with units, e.g. '{EXAMPLES[dimension]}'"
    )
    schema: dict[str, Any] = {"anyOf": [number, {"type": "string"}], "description": desc}
    if optional:
        schema["anyOf"].append({"type": "null"})
    typ: Any = float | None if optional else float
    return Annotated[typ, BeforeValidator(check), WithJsonSchema(schema, mode="validation")]


_INT_MAX = 2**63 - 1  # fits an int64 column


def _integer(minimum: int, *, optional: bool = False, maximum: int = _INT_MAX) -> Any:
    def check(v: Any) -> int | None:
        if v is None and optional:
            return None
        if isinstance(v, bool) or not isinstance(v, int) or not minimum <= v <= maximum:
            rng = f">= {minimum} (below 2**63)" if maximum == _INT_MAX else f"in [{minimum}, {maximum}]"
            fail(f"an integer {rng}" + (" or null" if optional else ""))
        return v

    schema: dict[str, Any] = {"type": "integer", "minimum": minimum, "maximum": maximum}
    if optional:
        schema = {"anyOf": [schema, {"type": "null"}]}
    typ: Any = int | None if optional else int
    return Annotated[typ, BeforeValidator(check), WithJsonSchema(schema, mode="validation")]


class AlsoAccepts:
    """JSON Schema of a field whose before-validator also accepts a shorthand: the field's own schema
    (derived from its type, so it stays right as the model changes) or ``shorthand``.

    ``vehicle: paper`` is ``vehicle: {preset: paper}``: ``Annotated[VehicleConfig, AlsoAccepts(...)]``.
    Every input form a validator accepts beyond the field's type must be declared here or with a
    ``WithJsonSchema`` next to the validator (as :func:`_quantity` does); ``tests/test_config_schema.py``
    checks the schema against everything the loader accepts.
    """

    def __init__(self, shorthand: dict[str, Any]):
        self.shorthand = shorthand

    def __get_pydantic_json_schema__(self, core_schema: Any, handler: Any) -> dict[str, Any]:
        own = handler(core_schema)
        if handler.mode != "validation":
            return own
        return {"anyOf": [own, self.shorthand]}


Length = _quantity("length", positive=True)
Time = _quantity("time")
Speed = _quantity("speed", positive=True)

# --------------------------------------------------------------------------- base model


class _Model(BaseModel):
    """Strict base: unknown keys are errors that name the key (and suggest a close one)."""

    model_config = ConfigDict(
        extra="forbid",
        validate_by_alias=True,
        validate_by_name=False,
        serialize_by_alias=True,
        validate_default=False,
    )

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, data: Any) -> Any:
        if isinstance(data, dict):
            allowed = [f.alias or name for name, f in cls.model_fields.items()]
            for key in data:
                if key not in allowed:
                    close = difflib.get_close_matches(str(key), allowed, n=1)
                    hint = f"did you mean '{close[0]}'? " if close else ""
                    fail(
                        f"no key {str(key)!r} here; {hint}known keys: {', '.join(allowed)}",
                        subpath=str(key),
                        value=data[key],
                    )
            data = cls._prepare(data)
        return data

    @classmethod
    def _prepare(cls, data: dict) -> dict:
        return data


# --------------------------------------------------------------------------- vehicle


def _preset_values(name: str) -> dict[str, float]:
    if name == "paper":
        return {f: float(getattr(PAPER_VEHICLE, f)) for f in VEHICLE_FIELDS}
    raise KeyError(name)


#: Vehicle presets: ``paper`` = Table 1 plus Table 5 (lead 5 mm, kt = ke = 0.98), see physics.vehicle.
VEHICLE_PRESETS: tuple[str, ...] = ("paper",)


def _none_required(schema: dict[str, Any]) -> None:
    schema.pop("required", None)


class VehicleConfig(_Model):
    """The vehicle: a preset plus overrides of its fields (SI after validation). Paper Tables 1 and 5."""

    model_config = ConfigDict(json_schema_extra=_none_required)  # the preset supplies every field

    preset: Literal["paper"] = "paper"
    ms: _quantity("mass", positive=True, what="sprung mass")
    mu_f: _quantity("mass", positive=True, what="unsprung mass per front wheel")
    mu_r: _quantity("mass", positive=True, what="unsprung mass per rear wheel")
    kf: _quantity("stiffness", what="front spring")
    kr: _quantity("stiffness", what="rear spring")
    cf: _quantity("damping", what="front damper")
    cr: _quantity("damping", what="rear damper")
    kt: _quantity("stiffness", positive=True, what="tyre stiffness")
    l1: _quantity("length", positive=True, what="front axle to centre of mass")
    l2: _quantity("length", positive=True, what="rear axle to centre of mass")
    track: _quantity("length", positive=True, what="track width d (the paper's 'wheelbase')")
    b: _quantity("inertance", what="inertance of the rear inerter")
    Ix: _quantity("inertia", positive=True, what="roll moment of inertia")
    Iy: _quantity("inertia", positive=True, what="pitch moment of inertia")
    lead: _quantity("length", positive=True, what="ball-screw lead P")
    motor_kt: _quantity("torque_constant", what="motor torque constant")
    motor_ke: _quantity("torque_constant", what="motor voltage constant (V*s/rad)")
    winding_r: _quantity("resistance", what="motor winding resistance, in series with the network")
    winding_l: _quantity("inductance", what="motor winding inductance, in series with the network")

    @classmethod
    def _prepare(cls, data: dict) -> dict:
        preset = data.get("preset", "paper")
        if not isinstance(preset, str) or preset not in VEHICLE_PRESETS:
            fail(f"a vehicle preset: {', '.join(VEHICLE_PRESETS)}", subpath="preset", value=preset)
        merged: dict[str, Any] = dict(_preset_values(preset))
        merged.update(data)
        merged["preset"] = preset
        return merged

    def params(self) -> dict[str, float]:
        """The ``VehicleParams`` keyword arguments."""
        return {f: getattr(self, f) for f in VEHICLE_FIELDS}


# --------------------------------------------------------------------------- suspension


NETWORK_NAMES: tuple[str, ...] = tuple(library.NETWORKS)
LAYOUT_NAMES: tuple[str, ...] = tuple(library.LAYOUTS)
#: Layout element names whose values come from the vehicle (rear axle): name -> vehicle field.
VEHICLE_ELEMENTS: dict[str, str] = dict(library.REAR_DEFAULTS)


#: A network label: letters, digits and ``_.:+-`` (a structure id, a built-in name or a user's name).
NETWORK_LABEL = r"^[A-Za-z0-9][A-Za-z0-9_.:+-]{0,63}$"


class NetworkNetlist(_Model):
    """An inline electrical network: SPICE-style lines ``NAME NODE1 NODE2 [VALUE]``, the port nodes and an
    optional ``name`` (its label in results; unnamed netlists are labelled ``inline-<hash of the netlist>``,
    so two different netlists never share a label). A name may not be a built-in network's."""

    name: str | None = Field(None, pattern=NETWORK_LABEL)
    netlist: str = Field(max_length=20_000)
    port: tuple[str, str] = ("a", "b")

    @field_validator("name", mode="after")
    @classmethod
    def _not_builtin(cls, v: str | None) -> str | None:
        if v is not None and v in library.NETWORKS:
            fail(f"a name other than a built-in network's ({', '.join(library.NETWORKS)})", value=v)
        return v

    @model_serializer(mode="wrap")
    def _drop_no_name(self, handler: Any) -> dict[str, Any]:
        out = handler(self)
        if out.get("name") is None:
            out.pop("name", None)
        return out

    @property
    def label(self) -> str:
        """``name``, or ``inline-`` + 8 hex digits of sha256 of the parsed netlist (elements, values, port)"""
        if self.name is not None:
            return self.name
        net = network_netlist(self)
        assert net is not None
        text = net.to_text() + "\nport " + " ".join(net.port)  # comments and spacing do not count
        return "inline-" + hashlib.sha256(text.encode("utf-8")).hexdigest()[:8]


class LayoutNetlist(_Model):
    """An inline mechanical strut layout between wheel ``w`` and body ``v`` (letters k c b m)."""

    netlist: str = Field(max_length=20_000)


class PositiveRealOptions(_Model):
    """A positive-real family of McMillan degree <= ``degree`` (:mod:`suspbench.physics.positive_real`).

    ``parametrisation``: ``factors`` (Hurwitz factors + the constant shift, the default) or
    ``coefficients`` (the coefficients searched directly, every candidate tested exactly).

    ``static`` (strut level, ``suspension.layout`` only): ``spring`` keeps the car's rear spring k_r as
    the strut's static stiffness, Y(s) = k_r/s + Y_pr(s) with Y_pr PR of degree <= degree - 1 (the
    strut carries the car's weight; Smith & Wang's fixed static stiffness). ``free`` (the default, as
    before) searches every PR Y(s) of degree <= n, including struts with no static stiffness (no pole
    at s = 0), which could not carry the car's weight: the stationary RMS does not see the static
    sag, so that bound is optimistic.
    """

    degree: _integer(0, maximum=8)
    parametrisation: Literal["factors", "coefficients"] = "factors"
    static: Literal["free", "spring"] | None = None

    @field_validator("static", mode="after")
    @classmethod
    def _free_is_the_default(cls, v: str | None) -> str | None:
        """``free`` is the default: stored as unset, so that it hashes (job ids) as the default does."""
        return None if v == "free" else v


class PositiveRealSpec(_Model):
    """``{positive_real: {degree: n}}``: tune the admittance itself, over all PR functions of degree <= n.

    As ``suspension.network``: the motor-terminal admittance Y_e(s) [S]. As ``suspension.layout``: the
    whole rear strut's admittance Y(s) [N s/m] (k, c, b and the network together; no ball screw).
    Element bounds (``optimise.bounds``) do not apply to the family.
    """

    positive_real: PositiveRealOptions

    def family(self, level: str):
        """The family. With ``static: spring`` its static stiffness is a placeholder of 1 N/m (the
        shape, names and label do not depend on it); the builder puts in the car's rear spring k_r
        (:func:`suspbench.config.build.build_experiment`)."""
        from suspbench.physics.positive_real import PositiveRealFamily

        o = self.positive_real
        k = 1.0 if (level == "strut" and o.static == "spring") else 0.0
        return PositiveRealFamily(
            o.degree, level=level, parametrisation=o.parametrisation, static_stiffness=k
        )


def _by_type(v: Any) -> str | None:
    if isinstance(v, str):
        return "<name>"
    if isinstance(v, PositiveRealSpec) or (isinstance(v, dict) and "positive_real" in v):
        return "<positive_real>"
    if isinstance(v, dict | BaseModel):
        return "<netlist>"
    return None


def _name_or_netlist(names: tuple[str, ...], what: str, example: str) -> Any:
    def check(v: Any) -> Any:
        if isinstance(v, str) and v not in names:
            close = difflib.get_close_matches(v, names, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            fail(f"a built-in {what} ({', '.join(names)}) or {example}{hint}")
        if v is not None and not isinstance(v, str | dict):
            fail(f"a built-in {what} ({', '.join(names)}) or {example}")
        return v

    return check


LayoutSpec = Annotated[
    Annotated[Literal[LAYOUT_NAMES], Tag("<name>")]  # type: ignore[valid-type]
    | Annotated[LayoutNetlist, Tag("<netlist>")]
    | Annotated[PositiveRealSpec, Tag("<positive_real>")],
    Discriminator(_by_type),
    BeforeValidator(
        _name_or_netlist(LAYOUT_NAMES, "layout", "{netlist: 'k w v ...'} or {positive_real: {degree: n}}")
    ),
]
NetworkSpec = Annotated[
    Annotated[Literal[NETWORK_NAMES], Tag("<name>")]  # type: ignore[valid-type]
    | Annotated[NetworkNetlist, Tag("<netlist>")]
    | Annotated[PositiveRealSpec, Tag("<positive_real>")],
    Discriminator(_by_type),
    BeforeValidator(
        _name_or_netlist(
            NETWORK_NAMES,
            "network",
            "{netlist: 'R1 a b 1k ...', port: [a, b]} or {positive_real: {degree: n}}",
        )
    ),
]


@functools.lru_cache(maxsize=256)
def _parse_cached(text: str, port: tuple[str, str], domain: str) -> Netlist:
    return parse_netlist(text, port=port, domain=domain, value_parser=parse_spice_value)


def layout_netlist(layout: str | LayoutNetlist | PositiveRealSpec):
    """The parsed mechanical netlist of a layout spec (raises UserError with a ``netlist`` path), or the
    strut-level :class:`~suspbench.physics.positive_real.PositiveRealFamily` of a ``positive_real`` spec."""
    if isinstance(layout, PositiveRealSpec):
        return layout.family("strut")
    if isinstance(layout, str):
        return _parse_cached(library.LAYOUTS[layout], tuple(library.LAYOUT_PORT), "mechanical")
    return _parse_checked(layout.netlist, tuple(library.LAYOUT_PORT), "mechanical")


def network_netlist(network: str | NetworkNetlist | PositiveRealSpec | None):
    """The parsed electrical netlist of a network spec (or None), or the network-level
    :class:`~suspbench.physics.positive_real.PositiveRealFamily` of a ``positive_real`` spec."""
    if network is None:
        return None
    if isinstance(network, PositiveRealSpec):
        return network.family("network")
    if isinstance(network, str):
        nd = library.NETWORKS[network]
        return _parse_cached(nd.netlist, tuple(nd.port), "electrical")
    return _parse_checked(network.netlist, tuple(network.port), "electrical")


#: Inline netlists are limited in size: the exact tree-sum solver enumerates spanning trees.
MAX_ELEMENTS = 16


def _parse_checked(text: str, port: tuple[str, str], domain: str) -> Netlist:
    n = len(element_items(text)) if isinstance(text, str) else 0
    if n > MAX_ELEMENTS:
        raise ConfigError("netlist", f"{n} element lines", f"at most {MAX_ELEMENTS} elements")
    try:
        return _parse_cached(text, port, domain)
    except UserError as err:
        raise netlist_error(err) from None
    except (ValueError, TypeError, RecursionError, MemoryError) as err:  # defensive: never a traceback
        raise ConfigError("netlist", text[:60], f"a valid netlist ({type(err).__name__}: {err})") from None


def netlist_error(err: UserError) -> UserError:
    """A netlist module error with its path placed under the spec: ``port`` or ``netlist, line 2 (R1)``."""
    if err.path == "port" or err.path.startswith("port."):
        return ConfigError(err.path, err.value, err.expected)
    path = "netlist" + (f", {err.path}" if err.path else "")
    return ConfigError(path, err.value, err.expected)


def element_dimension(name: str) -> str:
    """Dimension of a value for an element named ``name``, by its first letter: R L C (electrical), k c b."""
    letter = name[:1]
    kind = {"r": "R", "l": "L", "K": "k", "B": "b"}.get(letter, letter)
    if kind not in KIND_DIMENSIONS:
        fail(
            "an element name starting with R, L, C (electrical) or k, c, b (mechanical)",
            subpath=name,
            value=name,
        )
    return KIND_DIMENSIONS[kind]


_ELEMENT_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,31}$")


class SuspensionConfig(_Model):
    """The rear strut: a mechanical ``layout``, the electrical ``network`` of its mechatronic element ``m``,
    and element ``values`` by name.

    ``values`` is a mapping ``{element name: quantity}`` (stored SI) laid over the defaults: Table 2's values
    for a built-in network (none for an inline network, whose netlist may carry its own). ``paper`` means
    no overrides. Values override those written in a netlist. An element may go without a value when it is
    optimised (it has bounds in ``optimise``, e.g. by its kind). The layout's ``k``, ``c``, ``b`` come from
    ``vehicle.kr``, ``vehicle.cr`` and ``vehicle.b``. A layout without an ``m`` element ignores the network.
    """

    layout: LayoutSpec = "series"
    network: NetworkSpec | None = "bridge_a"
    _missing: tuple[tuple[str, str], ...] = PrivateAttr(default=())
    values: Annotated[
        dict[str, Any] | Literal["paper"],
        WithJsonSchema(
            {
                "anyOf": [
                    {"const": "paper"},
                    {"type": "object", "additionalProperties": {"type": ["number", "string"]}},
                ],
                "description": "element values by name, e.g. {C1: '8 mF'}, over Table 2's ('paper')",
            },
            mode="validation",
        ),
    ] = Field(default_factory=dict)

    @field_validator("values", mode="before")
    @classmethod
    def _values_shape(cls, v: Any) -> Any:
        if v == "paper":
            return {}
        if isinstance(v, dict):
            return v
        fail("'paper' (Table 2 values) or a mapping {element name: value with units}")

    @model_validator(mode="after")
    def _resolve(self) -> SuspensionConfig:
        if isinstance(self.network, PositiveRealSpec) and self.network.positive_real.static is not None:
            fail(
                "no 'static' (it applies to suspension.layout's strut family only)",
                subpath="network.positive_real.static",
                value=self.network.positive_real.static,
            )
        if isinstance(self.layout, PositiveRealSpec) and self.layout.positive_real.static == "spring":
            o = self.layout.positive_real
            if o.degree < 1:
                fail(
                    "degree >= 1 with static: spring (k_r/s alone has degree 1)",
                    subpath="layout.positive_real.degree",
                    value=o.degree,
                )
            if o.parametrisation != "factors":
                fail(
                    "parametrisation 'factors' with static: spring",
                    subpath="layout.positive_real.parametrisation",
                    value=o.parametrisation,
                )
        try:
            layout = layout_netlist(self.layout)
        except UserError as err:
            _reraise(err, "layout")
        try:
            network = network_netlist(self.network)
        except UserError as err:
            _reraise(err, "network")
        has_m = any(e.kind == "m" for e in layout.elements)
        if has_m and network is None:
            fail("a network for the layout's mechatronic element 'm'", subpath="network", value=None)
        raw: dict[str, Any] = (
            dict(PAPER_VALUES.get(self.network, {})) if isinstance(self.network, str) else {}
        )
        if isinstance(self.values, dict):
            raw.update(self.values)
        kinds: dict[str, str] = {e.name: e.kind for e in layout.elements}
        if network is not None:
            clash = sorted(set(kinds) & set(network.names))
            if clash:
                fail(
                    "element names unique across the layout and the network",
                    subpath="network",
                    value=clash[0],
                )
            kinds.update({e.name: e.kind for e in network.elements})
        values: dict[str, float] = {}
        for name, v in raw.items():
            if name in VEHICLE_ELEMENTS and kinds.get(name) in ("k", "c", "b"):
                fail(
                    f"no value here: layout element {name!r} is vehicle.{VEHICLE_ELEMENTS[name]}",
                    subpath=f"values.{name}",
                    value=v,
                )
            kind = kinds.get(name)
            if kind is None or kind == "m":
                known = ", ".join(n for n, k in kinds.items() if k != "m")
                fail(
                    f"an element of the layout or network ({known})",
                    subpath=f"values.{name}",
                    value=v,
                )
            try:
                if isinstance(v, str):
                    values[name] = parse_spice_value(v, kind, "")
                else:
                    values[name] = parse_quantity(v, KIND_DIMENSIONS[kind], "", nonnegative=True)
            except UserError as err:
                fail(err.expected, subpath=f"values.{name}", value=v)
        missing = [
            e
            for net in ((layout, network) if has_m else (layout,))
            if net is not None
            for e in net.elements
            if e.kind != "m" and e.value is None and e.name not in values and e.name not in VEHICLE_ELEMENTS
        ]
        # an element without a value is fine if it is optimised: Config checks it against optimise.bounds
        self._missing = tuple((e.name, e.kind) for e in missing)
        object.__setattr__(self, "values", values)
        return self

    def layout_netlist(self) -> Netlist:
        return layout_netlist(self.layout)

    def network_netlist(self) -> Netlist | None:
        return network_netlist(self.network)

    @property
    def network_name(self) -> str:
        """``bridge_a`` ..., an inline network's name (or ``inline-<hash>``), or ``none``;
        ``positive_real_deg<n>`` for the PR family and ``positive_real_strut_deg<n>`` under a positive-real
        layout (which has no network of its own)."""
        if isinstance(self.layout, PositiveRealSpec):
            label = self.layout.family("strut").label  # positive_real_deg<n>[_spring]
            return "positive_real_strut" + label.removeprefix("positive_real")
        if isinstance(self.network, PositiveRealSpec):
            return self.network.family("network").label
        if isinstance(self.network, str):
            return self.network
        return "none" if self.network is None else self.network.label

    @property
    def layout_name(self) -> str:
        """``series`` ... or ``inline``, ``positive_real_deg<n>`` for the strut-level PR family."""
        if isinstance(self.layout, PositiveRealSpec):
            return self.layout.family("strut").label
        return self.layout if isinstance(self.layout, str) else "inline"

    @property
    def family(self) -> str:
        """``positive_real`` (network family), ``positive_real_strut`` (layout family) or ``netlist``."""
        if isinstance(self.layout, PositiveRealSpec):
            return "positive_real_strut"
        has_m = any(e.kind == "m" for e in self.layout_netlist().elements)
        if isinstance(self.network, PositiveRealSpec) and has_m:
            return "positive_real"
        return "netlist"


# --------------------------------------------------------------------------- road and pulse

ROAD_CLASSES: tuple[str, ...] = tuple("ABCDEFGH")
RoadModel = Literal["filtered", "iso8608", "eq17"]


def _class_upper(v: Any) -> Any:
    if isinstance(v, str) and v.upper() in ROAD_CLASSES:
        return v.upper()
    letters = ", ".join(repr(c) for c in ROAD_CLASSES[:-1]) + f" or {ROAD_CLASSES[-1]!r}"
    fail(f"an ISO 8608 road class: one of {letters} (either case)")


#: An ISO 8608 class letter, either case (``c`` is ``C``); stored upper-case.
RoadClass = Annotated[
    Literal["A", "B", "C", "D", "E", "F", "G", "H"],
    BeforeValidator(_class_upper),
    WithJsonSchema(
        {"enum": [*ROAD_CLASSES, *(c.lower() for c in ROAD_CLASSES)], "description": "ISO 8608 class A-H"},
        mode="validation",
    ),
]
RearDelay = Literal["wheelbase", "track", "none"]
Evaluator = Literal["auto", "exact", "grid"]
#: Evaluator names that are no longer offered: the exact evaluator checks every member itself.
RETIRED_EVALUATORS = ("exact-checked", "exact-guarded")


def check_retired_evaluator(data: Any) -> None:
    """A one-line error for a written config that names a retired evaluator (top level, sweep or zip)."""
    if not isinstance(data, dict):
        return
    places = [("evaluator", data.get("evaluator"))]
    sweep = data.get("sweep")
    if isinstance(sweep, dict) and isinstance(sweep.get("evaluator"), list):
        places += [(f"sweep.evaluator.{i}", v) for i, v in enumerate(sweep["evaluator"])]
    zips = data.get("zip")
    if isinstance(zips, list):
        for i, z in enumerate(zips):
            if isinstance(z, dict) and isinstance(z.get("evaluator"), list):
                places += [(f"zip.{i}.evaluator.{j}", v) for j, v in enumerate(z["evaluator"])]
    for where, v in places:
        if isinstance(v, str) and v in RETIRED_EVALUATORS:
            raise ConfigError(
                where,
                v,
                "auto, exact or grid (use exact: it checks every member itself and re-solves the ones its "
                "modal sum cannot vouch for)",
            )


Gd0 = _quantity("psd_displacement", optional=True, what="Gd(n0) at n0 = 0.1 cycles/m, overriding the class")
Coherence = _quantity("dimensionless", low=0.0, high=1.0, what="a left/right coherence in [0, 1]")
Scale = _quantity("dimensionless", positive=True, what="a road amplitude factor > 0")
N00 = _quantity(
    "spatial_frequency", positive=True, what="the filter's cut-off spatial frequency n00 (cycles/m)"
)


class RoadConfig(_Model):
    """The random road (also the optimisation road). Defaults: filtered ISO class C at 20 km/h."""

    model: RoadModel = "filtered"
    road_class: RoadClass = Field("C", alias="class")
    gd0: Gd0 = None
    speed: Speed = 20.0 / 3.6
    coherence: Coherence = 0.0
    scale: Scale = 1.0
    n00: N00 = 0.011
    rear_delay: RearDelay = "wheelbase"


class _Partial(_Model):
    """A partial section: unset keys (None) are left out of the dump."""

    @model_serializer(mode="wrap")
    def _drop_none(self, handler: Any) -> dict[str, Any]:
        return {k: v for k, v in handler(self).items() if v is not None}


class RoadOverride(_Partial):
    """Partial road: the keys given replace those of ``road``."""

    model: RoadModel | None = None
    road_class: RoadClass | None = Field(None, alias="class")
    gd0: Gd0 = None
    speed: _quantity("speed", positive=True, optional=True) = None
    coherence: _quantity("dimensionless", low=0.0, high=1.0, optional=True, what="a coherence in [0, 1]") = (
        None
    )
    scale: _quantity("dimensionless", positive=True, optional=True, what="a road amplitude factor > 0") = None
    n00: _quantity("spatial_frequency", positive=True, optional=True) = None
    rear_delay: RearDelay | None = None


PulseShape = Literal["cosine", "triangle"]


class PulseConfig(_Model):
    """The pulse bump (the paper gives none): a 50 mm x 5 m cosine at 20 km/h, recorded 3 s after it.

    ``lead_in`` is flat road before the bump and ``dt`` the simulation step (not in the paper's text;
    the rear wheels are delayed by ``road.rear_delay``).
    """

    shape: PulseShape = PulseSpec.shape  # the defaults are the physics' (physics/road.py)
    height: Length = PulseSpec.height
    length: Length = PulseSpec.length
    speed: Speed = PulseSpec.speed
    settle: Time = PulseSpec.settle
    lead_in: Time = PulseSpec.lead_in
    dt: _quantity("time", positive=True, what="the simulation time step") = 1e-3


class PulseOverride(_Partial):
    """Partial pulse: the keys given replace those of ``pulse``."""

    shape: PulseShape | None = None
    height: _quantity("length", positive=True, optional=True) = None
    length: _quantity("length", positive=True, optional=True) = None
    speed: _quantity("speed", positive=True, optional=True) = None
    settle: _quantity("time", optional=True) = None
    lead_in: _quantity("time", optional=True) = None
    dt: _quantity("time", positive=True, optional=True) = None


class EvaluateCondition(_Model):
    """An evaluation condition: ``road`` (random road, RMS) and/or ``pulse`` (peak-to-peak) overrides."""

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
    road: RoadOverride | None = None
    pulse: PulseOverride | None = None

    @model_validator(mode="after")
    def _some_excitation(self) -> EvaluateCondition:
        if self.road is None and self.pulse is None:
            fail("a 'road' and/or 'pulse' override (use 'road: {}' for the config's road)", value=self.name)
        return self


def _default_evaluate() -> list[EvaluateCondition]:
    return [
        EvaluateCondition.model_validate({"name": "random_20mps", "road": {"speed": "20 m/s"}}),
        EvaluateCondition.model_validate({"name": "random_20kmh", "road": {"speed": "20 km/h"}}),
        EvaluateCondition.model_validate({"name": "pulse_20kmh", "pulse": {"speed": "20 km/h"}}),
    ]


# --------------------------------------------------------------------------- optimise


class PSOConfig(_Model):
    """Particle swarm settings (paper Eqs. 11-12). Defaults: Clerc & Kennedy (2002) constriction values,
    which the paper cites without giving numbers; 40 particles x 100 iterations (the paper's 100)."""

    particles: _integer(2) = 40
    iterations: _integer(1) = 100
    inertia: _quantity("dimensionless", what="the inertia factor lambda") = 0.7298
    d1: _quantity("dimensionless", what="the acceleration factor d1") = 1.49618
    d2: _quantity("dimensionless", what="the acceleration factor d2") = 1.49618
    velocity_clamp: _quantity(
        "dimensionless", positive=True, optional=True, what="the velocity clamp as a fraction of each range"
    ) = 0.2
    boundary: Literal["reflect", "clip", "random"] = "reflect"
    init: Literal["uniform", "lhs"] = "lhs"
    stall_iterations: _integer(1, optional=True) = None
    stall_tol: _quantity("dimensionless", what="the stall tolerance") = 0.0


class DEConfig(_Model):
    """scipy ``differential_evolution`` settings (the cross-check); defaults are scipy's."""

    maxiter: _integer(1) = 1000
    popsize: _integer(1) = 15
    tol: _quantity("dimensionless", what="the relative tolerance") = 0.01


class MultistartConfig(_Model):
    """Multistart local search (``optimise.method: multistart``, :mod:`suspbench.optimise.multistart`):
    a scrambled Sobol design of ``samples`` points, then a local search (the polish) from each of the
    ``starts`` best design points that lie ``spacing`` (a fraction of the unit cube's diagonal) apart."""

    samples: _integer(1) = 1024
    starts: _integer(1) = 16
    spacing: _quantity("dimensionless", what="the least distance between starts (0 <= spacing < 1)") = 0.1

    @field_validator("spacing")
    @classmethod
    def _spacing(cls, v: float) -> float:
        if not 0.0 <= v < 1.0:
            fail("a fraction of the unit cube's diagonal, 0 <= spacing < 1", value=v)
        return v


#: Paper Eq. 16: LM = 0, UM = [10 mF, 100 mH, 5000 ohm, 5000 ohm, 5000 ohm].
PAPER_BOUNDS: dict[str, tuple[float, float]] = {
    "C1": (0.0, 10e-3),
    "L1": (0.0, 100e-3),
    "R1": (0.0, 5000.0),
    "R2": (0.0, 5000.0),
    "R3": (0.0, 5000.0),
}

#: Paper Eq. 13: the rear-axle and body terms, each divided by its passive value.
PAPER_OBJECTIVE: dict[str, float] = {
    "body_acc": 1.0,
    "sws_lr": 1.0,
    "dtl_lr": 1.0,
    "sws_rr": 1.0,
    "dtl_rr": 1.0,
}

Scaling = Literal["linear", "log"]

#: Eq. 16 per element kind: the default bounds of a network element that ``bounds`` does not name.
KIND_BOUNDS: dict[str, tuple[float, float]] = {"R": (0.0, 5000.0), "L": (0.0, 100e-3), "C": (0.0, 10e-3)}

#: The nested searches a positive-real family runs by default (``optimise.nested_searches`` unset): every
#: kind, ``pole_at_zero`` left out under a static spring (the strut's k/s is fixed). The bound of a degree
#: is then the best of the restarts, the lower degree's optimum and a small branch of each kind added to it.
DEFAULT_NESTED_SEARCHES: tuple[str, ...] = ("pole_at_infinity", "pole_at_zero", "resonance")


class ObjectiveConfig(_Model):
    """Objective terms ``{metric: weight}``; f = sum weight * rms / rms_passive. Default Eq. 13.
    Giving ``terms`` replaces the default set."""

    terms: Annotated[
        dict[Literal[METRICS], _quantity("dimensionless", what="a weight >= 0")],  # type: ignore[valid-type]
        Field(min_length=1),
    ] = Field(default_factory=lambda: dict(PAPER_OBJECTIVE))

    @field_validator("terms", mode="before")
    @classmethod
    def _weights(cls, v: Any) -> Any:
        if not isinstance(v, dict) or not v:
            fail(f"a non-empty mapping {{metric: weight}} with metrics from {', '.join(METRICS)}")
        out = {}
        for k, w in v.items():
            if k not in METRICS:
                close = difflib.get_close_matches(str(k), METRICS, n=1)
                hint = f"did you mean '{close[0]}'? " if close else ""
                fail(f"a metric name; {hint}one of {', '.join(METRICS)}", subpath=str(k), value=k)
            try:
                out[k] = parse_quantity(w, "dimensionless", "", nonnegative=True)
            except UserError as err:
                fail(f"a weight >= 0 ({err.expected})", subpath=str(k), value=w)
        if not any(w > 0 for w in out.values()):
            fail("at least one weight > 0")
        return out


def _bound_pair(pair: Any, dimension: str, subpath: str, nullable: bool = False) -> tuple[float, float]:
    """``[lower, upper]`` with units of ``dimension`` -> SI floats, lower < upper (errors at ``subpath``)."""
    example = f"[0, {EXAMPLES[dimension]}]"
    if not isinstance(pair, list | tuple) or len(pair) != 2:
        fail(
            f"[lower, upper], e.g. {example}" + (", or null" if nullable else ""), subpath=subpath, value=pair
        )
    lo_hi = []
    for i, q in enumerate(pair):
        try:
            lo_hi.append(parse_quantity(q, dimension, "", nonnegative=True))
        except UserError as err:
            fail(err.expected, subpath=f"{subpath}.{i}", value=q)
    if not lo_hi[0] < lo_hi[1]:
        fail(f"lower < upper, e.g. {example}", subpath=subpath, value=pair)
    return (lo_hi[0], lo_hi[1])


# --------------------------------------------------------------------------- two-objective fronts

#: Metrics a front may name beyond :data:`METRICS`: computed by the objective on request
#: (``body_acc_wk``: the ISO 2631-1 W_k-weighted body acceleration). Which names the objective really
#: accepts is checked once more when a front study is planned (suspbench.frontstudy).
FRONT_EXTRA_METRICS: tuple[str, ...] = tuple(getattr(_metric_names, "EXTRA_METRICS", ("body_acc_wk",)))
#: The dimension of each metric unit (a front's ``range`` is given in the limited metric's unit).
_UNIT_DIMENSIONS = {"m/s^2": "acceleration", "m": "length", "N": "force"}


def front_metric_unit(metric: str) -> str:
    """The SI unit of a front metric (``body_acc_wk``: m/s^2, like ``body_acc``)."""
    from suspbench.physics.metrics import UNITS

    return UNITS.get(metric, "m/s^2")


def _front_metric(v: Any) -> str:
    names = (*METRICS, *FRONT_EXTRA_METRICS)
    if not isinstance(v, str) or v not in names:
        close = difflib.get_close_matches(str(v), names, n=1)
        hint = f"did you mean '{close[0]}'? " if close else ""
        fail(f"a metric name; {hint}one of {', '.join(names)}", value=v)
    return v


class FrontPointSpec(_Model):
    """Which job of a front this is: set by the front study for each job (suspbench.frontstudy), not
    written by hand. ``role``: ``least_x`` / ``least_y`` (the anchors: the limited or the minimised metric
    alone), ``point`` (y minimised subject to x <= ``epsilon``, SI) or ``nsga2`` (the population route)."""

    role: Literal["least_x", "least_y", "point", "nsga2"]
    epsilon: float | None = None
    #: 0: first run; k: the k-th rerun of a point with a larger budget
    round: _integer(0) = 0


class NSGAConfig(_Model):
    """The second route of a front: NSGA-II (pymoo) on (x, y) under the config's constraints."""

    population: _integer(4) = 40
    generations: _integer(1) = 60


class FrontConfig(_Model):
    """A two-objective front by the epsilon-constraint method: for each structure, ``points`` optima of
    ``minimise`` (y, RMS in SI) subject to ``limit`` (x) <= epsilon plus the config's constraints, epsilon
    evenly spaced over ``range`` (SI or with the limited metric's units) or, without it, between the
    anchors (the least x, and x at the least y). ``nsga2`` (null: none) runs the population route;
    an epsilon point that an NSGA-II point beats by more than ``tolerance`` (relative to y) is rerun with
    ``rerun_factor`` times the budget, for ``rounds`` rounds. ``span``: ``own`` spaces each structure's
    levels over its own range; ``baseline`` adds, for a structure that puts fewer than half its levels
    in the range of the same front's ``structures.baseline`` strut, the baseline's levels within its
    own range (a study-level setting: no job's id depends on it)."""

    minimise: str
    limit: str
    points: _integer(1) = 9
    range: tuple[float, float] | None = None
    nsga2: NSGAConfig | None = Field(default_factory=NSGAConfig)
    tolerance: _quantity("dimensionless", what="a relative tolerance >= 0") = 1e-3  # type: ignore[valid-type]
    rerun_factor: _integer(2) = 2
    rounds: _integer(0) = 1
    span: Literal["own", "baseline"] = "own"
    point: FrontPointSpec | None = None

    @field_validator("minimise", "limit", mode="before")
    @classmethod
    def _metric(cls, v: Any) -> Any:
        return _front_metric(v)

    @model_validator(mode="before")
    @classmethod
    def _range_in_units(cls, data: Any) -> Any:
        if not isinstance(data, dict) or data.get("range") is None:
            return data
        pair, limit = data["range"], data.get("limit")
        unit = front_metric_unit(limit) if isinstance(limit, str) else "m/s^2"
        dim = _UNIT_DIMENSIONS.get(unit)
        if not isinstance(pair, list | tuple) or len(pair) != 2:
            fail(f"[lo, hi] in {unit} (the unit of optimise.front.limit)", subpath="range", value=pair)
        out = []
        for i, q in enumerate(pair):
            try:
                out.append(
                    parse_quantity(q, dim, "", nonnegative=True)
                    if dim is not None
                    else parse_quantity(q, "dimensionless", "", nonnegative=True)
                )
            except UserError as err:
                fail(f"{err.expected} ({unit})", subpath=f"range.{i}", value=q)
        if not out[0] <= out[1]:
            fail(f"lo <= hi, in {unit}", subpath="range", value=pair)
        return {**data, "range": tuple(out)}

    @model_serializer(mode="wrap")
    def _own_span_implicit(self, handler: Any) -> dict[str, Any]:
        out = handler(self)
        if self.span == "own":  # the default is implicit: stored configs of every front job stay as they were
            out.pop("span", None)
        return out

    @model_validator(mode="after")
    def _two_metrics(self) -> FrontConfig:
        if self.minimise == self.limit:
            fail("a metric other than optimise.front.minimise", subpath="limit", value=self.limit)
        return self


class OptimiseConfig(_Model):
    """Optimisation of the network element values (paper Section 3).

    ``bounds`` are merged into the default (Eq. 16) by element name; ``null`` removes an element from the
    search (it keeps its value). They apply to whichever elements the chosen netlists have, by name; a
    written key that names no tuned element is an error (:mod:`suspbench.config.elements`, checked by
    the loader against the whole job matrix). A network element that ``bounds`` does not name takes the
    bounds of its kind, ``kind_bounds`` (default Eq. 16 per kind: R 0..5 kΩ, L 0..100 mH, C 0..10 mF), so
    every R, L and C of any network is optimised unless its bounds are ``null``; the layout's ``k``, ``c``,
    ``b`` are optimised only when named (e.g. ``c: [0.1 kN*s/m, 10 kN*s/m]`` tunes the damper).
    ``scaling`` defaults to ``log`` for every bounded element (the values span decades); how ``log``
    treats a lower bound of 0 is the search space's business (:mod:`suspbench.optimise.space`).
    """

    method: Literal["pso", "de", "multistart"] = "pso"
    seed: _integer(0) = 0
    #: independent runs from SeedSequence(seed).spawn(restarts), the best kept (suspbench.optimise.solve)
    restarts: _integer(1) = 8
    #: local polish of each run's best point (PSO: suspbench.optimise.polish; DE: scipy's own polish)
    polish: bool = True
    polish_method: Literal["slsqp", "trust-constr", "nelder-mead"] = "slsqp"
    #: positive-real families only: optimise degree n - 1 first (recursively) and seed degree n's first
    #: run with that optimum (suspbench.optimise.job), so the bound never rises with the degree.
    #: Default: true for a positive-real family, false otherwise (there is no degree to nest)
    nested: bool | None = None
    #: nested runs only: also start a local search (the polish) from the lower-degree optimum plus a
    #: small parallel branch of each kind listed, ``pole_at_infinity`` (an inerter-like eps s) or
    #: ``pole_at_zero`` (a spring-like eps / s; not with a static spring), at three sizes
    #: (suspbench.optimise.job.NESTED_FRACTIONS), or ``resonance`` (from the optimum two degrees lower
    #: plus a resonant branch eps s / (s^2 + 2 zeta w s + w^2) tuned to each of that car's modes,
    #: suspbench.optimise.job.RESONANCE_FRACTIONS); the best of these and of the restarts is the result.
    #: Default: every kind the family admits when nested (:data:`DEFAULT_NESTED_SEARCHES`), else none
    nested_searches: list[Literal["pole_at_infinity", "pole_at_zero", "resonance"]] | None = None
    #: one tuned coordinate (e.g. ``c``) set for every candidate by an exact inner 1-D search, the swarm
    #: searching the others (suspbench.optimise.profile): for a thin feasible slab across it. PSO only
    profile: str | None = None
    pso: PSOConfig = Field(default_factory=PSOConfig)
    de: DEConfig = Field(default_factory=DEConfig)
    multistart: MultistartConfig = Field(default_factory=MultistartConfig)
    bounds: Annotated[
        dict[str, tuple[float, float] | None],
        WithJsonSchema(
            {
                "type": "object",
                "additionalProperties": {
                    "anyOf": [
                        {
                            "type": "array",
                            "minItems": 2,
                            "maxItems": 2,
                            "items": {"type": ["number", "string"]},
                        },
                        {"type": "null"},
                    ]
                },
                "description": "per element [lower, upper] with units, merged into Eq. 16; null drops one",
            },
            mode="validation",
        ),
    ] = Field(default_factory=lambda: dict(PAPER_BOUNDS))
    scaling: dict[str, Scaling] = Field(default_factory=dict)
    kind_bounds: Annotated[
        dict[Literal["R", "L", "C"], tuple[float, float]],
        WithJsonSchema(
            {
                "type": "object",
                "propertyNames": {"enum": ["R", "L", "C"]},
                "additionalProperties": {
                    "type": "array",
                    "minItems": 2,
                    "maxItems": 2,
                    "items": {"type": ["number", "string"]},
                },
                "description": "bounds per network element kind (R, L, C) for elements that 'bounds' does "
                "not name; default Eq. 16: R [0, 5 kohm], L [0, 100 mH], C [0, 10 mF]",
            },
            mode="validation",
        ),
    ] = Field(default_factory=lambda: dict(KIND_BOUNDS))
    objective: ObjectiveConfig = Field(default_factory=ObjectiveConfig)
    constraints: Literal["paper", "none"] = "paper"
    #: a two-objective front (suspbench.frontstudy); null: one optimum of ``objective``
    front: FrontConfig | None = None

    @field_validator("kind_bounds", mode="before")
    @classmethod
    def _kind_bounds(cls, v: Any) -> Any:
        if not isinstance(v, dict):
            fail("a mapping {kind: [lower, upper]} for kinds R, L, C, e.g. {R: [0, 5 kohm]}")
        out = dict(KIND_BOUNDS)
        for kind, pair in v.items():
            if kind not in KIND_BOUNDS:
                fail("an electrical element kind: R, L or C", subpath=str(kind), value=kind)
            out[kind] = _bound_pair(pair, KIND_DIMENSIONS[kind], str(kind))
        return out

    @model_serializer(mode="wrap")
    def _default_kinds_implicit(self, handler: Any) -> dict[str, Any]:
        out = handler(self)
        if self.kind_bounds == KIND_BOUNDS:  # the default is implicit, so job ids of older configs hold
            out.pop("kind_bounds", None)
        if self.front is None:  # no front: the stored config of every other run is as it was
            out.pop("front", None)
        return out

    @field_validator("bounds", mode="before")
    @classmethod
    def _bounds(cls, v: Any) -> Any:
        if not isinstance(v, dict):
            fail("a mapping {element: [lower, upper]}, e.g. {R1: [0, 5000 ohm]}")
        out: dict[str, tuple[float, float] | None] = dict(PAPER_BOUNDS)
        for name, pair in v.items():
            if not isinstance(name, str) or not _ELEMENT_NAME.match(name):
                fail("an element name such as R1, C1 or L1", subpath=str(name), value=name)
            if pair is None:
                out[name] = None
                continue
            out[name] = _bound_pair(pair, element_dimension(name), name, nullable=True)
        return out

    @field_validator("scaling", mode="before")
    @classmethod
    def _scaling_keys(cls, v: Any) -> Any:
        if not isinstance(v, dict):
            fail("a mapping {element: linear|log}")
        for name in v:
            if not isinstance(name, str) or not _ELEMENT_NAME.match(name):
                fail("an element name such as R1", subpath=str(name), value=name)
        return v

    @model_validator(mode="after")
    def _default_scaling(self) -> OptimiseConfig:
        if self.profile is not None:
            if not _ELEMENT_NAME.match(self.profile):
                fail("a tuned element name such as c or R1", subpath="profile", value=self.profile)
            if self.method != "pso":
                fail(
                    "optimise.method: pso (DE and multistart search the full space)",
                    subpath="profile",
                    value=self.profile,
                )
        if self.nested_searches and self.nested is False:
            fail(
                "optimise.nested: true (the searches start from the lower-degree optimum)",
                subpath="nested_searches",
                value=self.nested_searches,
            )
        if self.nested_searches and len(set(self.nested_searches)) != len(self.nested_searches):
            fail("each kind at most once", subpath="nested_searches", value=self.nested_searches)
        full = {name: "log" for name, b in self.bounds.items() if b is not None}
        full.update(self.scaling)
        object.__setattr__(self, "scaling", full)
        return self

    @property
    def active_bounds(self) -> dict[str, tuple[float, float]]:
        """Bounds of the elements being searched (the ``null`` entries dropped)."""
        return {k: v for k, v in self.bounds.items() if v is not None}


# --------------------------------------------------------------------------- structure search


def _network_item(v: Any) -> Any:
    if isinstance(v, str):
        if not re.match(NETWORK_LABEL, v):
            fail("a built-in network name, a structure id or {name: ..., netlist: ...}", value=v)
        return v
    if isinstance(v, dict | NetworkNetlist):
        return v
    fail("a built-in network name, a structure id or {name: ..., netlist: ...}", value=v)


def _item_kind(v: Any) -> str | None:
    if isinstance(v, str):
        return "<name>"
    if isinstance(v, dict) and "positive_real" in v:
        return "<family>"
    if isinstance(v, dict | BaseModel):
        return "<netlist>"
    return None


#: A network of the search: a built-in name or structure id, a netlist, or a network family spec
#: (``{positive_real: {degree: n}}``, validated by ``suspension.network`` in each job).
NetworkItem = Annotated[
    Annotated[str, Tag("<name>")]
    | Annotated[NetworkNetlist, Tag("<netlist>")]
    | Annotated[dict[str, Any], Tag("<family>")],
    Discriminator(_item_kind),
    BeforeValidator(_network_item),
]


class BestOfConfig(_Model):
    """``structures.best_of``: the ``count`` best networks of one cell of a structure-search study.

    The cell is named by its axes (strut ``layout``, inertance ``b``, ``constraints`` and whether the
    rear damper was tuned with the network, ``c_r``); the networks are ranked by their best feasible
    objective over every route and round in the folder ``study``. The study that runs the config reads
    that folder (:func:`suspbench.selection.resolve_best_of`), so the choice follows the search's own
    results and is never copied into a config.
    """

    study: str = Field(..., min_length=1, max_length=500)
    count: _integer(1, maximum=1000)
    layout: Literal["series", "parallel"] = "series"
    b: _quantity("inertance", what="inertance of the rear inerter in the search cell")
    constraints: Literal["paper", "none"] = "none"
    c_r: Literal["tuned", "table1"] = "tuned"


class StructuresConfig(_Model):
    """The structure search: one job per network (:mod:`suspbench.config.search` expands it).

    ``elements`` (``"L=1,C=1,R=0..3"``), ``max_elements`` and ``max_reactive`` select every network of a
    class (:func:`suspbench.physics.structures.enumerate_structures`); ``networks`` lists more (built-in
    names, structure ids, or ``{name, netlist, port}``), or all of them when no class is given.
    ``baseline: {c: [lower, upper]}`` (optionally ``k``) adds, for every combination of the other axes,
    the best passive strut: the ``passive`` layout with those elements tuned under the same objective.
    ``best_of`` adds the best networks of a structure-search study (:class:`BestOfConfig`). ``struts``
    adds, for every combination of the other axes, one job per strut-level layout (e.g.
    ``{positive_real: {degree: 2, static: spring}}``: the whole strut tuned, no network, no
    ``optimise.bounds``).
    """

    elements: str | None = Field(None, max_length=200)
    max_elements: _integer(1, optional=True) = None
    max_reactive: _integer(0, optional=True) = None
    networks: list[NetworkItem] = Field(default_factory=list)
    best_of: BestOfConfig | None = None
    struts: list[dict[str, Any]] = Field(default_factory=list)
    baseline: Annotated[
        dict[Literal["k", "c"], tuple[float, float]] | None,
        WithJsonSchema(
            {
                "anyOf": [{"type": "object", "propertyNames": {"enum": ["k", "c"]}}, {"type": "null"}],
                "description": "passive-strut elements tuned in the baseline jobs, e.g. {c: [0.1 kN*s/m, "
                "10 kN*s/m]}",
            },
            mode="validation",
        ),
    ] = None

    @field_validator("baseline", mode="before")
    @classmethod
    def _baseline(cls, v: Any) -> Any:
        if v is None:
            return None
        if not isinstance(v, dict) or not v:
            fail("a mapping {c: [lower, upper]} (and optionally k) of the passive strut's elements to tune")
        out = {}
        for name, pair in v.items():
            if name not in ("k", "c"):
                fail("'c' (rear damper) or 'k' (rear spring)", subpath=str(name), value=name)
            out[name] = _bound_pair(pair, element_dimension(name), name)
        return out

    @model_validator(mode="after")
    def _something(self) -> StructuresConfig:
        has_class = (
            self.elements is not None or self.max_elements is not None or self.max_reactive is not None
        )
        if not has_class and not self.networks and self.best_of is None and not self.struts:
            fail(
                "'elements' (e.g. 'L=1,C=1,R=0..3'), 'max_elements'/'max_reactive', a 'networks' list, "
                "'best_of' or 'struts'"
            )
        return self


def _structures_shape(v: Any) -> Any:
    if v is None or isinstance(v, StructuresConfig):
        return v
    if isinstance(v, str):
        return {"elements": v}
    if isinstance(v, list):
        return {"networks": v}
    if isinstance(v, dict):
        return v
    fail("an element budget ('L=1,C=1,R=0..3'), a list of networks or a mapping {elements: ..., ...}")


# --------------------------------------------------------------------------- sweep and the root

#: The JSON Schema dialect of ``Config.model_json_schema()`` (pydantic's), declared for editors.
JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"

_DOTTED = r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)*$"
SweepLists = Annotated[
    dict[Annotated[str, Field(pattern=_DOTTED)], Annotated[list[Any], Field(min_length=1)]],
    Field(json_schema_extra={"additionalProperties": False}),  # keys that are not dotted paths
]


_ROUTE_NAME = r"^[A-Za-z][A-Za-z0-9_-]{0,39}$"
Overrides = Annotated[
    dict[Annotated[str, Field(pattern=_DOTTED)], Any],
    Field(json_schema_extra={"additionalProperties": False}),
]


class RouteSpec(_Model):
    """One independent optimiser of a study: config overrides applied to the whole config (like
    ``--set``; they may replace ``optimise``, ``sweep`` or ``zip``), and what each recheck round changes."""

    name: str = Field(pattern=_ROUTE_NAME)
    #: dotted config paths -> values, applied to the config before its jobs are expanded
    set: Overrides = Field(default_factory=dict)
    #: per recheck round (round 1, 2, ...): dotted overrides applied to the route's job of a pair that
    #: disagrees; the seed is the job's seed plus the round in every round
    rounds: list[Overrides] = Field(default_factory=list)


class RoutesConfig(_Model):
    """A study that declares its own verification (:mod:`suspbench.study`).

    ``primary`` is the config's own optimiser; every route of ``checks`` re-optimises the same problems
    (a problem is a job's config without its optimiser settings). A pair of routes disagrees on a problem
    when both are feasible and their best objectives differ by more than ``tolerance``, or when only one
    is feasible. Each disagreement is rerun by every route, for as many rounds as ``primary.rounds``
    lists; what is still in disagreement then goes to the ``referee`` (a third optimiser), whose further
    rounds (``referee.rounds``) rerun the problems it did not resolve (reach the lower of the two to
    within ``confirm``).

    ``siblings`` lists config paths (e.g. ``vehicle.b``): problems that differ only there share their
    tuned parameters, so each problem's objective is also evaluated at its siblings' best points. A
    problem that such a point beats by more than ``tolerance`` (every route stopped in a basin that a
    sibling's optimum shows to be the worse one) is rerun like a disagreement, with that point as the
    lower value the referee must reach.
    """

    primary: RouteSpec
    checks: list[RouteSpec] = Field(default_factory=list)
    referee: RouteSpec | None = None
    tolerance: _quantity("dimensionless", what="the objective difference two routes may have") = 1e-3
    confirm: _quantity("dimensionless", what="how close the referee must come to confirm a value") = 1e-4
    siblings: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _consistent(self) -> RoutesConfig:
        names = [self.primary.name, *(c.name for c in self.checks)]
        if self.referee is not None:
            names.append(self.referee.name)
        for i, name in enumerate(names):
            if name in names[:i]:
                fail("a route name used once", subpath="name", value=name)
        if self.primary.set:
            fail(
                "no overrides: the primary route is the config's own optimiser",
                subpath="primary.set",
                value=self.primary.set,
            )
        for i, c in enumerate(self.checks):
            if len(c.rounds) != len(self.primary.rounds):
                fail(
                    f"{len(self.primary.rounds)} recheck round(s), as many as primary.rounds",
                    subpath=f"checks.{i}.rounds",
                    value=len(c.rounds),
                )
        if self.primary.rounds and not self.checks:
            fail("at least one check route to compare with", subpath="checks", value=[])
        if self.referee is not None and not self.checks:
            fail("at least one check route (the referee settles their disagreements)", subpath="checks")
        return self


class Config(_Model):
    """A suspbench experiment. ``sweep``/``zip`` make it a matrix of jobs (:mod:`suspbench.config.sweep`)."""

    model_config = ConfigDict(json_schema_extra={"$schema": JSON_SCHEMA_DIALECT})

    name: str = Field("experiment", pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$")
    vehicle: Annotated[
        VehicleConfig,
        AlsoAccepts({"enum": list(VEHICLE_PRESETS), "description": "a vehicle preset, e.g. 'paper'"}),
    ] = Field(default_factory=lambda: VehicleConfig.model_validate({"preset": "paper"}))
    suspension: SuspensionConfig = Field(default_factory=SuspensionConfig)
    road: RoadConfig = Field(default_factory=RoadConfig)
    pulse: PulseConfig = Field(default_factory=PulseConfig)
    optimise: OptimiseConfig = Field(default_factory=OptimiseConfig)
    evaluate: list[EvaluateCondition] = Field(default_factory=_default_evaluate)
    sweep: SweepLists = Field(default_factory=dict)
    zip_groups: list[Annotated[SweepLists, Field(min_length=1)]] = Field(default_factory=list, alias="zip")
    structures: Annotated[
        StructuresConfig | None,
        BeforeValidator(_structures_shape),
        AlsoAccepts(
            {
                "anyOf": [
                    {"type": "string", "description": "an element budget, e.g. 'L=1,C=1,R=0..3'"},
                    {"type": "array", "description": "a list of networks (names, ids or netlists)"},
                ]
            }
        ),
    ] = None
    #: the study's own verification: independent optimisers and how their disagreements are rerun
    routes: RoutesConfig | None = None
    #: stationary-RMS evaluator: auto (exact for filtered/eq17, grid for iso8608) | exact (the modal sum,
    #: with every member it cannot vouch for re-solved by a robust route) | grid (README, "Evaluators")
    evaluator: Evaluator = "auto"

    @field_validator("evaluator", mode="before")
    @classmethod
    def _one_exact_evaluator(cls, v: Any) -> Any:
        # a stored job's config (jobs.parquet:config_json) may name one of RETIRED_EVALUATORS, whose
        # checks the exact evaluator makes itself: read as exact (a written config is refused by the
        # loader, check_retired_evaluator)
        return "exact" if v in RETIRED_EVALUATORS else v

    _source: dict[str, Any] | None = PrivateAttr(default=None)

    @model_validator(mode="wrap")
    @classmethod
    def _keep_source(cls, data: Any, handler: Any) -> Config:
        model = handler(data)
        if isinstance(data, dict):
            model._source = copy.deepcopy(data)
        return model

    @field_validator("vehicle", mode="before")
    @classmethod
    def _vehicle_preset(cls, v: Any) -> Any:
        if isinstance(v, str):
            return {"preset": v}
        if not isinstance(v, dict | VehicleConfig):
            fail(
                f"a preset name ({', '.join(VEHICLE_PRESETS)}) or a mapping {{preset: paper, ms: '1659 kg'}}"
            )
        return v

    @field_validator("evaluate", mode="after")
    @classmethod
    def _unique_conditions(cls, v: list[EvaluateCondition]) -> list[EvaluateCondition]:
        seen: set[str] = set()
        for i, c in enumerate(v):
            if c.name in seen:
                fail("a unique condition name", subpath=f"{i}.name", value=c.name)
            seen.add(c.name)
        return v

    @model_validator(mode="after")
    def _exact_needs_rational_road(self) -> Config:
        if self.evaluator in EXACT_EVALUATORS:
            roads = [("road.model", self.road.model)] + [
                (f"evaluate.{i}.road.model", c.road.model)
                for i, c in enumerate(self.evaluate)
                if c.road is not None and c.road.model is not None
            ]
            for where, model in roads:
                if model == "iso8608":
                    fail(
                        f"a rational road (filtered, eq17) for evaluator {self.evaluator!r}, "
                        "or evaluator auto/grid",
                        subpath=where,
                        value=model,
                    )
        return self

    @model_validator(mode="after")
    def _nested_searches_fit_the_family(self) -> Config:
        lay = self.suspension.layout
        static = isinstance(lay, PositiveRealSpec) and lay.positive_real.static == "spring"
        spec = lay if isinstance(lay, PositiveRealSpec) else self.suspension.network
        family = isinstance(spec, PositiveRealSpec)
        # only the factored parametrisation embeds a lower degree (PositiveRealFamily.embed)
        nests = family and spec.positive_real.parametrisation == "factors"
        opt = self.optimise
        if opt.nested is None:  # the bound's default strategy: the nested ladder and every search
            object.__setattr__(opt, "nested", nests)
        if opt.nested and family and not nests:
            fail(
                "optimise.nested: false with parametrisation 'coefficients' (only 'factors' nests)",
                subpath="optimise.nested",
                value=True,
            )
        if opt.nested_searches is None:
            kinds = [k for k in DEFAULT_NESTED_SEARCHES if not (static and k == "pole_at_zero")]
            object.__setattr__(opt, "nested_searches", kinds if (family and opt.nested) else [])
        if opt.nested_searches and not opt.nested:
            fail(
                "optimise.nested: true (the searches start from the lower-degree optimum)",
                subpath="optimise.nested_searches",
                value=opt.nested_searches,
            )
        if static and "pole_at_zero" in self.optimise.nested_searches:
            fail(
                "pole_at_infinity only: with a static spring the strut's k/s is fixed (no pole at 0 to add)",
                subpath="optimise.nested_searches",
                value=self.optimise.nested_searches,
            )
        return self

    @model_validator(mode="after")
    def _matrix(self) -> Config:
        owners: dict[str, str] = {}
        for where, group in [("sweep", self.sweep)] + [
            (f"zip.{i}", g) for i, g in enumerate(self.zip_groups)
        ]:
            lengths = {len(v) for v in group.values()}
            if where != "sweep" and len(lengths) > 1:
                fail(
                    "lists of one length in a zip group (paths in a group vary together)",
                    subpath=where,
                    value={k: len(v) for k, v in group.items()},
                )
            for path in group:
                head = path.split(".", 1)[0]
                if head in ("sweep", "zip", "name"):
                    fail(
                        f"a config path to vary; {head!r} cannot be swept",
                        subpath=f"{where}.{path}",
                        value=path,
                    )
                for other, other_where in owners.items():
                    if path == other or path.startswith(other + ".") or other.startswith(path + "."):
                        fail(
                            f"each path varied in one place only (also in {other_where}: {other})",
                            subpath=f"{where}.{path}",
                            value=path,
                        )
                owners[path] = where
        return self

    @model_validator(mode="after")
    def _optimised_elements(self) -> Config:
        """Network elements without named bounds take their kind's; an element without a value must be
        optimised."""
        sus, opt = self.suspension, self.optimise
        layout = sus.layout_netlist()
        net = sus.network_netlist() if any(e.kind == "m" for e in layout.elements) else None
        for e in net.elements if net is not None else ():
            if e.name not in opt.bounds and e.kind in opt.kind_bounds:
                opt.bounds[e.name] = opt.kind_bounds[e.kind]
                opt.scaling.setdefault(e.name, "log")
        for name, kind in sus._missing:
            if opt.bounds.get(name) is None:
                fail(
                    f"a value for element {name} ({SI_UNITS[KIND_DIMENSIONS[kind]]}): the netlist gives "
                    "none and it is not optimised (no bounds in optimise.bounds)",
                    subpath=f"suspension.values.{name}",
                    value=None,
                )
        if self.structures is not None:
            for where, group in [("sweep", self.sweep)] + [
                (f"zip.{i}", g) for i, g in enumerate(self.zip_groups)
            ]:
                for path in group:
                    if path == "suspension.network" or path.startswith("suspension.network."):
                        fail(
                            "the network set by 'structures' only (one job per network)",
                            subpath=f"{where}.{path}",
                            value=path,
                        )
        return self

    @model_serializer(mode="wrap")
    def _no_structures(self, handler: Any) -> dict[str, Any]:
        out = handler(self)
        if out.get("structures") is None:  # an expanded job has none; keeps job ids of plain configs
            out.pop("structures", None)
        if out.get("routes") is None:
            out.pop("routes", None)
        return out

    def __eq__(self, other: object) -> bool:  # the raw source is not part of a config's identity
        if not isinstance(other, Config):
            return NotImplemented
        return self.model_dump(mode="json") == other.model_dump(mode="json")

    __hash__ = None  # type: ignore[assignment]

    @property
    def source(self) -> dict[str, Any]:
        """The raw mapping this config was validated from (after ``--set`` overrides), or its dump."""
        if self._source is not None:
            return copy.deepcopy(self._source)
        return self.model_dump(mode="json")

    @property
    def is_matrix(self) -> bool:
        return bool(self.sweep or self.zip_groups)

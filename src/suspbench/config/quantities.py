"""Physical quantities in configs: a small, exact unit parser with dimension checking.

Why not a units library (pint, astropy.units, unyt)?

* **Tiny.** Configs need perhaps twenty units (m, g, s, A, K, N, J, W, V, ohm, S, F, H, Hz, rad, min, h and
  SI prefixes) and products, quotients and integer powers of them. That is ~200 lines here, against a
  dependency with its own registry file, parser and release cycle.
* **Exact.** Numbers and unit factors are kept as :class:`fractions.Fraction` until the very end, so
  ``"20 km/h"`` is exactly 50/9 m/s rounded once to the nearest float (``== 20 / 3.6``), ``"1.5 kN*s/m"``
  is exactly 1500.0 and ``"18.8 mH"`` is the float nearest to 0.0188. A float-factor registry multiplies
  rounded factors and can be off in the last bit, which would change job ids (they hash the SI values).
* **No start-up cost.** pint builds its registry on import (~0.3 s); configs are loaded in every worker
  process and by every CLI command.
* **Dimension check by SI exponent vectors.** A unit is a factor and a vector of exponents of the SI base
  units (m, kg, s, A, K); a quantity has the wanted dimension when the vectors are equal. Radians are
  dimensionless (so ``N*m/A == V*s/rad``), as in SI.

Grammar (case-sensitive, as SI symbols are)::

    quantity := number [unit-expression]          "20 km/h", "256e-6 m^3", "1.5kN*s/m", "3"
    unit-expression := factor (('*' | '·' | '/' | whitespace) factor)*     left-associative: a/b*c = (a/b)*c
    factor := ( unit | '1' | '(' unit-expression ')' ) [('^' | '**') integer | superscript]
                                                          "m^2", "s**-1", "m²", "1/m"
    unit := [prefix] symbol   prefixes p n u µ μ m c k M G on m g s A K N J W V Pa ohm Ω S F H Hz rad

``min``, ``h``, ``deg`` and ``%`` take no prefix; ``km/h`` is simply ``km`` / ``h``. A bare number (a YAML
int/float, or a numeric string) is taken as already being in SI.

:func:`parse_spice_value` reads netlist values: a SPICE number (``8m``, ``2.9k``, ``1meg``, ``10u``; the
suffix is case-insensitive as in SPICE) or, failing that, a quantity with units (``8 mF``, ``2.9 kohm``)
whose dimension must match the element letter.
"""

from __future__ import annotations

import math
import re
from fractions import Fraction

from suspbench.errors import ConfigError, UserError

Dim = tuple[int, int, int, int, int]  # exponents of m, kg, s, A, K
_BASE_SYMBOLS = ("m", "kg", "s", "A", "K")
_ZERO: Dim = (0, 0, 0, 0, 0)

#: Named dimensions (SI exponent vectors over m, kg, s, A, K).
DIMENSIONS: dict[str, Dim] = {
    "length": (1, 0, 0, 0, 0),
    "mass": (0, 1, 0, 0, 0),
    "time": (0, 0, 1, 0, 0),
    "speed": (1, 0, -1, 0, 0),
    "stiffness": (0, 1, -2, 0, 0),  # N/m
    "damping": (0, 1, -1, 0, 0),  # N*s/m
    "inertance": (0, 1, 0, 0, 0),  # kg (force per relative acceleration)
    "resistance": (2, 1, -3, -2, 0),
    "capacitance": (-2, -1, 4, 2, 0),
    "inductance": (2, 1, -2, -2, 0),
    "inertia": (2, 1, 0, 0, 0),  # kg*m^2
    "torque_constant": (2, 1, -2, -1, 0),  # N*m/A == V*s/rad
    "frequency": (0, 0, -1, 0, 0),
    "spatial_frequency": (-1, 0, 0, 0, 0),  # cycles/m
    "dimensionless": _ZERO,
    "psd_displacement": (3, 0, 0, 0, 0),  # m^3 (m^2 per cycle/m)
    "angle": _ZERO,
    "acceleration": (1, 0, -2, 0, 0),
    "force": (1, 1, -2, 0, 0),
}

#: An example per dimension, for error messages.
EXAMPLES: dict[str, str] = {
    "length": "50 mm",
    "mass": "1659 kg",
    "time": "3 s",
    "speed": "20 km/h",
    "stiffness": "192 kN/m",
    "damping": "1.5 kN*s/m",
    "inertance": "308 kg",
    "resistance": "2908 ohm",
    "capacitance": "8 mF",
    "inductance": "18.8 mH",
    "inertia": "1088 kg*m^2",
    "torque_constant": "0.98 N*m/A",
    "frequency": "10 Hz",
    "spatial_frequency": "0.011 1/m",
    "dimensionless": "0.5",
    "psd_displacement": "256e-6 m^3",
    "angle": "0.1 rad",
    "acceleration": "9.81 m/s^2",
    "force": "1.2 kN",
}

#: The SI unit each dimension is stored in (for display).
SI_UNITS: dict[str, str] = {
    "length": "m",
    "mass": "kg",
    "time": "s",
    "speed": "m/s",
    "stiffness": "N/m",
    "damping": "N*s/m",
    "inertance": "kg",
    "resistance": "ohm",
    "capacitance": "F",
    "inductance": "H",
    "inertia": "kg*m^2",
    "torque_constant": "N*m/A",
    "frequency": "Hz",
    "spatial_frequency": "1/m",
    "dimensionless": "",
    "psd_displacement": "m^3",
    "angle": "rad",
    "acceleration": "m/s^2",
    "force": "N",
}

#: Netlist element letter -> dimension of its value (physics.netlist kinds).
KIND_DIMENSIONS: dict[str, str] = {
    "R": "resistance",
    "L": "inductance",
    "C": "capacitance",
    "k": "stiffness",
    "c": "damping",
    "b": "inertance",
}

#: Plausibility ceilings (SI) per element kind, for a car's suspension strut and the network on its motor
#: terminals. A value above its ceiling is an error: it is almost surely a unit slip, and the commonest is
#: mega for milli (``"8 MF"`` = 8e6 F for 8 mF, ``"100 MH"`` for 100 mH, SPICE ``8meg`` for ``8m``). For
#: the kinds whose usual prefix is milli (:data:`MILLI_TRAPS`) the message suggests the milli reading when
#: that is plausible. The ceilings are generous, 100 to 2e5 times the paper's values and bounds (C <= 10 mF,
#: L <= 100 mH, R <= 5 kohm, k_r = 22 kN/m, c_r = 1.5 kN*s/m, b = 308 kg), so no physical design is refused.
#: Resistance gets no milli hint: both mohm (a short) and Mohm (an open circuit) are legitimate values.
#: Checked by :func:`parse_quantity` and :func:`parse_spice_value`, so element values, bounds, netlist
#: values and the vehicle's fields of these dimensions all get it. Mass, length and time have ceilings too
#: (the vehicle's masses and lengths, the pulse, the road test's durations); speed, frequency, stiffness
#: of the tyre and inertia are not written with milli/mega prefixes in practice (km/h, Hz, kN/m, kg m^2).
PLAUSIBLE_MAX: dict[str, float] = {
    "capacitance": 1.0,  # F: 100 x Eq. 16's 10 mF
    "inductance": 100.0,  # H: 1000 x Eq. 16's 100 mH
    "resistance": 1e9,  # ohm: 1 Gohm is an open circuit (leave the element out instead)
    "stiffness": 1e9,  # N/m: stiffer than a steel strut rod; 'rigid' links still fit
    "damping": 1e7,  # N*s/m
    "inertance": 1e5,  # kg: 100 t
    # the vehicle, the pulse and the road test: the same slip in other units
    "mass": 1e5,  # kg: 100 t (a sprung mass of "1659 Mg"); no milli hint: "1659 mg" is no likelier
    "length": 1e3,  # m: the lead P = 5 mm and the bump's 50 mm are written in mm ("5 Mm" = 5e6 m)
    "time": 1e5,  # s: about a day; a time step or settle time of "1 Ms" is one of "1 ms"
}

_PREFIXES: dict[str, Fraction] = {
    "p": Fraction(1, 10**12),
    "n": Fraction(1, 10**9),
    "u": Fraction(1, 10**6),
    "µ": Fraction(1, 10**6),  # U+00B5 micro sign
    "μ": Fraction(1, 10**6),  # U+03BC Greek mu
    "m": Fraction(1, 1000),
    "c": Fraction(1, 100),
    "k": Fraction(1000),
    "M": Fraction(10**6),
    "G": Fraction(10**9),
}

_OHM: Dim = (2, 1, -3, -2, 0)
# symbol -> (factor, dimension, takes a prefix)
_UNITS: dict[str, tuple[Fraction | float, Dim, bool]] = {
    "m": (Fraction(1), (1, 0, 0, 0, 0), True),
    "g": (Fraction(1, 1000), (0, 1, 0, 0, 0), True),
    "s": (Fraction(1), (0, 0, 1, 0, 0), True),
    "A": (Fraction(1), (0, 0, 0, 1, 0), True),
    "K": (Fraction(1), (0, 0, 0, 0, 1), True),
    "N": (Fraction(1), (1, 1, -2, 0, 0), True),
    "J": (Fraction(1), (2, 1, -2, 0, 0), True),
    "W": (Fraction(1), (2, 1, -3, 0, 0), True),
    "V": (Fraction(1), (2, 1, -3, -1, 0), True),
    "Pa": (Fraction(1), (-1, 1, -2, 0, 0), True),
    "ohm": (Fraction(1), _OHM, True),
    "\u03a9": (Fraction(1), _OHM, True),  # Greek capital omega
    "\u2126": (Fraction(1), _OHM, True),  # ohm sign
    "S": (Fraction(1), (-2, -1, 3, 2, 0), True),
    "F": (Fraction(1), (-2, -1, 4, 2, 0), True),
    "H": (Fraction(1), (2, 1, -2, -2, 0), True),
    "Hz": (Fraction(1), (0, 0, -1, 0, 0), True),
    "rad": (Fraction(1), _ZERO, True),
    "min": (Fraction(60), (0, 0, 1, 0, 0), False),
    "h": (Fraction(3600), (0, 0, 1, 0, 0), False),
    "deg": (math.pi / 180.0, _ZERO, False),  # the one inexact factor
    "%": (Fraction(1, 100), _ZERO, False),
}

_MAX_DECIMAL_EXPONENT = 400  # guards Fraction("1e999999999") (a 10**999999999 integer)
_MAX_POWER = 12
_MAX_LENGTH = 200

_NUMBER_RE = re.compile(r"\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)")
_TOKEN_RE = re.compile(r"\s*(\*\*|[*/^()·⋅]|[+-]?\d+|[⁻⁺]?[⁰¹²³⁴⁵⁶⁷⁸⁹]+|[A-Za-zµμ\u03a9\u2126%]+)")
_SUPERSCRIPT = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺", "0123456789-+")


class ImplausibleValue(ConfigError):
    """A value above its kind's :data:`PLAUSIBLE_MAX` (the message suggests the milli reading)."""


class UnitSyntaxError(ValueError):
    """A quantity string that could not be read (the message says why)."""


def _mul(a: Dim, b: Dim, sign: int = 1) -> Dim:
    return tuple(x + sign * y for x, y in zip(a, b, strict=True))  # type: ignore[return-value]


def _pow(a: Dim, p: int) -> Dim:
    return tuple(x * p for x in a)  # type: ignore[return-value]


def _exact_number(text: str) -> Fraction:
    mant, _, exp = text.lower().partition("e")
    if exp and abs(int(exp)) > _MAX_DECIMAL_EXPONENT:
        raise UnitSyntaxError(f"exponent {exp} out of range")
    return Fraction(text)


def _lookup(symbol: str) -> tuple[Fraction | float, Dim]:
    if symbol in _UNITS:
        factor, dim, _ = _UNITS[symbol]
        return factor, dim
    prefix, rest = symbol[:1], symbol[1:]
    if prefix in _PREFIXES and rest in _UNITS and _UNITS[rest][2]:
        factor, dim, _ = _UNITS[rest]
        return _PREFIXES[prefix] * factor, dim
    raise UnitSyntaxError(f"unknown unit {symbol!r}")


class _Parser:
    def __init__(self, text: str):
        self.tokens: list[str] = []
        pos = 0
        text = text.rstrip()
        while pos < len(text):
            m = _TOKEN_RE.match(text, pos)
            if not m or m.end() == pos:
                raise UnitSyntaxError(f"cannot read {text[pos:].strip()!r}")
            self.tokens.append(m.group(1))
            pos = m.end()
        self.i = 0

    def peek(self) -> str | None:
        return self.tokens[self.i] if self.i < len(self.tokens) else None

    def take(self) -> str:
        tok = self.peek()
        if tok is None:
            raise UnitSyntaxError("unexpected end of unit")
        self.i += 1
        return tok

    def expression(self) -> tuple[Fraction | float, Dim]:
        factor, dim = self.factor()
        while True:
            tok = self.peek()
            if tok in ("*", "·", "⋅", "/"):
                self.take()
                f2, d2 = self.factor()
                if tok == "/":
                    factor, dim = factor / f2, _mul(dim, d2, -1)
                else:
                    factor, dim = factor * f2, _mul(dim, d2)
            elif tok is not None and tok != ")":  # implicit multiplication: "N m"
                f2, d2 = self.factor()
                factor, dim = factor * f2, _mul(dim, d2)
            else:
                return factor, dim

    def factor(self) -> tuple[Fraction | float, Dim]:
        tok = self.take()
        if tok == "(":
            factor, dim = self.expression()
            if self.take() != ")":
                raise UnitSyntaxError("missing ')'")
        elif tok == "1":  # "1/m", "1/s"
            factor, dim = Fraction(1), _ZERO
        elif tok[0].isalpha() or tok[0] in "µμ\u03a9\u2126%":
            factor, dim = _lookup(tok)
        else:
            raise UnitSyntaxError(f"expected a unit, found {tok!r}")
        nxt = self.peek()
        if nxt in ("^", "**"):
            self.take()
            power = self.take()
            if power == "(":
                power = self.take()
                if self.take() != ")":
                    raise UnitSyntaxError("missing ')' after the exponent")
            if not re.fullmatch(r"[+-]?\d+", power):
                raise UnitSyntaxError(f"exponent {power!r} is not an integer")
            factor, dim = self._power(factor, dim, int(power))
        elif nxt is not None and nxt[0] in "⁻⁺⁰¹²³⁴⁵⁶⁷⁸⁹":
            self.take()
            factor, dim = self._power(factor, dim, int(nxt.translate(_SUPERSCRIPT)))
        return factor, dim

    @staticmethod
    def _power(factor: Fraction | float, dim: Dim, p: int) -> tuple[Fraction | float, Dim]:
        if abs(p) > _MAX_POWER:
            raise UnitSyntaxError(f"exponent {p} out of range")
        return factor**p, _pow(dim, p)


def parse_unit(text: str) -> tuple[Fraction | float, Dim]:
    """A unit expression -> (exact SI factor, SI exponent vector). ``"km/h"`` -> (Fraction(5, 18), speed)."""
    if not isinstance(text, str) or len(text) > _MAX_LENGTH:
        raise UnitSyntaxError("not a unit string")
    text = text.strip()
    if not text:
        return Fraction(1), _ZERO
    p = _Parser(text)
    factor, dim = p.expression()
    if p.peek() is not None:
        raise UnitSyntaxError(f"unexpected {p.peek()!r}")
    return factor, dim


def parse_text(text: str) -> tuple[float, Dim | None]:
    """A quantity string -> (SI float, dimension vector, or None for a bare number taken as SI).

    Raises :class:`UnitSyntaxError`.
    """
    if len(text) > _MAX_LENGTH:
        raise UnitSyntaxError("too long")
    m = _NUMBER_RE.match(text)
    if not m:
        raise UnitSyntaxError("it does not start with a number")
    number = _exact_number(m.group(1))
    rest = text[m.end() :].strip()
    factor, dim = parse_unit(rest) if rest else (Fraction(1), None)
    try:
        value = float(number * factor)
    except OverflowError:
        raise UnitSyntaxError("the value is out of range") from None
    return value, dim


def describe_dimension(dim: Dim) -> str:
    """A name for a dimension vector (``"a mass"``), or its SI base form (``"kg*m/s^3"``)."""
    for name, d in DIMENSIONS.items():
        if d == dim and name not in ("inertance", "angle"):
            return name
    num = [f"{s}^{e}" if e != 1 else s for s, e in zip(_BASE_SYMBOLS, dim, strict=True) if e > 0]
    den = [f"{s}^{-e}" if e != -1 else s for s, e in zip(_BASE_SYMBOLS, dim, strict=True) if e < 0]
    out = "*".join(num) or "1"
    if den:
        out += "/" + ("*".join(den) if len(den) == 1 else "(" + "*".join(den) + ")")
    return f"units of {out}"


_DISPLAY = {"dimensionless": "plain number", "psd_displacement": "displacement PSD Gd(n0)"}


def expected_text(dimension: str) -> str:
    """``"a speed such as '20 km/h'"``."""
    name = _DISPLAY.get(dimension, dimension.replace("_", " "))
    article = "an" if name[0] in "aeiou" else "a"
    return f"{article} {name} such as '{EXAMPLES[dimension]}'"


def parse_quantity(
    value: object,
    dimension: str,
    path: str,
    *,
    nonnegative: bool = False,
    positive: bool = False,
) -> float:
    """A config value -> SI float of the given named dimension.

    ``value`` is a bare number (taken as SI), a numeric string (``"1e-3"``: YAML reads that as a string) or a
    string with units (``"20 km/h"``). Booleans, non-finite numbers, unreadable strings, a wrong dimension and
    (with ``nonnegative`` / ``positive``) a value out of range raise
    ``UserError(path, value, "a <dimension> such as '<example>'...")``.
    """
    if dimension not in DIMENSIONS:
        raise ValueError(f"unknown dimension {dimension!r}")
    expected = expected_text(dimension)
    if isinstance(value, bool) or value is None:
        raise ConfigError(path, value, expected)
    if isinstance(value, int | float):
        try:
            si = float(value)
        except OverflowError:
            raise ConfigError(path, value, expected + " (the number is out of range)") from None
    elif isinstance(value, str):
        try:
            si, dim = parse_text(value)
        except UnitSyntaxError as err:
            raise ConfigError(path, value, f"{expected} ({err})") from None
        except (ValueError, ZeroDivisionError, OverflowError):
            raise ConfigError(path, value, expected) from None
        if dim is not None and dim != DIMENSIONS[dimension]:
            raise ConfigError(path, value, f"{expected} (that is {_article(describe_dimension(dim))})")
        if dimension in ("frequency", "spatial_frequency") and "rad" in value:
            raise ConfigError(path, value, f"{expected} (in cycles, not rad: rad/s would be off by 2 pi)")
    else:
        raise ConfigError(path, value, expected)
    if not math.isfinite(si):
        raise ConfigError(path, value, f"{expected} (a finite value)")
    if positive and not si > 0:
        raise ConfigError(path, value, f"{expected}, > 0")
    if nonnegative and not si >= 0:
        raise ConfigError(path, value, f"{expected}, >= 0")
    check_plausible(si, dimension, value, path)
    return si


#: Dimensions whose usual prefix is milli (mF, mH), so that a mega there is most likely a milli.
MILLI_TRAPS: frozenset[str] = frozenset({"capacitance", "inductance", "length", "time"})


def _milli_reading(value: object, dimension: str) -> str | None:
    """``"8 MF"`` -> ``"8 mF"``, ``"8meg"`` -> ``"8m"``: the text with mega read as milli, if that parses."""
    if not isinstance(value, str) or dimension not in MILLI_TRAPS:
        return None
    text = value.strip()
    spice = _SPICE_RE.fullmatch(text)
    if spice:
        number, suffix = spice.groups()
        return f"{number}m" if suffix and suffix.lower() == "meg" else None
    m = _NUMBER_RE.match(text)
    if not m:
        return None
    unit = text[m.end() :]
    alt = re.sub(r"(?<![A-Za-z])M(?=[A-Za-z\u03a9\u2126])", "m", unit, count=1)
    if alt == unit:
        return None
    candidate = text[: m.end()] + alt
    try:
        si, dim = parse_text(candidate)
    except (UnitSyntaxError, ValueError, ZeroDivisionError, OverflowError):
        return None
    return candidate if dim == DIMENSIONS[dimension] and 0 <= si <= PLAUSIBLE_MAX[dimension] else None


def check_plausible(si: float, dimension: str, value: object, path: str) -> None:
    """Raise a UserError for an SI value above :data:`PLAUSIBLE_MAX` of its dimension (a unit slip)."""
    ceiling = PLAUSIBLE_MAX.get(dimension)
    if ceiling is None or si <= ceiling:
        return
    unit = SI_UNITS[dimension]
    hint = _milli_reading(value, dimension)
    why = f"did you mean '{hint}'?" if hint else "check the units"
    raise ImplausibleValue(
        path,
        value,
        f"{_article(dimension)} of at most {ceiling:g} {unit} ({si:g} {unit} is implausible: {why})",
    )


def _article(name: str) -> str:
    if name.startswith("units of"):
        return name
    if name == "dimensionless":
        return "a plain number"
    return ("an " if name[0] in "aeiou" else "a ") + name.replace("_", " ")


def convert(si_value: float, unit: str) -> float:
    """An SI value expressed in ``unit`` (for display): ``convert(0.008, "mF") == 8.0``."""
    factor, _ = parse_unit(unit)
    return float(si_value / factor) if isinstance(factor, float) else float(Fraction(si_value) / factor)


# --------------------------------------------------------------------------- SPICE values

_SPICE_SUFFIX: dict[str, Fraction] = {
    "f": Fraction(1, 10**15),
    "p": Fraction(1, 10**12),
    "n": Fraction(1, 10**9),
    "u": Fraction(1, 10**6),
    "µ": Fraction(1, 10**6),
    "μ": Fraction(1, 10**6),
    "m": Fraction(1, 1000),
    "k": Fraction(1000),
    "meg": Fraction(10**6),
    "g": Fraction(10**9),
    "t": Fraction(10**12),
}
_SPICE_RE = re.compile(r"([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)(meg|[fpnuµμmkgt])?", re.IGNORECASE)


def parse_spice_value(text: str, kind_letter: str, path: str) -> float:
    """A netlist element value -> SI float (>= 0).

    * a SPICE number: ``8m``, ``18.8m``, ``2.9k``, ``1meg``, ``10u``, ``1n``, ``3.3e-3`` (suffix
      case-insensitive, as in SPICE, so ``2.9K`` = 2900 and ``1MEG`` = 1e6). A bare uppercase ``M`` is
      rejected: SPICE reads it as milli, most people mean mega; write ``m`` or ``meg``;
    * otherwise a quantity with units, checked against the element letter's dimension
      (R ohm, L H, C F, k N/m, c N*s/m, b kg): ``8 mF``, ``2.9 kohm``, ``10uF``.

    Negative and non-finite values are errors (passive elements). ``m`` elements take no value.
    """
    if kind_letter not in KIND_DIMENSIONS:
        raise ConfigError(path, text, f"no value: element kind {kind_letter!r} takes none")
    dimension = KIND_DIMENSIONS[kind_letter]
    if isinstance(text, int | float) and not isinstance(text, bool):
        return parse_quantity(text, dimension, path, nonnegative=True)
    if not isinstance(text, str):
        raise ConfigError(path, text, f"{expected_text(dimension)} or a SPICE value such as '8m'")
    t = text.strip()
    m = _SPICE_RE.fullmatch(t)
    if m:
        number, suffix = m.groups()
        if suffix == "M":
            raise ConfigError(path, text, "'m' (milli) or 'meg' (mega): a bare 'M' is ambiguous in SPICE")
        try:
            value = float(_exact_number(number) * (_SPICE_SUFFIX[suffix.lower()] if suffix else 1))
        except (UnitSyntaxError, OverflowError):
            value = math.inf
        if not math.isfinite(value) or value < 0:
            raise ConfigError(path, text, f"{expected_text(dimension)}, finite and >= 0")
        check_plausible(value, dimension, text, path)
        return value
    try:
        return parse_quantity(t, dimension, path, nonnegative=True)
    except ImplausibleValue:
        raise
    except UserError as err:
        raise ConfigError(path, text, f"{err.expected}, or a SPICE value such as '8m' or '2.9k'") from None

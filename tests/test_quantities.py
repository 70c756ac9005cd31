"""Known answers for the unit parser (exact SI conversions, dimension checks) and SPICE values."""

from __future__ import annotations

import math
from fractions import Fraction

import pytest

from suspbench.config.quantities import (
    DIMENSIONS,
    EXAMPLES,
    KIND_DIMENSIONS,
    MILLI_TRAPS,
    PLAUSIBLE_MAX,
    SI_UNITS,
    ImplausibleValue,
    convert,
    describe_dimension,
    parse_quantity,
    parse_spice_value,
    parse_unit,
)
from suspbench.errors import UserError

EXACT = [
    ("20 km/h", "speed", 20 / 3.6),
    ("20 km/h", "speed", 50 / 9),
    ("72 km/h", "speed", 20.0),
    ("15 m/s", "speed", 15.0),
    ("8 mF", "capacitance", 0.008),
    ("18.8 mH", "inductance", 0.0188),
    ("2908 ohm", "resistance", 2908.0),
    ("2.9 kohm", "resistance", 2900.0),
    ("2.9 kΩ", "resistance", 2900.0),  # Greek capital omega
    ("2.9 k\u2126", "resistance", 2900.0),  # ohm sign
    ("1.5 kN*s/m", "damping", 1500.0),
    ("1.5 kN·s/m", "damping", 1500.0),
    ("192 kN/m", "stiffness", 192000.0),
    ("5 mm", "length", 0.005),
    ("50 mm", "length", 0.05),
    ("10 cm", "length", 0.1),
    ("1659 kg", "mass", 1659.0),
    ("308 kg", "inertance", 308.0),
    ("1 N*s^2/m", "inertance", 1.0),
    ("1088 kg*m^2", "inertia", 1088.0),
    ("1088 kg m^2", "inertia", 1088.0),
    ("1088 kg·m²", "inertia", 1088.0),
    ("256e-6 m^3", "psd_displacement", 256e-6),
    ("0.98 N*m/A", "torque_constant", 0.98),
    ("0.98 V*s/rad", "torque_constant", 0.98),
    ("3 s", "time", 3.0),
    ("0.5 ms", "time", 0.0005),
    ("3 min", "time", 180.0),
    ("1 h", "time", 3600.0),
    ("10 Hz", "frequency", 10.0),
    ("2 kHz", "frequency", 2000.0),
    ("3 s^-1", "frequency", 3.0),
    ("3 1/s", "frequency", 3.0),
    ("0.011 1/m", "spatial_frequency", 0.011),
    ("1 uF", "capacitance", 1e-6),
    ("1 µF", "capacitance", 1e-6),  # micro sign
    ("1 μF", "capacitance", 1e-6),  # Greek mu
    ("100 nF", "capacitance", 1e-7),
    ("5 pF", "capacitance", 5e-12),
    ("2 MΩ", "resistance", 2e6),
    ("1 GHz", "frequency", 1e9),
    ("250 g", "mass", 0.25),
    ("1 kg/(s^2)", "stiffness", 1.0),
    ("1 kg*s**-2", "stiffness", 1.0),
    ("20km/h", "speed", 50 / 9),
    ("  20   km / h  ", "speed", 50 / 9),
    ("50 %", "dimensionless", 0.5),
    ("2 mrad", "angle", 0.002),
    ("1 kPa*m", "stiffness", 1000.0),
    ("1e3 N/m", "stiffness", 1000.0),
    ("1e-3", "speed", 0.001),  # a numeric string is SI (YAML reads 1e-3 as a string)
    (7, "length", 7.0),
    (0.25, "dimensionless", 0.25),
]


@pytest.mark.parametrize(("text", "dimension", "expected"), EXACT)
def test_exact_conversions(text, dimension, expected):
    got = parse_quantity(text, dimension, "x")
    assert isinstance(got, float)
    assert got == expected  # exact, not approx


def test_exact_where_naive_float_arithmetic_is_not():
    # 4.2 * 1e-3 == 0.004200000000000001 in floats; the parser rounds the exact 42/10000 once.
    assert 4.2 * 1e-3 != 0.0042
    assert parse_quantity("4.2 mF", "capacitance", "x") == 0.0042
    assert parse_quantity("1.1 mm", "length", "x") == 0.0011
    assert parse_unit("km/h") == (Fraction(5, 18), DIMENSIONS["speed"])


def test_degree_is_the_one_inexact_factor():
    assert parse_quantity("180 deg", "angle", "x") == pytest.approx(math.pi, rel=1e-15)


@pytest.mark.parametrize(
    ("text", "dimension", "found"),
    [
        ("5 kg", "speed", "a mass"),
        ("20 km/h", "mass", "a speed"),
        ("8 mH", "capacitance", "an inductance"),
        ("1.5 kN*s/m", "stiffness", "a damping"),
        ("192 kN/m", "damping", "a stiffness"),
        ("1 kg*m", "inertia", "units of m*kg"),
        ("3 m", "dimensionless", "a length"),
        ("0.98 N*m", "torque_constant", "units of m^2*kg/s^2"),
    ],
)
def test_wrong_dimension_is_an_error(text, dimension, found):
    with pytest.raises(UserError) as exc:
        parse_quantity(text, dimension, "road.speed")
    err = exc.value
    assert err.path == "road.speed"
    assert err.value == text
    assert err.expected.startswith(f"a{'n' if dimension[0] in 'aeiou' else ''} ")
    assert f"such as '{EXAMPLES[dimension]}'" in err.expected
    assert f"that is {found}" in err.expected
    assert "\n" not in str(err)


@pytest.mark.parametrize(
    "value",
    [
        "fast",
        "5 furlongs",
        "5 kg/",
        "5 (kg",
        "5 kg^x",
        "5 kg^1.5",
        "km/h",
        "",
        "5 5",
        "1e999 m",
        "1 m^999999",
        "x" * 500,
        True,
        None,
        [1, 2],
        {"a": 1},
        float("nan"),
        float("inf"),
        10**400,
    ],
)
def test_unreadable_values_are_user_errors(value):
    with pytest.raises(UserError) as exc:
        parse_quantity(value, "length", "pulse.height")
    assert exc.value.path == "pulse.height"
    assert "a length such as '50 mm'" in exc.value.expected


def test_sign_checks():
    assert parse_quantity("-3 m", "length", "x") == -3.0
    with pytest.raises(UserError, match=">= 0"):
        parse_quantity("-3 m", "length", "x", nonnegative=True)
    with pytest.raises(UserError, match="> 0"):
        parse_quantity(0, "speed", "x", positive=True)
    assert parse_quantity(0, "speed", "x", nonnegative=True) == 0.0


def test_radians_are_not_accepted_as_cycles():
    with pytest.raises(UserError, match="2 pi"):
        parse_quantity("10 rad/s", "frequency", "x")


def test_every_dimension_has_a_parseable_example():
    for name, example in EXAMPLES.items():
        assert parse_quantity(example, name, "x") > 0


def test_describe_and_convert():
    assert describe_dimension(DIMENSIONS["speed"]) == "speed"
    assert describe_dimension((1, 1, -3, 0, 0)) == "units of m*kg/s^3"
    assert convert(0.008, "mF") == 8.0
    assert convert(50 / 9, "km/h") == 20.0
    assert convert(1500.0, "kN*s/m") == 1.5


@pytest.mark.parametrize(
    ("text", "kind", "expected"),
    [
        ("8m", "C", 8e-3),
        ("18.8m", "L", 0.0188),
        ("2.9k", "R", 2900.0),
        ("2.9K", "R", 2900.0),
        ("1meg", "R", 1e6),
        ("1MEG", "R", 1e6),
        ("10u", "C", 1e-5),
        ("1n", "C", 1e-9),
        ("3.3e-3", "C", 3.3e-3),
        ("2908", "R", 2908.0),
        ("0", "R", 0.0),
        ("8 mF", "C", 8e-3),
        ("10uF", "C", 1e-5),
        ("18.8 mH", "L", 0.0188),
        ("2.9 kohm", "R", 2900.0),
        ("22 kN/m", "k", 22000.0),
        ("1.5k", "c", 1500.0),
        ("308", "b", 308.0),
        (2908, "R", 2908.0),
    ],
)
def test_spice_values(text, kind, expected):
    assert parse_spice_value(text, kind, "line 1 (X)") == expected


@pytest.mark.parametrize(
    ("text", "kind", "fragment"),
    [
        ("8 mH", "C", "that is an inductance"),
        ("1M", "R", "ambiguous"),
        ("-1k", "R", ">= 0"),
        ("-3 ohm", "R", ">= 0"),
        ("abc", "R", "SPICE value"),
        ("1e999", "R", ">= 0"),
        ("1k", "m", "takes none"),
        ("1k", "X", "takes none"),
    ],
)
def test_spice_value_errors(text, kind, fragment):
    with pytest.raises(UserError) as exc:
        parse_spice_value(text, kind, "line 3 (R1)")
    assert exc.value.path == "line 3 (R1)"
    assert fragment in str(exc.value)


# --------------------------------------------------------------------------- plausibility (unit slips)


@pytest.mark.parametrize("dimension", sorted(PLAUSIBLE_MAX))
def test_plausibility_ceiling_is_inclusive(dimension):
    ceiling = PLAUSIBLE_MAX[dimension]
    assert parse_quantity(ceiling, dimension, "x") == ceiling
    with pytest.raises(ImplausibleValue) as exc:
        parse_quantity(ceiling * 1.001, dimension, "x")
    assert exc.value.path == "x" and f"at most {ceiling:g} {SI_UNITS[dimension]}" in str(exc.value)


def test_plausibility_covers_every_element_kind_and_admits_the_papers_values():
    assert set(KIND_DIMENSIONS.values()) | {"mass", "length", "time"} == set(PLAUSIBLE_MAX)
    assert MILLI_TRAPS == {"capacitance", "inductance", "length", "time"} and MILLI_TRAPS <= set(
        PLAUSIBLE_MAX
    )
    for kind, dimension in KIND_DIMENSIONS.items():
        example = EXAMPLES[dimension]
        assert (
            parse_spice_value(example, kind, "x") <= PLAUSIBLE_MAX[dimension] / 100
        )  # ceilings are generous


@pytest.mark.parametrize(
    ("text", "dimension", "fragment"),
    [
        ("5 Mm", "length", "at most 1000 m (5e+06 m is implausible: did you mean '5 mm'?)"),  # the lead P
        ("50 Mm", "length", "at most 1000 m (5e+07 m is implausible: did you mean '50 mm'?)"),  # a bump
        ("1 Ms", "time", "at most 100000 s (1e+06 s is implausible: did you mean '1 ms'?)"),  # a time step
        ("1659 Mg", "mass", "at most 100000 kg (1.659e+06 kg is implausible: check the units)"),
        ("2 km", "length", "at most 1000 m (2000 m is implausible: check the units)"),  # no false hint
    ],
)
def test_vehicle_pulse_and_road_test_quantities_catch_the_same_slip(text, dimension, fragment):
    with pytest.raises(ImplausibleValue) as exc:
        parse_quantity(text, dimension, "vehicle.lead")
    assert str(exc.value) == f"vehicle.lead: got {text!r}, expected a {dimension} of {fragment}"


@pytest.mark.parametrize(
    ("text", "dimension", "si"),
    [
        ("5 mm", "length", 5e-3),
        ("1.62 m", "length", 1.62),
        ("1 ms", "time", 1e-3),
        ("1.659 Mg", "mass", 1659.0),
    ],
)
def test_ordinary_vehicle_and_pulse_values_pass(text, dimension, si):
    assert parse_quantity(text, dimension, "x") == pytest.approx(si, rel=1e-15)


@pytest.mark.parametrize(
    ("text", "kind", "hint"),
    [
        ("8 MF", "C", "did you mean '8 mF'?"),
        ("8MF", "C", "did you mean '8mF'?"),
        ("100 MH", "L", "did you mean '100 mH'?"),
        ("8meg", "C", "did you mean '8m'?"),
        ("8MEG", "C", "did you mean '8m'?"),
        ("2000 MF", "C", "check the units"),  # 2 F as milli is still implausible: no false hint
        ("3 kF", "C", "check the units"),
        ("2 GH", "L", "check the units"),
        ("5 Gohm", "R", "check the units"),
        ("2e9 N/m", "k", "check the units"),
        ("200 Mg", "b", "check the units"),  # no milli hint for a mass: 200 mg is no likelier
    ],
)
def test_implausible_values_hint_at_the_prefix(text, kind, hint):
    with pytest.raises(ImplausibleValue) as exc:
        parse_spice_value(text, kind, "line 1 (X1)")
    msg = str(exc.value)
    assert msg.startswith(f"line 1 (X1): got {text!r}, expected ") and msg.endswith(f"{hint})")
    assert "SPICE value such as" not in msg  # not buried under the generic SPICE advice

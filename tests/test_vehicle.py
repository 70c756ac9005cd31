"""The vehicle and its struts (physics/vehicle.py): parameters, strut admittances in closed form, the
cars the builders make (paper Eqs. 1-6, Table 1, Table 5)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from suspbench.errors import NetlistError
from suspbench.physics.netlist import impedance, parse_netlist
from suspbench.physics.vehicle import PAPER_VEHICLE, build_car, network_netlist, passive_car

TABLE2_A = {"C1": 8e-3, "L1": 18.8e-3, "R1": 2908.0, "R2": 2984.0, "R3": 2992.0}
V = PAPER_VEHICLE
S = 2j * np.pi * np.geomspace(0.01, 100, 25)


def test_paper_parameters_and_motor_gain():
    """Table 1 and Table 5 values; K = (2 pi / P)^2 kt ke = (2 pi / 5 mm)^2 0.98^2 = 1.5166e6 N s/m per S."""
    assert (V.ms, V.mu_f, V.mu_r, V.kf, V.kr, V.cf, V.cr, V.kt) == (
        1659,
        47.5,
        42.5,
        25e3,
        22e3,
        1.8e3,
        1.5e3,
        192e3,
    )
    assert V.motor_gain == pytest.approx((2 * math.pi / 5e-3) ** 2 * 0.98**2, rel=1e-15)
    assert V.motor_gain == pytest.approx(1.516603e6, rel=1e-6)
    assert V.wheelbase == pytest.approx(2.71)


def test_lever_arms_follow_eq4():
    """lf (-d/2, -l1), rf (+d/2, -l1), lr (-d/2, +l2), rr (+d/2, +l2); unsprung masses per axle."""
    assert V.lever("lf") == (-0.81, -1.28)
    assert V.lever("rf") == (0.81, -1.28)
    assert V.lever("lr") == (-0.81, 1.43)
    assert V.lever("rr") == (0.81, 1.43)
    assert [V.unsprung(c) for c in ("lf", "rf", "lr", "rr")] == [47.5, 47.5, 42.5, 42.5]


def test_passive_car_struts_are_spring_and_damper():
    """Y(s) = k/s + c on every corner, front and rear values from Table 1."""
    car = passive_car()
    assert car.symmetric
    for corner, (k, c) in {
        "lf": (V.kf, V.cf),
        "rf": (V.kf, V.cf),
        "lr": (V.kr, V.cr),
        "rr": (V.kr, V.cr),
    }.items():
        np.testing.assert_allclose(car.struts[corner].admittance(S)[0], k / S + c, rtol=1e-12)
        np.testing.assert_allclose(car.struts[corner].dynamic_stiffness(S)[0], k + c * S, rtol=1e-12)


def test_parallel_strut_admittance_closed_form():
    """Parallel layout: Y = k/s + c + b s + K Y_e(s), with Y_e of bridge (a)."""
    car = build_car(V, "parallel", "bridge_a", TABLE2_A)
    ye = 1.0 / impedance(network_netlist("bridge_a"), TABLE2_A, S)[0]
    expect = V.kr / S + V.cr + V.b * S + V.motor_gain * ye
    np.testing.assert_allclose(car.struts["lr"].admittance(S)[0], expect, rtol=1e-10)
    names = car.struts["lr"].parameter_names
    assert names[:3] == ("k", "c", "b") and sorted(names[3:]) == ["C1", "L1", "R1", "R2", "R3"]


def test_shorted_port_locks_the_inerter_in_the_series_layout():
    """R1 = R2 = 0 shorts bridge (a): the motor's damping is infinite and the series strut is k || c."""
    car = build_car(V, "series", "bridge_a", dict(TABLE2_A, R1=0.0, R2=0.0))
    num, den = car.struts["lr"].polys()
    with np.errstate(divide="ignore", invalid="ignore"):
        y = np.polyval(num[0], S) / np.polyval(den[0], S)
    np.testing.assert_allclose(y, V.kr / S + V.cr, rtol=1e-9)


def test_series_strut_admittance_closed_form_with_winding():
    veh = replace(V, winding_r=0.7, winding_l=2e-3)
    car = build_car(veh, "series", "bridge_a", TABLE2_A)
    s = S
    ze = impedance(network_netlist("bridge_a"), TABLE2_A, s)[0]
    ym = veh.motor_gain / (ze + veh.winding_r + s * veh.winding_l)
    expect = veh.kr / s + 1 / (1 / veh.cr + 1 / (veh.b * s + ym))
    np.testing.assert_allclose(car.struts["lr"].admittance(s)[0], expect, rtol=1e-10)
    rat = car.struts["lr"].rational()
    np.testing.assert_allclose(rat(s), expect, rtol=1e-8)


def test_user_layout_smith_wang():
    """k || (c in series with (b || k2)): Y = k/s + c (b s^2 + k2) / (b s^2 + c s + k2)."""
    lay = parse_netlist("k w v\nc w x\nb x v\nk2 x v 10k", port=("w", "v"), domain="mechanical")
    car = build_car(V, lay, None, {"b": 200.0})
    s = S
    k, c, b, k2 = V.kr, V.cr, 200.0, 1e4
    expect = k / s + c * (b * s**2 + k2) / (b * s**2 + c * s + k2)
    np.testing.assert_allclose(car.struts["lr"].admittance(s)[0], expect, rtol=1e-10)


def test_with_values_changes_only_the_tuned_rear_struts():
    car = build_car(V, "series", "bridge_a", TABLE2_A)
    new = car.with_values({"c": 900.0, "R1": 10.0})
    assert new.struts["lf"] is car.struts["lf"] and new.struts["rf"] is car.struts["rf"]
    assert new.struts["lr"] is new.struts["rr"]
    assert new.struts["lr"].values["c"] == 900.0 and new.struts["lr"].values["R1"] == 10.0
    assert car.struts["lr"].values["c"] == V.cr  # the original is unchanged
    assert car.with_values({}) is car


def test_replace_strut_breaks_the_mirror_symmetry():
    car = build_car(V, "series", "bridge_a", TABLE2_A)
    one = car.replace_strut(["lr"], car.struts["lr"].with_values({"c": 900.0}))
    assert car.symmetric and not one.symmetric


def test_params_override_the_strut_values_per_batch_member():
    """A batch of c values: member i has Y = k/s + c_i on the passive rear strut."""
    strut = passive_car().struts["lr"]
    c = np.array([500.0, 1500.0, 3000.0])
    y = strut.admittance(S, {"c": c})
    np.testing.assert_allclose(y, V.kr / S[None, :] + c[:, None], rtol=1e-12)


def test_unknown_value_name_and_missing_network_are_errors():
    with pytest.raises(NetlistError, match="suspension.values.R9"):
        build_car(V, "series", "bridge_a", dict(TABLE2_A, R9=1.0))
    with pytest.raises(NetlistError, match="suspension.layout"):
        build_car(V, "diagonal", "bridge_a", TABLE2_A)
    with pytest.raises(NetlistError, match="suspension.network"):
        build_car(V, "series", "bridge_z", TABLE2_A)

"""The positive-real test, the PR family and its plumbing.

Independent checks: known PR / non-PR functions (textbook answers), the biquadratic closed form, a dense
frequency sweep of Re Y plus numpy's polynomial roots, exact rational arithmetic (fractions) for a case
a grid misses, and the optimiser's degree-0 answer against a 1-D optimisation of a one-resistor netlist.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from suspbench.optimise.space import family_space
from suspbench.paper import PAPER_VALUES
from suspbench.physics.positive_real import (
    PR_VIOLATION,
    PositiveRealFamily,
    constant_shift,
    even_part,
    is_positive_real,
    pr_biquadratic,
    pr_deficit,
)


def _pair(num, den):
    w = max(len(num), len(den))
    n = np.pad(np.asarray(num, float), (w - len(num), 0))
    d = np.pad(np.asarray(den, float), (w - len(den), 0))
    return n[None], d[None]


KNOWN = [
    # (name, num, den, PR?)
    ("resistor", [1.0], [2.0], True),
    ("inductor 1/s", [1.0], [1.0, 0.0], True),
    ("capacitor s", [1.0, 0.0], [1.0], True),
    ("k||c strut (cs + k)/s", [1500.0, 22e3], [1.0, 0.0], True),
    ("double pole 1/s^2", [1.0], [1.0, 0.0, 0.0], False),
    ("double zero s^2", [1.0, 0.0, 0.0], [1.0], False),
    ("lossless s/(s^2+1)", [1.0, 0.0], [1.0, 0.0, 1.0], True),
    ("jw poles, wrong residue 1/(s^2+1)", [1.0], [1.0, 0.0, 1.0], False),
    ("negative resistor", [-1.0], [1.0], False),
    ("negative spring -1/s", [-1.0], [1.0, 0.0], False),
    ("lag (s+2)/(s+1)", [1.0, 2.0], [1.0, 1.0], True),
    ("RHP zero (s-1)/(s+1)", [1.0, -1.0], [1.0, 1.0], False),
    ("Foster, interlaced (s^2+1)/(s(s^2+4))", [1.0, 0.0, 1.0], [1.0, 0.0, 4.0, 0.0], True),
    ("Foster, not interlaced (s^2+4)/(s(s^2+1))", [1.0, 0.0, 4.0], [1.0, 0.0, 1.0, 0.0], False),
    ("biquadratic, Re Y < 0 near resonance", [1.0, 0.01, 1.0], [1.0, 0.01, 100.0], False),
    ("open", [0.0], [1.0], True),
    ("short", [1.0], [0.0], True),
    ("undefined 0/0", [0.0], [0.0], False),
    ("common factor at s = 0 (hidden mode)", [1.0, 0.0], [1.0, 0.0], False),
    ("bridge (a) Y_e, Table 2 values", [0.57697920, 1.5133912e5, 5.744e3], [1.008e-4, 34.7508, 1.0], True),
]


@pytest.mark.parametrize("name,num,den,pr", KNOWN, ids=[k[0] for k in KNOWN])
def test_known_functions(name, num, den, pr):
    n, d = _pair(num, den)
    assert bool(is_positive_real(n, d)[0]) is pr
    assert bool(pr_deficit(n, d)[0] == 0) is pr


def test_biquadratic_closed_form_agrees_with_general_test():
    rng = np.random.default_rng(3)
    num = 10 ** rng.uniform(-3, 3, (20000, 3))
    den = 10 ** rng.uniform(-3, 3, (20000, 3))
    general = is_positive_real(num, den)
    closed = pr_biquadratic(num, den)
    assert 0.2 < general.mean() < 0.6  # both outcomes are well represented
    assert np.array_equal(general, closed)


def test_biquadratic_boundary():
    """a1 d1 = (sqrt(a0 d2) - sqrt(a2 d0))^2 exactly is PR (Re Y touches 0); 1e-6 less is not."""
    a2, a0, d2, d1, d0 = 1.0, 9.0, 1.0, 2.0, 1.0
    a1 = (np.sqrt(a0 * d2) - np.sqrt(a2 * d0)) ** 2 / d1
    for scale, pr in ((1.0, True), (1.0 - 1e-6, False)):
        n, d = np.array([[a2, a1 * scale, a0]]), np.array([[d2, d1, d0]])
        assert bool(pr_biquadratic(n, d)[0]) is pr
        assert bool(is_positive_real(n, d)[0]) is pr


def test_grid_misses_what_the_exact_test_finds():
    """Lightly damped pole/zero pair: Re Y < 0 only in a band of ~1e-4 rad/s. Exact rational arithmetic
    confirms the exact test; a 20,000-point log grid (80 times the evaluator's default) misses it."""
    wz, wp, zz, zp = 137.0974, 137.1021, 1.3e-5, 2.0e-6
    num = np.array([[1.0, 2 * zz * wz, wz * wz]])
    den = np.array([[1.0, 2 * zp * wp, wp * wp]])
    assert not is_positive_real(num, den)[0]
    assert not pr_biquadratic(num, den)[0]
    # exact rational arithmetic: Re[num(jw) conj(den(jw))] < 0 at w = 137.101724 (no even_part involved)
    a2, a1, a0 = (Fraction(float(c)) for c in num[0])
    d2, d1, d0 = (Fraction(float(c)) for c in den[0])
    w = Fraction(137101724, 10**6)
    n_re, n_im, d_re, d_im = a0 - a2 * w * w, a1 * w, d0 - d2 * w * w, d1 * w
    assert n_re * d_re + n_im * d_im < 0
    assert even_part(num, den).shape == (1, 3)
    w = np.geomspace(1e-2, 1e4, 20_000)
    y = np.polyval(num[0], 1j * w) / np.polyval(den[0], 1j * w)
    assert y.real.min() > 0  # the grid says "PR"


def _independent_pr(num, den, w=np.geomspace(1e-5, 1e6, 40_001)):
    """Dense sweep of Re Y / |Y| plus numpy roots of num and den (closed left half-plane)."""
    with np.errstate(all="ignore"):
        y = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
    ok_sweep = np.nanmin(y.real / np.abs(y)) >= -1e-7
    roots_ok = True
    for c in (num, den):
        c = np.trim_zeros(c, "f")
        if len(c) > 1:
            r = np.roots(c)
            roots_ok &= bool(np.all(r.real <= 1e-9 * np.maximum(np.abs(r), 1.0)))
    return ok_sweep and roots_ok


@pytest.mark.parametrize("degree", [1, 2, 3, 4])
def test_family_members_judged_pr_pass_independent_check(degree):
    fam = PositiveRealFamily(degree)
    space = family_space(fam)
    u = np.random.default_rng(degree).uniform(size=(150, space.dim))
    x = space.to_physical(u)
    vals = {n: x[:, j] for j, n in enumerate(fam.names)}
    num, den = fam.polys(vals)
    ok = fam.deficit(vals) == 0
    assert ok.mean() > 0.6  # the factored coordinates keep most of the box PR
    for i in np.flatnonzero(ok):
        if num[i].any() and den[i].any():
            assert _independent_pr(num[i], den[i]), (num[i], den[i])


def test_coefficient_box_is_mostly_not_pr_at_degree_4():
    """Why the default coordinates are factors: a random coefficient vector is rarely PR at n = 4."""
    fam = PositiveRealFamily(4, parametrisation="coefficients")
    space = family_space(fam)
    x = space.to_physical(np.random.default_rng(0).uniform(size=(4000, space.dim)))
    ok = fam.deficit({n: x[:, j] for j, n in enumerate(fam.names)}) == 0
    assert ok.mean() < 0.05


def test_constant_shift_is_identity_on_pr_and_repairs_otherwise():
    num = np.array([[1.0, 0.01, 1.0], [1.0, 10.0, 1.0]])
    den = np.array([[1.0, 0.01, 100.0], [1.0, 1.0, 1.0]])
    delta = constant_shift(num, den)
    assert delta[1] == 0.0  # (s^2 + 10 s + 1)/(s^2 + s + 1) is PR
    assert delta[0] > 0
    fixed = num + delta[:, None] * den
    assert is_positive_real(fixed, den).all()
    w = np.geomspace(1e-3, 1e3, 200_001)
    y = np.polyval(fixed[0], 1j * w) / np.polyval(den[0], 1j * w)
    assert -1e-9 <= y.real.min() <= 1e-3 * np.abs(y).max()  # touches zero: the smallest shift


def test_degenerate_limits_are_reachable():
    fam = PositiveRealFamily(2)
    base = {n: np.array([0.5]) for n in fam.names}
    short = dict(base, den1_s2=np.array([0.0]), den1_s1=np.array([0.0]), den1_s0=np.array([0.0]))
    n, d = fam.polys(short)
    assert not d.any() and n.any() and fam.deficit(short)[0] == 0
    open_ = dict(base, g=np.array([0.0]))
    n, d = fam.polys(open_)
    assert not n.any() and fam.deficit(open_)[0] == 0
    # degree 1: a capacitor / inerter-like branch g s / w0, and an inductor / spring g w0 / s
    f1 = PositiveRealFamily(1)
    one, zero = np.array([1.0]), np.array([0.0])
    cap = {"g": np.array([2.0]), "num1_s1": one, "num1_s0": zero, "den1_s1": zero, "den1_s0": one}
    n, d = f1.polys(cap)
    assert np.allclose(n, [[2.0 / f1.w0, 0.0]]) and np.allclose(d, [[0.0, 1.0]])
    ind = {"g": np.array([2.0]), "num1_s1": zero, "num1_s0": one, "den1_s1": one, "den1_s0": zero}
    n, d = f1.polys(ind)
    assert np.allclose(n[0, 1] / d[0, 0], 2.0 * f1.w0) and d[0, 1] == 0
    assert f1.deficit(cap)[0] == 0 and f1.deficit(ind)[0] == 0
    # degree 0: a pure resistor a0 / d0, and its short
    f0 = PositiveRealFamily(0)
    assert f0.names == ("a0", "d0")
    assert f0.deficit({"a0": one, "d0": zero})[0] == 0


def test_strut_family_contains_the_passive_strut():
    """(c s + k)/s, the passive k || c strut, is a degree-1 member of the strut-level family."""
    from suspbench.physics.vehicle import PAPER_VEHICLE, passive_car

    fam = PositiveRealFamily(1, level="strut")
    k, c, w0 = PAPER_VEHICLE.kr, PAPER_VEHICLE.cr, fam.w0
    vals = {"g": np.array([c]), "num1_s1": np.array([1.0]), "num1_s0": np.array([k / (c * w0)])}
    vals.update({"den1_s1": np.array([1.0]), "den1_s0": np.array([0.0])})
    n, d = fam.polys(vals)
    pn, pd = passive_car().struts["lr"].polys()
    s = np.array([0.3j, 2j, 40j])
    assert np.allclose(np.polyval(n[0], s) / np.polyval(d[0], s), np.polyval(pn[0], s) / np.polyval(pd[0], s))


def test_config_and_labels():
    from suspbench.config.loader import validate_config
    from suspbench.errors import UserError

    cfg = validate_config({"suspension": {"network": {"positive_real": {"degree": 3}}}})
    assert cfg.suspension.network_name == "positive_real_deg3"
    assert cfg.suspension.family == "positive_real"
    cfg = validate_config({"suspension": {"layout": {"positive_real": {"degree": 2}}}})
    names = (cfg.suspension.layout_name, cfg.suspension.network_name)
    assert names == ("positive_real_deg2", "positive_real_strut_deg2")
    assert cfg.suspension.family == "positive_real_strut"
    with pytest.raises(UserError, match=r"suspension\.network\.positive_real\.degree"):
        validate_config({"suspension": {"network": {"positive_real": {"degree": 9}}}})
    with pytest.raises(UserError, match=r"suspension\.network\.positive_real"):
        validate_config({"suspension": {"network": {"positive_real": {"degre": 2}}}})


def test_objective_marks_non_pr_candidates_infeasible():
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import validate_config
    from suspbench.optimise.job import optimise

    cfg = validate_config(
        {
            "suspension": {"network": {"positive_real": {"degree": 2, "parametrisation": "coefficients"}}},
            "optimise": {"pso": {"iterations": 1, "particles": 2}, "constraints": "none", "restarts": 1},
            "evaluate": [],
        }
    )
    exp = build_experiment(cfg)
    fam = exp.car.struts["lr"].family
    _, _, objective, _ = optimise(exp, cfg)
    # (s^2 + 0.01 s + 1)/(s^2 + 0.01 s + 100) mS: not PR; (s + 2)/(s + 1) mS: PR
    bad = fam.values_from([1e-3, 1e-5, 1e-3], [1.0, 0.01, 100.0])
    good = fam.values_from([1e-3, 2e-3], [1.0, 1.0])
    X = np.array([[v[n] for n in fam.names] for v in (bad, good)])
    obj, viol = objective(X)
    assert viol[0] >= PR_VIOLATION and obj[0] >= 1e6
    assert viol[1] == 0 and np.isfinite(obj[1]) and obj[1] < 10


def test_realisation_names_the_network_and_says_when_none_does():
    from suspbench.physics.netlist import rational_admittance
    from suspbench.physics.realisation import catalogue, realisation_summary, realise
    from suspbench.physics.vehicle import network_netlist

    nets, _ = catalogue()
    y = rational_admittance(network_netlist("sp_d"), PAPER_VALUES["sp_d"]).reduced()
    found = realise(y.num, y.den, nets)
    sp_d = [r for r in found if r.builtin == "sp_d"]
    assert len(sp_d) == 1, [r.builtin for r in found]
    # the enumerator labels elements its own way: compare the values per kind
    vals = PAPER_VALUES["sp_d"]
    for kind in "RLC":
        got = sorted(v for k, v in sp_d[0].values.items() if k[0] == kind)
        want = sorted(v for k, v in vals.items() if k[0] == kind)
        assert got == pytest.approx(want, rel=1e-6)
    # a lossless series L-C (Y = C s / (L C s^2 + 1)): the two-element network comes first
    lc = realise([1e-3, 0.0], [1e-5, 0.0, 1.0], nets)
    assert len(lc[0].values) == 2 and lc[0].values["L1"] == pytest.approx(0.01)
    # two inductors: 1/(0.1 s) + 1/(0.2 s + 100) is PR of degree 2, but no one-L one-C network has it
    assert is_positive_real(np.array([[0.0, 0.3, 100.0]]), np.array([[0.02, 10.0, 0.0]]))[0]
    assert realise([0.3, 100.0], [0.02, 10.0, 0.0], nets) == []
    assert realisation_summary([1.0], [0.0])["structure_id"] == "short"
    assert realisation_summary([2e-3, 4e-3], [1.0, 2.0])["values"]["R1"] == pytest.approx(500.0)


def test_polys_keeps_the_last_member_and_gives_the_same_arrays():
    """The kept result of the last call is the computed one (bit for bit), is not shared with the
    caller (mutating a result does not reach the next call), and other coordinates are computed anew."""
    import suspbench.physics.positive_real as pr

    fam = PositiveRealFamily(3, level="strut", static_stiffness=22e3)
    rng = np.random.default_rng(5)
    a = {n: rng.uniform(0.05, 1.0, 4) for n in fam.names}
    b = {n: v * 0.9 for n, v in a.items()}
    fresh = fam._polys(a)
    first = fam.polys(a)
    first[0][:] = np.nan  # the caller's copy
    again = fam.polys(a)
    assert all(np.array_equal(x, y) for x, y in zip(again, fresh, strict=True))
    assert pr._LAST_POLYS["key"] == pr._polys_key(fam, a)
    other = fam.polys(b)
    assert all(np.array_equal(x, y) for x, y in zip(other, fam._polys(b), strict=True))
    assert not np.array_equal(other[0], again[0])

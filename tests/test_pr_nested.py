"""The nested positive-real search and the strut family with the car's static spring.

* the embedding of a degree-(n-1) member into the degree-n family is the same admittance (random
  PR members, every degree 1..5, both levels, with and without the static spring);
* ``static: spring`` is k_r/s + a PR part: its degree-1 member is k_r || c, and the degree-1 bound equals
  the tuned damper (the passive layout with c_r tuned, a different family and code path);
* nested runs never rise with the degree, even with a tiny swarm that alone would not get there;
* the new options at their defaults leave every job id unchanged (published results stay resumable);
* the ranking keeps the two strut families apart.
"""

from __future__ import annotations

import numpy as np
import pytest

from suspbench.config.build import build_experiment
from suspbench.config.loader import validate_config
from suspbench.config.sweep import job_id
from suspbench.errors import UserError
from suspbench.optimise.job import optimise
from suspbench.optimise.space import family_space
from suspbench.physics.positive_real import PositiveRealFamily, is_positive_real
from suspbench.physics.vehicle import PAPER_VEHICLE

S = 1j * np.logspace(-2, 3, 40)


def _y(fam, values):
    num, den = fam.polys({k: np.array([v]) for k, v in values.items()})
    with np.errstate(all="ignore"):
        return np.polyval(num[0], S) / np.polyval(den[0], S)


def _random_member(fam, rng):
    b = fam.bounds()
    return {k: (float(10 ** rng.uniform(-3, 0)) * b[k][1] if rng.random() > 0.15 else 0.0) for k in fam.names}


@pytest.mark.parametrize(("level", "static"), [("network", 0.0), ("strut", 0.0), ("strut", 22e3)])
def test_embedding_keeps_the_admittance(level, static):
    rng = np.random.default_rng(3)
    bad, tried = [], 0
    for n in range(2 if static else 1, 6):  # degrees the bound runs use (<= 4) and one more
        fam = PositiveRealFamily(n, level=level, static_stiffness=static)
        low = fam.lower()
        for _ in range(25):
            v = _random_member(low, rng)
            if low.deficit({k: np.array([x]) for k, x in v.items()})[0] > 0:
                continue  # a non-PR member is infeasible anyway: only PR members are ever embedded
            tried += 1
            up = fam.embed(v)
            assert set(up) == set(fam.names)
            yl, yu = _y(low, v), _y(fam, up)
            fin = np.isfinite(yl)
            # the constant shift is recomputed through the cancelled factor: equal to ~1e-5 relative
            if not (np.array_equal(fin, np.isfinite(yu)) and np.allclose(yl[fin], yu[fin], rtol=1e-5)):
                bad.append((n, v))
    assert tried > 40 and not bad, (tried, bad[:2])


def test_embedding_is_exact_for_pr_members_without_shift():
    """A PR lower member (shift 0) embeds to exactly the same function (1e-12)."""
    fam = PositiveRealFamily(3, level="strut")
    low = {"g": 2e4, "num1_s2": 0.2, "num1_s1": 0.5, "num1_s0": 0.1, "den1_s2": 0.3, "den1_s1": 0.4}
    low["den1_s0"] = 0.05
    assert is_positive_real(*fam.lower().polys({k: np.array([v]) for k, v in low.items()}))[0]
    assert np.allclose(_y(fam.lower(), low), _y(fam, fam.embed(low)), rtol=1e-12)


def test_static_spring_member_is_k_over_s_plus_the_pr_part():
    k = PAPER_VEHICLE.kr
    fam = PositiveRealFamily(1, level="strut", static_stiffness=k)
    assert fam.names == ("g",) and fam.label == "positive_real_deg1_spring"
    num, den = fam.polys({"g": np.array([1500.0])})
    assert num[0].tolist() == [1500.0, k] and den[0].tolist() == [1.0, 0.0]  # (c s + k) / s
    fam2 = PositiveRealFamily(2, level="strut", static_stiffness=k)
    v = _random_member(fam2, np.random.default_rng(1))
    num, den = fam2.polys({n: np.array([x]) for n, x in v.items()})
    assert den[0, -1] == 0.0  # a pole at s = 0 ...
    assert num[0, -1] == pytest.approx(k * den[0, -2])  # ... with residue k_r: the static stiffness
    assert is_positive_real(num, den)[0] or fam2.deficit({n: np.array([x]) for n, x in v.items()})[0] > 0


def _cfg(layout, constraints="none", particles=12, iterations=12, restarts=1, nested=False, **optimise_extra):
    return validate_config(
        {
            "suspension": {"layout": layout, "network": "bridge_a"},
            "optimise": {
                "constraints": constraints,
                "seed": 0,
                "pso": {"particles": particles, "iterations": iterations},
                "restarts": restarts,
                **({} if nested is None else {"nested": nested}),  # None: the family's default
                **optimise_extra,
            },
            "evaluate": [],
        }
    )


def test_degree1_with_static_spring_is_the_tuned_damper():
    """Two routes to one number: the PR strut family of degree 1 with k_r kept, and the passive
    layout k_r || c_r with c_r tuned (the search's baseline; Eq. 16-like bounds 0.1..10 kN*s/m)."""
    spring = _cfg({"positive_real": {"degree": 1, "static": "spring"}})
    _, pr, _, _ = optimise(build_experiment(spring), spring)
    damper = _cfg("passive", bounds={"c": [100.0, 10000.0]})
    names, dres, _, _ = optimise(build_experiment(damper), damper)
    assert names == ("c",) and 1000.0 < dres.x[0] < 9000.0  # an interior optimum (c ~ 3.14 kN*s/m)
    assert pr.fun == pytest.approx(dres.fun, abs=1e-7)
    assert pr.x[0] == pytest.approx(dres.x[0], rel=1e-3)  # the same c


@pytest.mark.parametrize("static", [None, "spring"])
def test_nested_bound_never_rises_with_the_degree(static):
    spec = {"static": static} if static else {}
    funs = []
    for n in range(1 if static else 0, 4):
        cfg = _cfg({"positive_real": {"degree": n, **spec}}, particles=8, iterations=6, nested=True)
        _, res, _, _ = optimise(build_experiment(cfg), cfg)
        funs.append(res.fun)
        if len(funs) > 1:
            assert "nested: run 1 seeded with the degree" in res.optimality
    assert all(b <= a + 1e-7 for a, b in zip(funs, funs[1:], strict=False)), funs


def test_new_options_at_their_default_keep_job_ids():
    # a config without a positive-real family: nested off, no searches, and the id is the one of a
    # config that does not write them
    net = {"suspension": {"layout": "series", "network": "bridge_a"}, "evaluate": []}
    plain_net = job_id(validate_config(net))
    assert job_id(validate_config({**net, "optimise": {"nested": False, "nested_searches": []}})) == plain_net
    # a positive-real family: the default strategy is the nested ladder with every search it admits
    base = {"suspension": {"layout": {"positive_real": {"degree": 2}}, "network": "bridge_a"}, "evaluate": []}
    plain = job_id(validate_config(base))
    every = ["pole_at_infinity", "pole_at_zero", "resonance"]
    explicit = {**base, "optimise": {"nested": True, "nested_searches": every}}
    layout = {"positive_real": {"degree": 2, "static": None}}
    explicit["suspension"] = {"layout": layout, "network": "bridge_a"}
    assert job_id(validate_config(explicit)) == plain
    assert job_id(validate_config({**base, "optimise": {"nested": False}})) != plain
    spring = {**base, "suspension": {"layout": {"positive_real": {"degree": 2, "static": "spring"}}}}
    cfg = validate_config(spring)
    assert cfg.optimise.nested and cfg.optimise.nested_searches == ["pole_at_infinity", "resonance"]
    assert job_id(cfg) != plain


COEFFICIENTS_SPRING = {"degree": 2, "static": "spring", "parametrisation": "coefficients"}


@pytest.mark.parametrize(
    ("suspension", "path"),
    [
        ({"network": {"positive_real": {"degree": 2, "static": "spring"}}}, "network.positive_real.static"),
        ({"layout": {"positive_real": {"degree": 0, "static": "spring"}}}, "layout.positive_real.degree"),
        (
            {"layout": {"positive_real": COEFFICIENTS_SPRING}},
            "layout.positive_real.parametrisation",
        ),
    ],
)
def test_static_spring_misuse_is_a_one_line_error(suspension, path):
    with pytest.raises(UserError) as err:
        validate_config({"suspension": {"network": "bridge_a", **suspension}})
    assert path in str(err.value) and "\n" not in str(err.value)


def test_ranking_keeps_the_two_strut_families_apart():
    from suspbench.report import ranking

    row = {"family": "positive_real_strut", "pr_degree": 2}
    free = ranking._pr_level(row, {"suspension": {"layout": {"positive_real": {"degree": 2}}}})
    spec = {"positive_real": {"degree": 2, "static": "spring"}}
    spring = ranking._pr_level(row, {"suspension": {"layout": spec}})
    assert free == ("strut", 2) and spring == ("strut_spring", 2)
    assert ranking.PR_LEVEL_LABELS["strut"] != ranking.PR_LEVEL_LABELS["strut_spring"]


def test_free_strut_family_warns_and_spring_does_not():
    import warnings

    from suspbench.physics.positive_real import FREE_STRUT_WARNING

    with pytest.warns(UserWarning, match="static: spring"):
        build_experiment(_cfg({"positive_real": {"degree": 2}}))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        exp = build_experiment(_cfg({"positive_real": {"degree": 2, "static": "spring"}}))
    assert exp.car.struts[exp.car.tuned[0]].family.static_stiffness == PAPER_VEHICLE.kr
    assert "\n" not in FREE_STRUT_WARNING


def test_plan_counts_the_family_and_the_nested_ladder():
    from suspbench.plan import job_evaluations

    layout = {"positive_real": {"degree": 3, "static": "spring"}}
    budget = {"particles": 10, "iterations": 4, "restarts": 2}
    one = _cfg(layout, nested=False, **budget)
    nested = _cfg(layout, nested=True, nested_searches=[], **budget)
    assert job_evaluations(one) == (2 * 10 * 5, 10)  # the family's coordinates are tuned: not 0
    assert job_evaluations(nested) == (3 * 2 * 10 * 5, 10)  # degrees 1, 2 and 3
    searches = _cfg(layout, nested=True, nested_searches=["pole_at_infinity"], **budget)
    from suspbench.optimise.job import RESONANCE_FRACTIONS
    from suspbench.plan import LOCAL_SEARCH_EVALUATIONS, RESONANCE_MODES

    # degrees 2 and 3 are raised from the one below: 3 local searches each
    assert job_evaluations(searches) == (3 * 2 * 10 * 5 + 2 * 3 * LOCAL_SEARCH_EVALUATIONS, 10)
    # the default strategy (nothing set): the ladder, the pole at infinity and, on degree 3 (from
    # degree 1), a resonant branch per mode; no pole at zero under the static spring
    default = _cfg(layout, nested=None, **budget)
    assert default.optimise.nested and default.optimise.nested_searches == ["pole_at_infinity", "resonance"]
    resonance = RESONANCE_MODES * len(RESONANCE_FRACTIONS) * LOCAL_SEARCH_EVALUATIONS
    assert job_evaluations(default) == (job_evaluations(searches)[0] + resonance, 10)


def test_static_free_is_the_default_and_de_nests_too():
    free = {"suspension": {"layout": {"positive_real": {"degree": 2, "static": "free"}}}, "evaluate": []}
    unset = {"suspension": {"layout": {"positive_real": {"degree": 2}}}, "evaluate": []}
    assert job_id(validate_config(free)) == job_id(validate_config(unset))
    funs = []
    for n in (1, 2):
        spec = {"positive_real": {"degree": n, "static": "spring"}}
        cfg = _cfg(spec, method="de", de={"popsize": 3, "maxiter": 3}, nested=True, polish=False)
        _, res, _, _ = optimise(build_experiment(cfg), cfg)
        funs.append(res.fun)
    assert res.method == "de" and funs[1] <= funs[0] + 1e-7, funs


@pytest.mark.parametrize(
    ("level", "static", "kind"),
    [
        ("network", 0.0, "pole_at_infinity"),
        ("strut", 0.0, "pole_at_infinity"),
        ("strut", 22e3, "pole_at_infinity"),
        ("network", 0.0, "pole_at_zero"),
        ("strut", 0.0, "pole_at_zero"),
    ],
)
def test_raising_the_degree_adds_exactly_the_branch(level, static, kind):
    """raise_degree(v, kind, f) is the lower member plus eps*s (pole_at_infinity) or eps/s (pole_at_zero),
    eps in closed form, for random PR members of every degree the bound uses; the result is PR, and
    inside the search box unless its gain is above the box (a lower member near the top of its gain
    range). A lower member with a pole at s = 0 already has no pole at 0 to add (refused)."""
    from tests.test_positive_real import _independent_pr

    rng = np.random.default_rng(5)
    tried = inside = rounded = 0
    for n in range(3 if static else 2, 5):
        fam = PositiveRealFamily(n, level=level, static_stiffness=static)
        low, space = fam.lower(), family_space(fam)
        for _ in range(20):
            v = _random_member(low, rng)
            if low.deficit({k: np.array([x]) for k, x in v.items()})[0] > 0:
                continue
            num, den = (p[0] for p in low._pr_polys({k: np.array([x]) for k, x in v.items()}))
            if not np.any(num) or not np.any(den) or (kind == "pole_at_zero" and den[-1] == 0.0):
                with pytest.raises(ValueError):
                    fam.raise_degree(v, kind, 1e-2)
                continue
            tried += 1
            up = fam.raise_degree(v, kind, 1e-2)
            w0 = fam.w0
            mag = abs(np.polyval(num, 1j * w0) / np.polyval(den, 1j * w0))
            branch = 1e-2 * mag / w0 * S if kind == "pole_at_infinity" else 1e-2 * mag * w0 / S
            yl, yu = _y(low, v), _y(fam, up)
            fin = np.isfinite(yl)
            assert np.allclose(yu[fin], yl[fin] + branch[fin], rtol=1e-6), (n, v)
            if fam.deficit({k: np.array([x]) for k, x in up.items()})[0] > 0:
                # the exact test's one strictness: a leading coefficient of the even part that the
                # factoring rounds to -1e-24 (of 1e-3) fails it; an independent sweep says PR
                N, D = (p[0] for p in fam.polys({k: np.array([x]) for k, x in up.items()}))
                assert _independent_pr(N, D), (n, v)
                rounded += 1
            x = np.array([up[k] for k in space.names])
            if up["g"] <= fam.bounds()["g"][1]:  # the factors fit (<= 1); only g can leave the box
                inside += 1
                assert np.allclose(space.to_physical(space.to_unit(x)), x, rtol=1e-9, atol=0), (n, v)
    assert tried > 20 and inside > tried // 2 and rounded <= tried // 10  # measured 2 % of 340 members


def test_raising_the_degree_refuses_a_bad_kind_and_a_coefficient_family():
    fam = PositiveRealFamily(3, level="strut")
    low = {"g": 2.0e4, "num1_s2": 0.1, "num1_s1": 0.3, "num1_s0": 1.0, "den1_s2": 0.2, "den1_s1": 0.5}
    low["den1_s0"] = 0.02
    with pytest.raises(ValueError, match="kind"):
        fam.raise_degree(low, "pole_in_between", 1e-2)
    with pytest.raises(ValueError, match="factors"):
        fam.with_parametrisation("coefficients").raise_degree(low, "pole_at_infinity", 1e-2)
    spring = PositiveRealFamily(3, level="strut", static_stiffness=22e3)
    low = {k: 0.5 for k in spring.lower().names}
    with pytest.raises(ValueError, match="static spring"):
        spring.raise_degree(low, "pole_at_zero", 1e-2)


def test_nested_searches_never_end_above_the_plain_nested_run():
    """The same nested run with and without the searches (same seed, same swarms): the searches only
    add candidates, so the result is never worse, and the note counts them."""
    layout = {"positive_real": {"degree": 2, "static": "spring"}}
    plain = _cfg(layout, constraints="none", particles=8, iterations=6, nested=True)
    more = _cfg(
        layout,
        constraints="none",
        particles=8,
        iterations=6,
        nested=True,
        nested_searches=["pole_at_infinity"],
    )
    _, a, _, _ = optimise(build_experiment(plain), plain)
    _, b, _, _ = optimise(build_experiment(more), more)
    assert b.violation <= a.violation and (a.violation > 0 or b.fun <= a.fun + 1e-12)
    rows = b.settings["nested_searches"]
    assert len(rows) == 3 and {r["kind"] for r in rows} == {"pole_at_infinity"}
    assert "nested searches: " in b.optimality and " of 3 local searches" in b.optimality
    assert job_id(more) != job_id(plain)


@pytest.mark.parametrize(
    ("optimise_opts", "path"),
    [
        ({"nested": False, "nested_searches": ["pole_at_infinity"]}, "optimise.nested_searches"),
        ({"nested": True, "coefficients": True}, "optimise.nested"),
        ({"nested": True, "nested_searches": ["pole_at_infinity"] * 2}, "optimise.nested_searches"),
        ({"nested": True, "nested_searches": ["a_pole"]}, "optimise.nested_searches"),
        ({"nested": True, "nested_searches": ["pole_at_zero"], "static": True}, "optimise.nested_searches"),
    ],
)
def test_nested_searches_misuse_is_a_one_line_error(optimise_opts, path):
    spec = {"degree": 2}
    if optimise_opts.pop("static", False):  # a fixed static spring has no pole at 0 to add
        spec["static"] = "spring"
    if optimise_opts.pop("coefficients", False):  # only the factored parametrisation nests
        spec["parametrisation"] = "coefficients"
    with pytest.raises(UserError) as err:
        validate_config({"suspension": {"layout": {"positive_real": spec}}, "optimise": optimise_opts})
    assert path in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize(("level", "static"), [("network", 0.0), ("strut", 0.0), ("strut", 22e3)])
def test_a_resonant_branch_adds_exactly_the_branch(level, static):
    """add_resonance(v, w, zeta, f) is the member two degrees lower plus eps s / (s^2 + 2 zeta w s + w^2),
    eps = f |Y_pr(jw)| 2 zeta w in closed form (the branch is f of the lower admittance at its resonance),
    for random PR members; the result is PR (a sum of PR functions; the exact test, or the independent
    sweep where its one strictness bites) and two degrees higher."""
    from tests.test_positive_real import _independent_pr

    rng = np.random.default_rng(11)
    tried = 0
    for n in range(3 if static else 2, 5):
        fam = PositiveRealFamily(n, level=level, static_stiffness=static)
        low2 = fam.lower().lower()
        for _ in range(15):
            v = _random_member(low2, rng)
            if low2.deficit({k: np.array([x]) for k, x in v.items()})[0] > 0:
                continue
            num, den = (p[0] for p in low2._pr_polys({k: np.array([x]) for k, x in v.items()}))
            w, z, f = float(2 * np.pi * 10 ** rng.uniform(0, 1.5)), 0.2, 0.1
            if not np.any(num) or not np.any(den):
                with pytest.raises(ValueError):
                    fam.add_resonance(v, w, z, f)
                continue
            tried += 1
            up = fam.add_resonance(v, w, z, f)
            eps = f * abs(np.polyval(num, 1j * w) / np.polyval(den, 1j * w)) * 2 * z * w
            yl, yu = _y(low2, v), _y(fam, up)
            fin = np.isfinite(yl)
            branch = eps * S / (S * S + 2 * z * w * S + w * w)
            assert np.allclose(yu[fin], yl[fin] + branch[fin], rtol=1e-6), (n, v)
            N, D = (p[0] for p in fam.polys({k: np.array([x]) for k, x in up.items()}))
            ok = fam.deficit({k: np.array([x]) for k, x in up.items()})[0] <= 0 or _independent_pr(N, D)
            assert ok, (n, v)
    assert tried > 15


def test_a_resonant_branch_refuses_a_low_degree_and_bad_sizes():
    low = {"g": 0.3, "num1_s1": 0.2, "num1_s0": 1.0, "den1_s1": 0.5, "den1_s0": 0.1}
    with pytest.raises(ValueError, match="degree >= 2"):
        PositiveRealFamily(1).add_resonance({"a0": 1.0, "d0": 1.0}, 10.0)
    for w, z, f in ((0.0, 0.2, 0.1), (10.0, 0.0, 0.1), (10.0, 0.2, -1.0)):
        with pytest.raises(ValueError, match="> 0"):
            PositiveRealFamily(3).add_resonance(low, w, z, f)
    with pytest.raises(ValueError, match="factors"):
        PositiveRealFamily(3, parametrisation="coefficients").add_resonance(low, 10.0)


def test_the_modes_of_the_split_are_those_of_the_full_model():
    """Two assemblies of one car (the symmetric/antisymmetric split and the 7-DOF model) have the same
    modes; the passive car's body modes are near 1.1 Hz and its wheel modes near 10.6-11.2 Hz, and the
    resonance search tunes one branch to each group."""
    from suspbench.config.loader import load_config
    from suspbench.optimise.job import resonance_frequencies
    from suspbench.physics import exact
    from suspbench.physics.vehicle import passive_car

    exp = build_experiment(load_config("configs/bridge_a.yaml"))
    for car in (passive_car(), exp.car):
        split = np.sort_complex(exact.modes(car, method="split")[0])
        full = np.sort_complex(exact.modes(car, method="full")[0])
        assert split.shape == full.shape
        assert np.allclose(split, full, rtol=1e-7, atol=1e-9), (split, full)
    hz = np.array(resonance_frequencies(exact.modes(passive_car())[0])) / (2 * np.pi)
    assert len(hz) == 3 and 1.0 < hz[0] < 1.3 and 10.0 < hz[1] < 11.0 and 11.0 < hz[2] < 11.5, hz
    with pytest.raises(ValueError, match="method"):
        exact.modes(passive_car(), method="modal")


def test_resonance_searches_start_from_two_degrees_down_at_each_mode():
    """A nested run with ``nested_searches: [resonance]`` (the strut with k_r kept, whose degree-1 rung is
    a damper, never a short): its degree-3 rung starts len(RESONANCE_FRACTIONS) local searches per mode
    of the degree-1 optimum's car, never ends above the same run without them, and the kind changes
    the job id."""
    from suspbench.optimise.job import RESONANCE_FRACTIONS, resonance_frequencies
    from suspbench.physics import exact

    layout = {"positive_real": {"degree": 3, "static": "spring"}}
    plain = _cfg(layout, particles=4, iterations=2, nested=True)
    more = _cfg(layout, particles=4, iterations=2, nested=True, nested_searches=["resonance"])
    _, a, _, _ = optimise(build_experiment(plain), plain)
    _, b, _, _ = optimise(build_experiment(more), more)
    rows = b.settings["nested_searches"]
    # the degree-1 optimum of the same ladder (the same seed and swarm): its car's modes
    low = _cfg({"positive_real": {"degree": 1, "static": "spring"}}, particles=4, iterations=2)
    exp1 = build_experiment(low)
    names, r1, _, _ = optimise(exp1, low)
    car = exp1.car.with_values(dict(zip(names, r1.x, strict=True)))
    w = resonance_frequencies(exact.modes(car)[0])
    assert len(w) >= 2 and len(rows) == len(w) * len(RESONANCE_FRACTIONS)
    assert {r["kind"] for r in rows} == {"resonance"}
    assert np.allclose(sorted({r["frequency_hz"] for r in rows}), np.array(w) / (2 * np.pi))
    assert b.fun <= a.fun + 1e-12 and " of " + str(len(rows)) + " local searches" in b.optimality
    assert job_id(more) != job_id(plain)


def test_a_shared_ladder_gives_the_same_optimum_and_solves_each_rung_once(tmp_path, monkeypatch):
    """The jobs of one folder share their rungs (``ladder``): the degree-1 job keeps its optimum, the
    degree-2 job reads it instead of solving degree 1 again, and ends exactly where it ends alone."""
    import suspbench.optimise.solve as solve_mod

    calls = []
    real = solve_mod.solve
    monkeypatch.setattr(solve_mod, "solve", lambda *a, **k: calls.append(1) or real(*a, **k))
    budget = {"particles": 6, "iterations": 3, "nested_searches": [], "polish": False}
    d1 = _cfg({"positive_real": {"degree": 1, "static": "spring"}}, nested=True, **budget)
    d2 = _cfg({"positive_real": {"degree": 2, "static": "spring"}}, nested=True, **budget)
    _, alone, _, _ = optimise(build_experiment(d2), d2)
    assert len(calls) == 2  # degree 1, then degree 2
    ladder = str(tmp_path / "ladder")
    calls.clear()
    _, low, _, _ = optimise(build_experiment(d1), d1, ladder=ladder)
    _, high, _, _ = optimise(build_experiment(d2), d2, ladder=ladder)
    assert len(calls) == 2  # degree 1 once (its own job), degree 2 once: the rung was read
    assert len(list((tmp_path / "ladder").glob("*.json"))) == 2
    assert high.fun == alone.fun and np.array_equal(high.x, alone.x)
    assert high.settings["nested_from"]["objective"] == low.fun

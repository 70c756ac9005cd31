"""The ``exact-checked`` evaluator (suspbench.physics.exact.checked_rms): the two failure modes of the
exact route it removes, each against an independent route, and bit-for-bit agreement elsewhere."""

from __future__ import annotations

import numpy as np
import pytest

from suspbench.physics import exact, spectral

TERMS = ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")

#: A degree-4 PR strut (static spring) that a local search from the degree-3 optimum plus a parallel
#: inerter (b = 30 kg) ended at: its admittance has a pole at -2.25e7 rad/s (a 5.5e7 N s/m damper in
#: series with a 2.4 kg inerter). The exact route gives 4.826404 (feasible, below the bound 4.838402);
#: the truth is 4.831329, with body_acc 0.15 % above passive (infeasible under Eq. 15).
FAST_POLE = {
    "g": 9677.572046262165, "num1_s2": 2.9910111330601024e-06, "num1_s1": 0.00028394395784577317,
    "num1_s0": 0.0010772245820487086, "num2_s1": 0.47218301719667194, "num2_s0": 0.0,
    "den1_s2": 0.024152519960282275, "den1_s1": 0.05640047225757093, "den1_s0": 0.023529202727816795,
    "den2_s1": 1.0312638352718091e-08, "den2_s0": 0.036998338092358335,
}  # fmt: skip


@pytest.fixture(scope="module")
def strut_exp():
    from tests.test_exact import strut_bound_experiment

    return strut_bound_experiment()


def _objective(out, ref, i=0):
    return sum(float(out[t][i] / ref[t][0]) for t in TERMS)


def _reference_grid(car, road, params):
    """An independent dense grid: other nodes and a wider band than DENSE_GRID_HZ."""
    return spectral.rms(car, road, params, grid=spectral.log_grid(1e-5, 1e7, 60000))


def test_a_fast_pole_strut_is_flagged_and_reevaluated_on_the_dense_grid(strut_exp):
    exp = strut_exp
    params = {n: np.array([v]) for n, v in FAST_POLE.items()}
    polys = spectral.strut_polys(exp.car, params)
    assert exact.realisation_error(polys)[0] > 100 * exact.REALISATION_TOL  # measured 1.3e-5
    ref = exact.rms(exp.passive, exp.road)
    out, suspect = exact.checked_rms(exp.car, exp.road, params)
    assert bool(suspect[0])
    truth = _reference_grid(exp.car, exp.road, params)
    ref_grid = _reference_grid(exp.passive, exp.road, None)
    ratios_truth = np.array([float(truth[t][0] / ref_grid[t][0]) for t in TERMS])
    ratios = np.array([float(out[t][0] / ref[t][0]) for t in TERMS])
    assert np.max(np.abs(ratios - ratios_truth)) < 2e-6, ratios - ratios_truth
    assert abs(_objective(out, ref) - 4.831329) < 5e-6
    assert ratios[0] > 1.001  # infeasible under Eq. 15: the artefact was not an optimum


@pytest.mark.xfail(
    strict=True,
    reason="known defect of the plain exact route (session 21): the controllable-form realisation of a "
    "strut with poles spanning ~7 decades loses digits (k(s) off by 1.3e-5); 'exact-checked' handles it, "
    "the default evaluator does not (changing the default changes committed numbers: PHYSICS_VERSION)",
)
def test_the_plain_exact_route_is_right_on_a_fast_pole_strut(strut_exp):
    exp = strut_exp
    params = {n: np.array([v]) for n, v in FAST_POLE.items()}
    ref = exact.rms(exp.passive, exp.road)
    out = exact.rms(exp.car, exp.road, params)
    assert abs(_objective(out, ref) - 4.831329) < 1e-4


def test_checked_is_exact_bit_for_bit_where_the_realisation_is_sound(strut_exp):
    """Random PR struts (a swarm's worth) and the paper's networks: every member the check passes gets
    the exact route's value unchanged, and most members pass."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import validate_config
    from suspbench.optimise.reference import OPTIMISATION_ROAD

    fam = strut_exp.car.struts[strut_exp.car.tuned[0]].family
    space = fam.search_space()
    X = space.to_physical(np.random.default_rng(3).random((40, len(fam.names))))
    params = {n: X[:, i] for i, n in enumerate(fam.names)}
    plain = exact.rms(strut_exp.car, strut_exp.road, params)
    out, suspect = exact.checked_rms(strut_exp.car, strut_exp.road, params)
    ok = ~suspect
    assert ok.sum() >= 20
    for t in TERMS:
        np.testing.assert_array_equal(out[t][ok], plain[t][ok])
    exp = build_experiment(
        validate_config(
            {"vehicle": "paper", "suspension": {"network": "bridge_a"}, "road": dict(OPTIMISATION_ROAD)}
        )
    )
    out, suspect = exact.checked_rms(exp.car, exp.road)
    assert not suspect.any()
    assert all(out[t][0] == exact.rms(exp.car, exp.road)[t][0] for t in TERMS)


def test_the_check_of_realisations_made_once_equals_the_check_made_anew(strut_exp):
    """checked_rms realises each strut once and checks that realisation: the same errors, bit for bit,
    as realising again (random PR struts, a swarm's worth, and the fast-pole member)."""
    fam = strut_exp.car.struts[strut_exp.car.tuned[0]].family
    X = fam.search_space().to_physical(np.random.default_rng(5).random((40, len(fam.names))))
    params = {n: np.append(X[:, i], FAST_POLE[n]) for i, n in enumerate(fam.names)}
    polys = spectral.strut_polys(strut_exp.car, params)
    reals = exact.strut_realisations(strut_exp.car, params, polys)
    again = exact.realisation_error(polys)
    np.testing.assert_array_equal(exact.realisation_error(polys, reals), again)
    assert again[-1] > 100 * exact.REALISATION_TOL and np.sum(again <= exact.REALISATION_TOL) >= 20


def test_a_candidates_checked_rms_does_not_depend_on_its_batch(strut_exp):
    """The candidate of tests/test_exact.py's strict xfail: the plain exact route gives it RMS 0 in a
    batch (a padded realisation, a Lyapunov fallback, negative variances clipped) and 634 m/s^2 alone;
    ``exact-checked`` solves a member that fell back again alone, so both give the same value."""
    from tests.test_exact import _ZERO_CANDIDATE

    exp = strut_exp
    fam = exp.car.struts[exp.car.tuned[0]].family
    space = fam.search_space()
    x = np.array([_ZERO_CANDIDATE[n] for n in fam.names])
    U = np.vstack([space.to_unit(x), np.random.default_rng(0).random((12, len(x)))])
    X = space.to_physical(U)
    batch, _ = exact.checked_rms(exp.car, exp.road, {n: X[:, i] for i, n in enumerate(fam.names)})
    alone, _ = exact.checked_rms(exp.car, exp.road, {n: X[:1, i] for i, n in enumerate(fam.names)})
    for name in ("body_acc", "sws_rr", "dtl_rr"):
        a, b = float(alone[name][0]), float(batch[name][0])
        assert a > 0 and abs(b - a) <= 1e-9 * a, (name, a, b)


def test_a_negative_variance_is_invalid_not_zero(strut_exp, monkeypatch):
    """Where the fallback still returns a negative variance alone, the member's RMS is NaN (the
    objective then marks it invalid), never the clipped 0 that made a candidate look perfect."""
    exp = strut_exp
    real = exact._variances_flagged

    def fake(car, road, params=None, polys=None, method="auto", reals=None):
        var, fell_back = real(car, road, params, polys, method, reals)
        var = {k: np.array(v, dtype=float) for k, v in var.items()}
        var["body_acc"][-1] = -5.2e6  # what the fallback gave the candidate above
        return var, np.ones_like(fell_back)

    monkeypatch.setattr(exact, "_variances_flagged", fake)
    out, suspect = exact.checked_rms(exp.passive, exp.road)
    assert np.isnan(out["body_acc"][0]) and np.isnan(out["sws_rr"][0]) and bool(suspect[0])
    assert float(exact.rms(exp.passive, exp.road)["body_acc"][0]) == 0.0  # the plain route clips it


def test_the_evaluator_option_reaches_the_objective(strut_exp):
    """``evaluator: exact-checked`` in a config: the Objective uses it (the fast-pole strut is
    infeasible through it, and feasible with a lower objective through the plain route)."""
    from suspbench.optimise.objective import Objective

    exp = strut_exp
    names = exp.car.struts[exp.car.tuned[0]].family.names
    ref = {k: float(v[0]) for k, v in exact.rms(exp.passive, exp.road).items()}
    x = np.array([[FAST_POLE[n] for n in names]])
    terms = dict.fromkeys(TERMS, 1.0)
    f_plain, v_plain = Objective(exp.car, exp.road, names, ref, terms, evaluator="exact")(x)
    f_chk, v_chk = Objective(exp.car, exp.road, names, ref, terms, evaluator="exact-checked")(x)
    assert v_plain[0] == 0.0 and abs(f_plain[0] - 4.826404) < 5e-6
    assert v_chk[0] > 1e-3 and abs(f_chk[0] - 4.831329) < 5e-6


#: The network-level degree-4 PR admittance (parallel layout) a PSO run of the bound under Eq. 15 ended
#: on with the plain exact route (configs/pr_bound_network_seeds.yaml, seed 1, before it used
#: exact-checked): every variance came out negative from the Schur fallback and was clipped to an RMS of
#: 0, a "feasible" objective of 0. The frequency grid gives body_acc 7.8 x passive.
FALSE_ZERO = {
    "g": 0.18382102911738069, "num1_s2": 0.0, "num1_s1": 0.9999990180228937, "num1_s0": 1e-08,
    "num2_s2": 0.0667866138120848, "num2_s1": 0.7273657264847811, "num2_s0": 1.0,
    "den1_s2": 0.0, "den1_s1": 0.0004018254624284877, "den1_s0": 1e-08,
    "den2_s2": 1.535508953496034e-05, "den2_s1": 9.354925591765632e-05, "den2_s0": 0.0006372597424852374,
}  # fmt: skip


def _network_bound_experiment(layout: str, degree: int, constraints: str):
    """The network-level bound's experiment (configs/pr_bound.yaml's road and objective)."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import validate_config
    from suspbench.optimise.reference import OPTIMISATION_ROAD

    network = {"positive_real": {"degree": degree}}
    cfg = validate_config(
        {
            "vehicle": "paper",
            "suspension": {"layout": layout, "network": network},
            "road": dict(OPTIMISATION_ROAD),
            "optimise": {"constraints": constraints},
            "evaluate": [],
        }
    )
    return build_experiment(cfg)


def test_the_false_zero_of_a_network_bound_run_is_invalid_through_exact_checked():
    from suspbench.optimise.objective import WORST_OBJECTIVE, WORST_VIOLATION, Objective

    exp = _network_bound_experiment("parallel", 4, "paper")
    params = {n: np.array([v]) for n, v in FALSE_ZERO.items()}
    plain = exact.rms(exp.car, exp.road, params)
    assert all(float(plain[t][0]) == 0.0 for t in TERMS)  # the defect, alone (no batch needed)
    grid = spectral.rms_ratio(exp.car, exp.passive, exp.road, params)
    assert float(grid["body_acc"][0]) > 5.0  # the truth: a violent strut, nowhere near an optimum
    out, suspect = exact.checked_rms(exp.car, exp.road, params)
    assert bool(suspect[0]) and all(np.isnan(out[t][0]) for t in TERMS)
    names = tuple(FALSE_ZERO)
    ref = {k: float(v[0]) for k, v in exact.rms(exp.passive, exp.road).items()}
    x = np.array([[FALSE_ZERO[n] for n in names]])
    terms = dict.fromkeys(TERMS, 1.0)
    f, v = Objective(exp.car, exp.road, names, ref, terms, evaluator="exact-checked")(x)
    assert (f[0], v[0]) == (WORST_OBJECTIVE, WORST_VIOLATION)  # invalid, never "feasible at 0"
    f, v = Objective(exp.car, exp.road, names, ref, terms, evaluator="exact")(x)
    assert f[0] == 0.0 and v[0] == 0.0  # what the plain route told the swarm


#: The degree-3 rung of a nested network-bound ladder (series, no constraints, seed 1 of
#: configs/pr_bound_network_nested_budget.yaml) ended here: Y_e has poles at -1.6e8 and -2.8e7 rad/s and a
#: cancelled pair at -2.4e-5 rad/s, a nearly shorted port. The strut's realisation is right in band
#: (error 4e-16), so exact-checked passes it on, and the exact route gives f = 4.771492, 0.23 below the
#: passive plateau; the dense grid gives the passive car, f = 5 (README, "Known defects" (4)).
FALSE_LOW = {
    "g": 2.1711170065085703, "num1_s2": 0.014069527389361859, "num1_s1": 3.147431968593587e-05,
    "num1_s0": 0.0026030046253673815, "num2_s1": 0.27051235748225083, "num2_s0": 2.5005034748971414e-06,
    "den1_s2": 1.8020837657881097e-08, "den1_s1": 0.46900381167464156, "den1_s0": 1.7660680735122038e-06,
    "den2_s1": 2.9970082715359706e-08, "den2_s0": 0.13564654938815884,
}  # fmt: skip


def test_the_dense_grid_gives_the_plateau_at_a_nearly_shorted_port():
    """The truth at FALSE_LOW, by the route that shares nothing with the exact one: the passive car."""
    exp = _network_bound_experiment("series", 3, "none")
    params = {n: np.array([v]) for n, v in FALSE_LOW.items()}
    lo, hi, n = exact.DENSE_GRID_HZ
    grid = spectral.log_grid(lo, hi, int(n))
    out, ref = (
        spectral.rms(exp.car, exp.road, params, grid=grid),
        spectral.rms(exp.passive, exp.road, grid=grid),
    )
    assert abs(_objective(out, ref) - 5.0) < 1e-9
    assert exact.realisation_error(spectral.strut_polys(exp.car, params))[0] < 1e-12  # the check passes it


@pytest.mark.xfail(
    strict=True,
    reason="known defect (4) of the exact route, also under exact-checked (session 22): a nearly shorted "
    "port leaves near-cancelling fast and slow modes whose variance the exact route gets wrong (f = 4.771 "
    "against the passive 5); fixing it changes committed numbers (PHYSICS_VERSION); "
    "the opt-in exact-guarded evaluator handles it (test_exact_guarded_*)",
)
def test_exact_checked_gives_the_plateau_at_a_nearly_shorted_port():
    exp = _network_bound_experiment("series", 3, "none")
    params = {n: np.array([v]) for n, v in FALSE_LOW.items()}
    out, _ = exact.checked_rms(exp.car, exp.road, params)
    assert abs(_objective(out, exact.rms(exp.passive, exp.road)) - 5.0) < 1e-4


#: The series / no constraints / degree-3 network-bound optimum from seed 0
#: (results/pr_bound_network_resonance, job 0ab71652261c, f = 4.995117).
ORDINARY = {
    "g": 0.5307699040288304, "num1_s2": 0.002616270402262639, "num1_s1": 0.007931580264464189,
    "num1_s0": 1.0, "num2_s1": 0.0, "num2_s0": 0.9578542053444061, "den1_s2": 0.0025576574088411043,
    "den1_s1": 0.007928763379237898, "den1_s0": 0.9996630580315227, "den2_s1": 0.9816039033674231,
    "den2_s0": 0.0,
}  # fmt: skip


def test_exact_guarded_gives_the_plateau_at_a_nearly_shorted_port():
    """Defect (4) under ``exact-guarded``: FALSE_LOW's strut has a pole at 8.1e16 rad/s (a numerically
    near-shorted port), above FAST_POLE_LIMIT, so the member goes to the dense grid and gets the passive
    car, f = 5 (the dense grid's own error against the exact passive reference: 9e-7), where
    exact-checked gives 4.771492. In a batch with an ordinary member (ORDINARY: the committed degree-3
    optimum, poles below 135 rad/s), that member keeps exact-checked's value bit for bit."""
    exp = _network_bound_experiment("series", 3, "none")
    params = {n: np.array([v]) for n, v in FALSE_LOW.items()}
    reals = exact.strut_realisations(exp.car, params, spectral.strut_polys(exp.car, params))
    assert exact.strut_pole_speed(reals)[0] > 1e6 * exact.FAST_POLE_LIMIT  # measured 8.1e16
    ref = exact.rms(exp.passive, exp.road)
    checked, _ = exact.checked_rms(exp.car, exp.road, params)
    assert _objective(checked, ref) < 4.8  # the artefact, without the guard
    out, suspect = exact.checked_rms(exp.car, exp.road, params, fast_pole_limit=exact.FAST_POLE_LIMIT)
    assert bool(suspect[0]) and abs(_objective(out, ref) - 5.0) < 2e-6
    # batch independence: the other member is untouched; the dispatch gives the same numbers
    both = {n: np.array([ORDINARY[n], FALSE_LOW[n]]) for n in FALSE_LOW}
    plain, _ = exact.checked_rms(exp.car, exp.road, both)
    guarded, flags = exact.checked_rms(exp.car, exp.road, both, fast_pole_limit=exact.FAST_POLE_LIMIT)
    speeds = exact.strut_pole_speed(
        exact.strut_realisations(exp.car, both, spectral.strut_polys(exp.car, both))
    )
    assert speeds[0] < 1e3 and list(flags) == [False, True]
    assert abs(_objective(guarded, ref) - 4.995117) < 1e-6
    assert all(guarded[t][0] == plain[t][0] for t in guarded)
    assert all(guarded[t][1] == out[t][0] for t in guarded)
    dispatched = exact.stationary_rms(exp.car, exp.road, both, evaluator="exact-guarded")
    assert all(np.array_equal(dispatched[t], guarded[t]) for t in guarded)


def test_exact_guarded_needs_a_rational_road():
    from suspbench.physics.road import ISO_CLASSES, RoadSpec
    from suspbench.physics.vehicle import passive_car

    iso = RoadSpec("iso8608", gd0=ISO_CLASSES["C"], speed=20.0)
    with pytest.raises(ValueError, match="exact-guarded"):
        exact.stationary_rms(passive_car(), iso, evaluator="exact-guarded")
    assert exact.fast_pole_limit("exact-guarded") == exact.FAST_POLE_LIMIT
    assert exact.fast_pole_limit("exact-checked") is None


def test_a_realised_pole_on_a_check_frequency_is_nan_not_an_error():
    """One member of a batch with s I - A exactly singular at a check frequency (a lossless pair at
    +-j w, w on the check grid) made the whole batched solve raise, and a degree-4 network-bound job with
    it (session 23, series, seed 2) failed. Now that member's k(s) is NaN there (the check then flags it:
    dense grid) and the others keep their value: k(s) = 1 + 1/(s + 1) + 1/(s + 2) in closed form."""
    w = 2 * np.pi * exact.CHECK_FREQUENCIES_HZ[0]
    A = np.array([[[0.0, -w], [w, 0.0]], [[-1.0, 0.0], [0.0, -2.0]]])
    real = exact.StrutRealisation(
        a2=np.zeros(2),
        a1=np.zeros(2),
        a0=np.ones(2),
        A=A,
        b=np.ones((2, 2)),
        c=np.ones((2, 2)),
        bad=np.zeros(2, bool),
    )
    s = 2j * np.pi * exact.CHECK_FREQUENCIES_HZ
    m = s[None, :, None, None] * np.eye(2) - A[:, None]
    with pytest.raises(np.linalg.LinAlgError):  # the batched solve alone raises: the case is real
        np.linalg.solve(m, np.ones(m.shape[:-1] + (1,)))
    k = real(s)
    assert np.isnan(k[0, 0]) and np.all(np.isfinite(k[0, 1:]))
    assert np.allclose(k[1], 1 + 1 / (s + 1) + 1 / (s + 2), rtol=1e-13)

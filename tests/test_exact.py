"""The exact evaluator against independent computations.

* a Schur / Bartels-Stewart Lyapunov solve (scipy) of the augmented system assembled independently
  from ``timedomain.state_space`` (its own strut split and realisation) plus the road filter;
* a very fine pointwise quadrature of the output PSD (``tests.psd_oracle.output_psd``) on smooth cases;
* a long time-domain run (statistical tolerance);
* the sharp cases that fooled the grid; the exact limits R = 0, L = 0, C = 0; the fallback.
"""

from __future__ import annotations

import itertools
import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
from scipy import linalg

from suspbench.optimise.space import family_space
from suspbench.physics import exact, spectral, timedomain
from suspbench.physics.metrics import METRICS
from suspbench.physics.netlist import parse_netlist
from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
from suspbench.physics.vehicle import PAPER_VEHICLE, build_car, passive_car
from tests import psd_oracle

V = PAPER_VEHICLE
TABLE2_A = {"C1": 8e-3, "L1": 18.8e-3, "R1": 2908.0, "R2": 2984.0, "R3": 2992.0}
#: a Q ~ 1800 strut resonance (0.006 Hz wide at 10.5 Hz): the case that fooled the first grid
SHARP_A = {"C1": 5.40301e-3, "L1": 42.3067e-3, "R1": 0.0, "R2": 4983.5, "R3": 0.0}
RTOL = 1e-9


def road(speed=20.0, coherence=0.0, model="filtered", delay=None, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # eq17's caveat
        return RoadSpec(
            model=model,
            gd0=ISO_CLASSES["C"],
            speed=speed,
            coherence=coherence,
            delay=resolve_delay("wheelbase", V, speed) if delay is None else delay,
            **kw,
        )


def lyapunov_reference(car, r, params=None) -> dict[str, float]:
    """Independent: timedomain.state_space + two road states, one scipy Lyapunov solve, expm lag."""
    ss = timedomain.state_space(car, params)
    alpha, beta = r.ou_parameters()
    n = ss.A.shape[0]
    # state [z_L, z_R, x_F (car driven by the front road), x_R (car driven by the undelayed rear road)]
    M = np.zeros((2 + 2 * n, 2 + 2 * n))
    M[:2, :2] = -alpha * np.eye(2)
    M[2 : 2 + n, :2], M[2 : 2 + n, 2 : 2 + n] = ss.B[:, :2], ss.A
    M[2 + n :, :2], M[2 + n :, 2 + n :] = ss.B[:, 2:], ss.A
    Q = np.zeros_like(M)
    Q[:2, :2] = beta**2 * np.array([[1.0, r.coherence], [r.coherence, 1.0]])
    # diagonal balancing (a similarity: same answer, far better conditioned for stiff strut poles)
    M, (sc, _) = linalg.matrix_balance(M, permute=False, separate=True)
    Q = Q / sc[:, None] / sc[None, :]
    S = linalg.solve_continuous_lyapunov(M, -Q)
    CF = np.hstack([ss.D[:, :2], ss.C, 0 * ss.C]) * sc
    CR = np.hstack([ss.D[:, 2:], 0 * ss.C, ss.C]) * sc
    lag = linalg.expm(M * r.delay) @ S
    var = np.einsum("pi,ij,pj->p", CF, S, CF) + np.einsum("pi,ij,pj->p", CR, S, CR)
    var += 2 * np.einsum("pi,ij,pj->p", CF, lag, CR)
    return {m: math.sqrt(max(v, 0.0)) for m, v in zip(METRICS, var, strict=True)}


def _kind(metric: str) -> str:
    return "acc" if metric.endswith("_acc") else metric[:3]


def assert_close(got, want, rtol=RTOL, i=0):
    """Relative agreement of each RMS; an output that vanishes (roll on identical tracks) agrees to
    the rounding of its unit group's variance (RMS ~ sqrt(1e-14) of the group's largest)."""
    for m in METRICS:
        group = [k for k in METRICS if _kind(k) == _kind(m)]
        atol = 1e-7 * max(abs(want[k]) for k in group)
        np.testing.assert_allclose(got[m][i], want[m], rtol=rtol, atol=atol, err_msg=m)


CARS = {
    "passive": lambda: passive_car(),
    "series_a": lambda: build_car(V, "series", "bridge_a", TABLE2_A),
    "parallel_d": lambda: build_car(V, "parallel", "sp_d", TABLE2_A),
    "winding": lambda: build_car(replace(V, winding_r=0.7, winding_l=2e-3), "series", "bridge_c", TABLE2_A),
    "smith_wang": lambda: build_car(
        V, parse_netlist("k w v\nc w x\nb x v\nk2 x v 10k", port=("w", "v"), domain="mechanical"), None, {}
    ),
}


@pytest.mark.parametrize("name", list(CARS))
@pytest.mark.parametrize(
    ("speed", "rho", "model"),
    [(20 / 3.6, 0.0, "filtered"), (20.0, 0.5, "filtered"), (40.0, 1.0, "filtered"), (20.0, 0.3, "eq17")],
)
def test_matches_independent_lyapunov_solve(name, speed, rho, model):
    car = CARS[name]()
    r = road(speed, rho, model)
    # the winding's -2.3e6 rad/s pole limits the reference itself to ~2e-9 (exact vs a 2e6-point
    # quadrature: 1e-11)
    assert_close(exact.rms(car, r), lyapunov_reference(car, r), rtol=3e-9 if name == "winding" else RTOL)


@pytest.mark.parametrize("network", ["bridge_a", "bridge_c", "sp_d", "sp_f"])
def test_every_zero_limit_in_one_batch(network):
    """R = 0 / L = 0 shorts and C = 0 opens, all 32 patterns in one batch (mixed filter orders:
    the padding with cancelled factors), each against the independent Lyapunov solve."""
    car = build_car(V, "series", network, TABLE2_A)
    pats = np.array(list(itertools.product([0.0, 1.0], repeat=5)))
    params = {n: TABLE2_A[n] * pats[:, j] for j, n in enumerate(TABLE2_A)}
    r = road(20.0, 0.3)
    got = exact.rms(car, r, params)
    for i in range(len(pats)):
        assert_close(got, lyapunov_reference(car, r, {k: v[i] for k, v in params.items()}), i=i)


def test_shorted_port_is_the_passive_strut():
    car = build_car(V, "series", "bridge_a", dict(TABLE2_A, R1=0.0, R2=0.0))
    a, p = exact.rms(car, road()), exact.rms(passive_car(), road())
    for m in METRICS:
        np.testing.assert_allclose(a[m], p[m], rtol=1e-10, err_msg=m)


def test_rigid_strut_is_not_finite():
    """A shorted port in the parallel layout locks the strut (Y = infinity): no finite RMS."""
    car = build_car(V, "parallel", "bridge_a", TABLE2_A)
    params = {k: np.array([v, 0.0 if k in ("R1", "R2", "R3") else v]) for k, v in TABLE2_A.items()}
    got = exact.rms(car, road(), params)
    assert np.isfinite(got["body_acc"][0]) and not np.isfinite(got["body_acc"][1])


@pytest.mark.parametrize("rho", [0.0, 0.5, 1.0])
def test_symmetric_split_equals_full_model(rho):
    car = CARS["series_a"]()
    rng = np.random.default_rng(3)
    params = {k: v * rng.uniform(0.3, 2.0, 5) for k, v in TABLE2_A.items()}
    r = road(20.0, rho)
    a = exact.rms(car, r, params, method="split")
    b = exact.rms(car, r, params, method="full")
    for m in METRICS:
        np.testing.assert_allclose(a[m], b[m], rtol=1e-10, atol=1e-7 * np.max(a["body_acc"]), err_msg=m)


def test_asymmetric_car_matches_lyapunov_and_mirrors():
    base = CARS["series_a"]()
    other = build_car(
        V, "series", "bridge_c", {"C1": 8.4e-3, "L1": 3.5e-3, "R1": 857, "R2": 3000, "R3": 1350}
    )
    car1 = base.replace_strut(["rr"], other.struts["rr"])
    car2 = base.replace_strut(["lr"], other.struts["lr"])
    assert not car1.symmetric
    r = road(20.0, 0.3)
    a, b = exact.rms(car1, r), exact.rms(car2, r)
    assert_close(a, lyapunov_reference(car1, r))
    for left, right in (("sws_lr", "sws_rr"), ("dtl_lr", "dtl_rr"), ("sws_lf", "sws_rf")):
        assert a[left][0] == pytest.approx(b[right][0], rel=1e-10)
    assert a["sws_lr"][0] != pytest.approx(a["sws_rr"][0], rel=1e-3)


def fine_quadrature(car, r, params=None, n=400_000):
    """Pointwise PSD (|H|^2 with the delay inside) on a dense log grid, trapezoid rule, plus the
    closed-form K_t^2 G tail of the tyre loads above the grid."""
    f = np.geomspace(1e-5, 1e5, n)
    psd = psd_oracle.output_psd(car, r, f, params)
    var = np.einsum("bfk,f->bk", psd, spectral.trapezoid_weights(f))
    for j, m in enumerate(METRICS):
        if m.startswith("dtl"):
            var[:, j] += V.kt**2 * r.band_variance(f[-1], np.inf)
    return {m: math.sqrt(var[0, j]) for j, m in enumerate(METRICS)}


@pytest.mark.parametrize(("name", "speed"), [("passive", 20 / 3.6), ("series_a", 20.0)])
def test_matches_fine_pointwise_quadrature_on_smooth_cases(name, speed):
    car = CARS[name]()
    r = road(speed, 0.4)
    assert_close(exact.rms(car, r), fine_quadrature(car, r), rtol=2e-6)


@pytest.mark.parametrize("speed", [20 / 3.6, 20.0])
def test_sharp_q1800_resonance(speed):
    """The Q ~ 1800 network (a strut root with damping ratio ~3e-4): exact against the Lyapunov solve."""
    car = CARS["series_a"]()
    r = road(speed, 0.0)
    params = {k: np.array([v]) for k, v in SHARP_A.items()}
    roots = np.concatenate([np.roots(p[0]) for p in car.struts["lr"].polys(params) if np.any(p)])
    roots = roots[np.abs(roots) > 0]
    assert np.min(-roots.real / np.abs(roots)) < 1e-3  # the case is really sharp
    assert_close(exact.rms(car, r, params), lyapunov_reference(car, r, SHARP_A))


def test_fast_road_with_long_delay():
    """40 m/s, 0.07 s delay: the cross term oscillates with period 14 Hz far into the tyre-load band."""
    car = CARS["series_a"]()
    for rho in (0.0, 0.7):
        r = road(40.0, rho, delay=0.07)
        assert_close(exact.rms(car, r), lyapunov_reference(car, r))


def test_delay_matters():
    """A check that the lag term is live: no delay vs the wheelbase delay differ, both exact."""
    car = CARS["series_a"]()
    r0, r1 = road(20.0, 0.0, delay=0.0), road(20.0, 0.0)
    a, b = exact.rms(car, r0), exact.rms(car, r1)
    assert_close(a, lyapunov_reference(car, r0))
    assert abs(a["pitch_acc"][0] / b["pitch_acc"][0] - 1) > 0.05


def test_fallback_triggers_when_a_mode_sits_on_the_road_pole():
    """Tune n00 so that the road pole -alpha equals a real car mode: the modal residues blow up
    and cancel, the member is flagged and re-solved by Bartels-Stewart, and still agrees."""
    car = CARS["series_a"]()
    sym, _ = exact.symmetric_parts(car)
    lam = np.linalg.eigvals(sym.A[0])
    real = lam[(np.abs(lam.imag) == 0) & (np.abs(lam) < 100)].real
    assert real.size
    speed = 20.0
    n00 = -real[0] / (2 * np.pi * speed)
    r = road(speed, 0.0, n00=n00)
    alpha, beta = r.ou_parameters()
    assert abs(alpha + real[0]) < 1e-12 * alpha
    assert exact._variances_flagged(car, r)[1][0] == exact.LYAPUNOV
    assert_close(exact.rms(car, r), lyapunov_reference(car, r))


def test_batch_equals_single_evaluations():
    car = CARS["series_a"]()
    rng = np.random.default_rng(5)
    params = {k: v * rng.uniform(0.2, 2, 6) for k, v in TABLE2_A.items()}
    params["R2"][2] = 0.0
    params["C1"][4] = 0.0
    batch = exact.rms(car, road(), params)
    for i in range(6):
        one = exact.rms(car, road(), {k: v[i : i + 1] for k, v in params.items()})
        for m in METRICS:
            assert batch[m][i] == pytest.approx(one[m][0], rel=1e-11), m


def test_realisation_reproduces_the_dynamic_stiffness():
    car = CARS["parallel_d"]()
    params = {k: np.array([v, 0.0 if k == "L1" else v]) for k, v in TABLE2_A.items()}
    num, den = car.struts["lr"].polys(params)
    re = exact.realise_strut(num, den)
    s = 2j * np.pi * np.geomspace(0.01, 300, 30)
    want = car.struts["lr"].dynamic_stiffness(s, params)
    np.testing.assert_allclose(re(s), want, rtol=1e-9)


@pytest.mark.slow
def test_long_time_domain_run():
    """3 x 600 s at 2 ms (foh): the scatter of the mean square is ~0.7 % (1 sigma) for the working spaces."""
    car = CARS["series_a"]()
    r = road(20 / 3.6, 0.5)
    ref = exact.rms(car, r)
    runs = [timedomain.random_rms(car, r, duration=600.0, dt=2e-3, seed=s) for s in range(3)]
    for m in METRICS:
        t_rms = math.sqrt(np.mean([x[m] ** 2 for x in runs]))
        assert t_rms == pytest.approx(float(ref[m][0]), rel=0.02), m


def test_dispatch_and_config_option():
    from suspbench.config.loader import validate_config
    from suspbench.errors import UserError

    car = CARS["series_a"]()
    iso = road(20.0, 0.0, model="iso8608")
    assert not exact.use_exact(iso) and exact.use_exact(road())
    assert not exact.use_exact(road(), "grid")
    with pytest.raises(ValueError, match="rational road"):
        exact.stationary_rms(car, iso, evaluator="exact")
    g = exact.stationary_rms(car, road(), evaluator="grid")
    e = exact.stationary_rms(car, road())
    assert g["body_acc"][0] == pytest.approx(e["body_acc"][0], rel=2e-3)
    assert g["body_acc"][0] != e["body_acc"][0]
    with pytest.raises(UserError, match="road.model"):
        validate_config({"evaluator": "exact", "road": {"model": "iso8608"}})


def test_fallback_names_scipys_near_singular_warning_once(monkeypatch):
    """scipy warns (in its own terms) when two modes have lambda_i + lambda_j ~ 0 and it perturbs the
    Lyapunov equation; the fallback says it once, in the model's terms, and keeps the value; any other
    warning passes through unchanged."""
    import warnings

    from scipy import linalg

    car = CARS["series_a"]()
    sym, _ = exact.symmetric_parts(car)
    r = road()
    alpha, beta = r.ou_parameters()
    mix = np.array([[np.sqrt(0.5)]])
    plain = exact.lyapunov_variance(sym, 0, alpha, beta, mix, r.delay)
    real = linalg.solve_continuous_lyapunov

    def noisy(a, q):
        warnings.warn(
            'Input "a" has an eigenvalue pair whose sum is very close to zero.', RuntimeWarning, stacklevel=2
        )
        warnings.warn("something else", UserWarning, stacklevel=2)
        return real(a, q)

    monkeypatch.setattr(linalg, "solve_continuous_lyapunov", noisy)
    monkeypatch.setattr(exact, "_NEAR_SINGULAR_SEEN", [])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        first = exact.lyapunov_variance(sym, 0, alpha, beta, mix, r.delay)
        exact.lyapunov_variance(sym, 0, alpha, beta, mix, r.delay)
    texts = [str(w.message) for w in caught]
    assert sum(t == exact.NEAR_SINGULAR for t in texts) == 1  # once, not per candidate
    assert texts.count("something else") == 2 and not any("Input" in t for t in texts)
    np.testing.assert_array_equal(first, plain)


#: A degree-4 positive-real strut (static spring) at which a multistart run reported f = 0 (job
#: b5284b8786b0 of a 64-search multistart bound run, not committed): alone it is a violent strut (body_acc
#: RMS 634 m/s^2);
#: in a batch with other candidates its symmetric part is flagged for the Lyapunov fallback, which returns
#: negative variances (-5.2e6), and rms() clips them to an RMS of exactly 0.
_ZERO_CANDIDATE = {
    "g": 483.24304851865423, "num1_s2": 0.0035733669361200796, "num1_s1": 1.3951002565192862e-07,
    "num1_s0": 3.0221888043419086e-07, "num2_s1": 0.002390653036794768, "num2_s0": 6.140284894044005e-05,
    "den1_s2": 5.912573090320475e-08, "den1_s1": 5.585253644702927e-08, "den1_s0": 4.0777954280832295e-07,
    "den2_s1": 5.1707215691420845e-08, "den2_s0": 1.956939235762482e-08,
}  # fmt: skip


def strut_bound_experiment():
    """The degree-4 strut bound's experiment (static spring, Eq. 15, the optimisation road)."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import validate_config
    from suspbench.optimise.reference import OPTIMISATION_ROAD

    cfg = validate_config(
        {
            "vehicle": "paper",
            "suspension": {"layout": {"positive_real": {"degree": 4, "static": "spring"}}},
            "road": dict(OPTIMISATION_ROAD),
            "optimise": {"constraints": "paper"},
            "evaluate": [],
        }
    )
    return build_experiment(cfg)


def test_a_candidates_rms_does_not_depend_on_its_batch():
    exp = strut_bound_experiment()
    family = exp.car.struts[exp.car.tuned[0]].family
    space = family_space(family)
    x = np.array([_ZERO_CANDIDATE[n] for n in family.names])
    U = np.vstack([space.to_unit(x), np.random.default_rng(0).random((12, len(x)))])
    X = space.to_physical(U)
    batch = exact.rms(exp.car, exp.road, {n: X[:, i] for i, n in enumerate(family.names)})
    alone = exact.rms(exp.car, exp.road, {n: X[:1, i] for i, n in enumerate(family.names)})
    for name in ("body_acc", "sws_rr", "dtl_rr"):
        a, b = float(alone[name][0]), float(batch[name][0])
        # finite, never clipped to 0, the same in and out of a batch (on the dense grid: to the rounding
        # of its sums over the grid's nodes, which depend on how many members share the grid call)
        assert a > 0 and abs(b - a) <= 1e-10 * a, (name, a, b)

"""The exact evaluator's guarantees: every member it cannot vouch for is re-solved by a robust route or
is non-finite, each case against an independent route; no member's value depends on its batch."""

from __future__ import annotations

import numpy as np
import pytest

from suspbench.errors import UserError
from suspbench.optimise.space import family_space
from suspbench.physics import exact, kernel, spectral

TERMS = ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")

#: A degree-4 PR strut (static spring) that a local search from the degree-3 optimum plus a parallel
#: inerter (b = 30 kg) ended at: its admittance has a pole at -2.25e7 rad/s (a 5.5e7 N s/m damper in
#: series with a 2.4 kg inerter). Its controllable-form realisation loses digits (k(s) off by 1.3e-5),
#: and the modal sum on it gives 4.826404 (feasible, below the bound 4.838402); the truth is 4.831329,
#: with body_acc 0.15 % above passive (infeasible under Eq. 15).
FAST_POLE = {
    "g": 9677.572046262165, "num1_s2": 2.9910111330601024e-06, "num1_s1": 0.00028394395784577317,
    "num1_s0": 0.0010772245820487086, "num2_s1": 0.47218301719667194, "num2_s0": 0.0,
    "den1_s2": 0.024152519960282275, "den1_s1": 0.05640047225757093, "den1_s0": 0.023529202727816795,
    "den2_s1": 1.0312638352718091e-08, "den2_s0": 0.036998338092358335,
}  # fmt: skip

#: The network-level degree-4 PR admittance (parallel layout) that a PSO run of the bound under Eq. 15
#: ended on where a negative variance was clipped to an RMS of 0 ("feasible" at f = 0). Its slowest modes
#: (Re lambda ~ -1e-7 rad/s) sit next to modes at 8.7e9 rad/s, below the eigenvalues' rounding there:
#: marginal at double precision. The frequency grid gives body_acc 7.8 x passive.
FALSE_ZERO = {
    "g": 0.18382102911738069, "num1_s2": 0.0, "num1_s1": 0.9999990180228937, "num1_s0": 1e-08,
    "num2_s2": 0.0667866138120848, "num2_s1": 0.7273657264847811, "num2_s0": 1.0,
    "den1_s2": 0.0, "den1_s1": 0.0004018254624284877, "den1_s0": 1e-08,
    "den2_s2": 1.535508953496034e-05, "den2_s1": 9.354925591765632e-05, "den2_s0": 0.0006372597424852374,
}  # fmt: skip

#: A nearly shorted port (series, degree 3, no constraints): Y_e has poles at -1.6e8 and -2.8e7 rad/s and
#: a cancelled pair at -2.4e-5 rad/s; the car has modes at 8e16 rad/s next to its own (1-100 rad/s), where
#: the modal sum loses the slow modes' digits (it gives f = 4.771492); the dense grid gives the passive
#: car, f = 5.
FALSE_LOW = {
    "g": 2.1711170065085703, "num1_s2": 0.014069527389361859, "num1_s1": 3.147431968593587e-05,
    "num1_s0": 0.0026030046253673815, "num2_s1": 0.27051235748225083, "num2_s0": 2.5005034748971414e-06,
    "den1_s2": 1.8020837657881097e-08, "den1_s1": 0.46900381167464156, "den1_s0": 1.7660680735122038e-06,
    "den2_s1": 2.9970082715359706e-08, "den2_s0": 0.13564654938815884,
}  # fmt: skip

#: A whole-strut optimum of the bound study (degree 3, factors, static spring, Eq. 15): strut poles up to
#: 4.65e8 rad/s. Its modal sum flags itself as ill-conditioned; one Schur solve of its realisation then
#: gives f = 4.643, while the dense grid and a Lyapunov solve of the car realised independently give
#: 5.000 (the passive plateau): the Schur solve is wrong without a warning.
FOOLED_SCHUR = {
    "g": 1111.644125992985, "num1_s0": 0.9999772120534918, "num1_s1": 2.237843654766743e-08,
    "num1_s2": 0.0, "den1_s0": 0.7410735890374843, "den1_s1": 1.00036848148751e-08, "den1_s2": 0.0,
}  # fmt: skip

#: Two optima with a fast strut mode on either side of STIFF_POLE_LIMIT. STIFF_BELOW, a search optimum
#: (series, b = 308 kg, Eq. 15, c_r tuned): fastest mode 7.4e8 rad/s, where the modal sum is within 1e-8
#: of a fine grid. STIFF_ABOVE, a degree-4 network-bound optimum (series, Eq. 15): fastest mode 4.7e9
#: rad/s, where the modal sum is 9e-5 low without flagging itself.
STIFF_BELOW_NETLIST = "R1 a c\nR2 a d\nR3 b c\nL1 c d\nC1 a b"
STIFF_BELOW = {
    "C1": 0.0008499561588624871, "L1": 1.0080901224845495e-05, "R1": 5000.0, "R2": 4999.9999997117875,
    "R3": 4999.999999967492, "c": 1572.7552914695918,
}  # fmt: skip
STIFF_ABOVE = {
    "g": 9.99538623875131, "num1_s0": 1e-06, "num1_s1": 7.369151532791653e-08,
    "num1_s2": 0.008486127235999483, "num2_s0": 0.034809296593642756, "num2_s1": 0.02086992966990252,
    "num2_s2": 0.0044171025883625445, "den1_s0": 0.9998744008955934, "den1_s1": 0.05230242969302389,
    "den1_s2": 0.007342278164823176, "den2_s0": 1.0108124453250587e-07, "den2_s1": 4.9220635414765506e-08,
    "den2_s2": 6.866570034659316e-08,
}  # fmt: skip

#: The series / no constraints / degree-3 network-bound optimum from seed 0 (f = 4.995117).
ORDINARY = {
    "g": 0.5307699040288304, "num1_s2": 0.002616270402262639, "num1_s1": 0.007931580264464189,
    "num1_s0": 1.0, "num2_s1": 0.0, "num2_s0": 0.9578542053444061, "den1_s2": 0.0025576574088411043,
    "den1_s1": 0.007928763379237898, "den1_s0": 0.9996630580315227, "den2_s1": 0.9816039033674231,
    "den2_s0": 0.0,
}  # fmt: skip


@pytest.fixture(scope="module")
def strut_exp():
    from tests.test_exact import strut_bound_experiment

    return strut_bound_experiment()


def _objective(out, ref, i=0):
    return sum(float(out[t][i] / ref[t][0]) for t in TERMS)


def _reference_grid(car, road, params):
    """An independent dense grid: other nodes and a wider band than DENSE_GRID_HZ."""
    return spectral.rms(car, road, params, grid=spectral.log_grid(1e-6, 1e9, 100000))


def _network_bound_experiment(layout: str, degree: int, constraints: str):
    """The network-level bound's experiment (configs/bound.yaml's road and objective)."""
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


def _routes(car, road, params):
    return exact._variances_flagged(car, road, params)[1]


def test_a_realisation_off_its_admittance_goes_to_the_dense_grid(strut_exp):
    exp = strut_exp
    params = {n: np.array([v]) for n, v in FAST_POLE.items()}
    assert _routes(exp.car, exp.road, params)[0] == exact.DENSE_GRID
    ref = exact.rms(exp.passive, exp.road)
    out = exact.rms(exp.car, exp.road, params)
    truth = _reference_grid(exp.car, exp.road, params)
    ref_grid = _reference_grid(exp.passive, exp.road, None)
    ratios_truth = np.array([float(truth[t][0] / ref_grid[t][0]) for t in TERMS])
    ratios = np.array([float(out[t][0] / ref[t][0]) for t in TERMS])
    assert np.max(np.abs(ratios - ratios_truth)) < 2e-6, ratios - ratios_truth
    assert abs(_objective(out, ref) - 4.831329) < 5e-6
    assert ratios[0] > 1.001  # infeasible under Eq. 15: not an optimum


def test_ordinary_members_take_the_modal_sum(strut_exp):
    """Random PR struts (a swarm's worth): most members are solved by the modal sum, and each member's
    value is the same alone and in the batch: bit for bit by the modal sum, to 1e-9 on the dense grid
    (measured 3e-12: its quadrature is vectorised over the batch)."""
    fam = strut_exp.car.struts[strut_exp.car.tuned[0]].family
    X = family_space(fam).to_physical(np.random.default_rng(3).random((40, len(fam.names))))
    params = {n: X[:, i] for i, n in enumerate(fam.names)}
    routes = _routes(strut_exp.car, strut_exp.road, params)
    assert np.sum(routes == exact.MODAL) >= 20
    batch = exact.rms(strut_exp.car, strut_exp.road, params)
    for i in (0, 7, 19, 39):
        alone = exact.rms(
            strut_exp.car, strut_exp.road, {n: X[i : i + 1, j] for j, n in enumerate(fam.names)}
        )
        for t in TERMS:
            a, b = float(alone[t][0]), float(batch[t][i])
            if routes[i] == exact.MODAL:
                assert a == b, (i, t, a, b)
            else:
                assert abs(a - b) <= 1e-9 * abs(a) or not (np.isfinite(a) or np.isfinite(b)), (i, t, a, b)


def test_a_negative_variance_is_resolved_again_and_never_clipped(strut_exp, monkeypatch):
    """A member whose modal sum gives a negative variance goes to the checked Lyapunov route; if that
    too gives a negative variance, the dense grid decides: the member has the grid's value, never 0."""
    from suspbench.physics import spectral

    exp = strut_exp
    real = kernel.car_variances

    def negative(*args):
        total, rank = real(*args)
        total = total.copy()
        total[:, 0] = -5.2e6  # what a failed solve gave the clipped candidate
        return total, np.maximum(rank, kernel.RANK[kernel.NEGATIVE])

    monkeypatch.setattr(kernel, "car_variances", negative)
    out, routes = exact._variances_flagged(exp.passive, exp.road)
    assert routes[0] == exact.LYAPUNOV and out["body_acc"][0] > 0  # re-solved: the passive car's value
    # both solves give negative variances (whose terms are of the usual size)
    monkeypatch.setattr(exact, "_lyapunov_solve", lambda M, Q, CF, *a: (-np.ones(len(CF)), np.ones(len(CF))))
    out, routes = exact._variances_flagged(exp.passive, exp.road)
    lo, hi, n = exact.DENSE_GRID_HZ
    grid = spectral.rms(exp.passive, exp.road, grid=spectral.log_grid(lo, hi, int(n)))
    assert routes[0] == exact.DENSE_GRID
    for t in TERMS:
        assert out[t][0] == float(grid[t][0]) ** 2 > 0, t


def test_a_visible_undamped_mode_is_not_finite_and_never_zero():
    """FALSE_ZERO: its slowest modes' damping is below the rounding of its 8.7e9 rad/s modes and they are
    visible in the outputs: marginal at double precision, so the RMS is infinite, never 0 (the dense grid
    cannot settle it either: body_acc 99 x passive on its 20,000 nodes, 255 x on 40,000, 353 x on
    400,000 over the same band)."""
    from suspbench.optimise.objective import WORST_OBJECTIVE, WORST_VIOLATION, Objective

    exp = _network_bound_experiment("parallel", 4, "paper")
    params = {n: np.array([v]) for n, v in FALSE_ZERO.items()}
    out = exact.rms(exp.car, exp.road, params)
    assert all(not np.isfinite(out[t][0]) for t in TERMS)
    lo, hi, n = exact.DENSE_GRID_HZ
    on = [float(spectral.rms(exp.car, exp.road, params, grid=spectral.log_grid(lo, hi, k))["body_acc"][0])
          for k in (int(n), 2 * int(n))]  # fmt: skip
    assert max(on) > 2.0 * min(on)  # twice the nodes change it by a factor: the grid does not converge
    names = tuple(FALSE_ZERO)
    ref = {k: float(v[0]) for k, v in exact.rms(exp.passive, exp.road).items()}
    x = np.array([[FALSE_ZERO[n] for n in names]])
    f, v = Objective(exp.car, exp.road, names, ref, dict.fromkeys(TERMS, 1.0), evaluator="exact")(x)
    assert (f[0], v[0]) == (WORST_OBJECTIVE, WORST_VIOLATION)  # invalid, never "feasible at 0"


def test_a_hidden_marginal_mode_is_left_out():
    """The degree-3 free PR strut that embeds a degree-2 optimum with a cancelled factor, on a car whose
    rear struts have no static stiffness: a mode at the origin (1.5e-15 rad/s) that no output sees. Left
    out of the sum, it changes nothing: the same RMS as the degree-2 member, which has no such mode."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import validate_config
    from suspbench.optimise.reference import OPTIMISATION_ROAD

    def experiment(degree):
        return build_experiment(
            validate_config(
                {
                    "vehicle": "paper",
                    "suspension": {"layout": {"positive_real": {"degree": degree}}},
                    "road": dict(OPTIMISATION_ROAD),
                    "evaluate": [],
                }
            )
        )

    low, high = experiment(2), experiment(3)
    fam = high.car.struts[high.car.tuned[0]].family
    v2 = {  # a PSO optimum of the degree-2 family (tests/test_pr_nested.py's nested run)
        "g": 2473.9967099282953, "num1_s2": 0.0015087418818791436, "num1_s1": 0.06226077647921087,
        "num1_s0": 0.07100185908790187, "den1_s2": 0.0030344411388029593, "den1_s1": 0.04074781740997321,
        "den1_s0": 0.0016688784519691311,
    }  # fmt: skip
    v3 = fam.embed(v2)
    lam = exact.modes(high.car, {k: np.array([x]) for k, x in v3.items()})[0]
    assert np.min(np.abs(lam)) < 1e-6  # the mode at the origin
    a = exact.rms(low.car, low.road, {k: np.array([x]) for k, x in v2.items()})
    b = exact.rms(high.car, high.road, {k: np.array([x]) for k, x in v3.items()})
    for t in TERMS:
        assert np.isfinite(a[t][0]) and abs(b[t][0] / a[t][0] - 1) < 1e-9, (t, a[t][0], b[t][0])


def test_a_nearly_shorted_port_gives_the_passive_plateau():
    """FALSE_LOW: a mode above FAST_POLE_LIMIT sends the member to the dense grid, which gives the passive
    car (f = 5 within the grid's own error against the exact passive reference, 9e-7); in a batch with an
    ordinary member, that member keeps its value bit for bit."""
    exp = _network_bound_experiment("series", 3, "none")
    params = {n: np.array([v]) for n, v in FALSE_LOW.items()}
    assert exact.modes(exp.car, params)[0].__abs__().max() > 1e6 * exact.FAST_POLE_LIMIT  # measured 8e16
    ref = exact.rms(exp.passive, exp.road)
    out = exact.rms(exp.car, exp.road, params)
    assert abs(_objective(out, ref) - 5.0) < 2e-6
    lo, hi, n = exact.DENSE_GRID_HZ
    grid = spectral.log_grid(lo, hi, int(n))
    g, gref = (
        spectral.rms(exp.car, exp.road, params, grid=grid),
        spectral.rms(exp.passive, exp.road, grid=grid),
    )
    assert abs(_objective(g, gref) - 5.0) < 1e-9  # the route that shares nothing with the modal sum
    both = {n: np.array([ORDINARY[n], FALSE_LOW[n]]) for n in FALSE_LOW}
    routes = _routes(exp.car, exp.road, both)
    assert list(routes) == [exact.MODAL, exact.DENSE_GRID]
    pair = exact.rms(exp.car, exp.road, both)
    alone = exact.rms(exp.car, exp.road, {n: np.array([ORDINARY[n]]) for n in ORDINARY})
    assert all(pair[t][0] == alone[t][0] for t in TERMS)
    assert abs(_objective(pair, ref, 1) - _objective(out, ref)) < 1e-12
    assert abs(_objective(alone, ref) - 4.995117) < 1e-6


@pytest.mark.parametrize("name", ["exact-checked", "exact-guarded", "exact-fast"])
def test_only_exact_grid_and_auto_are_evaluators(name):
    from suspbench.config.loader import validate_config

    with pytest.raises(UserError) as err:
        validate_config({"evaluator": name})
    msg = str(err.value)
    assert "evaluator" in msg and name in msg and "exact" in msg and "\n" not in msg
    with pytest.raises(ValueError, match="auto, exact, grid"):
        exact.use_exact(None, name)


def test_exact_needs_a_rational_road():
    from suspbench.config.loader import validate_config

    with pytest.raises(UserError) as err:
        validate_config({"evaluator": "exact", "road": {"model": "iso8608", "class": "C"}})
    assert "road.model" in str(err.value) and "exact" in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("layout", ["series", "parallel"])
def test_compiled_strut_polynomials_equal_the_general_route_at_every_zero_pattern(layout):
    """Every searched network (one L, one C, up to three R) with every pattern of elements at exact 0
    (shorts and opens, loops of shorts and cut-off ports among them), in one batch: the compiled strut
    polynomials give the general route's admittance (reduced networks) at test frequencies, or both are
    infinite."""
    import itertools

    from suspbench.physics import structures
    from suspbench.physics.netlist import parse_netlist, polyval
    from suspbench.physics.vehicle import PAPER_VEHICLE, build_car

    s = 1j * np.geomspace(0.1, 1000.0, 7)
    rng = np.random.default_rng(2)
    tried = 0
    for st in structures.enumerate_structures("L=1,C=1,R=0..3"):
        net = parse_netlist(st.netlist)
        names = list(net.names)
        pats = np.array(list(itertools.product([0.0, 1.0], repeat=len(names))))
        typical = {"R": 1.0e3, "L": 2.0e-2, "C": 8.0e-3}
        params = {
            n: typical[net.element(n).kind] * rng.uniform(0.5, 2.0, len(pats)) * pats[:, j]
            for j, n in enumerate(names)
        }
        strut = build_car(PAPER_VEHICLE, layout, net, None).struts["lr"]
        assert strut._program is not None
        fast = strut.polys(params)
        slow = strut._general_polys(params)
        with np.errstate(all="ignore"):
            yf = polyval(fast[0], s) / polyval(fast[1], s)
            ys = polyval(slow[0], s) / polyval(slow[1], s)
        finite = np.isfinite(ys)
        assert np.array_equal(finite, np.isfinite(yf)), st.netlist
        np.testing.assert_allclose(yf[finite], ys[finite], rtol=1e-12, err_msg=st.netlist)
        tried += len(pats)
    assert tried > 1000


def _whole_strut_experiment():
    """The bound study's degree-3 whole strut (factors, static spring) under Eq. 15."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import validate_config
    from suspbench.optimise.reference import OPTIMISATION_ROAD

    layout = {"positive_real": {"degree": 3, "parametrisation": "factors", "static": "spring"}}
    return build_experiment(
        validate_config(
            {
                "vehicle": "paper",
                "suspension": {"layout": layout},
                "road": dict(OPTIMISATION_ROAD),
                "optimise": {"constraints": "paper"},
                "evaluate": [],
            }
        )
    )


def _stiffer(scale: float) -> dict[str, np.ndarray]:
    """FOOLED_SCHUR with its first-order terms scaled: the strut's fast pole moves up (x 1/scale)."""
    return {
        n: np.array([v * (scale if n in ("num1_s1", "den1_s1") else 1.0)]) for n, v in FOOLED_SCHUR.items()
    }


@pytest.mark.parametrize("scale", [0.3, 0.1])
def test_a_stiff_set_with_a_realisation_off_its_admittance_goes_to_the_grid(scale, monkeypatch):
    """Fastest modes of 1.5e9 and 4.7e9 rad/s (between STIFF_POLE_LIMIT and FAST_POLE_LIMIT) and a
    realisation that misses its admittance: no solve of that realisation vouches for the set, so it goes
    to the dense grid even if a Lyapunov solve of it would pass its check."""
    exp = _whole_strut_experiment()
    params = _stiffer(scale)
    big = float(np.abs(exact.modes(exp.car, params)[0]).max())
    assert exact.STIFF_POLE_LIMIT < big < exact.FAST_POLE_LIMIT, big
    monkeypatch.setattr(exact, "checked_lyapunov_variance", exact.lyapunov_variance)  # would pass
    assert exact._variances_flagged(exp.car, exp.road, params)[1][0] == exact.DENSE_GRID


@pytest.mark.parametrize("scale", [0.3, 0.1])
def test_a_stiff_sets_weighted_metrics_are_not_left_to_the_modal_sum(scale):
    """The same sets: their ISO 2631-1 weighted accelerations take the checked Lyapunov route or the
    grid, like their plain metrics, and agree with an independent dense grid to 1e-6 (left to the
    weighted modal sum, W_e pitch was off by up to 6e-5)."""
    exp = _whole_strut_experiment()
    params = _stiffer(scale)
    names = ["body_acc_wk", "pitch_acc_we"]
    got = exact.rms(exp.car, exp.road, params, metrics=names)
    want = spectral.rms(exp.car, exp.road, params, grid=spectral.log_grid(1e-6, 1e9, 100000), metrics=names)
    for name in names:
        assert abs(float(got[name][0]) / float(want[name][0]) - 1) < 1e-6, name


def test_a_lyapunov_solve_that_depends_on_its_coordinates_does_not_stand(monkeypatch):
    """FOOLED_SCHUR: the Lyapunov route's answer stands only if the same solve in a second coordinate
    system agrees. Unchecked, the route gives f = 4.643; checked, the set goes to the dense grid, which
    gives the independent grid's value (the passive plateau, f = 5) to 5e-6, its quadrature's error (at
    most 5e-7 on each of the five terms)."""
    exp = _whole_strut_experiment()
    params = {n: np.array([v]) for n, v in FOOLED_SCHUR.items()}
    ref = exact.rms(exp.passive, exp.road)
    out, routes = exact._variances_flagged(exp.car, exp.road, params)
    f = sum(float(np.sqrt(out[t][0]) / ref[t][0]) for t in TERMS)
    grid = _reference_grid(exp.car, exp.road, params)
    f_grid = _objective(grid, ref)
    assert routes[0] == exact.DENSE_GRID and abs(f - f_grid) < 5e-6 and f_grid > 4.999, (f, f_grid)
    with monkeypatch.context() as m:  # the route without its check: one solve, trusted
        m.setattr(exact, "checked_lyapunov_variance", exact.lyapunov_variance)
        out, routes = exact._variances_flagged(exp.car, exp.road, params)
    f_unchecked = sum(float(np.sqrt(out[t][0]) / ref[t][0]) for t in TERMS)
    assert routes[0] == exact.LYAPUNOV and f_unchecked < 4.7, f_unchecked


def _worst_term_error(got, want) -> float:
    return max(abs(float(got[t][0]) / float(want[t][0]) - 1.0) for t in TERMS)


def test_the_modal_sum_stops_where_its_accuracy_does(monkeypatch):
    """STIFF_POLE_LIMIT sits between where the modal sum is accurate and where it is not: left to the
    modal sum (the limit lifted), STIFF_BELOW is within 1e-7 of a fine grid on every Eq. 13 term and
    STIFF_ABOVE is off by more than 1e-5; with the limit, STIFF_ABOVE leaves the modal sum and agrees to
    1e-6."""
    from dataclasses import replace

    from suspbench.physics.netlist import parse_netlist
    from suspbench.physics.vehicle import PAPER_VEHICLE, build_car

    fine = spectral.log_grid(1e-6, 1e9, 200000)
    below_exp = _network_bound_experiment("series", 2, "paper")  # its road
    below = build_car(
        replace(PAPER_VEHICLE, b=308.0), "series", parse_netlist(STIFF_BELOW_NETLIST), STIFF_BELOW
    )
    above_exp = _network_bound_experiment("series", 4, "paper")
    above = {n: np.array([v]) for n, v in STIFF_ABOVE.items()}
    big_below = float(np.abs(exact.modes(below)[0]).max())
    big_above = float(np.abs(exact.modes(above_exp.car, above)[0]).max())
    assert big_below < exact.STIFF_POLE_LIMIT < big_above < exact.FAST_POLE_LIMIT, (big_below, big_above)
    want_below = spectral.rms(below, below_exp.road, grid=fine)
    want_above = spectral.rms(above_exp.car, above_exp.road, above, grid=fine)
    with monkeypatch.context() as m:
        m.setattr(exact, "STIFF_POLE_LIMIT", np.inf)
        got, routes = exact._variances_flagged(below, below_exp.road)
        assert routes[0] == exact.MODAL
        assert _worst_term_error({t: np.sqrt(v) for t, v in got.items()}, want_below) < 1e-7
        got, routes = exact._variances_flagged(above_exp.car, above_exp.road, above)
        assert routes[0] == exact.MODAL
        assert _worst_term_error({t: np.sqrt(v) for t, v in got.items()}, want_above) > 1e-5
    got, routes = exact._variances_flagged(above_exp.car, above_exp.road, above)
    assert routes[0] != exact.MODAL
    assert _worst_term_error({t: np.sqrt(v) for t, v in got.items()}, want_above) < 1e-6

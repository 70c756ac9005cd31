"""The third route: multistart local search (``optimise.method: multistart``, the routes' referee).

Known answers: Rastrigin in 2-D and 3-D (global 0 among a lattice of local minima), a constrained
optimum on the boundary, an optimum at an exact zero (the zero band of a log coordinate), and the
committed long-DE reference optima on the real objective (an independent optimiser's value).
Also: the same seed gives the same result, the starts are spaced and Deb-ordered, the callback stops a
run, the default settings leave job ids unchanged, bad settings are one-line errors, the plan counts it,
and the third-route verdicts of SEARCH.md on a made-up cell with every kind of verdict.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from suspbench.config.loader import validate_config
from suspbench.config.sweep import job_id
from suspbench.errors import ConfigError, UserError
from suspbench.optimise.multistart import minimise_multistart, pick_starts
from suspbench.optimise.space import SearchSpace


def _rastrigin(X):
    return 10 * X.shape[1] + (X**2 - 10 * np.cos(2 * np.pi * X)).sum(axis=1), np.zeros(len(X))


#: Shekel-10 (4-D, ten wells of different depth; global minimum -10.536409816692 at about (4, 4, 4, 4))
SHEKEL_A = np.array(
    [[4, 4, 4, 4], [1, 1, 1, 1], [8, 8, 8, 8], [6, 6, 6, 6], [3, 7, 3, 7],
     [2, 9, 2, 9], [5, 5, 3, 3], [8, 1, 8, 1], [6, 2, 6, 2], [7, 3.6, 7, 3.6]],
    dtype=float,
)  # fmt: skip
SHEKEL_C = np.array([0.1, 0.2, 0.2, 0.4, 0.4, 0.6, 0.3, 0.7, 0.5, 0.5])
#: Hartmann-3 (four local minima in the unit cube)
HART_A = np.array([[3, 10, 30], [0.1, 10, 35], [3, 10, 30], [0.1, 10, 35]])
HART_C = np.array([1.0, 1.2, 3.0, 3.2])
HART_P = 1e-4 * np.array([[3689, 1170, 2673], [4699, 4387, 7470], [1091, 8732, 5547], [381, 5743, 8828]])


def _shekel(X):
    d = ((X[:, None, :] - SHEKEL_A[None]) ** 2).sum(axis=2) + SHEKEL_C[None]
    return -(1.0 / d).sum(axis=1), np.zeros(len(X))


def _hartmann(X):
    e = (HART_A[None] * (X[:, None, :] - HART_P[None]) ** 2).sum(axis=2)
    return -(HART_C[None] * np.exp(-e)).sum(axis=1), np.zeros(len(X))


def _hartmann_minimum() -> float:
    """The global minimum by a second method: a tight Nelder-Mead from the published optimum
    (0.114614, 0.555649, 0.852547) (the published -3.86278 is rounded)."""
    from scipy.optimize import minimize

    m = minimize(
        lambda x: _hartmann(x[None])[0][0],
        [0.114614, 0.555649, 0.852547],
        method="Nelder-Mead",
        options={"xatol": 1e-12, "fatol": 1e-15, "maxiter": 20000},
    )
    assert abs(m.fun - -3.86278) < 1e-5
    return float(m.fun)


@pytest.mark.parametrize("seed", range(10))
def test_multimodal_known_minima_from_every_seed(seed):
    """The classic multistart benchmarks (Dixon & Szego): a few broad wells of different depth."""
    space = SearchSpace([0.0] * 4, [10.0] * 4, "linear")
    r = minimise_multistart(_shekel, space, seed=seed, samples=128, starts=4)
    assert abs(r.fun - -10.536409816692) < 1e-6 and np.allclose(r.x, 4.0, atol=1e-2), (r.fun, r.x)
    stages = [h["stage"] for h in r.history]
    assert stages == ["sample"] + ["local"] * 4  # the design (one batch of 128), then the searches
    assert r.history[0]["evaluations"] == 128 and r.history[-1]["evaluations"] == r.evaluations > 128
    assert r.method == "multistart" and r.iterations == len(r.settings["local_funs"]) == 4
    h = minimise_multistart(
        _hartmann, SearchSpace([0.0] * 3, [1.0] * 3, "linear"), seed=seed, samples=128, starts=4
    )
    assert abs(h.fun - _hartmann_minimum()) < 1e-9, h.fun


def test_rastrigin_is_where_the_design_misses_the_narrow_global_basin():
    """The documented weakness (module docstring): 2-D Rastrigin at 1024 points and 8 starts finds the
    global minimum from some seeds, not all; the others end in a neighbouring basin (f ~ 0.995)."""
    space = SearchSpace([-5.12] * 2, [5.12] * 2, "linear")
    funs = [minimise_multistart(_rastrigin, space, seed=s, samples=1024, starts=8).fun for s in range(10)]
    hits = sum(f < 1e-9 for f in funs)
    assert 1 <= hits <= 9, funs  # measured: 4 of 10
    assert all(f < 1e-9 or abs(f - 0.99495906) < 1e-6 or f > 0.99 for f in funs)


def test_constrained_optimum_on_the_boundary():
    # shifted sphere, x + y >= 0.5: the optimum (0.5, 0) lies on the constraint, f = 0.08
    space = SearchSpace([-1.0, -1.0], [1.0, 1.0], "linear")

    def fun(X):
        return ((X - [0.3, -0.2]) ** 2).sum(axis=1), np.maximum(0.0, 0.5 - X[:, 0] - X[:, 1])

    r = minimise_multistart(fun, space, seed=0, samples=64, starts=4)
    assert r.feasible and abs(r.fun - 0.08) < 1e-8 and np.allclose(r.x, [0.5, 0.0], atol=1e-5)


def test_optimum_at_an_exact_zero_of_a_log_coordinate():
    # f = x + (y - 3)^2 over x in [0, 10] (log, zero floor) and y linear: the optimum is x = 0 exactly
    space = SearchSpace([0.0, 0.0], [10.0, 5.0], ["log", "linear"])

    def fun(X):
        return X[:, 0] + (X[:, 1] - 3.0) ** 2, np.zeros(len(X))

    r = minimise_multistart(fun, space, seed=0, samples=32, starts=2)
    assert r.x[0] == 0.0 and abs(r.x[1] - 3.0) < 1e-6 and r.fun < 1e-10


def test_same_seed_same_result_other_seed_other_design():
    space = SearchSpace([-5.12] * 2, [5.12] * 2, "linear")
    a = minimise_multistart(_rastrigin, space, seed=3, samples=64, starts=3)
    b = minimise_multistart(_rastrigin, space, seed=3, samples=64, starts=3)
    c = minimise_multistart(_rastrigin, space, seed=4, samples=64, starts=3)
    assert a.fun == b.fun and np.array_equal(a.x, b.x) and a.history == b.history
    assert a.history[0]["mean_objective"] != c.history[0]["mean_objective"]  # a different design


def test_starts_are_deb_ordered_and_spaced():
    rng = np.random.default_rng(0)
    U = rng.random((200, 3))
    obj = rng.random(200)
    viol = np.where(rng.random(200) < 0.5, 0.0, rng.random(200))
    obj[7] = np.nan  # invalid: never a start
    taken = pick_starts(U, obj, viol, 10, 0.2)
    assert 7 not in taken and len(taken) == 10
    feasible = viol <= 0
    assert taken[0] == int(np.flatnonzero(feasible)[np.nanargmin(obj[feasible])])  # the Deb-best first
    key = [(viol[i], obj[i]) for i in taken]
    assert key == sorted(key)  # in Deb order (feasible by objective, then by violation)
    for i, a in enumerate(taken):
        for b in taken[:i]:
            assert np.linalg.norm(U[a] - U[b]) / np.sqrt(3) >= 0.2


def test_callback_stops_after_the_first_batch():
    space = SearchSpace([-5.12] * 2, [5.12] * 2, "linear")
    seen = []

    def cb(rec):
        seen.append(rec)
        return True

    r = minimise_multistart(_rastrigin, space, seed=0, samples=256, starts=4, batch=64, callback=cb)
    assert r.message == "callback" and r.evaluations == 64 and len(seen) == 1
    assert {"x", "violation", "best_objective"} <= set(seen[0]) and r.iterations == 0


@pytest.mark.parametrize("kw", [{"samples": 0}, {"starts": 1.5}, {"spacing": 1.0}, {"spacing": -0.1}])
def test_bad_settings_are_errors(kw):
    space = SearchSpace([0.0], [1.0], "linear")
    with pytest.raises(ConfigError, match="optimise.multistart"):
        minimise_multistart(lambda X: (X.sum(axis=1), np.zeros(len(X))), space, seed=0, **kw)


def _job(**opt) -> dict:
    return {
        "vehicle": "paper",
        "suspension": {"layout": "series", "network": "bridge_a"},
        "road": {"model": "filtered", "class": "C", "speed": "20 km/h", "coherence": 0},
        "optimise": {"constraints": "none", **opt},
        "evaluate": [],
    }


def test_default_settings_keep_job_ids_and_bad_values_are_one_line_errors():
    plain = job_id(validate_config(_job()))
    assert job_id(validate_config(_job(multistart={"samples": 1024, "starts": 16, "spacing": 0.1}))) == plain
    assert job_id(validate_config(_job(multistart={"starts": 8}))) != plain
    assert job_id(validate_config(_job(method="multistart"))) != plain
    with pytest.raises(UserError) as err:
        validate_config(_job(method="multistart", multistart={"spacing": 2}))
    msg = str(err.value)
    assert "optimise.multistart.spacing" in msg and "2" in msg and "\n" not in msg
    with pytest.raises(UserError) as err:
        validate_config(_job(method="multistart", profile="R1"))
    assert "optimise.profile" in str(err.value)


def test_plan_counts_the_design_and_the_local_searches():
    from suspbench.plan import LOCAL_SEARCH_EVALUATIONS, job_evaluations

    cfg = validate_config(_job(method="multistart", restarts=2, multistart={"samples": 512, "starts": 4}))
    # bridge (a): d = 5 elements; the probe measures batches of a gradient's 2d + 1 points
    assert job_evaluations(cfg) == (2 * (512 + 4 * LOCAL_SEARCH_EVALUATIONS), 11)


@pytest.mark.parametrize("case", ["bridge_a/series/none", "bridge_a/parallel/none", "bridge_a/series/paper"])
def test_reaches_the_long_de_reference_on_the_real_objective(case):
    """A second optimiser's committed value (3 restarts of a 30 x d x 300 DE with polish) is
    reached by a small multistart run: 256 design points and 4 local searches (seed 0, measured: within
    2.2e-10, 800-3,100 evaluations; over seeds 0-9, 28 of 30 runs within 1e-4, README)."""
    from suspbench.optimise.reference import load_reference, run_case

    ref = load_reference()["cases"][case]
    _, r = run_case(
        case, {"method": "multistart", "restarts": 1, "multistart": {"samples": 256, "starts": 4}}
    )
    assert r.feasible == ref["feasible"]
    assert abs(r.fun - ref["objective"]) <= 1e-6, (r.fun, ref["objective"], r.optimality)
    assert (
        r.optimality.startswith("MULTISTART: ") and "local searches within 1e-04 of the best" in r.optimality
    )


def test_third_route_verdicts_on_a_made_up_cell():
    from suspbench.report.search_crosscheck import third_route_table, third_verdicts

    keys = {"layout": "series", "b": 30.0, "constraints": "paper", "cr": "tuned", "other": ""}

    def frame(objs):
        rows = [
            {
                **keys,
                "kind": "network",
                "network": n,
                "objective": f,
                "feasible": np.isfinite(f),
                "beats_passive": False,
                "beats_damper": False,
            }
            for n, f in objs.items()
        ]
        rows.append(
            {
                **keys,
                "kind": "damper",
                "network": "damper",
                "objective": 5.0,
                "feasible": True,
                "beats_passive": False,
                "beats_damper": False,
            }
        )
        return pd.DataFrame(rows)

    nan = float("nan")
    nets = "abcdefghij"
    pso = frame(
        dict(zip(nets, [4.970, 4.975, 4.970, 4.970, 4.970, nan, 4.98, 4.99, 4.970, 4.970], strict=True))
    )
    de = frame(
        dict(zip(nets, [4.973, 4.972, 4.975, 4.975, 4.975, 4.99, 4.98, 4.99, 4.975, 4.975], strict=True))
    )
    ms = frame(
        dict(
            zip(
                "abcdefgij", [4.97003, 4.97205, 4.960, 4.97502, nan, 4.99005, 4.90, 4.9725, 4.98], strict=True
            )
        )
    )
    from suspbench.report.search_crosscheck import crosscheck_frame

    v = third_verdicts(crosscheck_frame(pso, de), ms).set_index("network")
    assert v["verdict"].to_dict() == {
        "a": "confirms PSO",
        "b": "confirms DE",
        "c": "lower than both",
        "d": "agrees with the higher",
        "e": "infeasible",
        "f": "confirms DE",
        "i": "between the two",
        "j": "above both",
    }  # g agrees already and h has no third run: neither is listed
    assert v.loc["f", "lower"] == "one feasible" and v["resolved"].sum() == 3
    table = third_route_table(pso, de, ms)
    assert len(table.rows) == 8
    # 8 disagreements of 10 networks, 3 resolved: 5 left > 10 % of 10
    assert (
        "8 disagreements of 10 networks, 3 resolved by the third route, 5 left: NOT settled (at most 10 % "
        "may be left); the third route was lower than both in 1 of the 8 it ran" in table.notes[0]
    )

"""Profiling a coordinate out of the swarm's search (``optimise.profile``: the Eq. 15 cells of the search).

* the inner 1-D search agrees with a dense scan of the same line (a second route), on the real
  objective of a search job whose feasible set is a thin slab across c;
* on a synthetic thin slab the profiled PSO finds the known constrained optimum from every seed;
* on a real search job (series, Eq. 15, c tuned) a small profiled swarm reaches the optimum that
  four 20 x 40 restarts agree on (better than the committed DE cross-check) and is feasible;
* the evaluation count is candidates x the inner cost (+ the polish); the plan counts it;
* ``profile`` at its default leaves job ids unchanged; misuse is a one-line error.
"""

from __future__ import annotations

import types

import numpy as np
import pytest

from suspbench.config.build import build_experiment
from suspbench.config.loader import validate_config
from suspbench.config.schema import PSOConfig
from suspbench.config.sweep import job_id
from suspbench.errors import ConfigError, UserError
from suspbench.optimise.job import optimise
from suspbench.optimise.profile import DEFAULT_COST, Profile
from suspbench.optimise.result import deb_argbest
from suspbench.optimise.solve import solve
from suspbench.optimise.space import SearchSpace

#: two networks of the search (their canonical netlists; ids 60d80cbed23eb809 and 02b044ba5a789ab2)
NET_60D8 = "R1 a c\nR2 a d\nR3 b c\nL1 a d\nC1 c d\n"
NET_02B0 = "R1 a c\nR2 b c\nR3 c d\nL1 a d\nC1 b d\n"
#: 02b044ba5a789ab2's profiled optimum at b = 30 kg (f = 4.97360, on the slab)
OPT_02B0 = {"C1": 1.03e-3, "L1": 1e-5, "R1": 5000.0, "R2": 5000.0, "R3": 5000.0, "c": 1572.75}


def _search_job(netlist: str, b: float, **opt) -> dict:
    return {
        "vehicle": {"preset": "paper", "b": f"{b} kg"},
        "suspension": {"layout": "series", "network": {"name": "t", "netlist": netlist}},
        "road": {"model": "filtered", "class": "C", "speed": "20 km/h", "coherence": 0},
        "optimise": {
            "constraints": "paper",
            "kind_bounds": {"R": [0, "5 kohm"], "L": [0, "100 mH"], "C": [0, "10 mF"]},
            "bounds": {"c": ["0.1 kN*s/m", "10 kN*s/m"]},
            **opt,
        },
        "evaluate": [],
    }


def _problem(cfg):
    exp = build_experiment(cfg)
    from suspbench.optimise import job as J
    from suspbench.optimise.objective import Objective
    from suspbench.physics import exact

    opt = cfg.optimise
    bounds = opt.active_bounds
    names = J.tuned_names(exp.car, bounds)
    prms = {k: float(v[0]) for k, v in exact.stationary_rms(exp.passive, exp.road, None).items()}
    obj = Objective(exp.car, exp.road, names, prms, dict(opt.objective.terms), constraints="paper")
    space = SearchSpace([bounds[n][0] for n in names], [bounds[n][1] for n in names], "log", names=names)
    return obj, space, names


def test_inner_search_agrees_with_a_dense_scan_of_the_line():
    obj, space, names = _problem(validate_config(_search_job(NET_02B0, 30.0)))
    prof = Profile(obj, space, names.index("c"))
    rng = np.random.default_rng(5)
    U = rng.random((6, space.dim))
    U[0] = space.to_unit(np.array([OPT_02B0[n] for n in names]))
    X_rest = prof.reduced.to_physical(np.delete(U, prof.index, axis=1))
    o, v, u = prof.search(X_rest)
    grid = np.linspace(0.0, 1.0, 2001)
    n_feasible = 0
    for i in range(len(X_rest)):
        Uline = np.repeat(U[i : i + 1], grid.size, axis=0)
        Uline[:, prof.index] = grid
        go, gv = obj(space.to_physical(Uline))
        j = deb_argbest(go, gv)
        assert (v[i] <= 0) == (gv[j] <= 0), i  # the inner search finds the slab when the scan does
        if v[i] <= 0:
            n_feasible += 1
            assert o[i] <= go[j] + 1e-9, (i, o[i], go[j])  # at least as good as 2001 points
            assert abs(u[i] - grid[j]) <= 2e-3, (i, u[i], grid[j])
        else:
            assert v[i] <= gv[j] + 1e-9
    assert n_feasible >= 1  # the slab is thin: the scan itself needs 2001 points to see it


def _slab(X):
    """Feasible only for |x - 0.37| <= 0.001 (0.2 % of x's range); optimum x = 0.371, y = (0.2, 0.7)."""
    x, y = X[:, 0], X[:, 1:]
    return ((y - [0.2, 0.7]) ** 2).sum(axis=1) - 0.1 * x, np.maximum(0.0, np.abs(x - 0.37) - 0.001)


def _settings(**kw):
    base = {"method": "pso", "seed": 0, "restarts": 1, "polish": True, "polish_method": "slsqp"}
    base.update(kw)
    base["pso"] = PSOConfig(**base.get("pso", {"particles": 10, "iterations": 20}))
    return types.SimpleNamespace(**base)


@pytest.mark.parametrize("seed", range(5))
def test_profiled_swarm_finds_a_thin_slab_optimum(seed):
    space = SearchSpace([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], "linear", names=("x", "y1", "y2"))
    res = solve(_slab, space, _settings(seed=seed, profile="x"))
    assert res.feasible
    assert abs(res.fun - (-0.0371)) < 1e-7 and np.allclose(res.x, [0.371, 0.2, 0.7], atol=1e-4)
    assert res.settings["profile"]["coordinate"] == "x"
    assert "x profiled by an inner 1-D search" in res.optimality


def test_evaluations_are_candidates_times_the_inner_cost():
    space = SearchSpace([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], "linear", names=("x", "y1", "y2"))
    res = solve(_slab, space, _settings(profile="x", polish=False))
    assert res.evaluations == 10 * 21 * DEFAULT_COST + 1  # swarm x inner search, + the point put back
    assert [h["evaluations"] for h in res.history][:2] == [10 * DEFAULT_COST, 20 * DEFAULT_COST]


def test_profiled_search_job_reaches_the_agreed_optimum():
    # 60d80cbed23eb809 (b = 308 kg, series, Eq. 15, c tuned): four profiled 20 x 40 restarts agree on
    # f = 4.9724674 (to 5e-13); unprofiled PSO stopped infeasible at 4.99991, DE at 4.973197 (SEARCH.md)
    small = {"particles": 10, "iterations": 15}
    cfg = validate_config(_search_job(NET_60D8, 308.0, profile="c", restarts=1, pso=small))
    names, res, _, _ = optimise(build_experiment(cfg), cfg)
    assert res.feasible and abs(res.fun - 4.9724674) < 1e-6, res.fun
    c = res.x[names.index("c")]
    assert 1500.0 < c < 1700.0  # on the slab next to Table 1's damper (1.5 kN*s/m)


def test_profile_at_its_default_keeps_job_ids():
    base = _search_job(NET_60D8, 308.0)
    plain = job_id(validate_config(base))
    explicit = {**base, "optimise": {**base["optimise"], "profile": None}}
    assert job_id(validate_config(explicit)) == plain
    profiled = {**base, "optimise": {**base["optimise"], "profile": "c"}}
    assert job_id(validate_config(profiled)) != plain


def test_profile_misuse_is_a_one_line_error():
    with pytest.raises(UserError) as err:
        validate_config(_search_job(NET_60D8, 308.0, profile="c", method="de"))
    assert "optimise.profile" in str(err.value) and "pso" in str(err.value) and "\n" not in str(err.value)
    space = SearchSpace([0.0, 0.0], [1.0, 1.0], "linear", names=("x", "y"))
    with pytest.raises(ConfigError, match="optimise.profile"):
        solve(lambda X: X.sum(axis=1), space, _settings(profile="z"))


def test_plan_counts_the_inner_search():
    from suspbench.plan import job_evaluations

    pso = {"particles": 10, "iterations": 4}
    plain = validate_config(_search_job(NET_60D8, 308.0, restarts=2, pso=pso))
    profiled = validate_config(_search_job(NET_60D8, 308.0, restarts=2, pso=pso, profile="c"))
    assert job_evaluations(plain) == (2 * 10 * 5, 10)
    assert job_evaluations(profiled) == (2 * 10 * 5 * DEFAULT_COST, 10)

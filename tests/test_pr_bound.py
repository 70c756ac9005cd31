"""The positive-real bound as an optimisation job: second routes for its numbers.

* every built-in network (any element values) is PR: the family contains them all;
* degree 0 equals the best one-resistor network found by an independent 1-D optimisation;
* the optimum's admittance, re-evaluated by the ordinary evaluator from its num/den, gives the reported
  objective, and it passes an independent PR check (dense sweep of Re Y plus numpy roots);
* (heavy, ``SUSPBENCH_BOUND_CHECKS=1``: 14 full PSO jobs) the bound is <= every built-in network's
  optimum on the same conditions, and several seeds reach it within 1e-4.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from suspbench.config.build import build_experiment
from suspbench.config.loader import validate_config
from suspbench.optimise.job import optimise, run_job
from suspbench.optimise.objective import Objective
from suspbench.physics import exact, library
from suspbench.physics.netlist import admittance_polys, parse_netlist
from suspbench.physics.positive_real import PositiveRealFamily, is_positive_real
from suspbench.physics.vehicle import build_car, network_netlist


def _config(
    network, layout="series", constraints="none", seed=0, particles=20, iterations=40, restarts=1, **extra
):
    raw = {
        "suspension": {"layout": layout, "network": network},
        "optimise": {
            "constraints": constraints,
            "seed": seed,
            "pso": {"particles": particles, "iterations": iterations},
            "restarts": restarts,
            **extra,
        },
        "evaluate": [],
    }
    return validate_config(raw)


def _job(cfg):
    return run_job({"job_id": "t", "config": cfg.model_dump(mode="json")})


def test_every_builtin_network_is_positive_real():
    rng = np.random.default_rng(0)
    for name in library.NETWORKS:
        net = network_netlist(name)
        vals = {e.name: 10 ** rng.uniform(-4, 4, 300) for e in net.elements}
        num, den = admittance_polys(net, vals)
        assert is_positive_real(num, den).all(), name


def _objective_of(cfg, network):
    exp = build_experiment(cfg)
    car = build_car(exp.vehicle, cfg.suspension.layout_netlist(), network)
    passive = {k: float(v[0]) for k, v in exact.stationary_rms(exp.passive, exp.road, None, "auto").items()}
    return car, Objective(car, exp.road, (), passive, constraints="none", reference=exp.passive)


def test_degree0_equals_the_best_resistor_and_reevaluates():
    cfg = _config({"positive_real": {"degree": 0}}, layout="parallel")
    res = _job(cfg)
    job = res["job"]
    assert (
        job["family"] == "positive_real" and job["pr_degree"] == 0 and job["network"] == "positive_real_deg0"
    )
    pr = json.loads(job["positive_real"])
    assert pr["pr_check"]["positive_real"]
    # independent: a one-resistor netlist, R optimised by a bounded 1-D search on log10 R
    net = parse_netlist("R1 a b")
    car, obj = _objective_of(cfg, net)
    obj.names = ("R1",)

    def f(logr):
        return float(obj(np.array([[10.0**logr]]))[0][0])

    best = minimize_scalar(f, bounds=(-4, 8), method="bounded", options={"xatol": 1e-9})
    assert best.x > -3.9 and best.x < 7.9  # interior optimum: a finite damper K/R
    assert job["objective"] == pytest.approx(best.fun, rel=1e-5)
    # the reported admittance is 1/R
    num, den = pr["admittance"]["num"], pr["admittance"]["den"]
    assert num[-1] / den[-1] == pytest.approx(10.0**-best.x, rel=1e-2)
    # re-evaluated by the ordinary evaluator from its num/den (the coefficients family, no search)
    fam = PositiveRealFamily(0, parametrisation="coefficients")
    values = fam.values_from(num, den)
    car2 = build_car(build_experiment(cfg).vehicle, "parallel", fam)
    exp = build_experiment(cfg)
    o2 = Objective(car2, exp.road, fam.names, obj.passive_rms, constraints="none", reference=exp.passive)
    again = o2(np.array([[values[n] for n in fam.names]]))[0][0]
    assert again == pytest.approx(job["objective"], rel=1e-9)


def _independent_pr(num, den):
    w = np.geomspace(1e-5, 1e6, 200_001)
    with np.errstate(all="ignore"):
        y = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
    ok = np.nanmin(y.real / np.abs(y)) >= -1e-7
    for c in (num, den):
        c = np.trim_zeros(np.asarray(c, float), "f")
        if len(c) > 1:
            r = np.roots(c)
            ok &= bool(np.all(r.real <= 1e-9 * np.maximum(np.abs(r), 1.0)))
    return ok


def test_degree2_optimum_is_pr_and_reevaluates():
    cfg = _config({"positive_real": {"degree": 2}}, particles=24, iterations=30)
    res = _job(cfg)
    job = res["job"]
    pr = json.loads(job["positive_real"])
    num, den = np.array(pr["admittance"]["num"]), np.array(pr["admittance"]["den"])
    assert pr["pr_check"]["positive_real"]
    assert _independent_pr(num, den)
    # mechanical equivalent = K * Y_e
    K = build_experiment(cfg).vehicle.motor_gain
    assert np.allclose(pr["mechanical_admittance"]["num"], K * num)
    # parameters rows: coordinates with search bounds, coefficients a_k, d_k with units
    rows = {r["element"]: r for r in res["parameters"]}
    assert rows["a1"]["unit"] == "S*s" and rows["d2"]["unit"] == "s^2" and rows["g"]["unit"] == "S"
    # ordinary evaluator from num/den
    exp = build_experiment(cfg)
    fam = PositiveRealFamily(2, parametrisation="coefficients")
    car = build_car(exp.vehicle, "series", fam)
    passive = {k: float(v[0]) for k, v in exact.stationary_rms(exp.passive, exp.road, None, "auto").items()}
    o = Objective(car, exp.road, fam.names, passive, constraints="none", reference=exp.passive)
    vals = fam.values_from(num, den)
    assert o(np.array([[vals[n] for n in fam.names]]))[0][0] == pytest.approx(job["objective"], rel=1e-9)
    # and no worse than passive (the short, Y_e = infinity, is in the family)
    assert job["objective"] <= 5.0 + 1e-9


heavy = pytest.mark.skipif(
    os.environ.get("SUSPBENCH_BOUND_CHECKS") != "1", reason="full PSO jobs: set SUSPBENCH_BOUND_CHECKS=1"
)


@heavy
@pytest.mark.parametrize("layout", ["series", "parallel"])
def test_bound_below_every_builtin_network(layout):
    """Same conditions (constraints none): PR degree 2 <= each paper network's PSO optimum (+1e-4)."""
    bound = _job(_config({"positive_real": {"degree": 2}}, layout=layout, particles=40, iterations=100))
    b = bound["job"]["objective"]
    for name in library.NETWORKS:
        net = _job(_config(name, layout=layout, particles=40, iterations=100))["job"]["objective"]
        assert b <= net + 1e-4, (name, b, net)


@heavy
def test_bound_reached_with_several_seeds():
    vals = [
        _job(_config({"positive_real": {"degree": 1}}, seed=s, particles=40, iterations=100))["job"][
            "objective"
        ]
        for s in (0, 1, 2)
    ]
    assert max(vals) - min(vals) < 1e-4, vals


def test_bounds_note_in_output():
    res = _job(_config({"positive_real": {"degree": 1}}, particles=6, iterations=3))
    pr = json.loads(res["job"]["positive_real"])
    assert "do not apply" in pr["bounds_note"]
    rows = {r["element"] for r in res["parameters"]}
    assert {"g", "num1_s1", "den1_s0", "a0", "a1", "d0", "d1"} <= rows
    assert optimise  # the same entry point as every network

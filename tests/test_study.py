"""A study that declares its own verification (suspbench.study): the stages it decides from its own
results, in one folder, resumably; checked on a toy study whose optimisers' answers are known
(tests/runner_fake_jobs.py:study_job) and against the jobs of the paper's and the search's configs."""

from __future__ import annotations

import copy
from pathlib import Path

import pandas as pd
import pytest
import yaml

from suspbench.config.loader import load_config, validate_config
from suspbench.errors import UserError
from suspbench.report import results
from suspbench.study import first_pass, problem_key, run_study, study_stages

ROOT = Path(__file__).resolve().parents[1]
FN = "tests.runner_fake_jobs:study_job"

TOY = {
    "name": "toy",
    "vehicle": "paper",
    "suspension": {"layout": "series", "network": "bridge_a"},
    "road": {"model": "filtered", "class": "C", "speed": "20 km/h"},
    "optimise": {"method": "pso", "seed": 0, "restarts": 1, "pso": {"particles": 4, "iterations": 2}},
    "evaluate": [],
    "zip": [{"suspension.network": ["bridge_a", "bridge_b", "bridge_c"]}],
    "routes": {
        "tolerance": 1e-3,
        "confirm": 1e-4,
        "primary": {"name": "pso", "rounds": [{"optimise.restarts": 3}]},
        "checks": [
            {
                "name": "de",
                "set": {"optimise.method": "de", "optimise.de": {"popsize": 2, "maxiter": 2}},
                "rounds": [{"optimise.restarts": 2}],
            }
        ],
        "referee": {
            "name": "ms",
            "set": {"optimise.method": "multistart", "optimise.multistart": {"samples": 64, "starts": 2}},
            "rounds": [{"optimise.multistart.samples": 2048}],
        },
    },
}


def toy(**routes) -> object:
    raw = copy.deepcopy(TOY)
    raw["routes"].update(routes)
    return validate_config(raw)


def _jobs(out: Path) -> pd.DataFrame:
    return pd.read_parquet(out / "jobs.parquet")


def test_the_toy_study_decides_each_round_from_its_own_results(tmp_path):
    s = run_study(toy(), tmp_path, fn=FN, workers=1, quiet=True)
    assert s.ok
    jobs = _jobs(tmp_path)
    got = sorted(zip(jobs["round"], jobs["route"], jobs["network"], strict=True))
    assert got == sorted(
        [(0, r, n) for r in ("pso", "de") for n in ("bridge_a", "bridge_b", "bridge_c")]
        # round 1: the two disagreements, rerun by both routes
        + [(1, r, n) for r in ("pso", "de") for n in ("bridge_b", "bridge_c")]
        # the referee on what still disagrees; its second round on what its first did not confirm
        + [(2, "ms", "bridge_c"), (3, "ms", "bridge_c")]
    )
    seeds = dict(
        zip(zip(jobs["round"], jobs["route"], jobs["network"], strict=True), jobs["seed"], strict=True)
    )
    assert seeds[(1, "pso", "bridge_b")] == 1 and seeds[(2, "ms", "bridge_c")] == 0
    assert seeds[(3, "ms", "bridge_c")] == 1
    assert results.study_roles(tmp_path)["referee"] == "ms"


def test_a_rerun_computes_nothing_and_gives_the_same_tables(tmp_path):
    run_study(toy(), tmp_path, fn=FN, workers=2, quiet=True)
    before = {t: (tmp_path / f"{t}.parquet").read_bytes() for t in ("jobs", "metrics", "parameters")}
    s = run_study(toy(), tmp_path, fn=FN, workers=1, quiet=True)
    assert sum(st.done for _, st in s.stages) == 0
    assert {t: (tmp_path / f"{t}.parquet").read_bytes() for t in before} == before


def test_a_larger_tolerance_settles_everything_in_the_first_pass(tmp_path):
    run_study(toy(tolerance=0.02), tmp_path, fn=FN, workers=1, quiet=True)
    assert set(_jobs(tmp_path)["round"]) == {0}


def test_stages_after_missing_results_are_not_decided():
    stages = study_stages(toy())
    assert [s.round for s in stages] == [0, 1]
    assert stages[0].decided and len(stages[0].jobs) == 6
    assert not stages[1].decided and stages[1].jobs == []


def test_route_results_split_one_folder(tmp_path):
    run_study(toy(), tmp_path, fn=FN, workers=1, quiet=True)
    src = results.study_sources(tmp_path)
    pso = results.load_results(src.primary)
    assert set(pso.jobs["route"]) == {"pso"} and len(pso.jobs) == 5
    assert set(results.load_results(src.referee).jobs["network"]) == {"bridge_c"}
    with pytest.raises(UserError):
        results.load_results(results.route_path(tmp_path, "nope"))


def test_problem_key_ignores_the_optimiser_but_not_the_problem():
    jobs = first_pass(toy())
    keys = {
        (j["stage"]["route"], j["config"]["suspension"]["network"]): problem_key(j["config"]) for j in jobs
    }
    for n in ("bridge_a", "bridge_b", "bridge_c"):
        assert keys[("pso", n)] == keys[("de", n)]
    assert len({keys[("pso", n)] for n in ("bridge_a", "bridge_b", "bridge_c")}) == 3


def _deep_problem_key(config):
    """problem_key computed on a deep copy with every removal spelled out: the reference the
    copy-on-write keys must equal."""
    import copy
    import hashlib
    import json

    from suspbench.study import ALGORITHM_FIELDS

    data = copy.deepcopy(config)
    for k in ("name", "evaluate", "routes"):
        data.pop(k, None)
    for f in ALGORITHM_FIELDS:
        data["optimise"].pop(f, None)
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def test_the_keys_leave_the_config_as_it_is_and_equal_a_deep_copy_reference():
    import copy

    from suspbench.frontstudy import base_key, front_of
    from suspbench.study import sibling_key

    for j in first_pass(toy()):
        config = j["config"]
        before = copy.deepcopy(config)
        assert problem_key(config) == _deep_problem_key(before)
        ref = copy.deepcopy(before)
        ref["vehicle"].pop("b")
        assert sibling_key(config, ["vehicle.b"]) == _deep_problem_key(ref) != problem_key(config)
        assert config == before
        fronted = copy.deepcopy(config)
        fronted["optimise"]["front"] = {"span": 1.0, "point": {"role": "point"}, "x": "sws_lr"}
        snapshot = copy.deepcopy(fronted)
        ref = copy.deepcopy(snapshot)
        del ref["optimise"]["front"]["span"], ref["optimise"]["front"]["point"]
        assert base_key(fronted) == _deep_problem_key(ref)
        del ref["suspension"], ref["optimise"]["bounds"]
        assert front_of(fronted) == _deep_problem_key(ref)
        assert fronted == snapshot


@pytest.mark.parametrize(
    ("routes", "where"),
    [
        ({"checks": []}, "routes"),
        ({"primary": {"name": "pso", "set": {"optimise.seed": 1}}}, "routes.primary.set"),
        (
            {"checks": [{"name": "de", "set": {"optimise.method": "de"}, "rounds": []}]},
            "routes.checks.0.rounds",
        ),
        ({"checks": [{"name": "pso", "set": {"optimise.method": "de"}, "rounds": [{}]}]}, "routes"),
    ],
)
def test_inconsistent_routes_are_refused_with_their_key_path(routes, where):
    with pytest.raises(UserError) as err:
        toy(**routes)
    assert err.value.path.startswith(where)


def test_a_check_route_that_changes_nothing_is_refused():
    cfg = toy(checks=[{"name": "same", "set": {}, "rounds": [{}]}])
    with pytest.raises(UserError) as err:
        first_pass(cfg)
    assert "differs from route 'pso'" in err.value.expected


def test_a_bad_override_names_the_route_key_path():
    cfg = toy(checks=[{"name": "de", "set": {"optimise.method": "annealing"}, "rounds": [{}]}])
    with pytest.raises(UserError) as err:
        first_pass(cfg)
    assert err.value.path.startswith("routes.checks.0.set")


def test_the_paper_study_runs_the_paper_de_jobs_as_its_de_route():
    """configs/paper.yaml's DE route is the independent optimisation of the same six problems: same
    problems as its PSO jobs, DE with 2 restarts."""
    jobs = first_pass(load_config(ROOT / "configs" / "paper.yaml"))
    by = {}
    for j in jobs:
        by.setdefault(j["stage"]["route"], []).append(j)
    assert len(by["pso"]) == len(by["de"]) == 6
    assert {problem_key(j["config"]) for j in by["pso"]} == {problem_key(j["config"]) for j in by["de"]}
    assert {j["config"]["optimise"]["method"] for j in by["de"]} == {"de"}


def test_the_search_study_reruns_its_first_rechecks_as_the_recheck_configs_did():
    """A recheck round's job is the first pass's job of the same route and problem with the round's
    overrides and the seed plus the round (configs/search.yaml: round 1 of PSO is 3 restarts, seed 1)."""
    cfg = load_config(ROOT / "configs" / "search.yaml")
    raw = yaml.safe_load((ROOT / "configs" / "search.yaml").read_text())
    assert raw["routes"]["primary"]["rounds"][0] == {"optimise.restarts": 3}
    jobs = first_pass(cfg)
    de = [j for j in jobs if j["stage"]["route"] == "de"]
    pso = [j for j in jobs if j["stage"]["route"] == "pso"]
    assert {problem_key(j["config"]) for j in de} <= {problem_key(j["config"]) for j in pso}
    assert {j["config"]["optimise"]["method"] for j in de} == {"de"}


# -------------------------------------------------------------------------------- sibling problems
def _sibling_toy(**routes):
    raw = copy.deepcopy(TOY)
    raw["sweep"] = {"vehicle.b": ["308 kg", "30 kg"]}
    raw["routes"].update({"siblings": ["vehicle.b"], **routes})
    return validate_config(raw)


def _state(cfg, values, points):
    """A folder's state in which every first-pass job of problem (network, b) has ``values[...]``."""
    from suspbench.study import StudyState

    jobs = first_pass(cfg)
    state = StudyState()
    for j in jobs:
        j["problem"] = problem_key(j["config"])
        key = (j["config"]["suspension"]["network"], j["config"]["vehicle"]["b"])
        state.outcomes[j["job_id"]] = values.get(key, (5.0, True))
        state.points[j["job_id"]] = points.get(key, {"R1": 1.0})
    return jobs, state


def _fake_evaluate(table):
    """An evaluator that knows the objective of each (b, point R1) pair it is asked about."""

    def evaluate(config, _problem, points):
        return [table.get((config["vehicle"]["b"], p["R1"])) for p in points]

    return evaluate


@pytest.mark.parametrize(
    ("at_sibling", "flagged"),
    [
        ((4.995, True), True),  # lower than both routes' 5.0 by 5e-3 > 1e-3: both routes missed it
        ((4.9995, True), False),  # within the tolerance: the routes' value stands
        ((4.9, False), False),  # infeasible in this problem: no evidence
        (None, False),  # the point does not name the problem's parameters
    ],
)
def test_a_sibling_point_is_evidence_only_when_it_beats_the_routes_by_the_tolerance(at_sibling, flagged):
    from suspbench.study import sibling_evidence

    cfg = _sibling_toy()
    # bridge_a at b = 30 kg found 4.99 at R1 = 2; at b = 308 kg both routes stopped at 5.0 (R1 = 1)
    jobs, state = _state(cfg, {("bridge_a", 30.0): (4.99, True)}, {("bridge_a", 30.0): {"R1": 2.0}})
    table = {(308.0, 2.0): at_sibling, (30.0, 1.0): (6.0, True)}
    got = sibling_evidence(cfg.routes, jobs, state, _fake_evaluate(table))
    b308 = {j["problem"] for j in jobs if j["config"]["vehicle"]["b"] == 308.0}
    a308 = {
        j["problem"]
        for j in jobs
        if j["config"]["vehicle"]["b"] == 308.0 and j["config"]["suspension"]["network"] == "bridge_a"
    }
    if flagged:
        assert set(got) == a308 and next(iter(got.values()))[0] == at_sibling[0]
    else:
        assert not set(got) & b308
    # the b = 30 kg problem is not flagged: its own best (4.99) beats the b = 308 kg point there (6.0)
    assert all(j["config"]["vehicle"]["b"] == 308.0 for j in jobs if j["problem"] in got)


def test_a_problem_that_a_sibling_point_beats_is_rerun_and_its_referee_must_reach_that_point(monkeypatch):
    import suspbench.study as study

    cfg = _sibling_toy(tolerance=1e-3)
    jobs, state = _state(cfg, {("bridge_a", 30.0): (4.99, True)}, {("bridge_a", 30.0): {"R1": 2.0}})
    monkeypatch.setattr(study, "_evaluate_at", _fake_evaluate({(308.0, 2.0): (4.995, True)}))
    stages = study_stages(cfg, state)
    rerun = {
        (j["stage"]["route"], j["config"]["suspension"]["network"], j["config"]["vehicle"]["b"])
        for j in stages[1].jobs
    }
    assert rerun == {("pso", "bridge_a", 308.0), ("de", "bridge_a", 308.0)}
    # the disagreement's lower value is the sibling point's objective, not the routes' 5.0
    assert set(study.disagreements(cfg.routes, jobs, state).values()) == {4.995}
    # without siblings nothing disagrees: both routes agree on every problem
    plain = toy()
    assert study.sibling_evidence(plain.routes, jobs, state) == {}


def test_the_objective_at_a_shorted_port_is_the_passive_car():
    """L1 across the port (``L1 a b``) at 0 shorts it: the motor locks the inerter and the series strut is
    k_r || c_r, with c_r = Table 1's 1.5 kN*s/m the passive car, whose Eq. 13 objective is 5 by
    definition (and Eq. 15 holds with equality). The search's sibling evidence is this objective."""
    from suspbench.optimise.job import objective_at

    cfg = load_config(ROOT / "configs" / "search.yaml")
    jobs = [
        j
        for j in first_pass(cfg)
        if j["config"]["suspension"]["layout"] == "series"
        and j["config"]["optimise"]["bounds"].get("c") is not None
        and "L1 a b" in j["config"]["suspension"]["network"]["netlist"].splitlines()
    ]
    assert len({j["config"]["optimise"]["constraints"] for j in jobs}) == 2
    for job in jobs[:4]:
        names = [
            n
            for n in ("C1", "L1", "R1", "R2", "R3")
            if n in job["config"]["suspension"]["network"]["netlist"]
        ]
        point = {n: 0.0 if n == "L1" else 1e-3 if n == "C1" else 100.0 for n in names} | {"c": 1500.0}
        ((f, feasible),) = objective_at(job["config"], [point])
        assert feasible and f == pytest.approx(5.0, abs=1e-6)

"""Job matrix: sweep (cartesian product), zip groups, stable job ids, errors naming the swept path."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

import suspbench
from suspbench.config import sweep as sweep_mod
from suspbench.config.loader import load_config, loads_config
from suspbench.config.schema import Config
from suspbench.config.sweep import canonical_json, expand, expand_jobs, job_id
from suspbench.errors import UserError
from suspbench.paper import PAPER_VALUES
from suspbench.physics import library

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
NETWORKS = list(library.NETWORKS)


def load(text: str, *overrides: str) -> Config:
    return loads_config(text, list(overrides), source="t.yaml")


def test_no_sweep_is_one_job():
    jobs = expand_jobs(load("road: {class: D}"))
    assert len(jobs) == 1
    assert set(jobs[0]) == {"job_id", "config", "swept"}
    assert jobs[0]["swept"] == {}
    assert jobs[0]["config"]["road"]["class"] == "D"


def test_cartesian_product_count_and_order():
    cfg = load("sweep: {road.class: [B, C, D], road.speed: [20 km/h, 72 km/h]}")
    jobs = expand_jobs(cfg)
    assert len(jobs) == 6
    got = [(j["swept"]["road.class"], j["swept"]["road.speed"]) for j in jobs]
    assert got == [(c, s) for c in "BCD" for s in (20 / 3.6, 20.0)]  # first path slowest; SI values
    for j in jobs:  # the swept values are in the resolved config, and the matrix is gone
        assert j["config"]["road"]["class"] == j["swept"]["road.class"]
        assert j["config"]["road"]["speed"] == j["swept"]["road.speed"]
        assert j["config"]["sweep"] == {} and j["config"]["zip"] == []
    assert len({j["job_id"] for j in jobs}) == 6


def test_zip_varies_together_and_multiplies_with_sweep():
    cfg = load(
        """
sweep: {optimise.seed: [1, 2]}
zip:
  - {suspension.network: [bridge_a, sp_d, sp_f], suspension.values.R1: [1k, 2k, 3 kohm]}
"""
    )
    jobs = expand(cfg)
    assert len(jobs) == 6
    pairs = [
        (j.swept["optimise.seed"], j.swept["suspension.network"], j.swept["suspension.values.R1"])
        for j in jobs
    ]
    assert pairs == [
        (s, n, r) for s in (1, 2) for n, r in zip(["bridge_a", "sp_d", "sp_f"], [1e3, 2e3, 3e3], strict=True)
    ]
    # values not swept keep each network's Table 2 defaults
    assert jobs[1].config.suspension.values == {**PAPER_VALUES["sp_d"], "R1": 2000.0}
    assert jobs[1].given["suspension.values.R1"] == "2k"


def test_two_zip_groups_are_two_axes():
    cfg = load("zip: [{road.class: [B, C], road.speed: [1, 2]}, {optimise.seed: [5, 6, 7]}]")
    assert len(expand(cfg)) == 6


@pytest.mark.parametrize(
    ("text", "path", "fragment"),
    [
        ("sweep: {road.colour: [1, 2]}", "sweep.road.colour[0]", "no key 'colour'"),
        ("sweep: {roads.speed: [1]}", "sweep.roads.speed[0]", "did you mean 'road'"),
        ("sweep: {road.speed.x: [1]}", "sweep.road.speed.x[0]", "a speed"),
        ("sweep: {road.speed: [1, -2]}", "sweep.road.speed[1]", "> 0"),
        ("sweep: {road.class: [C, Z]}", "sweep.road.class[1]", "'A'"),
        (
            "sweep: {suspension.network: [bridge_a, nope]}",
            "sweep.suspension.network[1]",
            "a built-in network",
        ),
        ("zip: [{road.speed: [1, 2], road.coherence: [0, 3]}]", "zip.0.road.coherence[1]", "[0, 1]"),
        ("sweep: {evaluate.5.road.speed: [1]}", "sweep.evaluate.5.road.speed[0]", "an index below 3"),
    ],
)
def test_bad_sweeps_name_the_swept_path(text, path, fragment):
    cfg = load(text)
    with pytest.raises(UserError) as exc:
        expand(cfg)
    assert exc.value.path == path
    assert fragment in str(exc.value)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    ("text", "path", "fragment"),
    [
        ("sweep: {road.speed: []}", "sweep.road.speed", "non-empty"),
        ("zip: [{road.speed: [1, 2], road.class: [A]}]", "zip.0", "one length"),
        ("sweep: {road.speed: [1]}\nzip: [{road.speed: [2]}]", "zip.0.road.speed", "one place only"),
        ("sweep: {road: [{}], road.speed: [1]}", "sweep.road.speed", "one place only"),
        ("sweep: {name: [a, b]}", "sweep.name", "cannot be swept"),
        ("sweep: {'road speed': [1]}", "sweep.road speed", "matching"),
    ],
)
def test_bad_matrices_fail_at_load(text, path, fragment):
    with pytest.raises(UserError) as exc:
        load(text)
    assert exc.value.path == path
    assert fragment in str(exc.value)


def test_duplicate_jobs_are_an_error():
    with pytest.raises(UserError, match="same config as job 1"):
        expand(load("sweep: {road.speed: [72 km/h, 20 m/s]}"))


def test_job_ids_are_stable_and_distinct():
    text = "sweep: {road.class: [B, C], optimise.seed: [1, 2]}"
    a, b = expand_jobs(load(text)), expand_jobs(load(text))
    assert [j["job_id"] for j in a] == [j["job_id"] for j in b]
    ids = [j["job_id"] for j in a]
    assert len(set(ids)) == 4
    assert all(len(i) == 12 and int(i, 16) >= 0 for i in ids)
    # a changed config changes the id; an equal one spelled differently does not
    base = job_id(load("{}"))
    assert job_id(load("road: {speed: 20 km/h}")) == base
    assert job_id(load("road: {speed: 5.555555555555555}")) == base
    assert job_id(load("road: {speed: 20.01 km/h}")) != base
    assert job_id(load("optimise: {seed: 1}")) != base
    assert job_id(load("pulse: {height: 51 mm}")) != base
    # the name says where results go; it is not part of the id
    assert job_id(load("name: other")) == base


def test_job_id_known_answer(monkeypatch):
    cfg = load("road: {class: D}")
    dump = cfg.model_dump(mode="json")
    dump.pop("name")
    assert dump["optimise"].pop("nested") is False  # options added later, at their old behaviour, are
    # left out of the hash (sweep.ID_NEUTRAL_DEFAULTS), so published job ids stay valid
    assert dump["optimise"].pop("profile") is None
    assert dump["optimise"].pop("multistart") == {"samples": 1024, "starts": 16, "spacing": 0.1}
    assert dump["optimise"].pop("nested_searches") == []
    assert "front" not in dump["optimise"]  # no front: not stored at all (the committed tables' form)
    payload = f"suspbench-physics-{suspbench.PHYSICS_VERSION}\n" + json.dumps(
        dump, sort_keys=True, separators=(",", ":"), ensure_ascii=False
    )
    assert job_id(cfg) == hashlib.sha256(payload.encode()).hexdigest()[:12]
    assert canonical_json(cfg) == payload.split("\n", 1)[1]
    before = job_id(cfg)
    monkeypatch.setattr(sweep_mod, "PHYSICS_VERSION", suspbench.PHYSICS_VERSION + "-next")
    assert job_id(cfg) != before  # a physics change invalidates every id


def test_job_dicts_are_json_and_revalidate_to_the_same_id():
    for job in expand_jobs(load_config(CONFIGS / "sweep_roads.yaml")):
        text = json.dumps(job, allow_nan=False)
        again = Config.model_validate(json.loads(text)["config"])
        assert job_id(again) == job["job_id"]
        assert expand_jobs(again)[0]["job_id"] == job["job_id"]


def test_paper_config_is_six_jobs_with_table2_values():
    jobs = expand(load_config(CONFIGS / "paper.yaml"))
    assert [j.config.suspension.network for j in jobs] == NETWORKS
    for j in jobs:
        net = j.config.suspension.network
        assert j.config.suspension.values == PAPER_VALUES[net]
        assert (j.config.road.road_class, j.config.road.speed) == ("C", 20 / 3.6)
        names = [c.name for c in j.config.evaluate]
        assert names == ["random_20mps", "random_20kmh", "pulse_20kmh", "calibration_random_20mps"]
        cal = j.config.evaluate[3].road
        assert cal.scale != 1 and cal.coherence > 0.99  # labelled calibration, used only there
        # the same computation as the one-network config: the same id
        one = load_config(CONFIGS / "bridge_a.yaml", [f"suspension.network={net}", "suspension.values=paper"])
        assert j.job_id == job_id(one)  # the single-network config, that network at its Table 2 values


def test_sweep_roads_is_72_jobs():
    jobs = expand(load_config(CONFIGS / "sweep_roads.yaml"))
    assert len(jobs) == 6 * 4 * 3
    assert len({j.job_id for j in jobs}) == 72
    assert {j.swept["road.class"] for j in jobs} == set("BCDE")
    assert {j.swept["road.speed"] for j in jobs} == {20 / 3.6, 50 / 3.6, 20.0}
    assert {j.swept["suspension.network"] for j in jobs} == set(NETWORKS)


def test_set_applies_before_the_sweep():
    jobs = expand(load_config(CONFIGS / "sweep_roads.yaml", ["road.coherence=0.5", "sweep.road.class=[C]"]))
    assert len(jobs) == 6 * 3
    assert all(j.config.road.coherence == 0.5 for j in jobs)

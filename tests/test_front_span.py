"""``optimise.front.span``: where a front study places its epsilon levels. Known answers on hand-made
ranges (:func:`suspbench.frontstudy.baseline_levels`), the extra levels in a study's round 1 from a
folder's anchors, and job ids that the study-level setting leaves as they are."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from suspbench.cli import app
from suspbench.config.loader import load_config
from suspbench.errors import ConfigError
from suspbench.frontstudy import FrontState, Outcome, baseline_levels, front_of, front_stages
from suspbench.optimise.front import epsilon_levels
from tests.test_front_study import CONFIG as PASSIVE_FRONT

runner = CliRunner()


def _base(key: str, layout, speed: float = 5.0) -> dict:
    return {"key": key, "config": {"suspension": {"layout": layout}, "road": {"speed": speed}}}


def _levels(ranges: dict, points: int) -> dict:
    return {k: epsilon_levels(lo, hi, points).tolist() for k, (lo, hi) in ranges.items()}


def test_a_structure_that_misses_the_baseline_range_gets_the_baselines_levels_within_its_own():
    bases = [
        _base("damper", "passive"),
        _base("wide", {"positive_real": {"degree": 3}}),  # own levels 0, 10, ..., 40: one in [1, 2]
        _base("near", "series"),  # own levels 1, 1.375, ..., 2.5: three of five in [1, 2]
        _base("high", {"positive_real": {"degree": 2}}),  # [1.5, 41.5]: from 1.5 up only
        _base("other_road", {"positive_real": {"degree": 3}}, speed=20.0),  # no baseline on its front
    ]
    ranges = {"damper": (1.0, 2.0), "wide": (0.0, 40.0), "near": (1.0, 2.5), "high": (1.5, 41.5)}
    ranges["other_road"] = (0.0, 40.0)
    extra = baseline_levels(bases, ranges, _levels(ranges, 5), 5)
    assert extra == {"wide": [1.0, 1.25, 1.5, 1.75, 2.0], "high": [1.75, 2.0]}


def test_the_front_of_a_base_ignores_its_structure_but_not_its_road():
    a, b, c = _base("a", "passive"), _base("b", "series"), _base("c", "series", speed=20.0)
    a["config"]["optimise"] = {"seed": 0, "bounds": {"c": [100.0, 10000.0]}}
    b["config"]["optimise"] = c["config"]["optimise"] = {"seed": 0, "bounds": {}}
    assert front_of(a["config"]) == front_of(b["config"]) != front_of(c["config"])


CONFIG = {
    **{k: PASSIVE_FRONT[k] for k in ("vehicle", "road", "evaluate")},  # the paper's car, class C at 20 km/h
    "name": "front_span",
    "suspension": {"layout": "series", "network": "bridge_a"},
    "optimise": {
        "method": "pso",
        "seed": 0,
        "restarts": 1,
        "pso": {"particles": 8, "iterations": 5},
        "constraints": "none",
        "front": {"minimise": "body_acc", "limit": "dtl_rr", "points": 4, "nsga2": None},
    },
    "structures": {
        "networks": ["bridge_a"],
        "baseline": {"c": ["0.1 kN*s/m", "10 kN*s/m"]},
        "struts": [{"positive_real": {"degree": 2, "static": "spring"}}],
    },
}


def _cfg(tmp: Path, span: str | None, data: dict | None = None):
    data = json.loads(json.dumps(data or CONFIG))
    if span is not None:
        data["optimise"]["front"]["span"] = span
    path = tmp / f"span_{span}.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return load_config(path, [])


#: x range of each structure's anchors: the damper's [400, 470]; the family's own [380, 3500] puts one
#: of its four levels in the damper's range; the network's [399, 480] puts three there.
ANCHORS = {"passive": (400.0, 470.0), "series": (399.0, 480.0), "family": (380.0, 3500.0)}


def _state(stage0) -> FrontState:
    state = FrontState()
    for j in stage0.jobs:
        lay = j["config"]["suspension"]["layout"]
        lo, hi = ANCHORS["family" if isinstance(lay, dict) else lay]
        x = lo if j["config"]["optimise"]["front"]["point"]["role"] == "least_x" else hi
        state.outcomes[j["job_id"]] = Outcome(True, x, 1.0)
    return state


def test_span_baseline_adds_the_dampers_levels_to_the_family_only_and_keeps_every_job_id(tmp_path):
    own, wide = _cfg(tmp_path, None), _cfg(tmp_path, "baseline")
    s_own, s_wide = front_stages(own)[0], front_stages(wide)[0]
    assert [j["job_id"] for j in s_own.jobs] == [j["job_id"] for j in s_wide.jobs]
    p_own, p_wide = front_stages(own, _state(s_own))[1], front_stages(wide, _state(s_wide))[1]
    ids_own = {j["job_id"] for j in p_own.jobs}
    assert ids_own <= {j["job_id"] for j in p_wide.jobs}  # the own levels: the same jobs
    added = [j for j in p_wide.jobs if j["job_id"] not in ids_own]
    assert added and all(j["config"]["suspension"]["layout"]["positive_real"]["degree"] == 2 for j in added)
    damper = sorted(epsilon_levels(*ANCHORS["passive"], 4).tolist())
    assert sorted(j["config"]["optimise"]["front"]["point"]["epsilon"] for j in added) == damper
    assert all("span" not in j["config"]["optimise"]["front"] for j in p_wide.jobs)


def test_span_baseline_without_a_baseline_strut_is_an_error_naming_the_key(tmp_path):
    data = json.loads(json.dumps(CONFIG))
    data["structures"].pop("baseline")
    with pytest.raises(ConfigError) as err:
        front_stages(_cfg(tmp_path, "baseline", data))
    assert err.value.path == "optimise.front.span"
    path = tmp_path / "no_baseline.yaml"
    data["optimise"]["front"]["span"] = "baseline"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    res = runner.invoke(app, ["plan", str(path), "--no-measure", "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    err_line = (res.stderr or res.output).strip()
    assert len(err_line.splitlines()) == 1 and "optimise.front.span" in err_line


def test_an_unknown_span_is_a_one_line_error(tmp_path):
    data = json.loads(json.dumps(CONFIG))
    data["optimise"]["front"]["span"] = "damper"
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    res = runner.invoke(app, ["plan", str(path), "--no-measure"])
    assert res.exit_code == 2
    line = (res.stderr or res.output).strip()
    assert len(line.splitlines()) == 1 and "optimise.front.span" in line and "damper" in line


def _rounds(tmp_path, ys: dict[int, float], anchor_y: float = 1.0):
    """Stages of the config's own span (nsga2 off) with the family's epsilon points at ``ys[level]``
    (every other point at y = 1), the family's anchors at (380, 1) and (3500, ``anchor_y``)."""
    cfg = _cfg(tmp_path, None)
    state = _state(front_stages(cfg)[0])
    for j in front_stages(cfg)[0].jobs:
        if isinstance(j["config"]["suspension"]["layout"], dict) and j["job_id"] in state.outcomes:
            o = state.outcomes[j["job_id"]]
            least_y = j["config"]["optimise"]["front"]["point"]["role"] == "least_y"
            state.outcomes[j["job_id"]] = Outcome(True, o.x, anchor_y if least_y else 1.0)
    points = front_stages(cfg, state)[1]
    family = {}
    for j in points.jobs:
        eps = j["config"]["optimise"]["front"]["point"]["epsilon"]
        fam = isinstance(j["config"]["suspension"]["layout"], dict)
        y = ys.get(j["level"], 1.0) if fam else 1.0
        state.outcomes[j["job_id"]] = Outcome(True, eps, y)
        if fam:
            family[j["level"]] = eps
    return front_stages(cfg, state), family


def test_a_point_its_own_front_beats_is_rerun_without_any_nsga2_set(tmp_path):
    """The design found at a lower limit is feasible at a higher one: a point whose y is worse than a
    point of its own front at x <= its limit fell short and is rerun (twice the budget, seed + 1)."""
    ys = {0: 0.9, 1: 0.8, 2: 0.85, 3: 0.7}  # level 2 is worse than level 1, found at a lower limit
    stages, family = _rounds(tmp_path, ys, anchor_y=0.7)
    (rerun,) = stages[2].jobs
    point = rerun["config"]["optimise"]["front"]["point"]
    assert rerun["level"] == 2 and point["epsilon"] == family[2] and point["round"] == 1
    assert rerun["config"]["optimise"]["seed"] == 1


def test_a_monotone_front_reruns_nothing_and_the_top_level_answers_to_the_least_y_anchor(tmp_path):
    monotone, _ = _rounds(tmp_path, {0: 0.9, 1: 0.8, 2: 0.75, 3: 0.7}, anchor_y=0.7)
    assert monotone[2].jobs == []
    # the least-y anchor (x = 3500, y = 0.6) is feasible at the top level (epsilon = 3500): 0.7 fell short
    short, family = _rounds(tmp_path, {0: 0.9, 1: 0.8, 2: 0.75, 3: 0.7}, anchor_y=0.6)
    assert [j["level"] for j in short[2].jobs] == [3] and family[3] == pytest.approx(3500.0)

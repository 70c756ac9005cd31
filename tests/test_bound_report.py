"""``suspbench report bound``: BOUND.md from one study folder, its numbers recomputed here from the
folder's jobs table (an independent reading), on a small real bound study (the whole strut with the
static spring, degree 1 and 2, two seeds)."""

from __future__ import annotations

import json
import re

import pandas as pd
import pytest
from typer.testing import CliRunner

from suspbench.cli import app
from suspbench.config.loader import validate_config
from suspbench.report.bound import AT_BOUND
from suspbench.study import run_study

SMALL_BOUND = {
    "name": "bound",
    "vehicle": "paper",
    "suspension": {"layout": {"positive_real": {"degree": 1, "static": "spring"}}, "network": "bridge_a"},
    "road": {
        "model": "filtered",
        "class": "C",
        "speed": "20 km/h",
        "coherence": 0,
        "rear_delay": "wheelbase",
    },
    "evaluator": "exact",
    "optimise": {
        "method": "pso",
        "seed": 0,
        "restarts": 1,
        "polish": False,
        "nested_searches": [],
        "pso": {"particles": 6, "iterations": 4},
        "constraints": "none",
    },
    "evaluate": [],
    "sweep": {"suspension.layout.positive_real.degree": [1, 2]},
    "routes": {
        "tolerance": 1e-3,
        "confirm": 1e-4,
        "primary": {"name": "seed0"},
        "checks": [{"name": "seed1", "set": {"optimise.seed": 1}}],
    },
}


@pytest.fixture(scope="module")
def bound_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("bound") / "bound"
    run_study(validate_config(SMALL_BOUND), out, workers=1, quiet=True)
    return out


def _rows(text: str) -> dict[int, list[str]]:
    """The cells of the report's first table, by degree."""
    section = text.split("## The bound, row by row", 1)[1].split("\n## ", 1)[0]
    out = {}
    for line in section.splitlines():
        m = re.match(r"\| PR bound \(whole strut[^|]*degree <= (\d) \|", line)
        if m:
            out[int(m.group(1))] = [c.strip() for c in line.strip("|").split("|")]
    return out


def test_the_report_reads_the_bound_and_its_seeds_from_the_folder(bound_study, tmp_path):
    md = tmp_path / "BOUND.md"
    res = CliRunner().invoke(app, ["report", "bound", str(bound_study), "--out", str(md)])
    assert res.exit_code == 0, res.output
    rows = _rows(md.read_text(encoding="utf-8"))
    assert sorted(rows) == [1, 2]
    jobs = pd.read_parquet(bound_study / "jobs.parquet")
    degree = [json.loads(c)["suspension"]["layout"]["positive_real"]["degree"] for c in jobs["config_json"]]
    jobs = jobs.assign(degree=degree)
    bounds = {}
    for n, g in jobs.groupby("degree"):
        best = float(g["objective"].min())  # no constraints: every run is feasible
        bounds[n] = best
        cells = rows[int(n)]
        assert float(cells[4]) == pytest.approx(best, abs=5e-7)  # printed to 7 digits
        first = g[g["round"] == 0]
        for col, tol in zip((7, 8), AT_BOUND, strict=True):
            assert cells[col] == f"{int((first['objective'] <= best + tol).sum())} of {len(first)}"
        assert abs(float(cells[9]) - best) < 1e-4  # the dense grid at the same optimum
        assert cells[10] == "agree"
    # the nested ladder: degree 2 starts from the degree-1 optimum, so its bound is never higher
    assert bounds[2] <= bounds[1] + 1e-9


def test_report_bound_on_a_folder_without_bound_jobs_is_a_one_line_error(tmp_path):
    (tmp_path / "empty").mkdir()
    res = CliRunner().invoke(app, ["report", "bound", str(tmp_path / "empty")])
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1

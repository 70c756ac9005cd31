"""A ``structures`` section beyond an element class: the best networks of a search's cell
(``best_of``, read from that study's folder) and strut-level layouts (``struts``), as job matrices."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from suspbench.cli import app
from suspbench.config.loader import load_config
from suspbench.config.schema import BestOfConfig
from suspbench.config.search import best_of_ids
from suspbench.config.sweep import expand

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[1]

#: Three networks of the default id class (ids from `suspbench structures list`), used as search rows.
IDS = ("a4fd4105de09c460", "21d7a2ea11f9284a", "bfbac06e8bb1aab5")


def _row(nid, objective, feasible=True, layout="series", b=308.0, constraints="none", c=True, builtin=None):
    return {
        "network_id": nid,
        "network_builtin": builtin,
        "status": "done",
        "feasible": feasible,
        "layout": layout,
        "objective": objective,
        "sweep.vehicle.b": b,
        "sweep.optimise.constraints": constraints,
        "sweep.optimise.bounds.c": "[100.0, 10000.0]" if c else None,
    }


def _search(tmp: Path, rows: list[dict]) -> Path:
    folder = tmp / "search"
    folder.mkdir()
    pd.DataFrame(rows).to_parquet(folder / "jobs.parquet")
    return folder


def _cell(folder: Path, count: int, **kw) -> BestOfConfig:
    return BestOfConfig(study=str(folder), count=count, b=308.0, **kw)


def test_best_of_ranks_a_cell_by_each_networks_lowest_feasible_objective(tmp_path):
    a, b, c = IDS
    folder = _search(
        tmp_path,
        [
            _row(a, 4.70),
            _row(a, 4.60),  # a second route of the same network: its lower value counts
            _row(b, 4.65),
            _row(c, 4.10, feasible=False),  # infeasible: not ranked
            _row(c, 4.00, constraints="paper"),  # another cell
            _row(c, 4.00, c=False),  # c_r at Table 1: another cell
            _row(c, 4.00, b=30.0),  # another inertance
            _row(c, 4.66),
        ],
    )
    assert best_of_ids(_cell(folder, 2)) == [(a, None), (b, None)]
    assert [n for n, _ in best_of_ids(_cell(folder, 5))] == [a, b, c]
    assert [n for n, _ in best_of_ids(_cell(folder, 5, constraints="paper"))] == [c]


def test_best_of_in_a_config_adds_the_cells_networks_once(tmp_path):
    a, b, _ = IDS
    folder = _search(tmp_path, [_row(a, 4.60, builtin="bridge_b"), _row(b, 4.65)])
    raw = {
        "name": "sel",
        "vehicle": "paper",
        "suspension": {"layout": "series", "network": "bridge_a"},
        "evaluate": [],
        "optimise": {"bounds": {"c": ["0.1 kN*s/m", "10 kN*s/m"]}, "constraints": "none"},
        "structures": {
            "networks": ["bridge_b"],
            "best_of": {"study": str(folder), "count": 2, "b": "308 kg"},
        },
    }
    path = tmp_path / "sel.yaml"
    path.write_text(yaml.safe_dump(raw), encoding="utf-8")
    labels = [j.swept["suspension.network"] for j in expand(load_config(path))]
    assert labels == ["bridge_b", b]  # a4fd... is bridge_b: listed once, under its name


def test_a_missing_search_folder_is_a_one_line_error_naming_the_key(tmp_path):
    raw = {
        "name": "sel",
        "vehicle": "paper",
        "suspension": {"layout": "series", "network": "bridge_a"},
        "structures": {"best_of": {"study": str(tmp_path / "nowhere"), "count": 2, "b": "308 kg"}},
    }
    path = tmp_path / "sel.yaml"
    path.write_text(yaml.safe_dump(raw), encoding="utf-8")
    res = runner.invoke(app, ["plan", str(path), "--no-measure"])
    err = res.output.strip()
    assert res.exit_code == 2 and len(err.splitlines()) == 1, res.output
    assert "structures.best_of.study" in err and "results folder of a structure search" in err
    assert "Traceback" not in err


def test_struts_add_one_job_per_layout_and_combination_with_no_damper_bound(tmp_path):
    raw = {
        "name": "st",
        "vehicle": "paper",
        "suspension": {"layout": "series", "network": "bridge_a"},
        "evaluate": [],
        "optimise": {"bounds": {"c": ["0.1 kN*s/m", "10 kN*s/m"]}, "constraints": "none"},
        "structures": {
            "networks": ["bridge_a"],
            "baseline": {"c": ["0.1 kN*s/m", "10 kN*s/m"]},
            "struts": [
                {"positive_real": {"degree": 1, "static": "spring"}},
                {"positive_real": {"degree": 2, "static": "spring"}},
            ],
        },
        "sweep": {"road.speed": ["20 km/h", "20 m/s"]},
    }
    path = tmp_path / "st.yaml"
    path.write_text(yaml.safe_dump(raw), encoding="utf-8")
    jobs = expand(load_config(path))
    # network, baseline, two struts: each on both roads
    assert len(jobs) == 8
    struts = [j for j in jobs if not isinstance(j.config.suspension.layout, str)]
    assert len(struts) == 4
    assert sorted(j.config.suspension.layout.positive_real.degree for j in struts) == [1, 1, 2, 2]
    # the whole strut is tuned: no network, no rear damper bound
    assert all("c" not in j.config.optimise.bounds and j.config.suspension.network is None for j in struts)
    assert {j.swept["suspension.layout"]["positive_real"]["degree"] for j in struts} == {1, 2}


def test_the_pareto_configs_best_networks_are_the_search_reports_top_rows():
    """An independent route to the same choice: the search report's ranking of the committed folder."""
    from suspbench.report.ranking import ranking_frame
    from suspbench.report.results import load_results

    cfg = load_config(ROOT / "configs" / "pareto.yaml")
    sel = cfg.structures.best_of
    folder = ROOT / sel.study
    if not (folder / "jobs.parquet").is_file():
        pytest.skip("no committed structure search")
    f = ranking_frame(load_results(folder))
    cell = f[
        (f.layout == sel.layout)
        & (f.b == sel.b)
        & (f.constraints == "none")
        & (f.cr == "tuned")
        & (f.kind == "network")
        & f.feasible.astype(bool)
    ].sort_values(["objective", "network_id"])
    got = [n for n, _ in best_of_ids(sel.model_copy(update={"study": str(folder)}))]
    assert got == cell["network_id"].head(sel.count).tolist()

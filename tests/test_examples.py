"""The worked example of examples/ runs: a small study, its tables and a figure."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_small_study_runs_and_makes_a_figure(tmp_path, monkeypatch, capsys):
    pytest.importorskip("matplotlib")
    spec = importlib.util.spec_from_file_location("small_study", ROOT / "examples" / "small_study.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    monkeypatch.chdir(tmp_path)
    fig = mod.main(["--quick", "--out", str(tmp_path / "r")])
    assert (tmp_path / fig).read_bytes().startswith(b"\x89PNG")
    out = capsys.readouterr().out
    assert "4 jobs:" in out and "done 4, already done 0, failed 0" in out
    assert "Optimisation objective per network" in out and "bridge_a [road.class=D]" in out
    from suspbench.report import results

    res = results.load_results(tmp_path / "r")
    assert sorted(set(res.done["network"])) == ["bridge_a", "sp_d"]

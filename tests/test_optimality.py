"""PSO-against-DE agreement table from two result folders (report/optimality.py)."""

from __future__ import annotations

import pytest

from suspbench.report.optimality import agreement_long, optimiser_agreement
from tests.report_fixtures import objective, synthetic_results


def test_agreement_rows_from_two_folders(tmp_path):
    pso = synthetic_results(tmp_path, name="pso", seeds=(1, 2, 3))
    de = synthetic_results(tmp_path, name="de", seeds=(1,))
    rows = {r["group"]: r for r in agreement_long(pso, de)}
    assert list(rows) == ["bridge_a", "sp_d"]  # the paper's order
    r = rows["bridge_a"]
    assert (r["pso_seeds"], r["de_seeds"]) == (3, 1)
    assert r["pso_best"] == objective("bridge_a", 1) and r["de_best"] == objective("bridge_a", 1)
    assert r["pso_seed_spread"] == pytest.approx(objective("bridge_a", 3) - objective("bridge_a", 1))
    assert r["de_seed_spread"] == 0.0
    assert r["pso_minus_de"] == 0.0 and r["worst_seed_minus_de"] == pytest.approx(0.02)
    assert r["verdict"] == "best seeds agree; worst PSO seed +0.02 above DE"
    assert r["pso_restarts"] == "4/4"


def test_verdicts(tmp_path):
    same = agreement_long(synthetic_results(tmp_path, name="a"), synthetic_results(tmp_path, name="b"))
    assert all(r["verdict"] == "agree within 1e-04 (every seed)" for r in same)
    lower = agreement_long(
        synthetic_results(tmp_path, name="c"), synthetic_results(tmp_path, name="d", seeds=(2,))
    )
    assert all(r["verdict"] == "PSO lower by 0.01" for r in lower)
    loose = agreement_long(
        synthetic_results(tmp_path, name="e"), synthetic_results(tmp_path, name="f", seeds=(2,)), 0.02
    )
    assert all(r["verdict"].startswith("agree") for r in loose)
    only = agreement_long(
        synthetic_results(tmp_path, name="g", networks=("bridge_a",)), synthetic_results(tmp_path, name="h")
    )
    assert [r["verdict"] for r in only] == ["agree within 1e-04 (every seed)", "only one optimiser ran"]


def test_table_renders(tmp_path):
    t = optimiser_agreement(synthetic_results(tmp_path, name="a"), synthetic_results(tmp_path, name="b"))
    assert t.names[:3] == ["network", "PSO seeds", "PSO best"] and t.names[-1] == "verdict"
    assert len(t.rows) == 2 and any("every PSO seed" in n for n in t.notes)

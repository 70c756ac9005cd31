"""The search ranking on a small real search, custom networks kept apart, and the fair baseline."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from suspbench.config.loader import loads_config
from suspbench.config.sweep import expand, expand_jobs
from suspbench.report import compare, ranking, results
from suspbench.runner.run import run_jobs

try:
    import suspbench.physics.structures  # noqa: F401

    HAVE_ENUMERATOR = True
except ImportError:  # an install without the structure enumerator
    HAVE_ENUMERATOR = False

SMALL = """
name: small
structures:
  networks:
    - bridge_a
    - {name: rc, netlist: "R1 a c\\nC1 c b"}
    - {name: r_par_l, netlist: "R1 a b\\nL1 a b"}
    - {netlist: "R1 a b"}
    - {netlist: "R1 a b\\nC1 a b"}
  baseline: {c: [0.1 kN*s/m, 10 kN*s/m]}
sweep:
  optimise.constraints: [none, paper]
optimise: {pso: {particles: 8, iterations: 6}}
evaluate: []
"""


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("search") / "small"
    run_jobs(expand_jobs(loads_config(SMALL)), out, workers=1, quiet=True, progress=False)
    return results.load_results(out)


def test_ranking_rows_ranks_and_references(small):
    frame = ranking.ranking_frame(small)
    nets = frame[frame["kind"] == "network"]
    assert set(nets["constraints"]) == {"none", "paper"}
    assert len(nets) == 5 * 2  # five networks x two constraint settings, one row each
    jobs = small.done.set_index("job_id")
    for cons, cell in nets.groupby("constraints"):
        assert list(cell["rank"]) == [1, 2, 3, 4, 5]
        # ranked feasible first, then by objective: the order of the jobs' own objectives
        key = [(not f, o) for f, o in zip(cell["feasible"], cell["objective"], strict=True)]
        assert key == sorted(key)
        for r in cell.itertuples():
            assert r.objective == pytest.approx(float(jobs.loc[r.job_id, "objective"]), abs=0)
            # improvement against Table 1's passive: (5 - f) / 5 x 100, positive = better
            assert r.impr_passive_pct == pytest.approx(100 * (5 - r.objective) / 5)
            assert r.beats_passive == (r.feasible and r.objective < 5 - ranking.BEAT_TOL)
        refs = frame[(frame["constraints"] == cons) & (frame["kind"] != "network")]
        passive = refs[refs["kind"] == "passive"].iloc[0]
        assert passive["objective"] == 5.0 and passive["impr_body_acc_pct"] == 0.0
        damper = refs[refs["kind"] == "damper"].iloc[0]
        assert damper["objective"] <= 5.0
        for r in cell.itertuples():
            f_d = damper["objective"]
            assert r.impr_damper_pct == pytest.approx(100 * (f_d - r.objective) / f_d)
    # Eq. 13 term improvements are -change_pct of the optimised car on the optimisation road
    m = small.metrics
    r = nets.iloc[0]
    row = m[(m["job_id"] == r["job_id"]) & (m["condition"] == "optimisation") & (m["case"] == "optimised")]
    ch = row.set_index("metric")["change_pct"]
    for t in ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr"):
        assert r[f"impr_{t}_pct"] == pytest.approx(-ch[t])
    # without constraints the tuned damper is the measured optimum: c ~ 3.14 kN*s/m, f ~ 4.635
    d = frame[(frame["kind"] == "damper") & (frame["constraints"] == "none")].iloc[0]
    assert d["objective"] == pytest.approx(4.635, abs=2e-3) and d["c_r"] == pytest.approx(3140, rel=0.03)
    assert d["beats_passive"]
    # and no network with c_r at Table 1's value gets near it (a stiffer damper beats them all)
    assert not nets[nets["constraints"] == "none"]["beats_damper"].any()


def test_two_custom_networks_are_kept_apart(small):
    frame = ranking.ranking_frame(small)
    labels = set(frame[frame["kind"] == "network"]["network"])
    inline = sorted(lab for lab in labels if lab.startswith("inline-"))
    assert len(inline) == 2 and {"rc", "r_par_l", "bridge_a"} <= labels
    groups = results.job_groups(small)
    assert set(inline) <= set(groups["network"])
    assert groups.groupby("network").size().max() == 2  # each network: its two constraint settings only
    if HAVE_ENUMERATOR:
        assert small.done.set_index("network").loc["rc", "network_class"].iloc[0] == "series-parallel"


def test_ranking_table_formats(small):
    from suspbench.report.tables import render

    tables = compare.compare_tables([small], kind="ranking")
    assert tables[0].rows and "impr. % vs best damper" in tables[0].names
    text = render(tables, "markdown")
    assert "best passive strut" in text and "passive (Table 1)" in text
    csv = render(tables, "csv").splitlines()
    assert len(csv) == 1 + 10 + 2 * 2  # header, 10 network rows, passive + damper per cell


def test_compare_lines_up_different_networks(small, tmp_path):
    one = """
name: {name}
suspension: {{network: {net}}}
optimise: {{pso: {{particles: 4, iterations: 2}}, constraints: none}}
evaluate: []
"""
    dirs = []
    for name, net in (("mine", '{name: my_net, netlist: "R1 a c\\nC1 c b"}'), ("theirs", "bridge_a")):
        run_jobs(
            expand_jobs(loads_config(one.format(name=name, net=net))),
            tmp_path / name,
            workers=1,
            quiet=True,
            progress=False,
        )
        dirs.append(results.load_results(tmp_path / name))
    (table,) = compare.compare_tables(dirs, kind="objective")
    assert "theirs: bridge_a" in table.names and "Δ theirs: bridge_a" in table.names
    delta = table.column("Δ theirs: bridge_a")
    assert len(delta) == 1 and math.isfinite(delta[0])
    assert delta[0] == pytest.approx(table.column("theirs: bridge_a")[0] - table.column("mine: my_net")[0])
    (rms,) = compare.compare_tables(dirs, kind="rms", condition="optimisation")
    assert all(math.isfinite(v) for v in rms.column("Δ theirs: bridge_a"))


def test_tuned_damper_matches_a_one_dimensional_scan():
    """The baseline job's PSO optimum of c_r against scipy's bounded scalar minimiser (independent route)."""
    from scipy.optimize import minimize_scalar

    from suspbench.config.build import build_experiment
    from suspbench.optimise.job import run_job
    from suspbench.optimise.objective import Objective
    from suspbench.physics import exact

    cfg = loads_config(
        "{suspension: {layout: passive, network: null}, evaluate: [], optimise: {constraints: none, "
        "pso: {particles: 10, iterations: 30}, bounds: {c: [0.1 kN*s/m, 10 kN*s/m]}}}"
    )
    (job,) = expand(cfg)
    res = run_job(job.to_dict())
    c_pso = next(p["value"] for p in res["parameters"] if p["element"] == "c")
    exp = build_experiment(cfg)
    passive = {k: float(v[0]) for k, v in exact.rms(exp.passive, exp.road).items()}
    obj = Objective(exp.car, exp.road, ("c",), passive, constraints="none", reference=exp.passive)
    scan = minimize_scalar(
        lambda logc: float(obj(np.array([[10.0**logc]]))[0][0]),
        bounds=(2.0, 4.0),
        method="bounded",
        options={"xatol": 1e-7},
    )
    assert res["job"]["objective"] == pytest.approx(scan.fun, abs=1e-4)
    assert c_pso == pytest.approx(10.0**scan.x, rel=0.02)
    assert scan.fun == pytest.approx(4.635, abs=2e-3) and 10.0**scan.x == pytest.approx(3140, rel=0.03)


def test_search_report_counts_and_ranks(small, tmp_path):
    from typer.testing import CliRunner

    from suspbench.cli import app
    from suspbench.report import search

    frame = ranking.ranking_frame(small)
    counts = search.counts_table(frame)
    for row in counts.records():
        cell = frame[
            (frame["kind"] == "network")
            & (frame["constraints"] == ("paper" if row["constraints"] == "Eq. 15" else "none"))
        ]
        assert row["networks"] == 5
        assert row["beat passive"] == int(cell["beats_passive"].sum())
        feas = cell[cell["feasible"]]
        if len(feas):
            assert row["best f"] == pytest.approx(feas["objective"].min())
        else:
            assert math.isnan(row["best f"]) and row["best feasible network"] == "none feasible"
    paper_t = search.paper_networks_table(frame)
    if HAVE_ENUMERATOR:
        ranks = [int(v.split()[0]) for v in paper_t.column("bridge_a: rank (f)")]
        want = frame[(frame["kind"] == "network") & (frame["builtin"] == "bridge_a")]
        assert sorted(ranks) == sorted(want["rank"].astype(int))
    else:  # no builtin column without the enumerator's identify
        assert paper_t is None
    out = tmp_path / "SEARCH.md"
    r = CliRunner().invoke(app, ["report", "search", str(small.path), "--out", str(out), "--no-figure"])
    assert r.exit_code == 0, r.output
    text = out.read_text()
    assert "## How many networks beat passive" in text
    assert ("## Where the paper's six networks rank" in text) == HAVE_ENUMERATOR
    assert text == search.build_search_report(small.path)  # generated: the same results, the same text
    r = CliRunner().invoke(app, ["report", "search", str(small.path), "--out", str(tmp_path / "no" / "x.md")])
    assert r.exit_code == 2 and "--out" in r.output
    # the routes are read from the folder: no flag lists name them
    r = CliRunner().invoke(
        app, ["report", "search", str(small.path), "--out", str(out), "--third", str(small.path)]
    )
    assert r.exit_code == 2 and "--third" in r.output  # one line on the console: tests/test_cli_ux.py
    pytest.importorskip("matplotlib")
    r = CliRunner().invoke(app, ["report", "search", str(small.path), "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert (small.path / search.FIGURE).stat().st_size > 10_000
    link = re.search(r"\!\[[^]]*\]\(([^)]+)\)", out.read_text()).group(1)
    assert (out.parent / link).resolve() == (small.path / search.FIGURE).resolve()


def test_budget_settings_are_not_cells():
    """A search that gives one cell a bigger swarm (configs/search.yaml) keeps one cell per layout x b x
    constraints x c_r: the optimiser budget says how hard a cell was searched, not what was searched."""
    import pandas as pd

    from suspbench.report.ranking import _other_columns

    cols = [
        "sweep.optimise.pso.particles",
        "sweep.optimise.pso.iterations",
        "sweep.optimise.restarts",
        "sweep.optimise.nested",
        "sweep.road.speed",
        "sweep.optimise.seed",
    ]
    assert _other_columns(pd.DataFrame(columns=cols)) == ["sweep.road.speed"]

"""The committed structure search (results/search, results/search_de, SEARCH.md) and its published claims.

Each claim SEARCH.md states is checked here by a route other than the one that produced it:
- the winning network of the series / Eq. 15 / c_r-tuned cell, at its committed optimum, is re-evaluated
  by both evaluators (exact and the frequency grid): feasible under Eq. 15 and below the best passive strut;
- the second optimiser (DE, results/search_de) agrees that networks beat the best passive strut there;
- SEARCH.md is what the report generator makes of the committed results (apart from provenance).
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from suspbench.physics import exact, spectral
from suspbench.physics.netlist import parse_netlist
from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
from suspbench.physics.vehicle import PAPER_VEHICLE, build_car, passive_car
from suspbench.report import ranking, results
from suspbench.report.search_crosscheck import crosscheck_frame
from tests.exact_reference import conditioning_tol
from tests.report_fixtures import BOUND_RESULTS

ROOT = Path(__file__).resolve().parents[1]
SEARCH, SEARCH_DE = ROOT / "results" / "search", ROOT / "results" / "search_de"
TERMS = ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")

pytestmark = pytest.mark.skipif(not (SEARCH / "jobs.parquet").exists(), reason="results/search not committed")


@pytest.fixture(scope="module")
def frame():
    return ranking.ranking_frame(results.load_results(SEARCH))


def _cell(frame, layout, b, constraints, cr):
    sel = ranking.cell_rows(frame, ranking.Cell(layout, b, constraints, cr, ""))
    return sel[sel["kind"] == "network"].sort_values("rank"), sel[sel["kind"] == "damper"]


def _road():
    v = PAPER_VEHICLE
    u = 20 / 3.6
    return RoadSpec("filtered", ISO_CLASSES["C"], u, delay=resolve_delay("wheelbase", v.l1, v.l2, v.track, u))


def _check_eq15_point(res, job_id: str, b: float, objective: float, f_damper: float) -> dict[str, float]:
    """Re-evaluate a committed series-layout job at its values by both evaluators: the committed
    objective, Eq. 15 term by term, below the best passive strut ``f_damper``, and the frequency grid
    agreeing. Returns the values."""
    job = res.jobs[res.jobs["job_id"] == job_id].iloc[0]
    p = res.parameters[res.parameters["job_id"] == job_id].drop_duplicates("element")
    values = {str(r.element): float(r.value) for r in p.itertuples()}
    vehicle = replace(PAPER_VEHICLE, b=b)
    car = build_car(vehicle, "series", parse_netlist(job["network_netlist"]), values)
    passive, road = passive_car(vehicle), _road()
    ex, ref = exact.rms(car, road), exact.rms(passive, road)
    ratios = np.array([float(ex[t][0] / ref[t][0]) for t in TERMS])
    grid = spectral.rms_ratio(car, passive, road)
    ratios_grid = np.array([float(grid[t][0]) for t in TERMS])
    # the committed objective, re-evaluated, to the precision the car's conditioning allows
    assert abs(ratios.sum() - objective) < conditioning_tol(car), job_id
    assert np.all(ratios <= 1 + 2e-9), (job_id, ratios - 1)  # Eq. 15 term by term (FEAS_TOL 1e-9 + rounding)
    assert ratios.sum() < f_damper - ranking.BEAT_TOL, job_id  # better than the best passive strut
    assert np.max(np.abs(ratios_grid - ratios)) < 1e-4, job_id  # an independent evaluator agrees
    assert ratios_grid.sum() < f_damper - ranking.BEAT_TOL, job_id
    return values


@pytest.mark.parametrize("b", [308.0, 30.0])
def test_eq15_winner_beats_the_best_damper_by_both_evaluators(frame, b):
    nets, damper = _cell(frame, "series", b, "paper", "tuned")
    best, f_damper = nets.iloc[0], float(damper["objective"].iloc[0])
    res = results.load_results(SEARCH)
    values = _check_eq15_point(res, best["job_id"], b, float(best["objective"]), f_damper)
    assert "c" in values  # c_r was tuned with the network


@pytest.mark.skipif(not (SEARCH_DE / "jobs.parquet").exists(), reason="results/search_de not committed")
def test_de_agrees_that_networks_beat_the_best_damper(frame):
    other = ranking.ranking_frame(results.load_results(SEARCH_DE))
    both = crosscheck_frame(frame, other)
    for constraints in ("paper", "none"):
        for b in (308.0, 30.0):
            sel = both[(both["b"] == b) & (both["constraints"] == constraints) & (both["kind"] == "network")]
            series = sel[sel["layout"] == "series"]
            assert len(series) == 65
            assert (series["beats_damper"] & series["beats_damper_2"]).sum() >= 1, (constraints, b)
            if (
                constraints == "paper"
            ):  # the parallel layout under Eq. 15: no feasible network by either route
                par = sel[sel["layout"] == "parallel"]
                assert len(par) == 65
                assert not par["feasible"].astype(bool).any() and not par["feasible_2"].astype(bool).any()


def _strip(text: str) -> str:
    text = re.sub(
        r"^- (suspbench|physics version|git commit|last job finished|results): .*$", "", text, flags=re.M
    )
    return text


def test_search_md_is_generated_from_the_committed_results(tmp_path):
    import os

    from suspbench.report.search import build_search_report

    committed = (ROOT / "SEARCH.md").read_text(encoding="utf-8")
    cross = [
        f"results/{d}"
        for d in ("search_de", "search_de_recheck", "search_de_recheck2")
        if (ROOT / "results" / d / "jobs.parquet").exists()
    ] or None
    recheck = [
        d
        for d in ("results/search_recheck", "results/search_recheck2")
        if (ROOT / d / "jobs.parquet").exists()
    ]
    bound = [
        f"results/{d}" for d in BOUND_RESULTS if (ROOT / "results" / d / "jobs.parquet").exists()
    ] or None
    third = [
        f"results/{d}"
        for d in ("search_multistart", "search_multistart2")
        if (ROOT / "results" / d / "jobs.parquet").exists()
    ] or None
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        text = build_search_report(
            "results/search",
            figure="results/search/ranking.png",
            crosscheck=cross,
            bound=bound,
            recheck=recheck,
            third=third if cross else None,
        )
    finally:
        os.chdir(cwd)
    assert _strip(text) == _strip(committed)


BOUND = ROOT / "results" / "pr_bound"


@pytest.mark.skipif(not (BOUND / "jobs.parquet").exists(), reason="results/pr_bound not committed")
def test_bound_and_search_agree_that_nothing_beats_passive_under_eq15():
    """Two routes to "no passive network beats passive under Eq. 15 (series, Table 1's c_r)": every one of
    the 65 enumerated networks (results/search) and the positive-real bound of degree 2-4 (every passive
    admittance of that degree, any topology: results/pr_bound) stay within 1e-3 of f = 5; and the bound
    is no worse than the best enumerated network of degree 2 by more than the optimisers' tolerance."""
    from suspbench.report.search import with_bound

    frame = ranking.ranking_frame(with_bound(results.load_results(SEARCH), BOUND))
    for b in (308.0,):
        nets, _ = _cell(frame, "series", b, "paper", "Table 1")
        assert not nets["beats_passive"].any()
        sel = frame[(frame["kind"] == "pr_bound") & (frame["layout"] == "series") & (frame["b"] == b)]
        sel = sel[
            (sel["constraints"] == "paper")
            & (sel["cr"] == "Table 1")
            & sel["label"].str.startswith("PR bound,")
        ]
        degrees = {
            int(lab.rsplit(" ", 1)[1]): f for lab, f in zip(sel["label"], sel["objective"], strict=True)
        }
        assert {2, 3, 4} <= set(degrees)
        for n in (2, 3, 4):
            assert degrees[n] > 5.0 - ranking.BEAT_TOL  # no PR admittance of degree <= n beats passive
        best = float(nets[nets["feasible"].astype(bool)]["objective"].min())
        assert degrees[2] <= best + 1e-6  # the bound covers every degree-2 network


PAPER = ROOT / "results" / "paper"


@pytest.mark.skipif(not (PAPER / "jobs.parquet").exists(), reason="results/paper not committed")
def test_search_section_opening_follows_the_paper_run():
    """REPRODUCTION.md's search section opens with where the paper's ranked networks end in our run; the
    sentence comes from the run's objectives, so moving one network off the plateau changes it."""
    from suspbench.report import search_summary as S

    ranked = S.ranked_networks()
    assert ranked == ("bridge_a", "bridge_b", "bridge_c", "sp_d", "sp_e", "sp_f")  # claim A1
    res = results.load_results(PAPER)
    on = "in our model all six end on the passive plateau under Eq. 15"
    assert S.plateau_clause(ranking.ranking_frame(res), ranked) == on
    assert f"hand-picked networks, and {on}. " in (ROOT / "REPRODUCTION.md").read_text(encoding="utf-8")

    jobs = res.jobs.copy()
    jobs.loc[jobs["network"] == "bridge_a", "objective"] -= 0.01  # bridge (a) now beats passive
    moved = replace(res, jobs=jobs)
    clause = S.plateau_clause(ranking.ranking_frame(moved), ranked)
    assert clause == (
        "in our model five of the six (bridge_b, bridge_c, sp_d, sp_e, sp_f) end on the passive plateau "
        "under Eq. 15"
    )
    all_moved = jobs.assign(objective=jobs["objective"] - 0.01)
    assert S.plateau_clause(ranking.ranking_frame(replace(res, jobs=all_moved)), ranked).startswith(
        "in our model none of the six ends"
    )
    lines = S.reproduction_section(SEARCH, paper_run=moved)
    assert lines[2].startswith(f"Claims A1 and S4.x rank six hand-picked networks, and {clause}. ")
    assert "(65 networks;" in lines[2]  # the search's own count
    assert S.reproduction_section(SEARCH)[2].startswith("Claims A1 and S4.x rank six hand-picked networks. ")


@pytest.mark.skipif(not (SEARCH_DE / "jobs.parquet").exists(), reason="results/search_de not committed")
@pytest.mark.parametrize(
    "names, pso, de, seed",
    [
        (("search_recheck", "search_de_recheck"), "results/search", "results/search_de", 1),
        (
            ("search_recheck2", "search_de_recheck2"),
            ["results/search", "results/search_recheck"],
            ["results/search_de", "results/search_de_recheck"],
            2,
        ),
        (
            ("search_multistart",),
            ["results/search", "results/search_recheck", "results/search_recheck2"],
            ["results/search_de", "results/search_de_recheck", "results/search_de_recheck2"],
            0,
        ),
    ],
    ids=["first recheck", "second recheck", "third route"],
)
def test_recheck_configs_list_the_disagreements_they_recheck(names, pso, de, seed):
    """configs/search_recheck.yaml and search_de_recheck.yaml re-run exactly the networks on which the
    first pass's routes disagree (search_crosscheck.disagreeing), search_recheck2.yaml and
    search_de_recheck2.yaml those on which they still disagree with the first recheck merged in; each
    round with the first pass's problem from a seed of its own."""
    import os

    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand_jobs
    from suspbench.report.search_crosscheck import disagreeing

    needed = [pso, de] if isinstance(pso, str) else [*pso, *de]
    if not all((ROOT / d / "jobs.parquet").exists() for d in needed):
        pytest.skip("the results this round rechecks are not committed")
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        wanted = disagreeing(pso, de)
    finally:
        os.chdir(cwd)
    assert len(wanted) > 0
    for name in names:
        jobs = expand_jobs(load_config(ROOT / "configs" / f"{name}.yaml"))
        got = [
            (float(j["config"]["vehicle"]["b"]), j["config"]["suspension"]["network"]["name"]) for j in jobs
        ]
        assert got == wanted, name
        opt = jobs[0]["config"]["optimise"]
        assert opt["constraints"] == "paper" and "c" in opt["bounds"] and opt["seed"] == seed


def test_merged_results_keep_every_row_and_the_first_path():
    recheck = ROOT / "results" / "search_recheck"
    if not (recheck / "jobs.parquet").exists():
        pytest.skip("results/search_recheck not committed")
    a, b = results.load_results(SEARCH), results.load_results(recheck)
    m = results.load_merged([SEARCH, recheck])
    assert m.path == a.path and len(m.jobs) == len(a.jobs) + len(b.jobs)
    assert len(m.metrics) == len(a.metrics) + len(b.metrics)
    assert set(b.jobs["job_id"]).isdisjoint(a.jobs["job_id"])  # new seed: new jobs, none replaced


PSO_RUNS = [SEARCH, *(ROOT / "results" / d for d in ("search_recheck", "search_recheck2"))]


@pytest.mark.slow
@pytest.mark.parametrize("b", [308.0, 30.0])
def test_every_network_counted_as_beating_the_damper_under_eq15_is_a_checked_point(b):
    """SEARCH.md's count "beat damper PSO" in the series / Eq. 15 / c_r-tuned cells (merged with the
    rechecks), network by network: the committed point, re-evaluated by the exact evaluator, gives the
    committed objective, holds Eq. 15 term by term and lies below the best passive strut; the frequency-grid
    evaluator agrees. A count that rests on one optimiser is thereby a set of checked points (each an
    upper bound on its network's optimum), not a claim that the optimiser found the optimum."""
    merged = results.load_merged([p for p in PSO_RUNS if (p / "jobs.parquet").exists()])
    frame = ranking.ranking_frame(merged)
    nets, damper = _cell(frame, "series", b, "paper", "tuned")
    f_damper = float(damper["objective"].iloc[0])
    counted = nets[nets["beats_damper"].astype(bool)]
    assert len(counted) >= 60  # SEARCH.md: 63 of 65 at both inertances
    for row in counted.itertuples():
        _check_eq15_point(merged, row.job_id, b, float(row.objective), f_damper)


def test_crosscheck_counts_and_splits_disagreements():
    """Known answer on a made-up cell of four networks and the damper: one agrees, PSO is lower on one,
    DE on one, one is feasible by PSO only; a cell with 3 of 4 disagreeing is not settled."""
    import pandas as pd

    from suspbench.report.search_crosscheck import crosscheck_table

    def frame(objs, feas):
        rows = [
            dict(
                layout="series",
                b=30.0,
                constraints="paper",
                cr="tuned",
                other="",
                kind="network",
                network=f"n{i}",
                objective=f,
                feasible=ok,
                beats_passive=ok and f < 4.999,
                beats_damper=ok and f < 4.999,
            )
            for i, (f, ok) in enumerate(zip(objs, feas, strict=True))
        ]
        rows.append(
            dict(
                rows[0],
                kind="damper",
                network="damper",
                objective=5.0,
                feasible=True,
                beats_passive=False,
                beats_damper=False,
            )
        )
        return pd.DataFrame(rows)

    pso = frame([4.97, 4.970, 4.975, 4.98], [True, True, True, True])
    de = frame([4.97, 4.975, 4.970, 4.99], [True, True, True, False])
    t = crosscheck_table(pso, de)
    (row,) = t.rows
    assert row[1] == 4 and row[-2] == 3 and row[-1] == "1 / 1 / 1"
    assert "do NOT settle" in t.notes[0]
    assert row[2] == 4 and row[3] == 3 and row[4] == 3  # beat damper: PSO, DE, both


THIRD = ROOT / "results" / "search_multistart"
THIRD_RUNS = [THIRD, ROOT / "results" / "search_multistart2"]


@pytest.mark.slow
@pytest.mark.skipif(not (THIRD / "jobs.parquet").exists(), reason="results/search_multistart not committed")
def test_every_value_the_third_route_confirms_is_a_checked_point():
    """SEARCH.md's third-route table: each disagreement it counts as resolved ("confirms PSO / DE") is a
    third-route point within AGREE_TOL of the lower route's value; that point, re-evaluated by both
    evaluators at its committed values, gives its objective, holds Eq. 15 term by term and beats the
    best passive strut. The verdicts are recomputed here from the three routes' committed results."""
    from suspbench.report.search_crosscheck import AGREE_TOL, third_verdicts

    merged = {
        k: results.load_merged([ROOT / "results" / d for d in dirs])
        for k, dirs in (
            ("pso", ("search", "search_recheck", "search_recheck2")),
            ("de", ("search_de", "search_de_recheck", "search_de_recheck2")),
        )
    }
    frames = {k: ranking.ranking_frame(v) for k, v in merged.items()}
    third = results.load_merged([p for p in THIRD_RUNS if (p / "jobs.parquet").exists()])
    tframe = ranking.ranking_frame(third)  # each network keeps its best run of the rounds
    ver = third_verdicts(crosscheck_frame(frames["pso"], frames["de"]), tframe)
    nets3 = tframe[tframe["kind"] == "network"]
    ran = {(float(b), n) for b, n in zip(nets3["b"], nets3["network"], strict=True)}
    assert len(ver) == len(ran) > 0  # every network the third route ran is one of the disagreements
    resolved = ver[ver["resolved"]]
    assert len(resolved) >= 1
    for row in resolved.itertuples():
        lower = min(x for x in (row.objective, row.objective_2) if np.isfinite(x))
        assert abs(row.objective_3 - lower) <= AGREE_TOL
        t = tframe[
            (tframe["network"] == row.network) & (tframe["b"] == row.b) & (tframe["kind"] == "network")
        ]
        nets, damper = _cell(frames["pso"], "series", row.b, "paper", "tuned")
        _check_eq15_point(
            third, t["job_id"].iloc[0], row.b, float(row.objective_3), float(damper["objective"].iloc[0])
        )


@pytest.mark.skipif(not (THIRD / "jobs.parquet").exists(), reason="results/search_multistart not committed")
def test_second_third_route_round_lists_what_the_first_left_unresolved():
    """configs/search_multistart2.yaml re-runs the third route, from a new seed at a larger budget, on
    exactly the disagreements that the first round did not resolve (search_crosscheck.unresolved)."""
    import os

    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand_jobs
    from suspbench.report.search_crosscheck import unresolved

    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        wanted = unresolved(
            ["results/search", "results/search_recheck", "results/search_recheck2"],
            ["results/search_de", "results/search_de_recheck", "results/search_de_recheck2"],
            ["results/search_multistart"],
        )
    finally:
        os.chdir(cwd)
    jobs = expand_jobs(load_config(ROOT / "configs" / "search_multistart2.yaml"))
    got = [(float(j["config"]["vehicle"]["b"]), j["config"]["suspension"]["network"]["name"]) for j in jobs]
    assert got == wanted and len(wanted) > 0
    opt = jobs[0]["config"]["optimise"]
    assert opt["method"] == "multistart" and opt["seed"] == 1 and opt["multistart"]["starts"] == 32

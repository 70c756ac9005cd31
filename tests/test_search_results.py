"""The committed structure search (the study results/search: its PSO, DE and multistart routes, SEARCH.md)
and its published claims.

Each claim SEARCH.md states is checked here by a route other than the one that produced it:
- the winning network of the series / Eq. 15 / c_r-tuned cell, at its committed optimum, is re-evaluated
  by both evaluators (exact and the frequency grid): feasible under Eq. 15 and below the best passive strut;
- the second optimiser (DE, the study's route ``de``) agrees that networks beat the best passive strut there;
- SEARCH.md is what the report generator makes of the committed results (apart from provenance).
"""

from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from suspbench.physics import exact, spectral
from suspbench.physics.netlist import parse_netlist
from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
from suspbench.physics.vehicle import PAPER_VEHICLE, build_car, passive_car
from suspbench.report import ranking, results
from suspbench.report.search_crosscheck import crosscheck_frame
from tests.exact_reference import conditioning_tol

ROOT = Path(__file__).resolve().parents[1]
FOLDER = ROOT / "results" / "search"
SEARCH, SEARCH_DE, THIRD = (results.route_path(FOLDER, r) for r in ("pso", "de", "multistart"))
TERMS = ("body_acc", "sws_lr", "dtl_lr", "sws_rr", "dtl_rr")

pytestmark = pytest.mark.skipif(not (FOLDER / "jobs.parquet").exists(), reason="results/search not committed")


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


def _check_eq15_point(
    res, job_id: str, b: float, objective: float, f_damper: float, layout: str = "series", eq15: bool = True
) -> dict[str, float]:
    """Re-evaluate a committed job at its values by both evaluators: the committed objective, Eq. 15 term
    by term (``eq15``), below the best passive strut ``f_damper`` when the objective says it is, and the
    frequency grid agreeing. Returns the values."""
    job = res.jobs[res.jobs["job_id"] == job_id].iloc[0]
    p = res.parameters[res.parameters["job_id"] == job_id].drop_duplicates("element")
    values = {str(r.element): float(r.value) for r in p.itertuples()}
    vehicle = replace(PAPER_VEHICLE, b=b)
    car = build_car(vehicle, layout, parse_netlist(job["network_netlist"]), values)
    passive, road = passive_car(vehicle), _road()
    ex, ref = exact.rms(car, road), exact.rms(passive, road)
    ratios = np.array([float(ex[t][0] / ref[t][0]) for t in TERMS])
    grid = spectral.rms_ratio(car, passive, road)
    ratios_grid = np.array([float(grid[t][0]) for t in TERMS])
    # the committed objective, re-evaluated, to the precision the car's conditioning allows
    assert abs(ratios.sum() - objective) < conditioning_tol(car), job_id
    if eq15:
        assert np.all(ratios <= 1 + 2e-9), (job_id, ratios - 1)  # Eq. 15 term by term (FEAS_TOL 1e-9)
    assert np.max(np.abs(ratios_grid - ratios)) < 1e-4, job_id  # an independent evaluator agrees
    if objective < f_damper - ranking.BEAT_TOL:  # better than the best passive strut, by both
        assert ratios.sum() < f_damper - ranking.BEAT_TOL, job_id
        assert ratios_grid.sum() < f_damper - ranking.BEAT_TOL, job_id
    return values


@pytest.mark.parametrize("b", [308.0, 30.0])
def test_eq15_winner_beats_the_best_damper_by_both_evaluators(frame, b):
    nets, damper = _cell(frame, "series", b, "paper", "tuned")
    best, f_damper = nets.iloc[0], float(damper["objective"].iloc[0])
    res = results.load_results(SEARCH)
    values = _check_eq15_point(res, best["job_id"], b, float(best["objective"]), f_damper)
    assert "c" in values  # c_r was tuned with the network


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
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        text = build_search_report("results/search", figure="results/search/ranking.png")
    finally:
        os.chdir(cwd)
    assert _strip(text) == _strip(committed)


BOUND = ROOT / "results" / "bound"


@pytest.mark.skipif(not (BOUND / "jobs.parquet").exists(), reason="results/bound not committed")
def test_bound_and_search_agree_that_nothing_beats_passive_under_eq15():
    """Two routes to "no passive network beats passive under Eq. 15 (series, Table 1's c_r)": every one of
    the 65 enumerated networks (results/search) and the positive-real bound of degree 2-4 (every passive
    admittance of that degree, any topology: results/bound) stay within 1e-3 of f = 5; and the bound
    is no worse than the best enumerated network of degree 2 by more than the optimisers' tolerance."""
    from suspbench.report.search import with_bound

    # verified: a bound run the dense grid rejects is left out, as the reports leave it out
    frame = ranking.ranking_frame(with_bound(results.load_results(SEARCH), BOUND, verify=True))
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
    res = results.load_results(results.route_path(PAPER, "pso"))  # what REPRODUCTION.md reads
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


def _study():
    from suspbench.config.loader import load_config
    from suspbench.study import StudyState, study_stages

    return study_stages(load_config(ROOT / "configs" / "search.yaml"), StudyState.read(FOLDER))


def _pairs(jobs) -> set[tuple]:
    """The problems of study jobs as the ranking names them: (layout, b, constraints, c_r, network) for a
    network, ("damper", b, constraints, c_r) for the best passive strut (one job serves every layout)."""
    out = set()
    for j in jobs:
        c = j["config"]
        net = c["suspension"]["network"]
        cr = "tuned" if (c["optimise"].get("bounds") or {}).get("c") is not None else "Table 1"
        b, cons, layout = float(c["vehicle"]["b"]), c["optimise"]["constraints"], c["suspension"]["layout"]
        if layout == "passive":
            out.add(("damper", b, cons, cr))
        else:
            out.add((str(layout), b, cons, cr, net["name"] if isinstance(net, dict) else str(net)))
    return out


def _damper_disagreements(jobs: pd.DataFrame) -> set[tuple]:
    """("damper", b, constraints, c_r) where the two routes' best baseline runs (the passive strut with
    c_r tuned, feasible first) disagree, read from jobs.parquet (the ranking's damper row stands in
    Table 1's damper when no run is feasible, so it is not the routes' own answer)."""
    from suspbench.report.search_crosscheck import AGREE_TOL

    rows = []
    for r in jobs[jobs["layout"] == "passive"].itertuples():
        cfg = json.loads(r.config_json)
        cr = "tuned" if (cfg["optimise"].get("bounds") or {}).get("c") is not None else "Table 1"
        key = ("damper", float(cfg["vehicle"]["b"]), cfg["optimise"]["constraints"], cr)
        rows.append((key, r.route, bool(r.feasible), float(r.objective)))
    best: dict = {}
    for key, route, feas, f in sorted(rows, key=lambda t: (not t[2], t[3])):
        best.setdefault((key, route), (feas, f))
    out = set()
    for key in {k for k, _ in best}:
        if (key, "pso") in best and (key, "de") in best:
            (fa, a), (fb, b) = best[(key, "pso")], best[(key, "de")]
            if fa != fb or (fa and abs(a - b) > AGREE_TOL):
                out.add(key)
    return out


def test_each_recheck_round_reruns_what_the_report_counts_as_disagreements():
    """Two independent readings of "the routes disagree": the study decides its rounds by problem (a
    job's config without its optimiser settings, suspbench.study); the report counts disagreements by
    cell and network from the ranking frames (search_crosscheck), the best passive strut included.
    Round r reruns, by both routes, exactly what the report counts after the rounds before it, and the
    problems that a sibling's optimum beats (each route those it ran); the referee's first round runs
    exactly the networks that still disagree after all of them."""
    from suspbench.config.loader import load_config
    from suspbench.report.search_crosscheck import _disagrees
    from suspbench.study import StudyState, sibling_evidence

    routes = load_config(ROOT / "configs" / "search.yaml").routes
    state = StudyState.read(FOLDER)
    stages = _study()
    assert all(s.decided for s in stages) and len(stages) >= 3
    res = results.load_results(FOLDER)
    n_rechecks = len([s for s in stages if s.kind == "recheck"])
    for st in stages[1:]:
        before = {j["job_id"] for s in stages if s.round < st.round for j in s.jobs}
        frames = [
            ranking.ranking_frame(results.filter_jobs(results.load_results(p), before))
            for p in (SEARCH, SEARCH_DE)
        ]
        both = crosscheck_frame(*frames)
        nets = both[both["kind"] == "network"]
        wanted = {
            (r.layout, float(r.b), r.constraints, r.cr, r.network)
            for r in nets[_disagrees(nets)].itertuples()
        }
        wanted |= _damper_disagreements(res.jobs[res.jobs["job_id"].isin(before)])
        earlier = [j for s in stages if s.round < st.round for j in s.jobs]
        flagged = set(sibling_evidence(routes, earlier, state))
        if st.kind == "recheck":
            for route in ("pso", "de"):
                ran = [j for j in stages[0].jobs if j["stage"]["route"] == route and j["problem"] in flagged]
                got = _pairs(j for j in st.jobs if j["stage"]["route"] == route)
                assert got == wanted | _pairs(ran), (st.round, route)
        elif st.round == n_rechecks + 1:  # the referee starts from the networks still in disagreement
            ran = [j for j in stages[0].jobs if j["stage"]["route"] == "pso" and j["problem"] in flagged]
            assert _pairs(st.jobs) == wanted | _pairs(ran)
        assert len(set(res.jobs["job_id"]) & {j["job_id"] for j in st.jobs}) == len(st.jobs)


def test_the_sibling_evidence_re_evaluates_and_the_rechecks_reached_it():
    """Each problem the study reran because the other inertance's first-pass optimum beat it (SEARCH.md,
    sibling evidence): its objective at that point, evaluated again through `suspbench evaluate
    --points`'s path from the folder's own config and parameters, is the published value, lower than
    every route's first pass by more than the tolerance; and after the rechecks a route's run lies within
    the tolerance of it or below."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import validate_config
    from suspbench.points import evaluate_points, tuned_parameters
    from suspbench.study import first_pass_sibling_evidence

    evidence, jobs, _ = first_pass_sibling_evidence(FOLDER)
    assert evidence  # the committed study reran at least one problem so
    res = results.load_results(FOLDER)
    by_id = res.jobs.set_index("job_id")
    for key, (f_sib, sib) in evidence.items():
        mine = by_id[by_id.index.isin([j["job_id"] for j in jobs if j["problem"] == key])]
        theirs = by_id[by_id.index.isin([j["job_id"] for j in jobs if j["problem"] == sib])]
        first = theirs[(theirs["round"] == 0) & theirs["feasible"].astype(bool)].sort_values("objective")
        exp = build_experiment(
            validate_config(json.loads(mine["config_json"].iloc[0]), check_element_keys=False)
        )
        names = [p.name for p in tuned_parameters(exp)]
        par = res.parameters[res.parameters["job_id"] == first.index[0]].drop_duplicates("element")
        values = dict(zip(par["element"], par["value"], strict=True))
        (point,) = evaluate_points(exp, names, np.array([[values[n] for n in names]]))["points"]
        assert point["feasible"] and point["objective"] == pytest.approx(f_sib, rel=1e-9, abs=1e-12)
        feas = mine[mine["feasible"].astype(bool)]
        assert f_sib < feas.loc[feas["round"] == 0, "objective"].min() - 1e-3
        assert feas["objective"].min() <= f_sib + 1e-3


def test_the_study_folder_holds_every_route_and_round():
    jobs = pd.read_parquet(FOLDER / "jobs.parquet")
    assert set(jobs["route"]) == {"pso", "de", "multistart"}
    assert set(jobs.loc[jobs["route"] == "multistart", "method"]) == {"multistart"}
    assert jobs.groupby("route")["round"].min().to_dict() == {"pso": 0, "de": 0, "multistart": 3}
    seeds = jobs.groupby("round")["seed"].agg(set).to_dict()
    assert seeds[0] == {0} and seeds[1] == {1} and seeds[2] == {2}


@pytest.mark.slow
@pytest.mark.parametrize("b", [308.0, 30.0])
def test_every_network_counted_as_beating_the_damper_under_eq15_is_a_checked_point(b):
    """SEARCH.md's count "beat damper PSO" in the series / Eq. 15 / c_r-tuned cells (merged with the
    rechecks), network by network: the committed point, re-evaluated by the exact evaluator, gives the
    committed objective, holds Eq. 15 term by term and lies below the best passive strut; the frequency-grid
    evaluator agrees. A count that rests on one optimiser is thereby a set of checked points (each an
    upper bound on its network's optimum), not a claim that the optimiser found the optimum."""
    merged = results.load_results(SEARCH)  # every round of the PSO route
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


@pytest.mark.slow
def test_every_value_the_third_route_confirms_is_a_checked_point():
    """SEARCH.md's third-route table: each disagreement it counts as resolved ("confirms PSO / DE") is a
    third-route point within AGREE_TOL of the lower route's value; that point, re-evaluated by both
    evaluators at its committed values, gives its objective, holds its cell's constraints (Eq. 15 term by
    term) and, where its value says so, beats the best passive strut. The verdicts are recomputed here
    from the three routes' committed results."""
    from suspbench.report.search_crosscheck import AGREE_TOL, third_verdicts

    frames = {
        k: ranking.ranking_frame(results.load_results(p)) for k, p in (("pso", SEARCH), ("de", SEARCH_DE))
    }
    third = results.load_results(THIRD)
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
        cell = ranking.Cell(row.layout, row.b, row.constraints, row.cr, row.other)
        t = ranking.cell_rows(tframe, cell)
        t = t[(t["network"] == row.network) & (t["kind"] == "network")]
        damper = ranking.cell_rows(frames["pso"], cell)
        damper = damper[damper["kind"] == "damper"]
        _check_eq15_point(
            third,
            t["job_id"].iloc[0],
            row.b,
            float(row.objective_3),
            float(damper["objective"].iloc[0]),
            layout=row.layout,
            eq15=row.constraints == "paper",
        )

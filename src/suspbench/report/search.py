"""SEARCH.md: the structure search answered, generated from a results directory (never hand-written).

``build_search_report(results_dir)`` returns the Markdown text: what was searched, how many networks
beat Table 1's passive strut and the best passive strut (tuned c_r) with and without Eq. 15, per layout
and inertance, the top rows of every cell, where the paper's six networks rank, and the command behind
every table. Everything comes from :func:`suspbench.report.ranking.ranking_frame`; the text depends on the
results only (the provenance lines name the run).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from suspbench.paper import PAPER_NETWORKS
from suspbench.report import ranking, results
from suspbench.report.bound_check import (
    GRID_TOL,
    bound_grid_table,
    bound_key_cells,
    bound_key_columns,
    with_grid,
)
from suspbench.report.figures import pyplot, save
from suspbench.report.search_crosscheck import crosscheck_table, sibling_table, third_route_table
from suspbench.report.tables import (
    Column,
    Table,
    check_report_file,
    columns,
    markdown_body,
    relative_link,
    section,
    write_report,
)

__all__ = [
    "FIGURE",
    "TOP",
    "CellCounts",
    "build_search_report",
    "cell_counts",
    "counts_table",
    "paper_networks_table",
    "plot_ranking",
    "write_search_report",
]

#: Networks shown per cell in the top-rows tables.
TOP = 5


@dataclass(frozen=True)
class CellCounts:
    """One cell of a ranking frame counted: what :func:`counts_table` shows per row and REPRODUCTION.md's
    search section says per line (:mod:`.search_summary`)."""

    networks: pd.DataFrame  #: the cell's network rows
    best: pd.Series | None  #: the best feasible network, None if none is feasible
    has_damper: bool  #: whether the cell has a best-damper (c_r tuned) reference row
    damper_f: float  #: the best damper's objective (nan without one)
    passive_f: float  #: Table 1's passive strut's objective

    def count(self, column: str) -> int:
        """How many of the cell's networks have ``column`` (``feasible``, ``beats_passive`` ...) true."""
        return int(self.networks[column].sum())


def cell_counts(frame: pd.DataFrame, cell: ranking.Cell) -> CellCounts:
    """The networks of ``cell``, its best feasible one, the references' objectives and the beat counts."""
    sel = ranking.cell_rows(frame, cell)
    nets = sel[sel["kind"] == "network"]
    feasible = nets[nets["feasible"].astype(bool)].sort_values("rank")
    damper = sel[sel["kind"] == "damper"]
    passive = sel[sel["kind"] == "passive"]
    return CellCounts(
        networks=nets,
        best=feasible.iloc[0] if len(feasible) else None,
        has_damper=bool(len(damper)),
        damper_f=float(damper["objective"].iloc[0]) if len(damper) else math.nan,
        passive_f=float(passive["objective"].iloc[0]) if len(passive) else math.nan,
    )


def counts_table(frame: pd.DataFrame) -> Table:
    """Per (layout, b, c_r, constraints): networks, how many beat passive / the best passive strut, best f."""
    cols = [Column("layout", "text"), Column("b kg"), *columns("text", "c_r", "constraints")]
    cols += columns("int", "networks", "feasible", "beat passive", "beat best damper")
    cols += [
        Column("best feasible network", "text"),
        *columns("value", "best f", "best damper f", "passive f"),
    ]
    rows = []
    for cell in ranking.cells(frame):
        c = cell_counts(frame, cell)
        key = [cell.layout, cell.b, cell.cr, ranking.constraints_label(cell.constraints)]
        damper = c.count("beats_damper") if c.has_damper else None
        counts = [len(c.networks), c.count("feasible"), c.count("beats_passive"), damper]
        best = (
            [_name(c.best), float(c.best["objective"])] if c.best is not None else ["none feasible", math.nan]
        )
        rows.append([*key, *counts, *best, c.damper_f, c.passive_f])
    notes = [
        f"beat = feasible and an objective lower by more than {ranking.BEAT_TOL:g} (Eq. 13; passive = 5)",
        "best damper = the passive layout with c_r tuned under the same objective and constraints",
    ]
    return Table("How many networks beat passive and the best passive strut", cols, rows, notes)


def _name(row) -> str:
    b = row.get("builtin")
    return f"{row['network']} ({b})" if isinstance(b, str) else str(row["network"])


def paper_networks_table(frame: pd.DataFrame) -> Table | None:
    """Per cell, the rank (of the cell's networks) and objective of each of the paper's networks."""
    nets = frame[frame["kind"] == "network"]
    have = [n for n in PAPER_NETWORKS if n in set(nets["builtin"].dropna())]
    if not have:
        return None
    cols = [
        *ranking.cell_columns(),
        Column("networks", "int"),
        *columns("text", *(f"{n}: rank (f)" for n in have)),
    ]
    rows = []
    for c in ranking.cells(frame):
        cell = ranking.cell_rows(nets, c)
        row: list = [c.layout, c.b, ranking.constraints_label(c.constraints), c.cr, len(cell)]
        for n in have:
            s = cell[cell["builtin"] == n]
            row.append(f"{int(s['rank'].iloc[0])} ({float(s['objective'].iloc[0]):.5g})" if len(s) else None)
        rows.append(row)
    ids = {n: nets[nets["builtin"] == n]["network_id"].iloc[0] for n in have}
    notes = [
        "rank within the cell (1 = best, feasible first), objective f in brackets (5 = passive)",
        "the paper's networks as the enumerator identifies them: "
        + ", ".join(f"{n} = {i}" for n, i in ids.items()),
    ]
    missing = [n for n in PAPER_NETWORKS if n not in have]
    if missing:
        notes.append(
            f"not identified in this search: {', '.join(missing)} (another element class, or the same "
            "network as one above)"
        )
    return Table("Where the paper's networks rank", cols, rows, notes)


def _what(frame: pd.DataFrame, res: results.Results) -> list[str]:
    nets = frame[frame["kind"] == "network"].drop_duplicates("network")
    by_class = nets.groupby(nets["class"].fillna("unidentified")).size()
    degrees = nets.groupby(nets["degree"].fillna(-1).astype(int)).size()
    jobs = res.done
    method = ", ".join(sorted({str(m) for m in jobs["method"].dropna()}))
    evals = pd.to_numeric(jobs["evaluations"], errors="coerce")
    classes = ", ".join(f"{n} {c}" for c, n in by_class.items())
    degs = ", ".join(f"{n} of degree {d}" if d >= 0 else f"{n} of unknown degree" for d, n in degrees.items())
    return [
        f"- networks: {len(nets)} ({classes}; {degs})",
        f"- cells: {len(ranking.cells(frame))} (layout x inertance b x constraints x c_r)",
        f"- optimiser: {method}, {int(evals.min())}-{int(evals.max())} objective evaluations per job",
    ]


def with_bound(
    res: results.Results, bound_dir: str | Path | Sequence[str | Path], verify: bool = False
) -> results.Results:
    """``res`` with the positive-real bound's jobs of ``bound_dir`` (``configs/bound.yaml``) added, so
    that the ranking carries a ``positive-real bound`` reference row in every cell the bound covers.

    Only the bound's positive-real jobs are taken (network level: the cells of their layout; whole strut:
    every cell of their b and constraints); sweep columns the search does not have are dropped (the
    bound's degree is read from its config). Several directories (e.g. the bound and its runs with other
    seeds) are added one after the other; the ranking keeps the best run of each bound and counts its seeds.

    ``verify``: evaluate each bound run's optimum again on the dense frequency grid
    (:func:`suspbench.report.bound_check.with_grid`, ~0.1 s a run); the ranking then leaves out a run
    that the grid rejects (:func:`suspbench.report.ranking.grid_rejected`), and the reports show both.
    """
    if not isinstance(bound_dir, str | Path):
        for d in bound_dir:
            res = with_bound(res, d, verify)
        return res
    other = results.load_results(bound_dir)
    jobs = other.done
    jobs = jobs[jobs["family"].isin(list(ranking.PR_FAMILIES))] if "family" in jobs else jobs.iloc[0:0]
    if verify:
        jobs = with_grid(other, jobs["job_id"])
        grid = {c: np.nan for c in ("grid_objective", "grid_violation") if c not in res.jobs}
        res = replace(res, jobs=res.jobs.assign(**grid))
    jobs = jobs[[c for c in jobs.columns if c in res.jobs.columns]]
    ids = set(jobs["job_id"])

    def add(a: pd.DataFrame, b: pd.DataFrame) -> pd.DataFrame:
        b = b[b["job_id"].isin(ids)] if "job_id" in b else b.iloc[0:0]
        return pd.concat([a, b], ignore_index=True) if len(b) else a

    return results.Results(
        res.path,
        add(res.jobs, jobs),
        add(res.metrics, other.metrics),
        add(res.parameters, other.parameters),
        res.history,
    )


#: a bound counts as reached reliably when its runs from different seeds end within this of each other
SEED_TOL = 1e-4


def _budget(job: pd.Series) -> str:
    """A bound run's optimiser and budget: "PSO: 8 restarts", "multistart: 2048 points, 16 searches";
    "+ nested searches (pole at infinity, pole at zero)" (``optimise.nested_searches``), the evaluator when
    it is not the default exact one, "(top degree only)" when the run is not nested (the nested ladder is
    the bound's default)."""
    method = str(job.get("method") or "pso")
    restarts = job.get("restarts")
    n = int(restarts) if restarts is not None and pd.notna(restarts) else 1
    if method == "multistart":
        ms = job.get("multistart") or {}
        text = f"multistart: {ms.get('samples', '?')} points, {ms.get('starts', '?')} searches" + (
            f", {n} restarts" if n > 1 else ""
        )
    else:
        text = f"{method.upper()}: {n} restarts"
    searches = job.get("nested_searches")
    if isinstance(searches, str) and searches:
        text += f" + nested searches ({searches.replace('_', ' ')})"
    evaluator = job.get("evaluator")
    if isinstance(evaluator, str) and evaluator not in ("auto", "exact", "nan"):
        text += f"; evaluator {evaluator}"
    return text + ("" if job.get("nested", True) else " (top degree only)")


def _grid_feasible(jobs: pd.DataFrame) -> pd.Series:
    """Whether each run's optimum satisfies its constraints on the dense grid (``grid_violation`` within
    the grid's tolerance; a run without constraints, or not evaluated on the grid, as the exact route
    says)."""
    viol = pd.to_numeric(jobs.get("grid_violation", pd.Series(np.nan, index=jobs.index)), errors="coerce")
    return (viol <= GRID_TOL).where(viol.notna(), jobs["feasible"].astype(bool))


def bound_seed_table(res: results.Results) -> Table | None:
    """Per positive-real bound run from more than one seed: each seed's objective and the spread.

    One row per (level, layout, b, constraints, degree, optimiser and budget), its columns explained by
    the table's notes; ``reached``: the seeds within :data:`SEED_TOL` of each other and their best within
    it of the bound (the best feasible run by every route that the dense grid does not reject). None when
    no bound has more than one seed.
    """
    jobs = ranking.bound_jobs(res)
    if jobs.empty:
        return None
    order = {"pso": 0, "de": 1, "multistart": 2}  # rows: PSO by restarts, then the other routes
    rejected = ranking.grid_rejected(jobs)
    jobs = jobs.assign(
        budget=[_budget(r) for _, r in jobs.iterrows()],
        _m=jobs["method"].map(lambda m: order.get(m, 3)),
        _r=jobs["restarts"].fillna(1).astype(int),
        _rej=rejected,
        # a run the dense grid rejects counts with the grid's value and the grid's Eq. 15 (what its
        # optimum really gives: it may break a constraint the exact route found satisfied)
        _f=jobs["objective"].where(~rejected, jobs.get("grid_objective")),
        _ok=jobs["feasible"].astype(bool).where(~rejected, _grid_feasible(jobs)),
    )
    keys = ["pr_level", "layout", "b", "constraints", "pr_degree", "_m", "_r", "budget"]
    # the bound: the best feasible run of each (level, layout, b, constraints, degree), by every route
    ok = jobs[jobs["feasible"].astype(bool) & ~rejected]
    bound = ok.groupby(keys[:5], dropna=False)["objective"].min().to_dict()
    rows = []
    for key, g in jobs.groupby(keys, sort=True, dropna=False):
        if g["seed"].nunique() < 2:
            continue
        g = g.sort_values("seed")
        feas = g["_ok"].astype(bool)
        f = g["_f"].astype(float)
        spread = float(f.max() - f.min()) if feas.all() or not feas.any() else math.inf
        pool = f[feas] if feas.any() else f
        at_best = int((pool <= pool.min() + SEED_TOL).sum())
        level, layout, b, cons, deg, _, _, budget = key
        best = float(f[feas].min()) if feas.any() else math.nan
        gap = best - bound[key[:5]] if feas.any() and key[:5] in bound else math.nan
        if spread > SEED_TOL:
            reached = "no"
        elif gap > SEED_TOL:
            reached = "no (the seeds agree, above the bound)"
        else:
            reached = "yes"
        per_seed = ", ".join(
            f"{int(sd)}: {v:.7g}{'' if ok else ' (infeasible)'}"
            + (f" (grid; exact route {x:.7g}, rejected)" if rej else "")
            for sd, v, ok, rej, x in zip(g["seed"], f, feas, g["_rej"], g["objective"], strict=True)
        )
        key = bound_key_cells(level, layout, b, cons, deg)
        rows.append([*key, budget, per_seed, best, spread, gap, f"{at_best} of {len(g)}", reached])
    if not rows:
        return None
    cols = [
        *bound_key_columns(),
        *columns("text", "optimiser: budget per job", "objective per seed"),
        *columns("value", "best", "spread", "best - bound"),
        Column(f"seeds at best (<= {SEED_TOL:g})", "text"),
        Column(f"reached (spread and best - bound <= {SEED_TOL:g})", "text"),
    ]
    notes = [
        "each seed is a whole job at the bound's own budget (restarts, polish, nested ladder): the "
        "question is whether a user with another seed gets the same bound; restarts = independent "
        "swarms per job; a row per optimiser and budget (multistart: suspbench.optimise.multistart, a "
        "second route with no swarm)",
        "spread = worst minus best seed (inf when some seeds are feasible and some not)",
        "best - bound = this row's best minus the best feasible run of the same bound by every route and "
        "budget (the published value; '-' where no run is feasible); seeds that agree on a value above "
        "the bound have not reached it",
        "a run whose optimum the dense grid puts more than "
        f"{ranking.GRID_TOL:g} above the exact route's value counts with the grid's value, marked "
        '"rejected" (the next section)',
    ]
    return Table("The positive-real bound from several seeds", cols, rows, notes)


def _third_section(frame, other, third) -> list[str]:
    """SEARCH.md's third-route section (:func:`suspbench.report.search_crosscheck.third_route_table`)."""
    table = third_route_table(frame, other, ranking.ranking_frame(results.load_results(third)))
    return section(
        "Third route: multistart local search where the two disagree",
        "Where PSO and DE still disagree after the rechecks, the two optimisers settled on different local "
        "optima (the optima sit at element bounds, and each route picks a corner). A third optimiser with "
        "neither a swarm nor a population, the study's referee (a scrambled Sobol design of "
        "the whole box, then local searches from its best, well-spaced points), says which of the two "
        "values is the optimum it also reaches. A value confirmed by it has two independent routes. "
        "Where a first round (1024 design points, 16 local searches) leaves a disagreement unresolved, "
        "a second round from a new seed at a larger budget (4096 points, 32 searches) runs it again; "
        "each network keeps its best third-route run (the `routes` section of `configs/search.yaml`). "
        "The notes under the table give each cell's verdict with all three routes.",
        table or "The third route ran none of the disagreeing networks.\n",
        "Command: `make search` (`suspbench optimise configs/search.yaml`, then `suspbench report search "
        "results/search --out SEARCH.md`).",
        "",
    )


def _sibling_section(folder: Path) -> list[str]:
    """SEARCH.md's sibling section (:func:`suspbench.report.search_crosscheck.sibling_table`)."""
    table = sibling_table(folder)
    if table is None:
        return []
    return section(
        "Sibling evidence: two routes on one plateau",
        "Two routes that agree can both be wrong, stopped on the same plateau. Each network's problem at "
        "one inertance tunes the same parameters as at the other, so the study evaluates each problem at "
        "the other inertance's first-pass optimum; a problem lower there by more than 1e-3 is rerun as a "
        "disagreement (`routes.siblings` in `configs/search.yaml`). These are the problems it reran so:",
        table,
        "",
    )


def _rounds_text(src: results.StudySources) -> str:
    roles = results.study_roles(src.folder) or {}
    n = int(roles.get("rounds") or 0)
    if not n:
        return ""
    jobs = results.load_results(src.folder).jobs
    per = jobs.groupby("round")["job_id"].count().to_dict() if "round" in jobs else {}
    kind = {0: "first pass"} | {r: "recheck" for r in range(1, n + 1)}
    shown = ", ".join(
        f"round {int(r)} ({kind.get(int(r), 'referee')}): {int(c)} jobs" for r, c in sorted(per.items())
    )
    return f" This study: {n} recheck round{'s' if n != 1 else ''} ({shown})."


def build_search_report(results_dir: str | Path, top: int = TOP, figure: str | None = None) -> str:
    """The text of SEARCH.md for the folder of ``configs/search.yaml`` (or any structure search).

    Every route and round of the study is read from ``results_dir`` (:func:`results.study_sources`):
    the primary route ranks, the first check route is the second route, the referee the third. The
    positive-real bound's reference rows come from the folders next to it that hold bound jobs
    (:func:`results.bound_folders`). ``figure``: the path of the ranking figure (:func:`plot_ranking`)
    as SEARCH.md should link it.
    """
    src = results.study_sources(results_dir)
    bound = results.bound_folders(Path(results_dir).parent) or None
    crosscheck, third = src.check, src.referee
    label = str(src.folder)
    res = results.load_results(src.primary)
    if bound is not None:
        res = with_bound(res, bound, verify=True)
    frame = ranking.ranking_frame(res)
    second: list[str] = []
    if crosscheck is not None:
        other = ranking.ranking_frame(results.load_results(crosscheck))
        table = crosscheck_table(frame, other)
        second = section(
            "Second route: the same networks by differential evolution",
            "The counts above are PSO's. A count or a ranking is published only where a second optimiser "
            "agrees: the study's second route re-optimises the cells below (those where networks beat the "
            "best passive strut, and those where PSO found no feasible network) by scipy's differential "
            "evolution (no local polish), on the same objective and evaluator. Where the two routes "
            "disagree, both run again on those networks from new seeds at larger budgets, for as many "
            "rounds as the config's `routes` section names; the study decides which networks from its own "
            "results, and each network keeps the best run of each route." + _rounds_text(src),
            table or "No network of these results is in the second route's.\n",
            f"Command: `suspbench optimise configs/search.yaml`, then `suspbench report search {label}"
            " --out SEARCH.md`.",
            "",
        )
        if third is not None:
            second += _third_section(frame, other, third)
        second += _sibling_section(src.folder)
    fig = []
    if figure:
        fig = [f"![every network's objective by rank, per cell]({figure})", ""]
        fig += [f"Figure: `suspbench report search {label} --out SEARCH.md` (writes `{label}/{FIGURE}`).", ""]
    out = [
        "# Structure search",
        "",
        f"Generated by `suspbench report search {label}` from the results; do not edit by hand. Regenerate "
        "it with `make search` (runs the study `configs/search.yaml`, every route and round of it, then this "
        "report).",
        "",
        "Which electrical network on the motor terminals of the rear mechatronic inerter is best? The paper "
        "tries six hand-picked networks; this search optimises every network of an element class, on each "
        "strut layout and inertance, with and without the paper's Eq. 15 constraints, and ranks them by the "
        "paper's objective (Eq. 13: the sum of five RMS ratios to Table 1's passive car; 5 = passive, lower "
        "= better). Each network is judged against two references: Table 1's passive strut and the best "
        "passive strut, k_r || c_r with c_r tuned under the same objective and constraints (the fair "
        "baseline of Smith & Wang and the inerter literature since).",
        "",
        *_what(frame, res),
        *results.provenance_lines(res, label),
        "",
        *section("How many networks beat passive", "", counts_table(frame)),
        "Command: `suspbench compare " + label + " --table ranking` (all rows), "
        "`--format markdown|csv|json` for files.",
        "",
        *fig,
        "## Top rows per layout and inertance",
        "",
        f"The best {top} networks of each cell with its reference rows (`passive (Table 1)`, the best "
        "passive strut and, when present, the positive-real bound), placed where their objective falls.",
        "",
    ]
    cells = ranking.cells(frame)
    for layout in dict.fromkeys(c.layout for c in cells):
        for b in dict.fromkeys(c.b for c in cells if c.layout == layout):
            out += [f"### {layout} layout, b = {b:g} kg", ""]
            for c in (c for c in cells if c.layout == layout and c.b == b):
                t = ranking.ranking_table(ranking.cell_rows(frame, c), c.title, top=top, short=True)
                out += [f"#### {c.title}", "", markdown_body(t)]
    out += second
    seeds_t = bound_seed_table(res) if bound is not None else None
    if seeds_t is not None:
        out += section(
            "Is the positive-real bound reached from any seed?",
            "A bound is a bound only as far as the optimiser reaches it. Every row of the bound's study "
            "(`configs/bound.yaml`) is solved from three seeds, each a whole job at the bound's budget: "
            "PSO with 8 restarts, its polish, the nested ladder from the degree below and the local "
            "searches with a small branch added (a pole at infinity, a pole at zero, a resonance tuned to "
            "each of the car's modes; docs/bound.md). Rows on which the seeds differ by more than 1e-3 "
            "run again from every seed at three times the restarts, and what still differs goes to "
            "multistart local search, a route with no swarm (the study's `routes` section). The "
            "ranking's reference rows above are the best run of each row.",
            seeds_t,
            "Command: `make bound` (the bound's study, `configs/bound.yaml`), then `make search`; "
            "the folders read: " + ", ".join(f"`{p}`" for p in bound) + ".",
            "",
        )
    if bound is not None:
        grid_t = bound_grid_table(res, frame)
        if grid_t is not None:
            out += section(
                "Is the bound's value right? A second evaluator",
                "Every bound value above comes from the exact evaluator that its optimiser used. Every "
                "bound run is rebuilt from its committed config and values and its optimum evaluated again "
                "on the dense frequency grid, which shares no realisation, modal sum or Lyapunov solve with "
                "the exact route. A run that the grid puts above its exact value by more than the tolerance "
                "would be left out, and the ranking would publish the best of the other runs (the notes "
                "name any run left out). Each published bound, both ways:",
                grid_t,
                f"Command: `suspbench report search {label} --out SEARCH.md` (this table); "
                "`tests/test_bound_check.py` and `tests/test_bound_seeds.py` check every bound run "
                "against the grid.",
                "",
            )
    paper_t = paper_networks_table(frame)
    if paper_t is not None:
        out += section("Where the paper's six networks rank", "", paper_t)
    out += [
        "## Notes",
        "",
        *(f"- {n}" for n in ranking.RANKING_NOTES),
        "- each network's elements are bounded by Eq. 16 per kind (R 0..5 kΩ, L 0..100 mH, C 0..10 mF); "
        "`degenerate` says when the optimum reduces to the passive strut (a shorted or open port)",
        "- the ranking orders objectives that differ by about 1e-3; trust it only as far as the optimiser "
        "settles each optimum (its polish and restarts, see the README) and the evaluator's accuracy",
        "",
        "## Commands",
        "",
        "- everything: `make search`",
        f"- the search: `suspbench optimise configs/search.yaml` (results in `{label}`)",
        f"- the counts and all rows: `suspbench compare {label} --table ranking --format markdown`",
        f"- one network across the cells: `suspbench compare {label} --table ranking --networks <id>`",
        '- the networks searched: `suspbench structures list --elements "L=1,C=1,R=0..3"`',
        f"- this file: `suspbench report search {label} --out SEARCH.md`",
        "",
    ]
    return "\n".join(out)


# ----------------------------------------------------------------------------------------------- figure
#: The figure's file name, written next to the results' tables.
FIGURE = "ranking.png"


def plot_ranking(frame: pd.DataFrame, out: str | Path) -> Path:
    """The objective of every network, sorted, per cell: one panel per (layout, b), one line per
    (constraints, c_r), with the passive (Table 1) and best-passive-strut levels as horizontal lines."""
    plt = pyplot()
    cells = ranking.cells(frame)
    panels = list(dict.fromkeys((c.layout, c.b) for c in cells))
    ncol = min(2, len(panels))
    nrow = math.ceil(len(panels) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.0 * ncol, 3.6 * nrow), squeeze=False, sharey=True)
    styles = {
        ("none", "Table 1"): "C0",
        ("none", "tuned"): "C1",
        ("paper", "Table 1"): "C2",
        ("paper", "tuned"): "C3",
    }
    # the interesting range is near passive: clip far-worse networks to the top edge (drawn as ^)
    nets_all = frame[frame["kind"] == "network"]["objective"].astype(float)
    refs = frame[frame["kind"].isin(["damper", "pr_bound"])]["objective"].astype(float)
    lo = float(min(nets_all.min(), refs.min() if len(refs) else 5.0, 5.0))
    hi = 5.0 + max(0.05, 0.3 * (5.0 - lo))
    lo -= 0.05 * (hi - lo)
    for ax, (layout, b) in zip(axes.flat, panels, strict=False):
        for c in (c for c in cells if (c.layout, c.b) == (layout, b)):
            sel = ranking.cell_rows(frame, c)
            nets = sel[sel["kind"] == "network"].sort_values("rank")
            color = styles.get((c.constraints, c.cr), None)
            lab = f"{ranking.constraints_label(c.constraints)}, c_r {c.cr}" + (
                f", {c.other}" if c.other else ""
            )
            feas = nets["feasible"].astype(bool).to_numpy()
            f = nets["objective"].astype(float).to_numpy()
            rank = nets["rank"].astype(int).to_numpy()
            top = hi - 0.02 * (hi - lo)
            ls = "-" if c.constraints == "none" else "-."  # Eq. 15 curves dash-dotted: visible on f = 5
            ax.plot(rank, np.minimum(f, top), ls, color=color, lw=1.6, label=lab, zorder=3)
            ax.plot(rank[~feas & (f <= top)], f[~feas & (f <= top)], "x", color=color, ms=4)
            if (f > top).any():
                ax.plot(rank[f > top], np.full(int((f > top).sum()), top), "^", color=color, ms=4)
            damper = sel[sel["kind"] == "damper"]
            if len(damper):
                ax.axhline(float(damper["objective"].iloc[0]), color=color, ls=":", lw=1.0)
        ax.axhline(5.0, color="0.45", ls="--", lw=0.8, label="passive (Table 1)", zorder=1)
        ax.set_ylim(lo, hi)
        ax.set_title(f"{layout} layout, b = {b:g} kg", fontsize=10)
        ax.set_xlabel("rank of the network in its cell")
        ax.grid(alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel("objective f (Eq. 13; 5 = passive)")
    for ax in list(axes.flat)[len(panels) :]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    handles.append(plt.Line2D([], [], color="grey", ls=":"))
    labels.append("best passive strut (tuned c_r), colour of its cell")
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.suptitle(
        f"Every network's optimised objective by rank in its cell (x: infeasible; ^: f > {hi:.3g}, clipped)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0.08, 1, 0.96))
    return save(fig, Path(out), dpi=110, tight=False)


def write_search_report(
    results_dir: str | Path, out: str | Path, top: int = TOP, figure: bool = True
) -> Path:
    """Write SEARCH.md (``out``) and, with ``figure``, ``<results_dir>/ranking.png`` linked from it."""
    results_dir, out = Path(results_dir), check_report_file(out)
    link = None
    if figure:
        frame = ranking.ranking_frame(results.load_results(results.study_sources(results_dir).primary))
        link = relative_link(plot_ranking(frame, results_dir / FIGURE), out)
    return write_report(out, build_search_report(results_dir, top, link))

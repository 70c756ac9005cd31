"""BOUND.md: the positive-real bound study (``configs/bound.yaml``), read from its folder alone.

The bound of a row (network level in a layout, or the whole strut; with or without Eq. 15; degree n)
is the best feasible objective over every route and round of the study whose optimum the dense
frequency grid confirms (:func:`suspbench.report.ranking.grid_rejected`). For each row the report
says which route found it, how many of the first pass's seeds reached it (within 1e-4 and 1e-6), what
the second evaluator (the dense grid) gives at that optimum, and whether a route other than the seeds
of the swarm (the study's referee, multistart local search) confirmed it.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pandas as pd

from suspbench.errors import ResultsError
from suspbench.report import ranking, results
from suspbench.report.bound_check import GRID_TOL, bound_key_cells, bound_key_columns, verdict, with_grid
from suspbench.report.search import bound_seed_table
from suspbench.report.tables import Column, Table, check_report_file, section, write_report

__all__ = [
    "AT_BOUND",
    "bound_frame",
    "bound_table",
    "build_bound_report",
    "write_bound_report",
]

#: A seed has reached the bound when its run ends within these of it (the study's ``confirm`` and a
#: tighter one).
AT_BOUND: tuple[float, float] = (1e-4, 1e-6)
#: The rows of the report: which bound (level, layout, b, constraints, degree).
KEYS = ["pr_level", "layout", "b", "constraints", "pr_degree"]


def bound_frame(res: results.Results) -> pd.DataFrame:
    """One row per positive-real bound run of ``res``, with its ``route`` and ``round`` and its optimum
    evaluated again on the dense grid (``grid_objective``, ``grid_violation``) and ``rejected`` (the
    grid puts it more than :data:`~suspbench.report.bound_check.GRID_TOL` above the exact value)."""
    done = res.done
    fam = done["family"].isin(list(ranking.PR_FAMILIES)) if "family" in done else done["job_id"].isna()
    ids = list(done.loc[fam, "job_id"])
    if not ids:
        return pd.DataFrame()
    graded = with_grid(res, ids)
    jobs = ranking.bound_jobs(replace(res, jobs=graded))
    extra = [c for c in ("route", "round") if c in graded]
    jobs = jobs.drop(columns=[c for c in extra if c in jobs]).merge(
        graded[["job_id", *extra]], on="job_id", how="left"
    )
    if "route" not in jobs:
        jobs["route"], jobs["round"] = "", 0
    return jobs.assign(rejected=ranking.grid_rejected(jobs).to_numpy())


def _at(values: pd.Series, best: float, tol: float) -> int:
    return int((values.astype(float) <= best + tol).sum())


def bound_table(jobs: pd.DataFrame, referee: str | None = None) -> Table | None:
    """The bound per row (:data:`KEYS`): value, route and round that found it, the first pass's seeds
    that reached it, the dense grid's value at it, and the referee route's best (``referee``: its name).
    None when ``jobs`` (:func:`bound_frame`) is empty."""
    if jobs.empty:
        return None
    rows = []
    first = int(jobs["round"].min())
    for key, g in jobs.groupby(KEYS, sort=True, dropna=False):
        level, layout, b, cons, deg = key
        feas = g["feasible"].astype(bool) & ~g["rejected"].astype(bool)
        pool = g[feas] if feas.any() else g[~g["rejected"].astype(bool)]
        if pool.empty:
            pool = g
        best = pool.sort_values(["objective", "job_id"]).iloc[0]
        f = float(best["objective"])
        seeds = g[(g["round"] == first) & (g["route"] != referee) & (feas if feas.any() else True)]
        n_seeds = len(g[(g["round"] == first) & (g["route"] != referee)])
        ref = g[g["route"] == referee] if referee else g.iloc[0:0]
        ref_ok = ref[ref["feasible"].astype(bool) & ~ref["rejected"].astype(bool)] if feas.any() else ref
        if ref.empty:
            second = "-"
        elif ref_ok.empty:
            second = "no feasible run"
        else:
            r = float(ref_ok["objective"].min())
            second = f"{r:.7g} ({'agrees' if abs(r - f) <= AT_BOUND[0] else f'{r - f:+.2g}'})"
        g_f = float(best["grid_objective"])
        feasible = "yes" if feas.any() else f"no (least violation at f = {f:.7g})"
        found = f"{best['route'] or '-'}, round {int(best['round'])}"
        reached = [f"{_at(seeds['objective'], f, t)} of {n_seeds}" if feas.any() else "-" for t in AT_BOUND]
        row = [f if feas.any() else math.nan, feasible, found, *reached, g_f, verdict(f, g_f), second]
        rows.append([*bound_key_cells(level, layout, b, cons, deg), *row])
    cols = [
        *bound_key_columns(),
        Column("bound f", digits=7),
        Column("feasible", "text"),
        Column("found by (route, round)", "text"),
        *(Column(f"first-pass seeds within {t:g}", "text") for t in AT_BOUND),
        Column("f on the dense grid", digits=7),
        Column(f"grid verdict (tolerance {GRID_TOL:g})", "text"),
        Column(f"referee ({referee or 'none'}): best f", "text"),
    ]
    notes = [
        "bound f = the best feasible objective over every route and round (Eq. 13; 5 = Table 1's passive "
        "car), where the dense grid confirms the optimum; '-' where no run is feasible",
        "first-pass seeds within tol = the seed routes of the first pass (each a whole job at the "
        "config's budget: restarts, polish, the nested ladder and its searches) whose run ends within "
        "tol of the bound",
        "f on the dense grid: the same optimum on suspbench.optimise.objective.REFEREE_GRID_HZ (a second "
        "evaluator that shares no realisation, modal sum, Lyapunov solve or grid node with the exact "
        "route)",
        "referee: the study's second optimiser with no swarm (multistart local search), run on the rows "
        "where the seeds disagreed; '-' where it was not needed",
    ]
    return Table("The positive-real bound", cols, rows, notes)


def _rounds(jobs: pd.DataFrame) -> str:
    per = jobs.groupby(["round", "route"])["job_id"].count()
    return "; ".join(
        f"round {int(r)} {route}: {int(n)} job{'s' if int(n) != 1 else ''}" for (r, route), n in per.items()
    )


def build_bound_report(results_dir: str | Path) -> str:
    """The text of BOUND.md for the folder of ``configs/bound.yaml`` (every route and round)."""
    folder = Path(results_dir)
    res = results.load_results(folder)
    roles = results.study_roles(folder) or {}
    referee = roles.get("referee")
    jobs = bound_frame(res)
    if jobs.empty:
        raise ResultsError("RESULTS_DIR", str(folder), "a results folder with positive-real bound jobs")
    table = bound_table(jobs, str(referee) if referee else None)
    seeds = bound_seed_table(res)
    rej = jobs[jobs["rejected"].astype(bool)]
    label = str(folder)
    out = [
        "# The positive-real bound",
        "",
        f"Generated by `suspbench report bound {label} --out BOUND.md` from the results; do not edit by "
        "hand. Regenerate it with `make bound` (runs the study `configs/bound.yaml`, every route and round "
        "of it, then this report).",
        "",
        "Every RLC network, of any topology and any number of resistors, has a positive-real (PR) "
        "admittance, and every PR function is realised by one (Bott-Duffin). The best objective over "
        "every PR admittance of McMillan degree <= n therefore bounds every passive network of that "
        "degree: on the motor terminals (network level, the paper's series and parallel layouts) and for "
        "the whole rear strut with the car's static spring kept (what any passive rear strut of degree "
        "<= n could do on this car; degree 1 is the tuned damper). The paper's networks, with one L and "
        "one C, are of degree <= 2. The search coordinates, the nested ladder and its searches are in "
        "docs/bound.md.",
        "",
        *results.provenance_lines(res, label),
        f"- routes and rounds: {_rounds(jobs)}",
        "",
        *section("The bound, row by row", "", table or ""),
        *section(
            "Every seed",
            "Each seed is the same PSO from another seed, a whole job at the study's budget; a row where two "
            "seeds differ by more than the study's tolerance is run again by every seed with three times the "
            "restarts (a row per budget below), and what still disagrees goes to the referee.",
            seeds or "No bound of these results ran from more than one seed.\n",
        ),
        "## Runs the dense grid rejects",
        "",
        (
            f"{len(rej)} runs whose optimum the dense grid puts more than {GRID_TOL:g} above the exact "
            "route's value are left out of the bound: "
            + "; ".join(
                f"{ranking.bound_label(r.pr_level, int(r.pr_degree))}, {r.layout}, {r.constraints}, "
                f"{r.route} round {int(r.round)}: {r.objective:.7g} exact, {r.grid_objective:.7g} grid"
                for r in rej.itertuples()
            )
            if len(rej)
            else f"None: every run's optimum agrees with the dense grid within {GRID_TOL:g} or lies below it."
        ),
        "",
        "## Commands",
        "",
        "- everything: `make bound`",
        f"- the study: `suspbench optimise configs/bound.yaml` (results in `{label}`); its stages and "
        "cost: `suspbench plan configs/bound.yaml`",
        f"- this file: `suspbench report bound {label} --out BOUND.md`",
        "",
    ]
    return "\n".join(out)


def write_bound_report(results_dir: str | Path, out: str | Path) -> Path:
    """Write BOUND.md (``out``) for the folder ``results_dir``."""
    out = check_report_file(out)
    return write_report(out, build_bound_report(results_dir))

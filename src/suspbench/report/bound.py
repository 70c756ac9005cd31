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
from pathlib import Path

import pandas as pd

from suspbench.errors import ResultsError
from suspbench.report import ranking, results
from suspbench.report.bound_check import GRID_TOL, bound_key_columns, verdict, with_grid
from suspbench.report.search import _cons, _md
from suspbench.report.tables import Column, Table

__all__ = [
    "AT_BOUND",
    "SEED_TOL",
    "bound_frame",
    "bound_seed_table",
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
    jobs = ranking.job_frame(results.Results(res.path, graded, res.metrics, res.parameters, res.history))
    jobs = jobs[jobs["kind"] == "pr_bound"].drop_duplicates("job_id")
    extra = [c for c in ("route", "round") if c in graded]
    jobs = jobs.drop(columns=[c for c in extra if c in jobs]).merge(
        graded[["job_id", *extra]], on="job_id", how="left"
    )
    if "route" not in jobs:
        jobs["route"], jobs["round"] = "", 0
    return jobs.assign(rejected=ranking.grid_rejected(jobs).to_numpy())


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


def bound_seed_table(res: results.Results) -> Table | None:
    """Per positive-real bound run from more than one seed: each seed's objective and the spread.

    One row per (level, layout, b, constraints, degree, restarts per job: the budget); ``seeds at
    best`` counts the seeds that ended within :data:`SEED_TOL` of the best (feasible ones, when any is:
    an estimate of how often one seed reaches the bound at this budget); ``best - bound`` is the row's
    best minus the best feasible run of that bound by every route (runs the dense grid rejects left out);
    ``reached`` says whether every seed did: the spread within :data:`SEED_TOL` (every seed feasible, or
    every seed infeasible) and, where a run is feasible, the row's best within :data:`SEED_TOL` of the
    bound. None when no bound has more than one seed.
    """
    jobs = ranking.job_frame(res)
    jobs = jobs[jobs["kind"] == "pr_bound"].drop_duplicates("job_id")
    if jobs.empty:
        return None
    order = {"pso": 0, "de": 1, "multistart": 2}  # rows: PSO by restarts, then the other routes
    rejected = ranking.grid_rejected(jobs)
    jobs = jobs.assign(
        budget=[_budget(r) for _, r in jobs.iterrows()],
        _m=jobs["method"].map(lambda m: order.get(m, 3)),
        _r=jobs["restarts"].fillna(1).astype(int),
        _rej=rejected,
        # a run the dense grid rejects counts with the grid's value (what its optimum really gives)
        _f=jobs["objective"].where(~rejected, jobs.get("grid_objective")),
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
        feas = g["feasible"].astype(bool)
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
        rows.append(
            [
                ranking.bound_label(level, int(deg)),
                layout if level == "network" else "whole strut",
                float(b),
                _cons(cons),
                budget,
                ", ".join(
                    f"{int(sd)}: {v:.7g}{'' if ok else ' (infeasible)'}"
                    + (f" (grid; exact route {x:.7g}, rejected)" if rej else "")
                    for sd, v, ok, rej, x in zip(g["seed"], f, feas, g["_rej"], g["objective"], strict=True)
                ),
                best,
                spread,
                gap,
                f"{at_best} of {len(g)}",
                reached,
            ]
        )
    if not rows:
        return None
    cols = [
        *bound_key_columns(),
        Column("optimiser: budget per job", "text"),
        Column("objective per seed", "text"),
        Column("best"),
        Column("spread"),
        Column("best - bound"),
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
        rows.append(
            [
                ranking.bound_label(level, int(deg)),
                layout if level == "network" else "whole strut",
                float(b),
                "Eq. 15" if cons == "paper" else str(cons),
                f if feas.any() else math.nan,
                "yes" if feas.any() else f"no (least violation at f = {f:.7g})",
                f"{best['route'] or '-'}, round {int(best['round'])}",
                *(f"{_at(seeds['objective'], f, t)} of {n_seeds}" if feas.any() else "-" for t in AT_BOUND),
                g_f,
                verdict(f, g_f),
                second,
            ]
        )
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
        "f on the dense grid: the same optimum on suspbench.physics.exact.DENSE_GRID_HZ (a second "
        "evaluator that shares no realisation, modal sum or Lyapunov solve with the exact route)",
        "referee: the study's second optimiser with no swarm (multistart local search), run on the rows "
        "where the seeds disagreed; '-' where it was not needed",
    ]
    return Table("The positive-real bound", cols, rows, notes)


def _rounds(jobs: pd.DataFrame) -> str:
    per = jobs.groupby(["round", "route"])["job_id"].count()
    return "; ".join(f"round {int(r)} {route}: {int(n)} jobs" for (r, route), n in per.items())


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
        "## The bound, row by row",
        "",
        _md(table) if table is not None else "",
        "## Every seed",
        "",
        "Each seed is the same PSO from another seed, a whole job at the study's budget; a row where two "
        "seeds differ by more than the study's tolerance is run again by every seed with three times the "
        "restarts (a row per budget below), and what still disagrees goes to the referee.",
        "",
        _md(seeds) if seeds is not None else "No bound of these results ran from more than one seed.\n",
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
    out = Path(out)
    if not out.parent.is_dir():
        raise ResultsError("--out", str(out), "a file in an existing directory")
    text = build_bound_report(results_dir)
    try:
        out.write_text(text, encoding="utf-8")
    except OSError as err:
        raise ResultsError("--out", str(out), f"a writable file ({err.strerror})") from None
    return out

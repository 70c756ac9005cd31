"""The structure-search ranking: one row per (network, layout, b, constraints, c_r) of a results directory.

Jobs are grouped into *cells*: the strut layout, the inertance ``vehicle.b``, the constraints (Eq. 15 or
none), whether the rear damper c_r is tuned with the network (``optimise.bounds.c``), and any other swept
path (a seed is not one: several seeds of a network give its best, feasible first). Within a cell the
networks are ranked by their optimised objective (Eq. 13: the sum of the RMS ratios to Table 1's passive
car; lower is better), feasible first. Each cell also carries its reference rows:

* ``passive (Table 1)``: k_r || c_r with c_r = 1.5 kN*s/m; every ratio is 1, so f = the sum of the weights;
* ``best passive strut``: the baseline job of the same constraints and objective (``structures.baseline``:
  the passive layout with c_r, optionally k_r, tuned). Table 1's c_r lies in the tuned range, so when the
  baseline's optimiser returns something worse (or infeasible) Table 1's strut is the best passive strut;
* ``PR bound, degree <= n``: jobs whose network family is ``positive_real`` (the bound over every passive
  admittance of that degree), with the gap between the best enumerated network and the bound.

Improvements are printed the paper's way: ``(reference - candidate) / reference x 100``, positive = better;
for each Eq. 13 term against Table 1's passive (from metrics.parquet, condition ``optimisation``), and for
the objective against both references.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from suspbench.errors import ResultsError
from suspbench.physics.metrics import METRICS
from suspbench.report.results import Results, done_jobs, is_seed, swept_path
from suspbench.report.tables import Column, Table, columns

__all__ = [
    "BEAT_TOL",
    "GRID_TOL",
    "CELL_KEYS",
    "align_networks",
    "bound_jobs",
    "cells",
    "grid_rejected",
    "job_frame",
    "ranking_frame",
    "ranking_table",
    "ranking_tables",
]

#: A network "beats" a reference when its objective is lower by more than this (the optimiser settles
#: each optimum to about 1e-4; see the optimiser notes in the README).
BEAT_TOL = 1e-3

#: A positive-real bound run is rejected (never published) when its optimum, evaluated again on the dense
#: frequency grid (``with_bound(..., verify=True)``, :mod:`suspbench.report.bound_check`), is worse than
#: the exact route's value by more than this (the two evaluators then disagree on the run;
#: docs/evaluators.md). Below the rankings' 1e-4; the grid's own error on the bound optima is
#: below 1e-5.
GRID_TOL = 2e-5
#: Table 1's rear damper (N*s/m): the value the passive reference uses.
TABLE1_CR = 1500.0
CELL_KEYS: tuple[str, ...] = ("layout", "b", "constraints", "cr", "other")
#: Swept paths that define a cell (or the network) themselves; any other swept path is "other".
_OWN_PATHS = {"suspension.network", "suspension.layout", "vehicle.b", "optimise.constraints"}
KIND_ORDER = {"network": 0, "damper": 1, "passive": 2, "pr_bound": 3}


#: optimiser budget settings: how hard a cell was searched, not what was searched (not a cell key)
BUDGET_PATHS = (
    "optimise.pso.",
    "optimise.de.",
    "optimise.restarts",
    "optimise.polish",
    "optimise.nested",
    "optimise.profile",
    "optimise.method",
    "optimise.multistart",
)


def _other_columns(jobs: pd.DataFrame) -> list[str]:
    """The swept columns that make cells of their own ("other"): not the network, the cell's own keys
    (c_r tuned or not: ``optimise.bounds.c``), a seed or a budget."""
    out = []
    for c in jobs.columns:
        p = swept_path(c)
        if p is None or p in _OWN_PATHS or is_seed(p) or p.startswith(("optimise.bounds.c", *BUDGET_PATHS)):
            continue
        out.append(c)
    return out


#: jobs.parquet ``family`` values of the positive-real bound: network level or whole strut.
PR_FAMILIES = {"positive_real": "network", "positive_real_strut": "strut"}
#: reference-row label per bound level (``strut_spring``: the strut family with ``static: spring``)
PR_LEVEL_LABELS = {
    "network": "PR bound",
    "strut": "PR bound (whole strut, no static spring imposed)",
    "strut_spring": "PR bound (whole strut, static spring k_r kept)",
}


def constraints_label(constraints: str) -> str:
    """A cell's constraints as the tables print them: ``Eq. 15`` for the paper's."""
    return "Eq. 15" if constraints == "paper" else constraints


def bound_label(level: str, degree: int | str) -> str:
    """The reference-row label of a positive-real bound: ``PR bound, degree <= 2`` ..."""
    return f"{PR_LEVEL_LABELS[level]}, degree <= {degree}"


def _pr_level(row: pd.Series, cfg: dict) -> tuple[str | None, int | None]:
    """(``network`` | ``strut``, degree bound n) of a positive-real family job, else (None, None)."""
    fam = row.get("family")
    if not isinstance(fam, str):  # older results: read the spec from the config
        sus = cfg.get("suspension") or {}
        if isinstance(sus.get("layout"), dict) and "positive_real" in sus["layout"]:
            fam = "positive_real_strut"
        elif isinstance(sus.get("network"), dict) and "positive_real" in sus["network"]:
            fam = "positive_real"
    level = PR_FAMILIES.get(fam) if isinstance(fam, str) else None
    if level is None:
        return None, None
    if level == "strut":  # with the car's static spring kept: another family, its own rows
        spec = (cfg.get("suspension") or {}).get("layout")
        if isinstance(spec, dict) and (spec.get("positive_real") or {}).get("static") == "spring":
            level = "strut_spring"
    deg = row.get("pr_degree")
    if deg is None or (isinstance(deg, float) and math.isnan(deg)):
        sus = cfg.get("suspension") or {}
        spec = sus.get("layout" if level == "strut" else "network")
        deg = ((spec or {}).get("positive_real") or {}).get("degree") if isinstance(spec, dict) else None
    return level, (int(deg) if deg is not None else None)


def job_frame(res: Results) -> pd.DataFrame:
    """One row per done job with its cell and kind: ``network``, ``damper`` (baseline) or ``pr_bound``."""
    done = done_jobs(res)
    if "config_json" not in done:
        raise ResultsError(
            str(res.path / "jobs.parquet"), "no config_json column", "the resolved config per job"
        )
    others = _other_columns(done)
    rows = []
    for _, r in done.iterrows():
        cfg = json.loads(r["config_json"]) if isinstance(r["config_json"], str) else {}
        opt = cfg.get("optimise") or {}
        bounds = opt.get("bounds") or {}
        layout = str(r.get("layout"))
        pr_level, pr = _pr_level(r, cfg)
        if pr_level is not None:
            kind = "pr_bound"
        elif layout == "passive":
            kind = "damper"
        else:
            kind = "network"
        terms = (opt.get("objective") or {}).get("terms") or {}
        rows.append(
            {
                "job_id": str(r["job_id"]),
                "kind": kind,
                "network": str(r.get("network")),
                "layout": layout,
                "b": float((cfg.get("vehicle") or {}).get("b", math.nan)),
                "constraints": str(opt.get("constraints", "")),
                "cr": "tuned" if bounds.get("c") is not None else "Table 1",
                "other": ", ".join(f"{swept_path(c)}={r[c]}" for c in others),
                "terms": json.dumps(terms, sort_keys=True),
                "weight_sum": float(sum(terms.values())) if terms else math.nan,
                "seed": r.get("seed"),
                "method": str(opt.get("method", "pso")),
                "multistart": opt.get("multistart") if opt.get("method") == "multistart" else None,
                "nested": bool(opt.get("nested", False)),
                "nested_searches": ", ".join(opt.get("nested_searches") or []),
                "evaluator": str(cfg.get("evaluator", "auto")),
                "restarts": int(r["restarts"]) if pd.notna(r.get("restarts", np.nan)) else None,
                "objective": float(r["objective"]) if pd.notna(r.get("objective")) else math.nan,
                "feasible": bool(r["feasible"]) if pd.notna(r.get("feasible")) else False,
                "network_id": r.get("network_id") if isinstance(r.get("network_id"), str) else None,
                "class": r.get("network_class") if isinstance(r.get("network_class"), str) else None,
                "degree": int(r["network_degree"]) if pd.notna(r.get("network_degree", np.nan)) else pr,
                "builtin": _builtin(r),
                "degenerate": r.get("degenerate") if isinstance(r.get("degenerate"), str) else None,
                "at_bounds": r.get("at_bounds") if isinstance(r.get("at_bounds"), str) else None,
                "pr_degree": pr,
                "pr_level": pr_level,
                "grid_objective": _float(r.get("grid_objective")),
                "grid_violation": _float(r.get("grid_violation")),
            }
        )
    return pd.DataFrame(rows)


def bound_jobs(res: Results) -> pd.DataFrame:
    """The positive-real bound runs of :func:`job_frame`, once each."""
    jobs = job_frame(res)
    return jobs[jobs["kind"] == "pr_bound"].drop_duplicates("job_id")


def _builtin(row) -> str | None:
    """The built-in network a job's network is, by its structure id and today's library."""
    from suspbench.physics.structures import builtin_ids

    nid = row.get("network_id")
    if isinstance(nid, str):
        return builtin_ids().get(nid)
    b = row.get("network_builtin")
    return b if isinstance(b, str) else None


def _float(v) -> float:
    return float(v) if v is not None and pd.notna(v) else math.nan


def grid_rejected(jobs: pd.DataFrame) -> pd.Series:
    """(rows,) bool: bound runs whose optimum the dense grid puts above the exact route's value by more
    than :data:`GRID_TOL` (False where the grid was not evaluated)."""
    if "grid_objective" not in jobs:
        return pd.Series(False, index=jobs.index)
    return (jobs["grid_objective"] - jobs["objective"]).gt(GRID_TOL).fillna(False)


def _best_first(
    df: pd.DataFrame, within: Sequence[str] = (), then: Sequence[str] = ("job_id",)
) -> pd.DataFrame:
    """``df`` sorted within the groups of ``within``: feasible first, lowest objective (NaN last), then
    by ``then``."""
    d = df.assign(_inf=~df["feasible"].astype(bool), _obj=df["objective"].fillna(np.inf))
    return d.sort_values([*within, "_inf", "_obj", *then], kind="stable").drop(columns=["_inf", "_obj"])


def _best_per(df: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    """The best job (feasible first, lowest objective, then job id) of each group of ``keys``."""
    d = _best_first(df, keys)
    n = d.groupby(keys, sort=False, dropna=False).size().rename("seeds")
    return d.drop_duplicates(keys).merge(n.reset_index(), on=keys, how="left")


def _term_improvements(res: Results, job_ids: list[str], terms: list[str]) -> pd.DataFrame:
    """improvement % = -change_pct of each term on the optimisation road, by job id (index)."""
    m = res.metrics
    m = m[(m["condition"] == "optimisation") & (m["case"] == "optimised") & m["job_id"].isin(job_ids)]
    m = m[m["metric"].isin(terms)]
    wide = m.pivot_table(index="job_id", columns="metric", values="change_pct", aggfunc="first")
    return -wide.reindex(columns=terms)


def _tuned_c(res: Results, job_id: str) -> float:
    p = res.parameters
    sel = p[(p["job_id"] == job_id) & (p["element"] == "c")]
    return float(sel["value"].iloc[0]) if len(sel) else math.nan


@dataclass(frozen=True)
class Cell:
    layout: str
    b: float
    constraints: str
    cr: str
    other: str

    def _label(self, short: bool) -> str:
        paper, tuned = self.constraints == "paper", self.cr == "tuned"
        if short:
            cons, cr = ("Eq. 15" if paper else "none"), ("c_r tuned" if tuned else "c_r Table 1")
            head = f"{self.layout}, {self.b:g} kg"
        else:
            cons = "Eq. 15 constraints" if paper else "no constraints"
            cr = "c_r tuned with the network" if tuned else "c_r = Table 1"
            head = f"{self.layout} layout, b = {self.b:g} kg"
        return f"{head}, {cons}, {cr}" + (f", {self.other}" if self.other else "")

    @property
    def title(self) -> str:
        return self._label(short=False)

    @property
    def short(self) -> str:
        """The title in a table cell's width: "series, 30 kg, Eq. 15, c_r tuned"."""
        return self._label(short=True)


def cells(frame: pd.DataFrame) -> list[Cell]:
    """The cells of a ranking frame, in a stable order (layout, b descending, constraints, c_r)."""
    keys = frame[frame["kind"] == "network"][list(CELL_KEYS)].drop_duplicates()
    keys = keys.sort_values(
        ["layout", "b", "constraints", "cr", "other"], ascending=[False, False, False, True, True]
    )
    return [Cell(*r) for r in keys.itertuples(index=False)]


def cell_columns() -> list[Column]:
    """The leading columns of a table of several cells: layout, inertance, constraints and c_r."""
    return [Column("layout", "text"), Column("b kg"), *columns("text", "constraints", "c_r")]


def cell_rows(frame: pd.DataFrame, cell: Cell) -> pd.DataFrame:
    """The rows of ``frame`` (a ranking or job frame) that belong to ``cell``."""
    sel = frame
    for k in CELL_KEYS:
        sel = sel[sel[k] == getattr(cell, k)]
    return sel


def _ranking_row(
    key: dict, f: float, feasible: bool, terms: dict, *, wsum: float, f_d: float, **fields
) -> dict:
    """One row of a ranking frame: the objective ``f`` with its improvements and verdicts against Table 1's
    passive (``wsum``) and the best damper (``f_d``), the terms' improvements ``terms``, then ``fields``
    over a reference row's defaults."""
    row = {
        **key,
        **dict.fromkeys(("kind", "rank", "label", "network", "network_id", "class", "degree", "builtin")),
        "objective": f,
        "feasible": feasible,
        "impr_passive_pct": 100.0 * (wsum - f) / wsum if np.isfinite(f) else math.nan,
        "impr_damper_pct": 100.0 * (f_d - f) / f_d if np.isfinite(f) and np.isfinite(f_d) else math.nan,
        **terms,
        "beats_passive": bool(feasible and f < wsum - BEAT_TOL),
        "beats_damper": bool(feasible and np.isfinite(f_d) and f < f_d - BEAT_TOL),
        "degenerate": None,
        "at_bounds": None,
        "c_r": math.nan,
        "gap_to_bound": math.nan,
        "seeds": None,
        "job_id": None,
    }
    row.update(fields)
    return row


def ranking_frame(res: Results, networks: list[str] | None = None) -> pd.DataFrame:
    """The ranking as a long frame: network rows (ranked per cell) and the cells' reference rows.

    Columns: the cell keys, ``kind`` (network | damper | passive | pr_bound), ``rank`` (networks only),
    ``label``, ``network``, ``network_id``, ``class``, ``degree``, ``builtin``, ``objective``, ``feasible``,
    ``impr_passive_pct`` and ``impr_damper_pct`` (of the objective), one ``impr_<term>_pct`` per Eq. 13
    term, ``beats_passive``, ``beats_damper``, ``degenerate``, ``at_bounds``, ``c_r`` (N*s/m, damper rows),
    ``gap_to_bound`` (bound rows: best network's objective minus the bound's), ``seeds``, ``job_id``.
    """
    jobs = job_frame(res)
    if networks:
        keep = jobs["kind"].ne("network") | jobs["network"].isin(networks)
        jobs = jobs[keep]
    nets = jobs[jobs["kind"] == "network"]
    if nets.empty:
        raise ResultsError(
            str(res.path / "jobs.parquet"), "no network jobs", "jobs with a network (a structures search)"
        )
    terms_all = [json.loads(t) for t in dict.fromkeys(jobs["terms"])]
    rank = {m: i for i, m in enumerate(METRICS)}
    terms = sorted(dict.fromkeys(k for t in terms_all for k in t), key=lambda t: rank.get(t, len(rank)))
    best_nets = _best_per(nets, ["network", *CELL_KEYS])
    refs_d = _best_per(jobs[jobs["kind"] == "damper"], ["b", "constraints", "other", "terms"])
    prs_all = jobs[jobs["kind"] == "pr_bound"]
    refs_pr = _best_per(prs_all[~grid_rejected(prs_all)], ["pr_level", *CELL_KEYS, "pr_degree"])
    ids = list(best_nets["job_id"]) + list(refs_d["job_id"]) + list(refs_pr["job_id"])
    impr = _term_improvements(res, ids, terms)
    out: list[dict] = []

    def term_cols(job_id: str | None, zero: bool = False) -> dict:
        if zero:
            return {f"impr_{t}_pct": 0.0 for t in terms}
        row = impr.loc[job_id] if job_id in impr.index else None
        return {f"impr_{t}_pct": (float(row[t]) if row is not None else math.nan) for t in terms}

    for cell in cells(jobs):
        key = {k: getattr(cell, k) for k in CELL_KEYS}
        sel = _best_first(cell_rows(best_nets, cell), then=["network"])
        wsum = float(sel["weight_sum"].iloc[0])
        cell_terms = str(sel["terms"].iloc[0])
        # the best passive strut: the baseline job of this cell's b (else any b: the passive car has no b)
        cand = refs_d[
            (refs_d["constraints"] == cell.constraints)
            & (refs_d["other"] == cell.other)
            & (refs_d["terms"] == cell_terms)
        ]
        same_b = cand[cand["b"] == cell.b]
        cand = same_b if len(same_b) else cand
        damper = None
        if len(cand):
            d = cand.iloc[0]
            ok = bool(d["feasible"]) and float(d["objective"]) <= wsum
            damper = {
                "objective": float(d["objective"]) if ok else wsum,
                "job_id": d["job_id"],
                "c_r": _tuned_c(res, d["job_id"]) if ok else TABLE1_CR,
                "table1": not ok,
                "seeds": int(d["seeds"]),
            }
        f_d = damper["objective"] if damper else math.nan
        best_f = math.nan
        row = functools.partial(_ranking_row, key, wsum=wsum, f_d=f_d)
        for rank, r in enumerate(sel.to_dict("records"), start=1):
            f = float(r["objective"])
            if rank == 1 and r["feasible"]:
                best_f = f
            own = {k: r[k] for k in ("network", "network_id", "class", "degree", "builtin", "degenerate")}
            own |= {"kind": "network", "rank": rank, "label": r["network"], "at_bounds": r["at_bounds"]}
            own |= {"seeds": int(r["seeds"]), "job_id": r["job_id"]}
            out.append(row(f, bool(r["feasible"]), term_cols(r["job_id"]), **own))
        passive = {"kind": "passive", "label": "passive (Table 1)", "c_r": TABLE1_CR}
        out.append(row(wsum, True, term_cols(None, zero=True), **passive))
        if damper is not None:
            label = f"best passive strut (c_r = {damper['c_r'] / 1e3:.4g} kN*s/m" + (
                ", Table 1's: the tuned job found nothing better)" if damper["table1"] else ")"
            )
            terms_d = term_cols(damper["job_id"], zero=damper["table1"])
            own = {k: damper[k] for k in ("c_r", "seeds", "job_id")}
            out.append(row(damper["objective"], True, terms_d, kind="damper", label=label, **own))
        # the bound over PR network admittances of this cell; a strut-level bound covers every layout
        # and c_r (it replaces the whole strut)
        same = (refs_pr["b"] == cell.b) & (refs_pr["constraints"] == cell.constraints)
        same &= refs_pr["other"] == cell.other
        net_level = (refs_pr["pr_level"] == "network") & (refs_pr["layout"] == cell.layout)
        net_level &= refs_pr["cr"] == cell.cr
        prs = refs_pr[same & (net_level | (refs_pr["pr_level"] != "network"))]
        for r in prs.sort_values(["pr_level", "pr_degree"]).itertuples(index=False):
            f = float(r.objective)
            deg = "?" if r.pr_degree is None or pd.isna(r.pr_degree) else str(int(r.pr_degree))
            gap = best_f - f if (np.isfinite(best_f) and r.feasible) else math.nan
            own = {k: getattr(r, k) for k in ("network", "degree", "degenerate", "at_bounds", "job_id")}
            own |= {"gap_to_bound": gap, "seeds": int(r.seeds)}
            label = bound_label(r.pr_level, deg)
            out.append(row(f, bool(r.feasible), term_cols(r.job_id), kind="pr_bound", label=label, **own))
    return pd.DataFrame(out)


def _ordered(cell_rows: pd.DataFrame) -> pd.DataFrame:
    """Networks by rank, reference rows placed where their objective falls (feasible first)."""
    d = cell_rows.assign(_k=cell_rows["kind"].map(KIND_ORDER), _r=cell_rows["rank"].fillna(0))
    return _best_first(d, then=["_k", "_r"]).drop(columns=["_k", "_r"])


#: Short forms of the degeneracy reasons of optimise.objective.degeneracy (for compact tables).
SHORT_DEGENERATE = {
    "network port shorted (Z_e = 0): the motor locks the inerter": "port shorted",
    "network port open (no current): the motor adds nothing": "port open",
    "strut equivalent to the passive k || c damper within 0.1 % over 0.1-30 Hz": "= passive strut",
}


def short_degenerate(text: str | None) -> str | None:
    if not isinstance(text, str):
        return None
    return "; ".join(SHORT_DEGENERATE.get(p.strip(), p.strip()) for p in text.split(";"))


def _int(v) -> int | None:
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else int(v)


def ranking_table(
    frame: pd.DataFrame,
    title: str,
    notes: list[str] | None = None,
    top: int | None = None,
    short: bool = False,
) -> Table:
    """A ranking frame (one or more cells) as a Table; ``top`` keeps the best ``top`` networks per cell,
    ``short`` abbreviates the degeneracy reasons."""
    terms = [
        c[len("impr_") : -len("_pct")] for c in frame.columns if c.startswith("impr_") and c.endswith("_pct")
    ]
    terms = [t for t in terms if t not in ("passive", "damper")]
    order = frame[list(CELL_KEYS)].drop_duplicates()
    multi = len(order) > 1  # several cells: each row says its cell
    other = multi and bool((frame["other"] != "").any())
    cols = [*cell_columns(), *([Column("other", "text")] if other else [])] if multi else []
    cols += [Column("rank", "int"), *columns("text", "network", "id", "class"), Column("degree", "int")]
    cols += [Column("builtin", "text"), Column("objective"), Column("feasible", "bool")]
    cols += columns("pct", "impr. % vs passive", "impr. % vs best damper", *(f"{t} impr. %" for t in terms))
    cols += [*columns("text", "degenerate", "at bounds"), Column("best network - bound")]
    rows = []
    for key in order.itertuples(index=False):
        sel = cell_rows(frame, Cell(*key))
        if top is not None:
            sel = sel[(sel["kind"] != "network") | (sel["rank"] <= top)]
        for r in _ordered(sel).to_dict("records"):
            row: list = []
            if multi:
                row = [r["layout"], r["b"], constraints_label(r["constraints"]), r["cr"]]
                row += [r["other"]] if other else []
            row.append(_int(r["rank"]) if r["kind"] == "network" else None)
            row += [r[k] for k in ("label", "network_id", "class")] + [_int(r["degree"])]
            row += [r[k] for k in ("builtin", "objective", "feasible", "impr_passive_pct", "impr_damper_pct")]
            row += [r[f"impr_{t}_pct"] for t in terms]
            row += [short_degenerate(r["degenerate"]) if short else r["degenerate"], r["at_bounds"]]
            rows.append(row + [r["gap_to_bound"] if r["kind"] == "pr_bound" else None])
    return Table(title, cols, rows, list(notes or []))


RANKING_NOTES = [
    "best network - bound (PR bound rows): the cell's best feasible network's objective minus the bound's; "
    ">= 0 when the bound holds (a network-level bound of degree >= 2 contains every network of the class); "
    "the bound has no element bounds, so a gap is what the class's topologies or Eq. 16's element ranges "
    "leave out (e.g. the parallel layout's degree-2 optimum wants a 3.5 H inductance, Eq. 16 allows 0.1 H)",
    "objective = Eq. 13, the sum of the RMS ratios to Table 1's passive car on the optimisation road "
    "(lower = better); rank = order within the cell, feasible first",
    "impr. % = (reference - candidate) / reference x 100, positive = better (the paper's sign); per term "
    "against Table 1's passive, for the objective against Table 1's passive and the best passive strut",
    "best passive strut = the passive layout k_r || c_r with c_r tuned under the same objective and "
    "constraints (structures.baseline); Table 1's c_r = 1.5 kN*s/m lies in the tuned range",
    f"a network beats a reference when it is feasible and its objective is lower by more than {BEAT_TOL:g}",
]


def ranking_tables(results: list[Results], networks: list[str] | None = None) -> list[Table]:
    """What ``suspbench compare DIR --table ranking`` prints: one table per results directory."""
    out = []
    for res in results:
        frame = ranking_frame(res, networks)
        n = frame[frame["kind"] == "network"]["network"].nunique()
        notes = [*RANKING_NOTES, f"results: {res.path} ({n} networks)"]
        seeds = frame[frame["kind"] == "network"]["seeds"]
        if len(seeds) and seeds.max() > 1:
            notes.append(f"{int(seeds.min())}-{int(seeds.max())} seeds per row: the best seed is shown")
        if len(res.failed):
            notes.append(f"{len(res.failed)} failed job(s) are not ranked (see jobs.parquet: error)")
        out.append(ranking_table(frame, f"Structure-search ranking: {res.name}", notes))
    return out


# ----------------------------------------------------------------------------------------------- compare hook
def align_networks(
    sources: list[tuple[str, pd.DataFrame]],
) -> tuple[list[tuple[str, pd.DataFrame]], list[str]]:
    """Line up sources that each hold ONE network, a different one each ("my network vs bridge_a").

    Side-by-side tables join rows on their group (the network label plus swept values). When every source
    has exactly one network and they differ, the groups are renamed to ``network`` (keeping the swept
    part) and each source's label gets its network's: ``mine: my_net`` vs ``paper: bridge_a``. Otherwise the
    sources are returned unchanged.
    """
    if len(sources) < 2 or any("group" not in df.columns for _, df in sources):
        return sources, []
    nets = []
    for _, df in sources:
        nets.append({str(g).split(" [", 1)[0] for g in df["group"] if g != "passive"})
    if any(len(n) != 1 for n in nets) or len(set().union(*nets)) == 1:
        return sources, []
    out = []
    for (label, df), n in zip(sources, nets, strict=True):
        net = next(iter(n))
        d = df.copy()
        d["group"] = [g if g == "passive" else "network" + str(g)[len(net) :] for g in d["group"]]
        out.append((f"{label}: {net}", d))
    shown = " vs ".join(lab for lab, _ in out)
    return out, [f"different networks lined up by their swept values: {shown}"]

"""Evidence of optimality: does PSO agree with DE, per network, and how much do seeds and restarts spread?

:func:`optimiser_agreement` reads two result folders of the same sweep (e.g. the routes of the study
``results/paper``: ``results/paper::pso`` and ``results/paper::de``, ``make reproduce``) and returns
one row per network group:

* each optimiser's best objective over its seeds, the spread over seeds (worst minus best seed) and
  the restart agreement of its best job (``jobs.agreement`` of ``jobs.restarts``);
* ``PSO - DE`` (best against best) and ``worst seed - DE`` (the worst PSO seed against DE's best);
* a verdict: ``agree`` when every PSO seed is within ``tol`` (default 1e-4, the optimiser's accuracy
  target) of DE's best, else by how much they differ and which is lower.

REPRODUCTION.md's optimiser section is this table.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from suspbench.optimise.result import AGREEMENT_TOL
from suspbench.report.results import load_results, objective_long
from suspbench.report.tables import Column, Table, columns

__all__ = ["agreement_long", "optimiser_agreement"]


def _per_group(path: str | Path):
    return objective_long(load_results(path)).set_index("group")


def _restart_agreement(row) -> str | None:
    restarts, agree = row.get("restarts"), row.get("agreement")
    if pd.isna(restarts) or pd.isna(agree):
        return None
    return f"{int(agree)}/{int(restarts)}"


def agreement_long(pso: str | Path, de: str | Path, tol: float = AGREEMENT_TOL) -> list[dict]:
    """The rows of :func:`optimiser_agreement` as plain dicts (objectives dimensionless, Eq. 13)."""
    a, b = _per_group(pso), _per_group(de)
    rows = []
    for group in [*a.index, *(g for g in b.index if g not in a.index)]:
        ra = a.loc[group] if group in a.index else None
        rb = b.loc[group] if group in b.index else None
        rec: dict = {"group": group, "network": (ra if ra is not None else rb)["network"]}
        for tag, r in (("pso", ra), ("de", rb)):
            rec[f"{tag}_seeds"] = int(r["jobs"]) if r is not None else 0
            rec[f"{tag}_best"] = float(r["objective"]) if r is not None else math.nan  # feasible first
            rec[f"{tag}_seed_spread"] = float(r["max"] - r["min"]) if r is not None else math.nan
            rec[f"{tag}_restarts"] = _restart_agreement(r) if r is not None else None
        diff = rec["pso_best"] - rec["de_best"]
        worst = float(ra["max"]) - rec["de_best"] if ra is not None else math.nan
        rec["pso_minus_de"], rec["worst_seed_minus_de"] = diff, worst
        if math.isnan(diff):
            verdict = "only one optimiser ran"
        elif abs(diff) <= tol and abs(worst) <= tol:
            verdict = f"agree within {tol:.0e} (every seed)"
        elif abs(diff) <= tol:
            verdict = f"best seeds agree; worst PSO seed {worst:+.2g} above DE"
        else:
            verdict = f"{'PSO' if diff < 0 else 'DE'} lower by {abs(diff):.2g}"
        rec["verdict"] = verdict
        rows.append(rec)
    return rows


def optimiser_agreement(pso: str | Path, de: str | Path, tol: float = AGREEMENT_TOL) -> Table:
    """PSO against DE per network, with the spread over seeds and restarts (see the module docstring).

    Parameters
    ----------
    pso, de : result folders (``results/<name>``) of the same sweep run by PSO and by DE.
    tol : agreement tolerance on the objective (Eq. 13, dimensionless).

    Returns
    -------
    Table
    """
    rows = agreement_long(pso, de, tol)
    cols = [Column("network", "text")]
    for tag in ("PSO", "DE"):
        cols += [Column(f"{tag} seeds", "int"), *columns("value", f"{tag} best", f"{tag} seed spread")]
        cols.append(Column(f"{tag} restarts agree", "text"))
    cols += [*columns("value", "PSO - DE", "worst seed - DE"), Column("verdict", "text")]
    body = []
    for r in rows:
        line = [r["group"]]
        for tag in ("pso", "de"):
            line += [r[f"{tag}_seeds"], r[f"{tag}_best"], r[f"{tag}_seed_spread"], r[f"{tag}_restarts"]]
        line += [r["pso_minus_de"], r["worst_seed_minus_de"], r["verdict"]]
        body.append(line)
    notes = [
        "objective = Eq. 13 (dimensionless; 5 = passive). best = lowest over the seeds (jobs) of the "
        "network; seed spread = worst seed minus best seed",
        "restarts agree = restarts of the best job ending within 1e-4 of its best (jobs.agreement / "
        "jobs.restarts)",
        f"verdict: agree when every PSO seed is within {tol:.0e} of DE's best",
        f"PSO results: {pso}; DE results: {de}",
    ]
    return Table("Optimiser cross-check: PSO against DE per network", cols, body, notes)

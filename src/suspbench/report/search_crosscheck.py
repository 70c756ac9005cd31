"""The structure search's second route: the same networks re-optimised by another optimiser.

``configs/search.yaml`` ranks every network by PSO (with its own local polish); ``configs/search_de.yaml``
re-optimises the cells where networks beat the best passive strut by scipy's differential evolution
(with scipy's polish). :func:`crosscheck_frame` lines the two up network by network, cell by cell, and
:func:`crosscheck_table` says per cell how many networks beat passive and the best passive strut by each
route and by both, and how far the two objectives lie apart. A published count ("n networks beat the
best damper") is the count both routes agree on.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from suspbench.report import ranking
from suspbench.report.tables import Column, Table

__all__ = ["AGREE_TOL", "crosscheck_frame", "crosscheck_table", "disagreeing"]

#: Two routes agree on a network when their objectives differ by at most this (the size of the
#: differences the ranking discusses, :data:`suspbench.report.ranking.BEAT_TOL`).
AGREE_TOL = ranking.BEAT_TOL

_KEYS = [*ranking.CELL_KEYS, "network"]


def crosscheck_frame(frame: pd.DataFrame, other: pd.DataFrame) -> pd.DataFrame:
    """Network and damper rows present in both ranking frames, with both objectives and verdicts.

    Columns: the cell keys, ``network``, ``kind``, ``objective``/``objective_2``, ``feasible``/
    ``feasible_2``, ``beats_damper``/``beats_damper_2`` (for network rows), ``delta`` (second minus first).
    """
    cols = [*_KEYS, "kind", "objective", "feasible", "beats_passive", "beats_damper"]
    a = frame[frame["kind"].isin(["network", "damper"])][cols]
    b = other[other["kind"].isin(["network", "damper"])][cols]
    both = a.merge(b.drop(columns="kind"), on=_KEYS, suffixes=("", "_2"))
    both["delta"] = both["objective_2"] - both["objective"]
    return both


def _best(nets: pd.DataFrame, suffix: str) -> tuple[str, float]:
    feas = nets[nets["feasible" + suffix].astype(bool)]
    if feas.empty:
        return "none feasible", math.nan
    row = feas.sort_values(["objective" + suffix, "network"]).iloc[0]
    return str(row["network"]), float(row["objective" + suffix])


def _disagrees(nets: pd.DataFrame) -> pd.Series:
    """Per network row of a :func:`crosscheck_frame`: both feasible with ``|delta| > AGREE_TOL``, or
    feasible by one route only."""
    feas = nets["feasible"].astype(bool) & nets["feasible_2"].astype(bool)
    return (feas & (nets["delta"].abs() > AGREE_TOL)) | (nets["feasible"] != nets["feasible_2"])


def crosscheck_table(frame: pd.DataFrame, other: pd.DataFrame, label: str = "DE") -> Table | None:
    """Per cell of ``other``: the counts by each route and by both, the best networks and the spread."""
    both = crosscheck_frame(frame, other)
    if both.empty:
        return None
    cols = [
        Column("cell", "text"),
        Column("networks", "int"),
        Column("beat damper PSO", "int"),
        Column(f"beat damper {label}", "int"),
        Column("beat damper both", "int"),
        Column("best network PSO", "text"),
        Column("f PSO"),
        Column(f"best network {label}", "text"),
        Column(f"f {label}"),
        Column(f"damper f PSO / {label}", "text"),
        Column(f"median |f {label} - f PSO|"),
        Column(f"max |f {label} - f PSO|"),
        Column(f"disagree > {AGREE_TOL:g}", "int"),
        Column(f"of which lower: PSO / {label} / one feasible", "text"),
    ]
    rows = []
    for cell in ranking.cells(both.assign(kind="network")):
        sel = ranking.cell_rows(both, cell)
        nets = sel[sel["kind"] == "network"]
        if nets.empty:
            continue
        damper = sel[sel["kind"] == "damper"]
        feas = nets["feasible"].astype(bool) & nets["feasible_2"].astype(bool)
        dev = nets["delta"][feas].abs()
        name1, f1 = _best(nets, "")
        name2, f2 = _best(nets, "_2")
        dis = nets[_disagrees(nets)]
        dis_feas = dis["feasible"].astype(bool) & dis["feasible_2"].astype(bool)
        split = (
            f"{int((dis_feas & (dis['delta'] > 0)).sum())} / {int((dis_feas & (dis['delta'] < 0)).sum())}"
            f" / {int((~dis_feas).sum())}"
        )
        rows.append(
            [
                cell.title,
                len(nets),
                int(nets["beats_damper"].sum()),
                int(nets["beats_damper_2"].sum()),
                int((nets["beats_damper"] & nets["beats_damper_2"]).sum()),
                name1,
                f1,
                name2,
                f2,
                (
                    f"{float(damper['objective'].iloc[0]):.6g} / {float(damper['objective_2'].iloc[0]):.6g}"
                    if len(damper)
                    else "-"
                ),
                float(np.median(dev)) if len(dev) else math.nan,
                float(dev.max()) if len(dev) else math.nan,
                len(dis),
                split,
            ]
        )
    unsettled = [r[0] for r in rows if r[-2] > 0.1 * r[1]]
    notes = [
        (
            "the ranking is NOT settled (more than 10 % of its networks disagree) in: "
            + "; ".join(unsettled)
            + ". There only the 'both' count is a result (a lower bound), and the order of networks is "
            "not one"
            if unsettled
            else "every cell settled: at most 10 % of its networks disagree"
        ),
        f"PSO = configs/search.yaml (PSO + its polish, c profiled where its optimality note says so); "
        f"{label} = the second route on the same networks "
        "(scipy differential evolution, no polish), same objective and evaluator",
        "beat damper = feasible and below the best passive strut of its own route by more than "
        f"{ranking.BEAT_TOL:g}; 'both' counts networks that beat it by both routes",
        f"disagree = both feasible with |f {label} - f PSO| > {AGREE_TOL:g}, or feasible by one route only; "
        "'lower' says which route found the lower objective (the other missed that optimum)",
    ]
    return Table(f"Second route: PSO against {label}, network by network", cols, rows, notes)


def disagreeing(
    first: str | Path | Sequence[str | Path],
    second: str | Path | Sequence[str | Path],
    layout: str = "series",
    constraints: str = "paper",
    cr: str = "tuned",
) -> list[tuple[float, str]]:
    """``[(b, network), ...]``: the networks of the cells (``layout``, ``constraints``, ``cr``) on which the
    results ``first`` (PSO) and ``second`` (DE) disagree, as :func:`crosscheck_table` counts them (both
    feasible with ``|f DE - f PSO| > AGREE_TOL``, or feasible by one route only); b descending, then
    network. ``first`` and ``second`` are a results directory or a list of them, merged as the report
    merges a search and its rechecks (:func:`suspbench.report.results.load_merged`; each network keeps its
    best run). The list of ``configs/search_recheck.yaml`` (first pass) and of
    ``configs/search_recheck2.yaml`` (first pass and first recheck merged)."""
    from suspbench.report import results

    both = crosscheck_frame(
        ranking.ranking_frame(results.load_merged(first)),
        ranking.ranking_frame(results.load_merged(second)),
    )
    sel = both[
        (both["kind"] == "network")
        & (both["layout"] == layout)
        & (both["constraints"] == constraints)
        & (both["cr"] == cr)
    ]
    bad = sel[_disagrees(sel)].sort_values(["b", "network"], ascending=[False, True])
    return [(float(b), str(n)) for b, n in zip(bad["b"], bad["network"], strict=True)]

"""The structure search's second route: the same networks re-optimised by another optimiser.

The study ``configs/search.yaml`` ranks every network by PSO (with its own local polish), its DE route
re-optimises the cells where networks beat the best passive strut by scipy's differential evolution,
and its multistart referee settles the networks on which the two still disagree after the rechecks.
:func:`crosscheck_frame` lines the two up network by network, cell by cell, and
:func:`crosscheck_table` says per cell how many networks beat passive and the best passive strut by each
route and by both, and how far the two objectives lie apart. A published count ("n networks beat the
best damper") is the count both routes agree on.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from suspbench.optimise.result import AGREEMENT_TOL
from suspbench.report import ranking, results
from suspbench.report.tables import Column, Table, columns

__all__ = [
    "AGREE_TOL",
    "CONFIRM_TOL",
    "crosscheck_frame",
    "crosscheck_table",
    "sibling_table",
    "third_route_table",
    "third_verdicts",
]

#: Two routes agree on a network when their objectives differ by at most this (the size of the
#: differences the ranking discusses, :data:`suspbench.report.ranking.BEAT_TOL`).
AGREE_TOL = ranking.BEAT_TOL
#: A third route confirms a value when it reaches it to within this: the same optimum, by the rule that
#: counts restarts as agreeing (:data:`suspbench.optimise.result.AGREEMENT_TOL`). Tighter than
#: :data:`AGREE_TOL`, because the disagreements it settles are themselves only 1e-3 to 3e-3 wide.
CONFIRM_TOL = AGREEMENT_TOL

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
        *columns("int", "networks", "beat damper PSO", f"beat damper {label}", "beat damper both"),
        Column("best network PSO", "text"),
        Column("f PSO"),
        Column(f"best network {label}", "text"),
        Column(f"f {label}"),
        Column(f"damper f PSO / {label}", "text"),
        *columns("value", f"median |f {label} - f PSO|", f"max |f {label} - f PSO|"),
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
        beat = [int(nets[c].sum()) for c in ("beats_damper", "beats_damper_2")]
        beat.append(int((nets["beats_damper"] & nets["beats_damper_2"]).sum()))
        pair = (
            [f"{float(damper[c].iloc[0]):.6g}" for c in ("objective", "objective_2")] if len(damper) else []
        )
        f_d = " / ".join(pair) or "-"
        spread = [float(np.median(dev)), float(dev.max())] if len(dev) else [math.nan, math.nan]
        rows.append([cell.title, len(nets), *beat, name1, f1, name2, f2, f_d, *spread, len(dis), split])
    unsettled = [r[0] for r in rows if r[-2] > 0.1 * r[1]]
    notes = [
        (
            "these two routes alone do NOT settle the ranking (more than 10 % of its networks disagree) "
            "in: "
            + "; ".join(unsettled)
            + ". There, by these two routes, only the 'both' count is a result (a lower bound), and the "
            "order of networks is not one (a third route, where one is given, is judged below)"
            if unsettled
            else "every cell settled: at most 10 % of its networks disagree"
        ),
        f"PSO = the study's primary route (PSO + its polish, c profiled where its optimality note says so); "
        f"{label} = the second route on the same networks "
        "(scipy differential evolution, no polish), same objective and evaluator",
        "beat damper = feasible and below the best passive strut of its own route by more than "
        f"{ranking.BEAT_TOL:g}; 'both' counts networks that beat it by both routes",
        f"disagree = both feasible with |f {label} - f PSO| > {AGREE_TOL:g}, or feasible by one route only; "
        "'lower' says which route found the lower objective (the other missed that optimum)",
    ]
    return Table(f"Second route: PSO against {label}, network by network", cols, rows, notes)


def third_verdicts(both: pd.DataFrame, third: pd.DataFrame) -> pd.DataFrame:
    """The disagreements of a :func:`crosscheck_frame` ``both`` (PSO first, DE second), each judged by a
    third route's ranking frame ``third`` (the study's referee).

    Returns one row per disagreement that the third route ran: the cell keys, ``network``, ``objective``
    (PSO), ``objective_2`` (DE), ``objective_3`` (third; NaN if infeasible), ``lower`` (``"PSO"``, ``"DE"``
    or ``"one feasible"``: which route has the lower feasible objective) and ``verdict``:

    * ``"confirms PSO"`` / ``"confirms DE"``: the third route is within :data:`CONFIRM_TOL` of the lower
      of the two (the same optimum, by the restarts' agreement rule); that value now has two independent
      routes, and the disagreement is resolved;
    * ``"lower than both"``: the third route is lower than both by more than :data:`CONFIRM_TOL` (a new
      optimum with one route: unresolved);
    * ``"agrees with the higher"``, ``"between the two"``, ``"above both"``, ``"infeasible"``: unresolved.

    Examples
    --------
    >>> keys = {"layout": "series", "b": 30.0, "constraints": "paper", "cr": "tuned", "other": ""}
    >>> both = pd.DataFrame([{**keys, "network": n, "kind": "network", "objective": a, "feasible": True,
    ...                       "objective_2": b, "feasible_2": True, "delta": b - a}
    ...                      for n, a, b in (("n1", 4.970, 4.973), ("n2", 4.975, 4.972), ("n3", 4.99, 4.99))])
    >>> third = pd.DataFrame([{**keys, "network": n, "kind": "network", "objective": f, "feasible": True}
    ...                       for n, f in (("n1", 4.97001), ("n2", 4.975), ("n3", 4.99))])
    >>> third_verdicts(both, third)[["network", "lower", "verdict"]].values.tolist()
    [['n1', 'PSO', 'confirms PSO'], ['n2', 'DE', 'agrees with the higher']]
    """
    nets = both[both["kind"] == "network"]
    dis = nets[_disagrees(nets)]
    t = third[third["kind"] == "network"][[*_KEYS, "objective", "feasible"]]
    t = t.rename(columns={"objective": "objective_3", "feasible": "feasible_3"})
    out = dis.merge(t, on=_KEYS)
    f1 = out["objective"].where(out["feasible"].astype(bool))
    f2 = out["objective_2"].where(out["feasible_2"].astype(bool))
    f3 = out["objective_3"].where(out["feasible_3"].astype(bool))
    lower = np.fmin(f1, f2)
    higher = np.fmax(f1, f2)
    out["objective_3"] = f3
    out["lower"] = np.where(f1.isna() | f2.isna(), "one feasible", np.where(f1 < f2, "PSO", "DE"))
    lower_route = np.where(f2.isna() | (f1 < f2), "PSO", "DE")
    verdict = np.select(
        [
            f3.isna(),
            (f3 - lower).abs() <= CONFIRM_TOL,
            f3 < lower - CONFIRM_TOL,
            (f3 - higher).abs() <= CONFIRM_TOL,
            f3 < higher,
        ],
        [
            "infeasible",
            "confirms " + pd.Series(lower_route, index=out.index),
            "lower than both",
            "agrees with the higher",
            "between the two",
        ],
        default="above both",
    )
    out["verdict"] = verdict
    out["resolved"] = out["verdict"].str.startswith("confirms")
    return out.sort_values([*ranking.CELL_KEYS, "objective"]).reset_index(drop=True)


def third_route_table(
    frame: pd.DataFrame, other: pd.DataFrame, third: pd.DataFrame, label: str = "multistart"
) -> Table | None:
    """Per disagreement of PSO (``frame``) and DE (``other``): the third route's objective and verdict
    (:func:`third_verdicts`), with a note per cell on whether it is settled once the resolved ones count."""
    both = crosscheck_frame(frame, other)
    if both.empty:
        return None
    ver = third_verdicts(both, third)
    if ver.empty:
        return None
    # 7 significant digits: a confirmation is to 1e-4
    cols = [*columns("text", "cell", "network"), *columns("value", "f PSO", "f DE", f"f {label}", digits=7)]
    cols += columns("text", "lower of PSO / DE", "verdict")
    rows, notes = [], []
    nets = both[both["kind"] == "network"]
    for cell in ranking.cells(nets):
        sel = ranking.cell_rows(nets, cell)
        n_dis = int(_disagrees(sel).sum())
        v = ranking.cell_rows(ver, cell)
        if v.empty:
            continue
        for r in v.itertuples():
            rows.append(
                [cell.short, r.network, r.objective, r.objective_2, r.objective_3, r.lower, r.verdict]
            )
        n_res = int(v["resolved"].sum())
        left = n_dis - n_res
        state = "settled" if left <= 0.1 * len(sel) else "NOT settled"
        n_low = int((v["verdict"] == "lower than both").sum())
        notes.append(
            f"{cell.title}: {n_dis} disagreements of {len(sel)} networks, {n_res} resolved by the third "
            f"route, {left} left: {state} (at most 10 % may be left); the third route was lower than both "
            f"in {n_low} of the {len(v)} it ran"
        )
    notes += [
        f"{label} = a third route with no swarm and no population (suspbench.optimise.multistart: a "
        "scrambled Sobol design, then local searches from its best points), same objective and evaluator",
        f"confirms X = within {CONFIRM_TOL:g} of the lower of the two routes, which was route X's: that "
        "value then has two independent routes (resolved); 'lower than both' = a new optimum with one "
        "route; 'agrees with the higher', 'between the two', 'above both', 'infeasible': unresolved",
    ]
    return Table(f"Third route: {label} on the networks where PSO and DE disagree", cols, rows, notes)


def sibling_table(folder) -> Table | None:
    """The problems of the study in ``folder`` that its first pass left above a sibling's optimum
    (:func:`suspbench.study.first_pass_sibling_evidence`): per problem its cell and network, the best
    first-pass objective of its routes, its objective at the sibling's optimum, and its best objective
    after every round (which route and round). None for a study without siblings or with no such
    problem."""
    from suspbench.study import first_pass_sibling_evidence

    evidence, jobs, state = first_pass_sibling_evidence(folder)
    if not evidence:
        return None
    res = results.load_results(folder)
    frame = ranking.job_frame(res).set_index("job_id")
    cols = [
        *columns("text", "cell", "network"),
        *columns("value", "first pass: best f of the routes", "f at the sibling's optimum", digits=7),
        Column("sibling", "text"),
        Column("after the rechecks: best f", digits=7),
        Column("by (route, round)", "text"),
    ]
    rows = []
    for key, (f_sib, sib) in sorted(evidence.items()):
        mine = [j for j in jobs if j["problem"] == key and state.outcomes.get(j["job_id"])]
        feas = [(state.outcomes[j["job_id"]][0], j) for j in mine if state.outcomes[j["job_id"]][1]]
        first = [f for f, j in feas if int(j["stage"]["round"]) == 0]
        best_f, best_j = min(feas, key=lambda t: t[0]) if feas else (math.nan, None)
        row = frame.loc[mine[0]["job_id"]]
        cell = ranking.Cell(*(row[k] for k in ranking.CELL_KEYS))
        sib_job = next(j for j in jobs if j["problem"] == sib)
        sib_b = frame.loc[sib_job["job_id"], "b"]
        by = "-" if best_j is None else f"{best_j['stage']['route']}, {best_j['stage']['round']}"
        first_f = min(first) if first else math.nan
        rows.append([cell.short, str(row["network"]), first_f, f_sib, f"b = {sib_b:g} kg", best_f, by])
    notes = [
        "problems that differ only in the study's `routes.siblings` paths tune the same parameters: each "
        "problem's objective was evaluated at its siblings' best first-pass points (suspbench.study."
        "sibling_evidence); these problems were lower there by more than the routes' tolerance, although no "
        "pair of their routes disagreed, and were rerun as disagreements",
        "a value after the rechecks is a route's run, not the sibling's point",
    ]
    return Table(
        "Sibling evidence: problems rerun because the other inertance's optimum beat them", cols, rows, notes
    )

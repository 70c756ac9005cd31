"""Paper-shaped tables rendered from a results directory (loaded and grouped by :mod:`.results`).

- the parameter table (paper Table 2): optimised element values per network, in the paper's units;
- the metric tables (Tables 3/4 with ``rms``, Table 7 with ``p2p``): passive next to each network;
- the objective table: Eq. 13's value, feasibility and bounds per network;

each with the improvement against passive as the paper prints it: ``improvement % = -change_pct`` =
(passive - value) / passive x 100, positive = better. Several directories (or the paper's data) are shown
side by side with the difference against the first.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from suspbench.errors import ResultsError
from suspbench.physics.metrics import STATISTICS, UNITS, ZERO_TOL
from suspbench.report.ranking import align_networks, ranking_tables
from suspbench.report.results import (
    CASE_LABELS,
    Results,
    check_aggregate,
    check_case,
    describe_condition,
    element_order,
    job_groups,
    metric_long,
    objective_long,
    paper_metric_long,
    paper_parameter_long,
    paper_reference,
    parameter_long,
    select_condition,
)
from suspbench.report.tables import Column, Table, columns

TABLE_KINDS: tuple[str, ...] = ("parameters", "rms", "p2p", "objective", "ranking", "front")
#: Eq. 13 objectives differ from the passive 5 in the fourth decimal: show 7 significant digits.
OBJECTIVE_DIGITS = 7
#: The excitation of each statistic (random road: RMS; pulse: peak-to-peak) and its word in titles.
EXCITATION_OF: dict[str, str] = {v: k for k, v in STATISTICS.items()}
STAT_TITLES: dict[str, str] = {"rms": "RMS", "p2p": "Peak-to-peak"}
IMPROVEMENT_NOTE = (
    "impr. % = (passive - value) / passive x 100 = -change_pct: positive = better, as the paper prints its "
    "improvement"
)


# ----------------------------------------------------------------------------------------------- wide tables
def _seed_note(groups: pd.DataFrame, aggregate: str) -> str | None:
    n = groups.groupby("group").size()
    if n.max() <= 1:
        return None
    how = {
        "best": "the best seed's value (lowest objective, feasible first)",
        "mean": "the mean over seeds",
        "median": "the median over seeds",
    }[aggregate]
    count = f"{n.min()}" if n.min() == n.max() else f"{n.min()}-{n.max()}"
    return f"{how}; std (ddof=1)/min/max over the {count} seeds of each network"


def _failed_note(res: Results) -> str | None:
    f = res.failed
    if f.empty:
        return None
    shown = ", ".join(f"{r['job_id']} ({r.get('error') or 'failed'})" for _, r in f.head(5).iterrows())
    more = f" and {len(f) - 5} more" if len(f) > 5 else ""
    return f"{len(f)} failed job(s) not shown: {shown}{more}"


def _run_notes(res: Results, networks: list[str] | None, aggregate: str) -> list[str]:
    """The notes every table of one directory ends with: the seeds aggregated, the jobs that failed."""
    return [n for n in (_seed_note(job_groups(res, networks), aggregate), _failed_note(res)) if n]


@dataclass(frozen=True)
class Selection:
    """What a metric table shows (``suspbench compare``'s options).

    The condition: ``excitation`` and ``speed``, or a named ``condition``; the ``metrics``; the ``aggregate``
    over seeds (best, mean, median); the ``networks``; the ``case`` (optimised or configured values).
    """

    excitation: str | None = None
    speed: float | None = None
    condition: str | None = None
    metrics: list[str] | None = None
    aggregate: str = "best"
    networks: list[str] | None = None
    case: str = "optimised"


def metric_table(res: Results, statistic: str = "rms", **selection) -> Table:
    """Tables 3/4 (rms) or Table 7 (p2p): rows = metrics, passive next to each network.

    ``selection``: the keywords of :class:`Selection`.
    """
    sel = Selection(**selection)
    case, aggregate, networks = sel.case, sel.aggregate, sel.networks
    excitation = sel.excitation or EXCITATION_OF[statistic]
    check_case(res, case)
    cond = select_condition(res, statistic, excitation, sel.speed, sel.condition)
    long = metric_long(res, statistic, cond, sel.metrics, aggregate, networks, case)
    groups = list(dict.fromkeys(long["group"]))
    spread = long["n"].max() > 1
    # one passive column when every group has the same passive value (they should: passive is per condition)
    pas = long.pivot_table(index="metric", columns="group", values="passive", sort=False)
    shared = bool(np.all(np.isclose(pas.min(axis=1), pas.max(axis=1), rtol=1e-9, equal_nan=True)))
    cols = [Column("metric", "text"), Column("unit", "text")]
    if shared:
        cols.append(Column("passive"))
    for g in groups:
        if not shared:
            cols.append(Column(f"{g} passive"))
        cols.append(Column(g))
        if spread:
            cols += columns("value", f"{g} std", f"{g} min", f"{g} max")
        cols.append(Column(f"{g} impr. %", "pct"))
    rows = []
    for metric in dict.fromkeys(long["metric"]):
        sub = long[long["metric"] == metric].set_index("group")
        row: list = [metric, UNITS.get(metric, "")]
        if shared:
            row.append(float(sub["passive"].iloc[0]))
        for g in groups:
            r = sub.loc[g]
            if not shared:
                row.append(r["passive"])
            row.append(r["value"])
            if spread:
                row += [r["std"], r["min"], r["max"]]
            row.append(r["improvement_pct"])
        rows.append(row)
    first = res.metrics[res.metrics["condition"] == cond].iloc[0]
    ref = paper_reference(statistic, str(first["excitation"]), float(first["speed_mps"]))
    title = f"{STAT_TITLES[statistic]} on {describe_condition(res, cond)}; improvement % vs passive "
    title += "(positive = better)"
    notes = [IMPROVEMENT_NOTE, f"results: {res.path}", f"network values: {CASE_LABELS[case]} (case '{case}')"]
    if ref and _has_paper_network(res, networks):
        notes.append(f"paper counterpart: {ref}")
    notes += _feasibility_notes(res, networks)
    zero = long[long["passive"].abs() < ZERO_TOL].drop_duplicates("metric")
    if len(zero):
        notes.append(
            "numerically zero passive value, improvement not shown: "
            + ", ".join(f"{r.metric} ({r.passive:.2g})" for r in zero.itertuples())
        )
    if not shared:
        notes.append("passive values differ between groups (different roads), so each group shows its own")
    notes += _run_notes(res, networks, aggregate)
    return Table(title, cols, rows, notes)


def parameter_table(res: Results, aggregate: str = "best", networks: list[str] | None = None) -> Table:
    """Table 2: optimised element values per network (rows = elements), in mF, mH and Ω."""
    long = parameter_long(res, aggregate, networks)
    groups = list(dict.fromkeys(long["group"]))
    spread = long["n"].max() > 1
    cols = [Column("element", "text"), Column("unit", "text")]
    for g in groups:
        cols.append(Column(g))
        if spread:
            cols += columns("value", f"{g} std", f"{g} min", f"{g} max")
    rows = []
    for el in element_order(long["element"]):
        sub = long[long["element"] == el].set_index("group")
        row: list = [el, sub["unit"].iloc[0]]
        for g in groups:
            if g in sub.index:
                r = sub.loc[g]
                row.append(r["value"])
                if spread:
                    row += [r["std"], r["min"], r["max"]]
            else:
                row += [None] * (4 if spread else 1)
        rows.append(row)
    notes = [
        "element values in the paper's printed units (C in mF, L in mH, R in Ω; SI x 1e3 for mF and mH)",
        f"results: {res.path}",
    ]
    b = long.dropna(subset=["lower", "upper"]).drop_duplicates("element")
    if len(b):
        notes.append(
            "bounds: " + ", ".join(f"{r.element} [{r.lower:g}, {r.upper:g}] {r.unit}" for r in b.itertuples())
        )
    at = long[long["at_bound"].notna()] if "at_bound" in long else long.iloc[0:0]
    if len(at):
        notes.append(
            "at a bound (within 0.1 %): "
            + ", ".join(f"{r.group} {r.element} ({r.at_bound})" for r in at.itertuples())
        )
    obj = objective_long(res, aggregate, networks)
    for r in obj.itertuples():
        if r.degenerate:
            notes.append(f"{r.group}: degenerate optimum: {r.degenerate}")
    notes += _run_notes(res, networks, aggregate)
    return Table("Optimised element values per network (cf. paper Table 2)", cols, rows, notes)


def objective_table(res: Results, aggregate: str = "best", networks: list[str] | None = None) -> Table:
    """Eq. 13's objective per network with feasibility, evaluations and the optimiser's flags."""
    long = objective_long(res, aggregate, networks)
    spread = long["jobs"].max() > 1
    cols = [Column("network", "text"), Column("jobs", "int"), Column("best job", "text")]
    cols.append(Column("objective", digits=OBJECTIVE_DIGITS))
    if spread:
        cols += [Column("std"), *columns("value", "min", "max", digits=OBJECTIVE_DIGITS)]
    cols += [Column("feasible", "bool"), *columns("int", "evaluations", "restarts", "agree")]
    cols += [*columns("value", "restart spread", "wall s"), *columns("text", "degenerate", "at bounds")]
    rows = []
    for r in long.itertuples():
        row: list = [r.group, r.jobs, r.best_job, r.objective]
        if spread:
            row += [r.std, r.min, r.max]
        row += [r.feasible, r.evaluations, r.restarts, r.agreement, r.objective_spread, r.wall_s]
        row += [r.degenerate, r.at_bounds]
        rows.append(row)
    notes = [
        "objective = Eq. 13, the sum of five RMS ratios to passive (5 = passive; lower = better)",
        "restarts: independent optimiser runs of the best job; agree: how many ended within 1e-4 of the "
        "best; restart spread: worst minus best of them",
        f"results: {res.path}",
    ]
    notes += [f"{r.group}: {r.optimality}" for r in long.itertuples() if r.optimality]
    notes += _feasibility_notes(res, networks)
    notes += _run_notes(res, networks, aggregate)
    return Table("Optimisation objective per network", cols, rows, notes)


# ----------------------------------------------------------------------------------------------- side by side
def _with_passive(long: pd.DataFrame) -> pd.DataFrame:
    """Metric long form plus the passive values as their own 'passive' group."""
    pas = long.drop_duplicates("metric")[["metric", "unit", "passive"]].rename(columns={"passive": "value"})
    pas.insert(0, "group", "passive")
    return pd.concat([pas, long[["group", "metric", "unit", "value"]]], ignore_index=True)


def side_by_side(
    sources: list[tuple[str, pd.DataFrame]],
    keys: list[str],
    title: str,
    notes: list[str] | None = None,
    digits: int | None = None,
) -> Table:
    """Outer-join long frames on ``keys``: one value column per source, differences against the first."""
    sources, aligned = align_networks(sources)  # one different network per source: line them up
    notes = [*aligned, *(notes or [])]
    base_label = sources[0][0]
    merged: pd.DataFrame | None = None
    units: dict = {}
    for label, df in sources:
        d = df[[*keys, "value"]].rename(columns={"value": label})
        for k, u in zip(map(tuple, df[keys].to_numpy()), df["unit"], strict=True):
            units.setdefault(k, u)
        merged = d if merged is None else merged.merge(d, on=keys, how="outer", sort=False)
    assert merged is not None
    # outer merges sort their keys; restore the sources' order (first appearance of each key, key by key)
    allkeys = pd.concat([df[keys] for _, df in sources], ignore_index=True)
    for k in keys:
        rank = {v: i for i, v in enumerate(dict.fromkeys(allkeys[k]))}
        merged[f"_rank_{k}"] = merged[k].map(rank)
    merged = merged.sort_values([f"_rank_{k}" for k in keys], kind="stable")
    merged = merged.drop(columns=[f"_rank_{k}" for k in keys])
    cols = [Column(k, "text") for k in keys] + [Column("unit", "text"), Column(base_label, digits=digits)]
    for label, _ in sources[1:]:
        cols += [Column(label, digits=digits), Column(f"Δ {label}"), Column(f"Δ% {label}", "pct")]
    rows = []
    for vals in merged.to_numpy(dtype=object).tolist():
        key = tuple(vals[: len(keys)])
        base = vals[len(keys)]
        row: list = [*key, units.get(key, ""), base]
        for i in range(1, len(sources)):
            v = vals[len(keys) + i]
            d = v - base if _num(v) and _num(base) else math.nan
            dp = 100.0 * d / base if _num(d) and base not in (0, 0.0) else math.nan
            row += [v, d, dp]
        rows.append(row)
    diff_note = f"Δ = value - {base_label}; Δ% = Δ / {base_label} x 100 (signed; not an improvement)"
    return Table(title, cols, rows, [diff_note, *(notes or [])])


def _num(v) -> bool:
    return v is not None and isinstance(v, int | float | np.floating) and not math.isnan(float(v))


def _has_paper_network(res: Results, networks: list[str] | None) -> bool:
    """Whether any network shown is one of the paper's six (a user's own network has no counterpart)."""
    from suspbench.physics.library import NETWORKS

    shown = set(job_groups(res, networks)["network"])
    builtin = set(res.done.get("network_builtin", pd.Series(dtype=object)).dropna())
    return bool((shown | builtin) & set(NETWORKS))


def _feasibility_notes(res: Results, networks: list[str] | None) -> list[str]:
    """A warning naming every group whose best job is not feasible (it met no point of the constraints)."""
    g = job_groups(res, networks)
    bad = g[(g["rank"] == 0) & ~g["feasible"].astype(bool)]["group"].tolist()
    if not bad:
        return []
    return [
        "warning: NOT feasible (the optimiser found no point that meets every constraint; the values shown "
        "are its least infeasible point): " + ", ".join(bad)
    ]


def _constraints_of(res: Results) -> set[str]:
    out = set()
    for text in res.done.get("config_json", pd.Series(dtype=object)).dropna():
        out.add(str((json.loads(text).get("optimise") or {}).get("constraints")))
    return out


def _settings_notes(results: list[Results], labels: list[str]) -> list[str]:
    """A warning when the runs compared side by side optimised under different constraint settings."""
    per = {lab: _constraints_of(r) for lab, r in zip(labels, results, strict=True)}
    if len({frozenset(v) for v in per.values()}) <= 1:
        return []
    shown = "; ".join(f"{lab}: {', '.join(sorted(v)) or '-'}" for lab, v in per.items())
    return [f"warning: the runs compared optimised under different constraints ({shown})"]


def _source_labels(results: list[Results]) -> list[str]:
    names = [r.name for r in results]
    if len(set(names)) == len(names):
        return names
    return [str(r.path) for r in results]


def compare_tables(
    results: list[Results], kind: str = "rms", with_paper: bool = False, **selection
) -> list[Table]:
    """What ``suspbench compare`` prints: one dir -> paper-shaped; several (or --paper) -> side by side.

    ``selection``: the keywords of :class:`Selection`.
    """
    sel = Selection(**selection)
    aggregate, networks, case = sel.aggregate, sel.networks, sel.case
    if kind not in TABLE_KINDS:
        raise ResultsError("--table", kind, f"one of {', '.join(TABLE_KINDS)}")
    check_aggregate(aggregate)
    if sel.excitation is not None and sel.excitation not in STATISTICS:
        raise ResultsError("--excitation", sel.excitation, f"one of {', '.join(STATISTICS)}")
    if kind == "ranking":  # the structure search (report/ranking.py)
        return ranking_tables(results, networks)
    if kind == "front":  # two-objective fronts, one table per folder
        return [front_table(r) for r in results]
    if len(results) == 1 and not with_paper:
        r = results[0]
        if kind == "parameters":
            return [parameter_table(r, aggregate, networks)]
        if kind == "objective":
            return [objective_table(r, aggregate, networks)]
        return [metric_table(r, kind, **selection)]

    labels = _source_labels(results)
    notes = [f"{lab}: {r.path}" for lab, r in zip(labels, results, strict=True)]
    notes += _settings_notes(results, labels)
    for lab, r in zip(labels, results, strict=True):
        notes += [f"{lab}: {n}" for n in _feasibility_notes(r, networks)]
    sources: list[tuple[str, pd.DataFrame]] = []
    if kind == "parameters":
        sources += [
            (lab, parameter_long(r, aggregate, networks)) for lab, r in zip(labels, results, strict=True)
        ]
        if with_paper:
            ours = set().union(*(set(df["network"]) for _, df in sources))
            plong = paper_parameter_long()
            sources.insert(0, ("paper", plong[plong["network"].isin(ours)]))
            notes.append("paper: Table 2 as printed (mF and mH read literally)")
        return [
            side_by_side(sources, ["group", "element"], "Element values side by side (cf. Table 2)", notes)
        ]
    if kind == "objective":
        for lab, r in zip(labels, results, strict=True):
            o = objective_long(r, aggregate, networks)[["group", "objective"]]
            sources.append((lab, o.rename(columns={"objective": "value"}).assign(unit="")))
        if with_paper:
            notes.append("the paper prints no objective values")
        title = "Objective (Eq. 13) side by side"
        return [side_by_side(sources, ["group"], title, notes, digits=OBJECTIVE_DIGITS)]

    statistic = kind
    exc = sel.excitation or EXCITATION_OF[statistic]
    conds = [select_condition(r, statistic, exc, sel.speed, sel.condition) for r in results]
    for lab, r, c in zip(labels, results, conds, strict=True):
        check_case(r, case)
        sources.append(
            (lab, _with_passive(metric_long(r, statistic, c, sel.metrics, aggregate, networks, case)))
        )
        notes.append(f"{lab}: condition {describe_condition(r, c)}")
    if with_paper:
        first = results[0].metrics[results[0].metrics["condition"] == conds[0]].iloc[0]
        sp = float(first["speed_mps"])
        plong = paper_metric_long(statistic, exc, sp, sel.metrics)
        ours = set().union(*(set(df["group"]) for _, df in sources))
        plong = plong[plong["network"].isin(ours)]
        ref = paper_reference(statistic, exc, sp)
        if plong.empty:
            notes.append(f"the paper has no {statistic} table for {exc} at {sp:g} m/s")
        else:
            sources.insert(0, ("paper", _with_passive(plong)))
            notes.append(f"paper: {ref}, in SI units")
    notes.append(f"network values: {CASE_LABELS[case]} (case '{case}')")
    return [side_by_side(sources, ["group", "metric"], f"{STAT_TITLES[statistic]} side by side", notes)]


# ------------------------------------------------------------------------------------ two-objective fronts
#: The ``front`` table's columns (one row per epsilon point: the best run of each level).
FRONT_COLUMNS: tuple[str, ...] = (
    "structure",
    "road",
    "x_metric",
    "x_unit",
    "x",
    "y_metric",
    "y_unit",
    "y",
    "epsilon",
    "feasible",
    "round",
    "values",
    "job_id",
)


def structure_label(layout: str | None, network: str | None, tuned: set[str]) -> str:
    """A structure's name in front tables and plots: ``passive`` (the k || c strut), a positive-real
    family by its label, else the network (and its layout unless series); ``+ c_r`` when the rear damper
    is tuned with a network.

    >>> structure_label("passive", None, {"c"}), structure_label("series", "bridge_a", {"C1", "c"})
    ('passive', 'bridge_a + c_r')
    """
    if layout == "passive":
        return "passive"
    if layout and layout.startswith("positive_real"):
        return layout
    name = str(network or layout)
    if layout and layout != "series":
        name += f" ({layout})"
    return name + (" + c_r" if "c" in tuned else "")


def _road_label(road_class: Any, speed: float) -> str:
    cls = f"class {road_class}" if road_class is not None and road_class == road_class else "road"
    return f"{cls} at {speed:.4g} m/s ({speed * 3.6:.4g} km/h)"


def _front_jobs(res: Results) -> list[dict]:
    """Done jobs of a front (``optimise.front`` in their config): id, config's front spec, base."""
    from suspbench.frontstudy import base_key

    out = []
    for _, row in res.done.iterrows():
        try:
            config = json.loads(row["config_json"])
        except (TypeError, ValueError):
            continue
        front = (config.get("optimise") or {}).get("front")
        if not isinstance(front, dict) or not isinstance(front.get("point"), dict):
            continue
        out.append({"row": row, "config": config, "front": front, "base": base_key(config)})
    return out


def _job_labels(res: Results, jobs: list[dict]) -> dict[str, tuple[str, str]]:
    """job id -> (structure, road) of front jobs."""
    ids = [j["row"]["job_id"] for j in jobs]
    params = res.parameters[res.parameters["job_id"].isin(ids)]
    tuned = params.groupby("job_id")["element"].agg(set).to_dict()
    m = res.metrics[res.metrics["job_id"].isin(ids) & (res.metrics["case"] != "passive")]
    first = m.drop_duplicates("job_id").set_index("job_id")
    out = {}
    for j in jobs:
        row, jid = j["row"], j["row"]["job_id"]
        road = j["config"].get("road") or {}
        if jid in first.index:
            rc, sp = first.loc[jid, "road_class"], float(first.loc[jid, "speed_mps"])
        else:
            rc, sp = road.get("class"), float(road.get("speed") or math.nan)
        lay = row.get("layout")
        out[jid] = (structure_label(lay, row.get("network"), tuned.get(jid, set())), _road_label(rc, sp))
    return out


def front_points(res: Results) -> pd.DataFrame:
    """The epsilon points of every front in ``res``: the best run of each (base, level) (feasible first,
    then the lower y), with structure, road, the metrics, x and y (SI), epsilon, the values, and the
    ``base`` it belongs to. Sorted by structure, road, metrics and x."""
    jobs = [j for j in _front_jobs(res) if j["front"]["point"]["role"] == "point"]
    cols = [*FRONT_COLUMNS, "base", "family"]
    if not jobs:
        return pd.DataFrame(columns=cols)
    labels = _job_labels(res, jobs)
    ids = [j["row"]["job_id"] for j in jobs]
    m = res.metrics[
        res.metrics["job_id"].isin(ids)
        & (res.metrics["condition"] == "optimisation")
        & (res.metrics["case"] == "optimised")
    ]
    val = {(r.job_id, r.metric): r.value for r in m.itertuples()}
    p = res.parameters[res.parameters["job_id"].isin(ids)]
    values = {
        jid: "; ".join(f"{r.element}={r.value:.6g} {r.unit}" for r in g.itertuples())
        for jid, g in p.groupby("job_id", sort=False)
    }
    rows = []
    for j in jobs:
        row, f = j["row"], j["front"]
        jid = row["job_id"]
        structure, road = labels[jid]
        rows.append(
            {
                "structure": structure,
                "road": road,
                "x_metric": f["limit"],
                "x_unit": UNITS.get(f["limit"], "m/s^2"),
                "x": val.get((jid, f["limit"]), math.nan),
                "y_metric": f["minimise"],
                "y_unit": UNITS.get(f["minimise"], "m/s^2"),
                "y": val.get((jid, f["minimise"]), math.nan),
                "epsilon": float(f["point"]["epsilon"]),
                "feasible": bool(row["feasible"]),
                "round": int(f["point"].get("round") or 0),
                "values": values.get(jid, ""),
                "job_id": jid,
                "base": j["base"],
                "family": row.get("family"),
            }
        )
    df = pd.DataFrame(rows, columns=cols)
    df["_rank"] = list(zip(~df["feasible"], df["y"].fillna(math.inf), strict=True))
    df = df.sort_values("_rank", kind="stable").drop_duplicates(["base", "epsilon"]).drop(columns="_rank")
    return df.sort_values(["structure", "road", "x_metric", "y_metric", "x"], kind="stable").reset_index(
        drop=True
    )


def nsga_points(res: Results) -> pd.DataFrame:
    """The NSGA-II non-dominated sets of every front in ``res``: structure, road, the metrics, x, y (SI)
    and ``base``, one row per point."""
    from suspbench.optimise.front_job import NSGA_CONDITION

    every = _front_jobs(res)
    jobs = [j for j in every if j["front"]["point"]["role"] == "nsga2"]
    cols = ["structure", "road", "x_metric", "x", "y_metric", "y", "base", "job_id"]
    if not jobs:
        return pd.DataFrame(columns=cols)
    labels = _job_labels(res, every)
    # an NSGA-II job keeps no tuned values: its structure is named as its base's epsilon points are
    named = {j["base"]: labels[j["row"]["job_id"]] for j in every if j["front"]["point"]["role"] != "nsga2"}
    labels = {j["row"]["job_id"]: named.get(j["base"], labels[j["row"]["job_id"]]) for j in jobs}
    m = res.metrics[res.metrics["condition"] == NSGA_CONDITION]
    by_job = dict(tuple(m.groupby("job_id", sort=False)))
    frames = []
    for j in jobs:
        jid, f = j["row"]["job_id"], j["front"]
        if jid not in by_job:
            continue
        sub = by_job[jid].pivot_table(index="case", columns="metric", values="value")
        if sub.empty or f["limit"] not in sub or f["minimise"] not in sub:
            continue
        frames.append(
            pd.DataFrame(
                {
                    "structure": labels[jid][0],
                    "road": labels[jid][1],
                    "x_metric": f["limit"],
                    "x": sub[f["limit"]].astype(float).to_numpy(),
                    "y_metric": f["minimise"],
                    "y": sub[f["minimise"]].astype(float).to_numpy(),
                    "base": j["base"],
                    "job_id": jid,
                },
                columns=cols,
            )
        )
    if not frames:
        return pd.DataFrame(columns=cols)
    out = pd.concat(frames, ignore_index=True)
    return out.sort_values(["structure", "road", "x"], kind="stable").reset_index(drop=True)


def front_table(res: Results) -> Table:
    """``compare --table front``: one row per epsilon point of every front in ``res``."""
    df = front_points(res)
    if df.empty:
        raise ResultsError(str(res.path), "no front points", "the results of a config with optimise.front")
    kinds = {"feasible": "bool", "round": "int", "x": "value", "y": "value", "epsilon": "value"}
    columns = [
        Column(c, kinds.get(c, "text"), digits=7 if c in ("x", "y", "epsilon") else None)
        for c in FRONT_COLUMNS
    ]
    rows = [[r[c] for c in FRONT_COLUMNS] for _, r in df.iterrows()]
    notes = [
        "each row: min y subject to x <= epsilon (and the config's constraints), the best run of its level; "
        "x, y, epsilon: RMS in SI (x_unit, y_unit)"
    ]
    return Table("Two-objective fronts (epsilon-constraint points)", columns, rows, notes)

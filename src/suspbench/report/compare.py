"""Paper-shaped tables from a results directory (the Job result contract of docs/DESIGN.md).

A results directory ``results/<name>/`` holds ``jobs.parquet``, ``metrics.parquet``, ``parameters.parquet``
and ``history.parquet``. This module reads them and builds

- the parameter table (paper Table 2): optimised element values per network, in the paper's units;
- the metric tables (Tables 3/4 with ``rms``, Table 7 with ``p2p``): passive next to each network;
- the objective table: Eq. 13's value, feasibility and bounds per network;

each with the improvement against passive as the paper prints it: ``improvement % = -change_pct`` =
(passive - value) / passive x 100, positive = better.

Jobs are grouped by network (and by any swept path other than a seed). With several seeds per group the
value shown is the best seed's by objective (feasible first) unless ``aggregate`` is ``mean`` or ``median``;
the spread over seeds (std, min, max) gets its own columns. Several directories (or the paper's data) are
shown side by side with the difference against the first.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from suspbench.errors import UserError
from suspbench.physics.metrics import METRICS, PAPER_METRICS, STATISTICS, UNITS, change_pct
from suspbench.report import paper
from suspbench.report.tables import Column, Table

RESULT_FILES: tuple[str, ...] = ("jobs", "metrics", "parameters", "history")
REQUIRED: dict[str, tuple[str, ...]] = {
    "jobs": ("job_id", "status", "network"),
    "metrics": (
        "job_id",
        "case",
        "condition",
        "excitation",
        "speed_mps",
        "metric",
        "statistic",
        "unit",
        "value",
        "change_pct",
    ),
    "parameters": ("job_id", "element", "value", "unit"),
    "history": ("job_id", "iteration", "best_objective"),
}
OPTIONAL_FILES: tuple[str, ...] = ("parameters", "history")
TABLE_KINDS: tuple[str, ...] = ("parameters", "rms", "p2p", "objective")
AGGREGATES: tuple[str, ...] = ("best", "mean", "median")
IMPROVEMENT_NOTE = (
    "impr. % = (passive - value) / passive x 100 = -change_pct: positive = better, as the paper prints its "
    "improvement"
)
#: Display units of element values: the paper's Table 2 units.
DISPLAY_UNITS: dict[str, tuple[str, float]] = {
    "F": ("mF", 1e3),
    "H": ("mH", 1e3),
    "ohm": ("Ω", 1.0),
    "Ohm": ("Ω", 1.0),
    "Ω": ("Ω", 1.0),
}
#: The paper's condition per statistic: Tables 3/4 at 20 m/s random, Table 7 at 20 km/h pulse.
PAPER_DEFAULT_SPEED: dict[str, float] = {"rms": 20.0, "p2p": 20.0 / 3.6}
#: Non-passive cases of metrics.parquet: the optimised values, and the config's own values (Table 2).
CASES: tuple[str, ...] = ("optimised", "configured")
CASE_LABELS: dict[str, str] = {
    "optimised": "optimised values",
    "configured": "the config's values (e.g. Table 2)",
}
#: A passive value below this (SI) is numerically zero (e.g. roll on a pulse that is equal on both tracks).
ZERO_TOL = 1e-9


# ----------------------------------------------------------------------------------------------- loading
@dataclass
class Results:
    path: Path
    jobs: pd.DataFrame
    metrics: pd.DataFrame
    parameters: pd.DataFrame
    history: pd.DataFrame

    @property
    def name(self) -> str:
        return self.path.name

    @property
    def done(self) -> pd.DataFrame:
        return self.jobs[self.jobs["status"] == "done"]

    @property
    def failed(self) -> pd.DataFrame:
        return self.jobs[self.jobs["status"] != "done"]


def load_results(path: str | Path) -> Results:
    """Read the four tables of a results directory, checking the contract's columns."""
    path = Path(path)
    if not path.is_dir():
        raise UserError(
            str(path), "not a directory", "a results directory (results/<name>/ with jobs.parquet)"
        )
    frames: dict[str, pd.DataFrame] = {}
    for name in RESULT_FILES:
        f = path / f"{name}.parquet"
        if not f.exists():
            if name in OPTIONAL_FILES:
                frames[name] = pd.DataFrame({c: pd.Series(dtype=object) for c in REQUIRED[name]})
                continue
            raise UserError(str(f), "missing file", f"{name}.parquet of a results directory (docs/DESIGN.md)")
        try:
            df = pd.read_parquet(f)
        except Exception as err:  # pyarrow raises several types for corrupt files
            raise UserError(str(f), type(err).__name__, "a readable Parquet file") from err
        missing = [c for c in REQUIRED[name] if c not in df.columns]
        if missing:
            raise UserError(str(f), ",".join(missing), f"columns {', '.join(REQUIRED[name])}")
        frames[name] = df
    return Results(path=path, **frames)


def latest_results(root: str | Path = "results") -> Path:
    """The most recently written results directory under ``root`` (by the mtime of its jobs.parquet)."""
    root = Path(root)
    cands = [p for p in root.glob("*/jobs.parquet")] if root.is_dir() else []
    if not cands:
        raise UserError(
            str(root), "no results", "a results/<name>/jobs.parquet; run `suspbench optimise` first"
        )
    best = max(cands, key=lambda p: (p.stat().st_mtime_ns, str(p)))
    return best.parent


def parse_speed(text: str) -> float:
    """'20', '20 m/s', '72 km/h' -> m/s."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*(m/s|mps|km/h|kmh|kph)?\s*", text)
    if not m:
        raise UserError("--speed", text, "a speed such as 20, '20 m/s' or '72 km/h'")
    v = float(m.group(1))
    return v / 3.6 if (m.group(2) or "m/s") in ("km/h", "kmh", "kph") else v


def parse_list(items: list[str] | None) -> list[str]:
    """Repeated and/or comma-separated option values."""
    return [p.strip() for item in items or [] for p in item.split(",") if p.strip()]


def parse_metrics(items: list[str] | None) -> list[str]:
    names = parse_list(items)
    for n in names:
        if n not in METRICS:
            raise UserError("--metrics", n, f"a metric name, one of {', '.join(METRICS)}")
    return names or list(PAPER_METRICS)


# ----------------------------------------------------------------------------------------------- grouping
def swept_path(column: str) -> str | None:
    """The config path of a swept column of jobs.parquet (``sweep.<dotted.path>``), else None."""
    return column[len("sweep.") :] if column.startswith("sweep.") else None


def _variant_columns(done: pd.DataFrame) -> list[str]:
    """Swept columns, other than seeds, that vary between done jobs of the same network.

    A path zipped with the network (e.g. each network's starting ``suspension.values``) takes one value per
    network and is not a variant; a road class or speed swept across networks is.
    """
    cols = []
    net = done["network"].astype(str)
    for c in done.columns:
        path = swept_path(c)
        if path is None or path.split(".")[-1].endswith("seed") or path == "suspension.network":
            continue
        if len(done) and done[c].astype(str).groupby(net).nunique().max() > 1:
            cols.append(c)
    return cols


def job_groups(res: Results, networks: list[str] | None = None) -> pd.DataFrame:
    """One row per done job: job_id, group (label), network, seed, objective, feasible, rank (0 = best)."""
    done = res.done.copy()
    if done.empty:
        raise UserError(str(res.path / "jobs.parquet"), "no done jobs", "at least one job with status 'done'")
    if networks:
        unknown = [n for n in networks if n not in set(done["network"])]
        if unknown:
            raise UserError(
                "--networks",
                ",".join(unknown),
                f"networks in {res.path}: {', '.join(sorted(set(done['network'])))}",
            )
        done = done[done["network"].isin(networks)]
    variants = _variant_columns(done)

    def label(row: pd.Series) -> str:
        if not variants:
            return str(row["network"])
        return f"{row['network']} [" + ", ".join(f"{swept_path(c)}={row[c]}" for c in variants) + "]"

    out = pd.DataFrame(
        {
            "job_id": done["job_id"].astype(str),
            "group": done.apply(label, axis=1) if len(done) else pd.Series(dtype=str),
            "network": done["network"].astype(str),
            "seed": done["seed"] if "seed" in done else np.nan,
            "objective": pd.to_numeric(done["objective"], errors="coerce") if "objective" in done else np.nan,
            "feasible": done["feasible"].fillna(False).astype(bool) if "feasible" in done else True,
        }
    )
    # best first: feasible, then lowest objective (NaN last), then job id for determinism
    out["_obj"] = out["objective"].fillna(np.inf)
    out = out.sort_values(["group", "feasible", "_obj", "job_id"], ascending=[True, False, True, True])
    out["rank"] = out.groupby("group").cumcount()
    order = _group_order(out)
    out["_g"] = out["group"].map({g: i for i, g in enumerate(order)})
    return out.sort_values(["_g", "rank"]).drop(columns=["_obj", "_g"]).reset_index(drop=True)


def _group_order(groups: pd.DataFrame) -> list[str]:
    """Paper networks in the paper's order first, then others alphabetically."""
    rank = {n: i for i, n in enumerate(paper.PAPER_NETWORKS)}
    first = groups.drop_duplicates("group")
    keyed = sorted(
        zip(first["group"], first["network"], strict=True), key=lambda gn: (rank.get(gn[1], 99), gn[0])
    )
    return [g for g, _ in keyed]


def _agg(values: pd.Series, best_job: str, how: str) -> float:
    """Aggregate per-job values (indexed by job_id)."""
    v = values.dropna()
    if v.empty:
        return math.nan
    if how == "best":
        return float(values.get(best_job, math.nan))
    return float(v.mean() if how == "mean" else v.median())


def _spread(values: pd.Series) -> tuple[float, float, float]:
    v = values.dropna().astype(float)
    if v.empty:
        return math.nan, math.nan, math.nan
    std = float(v.std(ddof=1)) if len(v) > 1 else math.nan
    return std, float(v.min()), float(v.max())


# ----------------------------------------------------------------------------------------------- conditions
def conditions(res: Results) -> pd.DataFrame:
    """The evaluation conditions present: condition, excitation, statistic, road_class, speed_mps."""
    m = res.metrics
    cols = [c for c in ("condition", "excitation", "statistic", "road_class", "speed_mps") if c in m.columns]
    return m[cols].drop_duplicates().sort_values(cols[:3]).reset_index(drop=True)


#: Evaluate conditions whose name starts with this hold calibrated road settings (labelled as such).
CALIBRATION_PREFIX = "calibration"


def select_condition(
    res: Results,
    statistic: str,
    excitation: str | None = None,
    speed: float | None = None,
    condition: str | None = None,
) -> str:
    """The one condition a metric table is about; the paper's by default when there are several."""
    c = conditions(res)
    sel = c[c["statistic"] == statistic]
    if excitation:
        sel = sel[sel["excitation"] == excitation]
    if speed is not None:
        sel = sel[np.isclose(sel["speed_mps"].astype(float), speed, rtol=1e-6)]
    if condition:
        sel = sel[sel["condition"] == condition]
    names = list(dict.fromkeys(sel["condition"]))
    if len(names) > 1 and speed is None and condition is None:
        at = sel[np.isclose(sel["speed_mps"].astype(float), PAPER_DEFAULT_SPEED[statistic], rtol=1e-6)]
        names_at = list(dict.fromkeys(at["condition"]))
        names = names_at or names
    if len(names) > 1 and condition is None:
        # a calibrated evaluation (a condition named calibration*) is shown only when asked for
        uncal = [n for n in names if not n.startswith(CALIBRATION_PREFIX)]
        names = uncal or names
    if len(names) > 1:
        non_opt = [n for n in names if n != "optimisation"]
        if len(non_opt) == 1:
            names = non_opt
    if len(names) == 1:
        return names[0]
    avail = ", ".join(
        f"{r.condition} ({r.excitation} {r.statistic} {r.speed_mps:g} m/s)" for r in c.itertuples(index=False)
    )
    wanted = f"statistic {statistic}" + (f", excitation {excitation}" if excitation else "")
    wanted += f", speed {speed:g} m/s" if speed is not None else ""
    wanted += f", condition {condition}" if condition else ""
    if not names:
        raise UserError("--condition", wanted, f"a condition in {res.path}: {avail}")
    raise UserError(
        "--condition", f"{len(names)} conditions match ({', '.join(names)})", "one; choose with --condition"
    )


def describe_condition(res: Results, condition: str) -> str:
    m = res.metrics[res.metrics["condition"] == condition].iloc[0]
    speed = float(m["speed_mps"])
    road = f", class {m['road_class']}" if "road_class" in m and isinstance(m["road_class"], str) else ""
    return f"'{condition}': {m['excitation']}{road}, {speed:.4g} m/s ({speed * 3.6:.4g} km/h)"


def paper_reference(statistic: str, excitation: str, speed: float) -> str | None:
    """Which paper table has this condition."""
    if statistic == "rms" and excitation == "random" and math.isclose(speed, 20.0, rel_tol=1e-6):
        return "paper Tables 3/4 (simulation)"
    if math.isclose(speed, 20 / 3.6, rel_tol=1e-6):
        if statistic == "rms" and excitation == "random":
            return "paper Table 6 (road test)"
        if statistic == "p2p" and excitation == "pulse":
            return "paper Table 7 (road test)"
    return None


# ----------------------------------------------------------------------------------------------- long forms
LONG_METRIC_COLUMNS = (
    "group",
    "network",
    "metric",
    "unit",
    "passive",
    "value",
    "n",
    "std",
    "min",
    "max",
    "improvement_pct",
    "best_job",
)


def check_case(res: Results, case: str) -> str:
    if case not in CASES:
        raise UserError("--case", case, f"one of {', '.join(CASES)}")
    if case != "optimised" and not (res.metrics["case"] == case).any():
        raise UserError("--case", case, f"a case present in {res.path / 'metrics.parquet'}")
    return case


def metric_long(
    res: Results,
    statistic: str,
    condition: str,
    metrics: list[str] | None = None,
    aggregate: str = "best",
    networks: list[str] | None = None,
    case: str = "optimised",
) -> pd.DataFrame:
    """One row per (group, metric): passive, the group's value (over seeds), spread, improvement %.

    The improvement is NaN where the passive value is numerically zero (below :data:`ZERO_TOL`).
    """
    if aggregate not in AGGREGATES:
        raise UserError("--aggregate", aggregate, f"one of {', '.join(AGGREGATES)}")
    metrics = list(metrics or PAPER_METRICS)
    groups = job_groups(res, networks)
    m = res.metrics
    m = m[(m["statistic"] == statistic) & (m["condition"] == condition) & m["job_id"].isin(groups["job_id"])]
    rows = []
    for group, g in groups.groupby("group", sort=False):
        jobs = list(g["job_id"])
        best = jobs[0]
        sub = m[m["job_id"].isin(jobs)]
        opt = sub[sub["case"] == case].pivot_table(index="job_id", columns="metric", values="value")
        pas = sub[sub["case"] == "passive"].pivot_table(index="job_id", columns="metric", values="value")
        for metric in metrics:
            ov = opt[metric] if metric in opt else pd.Series(dtype=float)
            pv = pas[metric] if metric in pas else pd.Series(dtype=float)
            value = _agg(ov, best, aggregate)
            passive = float(pv.median()) if len(pv.dropna()) else math.nan
            std, lo, hi = _spread(ov)
            rows.append(
                {
                    "group": group,
                    "network": g["network"].iloc[0],
                    "metric": metric,
                    "unit": UNITS.get(metric, ""),
                    "passive": passive,
                    "value": value,
                    "n": int(ov.notna().sum()),
                    "std": std,
                    "min": lo,
                    "max": hi,
                    "improvement_pct": (
                        float(-change_pct(value, passive)) if abs(passive) >= ZERO_TOL else math.nan
                    ),
                    "best_job": best,
                }
            )
    return pd.DataFrame(rows, columns=list(LONG_METRIC_COLUMNS))


def display_unit(unit: str) -> tuple[str, float]:
    return DISPLAY_UNITS.get(unit, (unit, 1.0))


def parameter_long(res: Results, aggregate: str = "best", networks: list[str] | None = None) -> pd.DataFrame:
    """One row per (group, element): value in the paper's display unit, spread, bounds and at-bound flags."""
    if aggregate not in AGGREGATES:
        raise UserError("--aggregate", aggregate, f"one of {', '.join(AGGREGATES)}")
    groups = job_groups(res, networks)
    p = res.parameters[res.parameters["job_id"].isin(groups["job_id"])]
    if p.empty:
        raise UserError(str(res.path / "parameters.parquet"), "no parameters", "element values of done jobs")
    order = {e: i for i, e in enumerate(paper.ELEMENTS)}
    rows = []
    for group, g in groups.groupby("group", sort=False):
        jobs = list(g["job_id"])
        best = jobs[0]
        sub = p[p["job_id"].isin(jobs)]
        elements = sorted(dict.fromkeys(sub["element"]), key=lambda e: (order.get(e, 99), e))
        for el in elements:
            e = sub[sub["element"] == el].set_index("job_id")
            unit, f = display_unit(str(e["unit"].iloc[0]))
            vals = e["value"].astype(float) * f
            std, lo, hi = _spread(vals)
            best_row = e.loc[best] if best in e.index else e.iloc[0]
            rows.append(
                {
                    "group": group,
                    "network": g["network"].iloc[0],
                    "element": el,
                    "unit": unit,
                    "value": _agg(vals, best, aggregate),
                    "n": int(vals.notna().sum()),
                    "std": std,
                    "min": lo,
                    "max": hi,
                    "lower": float(best_row["lower"]) * f if "lower" in e else math.nan,
                    "upper": float(best_row["upper"]) * f if "upper" in e else math.nan,
                    "at_bound": best_row["at_bound"]
                    if "at_bound" in e and isinstance(best_row["at_bound"], str)
                    else None,
                    "best_job": best,
                }
            )
    return pd.DataFrame(rows)


def objective_long(res: Results, aggregate: str = "best", networks: list[str] | None = None) -> pd.DataFrame:
    groups = job_groups(res, networks)
    jobs = res.done.set_index(res.done["job_id"].astype(str))
    rows = []
    for group, g in groups.groupby("group", sort=False):
        ids = list(g["job_id"])
        best = jobs.loc[ids[0]]
        obj = g.set_index("job_id")["objective"]
        std, lo, hi = _spread(obj)
        rows.append(
            {
                "group": group,
                "network": g["network"].iloc[0],
                "jobs": len(ids),
                "best_job": ids[0],
                "seed": best.get("seed", None),
                "objective": _agg(obj, ids[0], aggregate),
                "std": std,
                "min": lo,
                "max": hi,
                "feasible": bool(best["feasible"])
                if "feasible" in best and pd.notna(best["feasible"])
                else None,
                "evaluations": best.get("evaluations", None),
                "wall_s": best.get("wall_s", None),
                "degenerate": best["degenerate"] if isinstance(best.get("degenerate"), str) else None,
                "at_bounds": best["at_bounds"]
                if isinstance(best.get("at_bounds"), str) and best["at_bounds"]
                else None,
            }
        )
    return pd.DataFrame(rows)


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


def metric_table(
    res: Results,
    statistic: str = "rms",
    excitation: str | None = None,
    speed: float | None = None,
    condition: str | None = None,
    metrics: list[str] | None = None,
    aggregate: str = "best",
    networks: list[str] | None = None,
    case: str = "optimised",
) -> Table:
    """Tables 3/4 (rms) or Table 7 (p2p): rows = metrics, passive next to each network."""
    excitation = excitation or {v: k for k, v in STATISTICS.items()}[statistic]
    check_case(res, case)
    cond = select_condition(res, statistic, excitation, speed, condition)
    long = metric_long(res, statistic, cond, metrics, aggregate, networks, case)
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
            cols += [Column(f"{g} std"), Column(f"{g} min"), Column(f"{g} max")]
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
    stat = {"rms": "RMS", "p2p": "Peak-to-peak"}[statistic]
    title = f"{stat} on {describe_condition(res, cond)}; improvement % vs passive (positive = better)"
    notes = [IMPROVEMENT_NOTE, f"results: {res.path}", f"network values: {CASE_LABELS[case]} (case '{case}')"]
    if ref:
        notes.append(f"paper counterpart: {ref}")
    zero = long[long["passive"].abs() < ZERO_TOL].drop_duplicates("metric")
    if len(zero):
        notes.append(
            "numerically zero passive value, improvement not shown: "
            + ", ".join(f"{r.metric} ({r.passive:.2g})" for r in zero.itertuples())
        )
    if not shared:
        notes.append("passive values differ between groups (different roads), so each group shows its own")
    for n in (_seed_note(job_groups(res, networks), aggregate), _failed_note(res)):
        if n:
            notes.append(n)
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
            cols += [Column(f"{g} std"), Column(f"{g} min"), Column(f"{g} max")]
    order = {e: i for i, e in enumerate(paper.ELEMENTS)}
    elements = sorted(dict.fromkeys(long["element"]), key=lambda e: (order.get(e, 99), e))
    rows = []
    for el in elements:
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
    for n in (_seed_note(job_groups(res, networks), aggregate), _failed_note(res)):
        if n:
            notes.append(n)
    return Table("Optimised element values per network (cf. paper Table 2)", cols, rows, notes)


def objective_table(res: Results, aggregate: str = "best", networks: list[str] | None = None) -> Table:
    """Eq. 13's objective per network with feasibility, evaluations and the optimiser's flags."""
    long = objective_long(res, aggregate, networks)
    spread = long["jobs"].max() > 1
    cols = [Column("network", "text"), Column("jobs", "int"), Column("best job", "text"), Column("objective")]
    if spread:
        cols += [Column("std"), Column("min"), Column("max")]
    cols += [
        Column("feasible", "bool"),
        Column("evaluations", "int"),
        Column("wall s"),
        Column("degenerate", "text"),
        Column("at bounds", "text"),
    ]
    rows = []
    for r in long.itertuples():
        row: list = [r.group, r.jobs, r.best_job, r.objective]
        if spread:
            row += [r.std, r.min, r.max]
        row += [r.feasible, r.evaluations, r.wall_s, r.degenerate, r.at_bounds]
        rows.append(row)
    notes = [
        "objective = Eq. 13, the sum of five RMS ratios to passive (5 = passive; lower = better)",
        f"results: {res.path}",
    ]
    for n in (_seed_note(job_groups(res, networks), aggregate), _failed_note(res)):
        if n:
            notes.append(n)
    return Table("Optimisation objective per network", cols, rows, notes)


# ------------------------------------------------------------------------------------- paper as a source
def paper_metric_long(
    statistic: str, excitation: str, speed: float, metrics: list[str] | None = None
) -> pd.DataFrame:
    """The paper's rows for a condition in the shape of :func:`metric_long` (SI units)."""
    metrics = list(metrics or PAPER_METRICS)
    df = paper.paper_rows_for(excitation, speed)
    df = df[(df["statistic"] == statistic) & df["metric"].isin(metrics)]
    df = df.drop_duplicates(["network", "metric"])  # passive is printed in Tables 3 and 4
    rows = []
    for (net, metric), r in df[df["network"] != "passive"].set_index(["network", "metric"]).iterrows():
        passive = float(df[(df["network"] == "passive") & (df["metric"] == metric)]["value_si"].iloc[0])
        rows.append(
            {
                "group": net,
                "network": net,
                "metric": metric,
                "unit": r["unit_si"],
                "passive": passive,
                "value": float(r["value_si"]),
                "n": 1,
                "std": math.nan,
                "min": math.nan,
                "max": math.nan,
                "improvement_pct": float(-change_pct(r["value_si"], passive)),
                "best_job": f"table {r['table']}",
            }
        )
    return pd.DataFrame(rows, columns=list(LONG_METRIC_COLUMNS))


def paper_parameter_long() -> pd.DataFrame:
    df = paper.paper_table(2)
    return pd.DataFrame(
        {
            "group": df["network"],
            "network": df["network"],
            "element": df["metric"],
            "unit": df["unit"],
            "value": df["value"],
        }
    )


# ----------------------------------------------------------------------------------------------- side by side
def _with_passive(long: pd.DataFrame) -> pd.DataFrame:
    """Metric long form plus the passive values as their own 'passive' group."""
    pas = long.drop_duplicates("metric")[["metric", "unit", "passive"]].rename(columns={"passive": "value"})
    pas.insert(0, "group", "passive")
    return pd.concat([pas, long[["group", "metric", "unit", "value"]]], ignore_index=True)


def side_by_side(
    sources: list[tuple[str, pd.DataFrame]], keys: list[str], title: str, notes: list[str] | None = None
) -> Table:
    """Outer-join long frames on ``keys``: one value column per source, differences against the first."""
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
    cols = [Column(k, "text") for k in keys] + [Column("unit", "text"), Column(base_label)]
    for label, _ in sources[1:]:
        cols += [Column(label), Column(f"Δ {label}"), Column(f"Δ% {label}", "pct")]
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


def _source_labels(results: list[Results]) -> list[str]:
    names = [r.name for r in results]
    if len(set(names)) == len(names):
        return names
    return [str(r.path) for r in results]


def compare_tables(
    results: list[Results],
    kind: str = "rms",
    excitation: str | None = None,
    speed: float | None = None,
    condition: str | None = None,
    metrics: list[str] | None = None,
    aggregate: str = "best",
    networks: list[str] | None = None,
    with_paper: bool = False,
    case: str = "optimised",
) -> list[Table]:
    """What ``suspbench compare`` prints: one dir -> paper-shaped; several (or --paper) -> side by side."""
    if kind not in TABLE_KINDS:
        raise UserError("--table", kind, f"one of {', '.join(TABLE_KINDS)}")
    if aggregate not in AGGREGATES:
        raise UserError("--aggregate", aggregate, f"one of {', '.join(AGGREGATES)}")
    if excitation is not None and excitation not in STATISTICS:
        raise UserError("--excitation", excitation, f"one of {', '.join(STATISTICS)}")
    if len(results) == 1 and not with_paper:
        r = results[0]
        if kind == "parameters":
            return [parameter_table(r, aggregate, networks)]
        if kind == "objective":
            return [objective_table(r, aggregate, networks)]
        return [metric_table(r, kind, excitation, speed, condition, metrics, aggregate, networks, case)]

    labels = _source_labels(results)
    notes = [f"{lab}: {r.path}" for lab, r in zip(labels, results, strict=True)]
    sources: list[tuple[str, pd.DataFrame]] = []
    if kind == "parameters":
        sources += [
            (lab, parameter_long(r, aggregate, networks)) for lab, r in zip(labels, results, strict=True)
        ]
        if with_paper:
            ours = set().union(*(set(df["network"]) for _, df in sources))
            plong = paper_parameter_long()
            sources.insert(0, ("paper", plong[plong["network"].isin(ours)]))
        if with_paper:
            notes.append("paper: Table 2 as printed (mF and mH read literally)")
        return [
            side_by_side(sources, ["group", "element"], "Element values side by side (cf. Table 2)", notes)
        ]
    if kind == "objective":
        for lab, r in zip(labels, results, strict=True):
            o = objective_long(r, aggregate, networks)[["group", "objective"]].rename(
                columns={"objective": "value"}
            )
            o["unit"] = ""
            sources.append((lab, o))
        if with_paper:
            notes.append("the paper prints no objective values")
        return [side_by_side(sources, ["group"], "Objective (Eq. 13) side by side", notes)]

    statistic = kind
    exc = excitation or {v: k for k, v in STATISTICS.items()}[statistic]
    conds = [select_condition(r, statistic, exc, speed, condition) for r in results]
    for lab, r, c in zip(labels, results, conds, strict=True):
        check_case(r, case)
        sources.append((lab, _with_passive(metric_long(r, statistic, c, metrics, aggregate, networks, case))))
        notes.append(f"{lab}: condition {describe_condition(r, c)}")
    if with_paper:
        first = results[0].metrics[results[0].metrics["condition"] == conds[0]].iloc[0]
        sp = float(first["speed_mps"])
        plong = paper_metric_long(statistic, exc, sp, metrics)
        ours = set().union(*(set(df["group"]) for _, df in sources))
        plong = plong[plong["network"].isin(ours)]
        ref = paper_reference(statistic, exc, sp)
        if plong.empty:
            notes.append(f"the paper has no {statistic} table for {exc} at {sp:g} m/s")
        else:
            sources.insert(0, ("paper", _with_passive(plong)))
            notes.append(f"paper: {ref}, in SI units")
    notes.append(f"network values: {CASE_LABELS[case]} (case '{case}')")
    stat = {"rms": "RMS", "p2p": "Peak-to-peak"}[statistic]
    return [side_by_side(sources, ["group", "metric"], f"{stat} side by side", notes)]

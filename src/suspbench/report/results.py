"""Results directories as data: loading, grouping jobs, conditions, and long forms of their tables.

A results directory ``results/<name>/`` holds ``jobs.parquet``, ``metrics.parquet``, ``parameters.parquet``
and ``history.parquet`` (the Job result contract, :data:`suspbench.runner.store.SCHEMA`), and, where the
jobs ran, ``provenance.parquet`` (wall times, start and end, git commit, environment; not committed). This
module reads them (:func:`load_results`) and turns them into long data frames for the renderers: jobs
grouped by network and swept path (:func:`job_groups`), and one row per (group, metric), (group, element)
or group with the value over seeds, its spread and the improvement against passive as the paper prints
it, ``improvement % = -change_pct``, positive = better (:func:`metric_long`, :func:`parameter_long`,
:func:`objective_long`; the paper's own tables in the same shape: :func:`paper_metric_long`).
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np
import pandas as pd
import pyarrow as pa

from suspbench import paper
from suspbench.errors import ResultsError
from suspbench.physics.metrics import PAPER_METRICS, UNITS, change_pct
from suspbench.runner.store import LAST_POINTER, PROVENANCE_TABLE, SCHEMA, TABLES, read_provenance
from suspbench.runner.store import record_last as record_last  # the pointer optimise writes
from suspbench.study import study_roles as study_roles

RESULT_FILES: tuple[str, ...] = TABLES
#: Columns each table must have: the schema's contract columns (:attr:`store.Column.required`).
REQUIRED: dict[str, tuple[str, ...]] = {t: tuple(c.name for c in SCHEMA[t] if c.required) for t in TABLES}
OPTIONAL_FILES: tuple[str, ...] = ("parameters", "history")
AGGREGATES: tuple[str, ...] = ("best", "mean", "median")
#: Display units of element values: the paper's Table 2 units.
DISPLAY_UNITS: dict[str, tuple[str, float]] = {
    "F": ("mF", 1e3),
    "H": ("mH", 1e3),
    "ohm": ("Ω", 1.0),
    "Ohm": ("Ω", 1.0),
    "Ω": ("Ω", 1.0),
}
#: Non-passive cases of metrics.parquet: the optimised values, and the config's own values (Table 2).
CASES: tuple[str, ...] = ("optimised", "configured")
CASE_LABELS: dict[str, str] = {
    "optimised": "optimised values",
    "configured": "the config's values (e.g. Table 2)",
}


# ----------------------------------------------------------------------------------------------- loading
@dataclass
class Results:
    path: Path
    jobs: pd.DataFrame
    metrics: pd.DataFrame
    parameters: pd.DataFrame
    history: pd.DataFrame
    #: the route of a study's folder these jobs are (``<folder>::<route>``), else None
    route: str | None = None

    @property
    def name(self) -> str:
        return self.path.name + (f"{ROUTE_SEP}{self.route}" if self.route else "")

    @property
    def done(self) -> pd.DataFrame:
        return self.jobs[self.jobs["status"] == "done"]

    @property
    def failed(self) -> pd.DataFrame:
        return self.jobs[self.jobs["status"] != "done"]


#: ``<folder>::<route>`` names the jobs of one route of a study's folder (:func:`route_path`).
ROUTE_SEP = "::"


def route_path(folder: str | Path, route: str) -> str:
    """The name of one route's jobs in a study's folder, for :func:`load_results`."""
    return f"{folder}{ROUTE_SEP}{route}"


def load_results(path: str | Path) -> Results:
    """Read the four tables of a results directory, checking the contract's columns.

    ``<folder>::<route>`` (:func:`route_path`) reads only the jobs of that route of a study's folder.
    """
    folder, sep, route = str(path).rpartition(ROUTE_SEP)
    if sep:
        res = load_results(folder)
        if "route" not in res.jobs.columns or not (res.jobs["route"] == route).any():
            raise ResultsError(str(path), route, "a route of the study in that folder (study.json)")
        out = filter_jobs(res, res.jobs.loc[res.jobs["route"] == route, "job_id"].tolist())
        out.route = route
        return out
    path = Path(path)
    if not path.is_dir():
        raise ResultsError(
            str(path), "not a directory", "a results directory (results/<name>/ with jobs.parquet)"
        )
    frames: dict[str, pd.DataFrame] = {}
    for name in RESULT_FILES:
        f = path / f"{name}.parquet"
        if not f.exists():
            if name in OPTIONAL_FILES:
                frames[name] = pd.DataFrame({c: pd.Series(dtype=object) for c in REQUIRED[name]})
                continue
            raise ResultsError(
                str(f), "missing file", f"{name}.parquet of a results directory (docs/DESIGN.md)"
            )
        try:
            df = pd.read_parquet(f)
        except Exception as err:  # pyarrow raises several types for corrupt files
            raise ResultsError(str(f), type(err).__name__, "a readable Parquet file") from err
        missing = [c for c in REQUIRED[name] if c not in df.columns]
        if missing:
            raise ResultsError(str(f), ",".join(missing), f"columns {', '.join(REQUIRED[name])}")
        frames[name] = df
    frames["jobs"] = with_provenance(frames["jobs"], path)
    return Results(path=path, **frames)


def with_provenance(jobs: pd.DataFrame, path: str | Path) -> pd.DataFrame:
    """``jobs`` with the volatile columns (wall time, start and end, git commit, environment) joined in
    from ``provenance.parquet`` of ``path`` by ``job_id``.

    Tables written before these columns moved out of ``jobs.parquet`` keep their own values where
    ``provenance.parquet`` has none; without either (a fresh clone: ``provenance.parquet`` is not
    committed) the columns are there, all null, so that readers need not check for them.
    """
    jobs = jobs.copy()
    table = read_provenance(path)
    prov = None
    if table is not None and len(table) and "job_id" in jobs.columns:
        prov = table.to_pandas().drop_duplicates("job_id", keep="last").set_index("job_id")
    for c in SCHEMA[PROVENANCE_TABLE]:
        if c.name == "job_id":
            continue
        if prov is not None and c.name in prov.columns:
            joined = jobs["job_id"].map(prov[c.name])
            jobs[c.name] = joined.combine_first(jobs[c.name]) if c.name in jobs.columns else joined
        elif c.name not in jobs.columns:  # the dtype a column of nulls of this type is read with
            jobs[c.name] = pa.nulls(len(jobs), c.field().type).to_pandas().set_axis(jobs.index)
    return jobs


def filter_jobs(res: Results, job_ids: set[str] | Sequence[str]) -> Results:
    """``res`` with only the jobs ``job_ids`` (and their rows of the other tables)."""
    ids = set(job_ids)

    def keep(df: pd.DataFrame) -> pd.DataFrame:
        if "job_id" not in df.columns or df.empty:
            return df
        return df[df["job_id"].isin(ids)].reset_index(drop=True)

    return Results(
        res.path, keep(res.jobs), keep(res.metrics), keep(res.parameters), keep(res.history), res.route
    )


@dataclass(frozen=True)
class StudySources:
    """Where each route of a study's folder is read from (:func:`study_sources`)."""

    folder: Path
    primary: str
    check: str | None = None  #: the first check route
    referee: str | None = None


def study_sources(folder: str | Path) -> StudySources:
    """The primary route, first check route and referee of a study's folder, as :func:`load_results` paths;
    a folder of plain runs is its own primary."""
    folder = Path(folder)
    roles = study_roles(folder)
    if roles is None:
        return StudySources(folder, str(folder))
    return StudySources(
        folder,
        route_path(folder, str(roles["primary"])),
        next((route_path(folder, str(c)) for c in roles.get("checks") or ()), None),  # type: ignore[union-attr]
        route_path(folder, str(roles["referee"])) if roles.get("referee") else None,
    )


def load_view(path: str | Path) -> tuple[Results, str | None]:
    """What a table of ``path`` shows: a study's folder (``study.json``) shows its primary route, with a
    note naming the others (``<folder>::<route>`` reads one); any other path is :func:`load_results`."""
    roles = None if ROUTE_SEP in str(path) else study_roles(path)
    if roles is None:
        return load_results(path), None
    others = [*(roles.get("checks") or []), *([roles["referee"]] if roles.get("referee") else [])]
    note = f"{path} is a study: showing its primary route {roles['primary']}" + (
        f"; the others: {', '.join(route_path(path, str(r)) for r in others)}" if others else ""
    )
    return load_results(route_path(path, str(roles["primary"]))), note


def bound_folders(root: str | Path) -> list[Path]:
    """The results folders under ``root`` that hold positive-real bound jobs, by name (the studies the
    search and reproduction reports read their bound from). A front study's folder (its jobs carry
    ``optimise.front``) holds constrained optima of other metrics, not bounds of the objective."""
    import pyarrow.parquet as pq

    out = []
    for d in sorted(p for p in Path(root).iterdir() if p.is_dir()) if Path(root).is_dir() else []:
        f = d / "jobs.parquet"
        if not f.is_file():
            continue
        try:
            if any(n.startswith("sweep.optimise.front.") for n in pq.read_schema(f).names):
                continue
            fam = pd.read_parquet(f, columns=["family"])["family"]
        except Exception:  # noqa: BLE001 - not a results folder of this schema: not a bound
            continue
        if fam.isin(["positive_real", "positive_real_strut"]).any():
            out.append(d)
    return out


#: The folder under the results root that is read when ``optimise`` has recorded none.
PAPER_FOLDER = "paper"


def default_results(root: str | Path = "results") -> tuple[Path, str]:
    """The results folder read when none is named, and why: the folder ``optimise`` last wrote under
    ``root`` (named in ``root/.last``), else the paper's results ``root/paper``."""
    root = Path(root)
    pointer = root / LAST_POINTER
    with contextlib.suppress(OSError, UnicodeDecodeError):
        name = pointer.read_text(encoding="utf-8").strip()
        if name and "/" not in name and name not in (".", "..") and (root / name / "jobs.parquet").is_file():
            return root / name, f"the folder last written by `suspbench optimise` (recorded in {pointer})"
    paper_dir = root / PAPER_FOLDER
    if (paper_dir / "jobs.parquet").is_file():
        return paper_dir, "the paper's results (no other folder recorded by `suspbench optimise`)"
    raise ResultsError(
        str(root),
        "no results",
        f"a folder recorded in {pointer} by `suspbench optimise`, or {paper_dir}/jobs.parquet; "
        "run `suspbench optimise` first or name a results folder",
    )


# ----------------------------------------------------------------------------------------------- grouping
def _versions(j: pd.DataFrame, col: str) -> list[str]:
    return sorted({str(v) for v in j[col].dropna()}) if col in j.columns else []


def run_provenance_lines(res: Results, label: str) -> list[str]:
    """What differs between two runs of the same jobs, as plain lines: the git commits the jobs ran
    from and when the last one finished (from ``provenance.parquet``); empty if unknown."""
    j = res.jobs
    lines = []
    commits = _versions(j, "git_commit")
    if commits:
        lines.append(f"{label}: git commit: {', '.join(commits)}")
    if "finished" in j.columns and j["finished"].notna().any():
        lines.append(f"{label}: last job finished: {pd.to_datetime(j['finished']).max().isoformat()}")
    return lines


def provenance_lines(res: Results, label: str, detail: str = "", echo: TextIO | None = None) -> list[str]:
    """Markdown bullets for a report's header: the jobs (``detail`` appended to the first line) and the
    versions of suspbench and its physics the jobs ran with.

    Nothing that changes when the same jobs run again (commits, times) goes into the report, so that a
    regenerated report is the same file; :func:`run_provenance_lines` are written to ``echo`` (stderr by
    default) instead, and the per-job values stay in the results folder's ``provenance.parquet``.
    """
    j = res.jobs
    lines = [
        f"- results: `{label}`: {len(j)} job(s), {int((j['status'] == 'done').sum())} done, "
        f"{int((j['status'] != 'done').sum())} failed{detail}"
    ]
    for col, name in (("suspbench_version", "suspbench"), ("physics_version", "physics version")):
        vals = _versions(j, col)
        if vals:
            lines.append(f"- {name}: {', '.join(vals)}")
    lines.append(
        f"- commit, platform and timing of each job: `{PROVENANCE_TABLE}.parquet` in the results folder "
        "(written by the run, not committed)"
    )
    volatile = run_provenance_lines(res, label)
    if volatile:
        print("\n".join(volatile), file=sys.stderr if echo is None else echo)
    return lines


def swept_path(column: str) -> str | None:
    """The config path of a swept column of jobs.parquet (``sweep.<dotted.path>``), else None."""
    return column[len("sweep.") :] if column.startswith("sweep.") else None


def is_seed(path: str) -> bool:
    """Whether a config path is a seed (``optimise.seed``, ``road.seed`` ...): several seeds of one
    network are runs of the same problem."""
    return path.split(".")[-1].endswith("seed")


@functools.cache
def swept_units() -> dict[str, str]:
    """SI unit of each quantity field of the config by dotted path (``road.speed`` -> ``m/s``)."""
    from suspbench.config.schema import Config

    schema = Config.model_json_schema(mode="validation")
    defs = schema.get("$defs", {})
    out: dict[str, str] = {}

    def walk(node: dict, prefix: str, depth: int) -> None:
        if "$ref" in node:
            node = defs.get(node["$ref"].rsplit("/", 1)[-1], {})
        for key, sub in node.get("properties", {}).items():
            path = f"{prefix}{key}"
            m = re.search(r"an SI number \(([^)]+)\)", str(sub.get("description", "")))
            if m:
                out[path] = m.group(1)
            elif depth < 3:
                for alt in [sub, *sub.get("anyOf", [])]:
                    walk(alt, f"{path}.", depth + 1)

    walk(schema, "", 0)
    return out


def swept_text(path: str, value: object) -> str:
    """``road.speed=20 m/s``: a swept value (SI) with its unit, for labels."""
    unit = swept_units().get(path, "")
    shown = f"{value:.6g}" if isinstance(value, float) else str(value)
    return f"{path}={shown}" + (f" {unit}" if unit and unit != "1" else "")


def _flat_config(text: object) -> dict[str, str]:
    """A job's resolved config (``config_json``) as dotted path -> JSON text of the leaf value."""
    try:
        cfg = json.loads(text) if isinstance(text, str) else None
    except ValueError:
        cfg = None
    out: dict[str, str] = {}

    def walk(node: object, prefix: str) -> None:
        if isinstance(node, dict) and node:
            for k, v in node.items():
                walk(v, f"{prefix}.{k}" if prefix else str(k))
        elif prefix:
            out[prefix] = json.dumps(node, sort_keys=True)

    walk(cfg, "")
    return out


def _add_config_variants(done: pd.DataFrame) -> pd.DataFrame:
    """``done`` plus a ``sweep.<path>`` column for each config field, other than seeds and the name, that
    differs between done jobs of the same network without being swept: jobs run into one directory with
    other ``--set`` values stay apart in the tables instead of passing for seeds of one network. Only when
    no swept column tells such jobs apart already (a sweep labels its own jobs)."""
    if "config_json" not in done or done.empty or _variant_columns(done):
        return done
    flat = [_flat_config(t) for t in done["config_json"]]
    nets = done["network"].astype(str).tolist()
    swept = {swept_path(c) for c in done.columns if swept_path(c)}
    seen: dict[tuple[str, str], set[str | None]] = {}
    for net, f in zip(nets, flat, strict=True):
        for path, value in f.items():
            seen.setdefault((net, path), set()).add(value)
    count = pd.Series(nets).value_counts().to_dict()
    for net, f in zip(nets, flat, strict=True):  # a field missing from some jobs differs too
        for path in {p for (n, p) in seen if n == net} - set(f):
            seen[(net, path)].add(None)
    paths = dict.fromkeys(sorted(p for (n, p), vals in seen.items() if count[n] > 1 and len(vals) > 1))
    done = done.copy()
    for path in paths:
        if path in swept or path == "name" or is_seed(path):
            continue
        if any(path.startswith(f"{s}.") for s in swept):
            continue
        values = [json.loads(f[path]) if path in f else None for f in flat]
        done[f"sweep.{path}"] = [v if isinstance(v, str | int | float) else json.dumps(v) for v in values]
    return done


def _variant_columns(done: pd.DataFrame) -> list[str]:
    """Swept columns, other than seeds, that vary between done jobs of the same network.

    A path zipped with the network (e.g. each network's starting ``suspension.values``) takes one value per
    network and is not a variant; a road class or speed swept across networks is.
    """
    cols = []
    net = done["network"].astype(str)
    for c in done.columns:
        path = swept_path(c)
        if path is None or is_seed(path) or path == "suspension.network":
            continue
        if len(done) and done[c].astype(str).groupby(net).nunique().max() > 1:
            cols.append(c)
    return cols


def done_jobs(res: Results) -> pd.DataFrame:
    """A copy of the done jobs of ``res``; an error when there are none."""
    if res.done.empty:
        raise ResultsError(
            str(res.path / "jobs.parquet"), "no done jobs", "at least one job with status 'done'"
        )
    return res.done.copy()


def job_groups(res: Results, networks: list[str] | None = None) -> pd.DataFrame:
    """One row per done job: job_id, group (label), network, seed, objective, feasible, rank (0 = best)."""
    done = done_jobs(res)
    if networks:
        unknown = [n for n in networks if n not in set(done["network"])]
        if unknown:
            raise ResultsError(
                "--networks",
                ",".join(unknown),
                f"networks in {res.path}: {', '.join(sorted(set(done['network'])))}",
            )
        done = done[done["network"].isin(networks)]
    done = _add_config_variants(done)
    variants = _variant_columns(done)

    def label(row: pd.Series) -> str:
        if not variants:
            return str(row["network"])
        return f"{row['network']} [" + ", ".join(swept_text(swept_path(c), row[c]) for c in variants) + "]"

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


def _over_seeds(values: pd.Series, best_job: str, how: str) -> dict[str, float]:
    """Per-job values (indexed by job_id) over the seeds: ``value`` (the best job's, the mean or the
    median), their count ``n`` and spread (``std`` with ddof=1, ``min``, ``max``)."""
    v = values.dropna().astype(float)
    value = (
        float(values.get(best_job, math.nan))
        if how == "best"
        else float(v.mean() if how == "mean" else v.median())
    )
    return {
        "value": value if len(v) else math.nan,
        "n": len(v),
        "std": float(v.std(ddof=1)) if len(v) > 1 else math.nan,
        "min": float(v.min()) if len(v) else math.nan,
        "max": float(v.max()) if len(v) else math.nan,
    }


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
        at = sel[np.isclose(sel["speed_mps"].astype(float), paper.DEFAULT_SPEED[statistic], rtol=1e-6)]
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
    if not names:  # name the flag that selected nothing
        flag = "--condition" if condition else "--speed" if speed is not None else "--excitation"
        raise ResultsError(flag, wanted, f"a condition in {res.path}: {avail}")
    raise ResultsError(
        "--condition", f"{len(names)} conditions match ({', '.join(names)})", "one; choose with --condition"
    )


def describe_condition(res: Results, condition: str) -> str:
    m = res.metrics[res.metrics["condition"] == condition].iloc[0]
    speed = float(m["speed_mps"])
    road = f", class {m['road_class']}" if "road_class" in m and isinstance(m["road_class"], str) else ""
    return f"'{condition}': {m['excitation']}{road}, {speed:.4g} m/s ({speed * 3.6:.4g} km/h)"


def paper_reference(statistic: str, excitation: str, speed: float) -> str | None:
    """Which paper table has this condition, e.g. ``paper Tables 3/4 (simulation)`` (from the paper data)."""
    df = paper.paper_rows_for(excitation, speed)
    df = df[df["statistic"] == statistic]
    if df.empty:
        return None
    tables = sorted(set(df["table"]))
    source = str(df["source"].iloc[0]).replace("_", " ")
    return f"paper Table{'s' if len(tables) > 1 else ''} {'/'.join(map(str, tables))} ({source})"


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


def check_aggregate(aggregate: str) -> None:
    if aggregate not in AGGREGATES:
        raise ResultsError("--aggregate", aggregate, f"one of {', '.join(AGGREGATES)}")


def check_case(res: Results, case: str) -> str:
    if case not in CASES:
        raise ResultsError("--case", case, f"one of {', '.join(CASES)}")
    if case != "optimised" and not (res.metrics["case"] == case).any():
        raise ResultsError("--case", case, f"a case present in {res.path / 'metrics.parquet'}")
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

    The improvement is NaN where the passive value is numerically zero (``physics.metrics.ZERO_TOL``).
    """
    check_aggregate(aggregate)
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
            passive = float(pv.median()) if len(pv.dropna()) else math.nan
            stats = _over_seeds(ov, best, aggregate)
            rows.append(
                _metric_row(group, g["network"].iloc[0], metric, UNITS.get(metric, ""), passive, stats, best)
            )
    return pd.DataFrame(rows, columns=list(LONG_METRIC_COLUMNS))


def _metric_row(
    group: str, network: str, metric: str, unit: str, passive: float, stats: dict, job: str
) -> dict:
    """A row of :data:`LONG_METRIC_COLUMNS`: the value and spread ``stats`` (:func:`_over_seeds`) and
    the improvement on ``passive`` as the paper prints it."""
    impr = float(-change_pct(stats["value"], passive))
    keys = {"group": group, "network": network, "metric": metric, "unit": unit, "passive": passive}
    return {**keys, **stats, "improvement_pct": impr, "best_job": job}


def element_order(elements) -> list[str]:
    """The distinct ``elements`` in the paper's order (Table 2's), others after them by name."""
    order = {e: i for i, e in enumerate(paper.ELEMENTS)}
    return sorted(dict.fromkeys(elements), key=lambda e: (order.get(e, 99), e))


def display_unit(unit: str) -> tuple[str, float]:
    return DISPLAY_UNITS.get(unit, (unit, 1.0))


def parameter_long(res: Results, aggregate: str = "best", networks: list[str] | None = None) -> pd.DataFrame:
    """One row per (group, element): value in the paper's display unit, spread, bounds and at-bound flags."""
    check_aggregate(aggregate)
    groups = job_groups(res, networks)
    p = res.parameters[res.parameters["job_id"].isin(groups["job_id"])]
    if p.empty:
        raise ResultsError(
            str(res.path / "parameters.parquet"), "no parameters", "element values of done jobs"
        )
    rows = []
    for group, g in groups.groupby("group", sort=False):
        jobs = list(g["job_id"])
        best = jobs[0]
        sub = p[p["job_id"].isin(jobs)]
        for el in element_order(sub["element"]):
            e = sub[sub["element"] == el].set_index("job_id")
            unit, f = display_unit(str(e["unit"].iloc[0]))
            vals = e["value"].astype(float) * f
            best_row = e.loc[best] if best in e.index else e.iloc[0]
            rows.append(
                {
                    "group": group,
                    "network": g["network"].iloc[0],
                    "element": el,
                    "unit": unit,
                    **_over_seeds(vals, best, aggregate),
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
        stats = _over_seeds(g.set_index("job_id")["objective"], ids[0], aggregate)
        text = {k: v if isinstance(v := best.get(k), str) else None for k in ("optimality", "degenerate")}
        rows.append(
            {
                "group": group,
                "network": g["network"].iloc[0],
                "jobs": len(ids),
                "best_job": ids[0],
                "seed": best.get("seed"),
                "objective": stats["value"],
                **{k: stats[k] for k in ("std", "min", "max")},
                "feasible": bool(best["feasible"]) if pd.notna(best.get("feasible")) else None,
                **{k: best.get(k) for k in ("evaluations", "restarts", "agreement", "objective_spread")},
                "optimality": text["optimality"],
                "wall_s": best.get("wall_s"),
                "degenerate": text["degenerate"],
                "at_bounds": v if isinstance(v := best.get("at_bounds"), str) and v else None,
            }
        )
    return pd.DataFrame(rows)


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
        stats = {"value": float(r["value_si"]), "n": 1, **dict.fromkeys(("std", "min", "max"), math.nan)}
        rows.append(_metric_row(net, net, metric, r["unit_si"], passive, stats, f"table {r['table']}"))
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

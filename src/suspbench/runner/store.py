"""Results on disk: one JSON part per finished job, assembled into typed Parquet tables.

Layout of a results directory ``results/<name>/``::

    parts/<job_id>.json    one per finished job (done or failed), written atomically
    jobs.parquet           one row per job: sweep columns, status, results, versions, resolved config
    metrics.parquet        long form: one row per (job, case, condition, metric, statistic)
    parameters.parquet     one row per (job, optimised element)
    history.parquet        one row per (job, optimiser iteration)
    provenance.parquet     one row per job: what changes on every run (wall time, start and end, git
                           commit, library versions, platform), keyed by job_id
    run.json               provenance and summary of the last run that computed something
    runs.jsonl             one JSON line per run (the history; a re-run that only skips is recorded here)

The four tables ``jobs``/``metrics``/``parameters``/``history`` (:data:`TABLES`) are a deterministic
function of the jobs: running the same jobs again writes them byte for byte the same. Everything that
differs between two runs of the same jobs (:data:`VOLATILE_COLUMNS`) is kept out of them, in
``provenance.parquet``, ``run.json`` and ``runs.jsonl`` (not meant to be committed next to the tables).

Integrity: every file is written to a temporary file in the same directory, flushed, fsync'ed and then
``os.replace``'d over its final name, so a reader (or a re-run after SIGKILL) sees either the old file, the
complete new one, or nothing. Temporary files (``.*.tmp``) are never read as results; a part that does not
parse is ignored with a :class:`PartWarning` (and its job is simply run again).

The table schema (types and units) is :data:`SCHEMA`; :func:`schema_markdown` renders it for docs/results.md.
Units are also stored in each Parquet field's metadata (``{"unit": ..., "description": ...}``).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import functools
import json
import numbers
import os
import re
import tempfile
import warnings
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import pyarrow as pa
import pyarrow.parquet as pq

from suspbench.runner.provenance import JOB_KEYS as PROVENANCE_KEYS
from suspbench.runner.provenance import VOLATILE_KEYS as VOLATILE_PROVENANCE_KEYS

#: Bumped when the layout of a part file changes; parts of another format are ignored (and re-run).
PART_FORMAT = 1
#: Stored in each table's schema metadata.
SCHEMA_VERSION = "1"

#: The tables that are a deterministic function of the jobs (the same bytes on every run).
TABLES: tuple[str, ...] = ("jobs", "metrics", "parameters", "history")
#: The table of what differs between runs of the same jobs (timing, commit, environment).
PROVENANCE_TABLE = "provenance"
#: Every table written by :func:`assemble`.
ALL_TABLES: tuple[str, ...] = (*TABLES, PROVENANCE_TABLE)

# Unit conventions used in SCHEMA.
DIMENSIONLESS = "1"  #: a dimensionless number (ratio, fraction, count of iterations)
NO_UNIT = "-"  #: not a quantity: identifiers, labels, free text, flags
UTC = "UTC"  #: a timestamp (microseconds, UTC)
UNIT_COLUMN = "see column 'unit' (SI)"  #: the value's unit is given per row in the ``unit`` column
SWEEP_UNIT = "SI (resolved config value)"  #: a swept config field: its resolved value, SI if a quantity

TIMESTAMP = "timestamp[us, UTC]"
_ARROW_TYPES: dict[str, pa.DataType] = {
    "string": pa.string(),
    "float64": pa.float64(),
    "int64": pa.int64(),
    "bool": pa.bool_(),
    TIMESTAMP: pa.timestamp("us", tz="UTC"),
}

#: Columns that depend on when and how fast a job ran (in ``provenance.parquet``).
TIMING_COLUMNS: tuple[str, ...] = ("wall_s", "started", "finished")


class PartWarning(UserWarning):
    """A part file in ``parts/`` could not be read and is ignored (its job will be run again)."""


@dataclass(frozen=True)
class Column:
    name: str
    type: str  #: one of "string", "float64", "int64", "bool", "timestamp[us, UTC]"
    unit: str
    description: str
    #: Part of the Job result contract: readers (the report) may rely on it. Other columns may be absent
    #: from results written by an older version and must be read as optional.
    required: bool = False

    def field(self) -> pa.Field:
        return pa.field(
            self.name,
            _ARROW_TYPES[self.type],
            nullable=True,
            metadata={"unit": self.unit, "description": self.description},
        )


def _cols(*specs: tuple) -> tuple[Column, ...]:
    return tuple(Column(*s) for s in specs)


#: Columns of ``jobs.parquet`` that come from the job function's ``result["job"]``.
_JOB_RESULT_COLUMNS = _cols(
    ("status", "string", NO_UNIT, "'done' or 'failed'", True),
    ("error", "string", NO_UNIT, "one-line error ('ExceptionType: message') if failed, else null"),
    ("wall_s", "float64", "s", "wall-clock time of the job"),
    ("seed", "int64", NO_UNIT, "random seed of the optimiser"),
    ("method", "string", NO_UNIT, "optimisation method"),
    (
        "network",
        "string",
        NO_UNIT,
        "network label: built-in name, given name, structure id, inline-<hash> or "
        "positive_real[_strut]_deg<n> (a PR family); null: passive car",
        True,
    ),
    ("layout", "string", NO_UNIT, "rear strut layout (positive_real_deg<n>: the strut-level PR family)"),
    (
        "network_id",
        "string",
        NO_UNIT,
        "canonical structure id of the network (physics.structures), else null",
    ),
    ("network_netlist", "string", NO_UNIT, "canonical netlist of the network (R1.., L1.., C1..; port a b)"),
    ("network_class", "string", NO_UNIT, "'series-parallel' or 'bridge' (not series-parallel reducible)"),
    ("network_degree", "int64", DIMENSIONLESS, "reduced degree of the network's impedance Z(s)"),
    ("network_builtin", "string", NO_UNIT, "the built-in network (bridge_a ... sp_f) it is, else null"),
    (
        "family",
        "string",
        NO_UNIT,
        "'netlist', 'positive_real' (network admittance tuned) or 'positive_real_strut' (strut admittance)",
    ),
    ("pr_degree", "int64", DIMENSIONLESS, "McMillan degree bound n of a positive_real family, else null"),
    (
        "positive_real",
        "string",
        NO_UNIT,
        "positive_real family only, JSON: the optimal admittance {num, den, unit} (highest power first; "
        "S for a network, N*s/m for a strut), its mechanical equivalent K*Y_e, the PR checks, realisation",
    ),
    ("objective", "float64", DIMENSIONLESS, "best objective value (Eq. 13/15, dimensionless)"),
    ("feasible", "bool", NO_UNIT, "whether the best solution satisfies the constraints"),
    ("evaluations", "int64", DIMENSIONLESS, "number of objective evaluations (all restarts and polishes)"),
    ("restarts", "int64", DIMENSIONLESS, "independent optimiser runs (optimise.restarts); the best is kept"),
    ("objective_spread", "float64", DIMENSIONLESS, "worst minus best final objective over the restarts"),
    ("agreement", "int64", DIMENSIONLESS, "restarts whose final objective is within 1e-4 of the best"),
    ("optimality", "string", NO_UNIT, "one-line verdict from the restarts (agree within ... / disagree)"),
    ("degenerate", "string", NO_UNIT, "why the optimised network is degenerate, else null"),
    ("at_bounds", "string", NO_UNIT, "comma-separated elements whose optimum lies at a bound"),
    ("started", TIMESTAMP, UTC, "job start time"),
    ("finished", TIMESTAMP, UTC, "job end time"),
)

_PROVENANCE_COLUMNS = _cols(
    ("suspbench_version", "string", NO_UNIT, "suspbench package version that ran the job"),
    ("physics_version", "string", NO_UNIT, "suspbench.PHYSICS_VERSION (part of the job id)"),
    ("git_commit", "string", NO_UNIT, "git commit of the suspbench checkout, null if not a checkout"),
    ("numpy_version", "string", NO_UNIT, "numpy version on the worker"),
    ("scipy_version", "string", NO_UNIT, "scipy version on the worker"),
    ("python_version", "string", NO_UNIT, "Python version on the worker"),
    ("platform", "string", NO_UNIT, "platform.platform() of the worker"),
)
assert tuple(c.name for c in _PROVENANCE_COLUMNS) == PROVENANCE_KEYS

#: Columns that differ between two runs of the same job: they go to ``provenance.parquet``, keyed by
#: ``job_id``, not to ``jobs.parquet`` (the versions of suspbench and its physics stay there).
VOLATILE_COLUMNS: tuple[str, ...] = (*TIMING_COLUMNS, *VOLATILE_PROVENANCE_KEYS)
_STABLE_PROVENANCE = tuple(c for c in _PROVENANCE_COLUMNS if c.name not in VOLATILE_COLUMNS)
_STABLE_JOB_COLUMNS = tuple(c for c in _JOB_RESULT_COLUMNS if c.name not in VOLATILE_COLUMNS)
_VOLATILE = {c.name: c for c in (*_JOB_RESULT_COLUMNS, *_PROVENANCE_COLUMNS) if c.name in VOLATILE_COLUMNS}

_JOB_ID = Column("job_id", "string", NO_UNIT, "stable hash of the resolved config and physics version", True)

#: The documented schema of every table: name -> columns in order. ``jobs`` additionally has one column
#: ``sweep.<dotted.path>`` per swept config field, right after ``job_id`` (typed bool/int64/float64/string
#: from the swept values; string if they are of mixed types), with unit :data:`SWEEP_UNIT`.
#: Where a job stands in a study that declares its own verification (config ``routes``).
STAGE_COLUMNS = _cols(
    ("route", "string", NO_UNIT, "the study's route (optimiser) the job belongs to; null outside a study"),
    (
        "round",
        "int64",
        DIMENSIONLESS,
        "0: first pass; 1, 2, ...: rerun rounds of the problems its routes disagree on; null outside a study",
    ),
)

SCHEMA: dict[str, tuple[Column, ...]] = {
    "jobs": (
        _JOB_ID,
        *STAGE_COLUMNS,
        *_STABLE_JOB_COLUMNS,
        *_STABLE_PROVENANCE,
        Column("config_json", "string", NO_UNIT, "the fully resolved config of the job, as JSON"),
    ),
    "metrics": _cols(
        ("job_id", "string", NO_UNIT, "job id (see jobs.parquet)", True),
        ("case", "string", NO_UNIT, "'passive', 'optimised' or 'configured' (the config's own values)", True),
        ("condition", "string", NO_UNIT, "evaluation condition, e.g. 'optimisation', 'random_20mps'", True),
        ("excitation", "string", NO_UNIT, "'random' or 'pulse'", True),
        ("road_class", "string", NO_UNIT, "ISO 8608 road class (A-H), null if none (pulse)"),
        ("speed_mps", "float64", "m/s", "vehicle speed", True),
        ("metric", "string", NO_UNIT, "output name (suspbench.physics.metrics.METRICS)", True),
        ("statistic", "string", NO_UNIT, "'rms' (random road) or 'p2p' (pulse)", True),
        ("unit", "string", NO_UNIT, "SI unit of value (m/s^2, rad/s^2, m, N)", True),
        ("value", "float64", UNIT_COLUMN, "the statistic of the metric", True),
        ("change_pct", "float64", "%", "(optimised - passive) / passive * 100; negative = reduction", True),
    ),
    "parameters": _cols(
        ("job_id", "string", NO_UNIT, "job id (see jobs.parquet)", True),
        ("element", "string", NO_UNIT, "network element name, e.g. 'C1'", True),
        ("value", "float64", UNIT_COLUMN, "optimised element value", True),
        ("unit", "string", NO_UNIT, "SI unit of value, lower and upper (ohm, H, F, ...)", True),
        ("lower", "float64", UNIT_COLUMN, "lower search bound"),
        ("upper", "float64", UNIT_COLUMN, "upper search bound"),
        ("at_bound", "string", NO_UNIT, "'lower' or 'upper' if the value lies at a bound, else null"),
    ),
    "history": _cols(
        ("job_id", "string", NO_UNIT, "job id (see jobs.parquet)", True),
        ("iteration", "int64", DIMENSIONLESS, "row index over the job: restarts and polishes run on", True),
        ("restart", "int64", DIMENSIONLESS, "which restart (0-based) the row belongs to"),
        ("stage", "string", NO_UNIT, "'swarm' (PSO iteration / DE generation) or 'polish'"),
        ("evaluations", "int64", DIMENSIONLESS, "objective evaluations so far, all restarts"),
        (
            "best_objective",
            "float64",
            DIMENSIONLESS,
            "best feasible objective so far (null before one)",
            True,
        ),
        ("best_violation", "float64", DIMENSIONLESS, "violation of the best point so far (0 = feasible)"),
        ("mean_objective", "float64", DIMENSIONLESS, "mean objective of the batch (swarm or polish)"),
        ("feasible_fraction", "float64", DIMENSIONLESS, "fraction of the batch with zero violation"),
    ),
    PROVENANCE_TABLE: (
        Column("job_id", "string", NO_UNIT, "job id (see jobs.parquet)", True),
        *(_VOLATILE[name] for name in VOLATILE_COLUMNS),
    ),
}

#: Row lists of a job result: result key -> table.
_ROW_TABLES = ("metrics", "parameters", "history")


# --------------------------------------------------------------------------------------------- paths


def parts_dir(out_dir: str | os.PathLike[str]) -> Path:
    return Path(out_dir) / "parts"


_JOB_ID_RE = re.compile(r"[A-Za-z0-9_][A-Za-z0-9._-]*")


def check_job_id(job_id: object) -> str:
    """A job id must be usable as a file name: letters, digits, ``._-``, not starting with a dot."""
    if not isinstance(job_id, str) or not _JOB_ID_RE.fullmatch(job_id) or len(job_id) > 200:
        raise ValueError(f"job_id: got {job_id!r}, expected letters, digits, '._-' (not starting with '.')")
    return job_id


def part_path(out_dir: str | os.PathLike[str], job_id: str) -> Path:
    return parts_dir(out_dir) / f"{check_job_id(job_id)}.json"


# ------------------------------------------------------------------------------------- atomic writes


@functools.cache
def _file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError, AttributeError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str]) -> Iterator[IO[bytes]]:
    """Open ``path`` for binary writing, atomically.

    Writes go to ``.<name>.<random>.tmp`` in the same directory, which is flushed, fsync'ed and renamed over
    ``path`` when the block exits normally; on an exception the temporary file is removed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with contextlib.suppress(OSError, AttributeError):
            os.fchmod(fd, _file_mode())  # mkstemp makes 0600; results are meant to be shared
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(path.parent)


def unwritable_reason(directory: str | os.PathLike[str]) -> str | None:
    """Why files cannot be written in ``directory`` (created if missing), or None if they can.

    Probes by creating (and removing) a temporary file in ``directory``, or in its nearest existing
    ancestor if it does not exist yet, so it also catches a read-only file system and a file in the way.
    """
    d = Path(directory)
    probe = d
    while not probe.exists() and probe.parent != probe:
        probe = probe.parent
    if not probe.is_dir():
        return f"{probe} is a file, not a directory"
    try:
        fd, tmp = tempfile.mkstemp(dir=probe, prefix=".suspbench-probe.", suffix=".tmp")
    except OSError as err:
        return f"{probe} is not writable ({err.strerror})"
    os.close(fd)
    os.unlink(tmp)
    return None


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    with atomic_open(path) as fh:
        fh.write(data)


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> None:
    atomic_write_bytes(path, (json.dumps(obj, indent=1, sort_keys=False) + "\n").encode())


# ------------------------------------------------------------------------------- result normalisation


def _to_datetime(value: Any) -> _dt.datetime:
    if isinstance(value, _dt.datetime):
        dt = value
    elif isinstance(value, str):
        dt = _dt.datetime.fromisoformat(value)
    elif isinstance(value, numbers.Real) and not isinstance(value, bool):
        return _dt.datetime.fromtimestamp(float(value), _dt.UTC)
    else:
        raise TypeError(type(value).__name__)
    if dt.tzinfo is None:  # naive times are taken as UTC
        dt = dt.replace(tzinfo=_dt.UTC)
    return dt.astimezone(_dt.UTC)


def iso_utc(value: Any) -> str:
    """A timestamp (aware/naive datetime, ISO string or epoch seconds) as ISO 8601 UTC, microseconds."""
    return _to_datetime(value).isoformat(timespec="microseconds")


def _coerce(value: Any, type_: str, where: str) -> Any:
    """Coerce ``value`` to the JSON-able form of a column type; raises ValueError naming ``where``."""
    if value is None:
        return None
    ok = True
    if type_ == "float64":
        ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
        result = float(value) if ok else None
    elif type_ == "int64":
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            ok = False
        elif isinstance(value, numbers.Integral):
            result = int(value)
        else:
            ok = float(value).is_integer()
            result = int(value) if ok else None
        if ok and not -(2**63) <= result < 2**63:
            ok = False
    elif type_ == "bool":
        t = type(value)
        ok = isinstance(value, bool) or (t.__module__ == "numpy" and t.__name__ in ("bool", "bool_"))
        result = bool(value) if ok else None
    elif type_ == "string":
        if isinstance(value, str):
            result = value
        elif isinstance(value, list | tuple) and all(isinstance(v, str) for v in value):
            result = ",".join(value)
        else:
            ok = False
    elif type_ == TIMESTAMP:
        try:
            result = iso_utc(value)
        except (TypeError, ValueError, OverflowError, OSError):
            ok = False
    else:  # pragma: no cover - SCHEMA is static
        raise AssertionError(type_)
    if not ok:
        shown = repr(value)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        raise ValueError(f"{where}: got {shown}, expected {type_}")
    return result


def one_line(text: str, limit: int = 2000) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def error_message(exc: BaseException) -> str:
    """The one-line error stored for a failed job: ``ExceptionType: message``."""
    msg = one_line(str(exc))
    return f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__


_RESULT_JOB_COLUMNS = {c.name: c for c in _JOB_RESULT_COLUMNS}


def normalise_result(job: Mapping[str, Any], result: Any) -> dict[str, Any]:
    """Check a job function's return value against the job result contract and coerce its values.

    Returns ``{"job": {...}, "metrics": [...], "parameters": [...], "history": [...]}`` with plain JSON-able
    values of the column types (timestamps as ISO UTC strings). Keys the schema does not know are kept (they
    stay in the part file) but do not reach the tables. Raises ValueError if the result does not fit.
    """
    if not isinstance(result, Mapping):
        raise ValueError(f"result: got {type(result).__name__}, expected a dict")
    head = result.get("job", {})
    if not isinstance(head, Mapping):
        raise ValueError(f"result.job: got {type(head).__name__}, expected a dict")
    job_id = job["job_id"]
    if head.get("job_id", job_id) != job_id:
        raise ValueError(f"result.job.job_id: got {head.get('job_id')!r}, expected {job_id!r}")
    out_head: dict[str, Any] = dict(head)
    out_head["job_id"] = job_id
    for name, col in _RESULT_JOB_COLUMNS.items():
        out_head[name] = _coerce(head.get(name), col.type, f"result.job.{name}")
    out_head["status"] = out_head["status"] or "done"
    if out_head["status"] not in ("done", "failed"):
        raise ValueError(f"result.job.status: got {out_head['status']!r}, expected 'done' or 'failed'")
    if out_head["error"] is not None:
        out_head["error"] = one_line(out_head["error"])
    out: dict[str, Any] = {"job": out_head}
    for table in _ROW_TABLES:
        rows = result.get(table) or []
        if not isinstance(rows, list | tuple):
            raise ValueError(f"result.{table}: got {type(rows).__name__}, expected a list of dicts")
        columns = [c for c in SCHEMA[table] if c.name != "job_id"]
        out_rows = []
        for i, row in enumerate(rows):
            if not isinstance(row, Mapping):
                raise ValueError(f"result.{table}[{i}]: got {type(row).__name__}, expected a dict")
            new = dict(row)
            new.pop("job_id", None)
            for col in columns:
                new[col.name] = _coerce(row.get(col.name), col.type, f"result.{table}[{i}].{col.name}")
            out_rows.append(new)
        out[table] = out_rows
    return out


def failed_result(job: Mapping[str, Any], error: str) -> dict[str, Any]:
    """The result recorded for a job whose function raised (or whose worker died)."""
    head = {c.name: None for c in _JOB_RESULT_COLUMNS}
    head.update(job_id=job["job_id"], status="failed", error=one_line(error))
    return {"job": head, "metrics": [], "parameters": [], "history": []}


def job_stage(job: Mapping[str, Any]) -> dict[str, Any]:
    """A job's place in a study: ``{"route": str | None, "round": int | None}``."""
    stage = job.get("stage") or {}
    return {"route": stage.get("route"), "round": stage.get("round")}


def make_part(job: Mapping[str, Any], result: Mapping[str, Any]) -> dict[str, Any]:
    """The JSON document stored in ``parts/<job_id>.json``: the job, its normalised result, provenance."""
    return {
        "format": PART_FORMAT,
        "job_id": job["job_id"],
        "swept": dict(job.get("swept") or {}),
        "stage": job_stage(job),
        "config": job.get("config"),
        "provenance": dict(result.get("provenance") or {}),
        "job": result["job"],
        "metrics": result.get("metrics", []),
        "parameters": result.get("parameters", []),
        "history": result.get("history", []),
        "traceback": result.get("traceback"),
    }


# ------------------------------------------------------------------------------------- parts on disk


def write_part(out_dir: str | os.PathLike[str], part: Mapping[str, Any]) -> Path:
    """Write one part atomically; returns its path. An existing part of the same job is replaced."""
    path = part_path(out_dir, part["job_id"])
    text = json.dumps(part, indent=1, sort_keys=False, allow_nan=True)
    atomic_write_bytes(path, (text + "\n").encode())
    return path


def read_part(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """One complete, valid part, else ``None`` with a :class:`PartWarning`."""
    path = Path(path)
    try:
        part = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(part, dict):
            raise ValueError("not a JSON object")
        if part.get("format") != PART_FORMAT:
            raise ValueError(f"format {part.get('format')!r}, expected {PART_FORMAT}")
        if part.get("job_id") != path.stem:
            raise ValueError(f"job_id {part.get('job_id')!r} does not match the file name")
        head = part.get("job")
        if not isinstance(head, dict) or head.get("status") not in ("done", "failed"):
            raise ValueError("no job status")
        for table in _ROW_TABLES:
            if not isinstance(part.get(table), list):
                raise ValueError(f"no {table} list")
    except (OSError, UnicodeDecodeError, ValueError) as err:
        warnings.warn(
            f"ignoring unreadable part {path}: {one_line(str(err), 200)}", PartWarning, stacklevel=2
        )
        return None
    return part


def iter_part_paths(out_dir: str | os.PathLike[str]) -> list[Path]:
    """Final part files only (``<job_id>.json``); temporary ``.*.tmp`` files are never listed."""
    d = parts_dir(out_dir)
    if not d.is_dir():
        return []
    return sorted(p for p in d.glob("*.json") if not p.name.startswith(".") and p.is_file())


def load_parts(out_dir: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """All readable parts, by job id."""
    parts = {}
    for path in iter_part_paths(out_dir):
        part = read_part(path)
        if part is not None:
            parts[part["job_id"]] = part
    return parts


def done_ids(out_dir: str | os.PathLike[str]) -> set[str]:
    """Ids of jobs with a complete part of status ``done`` (failed jobs are run again on a re-run)."""
    return {jid for jid, part in load_parts(out_dir).items() if part["job"]["status"] == "done"}


# -------------------------------------------------------------------------------------------- tables


def _natural(value: Any) -> tuple:
    """Sort key: None first, then numbers, then strings in natural order ('R2' < 'R10')."""
    if value is None:
        return (0,)
    if isinstance(value, bool | int | float):
        return (1, float(value))
    if isinstance(value, _dt.datetime):
        return (1, value.timestamp())
    parts = re.split(r"(\d+)", str(value))
    return (2, tuple((0, int(p), p) if p.isdigit() else (1, p) for p in parts if p))


@functools.cache
def _metric_rank() -> dict[str, int]:
    try:
        from suspbench.physics.metrics import METRICS
    except Exception:  # pragma: no cover - the physics package ships with suspbench
        return {}
    return {m: i for i, m in enumerate(METRICS)}


def _metrics_key(row: Mapping[str, Any]) -> tuple:
    rank = _metric_rank().get(row.get("metric"), len(_metric_rank()))
    keys = ("condition", "case", "excitation", "road_class", "speed_mps")
    return (
        *(_natural(row.get(k)) for k in keys),
        rank,
        _natural(row.get("metric")),
        _natural(row.get("statistic")),
    )


_ROW_KEYS = {
    "metrics": _metrics_key,
    "parameters": lambda r: (_natural(r.get("element")),),
    "history": lambda r: (_natural(r.get("iteration")),),
}


def _sweep_type(values: Iterable[Any]) -> str:
    vals = [v for v in values if v is not None]
    if not vals:
        return "string"
    if all(isinstance(v, bool) for v in vals):
        return "bool"
    if all(isinstance(v, int) and not isinstance(v, bool) and -(2**63) <= v < 2**63 for v in vals):
        return "int64"
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in vals):
        return "float64"
    return "string"


def _sweep_value(value: Any, type_: str) -> Any:
    if value is None:
        return None
    if type_ == "string":
        return value if isinstance(value, str) else json.dumps(value, sort_keys=True)
    if type_ == "float64":
        return float(value)
    return value


def sweep_columns(swept: Iterable[Mapping[str, Any]]) -> list[Column]:
    """The ``sweep.<path>`` columns for a set of jobs' ``swept`` dicts (first-seen path order)."""
    swept = list(swept)
    paths: dict[str, None] = {}
    for s in swept:
        paths.update(dict.fromkeys(s))
    cols = []
    for p in paths:
        type_ = _sweep_type(s.get(p) for s in swept)
        cols.append(Column(f"sweep.{p}", type_, SWEEP_UNIT, f"swept config field {p}"))
    return cols


def arrow_schema(table: str, extra: Iterable[Column] = ()) -> pa.Schema:
    """The Arrow schema of ``table``; ``extra`` (the sweep columns of ``jobs``) goes after ``job_id``."""
    cols = list(SCHEMA[table])
    cols[1:1] = list(extra)
    meta = {"suspbench.table": table, "suspbench.schema_version": SCHEMA_VERSION}
    return pa.schema([c.field() for c in cols], metadata=meta)


def _arrow_value(value: Any, type_: str) -> Any:
    if value is not None and type_ == TIMESTAMP:
        return _to_datetime(value)
    return value


def build_tables(
    parts: Mapping[str, Mapping[str, Any]], jobs: Iterable[Mapping[str, Any]] | None = None
) -> dict[str, pa.Table]:
    """The tables of :data:`ALL_TABLES` from parts (pure; nothing is written).

    Every part is a row: results accumulate in a directory, so jobs of earlier runs (another config,
    other ``--set`` values) stay in the tables under their own ids next to the jobs of this run. With
    ``jobs`` (this run's jobs), the sweep columns (and their types) also come from all of the jobs'
    ``swept`` dicts, so a partial run has the same columns as a complete one, and a part of one of these
    jobs gets its job's swept values (a part computed under an earlier config whose sweep had other axes
    keeps its id, hence its config, and gets this config's sweep values); a part of another job keeps
    the swept values stored with it. Rows are sorted by job id, then by each table's natural keys (metric
    names in canonical order); never by completion.
    """
    current: dict[str, Mapping[str, Any]] = {}
    stages: dict[str, dict[str, Any]] = {}
    if jobs is not None:
        jobs = list(jobs)
        current = {j["job_id"]: j.get("swept") or {} for j in jobs}
        stages = {j["job_id"]: job_stage(j) for j in jobs if j.get("stage")}
    others = [p.get("swept") or {} for k, p in sorted(parts.items()) if k not in current]
    sweep = sweep_columns([*current.values(), *others])
    ordered = [parts[k] for k in sorted(parts)]
    unknown: dict[str, set[str]] = {t: set() for t in TABLES}

    schemas = {t: arrow_schema(t, sweep if t == "jobs" else ()) for t in ALL_TABLES}
    rows: dict[str, list[dict[str, Any]]] = {t: [] for t in ALL_TABLES}
    fixed = {c.name for c in (*SCHEMA["jobs"], *_JOB_RESULT_COLUMNS)}
    for part in ordered:
        head, prov = part["job"], part.get("provenance") or {}
        swept = current.get(part["job_id"], part.get("swept") or {})
        row: dict[str, Any] = {"job_id": part["job_id"]}
        row.update(stages.get(part["job_id"]) or job_stage(part))
        for col in sweep:
            row[col.name] = _sweep_value(swept.get(col.name[len("sweep.") :]), col.type)
        for col in _STABLE_JOB_COLUMNS:
            row[col.name] = _arrow_value(head.get(col.name), col.type)
        for col in _STABLE_PROVENANCE:
            row[col.name] = prov.get(col.name)
        row["config_json"] = json.dumps(part.get("config"), sort_keys=True, separators=(",", ":"))
        unknown["jobs"].update(k for k in head if k not in fixed)
        rows["jobs"].append(row)
        volatile = {"job_id": part["job_id"]}
        for name, col in _VOLATILE.items():
            value = prov.get(name) if name in VOLATILE_PROVENANCE_KEYS else head.get(name)
            volatile[name] = _arrow_value(value, col.type)
        rows[PROVENANCE_TABLE].append(volatile)
        for table in _ROW_TABLES:
            cols = SCHEMA[table]
            names = {c.name for c in cols}
            table_rows = sorted(part[table], key=_ROW_KEYS[table])  # stable: ties keep the job's order
            for r in table_rows:
                unknown[table].update(k for k in r if k not in names)
                out = {c.name: _arrow_value(r.get(c.name), c.type) for c in cols}
                out["job_id"] = part["job_id"]
                rows[table].append(out)
    for table, keys in unknown.items():
        if keys:
            warnings.warn(
                f"{table}: result keys not in the schema are kept in the parts but not in "
                f"{table}.parquet: {', '.join(sorted(keys))}",
                UserWarning,
                stacklevel=2,
            )
    return {t: pa.Table.from_pylist(rows[t], schema=schemas[t]) for t in ALL_TABLES}


def assemble(
    out_dir: str | os.PathLike[str], jobs: Iterable[Mapping[str, Any]] | None = None
) -> dict[str, pa.Table]:
    """Build ``jobs/metrics/parameters/history/provenance.parquet`` in ``out_dir`` from its parts
    (atomically).

    Every part in ``out_dir/parts`` becomes rows (results accumulate), and so does every job of the
    tables already there that has no part (tables copied or checked out without their parts keep their
    jobs). Jobs of different physics versions give a :class:`MixedPhysicsWarning`, since their results do
    not compare. See :func:`build_tables` for ``jobs``.
    Tables are written even when empty (with their full schema).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    parts = load_parts(out_dir)
    parts = {**table_parts(out_dir, exclude=parts), **parts}
    warn_mixed_physics(parts)
    tables = build_tables(parts, jobs)
    for name, table in tables.items():
        with atomic_open(out_dir / f"{name}.parquet") as fh:
            pq.write_table(table, fh)
    return tables


class MixedPhysicsWarning(UserWarning):
    """A results directory holds jobs computed by different physics versions."""


def table_parts(out_dir: str | os.PathLike[str], exclude: Iterable[str] = ()) -> dict[str, dict[str, Any]]:
    """The jobs of the assembled tables in ``out_dir`` as parts, by job id (those in ``exclude`` left out).

    Empty if the tables are missing or cannot be read. The inverse of :func:`build_tables` up to the
    columns the tables hold: part keys the schema does not know (e.g. tracebacks) are not in tables.
    The volatile columns come from ``provenance.parquet`` if it has the job, else from ``jobs.parquet``
    (tables written while they were columns there), else they are null.
    """
    out_dir = Path(out_dir)
    if not all((out_dir / f"{t}.parquet").is_file() for t in TABLES):
        return {}  # checked first: reading a missing file costs pyarrow's dataset import (half a second)
    try:
        tables = {t: pq.read_table(out_dir / f"{t}.parquet").to_pylist() for t in TABLES}
    except (OSError, ValueError, pa.ArrowException):
        return {}
    volatile = read_provenance(out_dir)
    by_id = {} if volatile is None else {r["job_id"]: r for r in volatile.to_pylist()}
    skip = set(exclude)
    out: dict[str, dict[str, Any]] = {}
    for row in tables["jobs"]:
        jid = row.get("job_id")
        if not isinstance(jid, str) or jid in skip or row.get("status") not in ("done", "failed"):
            continue
        config = row.get("config_json")
        try:
            config = json.loads(config) if config is not None else None
        except ValueError:
            config = None
        row = {**row, **{k: v for k, v in by_id.get(jid, {}).items() if v is not None}}
        out[jid] = {
            "format": PART_FORMAT,
            "job_id": jid,
            "swept": {
                k[len("sweep.") :]: v for k, v in row.items() if k.startswith("sweep.") and v is not None
            },
            "stage": {"route": row.get("route"), "round": row.get("round")},
            "config": config,
            "provenance": {k: row.get(k) for k in PROVENANCE_KEYS},
            "job": {c.name: row.get(c.name) for c in _JOB_RESULT_COLUMNS},
            **{t: [] for t in _ROW_TABLES},
        }
    for table in _ROW_TABLES:
        for r in tables[table]:
            if r.get("job_id") in out:
                out[r["job_id"]][table].append({k: v for k, v in r.items() if k != "job_id"})
    return out


def warn_mixed_physics(parts: Mapping[str, Mapping[str, Any]]) -> None:
    """A :class:`MixedPhysicsWarning` if the parts were computed by more than one physics version (their
    results do not compare; the jobs stay, each under its own id)."""
    by: dict[str, int] = {}
    for part in parts.values():
        v = (part.get("provenance") or {}).get("physics_version")
        if v is not None:
            by[str(v)] = by.get(str(v), 0) + 1
    if len(by) > 1:
        shown = ", ".join(f"{n} of version {v}" for v, n in sorted(by.items()))
        warnings.warn(
            f"the tables hold jobs of {len(by)} physics versions ({shown}); their results do not compare: "
            "use another --out (or remove the folder) to start afresh",
            MixedPhysicsWarning,
            stacklevel=3,
        )


def read_tables(out_dir: str | os.PathLike[str]) -> dict[str, pa.Table]:
    """The four assembled tables of ``out_dir`` (:data:`TABLES`) as Arrow tables (schema metadata
    included); ``provenance.parquet`` is :func:`read_provenance`."""
    return {t: pq.read_table(Path(out_dir) / f"{t}.parquet") for t in TABLES}


def read_provenance(out_dir: str | os.PathLike[str]) -> pa.Table | None:
    """``provenance.parquet`` of ``out_dir`` (the :data:`VOLATILE_COLUMNS` by ``job_id``), or None if it
    is missing or cannot be read (a fresh clone: it is not committed)."""
    try:
        table = pq.read_table(Path(out_dir) / f"{PROVENANCE_TABLE}.parquet")
    except (OSError, ValueError, pa.ArrowException):
        return None
    return table if "job_id" in table.column_names else None


def schema_markdown() -> str:
    """:data:`SCHEMA` as Markdown tables (for docs/results.md)."""
    lines: list[str] = []
    for table, cols in SCHEMA.items():
        lines += [f"### `{table}.parquet`", "", "| column | type | unit | description |", "|---|---|---|---|"]
        for i, c in enumerate(cols):
            lines.append(f"| `{c.name}` | {c.type} | {c.unit} | {c.description} |")
            if table == "jobs" and i == 0:
                lines.append(
                    "| `sweep.<path>` | bool / int64 / float64 / string | "
                    f"{SWEEP_UNIT} | one column per swept config field (string if mixed types) |"
                )
        lines.append("")
    lines.append(
        f"Units: `{DIMENSIONLESS}` = dimensionless, `{NO_UNIT}` = not a quantity, `{UTC}` = timestamp "
        '(microseconds, UTC). Each Parquet field carries its unit in its metadata: `{"unit": ...}`.'
    )
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------- the last folder
#: The file in a results root that names the folder ``suspbench optimise`` last wrote there.
LAST_POINTER = ".last"


def record_last(out_dir: str | os.PathLike[str]) -> Path | None:
    """Record ``out_dir`` as the last folder written by ``optimise``: its name in ``<parent>/.last``
    (read by :func:`suspbench.report.results.default_results`).

    Returns the pointer file, or None if it could not be written (never raises: a results folder that
    was written is not undone by a pointer that was not).
    """
    out_dir = Path(out_dir)
    pointer = out_dir.parent / LAST_POINTER
    try:
        atomic_write_bytes(pointer, (out_dir.name + "\n").encode())
    except OSError:
        return None
    return pointer

"""``suspbench evaluate CONFIG --points FILE``: many parameter sets in one batched evaluation.

A points file (CSV or Parquet) has one row per parameter set and one column per tuned parameter of the
config (:func:`tuned_parameters`: the names the optimiser searches, :func:`suspbench.optimise.job.tuned_names`
or a positive-real family's coordinates), in SI; a cell may also be a string with units (``"20 mH"``),
read by the config's quantity parser. :func:`read_points` checks the file (one-line
:class:`~suspbench.errors.ResultsError` naming the file, column, row and value), :func:`parse_points`
the table, :func:`evaluate_points` evaluates every row in one call of
:func:`suspbench.physics.exact.stationary_rms` (RMS of the eleven metrics on ``road``) and, with
``objective``, of the optimiser's :class:`~suspbench.optimise.objective.Objective` built as the
optimiser builds it (:func:`build_objective`), so the objective and feasibility are what the optimiser
sees for that point.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from suspbench.errors import ResultsError, SuspbenchError
from suspbench.physics.metrics import METRICS, PAPER_METRICS
from suspbench.report.tables import Column, Table

#: File suffixes of a points file and their readers' names.
POINT_FORMATS: dict[str, str] = {".csv": "CSV", ".parquet": "Parquet", ".pq": "Parquet"}


@dataclass(frozen=True)
class TunedParameter:
    """One tuned parameter: its name, SI unit and, for a circuit element, its dimension (config name)."""

    name: str
    unit: str
    dimension: str | None = None  # None: a positive-real family coordinate (checked by its unit)


def tuned_parameters(exp: Any) -> tuple[TunedParameter, ...]:
    """The parameters the optimiser of ``exp`` (a built :class:`~suspbench.config.build.Experiment`)
    searches, in its order: a positive-real family's coordinates, else the tuned strut's elements with
    bounds in ``optimise.bounds`` (C1 L1 R1 R2 R3 for the paper)."""
    from suspbench.config.quantities import KIND_DIMENSIONS
    from suspbench.optimise.job import objective_names
    from suspbench.physics.netlist import UNITS

    strut = exp.car.struts[exp.car.tuned[0]]
    family = strut.family
    if family is not None:
        units = family.units()
        return tuple(TunedParameter(n, units[n]) for n in objective_names(exp))
    out = []
    for n in objective_names(exp):
        net = strut.network
        kind = net.element(n).kind if net is not None and n in net.names else strut.layout.element(n).kind
        out.append(TunedParameter(n, UNITS[kind], KIND_DIMENSIONS[kind]))
    return tuple(out)


def build_objective(exp: Any):
    """The optimiser's objective of ``exp`` (:func:`suspbench.optimise.job.build_objective`)."""
    from suspbench.optimise.job import build_objective as optimiser_objective

    return optimiser_objective(exp, tuple(p.name for p in tuned_parameters(exp)))[0]


# ------------------------------------------------------------------------------------------- reading
def read_points(path: str | Path) -> Any:
    """The table of a CSV (every cell read as text, so numbers round exactly as Python's ``float``) or
    Parquet file, as a pandas DataFrame; an unreadable file or unknown suffix is a ResultsError."""
    import pandas as pd

    p = Path(path)
    kind = POINT_FORMATS.get(p.suffix.lower())
    if kind is None:
        raise ResultsError(str(p), p.suffix or p.name, "a points file ending in .csv or .parquet")
    if not p.is_file():
        raise ResultsError(str(p), "no such file" if not p.exists() else "a directory", f"a {kind} file")
    try:
        if kind == "CSV":
            return pd.read_csv(p, dtype=str, keep_default_na=False, skipinitialspace=True)
        return pd.read_parquet(p)
    except Exception as err:  # pandas and pyarrow raise many types for a malformed file
        reason = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise ResultsError(str(p), type(err).__name__, f"a readable {kind} file ({reason})") from None


def parse_value(cell: object, par: TunedParameter, where: str) -> float:
    """One cell -> SI float: a number (SI), a numeric string, or a string with units of the parameter's
    dimension. Non-numeric, non-finite, negative element values and wrong units are ResultsErrors."""
    from suspbench.config.quantities import describe_dimension, parse_quantity, parse_text, parse_unit

    value = cell.item() if isinstance(cell, np.generic) else cell
    if isinstance(value, str):
        text = value.strip()
        try:
            value = float(text)  # a plain number: Python's correctly rounded parse (exact round trip)
        except ValueError:
            value = text
    if par.dimension is not None:
        if isinstance(value, int | float) and not isinstance(value, bool):
            value = float(value)
        try:
            return parse_quantity(value, par.dimension, where, nonnegative=True)
        except SuspbenchError as err:
            raise ResultsError(err.path, cell, err.expected) from None
    expected = f"a number in {par.unit} (SI), or a string with units of {par.unit}"
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ResultsError(where, cell, expected)
    if isinstance(value, str):
        try:
            si, dim = parse_text(value)
        except (ValueError, ZeroDivisionError, OverflowError):
            raise ResultsError(where, cell, expected) from None
        want = parse_unit(par.unit)[1]
        if dim is not None and dim != want:
            raise ResultsError(where, cell, f"{expected} (that is {describe_dimension(dim)})")
        value = si
    value = float(value)
    if not math.isfinite(value):
        raise ResultsError(where, cell, f"{expected} (a finite value)")
    return value


def parse_points(
    frame: Any, tuned: Sequence[TunedParameter], source: str = "points"
) -> tuple[tuple[str, ...], np.ndarray]:
    """(names, X (n, d) in SI) of a points table, columns in the order of ``tuned``.

    Every column must name a tuned parameter and every tuned parameter needs a column; each cell is
    read by :func:`parse_value`. Errors name ``source``, the column and the 1-based data row.
    """
    names = tuple(p.name for p in tuned)
    if not names:
        raise ResultsError(source, "no tuned parameters", "a config whose optimise section tunes elements")
    listing = ", ".join(names)
    columns = [str(c) for c in frame.columns]
    for c in columns:
        if c not in names:
            raise ResultsError(f"{source} column {c!r}", c, f"a tuned parameter column: {listing}")
    if len(set(columns)) != len(columns):
        dup = next(c for c in columns if columns.count(c) > 1)
        raise ResultsError(f"{source} column {dup!r}", dup, "each tuned parameter in one column")
    missing = [n for n in names if n not in columns]
    if missing:
        raise ResultsError(
            source, columns, f"a column per tuned parameter ({listing}): missing {', '.join(missing)}"
        )
    if len(frame) == 0:
        raise ResultsError(source, "no rows", f"at least one row of values of {listing}")
    X = np.empty((len(frame), len(names)))
    for j, par in enumerate(tuned):
        for i, cell in enumerate(frame[par.name].tolist()):
            X[i, j] = parse_value(cell, par, f"{source} column {par.name}, row {i + 1}")
    return names, X


def load_points(path: str | Path, tuned: Sequence[TunedParameter]) -> tuple[tuple[str, ...], np.ndarray]:
    """:func:`read_points` then :func:`parse_points`."""
    return parse_points(read_points(path), tuned, str(path))


# ------------------------------------------------------------------------------------------- evaluating
def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def evaluate_points(
    exp: Any, names: Sequence[str], X: np.ndarray, objective: bool = True
) -> dict[str, list[dict[str, Any]]]:
    """``{"points": [{"values", "metrics", "objective", "feasible"}, ...]}`` of the rows of ``X``
    (n, d), in their order, from one batched call of
    :func:`~suspbench.physics.exact.stationary_rms` on ``exp.road`` (``metrics``: the eleven RMS values
    in SI, null where not finite) and, with ``objective``, one call of the optimiser's objective
    (:func:`build_objective`; ``feasible`` = its violation is 0, as the optimiser counts it)."""
    from suspbench.physics import exact

    X = np.atleast_2d(np.asarray(X, dtype=float))
    params = {n: X[:, j] for j, n in enumerate(names)}
    with np.errstate(all="ignore"):
        rms = exact.stationary_rms(exp.car, exp.road, params, exp.config.evaluator)
    f = viol = None
    if objective:
        obj = build_objective(exp)
        if tuple(obj.names) != tuple(names):  # pragma: no cover - the callers use tuned_parameters
            raise ValueError(f"points columns {tuple(names)} are not the objective's {obj.names}")
        f, viol = obj(X)
    points = []
    for i in range(X.shape[0]):
        point: dict[str, Any] = {
            "values": {n: float(X[i, j]) for j, n in enumerate(names)},
            "metrics": {m: _finite(float(np.reshape(rms[m], -1)[i])) for m in METRICS},
        }
        if f is not None and viol is not None:
            point["objective"] = _finite(float(f[i]))
            point["feasible"] = bool(viol[i] == 0)
        points.append(point)
    return {"points": points}


def points_table(
    result: Mapping[str, list[dict[str, Any]]], units: Mapping[str, str], title: str = ""
) -> Table:
    """One row per point: its values, the paper's seven RMS metrics and (where computed) the objective
    and feasibility."""
    from suspbench.physics.metrics import UNITS

    points = result["points"]
    names = list(points[0]["values"]) if points else []
    has_obj = bool(points) and "objective" in points[0]
    cols = [Column("#", "int")]
    cols += [Column(f"{n} [{units[n]}]" if units.get(n) else n) for n in names]
    cols += [Column(f"{m} [{UNITS[m]}]") for m in PAPER_METRICS]
    if has_obj:
        cols += [Column("objective", digits=10), Column("feasible", "bool")]
    rows = []
    for i, p in enumerate(points):
        row: list[Any] = [i + 1, *(p["values"][n] for n in names)]
        row += [p["metrics"][m] for m in PAPER_METRICS]
        if has_obj:
            row += [p["objective"], p["feasible"]]
        rows.append(row)
    notes = ["RMS on the config's road (SI); --json gives all eleven metrics at full precision"]
    if has_obj:
        notes.append("objective: Eq. 13 as the optimiser computes it; feasible: Eq. 15 holds (violation 0)")
    return Table(title, cols, rows, notes)


def has_optimise_section(cfg: Any) -> bool:
    """Whether the config file (with its ``--set`` overrides) has an ``optimise`` section: only then
    are the objective and feasibility of the points computed."""
    return "optimise" in cfg.source


def evaluate_points_file(cfg: Any, path: str | Path) -> tuple[dict[str, list[dict[str, Any]]], Table]:
    """The ``evaluate --points`` result of one resolved (single-job) config and a points file, and its
    table: :func:`load_points` against :func:`tuned_parameters`, then :func:`evaluate_points`."""
    from suspbench.config.build import build_experiment

    exp = build_experiment(cfg)
    tuned = tuned_parameters(exp)
    names, X = load_points(path, tuned)
    result = evaluate_points(exp, names, X, objective=has_optimise_section(cfg))
    title = f"{cfg.name}: {X.shape[0]} point(s) of {Path(path).name}"
    return result, points_table(result, {p.name: p.unit for p in tuned}, title)

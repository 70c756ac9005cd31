"""What ``suspbench optimise`` prints after a run: per job the values, objective and metric tables.

:func:`job_summaries` reads the jobs' parts (``optimise.job.summary``, the ``optimise --json`` objects);
:func:`summary_text` lays them out with the report's table renderer.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from suspbench.physics.metrics import METRICS, UNITS
from suspbench.report.tables import Column, Table, render

#: The one sign convention of every printed table: the paper's, positive = better.
IMPROVEMENT_NOTE = "impr. % = (passive - candidate) / passive x 100 (positive = better, the paper's sign)"
#: With more jobs than this, only the one-line summary of each is printed.
DETAILED_MAX = 6


def job_summaries(out_dir: str | Path, job_ids: Iterable[str]) -> list[dict]:
    """The ``optimise --json`` object of each job in ``job_ids`` that has a part in ``out_dir``."""
    from suspbench.optimise.job import summary
    from suspbench.runner.store import load_parts

    parts = load_parts(out_dir)
    return [summary(parts[j]) for j in job_ids if j in parts]


def condition_table(name: str, cond: dict) -> Table:
    """Passive, optimised, change % (and the configured values) of one evaluation condition of a job."""
    stat = "RMS" if cond["excitation"] == "random" else "peak-to-peak"
    where = f"class {cond['road_class']}, " if cond["road_class"] else ""
    conf = cond.get("configured")
    cols = [Column("metric", "text"), Column("unit", "text"), Column("passive", digits=6)]
    cols += [Column("optimised", digits=6), Column("impr. %", "pct", digits=3)]
    if conf:
        cols.append(Column("configured", digits=6))
    rows = []
    for m in METRICS:
        change = cond["change_pct"].get(m)
        impr = None if change is None else -change
        row = [m, UNITS[m], cond["passive"][m], cond["candidate"][m], impr]
        rows.append(row + ([conf[m]] if conf else []))
    title = f"{name} ({cond['excitation']}, {where}{cond['speed_mps']:.4g} m/s): {stat}"
    return Table(title, cols, rows, [IMPROVEMENT_NOTE])


def value_lines(s: dict) -> list[str]:
    """The optimised values, each marked where it lies at a search bound, and the bounds searched."""
    marks = {"lower": " [at lower bound]", "upper": " [at upper bound]"}
    vals = "  ".join(
        f"{k} = {v:.6g} {s['units'][k]}{marks.get((s.get('at_bound') or {}).get(k), '')}"
        for k, v in s["values"].items()
    )
    bounds = s.get("bounds") or {}
    shown = "  ".join(
        f"{k} {lo:.6g}..{hi:.6g} {s['units'][k]}"
        for k, (lo, hi) in bounds.items()
        if lo is not None and hi is not None
    )
    return [f"  values: {vals}"] + ([f"  bounds searched: {shown}"] if shown else [])


def positive_real_lines(s: dict) -> list[str]:
    """A positive_real job: the optimal admittance, its mechanical equivalent, checks, realisation."""
    from suspbench.physics.positive_real import format_rational

    y = s["admittance"]
    what = "Y_e(s)" if y["unit"] == "S" else "strut Y(s)"
    out = [f"  {what} = {format_rational(y['num'], y['den'])}  [{y['unit']}]"]
    mech = s.get("mechanical_admittance")
    if mech:
        out.append(
            f"  mechanical equivalent K*Y_e(s) = {format_rational(mech['num'], mech['den'])}  [N*s/m]"
            f"  (K = {mech['motor_gain']:.6g} N*s/m per S)"
        )
    out.append(f"  positive-real (exact test): {s.get('pr_check', {}).get('positive_real')}")
    if s.get("realisation"):
        out.append(f"  realisation: {s['realisation'].get('text')}")
    out.append(f"  note: {s['bounds_note']}")
    return out


def summary_text(sums: list[dict]) -> str:
    """The console report of a run: one block per job, metric tables for up to :data:`DETAILED_MAX` jobs."""
    out: list[str] = []
    detailed = len(sums) <= DETAILED_MAX
    for s in sums:
        head = f"job {s['job_id']}: {s['status']}"
        if s["status"] != "done":
            out.append(head)
            continue
        feas = "feasible" if s["feasible"] else "NOT feasible (no point met every Eq. 15 constraint)"
        out.append(f"{head}  objective f = {s['objective']:.6f}  ({feas})")
        out += value_lines(s)
        if s.get("optimality"):
            out.append(f"  optimality: {s['optimality']}")
        if s.get("admittance"):
            out += positive_real_lines(s)
        if s["degenerate"]:
            out.append(f"  degenerate: {s['degenerate']}")
        if not detailed:
            continue
        for name, cond in s["conditions"].items():
            if "passive" not in cond:  # a set of points (NSGA-II's), not one design against passive
                continue
            out.append(render(condition_table(name, cond)).rstrip("\n"))
        if any(c.get("configured") for c in s["conditions"].values()):
            out.append("  (configured = the config's own suspension.values, e.g. the paper's Table 2)")
    return "\n".join(out) + ("\n" if out else "")

"""REPRODUCTION.md: the paper's tables next to ours, the interpretations we chose, and a verdict per claim.

Everything is generated from a results directory (the Job result contract of docs/DESIGN.md), the paper's
published tables (``suspbench/data/paper_tables.csv``), the claims (``suspbench/data/claims.yaml``,
evaluated by :mod:`suspbench.report.claims`) and the interpretations template
(``suspbench/data/interpretations.md``, filled from the run's resolved config). The output is
deterministic: the only times in it come from the results.
"""

from __future__ import annotations

import functools
import math
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from suspbench import paper
from suspbench.physics.metrics import DESCRIPTIONS, PAPER_METRICS, UNITS
from suspbench.report import compare, results
from suspbench.report.claims import (
    NO_EVIDENCE,
    NOT_REPRODUCED,
    NOT_TESTABLE,
    PENDING,
    REPRODUCED,
    TOL_PP,
    TOL_REL,
    VERDICTS,
    Claim,
    Evidence,
    PaperNumbers,
    claim_text,
    evaluate,
    improvement_ok,
    load_claims,
    needs,
    paper_improvement,
)
from suspbench.report.networks import load_network, mechanical_equivalents
from suspbench.report.optimality import optimiser_agreement
from suspbench.report.search_summary import reproduction_section
from suspbench.report.tables import Column, Table, columns, fmt_value, markdown_body, section

V20MPS = paper.SPEEDS["simulation"]  # Tables 3/4
V20KMH = paper.SPEEDS["road_test"]  # Tables 6/7
TITLE = "Performance Enhancement of Vehicle Mechatronic Inertial Suspension, Employing a Bridge Electrical Network"  # noqa: E501
#: Decimals of the percentages in REPRODUCTION.md's tables: the paper prints one.
PCT_DIGITS = 1
#: Not recorded in the results: shown in place of a config value.
NOT_RECORDED = "(not recorded)"


#: The verdict of every claim of ``data/claims.yaml`` on an :class:`Evidence`.
claims = evaluate


# ------------------------------------------------------------------------------- physics evidence
@functools.cache
def _mechanical_equivalents() -> dict[str, float]:
    """Bridge (a) at Table 2's literal values, through the ball screw of the paper vehicle."""
    from suspbench.physics import netlist
    from suspbench.physics.vehicle import PAPER_VEHICLE

    net, vals = load_network("bridge_a")  # with Table 2's values
    f = np.geomspace(0.5, 20.0, 200)
    z = np.asarray(netlist.impedance(net, vals, 2j * np.pi * f)).reshape(-1)
    k = PAPER_VEHICLE.motor_gain
    mech = {r["element"]: r["value"] for r in mechanical_equivalents(net, vals, k)}
    return {
        "K": k,
        "inerter_kg": mech["C1"],
        "spring_N_per_m": mech["L1"],
        "damper_R1": mech["R1"],
        "absZ_1Hz": float(
            np.abs(np.asarray(netlist.impedance(net, vals, np.array([2j * np.pi]))).reshape(-1)[0])
        ),
        "max_phase_deg": float(np.max(np.abs(np.degrees(np.angle(z))))),
    }


# ---------------------------------------------------------------------------------------------- tables
def _paper_vs_ours_metrics(
    ev: Evidence,
    tables: tuple[int, ...],
    statistic: str,
    excitation: str,
    speed: float,
    calibrated: bool = False,
):
    """Rows (network, metric): paper value, ours, Δ %, paper improvement %, ours improvement %."""
    pub = paper.paper_data()
    pub = pub[pub["table"].isin(tables)].drop_duplicates(["network", "metric"])
    cond = ev.condition(statistic, excitation, speed, calibrated)
    cases = ev.cases or ("optimised",)
    label = {"optimised": "ours", "configured": "ours @T2"}
    rows = []
    for r in pub.itertuples():
        p_imp = None if r.network == "passive" else paper_improvement(int(r.table), r.network, r.metric)
        row: list = [r.network, r.metric, r.unit_si, r.value_si, p_imp]
        for case in cases:
            if r.network == "passive":
                ours, o_imp = ev.passive(r.metric, statistic, excitation, speed, calibrated), None
            else:
                hit = ev.row(r.network, r.metric, statistic, excitation, speed, case, calibrated)
                ours = None if hit is None else float(hit["value"])
                o_imp = None if hit is None else float(hit["improvement_pct"])
            delta = None if ours is None else 100.0 * (ours - r.value_si) / r.value_si
            row += [ours, delta, o_imp]
        rows.append(row)
    cols = [*columns("text", "network", "metric", "unit"), Column("paper"), Column("paper impr. %", "pct")]
    for case in cases:
        cols += [
            Column(label[case]),
            Column(f"Δ % {label[case]}", "pct"),
            Column(f"{label[case]} impr. %", "pct"),
        ]
    names = " and ".join(f"Table {t}" for t in tables)
    stat = {"rms": "RMS", "p2p": "peak-to-peak"}[statistic]
    title = f"{names}: {stat}, {excitation} at {speed:.4g} m/s ({speed * 3.6:.4g} km/h), paper vs ours"
    if calibrated:
        title += " on the CALIBRATED road"
    notes = [
        compare.IMPROVEMENT_NOTE + "; the paper's is computed from its printed values where it prints none",
        "ours: our optimised values (best seed); ours @T2: the paper's Table 2 values in our model; "
        "Δ % = (ours - paper) / paper",
    ]
    if calibrated:
        notes.append(
            "CALIBRATION: this condition's road.scale and road.coherence were fitted to Table 3's passive "
            "column (`suspbench calibrate configs/paper.yaml --reference paper`), so the passive rows match "
            "by construction; the network rows are predictions"
        )
    if cond is None:
        notes.append(needs(f"a {excitation} {statistic} condition at {speed:.4g} m/s", ev))
    else:
        notes.append(f"ours: condition {results.describe_condition(ev.res, cond)} of {ev.label}")
    return Table(title, cols, rows, notes)


def _table2(ev: Evidence) -> Table:
    pub = paper.paper_table(2)
    ours = ev.parameters()
    rows = []
    for r in pub.itertuples():
        v = at = None
        hit = None if ours is None else ours[(ours["group"] == r.network) & (ours["element"] == r.metric)]
        if hit is not None and len(hit):
            v = float(hit["value"].iloc[0])
            at = hit["at_bound"].iloc[0] if isinstance(hit["at_bound"].iloc[0], str) else None
        delta = None if v is None else 100.0 * (v - r.value) / r.value
        rows.append([r.network, r.metric, r.unit, r.value, v, delta, at])
    cols = [*columns("text", "network", "element", "unit"), *columns("value", "paper", "ours")]
    cols += [Column("Δ %", "pct"), Column("ours at bound", "text")]
    notes = [
        "paper units as printed (mF, mH, Ω), read literally; ours converted to the same units (best seed)"
    ]
    if ours is None:
        notes.append(needs("optimised parameters", ev))
    return Table("Table 2: optimised element values, paper vs ours", cols, rows, notes)


def claims_table(cl: list[Claim]) -> Table:
    cols = columns("text", "#", "where", "claim", "verdict", "evidence", "command")
    rows = [[c.cid, c.where, c.text, f"**{c.verdict}**", c.evidence, f"`{c.command}`"] for c in cl]
    return Table("Claims of the abstract and Sections 2-6", cols, rows)


# -------------------------------------------------------------------------------- interpretations
class _Recorded(dict):
    """A config section: a key the run did not record reads as ``(not recorded)``."""

    def __missing__(self, key: str) -> str:
        return NOT_RECORDED


class _Interpretations(PaperNumbers):
    """The template's fields: config sections and the paper's numbers; ``!g`` formats a number as the
    report's tables do."""

    def convert_field(self, value: Any, conversion: str | None) -> Any:
        if conversion == "g":
            return (
                fmt_value(value) if isinstance(value, int | float) and not isinstance(value, bool) else value
            )
        return super().convert_field(value, conversion)


def _section(cfg: dict | None, name: str) -> _Recorded:
    v = cfg.get(name) if isinstance(cfg, dict) else None
    return _Recorded(v if isinstance(v, dict) else {})


def interpretation_context(ev: Evidence) -> dict[str, Any]:
    """The values the interpretations template is filled with (from the resolved config and the paper)."""
    from suspbench.config.schema import PAPER_BOUNDS
    from suspbench.physics import library
    from suspbench.physics.netlist import UNITS as ELEMENT_UNITS  # by the element's letter: C1 -> F

    cfg = ev.config
    road, vehicle = _section(cfg, "road"), _section(cfg, "vehicle")
    ev_conds = cfg.get("evaluate", []) if isinstance(cfg, dict) else NOT_RECORDED
    conds = (
        ", ".join(
            f"{c.get('name')} ({'pulse' if c.get('pulse') else 'random'})"
            for c in ev_conds
            if isinstance(c, dict)
        )
        if isinstance(ev_conds, list)
        else NOT_RECORDED
    )
    speed = road["speed"]
    um = {e: hi * results.display_unit(ELEMENT_UNITS[e[0]])[1] for e, (_, hi) in PAPER_BOUNDS.items()}
    l1, l2 = vehicle["l1"], vehicle["l2"]
    wheelbase = (
        f"{l1 + l2:.3g}" if isinstance(l1, int | float) and isinstance(l2, int | float) else NOT_RECORDED
    )
    fit = _calibration_fit(ev)
    return {
        "road": road,
        "pulse": _section(cfg, "pulse"),
        "vehicle": vehicle,
        "suspension": _section(cfg, "suspension"),
        "mech": _mechanical_equivalents(),
        "bounds_um": "[" + ", ".join(f"{v:g}" for v in um.values()) + "]",
        "bounds_units": f"{um['C1']:g} mF, {um['L1']:g} mH, {um['R1'] / 1e3:g} kΩ",
        "wheelbase": wheelbase,
        "speed": f"{speed:.4g} m/s ({speed * 3.6:.4g} km/h)"
        if isinstance(speed, int | float)
        else str(speed),
        "conditions": conds,
        "networks": "; ".join(
            f"{n}: `{library.NETWORKS[n].netlist.strip().replace(chr(10), ', ')}`"
            for n in paper.PAPER_NETWORKS
        ),
        "calibration": _calibration(fit),
        "calibrated_coherence": f"{fit[0].coherence:.3g}" if isinstance(fit, tuple) else NOT_RECORDED,
    }


def interpretations_markdown(ev: Evidence) -> str:
    """The Interpretations sections: ``data/interpretations.md`` filled from the run's resolved config."""
    src = resources.files("suspbench").joinpath("data/interpretations.md").read_text(encoding="utf-8")
    body = src.split("-->", 1)[1].lstrip("\n") if src.startswith("<!--") else src
    return _Interpretations().vformat(body, (), interpretation_context(ev))


def interpretations(ev: Evidence) -> list[tuple[str, str, str]]:
    """(topic, our choice as run, reason), parsed from :func:`interpretations_markdown`."""
    out = []
    for block in interpretations_markdown(ev).split("### ")[1:]:
        topic, _, rest = block.partition("\n")
        ours = rest.split("- ours: ", 1)[1].split("\n- why: ", 1)
        out.append((topic.strip(), ours[0].strip(), ours[1].strip()))
    return out


def _calibration_fit(ev: Evidence) -> tuple[Any, float] | str:
    """Calibrating this run's config to Table 3's passive RMS (deterministic): (fit, worst %), or why not."""
    if ev.config is None:
        return "(no resolved config in the results to calibrate)"
    from suspbench.calibrate import calibrate_experiment
    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config

    try:
        fit = calibrate_experiment(build_experiment(Config.model_validate(ev.config)), "paper")
    except ValueError as err:
        return f"(calibration not possible for this config: {err})"
    return fit, max(abs(math.expm1(r)) for r in fit.residuals.values()) * 100.0


def _calibration(fit: tuple[Any, float] | str) -> str:
    if isinstance(fit, str):
        return fit
    f, worst = fit
    return (
        f"calibrating this run's passive car on the {f.road} to Table 3 gives road.scale = "
        f"{f.scale:.4g} and road.coherence = {f.coherence:.4g}, matching the seven passive RMS values "
        f"within {worst:.1f} %"
    )


# ---------------------------------------------------------------------------------------------- report
def _not_the_paper(ev: Evidence, cl: list[Claim]) -> list[str]:
    """A warning when the results lack the paper's experiment, so that verdicts are not read as evidence."""
    missing = [c.cid for c in cl if NO_EVIDENCE in c.evidence]
    if not missing:
        return []
    absent = [n for n in paper.PAPER_NETWORKS if not ev.has(n)]
    what = f"networks {', '.join(absent)}" if absent else "the paper's evaluation conditions"
    return [
        f"**These results are not the paper's full experiment** ({what} missing): {len(missing)} of "
        f"{len(cl)} claims ({', '.join(missing)}) have *{NO_EVIDENCE}*; run `make reproduce` "
        "(configs/paper.yaml) for the report of the paper.",
        "",
    ]


def build_report(results_dir: str | Path) -> str:
    """The text of REPRODUCTION.md for the folder of ``configs/paper.yaml``.

    Its primary route is the reproduction; its first check route (if any) the independent optimisation
    of the same problems. The structure search (``search`` next to it, read with all its routes) and
    the positive-real bound (the folders next to it with bound jobs) give the section on the whole class.
    """
    src = results.study_sources(results_dir)
    root = Path(results_dir).parent
    label = str(src.folder)
    res = results.load_results(src.primary)
    crosscheck = src.check
    cross = Evidence(results.load_results(crosscheck), str(crosscheck)) if crosscheck else None
    ev = Evidence(res, label, cross)
    cl = claims(ev)
    counts = {v: sum(c.verdict == v for c in cl) for v in VERDICTS}
    whole_class: list[str] = []
    if (root / "search").is_dir():
        search = results.study_sources(root / "search")
        bound = results.bound_folders(root) or None
        whole_class = reproduction_section(search.primary, search.check, bound, paper_run=res)
    out = [
        "# Reproduction report",
        "",
        f"Paper: *{TITLE}* (tables in `suspbench/data/paper_tables.csv`).",
        "",
        f"Generated by `suspbench report reproduction {label}` from the results and the paper's published "
        "tables; do not edit by hand. Regenerate it after a new run (`make reproduce`).",
        "",
        *results.provenance_lines(ev.res, label, f"; networks: {', '.join(ev.networks) or 'none'}"),
        "",
        "## Verdict",
        "",
        "| verdict | claims |",
        "| :--- | ---: |",
        *(f"| {v} | {counts[v]} |" for v in VERDICTS),
        "",
        "`pending` marks a TODO hook: its evidence is read from results this directory does not hold yet; it "
        "fills in when they exist. Improvement claims are reproduced when ours has the paper's sign and lies "
        f"within max({TOL_PP:g} point, {TOL_REL * 100:.0f} % of the paper's value) of it.",
        "",
        *_not_the_paper(ev, cl),
        *section("Claims", "", claims_table(cl)),
        *whole_class,
        "## Interpretations",
        "",
        "Each choice the paper leaves open, what this run used (from its resolved config) and why.",
        "",
        *interpretations_markdown(ev).rstrip("\n").split("\n"),
        "",
    ]
    out += ["## Tables: paper vs ours", ""]
    for t in (
        _table2(ev),
        _paper_vs_ours_metrics(ev, (3, 4), "rms", "random", V20MPS),
        *(
            [_paper_vs_ours_metrics(ev, (3, 4), "rms", "random", V20MPS, calibrated=True)]
            if ev.condition("rms", "random", V20MPS, calibrated=True)
            else []
        ),
        _paper_vs_ours_metrics(ev, (6,), "rms", "random", V20KMH),
        _paper_vs_ours_metrics(ev, (7,), "p2p", "pulse", V20KMH),
    ):
        t.digits.setdefault("pct", PCT_DIGITS)
        out += [f"### {t.title}", "", markdown_body(t)]
    out += [
        "Tables 6 and 7 are the road test (Section 5); ours are simulations of the same speed, "
        "shown for trend.",
        "",
    ]
    if crosscheck:
        out += section(
            "Optimiser: PSO against DE",
            "Each network's optimum found by two independent optimisers (PSO with polish and restarts; "
            "scipy's differential evolution with its own polish) on the same objective.",
            optimiser_agreement(src.primary, crosscheck),
        )
    out += [
        "## Metric names",
        "",
        *(f"- `{m}` ({UNITS[m]}): {DESCRIPTIONS[m]}" for m in PAPER_METRICS),
        "",
    ]
    return "\n".join(out)


__all__ = [
    "NOT_REPRODUCED",
    "NOT_TESTABLE",
    "PENDING",
    "REPRODUCED",
    "VERDICTS",
    "Claim",
    "Evidence",
    "build_report",
    "claim_text",
    "claims",
    "improvement_ok",
    "interpretations",
    "load_claims",
]

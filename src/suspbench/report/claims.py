"""The paper's claims as data (``suspbench/data/claims.yaml``), and one evaluator per kind of claim.

:func:`load_claims` reads the entries; :func:`evaluate` runs each through the evaluator of its ``kind``
(:data:`EVALUATORS`) against the :class:`Evidence` of a results directory and returns :class:`Claim`
verdicts. The data file documents the kinds and their fields. A claim's text takes its numbers from the
paper's tables (``{imp[6 bridge_a sws_lr]:.1f}``, see :func:`claim_text`), so no number is written twice.

Verdicts:

* ``reproduced`` / ``not reproduced``: by the criterion stated with the claim's evidence;
* ``not testable here``: the claim is about the road test (Section 5), which needs the authors' vehicle
  (our simulation of the same condition is shown as related evidence);
* ``pending``: the evidence comes from results that this directory does not hold (a network or a condition
  was not run), or the directory does not hold the paper's experiment at all.

Improvement claims are reproduced when ours has the paper's sign and lies within max(1 percentage point,
25 % of the paper's value) of it.
"""

from __future__ import annotations

import functools
import json
import math
import string
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np
import pandas as pd

from suspbench import paper
from suspbench.errors import ResultsError, SuspbenchError
from suspbench.paper import PAPER_VALUES
from suspbench.physics.metrics import PAPER_METRICS
from suspbench.report import results

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
NOT_TESTABLE = "not testable here"
PENDING = "pending"
VERDICTS: tuple[str, ...] = (REPRODUCED, NOT_REPRODUCED, NOT_TESTABLE, PENDING)
TOL_PP = 1.0  # percentage points
TOL_REL = 0.25  # of the paper's improvement
PARAM_TOL_PCT = 10.0  # Table 2 element values
EPS_PP = 0.05  # an improvement (or a difference of two) counts only from half the printed 0.1 %
#: Eq. 13 objectives closer than this are a tie: the PSO-vs-DE cross-check's tolerance, and the order of
#: the evaluator's worst-case error on sharp networks (ratios to 2.4e-4 each).
OBJ_EPS = 1e-3
RANDOM_SEED = 20240101  # for the random element values of the degree claims
#: The element bounds of the random value sets of the degree claims (SI).
RANDOM_BOUNDS = {"C1": (1e-5, 1e-2), "L1": (1e-4, 1e-1), "R1": (1.0, 5e3), "R2": (1.0, 5e3), "R3": (1.0, 5e3)}
RANDOM_SETS = 200
#: Fields every entry of the claims file has, and the extra fields of each kind.
COMMON_FIELDS = ("id", "where", "kind", "text")
KIND_FIELDS: dict[str, tuple[str, ...]] = {
    "ranking": ("winner", "others"),
    "improvement": ("network", "metric", "table"),
    "sign": ("networks", "metrics", "worse", "table"),
    "rear_vs_front": ("table",),
    "dominates": ("winner", "loser", "tables"),
    "road_test": ("table",),
    "equation": ("network",),
    "degree": ("networks",),
    "parameters": ("table",),
}


@dataclass(frozen=True)
class Claim:
    cid: str
    where: str
    text: str
    verdict: str
    evidence: str
    command: str


def pct(x: float | None) -> str:
    """An improvement as the report prints it: one decimal, ``-`` if there is none."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x + 0.0:.1f} %".replace("-0.0 %", "0.0 %")


def improvement_ok(ours: float, published: float) -> bool:
    """Same sign and within max(TOL_PP, TOL_REL * |published|) percentage points."""
    same_sign = (ours > 0) == (published > 0) or abs(published) < 0.05
    return same_sign and abs(ours - published) <= max(TOL_PP, TOL_REL * abs(published))


# ---------------------------------------------------------------------------------------------- the data
@functools.cache
def load_claims() -> tuple[dict[str, Any], ...]:
    """The entries of ``suspbench/data/claims.yaml``, checked (each kind's fields present, ids unique)."""
    import yaml

    src = resources.files("suspbench").joinpath("data/claims.yaml")
    entries = yaml.safe_load(src.read_text(encoding="utf-8"))
    seen: set[str] = set()
    for i, e in enumerate(entries):
        where = f"data/claims.yaml[{i}]"
        if e.get("kind") not in KIND_FIELDS:
            raise ResultsError(f"{where}.kind", e.get("kind"), f"one of {', '.join(KIND_FIELDS)}")
        missing = [f for f in (*COMMON_FIELDS, *KIND_FIELDS[e["kind"]]) if f not in e]
        if missing:
            raise ResultsError(where, ",".join(missing), f"the fields of a '{e['kind']}' claim")
        if e["id"] in seen:
            raise ResultsError(f"{where}.id", e["id"], "a unique claim id")
        seen.add(e["id"])
    return tuple(entries)


class PaperNumbers(string.Formatter):
    """Placeholders of the paper's numbers: ``{imp[T NET METRIC]}`` (improvement %), ``{val[T NET
    METRIC]}`` (SI), ``{printed[T NET METRIC]}`` (as printed, with its unit), ``{label[NET]}``; any other
    field is looked up in the keywords."""

    def get_field(self, field_name: str, args: Any, kwargs: Any) -> tuple[Any, str]:
        head, _, rest = field_name.partition("[")
        key = rest.rstrip("]").split()
        if head == "label":
            return paper.NETWORK_LABELS[key[0]], field_name
        if head not in ("val", "imp", "printed"):
            return super().get_field(field_name, args, kwargs)
        table, network, metric = int(key[0]), key[1], key[2]
        if head == "val":
            return paper.paper_value(table, network, metric), field_name
        if head == "imp":
            return paper_improvement(table, network, metric), field_name
        t = paper.paper_table(table)
        r = t[(t["network"] == network) & (t["metric"] == metric)].iloc[0]
        return f"{r['value_printed']} {r['unit']}", field_name


def paper_improvement(table: int, network: str, metric: str) -> float:
    """The paper's improvement %: printed (Tables 6, 7), else from its printed values (Tables 3, 4)."""
    t = paper.paper_table(table)
    hit = t[(t["network"] == network) & (t["metric"] == metric)]
    printed = float(hit["improvement_pct"].iloc[0]) if len(hit) else math.nan
    return printed if not math.isnan(printed) else paper.paper_improvement(table, network, metric)


def claim_text(entry: Mapping[str, Any]) -> str:
    """A claim's text with its numbers filled in from the paper's tables.

    Examples
    --------
    >>> claim_text({"text": "{label[bridge_a]} reduces rear SWS by {imp[6 bridge_a sws_lr]:.1f} %"})
    'bridge (a) reduces rear SWS by 21.1 %'
    """
    return PaperNumbers().format(entry["text"])


# ---------------------------------------------------------------------------------------------- evidence
class Evidence:
    """Read-only access to a results directory, tolerant of missing networks and conditions."""

    def __init__(self, res: results.Results, label: str, cross: Evidence | None = None):
        self.res = res
        self.label = label
        #: an independent optimisation of the same experiment (the DE route of configs/paper.yaml), or None
        self.cross = cross
        try:
            self.groups = results.job_groups(res)
        except SuspbenchError:
            self.groups = pd.DataFrame(columns=["job_id", "group", "network", "seed", "objective", "rank"])
        self.best = self.groups[self.groups["rank"] == 0] if len(self.groups) else self.groups
        self.networks = tuple(n for n in paper.PAPER_NETWORKS if n in set(self.best["network"]))
        self._long: dict = {}

    def has(self, *networks: str) -> bool:
        return all(n in self.networks for n in networks)

    def condition(
        self, statistic: str, excitation: str, speed: float, calibrated: bool = False
    ) -> str | None:
        """The condition for a paper table; ``calibrated`` picks the one named ``calibration*``."""
        if self.best.empty:
            return None
        try:
            if not calibrated:
                return results.select_condition(self.res, statistic, excitation, speed)
            c = results.conditions(self.res)
            hit = c[c["condition"].str.startswith(results.CALIBRATION_PREFIX)]
            hit = hit[(hit["statistic"] == statistic) & (hit["excitation"] == excitation)]
            hit = hit[np.isclose(hit["speed_mps"].astype(float), speed, rtol=1e-6)]
            return str(hit["condition"].iloc[0]) if len(hit) else None
        except SuspbenchError:
            return None

    @functools.cached_property
    def cases(self) -> tuple[str, ...]:
        """Non-passive cases in the results: ``optimised`` and, if evaluated, ``configured`` (Table 2)."""
        present = set(self.res.metrics["case"])
        return tuple(c for c in results.CASES if c in present)

    def long(self, statistic: str, excitation: str, speed: float, case: str = "optimised", calibrated=False):
        key = (statistic, excitation, speed, case, calibrated)
        if key not in self._long:
            cond = self.condition(statistic, excitation, speed, calibrated)
            self._long[key] = (
                None
                if cond is None or case not in self.cases
                else results.metric_long(self.res, statistic, cond, list(PAPER_METRICS), case=case)
            )
        return self._long[key]

    def row(self, network, metric, statistic, excitation, speed, case="optimised", calibrated=False):
        lg = self.long(statistic, excitation, speed, case, calibrated)
        if lg is None:
            return None
        hit = lg[(lg["group"] == network) & (lg["metric"] == metric)]
        return None if hit.empty else hit.iloc[0]

    def improvement(self, network, metric, statistic, excitation, speed, case="optimised"):
        r = self.row(network, metric, statistic, excitation, speed, case)
        return None if r is None or pd.isna(r["improvement_pct"]) else float(r["improvement_pct"])

    def passive(self, metric: str, statistic: str, excitation: str, speed: float, calibrated=False):
        lg = self.long(statistic, excitation, speed, calibrated=calibrated)
        if lg is None or lg.empty:
            return None
        hit = lg[lg["metric"] == metric]
        return None if hit.empty else float(hit["passive"].iloc[0])

    def objective(self, network: str) -> float | None:
        hit = self.best[self.best["network"] == network]
        if hit.empty or pd.isna(hit["objective"].iloc[0]):
            return None
        return float(hit["objective"].iloc[0])

    def _best_job(self, best: pd.DataFrame, column: str) -> Any:
        """``column`` of jobs.parquet for the first job of ``best``; None without either."""
        if best.empty or column not in self.res.jobs.columns:
            return None
        jobs = self.res.jobs.set_index(self.res.jobs["job_id"].astype(str))
        return jobs.loc[best["job_id"].iloc[0], column]

    def degenerate(self, network: str) -> str | None:
        """The optimiser's degeneracy flag of the network's best job ("network port shorted ...")."""
        v = self._best_job(self.best[self.best["network"] == network], "degenerate")
        return v if isinstance(v, str) and v else None

    def parameters(self) -> pd.DataFrame | None:
        try:
            return results.parameter_long(self.res)
        except SuspbenchError:
            return None

    @functools.cached_property
    def config(self) -> dict | None:
        """The resolved config of the first best job (configs differ between jobs only in swept fields)."""
        text = self._best_job(self.best, "config_json")
        try:
            cfg = json.loads(text) if isinstance(text, str) else None
        except ValueError:
            return None
        return cfg if isinstance(cfg, dict) else None

    def cmd(self, args: str) -> str:
        return f"suspbench {args.replace('{dir}', self.label)}"


#: The evidence of a claim whose results are not in the directory (e.g. not the paper's experiment).
NO_EVIDENCE = "no evidence in these results"


def needs(what: str, ev: Evidence) -> str:
    return f"{NO_EVIDENCE}: needs {what} in {ev.label} (the paper's experiment: `make reproduce`)"


def _degenerate_note(ev: Evidence, networks) -> str:
    flagged = [n for n in networks if ev.degenerate(n)]
    if not flagged:
        return ""
    return f"; degenerate optimum for {', '.join(flagged)}: {ev.degenerate(flagged[0])}"


# ------------------------------------------------------------------------------- physics evidence
@functools.cache
def degrees() -> dict[str, dict[str, int]]:
    """Per network: unreduced/reduced degree of Z(s) at Table 2's values and the max over random values."""
    from suspbench.physics import library, netlist

    rng = np.random.default_rng(RANDOM_SEED)
    out = {}
    for name in paper.PAPER_NETWORKS:
        d = library.NETWORKS[name]
        net = netlist.parse_netlist(d.netlist, port=d.port)
        z = netlist.rational_impedance(net, PAPER_VALUES[name])
        rand = []
        for _ in range(RANDOM_SETS):
            v = {e: float(np.exp(rng.uniform(np.log(a), np.log(b)))) for e, (a, b) in RANDOM_BOUNDS.items()}
            rand.append(netlist.rational_impedance(net, v).degree)
        out[name] = {
            "unreduced": max(len(z.trimmed().num), len(z.trimmed().den)) - 1,
            "reduced": z.degree,
            "random_max": max(rand),
        }
    return out


@functools.cache
def eq9_check(network: str = "bridge_a") -> dict[str, float]:
    """Paper Eqs. 9-10 at Table 2's values against our nodal admittance, and their common factor."""
    from suspbench.physics import library, netlist

    vals = PAPER_VALUES[network]
    R1, R2, R3, C1, L1 = (vals[e] for e in ("R1", "R2", "R3", "C1", "L1"))
    adm_num, adm_den = library.paper_eq10(R1, R2, R3, C1, L1)
    eq9 = netlist.Rational(np.array(adm_num), np.array(adm_den))  # 1/Z
    d = library.NETWORKS[network]
    net = netlist.parse_netlist(d.netlist, port=d.port)
    s = 2j * np.pi * np.geomspace(0.01, 1e4, 200)
    ours = np.asarray(netlist.admittance(net, vals, s)).reshape(-1)
    rel = float(np.max(np.abs(eq9(s) / ours - 1.0)))
    # the common factor C1 L1 s^2 + C1 R1 s + 1 (see the physics facts): both quartics vanish at its roots,
    # measured relative to the size of their terms there
    roots = np.roots([C1 * L1, C1 * R1, 1.0])

    def rel_at_roots(c: np.ndarray) -> float:
        k = np.arange(len(c))[::-1]
        return float(max(abs(np.polyval(c, r)) / np.sum(np.abs(c) * abs(r) ** k) for r in roots))

    return {
        "max_rel_diff": rel,
        "printed_degree": 4,
        "reduced_degree": eq9.degree,
        "factor_remainder": max(rel_at_roots(eq9.num), rel_at_roots(eq9.den)),
    }


# ---------------------------------------------------------------------------------------------- evaluators
Evaluator = Callable[[Evidence, Mapping[str, Any]], tuple[str, str, str]]  # -> verdict, evidence, command


def eval_ranking(ev: Evidence, c: Mapping[str, Any]) -> tuple[str, str, str]:
    winner, others = c["winner"], tuple(c["others"])
    cmd = ev.cmd("compare {dir} --table objective")
    present = [o for o in others if ev.has(o)]
    if not ev.has(winner) or not present:
        return PENDING, needs(f"{winner} and at least one of {', '.join(others)}", ev), cmd
    objs = {n: ev.objective(n) for n in (winner, *present)}
    if any(v is None for v in objs.values()):
        return PENDING, needs("objective values", ev), cmd
    ok = all(objs[winner] < objs[o] - OBJ_EPS for o in present)
    shown = ", ".join(f"{n} {objs[n]:.6g}" for n in (winner, *present))
    missing = [o for o in others if o not in present]
    extra = f"; not run: {', '.join(missing)}" if missing else ""
    extra += _degenerate_note(ev, (winner, *present))
    cross = ev.cross
    if cross is not None and cross.has(winner) and all(cross.has(o) for o in present):
        cobj = {n: cross.objective(n) for n in (winner, *present)}
        if all(v is not None for v in cobj.values()):
            cok = all(cobj[winner] < cobj[o] - OBJ_EPS for o in present)
            extra += (
                f"; cross-check {cross.label} (independent optimiser): "
                + ", ".join(f"{n} {cobj[n]:.6g}" for n in (winner, *present))
                + ("" if cok else " -- it does not confirm the ranking")
            )
            if ok and not cok:
                extra += (
                    "; the two optimisers disagree, so the ranking reflects which optimiser found a "
                    "narrow basin, not the networks"
                )
            ok = ok and cok
            cmd += "; " + cross.cmd("compare {dir} --table objective")
    evidence = (
        f"Eq. 13 objective on the optimisation road (lower = better; differences under {OBJ_EPS:g} are "
        f"ties, within the optimisers' spread and the evaluator's accuracy): {shown}{extra}"
    )
    if "paper_objective" in c:
        t = int(c["paper_objective"])
        pe = {n: paper_eq13(t, n) for n in (winner, *others)}
        evidence += f"; the paper's own Table {t} gives " + ("Eq. 13 = " if "paper_lower" in c else "")
        evidence += ", ".join(f"{n} {v:.4f}" for n, v in pe.items())
        if "paper_lower" in c:
            m = c["paper_lower"]
            lower = [o for o in others if paper.paper_value(t, o, m) < paper.paper_value(t, winner, m)]
            if lower:
                lo = " and ".join(f"({o[-1]})" for o in lower)
                vals = " and ".join(dict.fromkeys(f"{paper.paper_value(t, o, m):.4g}" for o in lower))
                what = m.split("_")[0]
                evidence += (
                    f" (but {lo} have the lower {what} RMS, {vals} vs {paper.paper_value(t, winner, m):.4g})"
                )
    return (REPRODUCED if ok else NOT_REPRODUCED), evidence, cmd


def paper_eq13(table: int, network: str) -> float:
    """Eq. 13 from the paper's own Table 3/4 values (right = left by symmetry)."""
    t = {
        m: paper.paper_value(table, network, m) / paper.paper_value(table, "passive", m)
        for m in PAPER_METRICS
    }
    return t["body_acc"] + 2 * t["sws_lr"] + 2 * t["dtl_lr"]


def eval_improvement(ev: Evidence, c: Mapping[str, Any]) -> tuple[str, str, str]:
    network, metric, table = c["network"], c["metric"], int(c["table"])
    statistic, excitation, speed = paper.table_condition(table)
    published = paper.paper_improvement(table, network, metric)
    cmd = ev.cmd(f"compare {{dir}} --table {statistic} --speed {speed:.6g} --paper")
    ours = ev.improvement(network, metric, statistic, excitation, speed)
    if ours is None:
        return PENDING, needs(f"{network} on {excitation} at {speed:.4g} m/s", ev), cmd
    ok = improvement_ok(ours, published)
    evidence = (
        f"ours (optimised) {pct(ours)} vs paper {published:.1f} % (criterion: same sign, within "
        f"{max(TOL_PP, TOL_REL * abs(published)):.1f} points)"
    )
    t2 = ev.improvement(network, metric, statistic, excitation, speed, "configured")
    if t2 is not None:
        evidence += f"; with Table 2's values in our model: {pct(t2)}"
    evidence += _degenerate_note(ev, (network,))
    return (REPRODUCED if ok else NOT_REPRODUCED), evidence, cmd


def eval_sign(ev: Evidence, c: Mapping[str, Any]) -> tuple[str, str, str]:
    networks, metrics, worse = tuple(c["networks"]), tuple(c["metrics"]), bool(c["worse"])
    statistic, excitation, speed = paper.table_condition(int(c["table"]))
    cmd = ev.cmd(f"compare {{dir}} --table {statistic} --speed {speed:.6g}")
    present = [n for n in networks if ev.has(n)]
    vals = {(n, m): ev.improvement(n, m, statistic, excitation, speed) for n in present for m in metrics}
    if not present or any(v is None for v in vals.values()):
        return PENDING, needs(f"{', '.join(networks)} at {speed:.4g} m/s", ev), cmd
    ok = all((v <= -EPS_PP) if worse else (v >= EPS_PP) for v in vals.values())
    shown = ", ".join(f"{n} {m} {pct(v)}" for (n, m), v in vals.items())
    t2 = {k: ev.improvement(*k, statistic, excitation, speed, "configured") for k in vals}
    extra = ""
    if all(v is not None for v in t2.values()) and "configured" in ev.cases:
        extra = "; with Table 2's values: " + ", ".join(f"{n} {m} {pct(v)}" for (n, m), v in t2.items())
    evidence = f"ours, optimised (impr. %): {shown}{extra}{_degenerate_note(ev, present)}"
    return (REPRODUCED if ok else NOT_REPRODUCED), evidence, cmd


def eval_rear_vs_front(ev: Evidence, c: Mapping[str, Any]) -> tuple[str, str, str]:
    table = int(c["table"])
    statistic, excitation, speed = paper.table_condition(table)
    cmd = ev.cmd(f"compare {{dir}} --table {statistic} --speed {speed:.6g} --networks bridge_a")
    imp = {
        m: ev.improvement("bridge_a", m, statistic, excitation, speed)
        for m in ("sws_lf", "dtl_lf", "sws_lr", "dtl_lr")
    }
    pub = paper.paper_table(table).set_index(["network", "metric"])["improvement_pct"]
    pshown = ", ".join(f"{m} {pub[('bridge_a', m)]:.1f} %" for m in imp)
    if any(v is None for v in imp.values()):
        return PENDING, needs(f"bridge_a on {excitation} at {speed:.4g} m/s", ev), cmd
    ok = imp["sws_lr"] > imp["sws_lf"] + EPS_PP and imp["dtl_lr"] > imp["dtl_lf"] + EPS_PP
    shown = ", ".join(f"{m} {pct(v)}" for m, v in imp.items()) + _degenerate_note(ev, ("bridge_a",))
    evidence = f"in simulation (the road test itself is not testable here): ours {shown}; road test {pshown}"
    return (REPRODUCED if ok else NOT_REPRODUCED), evidence + _virtual_test(c), cmd


def _virtual_test(c: Mapping[str, Any]) -> str:
    """What a single 10 s test would show in our model (the virtual road test's committed evidence)."""
    from suspbench.roadtest import CLAIMS as ROADTEST_CLAIMS
    from suspbench.roadtest import paper_claim_evidence

    if c["id"] not in ROADTEST_CLAIMS:
        return ""
    return "; virtual road test: " + paper_claim_evidence(c["id"])["text"]


def eval_road_test(ev: Evidence, c: Mapping[str, Any]) -> tuple[str, str, str]:
    table = int(c["table"])
    statistic, excitation, speed = paper.table_condition(table)
    parts = []
    for m in PAPER_METRICS:
        o = ev.improvement("bridge_a", m, statistic, excitation, speed)
        parts.append(f"{m} {pct(o)}")
    if not ev.has("bridge_a") or ev.long(statistic, excitation, speed) is None:
        parts = [needs(f"bridge_a on {excitation} at {speed:.4g} m/s", ev)]
    chk = paper.improvement_check(table)
    off = chk[~chk["naive_ok"]]
    own = (
        "; paper's arithmetic: "
        + ", ".join(
            f"{r.metric} printed {r.printed_pct:.1f} % vs {r.naive_pct:.1f} % from the printed values"
            for r in off.itertuples()
        )
        if len(off)
        else "; the printed percentages agree with (passive - new)/passive of the printed values"
    )
    sim = "our simulation of the same condition (impr. %): " + ", ".join(parts)
    cmd = ev.cmd(
        f"metrics MEASURED.csv --compare {{dir}}  # with the test data; ours: compare {{dir}} "
        f"--table {statistic} --speed '20 km/h' --paper"
    )
    return NOT_TESTABLE, f"road test on the authors' vehicle; {sim}{own}{_virtual_test(c)}", cmd


def eval_dominates(ev: Evidence, c: Mapping[str, Any]) -> tuple[str, str, str]:
    winner, loser = c["winner"], c["loser"]
    cmd = ev.cmd(c["command"]) if "command" in c else ev.cmd("compare {dir}")
    if not ev.has(winner, loser):
        return PENDING, needs(f"{winner} and {loser}", ev), cmd
    wins = []
    for table in c["tables"]:
        stat, exc, sp_ = paper.table_condition(int(table))
        if ev.long(stat, exc, sp_) is None:
            return PENDING, needs("random 20 m/s and pulse 20 km/h conditions", ev), cmd
        n = k = 0
        for m in PAPER_METRICS:
            a = ev.improvement(winner, m, stat, exc, sp_)
            d = ev.improvement(loser, m, stat, exc, sp_)
            if a is None or d is None:  # e.g. roll on a pulse equal on both tracks: numerically zero
                continue
            k += 1
            n += a > d + EPS_PP
        wins.append((stat, n, k))
    ok = all(k and n > k / 2 for _, n, k in wins)
    shown = "; ".join(
        f"{'random RMS' if s == 'rms' else 'pulse p2p'}: ({winner[-1]}) better on {n} of {k}"
        for s, n, k in wins
    )
    evidence = f"{shown} metrics (criterion: a majority in both, by more than {EPS_PP} points)"
    return (REPRODUCED if ok else NOT_REPRODUCED), evidence, cmd


def eval_equation(ev: Evidence, c: Mapping[str, Any]) -> tuple[str, str, str]:
    eq9 = eq9_check(c["network"])
    ok = eq9["max_rel_diff"] < 1e-9
    evidence = (
        f"Eqs. 9-10 at Table 2's values vs our nodal analysis, 0.01 Hz-10 kHz: max relative difference "
        f"{eq9['max_rel_diff']:.1e}"
    )
    return (REPRODUCED if ok else NOT_REPRODUCED), evidence, c.get("command", "")


def eval_degree(ev: Evidence, c: Mapping[str, Any]) -> tuple[str, str, str]:
    deg = degrees()
    nets = tuple(c["networks"])
    cmd = c.get("command", "")
    if "versus" in c:
        bmax = max(deg[n]["random_max"] for n in nets)
        smax = max(deg[n]["random_max"] for n in c["versus"])
        evidence = (
            f"largest reduced degree over {RANDOM_SETS} random value sets: bridges {bmax}, "
            f"series-parallel {smax}"
        )
        return (REPRODUCED if bmax > smax else NOT_REPRODUCED), evidence, cmd
    want = int(c["degree"])
    top = max(deg[n]["random_max"] for n in nets)
    at_t2 = ", ".join(f"({n[-1]}) {deg[n]['reduced']}" for n in nets)
    if c.get("exactly"):
        ok = all(deg[n]["random_max"] == want for n in nets)
        return (REPRODUCED if ok else NOT_REPRODUCED), f"degree of Z(s) for {c['reading']}: {at_t2}", cmd
    if c.get("eq9_factor"):  # the paper's own quartics reduce: say why
        eq9 = eq9_check(nets[0])
        d = deg[nets[0]]
        evidence = (
            f"Eq. 9's quartics share the factor C1 L1 s^2 + C1 R1 s + 1 (both vanish at its roots to "
            f"{eq9['factor_remainder']:.0e} relative); reduced degree {eq9['reduced_degree']}; "
            f"our Z_a(s) has degree {d['reduced']} at Table 2's values and at most {d['random_max']} over "
            f"{RANDOM_SETS} random value sets (one L and one C allow at most degree 2)"
        )
        return (NOT_REPRODUCED if d["reduced"] < want else REPRODUCED), evidence, cmd
    evidence = (
        f"degree of Z(s) for {c['reading']}: {at_t2} at Table 2's values, at most {top} over random values"
    )
    return (NOT_REPRODUCED if top < want else REPRODUCED), evidence, cmd


def eval_parameters(ev: Evidence, c: Mapping[str, Any]) -> tuple[str, str, str]:
    cmd = ev.cmd(c["command"]) if "command" in c else ev.cmd("compare {dir} --table parameters --paper")
    pl = ev.parameters()
    if pl is None or pl.empty:
        return PENDING, needs("optimised parameters", ev), cmd
    worst: dict[str, float] = {}
    for r in paper.paper_table(int(c["table"])).itertuples():
        hit = pl[(pl["group"] == r.network) & (pl["element"] == r.metric)]
        if not hit.empty:
            d = abs(float(hit["value"].iloc[0]) / r.value - 1.0) * 100.0
            worst[r.network] = max(worst.get(r.network, 0.0), d)
    ok = bool(worst) and all(v <= PARAM_TOL_PCT for v in worst.values())
    shown = ", ".join(f"{n} {v:.0f} %" for n, v in worst.items())
    evidence = f"largest |Δ| of an element value per network: {shown} (criterion {PARAM_TOL_PCT:.0f} %)"
    return (REPRODUCED if ok else NOT_REPRODUCED), evidence, cmd


#: kind -> evaluator(evidence, entry) -> (verdict, evidence text, command)
EVALUATORS: dict[str, Evaluator] = {
    "ranking": eval_ranking,
    "improvement": eval_improvement,
    "sign": eval_sign,
    "rear_vs_front": eval_rear_vs_front,
    "dominates": eval_dominates,
    "road_test": eval_road_test,
    "equation": eval_equation,
    "degree": eval_degree,
    "parameters": eval_parameters,
}
assert set(EVALUATORS) == set(KIND_FIELDS)


def evaluate(ev: Evidence, entries: tuple[Mapping[str, Any], ...] | None = None) -> list[Claim]:
    """Every claim of the data file (or ``entries``) evaluated against ``ev``, in the file's order."""
    out = []
    for c in entries if entries is not None else load_claims():
        verdict, evidence, cmd = EVALUATORS[c["kind"]](ev, c)
        out.append(Claim(str(c["id"]), c["where"], claim_text(c), verdict, evidence, cmd))
    return out

"""The virtual road test: N test pairs through the runner, and what a single test can show.

``suspbench roadtest CONFIG`` simulates the paper's measurement protocol (Section 5: 10 s at 0.005 s,
20 km/h, class C, "the same road section") N times for the passive car and the candidate (the config's
``suspension.values``, or an optimised result of a results directory).  One run = one job of the
runner (:func:`run_job`, physics in :mod:`suspbench.physics.roadtest`), so runs are parallel,
resumable and seeded like any sweep: run r of seed S has the random streams ``SeedSequence([S, r])``,
whatever the number of workers.  Parts and Parquet tables go to the results directory as usual
(``metrics.parquet``: one row per run, case, excitation and metric; ``jobs.parquet``: the run index in
``sweep.run``).

Statistics (:func:`summarise`), per metric, with improvement % = (passive - candidate) / passive x 100
(the paper's sign: positive = better) of each test pair:

* ``expected_pct``: the stationary improvement, from the spectral evaluator (random road) or the
  noise-free pulse at the nominal speed on the config's pulse step (pulse);
* ``mean_pct``, ``sd_pct`` (ddof 1), ``p05_pct``, ``p95_pct`` of the single-pair improvements;
* ``sign_probability``: the fraction of single tests whose improvement has the sign of
  ``expected_pct`` (null if that is 0);
* ``runs_for_power80``: runs per car (test pairs) for a two-sided one-sample t-test of the mean
  improvement at 5 % to detect ``expected_pct`` with 80 % power (:func:`runs_for_power`), with the
  Monte-Carlo ``sd_pct`` as the single-pair scatter;
* ``paper_pct``, ``paper_percentile``, ``runs_for_power80_paper``: the paper's claimed improvement
  (Table 6 random, Table 7 pulse; read from ``data/paper_tables.csv``), the percentage of our single
  tests at or below it, and the runs needed to detect it with our scatter.

A metric whose passive value is a numerical zero (roll on a pulse that both tracks get) has no
improvement: its statistics are null.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from suspbench.errors import ResultsError
from suspbench.physics.metrics import LABELS, METRICS, PAPER_METRICS, UNITS

KIND = "roadtest"
JOB_FN = "suspbench.roadtest:run_job"
EXCITATIONS: tuple[str, ...] = ("random", "pulse")
CONDITIONS: dict[str, str] = {"random": "roadtest_random", "pulse": "roadtest_pulse"}
STATISTIC: dict[str, str] = {"random": "rms", "pulse": "p2p"}
PAPER_TABLE: dict[str, int] = {"random": 6, "pulse": 7}
#: The JSON fields of one metric, in order (``--json``).
FIELDS: tuple[str, ...] = (
    "expected_pct",
    "mean_pct",
    "sd_pct",
    "p05_pct",
    "p95_pct",
    "sign_probability",
    "runs_for_power80",
    "paper_pct",
    "paper_percentile",
    "runs_for_power80_paper",
)
#: Passive values below this fraction of the largest value of the statistic are numerical zeros.
ZERO_FRACTION = 1e-9
ALPHA = 0.05
POWER = 0.8
#: Above this many runs the normal approximation is used (the t correction is < 1 run there).
_T_SEARCH_LIMIT = 100_000


# ------------------------------------------------------------------------------------------- power
def runs_for_power(
    delta: float | None, sd: float | None, alpha: float = ALPHA, power: float = POWER
) -> int | None:
    """Smallest number of test pairs n for a two-sided one-sample t-test (level ``alpha``) of the mean
    single-pair improvement to reach ``power`` when its true mean is ``delta`` and its sd is ``sd``.

    Power = P(|T| > t_{1-alpha/2, n-1}) with T noncentral t (n - 1 degrees of freedom, noncentrality
    delta sqrt(n) / sd).  ``sd == 0`` (a noise-free test) needs 1 run; ``delta == 0`` can't be detected
    (None).  Known values (Cohen's tables, G*Power): d = delta / sd = 0.5 -> 34, 0.8 -> 15, 1 -> 10.
    """
    if delta is None or sd is None or not (math.isfinite(delta) and math.isfinite(sd)):
        return None
    if delta == 0:
        return None
    if sd == 0:
        return 1
    from scipy import stats

    d = abs(delta) / sd
    z = stats.norm.ppf(1 - alpha / 2) + stats.norm.ppf(power)
    n = max(2, math.ceil((z / d) ** 2))  # the normal approximation never over-estimates n
    if n > _T_SEARCH_LIMIT:
        return n

    def pw(k: int) -> float:
        df, nc = k - 1, d * math.sqrt(k)
        tc = stats.t.ppf(1 - alpha / 2, df)
        return float(stats.nct.sf(tc, df, nc) + stats.nct.cdf(-tc, df, nc))

    while pw(n) < power:
        n += 1
    return n


# ---------------------------------------------------------------------------------------- the jobs
def canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def road_test_spec(
    cfg, protocol, seed: int, values: Mapping[str, float] | None = None, case: str = "configured"
):
    """The plain description of a road test (everything but the run index).

    ``cfg`` is a single-job :class:`~suspbench.config.schema.Config`; ``values`` override the candidate's
    element values (``case = "optimised"`` for an optimised result).
    """
    exp = cfg.model_dump(mode="json")
    exp.pop("sweep", None)
    exp["zip"] = []
    return {
        "kind": KIND,
        "experiment": exp,
        "protocol": protocol.to_dict(),
        "seed": int(seed),
        "candidate": {"case": case, "values": {k: float(v) for k, v in (values or {}).items()}},
    }


def road_test_key(spec: Mapping[str, Any]) -> str:
    """12 hex digits over the physics version and the spec without the experiment's name."""
    from suspbench import PHYSICS_VERSION

    data = json.loads(canonical(spec))
    data["experiment"].pop("name", None)
    payload = f"suspbench-physics-{PHYSICS_VERSION}\n{KIND}\n{canonical(data)}"
    return hashlib.sha256(payload.encode()).hexdigest()[:12]


def build_jobs(spec: Mapping[str, Any], runs: int) -> list[dict]:
    """The runner jobs of runs 0 .. runs - 1: ``{"job_id": "rt-<key>-<run>", "config", "swept"}``."""
    if runs < 1:
        raise ResultsError("--runs", runs, "at least 1 run")
    key = road_test_key(spec)
    return [
        {"job_id": f"rt-{key}-{r:06d}", "config": {**spec, "run": r}, "swept": {"run": r}}
        for r in range(runs)
    ]


@functools.lru_cache(maxsize=4)
def _prepared(spec_json: str):
    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config
    from suspbench.physics import roadtest as rt

    spec = json.loads(spec_json)
    exp = build_experiment(Config.model_validate(spec["experiment"]))
    protocol = rt.Protocol(**spec["protocol"])
    values = spec["candidate"]["values"]
    candidate = exp.car.with_values(values) if values else exp.car
    cars = (rt.prepare_car(exp.passive, protocol.dt), rt.prepare_car(candidate, protocol.dt))
    return exp, protocol, cars


def run_job(job: Mapping[str, Any]) -> dict:
    """The runner's job function: one test pair (random road and pulse), as metrics rows."""
    from suspbench.config.build import road_class_label
    from suspbench.physics import roadtest as rt

    spec = dict(job["config"])
    run = int(spec.pop("run"))
    exp, protocol, cars = _prepared(canonical(spec))
    out = rt.simulate_pair(cars, exp.road, exp.pulse, protocol, spec["seed"], run)
    case = spec["candidate"]["case"]
    rows = []
    for excitation, key in (("random", "rms"), ("pulse", "p2p")):
        res = out[excitation]
        vals, speeds = res[key], res["speed"]
        for i, m in enumerate(METRICS):
            p = float(vals[0, i])
            for k, c in enumerate(("passive", case)):
                v = float(vals[k, i])
                rows.append(
                    {
                        "case": c,
                        "condition": CONDITIONS[excitation],
                        "excitation": excitation,
                        "road_class": road_class_label(exp.config) if excitation == "random" else None,
                        "speed_mps": float(speeds[k]),
                        "metric": m,
                        "statistic": key,
                        "unit": UNITS[m],
                        "value": v,
                        "change_pct": None if k == 0 or p == 0 else 100.0 * (v - p) / p,
                    }
                )
    return {
        "job": {
            "job_id": job["job_id"],
            "status": "done",
            "seed": int(spec["seed"]),
            "method": KIND,
            "network": exp.network,
            "layout": exp.layout,
        },
        "metrics": rows,
    }


# ------------------------------------------------------------------------------ options and running
def parse_option(text: str, dimension: str, option: str, positive: bool = False) -> float:
    """A CLI quantity (``"10 s"``, ``"200Hz"``, ``"1 km/h"``; a bare number is SI) -> SI float."""
    from suspbench.config.quantities import parse_quantity

    return parse_quantity(text, dimension, option, positive=positive, nonnegative=not positive)


def parse_sensor_noise(items: Sequence[str] | None) -> dict[str, float]:
    """``["body_acc=0.01 m/s^2,sws_lr=1 mm"]`` -> ``{"body_acc": 0.01, "sws_lr": 0.001}`` (sd, SI)."""
    from suspbench.config.quantities import UnitSyntaxError, parse_text, parse_unit

    out: dict[str, float] = {}
    for item in items or []:
        for part in item.split(","):
            part = part.strip()
            if not part:
                continue
            metric, sep, value = (x.strip() for x in part.partition("="))
            if not sep or metric not in METRICS or not value:
                raise ResultsError(
                    "--sensor-noise",
                    part,
                    f"METRIC=SD, e.g. body_acc=0.01 m/s^2; metrics: {', '.join(METRICS)}",
                )
            expected_text = f"a noise sd >= 0 in units of {UNITS[metric]}, e.g. {metric}=0.01 {UNITS[metric]}"
            try:
                si, dim = parse_text(value)
            except (UnitSyntaxError, ValueError, ZeroDivisionError, OverflowError):
                raise ResultsError(f"--sensor-noise {metric}", value, expected_text) from None
            if (dim is not None and dim != parse_unit(UNITS[metric])[1]) or not (
                math.isfinite(si) and si >= 0
            ):
                raise ResultsError(f"--sensor-noise {metric}", value, expected_text)
            if metric in out:
                raise ResultsError("--sensor-noise", part, f"each metric once ({metric} is given twice)")
            out[metric] = si
    return out


def make_protocol(
    duration: str = "10 s",
    rate: str = "200 Hz",
    pairing: str = "same-section",
    speed_jitter: str = "0 km/h",
    offset_jitter: str = "0 m",
    sensor_noise: Sequence[str] | None = None,
    run_in: str = "10 s",
):
    """A :class:`~suspbench.physics.roadtest.Protocol` from option strings (one-line errors)."""
    from suspbench.physics.roadtest import PAIRINGS, Protocol

    if pairing not in PAIRINGS:
        raise ResultsError("--pairing", pairing, f"one of {', '.join(PAIRINGS)}")
    proto = Protocol(
        duration=parse_option(duration, "time", "--duration", positive=True),
        rate=parse_option(rate, "frequency", "--rate", positive=True),
        pairing=pairing,
        speed_jitter=parse_option(speed_jitter, "speed", "--speed-jitter"),
        offset_jitter=parse_option(offset_jitter, "length", "--offset-jitter"),
        sensor_noise=parse_sensor_noise(sensor_noise),
        run_in=parse_option(run_in, "time", "--run-in"),
    )
    if proto.samples * proto.dt > 3600 or proto.samples > 2_000_000:
        raise ResultsError("--duration", duration, "at most an hour and 2e6 samples per run")
    return proto


def optimised_values(results_dir: str | Path, network: str) -> tuple[dict[str, float], str]:
    """The optimised element values (SI) of ``network``'s best job in a results directory, and its id."""
    from suspbench.report import results

    res, _ = results.load_view(results_dir)  # a study's folder: its primary route
    groups = results.job_groups(res, [network])
    best = groups[groups["rank"] == 0]
    if len(best) != 1:
        raise ResultsError(
            "--from",
            str(results_dir),
            f"one group of {network} jobs (found {len(best)}: {', '.join(best['group'])})",
        )
    jid = str(best["job_id"].iloc[0])
    p = res.parameters[res.parameters["job_id"].astype(str) == jid]
    return {str(e): float(v) for e, v in zip(p["element"], p["value"], strict=True)}, jid


def prepare(
    config: str | Path,
    overrides: Sequence[str] = (),
    *,
    protocol,
    seed: int = 0,
    job: str | None = None,
    from_dir: str | Path | None = None,
    network: str | None = None,
) -> tuple[dict, Any]:
    """The road-test spec of CONFIG (one of its jobs) and that job's :class:`Config`.

    The candidate is the config's strut with its own values, or with the optimised values of
    ``from_dir`` (the best job of the config's network, or of ``network``).
    """
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand

    cfg = load_config(config, list(overrides))
    jobs = expand(cfg)
    ids = ", ".join(f"{j.job_id} ({j.config.suspension.network_name})" for j in jobs[:8])
    if job is not None:
        jobs = [j for j in jobs if j.job_id.startswith(job) or j.config.suspension.network_name == job]
        if len(jobs) != 1:
            raise ResultsError("--job", job, f"the id (or unique prefix) or network of one job: {ids}")
    elif len(jobs) != 1:
        raise ResultsError(
            str(config), f"{len(jobs)} jobs", f"one job: pick it with --job ID or NETWORK ({ids})"
        )
    jcfg = jobs[0].config
    net = network or jcfg.suspension.network_name
    if network is not None and from_dir is None:
        raise ResultsError("--network", network, "to be used with --from results/DIR")
    values, case = None, "configured"
    if from_dir is not None:
        values, _ = optimised_values(from_dir, net)
        if net != jcfg.suspension.network_name:
            raise ResultsError("--network", net, f"the config's network {jcfg.suspension.network_name}")
        case = "optimised"
    build_experiment(jcfg)  # bad physics fails here, once, not in every job
    return road_test_spec(jcfg, protocol, seed, values, case), jcfg


def default_out(cfg, spec: Mapping[str, Any] | None = None) -> Path:
    """``results/<name>-roadtest`` for a test at the default settings; with ``spec`` (a test whose
    settings differ), ``results/<name>-roadtest-<its key>``: tests of different settings never share a
    default folder."""
    if spec is None:
        return Path("results") / f"{cfg.name}-roadtest"
    return Path("results") / f"{cfg.name}-roadtest-{road_test_key(spec)}"


def run(
    spec: Mapping[str, Any], runs: int, out_dir: str | Path, workers: int | None = None, quiet: bool = False
):
    """Run (or resume) ``runs`` test pairs of ``spec`` into ``out_dir``; returns the runner's summary."""
    from suspbench.runner.run import run_jobs

    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ResultsError("--out", str(out_dir), "a directory, not a file")
    key = road_test_key(spec)
    others = [k for k in road_test_keys(out_dir) if k != key]
    if others:
        raise ResultsError(
            "--out",
            str(out_dir),
            f"a directory without other road tests (it holds test {others[0]}); use another --out",
        )
    try:
        (out_dir / "parts").mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ResultsError("--out", str(out_dir), f"a writable directory ({err.strerror})") from None
    return run_jobs(build_jobs(spec, runs), out_dir, fn=JOB_FN, workers=workers, quiet=quiet)


# ----------------------------------------------------------------------------------- reading results
def load_runs(out_dir: str | Path, key: str | None = None, runs: int | None = None):
    """(spec, frame) of the road test in ``out_dir``: one row per (run, excitation, metric) with
    columns passive, candidate (SI) and improvement_pct.  ``key``: the test to read if the directory
    holds several (else it must hold exactly one); ``runs``: only runs 0 .. runs - 1."""
    import pandas as pd

    from suspbench.runner.store import load_parts

    out_dir = Path(out_dir)
    if not (out_dir / "parts").is_dir():
        raise ResultsError(str(out_dir), "no parts/ directory", "the results directory of a road test")
    parts = {k: p for k, p in load_parts(out_dir).items() if p["job"]["status"] == "done"}
    tests: dict[str, dict] = {}
    for jid, p in parts.items():
        cfg = p.get("config") or {}
        if cfg.get("kind") != KIND:
            continue
        tests.setdefault(jid.split("-")[1], {})[jid] = p
    if not tests:
        raise ResultsError(str(out_dir), "no road-test runs", "a directory written by 'suspbench roadtest'")
    if key is None:
        if len(tests) > 1:
            raise ResultsError(
                str(out_dir), f"{len(tests)} different road tests", "one test per directory (or a key)"
            )
        key = next(iter(tests))
    if key not in tests:
        raise ResultsError(str(out_dir), key, f"one of the road tests in it: {', '.join(sorted(tests))}")
    chosen = tests[key]
    spec = dict(next(iter(chosen.values()))["config"])
    spec.pop("run", None)
    recs = []
    for p in chosen.values():
        run = int(p["config"]["run"])
        if runs is not None and run >= runs:
            continue
        by: dict[tuple[str, str], dict[str, float]] = {}
        for r in p["metrics"]:
            slot = "passive" if r["case"] == "passive" else "candidate"
            by.setdefault((r["excitation"], r["metric"]), {})[slot] = r["value"]
        for (exc, m), v in by.items():
            recs.append({"run": run, "excitation": exc, "metric": m, **v})
    df = pd.DataFrame.from_records(recs).sort_values(["excitation", "metric", "run"]).reset_index(drop=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        df["improvement_pct"] = 100.0 * (df["passive"] - df["candidate"]) / df["passive"]
    return spec, df


def road_test_keys(out_dir: str | Path) -> list[str]:
    """Keys of the road tests with parts in ``out_dir`` (empty if none)."""
    d = Path(out_dir) / "parts"
    if not d.is_dir():
        return []
    return sorted({p.stem.split("-")[1] for p in d.glob("rt-*-*.json")})


# --------------------------------------------------------------------------------------- statistics
def expected(spec: Mapping[str, Any]) -> dict[str, dict[str, float]]:
    """The stationary / nominal values ``{excitation: {"passive": {m: v}, "candidate": {m: v}}}`` (SI)."""
    from suspbench.physics import exact, timedomain

    exp, _, _ = _prepared(canonical(dict(spec)))
    values = spec["candidate"]["values"]
    cand = exp.car.with_values(values) if values else exp.car
    out: dict[str, dict[str, dict[str, float]]] = {"random": {}, "pulse": {}}
    for label, car in (("passive", exp.passive), ("candidate", cand)):
        r = exact.stationary_rms(car, exp.road, None, exp.config.evaluator)
        out["random"][label] = {m: float(np.asarray(r[m]).reshape(-1)[0]) for m in METRICS}
        out["pulse"][label] = dict(timedomain.pulse_p2p(car, exp.pulse, exp.pulse_dt))
    return out


def _improvement(p: float, c: float, scale: float) -> float | None:
    if not (math.isfinite(p) and math.isfinite(c)) or abs(p) <= ZERO_FRACTION * scale:
        return None
    return 100.0 * (p - c) / p


def paper_claims(excitation: str) -> dict[str, float]:
    """The paper's printed improvement % of bridge (a) per metric (Table 6 random, Table 7 pulse)."""
    from suspbench import paper

    df = paper.paper_table(PAPER_TABLE[excitation])
    df = df[(df["network"] == "bridge_a") & df["improvement_pct"].notna()]
    return {str(m): float(v) for m, v in zip(df["metric"], df["improvement_pct"], strict=True)}


def metric_stats(imp: np.ndarray, expected_pct: float | None, paper_pct: float | None = None) -> dict:
    """The statistics of one metric's single-pair improvements ``imp`` (%)."""
    imp = np.asarray(imp, dtype=float)
    out: dict[str, Any] = dict.fromkeys(FIELDS)
    out["expected_pct"] = expected_pct
    out["paper_pct"] = paper_pct
    if expected_pct is None or imp.size == 0 or not np.all(np.isfinite(imp)):
        return out
    if imp.size > 1 and np.ptp(imp) == 0.0:  # identical runs (no jitter or noise): exactly no scatter
        sd = 0.0
    else:
        sd = float(np.std(imp, ddof=1)) if imp.size > 1 else float("nan")
    out.update(
        mean_pct=float(np.mean(imp)),
        sd_pct=sd if math.isfinite(sd) else None,
        p05_pct=float(np.percentile(imp, 5)),
        p95_pct=float(np.percentile(imp, 95)),
    )
    if expected_pct != 0:
        out["sign_probability"] = float(np.mean(np.sign(imp) == np.sign(expected_pct)))
    sd_ok = out["sd_pct"]
    out["runs_for_power80"] = runs_for_power(expected_pct, sd_ok)
    if paper_pct is not None:
        out["paper_percentile"] = float(100.0 * (np.mean(imp < paper_pct) + 0.5 * np.mean(imp == paper_pct)))
        out["runs_for_power80_paper"] = runs_for_power(paper_pct, sd_ok)
    return out


def summarise(out_dir: str | Path, key: str | None = None, runs: int | None = None) -> dict:
    """The statistics of the road test in ``out_dir`` (the ``--json`` object).

    ``{"metrics": {name: {...}}, "pulse": {"metrics": {...}}, "runs", "protocol", ...}``: ``metrics`` is
    the random-road test, ``pulse.metrics`` the pulse test; the fields are :data:`FIELDS`.
    """
    spec, df = load_runs(out_dir, key, runs)
    exp_vals = expected(spec)
    exp_net = spec["experiment"]["suspension"].get("network")
    result: dict[str, Any] = {}
    for excitation in EXCITATIONS:
        ev = exp_vals[excitation]
        scale = max(abs(v) for v in ev["passive"].values())
        # the paper's road-test claims are for its bridge (a): another candidate has no counterpart
        claims = paper_claims(excitation) if _network_label(exp_net) == PAPER_DEVICE else {}
        sub = df[df["excitation"] == excitation]
        metrics = {}
        for m in METRICS:
            e = _improvement(ev["passive"][m], ev["candidate"][m], scale)
            imp = sub.loc[sub["metric"] == m, "improvement_pct"].to_numpy()
            st = metric_stats(imp, e, claims.get(m))
            st["unit"] = UNITS[m]
            st["expected_passive"] = ev["passive"][m]
            st["expected_candidate"] = ev["candidate"][m]
            vals = sub.loc[sub["metric"] == m, ["passive", "candidate"]].to_numpy()
            st["mean_passive"] = float(vals[:, 0].mean()) if len(vals) else None
            st["mean_candidate"] = float(vals[:, 1].mean()) if len(vals) else None
            metrics[m] = st
        result[excitation] = metrics
    exp = spec["experiment"]
    runs = int(df["run"].nunique())
    return {
        "metrics": result["random"],
        "pulse": {"metrics": result["pulse"]},
        "runs": runs,
        "seed": spec["seed"],
        "key": key or road_test_key(spec),
        "protocol": spec["protocol"],
        "candidate": {
            "case": spec["candidate"]["case"],
            "network": _network_label(exp["suspension"].get("network")),
            "values": spec["candidate"]["values"] or exp["suspension"].get("values", {}),
        },
        "road": exp["road"],
        "pulse_spec": exp["pulse"],
        "paper": "bridge (a), Tables 6 (random) and 7 (pulse), src/suspbench/data/paper_tables.csv",
        "sign": "improvement % = (passive - candidate) / passive x 100 (positive = better)",
    }


# ------------------------------------------------------------------------------------------- tables
#: The network the paper's road test (Tables 6 and 7) measured.
PAPER_DEVICE = "bridge_a"
#: A number of test pairs above this is shown as a bound: it means "not detectable in practice".
RUNS_SHOWN_MAX = 10_000


def _network_label(net: Any) -> str:
    """A candidate's network as a name: a built-in's name, an inline network's given name (or its
    netlist on one line), the passive strut's ``passive``."""
    if net is None:
        return "passive"
    if isinstance(net, str):
        return net
    if isinstance(net, Mapping):
        if net.get("name"):
            return str(net["name"])
        if net.get("netlist"):
            return "; ".join(line.strip() for line in str(net["netlist"]).splitlines() if line.strip())
        if net.get("positive_real"):
            return f"positive_real (degree {net['positive_real'].get('degree')})"
    return str(net)


def runs_text(n: int | None) -> str:
    """Test pairs per car as printed: ``-`` when no number of runs detects it, a bound above
    :data:`RUNS_SHOWN_MAX`."""
    if n is None:
        return "-"
    return f"> {RUNS_SHOWN_MAX:,}" if n > RUNS_SHOWN_MAX else f"{n:,}"


def summary_tables(s: Mapping[str, Any], metrics: Sequence[str] | None = None):
    """The summary as two :class:`~suspbench.report.tables.Table` (random road, pulse)."""
    from suspbench.report.tables import Column, Table

    metrics = list(metrics or PAPER_METRICS)
    p = s["protocol"]
    noise = ", ".join(f"{k} {v:g} {UNITS[k]}" for k, v in p["sensor_noise"].items()) or "none"
    cols = [
        Column("metric", "text"),
        Column("expected %", "pct"),
        Column("mean %", "pct"),
        Column("sd (points)", "pct"),
        Column("p05 %", "pct"),
        Column("p95 %", "pct"),
        Column("P(true sign)"),
        Column("runs/car 80 %", "text"),
    ]
    with_paper = any(
        st.get("paper_pct") is not None for b in (s["metrics"], s["pulse"]["metrics"]) for st in b.values()
    )
    if with_paper:
        cols += [
            Column("paper %", "pct"),
            Column("paper pctile", "pct"),
            Column("runs/car 80 % (paper)", "text"),
        ]
    tables = []
    for excitation, block in (("random", s["metrics"]), ("pulse", s["pulse"]["metrics"])):
        rows = []
        for m in metrics:
            st = block[m]
            rows.append(
                [
                    m,
                    st["expected_pct"],
                    st["mean_pct"],
                    st["sd_pct"],
                    st["p05_pct"],
                    st["p95_pct"],
                    st["sign_probability"],
                    runs_text(st["runs_for_power80"]),
                ]
                + (
                    [st["paper_pct"], st["paper_percentile"], runs_text(st["runs_for_power80_paper"])]
                    if with_paper
                    else []
                )
            )
        what = (
            f"RMS over {p['duration']:g} s at {p['rate']:g} Hz, {p['pairing']} pairing"
            if excitation == "random"
            else "peak-to-peak over the pulse"
        )
        notes = [
            f"{s['runs']} simulated test pairs (seed {s['seed']}); candidate: {s['candidate']['network']} "
            f"({s['candidate']['case']} values); {what}",
            f"speed jitter sd {p['speed_jitter'] * 3.6:g} km/h, start offset sd {p['offset_jitter']:g} m, "
            f"sensor noise sd: {noise}; run-in {p['run_in']:g} s before logging",
            "impr. % = (passive - candidate) / passive x 100 (positive = better, the paper's sign); "
            + (
                "expected = stationary, spectral evaluator"
                if excitation == "random"
                else "expected = nominal speed, no noise"
            ),
            "P(true sign): fraction of single tests with the sign of the expected improvement; runs/car: "
            f"test pairs for a two-sided 5 % t-test at 80 % power ('> {RUNS_SHOWN_MAX:,}': not detectable "
            "in practice; '-': no change to detect)"
            + (
                "; paper pctile: % of our single tests at or below the paper's Table "
                f"{PAPER_TABLE[excitation]} value (bridge (a))"
                if with_paper
                else ""
            ),
        ]
        title = "Virtual road test: random road" if excitation == "random" else "Virtual road test: pulse"
        tables.append(Table(title, cols, rows, notes))
    return tables


# -------------------------------------------------------------------------------------------- plot
PLOT_METRICS: tuple[str, ...] = ("body_acc", "roll_acc", "pitch_acc", "sws_lr", "dtl_lr")


def plot_roadtest(results_dir: str | Path, out: str | Path, metrics: Sequence[str] | None = None) -> Path:
    """Histograms of the single-test improvement % per metric (random road, and pulse if it varies),
    with the expected improvement, the 5-95 % range and the paper's claimed value marked. Counts have
    integer ticks; titles give the road, the pulse and the test protocol in physical terms."""
    from matplotlib.ticker import MaxNLocator

    from suspbench.report.figures import pyplot as _pyplot
    from suspbench.report.figures import save as _save

    plt = _pyplot()
    s = summarise(results_dir)
    _, df = load_runs(results_dir, s["key"])
    metrics = list(metrics or PLOT_METRICS)
    blocks = [("random", s["metrics"])]
    pulse_var = any((s["pulse"]["metrics"][m]["sd_pct"] or 0) > 0 for m in metrics)
    if pulse_var:
        blocks.append(("pulse", s["pulse"]["metrics"]))
    fig, axes = plt.subplots(
        len(metrics), len(blocks), figsize=(5.2 * len(blocks), 1.9 * len(metrics) + 1.2), squeeze=False
    )
    p = s["protocol"]
    rs, ps = s.get("road") or {}, s.get("pulse_spec") or {}
    road = f"ISO class {rs.get('class', 'C')}" if rs.get("gd0") is None else f"Gd(n0) = {rs['gd0']:.3g} m³"
    if rs.get("scale", 1.0) != 1.0:
        road += f" (PSD × {rs['scale']:g})"
    road_kmh = 3.6 * float(rs.get("speed", 20 / 3.6))
    height = float(ps.get("height", 0.05))
    bump = (
        f"{abs(height) * 1e3:.3g} mm × {float(ps.get('length', 5.0)):.3g} m {ps.get('shape', 'cosine')} "
        f"{'bump' if height >= 0 else 'dip'}"
    )
    pulse_kmh = 3.6 * float(ps.get("speed", 20 / 3.6))
    for j, (excitation, block) in enumerate(blocks):
        sub = df[df["excitation"] == excitation]
        for i, m in enumerate(metrics):
            ax = axes[i, j]
            st = block[m]
            imp = sub.loc[sub["metric"] == m, "improvement_pct"].to_numpy()
            if st["expected_pct"] is None or not np.all(np.isfinite(imp)):
                ax.text(
                    0.5,
                    0.5,
                    "no improvement defined\n(passive value is zero)",
                    ha="center",
                    va="center",
                    transform=ax.transAxes,
                    fontsize=8,
                )
                ax.set_xticks([])
                ax.set_yticks([])
            else:
                lo, hi = np.min(imp), np.max(imp)
                marks = [st["expected_pct"]] + ([st["paper_pct"]] if st["paper_pct"] is not None else [])
                lo, hi = min(lo, *marks), max(hi, *marks)
                pad = 0.05 * (hi - lo) if hi > lo else 1.0
                bins = np.linspace(lo - pad, hi + pad, 31)
                ax.hist(
                    imp, bins=bins, color="0.75", edgecolor="0.45", label=f"single tests (n = {len(imp)})"
                )
                ax.axvspan(st["p05_pct"], st["p95_pct"], color="tab:blue", alpha=0.12, label="5-95 % range")
                ax.axvline(st["expected_pct"], color="tab:blue", lw=2, label="expected (stationary)")
                if st["paper_pct"] is not None:
                    ax.axvline(st["paper_pct"], color="tab:red", lw=2, ls="--", label="paper, bridge (a)")
                ax.axvline(0.0, color="k", lw=0.8)
                ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # counts of tests
            ax.set_ylabel(f"{LABELS.get(m, m)}\ncount [-]", fontsize=8)
            ax.tick_params(labelsize=8)
            ax.grid(True, alpha=0.3)
        axes[-1, j].set_xlabel("improvement of a single test [%] (positive = better)", fontsize=8)
        axes[0, j].set_title(
            (
                f"Random road, {road}, {road_kmh:.3g} km/h: RMS of {p['duration']:g} s at {p['rate']:g} Hz"
                if excitation == "random"
                else f"{bump}, {pulse_kmh:.3g} km/h: peak-to-peak"
            ),
            fontsize=9,
        )
    handles, labels = [], []
    for ax in axes.ravel():
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(
        handles,
        labels,
        loc="upper center",
        ncol=len(labels),
        fontsize=8,
        frameon=False,
        bbox_to_anchor=(0.5, 1.0),
    )
    cand = s["candidate"]
    values = {"configured": "config values", "optimised": "optimised values"}.get(cand["case"], cand["case"])
    section = "same road section" if p["pairing"] == "same-section" else "independent road sections"
    wrap = " " if len(blocks) > 1 else "\n"  # one column of panels: the title in two lines
    fig.suptitle(
        f"Single-test improvement of {cand['network']} ({values}) over passive: {s['runs']} test pairs, "
        f"{section},{wrap}speed sd {p['speed_jitter'] * 3.6:g} km/h, start sd {p['offset_jitter']:g} m",
        fontsize=9,
        y=1.03 if len(blocks) > 1 else 1.06,
    )
    fig.tight_layout()
    return _save(fig, Path(out))


# ------------------------------------------------------------------------- evidence for the claims
#: The committed road-test evidence for REPRODUCTION.md (regenerate: ``make roadtest-evidence``).
EVIDENCE_FILE = "data/roadtest_evidence.csv"
EVIDENCE_CONFIG = "configs/bridge_a.yaml"
#: Scenarios of the evidence: name -> (pairing, speed jitter sd, offset jitter sd) as option strings.
SCENARIOS: dict[str, tuple[str, str, str]] = {
    "paired": ("same-section", "0 km/h", "0 m"),
    "jittered": ("same-section", "1 km/h", "2 m"),
    "independent": ("independent", "1 km/h", "2 m"),
}
SCENARIO_LABELS: dict[str, str] = {
    "paired": "same section, same start and speed",
    "jittered": "same section, speed sd 1 km/h, start sd 2 m",
    "independent": "independent road sections",
}
#: The claims of REPRODUCTION.md about the road test: id -> (paper table, metrics).
CLAIMS: dict[str, tuple[int, tuple[str, ...]]] = {
    "A2": (6, ("sws_lr", "dtl_lr", "body_acc")),
    "S5.1": (6, PAPER_METRICS),
    "S5.2": (6, ("sws_lf", "dtl_lf", "sws_lr", "dtl_lr")),
    "S5.3": (7, ("roll_acc", "sws_lr", "dtl_lr", "pitch_acc")),
    "S5.4": (7, ("sws_lf", "dtl_lf", "sws_lr", "dtl_lr")),
    "S6.2": (6, ("body_acc", "roll_acc", "sws_lr", "dtl_lr")),
}
EVIDENCE_COLUMNS: tuple[str, ...] = (
    "scenario",
    "pairing",
    "speed_jitter_mps",
    "offset_jitter_m",
    "excitation",
    "metric",
    "unit",
    "runs",
    "seed",
    *FIELDS,
    "config",
    "physics_version",
)


def evidence_rows(
    config: str | Path = EVIDENCE_CONFIG,
    runs: int = 400,
    seed: int = 0,
    workers: int | None = None,
    work_dir: str | Path = "results/roadtest-evidence",
) -> list[dict]:
    """Run the :data:`SCENARIOS` road tests of ``config`` (resumable, in ``work_dir/<scenario>``) and
    return the rows of the evidence table (one per scenario, excitation and metric)."""
    from suspbench import PHYSICS_VERSION

    rows = []
    for name, (pairing, sj, oj) in SCENARIOS.items():
        proto = make_protocol(pairing=pairing, speed_jitter=sj, offset_jitter=oj)
        spec, _ = prepare(config, protocol=proto, seed=seed)
        out = Path(work_dir) / name
        summary = run(spec, runs, out, workers=workers, quiet=True)
        if not summary.ok:
            raise RuntimeError(f"road test {name}: {len(summary.failed)} runs failed or interrupted")
        s = summarise(out, road_test_key(spec), runs)
        for excitation, block in (("random", s["metrics"]), ("pulse", s["pulse"]["metrics"])):
            for m in METRICS:
                st = block[m]
                rows.append(
                    {
                        "scenario": name,
                        "pairing": pairing,
                        "speed_jitter_mps": proto.speed_jitter,
                        "offset_jitter_m": proto.offset_jitter,
                        "excitation": excitation,
                        "metric": m,
                        "unit": UNITS[m],
                        "runs": s["runs"],
                        "seed": seed,
                        **{f: st[f] for f in FIELDS},
                        "config": str(config),
                        "physics_version": PHYSICS_VERSION,
                    }
                )
    return rows


def write_evidence(path: str | Path | None = None, **kwargs: Any) -> Path:
    """Write the evidence table (CSV) to ``path`` (default the package's :data:`EVIDENCE_FILE`)."""
    import pandas as pd

    if path is None:
        from importlib import resources

        path = Path(str(resources.files("suspbench").joinpath(EVIDENCE_FILE)))
    df = pd.DataFrame(evidence_rows(**kwargs), columns=list(EVIDENCE_COLUMNS))
    Path(path).write_text(df.to_csv(index=False, float_format="%.6g", lineterminator="\n"), encoding="utf-8")
    return Path(path)


@functools.cache
def _evidence(path: str | None = None):
    import pandas as pd

    if path is None:
        from importlib import resources

        with resources.files("suspbench").joinpath(EVIDENCE_FILE).open("r", encoding="utf-8") as fh:
            return pd.read_csv(fh)
    return pd.read_csv(path)


def evidence_table(path: str | Path | None = None):
    """The committed evidence table (a copy): one row per scenario, excitation and metric."""
    return _evidence(None if path is None else str(path)).copy()


def _none(v: Any) -> Any:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return None
    if isinstance(v, np.generic):
        v = v.item()
    return v


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{v:+.1f} %"


def paper_claim_evidence(claim: str, scenario: str = "jittered", path: str | Path | None = None) -> dict:
    """What a 10 s road test shows in our model, for a road-test claim of REPRODUCTION.md.

    ``claim``: one of :data:`CLAIMS` (A2, S5.1-S5.4, S6.2); ``scenario``: one of :data:`SCENARIOS`
    (default ``jittered``: the paper's "same road section", with realistic run-to-run differences in
    start position and speed).  Returns ``{"claim", "table", "excitation",
    "scenario", "runs", "metrics": {m: {FIELDS..., "sd_by_scenario": {...}, "paper_in_p05_p95"}},
    "noise_could_explain": [metrics whose paper value lies inside our 5-95 % range], "text", "source"}``
    from the committed evidence (:data:`EVIDENCE_FILE`, computed by :func:`write_evidence` with the
    candidate bridge (a) at its Table 2 values on the config's road).  The verdict stays "not testable
    here": this says whether the paper's numbers could be the scatter of a single test.
    """
    if claim not in CLAIMS:
        raise ResultsError("claim", claim, f"one of {', '.join(CLAIMS)}")
    if scenario not in SCENARIOS:
        raise ResultsError("scenario", scenario, f"one of {', '.join(SCENARIOS)}")
    table, metrics = CLAIMS[claim]
    excitation = "random" if table == 6 else "pulse"
    df = evidence_table(path)
    df = df[df["excitation"] == excitation]
    if df.empty:
        raise ResultsError(
            str(path or EVIDENCE_FILE), "no rows", f"road-test evidence for the {excitation} test"
        )
    out_metrics: dict[str, dict] = {}
    inside: list[str] = []
    parts: list[str] = []
    for m in metrics:
        sel = df[df["metric"] == m].set_index("scenario")
        row = sel.loc[scenario]
        st = {f: _none(row[f]) for f in FIELDS}
        for f in ("runs_for_power80", "runs_for_power80_paper"):
            st[f] = None if st[f] is None else int(st[f])
        st["sd_by_scenario"] = {sc: _none(sel.loc[sc, "sd_pct"]) for sc in SCENARIOS if sc in sel.index}
        ok = st["p05_pct"] is not None and st["paper_pct"] is not None
        st["paper_in_p05_p95"] = bool(ok and st["p05_pct"] <= st["paper_pct"] <= st["p95_pct"])
        if st["paper_in_p05_p95"]:
            inside.append(m)
        out_metrics[m] = st
        if st["expected_pct"] is None:
            parts.append(f"{m}: no improvement defined (zero passive value)")
            continue
        sds = "/".join("-" if v is None else f"{v:.1f}" for v in st["sd_by_scenario"].values())
        parts.append(
            f"{m}: expected {_pct(st['expected_pct'])}, one test 5-95 % [{_pct(st['p05_pct'])}, "
            f"{_pct(st['p95_pct'])}] (sd {sds} points paired/jittered/independent), paper "
            f"{_pct(st['paper_pct'])} at percentile {st['paper_percentile']:.0f}, runs/car to detect it "
            f"{st['runs_for_power80_paper'] or '-'}"
        )
    runs = int(df["runs"].iloc[0])
    what = "RMS of 10 s at 200 Hz" if excitation == "random" else "pulse peak-to-peak, 200 Hz"
    text = (
        f"virtual road test in our model ({what}, bridge (a) at Table 2's values vs passive, {runs} test "
        f"pairs, {SCENARIO_LABELS[scenario]}): " + "; ".join(parts)
    )
    if inside:
        text += f". Within a single test's 5-95 % range: {', '.join(inside)}"
    return {
        "claim": claim,
        "table": table,
        "excitation": excitation,
        "scenario": scenario,
        "runs": runs,
        "metrics": out_metrics,
        "noise_could_explain": inside,
        "text": text,
        "source": str(path or f"src/suspbench/{EVIDENCE_FILE}"),
    }

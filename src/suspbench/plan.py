"""``suspbench plan``: the jobs of a config's sweep matrix and what running them costs."""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

# the per-job estimate lives below the runner, which orders jobs by it; imported here for plan's callers
from suspbench.optimise.cost import LOCAL_SEARCH_EVALUATIONS as LOCAL_SEARCH_EVALUATIONS
from suspbench.optimise.cost import RESONANCE_MODES as RESONANCE_MODES
from suspbench.optimise.cost import job_evaluations
from suspbench.report.tables import Column, Table


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, str):
        return value
    return json.dumps(value, ensure_ascii=False, default=str)


def swept_text(given: dict[str, Any]) -> str:
    """``path=value, ...`` of a job's swept values as written."""
    return ", ".join(f"{p}={_fmt(v)}" for p, v in given.items())


def plan_table(name: str, jobs: Sequence[Any]) -> Table:
    """One row per job (``config.sweep.Job``) of experiment ``name``: number, id, swept values as written."""
    paths = list(jobs[0].given) if jobs else []
    rows = [[i + 1, j.job_id, *(_fmt(j.given[p]) for p in paths)] for i, j in enumerate(jobs)]
    cols = [Column("#", "int"), Column("job_id", "text"), *(Column(p, "text") for p in paths)]
    return Table(f"{name}: {len(jobs)} job{'s' if len(jobs) != 1 else ''}", cols, rows)


# ----------------------------------------------------------------------------------------------- cost
#: Warn when a run is estimated to take longer than this (s) ...
WARN_SECONDS = 3600.0
#: ... or evaluates more points at once (one swarm or population) than this: memory grows with the batch.
WARN_BATCH = 10_000
#: ... or evaluates more points than this in all (about 5 h at 5000 evaluations/s on one core).
WARN_EVALUATIONS = 10**8
#: The probe that measures the evaluation rate when no earlier run of the config has done so.
PROBE_BATCH_MAX = 200


@dataclass
class Cost:
    """What running a config's jobs costs: counts, evaluations (an upper bound) and an estimated time."""

    jobs: int
    done: int
    #: objective evaluations of the jobs still to run, over all restarts, at most (a stall stops a run early;
    #: the local polish of each restart adds a few hundred)
    evaluations: int
    batch: int  #: points evaluated at once (the swarm or population), the largest over the jobs
    rate_per_s: float | None  #: measured objective evaluations per second per worker
    rate_source: str
    workers: int
    #: the spread of the rate: (low, high) evaluations/s over the earlier jobs (10th and 90th
    #: percentiles) or over the probe's iterations; a shared machine's load moves it
    rate_range: tuple[float, float] | None = None
    #: the optimisers of the jobs to run (the hint names their budget keys)
    methods: tuple[str, ...] = ()
    #: seconds per budgeted evaluation (``evaluations`` counts a job's budget, at most) of the folder's done
    #: jobs (their summed wall time over their summed budgets), which the time is computed from when
    #: known: a nested positive-real job or a swarm that stalls uses a fraction of its budget, which the
    #: objective's rate alone cannot see
    seconds_per_budget: float | None = None
    #: the fraction of their budgets the done jobs used (summed evaluations over summed budgets)
    budget_used: float | None = None
    #: one worker's seconds for all the jobs to run, from probed rates (:func:`plan_cost`), when known
    work_s: float | None = None
    #: jobs to run whose evaluations the folder's tables record (the rest count their budget)
    recorded: int = 0

    @property
    def todo(self) -> int:
        return self.jobs - self.done

    @property
    def seconds(self) -> float | None:
        w = max(1, min(self.workers, max(self.todo, 1)))
        if self.seconds_per_budget is not None:
            return self.evaluations * self.seconds_per_budget / w
        if self.work_s is not None:
            return self.work_s / w
        if self.rate_per_s is None or not self.rate_per_s > 0:
            return None
        return self.seconds_at(self.rate_per_s)

    def seconds_at(self, rate: float) -> float:
        """The time at ``rate`` objective evaluations per second, scaled like :attr:`seconds`."""
        w = max(1, min(self.workers, max(self.todo, 1)))
        if self.work_s is not None and self.rate_per_s:
            return self.work_s * self.rate_per_s / rate / w
        used = 1.0 if self.budget_used is None else self.budget_used
        return self.evaluations * used / rate / w

    def warnings(self) -> list[str]:
        out = []
        if self.seconds is not None and self.seconds > WARN_SECONDS:
            keys = " or ".join(BUDGET_KEYS[m] for m in (self.methods or ("pso",)) if m in BUDGET_KEYS)
            out.append(f"estimated {format_seconds(self.seconds)}: lower {keys}?")
        elif self.evaluations > WARN_EVALUATIONS:
            out.append(f"{self.evaluations:,} objective evaluations: this will take hours or more")
        if self.batch > WARN_BATCH:
            out.append(
                f"{self.batch:,} points are evaluated at once: memory grows with the swarm (gigabytes above "
                f"~{WARN_BATCH:,})"
            )
        return out

    def lines(self) -> list[str]:
        t = self.seconds
        w = max(1, min(self.workers, self.todo))
        eta = "unknown" if t is None else f"~{format_seconds(t)} with {w} worker{'s' if w != 1 else ''}"
        if t is not None and self.rate_range is not None:
            lo, hi = (self.seconds_at(r) for r in sorted(self.rate_range, reverse=True))
            if hi > 1.2 * lo:
                eta += f" ({format_seconds(lo)} to {format_seconds(hi)} over the rates measured)"
        rate = (
            ""
            if self.rate_per_s is None
            else f" at {self.rate_per_s:,.0f} evaluations/s ({self.rate_source})"
        )
        if self.seconds_per_budget is not None and self.budget_used is not None:
            rate += f", which used {100 * self.budget_used:.0f} % of their budgets"
        elif self.work_s is not None and self.recorded:
            rate += f"; {self.recorded} of {self.todo} jobs counted as the folder's tables record them"
        return [
            f"{self.jobs} job(s), {self.done} already done, {self.todo} to run",
            f"at most {self.evaluations:,} objective evaluations{rate}; time: {eta}",
            *(f"warning: {w}" for w in self.warnings()),
        ]


def format_seconds(t: float) -> str:
    """``42 s``, ``3.5 min``, ``2.1 h``, ``4.0 days``."""
    if t < 90:
        return f"{t:.0f} s"
    if t < 5400:
        return f"{t / 60:.1f} min"
    if t < 172800:
        return f"{t / 3600:.1f} h"
    return f"{t / 86400:.1f} days"


#: The budget keys of each optimiser, named by the hint of a long estimate.
BUDGET_KEYS = {
    "pso": "optimise.pso.iterations/particles",
    "de": "optimise.de.maxiter/popsize",
    "multistart": "optimise.multistart.samples/starts",
}


#: Done jobs whose budgets :func:`budget_rates` computes (spread over the folder by job id): each needs
#: its config built, and a sample of this size gives the folder's own total within ~15 %.
BUDGET_SAMPLE = 64


def _done_jobs(out_dir: str | Path, extra: tuple[str, ...] = (), timed: bool = True):
    """The done jobs of ``out_dir`` with evaluations and (``timed``) a wall time (a pandas frame), or
    None. The wall times are those of ``provenance.parquet`` (or of ``jobs.parquet`` written while it had
    them); a folder without them (a fresh clone, where ``provenance.parquet`` is not committed) has no
    timed jobs."""
    f = Path(out_dir) / "jobs.parquet"
    if not f.is_file():  # before importing pandas: a first run into a new folder never needs it
        return None
    import pandas as pd
    import pyarrow.parquet as pq

    from suspbench.report.results import with_provenance

    try:
        names = pq.read_schema(f).names
        cols = [c for c in ("job_id", "status", "evaluations", "wall_s", *extra) if c in names]
        jobs = with_provenance(pd.read_parquet(f, columns=cols), out_dir)
        done = jobs[(jobs["status"] == "done") & (jobs["evaluations"] > 0)]
        if timed:
            done = done[done["wall_s"] > 0]
    except Exception:  # noqa: BLE001 - an unreadable or older table: measure instead
        return None
    return None if done.empty else done


def _job_rates(out_dir: str | Path):
    """Evaluations per second of each done job in ``out_dir`` (a pandas Series), or None."""
    done = _done_jobs(out_dir)
    return None if done is None else done["evaluations"] / done["wall_s"]


def measured_rate(out_dir: str | Path) -> float | None:
    """Evaluations per second per job of the done jobs in ``out_dir`` (the median), or None
    (:func:`_job_rates`)."""
    rates = _job_rates(out_dir)
    return None if rates is None else float(rates.median())


def measured_range(out_dir: str | Path) -> tuple[float, float] | None:
    """The 10th and 90th percentiles of the per-job rates of :func:`measured_rate`, or None."""
    rates = _job_rates(out_dir)
    return None if rates is None else (float(rates.quantile(0.1)), float(rates.quantile(0.9)))


def budget_rates(out_dir: str | Path) -> tuple[float, float] | None:
    """(seconds per budgeted evaluation, fraction of the budget used) of the done jobs of ``out_dir`` (at
    most :data:`BUDGET_SAMPLE` of them): their summed wall time and their summed evaluations over their
    summed budgets, a job's budget being :func:`suspbench.optimise.cost.job_evaluations` of its own
    config. Sums, not medians: a study's time is a sum, and its long jobs are few. None without wall
    times or configs."""
    import json

    import numpy as np

    from suspbench.config.schema import Config
    from suspbench.optimise.cost import job_evaluations

    done = _done_jobs(out_dir, ("config_json",))
    if done is None or "config_json" not in done.columns:
        return None
    done = done.sort_values("job_id")
    take = np.unique(np.linspace(0, len(done) - 1, min(len(done), BUDGET_SAMPLE)).round().astype(int))
    wall = evals = budgets = 0.0
    for row in done.iloc[take].itertuples():
        try:
            budget = job_evaluations(Config.model_validate(json.loads(row.config_json)))[0]
        except Exception:  # noqa: BLE001 - a config this version cannot read: leave the job out
            continue
        if budget > 0:
            wall, evals, budgets = wall + float(row.wall_s), evals + float(row.evaluations), budgets + budget
    return (wall / budgets, evals / budgets) if budgets > 0 else None


#: Kinds of job (:func:`probe_key`) probed per stage at most, the ones with the most work first; a kind
#: not probed is given the slowest rate that was measured.
PROBE_KINDS = 4


def recorded_evaluations(out_dir: str | Path) -> dict[str, int]:
    """Objective evaluations of each done job in ``out_dir``'s ``jobs.parquet`` (wall times or not: the
    same job, seeded the same, evaluates the same points again), {} without the table."""
    done = _done_jobs(out_dir, timed=False)
    return {} if done is None else dict(zip(done["job_id"], done["evaluations"].astype(int), strict=True))


def probe_key(cfg: Any, batch: int) -> tuple:
    """Jobs that run at one rate: the optimiser, its points per batch, the evaluations per candidate
    (:func:`suspbench.optimise.cost.per_candidate`) and a nested positive-real ladder."""
    from suspbench.optimise.cost import per_candidate

    opt = cfg.optimise
    return (opt.method, int(batch), per_candidate(opt), bool(getattr(opt, "nested", False)))


def probe_rate(
    cfg: Any, batch: int, spread: list[float] | None = None, clock=time.perf_counter
) -> float | None:
    """Objective evaluations per second of one job of config ``cfg``, counted as
    :func:`suspbench.optimise.cost.job_evaluations` counts its budget, or None.

    A multistart job runs one local search from a small design, and a nested positive-real job its
    ladder with three PSO iterations per rung: their local searches set their rate, and the probe is
    timed whole (its evaluations as the optimiser counts them). Any other job runs two PSO iterations of
    one batch (``batch`` points, at most :data:`PROBE_BATCH_MAX`), each candidate costing
    :func:`~suspbench.optimise.cost.per_candidate` evaluations, timed between the iterations. That times
    the objective, not the rest of a job (its polish, the optimiser's own work), so a job's time comes
    out low (in the committed search by up to 2x). ``spread``, if given, receives the rate of each timed
    step."""
    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config
    from suspbench.optimise.cost import per_candidate
    from suspbench.optimise.job import optimise

    data = cfg.model_dump(mode="json")
    n = max(2, min(batch, PROBE_BATCH_MAX))
    if cfg.optimise.method == "multistart" or getattr(cfg.optimise, "nested", False):  # timed whole
        data["optimise"].update(restarts=1, polish=cfg.optimise.method == "multistart")
        data["optimise"]["multistart"].update(samples=16, starts=1)
        data["optimise"]["pso"].update(particles=n, iterations=3, stall_iterations=None)
        probe = Config.model_validate(data)
        t0 = clock()
        res = optimise(build_experiment(probe), probe)[1]
        dt = clock() - t0
        if res is None or not dt > 0:
            return None
        if spread is not None:
            spread.append(res.evaluations / dt)
        return res.evaluations / dt
    data["optimise"].update(method="pso", restarts=1, polish=False)
    data["optimise"]["pso"].update(particles=n, iterations=3, stall_iterations=None)
    probe = Config.model_validate(data)
    per = n * per_candidate(probe.optimise)
    stamps: list[float] = []
    optimise(build_experiment(probe), probe, progress=lambda rec: stamps.append(clock()))
    if len(stamps) < 3 or not stamps[-1] > stamps[0]:
        return None
    if spread is not None:
        spread += [per / (b - a) for a, b in zip(stamps, stamps[1:], strict=False) if b > a]
    return per * (len(stamps) - 1) / (stamps[-1] - stamps[0])


def plan_cost(
    jobs: Sequence[Any], out_dir: str | Path, workers: int, measure: bool = True, rates: dict | None = None
) -> Cost:
    """The :class:`Cost` of running ``jobs`` (``config.sweep.Job`` or job dicts) into ``out_dir``.

    With wall times in the folder (its ``provenance.parquet``), the time is what its done jobs took per
    budgeted evaluation. Without them (``measure``), each kind of job (:func:`probe_key`) is probed
    (:func:`probe_rate`; ``rates``, a dict shared between calls, keeps the rates probed) and each job
    counts the evaluations it used in the folder's tables (:func:`recorded_evaluations`), else its
    budget."""
    from suspbench.config.schema import Config
    from suspbench.runner.store import done_ids

    def parts(j: Any) -> tuple[str, Any]:  # a config.sweep.Job, or its job dict (the runner's form)
        if isinstance(j, dict):
            return j["job_id"], Config.model_validate(j["config"])
        return j.job_id, j.config

    done = done_ids(out_dir) if Path(out_dir).is_dir() else set()
    todo = [(jid, c) for jid, c in map(parts, jobs) if jid not in done]
    per_job = [job_evaluations(c) for _, c in todo]
    evaluations = sum(e for e, _ in per_job)
    batch = max((b for _, b in per_job), default=0)
    rate, source = measured_rate(out_dir), f"earlier jobs in {out_dir}"
    rng = measured_range(out_dir) if rate is not None else None
    budget = budget_rates(out_dir) if rate is not None and todo else None
    work = None
    recorded_jobs = 0
    if rate is None and measure and todo and evaluations:
        why = ""
        d = Path(out_dir)
        if (d / "jobs.parquet").is_file() and not (d / "provenance.parquet").is_file():
            why = f"; {out_dir} has no provenance.parquet with wall times"
        recorded = recorded_evaluations(out_dir)
        recorded_jobs = sum(jid in recorded for jid, _ in todo)
        expected = [recorded.get(jid, e) for (jid, _), (e, _) in zip(todo, per_job, strict=True)]
        kinds: dict[tuple, list[int]] = {}
        for i, ((_, c), (_, b)) in enumerate(zip(todo, per_job, strict=True)):
            kinds.setdefault(probe_key(c, b), []).append(i)
        rates = {} if rates is None else rates
        spread: list[float] = []
        probed = 0
        for key in sorted(kinds, key=lambda k: -sum(expected[i] for i in kinds[k])):
            if key not in rates and probed < PROBE_KINDS:
                if not rates:  # the compiled kernels' load from their cache is no job's rate
                    from suspbench.physics.exact import warm_up

                    warm_up()
                # the kind's median job: its smallest jobs' rates are set-up, its largest take long to probe
                middle = sorted(kinds[key], key=lambda i: expected[i])[len(kinds[key]) // 2]
                rates[key] = probe_rate(todo[middle][1], per_job[middle][1], spread)
                probed += 1
        known = [rates[k] for k in kinds if rates.get(k)]
        if known:
            work = sum(expected[i] / (rates.get(k) or min(known)) for k, idx in kinds.items() for i in idx)
            rate = sum(expected) / work if work > 0 else None
            n_kinds = len(kinds)
            source = f"probed now, {n_kinds} kind{'s' if n_kinds != 1 else ''} of job{why}"
            rng = (min(spread), max(spread)) if spread and n_kinds == 1 else None
    methods = tuple(dict.fromkeys(c.optimise.method for _, c in todo))
    per_budget, used = budget if budget is not None else (None, None)
    return Cost(
        len(jobs),
        len(jobs) - len(todo),
        evaluations,
        batch,
        rate,
        source,
        workers,
        rng,
        methods,
        per_budget,
        used,
        work,
        recorded_jobs,
    )


#: The columns of a study's plan: one row per stage.
STAGE_COLUMNS = (
    Column("round", "int"),
    Column("stage", "text"),
    Column("routes", "text"),
    Column("jobs", "text"),
    Column("done", "text"),
    Column("evaluations (at most)", "text"),
    Column("time", "text"),
)


def stages_json(stages) -> list[dict[str, Any]]:
    """``plan --json`` of a study's stages: per stage its round, kind, whether it is decided, and its
    jobs (id, route, round, swept values)."""
    return [
        {"round": s.round, "stage": s.kind, "decided": s.decided}
        | {"jobs": [{"job_id": j["job_id"], **j["stage"], "swept": j["swept"]} for j in s.jobs]}
        for s in stages
    ]


def _stage_rows(stages, n: int, undecided, out_dir, workers: int, measure: bool) -> tuple[list, list[str]]:
    """The plan's rows of rounds 0 .. n - 1 (``undecided(round)`` for a stage not decided yet) and its
    time line."""
    rows, total_s, unknown, probed, recorded = [], 0.0, False, False, 0
    rates: dict = {}  # probed rates, shared by the stages
    for rnd in range(n):
        st = stages.get(rnd)
        if st is not None and st.decided:
            cost = plan_cost(st.jobs, out_dir, workers, measure, rates)
            t = cost.seconds
            probed |= t is not None and cost.todo > 0 and cost.seconds_per_budget is None
            recorded += cost.recorded
            total_s += t or 0.0
            unknown |= t is None and cost.todo > 0
            routes_run = ", ".join(sorted({j["stage"]["route"] for j in st.jobs})) or "-"
            when = "-" if t is None else format_seconds(t)
            rows.append([rnd, st.kind, routes_run, cost.jobs, cost.done, f"{cost.evaluations:,}", when])
        else:
            rows.append(undecided(rnd))
            unknown = True
    w = max(1, workers)
    line = f"decided stages: ~{format_seconds(total_s)} with {w} worker{'s' if w != 1 else ''}" + (
        " (plus the stages not decided yet)" if unknown else ""
    )
    lines = [line]
    if probed:  # no wall times of this study's own jobs: probed rates
        counted = (
            f"the evaluations the folder's tables record for {recorded} of its jobs (a job seeded the same "
            "evaluates the same points) and the whole budget of the others"
            if recorded
            else "every job's whole budget (high where jobs stop early)"
        )
        lines.append(
            f"time: {counted}, at the rates of short probes of each kind of job (optimiser, batch, inner "
            "search), which time the objective and not a job's polish or the optimiser's own work (low); "
            "a folder that a run wrote keeps its jobs' wall times in provenance.parquet, and the "
            "estimate then uses what its done jobs took"
        )
    return rows, lines


def study_plan(cfg: Any, out_dir: str | Path, workers: int, measure: bool = True) -> tuple[Table, list[str]]:
    """Every stage of a study (a config with ``routes``, :mod:`suspbench.study`) and its cost.

    A stage whose jobs depend on results the folder does not hold yet is shown with the most jobs it
    can have: every problem that its routes share, rerun by each of them.
    """
    from suspbench.study import StudyState, study_stages

    stages = {st.round: st for st in study_stages(cfg, StudyState.read(out_dir))}
    routes = cfg.routes
    per_route: dict[str, set[str]] = {}
    for j in stages[0].jobs:  # round 0 is always decided; its jobs carry their problem
        per_route.setdefault(j["stage"]["route"], set()).add(j["problem"])
    checked = set().union(*(per_route.get(c.name, set()) for c in routes.checks))
    shared = checked & per_route.get(routes.primary.name, set())
    n_rounds = len(routes.primary.rounds)
    n_ref = 0 if routes.referee is None else 1 + len(routes.referee.rounds)

    def undecided(rnd: int) -> list[Any]:  # at most: every shared problem, rerun by each route
        kind = "recheck" if rnd <= n_rounds else "referee"
        n = len(shared) * (1 + len(routes.checks)) if kind == "recheck" else len(shared)
        return [rnd, kind, "decided by the rounds before it", f"<= {n}", "-", "-", "-"]

    rows, lines = _stage_rows(stages, n_rounds + n_ref + 1, undecided, out_dir, workers, measure)
    cols = list(STAGE_COLUMNS)
    return Table(f"{cfg.name}: a study of {len(rows)} stage(s)", cols, rows), lines


def study_plan_json(cfg: Any, out_dir: str | Path) -> list[dict[str, Any]]:
    """``plan --json`` of a study: per stage its round, kind, whether it is decided, and its jobs
    (id, route, round, swept values)."""
    from suspbench.study import StudyState, study_stages

    return stages_json(study_stages(cfg, StudyState.read(out_dir)))


def front_plan(cfg: Any, out_dir: str | Path, workers: int, measure: bool = True) -> tuple[Table, list[str]]:
    """Every stage of a front study (a config with ``optimise.front``, :mod:`suspbench.frontstudy`)
    and its cost. A stage the folder does not decide yet is shown with the most jobs it can have: every
    epsilon point of every base (its cost then follows once the anchors are known)."""
    from suspbench.frontstudy import FrontState, front_stages, runner_jobs

    front = cfg.optimise.front
    stages = {st.round: st for st in front_stages(cfg, FrontState.read(out_dir))}
    n_bases = len({j["base"] for j in stages[0].jobs})

    def undecided(rnd: int) -> list[Any]:  # at most: every point of every base
        kind = "epsilon points" if rnd == 1 else "rerun"
        return [rnd, kind, "decided by the rounds before it", f"<= {n_bases * front.points}", "-", "-", "-"]

    staged = {r: replace(st, jobs=runner_jobs(st.jobs)) for r, st in stages.items()}
    rows, lines = _stage_rows(staged, 2 + front.rounds, undecided, out_dir, workers, measure)
    lines.insert(0, f"{n_bases} fronts (structure x road x metrics), {front.points} points each")
    cols = list(STAGE_COLUMNS)
    return Table(f"{cfg.name}: a front study of {len(rows)} stage(s)", cols, rows), lines


def front_plan_json(cfg: Any, out_dir: str | Path) -> list[dict[str, Any]]:
    """``plan --json`` of a front study: per stage its round, kind, whether it is decided, and its jobs
    (id, route, round, swept values)."""
    from suspbench.frontstudy import FrontState, front_stages

    return stages_json(front_stages(cfg, FrontState.read(out_dir)))

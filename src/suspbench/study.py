"""A study that declares its own verification: every route and every round, in one results folder.

A config with a ``routes`` section (:class:`suspbench.config.schema.RoutesConfig`) names the independent
optimisers of a study. Its first pass runs the config's own optimiser (the *primary* route) and every
*check* route on their job matrices. A *problem* is a job's config without its optimiser's settings
(:func:`problem_key`): the same car, strut, network, road, objective, constraints and bounds. Where the
primary and a check route have both run a problem, they *disagree* when both are feasible and their best
objectives differ by more than ``routes.tolerance``, or when only one is feasible. Every disagreement is
rerun by every route that ran it, with the route's overrides of that round and the seed plus the round,
for as many rounds as ``routes.primary.rounds`` lists; each route keeps its best run of a problem. What
still disagrees then goes to the *referee*, a third optimiser started from the primary's job; a value is
*confirmed* when the referee reaches the lower of the two to within ``routes.confirm`` (that value then has
two independent routes). The referee's further rounds (``routes.referee.rounds``) rerun what it did not
confirm.

Two routes can agree and both be wrong: caught in the same basin (a plateau where the network does
nothing, say). Problems that differ only in the config paths of ``routes.siblings`` (an inertance, say)
share their tuned parameters, so each problem's objective is also evaluated at its siblings' best points
(:func:`sibling_evidence`). A problem that such a point beats by more than the tolerance is rerun as a
disagreement, and the point's value is the lower value its referee must reach.

Which problems a round reruns is decided from the results of the earlier rounds in the folder, so a
study reruns from scratch with its one command, resumes after an interruption (finished jobs are
skipped), and never needs a list copied from results into a config. Each job carries its ``route`` and
``round`` (columns of ``jobs.parquet``).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from suspbench.config.loader import set_path, validate_config
from suspbench.config.schema import Config, RoutesConfig, RouteSpec
from suspbench.config.sweep import expand_jobs, job_id
from suspbench.errors import ConfigError, UserError

__all__ = [
    "ALGORITHM_FIELDS",
    "Stage",
    "StudyState",
    "problem_key",
    "run_study",
    "sibling_evidence",
    "sibling_key",
    "study_stages",
]

#: ``optimise`` fields that say how a problem is solved, not which problem: routes may differ in these.
ALGORITHM_FIELDS: tuple[str, ...] = (
    "method",
    "seed",
    "restarts",
    "polish",
    "polish_method",
    "nested",
    "nested_searches",
    "profile",
    "pso",
    "de",
    "multistart",
    "scaling",
)


def problem_key(config: Mapping[str, Any]) -> str:
    """The problem a resolved job config poses, as a 12-hex-digit hash: the config without its ``name``,
    its ``evaluate`` conditions (what is reported after the optimisation) and the optimiser's settings
    (:data:`ALGORITHM_FIELDS`).

    Examples
    --------
    >>> a = {"name": "x", "optimise": {"method": "pso", "seed": 0, "constraints": "paper"}}
    >>> b = {"name": "y", "optimise": {"method": "de", "seed": 3, "constraints": "paper"}}
    >>> problem_key(a) == problem_key(b)
    True
    >>> problem_key(a) == problem_key({"optimise": {"method": "pso", "constraints": "none"}})
    False
    """
    data = dict(config)
    data.pop("name", None)
    data.pop("evaluate", None)
    data.pop("routes", None)
    opt = data.get("optimise")
    if isinstance(opt, dict):
        data["optimise"] = opt = dict(opt)  # a copy of the dicts on the way: ``config`` stays as it is
        for f in ALGORITHM_FIELDS:
            opt.pop(f, None)
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def sibling_key(config: Mapping[str, Any], paths: list[str]) -> str:
    """:func:`problem_key` of ``config`` without the dotted ``paths``: problems with the same sibling key
    differ only there.

    Examples
    --------
    >>> a = {"vehicle": {"b": 308.0}, "optimise": {"constraints": "paper"}}
    >>> b = {"vehicle": {"b": 30.0}, "optimise": {"constraints": "paper"}}
    >>> problem_key(a) == problem_key(b), sibling_key(a, ["vehicle.b"]) == sibling_key(b, ["vehicle.b"])
    (False, True)
    """
    data = dict(config)
    for path in paths:
        *head, last = path.split(".")
        node: Any = data
        for part in head:  # copy each dict on the path before it changes: ``config`` stays as it is
            child = node.get(part) if isinstance(node, dict) else None
            if isinstance(child, dict):
                child = node[part] = dict(child)
            node = child
        if isinstance(node, dict):
            node.pop(last, None)
    return problem_key(data)


@dataclass
class Stage:
    """One stage of a study: the jobs of one round (0 = the first pass), of every route it reruns."""

    round: int
    kind: str  # "first pass" | "recheck" | "referee"
    jobs: list[dict[str, Any]]
    decided: bool = True  # False: the stage depends on results the folder does not hold yet

    @property
    def label(self) -> str:
        routes = sorted({j["stage"]["route"] for j in self.jobs})
        return f"round {self.round} ({self.kind}: {', '.join(routes) or 'no jobs'})"


def _route_where(routes: RoutesConfig, route: RouteSpec) -> str:
    if route is routes.primary:
        return "routes.primary"
    if route is routes.referee:
        return "routes.referee"
    return f"routes.checks.{routes.checks.index(route)}"


def _with_overrides(raw: dict[str, Any], overrides: Mapping[str, Any], where: str) -> Config:
    raw = copy.deepcopy(raw)
    for path, value in overrides.items():
        set_path(raw, path, copy.deepcopy(value), where=f"{where}.{path}")
    try:
        return validate_config(raw, check_element_keys=False)
    except UserError as err:
        raise ConfigError(f"{where} ({err.path})", err.value, err.expected) from None


def _tag(jobs: list[dict[str, Any]], route: str, rnd: int) -> list[dict[str, Any]]:
    return [{**j, "stage": {"route": route, "round": rnd}} for j in jobs]


def first_pass(cfg: Config) -> list[dict[str, Any]]:
    """The jobs of round 0: the config's own matrix (primary route) and each check route's matrix."""
    routes = cfg.routes
    assert routes is not None
    base = cfg.source
    base.pop("routes", None)
    jobs = _tag(expand_jobs(cfg), routes.primary.name, 0)
    for route in routes.checks:
        where = _route_where(routes, route) + ".set"
        rcfg = _with_overrides(base, route.set, where)
        try:
            rjobs = expand_jobs(rcfg)
        except UserError as err:
            raise ConfigError(f"{where} ({err.path})", err.value, err.expected) from None
        jobs += _tag(rjobs, route.name, 0)
    seen: dict[str, str] = {}
    for j in jobs:
        other = seen.setdefault(j["job_id"], j["stage"]["route"])
        if other != j["stage"]["route"]:
            raise ConfigError(
                f"routes ({j['stage']['route']})",
                j["job_id"],
                f"a route that differs from route {other!r} in its optimiser (the same job is in both)",
            )
    return jobs


def _rerun(
    job: Mapping[str, Any], overrides: Mapping[str, Any], seed_step: int, where: str, route: str, rnd: int
) -> dict[str, Any]:
    """``job`` again with ``overrides`` and its seed advanced by ``seed_step``, as a job of ``route``."""
    raw = copy.deepcopy(job["config"])
    seed = int(raw.get("optimise", {}).get("seed", 0))
    raw.setdefault("optimise", {})["seed"] = seed + seed_step
    cfg = _with_overrides(raw, overrides, where)
    dump = cfg.model_dump(mode="json")
    return {
        "job_id": job_id(dump),
        "config": dump,
        "swept": dict(job.get("swept") or {}),
        "stage": {"route": route, "round": rnd},
    }


def _folder_parts(out_dir: str | Path) -> dict[str, dict[str, Any]]:
    """Every job of a study folder as a part: its tables' jobs, and the parts beside them."""
    from suspbench.runner.store import load_parts, table_parts

    out_dir = Path(out_dir)
    return {**table_parts(out_dir), **load_parts(out_dir)} if out_dir.is_dir() else {}


@dataclass
class StudyState:
    """What the folder knows about a study's jobs: each job's objective and feasibility (or absence)."""

    outcomes: dict[str, tuple[float, bool] | None] = field(default_factory=dict)
    #: job id -> its optimum (parameter name -> SI value), for the jobs that have one
    points: dict[str, dict[str, float]] = field(default_factory=dict)

    @classmethod
    def read(cls, out_dir: str | Path) -> StudyState:
        return cls.from_parts(_folder_parts(out_dir))

    @classmethod
    def from_parts(cls, parts: Mapping[str, dict[str, Any]]) -> StudyState:
        """The state of the job parts ``parts`` (job id -> part, :mod:`suspbench.runner.store`)."""
        out: dict[str, tuple[float, bool] | None] = {}
        points: dict[str, dict[str, float]] = {}
        for jid, part in parts.items():
            head = part["job"]
            if head.get("status") != "done":
                continue
            f = head.get("objective")
            out[jid] = (math.nan if f is None else float(f), bool(head.get("feasible")))
            values: dict[str, float] = {}
            for row in part.get("parameters") or []:
                if row.get("value") is not None:
                    values.setdefault(str(row["element"]), float(row["value"]))
            if values:
                points[jid] = values
        return cls(out, points)

    def known(self, jobs: list[dict[str, Any]]) -> bool:
        return all(j["job_id"] in self.outcomes for j in jobs)


def _rank(outcome: tuple[float, bool]) -> tuple[bool, float]:
    """Sort key of a run's (objective, feasible): feasible first, then the lower objective (NaN last)."""
    f, feas = outcome
    return (not feas, f if math.isfinite(f) else math.inf)


def _best_runs(
    jobs: list[dict[str, Any]],
    state: StudyState,
    key: Callable[[dict[str, Any]], Any] = lambda j: j["problem"],
) -> dict[Any, tuple[tuple[float, bool], dict[str, Any]]]:
    """``key(job)`` -> ((best objective, feasible), its job): the best feasible run, else the best run (the
    first of equals)."""
    out: dict[Any, tuple[tuple[float, bool], dict[str, Any]]] = {}
    for j in jobs:
        got = state.outcomes.get(j["job_id"])
        if got is None:
            continue
        old = out.get(key(j))
        if old is None or _rank(got) < _rank(old[0]):
            out[key(j)] = (got, j)
    return out


def _bests(jobs: list[dict[str, Any]], state: StudyState) -> dict[str, dict[str, tuple[float, bool]]]:
    """route -> problem -> (best objective, feasible) (:func:`_best_runs` per route)."""
    out: dict[str, dict[str, tuple[float, bool]]] = {}
    per_route = _best_runs(jobs, state, lambda j: (j["stage"]["route"], j["problem"]))
    for (route, problem), (got, _) in per_route.items():
        out.setdefault(route, {})[problem] = got
    return out


def _disagree(a: tuple[float, bool], b: tuple[float, bool], tol: float) -> bool:
    if a[1] != b[1]:
        return True
    return a[1] and not abs(a[0] - b[0]) <= tol


#: (problem, point) -> (objective, feasible) of the point in the problem: the evaluations of
#: :func:`sibling_evidence`, which every stage decision of a run repeats
_AT_SIBLING: dict[tuple[str, tuple[tuple[str, float], ...]], tuple[float, bool] | None] = {}


def _evaluate_at(config: dict[str, Any], key: str, points: list[dict[str, float]]) -> list[Any]:
    from suspbench.optimise.job import objective_at

    tags = [(key, tuple(sorted(p.items()))) for p in points]
    todo = [i for i, t in enumerate(tags) if t not in _AT_SIBLING]
    if todo:
        for i, got in zip(todo, objective_at(config, [points[i] for i in todo]), strict=True):
            _AT_SIBLING[tags[i]] = got
    return [_AT_SIBLING[t] for t in tags]


def sibling_evidence(
    routes: RoutesConfig,
    jobs: list[dict[str, Any]],
    state: StudyState,
    evaluate: Callable[[dict[str, Any], str, list[dict[str, float]]], list[Any]] | None = None,
) -> dict[str, tuple[float, str]]:
    """Problems that a sibling's best point beats: problem -> (its objective at that point, the sibling).

    Siblings are problems with the same :func:`sibling_key` over ``routes.siblings``. A problem's best is
    the best run of any route (feasible first, then the lower objective); its objective is evaluated at
    each sibling's best feasible point, and the problem is returned when one of them is feasible there
    and lower than its best by more than ``routes.tolerance`` (or when it has no feasible run at all).
    ``evaluate(config, problem, points)`` gives (objective, feasible) or None per point (default: the
    optimiser's objective of ``config``, :func:`suspbench.optimise.job.objective_at`).
    """
    if not routes.siblings:
        return {}
    evaluate = evaluate or _evaluate_at
    best = _best_runs(jobs, state)  # over all routes
    groups: dict[str, list[str]] = {}
    for key in sorted(best):
        groups.setdefault(sibling_key(best[key][1]["config"], routes.siblings), []).append(key)
    out: dict[str, tuple[float, str]] = {}
    for members in groups.values():
        for key in members:
            (f_own, feasible), job = best[key]
            own = f_own if feasible and math.isfinite(f_own) else math.inf
            others = [
                k for k in members if k != key and best[k][0][1] and best[k][1]["job_id"] in state.points
            ]
            if not others:
                continue
            points = [state.points[best[k][1]["job_id"]] for k in others]
            for k, got in zip(others, evaluate(job["config"], key, points), strict=True):
                if got is None or not got[1] or not math.isfinite(got[0]):
                    continue
                if got[0] < own - routes.tolerance and got[0] < out.get(key, (math.inf, ""))[0]:
                    out[key] = (got[0], k)
    return out


def disagreements(routes: RoutesConfig, jobs: list[dict[str, Any]], state: StudyState) -> dict[str, float]:
    """Problems on which the primary and a check route disagree, or that a sibling's best point beats
    (:func:`sibling_evidence`): problem -> the lowest feasible value of the routes and that point. Two
    routes that are both infeasible agree."""
    best = _bests(jobs, state)
    prim = best.get(routes.primary.name, {})
    out: dict[str, float] = {}
    for check in routes.checks:
        other = best.get(check.name, {})
        for key in sorted(set(prim) & set(other)):
            a, b = prim[key], other[key]
            if _disagree(a, b, routes.tolerance):
                out[key] = min([x[0] for x in (a, b) if x[1]] + [out.get(key, math.inf)])
    for key, (f, _sibling) in sibling_evidence(routes, jobs, state).items():
        low = min([x[key][0] for x in best.values() if key in x and x[key][1]] + [out.get(key, math.inf)])
        out[key] = min(f, low)
    return out


def study_stages(cfg: Config, state: StudyState | None = None) -> list[Stage]:
    """Every stage of ``cfg``'s study that the results in ``state`` decide, plus the next one undecided.

    Round 0 is always decided. A later round is decided once every job of the earlier rounds has a
    result in ``state``; the first stage that is not decided is returned with ``decided=False`` and no
    jobs, and nothing after it.
    """
    routes = cfg.routes
    if routes is None:
        raise ValueError("a config without a routes section is not a study")
    state = state or StudyState()
    jobs = first_pass(cfg)
    for j in jobs:
        j["problem"] = problem_key(j["config"])
    stages = [Stage(0, "first pass", jobs)]
    everything = list(jobs)
    by_route_problem = {(j["stage"]["route"], j["problem"]): j for j in jobs}
    n_rounds = len(routes.primary.rounds)
    for rnd in range(1, n_rounds + 1):
        if not state.known(everything):
            return [*stages, Stage(rnd, "recheck", [], decided=False)]
        dis = disagreements(routes, everything, state)
        new = []
        for route in (routes.primary, *routes.checks):
            where = f"{_route_where(routes, route)}.rounds.{rnd - 1}"
            for key in dis:
                base = by_route_problem.get((route.name, key))
                if base is not None:
                    job = _rerun(base, route.rounds[rnd - 1], rnd, where, route.name, rnd)
                    job["problem"] = key
                    new.append(job)
        stages.append(Stage(rnd, "recheck", new))
        everything += new
    ref = routes.referee
    if ref is None:
        return stages
    for k in range(len(ref.rounds) + 1):
        rnd = n_rounds + 1 + k
        if not state.known(everything):
            return [*stages, Stage(rnd, "referee", [], decided=False)]
        dis = disagreements(routes, everything, state)
        refs = _bests(everything, state).get(ref.name, {})
        todo = [
            key
            for key, lower in dis.items()
            if not (key in refs and refs[key][1] and abs(refs[key][0] - lower) <= routes.confirm)
        ]
        overrides = dict(ref.set)
        for extra in ref.rounds[:k]:
            overrides.update(extra)
        where = f"routes.referee.{'set' if k == 0 else f'rounds.{k - 1}'}"
        new = []
        for key in todo:
            base = by_route_problem.get((routes.primary.name, key))
            if base is not None:
                job = _rerun(base, overrides, k, where, ref.name, rnd)
                job["problem"] = key
                new.append(job)
        stages.append(Stage(rnd, "referee", new))
        everything += new
    return stages


def _runner_jobs(jobs: list[dict[str, Any]], ladder: str | None = None) -> list[dict[str, Any]]:
    """The runner's job dicts; with ``ladder`` (a folder), nested positive-real jobs share their
    lower-degree rungs there (:func:`suspbench.optimise.job._lower_degree_optimum`)."""
    extra = {"ladder": ladder} if ladder else {}
    return [{**{k: v for k, v in j.items() if k != "problem"}, **extra} for j in jobs]


#: The folder under a study's ``parts/`` where the rungs of its nested positive-real ladders are kept.
LADDER_FOLDER = "ladder"


@dataclass
class StudySummary:
    """What :func:`run_study` did: the run summary of each stage it ran, and every job of the study."""

    stages: list[tuple[Stage, Any]] = field(default_factory=list)
    jobs: list[dict[str, Any]] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(s.ok for _, s in self.stages)

    @property
    def interrupted(self) -> bool:
        return any(s.interrupted for _, s in self.stages)

    @property
    def failed(self) -> list[tuple[str, str]]:
        return [f for _, s in self.stages for f in s.failed]


def run_study(
    cfg: Config,
    out_dir: str | Path,
    *,
    say: Callable[[str], None] = lambda _m: None,
    **run_kwargs: Any,
) -> StudySummary:
    """Run every stage of ``cfg``'s study into ``out_dir``: round 0, then each round that the results of
    the earlier ones decide, until the study is complete or a stage fails or is interrupted.

    ``run_kwargs`` go to :func:`suspbench.runner.run.run_jobs` (workers, executor, force, quiet ...);
    with ``force``, only the first stage recomputes what is done (the later stages are new decisions on
    the recomputed results). The tables are assembled over all of the study's jobs at the end.
    """
    from suspbench.runner.run import run_jobs
    from suspbench.runner.store import assemble

    out = StudySummary()
    ran: set[int] = set()
    while True:
        stages = study_stages(cfg, StudyState.read(out_dir))
        todo = [s for s in stages if s.decided and s.round not in ran]
        if not todo:
            break
        stage = todo[0]
        ran.add(stage.round)
        if not stage.jobs:
            continue
        say(f"{stage.label}: {len(stage.jobs)} job{'s' if len(stage.jobs) != 1 else ''}")
        from suspbench.runner.store import parts_dir

        ladder = str(parts_dir(out_dir) / LADDER_FOLDER)
        earlier = [j["job_id"] for s in stages if s.decided for j in s.jobs]
        summary = run_jobs(_runner_jobs(stage.jobs, ladder), out_dir, study_jobs=earlier, **run_kwargs)
        run_kwargs["force"] = False
        out.stages.append((stage, summary))
        if not summary.ok:
            break
    out.jobs = [j for s in study_stages(cfg, StudyState.read(out_dir)) for j in _runner_jobs(s.jobs)]
    if out.jobs:
        assemble(out_dir, out.jobs)
        write_roles(cfg, out_dir)
    return out


#: The file in a study's folder that records its routes (:func:`roles`).
STUDY_FILE = "study.json"


def study_roles(path: str | Path) -> dict[str, object] | None:
    """The routes of the study that wrote ``path`` (its ``study.json``: ``primary``, ``checks``,
    ``referee``, ``tolerance``, ``confirm``, ``rounds`` and any ``siblings``), or None for a folder of
    plain runs."""
    from suspbench.errors import ResultsError

    f = Path(path) / STUDY_FILE
    if not f.is_file():
        return None
    try:
        data = json.loads(f.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise ResultsError(str(f), type(err).__name__, "a readable JSON file") from None
    return data if isinstance(data, dict) else None


def roles(routes: RoutesConfig) -> dict[str, Any]:
    """What a study's folder records of its routes (``study.json``): names, roles and tolerances, and
    the sibling paths where there are any."""
    out: dict[str, Any] = {
        "primary": routes.primary.name,
        "checks": [c.name for c in routes.checks],
        "referee": routes.referee.name if routes.referee is not None else None,
        "tolerance": routes.tolerance,
        "confirm": routes.confirm,
        "rounds": len(routes.primary.rounds),
    }
    if routes.siblings:
        out["siblings"] = list(routes.siblings)
    return out


def first_pass_sibling_evidence(
    out_dir: str | Path,
) -> tuple[dict[str, tuple[float, str]], list[dict], StudyState]:
    """:func:`sibling_evidence` on the first pass of the study in ``out_dir``, from its ``study.json``
    and its results alone: the problems that the rechecks ran because of a sibling's optimum, the
    folder's jobs (``job_id``, ``config``, ``stage``, ``problem``) of every round, and its state."""
    from types import SimpleNamespace

    roles = study_roles(out_dir) or {}
    if not roles.get("siblings"):
        return {}, [], StudyState()
    parts = _folder_parts(out_dir)
    jobs = []
    for jid, part in parts.items():
        if part.get("config") is None or part.get("stage") is None:
            continue
        jobs.append({"job_id": jid, "config": part["config"], "stage": part["stage"]})
        jobs[-1]["problem"] = problem_key(part["config"])
    state = StudyState.from_parts(parts)
    routes = SimpleNamespace(siblings=list(roles["siblings"]), tolerance=float(roles["tolerance"]))
    first = [j for j in jobs if int(j["stage"].get("round", 0)) == 0]
    return sibling_evidence(routes, first, state), jobs, state  # type: ignore[arg-type]


def write_roles(cfg: Config, out_dir: str | Path) -> Path:
    """Write ``study.json`` into ``out_dir`` (stable bytes: a rerun that agrees leaves it unchanged)."""
    from suspbench.runner.store import atomic_write_bytes

    assert cfg.routes is not None
    path = Path(out_dir) / STUDY_FILE
    data = {"name": cfg.name, **roles(cfg.routes)}
    atomic_write_bytes(path, (json.dumps(data, indent=1) + "\n").encode())
    return path

"""A two-objective front study (``optimise.front``): anchors, epsilon points, NSGA-II and reruns, in one
results folder.

Each job of the config's matrix is a *base*: one structure (network, layout, family) on one road with
one optimiser. Per base, the study runs

* round 0: the anchors (route ``epsilon``): the limited metric x alone (its least value x_lo) and the
  minimised metric y alone (x at its minimiser, x_hi); and, with ``optimise.front.nsga2``, one NSGA-II
  population run on (x, y) (route ``nsga2``);
* round 1: the ``points`` epsilon levels between x_lo and x_hi (:func:`suspbench.optimise.front.
  epsilon_levels`; or over ``optimise.front.range``, when the anchors are not run), each minimising y
  subject to x <= epsilon plus the config's constraints; where the NSGA-II set reaches a lower x, or a
  lower y, than an anchor did, its point widens the range (:func:`widened`). A positive-real family
  with ``optimise.nested`` solves each point from the same point one degree lower (its rungs are kept
  in the folder, as the bound's are);
* rounds 2 ... 1 + ``rounds``: every point that an NSGA-II point or another run of its own base beats
  (a feasible point with x <= epsilon and a y lower by more than ``tolerance`` relative: that design
  was feasible at this limit too, :func:`own_points`) is rerun with ``rerun_factor`` times
  the budget per round (as many times the restarts) and the seed plus the round; each level keeps its
  best run.

Like :mod:`suspbench.study`, each round is decided from the results of the earlier rounds in the folder
(:class:`FrontState`), so the study reruns from scratch with its one command and resumes after an
interruption; rounds decided together run together on the process pool. Each job carries its
``route`` and ``round``; its place in the front (role, epsilon, round) is in its config
(``optimise.front.point``) and in the sweep columns ``sweep.optimise.front.point.*``.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from suspbench.config.loader import validate_config
from suspbench.config.schema import Config
from suspbench.config.sweep import expand_jobs, job_id
from suspbench.errors import ConfigError, UserError
from suspbench.study import Stage, problem_key

__all__ = [
    "FRONT_FN",
    "ROUTE_EPSILON",
    "ROUTE_NSGA",
    "FrontState",
    "base_key",
    "check_front_metrics",
    "front_stages",
    "run_front_study",
]

FRONT_FN = "suspbench.optimise.front_job:run_front_job"
ROUTE_EPSILON = "epsilon"
ROUTE_NSGA = "nsga2"


#: Front settings of the study as a whole (how it places its levels), not of any one job: left out of
#: every front job's config, so a job's id does not depend on them.
STUDY_ONLY = ("span",)


def _without_study_settings(config: dict[str, Any]) -> dict[str, Any]:
    """``config`` without :data:`STUDY_ONLY`; its top level, ``optimise`` and ``optimise.front`` are
    copies (the callers remove keys there), the rest is shared with ``config``, which stays as it is."""
    data = dict(config)
    opt = data.get("optimise")
    if isinstance(opt, dict):
        data["optimise"] = opt = dict(opt)
        front = opt.get("front")
        if isinstance(front, dict):
            opt["front"] = front = dict(front)
            for key in STUDY_ONLY:
                front.pop(key, None)
    return data


def base_key(config: dict[str, Any]) -> str:
    """The base a front job belongs to: its problem (:func:`suspbench.study.problem_key`) without its
    place in the front (``optimise.front.point``)."""
    data = _without_study_settings(config)
    front = (data.get("optimise") or {}).get("front")
    if isinstance(front, dict):
        front.pop("point", None)
    return problem_key(data)


def front_of(config: dict[str, Any]) -> str:
    """The front a base draws, whatever its structure: its base key without the ``suspension`` section
    and the element bounds (what ``structures`` sets per structure)."""
    data = _without_study_settings(config)
    data.pop("suspension", None)
    (data.get("optimise") or {}).pop("bounds", None)
    return base_key(data)


def is_baseline(config: dict[str, Any]) -> bool:
    """Whether a base is a ``structures.baseline`` job (the passive layout: k_r || c_r)."""
    return (config.get("suspension") or {}).get("layout") == "passive"


def check_front_metrics(cfg: Config) -> None:
    """A one-line :class:`ConfigError` naming ``optimise.front.minimise`` / ``.limit`` if the objective
    does not compute that metric (asked of the objective itself, on the first job's car)."""
    from suspbench.config.build import build_experiment
    from suspbench.optimise.front_job import front_problem
    from suspbench.optimise.objective import Objective

    front = cfg.optimise.front
    assert front is not None
    exp = build_experiment(cfg)
    names, _, passive, _ = front_problem(exp, cfg)
    if not names:
        raise ConfigError("optimise.bounds", None, "at least one tuned element (a front varies a design)")
    for key, metric in (("minimise", front.minimise), ("limit", front.limit)):
        try:
            Objective(exp.car, exp.road, names, passive, {metric: 1.0}, constraints="none")
        except (ValueError, KeyError):
            raise ConfigError(f"optimise.front.{key}", metric, "a metric the objective computes") from None


def _scaled(raw: dict[str, Any], factor: int) -> None:
    """Multiply the optimiser's budget in ``raw['optimise']`` by ``factor``: ``factor`` times the
    restarts (each a whole run: swarm or population, polish, and for a nested family its searches)."""
    opt = raw["optimise"]
    opt["restarts"] = int(opt.get("restarts", 8)) * factor


def front_job(
    base: dict[str, Any], role: str, epsilon: float | None = None, rnd: int = 0, factor: int = 1
) -> dict[str, Any]:
    """The runner job of ``base`` in ``role`` (``least_x``, ``least_y``, ``point``, ``nsga2``) at
    ``epsilon``, its ``rnd``-th rerun with ``factor`` times the budget (and the seed plus ``rnd``)."""
    raw = copy.deepcopy(_without_study_settings(base["config"]))  # validated below: a config of its own
    raw["optimise"]["front"]["point"] = {"role": role, "epsilon": epsilon, "round": rnd}
    if rnd:
        raw["optimise"]["seed"] = int(raw["optimise"].get("seed", 0)) + rnd
        _scaled(raw, factor)
    try:
        cfg = validate_config(raw, check_element_keys=False)
    except UserError as err:  # pragma: no cover - the base config validated
        raise ConfigError(err.path, err.value, err.expected) from None
    dump = cfg.model_dump(mode="json")
    swept = {
        **dict(base.get("swept") or {}),
        "optimise.front.point.role": role,
        "optimise.front.point.epsilon": epsilon,
    }
    route = ROUTE_NSGA if role == "nsga2" else ROUTE_EPSILON
    stage_round = 0 if role in ("least_x", "least_y", "nsga2") else 1 + rnd
    return {
        "job_id": job_id(dump),
        "config": dump,
        "swept": swept,
        "stage": {"route": route, "round": stage_round},
        "base": base_key(dump),
    }


@dataclass
class Outcome:
    """What the folder holds of one front job: feasibility, x and y (SI) of its optimum, or NSGA-II's set."""

    feasible: bool
    x: float
    y: float
    nsga: list[tuple[float, float]] = field(default_factory=list)


@dataclass
class FrontState:
    """The folder's results of the front's jobs, by job id (done jobs only; failed ones are absent)."""

    outcomes: dict[str, Outcome] = field(default_factory=dict)

    @classmethod
    def read(cls, out_dir: str | Path) -> FrontState:
        from suspbench.optimise.front_job import NSGA_CONDITION
        from suspbench.runner.store import load_parts, table_parts

        out_dir = Path(out_dir)
        parts = {**table_parts(out_dir), **load_parts(out_dir)} if out_dir.is_dir() else {}
        out: dict[str, Outcome] = {}
        for jid, part in parts.items():
            head = part["job"]
            front = ((part.get("config") or {}).get("optimise") or {}).get("front")
            if head.get("status") != "done" or not isinstance(front, dict):
                continue
            x_m, y_m = front["limit"], front["minimise"]
            got: dict[str, float] = {}
            sets: dict[str, dict[str, float]] = {}
            for r in part.get("metrics") or []:
                v = math.nan if r.get("value") is None else float(r["value"])
                if r.get("condition") == "optimisation" and r.get("case") == "optimised":
                    got[r["metric"]] = v
                elif r.get("condition") == NSGA_CONDITION:
                    sets.setdefault(r["case"], {})[r["metric"]] = v
            nsga = sorted((p[x_m], p[y_m]) for p in sets.values() if x_m in p and y_m in p)
            out[jid] = Outcome(
                bool(head.get("feasible")), got.get(x_m, math.nan), got.get(y_m, math.nan), nsga
            )
        return cls(out)

    def known(self, jobs: list[dict[str, Any]]) -> bool:
        return all(j["job_id"] in self.outcomes for j in jobs)


def _rank(o: Outcome) -> tuple[bool, float]:
    return (not o.feasible, o.y if math.isfinite(o.y) else math.inf)


def best_points(jobs: list[dict[str, Any]], state: FrontState) -> dict[tuple[str, int], tuple[dict, Outcome]]:
    """(base, level) -> the best run of that epsilon point (feasible first, then the lower y)."""
    best: dict[tuple[str, int], tuple[dict, Outcome]] = {}
    for j in jobs:
        o = state.outcomes.get(j["job_id"])
        if o is None or "level" not in j:
            continue
        key = (j["base"], j["level"])
        if key not in best or _rank(o) < _rank(best[key][1]):
            best[key] = (j, o)
    return best


def own_points(
    best: dict[tuple[str, int], tuple[dict, Outcome]],
    anchors: dict[str, tuple[dict, dict]],
    state: FrontState,
) -> dict[str, list[tuple[float, float]]]:
    """Per base, the feasible (x, y) of its own anchors and best epsilon points: a design that one of
    them found at x <= epsilon is feasible at that limit too, so a point it beats fell short."""
    out: dict[str, list[tuple[float, float]]] = {}
    runs = [(key, o) for (key, _), (_, o) in best.items()]
    runs += [(key, state.outcomes.get(j["job_id"])) for key, pair in anchors.items() for j in pair]
    for key, o in runs:
        if o is not None and o.feasible and math.isfinite(o.x) and math.isfinite(o.y):
            out.setdefault(key, []).append((o.x, o.y))
    return out


def beaten(eps: float, o: Outcome, nsga: list[tuple[float, float]], tol: float) -> bool:
    """Whether a feasible NSGA-II point with x <= eps has a y lower than the epsilon point's ``o`` by
    more than ``tol`` (relative to |y|), or exists where the epsilon point is infeasible.

    >>> o = Outcome(True, 2.0, 1.0)
    >>> beaten(2.0, o, [(1.5, 0.99)], 1e-3), beaten(2.0, o, [(2.5, 0.5)], 1e-3)
    (True, False)
    """
    lim = eps * (1.0 + 1e-9) + 1e-300
    cands = [y for x, y in nsga if x <= lim]
    if not cands:
        return False
    if not o.feasible or not math.isfinite(o.y):
        return True
    return o.y - min(cands) > tol * abs(o.y)


def _nsga_set(state: FrontState, job: dict[str, Any] | None) -> list[tuple[float, float]]:
    o = None if job is None else state.outcomes.get(job["job_id"])
    return [] if o is None else o.nsga


def widened(a_lo: Outcome, a_hi: Outcome, nsga: list[tuple[float, float]]) -> tuple[float, float]:
    """The range of the limited metric x: from the least x to x at the least y, each from its anchor,
    or from the NSGA-II set where that found a lower x (resp. a lower y) than the anchor did.

    >>> widened(Outcome(True, 2.0, 5.0), Outcome(True, 4.0, 1.0), [(1.5, 6.0), (5.0, 0.9)])
    (1.5, 5.0)
    >>> widened(Outcome(True, 2.0, 5.0), Outcome(True, 4.0, 1.0), [(3.0, 2.0)])
    (2.0, 4.0)
    """
    lo = a_lo.x
    hi, y_hi = (a_hi.x, a_hi.y) if a_hi.feasible and math.isfinite(a_hi.y) else (a_lo.x, math.inf)
    pts = [(x, y) for x, y in nsga if math.isfinite(x) and math.isfinite(y)]
    if pts:
        lo = min(lo, min(x for x, _ in pts))
        x_best, y_best = min(pts, key=lambda p: (p[1], p[0]))
        if y_best < y_hi:
            hi = x_best
    return lo, max(lo, hi)


def front_stages(cfg: Config, state: FrontState | None = None) -> list[Stage]:
    """Every stage of ``cfg``'s front study that the results in ``state`` decide, plus the next one
    undecided (``decided=False``, no jobs) and nothing after it."""
    front = cfg.optimise.front
    if front is None:
        raise ValueError("a config without optimise.front is not a front study")
    state = state or FrontState()
    bases = expand_jobs(cfg)
    for b in bases:
        b["key"] = base_key(b["config"])
    if front.span == "baseline" and not any(is_baseline(b["config"]) for b in bases):
        raise ConfigError(
            "optimise.front.span",
            "baseline",
            "a structures.baseline strut (whose range the levels follow), or 'own'",
        )
    first: list[dict[str, Any]] = []
    anchors: dict[str, tuple[dict, dict]] = {}
    for b in bases:
        if front.range is None:
            lo, hi = front_job(b, "least_x"), front_job(b, "least_y")
            anchors[b["key"]] = (lo, hi)
            first += [lo, hi]
        if front.nsga2 is not None:
            first.append(front_job(b, "nsga2"))
    nsga_of = {j["base"]: j for j in first if j["stage"]["route"] == ROUTE_NSGA}
    stages = [Stage(0, "anchors" + (" and NSGA-II" if front.nsga2 is not None else ""), first)]
    everything = list(first)
    if not state.known([j for pair in anchors.values() for j in pair] + list(nsga_of.values())):
        return [*stages, Stage(1, "epsilon points", [], decided=False)]
    from suspbench.optimise.front import epsilon_levels

    points: list[dict[str, Any]] = []
    levels: dict[tuple[str, int], float] = {}
    ranges: dict[str, tuple[float, float]] = {}
    for b in bases:
        if front.range is not None:
            ranges[b["key"]] = front.range
            continue
        a_lo, a_hi = (state.outcomes[j["job_id"]] for j in anchors[b["key"]])
        if a_lo.feasible and math.isfinite(a_lo.x) and math.isfinite(a_hi.x):
            ranges[b["key"]] = widened(a_lo, a_hi, _nsga_set(state, nsga_of.get(b["key"])))
        # else: no feasible anchor, no front for this base
    own = {key: epsilon_levels(lo, hi, front.points).tolist() for key, (lo, hi) in ranges.items()}
    extra = baseline_levels(bases, ranges, own, front.points) if front.span == "baseline" else {}
    for b in bases:
        if b["key"] not in own:
            continue
        for k, eps in enumerate(own[b["key"]] + extra.get(b["key"], [])):
            j = front_job(b, "point", float(eps))
            j["level"] = k
            levels[(b["key"], k)] = float(eps)
            points.append(j)
    stages.append(Stage(1, "epsilon points", points))
    everything += points
    nsga_jobs = nsga_of
    for rnd in range(1, front.rounds + 1):
        if not state.known(everything):
            return [*stages, Stage(1 + rnd, "rerun", [], decided=False)]
        best = best_points(everything, state)
        found = own_points(best, anchors, state)
        new = []
        for (key, k), (_, o) in sorted(best.items()):
            nj = nsga_jobs.get(key)
            others = found.get(key, []) + _nsga_set(state, nj)
            if beaten(levels[(key, k)], o, others, front.tolerance):
                base = next(b for b in bases if b["key"] == key)
                j = front_job(base, "point", levels[(key, k)], rnd, front.rerun_factor**rnd)
                j["level"] = k
                new.append(j)
        stages.append(Stage(1 + rnd, "rerun", new))
        everything += new
    return stages


def baseline_levels(
    bases: list[dict[str, Any]],
    ranges: dict[str, tuple[float, float]],
    own: dict[str, list[float]],
    points: int,
) -> dict[str, list[float]]:
    """``optimise.front.span: baseline``: for each base that puts fewer than half its ``points`` own
    levels in the range of its front's baseline strut, the baseline's levels that lie within the base's
    own range (below it no design is feasible; above it the unconstrained optimum is the point).

    A stiff positive-real family reaches limits many times lower and higher than the damper, so its
    own levels are spread over a range in which the damper's occupies a sliver; these extra levels put
    the bound at the damper's own limits, where a front is compared with the damper's."""
    ref: dict[str, str] = {}
    for b in bases:
        if is_baseline(b["config"]) and b["key"] in ranges:
            ref[front_of(b["config"])] = b["key"]
    out: dict[str, list[float]] = {}
    for b in bases:
        r = ref.get(front_of(b["config"]))
        if r is None or r == b["key"] or b["key"] not in ranges:
            continue
        (r_lo, r_hi), (lo, hi) = ranges[r], ranges[b["key"]]
        inside = sum(r_lo <= e <= r_hi for e in own[b["key"]])
        if 2 * inside >= points:
            continue
        add = [e for e in own[r] if lo <= e <= hi and e not in own[b["key"]]]
        if add:
            out[b["key"]] = add
    return out


def runner_jobs(jobs: list[dict[str, Any]], ladder: str | None = None) -> list[dict[str, Any]]:
    """The jobs as the runner takes them (the study's own keys dropped); with ``ladder`` (a folder), the
    nested positive-real points share their lower-degree rungs there."""
    extra = {"ladder": ladder} if ladder else {}
    return [{**{k: v for k, v in j.items() if k not in ("base", "level", "key")}, **extra} for j in jobs]


@dataclass
class FrontSummary:
    """What :func:`run_front_study` did: the run summary of each batch of stages, and every job."""

    stages: list[tuple[list[Stage], Any]] = field(default_factory=list)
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


def run_front_study(
    cfg: Config,
    out_dir: str | Path,
    *,
    say: Callable[[str], None] = lambda _m: None,
    **run_kwargs: Any,
) -> FrontSummary:
    """Run every stage of ``cfg``'s front into ``out_dir``: the stages the folder decides run together,
    then the ones their results decide, until the front is complete or a batch fails or is interrupted.
    ``run_kwargs`` go to :func:`suspbench.runner.run.run_jobs` (its ``fn`` is the front job)."""
    from suspbench.runner.run import run_jobs
    from suspbench.runner.store import assemble, parts_dir
    from suspbench.study import LADDER_FOLDER

    run_kwargs = {**run_kwargs, "fn": FRONT_FN}
    ladder = str(parts_dir(out_dir) / LADDER_FOLDER)
    check_front_metrics(cfg)
    out = FrontSummary()
    ran: set[int] = set()
    while True:
        stages = front_stages(cfg, FrontState.read(out_dir))
        todo = [s for s in stages if s.decided and s.round not in ran]
        if not todo:
            break
        ran.update(s.round for s in todo)
        jobs = [j for s in todo for j in s.jobs]
        if not jobs:
            continue
        for s in todo:
            if s.jobs:
                say(f"round {s.round} ({s.kind}): {len(s.jobs)} job{'s' if len(s.jobs) != 1 else ''}")
        earlier = [j["job_id"] for s in stages if s.decided for j in s.jobs]
        summary = run_jobs(runner_jobs(jobs, ladder), out_dir, study_jobs=earlier, **run_kwargs)
        run_kwargs["force"] = False
        out.stages.append((todo, summary))
        if not summary.ok:
            break
    out.jobs = runner_jobs([j for s in front_stages(cfg, FrontState.read(out_dir)) for j in s.jobs])
    if out.jobs:
        assemble(out_dir, out.jobs)
    return out


def front_plan_jobs(cfg: Config) -> list[dict[str, Any]]:
    """The jobs a front study will run before any result: round 0, and round 1 with ``range``, else one
    estimate of round 1 (``points`` per base at the anchors' cost): what ``suspbench plan`` prices."""
    stages = front_stages(cfg)
    jobs = runner_jobs(stages[0].jobs)
    front = cfg.optimise.front
    assert front is not None
    if len(stages) > 1 and stages[1].decided:
        jobs += runner_jobs(stages[1].jobs)
    else:
        anchors = [j for j in stages[0].jobs if j["stage"]["route"] == ROUTE_EPSILON][::2]
        for a in anchors:
            for k in range(front.points):
                jobs.append({**runner_jobs([a])[0], "job_id": f"{a['job_id'][:8]}{k:04x}"})
    return jobs

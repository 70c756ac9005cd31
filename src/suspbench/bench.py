"""Benchmarks: the speed targets of the README, measured (never as timed unit tests).

``suspbench bench`` (:mod:`suspbench.cli.bench`) runs :func:`run_benchmarks`; ``make bench`` too. Each part
adds keys to the result (names and ``--json`` keys are stable):

============  =========================================================================================
part          keys
============  =========================================================================================
spectral      ``spectral_evals_per_s``: stationary RMS evaluations per second by the default (exact)
              evaluator, bridge (a) series, batches of 40; ``grid_evals_per_s`` the same by the
              frequency grid, ``spectral_over_grid`` their ratio, ``eig_bound_evals_per_s`` the rate of
              ``numpy.linalg.eig`` alone on the same part matrices (the modal method's ceiling)
time          ``time_evals_per_s``: 10 s time-domain random-road simulations per second
solve_ivp     ``solve_ivp_evals_per_s`` (and the ratios ``time_over_solve_ivp``, ``spectral_over_time``)
pso           ``pso_40x100_s``: wall time of a 40-particle, 100-iteration PSO on bridge (a)
optimum       ``pso_default_s``: wall time of the default optimisation (restarts and polish included) on
              bridge (a), series, ``constraints: none``; ``optimum_gap``: its objective minus the long DE
              reference (:mod:`suspbench.optimise.reference`; within 1e-4 is the accuracy target)
sweep         ``paper_sweep_s``; ``speedup_2_workers``: the median over ``speedup_2_workers_runs`` (3) runs
              of the 1- over the 2-worker wall time of a 6-job matrix, ``speedup_2_workers_min`` and
              ``_max`` its range, ``sweep6_1_worker_s`` and ``sweep6_2_workers_s`` the median times
search        ``search_s``: configs/search.yaml (the structure search) from scratch on 2 workers
structures    ``structures_148_s``: cold enumeration of the 148 networks of <= 5 elements, <= 2 reactive
============  =========================================================================================
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable, Sequence

import numpy as np


def _rate(fn: Callable[[], int], min_time: float = 1.0, max_reps: int = 10_000) -> float:
    """Evaluations per second of ``fn`` (which returns how many evaluations it did)."""
    fn()  # warm-up
    n = 0
    reps = 0
    t0 = time.perf_counter()
    while True:
        n += fn()
        reps += 1
        el = time.perf_counter() - t0
        if el >= min_time or reps >= max_reps:
            return n / el


def _paper_setup():
    from suspbench.physics.library import PAPER_VALUES
    from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
    from suspbench.physics.vehicle import PAPER_VEHICLE as V
    from suspbench.physics.vehicle import build_car

    car = build_car(V, "series", "bridge_a", PAPER_VALUES["bridge_a"])
    road = RoadSpec(
        "filtered", ISO_CLASSES["C"], 20.0, delay=resolve_delay("wheelbase", V.l1, V.l2, V.track, 20.0)
    )
    return car, road


def bench_spectral(batch: int = 40, evaluator: str = "exact") -> float:
    """Stationary-RMS evaluations per second (bridge_a, series, batches of 40) by ``evaluator``."""
    from suspbench.physics import exact
    from suspbench.physics.library import PAPER_VALUES

    car, road = _paper_setup()
    rng = np.random.default_rng(0)
    params = {k: v * rng.uniform(0.5, 1.5, batch) for k, v in PAPER_VALUES["bridge_a"].items()}

    def run() -> int:
        exact.stationary_rms(car, road, params, evaluator)
        return batch

    return _rate(run, min_time=2.0)


def bench_time() -> float:
    from suspbench.physics import timedomain

    car, road = _paper_setup()
    seeds = iter(range(10**6))

    def run() -> int:
        timedomain.random_rms(car, road, duration=10.0, dt=0.5e-3, seed=next(seeds), discard=0.0)
        return 1

    return _rate(run, min_time=2.0)


def bench_solve_ivp() -> float:
    from suspbench.physics import timedomain

    car, road = _paper_setup()

    def run() -> int:
        timedomain.solve_ivp_rms(car, road, duration=10.0, dt=0.5e-3, seed=1)
        return 1

    return _rate(run, min_time=0.5, max_reps=1)


def bench_pso() -> float:
    """Wall time of a 40-particle, 100-iteration PSO on bridge_a (series layout, paper conditions)."""
    from suspbench.optimise.objective import Objective
    from suspbench.optimise.pso import minimise
    from suspbench.optimise.space import SearchSpace
    from suspbench.physics import exact
    from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
    from suspbench.physics.vehicle import PAPER_VEHICLE as V
    from suspbench.physics.vehicle import build_car, passive_car

    u = 20 / 3.6
    road = RoadSpec("filtered", ISO_CLASSES["C"], u, delay=resolve_delay("wheelbase", V.l1, V.l2, V.track, u))
    car = build_car(V, "series", "bridge_a", {})
    passive = {k: float(v[0]) for k, v in exact.rms(passive_car(V), road).items()}
    names = ("C1", "L1", "R1", "R2", "R3")
    obj = Objective(car, road, names, passive, reference=passive_car(V))
    space = SearchSpace([0.0] * 5, [10e-3, 100e-3, 5000.0, 5000.0, 5000.0], "log", names=names)
    t0 = time.perf_counter()
    minimise(obj, space, seed=1, particles=40, iterations=100)
    return time.perf_counter() - t0


def bench_optimum() -> dict[str, float]:
    """The default optimiser (seed 0) on bridge_a/series/none: wall time and gap to the DE reference."""
    import math

    from suspbench import PHYSICS_VERSION
    from suspbench.optimise.reference import load_reference, run_case

    case = "bridge_a/series/none"
    _, res = run_case(case)
    try:  # NaN while the committed reference is missing or computed with other physics
        ref = load_reference()
        gap = (
            res.fun - ref["cases"][case]["objective"]
            if ref["physics_version"] == PHYSICS_VERSION
            else math.nan
        )
    except (FileNotFoundError, KeyError):
        gap = math.nan
    return {"pso_default_s": res.wall_s, "optimum_gap": gap}


#: Runs of the 1- vs 2-worker speed-up; ``speedup_2_workers`` is their median (one run on a shared machine
#: swings by +-0.2).
SPEEDUP_RUNS = 3


def speedup_summary(times: Sequence[tuple[float, float]]) -> dict[str, float]:
    """The speed-up keys from ``(t_1_worker, t_2_workers)`` per run: the median ratio and its range.

    ``sweep6_1_worker_s`` and ``sweep6_2_workers_s`` are the median wall times over the runs.
    """
    ratios = [t1 / t2 for t1, t2 in times]
    return {
        "sweep6_1_worker_s": float(np.median([t1 for t1, _ in times])),
        "sweep6_2_workers_s": float(np.median([t2 for _, t2 in times])),
        "speedup_2_workers": float(np.median(ratios)),
        "speedup_2_workers_min": float(min(ratios)),
        "speedup_2_workers_max": float(max(ratios)),
        "speedup_2_workers_runs": float(len(ratios)),
    }


def bench_sweep(runs: int = SPEEDUP_RUNS, note: Callable[[str], None] | None = None) -> dict[str, float]:
    """configs/paper.yaml end to end (2 workers), and the 1- vs 2-worker speed-up on a 6-job matrix,
    measured ``runs`` times (the order of the 1- and 2-worker runs alternates, so that a drift in the
    machine's load does not favour one); see :func:`speedup_summary`. ``note(text)`` is told each step."""
    say = note or (lambda text: None)
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand
    from suspbench.runner.run import run_jobs

    cfg_path = os.path.join(os.getcwd(), "configs", "paper.yaml")
    jobs = expand(load_config(cfg_path))
    # the speed-up matrix: the same six jobs with 10x the iterations (~15 s each), so that the measurement
    # is about parallel scaling rather than worker start-up (~2 s to spawn and import)
    long_jobs = expand(load_config(cfg_path, ["optimise.pso.iterations=1000", "optimise.restarts=1"]))
    out = {}
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        say("configs/paper.yaml on 2 workers")
        t0 = time.perf_counter()
        run_jobs(jobs, os.path.join(tmp, "paper"), workers=2, quiet=True, progress=False)
        out["paper_sweep_s"] = time.perf_counter() - t0

        def timed(workers: int, run: int) -> float:
            say(f"speed-up run {run + 1}/{runs}: 6 long jobs on {workers} worker{'s' if workers > 1 else ''}")
            t0 = time.perf_counter()
            run_jobs(
                long_jobs, os.path.join(tmp, f"w{workers}-{run}"), workers=workers, quiet=True, progress=False
            )
            return time.perf_counter() - t0

        for run in range(runs):
            order = (2, 1) if run % 2 == 0 else (1, 2)
            t = {w: timed(w, run) for w in order}
            times.append((t[1], t[2]))
    out.update(speedup_summary(times))
    return out


def bench_search() -> float:
    """Wall time of configs/search.yaml (the structure search, issue 13) on 2 workers, from scratch
    (expansion, enumeration and every job)."""
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand
    from suspbench.runner.run import run_jobs

    t0 = time.perf_counter()
    jobs = expand(load_config(os.path.join(os.getcwd(), "configs", "search.yaml")))
    with tempfile.TemporaryDirectory() as tmp:
        run_jobs(jobs, os.path.join(tmp, "search"), workers=2, quiet=True, progress=False)
    return time.perf_counter() - t0


def bench_structures() -> dict[str, float]:
    """Cold enumeration (caches cleared) of Morelli & Smith's class: 148 networks of <= 5 elements."""
    from suspbench.physics import structures

    structures.clear_caches()
    t0 = time.perf_counter()
    structures.enumerate_structures(max_elements=5, max_reactive=2)
    return {"structures_148_s": time.perf_counter() - t0}


#: The README's targets per key.
TARGETS: dict[str, str] = {
    "spectral_evals_per_s": ">= 15000 /s",
    "pso_40x100_s": "<= 2 s",
    "pso_default_s": "<= 3 s",
    "optimum_gap": "|gap| <= 1e-4",
    "paper_sweep_s": "<= 60 s",
    "speedup_2_workers": ">= 1.7",
    "search_s": "<= 300 s (aim < 60 s)",
    "structures_148_s": "<= 5 s",
}


#: part -> function returning its measurements. A new benchmark is one entry here (and a row in the
#: module docstring); ``--only`` and the ``--json`` keys follow.
#: Each is called with ``note``, a callable that reports progress within a long part (one line).
BENCHMARKS: dict[str, Callable[[Callable[[str], None]], dict[str, float]]] = {
    "spectral": lambda note: _spectral_and_grid(),
    "time": lambda note: {"time_evals_per_s": bench_time()},
    "solve_ivp": lambda note: {"solve_ivp_evals_per_s": bench_solve_ivp()},
    "pso": lambda note: {"pso_40x100_s": bench_pso()},
    "optimum": lambda note: bench_optimum(),
    "sweep": lambda note: bench_sweep(note=note),
    "search": lambda note: {"search_s": bench_search()},
    "structures": lambda note: bench_structures(),
}
PARTS: tuple[str, ...] = tuple(BENCHMARKS)


def bench_eig_bound(batch: int = 40) -> float:
    """Parameter sets per second of ``numpy.linalg.eig`` alone on the exact evaluator's two part
    matrices (symmetric and antisymmetric state matrices of bridge_a, series, batches of 40): the
    ceiling of the modal method on this machine's LAPACK, whatever else is made faster."""
    from suspbench.physics import exact
    from suspbench.physics.library import PAPER_VALUES

    car, _ = _paper_setup()
    rng = np.random.default_rng(0)
    params = {k: v * rng.uniform(0.5, 1.5, batch) for k, v in PAPER_VALUES["bridge_a"].items()}
    sym, anti = exact.symmetric_parts(car, params)

    def run() -> int:
        np.linalg.eig(sym.A)
        np.linalg.eig(anti.A)
        return batch

    return _rate(run, min_time=1.0)


def _spectral_and_grid() -> dict[str, float]:
    """The default (exact) evaluator, the old grid evaluator on the same batches, their ratio, and the
    LAPACK eigen-decomposition ceiling of the exact evaluator (``eig_bound_evals_per_s``)."""
    exact_rate, grid_rate = bench_spectral(), bench_spectral(evaluator="grid")
    return {
        "spectral_evals_per_s": exact_rate,
        "grid_evals_per_s": grid_rate,
        "spectral_over_grid": exact_rate / grid_rate,
        "eig_bound_evals_per_s": bench_eig_bound(),
    }


def run_benchmarks(
    parts: Sequence[str] | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    note: Callable[[str], None] | None = None,
) -> dict[str, float]:
    """Run the benchmark ``parts`` (default all, in :data:`PARTS` order).

    ``progress(part, i, n)`` is called before part ``i`` of ``n``; ``note(text)`` by a long part for each
    of its steps. Ratios of rates measured in the same
    run are added: ``time_over_solve_ivp``, ``spectral_over_time``.
    """
    from suspbench.errors import UsageError

    for p in parts or ():
        if p not in BENCHMARKS:
            raise UsageError("--only", p, f"one of {', '.join(BENCHMARKS)}")
    todo = [p for p in BENCHMARKS if not parts or p in parts]
    res: dict[str, float] = {}
    for i, part in enumerate(todo):
        if progress is not None:
            progress(part, i, len(todo))
        res.update(BENCHMARKS[part](note or (lambda text: None)))
    if "time_evals_per_s" in res and "solve_ivp_evals_per_s" in res:
        res["time_over_solve_ivp"] = res["time_evals_per_s"] / res["solve_ivp_evals_per_s"]
    if "spectral_evals_per_s" in res and "time_evals_per_s" in res:
        res["spectral_over_time"] = res["spectral_evals_per_s"] / res["time_evals_per_s"]
    return res

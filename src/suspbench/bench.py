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
exact         ``exact_evals_per_s``: ``{"1": ..., "6": ..., "40": ..., "640": ...}``, exact-evaluator
              (``exact.rms``) evaluations per second per batch size on a fixed workload (bridge (a),
              series, the optimisation road, Table 2's values x uniform [0.5, 1.5], seed 0), the median
              of ``exact_repeats`` (5) measurements, ``exact_evals_per_s_range`` their [min, max];
              ``baseline_exact_evals_per_s`` (and ``_range``) the same on ``baseline_commit``'s evaluator
              (``--baseline``, default 8c858e1, a git worktree in ~/.cache/suspbench-bench; timed in
              turns with this tree's, one batch size at a time), ``exact_speedup`` the ratio of the
              medians per batch size (and ``exact_speedup_range``), ``exact_speedup_paired`` the median
              of the repeats' own ratios (and ``_range``), ``exact_speedup_best`` the ratio of the best
              rates; ``exact_compile_cold_s`` / ``exact_compile_warm_s``: a fresh
              process's import of the evaluator plus its first call, NUMBA_CACHE_DIR empty / filled
              (medians of 3, ``_range`` keys, ``exact_compile_detail`` the split)
time          ``time_evals_per_s``: 10 s time-domain random-road simulations per second
solve_ivp     ``solve_ivp_evals_per_s`` (and the ratios ``time_over_solve_ivp``, ``spectral_over_time``)
pso           ``pso_40x100_s``: wall time of a 40-particle, 100-iteration PSO on bridge (a)
optimum       ``pso_default_s``: wall time of the default optimisation (restarts and polish included) on
              bridge (a), series, ``constraints: none``; ``optimum_gap``: its objective minus the long DE
              reference (:mod:`suspbench.optimise.reference`; within 1e-4 is the accuracy target)
search_job    ``search_job_s``: wall time of one polish-heavy job of configs/search.yaml (series, Eq. 15,
              c_r tuned: profiled c, 2 restarts, each polished) for bridge (a); ``search_job_objective``
sweep         ``paper_sweep_s``; ``speedup_2_workers``: the median over ``speedup_2_workers_runs`` (3) runs
              of the 1- over the 2-worker wall time of a 6-job matrix, ``speedup_2_workers_min`` and
              ``_max`` its range, ``sweep6_1_worker_s`` and ``sweep6_2_workers_s`` the median times;
              ``speedup_2_workers_contention``, ``_packing``, ``_packing_best``, ``_pool`` and ``_serial``
              the medians of the factors it is made of (:func:`speedup_factors`: where the rest goes);
              ``speedup_2_workers_reference`` (``_min``, ``_max``) the same ratio for a fixed plain
              CPU-bound workload measured after each run (what the machine gave at that moment) and
              ``speedup_2_workers_of_reference`` the matrix's share of it (:func:`speedup_summary`)
speedup       (``--only speedup``; not in the default run) the speed-up keys of ``sweep`` alone, without
              ``paper_sweep_s``: an untimed short run of the matrix on 2 workers first starts the fork
              server, as the paper sweep does in ``sweep``
search        ``search_s``: configs/search.yaml (the structure search) from scratch on 2 workers
e2e           (``--only e2e``; not in the default run) ``e2e_bridge_a_s``: ``suspbench optimise
              configs/bridge_a.yaml`` (the default optimiser, its evaluations included) as a fresh
              process on 1 worker into an empty folder, the median of ``e2e_repeats`` (3) runs with
              ``_range``; ``baseline_e2e_bridge_a_s`` the same command on ``baseline_commit``'s tree (its
              own config file and CLI), timed in turns with this tree's; ``e2e_speedup`` their ratio;
              ``e2e_fixed_s`` the same command at the smallest budget (what no optimiser removes) and
              ``e2e_speedup_ceiling`` the baseline's time over it
structures    ``structures_148_s``: cold enumeration of the 148 networks of <= 5 elements, <= 2 reactive
bound_job     (``--only bound_job``; not in the default run) ``bound_job_s``: one job of
              configs/bound.yaml (degree 2, series, Eq. 15, seed 0, one restart: the ladder, its nested
              searches and the polish) in a fresh process, the job's own wall time, median of
              ``bound_job_repeats`` (2) with ``_range``; ``baseline_bound_job_s`` the same job on commit
              56a16ad's tree (the array code of the positive-real test and the dense grid), in turns;
              ``bound_job_speedup`` their ratio; ``bound_job_identical``: both trees give the same
              objective, to the last bit, and the same evaluation count
exact_stages  (``--only exact_stages``; not in the default run) ``exact_stage_us``: per part of the
              exact workload (keyed by its state dimension), microseconds per set of the kernel up to
              each stage (balance, Hessenberg form, eigenvalues, the whole modal solve), batch 640;
              ``exact_set_us`` the whole evaluation per set (:func:`bench_exact_stages`)
============  =========================================================================================
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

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
    from suspbench.paper import PAPER_VALUES
    from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
    from suspbench.physics.vehicle import PAPER_VEHICLE as V
    from suspbench.physics.vehicle import build_car

    car = build_car(V, "series", "bridge_a", PAPER_VALUES["bridge_a"])
    road = RoadSpec(
        "filtered", ISO_CLASSES["C"], 20.0, delay=resolve_delay("wheelbase", V.l1, V.l2, V.track, 20.0)
    )
    return car, road


def _scaled_sets(batch: int, seed: int = 0) -> dict[str, np.ndarray]:
    """``batch`` parameter sets of bridge (a): Table 2's values times independent uniform factors in
    [0.5, 1.5] (``seed``), the workload of the evaluator rates."""
    from suspbench.paper import PAPER_VALUES

    rng = np.random.default_rng(seed)
    return {k: v * rng.uniform(0.5, 1.5, batch) for k, v in PAPER_VALUES["bridge_a"].items()}


def bench_spectral(batch: int = 40, evaluator: str = "exact") -> float:
    """Stationary-RMS evaluations per second (bridge_a, series, batches of 40) by ``evaluator``."""
    from suspbench.physics import exact

    car, road = _paper_setup()
    params = _scaled_sets(batch)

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


def speedup_summary(
    times: Sequence[tuple[float, float]],
    jobs: Sequence[tuple[Any, Any] | None] = (),
    reference: Sequence[tuple[float, float]] = (),
) -> dict[str, float]:
    """The speed-up keys from ``(t_1_worker, t_2_workers)`` per run: the median ratio and its range.

    ``sweep6_1_worker_s`` and ``sweep6_2_workers_s`` are the median wall times over the runs. ``jobs``:
    per run, the (1-worker, 2-worker) job tables (``wall_s``, ``started``, ``finished``), or None; where
    every run has them, the medians of :func:`speedup_factors` are added as ``speedup_2_workers_<factor>``.
    ``reference``: per run, the reference workload's (1-process, 2-process) times
    (:func:`reference_speedup`); where given, ``speedup_2_workers_reference`` (the median of their
    ratios, with ``_min`` / ``_max``) and ``speedup_2_workers_of_reference`` (the median over the runs of
    the matrix's speed-up over the reference's: the share of what the machine gave plain work that
    the pool turned into speed-up).

    >>> s = speedup_summary([(10.0, 5.5)], reference=[(2.0, 1.1)])
    >>> round(s["speedup_2_workers"], 3), round(s["speedup_2_workers_of_reference"], 3)
    (1.818, 1.0)
    """
    ratios = [t1 / t2 for t1, t2 in times]
    out = {
        "sweep6_1_worker_s": float(np.median([t1 for t1, _ in times])),
        "sweep6_2_workers_s": float(np.median([t2 for _, t2 in times])),
        "speedup_2_workers": float(np.median(ratios)),
        "speedup_2_workers_min": float(min(ratios)),
        "speedup_2_workers_max": float(max(ratios)),
        "speedup_2_workers_runs": float(len(ratios)),
    }
    if jobs and len(jobs) == len(times) and all(j is not None for j in jobs):
        factors = [speedup_factors(t1, t2, *j) for (t1, t2), j in zip(times, jobs, strict=True)]
        for key in factors[0]:
            out[f"speedup_2_workers_{key}"] = float(np.median([f[key] for f in factors]))
    if reference:
        ref = [r1 / r2 for r1, r2 in reference]
        out["speedup_2_workers_reference"] = float(np.median(ref))
        out["speedup_2_workers_reference_min"] = float(min(ref))
        out["speedup_2_workers_reference_max"] = float(max(ref))
        out["speedup_2_workers_of_reference"] = float(
            np.median([r / q for r, q in zip(ratios, ref, strict=True)])
        )
    return out


def best_makespan(durations: Sequence[float]) -> float:
    """The shortest wall time in which two processes run jobs of these ``durations`` (each job on one
    process, start to end), by trying every split (jobs of a small matrix only: 2^(n - 1) splits).

    >>> best_makespan([3.0, 3.0, 2.0, 2.0, 2.0])  # {3, 3} and {2, 2, 2}; longest-first gives 7
    6.0
    """
    d = [float(x) for x in durations]
    if len(d) > 20:
        raise ValueError(f"{len(d)} jobs: the exhaustive split is for at most 20")
    total, best = sum(d), sum(d)
    for mask in range(1 << max(len(d) - 1, 0)):  # the last job always on the second process
        side = sum(x for i, x in enumerate(d[:-1]) if mask >> i & 1)
        best = min(best, max(side, total - side))
    return best


def speedup_factors(t1: float, t2: float, jobs1: Any, jobs2: Any) -> dict[str, float]:
    """Where the 2-worker speed-up ``t1 / t2`` falls short of 2, from the two runs' job tables (pandas
    frames with ``wall_s`` and, for the 2-worker run, ``started`` and ``finished``). With J1, J2 the summed
    job times of the runs and ``span`` the 2-worker run's first start to last finish,

        t1 / t2 = 2 * contention * packing * pool * serial

    ``contention`` = J1 / J2 (a job is slower beside another: shared caches, memory, the machine's other
    load); ``packing`` = (J2 / 2) / span (both processes busy while jobs remain; at most
    ``packing_best`` = (J2 / 2) / :func:`best_makespan` of the 2-worker job times: the best any order of
    these jobs allows); ``pool`` = span / t2 (starting and stopping the workers, assembling the tables);
    ``serial`` = t1 / J1 (the same outside the jobs in the 1-worker run, >= 1).
    """
    j1, j2 = float(jobs1["wall_s"].sum()), float(jobs2["wall_s"].sum())
    span = (jobs2["finished"].max() - jobs2["started"].min()).total_seconds()
    return {
        "contention": j1 / j2,
        "packing": (j2 / 2.0) / span,
        "packing_best": (j2 / 2.0) / best_makespan(list(jobs2["wall_s"])),
        "pool": span / t2,
        "serial": t1 / j1,
    }


def _run_job_times(out_dir: str) -> Any:
    """The job table of a finished run (``wall_s``, ``started``, ``finished``: its provenance), or None."""
    f = Path(out_dir) / "provenance.parquet"
    if not f.is_file():
        return None
    import pandas as pd

    return pd.read_parquet(f, columns=["job_id", "wall_s", "started", "finished"])


def _speedup_jobs(cfg_path: str, *overrides: str) -> list[Any]:
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand

    return expand(load_config(cfg_path, list(overrides)))


#: The speed-up matrix: configs/paper.yaml's six jobs with 10x the iterations and one restart (2-5 s each
#: on the reference machine), so that the measurement is about parallel scaling rather than start-up.
SPEEDUP_SET = ("optimise.pso.iterations=1000", "optimise.restarts=1")


#: The fixed reference workload of the speed-up: per process, this many 11 x 11 real eigenvalue problems
#: (``numpy.linalg.eigvals`` on one BLAS thread) and pure-Python multiply-adds, about 1 s each on the
#: reference machine: plain CPU-bound work with no pool, no files and no imbalance.
REFERENCE_EIGS, REFERENCE_LOOP = 40_000, 6_000_000


def reference_work(eigs: int = REFERENCE_EIGS, loop: int = REFERENCE_LOOP) -> float:
    """Wall time of one process's share of the speed-up's reference workload (:data:`REFERENCE_EIGS`)."""
    from threadpoolctl import threadpool_limits

    t0 = time.perf_counter()
    a = np.random.default_rng(0).standard_normal((11, 11))
    with threadpool_limits(limits=1):
        for _ in range(eigs):
            np.linalg.eigvals(a)
    s = 0
    for i in range(loop):
        s += i * i
    return time.perf_counter() - t0


def reference_speedup(eigs: int = REFERENCE_EIGS, loop: int = REFERENCE_LOOP) -> tuple[float, float]:
    """(one process, two processes) wall times of two shares of the reference workload
    (:func:`reference_work`): in turn in this process, then at once in two forked processes. Their
    ratio is what the machine gives plain CPU-bound work at that moment (2 on an idle 2-core machine)."""
    import multiprocessing as mp

    t0 = time.perf_counter()
    for _ in range(2):
        reference_work(eigs, loop)
    t1 = time.perf_counter() - t0
    procs = [mp.get_context("fork").Process(target=reference_work, args=(eigs, loop)) for _ in range(2)]
    t0 = time.perf_counter()
    for p in procs:
        p.start()
    for p in procs:
        p.join()
    return t1, time.perf_counter() - t0


def _speedup_runs(
    tmp: str, runs: int, say: Callable[[str], None], jobs: Sequence[Any]
) -> tuple[list[tuple[float, float]], list[tuple[Any, Any] | None], list[tuple[float, float]]]:
    """``runs`` pairs of (1-worker, 2-worker) wall times of ``jobs``, the order alternating (2-1, 1-2, ...),
    per pair the two runs' job tables (:func:`_run_job_times`; None where one is missing), and per pair
    the reference workload's (1-process, 2-process) times (:func:`reference_speedup`), measured
    right after it.

    Each timed run is a whole ``run_jobs`` call as ``suspbench optimise --workers N`` makes it: with 2
    workers its clock includes starting the pool's workers (forked from the fork server) and shutting
    them down; the fork server itself, started once per process, is started before (see the callers)."""
    from suspbench.runner.run import run_jobs

    def timed(workers: int, run: int) -> float:
        say(f"speed-up run {run + 1}/{runs}: 6 long jobs on {workers} worker{'s' if workers > 1 else ''}")
        t0 = time.perf_counter()
        run_jobs(jobs, os.path.join(tmp, f"w{workers}-{run}"), workers=workers, quiet=True, progress=False)
        return time.perf_counter() - t0

    times, tables, refs = [], [], []
    for run in range(runs):
        order = (2, 1) if run % 2 == 0 else (1, 2)
        t = {w: timed(w, run) for w in order}
        times.append((t[1], t[2]))
        j1, j2 = (_run_job_times(os.path.join(tmp, f"w{w}-{run}")) for w in (1, 2))
        tables.append(None if j1 is None or j2 is None else (j1, j2))
        say(f"speed-up run {run + 1}/{runs}: the reference workload on 1 and 2 processes")
        refs.append(reference_speedup())
    return times, tables, refs


def _warm_in_process(jobs: Sequence[Any], tmp: str) -> None:
    """The matrix at a few iterations on 1 worker (in this process, untimed): the 1-worker runs then
    start as warm as the 2-worker runs, whose workers fork from the preloaded fork server (the library
    imports scipy.stats and the kernels where first used; the first in-process job would pay for them)."""
    from suspbench.runner.run import run_jobs

    run_jobs(jobs, os.path.join(tmp, "warm-1"), workers=1, quiet=True, progress=False)


def bench_sweep(runs: int = SPEEDUP_RUNS, note: Callable[[str], None] | None = None) -> dict[str, float]:
    """configs/paper.yaml end to end (2 workers), and the 1- vs 2-worker speed-up on a 6-job matrix,
    measured ``runs`` times (the order of the 1- and 2-worker runs alternates, so that a drift in the
    machine's load does not favour one); see :func:`speedup_summary`. ``note(text)`` is told each step.
    The paper sweep starts this process's fork server, which the speed-up runs then fork workers from."""
    say = note or (lambda text: None)
    from suspbench.runner.run import run_jobs

    cfg_path = os.path.join(os.getcwd(), "configs", "paper.yaml")
    jobs = _speedup_jobs(cfg_path)
    long_jobs = _speedup_jobs(cfg_path, *SPEEDUP_SET)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        say("configs/paper.yaml on 2 workers")
        t0 = time.perf_counter()
        run_jobs(jobs, os.path.join(tmp, "paper"), workers=2, quiet=True, progress=False)
        out["paper_sweep_s"] = time.perf_counter() - t0
        _warm_in_process(_speedup_jobs(cfg_path, "optimise.pso.iterations=5", "optimise.restarts=1"), tmp)
        times, tables, refs = _speedup_runs(tmp, runs, say, long_jobs)
    out.update(speedup_summary(times, tables, refs))
    return out


def bench_speedup(runs: int = SPEEDUP_RUNS, note: Callable[[str], None] | None = None) -> dict[str, float]:
    """The speed-up of :func:`bench_sweep` alone (its keys but ``paper_sweep_s``): an untimed 2-worker run
    of the matrix at 5 iterations first starts the fork server, as the paper sweep does in ``sweep``."""
    say = note or (lambda text: None)
    from suspbench.runner.run import run_jobs

    cfg_path = os.path.join(os.getcwd(), "configs", "paper.yaml")
    warm = _speedup_jobs(cfg_path, "optimise.pso.iterations=5", "optimise.restarts=1")
    long_jobs = _speedup_jobs(cfg_path, *SPEEDUP_SET)
    with tempfile.TemporaryDirectory() as tmp:
        say("starting the fork server: the matrix at 5 iterations on 2 workers (not timed)")
        run_jobs(warm, os.path.join(tmp, "warm"), workers=2, quiet=True, progress=False)
        _warm_in_process(warm, tmp)
        times, tables, refs = _speedup_runs(tmp, runs, say, long_jobs)
    return speedup_summary(times, tables, refs)


def bench_search() -> float:
    """Wall time of configs/search.yaml (the structure search's first pass) on 2 workers, from scratch
    (expansion, enumeration and every job)."""
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand
    from suspbench.runner.run import run_jobs

    t0 = time.perf_counter()
    jobs = expand(load_config(os.path.join(os.getcwd(), "configs", "search.yaml")))
    with tempfile.TemporaryDirectory() as tmp:
        run_jobs(jobs, os.path.join(tmp, "search"), workers=2, quiet=True, progress=False)
    return time.perf_counter() - t0


#: The search job of ``search_job_s``: configs/search.yaml's cell "series layout, Eq. 15 constraints,
#: c_r tuned" (its zip column: a profiled c, 2 restarts, each polished), for one network.
SEARCH_JOB_NETWORK = "bridge_a"


def search_job(network: str = SEARCH_JOB_NETWORK) -> dict[str, Any]:
    """The job dict of configs/search.yaml's series / Eq. 15 / c_r-tuned cell for ``network`` alone:
    the config's settings with that zip column applied, no other sweep axis (the paper's inertance)
    and ``structures: {networks: [network]}`` in place of the enumerated class."""
    from suspbench.config.loader import read_yaml, set_path, validate_config
    from suspbench.config.sweep import expand

    path = os.path.join(os.getcwd(), "configs", "search.yaml")
    with open(path, encoding="utf-8") as fh:
        raw = read_yaml(fh.read(), path)
    (group,) = raw["zip"]
    cells = [
        i
        for i, layout in enumerate(group["suspension.layout"])
        if layout == "series"
        and group["optimise.constraints"][i] == "paper"
        and group["optimise.bounds.c"][i] is not None
    ]
    data = {k: v for k, v in raw.items() if k not in ("zip", "sweep")}
    for key, values in group.items():
        set_path(data, key, values[cells[0]])
    data["structures"] = {"networks": [network]}
    data["name"] = "bench_search_job"
    (job,) = expand(validate_config(data, path))
    return job.to_dict()


def bench_search_job() -> dict[str, float]:
    """Wall time of one polish-heavy search job (:func:`search_job`, bridge (a)) in this process."""
    from suspbench.optimise.job import run_job

    job = search_job()
    t0 = time.perf_counter()
    res = run_job(job)
    return {"search_job_s": time.perf_counter() - t0, "search_job_objective": float(res["job"]["objective"])}


def bench_structures() -> dict[str, float]:
    """Cold enumeration (caches cleared) of Morelli & Smith's class: 148 networks of <= 5 elements."""
    from suspbench.physics import structures

    structures.clear_caches()
    t0 = time.perf_counter()
    structures.enumerate_structures(max_elements=5, max_reactive=2)
    return {"structures_148_s": time.perf_counter() - t0}


# ------------------------------------------------------------------------------ exact evaluator rates

#: Batch sizes of the exact-evaluator rates (``exact_evals_per_s`` is keyed by ``str(batch)``).
EXACT_BATCHES: tuple[int, ...] = (1, 6, 40, 640)
#: Seed of the workload's random parameter sets.
EXACT_SEED = 0
#: Measurements per batch size; the medians and their [min, max] ranges are reported.
EXACT_REPEATS = 5
#: Seconds each measurement of one batch size lasts (at least one call).
EXACT_MIN_TIME = 0.5
#: Fresh processes timed for each of the cold- and warm-cache compile times.
COMPILE_REPEATS = 3
#: The baseline evaluator (``--baseline``): the exact evaluator before the numba rewrite.
BASELINE_COMMIT = "8c858e1"
#: Distinct parameter sets cycled through per batch size (no evaluation sees the same set twice running).
_EXACT_SETS = 4

#: The timing program, run as ``python -c`` in a subprocess with ``PYTHONPATH=<tree>/src``, so that one
#: and the same workload is timed on this tree's evaluator and on a baseline commit's. It uses only
#: APIs both have. The workload is configs/bridge_a.yaml's: bridge (a), series layout, Table 2's values
#: scaled by independent uniform factors in [0.5, 1.5] (``seed``), the optimisation road (ISO class C,
#: filtered, 20 km/h, independent tracks, wheelbase delay).
#:
#: ``argv[1]`` is JSON ``{"mode", "batches", "seed", "min_time"}``. Mode ``"rate"``: build and warm up,
#: print ``{"ready": true, "exact_file": ...}``, then for each line read from stdin one measurement
#: ``{"<batch>": evals/s, ...}`` (one JSON line each) of the batch sizes the line lists as JSON
#: (``[640]``), until stdin closes. Mode ``"compile"``: time the
#: import of ``suspbench.physics.exact`` and its first and second ``exact.rms`` calls (40 sets).
_EXACT_PROGRAM = r"""
import json, sys, time
import numpy as np
import scipy.linalg
import suspbench

args = json.loads(sys.argv[1])
t0 = time.perf_counter()
from suspbench.physics import exact
t_import = time.perf_counter() - t0
try:
    from suspbench.paper import PAPER_VALUES
except ImportError:  # a tree from before Table 2 moved to suspbench.paper
    from suspbench.physics.library import PAPER_VALUES
from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
from suspbench.physics.vehicle import PAPER_VEHICLE as V
from suspbench.physics.vehicle import build_car

table2 = PAPER_VALUES["bridge_a"]
u = 20.0 / 3.6
car = build_car(V, "series", "bridge_a", table2)
road = RoadSpec("filtered", ISO_CLASSES["C"], u, coherence=0.0,
                delay=resolve_delay("wheelbase", V.l1, V.l2, V.track, u))
rng = np.random.default_rng(args["seed"])
sets = {b: [{k: v * rng.uniform(0.5, 1.5, b) for k, v in table2.items()} for _ in range(args["sets"])]
        for b in args["batches"]}

def say(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()

if args["mode"] == "compile":
    params = sets[args["batches"][0]][0]
    t0 = time.perf_counter()
    exact.rms(car, road, params)
    t1 = time.perf_counter()
    exact.rms(car, road, params)
    t2 = time.perf_counter()
    say({"import_s": t_import, "first_call_s": t1 - t0, "second_call_s": t2 - t1,
         "exact_file": exact.__file__})
    sys.exit(0)

def rate(b):
    todo = sets[b]
    n = i = 0
    t0 = time.perf_counter()
    while True:
        exact.rms(car, road, todo[i % len(todo)])
        n += b
        i += 1
        el = time.perf_counter() - t0
        if el >= args["min_time"]:
            return n / el

for b in args["batches"]:  # warm-up: compilation, caches
    for p in sets[b]:
        exact.rms(car, road, p)
say({"ready": True, "exact_file": exact.__file__})
for line in sys.stdin:
    say({str(b): rate(b) for b in json.loads(line)})
"""


def _repo_root() -> Path:
    """The git work tree this package was imported from (the checkout ``suspbench bench`` measures)."""
    return Path(__file__).resolve().parents[2]


def _current_src() -> Path:
    """The ``src`` folder whose evaluator is "this tree's" in the exact part."""
    return _repo_root() / "src"


def _git(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["git", *args], cwd=cwd or _repo_root(), capture_output=True, text=True, check=False
    )


def bench_cache_dir() -> Path:
    """Where baseline worktrees are kept: ``$SUSPBENCH_BENCH_CACHE``, else ``~/.cache/suspbench-bench``."""
    env = os.environ.get("SUSPBENCH_BENCH_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "suspbench-bench"


def resolve_commit(commit: str) -> str:
    """The full hash of ``commit`` in this repository; a one-line :class:`UsageError` if there is none."""
    from suspbench.errors import UsageError

    if not commit or commit.startswith("-"):
        raise UsageError("--baseline", commit, "a commit of this repository")
    res = _git("rev-parse", "--verify", "--quiet", f"{commit}^{{commit}}")
    if res.returncode != 0 or not res.stdout.strip():
        raise UsageError(
            "--baseline", commit, f"a commit of the git repository at {_repo_root()} (not found there)"
        )
    return res.stdout.strip()


def baseline_tree(commit: str) -> tuple[str, Path]:
    """``(full hash, path)`` of a detached git worktree of ``commit`` under :func:`bench_cache_dir`,
    created on first use (``git worktree add --detach``) and reused afterwards."""
    from suspbench.errors import UsageError

    sha = resolve_commit(commit)
    path = bench_cache_dir() / sha[:12]
    if path.exists():
        head = _git("rev-parse", "HEAD", cwd=path)
        if head.returncode == 0 and head.stdout.strip() == sha and (path / "src" / "suspbench").is_dir():
            return sha, path
        raise UsageError(
            "--baseline", commit, f"{path} to be a worktree of {sha[:12]} (it exists but is not; remove it)"
        )
    path.parent.mkdir(parents=True, exist_ok=True)
    _git("worktree", "prune")  # a worktree of this commit deleted by hand leaves a stale entry
    res = _git("worktree", "add", "--detach", str(path), sha)
    if res.returncode != 0:
        last = (res.stderr.strip().splitlines() or ["git worktree add failed"])[-1]
        raise UsageError("--baseline", commit, f"a commit git can check out at {path} ({last})")
    return sha, path


class _ExactTimer:
    """A subprocess running :data:`_EXACT_PROGRAM` (mode ``"rate"``) on the tree ``src``; each
    :meth:`measure` is one measurement of every batch size. Use as a context manager."""

    def __init__(self, src: Path, batches: Sequence[int], seed: int, min_time: float):
        self.src = Path(src)
        args = {"mode": "rate", "batches": list(batches), "seed": seed, "min_time": min_time}
        args["sets"] = _EXACT_SETS
        self._err = tempfile.TemporaryFile(mode="w+")
        self.proc = subprocess.Popen(
            [sys.executable, "-c", _EXACT_PROGRAM, json.dumps(args)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._err,
            text=True,
            env=_tree_env(self.src),
            cwd=self.src.parent,
        )
        self.ready = self._read()
        _check_tree(self.ready, self.src)

    def _read(self) -> dict[str, Any]:
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            self.proc.wait()
            self._err.seek(0)
            lines = [ln for ln in self._err.read().strip().splitlines() if ln.strip()]
            raise RuntimeError(
                f"the exact-evaluator timer on {self.src} failed: {lines[-1] if lines else 'no output'}"
            )
        return json.loads(line)

    def measure(self, batches: Sequence[int]) -> dict[str, float]:
        """One measurement of each of ``batches`` (batch sizes the timer was started with)."""
        assert self.proc.stdin is not None
        self.proc.stdin.write(json.dumps(list(batches)) + "\n")
        self.proc.stdin.flush()
        return self._read()

    def __enter__(self) -> _ExactTimer:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self._err.close()


def _tree_env(src: Path, **extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(src)  # only this tree's suspbench, not the one this process imported
    env.update(extra)
    return env


def _check_tree(reply: Mapping[str, Any], src: Path) -> None:
    """The subprocess must have imported the evaluator of ``src`` (not an installed copy)."""
    got = Path(str(reply.get("exact_file", ""))).resolve()
    if Path(src).resolve() not in got.parents:
        raise RuntimeError(f"the timer imported {got}, not the exact evaluator under {src}")


def median_range(values: Sequence[float]) -> tuple[float, list[float]]:
    """The median of ``values`` and their ``[min, max]``."""
    return float(np.median(values)), [float(min(values)), float(max(values))]


def exact_rate_summary(
    runs: Mapping[str, Sequence[Mapping[str, float]]], baseline: str | None = None
) -> dict[str, Any]:
    """The JSON keys of the exact-evaluator rates from the measurements per evaluator.

    ``runs["current"]`` (and ``runs["baseline"]`` if measured) is one ``{"<batch>": evals/s}`` per
    repeat. Gives ``exact_evals_per_s`` (median per batch) and ``exact_evals_per_s_range`` ([min, max]),
    the same with ``baseline_`` in front, ``exact_speedup`` (ratio of the medians per batch) and
    ``exact_speedup_range`` (ratio of the ranges' ends, [min current / max baseline, max / min]),
    ``baseline_commit`` and ``exact_repeats``.

    Two more estimates of the same ratio, for a machine whose speed drifts (shared with other virtual
    machines): ``exact_speedup_paired``, the median over the repeats of the ratio of the two
    measurements of a repeat (taken one after the other), with ``exact_speedup_paired_range``, and
    ``exact_speedup_best``, the ratio of the best rates (another machine's load only ever slows a
    measurement down, so each evaluator's best rate is the closest to its own speed).

    Examples
    --------
    >>> s = exact_rate_summary({"current": [{"1": 40.0}, {"1": 20.0}, {"1": 30.0}],
    ...                         "baseline": [{"1": 10.0}, {"1": 20.0}, {"1": 10.0}]}, "abc")
    >>> s["exact_speedup"], s["exact_speedup_paired"], s["exact_speedup_best"]
    ({'1': 3.0}, {'1': 3.0}, {'1': 2.0})
    >>> s["exact_speedup_paired_range"]
    {'1': [1.0, 4.0]}
    """
    out: dict[str, Any] = {}
    keys = list(runs["current"][0])
    for name, prefix in (("current", ""), ("baseline", "baseline_")):
        if name not in runs:
            continue
        stats = {k: median_range([r[k] for r in runs[name]]) for k in keys}
        out[f"{prefix}exact_evals_per_s"] = {k: m for k, (m, _) in stats.items()}
        out[f"{prefix}exact_evals_per_s_range"] = {k: r for k, (_, r) in stats.items()}
    if "baseline" in runs:
        cur, base = out["exact_evals_per_s"], out["baseline_exact_evals_per_s"]
        cr, br = out["exact_evals_per_s_range"], out["baseline_exact_evals_per_s_range"]
        out["exact_speedup"] = {k: cur[k] / base[k] for k in keys}
        out["exact_speedup_range"] = {k: [cr[k][0] / br[k][1], cr[k][1] / br[k][0]] for k in keys}
        paired = {
            k: median_range([c[k] / b[k] for c, b in zip(runs["current"], runs["baseline"], strict=True)])
            for k in keys
        }
        out["exact_speedup_paired"] = {k: m for k, (m, _) in paired.items()}
        out["exact_speedup_paired_range"] = {k: r for k, (_, r) in paired.items()}
        out["exact_speedup_best"] = {k: cr[k][1] / br[k][1] for k in keys}
        out["baseline_commit"] = baseline
    out["exact_repeats"] = len(runs["current"])
    return out


def bench_exact_rates(
    baseline: str | None = BASELINE_COMMIT,
    repeats: int = EXACT_REPEATS,
    min_time: float = EXACT_MIN_TIME,
    batches: Sequence[int] = EXACT_BATCHES,
    seed: int = EXACT_SEED,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Exact-evaluator rates per batch size on this tree and, unless ``baseline`` is None, on the
    baseline commit's worktree (:func:`baseline_tree`), each in its own subprocess. The two are measured
    in turns, one batch size at a time (so the two measurements of a pair are under a second apart),
    alternating which goes first, so that a drift in the machine's load favours neither.
    See :func:`exact_rate_summary` for the keys."""
    say = note or (lambda text: None)
    trees = {"current": _current_src()}
    sha = None
    if baseline is not None:
        sha, path = baseline_tree(baseline)
        trees["baseline"] = path / "src"
    runs: dict[str, list[dict[str, float]]] = {name: [] for name in trees}
    with contextlib.ExitStack() as stack:
        say("starting the timers (" + " and ".join(trees) + ")")
        timers = {
            name: stack.enter_context(_ExactTimer(src, batches, seed, min_time))
            for name, src in trees.items()
        }
        for r in range(repeats):
            order = list(timers) if r % 2 == 0 else list(reversed(timers))
            say(f"exact rates, repeat {r + 1}/{repeats}")
            got: dict[str, dict[str, float]] = {name: {} for name in timers}
            for b in batches:
                for name in order:
                    got[name].update(timers[name].measure([b]))
            for name in timers:
                runs[name].append(got[name])
    return exact_rate_summary(runs, sha)


def _compile_once(src: Path, cache_dir: str) -> dict[str, float]:
    args = {"mode": "compile", "batches": [40], "seed": EXACT_SEED, "min_time": 0.0, "sets": 1}
    res = subprocess.run(
        [sys.executable, "-c", _EXACT_PROGRAM, json.dumps(args)],
        capture_output=True,
        text=True,
        env=_tree_env(src, NUMBA_CACHE_DIR=cache_dir),
        cwd=src.parent,
        check=False,
    )
    if res.returncode != 0 or not res.stdout.strip():
        lines = [ln for ln in res.stderr.strip().splitlines() if ln.strip()]
        raise RuntimeError(f"the compile-time run on {src} failed: {lines[-1] if lines else 'no output'}")
    reply = json.loads(res.stdout.strip().splitlines()[-1])
    _check_tree(reply, src)
    return reply


def bench_exact_compile(
    repeats: int = COMPILE_REPEATS, note: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """Time to the first result of a fresh process: ``exact_compile_cold_s`` with ``NUMBA_CACHE_DIR`` a
    new empty directory, ``exact_compile_warm_s`` with the directory that cold run filled. Each is the
    import of ``suspbench.physics.exact`` plus its first ``exact.rms`` call (40 parameter sets), so a
    kernel compiled at import and one compiled at its first call are both counted; without numba the
    two are the plain first-call times. Medians over ``repeats`` fresh pairs, with ``_range`` keys
    ([min, max]) and ``exact_compile_detail`` (median import, first and second call per kind)."""
    say = note or (lambda text: None)
    src = _current_src()
    got: dict[str, list[dict[str, float]]] = {"cold": [], "warm": []}
    for r in range(repeats):
        say(f"compile time, fresh process pair {r + 1}/{repeats}")
        with tempfile.TemporaryDirectory(prefix="suspbench-numba-") as cache:
            got["cold"].append(_compile_once(src, cache))
            got["warm"].append(_compile_once(src, cache))
    out: dict[str, Any] = {}
    detail: dict[str, dict[str, float]] = {}
    for kind, replies in got.items():
        total = [g["import_s"] + g["first_call_s"] for g in replies]
        out[f"exact_compile_{kind}_s"], out[f"exact_compile_{kind}_s_range"] = median_range(total)
        detail[kind] = {
            k: float(np.median([g[k] for g in replies]))
            for k in ("import_s", "first_call_s", "second_call_s")
        }
    out["exact_compile_detail"] = detail
    return out


def bench_exact(
    baseline: str | None = BASELINE_COMMIT,
    exact_repeats: int = EXACT_REPEATS,
    exact_min_time: float = EXACT_MIN_TIME,
    compile_repeats: int = COMPILE_REPEATS,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The ``exact`` part: :func:`bench_exact_rates` (and the baseline unless ``baseline`` is None),
    then :func:`bench_exact_compile`."""
    out = bench_exact_rates(baseline, exact_repeats, exact_min_time, note=note)
    out.update(bench_exact_compile(compile_repeats, note=note))
    return out


# ------------------------------------------------------------------------------ exact, by stage

#: The stages of one part's solve, each timed with the ones before it (see :func:`bench_exact_stages`).
EXACT_STAGES: tuple[str, ...] = ("balance", "hessenberg", "eigenvalues", "modal_variance")


def _stage_loops() -> dict[str, Callable[..., float]]:
    """Compiled loops over a batch of one part's matrices, each running the kernel up to one stage of
    :data:`EXACT_STAGES` for every set (compiled on first use, not cached: a measurement tool)."""
    import numba as nb

    from suspbench.physics import exact, kernel

    limits = (exact.AMPLIFICATION_LIMIT, exact.FAST_POLE_LIMIT, exact.STIFF_POLE_LIMIT, exact.MARGINAL)

    @nb.njit
    def balance(A, B, C, BF, BR, DF, DR, alpha, beta, tau):
        s = 0.0
        for i in range(A.shape[0]):
            a = A[i].copy()
            s += kernel.balance(a)[0]
        return s

    @nb.njit
    def hessenberg(A, B, C, BF, BR, DF, DR, alpha, beta, tau):
        s = 0.0
        for i in range(A.shape[0]):
            a = A[i].copy()
            kernel.balance(a)
            s += kernel.hessenberg(a, B[i].copy(), C[i].copy())[1, 1]
        return s

    @nb.njit
    def eigenvalues(A, B, C, BF, BR, DF, DR, alpha, beta, tau):
        s = 0.0
        n = A.shape[1]
        for i in range(A.shape[0]):
            a = A[i].copy()
            kernel.balance(a)
            h = kernel.hessenberg(a, B[i].copy(), C[i].copy())
            wr, wi = np.zeros(n), np.zeros(n)
            kernel.hqr(h.copy(), n, wr, wi)
            s += wr[0]
        return s

    amp, fast, stiff, marginal = limits

    @nb.njit
    def modal_variance(A, B, C, BF, BR, DF, DR, alpha, beta, tau):
        s = 0.0
        for i in range(A.shape[0]):
            v, st = kernel.modal_variance(
                A[i], BF[i], BR[i], C[i], DF[i], DR[i], alpha, beta, tau, amp, fast, stiff, marginal
            )
            s += v[0] + st
        return s

    return {
        "balance": balance,
        "hessenberg": hessenberg,
        "eigenvalues": eigenvalues,
        "modal_variance": modal_variance,
    }


def bench_exact_stages(
    batch: int = 640, repeats: int = EXACT_REPEATS, min_time: float = EXACT_MIN_TIME
) -> dict[str, Any]:
    """Where an exact evaluation's time goes: microseconds per parameter set of each part's solve up to
    each stage of :data:`EXACT_STAGES` (cumulative: ``hessenberg`` includes ``balance``, ...; the last
    is the whole modal solve: eigenvectors by inverse iteration, residues and the modal double sum), on
    the exact part's workload at ``batch`` sets, keyed by the part's state dimension
    (``exact_stage_us``); ``exact_set_us``: the whole evaluation (``exact.rms``: realisation, assembly,
    every part, the Python around them) per set. The minima over ``repeats`` measurements."""
    from suspbench.paper import PAPER_VALUES
    from suspbench.physics import exact
    from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
    from suspbench.physics.vehicle import PAPER_VEHICLE as V
    from suspbench.physics.vehicle import build_car

    table2 = PAPER_VALUES["bridge_a"]
    u = 20.0 / 3.6
    car = build_car(V, "series", "bridge_a", table2)
    road = RoadSpec(
        "filtered",
        ISO_CLASSES["C"],
        u,
        coherence=0.0,
        delay=resolve_delay("wheelbase", V.l1, V.l2, V.track, u),
    )
    params = _scaled_sets(batch, EXACT_SEED)
    alpha, beta = road.ou_parameters()
    loops = _stage_loops()

    def best_of(run: Callable[[], object]) -> float:
        times = []
        for _ in range(repeats):
            calls, t0 = 0, time.perf_counter()
            while True:
                run()
                calls += 1
                if time.perf_counter() - t0 >= min_time:
                    break
            times.append((time.perf_counter() - t0) / calls / batch * 1e6)
        return float(min(times))

    stages: dict[str, dict[str, float]] = {}
    for part in exact.symmetric_parts(car, params):
        c = np.ascontiguousarray
        args = (
            part.A, c(np.concatenate([part.BF, part.BR], axis=2)), c(part.C), c(part.BF), c(part.BR),
            c(part.DF), c(part.DR), float(alpha), float(beta), float(road.delay),
        )  # fmt: skip
        stages[str(part.A.shape[1])] = {}
        for name in EXACT_STAGES:
            loops[name](*args)  # compile
            stages[str(part.A.shape[1])][name] = best_of(lambda f=loops[name], a=args: f(*a))
    exact.rms(car, road, params)
    return {"exact_stage_us": stages, "exact_set_us": best_of(lambda: exact.rms(car, road, params))}


# ------------------------------------------------------------------------------------- end to end

#: The end-to-end command's config (relative to each tree's root) and its runs per tree.
E2E_CONFIG = "configs/bridge_a.yaml"
E2E_REPEATS = 3
#: The same command at the smallest budget (one restart of a 2-particle swarm for one iteration, and its
#: polish): what a run costs before, around and after the optimisation (interpreter, imports, config,
#: the kernel's load, the conditions, the tables), which no faster optimiser removes.
E2E_FIXED_SET = ("optimise.pso.iterations=1", "optimise.pso.particles=2", "optimise.restarts=1")
#: The CLI of the tree on ``PYTHONPATH``, run as ``python -c`` with the command's arguments.
_E2E_PROGRAM = "from suspbench.cli import app; app()"


def _e2e_once(root: Path, out: Path, overrides: Sequence[str] = ()) -> float:
    """Wall time of ``suspbench optimise E2E_CONFIG`` (with ``--set`` ``overrides``) in a fresh process on
    the tree at ``root``."""
    args = ["optimise", E2E_CONFIG, "--out", str(out), "--workers", "1", "--quiet"]
    for o in overrides:
        args += ["--set", o]
    env = _tree_env(root / "src", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    t0 = time.perf_counter()
    res = subprocess.run(
        [sys.executable, "-c", _E2E_PROGRAM, *args], capture_output=True, text=True, env=env, cwd=root
    )
    wall = time.perf_counter() - t0
    if res.returncode != 0:
        lines = [ln for ln in (res.stderr or res.stdout).strip().splitlines() if ln.strip()]
        raise RuntimeError(f"the end-to-end run on {root} failed: {lines[-1] if lines else 'no output'}")
    return wall


def _in_turns(
    trees: Mapping[str, Any],
    once: Callable[[Any, str], Any],
    repeats: int,
    say: Callable[[str], None],
    what: str,
) -> dict[str, list[Any]]:
    """``once(root, tag)`` for each tree: one untimed run per tree first (it fills the caches), then
    ``repeats`` turns, alternating which tree goes first. The results per tree, in order."""
    out: dict[str, list[Any]] = {name: [] for name in trees}
    for name, root in trees.items():
        say(f"{what}, {name} tree: warm-up run (not timed)")
        once(root, f"warm-{name}")
    for r in range(repeats):
        for name in list(trees) if r % 2 == 0 else list(reversed(trees)):
            say(f"{what}, run {r + 1}/{repeats}: {name} tree")
            out[name].append(once(trees[name], f"{name}-{r}"))
    return out


def _trees(baseline: str | None) -> tuple[dict[str, Path], str | None]:
    """``{"current": this tree, "baseline": baseline's worktree}`` (no baseline: this tree alone) and
    the baseline's full hash."""
    trees = {"current": _current_src().parent}
    sha = None
    if baseline is not None:
        sha, trees["baseline"] = baseline_tree(baseline)
    return trees, sha


def _time_keys(times: Mapping[str, Sequence[float]], key: str, speedup: str) -> dict[str, Any]:
    """``key`` and ``key_range`` of this tree's times; with a baseline also ``baseline_<key>`` (and
    ``_range``), ``speedup`` (the ratio of the medians) and ``speedup_range`` (of the per-turn ratios)."""
    out: dict[str, Any] = {}
    out[key], out[f"{key}_range"] = median_range(times["current"])
    if "baseline" in times:
        out[f"baseline_{key}"], out[f"baseline_{key}_range"] = median_range(times["baseline"])
        out[speedup] = out[f"baseline_{key}"] / out[key]
        ratios = [b / c for b, c in zip(times["baseline"], times["current"], strict=True)]
        out[f"{speedup}_range"] = [float(min(ratios)), float(max(ratios))]
    return out


def bench_e2e(
    baseline: str | None = BASELINE_COMMIT,
    repeats: int = E2E_REPEATS,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """``suspbench optimise configs/bridge_a.yaml`` end to end on this tree and on ``baseline``'s
    worktree, each run a fresh process (interpreter start, imports and the compiled kernel's load
    counted) into a new folder, single-threaded BLAS as the runner's workers; and on this tree the same
    command at the smallest budget (:data:`E2E_FIXED_SET`), ``e2e_fixed_s`` (and ``_range``). An untimed
    run of each first fills the caches; then they take turns, alternating which goes first. With a
    baseline, ``e2e_speedup_ceiling`` is the baseline's median over ``e2e_fixed_s``: the end-to-end
    speed-up an optimisation of no cost would reach."""
    say = note or (lambda text: None)
    trees, sha = _trees(baseline)
    runs: dict[str, Any] = {"current": (trees["current"], ())}
    runs["fixed cost"] = (trees["current"], E2E_FIXED_SET)
    if "baseline" in trees:
        runs["baseline"] = (trees["baseline"], ())
    with tempfile.TemporaryDirectory(prefix="suspbench-e2e-") as tmp:
        times = _in_turns(
            runs,
            lambda run, tag: _e2e_once(run[0], Path(tmp) / tag.replace(" ", "-"), *run[1:]),
            repeats,
            say,
            "end to end",
        )
    out = _time_keys(times, "e2e_bridge_a_s", "e2e_speedup")
    out["e2e_fixed_s"], out["e2e_fixed_s_range"] = median_range(times["fixed cost"])
    if sha is not None:
        out["e2e_baseline_commit"] = sha
        out["e2e_speedup_ceiling"] = out["baseline_e2e_bridge_a_s"] / out["e2e_fixed_s"]
    out["e2e_repeats"] = repeats
    return out


#: The array code of the positive-real test and of the dense grid, against which ``bound_job`` times
#: their compiled loops and checks that the job's result is the same to the last bit.
BOUND_JOB_BASELINE = "56a16ad"
#: The bound job timed by ``bound_job``: configs/bound.yaml's first-pass job of seed 0 for this row, at
#: one restart (the ladder below it, its nested searches and the polish included).
BOUND_JOB = {"layout": "series", "degree": 2, "constraints": "paper", "restarts": 1}
BOUND_JOB_REPEATS = 2

_BOUND_JOB_PROGRAM = r"""
import json, os, sys, time
for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[k] = "1"
import suspbench
from suspbench.config.loader import load_config
from suspbench.optimise.job import run_job
from suspbench.study import first_pass
want = json.loads(sys.argv[1])
for j in first_pass(load_config("configs/bound.yaml")):
    sus, opt = j["config"]["suspension"], j["config"]["optimise"]
    row = (j["stage"]["route"], sus["layout"], sus["network"]["positive_real"]["degree"], opt["constraints"])
    if row == ("seed0", want["layout"], want["degree"], want["constraints"]):
        j["config"]["optimise"]["restarts"] = want["restarts"]
        t0 = time.perf_counter()
        res = run_job(j)
        wall = time.perf_counter() - t0
        job = res["job"]
        reply = {"wall_s": wall, "objective": repr(job["objective"]), "evaluations": job["evaluations"]}
        print(json.dumps({**reply, "file": suspbench.__file__}))
        break
else:
    raise SystemExit("no such job in configs/bound.yaml")
"""


def _bound_job_once(root: Path) -> dict[str, Any]:
    """One run of :data:`BOUND_JOB` in a fresh process on the tree at ``root``: its wall time (the job
    alone, not the start-up), objective (as ``repr``) and evaluation count."""
    res = subprocess.run(
        [sys.executable, "-c", _BOUND_JOB_PROGRAM, json.dumps(BOUND_JOB)],
        capture_output=True,
        text=True,
        env=_tree_env(root / "src"),
        cwd=root,
    )
    lines = [ln for ln in (res.stdout or "").strip().splitlines() if ln.strip()]
    if res.returncode != 0 or not lines:
        err = [ln for ln in (res.stderr or res.stdout).strip().splitlines() if ln.strip()]
        raise RuntimeError(f"the bound job on {root} failed: {err[-1] if err else 'no output'}")
    reply = json.loads(lines[-1])
    if Path(root / "src").resolve() not in Path(reply["file"]).resolve().parents:
        raise RuntimeError(f"the bound job imported {reply['file']}, not the tree under {root}")
    return reply


def bench_bound_job(
    baseline: str | None = BOUND_JOB_BASELINE,
    repeats: int = BOUND_JOB_REPEATS,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """:data:`BOUND_JOB` on this tree and on ``baseline``'s worktree, in turns: the wall times, their
    ratio, and whether both trees give the same objective (to the last bit) and evaluation count."""
    say = note or (lambda text: None)
    trees, sha = _trees(baseline)
    runs = _in_turns(trees, lambda root, tag: _bound_job_once(root), repeats, say, "bound job")
    wall = {name: [r["wall_s"] for r in rs] for name, rs in runs.items()}
    out: dict[str, Any] = {"bound_job": dict(BOUND_JOB), "bound_job_repeats": repeats}
    out.update(_time_keys(wall, "bound_job_s", "bound_job_speedup"))
    out["bound_job_objective"] = float(runs["current"][0]["objective"])
    if "baseline" in runs:
        results = {(r["objective"], r["evaluations"]) for rs in runs.values() for r in rs}
        out["bound_job_identical"] = len(results) == 1
        out["bound_job_baseline_commit"] = sha
    return out


#: The README's targets per key.
TARGETS: dict[str, str] = {
    "spectral_evals_per_s": ">= 15000 /s",
    "pso_40x100_s": "<= 2 s",
    "pso_default_s": "<= 3 s",
    "optimum_gap": "|gap| <= 1e-4",
    "paper_sweep_s": "<= 60 s",
    "speedup_2_workers": ">= 1.8",
    "e2e_speedup": ">= 3 (against 8c858e1)",
    "search_s": "<= 300 s (aim < 60 s)",
    "structures_148_s": "<= 5 s",
}


#: part -> function returning its measurements. A new benchmark is one entry here (and a row in the
#: module docstring); ``--only`` and the ``--json`` keys follow.
#: Each is called with ``note``, a callable that reports progress within a long part (one line); the
#: ``exact`` part also with the options of :func:`run_benchmarks` as keywords (``baseline``, ...).
BENCHMARKS: dict[str, Callable[..., dict[str, Any]]] = {
    "spectral": lambda note: _spectral_and_grid(),
    "exact": lambda note, **opts: bench_exact(note=note, **opts),
    "time": lambda note: {"time_evals_per_s": bench_time()},
    "solve_ivp": lambda note: {"solve_ivp_evals_per_s": bench_solve_ivp()},
    "pso": lambda note: {"pso_40x100_s": bench_pso()},
    "optimum": lambda note: bench_optimum(),
    "search_job": lambda note: bench_search_job(),
    "sweep": lambda note: bench_sweep(note=note),
    "speedup": lambda note: bench_speedup(note=note),
    "search": lambda note: {"search_s": bench_search()},
    "structures": lambda note: bench_structures(),
    "e2e": lambda note, **opts: bench_e2e(baseline=opts["baseline"], note=note),
    "bound_job": lambda note: bench_bound_job(note=note),
    "exact_stages": lambda note: bench_exact_stages(),
}
PARTS: tuple[str, ...] = tuple(BENCHMARKS)
#: Parts run only when named with ``--only`` (``speedup`` repeats what ``sweep`` measures).
ON_REQUEST: frozenset[str] = frozenset({"speedup", "e2e", "bound_job", "exact_stages"})


def bench_eig_bound(batch: int = 40) -> float:
    """Parameter sets per second of ``numpy.linalg.eig`` alone on the exact evaluator's two part
    matrices (symmetric and antisymmetric state matrices of bridge_a, series, batches of 40): the
    ceiling of the modal method on this machine's LAPACK, whatever else is made faster."""
    from suspbench.physics import exact

    car, _ = _paper_setup()
    params = _scaled_sets(batch)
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
    *,
    baseline: str | None = BASELINE_COMMIT,
    exact_repeats: int = EXACT_REPEATS,
    exact_min_time: float = EXACT_MIN_TIME,
    compile_repeats: int = COMPILE_REPEATS,
) -> dict[str, Any]:
    """Run the benchmark ``parts`` (default all but :data:`ON_REQUEST`, in :data:`PARTS` order).

    ``progress(part, i, n)`` is called before part ``i`` of ``n``; ``note(text)`` by a long part for each
    of its steps. ``baseline`` is the commit whose exact evaluator the ``exact`` part compares with
    (None: none); a commit that cannot be found fails here, before anything is measured. Ratios of
    rates measured in the same run are added: ``time_over_solve_ivp``, ``spectral_over_time``.
    """
    from suspbench.errors import UsageError

    for p in parts or ():
        if p not in BENCHMARKS:
            raise UsageError("--only", p, f"one of {', '.join(BENCHMARKS)}")
    todo = [p for p in BENCHMARKS if (p in parts if parts else p not in ON_REQUEST)]
    if ("exact" in todo or "e2e" in todo) and baseline is not None:
        resolve_commit(baseline)
    opts = {
        "baseline": baseline,
        "exact_repeats": exact_repeats,
        "exact_min_time": exact_min_time,
        "compile_repeats": compile_repeats,
    }
    res: dict[str, Any] = {}
    for i, part in enumerate(todo):
        if progress is not None:
            progress(part, i, len(todo))
        say = note or (lambda text: None)
        res.update(BENCHMARKS[part](say, **opts) if part in ("exact", "e2e") else BENCHMARKS[part](say))
    if "time_evals_per_s" in res and "solve_ivp_evals_per_s" in res:
        res["time_over_solve_ivp"] = res["time_evals_per_s"] / res["solve_ivp_evals_per_s"]
    if "spectral_evals_per_s" in res and "time_evals_per_s" in res:
        res["spectral_over_time"] = res["spectral_evals_per_s"] / res["time_evals_per_s"]
    return res

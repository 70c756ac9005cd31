"""``suspbench bench``: speed targets measured as benchmarks (never as timed unit tests)."""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable

import numpy as np
import typer

from suspbench.cli.common import app, print_json, user_errors

PARTS = ("spectral", "time", "solve_ivp", "pso", "sweep")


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


def bench_spectral(batch: int = 40) -> float:
    from suspbench.physics import spectral
    from suspbench.physics.library import PAPER_VALUES

    car, road = _paper_setup()
    rng = np.random.default_rng(0)
    params = {k: v * rng.uniform(0.5, 1.5, batch) for k, v in PAPER_VALUES["bridge_a"].items()}
    grid = spectral.default_grid(road)

    def run() -> int:
        spectral.rms(car, road, params, grid=grid)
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
    from suspbench.physics import spectral
    from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
    from suspbench.physics.vehicle import PAPER_VEHICLE as V
    from suspbench.physics.vehicle import build_car, passive_car

    u = 20 / 3.6
    road = RoadSpec("filtered", ISO_CLASSES["C"], u, delay=resolve_delay("wheelbase", V.l1, V.l2, V.track, u))
    car = build_car(V, "series", "bridge_a", {})
    passive = {k: float(v[0]) for k, v in spectral.rms(passive_car(V), road).items()}
    names = ("C1", "L1", "R1", "R2", "R3")
    obj = Objective(car, road, names, passive, reference=passive_car(V))
    space = SearchSpace([0.0] * 5, [10e-3, 100e-3, 5000.0, 5000.0, 5000.0], "log", names=names)
    t0 = time.perf_counter()
    minimise(obj, space, seed=1, particles=40, iterations=100)
    return time.perf_counter() - t0


def bench_sweep() -> dict[str, float]:
    """configs/paper.yaml end to end (2 workers), and the 1- vs 2-worker speed-up on a 6-job matrix."""
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand
    from suspbench.runner.run import run_jobs

    cfg_path = os.path.join(os.getcwd(), "configs", "paper.yaml")
    jobs = expand(load_config(cfg_path))
    # the speed-up matrix: the same six jobs with 10x the iterations (~15 s each), so that the measurement
    # is about parallel scaling rather than worker start-up (~2 s to spawn and import)
    long_jobs = expand(load_config(cfg_path, ["optimise.pso.iterations=1000"]))
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_jobs(jobs, os.path.join(tmp, "paper"), workers=2, quiet=True, progress=False)
        out["paper_sweep_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        run_jobs(long_jobs, os.path.join(tmp, "w2"), workers=2, quiet=True, progress=False)
        t2 = time.perf_counter() - t0
        t0 = time.perf_counter()
        run_jobs(long_jobs, os.path.join(tmp, "w1"), workers=1, quiet=True, progress=False)
        t1 = time.perf_counter() - t0
    out["sweep6_1_worker_s"] = t1
    out["sweep6_2_workers_s"] = t2
    out["speedup_2_workers"] = t1 / t2
    return out


@app.command("bench")
@user_errors
def bench(
    as_json: bool = typer.Option(False, "--json", help="print the measurements as JSON"),
    only: list[str] = typer.Option([], "--only", help=f"run only these parts: {', '.join(PARTS)}"),
) -> None:
    """Measure the evaluators' rates, the PSO wall time and the paper sweep (targets in the README)."""
    from suspbench.errors import UserError

    for p in only:
        if p not in PARTS:
            raise UserError("--only", p, f"one of {', '.join(PARTS)}")
    parts = only or list(PARTS)
    res: dict[str, float] = {}
    if "spectral" in parts:
        res["spectral_evals_per_s"] = bench_spectral()
    if "time" in parts:
        res["time_evals_per_s"] = bench_time()
    if "solve_ivp" in parts:
        res["solve_ivp_evals_per_s"] = bench_solve_ivp()
    if "time_evals_per_s" in res and "solve_ivp_evals_per_s" in res:
        res["time_over_solve_ivp"] = res["time_evals_per_s"] / res["solve_ivp_evals_per_s"]
    if "spectral_evals_per_s" in res and "time_evals_per_s" in res:
        res["spectral_over_time"] = res["spectral_evals_per_s"] / res["time_evals_per_s"]
    if "pso" in parts:
        res["pso_40x100_s"] = bench_pso()
    if "sweep" in parts:
        res.update(bench_sweep())
    if as_json:
        print_json(res)
        return
    targets = {
        "spectral_evals_per_s": ">= 5000 /s",
        "pso_40x100_s": "<= 2 s",
        "paper_sweep_s": "<= 60 s",
        "speedup_2_workers": ">= 1.7",
    }
    for k, v in res.items():
        typer.echo(f"{k:24s} {v:12.4g}   {targets.get(k, '')}")

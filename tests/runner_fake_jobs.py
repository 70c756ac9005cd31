"""Fake job functions for the runner tests (importable by worker processes as ``tests.runner_fake_jobs:...``).

Every result is a deterministic function of the job's config (and its seed), follows the job result
contract of docs/DESIGN.md, and emits its rows in a scrambled order so that the tables' sorting is tested.
"""

from __future__ import annotations

import hashlib
import json
import os
import random
import time
from typing import Any

ELEMENTS = ("R1", "C1", "L1", "R2", "R10")
METRICS = ("body_acc", "sws_lf", "dtl_lf")
UNITS = {"body_acc": "m/s^2", "sws_lf": "m", "dtl_lf": "N", "R": "ohm", "C": "F", "L": "H"}


def _rng(job: dict[str, Any]) -> random.Random:
    blob = json.dumps(job["config"], sort_keys=True).encode()
    seed = int(job["config"].get("seed", 0))
    return random.Random(int(hashlib.sha256(blob).hexdigest()[:12], 16) + seed)


def make_job(i: int, **config: Any) -> dict[str, Any]:
    """A job dict like ``config.sweep.expand`` makes, swept over ``network`` and ``seed``."""
    cfg = {"network": f"net_{i % 3}", "seed": i, "speed": 20.0 + i, **config}
    swept = {"suspension.network": cfg["network"], "optimise.seed": cfg["seed"], "road.speed": cfg["speed"]}
    return {"job_id": f"job{i:03d}", "config": cfg, "swept": swept}


def deterministic_job(job: dict[str, Any]) -> dict[str, Any]:
    rng = _rng(job)
    cfg = job["config"]
    metrics = []
    for condition, excitation, speed in (("random_20mps", "random", 20.0), ("pulse_20kmh", "pulse", 5.56)):
        for metric in METRICS:
            passive = rng.uniform(0.5, 2.0)
            optimised = passive * rng.uniform(0.6, 1.0)
            stat = "rms" if excitation == "random" else "p2p"
            road = "C" if excitation == "random" else None
            for case, value in (("passive", passive), ("optimised", optimised)):
                change = None if case == "passive" else (optimised - passive) / passive * 100
                metrics.append(
                    {
                        "case": case,
                        "condition": condition,
                        "excitation": excitation,
                        "road_class": road,
                        "speed_mps": speed,
                        "metric": metric,
                        "statistic": stat,
                        "unit": UNITS[metric],
                        "value": value,
                        "change_pct": change,
                    }
                )
    parameters = []
    for el in ELEMENTS:
        lo, hi = 1e-3, 1e3
        parameters.append(
            {
                "element": el,
                "value": rng.uniform(lo, hi),
                "unit": UNITS[el[0]],
                "lower": lo,
                "upper": hi,
                "at_bound": None,
            }
        )
    history = []
    best = 1.0
    for it in range(6):
        best = min(best, rng.uniform(0.5, 1.0))
        history.append(
            {
                "iteration": it,
                "best_objective": best,
                "mean_objective": best + rng.uniform(0, 0.3),
                "feasible_fraction": rng.uniform(0, 1),
            }
        )
    rng.shuffle(metrics)
    rng.shuffle(parameters)
    rng.shuffle(history)
    return {
        "job": {
            "job_id": job["job_id"],
            "status": "done",
            "error": None,
            "seed": int(cfg.get("seed", 0)),
            "method": "fake",
            "network": cfg.get("network"),
            "layout": "parallel",
            "objective": best,
            "feasible": rng.random() > 0.2,
            "evaluations": 40 * 6,
            "degenerate": None,
            "at_bounds": "R1,C1" if rng.random() > 0.5 else "",
        },
        "metrics": metrics,
        "parameters": parameters,
        "history": history,
    }


def failing_job(job: dict[str, Any]) -> dict[str, Any]:
    """Raises for a config with ``fail: true`` (a two-line message, stored on one line)."""
    if job["config"].get("fail"):
        raise ValueError(f"boom in {job['job_id']}\nsecond line")
    return deterministic_job(job)


def sleepy_job(job: dict[str, Any]) -> dict[str, Any]:
    """Sleeps ``config.sleep_s`` seconds first (so a run can be killed mid-way)."""
    time.sleep(float(job["config"].get("sleep_s", 0.5)))
    return deterministic_job(job)


def env_job(job: dict[str, Any]) -> dict[str, Any]:
    """Reports the worker's thread variables and pid in ``result["job"]["method"]``."""
    result = deterministic_job(job)
    names = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
    result["job"]["method"] = ",".join(os.environ.get(v, "unset") for v in names) + f";{os.getpid()}"
    return result


def blas_threads_job(job: dict[str, Any]) -> dict[str, Any]:
    """Reports the BLAS thread counts the job runs with (threadpoolctl) in ``result["job"]["method"]``."""
    from threadpoolctl import threadpool_info

    result = deterministic_job(job)
    counts = sorted({int(p["num_threads"]) for p in threadpool_info() if p.get("user_api") == "blas"})
    result["job"]["method"] = ",".join(map(str, counts))
    return result


def bad_result_job(job: dict[str, Any]) -> dict[str, Any]:
    """Returns a result that breaks the contract (a string where a float belongs)."""
    result = deterministic_job(job)
    result["metrics"][0]["value"] = "not a number"
    return result


def crash_job(job: dict[str, Any]) -> dict[str, Any]:
    """Kills its own worker process for ``crash: true`` (like a segfault or the OOM killer)."""
    if job["config"].get("crash"):
        time.sleep(0.05)
        os._exit(3)
    return sleepy_job(job)


def tables_without_timing(out_dir: Any) -> dict[str, Any]:
    """The four assembled tables as pandas DataFrames, timing columns dropped (for run comparisons)."""
    from suspbench.runner.store import TIMING_COLUMNS, read_tables

    out = {}
    for name, table in read_tables(out_dir).items():
        df = table.to_pandas()
        out[name] = df.drop(columns=[c for c in TIMING_COLUMNS if c in df.columns])
    return out


def assert_same_tables(dir_a: Any, dir_b: Any) -> None:
    """Both directories hold the same tables, row for row, apart from timing columns; same schemas."""
    import pandas as pd

    from suspbench.runner.store import read_tables

    a, b = read_tables(dir_a), read_tables(dir_b)
    for name in a:
        assert a[name].schema.equals(b[name].schema, check_metadata=True), name
    ta, tb = tables_without_timing(dir_a), tables_without_timing(dir_b)
    for name in ta:
        assert len(ta[name]) > 0, name
        pd.testing.assert_frame_equal(ta[name], tb[name], check_exact=True)


#: The toy study of tests/test_study.py: each network's true optimum, and how far each optimiser (by
#: method, seed and budget) stops above it. bridge_a: the routes agree at once; bridge_b: PSO's first
#: pass misses and its recheck (3 restarts) finds it; bridge_c: PSO and DE disagree in every round, the
#: referee's first round misses, its second (2048 samples) confirms DE's value.
STUDY_OPTIMA = {"bridge_a": 4.90, "bridge_b": 4.95, "bridge_c": 4.97}


def study_gap(network: str, opt: dict[str, Any]) -> float:
    method, restarts = opt.get("method"), opt.get("restarts")
    if method == "pso":
        if network == "bridge_b":
            return 0.0 if restarts == 3 else 0.01
        return 0.01 if network == "bridge_c" else 0.0
    if method == "de":
        return 0.005 if network == "bridge_c" else 0.0
    samples = (opt.get("multistart") or {}).get("samples")
    return 0.005 + 5e-5 if samples == 2048 else 0.02


def study_job(job: dict[str, Any]) -> dict[str, Any]:
    """A real suspbench job config in, the toy study's objective out (no physics)."""
    result = deterministic_job(job)
    cfg = job["config"]
    network = cfg["suspension"]["network"]
    network = network if isinstance(network, str) else network.get("name")
    opt = cfg["optimise"]
    result["job"].update(
        method=opt["method"],
        seed=opt["seed"],
        network=network,
        objective=STUDY_OPTIMA[network] + study_gap(network, opt),
        feasible=True,
    )
    return result

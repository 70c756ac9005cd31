"""A small synthetic results directory that follows the Job result contract of docs/DESIGN.md exactly.

``run_job``-shaped dicts are built first (``job_result``) and stored by the runner's own store
(``runner.store``: ``parts/<job_id>.json`` assembled into ``jobs.parquet``, ``metrics.parquet``,
``parameters.parquet`` and ``history.parquet``), so the tables are exactly what a real run writes. The
numbers are made up but known in closed form (``passive_value``, ``factor``), so report tests can check them
without the optimiser. Passive values at 20 m/s are the paper's Table 3 passive column.
"""

from __future__ import annotations

from pathlib import Path

from suspbench import paper
from suspbench.physics.metrics import METRICS, STATISTICS, UNITS, change_pct

#: The committed results directories of the positive-real bound (under results/).
BOUND_RESULTS: tuple[str, ...] = ("bound",)

#: (condition, excitation, speed m/s) evaluated for every job
CONDITIONS: tuple[tuple[str, str, float], ...] = (
    ("optimisation", "random", 20 / 3.6),
    ("random_20mps", "random", 20.0),
    ("random_20kmh", "random", 20 / 3.6),
    ("pulse_20kmh", "pulse", 20 / 3.6),
)
NETWORKS: tuple[str, ...] = ("bridge_a", "sp_d")
ELEMENT_UNITS = {"C1": "F", "L1": "H", "R1": "ohm", "R2": "ohm", "R3": "ohm"}
BOUNDS = {
    "C1": (0.0, 10e-3),
    "L1": (0.0, 100e-3),
    "R1": (0.0, 5000.0),
    "R2": (0.0, 5000.0),
    "R3": (0.0, 5000.0),
}
ITERATIONS = 5
_NET_INDEX = {n: i for i, n in enumerate(paper.PAPER_NETWORKS)}


#: The pulse is equal on both tracks, so its roll is numerically zero (as in a real run).
PULSE_ROLL = 2.5e-13


def passive_value(condition: str, metric: str) -> float:
    """Synthetic passive value: Table 3's at 20 m/s (right = left), scaled for the other conditions."""
    if condition == "pulse_20kmh" and metric == "roll_acc":
        return PULSE_ROLL
    base = paper.paper_value(3, "passive", metric.replace("_rf", "_lf").replace("_rr", "_lr"))
    return (
        base * {"optimisation": 0.5, "random_20mps": 1.0, "random_20kmh": 0.5, "pulse_20kmh": 4.0}[condition]
    )


def factor(network: str, seed: int, metric: str) -> float:
    """optimised / passive: a known reduction, larger for bridge_a, a little different per seed."""
    i = METRICS.index(metric)
    return 1.0 - 0.01 * (2 + i % 3) / (1 + _NET_INDEX.get(network, 0)) - 0.001 * seed


def objective(network: str, seed: int) -> float:
    return 4.5 + 0.1 * _NET_INDEX.get(network, 0) + 0.01 * seed


def element_values(network: str, seed: int) -> dict[str, float]:
    t2 = {r["metric"]: r["value_si"] for _, r in paper.paper_table(2).iterrows() if r["network"] == network}
    return {e: float(v) * (1.0 + 0.01 * seed) for e, v in t2.items()}


def job_id_of(network: str, seed: int) -> str:
    return f"{network}-s{seed}"


def job_result(network: str, seed: int, status: str = "done") -> dict:
    """A plain JSON-able dict in the shape ``optimise.job.run_job`` returns."""
    jid = job_id_of(network, seed)
    failed = status != "done"
    job = {
        "job_id": jid,
        "status": status,
        "error": "ValueError: synthetic failure" if failed else None,
        "wall_s": 1.25 + seed,
        "seed": seed,
        "method": "pso",
        "network": network,
        "layout": "series",
        "objective": None if failed else objective(network, seed),
        "feasible": None if failed else True,
        "evaluations": 4000,
        "restarts": 4,
        "objective_spread": None if failed else 1e-5 * seed,
        "agreement": None if failed else 4,
        "optimality": None if failed else f"PSO+polish and 4 restarts agree within {1e-5 * seed:.2g}",
        "degenerate": None,
        "at_bounds": "R2" if (network == "bridge_a" and seed == 1) else "",
        "started": f"2024-01-01T00:00:0{seed}+00:00",
        "finished": f"2024-01-01T00:01:0{seed}+00:00",
    }
    if failed:
        return {"job": job, "metrics": [], "parameters": [], "history": []}
    metrics = []
    for cond, exc, speed in CONDITIONS:
        stat = STATISTICS[exc]
        for case in ("passive", "optimised", "configured"):
            for m in METRICS:
                p = passive_value(cond, m)
                # configured = the config's own (Table 2) values: the seed-0 factor
                v = p if case == "passive" else p * factor(network, seed if case == "optimised" else 0, m)
                metrics.append(
                    {
                        "case": case,
                        "condition": cond,
                        "excitation": exc,
                        "road_class": "C" if exc == "random" else None,
                        "speed_mps": float(speed),
                        "metric": m,
                        "statistic": stat,
                        "unit": UNITS[m],
                        "value": float(v),
                        "change_pct": None if case == "passive" else float(change_pct(v, p)),
                    }
                )
    params = []
    for e, v in element_values(network, seed).items():
        lo, hi = BOUNDS[e]
        at = "upper" if (network == "bridge_a" and seed == 1 and e == "R2") else None
        params.append(
            {"element": e, "value": v, "unit": ELEMENT_UNITS[e], "lower": lo, "upper": hi, "at_bound": at}
        )
    history = [
        {
            "iteration": k,
            "best_objective": objective(network, seed) + 0.5 / (k + 1),
            "mean_objective": objective(network, seed) + 1.0 / (k + 1),
            "feasible_fraction": min(1.0, 0.2 * (k + 1)),
        }
        for k in range(ITERATIONS)
    ]
    return {"job": job, "metrics": metrics, "parameters": params, "history": history}


def resolved_config(network: str, seed: int, name: str = "synthetic") -> dict:
    """The fully resolved config of a job (what ``config.sweep`` puts in ``job["config"]``)."""
    from suspbench.config.loader import validate_config

    data = {"name": name, "suspension": {"network": network, "layout": "series"}, "optimise": {"seed": seed}}
    return validate_config(data).model_dump(mode="json")


def write_results(out: Path, jobs: list[dict], results: list[dict]) -> Path:
    """Store job results with the runner's own store: parts/<job_id>.json, then the four Parquet tables."""
    from suspbench.runner import store

    for job, result in zip(jobs, results, strict=True):
        norm = store.normalise_result(job, result)
        norm["provenance"] = {"suspbench_version": "0.1.0", "physics_version": "1", "platform": "synthetic"}
        store.write_part(out, store.make_part(job, norm))
    store.assemble(out, jobs)
    return out


def synthetic_results(
    root: Path,
    name: str = "synthetic",
    networks: tuple[str, ...] = NETWORKS,
    seeds: tuple[int, ...] = (1,),
    failed: tuple[str, ...] = (),
) -> Path:
    """results/<name>/ with one job per (network, seed); networks in ``failed`` get one extra failed job."""
    jobs, results = [], []
    for net in networks:
        for seed in seeds:
            results.append(job_result(net, seed))
            jobs.append(_job(net, seed, name))
    for net in failed:
        results.append(job_result(net, 99, status="failed"))
        jobs.append(_job(net, 99, name))
    return write_results(root / name, jobs, results)


def _job(network: str, seed: int, name: str) -> dict:
    return {
        "job_id": job_id_of(network, seed),
        "config": resolved_config(network, seed, name),
        "swept": {"suspension.network": network, "optimise.seed": seed},
    }


def small_real_run(
    root: Path,
    name: str = "real",
    networks: tuple[str, ...] = ("bridge_a", "sp_d"),
    particles: int = 6,
    iterations: int = 4,
) -> Path:
    """A real (tiny) optimisation sweep run by the runner with the real job function, in-process."""
    from suspbench.config.loader import validate_config
    from suspbench.config.sweep import expand_jobs
    from suspbench.runner import run_jobs

    cfg = validate_config(
        {
            "name": name,
            "suspension": {"network": networks[0], "layout": "series"},
            "optimise": {"seed": 1, "pso": {"particles": particles, "iterations": iterations}},
            "sweep": {"suspension.network": list(networks)},
        }
    )
    out = root / name
    summary = run_jobs(expand_jobs(cfg), out, workers=1, quiet=True, progress=False)
    assert not summary.failed, summary.failed
    return out

"""Imported by the runner's fork server before it forks any worker, so that every worker starts warm
instead of paying, on its first job, for what a process does once:

* the exact evaluator's compiled kernel, the compiled loops of the positive-real test and the frequency
  grid's compiled responses are loaded (or compiled, once) from the on-disk cache;
* the scipy modules that the library imports only where it uses them (scipy.stats for the multistart
  design, scipy.fft) are imported;
* the parent's main script (the console script and its CLI, or a calling script) is imported as each
  worker would import it (:data:`suspbench.runner.executors.MAIN_ENV`);
* one small optimisation job (the paper's car and network, a 4-particle, 2-iteration swarm, its pulse
  and random-road conditions) runs once and is thrown away: it imports the job's own modules and fills
  the per-process caches (config validation, netlists, the paper's tables) that a worker's first job
  would otherwise fill (measured: about 0.3 s per worker and pool on a 2-core machine).
"""

import os

import scipy.fft  # noqa: F401
import scipy.stats  # noqa: F401

from suspbench.physics.exact import warm_up


def _warm_job() -> None:
    from suspbench.config.schema import Config
    from suspbench.optimise.job import run_job

    cfg = Config.model_validate({"optimise": {"restarts": 1, "pso": {"particles": 4, "iterations": 2}}})
    run_job({"job_id": "warm-up", "config": cfg.model_dump(mode="json"), "swept": {}})


def _import_parent_main() -> None:
    """Import the parent's main script as multiprocessing's workers do (as ``__mp_main__``), once, here:
    a worker then finds it imported instead of running it again (suspbench.runner.executors.MAIN_ENV)."""
    from multiprocessing import process, spawn

    from suspbench.runner.executors import MAIN_ENV

    path = os.environ.get(MAIN_ENV)
    if not path:
        return
    process.current_process()._inheriting = True
    try:
        spawn.import_main_path(path)
    except Exception:  # a worker imports it itself, and reports what fails
        pass
    finally:
        del process.current_process()._inheriting


_import_parent_main()
warm_up()
try:
    _warm_job()
except Exception:  # a warm-up only: a worker that needs these caches fills them itself
    pass

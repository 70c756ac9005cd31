"""suspbench.runner: run job matrices in parallel and store their results as Parquet tables.

Public API (imported lazily, so that worker processes importing ``suspbench.runner.executors`` stay light)::

    run_jobs(jobs, out_dir, *, fn, workers, executor, scheduler, force, quiet, progress) -> RunSummary
    assemble(out_dir, jobs=None); done_ids(out_dir); read_tables(out_dir); SCHEMA; schema_markdown()
    SerialExecutor, ProcessExecutor, DaskExecutor, make_executor
"""

from __future__ import annotations

from suspbench.lazy import lazy_getattr

_EXPORTS = {
    name: module
    for module, names in {
        "run": ("run_jobs", "RunSummary", "DEFAULT_FN"),
        "store": ("assemble", "done_ids", "read_tables", "SCHEMA", "TIMING_COLUMNS", "schema_markdown"),
        "executors": ("Executor", "SerialExecutor", "ProcessExecutor", "DaskExecutor", "make_executor"),
    }.items()
    for name in names
}

__all__ = sorted(_EXPORTS)


__getattr__ = lazy_getattr(__name__, _EXPORTS)

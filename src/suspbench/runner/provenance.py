"""Provenance: which code and environment produced a result.

Collected once per process (workers included, since on a cluster they may differ from the client) and
stored in every job part. Nothing here may fail: a missing package or git gives ``None``.
"""

from __future__ import annotations

import datetime as _dt
import functools
import importlib.metadata
import platform
import subprocess
from pathlib import Path
from typing import Any

#: Provenance keys stored with every job (all strings, ``None`` when unknown).
JOB_KEYS: tuple[str, ...] = (
    "suspbench_version",
    "physics_version",
    "git_commit",
    "numpy_version",
    "scipy_version",
    "python_version",
    "platform",
)
#: The keys that differ between runs of the same job (another commit, machine or environment): columns
#: of the untracked ``provenance.parquet``. The others (the versions of suspbench and of its physics)
#: are columns of ``jobs.parquet``.
VOLATILE_KEYS: tuple[str, ...] = (
    "git_commit",
    "numpy_version",
    "scipy_version",
    "python_version",
    "platform",
)
assert set(VOLATILE_KEYS) <= set(JOB_KEYS)


def utc_now() -> _dt.datetime:
    """The current time as an aware UTC datetime."""
    return _dt.datetime.now(_dt.UTC)


def _dist_version(name: str) -> str | None:
    """Installed distribution version, without importing the package (scipy is slow to import)."""
    try:
        return importlib.metadata.version(name)
    except Exception:
        return None


def git_commit(path: str | Path | None = None) -> str | None:
    """``git rev-parse HEAD`` of the checkout the suspbench package sits in, else ``None``.

    Only reported if the package's own ``__init__.py`` is tracked by that checkout, so an installed copy
    inside some unrelated repository (a venv in a project folder) does not report that repository's commit.
    Never raises.
    """
    try:
        if path is None:
            import suspbench

            path = Path(suspbench.__file__).resolve().parent
        path = Path(path)
        run = functools.partial(
            subprocess.run, cwd=path, capture_output=True, text=True, timeout=10, check=False
        )
        tracked = run(["git", "ls-files", "--error-unmatch", "__init__.py"])
        if tracked.returncode != 0:
            return None
        head = run(["git", "rev-parse", "HEAD"])
        commit = head.stdout.strip()
        if head.returncode != 0 or not commit:
            return None
        return commit
    except Exception:
        return None


@functools.cache
def job_provenance() -> dict[str, str | None]:
    """Per-process provenance stored with every job (cached: git runs once per worker)."""
    try:
        import suspbench

        version = getattr(suspbench, "__version__", None)
        physics = getattr(suspbench, "PHYSICS_VERSION", None)
    except Exception:  # pragma: no cover - the package imports itself
        version = physics = None
    return {
        "suspbench_version": None if version is None else str(version),
        "physics_version": None if physics is None else str(physics),
        "git_commit": git_commit(),
        "numpy_version": _dist_version("numpy"),
        "scipy_version": _dist_version("scipy"),
        "python_version": platform.python_version(),
        "platform": platform.platform(),
    }


def collect() -> dict[str, Any]:
    """Provenance of a run: the date (UTC, ISO 8601) plus :func:`job_provenance`."""
    return {"date": utc_now().isoformat(), **job_provenance()}

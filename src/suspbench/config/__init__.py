"""suspbench.config: YAML configs -> validated pydantic models -> jobs and physics objects.

``load_config(path, overrides) -> Config`` (:mod:`.loader`), ``expand_jobs(cfg)`` and ``job_id(cfg)``
(:mod:`.sweep`), ``build_experiment(cfg)`` (:mod:`.build`), ``parse_quantity`` (:mod:`.quantities`).
Names are imported lazily, so ``import suspbench.config.quantities`` stays light.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "Config": "schema",
    "load_config": "loader",
    "loads_config": "loader",
    "expand_jobs": "sweep",
    "job_id": "sweep",
    "build_experiment": "build",
    "parse_quantity": "quantities",
    "parse_spice_value": "quantities",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(f"suspbench.config.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module 'suspbench.config' has no attribute {name!r}")

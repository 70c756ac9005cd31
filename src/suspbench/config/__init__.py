"""suspbench.config: YAML configs -> validated pydantic models -> jobs and physics objects.

``load_config(path, overrides) -> Config`` (:mod:`.loader`), ``expand_jobs(cfg)`` and ``job_id(cfg)``
(:mod:`.sweep`), ``build_experiment(cfg)`` (:mod:`.build`), ``parse_quantity`` (:mod:`.quantities`).
Names are imported lazily, so ``import suspbench.config.quantities`` stays light.
"""

from __future__ import annotations

from suspbench.lazy import lazy_getattr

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


__getattr__ = lazy_getattr(__name__, _EXPORTS)

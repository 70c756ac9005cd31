"""suspbench.config: YAML configs -> validated pydantic models -> jobs and physics objects.

``load_config(path, overrides) -> Config`` (:mod:`.loader`), ``expand_jobs(cfg)`` and ``job_id(cfg)``
(:mod:`.sweep`), ``build_experiment(cfg)`` (:mod:`.build`), ``parse_quantity`` (:mod:`.quantities`).
Names are imported lazily, so ``import suspbench.config.quantities`` stays light.
"""

from __future__ import annotations

from suspbench.lazy import lazy_getattr

_EXPORTS = {
    name: module
    for module, names in {
        "schema": ("Config",),
        "loader": ("load_config", "loads_config"),
        "sweep": ("expand_jobs", "job_id"),
        "build": ("build_experiment",),
        "quantities": ("parse_quantity", "parse_spice_value"),
    }.items()
    for name in names
}

__all__ = sorted(_EXPORTS)


__getattr__ = lazy_getattr(__name__, _EXPORTS)

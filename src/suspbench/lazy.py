"""Lazy package exports: ``suspbench.config.load_config`` imports ``suspbench.config.loader`` on first use,
so importing a light submodule (``suspbench.config.quantities``) does not pull in the heavy ones."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_getattr(package: str, exports: Mapping[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` for ``package`` that imports ``package.<exports[name]>`` on first use."""

    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{module}"), name)

    return __getattr__


class LazyModule:
    """Stands for a module until its first attribute access, which imports it and puts the module itself
    in the name this stand-in was bound to (``namespace[name]``), so later calls go straight to it.

    Examples
    --------
    >>> ns = {}
    >>> ns["m"] = LazyModule("json", ns, "m")
    >>> ns["m"].dumps([1]), type(ns["m"]).__name__
    ('[1]', 'module')
    """

    def __init__(self, module: str, namespace: dict[str, Any], name: str) -> None:
        self._module, self._namespace, self._name = module, namespace, name

    def __getattr__(self, attr: str) -> Any:
        module = importlib.import_module(self._module)
        self._namespace[self._name] = module
        return getattr(module, attr)

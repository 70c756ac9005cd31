"""The docstring examples of ``suspbench.physics`` and ``suspbench.optimise`` run as tests (known answers:
a resistor's admittance 1/R, the enumerator's counts, the optima of shifted spheres, ...), and the main
public functions keep their numpydoc sections."""

from __future__ import annotations

import doctest
import importlib
import inspect
import pkgutil

import pytest

import suspbench.optimise
import suspbench.physics

MODULES = sorted(
    m.name
    for pkg in (suspbench.physics, suspbench.optimise)
    for m in pkgutil.iter_modules(pkg.__path__, pkg.__name__ + ".")
)

#: The main public API: numpydoc Parameters (or Attributes), Returns (not for a class) and Examples.
API = {
    "suspbench.physics.exact": ("rms", "stationary_rms"),
    "suspbench.physics.netlist": (
        "parse_netlist",
        "admittance_polys",
        "admittance",
        "impedance",
        "rational_impedance",
    ),
    "suspbench.physics.spectral": ("rms",),
    "suspbench.physics.structures": ("enumerate_structures", "identify"),
    "suspbench.physics.positive_real": ("is_positive_real", "pr_deficit"),
    "suspbench.physics.metrics": ("change_pct",),
    "suspbench.optimise.pso": ("minimise",),
    "suspbench.optimise.de": ("minimise_de",),
    "suspbench.optimise.multistart": ("minimise_multistart",),
    "suspbench.optimise.polish": ("polish",),
    "suspbench.optimise.result": ("OptimiseResult", "deb_better"),
}


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_hold(name):
    module = importlib.import_module(name)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    report: list[str] = []
    for test in doctest.DocTestFinder().find(module, name):
        runner.run(test, out=report.append)
    assert runner.failures == 0, "".join(report)


def _section(doc: str, title: str) -> bool:
    lines = inspect.cleandoc(doc).splitlines()
    return any(a.strip() == title and set(b.strip()) == {"-"} for a, b in zip(lines, lines[1:], strict=False))


@pytest.mark.parametrize(("module", "name"), [(m, n) for m, names in API.items() for n in names])
def test_public_api_has_numpydoc_sections_and_examples(module, name):
    obj = getattr(importlib.import_module(module), name)
    doc = obj.__doc__ or ""
    assert _section(doc, "Parameters") or _section(doc, "Attributes"), f"{module}.{name}: no Parameters"
    assert inspect.isclass(obj) or _section(doc, "Returns"), f"{module}.{name}: no Returns"
    assert _section(doc, "Examples") and ">>> " in doc, f"{module}.{name}: no Examples"
    assert doctest.DocTestParser().get_examples(doc), f"{module}.{name}: no runnable example"

"""A process-wide memo of the reports' second-evaluator checks.

The dense-grid checks of a report (:func:`suspbench.report.bound_check.with_grid`,
:func:`suspbench.report.front_check.grid_check`) take seconds per study, and one command may ask for the
same check twice (a report and its figure; the reproduction report's bound rows, which the search and
the bound reports check too). Each check is a pure function of the jobs' configs and optimal values, so
its answer is kept under a key made of exactly those inputs, in the order the check batches them: the
same inputs give the same numbers, to the last bit, whether computed or recalled.
"""

from __future__ import annotations

import copy
import hashlib
import json
from collections.abc import Callable
from typing import Any, TypeVar

T = TypeVar("T")

_STORE: dict[str, Any] = {}


def memo(kind: str, inputs: Any, compute: Callable[[], T]) -> T:
    """``compute()`` once per ``kind`` and JSON-able ``inputs`` (floats keep every bit: ``repr``); later
    calls with equal inputs get a copy of the first answer.

    >>> calls = []
    >>> f = lambda: calls.append(1) or {"x": 1.0}
    >>> memo("doc", [1, 0.1], f), memo("doc", [1, 0.1], f), memo("doc", [1, 0.2], f), len(calls)
    ({'x': 1.0}, {'x': 1.0}, {'x': 1.0}, 2)
    """
    text = json.dumps([kind, inputs], separators=(",", ":"))
    key = hashlib.sha256(text.encode()).hexdigest()
    if key not in _STORE:
        _STORE[key] = compute()
    return copy.deepcopy(_STORE[key])


def clear() -> None:
    """Forget every answer (tests)."""
    _STORE.clear()

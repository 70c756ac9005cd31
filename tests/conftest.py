"""Shared test set-up.

The tests are a package (``tests/__init__.py``): shared helpers are imported by their package name,
``from tests.report_fixtures import ...``, ``from tests import runner_fake_jobs``, and job functions are
named ``tests.runner_fake_jobs:deterministic_job``. pytest puts the repository root on ``sys.path``
(the first folder above ``tests`` without an ``__init__.py``), so spawned worker processes inherit it;
:func:`pytest_configure` also puts it on ``PYTHONPATH`` for the subprocesses a test starts itself.

Helper modules: ``report_fixtures`` (synthetic and small real results folders), ``runner_fake_jobs``
(deterministic job functions for the runner), ``optim_problems`` (test functions for the optimisers),
``psd_oracle`` (the pointwise output PSD the evaluators are checked against).
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def pytest_configure(config) -> None:
    parts = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    if str(ROOT) not in parts:
        os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT), *parts])

"""The typer CLI: thin commands that turn arguments into typed configs and call the library.

Each command group lives in its own module and registers itself on ``app``.
"""

from __future__ import annotations

from suspbench.cli.common import app, main  # noqa: F401

# Register command modules (import for side effects). Each module owns its commands.
for _mod in ("evaluate", "network", "optimise", "bench", "report"):
    try:
        __import__(f"suspbench.cli.{_mod}")
    except ModuleNotFoundError as _e:  # a command module not written yet
        if _e.name != f"suspbench.cli.{_mod}":
            raise

"""The typer CLI: thin commands that turn arguments into typed configs and call the library.

Each command group lives in its own module and registers itself on ``app``.
"""

from __future__ import annotations

import os
import sys

# The models are small dense matrices: threaded BLAS only contends for the cores, and parallelism
# comes from worker processes. Pin BLAS/OpenMP to one thread before numpy is imported (an explicit
# setting in the environment wins).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
# numpy's math routines (exp, log, power, ...) take AVX-512 code on CPUs that have it, which differs from
# their AVX2 code in the last bit; an optimiser's path (a DE run's convergence test, its evaluation
# count) turns such bits into different tables. Keep numpy at its AVX2 level, so that the same seed gives
# the same tables on either kind of x86-64 CPU, as the committed results were made (no effect on other
# CPUs; an explicit setting wins; measured: no change in the end-to-end time of an optimisation). A
# process that loaded numpy before this module keeps its level, and so do the workers it starts: the
# setting would reach them and not it, and 1 and 2 workers would then differ.
if "numpy" not in sys.modules:
    os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", "X86_V4 AVX512_ICL AVX512_SPR")

from suspbench.cli.common import app, main  # noqa: E402, F401

# Register command modules (import for side effects). Each module owns its commands.
for _mod in ("evaluate", "network", "optimise", "bench", "report", "structures", "roadtest"):
    __import__(f"suspbench.cli.{_mod}")

"""Imported by the runner's fork server before it forks any worker: the exact evaluator's compiled kernel
is loaded (or compiled, once) here, so that every worker starts with it in memory instead of loading it
from the on-disk cache itself."""

from suspbench.physics.exact import warm_up

warm_up()

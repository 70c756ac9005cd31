"""suspbench: batch experiments on vehicle mechatronic inertial suspensions."""

__version__ = "0.1.0"
#: Bumped whenever a change alters computed numbers; part of every job id.
PHYSICS_VERSION = "5"

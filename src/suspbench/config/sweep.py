"""Expand a config's ``sweep`` (cartesian product) and ``zip`` groups into a list of resolved jobs.

* ``sweep: {dotted.path: [v1, v2, ...], ...}``: every combination; the first path varies slowest.
* ``zip: [{path_a: [...], path_b: [...]}, ...]``: the paths of one group vary together (equal lengths);
  each group is one more axis of the product, after the ``sweep`` axes.

A swept value is set into the raw config exactly like ``--set path=value`` and the job's config is then
validated like a file, so units (``"72 km/h"``), presets and defaults resolve per job. A job is
``{"job_id", "config": <resolved config, model_dump(mode="json")>, "swept": {path: resolved SI value}}``.

The job id is the first 12 hex digits of sha256 over ``suspbench.PHYSICS_VERSION`` and the canonical JSON
(sorted keys, no spaces) of the resolved config *without* ``name``: the name only says where results go,
so the same computation has the same id in any experiment. Same config -> same id; any change -> a new id.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
from dataclasses import dataclass, field
from typing import Any

from suspbench import PHYSICS_VERSION
from suspbench.config import elements
from suspbench.config.loader import set_path, validate_config
from suspbench.config.schema import Config
from suspbench.errors import ConfigError, UserError

__all__ = ["Job", "canonical_json", "expand", "expand_jobs", "job_id", "resolved_dict"]

_MAX_JOBS = 1_000_000


@dataclass(frozen=True)
class Job:
    """One resolved job: its id, config, the resolved swept values and the values as written."""

    job_id: str
    config: Config
    swept: dict[str, Any] = field(default_factory=dict)
    given: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "job_id": self.job_id,
            "config": self.config.model_dump(mode="json"),
            "swept": dict(self.swept),
        }


def resolved_dict(cfg: Config) -> dict[str, Any]:
    """The config as JSON-able data (SI values, aliases ``class``/``zip``)."""
    return cfg.model_dump(mode="json")


#: options added after results were published, at the default that reproduces the old behaviour: left
#: out of the hashed config, so a job's id (and the resumable results) do not change when one is added
ID_NEUTRAL_DEFAULTS: tuple[tuple[str, Any], ...] = (
    ("optimise.nested", False),
    ("optimise.nested_searches", []),
    ("optimise.profile", None),
    ("optimise.multistart", {"samples": 1024, "starts": 16, "spacing": 0.1}),
    ("optimise.front", None),
    ("optimise.front.span", "own"),
    ("suspension.layout.positive_real.static", None),
    ("suspension.network.positive_real.static", None),
)


def _drop_neutral(data: dict[str, Any]) -> None:
    for path, default in ID_NEUTRAL_DEFAULTS:
        *parents, leaf = path.split(".")
        node: Any = data
        for seg in parents:
            node = node.get(seg) if isinstance(node, dict) else None
        if isinstance(node, dict) and leaf in node and node[leaf] == default:
            del node[leaf]


def canonical_json(cfg: Config | dict[str, Any]) -> str:
    """Sorted-key, compact JSON of a resolved config without ``name`` (what the job id hashes), and
    without the :data:`ID_NEUTRAL_DEFAULTS` options at their neutral default."""
    data = resolved_dict(cfg) if isinstance(cfg, Config) else copy.deepcopy(cfg)
    data.pop("name", None)
    _drop_neutral(data)
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def job_id(cfg: Config | dict[str, Any]) -> str:
    """Stable 12-hex-digit id of a resolved config plus the physics version."""
    payload = f"suspbench-physics-{PHYSICS_VERSION}\n{canonical_json(cfg)}"
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()[:12]


def _axes(cfg: Config) -> list[tuple[str, list[str], list[list[Any]]]]:
    """Axes of the product: (where, paths, rows of values), one per sweep path and one per zip group."""
    axes = [("sweep", [path], [[v] for v in values]) for path, values in cfg.sweep.items()]
    for i, group in enumerate(cfg.zip_groups):
        paths = list(group)
        rows = [list(r) for r in zip(*(group[p] for p in paths), strict=True)]
        axes.append((f"zip.{i}", paths, rows))
    return axes


def _lookup(data: Any, path: str) -> Any:
    node = data
    for seg in path.split("."):
        if isinstance(node, dict) and seg in node:
            node = node[seg]
        elif isinstance(node, list) and seg.isdigit() and int(seg) < len(node):
            node = node[int(seg)]
        else:
            raise KeyError(path)
    return node


def _related(a: str, b: str) -> bool:
    return a == b or a.startswith(b + ".") or b.startswith(a + ".")


def _set_where(path: str, origin: dict[str, str]) -> str:
    """Where ``path`` was set: its sweep label (``sweep.optimise.bounds[1].R9``) or the path itself."""
    for swept, label in origin.items():
        if path == swept:
            return label
        if path.startswith(swept + "."):
            return label + path[len(swept) :]
    return path


def expand(cfg: Config) -> list[Job]:
    """All jobs of a config, validated; a config without sweep/zip gives one job.

    A ``structures`` section is the first axis (``suspension.network``, one value per network); its
    ``baseline`` jobs follow the matrix (:mod:`suspbench.config.search`).
    """
    base = cfg.source
    base.pop("sweep", None)
    base.pop("zip", None)
    base.pop("structures", None)
    base.pop("routes", None)  # a study's routes are expanded by suspbench.study, not per job
    axes = _axes(cfg)
    if cfg.structures is not None:
        from suspbench.config.search import structure_items

        items = structure_items(cfg.structures)
        axes.insert(0, ("structures", ["suspension.network"], [[it.spec] for it in items]))
    total = 1
    for _, _, rows in axes:
        total *= len(rows)
    if total > _MAX_JOBS:
        raise ConfigError("sweep", f"{total} jobs", f"at most {_MAX_JOBS} jobs")
    combos = [(combo, None) for combo in itertools.product(*(range(len(rows)) for _, _, rows in axes))]
    from suspbench.config.search import extra_overrides

    # the baseline and each strut-level layout: one job per combination of the other axes (duplicates
    # of the baseline collapse below)
    if cfg.structures is not None:
        rest = [range(len(rows)) for where, _, rows in axes if where != "structures"]
        for label, extra in extra_overrides(cfg.structures):
            combos += [((None, *c), (label, extra)) for c in itertools.product(*rest)]
    jobs: list[Job] = []
    seen: dict[str, int] = {}
    targets: dict[elements.Targets, None] = {}  # distinct, in order
    keyed: dict[str, tuple[Any, str]] = {}  # element key path -> (first value, where it was set)
    for n, (combo, overrides) in enumerate(combos):
        raw = copy.deepcopy(base)
        given: dict[str, Any] = {}
        origin: dict[str, str] = {}
        for (where, paths, rows), k in zip(axes, combo, strict=True):
            if k is None:
                continue
            for path, value in zip(paths, rows[k], strict=True):
                label = f"{where}.{path}[{k}]"
                set_path(raw, path, copy.deepcopy(value), where=label)
                given[path] = value
                origin[path] = label
        if overrides is not None:
            label, extra = overrides
            for path, value in extra.items():
                set_path(raw, path, copy.deepcopy(value), where=f"{label} ({path})")
                strut = path == "suspension.layout" and label.startswith("structures.struts")
                if path in given or path == "suspension.network" or strut:
                    given[path] = value
        try:
            job_cfg = validate_config(raw, check_element_keys=False)
        except UserError as err:
            culprit = next((p for p in origin if _related(err.path, p)), None)
            if culprit is not None:  # an error above the swept path (a key created by it): show the value
                value = given[culprit] if err.path != culprit and culprit.startswith(err.path) else err.value
                raise ConfigError(origin[culprit], value, err.expected) from None
            context = ", ".join(f"{p}={v!r}" for p, v in given.items())
            raise ConfigError(f"{err.path} (sweep job {n + 1}: {context})", err.value, err.expected) from None
        dump = job_cfg.model_dump(mode="json")
        swept = {}
        for path, value in given.items():
            try:
                swept[path] = _lookup(dump, path)
            except KeyError:
                swept[path] = value
        if cfg.structures is not None:  # the network's label, not its netlist
            swept["suspension.network"] = None if overrides is not None else job_cfg.suspension.network_name
            given["suspension.network"] = swept["suspension.network"]
        jid = job_id(dump)
        if jid in seen and overrides is not None:
            continue  # a baseline job that the other axes do not change
        if jid in seen:
            first = jobs[seen[jid]]
            raise ConfigError(
                "sweep",
                given,
                f"distinct jobs; this one resolves to the same config as job {seen[jid] + 1} ({first.given})",
            )
        seen[jid] = len(jobs)
        jobs.append(Job(jid, job_cfg, swept, given))
        targets.setdefault(elements.tunable_names(job_cfg))
        for key, value in elements.written_keys(raw, job_cfg):
            keyed.setdefault(key, (value, _set_where(key, origin)))
    # element keys (optimise.bounds...) are known when any job's strut has the element
    union = elements.merge_targets(targets)
    labels = {key: label for key, (_, label) in keyed.items()}
    elements.check_element_keys([(k, v) for k, (v, _) in keyed.items()], union, labels)
    return jobs


def expand_jobs(cfg: Config) -> list[dict[str, Any]]:
    """The job dicts of the runner contract: ``{"job_id", "config", "swept"}``."""
    return [job.to_dict() for job in expand(cfg)]

"""The structure search: a config's ``structures`` section as network specs, and the baseline jobs.

``structures`` (see :class:`~suspbench.config.schema.StructuresConfig`) becomes the first (slowest) axis of
the job matrix: one value of ``suspension.network`` per network, combined with ``sweep``/``zip`` as usual
(:func:`suspbench.config.sweep.expand`). Each enumerated network is an inline netlist named by its structure
id: ``{name: <id>, netlist: <canonical netlist>, port: [a, b]}``; its elements take the bounds of their kind
(``optimise.kind_bounds``, Eq. 16 by default), so no values are needed.

``structures.baseline`` adds the fair baseline: for every combination of the other axes, one job with the
``passive`` layout (k_r || c_r, no network) whose listed elements (``c``, optionally ``k``) are tuned under
the same objective and constraints. Combinations that only differ in what the passive strut ignores (the
layout, a network's bounds) collapse into one job.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

from suspbench.errors import ConfigError, UserError
from suspbench.physics.netlist import Netlist

__all__ = [
    "NetworkItem",
    "baseline_overrides",
    "best_of_ids",
    "extra_overrides",
    "network_info",
    "structure_items",
]

#: Where ids given without a class are looked up: every proper, irreducible network of at most five
#: elements with at most two reactive ones (Morelli & Smith 2019's class, the paper's networks included).
DEFAULT_ID_CLASS: dict[str, int] = {"max_elements": 5, "max_reactive": 2}


@dataclass(frozen=True)
class NetworkItem:
    """One network of the search: its label in results and the ``suspension.network`` value."""

    label: str
    spec: Any  # a built-in name or {name, netlist, port}
    where: str  # the config path it came from


@functools.lru_cache(maxsize=16)
def _enumerated(elements: str | None, max_elements: int | None, max_reactive: int | None) -> tuple:
    try:
        from suspbench.physics.structures import enumerate_structures
    except ImportError:  # pragma: no cover - the enumerator ships with suspbench
        raise ConfigError(
            "structures", "enumeration", "the enumerator suspbench.physics.structures"
        ) from None
    return tuple(enumerate_structures(elements, max_elements=max_elements, max_reactive=max_reactive))


def _spec(s) -> dict[str, Any]:
    return {"name": s.id, "netlist": s.netlist, "port": list(s.port)}


def structure_items(structures) -> list[NetworkItem]:
    """The networks of a :class:`~suspbench.config.schema.StructuresConfig`, in a stable order.

    The enumerated class first (the enumerator's order), then the ``networks`` list; an id already in the
    class is not repeated. Labels are unique: two different networks never share one.
    """
    from suspbench.config.schema import NetworkNetlist
    from suspbench.physics import library

    st = structures
    has_class = st.elements is not None or st.max_elements is not None or st.max_reactive is not None
    items: list[NetworkItem] = []
    enumerated: dict[str, Any] = {}
    if has_class:
        try:
            found = _enumerated(st.elements, st.max_elements, st.max_reactive)
        except UserError as err:
            sub = "elements" if st.elements is not None else "max_elements"
            raise ConfigError(f"structures.{sub}", err.value, err.expected) from None
        for s in found:
            enumerated[s.id] = s
            items.append(NetworkItem(s.id, _spec(s), "structures.elements"))
    lookup: dict[str, Any] | None = None
    for i, item in enumerate(st.networks):
        where = f"structures.networks.{i}"
        if isinstance(item, NetworkNetlist):
            items.append(NetworkItem(item.label, item.model_dump(mode="json"), where))
        elif isinstance(item, dict):  # a network family (positive_real): labelled by the job's config
            deg = (
                (item.get("positive_real") or {}).get("degree")
                if isinstance(item.get("positive_real"), dict)
                else None
            )
            items.append(NetworkItem(f"positive_real_deg{deg}", dict(item), where))
        elif item in library.NETWORKS:
            items.append(NetworkItem(item, item, where))
        elif item in enumerated:
            continue
        else:
            if lookup is None:
                try:
                    lookup = {s.id: s for s in _enumerated(None, **DEFAULT_ID_CLASS)}
                except UserError:
                    lookup = {}
            s = lookup.get(item)
            if s is None:
                raise ConfigError(
                    where,
                    item,
                    f"a built-in network ({', '.join(library.NETWORKS)}), {{name, netlist}} or the id of a "
                    "network of at most 5 elements and 2 reactive ones (`suspbench structures list`)",
                )
            items.append(NetworkItem(s.id, _spec(s), where))
    best_of = getattr(st, "best_of", None)
    if best_of is not None:  # the best of a search's cell, except networks already listed
        listed = {it.label for it in items} | {
            it.spec.get("name") for it in items if isinstance(it.spec, dict)
        }
        for nid, builtin in best_of_ids(best_of):
            if nid in listed or (builtin is not None and builtin in listed):
                continue
            if lookup is None:
                try:
                    lookup = {s.id: s for s in _enumerated(None, **DEFAULT_ID_CLASS)}
                except UserError:
                    lookup = {}
            found = enumerated.get(nid) or lookup.get(nid)
            if found is None:
                raise ConfigError(
                    "structures.best_of", nid, "networks of at most 5 elements and 2 reactive ones"
                )
            items.append(NetworkItem(nid, _spec(found), "structures.best_of"))
    seen: dict[str, NetworkItem] = {}
    for it in items:
        if it.label in seen:
            raise ConfigError(
                it.where, it.label, f"a network label used once (also at {seen[it.label].where})"
            )
        seen[it.label] = it
    return items


def baseline_overrides(structures) -> dict[str, Any] | None:
    """Config paths set in a baseline job: the passive layout, no network, the tuned damper's bounds."""
    if structures is None or not structures.baseline:
        return None
    out: dict[str, Any] = {
        "suspension.layout": "passive",
        "suspension.network": None,
        "suspension.values": {},
    }
    for name, pair in structures.baseline.items():
        out[f"optimise.bounds.{name}"] = list(pair)
    return out


def extra_overrides(structures) -> list[tuple[str, dict[str, Any]]]:
    """The jobs a ``structures`` section adds beside its networks, as (where, config paths set): the
    baseline (:func:`baseline_overrides`), then one per strut-level layout of ``structures.struts``
    (that layout, no network, no element bounds: the strut's own family is what is tuned)."""
    out: list[tuple[str, dict[str, Any]]] = []
    base = baseline_overrides(structures)
    if base is not None:
        out.append(("structures.baseline", base))
    for i, strut in enumerate(getattr(structures, "struts", None) or []):
        out.append(
            (
                f"structures.struts.{i}",
                {
                    "suspension.layout": strut,
                    "suspension.network": None,
                    "suspension.values": {},
                    "optimise.bounds": {},
                },
            )
        )
    return out


def _cell_of(jobs, best_of):
    """The rows of a search's jobs table that belong to ``best_of``'s cell and can be ranked."""
    import pandas as pd

    def col(name: str):
        return jobs[name] if name in jobs else pd.Series([None] * len(jobs), index=jobs.index)

    tuned = col("sweep.optimise.bounds.c").map(
        lambda v: v is not None and not (isinstance(v, float) and v != v)
    )
    b = pd.to_numeric(col("sweep.vehicle.b"), errors="coerce")
    keep = (
        col("network_id").notna()
        & col("status").eq("done")
        & col("feasible").eq(True)
        & col("layout").eq(best_of.layout)
        & (b - best_of.b).abs().le(1e-9 * max(1.0, abs(best_of.b)))
        & col("sweep.optimise.constraints").eq(best_of.constraints)
        & tuned.eq(best_of.c_r == "tuned")
        & pd.to_numeric(col("objective"), errors="coerce").notna()
    )
    return jobs[keep]


def best_of_ids(best_of) -> list[tuple[str, str | None]]:
    """The ``count`` best networks of ``best_of``'s cell in its study folder, best first, as (structure
    id, built-in name or None): each network ranked by its lowest feasible objective over every route and
    round there (ties by id). A one-line :class:`ConfigError` names ``structures.best_of.study`` when the
    folder holds no structure search, and ``structures.best_of`` when the cell is empty."""
    from pathlib import Path

    path = Path(best_of.study) / "jobs.parquet"
    if not path.is_file():
        raise ConfigError(
            "structures.best_of.study",
            best_of.study,
            "the results folder of a structure search, with jobs.parquet (`make search` writes "
            "results/search)",
        )
    rows = _cell_of(_read_jobs(str(path), path.stat().st_mtime_ns), best_of)
    if rows.empty:
        cell = f"{best_of.layout}, b = {best_of.b:g} kg, {best_of.constraints}, c_r {best_of.c_r}"
        raise ConfigError("structures.best_of", cell, f"a cell with feasible networks in {best_of.study}")
    best = (
        rows.assign(_obj=rows["objective"].astype(float))
        .sort_values(["_obj", "network_id"], kind="stable")
        .drop_duplicates("network_id")
        .head(best_of.count)
    )
    out = []
    for nid, builtin in zip(best["network_id"], best.get("network_builtin", [None] * len(best)), strict=True):
        out.append((str(nid), builtin if isinstance(builtin, str) else None))
    return out


@functools.lru_cache(maxsize=4)
def _read_jobs(path: str, _mtime: int):
    import pandas as pd

    cols = [
        "network_id",
        "network_builtin",
        "status",
        "feasible",
        "layout",
        "objective",
        "sweep.vehicle.b",
        "sweep.optimise.constraints",
        "sweep.optimise.bounds.c",
    ]
    import pyarrow.parquet as pq

    have = set(pq.read_schema(path).names)
    return pd.read_parquet(path, columns=[c for c in cols if c in have])


#: The network columns of jobs.parquet (see runner.store.SCHEMA).
NETWORK_INFO_KEYS: tuple[str, ...] = (
    "network_id",
    "network_netlist",
    "network_class",
    "network_degree",
    "network_builtin",
)


def network_info(network) -> dict[str, Any]:
    """Canonical id, netlist, class, degree and built-in name of a network (a Netlist or None).

    All None for no network, or when the network cannot be identified (e.g. beyond the enumerator's size).
    """
    out: dict[str, Any] = dict.fromkeys(NETWORK_INFO_KEYS)
    if network is None or not isinstance(network, Netlist):  # e.g. a positive-real family: no structure
        return out
    try:
        from suspbench.physics.structures import identify

        s = identify(network)
    except (ImportError, UserError, ValueError, KeyError, NotImplementedError):
        return out
    out.update(
        network_id=s.id,
        network_netlist=s.netlist,
        network_class=s.cls,
        network_degree=int(s.degree),
        network_builtin=s.builtin,
    )
    return out

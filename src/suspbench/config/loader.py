"""Load a YAML config (+ ``--set`` overrides) into a validated :class:`~suspbench.config.schema.Config`.

Every failure is a one-line :class:`~suspbench.errors.UserError`:

* malformed YAML: ``configs/x.yaml:12: got '...', expected valid YAML (mapping values are not allowed here)``;
* a duplicate key in one mapping (PyYAML would silently keep the last one) is an error too;
* an empty file (blank, comments only, a bare ``null``) is an error: write ``{}`` for all defaults;
* a validation error: ``road.coherence: got 1.5, expected a left/right coherence in [0, 1] (+1 more error)``,
  naming the dotted key path; only the first error is shown in full.

``--set`` overrides are ``dotted.path=value``; the value is read with ``yaml.safe_load`` (so ``D`` is a
string, ``0.5`` a number, ``[1, 2]`` a list, ``"15 m/s"`` a string) and set into the raw mapping before
validation, exactly as if it had been written in the file. Missing sections are created.
Paths below ``sweep.`` take the rest as one key: ``--set sweep.road.speed='[20 km/h, 72 km/h]'``.
"""

from __future__ import annotations

import copy
import functools
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from suspbench.config.schema import Config, check_retired_evaluator
from suspbench.errors import ConfigError, UserError

__all__ = [
    "apply_override",
    "format_validation_error",
    "load_config",
    "loads_config",
    "parse_override",
    "read_yaml",
    "set_path",
    "validate_config",
]


class _Missing:
    def __repr__(self) -> str:
        return "nothing"


MISSING = _Missing()

_MAX_BYTES = 2_000_000

#: What an empty config file (blank, comments only, or a bare ``null``) is told. ``{}`` is the explicit
#: "all defaults" config.
EMPTY_CONFIG = (
    "config sections, but the file is empty (blank, comments only or null); write {} for all defaults"
)


# --------------------------------------------------------------------------- YAML


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that rejects duplicate keys in a mapping."""


def _construct_mapping(loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    loader.flatten_mapping(node)
    out: dict[Any, Any] = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "a mapping key must be a plain value", key_node.start_mark
            ) from None
        if key in out:
            raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
        out[key] = loader.construct_object(value_node, deep=deep)
    return out


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _yaml_error(source: str, err: yaml.YAMLError, text: str) -> UserError:
    mark = getattr(err, "problem_mark", None) or getattr(err, "context_mark", None)
    problem = getattr(err, "problem", None) or str(err).splitlines()[0]
    if mark is not None:
        lines = text.splitlines()
        snippet = lines[mark.line].strip() if 0 <= mark.line < len(lines) else ""
        return ConfigError(f"{source}:{mark.line + 1}", snippet, f"valid YAML ({problem})")
    return ConfigError(source, text[:40], f"valid YAML ({problem})")


def read_yaml(text: str, source: str = "<string>") -> Any:
    """Parse YAML text (duplicate keys rejected); errors name ``source:line``."""
    if len(text) > _MAX_BYTES:
        raise ConfigError(source, f"{len(text)} characters", f"a config under {_MAX_BYTES} characters")
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as err:
        raise _yaml_error(source, err, text) from None
    except RecursionError:
        raise ConfigError(source, text[:40], "YAML nested less deeply") from None
    except (ValueError, TypeError, OverflowError) as err:  # e.g. a bad timestamp 2024-13-45
        raise ConfigError(source, text[:40], f"valid YAML ({err})") from None


# --------------------------------------------------------------------------- overrides

_PATH_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)*$")


def parse_override(text: str) -> tuple[str, Any]:
    """``"road.speed=15 m/s"`` -> ``("road.speed", "15 m/s")`` (the value read as YAML)."""
    if not isinstance(text, str) or "=" not in text:
        raise ConfigError("--set", text, "dotted.path=value, e.g. road.speed='15 m/s'")
    path, _, raw = text.partition("=")
    path = path.strip()
    if not _PATH_RE.match(path):
        raise ConfigError("--set", text, "dotted.path=value with a path such as road.class")
    value = read_yaml(raw, source=f"--set {path}") if raw.strip() else None
    return path, value


def _segments(path: str) -> list[str]:
    if path.startswith("sweep.") and len(path) > len("sweep."):
        return ["sweep", path[len("sweep.") :]]
    return path.split(".")


def set_path(data: dict, path: str, value: Any, *, create: bool = True, where: str | None = None) -> None:
    """Set ``value`` at dotted ``path`` in a raw config mapping (in place).

    Integer segments index lists (``evaluate.0.road.speed``). A string ``vehicle`` preset becomes
    ``{preset: ...}`` when a field below it is set. With ``create=False`` a missing key is an error.
    """
    where = where or path
    node: Any = data
    segs = _segments(path)
    for i, seg in enumerate(segs):
        last = i == len(segs) - 1
        here = ".".join(segs[: i + 1])
        if isinstance(node, list):
            if not seg.isdigit() or int(seg) >= len(node):
                raise ConfigError(
                    where, seg, f"an index below {len(node)} into the list at {'.'.join(segs[:i])}"
                )
            key: Any = int(seg)
        elif isinstance(node, dict):
            key = seg
            if key not in node and not create:
                raise ConfigError(where, seg, f"an existing config key at {here}")
        else:
            raise ConfigError(where, node, f"a mapping at {'.'.join(segs[:i])} to set {seg!r} in")
        if last:
            node[key] = value
            return
        child = node[key] if (isinstance(node, list) or key in node) else None
        if child is None:
            # a list section left at its default (``evaluate``) is materialised so it can be indexed
            nxt = segs[i + 1]
            default = _default_at(segs[: i + 1]) if nxt.isdigit() else None
            child = copy.deepcopy(default) if isinstance(default, list) else {}
        elif isinstance(child, str) and here == "vehicle":
            child = {"preset": child}
        node[key] = child
        node = child


@functools.lru_cache(maxsize=1)
def _default_dump() -> dict[str, Any]:
    return Config().model_dump(mode="json")


def _default_at(segs: list[str]) -> Any:
    node: Any = _default_dump()
    for seg in segs:
        if isinstance(node, dict) and seg in node:
            node = node[seg]
        else:
            return None
    return node


def apply_override(data: dict, override: str) -> None:
    path, value = parse_override(override)
    set_path(data, path, value, where=f"--set {path}")


# --------------------------------------------------------------------------- validation errors


def _dotted(loc: Iterable[Any]) -> str:
    parts = []
    for p in loc:
        s = str(p)
        if s.startswith("<") or s == "[key]":  # union tags, dict-key markers
            continue
        parts.append(s)
    return ".".join(parts)


def _expected(err: Mapping[str, Any]) -> str:
    typ = err["type"]
    ctx = err.get("ctx") or {}
    if typ == "suspbench":
        return str(ctx.get("expected", err["msg"]))
    if typ == "missing":
        return "a value: this key is required"
    if typ == "extra_forbidden":
        return "no such key here"
    if typ in ("literal_error", "enum"):
        return f"one of {ctx.get('expected', '')}"
    if typ.startswith("int_"):
        return "an integer"
    if typ.startswith("float_"):
        return "a number"
    if typ.startswith("string_") and typ != "string_pattern_mismatch":
        return "a string" if typ == "string_type" else err["msg"].lower()
    if typ == "string_pattern_mismatch":
        return f"a string matching {ctx.get('pattern', '')}"
    if typ in ("dict_type", "model_type", "model_attributes_type", "mapping_type"):
        return "a mapping (key: value)"
    if typ in ("list_type", "tuple_type"):
        return "a list"
    if typ == "too_short" and ctx.get("min_length") == 1:
        inp = err.get("input")
        return (
            "a non-empty list"
            if isinstance(inp, list)
            else "a non-empty mapping"
            if isinstance(inp, dict)
            else "a non-empty value"
        )
    if typ in ("too_short", "too_long"):
        return err["msg"][0].lower() + err["msg"][1:]
    if typ == "bool_type" or typ == "bool_parsing":
        return "true or false"
    if typ == "union_tag_not_found" or typ == "union_tag_invalid":
        return "a name or a mapping"
    msg = str(err["msg"])
    return msg[len("Value error, ") :] if msg.startswith("Value error, ") else msg


def _printable(text: str) -> str:
    """Control characters (a key with a newline...) shown escaped, so a message stays on one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def format_validation_error(exc: ValidationError, prefix: str = "") -> UserError:
    """The first error of ``exc`` as a one-line UserError (with ``+N more`` if there are several)."""
    errors = exc.errors(include_url=False)
    if not errors:
        return ConfigError(prefix or "config", None, "a valid config")
    first = errors[0]
    ctx = first.get("ctx") or {}
    path = _dotted(first["loc"])
    sub = ctx.get("subpath") if first["type"] == "suspbench" else ""
    if sub:
        path = f"{path}.{sub}" if path else str(sub)
    if prefix:
        path = f"{prefix}.{path}" if path else prefix
    value = ctx["value"] if "value" in ctx else first.get("input", MISSING)
    if first["type"] == "missing":
        value = MISSING
    expected = _expected(first)
    if len(errors) > 1:
        n = len(errors) - 1
        expected += f" (+{n} more error{'s' if n > 1 else ''})"
    return ConfigError(_printable(path) or "config", value, _printable(expected))


def validate_config(data: Any, source: str = "config", *, check_element_keys: bool = True) -> Config:
    """Validate a raw mapping into a Config; every failure is a UserError.

    Element-keyed sections (``optimise.bounds``...) must name elements the strut has
    (:mod:`suspbench.config.elements`); a matrix (sweep, zip, structures) is checked over all its jobs
    when it is expanded, and ``check_element_keys=False`` leaves the check to the caller (as the
    expansion does for each job).
    """
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(source, data, "a YAML mapping of sections (name, vehicle, suspension, road, ...)")
    check_retired_evaluator(data)
    try:
        cfg = Config.model_validate(data)
    except ValidationError as exc:
        raise format_validation_error(exc) from None
    except UserError:
        raise
    except RecursionError:
        raise ConfigError(source, "...", "a config nested less deeply") from None
    if check_element_keys and not cfg.is_matrix and cfg.structures is None:  # else checked over the jobs
        from suspbench.config import elements

        elements.check_element_keys(elements.written_keys(data, cfg), elements.tunable_names(cfg))
    return cfg


# --------------------------------------------------------------------------- entry points


def _default_name(path: Path) -> str:
    name = re.sub(r"[^A-Za-z0-9._-]", "_", path.stem).lstrip("._-") or "experiment"
    return name[:100]


def loads_config(
    text: str, overrides: Iterable[str] = (), source: str = "<string>", default_name: str | None = None
) -> Config:
    """A Config from YAML text plus ``--set`` overrides."""
    data = read_yaml(text, source)
    if data is None:  # blank, comments only, or a bare ``null``/``~``: almost always a mistake
        raise ConfigError(source, text.strip()[:40], EMPTY_CONFIG)
    if not isinstance(data, dict):
        raise ConfigError(source, data, "a YAML mapping of sections (name, vehicle, suspension, road, ...)")
    data = copy.deepcopy(data)
    for ov in overrides:
        apply_override(data, ov)
    if default_name is not None and "name" not in data:
        data["name"] = default_name
    return validate_config(data, source)


def load_config(path: str | Path, overrides: Iterable[str] = ()) -> Config:
    """Read, override and validate a config file. ``name`` defaults to the file's stem."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise ConfigError(str(p), str(p), "an existing config file") from None
    except IsADirectoryError:
        raise ConfigError(str(p), str(p), "a config file, not a directory") from None
    except OSError as err:
        raise ConfigError(str(p), str(p), f"a readable config file ({err.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ConfigError(str(p), raw[max(0, err.start - 10) : err.start + 10], "UTF-8 text") from None
    return loads_config(text, overrides, source=str(p), default_name=_default_name(p))

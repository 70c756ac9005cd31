"""A small table model and its renderers: plain text, rich (terminal), markdown, csv, latex, json.

Report builders return :class:`Table` objects holding raw values (floats stay floats); the renderer
formats them. CSV and JSON keep full precision; the text formats show values with 5 significant digits and
percentages with two decimals (:data:`DIGITS`; a column or a table can ask for more).
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

FORMATS: tuple[str, ...] = ("table", "markdown", "csv", "latex", "json")
#: Column kinds and how text formats show them.
KINDS: tuple[str, ...] = ("text", "value", "pct", "int", "bool")


#: Default digits of the text formats: significant digits of a value, decimals of a percentage.
#: Two decimals of a percentage: the trade-offs this model is about are a few hundredths of a percent.
DIGITS: dict[str, int] = {"value": 5, "pct": 2}


@dataclass(frozen=True)
class Column:
    name: str
    kind: str = "value"
    #: significant digits (``value``) or decimals (``pct``) in the text formats; None = :data:`DIGITS`
    digits: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:  # pragma: no cover - programming error
            raise ValueError(f"unknown column kind {self.kind!r}")


def columns(kind: str, *names: str, digits: int | None = None) -> list[Column]:
    """One :class:`Column` of ``kind`` (and ``digits``) per name, in order."""
    return [Column(n, kind, digits) for n in names]


@dataclass
class Table:
    title: str
    columns: list[Column]
    rows: list[list[Any]]
    notes: list[str] = field(default_factory=list)
    #: per-kind digits for the whole table (e.g. ``{"pct": 3}`` from ``--digits``); a column's own wins
    digits: dict[str, int] = field(default_factory=dict)

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.columns]

    def column(self, name: str) -> list[Any]:
        i = self.names.index(name)
        return [r[i] for r in self.rows]

    def records(self) -> list[dict[str, Any]]:
        return [dict(zip(self.names, (_plain(v) for v in r), strict=True)) for r in self.rows]

    def to_dict(self) -> dict[str, Any]:
        return {
            "title": self.title,
            "columns": [{"name": c.name, "kind": c.kind} for c in self.columns],
            "rows": self.records(),
            "notes": list(self.notes),
        }


def _plain(v: Any) -> Any:
    """JSON-able scalar: numpy scalars to Python, NaN to None."""
    if v is None:
        return None
    if hasattr(v, "item") and not isinstance(v, str | bytes):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _missing(v: Any) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v))


def fmt_value(v: Any, kind: str = "value", digits: int | None = None) -> str:
    """Text for one cell: ``digits`` significant digits of a value, decimals of a percentage."""
    v = _plain(v)
    if _missing(v):
        return "-"
    if kind == "text":
        return str(v)
    if kind == "bool":
        return "yes" if v else "no"
    if kind == "int":
        return str(int(v))
    if kind == "pct":
        d = DIGITS["pct"] if digits is None else digits
        s = f"{float(v) + 0.0:.{d}f}"
        return s[1:] if s.startswith("-") and float(s) == 0 else s
    if isinstance(v, str):
        return v
    x = float(v)
    if x == 0:
        return "0"
    return f"{x:.{DIGITS['value'] if digits is None else digits}g}"


def _text_rows(table: Table) -> list[list[str]]:
    digits = [c.digits if c.digits is not None else table.digits.get(c.kind) for c in table.columns]
    return [
        [fmt_value(v, c.kind, d) for v, c, d in zip(r, table.columns, digits, strict=True)]
        for r in table.rows
    ]


def render_plain(table: Table) -> str:
    cells = _text_rows(table)
    head = table.names
    widths = [max([len(h)] + [len(r[i]) for r in cells]) for i, h in enumerate(head)]
    right = [c.kind != "text" for c in table.columns]

    def line(vals: list[str]) -> str:
        return "  ".join(
            (v.rjust(w) if r else v.ljust(w)) for v, w, r in zip(vals, widths, right, strict=True)
        ).rstrip()

    out = [table.title, "=" * len(table.title), line(head), line(["-" * w for w in widths])]
    out += [line(r) for r in cells]
    out += [f"note: {n}" for n in table.notes]
    return "\n".join(out) + "\n"


def _md_escape(s: str) -> str:
    return s.replace("|", "\\|")


def render_markdown(table: Table) -> str:
    cells = _text_rows(table)
    align = ["---:" if c.kind != "text" else ":---" for c in table.columns]
    out = [f"**{_md_escape(table.title)}**", ""]
    out.append("| " + " | ".join(_md_escape(h) for h in table.names) + " |")
    out.append("| " + " | ".join(align) + " |")
    out += ["| " + " | ".join(_md_escape(v) for v in r) + " |" for r in cells]
    if table.notes:
        out.append("")
        out += [f"- {_md_escape(n)}" for n in table.notes]
    return "\n".join(out) + "\n"


def markdown_body(table: Table) -> str:
    """A table's Markdown without its bold title line (a report's section heading carries it)."""
    return render_markdown(table).split("\n", 2)[2]


def section(title: str, intro: str, table: Table | str, *after: str) -> list[str]:
    """The lines of a report's section: ``## title``, the ``intro`` paragraph (none when empty), the
    table without its title (a string stands as it is) and the lines ``after`` it."""
    body = markdown_body(table) if isinstance(table, Table) else table
    return [f"## {title}", "", *([intro, ""] if intro else []), body, *after]


def check_report_file(out: str | Path) -> Path:
    """A report's output file, in a directory that exists."""
    from suspbench.errors import ResultsError

    out = Path(out)
    if not out.parent.is_dir():
        raise ResultsError("--out", str(out), "a file in an existing directory")
    return out


def relative_link(target: Path, out: Path) -> str:
    """``target`` as the report ``out`` links it: relative to its folder, with forward slashes."""
    import os

    return os.path.relpath(target, out.parent).replace(os.sep, "/")


def write_report(out: str | Path, text: str) -> Path:
    """Write a report's text to ``out`` (:func:`check_report_file`)."""
    from suspbench.errors import ResultsError

    out = check_report_file(out)
    try:
        out.write_text(text, encoding="utf-8")
    except OSError as err:
        raise ResultsError("--out", str(out), f"a writable file ({err.strerror})") from None
    return out


_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
}


def latex_escape(s: str) -> str:
    return "".join(_LATEX_SPECIAL.get(ch, ch) for ch in s)


def render_latex(table: Table) -> str:
    cells = _text_rows(table)
    spec = "".join("r" if c.kind != "text" else "l" for c in table.columns)
    out = [
        "\\begin{table}[htbp]",
        "\\centering",
        f"\\caption{{{latex_escape(table.title)}}}",
        f"\\begin{{tabular}}{{{spec}}}",
        "\\toprule",
        " & ".join(latex_escape(h) for h in table.names) + " \\\\",
        "\\midrule",
    ]
    out += [" & ".join(latex_escape(v) for v in r) + " \\\\" for r in cells]
    out += ["\\bottomrule", "\\end{tabular}"]
    if table.notes:
        out.append("\\par\\footnotesize " + "; ".join(latex_escape(n) for n in table.notes))
    out.append("\\end{table}")
    return "\n".join(out) + "\n"


def render_csv(table: Table) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(table.names)
    for r in table.rows:
        w.writerow(["" if _missing(_plain(v)) else _plain(v) for v in r])
    return buf.getvalue()


def render_rich(tables: list[Table]) -> None:
    """Print rich tables to the terminal."""
    from rich.console import Console
    from rich.table import Table as RichTable

    console = Console()
    for t in tables:
        rt = RichTable(title=t.title, caption="\n".join(t.notes) or None, caption_justify="left")
        for c in t.columns:
            rt.add_column(c.name, justify="left" if c.kind == "text" else "right", overflow="fold")
        for r in _text_rows(t):
            rt.add_row(*r)
        console.print(rt)


def render(tables: Table | list[Table], fmt: str = "table") -> str:
    """Render one or more tables as text in ``fmt`` (``table`` is plain text here; see :func:`emit`)."""
    ts = [tables] if isinstance(tables, Table) else list(tables)
    if fmt == "json":
        payload: Any = ts[0].to_dict() if len(ts) == 1 else [t.to_dict() for t in ts]
        return json.dumps(payload, indent=2) + "\n"
    fn = {
        "table": render_plain,
        "markdown": render_markdown,
        "csv": render_csv,
        "latex": render_latex,
    }.get(fmt)
    if fn is None:
        raise ValueError(f"unknown format {fmt!r}")
    return "\n".join(fn(t) for t in ts)


def emit(tables: Table | list[Table], fmt: str = "table") -> None:
    """Print tables to stdout: rich tables on a terminal for ``fmt='table'``, plain text when piped."""
    import sys

    import typer

    ts = [tables] if isinstance(tables, Table) else list(tables)
    if fmt == "table" and sys.stdout.isatty():
        render_rich(ts)
        return
    typer.echo(render(ts, fmt), nl=False)

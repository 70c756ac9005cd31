"""Every command of the user documentation runs: the README and docs/*.md cannot drift from the CLI.

Each ``suspbench ...`` line of a ``sh`` (or ``bash``) block of README.md and docs/*.md runs as written, in
a scratch directory holding the repository's configs, package data, examples, a copy of the committed
results and two files that stand for the user's own (``measured.csv``, ``points.csv``). Documented
reductions keep the suite fast and on one core:

* ``optimise`` runs each job once, 2 iterations of 4 particles (DE: 1 generation of 2; multistart: 8
  points, 1 local search), ``--quiet``, on ``--workers 1`` (results are the same with any number of
  workers). For a study (a config with ``routes:``) the same budgets are appended to every route's
  ``set`` and every round's overrides, in a copy of the config with the same ``name``; the shipped file
  is what every other command reads. A run whose folder is one of the committed results copied into the
  scratch directory writes to ``results/<name>-small`` instead, so that the commands after it read the
  committed results as a user's checkout has them.
* A study too large to run even so (:data:`PLANNED_ONLY`: ``configs/search.yaml``, 1,444 first-pass
  jobs, whose DE route's ``zip`` sets its own budgets per cell; ``configs/bound.yaml``, whose 84
  first-pass jobs each run the nested ladder's local searches, which no budget key reduces;
  ``configs/pareto.yaml``, 72 fronts whose NSGA-II populations and nested points no budget key reduces)
  is checked
  with ``suspbench plan`` instead of ``optimise``: every route's job matrix is expanded and validated,
  and its stages listed.
* ``bench`` measures only its PSO part; a virtual road test runs 20 tests on one worker instead of the
  documented count; a command that needs a Dask scheduler on another machine is only checked for its
  flags (``--help``).

``make`` lines are checked with ``make -n`` (the target exists and expands). Reports read
``results/search`` and the bound folders: when those are being regenerated (incomplete in the working
tree), the report commands fail for that reason alone.
"""

from __future__ import annotations

import json
import re
import shlex
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from suspbench.cli import app
from tests.report_fixtures import BOUND_RESULTS

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
#: the pages the README must link, one concern each
PAGES = (
    "evaluators",
    "optimiser",
    "search",
    "bound",
    "pareto",
    "roadtest",
    "measured",
    "config",
    "results",
    "benchmarks",
)
SOURCES = [README, *sorted(DOCS.glob("*.md"))]

#: the reduced budgets, as dotted overrides (``--set`` on the command line, appended to a study's routes)
SMALL_SET = {
    "optimise.pso.iterations": 2,
    "optimise.pso.particles": 4,
    "optimise.restarts": 1,
    "optimise.de.maxiter": 1,
    "optimise.de.popsize": 2,
    "optimise.multistart.samples": 8,
    "optimise.multistart.starts": 1,
}
SMALL = [a for k, v in SMALL_SET.items() for a in ("-s", f"{k}={v}")]
#: the committed results folders copied into the scratch directory
COPIED_RESULTS = ("paper", "search", "pareto", *BOUND_RESULTS)
#: studies checked by `suspbench plan` instead of run (see the module docstring)
PLANNED_ONLY = {"configs/search.yaml", "configs/bound.yaml", "configs/pareto.yaml"}
_PLANNED_OK: set[str] = set()  # PLANNED_ONLY configs whose `plan` has passed in this test process


def doc_commands(paths=SOURCES, langs=("sh", "bash")) -> list[str]:
    """The command lines of the ``langs`` blocks of ``paths``, in order (comments dropped)."""
    out = []
    for path in paths:
        text = path.read_text(encoding="utf-8")
        for lang in langs:
            for block in re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S):
                for line in block.splitlines():
                    line = line.strip()
                    if not line or line.startswith("#"):
                        continue
                    out.append(re.split(r"\s+#\s", line, maxsplit=1)[0].strip())
    return out


def readme_commands(lang: str = "sh") -> list[str]:
    """The command lines of the README's ``lang`` blocks."""
    return doc_commands([README], (lang,))


COMMANDS = list(dict.fromkeys(doc_commands()))  # each distinct command once, in the pages' order


def test_the_documentation_has_commands():
    readme = readme_commands()
    assert sum(c.startswith("suspbench ") for c in readme) >= 15
    assert any(c.startswith("make ") for c in readme)
    assert sum(c.startswith("suspbench ") for c in COMMANDS) >= 40
    # every line of a shell block is something this file runs
    assert all(c.startswith(("suspbench ", "make ")) for c in COMMANDS), [
        c for c in COMMANDS if not c.startswith(("suspbench ", "make "))
    ]


def test_the_readme_links_every_page_and_stays_short():
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 300
    for page in PAGES:
        assert (DOCS / f"{page}.md").is_file(), page
        assert f"(docs/{page}.md" in text, page
    assert "(configs/README.md)" in text and (ROOT / "configs" / "README.md").is_file()


def test_every_shipped_config_has_its_line():
    text = (ROOT / "configs" / "README.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"^\| `([^`]+\.yaml)` \|", text, flags=re.M))
    assert listed == {p.name for p in (ROOT / "configs").glob("*.yaml")}


def test_the_user_documentation_speaks_of_the_tool_not_its_development():
    history = r"\bissue \d+|Known defects|defect \(\d\)|earlier session|paper_de|search_de\b"
    pattern = re.compile(history, re.I)
    for path in [*SOURCES, ROOT / "configs" / "README.md"]:
        hits = pattern.findall(path.read_text(encoding="utf-8"))
        assert not hits, (path.name, hits)


def test_the_code_and_its_tests_speak_of_the_code_not_its_development():
    """Docstrings, comments and test reasons of src/ and tests/ name no issue of the tracker."""
    pattern = re.compile(r"\bissues? #?\d+", re.I)
    for path in sorted([*(ROOT / "src").rglob("*.py"), *(ROOT / "tests").rglob("*.py")]):
        hits = pattern.findall(path.read_text(encoding="utf-8"))
        assert not hits, (str(path.relative_to(ROOT)), hits)


def test_the_config_examples_are_valid_configs():
    """Each ``yaml`` block of the pages is a valid config: alone when it has a ``name``, else as the
    top-level sections it shows put into configs/bridge_a.yaml."""
    from suspbench.config.loader import loads_config

    base = yaml.safe_load((ROOT / "configs" / "bridge_a.yaml").read_text(encoding="utf-8"))
    blocks = [
        (path.name, block)
        for path in SOURCES
        for block in re.findall(r"```yaml\n(.*?)```", path.read_text(encoding="utf-8"), flags=re.S)
    ]
    assert len(blocks) >= 5
    for where, block in blocks:
        data = yaml.safe_load(block)
        text = block if "name" in data else yaml.safe_dump({**base, **data}, sort_keys=False)
        try:
            loads_config(text, [])
        except Exception as err:  # the page and the block, not only the error
            pytest.fail(f"{where}: {err}\n{block}")


def test_the_results_page_holds_the_schema():
    from suspbench.runner.store import schema_markdown

    assert schema_markdown().strip() in (DOCS / "results.md").read_text(encoding="utf-8")


def _small_study(config: Path, dest: Path) -> Path | None:
    """A copy of a study config with :data:`SMALL_SET` appended to every route's overrides, else None."""
    raw = yaml.safe_load(config.read_text(encoding="utf-8"))
    if not isinstance(raw, dict) or not raw.get("routes"):
        return None
    raw.setdefault("name", config.stem)
    routes = raw["routes"]
    others = [*routes.get("checks", []), *([routes["referee"]] if routes.get("referee") else [])]
    for route in others:
        route["set"] = {**(route.get("set") or {}), **SMALL_SET}
    for route in [routes["primary"], *others]:
        route["rounds"] = [{**r, **SMALL_SET} for r in route.get("rounds") or []]
    dest.mkdir(parents=True, exist_ok=True)
    out = dest / config.name
    out.write_text(yaml.safe_dump(raw, sort_keys=False, allow_unicode=True), encoding="utf-8")
    return out


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    d = tmp_path_factory.mktemp("readme")
    for sub in ("configs", "examples"):
        if (ROOT / sub).is_dir():
            shutil.copytree(ROOT / sub, d / sub)
    (d / "src").mkdir()
    (d / "src" / "suspbench").symlink_to(ROOT / "src" / "suspbench")
    for name in COPIED_RESULTS:
        if (ROOT / "results" / name).is_dir():
            shutil.copytree(
                ROOT / "results" / name, d / "results" / name, ignore=shutil.ignore_patterns("parts")
            )
    # measured.csv stands for the user's file: a 10 s, 200 Hz signal with a column acc_z
    t = np.arange(0, 10, 0.005)
    rows = "\n".join(f"{x:.3f},{np.sin(2 * np.pi * 1.3 * x):.6f}" for x in t)
    (d / "measured.csv").write_text("time,acc_z\n" + rows + "\n")
    # points.csv stands for the user's parameter sets: Table 2 of bridge (a), in units and in SI
    (d / "points.csv").write_text(
        "C1,L1,R1,R2,R3\n8 mF,18.8 mH,2908 ohm,2984 ohm,2992 ohm\n0.004,0.01,1000,2000,3000\n"
    )
    return d


def _run(args: list[str], cwd: Path):
    import os

    old = os.getcwd()
    os.chdir(cwd)
    try:
        return CliRunner().invoke(app, args)
    finally:
        os.chdir(old)


def _one_worker(args: list[str]) -> list[str]:
    for flag in ("--workers", "-w"):
        if flag in args:
            args[args.index(flag) + 1] = "1"
            return args
    return [*args, "--workers", "1"]


def _reduced(args: list[str], scratch: Path) -> list[str]:
    """``args`` with the module docstring's reductions."""
    if "--scheduler" in args:  # a cluster on another machine: the flags must exist
        return [args[0], "--help"]
    if args[:1] == ["optimise"]:
        config = args[1]
        if config in PLANNED_ONLY:
            return ["plan", config, "--no-measure", "--workers", "1"]
        small = _small_study(scratch / config, scratch / ".small")
        if small is not None:
            args = [args[0], str(small.relative_to(scratch)), *args[2:]]
        name = (yaml.safe_load((scratch / config).read_text(encoding="utf-8")) or {}).get("name")
        name = name or Path(config).stem
        if name in COPIED_RESULTS and "--out" not in args and "-o" not in args:
            args = [*args, "--out", f"results/{name}-small"]  # the committed copy stays what others read
        return [*_one_worker(args), *SMALL, "--quiet"]
    if args[:1] == ["bench"]:
        return [*args, "--only", "pso"]
    if args[:1] == ["roadtest"]:
        if "--runs" in args:
            args[args.index("--runs") + 1] = "20"
        return _one_worker(args)
    return args


@pytest.mark.slow
@pytest.mark.parametrize("command", [c for c in COMMANDS if c.startswith("suspbench ")])
def test_doc_command_runs(command, scratch):
    args = shlex.split(command)[1:]
    redirect = None
    if ">" in args:
        i = args.index(">")
        args, redirect = args[:i], args[i + 1]
    args = _reduced(args, scratch)
    planned = args[:1] == ["plan"] and args[1] in PLANNED_ONLY
    if planned and args[1] in _PLANNED_OK:  # the same expansion and validation passed already
        return
    res = _run(args, scratch)
    assert res.exit_code == 0, f"{command}\n(ran: {shlex.join(args)})\n{res.output}"
    if planned:
        assert "first pass" in res.output or "anchors" in res.output  # a study's first stage
        _PLANNED_OK.add(args[1])
    if redirect:
        (scratch / redirect).write_text(res.stdout)
        assert (scratch / redirect).stat().st_size > 0
    if "--out" in args and "--help" not in args and args[0] in ("plot", "report"):
        assert (scratch / args[args.index("--out") + 1]).stat().st_size > 0


@pytest.mark.parametrize("command", [c for c in COMMANDS if c.startswith("make ")])
def test_doc_make_target_exists(command):
    target = shlex.split(command)[1]
    res = subprocess.run(["make", "-n", target], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def test_readme_commands_are_not_run_silently_wrong(scratch):
    """The config page's calibrate command with the shipped CSV gives the same fit as --reference paper."""
    a = _run(["calibrate", "configs/paper.yaml", "--reference", "paper", "--json"], scratch)
    b = _run(
        ["calibrate", "configs/paper.yaml", "--reference", "src/suspbench/data/paper_tables.csv", "--json"],
        scratch,
    )
    assert a.exit_code == 0 and b.exit_code == 0, a.output + b.output

    fa, fb = json.loads(a.stdout), json.loads(b.stdout)
    assert fa["scale"] == pytest.approx(fb["scale"]) and fa["coherence"] == pytest.approx(fb["coherence"])


def _make_recipe(target: str) -> list[str]:
    """The ``suspbench`` lines of a Makefile target's recipe, as a user types them."""
    lines = (ROOT / "Makefile").read_text(encoding="utf-8").splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(f"{target}:"))
    out = []
    for line in lines[start + 1 :]:
        if not line.startswith("\t"):
            break
        cmd = re.split(r"\s+#\s", line.strip(), maxsplit=1)[0]
        if cmd.startswith("$(BIN)/suspbench "):
            out.append(cmd.replace("$(BIN)/", ""))
    return out


@pytest.mark.parametrize("kind", ["search", "reproduction"])
def test_readme_report_commands_are_the_makefiles(kind):
    """The documentation's ``report search`` / ``report reproduction`` lines are the Makefile's, so a user
    who copies them writes the committed SEARCH.md / REPRODUCTION.md."""
    make = (ROOT / "Makefile").read_text(encoding="utf-8")
    ours = [c for c in COMMANDS if c.startswith(f"suspbench report {kind} ")]
    theirs = [
        line.strip().replace("$(BIN)/", "")
        for line in make.splitlines()
        if line.strip().startswith(f"$(BIN)/suspbench report {kind} ")
    ]
    assert ours and theirs
    assert set(ours) == set(theirs)
    assert all(len(c) < 80 for c in theirs)  # one folder, no flag lists: the report finds the rest


@pytest.mark.parametrize("target", ["reproduce", "search"])
def test_the_documented_study_commands_are_the_makefiles(target):
    """What the README and docs/search.md say `make reproduce` / `make search` run is what they run."""
    recipe = _make_recipe(target)
    assert len(recipe) == 2
    assert set(recipe) <= set(COMMANDS)
    assert set(_make_recipe("reproduce")) <= set(readme_commands())

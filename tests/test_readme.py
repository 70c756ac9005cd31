"""Every command of the README runs (issue 14 item 14): the README cannot drift from the CLI.

Each ``suspbench ...`` line of a ``sh`` block runs as written, in a scratch directory holding the repository's
configs, package data, examples and a copy of the committed results, with four documented reductions so
the suite stays fast: optimisations run once, 2 iterations of 4 particles (DE: 1 generation of 2), ``bench``
measures only its PSO part, a virtual road test runs 20 tests instead of the README's count, and a
command that needs a Dask scheduler on another machine is only checked for its flags (``--help``).
``make`` lines are checked with ``make -n`` (the target exists and expands).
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
from typer.testing import CliRunner

from suspbench.cli import app
from tests.report_fixtures import BOUND_RESULTS

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
SMALL = ["-s", "optimise.pso.iterations=2", "-s", "optimise.pso.particles=4", "-s", "optimise.restarts=1"]
SMALL += ["-s", "optimise.de.maxiter=1", "-s", "optimise.de.popsize=2"]


def readme_commands(lang: str = "sh") -> list[str]:
    """The command lines of the README's ``lang`` blocks (comments dropped, continuation lines joined)."""
    text = README.read_text(encoding="utf-8")
    out = []
    for block in re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S):
        for line in block.splitlines():
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            cmd = re.split(r"\s+#\s", line, maxsplit=1)[0].strip()
            out.append(cmd)
    return out


COMMANDS = readme_commands()


def test_the_readme_has_commands():
    assert sum(c.startswith("suspbench ") for c in COMMANDS) >= 15
    assert any(c.startswith("make ") for c in COMMANDS)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    d = tmp_path_factory.mktemp("readme")
    for sub in ("configs", "examples"):
        if (ROOT / sub).is_dir():
            shutil.copytree(ROOT / sub, d / sub)
    (d / "src").mkdir()
    (d / "src" / "suspbench").symlink_to(ROOT / "src" / "suspbench")
    for name in (
        "paper",
        "paper_de",
        "search",
        "search_de",
        "search_recheck",
        "search_de_recheck",
        "search_recheck2",
        "search_de_recheck2",
        "search_multistart",
        "search_multistart2",
        *BOUND_RESULTS,
    ):
        if (ROOT / "results" / name).is_dir():
            shutil.copytree(
                ROOT / "results" / name, d / "results" / name, ignore=shutil.ignore_patterns("parts")
            )
    # the README's measured.csv stands for the user's file: a 10 s, 200 Hz signal with a column acc_z
    t = np.arange(0, 10, 0.005)
    rows = "\n".join(f"{x:.3f},{np.sin(2 * np.pi * 1.3 * x):.6f}" for x in t)
    (d / "measured.csv").write_text("time,acc_z\n" + rows + "\n")
    return d


def _run(args: list[str], cwd: Path):
    import os

    old = os.getcwd()
    os.chdir(cwd)
    try:
        return CliRunner().invoke(app, args)
    finally:
        os.chdir(old)


@pytest.mark.slow
@pytest.mark.parametrize("command", [c for c in COMMANDS if c.startswith("suspbench ")])
def test_readme_command_runs(command, scratch):
    args = shlex.split(command)[1:]
    redirect = None
    if ">" in args:
        i = args.index(">")
        args, redirect = args[:i], args[i + 1]
    if "--scheduler" in args:  # a cluster on another machine: the flags must exist
        args = [args[0], "--help"]
    elif args[:1] == ["optimise"]:
        args += [*SMALL, "--quiet"]
    elif args[:1] == ["bench"]:
        args += ["--only", "pso"]
    elif args[:1] == ["roadtest"] and "--runs" in args:
        args[args.index("--runs") + 1] = "20"
    res = _run(args, scratch)
    assert res.exit_code == 0, f"{command}\n{res.output}"
    if redirect:
        (scratch / redirect).write_text(res.stdout)
        assert (scratch / redirect).stat().st_size > 0
    if "--out" in args and "--help" not in args and args[0] in ("plot", "report"):
        assert (scratch / args[args.index("--out") + 1]).stat().st_size > 0


@pytest.mark.parametrize("command", [c for c in COMMANDS if c.startswith("make ")])
def test_readme_make_target_exists(command):
    target = shlex.split(command)[1]
    res = subprocess.run(["make", "-n", target], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def test_readme_commands_are_not_run_silently_wrong(scratch):
    """The quick tour's calibrate command with the shipped CSV gives the same fit as --reference paper."""
    a = _run(["calibrate", "configs/paper.yaml", "--reference", "paper", "--json"], scratch)
    b = _run(
        ["calibrate", "configs/paper.yaml", "--reference", "src/suspbench/data/paper_tables.csv", "--json"],
        scratch,
    )
    assert a.exit_code == 0 and b.exit_code == 0, a.output + b.output

    fa, fb = json.loads(a.stdout), json.loads(b.stdout)
    assert fa["scale"] == pytest.approx(fb["scale"]) and fa["coherence"] == pytest.approx(fb["coherence"])


@pytest.mark.parametrize("kind", ["search", "reproduction"])
def test_readme_report_commands_are_the_makefiles(kind):
    """The README's ``report search`` / ``report reproduction`` lines are the Makefile's, so a user who
    copies them writes the committed SEARCH.md / REPRODUCTION.md (every bound folder included)."""
    make = (ROOT / "Makefile").read_text(encoding="utf-8")
    shown = COMMANDS + readme_commands("bash")
    ours = [c for c in shown if c.startswith(f"suspbench report {kind} ")]
    theirs = [
        line.strip().replace("$(BIN)/", "")
        for line in make.splitlines()
        if line.strip().startswith(f"$(BIN)/suspbench report {kind} ")
    ]
    assert ours and theirs
    assert set(ours) == set(theirs)
    assert all(f"results/{d}" in theirs[0] for d in BOUND_RESULTS)

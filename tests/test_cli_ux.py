"""What a new user hits: bad output places, lost work, cost, progress, labels, help, warnings."""

from __future__ import annotations

import math
import os
import re
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from suspbench.cli import app

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
RESULTS = ROOT / "results" / "paper"
runner = CliRunner()


@pytest.fixture
def readonly(tmp_path):
    """A directory nobody may write in: chmod 555, or (root ignores modes) a directory of sysfs."""
    if os.geteuid() == 0:
        d = Path("/sys/kernel")
        if not d.is_dir():  # pragma: no cover - a system without sysfs
            pytest.skip("running as root without a read-only directory to test with")
        yield d
        return
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o555)
    yield d
    d.chmod(0o755)


def one_line_error(res, *needles: str) -> str:
    assert res.exit_code == 2, res.output
    err = res.stderr.strip()
    assert err.startswith("error: ") and "\n" not in err and "Traceback" not in res.output, res.output
    for n in needles:
        assert n in err, err
    return err


@pytest.mark.parametrize("sub", ["", "new/results"])
def test_optimise_into_unwritable_directory_fails_before_computing(readonly, sub):
    out = readonly / sub if sub else readonly
    t0 = time.perf_counter()
    res = runner.invoke(app, ["optimise", str(CONFIGS / "paper.yaml"), "--out", str(out), "--force", "-q"])
    one_line_error(res, str(out), "not writable")
    assert time.perf_counter() - t0 < 20  # no PSO ran (the six jobs take a minute)


def test_plot_and_report_into_unwritable_place(readonly):
    pytest.importorskip("matplotlib")
    res = runner.invoke(
        app, ["plot", str(RESULTS), "--kind", "convergence", "--out", str(readonly / "c.png")]
    )
    one_line_error(res, "--out", "not writable")
    res = runner.invoke(app, ["report", "reproduction", str(RESULTS), "--out", str(readonly / "R.md")])
    one_line_error(res, "--out", "not writable")
    res = runner.invoke(app, ["report", "reproduction", str(RESULTS), "--out", str(RESULTS)])
    one_line_error(res, "--out", "not a directory")


def test_rerun_keeps_the_record_of_the_real_run(tmp_path):
    import json

    from suspbench.runner import run_jobs
    from tests import runner_fake_jobs as fake

    jobs = [fake.make_job(i) for i in range(3)]
    run_jobs(jobs, tmp_path, fn="tests.runner_fake_jobs:deterministic_job", workers=2, quiet=True)
    first = json.loads((tmp_path / "run.json").read_text())
    assert (first["done"], first["skipped"]) == (3, 0)
    run_jobs(
        jobs, tmp_path, fn="tests.runner_fake_jobs:deterministic_job", workers=1, quiet=True
    )  # all skipped
    assert json.loads((tmp_path / "run.json").read_text()) == first
    history = [json.loads(line) for line in (tmp_path / "runs.jsonl").read_text().splitlines()]
    assert [(h["done"], h["skipped"], h["workers"]) for h in history] == [(3, 0, 2), (0, 3, 1)]
    assert history[0] == first


def test_plan_shows_the_cost_and_warns_on_a_huge_budget(tmp_path):
    from suspbench.config.loader import load_config

    big = ["-s", "optimise.pso.particles=1000000", "-s", "optimise.pso.iterations=1000000"]
    res = runner.invoke(
        app, ["plan", str(CONFIGS / "bridge_a.yaml"), "--out", str(tmp_path / "r"), "--no-measure", *big]
    )
    assert res.exit_code == 0, res.output
    assert "1 job(s), 0 already done, 1 to run" in res.stdout
    runs = load_config(str(CONFIGS / "bridge_a.yaml")).optimise.restarts
    assert f"at most {runs * 1_000_000 * 1_000_001:,} objective evaluations" in res.stdout
    assert "warning: 1,000,000 points are evaluated at once" in res.stdout
    res = runner.invoke(app, ["plan", str(CONFIGS / "paper.yaml"), "--out", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    # a study: its first pass is PSO (40 x 100 per run) and DE (2 runs of 30 x 5 per generation, 301)
    first = runs * 6 * 40 * 101 + 6 * 2 * 30 * 5 * 301
    (row,) = [line for line in res.stdout.splitlines() if "first pass" in line]
    assert row.split()[:6] == ["0", "first", "pass", "de,", "pso", "12"] and f"{first:,}" in row
    assert "decided stages: ~" in res.stdout
    assert "warning" not in res.stdout
    # a new folder has no wall times: the plan says that its time is the whole budget at probed rates
    probed = "time: every job's whole budget (high where jobs stop early), at the rates of short probes"
    assert probed in res.stdout


def test_plan_counts_done_jobs_and_their_rate(tmp_path):
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand
    from suspbench.plan import plan_cost
    from suspbench.runner import run_jobs

    small = ["optimise.pso.iterations=2", "optimise.pso.particles=4", "optimise.restarts=2"]
    cfg = load_config(str(CONFIGS / "paper.yaml"), small)
    jobs = expand(cfg)
    run_jobs(jobs[:2], tmp_path, workers=1, quiet=True)
    cost = plan_cost(jobs, tmp_path, workers=2)
    assert (cost.jobs, cost.done, cost.todo) == (6, 2, 4)
    assert cost.evaluations == 4 * 2 * 4 * 3 and cost.batch == 4
    assert cost.rate_source.startswith("earlier jobs") and cost.rate_per_s > 0
    # the time comes from the done jobs' seconds per budgeted evaluation: each used its whole swarm
    # budget (2 x 4 x 3) and its polish on top
    assert cost.seconds_per_budget > 0 and cost.budget_used > 1
    assert cost.seconds == pytest.approx(cost.evaluations * cost.seconds_per_budget / 2)
    assert f"which used {100 * cost.budget_used:.0f} % of their budgets" in cost.lines()[1]


def test_plan_times_the_budget_by_what_done_jobs_used_of_theirs(tmp_path):
    """Known answer: three done jobs of one config (budget B evaluations each) took 10, 20 and 60 s and
    used 25, 50 and 100 % of B. The time of the jobs still to run is their budget times the done jobs'
    seconds per budgeted evaluation (90 s / 3 B), not their budget over the objective's rate."""
    import json

    import pandas as pd

    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand
    from suspbench.optimise.cost import job_evaluations
    from suspbench.plan import budget_rates, plan_cost

    jobs = expand(load_config(str(CONFIGS / "paper.yaml")))
    budget = job_evaluations(jobs[0].config)[0]
    cfg = json.dumps(jobs[0].config.model_dump(mode="json"))
    pd.DataFrame(
        {
            "job_id": ["a", "b", "c"],
            "status": ["done"] * 3,
            "evaluations": [budget // 4, budget // 2, budget],
            "wall_s": [10.0, 20.0, 60.0],
            "config_json": [cfg] * 3,
        }
    ).to_parquet(tmp_path / "jobs.parquet")
    per_s, used = budget_rates(tmp_path)
    assert per_s == pytest.approx(30.0 / budget) and used == pytest.approx(1.75 / 3, rel=1e-3)
    cost = plan_cost(jobs, tmp_path, workers=2, measure=False)
    assert cost.todo == len(jobs) and cost.evaluations == sum(job_evaluations(j.config)[0] for j in jobs)
    assert cost.seconds == pytest.approx(cost.evaluations * 30.0 / budget / 2)
    # the objective's rate alone (evaluations / wall: the median job ran at budget / 40 per second) would
    # have given 4/3 of that
    assert cost.evaluations / cost.rate_per_s / 2 == pytest.approx(4 / 3 * cost.seconds)


def test_the_probe_counts_the_evaluations_of_a_profiled_candidate_as_the_budget_does():
    """Known answer: on a clock that advances 1 s per reading, two PSO steps of n candidates are timed
    at n evaluations per second, and n x 31 when every candidate runs the profile's inner search of
    31 evaluations (the unit in which job_evaluations counts the job's budget)."""
    import itertools

    from suspbench.config.loader import load_config
    from suspbench.optimise.cost import job_evaluations, per_candidate
    from suspbench.optimise.profile import DEFAULT_COST
    from suspbench.plan import probe_rate

    base = ["optimise.bounds.c=[0.1 kN*s/m, 10 kN*s/m]", "optimise.pso.particles=6", "optimise.restarts=1"]
    plain = load_config(str(CONFIGS / "bridge_a.yaml"), base)
    profiled = load_config(str(CONFIGS / "bridge_a.yaml"), [*base, "optimise.profile=c"])
    assert per_candidate(profiled.optimise) == DEFAULT_COST == 31 and per_candidate(plain.optimise) == 1
    assert job_evaluations(profiled)[0] == DEFAULT_COST * job_evaluations(plain)[0]
    for cfg, per in ((plain, 1), (profiled, DEFAULT_COST)):
        ticks = itertools.count()
        assert probe_rate(cfg, 6, clock=lambda t=ticks: float(next(t))) == 6 * per


def test_a_folder_without_wall_times_counts_the_evaluations_its_tables_record(tmp_path, monkeypatch):
    """Known answer: a folder whose jobs.parquet records E_j evaluations for two of four jobs and no wall
    times; every kind of job probed at R evaluations/s. One worker's time is (E_1 + E_2 + the two other
    budgets) / R, and two workers take half of it."""
    import pandas as pd

    from suspbench import plan
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand
    from suspbench.optimise.cost import job_evaluations

    small = ["optimise.pso.iterations=2", "optimise.pso.particles=4", "optimise.restarts=2"]
    jobs = expand(load_config(str(CONFIGS / "paper.yaml"), small))[:4]
    budgets = [job_evaluations(j.config)[0] for j in jobs]
    pd.DataFrame(
        {"job_id": [jobs[0].job_id, jobs[1].job_id], "status": ["done"] * 2, "evaluations": [7, 1000]}
    ).to_parquet(tmp_path / "jobs.parquet")
    monkeypatch.setattr(plan, "probe_rate", lambda cfg, batch, spread=None: 50.0)
    monkeypatch.setattr("suspbench.physics.exact.warm_up", lambda: None)
    cost = plan.plan_cost(jobs, tmp_path, workers=2)
    assert cost.todo == 4 and cost.recorded == 2 and cost.seconds_per_budget is None
    assert cost.work_s == pytest.approx((7 + 1000 + budgets[2] + budgets[3]) / 50.0)
    assert cost.seconds == pytest.approx(cost.work_s / 2)
    assert "2 of 4 jobs counted as the folder's tables record them" in cost.lines()[1]


def test_network_show_json_is_labelled_and_frequencies_checked():
    import json

    res = runner.invoke(app, ["network", "show", "bridge_a", "--json", "--freq", "1"])
    assert res.exit_code == 0, res.output
    z = json.loads(res.stdout)["impedance"]["1"]
    assert set(z) == {"re", "im", "abs", "phase_deg"}
    assert z["abs"] == pytest.approx(abs(complex(z["re"], z["im"])))
    assert z["phase_deg"] == pytest.approx(math.degrees(math.atan2(z["im"], z["re"])))
    for bad in ("-1", "0", "inf"):
        one_line_error(runner.invoke(app, ["network", "show", "bridge_a", "--freq", bad]), "--freq")


def test_help_shows_no_type_for_flags_and_version():
    import suspbench

    res = runner.invoke(app, ["evaluate", "--help"])
    assert res.exit_code == 0
    assert "<bool>" not in res.stdout and "--json" in res.stdout and "PATH=VALUE" in res.stdout
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0 and res.stdout.strip() == (
        f"suspbench {suspbench.__version__} (physics version {suspbench.PHYSICS_VERSION})"
    )
    res = runner.invoke(app, ["calibrate", "--help"])
    assert "-s" in res.stdout and "PATH=VALUE" in res.stdout  # the one --set/-s definition


def test_warning_is_one_clean_line():
    res = runner.invoke(app, ["evaluate", str(CONFIGS / "bridge_a.yaml"), "--json", "-s", "road.model=eq17"])
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("warning: road model 'eq17'"), res.stderr
    assert "UserWarning" not in res.stderr and ".py:" not in res.stderr


def test_small_differences_are_printed():
    from suspbench.report.tables import Column, Table, render

    t = Table("t", [Column("impr. %", "pct"), Column("objective", digits=7)], [[0.05, 4.99792]])
    assert render(t).splitlines()[-1].split() == ["0.05", "4.99792"]
    t.digits["pct"] = 3
    assert render(t).splitlines()[-1].split() == ["0.050", "4.99792"]


def test_network_show_reads_the_yaml_mapping_of_suspension_network(tmp_path):
    """One file serves both: the {netlist, port} mapping of a config's suspension.network."""
    import json

    y = tmp_path / "net.yaml"
    y.write_text(
        "netlist: |\n  R1 p c 2908\n  C1 p q 8m\n  L1 c q 18.8m\n  R2 c n 2984\n  R3 q n 2992\nport: [p, n]\n"
    )
    a = runner.invoke(app, ["network", "show", str(y), "--json"])
    b = runner.invoke(app, ["network", "show", "bridge_a", "--json"])  # the same network, Table 2 values
    assert a.exit_code == 0 and b.exit_code == 0, a.output
    za, zb = json.loads(a.stdout), json.loads(b.stdout)
    assert za["degree"] == zb["degree"] and za["numerator"] == pytest.approx(zb["numerator"])
    y.write_text("netlist: 3\n")
    one_line_error(runner.invoke(app, ["network", "show", str(y)]), "netlist")


def test_optimise_reads_the_finished_parts_once_per_run(tmp_path, monkeypatch):
    """Resuming a big search must not re-read every part file once per job (it did: 1,046 jobs x 1,044
    parts, 17 minutes before the first job of `make search` started)."""
    import suspbench.runner.store as store

    calls = []
    real = store.done_ids

    def counting(out_dir):
        calls.append(out_dir)
        return real(out_dir)

    monkeypatch.setattr(store, "done_ids", counting)
    args = ["optimise", "configs/sweep_roads.yaml", "--out", str(tmp_path), "-q"]
    args += ["--job-fn", "tests.runner_fake_jobs:deterministic_job"]
    for _ in range(2):  # a first run, then a resume with everything done
        calls.clear()
        res = runner.invoke(app, args)
        assert res.exit_code == 0, res.output
        assert len(calls) <= 3, len(calls)  # the CLI's count and the plan's (and the runner's), not per job


def _console(argv, capsys, monkeypatch):
    """The console script as a user runs it (``suspbench ...``): its exit code and stderr."""
    import sys

    from suspbench.cli import main

    monkeypatch.setattr(sys, "argv", ["suspbench", *argv])
    with pytest.raises(SystemExit) as exc:
        main()
    return exc.value.code, capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["optimise", "configs/bridge_a.yaml", "--workers", "0"], "--workers"),
        (["optimise", "configs/bridge_a.yaml", "--workers", "-1"], "--workers"),
        (["roadtest", "configs/bridge_a.yaml", "--runs", "0"], "--runs"),
        (["optimise", "configs/bridge_a.yaml", "--wrokers", "1"], "--wrokers"),
        (["structures", "list", "--elements", "R=8"], "--elements"),
        (["structures", "list", "--max-elements", "9"], "--max-elements"),
        (["compare", "results/paper", "--speed", "33"], "--speed"),
        (["optimise"], "config"),
    ],
)
def test_every_command_line_error_is_one_line_naming_its_flag(argv, flag, capsys, monkeypatch):
    monkeypatch.chdir(CONFIGS.parent)
    code, err = _console(argv, capsys, monkeypatch)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"error: {flag}: "), err


def test_a_misspelt_flag_is_named_with_its_likely_meaning(capsys, monkeypatch):
    monkeypatch.chdir(CONFIGS.parent)
    _, err = _console(["optimise", "configs/bridge_a.yaml", "--wrokers", "1"], capsys, monkeypatch)
    assert "did you mean --workers?" in err


def test_a_long_estimate_names_the_budget_keys_of_its_optimiser_and_its_range():
    from suspbench.plan import Cost

    c = Cost(1, 0, 10**8, 64, 1000.0, "measured now", 1, (500.0, 2000.0), ("multistart",))
    (warn,) = c.warnings()
    assert "optimise.multistart.samples/starts" in warn and "pso" not in warn
    assert "(13.9 h to 2.3 days over the rates measured)" in c.lines()[1]
    assert "optimise.pso.iterations" in Cost(1, 0, 10**8, 64, 1000.0, "x", 1).warnings()[0]


def _on_a_terminal(argv: list[str], cwd) -> str:
    """Run the console script on a pseudo-terminal (120 columns) and return all it drew."""
    import fcntl
    import os
    import pty
    import select
    import struct
    import subprocess
    import sys
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    exe = Path(sys.executable).with_name("suspbench")
    proc = subprocess.Popen([str(exe), *argv], stdout=slave, stderr=slave, stdin=slave, cwd=cwd)
    os.close(slave)
    out = b""
    while True:
        ready, _, _ = select.select([master], [], [], 120)
        if not ready:
            break
        try:
            chunk = os.read(master, 65536)
        except OSError:
            break
        if not chunk:
            break
        out += chunk
    proc.wait(timeout=120)
    os.close(master)
    return out.decode(errors="replace")


@pytest.mark.parametrize(
    "argv",
    [
        # one job: a bar over the optimiser's iterations
        ["-s", "optimise.pso.iterations=200", "-s", "optimise.restarts=2"],
        # several jobs: a bar over the jobs
        [
            "-s",
            "optimise.pso.iterations=60",
            "-s",
            "optimise.restarts=1",
            "-s",
            "optimise.seed=0",
            "--workers",
            "1",
            "-s",
            "optimise.polish=false",
        ],
    ],
    ids=["one job", "a matrix"],
)
def test_a_run_on_a_terminal_shows_progress_with_an_eta(argv, tmp_path):
    cfg = CONFIGS / ("bridge_a.yaml" if "optimise.restarts=2" in argv else "paper.yaml")
    if cfg.name == "paper.yaml":  # the paper's study without its DE route: 6 jobs
        argv = [*argv, "-s", "routes=null"]
    drawn = _on_a_terminal(["optimise", str(cfg), "--out", str(tmp_path / "r"), *argv], tmp_path)
    frames = [f for f in drawn.replace("\r\n", "\n").split("\r") if re.search(r"\[\d\d:\d\d<\d\d:\d\d", f)]
    assert len(frames) >= 3, drawn[-2000:]  # elapsed<remaining: the bar's ETA


def test_the_command_line_keeps_numpy_at_its_avx2_level(tmp_path):
    """The console script pins numpy's SIMD level (``NPY_DISABLE_CPU_FEATURES``) before numpy loads: its
    AVX-512 math differs from AVX2's in the last bit, which an optimiser's path turns into other tables.
    In a fresh process that imports the CLI first, no AVX-512 dispatch target is active, and the
    environment the workers inherit carries the setting; a process that loaded numpy first is left as
    it is (its workers then match it); an explicit setting of the user's wins."""
    import subprocess
    import sys

    probe = (
        "import os, suspbench.cli\n"
        "from numpy._core._multiarray_umath import __cpu_features__ as f\n"
        "avx512 = any(f.get(k) for k in ('X86_V4', 'AVX512_ICL', 'AVX512_SPR'))\n"
        "print(os.environ['NPY_DISABLE_CPU_FEATURES'], '|', avx512)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["X86_V4", "AVX512_ICL", "AVX512_SPR", "|", "False"]
    late = "import numpy, os, suspbench.cli\nprint(os.environ.get('NPY_DISABLE_CPU_FEATURES'))\n"
    out = subprocess.run([sys.executable, "-c", late], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["None"]  # numpy came first: its workers keep its level too
    env["NPY_DISABLE_CPU_FEATURES"] = "AVX512_SPR"
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split()[:2] == ["AVX512_SPR", "|"]

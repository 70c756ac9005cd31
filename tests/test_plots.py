"""suspbench plot: every kind writes a non-empty image, from synthetic results and from a small real run."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from suspbench.cli import app
from suspbench.errors import UserError
from suspbench.report import plots
from tests.report_fixtures import _job, job_result, small_real_run, synthetic_results, write_results

pytest.importorskip("matplotlib")
runner = CliRunner()
MAGIC = {".png": b"\x89PNG", ".pdf": b"%PDF", ".svg": b"<?xml"}


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    return synthetic_results(tmp_path_factory.mktemp("plots"), seeds=(1, 2))


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    return small_real_run(tmp_path_factory.mktemp("plots_real"))


def check_image(path):
    data = path.read_bytes()
    assert len(data) > 1000
    assert data.startswith(MAGIC[path.suffix])


@pytest.mark.parametrize("kind", plots.KINDS)
@pytest.mark.parametrize("ext", [".png", ".svg"])
def test_each_kind_from_synthetic_results(synthetic, tmp_path, kind, ext):
    out = plots.plot(synthetic, kind, out=tmp_path / f"{kind}{ext}")
    check_image(out)


@pytest.mark.parametrize("kind", plots.KINDS)
def test_each_kind_from_a_small_real_run(real, tmp_path, kind):
    out = plots.plot(real, kind, out=tmp_path / f"{kind}.png")
    check_image(out)


def test_networks_filter_and_default_path(synthetic):
    out = plots.plot(synthetic, "impedance", networks=["bridge_a"])
    assert out == synthetic / "impedance.png"
    check_image(out)


def test_svg_is_deterministic(synthetic, tmp_path):
    a = plots.plot(synthetic, "convergence", out=tmp_path / "a.svg").read_bytes()
    b = plots.plot(synthetic, "convergence", out=tmp_path / "b.svg").read_bytes()
    assert a == b


def test_bad_arguments(synthetic, tmp_path):
    with pytest.raises(UserError, match="--kind"):
        plots.plot(synthetic, "bode")
    with pytest.raises(UserError, match="--out"):
        plots.plot(synthetic, "convergence", out=tmp_path / "x.jpg")
    with pytest.raises(UserError, match="--networks"):
        plots.plot(synthetic, "convergence", networks=["bridge_z"])


def test_cli(synthetic, tmp_path):
    out = tmp_path / "c.pdf"
    r = runner.invoke(app, ["plot", str(synthetic), "--kind", "convergence", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert r.stdout.strip() == str(out)
    check_image(out)
    r = runner.invoke(app, ["plot", str(synthetic), "--kind", "nope"])
    assert r.exit_code == 2 and r.stderr.startswith("error: --kind")


def test_impedance_of_a_shorted_port(tmp_path):
    """An optimum that shorts the port (Z = 0, the 'switched off' network) still plots, and says so."""
    r = job_result("bridge_a", 1)
    for p in r["parameters"]:
        if p["element"] in ("R1", "R2"):
            p["value"] = 0.0
    d = write_results(tmp_path / "short", [_job("bridge_a", 1, "short")], [r])
    check_image(plots.plot(d, "impedance", out=tmp_path / "z.png"))


# ------------------------------------------------------------------ what a referee sees (issue 14 item 13)
@pytest.fixture
def figures(monkeypatch):
    """The figures the plots draw, captured before they are saved and closed."""
    drawn = []

    def capture(fig, out, dpi=plots.DPI, legend_below=False):
        drawn.append((fig, dpi))
        return out

    monkeypatch.setattr(plots, "_save", capture)
    return drawn


def legend_texts(fig):
    return [t.get_text() for lg in fig.legends for t in lg.get_texts()]


def test_passive_is_drawn_last_on_top_and_the_legend_is_outside(synthetic, tmp_path, figures):
    for kind in ("frequency", "pulse"):
        plots.plot(synthetic, kind, out=tmp_path / "x.png")
        fig, _ = figures.pop()
        for ax in fig.axes:
            lines = [
                ln
                for ln in ax.get_lines()
                if ln.get_label() == "passive" or not ln.get_label().startswith("_")
            ]
            top = max(lines, key=lambda ln: ln.get_zorder())
            assert top.get_label() == "passive" and top.get_linestyle() != "-"
            assert ax.get_legend() is None  # no legend inside an axes, over the data
        assert "passive" in legend_texts(fig) and len(fig.legends) == 1
        labels = [ax.get_ylabel() for ax in fig.axes]
        assert all("^" not in lab for lab in labels) and any("m/s²" in lab for lab in labels)


def test_coinciding_curves_are_named(tmp_path, figures):
    """A network at the passive plateau lies under the passive curve: the legend says so."""
    r = job_result("bridge_a", 1)
    for p in r["parameters"]:
        p["value"] = 0.0 if p["element"] in ("R1", "R2", "R3") else p["value"]
    d = write_results(tmp_path / "short", [_job("bridge_a", 1, "short")], [r])
    plots.plot(d, "frequency", out=tmp_path / "f.png")
    fig, _ = figures.pop()
    assert any(t.startswith("under the passive curve") and "bridge_a" in t for t in legend_texts(fig))
    plots.plot(d, "impedance", out=tmp_path / "z.png")
    fig, _ = figures.pop()
    shown = " ".join(t.get_text() for ax in fig.axes for t in ax.texts)
    assert "port shorted" in shown and "--case configured" in shown
    plots.plot(d, "impedance", out=tmp_path / "z.png", case="both")
    fig, _ = figures.pop()
    assert [ln.get_label() for ln in fig.axes[0].get_lines()][0] == "bridge_a (config values)"
    assert any("port shorted" in t for t in legend_texts(fig))


def test_convergence_has_no_offset_axis(synthetic, tmp_path, figures):
    plots.plot(synthetic, "convergence", out=tmp_path / "c.png")
    fig, _ = figures.pop()
    ax = fig.axes[0]
    fig.canvas.draw()
    assert ax.yaxis.get_major_formatter().get_offset() == "" and ax.get_yscale() == "symlog"
    assert "f - 4.5" not in ax.get_ylabel() and "minus passive" in ax.get_ylabel()
    assert "passive (f = 5)" in legend_texts(fig)


def test_best_so_far_is_a_running_minimum_and_plateau_round_off_is_zero():
    """The first release recorded the Deb-best point: infeasible 4.9998, then the first feasible 5.0."""
    got = plots.best_so_far(np.array([np.nan, 4.9998 + 2e-4, 4.9999, 5.0, 4.9]))
    assert np.isnan(got[0]) and got[1:].tolist() == [5.0, 4.9999, 4.9999, 4.9]
    d = plots.plateau_clipped(np.array([-8e-12, 3.8e-13, -4.9e-9, -5.1e-9, -2e-3]), 5.0)
    assert d.tolist() == [0.0, 0.0, 0.0, -5.1e-9, -2e-3]  # 1e-9 of f = 5: 5e-9


def _convergence_lines(fig):
    ax = fig.axes[0]
    return ax, [ln for ln in ax.get_lines() if not ln.get_label().startswith(("_", "passive"))]


def test_convergence_of_plateau_optima_is_flat_with_round_limits(synthetic, tmp_path, figures):
    """Optima 5 - 1e-12 ... 8e-12 (the paper's networks) are round-off, drawn as 0, not as progress."""
    import shutil

    import pandas as pd

    d = tmp_path / "plateau"
    shutil.copytree(synthetic, d)
    h = pd.read_parquet(d / "history.parquet")
    h["best_objective"] = 5.0 - 1e-12 * (1 + np.arange(len(h)) % 8)  # 5 - 1e-12 ... 8e-12, rising too
    h.to_parquet(d / "history.parquet")
    plots.plot(d, "convergence", out=tmp_path / "c.png")
    fig, _ = figures.pop()
    ax, lines = _convergence_lines(fig)
    assert lines and all(np.all(np.asarray(ln.get_ydata()) == 0.0) for ln in lines)
    assert ax.get_ylim() == (-1e-4, 1e-4)
    assert "< 5e-09 shown as 0" in ax.get_ylabel()
    assert any("passive plateau" in t.get_text() for t in ax.texts)


def test_convergence_of_real_progress_never_rises_and_has_power_of_ten_limits(synthetic, tmp_path, figures):
    plots.plot(synthetic, "convergence", out=tmp_path / "c.png")
    fig, _ = figures.pop()
    ax, lines = _convergence_lines(fig)
    lowest = min(float(np.nanmin(ln.get_ydata())) for ln in lines)
    assert lowest == pytest.approx(4.61 - 5.0)  # the synthetic best, bridge_a seed 1
    for ln in lines:
        y = np.asarray(ln.get_ydata(), dtype=float)
        assert np.all(np.diff(y[np.isfinite(y)]) <= 0)
    assert ax.get_ylim() == (-1.0, 1.0) and not ax.texts


def test_metrics_condition_case_and_dpi(synthetic, tmp_path, figures):
    plots.plot(synthetic, "frequency", out=tmp_path / "f.png", metrics=["body_acc", "pitch_acc"], dpi=300)
    fig, dpi = figures.pop()
    assert len(fig.axes) == 2 and dpi == 300 and "pitch acceleration" in fig.axes[1].get_ylabel()
    plots.plot(synthetic, "frequency", out=tmp_path / "f.png", condition="random_20mps", case="both")
    fig, _ = figures.pop()
    assert "20 m/s" in fig.axes[0].get_title() and "random_20mps" in fig.axes[0].get_title()
    assert any(t.endswith("(config values)") for t in legend_texts(fig))
    with pytest.raises(UserError, match="--condition"):
        plots.plot(synthetic, "frequency", out=tmp_path / "f.png", condition="nope")
    with pytest.raises(UserError, match="--case"):
        plots.plot(synthetic, "frequency", out=tmp_path / "f.png", case="paper")
    with pytest.raises(UserError, match="--metrics"):
        plots.plot(synthetic, "pulse", out=tmp_path / "f.png", metrics=["speed"])


def test_dpi_sets_the_png_size(synthetic, tmp_path):
    import struct

    def width(p):
        return struct.unpack(">I", p.read_bytes()[16:20])[0]

    a = plots.plot(synthetic, "convergence", out=tmp_path / "a.png", dpi=100)
    b = plots.plot(synthetic, "convergence", out=tmp_path / "b.png", dpi=200)
    assert 1.9 < width(b) / width(a) < 2.1


def test_a_sweep_names_its_speeds_with_units(tmp_path, figures):
    jobs, parts = [], []
    for speed in (10.0, 20.0):
        j = _job("bridge_a", 1, "v")
        j["job_id"] = f"bridge_a-{speed:g}"
        j["swept"] = {"suspension.network": "bridge_a", "road.speed": speed}
        j["config"]["road"] = {**j["config"].get("road", {}), "speed": speed}
        r = job_result("bridge_a", 1)
        r["job"]["job_id"] = j["job_id"]
        jobs.append(j)
        parts.append(r)
    d = write_results(tmp_path / "v", jobs, parts)
    plots.plot(d, "frequency", out=tmp_path / "f.png")
    fig, _ = figures.pop()
    assert "each job's speed (10, 20 m/s)" in fig.axes[0].get_title()
    assert "bridge_a [road.speed=10 m/s]" in legend_texts(fig)


def test_a_legend_of_many_curves_names_only_the_references():
    """A search's hundreds of jobs must not make a legend many times the figure's height."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from suspbench.report import plots

    fig, ax = plt.subplots()
    for i in range(plots.MAX_LEGEND + 5):
        ax.plot([0, 1], [i, i], label=f"job {i}")
    ax.axhline(0.0, label="passive (f = 5)")
    plots._legend_below(fig, [ax])
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    plt.close(fig)
    assert labels[0] == "passive (f = 5)" and len(labels) == 2
    assert labels[1].startswith(f"{plots.MAX_LEGEND + 5} curves")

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


# ------------------------------------------------------------------ what a reader of the figures sees
@pytest.fixture
def figures(monkeypatch):
    """The figures the plots draw, captured before they are saved (and closed afterwards)."""
    drawn = []

    def capture(fig, out, dpi=plots.DPI):
        drawn.append((fig, dpi))
        return out

    monkeypatch.setattr(plots, "_save", capture)
    yield drawn
    import matplotlib.pyplot as plt

    plt.close("all")


def legends(fig):
    return list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]


def legend_texts(fig):
    """The entries and titles of a figure's legends."""
    out = []
    for lg in legends(fig):
        out += [t.get_text() for t in lg.get_texts()]
        if lg.get_title().get_text():
            out.append(lg.get_title().get_text())
    return out


def titles(fig):
    """The figure's title and its axes' titles (the non-empty ones)."""
    texts = [fig.get_suptitle()] + [ax.get_title() for ax in fig.axes]
    return [t for t in texts if t]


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
        assert "passive" in legend_texts(fig) and len(legends(fig)) == 1
        assert_legend_outside_and_compact(fig)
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
    assert "Z = 0 (shorted)" in legend_texts(fig) and any("port shorted" in t for t in legend_texts(fig))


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
    assert "72 km/h" in fig.get_suptitle() and "random_20mps" not in fig.get_suptitle()
    assert {"optimised values", "config values", "bridge_a", "sp_d"} <= set(legend_texts(fig))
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
    assert "36 and 72 km/h" in fig.get_suptitle()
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
    plots._legend(fig, [ax])
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    plt.close(fig)
    assert labels[0] == "passive (f = 5)" and len(labels) == 2
    assert labels[1].startswith(f"{plots.MAX_LEGEND + 5} curves")


# ------------------------------------------------------------------ figures for a paper
def assert_legend_outside_and_compact(fig, max_area=0.12, max_height=0.1, columns=1):
    """The one legend covers no axes and takes a small part of the figure: its area is below
    ``max_area`` of the axes' area, its height below ``max_height`` of the saved figure's, and it has
    at least ``columns`` columns."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    (lg,) = legends(fig)
    box = lg.get_window_extent(r)
    boxes = [ax.get_window_extent(r) for ax in fig.axes]
    assert not any(box.overlaps(b) for b in boxes), "the legend covers data"
    area = sum(b.width * b.height for b in boxes)
    assert box.width * box.height < max_area * area, box.width * box.height / area
    saved = fig.get_tightbbox(r).transformed(fig.dpi_scale_trans)  # what bbox_inches="tight" saves
    assert box.height < max_height * saved.height, box.height / saved.height
    assert len({round(t.get_window_extent(r).x0) for t in lg.get_texts()}) >= columns


@pytest.fixture(scope="module")
def shorted(tmp_path_factory):
    """The paper's six networks at optima that short the port (every R and L zero), as the committed
    paper run finds them: every curve lies under the passive one and Z = 0."""
    from suspbench import paper

    jobs, parts = [], []
    for net in paper.PAPER_NETWORKS:
        r = job_result(net, 1)
        for p in r["parameters"]:
            if p["element"][0] in "RL":
                p["value"] = 0.0
        jobs.append(_job(net, 1, "shorted"))
        parts.append(r)
    return write_results(tmp_path_factory.mktemp("plots_shorted") / "shorted", jobs, parts)


def _data_lines(ax):
    return [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 0]


@pytest.mark.parametrize("kind", ["frequency", "pulse", "impedance"])
def test_legend_is_compact_and_covers_no_data(synthetic, shorted, tmp_path, figures, kind):
    """Six networks, passive and the note that they lie under it: one or two rows, not a fifth of
    the figure."""
    for d, case in ((shorted, "both"), (shorted, "optimised"), (synthetic, "both"), (synthetic, "optimised")):
        if kind == "impedance" and d is shorted and case == "optimised":
            continue  # nothing to draw, no legend: said in words (test_coinciding_curves_are_named)
        plots.plot(d, kind, out=tmp_path / "x.png", case=case)
        fig, _ = figures.pop()
        assert_legend_outside_and_compact(fig, columns=2)


def test_titles_are_short_and_physical(synthetic, tmp_path, figures):
    """Titles say what is plotted and the road or pulse in physical terms, not the config's names."""
    from suspbench.report import results

    res, _ = results.load_view(synthetic)
    exp = plots.experiment(res, str(res.jobs["job_id"].iloc[0]))
    names = {"optimisation", *(c.name for c in exp.conditions)}
    shown = {}
    for kind in plots.KINDS:
        for condition in (None, "random_20mps") if kind == "frequency" else (None,):
            plots.plot(synthetic, kind, out=tmp_path / "x.png", condition=condition)
            fig, _ = figures.pop()
            (title,) = titles(fig)
            assert len(title) <= 80 and not set(title) & set("'\"_"), title
            assert not any(n in title for n in names), title
            shown[kind, condition] = title
    assert "20 km/h" in shown["frequency", None] and "72 km/h" in shown["frequency", "random_20mps"]
    assert "mm" in shown["pulse", None] and "20 km/h" in shown["pulse", None]
    assert "optimised" in shown["impedance", None]


def test_impedance_of_both_cases_draws_both(synthetic, shorted, tmp_path, figures):
    """--case both: each network's optimised and config curves, in its colour, solid and dashed; an
    optimum that shorts the port (Z = 0, as the paper run's optima do) is drawn at the floor of the
    |Z| axis, labelled."""
    plots.plot(shorted, "impedance", out=tmp_path / "z.png", case="both")
    fig, _ = figures.pop()
    lines = _data_lines(fig.axes[0])
    assert len(lines) == 12  # six networks, optimised and configured
    floor = [ln for ln in lines if ln.get_label().endswith("(optimised)")]
    assert len(floor) == 6 and all(ln.get_marker() == "v" for ln in floor)
    assert "Z = 0 (shorted)" in legend_texts(fig)

    plots.plot(synthetic, "impedance", out=tmp_path / "z.png", case="both")
    fig, _ = figures.pop()
    for ax in fig.axes:
        lines = {ln.get_label(): ln for ln in _data_lines(ax)}
        assert set(lines) == {
            f"{n} ({w})" for n in ("bridge_a", "sp_d") for w in ("optimised", "config values")
        }
        for n in ("bridge_a", "sp_d"):
            opt, cfg = lines[f"{n} (optimised)"], lines[f"{n} (config values)"]
            assert opt.get_color() == cfg.get_color() and opt.get_linestyle() != cfg.get_linestyle()
    assert {"optimised values", "config values"} <= set(legend_texts(fig))


def test_a_run_without_optimised_values_is_a_one_line_error_naming_case(tmp_path):
    r = job_result("bridge_a", 1)
    r["parameters"] = []
    d = write_results(tmp_path / "nop", [_job("bridge_a", 1, "nop")], [r])
    for kind, case in (("impedance", "both"), ("impedance", "optimised"), ("frequency", "both")):
        with pytest.raises(UserError, match="^--case: .*none: use --case configured"):
            plots.plot(d, kind, out=tmp_path / "x.png", case=case)
    check_image(plots.plot(d, "impedance", out=tmp_path / "z.png", case="configured"))
    res = runner.invoke(app, ["plot", str(d), "--kind", "impedance", "--case", "both"])
    assert res.exit_code == 2 and res.stderr.startswith("error: --case")
    assert len(res.stderr.strip().splitlines()) == 1


def test_roadtest_counts_have_integer_ticks_and_physical_titles(tmp_path, monkeypatch):
    from suspbench import roadtest as rr
    from suspbench.report import figures as figs

    drawn = []
    monkeypatch.setattr(figs, "save", lambda fig, out, dpi=plots.DPI: drawn.append(fig) or out)
    proto = rr.make_protocol(duration="2 s", run_in="2 s", speed_jitter="1 km/h", offset_jitter="2 m")
    spec, _ = rr.prepare("configs/bridge_a.yaml", protocol=proto, seed=3)
    rr.run(spec, 3, tmp_path / "rt", workers=1, quiet=True)
    plots.plot(tmp_path / "rt", "roadtest", out=tmp_path / "rt.png")
    (fig,) = drawn
    fig.canvas.draw()
    hists = [ax for ax in fig.axes if ax.patches]
    assert hists
    for ax in hists:
        lo, hi = ax.get_ylim()
        ticks = [t for t in ax.get_yticks() if lo <= t <= hi]
        assert len(ticks) >= 2 and all(float(t).is_integer() for t in ticks), ticks
    for title in titles(fig):
        assert not set(title) & set("'\"") and "same-section" not in title and "(configured)" not in title
    assert any("ISO class C, 20 km/h" in t for t in titles(fig))
    import matplotlib.pyplot as plt

    plt.close(fig)

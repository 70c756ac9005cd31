"""suspbench plot: every kind writes a non-empty image, from synthetic results and from a small real run."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from report_fixtures import _job, job_result, small_real_run, synthetic_results, write_results
from suspbench.cli import app
from suspbench.errors import UserError
from suspbench.report import plots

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

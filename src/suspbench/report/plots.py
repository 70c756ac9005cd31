"""Plots from a results directory (matplotlib, Agg backend; the ``plot`` extra).

* ``frequency``: |H(f)| of body acceleration, rear-left working space and rear-left dynamic tyre load per
  metre of road displacement, for an in-phase (symmetric) track input with the rear delayed as in the
  job's optimisation road; passive against each network at its optimised values (best seed), log axes.
* ``pulse``: time histories of the same outputs over the job's pulse condition (the paper gives no pulse
  shape; ours is the config's).
* ``convergence``: the best feasible objective so far minus the passive one, per iteration, one line per
  job (``history.parquet``), on a symlog axis with limits at powers of ten. Differences within
  ``CONVERGENCE_CLIP_REL`` of the passive objective (round-off: the plateau optima 5 - 1e-12) are
  drawn as 0, and the axis label says so; the curve is a running minimum, so it never rises.
* ``impedance``: a Bode plot of the electrical network's Z(j 2 pi f) at the optimised values (a shorted
  optimum, Z = 0, is said in words: there is no curve to draw).

Every plot draws the passive car last, dashed black on top, so that a network at the passive plateau cannot
hide it; curves cycle line styles; the legend sits below the axes. ``case`` selects the network values:
optimised, the config's own (``configured``, e.g. the paper's Table 2) or both.

``frequency``, ``pulse`` and ``impedance`` rebuild each job's physics from its resolved config
(``jobs.parquet:config_json``) with :func:`suspbench.config.build.build_experiment`, and set the optimised
element values from ``parameters.parquet``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from suspbench.errors import ResultsError
from suspbench.physics.metrics import LABELS, UNITS
from suspbench.report import results

KINDS: tuple[str, ...] = ("frequency", "pulse", "convergence", "impedance")
#: Kinds plotted from other directories: ``roadtest`` (``suspbench roadtest``, report/roadtest.py).
OTHER_KINDS: tuple[str, ...] = ("roadtest",)
EXTENSIONS: tuple[str, ...] = (".png", ".pdf", ".svg")
#: Which network values to draw: the optimised ones, the config's own (e.g. the paper's Table 2), or both.
CASES: tuple[str, ...] = ("optimised", "configured", "both")
#: Outputs shown by default by the frequency and pulse plots (any metric may be asked for), with labels.
OUTPUTS: dict[str, str] = {m: LABELS[m] for m in ("body_acc", "sws_lr", "dtl_lr")}
FREQ_RANGE_HZ = (0.1, 50.0)
IMPEDANCE_RANGE_HZ = (1e-3, 1e5)
DPI = 150
#: The convergence plot's symlog axis is linear within this distance of the passive objective.
SYMLOG_LINTHRESH = 1e-5
#: A best objective within this fraction of the passive one is drawn as the passive plateau (0): the
#: optima that "beat" passive by 1e-12 are round-off of the evaluator, not progress.
CONVERGENCE_CLIP_REL = 1e-9
#: The passive car: drawn last, on top, so that networks at the passive plateau cannot hide it.
PASSIVE_STYLE = {"color": "k", "linestyle": (0, (5, 3)), "linewidth": 1.6, "zorder": 10}
#: Line styles cycled per curve (with the default colours), so that curves that coincide stay visible.
STYLES = ("-", "--", "-.", ":", (0, (3, 1, 1, 1)), (0, (1, 1)))


@dataclass(frozen=True)
class PlotOptions:
    """What :func:`plot` was asked for: ``metrics`` and ``condition`` (frequency, pulse), ``case`` (the
    network values drawn) and the PNG ``dpi``."""

    metrics: list[str] | None = None
    condition: str | None = None
    case: str = "optimised"
    dpi: int = DPI


def _pyplot():
    try:
        import matplotlib
    except ModuleNotFoundError:
        raise ResultsError("plot", "no matplotlib", "the plot extra: pip install 'suspbench[plot]'") from None
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "suspbench"  # deterministic SVG ids
    matplotlib.rcParams["axes.formatter.useoffset"] = False  # no "+5" offsets: values are read directly
    import matplotlib.pyplot as plt

    return plt


def pretty_unit(unit: str) -> str:
    """``m/s^2`` -> ``m/s²``: one way of writing units in every plot."""
    return unit.replace("^2", "²").replace("^3", "³").replace("*", "·")


def _best_jobs(res: results.Results, networks: list[str] | None) -> pd.DataFrame:
    g = results.job_groups(res, networks)
    return g[g["rank"] == 0].reset_index(drop=True)


def experiment(res: results.Results, job_id: str):
    """The physics objects of a job, from its resolved config."""
    from suspbench.config.build import build_experiment
    from suspbench.config.schema import Config

    jobs = res.jobs.set_index(res.jobs["job_id"].astype(str))
    if "config_json" not in jobs.columns or not isinstance(jobs.loc[job_id, "config_json"], str):
        raise ResultsError(
            str(res.path / "jobs.parquet"), "no config_json", "the resolved config of each job"
        )
    cfg = Config.model_validate(json.loads(jobs.loc[job_id, "config_json"]))
    return build_experiment(cfg)


def optimised_values(res: results.Results, job_id: str) -> dict[str, float]:
    p = res.parameters[res.parameters["job_id"].astype(str) == job_id]
    return {str(e): float(v) for e, v in zip(p["element"], p["value"], strict=True)}


def _cars(res: results.Results, row, exp, case: str) -> list[tuple[str, object]]:
    """(label, car) of a job's network for ``case``: optimised values, the config's own, or both."""
    out = []
    if case in ("optimised", "both"):
        out.append(
            (
                f"{row.group} (optimised)" if case == "both" else row.group,
                exp.car.with_values(optimised_values(res, row.job_id)),
            )
        )
    if case in ("configured", "both"):
        out.append((f"{row.group} (config values)", exp.car))
    return out


def _save(fig, out: Path, dpi: int = DPI, legend_below: bool = False) -> Path:
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"Software": None} if out.suffix == ".png" else {"Date": None}
    if out.suffix == ".svg":
        meta["Creator"] = None
    fig.savefig(out, dpi=dpi, bbox_inches="tight", metadata=meta)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return out


#: More labelled curves than this and the legend names only the reference curves (a search's 1,000
#: jobs would make a legend many times the figure's height); ``--networks`` picks curves to label.
MAX_LEGEND = 24


def _legend_below(fig, axes) -> None:
    """One legend for the figure, below the axes, so that it covers no data."""
    handles, labels = axes[0].get_legend_handles_labels()
    seen = dict(zip(labels, handles, strict=True))
    if len(seen) > MAX_LEGEND:
        n = len(seen)
        seen = {lab: h for lab, h in seen.items() if lab.startswith("passive")}
        from matplotlib.lines import Line2D

        seen[f"{n - len(seen)} curves, too many to label (pick some with --networks)"] = Line2D(
            [], [], color="0.5"
        )
    long = max((len(lab) for lab in seen), default=0) > 40
    fig.legend(
        list(seen.values()),
        list(seen),
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=1 if long else min(3, len(seen)),
        fontsize=8,
        frameon=False,
    )


#: A curve within this fraction (of the passive curve's largest magnitude) of passive everywhere coincides.
COINCIDE_TOL = 1e-3


def _coincide(curves: list, passive: list) -> bool:
    for c, p in zip(curves, passive, strict=True):
        c, p = np.abs(np.asarray(c)).reshape(-1), np.abs(np.asarray(p)).reshape(-1)
        if np.max(np.abs(c - p)) > COINCIDE_TOL * np.max(p):
            return False
    return True


def _note_coinciding(ax, labels: list[str]) -> None:
    """Say in the legend which curves lie under the passive one (an optimum at the passive plateau)."""
    if labels:
        ax.plot(
            [], [], " ", label=f"under the passive curve (within {COINCIDE_TOL:.1%}): {', '.join(labels)}"
        )


def _unit_per_m(metric: str) -> str:
    u = pretty_unit(UNITS[metric])
    return f"({u})/m" if "/" in u else f"{u}/m"


def _metrics(metrics: list[str] | None) -> dict[str, str]:
    if not metrics:
        return OUTPUTS
    bad = [m for m in metrics if m not in LABELS]
    if bad:
        raise ResultsError("--metrics", ",".join(bad), f"metric names, of {', '.join(LABELS)}")
    return {m: LABELS[m] for m in metrics}


def _random_road(exp, condition: str | None):
    """(name, RoadSpec) of the random-road condition to draw: the optimisation road, or ``condition``."""
    if condition in (None, "optimisation"):
        return "optimisation", exp.road
    for c in exp.conditions:
        if c.name == condition and c.excitation == "random":
            return c.name, c.road
    names = ["optimisation", *(c.name for c in exp.conditions if c.excitation == "random")]
    raise ResultsError("--condition", condition, f"a random-road condition of the jobs: {', '.join(names)}")


def _output_axes(res: results.Results, networks: list[str] | None, opts: PlotOptions):
    """The outputs to draw, the best job of each network, and one panel per output, stacked, sharing x."""
    plt = _pyplot()
    outputs = _metrics(opts.metrics)
    best = _best_jobs(res, networks)
    fig, axes = plt.subplots(
        len(outputs), 1, figsize=(7, 2.4 * len(outputs) + 0.6), sharex=True, squeeze=False
    )
    return outputs, best, fig, axes[:, 0]


def _draw_cases(axes, outputs: dict[str, str], x, curves, passive, draw: str, same: list[str], n: int) -> int:
    """Draw each (label, {metric: y}) of ``curves`` on the output panels with the next line style; note
    the labels whose curves coincide with ``passive``. Returns the number of curves drawn so far."""
    for label, ys in curves:
        if _coincide([ys[m] for m in outputs], [passive[m] for m in outputs]):
            same.append(label)
        for ax, metric in zip(axes, outputs, strict=True):
            getattr(ax, draw)(x, ys[metric], label=label, linestyle=STYLES[n % len(STYLES)])
        n += 1
    return n


def _finish_outputs(
    fig, axes, outputs: dict[str, str], ylabel, xlabel: str, title: str, same, out, dpi, **grid
):
    """Passive-coincidence note, axis labels, grid, title and the legend below; save."""
    for ax, (metric, label) in zip(axes, outputs.items(), strict=True):
        ax.set_ylabel(ylabel(metric, label), fontsize=9)
        ax.grid(True, alpha=0.3, **grid)
    _note_coinciding(axes[0], same)
    axes[-1].set_xlabel(xlabel)
    axes[0].set_title(title, fontsize=10)
    _legend_below(fig, axes)
    return _save(fig, out, dpi)


def plot_frequency(res: results.Results, networks: list[str] | None, out: Path, opts: PlotOptions) -> Path:
    from suspbench.physics import spectral

    outputs, best, fig, axes = _output_axes(res, networks, opts)
    f = np.geomspace(*FREQ_RANGE_HZ, 800)

    def magnitudes(car, delay):
        hs = spectral.track_frf(car, f, delay=delay)[0]
        return {m: np.abs(np.asarray(hs[m])[0]) for m in outputs}

    passive: dict[float, dict] = {}
    same: list[str] = []
    speeds: set[float] = set()
    name = "optimisation"
    n = 0
    for row in best.itertuples():
        exp = experiment(res, row.job_id)
        name, road = _random_road(exp, opts.condition)
        speeds.add(round(road.speed, 9))
        if road.delay not in passive:
            passive[road.delay] = magnitudes(exp.passive, road.delay)
        curves = [(label, magnitudes(car, road.delay)) for label, car in _cars(res, row, exp, opts.case)]
        n = _draw_cases(axes, outputs, f, curves, passive[road.delay], "loglog", same, n)
    for i, hs in enumerate(passive.values()):
        for ax, metric in zip(axes, outputs, strict=True):
            ax.loglog(f, hs[metric], label="passive" if i == 0 else None, **PASSIVE_STYLE)
    sp = ", ".join(f"{s:.4g}" for s in sorted(speeds))
    at = f"each job's speed ({sp} m/s)" if len(speeds) > 1 else f"{sp} m/s ({float(sp) * 3.6:.3g} km/h)"
    return _finish_outputs(
        fig,
        axes,
        outputs,
        lambda metric, label: f"|H| {label}\n[{_unit_per_m(metric)}]",
        "frequency [Hz]",
        f"In-phase road input per metre at {at}, rear wheels delayed (road '{name}')",
        same,
        out,
        opts.dpi,
        which="both",
    )


def _pulse_condition(exp, condition: str | None = None):
    pulses = [c for c in exp.conditions if c.excitation == "pulse"]
    if condition is not None:
        pulses = [c for c in pulses if c.name == condition]
        if not pulses and condition != "pulse":
            names = [c.name for c in exp.conditions if c.excitation == "pulse"] or ["pulse"]
            raise ResultsError("--condition", condition, f"a pulse condition of the jobs: {', '.join(names)}")
    if pulses:
        return pulses[0].name, pulses[0].pulse, pulses[0].dt or exp.pulse_dt
    return "pulse", exp.pulse, exp.pulse_dt


def plot_pulse(res: results.Results, networks: list[str] | None, out: Path, opts: PlotOptions) -> Path:
    from suspbench.physics import timedomain

    outputs, best, fig, axes = _output_axes(res, networks, opts)
    title = "Pulse response"
    passive = None
    same: list[str] = []
    n = 0
    for row in best.itertuples():
        exp = experiment(res, row.job_id)
        name, pulse, dt = _pulse_condition(exp, opts.condition)
        if passive is None:
            passive = timedomain.pulse_response(exp.passive, pulse, dt)
            title = (
                f"Pulse '{name}': {pulse.shape} bump {pulse.height * 1e3:.3g} mm x {pulse.length:.3g} m "
                f"at {pulse.speed * 3.6:.3g} km/h ({pulse.speed:.4g} m/s)"
            )
        for label, car in _cars(res, row, exp, opts.case):
            t, ys = timedomain.pulse_response(car, pulse, dt)
            n = _draw_cases(axes, outputs, t, [(label, ys)], passive[1], "plot", same, n)
    if passive is not None:
        t, ys = passive
        for ax, metric in zip(axes, outputs, strict=True):
            ax.plot(t, ys[metric], label="passive", **PASSIVE_STYLE)
    return _finish_outputs(
        fig,
        axes,
        outputs,
        lambda metric, label: f"{label}\n[{pretty_unit(UNITS[metric])}]",
        "time [s]",
        title,
        same,
        out,
        opts.dpi,
    )


def best_so_far(best: np.ndarray) -> np.ndarray:
    """The running minimum of a job's recorded best objectives (NaN until the first feasible point).

    A best-so-far curve never rises: the history's ``best_objective`` is the best *feasible* objective
    of the whole job so far (restarts and polishes continue one count), and the running minimum keeps
    that true for any history (the first release recorded the Deb-best point, infeasible and lower
    until the first feasible one, so its curve rose from 4.9998 to 5.0).
    """
    b = np.asarray(best, dtype=float)
    return np.fmin.accumulate(b) if b.size else b


def plateau_clipped(delta: np.ndarray, ref: float, rel: float | None = None) -> np.ndarray:
    """``delta = f - f_ref`` with ``|delta| <= rel |f_ref|`` set to 0: round-off, not progress."""
    rel = CONVERGENCE_CLIP_REL if rel is None else rel
    d = np.asarray(delta, dtype=float)
    return np.where(np.abs(d) <= rel * abs(ref), 0.0, d)


def _round_limit(x: float) -> float:
    """The next power of ten at or above ``x`` (> 0)."""
    return float(10.0 ** np.ceil(np.log10(x)))


def plot_convergence(res: results.Results, networks: list[str] | None, out: Path, opts: PlotOptions) -> Path:
    plt = _pyplot()
    groups = results.job_groups(res, networks)
    h = res.history[res.history["job_id"].astype(str).isin(groups["job_id"])]
    if h.empty:
        raise ResultsError(str(res.path / "history.parquet"), "no rows", "optimiser iterations of done jobs")
    ref = _passive_objective(res)
    clip = CONVERGENCE_CLIP_REL * abs(ref)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    n, lowest, highest = 0, 0.0, 0.0
    for row in groups.itertuples():
        hj = h[h["job_id"].astype(str) == row.job_id].sort_values("iteration")
        if hj.empty:
            continue
        seed = "" if pd.isna(row.seed) else f" seed {int(row.seed)}"
        y = plateau_clipped(best_so_far(hj["best_objective"].to_numpy()) - ref, ref)
        if np.isfinite(y).any():
            lowest, highest = min(lowest, float(np.nanmin(y))), max(highest, float(np.nanmax(y)))
        ax.plot(hj["iteration"], y, label=f"{row.group}{seed}", linestyle=STYLES[n % len(STYLES)])
        n += 1
    ax.axhline(0.0, label=f"passive (f = {ref:g})", **{**PASSIVE_STYLE, "linewidth": 1.0})
    span = max(-lowest, highest)
    linthresh = SYMLOG_LINTHRESH
    ax.set_yscale("symlog", linthresh=linthresh, linscale=1.0)
    top = _round_limit(max(span, linthresh) * 1.5)
    ax.set_ylim(
        -top if lowest < 0 or span == 0 else -linthresh, top if highest > 0 or span == 0 else linthresh
    )
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("iteration (restarts and polishes continue the count)")
    ax.set_ylabel(
        f"best objective so far minus passive, f - {ref:g} [-]\n(|f - {ref:g}| < {clip:.0e} shown as 0)",
        fontsize=9,
    )
    if span == 0:
        ax.text(
            0.5,
            0.62,
            f"every job stays on the passive plateau: |f - {ref:g}| < {clip:.0e} throughout",
            transform=ax.transAxes,
            ha="center",
            fontsize=9,
            bbox={"facecolor": "white", "alpha": 0.9, "edgecolor": "0.7"},
        )
    ax.set_title(
        f"Convergence of Eq. 13 (lower = better; below 0 beats passive; linear within ±{linthresh:g})",
        fontsize=10,
    )
    ax.grid(True, which="both", alpha=0.3)
    _legend_below(fig, [ax])
    return _save(fig, out, opts.dpi)


def _passive_objective(res: results.Results) -> float:
    """The objective of the passive car: the sum of the Eq. 13 weights (5 for the paper's five terms)."""
    text = res.jobs["config_json"].dropna().iloc[0] if "config_json" in res.jobs else None
    try:
        terms = json.loads(text)["optimise"]["objective"]["terms"]
        return float(sum(terms.values()))
    except (TypeError, KeyError, ValueError, AttributeError):
        return 5.0


def plot_impedance(res: results.Results, networks: list[str] | None, out: Path, opts: PlotOptions) -> Path:
    from suspbench.physics import netlist

    plt = _pyplot()
    best = _best_jobs(res, networks)
    f = np.geomspace(*IMPEDANCE_RANGE_HZ, 1000)
    s = 2j * np.pi * f
    fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    drawn, shorted, n = 0, [], 0
    for row in best.itertuples():
        exp = experiment(res, row.job_id)
        net = exp.car.struts[exp.car.tuned[0]].network
        if net is None:
            continue
        for label, car in _cars(res, row, exp, opts.case):
            values = {k: v for k, v in car.struts[car.tuned[0]].values.items() if k in net.names}
            z = np.asarray(netlist.impedance(net, values, s)).reshape(-1)
            mag = np.abs(z)
            drawn += 1
            if not np.any(mag > 0):  # an optimum that shorts the port: nothing to draw on log axes
                shorted.append(label)
                continue
            ok = mag > 0
            style = {"linestyle": STYLES[n % len(STYLES)]}
            ax_m.plot(f, np.where(ok, mag, np.nan), label=label, **style)
            ax_p.plot(f, np.where(ok, np.degrees(np.angle(z)), np.nan), label=label, **style)
            n += 1
    if not drawn:
        raise ResultsError("--networks", networks, "jobs whose rear strut has an electrical network")
    ax_m.set_xscale("log")
    ax_p.set_xscale("log")
    ax_p.set_xlim(*IMPEDANCE_RANGE_HZ)
    if n:
        ax_m.set_yscale("log")
    if shorted:
        names = ", ".join(lab.replace(" (optimised)", "") for lab in shorted)
        why = "Z = 0 (port shorted): the motor locks the inerter, the strut is the passive damper"
        if n:  # said in the legend, below the axes, where it covers no curve
            ax_m.plot([], [], " ", label=f"{names} optimised: {why}")
        else:
            ax_m.text(
                0.5,
                0.5,
                f"optimum of {names}:\n{why}\n(nothing to draw)",
                transform=ax_m.transAxes,
                ha="center",
                va="center",
                fontsize=9,
                wrap=True,
                bbox={"facecolor": "white", "alpha": 0.9, "edgecolor": "0.7"},
            )
            ax_m.set_yticks([])
            ax_p.set_yticks([])
            ax_p.text(
                0.5,
                0.5,
                "no impedance to draw: --case configured (or both) draws the config's values",
                transform=ax_p.transAxes,
                ha="center",
                va="center",
                fontsize=8,
            )
    ax_m.set_ylabel("|Z| [Ω]")
    ax_p.set_ylabel("phase of Z [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.3)
    which = "optimised and config values" if opts.case == "both" else f"{opts.case} values"
    ax_m.set_title(
        f"Network impedance ({which})",
        fontsize=10,
    )
    if n:
        _legend_below(fig, [ax_m])
    return _save(fig, out, opts.dpi)


def plot(
    results_dir: str | Path,
    kind: str = "convergence",
    networks: list[str] | None = None,
    out: str | Path | None = None,
    *,
    metrics: list[str] | None = None,
    condition: str | None = None,
    case: str = "optimised",
    dpi: int = DPI,
) -> Path:
    """Write one plot; returns the file written (default ``<results_dir>/<kind>.png``).

    ``metrics`` (frequency, pulse): the outputs to draw (default body, rear-left SWS and DTL);
    ``condition``: the random-road (frequency) or pulse condition to draw; ``case``: the network values
    drawn, ``optimised``, ``configured`` (the config's own, e.g. the paper's Table 2) or ``both``; ``dpi``
    of a PNG. ``.pdf`` and ``.svg`` give vector output.
    """
    if kind not in KINDS + OTHER_KINDS:
        raise ResultsError("--kind", kind, f"one of {', '.join(KINDS + OTHER_KINDS)}")
    if case not in CASES:
        raise ResultsError("--case", case, f"one of {', '.join(CASES)}")
    if not 10 <= dpi <= 2400:
        raise ResultsError("--dpi", dpi, "a resolution in [10, 2400] dots per inch")
    path = Path(out) if out is not None else Path(results_dir) / f"{kind}.png"
    if path.suffix.lower() not in EXTENSIONS:
        raise ResultsError("--out", str(path), f"a file name ending in {', '.join(EXTENSIONS)}")
    from suspbench.runner.store import unwritable_reason

    reason = unwritable_reason(path.parent)
    if reason:  # before anything is computed
        raise ResultsError("--out", str(path), f"a file that can be written ({reason})")
    if kind == "roadtest":  # a road-test directory (suspbench roadtest), not an optimisation's
        from suspbench.report.roadtest import plot_roadtest

        return plot_roadtest(results_dir, path, metrics=metrics)
    res = results.load_results(results_dir)
    fn = {
        "frequency": plot_frequency,
        "pulse": plot_pulse,
        "convergence": plot_convergence,
        "impedance": plot_impedance,
    }[kind]
    return fn(res, networks, path, PlotOptions(metrics, condition, case, dpi))

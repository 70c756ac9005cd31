"""Plots from a results directory (matplotlib, Agg backend; the ``plot`` extra).

* ``frequency``: |H(f)| of body acceleration, rear-left working space and dynamic tyre load per metre of
  in-phase road input (the rear delayed as on the job's road), passive against each network's best seed;
* ``pulse``: time histories of the same outputs over the job's pulse condition (the config's shape);
* ``convergence``: the best feasible objective so far minus the passive one per iteration, one line per
  job, on a symlog axis; differences within ``CONVERGENCE_CLIP_REL`` of passive (round-off) are drawn as 0;
* ``impedance``: a Bode plot of the network's Z(j 2 pi f); a shorted port (Z = 0) is a row of triangles at
  the floor of the |Z| axis beside other curves, and said in words alone.

The passive car is drawn last, dashed black on top, so that a network at the passive plateau cannot hide
it; the legend sits between the title and the axes. ``case``: the optimised values, the config's own
(``configured``, e.g. Table 2) or both (one colour per network, one line style per value set). Each job's
physics is rebuilt from its resolved config (``jobs.parquet:config_json``) and ``parameters.parquet``.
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
from suspbench.report.figures import DPI, PASSIVE_STYLE
from suspbench.report.figures import pyplot as _pyplot
from suspbench.report.figures import save as _save
from suspbench.report.front_plots import plot_front

KINDS: tuple[str, ...] = ("frequency", "pulse", "convergence", "impedance")
#: Kinds plotted from other directories: ``roadtest`` (``suspbench roadtest``, suspbench/roadtest.py).
OTHER_KINDS: tuple[str, ...] = ("roadtest", "front")
EXTENSIONS: tuple[str, ...] = (".png", ".pdf", ".svg")
#: Which network values to draw: the optimised ones, the config's own (e.g. the paper's Table 2), or both.
CASES: tuple[str, ...] = ("optimised", "configured", "both")
#: Outputs shown by default by the frequency and pulse plots (any metric may be asked for), with labels.
OUTPUTS: dict[str, str] = {m: LABELS[m] for m in ("body_acc", "sws_lr", "dtl_lr")}
FREQ_RANGE_HZ = (0.1, 50.0)
IMPEDANCE_RANGE_HZ = (1e-3, 1e5)
#: The convergence plot's symlog axis is linear within this distance of the passive objective.
SYMLOG_LINTHRESH = 1e-5
#: A best objective within this fraction of the passive one is drawn as the passive plateau (0): the
#: optima that "beat" passive by 1e-12 are round-off of the evaluator, not progress.
CONVERGENCE_CLIP_REL = 1e-9
#: Line styles cycled per curve (with the default colours), so that curves that coincide stay visible.
STYLES = ("-", "--", "-.", ":", (0, (3, 1, 1, 1)), (0, (1, 1)))
#: With ``case = "both"``: one colour per network, one line style per set of element values.
CASE_STYLES = {"optimised": "-", "configured": (0, (4, 2))}
CASE_LABELS = {"optimised": "optimised values", "configured": "config values"}
#: A shorted port (Z = 0) on the logarithmic |Z| axis: triangles at the floor of the axis (axes fraction).
SHORTED_STYLE = {"linestyle": "none", "marker": "v", "markersize": 5}
SHORTED_FLOOR = 0.03
SHORTED_LABEL = "Z = 0 (shorted)"
#: The box of a message drawn in place of curves.
TEXT_BOX = {"facecolor": "white", "alpha": 0.9, "edgecolor": "0.7"}


@dataclass(frozen=True)
class PlotOptions:
    """What :func:`plot` was asked for: ``metrics`` and ``condition`` (frequency, pulse), ``case`` (the
    network values drawn) and the PNG ``dpi``."""

    metrics: list[str] | None = None
    condition: str | None = None
    case: str = "optimised"
    dpi: int = DPI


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


def _cars(res: results.Results, row, exp, case: str) -> list[tuple[str, str, object]]:
    """(label, which, car) of a job's network for ``case``: ``which`` is ``optimised`` (the values of
    ``parameters.parquet``) or ``configured`` (the config's own); ``both`` gives the two."""
    out = []
    if case in ("optimised", "both"):
        values = optimised_values(res, row.job_id)
        if not values and exp.car.tuned and exp.car.struts[exp.car.tuned[0]].values:
            raise ResultsError(
                "--case",
                case,
                f"optimised element values of {row.group} in parameters.parquet (there are none: "
                "use --case configured)",
            )
        label = f"{row.group} (optimised)" if case == "both" else row.group
        out.append((label, "optimised", exp.car.with_values(values)))
    if case in ("configured", "both"):
        out.append((f"{row.group} (config values)", "configured", exp.car))
    return out


def _style(k: int, which: str, case: str) -> dict:
    """Colour and line style of network ``k``'s curve of values ``which``: with ``case = "both"`` the
    colour names the network and the style the values; otherwise both cycle per network."""
    if case == "both":
        return {"color": f"C{k % 10}", "linestyle": CASE_STYLES[which]}
    return {"color": f"C{k % 10}", "linestyle": STYLES[k % len(STYLES)]}


#: More labelled curves than this and the legend names only the reference curves (a search's 1,000
#: jobs would make a legend many times the figure's height); ``--networks`` picks curves to label.
MAX_LEGEND = 24
LEGEND_FONTSIZE = 8
#: The widest a legend may be, as a fraction of the figure's width (about the axes' width).
LEGEND_WIDTH = 0.85


def _entries(ax, case: str, groups: list[str]) -> dict[str, object]:
    """The legend entries (label -> handle) of ``ax``'s labelled curves. With ``case = "both"`` the
    networks are named once each by colour and the two value sets once each by line style."""
    handles, labels = ax.get_legend_handles_labels()
    seen = dict(zip(labels, handles, strict=True))
    if case != "both":
        return seen
    from matplotlib.lines import Line2D

    out: dict[str, object] = {
        g: Line2D([], [], color=f"C{k % 10}", linewidth=1.5) for k, g in enumerate(groups)
    }
    out.update({CASE_LABELS[w]: Line2D([], [], color="0.3", linestyle=st) for w, st in CASE_STYLES.items()})
    suffixes = tuple(f"({w})" for w in ("optimised", "config values"))
    for lab, h in seen.items():
        if not lab.endswith(suffixes):
            out[lab] = h
    return out


def _legend(fig, axes, entries: dict[str, object] | None = None, title: str | None = None) -> None:
    """One legend for the figure, in a compact block above the top axes (below the figure's title),
    where it covers no data: in as few rows as fit in :data:`LEGEND_WIDTH` of the figure's width."""
    seen = entries if entries is not None else _entries(axes[0], "optimised", [])
    if len(seen) > MAX_LEGEND:
        n = len(seen)
        seen = {lab: h for lab, h in seen.items() if lab.startswith("passive")}
        from matplotlib.lines import Line2D

        seen[f"{n - len(seen)} curves, too many to label (pick some with --networks)"] = Line2D(
            [], [], color="0.5"
        )
    if not seen and title is None:
        return
    renderer = fig.canvas.get_renderer()
    budget = LEGEND_WIDTH * fig.get_figwidth() * fig.dpi
    tried: set[int] = set()
    for rows in range(1, len(seen) + 1):
        ncol = max(1, -(-len(seen) // rows))
        if ncol in tried:
            continue
        tried.add(ncol)
        legend = axes[0].legend(
            list(seen.values()),
            list(seen),
            loc="lower center",
            bbox_to_anchor=(0.5, 1.0),
            ncol=ncol,
            fontsize=LEGEND_FONTSIZE,
            title=title,
            title_fontsize=LEGEND_FONTSIZE,
            frameon=False,
            borderaxespad=0.2,
            columnspacing=1.2,
            handlelength=2.0,
        )
        if legend.get_window_extent(renderer).width <= budget:
            break


#: A curve within this fraction (of the passive curve's largest magnitude) of passive everywhere coincides.
COINCIDE_TOL = 1e-3


def _coincide(curves: list, passive: list) -> bool:
    for c, p in zip(curves, passive, strict=True):
        c, p = np.abs(np.asarray(c)).reshape(-1), np.abs(np.asarray(p)).reshape(-1)
        if np.max(np.abs(c - p)) > COINCIDE_TOL * np.max(p):
            return False
    return True


def _coinciding_title(same: list[str], drawn: int) -> str | None:
    """The legend's title naming the curves that lie under the passive one (an optimum at the passive
    plateau), or None if there are none."""
    if not same:
        return None
    within = f"within {COINCIDE_TOL * 100:g} %"
    if len(same) == drawn > 1:
        return f"all {drawn} curves lie under the passive curve ({within})"
    names = ", ".join(same)
    if len(names) > 60:
        return f"{len(same)} of {drawn} curves lie under the passive curve ({within})"
    return f"under the passive curve ({within}): {names}"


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
        len(outputs),
        1,
        figsize=(7, 2.1 * len(outputs) + 0.9),
        sharex=True,
        squeeze=False,
        layout="constrained",
    )
    return outputs, best, fig, axes[:, 0]


def _draw_cases(axes, outputs: dict[str, str], x, curves, passive, draw: str, same: list[str], k: int, case):
    """Draw each (label, which, {metric: y}) of network ``k``'s ``curves`` on the output panels in its
    style (:func:`_style`); note the labels whose curves coincide with ``passive``. Returns the number
    of curves drawn."""
    for label, which, ys in curves:
        if _coincide([ys[m] for m in outputs], [passive[m] for m in outputs]):
            same.append(label)
        for ax, metric in zip(axes, outputs, strict=True):
            getattr(ax, draw)(x, ys[metric], label=label, **_style(k, which, case))
    return len(curves)


def _finish_outputs(fig, axes, ylabels: dict[str, str], xlabel: str, title: str, curves, out, opts, **grid):
    """Axis labels (``ylabels``: one per output panel), grid, title and the legend (``curves``: the best
    jobs drawn, the labels of the curves under the passive one and the number of curves); save."""
    for ax, ylabel in zip(axes, ylabels.values(), strict=True):
        ax.set_ylabel(ylabel, fontsize=9)
        ax.grid(True, alpha=0.3, **grid)
    axes[-1].set_xlabel(xlabel)
    fig.suptitle(title, fontsize=10)
    best, same, drawn = curves
    _legend(fig, axes, _entries(axes[0], opts.case, list(best["group"])), _coinciding_title(same, drawn))
    return _save(fig, out, opts.dpi)


def _speed_text(speeds) -> str:
    """Road speeds in km/h: ``20 km/h``, ``36 and 72 km/h``."""
    kmh = [f"{3.6 * v:.3g}" for v in sorted(speeds)]
    return (", ".join(kmh[:-1]) + " and " + kmh[-1] if len(kmh) > 1 else kmh[0]) + " km/h"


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
    delays: set[float] = set()
    drawn = 0
    for k, row in enumerate(best.itertuples()):
        exp = experiment(res, row.job_id)
        _, road = _random_road(exp, opts.condition)
        speeds.add(round(road.speed, 9))
        delays.add(round(road.delay, 9))
        if road.delay not in passive:
            passive[road.delay] = magnitudes(exp.passive, road.delay)
        curves = [
            (lab, which, magnitudes(car, road.delay)) for lab, which, car in _cars(res, row, exp, opts.case)
        ]
        drawn += _draw_cases(axes, outputs, f, curves, passive[road.delay], "loglog", same, k, opts.case)
    for i, hs in enumerate(passive.values()):
        for ax, metric in zip(axes, outputs, strict=True):
            ax.loglog(f, hs[metric], label="passive" if i == 0 else None, **PASSIVE_STYLE)
    if len(delays) == 1:
        d = next(iter(delays))
        rear = f"rear delayed {d:.2g} s" if d > 0 else "rear not delayed"
    else:
        rear = "rear delayed by wheelbase / speed"
    title = f"Frequency response to in-phase road input, {_speed_text(speeds)}, {rear}"
    ylabels = {m: f"|H| {label}\n[{_unit_per_m(m)}]" for m, label in outputs.items()}
    return _finish_outputs(
        fig, axes, ylabels, "frequency [Hz]", title, (best, same, drawn), out, opts, which="both"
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
    drawn = 0
    for k, row in enumerate(best.itertuples()):
        exp = experiment(res, row.job_id)
        _, pulse, dt = _pulse_condition(exp, opts.condition)
        if passive is None:
            passive = timedomain.pulse_response(exp.passive, pulse, dt)
            title = f"Response to {_pulse_text(pulse)}"
        for label, which, car in _cars(res, row, exp, opts.case):
            t, ys = timedomain.pulse_response(car, pulse, dt)
            drawn += _draw_cases(
                axes, outputs, t, [(label, which, ys)], passive[1], "plot", same, k, opts.case
            )
    if passive is not None:
        t, ys = passive
        for ax, metric in zip(axes, outputs, strict=True):
            ax.plot(t, ys[metric], label="passive", **PASSIVE_STYLE)
    ylabels = {m: f"{label}\n[{pretty_unit(UNITS[m])}]" for m, label in outputs.items()}
    return _finish_outputs(fig, axes, ylabels, "time [s]", title, (best, same, drawn), out, opts)


def _pulse_text(pulse) -> str:
    """``a 50 mm × 5 m cosine bump on both tracks at 20 km/h`` (a negative height: a dip that deep)."""
    what = "bump" if pulse.height >= 0 else "dip"
    return (
        f"a {abs(pulse.height) * 1e3:.3g} mm × {pulse.length:.3g} m {pulse.shape} {what} "
        f"on both tracks at {pulse.speed * 3.6:.3g} km/h"
    )


def best_so_far(best: np.ndarray) -> np.ndarray:
    """The running minimum of a job's recorded best objectives (NaN until the first feasible point).

    A best-so-far curve never rises: the history's ``best_objective`` is the best *feasible* objective
    of the whole job so far (restarts and polishes continue one count), and the running minimum keeps
    that true for any history, also one whose points before the first feasible one lie lower.
    """
    b = np.asarray(best, dtype=float)
    return np.fmin.accumulate(b) if b.size else b


def plateau_clipped(delta: np.ndarray, ref: float, rel: float | None = None) -> np.ndarray:
    """``delta = f - f_ref`` with ``|delta| <= rel |f_ref|`` set to 0: round-off, not progress."""
    rel = CONVERGENCE_CLIP_REL if rel is None else rel
    d = np.asarray(delta, dtype=float)
    return np.where(np.abs(d) <= rel * abs(ref), 0.0, d)


def plot_convergence(res: results.Results, networks: list[str] | None, out: Path, opts: PlotOptions) -> Path:
    plt = _pyplot()
    groups = results.job_groups(res, networks)
    h = res.history[res.history["job_id"].astype(str).isin(groups["job_id"])]
    if h.empty:
        raise ResultsError(str(res.path / "history.parquet"), "no rows", "optimiser iterations of done jobs")
    ref = _passive_objective(res)
    clip = CONVERGENCE_CLIP_REL * abs(ref)
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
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
    top = float(10.0 ** np.ceil(np.log10(max(span, linthresh) * 1.5)))  # a power of ten
    ax.set_ylim(
        -top if lowest < 0 or span == 0 else -linthresh, top if highest > 0 or span == 0 else linthresh
    )
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("iteration (restarts and polishes continue the count)")
    ax.set_ylabel(
        f"best objective so far minus passive, f - {ref:g} [-]\n"
        f"(|f - {ref:g}| < {clip:.0e} shown as 0; linear within ±{linthresh:g})",
        fontsize=9,
    )
    if span == 0:
        msg = f"every job stays on the passive plateau: |f - {ref:g}| < {clip:.0e} throughout"
        ax.text(0.5, 0.62, msg, transform=ax.transAxes, ha="center", fontsize=9, bbox=TEXT_BOX)
    fig.suptitle("Convergence of the objective (Eq. 13): below 0 beats the passive car", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    _legend(fig, [ax])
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
    from matplotlib.lines import Line2D

    from suspbench.physics import netlist

    plt = _pyplot()
    best = _best_jobs(res, networks)
    f = np.geomspace(*IMPEDANCE_RANGE_HZ, 1000)
    s = 2j * np.pi * f
    fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(7, 6), sharex=True, layout="constrained")
    drawn, shorted, n = 0, [], 0
    groups: list[str] = []
    for row in best.itertuples():
        exp = experiment(res, row.job_id)
        net = exp.car.struts[exp.car.tuned[0]].network
        if net is None:
            continue
        k = len(groups)
        groups.append(row.group)
        for label, which, car in _cars(res, row, exp, opts.case):
            values = {e: v for e, v in car.struts[car.tuned[0]].values.items() if e in net.names}
            z = np.asarray(netlist.impedance(net, values, s)).reshape(-1)
            mag = np.abs(z)
            drawn += 1
            if not np.any(mag > 0):  # a shorted port: no point on the logarithmic |Z| axis
                shorted.append((label, which, k))
                continue
            ok = mag > 0
            style = _style(k, which, opts.case)
            ax_m.plot(f, np.where(ok, mag, np.nan), label=label, **style)
            ax_p.plot(f, np.where(ok, np.degrees(np.angle(z)), np.nan), label=label, **style)
            n += 1
    if not drawn:
        raise ResultsError("--networks", networks, "jobs whose rear strut has an electrical network")
    ax_m.set_xscale("log")
    ax_p.set_xscale("log")
    ax_p.set_xlim(*IMPEDANCE_RANGE_HZ)
    why = "Z = 0 (port shorted): the motor locks the inerter, the strut is the passive damper"
    entries: dict[str, object] = {}
    if n:
        ax_m.set_yscale("log")
        step = 50  # markers every 50 of the 1,000 frequencies, interleaved between the shorted curves
        for i, (label, _, k) in enumerate(shorted):
            kw = {"label": label, "color": f"C{k % 10}", "markevery": (i * step // len(shorted), step)}
            # x in Hz, y a fraction of the axes' height
            ax_m.plot(
                f, np.full_like(f, SHORTED_FLOOR), transform=ax_m.get_xaxis_transform(), **kw, **SHORTED_STYLE
            )
        entries = _entries(ax_m, opts.case, groups)
        if shorted:
            entries[SHORTED_LABEL] = Line2D([], [], color="0.3", **SHORTED_STYLE)
    elif shorted:
        names = ", ".join(
            lab.replace(" (optimised)", "").replace(" (config values)", "") for lab, _, _ in shorted
        )
        centre = {"ha": "center", "va": "center"}
        msg = f"{names}:\n{why}\n(nothing to draw)"
        ax_m.text(0.5, 0.5, msg, transform=ax_m.transAxes, **centre, fontsize=9, wrap=True, bbox=TEXT_BOX)
        ax_m.set_yticks([])
        ax_p.set_yticks([])
        hint = ": --case configured (or both) draws the config's values" if opts.case == "optimised" else ""
        ax_p.text(0.5, 0.5, f"no impedance to draw{hint}", transform=ax_p.transAxes, **centre, fontsize=8)
    ax_m.set_ylabel("|Z| [Ω]")
    ax_p.set_ylabel("phase of Z [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.3)
    which = CASE_LABELS.get(opts.case, "optimised and config values")
    fig.suptitle(f"Impedance of the electrical network, {which}", fontsize=10)
    if n:
        _legend(fig, [ax_m], entries, why if shorted else None)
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
        from suspbench.roadtest import plot_roadtest

        return plot_roadtest(results_dir, path, metrics=metrics)
    if kind == "front":  # two-objective fronts (report/front_plots.py)
        return plot_front(results_dir, path, dpi=dpi)
    res, _ = results.load_view(results_dir)  # a study: its primary route
    fn = {"frequency": plot_frequency, "pulse": plot_pulse, "convergence": plot_convergence}
    fn["impedance"] = plot_impedance
    return fn[kind](res, networks, path, PlotOptions(metrics, condition, case, dpi))

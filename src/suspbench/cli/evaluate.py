"""``suspbench schema``, ``suspbench plan`` and ``suspbench evaluate``.

* ``schema``: the JSON Schema of the config (for editors' completion and checking of YAML).
* ``plan CONFIG [--set ...] [--json]``: the jobs of a config's ``sweep``/``zip`` matrix and their ids.
* ``evaluate CONFIG [--set ...] [--json] [--job ID]``: the passive baseline against the configured strut,
  RMS on ``road`` (exact spectral evaluator) and peak-to-peak on ``pulse`` (time domain). A config with a
  sweep evaluates every job (or the one picked with ``--job``).
"""

from __future__ import annotations

import json
import math
from typing import Annotated, Any

import typer

from suspbench.cli.common import app, print_json, user_errors
from suspbench.errors import UserError

SetOption = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        "-s",
        help="Override a config value: dotted.path=value, e.g. --set road.speed='15 m/s' --set road.class=D.",
    ),
]
ConfigArg = Annotated[str, typer.Argument(help="YAML config file, e.g. configs/bridge_a.yaml.")]

#: Values below this fraction of the largest value of their statistic are numerical zeros (for example
#: the roll of a symmetric car on a pulse that both tracks get): their change % is reported as null.
ZERO_FRACTION = 1e-9


@app.command("schema")
@user_errors
def schema_command() -> None:
    """Print the JSON Schema of the config file format."""
    from suspbench.config.schema import Config

    print_json(Config.model_json_schema(mode="validation"))


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, str):
        return value
    return json.dumps(value, ensure_ascii=False, default=str)


def _table(headers: list[str], rows: list[list[str]], right: set[int] | None = None) -> str:
    right = right or set()
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(headers)]

    def line(cells: list[str]) -> str:
        out = [
            c.rjust(w) if i in right else c.ljust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ]
        return "  ".join(out).rstrip()

    sep = "  ".join("-" * w for w in widths)
    return "\n".join([line(headers), sep, *(line(r) for r in rows)])


@app.command("plan")
@user_errors
def plan_command(
    config: ConfigArg,
    overrides: SetOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print [{job_id, swept}] as JSON.")] = False,
) -> None:
    """List the jobs of a config (its sweep/zip matrix) and their ids, without running them."""
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand

    cfg = load_config(config, overrides or [])
    jobs = expand(cfg)
    if as_json:
        print_json([{"job_id": j.job_id, "swept": j.swept} for j in jobs])
        return
    paths = list(jobs[0].given) if jobs else []
    rows = [[str(i + 1), j.job_id, *(_fmt(j.given[p]) for p in paths)] for i, j in enumerate(jobs)]
    typer.echo(f"{cfg.name}: {len(jobs)} job{'s' if len(jobs) != 1 else ''}")
    typer.echo(_table(["#", "job_id", *paths], rows, right={0}))


# --------------------------------------------------------------------------- evaluate


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def evaluate_experiment(cfg: Any) -> dict[str, dict[str, dict[str, float | None]]]:
    """The ``evaluate --json`` object of one resolved config.

    ``{"passive": {"rms": {...}, "p2p": {...}}, "candidate": {...}, "change_pct": {...}}`` with the eleven
    metric names of :mod:`suspbench.physics.metrics`, in SI; change % is signed (negative = reduction)
    and null where the passive value is a numerical zero.
    """
    from suspbench.config.build import build_experiment
    from suspbench.physics import spectral, timedomain
    from suspbench.physics.metrics import METRICS

    ex = build_experiment(cfg)
    out: dict[str, dict[str, dict[str, float | None]]] = {"passive": {}, "candidate": {}, "change_pct": {}}
    for case, car in (("passive", ex.passive), ("candidate", ex.car)):
        r = spectral.rms(car, ex.road)
        out[case]["rms"] = {m: _finite(float(r[m].reshape(-1)[0])) for m in METRICS}
        p = timedomain.pulse_p2p(car, ex.pulse, ex.pulse_dt)
        out[case]["p2p"] = {m: _finite(float(p[m])) for m in METRICS}
    for stat in ("rms", "p2p"):
        pas, cand = out["passive"][stat], out["candidate"][stat]
        scale = max((abs(v) for v in (*pas.values(), *cand.values()) if v is not None), default=0.0)
        tiny = ZERO_FRACTION * scale
        change: dict[str, float | None] = {}
        for m in METRICS:
            p_, c_ = pas[m], cand[m]
            if p_ is None or c_ is None or abs(p_) <= tiny:
                change[m] = None
            else:
                change[m] = 100.0 * (c_ - p_) / p_
        out["change_pct"][stat] = change
    return out


def _describe(cfg: Any) -> list[str]:
    from suspbench.config.quantities import convert

    r, p, s = cfg.road, cfg.pulse, cfg.suspension
    cls = f"Gd0 = {r.gd0:.4g} m^3" if r.gd0 is not None else f"class {r.road_class}"
    return [
        f"strut: {s.layout_name} layout, network {s.network_name}"
        + (" (" + ", ".join(f"{k} = {v:.6g}" for k, v in s.values.items()) + ")" if s.values else ""),
        f"random road: {r.model}, {cls}, {r.speed:.6g} m/s ({convert(r.speed, 'km/h'):.4g} km/h), "
        f"coherence {r.coherence:g}, scale {r.scale:g}, rear delay {r.rear_delay}",
        f"pulse: {p.shape} {p.height * 1e3:.4g} mm x {p.length:g} m at {p.speed:.6g} m/s "
        f"({convert(p.speed, 'km/h'):.4g} km/h), dt {p.dt * 1e3:g} ms",
    ]


def _metrics_table(res: dict) -> str:
    from suspbench.physics.metrics import METRICS, UNITS

    rows = []
    for stat in ("rms", "p2p"):
        for m in METRICS:
            pas, cand, ch = res["passive"][stat][m], res["candidate"][stat][m], res["change_pct"][stat][m]
            rows.append(
                [
                    stat,
                    m,
                    UNITS[m],
                    "n/a" if pas is None else f"{pas:.5g}",
                    "n/a" if cand is None else f"{cand:.5g}",
                    "-" if ch is None else f"{ch:+.2f}",
                ]
            )
    return _table(["stat", "metric", "unit", "passive", "candidate", "change %"], rows, right={3, 4, 5})


@app.command("evaluate")
@user_errors
def evaluate_command(
    config: ConfigArg,
    overrides: SetOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the metrics as JSON (SI units).")] = False,
    job: Annotated[
        str | None,
        typer.Option("--job", help="With a sweep: evaluate only the job with this id (or id prefix)."),
    ] = None,
) -> None:
    """Evaluate the passive baseline and the configured strut: RMS on `road`, peak-to-peak on `pulse`."""
    from suspbench.config.loader import load_config
    from suspbench.config.sweep import expand

    cfg = load_config(config, overrides or [])
    jobs = expand(cfg)
    if job is not None:
        picked = [j for j in jobs if j.job_id.startswith(job)]
        if len(picked) != 1:
            ids = ", ".join(j.job_id for j in jobs[:10]) + (" ..." if len(jobs) > 10 else "")
            raise UserError("--job", job, f"the id (or a unique prefix) of one job: {ids}")
        jobs = picked
    results = [(j, evaluate_experiment(j.config)) for j in jobs]
    if as_json:
        if len(results) == 1:
            print_json(results[0][1])
        else:
            print_json({"jobs": [{"job_id": j.job_id, "swept": j.swept, **res} for j, res in results]})
        return
    for n, (j, res) in enumerate(results):
        if n:
            typer.echo("")
        swept = ", ".join(f"{p}={_fmt(v)}" for p, v in j.given.items())
        typer.echo(f"{cfg.name} job {j.job_id}" + (f" ({swept})" if swept else ""))
        for line in _describe(j.config):
            typer.echo(f"  {line}")
        typer.echo(_metrics_table(res))

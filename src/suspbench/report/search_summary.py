"""The paper's ranking question answered over the whole class: a REPRODUCTION.md section from SEARCH's data.

The paper ranks six hand-picked networks (claims A1 and S4.x). ``configs/search.yaml`` optimises every
network with one L, one C and at most three R on the same road and objective (SEARCH.md);
:func:`reproduction_section` states, from those results, what the ranking claims become over the whole
class: how many networks beat Table 1's passive strut and the best passive strut (c_r tuned under the
same objective and constraints), by PSO and, where present, by the second route (DE), and what the
paper's improvements shrink to against the tuned damper.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from suspbench.report import ranking, results

__all__ = ["reproduction_section"]


def _pct(x) -> str:
    return f"{round(float(x), 2) + 0.0:+.2f}"  # no "-0.00"


def _cell(frame: pd.DataFrame, layout: str, b: float, constraints: str, cr: str) -> pd.DataFrame:
    return ranking.cell_rows(frame, ranking.Cell(layout, b, constraints, cr, ""))


def _line(frame: pd.DataFrame, other: pd.DataFrame | None, layout: str, b: float, cons: str, cr: str) -> str:
    sel = _cell(frame, layout, b, cons, cr)
    nets = sel[sel["kind"] == "network"]
    if nets.empty:
        return ""
    damper = sel[sel["kind"] == "damper"]
    f_d = float(damper["objective"].iloc[0]) if len(damper) else math.nan
    feas = nets[nets["feasible"].astype(bool)].sort_values("rank")
    best = feas.iloc[0] if len(feas) else None
    n_p, n_d = int(nets["beats_passive"].sum()), int(nets["beats_damper"].sum())
    what = (
        f"best f = {float(best['objective']):.5g} ({best['network']}"
        + (f", = {best['builtin']}" if isinstance(best.get("builtin"), str) else "")
        + f"; {_pct(best['impr_passive_pct'])} % vs Table 1, "
        + f"{_pct(best['impr_damper_pct'])} % vs the best damper)"
        if best is not None
        else "no feasible network"
    )
    text = (
        f"- {layout}, b = {b:g} kg, {'Eq. 15' if cons == 'paper' else 'no constraints'}, c_r "
        f"{'tuned with the network' if cr == 'tuned' else '= Table 1'}: {n_p} of {len(nets)} networks beat "
        f"Table 1's passive strut, {n_d} beat the best passive strut (f = {f_d:.5g}); {what}"
    )
    if other is not None:
        o = _cell(other, layout, b, cons, cr)
        onets = o[o["kind"] == "network"]
        if len(onets):
            both = nets.merge(onets[["network", "beats_damper"]], on="network", suffixes=("", "_2"))
            text += (
                f"; DE: {int(onets['beats_damper'].sum())} beat the best damper, "
                f"{int((both['beats_damper'] & both['beats_damper_2']).sum())} by both routes"
            )
    return text


def _bound_lines(frame: pd.DataFrame) -> list[str]:
    rows = frame[frame["kind"] == "pr_bound"]
    out = []
    for (layout, b, cons, cr), g in rows.groupby(["layout", "b", "constraints", "cr"], sort=False):
        nets = _cell(frame, layout, b, cons, cr)
        nets = nets[(nets["kind"] == "network") & nets["feasible"].astype(bool)]
        best = f"{nets['objective'].min():.7g}" if len(nets) else "none feasible"
        levels = "; ".join(
            f"{r.label}: {r.objective:.7g}{'' if r.feasible else ' (infeasible)'}" for r in g.itertuples()
        )
        out.append(
            f"- {layout}, b = {b:g} kg, {'Eq. 15' if cons == 'paper' else 'no constraints'}, c_r "
            f"{'tuned' if cr == 'tuned' else '= Table 1'}: best network of the search {best}; {levels}"
        )
    return out


def reproduction_section(
    search_dir: str | Path, crosscheck: str | Path | None = None, bound: str | Path | None = None
) -> list[str]:
    """Markdown lines: the ranking claims (A1, S4.x) over the whole class, from ``search_dir``
    (with the second route ``crosscheck`` and the positive-real ``bound`` results when given)."""
    from suspbench.report.search import with_bound

    res = results.load_results(search_dir)
    frame = ranking.ranking_frame(with_bound(res, bound) if bound else res)
    other = ranking.ranking_frame(results.load_results(crosscheck)) if crosscheck else None
    lines = [
        "## The ranking question over the whole class (SEARCH.md)",
        "",
        "Claims A1 and S4.x rank six hand-picked networks, and in our model all six end on the passive "
        "plateau under Eq. 15. `configs/search.yaml` asks the question over every network with one L, one "
        "C and at most three R (65 networks; SEARCH.md has the tables), on the paper's optimisation road, "
        "and judges each against Table 1's passive strut and against the best passive strut (c_r tuned "
        "under the same objective and constraints: Smith & Wang's fair comparison):",
        "",
    ]
    for layout in ("series", "parallel"):
        for b in sorted(set(frame["b"].dropna()), reverse=True):
            for cons in ("paper", "none"):
                for cr in ("Table 1", "tuned"):
                    line = _line(frame, other, layout, b, cons, cr)
                    if line:
                        lines.append(line)
    blines = _bound_lines(frame)
    if blines:
        lines += [
            "",
            "The positive-real bound (`configs/pr_bound.yaml`, README): the best objective over *every* "
            "passive admittance of McMillan degree <= n on the motor terminals (network) or as the whole "
            "rear strut, any topology and number of resistors; an optimised value, so a bound only as far "
            "as the optimiser reaches it:",
            "",
            *blines,
        ]
    series = _cell(frame, "series", 308.0, "none", "Table 1")
    damper = series[series["kind"] == "damper"]
    if len(damper):
        from suspbench.report.claims import paper_eq13

        f_d = float(damper["objective"].iloc[0])
        f_paper = paper_eq13(3, "bridge_a")
        lines += [
            "",
            "What the paper's improvements shrink to: a plain rear damper with c_r tuned (no network) "
            f"reaches f = {f_d:.5g} without Eq. 15, {100 * (5 - f_d) / 5:.2f} % below Table 1's passive car; "
            f"the paper's Table 3 puts bridge (a) at {f_paper:.5g} in Eq. 13's terms "
            f"({100 * (5 - f_paper) / 5:.1f} %). Against that tuned damper "
            "every network with Table 1's c_r is worse, and a network with c_r tuned with it gains the "
            "fraction in the `vs the best damper` figures above. Under Eq. 15 the tuned damper cannot move "
            "from Table 1's c_r (any change worsens one term), so there the gain of a network with c_r "
            "tuned is also its gain over the best damper.",
        ]
    lines += [
        "",
        "Commands: `make search`; `suspbench compare results/search --table ranking`.",
        "",
    ]
    return lines

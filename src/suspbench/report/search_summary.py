"""The paper's ranking question answered over the whole class: a REPRODUCTION.md section from SEARCH's data.

The paper ranks six hand-picked networks (claims A1 and S4.x). ``configs/search.yaml`` optimises every
network with one L, one C and at most three R on the same road and objective (SEARCH.md);
:func:`reproduction_section` states, from those results, what the ranking claims become over the whole
class: how many networks beat Table 1's passive strut and the best passive strut (c_r tuned under the
same objective and constraints), by PSO and, where present, by the second route (DE), and what the
paper's improvements shrink to against the tuned damper.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import product
from pathlib import Path

import pandas as pd

from suspbench.errors import ResultsError
from suspbench.report import ranking, results
from suspbench.report.bound_check import GRID_TOL, bound_grid_frame, rejected_runs
from suspbench.report.claims import load_claims, paper_eq13
from suspbench.report.search import cell_counts, with_bound

__all__ = ["plateau", "plateau_clause", "ranked_networks", "reproduction_section"]


def _pct(x) -> str:
    return f"{round(float(x), 2) + 0.0:+.2f}"  # no "-0.00"


def _cell(frame: pd.DataFrame, layout: str, b: float, constraints: str, cr: str) -> pd.DataFrame:
    return ranking.cell_rows(frame, ranking.Cell(layout, b, constraints, cr, ""))


_WORDS = ("none", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven")


def _word(n: int) -> str:
    return _WORDS[n] if 0 <= n < len(_WORDS) else str(n)


def ranked_networks() -> tuple[str, ...]:
    """The networks the paper's ranking claims rank: claim A1's winner and the others (claims.yaml)."""
    a1 = next(c for c in load_claims() if c["id"] == "A1")
    return (a1["winner"], *a1["others"])


def plateau(paper_frame: pd.DataFrame, networks: tuple[str, ...]) -> dict[str, bool]:
    """Per network of the paper's run (a ranking frame): whether it ends on the passive plateau.

    On the plateau: its best objective lies within the tie tolerance (``ranking.BEAT_TOL``) of the
    passive strut's objective in its cell, i.e. the optimum gains nothing over Table 1's passive car.
    """
    out = {}
    for cell in ranking.cells(paper_frame):
        c = cell_counts(paper_frame, cell)
        for r in c.networks[c.networks["network"].isin(networks)].itertuples():
            out[r.network] = bool(abs(float(r.objective) - c.passive_f) <= ranking.BEAT_TOL)
    return {n: out[n] for n in networks if n in out}


def plateau_clause(paper_frame: pd.DataFrame, networks: tuple[str, ...]) -> str:
    """How many of the ranked networks end on the passive plateau in our run, and under which constraints:
    e.g. "in our model all six end on the passive plateau under Eq. 15"; "" without the run's data."""
    on = plateau(paper_frame, networks)
    if not on:
        return ""
    nets = paper_frame[(paper_frame["kind"] == "network") & paper_frame["network"].isin(list(on))]
    cons = sorted(set(nets["constraints"]))
    where = (
        {"paper": " under Eq. 15", "none": " without constraints"}.get(cons[0], "") if len(cons) == 1 else ""
    )
    k, n = sum(on.values()), len(on)
    ran = "" if n == len(networks) else f" of the {_word(n)} in the run"
    if k == n:
        return f"in our model all {_word(n)}{ran} end on the passive plateau{where}"
    if k == 0:
        return f"in our model none of the {_word(n)}{ran} ends on the passive plateau{where}"
    names = ", ".join(m for m, v in on.items() if v)
    return f"in our model {_word(k)} of the {_word(n)}{ran} ({names}) end on the passive plateau{where}"


def _line(frame: pd.DataFrame, other: pd.DataFrame | None, layout: str, b: float, cons: str, cr: str) -> str:
    c = cell_counts(frame, ranking.Cell(layout, b, cons, cr, ""))
    nets, best, f_d = c.networks, c.best, c.damper_f
    if nets.empty:
        return ""
    n_p, n_d = c.count("beats_passive"), c.count("beats_damper")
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
        cls = g[(g["label"] == ranking.bound_label("network", 2)) & g["gap_to_bound"].notna()]
        gap = (
            f"; best network - the class's bound (network, degree <= 2): {cls['gap_to_bound'].iloc[0]:.2g}"
            if len(cls)
            else ""
        )
        out.append(
            f"- {layout}, b = {b:g} kg, {'Eq. 15' if cons == 'paper' else 'no constraints'}, c_r "
            f"{'tuned' if cr == 'tuned' else '= Table 1'}: best network of the search {best}; {levels}{gap}"
        )
    return out


def _grid_lines(res: results.Results, frame: pd.DataFrame) -> list[str]:
    """The bound values checked on the dense grid (:mod:`suspbench.report.bound_check`), one line."""
    df = bound_grid_frame(res, frame)
    if df.empty:
        return []
    bad = df[df["verdict"] != "agree"]
    text = (
        f'On a second evaluator (the dense frequency grid; SEARCH.md, "Is the bound\'s value right?"), '
        f"{len(df) - len(bad)} of {len(df)} published bound values agree within {GRID_TOL:g}"
    )
    rej = rejected_runs(res)
    if len(rej):
        passive = bool(((rej["grid"] - 5.0).abs() < 1e-9).all())
        text += (
            f"; {len(rej)} bound runs that the grid puts above their exact value by more than that are "
            f"left out ({rej['exact'].min():.7g} to {rej['exact'].max():.7g} by the exact route"
            + (", the passive car on the grid" if passive else "")
            + "; the two evaluators disagree there, docs/evaluators.md)"
        )
    return [text + "."]


def reproduction_section(
    search_dir: str | Path,
    crosscheck: str | Path | None = None,
    bound: str | Path | Sequence[str | Path] | None = None,
    paper_run: results.Results | None = None,
) -> list[str]:
    """Markdown lines: the ranking claims (A1, S4.x) over the whole class, from ``search_dir``
    (with the second route ``crosscheck`` and the positive-real ``bound`` results when given; with the
    paper's run ``paper_run``, the opening says where the ranked networks ended there)."""
    res = results.load_results(search_dir)
    if bound:
        res = with_bound(res, bound, verify=True)
    frame = ranking.ranking_frame(res)
    other = ranking.ranking_frame(results.load_results(crosscheck)) if crosscheck else None
    ranked = ranked_networks()
    clause = ""
    if paper_run is not None:
        try:
            clause = plateau_clause(ranking.ranking_frame(paper_run), ranked)
        except ResultsError:  # results that are not an optimisation run: no statement about them
            clause = ""
    n_search = frame.loc[frame["kind"] == "network", "network"].nunique()
    lines = [
        "## The ranking question over the whole class (SEARCH.md)",
        "",
        f"Claims A1 and S4.x rank {_word(len(ranked))} hand-picked networks"
        + (f", and {clause}" if clause else "")
        + ". `configs/search.yaml` asks the question over every network with one L, one "
        f"C and at most three R ({n_search} networks; SEARCH.md has the tables), on the paper's optimisation "
        "road, and judges each against Table 1's passive strut and against the best passive strut (c_r tuned "
        "under the same objective and constraints: Smith & Wang's fair comparison):",
        "",
    ]
    bs = sorted(set(frame["b"].dropna()), reverse=True)
    cells = product(("series", "parallel"), bs, ("paper", "none"), ("Table 1", "tuned"))
    lines += [line for cell in cells if (line := _line(frame, other, *cell))]
    blines = _bound_lines(frame)
    if blines:
        lines += [
            "",
            "The positive-real bound (`configs/bound.yaml`, BOUND.md): the best objective over *every* "
            "passive admittance of McMillan degree <= n on the motor terminals (network) or as the whole "
            "rear strut, any topology and number of resistors; an optimised value, so a bound only as far "
            "as the optimiser reaches it:",
            "",
            *blines,
            "",
            *_grid_lines(res, frame),
        ]
    series = _cell(frame, "series", 308.0, "none", "Table 1")
    damper = series[series["kind"] == "damper"]
    if len(damper):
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

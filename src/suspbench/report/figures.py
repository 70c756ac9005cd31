"""The figure backend every plot of the reports shares: matplotlib set up for files, and saving.

Deterministic output (no software or date stamps, fixed SVG ids), so a figure regenerated from the same
results has the same bytes.
"""

from __future__ import annotations

from pathlib import Path

from suspbench.errors import ResultsError

#: Resolution of the PNG figures (dots per inch).
DPI = 150
#: The passive car (or the tuned damper's front): dashed black, drawn last, on top, so that curves at the
#: passive plateau cannot hide it.
PASSIVE_STYLE = {"color": "k", "linestyle": (0, (5, 3)), "linewidth": 1.6, "zorder": 10}


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend, or a one-line error naming the plot extra."""
    try:
        import matplotlib
    except ModuleNotFoundError:
        raise ResultsError("plot", "no matplotlib", "the plot extra: pip install 'suspbench[plot]'") from None
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "suspbench"  # deterministic SVG ids
    matplotlib.rcParams["axes.formatter.useoffset"] = False  # no "+5" offsets: values are read directly
    import matplotlib.pyplot as plt

    return plt


def save(fig, out: Path, dpi: int = DPI, tight: bool = True) -> Path:
    """Save ``fig`` to ``out`` (its parent created) without volatile metadata, and close it; ``tight``:
    cropped to what is drawn."""
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"Software": None} if out.suffix == ".png" else {"Date": None}
    if out.suffix == ".svg":
        meta["Creator"] = None
    fig.savefig(out, dpi=dpi, bbox_inches="tight" if tight else None, metadata=meta)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return out

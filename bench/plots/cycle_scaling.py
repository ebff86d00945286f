"""Cycle-count scaling: enumerated counts against trips on log-log axes, beside the appendix estimate."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["plot_cycle_scaling"]


def plot_cycle_scaling(
    trips: Sequence[int],
    cycles: Sequence[int],
    *,
    complete: Sequence[bool] | None = None,
    estimate: tuple[Sequence[int], Sequence[float]] | None = None,
    exponent: float | None = None,
    title: str = "",
    ax=None,
):
    """Log-log plot of cycle counts; incomplete counts (budget hit) as hollow markers (lower bounds).

    Parameters
    ----------
    trips, cycles : sequences
        One point per enumerated timetable.
    complete : sequence of bool, optional
        False where a budget stopped the enumeration (the count is a lower bound).
    estimate : (trips, counts), optional
        The appendix estimate at those sizes, drawn as a line.
    exponent : float, optional
        The fitted log-log exponent, shown in the legend.
    """
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7, 5))
    n = np.asarray(trips, dtype=float)
    c = np.asarray(cycles, dtype=float)
    done = np.ones(n.size, bool) if complete is None else np.asarray(complete, bool)
    pos = c > 0
    lab = "enumerated" + (f" (fit: n^{exponent:.2f})" if exponent is not None else "")
    ax.loglog(n[done & pos], c[done & pos], "o-", color="C0", label=lab)
    if (~done & pos).any():
        ax.loglog(n[~done & pos], c[~done & pos], "o", mfc="none", color="C0", label="budget hit (lower bound)")
    if estimate is not None:
        en, ec = (np.asarray(v, dtype=float) for v in estimate)
        ax.loglog(en[ec > 0], ec[ec > 0], "s--", color="C1", label="appendix estimate")
    ax.set_xlabel("trips n")
    ax.set_ylabel("cycles")
    # label round sizes in plain numbers; minor labels of a short log axis overlap
    lo, hi = (n[pos].min(), n[pos].max()) if pos.any() else (1.0, 10.0)
    ticks = [t for t in (5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000) if lo * 0.8 <= t <= hi * 1.25]
    if ticks:
        ax.set_xticks(ticks)
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return ax

"""Fig. 2 analogue: empty km against trains, every run and the mean +- SEM per method."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from .stats import mean_sem

__all__ = ["plot_empty_km_vs_trains"]


def plot_empty_km_vs_trains(
    runs: Mapping[str, tuple[Sequence[float], Sequence[float]]],
    *,
    bound: float | None = None,
    frontier: Sequence[tuple[int, float, bool]] | None = None,
    frontier_label: str = "proven frontier",
    title: str = "",
    ax=None,
):
    """Scatter each method's runs and draw its mean with standard-error bars.

    Parameters
    ----------
    runs : mapping
        ``label -> (trains, empty_km)``, one pair of equal-length sequences
        per method.
    bound : float, optional
        A proven lower bound on empty km, drawn as a horizontal line.
    frontier : sequence of (trains, empty_km, proven), optional
        The fleet-size frontier, drawn as a line under the runs: filled
        squares where the point is proven optimal, hollow where it has a gap.
    frontier_label : str
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7, 5))
    markers = "osD^v<>Ph*X"
    for i, (label, (trains, empty)) in enumerate(runs.items()):
        if len(trains) != len(empty):
            raise ValueError(f"plot_empty_km_vs_trains: {label!r}: trains and empty_km differ in length")
        if not len(trains):
            continue
        color = f"C{i % 10}"
        ax.scatter(trains, empty, s=14, alpha=0.35, color=color, marker=markers[i % len(markers)])
        mt, st = mean_sem(trains)
        me, se = mean_sem(empty)
        ax.errorbar([mt], [me], xerr=[0 if st != st else st], yerr=[0 if se != se else se], color=color,
                    marker=markers[i % len(markers)], markersize=9, markeredgecolor="black", capsize=4,
                    label=f"{label} (n={len(trains)})")
    if frontier:
        pts = sorted(frontier)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], color="black", linewidth=1.5, zorder=1,
                label=frontier_label)
        for proven in (True, False):
            sel = [p for p in pts if bool(p[2]) == proven]
            if sel:
                ax.scatter([p[0] for p in sel], [p[1] for p in sel], marker="s", s=28, zorder=2,
                           facecolors="black" if proven else "white", edgecolors="black",
                           label=None if proven else "frontier point with a gap")
    if bound is not None:
        ax.axhline(bound, color="black", linestyle="--", linewidth=1, label=f"best bound {bound:g}")
    ax.set_xlabel("trains (cycles)")
    ax.set_ylabel("empty km")
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3)
    if runs or frontier:
        ax.legend(fontsize=8)
    return ax

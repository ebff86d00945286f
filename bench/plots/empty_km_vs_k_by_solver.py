"""Fig. 3 with every subgraph solver: empty km against k, a fitted line and its confidence band per solver."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .stats import LinearFit, confidence_band, linear_fit

__all__ = ["plot_empty_km_vs_k_by_solver"]


def plot_empty_km_vs_k_by_solver(
    runs: Mapping[str, tuple[Sequence[float], Sequence[float]]],
    *,
    level: float = 0.95,
    title: str = "",
    ax=None,
):
    """Per solver: every run (dots, spread a little in k), the mean per k, the least-squares line and its band.

    Parameters
    ----------
    runs : mapping
        ``solver -> (k, empty_km)``, one pair of equal-length sequences per solver.
    level : float
        Confidence level of the band of each fitted line (pointwise, 0.95).

    Returns
    -------
    (matplotlib.axes.Axes, dict of LinearFit)
        The fits of the solvers with at least three runs at two or more k.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8, 5.5))
    fits: dict[str, LinearFit] = {}
    names = list(runs)
    width = 0.6
    for i, name in enumerate(names):
        k, y = (np.asarray(v, dtype=float) for v in runs[name])
        if k.shape != y.shape:
            raise ValueError(f"plot_empty_km_vs_k_by_solver: {name!r}: k and empty_km differ in length")
        if not k.size:
            continue
        color = f"C{i % 10}"
        shift = (i - (len(names) - 1) / 2) * width / max(len(names), 1)
        ax.scatter(k + shift, y, s=6, alpha=0.25, color=color)
        ks = np.unique(k)
        ax.plot(ks + shift, [y[k == v].mean() for v in ks], "o", color=color, markersize=4, markeredgecolor="black",
                markeredgewidth=0.4)
        if k.size >= 3 and np.ptp(k) > 0:
            fit = linear_fit(k, y)
            fits[name] = fit
            xs = np.linspace(k.min(), k.max(), 60)
            f, lo, hi = confidence_band(k, y, xs, level)
            ax.plot(xs, f, color=color, label=f"{name}: slope {fit.slope:.3g}, p = {fit.p_value:.2g}, "
                                              f"$R^2$ = {fit.r2:.3f} (n = {fit.n})")
            ax.fill_between(xs, lo, hi, color=color, alpha=0.15, linewidth=0)
        else:
            ax.plot([], [], "o", color=color, label=f"{name} (n = {k.size})")
    ax.set_xlabel("subgraph size k")
    ax.set_ylabel("empty km")
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, title=f"least squares, {level:.0%} band", title_fontsize=7)
    return ax, fits

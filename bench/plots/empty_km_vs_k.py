"""Fig. 3 analogue: empty km against subgraph size k, with a linear fit."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .stats import LinearFit, linear_fit

__all__ = ["plot_empty_km_vs_k"]


def plot_empty_km_vs_k(k: Sequence[float], empty_km: Sequence[float], *, title: str = "", ax=None):
    """Scatter empty km against k and draw the least-squares line with slope, p and R^2.

    Returns
    -------
    (matplotlib.axes.Axes, LinearFit or None)
        The fit is None with fewer than two distinct k.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7, 5))
    k = np.asarray(k, dtype=float)
    y = np.asarray(empty_km, dtype=float)
    ax.scatter(k, y, s=14, alpha=0.5, label="runs")
    fit: LinearFit | None = None
    if k.size >= 2 and np.ptp(k) > 0:
        fit = linear_fit(k, y)
        xs = np.linspace(k.min(), k.max(), 50)
        ax.plot(xs, fit.intercept + fit.slope * xs, color="C3",
                label=f"fit: slope {fit.slope:.3g}, p = {fit.p_value:.2g}, $R^2$ = {fit.r2:.3f}")
    ax.set_xlabel("subgraph size k")
    ax.set_ylabel("empty km")
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return ax, fit

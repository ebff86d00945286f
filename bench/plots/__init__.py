"""Plot functions of the reports, one per module; each takes ``ax=None`` and returns the axes.

The functions take plain arrays (not records), so they can be reused on any
data; :mod:`rsbench.report` feeds them from sweep records.
"""

from .cycle_scaling import plot_cycle_scaling
from .empty_km_vs_k import plot_empty_km_vs_k
from .empty_km_vs_k_by_solver import plot_empty_km_vs_k_by_solver
from .empty_km_vs_trains import plot_empty_km_vs_trains
from .stats import LinearFit, confidence_band, linear_fit, mean_sem

__all__ = [
    "plot_empty_km_vs_trains",
    "plot_empty_km_vs_k",
    "plot_empty_km_vs_k_by_solver",
    "confidence_band",
    "plot_cycle_scaling",
    "mean_sem",
    "linear_fit",
    "LinearFit",
]

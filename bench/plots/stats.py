r"""The statistics the reports print: mean with standard error, and a linear fit.

:func:`mean_sem` gives :math:`\bar x` and :math:`s/\sqrt{n}` with the sample
standard deviation :math:`s` (``ddof=1``); :func:`linear_fit` wraps
``scipy.stats.linregress`` (least squares :math:`y = a + bx`, two-sided
p-value of the t-test of :math:`b = 0` with :math:`n - 2` degrees of freedom,
:math:`R^2 = r^2`); :func:`confidence_band` the pointwise confidence band of
the fitted line, :math:`\hat y(x) \pm t_{n-2,(1+\gamma)/2}\, s
\sqrt{1/n + (x - \bar x)^2 / S_{xx}}` with the residual standard error
:math:`s` and :math:`S_{xx} = \sum (x_i - \bar x)^2`.

Examples
--------
>>> mean_sem([1.0, 2.0, 3.0])
(2.0, 0.5773502691896258)
>>> fit = linear_fit([0, 1, 2, 3], [1, 3, 5, 7])
>>> round(fit.slope, 12), round(fit.intercept, 12), round(fit.r2, 12)
(2.0, 1.0, 1.0)
>>> mean_sem([])
Traceback (most recent call last):
...
ValueError: mean_sem: expected at least one value
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["mean_sem", "linear_fit", "LinearFit", "confidence_band"]


def mean_sem(values) -> tuple[float, float]:
    """Mean and standard error of the mean (``nan`` SEM for a single value)."""
    x = np.asarray(list(values), dtype=float)
    if x.size == 0:
        raise ValueError("mean_sem: expected at least one value")
    if x.size == 1:
        return float(x[0]), math.nan
    return float(x.mean()), float(x.std(ddof=1) / math.sqrt(x.size))


@dataclass(frozen=True)
class LinearFit:
    """Least-squares line ``y = intercept + slope * x`` with its test statistics."""

    slope: float
    intercept: float
    r2: float
    p_value: float
    stderr: float
    n: int

    def describe(self) -> str:
        return f"slope {self.slope:.4g} +- {self.stderr:.2g}, p = {self.p_value:.2g}, R^2 = {self.r2:.3f}, n = {self.n}"


def linear_fit(x, y) -> LinearFit:
    """``scipy.stats.linregress`` of ``y`` on ``x``; needs two distinct x values."""
    from scipy.stats import linregress

    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    if xa.shape != ya.shape or xa.ndim != 1:
        raise ValueError(f"linear_fit: x and y must be 1-d of one length, got {xa.shape} and {ya.shape}")
    if xa.size < 2 or np.ptp(xa) == 0:
        raise ValueError("linear_fit: need at least two distinct x values")
    r = linregress(xa, ya)
    return LinearFit(float(r.slope), float(r.intercept), float(r.rvalue**2), float(r.pvalue), float(r.stderr),
                     int(xa.size))


def confidence_band(x, y, xs, level: float = 0.95) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The least-squares line of ``y`` on ``x`` at ``xs`` and its pointwise ``level`` confidence band.

    Returns ``(fit, lower, upper)`` at ``xs`` (module docstring); needs three
    points and two distinct x values.

    >>> f, lo, hi = confidence_band([0, 1, 2, 3], [1.0, 2.9, 5.2, 6.9], [0.0, 1.5])
    >>> bool(np.all(lo < f) and np.all(f < hi)), round(float(f[1]), 6)
    (True, 4.0)
    """
    from scipy.stats import t as student_t

    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    if xa.size < 3:
        raise ValueError("confidence_band: need at least three points")
    if not 0 < level < 1:
        raise ValueError(f"confidence_band: level: expected 0 < level < 1, got {level!r}")
    fit = linear_fit(xa, ya)
    xs = np.asarray(xs, dtype=float)
    yhat = fit.intercept + fit.slope * xs
    resid = ya - (fit.intercept + fit.slope * xa)
    s = math.sqrt(float(resid @ resid) / (xa.size - 2))
    sxx = float(((xa - xa.mean()) ** 2).sum())
    half = student_t.ppf((1 + level) / 2, xa.size - 2) * s * np.sqrt(1 / xa.size + (xs - xa.mean()) ** 2 / sxx)
    return yhat, yhat - half, yhat + half

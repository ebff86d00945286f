"""rsbench: a benchmark suite for rolling stock planning.

The package maps the repository's fixed top level onto one namespace:
``rsbench.instances``, ``rsbench.formulations``, ``rsbench.solvers``, and
this package (``bench/``: the command line, sweeps, reports).
"""

__version__ = "0.1.0"

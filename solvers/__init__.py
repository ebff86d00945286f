"""Algorithms that turn an instance into a plan inside one Result type."""

from .registry import METHODS, SUBGRAPH_SOLVERS, Availability, UnknownNameError, availability
from .result import Result, Status, relative_gap

__all__ = [
    "METHODS",
    "SUBGRAPH_SOLVERS",
    "Availability",
    "UnknownNameError",
    "availability",
    "Result",
    "Status",
    "relative_gap",
]

"""The problem as mathematics: cycle pools, plans and their validator, the
set-partitioning / packing model, the implicit conflict graph, the QUBO."""

from .plan import Cycle, EmptyLeg, Plan, PlanFormatError
from .pool import CyclePool
from .subgraph import Subgraph, SubgraphSolution

__all__ = ["Cycle", "EmptyLeg", "Plan", "PlanFormatError", "CyclePool", "Subgraph", "SubgraphSolution"]

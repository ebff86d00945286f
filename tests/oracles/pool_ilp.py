"""The least empty km of a complete plan by an ILP over the full mode-2 pool (scipy ``milp``).

It knows nothing of the time-space network: every cycle of the mode-2
enumeration is a column with its empty km as cost, every trip a row = 1,
and with ``fleet`` one more row ``sum x = fleet``.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import csc_matrix, vstack

from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.setpartition import ilp_arrays


def pool_optimum(inst, fleet: int | None = None) -> int | None:
    """Least empty km over complete plans (of ``fleet`` trains), None when there is none."""
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    a = ilp_arrays(pool, "partitioning")
    A = csc_matrix((np.ones(len(a.index)), a.index, a.start), shape=(a.n_rows, a.n_cols))
    b = np.ones(a.n_rows)
    if fleet is not None:
        A = vstack([A, csc_matrix(np.ones((1, a.n_cols)))]).tocsc()
        b = np.append(b, float(fleet))
    c = np.asarray(pool.empty_km, dtype=float)
    res = milp(c, constraints=LinearConstraint(A, b, b), integrality=np.ones(len(c)), bounds=Bounds(0, 1))
    return int(round(res.fun)) if res.status == 0 else None

"""The measured distribution of a transpiled (routed) circuit, the slow obvious way.

Remove the final measurements, take qiskit's exact ``Statevector`` of the
physical circuit, and marginalise it onto the physical qubits that the
measurements read, in classical-bit order. Whatever layout, SWAPs or final
permutation the transpiler chose, this is what a noiseless device would
sample: index ``b`` has bit ``i`` = classical bit ``i``.
"""

import numpy as np


def routed_probabilities(tc) -> np.ndarray:
    from qiskit.quantum_info import Statevector

    clbit_to_qubit = {}
    for inst in tc.data:
        if inst.operation.name == "measure":
            clbit_to_qubit[tc.find_bit(inst.clbits[0]).index] = tc.find_bit(inst.qubits[0]).index
    qargs = [clbit_to_qubit[c] for c in range(len(clbit_to_qubit))]
    bare = tc.remove_final_measurements(inplace=False)
    return np.asarray(Statevector(bare).probabilities(qargs=qargs))

"""``k`` equal registers of ``b`` qubits, each split into the paper's four groups: the register
layout of a joint decision of ``k`` agents over ``2^b`` options each (for
:func:`~hqcnbv.quantum.registers.build_register_ansatz`)."""

from __future__ import annotations

from hqcnbv.foundation.validation import check_int
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.registers import RegisterLayout

__all__ = ["uniform_layout"]


def uniform_layout(n_registers: int, bits: int) -> RegisterLayout:
    """``n_registers`` registers of ``bits`` qubits, register ``r`` on qubits ``r bits .. r bits +
    bits - 1``, each split into the groups dir, dist, adj, orient as evenly as possible (the
    first groups one qubit larger; ``bits >= 4``: every group needs a qubit)."""
    check_int(n_registers, "n_registers", minimum=1)
    check_int(bits, "bits", minimum=4)
    d, t, a, o = (bits // 4 + (1 if g < bits % 4 else 0) for g in range(4))
    lay = QubitLayout(dir_size=d, dist_size=t, adj_size=a, orient_size=o)
    return RegisterLayout((lay,) * n_registers)

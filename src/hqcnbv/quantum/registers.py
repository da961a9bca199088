"""Variational circuits on ``k`` registers of sizes ``s_i``: the parameter-centric ansatz per
register, with or without entanglers between the registers (the circuit in
:func:`build_register_ansatz`'s Notes).
"""

from __future__ import annotations

from dataclasses import dataclass

from qiskit.circuit import ParameterVector, QuantumCircuit

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import check_circuit
from hqcnbv.foundation.validation import check_choice, check_int
from hqcnbv.quantum.ansatz import Ansatz, Block, emit_blocks, inter_pairs, intra_pairs
from hqcnbv.quantum.encoding import QubitLayout

__all__ = ["ENTANGLERS", "RegisterLayout", "code_layout", "register_pairs",
           "build_register_ansatz", "register_of"]

ENTANGLERS: tuple[str, ...] = ("inter", "intra", "none")
"""CNOT structure of a register ansatz (:func:`build_register_ansatz`'s Notes)."""


def code_layout(position_bits: int, heading_bits: int) -> QubitLayout:
    """A register's groups for a (position, heading) code: the position bits split over
    ``dir``, ``dist``, ``adj`` (most significant first, ``dir`` the largest), ``orient`` the
    heading bits (the objective formulation's reading of the paper's groups)."""
    check_int(position_bits, "position_bits", minimum=3)
    check_int(heading_bits, "heading_bits", minimum=1)
    a = position_bits // 3
    extra = position_bits - 3 * a
    return QubitLayout(dir_size=a + (1 if extra > 0 else 0),
                       dist_size=a + (1 if extra > 1 else 0), adj_size=a,
                       orient_size=heading_bits)


@dataclass(frozen=True)
class RegisterLayout:
    """``k`` registers, each a :class:`QubitLayout`, on consecutive qubits.

    Attributes
    ----------
    layouts : tuple of QubitLayout
        Register ``r``'s groups (local qubit numbers).

    Notes
    -----
    Register ``r`` holds qubits ``offset_r .. offset_r + s_r - 1`` (``offset_0 = 0``, registers
    consecutive), each register a :class:`~hqcnbv.quantum.encoding.QubitLayout` (groups ``dir``,
    ``dist``, ``adj``, ``orient``) shifted by its offset.
    """

    layouts: tuple[QubitLayout, ...]

    def __post_init__(self) -> None:
        if not self.layouts:
            raise ConfigError("needs at least one register", field="layouts")

    @property
    def n_registers(self) -> int:
        return len(self.layouts)

    @property
    def offsets(self) -> tuple[int, ...]:
        """First qubit of each register."""
        out, q = [], 0
        for lay in self.layouts:
            out.append(q)
            q += lay.n_qubits
        return tuple(out)

    @property
    def n_qubits(self) -> int:
        return sum(lay.n_qubits for lay in self.layouts)

    @property
    def registers(self) -> tuple[tuple[int, ...], ...]:
        """The qubits of each register."""
        return tuple(tuple(range(o, o + lay.n_qubits))
                     for o, lay in zip(self.offsets, self.layouts, strict=True))

    @property
    def groups(self) -> dict[str, tuple[int, ...]]:
        """``"r{r}.{group}"`` -> global qubits, register by register, groups in order."""
        return {f"r{r}.{g}": tuple(o + q for q in qs)
                for r, (o, lay) in enumerate(zip(self.offsets, self.layouts, strict=True))
                for g, qs in lay.groups.items()}

    @property
    def sizes(self) -> dict[str, int]:
        return {k: len(v) for k, v in self.groups.items()}

    def starts_of(self, r: int) -> dict[str, int]:
        """Global first qubit of each group of register ``r``."""
        o = self.offsets[r]
        return {g: o + s for g, s in self.layouts[r].starts.items()}


def register_of(layout: RegisterLayout, qubit: int) -> int:
    """The register holding ``qubit``."""
    for r, qs in enumerate(layout.registers):
        if qubit in qs:
            return r
    raise ConfigError(f"qubit {qubit} is not in the layout", field="qubit")


def register_pairs(layout: RegisterLayout, entanglers: str,
                   layer: int) -> tuple[tuple[int, int], ...]:
    """The ``(control, target)`` CNOTs of layer ``layer`` (1-based), in order."""
    check_choice(entanglers, "entanglers", ENTANGLERS)
    if entanglers == "none":
        return ()
    out: list[tuple[int, int]] = []
    for o, lay in zip(layout.offsets, layout.layouts, strict=True):
        for c, t in (*intra_pairs(lay), *inter_pairs(lay, layer)):
            out.append((o + c, o + t))
    if entanglers == "inter":
        for r in range(layout.n_registers - 1):
            a, b = layout.starts_of(r), layout.starts_of(r + 1)
            for g in a:
                out.append((a[g], b[g]) if layer % 2 else (b[g], a[g]))
    return tuple(out)


def build_register_ansatz(layout: RegisterLayout, *, entanglers: str = "inter",
                          layers: int = 2) -> Ansatz:
    """The register ansatz of the Notes (an :class:`Ansatz`, ``variant`` =
    ``"R-" + entanglers``, ``order="ry-ent-rx"``).

    Notes
    -----
    Per layer ``l = 1 .. L`` (the structure of :mod:`hqcnbv.quantum.ansatz`): ``R_y`` on every
    qubit; the CNOTs; ``R_x`` on every qubit, after ``H`` on every qubit. The CNOTs of a layer
    (:func:`register_pairs`), by :data:`ENTANGLERS`:

    - ``"inter"``: in every register, the paper's FA entanglers (intra-group chains, then the
      inter-group CNOTs of :func:`~hqcnbv.quantum.ansatz.inter_pairs` of layer ``l``); then, for
      every pair of consecutive registers ``r, r + 1`` and every group ``g`` in order,
      ``CNOT(l_g^r, l_g^{r+1})`` in odd layers and ``CNOT(l_g^{r+1}, l_g^r)`` in even ones
      (``l_g^r`` the first qubit of group ``g`` of register ``r``): the registers exchange
      information in both directions every two layers, group with like group;
    - ``"intra"``: the per-register FA entanglers only (no gate joins two registers: the state
      is a product over the registers);
    - ``"none"``: no CNOT (the NE variant on every register: a product over the qubits).

    Parameter order: as in :mod:`hqcnbv.quantum.ansatz` (``P = 2 n L``; per layer the ``n``
    ``R_y`` angles, qubit 0 first, then the ``n`` ``R_x`` angles), over all ``n = sum s_i``
    qubits, so a register ansatz runs on every engine (and the compiled kernel) as it is.
    """
    check_choice(entanglers, "entanglers", ENTANGLERS)
    check_int(layers, "layers", minimum=1)
    n = layout.n_qubits
    check_circuit(n, layers)
    theta = ParameterVector("θ", 2 * n * layers)
    qc = QuantumCircuit(n, name=f"HQC-R-{entanglers}")
    blocks: list[Block] = [Block("h")]
    for q in range(n):
        qc.h(q)
    for layer in range(1, layers + 1):
        base = (layer - 1) * 2 * n
        ry = Block("ry", params=tuple(base + q for q in range(n)), layer=layer)
        rx = Block("rx", params=tuple(base + n + q for q in range(n)), layer=layer)
        pairs = register_pairs(layout, entanglers, layer)
        seq = [ry, Block("cx", pairs=pairs, layer=layer), rx] if pairs else [ry, rx]
        emit_blocks(qc, theta, seq, blocks)
    return Ansatz(layout=layout, variant=f"R-{entanglers}",  # type: ignore[arg-type]
                  layers=layers, order="ry-ent-rx", circuit=qc, parameters=theta,
                  blocks=tuple(blocks))

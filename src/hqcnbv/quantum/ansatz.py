"""The parameter-centric variational ansatz (paper section 4.2.2) and its ablation variants; the
circuit and the parameter order are in :func:`build_ansatz`'s Notes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.circuit import ParameterVector, QuantumCircuit

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import check_circuit
from hqcnbv.foundation.validation import check_int, check_real
from hqcnbv.quantum.encoding import QubitLayout

__all__ = [
    "ANSATZ_VARIANTS",
    "ANSATZ_ORDERS",
    "Block",
    "Ansatz",
    "build_ansatz",
    "emit_blocks",
    "intra_pairs",
    "inter_pairs",
    "layer_pairs",
    "initial_parameters",
]

ANSATZ_VARIANTS: tuple[str, ...] = ("FA", "NE", "IG", "EG")
"""Full architecture, non-entangled, intra-group only, inter-group only (paper section 6.1)."""

ANSATZ_ORDERS: tuple[str, ...] = ("ry-ent-rx", "rx-ent-ry")


@dataclass(frozen=True)
class Block:
    """One step of the compact gate description used by the fast simulator.

    Attributes
    ----------
    kind : str
        ``"h"`` (Hadamard on every qubit), ``"ry"`` / ``"rx"`` (one rotation per qubit),
        ``"cx"`` (CNOTs applied in the order of ``pairs``).
    params : tuple of int
        For ``"ry"``/``"rx"``: the parameter index of qubit ``q`` is ``params[q]``.
    pairs : tuple of (int, int)
        For ``"cx"``: ``(control, target)`` pairs, in application order.
    layer : int
        Layer number (1-based), 0 for the initial Hadamards.
    scale : float
        The rotation angle is ``scale * theta[params[q]]`` (1 for every ansatz of this module;
        QAOA's mixer ``exp(-i beta X) = R_x(2 beta)`` has 2). A ``"cost"`` block (QAOA's
        ``exp(-i scale theta[params[0]] H_J)``, :mod:`hqcnbv.quantum.qaoa`) has one parameter.
    """

    kind: str
    params: tuple[int, ...] = ()
    pairs: tuple[tuple[int, int], ...] = ()
    layer: int = 0
    scale: float = 1.0


@dataclass(frozen=True)
class Ansatz:
    """A built ansatz.

    Attributes
    ----------
    layout : QubitLayout
    variant : str
        One of :data:`ANSATZ_VARIANTS`.
    layers : int
        ``L``.
    order : str
        One of :data:`ANSATZ_ORDERS`.
    circuit : QuantumCircuit
        The parameterised circuit (no measurements); its parameters are ``parameters``,
        in order.
    parameters : ParameterVector
        ``theta`` of length ``n_params``.
    blocks : tuple of Block
        The same circuit as a compact gate list (see :class:`Block`).
    """

    layout: QubitLayout
    variant: str
    layers: int
    order: str
    circuit: QuantumCircuit
    parameters: ParameterVector
    blocks: tuple[Block, ...]

    @property
    def n_qubits(self) -> int:
        """Number of qubits ``n``."""
        return self.layout.n_qubits

    @property
    def n_params(self) -> int:
        """``P = 2 n L``."""
        return 2 * self.layout.n_qubits * self.layers

    def cnot_pairs(self, layer: int) -> tuple[tuple[int, int], ...]:
        """The ``(control, target)`` CNOT pairs of layer ``layer`` (1-based), in order."""
        return tuple(p for b in self.blocks if b.kind == "cx" and b.layer == layer
                     for p in b.pairs)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable description (not the circuit)."""
        d: dict[str, Any] = {"q_p": self.layout.q_p, "variant": self.variant,
             "layers": self.layers, "order": self.order, "n_qubits": self.n_qubits,
             "n_params": self.n_params}
        if self.layout.q_p is None:  # not the paper's shape: say its group sizes
            d["group_sizes"] = dict(self.layout.sizes)
        return d


def intra_pairs(layout: QubitLayout) -> tuple[tuple[int, int], ...]:
    """Intra-group linear chains: ``CNOT(i, i+1)`` inside each group, ascending."""
    return tuple((q, q + 1) for qs in layout.groups.values() for q in qs[:-1])


def inter_pairs(layout: QubitLayout, layer: int) -> tuple[tuple[int, int], ...]:
    """Inter-group CNOTs of layer ``layer`` (1-based) per the paper's equation."""
    s = layout.starts
    if layer % 2 == 0:
        return ((s["dir"], s["adj"]), (s["dist"], s["adj"]), (s["dir"], s["orient"]))
    return ((s["orient"], s["dir"]), (s["adj"], s["dist"]), (s["adj"], s["dir"]))


def layer_pairs(layout: QubitLayout, variant: str,
                layer: int) -> tuple[tuple[int, int], ...]:
    """All CNOT pairs of a layer for a variant: intra chains first, then inter-group."""
    _check_variant(variant)
    out: tuple[tuple[int, int], ...] = ()
    if variant in ("FA", "IG"):
        out += intra_pairs(layout)
    if variant in ("FA", "EG"):
        out += inter_pairs(layout, layer)
    return out


def _check_variant(variant: str) -> None:
    if variant not in ANSATZ_VARIANTS:
        raise ConfigError(f"unknown ansatz variant {variant!r} (known: "
                          f"{', '.join(ANSATZ_VARIANTS)})", field="variant")


def emit_blocks(qc: QuantumCircuit, theta: ParameterVector, seq: list[Block],
                blocks: list[Block]) -> None:
    """Append the gates of ``seq`` to ``qc`` (``R_y``/``R_x`` on qubit ``q`` with parameter
    ``theta[params[q]]``, or the block's CNOT pairs) and record the blocks in ``blocks``."""
    for b in seq:
        blocks.append(b)
        if b.kind == "cx":
            for c, t in b.pairs:
                qc.cx(c, t)
        else:
            gate = qc.ry if b.kind == "ry" else qc.rx
            for q, k in enumerate(b.params):
                gate(theta[k], q)


def build_ansatz(layout: QubitLayout | None = None, *, variant: str = "FA",
                 layers: int = 5,
                 order: str = "ry-ent-rx", barriers: bool = False) -> Ansatz:
    """Build the ansatz circuit and its compact description.

    Parameters
    ----------
    layout : QubitLayout, optional
        Default ``QubitLayout()`` (the paper's 10 qubits); any group sizes.
    variant : str
        ``"FA"`` (default), ``"NE"``, ``"IG"`` or ``"EG"``.
    layers : int
        Number of layers ``L`` (paper: 5), at least 1.
    order : str
        ``"ry-ent-rx"`` (default, the paper's text) or ``"rx-ent-ry"``.
    barriers : bool
        Put barriers between layers (drawing only; no effect on the state).

    Returns
    -------
    Ansatz

    Notes
    -----
    Circuit, for layers numbered ``l = 1 .. L`` as in the paper (so the first layer is **odd**):

    1. ``H`` on every qubit: ``|+>^n``.
    2. For each layer ``l``:

       a. ``R_y(theta)`` on every qubit (the paper's ``U_rot``, grouped by parameter group);
       b. intra-group linear CNOT chains (variants FA, IG): for each group in the order
          dir, dist, adj, orient, ``CNOT(i, i+1)`` for ``i = l_g .. l_g + n_g - 2``, applied in
          ascending ``i`` (the usual "linear" chain; the paper's product does not fix the order);
       c. inter-group CNOTs (variants FA, EG), exactly the paper's equation with
          ``CNOT(a, b)`` = control ``a``, target ``b``:

          - ``l % 2 == 0``: ``CNOT(l_dir, l_adj)``, ``CNOT(l_dist, l_adj)``,
            ``CNOT(l_dir, l_orient)``
          - ``l % 2 != 0``: ``CNOT(l_orient, l_dir)``, ``CNOT(l_adj, l_dist)``,
            ``CNOT(l_adj, l_dir)``

          (within each case no qubit is both a control and a target, so the three commute);
       d. ``R_x(theta)`` on every qubit.

       NE has no CNOT at all. The paper writes ``U_l = U_rot . U_ent . U_rx`` but says in the
       text that R_x is "the final component in each layer"; the default ``order="ry-ent-rx"``
       follows the text (the R_y block acts first). ``order="rx-ent-ry"`` reads the product as an
       operator product (R_x acts first) for comparison.

    Parameter order (``P = 2 n L``, 100 for the paper's 10 qubits and 5 layers): layer by layer,
    first the ``n`` R_y angles (qubit 0 .. n-1), then the ``n`` R_x angles; i.e. R_y of qubit
    ``q`` in layer ``l`` is ``theta[(l-1)*2n + q]`` and its R_x is ``theta[(l-1)*2n + n + q]``,
    whatever the ``order``.
    """
    layout = layout or QubitLayout()
    _check_variant(variant)
    check_int(layers, "layers", minimum=1)
    check_circuit(layout.n_qubits, layers)
    if order not in ANSATZ_ORDERS:
        raise ConfigError(f"unknown order {order!r} (known: {', '.join(ANSATZ_ORDERS)})",
                          field="order")
    n = layout.n_qubits
    theta = ParameterVector("θ", 2 * n * layers)
    qc = QuantumCircuit(n, name=f"HQC-{variant}")
    blocks: list[Block] = [Block("h")]
    for q in range(n):
        qc.h(q)
    for layer in range(1, layers + 1):
        if barriers:
            qc.barrier()
        base = (layer - 1) * 2 * n
        ry = Block("ry", params=tuple(base + q for q in range(n)), layer=layer)
        rx = Block("rx", params=tuple(base + n + q for q in range(n)), layer=layer)
        pairs = layer_pairs(layout, variant, layer)
        seq = [ry] if order == "ry-ent-rx" else [rx]
        if pairs:
            seq.append(Block("cx", pairs=pairs, layer=layer))
        seq.append(rx if order == "ry-ent-rx" else ry)
        emit_blocks(qc, theta, seq, blocks)
    return Ansatz(layout=layout, variant=variant, layers=layers, order=order, circuit=qc,
                  parameters=theta, blocks=tuple(blocks))


def initial_parameters(ansatz: Ansatz, rng: np.random.Generator | int | None, *,
                       scale: float = 0.1, distribution: str = "normal") -> NDArray[np.float64]:
    """Starting parameters for the optimiser.

    The default draws small angles ``N(0, scale^2)`` [rad]. At ``theta = 0`` every rotation is
    the identity and CNOTs leave ``|+>^n`` unchanged, so the start is close to the uniform
    superposition: an unbiased prior over all viewpoints (the paper initialises in
    ``|+>^n`` and does not say how theta_0 is drawn), and far from the flat landscape of fully
    random deep circuits. ``distribution="uniform"`` draws ``U[-pi, pi)`` instead (``scale``
    ignored).

    Parameters
    ----------
    ansatz : Ansatz
    rng : Generator or seed
        Normalised with ``np.random.default_rng``.
    scale : float
        Standard deviation of the normal draw [rad].
    distribution : str
        ``"normal"`` or ``"uniform"``.

    Returns
    -------
    ndarray of float, shape (n_params,)
    """
    gen = np.random.default_rng(rng)
    if distribution == "normal":
        check_real(scale, "scale", low=0.0)
        return gen.normal(0.0, scale, size=ansatz.n_params)
    if distribution == "uniform":
        return gen.uniform(-np.pi, np.pi, size=ansatz.n_params)
    raise ConfigError(f"unknown distribution {distribution!r} (known: normal, uniform)",
                      field="distribution")

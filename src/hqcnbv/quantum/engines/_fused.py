"""The gate tape of :mod:`hqcnbv.quantum.engines._adjoint` run in cache-blocked passes (the
``statevector`` engine's fast path at or above its ``fusion_threshold`` qubits): the forward
run, its energy and the exact adjoint gradient, with the passes of
:mod:`hqcnbv.quantum.engines._fused_kernel` (:class:`FusedTape`'s Notes).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hqcnbv.quantum.engines import _fused_kernel as fk
from hqcnbv.quantum.engines._adjoint import Tape, _phase
from hqcnbv.quantum.engines._kernel import _product_state

__all__ = ["FusedTape", "FUSION_THRESHOLD", "BLOCK_QUBITS"]

FUSION_THRESHOLD = 17
"""Default of the ``statevector`` engine's ``fusion_threshold``: the fast path runs from this
many qubits on. Below it every result is that of the per-gate kernels, bit for bit (the stored
runs use at most 16 qubits); at and above it results agree with them to rounding."""
BLOCK_QUBITS = 13
"""``L``: a block holds ``2^L`` amplitudes (128 KiB of real and imaginary parts per state;
the backward pass holds two states, within a 512 KiB L2 cache)."""
RUN_QUBITS = 9
"""``m``: the contiguous run of a high pass's block is ``2^m`` amplitudes (vectorised; long
enough that the per-run overhead does not count)."""

_H, _RY, _RX, _PERM, _PHASE = 0, 1, 2, 3, 4


class FusedTape:
    """A tape cut into layers and cache-blocked passes (Notes).

    Parameters
    ----------
    tape : Tape
    block_qubits, run_qubits : int
        ``L`` and ``m`` (:data:`BLOCK_QUBITS`, :data:`RUN_QUBITS`; smaller ones let small
        tapes exercise every kind of pass in tests).

    Notes
    -----
    A *layer* is a maximal run of consecutive single-qubit gates on distinct qubits; its gates
    commute, so it may be applied in any order: its gates on qubits ``q < L`` in one low pass,
    the others in high passes of at most ``L - m`` qubits (:mod:`._fused_kernel`). Permutations
    and phases are passes of their own; the gate layers before the first of them act on
    ``|0...0>`` and are made as one product state. The forward run keeps the state at the end
    of every parametrised layer (a run up to a permutation whose last layer is kept is made in
    that layer's slot: no copy), and the adjoint sweep (:func:`adjoint_gradient
    <hqcnbv.quantum.engines._adjoint.adjoint_gradient>`'s Notes) takes each layer's terms from
    the adjoint state and that kept state, then un-applies the layer to the adjoint state only
    (:meth:`backward`); the first parametrised layer is not un-applied, and nothing before it is
    walked. The per-amplitude arithmetic is the per-gate kernels', but gates within a layer
    are reordered and sums are taken per block: results equal the per-gate kernels' to
    rounding, not bit for bit.
    """

    def __init__(self, tape: Tape, *, block_qubits: int = BLOCK_QUBITS,
                 run_qubits: int = RUN_QUBITS) -> None:
        self.tape = tape
        n = self.n = tape.n_qubits
        self.low = low = min(block_qubits, n)
        self.run = run = min(run_qubits, low - 1) if low > 1 else 0
        ops = tape.ops
        # layers: lists of tape indices (single-qubit gates), or one permutation / phase
        layers: list[tuple[str, list[int]]] = []
        busy: set[int] = set()
        for t in range(ops.shape[0]):
            code, q = int(ops[t, 0]), int(ops[t, 1])
            if code >= _PERM:
                layers.append(("perm" if code == _PERM else "phase", [t]))
                busy = set()
                continue
            if not layers or layers[-1][0] != "gates" or q in busy:
                layers.append(("gates", []))
                busy = set()
            layers[-1][1].append(t)
            busy.add(q)
        # passes: (kind, tape indices, high qubits, layer) with kind low / high / perm / phase
        self.passes: list[tuple[str, NDArray[np.int64], NDArray[np.int64], int]] = []
        first = next((t for t in range(ops.shape[0]) if ops[t, 0] in (_RY, _RX, _PHASE)),
                     ops.shape[0])
        first_layer = -1
        group = max(1, low - run)
        for li, (kind, ts) in enumerate(layers):
            if first in ts:
                first_layer = li
            if kind != "gates":
                self._add(kind, ts, [], li)
                continue
            lo = [t for t in ts if ops[t, 1] < low]
            hi = [t for t in ts if ops[t, 1] >= low]
            if lo:
                self._add("low", lo, [], li)
            for i in range(0, len(hi), group):
                part = hi[i:i + group]
                self._add("high", part, sorted(int(ops[t, 1]) for t in part), li)
        self.first_layer = first_layer
        self.n_layers = len(layers)
        # the states kept by the forward run: the end of every parametrised layer
        self.kept = {li: k for k, li in enumerate(sorted(
            {ps[3] for ps in self.passes if ps[0] == "phase"
             or any(ops[t, 0] in (_RY, _RX) for t in ps[1])}))}
        # the leading gate layers act on |0...0>: a product state, made directly
        self.prefix = 0
        while self.prefix < len(self.passes) and self.passes[self.prefix][0] in ("low", "high"):
            self.prefix += 1
        # home[i]: the kept slot the run from pass i (a permutation; -1: the product state) up
        # to the next permutation is made in, when the run's last layer is kept: that layer's
        # end is then kept without a copy (the next permutation gathers out of the slot)
        self.home: dict[int, int] = {}
        starts = [-1] + [i for i, ps in enumerate(self.passes) if ps[0] == "perm"]
        for k, i in enumerate(starts):
            j = starts[k + 1] if k + 1 < len(starts) else len(self.passes)
            if j - 1 > i and self.passes[j - 1][3] in self.kept:  # a run that is not empty
                self.home[i] = self.kept[self.passes[j - 1][3]]
        self._bufs: NDArray[np.float64] | None = None
        self._keep: NDArray[np.float64] | None = None

    def _add(self, kind: str, ts: list[int], qs: list[int], layer: int) -> None:
        self.passes.append((kind, np.array(ts, dtype=np.int64), np.array(qs, dtype=np.int64),
                            layer))

    # -- buffers ----------------------------------------------------------------------------
    def _buffers(self) -> NDArray[np.float64]:
        """Three ``(2, 2^n)`` work states, allocated once (no allocation per call): the running
        state, its partner and the adjoint's partner."""
        if self._bufs is None:
            self._bufs = np.empty((3, 2, 1 << self.n))
        return self._bufs

    def _kept(self) -> NDArray[np.float64]:
        """The kept states (allocated on the first gradient only: energies need none)."""
        if self._keep is None:
            self._keep = np.empty((len(self.kept), 2, 1 << self.n))
        return self._keep

    def adjoint_buffer(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """A work buffer for ``O psi`` that is not the state ``x`` of :meth:`forward`."""
        return next(b for b in self._buffers()[:3] if not np.shares_memory(b, x))

    def _angles(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64],
                                                           NDArray[np.float64]]:
        """``cos, sin`` of every gate's half angle (0 for gates without a parameter)."""
        t = self.tape
        h = 0.5 * t.scales * theta[t.ops[:, 2]]
        return np.cos(h), np.sin(h)

    def _apply(self, x: NDArray[np.float64], i: int, cs: NDArray[np.float64],
               sns: NDArray[np.float64]) -> None:
        """Gate pass ``i`` on ``x`` in place (``sns`` negated: its inverse)."""
        kind, ts, qs, _ = self.passes[i]
        t = self.tape
        if kind == "low":
            fk.low_forward(x[0], x[1], self.low, t.ops[ts, 0], t.ops[ts, 1], cs[ts], sns[ts])
        else:
            fk.high_forward(x[0], x[1], self.run, t.ops[ts, 0], t.ops[ts, 1], cs[ts], sns[ts],
                            qs)

    def _product(self, x: NDArray[np.float64], stop: int, cs: NDArray[np.float64],
                 sns: NDArray[np.float64]) -> None:
        """``x`` = the product state of the gate passes before ``stop`` on ``|0...0>``."""
        t = self.tape
        v = np.zeros((self.n, 2, 2), dtype=np.complex128)
        v[:, 0, 0] = 1.0
        r = 1.0 / np.sqrt(2.0)
        for i in range(stop):
            for k in self.passes[i][1]:
                code, q = int(t.ops[k, 0]), int(t.ops[k, 1])
                c, sn = cs[k], sns[k]
                u = (np.array([[r, r], [r, -r]]) if code == _H
                     else np.array([[c, -sn], [sn, c]]) if code == _RY
                     else np.array([[c, -1j * sn], [-1j * sn, c]]))
                v[q, :, 0] = u @ v[q, :, 0]
        _product_state(v, x[0], x[1])

    # -- forward ----------------------------------------------------------------------------
    def forward(self, theta: NDArray[np.float64], *, keep: bool = False
                ) -> NDArray[np.float64]:
        """The state ``(2, 2^n)`` (real, imaginary) at ``theta`` in a work buffer (valid until
        the next call); ``keep``: also keep the state at the end of every parametrised layer
        (for :meth:`backward`)."""
        theta = np.ascontiguousarray(theta, dtype=np.float64)
        bufs = self._buffers()
        cs, sns = self._angles(theta)
        t = self.tape
        done = self.prefix
        home = self.home.get(-1) if keep else None
        kept_prefix = [li for li in self.kept if any(
            ps[3] == li for ps in self.passes[:self.prefix])] if keep else []
        for li in kept_prefix:  # the product state at the end of each kept prefix layer
            if self.kept[li] != home:
                stop = max(i for i, ps in enumerate(self.passes) if ps[3] == li) + 1
                self._product(self._kept()[self.kept[li]], stop, cs, sns)
        x = bufs[0] if home is None else self._kept()[home]
        self._product(x, done, cs, sns)
        for i in range(done, len(self.passes)):
            kind, ts, _, li = self.passes[i]
            if kind == "perm":
                home = self.home.get(i) if keep else None
                dst = (next(b for b in bufs[:2] if not np.shares_memory(b, x)) if home is None
                       else self._kept()[home])
                fk.gather_pair(x, t.perms[t.ops[ts[0], 1]], dst)
                x = dst
            elif kind == "phase":
                k = int(ts[0])
                _phase(x, t.phases[t.ops[k, 1]], t.scales[k] * theta[t.ops[k, 2]])
            else:
                self._apply(x, i, cs, sns)
            if keep and li in self.kept and self.kept[li] != home and (
                    i + 1 == len(self.passes) or self.passes[i + 1][3] != li):
                np.copyto(self._kept()[self.kept[li]], x)
        return x

    # -- backward ---------------------------------------------------------------------------
    def backward(self, theta: NDArray[np.float64], lam: NDArray[np.float64]
                 ) -> NDArray[np.float64]:
        """``d <psi|O|psi> / d theta`` from ``lam = O psi`` (``(2, 2^n)``, consumed; not the
        state buffer of :meth:`forward`, which must have run with ``keep`` at ``theta``).

        Notes
        -----
        Each layer's terms are taken at its end, from the adjoint state and the kept forward
        state (its gates commute: every term may be taken at the same cut), then the layer is
        un-applied to the adjoint state alone: no un-applying on the forward state.
        """
        theta = np.ascontiguousarray(theta, dtype=np.float64)
        bufs = self._buffers()
        spare = next(b for b in bufs[:3] if not np.shares_memory(b, lam))
        cs, sns = self._angles(theta)
        t = self.tape
        grad = np.zeros(t.n_params)
        for li in range(self.n_layers - 1, self.first_layer - 1, -1):
            mine = [i for i, ps in enumerate(self.passes) if ps[3] == li]
            kind = self.passes[mine[0]][0]
            if kind == "perm":
                fk.gather_pair(lam, t.inverse[t.ops[self.passes[mine[0]][1][0], 1]], spare)
                lam, spare = spare, lam
                continue
            x = self._kept()[self.kept[li]] if li in self.kept else None
            if kind == "phase":
                assert x is not None
                k = int(self.passes[mine[0]][1][0])
                d = t.phases[t.ops[k, 1]]
                grad[t.ops[k, 2]] += 2.0 * t.scales[k] * float(
                    np.dot(d, lam[0] * x[1] - lam[1] * x[0]))
                _phase(lam, d, -t.scales[k] * theta[t.ops[k, 2]])
                continue
            undo = li != self.first_layer
            if x is None:  # no parameter: un-applied only
                for i in mine:
                    self._apply(lam, i, cs, -sns)
                continue
            # every term of the layer is taken before any of its passes is un-applied: the
            # others' terms, then one pass (the low one: the costliest) with its un-applying
            # in the same blocked sweep (its blocks are disjoint), then the others un-applied
            fused = mine[0] if self.passes[mine[0]][0] == "low" else mine[-1]
            rest = [i for i in mine if i != fused]
            for i in rest:
                self._terms(x, lam, i, cs, sns, grad, False)
            self._terms(x, lam, fused, cs, sns, grad, undo)
            if undo:
                for i in rest:
                    self._apply(lam, i, cs, -sns)
        return grad

    def _terms(self, x: NDArray[np.float64], lam: NDArray[np.float64], i: int,
               cs: NDArray[np.float64], sns: NDArray[np.float64],
               grad: NDArray[np.float64], undo: bool) -> None:
        """Add gate pass ``i``'s terms ``scale Re <lam| -iG |x>`` to ``grad``; ``undo``: then
        un-apply the pass to ``lam`` (in the same blocked sweep)."""
        kind, ts, qs, _ = self.passes[i]
        t = self.tape
        codes, qubits = t.ops[ts, 0], t.ops[ts, 1]
        if kind == "low":
            part = np.empty(((1 << self.n) >> self.low, ts.size))
            fk.low_backward(x, lam, self.low, codes, qubits, cs[ts], sns[ts], undo, part)
        else:
            part = np.empty(((1 << self.n) >> (self.run + qs.size), ts.size))
            fk.high_backward(x, lam, self.run, codes, qubits, cs[ts], sns[ts], qs, undo,
                             part)
        sums = part.sum(axis=0)
        for g, k in enumerate(ts):
            if codes[g] in (_RY, _RX):
                grad[t.ops[k, 2]] += t.scales[k] * sums[g]

    def energy(self, theta: NDArray[np.float64], diagonal: NDArray[np.float64]) -> float:
        """``<psi|D|psi>`` for the diagonal ``D`` at ``theta``."""
        x = self.forward(theta)
        return float(fk.weighted_sum(x, np.ascontiguousarray(diagonal, dtype=np.float64),
                                     np.empty((0, 0))))

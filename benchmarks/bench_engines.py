"""Energy evaluation cost per parameter set: statevector engine vs Aer and Qiskit estimators.

Same circuit for all (FA, 10 qubits, L = 5, 100 parameters) and a Hamiltonian of the HQC
shape (Z, ZZ, X, XX terms, 30 terms). Prints ms per parameter set (best of several repeats,
wall clock) and ratios against Aer measured in the same run, for the statevector engine's
compiled kernel (default) and its NumPy path. No assertions.

Run: ``.venv/bin/python benchmarks/bench_engines.py [--repeats 5]``
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
from qiskit.primitives import StatevectorEstimator
from qiskit.quantum_info import SparsePauliOp
from qiskit_aer.primitives import EstimatorV2

from hqcnbv.quantum.ansatz import build_ansatz
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.engines import make_engine


def hqc_shaped_hamiltonian(layout: QubitLayout, rng: np.random.Generator) -> SparsePauliOp:
    """30 terms like the HQC Hamiltonian: 10 Z, 10 X, 7 ZZ, 3 XX (random coefficients)."""
    n = layout.n_qubits
    s = layout.starts
    o = layout.orient
    terms: list[tuple[str, list[int], float]] = []
    terms += [("Z", [q], rng.normal()) for q in range(n)]
    terms += [("X", [q], rng.normal()) for q in range(n)]
    terms += [("ZZ", [0, 1], rng.normal())]
    terms += [("ZZ", [o[i], o[j]], rng.normal()) for i in range(3) for j in range(i + 1, 4)]
    terms += [("XX", [s["dir"], s["adj"]], rng.normal()),
              ("XX", [s["dist"], s["adj"]], rng.normal()),
              ("XX", [s["dir"], s["orient"]], rng.normal())]
    return SparsePauliOp.from_sparse_list(terms, n)


def best_per_set(fn: Callable[[], object], sets: int, calls: int, repeats: int) -> float:
    """Best (over ``repeats``) wall time per parameter set [ms] of ``calls`` calls of ``fn``."""
    fn()  # warm up
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / (calls * sets))
    return best * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=5, help="repeats; the best is reported")
    ap.add_argument("--seed", type=int, default=0, help="seed of parameters and coefficients")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    layout = QubitLayout.paper(4)
    ansatz = build_ansatz(layout, variant="FA", layers=5)
    h = hqc_shaped_hamiltonian(layout, rng)
    thetas = rng.normal(0.0, 1.0, size=(64, ansatz.n_params))
    print(f"circuit: FA, {ansatz.n_qubits} qubits, L={ansatz.layers}, {ansatz.n_params} "
          f"parameters, {ansatz.circuit.count_ops()['cx']} CNOTs; Hamiltonian: {h.size} terms")

    sv = make_engine("statevector").prepare(ansatz, h)  # the compiled kernel (default)
    sv_np = make_engine("statevector", {"kernel": "numpy"}).prepare(ansatz, h)
    aer = EstimatorV2()
    qk = StatevectorEstimator()
    # sanity: the three agree on the batch
    e_sv = sv.energies(thetas)
    print(f"max |numba kernel - numpy path| = {np.abs(e_sv - sv_np.energies(thetas)).max():.2e}")
    e_aer = np.asarray(aer.run([(ansatz.circuit, h, thetas)]).result()[0].data.evs)
    e_qk = np.asarray(qk.run([(ansatz.circuit, h, thetas)]).result()[0].data.evs)
    print(f"max |statevector - aer| = {np.abs(e_sv - e_aer).max():.2e}, "
          f"max |statevector - qiskit| = {np.abs(e_sv - e_qk).max():.2e}")

    r = args.repeats
    rows: dict[str, float] = {}
    for label, prob in (("statevector", sv), ("statevector kernel=numpy", sv_np)):
        for b in (1, 3, 64):
            batch = thetas[:b]
            rows[f"{label} B={b}"] = best_per_set(lambda x=batch, p=prob: p.energies(x), b,
                                                  max(1, 64 // b), r)
    rows["aer EstimatorV2, one call per set"] = best_per_set(
        lambda: aer.run([(ansatz.circuit, h, thetas[0])]).result(), 1, 10, r)
    rows["aer EstimatorV2, 64 sets in one PUB"] = best_per_set(
        lambda: aer.run([(ansatz.circuit, h, thetas)]).result(), 64, 1, r)
    rows["qiskit StatevectorEstimator, one call per set"] = best_per_set(
        lambda: qk.run([(ansatz.circuit, h, thetas[0])]).result(), 1, 5, r)
    rows["qiskit StatevectorEstimator, 64 sets in one PUB"] = best_per_set(
        lambda: qk.run([(ansatz.circuit, h, thetas)]).result(), 64, 1, max(1, r // 2))

    aer_one = rows["aer EstimatorV2, one call per set"]
    aer_64 = rows["aer EstimatorV2, 64 sets in one PUB"]
    width = max(len(k) for k in rows)
    print(f"{'engine':<{width}}  {'ms/set':>9}  {'aer 1/set ÷':>11}  {'aer 64 ÷':>9}")
    for k, v in rows.items():
        print(f"{k:<{width}}  {v:9.4f}  {aer_one / v:11.1f}  {aer_64 / v:9.1f}")
    print("targets: statevector >= 100x faster than aer one-call-per-set and >= 10x faster "
          "than aer batched-64, per parameter set")
    for b in (1, 3, 64):
        print(f"compiled kernel vs numpy path at B={b}: "
              f"{rows[f'statevector kernel=numpy B={b}'] / rows[f'statevector B={b}']:.1f}x")


if __name__ == "__main__":
    main()

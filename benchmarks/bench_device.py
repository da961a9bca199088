"""The ``ibm`` engine on two fake devices: compilation, both paths' speed, the fast path's distance.

For fake Torino (Heron) and fake Sherbrooke (Eagle), with the paper's ansatz (FA, 10 qubits,
5 layers) and the Hamiltonian of a planning step on the tuning scene T1:

1. Compilation by optimisation level (0-3, three transpiler seeds): depth, two-qubit gates and
   the estimated success probability (the default level's figures are the engine's).
2. Noiseless: the compiled, laid-out circuit's energy against the logical circuit's
   (Qiskit ``Statevector`` on both; target: within 1e-9).
3. Time per evaluation (one parameter set, every measurement group, 1024 shots), all measured
   in this run on the same compiled circuits:

   - reference: ``AerSimulator.from_backend(backend)`` running the bound circuits;
   - faithful path (density matrix, the batch in one ``parameter_binds`` call); target: no
     slower than the reference;
   - fast path; target: at least 100x faster than the faithful one.

4. The fast path's distance from the faithful one on fixed parameter points (the start point
   of a step, two optimised points of T1 steps, two random points): total-variation
   distance of the exact measured distributions in every measurement basis, and the energy
   error (both paths exact, no shot noise); beside it the distance of the noiseless
   distribution (with readout) from the faithful one, the error of ignoring gate noise.

Absolute times depend on the machine's load; the ratios are measured in the same run.

Run: ``.venv/bin/python benchmarks/bench_device.py [--points 5] [--quick]``
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np
from qiskit.quantum_info import SparsePauliOp, Statevector

from hqcnbv.loop import ExplorationEnv
from hqcnbv.planners import make_planner
from hqcnbv.quantum.ansatz import initial_parameters
from hqcnbv.quantum.engines.ibm import IBMEngine, IBMOptions
from hqcnbv.quantum.engines.ibm.assignment import apply_assignment, total_variation
from hqcnbv.quantum.engines.ibm.compiler import compile_ansatz, compiled_energy
from hqcnbv.quantum.engines.ibm.fast import FastDevice, estimated_fidelity
from hqcnbv.quantum.engines.ibm.options import FAST_MODELS
from hqcnbv.quantum.engines.statevector import StatevectorEngine
from hqcnbv.world import load_scene

DEVICES = ("fake_torino", "fake_sherbrooke")
SHOTS = 1024


def tuning_points(n_random: int, seed: int) -> tuple[Any, SparsePauliOp, np.ndarray]:
    """The planner's ansatz, the Hamiltonian of T1's first step and the fixed points: the
    step's start point, the optimised points of T1's first two steps, random points."""
    planner: Any = make_planner("hqc", {"engine": "statevector"})
    env = ExplorationEnv(load_scene("benchmarks/tuning_scenes/T1.yaml"), max_views=4)
    obs, _ = env.reset(seed=seed)
    planner.reset(env.context, env.planner_rng)
    rng = np.random.default_rng(seed)
    points, h0 = [], None
    for step in range(2):
        h = planner.step.hamiltonian(planner.step.features(obs))
        h0 = h if h0 is None else h0
        prepared = StatevectorEngine().prepare(planner.circuit.ansatz, h)
        theta0 = initial_parameters(planner.circuit.ansatz, rng, scale=planner.options.init_scale)
        if step == 0:
            points.append(theta0)
        opt = planner.circuit.optimizer
        points.append(opt.minimize(prepared.energies, theta0, rng=rng).x_array)
        obs = env.step(planner.plan(obs)).observation
    points += [rng.normal(0.0, 1.0, planner.circuit.ansatz.n_params) for _ in range(n_random)]
    assert h0 is not None
    return planner.circuit.ansatz, h0, np.array(points)


def compilation_table(ansatz: Any, backend: Any, seeds: int) -> None:
    print(f"  level | depth (seeds 0..{seeds - 1}) | two-qubit | est. success probability")
    for level in range(4):
        cs = [compile_ansatz(ansatz, backend, optimization_level=level, seed_transpiler=s)
              for s in range(seeds)]
        print(f"  {level}     | {[c.depth for c in cs]} | {[c.two_qubit_gates for c in cs]} | "
              f"{[round(estimated_fidelity(c.gate_errors), 3) for c in cs]}")


def timed(fn: Any) -> tuple[Any, float]:
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def device_report(name: str, ansatz: Any, h: SparsePauliOp, points: np.ndarray,
                  seeds: int) -> dict[str, float]:
    from qiskit_aer import AerSimulator

    engine = IBMEngine(IBMOptions(backend=name))
    backend = engine.backend
    print(f"\n== {name} ({engine.describe()['backend']['family']}) ==")
    compilation_table(ansatz, backend, seeds)
    compiled = engine.compile(ansatz)
    print(f"  engine (level {compiled.optimization_level}): depth {compiled.depth}, "
          f"{compiled.two_qubit_gates} two-qubit gates, gates {compiled.gate_counts}, "
          f"layout {list(compiled.final_layout)}")

    diffs = [abs(compiled_energy(compiled, h, th) - float(np.real(
        Statevector(ansatz.circuit.assign_parameters(th)).expectation_value(h))))
        for th in points]
    print(f"  noiseless compiled vs logical energy: max |diff| = {max(diffs):.2e} "
          f"(target 1e-9: {'met' if max(diffs) <= 1e-9 else 'MISSED'})")

    fast = engine.device(ansatz, "fast")
    faithful = engine.device(ansatz, "faithful")
    prob = engine.prepare(ansatz, h, rng=np.random.default_rng(0))
    bases = [g.basis for g in prob.groups]  # type: ignore[union-attr]
    circuits = [compiled.measurement_circuit(b) for b in bases]
    rng = np.random.default_rng(1)
    b = points.shape[0]

    ref_sim, t_build = timed(lambda: AerSimulator.from_backend(backend))
    bound = [compiled.bind(th, qc) for qc in circuits for th in points]
    _, t_ref = timed(lambda: ref_sim.run(bound, shots=SHOTS, seed_simulator=7).result())
    _, t_faith = timed(lambda: faithful.distributions(points, bases, SHOTS, rng))
    fast.distributions(points, bases, SHOTS, rng)  # warm up the kernel
    reps = 50
    _, t_fast = timed(lambda: [fast.distributions(points, bases, SHOTS, rng)
                               for _ in range(reps)])
    t_fast /= reps
    per = {"reference": t_ref / b, "faithful": t_faith / b, "fast": t_fast / b}
    print(f"  time per evaluation ({len(bases)} groups x {SHOTS} shots, batch of {b}): "
          f"reference AerSimulator.from_backend {1e3 * per['reference']:.0f} ms (its noise "
          f"model built in {t_build:.1f} s), faithful {1e3 * per['faithful']:.0f} ms, "
          f"fast {1e3 * per['fast']:.3f} ms")
    print(f"  faithful / reference = {per['faithful'] / per['reference']:.2f} (target <= 1: "
          f"{'met' if per['faithful'] <= per['reference'] else 'MISSED'}); faithful / fast = "
          f"{per['faithful'] / per['fast']:.0f}x (target >= 100: "
          f"{'met' if per['faithful'] >= 100 * per['fast'] else 'MISSED'})")

    exact_slow = faithful.exact(points, bases)
    ideal = apply_assignment(fast.ideal(points, bases), fast.readout)
    tv_ideal = total_variation(ideal, exact_slow)
    weights = prob._weights  # type: ignore[union-attr]
    const = prob._constant  # type: ignore[union-attr]

    def energy(d: np.ndarray) -> np.ndarray:
        return np.asarray(const + np.einsum("gbk,gk->b", d, weights))

    e_slow, e_ideal = energy(exact_slow), energy(ideal)
    print(f"  noiseless (with readout) vs faithful: max TVD {tv_ideal.max():.4f}, max |energy "
          f"error| {np.abs(e_ideal - e_slow).max():.4f}; energy scale sum|c| "
          f"{np.abs(h.coeffs).sum():.3f}; faithful energies {np.round(e_slow, 4).tolist()}")
    out: dict[str, float] = dict(per)
    for model in FAST_MODELS:
        dev = FastDevice(ansatz, compiled, fast.readout, 1.0, model)
        d = dev.distributions(points, bases, None, None)
        tv = total_variation(d, exact_slow)  # (G, B)
        err = np.abs(energy(d) - e_slow)
        print(f"  fast {dev.info()['approximation']} (F {dev.fidelity:.3f}, qubit f "
              f"{np.round(dev.qubit_fidelity.min(), 3)}-{np.round(dev.qubit_fidelity.max(), 3)})"
              f": TVD per point and basis {np.round(tv.T, 4).tolist()}")
        print(f"    max TVD {tv.max():.4f} (mean {tv.mean():.4f}), max |energy error| "
              f"{err.max():.4f} (mean {err.mean():.4f})")
        out[f"tvd_{model}"] = float(tv.max())
        out[f"energy_{model}"] = float(err.max())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--points", type=int, default=2, help="random parameter points")
    ap.add_argument("--seeds", type=int, default=3, help="transpiler seeds per level")
    ap.add_argument("--quick", action="store_true", help="one device, one random point")
    args = ap.parse_args()
    ansatz, h, points = tuning_points(1 if args.quick else args.points, seed=0)
    print(f"ansatz FA, {ansatz.n_qubits} qubits, {ansatz.n_params} parameters; Hamiltonian of "
          f"T1 step 1 ({len(h)} terms); {points.shape[0]} parameter points")
    out = {d: device_report(d, ansatz, h, points, 1 if args.quick else args.seeds)
           for d in (DEVICES[:1] if args.quick else DEVICES)}
    print("\nsummary: " + "; ".join(
        f"{d}: max TVD global {r['tvd_global']:.4f} / local {r['tvd_local']:.4f}, max energy "
        f"error global {r['energy_global']:.4f} / local {r['energy_local']:.4f}, faithful "
        f"{r['faithful'] / r['reference']:.2f}x the reference's time, fast "
        f"{r['faithful'] / r['fast']:.0f}x faster than faithful" for d, r in out.items()))


if __name__ == "__main__":
    main()

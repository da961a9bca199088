"""Team solvers on synthetic instances of the team-exploration shape: per-round gap to the
exact (or best-known) optimum and time, and one 24-qubit energy evaluation on the statevector
engine against Aer.

Instances: ``K`` robots clustered so that about 46 % of the cross-robot view pairs share a cell
(:mod:`hqcnbv.planners.team.synthetic`, default spec), at ``K x b`` = 3 x 4, 4 x 4, 4 x 5 and
4 x 6 qubits (12, 16, 20, 24). Solvers: exact brute force (the reference), CP-SAT
(deterministic-time budget), annealing, Burgard's sequential assignment, random sampling, and
the circuits (CVaR-VQE on registers with inter-register entanglers, QAOA p = 1, 2, 3; Adam on
exact adjoint gradients on the statevector engine), with the controls: random at the circuit's
readout samples, at its hardware-equivalent cost evaluations, and random and annealing at its
wall time (a count: throughput measured in this run times the circuit's time). The gap is
``(J - J*) / |J*|``. Times are wall-clock on a shared machine: read the ratios.

Then the team round itself (``--rounds``): the ``hqc`` planner's team formulation (CVaR-VQE,
30 Adam steps on exact adjoint gradients, 1024 shots) on S4 at ``K x b`` = 2 x 6 = 12 and
4 x 5 = 20 qubits, the median per-round solve time and plan time (candidates, cost, circuit,
controls and the exact reference) against the targets (12 qubits <= 0.2 s, 20 qubits <= 2 s).

Then, with ``--mps``, Aer's matrix_product_state engine (``aer-mps``): one 24-qubit energy
evaluation (register ansatz, 4 x 6) on the statevector engine against MPS at two bond caps,
time and peak memory each in a fresh process; one MPS round (SPSA on sampled CVaR, 1024
shots) at 28 and 32 qubits against annealing's best; QAOA p = 1 on MPS and its pair gates'
cost; and the truncation Aer's log reports against the true fidelity at 10 qubits.

With ``--ibm-depth``, the team circuits compiled for IBM's fake_torino by the ``ibm``
engine's preset pass manager (level 3, seed_transpiler 0) at K = 2 and 3 robots with the team
planner's default b = 5 (position_bits 3 + heading_bits 2): depth, two-qubit and total gates.

    python benchmarks/bench_team.py                      # default, a few minutes
    python benchmarks/bench_team.py --circuit-max-qubits 24 --iterations 30 --seeds 3
    python benchmarks/bench_team.py --only-mps           # the MPS engine, about 10 minutes
    python benchmarks/bench_team.py --only-ibm-depth     # compiled depths, under a minute
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from typing import Any

import numpy as np

from hqcnbv.foundation.limits import active_limits, use_limits
from hqcnbv.planners.team import (
    AnnealOptions,
    CircuitOptions,
    CpSatOptions,
    SyntheticSpec,
    TeamCost,
    TeamSolution,
    overlap_fraction,
    relative_gap,
    solve_anneal,
    solve_burgard,
    solve_circuit,
    solve_cpsat,
    solve_exact,
    solve_random,
    synthetic_instance,
)

SIZES: tuple[tuple[int, int], ...] = ((3, 4), (4, 4), (4, 5), (4, 6))
CIRCUITS: tuple[tuple[str, int], ...] = (("registers", 2), ("qaoa", 1), ("qaoa", 2),
                                         ("qaoa", 3))


def timed(fn: Any, *args: Any, **kw: Any) -> tuple[TeamSolution, float]:
    t = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t


def rate(fn: Any, n: int, *args: Any) -> float:
    """Evaluations per second of ``fn(n)`` measured now."""
    sol, t = timed(fn, n, *args)
    return sol.n_evaluations / max(t, 1e-9)


def one_instance(cost: TeamCost, seed: int, args: argparse.Namespace,
                 rows: dict[str, list[tuple[float, float, int]]]) -> None:
    streams = np.random.SeedSequence(seed).spawn(8)
    gen = iter(np.random.default_rng(s) for s in streams)
    ref, t_ref = timed(solve_exact, cost)
    opt = ref.cost

    def add(name: str, sol: TeamSolution, t: float) -> None:
        rows.setdefault(name, []).append((relative_gap(sol.cost, opt), t, sol.n_evaluations))

    add("exact", ref, t_ref)
    add("cp-sat", *timed(solve_cpsat, cost,
                         options=CpSatOptions(max_deterministic_time=args.cpsat_dtime)))
    anneal = AnnealOptions(steps=args.anneal_steps)
    add("anneal", *timed(solve_anneal, cost, next(gen), options=anneal))
    add("burgard", *timed(solve_burgard, cost))
    add(f"random {args.shots}", *timed(solve_random, cost, args.shots, next(gen)))
    if cost.n_qubits > args.circuit_max_qubits:
        return
    r_random = rate(lambda n, g: solve_random(cost, n, g), 200_000, next(gen))
    r_anneal = rate(lambda n, g: solve_anneal(cost, g, options=AnnealOptions(steps=n)),
                    20_000, next(gen))
    for ansatz, layers in CIRCUITS:
        o = CircuitOptions(ansatz=ansatz, layers=layers, iterations=args.iterations,
                           shots=args.shots)
        g = np.random.default_rng(np.random.SeedSequence([seed, layers, len(ansatz)]))
        sol, t = timed(solve_circuit, cost, g, options=o)
        add(o.name, sol, t)
        if ansatz == "registers" or layers == 1 or args.all_controls:
            ce = int(sol.diagnostics["cost_evaluations"])
            add(f"  random @ cost evals of {o.name}", *timed(solve_random, cost, ce, g))
            n_r = max(1, int(r_random * t))
            add(f"  random @ time of {o.name}", *timed(solve_random, cost, n_r, g))
            n_a = max(1, int(r_anneal * t))
            add(f"  anneal @ time of {o.name}",
                *timed(solve_anneal, cost, g, options=AnnealOptions(steps=n_a)))


def energy24(repeats: int) -> None:
    """One 24-qubit energy evaluation of the register ansatz, statevector against Aer."""
    from hqcnbv.planners.team.circuit import circuit_problem
    from hqcnbv.quantum.engines import make_engine

    cost = synthetic_instance(SyntheticSpec(n_robots=4, bits=6), np.random.default_rng(0))
    o = CircuitOptions(cvar_alpha=None)
    out: dict[str, tuple[float, float]] = {}
    for name in ("statevector", "aer"):
        rng = np.random.default_rng(1)
        ansatz, prepared, _, _ = circuit_problem(cost, o, rng, make_engine(name, {}))
        theta = np.random.default_rng(2).uniform(-np.pi, np.pi, ansatz.n_params)
        prepared.energies(theta[None, :])  # compile / transpile once
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            e = float(np.asarray(prepared.energies(theta[None, :]))[0])
            times.append(time.perf_counter() - t)
        out[name] = (statistics.median(times), e)
    sv, aer = out["statevector"], out["aer"]
    print(f"\n24 qubits (4 registers x 6, inter entanglers, 2 layers, expectation of the unit "
          f"J): statevector {sv[0]:.2f} s, aer {aer[0]:.2f} s per energy (median of "
          f"{repeats}); aer / statevector {aer[0] / sv[0]:.1f}x (target >= 10x); energies "
          f"{sv[1]:.10f} vs {aer[1]:.10f} (|diff| {abs(sv[1] - aer[1]):.1e})")


def _rss_mib() -> float:
    """Peak resident memory of this process so far [MiB] (Linux ``ru_maxrss`` is KiB)."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _one_energy(engine: str, bond: int | None) -> tuple[float, float, float, float, float]:
    """(seconds, energy, peak MiB before, peak MiB after, Aer's fidelity estimate (1 for the
    statevector) at the same angles) of one 24-qubit energy evaluation
    (expectation of the unit J, register ansatz 4 x 6, inter, 2 layers), in this process; the
    energy in J's units (the engines scale J to [0, 1] differently)."""
    from hqcnbv.planners.team.circuit import circuit_problem, mps_problem
    from hqcnbv.quantum.engines.aer_mps import MPSEngine, MPSOptions

    with use_limits(dataclasses.replace(active_limits(), max_qubits=24)):
        cost = synthetic_instance(SyntheticSpec(n_robots=4, bits=6), np.random.default_rng(0))
        o = CircuitOptions(cvar_alpha=None)
        rng = np.random.default_rng(1)
        if engine == "statevector":
            ansatz, prepared, _, _ = circuit_problem(cost, o, rng)
            table = cost.table()
            lo, scale = float(table.min()), float(table.max() - table.min())
            del table
        else:
            ansatz, prepared, _, unit = mps_problem(cost, o, rng, MPSEngine(MPSOptions(
                shots=1024, max_bond_dimension=bond)))
            lo, scale = unit.offset, unit.scale
        theta = np.random.default_rng(2).uniform(-np.pi, np.pi, ansatz.n_params)
        before = _rss_mib()
        t = time.perf_counter()
        e = float(np.asarray(prepared.energies(theta[None, :]))[0])
        dt, after = time.perf_counter() - t, _rss_mib()
        fid = 1.0
        if engine != "statevector":
            prepared.outcomes(theta[None, :], 16, log=True)
            fid = prepared.last_truncation.fidelity_estimate
        return dt, lo + scale * e, before, after, fid


def _spawned(fn: Any, *args: Any) -> Any:
    """``fn(*args)`` in a fresh process (its own peak memory)."""
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(1) as pool:
        return pool.apply(fn, args)


def mps_section(iterations: int) -> None:
    """The ``aer-mps`` engine: 24-qubit energy against statevector, rounds at 28 and 32
    qubits, QAOA's pair gates, and the truncation against the true fidelity."""
    from qiskit import QuantumCircuit
    from qiskit.circuit.library import DiagonalGate
    from qiskit.quantum_info import Statevector
    from qiskit_aer import AerSimulator

    from hqcnbv.planners.team.circuit import mps_problem
    from hqcnbv.planners.team.phases import TeamOutcomeCost, team_qaoa
    from hqcnbv.quantum.engines import aer_mps
    from hqcnbv.quantum.engines.aer_mps import MPSEngine, MPSOptions

    n = 24
    print(f"\naer-mps: one {n}-qubit energy evaluation (4 registers x 6, inter, 2 layers, "
          "expectation of the unit J), each in a fresh process")
    print(f"  computed: state 2^{n} complex128 = {16 * 2**n / 2**20:.0f} MiB, joint table "
          f"2^{n} float64 = {8 * 2**n / 2**20:.0f} MiB; an MPS of bond chi holds at most "
          f"{n} x 2 chi^2 complex128 = {n * 2 * 16**2 * 16 / 2**10:.0f} KiB at chi 16, "
          f"{n * 2 * 32**2 * 16 / 2**10:.0f} KiB at chi 32")
    for engine, bond in (("statevector", None), ("aer-mps", 16), ("aer-mps", 32)):
        t, e, before, after, fid = _spawned(_one_energy, engine, bond)
        what = "exact" if engine == "statevector" else f"1024 shots, chi <= {bond}"
        print(f"  {engine:<12} {what:<22} {t:8.2f} s  <J> {e:.4f}  peak RSS {after:7.0f} MiB "
              f"(before the evaluation {before:.0f} MiB); fidelity estimate {fid:.3g}")
    print(f"\naer-mps rounds: register ansatz, SPSA {iterations} iterations on sampled "
          "CVaR_0.05, 1024 shots, chi <= 16; J against annealing (20,000 steps) and the best "
          "of random draws at the circuit's cost evaluations")
    for k, b in ((4, 7), (4, 8)):
        cost = synthetic_instance(SyntheticSpec(n_robots=k, bits=b),
                                  np.random.default_rng(np.random.SeedSequence([k, b])))
        with use_limits(dataclasses.replace(active_limits(), max_qubits=k * b)):
            sol, t = timed(solve_circuit, cost, np.random.default_rng(3),
                           options=CircuitOptions(optimizer="spsa", iterations=iterations),
                           engine=MPSEngine(MPSOptions(shots=1024, max_bond_dimension=16)))
        ann = solve_anneal(cost, np.random.default_rng(4))
        rnd = solve_random(cost, int(sol.diagnostics["cost_evaluations"]),
                           np.random.default_rng(5))
        m = sol.diagnostics["mps"]
        n_e = sol.diagnostics["n_energy_evaluations"]
        print(f"  {k * b} qubits (K={k}, b={b}): {t:.1f} s, {n_e} energies; J {sol.cost:.4f}, "
              f"anneal {ann.cost:.4f} (gap "
              f"{100 * relative_gap(sol.cost, ann.cost):.2f} %), random "
              f"{rnd.cost:.4f}; readout truncation: discarded {m['discarded_weight']:.3f} over "
              f"{m['n_truncations']} SVDs, fidelity estimate {m['fidelity_estimate']:.3g}, "
              f"largest bond {m['largest_bond']}")
    print("\naer-mps QAOA p=1: one energy evaluation (1024 shots, chi <= 16), and the pair gates")
    for k, b in ((2, 5), (4, 5)):
        cost = synthetic_instance(SyntheticSpec(n_robots=k, bits=b), np.random.default_rng(0))
        # built directly: mps_problem refuses QAOA beyond 2 robots, for what this measures
        qaoa = team_qaoa(cost, 1)
        unit = TeamOutcomeCost(cost, 0.0, 1.0)
        prob = MPSEngine(MPSOptions(max_bond_dimension=16)).prepare(
            qaoa, unit, rng=np.random.default_rng(1))
        start = np.array([0.3, 0.3])
        _, t = timed(prob.energies, start[None, :])
        print(f"  {k * b} qubits (K={k}, b={b}, {k * (k - 1) // 2} pair gates of {2 * b} "
              f"qubits): {t:.2f} s per energy")
    rng = np.random.default_rng(0)
    for m_q in (8, 10, 12):
        qc = QuantumCircuit(28)
        qc.h(range(28))
        for qs in (range(m_q), range(28 - m_q, 28)):
            qc.append(DiagonalGate(list(np.exp(-1j * rng.normal(size=2**m_q)))), list(qs))
        qc.measure_all()
        sim = AerSimulator(method="matrix_product_state",
                           matrix_product_state_max_bond_dimension=16)
        _, t = timed(lambda c, s=sim: s.run(c, shots=16).result(), qc)
        print(f"  two {m_q}-qubit diagonal gates on 28 qubits: {t:.2f} s")
    print("\ntruncation reported against the true fidelity (register ansatz 2 x 5, random "
          "angles; Aer's statevector of the truncated MPS against Qiskit's exact one)")
    cost = synthetic_instance(SyntheticSpec(n_robots=2, bits=5), np.random.default_rng(5))
    theta = np.random.default_rng(6).uniform(-np.pi, np.pi, 2 * 10 * 2)
    for cap in (None, 16, 8, 4):
        _, prob, _, _ = mps_problem(cost, CircuitOptions(), np.random.default_rng(7),
                                    MPSEngine(MPSOptions(max_bond_dimension=cap)))
        qc = prob.ansatz.circuit.assign_parameters(theta)
        exact = Statevector(qc).data
        qc.save_statevector()
        kw = {} if cap is None else {"matrix_product_state_max_bond_dimension": cap}
        res = AerSimulator(method="matrix_product_state", mps_log_data=True, **kw).run(
            qc).result()
        fid = abs(np.vdot(exact, np.asarray(res.data(0)["statevector"]))) ** 2
        tr = aer_mps.parse_mps_log(aer_mps._new_log(res.results[0].metadata["MPS_log_data"]))
        print(f"  chi <= {cap}: discarded {tr.discarded_weight:.4f} over {tr.n_truncations} "
              f"SVDs, estimate {tr.fidelity_estimate:.3f}, true fidelity {fid:.3f}, largest bond "
              f"{tr.largest_bond}")


def ibm_depth_section(full_diagonal: bool) -> None:
    """The team circuits compiled for fake_torino at K = 2 and 3, b = 5."""
    from hqcnbv.planners.team.depth import team_circuit_depths

    print("\nteam circuits on fake_torino (ibm engine's preset pass manager, "
          "optimization_level 3, seed_transpiler 0), b = 5 (the team planner's default)")
    print(f"  {'K':>2} {'qubits':>6} {'circuit':<36} {'depth':>7} {'2q gates':>9} {'gates':>7}")
    names = {"registers": "register ansatz, inter, 2 layers",
             "qaoa": "QAOA p=1, one diagonal per pair",
             "qaoa-full-diagonal": "QAOA p=1, one diagonal on all qubits"}
    for k in (2, 3):
        cost = synthetic_instance(SyntheticSpec(n_robots=k, bits=5), np.random.default_rng(0))
        out = team_circuit_depths(cost, full_diagonal=full_diagonal)
        for name, c in out.items():
            print(f"  {k:>2} {5 * k:>6} {names[name]:<36} {c['depth']:>7} "
                  f"{c['two_qubit_gates']:>9} {c['gates']:>7}")


def team_rounds(n_rounds: int) -> None:
    """Median round times of the ``hqc`` team formulation on S4 at 12 and 20 qubits."""
    from hqcnbv.loop import explore_team
    from hqcnbv.planners import make_planner
    from hqcnbv.world import load_scene

    scene = load_scene("S4")
    print(f"\nteam rounds of hqc formulation=team on S4 ({n_rounds} rounds after the start)")
    for k, pb, hb, target in ((2, 4, 2, 0.2), (4, 3, 2, 2.0)):
        planner = make_planner("hqc", {"formulation": "team", "team": {
            "position_bits": pb, "heading_bits": hb}})
        ep = explore_team(scene, planner, robots=k, max_views=n_rounds + 1, seed=0)
        assert ep.team is not None
        rounds = [r for r in ep.team.rounds[1:] if "timings" in r.diagnostics]
        solve = statistics.median(r.diagnostics["timings"]["solve_time_s"] for r in rounds)
        plan = statistics.median(r.plan_time_s for r in rounds)
        ref = statistics.median(r.diagnostics["reference_time_s"] for r in rounds)
        gaps = [r.diagnostics["gap"] for r in rounds]
        print(f"  K x b = {k} x {pb + hb} = {k * (pb + hb)} qubits: {len(rounds)} rounds, median "
              f"solve {solve:.3f} s, reference {ref:.3f} s, whole round {plan:.3f} s (target "
              f"<= {target:g} s for the circuit round); gap to exact median "
              f"{100 * statistics.median(gaps):.2f} %, max {100 * max(gaps):.2f} %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=1, help="instances per size")
    ap.add_argument("--iterations", type=int, default=5, help="optimizer iterations")
    ap.add_argument("--shots", type=int, default=1024)
    ap.add_argument("--circuit-max-qubits", type=int, default=20)
    ap.add_argument("--anneal-steps", type=int, default=20_000)
    ap.add_argument("--cpsat-dtime", type=float, default=2.0,
                    help="CP-SAT max_deterministic_time [deterministic units]")
    ap.add_argument("--all-controls", action="store_true",
                    help="equal-time controls for every circuit (default: CVaR-VQE, QAOA p=1)")
    ap.add_argument("--energy-repeats", type=int, default=1)
    ap.add_argument("--no-energy24", action="store_true")
    ap.add_argument("--only-energy24", action="store_true")
    ap.add_argument("--rounds", type=int, default=0,
                    help="also time this many team rounds of hqc formulation=team on S4")
    ap.add_argument("--mps", action="store_true", help="also the aer-mps engine section")
    ap.add_argument("--only-mps", action="store_true", help="only the aer-mps engine section")
    ap.add_argument("--mps-iterations", type=int, default=5,
                    help="SPSA iterations of the aer-mps rounds")
    ap.add_argument("--ibm-depth", action="store_true",
                    help="also the compiled depths on fake_torino")
    ap.add_argument("--only-ibm-depth", action="store_true",
                    help="only the compiled depths on fake_torino")
    ap.add_argument("--no-full-diagonal", action="store_true",
                    help="skip QAOA's cost layer as one diagonal on all qubits (K = 3: ~20 s)")
    args = ap.parse_args()
    if args.only_mps or args.only_ibm_depth:
        if args.only_mps:
            mps_section(args.mps_iterations)
        if args.only_ibm_depth:
            ibm_depth_section(not args.no_full_diagonal)
        return
    # the register circuits go up to 24 qubits here (the package's default cap is lower)
    with use_limits(dataclasses.replace(active_limits(), max_qubits=24)):
        run(args)


def run(args: argparse.Namespace) -> None:
    """The table, then the 24-qubit energy."""
    print(f"{'qubits':>6} {'solver':<36} {'gap median':>10} {'gap max':>8} {'time s':>8} "
          f"{'evals':>10}")
    for k, b in () if args.only_energy24 else SIZES:
        rows: dict[str, list[tuple[float, float, int]]] = {}
        ovs = []
        for seed in range(args.seeds):
            cost = synthetic_instance(SyntheticSpec(n_robots=k, bits=b),
                                      np.random.default_rng(np.random.SeedSequence([k, b, seed])))
            ovs.append(overlap_fraction(cost))
            one_instance(cost, seed, args, rows)
        print(f"{k * b:>6} K={k} b={b}, {args.seeds} instance(s), overlapping cross-robot view "
              f"pairs {100 * statistics.mean(ovs):.1f} %")
        for name, vals in rows.items():
            gaps = [v[0] for v in vals]
            print(f"{'':>6} {name:<36} {100 * statistics.median(gaps):>9.2f}% "
                  f"{100 * max(gaps):>7.2f}% {statistics.median(v[1] for v in vals):>8.3f} "
                  f"{int(statistics.median(v[2] for v in vals)):>10}")
    if not args.no_energy24:
        energy24(args.energy_repeats)
    if args.rounds:
        team_rounds(args.rounds)
    if args.mps:
        mps_section(args.mps_iterations)
    if args.ibm_depth:
        ibm_depth_section(not args.no_full_diagonal)


if __name__ == "__main__":
    main()

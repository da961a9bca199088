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

    python benchmarks/bench_team.py                      # default, a few minutes
    python benchmarks/bench_team.py --circuit-max-qubits 24 --iterations 30 --seeds 3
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
    args = ap.parse_args()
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


if __name__ == "__main__":
    main()

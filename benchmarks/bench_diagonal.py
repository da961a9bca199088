"""Diagonal costs on the circuit: evaluation cost, and how often the decision is argmin J.

Part 1 (timing, wall clock, best of ``--repeats``): the objective's cost per parameter set for
the paper's FA ansatz (5 layers) at 10, 12, 14 and 16 qubits on the statevector engine's
compiled kernels (expectation ``<J>`` and CVaR) and on Aer (exact probabilities of the same
circuits, looked up in ``J``) in the same run; the adjoint gradient's cost in units of one
energy evaluation. Absolute times depend on the machine's load; the ratios are measured in the
same run.

Part 2 (the probe of issue 10): on synthetic ``J`` over the 1024 codes of 10 qubits, shaped
like the ``objective`` formulation's eq. 1 (64 positions x 16 headings, ``J = -E + 0.3 M +
0.2 S``, uninformative codes above every informative one and unused codes above those; see
:func:`synthetic_cost`), ``--costs`` typical ones and as many with a near-tie (a second code
within 0.2 % of the span of ``J`` above the minimum), the share where the decision equals
argmin J for each setup, with the median wall time of one solve (optimisation + 1024 shots +
readout). The control ``random-shots`` draws 1024 uniformly random codes and keeps the lowest
``J``. Tuning material only: synthetic costs, no scene.

Run: ``.venv/bin/python benchmarks/bench_diagonal.py [--costs 30] [--repeats 5] [--skip-timing]
[--setups NAME,...]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.quantum.ansatz import build_ansatz, initial_parameters
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.encoding import grouped_layout
from hqcnbv.quantum.engines import make_engine
from hqcnbv.quantum.objectives import CVaR, Expectation
from hqcnbv.quantum.optimizers import evaluation_budget, make_optimizer
from hqcnbv.quantum.qaoa import build_qaoa, qaoa_initial_parameters
from hqcnbv.quantum.readout import read_out

SHOTS = 1024


# ---------------------------------------------------------------------------------------------
# synthetic costs

def synthetic_cost(rng: np.random.Generator, *, near_tie: bool = False, position_bits: int = 6,
                   heading_bits: int = 4) -> NDArray[np.float64]:
    """``J`` over ``2**(position_bits + heading_bits)`` codes, shaped like eq. 1.

    Position code on qubits ``0 .. position_bits - 1`` and heading code on the rest, the first
    qubit of each group its most significant bit. Between 12 and all ``2**position_bits``
    positions are used; each sees a wedge-shaped gain profile over the headings (some see
    nothing), lies at a path distance ``M`` in [0, 1.5] (normalised) and has a clearance
    penalty ``S`` (mostly 0). ``J = -E + 0.3 M + 0.2 S`` with ``E`` the gain over the largest
    gain; codes seeing nothing get ``J_high + 0.5``, unused codes ``J_high + 1``. With
    ``near_tie`` a random other informative code is moved to ``min J + 0.002 span``.
    """
    n_pos, n_head = 1 << position_bits, 1 << heading_bits
    used = int(rng.integers(12, n_pos + 1))
    h = np.arange(n_head)
    gains = np.zeros((n_pos, n_head))
    for p in range(used):
        if rng.random() < 0.15:
            continue  # a position that sees no unknown cell
        centre = rng.uniform(0, n_head)
        width = rng.uniform(1.0, 4.0)
        d = np.minimum(np.abs(h - centre), n_head - np.abs(h - centre))
        profile = np.exp(-0.5 * (d / width) ** 2) * rng.lognormal(0.0, 0.6)
        gains[p] = np.floor(200 * profile * (rng.random(n_head) > 0.1))
    dist = rng.uniform(0.0, 1.5, size=n_pos)
    dist[0] = 0.0  # the current position
    safety = np.where(rng.random(n_pos) < 0.2, rng.uniform(0, 1, n_pos), 0.0)
    k = np.arange(1 << (position_bits + heading_bits))
    pos = np.zeros_like(k)
    for i in range(position_bits):
        pos |= ((k >> i) & 1) << (position_bits - 1 - i)
    head = np.zeros_like(k)
    for i in range(heading_bits):
        head |= ((k >> (position_bits + i)) & 1) << (heading_bits - 1 - i)
    g = gains[pos, head]
    j = -g / max(g.max(), 1.0) + 0.3 * dist[pos] + 0.2 * safety[pos]
    good = g > 0
    high = float(j[good].max())
    j = np.where(good, j, np.where(pos < used, high + 0.5, high + 1.0))
    if near_tie:
        best = int(np.argmin(j))
        others = np.flatnonzero(good & (pos != pos[best]))
        j[int(rng.choice(others))] = j[best] + 0.002 * (j.max() - j[best])
    return j


# ---------------------------------------------------------------------------------------------
# setups


@dataclass(frozen=True)
class Setup:
    """One way of deciding: ansatz, objective, optimizer, readout."""

    name: str
    optimizer: str = "adaptive-spsa"
    optimizer_options: dict[str, Any] = field(default_factory=dict)
    alpha: float | None = None  # None: the expectation
    final_alpha: float | None = None
    readout: str = "majority"
    layers: int = 5
    qaoa: int = 0  # QAOA p (0: the FA ansatz)
    init_scale: float = 0.1


def _spsa(evaluations: int) -> dict[str, Any]:
    """adaptive-spsa options with ``evaluations = 3 N + 51`` (25 calibration steps)."""
    return {"iterations": (evaluations - 51) // 3}


_ADAM30 = {"iterations": 30, "learning_rate": 0.2}

SETUPS: tuple[Setup, ...] = (
    Setup("paper <J> spsa-501 majority", optimizer_options=_spsa(501)),
    Setup("paper <J> spsa-1503 majority", optimizer_options=_spsa(1503)),
    Setup("cvar0.05 spsa-1503 majority", optimizer_options=_spsa(1503), alpha=0.05),
    Setup("cvar0.1 spsa-1503 majority", optimizer_options=_spsa(1503), alpha=0.1),
    Setup("cvar0.05 spsa-501 lowest", optimizer_options=_spsa(501), alpha=0.05,
          readout="lowest"),
    Setup("cvar0.1 spsa-1503 lowest", optimizer_options=_spsa(1503), alpha=0.1,
          readout="lowest"),
    Setup("cvar0.05 adam-adjoint-30 majority", optimizer="adam-adjoint",
          optimizer_options=_ADAM30, alpha=0.05),
    Setup("cvar0.05 adam-adjoint-30 lowest", optimizer="adam-adjoint",
          optimizer_options=_ADAM30, alpha=0.05, readout="lowest"),
    Setup("cvar0.5->0.05 adam-adjoint-30 majority", optimizer="adam-adjoint",
          optimizer_options=_ADAM30, alpha=0.5, final_alpha=0.05),
    Setup("cvar0.5->0.05 adam-adjoint-30 lowest", optimizer="adam-adjoint",
          optimizer_options=_ADAM30, alpha=0.5, final_alpha=0.05, readout="lowest"),
    Setup("FA-2 cvar0.05 adam-adjoint-30 lowest", optimizer="adam-adjoint",
          optimizer_options=_ADAM30, alpha=0.05, readout="lowest", layers=2),
    Setup("qaoa-p3 <J> adam-adjoint-25 majority", optimizer="adam-adjoint",
          optimizer_options={"iterations": 25}, qaoa=3),
    Setup("qaoa-p3 <J> adam-adjoint-25 lowest", optimizer="adam-adjoint",
          optimizer_options={"iterations": 25}, qaoa=3, readout="lowest"),
    Setup("qaoa-p3 cvar0.1 adam-adjoint-25 lowest", optimizer="adam-adjoint",
          optimizer_options={"iterations": 25}, qaoa=3, alpha=0.1, readout="lowest"),
)
"""The probe's setups: FA with 5 layers unless named otherwise; adaptive SPSA's evaluations
include its 51 of calibration and final evaluation; adam-adjoint's count one per gradient."""


def _objective(s: Setup, optimizer: Any) -> Expectation | CVaR:
    if s.alpha is None:
        return Expectation()
    if s.final_alpha is None:
        return CVaR(alpha=s.alpha)
    # the schedule ends at the optimizer's last gradient step (its final evaluation is at
    # final_alpha too)
    budget = evaluation_budget(optimizer) or 1
    return CVaR(alpha=s.alpha, final_alpha=s.final_alpha, horizon=max(1, budget - 1))


def solve(s: Setup, j: NDArray[np.float64], rng: np.random.Generator, *,
          cache: dict[int, Any]) -> tuple[int, float, float]:
    """One decision: ``(chosen code, wall time [s], final probability of argmin J)``."""
    t0 = time.perf_counter()
    cost = DiagonalCost(j)
    optimizer = make_optimizer(s.optimizer, s.optimizer_options)
    objective = _objective(s, optimizer)
    if s.qaoa:
        ansatz: Any = build_qaoa(cost, s.qaoa)
        x0 = qaoa_initial_parameters(ansatz)
        engine = make_engine("statevector")
    else:
        key = s.layers
        if key not in cache:
            cache[key] = (build_ansatz(layers=s.layers), make_engine("statevector"))
        ansatz, engine = cache[key]
        x0 = initial_parameters(ansatz, rng, scale=s.init_scale)
    prepared = engine.prepare(ansatz, cost, objective=objective)
    res = optimizer.minimize(prepared.energies, x0, rng=rng)
    counts = prepared.sample(res.x_array, SHOTS, rng)
    bitstring, _ = read_out(counts, s.readout, cost)
    dt = time.perf_counter() - t0
    return int(bitstring, 2), dt, float(prepared.probabilities(res.x_array)[cost.argmin])


def random_shots(j: NDArray[np.float64], rng: np.random.Generator) -> tuple[int, float, float]:
    """The control: ``SHOTS`` uniformly random codes, the lowest ``J`` kept."""
    t0 = time.perf_counter()
    codes = rng.integers(0, j.size, size=SHOTS)
    return int(codes[np.argmin(j[codes])]), time.perf_counter() - t0, 1.0 / j.size


def reference_time(repeats: int = 5) -> float:
    """One ``<J>`` evaluation of FA-5 at 10 qubits on the statevector engine [s] (batch 3)."""
    a = build_ansatz(layers=5)
    pr = make_engine("statevector").prepare(a, DiagonalCost(np.linspace(0, 1, 1024)))
    x = np.random.default_rng(0).normal(size=(3, a.n_params))
    return best_time(lambda: pr.energies(x), 300, repeats) / 3


def probe(setups: tuple[Setup, ...], n_costs: int, seed: int) -> None:
    """Print the share of decisions equal to argmin J (typical / near-ties)."""
    costs = {kind: [synthetic_cost(np.random.default_rng([seed, i, int(kind == "ties")]),
                                   near_tie=kind == "ties") for i in range(n_costs)]
             for kind in ("typical", "ties")}
    t_ref = reference_time()
    print(f"\nprobe (seed {seed}): {n_costs} typical + {n_costs} near-tie synthetic J over "
          f"1024 codes, {SHOTS} shots; share of decisions = argmin J; mean final probability "
          f"of argmin J; median solve time [ms] and in units of one <J> evaluation "
          f"({1e3 * t_ref:.4f} ms, measured in this run)")
    print(f"{'setup':40s} {'evals':>6s} {'typical':>8s} {'ties':>6s} {'p(argmin)':>9s} "
          f"{'ms':>7s} {'x eval':>7s}")
    cache: dict[int, Any] = {}
    rows: list[tuple[str, Callable[[NDArray[np.float64], np.random.Generator],
                                   tuple[int, float, float]], str]] = []
    for s in setups:
        budget = evaluation_budget(make_optimizer(s.optimizer, s.optimizer_options))
        rows.append((s.name, partial(solve, s, cache=cache), str(budget)))
    rows.append(("random-shots (1024 uniform, lowest J)", random_shots, "-"))
    for name, fn, ev in rows:
        hits: dict[str, float] = {}
        times: list[float] = []
        probs: list[float] = []
        for kind, js in costs.items():
            ok = 0
            for i, j in enumerate(js):
                code, dt, p_best = fn(j, np.random.default_rng([seed, i, 7]))
                ok += int(code == int(np.argmin(j)))
                times.append(dt)
                probs.append(p_best)
            hits[kind] = ok / len(js)
        med = statistics.median(times)
        print(f"{name:40s} {ev:>6s} {hits['typical']:8.2f} {hits['ties']:6.2f} "
              f"{statistics.mean(probs):9.3f} {1e3 * med:7.1f} {med / t_ref:7.0f}", flush=True)


# ---------------------------------------------------------------------------------------------
# timing


def best_time(fn: Callable[[], object], calls: int, repeats: int) -> float:
    """Best (over ``repeats``) wall time of one call [s]."""
    fn()
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


def timing(repeats: int, seed: int, aer_max_qubits: int) -> None:
    """Print per-parameter-set costs (see the module docstring)."""
    rng = np.random.default_rng(seed)
    print("timing: FA ansatz, 5 layers, per parameter set [ms] (best of "
          f"{repeats}); batches of 3 (an SPSA iteration)")
    print(f"{'qubits':>6s} {'<J> sv':>9s} {'CVaR sv':>9s} {'CVaR/<J>':>9s} {'grad sv':>9s} "
          f"{'grad/<J>':>9s} {'<J> aer':>9s} {'aer/sv':>8s}")
    for n in (10, 12, 14, 16):
        a = build_ansatz(grouped_layout(n), layers=5)
        cost = DiagonalCost(rng.normal(size=1 << n))
        x = rng.normal(size=(3, a.n_params))
        sv = make_engine("statevector")
        ej = sv.prepare(a, cost)
        ec = sv.prepare(a, cost, objective=CVaR(alpha=0.1))
        calls = max(3, 3000 >> (n - 10))
        t_j = best_time(partial(ej.energies, x), calls, repeats) / 3
        t_c = best_time(partial(ec.energies, x), calls, repeats) / 3
        t_g = best_time(partial(ec.value_and_gradient, x[0]), max(3, calls // 10), repeats)
        aer_txt = f"{'-':>9s} {'-':>8s}"
        if n <= aer_max_qubits:
            ea = make_engine("aer").prepare(a, cost)
            t_a = best_time(partial(ea.energies, x), max(2, calls // 100),
                            max(1, repeats // 2)) / 3
            aer_txt = f"{1e3 * t_a:9.3f} {t_a / t_j:8.0f}"
        print(f"{n:6d} {1e3 * t_j:9.4f} {1e3 * t_c:9.4f} {t_c / t_j:9.2f} {1e3 * t_g:9.3f} "
              f"{t_g / t_j:9.1f} {aer_txt}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--costs", type=int, default=30, help="synthetic J's of each kind")
    ap.add_argument("--repeats", type=int, default=5, help="timing repeats; the best counts")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--aer-max-qubits", type=int, default=16,
                    help="largest qubit count timed on Aer")
    ap.add_argument("--skip-timing", action="store_true")
    ap.add_argument("--skip-probe", action="store_true")
    ap.add_argument("--setups", default="", help="comma-separated substrings of setup names")
    args = ap.parse_args()
    if not args.skip_timing:
        timing(args.repeats, args.seed, args.aer_max_qubits)
    if not args.skip_probe:
        chosen = SETUPS
        if args.setups:
            keys = [k.strip() for k in args.setups.split(",") if k.strip()]
            chosen = tuple(s for s in SETUPS if any(k in s.name for k in keys))
        probe(chosen, args.costs, args.seed)


if __name__ == "__main__":
    main()

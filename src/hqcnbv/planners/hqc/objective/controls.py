"""The random-shots control at three budgets beside a planning step's decision, on its ``J``."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["BUDGETS", "CONTROL_KEY", "DRAWS_PER_EVALUATION_TIME", "best_of_draws",
           "min_rank_probabilities", "control_generator", "control_record", "step_controls"]

BUDGETS: tuple[str, ...] = ("samples", "evaluations", "time")
"""The three budgets of the random control, in the order of the record."""

CONTROL_KEY = 0x0C7A1
"""The spawn-key element that separates the controls' generator from the planner's."""

DRAWS_PER_EVALUATION_TIME = 32768
"""Default ``ObjectiveOptions.draws_per_evaluation_time``: uniform draws + ``J`` lookups that
cost as much time as one cost evaluation of the default circuit (statevector engine, 10 qubits,
CVaR with adjoint gradients). ``benchmarks/bench_controls.py`` measured 1012 us per evaluation
against 30.8 ns per draw (ratio 32,827) on the tuning scenes; re-measure on another machine and
set the option."""


def min_rank_probabilities(n_used: int, draws: int) -> NDArray[np.float64]:
    """``P(M = k)`` for ``k = 0 .. n_used - 1``: the lowest index among ``draws`` uniform
    draws over ``n_used`` items (:func:`control_record`'s notes)."""
    u = int(n_used)
    k = np.arange(u, dtype=np.float64)
    tail = (np.exp(float(draws) * np.log1p(-k / u)) if draws > 0
            else np.where(k == 0, 1.0, 0.0))  # P(M >= k)
    return np.asarray(tail - np.append(tail[1:], 0.0), dtype=np.float64)


def best_of_draws(n_used: int, draws: int, v: float) -> int:
    """The lowest index among ``draws`` uniform draws over ``n_used`` items, by inversion at
    the uniform ``v`` in ``(0, 1)`` (:func:`control_record`'s notes)."""
    u = int(n_used)
    if draws <= 0 or u <= 1:
        return 0
    share = -math.expm1(math.log(max(float(v), 1e-300)) / float(draws))  # 1 - v**(1/N)
    return min(u - 1, max(0, math.ceil(u * share - 1e-12) - 1))


def control_generator(rng: np.random.Generator, view: int) -> np.random.Generator:
    """The controls' generator for this view, derived from ``rng``'s seed sequence without
    drawing from ``rng`` (a generator without one: entropy 0)."""
    seq = getattr(rng.bit_generator, "seed_seq", None)
    if isinstance(seq, np.random.SeedSequence):
        entropy, key = seq.entropy, tuple(seq.spawn_key)
    else:
        entropy, key = 0, ()
    return np.random.default_rng(np.random.SeedSequence(
        entropy, spawn_key=(*key, CONTROL_KEY, int(view))))


def _regret(j: float, low: float, spread: float) -> dict[str, Any]:
    r = float(j) - low
    return {"hit": bool(r <= 0.0), "regret": r, "regret_norm": r / spread if spread > 0 else 0.0}


def step_controls(values: NDArray[np.float64], used: NDArray[np.intp], decision: int, *,
                  evaluations: int, shots: int, draws_per_evaluation_time: int,
                  rng: np.random.Generator, view: int) -> dict[str, Any]:
    """:func:`control_record` of a planning step, its draws from :func:`control_generator`
    of the planner's ``rng`` at ``view`` (the step's own generator is never drawn from)."""
    return control_record(values, used, decision, shots=shots, evaluations=evaluations,
                          draws_per_evaluation_time=draws_per_evaluation_time,
                          rng=control_generator(rng, view))


def control_record(j: NDArray[np.float64], used: NDArray[np.intp], decision: int, *,
                   shots: int, evaluations: int, draws_per_evaluation_time: int,
                   rng: np.random.Generator) -> dict[str, Any]:
    """The three random controls beside the decision, on one step's ``J``.

    Parameters
    ----------
    j : ndarray of float
        ``J`` on every code.
    used : ndarray of int
        The codes that name kept candidates (the controls draw over these; none: all codes).
    decision : int
        The step's decided code.
    shots, evaluations, draws_per_evaluation_time : int
        The counts that define the budgets (notes).
    rng : numpy.random.Generator
        The controls' own generator (:func:`control_generator`); one draw per budget.

    Returns
    -------
    dict
        ``n_used``, ``n_evaluations``, ``draws`` (the count per budget), ``decision`` and one
        entry per budget (:data:`BUDGETS`), each ``hit``, ``regret``, ``regret_norm``, the
        budgets also ``p_hit`` and ``expected_regret_norm``.

    Notes
    -----
    Beside a step's decision, the best of ``N`` codes drawn uniformly over the used codes, for
    three counts ``N``:

    - ``samples``: the circuit's readout shots, the budget of the ``random-shots`` arm;
    - ``evaluations``: the circuit's cost evaluations that step times ``shots`` (each
      evaluation reads a whole distribution, so random sampling gets as many draws per
      evaluation as the readout has shots);
    - ``time``: the circuit's cost evaluations times ``draws_per_evaluation_time``, the uniform
      draws and ``J`` lookups that cost as much time as one circuit evaluation (a count
      measured by ``benchmarks/bench_controls.py``: budgets are counts, so runs stay
      deterministic).

    Each is recorded as whether it hits a minimum of ``J`` (ties count) and its regret
    ``J_chosen - J_min``, also normalised by the spread ``J_max - J_min`` over the used codes
    (0 when flat), with the same numbers for the decision itself (whose code may be unused:
    its normalised regret then exceeds 1).

    *The best of N without N draws.* With the ``U`` used codes sorted by ``J`` (stable), the
    lowest sorted index ``M`` among ``N`` independent uniform draws has ``P(M >= k) = ((U - k) /
    U)**N``; inverting it at one uniform ``v`` gives ``M = max(0, ceil(U (1 - v**(1/N))) - 1)``,
    distributed exactly as the best of ``N`` literal draws, at one generator call whatever
    ``N`` is. Its expectations are exact too: ``p_hit = 1 - (1 - t / U)**N`` with ``t`` the
    codes at the minimum, and ``E[J_(M)] = sum_k J_(k) P(M = k)``.

    The draws come from a generator of their own (:func:`control_generator`), so the record
    never changes the planner's stream or its decisions.
    """
    codes = np.asarray(used, dtype=np.intp)
    if codes.size == 0:
        codes = np.arange(j.size)
    sj = np.sort(np.asarray(j, dtype=np.float64)[codes], kind="stable")
    low, spread = float(sj[0]), float(sj[-1] - sj[0])
    draws = {"samples": int(shots), "evaluations": int(evaluations) * int(shots),
             "time": int(evaluations) * int(draws_per_evaluation_time)}
    out: dict[str, Any] = {"n_used": int(codes.size), "n_evaluations": int(evaluations),
                           "draws": draws,
                           "decision": _regret(float(j[int(decision)]), low, spread)}
    ties = int(np.count_nonzero(sj <= low))
    for name in BUDGETS:
        n = draws[name]
        rec = _regret(float(sj[best_of_draws(sj.size, n, float(rng.random()))]), low, spread)
        p = min_rank_probabilities(sj.size, n)
        rec["p_hit"] = float(p[:ties].sum())
        rec["expected_regret_norm"] = (float(p @ (sj - low)) / spread) if spread > 0 else 0.0
        out[name] = rec
    return out

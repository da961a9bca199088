"""Statistics over seeds and the convergence metrics of one optimisation (one planning step of
``hqc``), comparable across Hamiltonians whose raw energies are not.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "GAP_TOL",
    "SMOOTH_WINDOW",
    "Stat",
    "stat",
    "smooth",
    "trace_gaps",
    "trace_metrics",
    "run_gap_curve",
]

#: Remaining fraction of the initial gap that counts as converged.
GAP_TOL = 0.10
#: Trailing moving-average window of the smoothed cost [iterations].
SMOOTH_WINDOW = 10


@dataclass(frozen=True)
class Stat:
    """Mean, sample standard deviation (ddof 1; 0 for one value) and count."""

    mean: float
    std: float
    n: int

    def fmt(self, digits: int = 1, scale: float = 1.0, unit: str = "") -> str:
        """``"mean ± std (n=N)"``; ``"n/a"`` without data."""
        if self.n == 0 or not math.isfinite(self.mean):
            return "n/a"
        return (f"{self.mean * scale:.{digits}f} ± {self.std * scale:.{digits}f}{unit} "
                f"(n={self.n})")

    def to_dict(self) -> dict[str, Any]:
        return {"mean": self.mean, "std": self.std, "n": self.n}


def stat(values: Iterable[float]) -> Stat:
    """:class:`Stat` of the finite values in ``values``."""
    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if arr.size == 0:
        return Stat(math.nan, math.nan, 0)
    std = float(np.std(arr, ddof=1)) if arr.size > 1 else 0.0
    return Stat(float(np.mean(arr)), std, int(arr.size))


def smooth(values: Sequence[float] | NDArray[np.float64], window: int = SMOOTH_WINDOW
           ) -> NDArray[np.float64]:
    """Trailing moving average with a growing window at the start."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return x
    c = np.cumsum(np.insert(x, 0, 0.0))
    idx = np.arange(1, x.size + 1)
    lo = np.maximum(0, idx - window)
    return (c[idx] - c[lo]) / (idx - lo)


def trace_gaps(cost_trace: Sequence[float], ground_energy: float) -> NDArray[np.float64] | None:
    """Normalised gaps ``(c_i - E0) / (c_0 - E0)``; ``None`` if the start is at the ground."""
    c = np.asarray([math.nan if v is None else v for v in cost_trace], dtype=float)
    if c.size == 0 or not math.isfinite(c[0]) or not math.isfinite(ground_energy):
        return None
    scale = c[0] - ground_energy
    if scale <= 1e-9 * max(1.0, abs(ground_energy)):
        return None
    return np.asarray((c - ground_energy) / scale, dtype=float)


def trace_metrics(cost_trace: Sequence[float], final_energy: float | None,
                  ground_energy: float | None, *, tol: float = GAP_TOL,
                  window: int = SMOOTH_WINDOW) -> dict[str, float | None]:
    """``cost_start``, ``final_gap`` and ``iters_to_tol`` of one optimisation.

    Notes
    -----
    The *normalised gap* of iteration ``i`` is ``g_i = (c_i - E0) / (c_0 - E0)``, the fraction
    of the initial gap to the Hamiltonian's own exact ground energy ``E0`` that remains (1 at
    the start, 0 at the ground state). ``final_gap`` is that of the step's final energy;
    ``iters_to_tol`` is the first iteration (1-based) at which the trailing moving average
    (window :data:`SMOOTH_WINDOW`) of ``g`` falls to :data:`GAP_TOL` or below, ``None`` if it
    never does; ``iterations`` is the trace's length (comparisons count a step that never
    converges at ``iterations``).
    """
    out: dict[str, float | None] = {"cost_start": None, "final_gap": None, "iters_to_tol": None,
                                    "iterations": float(len(cost_trace)) if cost_trace else None}
    if ground_energy is None or not cost_trace:
        return out
    out["cost_start"] = float(cost_trace[0]) if cost_trace[0] is not None else None
    gaps = trace_gaps(cost_trace, float(ground_energy))
    if gaps is None:
        return out
    scale = float(cost_trace[0]) - float(ground_energy)
    final = final_energy if final_energy is not None else cost_trace[-1]
    out["final_gap"] = (float(final) - float(ground_energy)) / scale
    sm = smooth(gaps, window)
    hit = np.flatnonzero(sm <= tol)
    out["iters_to_tol"] = float(hit[0] + 1) if hit.size else None
    return out


def run_gap_curve(views: Sequence[Mapping[str, Any]], window: int = SMOOTH_WINDOW
                  ) -> list[float] | None:
    """One run's mean smoothed normalised gap against iteration (Fig. 4, left).

    Every planning step's cost trace (a view's ``diagnostics``) is normalised
    (:func:`trace_gaps`), smoothed (:func:`smooth`), padded with its last value to the longest
    trace of the run, and the steps are averaged; ``None`` if no step has a usable trace.
    """
    traces = []
    for v in views:
        d = v.get("diagnostics") or {}
        if d.get("cost_trace") and d.get("ground_energy") is not None:
            g = trace_gaps(d["cost_trace"], float(d["ground_energy"]))
            if g is not None and np.all(np.isfinite(g)):
                traces.append(smooth(g, window))
    if not traces:
        return None
    n = max(len(tr) for tr in traces)
    padded = np.asarray([np.pad(tr, (0, n - len(tr)), mode="edge") for tr in traces])
    return [float(x) for x in padded.mean(axis=0)]

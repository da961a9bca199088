"""Variational optimizers of HQC-NBV (paper section 4.2.3, Algorithm 1): ``adaptive-spsa`` (the
paper's), ``spsa`` (plain Spall SPSA), ``cobyla`` and ``powell`` (scipy baselines), and the
gradient optimizers of :mod:`.gradient`. The exact ground-state control is a solver beside
them, :mod:`hqcnbv.quantum.exact`.
"""

from __future__ import annotations

from hqcnbv.quantum.optimizers.base import (
    OPTIMIZERS,
    BatchObjective,
    CountedObjective,
    Optimizer,
    OptimizeResult,
    evaluation_budget,
    make_optimizer,
    optimizer_class,
    optimizer_names,
)
from hqcnbv.quantum.optimizers.scipy_opt import Cobyla, Powell, ScipyOptions
from hqcnbv.quantum.optimizers.spsa import (
    SPSA,
    AdaptiveLearningRate,
    AdaptiveSPSA,
    AdaptiveSPSAOptions,
    SPSAOptions,
    calibrate_gain,
    spsa_evaluation_count,
)

__all__ = [
    "BatchObjective",
    "CountedObjective",
    "evaluation_budget",
    "OptimizeResult",
    "Optimizer",
    "make_optimizer",
    "optimizer_class",
    "optimizer_names",
    "OPTIMIZERS",
    "Cobyla",
    "Powell",
    "ScipyOptions",
    "SPSA",
    "AdaptiveLearningRate",
    "AdaptiveSPSA",
    "AdaptiveSPSAOptions",
    "SPSAOptions",
    "calibrate_gain",
    "spsa_evaluation_count",
]

"""Variational optimizers of HQC-NBV (paper section 4.2.3, Algorithm 1).

Registered names: ``adaptive-spsa`` (the paper's), ``spsa`` (plain Spall SPSA), ``cobyla`` and
``powell`` (scipy baselines). The exact ground-state control is a solver beside them,
:mod:`hqcnbv.quantum.exact`.

Examples
--------
>>> import numpy as np
>>> opt = make_optimizer("spsa", {"iterations": 20})
>>> res = opt.minimize(lambda t: np.sum(t**2, axis=1), np.ones(2), rng=np.random.default_rng(0))
>>> res.n_evaluations == 3 * 20 + 2 * 25 + 1
True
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

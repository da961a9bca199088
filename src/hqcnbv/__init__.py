"""hqcnbv: hybrid quantum-classical next-best-view planning (HQC-NBV, Yu and Chen, ICCV 2025).

The package is organised by concept:

- :mod:`hqcnbv.world` -- scenes, occupancy grids, real ROS maps;
- :mod:`hqcnbv.sensor` -- the 2D camera and its ray casting;
- :mod:`hqcnbv.motion` -- trajectory validation and the classical fallback;
- :mod:`hqcnbv.loop` -- the exploration loop (Algorithm 1) and episode records;
- :mod:`hqcnbv.planners` -- the planner protocol, registry and planners;
- :mod:`hqcnbv.quantum` -- encoding, Hamiltonian, ansatz, engines, optimizers;
- :mod:`hqcnbv.experiments` -- the paper's experiments and report;
- :mod:`hqcnbv.plotting` -- figures (matplotlib imported lazily);
- :mod:`hqcnbv.cli` -- the ``hqcnbv`` command.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("hqcnbv")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]

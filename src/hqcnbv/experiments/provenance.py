"""Where a sweep ran: the machine, the package versions and the source revision, recorded by
``hqcnbv reproduce`` in every sweep session (``sweep.json``) so that a report rebuilt later,
elsewhere or from ``results.parquet`` names the machine and the commit that produced the runs,
not the ones that rendered the report.
"""

from __future__ import annotations

import importlib.metadata
import os
import platform
import subprocess
from pathlib import Path
from typing import Any

__all__ = ["PACKAGES", "machine_info", "source_revision", "UNKNOWN"]

#: Packages whose versions a report lists.
PACKAGES = ("hqcnbv", "numpy", "scipy", "qiskit", "qiskit-aer", "matplotlib", "dask",
            "distributed", "rich", "pyarrow")
#: The revision when the package does not run from a git checkout.
UNKNOWN = "unknown"


def machine_info() -> dict[str, Any]:
    """Platform, CPU count, Python and package versions."""
    versions = {}
    for p in PACKAGES:
        try:
            versions[p] = importlib.metadata.version(p)
        except importlib.metadata.PackageNotFoundError:
            versions[p] = "not installed"
    return {"platform": platform.platform(), "machine": platform.machine(),
            "processor": platform.processor() or platform.machine(),
            "cpu_count": os.cpu_count(), "python": platform.python_version(),
            "packages": versions}


def _git(args: list[str], cwd: Path) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True,
                             timeout=10, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else None


def source_revision(path: str | Path | None = None) -> dict[str, str]:
    """The git revision of the source the package runs from.

    Parameters
    ----------
    path : str or Path, optional
        A directory inside the checkout (default: this package's directory).

    Returns
    -------
    dict
        ``{"describe": ..., "commit": ...}``: ``git describe --always --dirty --tags`` and
        ``git rev-parse HEAD``; both :data:`UNKNOWN` outside a git checkout (an installed
        wheel) or without git.
    """
    pkg = Path(__file__).resolve().parents[1]
    cwd = Path(path) if path is not None else pkg
    # an installed copy inside some other repository must not report that repository
    if path is None and _git(["ls-files", "--error-unmatch", "__init__.py"], pkg) is None:
        return {"describe": UNKNOWN, "commit": UNKNOWN}
    describe = _git(["describe", "--always", "--dirty", "--tags"], cwd)
    commit = _git(["rev-parse", "HEAD"], cwd)
    return {"describe": describe or UNKNOWN, "commit": commit or UNKNOWN}

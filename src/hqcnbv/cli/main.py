"""Entry point of the ``hqcnbv`` command (placeholder until the CLI lands)."""

from __future__ import annotations

import sys

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    sys.stderr.write("hqcnbv: the command line is not built yet\n")
    return 2

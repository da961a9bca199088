"""The tabu list of viewpoints whose view revealed nothing."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hqcnbv.world.grid import UNKNOWN

__all__ = ["ViewTabu", "Viewpoint"]

Viewpoint = tuple[int, int, int]
"""A viewpoint on the grid: ``(row, col, heading index)``."""


class ViewTabu:
    """Viewpoints never proposed again.

    Parameters
    ----------
    enabled : bool
        Whether views that reveal nothing are listed at all.

    Notes
    -----
    The last proposal (:meth:`proposed`) goes on the list when, at the next :meth:`update`,
    the map knows no more cells than it did when the proposal was made: its view left the map
    unchanged, and proposing it again would do the same.
    """

    def __init__(self, *, enabled: bool = True) -> None:
        self.enabled = enabled
        self.clear()

    def clear(self) -> None:
        """Forget every viewpoint (a new episode)."""
        self._listed: set[Viewpoint] = set()
        self._last: Viewpoint | None = None
        self._last_known = -1

    def update(self, m: NDArray[np.int8]) -> None:
        """List the last proposal if the map ``m`` knows no more cells than before it."""
        known = int(np.count_nonzero(m != UNKNOWN))
        if self.enabled and self._last is not None and known <= self._last_known:
            self._listed.add(self._last)
        self._last = None
        self._last_known = known

    def proposed(self, viewpoint: Viewpoint) -> None:
        """Record the viewpoint proposed after the last :meth:`update`."""
        self._last = viewpoint

    def __contains__(self, viewpoint: object) -> bool:
        return viewpoint in self._listed

    def __len__(self) -> int:
        return len(self._listed)

    def listed(self) -> frozenset[Viewpoint]:
        """The listed viewpoints."""
        return frozenset(self._listed)

"""Camera sensing: field of view, range and exact grid line of sight."""

from __future__ import annotations

from hqcnbv.sensor.camera import Camera, candidate_cells, observe, visible_cells

__all__ = ["Camera", "candidate_cells", "observe", "visible_cells"]

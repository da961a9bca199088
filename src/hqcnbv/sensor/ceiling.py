"""The coverage ceiling: the most of a scene the camera can ever see from where the robot can go
(a coverage target above it can never be met).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hqcnbv.foundation.validation import check_int
from hqcnbv.motion.model import MotionModel
from hqcnbv.sensor.camera import Camera, visible_cells
from hqcnbv.world.generate.reach import reachable_cells, standable_cells
from hqcnbv.world.grid import FREE, OCCUPIED
from hqcnbv.world.pose import Pose
from hqcnbv.world.scenemodel import Scene

__all__ = ["Ceiling", "ceiling", "coverage_ceiling", "reachable_from_start"]


@dataclass(frozen=True)
class Ceiling:
    """The coverage ceiling of a scene and its counts.

    Attributes
    ----------
    ceiling : float
        Visible free cells over all free cells, in ``[0, 1]`` (1 for a scene with no free
        cell).
    n_free, n_visible, n_reachable : int
        Free cells, free cells visible from a reachable pose, reachable cells.
    n_views : int
        Views of the first pass.
    n_checked : int
        Cells tested in the second pass.
    visible : ndarray of bool
        The visible free cells (not in :meth:`to_dict`).
    """

    ceiling: float
    n_free: int
    n_visible: int
    n_reachable: int
    n_views: int
    n_checked: int
    visible: NDArray[np.bool_]

    def to_dict(self) -> dict[str, Any]:
        return {"ceiling": self.ceiling, "n_free": self.n_free, "n_visible": self.n_visible,
                "n_reachable": self.n_reachable, "n_views": self.n_views,
                "n_checked": self.n_checked}


def reachable_from_start(scene: Scene, motion: MotionModel) -> NDArray[np.bool_]:
    """The reachable cells of ``scene`` for ``motion`` (see :func:`ceiling`)."""
    occ = scene.occupancy
    res = scene.resolution
    standable = standable_cells(occ, res, motion.clearance)
    known = np.where(occ, np.int8(OCCUPIED), np.int8(FREE))
    x, y = scene.start.x, scene.start.y
    n_rows, n_cols = occ.shape
    row = min(max(int(math.floor(y / res)), 0), n_rows - 1)
    col = min(max(int(math.floor(x / res)), 0), n_cols - 1)
    seeds = np.zeros_like(standable)
    for r in range(max(0, row - 1), min(n_rows, row + 2)):
        for c in range(max(0, col - 1), min(n_cols, col + 2)):
            if standable[r, c] and motion.segment_is_valid(
                    known, (x, y), ((c + 0.5) * res, (r + 0.5) * res)):
                seeds[r, c] = True
    return reachable_cells(standable, seeds)


def ceiling(scene: Scene, camera: Camera | None = None, clearance: float = 0.25, *,
            stride: int | None = None) -> Ceiling:
    """The coverage ceiling of ``scene`` with its counts.

    Parameters
    ----------
    scene : Scene
    camera : Camera, optional
        Only its range is used (default: the paper's 8 units).
    clearance : float
        Robot clearance radius [units].
    stride : int, optional
        Lattice of the first pass [cells] (default ``max(1, round(range / 4 / resolution))``);
        it changes the work, not the result.

    Notes
    -----
    The ceiling is the fraction of free ground-truth cells visible (:func:`visible_cells`, the
    camera's range, ground-truth occupancy blocking) from some *reachable pose*: the start pose,
    or the centre of a reachable cell (:func:`hqcnbv.world.generate.reach.reachable_cells`: 4-
    connected through cells where the robot stands, seeded by the standable cells next to the
    start that a straight move from the start reaches, ``MotionModel.segment_is_valid``), at any
    heading. The robot may turn to any heading, and the union of the field-of-view wedges over
    all headings is the full disk, so a 360-degree camera of the same range is used.

    It is computed exactly for that set of poses, in two passes:

    1. the union of what is visible from the start and from the reachable cells on a lattice of
       ``stride`` cells (default: a quarter of the range), each view testing only the free cells
       not yet seen; then, for each free cell still unseen (row by row), a view from its nearest
       reachable cell, if that cell has not viewed yet;
    2. every free cell still unseen is tested from its own centre against the reachable cells:
       the line of sight between two cell centres is symmetric (the same segment crosses the
       same cell interiors), so the cell is visible from some reachable cell iff one of them is
       visible from it.

    The first pass only saves work (it sees most cells with few views); the result is that of
    the second test applied to every free cell.

    A coverage target above the ceiling can never be met: the loop's coverage counts observed
    free cells over all free cells.
    """
    cam = Camera() if camera is None else camera
    res = scene.resolution
    motion = MotionModel(scene.width, scene.height, res, clearance)
    if stride is None:
        stride = max(1, int(round(cam.range / 4.0 / res)))
    check_int(stride, "stride", minimum=1)
    occ = scene.occupancy
    free = ~occ
    n_free = int(np.count_nonzero(free))
    reach = reachable_from_start(scene, motion)
    full = Camera(fov=2.0 * math.pi, range=cam.range)
    seen = np.zeros_like(free)
    lattice = np.zeros_like(reach)
    lattice[::stride, ::stride] = True
    poses = [scene.start] + [Pose((c + 0.5) * res, (r + 0.5) * res, 0.0)
                             for r, c in zip(*np.nonzero(reach & lattice), strict=True)]
    for pose in poses:
        rr, cc = visible_cells(occ, pose, full, res, among=free & ~seen)
        seen[rr, cc] = True
    n_checked = 0
    if reach.any():
        _, (near_r, near_c) = ndimage.distance_transform_edt(~reach, return_indices=True)
        used = reach & lattice
        for r, c in np.argwhere(free & ~seen):
            if seen[r, c]:
                continue
            pr, pc = int(near_r[r, c]), int(near_c[r, c])
            if not used[pr, pc]:  # a view from the nearest reachable cell first
                used[pr, pc] = True
                poses.append(Pose((pc + 0.5) * res, (pr + 0.5) * res, 0.0))
                rr, cc = visible_cells(occ, poses[-1], full, res, among=free & ~seen)
                seen[rr, cc] = True
            if not seen[r, c]:
                n_checked += 1
                rr, _ = visible_cells(occ, Pose((c + 0.5) * res, (r + 0.5) * res, 0.0), full,
                                      res, among=reach)
                seen[r, c] = rr.size > 0
    n_vis = int(np.count_nonzero(seen & free))
    value = 1.0 if n_free == 0 else n_vis / n_free
    return Ceiling(value, n_free, n_vis, int(np.count_nonzero(reach)), len(poses), n_checked,
                   seen & free)


def coverage_ceiling(scene: Scene, camera: Camera | None = None,
                     clearance: float = 0.25) -> float:
    """The fraction of free cells the camera can see from some reachable pose, in ``[0, 1]``.

    See :func:`ceiling`.

    Examples
    --------
    >>> from hqcnbv.world import load_scene
    >>> coverage_ceiling(load_scene("S2"))
    1.0
    """
    return ceiling(scene, camera, clearance).ceiling

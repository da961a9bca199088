"""Candidate viewpoints of the oracle bound and the free cells each covers (reads the ground
truth).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from hqcnbv.motion.model import MotionModel
from hqcnbv.sensor.camera import Camera, visible_cells
from hqcnbv.world.grid import FREE, OCCUPIED
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene

__all__ = ["CandidateViews", "candidate_views"]


@dataclass(frozen=True, kw_only=True)
class CandidateViews:
    """Candidate viewpoints and the free cells each covers.

    Attributes
    ----------
    poses : tuple of Pose
        The candidates, position-major (``headings`` consecutive poses per position).
    cover : scipy.sparse.csr_matrix of bool, shape (n_candidates, n_cells)
        ``cover[j, i]``: candidate ``j`` sees free cell ``i`` (flat ``row * n_cols + col``).
    start_cells : ndarray of int
        Flat indices of the free cells the start view sees.
    n_free : int
        Free ground-truth cells.
    n_positions : int
        Lattice positions that satisfy the clearance rule.
    """

    poses: tuple[Pose, ...]
    cover: sp.csr_matrix
    start_cells: NDArray[np.intp]
    n_free: int
    n_positions: int


def _lattice(scene: Scene, spacing: float, clearance: float) -> list[tuple[float, float]]:
    """Lattice positions ``k * spacing`` [units] inside the area that satisfy the clearance rule."""
    gt = np.where(scene.occupancy, OCCUPIED, FREE).astype(np.int8)
    motion = MotionModel(scene.width, scene.height, scene.resolution, clearance)
    nx = int(math.floor(scene.width / spacing + 1e-9))
    ny = int(math.floor(scene.height / spacing + 1e-9))
    out = []
    for j in range(ny + 1):
        for i in range(nx + 1):
            p = (i * spacing, j * spacing)
            if motion.segment_is_valid(gt, p, p):
                out.append(p)
    return out


def _free_visible(scene: Scene, pose: Pose, camera: Camera) -> NDArray[np.intp]:
    """Flat indices of the free ground-truth cells the sensor sees from ``pose``."""
    rows, cols = visible_cells(scene.occupancy, pose, camera, scene.resolution)
    free = ~scene.occupancy[rows, cols]
    return (rows[free] * scene.shape[1] + cols[free]).astype(np.intp)


def candidate_views(scene: Scene, *, spacing: float = 0.5, headings: int = 16,
                    camera: Camera | None = None, clearance: float = 0.25) -> CandidateViews:
    """Build the candidate viewpoints and their covered free cells (reads the ground truth).

    Occlusion does not depend on the heading, so each position's line of sight is computed once
    with a full-circle camera of the same range and cut into the ``headings`` wedges with the
    sensor's own field-of-view test; the result equals :func:`visible_cells` per pose.

    Parameters
    ----------
    scene : Scene
        The scene (its ground truth is read).
    spacing : float
        Lattice spacing [units].
    headings : int
        Headings per position, ``2*pi*k/headings`` [rad] wrapped to ``[-pi, pi)``.
    camera : Camera, optional
        The sensor (default: the loop's camera).
    clearance : float
        Robot clearance radius [units] (the loop's rule).

    Returns
    -------
    CandidateViews
        The candidates, their cover matrix and the start view's cells.

    Notes
    -----
    Candidates are a lattice of positions ``spacing`` apart that satisfy the loop's clearance rule
    on the ground truth (:meth:`MotionModel.segment_is_valid` of a zero-length move on the true
    map), times ``headings`` equally spaced headings. Each candidate covers the *free* cells that
    the true sensor sees from it (:func:`hqcnbv.sensor.visible_cells` on ``scene.occupancy``).
    """
    camera = camera or Camera()
    res = scene.resolution
    thetas = np.array([(2.0 * math.pi * k / headings + math.pi) % (2.0 * math.pi) - math.pi
                       for k in range(headings)])
    full = Camera(fov=2.0 * math.pi, range=camera.range)
    occ = scene.occupancy
    n_cols = scene.shape[1]
    positions = _lattice(scene, spacing, clearance)
    poses: list[Pose] = []
    indptr = [0]
    indices: list[NDArray[np.intp]] = []
    for x, y in positions:
        rows, cols = visible_cells(occ, Pose(x, y, 0.0), full, res)
        free = ~occ[rows, cols]
        rows, cols = rows[free], cols[free]
        flat = (rows * n_cols + cols).astype(np.intp)
        masks = camera.in_fov((cols + 0.5) * res - x, (rows + 0.5) * res - y, thetas)
        for k, th in enumerate(thetas):
            sel = np.sort(flat[masks[k]])
            indices.append(sel)
            indptr.append(indptr[-1] + sel.size)
            poses.append(Pose(float(x), float(y), float(th)))
    idx = np.concatenate(indices) if indices else np.zeros(0, dtype=np.intp)
    cover = sp.csr_matrix((np.ones(idx.size, dtype=bool), idx, np.array(indptr)),
                          shape=(len(poses), occ.size))
    start_cells = np.unique(_free_visible(scene, scene.start, camera))
    return CandidateViews(poses=tuple(poses), cover=cover, start_cells=start_cells,
                          n_free=scene.n_free, n_positions=len(positions))

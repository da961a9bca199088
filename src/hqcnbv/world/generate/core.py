"""Generated scenes: draw a kind, repair it until it is connected, and build the scene."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import DEFAULT_LIMITS, Limits
from hqcnbv.foundation.validation import check_choice, check_int, check_positive
from hqcnbv.world.generate import clutter, maze, rooms
from hqcnbv.world.generate.layout import Draft, Grid, mask_rects
from hqcnbv.world.generate.reach import (
    clearance_disk,
    reach_defects,
    standable_cells,
)
from hqcnbv.world.geometry import Obstacle, rasterise
from hqcnbv.world.pose import Pose
from hqcnbv.world.scenemodel import Scene, check_grid_cells, scene_from_dict

__all__ = ["KINDS", "Kind", "MAX_DRAWS", "GeneratedScene", "generate", "generate_scene", "repair"]

MAX_DRAWS = 50



@dataclass(frozen=True)
class Kind:
    """One scene kind: its module's functions.

    Attributes
    ----------
    draw : callable
        ``draw(rng, grid) -> Draft``.
    fits : callable
        ``fits(grid) -> str | None``: why the kind does not fit the grid.
    finish : callable
        ``finish(draft, kept) -> dict | None``: the features once the repair kept the
        obstacles ``kept`` (indices into the draft's), ``None`` if the kind lost its
        character (the draft is then redrawn).
    summary : callable
        ``summary(features) -> str`` for the scene's description.
    """

    draw: Callable[[np.random.Generator, Grid], Draft]
    fits: Callable[[Grid], str | None]
    finish: Callable[[Draft, list[int]], dict[str, Any] | None]
    summary: Callable[[dict[str, Any]], str]


#: The kinds by name.
KINDS: dict[str, Kind] = {
    name: Kind(mod.draw, mod.fits, mod.finish, mod.summary)
    for name, mod in (("rooms", rooms), ("maze", maze), ("clutter", clutter))}


@dataclass(frozen=True)
class GeneratedScene:
    """A generated scene and how it came about.

    Attributes
    ----------
    scene : Scene
    kind : str
    seed : int
    features : dict
        What the kind drew (see the kind's module), JSON-ready.
    repairs : dict
        ``draws`` (draws made), ``removed`` (obstacles removed), ``filled_cells``.
    """

    scene: Scene
    kind: str
    seed: int
    features: dict[str, Any] = field(default_factory=dict)
    repairs: dict[str, int] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "seed": self.seed, "scene": self.scene.to_dict(),
                "features": self.features, "repairs": dict(self.repairs)}


def _check(kind: Any, seed: Any, size: Any, resolution: Any, clearance: Any,
           limits: Limits | None) -> tuple[float, float, Grid]:
    check_choice(kind, "kind", tuple(KINDS))
    check_int(seed, "seed")
    if not isinstance(size, tuple | list) or len(size) != 2:
        raise ConfigError(f"expected (W, H), got {size!r}", field="size")
    for i, v in enumerate(size):
        check_positive(v, f"size[{i}]")
    check_positive(resolution, "resolution")
    check_positive(clearance, "clearance", allow_zero=True)
    width, height = float(size[0]), float(size[1])
    lim = DEFAULT_LIMITS if limits is None else limits
    # the grid first: a tiny resolution makes both the grid and the clearance too large,
    # and the grid is what it asks for
    what = f"{width:g} x {height:g} [units] at resolution {resolution:g}"
    check_grid_cells(width / resolution, height / resolution, limits=limits, error=ConfigError,
                     field="size", what=what)
    cells = round(width / resolution) * round(height / resolution)
    if cells > lim.max_generated_cells:
        raise ConfigError(f"{what} is {cells} cells, above the limit of "
                          f"{lim.max_generated_cells} cells for a generated scene "
                          "(Limits.max_generated_cells)", field="size")
    if not clearance / resolution <= lim.max_clearance_cells:
        raise ConfigError(f"{clearance:g} [units] is {clearance / resolution:.6g} cells at "
                          f"resolution {resolution:g}, above the limit of "
                          f"{lim.max_clearance_cells:g} cells (Limits.max_clearance_cells)",
                          field="clearance")
    for name, v in (("size[0]", width), ("size[1]", height)):
        cells = v / resolution
        if abs(cells - round(cells)) > 1e-6:
            raise ConfigError(f"{v:g} is not a whole number of cells of {resolution:g}",
                              field=name)
    grid = Grid(int(round(height / resolution)), int(round(width / resolution)),
                float(resolution), float(clearance))
    why = KINDS[kind].fits(grid)
    if why is not None:
        raise ConfigError(f"{why} (at clearance {clearance:g})", field="size")
    return width, height, grid


def _stranded_region(stranded: NDArray[np.bool_]) -> NDArray[np.bool_]:
    labels, n = ndimage.label(stranded)
    sizes = np.bincount(labels.ravel(), minlength=n + 1)[1:]
    return np.asarray(labels == 1 + int(np.argmax(sizes)), dtype=bool)


def repair(draft: Draft,
           grid: Grid) -> tuple[list[Obstacle], dict[str, int], list[int]] | None:
    """Repair a draft until it is connected.

    Returns
    -------
    (obstacles, counts, kept) or None
        The repaired obstacles (the kept ones of the draft, then the fills),
        ``{"removed": ..., "filled_cells": ...}`` and the indices of the kept draft
        obstacles; ``None`` when the draft must be redrawn.

    Notes
    -----
    ``generate(kind, seed)`` draws with ``np.random.default_rng(seed)`` alone, so a scene
    depends only on ``(kind, seed, size, resolution, clearance)``. A draw is *connected* in the
    sense of :func:`hqcnbv.world.generate.reach.reach_defects`: every cell where the robot can
    stand is reachable from the start, and every free cell is touched by the robot at some
    reachable cell. The repair (:func:`repair`), in order:

    1. the start cell must be standable, or the draw is redrawn;
    2. while some standable cells are stranded, the latest-drawn removable obstacle (clutter,
       desks; never a wall of a room or a maze) touching the largest stranded region is removed;
       if there is none, the draw is redrawn;
    3. the free cells that are still untouched (slivers and corners narrower than the robot) are
       filled, as grid-aligned rectangles appended to the obstacles;
    4. the kind checks that it kept its character (``Kind.finish``: a hall keeps a rectangle
       and a polygon), or the draw is redrawn.

    Redraws continue the same generator, so they are deterministic too; after
    :data:`MAX_DRAWS` draws the generator gives up with a :class:`RuntimeError` (never observed:
    rooms and mazes are connected by construction and the tests draw many seeds of each kind).
    """
    shape = (grid.n_rows, grid.n_cols)
    res, clr = grid.resolution, grid.clearance
    masks = [rasterise((ob,), shape, res) for ob in draft.obstacles]
    alive = [True] * len(masks)

    def occupancy() -> NDArray[np.bool_]:
        occ = np.zeros(shape, dtype=bool)
        for m, a in zip(masks, alive, strict=True):
            if a:
                occ |= m
        return occ

    if not standable_cells(occupancy(), res, clr)[draft.start]:
        return None
    disk, eight = clearance_disk(clr, res), ndimage.generate_binary_structure(2, 2)
    removed = 0
    while True:
        occ = occupancy()
        defects = reach_defects(occ, draft.start, res, clr)
        if not defects.stranded.any():
            break
        # the obstacles at the edge of the region: within the disk and two cells of it
        edge = ndimage.binary_dilation(
            ndimage.binary_dilation(_stranded_region(defects.stranded), structure=disk),
            structure=eight, iterations=2)
        blockers = [i for i in sorted(draft.removable, reverse=True)
                    if alive[i] and (masks[i] & edge).any()]
        if not blockers:
            return None
        alive[blockers[0]] = False
        removed += 1
    obstacles = [ob for ob, a in zip(draft.obstacles, alive, strict=True) if a]
    fill = defects.untouched
    obstacles += mask_rects(fill, res)
    final = reach_defects(occ | fill, draft.start, res, clr)
    if not final.connected:  # pragma: no cover - filling untouched cells keeps the reach
        return None
    kept = [i for i, a in enumerate(alive) if a]
    return obstacles, {"removed": removed, "filled_cells": int(np.count_nonzero(fill))}, kept


def generate(kind: str, seed: int, *, size: tuple[float, float] = (20.0, 20.0),
             resolution: float = 0.25, clearance: float = 0.25,
             limits: Limits | None = None) -> GeneratedScene:
    """Generate a connected scene of ``kind`` from ``seed``.

    Parameters
    ----------
    kind : str
        ``"rooms"``, ``"maze"`` or ``"clutter"`` (:data:`KINDS`).
    seed : int
        Non-negative; the only source of randomness (``np.random.default_rng(seed)``).
    size : (float, float)
        ``(W, H)`` [units], whole numbers of cells.
    resolution : float
        Cell size [units/cell].
    clearance : float
        Robot clearance radius [units] the scene is made connected for.
    limits : Limits, optional
        ``max_cells`` bounds the grid, ``max_clearance_cells`` the clearance.

    Raises
    ------
    ConfigError
        A bad argument, or a size too small for the kind (naming the least size).

    Examples
    --------
    >>> g = generate("maze", 3, size=(10.0, 8.0))
    >>> g.scene.name, g.features["dead_ends"] > 0
    ('maze-3', True)
    """
    width, height, grid = _check(kind, seed, size, resolution, clearance, limits)
    spec = KINDS[kind]
    rng = np.random.default_rng(seed)
    draws = 0
    while True:
        if draws == MAX_DRAWS:  # pragma: no cover
            raise RuntimeError(f"no connected {kind} scene in {MAX_DRAWS} draws (seed {seed})")
        draws += 1
        draft = spec.draw(rng, grid)
        fixed = repair(draft, grid)
        if fixed is None:
            continue
        obstacles, counts, kept = fixed
        features = spec.finish(draft, kept)
        if features is not None:
            break
    repairs = {"draws": draws, **counts}
    x, y = grid.centre(*draft.start)
    desc = (f"generated {kind} scene, seed {seed}, {width:g} x {height:g} units, resolution "
            f"{resolution:g}, connected at clearance {clearance:g} (hqcnbv scenes --generate): "
            + f"{spec.summary(features)}; repairs: {repairs['removed']} obstacle(s) removed, "
            f"{repairs['filled_cells']} cell(s) filled")
    mapping = {"name": f"{kind}-{seed}", "description": desc, "size": [width, height],
               "resolution": float(resolution), "start": [x, y, draft.theta],
               "obstacles": [ob.to_dict() for ob in obstacles]}
    scene = scene_from_dict(mapping, source=f"{kind}-{seed}", limits=limits)
    return GeneratedScene(Scene(scene.name, width, height, Pose(x, y, draft.theta),
                                scene.obstacles, scene.resolution, desc),
                          kind, int(seed), features, repairs)


def generate_scene(kind: str, seed: int, *, size: tuple[float, float] = (20.0, 20.0),
                   resolution: float = 0.25, clearance: float = 0.25,
                   limits: Limits | None = None) -> Scene:
    """The scene of :func:`generate` (same arguments)."""
    return generate(kind, seed, size=size, resolution=resolution, clearance=clearance,
                    limits=limits).scene


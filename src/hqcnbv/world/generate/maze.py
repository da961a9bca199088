"""The ``maze`` kind: corridors of one random width on a lattice, with dead ends and loops."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hqcnbv.world.generate.layout import Draft, Grid, mask_rects
from hqcnbv.world.geometry import Obstacle

__all__ = ["draw", "fits", "finish", "summary", "maze_spans"]

_TREE_TRIES = 20

Node = tuple[int, int]
Link = tuple[int, int, int, int]  # (i, j, i2, j2) with (i, j) < (i2, j2)


def maze_spans(n: int, count: int, pitch: int, width: int) -> list[tuple[int, int]]:
    """Half-open cell spans ``[a, b)`` of ``count`` maze cells along an axis of ``n`` cells."""
    spans = [(k * pitch, k * pitch + width) for k in range(count)]
    spans[-1] = (spans[-1][0], n)
    return spans


def _counts(grid: Grid, width: int, wall: int) -> tuple[int, int]:
    pitch = width + wall
    return (grid.n_cols + wall) // pitch, (grid.n_rows + wall) // pitch


def _ok(nx: int, ny: int) -> bool:
    return nx >= 2 and ny >= 2 and nx * ny >= 6


def fits(grid: Grid) -> str | None:
    """Why a maze does not fit ``grid`` (at least 2 x 3 maze cells), or ``None``."""
    w = grid.door()
    if _ok(*_counts(grid, w, 1)):
        return None
    need = (2 * w + 1) * grid.resolution, (3 * w + 2) * grid.resolution
    return (f"too small for a maze: needs at least 2 x 3 corridors of {w * grid.resolution:g} "
            f"units, i.e. {need[0]:g} x {need[1]:g} units")


def _spanning_tree(rng: np.random.Generator, nx: int, ny: int) -> set[Link]:
    """A randomised depth-first spanning tree of the ``nx x ny`` lattice."""
    first = (int(rng.integers(nx)), int(rng.integers(ny)))
    seen = {first}
    stack = [first]
    links: set[Link] = set()
    while stack:
        i, j = stack[-1]
        nbrs = [(a, b) for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1))
                if 0 <= a < nx and 0 <= b < ny and (a, b) not in seen]
        if not nbrs:
            stack.pop()
            continue
        nxt = nbrs[int(rng.integers(len(nbrs)))]
        seen.add(nxt)
        links.add(_link((i, j), nxt))
        stack.append(nxt)
    return links


def _link(a: Node, b: Node) -> Link:
    (i, j), (k, m) = sorted((a, b))
    return (i, j, k, m)


def _degrees(links: set[Link], nx: int, ny: int) -> np.ndarray:
    deg = np.zeros((nx, ny), dtype=int)
    for i, j, k, m in links:
        deg[i, j] += 1
        deg[k, m] += 1
    return deg


def _all_links(nx: int, ny: int) -> list[Link]:
    out = [(i, j, i + 1, j) for i in range(nx - 1) for j in range(ny)]
    out += [(i, j, i, j + 1) for i in range(nx) for j in range(ny - 1)]
    return sorted(out)


def _add_loops(rng: np.random.Generator, tree: set[Link], nx: int,
               ny: int) -> set[Link] | None:
    """Open extra walls (loops), keeping a dead end; ``None`` if no wall can be opened so."""
    spare = [lk for lk in _all_links(nx, ny) if lk not in tree]
    order = [spare[int(k)] for k in rng.permutation(len(spare))]
    want = max(1, int(round(rng.uniform(0.05, 0.25) * len(spare))))
    links = set(tree)
    added = 0
    for lk in order:
        if added == want:
            break
        trial = links | {lk}
        if (_degrees(trial, nx, ny) == 1).any():
            links, added = trial, added + 1
    return links if added else None


def draw(rng: np.random.Generator, grid: Grid) -> Draft:
    """Draw a maze.

    Notes
    -----
    The area is cut into an ``nx x ny`` lattice of maze cells: cell ``i`` along x spans the
    columns ``[i p, i p + w)`` (the last one runs to the area's edge), with wall lines of ``t``
    cells between neighbours (pitch ``p = w + t``); the area's border is the outer wall. The
    corridor width ``w`` is drawn between the narrowest door (:meth:`Grid.door`) and 1.75 units,
    the wall thickness between one cell and 0.5 units.

    A randomised depth-first search carves a spanning tree of the lattice (long corridors, every
    leaf a dead end); then a fraction in ``[0.05, 0.25]`` (at least one) of the remaining walls
    is opened, each only if at least one dead end survives it, which makes loops. The features
    hold the lattice and every open link, so the maze graph can be read back from the raster.
    """
    w_min = grid.door()
    width = int(rng.integers(w_min, max(w_min, grid.cells(1.75)) + 1))
    wall = int(rng.integers(1, max(1, grid.cells(0.5)) + 1))
    while not _ok(*_counts(grid, width, wall)) and (width > w_min or wall > 1):
        width, wall = max(w_min, width - 1), max(1, wall - 1)
    nx, ny = _counts(grid, width, wall)
    links = None
    for _ in range(_TREE_TRIES):
        links = _add_loops(rng, _spanning_tree(rng, nx, ny), nx, ny)
        if links is not None:
            break
    if links is None:  # pragma: no cover - a 2 x 3 lattice always has such a wall
        raise RuntimeError("no maze with a loop and a dead end was drawn")
    pitch = width + wall
    xs = maze_spans(grid.n_cols, nx, pitch, width)
    ys = maze_spans(grid.n_rows, ny, pitch, width)
    walls = np.zeros((grid.n_rows, grid.n_cols), dtype=bool)
    for a, _ in xs[1:]:
        walls[:, a - wall:a] = True
    for a, _ in ys[1:]:
        walls[a - wall:a, :] = True
    for i, j, k, m in links:
        if k > i:  # a link along x opens the wall line left of column k
            walls[ys[j][0]:ys[j][1], xs[k][0] - wall:xs[k][0]] = False
        else:
            walls[ys[m][0] - wall:ys[m][0], xs[i][0]:xs[i][1]] = False
    node = (int(rng.integers(nx)), int(rng.integers(ny)))
    (c0, c1), (r0, r1) = xs[node[0]], ys[node[1]]
    deg = _degrees(links, nx, ny)
    features = {
        "lattice": [nx, ny],
        "corridor": round(width * grid.resolution, 10),
        "wall": round(wall * grid.resolution, 10),
        "pitch_cells": pitch,
        "wall_cells": wall,
        "links": [list(lk) for lk in sorted(links)],
        "dead_ends": int((deg == 1).sum()),
        "loops": len(links) - nx * ny + 1,
    }
    theta = round(float(rng.uniform(-math.pi, math.pi)), 4)
    obstacles: list[Obstacle] = list(mask_rects(walls, grid.resolution))
    return Draft(obstacles, ((r0 + r1 - 1) // 2, (c0 + c1 - 1) // 2), theta, features)


def finish(draft: Draft, kept: list[int]) -> dict[str, Any]:
    """The features (a maze's walls are never removed)."""
    return draft.features


def summary(f: dict[str, Any]) -> str:
    """One line for the scene's description."""
    nx, ny = f["lattice"]
    return (f"{nx} x {ny} maze, corridors {f['corridor']:g} units, {f['dead_ends']} dead "
            f"end(s), {f['loops']} loop(s)")

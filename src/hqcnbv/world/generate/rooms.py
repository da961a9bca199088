"""The ``rooms`` kind: an office floor of parallel corridors, rooms on their sides and doors
of random widths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.world.generate.layout import Draft, Grid, cell_rect, mask_rects
from hqcnbv.world.geometry import Obstacle

__all__ = ["draw", "fits", "finish", "summary"]


@dataclass(frozen=True)
class _Sizes:
    """The drawn sizes [cells] of one floor."""

    wall: int
    corridor: int
    door_min: int
    door_max: int
    room_depth: int
    room_min: int
    room_max: int


@dataclass
class _Layer:
    v0: int
    v1: int
    sides: tuple[str, ...]  # "lo" / "hi": the sides that face a corridor


def _frame(grid: Grid) -> tuple[int, int, bool]:
    """``(length, depth, along_x)``: corridors run along the longer side."""
    along_x = grid.n_cols >= grid.n_rows
    return (grid.n_cols, grid.n_rows, True) if along_x else (grid.n_rows, grid.n_cols, False)


def _least(grid: Grid) -> _Sizes:
    door = grid.door()
    return _Sizes(1, max(door, grid.cells(1.25)), door, door, max(grid.cells(2.5), door + 1),
                  max(grid.cells(2.5), door + 2), max(grid.cells(2.5), door + 2))


def _need(s: _Sizes, corridors: int, bands: int) -> int:
    """Depth [cells] of ``corridors`` corridors and ``bands`` room bands at least."""
    walls = 2 * corridors if bands > corridors else 2 * corridors - 1
    return corridors * s.corridor + bands * s.room_depth + walls * s.wall


def fits(grid: Grid) -> str | None:
    """Why an office floor does not fit ``grid`` (one corridor, rooms on one side), or
    ``None``."""
    length, depth, _ = _frame(grid)
    s = _least(grid)
    if depth >= _need(s, 1, 1) and length >= s.room_min:
        return None
    return (f"too small for rooms: needs at least {_need(s, 1, 1) * grid.resolution:g} x "
            f"{s.room_min * grid.resolution:g} units")


def _sizes(rng: np.random.Generator, grid: Grid) -> _Sizes:
    least = _least(grid)
    wall = int(rng.integers(1, max(1, grid.cells(0.5)) + 1))
    corridor = int(rng.integers(least.corridor, max(least.corridor, grid.cells(2.5)) + 1))
    return _Sizes(wall, corridor, least.door_min, max(least.door_min, grid.cells(2.0)),
                  least.room_depth, least.room_min, max(least.room_min, grid.cells(6.0)))


def _parts(rng: np.random.Generator, total: int, n: int, least: int) -> list[int]:
    """``n`` integers >= ``least`` summing to ``total`` (uniform cuts of the surplus)."""
    cuts = sorted(int(c) for c in rng.integers(0, total - n * least + 1, size=n - 1))
    edges = [0, *cuts, total - n * least]
    return [least + b - a for a, b in zip(edges[:-1], edges[1:], strict=True)]


def _bands(rng: np.random.Generator, grid: Grid, s: _Sizes,
           depth: int) -> tuple[_Sizes, list[tuple[int, int]], list[tuple[int, int]]]:
    """Corridor spans and room band spans across ``v``: as many corridors as wanted and fit,
    rooms on both sides of each; failing that one corridor with rooms on one side; with the
    drawn sizes, or failing that the least ones."""
    wanted = max(1, int(depth * grid.resolution // 15))
    least = _least(grid)
    for sizes in (s, replace(s, wall=least.wall, corridor=least.corridor)):
        for nc in range(wanted, 0, -1):
            for nb in ((nc + 1, nc) if nc == 1 else (nc + 1,)):
                if depth >= _need(sizes, nc, nb):
                    return (sizes, *_place(rng, sizes, depth, nc, nb))
    raise RuntimeError("no office floor fits")  # pragma: no cover - fits() rules it out


def _place(rng: np.random.Generator, s: _Sizes, depth: int, nc: int,
           nb: int) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """Lay ``nc`` corridors and ``nb`` room bands across ``v``, a wall between neighbours."""
    room_total = depth - nc * s.corridor - (nc + nb - 1) * s.wall
    depths = iter(_parts(rng, room_total, nb, s.room_depth))
    corridor_first = nb == nc and bool(rng.integers(2))
    corr: list[tuple[int, int]] = []
    rooms: list[tuple[int, int]] = []
    v = 0
    for k in range(nc + nb):
        if k:
            v += s.wall
        if (k % 2 == 0) == corridor_first:
            corr.append((v, v + s.corridor))
            v += s.corridor
        else:
            d = next(depths)
            rooms.append((v, v + d))
            v += d
    return corr, rooms


def _layers(rng: np.random.Generator, grid: Grid, s: _Sizes, band: tuple[int, int],
            corr: list[tuple[int, int]]) -> tuple[list[_Layer], int | None]:
    """The band's layers and the row where its inner wall starts (``None``: one layer)."""
    v0, v1 = band
    lo = any(c[1] + s.wall == v0 for c in corr)
    hi = any(c[0] - s.wall == v1 for c in corr)
    sides = tuple(n for n, f in (("lo", lo), ("hi", hi)) if f)
    d = v1 - v0
    if d < 2 * s.room_depth + s.wall or d <= grid.cells(8.0) or rng.random() >= 0.7:
        return [_Layer(v0, v1, sides)], None
    split = v0 + _parts(rng, d - s.wall, 2, s.room_depth)[0]
    first = ("lo",) if lo else ()
    second = ("hi",) if hi else ()
    if not (lo or hi):  # pragma: no cover - a band always faces a corridor
        raise RuntimeError("a room band faces no corridor")
    return [_Layer(v0, split, first), _Layer(split + s.wall, v1, second)], split


def _door_span(rng: np.random.Generator, s: _Sizes, a: int, b: int) -> tuple[int, int] | None:
    """A door ``[p, p + w)`` inside ``[a, b)`` keeping a wall cell at both ends."""
    room = b - a - 2
    if room < s.door_min:
        return None
    w = int(rng.integers(s.door_min, min(s.door_max, room) + 1))
    p = int(rng.integers(a + 1, b - 1 - w + 1))
    return p, p + w


class _Floor:
    """The wall mask ``[v, u]`` being drawn, with the room and door records."""

    def __init__(self, length: int, depth: int, s: _Sizes) -> None:
        self.walls = np.zeros((depth, length), dtype=bool)
        self.s = s
        self.doors: list[dict[str, Any]] = []
        self.rooms: list[list[int]] = []

    def door(self, v0: int, u0: int, v1: int, u1: int, along: str) -> None:
        self.walls[v0:v1, u0:u1] = False
        self.doors.append({"box": [v0, u0, v1, u1], "along": along})


def _wall_rows(layer: _Layer, side: str, s: _Sizes) -> tuple[int, int]:
    return (layer.v0 - s.wall, layer.v0) if side == "lo" else (layer.v1, layer.v1 + s.wall)


def _draw_band(rng: np.random.Generator, floor: _Floor, grid: Grid, band: tuple[int, int],
               corr: list[tuple[int, int]], connector: bool) -> list[tuple[int, int, int, int]]:
    """Cross walls, inner wall, doors of one room band; returns the desk candidates (rooms)."""
    s, length = floor.s, floor.walls.shape[1]
    layers, split = _layers(rng, grid, s, band, corr)
    if split is not None:
        floor.walls[split:split + s.wall, :] = True
    n_lo = -(-(length + s.wall) // (s.room_max + s.wall))
    n_hi = max(1, (length + s.wall) // (s.room_min + s.wall))
    n = int(rng.integers(min(n_lo, n_hi), min(n_hi, n_lo + 1) + 1))
    spans, u = [], 0
    for k, w in enumerate(_parts(rng, length - (n - 1) * s.wall, n, s.room_min)):
        spans.append((u, u + w))
        u += w
        if k < n - 1:
            floor.walls[band[0]:band[1], u:u + s.wall] = True
            u += s.wall
    hub = int(rng.integers(len(spans))) if connector else -1
    rooms: list[tuple[int, int, int, int]] = []
    for k, (a, b) in enumerate(spans):
        if k == hub:  # open to both corridors, through the inner wall
            for layer in layers:
                for side in layer.sides:
                    r0, r1 = _wall_rows(layer, side, s)
                    floor.walls[r0:r1, a:b] = False
            if split is not None:
                floor.walls[split:split + s.wall, a:b] = False
            floor.rooms.append([band[0], a, band[1], b])
            continue
        for li, layer in enumerate(layers):
            floor.rooms.append([layer.v0, a, layer.v1, b])
            rooms.append((layer.v0, a, layer.v1, b))
            _room_doors(rng, floor, layer, layers, li, split, a, b)
            if k + 1 < len(spans) and k + 1 != hub and rng.random() < 0.25:
                span = _door_span(rng, s, layer.v0, layer.v1)
                if span is not None:
                    floor.door(span[0], b, span[1], b + s.wall, "row")
    return rooms


def _room_doors(rng: np.random.Generator, floor: _Floor, layer: _Layer, layers: list[_Layer],
                li: int, split: int | None, a: int, b: int) -> None:
    """The doors of room ``[a, b)`` of ``layer``: onto its corridor(s), or into the room in
    front of it; between two corridor-facing layers, through the inner wall (p = 0.3)."""
    s = floor.s
    sides = list(layer.sides)
    if len(sides) == 2 and rng.random() >= 0.3:
        sides = [sides[int(rng.integers(2))]]
    through = split is not None and (not layer.sides or (li == 0 and rng.random() < 0.3))
    for side in sides:
        span = _door_span(rng, s, a, b)
        if span is not None:
            r0, r1 = _wall_rows(layer, side, s)
            floor.door(r0, span[0], r1, span[1], "col")
    if through and split is not None and len(layers) == 2:
        span = _door_span(rng, s, a, b)
        if span is not None:
            floor.door(split, span[0], split + s.wall, span[1], "col")


def _desk(rng: np.random.Generator, grid: Grid, room: tuple[int, int, int, int],
          walls: NDArray[np.bool_]) -> tuple[int, int, int, int] | None:
    """A desk ``(v0, u0, v1, u1)`` at least a passage plus a cell from the room's walls."""
    gap = grid.passage + 1
    v0, u0, v1, u1 = room
    dv = int(rng.integers(grid.cells(0.5), grid.cells(1.0) + 1))
    du = int(rng.integers(grid.cells(0.5), grid.cells(1.5) + 1))
    if v1 - v0 - 2 * gap < dv or u1 - u0 - 2 * gap < du:
        return None
    p = int(rng.integers(v0 + gap, v1 - gap - dv + 1))
    q = int(rng.integers(u0 + gap, u1 - gap - du + 1))
    if walls[max(0, p - gap):p + dv + gap, max(0, q - gap):q + du + gap].any():
        return None
    return p, q, p + dv, q + du


def _turn(box: list[int], along_x: bool) -> list[int]:
    """A ``[v0, u0, v1, u1]`` box as ``[row0, col0, row1, col1]``."""
    v0, u0, v1, u1 = box
    return [v0, u0, v1, u1] if along_x else [u0, v0, u1, v1]


def _door_records(floor: _Floor, grid: Grid, along_x: bool) -> list[dict[str, Any]]:
    out = []
    for d in floor.doors:
        along = d["along"] if along_x else {"row": "col", "col": "row"}[d["along"]]
        r0, c0, r1, c1 = _turn(d["box"], along_x)
        cells = c1 - c0 if along == "col" else r1 - r0
        out.append({"box": [r0, c0, r1, c1], "along": along,
                    "width": round(cells * grid.resolution, 10)})
    return out


def draw(rng: np.random.Generator, grid: Grid) -> Draft:
    """Draw an office floor.

    Notes
    -----
    Drawn in a frame ``(u, v)`` [cells], ``u`` along the corridors (the longer side of the area;
    x when square) and ``v`` across, then turned onto the grid. Across ``v`` the floor is a
    sequence of bands: rooms, corridor, rooms, corridor, ..., rooms (``max(1, depth // 15
    units)`` corridors, as many as fit; with one corridor the rooms may lie on one side only).
    Every corridor runs the whole length and has a wall of ``t`` cells (one cell to 0.5 units)
    on each side that faces rooms.

    - A room band is split along ``u`` into rooms 2.5 to 6 units wide by cross walls; a band
      deeper than 8 units is split along ``v`` into two layers (probability 0.7): in a band
      between two corridors each layer faces its own corridor, in a band at the area's border the
      inner layer opens only into the room in front of it.
    - Every room facing a corridor has a door onto it (onto a random one of the two if it faces
      two, with probability 0.3 onto both); every inner room has a door into the room in front;
      neighbouring rooms are joined by a door with probability 0.25. Door widths are drawn between
      the narrowest door (:meth:`Grid.door`) and 2 units, and each door keeps a wall cell on both
      sides.
    - In every band between two corridors one room is a connector: open to both corridors.
    - A room gets a desk (probability 0.4), at least one passage plus a cell from its walls.
    - The start is in a random corridor, on its centre line, heading random.

    The features list every room and every door as cell boxes ``[row0, col0, row1, col1]`` with
    the direction the door runs along (``"col"``: along x), so doors can be checked in the
    raster.
    """
    length, depth, along_x = _frame(grid)
    s, corr, bands = _bands(rng, grid, _sizes(rng, grid), depth)
    floor = _Floor(length, depth, s)
    for c0, c1 in corr:
        if c0 > 0:
            floor.walls[c0 - s.wall:c0, :] = True
        if c1 < depth:
            floor.walls[c1:c1 + s.wall, :] = True
    candidates: list[tuple[int, int, int, int]] = []
    for band in bands:
        between = sum(c[1] + s.wall == band[0] or c[0] - s.wall == band[1] for c in corr) == 2
        candidates += _draw_band(rng, floor, grid, band, corr, between)
    desks = [d for room in candidates if rng.random() < 0.4
             for d in [_desk(rng, grid, room, floor.walls)] if d is not None]
    c0, c1 = corr[int(rng.integers(len(corr)))]
    u = int(rng.integers(grid.passage, length - grid.passage))
    r0, c0_, _, _ = _turn([(c0 + c1 - 1) // 2, u, 0, 0], along_x)
    obstacles: list[Obstacle] = list(mask_rects(floor.walls if along_x else floor.walls.T,
                                                grid.resolution))
    first_desk = len(obstacles)
    for d in desks:
        r0_, c0d, r1_, c1d = _turn(list(d), along_x)
        obstacles.append(cell_rect(r0_, c0d, r1_, c1d, grid.resolution))
    features = {
        "corridors": len(corr),
        "corridor_width": round(s.corridor * grid.resolution, 10),
        "wall": round(s.wall * grid.resolution, 10),
        "rooms": [_turn(r, along_x) for r in floor.rooms],
        "doors": _door_records(floor, grid, along_x),
        "desks": len(desks),
        "along": "x" if along_x else "y",
    }
    theta = round(float(rng.uniform(-math.pi, math.pi)), 4)
    return Draft(obstacles, (r0, c0_), theta, features,
                 removable=set(range(first_desk, len(obstacles))))


def finish(draft: Draft, kept: list[int]) -> dict[str, Any]:
    """The features with the desks the repair kept (walls are never removed)."""
    return dict(draft.features, desks=len(draft.removable.intersection(kept)))


def summary(f: dict[str, Any]) -> str:
    """One line for the scene's description."""
    widths = [d["width"] for d in f["doors"]]
    return (f"{f['corridors']} corridor(s), {len(f['rooms'])} rooms, {len(widths)} doors "
            f"{min(widths):g}-{max(widths):g} units wide, {f['desks']} desk(s)")

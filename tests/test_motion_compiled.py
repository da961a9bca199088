"""The compiled validity test of a straight move (:meth:`MotionModel.segment_is_valid`)
against the array methods it replaces (``_segment_is_valid_numpy``), move for move."""

from __future__ import annotations

import math

import numpy as np

from hqcnbv.motion import MotionModel
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN


def _map(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    m = np.full(shape, FREE, dtype=np.int8)
    m[rng.random(shape) < rng.uniform(0.0, 0.08)] = UNKNOWN
    for _ in range(int(rng.integers(0, 8))):
        r, c = int(rng.integers(0, shape[0])), int(rng.integers(0, shape[1]))
        m[r:r + int(rng.integers(1, 4)), c:c + int(rng.integers(1, 4))] = OCCUPIED
    return m


def _point(rng: np.random.Generator, w: float, h: float, res: float) -> tuple[float, float]:
    x, y = float(rng.uniform(-0.2, w + 0.2)), float(rng.uniform(-0.2, h + 0.2))
    k = int(rng.integers(0, 4))
    if k == 1:  # a cell centre
        x, y = (math.floor(x / res) + 0.5) * res, (math.floor(y / res) + 0.5) * res
    elif k == 2:  # a grid vertex
        x, y = round(x / res) * res, round(y / res) * res
    return x, y


def test_compiled_segment_validity_equals_the_array_path() -> None:
    rng = np.random.default_rng(13)
    counts = [0, 0]
    for trial in range(120):
        res = float(rng.choice([0.25, 0.1, 0.2]))
        shape = (int(rng.integers(8, 30)), int(rng.integers(8, 30)))
        mm = MotionModel(shape[1] * res, shape[0] * res, res,
                         clearance=float(rng.choice([0.0, 0.1, 0.25, 0.3])))
        m = _map(rng, shape)
        for k in range(25):
            a = _point(rng, mm.width, mm.height, res)
            if k % 5 == 0:
                b = a
            elif k % 5 == 1:  # an axis move, a few cells long
                d = float(rng.integers(1, 5)) * res * float(rng.choice([-1, 1]))
                b = (a[0] + d, a[1]) if rng.random() < 0.5 else (a[0], a[1] + d)
            elif k % 5 == 2:  # a diagonal through grid vertices
                d = float(rng.integers(1, 5)) * res
                b = (a[0] + d, a[1] + d)
            else:
                b = _point(rng, mm.width, mm.height, res)
            want = mm._segment_is_valid_numpy(m, a, b)
            assert mm.segment_is_valid(m, a, b) == want, (trial, k, a, b)
            counts[int(want)] += 1
    assert min(counts) > 200  # both outcomes well exercised

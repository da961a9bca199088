"""Core speed: one observation update on S4, and a 60-view `random` episode on S4.

Targets (exploration-core issue): observation update within 2 ms median; a 60-view episode
within 1 s including the records. References measured in the same run: the vectorised NumPy
traversal (``_visible_numpy``, which the compiled one matches cell for cell) and the NumPy
traversal without the summed-area prefilter (every candidate cell traversed); and, for a
planner's gain (360-degree camera, unknown cells, known occupied ones blocking), the NumPy
path against the compiled one.

Run: ``.venv/bin/python benchmarks/bench_core.py``
"""

from __future__ import annotations

import math
import statistics

import numpy as np

from _timing import median_ms
from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.sensor import Camera, candidate_cells, observe, visible_cells
from hqcnbv.sensor.camera import _unoccluded, _visible_numpy
from hqcnbv.world import OCCUPIED, UNKNOWN, Pose, load_scene, new_map


def main() -> None:
    scene = load_scene("S4")
    cam = Camera()
    ep = explore(scene, make_planner("random"), max_views=60, seed=0, stall_views=None)
    poses = [Pose(v.x, v.y, v.theta) for v in ep.views]

    def update_all() -> None:
        m = new_map(scene.shape)
        for p in poses:
            observe(scene.occupancy, m, p, cam, scene.resolution)

    def reference_all() -> None:
        m = new_map(scene.shape)
        for p in poses:
            rows, cols = candidate_cells(scene.shape, p, cam, scene.resolution)
            ok = _unoccluded(scene.occupancy, p.x / scene.resolution, p.y / scene.resolution,
                             rows, cols)
            m[rows[ok], cols[ok]] = np.where(scene.occupancy[rows[ok], cols[ok]], 100, 0)

    per_view = [
        median_ms(lambda p=p: observe(scene.occupancy, new_map(scene.shape), p, cam,
                                       scene.resolution), 15)
        for p in poses
    ]
    obs_ms = statistics.median(per_view)
    ours = median_ms(update_all, 5) / len(poses)
    ref = median_ms(reference_all, 5) / len(poses)

    def numpy_all() -> None:
        m = new_map(scene.shape)
        for p in poses:
            rows, cols = _visible_numpy(scene.occupancy, p, cam, scene.resolution, None)
            m[rows, cols] = np.where(scene.occupancy[rows, cols], 100, 0)

    vec = median_ms(numpy_all, 5) / len(poses)
    m = new_map(scene.shape)
    for p in poses[:10]:
        observe(scene.occupancy, m, p, cam, scene.resolution)
    blocking, unknown = m == OCCUPIED, m == UNKNOWN
    full = Camera(fov=2 * math.pi)
    gain_poses = poses[10:]
    gain_c = median_ms(lambda: [visible_cells(blocking, p, full, scene.resolution,
                                              among=unknown) for p in gain_poses], 5)
    gain_n = median_ms(lambda: [_visible_numpy(blocking, p, full, scene.resolution, unknown)
                                for p in gain_poses], 5)

    def episode() -> None:
        e = explore(scene, make_planner("random"), max_views=60, seed=1, stall_views=None)
        e.to_dict()

    ep_ms = median_ms(episode, 5)
    print("S4 (160 x 160 cells), poses of a 60-view random episode")
    print(f"  observation update, median over poses : {obs_ms:7.3f} ms   (target 2 ms)")
    print(f"  mean per update, whole episode         : {ours:7.3f} ms")
    print(f"  NumPy traversal, per update            : {vec:7.3f} ms   ratio {vec / ours:5.2f}x")
    print(f"  NumPy, no prefilter, per update        : {ref:7.3f} ms   ratio {ref / ours:5.2f}x")
    print("  planner's gain (360 deg, unknown cells), after 10 views, per pose:")
    n = len(gain_poses)
    print(f"    compiled {gain_c / n:7.3f} ms   NumPy {gain_n / n:7.3f} ms"
          f"   ratio {gain_n / gain_c:5.2f}x")
    print(f"  60-view random episode incl. records   : {ep_ms:7.1f} ms   (target 1000 ms)")


if __name__ == "__main__":
    main()

"""Core speed: one observation update on S4, and a 60-view `random` episode on S4.

Targets (exploration-core issue): observation update within 2 ms median; a 60-view episode
within 1 s including the records. The reference measured in the same run is the exact ray
traversal without the summed-area prefilter (every candidate cell traversed).

Run: ``.venv/bin/python benchmarks/bench_core.py``
"""

from __future__ import annotations

import statistics

import numpy as np

from _timing import median_ms
from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.sensor import Camera, candidate_cells, observe
from hqcnbv.sensor.camera import _unoccluded
from hqcnbv.world import Pose, load_scene, new_map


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

    def episode() -> None:
        e = explore(scene, make_planner("random"), max_views=60, seed=1, stall_views=None)
        e.to_dict()

    ep_ms = median_ms(episode, 5)
    print("S4 (160 x 160 cells), poses of a 60-view random episode")
    print(f"  observation update, median over poses : {obs_ms:7.3f} ms   (target 2 ms)")
    print(f"  mean per update, whole episode         : {ours:7.3f} ms")
    print(f"  reference (no prefilter), per update   : {ref:7.3f} ms   ratio {ref / ours:5.2f}x")
    print(f"  60-view random episode incl. records   : {ep_ms:7.1f} ms   (target 1000 ms)")


if __name__ == "__main__":
    main()

"""Random start poses: per (scene, seed), shared by the arms, reachable, fixed for E1-E6."""

from __future__ import annotations

import math

import numpy as np

from hqcnbv.experiments.runner import execute_task
from hqcnbv.experiments.tasks import build_tasks, default_suite
from hqcnbv.loop.starts import random_start
from hqcnbv.motion.model import MotionModel
from hqcnbv.sensor.ceiling import reachable_from_start
from hqcnbv.world import load_scene


def test_random_starts_are_reachable_seeded_and_spread() -> None:
    scene = load_scene("S3")
    reach = reachable_from_start(scene, MotionModel(scene.width, scene.height,
                                                    scene.resolution, 0.25))
    poses = [random_start(scene, master_seed=2025, seed_index=i) for i in range(20)]
    assert poses[3] == random_start(scene, master_seed=2025, seed_index=3)
    assert poses[3] != random_start(scene, master_seed=2026, seed_index=3)
    res = scene.resolution
    for p in poses:
        assert reach[int(p.y // res), int(p.x // res)]
        assert -math.pi <= p.theta < math.pi
    assert len({(p.x, p.y) for p in poses}) >= 15
    assert np.std([p.theta for p in poses]) > 1.0


def test_paper_experiments_keep_fixed_starts_and_others_share_one_per_seed() -> None:
    tasks = build_tasks(default_suite())
    by_exp: dict[str, list] = {}
    for t in tasks:
        for e, _ in t.memberships:
            by_exp.setdefault(e, []).append(t)
    for e in ("E1", "E2", "E3", "E4", "E5", "E6"):
        assert all("start" not in t.config for t in by_exp[e]), e
    episodes = [t for t in by_exp["H"] if t.config.get("kind") == "episode"]
    assert episodes and all(t.config.get("start") == "random" for t in episodes)


def test_every_arm_of_a_seed_starts_from_the_same_pose() -> None:
    base = {"kind": "episode", "scene": "S2", "resolution": None, "coverage_target": 1.0,
            "max_views": 2, "stall_views": 10, "start": "random",
            "seed": {"entropy": 2025, "spawn_key": [1]}, "seed_index": 1}
    starts = set()
    for planner in ("random", "greedy", "frontier"):
        rec = execute_task(planner, {**base, "planner": planner, "options": {}})
        v = rec["episode"]["views"][0]
        starts.add((v["x"], v["y"], v["theta"]))
    assert len(starts) == 1
    assert starts != {tuple(load_scene("S2").start)}

"""One motion model: the moves the loop executes are the moves the grid graph, the candidates
and the coverage ceiling assume, so no episode sees more than its scene's ceiling."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hqcnbv.experiments.scenes import resolve_scene
from hqcnbv.loop import explore
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners import make_planner
from hqcnbv.planners.hqc.objective.options import ObjectiveOptions
from hqcnbv.planners.hqc.options import HQCOptions
from hqcnbv.sensor.ceiling import ceiling, reachable_from_start
from hqcnbv.world import load_scene
from hqcnbv.world.grid import FREE, OCCUPIED

MAPS = Path(__file__).parent / "data" / "maps"
TB3 = str(MAPS / "tb3_sandbox.yaml")


def _planners() -> dict[str, object]:
    return {
        "random": make_planner("random"),
        "frontier": make_planner("frontier"),
        "greedy": make_planner("greedy"),
        "rhnbv": make_planner("rhnbv"),
        "objective": make_planner("hqc", HQCOptions(
            formulation="objective", objective=ObjectiveOptions(solver="exact"))),
    }


def test_two_cell_gap_is_not_passable_off_the_cell_centres() -> None:
    # two blocks with a two-cell gap (rows 4 and 5) between them: a robot whose disk is one
    # cell wide fits the gap only on the line y = 5 cells, where no cell centre is standable
    m = np.full((10, 12), FREE, dtype=np.int8)
    m[:4, 5:7] = OCCUPIED
    m[6:, 5:7] = OCCUPIED
    mm = MotionModel(3.0, 2.5, 0.25, clearance=0.25)
    a, b = (0.5, 1.25), (2.5, 1.25)
    rows, cols, _ = mm.swept_cells(a, b)
    assert np.all(m[rows, cols] == FREE)  # the sweep alone would pass
    assert not mm.segment_is_valid(m, a, b)


@pytest.mark.slow
@pytest.mark.parametrize("ref", [TB3, str(MAPS / "depot.yaml"), "S3", "gen:maze:0",
                                 "gen:rooms:1", "gen:clutter:0"])
def test_no_episode_leaves_the_ceiling_s_reachable_cells(ref: str) -> None:
    scene = resolve_scene(ref)
    motion = MotionModel(scene.width, scene.height, scene.resolution, 0.25)
    reach = reachable_from_start(scene, motion)
    bound = ceiling(scene).ceiling
    res = scene.resolution
    for name, planner in _planners().items():
        ep = explore(scene, planner, max_views=12, seed=0)  # type: ignore[arg-type]
        for v in ep.views[1:]:
            row, col = int(math.floor(v.y / res)), int(math.floor(v.x / res))
            assert reach[row, col], (name, ref, v.x, v.y)
        assert ep.views[-1].coverage <= bound + 1e-12, (name, ref)


@pytest.mark.slow
def test_tb3_objective_and_greedy_reach_rhnbv_s_coverage_in_its_views() -> None:
    scene = load_scene(TB3)
    bound = ceiling(scene).ceiling
    rh = explore(scene, make_planner("rhnbv"), max_views=80, seed=0, coverage_target=1.0)
    target, views = rh.views[-1].coverage, len(rh.views)
    assert target <= bound + 1e-12
    planners = _planners()
    for name in ("greedy", "objective"):
        ep = explore(scene, planners[name], max_views=views, seed=0,  # type: ignore[arg-type]
                     coverage_target=1.0)
        assert ep.views[-1].coverage >= target - 1e-12, (name, ep.views[-1].coverage, target)
        assert ep.views[-1].coverage <= bound + 1e-12

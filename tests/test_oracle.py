"""Tests of the oracle bound (exact partial set cover from the ground truth)."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
import scipy.sparse as sp

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import strip_timing
from hqcnbv.planners.oracle import (
    LevelBound,
    OracleBound,
    OracleOptions,
    candidate_views,
    counting_bound,
    dominated_rows,
    greedy_cover,
    lagrangian_bound,
    oracle_bound,
    reduce_cover,
)
from hqcnbv.sensor.camera import Camera, visible_cells
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import scene_from_dict

CAM = Camera(fov=2.0 * math.pi / 3.0, range=2.0)
KW = {"spacing": 1.0, "headings": 4, "camera": CAM, "time_limit": 30.0}


@pytest.fixture(scope="module")
def tiny():
    return scene_from_dict({"name": "tiny", "size": [4.0, 4.0], "resolution": 0.25,
                            "start": [0.75, 0.75, 0.0],
                            "obstacles": [{"rect": [1.5, 1.5, 2.5, 2.5]}]})


@pytest.fixture(scope="module")
def cands(tiny):
    return candidate_views(tiny, spacing=1.0, headings=4, camera=CAM)


def _brute_min_views(cands, need_total: int) -> int:
    """Fewest views (start included) by enumerating subsets of all (unpruned) candidates."""
    sets = [int(sum(1 << int(i) for i in cands.cover[j].indices))
            for j in range(cands.cover.shape[0])]
    start = int(sum(1 << int(i) for i in cands.start_cells))
    for k in range(0, 6):
        for combo in itertools.combinations(sets, k):
            u = start
            for s in combo:
                u |= s
            if u.bit_count() >= need_total:
                return 1 + k
    raise AssertionError("brute force found no cover of up to 5 extra views")


def test_candidates(cands, tiny):
    # positions 1..3 x 1..3 units minus the obstacle's centre (2, 2): 8 positions, 4 headings
    assert cands.n_positions == 8
    assert len(cands.poses) == 32
    assert cands.n_free == tiny.n_free == 256 - 16
    assert all(not (p.x == 2.0 and p.y == 2.0) for p in cands.poses)


def test_wedge_split_equals_sensor(cands, tiny):
    """Each candidate's cover is exactly the sensor's visible free cells from that pose."""
    n_cols = tiny.shape[1]
    for j, pose in enumerate(cands.poses):
        r, c = visible_cells(tiny.occupancy, pose, CAM, tiny.resolution)
        free = ~tiny.occupancy[r, c]
        ref = np.sort(r[free] * n_cols + c[free])
        np.testing.assert_array_equal(np.sort(cands.cover[j].indices), ref)


@pytest.mark.parametrize(("level", "expected"), [(0.5, 3), (0.8, 4), (0.9, 5)])
def test_milp_matches_brute_force(tiny, cands, level, expected):
    need = math.ceil(level * tiny.n_free - 1e-9)
    assert _brute_min_views(cands, need) == expected
    lb = oracle_bound(tiny, levels=(level,), **KW).levels[0]
    assert lb.best_views == expected
    assert lb.lower_bound == expected
    assert lb.optimal and lb.status == "optimal"
    assert lb.covered_cells >= need
    assert lb.viewpoints[0] == tuple(tiny.start)
    assert len(lb.viewpoints) == expected


def test_greedy_is_an_upper_bound_and_can_be_worse(tiny):
    b = oracle_bound(tiny, levels=(0.5, 0.8, 0.9, 0.95), **KW)
    for lb in b.levels:
        assert lb.greedy_views >= lb.best_views >= lb.lower_bound
        assert all(v <= lb.best_views for v in lb.lower_bounds.values())
    assert b.level(0.8).greedy_views == 5  # greedy takes one view more than the optimum, 4


def test_pruning_and_merging_keep_the_optimum(tiny):
    full = oracle_bound(tiny, levels=(0.5, 0.8, 0.9), prune=False, merge=False, **KW)
    red = oracle_bound(tiny, levels=(0.5, 0.8, 0.9), **KW)
    assert [x.best_views for x in full.levels] == [x.best_views for x in red.levels] == [3, 4, 5]
    assert red.stats["candidates_after_pruning"] < full.stats["candidates_after_pruning"] == 32
    assert red.stats["elements"] < full.stats["elements"] == red.stats["cells_residual"]


def test_dominated_rows():
    rows = [{0, 1}, {0, 1, 2}, {3}, {3}, set(), {2, 4}]
    m = sp.lil_matrix((len(rows), 5), dtype=bool)
    for i, r in enumerate(rows):
        for c in r:
            m[i, c] = True
    np.testing.assert_array_equal(dominated_rows(m.tocsr()),
                                  [True, False, False, True, True, False])


def test_merging_weights():
    # columns 0 and 2 have the same rows: one element of weight 2; column 3 is empty
    m = sp.csr_matrix(np.array([[1, 1, 1, 0], [1, 0, 1, 0], [0, 1, 0, 0]], dtype=bool))
    red = reduce_cover(m, np.zeros(0, dtype=np.intp), prune=False)
    assert red.mat.shape == (3, 2)
    assert sorted(red.weights.tolist()) == [1, 2]


def test_bounds_on_a_hand_made_cover():
    # 3 disjoint pairs plus a row meeting each pair once: the full cover needs the 3 pairs,
    # greedy takes the 3-cell row first and then still needs the 3 pairs
    m = sp.csr_matrix(np.array([[1, 1, 0, 0, 0, 0], [0, 0, 1, 1, 0, 0], [0, 0, 0, 0, 1, 1],
                                [1, 0, 1, 0, 1, 0]], dtype=bool))
    w = np.ones(6, dtype=np.int64)
    assert counting_bound(m, w, 4) == 2
    assert counting_bound(m, w, 6) == 3
    assert greedy_cover(m, w, 6) == [3, 0, 1, 2]
    assert lagrangian_bound(m, w, 6) <= 3 + 1e-9
    assert greedy_cover(m, w, 7) is None


def test_trivial_and_infeasible_levels():
    # a free pocket enclosed by walls cannot be seen from any candidate
    sc = scene_from_dict({"name": "pocket", "size": [4.0, 4.0], "resolution": 0.25,
                          "start": [0.75, 0.75, 0.0],
                          "obstacles": [{"rect": [2.0, 2.0, 3.5, 2.25]},
                                        {"rect": [2.0, 3.25, 3.5, 3.5]},
                                        {"rect": [2.0, 2.25, 2.25, 3.25]},
                                        {"rect": [3.25, 2.25, 3.5, 3.25]}]})
    b = oracle_bound(sc, levels=(0.05, 1.0), **KW)
    assert b.levels[0].status == "trivial" and b.levels[0].best_views == 1
    assert b.levels[1].status == "infeasible" and b.levels[1].best_views is None


def test_result_record(tiny):
    b = oracle_bound(tiny, levels=(0.8,), **KW)
    d = json.loads(json.dumps(b.to_dict()))
    assert d["uses_ground_truth"] is True and "ground truth" in d["note"]
    again = OracleBound.from_dict(d)
    assert again.to_dict() == d
    assert d["levels"][0]["best_views"] == 4


def test_options_checked(tiny):
    with pytest.raises(ConfigError):
        oracle_bound(tiny, levels=(1.5,))
    with pytest.raises(ConfigError):
        oracle_bound(tiny, headings=0)


def test_start_view_counts_only_free_cells(tiny, cands):
    r, c = visible_cells(tiny.occupancy, Pose(*tiny.start), CAM, tiny.resolution)
    assert cands.start_cells.size == int(np.count_nonzero(~tiny.occupancy[r, c]))


def test_cli_bound_prints_the_table(tmp_path, capsys):
    import argparse

    from hqcnbv.cli import bound

    yaml_path = tmp_path / "tiny.yaml"
    yaml_path.write_text("name: tiny\nsize: [4.0, 4.0]\nresolution: 0.25\n"
                         "start: [0.75, 0.75, 0.0]\nobstacles:\n  - rect: [1.5, 1.5, 2.5, 2.5]\n")
    ap = argparse.ArgumentParser()
    bound.register(ap.add_subparsers())
    args = ap.parse_args(["bound", "--scene", str(yaml_path), "--spacing", "1", "--headings",
                          "4", "--range", "2", "--levels", "0.8", "--json",
                          str(tmp_path / "b.json")])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "ground truth" in out
    assert " 0.800     4     4  yes      5    milp" in out
    assert json.loads((tmp_path / "b.json").read_text())["levels"][0]["best_views"] == 4
    bad = ap.parse_args(["bound", "--scene", str(yaml_path), "--levels", "x"])
    with pytest.raises(ConfigError):
        bad.func(bad)


def test_exact_false_keeps_greedy_and_the_relaxation_bounds(tiny):
    lb = oracle_bound(tiny, levels=(0.8,), exact=False, **KW).levels[0]
    assert lb.status == "skipped" and lb.source == "greedy" and lb.nodes == 0
    assert lb.best_views == lb.greedy_views == 5
    assert "milp" not in lb.lower_bounds and lb.lower_bound <= 4


def test_options_object_equals_keywords_and_round_trips(tiny):
    opts = OracleOptions(levels=(0.8,), **KW)
    by_object = oracle_bound(tiny, options=opts)
    assert strip_timing(by_object.to_dict()) == strip_timing(
        oracle_bound(tiny, levels=(0.8,), **KW).to_dict())
    # a keyword overrides the options object
    assert oracle_bound(tiny, options=opts, exact=False).levels[0].status == "skipped"
    d = json.loads(json.dumps(opts.to_dict()))
    assert OracleOptions.from_dict(d) == opts
    # the record's settings are the options without the levels
    assert OracleOptions.from_dict({**by_object.settings, "levels": [0.8]}) == opts
    # ``camera=None`` means the loop's camera, as it always did
    default_cam = oracle_bound(tiny, levels=(0.8,), spacing=1.0, headings=4, camera=None,
                               exact=False, lagrange_iterations=0)
    assert default_cam.settings["camera"] == Camera().to_dict()


@pytest.mark.parametrize("bad", [{"levels": ()}, {"levels": (0.0,)}, {"spacing": 0.0},
                                 {"headings": 1.5}, {"time_limit": -1.0}, {"node_limit": 0},
                                 {"lagrange_iterations": -1}, {"clearance": -0.1},
                                 {"camera": {"fov": 9.0}}])
def test_options_reject_bad_values(bad):
    with pytest.raises(ConfigError):
        OracleOptions.from_dict(bad)


def test_no_time_limit_is_none_or_infinite():
    assert OracleOptions(time_limit=math.inf).time_limit == math.inf
    assert OracleOptions(time_limit=None).time_limit is None


def test_records_are_built_by_keyword():
    with pytest.raises(TypeError):
        LevelBound(0.5, 10, 1, 1, True, 1, (), 10, "trivial", "start")


def test_sweep_runner_runs_the_bound(tmp_path):
    from hqcnbv.experiments.runner import execute_task

    yaml_path = tmp_path / "tiny.yaml"
    yaml_path.write_text("name: tiny\nsize: [4.0, 4.0]\nresolution: 0.25\n"
                         "start: [0.75, 0.75, 0.0]\nobstacles:\n  - rect: [1.5, 1.5, 2.5, 2.5]\n")
    config = {"kind": "bound", "scene": str(yaml_path), "levels": [0.8],
              "seed": {"entropy": 0, "spawn_key": [0]},
              "options": {"spacing": 1.0, "headings": 4, "camera": CAM.to_dict(),
                          "exact": False}}
    record = execute_task("t", config)
    assert record["status"] == "ok", record["error"]
    assert record["bound"]["levels"][0]["best_views"] == 5
    assert record["bound"]["levels"][0]["status"] == "skipped"
    config["options"] = {**config["options"], "spacing": -1.0}
    assert execute_task("t", config)["status"] == "failed"

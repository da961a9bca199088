"""The planner node on a real ROS 2 graph (no mocks): ``hqcnbv ros`` and ``hqcnbv ros-sim`` as
separate processes inside a loopback-only network namespace.

They need the ``ros2`` extra (rclpy) and a network namespace (``unshare -n`` as root, or
``unshare -rn`` where unprivileged user namespaces are allowed). Without either they skip and
say why, unless ``CI`` is set: then they fail.
"""

from __future__ import annotations

import json
import math
import os
import random
import shlex
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hqcnbv.errors import ConfigError, MapError
from hqcnbv.loop import Episode, explore
from hqcnbv.planners import make_planner
from hqcnbv.ros.convert import planner_map, resample_belief, scene_pose, yaw_to_quaternion
from hqcnbv.ros.params import NodeOptions
from hqcnbv.world import load_scene
from hqcnbv.world.pose import Pose
from hqcnbv.world.rosbag import yaw_of

HQCNBV = [sys.executable, "-m", "hqcnbv.cli.main"]
PROBE = Path(__file__).with_name("ros_probe.py")
LIMIT = 240  # [s] a process still running then has hung: the test fails, it does not wait


def _unavailable() -> str | None:
    try:
        import rclpy  # noqa: F401
    except ImportError as exc:
        return f"rclpy is not installed ({exc}); pip install -e '.[ros2]'"
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return "unshare or ip (util-linux, iproute2) is not on PATH"
    return None


def _unshare() -> list[str] | str:
    """The command that enters a new network namespace, or why there is none."""
    tried = []
    for cmd in (["unshare", "-n"], ["unshare", "-rn"]):
        r = subprocess.run([*cmd, "ip", "link", "set", "lo", "up"], capture_output=True,
                           text=True)
        if r.returncode == 0:
            return cmd
        tried.append(f"{' '.join(cmd)}: {r.stderr.strip()}")
    return "no network namespace (" + "; ".join(tried) + ")"


@pytest.fixture(scope="module")
def netns() -> list[str]:
    why = _unavailable()
    cmd = _unshare() if why is None else why
    if isinstance(cmd, str):
        if os.environ.get("CI"):
            pytest.fail(f"CI is set but the ROS 2 tests cannot run: {cmd}")
        pytest.skip(f"{cmd}; the ROS 2 tests run in CI")
    return cmd


def _graph(netns: list[str], script: str, tmp: Path) -> subprocess.CompletedProcess[str]:
    """Run a bash ``script`` in a fresh loopback-only namespace; its processes share it."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               ROS_DOMAIN_ID=str(random.Random().randrange(1, 100)),
               RMW_IMPLEMENTATION="rmw_fastrtps_cpp", PYTHONUNBUFFERED="1",
               ROS_LOG_DIR=str(tmp / "roslog"), OMP_NUM_THREADS="1",
               OPENBLAS_NUM_THREADS="1")
    full = f"set -u; ip link set lo up; cd {shlex.quote(str(tmp))}; {script}"
    return subprocess.run([*netns, "bash", "-c", full], env=env, capture_output=True,
                          text=True, timeout=LIMIT + 60)


def _cmd(args: list[str]) -> str:
    return " ".join(shlex.quote(a) for a in [*HQCNBV, *args])


CLOSED_LOOP = {
    "greedy": (["--planner", "greedy"], {}),
    "hqc-objective": (["--planner", "hqc", "--formulation", "objective"],
                      {"formulation": "objective"}),
}


@pytest.mark.parametrize("name", list(CLOSED_LOOP))
def test_closed_loop_equals_in_process_explore(netns: list[str], tmp_path: Path,
                                               name: str) -> None:
    flags, options = CLOSED_LOOP[name]
    sim = _cmd(["-v", "ros-sim", "--scene", "S1", "--coverage", "0.9", "--out", "sim"])
    node = _cmd(["-v", "ros", *flags, "--seed", "0", "--coverage", "1.0",
                 "--record", "run.mcap"])
    script = (f"timeout {LIMIT} {sim} > sim.out 2> sim.err & SIM=$!; "
              f"timeout -s INT {LIMIT} {node} > node.out 2> node.err & NODE=$!; "
              "wait $SIM; echo sim=$?; kill -INT $NODE; wait $NODE; echo node=$?")
    r = _graph(netns, script, tmp_path)
    logs = {f: (tmp_path / f).read_text() for f in ("sim.err", "node.err")}
    assert "sim=0" in r.stdout, (r.stdout, r.stderr, logs)
    assert "node=130" in r.stdout, (r.stdout, logs)  # interrupted, as a node ends
    ros = Episode.load(tmp_path / "sim" / "episode.json")
    ref = explore(load_scene("S1"), make_planner(flags[1], options), coverage_target=0.9,
                  seed=0)
    assert ros.final_coverage >= 0.9 and ros.terminated_by == "coverage"
    assert [(v.x, v.y, v.theta) for v in ros.views] == [(v.x, v.y, v.theta) for v in ref.views]
    assert [v.path for v in ros.views] == [v.path for v in ref.views]
    assert [v.coverage for v in ros.views] == [v.coverage for v in ref.views]
    assert ros.planner == ref.planner and ros.seed == 0
    assert (tmp_path / "sim" / "episode.png").is_file()
    assert (tmp_path / "run.mcap").is_file()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".run.mcap")]
    if name == "greedy":
        _check_recording(tmp_path, ref)


def _check_recording(tmp_path: Path, ref: Episode) -> None:
    """The recording holds the node's inputs and outputs, and ``hqcnbv run`` reads its map."""
    from hqcnbv.loop import replay
    from hqcnbv.world.rosbag import read_bag_map

    bag = read_bag_map(tmp_path / "run.mcap", topic="/map")
    final = replay(load_scene("S1"), ref)[-1]
    assert (bag.values == final.map).all()  # the last map message is the robot's final map
    assert bag.count == len(ref.views)
    from hqcnbv.cli.main import main

    assert main(["run", "--scene", str(tmp_path / "run.mcap"), "--topic", "/map", "--planner",
                 "greedy", "--max-views", "2", "--out", str(tmp_path / "readback")]) == 0
    assert json.loads((tmp_path / "readback" / "episode.json").read_text())["n_views"] == 2
    from rosbags.highlevel import AnyReader

    with AnyReader([tmp_path / "run.mcap"]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        goals = sum(1 for c in reader.connections if c.topic == "/goal_pose"
                    for _ in reader.messages(connections=[c]))
    assert topics["/goal_pose"] == "geometry_msgs/msg/PoseStamped"
    assert topics["/hqcnbv_planner/plan"] == "nav_msgs/msg/Path"
    assert topics["/hqcnbv_planner/views"] == "visualization_msgs/msg/MarkerArray"
    assert topics["/hqcnbv_planner/status"] == "std_msgs/msg/String"
    assert topics["/amcl_pose"] == "geometry_msgs/msg/PoseWithCovarianceStamped"
    assert goals >= len(ref.views) - 1


def test_bad_input_control_and_parameters(netns: list[str], tmp_path: Path) -> None:
    node = _cmd(["ros", "--planner", "greedy", "--coverage", "1.0"])
    probe = " ".join(shlex.quote(a) for a in (sys.executable, str(PROBE)))
    script = (f"timeout -s INT {LIMIT} {node} > node.out 2> node.err & NODE=$!; "
              f"timeout {LIMIT} {probe} > probe.out 2> probe.err; echo probe=$?; "
              "kill -INT $NODE; wait $NODE; echo node=$?")
    r = _graph(netns, script, tmp_path)
    err = (tmp_path / "node.err").read_text()
    assert "probe=0" in r.stdout, (r.stdout, (tmp_path / "probe.err").read_text(), err)
    out = json.loads((tmp_path / "probe.out").read_text())
    assert out["first_goal"] and out["goals_after_bad_input"] == 1
    assert out["still_planning"]
    skipped = [line for line in err.splitlines() if "skipped:" in line]
    assert len(skipped) == 5, err
    assert "data: expected" in skipped[0] and "info.resolution: must be positive" in skipped[1]
    assert "position.x: must be a finite number" in skipped[2]
    assert "outside the map" in skipped[3]
    assert "header.frame_id: 'odom' is not the map's frame 'map'" in skipped[4]
    assert not out["bad_options"]["successful"]
    assert "bogus_option" in out["bad_options"]["reason"]
    assert not out["bad_coverage"]["successful"]
    assert "coverage_target" in out["bad_coverage"]["reason"]
    assert out["good_timeout"]["successful"]
    assert out["stop"] and out["goals_while_stopped"] == 0 and out["stopped_status"]
    assert out["start"] and out["goal_after_start"]
    assert out["plan_once"] and out["goal_after_plan_once"]
    assert out["odom_param"]["successful"] and out["goal_from_odom"]
    assert out["timeout_param"]["successful"] and out["goal_after_timeout"]
    assert {"waiting", "planning", "stopped"} <= set(out["status_states"])
    assert out["frontiers"] and all(len(f) == 3 and f[2] >= 0.75 for f in out["frontiers"])
    assert out["goal_in_status"] == out["last_goal"]
    assert "node=130" in r.stdout


def test_bad_flags_are_one_line_errors(capsys: pytest.CaptureFixture[str]) -> None:
    """Refused before the node joins a graph, as one line and exit code 2."""
    from hqcnbv.cli.main import main

    for args, where in ((["--planner", "greedy", "--option", "bogus=1"], "bogus"),
                        (["--planner", "nope"], "nope"),
                        (["--coverage", "0"], "--coverage"),
                        (["--fov", "-1"], "--fov"),
                        (["--planner", "greedy", "--resolution", "0"], "--resolution"),
                        (["--planner", "greedy", "--record", "run.db3"], "--record")):
        assert main(["ros", *args]) == 2, args
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and where in lines[0], (args, lines)


# -- the conversions and parameters, without a graph --------------------------------------


def _grid_msg(values: np.ndarray, resolution: float, origin: tuple[float, float] = (0.0, 0.0),
              frame: str = "map") -> SimpleNamespace:
    """An object with an OccupancyGrid's fields (what rosbags and rclpy both give)."""
    ns = SimpleNamespace
    return ns(header=ns(frame_id=frame, stamp=ns(sec=3, nanosec=5)),
              info=ns(width=values.shape[1], height=values.shape[0],
                      resolution=np.float32(resolution),
                      origin=ns(position=ns(x=origin[0], y=origin[1], z=0.0),
                                orientation=ns(x=0.0, y=0.0, z=0.0, w=1.0))),
              data=values.astype(np.int8).ravel())


# a subnormal heading cannot survive: its half angle is not a float (5e-324 / 2 rounds to 0)
@given(st.floats(min_value=-math.pi, max_value=math.pi, allow_nan=False, allow_subnormal=False))
def test_headings_survive_the_quaternion_exactly(theta: float) -> None:
    z, w = yaw_to_quaternion(theta)
    assert yaw_of(SimpleNamespace(x=0.0, y=0.0, z=z, w=w), "q") == theta
    assert abs(z * z + w * w - 1.0) < 1e-15


def test_a_subnormal_heading_decodes_to_a_neighbour() -> None:
    z, w = yaw_to_quaternion(5e-324)
    assert abs(yaw_of(SimpleNamespace(x=0.0, y=0.0, z=z, w=w), "q")) <= 1e-323


def test_planner_map_reads_and_resamples_by_the_loader_rules() -> None:
    v = np.zeros((10, 20), dtype=np.int8)
    v[0, 0] = 100           # occupied wins a 5 x 5 block
    v[9, 19] = -1           # unknown, else
    v[5, 7] = 30            # between the thresholds: unknown
    v[2, 12] = 20           # below free_thresh: free
    g = planner_map(_grid_msg(v, 0.05, (1.5, -2.0)), resolution=0.25)
    assert g.map.tolist() == [[100, 0, 0, 0], [0, -1, 0, -1]]
    assert (g.resolution, g.origin, g.width, g.height) == (0.25, (1.5, -2.0, 0.0), 1.0, 0.5)
    assert g.stamp_ns == 3_000_000_005 and g.frame_id == "map"
    assert planner_map(_grid_msg(v, 0.25)).map.tolist() == np.where(
        v == 30, -1, np.where(v == 20, 0, v)).tolist()  # the map's own: unchanged cells
    assert resample_belief(np.array([[0, -1], [0, 0]], dtype=np.int8), 1.0, 2.0).tolist() == [
        [-1]]


@pytest.mark.parametrize(("change", "field"), [
    ({"data": np.zeros(199, dtype=np.int8)}, "data"),
    ({"resolution": 0.0}, "info.resolution"),
    ({"resolution": float("nan")}, "info.resolution"),
    ({"data": np.full(200, 101, dtype=np.int16)}, "data"),
])
def test_planner_map_refuses_malformed_messages(change: dict, field: str) -> None:
    msg = _grid_msg(np.zeros((10, 20), dtype=np.int8), 0.25)
    if "data" in change:
        msg.data = change["data"]
    if "resolution" in change:
        msg.info.resolution = change["resolution"]
    with pytest.raises(MapError) as err:
        planner_map(msg, source="/map")
    assert err.value.source == "/map" and err.value.field == field


def test_scene_pose_checks_numbers_and_the_map() -> None:
    g = planner_map(_grid_msg(np.zeros((8, 8), dtype=np.int8), 0.25, (10.0, 20.0)))
    ns = SimpleNamespace
    q = ns(x=0.0, y=0.0, z=0.0, w=1.0)
    assert scene_pose(ns(x=11.0, y=21.5), q, g) == Pose(1.0, 1.5, 0.0)
    for pos, orient, what in ((ns(x=math.nan, y=21.0), q, "position.x"),
                              (ns(x=11.0, y=21.0), ns(x=0.0, y=0.0, z=math.inf, w=1.0),
                               "orientation"),
                              (ns(x=5.0, y=21.0), q, "position")):
        with pytest.raises(MapError) as err:
            scene_pose(pos, orient, g, source="amcl_pose")
        assert err.value.field == what


def test_node_options_check_like_the_cli() -> None:
    assert NodeOptions.from_dict({"planner": "greedy"}).checked().make_planner().name == "greedy"
    for d, field in (({"planner": "greedy", "planner_options": "bogus: 1"}, "bogus"),
                     ({"planner_options": "[1, 2]"}, None),
                     ({"fov": 0.0}, "fov"), ({"range": -1.0}, "range"),
                     ({"coverage_target": 0.0}, "coverage_target"),
                     ({"pose_source": "tf"}, "pose_source"), ({"seed": -1}, "seed"),
                     ({"map_wait": math.nan}, "map_wait"), ({"nope": 1}, "nope")):
        with pytest.raises(ConfigError) as err:
            NodeOptions.from_dict(d, source="parameter").checked()
        assert field is None or field in err.value.one_line(), (d, err.value.one_line())

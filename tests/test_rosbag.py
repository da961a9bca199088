"""Maps from ROS 2 bags: the shipped maps written into .mcap and .db3 bags read back cell for
cell as the map_server path reads them, the -1/0..100 rule, --time, and every bad bag as one
line and exit 2."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rosbags")

from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from hqcnbv.cli.main import main  # noqa: E402
from hqcnbv.errors import MapError  # noqa: E402
from hqcnbv.foundation.io import strip_timing  # noqa: E402
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN, Pose, load_scene  # noqa: E402
from hqcnbv.world.rosbag import is_bag, load_bag_map, read_bag_map  # noqa: E402
from hqcnbv.world.rosmap import read_ros_map  # noqa: E402

MAPS = Path(__file__).parent / "data" / "maps"
STORE = get_typestore(Stores.ROS2_HUMBLE)
GRID = "nav_msgs/msg/OccupancyGrid"
T = STORE.types
S = 1_000_000_000  # ns per s
T0 = 1_700_000_000 * S  # the bags' start [ns since the epoch]


def _grid_msg(values: np.ndarray, resolution: float, origin: Sequence[float]) -> Any:
    """An OccupancyGrid of ``values`` (row 0 at the bottom), as map_server publishes it."""
    h, w = values.shape
    yaw = origin[2]
    pose = T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=float(origin[0]), y=float(origin[1]), z=0.0),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2),
                                                      w=math.cos(yaw / 2)))
    stamp = T["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
    info = T["nav_msgs/msg/MapMetaData"](map_load_time=stamp, resolution=resolution, width=w,
                                         height=h, origin=pose)
    header = T["std_msgs/msg/Header"](stamp=stamp, frame_id="map")
    return T[GRID](header=header, info=info, data=values.reshape(-1).astype(np.int8))


def _bag(folder: Path, messages: list[tuple[str, str, int, Any]], *,
         storage: StoragePlugin = StoragePlugin.MCAP) -> Path:
    """Write ``(topic, type, time [ns], message or raw bytes)`` into a rosbag2 folder."""
    with Writer(folder, version=9, storage_plugin=storage) as writer:
        conns: dict[str, Any] = {}
        for topic, msgtype, stamp, msg in messages:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=STORE)
            raw = msg if isinstance(msg, bytes) else STORE.serialize_cdr(msg, msgtype)
            writer.write(conns[topic], stamp, raw)
    return folder


def _storage_file(folder: Path) -> Path:
    (path,) = [p for p in folder.iterdir() if p.suffix in (".mcap", ".db3")]
    return path


def _map_bag(tmp_path: Path, name: str, storage: StoragePlugin) -> Path:
    rmap = read_ros_map(MAPS / f"{name}.yaml")
    msg = _grid_msg(rmap.states, rmap.resolution, rmap.origin)
    return _bag(tmp_path / f"{name}-{storage.name.lower()}", [("/map", GRID, T0, msg)],
                storage=storage)


def _fails(capsys: pytest.CaptureFixture[str], tmp_path: Path, argv: list[str],
           *needles: str, with_out: bool = True) -> str:
    out = tmp_path / "out"
    code = main([*argv, "--out", str(out)] if with_out else argv)
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("hqcnbv: "), err
    for needle in needles:
        assert needle in lines[0], lines[0]
    assert not out.exists()
    return lines[0]


# ----------------------------------------------------------------- round trip


@pytest.mark.parametrize("storage", [StoragePlugin.MCAP, StoragePlugin.SQLITE3])
@pytest.mark.parametrize("name", ["depot", "tb3_sandbox"])
def test_shipped_maps_round_trip_cell_for_cell(tmp_path: Path, name: str,
                                               storage: StoragePlugin) -> None:
    folder = _map_bag(tmp_path, name, storage)
    rmap = read_ros_map(MAPS / f"{name}.yaml")
    ref = load_scene(MAPS / f"{name}.yaml")
    for path in (folder, _storage_file(folder)):  # a rosbag2 folder, or the file alone
        assert is_bag(path)
        bag = read_bag_map(path)
        assert np.array_equal(bag.states, rmap.states)  # at the map's own 0.05 m
        assert (bag.resolution, bag.origin) == (rmap.resolution, rmap.origin)
        scene = load_scene(path)
        assert np.array_equal(scene.occupancy, ref.occupancy)
        assert (scene.width, scene.height, scene.resolution, scene.start) == (
            ref.width, ref.height, ref.resolution, ref.start)
        assert scene.geometry_hash == ref.geometry_hash


def test_round_trip_at_native_resolution_and_with_a_start(tmp_path: Path) -> None:
    folder = _map_bag(tmp_path, "tb3_sandbox", StoragePlugin.MCAP)
    kw: dict[str, Any] = {"resolution": 0.05, "start": Pose(-1.0, -0.5, 0.3)}
    ref = load_scene(MAPS / "tb3_sandbox.yaml", **kw)
    scene = load_scene(folder, **kw)
    assert np.array_equal(scene.occupancy, ref.occupancy) and scene.start == ref.start


def test_origin_yaw_is_read_from_the_quaternion(tmp_path: Path) -> None:
    values = np.zeros((8, 12), dtype=np.int8)
    msg = _grid_msg(values, 0.5, (1.0, 2.0, 0.7))
    bag = read_bag_map(_bag(tmp_path / "b", [("/map", GRID, T0, msg)]))
    assert bag.origin[:2] == (1.0, 2.0) and bag.origin[2] == pytest.approx(0.7, abs=1e-12)
    assert bag.frame_id == "map" and (bag.index, bag.count) == (1, 1)


def test_values_by_map_server_thresholds(tmp_path: Path) -> None:
    values = np.array([[-1, 0, 24, 25, 26, 64, 65, 66, 100]], dtype=np.int8)
    bag = read_bag_map(_bag(tmp_path / "b", [("/map", GRID, T0, _grid_msg(values, 1.0,
                                                                           (0, 0, 0)))]))
    u, f, o = UNKNOWN, FREE, OCCUPIED
    assert bag.states.tolist() == [[u, f, f, u, u, u, u, o, o]]
    assert bag.values.tolist() == values.tolist()
    bag = read_bag_map(bag.path, occupied_thresh=0.5, free_thresh=0.3)
    assert bag.states.tolist() == [[u, f, f, f, f, o, o, o, o]]


# ----------------------------------------------------------------- --time


def _timeline(tmp_path: Path) -> Path:
    """A chatter message at 0 s (the bag's start), maps at 1, 3 and 6 s, the free cell moving."""
    msgs: list[tuple[str, str, int, Any]] = [
        ("/chatter", "std_msgs/msg/String", T0, T["std_msgs/msg/String"](data="hello"))]
    for k, t in enumerate((1, 3, 6)):
        values = np.full((4, 4), 100, dtype=np.int8)
        values[1, k] = 0
        msgs.append(("/map", GRID, T0 + t * S, _grid_msg(values, 1.0, (0, 0, 0))))
    return _bag(tmp_path / "timeline", msgs, storage=StoragePlugin.SQLITE3)


@pytest.mark.parametrize(("time", "index"), [(None, 3), (1.0, 1), (2.999, 1), (3.0, 2),
                                             (5.5, 2), (6.0, 3), (1e6, 3)])
def test_time_picks_the_last_message_at_or_before(tmp_path: Path, time: float | None,
                                                  index: int) -> None:
    bag = read_bag_map(_timeline(tmp_path), time=time)
    assert (bag.index, bag.count) == (index, 3)
    assert bag.time_s == (1.0, 3.0, 6.0)[index - 1]
    assert np.argwhere(bag.states == FREE).tolist() == [[1, index - 1]]


def test_time_before_the_first_map_message(tmp_path: Path) -> None:
    with pytest.raises(MapError, match=r"time: no /map message at or before 0.5 s .*at 1 s"):
        read_bag_map(_timeline(tmp_path), time=0.5)


def test_cli_time_and_topic_on_run_and_scenes(tmp_path: Path) -> None:
    bag = _timeline(tmp_path)
    png = tmp_path / "t.png"
    assert main(["scenes", "--show", str(bag), "--time", "3", "--out", str(png)]) == 0
    assert png.stat().st_size > 0
    out = tmp_path / "run"
    argv = ["run", "--scene", str(bag), "--topic", "/map", "--time", "3.5", "--resolution",
            "1", "--clearance", "0.2", "--planner", "random", "--max-views", "2", "--out",
            str(out)]
    assert main(argv) == 0
    episode = json.loads((out / "episode.json").read_text())
    assert episode["views"][0]["x"] == 1.5 and episode["views"][0]["y"] == 1.5  # cell (1, 1)


def test_run_on_a_bag_gives_the_episode_of_its_map_file(tmp_path: Path) -> None:
    folder = _map_bag(tmp_path, "depot", StoragePlugin.MCAP)
    records = []
    for k, scene in enumerate((str(_storage_file(folder)), str(MAPS / "depot.yaml"))):
        out = tmp_path / f"o{k}"
        assert main(["run", "--scene", scene, "--planner", "random", "--max-views", "3",
                     "--out", str(out)]) == 0
        records.append(strip_timing(json.loads((out / "episode.json").read_text())))
    assert records[0]["views"] == records[1]["views"]
    assert records[0]["scene"]["hash"] == records[1]["scene"]["hash"]


def test_the_gym_env_accepts_a_bag(tmp_path: Path) -> None:
    pytest.importorskip("gymnasium")
    from hqcnbv.envs import ExplorationGymEnv

    bag = _timeline(tmp_path)
    env = ExplorationGymEnv(str(bag), time=1.0, resolution=1.0, clearance=0.2, max_views=2)
    obs, info = env.reset(seed=0)
    assert obs["map"].shape == (4, 4) and tuple(obs["pose"][:2]) == (0.5, 1.5)


# ----------------------------------------------------------------- bad bags: one line, exit 2


def test_no_such_topic_or_wrong_type(capsys: pytest.CaptureFixture[str],
                                     tmp_path: Path) -> None:
    bag = str(_timeline(tmp_path))
    run = ["run", "--scene", bag, "--planner", "random"]
    _fails(capsys, tmp_path, [*run, "--topic", "/scan"], f"{bag}: topic: no topic /scan",
           "/chatter, /map")
    _fails(capsys, tmp_path, [*run, "--topic", "/chatter"], f"{bag}: topic:",
           "std_msgs/msg/String", GRID)
    _fails(capsys, tmp_path, [*run, "--time", "0.25"], f"{bag}: time:")
    _fails(capsys, tmp_path, [*run, "--time=-1"], "hqcnbv: --time: must be")
    _fails(capsys, tmp_path, ["run", "--scene", "S1", "--topic", "/map"],
           "hqcnbv: --topic: applies only to a ROS 2 bag")
    _fails(capsys, tmp_path, ["scenes", "--time", "2"], "hqcnbv: --time: needs --show",
           with_out=False)


def _short_data() -> Any:
    """A 3 x 3 grid with 7 cells of data."""
    full = _grid_msg(np.zeros((3, 3), np.int8), 0.5, (0, 0, 0))
    return T[GRID](header=full.header, info=full.info, data=np.zeros(7, np.int8))


def _one_map_bag(tmp_path: Path, msg: Any) -> str:
    return str(_storage_file(_bag(tmp_path / "bad", [("/map", GRID, T0, msg)])))


@pytest.mark.parametrize(("make", "needle"), [
    (lambda: b"\x00\x01\x00\x00\xff", "data: malformed nav_msgs/msg/OccupancyGrid message"),
    (lambda: _short_data(), "data: expected 9 values for 3 x 3 cells, got 7"),
    (lambda: _grid_msg(np.array([[0, 101]], np.int8), 0.5, (0, 0, 0)),
     "data: 1 value(s) outside -1..100"),
    (lambda: _grid_msg(np.zeros((2, 2), np.int8), 0.0, (0, 0, 0)), "info.resolution: must"),
    (lambda: _grid_msg(np.zeros((2, 2), np.int8), 0.5, (float("nan"), 0, 0)),
     "info.origin.position.x: must"),
    (lambda: _grid_msg(np.full((4, 4), 100, np.int8), 0.5, (0, 0, 0)), "data: the map has no "
                                                                       "free cell"),
])
def test_malformed_messages(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                            make: Any, needle: str) -> None:
    bag = _one_map_bag(tmp_path, make())
    _fails(capsys, tmp_path, ["run", "--scene", bag, "--planner", "random",
                              "--resolution", "0.5"], f"{bag}: {needle}")


def test_not_a_bag_missing_or_no_rosbags(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    _fails(capsys, tmp_path, ["run", "--scene", str(junk)], f"{junk}: not a readable ROS 2 bag")
    sqlite = tmp_path / "junk.db3"
    sqlite.write_bytes(b"SQLite format 3\x00" + b"\x00" * 84)
    _fails(capsys, tmp_path, ["scenes", "--show", str(sqlite)], f"{sqlite}: not a readable")
    gone = tmp_path / "gone.mcap"
    _fails(capsys, tmp_path, ["run", "--scene", str(gone)], f"{gone}: no such file")
    for name in ("rosbags", "rosbags.highlevel", "rosbags.typesys"):
        monkeypatch.setitem(sys.modules, name, None)
    bag = _one_map_bag(tmp_path, _grid_msg(np.zeros((2, 2), np.int8), 0.5, (0, 0, 0)))
    _fails(capsys, tmp_path, ["run", "--scene", bag], "pip install 'hqcnbv[ros]'")


def test_cells_above_the_limit_are_refused(tmp_path: Path) -> None:
    from hqcnbv.foundation.limits import Limits

    bag = _one_map_bag(tmp_path, _grid_msg(np.zeros((40, 40), np.int8), 0.5, (0, 0, 0)))
    with pytest.raises(MapError, match="max_image_pixels"):
        load_bag_map(bag, limits=Limits(max_image_pixels=1000))

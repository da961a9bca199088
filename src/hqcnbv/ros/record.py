"""Recording a node's messages as one rosbag2 ``.mcap`` file, with the ``rosbags`` writer."""

from __future__ import annotations

import logging
import shutil
import tempfile
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError

__all__ = ["Recorder", "msgtype_name"]

log = logging.getLogger(__name__)


def msgtype_name(cls: Any) -> str:
    """``"pkg/msg/Name"`` of an ``rclpy`` message class."""
    module = cls.__module__.split(".")
    return f"{module[0]}/msg/{cls.__name__}"


class Recorder:
    """Writes messages to ``path`` (a ``.mcap`` file).

    Parameters
    ----------
    path : str or Path
        The file to write; it must not exist.

    Raises
    ------
    ConfigError
        The path exists, its folder does not, or ``rosbags`` is missing.

    Notes
    -----
    The messages are serialised by ``rclpy`` (CDR, as on the wire) and written with the message
    definitions of the ``rosbags`` type store, so that ``hqcnbv run --scene run.mcap --topic /map``
    and the ROS 2 tools read the file. It is written as a rosbag2 folder next to the target and
    the folder's ``.mcap`` is moved into place when the recording closes: an interrupted recording
    leaves no half-written file under the target's name.
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        if self.path.suffix != ".mcap":
            raise ConfigError(f"expected a .mcap file name, got {str(path)!r}",
                              source="--record")
        if self.path.exists():
            raise ConfigError("exists already; choose a new file", source=str(path))
        if not self.path.parent.is_dir():
            raise ConfigError(f"folder {str(self.path.parent)!r} does not exist",
                              source=str(path))
        try:
            from rosbags.rosbag2 import StoragePlugin, Writer
            from rosbags.typesys import Stores, get_typestore
        except ModuleNotFoundError:
            raise ConfigError("recording needs the rosbags package: pip install "
                              "'hqcnbv[ros2]'", source="--record") from None
        # a hidden folder of its own next to the target (the rename stays on one file system)
        self._tmp = Path(tempfile.mkdtemp(dir=self.path.parent, prefix=f".{self.path.name}."))
        self._folder = self._tmp / "bag"
        self._store = get_typestore(Stores.ROS2_KILTED)
        self._writer = Writer(self._folder, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._conns: dict[str, Any] = {}
        self.count = 0

    def add(self, topic: str, cls: Any) -> None:
        """Register ``topic`` with the message class ``cls`` (once per topic)."""
        if topic not in self._conns:
            self._conns[topic] = self._writer.add_connection(topic, msgtype_name(cls),
                                                             typestore=self._store)

    def write(self, topic: str, msg: Any, time_ns: int) -> None:
        """Write ``msg`` on ``topic`` at ``time_ns`` (registering the topic if needed)."""
        from rclpy.serialization import serialize_message

        self.add(topic, type(msg))
        self._writer.write(self._conns[topic], int(time_ns), serialize_message(msg))
        self.count += 1

    def close(self) -> Path | None:
        """Finish the file and move it into place; returns its path (``None``, and no file,
        when nothing was recorded)."""
        self._writer.close()
        try:
            if self.count == 0:
                return None
            files = sorted(self._folder.glob("*.mcap"))
            if len(files) != 1:
                raise ConfigError(f"the recording folder holds {len(files)} .mcap files",
                                  source=str(self._folder))
            files[0].replace(self.path)
        finally:
            shutil.rmtree(self._tmp)
        log.info("recorded %d messages to %s", self.count, self.path)
        return self.path

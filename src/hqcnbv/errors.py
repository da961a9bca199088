"""The package's error hierarchy: every error a user can cause (a bad file, a bad option, an
unknown name) is a :class:`HqcnbvError`, which the CLI turns into one line,
``source: field: message``, and exit code 2.
"""

from __future__ import annotations

__all__ = [
    "HqcnbvError",
    "ConfigError",
    "SceneError",
    "MapError",
    "UnknownNameError",
    "PlanningError",
]


class HqcnbvError(Exception):
    """Base class of every error raised on purpose by hqcnbv.

    Parameters
    ----------
    message : str
        What is wrong.
    source : str, optional
        The file (or other origin) at fault, e.g. ``"scene.yaml"`` or ``"--fov"``.
    field : str, optional
        The field at fault inside ``source``, e.g. ``"obstacles[2].rect"``.
    """

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        self.message = message
        self.source = source
        self.field = field
        super().__init__(self.one_line())

    def one_line(self) -> str:
        """The error as one line: ``source: field: message``."""
        parts = [p for p in (self.source, self.field) if p]
        parts.append(self.message)
        return ": ".join(parts)


class ConfigError(HqcnbvError, ValueError):
    """An option, a configuration value or a file's content is invalid."""


class SceneError(ConfigError):
    """A scene file or scene definition is invalid."""


class MapError(ConfigError):
    """A ROS map (YAML + PGM) is invalid or unreadable."""


class UnknownNameError(ConfigError, KeyError):
    """A name (scene, planner, engine, optimizer, ...) is not registered."""

    def __str__(self) -> str:  # KeyError would quote the message
        return self.one_line()


class PlanningError(HqcnbvError, RuntimeError):
    """A planner could not produce a proposal for reasons it can name."""

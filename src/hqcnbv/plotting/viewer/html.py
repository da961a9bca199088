"""The episode viewer as one self-contained HTML file: the template, its style sheet and script
(package data next to this module) and the payload of :func:`viewer_payload`, inlined; the page
loads nothing from the network.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from hqcnbv.foundation.io import write_text_atomic
from hqcnbv.loop.episode import Episode
from hqcnbv.plotting.viewer.data import FORMAT, viewer_payload
from hqcnbv.world.scene import Scene

__all__ = ["render_viewer", "episode_html", "write_episode_html", "ASSETS", "SCRIPT_PARTS"]

#: The package-data files the page is made of; the script's parts run in this order, in one
#: function scope.
SCRIPT_PARTS: tuple[str, ...] = ("viewer-data.js", "viewer-map.js", "viewer-app.js")
ASSETS: tuple[str, ...] = ("template.html", "viewer.css", *SCRIPT_PARTS)
_SLOTS = {"style": "/*@STYLE@*/", "script": "/*@SCRIPT@*/", "data": "@DATA@",
          "title": "@TITLE@"}
_SLOT_RE = re.compile("|".join(re.escape(v) for v in _SLOTS.values()))


def _asset(name: str) -> str:
    return (resources.files("hqcnbv.plotting.viewer") / name).read_text(encoding="utf-8")


def _escape_html(text: str) -> str:
    return (text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;"))


def _script_json(payload: Mapping[str, Any]) -> str:
    """JSON safe inside ``<script type="application/json">``: no ``<`` can close the element."""
    text = json.dumps(payload, allow_nan=False, separators=(",", ":"))
    return text.replace("<", "\\u003c").replace("\u2028", "\\u2028").replace("\u2029",
                                                                              "\\u2029")


def render_viewer(payload: Mapping[str, Any]) -> str:
    """The page's HTML text for a :func:`viewer_payload` ``payload``.

    Raises
    ------
    ValueError
        The payload is not of this viewer's format, or holds a non-finite number.

    Notes
    -----
    The viewer is hand-written JavaScript drawing on a ``<canvas>`` (the map) and in SVG (the
    coverage curve): a charting library inlined instead would spend the page's budget (5 MB and
    2 s for S4 with 60 views) on itself; ``plotly.min.js`` of plotly 7.2.0 alone is 4,815,814
    bytes.
    """
    if payload.get("format") != FORMAT:
        raise ValueError(f"payload format must be {FORMAT!r}, got {payload.get('format')!r}")
    script = "\n".join(_asset(name) for name in SCRIPT_PARTS)
    if "</script" in script.lower():
        raise ValueError("the viewer's script must not contain '</script'")
    values = {
        _SLOTS["title"]: _escape_html(str(payload.get("title", ""))),
        _SLOTS["data"]: _script_json(payload),
        _SLOTS["style"]: _asset("viewer.css"),
        _SLOTS["script"]: script,
    }
    # One pass: text put into a slot is never searched for slots again.
    return _SLOT_RE.sub(lambda m: values[m.group(0)], _asset("template.html"))


def episode_html(scene: Scene, episode: Episode, *, title: str | None = None) -> str:
    """The viewer page of ``episode`` on ``scene`` (see :func:`viewer_payload`)."""
    return render_viewer(viewer_payload(scene, episode, title=title))


def write_episode_html(scene: Scene, episode: Episode, path: str | Path, *,
                       title: str | None = None) -> Path:
    """Write the viewer page of ``episode`` to ``path`` atomically; returns ``path``.

    Parameters
    ----------
    scene : Scene
        The scene the episode was recorded on (checked by its geometry hash).
    episode : Episode
        The record.
    path : str or Path
        The ``.html`` file to write.
    title : str, optional
        The page's title (default: scene, planner and seed).
    """
    path = Path(path)
    write_text_atomic(path, episode_html(scene, episode, title=title))
    return path

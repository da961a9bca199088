"""The episode viewer in the browser: one self-contained HTML file per episode
(:func:`viewer_payload` computes what the page shows, :func:`render_viewer` puts it into the
page, :func:`write_episode_html` does both).
"""

from __future__ import annotations

from hqcnbv.plotting.viewer.codec import decode_runs, encode_runs
from hqcnbv.plotting.viewer.data import (
    FORMAT,
    HIGHLIGHT_KEYS,
    MAP_CODES,
    CellHistory,
    cell_history,
    viewer_payload,
)
from hqcnbv.plotting.viewer.html import episode_html, render_viewer, write_episode_html

__all__ = [
    "FORMAT",
    "HIGHLIGHT_KEYS",
    "MAP_CODES",
    "CellHistory",
    "cell_history",
    "decode_runs",
    "encode_runs",
    "episode_html",
    "render_viewer",
    "viewer_payload",
    "write_episode_html",
]

"""The episode viewer in the browser: one self-contained HTML file per episode.

:func:`viewer_payload` computes what the page shows (the replayed map history, the views, the
summary); :func:`render_viewer` puts it into the page (``template.html``, ``viewer.css`` and
the script's three parts ``viewer-*.js``, package data of this subpackage);
:func:`write_episode_html` does both.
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

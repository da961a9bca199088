"""The episode viewer: the grid codec, the replayed cell history, the page's text, the CLI, and
the page itself in headless Chromium (screenshot, slider, hover, click, play, no network).

The browser tests drive Chromium over the DevTools protocol on a pipe
(``--remote-debugging-pipe``: no port, no extra package). They skip when no Chromium is on PATH,
unless ``CI`` is set: then they fail. Run ``python tests/test_viewer.py PAGE.html`` to print a
page's size and load times.
"""

from __future__ import annotations

import base64
import dataclasses
import io
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

from hqcnbv.cli.main import main
from hqcnbv.errors import ConfigError
from hqcnbv.loop import Episode, explore, replay
from hqcnbv.planners import make_planner
from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.plotting.viewer import (
    FORMAT,
    cell_history,
    decode_runs,
    encode_runs,
    render_viewer,
    viewer_payload,
    write_episode_html,
)
from hqcnbv.sensor.camera import Camera
from hqcnbv.world import load_scene
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")
#: The view the browser test moves the slider to.
VIEW_N = 5
#: Diagnostics in the shape of the hqc planner's (energy, chosen code, its probability), with
#: text that must stay text.
HQC_LIKE = {
    "engine": "statevector",
    "final_energy": -3.25,
    "ground_energy": -4.5,
    "bitstring": "0110011101",
    "probability": 0.2179,
    "decoded": {"direction_name": "W", "target": [1.0, 2.0, 3.0]},
    "cost_trace": [math.cos(i / 5) - i / 30 for i in range(60)],
    "note": "</script><b>not markup</b>",
}


class Scripted:
    """Greedy, except that its second proposal (view 3) is inside an obstacle, so the loop's
    fallback moves it, with hqc-like diagnostics."""

    name = "scripted-greedy"

    def __init__(self, blocked: Pose):
        self.inner = make_planner("greedy")
        self.options = {"inner": "greedy", "blocked": list(blocked)}
        self.blocked = blocked
        self.n = 0

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self.inner.reset(context, rng)
        self.n = 0

    def plan(self, obs: Observation) -> Proposal:
        self.n += 1
        proposal = self.inner.plan(obs)
        if self.n == 2:
            return Proposal(self.blocked, diagnostics=HQC_LIKE)
        return proposal


@pytest.fixture(scope="module")
def s2_episode() -> tuple[Any, Episode]:
    scene = load_scene("S2")
    x0, y0, x1, y1 = scene.obstacles[0].to_dict()["rect"]
    blocked = Pose((x0 + x1) / 2, (y0 + y1) / 2, 1.0)
    ep = explore(scene, Scripted(blocked), max_views=9, seed=0, stall_views=None)
    assert ep.views[2].fallback and ep.views[2].planned == tuple(blocked)
    return scene, ep


# ---- codec ---------------------------------------------------------------------------------

def test_encode_runs_known_bytes() -> None:
    # (0, 300) -> varints 0x00 | 0xAC 0x02 ; (5, 1) -> 0x05 0x01.
    text = encode_runs(np.array([0] * 300 + [5]))
    assert base64.b64decode(text) == bytes([0x00, 0xAC, 0x02, 0x05, 0x01])
    assert encode_runs(np.zeros(0, dtype=np.int64)) == ""


@given(st.lists(st.integers(0, 2**40), max_size=200), st.integers(1, 50))
def test_runs_round_trip(values: list[int], repeat: int) -> None:
    arr = np.repeat(np.asarray(values, dtype=np.int64), repeat)
    assert np.array_equal(decode_runs(encode_runs(arr), arr.size), arr)


def test_decode_runs_rejects_bad_input() -> None:
    text = encode_runs(np.array([1, 1, 2]))
    with pytest.raises(ConfigError, match="expected 4"):
        decode_runs(text, 4)
    with pytest.raises(ConfigError, match="truncated"):
        decode_runs(base64.b64encode(bytes([0x01, 0x83])).decode(), 1)
    with pytest.raises(ConfigError, match="base64"):
        decode_runs("**", 1)
    with pytest.raises(ConfigError, match="non-negative"):
        encode_runs(np.array([0, -1]))


# ---- payload -------------------------------------------------------------------------------

def test_cell_history_is_the_replay(s2_episode: tuple[Any, Episode]) -> None:
    scene, ep = s2_episode
    hist = cell_history(scene, ep)
    worlds = replay(scene, ep)
    for k, world in enumerate(worlds, start=1):
        known = (hist.known_at > 0) & (hist.known_at <= k)
        observed = (hist.observed_at > 0) & (hist.observed_at <= k)
        assert np.array_equal(known, world.map != UNKNOWN)
        assert np.array_equal(observed, world.observed)
        assert hist.coverage[k - 1] == pytest.approx(ep.views[k - 1].coverage, abs=1e-12)
        # What the page rebuilds: known cells carry the final code (values never change).
        code = np.where(world.map == OCCUPIED, 2, 1)
        assert np.array_equal(hist.final[known], code[known])
    assert int(hist.observed_at.max()) == len(ep.views)


def test_payload_round_trips_and_names_the_views(s2_episode: tuple[Any, Episode]) -> None:
    scene, ep = s2_episode
    p = viewer_payload(scene, ep)
    assert p["format"] == FORMAT and p["warnings"] == []
    n = scene.shape[0] * scene.shape[1]
    hist = cell_history(scene, ep)
    assert np.array_equal(decode_runs(p["grids"]["known_at"], n), hist.known_at.ravel())
    assert np.array_equal(decode_runs(p["grids"]["truth"], n), scene.occupancy.ravel())
    assert [v["coverage"] for v in p["views"]] == [v.coverage for v in ep.views]
    assert p["views"][2]["fallback"] and p["views"][2]["planned"] == list(ep.views[2].planned)
    assert p["views"][2]["diagnostics"]["bitstring"] == "0110011101"
    json.dumps(p, allow_nan=False)


def test_payload_warns_when_the_replay_differs(s2_episode: tuple[Any, Episode]) -> None:
    scene, ep = s2_episode
    p = viewer_payload(scene, ep, camera=Camera(fov=1.0, range=3.0))
    assert len(p["warnings"]) == 1 and "replayed map differs" in p["warnings"][0]


def test_payload_refuses_another_scene(s2_episode: tuple[Any, Episode]) -> None:
    _, ep = s2_episode
    with pytest.raises(ConfigError, match="recorded on scene 'S2'"):
        viewer_payload(load_scene("S1"), ep)


def test_page_is_self_contained(s2_episode: tuple[Any, Episode]) -> None:
    scene, ep = s2_episode
    page = render_viewer(viewer_payload(scene, ep, title="a <title> & more"))
    assert page.startswith("<!DOCTYPE html>")
    # Nothing to fetch: no src/href attributes, no url(), no import, no fetch; the one URL is
    # the SVG namespace name. The CSP forbids any load besides.
    assert not re.search(r"\s(src|href)\s*=\s*[\"']|[\"'](src|href)[\"']", page, re.I)
    assert not re.search(r"url\(|@import|fetch\(|XMLHttpRequest|import\(", page)
    assert set(re.findall(r"https?://[^\s\"'<>]+", page)) == {"http://www.w3.org/2000/svg"}
    assert "default-src 'none'" in page
    # The diagnostics' "</script>" stays inside the JSON; the title is escaped.
    assert page.lower().count("</script") == 2
    assert "<title>a &lt;title&gt; &amp; more</title>" in page
    data = re.search(r'<script type="application/json" id="episode-data">(.*?)</script>',
                     page, re.S)
    assert data is not None
    assert json.loads(data.group(1))["views"][2]["diagnostics"]["note"] == HQC_LIKE["note"]
    with pytest.raises(ValueError, match="format"):
        render_viewer({"format": "other"})


# ---- command line --------------------------------------------------------------------------

def test_cli_view_and_errors(s2_episode: tuple[Any, Episode], tmp_path: Path,
                             capsys: pytest.CaptureFixture[str]) -> None:
    _, ep = s2_episode
    ep.save(tmp_path / "episode.json")
    assert main(["view", str(tmp_path)]) == 0
    assert (tmp_path / "episode.html").stat().st_size > 0
    assert main(["view", str(tmp_path / "episode.json"), "--out", str(tmp_path / "v.html"),
                 "--title", "T"]) == 0
    assert "<title>T</title>" in (tmp_path / "v.html").read_text(encoding="utf-8")
    capsys.readouterr()
    bad = tmp_path / "bad.json"
    cases = [
        ([str(tmp_path / "missing.json")], "missing.json: no such file"),
        ([str(tmp_path), "--scene", "S1"], "scene: the episode was recorded on scene 'S2'"),
        ([str(tmp_path), "--out", str(tmp_path / "no" / "x.html")], "--out: no such folder"),
    ]
    for argv, message in cases:
        assert main(["view", *argv]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err
    for text, message in [("{", "malformed JSON"), ("[]", "expected a JSON object"),
                          ('{"scene": {}}', "not an episode record (no 'planner')")]:
        bad.write_text(text, encoding="utf-8")
        assert main(["view", str(bad)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err
    renamed = dataclasses.replace(ep, scene={**ep.scene, "name": "my-scene"})
    renamed.save(bad)
    assert main(["view", str(bad)]) == 2
    assert "is not built in; give the scene YAML" in capsys.readouterr().err
    assert main(["view", str(bad), "--scene", "s2"]) == 0


def test_cli_view_with_start_and_run_html(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main(["run", "--scene", "S2", "--planner", "random", "--max-views", "3",
                 "--start=2,16,0.5", "--out", str(out), "--html"]) == 0
    page = (out / "episode.html").read_text(encoding="utf-8")
    assert '"n_views":3' in page and '"format":"' + FORMAT + '"' in page
    # The episode's own start pose is used: the scene's hash matches without --start.
    assert main(["view", str(out / "episode.json"), "--out", str(tmp_path / "x.html")]) == 0


# ---- the page in Chromium ------------------------------------------------------------------

def find_chromium() -> str | None:
    """The Chromium executable: ``$HQCNBV_CHROMIUM``, else the first of :data:`BROWSERS`."""
    env = os.environ.get("HQCNBV_CHROMIUM")
    if env:
        return env
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


class Chromium:
    """Headless Chromium driven over the DevTools protocol on a pipe (fds 3 and 4 of the
    browser; messages are JSON texts ended by a NUL byte)."""

    def __init__(self, exe: str, *, width: int = 1280, height: int = 900):
        self.profile = tempfile.mkdtemp(prefix="hqcnbv-chromium-")
        cmd_r, self._cmd_w = os.pipe()
        self._res_r, res_w = os.pipe()
        flags = ["--headless", "--disable-gpu", "--remote-debugging-pipe",
                 f"--user-data-dir={self.profile}", "--no-first-run",
                 "--no-default-browser-check", "--disable-extensions",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--disable-dev-shm-usage", "--mute-audio",
                 "--hide-scrollbars", f"--window-size={width},{height}", "about:blank"]
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            flags.insert(0, "--no-sandbox")  # Chromium refuses to run as root otherwise

        def pipe_fds() -> None:  # in the child: our pipe ends become its fds 3 and 4
            import fcntl

            hi_r = fcntl.fcntl(cmd_r, fcntl.F_DUPFD_CLOEXEC, 10)
            hi_w = fcntl.fcntl(res_w, fcntl.F_DUPFD_CLOEXEC, 10)
            os.dup2(hi_r, 3)
            os.dup2(hi_w, 4)

        self.proc = subprocess.Popen([exe, *flags], preexec_fn=pipe_fds, close_fds=False,
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
        os.close(cmd_r)
        os.close(res_w)
        self._id = 0
        self._replies: dict[int, dict[str, Any]] = {}
        self.events: list[dict[str, Any]] = []
        self._cv = threading.Condition()
        self._closed = False
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        buf = b""
        while chunk := os.read(self._res_r, 1 << 16):
            buf += chunk
            *messages, buf = buf.split(b"\0")
            with self._cv:
                for raw in messages:
                    msg = json.loads(raw)
                    if "id" in msg:
                        self._replies[msg["id"]] = msg
                    else:
                        self.events.append(msg)
                self._cv.notify_all()
        with self._cv:
            self._closed = True
            self._cv.notify_all()

    def _wait(self, ready: Any, what: str, timeout: float) -> Any:
        end = time.monotonic() + timeout
        with self._cv:
            while (found := ready()) is None:
                left = end - time.monotonic()
                if left <= 0 or self._closed:
                    raise TimeoutError(f"chromium: no {what} within {timeout} s")
                self._cv.wait(left)
            return found

    def send(self, method: str, params: dict[str, Any] | None = None, *,
             session: str | None = None, timeout: float = 30.0) -> dict[str, Any]:
        """Send one command; its result (raises on a protocol error)."""
        self._id += 1
        mid = self._id
        msg: dict[str, Any] = {"id": mid, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._cmd_w, json.dumps(msg).encode() + b"\0")
        reply = self._wait(lambda: self._replies.pop(mid, None), method, timeout)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return dict(reply["result"])

    def event(self, method: str, *, session: str | None = None,
              timeout: float = 30.0) -> dict[str, Any]:
        """Wait for (and consume) the first event ``method``."""
        def first() -> dict[str, Any] | None:
            for i, e in enumerate(self.events):
                if e["method"] == method and session in (None, e.get("sessionId")):
                    return self.events.pop(i)
            return None
        return dict(self._wait(first, method, timeout))

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout=5.0)
        except (OSError, RuntimeError, TimeoutError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._cmd_w)
        shutil.rmtree(self.profile, ignore_errors=True)


class Page:
    """One tab of a :class:`Chromium`, with the page, network and runtime events on."""

    def __init__(self, browser: Chromium):
        self.b = browser
        target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.sid = browser.send("Target.attachToTarget",
                                {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Network", "Runtime"):
            self.send(f"{domain}.enable")

    def send(self, method: str, params: dict[str, Any] | None = None) -> dict[str, Any]:
        return self.b.send(method, params, session=self.sid)

    def open(self, url: str) -> float:
        """Navigate and wait until the viewer is ready; the wall time it took [s]."""
        t0 = time.perf_counter()
        self.send("Page.navigate", {"url": url})
        self.b.event("Page.loadEventFired", session=self.sid)
        end = time.monotonic() + 30.0
        while not self.js("!!(window.hqcnbvViewer && (hqcnbvViewer.ready || hqcnbvViewer.error))"):
            if time.monotonic() > end:
                raise TimeoutError("the viewer did not get ready")
            time.sleep(0.02)
        return time.perf_counter() - t0

    def js(self, expression: str) -> Any:
        res = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True})
        if "exceptionDetails" in res:
            raise RuntimeError(f"{expression}: {res['exceptionDetails']}")
        return res["result"].get("value")

    def screenshot(self) -> Image.Image:
        data = self.send("Page.captureScreenshot", {"format": "png"})["data"]
        return Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB")

    def mouse(self, kind: str, x: float, y: float, **extra: Any) -> None:
        self.send("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, **extra})

    def click(self, x: float, y: float) -> None:
        self.mouse("mouseMoved", x, y)
        self.mouse("mousePressed", x, y, button="left", clickCount=1)
        self.mouse("mouseReleased", x, y, button="left", clickCount=1)

    def click_element(self, selector: str) -> None:
        box = self.js(f"(() => {{ const r = document.querySelector({selector!r})"
                      ".getBoundingClientRect(); return [r.left + r.width / 2, "
                      "r.top + r.height / 2]; })()")
        self.click(*box)

    def key(self, key: str, code: int) -> None:
        for kind in ("rawKeyDown", "keyUp"):
            self.send("Input.dispatchKeyEvent", {"type": kind, "key": key, "code": key,
                                                 "windowsVirtualKeyCode": code})

    def text(self, selector: str) -> str:
        return str(self.js(f"document.querySelector({selector!r}).textContent"))

    def errors(self) -> list[str]:
        out = [json.dumps(e["params"])[:400] for e in self.b.events
               if e.get("sessionId") == self.sid and (
                   e["method"] == "Runtime.exceptionThrown" or (
                       e["method"] == "Runtime.consoleAPICalled"
                       and e["params"].get("type") in ("error", "assert")))]
        return out

    def requests(self) -> list[str]:
        return [e["params"]["request"]["url"] for e in self.b.events
                if e.get("sessionId") == self.sid and e["method"] == "Network.requestWillBeSent"]


@pytest.fixture(scope="module")
def browser() -> Iterator[Chromium]:
    exe = find_chromium()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("CI is set but no Chromium was found (tried $HQCNBV_CHROMIUM and "
                        f"{', '.join(BROWSERS)}); .ci/run installs the 'chromium' package")
        pytest.skip("no Chromium on PATH (apt-get install chromium, or set $HQCNBV_CHROMIUM); "
                    "the browser tests run in CI")
    b = Chromium(exe)
    try:
        yield b
    finally:
        b.close()


@pytest.fixture(scope="module")
def page_file(s2_episode: tuple[Any, Episode], tmp_path_factory: pytest.TempPathFactory
              ) -> Path:
    scene, ep = s2_episode
    return write_episode_html(scene, ep, tmp_path_factory.mktemp("viewer") / "episode.html")


def _colour_count(img: Image.Image, rgb: tuple[int, int, int], tol: int = 6) -> int:
    a = np.asarray(img, dtype=np.int16)
    return int(np.count_nonzero(np.all(np.abs(a - np.asarray(rgb)) <= tol, axis=-1)))


def _kinds(img: Image.Image) -> dict[str, int]:
    """Pixels of the map's kinds: unknown grey, observed green (under a blue wedge or not),
    obstacle red."""
    r, g, b = np.moveaxis(np.asarray(img, dtype=np.int16), -1, 0)
    grey = (np.abs(r - 200) <= 6) & (np.abs(g - 200) <= 6) & (np.abs(b - 200) <= 6)
    return {"grey": int(grey.sum()),
            "green": int(((g > r + 25) & (g > b + 10)).sum()),
            "red": int(((r > g + 50) & (r > b + 40)).sum())}


def _map_crop(page: Page, shot: Image.Image) -> Image.Image:
    r = page.js("(() => { const r = document.getElementById('map').getBoundingClientRect();"
                " return [r.left, r.top, r.right, r.bottom]; })()")
    return shot.crop(tuple(int(round(v)) for v in r))


def test_page_in_chromium(browser: Chromium, page_file: Path,
                          s2_episode: tuple[Any, Episode]) -> None:
    _, ep = s2_episode
    page = Page(browser)
    page.open(page_file.as_uri())
    assert page.js("hqcnbvViewer.error") is None
    assert page.js("hqcnbvViewer.n") == len(ep.views) and page.js("hqcnbvViewer.view") == 1
    # Not blank: the map shows unknown, observed and newly observed cells and an obstacle.
    first = _map_crop(page, page.screenshot())
    assert first.width > 300 and first.height > 300
    assert len(np.unique(np.asarray(first).reshape(-1, 3), axis=0)) > 20
    counts = _kinds(first)
    assert counts["grey"] > 5000 and counts["green"] > 2000 and counts["red"] > 20, counts

    # Move the slider to view N with the keyboard, as a user would.
    page.click_element("#slider")
    page.key("Home", 36)
    assert page.js("hqcnbvViewer.view") == 1
    for _ in range(VIEW_N - 1):
        page.key("ArrowRight", 39)
    assert page.js("document.getElementById('slider').value") == str(VIEW_N)
    assert page.text("#view-number") == str(VIEW_N)
    want = ep.views[VIEW_N - 1].coverage
    cov = page.js("document.getElementById('coverage').dataset.coverage")
    assert float(cov) == want
    assert page.text("#coverage").startswith(f"{100 * want:.2f} %")
    # The coverage the page counts from its decoded cells is the recorded one.
    cells = page.js("document.getElementById('coverage').dataset.cellCoverage")
    assert float(cells) == pytest.approx(want, abs=1e-12)
    assert page.js("document.getElementById('curve-marker').dataset.view") == str(VIEW_N)
    later = _map_crop(page, page.screenshot())
    assert _kinds(later)["green"] > counts["green"] and _kinds(later)["grey"] < counts["grey"]

    # Hover view 3 (the fallback): its diagnostics show, the hqc keys highlighted.
    p = page.js("hqcnbvViewer.screenOf(3)")
    page.mouse("mouseMoved", p["x"], p["y"])
    assert page.js("document.getElementById('tooltip').hidden") is False
    tip = page.text("#tooltip")
    assert tip.startswith("view 3: coverage") and "fallback" in tip and "0110011101" in tip
    hl = page.js("[...document.querySelectorAll('#tooltip tr.hl th')].map(e => e.textContent)")
    assert {"final_energy", "bitstring", "probability"} <= set(hl)
    # Click it: view 3 is selected; its planned pose is drawn where the fallback left it.
    page.click(p["x"], p["y"])
    assert page.js("hqcnbvViewer.view") == 3
    assert page.text("#fallback").startswith("yes: planned")
    hl = page.js("[...document.querySelectorAll('#diag tr.hl th')].map(e => e.textContent)")
    assert hl == ["final_energy", "ground_energy", "bitstring", "probability"]  # their order
    assert page.js("document.querySelector('#diag b')") is None  # "<b>" stayed text
    q = page.js("hqcnbvViewer.screenOf(3, true)")
    shot = page.screenshot()
    near = shot.crop((int(q["x"]) - 8, int(q["y"]) - 8, int(q["x"]) + 8, int(q["y"]) + 8))
    assert _colour_count(near, (255, 127, 14), tol=30) > 5  # the orange planned marker

    # The wheel zooms about the pointer, dragging pans, a double click fits the area again.
    c = page.js("hqcnbvViewer.screenOf(1)")
    page.mouse("mouseWheel", p["x"], p["y"], deltaX=0, deltaY=-400)
    zoomed = page.js("hqcnbvViewer.screenOf(1)")
    assert math.dist((zoomed["x"], zoomed["y"]), (p["x"], p["y"])) > 1.5 * math.dist(
        (c["x"], c["y"]), (p["x"], p["y"]))
    page.mouse("mousePressed", p["x"], p["y"], button="left", clickCount=1)
    page.mouse("mouseMoved", p["x"] + 40, p["y"] + 30, button="left", buttons=1)
    page.mouse("mouseReleased", p["x"] + 40, p["y"] + 30, button="left", clickCount=1)
    panned = page.js("hqcnbvViewer.screenOf(1)")
    assert (panned["x"] - zoomed["x"], panned["y"] - zoomed["y"]) == pytest.approx((40, 30))
    assert page.js("hqcnbvViewer.view") == 3  # a drag selects nothing
    page.mouse("mousePressed", p["x"], p["y"], button="left", clickCount=2)
    page.mouse("mouseReleased", p["x"], p["y"], button="left", clickCount=2)
    assert page.js("hqcnbvViewer.screenOf(1)") == pytest.approx(c)

    # Play advances the views; pause stops.
    page.click_element("#play")
    end = time.monotonic() + 20.0
    while page.js("hqcnbvViewer.view") == 3 and time.monotonic() < end:
        time.sleep(0.05)
    page.click_element("#play")
    assert page.js("hqcnbvViewer.view") > 3 and page.text("#play") == "play"

    assert page.errors() == []
    assert all(u.startswith(("file:", "data:", "about:")) for u in page.requests()), \
        page.requests()


def test_page_opens_at_the_view_of_its_url(browser: Chromium, page_file: Path,
                                           s2_episode: tuple[Any, Episode]) -> None:
    _, ep = s2_episode
    page = Page(browser)
    page.open(page_file.as_uri() + f"#view={len(ep.views)}")
    assert page.js("hqcnbvViewer.view") == len(ep.views)
    assert float(page.js("document.getElementById('coverage').dataset.coverage")) == \
        ep.final_coverage
    page.open(page_file.as_uri() + "?view=999")  # a query works too; clamped to the last view
    assert page.js("hqcnbvViewer.view") == len(ep.views)
    assert page.errors() == []


def test_page_of_a_single_view(browser: Chromium, tmp_path: Path) -> None:
    scene = load_scene("S1")
    ep = explore(scene, make_planner("random"), max_views=1, seed=0)
    path = write_episode_html(scene, ep, tmp_path / "one.html")
    page = Page(browser)
    page.open(path.as_uri())
    assert page.js("hqcnbvViewer.error") is None and page.js("hqcnbvViewer.n") == 1
    page.key("ArrowRight", 39)
    assert page.js("hqcnbvViewer.view") == 1
    assert float(page.js("document.getElementById('coverage').dataset.coverage")) == \
        ep.views[0].coverage
    assert page.text("#diag").startswith("none: view 1 is the start observation")
    assert page.errors() == []


def _load_times(exe: str, url: str, repeat: int) -> tuple[list[float], list[float]]:
    ready, wall = [], []
    for _ in range(repeat):
        b = Chromium(exe)
        try:
            page = Page(b)
            wall.append(page.open(url))
            ready.append(float(page.js("hqcnbvViewer.readyMs")))
        finally:
            b.close()
    return ready, wall


def measure(path: Path, repeat: int = 5) -> dict[str, Any]:
    """Size and load times of a viewer page, each load in a fresh browser.

    ``ready_ms`` is the page's own time from navigation start to its first drawn view;
    ``wall_s`` the driver's time from navigate to ready. The same is measured for a page that
    only reports ready (``reference``), and the ratios: absolute times depend on the machine's
    load.
    """
    exe = find_chromium()
    if exe is None:
        raise SystemExit("no Chromium found")
    with tempfile.TemporaryDirectory() as tmp:
        ref = Path(tmp) / "ref.html"
        ref.write_text("<!DOCTYPE html><title>ref</title><script>window.hqcnbvViewer = "
                       "{ready: true, readyMs: performance.now()};</script>", encoding="utf-8")
        ref_ready, ref_wall = _load_times(exe, ref.as_uri(), repeat)
    ready, wall = _load_times(exe, path.resolve().as_uri(), repeat)
    med = float(np.median(ready)), float(np.median(wall))
    ref_med = float(np.median(ref_ready)), float(np.median(ref_wall))
    return {"file": str(path), "bytes": path.stat().st_size, "loads": repeat,
            "ready_ms": {"median": med[0], "max": max(ready)},
            "wall_s": {"median": med[1], "max": max(wall)},
            "reference": {"ready_ms": ref_med[0], "wall_s": ref_med[1]},
            "ratio_to_reference": {"ready": med[0] / ref_med[0], "wall": med[1] / ref_med[1]}}


if __name__ == "__main__":
    sys.stdout.write(json.dumps(measure(Path(sys.argv[1]),
                                        int(sys.argv[2]) if len(sys.argv) > 2 else 5),
                                indent=1) + "\n")

"""Plotting: artists returned, Fig. 5 elements present, replayed cells, PNG and GIF saved."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib.collections import PathCollection
from matplotlib.image import AxesImage
from matplotlib.patches import Rectangle, Wedge
from PIL import Image

from hqcnbv.errors import ConfigError
from hqcnbv.loop import explore, replay
from hqcnbv.planners import make_planner
from hqcnbv.plotting import plot_episode, plot_scene, plot_strip, save_figure, save_gif
from hqcnbv.sensor.camera import Camera
from hqcnbv.world import load_scene

MAPS = Path(__file__).parent / "data" / "maps"
RED = (214 / 255, 39 / 255, 40 / 255)


@pytest.fixture(scope="module")
def s2_run():  # type: ignore[no-untyped-def]
    scene = load_scene("S2")
    ep = explore(scene, make_planner("random"), max_views=5, seed=1, stall_views=None,
                 camera=Camera(fov=math.pi / 2, range=6.0))
    return scene, ep


def test_plot_scene_draws_red_obstacles_border_and_start(tmp_path: Path) -> None:
    scene = load_scene("S1")
    artists = plot_scene(scene)
    rects = [a for a in artists if isinstance(a, Rectangle)]
    red = [r for r in rects if r.get_facecolor()[:3] == pytest.approx(RED)]
    assert len(red) == len(scene.obstacles) == 8
    assert any(not r.get_fill() and r.get_width() == 20.0 for r in rects)  # the border
    fig = artists[0].figure
    out = save_figure(fig, tmp_path / "s1.png")
    with Image.open(out) as im:
        assert im.format == "PNG" and im.size[0] > 100
    assert not list(tmp_path.glob(".*"))  # no temporary file left behind


def test_plot_scene_real_map_shows_occupied_cells() -> None:
    scene = load_scene(MAPS / "tb3_sandbox.yaml", resolution=0.25)
    artists = plot_scene(scene)
    (img,) = [a for a in artists if isinstance(a, AxesImage)]
    rgba = np.asarray(img.get_array())
    assert rgba.shape[:2] == scene.shape
    painted = rgba[..., 3] > 0
    assert np.array_equal(painted, scene.occupancy)
    # The view is cropped to the arena (free cells), far smaller than the 19.25 m image.
    ax = img.axes
    assert ax.get_xlim()[1] - ax.get_xlim()[0] < 10.0


def test_plot_episode_wedges_dots_path_and_title(s2_run) -> None:  # type: ignore[no-untyped-def]
    scene, ep = s2_run
    for upto in (1, 3, len(ep.views)):
        artists = plot_episode(scene, ep, upto=upto)
        wedges = [a for a in artists if isinstance(a, Wedge)]
        assert len(wedges) == upto
        last = wedges[-1]
        v = ep.views[upto - 1]
        assert last.r == 6.0 and last.center == (v.x, v.y)
        assert last.theta2 - last.theta1 == pytest.approx(90.0)
        (dots,) = [a for a in artists if isinstance(a, PathCollection)]
        world = replay(scene, dataclasses.replace(ep, views=ep.views[:upto]))[-1]
        assert len(dots.get_offsets()) == int(np.count_nonzero(world.observed))
        assert world.coverage == pytest.approx(v.coverage)
        title = artists[-1].get_text()
        assert f"view {upto}/{len(ep.views)}" in title and f"{100 * v.coverage:.1f} %" in title


def test_plot_episode_path_line_follows_views(s2_run) -> None:  # type: ignore[no-untyped-def]
    scene, ep = s2_run
    artists = plot_episode(scene, ep)
    lines = [a for a in artists if a.__class__.__name__ == "Line2D"]
    xs = [x for v in ep.views for x, _ in v.path]
    assert any(list(line.get_xdata()) == xs for line in lines)


def test_plot_episode_rejects_other_scene_and_bad_upto(s2_run) -> None:  # type: ignore[no-untyped-def]
    scene, ep = s2_run
    with pytest.raises(ConfigError) as exc:
        plot_episode(load_scene("S1"), ep)
    assert exc.value.field == "scene"
    for bad in (0, len(ep.views) + 1):
        with pytest.raises(ConfigError) as exc:
            plot_episode(scene, ep, upto=bad)
        assert exc.value.field == "upto"


def test_plot_strip_and_gif(s2_run, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    scene, ep = s2_run
    fig = plot_strip(scene, ep, [1, 3, 5])
    axes = fig.get_axes()
    assert len(axes) == 3
    assert [len([p for p in ax.patches if isinstance(p, Wedge)]) for ax in axes] == [1, 3, 5]
    save_figure(fig, tmp_path / "strip.png")
    with Image.open(tmp_path / "strip.png") as im:
        assert im.size[0] > 2 * im.size[1]
    gif = save_gif(scene, ep, tmp_path / "ep.gif", fps=4)
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == len(ep.views)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ep.gif", "strip.png"]


def test_plot_on_given_axes() -> None:
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.add_subplot()
    artists = plot_scene(load_scene("S3"), ax=ax)
    assert all(a.axes is ax for a in artists if hasattr(a, "axes") and a.axes is not None)
    assert len(ax.patches) >= 10

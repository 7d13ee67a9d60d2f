"""Real-browser tests of the viewer: headless Chromium (:mod:`tripod.viz.browser`) draws the
viser scene of a log replay (``tripod view --log``), the picture follows the time slider, and
the exported self-contained page draws the mechanism from disk.

With ``TRIPOD_VIEWER_SHOTS=DIR`` the screenshots are also copied to DIR (``make viewer-shots``
writes the pictures of ``docs/viewer.md`` into ``docs/figures``).

Skipped without Chromium (``apt-get install chromium``) or viser; the tests that start Chromium
are marked ``browser`` (deselect with ``-m 'not browser'``). Each screenshot takes ~6 s
(empty viser page) to ~15 s (the tripod: SwiftShader compiles the shaders) on 2 busy cores.

Thresholds were measured at 900x700 px with the camera below, inside ``ROBOT_BOX`` (which keeps
clear of viser's "Software WebGL rendering detected" notice, top left, and of its control panel,
top right, whose status icon changes from one capture to the next):

* an empty viser page (same camera, no tripod): fraction of non-background pixels 0.000,
  std 0.14 levels;
* the tripod at [0, 0, 0.98] m: fraction 0.21, std 67; at [0.1, 0.05, 1.05] m: 0.23, std 66;
  the two differ on 0.19 of the box's pixels;
* the page of ``as_html()`` via file://: fraction 0.21, std 62.

The limits (fraction > 0.05, std > 10, difference > 0.03) sit far from both sides.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from tripod.viz.browser import BrowserPage, find_chromium, image_stats, images_differ, load_rgb

#: Robot region, fractions (x0, y0, x1, y1) of the picture; the tripod spans about
#: x 0.39..0.59, y 0.25..0.72 with the viewer's initial camera (tripod.viz.viewer.CAMERA_*).
ROBOT_BOX = (0.35, 0.22, 0.62, 0.78)
MIN_FRACTION = 0.05  # empty page 0.000, tripod 0.21
MIN_STD = 10.0  # empty page 0.14, tripod 62..67
MIN_CHANGE = 0.03  # pose [0, 0, 0.98] m vs [0.1, 0.05, 1.05] m: 0.19


def _keep(shot: Path, name: str) -> None:
    folder = os.environ.get("TRIPOD_VIEWER_SHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        shutil.copyfile(shot, Path(folder) / name)


@pytest.fixture(scope="module")
def chromium() -> str:
    exe = find_chromium()
    if exe is None:
        pytest.skip("no Chromium: apt-get install chromium")
    return exe


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    """A replay of two logs of the packaging move at 10 ms: the compensating controller (full
    model, opaque) and the PD law (ghost), travelled paths drawn with the error x100."""
    pytest.importorskip("viser", reason="the browser viewer needs the optional package viser")
    from tripod import benchmarking as bm  # noqa: PLC0415
    from tripod.sim import Plant, run_episode  # noqa: PLC0415
    from tripod.trajectories import PackagingParabola  # noqa: PLC0415
    from tripod.viz.replay import LogReplay  # noqa: PLC0415 -- needs viser

    folder = tmp_path_factory.mktemp("logs")
    logs = [run_episode(Plant(), bm.make_controller(name, control_dt=0.01),
                        PackagingParabola.from_params(), control_dt=0.01
                        ).save(folder / name, controller_label=name)
            for name in ("compensating-full", "pd")]
    r = LogReplay(logs, port=0, error_scale=100.0)
    yield r
    r.close()


@pytest.fixture(scope="module")
def page(chromium):
    """One headless Chromium tab for the module (its start-up is paid once)."""
    with BrowserPage(chromium=chromium) as p:
        yield p


@pytest.fixture(scope="module")
def shot_start(page, replay, tmp_path_factory):
    """The live page with the slider at t = 0."""
    replay.slider.value = 0.0
    page.open(replay.viewer.url)
    shot = page.capture(tmp_path_factory.mktemp("browser") / "t0.png", box=ROBOT_BOX,
                        min_fraction=MIN_FRACTION)
    return shot


def test_image_stats_and_difference_on_synthetic_pictures(tmp_path):
    """No browser: a white picture with a grey square in the box is found non-blank there only."""
    from matplotlib.image import imsave  # noqa: PLC0415

    img = np.full((100, 200, 3), 255, dtype=np.uint8)
    img[40:60, 90:110] = 128
    imsave(tmp_path / "a.png", img)
    imsave(tmp_path / "b.png", np.full_like(img, 255))
    np.testing.assert_array_equal(load_rgb(tmp_path / "a.png"), img)
    inside = image_stats(tmp_path / "a.png", box=(0.4, 0.3, 0.6, 0.7))
    assert inside["background"] == (255, 255, 255)
    assert inside["fraction"] == pytest.approx(400 / (40 * 40))
    assert image_stats(tmp_path / "a.png", box=(0.0, 0.0, 0.3, 0.3))["fraction"] == 0.0
    assert images_differ(tmp_path / "a.png", tmp_path / "b.png") == pytest.approx(400 / 20000)
    assert images_differ(tmp_path / "b.png", tmp_path / "b.png") == 0.0
    assert images_differ(img, tmp_path / "b.png") == pytest.approx(400 / 20000)  # an array


@pytest.mark.browser
def test_live_page_draws_the_tripod(shot_start):
    """The WebGL canvas of the live page is not blank where the tripod stands."""
    st = image_stats(shot_start, box=ROBOT_BOX)
    assert (st["width"], st["height"]) == (900, 700)
    assert st["background"] == (255, 255, 255)  # viser's light theme
    assert st["fraction"] > MIN_FRACTION, st
    assert st["std"] > MIN_STD, st


@pytest.mark.browser
def test_time_slider_moves_the_mechanism(page, replay, shot_start, tmp_path):
    """Moving the time slider to the middle of the move changes the drawn mechanism (the same
    tab: the change reaches the browser over viser's websocket)."""
    replay.slider.value = round(replay.duration / 2, 2)
    assert replay.t == pytest.approx(replay.duration / 2, abs=replay.dt)
    start = load_rgb(shot_start)
    shot_mid = page.capture(tmp_path / "mid.png", box=ROBOT_BOX, min_fraction=MIN_FRACTION,
                            ready=lambda img: images_differ(img, start) > 0.01)
    _keep(shot_mid, "viewer_replay_middle.png")
    assert image_stats(shot_mid, box=ROBOT_BOX)["fraction"] > MIN_FRACTION
    change = images_differ(shot_start, shot_mid, box=ROBOT_BOX)
    assert change > MIN_CHANGE, change


@pytest.mark.browser
def test_exported_html_renders_from_disk(page, replay, tmp_path):
    """The page of ``export_html`` (no server needed) draws the tripod when opened via
    file:// (it plays on its own timeline: not a still picture)."""
    exported = replay.export_html(tmp_path / "replay.html", fps=10)
    page.open(exported.as_uri())
    shot = page.capture(tmp_path / "html.png", box=ROBOT_BOX, min_fraction=MIN_FRACTION,
                        stable=False)
    _keep(shot, "viewer_export.png")
    st = image_stats(shot, box=ROBOT_BOX)
    assert st["fraction"] > MIN_FRACTION, st
    assert st["std"] > MIN_STD, st

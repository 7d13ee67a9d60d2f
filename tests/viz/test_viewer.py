"""Tests of :mod:`tripod.viz.viewer` (``tripod view`` at a pose); skipped without viser. The
pictures are checked in headless Chromium by ``test_browser.py``, the log replay by
``test_replay.py``."""

from __future__ import annotations

import urllib.request

import numpy as np
import pytest

pytest.importorskip("viser", reason="the browser viewer needs the optional package viser")

from tripod.viz.viewer import TripodViewer, default_point  # noqa: E402


def test_viewer_serves_the_mechanism_at_a_pose():
    """The server answers on its port with viser's client page, and displaying a pose places
    the node's sphere at M."""
    viewer = TripodViewer(port=0)  # viser picks a free port
    try:
        p_M = default_point(viewer.robot)
        viewer.show_point(p_M)
        page = urllib.request.urlopen(viewer.url, timeout=10).read()
        assert b"<html" in page.lower()
        vm, vd = viewer.viz.visual_model, viewer.viz.visual_data
        node = next(k for k, g in enumerate(vm.geometryObjects) if g.name.startswith("node"))
        np.testing.assert_allclose(vd.oMg[node].translation, p_M, atol=1e-12)
        frame = viewer.viz.frames[f"tripod/visual/{vm.geometryObjects[node].name}"]
        np.testing.assert_allclose(frame.position, p_M, atol=1e-6)
    finally:
        viewer.close()

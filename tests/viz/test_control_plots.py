"""Tests of :mod:`tripod.viz.control_plots`: the closed-loop figures are written and show the runs.

A figure test cannot read the curves back, so these check what can fail: the PNG exists with
the stated size, it is not blank, and it depends on the data (two runs give two pictures).
"""

from __future__ import annotations

import numpy as np
from matplotlib.image import imread

from tripod.viz.control_plots import control_demo, plot_comparison, plot_episode


def _ink(path) -> float:
    """Fraction of pixels that are not (near) white."""
    img = imread(path)[..., :3]
    return float(np.mean(img.min(axis=2) < 0.9))


def test_episode_figure_is_drawn_from_the_log(tmp_path, packaging_logs):
    """8 x 8 in at 110 dpi; some ink; the compensating and the open-loop runs differ."""
    a = plot_episode(packaging_logs["comp_full"], tmp_path / "a.png")
    b = plot_episode(packaging_logs["feedforward"], tmp_path / "b.png")
    img_a, img_b = imread(a), imread(b)
    assert img_a.shape[:2] == (880, 880)
    assert 0.01 < _ink(a) < 0.5
    assert img_a.shape == img_b.shape and np.abs(img_a - img_b).max() > 0.1


def test_comparison_figure_has_one_line_per_run(tmp_path, packaging_logs):
    """Adding a run adds ink (its line and legend entry)."""
    one = plot_comparison({"full": packaging_logs["comp_full"]}, tmp_path / "one.png")
    two = plot_comparison({"full": packaging_logs["comp_full"],
                           "no hold": packaging_logs["comp_full_no_hold"]}, tmp_path / "two.png")
    assert _ink(two) > _ink(one) > 0.005


def test_control_demo_writes_each_controller_and_the_comparison(tmp_path):
    """One controller: its figure, the comparison, and its benchmark row (nominal, n = 1)."""
    paths, rows = control_demo(tmp_path, ["pd"])
    assert [p.name for p in paths] == ["control_pd.png", "control_comparison.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)
    (row,) = rows
    assert (row["controller"], row["condition"], row["episodes"]) == ("pd", "nominal", 1)
    assert row["rms_mm"] > 0.1  # the PD baseline lags by millimetres (docs/tracking.md)

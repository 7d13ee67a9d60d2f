"""The paper's figures (:mod:`tripod.viz.figures`): the PNG files."""

from __future__ import annotations

from tripod.viz import figures


def test_make_figures_writes_pngs(tmp_path):
    """make_figures writes the six PNG files into a new directory and returns their paths."""
    out = tmp_path / "new" / "figs"
    paths = figures.make_figures(out)
    assert [p.name for p in paths] == list(figures.FIGURES)
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(data) > 10_000


def test_make_time_optimal_figures_writes_pngs(tmp_path):
    """make_time_optimal_figures writes the phase plane and the forces/voltages figures (reduced
    model, to keep the test short; the CLI draws the full model's)."""
    out = tmp_path / "to"
    paths = figures.make_time_optimal_figures(out, model="reduced", margin=0.9)
    assert [p.name for p in paths] == list(figures.TIME_OPTIMAL_FIGURES)
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(data) > 10_000

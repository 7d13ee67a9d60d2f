"""Hypothesis strategies of tripod states inside the v1 workspace, shared by the tests."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

__all__ = ["workspace_point", "unit", "points", "rates", "accels"]


def workspace_point(draw_x: float, draw_y: float, draw_z: float) -> np.ndarray:
    """Map three numbers in [0, 1] to a point of a box that lies inside the v1 workspace.

    The box x in [-0.15, 0.25], y in [-0.05, 0.20], z in [0.85, 1.04] m contains the packaging
    move; ``test_kinematics.test_sampling_box_inside_workspace`` checks its corners and centre.
    """
    return np.array([-0.15 + 0.40 * draw_x, -0.05 + 0.25 * draw_y, 0.85 + 0.19 * draw_z])


unit = st.floats(0.0, 1.0, allow_nan=False)
points = st.builds(workspace_point, unit, unit, unit)
rates = st.builds(lambda a, b, c: np.array([a, b, c]), *[st.floats(-0.3, 0.3)] * 3)
accels = st.builds(lambda a, b, c: np.array([a, b, c]), *[st.floats(-2.0, 2.0)] * 3)

"""One instance of each of the ten motion classes of ``docs/conventions.md`` section 4."""

from __future__ import annotations

import numpy as np

from tripod.parameters import Parameters
from tripod.trajectories import (
    GripperReorientation,
    HorizontalPlaneCurve,
    Line,
    PackagingParabola,
    SpatialCurve,
    Trajectory,
    VerticalPlaneCurve,
)

__all__ = ["motions"]


def motions(params: Parameters | None = None) -> dict[str, Trajectory]:
    """One instance of each of the ten motion classes (``docs/conventions.md`` section 4), inside
    the workspace and the LA36 ratings (checked by ``tests/test_benchmarking.py``)."""
    p = params if params is not None else Parameters()
    start = (p.x0, p.y0, p.z0)
    return {
        "packaging": PackagingParabola.from_params(p),
        "point_to_point": Line.point_to_point(start=start, end=(-0.05, 0.0, 1.0), duration=2.0),
        "vertical_line": Line.vertical(start=(0.0, 0.05, 0.90), dz=0.15, duration=2.0),
        "inclined_line": Line.inclined(start=(-0.05, 0.0, 1.05), length=0.15, elevation=0.5,
                                      azimuth=0.7, duration=2.0),
        "vertical_plane_curve": VerticalPlaneCurve(z_of=[0.95, 0.2, -1.0], h_start=-0.1,
                                                   h_end=0.1, origin=(0.0, 0.05), duration=2.0),
        "horizontal_line": Line.horizontal(start=(-0.1, 0.05, 0.95), distance=0.2, duration=2.0),
        "horizontal_inclined_line": Line.horizontal_inclined(start=(-0.05, -0.05, 1.0),
                                                           length=0.15, heading=0.8,
                                                           duration=2.0),
        "horizontal_plane_curve": HorizontalPlaneCurve(
            y_of=np.polynomial.Polynomial([0.05, 0.1, -2.0]), x_start=-0.1, x_end=0.1, z=0.95,
            duration=2.0),
        "spatial_curve": SpatialCurve.through_waypoints(
            [start, (0.10, 0.05, 0.95), (0.15, -0.02, 1.00), (0.05, -0.05, 1.05),
             (-0.05, 0.0, 0.95)], duration=6.0, degree=5),
        "gripper_reorientation": GripperReorientation(point=(0.0347, 0.0696, 0.95),
                                                      gripper_start=(0.0, 0.0, 0.0),
                                                      gripper_end=(0.4, -0.3, 0.8),
                                                      duration=1.5),
    }



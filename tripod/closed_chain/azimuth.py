"""The azimuth coupling row: theta = atan2(p . b, p . r) of a point and its derivatives.

One ``<coupling type="azimuth">`` constrains a revolute joint to the azimuth of a point about a
world axis (for the tripod, f10: gamma = atan(x_M / z_M)). :func:`azimuth_derivatives` is the one
implementation of that row's value, gradient and drift; :mod:`tripod.closed_chain.rows` uses it.
"""

from __future__ import annotations

import math

import numpy as np

from tripod.exceptions import SingularPoseError

__all__ = ["azimuth", "azimuth_derivatives", "AZIMUTH_MIN_RADIUS"]

#: The point must be farther than this from the axis line through the origin (m).
AZIMUTH_MIN_RADIUS = 1e-9


def azimuth(p: np.ndarray, binormal: np.ndarray, reference: np.ndarray,
            name: str = "coupling") -> float:
    """The azimuth theta = atan2(p . b, p . r) of a point, rad (the value of
    :func:`azimuth_derivatives` without its derivatives, for residuals in a hot loop).

    Raises:
        SingularPoseError: the point lies on the axis line through the origin.
    """
    s, c = float(p @ binormal), float(p @ reference)
    if s * s + c * c < AZIMUTH_MIN_RADIUS**2:
        azimuth_derivatives(p, None, None, binormal, reference, name)  # raises the error
    return math.atan2(s, c)


def azimuth_derivatives(p: np.ndarray, dp: np.ndarray | None, ddp0: np.ndarray | None,
                        binormal: np.ndarray, reference: np.ndarray, name: str = "coupling"):
    """The azimuth theta = atan2(p . b, p . r) of a point and its derivatives (one coupling row).

    Args:
        p: World position of the point (3,), m.
        dp: Its velocity (3,), m/s, or ``None``.
        ddp0: Its classical acceleration at zero joint acceleration (3,), m/s^2, or ``None``.
        binormal: b = a x r (3,), unit.
        reference: r (3,), unit.
        name: Coupling name for the error message.

    Returns:
        ``(theta, dtheta_dp, ddtheta0)``: the angle (rad), its gradient with respect to p (3,),
        rad/m, and, when ``dp`` and ``ddp0`` are given, the second time derivative of theta at
        zero joint acceleration (rad/s^2; else ``nan``).

    Raises:
        SingularPoseError: the point lies on the axis line through the origin.
    """
    s, c = float(p @ binormal), float(p @ reference)
    rho2 = s * s + c * c
    if rho2 < AZIMUTH_MIN_RADIUS**2:
        raise SingularPoseError(
            f"coupling {name!r}: the point is on the axis line through the world origin "
            f"(distance {math.sqrt(rho2):.3g} m); its azimuth is undefined",
            measure=math.sqrt(rho2), threshold=AZIMUTH_MIN_RADIUS)
    dtheta_dp = (c * binormal - s * reference) / rho2
    ddtheta0 = math.nan
    if dp is not None and ddp0 is not None:
        ds, dc = float(dp @ binormal), float(dp @ reference)
        num = c * ds - s * dc
        ddtheta0 = ((c * float(ddp0 @ binormal) - s * float(ddp0 @ reference)) / rho2
                    - 2.0 * num * (s * ds + c * dc) / rho2**2)
    return math.atan2(s, c), dtheta_dp, ddtheta0

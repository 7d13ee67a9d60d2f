"""The plant's true parameters under a benchmark condition: payload mass and rod friction.

The controllers assume the nominal parameters; a plant of another condition differs from them by
the payload m_w (whose central inertia scales with its mass) and a factor on the rods' viscous
friction xi (``docs/conventions.md`` section 6).
"""

from __future__ import annotations

import math

from tripod.exceptions import ParameterError
from tripod.parameters import Parameters

__all__ = ["plant_parameters"]


def plant_parameters(base: Parameters, *, payload_mass: float | None = None,
                     friction_scale: float = 1.0) -> Parameters:
    """The plant's true parameters: ``base`` with a payload mass and a friction scale.

    The payload's central inertia scales with its mass (same body, other density):
    I_w = base.I_w m_w / base.m_w (unchanged when base.m_w = 0).

    Raises:
        ParameterError: a negative payload or friction scale, or a non-finite value.
    """
    over: dict[str, float] = {}
    if payload_mass is not None:
        m = float(payload_mass)
        if not math.isfinite(m) or m < 0.0:
            raise ParameterError(f"payload_mass must be a finite mass >= 0 kg, got {payload_mass!r}")
        over["m_w"] = m
        if base.m_w > 0.0:
            over["I_w"] = base.I_w * m / base.m_w
    fs = float(friction_scale)
    if not math.isfinite(fs) or fs < 0.0:
        raise ParameterError(f"friction_scale must be finite and >= 0, got {friction_scale!r}")
    if fs != 1.0:
        over["xi"] = base.xi * fs
    return base.replace(**over) if over else base

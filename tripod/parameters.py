"""The tripod's physical parameters: the default set v1 of ``docs/conventions.md`` section 2.

All values are SI (m, kg, kg m^2, s, N, V, rad). Every field records whether it comes from the paper
or is a project assumption (the paper does not give it), so that reports can say which is which.

Example:
    >>> from tripod.parameters import Parameters
    >>> p = Parameters()                  # the v1 set
    >>> heavy = p.replace(m_w=5.0)        # validated override
    >>> p.total_node_mass                 # M of (10), kg
    3.3
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from tripod.exceptions import ParameterError

__all__ = ["Parameters", "PARAMETER_INFO", "ParameterInfo"]


@dataclass(frozen=True)
class ParameterInfo:
    """Metadata of one parameter.

    Attributes:
        unit: SI unit, as printed in reports.
        source: ``"paper"`` or ``"assumption"``.
        description: What the parameter is.
        low: Smallest valid value (inclusive, unless ``low_open``).
        high: Largest valid value (inclusive).
        low_open: ``low`` itself is excluded (a value must exceed it).
    """

    unit: str
    source: str
    description: str
    low: float = 0.0
    high: float = math.inf
    low_open: bool = False

    def admits(self, value: float) -> bool:
        """Whether ``value`` lies in the valid range."""
        above = value > self.low if self.low_open else value >= self.low
        return above and value <= self.high

    def range_text(self) -> str:
        """The valid range, e.g. ``(0, inf]`` or ``[0.001, 10]``."""
        return f"{'(' if self.low_open else '['}{self.low}, {self.high}]"


def _p(default: float, unit: str, source: str, description: str, low: float = 0.0,
       high: float = math.inf, *, low_open: bool = False) -> Any:
    return field(default=default, metadata={"info": ParameterInfo(unit, source, description,
                                                                  low, high, low_open)})


@dataclass(frozen=True)
class Parameters:
    """Physical parameters of the tripod (the v1 defaults, ``docs/conventions.md`` section 2).
    Immutable; use :meth:`replace`.

    Leg ``i`` = 1, 2, 3 sits at base point A, B, C. The legs are identical.
    """

    # --- base geometry -----------------------------------------------------------------------
    OA: float = _p(0.30, "m", "assumption", "base point A = (0, OA, 0)", 1e-3, 10.0)
    OB: float = _p(0.30, "m", "assumption", "base points B = (OB, 0, 0), C = (-OB, 0, 0)", 1e-3, 10.0)
    # --- legs ----------------------------------------------------------------------------------
    l0: float = _p(0.85, "m", "assumption",
                   "housing length = rod length = retracted leg length l_i0 (minimum l_i)", 1e-3, 10.0)
    stroke: float = _p(0.35, "m", "paper", "actuator stroke (Linak LA36); l_i in [l0, l0+stroke]",
                       1e-3, 10.0)
    m_housing: float = _p(2.7, "kg", "paper", "housing mass m_i1", 0.0, 1e3)
    m_rod: float = _p(6.3, "kg", "paper", "rod mass m_i2", 1e-6, 1e3)
    I_k: float = _p(0.683, "kg m^2", "paper",
                    "housing transverse moment of inertia about its pivot (axial: 0)", 0.0, 1e3)
    I_r: float = _p(1.027, "kg m^2", "paper",
                    "rod transverse central moment of inertia (axial: 0); implausible as printed: "
                    "a uniform 6.3 kg rod with it would be 1.40 m long, against l0 = 0.85 m "
                    "(whose uniform rod has 0.379 kg m^2); kept as the paper gives it",
                    0.0, 1e3)
    xi: float = _p(100.0, "N s/m", "assumption", "viscous friction coefficient of each rod", 0.0, 1e6)
    cardan_limit: float = _p(math.radians(60.0), "rad", "assumption",
                             "range of each Cardan angle phi_i, delta_i: [-limit, +limit]",
                             1e-3, math.pi / 2 - 1e-3)
    # --- node and gripper ------------------------------------------------------------------
    m4: float = _p(0.5, "kg", "paper", "node (five-mobility hinge) mass", 0.0, 1e3)
    m5: float = _p(0.3, "kg", "assumption", "gripper link 5 mass (c.o.m. at M)", 0.0, 1e3)
    m6: float = _p(0.3, "kg", "assumption", "gripper link 6 mass", 0.0, 1e3)
    m7: float = _p(0.2, "kg", "assumption", "gripper link 7 mass", 0.0, 1e3)
    m_w: float = _p(2.0, "kg", "assumption", "payload mass", 0.0, 1e3)
    l_c6: float = _p(0.05, "m", "assumption", "link 6 c.o.m. below M on the gripper axis", -1.0, 1.0)
    l_c7: float = _p(0.10, "m", "assumption", "link 7 c.o.m. below M on the gripper axis", -1.0, 1.0)
    l_cw: float = _p(0.15, "m", "assumption", "payload c.o.m. below M on the gripper axis", -1.0, 1.0)
    l_E: float = _p(0.20, "m", "assumption", "characteristic point E below M on the gripper axis",
                    -1.0, 1.0)
    I_node: float = _p(0.002, "kg m^2", "assumption", "node central inertia (each axis)", 0.0, 10.0)
    I_5: float = _p(0.001, "kg m^2", "assumption", "link 5 central inertia (each axis)", 0.0, 10.0)
    I_6: float = _p(0.001, "kg m^2", "assumption", "link 6 central inertia (each axis)", 0.0, 10.0)
    I_7: float = _p(0.0008, "kg m^2", "assumption", "link 7 central inertia (each axis)", 0.0, 10.0)
    I_w: float = _p(0.004, "kg m^2", "assumption", "payload central inertia (each axis)", 0.0, 10.0)
    # --- actuators -----------------------------------------------------------------------------
    F_max: float = _p(500.0, "N", "paper", "LA36 rated load", 1e-6, 1e6)
    v_max: float = _p(0.160, "m/s", "paper", "LA36 maximum rod speed", 1e-6, 10.0)
    r: float = _p(20.83, "N/V", "assumption", "actuator gain r of (21): u = (F + s dl/dt) / r",
                  1e-6, 1e6)
    s: float = _p(3125.0, "N s/m", "assumption", "actuator back-EMF coefficient s of (21)", 0.0, 1e7)
    u_max: float = _p(24.0, "V", "assumption", "actuator voltage limit", 1e-6, 1e4)
    servo_torque: float = _p(3.5, "N m", "paper", "gripper servo torque limit", 1e-6, 1e4)
    servo_speed: float = _p(2.8, "rad/s", "paper", "gripper servo speed limit", 1e-6, 1e3)
    servo_range: float = _p(math.pi, "rad", "paper",
                            "gripper servo range (180 deg, the paper's); centring it on 0 is an "
                            "assumption (the paper gives no zero)", 1e-3, 2 * math.pi)
    # --- control and task ----------------------------------------------------------------------
    b1: float = _p(40.0, "1/s", "assumption",
                   "rate gain b_i1 of (19)-(20) (the paper: a positive constant)", 0.0, 1e5,
                   low_open=True)
    b2: float = _p(400.0, "1/s^2", "assumption",
                   "position gain b_i2 of (19)-(20) (the paper: a positive constant)", 0.0, 1e8,
                   low_open=True)
    tau: float = _p(3.2, "s", "assumption", "duration of the packaging move", 1e-3, 1e4)
    g: float = _p(9.81, "m/s^2", "assumption", "gravity, along +z (z points down)", 0.0, 100.0)
    x0: float = _p(0.0347, "m", "paper", "packaging start x_M", -10.0, 10.0)
    y0: float = _p(0.0696, "m", "paper", "packaging start y_M (= end y_M)", -10.0, 10.0)
    z0: float = _p(0.868, "m", "paper", "packaging start z_M", -10.0, 10.0)
    xk: float = _p(0.250, "m", "paper", "packaging end x_M", -10.0, 10.0)
    zk: float = _p(1.010, "m", "paper", "packaging end z_M", -10.0, 10.0)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            info: ParameterInfo = f.metadata["info"]
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f"parameter {f.name!r} must be a real number, got {value!r}")
            if not math.isfinite(value):
                raise ParameterError(f"parameter {f.name!r} must be finite, got {value!r}")
            if not info.admits(value):
                raise ParameterError(
                    f"parameter {f.name!r} = {value!r} {info.unit} is outside its valid range "
                    f"{info.range_text()} {info.unit}"
                )
            object.__setattr__(self, f.name, float(value))
        central = self.I_k - self.m_housing * (self.l0 / 2) ** 2
        if central < 0:
            raise ParameterError(
                f"parameter 'I_k' = {self.I_k} kg m^2 is below the housing's parallel-axis term "
                f"m_housing (l0/2)^2 = {self.I_k - central:.6g} kg m^2: the housing's central "
                "inertia would be negative"
            )

    # --- derived quantities ------------------------------------------------------------------
    @property
    def l_min(self) -> float:
        """Shortest leg length, m (fully retracted)."""
        return self.l0

    @property
    def l_max(self) -> float:
        """Longest leg length, m (fully extended)."""
        return self.l0 + self.stroke

    @property
    def total_node_mass(self) -> float:
        """M = m4 + m5 + m6 + m7 + m_w of (10), kg: everything lumped at M in the reduced model."""
        return self.m4 + self.m5 + self.m6 + self.m7 + self.m_w

    @property
    def gripper_moment(self) -> float:
        """I_l = m6 l_c6 + m7 l_c7 + m_w l_cw of (6), kg m: first mass moment of the gripper."""
        return self.m6 * self.l_c6 + self.m7 * self.l_c7 + self.m_w * self.l_cw

    @property
    def housing_central_inertia(self) -> float:
        """Housing transverse inertia about its own c.o.m. (I_k minus the parallel-axis term), kg m^2."""
        return self.I_k - self.m_housing * (self.l0 / 2) ** 2

    @property
    def base_points(self) -> tuple[tuple[float, float, float], ...]:
        """Base points A, B, C of legs 1, 2, 3 in the absolute frame, m."""
        return ((0.0, self.OA, 0.0), (self.OB, 0.0, 0.0), (-self.OB, 0.0, 0.0))

    # --- construction ----------------------------------------------------------------------------
    def replace(self, **overrides: float) -> "Parameters":
        """A copy with some parameters overridden by name, validated.

        Raises:
            ParameterError: For an unknown name (the message lists the valid ones) or a value
                outside its range.
        """
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(overrides) - names)
        if unknown:
            raise ParameterError(
                f"unknown parameter(s) {', '.join(map(repr, unknown))}; valid names: "
                f"{', '.join(sorted(names))}"
            )
        return dataclasses.replace(self, **overrides)

    def as_dict(self) -> dict[str, float]:
        """The parameters as a plain ``{name: value}`` dict (SI units)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @staticmethod
    def info(name: str) -> ParameterInfo:
        """Metadata (unit, source, range, description) of parameter ``name``."""
        try:
            return PARAMETER_INFO[name]
        except KeyError:
            raise ParameterError(
                f"unknown parameter {name!r}; valid names: {', '.join(sorted(PARAMETER_INFO))}"
            ) from None


PARAMETER_INFO: dict[str, ParameterInfo] = {
    f.name: f.metadata["info"] for f in dataclasses.fields(Parameters)
}

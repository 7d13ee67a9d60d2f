"""Tests of :mod:`tripod.parameters`: the v1 defaults, provenance and validated overrides."""

from __future__ import annotations

import math

import pytest

from tripod.exceptions import ParameterError
from tripod.parameters import PARAMETER_INFO, Parameters


def test_v1_values_from_the_paper_and_the_conventions():
    """The defaults are docs/conventions.md section 2's numbers (SI)."""
    p = Parameters()
    assert (p.m_housing, p.m_rod, p.m4, p.I_k, p.I_r) == (2.7, 6.3, 0.5, 0.683, 1.027)
    assert (p.OA, p.OB, p.l0, p.l_max) == (0.30, 0.30, 0.85, pytest.approx(1.20))
    assert (p.x0, p.y0, p.z0, p.xk, p.zk) == (0.0347, 0.0696, 0.868, 0.250, 1.010)
    assert (p.F_max, p.v_max, p.servo_torque, p.servo_speed) == (500.0, 0.16, 3.5, 2.8)
    assert (p.xi, p.r, p.s, p.u_max, p.b1, p.b2, p.tau) == (100.0, 20.83, 3125.0, 24.0, 40.0,
                                                           400.0, 3.2)
    assert p.total_node_mass == pytest.approx(0.5 + 0.3 + 0.3 + 0.2 + 2.0)


def test_actuator_constants_match_ratings():
    """r and s give 500 N at stall and 0.16 m/s no-load at 24 V (docs/conventions.md section 2), within the
    rounding of r = 20.83 N/V (0.01 %)."""
    p = Parameters()
    assert p.r * p.u_max == pytest.approx(p.F_max, rel=2e-4)
    assert p.r * p.u_max / p.s == pytest.approx(p.v_max, rel=2e-4)


def test_every_field_has_provenance():
    """Each parameter says whether it is the paper's or an assumption, and has a unit."""
    assert set(PARAMETER_INFO) == set(Parameters().as_dict())
    for name, info in PARAMETER_INFO.items():
        assert info.source in ("paper", "assumption"), name
        assert info.unit, name
    assert PARAMETER_INFO["m_rod"].source == "paper"
    assert PARAMETER_INFO["OA"].source == "assumption"


def test_override_by_name():
    """replace() overrides by name and leaves the original untouched."""
    p = Parameters()
    q = p.replace(m_w=5.0, xi=50.0)
    assert (q.m_w, q.xi, p.m_w) == (5.0, 50.0, 2.0)


def test_unknown_name_lists_valid_names():
    """An unknown parameter name is refused and the message lists the valid ones."""
    with pytest.raises(ParameterError, match="unknown parameter.*'m_payload'.*valid names.*m_w"):
        Parameters().replace(m_payload=1.0)


@pytest.mark.parametrize("name,value", [("m_w", -1.0), ("l0", 0.0), ("xi", math.nan),
                                        ("tau", math.inf), ("cardan_limit", 2.0)])
def test_out_of_range_values_name_the_parameter_and_range(name, value):
    """A value outside its range (or non-finite) is refused, naming the parameter."""
    with pytest.raises(ParameterError, match=name):
        Parameters().replace(**{name: value})


def test_non_numeric_value_refused():
    """A string or a bool is not a parameter value."""
    with pytest.raises(ParameterError, match="real number"):
        Parameters(m_w="2")
    with pytest.raises(ParameterError, match="real number"):
        Parameters(m_w=True)


def test_negative_housing_central_inertia_refused():
    """I_k below the housing's parallel-axis term m (l0/2)^2 is physically impossible."""
    with pytest.raises(ParameterError, match="I_k"):
        Parameters(I_k=0.1)


@pytest.mark.parametrize("name", ["b1", "b2"])
def test_gains_must_be_positive(name):
    """The paper requires b_i1, b_i2 > 0 (positive constants of (19)): 0 and negative values are
    refused, naming the open range; any positive value is accepted."""
    for value in (0.0, -1.0):
        with pytest.raises(ParameterError, match=rf"{name}.*\(0\.0, "):
            Parameters().replace(**{name: value})
    assert getattr(Parameters().replace(**{name: 1e-9}), name) == 1e-9
    assert PARAMETER_INFO[name].low_open and not PARAMETER_INFO["m_w"].low_open
    assert Parameters().replace(m_w=0.0).m_w == 0.0          # a closed bound still admits 0


def test_paper_sources_are_the_papers():
    """The fields marked ``paper`` are the values the paper prints (its parameter list, the LA36
    and servo ratings, the end points of the move); the servo range's centring on 0, which the
    paper does not give, is named as an assumption in the description."""
    p = Parameters()
    printed = {"m_housing": 2.7, "m_rod": 6.3, "m4": 0.5, "I_k": 0.683, "I_r": 1.027,
               "stroke": 0.35, "F_max": 500.0, "v_max": 0.16, "servo_torque": 3.5,
               "servo_speed": 2.8, "servo_range": math.pi, "x0": 0.0347, "y0": 0.0696,
               "z0": 0.868, "xk": 0.250, "zk": 1.010}
    assert {n for n, i in PARAMETER_INFO.items() if i.source == "paper"} == set(printed)
    for name, value in printed.items():
        assert getattr(p, name) == pytest.approx(value, rel=1e-15), name
    assert "assumption" in PARAMETER_INFO["servo_range"].description
    assert "centred on 0" not in PARAMETER_INFO["servo_range"].description


def test_rod_inertia_plausibility_note():
    """I_r is kept as printed, and its description says why it is implausible with numbers
    computed here: as the central inertia of a uniform rod of mass m_i2 it needs a length
    sqrt(12 I_r / m_i2) = 1.40 m, against l0 = 0.85 m, whose uniform rod has m l0^2 / 12."""
    p = Parameters()
    desc = PARAMETER_INFO["I_r"].description
    length = math.sqrt(12 * p.I_r / p.m_rod)
    assert f"{length:.2f} m long" in desc and length > 1.5 * p.l0
    assert f"{p.m_rod:g} kg" in desc and f"l0 = {p.l0:.2f} m" in desc
    assert f"{p.m_rod * p.l0**2 / 12:.3g} kg m^2" in desc

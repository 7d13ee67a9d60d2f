"""Tests of :mod:`tripod.closed_chain.integrators` on a problem with a known solution.

A unit mass on one prismatic joint with a linear spring, a'' = -w^2 x, has the exact solution
x(t) = cos(w t). RK4 must converge at fourth order and semi-implicit Euler at first order, and
semi-implicit Euler (symplectic) must keep the energy bounded where explicit Euler would grow it.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from tripod.closed_chain import rk4_step, semi_implicit_euler_step

SLIDER = ('<robot name="slider"><link name="base"/><link name="mass"><inertial><mass value="1"/>'
          '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>'
          '<joint name="x" type="prismatic"><parent link="base"/><child link="mass"/>'
          '<axis xyz="1 0 0"/><limit lower="-10" upper="10" effort="1" velocity="1"/></joint>'
          '</robot>')
W = 2.0 * math.pi  # rad/s: one period per second


@pytest.fixture(scope="module")
def model():
    return pin.buildModelFromXML(SLIDER)


def _max_error(model, step, dt: float, t_end: float = 1.0) -> float:
    """Largest |x - cos(w t)| over one period (at the end of a whole period the error of
    semi-implicit Euler happens to be of higher order; the maximum shows the method's order)."""
    q, v = np.array([1.0]), np.array([0.0])
    err = 0.0
    for k in range(round(t_end / dt)):
        q, v = step(model, lambda q, v: -W * W * q, q, v, dt)
        err = max(err, abs(float(q[0]) - math.cos(W * (k + 1) * dt)))
    return err


def test_rk4_converges_at_fourth_order(model):
    """Halving dt divides the error by 2^4 = 16 (measured 16.08 from 10 to 5 ms; 14-18 allowed
    for the next term of the series); the error at 5 ms is 3.9e-8."""
    e1, e2 = _max_error(model, rk4_step, 1e-2), _max_error(model, rk4_step, 5e-3)
    assert 14.0 < e1 / e2 < 18.0
    assert e2 < 1e-7


def test_semi_implicit_euler_converges_at_first_order(model):
    """Halving dt halves the error (measured 2.002 from 1 to 0.5 ms; 1.7-2.3 allowed)."""
    e1 = _max_error(model, semi_implicit_euler_step, 1e-3)
    e2 = _max_error(model, semi_implicit_euler_step, 5e-4)
    assert 1.7 < e1 / e2 < 2.3


def test_semi_implicit_euler_keeps_the_energy_bounded(model):
    """Over 100 periods at w dt = 0.063 the energy oscillates by about w dt / 2 (measured 3.2 %;
    bound 4 %) without drift (measured 1e-6 between the first and last 10 periods; bound 1e-5):
    the symplectic method conserves a modified energy that differs from E by O(w dt). Explicit
    Euler would grow E by (1 + (w dt)^2)^n, a factor e^{~40}."""
    q, v, dt = np.array([1.0]), np.array([0.0]), 0.01
    energy = []
    for _ in range(10_000):
        q, v = semi_implicit_euler_step(model, lambda q, v: -W * W * q, q, v, dt)
        energy.append(0.5 * v[0] ** 2 + 0.5 * W * W * q[0] ** 2)
    e0 = 0.5 * W * W
    assert max(abs(e - e0) for e in energy) < 0.04 * e0
    assert abs(np.mean(energy[-1000:]) - np.mean(energy[:1000])) < 1e-5 * e0  # no drift


def test_steps_go_through_pin_integrate(model):
    """A step from v = 0 with a = 0 leaves q unchanged, and a constant a gives q = a dt^2 / 2
    exactly for RK4 (a polynomial of degree 2)."""
    q, v = rk4_step(model, lambda q, v: np.array([0.0]), np.array([0.3]), np.array([0.0]), 0.1)
    assert (q[0], v[0]) == (0.3, 0.0)
    q, v = rk4_step(model, lambda q, v: np.array([2.0]), np.array([0.0]), np.array([0.0]), 0.1)
    assert q[0] == pytest.approx(0.01, abs=1e-16)
    assert v[0] == pytest.approx(0.2, abs=1e-16)

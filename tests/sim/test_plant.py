"""Tests of :mod:`tripod.sim.plant`: the plant's physics, limits and sensors.

Tolerances. The closed-form quantities (residual, E, forward dynamics) are compared with the
Pinocchio-based ones at states of size O(1) m: the two routes round differently, so they agree
to a few hundred eps (1e-13 absolute is 500 eps of a 1 m quantity); the forward dynamics solves
a 26x26 KKT system with condition number ~1e4 here, hence 1e-9 relative. Statistical tolerances
are stated where used. The short moves (0.3-0.6 s) keep the file well under a minute.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import tripod
from tripod.control import CompensatingController
from tripod.exceptions import (
    JointLimitError,
    NonFiniteInputError,
    ParameterError,
    PlantStoppedError,
)
from tripod.model import compiled
from tripod.model import kinematics as kin
from tripod.parameters import Parameters
from tripod.sim import DEFAULT_BAUMGARTE, RATE_NOISE_WINDOW, Plant, plant_parameters, run_episode

P0 = np.array([0.0347, 0.0696, 0.868])  # start of the packaging move, m


def _random_state(robot: tripod.Tripod, rng: np.random.Generator, off_manifold: float = 0.0):
    """A consistent (q, v) near the packaging start, optionally pushed off the constraints."""
    p = P0 + rng.uniform(-0.03, 0.03, 3) + np.array([0.05, 0.0, 0.05])
    q, v, _ = robot.state_from_point(p, rng.uniform(-0.1, 0.1, 3), np.zeros(3),
                                     gripper=rng.uniform(-0.3, 0.3, 3) if robot.variant == "full"
                                     else None)
    return q + off_manifold * rng.standard_normal(q.size), v


def _closed_form_residual(robot, q):
    """The loop rows P_i + l_i u(delta_i, phi_i) - M and f10 gamma - atan2(x, z), by hand from
    the conventions (u = (sin d, -cos d sin p, cos d cos p)): independent of Pinocchio."""
    ix = [robot.index(n) for n in ("x_M", "y_M", "z_M")]
    out = []
    for i, P in enumerate(robot.params.base_points, start=1):
        d, ph, l = (q[robot.index(f"{n}{i}")] for n in ("delta", "phi", "l"))
        u = np.array([np.sin(d), -np.cos(d) * np.sin(ph), np.cos(d) * np.cos(ph)])
        out.extend(np.asarray(P) + l * u - q[ix])
    if robot.variant == "full":
        out.append(q[robot.index("gamma")] - np.arctan2(q[ix[0]], q[ix[2]]))
    return np.array(out)


@pytest.mark.parametrize("variant", ["full", "reduced"])
def test_residual_matches_the_closed_form(variant):
    """Plant.residual (the closure rows on Pinocchio's kinematics) equals the rows by hand (f10
    scaled by l_E) off the manifold, to a few hundred eps of a 1 m quantity."""
    robot = tripod.Tripod(variant)
    pl = Plant(robot)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, v = _random_state(robot, rng, off_manifold=1e-3)
        pl.reset(q, v)
        expected = _closed_form_residual(robot, q)
        if variant == "full":
            expected[-1] *= robot.params.l_E
        assert np.abs(expected).max() > 1e-5  # the state really is off the manifold
        np.testing.assert_allclose(pl.residual(), expected, rtol=0, atol=1e-13)


@pytest.mark.parametrize("variant", ["full", "reduced"])
def test_closed_form_point_E_matches_model(variant):
    """Plant.point_E equals robot.point_E (frame E of the URDF) for tilted gripper angles."""
    robot = tripod.Tripod(variant)
    pl = Plant(robot)
    rng = np.random.default_rng(2)
    for _ in range(5):
        q, v = _random_state(robot, rng)
        pl.reset(q, v)
        np.testing.assert_allclose(pl.point_E(), robot.point_E(q), rtol=0, atol=1e-13)


@pytest.mark.parametrize("backend", ["compiled", "python"])
def test_point_E_is_the_vectorised_formula_bit_for_bit(backend):
    """Plant.point_E (scalar arithmetic) equals M + l_E gripper_axis(gamma + psi, alpha) as
    numpy arrays compute it (the env's tracking error depends on the last bit)."""
    if backend == "compiled" and compiled.extension() is None:
        pytest.skip(f"compiled plant not built: {compiled.unavailable_reason()}")
    robot = tripod.Tripod("full")
    pl = Plant(robot, backend=backend)
    iM = [robot.index(n) for n in ("x_M", "y_M", "z_M")]
    ig, ipsi, ial = (robot.index(n) for n in ("gamma", "psi", "alpha"))
    rng = np.random.default_rng(4)
    for _ in range(50):
        q, v = _random_state(robot, rng)
        pl.reset(q, v)
        q = pl.q
        expected = q[iM] + pl.params.l_E * kin.gripper_axis(q[ig] + q[ipsi], q[ial])
        np.testing.assert_array_equal(pl.point_E().view(np.int64), expected.view(np.int64))


def test_servo_targets_are_checked_against_the_range_entry_by_entry(plant):
    """Targets at the range's edge are accepted; beyond it the first joint out of range is
    named with its margin, whichever entries are out."""
    q0 = plant.robot.inverse_kinematics(P0)
    half = plant.servo.half_range
    for targets, name, margin in (([-1.2 * half, 0.0, 2.0 * half], "psi", 0.2 * half),
                                  ([0.0, 0.0, -1.1 * half], "beta", 0.1 * half)):
        plant.reset(q0, np.zeros(plant.robot.model.nv))
        with pytest.raises(JointLimitError, match=f"servo target {name}") as err:
            plant.step(np.zeros(3), targets)
        assert err.value.margin == pytest.approx(margin, rel=1e-12)
        assert plant.steps == 0
    plant.reset(q0, np.zeros(plant.robot.model.nv))
    assert plant.step(np.zeros(3), [half, -half, half]) is None


@pytest.mark.skipif(compiled.extension() is None, reason="compiled plant not built")
def test_set_condition_keeps_the_row_of_an_unchanged_condition():
    """Setting the condition of the last call again keeps the row (and parameters) it gave;
    another condition replaces them, and coming back gives the first row bit for bit."""
    pl = Plant(backend="compiled")
    rows = lambda: {f: getattr(pl._batch.rows, f).copy() for f in ("p_tree", "p_plant")}  # noqa: E731
    pl.set_condition(payload_mass=3.5, friction_scale=0.7)
    first, params = rows(), pl.params
    pl.set_condition(payload_mass=3.5, friction_scale=0.7, sensor_noise_std=1e-4)
    assert pl.params is params and pl.sensor_noise_std == 1e-4
    pl.set_condition(payload_mass=1.0)
    assert pl.params.m_w == 1.0 and pl.params.xi == Parameters().xi
    assert not np.array_equal(rows()["p_tree"], first["p_tree"])
    pl.set_condition(payload_mass=3.5, friction_scale=0.7)
    assert pl.params == params
    for f, val in rows().items():
        np.testing.assert_array_equal(val, first[f])
    with pytest.raises(ParameterError):
        pl.set_condition(payload_mass=-1.0)
    with pytest.raises(ParameterError):   # a refused condition is not remembered
        pl.set_condition(payload_mass=-1.0)


@pytest.mark.parametrize("stabilisation", ["baumgarte", "none"])
def test_plant_forward_dynamics_matches_tripod(stabilisation):
    """The plant's dynamics (polar node tree, pin.constraintDynamics) equal the full model's KKT
    route on the constraint manifold, and off it (1e-4 perturbations) they obey the stabilised
    constraint equation of the KKT formulation, J a + gamma + Kd J v + Kp phi = 0, on all ten
    rows (measured 4e-14 against Kp phi ~ 0.8; bound 1e-9)."""
    robot = tripod.Tripod("full")
    pl = Plant(robot, stabilisation=stabilisation)
    rng = np.random.default_rng(3)
    bg = DEFAULT_BAUMGARTE if stabilisation == "baumgarte" else None
    for _ in range(5):
        F, T = rng.uniform(-200, 200, 3), rng.uniform(-1, 1, 3)
        u = np.concatenate([F, T])
        q, v = _random_state(robot, rng)
        a_ref = robot.dynamics.forward(q, v, u, baumgarte=bg).a
        a = pl.forward_dynamics(q, v, u)
        np.testing.assert_allclose(a, a_ref, rtol=1e-9, atol=1e-9 * np.abs(a_ref).max())
        if bg is not None:
            q, v = _random_state(robot, rng, off_manifold=1e-4)
            a = pl.forward_dynamics(q, v, u)
            J, gamma = robot.dynamics.jacobian_drift(q, v)
            phi = robot.constraint_residual(q)
            assert np.abs(bg[0] * phi).max() > 0.1  # really off the manifold
            np.testing.assert_allclose(J @ a + gamma + bg[1] * (J @ v) + bg[0] * phi, 0.0,
                                       atol=1e-9)


def test_voltage_is_saturated_and_counted(plant):
    """|u| > u_max is clipped by the drivers (F = r u_max - s dl), counted, and not an error."""
    q0 = plant.robot.inverse_kinematics(P0)
    plant.reset(q0, np.zeros(plant.robot.model.nv))
    p = plant.params
    ev = plant.step([100.0, -100.0, 0.0])
    assert ev is None
    assert plant.saturation_count == 1
    assert plant.saturated.tolist() == [True, True, False]
    dl = plant.length_rates()
    np.testing.assert_allclose(plant.rod_forces([100.0, -100.0, 0.0]),
                               [p.r * p.u_max - p.s * dl[0], -p.r * p.u_max - p.s * dl[1],
                                -p.s * dl[2]], rtol=1e-14)
    plant.step([1.0, 2.0, 3.0])
    assert plant.saturation_count == 1


@pytest.mark.parametrize("bad", [[np.nan, 0.0, 0.0], [0.0, np.inf, 0.0]])
def test_non_finite_voltage_is_refused(plant, bad):
    """A NaN or infinite voltage raises NonFiniteInputError naming the voltages; nothing moves."""
    q0 = plant.robot.inverse_kinematics(P0)
    plant.reset(q0, np.zeros(plant.robot.model.nv))
    with pytest.raises(NonFiniteInputError, match="voltages"):
        plant.step(bad)
    assert plant.steps == 0 and plant.t == 0.0


def test_servo_target_outside_range_is_refused(plant):
    """A servo target beyond +-90 deg raises JointLimitError (not clamped)."""
    q0 = plant.robot.inverse_kinematics(P0)
    plant.reset(q0, np.zeros(plant.robot.model.nv))
    with pytest.raises(JointLimitError, match="servo target alpha"):
        plant.step(np.zeros(3), [0.0, 1.7, 0.0])


def test_end_stop_stops_the_plant_without_clamping():
    """Driving the legs out at 24 V hits the extended end-stop: an event names the leg, the
    state is left beyond the stroke (no clamp), and further steps are refused."""
    robot = tripod.Tripod("full")
    pl = Plant(robot)
    q0 = robot.inverse_kinematics((0.0, 0.05, 1.15))  # low in the workspace: legs near l_max
    pl.reset(q0, np.zeros(robot.model.nv))
    margin = robot.params.l_max - robot.lengths(q0).max()
    assert 0 < margin < 0.03
    ev = None
    for _ in range(1000):
        ev = pl.step([24.0, 24.0, 24.0])
        if ev is not None:
            break
    assert ev is not None and ev.kind == "end_stop"
    assert ev.index in (1, 2, 3) and "extended end-stop" in ev.message
    assert pl.lengths()[ev.index - 1] > robot.params.l_max  # not clamped
    assert pl.t - pl.dt <= ev.t <= pl.t
    with pytest.raises(PlantStoppedError, match="reset"):
        pl.step(np.zeros(3))


def test_baumgarte_pulls_the_state_back_to_the_constraints():
    """From a 1e-6 m constraint error, Baumgarte (w = 50 rad/s, critical) decays it as
    (1 + w t) exp(-w t): 5e-4 after 0.2 s, so below 1e-9 m; without it the error stays."""
    robot = tripod.Tripod("full")
    rng = np.random.default_rng(5)
    q, v = _random_state(robot, rng)
    v = np.zeros_like(v)
    q = q.copy()
    q[robot.index("x_M")] += 1e-6  # the node leaves the legs' common end point by 1 um
    hold = robot.inverse_dynamics(*robot.state_from_point(robot.point_M(q), np.zeros(3),
                                                          np.zeros(3)))
    u_hold = hold.F / robot.params.r
    out = {}
    for stab in ("baumgarte", "none"):
        pl = Plant(robot, stabilisation=stab)
        pl.reset(q, v)
        e0 = pl.constraint_violation()
        for _ in range(200):
            pl.step(u_hold)
        out[stab] = (e0, pl.constraint_violation())
    assert out["baumgarte"][0] == pytest.approx(1e-6, rel=1e-3)
    assert out["baumgarte"][1] < 1e-9
    assert out["none"][1] > 0.5e-6


def test_projection_keeps_the_state_on_the_constraints():
    """The projection option leaves |phi| and |J v| at round-off after every step."""
    pl = Plant(stabilisation="projection")
    q0 = pl.robot.inverse_kinematics(P0)
    pl.reset(q0, np.zeros(pl.robot.model.nv))
    for _ in range(20):
        pl.step([3.0, -2.0, 1.0])
    assert pl.constraint_violation() < 1e-14
    assert pl.velocity_violation() < 1e-14


def test_semi_implicit_euler_is_selectable_and_less_accurate(short_move):
    """Both integrators run; semi-implicit Euler at 1 ms misses the within-step change of the
    back-EMF that RK4 resolves, so its tracking error differs from RK4 at 0.1 ms by far more
    than RK4 at 1 ms does (the measurement of docs/tracking.md, on a short move)."""
    def rms(**kw):
        pl = Plant(**kw)
        return run_episode(pl, CompensatingController("full", hold_compensation=False),
                           short_move).rms_error_mm

    fine = rms(dt=1e-4)
    rk4 = rms()
    sie = rms(integrator="semi-implicit-euler")
    assert abs(rk4 - fine) < 0.05 * fine
    assert abs(sie - fine) > 10 * abs(rk4 - fine)


def test_sensor_noise_is_seeded_and_has_the_stated_spread():
    """Same seed, same readings; other seed, other readings; std 0.1 mm and sqrt(2) 0.1 mm /
    10 ms on the rates (6000 draws: the std estimate has 0.9 % relative error, 5 % is 5 sigma)."""
    def readings(seed):
        pl = Plant(sensor_noise_std=1e-4, seed=seed)
        return np.array([np.concatenate(pl.measure()) for _ in range(2000)]), pl

    a, pl = readings(7)
    b, _ = readings(7)
    c, _ = readings(8)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    l_true, dl_true = pl.lengths(), pl.length_rates()
    assert np.std(a[:, :3] - l_true) == pytest.approx(1e-4, rel=0.05)
    assert np.std(a[:, 3:] - dl_true) == pytest.approx(math.sqrt(2) * 1e-4 / RATE_NOISE_WINDOW,
                                                       rel=0.05)
    exact = Plant()
    np.testing.assert_array_equal(exact.measure()[0], exact.lengths())


def test_plant_parameters_scale_payload_inertia_and_friction():
    """The payload's inertia scales with its mass; friction scales xi; bad values refused."""
    base = Parameters()
    p = plant_parameters(base, payload_mass=5.0, friction_scale=0.5)
    assert p.m_w == 5.0 and p.I_w == pytest.approx(base.I_w * 2.5)
    assert p.xi == pytest.approx(50.0)
    assert plant_parameters(base) is base
    with pytest.raises(ParameterError, match="payload_mass"):
        plant_parameters(base, payload_mass=-1.0)
    pl = Plant(payload_mass=0.0, friction_scale=1.5)
    assert pl.params.m_w == 0.0 and pl.params.xi == pytest.approx(150.0)

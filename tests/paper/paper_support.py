"""Shared helpers of the tests of :mod:`tripod.paper`: tolerances, the evidence rows of some
checks, independent rotation matrices, random full-model states, the tests' own rigid-body
kinetic energy, and the closed loop on the plant that checks (19)-(21).

Tolerances (SI):

* ``ROUND``: 1e-12 for kinematic quantities of order 1 (m, rad, dimensionless): a few tens of
  floating-point operations at eps = 2.2e-16 give ~1e-14; a factor 100 of margin.
* ``FORCE``: 1e-10 N (or N m) for forces and generalized forces: |F| <= 300 N at the random
  states and cond(A) <= 13 give cond * eps * |F| ~ 1e-12 N; a factor 100 of margin.
* ``ENERGY``: 1e-12 J (energies below 200 J, eps * 200 J = 4e-14 J, plus the same margin).
* ``FD``: 1e-8 for central differences with h = 1e-6: truncation h^2 |f'''| / 6 ~ 1e-12 plus
  cancellation eps |f| / h ~ 2e-10.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tripod import paper
from tripod.control import CompensatingController
from tripod.control.base import Command
from tripod.paper.checks import run_checks
from tripod.paper.errata_table import rows
from tripod.paper.evidence_context import EvidenceContext
from tripod.parameters import Parameters
from tripod.sim import Plant, run_episode
from tripod.trajectories import Line

ROUND = 1e-12
FORCE = 1e-10
ENERGY = 1e-12
FD = 1e-8

PARAMS = Parameters()
G, PSI, AL, BE = 9, 10, 11, 12
#: The repository's root directory.
ROOT_DIR = Path(__file__).resolve().parents[2]


_MEMO: dict[tuple[int, str], dict[str, float]] = {}


def check_errors(ctx: EvidenceContext, name: str) -> dict[str, float]:
    """The errors of one check of :data:`tripod.paper.checks.CHECKS` on ``ctx``, computed once per
    context (the checks are deterministic functions of it)."""
    key = (id(ctx), name)
    if key not in _MEMO:
        _MEMO[key] = run_checks(ctx, [name])
    return _MEMO[key]


def measured(ctx: EvidenceContext, *checks: str) -> dict:
    """The evidence of some checks of :data:`tripod.paper.checks.CHECKS`: ``"errors"`` and the
    ``"rows"`` of the errata table (cells of other checks are ``None``)."""
    errors: dict[str, float] = {}
    for name in checks:
        errors.update(check_errors(ctx, name))
    return {"errors": errors, "rows": rows(errors)}


def row(ev, eq, quantity_start):
    """The one row of ``ev`` with equation ``eq`` whose quantity starts with ``quantity_start``."""
    found = [r for r in ev["rows"] if r["eq"] == eq and r["quantity"].startswith(quantity_start)]
    assert len(found) == 1, (eq, quantity_start)
    return found[0]


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def random_full_state(rng, gripper=True):
    """A paper-order state (q, v) at a random workspace point, at rest in acceleration, with
    random gripper angles and rates (or the gripper held)."""
    p = paper.random_points(PARAMS, 1, seed=int(rng.integers(1 << 31)))[0]
    s = paper.kinematic_state(PARAMS, p, rng.uniform(-0.3, 0.3, 3), np.zeros(3))
    q, v = s.q.copy(), s.v.copy()
    if gripper:
        q[PSI:13] = rng.uniform(-1.0, 1.0, 3)
        v[PSI:13] = rng.uniform(-2.0, 2.0, 3)
    return q, v


def rigid_body_T(params, q, v, order, ig):
    """Rigid-body kinetic energy from angular velocities and c.o.m. velocities (no formula of the
    paper, no code of :mod:`tripod.paper.rigid_body`: the tests' own oracle): legs, node, gripper
    links for the joint order ``"spec"`` (psi about y, then alpha about x) or ``"paper"`` (alpha
    about x, then psi about y), principal inertias ``ig`` with the paper's labels."""
    T = 0.0
    ex, ey = np.eye(3)[0], np.eye(3)[1]
    for i in range(3):
        d, p, ll = q[i], q[3 + i], q[13 + i]
        dd, dp, dl = v[i], v[3 + i], v[13 + i]
        R = rx(p) @ ry(d)
        w = dp * ex + dd * (rx(p) @ ey)
        wb = R.T @ w
        u = R[:, 2]
        T += 0.5 * params.I_k * (wb[0] ** 2 + wb[1] ** 2)                   # housing, pivot
        vc = dl * u + (ll - 0.5 * params.l0) * np.cross(w, u)               # rod c.o.m.
        T += 0.5 * params.m_rod * vc @ vc + 0.5 * params.I_r * (wb[0] ** 2 + wb[1] ** 2)
    pd = v[6:9]
    T += 0.5 * params.total_node_mass * pd @ pd
    g, psi, al, be = q[G:13]
    dg, dps, dal, dbe = v[G:13]
    T += 0.5 * ig["I4z"] * dg**2
    R4 = ry(g)
    if order == "spec":
        R5 = R4 @ ry(psi)
        w5 = (dg + dps) * ey
        R6 = R5 @ rx(al)
        w6 = w5 + dal * R5[:, 0]
        d5, d6 = (ig["I5x"], ig["I5y"], ig["I5z"]), (ig["I6x"], ig["I6y"], ig["I6z"])
    else:
        R5 = R4 @ rx(al)
        w5 = dg * ey + dal * R4[:, 0]
        R6 = R5 @ ry(psi)
        w6 = w5 + dps * R5[:, 1]
        d5, d6 = (ig["I5z"], ig["I5x"], ig["I5y"]), (ig["I6y"], ig["I6z"], ig["I6x"])
    R7 = R6 @ rz(be)
    a = R6[:, 2]
    w7 = w6 + dbe * a
    for R, w, diag in ((R5, w5, d5), (R6, w6, d6), (R7, w7, (ig["Ibx"], ig["Iby"], ig["Ibz"]))):
        wb = R.T @ w
        T += 0.5 * wb @ (np.asarray(diag) * wb)
    for m, lc in ((params.m6, params.l_c6), (params.m7, params.l_c7), (params.m_w, params.l_cw)):
        vc = pd + lc * np.cross(w6, a)
        T += 0.5 * m * (vc @ vc - pd @ pd)    # 0.5 m |v_M|^2 is already in the lumped term
    return T


# ---------------------------------------------------------------------------------------------
# (19)-(21) in closed loop on the plant
# ---------------------------------------------------------------------------------------------
#: Displacement of M from the programme's start at which the closed-loop runs begin, at rest, m.
CLOSED_LOOP_OFFSET = np.array([1e-3, -1e-3, 1e-3])
#: The control periods of the closed-loop runs (the plant steps at the same period), s.
CLOSED_LOOP_PERIODS = (1e-3, 5e-4)


class _FlippedBackEMF:
    """The compensating controller with the sign of s l' flipped in (21):
    u = (F^pr - s l') / r. A negative control: the plant's actuator no longer delivers F^pr."""

    def __init__(self, inner: CompensatingController, params: Parameters):
        self.inner = inner
        self.params = params
        self.control_dt = inner.control_dt

    def reset(self, trajectory) -> None:
        self.inner.reset(trajectory)

    def __call__(self, t: float, l_meas: np.ndarray, dl_meas: np.ndarray) -> Command:
        cmd = self.inner(t, l_meas, dl_meas)
        return Command(cmd.voltages - 2.0 * self.params.s * np.asarray(dl_meas) / self.params.r,
                       cmd.servo_targets)


def _departure(log, b2: float) -> tuple[float, float]:
    """max_t |dl(t) - dl(0) (1 + w t) e^(-w t)| / max |dl(0)| with dl = l^pr - l (the solution of
    (19) from rest, critically damped, w = sqrt(b2)), and max |dl(0)| (m)."""
    dl = log.l_ref - log.l
    w = math.sqrt(b2)
    solution = dl[0] * ((1.0 + w * log.t) * np.exp(-w * log.t))[:, None]
    scale = float(np.abs(dl[0]).max())
    return float(np.abs(dl - solution).max()) / scale, scale


def run_closed_loop() -> dict:
    """(19)-(21) on the plant: the compensating controller (full model, ``docs/conventions.md``
    section 5) on a nominal :class:`tripod.sim.Plant` (full model, F = r sat(u) - s l', RK4 with
    Baumgarte), along a 0.5 s, 22 mm point-to-point move, started at rest
    :data:`CLOSED_LOOP_OFFSET` away from the programme. Returns the relative departure of the
    length deviations from the solution of (19) for each period of
    :data:`CLOSED_LOOP_PERIODS`, for the negative control (s l' flipped, at the first period),
    the largest initial deviation (m) and w = sqrt(b2) (1/s)."""
    p = Parameters()
    start = np.array([p.x0, p.y0, p.z0])
    move = Line.point_to_point(start=start, end=start + np.array([0.02, 0.0, 0.01]),
                               duration=0.5)
    out = {"w": math.sqrt(p.b2), "periods": CLOSED_LOOP_PERIODS}
    for T in CLOSED_LOOP_PERIODS:
        plant = Plant(dt=T)
        q0 = plant.robot.inverse_kinematics(start + CLOSED_LOOP_OFFSET)
        v0 = np.zeros(plant.robot.model.nv)
        ctrl = CompensatingController("full", control_dt=T)
        log = run_episode(plant, ctrl, move, control_dt=T, initial_state=(q0, v0))
        assert not log.failed
        out[T], out["offset"] = _departure(log, p.b2)
        if T == CLOSED_LOOP_PERIODS[0]:
            flipped = _FlippedBackEMF(CompensatingController("full", control_dt=T), p)
            log = run_episode(plant, flipped, move, control_dt=T, initial_state=(q0, v0),
                              catch_errors=True)
            out["flipped"] = _departure(log, p.b2)[0]
    return out


def closed_loop_quoted(cl: dict) -> dict[str, str]:
    """The closed-loop numbers as ``docs/errata.md`` quotes them (its prose test accepts them)."""
    T1, T2 = cl["periods"]
    return {"largest initial deviation (mm)": f"{1e3 * cl['offset']:.2f}",
            f"departure at {T1 * 1e3:g} ms (%)": f"{100 * cl[T1]:.1f}",
            f"departure at {T2 * 1e3:g} ms (%)": f"{100 * cl[T2]:.1f}",
            "flipped (times the offset)": f"{cl['flipped']:.2g}"}


def closed_loop_holds(cl: dict) -> bool:
    """The closed-loop criterion of (19)-(21): at each period T the departure from (19) is at
    most 2 w T (the zero-order hold and the sampled measurement perturb the loop by O(w T)),
    and halving T halves it (first order: (19) is the limit T -> 0)."""
    T1, T2 = cl["periods"]
    ratio = cl[T2] / cl[T1]
    return all(cl[T] <= 2 * cl["w"] * T for T in (T1, T2)) and 0.4 < ratio < 0.6

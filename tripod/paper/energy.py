"""The paper's energies, equation (6) and below: the gripper's principal inertias, the reduced
inertias, the kinetic energy (printed, corrected, and corrected in the paper's joint order), the
potential energy and the mass matrix of a kinetic energy.

The corrected forms follow the conventions of ``docs/conventions.md`` section 1 (gripper axis
Ry(gamma) Ry(psi) Rx(alpha) Rz(beta) e_z) with the isotropic node and gripper inertias of the
parameter set (``docs/conventions.md`` section 2).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from tripod.model.kinematics import as_finite_vector
from tripod.paper._index import AL, BE, DEL, PHI, PSI, G, L, Z
from tripod.parameters import Parameters

__all__ = [
    "gripper_inertias",
    "reduced_inertias",
    "kinetic_energy",
    "kinetic_energy_paper_order",
    "potential_energy",
    "mass_matrix",
    "polarized_matrix",
]


def gripper_inertias(params: Parameters) -> dict[str, float]:
    """The paper's named inertias for the isotropic bodies of ``params``, kg m^2 (I_l in kg m).

    I_4z = I_node; I_5x = I_5y = I_5z = I_5; I_6x = I_6y = I_6z = I_6; I_7* = I_7; I_w* = I_w;
    I_betax = I_7x + I_wx, I_betay = I_7y + I_wy, I_betaz = I_7z + I_wz; I_l of (6); ``S2`` =
    m6 l_c6^2 + m7 l_c7^2 + m_w l_cw^2 (kg m^2).
    """
    I7, Iw = params.I_7, params.I_w
    out = {"I4z": params.I_node}
    for ax in "xyz":
        out[f"I5{ax}"] = params.I_5
        out[f"I6{ax}"] = params.I_6
        out[f"I7{ax}"] = I7
        out[f"Iw{ax}"] = Iw
        out[f"Ib{ax}"] = I7 + Iw
    out["Il"] = params.gripper_moment
    out["S2"] = (params.m6 * params.l_c6**2 + params.m7 * params.l_c7**2
                 + params.m_w * params.l_cw**2)
    return out


# ----------------------------------------------------------------------------------------------
# (6) and the potential energy
# ----------------------------------------------------------------------------------------------
def reduced_inertias(params: Parameters, q: Any, *, printed: bool,
                     inertias: dict[str, float] | None = None) -> dict[str, float]:
    """The reduced inertias below (6): I_gamma, I_alpha, I_psi, I_beta (kg m^2), I_l (kg m).

    ``printed=True``: the printed formulas with the principal inertias ``inertias`` (keys of
    :func:`gripper_inertias`; default the isotropic ones of ``params``); I_beta is not printed
    and is taken as I_betaz. ``printed=False``: the diagonal entries of the mass matrix under
    ``docs/conventions.md`` section 1 (what the printed ones must equal; isotropic inertias,
    ``inertias`` must be ``None``).
    """
    q = as_finite_vector(q, "q", 16)
    if not printed:
        if inertias is not None:
            raise ValueError("the corrected reduced inertias use the project's isotropic "
                             "inertias (docs/conventions.md section 2)")
        Mq = mass_matrix(params, q, printed=False)
        return {"I_gamma": Mq[G, G], "I_alpha": Mq[AL, AL], "I_psi": Mq[PSI, PSI],
                "I_beta": Mq[BE, BE], "I_l": params.gripper_moment}
    ig = gripper_inertias(params) if inertias is None else inertias
    return _printed_reduced_inertias(ig, q[PSI], q[AL], q[BE])


def _printed_reduced_inertias(ig: dict[str, float], psi: float, al: float,
                              be: float) -> dict[str, float]:
    cps, sps, cal, sal, cbe, sbe = (math.cos(psi), math.sin(psi), math.cos(al), math.sin(al),
                                    math.cos(be), math.sin(be))
    S2 = ig["S2"]
    I_psi = ig["I6z"] + S2 + ig["Ibx"] * sbe**2 + ig["Iby"] * cbe**2
    I_gamma = (ig["I4z"] + S2 * (cps**2 * cal**2 + sps**2)
               + ((ig["I6x"] + ig["I7z"] + ig["Iwz"]) * cps**2 + ig["I6y"] * sps**2
                  + ig["I5y"]) * sal**2
               + (ig["I6z"] + ig["I5x"]) * cal**2
               + (ig["Ibx"] * sal**2 * sps**2 + ig["Iby"] * cal**2) * cbe**2)
    I_alpha = (ig["I5z"] + (ig["I6x"] + ig["I7z"] + ig["Iwz"]) * sps**2
               + (S2 + ig["I6y"] + ig["Iby"] * sbe**2 + ig["Ibx"] * cbe**2) * cps**2)
    return {"I_gamma": I_gamma, "I_alpha": I_alpha, "I_psi": I_psi, "I_beta": ig["Ibz"],
            "I_l": ig["Il"]}


def _legs_kinetic(params: Parameters, q: np.ndarray, v: np.ndarray) -> float:
    d, ll = q[DEL], q[L]
    m2 = params.m_rod
    Ipr = params.I_k + params.I_r + m2 * (ll - 0.5 * params.l0) ** 2
    return 0.5 * float(np.sum(m2 * v[L] ** 2
                              + Ipr * (v[DEL] ** 2 + v[PHI] ** 2 * np.cos(d) ** 2)))


def _printed_gripper_kinetic(ig: dict[str, float], q: np.ndarray, v: np.ndarray, *,
                             fix_beta_terms: bool) -> float:
    """The node and gripper terms of (6) (after the legs and 0.5 M |v_M|^2), J.

    ``fix_beta_terms`` replaces the three link-7/payload coefficients that are wrong for every
    joint order (in I_gamma, at alpha' gamma' and at gamma' psi') by their correct forms for the
    order gamma -> alpha -> psi -> beta; every other term is kept as printed.
    """
    g, psi, al, be = q[G], q[PSI], q[AL], q[BE]
    dg, dps, dal, dbe = v[G], v[PSI], v[AL], v[BE]
    dx, dy, dz = v[6:9]
    cg, sg, cps, sps = math.cos(g), math.sin(g), math.cos(psi), math.sin(psi)
    cal, sal, cbe, sbe = math.cos(al), math.sin(al), math.cos(be), math.sin(be)
    Il, S2, Ibx, Iby, Ibz = ig["Il"], ig["S2"], ig["Ibx"], ig["Iby"], ig["Ibz"]
    ri = _printed_reduced_inertias(ig, psi, al, be)
    if fix_beta_terms:
        x7 = sps * sal * cbe + cal * sbe        # the gamma axis on link 7's x, y axes
        y7 = cal * cbe - sps * sal * sbe
        I_gamma = ri["I_gamma"] - (Ibx * sal**2 * sps**2 + Iby * cal**2) * cbe**2 \
            + Ibx * x7**2 + Iby * y7**2
        c_ag = ((S2 + ig["I6y"] - ig["I6x"] + Ibx * cbe**2 + Iby * sbe**2 - Ibz) * sal * sps
                + (Ibx - Iby) * cal * cbe * sbe) * cps
        c_gp = ((S2 + ig["I6z"]) * cal + (Ibx - Iby) * sps * sal * sbe * cbe
                + (Ibx * sbe**2 + Iby * cbe**2) * cal)
    else:
        I_gamma = ri["I_gamma"]
        c_ag = ((S2 + ig["I6y"] - ig["I6x"] + Ibx * cbe**2 - Ibz) * sal * sps
                - Iby * cal * cbe * sbe) * cps
        c_gp = (S2 + ig["I6z"]) * cal + (Ibx * sps * sal * sbe + Iby * cal * cbe) * cbe
    T = 0.5 * (I_gamma * dg**2 + ri["I_alpha"] * dal**2 + ri["I_psi"] * dps**2
               + ri["I_beta"] * dbe**2)
    T += ((dx * cg - dz * sg) * cps * cal - (dx * sg + dz * cg) * sps) * Il * dg
    T -= ((dx * sg + dz * cg) * sal + cal * dy) * Il * cps * dal
    T += ((dx * cg - dz * sg) * cps - (dx * sg + dz * cg) * sps * cal + sps * sal * dy) * Il * dps
    T += c_ag * dal * dg
    T += c_gp * dg * dps
    T += (Ibx - Iby) * cps * cbe * sbe * dps * dal
    T -= Ibz * cps * sal * dg * dbe
    T += Ibz * sps * dal * dbe
    return T


def kinetic_energy(params: Parameters, q: Any, v: Any, *, printed: bool,
                   inertias: dict[str, float] | None = None) -> float:
    """The kinetic energy T of the full mechanism, J.

    ``printed=True``: (6) term by term as printed, with the reduced inertias below it and the
    principal inertias ``inertias`` (default the isotropic ones of ``params``,
    :func:`gripper_inertias`).

    ``printed=False``: T under ``docs/conventions.md`` section 1 (isotropic node and gripper
    inertias), in closed form, with theta = gamma + psi::

        T = legs of (6) + 0.5 M |v_M|^2
            + I_l [theta' cos a (x' cos theta - z' sin theta)
                   - alpha' (sin a (x' sin theta + z' cos theta) + cos a y')]
            + 0.5 S2 (theta'^2 cos^2 a + alpha'^2) + 0.5 I_node gamma'^2 + 0.5 I_5 theta'^2
            + 0.5 I_6 (theta'^2 + alpha'^2)
            + 0.5 (I_7 + I_w) (theta'^2 + alpha'^2 + beta'^2 - 2 sin a theta' beta')

    (a = alpha, S2 = m6 l_c6^2 + m7 l_c7^2 + m_w l_cw^2).

    Args:
        params: Parameter set.
        q, v: Paper coordinates and rates (16,).
        printed: Printed or corrected.
        inertias: For ``printed=True`` only: principal inertias by the keys of
            :func:`gripper_inertias`.
    """
    q, v = as_finite_vector(q, "q", 16), as_finite_vector(v, "v", 16)
    if inertias is not None and not printed:
        raise ValueError("the corrected kinetic energy uses the project's isotropic inertias "
                         "(docs/conventions.md section 2)")
    pdot = v[6:9]
    T = _legs_kinetic(params, q, v) + 0.5 * params.total_node_mass * float(pdot @ pdot)
    if printed:
        ig = gripper_inertias(params) if inertias is None else inertias
        return T + _printed_gripper_kinetic(ig, q, v, fix_beta_terms=False)
    ig = gripper_inertias(params)
    th, al = q[G] + q[PSI], q[AL]
    dg, dth, dal, dbe = v[G], v[G] + v[PSI], v[AL], v[BE]
    dx, dy, dz = pdot
    ct, st, ca, sa = math.cos(th), math.sin(th), math.cos(al), math.sin(al)
    T += ig["Il"] * (dth * ca * (dx * ct - dz * st) - dal * (sa * (dx * st + dz * ct) + ca * dy))
    T += 0.5 * ig["S2"] * (dth**2 * ca**2 + dal**2)
    T += 0.5 * (params.I_node * dg**2 + params.I_5 * dth**2 + params.I_6 * (dth**2 + dal**2)
                + (params.I_7 + params.I_w) * (dth**2 + dal**2 + dbe**2 - 2 * sa * dth * dbe))
    return T


def kinetic_energy_paper_order(params: Parameters, q: Any, v: Any,
                               inertias: dict[str, float] | None = None) -> float:
    """(6) corrected for the joint order it is written in, J.

    The printed (6) and potential energy fit the joint order gamma (about y) -> alpha (about the
    node's x) -> psi (about the moved y) -> beta (about the gripper axis), gripper axis
    Ry(gamma) Rx(alpha) Ry(psi) e_z, with the paper's principal-axis labels (link 5: I_5z on the
    alpha axis; link 6: I_6z on the psi axis, I_6x on the gripper axis; link 7 + payload: I_betaz on
    the gripper axis) -- except for three link-7/payload coefficients, which are wrong under any
    order. This is (6) with those three replaced (``tests/paper/test_energy.py`` checks it against a
    rigid-body computation with anisotropic inertias)::

        I_gamma:  [I_bx s^2a s^2p + I_by c^2a] c^2b
                  -> I_bx (sp sa cb + ca sb)^2 + I_by (ca cb - sp sa sb)^2
        a'g':     [(S2 + I_6y - I_6x + I_bx c^2b - I_bz) sa sp - I_by ca cb sb] cp
                  -> [(S2 + I_6y - I_6x + I_bx c^2b + I_by s^2b - I_bz) sa sp
                      + (I_bx - I_by) ca cb sb] cp
        g'p':     (S2 + I_6z) ca + (I_bx sp sa sb + I_by ca cb) cb
                  -> (S2 + I_6z) ca + (I_bx - I_by) sp sa sb cb + (I_bx s^2b + I_by c^2b) ca

    (a = alpha, b = beta, p = psi; s, c = sin, cos).

    Args:
        params: Parameter set.
        q, v: Paper coordinates and rates (16,).
        inertias: Principal inertias by the keys of :func:`gripper_inertias` (default the
            isotropic ones of ``params``).
    """
    q, v = as_finite_vector(q, "q", 16), as_finite_vector(v, "v", 16)
    ig = gripper_inertias(params) if inertias is None else inertias
    pdot = v[6:9]
    T = _legs_kinetic(params, q, v) + 0.5 * params.total_node_mass * float(pdot @ pdot)
    return T + _printed_gripper_kinetic(ig, q, v, fix_beta_terms=True)


def potential_energy(params: Parameters, q: Any, *, printed: bool) -> float:
    """The potential energy P of the full mechanism (z down), J.

    As printed: P = I_l (sin psi sin gamma - cos psi cos alpha cos gamma) g - M g z_M
    - sum_n (0.5 m_n1 l_n0 + m_n2 z_cn) g cos delta_n cos phi_n. Corrected under
    ``docs/conventions.md`` section 1 (gripper axis Ry(gamma) Ry(psi) Rx(alpha) e_z): the gripper
    term is -I_l g cos(alpha) cos(gamma + psi), i.e. sin psi sin gamma takes the factor cos alpha.
    """
    q = as_finite_vector(q, "q", 16)
    d, ph, ll = q[DEL], q[PHI], q[L]
    g_, psi, al, z = q[G], q[PSI], q[AL], q[Z]
    g = params.g
    legs = float(np.sum((0.5 * params.m_housing * params.l0 + params.m_rod * (ll - 0.5 * params.l0))
                        * g * np.cos(d) * np.cos(ph)))
    Il = params.gripper_moment
    if printed:
        grip = Il * (math.sin(psi) * math.sin(g_) - math.cos(psi) * math.cos(al) * math.cos(g_)) * g
    else:
        grip = -Il * g * math.cos(al) * math.cos(g_ + psi)
    return grip - params.total_node_mass * g * z - legs


def mass_matrix(params: Parameters, q: Any, *, printed: bool, convention: str = "spec",
                inertias: dict[str, float] | None = None) -> np.ndarray:
    """The 16x16 mass matrix of a kinetic energy, T = 0.5 v^T M(q) v, by exact polarization.

    Args:
        params: Parameter set.
        q: Paper coordinates (16,).
        printed: ``True``: of the printed (6); ``False``: of the corrected T.
        convention: For ``printed=False``: ``"spec"`` (:func:`kinetic_energy`) or
            ``"paper-order"`` (:func:`kinetic_energy_paper_order`).
        inertias: For ``printed=True`` or ``"paper-order"``: principal inertias (keys of
            :func:`gripper_inertias`; default the isotropic ones of ``params``).

    Returns:
        (16, 16) symmetric array (kg, kg m, kg m^2 by entry).
    """
    q = as_finite_vector(q, "q", 16)
    if printed:
        def T(w):
            return kinetic_energy(params, q, w, printed=True, inertias=inertias)
    elif convention == "spec":
        def T(w):
            return kinetic_energy(params, q, w, printed=False)
    elif convention == "paper-order":
        def T(w):
            return kinetic_energy_paper_order(params, q, w, inertias)
    else:
        raise ValueError(f"convention must be 'spec' or 'paper-order', got {convention!r}")
    return polarized_matrix(T)


def polarized_matrix(T: Callable[[np.ndarray], float], n: int = 16) -> np.ndarray:
    """The symmetric matrix M of a quadratic form T(w) = 0.5 w^T M w, by exact polarization.

    Args:
        T: The quadratic form, called with unit vectors and sums of two of them.
        n: The dimension.

    Returns:
        (n, n) symmetric array.
    """
    E = np.eye(n)
    diag = np.array([2.0 * T(E[i]) for i in range(n)])
    Mq = np.diag(diag)
    for i in range(n):
        for j in range(i + 1, n):
            Mq[i, j] = Mq[j, i] = T(E[i] + E[j]) - 0.5 * (diag[i] + diag[j])
    return Mq

"""The verdict on each printed formula of the paper: *paper error*, *convention* or *holds*.

Each formula is evaluated twice (:class:`Frame`): in the **paper's frame** -- its own joint order
of the gripper (gamma -> alpha -> psi -> beta, the order its (6) is written in) and its own scope
(the packaging move: y_M = const, the gripper held at its world orientation, the node and
gripper lumped at M) -- and in the **project's frame** -- the order of ``docs/conventions.md``
section 1 (gamma -> psi -> alpha -> beta) at general states (the random states, y_M'' != 0, the
full mechanism). The verdict follows from the two errors (:func:`classify`):

* **paper error**: wrong in both frames, i.e. in the paper's own order and scope too;
* **convention**: exact in the paper's frame, different in the project's (a choice of joint order
  or a restriction of scope, not a mistake);
* **holds**: exact in both.

Where a frame's check only compares two readings of the same formula, its ``kind`` is
``"consistency"``; where it is measured by a test outside this package (the closed loop on the
plant, which :mod:`tripod.paper` may not import), ``key`` is ``None`` and ``test`` names it.
:data:`VERDICTS` states each verdict; ``tests/paper/test_verdicts.py`` measures both frames and
asserts it, and the verdict table of ``docs/errata.md`` is :func:`verdict_rows` as printed by
``python -m tripod.paper --report``.
"""

from __future__ import annotations

from typing import Any, NamedTuple

__all__ = [
    "CONVENTION",
    "EXACT",
    "HOLDS",
    "LAGRANGE",
    "PAPER_ERROR",
    "RELATIVE",
    "SEPARATION",
    "VERDICTS",
    "Frame",
    "Verdict",
    "classify",
    "frame_error",
    "verdict_rows",
]

PAPER_ERROR, CONVENTION, HOLDS = "paper error", "convention", "holds"

#: Tolerance (SI units of the row) for a formula evaluated in closed form against Pinocchio or
#: the rigid-body energies. A correct formula is off by round-off only: at most 1.7e-13 N for the
#: forces (|F| <= 300 N, cond <= 13), 5.7e-14 J for the energies (|V| ~ 180 J); 1e-9 leaves a
#: factor of more than 1000.
EXACT = 1e-9
#: Tolerance for a reference by central differences: the rigid-body Lagrange equations (their
#: truncation and cancellation ~1e-10 N m, measured 2.3e-11 against Pinocchio).
LAGRANGE = 1e-7
#: Tolerance of the normwise relative error of (15) against the exact rational solution:
#: cond(A) eps ~ 13 x 2.2e-16 = 3e-15, with a factor of 300.
RELATIVE = 1e-12
#: A formula that fails does so by at least this factor times its tolerance, so that no verdict
#: rests on an error near the tolerance (asserted by ``tests/paper/test_verdicts.py``).
SEPARATION = 1e3


class Frame(NamedTuple):
    """Where and how a formula is evaluated.

    Attributes:
        scope: The joint order and the states, as printed in the verdict table.
        key: The error key of :func:`tripod.paper.checks.run_checks` (without ``|where``), or
            ``None`` when a test measures the frame.
        where: ``"move"``, ``"rand"`` or ``"both"`` (the larger of the two).
        kind: ``"independent"`` (against another model or the formula's own definition) or
            ``"consistency"`` (two readings of the same formula).
        test: The test that measures a frame whose ``key`` is ``None``.
    """

    scope: str
    key: str | None
    where: str = "both"
    kind: str = "independent"
    test: str = ""


class Verdict(NamedTuple):
    """One printed formula and its verdict.

    Attributes:
        label: Equation and quantity, unique (``"(13) T_psi"``).
        printed: The formula as printed, short.
        verdict: :data:`PAPER_ERROR`, :data:`CONVENTION` or :data:`HOLDS`.
        paper: The paper's frame (its joint order and scope).
        project: The project's frame (``docs/conventions.md`` section 1, general states).
        unit: Unit of the errors; ``"a; b"`` when the paper's frame is measured in ``a`` and the
            project's in ``b``.
        tol: Tolerance of both frames (:data:`EXACT`, :data:`LAGRANGE`, :data:`RELATIVE`; a
            frame measured by a test has its own criterion, stated there).
        test: The test that asserts the row's evidence in detail.
    """

    label: str
    printed: str
    verdict: str
    paper: Frame
    project: Frame
    unit: str
    tol: float
    test: str


_G = "tests/paper/test_geometry.py::"
_E = "tests/paper/test_energy.py::"
_D = "tests/paper/test_paper_dynamics.py::"
_C = "tests/paper/test_paper_control.py::"

_MOVE = "move (y const, gripper held)"
_RAND = "random states (y'' != 0)"
_LEGS = "; no gripper term (any joint order)"
_PAPER_ORDER = "paper's order (rigid body), anisotropic, random angles"
_PROJECT_ORDER = "project's order (Pinocchio full), random angles"
_CLOSED_LOOP = "closed loop on `tripod.sim.Plant`, F = r u - s l'"


def _legs(label: str, printed: str, verdict: str, key: str, unit: str, test: str,
          tol: float = EXACT) -> Verdict:
    """A formula without a gripper term (the legs, M, the multipliers, the forces): the paper's
    scope (the move) against general states."""
    return Verdict(label, printed, verdict, Frame(_MOVE + _LEGS, key, "move"),
                   Frame(_RAND, key, "rand"), unit, tol, test)


def _energy(label: str, printed: str, verdict: str, paper_key: str, project_key: str,
            unit: str, test: str) -> Verdict:
    """A term of the energies: the paper's joint order against the project's."""
    return Verdict(label, printed, verdict, Frame(_PAPER_ORDER, paper_key, "rand"),
                   Frame(_PROJECT_ORDER, project_key, "rand"), unit, EXACT, test)


def _gripper(label: str, printed: str, verdict: str, name: str, test: str) -> Verdict:
    """A term of (13): the paper's order on its move against the project's at random states."""
    return Verdict(label, printed, verdict,
                   Frame("paper's order (rigid-body Lagrange), " + _MOVE,
                         f"{name} printed, paper order", "move"),
                   Frame("project's order (Pinocchio full), " + _RAND, f"{name} printed", "rand"),
                   "N m", LAGRANGE, test)


#: The verdicts, in the order of the table.
VERDICTS: tuple[Verdict, ...] = (
    _legs("(1)", "alpha_jk: cos d, sin p sin d, -sin d cos p; 0, cos p, sin p; sin d, "
          "-cos d sin p, cos d cos p", HOLDS, "(1)", "-", _G + "test_eq1_direction_cosines"),
    _legs("(2)", "l_1 = sqrt(x^2 + (y - OA)^2 + z^2), l_2, l_3 with x -+ OB", HOLDS, "(2)", "m",
          _G + "test_eq2_eq3_lengths_and_gamma"),
    _legs("(3)", "gamma = arctg(x_M / z_M)", HOLDS, "(3)", "rad",
          _G + "test_eq2_eq3_lengths_and_gamma"),
    _legs("(4)", "f_1..f_10", HOLDS, "(4) f", "m, rad",
          _G + "test_eq4_constraints_vanish_at_pinocchio_poses"),
    _legs("(5)", "b_1..b_16 = sum lambda_j df_j/dq_i", HOLDS, "(5)", "-",
          _G + "test_eq5_b_coefficients_are_jacobian_transpose"),
    _energy("(6) all but three terms", "legs, 0.5 M v_M^2, the I_l terms, the gripper's "
            "inertia terms", CONVENTION, "(6) order other", "(6) project other",
            "kg m^2 etc.", _E + "test_printed_6_fits_joint_order_gamma_alpha_psi_beta"),
    _energy("(6) three link-7 terms", "[I_bx s^2a s^2p + I_by c^2a] c^2b in I_gamma; the "
            "coefficients of a'g' and g'p'", PAPER_ERROR, "(6) order beta", "(6) project beta",
            "kg m^2", _E + "test_printed_6_fits_joint_order_gamma_alpha_psi_beta"),
    _energy("below (6) I_gamma", "I_4z + S2 (c^2p c^2a + s^2p) + ... + [I_bx s^2a s^2p "
            "+ I_by c^2a] c^2b", PAPER_ERROR, "I_gamma order", "I_gamma printed", "kg m^2",
            _E + "test_reduced_inertias_vs_pinocchio"),
    _energy("below (6) I_alpha", "I_5z + (I_6x + I_7z + I_wz) s^2p + (S2 + I_6y + ...) c^2p",
            CONVENTION, "I_alpha order", "I_alpha printed", "kg m^2",
            _E + "test_reduced_inertias_vs_pinocchio"),
    _energy("below (6) I_psi", "I_6z + S2 + I_bx s^2b + I_by c^2b", CONVENTION, "I_psi order",
            "I_psi printed", "kg m^2", _E + "test_reduced_inertias_vs_pinocchio"),
    _energy("below (6) I_beta", "not printed; read as I_betaz", HOLDS, "I_beta order",
            "I_beta printed", "kg m^2", _E + "test_reduced_inertias_vs_pinocchio"),
    _energy("P", "I_l (sin psi sin gamma - cos psi cos alpha cos gamma) g - M g z_M - legs",
            CONVENTION, "P order", "P printed", "J", _E + "test_potential_energy_vs_pinocchio"),
    Verdict("(7)", "x = x_0 + (x_k - x_0)(t/tau - sin(2 pi t/tau)/(2 pi)), z = a x^2 + c x + z_0",
            HOLDS, Frame("its end conditions, the paper's end points of M", "(7) boundary",
                         "move"),
            Frame("PackagingParabola (the same formula)", "(7)", "move", "consistency"),
            "m, m/s, m/s^2", EXACT, _C + "test_eq7_against_its_end_conditions"),
    _legs("(8)", "... + 2 m_i2 d' (l_i - 0.5 l_i0) + ...", PAPER_ERROR, "(8) printed", "N m",
          _D + "test_eq8_14_left_hand_sides_vs_pinocchio"),
    _legs("(9)", "... + 2 m_i2 p' cos^2 d (l_i - 0.5 l_i0) + ...", PAPER_ERROR, "(9) printed",
          "N m", _D + "test_eq8_14_left_hand_sides_vs_pinocchio"),
    _legs("(10)", "M x_M'' = lambda_7 x_M / l_1 + ... - lambda_10 z_M / (x_M^2 + z_M^2)", HOLDS,
          "(10) printed", "N", _D + "test_eq8_14_left_hand_sides_vs_pinocchio"),
    _legs("(11)", "lambda_7 (y_M - OA)/l_1 + lambda_8 y_M/l_2 + lambda_9 y_M/l_3 = 0",
          CONVENTION, "(11) printed", "N", _D + "test_eq8_14_left_hand_sides_vs_pinocchio"),
    _legs("(12)", "M z_M'' = ... + M g", HOLDS, "(12) printed", "N",
          _D + "test_eq8_14_left_hand_sides_vs_pinocchio"),
    Verdict("(13) lambda_10", "lambda_10 = 0", CONVENTION,
            Frame("the paper's model: node, gripper lumped at M (Pinocchio reduced)",
                  "F corrected"),
            Frame("the full mechanism (Pinocchio full), " + _RAND,
                  "lambda_10 printed, project order", "rand"),
            "N; N m", EXACT, _D + "test_full_model_simplification"),
    _gripper("(13) T_psi", "(I_4z + I_5x + I_6z) psi'' = T_psi", PAPER_ERROR, "T_psi",
             _D + "test_eq13_in_both_joint_orders"),
    _gripper("(13) T_alpha", "T_alpha = 0", CONVENTION, "T_alpha",
             _D + "test_eq13_in_both_joint_orders"),
    _gripper("(13) T_beta", "T_beta = 0", HOLDS, "T_beta", _D + "test_eq13_in_both_joint_orders"),
    _legs("(14)", "m_i2 l_i'' + 0.5 m_i2 (p'^2 c^2d + d'^2)(l_i0 - 2 l_i) - m_i2 g c d c p "
          "+ xi l_i' - F_i = b_{i+13}", HOLDS, "(14) printed", "N",
          _D + "test_eq8_14_left_hand_sides_vs_pinocchio"),
    _legs("(15)", "lambda_i = D_i / D (Cramer)", HOLDS, "(15) Cramer", "-",
          "tests/paper/test_cramer.py::test_eq15_cramer_and_lu_vs_exact", tol=RELATIVE),
    _legs("(16)", "F_1 = ... - xi l_1' - lambda_3 c p_1 c d_1 - lambda_5 s d_1 - ... + lambda_7",
          PAPER_ERROR, "F1 formula printed", "N",
          _D + "test_eq16_18_forces_vs_pinocchio_reduced"),
    _legs("(17)", "F_2 = ... + xi l_2' + lambda_2 c d_2 + ... + lambda_8", HOLDS,
          "F2 formula printed", "N", _D + "test_eq16_18_forces_vs_pinocchio_reduced"),
    _legs("(18)", "F_3 = ... - m_32 g c d_3 c p_3 - lambda_2 c d_3 - lambda_4 s d_3 + lambda_9",
          PAPER_ERROR, "F3 formula printed", "N",
          _D + "test_eq16_18_forces_vs_pinocchio_reduced"),
    Verdict("angles delta_i", "delta_1 = arcsin((l_2^2 - l_3^2)/(4 OB l_1)), delta_2, delta_3",
            PAPER_ERROR, Frame("the paper's own (4) with them, " + _MOVE, "delta in (4)", "move"),
            Frame("Pinocchio's IK, " + _RAND, "delta printed", "rand"), "m; rad", EXACT,
            _G + "test_programmed_angles_vs_pinocchio"),
    Verdict("angles phi_i", "phi_1 = arcsin[(OA^2 + OB^2 - (l_2^2 + l_3^2))/(2 OA l_1 c d_1)], "
            "phi_2", PAPER_ERROR,
            Frame("|arcsin argument| - 1 (> 0: undefined), " + _MOVE, "phi printed excess",
                  "move"),
            Frame("the same, " + _RAND, "phi printed excess", "rand"), "-", EXACT,
            _G + "test_programmed_angles_vs_pinocchio"),
    Verdict("(19)-(20)", "dl'' + b_1 dl' + b_2 dl = 0 under l'' = l''^pr + b_1 (l'^pr - l') "
            "+ b_2 (l^pr - l)", HOLDS,
            Frame("a perfect plant l'' = (20)", "(19)-(20)", "move", "consistency"),
            Frame(_CLOSED_LOOP, None, test=_C + "test_eq19_21_closed_loop_on_the_plant"),
            "m", EXACT, _C + "test_eq19_20_compensating_law"),
    Verdict("(21)", "u_i = (F_i^pr + s l_i') / r", HOLDS,
            Frame("(21) of the route's F vs of Pinocchio's", "(21) corrected", "move",
                  "consistency"),
            Frame(_CLOSED_LOOP, None, test=_C + "test_eq19_21_closed_loop_on_the_plant"),
            "V", EXACT, _C + "test_eq21_voltages"),
)


def classify(paper_error: float, project_error: float, tol: float) -> str:
    """The verdict of two errors: :data:`PAPER_ERROR` if both exceed ``tol``, :data:`CONVENTION`
    if only the project's does, :data:`HOLDS` if neither; ``"undecided"`` if only the paper's
    frame fails (no verdict of the three fits)."""
    bad_paper, bad_project = paper_error > tol, project_error > tol
    if bad_paper and bad_project:
        return PAPER_ERROR
    if bad_paper:
        return "undecided"
    return CONVENTION if bad_project else HOLDS


def frame_error(frame: Frame, errors: dict[str, float]) -> float | None:
    """The error of ``frame`` in ``errors`` (:func:`tripod.paper.checks.run_checks`), or ``None``
    where it was not measured (or is measured by a test)."""
    if frame.key is None:
        return None
    wheres = ("move", "rand") if frame.where == "both" else (frame.where,)
    vals = [errors[f"{frame.key}|{w}"] for w in wheres if f"{frame.key}|{w}" in errors]
    return max(vals) if len(vals) == len(wheres) else None


def verdict_rows(errors: dict[str, float]) -> list[dict[str, Any]]:
    """The verdict table from measured errors, in :data:`VERDICTS` order.

    Returns:
        list of dicts with ``label``, ``printed``, ``verdict`` (stated), ``measured`` (the
        :func:`classify` of the two errors, ``None`` when a frame is measured elsewhere),
        ``paper_scope``, ``paper_error``, ``project_scope``, ``project_error`` (``None``: not
        measured here), ``unit``, ``test``, and ``paper_test`` / ``project_test`` for frames
        measured by a test.
    """
    out = []
    for v in VERDICTS:
        pe, qe = frame_error(v.paper, errors), frame_error(v.project, errors)
        measured = None if pe is None or qe is None else classify(pe, qe, v.tol)
        out.append({
            "label": v.label, "printed": v.printed, "verdict": v.verdict, "measured": measured,
            "paper_scope": _scope(v.paper), "paper_error": pe, "paper_test": v.paper.test,
            "project_scope": _scope(v.project), "project_error": qe,
            "project_test": v.project.test, "unit": v.unit, "test": v.test,
        })
    return out


def _scope(frame: Frame) -> str:
    return f"consistency: {frame.scope}" if frame.kind == "consistency" else frame.scope

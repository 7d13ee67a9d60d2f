"""Tests of the ``tripod`` command line (:mod:`tripod.cli`).

Most tests call ``tripod.cli.main([...])`` in-process (fast); one runs the installed console script
in a subprocess. The ``--route paper`` and ``figures`` wiring is tested against stand-ins of
the route and figure functions so that it does not depend on that module's numbers.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import io
import json
import math
import os
import runpy
import subprocess
import sys
import time
import types
import warnings
from pathlib import Path

import numpy as np
import pytest
from reference_models import ReferenceTripod, packaging_trajectory

import tripod
from tripod import cli
from tripod.exceptions import ActuatorLimitWarning, WorkspaceError
from tripod.parameters import PARAMETER_INFO, Parameters

ROOT = Path(__file__).resolve().parent.parent
P = Parameters()


def _run(argv: list[str]) -> tuple[int, str, str, list[str]]:
    """Run ``main(argv)`` in-process: (exit code, stdout, stderr, ActuatorLimitWarning messages)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), \
            warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            code = cli.main(argv)
        except SystemExit as exc:  # argparse errors
            code = exc.code if isinstance(exc.code, int) else 1
    messages = [str(w.message) for w in caught if issubclass(w.category, ActuatorLimitWarning)]
    return code, out.getvalue(), err.getvalue(), messages


@functools.lru_cache(maxsize=None)
def _forces_json(model: str, tau: float, samples: int) -> tuple[dict, tuple[str, ...]]:
    """``tripod forces --json`` in-process (cached): the parsed object and the warnings."""
    code, out, err, messages = _run(["forces", "--model", model, "--tau", repr(tau),
                                     "--samples", str(samples), "--json"])
    assert code == 0, err
    return json.loads(out), tuple(messages)


def _api_forces(model: str, tau: float, t: np.ndarray) -> dict[str, np.ndarray]:
    """The same quantities straight from the public API (the contract of docs/architecture.md)."""
    trajectories = importlib.import_module("tripod.trajectories")  # imported lazily

    robot = tripod.Tripod(variant=model, tau=tau)
    traj = trajectories.PackagingParabola.from_params(robot.params)
    rows: dict[str, list] = {"l": [], "ldot": [], "F": [], "servo_torques": []}
    for tk in t:
        s = traj.sample(float(tk))
        q, v, a = robot.state_from_point(s.p, s.dp, s.ddp)
        res = robot.inverse_dynamics(q, v, a)
        rows["l"].append(robot.lengths(q))
        rows["ldot"].append(robot.length_rates(q, v))
        rows["F"].append(res.F)
        rows["servo_torques"].append(res.servo_torques)
    return {k: None if any(x is None for x in v) else np.asarray(v, dtype=float)
            for k, v in rows.items()}


# --------------------------------------------------------------------------------------------
# tripod forces (Pinocchio route)
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("model", ["full", "reduced"])
def test_forces_json_has_the_documented_keys_and_shapes(model):
    """--json prints one object with t (N,), l, ldot, F (N x 3), all finite; servo only for full."""
    obj, _ = _forces_json(model, 3.2, 7)
    for key in ("t", "l", "ldot", "F"):
        assert key in obj, key
    assert np.shape(obj["t"]) == (7,)
    for key in ("l", "ldot", "F"):
        arr = np.asarray(obj[key], dtype=float)
        assert arr.shape == (7, 3), key
        assert np.all(np.isfinite(arr)), key
    assert obj["model"] == model and obj["route"] == "pinocchio"
    assert obj["units"]["F"] == "N" and obj["units"]["l"] == "m"


def test_servo_torques_only_for_the_full_model():
    """--model full has servo_torques (N x 3, psi/alpha/beta, finite); --model reduced has none."""
    full, _ = _forces_json("full", 3.2, 7)
    reduced, _ = _forces_json("reduced", 3.2, 7)
    torques = np.asarray(full["servo_torques"], dtype=float)
    assert torques.shape == (7, 3)
    assert np.all(np.isfinite(torques))
    assert full["servo_names"] == ["psi", "alpha", "beta"]
    assert "servo_torques" not in reduced


def test_forces_times_are_equally_spaced_from_zero_to_tau_inclusive():
    """t is N equally spaced times whose first is exactly 0 and last exactly tau."""
    obj, _ = _forces_json("reduced", 2.5, 6)
    t = np.asarray(obj["t"])
    assert t[0] == 0.0
    assert t[-1] == 2.5
    np.testing.assert_allclose(np.diff(t), 0.5, rtol=0, atol=1e-12)
    assert obj["tau"] == 2.5


@pytest.mark.parametrize("model", ["full", "reduced"])
def test_forces_lengths_and_rates_at_the_ends_of_the_move(model):
    """At t = 0 and t = tau, l_i = |M - base_i| for the paper's end points, and dl/dt = 0 (rest).

    Independent of the library: plain geometry from the packaging move's end points and base triangle.
    """
    obj, _ = _forces_json(model, 3.2, 5)
    lengths = np.asarray(obj["l"])
    ldot = np.asarray(obj["ldot"])
    base = np.asarray(P.base_points)
    start = np.array([P.x0, P.y0, P.z0])
    end = np.array([P.xk, P.y0, P.zk])
    np.testing.assert_allclose(lengths[0], np.linalg.norm(start - base, axis=1), rtol=0,
                               atol=1e-9)
    np.testing.assert_allclose(lengths[-1], np.linalg.norm(end - base, axis=1), rtol=0,
                               atol=1e-9)
    np.testing.assert_allclose(ldot[[0, -1]], 0.0, rtol=0, atol=1e-9)
    assert np.all((lengths >= P.l_min - 1e-12) & (lengths <= P.l_max + 1e-12))


@pytest.mark.parametrize("model", ["full", "reduced"])
def test_forces_json_equal_the_api_at_the_same_times(model):
    """The JSON lengths, rates, forces (and servo torques) equal the public API's at those times."""
    tau = 2.5
    obj, _ = _forces_json(model, tau, 9)
    ref = _api_forces(model, tau, np.asarray(obj["t"]))
    for key in ("l", "ldot", "F"):
        np.testing.assert_allclose(obj[key], ref[key], rtol=1e-12, atol=1e-9, err_msg=key)
    if model == "full":
        np.testing.assert_allclose(obj["servo_torques"], ref["servo_torques"], rtol=1e-12,
                                   atol=1e-9)
    else:
        assert ref["servo_torques"] is None


@pytest.mark.parametrize("model", ["reduced", "full"])
def test_forces_json_reproduced_by_the_independent_lagrange_route(model):
    """``tripod forces --model M --tau 3.2 --samples 33 --json`` is reproduced by Lagrange's
    equations derived symbolically without Pinocchio (tests/reference_models.py): the forces
    agree to 1e-9 N (round-off of the two solves is ~1e-12 N on ~1e2 N) and, for ``full``, the
    servo torques to 1e-10 N m."""
    data, _ = _forces_json(model, 3.2, 33)
    params = Parameters()
    ref = ReferenceTripod(model, params)
    p, dp, ddp = packaging_trajectory(params, np.asarray(data["t"]))
    for k in range(33):
        r = ref.inverse_dynamics(p[k], dp[k], ddp[k])
        np.testing.assert_allclose(data["F"][k], r.F, atol=1e-9)
        np.testing.assert_allclose(data["l"][k], r.lengths, atol=1e-12)
        if model == "full":
            np.testing.assert_allclose(data["servo_torques"][k], r.servo_torques, atol=1e-10)


def test_forces_warn_when_the_move_is_too_fast():
    """--tau 1.0 exceeds the LA36 rod speed: an ActuatorLimitWarning, exit code still 0."""
    obj, messages = _forces_json("reduced", 1.0, 33)
    assert messages, "no ActuatorLimitWarning for a 1 s move"
    assert any("rod speed" in m for m in messages)
    assert obj["warnings"] == list(messages)
    # the warning is truthful: the printed speeds do exceed the rating
    assert np.max(np.abs(obj["ldot"])) > P.v_max


@pytest.mark.parametrize("model", ["full", "reduced"])
def test_forces_no_warning_at_the_default_duration(model):
    """At tau = 3.2 s the move stays within the LA36 ratings (``docs/conventions.md`` section 2:
    peak rod speed ~151 mm/s)."""
    obj, messages = _forces_json(model, 3.2, 65)
    assert messages == ()
    assert obj["warnings"] == []
    peak_v = np.max(np.abs(obj["ldot"]))
    assert 0.140 < peak_v < P.v_max, peak_v
    assert np.max(np.abs(obj["F"])) < P.F_max


def test_limit_check_uses_the_ratings_as_thresholds():
    """limit_violations flags |dl/dt| > v_max and |F| > F_max (either sign), not values at them."""
    t = np.array([0.0, 1.0])
    ok = {"t": t, "ldot": np.array([[P.v_max, 0, 0], [0, -P.v_max, 0]]),
          "F": np.array([[P.F_max, 0, 0], [0, 0, -P.F_max]])}
    assert cli.limit_violations(ok, P) == []
    fast = dict(ok, ldot=np.array([[0, 0, 0], [0, 0, -1.01 * P.v_max]]))
    (msg,) = cli.limit_violations(fast, P)
    assert "rod speed |dl3/dt|" in msg and "t = 1.000 s" in msg and "161.6 mm/s" in msg
    strong = dict(ok, F=np.array([[0, -1.2 * P.F_max, 0], [0, 0, 0]]))
    (msg,) = cli.limit_violations(strong, P)
    assert "|F2|" in msg and "600.0 N" in msg


@pytest.mark.parametrize("model", ["full", "reduced"])
def test_forces_table_is_readable(model):
    """Without --json: a header with units, one row per sample (t in s, l in mm), a summary line."""
    code, out, err, _ = _run(["forces", "--model", model, "--tau", "3.2", "--samples", "5"])
    assert code == 0, err
    lines = out.strip().splitlines()
    header = next(i for i, line in enumerate(lines) if "t [s]" in line)
    assert "F1 [N]" in lines[header] and "l1 [mm]" in lines[header]
    assert ("T_psi [N m]" in lines[header]) == (model == "full")
    rows = [line.split() for line in lines[header + 1:-1]]
    assert len(rows) == 5
    np.testing.assert_allclose([float(r[0]) for r in rows], np.linspace(0, 3.2, 5), atol=1e-4)
    obj, _ = _forces_json(model, 3.2, 5)
    np.testing.assert_allclose([float(x) for x in rows[0][1:4]], np.asarray(obj["l"][0]) * 1e3,
                               atol=0.006)
    assert lines[-1].startswith("peak |dl/dt|")


# --------------------------------------------------------------------------------------------
# argument errors
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "argv, name",
    [
        (["forces", "--tau", "0"], "--tau"),
        (["forces", "--tau", "-1"], "--tau"),
        (["forces", "--tau", "nan"], "--tau"),
        (["forces", "--tau", "inf"], "--tau"),
        (["forces", "--tau", "fast"], "--tau"),
        (["forces", "--samples", "1"], "--samples"),
        (["forces", "--samples", "0"], "--samples"),
        (["forces", "--samples", "2.5"], "--samples"),
        (["forces", "--model", "half"], "--model"),
        (["forces", "--route", "guess"], "--route"),
        (["figures"], "--out"),
        (["frobnicate"], "frobnicate"),
        ([], "COMMAND"),
    ],
)
def test_bad_arguments_exit_2_naming_the_argument(argv, name):
    """Invalid arguments exit with code 2 and a message naming the argument; nothing on stdout."""
    code, out, err, _ = _run(argv)
    assert code == 2
    assert name in err
    assert "error" in err
    assert out == ""


# --------------------------------------------------------------------------------------------
# --route paper / paper-printed and figures: wiring, against stand-ins of the route and figure modules
# --------------------------------------------------------------------------------------------
@pytest.fixture
def fake_figures(monkeypatch):
    """Stand-ins of ``forces_along_move`` and ``make_figures`` in the CLI that record their calls."""
    module = types.ModuleType("tripod.viz.figures")
    module.calls = []
    module.error = None  # an exception for forces_along_move to raise

    def forces_along_move(params, t, route, variant):
        module.calls.append(("forces_along_move", params, np.array(t), route, variant))
        n = len(t)
        data = {"t": np.asarray(t), "l": np.full((n, 3), 0.9), "ldot": np.zeros((n, 3)),
                "F": np.tile([1.0, 2.0, 3.0], (n, 1)),
                "servo_torques": np.full((n, 3), 0.25) if variant == "full" else None}
        if module.error is not None:
            raise module.error
        return data

    def make_figures(out_dir, params=None):
        module.calls.append(("make_figures", Path(out_dir), params))
        path = Path(out_dir) / "fig.png"
        path.write_bytes(b"png")
        return [path]

    def make_time_optimal_figures(out_dir, params=None):
        module.calls.append(("make_time_optimal_figures", Path(out_dir), params))
        path = Path(out_dir) / "phase.png"
        path.write_bytes(b"png")
        return [path]

    module.forces_along_move = forces_along_move
    module.make_figures = make_figures
    module.make_time_optimal_figures = make_time_optimal_figures
    monkeypatch.setattr(cli, "forces_along_move", forces_along_move)
    monkeypatch.setattr(cli, "make_figures", make_figures)
    monkeypatch.setattr(cli, "make_time_optimal_figures", make_time_optimal_figures)
    return module


@pytest.mark.parametrize("route", ["paper", "paper-printed"])
@pytest.mark.parametrize("model", ["full", "reduced"])
def test_paper_routes_call_forces_along_move(fake_figures, route, model):
    """--route paper/paper-printed pass params (with tau), the sample times, route and variant."""
    code, out, err, _ = _run(["forces", "--model", model, "--tau", "2.0", "--samples", "5",
                              "--route", route, "--json"])
    assert code == 0, err
    (call,) = fake_figures.calls
    name, params, t, got_route, variant = call
    assert name == "forces_along_move"
    assert (got_route, variant) == (route, model)
    assert params.tau == 2.0
    np.testing.assert_array_equal(t, np.linspace(0.0, 2.0, 5))
    obj = json.loads(out)
    assert obj["route"] == route
    np.testing.assert_array_equal(obj["F"], np.tile([1.0, 2.0, 3.0], (5, 1)))
    assert ("servo_torques" in obj) == (model == "full")


def test_model_errors_exit_1_with_the_message(fake_figures):
    """A TripodError from the model (here a WorkspaceError) exits 1 and prints its message."""
    fake_figures.error = WorkspaceError("leg 2 is 0.01 m beyond its stroke", leg=2, margin=0.01)
    code, out, err, _ = _run(["forces", "--route", "paper", "--samples", "3"])
    assert code == 1
    assert "WorkspaceError" in err and "leg 2" in err
    assert out == ""


def test_figures_writes_into_the_given_directory(fake_figures, tmp_path):
    """figures --out DIR creates DIR, calls make_figures(DIR) and make_time_optimal_figures(DIR)
    and lists the written files."""
    out_dir = tmp_path / "new" / "figs"
    code, out, err, _ = _run(["figures", "--out", str(out_dir)])
    assert code == 0, err
    assert fake_figures.calls == [("make_figures", out_dir, None),
                                  ("make_time_optimal_figures", out_dir, None)]
    assert out.split() == [str(out_dir / "fig.png"), str(out_dir / "phase.png")]
    assert (out_dir / "fig.png").read_bytes() == b"png"


# --------------------------------------------------------------------------------------------
# tripod params
# --------------------------------------------------------------------------------------------
def test_params_markdown_lists_every_parameter_with_its_source():
    """params --markdown: one row per parameter with its default value, unit and source."""
    code, out, err, _ = _run(["params", "--markdown"])
    assert code == 0, err
    lines = out.strip().splitlines()
    assert lines[0] == "| name | value | unit | source | description |"
    rows = [[c.strip() for c in line.strip("|").split(" | ")] for line in lines[2:]]
    assert [r[0].strip("`") for r in rows] == list(PARAMETER_INFO)
    defaults = P.as_dict()
    for name, value, unit, source, _desc in ((r[0].strip("`"), *r[1:]) for r in rows):
        assert math.isclose(float(value), defaults[name], rel_tol=1e-5), name
        assert unit == PARAMETER_INFO[name].unit
        assert source == PARAMETER_INFO[name].source
        assert source in ("paper", "assumption")
    by_name = {r[0].strip("`"): r for r in rows}
    assert by_name["stroke"][3] == "paper" and by_name["xi"][3] == "assumption"


def test_params_plain_table():
    """params without --markdown: a header, one aligned line per parameter, a count of sources."""
    code, out, err, _ = _run(["params"])
    assert code == 0, err
    lines = out.strip().splitlines()
    assert lines[0].split()[:4] == ["name", "value", "unit", "source"]
    assert len(lines) == len(PARAMETER_INFO) + 2
    n_paper = sum(info.source == "paper" for info in PARAMETER_INFO.values())
    assert lines[-1].startswith(f"{n_paper} from the paper, {len(PARAMETER_INFO) - n_paper} ")


def test_readme_parameter_table_is_up_to_date():
    """The README's parameter table is exactly the output of `tripod params --markdown`."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    begin = text.index("<!-- BEGIN parameters")
    begin = text.index("\n", begin) + 1
    end = text.index("<!-- END parameters -->")
    assert text[begin:end].strip() == cli.parameter_table(markdown=True), (
        "README.md's parameter table is stale: paste `python -m tripod.cli params --markdown`"
    )


def _readme_section(title: str) -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index(f"\n## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start:end if end >= 0 else None]


def test_readme_starts_with_the_two_quick_start_commands():
    """README: the first section is "Quick start" with exactly `make demo` and `make test`, and
    .ci/run runs that test command."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    first = text[text.index("\n## "):]
    assert first.startswith("\n## Quick start\n")
    block = _readme_section("Quick start").split("```")[1]
    assert block.split("\n", 1)[1].strip().splitlines() == ["make demo", "make test"]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "set -euo pipefail" in ci
    assert [line for line in ci.splitlines() if line.startswith("make ")] == ["make test"]


def test_readme_api_example_runs():
    """The README's minimal API example runs and prints one line per sample, then M at the end."""
    code = _readme_section("Minimal use of the API").split("```python", 1)[1].split("```", 1)[0]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {"__name__": "readme_example"})
    lines = out.getvalue().strip().splitlines()
    assert len(lines) == 6
    assert all(line.startswith("t = ") and "F = [" in line for line in lines[:5])
    end = [float(x) for x in lines[5].split("[")[1].split("]")[0].split()]
    np.testing.assert_allclose(end, [P.xk, P.y0, P.zk], atol=1e-4)


# --------------------------------------------------------------------------------------------
# entry points
# --------------------------------------------------------------------------------------------
def test_python_dash_m_tripod_runs_the_cli(monkeypatch, capsys):
    """`python -m tripod params` (tripod/__main__.py) runs the same CLI and exits 0."""
    monkeypatch.setattr(sys, "argv", ["tripod", "params"])
    with pytest.raises(SystemExit) as exc:
        runpy.run_module("tripod", run_name="__main__", alter_sys=True)
    assert exc.value.code == 0
    assert "stroke" in capsys.readouterr().out


def _console_script() -> Path | None:
    script = Path(sys.executable).parent / ("tripod.exe" if os.name == "nt" else "tripod")
    return script if script.exists() else None


def test_console_script_in_a_subprocess():
    """The installed `tripod` script: JSON on stdout equal to main()'s, the warning on stderr."""
    script = _console_script()
    if script is None:
        if os.environ.get("CI"):
            pytest.fail("the `tripod` console script is not installed next to the interpreter")
        pytest.skip("the `tripod` console script is not installed (pip install -e .)")
    proc = subprocess.run(
        [str(script), "forces", "--model", "reduced", "--tau", "1.0", "--samples", "33", "--json"],
        capture_output=True, text=True, timeout=300, check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "ActuatorLimitWarning" in proc.stderr and "rod speed" in proc.stderr
    obj = json.loads(proc.stdout)
    ref, _ = _forces_json("reduced", 1.0, 33)
    for key in ("t", "l", "ldot", "F"):
        np.testing.assert_allclose(obj[key], ref[key], rtol=1e-12, atol=1e-12, err_msg=key)


# --------------------------------------------------------------------------------------------
# tripod optimize-time
# --------------------------------------------------------------------------------------------
OPTIMIZE_KEYS = ("duration_s", "paper_law_min_tau_s", "margin", "model", "t", "s", "sdot", "l",
                 "ldot", "F", "u")


@functools.lru_cache(maxsize=None)
def _optimize_json(model: str, margin: str) -> dict:
    code, out, err, _ = _run(["optimize-time", "--model", model, "--margin", margin, "--json"])
    assert code == 0, err
    return json.loads(out)


@pytest.mark.parametrize("model", ["reduced", "full"])
def test_optimize_time_json_has_the_durations_and_the_samples(model):
    """The JSON keys of the issue; the samples are SI and consistent: u = (F + s dl/dt) / r,
    every peak within the limits at margin 1, s from 0 to 1 at rest, the move (1.411 s) faster
    than the paper's law at its smallest duration (3.024 s)."""
    obj = _optimize_json(model, "1.0")
    assert set(OPTIMIZE_KEYS) <= set(obj)
    assert obj["model"] == model and obj["margin"] == 1.0
    n = len(obj["t"])
    assert n == 101
    for key in ("l", "ldot", "F", "u"):
        assert np.asarray(obj[key]).shape == (n, 3), key
    F, ldot, u = (np.asarray(obj[k]) for k in ("F", "ldot", "u"))
    np.testing.assert_allclose(u, (F + P.s * ldot) / P.r, rtol=1e-12, atol=1e-12)
    assert np.abs(ldot).max() <= P.v_max and np.abs(F).max() <= P.F_max
    assert np.abs(u).max() <= P.u_max
    assert obj["s"][0] == 0.0 and obj["s"][-1] == 1.0 and obj["sdot"][-1] == 0.0
    assert obj["t"][-1] == pytest.approx(obj["duration_s"])
    assert obj["optimal_duration_s"] < obj["duration_s"] < obj["paper_law_min_tau_s"] / 2.1
    assert obj["paper_law_min_tau_s"] == pytest.approx(3.0242, abs=1e-4)


def test_optimize_time_table_and_margin():
    """The table prints the durations; a smaller margin gives a longer move."""
    code, out, err, _ = _run(["optimize-time", "--model", "reduced", "--margin", "0.9",
                              "--samples", "5"])
    assert code == 0, err
    assert "optimal duration" in out and "paper's law (7) needs tau >=" in out
    assert len([ln for ln in out.splitlines() if ln.strip()[:1].isdigit()]) == 5
    slow = float(out.split("smoothed move ")[1].split(" s")[0])
    assert slow > _optimize_json("reduced", "1.0")["duration_s"] * 1.05


@pytest.mark.parametrize("argv,code,error", [
    (["--margin", "0"], 2, "ParameterError: parameter 'margin' must lie in (0, 1]"),
    (["--margin", "1.5"], 2, "ParameterError: parameter 'margin' must lie in (0, 1]"),
    (["--margin", "nan"], 2, "NonFiniteInputError: parameter 'margin'"),
    (["--margin", "0.2"], 2, "ParameterError: parameter 'margin' = 0.2 must lie in [0.3122, 1]"),
    (["--lift", "nan"], 2, "NonFiniteInputError: parameter 'lift'"),
    (["--lift", "0.5"], 1, "StrokeError: leg 1"),
    (["--motion", "gripper_reorientation"], 2, "geometric path of M"),
])
def test_optimize_time_refuses_bad_input_with_a_named_error(argv, code, error):
    """Bad input: the library's named error on one line of stderr, no traceback, exit 2 for an
    argument (margin, NaN, a motion without a path), 1 for the model (a path leaving the
    workspace); nothing on stdout."""
    got, out, err, _ = _run(["optimize-time", "--model", "reduced", *argv])
    assert got == code, err
    assert error in err and "Traceback" not in err
    assert err.startswith("tripod optimize-time: error: ") and out == ""


def test_optimize_time_full_model_runs_under_30_s_as_a_script():
    """`tripod optimize-time --model full --margin 1.0 --json` as a subprocess, start-up
    included, in under the issue's 30 s (measured 2.1 s on an idle core)."""
    script = _console_script()
    if script is None:
        pytest.skip("the `tripod` console script is not installed (pip install -e .)")
    t0 = time.perf_counter()
    proc = subprocess.run([str(script), "optimize-time", "--model", "full", "--margin", "1.0",
                           "--json"], capture_output=True, text=True, timeout=300, check=False)
    wall = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr
    assert wall < 30.0
    obj = json.loads(proc.stdout)
    assert obj["model"] == "full" and obj["duration_s"] == pytest.approx(1.411, abs=1e-9)


def test_optimize_time_convergence_report():
    """--report convergence: one row per route and grid, the change from the previous grid of
    the same route. On these coarse grids route 1 changes by -0.016 % from 100 to 200 intervals
    and lies 1.9e-4 above route 2 at 200 (its first-order error; ``tripod optimize-time --model
    reduced --report convergence --grids 100 200``): 1e-3 is 5x the larger of the two."""
    code, out, err, _ = _run(["optimize-time", "--model", "reduced", "--report", "convergence",
                              "--grids", "100", "200", "--json"])
    assert code == 0, err
    rows = json.loads(out)
    assert [(r["route"], r["grid"]) for r in rows] == [
        ("reachability", 100), ("reachability", 200), ("transcription", 100), ("transcription", 200)]
    assert rows[0]["change"] is None and rows[2]["change"] is None
    assert abs(rows[1]["change"]) < 1e-3
    assert rows[1]["change"] == pytest.approx(rows[1]["duration_s"] / rows[0]["duration_s"] - 1)
    assert abs(rows[3]["duration_s"] / rows[1]["duration_s"] - 1) < 1e-3


def _fake_closed_loop(threshold: float, calls: list[float]):
    """A stand-in for one closed-loop episode whose RMS error of E rises through 0.05 mm at
    ``threshold`` (linear in the margin); a margin of 0.99 fails outright (NaN scores)."""

    def run(robot, path, margin, controller, window, grid):
        calls.append(margin)
        failed = margin == 0.99
        rms = math.nan if failed else 0.05 * margin / threshold
        return {"controller": controller, "margin": margin, "duration_s": 1.4 / margin,
                "rms_mm": rms, "max_mm": 5 * rms, "rms_M_mm": rms / 2,
                "peak_voltage_V": math.nan if failed else 24 * margin, "peak_force_N": 300.0,
                "saturated_periods": 0, "force_over_rating": 0, "speed_over_rating": 0,
                "failed": failed}

    return run


def test_largest_margin_bisects_to_the_resolution(monkeypatch):
    """largest_margin brackets the requirement between the known passing and failing margins and
    bisects to MARGIN_RESOLUTION: with the RMS crossing 0.05 mm at 0.9137 it returns a passing
    margin within one resolution below it, evaluating only the bisection's margins."""
    calls: list[float] = []
    monkeypatch.setattr(cli, "_closed_loop", _fake_closed_loop(0.9137, calls))
    known = [cli._closed_loop(None, None, m, "c", 0.02, 10) for m in (1.0, 0.9, 0.8)]
    calls.clear()
    best = cli.largest_margin("c", known)
    assert 0.9137 - cli.MARGIN_RESOLUTION <= best["margin"] < 0.9137
    assert best["rms_mm"] < cli.RMS_REQUIREMENT_MM
    assert best["evaluations"] == len(calls) and all(0.9 < m < 1.0 for m in calls)


def test_closed_loop_report_json_is_strict_with_a_failed_episode(monkeypatch):
    """A failed episode's NaN scores are null in the JSON of --report closed-loop (strict JSON,
    no traceback), and the failure counts as not meeting the requirement."""
    monkeypatch.setattr(cli, "_closed_loop", _fake_closed_loop(0.95, []))
    code, out, err, _ = _run(["optimize-time", "--report", "closed-loop", "--margins", "0.99",
                              "0.9", "--controllers", "dob", "--json"])
    assert code == 0, err
    obj = json.loads(out)
    failed = [r for r in obj["rows"] if r["margin"] == 0.99][0]
    assert failed["failed"] and failed["rms_mm"] is None and failed["peak_voltage_V"] is None
    best = obj["largest_margin"][0]
    assert 0.95 - cli.MARGIN_RESOLUTION <= best["margin"] < 0.95

"""The CLI checks every option before computing, stops cleanly on Ctrl-C, reports progress,
and says when a solution is singular (issue 12).

Options that would be rejected are tested with the search replaced by a function that fails
the test if it is called: "up front" means nothing ran. Interruption is tested twice: in
process (a KeyboardInterrupt raised from inside the computation) and with a real SIGINT sent
to a ``python -m sagedu`` subprocess once its progress line shows that it is working.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import sagedu
import sagedu.model.robots as robots
from sagedu.cli import main
from sagedu.errors import FloatOverflowError, Interrupted, InvalidInputError

POSE = ["1.196", "11.83", "2"]
ROOT = Path(__file__).resolve().parents[1]


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture
def no_search(monkeypatch):
    """Any IK or FK search (or figure) fails the test: the options must be refused first."""
    def refuse(*a, **k):
        raise AssertionError("a computation ran although an option was invalid")

    import importlib

    import sagedu.analyses._fk_search
    import sagedu.analyses._ik_search

    for name in ("sagedu.paper.figures", "sagedu.paper._reproduce"):  # where figures() lives
        # imported before the searches are replaced: a module imported while they are would
        # keep `refuse` as its own ik_solutions for the rest of the session
        try:
            module = importlib.import_module(name)
        except ImportError:
            continue
        if callable(getattr(module, "figures", None)):
            monkeypatch.setattr(module, "figures", refuse)
            break
    monkeypatch.setattr(sagedu.analyses._ik_search, "ik_solutions", refuse)
    monkeypatch.setattr(sagedu.analyses._fk_search, "fk_solutions", refuse)


def _usage_error(status, out, err, *fragments):
    assert status == 2, err
    assert out == ""
    assert "Traceback" not in err
    for f in fragments:
        assert f in err, err


# ------------------------------------------------------------------ 1: --dps


@pytest.mark.parametrize("dps", ["5000", "0", "19", "101", "-3", "4.5"])
def test_item1_fold_dps_outside_the_supported_range_is_refused(capsys, no_search, dps):
    status, out, err = run(capsys, "fold", "marionet-crane", "--pose", *POSE, "--along", "x",
                           "--dps", dps)
    _usage_error(status, out, err, "argument --dps")
    if dps.lstrip("-").isdigit():
        assert "outside 20..100" in err and "tested" in err  # says what is supported, why


def test_item1_fold_help_states_the_dps_range(capsys):
    _, out, _ = run(capsys, "fold", "--help")
    assert "20 to 100" in " ".join(out.split())


def test_item1_fold_type_does_not_depend_on_dps(capsys):
    """The certified fold of section III.A.2 is the same point at every precision, so its
    type must be too (the paper: full IK)."""
    types = {}
    for dps in ("40", "50"):
        status, out, _ = run(capsys, "fold", "marionet-crane", "--pose", *POSE, "--along",
                             "x", "--dps", dps, "--json", "--quiet")
        assert status == 0
        folds = json.loads(out)["folds"]
        assert all(f["certified"] for f in folds)
        types[dps] = {f["type"] for f in folds}
    assert types["40"] == types["50"] == {"full IK"}, types


# ------------------------------------------------------------------ 2, 3: --range


def test_item2_fold_range_in_either_order_finds_the_fold(capsys):
    """`--range 1.2 1.19` is the range [1.19, 1.2]: the fold at x = 1.19895... is in it."""
    status, out, err = run(capsys, "fold", "marionet-crane", "--pose", *POSE, "--along", "x",
                           "--range", "1.2", "1.19", "--dps", "20", "--json", "--quiet")
    assert status == 0, err
    folds = json.loads(out)["folds"]
    assert len(folds) == 2
    for f in folds:
        assert f["certified"] and abs(float(f["value"]) - 1.1989510436242692) < 1e-13


@pytest.mark.parametrize("lo, hi, fragment", [
    ("nan", "1.2", "finite number"),
    ("1.1", "inf", "finite number"),
    ("1.196", "1.196", "is empty"),
    ("1.3", "1.4", "does not contain the pose's x = 1.196"),
    ("1.0", "1.1", "does not contain"),
])
def test_item3_fold_bad_range_is_refused_before_any_search(capsys, no_search, lo, hi,
                                                           fragment):
    status, out, err = run(capsys, "fold", "marionet-crane", "--pose", *POSE, "--along", "x",
                           "--range", lo, hi)
    _usage_error(status, out, err, fragment)


# ------------------------------------------------------------------ 4, 5: numbers


@pytest.mark.parametrize("argv, fragment", [
    (["fold", "marionet-crane", "--pose", *POSE, "--along", "x", "--step", "0"],
     "argument --step: '0': must be > 0"),
    (["fold", "marionet-crane", "--pose", *POSE, "--along", "x", "--step", "-0.1"],
     "must be > 0"),
    (["fold", "marionet-crane", "--pose", *POSE, "--along", "x", "--dps", "0"],
     "outside 20..100"),
    (["ik", "marionet-crane", "--pose", *POSE, "--max-length", "nan"], "finite number"),
    (["ik", "marionet-crane", "--pose", *POSE, "--max-length", "-5"], "must be > 0"),
    (["ik", "marionet-crane", "--pose", *POSE, "--max-length", "25", "--no-limit"],
     "not allowed with"),
    (["fold", "marionet-crane", "--pose", *POSE, "--along", "x", "--max-length", "25",
      "--no-limit"], "not allowed with"),
    (["ik", "marionet-crane", "--pose", *POSE, "--max-starts", "0"], "must be >= 1"),
    (["ik", "marionet-crane", "--pose", *POSE, "--time-limit", "-1"], "must be > 0"),
    (["ik", "marionet-crane", "--pose", *POSE, "--seed", "-1"], "integers >= 0"),
    (["ik", "marionet-crane", "--pose", "1.196", "nan", "2"], "finite number"),
    (["fk", "marionet-crane", "--L0", *["10"] * 6, "--max-starts", "0"], "must be >= 1"),
    (["fk", "marionet-crane", "--L0", *["10"] * 6, "--time-limit", "-1"], "must be > 0"),
    (["fk", "marionet-crane", "--L0", *["10"] * 5, "-1"], "must be > 0"),
    (["fk", "marionet-crane", "--L0", *["10"] * 5, "inf"], "finite number"),
])
def test_items4_5_numeric_options_are_checked_up_front(capsys, no_search, argv, fragment):
    status, out, err = run(capsys, *argv)
    _usage_error(status, out, err, fragment)


def test_item5_python_searches_refuse_the_same_values():
    rob = robots.marionet_crane()
    pose = [1.196, 11.83, 2.0]
    for kw in ({"max_length": float("nan")}, {"max_length": -5.0}, {"max_starts": 0},
               {"patience": 0}, {"time_limit": -1.0}):
        with pytest.raises(InvalidInputError):
            sagedu.ik_solutions(rob, pose, **kw)
    with pytest.raises(InvalidInputError, match="max_starts"):
        sagedu.fk_solutions(rob, [10.0] * 6, max_starts=0)


# ------------------------------------------------------------------ 6: overflow


def test_item6_fk_with_huge_lengths_is_an_error_without_warnings(capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any numpy RuntimeWarning fails the test
        status, out, err = run(capsys, "fk", "marionet-crane", "--L0", *["1e300"] * 6)
    _usage_error(status, out, err, "beyond what the float64 FK search can evaluate")
    assert "RuntimeWarning" not in err


def test_item6_irvine_overflow_is_a_project_error_naming_the_function():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(FloatOverflowError, match="irvine: float64 cannot evaluate"):
            sagedu.irvine(1e300, 1e300, 1e300, 1.2e6, 0.079)
        # the inverse problem too, on the compiled and on the numpy path alike: inputs beyond
        # sagedu.model._cable.FLOAT64_INPUT_LIMIT are refused before either runs
        with pytest.raises(FloatOverflowError, match="cable_forces"):
            sagedu.cable_forces(1e300, -1e300, 1e300, 1.2e6, 0.079)
    # the same numbers in mpmath are fine: the limit is float64's, not the model's
    import mpmath

    x, z = sagedu.irvine(mpmath.mpf(1e300), mpmath.mpf(1e300), mpmath.mpf(1e300), 1.2e6,
                         0.079)
    assert mpmath.isfinite(x) and mpmath.isfinite(z)


# ------------------------------------------------------------------ 7, 8: robot files

_CABLES = """
[[cables]]
A = [-3.0, -3.0, 8.0]
B = [-0.1, -0.1, 0.0]
[[cables]]
A = [3.0, -3.0, 8.0]
B = [0.1, -0.1, 0.0]
[[cables]]
A = [3.0, 3.0, 8.0]
B = [0.1, 0.1, 0.0]
"""
_HEAD = '[platform]\nmass = 10.0\n[cable]\nEA = 1e6\nmu = 0.1\n'


def _robot_file(tmp_path, text, name="r.toml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize("value", ['"false"', '"true"', "0", "1"])
def test_item7_suspended_must_be_a_boolean(capsys, tmp_path, value):
    path = _robot_file(tmp_path, f"suspended = {value}\n" + _HEAD + _CABLES)
    status, out, err = run(capsys, "robot", "show", path)
    _usage_error(status, out, err, "suspended must be true or false", path)


def test_item7_a_cable_entered_twice_is_refused(capsys, tmp_path):
    twice = _CABLES + "[[cables]]\nA = [3.0, 3.0, 8.0]\nB = [0.1, 0.1, 0.0]\n"
    path = _robot_file(tmp_path, _HEAD + twice)
    status, out, err = run(capsys, "robot", "show", path)
    _usage_error(status, out, err, "cables 3 and 4 are the same cable")
    status, out, err = run(capsys, "ik", path, "--pose", "0", "0", "2")
    _usage_error(status, out, err, "same cable")


def test_item7_a_shared_anchor_warns_with_the_reason(capsys, tmp_path):
    shared = _CABLES + "[[cables]]\nA = [3.0, 3.0, 8.0]\nB = [-0.1, 0.1, 0.0]\n"
    path = _robot_file(tmp_path, _HEAD + shared)
    status, out, err = run(capsys, "robot", "show", path)
    assert status == 0 and out.startswith("robot r: 4 cables")
    assert err == ("sagedu: warning: cables 3 and 4 share the anchor A = [3.0, 3.0, 8.0]: "
                   "legal, but the robot is degenerate (fewer independent wrenches near that "
                   "anchor)\n")


@pytest.mark.parametrize("head, fragment", [
    ("[platform]\nmass = -1.0\n[cable]\nEA = 1e6\nmu = 0.1\n", "platform mass must be"),
    ("g = 0\n" + _HEAD, "g must be"),
    ("[platform]\nmass = 1.0\n[cable]\nEA = 1e6\nmu = 0.1\nmax_length = -2\n", "max_length"),
    ("suspended = 3\n" + _HEAD, "suspended"),
])
def test_item8_the_file_name_appears_once(capsys, tmp_path, head, fragment):
    path = _robot_file(tmp_path, head + _CABLES, name="negmass.toml")
    status, out, err = run(capsys, "robot", "show", path)
    _usage_error(status, out, err, fragment)
    assert err.count("negmass.toml") == 1, err


def test_item8_constructor_errors_in_a_file_name_it_once(capsys, tmp_path):
    """A check made by Robot() itself (anchor below the platform) gets the name once too."""
    low = _CABLES.replace("8.0]", "-1.0]", 1)
    path = _robot_file(tmp_path, _HEAD + low, name="low.toml")
    status, out, err = run(capsys, "robot", "show", path)
    _usage_error(status, out, err, "not above")
    assert err.count("low.toml") == 1, err


# ------------------------------------------------------------------ 9: irvine's inputs


@pytest.mark.parametrize("k, name", list(enumerate(["Fx", "Fz", "L0", "EA", "mu"])))
@pytest.mark.parametrize("bad", ["100", b"100", True, ["1", 2.0]])
def test_item9_irvine_refuses_strings_and_bools_naming_the_argument(k, name, bad):
    args = [100.0, -50.0, 10.0, 1.2e6, 0.079]
    args[k] = bad
    with pytest.raises(InvalidInputError, match=f"^{name} must be"):
        sagedu.irvine(*args)


def test_item9_irvine_accepts_numbers_of_every_documented_kind():
    import mpmath

    ref = sagedu.irvine(100.0, -50.0, 10.0, 1.2e6, 0.079)
    for Fx in (100, np.float32(100.0), np.array(100.0), mpmath.mpf(100)):
        x, z = sagedu.irvine(Fx, -50.0, 10.0, 1.2e6, 0.079)
        assert abs(float(x) - float(ref[0])) < 1e-6 and abs(float(z) - float(ref[1])) < 1e-6


# ------------------------------------------------------------------ 10: figures --out


def test_item10_figures_out_naming_a_file_is_refused(capsys, tmp_path, no_search):
    f = tmp_path / "taken.png"
    f.write_text("x")
    status, out, err = run(capsys, "figures", "--out", str(f))
    _usage_error(status, out, err, "exists and is not a folder")


@pytest.mark.parametrize("where", ["/proc/nope", "{file}/sub"])
def test_item10_figures_out_that_cannot_be_created_is_refused(capsys, tmp_path, no_search,
                                                              where):
    f = tmp_path / "plain"
    f.write_text("x")
    status, out, err = run(capsys, "figures", "--out", where.format(file=f))
    _usage_error(status, out, err, "cannot create the folder")


# ------------------------------------------------------------------ 11: singular pose


@pytest.fixture(scope="module")
def symmetric_ik():
    import contextlib
    import io

    buf, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
        status = main(["ik", "symmetric-six", "--pose", "0", "0", "2", "--json",
                       "--max-starts", "40", "--quiet"])
    assert status == 0, err.getvalue()
    return json.loads(buf.getvalue())


def test_item11_ik_at_the_symmetric_pose_reports_the_singular_solution(symmetric_ik):
    """Paper section III.A.1: at the symmetric pose the IK solutions are not isolated; the
    equal-tension one has rank J = 3 and rank J_IK = 15. It is reported, flagged singular
    and not certified, instead of "0 solutions"."""
    assert symmetric_ik["solutions"] == []
    sing = symmetric_ik["singular_solutions"]
    assert sing and all(s["singular"] is True and s["certified"] is False for s in sing)
    s = sing[0]
    assert (s["rank_J"], s["rank_J_IK"], s["n_unknowns"]) == (3, 15, 18)
    rob = robots.symmetric_six()
    # equal tensions: every cable carries a sixth of the weight (checked independently:
    # the residual of the IK system at the reported state, and the statics by symmetry)
    np.testing.assert_allclose(s["Fz"], -rob.weight / 6, rtol=1e-10)
    np.testing.assert_allclose(s["Fx"], s["Fx"][0], rtol=1e-10)
    np.testing.assert_allclose(s["L0"], s["L0"][0], rtol=1e-10)
    system = sagedu.ik_system(rob, [0.0, 0.0, 2.0])
    u = system.pack(L0=np.array(s["L0"]), Fx=np.array(s["Fx"]), Fz=np.array(s["Fz"]))
    assert np.max(np.abs(system.residual(u)) / system.equation_scale) < 1e-10
    for other in sing[1:]:
        assert other["rank_J_IK"] < 18


def test_item11_text_output_flags_the_singular_solution(capsys):
    status, out, _ = run(capsys, "ik", "symmetric-six", "--pose", "0", "0", "2",
                         "--max-starts", "3", "--quiet")
    assert status == 0
    first = out.splitlines()[0]
    assert "0 certified IK solution(s) and 1 singular solution(s)" in first
    assert "singular solution 1: NOT certified (rank J = 3, rank J_IK = 15 of 18" in out
    assert "Kantorovich theorem cannot certify it" in out


def test_item11_fk_side_uses_the_same_mechanism(symmetric_ik):
    """The FK search shares the fallback (sagedu.analyses). At the lengths of
    the equal-tension solution J_FK has full rank 24 (sagedu.classify), so from a start next
    to the symmetric pose the fallback reaches an isolated root and certifies it: a root is
    called singular only where the Jacobian is."""
    from sagedu.analyses._solutions import SolutionSet, try_singular

    s = symmetric_ik["singular_solutions"][0]
    assert s["rank_J_FK"] == 24
    rob = robots.symmetric_six()
    system = sagedu.fk_system(rob, s["L0"])
    alpha = sagedu.cable_angles(rob, [0.0, 0.0, 2.0])
    u = system.pack(q=np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0]), Fx=np.array(s["Fx"]),
                    Fz=np.array(s["Fz"]), alpha=alpha)
    start = u + 1e-4 * np.random.default_rng(0).standard_normal(len(u)) * \
        system.unknown_scale(u)
    sols = SolutionSet()
    try_singular(system, start, sols, None)
    assert sols.singular == [] and len(sols) == 1
    assert sols[0].certificate.certified
    np.testing.assert_allclose(sols[0].state["pose"], [0, 0, 2, 0, 0, 0], atol=1e-9)


# ------------------------------------------------------------------ 12: Ctrl-C


def test_item12_interrupted_search_raises_with_the_partial_result():
    """From Python, Ctrl-C propagates (a KeyboardInterrupt) and carries what was found,
    marked partial."""
    def stop_after_3(sols):
        if sols.starts == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt) as info:
        sagedu.ik_solutions(robots.marionet_crane(), [1.196, 11.83, 2.0],
                            progress=stop_after_3)
    exc = info.value
    assert isinstance(exc, Interrupted)
    sols = exc.partial
    assert sols.partial is True and sols.stopped == "interrupted" and sols.starts == 3


def test_item12_reproduce_interrupted_prints_the_rows_done_and_exits_130(capsys,
                                                                        monkeypatch):
    import sagedu.paper._reproduce as rep

    def ctrl_c(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(rep, "_rows_III_A_2", ctrl_c)
    status, out, err = run(capsys, "reproduce", "--only", "III", "--quiet")
    assert status == 130
    assert "III.A.1.rank_J " in out and "III.A.1.rank_J_IK" in out  # completed rows
    assert "III.A.2" not in out
    assert err.endswith("sagedu: interrupted\n") and "Traceback" not in err


def _spawn(*argv, **more_env):
    """``python -m sagedu ARGV`` in a subprocess that does not depend on the machine's speed
    or on what earlier runs cached: its status line from the start, a line every 0.1 s
    (SAGEDU_PROGRESS_DELAY, SAGEDU_PROGRESS_INTERVAL), and no results loaded from the cache
    (SAGEDU_MEMO=0: the work a test interrupts is done, not loaded in milliseconds)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg", SAGEDU_PROGRESS_DELAY="0",
               SAGEDU_PROGRESS_INTERVAL="0.1", SAGEDU_MEMO="0", **more_env)
    # a shell's background job (`pytest ... &`) starts with SIGINT ignored, and Python then
    # installs no KeyboardInterrupt handler: give the child the default, as in a terminal
    return subprocess.Popen([sys.executable, "-m", "sagedu", *argv], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _wait_for(proc, fragment, timeout=240.0) -> list[str]:
    """Read stderr lines until one contains ``fragment``; return those lines."""
    lines = []
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        line = proc.stderr.readline()
        if not line:
            break
        lines.append(line)
        if fragment in line:
            return lines
    proc.kill()
    raise AssertionError(f"no {fragment!r} on stderr: {lines}")


def test_items12_13_sigint_during_fk_stops_it_and_exits_130():
    """A real Ctrl-C (SIGINT) once the search's progress line (stderr, not a terminal) shows
    it working: the partial result is printed, "interrupted", status 130. The complete FK
    search of COGIRO runs thousands of starts (the compiled IK search of the symmetric pose,
    this test's first subject, now ends before its first progress line)."""
    L0 = ["10.48902418", "9.83911826", "10.13475752", "9.68858419", "7.93285224",
          "8.41498472", "8.63657421", "8.66636277"]
    proc = _spawn("fk", "cogiro", "--L0", *L0)
    lines = _wait_for(proc, " certified solution(s)")
    assert "FK search:" in lines[-1] and "coverage" in lines[-1]
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, (out, err)
    assert "stopped: interrupted (partial result)" in out
    assert err.endswith("sagedu: interrupted\n") and "Traceback" not in err


def test_items12_13_sigint_during_reproduce_prints_completed_rows():
    """reproduce reports rows done of rows; Ctrl-C after section III.A.1 prints its rows.

    Section III.A.2 runs on the numpy path (SAGEDU_JIT=0) and computes its branches afresh
    (SAGEDU_MEMO=0): some ten seconds of work after the line "2 of 7 rows done", on any
    machine, however warm its caches (with its results cached it ended in about 2 s, inside
    the default 2 s of silence of the status line, and the test never saw a line to stop on).
    """
    proc = _spawn("reproduce", "--only", "III", SAGEDU_JIT="0")
    _wait_for(proc, "2 of 7 rows done")
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, (out, err)
    assert "III.A.1.rank_J_IK" in out and "III.A.2.fold_x" not in out
    assert "sagedu: interrupted" in err and "Traceback" not in err


# ------------------------------------------------------------------ 13: progress


def test_item13_progress_prints_periodic_lines_when_not_a_terminal():
    import io

    from sagedu.presentation._progress import Progress

    stream = io.StringIO()
    with Progress("job", stream=stream, delay=0.05, interval=0.05) as bar:
        bar.set("3 of 9 rows done")
        # wait for the lines rather than a fixed time: a loaded machine may start the
        # thread late, and the test is about what is printed, not how fast
        t0 = time.monotonic()
        while stream.getvalue().count("\n") < 3 and time.monotonic() - t0 < 30:
            time.sleep(0.05)
    lines = stream.getvalue().splitlines()
    assert len(lines) >= 3 and all(line.startswith("job: 3 of 9 rows done [") for line in lines)
    quiet = io.StringIO()
    with Progress("job", enabled=False, stream=quiet, delay=0.0, interval=0.01) as bar:
        time.sleep(0.1)
    assert quiet.getvalue() == ""


def test_item13_progress_delay_and_interval_from_the_environment(monkeypatch):
    """SAGEDU_PROGRESS_DELAY and SAGEDU_PROGRESS_INTERVAL set the defaults (what the spawned
    commands of these tests use); an explicit argument wins; a bad value is ignored."""
    import io

    from sagedu.presentation._progress import Progress

    monkeypatch.setenv("SAGEDU_PROGRESS_DELAY", "0")
    monkeypatch.setenv("SAGEDU_PROGRESS_INTERVAL", "0.1")
    p = Progress("job", stream=io.StringIO())
    assert (p.delay, p.interval) == (0.0, 0.1)
    assert Progress("job", stream=io.StringIO(), delay=3.0, interval=7.0).delay == 3.0
    monkeypatch.setenv("SAGEDU_PROGRESS_DELAY", "soon")
    monkeypatch.setenv("SAGEDU_PROGRESS_INTERVAL", "-1")
    p = Progress("job", stream=io.StringIO())
    assert (p.delay, p.interval) == (2.0, 5.0)


def test_item13_quiet_turns_progress_off():
    proc = _spawn("ik", "marionet-crane", "--pose", *POSE, "--max-starts", "40", "--quiet")
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0 and err == ""
    assert "certified IK solution(s)" in out


# ------------------------------------------------------------------ 14: help and units


def _subparser(cmd):
    from sagedu.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.choices and cmd in a.choices)
    return sub.choices[cmd]


@pytest.mark.parametrize("cmd", ["ik", "fk", "fold", "reproduce", "figures"])
def test_item14_every_option_and_argument_has_help(capsys, cmd):
    """ROBOT, --seed, --max-starts, --direction, fold --json, --max-length ...: every entry
    of every long command has a help text, and --help prints it."""
    p = _subparser(cmd)
    for action in p._actions:
        assert action.help and action.help.strip(), (cmd, action.dest)
    status, out, _ = run(capsys, cmd, "--help")
    assert status == 0
    if cmd in ("ik", "fk", "fold"):
        assert "a preset name (see 'sagedu robot list') or a .toml/.json robot file" in \
            " ".join(out.split())


def test_item14_text_output_gives_units_and_explains_h(capsys):
    status, out, _ = run(capsys, "ik", "marionet-crane", "--pose", *POSE, "--max-starts",
                         "10", "--quiet")
    assert status == 0
    assert "L0 (m):" in out and "Fx (N):" in out and "Fz (N):" in out
    assert "h: the Kantorovich quantity" in out


# ------------------------------------------------------------------ 15: README


def test_item15_readme_commands_parse_and_timings_name_the_machine():
    """Every command line of the README's CLI section is accepted by the parser as written
    (optional parts in brackets dropped), and the timings say on what machine."""
    import re
    import shlex

    from sagedu.cli import build_parser

    text = (ROOT / "README.md").read_text()
    block = text.split("## Command line", 1)[1].split("```", 2)[1]
    lines = [ln.split("#")[0].strip() for ln in block.splitlines() if ln.startswith("sagedu ")]
    assert len(lines) >= 8
    parser = build_parser()
    for line in lines:
        argv = shlex.split(re.sub(r"\[[^\]]*\]", "", line))[1:]
        parser.parse_args(argv)  # SystemExit (a failing test) if the README is wrong
    timings = text.split("## What sagedu computes for the paper", 1)[1][:600]
    assert "2-core Intel Xeon" in timings and "load average" in timings


@pytest.mark.parametrize(("flags", "hop"), [((), None), (("--hop",), True),
                                            (("--no-hop",), False)])
def test_fk_hop_has_three_states(flags, hop):
    """fk's branch hopping: automatic unless --hop (always) or --no-hop (never) is given."""
    from sagedu.cli import build_parser

    args = build_parser().parse_args(["fk", "cogiro", "--L0", *["10"] * 8, *flags])
    assert args.hop is hop


def _readme_code_lines() -> list[str]:
    """Every line of every fenced code block of the README."""
    import re

    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"^```[^\n]*\n(.*?)^```", text, flags=re.S | re.M)
    return [line for b in blocks for line in b.splitlines()]


def _sagedu_commands(line: str) -> list[list[str]]:
    """The ``sagedu ...`` commands of a shell line (``a && b``, ``.venv/bin/sagedu``), as
    argument lists without the program: a comment, a redirection and the optional parts in
    brackets dropped."""
    import re
    import shlex

    out = []
    for part in line.split("&&"):
        words = shlex.split(re.sub(r"\[[^\]]*\]", "", part.split("#")[0]))
        if not words or Path(words[0]).name != "sagedu":
            continue
        if ">" in words:
            words = words[:words.index(">")]
        out.append(words[1:])
    return out


def test_every_readme_command_parses_and_every_benchmark_it_names_exists():
    """Issue 18 point 6: each number of the README comes with the command that prints it, so
    each command shown must be one the parser accepts as written (``--help``-level: parsed,
    not run), and each benchmark script named must exist."""
    import re

    from sagedu.cli import build_parser

    parser = build_parser()
    commands = [argv for line in _readme_code_lines() for argv in _sagedu_commands(line)]
    assert len(commands) >= 20
    assert ["reproduce"] in commands and ["figures"] in commands  # the quick start's
    for argv in commands:
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # pragma: no cover - the message names the command
            raise AssertionError(f"README: 'sagedu {' '.join(argv)}' does not parse") from exc
        assert callable(args.func), argv
    text = (ROOT / "README.md").read_text()
    scripts = set(re.findall(r"benchmarks/[\w.-]+\.py", text))
    assert "benchmarks/combined_marionet.py" in scripts
    missing = sorted(s for s in scripts if not (ROOT / s).is_file())
    assert not missing, missing

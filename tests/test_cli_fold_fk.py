"""``sagedu fold ROBOT --L0 ...`` is the section IV.A study on any robot file (issue 18 point 7):
the robot as written, ``--range`` compared exactly, ``--above-anchors`` the FK search's domain.

``sagedu fold FILE --L0 ... --along L0_1 --direction -1 --above-anchors --past-anchors`` runs
:func:`sagedu.paper.cogiro_fk_singularities` (the study of ``sagedu reproduce --only IV``) on the
robot of FILE with its own FK search: on a COGIRO robot file it follows the API's branches. The
fast test follows them over a short range (through the first two folds, at 20 digits); the slow
one follows the whole study and compares the 14 branch ends and their folds to every certified
digit.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json

import mpmath
import pytest
from test_cli_evidence import missing_evidence

from sagedu.cli import main
from sagedu.cli._fold import fold_range
from sagedu.errors import InvalidInputError
from sagedu.paper import COGIRO_L0


def _run_json(*argv: str) -> tuple[int, dict]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([*argv, "--json", "--quiet"])
    assert status in (0, 1), err.getvalue()
    return status, json.loads(out.getvalue())


def _json_form(d: dict) -> dict:
    """A dict as the CLI prints it (numpy values converted)."""
    from sagedu.cli._common import json_default

    return json.loads(json.dumps(d, default=json_default))


@pytest.fixture(scope="module")
def cogiro_file(tmp_path_factory):
    """``sagedu robot show cogiro --toml``, written to a file: a robot file as a user has it."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["robot", "show", "cogiro", "--toml"]) == 0
    path = tmp_path_factory.mktemp("robots") / "cogiro.toml"
    path.write_text(out.getvalue())
    return str(path)


# ------------------------------------------------------------------ --range, exactly


def _ns(range_, along="L0_1"):
    return argparse.Namespace(range=range_, along=along)


def test_range_ends_are_compared_exactly_with_the_start_as_written():
    """The issue's case: an end equal to the start as written is inside (compared as floats,
    ``10.48139253488929`` against the exact start, it was refused)."""
    start = "10.48139253488929"
    assert fold_range(_ns(["0.1", start]), start, None, "the starting") == \
        (0.1, 10.48139253488929)
    assert fold_range(_ns([start, "0.1"]), start) == (0.1, 10.48139253488929)
    # exact: an end above the start by less than a float64 ulp is above it all the same
    with pytest.raises(InvalidInputError, match="does not contain the starting L0_1"):
        fold_range(_ns(["0.10000000000000000001", "1"]), "0.1", None, "the starting")
    with pytest.raises(InvalidInputError, match="is empty"):
        fold_range(_ns(["2.50", "2.5"]), "2.5")
    assert fold_range(_ns(None), "2.5", (0.1, 7.5)) == (0.1, 7.5)


def test_past_anchors_follows_the_robot_as_written(monkeypatch, cogiro_file):
    """--past-anchors drops the suspended restriction with Robot.replace: the exact data of
    the file stay (``dataclasses.replace`` re-read the float data, and the folds were
    certified for the float-rounded robot); --above-anchors reaches the FK search."""
    import sagedu.analyses._branch_ends as be
    import sagedu.analyses._fk_search as search
    from sagedu.model.robots import load

    seen = {}

    class Stop(Exception):
        pass

    def fake_search(robot, L0, **kw):
        seen["search"] = kw
        return ["a solution"]

    def fake_follow(solutions, param, direction, bounds, **kw):
        seen.update(kw, param=param, direction=direction, bounds=bounds)
        raise Stop

    monkeypatch.setattr(search, "fk_search", fake_search)
    monkeypatch.setattr(be, "follow_to_ends", fake_follow)
    with pytest.raises(Stop):
        main(["fold", cogiro_file, "--L0", *COGIRO_L0, "--along", "L0_1", "--direction", "-1",
              "--above-anchors", "--past-anchors", "--quiet"])
    assert seen["search"]["above_anchors"] is True
    robot, written = seen["robot"], load(cogiro_file)
    assert robot.suspended is False
    for k in ("A", "B", "EA", "mu"):
        assert (robot.exact[k] == written.exact[k]).all(), k
    assert robot.exact["mass"] == written.exact["mass"]
    assert (seen["param"], seen["direction"]) == ("L0_1", -1)
    assert seen["bounds"] == (0.1, 3.0 * float(COGIRO_L0[0]))
    assert "h" not in seen  # follow_to_ends' own step, as the API's


# ------------------------------------------------------------------ the API's branches


def _study_args(cogiro_file, *more):
    return ["fold", cogiro_file, "--L0", *COGIRO_L0, "--along", "L0_1", "--direction", "-1",
            "--above-anchors", "--past-anchors", *more]


def _without_evidence(obj):
    # and without the wall times (the "followed" entries')
    if isinstance(obj, dict):
        return {k: _without_evidence(v) for k, v in obj.items()
                if k not in ("evidence", "seconds")}
    if isinstance(obj, list):
        return [_without_evidence(v) for v in obj]
    return obj


def _same_branches(cli: dict, api: dict) -> None:
    assert len(cli["branches"]) == len(api["branches"]) == cli["counts"]["fk_solutions"]
    for a, b in zip(cli["branches"], api["branches"], strict=True):
        # evidence may be set by the CLI where the API's dict has none: compare the rest
        a, b = _without_evidence(a), _without_evidence(b)
        assert a == b, (a["index"], a["end"], b["end"])
    assert cli["counts"] == api["counts"]


def test_fold_L0_follows_the_api_branches_on_a_robot_file(cogiro_file):
    """On a short range (L0_1 from the start down to 9.6, through the two folds at
    9.6824734..., 20 digits, no partner chain nor perturbation), the command and
    :func:`sagedu.paper.cogiro_fk_singularities` on the same file end the 14 branches alike.
    The range's upper end is the start as written (accepted: compared exactly)."""
    from sagedu.model.robots import load
    from sagedu.paper import cogiro_fk_singularities

    options = ("--range", "9.6", COGIRO_L0[0], "--dps", "20", "--max-folds", "1",
               "--no-perturb", "--fast")
    _, cli = _run_json(*_study_args(cogiro_file, *options))
    api = cogiro_fk_singularities(COGIRO_L0, robot=load(cogiro_file),
                                  bounds=(9.6, float(COGIRO_L0[0])), dps=20, max_folds=1,
                                  perturb=False, certified=False)
    _same_branches(cli, _json_form(api.to_dict()))
    assert cli["counts"]["fk_solutions"] == 14  # the search beyond the suspended model
    folds = [b for b in cli["branches"] if b["end"] == "fold"]
    assert len(folds) >= 2 and all(b["certified"] for b in folds)
    # every branch end, fold and solution says what backs it (issue 18 point 4)
    assert missing_evidence(cli) == []
    assert all(b["evidence"] == "numerical" for b in cli["branches"] if b["end"] == "range")
    assert {b["evidence"] for b in folds} <= {"proved", "proved_at_point"}


@pytest.mark.slow
def test_fold_L0_is_the_section_IV_study_to_every_certified_digit(cogiro_file):
    """The whole study (some minutes): 14 branches as ``reproduce --only IV``'s, every fold
    certified and equal to the API's (on the preset, robot as written) to every certified
    digit: the digits that both state agree, and each value lies in the other's ball."""
    from sagedu.paper import cogiro_fk_singularities

    status, cli = _run_json(*_study_args(cogiro_file))
    assert status == 0
    api = cogiro_fk_singularities()  # the study of sagedu reproduce --only IV
    assert len(cli["branches"]) == len(api.ends) == 14
    assert cli["counts"] == api.counts()
    for b, e in zip(cli["branches"], api.ends, strict=True):
        assert b["end"] == e.end
        if e.fold is None:
            continue
        f = e.fold
        assert b["certified"] and f.certified and b["digits"] == f.digits
        assert b["value"] == f.value_string
        with mpmath.workdps(80):
            assert abs(mpmath.mpf(b["value"]) - f.value) <= mpmath.mpf(10) ** (2 - f.digits)

"""The solver commands of the ``sagedu`` CLI: ik, fk, fold, reproduce, figures.

Each test runs :func:`sagedu.cli.main` in-process and reads what it printed, as a user of the
command would. The numbers checked are those of the paper's section III.A (MARIONET-CRANE at
(1.196, 11.83, 2), R = I) and are explained in tests/test_singularity.py; here they show that
the command reports them.
"""

from __future__ import annotations

import json

import mpmath
import pytest
from _helpers_solvers import marionet_independent_fold

from sagedu.cli import main

POSE = ["1.196", "11.83", "2"]


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture(scope="module")
def ik_json():
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = main(["ik", "marionet-crane", "--pose", *POSE, "--json"])
    assert status == 0
    return json.loads(buf.getvalue())


def test_ik_json_reports_the_papers_two_certified_solutions(ik_json):
    """Paper section III.A.2: 2 IK solutions with L0 <= 25 m; each certified, with its
    radius and digits, and the search says how many starts it used."""
    assert ik_json["robot"] == "marionet-crane"
    sols = ik_json["solutions"]
    assert len(sols) == 2
    for s in sols:
        assert s["certified"] is True
        assert len(s["L0"]) == len(s["Fx"]) == len(s["Fz"]) == 6
        assert max(s["L0"]) <= 25.0
        assert 0 < s["radius"] < 1e-10 and s["digits"] >= 10
    assert ik_json["starts"] > 0 and ik_json["seconds"] > 0


def test_fk_json_recovers_the_pose_of_an_ik_solution(capsys, ik_json):
    """The FK at the lengths of an IK solution has that IK's pose among its solutions."""
    L0 = [repr(v) for v in ik_json["solutions"][0]["L0"]]
    status, out, _ = run(capsys, "fk", "marionet-crane", "--L0", *L0, "--max-starts", "6",
                         "--json")
    assert status == 0
    data = json.loads(out)
    poses = [s["pose"] for s in data["solutions"]]
    assert any(abs(p["x"] - 1.196) < 1e-8 and abs(p["y"] - 11.83) < 1e-8
               and abs(p["z"] - 2.0) < 1e-8 for p in poses), poses
    assert all(s["certified"] for s in data["solutions"])


def test_fk_wrong_number_of_lengths_is_an_error(capsys):
    status, _, err = run(capsys, "fk", "marionet-crane", "--L0", "10", "11")
    assert status == 2
    assert "L0 must have 6 values" in err


def test_fold_json_gives_the_certified_fold_of_section_III_A_2(capsys):
    """The fold at x_g = 1.19895104362426953539... (paper: 1.1989510436242703461), equal to
    25 digits to an independent computation on the robot and pose as written, >= 30 certified
    digits, type full IK, |J| ~ 0.085387."""
    status, out, _ = run(capsys, "fold", "marionet-crane", "--pose", *POSE, "--along", "x",
                         "--json")
    assert status == 0
    folds = json.loads(out)["folds"]
    assert len(folds) == 2  # one from each IK solution: the two branches meet there
    x_ind = marionet_independent_fold()[0]
    for f in folds:
        assert f["parameter"] == "x"
        assert f["value"].startswith("1.1989510436242")
        # the independent 30-digit computation on the same decimals (_helpers_solvers)
        with mpmath.workdps(40):
            assert abs(mpmath.mpf(f["value"]) - x_ind) < mpmath.mpf(10) ** -25
        assert f["digits"] >= 30 and f["certified"] is True and f["radius"] < 1e-30
        assert f["type"] == "full IK"
        assert abs(f["det_J"] - 0.085387) < 1e-5


def test_fold_reports_a_branch_that_does_not_fold_and_invents_nothing(capsys):
    """Within [1.0, 1.198] no branch folds (the fold is at 1.19895...): exit status 1, a
    message, no fold. (The range must contain the pose's x = 1.196: issue 12.)"""
    status, out, err = run(capsys, "fold", "marionet-crane", "--pose", *POSE, "--along", "x",
                           "--range", "1.0", "1.198", "--json")
    assert status == 1
    data = json.loads(out)
    assert data["folds"] == []
    assert "no fold" in err


def test_fold_rejects_a_coordinate_that_is_not_a_pose_coordinate(capsys):
    status, _, err = run(capsys, "fold", "marionet-crane", "--pose", *POSE, "--along", "w")
    assert status == 2
    # --along also takes L0_i (with --L0): the message names both kinds
    assert "argument --along: 'w'" in err and "(x, y, z, roll, pitch, yaw)" in err


def test_ik_pose_above_the_anchors_is_an_error(capsys):
    status, _, err = run(capsys, "ik", "marionet-crane", "--pose", "1.196", "11.83", "20")
    assert status == 2
    assert "above its anchor" in err


def test_reproduce_json_rows_for_section_III_A_1(capsys):
    """Paper section III.A.1: rank J = 3 and rank J_IK = 15 at the symmetric pose."""
    status, out, _ = run(capsys, "reproduce", "--only", "III.A.1", "--json")
    assert status == 0
    rows = {r["id"]: r for r in json.loads(out)["rows"]}
    assert rows["III.A.1.rank_J"]["computed"] == 3 and rows["III.A.1.rank_J"]["agrees"]
    assert rows["III.A.1.rank_J_IK"]["computed"] == 15 and rows["III.A.1.rank_J_IK"]["agrees"]


def test_reproduce_unknown_section_is_an_error(capsys):
    status, _, err = run(capsys, "reproduce", "--only", "V")
    assert status == 2
    assert "unknown section" in err


def test_figures_writes_the_papers_figures(capsys, tmp_path, monkeypatch):
    import sagedu.paper.figures
    from sagedu.paper._paper import cogiro_fk_study

    # Fig. 5 and 6 from the short form of section IV's experiment (the whole one takes
    # minutes: it runs in tests/test_section_iv.py's slow test)
    monkeypatch.setattr(sagedu.paper.figures, "cogiro_fk_singularities",
                        lambda: cogiro_fk_study(short=True))
    status, out, _ = run(capsys, "figures", "--out", str(tmp_path))
    assert status == 0
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == ["fig3_det_JIK_det_J.png", "fig4_L0_1_branches.png",
                     "fig4_right_cross_section.png", "fig5_cogiro_fk_singularity.png",
                     "fig6_cond_J_IK.png"]
    assert all((tmp_path / f).stat().st_size > 10_000 for f in files)

"""Every solution and branch end the commands show carries its stability (issue 20, items 2-3).

``sagedu ik`` / ``fk`` print each solution's verdict (:attr:`sagedu.Solution.stability`,
:func:`sagedu.analyses.stability`) and carry it in ``--json`` (``"stability"``: ``stable``,
``index``, ``eigenvalues``, ``evidence`` ...); ``sagedu fold`` gives each branch its verdict at
the start, just before its end, at its end (a fold) and just past it
(:func:`sagedu.analyses.branch_stability`).

The issue's "Done when": ``sagedu fk cogiro --L0 <COGIRO_L0> --above-anchors --json`` reports
the index of each of its 14 solutions; exactly one is stable, the reference pose (1, 0, 2);
the others have index 1 to 3 (MoorPy's count, checked against MoorPy in
tests/test_stability.py). The COGIRO FK search (about 13 s) runs once, through the command;
the text run and the FK form of ``fold`` reuse its SolutionSet (the same search: same robot,
lengths, seed and budget), so that only their own work is repeated.
"""

from __future__ import annotations

import contextlib
import io
import json
import pickle

import numpy as np
import pytest

from sagedu.cli import main
from sagedu.evidence import EVIDENCE
from sagedu.paper import COGIRO_L0

POSE = ["1.196", "11.83", "2"]  # MARIONET-CRANE, paper section III.A.2
FK_ARGS = ["fk", "cogiro", "--L0", *COGIRO_L0, "--above-anchors"]
# the FK form of fold over a short range: through the pair of folds at L0_1 = 9.68247...
FOLD_FK_ARGS = ["fold", "cogiro", "--L0", *COGIRO_L0, "--along", "L0_1", "--direction", "-1",
                "--above-anchors", "--past-anchors", "--range", "9.6", COGIRO_L0[0],
                "--dps", "20", "--max-folds", "1", "--no-perturb"]


def _main(*argv: str) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([*argv, "--quiet"])
    assert status in (0, 1), err.getvalue()
    return status, out.getvalue()


def _check_entry(d: dict, proved: bool = False) -> None:
    """The types of one ``stability`` entry (:func:`sagedu.analyses.stability_dict`)."""
    assert d["stable"] in (True, False, None)
    assert d["evidence"] in EVIDENCE and (d["evidence"] == "proved" or not proved)
    if d["stable"] is None:
        assert d["index"] is None and d["verdict"] == "undecided"
    else:
        assert isinstance(d["index"], int) and (d["index"] == 0) == d["stable"]
    assert len(d["eigenvalues"]) == 6 and all(isinstance(v, float) for v in d["eigenvalues"])
    assert d["eigenvalues"] == sorted(d["eigenvalues"])
    if d["index"] is not None:  # the index counts the negative eigenvalues
        assert sum(v < 0 for v in d["eigenvalues"]) == d["index"]
    lo, hi = d["smallest"]
    assert lo <= hi and d["length"] > 0
    if d["bounds"] is not None:
        assert all(a <= b for a, b in d["bounds"])


@pytest.fixture(scope="module")
def cogiro_fk():
    """``sagedu fk cogiro --L0 ... --above-anchors --json``, and the SolutionSet it printed."""
    import sagedu.analyses._fk_search as search

    seen = {}
    real = search.fk_search

    def keep(*args, **kwargs):
        seen["sols"] = real(*args, **kwargs)
        return seen["sols"]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(search, "fk_search", keep)
        status, out = _main(*FK_ARGS, "--json")
    assert status == 0
    return json.loads(out), seen["sols"]


@pytest.fixture
def same_search(monkeypatch, cogiro_fk):
    """The COGIRO search's result for the commands that run it again (module docstring)."""
    import sagedu.analyses._fk_search as search

    sols = cogiro_fk[1]
    monkeypatch.setattr(search, "fk_search", lambda robot, L0, **kw: sols)
    return sols


# ------------------------------------------------------------------ ik


def test_ik_json_and_text_give_each_solution_its_verdict():
    """MARIONET-CRANE at (1.196, 11.83, 2) (section III.A.2; issue item 6's question): both
    IK solutions are stable, proved (smallest scaled eigenvalue about 238 N/m: the two differ
    only in the slack cables 3 and 6, which add almost no stiffness)."""
    _, out = _main("ik", "marionet-crane", "--pose", *POSE, "--json")
    sols = json.loads(out)["solutions"]
    assert len(sols) == 2
    for s in sols:
        st = s["stability"]
        _check_entry(st, proved=True)
        assert st["stable"] is True and st["index"] == 0
        assert 200 < st["smallest"][0] <= st["smallest"][1] < 300
    _, text = _main("ik", "marionet-crane", "--pose", *POSE)
    lines = text.splitlines()
    verdicts = [line for line in lines if line.startswith("  stability: ")]
    assert len(verdicts) == 2
    assert all(line.startswith("  stability: stable (proved), smallest scaled eigenvalue ")
               for line in verdicts), text
    # each verdict follows its solution's line
    assert all(lines[lines.index(v) - 1].startswith("solution ") for v in verdicts)


def test_ik_singular_solutions_carry_a_numerical_verdict():
    """The symmetric pose of section III.A.1: its IK roots are not isolated (rank J_IK 15 of
    18), never certified; their verdict is the float64 one, labelled numerical."""
    _, out = _main("ik", "symmetric-six", "--pose", "0", "0", "2", "--json")
    data = json.loads(out)
    entries = data["solutions"] + data["singular_solutions"]
    assert data["singular_solutions"]
    for s in entries:
        _check_entry(s["stability"])
    assert all(s["stability"]["evidence"] == "numerical" for s in data["singular_solutions"])


def test_the_verdict_is_the_same_from_the_ik_and_the_fk_system():
    """One equilibrium, two systems: MARIONET-CRANE's first IK solution and the FK solution at
    its lengths with its pose have the same stiffness K, so the same verdict and eigenvalues
    (to 1e-6 relative: two certified float64 roots of one equilibrium)."""
    _, out = _main("ik", "marionet-crane", "--pose", *POSE, "--json")
    ik = json.loads(out)["solutions"][0]
    _, out = _main("fk", "marionet-crane", "--L0", *[repr(v) for v in ik["L0"]],
                   "--max-starts", "6", "--no-hop", "--json")
    fk = [s for s in json.loads(out)["solutions"]
          if abs(s["pose"]["x"] - 1.196) < 1e-8 and abs(s["pose"]["y"] - 11.83) < 1e-8]
    assert len(fk) == 1
    a, b = ik["stability"], fk[0]["stability"]
    assert a["index"] == b["index"] == 0 and b["evidence"] == "proved"
    assert np.allclose(a["eigenvalues"], b["eigenvalues"], rtol=1e-6)


# ------------------------------------------------------------------ fk: the "Done when"


def test_fk_cogiro_json_reports_each_index_and_one_stable_solution(cogiro_fk):
    """14 solutions, each with a proved index equal to :func:`sagedu.analyses.stability` of
    the API's solution (computed afresh); exactly one stable, at the reference pose (1, 0, 2)
    (to 1e-6 m: the certified root's float64 centre), the others of index 1 to 3."""
    from sagedu.analyses import stability

    data, sols = cogiro_fk
    entries = data["solutions"]
    assert len(entries) == len(sols) == 14
    for d, s in zip(entries, sols, strict=True):
        _check_entry(d["stability"], proved=True)
        api = stability(s)
        assert d["stability"]["index"] == api.index and d["stability"]["stable"] == api.stable
        assert d["stability"]["eigenvalues"] == [float(v) for v in api.eigenvalues]
    stable = [d for d in entries if d["stability"]["stable"]]
    assert len(stable) == 1
    p = stable[0]["pose"]
    assert np.allclose([p["x"], p["y"], p["z"]], [1.0, 0.0, 2.0], atol=1e-6)
    assert sorted({d["stability"]["index"] for d in entries if d not in stable}) == [1, 2, 3]


def test_fk_text_shows_each_verdict(same_search):
    _, text = _main(*FK_ARGS)
    verdicts = [line for line in text.splitlines() if line.startswith("  stability: ")]
    assert len(verdicts) == 14
    assert sum(line.startswith("  stability: stable (proved)") for line in verdicts) == 1
    assert sum(line.startswith("  stability: unstable, index ") for line in verdicts) == 13
    assert "stability: of the equilibrium (stable: the stiffness K is positive definite" in text


# ------------------------------------------------------------------ fold, both forms


def test_fold_ik_form_gives_each_branch_its_start_and_end_verdicts():
    """MARIONET-CRANE's two IK branches in x_g fold at 1.198951... where J_IK is singular,
    not K: the verdict at the fold is decided (stable, proved on the fold's certified box),
    as at the start and on both sides."""
    _, out = _main("fold", "marionet-crane", "--pose", *POSE, "--along", "x", "--dps", "20",
                   "--json")
    folds = json.loads(out)["folds"]
    assert len(folds) == 2
    for f in folds:
        st = f["stability"]
        assert st["start"]["at"] == "start solution" and st["end"]["at"] == "fold"
        assert st["before_end"]["at"].startswith("last regular point before the fold")
        for key in ("start", "before_end", "end", "past_end"):
            _check_entry(st[key])
        assert st["start"]["evidence"] == st["end"]["evidence"] == "proved"
        assert st["index_start"] == st["index_end"] == st["end"]["index"] == 0
        assert st["before_end"]["parameter"] < float(f["value"][:12])
        assert st["end"]["parameter"] == pytest.approx(float(f["value"]), abs=1e-15)
    _, text = _main("fold", "marionet-crane", "--pose", *POSE, "--along", "x", "--dps", "20")
    lines = [line for line in text.splitlines() if line.startswith("  stability: ")]
    assert len(lines) == 2
    assert all("start stable (proved)" in line and "at the fold stable (proved)" in line
               for line in lines), text


def test_fold_fk_form_gives_each_branch_end_its_verdict(same_search):
    """COGIRO from its 14 solutions, L0_1 down to 9.6 (section IV.A over a short range): the
    two branches of the pair ending at the fold L0_1 = 9.68247340569... have there an
    undecided verdict (K singular) whose eigenvalue nearest zero is enclosed in a ball about
    0 below 1e-3 N/m (the fold is certified to 20 digits); before and past the fold the
    index differs by one (a saddle-node), and the other eigenvalues' signs are proved at the
    fold; the other branches end at the range with the index
    they start with. Branch 2 (the reference pose) stays stable."""
    status, out = _main(*FOLD_FK_ARGS, "--json")
    data = json.loads(out)
    branches = data["branches"]
    assert len(branches) == 14
    folds = [b for b in branches if b["end"] == "fold"]
    assert len(folds) == 2 and all(b["certified"] for b in folds)
    for b in branches:
        st = b["stability"]
        _check_entry(st["start"], proved=True)
        _check_entry(st["before_end"])
        _check_entry(st["end"])
        assert st["index_start"] == st["start"]["index"]
        assert st["index_end"] == st["before_end"]["index"]
        if b["end"] == "fold":
            lo, hi = st["end"]["nearest_zero"]
            assert st["end"]["at"] == "fold" and st["end"]["stable"] is None
            assert lo <= 0 <= hi and hi - lo < 1e-3
            _check_entry(st["past_end"])
            assert abs(st["past_end"]["index"] - st["before_end"]["index"]) == 1
            # the other five eigenvalues' signs, proved on the fold's box: the eigenvalue
            # through zero is the only one that changes sign
            signs = st["end"]["eigenvalue_signs"]
            assert signs["undecided"] == 1 and signs["evidence"] == "proved"
            assert signs["negative"] == min(st["past_end"]["index"], st["before_end"]["index"])
            assert st["before_end"]["parameter"] > st["end"]["parameter"]
        else:
            assert st["end"]["at"] == "last point" and st["past_end"] is None
            assert st["index_end"] == st["index_start"]
    ref = [b for b in branches if b["stability"]["stable_start"]]
    assert len(ref) == 1 and ref[0]["stability"]["stable_end"] is True
    _, text = _main(*FOLD_FK_ARGS)
    lines = [line for line in text.splitlines() if line.startswith("  stability: start ")]
    assert len(lines) == 14
    assert sum("at the fold undecided" in line and "past the fold" in line
               and "; the others " in line for line in lines) == 2


# ------------------------------------------------------------------ the cached verdict


def test_the_verdict_is_computed_once_and_not_pickled():
    """A result's pickle (the results cache, a Dask worker's input, a memo key) is the same
    before and after its verdict was computed; a loaded solution computes it again, equal."""
    from sagedu import memo
    from sagedu.analyses import Solution
    from sagedu.paper import symmetric_fk
    from sagedu.solvers import certify

    robot, fk, u = symmetric_fk()
    sol = Solution(u, fk, certify(fk, u))
    before, key = pickle.dumps(sol, protocol=4), memo.key(len, (sol,), {})
    first = sol.stability
    assert sol.stability is first  # once per object
    assert pickle.dumps(sol, protocol=4) == before and memo.key(len, (sol,), {}) == key
    loaded = pickle.loads(before)
    assert "_stability" not in vars(loaded) and loaded.stability == first
    assert loaded.to_dict()["stability"] == sol.to_dict()["stability"]

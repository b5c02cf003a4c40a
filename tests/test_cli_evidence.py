"""Every claim in the CLI's JSON says what backs it (issue 18, point 4): an ``evidence`` key,
one of the four labels of :mod:`sagedu.evidence`, on each solution, singular solution, fold,
branch end, rank/type and ``reproduce`` row; and the text output says it in words.

The JSON is walked recursively: every dict that is an entry of a list of solutions, folds,
branches or rows, or that states a claim (a ``certified``, ``rank`` or ``type`` key), must
carry the key. The solutions' and the branch ends' keys come from their ``to_dict()``
(:mod:`sagedu.analyses`) where it states one, else from what the CLI reads on the object (a
certified solution or fold: proved); the rows are :mod:`sagedu.paper`'s own.
"""

from __future__ import annotations

import contextlib
import io
import json

import pytest

from sagedu.cli import main
from sagedu.evidence import EVIDENCE

#: Lists whose entries are claims.
ENTRIES = ("solutions", "singular_solutions", "folds", "branches", "rows", "ends")
#: Keys that make a dict a claim.
CLAIMS = ("certified", "rank", "type")


def _json(*argv: str) -> dict:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([*argv, "--json", "--quiet"])
    assert status in (0, 1), err.getvalue()
    return json.loads(out.getvalue())


def missing_evidence(obj, path: str = "$", entry: bool = False) -> list[str]:
    """The paths of the claims in ``obj`` without a valid ``evidence``."""
    bad = []
    if isinstance(obj, dict):
        if entry or any(k in obj for k in CLAIMS):
            if obj.get("evidence") not in EVIDENCE:
                bad.append(f"{path}: evidence {obj.get('evidence')!r}")
        for k, v in obj.items():
            if isinstance(v, list) and k in ENTRIES:
                for i, x in enumerate(v):
                    bad += missing_evidence(x, f"{path}.{k}[{i}]", entry=isinstance(x, dict))
            else:
                bad += missing_evidence(v, f"{path}.{k}")
    elif isinstance(obj, list):
        for i, x in enumerate(obj):
            bad += missing_evidence(x, f"{path}[{i}]")
    return bad


def test_the_walk_finds_a_claim_without_evidence():
    ok = {"solutions": [{"certified": True, "evidence": "proved"}], "evidence": "searched"}
    assert missing_evidence(ok) == []
    assert missing_evidence({"rows": [{"id": "x"}]}) == ["$.rows[0]: evidence None"]
    assert missing_evidence({"a": {"b": [{"type": "full IK", "evidence": "sure"}]}}) == \
        ["$.a.b[0]: evidence 'sure'"]


@pytest.mark.parametrize("argv", [
    ("ik", "symmetric-six", "--pose", "0", "0", "2"),
    ("ik", "marionet-crane", "--pose", "1.196", "11.83", "2"),
    ("fold", "marionet-crane", "--pose", "1.196", "11.83", "2", "--along", "x"),
    ("reproduce", "--only", "III"),
], ids=["ik-symmetric", "ik-marionet", "fold-marionet", "reproduce-III"])
def test_every_claim_in_the_json_carries_evidence(argv):
    data = _json(*argv)
    assert missing_evidence(data) == []


def test_the_search_says_its_count_is_a_searched_result():
    data = _json("ik", "marionet-crane", "--pose", "1.196", "11.83", "2", "--max-starts", "20")
    assert data["evidence"] == "searched"


def test_reproduce_rows_state_their_evidence_in_json_and_in_words(capsys):
    """III.A.1 is computed at the symmetric pose, which cannot be certified: proved at a point
    at best; the count of IK solutions is what the search found; the fold's location is a
    Kantorovich ball (proved); a value evaluated at its centre is numerical."""
    rows = {r["id"]: r for r in _json("reproduce", "--only", "III")["rows"]}
    assert rows["III.A.1.rank_J"]["evidence"] in ("proved_at_point", "numerical")
    assert rows["III.A.1.rank_J_IK"]["evidence"] in ("proved_at_point", "numerical")
    assert rows["III.A.2.ik_solutions"]["evidence"] == "searched"
    assert rows["III.A.2.fold_x"]["evidence"] == "proved"
    assert rows["III.A.2.fold_det_J"]["evidence"] == "numerical"
    assert main(["reproduce", "--only", "III.A.1", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "evidence: proved at a computed point (not about the true solution)" in out or \
        "evidence: numerical" in out


def test_fold_text_says_the_evidence_in_words(capsys):
    assert main(["fold", "marionet-crane", "--pose", "1.196", "11.83", "2", "--along", "x",
                 "--dps", "20", "--quiet"]) == 0
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if line.startswith("branch ")]
    assert len(lines) == 2
    assert all("evidence: proved (on a certified enclosure of the true solution)" in line
               for line in lines), out


def test_ik_text_says_the_evidence_in_words(capsys):
    assert main(["ik", "marionet-crane", "--pose", "1.196", "11.83", "2", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "no other solution found in " in out and "; evidence: searched (" in out
    sols = [line for line in out.splitlines() if line.startswith("solution ")]
    assert len(sols) == 2 and all("evidence: proved (" in line for line in sols)

"""The notebooks say what backs their claims, in the package's own words (issue 18, point 4).

Each notebook from 02 to 07 shows solutions, folds, types, paths or negative results; at least
one of its checked cells (``# NBVAL_CHECK_OUTPUT``, compared by nbval on every run) must print
the evidence of such a result with :func:`sagedu.evidence.describe`, and the stored output must
be the words ``describe`` gives now (a stale output would fail nbval, this says which notebook
lost its evidence lines). Notebooks are read as JSON: nothing is executed here.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sagedu.evidence import EVIDENCE, describe

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"

#: which labels each notebook's checked outputs must state, at least
EXPECTED = {
    "02_kinematics.ipynb": {"proved", "searched"},
    "03_singularity_types.ipynb": {"proved_at_point", "numerical"},
    "04_marionet_ik_singularity.ipynb": {"proved", "searched", "numerical"},
    "05_certification.ipynb": set(EVIDENCE),
    "06_cogiro_fk_singularity.ipynb": {"proved"},
    "07_workspace_and_beyond.ipynb": {"proved", "numerical", "searched"},
}


def _checked_text(path: Path) -> str:
    """The stored text outputs of the notebook's checked cells, joined."""
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    out = []
    for c in cells:
        if c["cell_type"] != "code" or "NBVAL_CHECK_OUTPUT" not in "".join(c["source"]):
            continue
        for o in c.get("outputs", []):
            text = o.get("text") or o.get("data", {}).get("text/plain", "")
            out.append("".join(text))
    return "\n".join(out)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_checked_outputs_state_the_evidence(name: str) -> None:
    text = _checked_text(NOTEBOOKS / name)
    missing = sorted(label for label in EXPECTED[name] if describe(label) not in text)
    assert not missing, f"{name}: no checked output says {missing} in words"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_notebook_calls_describe(name: str) -> None:
    cells = json.loads((NOTEBOOKS / name).read_text(encoding="utf-8"))["cells"]
    sources = "".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
    assert "from sagedu.evidence import" in sources and "describe(" in sources

"""derivations/: equations.tex is what export_latex.py writes from sagedu.model._symbolic today."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import sympy

import sagedu.model._latex as latex
import sagedu.model._symbolic as symbolic

DERIVATIONS = Path(__file__).resolve().parent.parent / "derivations"
TEX = DERIVATIONS / "equations.tex"


def test_equations_tex_is_up_to_date():
    text = TEX.read_text()
    made_with = re.search(r"^% SymPy (\S+)$", text, re.M)
    assert made_with, "equations.tex names the SymPy version that printed it"
    if made_with.group(1) != sympy.__version__:
        pytest.skip(f"equations.tex was printed by SymPy {made_with.group(1)}, "
                    f"this is {sympy.__version__}: LaTeX printing may differ")
    assert text == latex.document(), (
        "derivations/equations.tex is stale: run python derivations/export_latex.py")


def test_document_has_every_block_in_both_parameterisations():
    text = latex.document()
    for name in symbolic.paper_blocks():
        assert text.count(latex.piece(name) + " &=") == 2, name
    assert text.count(r"\begin{align*}") == text.count(r"\end{align*}") == len(latex.sections())
    assert "_i_" not in text and "^{s}^" not in text  # no double sub/superscripts


def test_export_latex_check_and_write(tmp_path):
    script = DERIVATIONS / "export_latex.py"
    out = tmp_path / "eq.tex"
    run = [sys.executable, str(script), "-o", str(out)]
    stale = subprocess.run([*run, "--check"], capture_output=True, text=True, check=False)
    assert stale.returncode == 1 and "out of date" in stale.stderr
    subprocess.run(run, check=True, capture_output=True)
    assert out.read_text() == latex.document()
    fresh = subprocess.run([*run, "--check"], capture_output=True, text=True, check=False)
    assert fresh.returncode == 0

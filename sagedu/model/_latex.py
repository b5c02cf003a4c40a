"""LaTeX of the paper's equations, printed from the SymPy expressions of :mod:`sagedu.model`.

One source for both readers of the derivations: the notebook
``derivations/irvine_and_jacobians.ipynb`` displays these pieces, and
``derivations/export_latex.py`` writes them to ``derivations/equations.tex``
(:func:`document`). Nothing here re-derives anything: every formula is ``sympy.latex`` of an
expression the numerical code is generated from.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "BLOCK_SYMBOLS",
    "piece",
    "Section",
    "latex",
    "show",
    "sections",
    "document",
    "ASSEMBLY_IK",
    "ASSEMBLY_FK",
    "ASSEMBLY_FK_PRINTED",
    "PER_CABLE_ASSEMBLY",
]

#: LaTeX symbol of each key of :func:`sagedu.model.paper_blocks`.
BLOCK_SYMBOLS = {
    "A'": r"\mathbf{A}'",
    "B1": r"\mathbf{B}_1",
    "B2": r"\mathbf{B}_2",
    "C1": r"\mathbf{C}_1",
    "C2": r"\mathbf{C}_2",
    "C3": r"\mathbf{C}_3",
    "C1^alpha": r"\mathbf{C}_1^{\alpha}",
    "C1^s": r"\mathbf{C}_1^{s}",
    "C2^s": r"\mathbf{C}_2^{s}",
    "C3^s": r"\mathbf{C}_3^{s}",
    "B^s": r"\mathbf{B}^{s}",
}

#: The IK Jacobian of section III, rows (E_I, E_s), columns (L0, Theta_p1, Theta_p2).
ASSEMBLY_IK = (r"\mathbf{J}_{\mathrm{IK}} = \begin{pmatrix} \mathbf{A}' & \mathbf{C}_1 & "
               r"\mathbf{C}_2 \\ \mathbf{0}_{6 \times n} & \mathbf{C}_1^{s} & \mathbf{C}_2^{s}"
               r" \end{pmatrix}")
#: Eq. 7 as sagedu computes it, rows (E_I, E_alpha, E_s), columns (W, Theta_p1..3).
ASSEMBLY_FK = (r"\mathbf{J}_{\mathrm{FK}} = \begin{pmatrix} \mathbf{B}_1 & \mathbf{C}_1 & "
               r"\mathbf{C}_2 & \mathbf{C}_3 \\ \mathbf{B}_2 & \mathbf{0}_{n \times n} & "
               r"\mathbf{0}_{n \times n} & \mathbf{C}_1^{\alpha} \\ \mathbf{B}^{s} & "
               r"\mathbf{C}_1^{s} & \mathbf{C}_2^{s} & \mathbf{C}_3^{s} \end{pmatrix}")
#: Eq. 7 as printed in the paper (second block row mistyped, B^s missing).
ASSEMBLY_FK_PRINTED = (r"\begin{pmatrix} \mathbf{B}_1 & \mathbf{C}_1 & \mathbf{C}_2 & "
                       r"\mathbf{C}_3 \\ \mathbf{B}_2 & \mathbf{0}_{n \times 2n} & "
                       r"\mathbf{C}_1^{s} & \mathbf{C}_2^{s} \\ \mathbf{0}_{6 \times 6} & "
                       r"\mathbf{C}_1^{s} & \mathbf{C}_2^{s} & \mathbf{C}_3^{s} \end{pmatrix}")
#: How the robot's blocks are made of the per-cable pieces (index i: cable i).
PER_CABLE_ASSEMBLY = [
    (r"\mathbf{A}', \mathbf{C}_1, \mathbf{C}_2, \mathbf{C}_3",
     r"\operatorname{blockdiag}(\text{2 x 1 piece of cable } 1, \dots, "
     r"\text{cable } n) \quad (2n \times n)"),
    (r"\mathbf{C}_1^{\alpha}", r"\operatorname{diag}(\text{cable } 1, \dots, \text{cable } n)"
     r" \quad (n \times n)"),
    (r"\mathbf{B}_1, \mathbf{B}_2",
     r"\text{the pieces of cables } 1, \dots, n \text{ stacked} \quad (2n \times 6,\ n "
     r"\times 6)"),
    (r"\mathbf{C}_k^{s}",
     r"\left(\text{column of cable } 1 \;\cdots\; \text{column of cable } n\right) "
     r"\quad (6 \times n)"),
    (r"\mathbf{B}^{s}", r"\textstyle\sum_{i=1}^{n} \left[\mathbf{B}^{s}\right]_i \quad "
     r"(6 \times 6)"),
]


def piece(name: str) -> str:
    r"""LaTeX of cable i's piece of a block of :func:`sagedu.model.paper_blocks`:
    ``[B_1]_i`` (brackets, because some block symbols already carry sub- and superscripts).

    Parameters
    ----------
    name : str
        A key of :data:`BLOCK_SYMBOLS` (``"A'"``, ``"B1"``, ..., ``"B^s"``).

    Returns
    -------
    str

    Raises
    ------
    KeyError
        An unknown block name.

    Examples
    --------
    >>> print(piece("C1^alpha"))
    \left[\mathbf{C}_1^{\alpha}\right]_i
    """
    return rf"\left[{BLOCK_SYMBOLS[name]}\right]_i"


def latex(expr: Any) -> str:
    r"""``sympy.latex`` with round matrix delimiters (the paper's).

    Parameters
    ----------
    expr : SymPy expression or matrix
        What to print.

    Returns
    -------
    str

    Examples
    --------
    >>> import sympy as sp
    >>> print(latex(sp.Matrix([[1, sp.Symbol("alpha")]])))
    \left(\begin{matrix}1 & \alpha\end{matrix}\right)
    """
    import sympy as sp

    return sp.latex(expr, mat_delim="(")


def show(lhs: str, expr: Any) -> None:
    """Display ``lhs = expr`` as an equation in a notebook (IPython's ``Math``).

    Parameters
    ----------
    lhs : str
        LaTeX of the left-hand side.
    expr : SymPy expression or str
        The right-hand side; a string is taken as LaTeX already.

    Examples
    --------
    Outside a notebook IPython prints the object's repr:

    >>> show("x", "1")
    <IPython.core.display.Math object>
    """
    from IPython.display import Math, display

    display(Math(f"{lhs} = {latex(expr) if not isinstance(expr, str) else expr}"))


@dataclass
class Section:
    r"""A titled list of equations ``lhs = rhs`` (both LaTeX) with a short explanation.

    Attributes
    ----------
    title, text : str
        Section title and its paragraph (LaTeX).
    equations : list of (str, str)
        ``(lhs, rhs)``; an empty ``lhs`` prints ``rhs`` alone on its line.

    Examples
    --------
    >>> sec = Section("Eq. 5", "The wrench matrix.", [("J", r"\mathbf{C}_1^{s}")])
    >>> sec.equations[0][0]
    'J'
    """

    title: str
    text: str
    equations: list[tuple[str, str]] = field(default_factory=list)


def _blocks_section(tau_beta: bool) -> Section:
    import sagedu.model._symbolic as symbolic

    blocks = symbolic.paper_blocks(tau_beta=tau_beta)
    p = (r"(\tau_i, \beta_i, \alpha_i)" if tau_beta else r"(F_{x_i}, F_{z_i}, \alpha_i)")
    sec = Section(
        f"Per-cable blocks of eq. 6, $\\Theta_p = {p}$",
        "Derivatives of the nine rows of cable $i$ at $\\mathbf{W} = 0$ "
        "(\\texttt{sagedu.model.paper\\_blocks(tau\\_beta=" + str(tau_beta) + ")}). "
        "$\\mathbf{B}^s$ is the term of $\\partial E_s / \\partial \\mathbf{W}$ that eq. 6--7 "
        "omit.",
    )
    for name, M in blocks.items():
        sec.equations.append((piece(name), latex(M)))
    return sec


def sections() -> list[Section]:
    """Every section of ``equations.tex``, in order.

    Returns
    -------
    list of Section
        Eq. 2, its partials, the nine rows of a cable (eq. 2-4), the blocks of eq. 6 in both
        parameterisations, and the assembly of ``J_IK`` and ``J_FK`` (eq. 7).

    Examples
    --------
    Derives every block (a few seconds):

    >>> [len(sec.equations) for sec in sections()]  # doctest: +SKIP
    [2, 6, 9, 11, 11, 8]
    """
    import sympy as sp

    import sagedu.model._symbolic as symbolic

    x, z = symbolic.irvine_expressions()
    out = [Section("The Irvine elastic catenary (eq. 2)",
                   "\\texttt{sagedu.model.irvine\\_expressions()}; $w = \\mu g$, $(F_x, F_z)$ "
                   "the force of the platform on the cable at $B$.",
                   [("x", latex(x)), ("z", latex(z))])]
    P = symbolic.irvine_partials()
    names = ("F_x", "F_z", "L_0")
    out.append(Section(
        "Partial derivatives of eq. 2",
        "\\texttt{sagedu.model.irvine\\_partials()}, SymPy's derivatives of eq. 2.",
        [(f"\\frac{{\\partial {v}}}{{\\partial {n}}}", latex(P[i, j]))
         for i, v in enumerate("xz") for j, n in enumerate(names)]))
    g, variables, constants = symbolic.cable_residual_W()
    rows = [r"E_{I,x}", r"E_{I,z}", r"E_{\alpha}", r"f_x", r"f_y", r"f_z", r"m_x", r"m_y",
            r"m_z"]
    out.append(Section(
        "The nine rows of cable $i$ (eq. 2--4)",
        "\\texttt{sagedu.model.cable\\_residual\\_W()}: $\\mathbf{d} = A_iB_i$ and "
        "$\\mathbf{r} = CB_i$ in the world frame, moved by the twist "
        "$\\mathbf{W} = (\\mathbf{v}, \\boldsymbol{\\omega})$; variables $"
        + ", ".join(sp.latex(v) for v in variables) + "$.",
        [(r, latex(e)) for r, e in zip(rows, g, strict=True)]))
    out.append(_blocks_section(False))
    out.append(_blocks_section(True))
    out.append(Section(
        "Assembly of the robot's Jacobians",
        "Rows: $E_I$ (interleaved $x_1, z_1, x_2, z_2, \\dots$), then $E_\\alpha$ (FK only), "
        "then the six rows $E_s$ shared by all cables. Columns: the twist (FK), then one block "
        "of $n$ per cable quantity, in the order of \\texttt{sagedu.model.Layout}. "
        "The printed eq. 7 (last line) has a typo in its second block row, which should be "
        "$(\\mathbf{B}_2, \\mathbf{0}_{n \\times 2n}, \\mathbf{C}_1^{\\alpha})$, and omits "
        "$\\mathbf{B}^s$: the rows $E_s$ depend on the orientation, because the moment arms "
        "$CB_i$ turn with the platform.",
        [("", ASSEMBLY_IK), ("", ASSEMBLY_FK), *PER_CABLE_ASSEMBLY,
         (r"\text{eq. 7 as printed}", ASSEMBLY_FK_PRINTED)]))
    return out


def document(secs: list[Section] | None = None) -> str:
    r"""A standalone LaTeX document of :func:`sections` (``derivations/equations.tex``).

    Parameters
    ----------
    secs : list of Section, optional
        The sections to print (default: :func:`sections`).

    Returns
    -------
    str
        The document's text; its second line names the SymPy version.

    Examples
    --------
    >>> text = document([Section("Eq. 3", "The angle.", [("E_\\alpha", "0")])])
    >>> print(text[text.index("\\section"):text.index("\\end{document}")].strip())
    \section*{Eq. 3}
    The angle.
    \begin{align*}
      E_\alpha &= 0
    \end{align*}
    """
    import sympy as sp

    secs = sections() if secs is None else secs
    lines = [
        "% Generated by derivations/export_latex.py from sagedu.model: do not edit.",
        f"% SymPy {sp.__version__}",
        r"\documentclass[10pt]{article}",
        r"\usepackage[a4paper,landscape,margin=1.5cm]{geometry}",
        r"\usepackage{amsmath,amssymb}",
        r"\allowdisplaybreaks",
        r"\title{sagedu: the Irvine cable and the blocks of eq.~6--7}",
        r"\date{}",
        r"\begin{document}",
        r"\maketitle",
        r"\small",
    ]
    for sec in secs:
        lines += ["", f"\\section*{{{sec.title}}}", sec.text, r"\begin{align*}"]
        eqs = [f"  {lhs} &= {rhs}" if lhs else f"  & {rhs}" for lhs, rhs in sec.equations]
        lines.append(" \\\\\n".join(eqs))
        lines.append(r"\end{align*}")
    lines += ["", r"\end{document}", ""]
    return "\n".join(lines)

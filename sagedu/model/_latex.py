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
        parameterisations, the assembly of ``J_IK`` and ``J_FK`` (eq. 7), the potential energy
        at fixed ``L0`` (its gradient ``E_s``, its Hessian ``K``) and the stiffness as a Schur
        complement of ``J_FK``'s blocks with its determinant.

    Examples
    --------
    Derives every block (a few seconds):

    >>> [len(sec.equations) for sec in sections()]  # doctest: +SKIP
    [2, 6, 9, 11, 11, 8, 6, 5]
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
    out += _stability_sections()
    return out


#: The stiffness as a Schur complement of ``J_FK``'s blocks and its determinant
#: (:mod:`sagedu.model`'s stiffness module derives them).
_STIFFNESS_EQUATIONS = [
    (r"\mathbf{J}_{\mathrm{FK}}",
     r"\begin{pmatrix} \mathbf{B}_c & \mathbf{C}_c \\ \mathbf{B}^s & \mathbf{C}^s "
     r"\end{pmatrix}, \quad \mathbf{B}_c = \frac{\partial E_c}{\partial \mathbf{W}}, \ "
     r"\mathbf{C}_c = \frac{\partial E_c}{\partial \mathbf{c}}, \ "
     r"\mathbf{B}^s = \frac{\partial E_s}{\partial \mathbf{W}}, \ "
     r"\mathbf{C}^s = \frac{\partial E_s}{\partial \mathbf{c}}"),
    (r"\mathbf{K}", r"\frac{d E_s}{d \mathbf{W}}\Big|_{\mathbf{C}_c d\mathbf{c} = "
     r"-\mathbf{B}_c d\mathbf{W}} = \mathbf{B}^s - \mathbf{C}^s \mathbf{C}_c^{-1} "
     r"\mathbf{B}_c"),
    (r"\det \mathbf{J}_{\mathrm{FK}}", r"\det \mathbf{C}_c \, \det \mathbf{K}"),
    (r"\det \mathbf{C}_c", r"(-1)^{n(n-1)/2} \prod_{i=1}^n (-\rho_i) \det "
     r"\frac{\partial (x_i, z_i)}{\partial (F_{x_i}, F_{z_i})}"),
    (r"\operatorname{sign} \det \mathbf{J}_{\mathrm{FK}}",
     r"(-1)^{n(n+1)/2} \, (-1)^{\operatorname{index} \mathbf{K}}"),
]

#: The potential energy of a pose at fixed ``L0``, its gradient and Hessian
#: (:mod:`sagedu.model`'s energy module states and proves them).
_ENERGY_EQUATIONS = [
    (r"dU_i", r"F_{x_i} \, dx_i + F_{z_i} \, dz_i \quad (L_{0_i} \text{ fixed})"),
    (r"V", r"\sum_{i=1}^n \left(U_{e,i} + U_{g,i} + w_i L_{0_i} z_{A_i}\right) + m g z_C"),
    (r"\frac{\partial V}{\partial \mathbf{W}}",
     r"\sum_{i=1}^n \begin{pmatrix} \mathbf{f}_i \\ CB_i \times \mathbf{f}_i "
     r"\end{pmatrix} + \begin{pmatrix} m g \, \mathbf{e}_z \\ \mathbf{0} \end{pmatrix} "
     r"= E_s"),
    (r"\frac{\partial^2 V}{\partial \mathbf{W}^2}\Big|_{E_s = 0}", r"\mathbf{K}"),
]


def _stability_sections() -> list[Section]:
    import sagedu.model._symbolic as symbolic

    U_e, U_g = symbolic.cable_energy_expressions()
    energy = Section(
        r"The potential energy at fixed $L_0$",
        r"\texttt{sagedu.model.cable\_energy\_expressions()}: cable $i$'s elastic energy "
        r"$U_e = \int_0^{L_0} T^2 / (2 EA) \, ds$ and gravitational energy "
        r"$U_g = \int_0^{L_0} w z \, ds$ (from the anchor's height), with "
        r"$T = \sqrt{F_x^2 + V^2}$, $V(s) = F_z - w (L_0 - s)$, integrated in closed form "
        r"(\texttt{sagedu.model.cable\_energy} evaluates them without the terms of size "
        r"$T^2/w$). At fixed $L_0$ the energy's change is the work of the end force (the "
        r"cable's interior is at its own equilibrium), so the potential energy $V$ of the "
        r"pose, each cable solving its end-force problem, has the static rows $E_s$ (eq. 4, "
        r"force and moment about $C$ of $\mathbf{f}_i = (F_{x_i} \cos \alpha_i, F_{x_i} "
        r"\sin \alpha_i, F_{z_i})$) as its gradient in the twist $\mathbf{W}$ at every "
        r"pose: the FK equations are its stationarity conditions. Its Hessian at an "
        r"equilibrium is the stiffness $\mathbf{K}$; the equilibrium is stable when "
        r"$\mathbf{K}$ is positive definite (\texttt{sagedu.model.potential\_energy}, "
        r"\texttt{energy\_gradient}).",
        [("U_e", latex(U_e)), ("U_g", latex(U_g)), *_ENERGY_EQUATIONS])
    stiffness = Section(
        r"The stiffness: a Schur complement of $\mathbf{J}_{\mathrm{FK}}$",
        r"\texttt{sagedu.model.stiffness}: the FK unknowns split into the twist "
        r"$\mathbf{W}$ and the cables' $\mathbf{c} = (F_x, F_z, \alpha)$, the equations into "
        r"the cables' $E_c = (E_I, E_\alpha)$ and the statics $E_s$. A displacement with the "
        r"cables following their own equations changes $E_s$ by $\mathbf{K} \, d\mathbf{W}$; "
        r"$E_s$ is minus the wrench on the platform, so $-\mathbf{K} \, d\mathbf{W}$ is the "
        r"restoring wrench. Schur's determinant formula gives $\det \mathbf{J}_{\mathrm{FK}}$; "
        r"$\mathbf{C}_c$ is block diagonal by cable (in each cable's own order), with the "
        r"Irvine flexibility (positive definite for $F_x > 0$) and $-\rho_i$, minus the "
        r"horizontal distance from anchor to attachment; the interleaved rows "
        r"$x_1, z_1, x_2, \dots$ against the columns $F_{x_1} \dots F_{x_n}, F_{z_1} \dots$ "
        r"of \texttt{FK\_LAYOUT} add the sign $(-1)^{n(n-1)/2}$. So the sign of "
        r"$\det \mathbf{J}_{\mathrm{FK}}$ is the parity of the index (the number of negative "
        r"eigenvalues of $\mathbf{K}$) and no more.",
        list(_STIFFNESS_EQUATIONS))
    return [energy, stiffness]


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
        r"\title{sagedu: the Irvine cable, the blocks of eq.~6--7, the energy and the "
        r"stiffness}",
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

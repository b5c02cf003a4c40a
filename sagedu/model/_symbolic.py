"""The symbolic core: the paper's equations and their derivatives, derived once with SymPy.

Everything numerical in sagedu that involves a derivative comes from here. The expressions are
written for **one cable** (the paper's equations are sums or stacks of per-cable terms); the
numerical layer (:mod:`sagedu.model`) evaluates them for all cables at once and assembles
the matrices of eq. 6-7. The same expressions are printed as LaTeX in ``derivations/``.

Per-cable residual ``g`` (9 rows), paper eq. 2-4, for cable i with
``d = A_i B_i`` (world frame) and ``r = C B_i`` (world frame):

====  =========================================================  =========
row   expression                                                 paper
====  =========================================================  =========
0     ``x_irv(Fx, Fz, L0) - (d_x cos(alpha) + d_y sin(alpha))``  E_I, eq. 2
1     ``z_irv(Fx, Fz, L0) - d_z``                                E_I, eq. 2
2     ``-d_x sin(alpha) + d_y cos(alpha)``                       E_alpha, eq. 3
3-5   ``f = (Fx cos(alpha), Fx sin(alpha), Fz)``                 E_s, eq. 4 (forces)
6-8   ``r x f``                                                  E_s, eq. 4 (moments)
====  =========================================================  =========

``f`` is the force that the platform applies on cable i; the cable pulls the platform with
``-f`` (the paper's F_a^i). The static rows of the whole robot are
``E_s = sum_i (f_i, r_i x f_i) - (F_ext, 0)`` with ``F_ext = (0, 0, -m g)``: this is eq. 4
multiplied by -1, chosen so that ``dE_s/dtau = J`` exactly, as the paper writes
(``C_1^s = J`` in the (tau, beta, alpha) parameterisation, eq. 5).

Local variables of a cable (10): ``L0, Fx, Fz, alpha`` and the pose ``x_g, y_g, z_g`` (centre
of mass, world frame), ``roll, pitch, yaw`` with ``R = Rz(yaw) Ry(pitch) Rx(roll)``
(:mod:`sagedu.model`). For the paper's blocks, which use the twist ``W = (v, omega)`` of the
platform at C instead of pose derivatives, a second version replaces the pose by ``v, omega``.
"""

from __future__ import annotations

import functools
import inspect
import itertools
import sys
from dataclasses import dataclass
from typing import Any

from sagedu.model._codegen import Kernel

__all__ = [
    "ROWS",
    "VARS_X",
    "VARS_W",
    "VARS_TB",
    "irvine_expressions",
    "cable_energy_expressions",
    "irvine_stable_expressions",
    "irvine_delta_classes",
    "stable_form",
    "irvine_partials",
    "cable_residual_X",
    "cable_residual_W",
    "cable_residual_TB",
    "paper_blocks",
    "kernel",
    "DerivativeKernel",
]

ROWS = ("E_I_x", "E_I_z", "E_alpha", "f_x", "f_y", "f_z", "m_x", "m_y", "m_z")
VARS_X = ("L0", "Fx", "Fz", "alpha", "x_g", "y_g", "z_g", "roll", "pitch", "yaw")
VARS_W = ("L0", "Fx", "Fz", "alpha", "v_x", "v_y", "v_z", "w_x", "w_y", "w_z")
VARS_TB = ("L0", "tau", "beta", "alpha", "v_x", "v_y", "v_z", "w_x", "w_y", "w_z")


@functools.cache
def _sym():
    import sympy as sp

    s = {}
    s["Fx"], s["Fz"], s["L0"] = sp.symbols("F_x F_z L_0", real=True)
    s["EA"], s["w"] = sp.symbols("EA w", positive=True)
    s["alpha"] = sp.Symbol("alpha", real=True)
    s["tau"], s["beta"] = sp.symbols("tau beta", real=True)
    s["d"] = sp.Matrix(sp.symbols("d_x d_y d_z", real=True))
    s["r"] = sp.Matrix(sp.symbols("r_x r_y r_z", real=True))
    s["p"] = sp.Matrix(sp.symbols("x_g y_g z_g", real=True))
    s["ang"] = sp.Matrix(sp.symbols("roll pitch yaw", real=True))
    s["A"] = sp.Matrix(sp.symbols("A_x A_y A_z", real=True))
    s["b"] = sp.Matrix(sp.symbols("b_x b_y b_z", real=True))
    s["v"] = sp.Matrix(sp.symbols("v_x v_y v_z", real=True))
    s["om"] = sp.Matrix(sp.symbols("omega_x omega_y omega_z", real=True))
    return s


def _cable_arguments(*given):
    """``Fx, Fz, L0, EA, w``: each given value, or its symbol where None."""
    s = _sym()
    return tuple(s[k] if v is None else v
                 for k, v in zip(("Fx", "Fz", "L0", "EA", "w"), given, strict=True))


def irvine_expressions(Fx: Any = None, Fz: Any = None, L0: Any = None, EA: Any = None,
                       w: Any = None) -> tuple[Any, Any]:
    """The Irvine elastic catenary, paper eq. 2, as SymPy expressions ``(x, z)``.

    ``w = mu g`` is the weight per unit unstretched length; ``(Fx, Fz)`` is the force that the
    platform applies on the cable at B (REFERENCE.md section 1). This is the form a reader
    sees; the numerical evaluation of ``(x, z)`` in :func:`sagedu.model.irvine` is the same
    function rewritten without cancellation.

    Parameters
    ----------
    Fx, Fz, L0, EA, w : SymPy expressions or numbers, optional
        What to put in place of the symbols ``F_x, F_z, L_0, EA, w`` (each defaults to its
        symbol).

    Returns
    -------
    x, z : SymPy expressions
        Coordinates of B in the cable frame.

    Examples
    --------
    The printed form and the cancellation-free evaluation of :func:`sagedu.model.irvine`
    agree:

    >>> from sagedu.model import irvine
    >>> x, z = irvine_expressions(3, 2, 4, 10**4, 0.5)
    >>> xc, zc = irvine(3.0, 2.0, 4.0, 1e4, 0.5, g=1.0)
    >>> bool(abs(float(x) - xc) < 1e-14 and abs(float(z) - zc) < 1e-14)
    True
    """
    import sympy as sp

    Fx, Fz, L0, EA, w = _cable_arguments(Fx, Fz, L0, EA, w)
    x = Fx * L0 / EA + Fx / w * (sp.asinh(Fz / Fx) - sp.asinh((Fz - w * L0) / Fx))
    z = (
        Fz * L0 / EA
        - w * L0**2 / (2 * EA)
        + (sp.sqrt(Fx**2 + Fz**2) - sp.sqrt(Fx**2 + (Fz - w * L0) ** 2)) / w
    )
    return x, z


# ------------------------------------------------------------- cancellation-free eq. 2
#
# Eq. 2 is a difference phi(Fx, u) - phi(Fx, v) of one function at the two ends of the cable,
# u = Fz and v = Fz - d with d = w L0, plus elastic terms. For a taut cable the two values
# are ~|F|/w (7e5 m at 5e6 N for COGIRO) and their difference a few metres: evaluated as
# printed it loses log10(|F|/(w L0)) digits, and so does every derivative, which is again such
# a difference. The two functions below keep the difference as one symbol through SymPy's
# differentiation (their ``fdiff`` is the derivative of the difference, itself a difference
# of the same family), and :func:`stable_form` writes each one as ``d`` times a sum in which
# nothing of size |F| cancels, before the kernels are printed.


def _end_values(Fx, u, d):
    import sympy as sp

    v = u - d
    return v, sp.sqrt(Fx**2 + u**2), sp.sqrt(Fx**2 + v**2)


def _power_difference(p, q, k, pq_diff):
    """``p**k - q**k`` for an integer ``k`` as ``(p - q)`` times a sum (``pq_diff = p - q``)."""
    import sympy as sp

    if k == 0:
        return sp.Integer(0)
    m = abs(k)
    total = pq_diff * sp.Add(*[p**j * q**(m - 1 - j) for j in range(m)])
    return total if k > 0 else -total / (p * q) ** m


def _sine_difference(Fx, u, v, H1, H2):
    """``K = Fx^2 + H1 H2 - u v``, with ``u/H1 - v/H2 = (u - v) K / (H1 H2 (H1 + H2))``, as a
    sum of terms >= 0: ``H1 H2 - |u v| = Fx^2 (Fx^2 + u^2 + v^2) / (H1 H2 + |u v|)`` and
    ``|u v| - u v`` (0, or twice ``|u v|``), written ``|u v - |u v||`` so that it stays one
    term of the printed sum (a sum evaluated left to right must not meet ``-u v`` before
    ``|u v|``). No branch: the same text serves the ball arithmetic, and no cancellation for
    near-vertical cables (``|u|, |v| >> Fx``) either."""
    import sympy as sp

    uv = u * v
    return (Fx**2 + Fx**2 * (Fx**2 + u**2 + v**2) / (H1 * H2 + sp.Abs(uv))
            + sp.Abs(uv - sp.Abs(uv)))


def _delta_classes():
    import sympy as sp

    class IrvineDelta(sp.Function):
        """``phi(Fx, u) - phi(Fx, u - d)`` for ``phi(Fx, t) = Fx**a t**b H**c``, ``H = |(Fx, t)|``.

        Arguments ``(a, b, c, Fx, u, d)``: integers ``a, b >= 0, c``, then the horizontal
        force, the vertical force at B (``u = Fz``) and the cable weight ``d = w L0``. The
        family is closed under the derivatives in ``Fx`` and ``u`` (at fixed ``d``); the
        derivative in ``d`` is a single value of ``phi_t`` at the end A, with no difference.
        """

        nargs = 6

        @classmethod
        def eval(cls, a, b, c, Fx, u, d):
            if b == 0 and c == 0:
                return sp.Integer(0)
            return None

        def fdiff(self, argindex=4):
            a, b, c, Fx, u, d = self.args
            if argindex == 4:
                return a * IrvineDelta(a - 1, b, c, Fx, u, d) + c * IrvineDelta(a + 1, b, c - 2,
                                                                               Fx, u, d)
            if argindex == 5:
                return b * IrvineDelta(a, b - 1, c, Fx, u, d) + c * IrvineDelta(a, b + 1, c - 2,
                                                                               Fx, u, d)
            if argindex == 6:
                v, _, H2 = _end_values(Fx, u, d)
                return Fx**a * (b * v**(b - 1) * H2**c + c * v**(b + 1) * H2**(c - 2))
            raise sp.ArgumentIndexError(self, argindex)

        def stable(self):
            """The difference as ``d`` times a sum without cancellation of size ``|F|``;
            ``t / H`` (the sine of the cable's angle) through :func:`_sine_difference`."""
            a, b, c, Fx, u, d = self.args
            v, H1, H2 = _end_values(Fx, u, d)
            if (b, c) == (1, -1):
                return Fx**a * d * _sine_difference(Fx, u, v, H1, H2) / (H1 * H2 * (H1 + H2))
            s = 2 * u - d  # u + v
            dH = d * s / (H1 + H2)  # H1 - H2
            return Fx**a * (_power_difference(u, v, int(b), d) * H1**c
                            + v**b * _power_difference(H1, H2, int(c), dH))

    class IrvineDeltaAsinh(sp.Function):
        """``asinh(u / Fx) - asinh((u - d) / Fx)``, arguments ``(Fx, u, d)`` as
        ``IrvineDelta``."""

        nargs = 3

        def fdiff(self, argindex=1):
            Fx, u, d = self.args
            if argindex == 1:
                return -IrvineDelta(-1, 1, -1, Fx, u, d)
            if argindex == 2:
                return IrvineDelta(0, 0, -1, Fx, u, d)
            if argindex == 3:
                return 1 / _end_values(Fx, u, d)[2]
            raise sp.ArgumentIndexError(self, argindex)

        def stable(self):
            """``asinh(p) - asinh(q) = asinh(p sqrt(1 + q^2) - q sqrt(1 + p^2))`` with
            ``p sqrt(1 + q^2) - q sqrt(1 + p^2) = (u H2 - v H1) / Fx^2`` and
            ``u H2 - v H1 = d (H2 (H1 + H2) - v s) / (H1 + H2)``."""
            Fx, u, d = self.args
            v, H1, H2 = _end_values(Fx, u, d)
            return sp.asinh(d * _sine_difference(Fx, u, v, H1, H2) / (Fx**2 * (H1 + H2)))

    return IrvineDelta, IrvineDeltaAsinh


@functools.cache
def irvine_delta_classes() -> tuple[Any, Any]:
    """The two SymPy function classes of the differences of eq. 2, built on first use
    (importing sagedu never imports SymPy).

    Returns
    -------
    IrvineDelta, IrvineDeltaAsinh : subclasses of sympy.Function
        ``IrvineDelta(a, b, c, Fx, u, d) = phi(Fx, u) - phi(Fx, u - d)`` for
        ``phi = Fx**a t**b |(Fx, t)|**c``, and ``IrvineDeltaAsinh(Fx, u, d) =
        asinh(u/Fx) - asinh((u - d)/Fx)``; SymPy differentiates them (``fdiff``) into the
        same family, and :func:`stable_form` writes them out.

    Examples
    --------
    ``d/du (sqrt(Fx^2 + u^2) - sqrt(Fx^2 + (u - d)^2))`` is the sine difference:

    >>> import sympy as sp
    >>> Delta, _ = irvine_delta_classes()
    >>> Fx, u, d = sp.symbols("F_x u d", positive=True)
    >>> sp.diff(Delta(0, 0, 1, Fx, u, d), u)
    IrvineDelta(0, 1, -1, F_x, u, d)
    """
    return _delta_classes()


def cable_energy_expressions(Fx: Any = None, Fz: Any = None, L0: Any = None, EA: Any = None,
                             w: Any = None) -> tuple[Any, Any]:
    """One cable's elastic and gravitational energy as SymPy expressions ``(U_e, U_g)``.

    The integrals ``int T^2/(2 EA) ds`` and ``int w z(s) ds`` over the unstretched length,
    ``z`` from the anchor, integrated in closed form (:mod:`sagedu.model`'s energy module
    derives them); this is the form a reader sees, with the antiderivative's terms of size
    ``T^2/w``. :func:`sagedu.model.cable_energy` evaluates the same functions rewritten
    without those terms. At fixed ``L0`` they satisfy ``dU = Fx dx + Fz dz`` (the energy's
    gradient with respect to the end is the end force; ``tests/test_stability.py`` checks it
    on these expressions).

    Parameters
    ----------
    Fx, Fz, L0, EA, w : SymPy expressions or numbers, optional
        What to put in place of the symbols (each defaults to its symbol).

    Returns
    -------
    U_e, U_g : SymPy expressions

    Examples
    --------
    The printed form and :func:`sagedu.model.cable_energy` agree:

    >>> from sagedu.model import cable_energy
    >>> Ue, Ug = cable_energy_expressions(3, 2, 4, 10**4, 0.5)
    >>> e, g = cable_energy(3.0, 2.0, 4.0, 1e4, 0.5, g=1.0)
    >>> bool(abs(float(Ue) - e) < 1e-14 and abs(float(Ug) - g) < 1e-13)
    True
    """
    import sympy as sp

    Fx, Fz, L0, EA, w = _cable_arguments(Fx, Fz, L0, EA, w)
    v = Fz - w * L0
    r1, r2 = sp.sqrt(Fx**2 + Fz**2), sp.sqrt(Fx**2 + v**2)
    U_e = L0 / (2 * EA) * (Fx**2 + (Fz**2 + Fz * v + v**2) / 3)
    U_g = (w * L0**2 / (6 * EA) * (Fz + 2 * v)
           + (Fz * (r1 - r2) - (Fz * r1 - v * r2) / 2
              + Fx**2 * (sp.asinh(Fz / Fx) - sp.asinh(v / Fx)) / 2) / w)
    return U_e, U_g


def irvine_stable_expressions(Fx: Any = None, Fz: Any = None, L0: Any = None, EA: Any = None,
                              w: Any = None) -> tuple[Any, Any]:
    """Eq. 2 with its two differences kept as symbols (:func:`irvine_delta_classes`), ``(x, z)``.

    Equal to :func:`irvine_expressions` (``z``'s elastic terms are gathered as
    ``L0 (2 Fz - w L0) / (2 EA)``); every derivative SymPy takes of it is again a combination
    of differences, which :func:`stable_form` writes without cancellation. The kernels
    (:func:`kernel`, :func:`irvine_kernel`) are generated from this form.

    Parameters
    ----------
    Fx, Fz, L0, EA, w : SymPy expressions or numbers, optional
        As in :func:`irvine_expressions`.

    Returns
    -------
    x, z : SymPy expressions

    Examples
    --------
    The same function as the printed eq. 2, at a point, to 40 digits:

    >>> import sympy as sp
    >>> args = (sp.Integer(3), sp.Integer(2), sp.Integer(4), sp.Integer(10**4), sp.Rational(1, 2))
    >>> xs, zs = irvine_stable_expressions(*args)
    >>> xp, zp = irvine_expressions(*args)
    >>> [abs(sp.N(stable_form(a) - b, 60)) < 1e-40 for a, b in ((xs, xp), (zs, zp))]
    [True, True]
    """
    Delta, DeltaAsinh = irvine_delta_classes()
    Fx, Fz, L0, EA, w = _cable_arguments(Fx, Fz, L0, EA, w)
    d = w * L0
    x = Fx * L0 / EA + Fx / w * DeltaAsinh(Fx, Fz, d)
    z = L0 * (2 * Fz - d) / (2 * EA) + Delta(0, 0, 1, Fx, Fz, d) / w
    return x, z


def stable_form(expr: Any) -> Any:
    """``expr`` with every difference of :func:`irvine_delta_classes` written out in its
    cancellation-free form (what the kernels print).

    Parameters
    ----------
    expr : SymPy expression

    Returns
    -------
    SymPy expression
        The same function, free of the difference symbols.

    Examples
    --------
    ``sqrt(Fx^2 + u^2) - sqrt(Fx^2 + (u - d)^2) = d (2 u - d) / (H1 + H2)``:

    >>> import sympy as sp
    >>> Delta, _ = irvine_delta_classes()
    >>> Fx, u, d = sp.symbols("F_x u d", positive=True)
    >>> stable_form(Delta(0, 0, 1, Fx, u, d))
    d*(-d + 2*u)/(sqrt(F_x**2 + u**2) + sqrt(F_x**2 + (-d + u)**2))
    """
    Delta, DeltaAsinh = irvine_delta_classes()
    return expr.replace(lambda e: isinstance(e, (Delta, DeltaAsinh)), lambda e: e.stable())


def irvine_partials() -> Any:
    """2 x 3 SymPy matrix of the partials of (x, z) with respect to (Fx, Fz, L0).

    The entries of the cable's blocks ``A'``, ``C1``, ``C2`` of eq. 6, before the chain rule
    through the cable angle.

    Returns
    -------
    sympy.Matrix
        ``[[dx/dFx, dx/dFz, dx/dL0], [dz/dFx, dz/dFz, dz/dL0]]``.

    Examples
    --------
    The flexibility matrix ``d(x, z)/d(Fx, Fz)`` is symmetric (REFERENCE.md section 1); in
    exact arithmetic at a point:

    >>> import sympy as sp
    >>> P = irvine_partials()
    >>> Fx, Fz, L0 = sp.symbols("F_x F_z L_0", real=True)
    >>> EA, w = sp.symbols("EA w", positive=True)
    >>> (P[0, 1] - P[1, 0]).subs({Fx: 3, Fz: 2, L0: 4, EA: 10**4, w: sp.Rational(1, 2)})
    0
    """
    import sympy as sp

    s = _sym()
    x, z = irvine_expressions()
    return sp.Matrix([[sp.diff(e, v) for v in (s["Fx"], s["Fz"], s["L0"])] for e in (x, z)])


def rotation_matrix(roll, pitch, yaw) -> Any:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` as a SymPy matrix.

    The symbolic twin of :func:`sagedu.model.rotation_matrix`.

    Parameters
    ----------
    roll, pitch, yaw : SymPy expressions or numbers
        Angles about the fixed x, y and z axes, rad.

    Returns
    -------
    sympy.Matrix
        3 x 3 rotation matrix.

    Examples
    --------
    >>> import sympy as sp
    >>> rotation_matrix(0, 0, sp.pi / 2)
    Matrix([
    [0, -1, 0],
    [1,  0, 0],
    [0,  0, 1]])
    >>> R = rotation_matrix(0.3, -1.2, 2.0)
    >>> bool((R.T * R - sp.eye(3)).norm() < 1e-15)
    True
    """
    import sympy as sp

    cr, sr = sp.cos(roll), sp.sin(roll)
    cp, sp_ = sp.cos(pitch), sp.sin(pitch)
    cy, sy = sp.cos(yaw), sp.sin(yaw)
    Rx = sp.Matrix([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = sp.Matrix([[cp, 0, sp_], [0, 1, 0], [-sp_, 0, cp]])
    Rz = sp.Matrix([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz * Ry * Rx


def _g(Fx, Fz, L0, alpha, d, r, stable=False):
    """The 9 per-cable rows (see the module docstring) as a SymPy column; with ``stable``,
    eq. 2 in the form of :func:`irvine_stable_expressions`."""
    import sympy as sp

    x_irv, z_irv = (irvine_stable_expressions if stable else irvine_expressions)(Fx, Fz, L0)
    ca, sa = sp.cos(alpha), sp.sin(alpha)
    f = sp.Matrix([Fx * ca, Fx * sa, Fz])
    m = r.cross(f)
    rows = [
        x_irv - (d[0] * ca + d[1] * sa),
        z_irv - d[2],
        -d[0] * sa + d[1] * ca,
        *f,
        *m,
    ]
    return sp.Matrix(rows)


def cable_residual_X(stable: bool = False) -> tuple[Any, list[Any], list[Any]]:
    """Per-cable rows as functions of the pose coordinates (``VARS_X``).

    ``d = x_g + R b - A`` and ``r = R b`` with ``b`` the attachment point relative to the
    centre of mass, in the platform frame.

    Parameters
    ----------
    stable : bool, optional
        Eq. 2 as :func:`irvine_stable_expressions` (what the kernels are generated from)
        instead of as printed.

    Returns
    -------
    g : sympy.Matrix
        The 9 rows of the module docstring (eq. 2-4 for one cable).
    variables : list of sympy.Symbol
        ``VARS_X``: ``L0, Fx, Fz, alpha, x_g, y_g, z_g, roll, pitch, yaw``.
    constants : list of sympy.Symbol
        ``A_x, A_y, A_z, b_x, b_y, b_z, EA, w``.

    Examples
    --------
    >>> g, variables, constants = cable_residual_X()
    >>> g.shape, [str(v) for v in variables[:4]], [str(c) for c in constants[-2:]]
    ((9, 1), ['L_0', 'F_x', 'F_z', 'alpha'], ['EA', 'w'])
    """
    s = _sym()
    R = rotation_matrix(*s["ang"])
    r = R * s["b"]
    d = s["p"] + r - s["A"]
    g = _g(s["Fx"], s["Fz"], s["L0"], s["alpha"], d, r, stable)
    variables = [s["L0"], s["Fx"], s["Fz"], s["alpha"], *s["p"], *s["ang"]]
    constants = [*s["A"], *s["b"], s["EA"], s["w"]]
    return g, variables, constants


def cable_residual_W(tau_beta: bool = False,
                     stable: bool = False) -> tuple[Any, list[Any], list[Any]]:
    """Per-cable rows as functions of a twist ``W = (v, omega)`` applied at the current pose.

    A twist moves B_i by ``v + omega x r`` and turns ``r = C B_i`` by ``omega x r`` (to first
    order, which is all a first derivative sees). Derivatives at ``W = 0`` are the paper's
    ``B_1 = dE_I/dW``, ``B_2 = dE_alpha/dW`` (eq. 6).
    With ``tau_beta``, ``Fx = tau cos(beta)``, ``Fz = tau sin(beta)`` (paper section II).

    Parameters
    ----------
    tau_beta : bool, optional
        Use the (tau, beta) parameterisation of the force instead of (Fx, Fz).
    stable : bool, optional
        As in :func:`cable_residual_X`.

    Returns
    -------
    g : sympy.Matrix
        The 9 rows of the module docstring.
    variables : list of sympy.Symbol
        ``VARS_W`` (or ``VARS_TB``): ``L0``, the two force variables, ``alpha``, ``v``,
        ``omega``.
    constants : list of sympy.Symbol
        ``d_x, d_y, d_z, r_x, r_y, r_z, EA, w`` (``d = A_i B_i``, ``r = C B_i``).

    Examples
    --------
    A translation ``v`` moves B_i by ``v``: ``dE_alpha/dv_x = -sin(alpha)``.

    >>> import sympy as sp
    >>> g, variables, _ = cable_residual_W()
    >>> sp.diff(g[2], variables[4])
    -sin(alpha)
    """
    import sympy as sp

    s = _sym()
    v, om, d, r = s["v"], s["om"], s["d"], s["r"]
    dW = d + v + om.cross(r)
    rW = r + om.cross(r)
    if tau_beta:
        Fx, Fz = s["tau"] * sp.cos(s["beta"]), s["tau"] * sp.sin(s["beta"])
        first = [s["L0"], s["tau"], s["beta"], s["alpha"]]
    else:
        Fx, Fz = s["Fx"], s["Fz"]
        first = [s["L0"], s["Fx"], s["Fz"], s["alpha"]]
    g = _g(Fx, Fz, s["L0"], s["alpha"], dW, rW, stable)
    variables = [*first, *v, *om]
    constants = [*d, *r, s["EA"], s["w"]]
    return g, variables, constants


def cable_residual_TB() -> tuple[Any, list[Any], list[Any]]:
    """:func:`cable_residual_W` in the (tau, beta, alpha) parameterisation.

    Returns
    -------
    g, variables, constants
        As :func:`cable_residual_W` with ``tau_beta=True``.

    Examples
    --------
    >>> [str(v) for v in cable_residual_TB()[1][:3]]
    ['L_0', 'tau', 'beta']
    """
    return cable_residual_W(tau_beta=True)


# ---------------------------------------------------------------------------- kernels


@dataclass(frozen=True)
class DerivativeKernel:
    """Nonzero k-th derivatives of the 9 per-cable rows, evaluated for many cables at once.

    ``pattern[m] = (row, j1, ..., jk)`` with ``j1 <= ... <= jk`` (symmetry); calling the kernel
    returns the values in the same order, each an array over cables (or a constant). The
    pattern and the argument names are found by the derivation and cached on disk with the
    kernel's source (:attr:`sagedu.model.Kernel.meta`): a new process reads them back
    without SymPy.

    Attributes
    ----------
    name : str
        Name of the generated function (and of its cached source).
    order : int
        Derivative order ``k`` (0: the rows themselves).
    variables : tuple of str
        The variables the indices ``j`` refer to.
    arguments : tuple of str
        The kernel's arguments, in call order: the variables, then the constants.
    pattern : tuple of tuple of int
        ``(row, j1, ..., jk)`` of each nonzero value.
    kernel : sagedu.model.Kernel
        The generated function.

    Examples
    --------
    ``dz/dL0 = (Fz - w L0) (1/EA + 1/r2)`` (REFERENCE.md section 1), from the kernel:

    >>> import numpy as np
    >>> from sagedu.numbers import FLOAT
    >>> k = irvine_kernel(1)
    >>> k.arguments
    ('F_x', 'F_z', 'L_0', 'EA', 'w')
    >>> Fx, Fz, L0, EA, w = 3.0, 2.0, 4.0, 1e4, 0.5
    >>> values = dict(zip(k.pattern, k(FLOAT, Fx, Fz, L0, EA, w)))
    >>> r2 = np.hypot(Fx, Fz - w * L0)
    >>> bool(np.isclose(values[(1, 2)], (Fz - w * L0) * (1 / EA + 1 / r2), rtol=1e-14))
    True
    """

    name: str
    order: int
    variables: tuple[str, ...]
    kernel: Kernel

    @property
    def pattern(self) -> tuple[tuple[int, ...], ...]:
        """``(row, j1, ..., jk)`` of each nonzero value, in the order the kernel returns them."""
        return _meta_tuple(self.kernel, "pattern")

    @property
    def arguments(self) -> tuple[str, ...]:
        """The kernel's argument names, in call order."""
        return tuple(self.kernel.meta["arguments"])

    def __call__(self, backend, *args):
        return self.kernel(backend, *args)


_META_CACHE: dict = {}


def _meta_tuple(kern: Kernel, field: str):
    hit = _META_CACHE.get((id(kern), field))
    if hit is None:
        hit = tuple(tuple(e) for e in kern.meta[field])
        _META_CACHE[(id(kern), field)] = hit
    return hit


_FAMILIES = {
    "X": (lambda: cable_residual_X(stable=True), VARS_X),
    "W": (lambda: cable_residual_W(False, stable=True), VARS_W),
    "TB": (lambda: cable_residual_W(True, stable=True), VARS_TB),
}


def _derivatives(g, variables, order, at, subset=None):
    import sympy as sp

    cols = range(len(variables)) if subset is None else subset
    entries, exprs = [], []
    for i in range(g.shape[0]):
        for js in itertools.combinations_with_replacement(cols, order):
            e = g[i]
            for j in js:
                e = sp.diff(e, variables[j])
                if e == 0:
                    break
            if at:
                e = e.subs(at)
            if e != 0:
                entries.append((i, *js))
                exprs.append(e)
    return entries, exprs


@functools.cache
def kernel(family: str, order: int, subset: tuple[str, ...] | None = None) -> DerivativeKernel:
    """The kernel of ``order``-th derivatives (0 = the rows themselves) of a family.

    Families: ``"X"`` (pose coordinates), ``"W"`` (twist, paper's blocks), ``"TB"`` (twist,
    (tau, beta) parameterisation). For ``W`` and ``TB`` derivatives are taken at ``W = 0``.
    ``subset`` restricts the derivatives to some of the family's variables (names as in
    ``VARS_X`` ...); indices in the pattern still refer to the full variable list.
    The pattern is computed symbolically on first use; it is cached on disk with the kernel's
    source, so that a later process derives nothing.

    Parameters
    ----------
    family : {"X", "W", "TB"}
        The variables of differentiation.
    order : int
        0, 1 or 2.
    subset : tuple of str, optional
        Differentiate only with respect to these variables.

    Returns
    -------
    DerivativeKernel
        Its ``pattern`` names the nonzero derivatives; calling it evaluates them.

    Examples
    --------
    The static rows (3-8) do not depend on ``L0``, nor the geometric rows (0-2) on the pose
    in the twist family's force variables:

    >>> k = kernel("W", 1)
    >>> k.variables[:4]
    ('L0', 'Fx', 'Fz', 'alpha')
    >>> sorted({j for row, j in k.pattern if row >= 3})
    [1, 2, 3, 7, 8, 9]
    """
    build_g, names = _FAMILIES[family]
    tag = "" if subset is None else "_" + "_".join(subset)
    name = f"cable_{family}_d{order}{tag}"
    # the key is the text of this module: any change to the equations regenerates the source
    key = f"{name}|{inspect.getsource(sys.modules[__name__])}"

    def build():
        g, variables, constants = build_g()
        at = None
        if family in ("W", "TB"):
            s = _sym()
            at = {c: 0 for c in (*s["v"], *s["om"])}
        if order == 0:
            entries = [(i,) for i in range(g.shape[0])]
            exprs = [e.subs(at) if at else e for e in g]
        else:
            idx = None if subset is None else tuple(names.index(v) for v in subset)
            entries, exprs = _derivatives(g, variables, order, at, idx)
        args = [*variables, *constants]
        exprs = [stable_form(e) for e in exprs]
        return args, exprs, {"pattern": entries, "arguments": [str(a) for a in args]}

    return DerivativeKernel(name=name, order=order, variables=tuple(names),
                            kernel=Kernel(name, build, key))


@functools.cache
def irvine_kernel(order: int) -> DerivativeKernel:
    """Derivatives of the Irvine ``(x, z)`` with respect to ``(Fx, Fz, L0)``; args ``Fx, Fz,
    L0, EA, w``. Order 0 is eq. 2 itself. All are generated from
    :func:`irvine_stable_expressions`: no cancellation at high tension.

    Parameters
    ----------
    order : int
        0 (eq. 2 itself), 1 (the 2 x 3 partials) or 2.

    Returns
    -------
    DerivativeKernel
        Its pattern entries are ``(row, j1, ..., jk)`` with row 0 for ``x``, 1 for ``z`` and
        ``j`` indexing ``(Fx, Fz, L0)``.

    Examples
    --------
    Order 1 against a central difference of order 0:

    >>> from sagedu.numbers import FLOAT
    >>> args = (2.0, -1.0, 3.0, 1e3, 0.4)
    >>> d = dict(zip(irvine_kernel(1).pattern, irvine_kernel(1)(FLOAT, *args)))
    >>> h = 1e-6
    >>> xp, _ = irvine_kernel(0)(FLOAT, args[0] + h, *args[1:])
    >>> xm, _ = irvine_kernel(0)(FLOAT, args[0] - h, *args[1:])
    >>> bool(abs((xp - xm) / (2 * h) - d[(0, 0)]) < 1e-7)
    True
    """
    def build():
        import sympy as sp

        s = _sym()
        x, z = irvine_stable_expressions()
        g = sp.Matrix([x, z])
        variables = [s["Fx"], s["Fz"], s["L0"]]
        if order == 0:
            entries, exprs = [(0,), (1,)], [x, z]
        else:
            entries, exprs = _derivatives(g, variables, order, None)
        exprs = [stable_form(e) for e in exprs]
        args = [*variables, s["EA"], s["w"]]
        return args, exprs, {"pattern": entries, "arguments": [str(a) for a in args]}

    key = f"irvine|{order}|{inspect.getsource(sys.modules[__name__])}"
    return DerivativeKernel(name=f"irvine_d{order}", order=order,
                            variables=("Fx", "Fz", "L0"),
                            kernel=Kernel(f"irvine_d{order}", build, key))


def paper_blocks(tau_beta: bool = False) -> dict[str, Any]:
    """The per-cable pieces of the paper's eq. 6 blocks, as SymPy matrices.

    Returns a dict with, for one cable (rows as in the module docstring):
    ``A'`` (2 x 1), ``B1`` (2 x 6), ``B2`` (1 x 6), ``C1``, ``C2``, ``C3`` (2 x 1 each),
    ``C1^alpha`` (1 x 1), ``C1^s``, ``C2^s``, ``C3^s`` (6 x 1 each, one column of the robot's
    6 x n matrix) and ``B^s`` (6 x 6, this cable's term of dE_s/dW, which eq. 6-7 omit).
    In the (tau, beta) parameterisation ``C1^s`` is the column ``(n_i, CB_i x n_i)`` of J.

    Parameters
    ----------
    tau_beta : bool, optional
        The (tau, beta) parameterisation of the force (eq. 5) instead of (Fx, Fz).

    Returns
    -------
    dict of str to sympy.Matrix

    Examples
    --------
    ``C1^s = dE_s/dFx`` is the unit horizontal direction of the cable and its moment:

    >>> import sympy as sp
    >>> blocks = paper_blocks()
    >>> blocks["C1^s"][:3, 0].T
    Matrix([[cos(alpha), sin(alpha), 0]])
    >>> blocks["B1"].shape, blocks["B^s"].shape
    ((2, 6), (6, 6))
    """
    import sympy as sp

    g, variables, _ = cable_residual_W(tau_beta)
    s = _sym()
    at = {c: 0 for c in (*s["v"], *s["om"])}
    L0, p1, p2, alpha = variables[:4]
    W = variables[4:]

    def jac(rows, cols):
        return sp.Matrix([[sp.diff(g[i], c).subs(at) for c in cols] for i in rows])

    EI, Ea, Es = [0, 1], [2], list(range(3, 9))
    return {
        "A'": jac(EI, [L0]),
        "B1": jac(EI, W),
        "B2": jac(Ea, W),
        "C1": jac(EI, [p1]),
        "C2": jac(EI, [p2]),
        "C3": jac(EI, [alpha]),
        "C1^alpha": jac(Ea, [alpha]),
        "C1^s": jac(Es, [p1]),
        "C2^s": jac(Es, [p2]),
        "C3^s": jac(Es, [alpha]),
        "B^s": jac(Es, W),
    }

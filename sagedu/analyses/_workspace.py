"""Workspace cross-sections: singularity curves, length-limit curves, and paths between IK
solutions (the paper's Fig. 4 right, and two items of its conclusion).

In a plane of poses (two position coordinates free, the third and the orientation fixed: the
paper's ``z_g = 2``, ``R = I``) the IK solutions of a 6-cable robot form a surface over the
plane that folds along curves, the *sing* curves of Fig. 4 (right), where two IK branches meet;
a branch's part of the cross-section ends there or where some rest length reaches its limit
(``L0_i = max_length``, a *length-limit* curve). Both kinds of curve are one-dimensional
solution sets of a system one equation short of square, followed here by pseudo-arclength:

* :class:`FoldCurve` -- the Moore-Spence system of :class:`sagedu.analyses.MooreSpence`
  (``F = 0``, ``F_u v = 0``, ``l . v = 1``, with ``u`` the cable unknowns ``L0, Fx, Fz, alpha``)
  with both plane coordinates free: ``2N + 1`` equations, ``2N + 2`` unknowns;
* :class:`LengthCurve` -- the IK equations with both plane coordinates free and the row
  ``L0_i - max_length = 0``.

:func:`trace_curve` follows either from a point by the step-halving walk of
:func:`sagedu.continuation.walk` (a pseudo-arclength predictor-corrector is one step); the
step is also refused when the chord between consecutive points could leave the curve by more
than ``chord_tol`` in the plane, so that the polyline of the traced points stays within it.
Every point's residual is recorded; :meth:`Curve.certify_sample` proves a sample of points in
ball arithmetic (:func:`sagedu.solvers.certify` on the square system obtained by pinning one
plane coordinate, :class:`Pinned`). Along the curve the events of the issue are recorded: where
a fold curve meets a length limit (located on the curve), where the classification changes
(``det J`` or ``det J_FK`` changes sign: a parallel-robot or combined singularity), where the
curve leaves the box, or where it closes.

A branch is named by the sign of ``det J_IK`` (the paper's square matrix at fixed ``alpha``,
rows and columns scaled as in :func:`sagedu.analyses.classify`): the two branches that meet
at a fold have opposite signs. :func:`cross_section` finds and traces every curve reachable from
seeds (the IK solutions at a reference pose, and scan lines across the box), splits them into
pieces of one branch, and says which pieces bound the region where a branch exists within the
limits (``active``). :func:`grid_section` is the independent check: a grid of complete IK
searches, classified point by point.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.analyses._singularity import MooreSpence, classify
from sagedu.continuation._continuation import follow_arclength, walk
from sagedu.errors import ConvergenceError, Interrupted, InvalidInputError, SageduError
from sagedu.model._robot import Robot
from sagedu.solvers._certify import certify
from sagedu.solvers._newton import newton
from sagedu.systems._constructors import ik_system
from sagedu.systems._protocol import OneEquationMore, scaled_jacobian
from sagedu.systems._system import System

__all__ = ["Plane", "FoldCurve", "LengthCurve", "Pinned", "Curve", "CurveEvent",
           "trace_curve", "point_dets", "CrossSection", "cross_section", "full_system",
           "GridSection", "grid_section", "cross_sections",
           "crossings_parity", "plane_system", "fold_curve_at", "length_curve_at",
           "solve_square", "PathAnswer", "det_J_IK_sign", "ik_path", "search_path",
           "scaled_conditioning", "certify_path", "path_extremes", "fold_cusps",
           "around_cusp", "CUSP_CHORD",
           "CombinedSystem", "CombinedSearch", "combined_singularities"]


# ------------------------------------------------------------------ the plane


@dataclass(frozen=True)
class Plane:
    """A plane of poses: one position coordinate fixed, the orientation fixed.

    Attributes
    ----------
    fixed : str
        The fixed coordinate, ``"x"``, ``"y"`` or ``"z"``.
    value : str
        Its value as written (decimal text, m): the systems use it exactly.
    orientation : tuple of 3 str
        Roll, pitch, yaw as written (rad); the paper's ``R = I`` by default.

    Examples
    --------
    >>> p = Plane.parse("z=2")
    >>> p.coords, p.fixed, p.value
    (('x', 'y'), 'z', '2')
    >>> p.pose(1.196, 11.83)
    [1.196, 11.83, '2', '0', '0', '0']
    >>> Plane.parse("w=1")
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: plane must read x=V, y=V or z=V, not 'w=1'
    """

    fixed: str
    value: str
    orientation: tuple = ("0", "0", "0")

    @classmethod
    def parse(cls, text: str) -> Plane:
        """The plane of ``"z=2"`` (or ``x=...``, ``y=...``).

        Parameters
        ----------
        text : str

        Returns
        -------
        Plane

        Raises
        ------
        InvalidInputError
            Not of the form ``c=V`` with ``c`` in x, y, z and ``V`` a finite number.

        Examples
        --------
        See the class example.
        """
        name, sep, val = str(text).replace(" ", "").partition("=")
        bad = InvalidInputError(f"plane must read x=V, y=V or z=V, not {text!r}")
        if not sep or name not in ("x", "y", "z"):
            raise bad
        try:
            if not math.isfinite(float(val)):
                raise bad
        except ValueError:
            raise bad from None
        return cls(name, val)

    @property
    def coords(self) -> tuple[str, str]:
        """The two free coordinates, in the order x, y, z."""
        a, b = (c for c in ("x", "y", "z") if c != self.fixed)
        return a, b

    def pose(self, a, b) -> list:
        """The six pose coordinates of the point ``(a, b)`` of the plane.

        Parameters
        ----------
        a, b : float
            The free coordinates (m).

        Returns
        -------
        list
            x, y, z, roll, pitch, yaw (the fixed ones as written).

        Examples
        --------
        See the class example.
        """
        out: list = [None, None, None, *self.orientation]
        out[("x", "y", "z").index(self.fixed)] = self.value
        c1, c2 = self.coords
        out[("x", "y", "z").index(c1)] = a
        out[("x", "y", "z").index(c2)] = b
        return out


def plane_system(robot: Robot, plane: Plane, a: float, b: float) -> System:
    """The IK system at the point ``(a, b)`` of ``plane`` with both free coordinates as
    unknowns (and the angles ``alpha``, eq. 3): ``3n + 2`` unknowns, ``3n`` equations.

    Parameters
    ----------
    robot : Robot
    plane : Plane
    a, b : float
        The point (its values are unknowns; they set the fixed values' system).

    Returns
    -------
    System
        The IK system at that pose with the plane's two coordinates freed
        (:meth:`sagedu.systems.System.free`), first among the unknowns.

    Examples
    --------
    >>> from sagedu import robots
    >>> aug = plane_system(robots.marionet_crane(), Plane.parse("z=2"), 1.196, 11.83)
    >>> aug.names[:3], aug.n_unknowns, aug.n_equations
    (['x_g', 'y_g', 'L0_1'], 26, 24)
    """
    ik = ik_system(robot, plane.pose(a, b))
    c1, c2 = plane.coords
    return ik.free(c1).free(c2)


# ------------------------------------------------------------------ curve systems


class FoldCurve(MooreSpence):
    """The Moore-Spence system of a fold with two parameters free: its solutions form the
    fold (*sing*) curve in the plane.

    Unknowns ``w = (y, v)`` with ``y`` the unknowns of ``aug`` (both plane coordinates, then
    ``L0, Fx, Fz, alpha``) and ``v`` a null vector of ``F_u`` (the columns of the cable
    unknowns); equations those of :class:`sagedu.analyses.MooreSpence`, whose evaluation
    (every backend, second derivatives for certificates) this class reuses: one equation short
    of square.

    Parameters
    ----------
    aug : System
        :func:`plane_system`, two pose coordinates free.
    y0 : array
        A point of ``aug`` near the fold curve (sets the scales).
    v0 : array (aug.n_equations,)
        An approximate null vector of ``F_u`` there (sets ``l`` and the scale of ``v``).
    columns : sequence of int, optional
        The columns of ``aug``'s Jacobian that ``v`` multiplies (default: every column but the
        pose coordinates'); :class:`CombinedSystem` also uses those of ``J_FK``.

    Examples
    --------
    >>> from sagedu import robots
    >>> aug = plane_system(robots.marionet_crane(), Plane.parse("z=2"), 1.196, 11.83)
    >>> y0 = aug.pack(q=aug.q, L0=np.full(6, 15.0), Fx=np.full(6, 100.0),
    ...               Fz=np.full(6, -100.0), alpha=aug.alpha)
    >>> fc = FoldCurve(aug, y0, np.ones(24))
    >>> fc.n_unknowns, fc.n_equations, fc.is_square
    (50, 49, False)
    >>> w = fc.pack(y0, np.ones(24))
    >>> e = np.zeros(50); e[1] = 1e-5  # the column of y_g
    >>> fd = (fc.residual(w + e) - fc.residual(w - e)) / 2e-5
    >>> bool(np.allclose(fd, fc.jacobian(w)[:, 1], rtol=1e-6, atol=1e-6))
    True
    """

    kind = "fold curve"
    is_square = False

    def __init__(self, aug: System, y0, v0, columns=None):
        self.aug = aug
        self.param = aug.layout.pose_unknowns[0]
        self.N = aug.n_equations
        npose = len(aug.layout.pose_unknowns)
        # the null vector's columns: the cable unknowns (J_IK's block) unless given
        self.ucols = list(range(npose, aug.n_unknowns)) if columns is None else list(columns)
        y0 = np.asarray(y0, dtype=float)
        v0 = np.asarray(v0, dtype=float)
        self._yscale = aug.unknown_scale(y0)
        self._vscale = np.full(len(v0), float(np.max(np.abs(v0))))
        self.l = v0 / float(v0 @ v0)
        g = np.abs(np.asarray(aug.jacobian(y0), dtype=float)[:, self.ucols]) @ np.abs(v0)
        self._gscale = np.maximum(g, 1e-12 * float(np.max(g)))


class Pinned(OneEquationMore):
    """A system made one equation longer by the row ``w_k - value = 0``.

    On a curve system (one equation short of square) this is the square system of one point
    of the curve: with ``k`` a plane coordinate, the certificate of a sample point or the end
    of a curve on the box; with ``k`` the column of an ``L0_i``, where a fold curve meets a
    length limit. On :func:`plane_system` with ``k`` the column of ``L0_i`` it is a curve
    system, :class:`LengthCurve`.

    Parameters
    ----------
    base : System, FoldCurve or Pinned
    k : int
        Column of ``w`` pinned.
    value : float
        Its value (exact as given).

    Examples
    --------
    >>> from sagedu import robots
    >>> aug = plane_system(robots.marionet_crane(), Plane.parse("z=2"), 1.196, 11.83)
    >>> sq = Pinned(LengthCurve(aug, 2, 25.0), 1, 11.83)
    >>> sq.is_square, sq.n_unknowns, sq.n_equations
    (True, 26, 26)
    """

    def __init__(self, base, k: int, value: float):
        self.base = base
        self.k = int(k)
        self.value = value

    @property
    def aug(self) -> System:
        """The kinematic system underneath (the plane's)."""
        return getattr(self.base, "aug", self.base)

    @property
    def is_square(self) -> bool:
        """One row more than the base."""
        return self.n_unknowns == self.n_equations

    @property
    def inner(self):
        """The base: the unknowns are its own, the equations its own and the pin."""
        return self.base

    @property
    def positive(self) -> np.ndarray:
        """The base's."""
        return self.base.positive

    @property
    def equation_scale(self) -> np.ndarray:
        """The base's, and the pinned unknown's natural size."""
        return np.concatenate([self.base.equation_scale, [max(1.0, abs(float(self.value)))]])

    def unknown_scale(self, w) -> np.ndarray:
        """The base's."""
        return self.base.unknown_scale(w)

    def split(self, w):
        """The base's ``(y, v)`` (``(w, empty)`` on a kinematic system)."""
        split = getattr(self.base, "split", None)
        return split(w) if split is not None else (w, w[:0])

    def residual(self, w, bk=None) -> np.ndarray:
        """The base's residual and ``w_k - value``."""
        R = self.base.residual(w, bk)
        return np.concatenate([R, np.array([w[self.k] - self.value], dtype=R.dtype)])

    def jacobian(self, w, bk=None) -> np.ndarray:
        """The base's Jacobian and the unit row of ``w_k``."""
        J = self.base.jacobian(w, bk)
        return np.vstack([J, _unit_row(J, self.k)])

    def derivatives(self, w, order: int, bk=None):
        """The base's (the pin is linear)."""
        return self.base.derivatives(w, order, bk)


class LengthCurve(Pinned):
    """The IK with two plane coordinates free and one rest length at its limit: its
    solutions form a length-limit curve ``L0_i = max_length`` (:class:`Pinned` on
    :func:`plane_system`).

    Parameters
    ----------
    aug : System
        :func:`plane_system`.
    cable : int
        The cable, from 0.
    max_length : float
        The limit, m.

    Examples
    --------
    >>> from sagedu import robots
    >>> aug = plane_system(robots.marionet_crane(), Plane.parse("z=2"), 1.196, 11.83)
    >>> lc = LengthCurve(aug, 2, 25.0)
    >>> lc.n_unknowns, lc.n_equations, lc.names[lc.k], lc.is_square
    (26, 25, 'L0_3', False)
    """

    kind = "length curve"

    def __init__(self, aug: System, cable: int, max_length: float):
        self.cable = int(cable)
        self.max_length = float(max_length)
        super().__init__(aug, aug.index(f"L0_{self.cable + 1}"), self.max_length)


def _unit_row(J: np.ndarray, k: int) -> np.ndarray:
    """The row ``e_k`` in the dtype of ``J`` (int 0 and 1 are exact in every backend)."""
    row = np.zeros((1, J.shape[1]), dtype=J.dtype)
    row[0, k] = 1
    return row


# ------------------------------------------------------------------ diagnostics


def full_system(robot: Robot, pose) -> System:
    """The IK equations with all six pose coordinates and the angles ``alpha`` unknown
    (``3n`` equations, ``4n + 6`` unknowns): one Jacobian holds ``J_IK`` (rows ``E_I, E_s``,
    columns ``L0, Fx, Fz``), ``J_FK`` (all rows; columns pose, ``Fx, Fz, alpha``: eq. 7 with
    pose-coordinate columns) and, through ``J = V U`` (paper section II), the wrench matrix.

    Parameters
    ----------
    robot : Robot
    pose : 6 coordinates
        Any pose below the anchors (the values are unknowns).

    Returns
    -------
    System
        The IK system at ``pose`` with ``x, y, z, roll, pitch, yaw`` freed, in that order.

    Examples
    --------
    >>> from sagedu import robots
    >>> S = full_system(robots.marionet_crane(), [1.196, 11.83, 2, 0, 0, 0])
    >>> S.n_unknowns, S.n_equations, S.names[5]
    (30, 24, 'yaw')
    """
    sys = ik_system(robot, pose)
    for c in ("x", "y", "z", "roll", "pitch", "yaw"):
        sys = sys.free(c)
    return sys


def point_dets(full: System, u) -> dict:
    """Signed determinants at a state, for branch names and events (float64).

    ``det_J_IK`` and ``det_J_FK`` are those of the paper's matrices scaled as
    :func:`sagedu.analyses.classify` scales them (rows by the equations' natural sizes,
    columns by the unknowns'), ``J_FK`` with pose-coordinate columns (its determinant differs
    from eq. 7's twist form by the constant factor ``det T`` at a fixed orientation); ``det_J``
    is the wrench matrix of eq. 5, ``J = V U``.

    Parameters
    ----------
    full : System
        :func:`full_system`.
    u : array (full.n_unknowns,)
        The state.

    Returns
    -------
    dict
        ``det_J_IK``, ``det_J_FK``, ``det_J`` (floats), ``min_Fx`` (N), ``max_L0`` (m).

    Examples
    --------
    At an IK solution of MARIONET-CRANE (section III.A.2), ``det J`` agrees with
    :func:`sagedu.wrench_matrix`:

    >>> from sagedu import robots
    >>> from sagedu.model import wrench_matrix
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.analyses import ik_solutions
    >>> robot = robots.marionet_crane()
    >>> s = ik_solutions(robot, MARIONET_POSE, max_starts=3)[0]
    >>> S = full_system(robot, s.system.q)
    >>> d = point_dets(S, S.pack(q=s.system.q, L0=s.L0, Fx=s.Fx, Fz=s.Fz, alpha=s.alpha))
    >>> W = wrench_matrix(robot, s.system.q, s.Fx, s.Fz)
    >>> bool(np.isclose(d["det_J"], np.linalg.det(W))), bool(d["det_J_IK"] != 0)
    (True, True)
    """
    u = np.asarray(u, dtype=float)
    n = full.robot.n
    _, L0, Fx, Fz, _ = full.unpack(u)
    J = scaled_jacobian(full, u)
    ik_rows = list(range(2 * n)) + list(range(3 * n, 3 * n + 6))
    ik_cols = list(range(6, 6 + 3 * n))
    fk_cols = list(range(6)) + list(range(6 + n, 6 + 4 * n))
    # J = V U: the static rows' (Fx, Fz) columns times the cable directions (cos, sin beta),
    # unscaled (the static rows and force columns share the platform weight and force scale)
    Jr = np.asarray(full.jacobian(u), dtype=float)[-6:]
    tau = np.hypot(Fx, Fz)
    W = Jr[:, 6 + n:6 + 2 * n] * (Fx / tau) + Jr[:, 6 + 2 * n:6 + 3 * n] * (Fz / tau)
    return {"det_J_IK": float(np.linalg.det(J[np.ix_(ik_rows, ik_cols)])),
            "det_J_FK": float(np.linalg.det(J[:, fk_cols])),
            "det_J": float(np.linalg.det(W)) if n == 6 else math.nan,
            "min_Fx": float(np.min(Fx)), "max_L0": float(np.max(L0))}


# ------------------------------------------------------------------ tracing


@dataclass(frozen=True)
class CurveEvent:
    """Something that happens between points ``index - 1`` and ``index`` of a curve.

    Attributes
    ----------
    kind : str
        ``"length_limit"`` (some ``L0_i`` reaches its limit: on a fold curve, where it meets
        a length-limit curve), ``"branch_change"`` (``det J_IK`` changes sign: a length-limit
        curve crosses the fold), ``"det_J_sign"`` (parallel-robot singularity between the
        points), ``"det_J_FK_sign"`` (``J_FK`` singular between the points: on a fold curve a
        combined singularity), ``"box"`` (the curve leaves the box), ``"closed"``.
    index : int
    cable : int or None
        The cable (from 1) of a length event.
    point : tuple of 2 floats
        Where, in the plane (the located point when ``located``).
    located : bool
        The point solves the curve's system with the event's equation added (Newton).
    note : str

    Examples
    --------
    >>> CurveEvent("box", 12, None, (1.0, 2.0)).kind
    'box'
    """

    kind: str
    index: int
    cable: int | None
    point: tuple
    located: bool = False
    note: str = ""
    w: np.ndarray | None = field(default=None, repr=False, compare=False)


@dataclass
class Curve:
    """A traced curve of the plane (fold or length limit).

    Attributes
    ----------
    kind : str
        ``"sing"`` or ``"length"``.
    cable : int or None
        The cable (from 1) of a length-limit curve.
    system : FoldCurve or LengthCurve
        The curve's system (``w`` are its unknowns).
    plane : Plane or None
        None for a curve in a plane of lengths (:mod:`sagedu.analyses`).
    w : ndarray (m, n_unknowns)
        The traced points, in order.
    residuals : ndarray (m,)
        ``max_i |R_i(w)| / scale_i`` at each point (float64).
    dets : dict of ndarray
        :func:`point_dets` along the curve (one value per point).
    L0 : ndarray (m, n)
        Rest lengths along the curve.
    events : list of CurveEvent
    closed : bool
    stopped : tuple of 2 str
        Why each end stopped (backward end, forward end).
    certificates : dict
        Point index -> :class:`sagedu.solvers.Certificate` (:meth:`certify_sample`).
    types : dict
        Point index -> classification type (:func:`sagedu.analyses.classify`, float64).
    seconds : float
    max_length : float or None
        The length limit of the section.
    coords : (int, int)
        The columns of ``w`` that are the plane's coordinates (:func:`trace_curve`).
    """

    kind: str
    cable: int | None
    system: Any
    plane: Plane | None
    w: np.ndarray
    residuals: np.ndarray
    dets: dict
    L0: np.ndarray
    events: list = field(default_factory=list)
    closed: bool = False
    stopped: tuple = ("", "")
    certificates: dict = field(default_factory=dict)
    types: dict = field(default_factory=dict)
    seconds: float = 0.0
    max_length: float | None = None
    coords: tuple = (0, 1)

    @property
    def points(self) -> np.ndarray:
        """The traced points in the plane's two coordinates, ``(m, 2)``."""
        return self.w[:, list(self.coords)]

    def state(self, k: int) -> dict:
        """The IK state at point k: ``pose``, ``L0``, ``Fx``, ``Fz``, ``alpha`` (float64)."""
        y, _ = self.system.split(self.w[k])
        return self.system.aug.state(y)

    def pinned(self, k: int) -> Pinned:
        """The square system of point k: the plane coordinate along which the curve moves
        most there is pinned at its value (the curve crosses that line transversally)."""
        j = max(0, min(k, len(self.w) - 2))
        P = self.points
        d = np.abs(P[j + 1] - P[j]) if len(self.w) > 1 else np.array([0, 1])
        c = self.coords[int(np.argmax(d))]
        return Pinned(self.system, c, float(self.w[k, c]))

    def certify_sample(self, count: int = 5, dps: int | None = None,
                       own_scales: bool = False) -> dict:
        """Prove ``count`` points spread along the curve in ball arithmetic, a Kantorovich
        certificate of the pinned square system (:meth:`pinned`), and every point where it
        meets a length limit (the curve's system with that ``L0_i = max_length``).

        Parameters
        ----------
        count : int
        dps : int, optional
            Digits of the certificate (default float64's).
        own_scales : bool
            Certify each point in the unknowns' scales of that point (its fold system rebuilt
            there), not of the trace's start: along COGIRO's FK fold curves a force grows by
            orders of magnitude (:mod:`sagedu.analyses`).

        Returns
        -------
        dict
            :attr:`certificates`, updated.
        """
        m = len(self.w)
        idx = sorted(set(np.linspace(0, m - 1, min(count, m)).round().astype(int).tolist()))
        for k in idx:
            if k not in self.certificates:
                square = self.pinned(k)
                if own_scales:
                    fc = self.system
                    y, v = fc.split(self.w[k])
                    square = Pinned(FoldCurve(fc.aug, y, v, columns=fc.ucols), square.k,
                                    square.value)
                self.certificates[k] = certify(square, self.w[k], dps=dps)
        for e in self.events:
            if e.kind == "length_limit" and e.located and e.index < m and \
                    self.max_length is not None and np.array_equal(self.w[e.index], e.w):
                # where the curve meets a limit: the curve's system with L0_i pinned there
                sq = Pinned(self.system, self.system.aug.index(f"L0_{e.cable}"),
                            self.max_length)
                self.certificates[e.index] = certify(sq, self.w[e.index], dps=dps)
        return self.certificates

    def classify_sample(self, count: int = 20) -> dict:
        """The type of ``count`` points spread along the curve (float64 ranks,
        :func:`sagedu.analyses.classify` without proofs): ``"full IK"`` on a fold curve
        away from special points, ``"regular"`` on a length-limit curve."""
        m = len(self.w)
        for k in sorted(set(np.linspace(0, m - 1, min(count, m)).round().astype(int).tolist())):
            st = self.state(k)
            self.types[k] = classify(self.system.aug.robot, st["pose"], st["L0"], st["Fx"],
                                     st["Fz"], st["alpha"], confirm=False).type
        return self.types

    def branches(self) -> np.ndarray:
        """``+1`` / ``-1``: the sign of ``det J_IK`` at each point (0 on a fold curve, where
        the two branches meet)."""
        if self.kind == "sing":
            return np.zeros(len(self.w), dtype=int)
        return np.sign(self.dets["det_J_IK"]).astype(int)


class _Stop(Exception):
    """Raised inside a walk's step to end the trace (the box, a closed curve)."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def _tangent(Jz: np.ndarray, prev: np.ndarray) -> np.ndarray:
    """Unit null vector of ``Jz`` (one row short of square), oriented along ``prev``."""
    A = np.vstack([Jz, prev])
    rhs = np.zeros(A.shape[0])
    rhs[-1] = 1.0
    t = np.linalg.solve(A, rhs)
    return t / np.linalg.norm(t)


def _null(A: np.ndarray) -> np.ndarray:
    """The right singular vector of the smallest singular value."""
    return np.linalg.svd(A)[2][-1]


def solve_square(system, w0, max_iter: int = 30):
    """Newton (float64) on a square curve system (:class:`Pinned`, :class:`CombinedSystem`).

    Parameters
    ----------
    system : square system
    w0 : array
        The start.
    max_iter : int

    Returns
    -------
    ndarray or None
        The solution, or None if Newton did not converge.

    Examples
    --------
    The point of the limit ``L0_3 = 25`` on the line ``y_g = 11.83`` (the blue curve of the
    paper's Fig. 4 right, as ``sagedu figures`` draws it), from the IK solution 1 at the pose of
    section III.A.2 (``L0_3 = 22.46`` there):

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.analyses import ik_solutions
    >>> robot = robots.marionet_crane()
    >>> s = max(ik_solutions(robot, MARIONET_POSE), key=lambda s: s.L0[2])
    >>> aug = plane_system(robot, Plane.parse("z=2"), *MARIONET_POSE[:2])
    >>> y = aug.pack(q=aug.q, L0=s.L0, Fx=s.Fx, Fz=s.Fz, alpha=s.alpha)
    >>> w = solve_square(Pinned(LengthCurve(aug, 2, 25.0), 1, 11.83), y)
    >>> float(w[aug.index("L0_3")]), float(w[1]), bool(w[0] < 1.196)
    (25.0, 11.83, True)
    """
    r = newton(system, np.asarray(w0, dtype=float), max_iter=max_iter, check_start=False)
    return r.u if r.converged else None


def _trace_one(cs, w0, t0, box, h, h_max, h_min, chord_tol, max_points, on_point,
               coords=(0, 1)):
    """Follow ``cs`` from ``w0`` along ``t0`` (scaled tangent); returns (points, reason)."""
    s = cs.unknown_scale(w0)
    e = cs.equation_scale

    def scaled_jac(w):
        return np.asarray(cs.jacobian(w), dtype=float) * s / e[:, None]

    pts = [np.asarray(w0, dtype=float)]
    travelled = [0.0]
    cc = list(coords)

    def advance(a, b, state):
        w, t, Jz = state
        step = b - a
        z0 = w / s
        zp = z0 + step * t
        A = np.vstack([Jz, t])
        z = zp.copy()
        ok = False
        it = 0
        for it in range(8):  # noqa: B007 (read after the loop)
            try:
                F = np.asarray(cs.residual(z * s), dtype=float) / e
            except SageduError:
                return None
            G = np.concatenate([F, [t @ (z - zp)]])
            try:
                dz = np.linalg.solve(A, -G)
            except np.linalg.LinAlgError:
                return None
            z = z + dz
            if not np.all(np.isfinite(z)):
                return None
            if np.max(np.abs(dz)) < 1e-11 and np.max(np.abs(F)) < 1e-8:
                ok = True
                break
        wn = z * s
        if not ok or not all(wn[k] > 0 for k in cs.positive):
            return None
        # chord vs arc: the corrector moved the point by ~ kappa h^2 / 2 normal to the
        # tangent; the chord strays from the arc by a quarter of that
        dev = float(np.linalg.norm((z - zp)[cc] * s[cc])) / 4
        if dev > chord_tol:
            return None
        try:
            Jn = scaled_jac(wn)
            tn = _tangent(Jn, t)
        except (SageduError, np.linalg.LinAlgError):
            return None
        if tn @ t < 0.95:
            return None
        pts.append(wn)
        travelled.append(travelled[-1] + step)
        on_point(pts)
        _check_stop(pts, box, travelled, step, s, cc)
        grow = 1.0 if it > 3 else min(2.0, 0.8 * math.sqrt(chord_tol / max(dev, 1e-300)))
        return (wn, tn, Jn), max(grow, 1.0)

    J0 = scaled_jac(pts[0])
    t_start = _tangent(J0, t0)
    try:
        res = walk(advance, (pts[0], t_start, J0), 0.0, math.inf, h, h_min=h_min, h_max=h_max,
                   max_steps=max_points - 1)
        reason = {"step below h_min": "step became too small (singular curve system?)",
                  "max_steps": f"max_points = {max_points} reached"}.get(res.stopped,
                                                                         res.stopped)
    except _Stop as stop:
        reason = stop.reason
    return pts, reason


def _check_stop(pts, box, travelled, step, s, cc=(0, 1)):
    """End the trace where the curve leaves the box or comes back to its start."""
    a, b = pts[-1][list(cc)]
    if box is not None and not (box[0] <= a <= box[1] and box[2] <= b <= box[3]):
        raise _Stop("box")
    if travelled[-1] > 20 * step and len(pts) > 10:
        d = np.linalg.norm((pts[-1] - pts[0]) / s)
        if d < 1.5 * step:
            raise _Stop("closed")


def _clip_to_box(cs, w_in, w_out, box, coords=(0, 1)):
    """The point where the curve crosses the box's edge between ``w_in`` (inside) and
    ``w_out`` (outside), by Newton on the curve pinned at that edge; ``None`` if it fails."""
    best = None
    for j, c in enumerate(coords):
        lo, hi = box[2 * j], box[2 * j + 1]
        for edge in (lo, hi):
            if (w_in[c] - edge) * (w_out[c] - edge) < 0:
                f = (edge - w_in[c]) / (w_out[c] - w_in[c])
                if best is None or f < best[0]:
                    best = (f, c, edge)
    if best is None:
        return None
    f, c, edge = best
    w = solve_square(Pinned(cs, c, float(edge)), w_in + f * (w_out - w_in))
    return w


def trace_curve(cs, w0, box=None, *, h: float = 0.01, h_max: float = 0.05,
                h_min: float = 1e-9, chord_tol: float = 5e-7, max_points: int = 20000,
                progress=None, coords=(0, 1),
                along=None) -> tuple[np.ndarray, bool, tuple[str, str]]:
    """Follow a curve system (one equation short of square) through ``w0`` both ways.

    Each step is one call of :func:`sagedu.continuation.walk`'s ``advance``: a tangent
    predictor of length ``h`` (scaled unknowns), a chord corrector orthogonal to the tangent
    (the bordered Jacobian of the previous point), accepted when Newton converges, every ``L0``
    and ``Fx`` stays > 0, the tangent turns by less than 18 degrees and the chord strays by
    less than ``chord_tol`` (m) from the curve in the plane; a refused step is halved.

    Parameters
    ----------
    cs : FoldCurve or LengthCurve
    w0 : array
        A point of the curve (solves ``cs`` to float64 accuracy).
    box : (amin, amax, bmin, bmax), optional
        Stop where the curve leaves it (the last point is then on the box's edge).
    h, h_max, h_min : float
        First, largest and smallest step (scaled arclength).
    chord_tol : float
        Largest distance (m) in the plane between the polyline and the curve.
    max_points : int
        Per direction.
    progress : callable, optional
        Called with the number of points traced so far.
    coords : (int, int)
        The columns of ``w`` that are the plane's two coordinates (the box's, the chord's):
        the first two for :func:`plane_system`'s curves, the two freed lengths for an FK
        fold curve (:mod:`sagedu.analyses`).
    along : array (n_unknowns,), optional
        Trace one way only, the way whose first step has a positive component along
        ``along`` (to go on from the end of an earlier trace, with the scales of a new
        system); ``stopped[0]`` is then ``"start"``.

    Returns
    -------
    w : ndarray (m, n_unknowns)
        The points in order (the backward half reversed, then the forward half).
    closed : bool
        The curve came back to ``w0`` (the last point repeats the first).
    stopped : (str, str)
        Why the backward and the forward halves stopped.

    Raises
    ------
    sagedu.errors.Interrupted
        Ctrl-C; its ``partial`` is ``(w, False, stopped)`` for the part traced.

    Examples
    --------
    The sing curve of MARIONET-CRANE through the fold of section III.A.2, in a small box:

    >>> from sagedu import robots
    >>> from sagedu.continuation import follow_arclength
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.analyses import ik_solutions
    >>> robot = robots.marionet_crane()
    >>> s = ik_solutions(robot, MARIONET_POSE)[0]
    >>> b = follow_arclength(s.system, s.u, "x", h=0.005, h_max=0.02, max_folds=1,
    ...                      bounds=(1.1, 1.3))
    >>> fc, w0 = fold_curve_at(robot, Plane.parse("z=2"), b.state(b.folds[0].index))
    >>> round(float(w0[0]), 12), float(w0[1])
    (1.198951043624, 11.83)
    >>> W, closed, stopped = trace_curve(fc, w0, (1.195, 1.205, 11.825, 11.835))
    >>> closed, stopped
    (False, ('left the box', 'left the box'))
    >>> bool(np.max([np.abs(fc.residual(w) / fc.equation_scale).max() for w in W]) < 1e-9)
    True
    """
    w0 = np.asarray(w0, dtype=float)
    s = cs.unknown_scale(w0)
    J0 = np.asarray(cs.jacobian(w0), dtype=float) * s / cs.equation_scale[:, None]
    t0 = _null(J0)
    signs: tuple[float, ...] = (1.0, -1.0)
    if along is not None:
        signs = (1.0 if float(t0 @ (np.asarray(along, dtype=float) / s)) >= 0 else -1.0,)
    halves = []
    count = [0]

    def on_point(pts):
        count[0] += 1
        if progress is not None:
            progress(count[0])

    try:
        for sign in signs:
            pts, reason = _trace_one(cs, w0, sign * t0, box, h, h_max, h_min, chord_tol,
                                     max_points, on_point, coords)
            if reason == "box":
                clip = _clip_to_box(cs, pts[-2], pts[-1], box, coords)
                pts = pts[:-1] + ([clip] if clip is not None else [])
                reason = "left the box"
            elif reason == "closed":
                pts = pts[:-1] + [w0.copy()]
                halves.append((pts, reason))
                break
            halves.append((pts, reason))
    except KeyboardInterrupt as exc:
        done = halves[0][0] if halves else [w0]
        raise Interrupted((np.array(done), False, ("interrupted", "interrupted")),
                          "curve tracing") from exc
    if along is not None:
        return np.array(halves[0][0]), halves[0][1] == "closed", ("start", halves[0][1])
    if len(halves) == 1:
        return np.array(halves[0][0]), True, ("closed", "closed")
    fwd, back = halves
    w = np.array(back[0][::-1] + fwd[0][1:])
    return w, False, (back[1], fwd[1])


# ------------------------------------------------------------------ curves from seeds


def fold_curve_at(robot: Robot, plane: Plane, state: dict, pin: int = 1) -> tuple:
    """The fold curve system near a state close to a fold, and its point there.

    Parameters
    ----------
    robot : Robot
    plane : Plane
    state : dict
        ``pose``, ``L0``, ``Fx``, ``Fz``, ``alpha`` close to a fold (for example the point of
        an arclength branch where its tangent turned).
    pin : int
        The plane coordinate (0 or 1) kept at its value while Newton finds the fold.

    Returns
    -------
    (FoldCurve, ndarray)
        The system and the fold point ``w``.

    Raises
    ------
    ConvergenceError
        No fold near the state.

    Examples
    --------
    See :func:`trace_curve`.
    """
    cs0, y = _curve_base(robot, plane, state)
    sc = cs0.unknown_scale(y)
    Fu = np.asarray(cs0.jacobian(y), dtype=float)[:, 2:] * sc[2:] / cs0.equation_scale[:, None]
    v0 = _null(Fu) * sc[2:]
    fc = FoldCurve(cs0, y, v0)
    w = solve_square(Pinned(fc, pin, float(y[pin])), fc.pack(y, v0))
    if w is None:
        raise ConvergenceError("no fold near this state: Newton on the Moore-Spence system "
                               "failed")
    return FoldCurve(cs0, fc.split(w)[0], fc.split(w)[1]), w


def _curve_base(robot: Robot, plane: Plane, state: dict):
    """The plane system at a state's pose, and the state as its unknown vector."""
    q = np.asarray(state["pose"], dtype=float)
    ia, ib = (("x", "y", "z").index(c) for c in plane.coords)
    aug = plane_system(robot, plane, float(q[ia]), float(q[ib]))
    y = aug.pack(q=aug.q, L0=state["L0"], Fx=state["Fx"], Fz=state["Fz"], alpha=state["alpha"])
    y[0], y[1] = q[ia], q[ib]
    return aug, np.asarray(y, dtype=float)


def length_curve_at(robot: Robot, plane: Plane, state: dict, cable: int, max_length: float,
                    pin: int = 1) -> tuple:
    """The length-limit curve system of ``cable`` near a state where its ``L0`` is close to
    ``max_length``, and its point there (Newton with the plane coordinate ``pin`` fixed).

    Parameters
    ----------
    robot, plane, state, pin
        As :func:`fold_curve_at`.
    cable : int
        From 0.
    max_length : float
        The limit, m.

    Returns
    -------
    (LengthCurve, ndarray)

    Raises
    ------
    ConvergenceError
        Newton did not converge.

    Examples
    --------
    The same point as in :func:`solve_square`'s example:

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.analyses import ik_solutions
    >>> robot = robots.marionet_crane()
    >>> s = max(ik_solutions(robot, MARIONET_POSE), key=lambda s: s.L0[2])
    >>> lc, w = length_curve_at(robot, Plane.parse("z=2"), s.state, 2, 25.0)
    >>> float(w[lc.k]), float(w[1])
    (25.0, 11.83)
    """
    aug, y = _curve_base(robot, plane, state)
    lc = LengthCurve(aug, cable, max_length)
    w = solve_square(Pinned(lc, pin, float(y[pin])), y)
    if w is None:
        raise ConvergenceError(f"no point of L0_{cable + 1} = {max_length} near this state")
    return lc, w


def _curve_record(kind, cable, cs, plane, w, closed, stopped, max_length, seconds) -> Curve:
    """A :class:`Curve` with its per-point diagnostics and events."""
    robot = cs.aug.robot
    full = full_system(robot, cs.aug.q)
    res, L0s = [], []
    dets: dict[str, list] = {"det_J_IK": [], "det_J_FK": [], "det_J": [], "min_Fx": []}
    for wk in w:
        R = np.asarray(cs.residual(wk), dtype=float) / cs.equation_scale
        res.append(float(np.max(np.abs(R))))
        y, _ = cs.split(wk)
        q, L0, Fx, Fz, al = cs.aug.unpack(y)
        d = point_dets(full, full.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=al))
        for k in dets:
            dets[k].append(d[k])
        L0s.append(np.asarray(L0, dtype=float))
    curve = Curve(kind, cable, cs, plane, np.asarray(w), np.array(res),
                  {k: np.array(v) for k, v in dets.items()}, np.array(L0s), [], closed,
                  stopped, seconds=seconds, max_length=max_length)
    _find_events(curve, max_length)
    return curve


def _find_events(curve: Curve, max_length):
    """Sign changes along the curve (module docstring), the length ones located."""
    cs = curve.system
    ev = curve.events
    m = len(curve.w)
    if max_length is not None:
        for i in range(curve.L0.shape[1]):
            if curve.kind == "length" and curve.cable is not None and i == curve.cable - 1:
                continue
            g = curve.L0[:, i] - max_length
            # points already on the limit (inserted by _insert_event_points) are events
            for k in np.nonzero(np.abs(g) <= 1e-12 * max_length)[0]:
                ev.append(CurveEvent("length_limit", int(k), i + 1, tuple(
                    float(v) for v in curve.w[k, :2]), True,
                    f"L0_{i + 1} reaches {max_length:g} m", curve.w[k]))
            for k in np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0] + 1:
                f = g[k - 1] / (g[k - 1] - g[k])
                guess = curve.w[k - 1] + f * (curve.w[k] - curve.w[k - 1])
                wk = solve_square(Pinned(cs, cs.aug.index(f"L0_{i + 1}"), max_length), guess)
                pt = tuple(float(v) for v in (wk if wk is not None else guess)[:2])
                ev.append(CurveEvent("length_limit", int(k), i + 1, pt, wk is not None,
                                     f"L0_{i + 1} reaches {max_length:g} m", wk))
    names = {"det_J": ("det_J_sign", "det J changes sign: a parallel-robot singularity"),
             "det_J_FK": ("det_J_FK_sign", "det J_FK changes sign: J_FK singular between "
                          "these points")}
    if curve.kind == "length":
        names["det_J_IK"] = ("branch_change", "det J_IK changes sign: the curve crosses a "
                             "fold, from one branch to the other")
    for key, (kind, note) in names.items():
        g = curve.dets[key]
        for k in np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0] + 1:
            f = g[k - 1] / (g[k - 1] - g[k])
            pt = tuple(float(v) for v in curve.w[k - 1, :2] + f * (curve.w[k, :2] -
                                                                     curve.w[k - 1, :2]))
            ev.append(CurveEvent(kind, int(k), None, pt, False, note))
    P = curve.points
    d = np.diff(P, axis=0)
    for k in np.nonzero(np.einsum("ij,ij->i", d[:-1], d[1:]) < 0)[0] + 1:
        ev.append(CurveEvent("cusp", int(k), None, tuple(float(v) for v in P[k]), False,
                             "the curve turns back in the plane (a cusp of its projection)"))
    for end, why in zip((0, m - 1), curve.stopped, strict=True):
        if why == "left the box":
            ev.append(CurveEvent("box", end, None, tuple(float(v) for v in P[end]), True,
                                 "the curve leaves the box"))
    ev.sort(key=lambda e: e.index)


def _polyline_distance(P: np.ndarray, p) -> tuple[float, int]:
    """Distance from ``p`` to the polyline ``P`` (m, d) and the segment reached."""
    p = np.asarray(p, dtype=float)
    if len(P) == 1:
        return float(np.linalg.norm(P[0] - p)), 0
    a, b = P[:-1], P[1:]
    d = b - a
    L2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / L2, 0.0, 1.0)
    dist = np.linalg.norm(a + t[:, None] * d - p, axis=1)
    k = int(np.argmin(dist))
    return float(dist[k]), k


def crossings_parity(polylines, p0, p1) -> int:
    """Parity of the number of proper crossings of the segment ``p0 p1`` with polylines.

    Parameters
    ----------
    polylines : list of arrays (m, 2)
    p0, p1 : 2 floats

    Returns
    -------
    int
        0 or 1.

    Examples
    --------
    >>> square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)
    >>> crossings_parity([square], (0.5, 0.5), (2.0, 0.5)), crossings_parity([square],
    ...     (0.5, 0.5), (0.7, 0.2))
    (1, 0)
    """
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    total = 0
    r = p1 - p0
    for P in polylines:
        if len(P) < 2:
            continue
        a, b = P[:-1], P[1:]
        s = b - a
        den = r[0] * s[:, 1] - r[1] * s[:, 0]
        qp = a - p0
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / den
            u = (qp[:, 0] * r[1] - qp[:, 1] * r[0]) / den
        # half-open in u so that a crossing at a shared vertex counts once
        hit = (den != 0) & (t > 0) & (t < 1) & (u >= 0) & (u < 1)
        total += int(np.count_nonzero(hit))
    return total % 2


@dataclass
class CrossSection:
    """The curves of a cross-section and the pieces that bound each branch's region.

    Attributes
    ----------
    robot : Robot
    plane : Plane
    box : (amin, amax, bmin, bmax)
    max_length : float or None
    curves : list of Curve
    pieces : list of dict
        ``curve`` (index into ``curves``), ``start``, ``stop`` (point indices, inclusive),
        ``branch`` (``"+"``, ``"-"``, or ``"+-"`` for a fold curve where the two meet),
        ``active`` (every other rest length within its limit: the piece bounds the region of
        its branch or branches).
    reference : dict
        ``point`` (a, b) and ``members`` (branch -> exists there within the limits), from the
        IK search at that point: the anchor of :meth:`membership`.
    seeds : int
        Seeds examined.
    seconds : float
    partial : bool
        Interrupted: the curves traced so far.
    """

    robot: Robot
    plane: Plane
    box: tuple
    max_length: float | None
    curves: list
    pieces: list
    reference: dict
    seeds: int = 0
    seconds: float = 0.0
    partial: bool = False

    def polylines(self, branch: str, active_only: bool = True) -> list[np.ndarray]:
        """The pieces bounding ``branch`` (``"+"`` or ``"-"``; fold pieces count for both)."""
        out = []
        for p in self.pieces:
            if (branch in p["branch"]) and (p["active"] or not active_only):
                out.append(self.curves[p["curve"]].points[p["start"]:p["stop"] + 1])
        return out

    def membership(self, points) -> dict:
        """Whether each branch exists within the limits at each point, from the curves.

        The reference point's membership (an IK search) changes at each crossing of an
        active piece of that branch on the segment from the reference to the point.

        Parameters
        ----------
        points : array (k, 2)

        Returns
        -------
        dict
            ``"+"`` and ``"-"``: bool arrays (k,).
        """
        ref = self.reference["point"]
        out = {}
        for b in ("+", "-"):
            lines = self.polylines(b)
            m0 = bool(self.reference["members"][b])
            out[b] = np.array([m0 ^ bool(crossings_parity(lines, ref, p)) for p in
                               np.asarray(points, dtype=float)])
        return out

    def to_dict(self) -> dict:
        """JSON-ready (the CLI's ``--json``): ``curves`` (one entry per piece: ``kind``,
        ``cable``, ``branch``, ``active``, ``points``), ``events``, ``certified`` samples."""
        c1, c2 = self.plane.coords
        curves = []
        for p in self.pieces:
            c = self.curves[p["curve"]]
            pts = c.points[p["start"]:p["stop"] + 1]
            curves.append({"kind": c.kind, "cable": c.cable, "branch": p["branch"],
                           "active": bool(p["active"]), "curve": p["curve"],
                           "points": pts.tolist()})
        traced = []
        for k, c in enumerate(self.curves):
            certs = [{"index": int(i), "point": c.points[i].tolist(),
                      "certified": bool(ct.certified), "radius": ct.existence_radius}
                     for i, ct in sorted(c.certificates.items())]
            traced.append({"curve": k, "kind": c.kind, "cable": c.cable,
                           "n_points": len(c.w), "closed": c.closed, "stopped": list(c.stopped),
                           "max_residual": float(np.max(c.residuals)),
                           "types": sorted(set(c.types.values())),
                           "certified_sample": certs,
                           "events": [{"kind": e.kind, "index": e.index, "cable": e.cable,
                                       "point": list(e.point), "located": e.located}
                                      for e in c.events]})
        return {"robot": self.robot.name, "plane": {"fixed": self.plane.fixed,
                                                    "value": self.plane.value,
                                                    "coordinates": [c1, c2]},
                "box": list(self.box), "max_length": self.max_length, "curves": curves,
                "traced": traced, "reference": {"point": list(self.reference["point"]),
                                                "members": self.reference["members"]},
                "seconds": self.seconds, "partial": self.partial}


def _reference(robot, plane, point, max_length, seed):
    """IK solutions at a point of the plane, within the limits, and their branch signs."""
    from sagedu.analyses._solutions import ik_solutions

    limit = math.inf if max_length is None else max_length
    sols = ik_solutions(robot, plane.pose(*point), max_length=limit, seed=seed)
    signs = []
    for s in sols:
        full = full_system(robot, s.system.q)
        d = point_dets(full, full.pack(q=s.system.q, L0=s.L0, Fx=s.Fx, Fz=s.Fz,
                                       alpha=s.alpha))["det_J_IK"]
        signs.append("+" if d > 0 else "-")
    return sols, signs


def _line_seeds(robot, plane, box, sols, along: int, max_length, h) -> list:
    """Follow each solution along one plane coordinate across the box (through folds) and
    return seeds: ``("sing", None, state)`` at folds, ``("length", cable, state)`` where an
    ``L0`` crosses the limit."""
    name = plane.coords[along]
    lo, hi = box[2 * along], box[2 * along + 1]
    seeds: list[tuple[str, int | None, dict, int]] = []
    for s in sols:
        for direction in (1, -1):
            try:
                # a coarse arclength walk: it only has to see the folds and the limits
                br = follow_arclength(s.system, s.u, name, direction=direction, h=0.05,
                                      h_max=0.2, bounds=(lo, hi), max_steps=300, max_folds=3)
            except SageduError:
                continue
            for e in br.folds:
                seeds.append(("sing", None, br.state(e.index), 1 - along))
            if max_length is None:
                continue
            L0 = np.array([br.state(k)["L0"] for k in range(len(br.points))])
            g = L0 - max_length
            for i in range(robot.n):
                for k in np.nonzero(np.sign(g[:-1, i]) != np.sign(g[1:, i]))[0] + 1:
                    a, b = br.state(int(k) - 1), br.state(int(k))
                    f = g[k - 1, i] / (g[k - 1, i] - g[k, i])
                    st = {key: a[key] + f * (b[key] - a[key]) for key in a}
                    seeds.append(("length", i, st, 1 - along))
    return seeds


def _duplicate(curves, kind, cable, w) -> bool:
    """Whether the seed point ``w`` lies on a curve already traced (same kind and cable):
    within 1e-4 of its polyline in the space of the plane coordinates and the rest lengths
    (m), where the two branches over one point of the plane are far apart."""
    for c in curves:
        if c.kind != kind or c.cable != cable:
            continue
        y, _ = c.system.split(np.asarray(w))
        L0 = np.asarray(c.system.aug.unpack(y)[1], dtype=float)
        P = np.hstack([c.points, c.L0])
        if _polyline_distance(P, np.concatenate([np.asarray(w[:2], float), L0]))[0] < 1e-4:
            return True
    return False


def _insert_event_points(curve: Curve, max_length):
    """Insert the located length-limit points into the curve (they lie on it), so that its
    pieces end exactly there."""
    extra = [(e.index, e.w) for e in curve.events if e.kind == "length_limit" and e.located
             and not np.array_equal(e.w, curve.w[min(e.index, len(curve.w) - 1)])]
    if not extra:
        return curve
    w = list(curve.w)
    for k, wk in sorted(extra, key=lambda t: -t[0]):
        w.insert(k, wk)
    return _curve_record(curve.kind, curve.cable, curve.system, curve.plane, np.array(w),
                         curve.closed, curve.stopped, max_length, curve.seconds)


def _pieces(k: int, curve: Curve, max_length) -> list[dict]:
    """Split a curve where its branch or its within-limits status changes (segment labels
    from the averages of their ends)."""
    m = len(curve.w)
    if m < 2:
        return []
    L0 = curve.L0.copy()
    if curve.kind == "length" and curve.cable is not None:
        L0[:, curve.cable - 1] = -np.inf
    within = np.ones(m - 1, dtype=bool) if max_length is None else \
        np.max(0.5 * (L0[:-1] + L0[1:]), axis=1) <= max_length
    if curve.kind == "sing":
        branch = np.array(["+-"] * (m - 1))
    else:
        d = curve.dets["det_J_IK"]
        branch = np.where(d[:-1] + d[1:] > 0, "+", "-")
    out = []
    start = 0
    for j in range(1, m):
        if j == m - 1 or within[j] != within[start] or branch[j] != branch[start]:
            out.append({"curve": k, "start": start, "stop": j, "branch": str(branch[start]),
                        "active": bool(within[start])})
            start = j
    return out


def cross_section(robot: Robot, plane: Plane | str, box, max_length: float | None = None, *,
                  reference=None, scan: int = 2, seed: int = 0, h: float = 0.01,
                  h_max: float = 0.05, chord_tol: float = 5e-7, max_curves: int = 30,
                  certify_count: int = 3, classify_count: int = 10,
                  progress=None) -> CrossSection:
    """Trace the boundary curves of a cross-section of the workspace (Fig. 4 right).

    Seeds: the IK solutions (within the limits) at ``reference``, each followed along both
    plane coordinates across the box, and those at the middle of ``scan`` lines across the
    box, followed along the plane's first coordinate, through their folds
    (:func:`sagedu.continuation.follow_arclength`): every fold found seeds a fold curve, every
    ``L0`` crossing its limit a length-limit curve. Each curve traced adds as seeds
    its own events (the length limits met along a fold curve, the other limits met along a
    length-limit curve). A seed lying on a curve already traced is skipped.

    Parameters
    ----------
    robot : Robot
        6 cables (the IK is square).
    plane : Plane or str
        ``"z=2"`` ...
    box : (amin, amax, bmin, bmax)
        The part of the plane, in its two coordinates (m).
    max_length : float, optional
        Rest-length limit (default: the robot's; ``math.inf``, or None and no limit on the
        robot: no length curves).
    reference : (a, b), optional
        The anchor point (default: the box's centre).
    scan : int
        Scan lines (at evenly spaced values of the second coordinate).
    seed : int
        Seed of the IK searches.
    h, h_max, chord_tol : float
        First and largest step, and chord tolerance, of :func:`trace_curve`.
    max_curves : int
        Stop after that many curves.
    certify_count, classify_count : int
        Points certified (:meth:`Curve.certify_sample`) and classified
        (:meth:`Curve.classify_sample`) per curve.
    progress : callable, optional
        ``progress(text)`` as the work goes on.

    Returns
    -------
    CrossSection

    Raises
    ------
    InvalidInputError
        The robot has not 6 cables, or the box is empty.
    sagedu.errors.Interrupted
        Ctrl-C: ``partial`` is the CrossSection of the curves traced so far.

    Examples
    --------
    Paper Fig. 4 (right), some tens of seconds (``tests/test_workspace.py`` checks it against
    a grid of IK searches):

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE, MARIONET_SECTION_BOX
    >>> sec = cross_section(robots.marionet_crane(), "z=2", MARIONET_SECTION_BOX,
    ...                     reference=MARIONET_POSE[:2], scan=1)  # doctest: +SKIP
    >>> sorted({(c.kind, c.cable) for c in sec.curves}, key=str)  # doctest: +SKIP
    [('length', 3), ('length', 6), ('sing', None)]
    """
    t0 = time.perf_counter()
    if isinstance(plane, str):
        plane = Plane.parse(plane)
    if robot.n != 6:
        raise InvalidInputError(f"cross-sections need a 6-cable robot (square IK), "
                                f"{robot.name} has {robot.n}")
    box = tuple(float(v) for v in box)
    if len(box) != 4 or not (box[0] < box[1] and box[2] < box[3]) or not all(
            math.isfinite(v) for v in box):
        raise InvalidInputError(f"box must be AMIN AMAX BMIN BMAX with AMIN < AMAX, "
                                f"BMIN < BMAX, got {box}")
    if max_length is None:
        max_length = robot.max_length
    if max_length is not None and math.isinf(max_length):
        max_length = None  # math.inf: no limit, no length-limit curves
    if reference is None:
        reference = (0.5 * (box[0] + box[1]), 0.5 * (box[2] + box[3]))
    say = progress or (lambda text: None)
    curves: list[Curve] = []
    pieces: list[dict] = []
    say("IK at the reference point")
    sols, signs = _reference(robot, plane, reference, max_length, seed)
    ref = {"point": tuple(float(v) for v in reference),
           "members": {b: b in signs for b in ("+", "-")}, "counts":
           {b: signs.count(b) for b in ("+", "-")}}
    seeds = _line_seeds(robot, plane, box, sols, 0, max_length, h) + \
        _line_seeds(robot, plane, box, sols, 1, max_length, h)
    for j in range(scan):
        b = box[2] + (j + 0.5) * (box[3] - box[2]) / scan
        try:
            line_sols, _ = _reference(robot, plane, (0.5 * (box[0] + box[1]), b), max_length,
                                      seed)
        except SageduError:
            continue
        seeds += _line_seeds(robot, plane, box, line_sols, 0, max_length, h)
    examined = 0
    try:
        while seeds and len(curves) < max_curves:
            kind, cable, st, pin = seeds.pop(0)
            examined += 1
            try:
                if kind == "sing":
                    cs, w = fold_curve_at(robot, plane, st, pin)
                elif max_length is not None and cable is not None:
                    cs, w = length_curve_at(robot, plane, st, cable, max_length, pin)
                else:
                    continue
            except (SageduError, np.linalg.LinAlgError):
                continue
            ccable = None if kind == "sing" else cable + 1
            if _duplicate(curves, kind, ccable, w):
                continue
            say(f"tracing curve {len(curves) + 1} ({kind}"
                f"{'' if ccable is None else f' L0_{ccable}'})")
            t1 = time.perf_counter()
            W, closed, stopped = trace_curve(cs, w, box, h=h, h_max=h_max,
                                             chord_tol=chord_tol)
            curve = _curve_record(kind, ccable, cs, plane, W, closed, stopped, max_length,
                                  time.perf_counter() - t1)
            curve = _insert_event_points(curve, max_length)
            if certify_count:
                curve.certify_sample(certify_count)
            if classify_count:
                curve.classify_sample(classify_count)
            curves.append(curve)
            for e in curve.events:
                if e.kind == "length_limit" and e.located:
                    seeds.append(("length", e.cable - 1, curve.state(e.index), 1))
    except KeyboardInterrupt as exc:
        for k, c in enumerate(curves):
            pieces += _pieces(k, c, max_length)
        raise Interrupted(CrossSection(robot, plane, box, max_length, curves, pieces, ref,
                                       examined, time.perf_counter() - t0, True),
                          "cross-section") from exc
    for k, c in enumerate(curves):
        pieces += _pieces(k, c, max_length)
    return CrossSection(robot, plane, box, max_length, curves, pieces, ref, examined,
                        time.perf_counter() - t0)


# ------------------------------------------------------------------ the independent check


@dataclass
class GridSection:
    """A grid of complete IK searches over the box: the independent check of the curves.

    Attributes
    ----------
    a, b : ndarray
        The grid's coordinates (the plane's first and second).
    counts : dict
        ``"+"`` and ``"-"``: int arrays ``(len(b), len(a))``, the IK solutions within the
        limits with that sign of ``det J_IK`` (:func:`point_dets`).
    seconds : float
    """

    a: np.ndarray
    b: np.ndarray
    counts: dict
    seconds: float = 0.0

    @property
    def points(self) -> np.ndarray:
        """The grid points, ``(len(b) * len(a), 2)``, row by row."""
        A, B = np.meshgrid(self.a, self.b)
        return np.column_stack([A.ravel(), B.ravel()])


def grid_section(robot: Robot, plane: Plane | str, box, shape=(10, 10),
                 max_length: float | None = None, *, seed: int = 0, patience: int = 80,
                 progress=None) -> GridSection:
    """Classify a grid of the box by complete IK searches (:func:`sagedu.ik_solutions`).

    Parameters
    ----------
    robot : Robot
    plane : Plane or str
    box : (amin, amax, bmin, bmax)
    shape : (int, int)
        Points along the first and the second coordinate.
    max_length : float, optional
        Default: the robot's.
    seed, patience : int
        Of each search.
    progress : callable, optional
        Called with the number of points done.

    Returns
    -------
    GridSection
        The counts of IK solutions of each sign of ``det J_IK`` at every grid point.

    Examples
    --------
    >>> from sagedu import robots
    >>> g = grid_section(robots.marionet_crane(), "z=2", (1.19, 1.2, 11.82, 11.83), (2, 1),
    ...                  patience=20)
    >>> g.counts["+"].shape, g.points.shape
    ((1, 2), (2, 2))
    """
    from sagedu.analyses._solutions import ik_solutions

    t0 = time.perf_counter()
    if isinstance(plane, str):
        plane = Plane.parse(plane)
    if max_length is None:
        max_length = robot.max_length
    limit = math.inf if max_length is None else max_length
    a = np.linspace(box[0], box[1], int(shape[0]))
    b = np.linspace(box[2], box[3], int(shape[1]))
    counts = {"+": np.zeros((len(b), len(a)), int), "-": np.zeros((len(b), len(a)), int)}
    done = 0
    for j, bv in enumerate(b):
        for i, av in enumerate(a):
            sols = ik_solutions(robot, plane.pose(float(av), float(bv)), max_length=limit,
                                seed=seed, patience=patience)
            for s in sols:
                full = full_system(robot, s.system.q)
                d = point_dets(full, full.pack(q=s.system.q, L0=s.L0, Fx=s.Fx, Fz=s.Fz,
                                               alpha=s.alpha))["det_J_IK"]
                counts["+" if d > 0 else "-"][j, i] += 1
            done += 1
            if progress is not None:
                progress(done)
    return GridSection(a, b, counts, time.perf_counter() - t0)


# ------------------------------------------------------------------ several planes


def _plane_chunk(robot, planes, box, max_length, kwargs, seed, k, size):
    """Chunk ``k`` of :func:`cross_sections`: the cross-section of plane ``k`` (picklable)."""
    return k, cross_section(robot, planes[k], box, max_length, seed=seed, **kwargs)


def cross_sections(robot: Robot, planes, box, max_length: float | None = None, *,
                   seed: int = 0, workers: int | None = None, client=None,
                   scheduler: str | None = None, **kwargs) -> list[CrossSection]:
    """:func:`cross_section` of several planes, in-process or on Dask.

    The planes are the chunks of :func:`sagedu.analyses.run_chunks` (the mechanism of the FK
    search: ``workers`` starts a LocalCluster on 127.0.0.1, ``client`` or ``scheduler`` uses
    an existing one; without them everything runs here and Dask is not imported).

    Parameters
    ----------
    robot : Robot
    planes : sequence of Plane or str
    box, max_length, seed
        As :func:`cross_section` (the same box in every plane).
    workers, client, scheduler
        Where the planes run.
    **kwargs
        More options of :func:`cross_section`.

    Returns
    -------
    list of CrossSection
        In the order of ``planes``.

    Examples
    --------
    >>> from sagedu import robots
    >>> secs = cross_sections(robots.marionet_crane(), ["z=1.98", "z=2.02"],
    ...                       (1.15, 1.25, 11.78, 11.88), workers=2)  # doctest: +SKIP
    >>> [s.plane.value for s in secs]  # doctest: +SKIP
    ['1.98', '2.02']
    """
    from sagedu.analyses._search import run_chunks

    planes = [Plane.parse(p) if isinstance(p, str) else p for p in planes]
    out: dict[int, CrossSection] = {}
    run_chunks(_plane_chunk, (robot, planes, tuple(box), max_length, kwargs),
               lambda res: out.__setitem__(res[0], res[1]), seed=seed, chunk_size=1,
               max_starts=len(planes), stop=lambda done: False, workers=workers,
               client=client, scheduler=scheduler)
    return [out[k] for k in sorted(out)]


# ------------------------------------------------------------------ paths between IK solutions


@dataclass
class PathAnswer:
    """Whether two IK solutions at one pose can be joined without crossing a singularity.

    Attributes
    ----------
    exists : bool or None
        False: proved that no path exists; True: a path was found; None: undecided (no path
        within the searched region, or the search was interrupted).
    reason : str
        How it was decided (the proof or the search, in words).
    solutions : list of Solution
        The two IK solutions (certified).
    det_J_IK : list of str
        The enclosures of ``det J_IK`` proved on the two solutions' certified boxes.
    signs : list of int
        Their proved signs (0: not proved).
    path : list of dict
        The path found (empty otherwise): one dict per point, ``pose`` (six coordinates),
        ``L0``, ``Fx``, ``Fz``, ``certified`` (Kantorovich certificate of the IK system at that
        pose), ``det_sign`` (the sign of ``det J_IK`` proved on the certified box, 0 if not
        proved) and ``node`` (True at grid nodes, False at the continuation steps between).
    closest_approach : float or None
        The smallest ``sigma_min / sigma_max`` of the scaled ``J_IK`` (rows divided by
        :meth:`System.equation_scale`, columns multiplied by :meth:`System.unknown_scale`)
        over the path's points: 0 at a singularity.
    region : dict
        The region searched: plane, box, spacing, grid nodes and states visited; ``cusps``
        (the cusps of the fold curves found in the box and the loops tried around them,
        :func:`around_cusp`) when the grid did not join the solutions.
    extremes : dict
        Along the path found (:func:`path_extremes`): smallest conditioning and ``|det|`` of
        the scaled ``J_IK``, smallest ``Fx``, largest ``L0``; empty otherwise.
    interrupted : bool
        True if Ctrl-C stopped the search (``region`` says what was searched).
    """

    exists: bool | None
    reason: str
    solutions: list
    det_J_IK: list
    signs: list
    path: list = field(default_factory=list)
    closest_approach: float | None = None
    region: dict = field(default_factory=dict)
    interrupted: bool = False
    extremes: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready (the CLI's ``--json``)."""
        return {"exists": self.exists, "reason": self.reason,
                "solutions": [s.to_dict() for s in self.solutions],
                "det_J_IK": self.det_J_IK, "signs": self.signs, "path": self.path,
                "closest_approach": self.closest_approach, "region": self.region,
                "interrupted": self.interrupted, "extremes": self.extremes}


def det_J_IK_sign(solution) -> tuple[int, str]:
    """The sign of ``det J_IK`` proved on the whole certified box of an IK solution.

    ``J_IK`` (the square IK system's Jacobian, paper section III) is evaluated in ball
    arithmetic on the box ``center +- radius * scale`` of the solution's Kantorovich
    certificate, with the pose and the robot as written; the determinant of the ball matrix
    encloses ``det J_IK`` at the true root.

    Parameters
    ----------
    solution : Solution
        From :func:`sagedu.ik_solutions` (certified).

    Returns
    -------
    (int, str)
        +1 or -1 when the enclosure excludes 0 (else 0), and the enclosure as text.

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.analyses import ik_solutions
    >>> sols = ik_solutions(robots.marionet_crane(), MARIONET_POSE)
    >>> sorted(det_J_IK_sign(s)[0] for s in sols)
    [-1, 1]
    """
    import flint

    from sagedu.numbers._backend import get_backend
    from sagedu.solvers._certify import arb_precision

    c = solution.certificate
    if not c.certified:
        return 0, "not certified"
    ARB = get_backend("arb")
    with arb_precision(128):
        r = flint.arb(c.existence_radius)
        box = np.array([flint.arb(ARB.number(c.center[k]), r * flint.arb(float(c.scale[k])))
                        for k in range(len(c.center))], dtype=object)
        J = solution.system.jacobian(box, ARB)
        d = flint.arb_mat([[ARB.number(x) for x in row] for row in J]).det()
        text = d.str(5, radius=True)
        if d > 0:
            return 1, text
        if d < 0:
            return -1, text
    return 0, text


def scaled_conditioning(system: System, u) -> float:
    """``sigma_min / sigma_max`` of the scaled square Jacobian ``J_IK`` at ``u``: rows divided
    by :meth:`System.equation_scale`, columns multiplied by :meth:`System.unknown_scale` (the
    scaling of :func:`sagedu.analyses.classify`); 0 exactly at a singularity.

    Parameters
    ----------
    system : System
        A square IK system.
    u : array
        A state.

    Returns
    -------
    float
        In ``[0, 1]``; 1 when the scaled Jacobian is a multiple of an orthogonal matrix.

    Examples
    --------
    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> 0 < scaled_conditioning(ik, u) < 1e-3   # the pose of III.A.2 is next to a fold
    True
    """
    s = np.linalg.svd(scaled_jacobian(system, u), compute_uv=False)
    return float(s[-1] / s[0])


def _free_coords(plane: str | None) -> tuple:
    """The pose coordinates the path search moves: all but ``plane`` (all three if None)."""
    return tuple(c for c in ("x", "y", "z") if c != plane)


def _edge(system: System, u, names, P, Q, sign: int, max_length: float, h_min: float):
    """Float continuation of the IK solution ``u`` at pose ``P`` to pose ``Q`` (the plane's two
    coordinates ``names``), each step a warm-started Newton refused if it changes the sign of
    ``det J_IK``, makes some ``Fx <= 0`` or ``L0 > max_length``, or moves any unknown by more
    than a tenth of its scale (a jump to another branch). The steps reached, or None."""
    steps: list = []

    def advance(t, t_new, w):
        pt = P + (Q - P) * t_new
        s = system.with_values(**{c: float(v) for c, v in zip(names, pt, strict=True)})
        try:
            r = newton(s, w, check_start=False)
        except SageduError:
            return None
        if not r.converged:
            return None
        x = np.asarray(r.u, dtype=float)
        if np.max(np.abs(x - w) / s.unknown_scale(x)) > 0.1:
            return None
        st = s.state(x)
        if np.min(st["Fx"]) <= 0 or np.max(st["L0"]) > max_length:
            return None
        if sign * np.linalg.det(s.jacobian(x)) <= 0:
            return None
        steps.append((pt, x))
        return x, 2.0

    done = walk(advance, np.asarray(u, dtype=float), 0.0, 1.0, 0.5, h_min=h_min, h_max=0.5)
    return steps if done.reached else None


def certify_path(system: System, plane: str | None, steps) -> list[dict]:
    """The points of a path found by :func:`search_path`, each certified again.

    Parameters
    ----------
    system : System
        The square IK system at the start pose (the others differ by the plane's two free
        coordinates).
    plane : str or None
        The fixed coordinate (None: none).
    steps : list
        ``(point, state, is_node)`` triples, as :func:`search_path` returns.

    Returns
    -------
    list of dict
        Per point: ``pose`` (six coordinates), ``L0``, ``Fx``, ``Fz``, ``certified``
        (:func:`sagedu.solvers.certify` on the IK system at that pose), ``det_sign`` (the sign
        of ``det J_IK`` proved on the certified box by :func:`det_J_IK_sign`, 0 if not
        proved), ``node`` (a grid node, or a continuation step between two),
        ``conditioning`` (:func:`scaled_conditioning`) and ``det_J_IK`` (the determinant of
        the same scaled ``J_IK``, float64).
    """
    from sagedu.analyses._solutions import Solution

    names = _free_coords(plane)
    out = []
    for pt, x, node in steps:
        s = system.with_values(**{c: float(v) for c, v in zip(names, pt, strict=True)})
        cert = certify(s, x)
        st = s.state(x)
        sign = det_J_IK_sign(Solution(x, s, cert))[0] if cert.certified else 0
        out.append({"pose": [float(v) for v in np.asarray(st["pose"], dtype=float)],
                    "L0": [float(v) for v in st["L0"]], "Fx": [float(v) for v in st["Fx"]],
                    "Fz": [float(v) for v in st["Fz"]], "certified": bool(cert.certified),
                    "det_sign": int(sign), "node": bool(node),
                    "conditioning": scaled_conditioning(s, x),
                    "det_J_IK": float(np.linalg.det(scaled_jacobian(s, x)))})
    return out


def path_extremes(path: list[dict], max_length: float) -> dict:
    """The closest approach of a path (:func:`certify_path`) to a singularity and to the
    limits: over its points, the smallest ``sigma_min / sigma_max`` and ``|det|`` of the
    scaled ``J_IK``, the smallest ``Fx`` and the largest ``L0`` (with the limit's margin).

    Parameters
    ----------
    path : list of dict
        From :func:`certify_path`.
    max_length : float
        The limit of the search (``math.inf``: none).

    Returns
    -------
    dict
        ``min_conditioning``, ``min_abs_det_J_IK``, ``min_Fx`` (N), ``max_L0`` (m),
        ``length_margin`` (``max_length - max_L0``, m; None without a limit), and ``at``:
        the index of the point reaching each.

    Examples
    --------
    >>> pts = [{"conditioning": 1e-3, "det_J_IK": -2e-6, "Fx": [5.0, 1.5], "L0": [10.0, 20.0]},
    ...        {"conditioning": 2e-4, "det_J_IK": -4e-6, "Fx": [4.0, 2.0], "L0": [11.0, 22.0]}]
    >>> e = path_extremes(pts, 25.0)
    >>> e["min_conditioning"], e["min_abs_det_J_IK"], e["min_Fx"], e["max_L0"], e["length_margin"]
    (0.0002, 2e-06, 1.5, 22.0, 3.0)
    """
    picks = {"min_conditioning": min(range(len(path)), key=lambda k: path[k]["conditioning"]),
             "min_abs_det_J_IK": min(range(len(path)), key=lambda k: abs(path[k]["det_J_IK"])),
             "min_Fx": min(range(len(path)), key=lambda k: min(path[k]["Fx"])),
             "max_L0": max(range(len(path)), key=lambda k: max(path[k]["L0"]))}
    p = {key: path[k] for key, k in picks.items()}
    max_L0 = float(max(p["max_L0"]["L0"]))
    return {"min_conditioning": float(p["min_conditioning"]["conditioning"]),
            "min_abs_det_J_IK": float(abs(p["min_abs_det_J_IK"]["det_J_IK"])),
            "min_Fx": float(min(p["min_Fx"]["Fx"])), "max_L0": max_L0,
            "length_margin": None if math.isinf(max_length) else float(max_length - max_L0),
            "at": picks}


def search_path(system: System, start, goals, max_length: float, *, plane: str | None = "z",
                spacing: float = 0.1, radius: int = 10, h_min: float = 1e-3,
                progress=None) -> tuple:
    """Breadth-first search for a path of IK solutions from ``start`` to one of ``goals`` (all
    solutions of ``system``, at one pose) through a grid of poses in the plane through the
    pose with ``plane`` fixed, or in the 3-D space of positions (:func:`ik_path`).

    The grid is ``pose + spacing * k`` for integer vectors ``k`` with ``|k_i| <= radius`` in
    the free coordinates (orientation fixed); a node is a grid pose with one IK solution
    there; an edge joins solutions at adjacent grid poses that a warm-started float
    continuation links, every step keeping the sign of ``det J_IK``, every ``Fx > 0``, the
    lengths within ``max_length`` and every unknown within a tenth of its scale of the
    previous step's. Solutions at a grid pose are the
    same node when every unknown agrees within ``1e-6`` of its scale.

    Parameters
    ----------
    system : System
        The square IK system at the pose.
    start : array
        The solution the path starts from.
    goals : list of array
        Solutions at the pose; reaching any of them ends the search.
    max_length : float
    plane : str or None
        The fixed coordinate (``"x"``, ``"y"`` or ``"z"``); None: a 3-D grid in x, y, z.
    spacing, radius : float, int
        The grid.
    h_min : float
        Smallest continuation step, as a fraction of an edge.
    progress : callable, optional
        Called with a status line after every node.

    Returns
    -------
    (int or None, list, dict)
        The goal reached (its index) or None, the path (``(pose point, state, is_node)``
        triples), and the region searched (with ``"interrupted"`` True on Ctrl-C).
    """
    names = _free_coords(plane)
    zero = (0,) * len(names)
    origin = np.array([float(system.parameter_value(c)) for c in names])
    sign = 1 if np.linalg.det(system.jacobian(np.asarray(start, dtype=float))) > 0 else -1
    at: dict = {zero: [np.asarray(start, dtype=float)]}
    parent: dict = {(zero, 0): None}
    queue = [(zero, 0)]
    half = radius * spacing
    region: dict[str, Any] = {
        "plane": (f"{plane} = {float(system.parameter_value(plane))}" if plane
                  else "x, y, z free"),
        "box": {c: [float(origin[k] - half), float(origin[k] + half)]
                for k, c in enumerate(names)},
        "spacing": spacing, "grid": (2 * radius + 1) ** len(names),
        "orientation_fixed": True,
        "edges": 0, "edges_refused": 0, "interrupted": False}
    scale = system.unknown_scale(np.asarray(start, dtype=float))

    def same(x, y):
        return bool(np.max(np.abs(x - y) / scale) < 1e-6)

    def path_to(node, last):
        out = [last]
        while node is not None:
            prev = parent[node]
            if prev is None:
                out.append([((origin, at[node[0]][node[1]], True))])
                break
            out.append(prev[1])
            node = prev[0]
        return [p for seg in reversed(out) for p in seg]

    t0 = time.perf_counter()
    head = 0
    try:
        while head < len(queue):
            node = queue[head]
            head += 1
            cell, k = node
            P = origin + spacing * np.array(cell, dtype=float)
            for step in [s * e for e in np.eye(len(names), dtype=int) for s in (1, -1)]:
                g = tuple(int(v) for v in np.add(cell, step))
                if max(abs(v) for v in g) > radius:
                    continue
                Q = origin + spacing * np.array(g, dtype=float)
                steps = _edge(system, at[cell][k], names, P, Q, sign, max_length, h_min)
                if steps is None:
                    region["edges_refused"] += 1
                    continue
                region["edges"] += 1
                x = steps[-1][1]
                seg = [(pt, st, False) for pt, st in steps[:-1]] + [(Q, x, True)]
                if g == zero:
                    hit = [m for m, y in enumerate(goals) if same(x, y)]
                    if hit:
                        region["states"] = len(parent)
                        region["seconds"] = time.perf_counter() - t0
                        return hit[0], path_to(node, seg), region
                known = at.setdefault(g, [])
                if any(same(x, y) for y in known):
                    continue
                known.append(x)
                parent[(g, len(known) - 1)] = (node, seg)
                queue.append((g, len(known) - 1))
            if progress is not None:
                progress(f"path search: {head}/{len(queue)} states, {region['edges']} edges, "
                         f"{time.perf_counter() - t0:.0f} s")
    except KeyboardInterrupt:
        region["interrupted"] = True
    region["states"] = len(parent)
    region["seconds"] = time.perf_counter() - t0
    return None, [], region


def fold_cusps(section: CrossSection, spread: float = 1e-3, refine: bool = True) -> list[dict]:
    """The cusps of a cross-section's fold curves: where a traced *sing* curve turns back in
    the plane (its ``"cusp"`` events).

    At a cusp the fold curve is smooth in the state space but its tangent there is the null
    vector of ``J_IK`` (no component in the plane), so its projection on the plane stops and
    turns back: two pieces of the sing curve leave the point in the same direction and bound a
    thin wedge, in which the IK has two more solutions than outside (three sheets over the
    wedge, one outside, locally). The two outer sheets have the same sign of ``det J_IK``
    and are joined around the cusp point (:func:`around_cusp`).

    Parameters
    ----------
    section : CrossSection
        From :func:`cross_section` (its curves may be traced with a coarse chord).
    spread : float
        Distance (m) from the cusp point at which the wedge's axis is measured.
    refine : bool
        Trace the fold curve again near each cusp (:func:`trace_curve` with its default
        chord, in a box of half-width ``spread`` or more) and locate the cusp on that trace.

    Returns
    -------
    list of dict
        One per cusp: ``curve`` (index in ``section.curves``), ``point`` (the plane's two
        coordinates: the traced point where the plane steps are shortest, the cusp point to
        the traced points' spacing there), ``axis`` (unit vector in the plane along which the
        wedge opens), ``state`` (the IK state there, as :meth:`Curve.state`).

    Examples
    --------
    See :func:`ik_path` (MARIONET-CRANE's cusp at ``z_g = 1``, ``tests/test_workspace_paths.py``).
    """
    out: list[dict] = []
    for k, c in enumerate(section.curves):
        if c.kind != "sing":
            continue
        for e in c.events:
            if e.kind != "cusp":
                continue
            W = c.w
            j, axis = _cusp_on(W[:, :2], e.index, spread)
            if refine:
                half = max(spread, 4 * float(np.max(np.linalg.norm(
                    W[max(j - 1, 0):j + 2, :2] - W[j, :2], axis=1))))
                a, b = W[j, :2]
                try:
                    fine, _, _ = trace_curve(c.system, W[j], (a - half, a + half, b - half,
                                                              b + half))
                except SageduError:
                    fine = W[:0]
                P = fine[:, :2]
                d = np.diff(P, axis=0)
                turns = np.nonzero(np.einsum("ij,ij->i", d[:-1], d[1:]) < 0)[0] + 1
                if len(turns):
                    i = int(turns[np.argmin(np.linalg.norm(P[turns] - W[j, :2], axis=1))])
                    W = fine
                    j, axis = _cusp_on(P, i, spread)
            if any(math.dist(q["point"], W[j, :2]) < 1e-6 for q in out):
                continue  # the same cusp, on a curve traced twice
            y, _ = c.system.split(W[j])
            out.append({"curve": k, "point": tuple(float(v) for v in W[j, :2]),
                        "axis": tuple(float(v) for v in axis), "state": c.system.aug.state(y)})
    return out


def _cusp_on(P: np.ndarray, index: int, spread: float) -> tuple[int, np.ndarray]:
    """The point of the polyline ``P`` nearest a turn back at ``index`` (shortest steps on
    both sides) and the unit axis along which its two sides leave it."""
    m = len(P)
    step = np.r_[np.inf, np.linalg.norm(np.diff(P, axis=0), axis=1), np.inf]
    lo, hi = max(index - 2, 1), min(index + 2, m - 2)
    j = min(range(lo, hi + 1), key=lambda i: step[i] + step[i + 1]) if lo <= hi else index
    d = np.linalg.norm(P - P[j], axis=1)
    ends = []
    for way in (-1, 1):
        i = j
        while 0 < i < m - 1 and d[i] < spread:
            i += way
        ends.append((P[i] - P[j]) / max(d[i], 1e-300))
    axis = ends[0] + ends[1]
    return j, axis / max(float(np.linalg.norm(axis)), 1e-300)


def around_cusp(system: System, start, goals, cusp, max_length: float, *,
                plane: str = "z", shrink=(0.4, 0.25, 0.0), vertices: int = 32,
                h_min: float = 1e-6) -> tuple:
    """Follow the IK solution ``start`` around loops of poses that enclose a cusp point and
    pass through the pose of ``system``: a path to one of ``goals`` when it comes back at
    another solution.

    Each loop is a circle through the pose ``p``, centred at ``c + f (p - c)`` (``c`` the cusp
    point, ``f`` in ``shrink``: 0 is the circle centred at the cusp; larger ``f`` keeps the
    loop nearer to the cusp point, which passes closer to it), approximated by a polygon of
    ``vertices`` vertices; each side is the same float continuation as :func:`search_path`'s
    edges (every step keeps the sign of ``det J_IK``, every ``Fx > 0``, the lengths within
    ``max_length``, no unknown moving by more than a tenth of its scale), both ways round.
    Started on an outer sheet of the cusp's wedge, it leaves the wedge across the piece of the
    fold where the two other sheets meet, goes round the cusp point where the IK has a single
    solution nearby, and comes back into the wedge on the other outer sheet: the two outer
    sheets are joined without a singularity.

    Parameters
    ----------
    system : System
        The square IK system at the pose.
    start : array
        The solution followed.
    goals : list of array
        Solutions at the pose; coming back at one of them is a path.
    cusp : dict
        From :func:`fold_cusps` (its ``point``, in the plane's two coordinates).
    max_length : float
    plane : str
        The fixed coordinate.
    shrink, vertices, h_min
        The loops tried, their polygons, and the smallest continuation step (fraction of a
        side).

    Returns
    -------
    (int or None, list, dict)
        As :func:`search_path`: the goal reached, the path (``(point, state, is_node)``
        triples, nodes at the polygon's vertices) and the loops tried (``loops``: per loop
        ``centre``, ``radius``, ``direction``, ``sides`` followed, ``end``).
    """
    names = _free_coords(plane)
    x0 = np.asarray(start, dtype=float)
    origin = np.array([float(system.parameter_value(c)) for c in names])
    c = np.asarray(cusp["point"], dtype=float)
    sign = 1 if np.linalg.det(system.jacobian(x0)) > 0 else -1
    scale = system.unknown_scale(x0)
    info: dict[str, Any] = {"cusp": list(cusp["point"]), "loops": []}
    for f in shrink:
        centre = c + f * (origin - c)
        radius = float(np.linalg.norm(origin - centre))
        theta0 = math.atan2(origin[1] - centre[1], origin[0] - centre[0])
        for direction in (1, -1):
            x, P = x0, origin
            path: list = [(origin, x0, True)]
            loop = {"centre": centre.tolist(), "radius": radius, "direction": direction,
                    "sides": 0, "end": "failed"}
            info["loops"].append(loop)
            for k in range(1, vertices + 1):
                th = theta0 + direction * 2 * math.pi * k / vertices
                Q = origin if k == vertices else centre + radius * np.array(
                    [math.cos(th), math.sin(th)])
                steps = _edge(system, x, names, P, Q, sign, max_length, h_min)
                if steps is None:
                    break
                path += [(pt, st, False) for pt, st in steps[:-1]] + [(Q, steps[-1][1], True)]
                x, P = steps[-1][1], Q
                loop["sides"] = k
            else:
                hit = [m for m, y in enumerate(goals)
                       if np.max(np.abs(x - y) / scale) < 1e-6]
                if hit:
                    loop["end"] = f"goal {hit[0]}"
                    return hit[0], path, info
                loop["end"] = ("start" if np.max(np.abs(x - x0) / scale) < 1e-6
                               else "another solution")
    return None, [], info


def ik_path(robot: Robot, pose, i: int, j: int, max_length: float | None = None, *,
            seed: int = 0, plane: str | None = "z", spacing: float = 0.1, radius: int = 10,
            cusps: bool = True, progress=None) -> PathAnswer:
    """Decide whether IK solutions ``i`` and ``j`` (from 1) at ``pose`` can be joined by a
    path in (pose, L0) space that keeps ``J_IK`` regular, every ``Fx > 0`` and the lengths
    within the limits (conclusion of the paper, "motion planning").

    ``det J_IK`` is a continuous function of the state on the whole set where every
    ``Fx > 0`` (the Irvine functions are analytic there, and the horizontal span
    ``x^r > 0`` of every cable keeps the angles ``alpha`` continuous). If its signs at the two
    solutions are proved opposite (:func:`det_J_IK_sign`), every continuous path of IK
    solutions between them meets ``det J_IK = 0`` by the intermediate value theorem: no path
    exists, anywhere, not only within a region or a plane. Two solutions on the two sides of
    a fold always have opposite signs.

    With equal signs the determinant is no obstruction (a path may go around the end of a
    fold curve, as around a cusp), and :func:`search_path` looks for one: a breadth-first
    search over a grid of poses in the plane through ``pose`` (``plane`` fixed, or a 3-D grid
    of positions; orientation fixed), whose edges are float continuations that keep the sign
    of ``det J_IK`` at every step. A path found is returned point by point, each point
    certified again (:func:`sagedu.solvers.certify`) with the sign of ``det J_IK`` proved on
    its box, and its closest approach to a singularity (:func:`scaled_conditioning`, the
    minimum over the points). Between consecutive points the sign is checked in float only
    (no certified tube): the path is a certified chain of regular points, not a proof about
    the segments.

    When the grid does not join them (in a plane), the fold curves of the grid's box are
    traced (:func:`cross_section`, chord :data:`CUSP_CHORD`) and their cusps located on a
    fine trace nearby (:func:`fold_cusps`); around a cusp
    the two outer sheets of its wedge, which have the same sign, are joined by a loop of poses
    round the cusp point (:func:`around_cusp`), nearest cusp first. The grid misses such a
    path when the wedge is much thinner than its spacing (at MARIONET-CRANE's cusps it is
    1e-4 m wide 1 cm from the cusp point).
    When neither reaches ``j`` the answer is "no path within the searched region"
    (``exists=None``, the region stated), never a proof.

    Parameters
    ----------
    robot : Robot
    pose : Pose or coordinates
    i, j : int
        The solutions, numbered from 1 in the order of :func:`sagedu.ik_solutions`.
    max_length : float, optional
        Default: the robot's.
    seed : int
        Of the IK search.
    plane, spacing, radius
        The searched grid (:func:`search_path`).
    cusps : bool
        Also try loops around the cusps of the fold curves in the grid's box (in a plane).
    progress : callable, optional
        Called with a status line.

    Returns
    -------
    PathAnswer

    Raises
    ------
    InvalidInputError
        ``i`` or ``j`` is not a solution number, or ``i == j``.
    sagedu.errors.Interrupted
        On Ctrl-C during the search; its ``partial`` is the undecided PathAnswer with
        ``interrupted`` True and the region searched so far.

    Examples
    --------
    The two IK solutions of MARIONET-CRANE at the pose of section III.A.2:

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> ans = ik_path(robots.marionet_crane(), MARIONET_POSE, 1, 2)
    >>> ans.exists, sorted(ans.signs)
    (False, [-1, 1])

    Two solutions of the same sign in the wedge of a cusp of MARIONET-CRANE's fold curve in
    the plane ``z_g = 1`` (within the 25 m limit), joined around the cusp point:

    >>> ans = ik_path(robots.marionet_crane(), [3.532, 7.1587, 1], 1, 3, spacing=0.002,
    ...               radius=3)  # doctest: +SKIP
    >>> ans.exists, ans.signs, ans.extremes["max_L0"] < 25  # doctest: +SKIP
    (True, [1, 1], True)
    """
    from sagedu.analyses._solutions import ik_solutions

    if max_length is None:
        max_length = robot.max_length
    limit = math.inf if max_length is None else max_length
    if progress is not None:
        progress("IK search and the signs of det J_IK")
    sols = ik_solutions(robot, pose, max_length=limit, seed=seed)
    n = len(sols)
    for k in (i, j):
        if not (isinstance(k, int) and 1 <= k <= n):
            raise InvalidInputError(f"solution {k} does not exist: the IK has {n} solution(s) "
                                    "within the limits at this pose")
    if i == j:
        raise InvalidInputError("--from and --to name the same solution")
    if plane not in ("x", "y", "z", None):
        raise InvalidInputError(f"plane must be 'x', 'y', 'z' or None, not {plane!r}")
    if not (spacing > 0 and math.isfinite(spacing)) or not (isinstance(radius, int)
                                                           and radius >= 1):
        raise InvalidInputError("spacing must be positive and radius an integer >= 1")
    pair = [sols[i - 1], sols[j - 1]]
    proved = [det_J_IK_sign(s) for s in pair]
    signs = [p[0] for p in proved]
    texts = [p[1] for p in proved]
    if signs[0] * signs[1] < 0:
        reason = (f"no path: det J_IK is {texts[0]} at solution {i} and {texts[1]} at "
                  f"solution {j} (ball arithmetic on each certified box), opposite signs; "
                  "det J_IK is continuous wherever every Fx > 0, so every continuous path of IK "
                  "solutions joining them passes through det J_IK = 0, a singularity (the two "
                  "solutions are on the two sides of a fold). This holds in the whole (pose, "
                  "L0) space, not only in a plane or a box.")
        return PathAnswer(False, reason, pair, texts, signs)
    if 0 in signs:
        reason = "undecided: the sign of det J_IK could not be proved at both solutions"
        return PathAnswer(None, reason, pair, texts, signs)
    system = pair[0].system
    goals = [pair[1].u]
    hit, steps, region = search_path(system, pair[0].u, goals, limit, plane=plane,
                                     spacing=spacing, radius=radius, progress=progress)
    box = ", ".join(f"{c} in [{v[0]:g}, {v[1]:g}]" for c, v in region["box"].items())
    span = f"in the plane {region['plane']}" if plane else "in x, y, z"
    where = (f"grid of spacing {spacing:g} m {span}, {box}, "
             f"orientation fixed ({region['states']} states, {region['edges']} edges "
             "followed)")
    loop = None
    if hit is None and plane is not None and cusps and not region["interrupted"]:
        hit, steps, loop = _cusp_loops(robot, system, pair[0].u, goals, limit, plane, region,
                                       progress)
        where += (f"; then loops around the {len(loop['cusps'])} cusp(s) of the fold curves "
                  "traced in that box")
    if hit is None:
        what = "interrupted" if region["interrupted"] else "no path within the searched region"
        reason = (f"{what}: det J_IK has the same sign at both solutions, so it is no "
                  f"obstruction, but the search from solution {i} over a {where} did not "
                  f"reach solution {j}; this is not a proof that no path exists")
        ans = PathAnswer(None, reason, pair, texts, signs, region=region,
                         interrupted=region["interrupted"])
        if ans.interrupted:
            # Ctrl-C stops the caller too; what was searched goes with it
            raise Interrupted(ans, "path search")
        return ans
    if progress is not None:
        progress(f"certifying the {len(steps)} points of the path")
    path = certify_path(system, plane, steps)
    closest = min(p["conditioning"] for p in path)
    extremes = path_extremes(path, limit)
    ok = all(p["certified"] and p["det_sign"] == signs[0] for p in path)
    if loop is not None:
        lp = loop["found"]
        where = (f"loop of poses round the cusp of the fold curve at ({lp['cusp'][0]:.6f}, "
                 f"{lp['cusp'][1]:.6f}) in the plane {region['plane']} (circle of radius "
                 f"{lp['radius']:.3g} m through the pose, {lp['sides']} sides; the grid, "
                 f"spacing {spacing:g} m, did not join them)")
    nodes = "loop vertices" if loop is not None else "grid nodes"
    reason = (f"path found: {len(path)} points ({sum(p['node'] for p in path)} {nodes}) "
              f"from solution {i} to solution {j} on a {where}; "
              + ("every point certified with det J_IK of sign "
                 f"{'+' if signs[0] > 0 else '-'} proved on its box" if ok else
                 "not every point could be certified or its sign proved")
              + f"; closest approach to a singularity (sigma_min/sigma_max of the scaled "
              f"J_IK) {closest:.3e}, smallest |det J_IK| (scaled) "
              f"{extremes['min_abs_det_J_IK']:.3e}, smallest Fx {extremes['min_Fx']:.4g} N, "
              f"largest L0 {extremes['max_L0']:.6g} m")
    return PathAnswer(True if ok else None, reason, pair, texts, signs, path, closest,
                      region, extremes=extremes)


#: Chord tolerance (m) of the fold curves that :func:`ik_path` traces for their cusps.
CUSP_CHORD = 1e-4


def _cusp_loops(robot: Robot, system: System, start, goals, limit: float, plane: str,
                region: dict, progress) -> tuple:
    """:func:`ik_path`'s second stage: the cusps of the fold curves in the grid's box, nearest
    first, and :func:`around_cusp` at each; ``region["cusps"]`` records them."""
    names = _free_coords(plane)
    origin = [float(system.parameter_value(c)) for c in names]
    section_plane = Plane(plane, repr(float(system.parameter_value(plane))),
                          tuple(repr(float(system.parameter_value(c)))
                                for c in ("roll", "pitch", "yaw")))
    box = [v for c in names for v in region["box"][c]]
    record: dict[str, Any] = {"cusps": [], "loops": [], "found": None}
    region["cusps"] = record
    t0 = time.perf_counter()
    try:
        if progress is not None:
            progress("tracing the fold curves of the box for cusps")
        # the cusps only: a coarse chord (a turn back shows at any chord), the cusp points
        # then located on a fine trace nearby (fold_cusps)
        sec = cross_section(robot, section_plane, box, limit, reference=origin,
                            h_max=0.2, chord_tol=CUSP_CHORD, certify_count=0,
                            classify_count=0, progress=progress)
        found = sorted(fold_cusps(sec), key=lambda cu: math.dist(cu["point"], origin))
        record["cusps"] = [cu["point"] for cu in found]
        for cu in found:
            if progress is not None:
                progress(f"loops around the cusp at ({cu['point'][0]:.6f}, "
                         f"{cu['point'][1]:.6f})")
            hit, steps, info = around_cusp(system, start, goals, cu, limit, plane=plane)
            record["loops"] += info["loops"]
            if hit is not None:
                lp = info["loops"][-1]
                record["found"] = {"cusp": list(cu["point"]), "radius": lp["radius"],
                                   "centre": lp["centre"], "sides": lp["sides"],
                                   "direction": lp["direction"]}
                record["seconds"] = time.perf_counter() - t0
                return hit, steps, record
    except (KeyboardInterrupt, Interrupted):
        region["interrupted"] = True
    record["seconds"] = time.perf_counter() - t0
    return None, [], record


# ------------------------------------------------------------------ combined singularities


class CombinedSystem:
    """Both ``J_IK`` and ``J_FK`` singular at one state: a square system of two Moore-Spence
    blocks sharing the state.

    Unknowns ``(y, v, u)``: ``y`` the two plane coordinates and the cable unknowns ``L0, Fx,
    Fz, alpha`` (``4n + 2``), ``v`` a null vector of the IK block (columns ``L0, Fx, Fz,
    alpha``: singular exactly when ``J_IK`` is, the ``alpha`` block being diagonal and
    regular), ``u`` a null vector of ``J_FK`` (columns pose, ``Fx, Fz, alpha``, eq. 7 with
    pose-coordinate columns). Equations: ``F(y) = 0`` (``3n``), ``F_u v = 0``, ``l . v = 1``,
    ``J_FK u = 0``, ``m . u = 1``: ``9n + 2`` of each, so the points where the IK fold curve of
    a plane meets an FK singularity are isolated solutions. The two blocks are
    :class:`FoldCurve` instances on :func:`full_system` (every pose coordinate an unknown,
    those of the plane's fixed ones held at their values), whose residuals, Jacobians and
    second derivatives this class assembles.

    The same assembly serves any two-parameter family: ``plane`` may instead name the fixed
    unknowns of ``full`` with their values (for COGIRO's FK fold curves in ``(L0^1, L0^2)``,
    :mod:`sagedu.analyses`: the pose free, ``L0^3 ... L0^8`` fixed), and for ``n > 6`` the IK
    block is the square IK of :func:`sagedu.systems.ik_system` with the lengths ``given``
    (its columns leave them out).

    Parameters
    ----------
    full : System
        :func:`full_system`, or any system with every pose coordinate, ``L0``, ``Fx``, ``Fz``
        and ``alpha`` unknown (pose coordinates first).
    plane : Plane or dict
        The plane, or ``{unknown name: value}`` of the fixed unknowns (values as written:
        decimal strings stay exact in the certificate's balls).
    y6 : array (full.n_unknowns,)
        A state near the combined singularity.
    v0, u0 : arrays (full.n_equations,)
        Approximate null vectors of the IK and FK blocks there.
    given : sequence of str
        ``L0`` names left out of the IK block (``n - 6`` of them; none for ``n = 6``).

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.analyses import ik_solutions
    >>> robot = robots.marionet_crane()
    >>> s = ik_solutions(robot, MARIONET_POSE, max_starts=3)[0]
    >>> full = full_system(robot, s.system.q)
    >>> y6 = full.pack(q=s.system.q, L0=s.L0, Fx=s.Fx, Fz=s.Fz, alpha=s.alpha)
    >>> cs = CombinedSystem(full, Plane.parse("z=2"), y6, np.ones(24), np.ones(24))
    >>> cs.n_unknowns, cs.n_equations, cs.is_square
    (74, 74, True)
    >>> w = cs.pack(cs.reduce(y6), np.ones(24), np.ones(24))
    >>> e = np.zeros(74); e[1] = 1e-5
    >>> fd = (cs.residual(w + e) - cs.residual(w - e)) / 2e-5
    >>> bool(np.allclose(fd, cs.jacobian(w)[:, 1], rtol=1e-6, atol=1e-6))
    True
    """

    kind = "combined"
    is_square = True

    def __init__(self, full: System, plane: Plane | dict, y6, v0, u0, given=()):
        self.full = full
        self.plane = plane
        self.N = full.n_equations
        if isinstance(plane, Plane):
            names = ("x", "y", "z", "roll", "pitch", "yaw")
            fixed = [plane.fixed, "roll", "pitch", "yaw"]
            self.fixed_cols = [names.index(c) for c in fixed]
            self.fixed_values = [plane.value, *plane.orientation]
        else:
            self.fixed_cols = [full.index(c) for c in plane]
            self.fixed_values = list(plane.values())
        self.free_cols = [k for k in range(full.n_unknowns) if k not in self.fixed_cols]
        y6 = np.asarray(y6, dtype=float).copy()
        y6[self.fixed_cols] = [float(v) for v in self.fixed_values]
        npose = len(full.layout.pose_unknowns)
        skip = {full.index(g) for g in given}
        # J_IK's block: every cable unknown (the given lengths left out); J_FK's: every
        # unknown but the lengths (eq. 7 with pose-coordinate columns)
        ik_cols = [k for k in range(npose, full.n_unknowns) if k not in skip]
        fk_cols = [k for k, nm in enumerate(full.names) if not nm.startswith("L0_")]
        if len(ik_cols) != self.N or len(fk_cols) != self.N:
            raise InvalidInputError(f"the IK and FK blocks need {self.N} columns each, got "
                                    f"{len(ik_cols)} and {len(fk_cols)} (give n - 6 lengths "
                                    "in `given`)")
        self.ik = FoldCurve(full, y6, v0, columns=ik_cols)
        self.fk = FoldCurve(full, y6, u0, columns=fk_cols)

    @property
    def n_unknowns(self) -> int:
        """``len(y) + 2 N``."""
        return len(self.free_cols) + 2 * self.N

    @property
    def n_equations(self) -> int:
        """``N`` (F), ``N + 1`` (IK block), ``N + 1`` (FK block)."""
        return 3 * self.N + 2

    @property
    def names(self) -> list[str]:
        """The state's names, ``v_1`` ..., ``u_1`` ..."""
        fn = self.full.names
        return ([fn[k] for k in self.free_cols] + [f"v_{k + 1}" for k in range(self.N)]
                + [f"u_{k + 1}" for k in range(self.N)])

    @property
    def positive(self) -> np.ndarray:
        """Every ``L0`` and ``Fx``."""
        return np.array([k for k, s in enumerate(self.names) if s.startswith(("L0_", "Fx_"))])

    @property
    def equation_scale(self) -> np.ndarray:
        """Those of the IK block, then the FK block's null-vector rows."""
        return np.concatenate([self.ik.equation_scale, self.fk.equation_scale[self.N:]])

    def unknown_scale(self, w) -> np.ndarray:
        """The blocks' scales (fixed at construction)."""
        s_ik = self.ik.unknown_scale(None)
        s_fk = self.fk.unknown_scale(None)
        m = self.full.n_unknowns
        return np.concatenate([s_ik[self.free_cols], s_ik[m:], s_fk[m:]])

    def reduce(self, y6) -> np.ndarray:
        """The state without the fixed pose coordinates."""
        return np.asarray(y6)[self.free_cols]

    def expand(self, y, bk=None) -> np.ndarray:
        """The full state: ``y`` with the fixed coordinates at their values."""
        from sagedu.numbers._backend import backend_of

        bk = bk or backend_of(y)
        out = np.empty(self.full.n_unknowns, dtype=object if bk.name != "float" else float)
        out[self.free_cols] = np.asarray(y)
        for k, val in zip(self.fixed_cols, self.fixed_values, strict=True):
            out[k] = bk.number(val) if bk.name != "float" else float(val)
        return out

    def split(self, w):
        """``(y, v, u)``."""
        m = len(self.free_cols)
        return w[:m], w[m:m + self.N], w[m + self.N:]

    def pack(self, y, v, u) -> np.ndarray:
        """``w`` from ``(y, v, u)``."""
        return np.concatenate([np.asarray(y), np.asarray(v), np.asarray(u)])

    def residual(self, w, bk=None) -> np.ndarray:
        """``(F, F_u v, l . v - 1, J_FK u, m . u - 1)``."""
        y, v, u = self.split(w)
        y6 = self.expand(y, bk)
        R1 = self.ik.residual(self.ik.pack(y6, v), bk)
        R2 = self.fk.residual(self.fk.pack(y6, u), bk)
        return np.concatenate([R1, R2[self.N:]])

    def _map(self, col: int, second: bool) -> int | None:
        """Column of a block's Jacobian -> column of ``w`` (None: a fixed coordinate)."""
        m6, m = self.full.n_unknowns, len(self.free_cols)
        if col < m6:
            return None if col in self.fixed_cols else self.free_cols.index(col)
        return m + (self.N if second else 0) + col - m6

    def jacobian(self, w, bk=None) -> np.ndarray:
        """The blocks' Jacobians, their columns mapped onto ``w``."""
        from sagedu.numbers._backend import backend_of

        bk = bk or backend_of(w)
        y, v, u = self.split(w)
        y6 = self.expand(y, bk)
        J1 = self.ik.jacobian(self.ik.pack(y6, v), bk)
        J2 = self.fk.jacobian(self.fk.pack(y6, u), bk)[self.N:]
        out = bk.zeros((self.n_equations, self.n_unknowns))
        for J, second, r0 in ((J1, False, 0), (J2, True, J1.shape[0])):
            for c in range(J.shape[1]):
                k = self._map(c, second)
                if k is not None:
                    out[r0:r0 + J.shape[0], k] = J[:, c]
        return out

    def derivatives(self, w, order: int, bk=None):
        """The blocks' second derivatives, mapped onto ``w`` (rows of ``F`` once)."""
        from sagedu.numbers._backend import backend_of

        bk = bk or backend_of(w)
        y, v, u = self.split(w)
        y6 = self.expand(y, bk)
        R, C, V = [], [], []
        blocks = ((self.ik, v, False, 0, 0), (self.fk, u, True, self.N, 2 * self.N + 1))
        for blk, z, second, skip, r0 in blocks:
            rows, cols, vals = blk.derivatives(blk.pack(y6, z), order, bk)
            for i, (a, b), val in zip(rows, cols, vals, strict=True):
                if int(i) < skip:
                    continue  # F's Hessian: the IK block has it already
                ka, kb = self._map(int(a), second), self._map(int(b), second)
                if ka is None or kb is None:
                    continue
                R.append(r0 + int(i) - skip)
                C.append((ka, kb) if ka <= kb else (kb, ka))
                V.append(val)
        vals_out = np.empty(len(V), dtype=object if bk.name != "float" else float)
        for k, x in enumerate(V):
            vals_out[k] = x
        return np.array(R, int), np.array(C, int).reshape(-1, 2), vals_out


@dataclass
class CombinedSearch:
    """The search for combined singularities along traced fold curves.

    Attributes
    ----------
    found : list of dict
        Each located point: ``point`` (plane), ``certified``, ``radius``, ``state``.
    brackets : int
        Sign changes of ``det J_FK`` seen along the fold curves.
    extent : list of dict
        What was searched: per fold curve its plane, number of points, arclength in the plane
        (m), the range of ``det J_FK`` (scaled) along it, and its ends.
    """

    found: list
    brackets: int
    extent: list

    def to_dict(self) -> dict:
        """JSON-ready."""
        return {"found": self.found, "brackets": self.brackets, "extent": self.extent}


def combined_singularities(sections) -> CombinedSearch:
    """Search the fold curves of cross-sections for combined singularities.

    Along each traced fold curve ``J_IK`` is singular; a sign change of ``det J_FK`` between
    two consecutive points brackets a point where ``J_FK`` is singular too. Each bracket is
    located by Newton on :class:`CombinedSystem` and certified (Kantorovich, ball arithmetic).

    Parameters
    ----------
    sections : CrossSection or list of CrossSection

    Returns
    -------
    CombinedSearch

    Examples
    --------
    >>> search = combined_singularities([])
    >>> search.brackets, search.found, search.extent
    (0, [], [])
    """
    if isinstance(sections, CrossSection):
        sections = [sections]
    found, extent, brackets = [], [], 0
    for sec in sections:
        for c in sec.curves:
            if c.kind != "sing":
                continue
            d = c.dets["det_J_FK"]
            extent.append({"plane": f"{sec.plane.fixed}={sec.plane.value}",
                           "points": len(c.w),
                           "length": float(np.sum(np.linalg.norm(np.diff(c.points, axis=0),
                                                                 axis=1))),
                           "det_J_FK_range": [float(np.min(d)), float(np.max(d))],
                           "ends": [c.points[0].tolist(), c.points[-1].tolist()]})
            for k in np.nonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)[0] + 1:
                brackets += 1
                found.append(_locate_combined(sec, c, int(k)))
    return CombinedSearch(found, brackets, extent)


def _locate_combined(sec: CrossSection, c: Curve, k: int) -> dict:
    """Newton on the combined system from the bracket ``(k - 1, k)``, then its certificate."""
    d = c.dets["det_J_FK"]
    f = d[k - 1] / (d[k - 1] - d[k])
    wk = c.w[k - 1] + f * (c.w[k] - c.w[k - 1])
    y, v = c.system.split(wk)
    q, L0, Fx, Fz, al = c.system.aug.unpack(y)
    full = full_system(sec.robot, q)
    y6 = full.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=al)
    n = sec.robot.n
    cols = [*range(6), *range(6 + n, 6 + 4 * n)]
    sc = full.unknown_scale(y6)
    Jfk = np.asarray(full.jacobian(y6), dtype=float)[:, cols] * sc[cols] / \
        full.equation_scale[:, None]
    u0 = _null(Jfk) * sc[cols]
    # v of the fold curve (cable columns) is the IK block's null vector here
    cs = CombinedSystem(full, sec.plane, y6, np.asarray(v, dtype=float), u0)
    w0 = cs.pack(cs.reduce(y6), v, u0)
    w = solve_square(cs, w0, max_iter=40)
    if w is None:
        return {"point": [float(x) for x in wk[:2]], "certified": False, "located": False,
                "note": "Newton on the combined system did not converge"}
    cert = certify(cs, w)
    return {"point": [float(x) for x in w[:2]], "located": True,
            "certified": bool(cert.certified), "radius": cert.existence_radius,
            "L0": [float(x) for x in cs.expand(cs.split(w)[0])[6:6 + n]]}

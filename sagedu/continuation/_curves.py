"""A generic two-dimensional curve tracer: the solution set of a system one equation short of
square (a fold curve, a length-limit curve, an FK fold curve in a plane of two lengths),
followed by pseudo-arclength both ways from a point, and the record of the traced points
(:class:`Curve`).

:func:`trace_curve` follows a curve system from a point by the step-halving walk of
:func:`sagedu.continuation.walk`: one step is a tangent predictor and the corrector of
:mod:`sagedu.continuation._corrector` (the bordered Jacobian of the previous point); the step
is also refused when the chord between consecutive points could leave the curve by more than
``chord_tol`` in the plane, so that the polyline of the traced points stays within it.
:meth:`Curve.certify_sample` proves a sample of points in ball arithmetic
(:func:`sagedu.solvers.certify` on the square system obtained by pinning one plane coordinate,
:class:`sagedu.systems.Pinned`).

Evidence: the traced points are floating-point evidence (``"numerical"``); a certified sample
point is ``"proved"`` (a Kantorovich ball that contains a true point of the curve). A traced
curve put in proved pseudo-arclength tubes (:meth:`Curve.follow_in_tubes`,
:func:`sagedu.continuation.curve_tubes`: the length-limit curves) is ``"proved"``: one
connected arc of the true curve from its certified first point over the traced arclength.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.continuation._continuation import walk
from sagedu.continuation._corrector import bordered_tangent, correct, null_vector
from sagedu.errors import Interrupted, SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence
from sagedu.solvers._certify import certify
from sagedu.solvers._newton import newton
from sagedu.systems._augmented import Pinned

__all__ = ["Curve", "CurveEvent", "trace_curve", "solve_square"]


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
        ``"sing"``, ``"length"`` or ``"stability"`` (``det K = 0`` on an IK branch,
        :func:`sagedu.analyses.trace_stability_curves`).
    cable : int or None
        The cable (from 1) of a length-limit curve.
    system : curve system
        :class:`sagedu.analyses.FoldCurve`, :class:`sagedu.systems.LengthCurve` or
        :class:`sagedu.systems.StabilityCurve`: the curve's system (``w`` are its unknowns).
    plane : sagedu.systems.Plane or None
        None for a curve in a plane of lengths (:mod:`sagedu.analyses`).
    w : ndarray (m, n_unknowns)
        The traced points, in order.
    residuals : ndarray (m,)
        ``max_i |R_i(w)| / scale_i`` at each point (float64).
    dets : dict of ndarray
        Monitors along the curve, one value per point (:func:`sagedu.analyses.point_dets`,
        :func:`sagedu.analyses.ik_monitor`).
    L0 : ndarray (m, n)
        Rest lengths along the curve.
    events : list of CurveEvent
    closed : bool
    stopped : tuple of 2 str
        Why each end stopped (backward end, forward end).
    certificates : dict
        Point index -> :class:`sagedu.solvers.Certificate` (:meth:`certify_sample`).
    types : dict
        Point index -> classification type (:func:`sagedu.analyses.classify_curve`: float64
        ranks, ``"numerical"``).
    seconds : float
    max_length : float or None
        The length limit of the section.
    coords : (int, int)
        The columns of ``w`` that are the plane's coordinates (:func:`trace_curve`).
    followed : dict or None
        How the trace is backed (:meth:`follow_in_tubes`; None: not asked): ``evidence``
        (``"proved"``: the traced arclength is covered by proved pseudo-arclength tubes from
        the certified first point, :func:`sagedu.continuation.curve_tubes`; ``"numerical"``:
        the float trace only), ``tubes``, ``seconds`` (and the tubes' details).
    tubes : CurveTubes or None
        The tubes themselves.
    """

    kind: str
    cable: int | None
    system: Any
    plane: Any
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
    followed: dict | None = None
    tubes: Any = None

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
            there, the system's ``rescaled_at``), not of the trace's start: along COGIRO's FK
            fold curves a force grows by orders of magnitude (:mod:`sagedu.analyses`).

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
                    square = Pinned(self.system.rescaled_at(self.w[k]), square.k, square.value)
                self.certificates[k] = certify(square, self.w[k], dps=dps)
        for e in self.events:
            if e.kind == "length_limit" and e.located and e.index < m and \
                    self.max_length is not None and np.array_equal(self.w[e.index], e.w):
                # where the curve meets a limit: the curve's system with L0_i pinned there
                sq = Pinned(self.system, self.system.aug.index(f"L0_{e.cable}"),
                            self.max_length)
                self.certificates[e.index] = certify(sq, self.w[e.index], dps=dps)
        return self.certificates

    def branches(self) -> np.ndarray:
        """``+1`` / ``-1``: the sign of ``det J_IK`` at each point (0 on a fold curve, where
        the two branches meet)."""
        if self.kind == "sing":
            return np.zeros(len(self.w), dtype=int)
        return np.sign(self.dets["det_J_IK"]).astype(int)

    @property
    def evidence(self) -> Evidence:
        """``"proved"`` when the trace is covered by proved tubes (:meth:`follow_in_tubes`);
        else ``"numerical"``: the points are float pseudo-arclength steps (each certified
        sample point is ``"proved"``, :meth:`sample_evidence`)."""
        if self.followed is not None and self.followed.get("evidence") == PROVED:
            return PROVED
        return NUMERICAL

    def follow_in_tubes(self, **kwargs: Any) -> dict:
        """Put the trace in proved pseudo-arclength tubes (:func:`sagedu.continuation.
        curve_tubes`) where the curve system's interval enclosures exist (length-limit
        curves); a fold or a stability curve keeps the float trace (``"numerical"``, with the
        reason).

        Parameters
        ----------
        **kwargs
            Of :func:`sagedu.continuation.curve_tubes`.

        Returns
        -------
        dict
            :attr:`followed`.
        """
        import time

        from sagedu.continuation._curve_tubes import curve_boxes, curve_tubes

        t0 = time.perf_counter()
        boxes = curve_boxes(self.system) if len(self.w) > 1 else None
        if boxes is None:
            self.followed = {"evidence": NUMERICAL, "tubes": 0, "seconds": self.seconds,
                             "reason": "float pseudo-arclength trace: the interval "
                                       "enclosures of this curve system (its equations hold "
                                       "first derivatives) are not available for tubes"}
            return self.followed
        try:
            self.tubes = curve_tubes(self.system, self.w, self.coords, boxes=boxes, **kwargs)
        except SageduError as e:
            self.followed = {"evidence": NUMERICAL, "tubes": 0,
                             "seconds": time.perf_counter() - t0,
                             "reason": f"no tube: {e}"}
            return self.followed
        self.followed = self.tubes.to_dict()
        return self.followed

    def sample_evidence(self, k: int) -> Evidence:
        """``"proved"`` at a point whose certificate holds (a Kantorovich ball around it holds
        a true point of the curve), ``"numerical"`` at every other point."""
        ct = self.certificates.get(k)
        return PROVED if ct is not None and ct.certified else NUMERICAL

    def to_dict(self, points: bool = True) -> dict:
        """JSON-ready: the curve's kind, size, ends, residual, types, certified sample and
        events, each with its ``evidence``; ``points`` the traced points in the plane."""
        out: dict[str, Any] = {
            "kind": self.kind, "cable": self.cable, "n_points": len(self.w),
            "closed": self.closed, "stopped": list(self.stopped),
            "max_residual": float(np.max(self.residuals)),
            "types": sorted(set(self.types.values())),
            "certified_sample": [{"index": int(i), "point": self.points[i].tolist(),
                                  "certified": bool(ct.certified),
                                  "radius": ct.existence_radius,
                                  "evidence": self.sample_evidence(int(i))}
                                 for i, ct in sorted(self.certificates.items())],
            "events": [{"kind": e.kind, "index": e.index, "cable": e.cable,
                        "point": list(e.point), "located": e.located}
                       for e in self.events],
            "followed": self.followed if self.followed is not None else {
                "evidence": NUMERICAL, "tubes": 0, "seconds": self.seconds},
            "evidence": self.evidence}
        if self.types:
            out["types_evidence"] = NUMERICAL  # float64 ranks, no proof
        if points:
            out["points"] = self.points.tolist()
        return out


class _Stop(Exception):
    """Raised inside a walk's step to end the trace (the box, a closed curve)."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def solve_square(system: Any, w0: Any, max_iter: int = 30) -> np.ndarray | None:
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
    >>> from sagedu.systems import LengthCurve, Plane, Pinned, plane_system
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
        c = correct(lambda z: np.asarray(cs.residual(z * s), dtype=float) / e, zp, t,
                    matrix=np.vstack([Jz, t]), max_iter=8)
        z, it = c.z, c.iterations
        wn = z * s
        if not c.converged or not all(wn[k] > 0 for k in cs.positive):
            return None
        # chord vs arc: the corrector moved the point by ~ kappa h^2 / 2 normal to the
        # tangent; the chord strays from the arc by a quarter of that
        dev = float(np.linalg.norm((z - zp)[cc] * s[cc])) / 4
        if dev > chord_tol:
            return None
        try:
            Jn = scaled_jac(wn)
            tn = bordered_tangent(Jn, t)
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
    t_start = bordered_tangent(J0, t0)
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


def trace_curve(cs: Any, w0: Any, box: Any = None, *, h: float = 0.01, h_max: float = 0.05,
                h_min: float = 1e-9, chord_tol: float = 5e-7, max_points: int = 20000,
                progress: Any = None, coords: tuple = (0, 1),
                along: Any = None) -> tuple[np.ndarray, bool, tuple[str, str]]:
    """Follow a curve system (one equation short of square) through ``w0`` both ways.

    Each step is one call of :func:`sagedu.continuation.walk`'s ``advance``: a tangent
    predictor of length ``h`` (scaled unknowns), a chord corrector orthogonal to the tangent
    (the bordered Jacobian of the previous point), accepted when Newton converges, every ``L0``
    and ``Fx`` stays > 0, the tangent turns by less than 18 degrees and the chord strays by
    less than ``chord_tol`` (m) from the curve in the plane; a refused step is halved.

    Parameters
    ----------
    cs : curve system
        :class:`sagedu.analyses.FoldCurve`, :class:`sagedu.systems.LengthCurve` ...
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
    >>> from sagedu.analyses import fold_curve_at, ik_solutions
    >>> from sagedu.systems import Plane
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
    t0 = null_vector(J0)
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


"""Workspace cross-sections: the singularity and length-limit curves that bound each IK
branch's region in a plane of poses (the paper's Fig. 4 right), and the grid check.

In a plane of poses (two position coordinates free, the third and the orientation fixed: the
paper's ``z_g = 2``, ``R = I``) the IK solutions of a 6-cable robot form a surface over the
plane that folds along curves, the *sing* curves of Fig. 4 (right), where two IK branches meet;
a branch's part of the cross-section ends there or where some rest length reaches its limit
(``L0_i = max_length``, a *length-limit* curve). Both kinds of curve are one-dimensional
solution sets of a system one equation short of square (:class:`sagedu.analyses.FoldCurve`,
:class:`sagedu.systems.LengthCurve`), followed by :func:`sagedu.continuation.trace_curve`.
Along each curve the events are recorded (sign changes by
:func:`sagedu.continuation.sign_brackets`): where a fold curve meets a length limit (located on
the curve), where ``det J`` or ``det J_FK`` changes sign (a parallel-robot or combined
singularity), where the curve turns back in the plane (a cusp), leaves the box, or closes.

A branch is named by the sign of ``det J_IK`` (the paper's square matrix at fixed ``alpha``,
rows and columns scaled as in :func:`sagedu.analyses.classify`): the two branches that meet
at a fold have opposite signs. :func:`cross_section` finds and traces every curve reachable from
seeds (the IK solutions at a reference pose, and scan lines across the box), splits them into
pieces of one branch, and says which pieces bound the region where a branch exists within the
limits (``active``). :func:`grid_section` is the independent check: a grid of complete IK
searches, classified point by point.

The third kind of curve, where an IK branch loses stability (``det K = 0``, the stiffness of
the equilibrium singular), and the regions where each branch is stable, are added to a
cross-section by :func:`sagedu.analyses.stable_cross_section` (``analyses._stability_curves``).

Evidence: the curves are float pseudo-arclength traces (``"numerical"``), their certified
sample points ``"proved"``; the types along them are float64 ranks (``"numerical"``); the grid's
counts are searches (``"searched"``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from sagedu.analyses._classify import classify
from sagedu.continuation._arclength import follow_arclength
from sagedu.continuation._bracket import bracket_point, sign_brackets
from sagedu.continuation._corrector import null_vector
from sagedu.continuation._curves import Curve, CurveEvent, solve_square, trace_curve
from sagedu.errors import ConvergenceError, Interrupted, InvalidInputError, SageduError
from sagedu.evidence import NUMERICAL, SEARCHED, Evidence, weakest
from sagedu.model._robot import Robot
from sagedu.systems._augmented import LengthCurve, Pinned, Plane, full_system, plane_system
from sagedu.systems._curve_systems import FoldCurve
from sagedu.systems._protocol import scaled_jacobian
from sagedu.systems._system import System

__all__ = ["point_dets", "fold_curve_at", "length_curve_at", "crossings_parity",
           "CrossSection", "cross_section", "GridSection", "grid_section", "cross_sections",
           "classify_curve", "curve_record", "insert_event_points", "curve_pieces"]


def point_dets(full: System, u: Any) -> dict:
    """Signed determinants at a state, for branch names and events (float64).

    ``det_J_IK`` and ``det_J_FK`` are those of the paper's matrices scaled as
    :func:`sagedu.analyses.classify` scales them (rows by the equations' natural sizes,
    columns by the unknowns'), ``J_FK`` with pose-coordinate columns (its determinant differs
    from eq. 7's twist form by the constant factor ``det T`` at a fixed orientation); ``det_J``
    is the wrench matrix of eq. 5, ``J = V U``.

    Parameters
    ----------
    full : System
        :func:`sagedu.systems.full_system`.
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
    >>> from sagedu.systems import full_system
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
    See :func:`sagedu.continuation.trace_curve`.
    """
    cs0, y = _curve_base(robot, plane, state)
    sc = cs0.unknown_scale(y)
    Fu = np.asarray(cs0.jacobian(y), dtype=float)[:, 2:] * sc[2:] / cs0.equation_scale[:, None]
    v0 = null_vector(Fu) * sc[2:]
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
    The same point as in :func:`sagedu.continuation.solve_square`'s example:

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


def curve_record(kind: str, cable: int | None, cs: Any, plane: Plane, w: Any, closed: bool,
                 stopped: tuple, max_length: float | None, seconds: float) -> Curve:
    """A :class:`sagedu.continuation.Curve` of a cross-section (``kind`` ``"sing"``,
    ``"length"`` or ``"stability"``) with its per-point diagnostics (residuals,
    :func:`point_dets`, rest lengths) and its events (sign changes, length limits located)."""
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
            # points already on the limit (inserted by insert_event_points) are events
            for k in np.nonzero(np.abs(g) <= 1e-12 * max_length)[0]:
                ev.append(CurveEvent("length_limit", int(k), i + 1, tuple(
                    float(v) for v in curve.w[k, :2]), True,
                    f"L0_{i + 1} reaches {max_length:g} m", curve.w[k]))
            for k in sign_brackets(g):
                if g[k] == 0:
                    continue  # on the limit: an event of the loop above
                guess = bracket_point(g, curve.w, k)
                wk = solve_square(Pinned(cs, cs.aug.index(f"L0_{i + 1}"), max_length), guess)
                pt = tuple(float(v) for v in (wk if wk is not None else guess)[:2])
                ev.append(CurveEvent("length_limit", int(k), i + 1, pt, wk is not None,
                                     f"L0_{i + 1} reaches {max_length:g} m", wk))
    names = {"det_J": ("det_J_sign", "det J changes sign: a parallel-robot singularity"),
             "det_J_FK": ("det_J_FK_sign", "det J_FK changes sign: J_FK singular between "
                          "these points")}
    if curve.kind == "stability":
        del names["det_J_FK"]  # zero along the curve: its sign is noise
    if curve.kind in ("length", "stability"):
        names["det_J_IK"] = ("branch_change", "det J_IK changes sign: the curve crosses a "
                             "fold, from one branch to the other")
    for key, (kind, note) in names.items():
        g = curve.dets[key]
        for k in sign_brackets(g):
            pt = tuple(float(v) for v in bracket_point(g, curve.w[:, :2], k))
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


def classify_curve(curve: Curve, count: int = 20) -> dict:
    """The type of ``count`` points spread along a curve (float64 ranks,
    :func:`sagedu.analyses.classify` without proofs: ``"numerical"``): ``"full IK"`` on a fold
    curve away from special points, ``"regular"`` on a length-limit curve.

    Parameters
    ----------
    curve : Curve
    count : int

    Returns
    -------
    dict
        ``curve.types``, updated: point index -> type.
    """
    m = len(curve.w)
    for k in sorted(set(np.linspace(0, m - 1, min(count, m)).round().astype(int).tolist())):
        st = curve.state(k)
        curve.types[k] = classify(curve.system.aug.robot, st["pose"], st["L0"], st["Fx"],
                                  st["Fz"], st["alpha"], confirm=False).type
    return curve.types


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


def crossings_parity(polylines: Any, p0: Any, p1: Any) -> int:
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
    stability : StableRegions or None
        The stable workspace (:func:`sagedu.analyses.stable_cross_section`): the regions of
        each branch between its curves, each with the stability verdict at a sample point.
        Its curves are ``kind = "stability"`` (``det K = 0`` on a branch); their pieces carry
        ``"indices"``, the index of ``K`` on the two sides.
    stability_seconds : float
        The time of the stability curves and regions.
    evidence : str
        ``"numerical"`` (float traces; each certified sample point is ``"proved"``,
        :meth:`sagedu.continuation.Curve.sample_evidence`; a curve in proved tubes is
        ``"proved"``, its ``followed``), ``"proved"`` when every curve is in proved tubes.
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
    stability: Any = None
    stability_seconds: float = 0.0

    @property
    def evidence(self) -> Evidence:
        """The weakest of the curves' (``"numerical"`` as soon as one is a float trace)."""
        return weakest(*(c.evidence for c in self.curves)) if self.curves else NUMERICAL

    def polylines(self, branch: str, active_only: bool = True,
                  kinds: tuple = ("sing", "length")) -> list[np.ndarray]:
        """The pieces bounding ``branch`` (``"+"`` or ``"-"``; fold pieces count for both),
        of the curves of ``kinds`` (the stability curves do not bound a region: give
        ``("stability",)`` for them)."""
        out = []
        for p in self.pieces:
            if self.curves[p["curve"]].kind not in kinds:
                continue
            if (branch in p["branch"]) and (p["active"] or not active_only):
                out.append(self.curves[p["curve"]].points[p["start"]:p["stop"] + 1])
        return out

    def membership(self, points: Any) -> dict:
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
        """JSON-ready (the CLI's ``--json``): ``curves`` (one entry per piece: ``kind``
        (``"sing"``, ``"length"``, ``"stability"``), ``cable``, ``branch``, ``active``,
        ``points``; ``indices`` on a stability piece), ``traced`` (per curve, its events and
        certified sample, :meth:`sagedu.continuation.Curve.to_dict`), ``evidence``; with the
        stable workspace, ``stability`` (:meth:`sagedu.analyses.StableRegions.to_dict`, the
        number of stability curves and their time)."""
        c1, c2 = self.plane.coords
        curves = []
        for p in self.pieces:
            c = self.curves[p["curve"]]
            pts = c.points[p["start"]:p["stop"] + 1]
            entry = {"kind": c.kind, "cable": c.cable, "branch": p["branch"],
                     "active": bool(p["active"]), "curve": p["curve"], "points": pts.tolist()}
            if "indices" in p:  # of K on the two sides, with their evidence
                entry["indices"] = p["indices"]
                entry["indices_evidence"] = p.get("indices_evidence", NUMERICAL)
            curves.append(entry)
        traced = [{"curve": k, **c.to_dict(points=False)} for k, c in enumerate(self.curves)]
        return {"robot": self.robot.name, "plane": {"fixed": self.plane.fixed,
                                                    "value": self.plane.value,
                                                    "coordinates": [c1, c2]},
                "box": list(self.box), "max_length": self.max_length, "curves": curves,
                "traced": traced, "reference": {"point": list(self.reference["point"]),
                                                "members": self.reference["members"]},
                "seconds": self.seconds, "partial": self.partial, "evidence": self.evidence,
                **({} if self.stability is None else {
                    "stability": {**self.stability.to_dict(),
                                  "curves": sum(c.kind == "stability" for c in self.curves),
                                  "seconds": self.stability_seconds}})}


def _reference(robot, plane, point, max_length, seed):
    """IK solutions at a point of the plane, within the limits, and their branch signs."""
    from sagedu.analyses._ik_search import ik_solutions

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
                for k in sign_brackets(g[:, i]):
                    b = br.state(int(k))
                    if g[k, i] == 0:
                        st = b  # the point is on the limit
                    else:
                        a = br.state(int(k) - 1)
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


def insert_event_points(curve: Curve, max_length: float | None) -> Curve:
    """Insert the located length-limit points into the curve (they lie on it), so that its
    pieces end exactly there."""
    extra = [(e.index, e.w) for e in curve.events if e.kind == "length_limit" and e.located
             and not np.array_equal(e.w, curve.w[min(e.index, len(curve.w) - 1)])]
    if not extra:
        return curve
    w = list(curve.w)
    for k, wk in sorted(extra, key=lambda t: -t[0]):
        w.insert(k, wk)
    return curve_record(curve.kind, curve.cable, curve.system, curve.plane, np.array(w),
                         curve.closed, curve.stopped, max_length, curve.seconds)


def curve_pieces(k: int, curve: Curve, max_length: float | None) -> list[dict]:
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


def cross_section(robot: Robot, plane: Plane | str, box: Any,
                  max_length: float | None = None, *, reference: Any = None, scan: int = 2,
                  seed: int = 0, h: float = 0.01,
                  h_max: float = 0.05, chord_tol: float = 5e-7, max_curves: int = 30,
                  certify_count: int = 3, classify_count: int = 10, certified: bool = True,
                  progress: Any = None) -> CrossSection:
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
        First and largest step, and chord tolerance, of
        :func:`sagedu.continuation.trace_curve`.
    max_curves : int
        Stop after that many curves.
    certify_count, classify_count : int
        Points certified (:meth:`sagedu.continuation.Curve.certify_sample`) and classified
        (:func:`classify_curve`) per curve.
    certified : bool
        Put each traced curve in proved tubes where its system allows
        (:meth:`sagedu.continuation.Curve.follow_in_tubes`: the length-limit curves; the fold
        curves stay float traces); False (``sagedu workspace --fast``): float traces only.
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
            curve = curve_record(kind, ccable, cs, plane, W, closed, stopped, max_length,
                                  time.perf_counter() - t1)
            curve = insert_event_points(curve, max_length)
            if certify_count:
                curve.certify_sample(certify_count)
            if certified:
                say(f"curve {len(curves) + 1} in proved tubes")
                curve.follow_in_tubes()
            else:
                curve.followed = {"evidence": NUMERICAL, "tubes": 0,
                                  "seconds": curve.seconds}
            if classify_count:
                classify_curve(curve, classify_count)
            curves.append(curve)
            for e in curve.events:
                if e.kind == "length_limit" and e.located:
                    seeds.append(("length", e.cable - 1, curve.state(e.index), 1))
    except KeyboardInterrupt as exc:
        for k, c in enumerate(curves):
            pieces += curve_pieces(k, c, max_length)
        raise Interrupted(CrossSection(robot, plane, box, max_length, curves, pieces, ref,
                                       examined, time.perf_counter() - t0, True),
                          "cross-section") from exc
    for k, c in enumerate(curves):
        pieces += curve_pieces(k, c, max_length)
    return CrossSection(robot, plane, box, max_length, curves, pieces, ref, examined,
                        time.perf_counter() - t0)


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
    evidence : str
        ``"searched"``: each count is what a complete IK search found at that point (its
        stopping rule, not a proof that no other solution exists).
    """

    a: np.ndarray
    b: np.ndarray
    counts: dict
    seconds: float = 0.0

    @property
    def evidence(self) -> Evidence:
        """``"searched"`` (the class docstring)."""
        return SEARCHED

    @property
    def points(self) -> np.ndarray:
        """The grid points, ``(len(b) * len(a), 2)``, row by row."""
        A, B = np.meshgrid(self.a, self.b)
        return np.column_stack([A.ravel(), B.ravel()])


def grid_section(robot: Robot, plane: Plane | str, box: Any, shape: Any = (10, 10),
                 max_length: float | None = None, *, seed: int = 0, patience: int = 80,
                 progress: Any = None) -> GridSection:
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
    from sagedu.analyses._ik_search import ik_solutions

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


def _plane_chunk(robot, planes, box, max_length, kwargs, seed, k, size):
    """Chunk ``k`` of :func:`cross_sections`: the cross-section of plane ``k`` (picklable)."""
    return k, cross_section(robot, planes[k], box, max_length, seed=seed, **kwargs)


def cross_sections(robot: Robot, planes: Any, box: Any, max_length: float | None = None, *,
                   seed: int = 0, workers: int | None = None, client: Any = None,
                   scheduler: str | None = None, **kwargs: Any) -> list[CrossSection]:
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
    from sagedu.analyses._engine import run_chunks

    planes = [Plane.parse(p) if isinstance(p, str) else p for p in planes]
    out: dict[int, CrossSection] = {}
    run_chunks(_plane_chunk, (robot, planes, tuple(box), max_length, kwargs),
               lambda res: out.__setitem__(res[0], res[1]), seed=seed, chunk_size=1,
               max_starts=len(planes), stop=lambda done: False, workers=workers,
               client=client, scheduler=scheduler)
    return [out[k] for k in sorted(out)]


"""The stable workspace of a cross-section: the curves where an IK branch loses stability and
the regions where it is stable (issue "Stability of every equilibrium", item 6).

An IK solution is useful only if the platform rests there: the equilibrium at its own lengths
is stable, its stiffness ``K`` (:func:`sagedu.model.stiffness`) positive definite
(:func:`sagedu.analyses.stability`). Over a plane of poses each IK branch is a surface; on it
the smallest eigenvalue of ``K`` goes through zero along curves, ``det K = 0``. Since
``det J_FK = det C_c * det K`` with ``det C_c != 0`` for ``Fx > 0`` and no cable plane
vertical (:mod:`sagedu.model`'s stiffness docstring), these are the points where the IK
solution is an FK singularity. They are traced as the third kind of curve of a cross-section
(``kind = "stability"``, beside ``"sing"`` and ``"length"``) on
:class:`sagedu.systems.StabilityCurve` (the Moore-Spence system of ``J_FK`` on the IK surface:
regular at a simple zero of ``det K``, its derivatives the generated ones, so its points are
certified like a fold curve's) by :func:`sagedu.continuation.trace_curve`.

Seeds (:func:`stability_seeds`): where ``det J_FK`` changes sign along the curves already
traced (their ``det_J_FK_sign`` events: a stability curve meets a length limit or a fold
curve there) and along scan lines (each IK solution at the reference point and at the middle
of the scan lines, followed across the box by pseudo-arclength through its folds, with the
sign of ``det J_FK`` watched at every point).

The regions (:func:`stable_regions`): a grid of the box, for each branch the points where it
exists within the limits (:meth:`sagedu.analyses.CrossSection.membership`), cut into connected
regions by every curve of that branch (its region's border and its stability curves). One
complete IK search at each region's point farthest from the curves, and the stability of the
branch's solutions there (:func:`sagedu.analyses.stability`, an arb ``L D L^T`` on the
certified solution), label the whole region.

Evidence: the curves are float traces (``"numerical"``) with certified sample points
(``"proved"``); a region's verdict is proved at its sample point, and holds over the region
only as far as the traced curves are all the curves of ``det K = 0`` in the box (seeded,
not proved complete): the shading is ``"numerical"``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.analyses._cross_sections import (
    CrossSection,
    cross_section,
    curve_pieces,
    curve_record,
    insert_event_points,
    point_dets,
)
from sagedu.analyses._stability import Stability, stability, stability_at
from sagedu.continuation._arclength import follow_arclength
from sagedu.continuation._bracket import sign_brackets
from sagedu.continuation._corrector import null_vector
from sagedu.continuation._curves import Curve, solve_square, trace_curve
from sagedu.errors import ConvergenceError, Interrupted, SageduError
from sagedu.evidence import NUMERICAL, Evidence, weakest
from sagedu.model._robot import Robot
from sagedu.solvers._certify import certify
from sagedu.solvers._newton import newton
from sagedu.systems._augmented import Pinned, Plane, full_system, plane_system
from sagedu.systems._constructors import ik_system
from sagedu.systems._curve_systems import StabilityCurve
from sagedu.systems._protocol import scaled_jacobian

__all__ = ["stability_curve_at", "stability_seeds", "stability_across", "ik_stability",
           "trace_stability_curves", "StableRegions", "stable_regions", "stable_cross_section"]


def _plane_point(robot: Robot, plane: Plane, state: dict):
    """The plane system at a state's pose and the state as its unknown vector."""
    q = np.asarray(state["pose"], dtype=float)
    ia, ib = (("x", "y", "z").index(c) for c in plane.coords)
    aug = plane_system(robot, plane, float(q[ia]), float(q[ib]))
    y = np.asarray(aug.pack(q=aug.q, L0=state["L0"], Fx=state["Fx"], Fz=state["Fz"],
                            alpha=state["alpha"]), dtype=float)
    y[0], y[1] = q[ia], q[ib]
    return aug, y


def stability_curve_at(robot: Robot, plane: Plane, state: dict, pin: int = 1) -> tuple:
    """The stability-curve system near an IK state close to ``det K = 0``, and its point.

    Parameters
    ----------
    robot : Robot
    plane : Plane
    state : dict
        ``pose``, ``L0``, ``Fx``, ``Fz``, ``alpha`` of an IK solution near the curve (for
        example between two points of a branch where ``det J_FK`` changes sign).
    pin : int
        The plane coordinate (0 or 1) held at its value while Newton finds the point.

    Returns
    -------
    (StabilityCurve, ndarray)
        The system (:class:`sagedu.systems.StabilityCurve`, scaled at the point) and the
        point ``w = (y, u)``.

    Raises
    ------
    ConvergenceError
        No point of ``det J_FK = 0`` near the state.

    Examples
    --------
    See :func:`trace_stability_curves`.
    """
    aug, y = _plane_point(robot, plane, state)
    sc0 = StabilityCurve(aug, plane, y, np.ones(aug.n_equations))
    full = sc0.full
    y6 = sc0.expand(y)
    cols = [k for k, nm in enumerate(full.names) if not nm.startswith("L0_")]
    u0 = null_vector(scaled_jacobian(full, y6)[:, cols]) * full.unknown_scale(y6)[cols]
    sc = StabilityCurve(aug, plane, y, u0)
    w = solve_square(Pinned(sc, pin, float(y[pin])), sc.pack(y, u0))
    if w is None:
        raise ConvergenceError("no point of det K = 0 near this state: Newton on the "
                               "Moore-Spence system of J_FK failed")
    return sc.rescaled_at(w), w


def _det_fk(full, st: dict) -> float:
    return point_dets(full, full.pack(q=st["pose"], L0=st["L0"], Fx=st["Fx"], Fz=st["Fz"],
                                      alpha=st["alpha"]))["det_J_FK"]


def _between(a: dict, b: dict, ga: float, gb: float) -> dict:
    """The state where the linear interpolant of ``g`` between two states vanishes."""
    f = ga / (ga - gb) if ga != gb else 0.5
    return {k: np.asarray(a[k], dtype=float) + f * (np.asarray(b[k], dtype=float)
                                                    - np.asarray(a[k], dtype=float))
            for k in a}


def stability_seeds(section: CrossSection, scan: int = 1, seed: int = 0) -> list[tuple]:
    """Seeds of the stability curves of a cross-section (module docstring).

    Parameters
    ----------
    section : CrossSection
        Its sing and length curves traced (:func:`sagedu.analyses.cross_section`).
    scan : int
        Scan lines (at evenly spaced values of the second coordinate) besides the reference
        point's two lines.
    seed : int
        Seed of the IK searches.

    Returns
    -------
    list of (dict, int)
        An IK state close to ``det J_FK = 0`` and the plane coordinate to pin there.
    """
    from sagedu.analyses._ik_search import ik_solutions

    robot, plane, box = section.robot, section.plane, section.box
    out: list[tuple] = []
    for c in section.curves:
        if c.kind == "stability":
            continue
        for e in c.events:
            if e.kind == "det_J_FK_sign" and 0 < e.index < len(c.w):
                g = c.dets["det_J_FK"]
                out.append((_between(c.state(e.index - 1), c.state(e.index),
                                     g[e.index - 1], g[e.index]), 1))
    limit = math.inf if section.max_length is None else section.max_length
    mid_a = 0.5 * (box[0] + box[1])
    starts: list[tuple[tuple, tuple[int, ...]]] = [(tuple(section.reference["point"]), (0, 1))]
    starts += [((mid_a, box[2] + (j + 0.5) * (box[3] - box[2]) / scan), (0,))
               for j in range(scan)]
    for point, alongs in starts:
        try:
            sols = ik_solutions(robot, plane.pose(*point), max_length=limit, seed=seed)
        except SageduError:
            continue
        for s in sols:
            full = full_system(robot, s.system.q)
            for along in alongs:
                name = plane.coords[along]
                for direction in (1, -1):
                    try:
                        br = follow_arclength(s.system, s.u, name, direction=direction,
                                              h=0.05, h_max=0.2, bounds=(box[2 * along],
                                                                         box[2 * along + 1]),
                                              max_steps=300, max_folds=3)
                    except SageduError:
                        continue
                    states = [br.state(k) for k in range(len(br.points))]
                    g = np.array([_det_fk(full, st) for st in states])
                    for k in sign_brackets(g):
                        if g[k] != 0:
                            out.append((_between(states[k - 1], states[k], g[k - 1], g[k]),
                                        1 - along))
    return out


def ik_stability(robot: Robot, plane: Plane | str, point: Any,
                 max_length: float | None = None, *, seed: int = 0) -> list[dict]:
    """The IK solutions at a point of a plane, their branch and their stability.

    Parameters
    ----------
    robot : Robot
    plane : Plane or str
    point : (a, b)
        The plane's two coordinates, m.
    max_length : float, optional
        As :func:`sagedu.ik_solutions` (default the robot's; ``math.inf``: none).
    seed : int

    Returns
    -------
    list of dict
        Per solution (in the search's order): ``solution`` (:class:`sagedu.analyses.
        Solution`), ``branch`` (``"+"`` / ``"-"``: the sign of ``det J_IK``,
        :func:`sagedu.analyses.point_dets`), ``stability`` (:func:`sagedu.analyses.
        stability`: proved on the certified solution).

    Examples
    --------
    Both IK solutions at the pose of section III.A.2 are stable (proved):

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> out = ik_stability(robots.marionet_crane(), "z=2", MARIONET_POSE[:2])
    >>> [(e["branch"], e["stability"].label(), e["stability"].evidence) for e in out]
    [('+', 'stable', 'proved'), ('-', 'stable', 'proved')]
    """
    from sagedu.analyses._ik_search import ik_solutions

    if isinstance(plane, str):
        plane = Plane.parse(plane)
    out = []
    for s in ik_solutions(robot, plane.pose(float(point[0]), float(point[1])),
                          max_length=max_length, seed=seed):
        full = full_system(robot, s.system.q)
        d = point_dets(full, full.pack(q=s.system.q, L0=s.L0, Fx=s.Fx, Fz=s.Fz,
                                       alpha=s.alpha))["det_J_IK"]
        out.append({"solution": s, "branch": "+" if d > 0 else "-", "stability": stability(s)})
    return out


def _on_curve(curves: list, w: np.ndarray, system: Any) -> bool:
    """Whether the point ``w`` lies on a stability curve already traced (within 1e-4 of its
    polyline in the plane coordinates and the rest lengths, m)."""
    y, _ = system.split(np.asarray(w))
    L0 = np.asarray(system.aug.unpack(y)[1], dtype=float)
    p = np.concatenate([np.asarray(w[:2], float), L0])
    for c in curves:
        if c.kind != "stability":
            continue
        P = np.hstack([c.points, c.L0])
        if len(P) == 1:
            d = float(np.linalg.norm(P[0] - p))
        else:
            a, b = P[:-1], P[1:]
            s = b - a
            t = np.clip(np.einsum("ij,ij->i", p - a, s)
                        / np.maximum(np.einsum("ij,ij->i", s, s), 1e-300), 0.0, 1.0)
            d = float(np.min(np.linalg.norm(a + t[:, None] * s - p, axis=1)))
        if d < 1e-4:
            return True
    return False


def stability_across(curve: Curve, k: int, offset: float = 1e-3) -> tuple:
    """The stability of the IK branch on both sides of a stability curve at its point ``k``.

    The pose moves by ``offset`` (m) along the plane normal of the curve there, each way; the
    IK at the moved pose is solved by Newton from the curve's state (the same branch),
    certified (Kantorovich), and :func:`sagedu.analyses.stability_at` judges it on its
    certificate: ``"proved"`` when the certificate holds and the pivots' signs are decided,
    ``"numerical"`` otherwise.

    Parameters
    ----------
    curve : Curve
        A traced stability curve.
    k : int
        A point of it (not an end).
    offset : float
        m.

    Returns
    -------
    (Stability, Stability)
        On the side of ``+n`` and of ``-n``, ``n`` the tangent turned by +90 degrees in the
        plane.

    Raises
    ------
    ConvergenceError
        Newton failed at an offset pose.
    """
    P = curve.points
    j0, j1 = max(0, k - 1), min(len(P) - 1, k + 1)
    t = P[j1] - P[j0]
    t = t / np.linalg.norm(t)
    n = np.array([-t[1], t[0]])
    st = curve.state(k)
    plane = curve.plane
    robot = curve.system.aug.robot
    ia, ib = (("x", "y", "z").index(c) for c in plane.coords)
    out = []
    for sgn in (1.0, -1.0):
        q = np.asarray(st["pose"], dtype=float).copy()
        q[ia] += sgn * offset * n[0]
        q[ib] += sgn * offset * n[1]
        ik = ik_system(robot, q.tolist())
        u0 = ik.pack(q=ik.q, L0=st["L0"], Fx=st["Fx"], Fz=st["Fz"], alpha=st["alpha"])
        r = newton(ik, np.asarray(u0, dtype=float))
        if not r.converged:
            raise ConvergenceError(f"the IK beside the stability curve (point {k}) did not "
                                   "converge")
        out.append(stability_at(ik, r.u, certify(ik, r.u)))
    return out[0], out[1]


def trace_stability_curves(section: CrossSection, *, scan: int = 1, seed: int = 0,
                           h: float = 0.01, h_max: float = 0.05, chord_tol: float = 5e-7,
                           max_curves: int = 10, certify_count: int = 3,
                           progress: Any = None) -> list[Curve]:
    """Trace the stability curves (``det K = 0`` on an IK branch) of a cross-section and add
    them to it (module docstring).

    Each curve is recorded like the others (:func:`sagedu.analyses.curve_record`: residuals,
    ``det_J_IK`` along it, which names its branch, and the events: the length limits it
    meets, where it passes from one branch to the other), split into pieces of one branch
    (appended to ``section.pieces`` with ``"indices"``: the index of ``K`` on the two sides at
    the piece's middle, :func:`stability_across`, and ``"indices_evidence"``), and a sample of
    its points certified.

    Parameters
    ----------
    section : CrossSection
        From :func:`sagedu.analyses.cross_section`; changed in place.
    scan, seed
        Of :func:`stability_seeds`.
    h, h_max, chord_tol
        Of :func:`sagedu.continuation.trace_curve`.
    max_curves : int
        At most that many stability curves.
    certify_count : int
        Points certified per curve (:meth:`sagedu.continuation.Curve.certify_sample`).
    progress : callable, optional
        ``progress(text)``.

    Returns
    -------
    list of Curve
        The stability curves traced (also in ``section.curves``).

    Examples
    --------
    A top-heavy MARIONET-CRANE (its centre of mass raised 0.4 m above the platform frame):
    at ``z_g = 2`` a stability curve crosses ``y_g = 10`` near ``x_g = 0.654``
    (``tests/test_stability_curves.py``):

    >>> from sagedu import robots
    >>> from sagedu.analyses import cross_section
    >>> robot = robots.marionet_crane().replace(center_of_mass=[0, 0, 0.4])
    >>> sec = cross_section(robot, "z=2", (0.55, 0.75, 9.95, 10.05), scan=1)  # doctest: +SKIP
    >>> [c.kind for c in trace_stability_curves(sec)]  # doctest: +SKIP
    ['stability']
    """
    say = progress or (lambda text: None)
    robot, plane, box, max_length = section.robot, section.plane, section.box, \
        section.max_length
    say("stability seeds: det J_FK along the curves and the scan lines")
    seeds = stability_seeds(section, scan=scan, seed=seed)
    found: list[Curve] = []
    for st, pin in seeds:
        if len(found) >= max_curves:
            break
        cs: StabilityCurve | None = None
        w = np.zeros(0)
        for p in (pin, 1 - pin):
            try:
                cs, w = stability_curve_at(robot, plane, st, p)
                break
            except (SageduError, np.linalg.LinAlgError):
                continue
        if cs is None or _on_curve(section.curves, w, cs):
            continue
        a, b = float(w[0]), float(w[1])
        if not (box[0] <= a <= box[1] and box[2] <= b <= box[3]):
            continue
        say(f"tracing stability curve {len(found) + 1}")
        t1 = time.perf_counter()
        try:
            W, closed, stopped = trace_curve(cs, w, box, h=h, h_max=h_max, chord_tol=chord_tol)
        except SageduError:
            continue
        curve = curve_record("stability", None, cs, plane, W, closed, stopped, max_length,
                             time.perf_counter() - t1)
        curve = insert_event_points(curve, max_length)
        if certify_count:
            curve.certify_sample(certify_count)
        k = len(section.curves)
        section.curves.append(curve)
        found.append(curve)
        for piece in curve_pieces(k, curve, max_length):
            mid = (piece["start"] + piece["stop"]) // 2
            try:
                plus, minus = stability_across(curve, max(1, min(mid, len(W) - 2)))
                piece["indices"] = [plus.index, minus.index]
                piece["indices_evidence"] = weakest(plus.evidence, minus.evidence)
            except (SageduError, np.linalg.LinAlgError):
                piece["indices"] = [None, None]
                piece["indices_evidence"] = NUMERICAL
            section.pieces.append(piece)
    return found


@dataclass
class StableRegions:
    """Where each IK branch of a cross-section exists within the limits and is stable.

    Attributes
    ----------
    a, b : ndarray
        The grid's coordinates.
    members : dict
        ``"+"`` / ``"-"``: bool arrays ``(len(b), len(a))``, the branch exists within the
        limits (:meth:`sagedu.analyses.CrossSection.membership`).
    labels : dict
        The same shape, int: the region of each grid point (-1 where the branch is absent).
    regions : list of dict
        ``branch``, ``id``, ``size`` (grid points), ``sample`` (a, b), ``verdict``
        (``"stable"``, ``"unstable"``, ``"undecided"``, ``"mixed"`` or ``"no solution"``),
        ``indices`` (of the branch's solutions at the sample), ``stability`` (their
        :class:`sagedu.analyses.Stability`), ``sample_evidence`` (the weakest of theirs: what
        backs the verdict at the sample point; over the region it is :attr:`evidence`).
    seconds : float
    """

    a: np.ndarray
    b: np.ndarray
    members: dict
    labels: dict
    regions: list = field(default_factory=list)
    seconds: float = 0.0

    @property
    def evidence(self) -> Evidence:
        """``"numerical"``: each region's verdict is proved at its sample point, but the
        regions are cut by float traces seeded by scans (module docstring)."""
        return NUMERICAL

    def stable(self, branch: str) -> np.ndarray:
        """Bool grid ``(len(b), len(a))``: the branch exists there and its region is stable."""
        out = np.zeros_like(self.members[branch])
        for r in self.regions:
            if r["branch"] == branch and r["verdict"] == "stable":
                out |= self.labels[branch] == r["id"]
        return out

    def verdict_at(self, branch: str, point: Any) -> str | None:
        """The verdict of the region holding the grid point nearest ``point`` (None where
        the branch is absent)."""
        i = int(np.argmin(np.abs(self.a - point[0])))
        j = int(np.argmin(np.abs(self.b - point[1])))
        lab = int(self.labels[branch][j, i])
        for r in self.regions:
            if r["branch"] == branch and r["id"] == lab:
                return str(r["verdict"])
        return None

    def to_dict(self) -> dict:
        """JSON-ready: the grid's shape and the regions (without the grids)."""
        return {"shape": [len(self.a), len(self.b)],
                "regions": [{k: (v if k != "stability" else [s.to_dict() for s in v])
                             for k, v in r.items()} for r in self.regions],
                "stable_fraction": {br: float(self.stable(br).sum()
                                              / max(1, int(self.members[br].sum())))
                                    for br in ("+", "-")},
                "seconds": self.seconds, "evidence": self.evidence}


def _segment_hits(polylines: list, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """For segments ``p0[e] p1[e]``, whether any polyline crosses them (bool array)."""
    hit = np.zeros(len(p0), dtype=bool)
    r = p1 - p0
    for P in polylines:
        if len(P) < 2:
            continue
        for c0 in range(0, len(P) - 1, 256):
            a, b = P[c0:c0 + 257][:-1], P[c0:c0 + 257][1:]
            s = b - a
            den = r[:, None, 0] * s[None, :, 1] - r[:, None, 1] * s[None, :, 0]
            qp = a[None, :, :] - p0[:, None, :]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (qp[..., 0] * s[None, :, 1] - qp[..., 1] * s[None, :, 0]) / den
                u = (qp[..., 0] * r[:, None, 1] - qp[..., 1] * r[:, None, 0]) / den
            hit |= ((den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)).any(axis=1)
    return hit


def _distance(polylines: list, pts: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest polyline vertex or segment."""
    d = np.full(len(pts), np.inf)
    for P in polylines:
        if len(P) < 2:
            continue
        a, b = P[:-1], P[1:]
        s = b - a
        L2 = np.maximum(np.einsum("ij,ij->i", s, s), 1e-300)
        for c0 in range(0, len(pts), 512):
            q = pts[c0:c0 + 512]
            t = np.clip(np.einsum("pij,ij->pi", q[:, None, :] - a[None], s) / L2, 0, 1)
            dist = np.linalg.norm(a[None] + t[..., None] * s[None] - q[:, None, :], axis=2)
            d[c0:c0 + 512] = np.minimum(d[c0:c0 + 512], dist.min(axis=1))
    return d


def _components(member: np.ndarray, right: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Connected components of the grid's ``member`` points (4-neighbours, an edge blocked where
    a curve crosses it): labels, -1 outside."""
    nb, na = member.shape
    parent = np.arange(nb * na)

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for j in range(nb):
        for i in range(na):
            if not member[j, i]:
                continue
            k = j * na + i
            if i + 1 < na and member[j, i + 1] and not right[j, i]:
                parent[find(k)] = find(k + 1)
            if j + 1 < nb and member[j + 1, i] and not up[j, i]:
                parent[find(k)] = find(k + na)
    lab = -np.ones((nb, na), dtype=int)
    ids: dict[int, int] = {}
    for j in range(nb):
        for i in range(na):
            if member[j, i]:
                lab[j, i] = ids.setdefault(find(j * na + i), len(ids))
    return lab


def stable_regions(section: CrossSection, shape: Any = (60, 60), *, seed: int = 0,
                   min_size: int = 2, progress: Any = None) -> StableRegions:
    """Classify the regions of each branch between its stability curves (module docstring):
    one IK search and one proved stability verdict per region.

    The grid's cells are cut by the branch's stability curves only (4-neighbours, an edge
    blocked where such a curve crosses it); a region is a cell's part where the branch
    exists within the limits. The sample is the region's grid point farthest from every
    curve of the branch.

    Parameters
    ----------
    section : CrossSection
        With its stability curves (:func:`trace_stability_curves`).
    shape : (int, int)
        Grid points along the two coordinates.
    seed : int
        Of the IK searches.
    min_size : int
        Regions of fewer grid points (slivers along a curve) get no search: ``"undecided"``.
    progress : callable, optional
        ``progress(text)``.

    Returns
    -------
    StableRegions
    """
    t0 = time.perf_counter()
    say = progress or (lambda text: None)
    box = section.box
    a = np.linspace(box[0], box[1], int(shape[0]))
    b = np.linspace(box[2], box[3], int(shape[1]))
    A, B = np.meshgrid(a, b)
    pts = np.column_stack([A.ravel(), B.ravel()])
    members = {k: v.reshape(A.shape) for k, v in section.membership(pts).items()}
    labels, regions = {}, []
    limit = math.inf if section.max_length is None else section.max_length
    cache: dict[tuple, list] = {}
    everywhere = np.ones(A.shape, dtype=bool)
    for br in ("+", "-"):
        # the cells of the box between the branch's stability curves; a region is a cell's
        # part where the branch exists (the verdict changes only across det K = 0)
        walls = [section.curves[p["curve"]].points[p["start"]:p["stop"] + 1]
                 for p in section.pieces
                 if section.curves[p["curve"]].kind == "stability" and p["branch"] == br]
        right = _segment_hits(walls, np.column_stack([A[:, :-1].ravel(), B[:, :-1].ravel()]),
                              np.column_stack([A[:, 1:].ravel(), B[:, 1:].ravel()]))
        up = _segment_hits(walls, np.column_stack([A[:-1].ravel(), B[:-1].ravel()]),
                           np.column_stack([A[1:].ravel(), B[1:].ravel()]))
        right = np.pad(right.reshape(len(b), len(a) - 1), ((0, 0), (0, 1)))
        up = np.pad(up.reshape(len(b) - 1, len(a)), ((0, 1), (0, 0)))
        cells = _components(everywhere, right, up)
        ids = sorted(set(cells[members[br]].tolist()))
        lab = np.where(members[br], np.searchsorted(ids, cells), -1) if ids else \
            -np.ones(A.shape, dtype=int)
        labels[br] = lab
        # the sample: the region's point farthest from every curve of the branch
        near = walls + section.polylines(br)
        dist = _distance(near, pts).reshape(A.shape) if near else np.ones(A.shape)
        for rid in range(len(ids)):
            mask = lab == rid
            size = int(mask.sum())
            j, i = np.unravel_index(np.argmax(np.where(mask, dist, -1.0)), mask.shape)
            sample = (float(a[i]), float(b[j]))
            reg: dict[str, Any] = {"branch": br, "id": rid, "size": size, "sample": sample,
                                   "verdict": "undecided", "indices": [], "stability": [],
                                   "sample_evidence": NUMERICAL}
            regions.append(reg)
            if size < min_size:
                continue
            say(f"branch {br}, region {rid}: IK search at ({sample[0]:.4f}, {sample[1]:.4f})")
            if sample not in cache:
                cache[sample] = ik_stability(section.robot, section.plane, sample, limit,
                                             seed=seed)
            verdicts: list[Stability] = [e["stability"] for e in cache[sample]
                                         if e["branch"] == br]
            reg["stability"] = verdicts
            reg["indices"] = [v.index for v in verdicts]
            if not verdicts:
                reg["verdict"] = "no solution"
            elif any(v.stable is None for v in verdicts):
                reg["verdict"] = "undecided"
            elif all(v.stable for v in verdicts):
                reg["verdict"] = "stable"
            elif not any(v.stable for v in verdicts):
                reg["verdict"] = "unstable"
            else:
                reg["verdict"] = "mixed"
            if verdicts:
                reg["sample_evidence"] = weakest(*(v.evidence for v in verdicts))
    return StableRegions(a, b, members, labels, regions, time.perf_counter() - t0)


def stable_cross_section(robot: Robot, plane: Plane | str, box: Any,
                         max_length: float | None = None, *, scan: int = 2,
                         stability_scan: int = 1, grid: Any = (60, 60), seed: int = 0,
                         max_stability_curves: int = 10, progress: Any = None,
                         **kwargs: Any) -> CrossSection:
    """A cross-section with its stable workspace: :func:`sagedu.analyses.cross_section`,
    then :func:`trace_stability_curves` and :func:`stable_regions` (``section.stability``).

    Parameters
    ----------
    robot, plane, box, max_length, scan, seed, progress
        As :func:`sagedu.analyses.cross_section`.
    stability_scan : int
        Scan lines of :func:`stability_seeds`.
    grid : (int, int)
        Of :func:`stable_regions`.
    max_stability_curves : int
    **kwargs
        More options of :func:`sagedu.analyses.cross_section`.

    Returns
    -------
    CrossSection
        ``curves`` with the stability curves, ``stability`` the :class:`StableRegions`,
        ``stability_seconds`` the time of both.

    Raises
    ------
    sagedu.errors.Interrupted
        Ctrl-C: ``partial`` is the section with the curves traced so far (``stability``
        None if the regions were not classified yet).

    Examples
    --------
    Fig. 4 (right), some tens of seconds (:func:`sagedu.paper.figures.figures`):

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE, MARIONET_SECTION_BOX
    >>> sec = stable_cross_section(robots.marionet_crane(), "z=2", MARIONET_SECTION_BOX,
    ...                            reference=MARIONET_POSE[:2], scan=1)  # doctest: +SKIP
    >>> sec.stability.verdict_at("+", MARIONET_POSE[:2])  # doctest: +SKIP
    'stable'
    """
    section = cross_section(robot, plane, box, max_length, scan=scan, seed=seed,
                            progress=progress, **kwargs)
    t0 = time.perf_counter()
    try:
        trace_stability_curves(section, scan=stability_scan, seed=seed,
                               max_curves=max_stability_curves, progress=progress)
        section.stability = stable_regions(section, grid, seed=seed, progress=progress)
    except KeyboardInterrupt as exc:
        section.partial = True
        section.stability_seconds = time.perf_counter() - t0
        raise Interrupted(section, "stable workspace") from exc
    section.stability_seconds = time.perf_counter() - t0
    return section

"""Paths between IK solutions at one pose (the paper's conclusion, "motion planning"): whether
two solutions can be joined by a path of IK solutions that keeps ``J_IK`` regular, every
``Fx > 0`` and the lengths within their limits.

Opposite signs of ``det J_IK``, proved in ball arithmetic on the two certified boxes
(:func:`det_J_IK_sign`), prove that no path exists (the intermediate value theorem:
``"proved"``). With equal signs, :func:`search_path` looks for a path over a grid of poses, and
:func:`around_cusp` around the cusps of the fold curves (:func:`sagedu.analyses.fold_cusps`); a
path found is a chain of points each certified again, with the sign proved on its box, and by
default it is then followed leg by leg in proved tubes (:func:`sagedu.analyses.follow_path_tubes`,
module :mod:`sagedu.analyses._path_tubes`: the Krawczyk test passing on a tube proves ``J_IK``
nonsingular on its box, so ``det J_IK`` keeps its sign along the tube, and ``Fx > 0``,
``L0 <= max_length`` are proved on the tube's box enclosure): a *certified regular path*
(``"proved"``). With ``certified=False`` (``sagedu path --fast``) the points are joined by the
float continuation only, checked in float (``"numerical"`` between the points). No path found
is a search within a stated region (``"searched"``), never a proof.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.analyses._cross_sections import cross_section
from sagedu.analyses._cusps import CUSP_CHORD, fold_cusps
from sagedu.analyses._path_tubes import follow_path_tubes
from sagedu.continuation._continuation import walk
from sagedu.errors import Interrupted, InvalidInputError, SageduError
from sagedu.evidence import NUMERICAL, PROVED, SEARCHED, Evidence
from sagedu.model._robot import Robot
from sagedu.solvers._certify import certify
from sagedu.solvers._newton import newton
from sagedu.systems._augmented import Plane
from sagedu.systems._protocol import scaled_jacobian
from sagedu.systems._system import System

__all__ = ["PathAnswer", "det_J_IK_sign", "scaled_conditioning", "certify_path",
           "path_extremes", "search_path", "around_cusp", "ik_path"]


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
    followed : dict or None
        How the path found was followed (None when there is none): ``evidence``
        (``"proved"``: in proved tubes, a certified regular path,
        :func:`sagedu.analyses.follow_path_tubes`; ``"numerical"``: the float walk,
        ``certified=False``), ``tubes``, ``seconds``, ``legs``, ``failures``.
    evidence : str
        ``"proved"`` for ``exists=False`` (opposite signs proved) and for a path found and
        followed in proved tubes; ``"numerical"`` for a path found by the float walk only
        (``certified=False``, or the tubes failed; each certified point with its sign proved
        is ``"proved"``, its ``evidence`` key) or when the signs could not be proved;
        ``"searched"`` for no path within the searched region.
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
    evidence: Evidence = NUMERICAL
    followed: dict | None = None

    def to_dict(self) -> dict:
        """JSON-ready (the CLI's ``--json``)."""
        return {"exists": self.exists, "reason": self.reason,
                "solutions": [s.to_dict() for s in self.solutions],
                "det_J_IK": self.det_J_IK, "signs": self.signs, "path": self.path,
                "closest_approach": self.closest_approach, "region": self.region,
                "interrupted": self.interrupted, "extremes": self.extremes,
                "followed": self.followed, "evidence": self.evidence}


def det_J_IK_sign(solution: Any) -> tuple[int, str]:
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


def scaled_conditioning(system: System, u: Any) -> float:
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


def _edge(system: System, u, names, P, Q, sign: int, max_length: float, h_min: float,
          axis: bool = False):
    """Float continuation of the IK solution ``u`` at pose ``P`` to pose ``Q`` (the plane's two
    coordinates ``names``), each step a warm-started Newton refused if it changes the sign of
    ``det J_IK``, makes some ``Fx <= 0`` or ``L0 > max_length``, or moves any unknown by more
    than a tenth of its scale (a jump to another branch). The steps reached, or None. With
    ``axis``, a segment that moves several coordinates goes one coordinate at a time (legs
    that :func:`sagedu.analyses.follow_path_tubes` follows in tubes), the corners exact."""
    P, Q = np.asarray(P, dtype=float), np.asarray(Q, dtype=float)
    if axis and np.count_nonzero(P != Q) > 1:
        out: list = []
        A, x = P, u
        for k in np.flatnonzero(P != Q):
            B = A.copy()
            B[k] = Q[k]
            leg = _edge(system, x, names, A, B, sign, max_length, h_min)
            if leg is None:
                return None
            leg[-1] = (B, leg[-1][1])
            out += leg
            A, x = B, leg[-1][1]
        return out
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


def certify_path(system: System, plane: str | None, steps: Any) -> list[dict]:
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
        ``conditioning`` (:func:`scaled_conditioning`), ``det_J_IK`` (the determinant of
        the same scaled ``J_IK``, float64) and ``evidence`` (``"proved"`` where the point is
        certified and its sign proved, else ``"numerical"``).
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
                    "det_J_IK": float(np.linalg.det(scaled_jacobian(s, x))),
                    "evidence": PROVED if cert.certified and sign != 0 else NUMERICAL})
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


def search_path(system: System, start: Any, goals: Any, max_length: float, *,
                plane: str | None = "z",
                spacing: float = 0.1, radius: int = 10, h_min: float = 1e-3,
                progress: Any = None) -> tuple:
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


def around_cusp(system: System, start: Any, goals: Any, cusp: dict, max_length: float, *,
                plane: str = "z", shrink: Any = (0.4, 0.25, 0.0), vertices: int = 32,
                h_min: float = 1e-6, axis: bool = False) -> tuple:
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
        From :func:`sagedu.analyses.fold_cusps` (its ``point``, in the plane's two coordinates).
    max_length : float
    plane : str
        The fixed coordinate.
    shrink, vertices, h_min
        The loops tried, their polygons, and the smallest continuation step (fraction of a
        side).
    axis : bool
        Each side as two legs, one coordinate at a time (the polygon's vertices joined by
        axis-parallel moves), so that :func:`sagedu.analyses.follow_path_tubes` can follow
        the path in tubes.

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
                steps = _edge(system, x, names, P, Q, sign, max_length, h_min, axis)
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


def ik_path(robot: Robot, pose: Any, i: int, j: int, max_length: float | None = None, *,
            seed: int = 0, plane: str | None = "z", spacing: float = 0.1, radius: int = 10,
            cusps: bool = True, certified: bool = True, progress: Any = None) -> PathAnswer:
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
    minimum over the points). By default (``certified``) the search moves one coordinate at a
    time (the grid's edges; each side of a cusp loop as two legs) and the path is then
    followed in proved tubes (:func:`sagedu.analyses.follow_path_tubes`): a certified regular
    path, ``"proved"``. With ``certified=False`` the sign between consecutive points is checked
    in float only: a certified chain of regular points (``"proved"`` at each), not a proof
    about the segments (``"numerical"``).

    When the grid does not join them (in a plane), the fold curves of the grid's box are
    traced (:func:`sagedu.analyses.cross_section`, chord :data:`sagedu.analyses.CUSP_CHORD`)
    and their cusps located on a fine trace nearby (:func:`sagedu.analyses.fold_cusps`); around
    a cusp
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
    certified : bool
        Follow the path found in proved tubes (default; :func:`follow_path_tubes`: a
        certified regular path, ``followed["evidence"] == "proved"``); False: the float walk
        only (``sagedu path --fast``).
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
    from sagedu.analyses._ik_search import ik_solutions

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
        return PathAnswer(False, reason, pair, texts, signs, evidence=PROVED)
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
                                       progress, axis=certified)
        where += (f"; then loops around the {len(loop['cusps'])} cusp(s) of the fold curves "
                  "traced in that box")
    if hit is None:
        what = "interrupted" if region["interrupted"] else "no path within the searched region"
        reason = (f"{what}: det J_IK has the same sign at both solutions, so it is no "
                  f"obstruction, but the search from solution {i} over a {where} did not "
                  f"reach solution {j}; this is not a proof that no path exists (evidence: "
                  "searched)")
        ans = PathAnswer(None, reason, pair, texts, signs, region=region,
                         interrupted=region["interrupted"], evidence=SEARCHED)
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
    if certified:
        if progress is not None:
            progress(f"following the path of {len(steps)} points in proved tubes")
        tubes = follow_path_tubes(system, _free_coords(plane), steps, limit,
                                  ends=(pair[0].certificate, pair[1].certificate))
        followed = tubes.to_dict()
    else:
        followed = {"evidence": NUMERICAL, "tubes": 0,
                    "seconds": float(region.get("seconds", 0.0)), "legs": 0, "failures": []}
    regular = ok and followed["evidence"] == PROVED
    if loop is not None:
        lp = loop["found"]
        where = (f"loop of poses round the cusp of the fold curve at ({lp['cusp'][0]:.6f}, "
                 f"{lp['cusp'][1]:.6f}) in the plane {region['plane']} (circle of radius "
                 f"{lp['radius']:.3g} m through the pose, {lp['sides']} sides"
                 + (" each as two axis-parallel legs" if certified else "")
                 + f"; the grid, spacing {spacing:g} m, did not join them)")
    nodes = "loop vertices" if loop is not None else "grid nodes"
    if regular:
        between = (f"followed in {followed['tubes']} proved tubes over {followed['legs']} legs "
                   "(parametric Krawczyk, linked): a certified regular path, det J_IK of one "
                   "sign, every Fx > 0 and every L0 within the limit proved on every tube; "
                   "evidence: proved")
    elif certified:
        why = "; ".join(followed["failures"][:2])
        between = (f"not followed in proved tubes ({why}); evidence: "
                   + ("proved at each certified point, numerical for the float walk between "
                      "them" if ok else "numerical"))
    else:
        between = ("evidence: " + ("proved at each certified point, numerical for the float "
                                   "walk between them (no certified tube; --fast)" if ok
                                   else "numerical"))
    reason = (f"path found: {len(path)} points ({sum(p['node'] for p in path)} {nodes}) "
              f"from solution {i} to solution {j} on a {where}; "
              + ("every point certified with det J_IK of sign "
                 f"{'+' if signs[0] > 0 else '-'} proved on its box" if ok else
                 "not every point could be certified or its sign proved")
              + f"; closest approach to a singularity (sigma_min/sigma_max of the scaled "
              f"J_IK) {closest:.3e}, smallest |det J_IK| (scaled) "
              f"{extremes['min_abs_det_J_IK']:.3e}, smallest Fx {extremes['min_Fx']:.4g} N, "
              f"largest L0 {extremes['max_L0']:.6g} m; " + between)
    return PathAnswer(True if ok else None, reason, pair, texts, signs, path, closest,
                      region, extremes=extremes, evidence=PROVED if regular else NUMERICAL,
                      followed=followed)


def _cusp_loops(robot: Robot, system: System, start, goals, limit: float, plane: str,
                region: dict, progress, axis: bool = False) -> tuple:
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
            hit, steps, info = around_cusp(system, start, goals, cu, limit, plane=plane,
                                           axis=axis)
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


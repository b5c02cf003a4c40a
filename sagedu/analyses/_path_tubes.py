"""A path of IK solutions followed in proved tubes: a *certified regular path*
(:func:`sagedu.analyses.ik_path`, the paper's conclusion, "motion planning").

A path found by :func:`sagedu.analyses.search_path` or :func:`sagedu.analyses.around_cusp`
(with ``certified=True``) is a polyline of poses whose every segment moves one pose coordinate
(a *leg*: the grid's edges, and the loops' sides as two legs each). Along a leg the moving
coordinate is the parameter of :func:`sagedu.continuation.follow_tubes` (parametric Krawczyk
tubes, compiled interval kernels :class:`sagedu.compiled.BoxEvaluator`), which proves each
tube: for every value ``p`` of the coordinate over the tube's step, the box
``X(p) = center_at(p) + S [-r, r]`` holds exactly one root of the augmented IK system (the
unknowns ``L0, Fx, Fz`` and the angles ``alpha``, eq. 2-4), and consecutive tubes hold the same
root (linked tubes).

**Theorem (a passing Krawczyk test proves ``J_IK`` regular on the tube).** Let
``Z = I - M F_u(X, P) S`` be the interval matrix of the test, ``K`` its operator. The test
passes when ``|K| < r`` componentwise, and ``|K| >= |Z| r`` (the radius of ``K`` contains
``|Z| r``), so ``|Z| r < r``: the weighted row-sum norm of every matrix ``Z_0`` in ``Z`` is
below 1, and ``I - Z_0 = M F_u(u, p) S`` is nonsingular for every ``(u, p)`` of the tube's
box. In the augmented Jacobian ``F_u`` the rows ``E_alpha`` (eq. 3) do not involve
``L0, Fx, Fz``, so after a permutation ``F_u`` is block triangular,
``det F_u = +- det(dE_alpha / dalpha) det J_IK``, and ``det J_IK != 0`` on the whole box. Along
the tube the root is a continuous curve inside the box, so ``det J_IK`` has one sign on it (the
intermediate value theorem). Linked tubes and linked legs (below) make the path one connected
curve of roots, so the sign is that of the two ends, which :func:`det_J_IK_sign` proves.

**Limits.** Every ``Fx_i > 0`` and ``L0_i <= max_length`` are checked on the tube's box
enclosure over its whole step, ``center + dp t + dp^2 kappa / 2 + S [-r, r]`` for ``dp`` in the
step (:class:`sagedu.continuation.Tube`), in ball arithmetic (python-flint), outward.

**Linked legs.** At each corner of the polyline (and at the two ends) the root is certified
(:func:`sagedu.solvers.certify`: a Kantorovich ball, the cable angles of the pose in ball
arithmetic); the ball must lie inside the last tube of the leg that ends there and inside the
first tube of the leg that starts there, where each tube's root is unique: the two legs hold
the same root. At the ends these are the certified boxes of the two IK solutions.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.continuation._tubes import Tube, follow_tubes
from sagedu.errors import SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence
from sagedu.systems._system import System

__all__ = ["PathTubes", "RootLink", "path_legs", "root_enclosure", "tube_hull", "inside_tube",
           "follow_path_tubes", "check_path_tubes"]

_BITS = 256  # exact for the float centre curve's products and sums
_DPS = 30  # digits of the certified roots at the path's corners and ends


@dataclass
class PathTubes:
    """A path of IK solutions followed in proved tubes (module docstring).

    Attributes
    ----------
    legs : list of dict
        Per leg: ``coordinate`` (the pose coordinate moved), ``start``, ``end`` (its values),
        ``point`` (the pose's moving coordinates at the leg's start), ``tubes`` (list of
        :class:`sagedu.continuation.Tube`), ``names`` (the augmented unknowns of the tubes,
        without the parameter), ``links`` (the root enclosures at the leg's two ends,
        :func:`root_enclosure`), ``stopped``.
    failures : list of str
        What could not be proved (empty: the path is a certified regular path).
    max_length : float
    seconds : float
    """

    legs: list = field(default_factory=list)
    failures: list = field(default_factory=list)
    max_length: float = math.inf
    seconds: float = 0.0

    @property
    def n_tubes(self) -> int:
        """The tubes of all the legs."""
        return sum(len(leg["tubes"]) for leg in self.legs)

    @property
    def evidence(self) -> Evidence:
        """``"proved"`` when every leg is followed in proved tubes, linked, and within the
        limits; else ``"numerical"``."""
        return PROVED if self.legs and not self.failures else NUMERICAL

    def to_dict(self) -> dict:
        """The JSON's ``"followed"``: evidence, tubes, seconds, legs, failures."""
        return {"evidence": self.evidence, "tubes": self.n_tubes, "seconds": self.seconds,
                "legs": len(self.legs), "failures": list(self.failures)}


def path_legs(points: Any) -> list[tuple[int, int, int]]:
    """Split a polyline into legs along one coordinate each.

    Parameters
    ----------
    points : list of arrays
        The path's poses (the moving coordinates), in order.

    Returns
    -------
    list of (int, int, int)
        ``(first, last, k)``: from point ``first`` to point ``last`` only coordinate ``k``
        changes, monotonically; ``k = -1`` for a segment that moves several (not a leg).

    Examples
    --------
    >>> path_legs([[0, 0], [0.5, 0], [1, 0], [1, 1], [0.5, 2]])
    [(0, 2, 0), (2, 3, 1), (3, 4, -1)]
    """
    legs: list[tuple[int, int, int]] = []
    for a in range(len(points) - 1):
        P, Q = np.asarray(points[a], dtype=float), np.asarray(points[a + 1], dtype=float)
        moved = np.flatnonzero(P != Q)
        if len(moved) == 0:
            continue
        k = int(moved[0]) if len(moved) == 1 else -1
        sign = 0 if k < 0 else int(np.sign(Q[k] - P[k]))
        if legs and k >= 0 and legs[-1][2] == k and legs[-1][1] == a:
            P0 = np.asarray(points[legs[-1][0]], dtype=float)
            if int(np.sign(P[k] - P0[k])) == sign:
                legs[-1] = (legs[-1][0], a + 1, k)
                continue
        legs.append((a, a + 1, k))
    return legs


@dataclass(frozen=True)
class RootLink:
    """The certified root of the square IK system at a corner of a path, in the augmented
    unknowns of the tubes (:func:`root_enclosure`).

    Attributes
    ----------
    balls : list
        python-flint balls: the Kantorovich existence box for ``L0, Fx, Fz``, the exact cable
        angles of the pose (eq. 3) for ``alpha``.
    unique : list
        The Kantorovich uniqueness box (``center +- uniqueness_radius * scale``) for
        ``L0, Fx, Fz`` (the only root of the IK there), None for the angles.
    certificate : Certificate
        The Kantorovich certificate (:func:`sagedu.solvers.certify`, 40 digits).
    """

    balls: list
    unique: list
    certificate: Any = None


def root_enclosure(system: System, u: Any, names: list[str]) -> RootLink | None:
    """The certified root of the square IK ``system`` near ``u`` (polished by Newton to 30
    digits first, certified at 40), in the augmented unknowns ``names`` (:class:`RootLink`);
    None if it is not certified."""
    import flint

    from sagedu.model._kinematics import cable_angles
    from sagedu.numbers._backend import get_backend
    from sagedu.solvers._certify import arb_precision, certify
    from sagedu.solvers._newton import newton

    u = np.asarray(u, dtype=float)
    try:
        # polished to 30 digits: the existence box is then far inside the tubes' boxes
        r = newton(system, u, dps=_DPS, check_start=False)
        cert = certify(system, r.u if r.converged else u, dps=_DPS + 10)
    except SageduError:
        return None
    if not cert.certified:
        return None
    ARB = get_backend("arb")
    own = {nm: k for k, nm in enumerate(system.names)}
    balls: list = []
    unique: list = []
    with arb_precision(128):
        angles = None
        re, ru = flint.arb(cert.existence_radius), flint.arb(cert.uniqueness_radius)
        for nm in names:
            if nm in own:
                j = own[nm]
                c, sc = ARB.number(cert.center[j]), flint.arb(float(cert.scale[j]))
                balls.append(flint.arb(c, (re * sc).upper()))
                unique.append((c, (ru * sc).lower()))
            elif nm.startswith("alpha_"):
                if angles is None:
                    angles = cable_angles(system.robot, system.fixed_coordinates(ARB), ARB)
                balls.append(angles[int(nm.split("_")[1]) - 1])
                unique.append(None)
            else:
                return None
    return RootLink(balls, unique, cert)


def _radii(tube: Tube) -> np.ndarray:
    return tube.radii if tube.radii is not None else np.full(len(tube.center), tube.radius)


def _centre(tube: Tube, dp: Any) -> list:
    """The centre curve ``c + dp t + dp^2 kappa / 2`` for a ball ``dp`` (arb, exact for a
    point ``dp`` at :data:`_BITS` bits)."""
    import flint

    kap = tube.curvature if tube.curvature is not None else np.zeros(len(tube.center))
    return [flint.arb(float(c)) + dp * flint.arb(float(t)) + dp * dp * flint.arb(float(k)) / 2
            for c, t, k in zip(tube.center, tube.tangent, kap, strict=True)]


def inside_tube(tube: Tube, p: float, link: RootLink) -> bool:
    """Whether the certified root ``link`` is the tube's root at ``p`` (ball arithmetic): its
    existence box lies in the interior of the tube's box at ``p`` (where the tube's root is
    unique), or the cable angles do and the tube's box lies inside the Kantorovich
    uniqueness box (where the IK's root is unique; the angles inside the tube's box are then
    the pose's, the only root of ``E_alpha`` there since the tube proves ``dE_alpha/dalpha``
    nonsingular on it)."""
    import flint

    if not (tube.p_lo <= p <= tube.p_hi):
        return False
    with flint.ctx.workprec(_BITS):
        pm = 0.5 * (tube.p_lo + tube.p_hi)
        c = _centre(tube, flint.arb(p) - flint.arb(pm))
        half = [flint.arb(float(r)) * flint.arb(float(s))
                for r, s in zip(_radii(tube), tube.scale, strict=True)]
        inner = [bool(abs(b - cj) < h) for b, cj, h in zip(link.balls, c, half, strict=True)]
        if all(inner):
            return True
        w = flint.arb(float(tube.width))
        for ok, un, cj, s in zip(inner, link.unique, c, tube.scale, strict=True):
            if un is None:
                if not ok:
                    return False
            elif not bool(abs(cj - un[0]) + w * flint.arb(float(s)) < un[1]):
                return False
    return True


def tube_hull(tube: Tube) -> tuple[np.ndarray, np.ndarray]:
    """Float64 ends (outward) that contain the tube's box over its whole step: the roots for
    every ``p`` in ``[p_lo, p_hi]``.

    Parameters
    ----------
    tube : Tube

    Returns
    -------
    (lo, hi) : arrays
        One per augmented unknown (without the parameter).
    """
    import flint

    from sagedu.compiled._interval import arb_interval

    with flint.ctx.workprec(_BITS):
        pm = flint.arb(0.5 * (tube.p_lo + tube.p_hi))
        lo_, hi_ = flint.arb(tube.p_lo) - pm, flint.arb(tube.p_hi) - pm
        dp = (lo_ + hi_) / 2 + flint.arb(0, 1) * (hi_ - lo_) / 2
        c = _centre(tube, dp)
        ends = [arb_interval(cj + flint.arb(0, 1) * flint.arb(float(r)) * flint.arb(float(s)))
                for cj, r, s in zip(c, _radii(tube), tube.scale, strict=True)]
    e = np.array(ends)
    return e[:, 0], e[:, 1]


def _limits(tube: Tube, names: list[str], max_length: float) -> str | None:
    """Why the tube's hull breaks ``Fx > 0`` or ``L0 <= max_length`` (None: it does not)."""
    lo, hi = tube_hull(tube)
    for k, nm in enumerate(names):
        if nm.startswith("Fx_") and not lo[k] > 0:
            return f"{nm} not proved > 0 on [{tube.p_lo!r}, {tube.p_hi!r}]"
        if nm.startswith("L0_") and not hi[k] <= max_length:
            return f"{nm} not proved <= {max_length:g} on [{tube.p_lo!r}, {tube.p_hi!r}]"
    return None


def follow_path_tubes(system: System, coords: tuple, steps: Any, max_length: float, *,
                      ends: Any = None, kernels: str = "auto") -> PathTubes:
    """Follow a path of IK solutions in proved tubes, leg by leg (module docstring).

    Parameters
    ----------
    system : System
        The square IK system at the path's first pose (the others differ by ``coords``).
    coords : tuple of str
        The pose coordinates that move (``("x", "y")`` in the plane ``z`` fixed).
    steps : list
        ``(point, state, is_node)`` triples (:func:`sagedu.analyses.search_path`): the point
        in ``coords``, a float IK solution there.
    max_length : float
        The length limit (``math.inf``: none).
    ends : (Certificate, Certificate), optional
        The certificates of the two IK solutions the path joins: the roots certified at the
        path's two ends must be theirs (:meth:`sagedu.solvers.Certificate.same_root`).
    kernels : str
        Of :func:`sagedu.continuation.follow_tubes`.

    Returns
    -------
    PathTubes
        ``evidence`` ``"proved"`` when every leg is one chain of proved, linked tubes within
        the limits (a certified regular path), else ``"numerical"`` with ``failures``.

    Examples
    --------
    A leg of 1 mm in x of MARIONET-CRANE's solution 1 at the pose of section III.A.2:

    >>> import numpy as np
    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> P = np.array([1.196, 11.83]); Q = P - [0.001, 0.0]
    >>> ft = follow_path_tubes(ik, ("x", "y"), [(P, u, True), (Q, None, True)], 25.0)
    >>> ft.evidence, len(ft.legs), ft.n_tubes >= 1
    ('proved', 1, True)
    """
    t0 = time.perf_counter()
    out = PathTubes(max_length=max_length)
    points = [np.asarray(s[0], dtype=float) for s in steps]

    def at(pt):
        return system.with_values(**{c: float(v) for c, v in zip(coords, pt, strict=True)})

    x = np.asarray(steps[0][1], dtype=float)
    legs = path_legs(points)
    for first, last, k in legs:
        if k < 0:
            out.failures.append(f"the segment from point {first} moves several coordinates "
                                "(not a leg)")
            break
        P, Q = points[first], points[last]
        c = coords[k]
        s = at(P)
        length = abs(Q[k] - P[k])
        try:
            br = follow_tubes(s, x, c, 1 if Q[k] > P[k] else -1, step=length / 4,
                              max_step=length, min_step=length * 1e-12, stop_at=float(Q[k]),
                              kernels=kernels)
        except SageduError as e:
            out.failures.append(f"leg {len(out.legs)} ({c} from {P[k]!r}): {e}")
            break
        aug = s.free(c)
        names = [nm for j, nm in enumerate(aug.names) if j != aug.index(c)]
        leg = {"coordinate": c, "start": float(P[k]), "end": float(Q[k]),
               "point": [float(v) for v in P], "coords": list(coords), "tubes": br.tubes,
               "names": names,
               "stopped": br.stopped, "links": [None, None]}
        leg["links"][0] = (out.legs[-1]["links"][1] if out.legs
                           else root_enclosure(s, x, names))
        out.legs.append(leg)
        if not br.tubes or br.reached != float(Q[k]):
            out.failures.append(f"leg {len(out.legs) - 1} ({c} from {P[k]!r} to {Q[k]!r}): "
                                f"{br.stopped} at {c} = {br.reached!r}")
            break
        # the float solution at the leg's end (the next leg starts there); at the path's
        # end the state given (the goal), whose certified root must be the tubes' own
        x = _end_state(s, c, float(Q[k]), br.tubes[-1], names)
        given = steps[last][1] if last == len(points) - 1 else None
        leg["links"][1] = root_enclosure(at(Q), x if given is None else np.asarray(
            given, dtype=float), names)
    out.failures += check_path_tubes(out) if not out.failures else []
    if ends is not None and out.legs and not out.failures:
        for which, given, ln in (("start", ends[0], out.legs[0]["links"][0]),
                                 ("end", ends[1], out.legs[-1]["links"][1])):
            mine = None if ln is None else ln.certificate
            if given is None or mine is None or not (given.same_root(mine)
                                                     or mine.same_root(given)):
                out.failures.append(f"the root at the path's {which} is not proved to be "
                                    "the given solution's")
    out.seconds = time.perf_counter() - t0
    return out


def _end_state(s: System, c: str, value: float, tube: Tube, names: list[str]) -> np.ndarray:
    """The float IK solution at ``c = value`` at the centre of the tube, polished by Newton."""
    from sagedu.solvers._newton import newton

    y = tube.center_at(value)
    pos = {nm: k for k, nm in enumerate(names)}
    guess = np.array([y[pos[nm]] for nm in s.names])
    e = s.with_values(**{c: value})
    try:
        r = newton(e, guess, check_start=False)
    except SageduError:
        return guess
    return np.asarray(r.u, dtype=float) if r.converged else guess


def check_path_tubes(path: PathTubes) -> list[str]:
    """Check a followed path from its stored tubes: every leg's tubes cover its coordinate's
    interval in order, the root enclosures at the leg's two ends lie inside its first and last
    tubes (linked legs), and every tube's hull keeps ``Fx > 0`` and ``L0 <= max_length``.

    Parameters
    ----------
    path : PathTubes

    Returns
    -------
    list of str
        What fails (empty: a certified regular path, given the tubes' Krawczyk tests).
    """
    bad: list[str] = []
    for n, leg in enumerate(path.legs):
        tubes, (a, b) = leg["tubes"], (leg["start"], leg["end"])
        if not tubes:
            bad.append(f"leg {n}: no tube")
            continue
        ordered = tubes if b > a else tubes[::-1]
        ends = [(t.p_lo, t.p_hi) for t in ordered]
        lo, hi = min(a, b), max(a, b)
        if ends[0][0] != lo or ends[-1][1] != hi or any(
                e[1] != f[0] for e, f in zip(ends[:-1], ends[1:], strict=True)):
            bad.append(f"leg {n}: the tubes do not cover [{lo!r}, {hi!r}] in order")
        for which, p, tube, ln in (("start", a, tubes[0], leg["links"][0]),
                                   ("end", b, tubes[-1], leg["links"][1])):
            if ln is None:
                bad.append(f"leg {n}: the root at its {which} is not certified")
            elif not inside_tube(tube, p, ln):
                bad.append(f"leg {n}: the certified root at its {which} is not the tube's")
        if n > 0:
            prev = path.legs[n - 1]
            corner = list(prev["point"])
            corner[prev["coords"].index(prev["coordinate"])] = prev["end"]
            if corner != leg["point"] or prev["links"][1] is not leg["links"][0]:
                bad.append(f"leg {n} does not start where leg {n - 1} ends")
        for tube in tubes:
            why = _limits(tube, leg["names"], path.max_length)
            if why is not None:
                bad.append(f"leg {n}: {why}")
                break
    return bad

"""FK fold curves in the plane of two rest lengths, and the search for combined singularities
along them (the paper's conclusion: are there singularities where both the IK and the FK are
singular, besides parallel-robot ones?).

With two lengths free (``L0^1`` and ``L0^2``, the others fixed at section IV's), the FK
Moore-Spence system (:class:`sagedu.analyses.MooreSpence`: ``F = 0``, ``F_u v = 0``,
``l . v = 1``, ``u = (X, Fx, Fz, alpha)`` the FK unknowns, ``F_u = J_FK`` of eq. 7) has one
unknown more than equations: each certified FK fold of section IV (:func:`sagedu.paper.
cogiro_fk_singularities`) is a point of a one-dimensional curve of FK folds in the plane
``(L0^1, L0^2)``. :func:`trace_fk_fold_curve` follows it, by :func:`sagedu.analyses.
trace_curve` on a :class:`sagedu.analyses.FoldCurve` (the same tracer as the IK fold curves
of a pose plane, with the two lengths as the plane's coordinates), within a box of lengths and
the model's validity (every ``L0``, ``Fx`` > 0; a step that would leave it is refused, and a
trace that stalls says where and why).

Along each curve the IK side is watched at every point (:func:`ik_monitor`), at the FK fold
state (its pose, ``L0``, ``Fx``, ``Fz``):

* ``sigma_J_IK``: ``sigma_min / sigma_max`` of the paper's ``J_IK`` (``(2n + 6) x 3n``, rows
  and columns scaled as :func:`sagedu.analyses.classify` scales them). An IK singularity in
  the paper's sense is ``rank J_IK < 2n + 6``. For ``n = 6`` the matrix is square and the sign
  of its determinant changes across such a point (MARIONET-CRANE's IK fold curves,
  :func:`sagedu.analyses.combined_singularities`, watch ``det J_FK`` the same way). For
  COGIRO (``n = 8``) it is ``22 x 24``: a rank drop is three conditions (codimension
  ``24 - 22 + 1``), so on a curve of a two-parameter family it does not happen generically,
  and no sign brackets it: the closest approach is this ratio's minimum along the curves
  (the whole-state count: a combined singularity of COGIRO is isolated only with four lengths
  free).
* ``det_J_IK``: the determinant (scaled) of the square IK that sagedu solves for ``n > 6``
  (:func:`sagedu.systems.ik_system` with the lengths of
  :func:`sagedu.analyses.default_fixed_lengths`' cables given: their columns left out). Its
  sign changes bracket the points where that square IK is singular too; each is located by
  Newton on :class:`sagedu.analyses.CombinedSystem` (the FK and the square-IK Moore-Spence
  blocks sharing the state: square), certified in ball arithmetic (Kantorovich,
  :func:`sagedu.solvers.certify`) and classified (:func:`sagedu.analyses.classify`, ranks
  proved in ball arithmetic), which says whether ``J_IK`` itself loses rank there.

:func:`combined_search` runs this over every certified fold of a section-IV study;
:func:`sagedu.paper.cogiro_combined_search` is the experiment (memoized on disk).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from sagedu.analyses._singularity import classify
from sagedu.analyses._workspace import (
    CombinedSystem,
    Curve,
    CurveEvent,
    FoldCurve,
    Pinned,
    solve_square,
    trace_curve,
)
from sagedu.errors import ConvergenceError, Interrupted, InvalidInputError, SageduError
from sagedu.model._robot import Robot
from sagedu.solvers._certify import certify
from sagedu.systems._constructors import fk_system
from sagedu.systems._protocol import scaled_jacobian
from sagedu.systems._system import System

__all__ = ["FK_CURVE_LENGTHS", "fk_length_system", "fk_full_system", "fk_fold_curve_at",
           "ik_monitor", "trace_fk_fold_curve", "locate_combined", "CombinedFKSearch",
           "combined_search"]

#: The two lengths freed by default (the paper's experiment moves ``L0^1``).
FK_CURVE_LENGTHS = ("L0_1", "L0_2")


def fk_length_system(robot: Robot, L0, params=FK_CURVE_LENGTHS) -> System:
    """The FK system (eq. 2-4, unknowns ``X, Fx, Fz, alpha``) with two lengths also unknown.

    Parameters
    ----------
    robot : Robot
    L0 : sequence of n numbers or decimal strings
        The lengths (those of ``params`` are only starting values).
    params : (str, str)
        The two free lengths.

    Returns
    -------
    System
        ``3n + 8`` unknowns (the lengths last), ``3n + 6`` equations.

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.paper import COGIRO_L0
    >>> s = fk_length_system(robots.cogiro(), COGIRO_L0)
    >>> s.names[-2:], s.n_unknowns, s.n_equations
    (['L0_1', 'L0_2'], 32, 30)
    """
    if len(params) != 2 or params[0] == params[1]:
        raise InvalidInputError(f"give two different lengths, not {params!r}")
    return fk_system(robot, list(L0)).free(params[0]).free(params[1])


def fk_full_system(robot: Robot, L0) -> System:
    """The FK system with every length also unknown: ``3n + 6`` equations, ``4n + 6``
    unknowns (pose, ``Fx``, ``Fz``, ``alpha``, then ``L0_1 ... L0_n``). Its Jacobian holds
    ``J_FK`` (every row; columns pose, ``Fx, Fz, alpha``) and ``J_IK`` (rows ``E_I, E_s``;
    columns ``L0, Fx, Fz``), as :func:`sagedu.analyses.full_system` does for ``n = 6``.

    Parameters
    ----------
    robot : Robot
    L0 : sequence of n numbers or decimal strings

    Returns
    -------
    System

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.paper import COGIRO_L0
    >>> S = fk_full_system(robots.cogiro(), COGIRO_L0)
    >>> S.n_unknowns, S.n_equations, S.names[30]
    (38, 30, 'L0_1')
    """
    sys = fk_system(robot, list(L0))
    for i in range(robot.n):
        sys = sys.free(f"L0_{i + 1}")
    return sys


def ik_monitor(full: System, u, given=()) -> dict:
    """The IK side of a state (module docstring), float64.

    Parameters
    ----------
    full : System
        :func:`fk_full_system`: pose, lengths, forces and angles all unknown, so that one
        state gives both the FK and the IK Jacobians.
    u : array (full.n_unknowns,)
        The state, for example a point of a traced FK fold curve.
    given : sequence of str
        The lengths given in the square IK (``n - 6`` names).

    Returns
    -------
    dict
        ``sigma_J_IK`` (``sigma_min / sigma_max`` of the scaled ``J_IK``), ``det_J_IK`` (the
        scaled determinant of the square IK with ``given`` left out; of ``J_IK`` itself for
        ``n = 6``), ``sigma_J_FK`` (the same ratio for ``J_FK``: ~0 on an FK fold), ``min_Fx``.

    Examples
    --------
    At COGIRO's start (section IV.A, a regular FK solution):

    >>> from sagedu import robots
    >>> from sagedu.paper import COGIRO_L0, COGIRO_POSE
    >>> from sagedu.analyses import reduced_fk
    >>> robot = robots.cogiro()
    >>> fk = fk_system(robot, COGIRO_L0)
    >>> u = reduced_fk(fk, [*COGIRO_POSE, 0, 0, 0])
    >>> full = fk_full_system(robot, COGIRO_L0)
    >>> m = ik_monitor(full, full.pack(*fk.unpack(u)), ("L0_7", "L0_8"))
    >>> bool(m["sigma_J_FK"] > 1e-9), bool(m["sigma_J_IK"] > 1e-9), bool(m["det_J_IK"] != 0)
    (True, True, True)
    """
    n = full.robot.n
    J = scaled_jacobian(full, u)
    names = full.names
    rows = list(range(2 * n)) + list(range(3 * n, 3 * n + 6))
    ik_cols = [k for k, nm in enumerate(names) if nm.startswith(("L0_", "Fx_", "Fz_"))]
    sq_cols = [k for k in ik_cols if names[k] not in set(given)]
    fk_cols = [k for k, nm in enumerate(names) if not nm.startswith("L0_")]
    if len(sq_cols) != len(rows):
        raise InvalidInputError(f"the square IK needs {len(ik_cols) - len(rows)} given "
                                f"lengths, got {list(given)}")
    s_ik = np.linalg.svd(J[np.ix_(rows, ik_cols)], compute_uv=False)
    s_fk = np.linalg.svd(J[:, fk_cols], compute_uv=False)
    Fx = np.asarray(full.unpack(np.asarray(u, dtype=float))[2], dtype=float)
    return {"sigma_J_IK": float(s_ik[-1] / s_ik[0]),
            "det_J_IK": float(np.linalg.det(J[np.ix_(rows, sq_cols)])),
            "sigma_J_FK": float(s_fk[-1] / s_fk[0]), "min_Fx": float(np.min(Fx))}


def fk_fold_curve_at(robot: Robot, L0, state: dict, params=FK_CURVE_LENGTHS) -> tuple:
    """The FK fold-curve system through a state at (or near) an FK fold, and its point there.

    Parameters
    ----------
    robot : Robot
    L0 : sequence of n numbers or decimal strings
        The fixed lengths (the family's; those of ``params`` are free).
    state : dict
        ``pose``, ``L0``, ``Fx``, ``Fz``, ``alpha`` near a fold (e.g. ``Fold.state``).
    params : (str, str)

    Returns
    -------
    (FoldCurve, ndarray)
        The system (:class:`sagedu.analyses.FoldCurve` on :func:`fk_length_system`, the null
        vector on ``J_FK``'s columns) and the point ``w``, by Newton with the second length
        pinned at the state's value.

    Raises
    ------
    ConvergenceError
        No FK fold near the state.

    Examples
    --------
    See :func:`trace_fk_fold_curve`.
    """
    aug = fk_length_system(robot, L0, params)
    y = np.asarray(aug.pack(q=state["pose"], L0=state["L0"], Fx=state["Fx"], Fz=state["Fz"],
                            alpha=state["alpha"]), dtype=float)
    cols = [k for k, nm in enumerate(aug.names) if nm not in params]
    Fu = scaled_jacobian(aug, y)[:, cols]
    v0 = np.linalg.svd(Fu)[2][-1] * aug.unknown_scale(y)[cols]
    fc = FoldCurve(aug, y, v0, columns=cols)
    k2 = aug.index(params[1])
    w = solve_square(Pinned(fc, k2, float(y[k2])), fc.pack(y, v0))
    if w is None:
        raise ConvergenceError("no FK fold near this state: Newton on the Moore-Spence "
                               "system with the lengths free failed")
    y1, v1 = fc.split(w)
    return FoldCurve(aug, y1, v1, columns=cols), w


def trace_fk_fold_curve(robot: Robot, L0, state: dict, box, *, params=FK_CURVE_LENGTHS,
                        given=None, h: float = 0.02, h_max: float = 0.2,
                        chord_tol: float = 1e-3, max_points: int = 400,
                        max_segments: int = 8, certify_count: int = 3,
                        classify_count: int = 6, progress=None) -> Curve:
    """Trace the FK fold curve through ``state`` in the plane of ``params`` within ``box``.

    Parameters
    ----------
    robot : Robot
    L0 : sequence of n numbers or decimal strings
        The fixed lengths.
    state : dict
        An FK fold's state (``Fold.state``).
    box : (min1, max1, min2, max2)
        The lengths' ranges, m.
    params : (str, str)
    given : sequence of str, optional
        The lengths given in the square IK (default: :func:`sagedu.analyses.
        default_fixed_lengths`' cables at the state's pose).
    h, h_max, chord_tol, max_points, progress :
        As :func:`sagedu.analyses.trace_curve` (``chord_tol`` in m of length;
        ``max_points`` per segment and direction).
    max_segments : int
        Segments at most (each with the scales of its start: a half that stops after
        ``max_points`` goes on from there).
    certify_count, classify_count : int
        Points proved (Kantorovich in ball arithmetic, each point in its own unknowns'
        scales, the plane coordinate that moves most pinned) and classified
        (:meth:`sagedu.analyses.Curve.classify_sample`).

    Returns
    -------
    Curve
        ``kind = "fk_sing"``, ``coords`` the two lengths' columns, ``dets`` the
        :func:`ik_monitor` values at every point, ``events``: ``"det_J_IK_sign"`` (a bracket),
        ``"type_change"`` (between classified samples), ``"box"``, ``"stall"`` (an end that
        stopped before the box, with the reason and the forces there), and the ends'
        ``stopped`` reasons (``"closed"`` for a loop).

    Raises
    ------
    ConvergenceError
        No FK fold near the state.
    sagedu.errors.Interrupted
        Ctrl-C while tracing.

    Examples
    --------
    >>> from sagedu.paper import cogiro_fk_study, COGIRO_L0
    >>> study = cogiro_fk_study(short=True)  # doctest: +SKIP
    >>> c = trace_fk_fold_curve(study.robot, COGIRO_L0, study.ends[0].fold.state,
    ...                         (3.5, 3.9, 9.6, 10.1))  # doctest: +SKIP
    >>> c.stopped  # doctest: +SKIP
    ('left the box', 'left the box')
    """
    t0 = time.perf_counter()
    given = _given(robot, state) if given is None else tuple(given)
    fc, w0 = fk_fold_curve_at(robot, L0, state, params)
    coords = (fc.aug.index(params[0]), fc.aug.index(params[1]))
    box = tuple(float(v) for v in box)
    W, closed, stopped = _trace_segments(fc, w0, box, coords, max_segments, h=h, h_max=h_max,
                                         chord_tol=chord_tol, max_points=max_points,
                                         progress=progress)
    full = fk_full_system(robot, L0)
    res, L0s = [], []
    mon: dict[str, list] = {}
    for wk in W:
        res.append(float(np.max(np.abs(np.asarray(fc.residual(wk), dtype=float)
                                       / fc.equation_scale))))
        st = fc.aug.state(fc.split(wk)[0])
        L0s.append(st["L0"])
        for k, v in ik_monitor(full, _full_state(full, st), given).items():
            mon.setdefault(k, []).append(v)
    curve = Curve("fk_sing", None, fc, None, np.asarray(W), np.array(res),
                  {k: np.array(v) for k, v in mon.items()}, np.array(L0s), [], closed,
                  stopped, seconds=0.0, coords=coords)
    if certify_count:
        curve.certify_sample(certify_count, own_scales=True)
    if classify_count:
        curve.classify_sample(classify_count)
    _fk_events(curve, given)
    curve.seconds = time.perf_counter() - t0
    return curve


def _trace_segments(fc: FoldCurve, w0, box, coords, max_segments: int, **opts) -> tuple:
    """:func:`sagedu.analyses.trace_curve` in segments: where a half stops after
    ``max_points``, a new :class:`sagedu.analyses.FoldCurve` at its end (the unknowns'
    scales of that point: along COGIRO's fold curves a cable's ``Fx`` grows by orders of
    magnitude, and steps measured with the seed's scales shrink in proportion) goes on the same
    way. The null vectors are brought back to ``fc``'s normalisation (``F_u v = 0`` is
    homogeneous), so every point solves ``fc``."""
    W, closed, why0 = trace_curve(fc, w0, box, coords=coords, **opts)
    stopped = list(why0)
    segments = 1
    for end in (1, 0):
        while (not closed and stopped[end].startswith("max_points") and len(W) > 1
               and segments < max_segments):
            we, wp = (W[-1], W[-2]) if end else (W[0], W[1])
            y, v = fc.split(we)
            seg_fc = FoldCurve(fc.aug, y, v, columns=fc.ucols)
            S, _, why = trace_curve(seg_fc, we, box, coords=coords, along=we - wp, **opts)
            segments += 1
            S = S[1:]
            for k in range(len(S)):
                yk, vk = fc.split(S[k])
                S[k] = fc.pack(yk, vk / float(fc.l @ vk))
            # a loop: the segment comes back to the other end of what is traced (within a
            # largest step, in the seed's scales)
            target = W[0] if end else W[-1]
            sc = fc.unknown_scale(w0)
            dist = np.linalg.norm((S - target) / sc, axis=1) if len(S) else np.zeros(0)
            near = np.nonzero(dist < opts.get("h_max", 0.2))[0]
            if len(near):
                S = np.vstack([S[:near[0]], target[None, :]])
                closed = True
            W = np.vstack([W, S]) if end else np.vstack([S[::-1], W])
            stopped[end] = "closed" if closed else why[1]
    # a loop is traced whole, whichever half met the other
    return W, closed, ("closed", "closed") if closed else tuple(stopped)


def _given(robot: Robot, state: dict) -> tuple:
    """sagedu's given lengths of the square IK at the state's pose (``n > 6``)."""
    from sagedu.analyses._solutions import default_fixed_lengths

    return tuple(f"L0_{i + 1}" for i in sorted(default_fixed_lengths(robot, state["pose"])))


def _full_state(full: System, st: dict) -> np.ndarray:
    """A state dict as :func:`fk_full_system`'s unknown vector."""
    return np.asarray(full.pack(q=st["pose"], L0=st["L0"], Fx=st["Fx"], Fz=st["Fz"],
                                alpha=st["alpha"]), dtype=float)


def _fk_events(curve: Curve, given) -> None:
    """Brackets of ``det J_IK`` (square IK), type changes between samples, the box."""
    ev = curve.events
    P = curve.points
    d = curve.dets["det_J_IK"]
    for k in np.nonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)[0] + 1:
        f = d[k - 1] / (d[k - 1] - d[k])
        pt = tuple(float(v) for v in P[k - 1] + f * (P[k] - P[k - 1]))
        ev.append(CurveEvent("det_J_IK_sign", int(k), None, pt, False,
                             f"det J_IK (square IK, {', '.join(given)} given) changes sign"))
    ks = sorted(curve.types)
    for a, b in zip(ks[:-1], ks[1:], strict=True):
        if curve.types[a] != curve.types[b]:
            ev.append(CurveEvent("type_change", b, None, tuple(float(v) for v in P[b]), False,
                                 f"{curve.types[a]} -> {curve.types[b]} between points {a} "
                                 f"and {b}"))
    fc = curve.system
    for end, why in zip((0, len(P) - 1), curve.stopped, strict=True):
        pt = tuple(float(v) for v in P[end])
        if why == "left the box":
            ev.append(CurveEvent("box", end, None, pt, True, "the curve leaves the box"))
        elif why != "closed":
            # where and why the trace stopped short: the forces there say what grew
            Fx = fc.aug.state(fc.split(curve.w[end])[0])["Fx"]
            ev.append(CurveEvent("stall", end, None, pt, False,
                                 f"{why}; Fx from {float(np.min(Fx)):.3g} to "
                                 f"{float(np.max(Fx)):.3g} N there"))
    ev.sort(key=lambda e: e.index)


def locate_combined(curve: Curve, k: int, L0, given) -> dict:
    """Locate, certify and classify the point bracketed by ``det J_IK`` between points
    ``k - 1`` and ``k`` of an FK fold curve.

    Newton (float64) on :class:`sagedu.analyses.CombinedSystem` (the family's fixed lengths
    as written; the FK block's null vector the curve's, the square IK block's the scaled
    ``J_IK``'s smallest singular vector), then a Kantorovich certificate in ball arithmetic,
    then :func:`sagedu.analyses.classify` with its ranks proved.

    Parameters
    ----------
    curve : Curve
        From :func:`trace_fk_fold_curve`.
    k : int
        The bracket's second point.
    L0 : sequence of n numbers or decimal strings
        The family's lengths (those of the curve's plane are free).
    given : sequence of str
        The square IK's given lengths.

    Returns
    -------
    dict
        ``located``, ``certified``, ``radius`` (the certificate's existence radius, scaled
        units), ``digits`` (the certificate's guaranteed significant digits), ``point`` (the
        two lengths), ``type`` and
        ``ranks`` (classification: ``type`` its text, ``types`` its list), ``proofs``,
        ``state``.

    Examples
    --------
    ``tests/test_fk_curves.py`` locates a bracket constructed on a traced curve.
    """
    fc = curve.system
    d = curve.dets["det_J_IK"]
    f = d[k - 1] / (d[k - 1] - d[k])
    wk = curve.w[k - 1] + f * (curve.w[k] - curve.w[k - 1])
    y, v = fc.split(wk)
    st = fc.aug.state(y)
    robot = fc.aug.robot
    full = fk_full_system(robot, L0)
    y6 = _full_state(full, st)
    params = [fc.aug.names[c] for c in curve.coords]
    fixed = {f"L0_{i + 1}": L0[i] for i in range(robot.n) if f"L0_{i + 1}" not in params}
    ik_cols = [j for j in range(len(full.layout.pose_unknowns), full.n_unknowns)
               if full.names[j] not in set(given)]
    A = scaled_jacobian(full, y6)[:, ik_cols]
    v_ik = np.linalg.svd(A)[2][-1] * full.unknown_scale(y6)[ik_cols]
    cs = CombinedSystem(full, fixed, y6, v_ik, np.asarray(v, dtype=float), given=given)
    w = solve_square(cs, cs.pack(cs.reduce(y6), v_ik, v), max_iter=40)
    if w is None:
        return {"point": [float(x) for x in curve.points[k]], "located": False,
                "certified": False, "note": "Newton on the combined system did not converge"}
    cert = certify(cs, w)
    st6 = full.state(cs.expand(cs.split(w)[0]))
    cl = classify(robot, st6["pose"], st6["L0"], st6["Fx"], st6["Fz"], st6["alpha"], kind="FK")
    radius = cert.existence_radius
    return {"point": [float(st6["L0"][full.names.index(p) - full.names.index("L0_1")])
                      for p in params],
            "located": True, "certified": bool(cert.certified), "radius": radius,
            "digits": int(cert.digits) if cert.certified else 0,
            "type": cl.type, "types": list(cl.types),
            "ranks": {"J": cl.rank_J, "J_IK": cl.rank_J_IK, "J_FK": cl.rank_J_FK},
            "proofs": dict(cl.proofs), "confirmed": bool(cl.confirmed), "state": st6}


@dataclass
class CombinedFKSearch:
    """The search for combined singularities along two-parameter FK fold curves.

    Attributes
    ----------
    params : (str, str)
        The plane's lengths.
    box : tuple
        Their ranges, m.
    given : tuple of str
        The square IK's given lengths.
    curves : list of Curve
        One per seed fold not already on a traced curve.
    seeds : list of int
        For each curve, the index into the study's ``ends`` of its first seed fold.
    on_curve : dict
        Seed folds found on a curve traced earlier: end index -> curve index.
    found : list of dict
        :func:`locate_combined` for each bracket.
    options : dict
        The tracing options (step control).
    interrupted : bool
    seconds : float
    skipped : list of dict
        Seed folds where no curve could be started (``end``, ``reason``).
    folds : list of dict
        Every seed fold: ``end`` (index into the study's ``ends``) and ``point`` (its two
        lengths).
    """

    params: tuple
    box: tuple
    given: tuple
    curves: list
    seeds: list
    on_curve: dict
    found: list
    options: dict
    interrupted: bool = False
    seconds: float = 0.0
    skipped: list = field(default_factory=list)
    folds: list = field(default_factory=list)

    def extent(self) -> list[dict]:
        """What was searched, per curve: the points, the length of the curve in the plane
        (m), the ends' reasons, the ranges of the monitors, the largest residual and the
        certified sample."""
        out = []
        for i, c in enumerate(self.curves):
            P = c.points
            out.append({
                "curve": i, "seed": self.seeds[i], "points": len(P),
                "length": float(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1))),
                "range": [[float(P[:, j].min()), float(P[:, j].max())] for j in (0, 1)],
                "closed": bool(c.closed), "stopped": list(c.stopped),
                "min_sigma_J_IK": float(np.min(c.dets["sigma_J_IK"])),
                "min_abs_det_J_IK": float(np.min(np.abs(c.dets["det_J_IK"]))),
                "max_sigma_J_FK": float(np.max(c.dets["sigma_J_FK"])),
                "min_Fx": float(np.min(c.dets["min_Fx"])),
                "max_residual": float(np.max(c.residuals)),
                "brackets": sum(e.kind == "det_J_IK_sign" for e in c.events),
                "stalls": [e.note for e in c.events if e.kind == "stall"],
                "types": sorted(set(c.types.values())),
                "certified": [bool(ct.certified) for _, ct in sorted(c.certificates.items())],
                "seconds": c.seconds})
        return out

    def summary(self) -> str:
        """The conclusion in one paragraph (numbers measured, not assumed)."""
        ext = self.extent()
        if not ext:
            return "no FK fold curve traced"
        total = sum(e["points"] for e in ext)
        length = sum(e["length"] for e in ext)
        msig = min(e["min_sigma_J_IK"] for e in ext)
        nb = sum(e["brackets"] for e in ext)
        combined = [f for f in self.found if f.get("certified") and "combined" in f["types"]]
        text = (f"{len(ext)} FK fold curves traced in ({self.params[0]}, {self.params[1]}) "
                f"within {self.box} ({total} points, total length {length:.3g} m); "
                f"min sigma_min/sigma_max of the scaled J_IK along them {msig:.2e}; "
                f"{nb} sign change(s) of det J_IK (square IK, {', '.join(self.given)} given)")
        if self.found:
            cert = sum(bool(f.get("certified")) for f in self.found)
            types = sorted({f["type"] for f in self.found if f.get("located")})
            text += (f", {cert} located and certified, classified {types}")
        text += (f"; {len(combined)} combined singularit{'y' if len(combined) == 1 else 'ies'}"
                 " (J_IK rank-deficient at an FK fold) found")
        if self.interrupted:
            text += " (interrupted: partial)"
        return text

    def to_dict(self) -> dict:
        """JSON-ready."""
        found = [{k: v for k, v in f.items() if k != "state"} for f in self.found]
        return {"params": list(self.params), "box": list(self.box), "given": list(self.given),
                "extent": self.extent(), "on_curve": {str(k): v for k, v in
                                                      self.on_curve.items()},
                "found": found, "options": self.options, "skipped": self.skipped,
                "folds": self.folds,
                "interrupted": self.interrupted, "seconds": self.seconds,
                "summary": self.summary()}


def _on_curve(curve: Curve, state: dict, tol: float = 1e-6) -> bool:
    """Whether a fold state lies on a traced curve: within ``tol`` of its polyline in the
    plane's lengths and the pose (where distinct folds at one length differ)."""
    fc = curve.system
    y = np.asarray(fc.aug.pack(q=state["pose"], L0=state["L0"], Fx=state["Fx"],
                               Fz=state["Fz"], alpha=state["alpha"]), dtype=float)
    cols = [*range(6), *curve.coords]
    Y = curve.w[:, cols]
    p = y[cols]
    # the same orientation may come with angles 2 pi apart (from two branches' continuations)
    near = Y[int(np.argmin(np.linalg.norm(Y[:, 6:] - p[6:], axis=1)))]
    p[3:6] += 2 * np.pi * np.round((near[3:6] - p[3:6]) / (2 * np.pi))
    seg = np.diff(Y, axis=0)
    if not len(seg):
        return bool(np.linalg.norm(Y[0] - p) < tol)
    L2 = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-300)
    t = np.clip(np.einsum("ij,ij->i", p - Y[:-1], seg) / L2, 0.0, 1.0)
    # a chord of a curved polyline: the pose moves by ~ kappa h^2 between points
    dist = np.linalg.norm(Y[:-1] + t[:, None] * seg - p, axis=1)
    return bool(np.min(dist) < max(tol, 1e-2 * float(np.sqrt(L2.max()))))


def combined_search(study, L0, box, *, params=FK_CURVE_LENGTHS, given=None, h: float = 0.02,
                    h_max: float = 0.2, chord_tol: float = 1e-3, max_points: int = 400,
                    max_segments: int = 8, max_curves: int | None = None,
                    certify_count: int = 3, classify_count: int = 6,
                    progress=False) -> CombinedFKSearch:
    """Trace the FK fold curve of every certified fold of a section-IV study and search it
    for combined singularities (module docstring).

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds
        :func:`sagedu.paper.cogiro_fk_study`.
    L0 : sequence of n numbers or decimal strings
        The study's lengths (the fixed ones of the family).
    box : (min1, max1, min2, max2)
        The lengths' ranges, m.
    params, given, h, h_max, chord_tol, max_points, max_segments, certify_count, \
classify_count :
        As :func:`trace_fk_fold_curve`.
    max_curves : int, optional
        Stop after that many curves.
    progress : bool or callable
        A tqdm bar over the seed folds, or ``progress(text)`` before each.

    Returns
    -------
    CombinedFKSearch
        ``interrupted`` after Ctrl-C (what was traced until then).

    Examples
    --------
    >>> from sagedu.paper import cogiro_combined_search
    >>> search = cogiro_combined_search(short=True)  # doctest: +SKIP
    """
    from tqdm.auto import tqdm

    t0 = time.perf_counter()
    robot = study.robot
    seeds = [k for k, e in enumerate(study.ends) if e.fold is not None and e.certified]
    box = tuple(float(v) for v in box)
    if len(box) != 4 or not (box[0] < box[1] and box[2] < box[3]):
        raise InvalidInputError(f"box must be MIN1 MAX1 MIN2 MAX2, got {box}")
    if given is None and seeds:
        given = _given(robot, study.ends[seeds[0]].fold.state)
    given = tuple(given or ())
    options = {"h": h, "h_max": h_max, "chord_tol": chord_tol, "max_points": max_points,
               "max_segments": max_segments}
    out = CombinedFKSearch(tuple(params), box, given, [], [], {}, [], options)
    for k in seeds:
        st = study.ends[k].fold.state
        out.folds.append({"end": k, "point": [float(st["L0"][int(p.split("_")[1]) - 1])
                                              for p in params]})
    say = progress if callable(progress) else None
    bar = tqdm(seeds, desc="FK fold curves", disable=None if progress is True else True,
               leave=False)
    try:
        for j, k in enumerate(bar):
            if say is not None:
                say(f"fold {j + 1} of {len(seeds)}: {len(out.curves)} curve(s), "
                    f"{len(out.found)} bracket(s)")
            st = study.ends[k].fold.state
            hit = next((i for i, c in enumerate(out.curves) if _on_curve(c, st)), None)
            if hit is not None:
                out.on_curve[k] = hit
                continue
            if max_curves is not None and len(out.curves) >= max_curves:
                break
            try:
                c = trace_fk_fold_curve(robot, L0, st, box, params=params, given=given, h=h,
                                        h_max=h_max, chord_tol=chord_tol,
                                        max_points=max_points, max_segments=max_segments,
                                        certify_count=certify_count,
                                        classify_count=classify_count)
            except (SageduError, np.linalg.LinAlgError) as exc:
                out.skipped.append({"end": k, "reason": str(exc)})
                continue
            out.curves.append(c)
            out.seeds.append(k)
            for e in c.events:
                if e.kind == "det_J_IK_sign":
                    out.found.append({"curve": len(out.curves) - 1, "index": e.index,
                                      **locate_combined(c, e.index, L0, given)})
            bar.set_postfix(curves=len(out.curves), brackets=len(out.found))
    except KeyboardInterrupt as exc:
        out.interrupted = True
        out.seconds = time.perf_counter() - t0
        raise Interrupted(out, "combined-singularity search") from exc
    finally:
        bar.close()
    out.seconds = time.perf_counter() - t0
    return out

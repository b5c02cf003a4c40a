"""FK fold curves in the plane of two rest lengths, and the search for combined singularities
along them (the paper's conclusion: are there singularities where both the IK and the FK are
singular, besides parallel-robot ones?).

With two lengths free (``L0^1`` and ``L0^2``, the others fixed at section IV's), the FK
Moore-Spence system (:class:`sagedu.analyses.MooreSpence`: ``F = 0``, ``F_u v = 0``,
``l . v = 1``, ``u = (X, Fx, Fz, alpha)`` the FK unknowns, ``F_u = J_FK`` of eq. 7) has one
unknown more than equations: each certified FK fold of section IV (:func:`sagedu.paper.
cogiro_fk_singularities`) is a point of a one-dimensional curve of FK folds in the plane
``(L0^1, L0^2)``. :func:`trace_fk_fold_curve` follows it, by :func:`sagedu.continuation.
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
  :func:`sagedu.solvers.certify`) and classified (:func:`sagedu.analyses.classify`, its ranks
  proved in ball arithmetic at the located float point: ``"proved_at_point"``, not a theorem
  on the certified ball), which says whether ``J_IK`` itself loses rank there
  (:func:`sagedu.analyses.locate_combined`).

:func:`sagedu.analyses.combined_search` runs this over every certified fold of a section-IV
study; :func:`sagedu.paper.cogiro_combined_search` is the experiment (memoized on disk). The
traced curves are ``"numerical"`` (float pseudo-arclength), their certified sample points
``"proved"``.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from sagedu.analyses._cross_sections import classify_curve
from sagedu.continuation._bracket import bracket_point, sign_brackets
from sagedu.continuation._curves import Curve, CurveEvent, solve_square, trace_curve
from sagedu.errors import ConvergenceError, InvalidInputError
from sagedu.model._robot import Robot
from sagedu.systems._augmented import Pinned
from sagedu.systems._constructors import fk_system
from sagedu.systems._curve_systems import FoldCurve
from sagedu.systems._protocol import scaled_jacobian
from sagedu.systems._system import System

__all__ = ["FK_CURVE_LENGTHS", "fk_length_system", "fk_full_system", "fk_fold_curve_at",
           "ik_monitor", "trace_fk_fold_curve", "given_lengths"]


#: The two lengths freed by default (the paper's experiment moves ``L0^1``).
FK_CURVE_LENGTHS = ("L0_1", "L0_2")


def fk_length_system(robot: Robot, L0: Any, params: Any = FK_CURVE_LENGTHS) -> System:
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


def fk_full_system(robot: Robot, L0: Any) -> System:
    """The FK system with every length also unknown: ``3n + 6`` equations, ``4n + 6``
    unknowns (pose, ``Fx``, ``Fz``, ``alpha``, then ``L0_1 ... L0_n``). Its Jacobian holds
    ``J_FK`` (every row; columns pose, ``Fx, Fz, alpha``) and ``J_IK`` (rows ``E_I, E_s``;
    columns ``L0, Fx, Fz``), as :func:`sagedu.systems.full_system` does for ``n = 6``.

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


def ik_monitor(full: System, u: Any, given: Any = ()) -> dict:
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


def fk_fold_curve_at(robot: Robot, L0: Any, state: dict, params: Any = FK_CURVE_LENGTHS) -> tuple:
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


def trace_fk_fold_curve(robot: Robot, L0: Any, state: dict, box: Any, *,
                        params: Any = FK_CURVE_LENGTHS, given: Any = None, h: float = 0.02,
                        h_max: float = 0.2,
                        chord_tol: float = 1e-3, max_points: int = 400,
                        max_segments: int = 8, certify_count: int = 3,
                        classify_count: int = 6, progress: Any = None) -> Curve:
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
        As :func:`sagedu.continuation.trace_curve` (``chord_tol`` in m of length;
        ``max_points`` per segment and direction).
    max_segments : int
        Segments at most (each with the scales of its start: a half that stops after
        ``max_points`` goes on from there).
    certify_count, classify_count : int
        Points proved (Kantorovich in ball arithmetic, each point in its own unknowns'
        scales, the plane coordinate that moves most pinned) and classified
        (:func:`sagedu.analyses.classify_curve`: float64 ranks, ``"numerical"``).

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
    given = given_lengths(robot, state) if given is None else tuple(given)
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
        classify_curve(curve, classify_count)
    _fk_events(curve, given)
    curve.seconds = time.perf_counter() - t0
    return curve


def _trace_segments(fc: FoldCurve, w0, box, coords, max_segments: int, **opts) -> tuple:
    """:func:`sagedu.continuation.trace_curve` in segments: where a half stops after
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


def given_lengths(robot: Robot, state: dict) -> tuple:
    """sagedu's given lengths of the square IK at the state's pose (``n > 6``): the names of
    :func:`sagedu.analyses.default_fixed_lengths`' cables.

    Parameters
    ----------
    robot : Robot
    state : dict
        With its ``pose``.

    Returns
    -------
    tuple of str
        ``L0_i`` names (empty for 6 cables).
    """
    from sagedu.analyses._ik_search import default_fixed_lengths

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
    for k in sign_brackets(d):
        pt = tuple(float(v) for v in bracket_point(d, P, k))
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


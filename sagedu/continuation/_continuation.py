"""Following a solution branch as one parameter moves: what each scheme proves.

"Followed" claims that the points reported are **one branch**: the same root, moved
continuously with the parameter, never left for another branch between two points. Which
scheme backs that claim, and how strongly (:mod:`sagedu.evidence`):

* **proved tubes** -- :func:`follow_certified` by default (``certified=True``): a parametric
  Krawczyk test over every parameter step (:func:`sagedu.continuation.follow_tubes`) proves
  that for *every* parameter value of the step exactly one root lies in the step's box, and
  consecutive boxes are linked: the chain is one branch from the certified start
  (``evidence = "proved"``). Before a fold ``F_u`` becomes singular and the tubes stop
  *close to a singularity*; with ``through_folds=True`` the branch is followed in
  pseudo-arclength tubes (:func:`sagedu.continuation.follow_arclength_tubes`), which prove
  the same through the fold: the turn lies inside a proved tube and the branch after it is
  the same curve.
* **the paper's scheme** -- ``certified=False`` (section III.A.2): the parameter moves by
  ``eps``; the previous solution (moved along the tangent) is a valid Newton start for the new
  system only if the Kantorovich certificate holds there, which proves that the new system has
  exactly one root within the uniqueness radius of that start and that Newton from it
  converges to that root. Each point is thus proved a root; it is **not** proved that this
  root lies on the branch followed between the two parameter values (within one step the
  branch may turn back at a fold or pass near another branch): the paper's "ensures that we
  stay on the same kinematic branch" is not a theorem here, and the branch's evidence is
  ``"numerical"``. A failed certificate halves ``eps``, down to ``min_step``; the stop is then
  reported as *close to a singularity*, with the last certified point.
* :func:`follow_arclength` -- float pseudo-arclength continuation in (unknowns, parameter),
  which goes through folds: a reader sees two branches join and the parameter turn back.
  Unknowns are scaled by their natural sizes so that the arclength weighs lengths, forces and
  angles alike. Floating point only (``"numerical"``).

Along the paper's scheme and pseudo-arclength, :class:`Branch` records the events the paper
talks about: sign changes of the square system's Jacobian determinant (``det J_IK`` or
``det J_FK``), of the tangent's parameter component (a fold), of ``det J`` (the wrench matrix
of eq. 5: parallel-robot singularity), and any ``Fx`` reaching 0 (Irvine singularity).

The parameter is a pose coordinate (``"x"``, ..., ``"yaw"``) or one cable quantity (``"L0_1"``).

Ctrl-C during either raises :class:`sagedu.errors.Interrupted` (a ``KeyboardInterrupt``) whose
``partial`` is the branch followed so far, ``stopped = "interrupted"``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from sagedu._docstrings import shared_docs
from sagedu.continuation._arc_tubes import ArcTubeBranch
from sagedu.continuation._tubes import Tube, TubeBranch
from sagedu.continuation._walk import check_parameter, walk
from sagedu.errors import ConvergenceError, Interrupted, InvalidInputError
from sagedu.evidence import NUMERICAL, Evidence
from sagedu.model._kinematics import jacobian
from sagedu.model._layout import IK_LAYOUT
from sagedu.solvers._certify import certify
from sagedu.solvers._newton import newton
from sagedu.systems._system import System

__all__ = ["BranchPoint", "Event", "Branch", "branch_values", "follow_certified",
           "point_diagnostics", "END_CODES", "crossings", "platform_angles", "sampled_branch"]

#: The codes of :attr:`Branch.end`, with their meaning.
END_CODES = {
    "folds": "passed the requested number of folds (max_folds)",
    "range": "the parameter left the range (bounds)",
    "returned": "after a fold, the parameter came back to the value asked for (returns_to)",
    "reached": "the parameter reached stop_at (certified following)",
    "model_edge": "a cable's attachment reached its anchor's height: the edge of the "
                  "suspended model",
    "Fx_zero": "some Fx -> 0 (Irvine singularity)",
    "stalled": "no step was accepted down to the smallest step: close to a singularity "
               "(a fold for the certified scheme) or a singular augmented system",
    "max_steps": "the step budget ran out",
    "interrupted": "Ctrl-C",
}


@dataclass(frozen=True)
class BranchPoint:
    """One point of a branch (float64 values, for plots and event detection).

    Attributes
    ----------
    parameter : float
        The parameter's value.
    u : ndarray
        Unknowns of the system at that fixed parameter.
    det : float
        Determinant of the square system's Jacobian (``J_IK`` or ``J_FK``, eq. 7).
    det_J : float
        Determinant of the wrench matrix J (eq. 5) for ``n = 6``, else its smallest singular
        value.
    min_Fx : float
        Smallest ``Fx``, N (0 is the Irvine singularity).
    tangent_p : float
        Parameter component of the unit tangent (pseudo-arclength only; its sign change is a
        fold).
    certified_radius : float
        Existence radius of the point's certificate (certified following only).

    Examples
    --------
    >>> p = BranchPoint(1.2, np.zeros(18), det=-3.0, det_J=0.5, min_Fx=12.0)
    >>> p.parameter, bool(np.isnan(p.tangent_p))
    (1.2, True)
    """

    parameter: float
    u: np.ndarray            # unknowns of the system at fixed parameter
    det: float               # det of the square system's Jacobian (J_IK or J_FK)
    det_J: float             # det of the wrench matrix J (eq. 5), n = 6 only (else min s.v.)
    min_Fx: float
    tangent_p: float = math.nan  # parameter component of the unit tangent (arclength only)
    certified_radius: float = math.nan


@dataclass(frozen=True)
class Event:
    """Something that happens between two consecutive points ``index - 1`` and ``index``.

    Attributes
    ----------
    kind : str
        ``"fold"`` (the parameter turns back), ``"det_sign"`` (the square Jacobian changes
        sign), ``"det_J_sign"`` (the wrench matrix of eq. 5 changes sign: a parallel-robot
        singularity) or ``"Fx_zero"`` (an Irvine singularity).
    index : int
        The later of the two points.
    parameter : float
        Midpoint of the two parameter values.
    note : str
        A sentence for reports.

    Examples
    --------
    >>> Event("fold", 12, 1.2413).kind
    'fold'
    """

    kind: str                # "fold", "det_sign", "det_J_sign", "Fx_zero"
    index: int
    parameter: float
    note: str = ""


@dataclass
class Branch:
    """A followed branch: its points, events and why it stopped.

    Attributes
    ----------
    system : System
        The square system at the starting parameter value.
    parameter : str
        The parameter's canonical name (``"x"``, ``"L0_1"`` ...).
    points : list of BranchPoint
        In the order followed.
    events : list of Event
        Folds, sign changes and Irvine singularities between consecutive points.
    stopped : str
        Why the following stopped.
    seconds : float
        Wall time.
    last_step : float
        The step that would have been tried next (certified following).
    end : str
        Why it stopped, as a code for programs (:data:`END_CODES`); ``stopped`` says it in
        words.
    evidence : str
        What backs "these points are one branch": ``"numerical"`` (float steps, or the
        paper's certified points with nothing proved between them; module docstring). The
        proved schemes return :class:`sagedu.continuation.TubeBranch` or
        :class:`sagedu.continuation.ArcTubeBranch`.

    Examples
    --------
    A few pseudo-arclength steps in ``x_g`` from an IK solution of MARIONET-CRANE at the pose
    of section III.A.2:

    >>> from sagedu.continuation import follow_arclength
    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> branch = follow_arclength(ik, u, "x", h=0.01, max_steps=3)
    >>> len(branch.points), branch.stopped, branch.folds
    (4, 'max_steps = 3 reached', [])
    >>> bool(np.all(np.diff(branch.parameters) > 0)), branch.values("L0_1").shape
    (True, (4,))
    >>> bool(np.allclose(branch.state(3)["pose"][0], branch.parameters[3]))
    True
    >>> bool(float(branch.system_at(3).q[0]) == branch.parameters[3])
    True
    """

    system: System
    parameter: str
    points: list[BranchPoint] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    stopped: str = ""
    seconds: float = 0.0
    last_step: float = math.nan
    end: str = ""
    evidence: Evidence = NUMERICAL

    @property
    def parameters(self) -> np.ndarray:
        """The parameter's values, one per point."""
        return np.array([p.parameter for p in self.points])

    def values(self, name: str) -> np.ndarray:
        """An unknown's values along the branch (``"L0_1"``, ``"Fx_3"`` ...).

        Parameters
        ----------
        name : str
            An unknown of :attr:`system`.

        Returns
        -------
        ndarray
            One float per point.

        Raises
        ------
        InvalidInputError
            ``name`` is not an unknown of :attr:`system` (:meth:`sagedu.systems.System.index`
            finds it).

        Examples
        --------
        >>> from sagedu import robots
        >>> from sagedu.systems import fk_system
        >>> fk = fk_system(robots.marionet_crane(), np.full(6, 12.0))
        >>> points = [BranchPoint(12.0 + k, np.arange(24.0) + k, 1.0, 1.0, 1.0) for k in range(3)]
        >>> Branch(fk, "L0_1", points).values("z_g").tolist()
        [2.0, 3.0, 4.0]
        """
        k = self.system.index(name)
        return np.array([float(p.u[k]) for p in self.points])

    @property
    def dets(self) -> np.ndarray:
        """Determinants of the square Jacobian (``J_IK`` or ``J_FK``), one per point."""
        return np.array([p.det for p in self.points])

    @property
    def det_Js(self) -> np.ndarray:
        """Determinants of the wrench matrix J (eq. 5), one per point."""
        return np.array([p.det_J for p in self.points])

    @property
    def folds(self) -> list[Event]:
        """The fold events."""
        return [e for e in self.events if e.kind == "fold"]

    def state(self, k: int) -> dict:
        """Full state at point k.

        Parameters
        ----------
        k : int
            Index in :attr:`points` (negative counts from the end, as for a list).

        Returns
        -------
        dict
            As :meth:`sagedu.systems.System.state`, with the parameter at its value there.

        Examples
        --------
        See the class example.
        """
        return self.system_at(k).state(self.points[k].u)

    def system_at(self, k: int) -> System:
        """The square system at point k's parameter value.

        Parameters
        ----------
        k : int
            As for :meth:`state`.

        Returns
        -------
        System
            :attr:`system` with the parameter set; ``points[k].u`` solves it.

        Examples
        --------
        See the class example.
        """
        return self.system.with_values(**{self.parameter: self.points[k].parameter})


def branch_values(branch: Branch, quantity: str) -> np.ndarray:
    """A quantity along a branch, one value per point.

    Parameters
    ----------
    branch : Branch
    quantity : str
        An unknown of the branch's system (``"L0_1"``, ``"Fx_3"`` ...), or ``"det"`` (the
        square Jacobian's determinant, ``det J_IK`` for an IK branch), ``"det_J"`` (the wrench
        matrix J of eq. 5) or ``"min_Fx"``.

    Returns
    -------
    ndarray
        One float per point of the branch.

    Examples
    --------
    >>> branch_values(Branch(None, "x"), "det")
    array([], dtype=float64)
    """
    if quantity == "det":
        return branch.dets
    if quantity == "det_J":
        return branch.det_Js
    if quantity == "min_Fx":
        return np.array([p.min_Fx for p in branch.points])
    return branch.values(quantity)


def point_diagnostics(system: System, u: ArrayLike) -> tuple[float, float, float]:
    """``(det of the square Jacobian, det J or its smallest singular value, min Fx)``.

    The square Jacobian is ``J_IK`` for an IK system (the paper's 3n x 3n matrix, with
    ``alpha`` from the pose) and ``J_FK`` (eq. 7, twist columns) for an FK system.

    Parameters
    ----------
    system : System
        The system ``u`` solves.
    u : array
        A state (any backend; evaluated in float64).

    Returns
    -------
    det : float
        ``det J_IK`` or ``det J_FK`` (nan if the system is not square).
    det_J : float
        ``det J`` of eq. 5 for 6 cables, else its smallest singular value.
    min_Fx : float
        Smallest ``Fx``, N.

    Raises
    ------
    InvalidInputError
        The system has no ``Fx`` and ``Fz`` unknowns.

    Examples
    --------
    The symmetric pose of section III.A.1 is a parallel-robot singularity: ``det J`` vanishes
    to rounding (relative to the forces' scale, about 100 N per entry):

    >>> from sagedu.paper import symmetric_ik
    >>> robot, ik, u = symmetric_ik()
    >>> det, det_J, min_Fx = point_diagnostics(ik, u)
    >>> bool(abs(det_J) < 1e-30), bool(np.isclose(min_Fx, ik.state(u)["Fx"].min()))
    (True, True)
    """
    # diagnostics are for plots and sign changes: float64 is enough
    q, L0, Fx, Fz, alpha = system.unpack(np.asarray(u).astype(float))
    robot = system.robot
    if system.kind == "IK" and robot.n == 6 and not system.layout.pose_unknowns:
        layout = IK_LAYOUT
        if system.layout == IK_LAYOUT:  # the same matrix, through the compiled path
            Jsq = system.jacobian(np.asarray(u).astype(float))
        else:
            Jsq = jacobian(robot, layout, q, L0, Fx, Fz, alpha)
    else:
        layout = system.layout
        Jsq = system.jacobian(np.asarray(u).astype(float),
                              wrt="twist" if system.kind == "FK" else "pose")
    det = float(np.linalg.det(Jsq)) if Jsq.shape[0] == Jsq.shape[1] else math.nan
    W = _wrench_from_jacobian(layout, robot.n, Jsq, Fx, Fz)
    dJ = float(np.linalg.det(W)) if W.shape == (6, 6) else float(np.linalg.svd(W)[1][-1])
    return det, dJ, float(np.min(Fx))


def _wrench_from_jacobian(layout, n: int, Jsq, Fx, Fz) -> np.ndarray:
    """J of eq. 5 from the static rows of a Jacobian with Fx and Fz columns: ``J = V U``
    (paper section II), ``V`` those rows' ``(Fx, Fz)`` columns and ``U`` the directions
    ``(cos beta_i, sin beta_i)``; equal to :func:`sagedu.wrench_matrix` without a second
    kernel call (tests check the two agree)."""
    if "Fx" not in layout.blocks or "Fz" not in layout.blocks:
        raise InvalidInputError("this system has no Fx and Fz unknowns")
    k = len(layout.pose_unknowns)
    cx = k + layout.blocks.index("Fx") * n
    cz = k + layout.blocks.index("Fz") * n
    tau = np.hypot(Fx, Fz)
    static = Jsq[-6:]
    return static[:, cx:cx + n] * (Fx / tau) + static[:, cz:cz + n] * (Fz / tau)


def make_point(system_at_p, p, u, tangent_p=math.nan, radius=math.nan) -> BranchPoint:
    """A BranchPoint with its diagnostics."""
    det, dJ, mfx = point_diagnostics(system_at_p, u)
    return BranchPoint(float(p), np.array(u, dtype=float), det, dJ, mfx, tangent_p, radius)


def detect_events(branch: Branch):
    """Events between the last two points."""
    if len(branch.points) < 2:
        return
    a, b = branch.points[-2], branch.points[-1]
    k = len(branch.points) - 1
    pm = 0.5 * (a.parameter + b.parameter)
    if np.sign(a.det) != np.sign(b.det) and a.det != 0:
        branch.events.append(Event("det_sign", k, pm, "the square Jacobian changes sign"))
    if np.sign(a.det_J) != np.sign(b.det_J) and a.det_J != 0:
        branch.events.append(Event("det_J_sign", k, pm, "det J changes sign: parallel-robot "
                                   "singularity between these points"))
    if (a.min_Fx > 0) != (b.min_Fx > 0):
        branch.events.append(Event("Fx_zero", k, pm, "some Fx reaches 0: Irvine singularity"))
    if math.isfinite(a.tangent_p) and np.sign(a.tangent_p) != np.sign(b.tangent_p):
        branch.events.append(Event("fold", k, pm, "the parameter turns back: two branches meet"))


# ------------------------------------------------------------------ paper's scheme


@shared_docs
def follow_certified(system: System, u0: ArrayLike, param: str | tuple[str, int],
                     direction: int = 1, step: float = 1e-3, max_step: float = 0.05,
                     min_step: float = 1e-12, stop_at: float | None = None,
                     max_points: int = 10_000, dps: int | None = None, predictor: str = "tangent",
                     progress: bool = False, mode: str | None = None, *,
                     certified: bool = True, through_folds: bool = False,
                     max_folds: int | None = None
                     ) -> Branch | TubeBranch | ArcTubeBranch:
    """Follow a branch, proved to be one branch by default (module docstring).

    Parameters
    ----------
    system : System
        Square system at the starting parameter value; ``u0`` one of its solutions.
    param : str
        The parameter that moves.
    direction : +1 or -1
    step, max_step, min_step : float
        First, largest and smallest parameter increment (with ``through_folds``: arclength
        steps in scaled units, ``min_step`` at least 1e-9). The paper goes down to 1e-40,
        which needs ``dps`` of about 50.
    stop_at : float, optional
        Stop when the parameter reaches this value (with ``through_folds``: when the
        parameter leaves the interval between the start and ``stop_at``).
    max_points : int
        Most points (steps, tubes).
    dps : int, optional
        ``certified=False`` only: work in mpmath at ``dps`` digits (certificates at that
        precision).
    predictor : ``"tangent"`` or ``"previous"``
        ``certified=False`` only: Newton start for the next parameter value: the previous
        solution moved along the branch's tangent (default), or the previous solution itself
        (the paper's literal choice; much smaller certified steps near a fold). Either way the
        step is accepted only if the start is certified.
    progress : bool
        ``certified=False`` only: a progress bar.
    mode : ``"paper"`` or ``"tubes"``, optional
        Deprecated (a ``DeprecationWarning``): ``"paper"`` is ``certified=False``, ``"tubes"``
        is ``certified=True``.
    certified : bool
        ``True`` (default): proved tubes (:func:`sagedu.continuation.follow_tubes`, compiled
        interval kernels), returned as a :class:`sagedu.continuation.TubeBranch` whose
        ``evidence`` is ``"proved"``; they stop *close to a singularity* before a fold.
        ``False``: the paper's scheme, one Kantorovich certificate per step (a
        :class:`Branch` of certified points, ``evidence = "numerical"`` for the branch).
    through_folds : bool
        With ``certified``: follow through folds in proved pseudo-arclength tubes
        (:func:`sagedu.continuation.follow_arclength_tubes`, an
        :class:`sagedu.continuation.ArcTubeBranch` whose ``turns`` enclose the folds).
    max_folds : int, optional
        With ``through_folds``: stop once that many folds are proved inside tubes.

    Returns
    -------
    TubeBranch, ArcTubeBranch or Branch
        ``stopped`` says why: ``"close to a singularity"`` when the step fell below
        ``min_step`` (with the last proved parameter value, or the last certified point as
        the branch's last point); ``evidence`` what backs "one branch".

    Raises
    ------
    {raises_start}

    Examples
    --------
    Proved tubes (the default) in ``x_g`` from an IK solution of MARIONET-CRANE at the pose of
    section III.A.2, up to x = 1.197:

    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> tubes = follow_certified(ik, u, "x", step=1e-4, stop_at=1.197)
    >>> tubes.evidence, tubes.reached, tubes.tubes[0].p_lo
    ('proved', 1.197, 1.196)

    Three certified steps of the paper's scheme (which goes on to the fold):

    >>> branch = follow_certified(ik, u, "x", step=1e-3, max_points=4, certified=False)
    >>> len(branch.points), branch.stopped, branch.evidence
    (4, 'max_points = 4 reached', 'numerical')
    >>> all(0 < p.certified_radius < 1e-3 for p in branch.points)
    True
    >>> F = branch.system_at(3).residual(branch.points[3].u)
    >>> bool(np.abs(F / ik.equation_scale).max() < 1e-9)
    True
    >>> bool(np.all(np.diff(branch.parameters) > 0))
    True
    """
    if mode is not None:
        import warnings

        if mode not in ("paper", "tubes"):
            raise InvalidInputError(f"mode must be 'paper' or 'tubes', not {mode!r}")
        warnings.warn("follow_certified(mode=...) is deprecated: use certified=False (the "
                      "paper's scheme) or certified=True (proved tubes, the default)",
                      DeprecationWarning, stacklevel=2)
        certified = mode == "tubes"
    if certified:
        if dps is not None or predictor != "tangent":
            raise InvalidInputError("dps and predictor apply to the paper's scheme "
                                    "(certified=False); the tubes are proved in interval "
                                    "arithmetic")
        if through_folds:
            from sagedu.continuation._arc_tubes import follow_arclength_tubes

            p0 = float(system.parameter_value(check_parameter(system, param)))
            bounds = None if stop_at is None else (min(p0, stop_at), max(p0, stop_at))
            return follow_arclength_tubes(system, u0, param, direction=direction, step=step,
                                          max_step=max_step, min_step=max(min_step, 1e-9),
                                          bounds=bounds, max_folds=max_folds,
                                          max_tubes=max_points)
        from sagedu.continuation._tubes import follow_tubes

        return follow_tubes(system, u0, param, direction=direction, step=step,
                            max_step=max_step, min_step=min_step, stop_at=stop_at,
                            max_points=max_points)
    from tqdm.auto import tqdm

    name = check_parameter(system, param)
    if direction not in (1, -1):
        raise InvalidInputError("direction must be +1 or -1")
    t0 = time.perf_counter()
    p = system.parameter_value(name)
    res = newton(system, u0, dps=dps)
    if not res.converged:
        raise ConvergenceError(f"the start is not a solution: {res.message}")
    u = res.u
    branch = Branch(system, name)
    cert0 = certify(system, u)
    branch.points.append(make_point(system, p, u, radius=cert0.existence_radius))
    bar = tqdm(total=None, desc=f"following {name}", disable=None if progress else True,
               leave=False)
    last = {"h": float(step)}

    def advance(p, p_new, u):
        """One certified step: certify the predicted start at p_new, then Newton."""
        sys_new = system.with_values(**{name: p_new})
        start = u if predictor == "previous" else _tangent_predict(system, name, p, u,
                                                                  p_new - p, dps)
        cert = certify(sys_new, start)
        if not cert.certified:
            return None
        r = newton(sys_new, start, dps=dps)
        if not (r.converged and cert.contains(r.u)):
            return None
        branch.points.append(make_point(sys_new, p_new, r.u, radius=cert.existence_radius))
        detect_events(branch)
        bar.update(1)
        return r.u, 2.0

    end = direction * math.inf if stop_at is None else stop_at
    if (end - p) * direction < 0:
        end = p  # already beyond stop_at: nothing to follow
    try:
        done = walk(advance, u, p, end, float(step), h_min=min_step, h_max=max_step,
                    max_steps=max_points - 1)
        last["h"] = done.h
        branch.stopped = {"reached": f"reached {name} = {stop_at}",
                          "step below h_min": "close to a singularity",
                          "max_steps": f"max_points = {max_points} reached"}[done.stopped]
        branch.end = {"reached": "reached", "step below h_min": "stalled",
                      "max_steps": "max_steps"}[done.stopped]
    except KeyboardInterrupt as exc:
        raise interrupted_branch(branch, t0) from exc
    finally:
        bar.close()
    branch.last_step = last["h"]
    branch.seconds = time.perf_counter() - t0
    return branch


def sampled_branch(tubes: TubeBranch | ArcTubeBranch) -> Branch:
    """The float points of a proved chain of tubes as a :class:`Branch`: the start, then each
    tube's centre (a float Newton point of the curve inside the tube), with their
    diagnostics and events (a fold where the tangents' parameter component changes sign).

    What the plots, the stability along a branch and :func:`sagedu.analyses.locate_fold`
    read from a branch, for a chain that :func:`follow_certified` proved: the points are
    float samples (within the tubes' boxes of the true curve), the branch they sample is
    proved (``evidence`` is the chain's).

    Parameters
    ----------
    tubes : TubeBranch or ArcTubeBranch

    Returns
    -------
    Branch

    Examples
    --------
    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> b = sampled_branch(follow_certified(ik, u, "x", step=1e-4, max_points=3))
    >>> len(b.points), b.evidence, bool(np.all(np.diff(b.parameters) > 0))
    (4, 'proved', True)
    """
    system, name = tubes.system, tubes.parameter
    aug = system.free(name)
    kp = aug.index(name)
    branch = Branch(system, name, stopped=tubes.stopped, seconds=tubes.seconds,
                    evidence=tubes.evidence)
    arc = isinstance(tubes, ArcTubeBranch)
    ucols = [k for k in range(aug.n_unknowns) if k != kp]
    p0 = system.parameter_value(name)
    first_tp = math.nan
    if arc and tubes.tubes:
        first_tp = float(tubes.tubes[0].tangent[kp])
    branch.points.append(make_point(system, p0, np.asarray(tubes.u0, dtype=float),
                                    tangent_p=first_tp))
    for t in tubes.tubes:
        if isinstance(t, Tube):
            y = np.empty(aug.n_unknowns)
            y[kp] = 0.5 * (t.p_lo + t.p_hi)
            y[ucols] = t.center
            tp = math.nan
        else:
            y, tp = t.center, float(t.tangent[kp])
        q, L0, Fx, Fz, al = aug.unpack(y)
        sys_p = system.with_values(**{name: float(y[kp])})
        branch.points.append(make_point(sys_p, float(y[kp]),
                                        sys_p.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=al),
                                        tangent_p=tp))
        detect_events(branch)
    return branch


def interrupted_branch(branch: Branch, t0: float) -> Interrupted:
    """Ctrl-C stops the caller too: the branch followed so far (since ``t0``) goes with it."""
    branch.end, branch.stopped = "interrupted", "interrupted"
    branch.seconds = time.perf_counter() - t0
    return Interrupted(branch, "branch")


def _tangent_predict(system: System, name: str, p, u, dp, dps):
    """``u + dp du/dp`` with ``du/dp`` from the augmented Jacobian (implicit function)."""
    import mpmath

    from sagedu.numbers._backend import FLOAT, MPMATH
    from sagedu.solvers._newton import solve_linear

    bk = FLOAT if dps is None else MPMATH
    aug = system.free(name)
    kp = aug.index(name)
    q, L0, Fx, Fz, alpha = system.unpack(u, bk)
    y = aug.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=alpha)
    ctx = mpmath.workdps(dps) if dps else _null()
    with ctx:
        J = aug.jacobian(y, bk)
        others = [k for k in range(len(y)) if k != kp]
        try:
            dy = solve_linear(bk, J[:, others], -J[:, kp])
        except ZeroDivisionError:
            return u
        y_new = y.copy()
        y_new[kp] = y[kp] + dp
        y_new[others] = y[others] + dp * dy
        qn, L0n, Fxn, Fzn, an = aug.unpack(y_new, bk)
        return system.with_values(**{name: y_new[kp]}).pack(q=qn, L0=L0n, Fx=Fxn, Fz=Fzn,
                                                            alpha=an)


class _null:
    """A context manager that does nothing (float64: no mpmath precision to set)."""

    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


# ------------------------------------------------------------------ pseudo-arclength


def crossings(branch: Branch, value: float, start: int = 0) -> list[tuple[int, np.ndarray]]:
    """Where a branch crosses ``parameter = value``: a linear guess between the two points.

    Parameters
    ----------
    branch : Branch
    value : float
        The parameter value.
    start : int
        First point examined.

    Returns
    -------
    list of (int, ndarray)
        ``(k, u)``: the parameter is at ``value`` between points ``k`` and ``k + 1``, and
        ``u`` interpolates their unknowns there (a Newton start for the system at ``value``).

    Examples
    --------
    >>> pts = [BranchPoint(p, np.array([p, 2 * p]), 1.0, 1.0, 1.0) for p in (3.0, 1.0, 2.0)]
    >>> [(k, u.tolist()) for k, u in crossings(Branch(None, "L0_1", pts), 1.5)]
    [(0, [1.5, 3.0]), (1, [1.5, 3.0])]
    """
    p = branch.parameters
    turns = [] if branch.system is None else platform_angles(branch.system.names)
    out = []
    for k in range(start, len(p) - 1):
        a, b = p[k] - value, p[k + 1] - value
        if a * b > 0 or p[k] == p[k + 1] or (b == 0 and k + 2 < len(p)):
            continue  # an exact hit at a point counts once, as the end of the later pair
        t = (value - p[k]) / (p[k + 1] - p[k])
        d = branch.points[k + 1].u - branch.points[k].u
        # an angle brought back to (-pi, pi] between the two points (follow_arclength) moves
        # by the short way round, not by the whole turn
        d[turns] = _wrap_angles(d[turns])
        out.append((k, wrap_at(branch.points[k].u + t * d, turns)))
    return out


def platform_angles(names: Sequence[str]) -> list[int]:
    """The positions of the platform's angles (``roll``, ``pitch``, ``yaw``) among unknowns.

    Parameters
    ----------
    names : list of str
        A system's unknown names.

    Returns
    -------
    list of int

    Examples
    --------
    >>> platform_angles(["x", "roll", "yaw", "L0_1"])
    [1, 2]
    """
    return [k for k, n in enumerate(names) if n in ("roll", "pitch", "yaw")]


def _wrap_angles(a):
    """Angles brought back to (-pi, pi] by whole turns (every equation is 2 pi-periodic in
    the platform's angles exactly)."""
    a = np.asarray(a, dtype=float)
    return a - 2 * math.pi * np.ceil((a - math.pi) / (2 * math.pi))


def wrap_at(u, idx):
    """A copy of ``u`` with the entries ``idx`` wrapped (``u`` itself when none needs it)."""
    if not idx:
        return u
    w = _wrap_angles(u[idx])
    if np.array_equal(w, u[idx]):
        return u
    u = np.array(u, dtype=float)
    u[idx] = w
    return u


"""Pseudo-arclength continuation of a branch in (unknowns, parameter), through folds.

:func:`follow_arclength` frees the parameter (``system.free(param)``: one unknown more than
equations) and follows the one-dimensional solution set by a tangent predictor and the
corrector of :mod:`sagedu.continuation._corrector` on the bordered system (Keller's
pseudo-arclength condition), in scaled unknowns so that the arclength weighs lengths, forces
and angles alike. A fold of the branch (the parameter turning back, two branches meeting: the
paper's section III.A.2) is a regular point of the bordered system and is passed without special
handling; the :class:`sagedu.continuation.Branch` it returns records it as an event. Where the
compiled kernels apply, each step runs as one call of
:func:`sagedu.compiled._jitcore.arclength_step`, the same algorithm in loops.

The points are floating-point evidence (``"numerical"``): between them nothing is proved, and a
step may in principle jump to a nearby branch (:func:`sagedu.continuation.follow_certified`,
the paper's scheme, and :func:`sagedu.continuation.follow_tubes` prove their steps).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any

import numpy as np

import sagedu.compiled._jit as jit
from sagedu._docstrings import shared_docs
from sagedu.continuation._continuation import (
    Branch,
    BranchPoint,
    crossings,
    detect_events,
    interrupted_branch,
    make_point,
    platform_angles,
    wrap_at,
)
from sagedu.continuation._corrector import bordered_tangent, correct
from sagedu.continuation._walk import branch_start
from sagedu.systems._system import System

__all__ = ["follow_arclength"]


#: A cable closer than this (m) to its anchor's height, or with ``Fx`` below this fraction of
#: its force scale, explains why a branch could not be continued.
_LIMIT_MARGIN = 1e-6


def _why_stalled(aug: System, y) -> tuple[str, str]:
    """Why the corrector failed at ``y`` for every step down to the smallest: ``(code,
    sentence)``, the code one of :data:`END_CODES`.

    Where the branch reaches the edge of the model, say so (``"model_edge"``): an attachment
    at the height of its anchor (the suspended model's Irvine frame needs B below A); or some
    ``Fx -> 0`` (``"Fx_zero"``, the Irvine singularity). Otherwise (``"stalled"``) the
    augmented system is (nearly) singular there.
    """
    from sagedu.model._kinematics import cable_geometry

    q, L0, Fx, Fz, _ = aug.unpack(y)
    dz = np.asarray(cable_geometry(aug.robot, np.asarray(q, dtype=float))[0][:, 2], float)
    if aug.robot.suspended and float(np.max(dz)) > -_LIMIT_MARGIN * 1e3:
        i = int(np.argmax(dz))
        return "model_edge", (f"cable {i + 1} reaches the height of its anchor (B "
                              f"{-dz[i]:.1e} m below A): the edge of the suspended model")
    force = np.maximum(np.abs(np.asarray(Fx, float)), np.abs(np.asarray(Fz, float)))
    ratio = np.asarray(Fx, float) / np.maximum(force, 1.0)
    if float(np.min(ratio)) < _LIMIT_MARGIN * 1e3:
        i = int(np.argmin(ratio))
        return "Fx_zero", (f"cable {i + 1}: Fx -> 0 (Fx = {float(Fx[i]):.2e} N, the Irvine "
                           "singularity)")
    return "stalled", "step became too small (singular augmented system?)"



@shared_docs
def follow_arclength(system: System, u0: Any, param: Any, direction: int = 1,
                     h: float = 0.01, h_max: float = 0.2, h_min: float = 1e-9,
                     bounds: Any = None,
                     max_steps: int = 2000, max_folds: int | None = None,
                     returns_to: float | None = None, rescale: bool = False,
                     progress: bool = False) -> Branch:
    """Pseudo-arclength continuation of a branch through folds (float64).

    Parameters
    ----------
    system : System
        Square system at the starting parameter value; ``u0`` one of its solutions.
    param : str
        The parameter (becomes an unknown of the augmented system ``system.free(param)``).
    direction : +1 or -1
        Initial direction of the parameter.
    h, h_max, h_min : float
        Arclength step in scaled units (initial, largest, smallest).
    bounds : (lo, hi), optional
        Stop when the parameter leaves this interval.
    max_folds : int, optional
        Stop after passing that many folds (1 to see two branches join and come back).
    returns_to : float, optional
        After a fold, stop as soon as the parameter crosses this value (``end =
        "returned"``): the branch is then at another solution of the system at that value
        (:func:`crossings` gives the points on either side).
    rescale : bool
        Reset the unknowns' scales (:meth:`sagedu.systems.System.unknown_scale`) whenever one
        has changed by more than a factor 2 along the branch (default: the scales of the
        start throughout). Needed where forces grow by orders of magnitude, as on COGIRO's
        FK branches (section IV.A).

    Returns
    -------
    Branch
        ``end`` says why it stopped (:data:`END_CODES`): a bound, a fold count, the return,
        the model's edge, ``Fx -> 0``, a stall or the step budget. Points carry the tangent's
        parameter component; the ``u`` of each point is the
        unknown vector of ``system`` (parameter fixed) so that branches of both schemes read
        alike.

    Raises
    ------
    {raises_start}

    Examples
    --------
    From an IK solution of MARIONET-CRANE at the pose of section III.A.2 (see
    :func:`sagedu.paper.marionet_branches` for the full branches and their fold):

    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> branch = follow_arclength(ik, u, "x", h=0.01, max_steps=3)
    >>> all(p.tangent_p > 0 for p in branch.points), branch.stopped
    (True, 'max_steps = 3 reached')
    >>> follow_arclength(ik, u, "roll", direction=2)
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: direction must be +1 or -1
    """
    from tqdm.auto import tqdm

    t0 = time.perf_counter()
    name, aug, kp, y, _ = branch_start(system, u0, param, direction)
    s = aug.unknown_scale(y)
    branch = Branch(system, name)

    def base_u(yv):
        """The system at the parameter of yv, and yv's unknowns in it."""
        qv, L0v, Fxv, Fzv, av = aug.unpack(yv)
        sys_p = system.with_values(**{name: float(yv[kp])})
        return sys_p, sys_p.pack(q=qv, L0=L0v, Fx=Fxv, Fz=Fzv, alpha=av)

    def tangent(yv, prev):
        """Unit tangent at yv (scaled), oriented by the previous tangent."""
        return bordered_tangent(aug.jacobian(yv) * s, prev)

    def scaled_residual(z):
        """The augmented residual at ``z * s``, scaled by the equations' sizes."""
        return aug.residual(z * s) / aug.equation_scale

    def scaled_jacobian(z):
        """The augmented Jacobian at ``z * s`` in scaled unknowns and equations."""
        return (aug.jacobian(z * s) * s) / aug.equation_scale[:, None]

    # the platform's angles among the unknowns (the parameter itself excepted): brought back
    # to (-pi, pi] after every step, so that a branch whose yaw runs past pi does not carry
    # states a whole turn away from the same poses found elsewhere (the equations are
    # 2 pi-periodic in them; the tangent is unchanged)
    turns = [k for k in platform_angles(aug.names) if k != kp]
    turns_u = platform_angles(system.names)
    prev_t = np.zeros(len(y))
    prev_t[kp] = direction
    t_vec = tangent(y, prev_t)
    if t_vec[kp] * direction < 0:
        t_vec = -t_vec
    sys_p, ub = base_u(y)
    branch.points.append(make_point(sys_p, y[kp], ub, tangent_p=t_vec[kp]))
    n_folds = 0
    # the same step compiled (corrector, tangent and the point's diagnostics), where it applies
    fast = jit.arclength_stepper(system, aug, s) if jit.enabled() else None
    bar = tqdm(total=max_steps, desc=f"arclength in {name}",
               disable=None if progress else True, leave=False)
    try:
        for _ in range(max_steps):
            bar.update(1)
            accepted, t_fast, point = False, None, None
            if fast is not None:
                accepted, z, it, h, t_fast, got = fast(y, t_vec, h, h_min)
                if got is not None:
                    ub, det, det_J, min_Fx = got
                    point = BranchPoint(float(z[kp] * s[kp]), ub, det, det_J, min_Fx, t_fast[kp])
            while not accepted and h >= h_min:
                z_pred = y / s + h * t_vec
                # chord corrector: the bordered Jacobian at the predicted point serves every
                # iteration (the step is small: the contraction is O(h)); a slow or failed
                # correction halves h
                c = correct(scaled_residual, z_pred, t_vec, jacobian=scaled_jacobian,
                            max_iter=10)
                z, it = c.z, c.iterations
                if c.converged and all(z[k] * s[k] > 0 for k in aug.positive):
                    accepted = True
                    break
                h /= 2
            if not accepted:
                branch.end, branch.stopped = _why_stalled(aug, y)
                break
            y_new = z * s
            try:
                t_new = tangent(y_new, t_vec) if t_fast is None else t_fast
            except np.linalg.LinAlgError:
                branch.end, branch.stopped = "stalled", "singular bordered Jacobian"
                break
            y, t_vec = wrap_at(y_new, turns), t_new
            if rescale:
                s_new = aug.unknown_scale(y)
                if float(np.max(np.abs(np.log(s_new / s)))) > math.log(2.0):
                    # a force grew (or shrank) by more than 2x since the scales were set:
                    # measure the arclength in the current sizes again, so that a cable
                    # tightening to 1e5 N does not eat every step (the same tangent)
                    t_vec = t_vec * s / s_new
                    t_vec = t_vec / np.linalg.norm(t_vec)
                    s = s_new
                    if fast is not None:  # the compiled step works in the scales it was given
                        fast = jit.arclength_stepper(system, aug, s)
            if point is None:
                sys_p, ub = base_u(y)
                point = make_point(sys_p, y[kp], ub, tangent_p=t_vec[kp])
            elif turns:
                point = replace(point, u=wrap_at(point.u, turns_u))
            branch.points.append(point)
            detect_events(branch)
            if branch.events and branch.events[-1].kind == "fold" and \
                    branch.events[-1].index == len(branch.points) - 1:
                n_folds += 1
            if it <= 3:
                h = min(h_max, h * 1.5)
            if max_folds is not None and n_folds >= max_folds and \
                    len(branch.points) - branch.folds[-1].index >= 3:
                branch.end, branch.stopped = "folds", f"passed {n_folds} fold(s)"
                break
            if bounds is not None and not bounds[0] <= y[kp] <= bounds[1]:
                branch.end, branch.stopped = "range", f"{name} left [{bounds[0]}, {bounds[1]}]"
                break
            if returns_to is not None and n_folds and crossings(branch, returns_to,
                                                                 len(branch.points) - 2):
                branch.end = "returned"
                branch.stopped = f"back at {name} = {returns_to} after {n_folds} fold(s)"
                break
        else:
            branch.end, branch.stopped = "max_steps", f"max_steps = {max_steps} reached"
    except KeyboardInterrupt as exc:
        raise interrupted_branch(branch, t0) from exc
    finally:
        bar.close()
    branch.seconds = time.perf_counter() - t0
    return branch

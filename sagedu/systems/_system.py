"""Square systems F(u) = 0 for the IK and the FK, with named unknowns.

A :class:`System` is a :class:`~sagedu.model.Layout` (which quantities are unknown, in
which order) together with the values of everything else (the fixed pose coordinates, lengths,
forces, angles). It evaluates the residual, the Jacobian and the higher derivatives needed by the
certificates, in any backend (float64, mpmath, arb), from the unknown vector ``u``.

The IK of section III and the FK of section IV are built by :func:`sagedu.systems.ik_system`
and :func:`sagedu.systems.fk_system` (the systems' constructors module); :meth:`System.free`
adds one more unknown (a pose coordinate or one ``L0_i``), for continuation and fold location,
and :meth:`System.with_values` moves a fixed value. What the evaluation needs beyond the fixed
values is bound once, in the system's :class:`~sagedu.systems.Evaluator`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

import sagedu.compiled._jit as jit
from sagedu._docstrings import shared_docs
from sagedu.errors import InvalidInputError, SageduError
from sagedu.model._kinematics import (
    cable_angles,
    cable_geometry,
    hessian_entries,
    jacobian,
    pose_coordinates,
    residual,
)
from sagedu.model._layout import BLOCKS, Layout
from sagedu.model._pose import COORDINATES
from sagedu.model._robot import Robot, check_pose_below_anchors
from sagedu.numbers._backend import FLOAT, Backend, backend_of
from sagedu.numbers._types import Numbers, PoseLike
from sagedu.systems._evaluator import Evaluator, evaluator_for
from sagedu.systems._parameters import parameter_name, parse_parameter

__all__ = ["System"]


def _arb_prec() -> int:
    """Working precision of python-flint's arb, in bits."""
    import flint

    return flint.ctx.prec


@dataclass(frozen=True, eq=False)
class System:
    """A system of the kinematic equations with some quantities unknown.

    Attributes
    ----------
    robot : Robot
    layout : Layout
        Unknowns and equations (see :mod:`sagedu.model`).
    q : array (6,)
        Pose coordinates; those in ``layout.pose_unknowns`` are overwritten by ``u``.
    L0, Fx, Fz, alpha : arrays (n,)
        Cable quantities; those in ``layout.blocks`` / ``layout.extra`` come from ``u``.
    kind : str
        ``"IK"`` or ``"FK"`` (what the system solves for; used in reports).

    See Also
    --------
    ik_system, fk_system : the usual constructors.

    Examples
    --------
    The IK of the symmetric robot at its symmetric pose (section III.A.1): the equal-tension
    solution solves the 18 equations, and ``J_IK`` is singular there, the paper's point.

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> from sagedu.systems import fk_system, ik_system
    >>> system = ik_system(robot, pose)
    >>> system.n_unknowns, system.n_equations, system.is_square
    (18, 18, True)
    >>> system.names[:2], system.equation_names[:2]
    (['L0_1', 'L0_2'], ['E_I_x_1', 'E_I_z_1'])
    >>> u = system.pack(L0=L0, Fx=Fx, Fz=Fz)
    >>> bool(np.abs(system.residual(u)).max() < 1e-9)
    True
    >>> int(np.linalg.matrix_rank(system.jacobian(u))) < 18
    True
    """

    robot: Robot
    layout: Layout
    q: np.ndarray
    L0: np.ndarray
    Fx: np.ndarray
    Fz: np.ndarray
    alpha: np.ndarray
    kind: str = "IK"
    _cache: dict = field(default_factory=dict, repr=False, compare=False)
    #: the fixed pose coordinates as written (exact, :mod:`sagedu.numbers`); mpmath and arb
    #: evaluations convert these, not the float64 ``q``
    q_exact: np.ndarray | None = field(default=None, repr=False, compare=False)
    #: the fixed rest lengths as written (FK lengths, chosen lengths of the IK), likewise
    L0_exact: np.ndarray | None = field(default=None, repr=False, compare=False)
    #: what the evaluation needs that the fixed values and the state do not change (shape,
    #: scales, the compiled kernels): bound when the system is built, shared by the systems
    #: that :meth:`with_values` derives (:class:`~sagedu.systems.Evaluator`)
    evaluator: Evaluator = field(default=None, repr=False, compare=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        ev = self.evaluator
        if ev is None or not ev.matches(self.robot, self.layout, self.kind):
            object.__setattr__(self, "evaluator", evaluator_for(self.robot, self.layout,
                                                                self.kind))

    def __getstate__(self) -> dict:
        # the cache holds compiled plans (modules): a pickled system rebuilds them when used
        return {**self.__dict__, "_cache": {}}

    # ------------------------------------------------------------- shape
    @property
    def n_unknowns(self) -> int:
        """Length of the unknown vector ``u``."""
        return self.evaluator.n_unknowns

    @property
    def n_equations(self) -> int:
        """Number of equations (rows of the residual)."""
        return self.evaluator.n_equations

    @property
    def is_square(self) -> bool:
        """Whether there are as many equations as unknowns."""
        return self.n_unknowns == self.n_equations

    @property
    def names(self) -> list[str]:
        """Names of the unknowns, in order (``L0_1``, ..., ``x_g``, ...)."""
        return self.layout.unknown_names(self.robot.n)

    @property
    def equation_names(self) -> list[str]:
        """Names of the equations, in order (``E_I_x_1``, ..., ``E_s_...``)."""
        return self.layout.equation_names(self.robot.n)

    def index(self, name: str | tuple[str, int]) -> int:
        """Position of an unknown in ``u`` (``"Fx_2"``, ``"x"``, ``("L0", 0)`` ...).

        Parameters
        ----------
        name : str or (str, int)
            The unknown's name; ``"x"``, ``"y"``, ``"z"`` also find ``x_g`` ...

        Returns
        -------
        int
            Its 0-based position in ``u``.

        Raises
        ------
        InvalidInputError
            ``name`` is not an unknown of this system.

        Examples
        --------
        >>> from sagedu.paper import marionet_ik
        >>> robot, system, u = marionet_ik()
        >>> system.index("Fx_2"), system.index(("L0", 0)), system.free("x").index("x")
        (7, 0, 0)
        """
        key = parameter_name(name)
        names = self.names
        alias = key + "_g" if key in ("x", "y", "z") else key
        for k in (key, alias):
            if k in names:
                return names.index(k)
        raise InvalidInputError(f"{name!r} is not an unknown of this system ({', '.join(names)})")

    # ------------------------------------------------------------- packing
    @shared_docs
    def unpack(self, u: Numbers, bk: Backend | None = None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Full ``(q, L0, Fx, Fz, alpha)`` with the unknowns taken from ``u``.

        For an IK system whose angles are not unknowns, ``alpha`` follows from the pose (eq. 3),
        in the backend of ``u``.

        Parameters
        ----------
        u : array (n_unknowns,)
            The unknown vector (floats, mpmath or arb numbers).
        {bk_u}

        Returns
        -------
        q : array (6,)
            Pose coordinates.
        L0, Fx, Fz, alpha : arrays (n,)
            Cable quantities.

        Raises
        ------
        {raises_u}

        Examples
        --------
        >>> from sagedu import robots
        >>> from sagedu.paper import MARIONET_POSE
        >>> from sagedu.systems import fk_system, ik_system
        >>> system = ik_system(robots.marionet_crane(), MARIONET_POSE)
        >>> q, L0, Fx, Fz, alpha = system.unpack(np.arange(1.0, 19.0))
        >>> L0.tolist(), float(Fz[0]), float(q[0])
        ([1.0, 2.0, 3.0, 4.0, 5.0, 6.0], 13.0, 1.196)
        """
        bk = bk or backend_of(u)
        u = bk.asarray(u)
        if u.shape != (self.n_unknowns,):
            raise InvalidInputError(
                f"the unknown vector must have {self.n_unknowns} values, got shape {u.shape}"
            )
        q = self.fixed_coordinates(bk).copy()
        for j, c in enumerate(self.layout.pose_unknowns):
            q[COORDINATES.index(c)] = u[j]
        slices = self.evaluator.slices
        full = {b: (u[slices[b]] if b in slices else self._fixed(b, bk)).copy()
                for b in BLOCKS}
        base = len(self.layout.pose_unknowns) + len(self.layout.blocks) * self.robot.n
        for e, (b, i) in enumerate(self.layout.extra):
            full[b][i] = u[base + e]
        if self.kind == "IK" and "alpha" not in self.layout.blocks:
            # alpha follows from the pose (eq. 3), computed at the working precision so that
            # a 50-digit solution is a solution of the exact IK, not of rounded angles
            full["alpha"] = self.fixed_pose(bk)[0] if not self.layout.pose_unknowns \
                else cable_angles(self.robot, q, bk)
        return q, full["L0"], full["Fx"], full["Fz"], full["alpha"]

    def _fixed(self, b: str, bk: Backend) -> np.ndarray:
        """A fixed per-cable block in ``bk`` (the exact lengths for mpmath and arb)."""
        if b != "L0" or bk.name == "float" or self.L0_exact is None:
            return bk.asarray(getattr(self, b))
        return self._converted("L0", self.L0_exact, bk)

    def fixed_coordinates(self, bk: Backend) -> np.ndarray:
        """The fixed pose coordinates in ``bk``: the exact ones converted at the working
        precision (mpmath, arb), the float64 ones otherwise (converted once per backend and
        precision; the array is shared: copy it before changing it).

        Parameters
        ----------
        bk : Backend

        Returns
        -------
        ndarray (6,)

        Examples
        --------
        >>> from sagedu.paper import marionet_ik
        >>> from sagedu.numbers import MPMATH
        >>> robot, system, u = marionet_ik()
        >>> str(system.fixed_coordinates(MPMATH)[0])
        '1.196'
        """
        if bk.name == "float" or self.q_exact is None:
            return bk.asarray(self.q)
        return self._converted("q", self.q_exact, bk)

    def _converted(self, what: str, exact, bk: Backend) -> np.ndarray:
        """``exact`` in ``bk``, converted once per backend and precision."""
        import mpmath

        key = (what, bk.name, mpmath.mp.prec if bk.name == "mpmath" else _arb_prec())
        hit = self._cache.get(key)
        if hit is None:
            from sagedu.numbers._exact import to_backend

            hit = to_backend(exact, bk)
            self._cache[key] = hit
        return hit

    def fixed_pose(self, bk: Backend) -> Any:
        """``(alpha, (d, r))`` at the fixed pose: the angles of eq. 3 and the cable geometry
        (:func:`sagedu.model.cable_geometry`), computed once per backend and precision.

        Parameters
        ----------
        bk : Backend

        Returns
        -------
        alpha : ndarray (n,)
        (d, r) : ndarrays (n, 3)

        Examples
        --------
        >>> from sagedu.paper import marionet_ik
        >>> from sagedu.numbers import FLOAT
        >>> robot, system, u = marionet_ik()
        >>> alpha, (d, r) = system.fixed_pose(FLOAT)
        >>> bool(np.array_equal(alpha, system.alpha)), d.shape
        (True, (6, 3))
        """
        import mpmath

        key = ("pose", bk.name, mpmath.mp.prec if bk.name == "mpmath" else 0,
               _arb_prec() if bk.name == "arb" else 0)
        hit = self._cache.get(key)
        if hit is None:
            q = self.fixed_coordinates(bk)
            geo = cable_geometry(self.robot, q, bk)
            hit = (bk.atan2(geo[0][:, 1], geo[0][:, 0]), geo)
            self._cache[key] = hit
        return hit

    def compiled_plan(self) -> Any:
        """The compiled evaluation of this system (:mod:`sagedu.compiled`): the evaluator's
        kernels completed with the fixed values, bound on first use and kept.

        Returns
        -------
        object
            The plan the compiled loops take (:func:`sagedu.compiled.bind_plan`).
        """
        hit = self._cache.get("jit_plan")
        if hit is not None:
            return hit
        lay = self.layout
        n = self.robot.n
        q = np.asarray(FLOAT.asarray(self.q), dtype=float)
        alpha = np.asarray(FLOAT.asarray(self.alpha), dtype=float)
        dr0 = np.zeros((n, 6))
        if not lay.pose_unknowns:
            a_fixed, (d, r) = self.fixed_pose(FLOAT)
            dr0[:, :3], dr0[:, 3:] = d, r
            if self.kind == "IK" and "alpha" not in lay.blocks:
                alpha = np.asarray(a_fixed, dtype=float)
        s0 = np.concatenate([q] + [np.asarray(FLOAT.asarray(getattr(self, b)), dtype=float)
                                   for b in BLOCKS[:3]] + [alpha])
        hit = jit.bind_plan(self.evaluator.compiled_layout(), s0, dr0)
        self._cache["jit_plan"] = hit
        return hit

    def pack(self, q: PoseLike = None, L0: Numbers = None, Fx: Numbers = None,
             Fz: Numbers = None, alpha: Numbers = None) -> np.ndarray:
        """The unknown vector from full quantities (missing ones taken from the system).

        The inverse of :meth:`unpack`.

        Parameters
        ----------
        q : array (6,) or Pose, optional
            Pose coordinates.
        L0, Fx, Fz, alpha : arrays (n,), optional
            Cable quantities.

        Returns
        -------
        ndarray (n_unknowns,)
            In the backend of the values given.

        Examples
        --------
        >>> from sagedu.paper import marionet_ik
        >>> robot, system, u = marionet_ik()
        >>> bool(np.array_equal(system.pack(*system.unpack(u)), u))
        True
        """
        vals = {"L0": L0, "Fx": Fx, "Fz": Fz, "alpha": alpha}
        bk = backend_of(q, *vals.values())
        qq = pose_coordinates(bk, self.q if q is None else q)
        parts = [bk.asarray([qq[COORDINATES.index(c)] for c in self.layout.pose_unknowns])]
        for b in self.layout.blocks:
            v = getattr(self, b) if vals[b] is None else vals[b]
            parts.append(bk.asarray(v))
        parts.append(bk.asarray([(getattr(self, b) if vals[b] is None else vals[b])[i]
                                 for b, i in self.layout.extra]))
        return np.concatenate([p.reshape(-1) for p in parts])

    def state(self, u: Numbers) -> dict:
        """The full state at ``u`` as a dict of float arrays (for reports and plots).

        Parameters
        ----------
        u : array (n_unknowns,)
            The unknown vector, in any backend.

        Returns
        -------
        dict
            ``pose`` (6,), ``L0``, ``Fx``, ``Fz``, ``alpha`` (n,), float64.

        Examples
        --------
        >>> from sagedu import robots
        >>> from sagedu.paper import MARIONET_POSE
        >>> from sagedu.systems import fk_system, ik_system
        >>> system = ik_system(robots.marionet_crane(), MARIONET_POSE)
        >>> from sagedu.systems import state_value
        >>> state = system.state(np.arange(1.0, 19.0))
        >>> sorted(state), state_value(state, "Fx_1")
        (['Fx', 'Fz', 'L0', 'alpha', 'pose'], 7.0)
        """
        q, L0, Fx, Fz, alpha = (FLOAT.asarray(a) for a in self.unpack(u))
        return {"pose": q, "L0": L0, "Fx": Fx, "Fz": Fz, "alpha": alpha}

    # ------------------------------------------------------------- evaluation
    @shared_docs
    def residual(self, u: Numbers, bk: Backend | None = None) -> np.ndarray:
        """The equations ``F(u)``: ``E_I`` (eq. 2), ``E_alpha`` (eq. 3) if present, ``E_s`` (eq. 4).

        Parameters
        ----------
        u : array (n_unknowns,)
            The unknown vector.
        {bk_u}

        Returns
        -------
        ndarray (n_equations,)
            In the order of :attr:`equation_names`.

        Raises
        ------
        {raises_u}

        Examples
        --------
        The equal-tension solution of section III.A.1 solves the FK at its own lengths too:

        >>> from sagedu.paper import symmetric_state
        >>> robot, pose, L0, Fx, Fz = symmetric_state()
        >>> from sagedu.systems import fk_system, ik_system
        >>> fk = fk_system(robot, L0)
        >>> alpha = ik_system(robot, pose).alpha
        >>> F = fk.residual(fk.pack(q=pose.coordinates, Fx=Fx, Fz=Fz, alpha=alpha))
        >>> F.shape, bool(np.abs(F).max() < 1e-9)
        ((24,), True)
        """
        if _compiled(self, u, bk):
            return self._evaluate_compiled(u, False)[0]
        bk = bk or backend_of(u)
        geo = None if self.layout.pose_unknowns else self.fixed_pose(bk)[1]
        return residual(self.robot, self.layout, *self.unpack(u, bk), bk, geometry=geo)

    def _evaluate_compiled(self, u: np.ndarray, want_J: bool) -> tuple[np.ndarray, np.ndarray]:
        """``(F, J)`` at float64 ``u`` through the kernels bound in :meth:`compiled_plan` (one
        compiled call); outside the model's domain, the numpy path raises its error."""
        u = np.ascontiguousarray(u, dtype=float)
        p = self.compiled_plan()
        st, F, J = jit.evaluate(p, u, want_J)
        if st:
            if st == 1:
                # the attachment heights from the compiled geometry: the numpy path's check and
                # message without its whole evaluation (searches hit the domain's edge
                # thousands of times: 0.4-0.5 ms each through numpy, measured)
                check_pose_below_anchors(self.robot, jit.attachment_heights(p, u))
            with jit.use(False):
                self.residual(u)
                self.jacobian(u)
            raise SageduError(f"compiled evaluation failed with status {st}")  # pragma: no cover
        return F, J

    @shared_docs
    def jacobian(self, u: Numbers, bk: Backend | None = None, wrt: str = "pose") -> np.ndarray:
        """The Jacobian ``dF/du`` (``J_IK`` of section III, ``J_FK`` of eq. 7).

        Parameters
        ----------
        u : array (n_unknowns,)
            The unknown vector.
        {bk_u}
        wrt : str
            ``"pose"``: columns of pose unknowns are derivatives with respect to the
            coordinates; see :func:`sagedu.model.jacobian` for the twist variant.

        Returns
        -------
        ndarray (n_equations, n_unknowns)

        Raises
        ------
        IrvineSingularityError
            Some ``Fx`` is 0, where the Jacobian is unbounded.

        Examples
        --------
        >>> from sagedu.paper import marionet_ik
        >>> robot, system, u = marionet_ik()
        >>> J = system.jacobian(u)
        >>> e = np.zeros(18); e[6] = 1e-6  # Fx_1
        >>> fd = (system.residual(u + e) - system.residual(u - e)) / 2e-6
        >>> J.shape, bool(np.allclose(J[:, 6], fd, atol=1e-6))
        ((18, 18), True)
        """
        if wrt == "pose" and _compiled(self, u, bk):
            return self._evaluate_compiled(u, True)[1]
        bk = bk or backend_of(u)
        return jacobian(self.robot, self.layout, *self.unpack(u, bk), bk, wrt=wrt)

    @shared_docs
    def derivatives(self, u: Numbers, order: int, bk: Backend | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sparse ``order``-th derivatives ``(rows, cols, vals)``, see ``hessian_entries``.

        Used by the certificates (:mod:`sagedu.solvers`) to bound the second derivatives.

        Parameters
        ----------
        u : array (n_unknowns,)
            The unknown vector.
        order : int
            2 for the Hessian entries, 3 ...
        {bk_u}

        Returns
        -------
        rows : ndarray (k,)
            Equation of each nonzero entry.
        cols : ndarray (k, order)
            Unknowns it is differentiated by.
        vals : ndarray (k,)
            The values.

        Examples
        --------
        >>> from sagedu.paper import marionet_ik
        >>> robot, system, u = marionet_ik()
        >>> rows, cols, vals = system.derivatives(u, 2)
        >>> cols.shape[1], len(rows) == len(vals)
        (2, True)
        """
        bk = bk or backend_of(u)
        return hessian_entries(self.robot, self.layout, *self.unpack(u, bk), bk, order=order)

    # ------------------------------------------------------------- scales
    @property
    def positive(self) -> np.ndarray:
        """Indices of unknowns that must stay > 0 (every ``L0`` and ``Fx``).

        Examples
        --------
        >>> from sagedu import robots
        >>> from sagedu.systems import fk_system, ik_system
        >>> system = fk_system(robots.marionet_crane(), np.full(6, 12.0))
        >>> [system.names[k] for k in system.positive][:2]
        ['Fx_1', 'Fx_2']
        """
        return self.evaluator.positive

    def unknown_scale(self, u: Numbers) -> np.ndarray:
        """Natural size of each unknown (:meth:`sagedu.model.Layout.unknown_scale`).

        Parameters
        ----------
        u : array (n_unknowns,)
            The state whose lengths and forces set the scales.

        Returns
        -------
        ndarray (n_unknowns,)
            Positive float64 scales.

        Examples
        --------
        >>> from sagedu.paper import marionet_ik
        >>> robot, system, u = marionet_ik()
        >>> s = system.unknown_scale(u)
        >>> s.shape, bool((s > 0).all())
        ((18,), True)
        """
        _, L0, Fx, Fz, _ = (FLOAT.asarray(a) for a in self.unpack(u))
        return self.layout.unknown_scale(L0, Fx, Fz)

    @property
    def equation_scale(self) -> np.ndarray:
        """m for the geometric rows, the platform weight for the static ones.

        Examples
        --------
        >>> from sagedu import robots
        >>> robot = robots.marionet_crane()
        >>> from sagedu.systems import fk_system, ik_system
        >>> scale = fk_system(robot, np.full(6, 12.0)).equation_scale
        >>> float(scale[0]), bool(scale[-1] == robot.weight)
        (1.0, True)
        """
        return self.evaluator.equation_scale

    # ------------------------------------------------------------- derived systems
    def with_values(self, **values: Any) -> System:
        """A copy with fixed values changed: pose coordinates by name (``x=1.2``), or
        ``L0=array``, or a single length ``L0_1=10.4``.

        For an IK system whose angles are fixed, ``alpha`` is recomputed from the new pose
        (eq. 3).

        Parameters
        ----------
        **values
            New fixed values by name.

        Returns
        -------
        System
            A new system; this one is unchanged.

        Raises
        ------
        InvalidInputError
            A name is neither a pose coordinate nor a cable quantity of this robot.

        Examples
        --------
        >>> from sagedu import robots
        >>> from sagedu.paper import MARIONET_POSE
        >>> from sagedu.systems import fk_system, ik_system
        >>> system = ik_system(robots.marionet_crane(), MARIONET_POSE)
        >>> moved = system.with_values(x=1.2)
        >>> float(moved.q[0]), bool((moved.alpha != system.alpha).all())
        (1.2, True)
        >>> float(system.with_values(L0_2=10.4).L0[1])
        10.4
        """
        q = np.array(self.q, dtype=object if self.q.dtype == object else float)
        q_exact = None if self.q_exact is None else self.q_exact.copy()
        L0_exact = None if self.L0_exact is None else self.L0_exact.copy()
        arrays: dict[str, Any] = {b: np.array(getattr(self, b), dtype=getattr(self, b).dtype)
                                  for b in BLOCKS}
        for key, value in values.items():
            if key in COORDINATES:
                q[COORDINATES.index(key)] = value
                if q_exact is not None:
                    from sagedu.numbers._exact import to_exact

                    q_exact[COORDINATES.index(key)] = to_exact(value, key)
            elif key in BLOCKS:
                arrays[key] = np.asarray(value, dtype=arrays[key].dtype)
                if key == "L0" and L0_exact is not None:
                    from sagedu.numbers._exact import exact_array

                    L0_exact = exact_array(value, "L0")
            else:
                name, i = parse_parameter(key, self.robot.n)
                arrays[name][i] = value
                if name == "L0" and L0_exact is not None:
                    from sagedu.numbers._exact import to_exact

                    L0_exact[i] = to_exact(value, key)
        pose_moved = any(key in COORDINATES for key in values)
        lengths_moved = any(key == "L0" or key.startswith("L0_") for key in values)
        # what the move leaves as it was is kept: the fixed pose's conversions and geometry
        # when only cable quantities move, the exact lengths' conversions when only the pose
        # moves (the compiled plan holds every fixed value: it is bound again)
        cache = {k: v for k, v in self._cache.items() if isinstance(k, tuple) and
                 not (pose_moved and k[0] in ("q", "pose")) and
                 not (lengths_moved and k[0] == "L0")}
        if self.kind == "IK" and "alpha" not in self.layout.blocks:
            if pose_moved:
                bk = backend_of(q)
                geo = cable_geometry(self.robot, q, bk)
                arrays["alpha"] = bk.atan2(geo[0][:, 1], geo[0][:, 0])  # eq. 3, as cable_angles
                if bk is FLOAT:  # the fixed pose's float64 values: computed here once
                    cache[("pose", "float", 0, 0)] = (arrays["alpha"], geo)
            # else: the pose is where it was, and so are its angles (copied above)
        return replace(self, q=q, _cache=cache, q_exact=q_exact, L0_exact=L0_exact, **arrays)

    def canonical(self, u: ArrayLike) -> np.ndarray:
        """``u`` with its angles brought to one representation of each rotation.

        Roll-pitch-yaw angles that differ by whole turns, or by the symmetry
        ``(roll, pitch, yaw) -> (roll + pi, pi - pitch, yaw + pi)``, describe the same pose; so
        do cable angles ``alpha`` that differ by whole turns. Canonical: roll and yaw in
        ``(-pi, pi]``, pitch in ``[-pi/2, pi/2]``, alpha in ``(-pi, pi]`` (when only some
        angles are unknowns, each is only brought into ``(-pi, pi]``).

        Parameters
        ----------
        u : array (n_unknowns,)
            The unknown vector (float).

        Returns
        -------
        ndarray (n_unknowns,)
            A copy; only angle entries differ from ``u``.

        Examples
        --------
        >>> from sagedu import robots
        >>> from sagedu.systems import fk_system, ik_system
        >>> system = fk_system(robots.marionet_crane(), np.full(6, 12.0))
        >>> u = np.r_[0, 0, 2, 2 * np.pi + 0.1, 0, 0, np.ones(12), np.full(6, 7.0)]
        >>> v = system.canonical(u)
        >>> round(float(v[3]), 12), round(float(v[-1]), 12)
        (0.1, 0.71681469282)
        """
        from sagedu.model._pose import angles_from_rotation, rotation_matrix

        u = np.array(u, copy=True)
        lay = self.layout
        names = self.names
        rot = [c for c in ("roll", "pitch", "yaw") if c in lay.pose_unknowns]
        if rot and len(rot) < 3:
            # with some angles fixed, only whole turns of the free ones are the same pose
            for c in rot:
                k = names.index(c)
                u[k] = math.remainder(float(u[k]), 2 * math.pi)
        elif rot:
            q, *_ = self.unpack(u)
            qf = np.vectorize(float, otypes=[float])(q)
            ang = angles_from_rotation(rotation_matrix(*qf[3:]))
            for c in rot:
                u[names.index(c)] = ang[("roll", "pitch", "yaw").index(c)]
        for k, name in enumerate(names):
            if name.startswith("alpha_"):
                u[k] = math.remainder(float(u[k]), 2 * math.pi)
        return u

    def parameter_value(self, param: str | tuple[str, int]) -> Any:
        """The fixed value of a parameter (pose coordinate or cable quantity).

        Parameters
        ----------
        param : str or (str, int)
            ``"x"``, ``"z_g"``, ``"L0_1"``, ``("L0", 0)`` ...

        Returns
        -------
        number
            As stored (float, or mpmath/arb for a high-precision system).

        Raises
        ------
        InvalidInputError
            ``param`` names neither a pose coordinate nor a cable quantity (``L0``, ``Fx``,
            ``Fz``, ``alpha`` of cable 1 to n) of this robot.

        Examples
        --------
        The rest lengths of an IK system are unknowns; what it stores for them (1 m) is not used:

        >>> from sagedu.paper import marionet_ik
        >>> robot, system, u = marionet_ik()
        >>> float(system.parameter_value("y")), float(system.parameter_value("L0_1"))
        (11.83, 1.0)
        """
        kind, i = parse_parameter(param, self.robot.n)
        return self.q[i] if kind == "pose" else getattr(self, kind)[i]

    def free(self, param: str | tuple[str, int]) -> System:
        """The system with ``param`` (a pose coordinate or ``L0_i`` ...) as an extra unknown.

        Freeing a pose coordinate of an IK system also makes ``alpha`` unknown, with the
        equations ``E_alpha`` (eq. 3): the angles then move with the pose (paper section III.A.2,
        system G).

        Parameters
        ----------
        param : str or (str, int)
            The parameter to free.

        Returns
        -------
        System
            One more unknown than equations (plus ``n`` of each for the angles).

        Raises
        ------
        InvalidInputError
            ``param`` is not a parameter, or is already an unknown.

        Examples
        --------
        >>> from sagedu import robots
        >>> from sagedu.paper import MARIONET_POSE
        >>> from sagedu.systems import fk_system, ik_system
        >>> g = ik_system(robots.marionet_crane(), MARIONET_POSE).free("x")
        >>> g.names[0], g.n_unknowns, g.n_equations
        ('x_g', 25, 24)
        """
        kind, i = parse_parameter(param, self.robot.n)
        lay = self.layout
        if kind == "pose":
            c = COORDINATES[i]
            if c in lay.pose_unknowns:
                raise InvalidInputError(f"{c} is already an unknown")
            blocks = lay.blocks
            if "alpha" not in blocks:
                blocks = tuple(b for b in BLOCKS if b in blocks or b == "alpha")
            new = Layout((*lay.pose_unknowns, c), blocks, lay.extra)
        else:
            if kind in lay.blocks or (kind, i) in lay.extra:
                raise InvalidInputError(f"{kind}_{i + 1} is already an unknown")
            new = Layout(lay.pose_unknowns, lay.blocks, (*lay.extra, (kind, i)))
        # the same fixed values: their conversions (and the fixed pose's geometry, where the
        # pose stays fixed) hold for the new layout too; its evaluator is another one
        return replace(self, layout=new,
                       _cache={k: v for k, v in self._cache.items() if isinstance(k, tuple)})

    def parameter_index(self, param: str | tuple[str, int]) -> int:
        """Column of a freed parameter in ``u``.

        Parameters
        ----------
        param : str or (str, int)
            A freed parameter.

        Returns
        -------
        int
            Its position in ``u`` (the last, for the parameter :meth:`free` added).

        Raises
        ------
        InvalidInputError
            ``param`` is not an unknown of this system (not freed: :meth:`free`).

        Examples
        --------
        >>> from sagedu import robots
        >>> from sagedu.systems import fk_system, ik_system
        >>> fk = fk_system(robots.marionet_crane(), np.full(6, 12.0)).free("L0_1")
        >>> fk.parameter_index("L0_1") == fk.n_unknowns - 1
        True
        """
        return self.index(param)


def _compiled(system: System, u, bk) -> bool:
    """Whether a float64 evaluation at ``u`` runs compiled (:mod:`sagedu.compiled`)."""
    return ((bk is None or bk is FLOAT) and type(u) is np.ndarray and u.dtype == np.float64
            and u.shape == (system.n_unknowns,) and jit.enabled())

"""Square systems F(u) = 0 for the IK and the FK, with named unknowns.

A :class:`System` is a :class:`~sagedu.kinematics.Layout` (which quantities are unknown, in
which order) together with the values of everything else (the fixed pose coordinates, lengths,
forces, angles). It evaluates the residual, the Jacobian and the higher derivatives needed by the
certificates, in any backend (float64, mpmath, arb), from the unknown vector ``u``.

* :func:`ik_system` -- the IK at a pose (paper section III): ``u = (L0, Fx, Fz)``.
  For ``n > 6`` cables the IK is underdetermined; ``fixed_lengths`` supplies the ``n - 6``
  extra conditions (chosen lengths). For ``n < 6``, ``free`` names ``6 - n`` pose coordinates
  that become unknowns (with the angles ``alpha`` and eq. 3).
* :func:`fk_system` -- the FK at given L0 (section IV): ``u = (X, Fx, Fz, alpha)``, 3n + 6.
* :meth:`System.free` -- one more unknown (a pose coordinate or one ``L0_i``), for
  continuation and fold location.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .backend import FLOAT, Backend, backend_of
from .errors import InvalidInputError
from .kinematics import (
    BLOCKS,
    FK_LAYOUT,
    Layout,
    cable_angles,
    hessian_entries,
    jacobian,
    pose_coordinates,
    residual,
)
from .pose import COORDINATES, Pose
from .robot import Robot

__all__ = ["System", "ik_system", "fk_system", "parameter_name", "state_value"]


def _arb_prec() -> int:
    import flint

    return flint.ctx.prec


def parameter_name(param) -> str:
    """Canonical name of a continuation parameter: ``"x"`` ... ``"yaw"`` or ``"L0_3"``."""
    if isinstance(param, tuple):
        return f"{param[0]}_{param[1] + 1}"
    return str(param)


def state_value(state: dict, name: str) -> float:
    """One cable quantity of a state dict, by its unknown's name.

    Parameters
    ----------
    state : dict
        ``L0``, ``Fx``, ``Fz``, ``alpha`` arrays (as :meth:`System.state` gives).
    name : str
        ``"L0_1"``, ``"Fx_3"`` ... (cables numbered from 1).

    Returns
    -------
    float

    Examples
    --------
    >>> state_value({"L0": [10.0, 12.5]}, "L0_2")
    12.5
    """
    block, _, index = name.rpartition("_")
    return float(state[block][int(index) - 1])


def _parse_parameter(param, n: int):
    """``"x"`` -> ("pose", 0); ``"L0_1"`` or ("L0", 0) -> ("L0", 0)."""
    if isinstance(param, tuple):
        name, i = param
    else:
        text = str(param)
        if text in COORDINATES:
            return "pose", COORDINATES.index(text)
        if text.endswith("_g") and text[:-2] in COORDINATES:
            return "pose", COORDINATES.index(text[:-2])
        if "_" not in text:
            raise InvalidInputError(
                f"{text!r} is not a parameter: expected a pose coordinate "
                f"({', '.join(COORDINATES)}) or a cable quantity like 'L0_1'"
            )
        name, _, idx = text.rpartition("_")
        try:
            i = int(idx) - 1
        except ValueError:
            raise InvalidInputError(f"{text!r} is not a parameter") from None
    if name not in BLOCKS or not 0 <= i < n:
        raise InvalidInputError(f"{param!r} is not a cable quantity of a {n}-cable robot")
    return name, i


@dataclass(frozen=True, eq=False)
class System:
    """A system of the kinematic equations with some quantities unknown.

    Attributes
    ----------
    robot : Robot
    layout : Layout
        Unknowns and equations (see :mod:`sagedu.kinematics`).
    q : array (6,)
        Pose coordinates; those in ``layout.pose_unknowns`` are overwritten by ``u``.
    L0, Fx, Fz, alpha : arrays (n,)
        Cable quantities; those in ``layout.blocks`` / ``layout.extra`` come from ``u``.
    kind : str
        ``"IK"`` or ``"FK"`` (what the system solves for; used in reports).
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
    #: the fixed pose coordinates as written (exact, :mod:`sagedu.exact`); mpmath and arb
    #: evaluations convert these, not the float64 ``q``
    q_exact: np.ndarray | None = field(default=None, repr=False, compare=False)
    #: the fixed rest lengths as written (FK lengths, chosen lengths of the IK), likewise
    L0_exact: np.ndarray | None = field(default=None, repr=False, compare=False)

    # ------------------------------------------------------------- shape
    @property
    def n_unknowns(self) -> int:
        return self.layout.n_unknowns(self.robot.n)

    @property
    def n_equations(self) -> int:
        return self.layout.n_equations(self.robot.n)

    @property
    def is_square(self) -> bool:
        return self.n_unknowns == self.n_equations

    @property
    def names(self) -> list[str]:
        """Names of the unknowns, in order (``L0_1``, ..., ``x_g``, ...)."""
        return self.layout.unknown_names(self.robot.n)

    @property
    def equation_names(self) -> list[str]:
        return self.layout.equation_names(self.robot.n)

    def index(self, name) -> int:
        """Position of an unknown in ``u`` (``"Fx_2"``, ``"x"``, ``("L0", 0)`` ...)."""
        key = parameter_name(name)
        names = self.names
        alias = key + "_g" if key in ("x", "y", "z") else key
        for k in (key, alias):
            if k in names:
                return names.index(k)
        raise InvalidInputError(f"{name!r} is not an unknown of this system ({', '.join(names)})")

    # ------------------------------------------------------------- packing
    def _slices(self):
        hit = self._cache.get("slices")
        if hit is None:
            n, k = self.robot.n, len(self.layout.pose_unknowns)
            hit = {b: slice(k + j * n, k + (j + 1) * n) for j, b in enumerate(self.layout.blocks)}
            self._cache["slices"] = hit
        return hit

    def unpack(self, u, bk: Backend | None = None):
        """Full ``(q, L0, Fx, Fz, alpha)`` with the unknowns taken from ``u``."""
        bk = bk or backend_of(u)
        u = bk.asarray(u)
        if u.shape != (self.n_unknowns,):
            raise InvalidInputError(
                f"the unknown vector must have {self.n_unknowns} values, got shape {u.shape}"
            )
        q = self._q(bk).copy()
        for j, c in enumerate(self.layout.pose_unknowns):
            q[COORDINATES.index(c)] = u[j]
        slices = self._slices()
        full = {b: (u[slices[b]] if b in slices else self._fixed(b, bk)).copy()
                for b in BLOCKS}
        base = len(self.layout.pose_unknowns) + len(self.layout.blocks) * self.robot.n
        for e, (b, i) in enumerate(self.layout.extra):
            full[b][i] = u[base + e]
        if self.kind == "IK" and "alpha" not in self.layout.blocks:
            # alpha follows from the pose (eq. 3), computed at the working precision so that
            # a 50-digit solution is a solution of the exact IK, not of rounded angles
            full["alpha"] = self._fixed_pose_values(bk)[0] if not self.layout.pose_unknowns \
                else cable_angles(self.robot, q, bk)
        return q, full["L0"], full["Fx"], full["Fz"], full["alpha"]

    def _fixed(self, b: str, bk: Backend) -> np.ndarray:
        """A fixed per-cable block in ``bk`` (the exact lengths for mpmath and arb)."""
        if b != "L0" or bk.name == "float" or self.L0_exact is None:
            return bk.asarray(getattr(self, b))
        import mpmath

        key = ("L0", bk.name, mpmath.mp.prec if bk.name == "mpmath" else _arb_prec())
        hit = self._cache.get(key)
        if hit is None:
            from .exact import to_backend

            hit = to_backend(self.L0_exact, bk)
            self._cache[key] = hit
        return hit

    def _q(self, bk: Backend) -> np.ndarray:
        """The fixed pose coordinates in ``bk``: the exact ones converted at the working
        precision (mpmath, arb), the float64 ones otherwise."""
        if bk.name == "float" or self.q_exact is None:
            return bk.asarray(self.q)
        import mpmath

        key = ("q", bk.name, mpmath.mp.prec if bk.name == "mpmath" else _arb_prec())
        hit = self._cache.get(key)
        if hit is None:
            from .exact import to_backend

            hit = to_backend(self.q_exact, bk)
            self._cache[key] = hit
        return hit

    def _fixed_pose_values(self, bk: Backend):
        """``(alpha, (d, r))`` at the fixed pose, cached per backend and precision."""
        import mpmath

        from .kinematics import cable_geometry

        key = ("pose", bk.name, mpmath.mp.prec if bk.name == "mpmath" else 0,
               _arb_prec() if bk.name == "arb" else 0)
        hit = self._cache.get(key)
        if hit is None:
            q = self._q(bk)
            geo = cable_geometry(self.robot, q, bk)
            hit = (bk.atan2(geo[0][:, 1], geo[0][:, 0]), geo)
            self._cache[key] = hit
        return hit

    def pack(self, q=None, L0=None, Fx=None, Fz=None, alpha=None) -> np.ndarray:
        """The unknown vector from full quantities (missing ones taken from the system)."""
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

    def state(self, u) -> dict:
        """The full state at ``u`` as a dict of float arrays (for reports and plots)."""
        q, L0, Fx, Fz, alpha = (FLOAT.asarray(a) for a in self.unpack(u))
        return {"pose": q, "L0": L0, "Fx": Fx, "Fz": Fz, "alpha": alpha}

    # ------------------------------------------------------------- evaluation
    def residual(self, u, bk: Backend | None = None) -> np.ndarray:
        bk = bk or backend_of(u)
        geo = None if self.layout.pose_unknowns else self._fixed_pose_values(bk)[1]
        return residual(self.robot, self.layout, *self.unpack(u, bk), bk, geometry=geo)

    def jacobian(self, u, bk: Backend | None = None, wrt: str = "pose") -> np.ndarray:
        bk = bk or backend_of(u)
        return jacobian(self.robot, self.layout, *self.unpack(u, bk), bk, wrt=wrt)

    def derivatives(self, u, order: int, bk: Backend | None = None):
        """Sparse ``order``-th derivatives ``(rows, cols, vals)``, see ``hessian_entries``."""
        bk = bk or backend_of(u)
        return hessian_entries(self.robot, self.layout, *self.unpack(u, bk), bk, order=order)

    # ------------------------------------------------------------- scales
    @property
    def positive(self) -> np.ndarray:
        """Indices of unknowns that must stay > 0 (every ``L0`` and ``Fx``)."""
        hit = self._cache.get("positive")
        if hit is None:
            hit = np.array([k for k, s in enumerate(self.names)
                            if s.startswith(("L0_", "Fx_"))], int)
            self._cache["positive"] = hit
        return hit

    def unknown_scale(self, u) -> np.ndarray:
        """Natural size of each unknown (:meth:`sagedu.kinematics.Layout.unknown_scale`)."""
        _, L0, Fx, Fz, _ = (FLOAT.asarray(a) for a in self.unpack(u))
        return self.layout.unknown_scale(L0, Fx, Fz)

    @property
    def equation_scale(self) -> np.ndarray:
        """m for the geometric rows, the platform weight for the static ones."""
        return self.layout.equation_scale(self.robot.weight, self.robot.n)

    # ------------------------------------------------------------- derived systems
    def with_values(self, **values) -> System:
        """A copy with fixed values changed: pose coordinates by name (``x=1.2``), or
        ``L0=array``, or a single length ``L0_1=10.4``."""
        q = np.array(self.q, dtype=object if self.q.dtype == object else float)
        q_exact = None if self.q_exact is None else self.q_exact.copy()
        L0_exact = None if self.L0_exact is None else self.L0_exact.copy()
        arrays = {b: np.array(getattr(self, b), dtype=getattr(self, b).dtype) for b in BLOCKS}
        for key, value in values.items():
            if key in COORDINATES:
                q[COORDINATES.index(key)] = value
                if q_exact is not None:
                    from .exact import to_exact

                    q_exact[COORDINATES.index(key)] = to_exact(value, key)
            elif key in BLOCKS:
                arrays[key] = np.asarray(value, dtype=arrays[key].dtype)
                if key == "L0" and L0_exact is not None:
                    from .exact import exact_array

                    L0_exact = exact_array(value, "L0")
            else:
                name, i = _parse_parameter(key, self.robot.n)
                arrays[name][i] = value
                if name == "L0" and L0_exact is not None:
                    from .exact import to_exact

                    L0_exact[i] = to_exact(value, key)
        if self.kind == "IK" and "alpha" not in self.layout.blocks:
            arrays["alpha"] = cable_angles(self.robot, q, backend_of(q))
        return replace(self, q=q, _cache={}, q_exact=q_exact, L0_exact=L0_exact, **arrays)

    def canonical(self, u) -> np.ndarray:
        """``u`` with its angles brought to one representation of each rotation.

        Roll-pitch-yaw angles that differ by whole turns, or by the symmetry
        ``(roll, pitch, yaw) -> (roll + pi, pi - pitch, yaw + pi)``, describe the same pose; so
        do cable angles ``alpha`` that differ by whole turns. Canonical: roll and yaw in
        ``(-pi, pi]``, pitch in ``[-pi/2, pi/2]``, alpha in ``(-pi, pi]`` (when only some
        angles are unknowns, each is only brought into ``(-pi, pi]``).
        """
        from .pose import angles_from_rotation, rotation_matrix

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

    def parameter_value(self, param):
        kind, i = _parse_parameter(param, self.robot.n)
        return self.q[i] if kind == "pose" else getattr(self, kind)[i]

    def free(self, param) -> System:
        """The system with ``param`` (a pose coordinate or ``L0_i`` ...) as an extra unknown.

        Freeing a pose coordinate of an IK system also makes ``alpha`` unknown, with the
        equations ``E_alpha`` (eq. 3): the angles then move with the pose (paper section III.A.2,
        system G).
        """
        kind, i = _parse_parameter(param, self.robot.n)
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
        return replace(self, layout=new, _cache={})

    def parameter_index(self, param) -> int:
        """Column of a freed parameter in ``u``."""
        return self.index(param)


def exact_coordinates(pose) -> np.ndarray:
    """The 6 pose coordinates as written (exact numbers, :mod:`sagedu.exact`).

    Parameters
    ----------
    pose : Pose or sequence of 3 or 6 numbers (floats, decimal strings, Decimal, Fraction,
        mpmath numbers)

    Returns
    -------
    ndarray (6,) of objects
    """
    from .exact import exact_array

    if isinstance(pose, Pose):
        return pose.exact.copy()
    q = list(np.asarray(pose, dtype=object).ravel())
    if len(q) == 3:
        q += [0, 0, 0]
    if len(q) != 6:
        raise InvalidInputError("a pose is a sagedu.Pose or 6 coordinates (x, y, z, roll, "
                                "pitch, yaw)")
    return exact_array(q, "pose")


def ik_system(robot: Robot, pose, fixed_lengths: dict | None = None, free=()) -> System:
    """The IK system at ``pose``: unknowns ``(L0, Fx, Fz)``, equations ``(E_I, E_s)``.

    Parameters
    ----------
    robot : Robot
    pose : Pose or 6 coordinates
    fixed_lengths : dict {cable index (0-based): L0}, optional
        For ``n > 6``: the ``n - 6`` extra conditions that make the IK square. Those lengths
        are then given, not unknown (the documented choice of sagedu; the tension distribution
        follows from the equations).
    free : sequence of pose coordinate names
        For ``n < 6``: the ``6 - n`` pose coordinates that become unknowns.
    """
    n = robot.n
    bk = backend_of(pose.coordinates if isinstance(pose, Pose) else pose)
    q = pose_coordinates(bk, pose)
    from .kinematics import cable_geometry
    from .robot import check_pose_below_anchors

    check_pose_below_anchors(robot, np.vectorize(float, otypes=[float])(
        cable_geometry(robot, q, bk)[0][:, 2]))
    alpha = cable_angles(robot, q, bk)
    zeros = np.zeros(n)
    L0 = np.ones(n)
    fixed_lengths = dict(fixed_lengths or {})
    for i, value in fixed_lengths.items():
        if not 0 <= int(i) < n:
            raise InvalidInputError(f"fixed_lengths names cable {i}, the robot has {n}")
        if not np.isfinite(value) or value <= 0:
            raise InvalidInputError(f"fixed length of cable {int(i) + 1} must be > 0")
        L0[int(i)] = value
    from .exact import to_exact

    L0_exact = np.array([to_exact(fixed_lengths.get(i, 1)) if i in fixed_lengths else
                         to_exact(1) for i in range(n)], dtype=object) if fixed_lengths else None
    sys = System(robot, Layout((), ("L0", "Fx", "Fz")), q, L0, zeros, zeros.copy(), alpha, "IK",
                 q_exact=exact_coordinates(pose), L0_exact=L0_exact)
    if fixed_lengths:
        # the chosen lengths leave the L0 block: keep the others as single unknowns
        keep = [i for i in range(n) if i not in fixed_lengths]
        sys = replace(sys, layout=Layout((), ("Fx", "Fz"), tuple(("L0", i) for i in keep)))
    for c in free:
        sys = sys.free(c)
    if not sys.is_square:
        hint = ""
        if n > 6:
            hint = f": give {n - 6} lengths with fixed_lengths"
        elif n < 6:
            hint = f": free {6 - n} pose coordinates with free=..."
        raise InvalidInputError(
            f"the IK of a {n}-cable robot has {sys.n_equations} equations and "
            f"{sys.n_unknowns} unknowns{hint}"
        )
    return sys


def ik_system_underdetermined(robot: Robot, pose) -> System:
    """The IK at ``pose`` with every ``L0`` unknown, square or not (``n > 6``: more unknowns
    than equations), for continuation along the solution manifold."""
    bk = backend_of(pose.coordinates if isinstance(pose, Pose) else pose)
    q = pose_coordinates(bk, pose)
    n = robot.n
    return System(robot, Layout((), ("L0", "Fx", "Fz")), q, np.ones(n), np.zeros(n),
                  np.zeros(n), cable_angles(robot, q, bk), "IK", q_exact=exact_coordinates(pose))


def fk_system(robot: Robot, L0) -> System:
    """The FK system at lengths ``L0``: unknowns ``(X, Fx, Fz, alpha)``, 3n + 6 equations."""
    n = robot.n
    bk = backend_of(L0)
    L0a = bk.asarray(L0)
    if L0a.shape != (n,):
        raise InvalidInputError(f"L0 must have {n} values (one per cable), got shape {L0a.shape}")
    vals = np.vectorize(float, otypes=[float])(L0a)
    if not np.isfinite(vals).all():
        raise InvalidInputError("L0 has a non-finite value")
    if (vals <= 0).any():
        raise InvalidInputError("L0 must be > 0 for every cable")
    zeros = np.zeros(n)
    from .exact import exact_array

    return System(robot, FK_LAYOUT, np.zeros(6), L0a, zeros, zeros.copy(), zeros.copy(), "FK",
                  L0_exact=exact_array(np.asarray(L0, dtype=object).ravel(), "L0"))

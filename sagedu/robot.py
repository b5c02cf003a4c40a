"""Robot geometry and cable data, read from TOML or JSON files.

File format (TOML; JSON with the same keys is accepted)::

    name = "marionet-crane"
    g = 9.81                           # optional, default 9.81
    [platform]
    mass = 100.0                       # kg
    center_of_mass = [0.0, 0.0, 0.0]   # platform frame, optional
    [cable]                            # defaults for every cable
    EA = 1256637.0614359172            # N
    mu = 0.079                         # kg/m
    max_length = 25.0                  # m, optional
    [[cables]]                         # one entry per cable, in order; may override EA, mu
    A = [-3.259, -0.475, 8.826]        # base anchor, world frame, m
    B = [-0.10, -0.93, -0.03]          # attachment, platform frame, m

``suspended = false`` at the top level lifts the check that every anchor is above its
attachment point (the Irvine frame of eq. 2 assumes B below A, paper section II).
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass, field
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from .cable import G
from .errors import InvalidInputError, InvalidRobotError

__all__ = ["Robot"]

_TOP_KEYS = {"name", "g", "platform", "cable", "cables", "suspended", "description"}
_CABLE_KEYS = {"A", "B", "EA", "mu", "max_length", "name"}


@dataclass(frozen=True, eq=False)
class Robot:
    """A cable-driven parallel robot with ``n >= 3`` sagging cables.

    Attributes
    ----------
    A : (n, 3) array
        Winch exits, world frame, m.
    B : (n, 3) array
        Cable attachment points, platform frame, m.
    EA, mu : (n,) arrays
        Axial stiffness (N) and linear density (kg/m) of each cable.
    mass : float
        Platform mass, kg.
    center_of_mass : (3,) array
        Centre of mass C in the platform frame; poses give the world position of C.
    g : float
        Gravitational acceleration, m/s^2.
    max_length : float or None
        Longest usable unstretched cable length, m.
    """

    name: str
    A: np.ndarray
    B: np.ndarray
    EA: np.ndarray
    mu: np.ndarray
    mass: float
    center_of_mass: np.ndarray = field(default_factory=lambda: np.zeros(3))
    g: float = G
    max_length: float | None = None
    suspended: bool = True
    description: str = ""

    def __post_init__(self):
        # the data as written (decimals, fractions, exact constants), and their float64 values
        exact = {"A": _exact(self.A, "A"), "B": _exact(self.B, "B"),
                 "EA": _exact(self.EA, "EA"), "mu": _exact(self.mu, "mu"),
                 "center_of_mass": _exact(self.center_of_mass, "center_of_mass")}
        A = _array(exact["A"], "A", (-1, 3))
        B = _array(exact["B"], "B", (-1, 3))
        n = A.shape[0]
        if B.shape[0] != n:
            raise InvalidRobotError(f"{n} anchors A but {B.shape[0]} attachment points B")
        if n < 3:
            raise InvalidRobotError(f"a robot needs at least 3 cables, this one has {n}")
        if exact["EA"].shape == ():
            exact["EA"] = np.full(n, exact["EA"][()], dtype=object)
        if exact["mu"].shape == ():
            exact["mu"] = np.full(n, exact["mu"][()], dtype=object)
        EA = _per_cable(exact["EA"], "EA", n)
        mu = _per_cable(exact["mu"], "mu", n)
        c = _array(exact["center_of_mass"], "center_of_mass", (3,))
        for name, value in (("mass", self.mass), ("g", self.g)):
            if not _is_number(value) or not _finite_positive(value):
                raise InvalidRobotError(f"{name} must be a finite number > 0, got {value!r}")
            exact[name] = _exact(value, name)[()]
        if self.max_length is not None and (
            not _is_number(self.max_length) or not _finite_positive(self.max_length)
        ):
            raise InvalidRobotError(f"max_length must be > 0, got {self.max_length!r}")
        if self.suspended and not (A[:, 2] > (B[:, 2] - c[2]).max()).all():
            low = int(np.argmin(A[:, 2]))
            raise InvalidRobotError(
                f"anchor A{low + 1} (z = {A[low, 2]}) is not above the platform's attachment "
                "points even with the centre of mass at z = 0: the Irvine model here assumes "
                "a suspended robot (set suspended = false to allow it)"
            )
        for k, v in (("A", A), ("B", B), ("EA", EA), ("mu", mu), ("center_of_mass", c)):
            v.setflags(write=False)
            object.__setattr__(self, k, v)
        from .exact import to_exact, to_float

        object.__setattr__(self, "mass", to_float(exact["mass"]))
        object.__setattr__(self, "g", to_float(exact["g"]))
        if self.max_length is not None:
            object.__setattr__(self, "max_length", to_float(to_exact(self.max_length)))
        object.__setattr__(self, "_exact", exact)
        object.__setattr__(self, "_numbers", {})

    @property
    def exact(self) -> dict:
        """The data as written: ``A``, ``B``, ``EA``, ``mu``, ``center_of_mass`` (object
        arrays) and ``mass``, ``g``, as :class:`fractions.Fraction` (or SymPy expressions for
        irrational constants); see :mod:`sagedu.exact`."""
        return self._exact

    def numbers(self, bk) -> SimpleNamespace:
        """The robot's data as numbers of the backend ``bk``, converted from the exact data.

        Attributes ``A``, ``B_rel`` (``B - center_of_mass``), ``EA``, ``mu``, ``g``, ``w``
        (``mu g``) and ``weight`` (``m g``). float64: the float attributes (one rounding of
        each datum, what the fast paths use); mpmath: every datum (and the exact products
        ``B - c``, ``mu g``, ``m g``) rounded once at the working precision; arb: balls that
        contain the exact values. Cached per backend and precision.
        """
        import mpmath

        if bk.name == "float":
            key = ("float", 0)
        elif bk.name == "mpmath":
            key = ("mpmath", mpmath.mp.prec)
        else:
            import flint

            key = ("arb", flint.ctx.prec)
        hit = self._numbers.get(key)
        if hit is not None:
            return hit
        if bk.name == "float":
            hit = SimpleNamespace(A=self.A, B_rel=self.B_rel, EA=self.EA, mu=self.mu, g=self.g,
                                  w=self.mu * self.g, weight=self.weight)
        else:
            from .exact import to_backend

            e = self._exact
            g = e["g"]
            hit = SimpleNamespace(
                A=to_backend(e["A"], bk), B_rel=to_backend(e["B"] - e["center_of_mass"], bk),
                EA=to_backend(e["EA"], bk), mu=to_backend(e["mu"], bk),
                g=to_backend(g, bk)[()], w=to_backend(e["mu"] * g, bk),
                weight=to_backend(e["mass"] * g, bk)[()])
        self._numbers[key] = hit
        return hit

    # -------------------------------------------------------------- derived
    @property
    def n(self) -> int:
        """Number of cables."""
        return self.A.shape[0]

    @property
    def B_rel(self) -> np.ndarray:
        """Attachment points relative to the centre of mass, platform frame (``b - c``)."""
        return self.B - self.center_of_mass

    @property
    def w(self) -> np.ndarray:
        """Cable weights per unit unstretched length ``mu g``, N/m."""
        return self.mu * self.g

    @property
    def weight(self) -> float:
        """Platform weight ``m g``, N."""
        return self.mass * self.g

    # -------------------------------------------------------------- files
    @classmethod
    def from_dict(cls, data: dict, source: str = "robot") -> Robot:
        """Build a robot from the dictionary of a robot file (see the module docstring)."""
        if not isinstance(data, dict):
            raise InvalidRobotError(f"{source}: the top level must be a table")
        unknown = set(data) - _TOP_KEYS
        if unknown:
            raise InvalidRobotError(f"{source}: unknown key(s) {sorted(unknown)}")
        platform = data.get("platform")
        if not isinstance(platform, dict) or "mass" not in platform:
            raise InvalidRobotError(f"{source}: [platform] with a mass is required")
        extra = set(platform) - {"mass", "center_of_mass"}
        if extra:
            raise InvalidRobotError(f"{source}: unknown key(s) in [platform]: {sorted(extra)}")
        defaults = data.get("cable", {})
        if not isinstance(defaults, dict):
            raise InvalidRobotError(f"{source}: [cable] must be a table")
        extra = set(defaults) - {"EA", "mu", "max_length"}
        if extra:
            raise InvalidRobotError(f"{source}: unknown key(s) in [cable]: {sorted(extra)}")
        cables = data.get("cables")
        if not isinstance(cables, list) or not cables:
            raise InvalidRobotError(f"{source}: at least one [[cables]] entry is required")
        A, B, EA, mu = [], [], [], []
        for i, c in enumerate(cables, start=1):
            if not isinstance(c, dict):
                raise InvalidRobotError(f"{source}: cable {i} must be a table")
            extra = set(c) - _CABLE_KEYS
            if extra:
                raise InvalidRobotError(f"{source}: cable {i}: unknown key(s) {sorted(extra)}")
            for key in ("A", "B"):
                if key not in c:
                    raise InvalidRobotError(f"{source}: cable {i} has no {key}")
            A.append(_point(c["A"], f"{source}: cable {i}: A"))
            B.append(_point(c["B"], f"{source}: cable {i}: B"))
            for key, out in (("EA", EA), ("mu", mu)):
                value = c.get(key, defaults.get(key))
                if value is None:
                    raise InvalidRobotError(f"{source}: cable {i}: {key} is not given")
                out.append(_positive(value, f"{source}: cable {i}: {key}"))
        try:
            return cls(
                name=str(data.get("name", Path(source).stem)),
                A=np.array(A),
                B=np.array(B),
                EA=np.array(EA),
                mu=np.array(mu),
                mass=_positive(platform["mass"], f"{source}: platform mass"),
                center_of_mass=np.array(
                    _point(platform.get("center_of_mass", [0.0, 0.0, 0.0]),
                           f"{source}: center_of_mass")
                ),
                g=_positive(data.get("g", G), f"{source}: g"),
                max_length=(None if defaults.get("max_length") is None
                            else _positive(defaults["max_length"], f"{source}: max_length")),
                suspended=bool(data.get("suspended", True)),
                description=str(data.get("description", "")),
            )
        except InvalidRobotError as exc:
            raise InvalidRobotError(f"{source}: {exc}") from None

    @classmethod
    def from_file(cls, path) -> Robot:
        """Read a robot from a ``.toml`` or ``.json`` file."""
        path = Path(path)
        try:
            text = path.read_bytes()
        except OSError as exc:
            raise InvalidRobotError(f"cannot read robot file {path}: {exc.strerror}") from None
        try:
            if path.suffix.lower() == ".json":
                data = json.loads(text, parse_float=Decimal)  # the decimals as written
            else:
                data = tomllib.loads(text.decode(), parse_float=Decimal)
        except (tomllib.TOMLDecodeError, json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise InvalidRobotError(f"{path}: not a valid robot file: {exc}") from None
        return cls.from_dict(data, source=str(path))

    def to_dict(self) -> dict:
        """The robot as the dictionary of a robot file (every cable's data written out)."""
        d = {
            "name": self.name,
            "g": self.g,
            "suspended": self.suspended,
            "platform": {"mass": self.mass, "center_of_mass": self.center_of_mass.tolist()},
            "cable": {} if self.max_length is None else {"max_length": self.max_length},
            "cables": [
                {"A": a.tolist(), "B": b.tolist(), "EA": float(ea), "mu": float(m)}
                for a, b, ea, m in zip(self.A, self.B, self.EA, self.mu, strict=True)
            ],
        }
        if self.description:
            d["description"] = self.description
        return d

    def to_toml(self) -> str:
        """The robot as a TOML robot file (the exact data written out, see
        :func:`sagedu.exact.exact_text`)."""
        from .exact import exact_text

        def num(x):
            return exact_text(x)

        def vec(v):
            return "[" + ", ".join(num(x) for x in v) + "]"

        e = self._exact
        lines = [f"name = {json.dumps(self.name)}"]
        if self.description:
            lines.append(f"description = {json.dumps(self.description)}")
        lines += [f"g = {num(e['g'])}", f"suspended = {str(self.suspended).lower()}", "",
                  "[platform]", f"mass = {num(e['mass'])}",
                  f"center_of_mass = {vec(e['center_of_mass'])}", ""]
        if self.max_length is not None:
            lines += ["[cable]", f"max_length = {self.max_length!r}", ""]
        for a, b, ea, m in zip(e["A"], e["B"], e["EA"], e["mu"], strict=True):
            lines += ["[[cables]]", f"A = {vec(a)}", f"B = {vec(b)}",
                      f"EA = {num(ea)}", f"mu = {num(m)}", ""]
        return "\n".join(lines)

    def describe(self) -> str:
        """A human-readable table of the robot."""
        out = [f"robot {self.name}: {self.n} cables, platform mass {self.mass:g} kg, "
               f"g = {self.g:g} m/s^2"]
        if self.description:
            out.append(self.description)
        out.append(f"centre of mass (platform frame): {np.array2string(self.center_of_mass)}")
        out.append("max cable length: " + ("none" if self.max_length is None
                                           else f"{self.max_length:g} m"))
        out.append(f"{'i':>3} {'A_x':>9} {'A_y':>9} {'A_z':>9}   {'B_x':>9} {'B_y':>9} "
                   f"{'B_z':>9}   {'EA (N)':>12} {'mu (kg/m)':>10}")
        for i in range(self.n):
            a, b = self.A[i], self.B[i]
            out.append(f"{i + 1:>3} {a[0]:9.4f} {a[1]:9.4f} {a[2]:9.4f}   {b[0]:9.4f} "
                       f"{b[1]:9.4f} {b[2]:9.4f}   {self.EA[i]:12.6g} {self.mu[i]:10.4g}")
        return "\n".join(out)

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, n={self.n}, mass={self.mass:g})"


def _is_number(x) -> bool:
    """A real number given as a number or as exact data (not a bool, not a container)."""
    if isinstance(x, bool):
        return False
    if isinstance(x, (int, float, Decimal, Fraction, str, np.integer, np.floating)):
        return True
    mod = type(x).__module__
    return mod.startswith(("mpmath", "sympy"))


def _finite_positive(x) -> bool:
    from .exact import to_exact, to_float

    try:
        v = to_float(to_exact(x))
    except InvalidInputError:
        return False
    return math.isfinite(v) and v > 0


def _exact(x, what) -> np.ndarray:
    from .exact import exact_array

    try:
        return exact_array(x, what)
    except InvalidInputError as exc:
        raise InvalidRobotError(str(exc)) from None
    except (TypeError, ValueError):
        raise InvalidRobotError(f"{what} must be numbers") from None


def _array(x, what, shape) -> np.ndarray:
    from .backend import FLOAT
    from .exact import to_backend

    try:
        a = to_backend(x, FLOAT)
    except (TypeError, ValueError, InvalidInputError):
        raise InvalidRobotError(f"{what} must be numbers") from None
    if shape == (-1, 3):
        if a.ndim != 2 or a.shape[1] != 3:
            raise InvalidRobotError(f"{what} must have shape (n, 3), got {a.shape}")
    elif a.shape != shape:
        raise InvalidRobotError(f"{what} must have shape {shape}, got {a.shape}")
    if not np.isfinite(a).all():
        raise InvalidRobotError(f"{what} has a non-finite value")
    return a


def _per_cable(x, what, n) -> np.ndarray:
    from .backend import FLOAT
    from .exact import to_backend

    a = to_backend(x, FLOAT)
    if a.shape == ():
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise InvalidRobotError(f"{what} must be one number or {n} numbers, got shape {a.shape}")
    if not np.isfinite(a).all() or (a <= 0).any():
        raise InvalidRobotError(f"{what} must be finite and > 0 for every cable")
    return a


def _point(x, what) -> list:
    if not isinstance(x, (list, tuple)) or len(x) != 3:
        raise InvalidRobotError(f"{what} must be a list of 3 numbers")
    out = []
    for v in x:
        if not _file_number(v) or not math.isfinite(v):
            raise InvalidRobotError(f"{what} must be 3 finite numbers, got {x!r}")
        out.append(v)
    return out


def _file_number(x) -> bool:
    # numbers of a robot file: TOML/JSON integers and floats, read as Decimal (the text kept)
    return not isinstance(x, bool) and isinstance(x, (int, float, Decimal, Fraction))


def _positive(x, what):
    if not _file_number(x) or not math.isfinite(x) or x <= 0:
        raise InvalidRobotError(f"{what} must be a finite number > 0, got {x!r}")
    return x


def check_pose_below_anchors(robot: Robot, d_z) -> None:
    """Raise if a cable's attachment is not below its anchor (suspended robots only)."""
    if not robot.suspended:
        return
    bad = [i for i, dz in enumerate(d_z) if not dz < 0]
    if bad:
        i = bad[0]
        raise InvalidInputError(
            f"the pose puts attachment B{i + 1} at or above its anchor A{i + 1} "
            f"(z_B - z_A = {float(d_z[i]):.6g} m): the model assumes a suspended robot"
        )


_ = InvalidInputError  # re-exported for check_pose_below_anchors users

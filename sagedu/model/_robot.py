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

``suspended = false`` (a boolean, not a string) at the top level lifts the check that every
anchor is above its attachment point (the Irvine frame of eq. 2 assumes B below A, paper
section II).

Two cables with the same anchor A *and* the same attachment B are one cable entered twice:
the statics could not tell how they share the load (``J_IK`` would be singular at every
pose), so that robot is rejected. Two cables sharing only their anchor are legal (winches
side by side) but degenerate: a :class:`DegenerateRobotWarning` says which.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import tomllib
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.errors import InvalidInputError, InvalidRobotError
from sagedu.model._constants import G
from sagedu.numbers._backend import Backend

__all__ = ["Robot", "DegenerateRobotWarning"]


class DegenerateRobotWarning(UserWarning):
    """A legal robot whose geometry is degenerate (for example two cables from one anchor).

    Examples
    --------
    >>> import warnings
    >>> A = [[2.0, 0.0, 5.0], [2.0, 0.0, 5.0], [-1.0, -1.7, 5.0]]
    >>> B = [[0.1, 0.0, 0.0], [-0.1, 0.0, 0.0], [0.0, 0.1, 0.0]]
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     robot = Robot("v", A=A, B=B, EA=np.full(3, 1e5), mu=np.full(3, 0.05), mass=10.0)
    >>> [w.category.__name__ for w in caught], str(caught[0].message).split(":")[0]
    (['DegenerateRobotWarning'], 'cables 1 and 2 share the anchor A = [2.0, 0.0, 5.0]')
    """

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
    suspended : bool
        Every anchor must be above the attachment points (the Irvine frame of eq. 2).
    name, description : str
        For messages and tables.

    The constructor also accepts one number for ``EA`` or ``mu``, shared by every cable.

    Raises
    ------
    InvalidRobotError
        Fewer than 3 cables, shapes that do not match, non-finite or non-positive data, or
        (``suspended``) an anchor that is not above the attachment points.

    Examples
    --------
    Three cables from a triangle of anchors, 5 m up, to one point of a 10 kg platform:

    >>> A = [[2.0, 0.0, 5.0], [-1.0, 1.7, 5.0], [-1.0, -1.7, 5.0]]
    >>> robot = Robot("tripod", A=A, B=np.zeros((3, 3)), EA=np.full(3, 1e5),
    ...               mu=np.full(3, 0.05), mass=10.0)
    >>> robot
    Robot('tripod', n=3, mass=10)
    >>> robot.w.tolist(), robot.weight
    ([0.4905, 0.4905, 0.4905], 98.10000000000001)
    """

    name: str
    A: Any  # array_like (n, 3): numbers or exact data (sagedu.numbers); a float array after init
    B: Any
    EA: Any
    mu: Any
    mass: float
    center_of_mass: Any = field(default_factory=lambda: np.zeros(3))
    g: float = G
    max_length: float | None = None
    suspended: bool = True
    # set by __post_init__: the data as written, and their conversions per backend
    _exact: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    _numbers: dict = field(default_factory=dict, init=False, repr=False, compare=False)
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
        if not isinstance(self.suspended, (bool, np.bool_)):
            raise InvalidRobotError(f"suspended must be true or false (a boolean), got "
                                    f"{self.suspended!r}")
        _check_distinct_cables(A, B)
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
        object.__setattr__(self, "suspended", bool(self.suspended))
        from sagedu.numbers._exact import to_exact, to_float

        object.__setattr__(self, "mass", to_float(exact["mass"]))
        object.__setattr__(self, "g", to_float(exact["g"]))
        if self.max_length is not None:
            object.__setattr__(self, "max_length", to_float(to_exact(self.max_length)))
        object.__setattr__(self, "_exact", exact)
        object.__setattr__(self, "_numbers", {})

    def __getstate__(self) -> dict:
        # the per-backend conversions are a cache (arb balls do not pickle): a pickled robot
        # (a Dask task, a cached notebook result) converts its exact data again when used
        return {**self.__dict__, "_numbers": {}}

    @property
    def exact(self) -> dict:
        """The data as written: ``A``, ``B``, ``EA``, ``mu``, ``center_of_mass`` (object
        arrays) and ``mass``, ``g``, as :class:`fractions.Fraction` (or SymPy expressions for
        irrational constants); see :mod:`sagedu.numbers`."""
        return self._exact

    def replace(self, **changes: Any) -> Robot:
        """A copy with some fields changed and the others' data as written kept.

        (:func:`dataclasses.replace` would read the data again from their float64 values,
        which are not the decimals of the robot file.)

        Parameters
        ----------
        **changes
            Fields of :class:`Robot` (``suspended=False``, ``B=...``).

        Returns
        -------
        Robot
            A new robot (this one is unchanged), its exact data those written for the fields
            not changed.

        Examples
        --------
        >>> from sagedu.model.robots import cogiro
        >>> free = cogiro().replace(suspended=False)
        >>> free.suspended, free.exact["A"][0, 0] == cogiro().exact["A"][0, 0]
        (False, True)
        """
        e = self._exact
        data = {k: e[k] for k in ("A", "B", "EA", "mu", "center_of_mass", "mass", "g")}
        return dataclasses.replace(self, **{**data, **changes})

    def numbers(self, bk: Backend) -> SimpleNamespace:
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
            from sagedu.numbers._exact import to_backend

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
        """Build a robot from the dictionary of a robot file (see the module docstring).

        Parameters
        ----------
        data : dict
            The parsed file: keys ``name``, ``g``, ``platform``, ``cable``, ``cables``,
            ``suspended``, ``description``.
        source : str, optional
            Where the data came from, for the messages (and the default name).

        Returns
        -------
        Robot
            With :attr:`exact` holding the decimals of ``data`` as written.

        Raises
        ------
        InvalidRobotError
            Unknown keys, a missing mass, cable, anchor, attachment, ``EA`` or ``mu``, or data
            the constructor rejects; the message starts with ``source``.

        Examples
        --------
        >>> data = {"platform": {"mass": 10.0}, "cable": {"EA": 1e5, "mu": 0.05},
        ...         "cables": [{"A": [2.0, 0.0, 5.0], "B": [0.0, 0.0, 0.0]},
        ...                    {"A": [-1.0, 1.7, 5.0], "B": [0.0, 0.0, 0.0]},
        ...                    {"A": [-1.0, -1.7, 5.0], "B": [0.0, 0.0, 0.0]}]}
        >>> Robot.from_dict(data, source="tripod.toml")
        Robot('tripod', n=3, mass=10)
        >>> Robot.from_dict({**data, "platform": {}}, source="tripod.toml")
        Traceback (most recent call last):
        ...
        sagedu.errors.InvalidRobotError: tripod.toml: [platform] with a mass is required
        """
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
        A: list[list[float]] = []
        B: list[list[float]] = []
        EA: list[float] = []
        mu: list[float] = []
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
        # checked here, each message naming the file once; what the constructor checks gets
        # the file name below
        mass = _positive(platform["mass"], f"{source}: platform mass")
        center = np.array(_point(platform.get("center_of_mass", [0.0, 0.0, 0.0]),
                                 f"{source}: center_of_mass"))
        g = _positive(data.get("g", G), f"{source}: g")
        max_length = (None if defaults.get("max_length") is None
                      else _positive(defaults["max_length"], f"{source}: max_length"))
        suspended = data.get("suspended", True)
        if not isinstance(suspended, bool):
            raise InvalidRobotError(f"{source}: suspended must be true or false (a boolean, "
                                    f"not {type(suspended).__name__} {suspended!r})")
        try:
            return cls(
                name=str(data.get("name", Path(source).stem)),
                A=np.array(A),
                B=np.array(B),
                EA=np.array(EA),
                mu=np.array(mu),
                mass=mass,
                center_of_mass=center,
                g=g,
                max_length=max_length,
                suspended=suspended,
                description=str(data.get("description", "")),
            )
        except InvalidRobotError as exc:
            raise InvalidRobotError(f"{source}: {exc}") from None

    @classmethod
    def from_file(cls, path: str | os.PathLike[str]) -> Robot:
        """Read a robot from a ``.toml`` or ``.json`` file.

        Parameters
        ----------
        path : str or os.PathLike
            JSON if the name ends in ``.json``, TOML otherwise.

        Returns
        -------
        Robot
            As :meth:`from_dict` builds it from the parsed file.

        Raises
        ------
        InvalidRobotError
            The file cannot be read or parsed, or :meth:`from_dict` rejects its content.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> from sagedu.model.robots import marionet_crane
        >>> with tempfile.TemporaryDirectory() as tmp:
        ...     path = pathlib.Path(tmp) / "crane.toml"
        ...     _ = path.write_text(marionet_crane().to_toml())
        ...     robot = Robot.from_file(path)
        >>> robot.n, bool((robot.A == marionet_crane().A).all())
        (6, True)
        >>> Robot.from_file("no-such-robot.toml")
        Traceback (most recent call last):
        ...
        sagedu.errors.InvalidRobotError: cannot read robot file no-such-robot.toml: ...
        """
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
        """The robot as the dictionary of a robot file (every cable's data written out).

        Returns
        -------
        dict
            JSON-serialisable; :meth:`from_dict` reads it back.

        Examples
        --------
        >>> from sagedu.model.robots import marionet_crane
        >>> d = marionet_crane().to_dict()
        >>> d["cables"][0]["A"], d["cables"][0]["mu"]
        ([-3.259, -0.475, 8.826], 0.079)
        >>> Robot.from_dict(d).to_dict() == d
        True
        """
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
        """The robot as a TOML robot file.

        Returns
        -------
        str
            Every number written with ``repr``, so that reading it back is exact.

        Examples
        --------
        >>> import tomllib
        >>> from sagedu.model.robots import cogiro
        >>> robot = cogiro()
        >>> again = Robot.from_dict(tomllib.loads(robot.to_toml()))
        >>> again.to_dict() == robot.to_dict()
        True
        """
        from sagedu.numbers._exact import exact_text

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
        """A human-readable table of the robot.

        Returns
        -------
        str
            A header, then one line per cable: ``A`` (world frame), ``B`` (platform frame),
            ``EA`` and ``mu``.

        Examples
        --------
        >>> from sagedu.model.robots import marionet_crane
        >>> print(marionet_crane().describe().splitlines()[0])
        robot marionet-crane: 6 cables, platform mass 100 kg, g = 9.81 m/s^2
        """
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


def _check_distinct_cables(A: np.ndarray, B: np.ndarray) -> None:
    """A cable entered twice is an error; two cables from one anchor a warning (module
    docstring)."""
    n = len(A)
    for i in range(n):
        for j in range(i + 1, n):
            if (A[i] == A[j]).all() and (B[i] == B[j]).all():
                raise InvalidRobotError(
                    f"cables {i + 1} and {j + 1} are the same cable (same A and B): the "
                    "statics cannot tell how they share the load (J_IK singular at every "
                    "pose); enter it once")
            if (A[i] == A[j]).all():
                warnings.warn(f"cables {i + 1} and {j + 1} share the anchor A = "
                              f"{A[i].tolist()}: legal, but the robot is degenerate (fewer "
                              "independent wrenches near that anchor)", DegenerateRobotWarning,
                              stacklevel=4)


def _is_number(x) -> bool:
    """A real number given as a number or as exact data (not a bool, not a container)."""
    if isinstance(x, bool):
        return False
    if isinstance(x, (int, float, Decimal, Fraction, str, np.integer, np.floating)):
        return True
    mod = type(x).__module__
    return mod.startswith(("mpmath", "sympy"))


def _finite_positive(x) -> bool:
    from sagedu.numbers._exact import to_exact, to_float

    try:
        v = to_float(to_exact(x))
    except InvalidInputError:
        return False
    return math.isfinite(v) and v > 0


def _exact(x, what) -> np.ndarray:
    from sagedu.numbers._exact import exact_array

    try:
        return exact_array(x, what)
    except InvalidInputError as exc:
        raise InvalidRobotError(str(exc)) from None
    except (TypeError, ValueError):
        raise InvalidRobotError(f"{what} must be numbers") from None


def _array(x, what, shape) -> np.ndarray:
    from sagedu.numbers._backend import FLOAT
    from sagedu.numbers._exact import to_backend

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
    from sagedu.numbers._backend import FLOAT
    from sagedu.numbers._exact import to_backend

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


@shared_docs
def check_pose_below_anchors(robot: Robot, d_z: Sequence[Any] | np.ndarray) -> None:
    """Raise if a cable's attachment is not below its anchor (suspended robots only).

    Parameters
    ----------
    {robot}
    d_z : sequence of numbers
        ``z(B_i) - z(A_i)`` for each cable, m (the z component of ``A_i B_i``).

    Raises
    ------
    InvalidInputError
        ``robot.suspended`` and some ``d_z >= 0`` (the first such cable is named).

    Examples
    --------
    >>> from sagedu.model.robots import marionet_crane
    >>> check_pose_below_anchors(marionet_crane(), [-1.0] * 5 + [0.5])
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: the pose puts attachment B6 at or above its anchor A6 ...
    """
    if not robot.suspended:
        return
    bad = [i for i, dz in enumerate(d_z) if not dz < 0]
    if bad:
        i = bad[0]
        raise InvalidInputError(
            f"the pose puts attachment B{i + 1} at or above its anchor A{i + 1} "
            f"(z_B - z_A = {float(d_z[i]):.6g} m): the model assumes a suspended robot"
        )


"""Preset robots of the paper, shipped as robot files in ``sagedu/data``.

* :func:`marionet_crane` -- MARIONET-CRANE, paper Table I, section III.A.2.
* :func:`cogiro` -- COGIRO, paper Table II, section IV.A.
* :func:`symmetric_six` -- the symmetric 6-cable robot of section III.A.1.

Each file states which of its numbers come from the paper and which are assumptions.
"""

from __future__ import annotations

import math
import os
from importlib import resources
from pathlib import Path

import numpy as np

from sagedu.errors import UnknownPresetError
from sagedu.model._robot import Robot

__all__ = ["PRESETS", "marionet_crane", "cogiro", "symmetric_six", "preset", "load"]

#: EA of the cable assumed throughout (E = 100 GPa on a 4 mm diameter), N.
CABLE_EA = 4e5 * math.pi
#: Linear density of that cable, kg/m.
CABLE_MU = 0.079


def _data(name: str) -> Robot:
    ref = resources.files("sagedu") / "data" / f"{name}.toml"
    with resources.as_file(ref) as path:
        return Robot.from_file(path)


def marionet_crane() -> Robot:
    """MARIONET-CRANE (paper Table I); cable and mass data as documented in its file.

    Returns
    -------
    Robot
        6 cables, ``sagedu/data/marionet-crane.toml``.

    Examples
    --------
    >>> robot = marionet_crane()
    >>> robot.n, robot.A[0].tolist()
    (6, [-3.259, -0.475, 8.826])
    """
    return _data("marionet-crane")


def cogiro() -> Robot:
    """COGIRO (paper Table II); cable, mass and centre of mass are assumptions (see file).

    Returns
    -------
    Robot
        8 cables, ``sagedu/data/cogiro.toml``.

    Examples
    --------
    >>> robot = cogiro()
    >>> robot.n, robot.suspended
    (8, True)
    """
    return _data("cogiro")


def symmetric_six(
    radius_A: float = 5.0,
    radius_B: float = 0.5,
    height_A: float = 8.0,
    phase_B: float = 0.0,
    mass: float = 100.0,
    EA: float = CABLE_EA,
    mu: float = CABLE_MU,
) -> Robot:
    """The symmetric 6-cable robot of paper section III.A.1.

    The anchors ``A_i`` are evenly spaced on a horizontal circle of radius ``radius_A`` at
    height ``height_A`` centred on the z axis; the attachments ``B_i`` on a circle of radius
    ``radius_B`` in the platform's ``z = 0`` plane, centred on the platform origin (the centre
    of mass), turned by ``phase_B`` radians. With ``phase_B = 0`` every cable plane contains the
    z axis; with the platform on that axis and ``R = I``, the six equal cables' tangents at
    ``B_i`` meet at one point of the axis and ``J`` has rank 3 (paper [23]).

    Parameters
    ----------
    radius_A, radius_B : float
        Radii of the anchor and attachment circles, m.
    height_A : float
        Height of the anchors, m.
    phase_B : float
        Turn of the attachment circle relative to the anchors, rad.
    mass : float
        Platform mass, kg.
    EA, mu : float
        Axial stiffness (N) and linear density (kg/m) of every cable.

    Returns
    -------
    Robot

    Examples
    --------
    Anchors and attachments are on the circles, every 60 degrees:

    >>> robot = symmetric_six(phase_B=0.1)
    >>> np.hypot(robot.A[:, 0], robot.A[:, 1]).round(12).tolist()
    [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]
    >>> round(float(np.arctan2(robot.B[1, 1], robot.B[1, 0])), 12)
    1.147197551197
    """
    # exact data: the angles 2 pi k / 6 stay symbolic, so that the robot is symmetric at
    # every working precision (cos and sin of multiples of pi/3 are rationals and sqrt(3)/2)
    import sympy

    from sagedu.numbers._exact import to_exact

    def sym(x):
        v = to_exact(x)
        return v if isinstance(v, sympy.Basic) else sympy.Rational(v.numerator, v.denominator)

    rA, rB, hA, ph = sym(radius_A), sym(radius_B), sym(height_A), sym(phase_B)
    A, B = [], []
    for k in range(6):
        ta = sympy.pi * k / 3
        A.append([rA * sympy.cos(ta), rA * sympy.sin(ta), hA])
        B.append([rB * sympy.cos(ta + ph), rB * sympy.sin(ta + ph), sympy.Integer(0)])
    return Robot(
        name="symmetric-six",
        A=A,
        B=B,
        EA=np.full(6, EA),
        mu=np.full(6, mu),
        mass=mass,
        description=(
            f"symmetric 6-cable robot of section III.A.1: radius_A = {float(radius_A):g} m, "
            f"radius_B = {float(radius_B):g} m, height_A = {float(height_A):g} m, "
            f"phase_B = {float(phase_B):g} rad"
        ),
    )


PRESETS = {
    "marionet-crane": marionet_crane,
    "cogiro": cogiro,
    "symmetric-six": symmetric_six,
}


def preset(name: str) -> Robot:
    """The preset robot called ``name`` (``marionet-crane``, ``cogiro``, ``symmetric-six``).

    Parameters
    ----------
    name : str
        Case-insensitive; ``_`` and ``-`` are the same.

    Returns
    -------
    Robot
        A new robot built by the preset's function with its defaults.

    Raises
    ------
    UnknownPresetError
        No such preset.

    Examples
    --------
    >>> preset("Marionet_Crane").name
    'marionet-crane'
    """
    key = name.strip().lower().replace("_", "-")
    try:
        return PRESETS[key]()
    except KeyError:
        raise UnknownPresetError(
            f"unknown preset robot {name!r}; presets are {', '.join(PRESETS)}"
        ) from None


def load(name_or_path: str | os.PathLike[str] | Robot) -> Robot:
    """A preset by name, or a robot file by path (``.toml`` or ``.json``).

    Parameters
    ----------
    name_or_path : str, os.PathLike or Robot
        A preset name (as :func:`preset`), a file path, or a robot (returned as is).

    Returns
    -------
    Robot

    Raises
    ------
    UnknownPresetError
        Neither a preset nor a path that exists or ends in ``.toml``/``.json``.
    InvalidRobotError
        The file cannot be read or is not a valid robot file.

    Examples
    --------
    >>> load("cogiro").n
    8
    >>> load("cogiro.yaml")
    Traceback (most recent call last):
    ...
    sagedu.errors.UnknownPresetError: 'cogiro.yaml' is neither a preset (...) nor a robot file
    """
    if isinstance(name_or_path, Robot):
        return name_or_path
    text = str(name_or_path)
    key = text.strip().lower().replace("_", "-")
    if key in PRESETS:
        return PRESETS[key]()
    path = Path(text)
    if path.suffix.lower() in (".toml", ".json") or path.exists():
        return Robot.from_file(path)
    raise UnknownPresetError(
        f"{text!r} is neither a preset ({', '.join(PRESETS)}) nor a robot file"
    )


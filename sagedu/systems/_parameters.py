"""The parameters of a system by name: pose coordinates (``"x"`` ... ``"yaw"``) and single cable
quantities (``"L0_3"``), as continuation, fold location and the reports name them.
"""

from __future__ import annotations

from sagedu.errors import InvalidInputError
from sagedu.model._layout import BLOCKS
from sagedu.model._pose import COORDINATES

__all__ = ["parameter_name", "state_value", "parse_parameter"]


def parameter_name(param: str | tuple[str, int]) -> str:
    """Canonical name of a continuation parameter: ``"x"`` ... ``"yaw"`` or ``"L0_3"``.

    Parameters
    ----------
    param : str or (str, int)
        A name (returned as it is) or a pair ``(block, i)`` with a 0-based cable index.

    Returns
    -------
    str
        The name, with the cable numbered from 1.

    Examples
    --------
    >>> parameter_name(("L0", 2)), parameter_name("x")
    ('L0_3', 'x')
    """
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
        The value of that quantity.

    Raises
    ------
    KeyError
        ``state`` has no such block.
    IndexError
        The cable number is beyond the arrays.

    Examples
    --------
    >>> state_value({"L0": [10.0, 12.5]}, "L0_2")
    12.5
    """
    block, _, index = name.rpartition("_")
    return float(state[block][int(index) - 1])


def parse_parameter(param: str | tuple[str, int], n: int) -> tuple[str, int]:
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

"""The state of a solution by name: a mixin for the results that hold a system and its
unknown vector (:class:`sagedu.Solution`, :class:`sagedu.analyses.SingularSolution`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from sagedu.model._pose import Pose

if TYPE_CHECKING:
    from sagedu.systems._system import System

__all__ = ["StateView"]


def _state_entry(key: str, doc: str) -> property:
    # one read-only property per entry of the state dict, with its unit in the docstring
    def get(self) -> np.ndarray:
        return self.state[key]

    get.__doc__ = doc
    return property(get)


class StateView:
    """The state of an unknown vector ``u`` of ``system``, by name (a mixin for results that
    hold both: :class:`sagedu.Solution`, :class:`sagedu.analyses.SingularSolution`)."""

    system: System
    u: np.ndarray

    @property
    def state(self) -> dict:
        """The full state, float64 (:meth:`System.state`)."""
        return self.system.state(self.u)

    L0 = _state_entry("L0", "Rest lengths, m.")
    Fx = _state_entry("Fx", "Horizontal forces at the attachments, N.")
    Fz = _state_entry("Fz", "Vertical forces at the attachments, N.")
    alpha = _state_entry("alpha", "Angles of the cable planes (eq. 3), rad.")

    @property
    def pose(self) -> Pose:
        """The platform's pose."""
        return Pose.from_coordinates(self.state["pose"])

    def state_dict(self) -> dict:
        """The state as JSON-ready lists: ``L0``, ``Fx``, ``Fz``, and for an FK system also
        ``pose`` (``x``, ``y``, ``z``, ``roll``, ``pitch``, ``yaw``: m, rad) and ``alpha``.

        Returns
        -------
        dict
            The entries that every ``--json`` report of a state shares.

        Examples
        --------
        >>> from sagedu.paper import symmetric_fk
        >>> from sagedu.analyses import Solution
        >>> robot, fk, u = symmetric_fk()
        >>> sorted(Solution(u, fk, None).state_dict()["pose"])
        ['pitch', 'roll', 'x', 'y', 'yaw', 'z']
        """
        st = self.state
        d = {"L0": st["L0"].tolist(), "Fx": st["Fx"].tolist(), "Fz": st["Fz"].tolist()}
        if self.system.kind == "FK":
            d["pose"] = dict(zip(("x", "y", "z", "roll", "pitch", "yaw"),
                                 np.asarray(st["pose"], dtype=float).tolist(), strict=True))
            d["alpha"] = st["alpha"].tolist()
        return d

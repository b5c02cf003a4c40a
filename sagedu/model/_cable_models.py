"""The three models of a cable from A to B side by side: ideal, elastic and sagging (Fig. 1).

The paper's introduction (and its Fig. 1) contrasts three models of a cable from A to B:

* **ideal**: straight segment, rest length ``L0 = ||AB||`` whatever the tension;
* **elastic**: straight segment, ``rho = ||AB|| = L0 + tau / k`` with ``k = EA / L0``, i.e.
  ``rho = L0 (1 + tau / EA)``;
* **sagging** (Irvine, eq. 2): the elastic catenary, which depends on the weight ``w = mu g``.

They are compared here **for the same endpoint B**, because that is the question of the
inverse kinematics: for a given pose, what rest length must a winch pay out, and along which
line does the cable pull the platform? Given the sagging cable's data ``(Fx, Fz, L0)``, its
endpoint ``B = (x, z)`` from eq. 2 is the common endpoint; then

* the ideal and the elastic cables have the same shape, the chord AB; they differ by their
  rest lengths, ``L0_ideal = ||AB||`` and ``L0_elastic = ||AB|| / (1 + tau_B / EA)``, where the
  elastic cable is taken to carry the tension ``tau_B = sqrt(Fx^2 + Fz^2)`` that the sagging
  cable exerts on the platform (same load on the platform);
* the straight cables pull the platform along BA, the sagging one along its tangent at B:
  ``-(Fx, Fz)``. That tangent, not the chord, is the leg of the paper's *parallel equivalent
  robot* (eq. 5);
* the sagging cable's tension grows from ``tau_B`` at B to ``tau_A`` at A (its weight),
  while a straight cable's tension is the same all along.

:func:`cable_models` gives the three for one sagging cable's data; :func:`tension_vs_length`
the tension at B of the sagging and the straight elastic cable as the rest length grows. Both
are plain numerics (no matplotlib): :mod:`sagedu.plots` draws them, the widgets and the
notebooks share them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sagedu.model._cable import CableEnds, G, cable_ends, cable_forces, cable_shape, irvine

__all__ = ["CableModels", "cable_models", "tension_vs_length"]


@dataclass(frozen=True)
class CableModels:
    """One cable under the three models, for the endpoint of the sagging cable.

    Attributes
    ----------
    Fx, Fz, L0, EA, mu, g : float
        Data of the sagging cable (force of the platform on the cable at B, N; rest length, m;
        axial stiffness, N; linear density, kg/m; gravity, m/s^2).
    x, z : float
        Endpoint B in the cable frame (:func:`sagedu.irvine`, eq. 2), m.
    s, x_shape, z_shape : ndarray
        Unstretched arc length from A and the sagging cable's points (:func:`cable_shape`).
    ends : CableEnds
        Forces at both ends of the sagging cable (:func:`cable_ends`).

    Examples
    --------
    The ideal cable is the chord; the elastic one, stretched by the same tension, is shorter
    at rest; the sagging cable pulls at an angle to the chord, which its last segment shows:

    >>> m = cable_models(100.0, 50.0, 10.0, 1e6, 0.1, num=10001)
    >>> bool(m.L0_elastic < m.L0_ideal < m.L0)
    True
    >>> last = np.arctan2(m.z_shape[-1] - m.z_shape[-2], m.x_shape[-1] - m.x_shape[-2])
    >>> round(m.angle_at_B, 4), bool(abs(m.angle_at_B - abs(last - np.arctan2(m.z, m.x))) < 1e-5)
    (0.0403, True)
    """

    Fx: float
    Fz: float
    L0: float
    EA: float
    mu: float
    g: float
    x: float
    z: float
    s: np.ndarray
    x_shape: np.ndarray
    z_shape: np.ndarray
    ends: CableEnds

    @property
    def chord(self) -> float:
        """``||AB||``: the length of the straight ideal and elastic cables, m."""
        return math.hypot(self.x, self.z)

    @property
    def tension_A(self) -> float:
        """Tension of the sagging cable at A, ``||(Fx, Fz - w L0)||``, N."""
        return float(self.ends.tension_A)

    @property
    def tension_B(self) -> float:
        """Tension of the sagging cable at B, ``||(Fx, Fz)||``, N."""
        return float(self.ends.tension_B)

    @property
    def L0_ideal(self) -> float:
        """Rest length of the ideal cable ending at B: ``||AB||``, m."""
        return self.chord

    @property
    def L0_elastic(self) -> float:
        """Rest length of the straight elastic cable ending at B under ``tension_B``, m.

        From ``rho = L0 + tau / k`` with ``k = EA / L0``: ``L0 = rho / (1 + tau / EA)``.
        """
        return self.chord / (1.0 + self.tension_B / self.EA)

    @property
    def angle_at_B(self) -> float:
        """Angle between the sagging cable's pull ``-(Fx, Fz)`` and the chord BA, radians.

        Zero for a massless cable; the line of the pull, not the chord, is the leg of the
        parallel equivalent robot (eq. 5).
        """
        return abs(math.atan2(self.Fz, self.Fx) - math.atan2(self.z, self.x))


def cable_models(Fx: float, Fz: float, L0: float, EA: float, mu: float, g: float = G,
                 num: int = 101) -> CableModels:
    """The sagging cable of data ``(Fx, Fz, L0)`` and the straight cables with its endpoint.

    Parameters
    ----------
    Fx, Fz : float
        Force applied by the platform on the cable at B, N (``Fx >= 0``), as in eq. 2.
    L0 : float
        Rest length of the sagging cable, m.
    EA, mu, g : float
        Axial stiffness (N), linear density (kg/m), gravity (m/s^2).
    num : int
        Number of points along the sagging cable.

    Returns
    -------
    CableModels
        See the module docstring for how the straight models are matched to it.

    Raises
    ------
    sagedu.InvalidInputError
        Data that :func:`sagedu.irvine` rejects.

    Examples
    --------
    >>> m = cable_models(100.0, 50.0, 10.0, 1e6, 0.1, num=11)
    >>> m.s.shape, bool(np.isclose(m.x_shape[-1], m.x) and np.isclose(m.z_shape[-1], m.z))
    ((11,), True)
    >>> round(m.tension_B - m.tension_A, 6)
    4.029394
    """
    x, z = irvine(Fx, Fz, L0, EA, mu, g)
    s, xs, zs = cable_shape(Fx, Fz, L0, EA, mu, g, num=num)
    ends = cable_ends(Fx, Fz, L0, mu, g)
    return CableModels(float(Fx), float(Fz), float(L0), float(EA), float(mu), float(g),
                       float(x), float(z), np.asarray(s, float), np.asarray(xs, float),
                       np.asarray(zs, float), ends)


def tension_vs_length(x: float, z: float, L0: np.ndarray, EA: float, mu: float,
                      g: float = G) -> tuple[np.ndarray, np.ndarray]:
    """Tension at B of a sagging and of a straight elastic cable ending at ``(x, z)``.

    For each rest length, the sagging cable's forces solve eq. 2 (:func:`sagedu.cable_forces`)
    and its tension at B is ``||(Fx, Fz)||``. The straight elastic cable of the same rest length
    has ``tau = k (rho - L0)`` with ``k = EA / L0`` and ``rho = ||AB||``, and is slack
    (``tau = 0``) when ``L0 >= rho``. The ideal cable exists only at ``L0 = rho``.

    Parameters
    ----------
    x, z : float
        The common endpoint B in the cable frame, m (``x >= 0``).
    L0 : array_like
        Rest lengths, m.
    EA, mu, g : float
        Axial stiffness (N), linear density (kg/m), gravity (m/s^2).

    Returns
    -------
    sagging, elastic : ndarray
        Tensions at B, N, one per rest length.

    Raises
    ------
    sagedu.InvalidInputError
        Data that :func:`sagedu.cable_forces` rejects.
    sagedu.ConvergenceError
        The forces of some rest length were not found.

    Examples
    --------
    Shorter than the chord (5 m), both cables are taut and nearly agree; longer, only the
    sagging cable carries a load:

    >>> sag, elastic = tension_vs_length(4.0, -3.0, [4.99, 5.5], 1e5, 0.1)
    >>> bool(abs(sag[0] - elastic[0]) < 0.01 * elastic[0]), float(elastic[1]), bool(sag[1] > 0)
    (True, 0.0, True)
    """
    L0 = np.asarray(L0, dtype=float)
    rho = math.hypot(x, z)
    Fx, Fz = cable_forces(np.full_like(L0, x), np.full_like(L0, z), L0, EA, mu, g)
    sag = np.hypot(Fx, Fz)
    elastic = np.maximum(EA * (rho - L0) / L0, 0.0)
    return sag, elastic

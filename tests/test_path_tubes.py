"""A path of IK solutions followed in proved tubes (issue 21, item 3: ``sagedu path`` returns
a certified regular path), checked independently.

The case: MARIONET-CRANE's solution 1 at the pose of section III.A.2 (x = 1.196, y = 11.83,
z = 2), moved along an L-shaped path of two legs (x by -2 mm, then y by +2 mm): small enough
for a fast test, long enough for several tubes per leg. Checked:

* every tube contains the 40-digit IK root at points sampled inside its step (an mpmath Newton
  solve at the pose, independent of the tubes), in every unknown and angle;
* ``det J_IK`` at those 40-digit points has the sign proved at the start (the tubes prove it
  constant), and ``Fx > 0``, ``L0 <= 25`` on each tube's hull;
* tampering fails the check: a last tube shrunk below the true root (the goal is not its
  root), a gap between tubes, a limit below the path's largest length.
"""

from __future__ import annotations

import dataclasses

import mpmath
import numpy as np
import pytest

from sagedu.analyses._path_tubes import check_path_tubes, follow_path_tubes, tube_hull
from sagedu.model._kinematics import cable_angles
from sagedu.numbers._backend import MPMATH
from sagedu.paper import marionet_ik
from sagedu.solvers._newton import newton

P = np.array([1.196, 11.83])
C = np.array([1.194, 11.83])
Q = np.array([1.194, 11.832])


@pytest.fixture(scope="module")
def followed():
    robot, ik, u = marionet_ik()
    ft = follow_path_tubes(ik, ("x", "y"), [(P, u, True), (C, None, False), (Q, None, True)],
                           25.0)
    return robot, ik, u, ft


def _root_40(ik, coord, p, guess_names, guess, names_ik):
    """The IK root at the pose with ``coord = p`` (other coordinate of the leg's start), at 40
    digits, and its cable angles (mpmath)."""
    s = ik.with_values(**{coord: p})
    start = np.array([guess[guess_names.index(nm)] for nm in names_ik])
    r = newton(s, start, dps=40)
    assert r.converged
    with mpmath.workdps(40):
        alpha = cable_angles(s.robot, s.fixed_coordinates(MPMATH), MPMATH)
        J = s.jacobian(MPMATH.asarray(r.u), MPMATH)
        det = mpmath.det(mpmath.matrix([[MPMATH.number(x) for x in row] for row in J]))
    return s, r.u, alpha, det


def test_path_in_proved_tubes_contains_40_digit_roots(followed):
    robot, ik, u, ft = followed
    assert ft.evidence == "proved" and not ft.failures
    assert [leg["coordinate"] for leg in ft.legs] == ["x", "y"]
    assert ft.n_tubes >= 4 and all(len(leg["tubes"]) >= 2 for leg in ft.legs)
    d = ft.to_dict()
    assert set(d) >= {"evidence", "tubes", "seconds"} and d["tubes"] == ft.n_tubes
    sign0 = np.sign(np.linalg.det(ik.jacobian(u)))
    for leg in ft.legs:
        base = ik.with_values(x=leg["point"][0], y=leg["point"][1])
        names = leg["names"]
        for tube in leg["tubes"]:
            for f in (0.1, 0.5, 0.9):
                p = tube.p_lo + f * (tube.p_hi - tube.p_lo)
                c = tube.center_at(p)
                s, x40, alpha, det = _root_40(base, leg["coordinate"], p, names, c, ik.names)
                with mpmath.workdps(40):
                    for k, nm in enumerate(names):
                        true = (x40[ik.names.index(nm)] if nm in ik.names
                                else alpha[int(nm.split("_")[1]) - 1])
                        half = tube.radii[k] * tube.scale[k]
                        # the root lies in the tube's box at p (float centre: a relative
                        # 1e-15 of the value is below the box's half-width only with room,
                        # so the comparison is made in 40 digits against the float box)
                        assert abs(true - mpmath.mpf(float(c[k]))) < half, (nm, p)
                    assert mpmath.sign(det) == sign0
            lo, hi = tube_hull(tube)
            for k, nm in enumerate(names):
                if nm.startswith("Fx_"):
                    assert lo[k] > 0
                if nm.startswith("L0_"):
                    assert hi[k] <= 25.0


def test_tampered_tubes_fail(followed):
    _, _, _, ft = followed
    assert check_path_tubes(ft) == []
    last = ft.legs[-1]
    good = list(last["tubes"])
    t = good[-1]
    # a box shrunk below the true root: the goal's certified root is not inside it
    last["tubes"] = good[:-1] + [dataclasses.replace(t, radii=t.radii * 1e-6,
                                                     radius=t.radius * 1e-6)]
    try:
        assert any("not the tube's" in b for b in check_path_tubes(ft))
        # a gap between two tubes of the leg
        g = good[1]
        last["tubes"] = [good[0], dataclasses.replace(g, p_lo=g.p_lo + 1e-9)] + good[2:]
        assert any("do not cover" in b for b in check_path_tubes(ft))
    finally:
        last["tubes"] = good
    # a limit below the path's largest length
    L0max = max(tube_hull(tb)[1][k] for leg in ft.legs for tb in leg["tubes"]
                for k, nm in enumerate(leg["names"]) if nm.startswith("L0_"))
    tight = dataclasses.replace(ft, max_length=float(L0max) - 1e-3)
    assert any("not proved <=" in b for b in check_path_tubes(tight))
    assert check_path_tubes(ft) == []

"""IK of robots with n != 6 cables (issue 3, item 3).

* n < 6: ``6 - n`` pose coordinates become unknowns (with the angles alpha and eq. 3);
* n > 6: the documented ``n - 6`` extra conditions (fixed lengths) make the IK square.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sagedu as sd
from sagedu.analyses._ik_search import default_fixed_lengths


def three_cable_robot():
    t = 2 * np.pi * np.arange(3) / 3
    A = np.stack([4 * np.cos(t), 4 * np.sin(t), np.full(3, 6.0)], axis=1)
    B = np.stack([0.4 * np.cos(t), 0.4 * np.sin(t), np.zeros(3)], axis=1)
    return sd.Robot("tri", A, B, EA=1e6, mu=0.05, mass=20.0)


def test_three_cables_with_free_orientation_are_solved_and_certified():
    """3 cables, orientation free: each solution satisfies all 3n + 6 = 15 equations (the
    system checks them, independently of the search), is certified, and the solutions are
    distinct rotations (canonical angles, no duplicates by whole turns)."""
    robot = three_cable_robot()
    sols = sd.ik_solutions(robot, (0.2, 0.1, 2.0), free=("roll", "pitch", "yaw"), patience=20)
    assert len(sols) >= 1
    for s in sols:
        assert s.certificate.certified
        F = s.system.residual(s.u) / s.system.equation_scale
        assert np.max(np.abs(F)) < 1e-9
        q = s.state["pose"]
        assert np.allclose(q[:3], [0.2, 0.1, 2.0])
        assert -math.pi <= q[3] <= math.pi and -math.pi / 2 <= q[4] <= math.pi / 2
    rots = [sd.Pose.from_coordinates(s.state["pose"]).R for s in sols]
    for i in range(len(rots)):
        for j in range(i):
            assert np.abs(rots[i] - rots[j]).max() > 1e-6


def test_too_few_unknowns_is_an_error_that_says_what_to_free():
    with pytest.raises(sd.InvalidInputError, match="free 3 pose coordinates"):
        sd.ik_system(three_cable_robot(), (0.0, 0.0, 2.0))


def test_cogiro_ik_with_the_documented_fixed_lengths():
    """n = 8: two lengths fixed by default_fixed_lengths; the square system has 22 unknowns
    and the nominal solution (every cable close to its chord) is found and certified."""
    robot = sd.robots.cogiro()
    pose = sd.Pose([1.0, 0.0, 2.0])
    fixed = default_fixed_lengths(robot, pose)
    assert sorted(fixed) == [6, 7]
    system = sd.ik_system(robot, pose, fixed_lengths=fixed)
    assert system.is_square and system.n_unknowns == 22
    sols = sd.ik_solutions(robot, pose, max_length=math.inf, patience=10)
    nominal = min(sols, key=lambda s: float(np.max(s.L0)))
    assert nominal.certificate.certified
    d = robot.A - (pose.position + robot.B_rel)
    chord = np.linalg.norm(d, axis=1)
    # a taut, barely sagging cable is at most a few mm longer or shorter than its chord
    assert np.all(np.abs(nominal.L0 / chord - 1) < 5e-3)
    assert np.allclose(nominal.L0[6:], [fixed[6], fixed[7]])


def test_underdetermined_ik_system_has_more_unknowns_than_equations():
    from sagedu.systems._constructors import ik_system_underdetermined

    s = ik_system_underdetermined(sd.robots.cogiro(), sd.Pose([1.0, 0.0, 2.0]))
    assert (s.n_unknowns, s.n_equations) == (24, 22)
    with pytest.raises(sd.InvalidInputError, match="square"):
        sd.newton(s, np.ones(24))

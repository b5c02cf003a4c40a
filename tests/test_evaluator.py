"""The evaluator bound once (issue 18): a System's shape, scales and compiled kernels are fixed
when it is built; moving a parameter (``with_values``) or the state reuses them, and what the
move leaves unchanged (the fixed pose's geometry when a length moves) is not computed again.
The results are those of a system built afresh at the new values, to the last bit.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import sagedu.compiled as jit
import sagedu.model._kinematics as kinematics
from sagedu import robots
from sagedu.numbers import FLOAT
from sagedu.paper import marionet_ik
from sagedu.systems import Evaluator, System, fk_system, ik_system


def test_with_values_shares_the_evaluator_and_free_makes_another():
    robot, ik, u = marionet_ik()
    moved = ik.with_values(x=1.2)
    assert isinstance(ik.evaluator, Evaluator)
    assert moved.evaluator is ik.evaluator
    assert ik.free("x").evaluator is not ik.evaluator
    assert ik.free("x").evaluator.n_unknowns == ik.n_unknowns + 1 + robot.n  # x and alpha
    # systems of one robot and layout at other poses share it too (the kernels are bound once)
    assert ik_system(robot, [1.0, 11.0, 2.0]).evaluator is ik.evaluator


@pytest.mark.parametrize("flag", [True, False])
def test_a_moved_system_evaluates_as_one_built_afresh(flag):
    robot, ik, u = marionet_ik()
    with jit.use(flag):
        ik.residual(u)  # binds the plan and the fixed pose's values of ik
        moved = ik.with_values(x=1.2)
        fresh = ik_system(robot, [1.2, 11.83, 2.0])
        assert np.array_equal(moved.alpha, fresh.alpha)
        assert np.array_equal(moved.residual(u), fresh.residual(u))
        assert np.array_equal(moved.jacobian(u), fresh.jacobian(u))


def test_moving_a_length_keeps_the_fixed_pose_geometry(monkeypatch):
    """Cogiro's square IK has two chosen lengths: moving one leaves the pose, its angles and
    cable geometry where they were; nothing of eq. 3 is recomputed."""
    robot = robots.cogiro()
    ik = ik_system(robot, [1.0, 0.0, 2.0], fixed_lengths={6: 10.0, 7: 10.0})
    u = np.concatenate([np.full(8, 100.0), np.full(8, -100.0), np.full(6, 10.0)])
    ik.residual(u)
    calls = []
    real = kinematics.cable_geometry

    def counting(*args, **kw):
        calls.append(1)
        return real(*args, **kw)

    monkeypatch.setattr("sagedu.systems._system.cable_geometry", counting)
    moved = ik.with_values(L0_7=10.5)
    F = moved.residual(u)
    assert calls == []
    assert moved.fixed_pose(FLOAT)[1][0] is ik.fixed_pose(FLOAT)[1][0]
    fresh = ik_system(robot, [1.0, 0.0, 2.0], fixed_lengths={6: 10.5, 7: 10.0})
    assert np.array_equal(F, fresh.residual(u))


def test_an_fk_system_moved_in_L0_matches_a_fresh_one():
    robot = robots.marionet_crane()
    fk = fk_system(robot, np.full(6, 12.0))
    u = np.r_[0.0, 0.0, 2.0, 0.0, 0.0, 0.0, np.full(6, 50.0), np.full(6, -50.0), np.zeros(6)]
    moved = fk.with_values(L0_1=12.5)
    fresh = fk_system(robot, np.r_[12.5, np.full(5, 12.0)])
    assert moved.evaluator is fk.evaluator
    assert np.array_equal(moved.residual(u), fresh.residual(u))


def test_the_scales_are_bound_and_read_only():
    robot, ik, u = marionet_ik()
    assert ik.equation_scale is ik.with_values(x=1.2).equation_scale
    with pytest.raises(ValueError):
        ik.equation_scale[0] = 2.0
    with pytest.raises(ValueError):
        ik.positive[0] = 3


def test_a_pickled_system_rebuilds_its_compiled_part():
    robot, ik, u = marionet_ik()
    ik.residual(u)
    back = pickle.loads(pickle.dumps(ik))
    assert isinstance(back, System) and back._cache == {}
    assert np.array_equal(back.residual(u), ik.residual(u))


def test_freeing_a_length_keeps_the_fixed_pose_values():
    robot = robots.cogiro()
    ik = ik_system(robot, [1.0, 0.0, 2.0], fixed_lengths={6: 10.0, 7: 10.0})
    d = ik.fixed_pose(FLOAT)[1][0]
    aug = ik.free("L0_7")
    assert aug.evaluator is not ik.evaluator
    assert aug.fixed_pose(FLOAT)[1][0] is d
    fresh = ik_system(robot, [1.0, 0.0, 2.0], fixed_lengths={6: 10.0, 7: 10.0}).free("L0_7")
    y = np.concatenate([np.full(8, 100.0), np.full(8, -100.0), np.full(6, 10.0), [10.0]])
    assert np.array_equal(aug.residual(y), fresh.residual(y))
    assert np.array_equal(aug.jacobian(y), fresh.jacobian(y))

"""sagedu.memo: results computed once, kept on disk under a key of all their inputs."""

from __future__ import annotations

import numpy as np
import pytest

import sagedu.memo as memo

calls: list = []


def _square_sum(a, *, scale=1.0):
    calls.append(a)
    return float(np.sum(np.asarray(a) ** 2) * scale)


@pytest.fixture(autouse=True)
def _fresh(tmp_path, monkeypatch):
    monkeypatch.setenv("SAGEDU_CACHE", str(tmp_path))
    monkeypatch.delenv("SAGEDU_MEMO", raising=False)
    calls.clear()


def test_computed_once_then_loaded(capsys):
    a = np.arange(4.0)
    assert memo.cached(_square_sum, a, scale=2.0) == 28.0
    assert memo.cached(_square_sum, a.copy(), scale=2.0) == 28.0
    assert len(calls) == 1
    assert "loaded from" in capsys.readouterr().out
    assert len(list(memo.results_dir().glob("_square_sum-*.pkl"))) == 1


def test_other_inputs_other_results():
    a = np.arange(4.0)
    memo.cached(_square_sum, a)
    assert memo.cached(_square_sum, a + 1) == 30.0
    assert memo.cached(_square_sum, a, scale=3.0) == 42.0
    assert len(calls) == 3


def test_a_changed_package_is_a_new_key(monkeypatch):
    a = np.arange(3.0)
    k = memo.key(_square_sum, (a,), {})
    monkeypatch.setattr(memo, "_package_digest", lambda: "another version of sagedu")
    assert memo.key(_square_sum, (a,), {}) != k


def test_off_computes_every_time(monkeypatch):
    monkeypatch.setenv("SAGEDU_MEMO", "0")
    memo.cached(_square_sum, [1.0])
    memo.cached(_square_sum, [1.0])
    assert len(calls) == 2 and not memo.results_dir().exists()


def test_a_system_pickles_without_its_compiled_cache():
    import pickle

    import sagedu.model.robots as robots
    from sagedu.paper._paper import symmetric_solution
    from sagedu.systems._constructors import ik_system

    robot = robots.symmetric_six()
    pose, L0, Fx, Fz = symmetric_solution(robot)
    system = ik_system(robot, pose)
    u = system.pack(L0=L0, Fx=Fx, Fz=Fz)
    r = system.residual(u)
    back = pickle.loads(pickle.dumps(system))
    assert back._cache == {}
    assert np.array_equal(back.residual(u), r)
    # fresh and loaded inputs give the same key
    assert memo.key(_square_sum, (system,), {}) == memo.key(_square_sum, (back,), {})


def test_an_input_loaded_from_the_cache_gives_the_same_key():
    """A second run loads a search's result from the cache and passes it on with the robot it
    was computed for (section IV: the FK solutions and ``robot.replace(suspended=False)``):
    the next call's key must not depend on whether the two inputs shared parts."""
    import pickle

    import sagedu.model.robots as robots

    robot = robots.cogiro()
    follow_robot = robot.replace(suspended=False)  # shares the robot's arrays
    fresh = {"robot": robot}
    loaded = pickle.loads(pickle.dumps(fresh, protocol=4))
    assert memo.key(_square_sum, (fresh,), {"robot": follow_robot}) == \
        memo.key(_square_sum, (loaded,), {"robot": follow_robot})
    # and the inputs still count: another robot is another key
    assert memo.key(_square_sum, (fresh,), {"robot": robot.replace(suspended=True)}) != \
        memo.key(_square_sum, (fresh,), {"robot": follow_robot})

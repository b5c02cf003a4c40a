"""sagedu.memo: results computed once, kept on disk under a key of all their inputs."""

from __future__ import annotations

import os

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
    # the message is on stderr: stdout carries a command's results (its --json must parse)
    out = capsys.readouterr()
    assert "loaded from" in out.err and out.out == ""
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


# ------------------------------------------------------------------ what the key covers


def test_the_key_covers_the_data_files_the_libraries_dps_and_the_float64_path():
    import sagedu.memo as m

    assert set(m.LIBRARIES) == {"numpy", "mpmath", "python-flint", "sympy", "numba"}
    assert set(m.inputs()) == {"package", "dps", "jit"}


def test_an_edited_preset_in_a_copy_of_the_package_is_recomputed(tmp_path):
    """The stale case of issue 18: a result keyed by a preset's *name* (``load("cogiro")``)
    computed, the preset's file edited, the same call again. In a copy of the package (the
    real one is not touched), in fresh processes sharing one result cache: the second call
    loads, the call after the edit computes anew (a new key) and sees the edited mass."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    src = Path(memo.__file__).resolve().parent
    pkg = tmp_path / "pkg"
    shutil.copytree(src, pkg / "sagedu", ignore=shutil.ignore_patterns("__pycache__"))
    cache = tmp_path / "cache"
    code = ("import sagedu.memo as m, sagedu.model.robots as r; "
            "print('KEY', m.key(r.load, ('cogiro',), {})); "
            "print('MASS', m.cached(r.load, 'cogiro').mass)")

    def run():
        env = {k: v for k, v in os.environ.items() if k not in ("SAGEDU_MEMO", "PYTHONPATH")}
        env.update(PYTHONPATH=str(pkg), SAGEDU_CACHE=str(cache))
        done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                              capture_output=True, text=True, timeout=300, check=True)
        lines = dict(line.split(" ", 1) for line in done.stdout.splitlines()
                     if line.startswith(("KEY", "MASS")))
        return lines["KEY"], float(lines["MASS"]), "loaded from" in done.stderr

    key1, mass1, loaded1 = run()
    key2, mass2, loaded2 = run()
    assert (key2, mass2) == (key1, mass1) == (key1, 100.0) and not loaded1 and loaded2
    preset = pkg / "sagedu" / "data" / "cogiro.toml"
    text = preset.read_text()
    assert "mass = 100.0\n" in text
    preset.write_text(text.replace("mass = 100.0\n", "mass = 120.0\n", 1))
    key3, mass3, loaded3 = run()
    assert key3 != key1 and mass3 == 120.0 and not loaded3


def test_another_precision_is_another_key():
    import mpmath

    a = np.arange(3.0)
    k = memo.key(_square_sum, (a,), {})
    with mpmath.workdps(mpmath.mp.dps + 10):
        assert memo.key(_square_sum, (a,), {}) != k
    assert memo.key(_square_sum, (a,), {}) == k


@pytest.mark.parametrize("off", ["0", "false", "off"])
def test_the_float64_path_is_part_of_the_key(monkeypatch, off):
    """SAGEDU_JIT=0 (the numpy path) and the compiled path give results that may differ in
    their last bits: not one key (where numba is absent both are the numpy path)."""
    import importlib.util

    a = np.arange(3.0)
    monkeypatch.setenv("SAGEDU_JIT", "1")
    on = memo.key(_square_sum, (a,), {})
    monkeypatch.setenv("SAGEDU_JIT", off)
    numpy_path = memo.key(_square_sum, (a,), {})
    assert memo.inputs()["jit"] == "numpy"
    if importlib.util.find_spec("numba") is not None:
        assert numpy_path != on
    else:  # pragma: no cover - numba is a dependency
        assert numpy_path == on

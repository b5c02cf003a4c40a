"""Expensive results kept on disk, keyed by everything that produced them.

The notebooks run searches and continuations that take tens of seconds (notebook 02's IK and
FK searches, notebook 04's branches and folds). :func:`cached` computes such a result once and
keeps it, pickled, in ``<cache>/results/`` (:func:`sagedu.model.cache_dir`:
``$SAGEDU_CACHE`` or the user cache); a later run with the same inputs loads it in
milliseconds. The key is a digest of

* the function's module and name, and its arguments (pickled: the robot, the pose, the
  branches... every input, not a name for it);
* the package itself: every source file of sagedu and every data file (``sagedu/data/*.toml``:
  the robot presets, the paper's tables), so that any change of the code or of the data that
  computes a result makes a new key;
* the versions of Python and of the libraries the numbers come from (numpy, mpmath,
  python-flint, sympy, numba);
* the working precision at the call (``mpmath.mp.dps``) and the float64 path
  (``SAGEDU_JIT``: compiled or numpy), which change the digits of a result.

A stale result is thus never loaded: a result is loaded only for the inputs it was computed
from. :func:`inputs` lists what the key covers besides the arguments.

Nothing is shipped: a fresh machine computes everything the first time. ``SAGEDU_MEMO=0``
turns the cache off (every call computes).
"""

from __future__ import annotations

import functools
import hashlib
import os
import pickle
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from sagedu.model._codegen import cache_dir

__all__ = ["cached", "enabled", "results_dir", "key", "inputs", "LIBRARIES"]

T = TypeVar("T")

_OFF = {"0", "false", "no", "off"}


def enabled() -> bool:
    """False when ``SAGEDU_MEMO`` is ``0``/``false``/``no``/``off``."""
    return os.environ.get("SAGEDU_MEMO", "1").strip().lower() not in _OFF


def results_dir() -> Path:
    """``<cache>/results``, where the results are kept."""
    return cache_dir() / "results"


#: The libraries whose versions are part of the key (distribution names).
LIBRARIES = ("numpy", "mpmath", "python-flint", "sympy", "numba")
#: The package's files that a result can depend on: its code and its data.
_PACKAGE_FILES = ("*.py", "*.toml", "*.json")


def _version(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "absent"


@functools.cache
def _package_digest() -> str:
    """Digest of every code and data file of sagedu and of the libraries' versions (fixed for
    the process: neither changes under a running computation)."""
    h = hashlib.sha256(sys.version.encode())
    for dist in LIBRARIES:
        h.update(f"{dist}=={_version(dist)};".encode())
    root = Path(__file__).resolve().parent
    files = {p for pattern in _PACKAGE_FILES for p in root.rglob(pattern)
             if "__pycache__" not in p.parts}
    for p in sorted(files):
        h.update(str(p.relative_to(root).as_posix()).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def _jit_path() -> str:
    """``"compiled"`` or ``"numpy"``, as ``SAGEDU_JIT`` and numba's presence choose the float64
    path (:mod:`sagedu.compiled`), read at the call."""
    import importlib.util

    off = os.environ.get("SAGEDU_JIT", "1").strip().lower() in _OFF
    return "numpy" if off or importlib.util.find_spec("numba") is None else "compiled"


def inputs() -> dict[str, str]:
    """What a key covers besides the function and its arguments, now.

    Returns
    -------
    dict
        ``package`` (the digest of sagedu's code, data and the libraries' versions), ``dps``
        (``mpmath.mp.dps``), ``jit`` (``"compiled"`` or ``"numpy"``).

    Examples
    --------
    >>> sorted(inputs())
    ['dps', 'jit', 'package']
    """
    import mpmath

    return {"package": _package_digest(), "dps": str(mpmath.mp.dps), "jit": _jit_path()}


def key(fn: Callable[..., Any], args: tuple, kwargs: dict) -> str:
    """The digest naming the result of ``fn(*args, **kwargs)`` (module docstring: every input).

    Examples
    --------
    >>> key(max, (1, 2), {}) == key(max, (1, 2), {}) != key(max, (1, 3), {})
    True
    """
    h = hashlib.sha256()
    for what, text in sorted(inputs().items()):
        h.update(f"{what}={text};".encode())
    h.update(f"{fn.__module__}.{fn.__qualname__}".encode())
    # each input pickled on its own: inputs that share parts when freshly computed (a search's
    # solutions hold the robot that the next call also receives, a ``Robot.replace`` copy
    # shares its arrays) share nothing once one of them comes from the cache, and one pickle
    # of all of them would record the sharing, giving another key
    arguments: list[tuple[int | str, Any]] = [*enumerate(args), *sorted(kwargs.items())]
    for name, value in arguments:
        h.update(repr(name).encode())
        # once more through pickle: a freshly computed input and the same input loaded from
        # the cache then give the same bytes (caches dropped, inner sharing as pickle restores
        # it)
        h.update(pickle.dumps(pickle.loads(pickle.dumps(value, protocol=4)), protocol=4))
    return h.hexdigest()[:32]


def cached(fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """``fn(*args, **kwargs)``, computed once and then loaded from disk.

    Prints one line on stderr when the result comes from the cache (where, and how long the
    computation had taken), so that a notebook says so; stdout stays the command's results.

    Parameters
    ----------
    fn : callable
        A deterministic function of its arguments (a seeded search, a continuation).
    *args, **kwargs
        Its arguments; they must pickle.

    Returns
    -------
    The result (pickled and loaded again when it comes from the cache).
    """
    if not enabled():
        return fn(*args, **kwargs)
    name = getattr(fn, "__name__", "result")
    path = results_dir() / f"{name}-{key(fn, args, kwargs)}.pkl"
    try:
        with open(path, "rb") as f:
            seconds, value = pickle.load(f)
        # on stderr: stdout carries results (a command's --json is one JSON object)
        print(f"({name}: loaded from {path}, computed in {seconds:.1f} s)", file=sys.stderr)
        return value
    except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError):
        pass
    t0 = time.perf_counter()
    value = fn(*args, **kwargs)
    seconds = time.perf_counter() - t0
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            pickle.dump((seconds, value), f, protocol=4)
        os.replace(tmp, path)  # atomic: a concurrent reader sees all of it or nothing
    except (OSError, pickle.PicklingError, TypeError, AttributeError) as exc:
        print(f"sagedu.memo: {name} not cached ({exc})", file=sys.stderr)
    return value

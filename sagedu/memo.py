"""Expensive results kept on disk, keyed by everything that produced them.

The notebooks run searches and continuations that take tens of seconds (notebook 02's IK and
FK searches, notebook 04's branches and folds). :func:`cached` computes such a result once and
keeps it, pickled, in ``<cache>/results/`` (:func:`sagedu.model.cache_dir`:
``$SAGEDU_CACHE`` or the user cache); a later run with the same inputs loads it in
milliseconds. The key is a digest of

* the function's module and name, and its arguments (pickled: the robot, the pose, the
  branches... every input, not a name for it);
* the source of the whole sagedu package and the numpy version: any change of the code that
  computes a result makes a new key, so a stale result is never loaded.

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
from pathlib import Path

from sagedu.model._codegen import cache_dir

__all__ = ["cached", "enabled", "results_dir", "key"]

_OFF = {"0", "false", "no", "off"}


def enabled() -> bool:
    """False when ``SAGEDU_MEMO`` is ``0``/``false``/``no``/``off``."""
    return os.environ.get("SAGEDU_MEMO", "1").strip().lower() not in _OFF


def results_dir() -> Path:
    """``<cache>/results``, where the results are kept."""
    return cache_dir() / "results"


@functools.cache
def _package_digest() -> str:
    """Digest of every source file of sagedu (and of the numpy version)."""
    import numpy as np

    h = hashlib.sha256(np.__version__.encode())
    root = Path(__file__).resolve().parent
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def key(fn, args: tuple, kwargs: dict) -> str:
    """The digest naming the result of ``fn(*args, **kwargs)``.

    Examples
    --------
    >>> key(max, (1, 2), {}) == key(max, (1, 2), {}) != key(max, (1, 3), {})
    True
    """
    h = hashlib.sha256(_package_digest().encode())
    h.update(f"{fn.__module__}.{fn.__qualname__}".encode())
    # each input pickled on its own: inputs that share parts when freshly computed (a search's
    # solutions hold the robot that the next call also receives, a ``Robot.replace`` copy
    # shares its arrays) share nothing once one of them comes from the cache, and one pickle
    # of all of them would record the sharing, giving another key
    for name, value in [*enumerate(args), *sorted(kwargs.items())]:
        h.update(repr(name).encode())
        # once more through pickle: a freshly computed input and the same input loaded from
        # the cache then give the same bytes (caches dropped, inner sharing as pickle restores
        # it)
        h.update(pickle.dumps(pickle.loads(pickle.dumps(value, protocol=4)), protocol=4))
    return h.hexdigest()[:32]


def cached(fn, *args, **kwargs):
    """``fn(*args, **kwargs)``, computed once and then loaded from disk.

    Prints one line when the result comes from the cache (where, and how long the computation
    had taken), so that a notebook says so.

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
        print(f"({name}: loaded from {path}, computed in {seconds:.1f} s)")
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

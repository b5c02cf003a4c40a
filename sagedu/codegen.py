"""Turn SymPy expressions into fast numerical kernels, for every backend at once.

A kernel is Python source produced once from a list of SymPy expressions (after common
subexpression elimination) and executed in the namespace of a :class:`~sagedu.backend.Backend`.
The same source therefore runs on float64 arrays, on object arrays of mpmath numbers and on
object arrays of arb balls; only the meaning of ``sqrt``, ``asinh`` ... changes.

Generating the source costs SymPy time (differentiation, CSE), so the source is cached on disk,
keyed by a hash of the expressions' own text; importing sagedu never builds a kernel.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from .backend import Backend

__all__ = ["Kernel", "cache_dir"]


def cache_dir() -> Path:
    """Where generated kernel sources are kept (``$SAGEDU_CACHE`` or the user cache)."""
    env = os.environ.get("SAGEDU_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "sagedu"


def _printer():
    from sympy.printing.str import StrPrinter

    class KernelPrinter(StrPrinter):
        """Prints exact rationals as ``_q(p, q)`` so that mpmath and arb keep them exact."""

        def _print_Rational(self, expr):
            return f"_q({expr.p}, {expr.q})"

        def _print_Half(self, expr):
            return "_q(1, 2)"

        def _print_Float(self, expr):
            return f"_q({expr!s}, 1)"

        def _print_Pow(self, expr, rational=False):
            from sympy import S

            b, e = expr.as_base_exp()
            if e == S.Half:
                return f"sqrt({self._print(b)})"
            if e == -S.Half:
                return f"(1/sqrt({self._print(b)}))"
            if e.is_Integer and int(e) < 0:
                return f"(1/({self._print(b)})**{-int(e)})"
            return f"({self._print(b)})**({self._print(e)})"

    return KernelPrinter({"full_prec": True})


def generate_source(name: str, args: Sequence, exprs: Sequence) -> str:
    """Python source of ``def name(*args): return (expr0, expr1, ...)`` with CSE."""
    import sympy

    replacements, reduced = sympy.cse(list(exprs), optimizations="basic")
    p = _printer()
    lines = [f"def {name}({', '.join(str(a) for a in args)}):"]
    for sym, sub in replacements:
        lines.append(f"    {sym} = {p.doprint(sub)}")
    body = ", ".join(p.doprint(e) for e in reduced)
    lines.append(f"    return ({body}{',' if len(reduced) == 1 else ''})")
    return "\n".join(lines) + "\n"


class Kernel:
    """A numerical function of fixed arguments returning a tuple of expressions.

    Parameters
    ----------
    name : str
        Name of the generated function (also the cache file's stem).
    build : callable
        Returns ``(args, exprs)``: SymPy symbols and expressions. Called only when the cached
        source is missing or stale.
    key : str
        Text that changes whenever the expressions change (for example their ``srepr``
        source); hashed into the cache file name.
    """

    def __init__(self, name: str, build: Callable[[], tuple[Sequence, Sequence]], key: str):
        self.name = name
        self._build = build
        self._key = key
        self._source: str | None = None
        self._compiled: dict[str, Callable] = {}

    @property
    def source(self) -> str:
        if self._source is None:
            digest = hashlib.sha256(self._key.encode()).hexdigest()[:16]
            path = cache_dir() / f"{self.name}-{digest}.py"
            try:
                self._source = path.read_text()
            except OSError:
                args, exprs = self._build()
                self._source = generate_source(self.name, args, exprs)
                try:
                    path.parent.mkdir(parents=True, exist_ok=True)
                    # write then rename: a reader never sees half a file
                    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
                    with os.fdopen(fd, "w") as fh:
                        fh.write(self._source)
                    os.replace(tmp, path)
                except OSError:
                    pass  # a read-only home only costs the regeneration next time
        return self._source

    def for_backend(self, backend: Backend) -> Callable:
        fn = self._compiled.get(backend.name)
        if fn is None:
            ns = dict(backend.namespace)
            exec(compile(self.source, f"<sagedu kernel {self.name}>", "exec"), ns)
            fn = ns[self.name]
            self._compiled[backend.name] = fn
        return fn

    def __call__(self, backend: Backend, *args):
        return self.for_backend(backend)(*args)

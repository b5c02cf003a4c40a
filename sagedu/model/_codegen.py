"""Turn SymPy expressions into fast numerical kernels, for every backend at once.

A kernel is Python source produced once from a list of SymPy expressions (after common
subexpression elimination) and executed in the namespace of a :class:`~sagedu.numbers.Backend`.
The same source therefore runs on float64 arrays, on object arrays of mpmath numbers and on
object arrays of arb balls; only the meaning of ``sqrt``, ``asinh`` ... changes. The float64
compiled path (:mod:`sagedu.compiled`) compiles the very same source with numba.

Generating the source costs SymPy time (differentiation, CSE), so the source is cached on disk
together with what the derivation found besides the expressions (the sparsity pattern of the
derivatives: ``meta``), so that a new process imports neither SymPy nor re-derives anything.
The cache key covers everything that shapes the generated text: the expressions' own key, the
source of the printer and of the generator, :data:`GENERATOR_VERSION`, the SymPy version and
the mode (plain source, or a compiled module). A changed printer therefore never loads a
stale kernel. Importing sagedu never builds a kernel.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import inspect
import json
import os
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from types import ModuleType

from sagedu.numbers._backend import Backend

__all__ = ["Kernel", "cache_dir", "cache_digest", "compiled_module", "GENERATOR_VERSION",
           "interval_source", "INTERVAL_FUNCTIONS"]

GENERATOR_VERSION = 2
"""Bumped whenever the layout of generated files changes (part of every cache key)."""

_META = "# sagedu-meta: "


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


@functools.cache
def _generator_fingerprint() -> str:
    """Text that changes whenever the generator could print something else."""
    try:
        from importlib.metadata import version

        sympy_version = version("sympy")
    except Exception:  # pragma: no cover - a source checkout of SymPy without metadata
        import sympy

        sympy_version = sympy.__version__
    return "|".join([str(GENERATOR_VERSION), sympy_version, inspect.getsource(_printer),
                     inspect.getsource(generate_source)])


def cache_digest(key: str, mode: str) -> str:
    """The cache file digest of a kernel: its key, the generator and the mode, hashed."""
    text = f"{mode}\0{key}\0{_generator_fingerprint()}"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _write_atomic(path: Path, text: str) -> None:
    """Write then rename: a reader (another process) never sees half a file."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only cache only costs the regeneration next time


class Kernel:
    """A numerical function of fixed arguments returning a tuple of expressions.

    Parameters
    ----------
    name : str
        Name of the generated function (also the cache file's stem).
    build : callable
        Returns ``(args, exprs)`` or ``(args, exprs, meta)``: SymPy symbols, expressions and
        a JSON-able dict stored with the source (:attr:`meta`). Called only when the cached
        source is missing or stale.
    key : str
        Text that changes whenever the expressions change (for example their module's
        source); hashed, with the generator's fingerprint, into the cache file name.
    """

    def __init__(self, name: str, build: Callable[[], tuple], key: str):
        self.name = name
        self._build = build
        self._key = key
        self._source: str | None = None
        self._meta: dict | None = None
        self._compiled: dict[str, Callable] = {}

    @property
    def path(self) -> Path:
        """The cache file of the generated source."""
        return cache_dir() / f"{self.name}-{cache_digest(self._key, 'source')}.py"

    @property
    def key(self) -> str:
        return self._key

    def _load(self) -> None:
        path = self.path
        try:
            text = path.read_text()
            first, _, body = text.partition("\n")
            if not first.startswith(_META):
                raise OSError("no meta line")
            meta = json.loads(first[len(_META):])
        except (OSError, ValueError):
            built = self._build()
            args, exprs = built[0], built[1]
            meta = built[2] if len(built) > 2 else {}
            body = generate_source(self.name, args, exprs)
            _write_atomic(path, _META + json.dumps(meta) + "\n" + body)
        self._source, self._meta = body, meta

    def _loaded(self) -> tuple[str, dict]:
        if self._source is None or self._meta is None:
            self._load()
        assert self._source is not None and self._meta is not None  # _load sets or raises
        return self._source, self._meta

    @property
    def source(self) -> str:
        """``def name(...)``: the generated source (the meta line removed)."""
        return self._loaded()[0]

    @property
    def meta(self) -> dict:
        """What ``build`` returned besides the expressions, cached with the source."""
        return self._loaded()[1]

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


_MODULES: dict[str, ModuleType] = {}


def compiled_module(name: str, source: str, mode: str) -> ModuleType:
    """Import generated ``source`` as a module backed by a real file in the cache.

    Compilers that cache their output next to the source (numba's ``cache=True``) need a real,
    unchanging file: the file is named by a digest of the source and ``mode`` and written once;
    a later process imports it again, and the compiler finds its own cache beside it.
    """
    digest = cache_digest(source, mode)
    stem = f"{name}-{digest}"
    hit = _MODULES.get(stem)
    if hit is not None:
        return hit
    path = cache_dir() / f"{stem}.py"
    try:
        same = path.read_text() == source
    except OSError:
        same = False
    if not same:
        _write_atomic(path, source)
    modname = "sagedu_generated_" + stem.replace("-", "_")
    spec = importlib.util.spec_from_file_location(modname, path)
    if spec is None or spec.loader is None or not path.exists():
        # unwritable cache: a temporary file still gives the compiler a source (no cache)
        fd, tmp = tempfile.mkstemp(suffix=".py")
        with os.fdopen(fd, "w") as fh:
            fh.write(source)
        spec = importlib.util.spec_from_file_location(modname, tmp)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load the generated module {modname}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[modname] = module
    spec.loader.exec_module(module)
    _MODULES[stem] = module
    return module


# ------------------------------------------------------------------ interval kernels
INTERVAL_FUNCTIONS = ("sqrt", "asinh", "sin", "cos", "log", "log1p", "exp", "Abs")
"""The elementary functions an interval kernel may call (each has an outward-rounded
enclosure ``i_<name>`` in :mod:`sagedu.compiled`'s interval room)."""


def interval_source(source: str, name: str | None = None) -> str:
    """The interval form of a generated kernel's ``source`` (:func:`generate_source`).

    Every argument, local and returned value becomes an interval, a pair ``(lo, hi)``; every
    operation a call of an outward-rounded interval function: ``a + b`` -> ``i_add(a, b)``,
    ``-`` ``i_sub``, ``*`` ``i_mul``, ``/`` ``i_div``, ``x**k`` (``k`` an integer)
    ``i_pow(x, k)``, unary minus ``i_neg``, ``sqrt(x)`` ``i_sqrt(x)`` (the names of
    :data:`INTERVAL_FUNCTIONS`), the exact rationals ``_q(p, q)`` ``i_q(p, q)`` and an
    integer literal ``c`` the point interval ``(c, c)``. The text is transformed, not
    re-derived: the interval kernel is the float kernel's own expression tree, operation by
    operation (the same CSE), so it encloses what the float kernel approximates.

    Parameters
    ----------
    source : str
        ``def f(args): ... return (...)``.
    name : str, optional
        The new function's name (default: the old one with ``_box`` appended).

    Returns
    -------
    str
        The source of the interval function.

    Raises
    ------
    ValueError
        A construct that has no interval form here (a float literal, a non-integer power, an
        unknown function).

    Examples
    --------
    >>> src = chr(10).join(["def f(x, y):", "    a = x*y + 2", "    return (sqrt(a)/x,)"])
    >>> print(interval_source(src), end="")
    def f_box(x, y):
        a = i_add(i_mul(x, y), (2.0, 2.0))
        return (i_div(i_sqrt(a), x),)
    """
    import ast

    ops = {ast.Add: "i_add", ast.Sub: "i_sub", ast.Mult: "i_mul", ast.Div: "i_div"}

    def literal(a):
        """The integer of a literal ``k`` or ``-k``, else None."""
        if isinstance(a, ast.UnaryOp) and isinstance(a.op, ast.USub):
            v = literal(a.operand)
            return None if v is None else -v
        if isinstance(a, ast.Constant) and isinstance(a.value, int) \
                and not isinstance(a.value, bool):
            return a.value
        return None

    def point(c):
        if isinstance(c, bool) or not isinstance(c, int) or abs(c) >= 2 ** 53:
            raise ValueError(f"no exact interval for the literal {c!r}")
        return f"({float(c)!r}, {float(c)!r})"

    def expr(node) -> str:
        if isinstance(node, ast.Name):
            return node.id
        if isinstance(node, ast.Constant):
            return point(node.value)
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.USub):
                v = literal(node)
                if v is not None:
                    return point(v)
                return f"i_neg({expr(node.operand)})"
            if isinstance(node.op, ast.UAdd):
                return expr(node.operand)
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, ast.Pow):
                k = node.right
                if isinstance(k, ast.Call) and isinstance(k.func, ast.Name) \
                        and k.func.id == "_q" and len(k.args) == 2:
                    # a half-integer power p/2: sqrt(x)**p (x >= 0 where it is defined)
                    pn, qn = (literal(a) for a in k.args)
                    if qn != 2 or not isinstance(pn, int):
                        raise ValueError(f"no interval power for {ast.unparse(node)}")
                    root = f"i_sqrt({expr(node.left)})"
                    if pn < 0:
                        return f"i_div((1.0, 1.0), i_pow({root}, {-pn}))"
                    return f"i_pow({root}, {pn})"
                kv = literal(k)
                if kv is None:
                    raise ValueError(f"no interval power for {ast.unparse(node)}")
                if kv < 0:
                    return f"i_div((1.0, 1.0), i_pow({expr(node.left)}, {-kv}))"
                return f"i_pow({expr(node.left)}, {kv})"
            op = ops.get(type(node.op))
            if op is not None:
                return f"{op}({expr(node.left)}, {expr(node.right)})"
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            fn = node.func.id
            if fn == "_q" and len(node.args) == 2:
                pv, qv = (literal(a) for a in node.args)
                if pv is not None and qv is not None:
                    point(pv), point(qv)  # exact as floats
                    return f"i_q({float(pv)!r}, {float(qv)!r})"
                raise ValueError(f"no exact interval for {ast.unparse(node)}")
            if fn in INTERVAL_FUNCTIONS and len(node.args) == 1:
                return f"i_{fn.lower()}({expr(node.args[0])})"
        raise ValueError(f"no interval form for {ast.unparse(node)}")

    (fdef,) = ast.parse(source).body
    if not isinstance(fdef, ast.FunctionDef):
        raise ValueError("not a function")
    new = name or f"{fdef.name}_box"
    lines = [f"def {new}({', '.join(a.arg for a in fdef.args.args)}):"]
    for st in fdef.body:
        if isinstance(st, ast.Assign) and len(st.targets) == 1 \
                and isinstance(st.targets[0], ast.Name):
            lines.append(f"    {st.targets[0].id} = {expr(st.value)}")
        elif isinstance(st, ast.Return) and isinstance(st.value, ast.Tuple):
            items = [expr(e) for e in st.value.elts]
            lines.append(f"    return ({', '.join(items)}{',' if len(items) == 1 else ''})")
        else:
            raise ValueError(f"no interval form for the statement {ast.unparse(st)}")
    return "\n".join(lines) + "\n"

"""The shape ARCHITECTURE.md promises, checked on the source: layers without import cycles, rooms of
at most 1,000 lines, no private name imported across modules, type hints on every public function,
and the old flat import paths still working with a DeprecationWarning.

The import graph is read from the source with :mod:`ast` (every ``import``, at module level or
inside a function: an import inside a function is still a dependency, it only runs later), so the
test needs nothing imported and sees what a reader of the code sees.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import warnings
from pathlib import Path

import pytest

import sagedu

ROOT = Path(sagedu.__file__).resolve().parent
MAX_LINES = 1000


def _modules() -> dict[str, Path]:
    mods = {}
    for p in sorted(ROOT.rglob("*.py")):
        parts = list(p.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        mods[".".join(parts)] = p
    return mods


MODULES = _modules()


def _imports(mod: str, path: Path) -> list[tuple[str, str | None]]:
    """(imported sagedu module, imported name or None) of every import statement in ``mod``."""
    is_pkg = path.name == "__init__.py"
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(a.name, None) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for a in node.names:
                full = f"{target}.{a.name}"
                # ``from pkg import _mod`` imports a private name too (the module ``_mod``)
                out.append((full if full in MODULES else target, a.name))
    return [(t, n) for t, n in out if t == "sagedu" or t.startswith("sagedu.")]


def _owner(target: str) -> str | None:
    while target and target not in MODULES:
        target = target.rpartition(".")[0]
    return target or None


def import_graph() -> dict[str, set[str]]:
    """Module -> the sagedu modules it imports (a module's own package ``__init__`` excluded:
    Python has run it before the module, it adds no order)."""
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for m, p in MODULES.items():
        for target, _ in _imports(m, p):
            t = _owner(target)
            if t and t != m and not (MODULES[t].name == "__init__.py" and m.startswith(t + ".")):
                graph[m].add(t)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_cycle_finder_finds_a_planted_cycle():
    """The check can fail: a graph with a -> b -> c -> a (and d alone) has one cycle."""
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_cycles():
    found = cycles(import_graph())
    assert not found, "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


def test_every_module_at_most_1000_lines():
    long = {m: n for m, p in MODULES.items()
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines: {long}"


def test_no_private_name_imported_across_modules():
    bad = [f"{m} imports {name} from {target}" for m, p in MODULES.items()
           for target, name in _imports(m, p)
           if name and name.startswith("_") and not name.startswith("__")]
    assert not bad, "\n".join(bad)


def _public_functions():
    """(module, name, function) of every public function and public method of a public class
    named in a module's ``__all__``."""
    for m in MODULES:
        if m.endswith("__main__"):
            continue
        mod = importlib.import_module(m)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name, None)
            if inspect.isfunction(obj) and obj.__module__ == m:
                yield m, name, obj
            elif inspect.isclass(obj) and obj.__module__ == m:
                for attr, fn in vars(obj).items():
                    fn = fn.fget if isinstance(fn, property) else fn
                    if isinstance(fn, (staticmethod, classmethod)):
                        fn = fn.__func__
                    # (fn.__module__: not what typing.Protocol puts in as a protocol's __init__)
                    if inspect.isfunction(fn) and fn.__module__ == m \
                            and (not attr.startswith("_") or attr == "__init__"):
                        yield m, f"{name}.{attr}", fn


def _missing_hints(fn) -> list[str]:
    sig = inspect.signature(fn)
    missing = [p.name for p in sig.parameters.values()
               if p.name not in ("self", "cls") and p.annotation is inspect.Parameter.empty]
    if sig.return_annotation is inspect.Signature.empty and fn.__name__ != "__init__":
        missing.append("return")
    return missing


def test_every_public_function_has_type_hints():
    bad = [f"{m}.{name}: {', '.join(miss)}" for m, name, fn in _public_functions()
           if (miss := _missing_hints(fn))]
    assert not bad, f"{len(bad)} public functions without type hints:\n" + "\n".join(bad)


@pytest.mark.parametrize("old", ["workspace", "cable", "robots", "search", "widgets.common"])
def test_old_import_paths_warn_and_work(old):
    """The flat layout's paths (sagedu.workspace ...) import with a DeprecationWarning naming the
    new home, and give the same objects as the new paths."""
    from sagedu._compat import MOVED

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mod = importlib.import_module(f"sagedu.{old}")
    new = importlib.import_module("sagedu." + MOVED[old][0])
    name = next(n for n in new.__all__ if not n.startswith("_"))
    assert getattr(mod, name) is getattr(new, name)
    if caught:  # the first import of the stand-in warns; a later one is cached in sys.modules
        assert issubclass(caught[0].category, DeprecationWarning)
        assert "moved" in str(caught[0].message)


def test_old_path_warning_names_the_callers_line():
    """The warning points at the importing line (so Python's default filters show it in
    ``__main__`` and a notebook), not at the import machinery."""
    import subprocess
    import sys

    code = "import warnings; warnings.simplefilter('always')\nfrom sagedu.pose import Pose\n"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "<string>:2: DeprecationWarning: sagedu.pose moved: import from sagedu.model" \
        in out.stderr, out.stderr

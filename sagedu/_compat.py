"""The import paths of sagedu before its subpackages by layer keep working, with a warning.

``from sagedu.workspace import cross_section`` (the old flat layout) still runs: the module
``sagedu.workspace`` is a stand-in that forwards every name to the modules that hold it now, and
importing it warns (``DeprecationWarning``) with the new home. New code imports from the
subpackages (``from sagedu.analyses import cross_section``) or from ``sagedu`` itself.

A stand-in forwards reads only: assigning to one of its names (``monkeypatch.setattr``) does not
reach the module that defines the name; patch that module (``sagedu.analyses._cross_sections``).
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types
import warnings

__all__ = ["MOVED", "install", "old_module", "public"]

#: old module -> the modules that hold its names now (searched in this order)
MOVED: dict[str, tuple[str, ...]] = {
    "backend": ("numbers._backend",),
    "exact": ("numbers._exact",),
    "docstrings": ("_docstrings",),
    "symbolic": ("model._symbolic",),
    "codegen": ("model._codegen",),
    "latex": ("model._latex",),
    "cable": ("model._cable",),
    "cable_models": ("model._cable_models",),
    "pose": ("model._pose",),
    "robot": ("model._robot",),
    "robots": ("model.robots",),
    "kinematics": ("model._kinematics", "model._layout"),
    "geometry": ("model._geometry",),
    "jit": ("compiled._jit",),
    "jitcore": ("compiled._jitcore", "compiled._jitsolve", "model._scalar"),
    "newton": ("solvers._newton",),
    "certify": ("solvers._certify",),
    "tubes": ("continuation._tubes",),
    "solutions": ("analyses._solutions", "analyses._ik_search", "analyses._fk_search",
                  "analyses._fk_starts", "analyses._engine"),
    "search": ("analyses._fk_search", "analyses._coverage", "analyses._engine",
               "analyses._fk_starts", "analyses._rotations", "analyses._twist",
               "analyses._solutions"),
    "tension": ("analyses._tension",),
    "singularity": ("analyses._folds", "analyses._classify", "solvers._rank",
                    "systems._fold_systems"),
    "singular_roots": ("analyses._singular_roots",),
    "branch_ends": ("analyses._branch_ends",),
    "workspace": ("analyses._cross_sections", "analyses._paths", "analyses._cusps",
                  "analyses._combined", "systems._curve_systems", "systems._augmented",
                  "continuation._curves"),
    "fk_curves": ("analyses._fk_curves", "analyses._combined"),
    "examples": ("paper._examples",),
    "reproduce": ("paper._reproduce",),
    "figures": ("paper.figures",),
    "plots": ("presentation.plots",),
    "nbutil": ("presentation._nbutil",),
    "progress": ("presentation._progress",),
    "app": ("presentation._app",),
    "widgets": ("presentation.widgets",),
    "widgets.common": ("presentation.widgets._common",),
    "widgets.cable": ("presentation.widgets._cable",),
    "widgets.kinematics": ("presentation.widgets._kinematics",),
    "widgets.symmetric": ("presentation.widgets._symmetric",),
    "widgets.marionet_fold": ("presentation.widgets._marionet_fold",),
    "widgets.cogiro_fold": ("presentation.widgets._cogiro_fold",),
    "widgets.workspace": ("presentation.widgets._workspace",),
}


def _caller_level() -> int:
    """The ``stacklevel`` that names the first frame outside the import machinery and this module
    (so that the warning points at the user's import line and Python's filters see it there).

    ``warnings.warn`` itself skips the frames of ``importlib._bootstrap`` when it counts a
    ``stacklevel`` above 1, so only the other frames are counted here."""
    frame: types.FrameType | None = sys._getframe(1)
    level = 1
    while frame is not None:
        internal = frame.f_code.co_filename.startswith("<frozen importlib")
        # this module, importlib.import_module and sagedu's module __getattr__ are the way in
        if not internal and frame.f_globals.get("__name__") not in (__name__, "importlib",
                                                                     "sagedu"):
            break
        if not internal:
            level += 1
        frame = frame.f_back
    return level


class _StandIn(types.ModuleType):
    """An old module: every attribute read from the modules of :data:`MOVED`."""

    def __init__(self, name: str, targets: tuple[str, ...]):
        super().__init__(name, f"Moved: use {', '.join('sagedu.' + t for t in targets)}.")
        self.__targets = targets
        if any(old.startswith(name[7:] + ".") for old in MOVED):
            # an old package (sagedu.widgets): its old submodules are found by the finder
            self.__path__: list[str] = []

    def _modules(self) -> list[types.ModuleType]:
        return [importlib.import_module("sagedu." + t) for t in self.__targets]

    def __getattr__(self, name: str):
        for mod in self._modules():
            if hasattr(mod, name):
                return getattr(mod, name)
        raise AttributeError(f"module {self.__name__!r} has no attribute {name!r}")

    def __dir__(self) -> list[str]:
        return sorted({n for mod in self._modules() for n in dir(mod)})


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds ``sagedu.<old>`` for the names of :data:`MOVED` (nothing else)."""

    def find_spec(self, fullname, path=None, target=None):
        if fullname.startswith("sagedu.") and fullname[7:] in MOVED:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        old = spec.name[7:]
        targets = MOVED[old]
        warnings.warn(f"sagedu.{old} moved: import from "
                      f"{' or '.join(dict.fromkeys('sagedu.' + public(t) for t in targets))}",
                      DeprecationWarning, stacklevel=_caller_level())
        return _StandIn(spec.name, targets)

    def exec_module(self, module) -> None:
        pass


def public(target: str) -> str:
    """The public namespace of a module path: the module if public, else its package."""
    parts = target.split(".")
    while len(parts) > 1 and parts[-1].startswith("_"):
        parts.pop()
    return ".".join(parts)


def install() -> None:
    """Put the finder for the old paths on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.append(_Finder())


def old_module(name: str) -> types.ModuleType:
    """``sagedu.<name>`` of the old layout, imported through the finder (with its warning)."""
    return importlib.import_module(f"sagedu.{name}")

"""Every system class of sagedu satisfies :class:`sagedu.systems.SquareSystem`, the protocol that
Newton, the certificates, the walk and the tracers use: the kinematic ``System`` and the six
augmented systems of the analyses (Moore-Spence, determinant, pinned, length curve, fold curve,
combined). Checked on instances (``isinstance`` with the runtime-checkable protocol) and on the
signatures of the methods (callable with the unknown vector and a backend, positionally).
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from sagedu import robots
from sagedu.analyses import ik_solutions
from sagedu.paper import MARIONET_POSE, marionet_ik
from sagedu.systems import (
    CombinedSystem,
    DeterminantSystem,
    DifferentiableSystem,
    FoldCurve,
    LengthCurve,
    MooreSpence,
    Pinned,
    Plane,
    SquareSystem,
    full_system,
    plane_system,
)

#: protocol method -> the positional arguments a caller passes (besides self)
METHODS = {"unknown_scale": 1, "residual": 2, "jacobian": 2}
PROPERTIES = ("n_unknowns", "n_equations", "is_square", "names", "positive", "equation_scale")


_POINTS: dict[str, np.ndarray] = {}


@pytest.fixture(scope="module")
def points(systems) -> dict[str, np.ndarray]:
    """A point in the unknowns of each system (where its residual is defined)."""
    return _POINTS


@pytest.fixture(scope="module")
def systems() -> dict[str, object]:
    robot, ik, u = marionet_ik()
    aug = ik.free("x")
    y0 = aug.pack(*ik.unpack(u))
    plane = plane_system(robots.marionet_crane(), Plane.parse("z=2"), 1.196, 11.83)
    yp = plane.pack(q=plane.q, L0=np.full(6, 15.0), Fx=np.full(6, 100.0),
                    Fz=np.full(6, -100.0), alpha=plane.alpha)
    s = ik_solutions(robot, MARIONET_POSE, max_starts=3)[0]
    full = full_system(robot, s.system.q)
    y6 = full.pack(q=s.system.q, L0=s.L0, Fx=s.Fx, Fz=s.Fz, alpha=s.alpha)
    ms = MooreSpence(aug, "x", y0, np.ones(aug.n_equations))
    fc = FoldCurve(plane, yp, np.ones(24))
    cs = CombinedSystem(full, Plane.parse("z=2"), y6, np.ones(24), np.ones(24))
    _POINTS.update({
        "System": np.asarray(u, dtype=float), "MooreSpence": ms.pack(y0, np.ones(24)),
        "DeterminantSystem": y0, "Pinned": yp, "LengthCurve": yp,
        "FoldCurve": fc.pack(yp, np.ones(24)),
        "CombinedSystem": cs.pack(cs.reduce(y6), np.ones(24), np.ones(24)),
    })
    return {
        "System": ik,
        "MooreSpence": ms,
        "DeterminantSystem": DeterminantSystem(aug, "x", y0),
        "Pinned": Pinned(LengthCurve(plane, 2, 25.0), 1, 11.83),
        "LengthCurve": LengthCurve(plane, 2, 25.0),
        "FoldCurve": fc,
        "CombinedSystem": cs,
    }


NAMES = ["System", "MooreSpence", "DeterminantSystem", "Pinned", "LengthCurve", "FoldCurve",
         "CombinedSystem"]


@pytest.mark.parametrize("name", NAMES)
def test_every_system_class_satisfies_the_protocol(systems, name):
    system = systems[name]
    assert type(system).__name__ == name
    assert isinstance(system, SquareSystem)
    assert isinstance(system.n_unknowns, int) and isinstance(system.n_equations, int)
    assert len(system.names) == system.n_unknowns
    assert len(system.equation_scale) == system.n_equations
    assert system.is_square == (system.n_unknowns == system.n_equations)
    assert all(0 <= k < system.n_unknowns for k in system.positive)


@pytest.mark.parametrize("name", NAMES)
def test_protocol_methods_take_u_and_a_backend_positionally(systems, name):
    cls = type(systems[name])
    for meth, nargs in METHODS.items():
        sig = inspect.signature(getattr(cls, meth))
        sig.bind(None, *([None] * nargs))  # self, u (, bk): raises TypeError if incompatible
        if nargs == 2:
            assert list(sig.parameters.values())[2].default is None, f"{meth}: bk defaults to None"
    for prop in PROPERTIES:
        assert hasattr(cls, prop) or prop in vars(systems[name]), prop


@pytest.mark.parametrize("name", NAMES)
def test_residual_and_jacobian_have_the_protocols_shapes(systems, points, name):
    system, u = systems[name], points[name]
    assert u.shape == (system.n_unknowns,)
    F, J = system.residual(u), system.jacobian(u)
    assert F.shape == (system.n_equations,)
    assert J.shape == (system.n_equations, system.n_unknowns)
    assert system.unknown_scale(u).shape == (system.n_unknowns,)


def test_which_systems_have_higher_derivatives(systems):
    """The certificates need ``derivatives``: every class but the determinant system has them."""
    have = {n for n in NAMES if isinstance(systems[n], DifferentiableSystem)}
    assert have == set(NAMES) - {"DeterminantSystem"}


def test_an_object_missing_a_member_is_not_a_system():
    class Almost:
        n_unknowns = n_equations = 1
        is_square = True
        names = ["a"]
        positive = np.array([], int)
        equation_scale = np.ones(1)

        def unknown_scale(self, u):
            return np.ones(1)

        def residual(self, u, bk=None):
            return np.zeros(1)

    assert not isinstance(Almost(), SquareSystem)  # no jacobian
    Almost.jacobian = lambda self, u, bk=None: np.zeros((1, 1))
    assert isinstance(Almost(), SquareSystem)

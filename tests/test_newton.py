"""Newton's method (``sagedu.newton``): convergence in float64 and mpmath, the reports, the
errors, the positivity damping, and ``polish``.

The reference root is MARIONET-CRANE's IK solution 0 at the paper's pose (section III.A.2)
refined here by an undamped mpmath Newton at 90 digits written in the test helpers
(``_helpers_solvers.mp_newton``, independent of ``sagedu.newton``); its scaled residual is
checked to be below 1e-75 before it is used.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from _helpers_solvers import (
    marionet_solution,
    mp_newton,
    random_direction,
    scaled_distance_mp,
    scaled_residual,
)

import sagedu
from sagedu import ConvergenceError, InvalidInputError
from sagedu.solvers._newton import DAMPINGS


@pytest.fixture(scope="module")
def marionet():
    """``(system, u, root_90)``: the IK system at the paper's pose, the float solution of
    ``ik_solutions(robot, pose, seed=0, patience=30)[0]`` and the 90-digit root near it."""
    system, u = marionet_solution(0)
    root = mp_newton(system, u, 90)
    with mpmath.workdps(90):
        assert scaled_residual(system, root) < mpmath.mpf(10) ** -75
    return system, u, root


def _start(system, u, rel, seed):
    """``u`` moved by ``rel`` (scaled max norm) in a random direction."""
    rng = np.random.default_rng(seed)
    return u + rel * system.unknown_scale(u) * random_direction(rng, len(u))


# ----------------------------------------------------------------------------- convergence


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize(
    ("dps", "tol"),
    [(None, 1e-11), (30, 1e-25), (50, 1e-45)],
    ids=["float64", "dps30", "dps50"],
)
def test_converges_from_perturbed_solution(marionet, dps, tol, seed):
    """From 1 % (scaled) away from the root, Newton converges at float64, 30 and 50 digits,
    to the 90-digit root within ``tol`` (scaled max norm), and its report is honest.

    Tolerances: the stopping test is a scaled correction below 1e-13 (float) or 10**(3-dps);
    with a condition number of J_IK of about 1e2-1e3 at this pose (3e-3 before the fold),
    the error of the last iterate is at most ~1e3 units of the working precision: 1e-11
    (float64), 1e-25 and 1e-45 leave that margin and still fail on any loss of quadratic
    convergence or on a convergence to another root (the other solution is 0.3 away).
    """
    system, u, root = marionet
    u0 = _start(system, u, 1e-2, seed)
    res = sagedu.newton(system, u0, dps=dps)
    assert isinstance(res, sagedu.NewtonResult)
    assert res.converged is True and bool(res)
    assert res.dps == dps
    assert isinstance(res.iterations, int) and 1 <= res.iterations <= 20
    assert res.message.startswith("converged")
    if dps is None:
        assert res.u.dtype == float
    else:
        assert all(isinstance(x, mpmath.mpf) for x in res.u)
    err = scaled_distance_mp(res.u, root, system.unknown_scale(u), 90)
    assert err < tol, (err, res)
    # the reported residual is the scaled residual at the returned point (recomputed here at
    # the working precision); both must be at rounding level
    with mpmath.workdps(dps or 16):
        recomputed = float(scaled_residual(system, res.u))
    assert recomputed <= 10 * res.residual_norm + 1e-300
    assert res.residual_norm < (1e-12 if dps is None else 10.0 ** (3 - dps))
    assert res.solution is res.u


def test_quadratic_convergence_iteration_counts(marionet):
    """From 1e-6 away, float Newton needs at most 3 iterations and 50-digit Newton at most 6
    (quadratic convergence: each step doubles the correct digits, 6 -> 12 -> 24 -> 48)."""
    system, u, _ = marionet
    u0 = _start(system, u, 1e-6, 7)
    assert sagedu.newton(system, u0).iterations <= 3
    assert sagedu.newton(system, u0, dps=50).iterations <= 6


# ----------------------------------------------------------------------------- failure modes


def test_solution_raises_when_not_converged(marionet):
    """One iteration from 50 % away cannot converge: ``converged`` is False, the message says
    why, and ``.solution`` raises ConvergenceError (a failed run never looks like a root)."""
    system, u, _ = marionet
    res = sagedu.newton(system, u * 1.5, max_iter=1)
    assert res.converged is False and not bool(res)
    assert res.iterations == 1
    assert res.message and "converged" != res.message
    assert math.isfinite(res.residual_norm) and res.residual_norm > 1e-6
    with pytest.raises(ConvergenceError):
        _ = res.solution


@pytest.mark.parametrize(
    ("name", "value"),
    [("Fx_1", 0.0), ("Fx_4", -1.0), ("L0_2", 0.0), ("L0_6", -3.0)],
)
def test_nonpositive_start_raises(marionet, name, value):
    """A start with some Fx <= 0 or L0 <= 0 is outside eq. 2's domain: InvalidInputError
    (not a silent run), naming the offending unknown."""
    system, u, _ = marionet
    u0 = u.copy()
    u0[system.index(name)] = value
    with pytest.raises(InvalidInputError, match=name):
        sagedu.newton(system, u0)
    with pytest.raises(InvalidInputError):
        sagedu.newton(system, u0, dps=30)


@pytest.mark.parametrize("size", [17, 19, 0])
def test_wrong_length_start_raises(marionet, size):
    system, u, _ = marionet
    u0 = np.resize(u, size)
    with pytest.raises(InvalidInputError):
        sagedu.newton(system, u0)


def test_non_square_system_raises(marionet):
    """Freeing x (with the angles and eq. 3) gives 25 unknowns for 24 equations: Newton
    refuses it with InvalidInputError."""
    system, u, _ = marionet
    aug = system.free("x")
    assert not aug.is_square
    q, L0, Fx, Fz, alpha = system.unpack(u)
    y = aug.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=alpha)
    with pytest.raises(InvalidInputError):
        sagedu.newton(aug, y)


def test_non_finite_start_raises(marionet):
    system, u, _ = marionet
    u0 = u.copy()
    u0[13] = np.nan
    with pytest.raises(InvalidInputError):
        sagedu.newton(system, u0)


# ----------------------------------------------------------------------------- damping


def test_fx_stays_positive_near_fx_zero(marionet):
    """Started with Fx_1 = 1e-6 N (near the Irvine singularity Fx = 0), the undamped Newton
    step would make some Fx negative (checked: the test is meaningful); sagedu's damped
    iterates keep every Fx and L0 > 0 and converge back to the root.

    The iterates are observed by re-running with ``max_iter = 1, 2, ...`` (the method is
    deterministic and a non-converged run returns its last iterate).
    """
    system, u, root = marionet
    u0 = u.copy()
    k = system.index("Fx_1")
    u0[k] = 1e-6
    F = system.residual(u0)
    J = system.jacobian(u0)
    full = u0 + np.linalg.solve(J, -F)
    pos = system.positive
    assert (full[pos] <= 0).any(), "the undamped step keeps Fx > 0: the case tests nothing"
    final = sagedu.newton(system, u0)
    assert final.converged
    for m in range(1, final.iterations + 1):
        it = sagedu.newton(system, u0, max_iter=m).u
        assert (it[pos] > 0).all(), (m, it[pos])
    assert scaled_distance_mp(final.u, root, system.unknown_scale(u), 90) < 1e-11


def test_natural_damping_next_to_the_fold(marionet):
    """Warm start at x_g = 1.19 from the solution at 1.196 (6 mm away; this branch lies
    between two folds, at x_g = 1.19895 and near 1.1856, so J_IK is nearly singular all
    along it): residual damping halves the long steps again and again and does not converge
    in 60 iterations, nor does the default (hybrid: its first step is longer than
    HYBRID_STEP); natural damping converges in at most 10, to the root that residual Newton
    reaches when x_g goes down in 0.6 mm steps (each warm-started from the last), to 1e-10
    scaled: the same root by another path."""
    system, u, _ = marionet
    target = system.with_values(x=1.19)
    assert not sagedu.newton(target, u, damping="residual").converged
    assert not sagedu.newton(target, u).converged
    natural = sagedu.newton(target, u, damping="natural")
    assert natural.converged and natural.iterations <= 10
    v = u.copy()
    for x in np.linspace(1.196, 1.19, 11)[1:]:
        res = sagedu.newton(system.with_values(x=float(x)), v, damping="residual")
        assert res.converged, (x, res.message)
        v = res.u
    assert np.max(np.abs(natural.u - v) / system.unknown_scale(v)) < 1e-10


def test_damping_choices(marionet):
    """Every damping converges from 1e-4 away (3 iterations: the full steps are accepted); an
    unknown damping is refused by name."""
    system, u, _ = marionet
    start = _start(system, u, 1e-4, 3)
    for damping in DAMPINGS:
        res = sagedu.newton(system, start, damping=damping)
        assert res.converged and res.iterations <= 4, (damping, res.iterations)
    with pytest.raises(InvalidInputError, match="damping"):
        sagedu.newton(system, start, damping="armijo")


# ----------------------------------------------------------------------------- polish


def test_polish_to_40_digits(marionet):
    """``polish(system, u, 40)`` returns an mpmath solution whose scaled residual evaluated
    at 60 digits is below 1e-38 (rows scaled by 1 m and by the weight: the Irvine rows are
    ~10 m, so this is 1e-38 relative or better), and which agrees with the 90-digit root to
    1e-38 (the condition number of J_IK here is ~1e2)."""
    system, u, root = marionet
    res = sagedu.polish(system, u, 40)
    assert res.converged
    assert all(isinstance(x, mpmath.mpf) for x in res.u)
    with mpmath.workdps(60):
        assert scaled_residual(system, res.u) < mpmath.mpf(10) ** -38
    assert scaled_distance_mp(res.u, root, system.unknown_scale(u), 90) < 1e-38


def test_polish_rejects_nonpositive_digits(marionet):
    system, u, _ = marionet
    with pytest.raises(InvalidInputError):
        sagedu.polish(system, u, 0)

"""Folds as stability events and the jump past a fold (issue 20, items 4 and 7; section IV.A).

On the short form of the experiment (:func:`sagedu.paper.cogiro_fk_study`, ``short=True``: the
FK branch from COGIRO's IK pose (1, 0, 2) through its folds, computed here afresh): the index
of ``K`` changes by exactly one at each fold (a saddle-node), the branch is stable from its
start down to its first fold, and the platform released just past that fold follows the
steepest descent of the energy to a certified, proved-stable FK solution at those lengths,
the one stable solution the complete search finds there. The energy along the path is checked
against a closed form written here (each cable's energy as the Legendre transform of its
complementary energy, plus the platform's weight), independent of the path's own merit.
"""

from __future__ import annotations

import json

import mpmath
import numpy as np
import pytest

import sagedu.paper._paper as paper
from sagedu import robots
from sagedu.analyses import (
    fk_search,
    identify,
    past_fold_lengths,
    release_from_fold,
    stability,
    stability_at,
    stability_events,
    steepest_descent,
)
from sagedu.model import cable_forces
from sagedu.model._kinematics import cable_geometry
from sagedu.solvers import certify
from sagedu.systems import fk_system


def closed_form_energy(robot, L0, q, dps: int = 40) -> float:
    """The potential energy at pose ``q`` (J, up to a constant of the lengths): the platform's
    weight times the height of C, plus per cable ``V = Fx x + Fz z - Phi(Fx, Fz)``, where
    ``Phi`` is the cable's complementary energy, ``dPhi/dFx = x`` and ``dPhi/dFz = z`` on eq.
    2: ``Phi = L0 (Fx^2 + Fz^2) / 2EA - w L0^2 Fz / 2EA + (1/w) int_{Fz - w L0}^{Fz}
    sqrt(Fx^2 + s^2) ds`` (in mpmath: the integral's two terms are some 1e12 J at the folds'
    tensions, their difference some 1e7)."""
    d, _ = cable_geometry(robot, np.asarray(q, dtype=float))
    rho, z = np.hypot(d[:, 0], d[:, 1]), d[:, 2]
    L0 = np.asarray(L0, dtype=float)
    Fx, Fz = cable_forces(rho, z, L0, robot.EA, robot.mu, robot.g)
    with mpmath.workdps(dps):
        mp = mpmath.mpf
        V = mp(float(robot.weight)) * mp(float(q[2]))
        for i in range(robot.n):
            fx, fz, l0 = mp(float(Fx[i])), mp(float(Fz[i])), mp(float(L0[i]))
            EA, w = mp(float(robot.EA[i])), mp(float(robot.mu[i])) * mp(float(robot.g))

            def G(s, fx=fx):
                return (s * mpmath.sqrt(fx ** 2 + s ** 2) + fx ** 2 * mpmath.asinh(s / fx)) / 2

            phi = (l0 * (fx ** 2 + fz ** 2) / (2 * EA) - w * l0 ** 2 * fz / (2 * EA)
                   + (G(fz) - G(fz - w * l0)) / w)
            V += fx * mp(float(rho[i])) + fz * mp(float(z[i])) - phi
        return float(V)


@pytest.fixture(scope="module")
def study():
    return paper.cogiro_fk_study(short=True, cache=False)


@pytest.fixture(scope="module")
def branches(study):
    return stability_events(study)


@pytest.fixture(scope="module")
def jump(study):
    L0 = np.asarray(past_fold_lengths(study, 0), dtype=float)
    return release_from_fold(study, 0,
                             energy=lambda q: closed_form_energy(study.robot, L0, q))


def test_closed_form_energy_has_the_static_rows_as_its_twist_gradient():
    """The test's own energy against E_s (central differences along twists, symmetric robot
    10 cm and some degrees off its equilibrium): what makes it a check of the path's merit."""
    from sagedu.analyses import GradientFlow
    from sagedu.analyses._rotations import rotation_step
    from sagedu.paper import symmetric_fk

    robot, fk, u = symmetric_fk()
    L0 = np.asarray(fk.L0, dtype=float)
    q = np.asarray(u[:6], dtype=float) + [0.05, -0.03, 0.02, 0.01, 0.02, -0.03]
    _, Es, _ = GradientFlow(fk).at(q)
    h, grad = 1e-6, []
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        grad.append((closed_form_energy(robot, L0, rotation_step(q, e))
                     - closed_form_energy(robot, L0, rotation_step(q, -e))) / (2 * h))
    # central differences of h = 1e-6 on an energy of some 1e4 J: ~1e-6 relative
    assert np.allclose(grad, Es, rtol=1e-6, atol=1e-5 * np.abs(Es).max())


def test_index_changes_by_exactly_one_at_every_fold_of_the_short_study(branches):
    """Item 4: along the branch the index changes by one at each fold (saddle-node), on both
    sides proved (certified points, arb L D L^T), and the fold's null vector is K's singular
    direction (|cos| = 1 to 1e-6: the issue's MoorPy check found 1.000000)."""
    (b,) = branches
    assert len(b.folds) >= 2
    for f in b.folds:
        assert f.changes_by_one, f.describe()
        assert f.evidence == "proved", f.describe()
        assert f.before.certified and f.after.certified
    located = [f for f in b.folds if f.null_alignment is not None]
    assert len(located) >= 2  # the first fold and the partner chain's
    for f in located:
        assert f.null_alignment > 1 - 1e-6
        # the eigenvalue through zero: tiny against the branch's (some 1e2 to 1e6 N/m)
        assert abs(f.smallest_at_fold) < 1e-3
    # the first fold: stable before the turn (the reference branch), index 1 after it
    first = b.folds[0]
    assert first.stable_side == "before" and (first.before.index, first.after.index) == (0, 1)


def test_reference_branch_is_stable_from_its_start_to_its_fold(study, branches):
    """The branch from the IK pose (1, 0, 2) at L0^1 = 10.489: stable (proved) at its start and
    at its last regular point before the fold at 3.6948 m (the issue's MoorPy finding)."""
    (b,) = branches
    assert b.start.stable and b.start.evidence == "proved"
    assert b.end.stability.stable and b.end.evidence == "proved"
    assert b.stable_to_fold and b.end_kind == "fold"
    assert abs(float(study.ends[0].fold.value) - 3.6948) < 1e-4
    # the end point lies just above the fold (the branch comes down to it)
    assert 0 < b.end.value - float(study.ends[0].fold.value) < 0.05


def test_jump_lands_on_a_proved_stable_certified_fk_solution_past_the_fold(study, jump):
    """Item 4, "where the platform goes": the landing is certified for the FK system at the
    lengths past the fold (checked afresh here on a system built from those lengths), proved
    stable, far from the fold's pose (a jump, not a creep), and it is the one stable solution
    of the search there (seeded; the complete search of reproduce found its 4 solutions by
    start 23 of 2000, so 300 starts find them)."""
    L0 = past_fold_lengths(study, 0)
    fold = study.ends[0].fold
    assert float(L0[0]) == pytest.approx(float(fold.value) - 1e-3, abs=1e-9)
    assert L0[1:] == [repr(float(x)) for x in paper.COGIRO_L0[1:]]
    system = fk_system(study.robot, L0)
    cert = certify(system, jump.landing.u)
    assert cert.certified and jump.landing.certificate.certified
    assert jump.landing_stability.stable and jump.landing_stability.evidence == "proved"
    assert jump.landing_evidence == "proved" and jump.evidence == "numerical"
    q = np.asarray(jump.landing.state["pose"], dtype=float)
    assert np.linalg.norm(q[:3] - np.asarray(fold.state["pose"][:3], dtype=float)) > 0.5
    sols = fk_search(robots.cogiro(), L0, above_anchors=True, max_starts=300,
                      hop=False)
    verdicts = [stability(s) for s in sols]
    stable = [k for k, v in enumerate(verdicts) if v.stable]
    assert len(stable) == 1 and all(v.evidence == "proved" for v in verdicts)
    k, how = identify(certify(system, jump.landing.u, domain_factor=1e4), list(sols))
    assert (k, how) == (stable[0], "proved")


def test_descent_decreases_the_energy_and_its_merit_is_the_energy(jump):
    """The path: the closed-form energy (this module's, not the path's) decreases at every
    accepted step (to its float noise, 1e-6 J on some 1e7 J terms), and the path's merit
    (the line integral of E_s) equals its drop to 1e-3 relative (trapezoidal rule); the
    static residual ends below 1e-9 m g."""
    p = jump.path
    assert p.converged and p.residual[-1] < 1e-9 and p.potential is not None
    V = p.potential - p.potential[0]
    assert np.all(np.diff(V) <= 1e-6), np.diff(V).max()
    assert V[-1] < -1e3  # the energy released by the jump (J)
    assert p.energy[-1] == pytest.approx(V[-1], rel=1e-3)
    assert np.all(np.diff(p.energy) <= 0)
    # the start is a saddle's ghost: the smallest eigenvalue is negative there, positive at
    # the landing (the scaled stiffness, N/m)
    assert p.smallest[0] < 0 < p.smallest[-1]
    assert p.smallest[-1] == pytest.approx(jump.landing_stability.eigenvalues[0], rel=1e-6)


def test_jump_and_fold_stability_to_dict_are_json_with_their_evidence(jump, branches):
    """Every claim of the JSON states its evidence (the rule of tests/test_cli_evidence.py)."""
    from test_cli_evidence import missing_evidence

    assert missing_evidence({"branches": [b.to_dict() for b in branches]}) == []
    assert missing_evidence({"jump": jump.to_dict(max_points=50)}) == []
    d = json.loads(json.dumps(jump.to_dict(max_points=50)))
    assert d["landing_evidence"] == "proved" and d["evidence"] == "numerical"
    assert d["path_evidence"] == "numerical" and d["landing"]["stability"]["stable"] is True
    assert 2 <= len(d["path"]["poses"]) <= 52 and d["path"]["poses"][0] == jump.path.q[0].tolist()
    assert d["path"]["poses"][-1] == jump.path.q[-1].tolist()
    assert "branch 1 ends at the fold L0_1 = 3.69479" in jump.describe()


def test_steepest_descent_from_a_displaced_stable_pose_comes_back():
    """The symmetric robot (section III.A.1) released 20 cm and 0.1 rad off its stable
    equilibrium descends back to it, the energy decreasing (the closed form)."""
    from sagedu.paper import symmetric_fk

    robot, fk, u = symmetric_fk()
    L0 = np.asarray(fk.L0, dtype=float)
    q0 = np.asarray(u[:6], dtype=float) + [0.2, 0.0, 0.0, 0.1, 0.0, 0.0]
    path = steepest_descent(fk, q0, energy=lambda q: closed_form_energy(robot, L0, q))
    assert path.converged and np.allclose(path.q[-1], u[:6], atol=1e-6)
    assert np.all(np.diff(path.potential) <= 1e-8)
    assert stability_at(fk, path.u).stable


def test_notebook_06_jump_explorer_plays_the_descent(jump):
    """Notebook 06's slider along the descent: frame 0 is the robot at the fold's pose, the
    last the landing (its state a solution: the cables solved at the path's end), which the
    readout names with its proved stability."""
    from sagedu.presentation.widgets import cogiro_jump_explorer

    e = cogiro_jump_explorer(jump, dpi=20, frames=12)
    assert e.step.max == len(e.frames) - 1 and 2 <= len(e.frames) <= 14
    assert np.all(np.diff(e.s) > 0)  # frames spread along the path
    assert "Landed" not in e.readout.value
    e.step.value = e.step.max
    assert "Landed" in e.readout.value and "stable" in e.readout.value
    assert np.allclose(e.frames[-1]["pose"], jump.landing.state["pose"], atol=1e-6)


def test_notebook_06_fold_explorer_draws_stable_pieces_apart(study, branches):
    """The fold explorer's pieces carry their index: the reference branch stable (index 0,
    drawn thick), its partner past the fold unstable (index 1, thin), as stability_events says;
    the readout names them."""
    from sagedu.presentation.widgets import cogiro_fold_explorer

    e = cogiro_fold_explorer(study, dpi=20, stability=branches)
    assert [(p.order, p.index) for p in e.pieces] == [(0, 0), (1, 1)]
    e.L0_1.value = round(float(study.ends[0].fold.value) + 0.3, 3)
    assert "branch 1: stable" in e.readout.value and "unstable (index 1)" in e.readout.value
    widths = sorted(line.get_linewidth() for line in e.plot_figure.axes[0].get_lines()[:2])
    assert widths[0] < widths[1]


def test_jump_from_a_fold_of_the_partner_chain(study, branches):
    """A stable stretch between two turns jumps too: at the partner chain's fold (stable on the
    side after the turn, index 1 -> 0), the lengths past it are above the fold (the chain
    turned there coming up), and the release lands on a certified, proved-stable solution."""
    side = branches[0].folds[1]
    assert side.stable_side == "after" and (side.before.index, side.after.index) == (1, 0)
    fold = study.ends[0].chain[0]
    L0 = past_fold_lengths(study, 0, fold=1)
    assert float(L0[0]) == pytest.approx(float(fold.value) + 1e-3, abs=1e-9)
    j = release_from_fold(study, 0, fold=1)
    assert j.fold == 1 and j.L0 == L0 and j.path.converged
    assert j.landing.certificate.certified and j.landing_stability.stable
    assert j.landing_evidence == "proved" and j.to_dict()["fold"] == 1

"""COGIRO's FK fold curves in ``(L0^1, L0^2)`` and the combined-singularity search along them
(issue 14, part 2), checked against independent computations:

* traced points are FK folds: the FK residual (``fk_system`` at the point's lengths, not the
  Moore-Spence system that traced them) is ~1e-40 once refined at 50 digits in mpmath, and there
  the smallest singular value of ``J_FK`` (eq. 7, :func:`sagedu.model._kinematics.jacobian` at 50
  digits) is ~1e-40 of the largest;
* a sample of points is certified (Kantorovich, ball arithmetic);
* the IK monitor agrees with the IK Jacobian of :mod:`sagedu.model` evaluated directly at
  the state in mpmath (the square IK's determinant: sign and magnitude; ``J_IK``'s rank);
* a bracket whose answer is known: around the point where the square IK (``L0^7, L0^8``
  given) is singular on an FK fold curve (seeded from its pose and two lengths, 6 digits),
  the search finds exactly one sign change, locates it, certifies it, and classifies it full FK
  with ``J_IK`` of full rank proved; independently at 50 digits the FK residual vanishes and
  both the square-IK minor and ``sigma_min(J_FK)`` are ~0 there while ``sigma_min(J_IK)`` is
  not.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

import sagedu.model.robots as robots
from sagedu.analyses._combined import combined_search
from sagedu.analyses._fk_curves import (
    fk_full_system,
    fk_length_system,
    ik_monitor,
    trace_fk_fold_curve,
)
from sagedu.errors import InvalidInputError
from sagedu.model._kinematics import cable_angles, jacobian
from sagedu.model._layout import FK_LAYOUT, IK_LAYOUT
from sagedu.numbers._backend import MPMATH
from sagedu.paper._paper import COGIRO_L0
from sagedu.solvers._newton import newton
from sagedu.solvers._rank import singular_values
from sagedu.systems._constructors import fk_system

GIVEN = ("L0_7", "L0_8")
#: Seeds (7 digits; the tests locate the points again from them, and check them
#: independently): states near two FK folds of COGIRO, L0_3 ... L0_8 those of COGIRO_L0, as
#: ``L0_1``, ``L0_2``, pose, ``Fx``, ``Fz`` (alpha from the pose, eq. 3).
#: The first FK fold of the branch from the IK pose (1, 0, 2) as L0_1 decreases (section IV.A,
#: ``sagedu.paper._paper.cogiro_fk_study(short=True)`` locates it certified):
FOLD_SEED = ((3.694791, 9.83911826), (-1.83659, -1.674708, 5.914181, -1.092312, 1.453517,
                                      -1.015398),
             (851218.3, 2.24568, 4.033256, 3.351683, 387786.5, 361034.0, 173502.2, 12474.2),
             (924.2882, 4.244016, 4.46497, 4.211056, -1846.03, 274.8541, -1796.503, 1449.471))
#: A point of that fold's curve near which the square IK (L0_7, L0_8 given) is singular too,
#: as the full search (``sagedu.paper._paper.cogiro_combined_search``) found it:
BRACKET_SEED = ((0.5876188, 0.9923302), (-6.126583, -4.4858, 5.58474, 1.123994, 1.01568,
                                          1.284285),
                (1729270.0, 1569760.0, 13623.96, 86.4129, 1174856.0, 1080805.0, 700814.9,
                 532930.9),
                (-684064.2, 681281.6, 547.0633, 10.57431, 5504.048, -18853.75, -10434.74,
                 25028.41))


def _seed_state(robot, seed):
    (l1, l2), pose, Fx, Fz = seed
    L0 = np.array([float(v) for v in COGIRO_L0])
    L0[:2] = l1, l2
    return {"pose": np.array(pose), "L0": L0, "Fx": np.array(Fx), "Fz": np.array(Fz),
            "alpha": cable_angles(robot, np.array(pose))}


@pytest.fixture(scope="module")
def robot():
    return robots.cogiro().replace(suspended=False)


@pytest.fixture(scope="module")
def fold_state(robot):
    return _seed_state(robot, FOLD_SEED)


@pytest.fixture(scope="module")
def curve(robot, fold_state):
    L1 = float(fold_state["L0"][0])
    box = (L1 - 0.05, L1 + 0.05, 9.6, 10.2)
    return trace_fk_fold_curve(robot, COGIRO_L0, fold_state, box, given=GIVEN,
                               certify_count=3, classify_count=3)


def _mp_state(system, w):
    return MPMATH.asarray([mpmath.mpf(float(x)) for x in w])


def test_traced_points_are_fk_folds_at_50_digits(robot, curve):
    """Every point's scaled residual is small in float64; three points refined at 50 digits
    solve the FK at their own lengths to 1e-40, with J_FK singular there (sigma ratio 1e-40)
    and moved by less than 1e-8 (scaled) from the traced point."""
    assert curve.stopped == ("left the box", "left the box")
    assert len(curve.w) > 5
    assert float(np.max(curve.residuals)) < 1e-8
    fc = curve.system
    m = len(curve.w)
    for k in (0, m // 2, m - 1):
        pin = curve.pinned(k)
        with mpmath.workdps(50):
            r = newton(pin, _mp_state(pin, curve.w[k]), dps=50, max_iter=30)
            assert r.converged
            y, _ = fc.split(r.u)
            st = fc.aug.unpack(y)
            q, L0, Fx, Fz, alpha = st
            fk = fk_system(robot, list(L0))
            u = fk.pack(q=q, Fx=Fx, Fz=Fz, alpha=alpha)
            R = fk.residual(u)
            assert max(abs(x) for x in R) / float(np.max(fk.equation_scale)) < 1e-40
            J = jacobian(robot, FK_LAYOUT, q, L0, Fx, Fz, alpha, MPMATH)
            sv = singular_values(J, 50)
            assert float(sv[-1] / sv[0]) < 1e-35
        s = fc.unknown_scale(curve.w[k])
        moved = np.abs(np.array([float(x) for x in r.u]) - curve.w[k]) / s
        assert float(np.max(moved[:fc.aug.n_unknowns])) < 1e-8


def test_sample_is_certified_and_classified_full_fk(curve):
    assert len(curve.certificates) == 3
    assert all(c.certified for c in curve.certificates.values())
    assert set(curve.types.values()) == {"full FK"}


def test_ik_monitor_agrees_with_the_direct_ik_jacobian(robot, curve):
    """The square IK's determinant (scaled) and J_IK's rank, against the IK Jacobian of
    eq. 6 evaluated directly in mpmath (L0, Fx, Fz columns; L0_7, L0_8 dropped)."""
    full = fk_full_system(robot, COGIRO_L0)
    n = robot.n
    for k in (0, len(curve.w) - 1):
        st = curve.state(k)
        u = full.pack(q=st["pose"], L0=st["L0"], Fx=st["Fx"], Fz=st["Fz"],
                      alpha=st["alpha"])
        mon = ik_monitor(full, u, GIVEN)
        with mpmath.workdps(30):
            args = [MPMATH.asarray([mpmath.mpf(float(x)) for x in st[key]])
                    for key in ("pose", "L0", "Fx", "Fz", "alpha")]
            J = jacobian(robot, IK_LAYOUT, *args, MPMATH)
            cols = [j for j in range(3 * n) if j not in (6, 7)]  # L0_7, L0_8
            A = mpmath.matrix([[J[i, j] for j in cols] for i in range(J.shape[0])])
            det = mpmath.det(A)
        # the monitor's determinant, unscaled: rows times their scales, columns divided
        sc = full.unknown_scale(u)
        rows = list(range(2 * n)) + list(range(3 * n, 3 * n + 6))
        mcols = [full.index(f"L0_{i + 1}") for i in range(6)] + \
            [full.index(f"{b}_{i + 1}") for b in ("Fx", "Fz") for i in range(n)]
        log_unscaled = (np.log(abs(mon["det_J_IK"])) + np.sum(np.log(full.equation_scale[rows]))
                        - np.sum(np.log(sc[mcols])))
        # the column order differs (L0 first there, last here): 6 columns past 16, even
        assert np.sign(mon["det_J_IK"]) == np.sign(float(det))
        assert abs(log_unscaled - float(mpmath.log(abs(det)))) < 1e-6
        assert 1e-12 < mon["sigma_J_IK"] < 1
        assert mon["sigma_J_FK"] < 1e-12


@pytest.fixture(scope="module")
def bracket_curve(robot):
    """The FK fold curve through the known bracket, in a box of 6 mm around it."""
    (l1, l2), *_ = BRACKET_SEED
    box = (l1 - 0.003, l1 + 0.003, l2 - 0.003, l2 + 0.003)
    return trace_fk_fold_curve(robot, COGIRO_L0, _seed_state(robot, BRACKET_SEED), box,
                               given=GIVEN, certify_count=0, classify_count=0)


def test_known_bracket_is_found_located_certified_and_not_combined(robot, bracket_curve):
    from sagedu.analyses._combined import locate_combined

    ev = [e for e in bracket_curve.events if e.kind == "det_J_IK_sign"]
    assert len(ev) == 1
    r = locate_combined(bracket_curve, ev[0].index, COGIRO_L0, GIVEN)
    assert r["located"] and r["certified"] and r["digits"] >= 10
    assert np.allclose(r["point"], BRACKET_SEED[0], atol=2e-6)
    assert r["types"] == ["full FK"] and r["ranks"]["J_IK"] == 3 * robot.n - 2
    # proved at the located point, not on a certified enclosure: not "confirmed" (issue 18);
    # the point itself is proved (a certified ball), its ranks only at the float centre
    assert not r["confirmed"] and r["proofs"]["J_IK"].startswith("full rank")
    assert r["evidence"] == "proved"
    # J_IK's full rank proved at the point; J_FK's deficiency (the fold) from singular values
    assert r["rank_evidence"]["J_IK"] == "proved_at_point"
    assert r["type_evidence"] == "numerical" == r["rank_evidence"]["J_FK"]
    st = r["state"]
    n = robot.n
    with mpmath.workdps(50):
        args = [MPMATH.asarray([mpmath.mpf(float(x)) for x in st[key]])
                for key in ("pose", "L0", "Fx", "Fz", "alpha")]
        Jfk = jacobian(robot, FK_LAYOUT, *args, MPMATH)
        Jik = jacobian(robot, IK_LAYOUT, *args, MPMATH)
        sv_fk = singular_values(Jfk, 50)
        sv_ik = singular_values(Jik, 50)
        cols = [j for j in range(3 * n) if j not in (6, 7)]
        sv_sq = singular_values(MPMATH.asarray(
            [[Jik[i, j] for j in cols] for i in range(Jik.shape[0])]).reshape(
                Jik.shape[0], len(cols)), 50)
    # float64 location: the singular ratios are ~1e-13 (not 1e-40), far below J_IK's
    assert float(sv_fk[-1] / sv_fk[0]) < 1e-9
    assert float(sv_sq[-1] / sv_sq[0]) < 1e-9
    assert float(sv_ik[-1] / sv_ik[0]) > 1e3 * float(sv_sq[-1] / sv_sq[0])


def test_search_over_a_study_reports_its_extent(robot, fold_state):
    """combined_search on a one-fold study: one curve, its extent, no bracket in this box."""
    from types import SimpleNamespace

    from sagedu.analyses._fk_curves import fk_fold_curve_at

    _, w = fk_fold_curve_at(robot, COGIRO_L0, fold_state)
    fold = SimpleNamespace(state=fold_state)
    study = SimpleNamespace(robot=robot, ends=[SimpleNamespace(fold=fold, certified=True),
                                                SimpleNamespace(fold=fold, certified=True)])
    L1 = float(fold_state["L0"][0])
    s = combined_search(study, COGIRO_L0, (L1 - 0.05, L1 + 0.05, 9.6, 10.2), given=GIVEN,
                        certify_count=1, classify_count=1)
    assert len(s.curves) == 1 and s.on_curve == {1: 0}
    ext = s.extent()[0]
    assert ext["brackets"] == 0 and ext["stopped"] == ["left the box", "left the box"]
    assert ext["stalls"] == []
    assert ext["range"][1] == pytest.approx([9.6, 10.2])
    assert "1 FK fold curves traced" in s.summary()
    assert s.evidence == "searched" and s.to_dict()["evidence"] == "searched"
    assert "not a proof of absence" in s.summary()
    # what backs the curve (issue 21): a float trace, not proved tubes, and the summary says
    # that no piece is proved free of combined singularities
    fo = ext["followed"]
    assert fo["evidence"] == "numerical" and fo["tubes"] == 0 and "reason" in fo
    assert "no piece of these curves is proved" in s.summary()


def test_bad_input_is_refused(robot):
    with pytest.raises(InvalidInputError, match="two different lengths"):
        fk_length_system(robot, COGIRO_L0, ("L0_1", "L0_1"))
    full = fk_full_system(robot, COGIRO_L0)
    with pytest.raises(InvalidInputError, match="given"):
        ik_monitor(full, np.ones(full.n_unknowns), ())


@pytest.mark.slow
def test_cogiro_combined_search_short_and_its_command(capsys):
    """The experiment's short form (the fold of section IV.A's first branch, its whole curve
    within the box): its curve is traced to both ends, the brackets along it are all certified
    and full FK with J_IK of full rank proved; ``sagedu combined --short --json`` says the same.
    """
    import json

    import sagedu.cli._cli as cli
    import sagedu.paper._paper as paper

    s = paper.cogiro_combined_search(short=True, cache=False)
    assert len(s.curves) == 1 and not s.interrupted
    ext = s.extent()[0]
    # one end leaves the box; the other stops at the step budget where a force is ~1e6 N
    assert sorted(ext["stopped"])[0] == "left the box"
    assert len(ext["stalls"]) == 1 and "max_points" in ext["stalls"][0]
    assert ext["max_residual"] < 1e-7 and all(ext["certified"])
    assert ext["brackets"] == len(s.found) >= 1
    for f in s.found:
        assert f["certified"] and f["types"] == ["full FK"]
        assert f["proofs"]["J_IK"].startswith("full rank")
    assert cli.main(["combined", "--short", "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["summary"] == s.summary()

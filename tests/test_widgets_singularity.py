"""The singularity widgets (sagedu.widgets.symmetric_explorer, marionet_fold_explorer) and the
branch and singular-value plots behind them (sagedu.presentation.plots).

Widget callbacks run without a front end: setting a slider's ``value`` fires its observers.
The expensive parts (the symmetric robot's explorer, MARIONET-CRANE's two branches and their
certified fold) are computed once per module.
"""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

import sagedu
import sagedu.presentation.plots as plots
import sagedu.presentation.widgets as widgets
from sagedu.paper._paper import first_fold, marionet_branches

matplotlib.use("Agg")

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def symmetric():
    return widgets.symmetric_explorer()


@pytest.fixture(scope="module")
def marionet():
    """``(branches, fold)`` of paper section III.A.2 (about 15 s)."""
    _, branches = marionet_branches()
    return branches, first_fold(branches[0])


@pytest.fixture
def fold_explorer(marionet):
    branches, fold = marionet
    return widgets.marionet_fold_explorer(branches, fold)


# ------------------------------------------------------------------ symmetric robot


def test_symmetric_explorer_starts_at_the_symmetric_pose(symmetric):
    e = symmetric
    e.reset.click()
    c = e.classification
    assert (c.rank_J, c.rank_J_IK, c.type) == (3, 15, "parallel robot")
    assert e.iterations == 0  # the closed-form symmetric solution, no Newton
    assert np.allclose(e.state["pose"], [0, 0, 2, 0, 0, 0], atol=1e-15)
    assert "3 of 6" in e.readout.value and "15 of 18" in e.readout.value
    assert "parallel robot" in e.readout.value
    assert bytes(e.image.value).startswith(PNG)


def test_symmetric_explorer_rank_of_J_recovers_off_the_symmetric_pose(symmetric):
    e = symmetric
    e.reset.click()
    # cable 1 alone: the platform moves, but the mirror symmetry in the plane of cable 1 keeps
    # J singular (rank 5)
    e.dL1.value = 50.0
    c = e.classification
    assert e.error is None and e.iterations > 0
    assert (c.rank_J, c.rank_J_IK, c.type) == (5, 17, "parallel robot")
    moved = e.state["pose"] - e.q_symmetric
    assert np.max(np.abs(moved)) > 1e-4
    # both cables: no symmetry left, J and J_IK are regular
    e.dL2.value = 20.0
    c = e.classification
    assert e.error is None
    assert (c.rank_J, c.rank_J_IK, c.rank_J_FK, c.type) == (6, 18, 24, "regular")
    assert "6 of 6" in e.readout.value and "regular" in e.readout.value
    # the state is an equilibrium with the lengths of the sliders
    sys_k = e._system_at((0.05, 0.02))
    u = sys_k.pack(q=e.state["pose"], Fx=e.state["Fx"], Fz=e.state["Fz"],
                   alpha=e.state["alpha"])
    assert np.max(np.abs(sys_k.residual(u) / sys_k.equation_scale)) < 1e-9
    assert np.allclose(e.state["L0"], e.L0_symmetric + [0.05, 0.02, 0, 0, 0, 0])
    # and back: rank 3 again
    e.reset.click()
    assert e.classification.rank_J == 3


def test_symmetric_explorer_singular_values_of_J(symmetric):
    e = symmetric
    e.reset.click()
    sv = e.classification.sv_J
    assert np.all(sv[:3] > 0.1) and np.all(sv[3:] < 1e-14)
    e.dL1.value, e.dL2.value = -30.0, 10.0
    sv = e.classification.sv_J
    assert sv[-1] > 1e-10 * sv[0]
    e.reset.click()


# ------------------------------------------------------------------ MARIONET-CRANE's fold


def test_fold_explorer_two_regular_solutions_before_the_fold(fold_explorer):
    e = fold_explorer
    e.x.value = 1.1985
    assert e.status == "two solutions"
    assert len(e.points) == 2
    for p in e.points:
        assert p["how"].startswith("Newton")
        assert p["classification"].type == "regular"
        assert p["classification"].rank_J_IK == 18
    # the two branches: det J_IK of opposite signs, L0_1 close (they meet at the fold)
    d1, d2 = (p["det"] for p in e.points)
    assert d1 * d2 < 0
    assert abs(e.points[0]["L0_1"] - e.points[1]["L0_1"]) < 1e-3
    assert "two IK solutions" in e.readout.value and "regular" in e.readout.value
    assert bytes(e.image.value).startswith(PNG)
    # markers at the slider's x on both branches
    for k in range(2):
        xs, ys = e.markers[1][k].get_data()
        assert list(xs) == [1.1985] and ys[0] == pytest.approx(e.points[k]["det"])


def test_fold_explorer_points_are_ik_solutions_on_their_branch(fold_explorer, marionet):
    branches, fold = marionet
    e = fold_explorer
    e.x.value = 1.1972
    for k, (p, b) in enumerate(zip(e.points, branches, strict=True)):
        # compare with the branch's own points around x (same curve: same det sign)
        j = int(np.searchsorted(b.parameters[:b.folds[0].index], 1.1972))
        lo, hi = b.values("L0_1")[j - 1], b.values("L0_1")[j]
        assert min(lo, hi) - 1e-6 <= p["L0_1"] <= max(lo, hi) + 1e-6, k
        assert np.sign(p["det"]) == np.sign(b.points[0].det)


def test_fold_explorer_at_the_fold_is_a_full_ik_singularity(fold_explorer, marionet):
    _, fold = marionet
    e = fold_explorer
    e.x.value = float(fold.value)
    assert e.status == "fold"
    assert all(p["classification"].type == "full IK" for p in e.points)
    assert "full IK" in e.readout.value
    assert fold.value_string in e.readout.value
    # the button goes there too
    e.x.value = 1.197
    assert e.status == "two solutions"
    e.to_fold.click()
    assert e.status == "fold" and e.x.value == float(fold.value)


def test_fold_explorer_beyond_the_fold_has_no_solution(fold_explorer, marionet):
    _, fold = marionet
    e = fold_explorer
    e.x.value = float(fold.value) + 1e-4
    assert e.status == "no solution" and e.points == []
    assert "no IK solution" in e.readout.value
    assert "both branches have ended" in e.readout.value
    for markers in e.markers:
        assert all(len(m.get_data()[0]) == 0 for m in markers)
    e.x.value = e.x.max
    assert e.status == "no solution"


def test_fold_explorer_callback_uses_no_mpmath_and_no_sympy(fold_explorer, monkeypatch):
    import mpmath
    import sympy

    e = fold_explorer

    def forbidden(*args, **kwargs):
        raise AssertionError("the slider callback must not call this")

    # classify(..., confirm=False) stays in float64: its mpmath confirmation must not run
    monkeypatch.setattr(mpmath, "svd_r", forbidden)
    monkeypatch.setattr(mpmath, "matrix", forbidden)
    monkeypatch.setattr(mpmath, "workdps", forbidden)
    monkeypatch.setattr(sympy, "lambdify", forbidden)
    for x in (1.1966, 1.1988, 1.19894, 1.2):
        e.x.value = x
    assert e.status == "no solution"


def test_float_classification_agrees_with_classify(marionet, symmetric):
    """The widgets' float64-only classification (``confirm=False``) against two independent
    decisions: along MARIONET's branches, the ranks that ``classify`` proves in ball
    arithmetic (certified minors, not an SVD: each full rank proved); at the symmetric pose,
    the classification of the symmetric solution recomputed at 30 digits from the exact data
    (where the rank deficiency holds to 30 digits, not to float64's)."""
    import mpmath

    from sagedu.paper._paper import symmetric_solution

    branches, _ = marionet
    robot = branches[0].system.robot
    for b in branches:
        for k in (0, len(b.points) // 2):
            st = b.state(k)
            args = (st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"])
            c1, c2 = sagedu.classify(robot, *args), sagedu.classify(robot, *args, confirm=False)
            # proved at the branch's float points, not on a certified enclosure (issue 18)
            assert c1.evidence == "proved_at_point" and not c1.confirmed
            assert all(p.startswith("full rank") for p in c1.proofs.values()), c1.proofs
            assert (c2.types, c2.rank_J, c2.rank_J_IK, c2.rank_J_FK) == ([], 6, 18, 24)
            assert c2.det_J == pytest.approx(c1.det_J, rel=1e-12)
            assert not c2.confirmed and not c2.proofs and c2.evidence == "numerical"
    symmetric.reset.click()
    st = symmetric.state
    args = (st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"])
    c2 = sagedu.classify(symmetric.robot, *args, confirm=False)
    pose, L0, Fx, Fz = symmetric_solution(symmetric.robot, dps=30)
    with mpmath.workdps(30):
        c30 = sagedu.classify(symmetric.robot, pose, L0, Fx, Fz)
    assert (c2.types, c2.rank_J, c2.rank_J_IK, c2.rank_J_FK) == \
        (c30.types, c30.rank_J, c30.rank_J_IK, c30.rank_J_FK)
    # the deficiency rests on the 30-digit SVD at a point that cannot be certified
    assert c30.type == "parallel robot" and c30.evidence == "numerical"
    assert c30.proofs["J"].startswith("rank >= 3")
    assert not c2.confirmed


# ------------------------------------------------------------------ plots


def test_plot_branches_up_to_the_fold(marionet):
    from matplotlib.figure import Figure

    branches, fold = marionet
    ax = Figure().add_subplot()
    lines = plots.plot_branches(ax, branches, "L0_1", upto_fold=True, fold=fold)
    assert len(lines) == 2
    for ln, b in zip(lines, branches, strict=True):
        x, y = ln.get_data()
        assert len(x) == b.folds[0].index + 1
        assert x[-1] == float(fold.value)  # both curves end at the fold
        assert y[-1] == pytest.approx(fold.state["L0"][0])
        assert np.all(np.diff(x) > 0)  # before the fold, x_g grows along the branch
    ax2 = Figure().add_subplot()
    lines = plots.plot_branches(ax2, branches, "det")
    assert [len(ln.get_data()[0]) for ln in lines] == [len(b.points) for b in branches]
    assert sagedu.analyses._folds.fold_value(fold, "det") == 0.0


def test_plot_singular_values_rank():
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    assert plots.plot_singular_values(ax, [2.0, 1.0, 1e-3, 1e-17, 0.0]) == 3
    assert ax.get_yscale() == "log"
    assert len(ax.patches) == 5

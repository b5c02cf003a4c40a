"""Singularities (``sagedu.analyses._folds``, ``sagedu.analyses._classify``,
``sagedu.systems._fold_systems``): the MARIONET-CRANE full IK singularity of paper section
III.A.2 located and certified, the augmented systems' derivatives, Jacobi's formula,
the classification, and the symmetric robot of section III.A.1.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from _helpers_solvers import (
    MARIONET_POSE,
    marionet,
    marionet_fold,
    marionet_ik,
    marionet_independent_fold,
    marionet_solution,
)
from conftest import fd_jacobian, irvine_reference

import sagedu
from sagedu.numbers._backend import MPMATH
from sagedu.systems._fold_systems import DeterminantSystem, MooreSpence

PAPER_FOLD = mpmath.mpf("1.1989510436242703461")


# ----------------------------------------------------------------------------- the fold


def test_fold_location_certified():
    """Paper section III.A.2 locates the full IK singularity at x_g = 1.1989510436242703461
    (ALIAS, with |J_IK| < 1e-200). sagedu's preset data (its cable and mass data are fitted,
    see the robot file), as written (decimals), put it at 1.19895104362426953539910...: the
    two differ by about 8e-16. From the arclength point where the tangent turned,
    ``locate_fold`` must agree to 25 digits with an independent 30-digit computation on the
    same decimals (:func:`independent_fold`: its own Irvine equations, partials, statics and
    the paper's determinant system, no sagedu code), be certified (Moore-Spence system,
    Kantorovich in ball arithmetic) with at least 30 digits and a radius <= 1e-30, and the
    paper's own augmented system (F, det J_IK = 0) must agree."""
    fold = marionet_fold()
    assert fold.parameter == "x"
    x_ind = marionet_independent_fold()[0]
    with mpmath.workdps(40):
        assert abs(fold.value - x_ind) < mpmath.mpf(10) ** -25 * abs(x_ind)
        assert abs(fold.value - x_ind) <= fold.radius + mpmath.mpf(10) ** -28
    assert abs(fold.value - PAPER_FOLD) < 1e-14  # the paper's digits, up to the data's noise
    assert fold.certified
    assert fold.certificate is not None and fold.certificate.certified
    assert fold.digits >= 30
    assert fold.radius <= 1e-30
    assert fold.agree
    assert abs(fold.det_value - fold.value) < 1e-30
    # the printed digits are guaranteed to +-1 unit of the last one (the paper's claim for
    # ALIAS): |printed - true fold| <= |printed - value| + radius <= 1 unit
    with mpmath.workdps(60):
        printed = mpmath.mpf(fold.value_string)
        unit = mpmath.mpf(10) ** (mpmath.floor(mpmath.log10(abs(fold.value))) - fold.digits + 1)
        assert abs(printed - fold.value) + mpmath.mpf(fold.radius) <= unit
    assert len(fold.value_string.replace(".", "").lstrip("0")) >= 30


def test_fold_point_is_singular_independently():
    """At the located fold (40 digits), checked here without sagedu's fold code: the state
    solves the IK at x = value (scaled residual < 1e-30), and the scaled J_IK there has one
    singular value below 1e-25 of the largest (a simple fold: the next one is O(1e-3) or
    more), while it is regular 1e-6 before the fold."""
    fold = marionet_fold()
    robot = marionet()
    st = fold.state
    with mpmath.workdps(40):
        aug = fold.aug
        q, L0, Fx, Fz, alpha = aug.unpack(fold.y)
        assert abs(q[0] - fold.value) == 0
        ik = sagedu.ik_system(robot, q)
        u = ik.pack(L0=L0, Fx=Fx, Fz=Fz)
        F = ik.residual(u)
        assert max(abs(f) / s for f, s in zip(F, ik.equation_scale, strict=True)) < 1e-30
        J = ik.jacobian(u)
        # scales as mpf: some entries of J are Python ints, and int * np.float64 is a float
        s = [mpmath.mpf(float(x)) for x in ik.unknown_scale(u)]
        e = [mpmath.mpf(float(x)) for x in ik.equation_scale]
        A = mpmath.matrix([[mpmath.mpf(J[i, j]) * s[j] / e[i] for j in range(18)]
                           for i in range(18)])
        sv = sorted(mpmath.svd_r(A, compute_uv=False), reverse=True)
        assert sv[-1] / sv[0] < 1e-25
        assert sv[-2] / sv[0] > 1e-8
    assert np.min(st["Fx"]) > 0


def test_fold_classification():
    """The fold is a *full IK* singularity (paper: |J| = 0.08538 is not 0): rank J = 6,
    rank J_IK = 17 (one dimension lost: two branches meet), det J within 1e-4 of 0.085387
    (paper 0.08538), and the smallest Fx equal to that of the independent fold computation
    (to 1e-12 N). The paper prints 1.1115666 N; the preset's fitted cable data give
    1.1116980 (a 1e-4 relative difference, consistent with data fitted to the fold location
    only): the test tells the two apart. The ranks are proved on the certified enclosure."""
    c = marionet_fold().classification
    assert c is not None
    assert c.type == "full IK"
    assert "full IK" in c.types and "parallel robot" not in c.types
    assert c.rank_J == 6
    assert c.rank_J_IK == 17
    assert abs(c.det_J - 0.085387) < 1e-4
    assert abs(c.det_J - 0.08538) < 1e-4
    ind_Fx = marionet_independent_fold()[2]
    assert abs(c.min_Fx - float(min(ind_Fx))) < 1e-12
    assert abs(c.min_Fx - 1.1115666) > 1e-4  # not the paper's value: different cable data
    assert c.confirmed
    assert c.evidence == "proved"
    assert c.rank_evidence == {"J": "proved", "J_IK": "proved", "J_FK": "proved"}
    assert c.to_dict()["evidence"] == "proved"
    assert c.proofs["J_IK"].startswith("rank = 17 exactly at the fold")
    assert "whole certified enclosure" in c.proofs["J"]
    assert "whole certified enclosure" in c.proofs["J_FK"]


def test_regular_point_classified_regular():
    """MARIONET-CRANE's IK solution 0 at the paper's pose (3e-3 before the fold) is regular:
    full ranks (6, 18, 24), type "regular". The full ranks are proved at the state given (a
    float Newton point, not a certified enclosure): "proved_at_point", and ``confirmed`` (set
    only by a proof on a certified enclosure, issue 18) is False."""
    robot = marionet()
    for k in range(len(marionet_ik())):
        system, u = marionet_solution(k)
        st = system.state(u)
        c = sagedu.classify(robot, st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"])
        assert c.type == "regular" and not c.types
        assert (c.rank_J, c.rank_J_IK, c.rank_J_FK) == (6, 18, 24)
        assert not c.confirmed
        assert c.evidence == "proved_at_point"
        assert all(p.startswith("full rank") and p.endswith("at the given state")
                   for p in c.proofs.values()), c.proofs
        assert c.min_Fx == pytest.approx(float(np.min(st["Fx"])), rel=1e-15)
        np.testing.assert_allclose(st["pose"], [*MARIONET_POSE, 0, 0, 0], atol=0)


# ----------------------------------------------------------------------------- Jacobi's formula


def _cofactor_adjugate(M, det):
    """``adj(M)`` by cofactors: ``adj_ji = (-1)^(i+j) det(M without row i, column j)``."""
    n = M.shape[0]
    adj = np.empty((n, n), dtype=M.dtype)
    for i in range(n):
        for j in range(n):
            minor = np.delete(np.delete(M, i, axis=0), j, axis=1)
            adj[j, i] = (-1) ** (i + j) * det(minor)
    return adj


def _row_replacement_sum(M, dM, det):
    """The paper's formula: sum over rows i of det(M with row i replaced by row i of dM)."""
    total = 0
    for i in range(M.shape[0]):
        Mi = M.copy()
        Mi[i, :] = dM[i, :]
        total = total + det(Mi)
    return total


@pytest.mark.parametrize("n", [2, 4, 6])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_jacobi_formula_float(n, seed):
    """For ``M(t) = A + t B + t^2 C`` (random, float64): the sum of the row-replaced
    determinants equals ``trace(adj(M) M')`` (cofactor adjugate) and a central difference of
    ``det M(t)``. Tolerances: 1e-12 relative between the two exact formulas (rounding of
    n! products), 1e-8 against the difference (step 1e-5: error h^2 |det'''| ~ 1e-10)."""
    rng = np.random.default_rng(seed)
    A, B, C = (rng.standard_normal((n, n)) for _ in range(3))
    t = 0.3

    def M(s):
        return A + s * B + s * s * C

    dM = B + 2 * t * C
    det = np.linalg.det
    rows = _row_replacement_sum(M(t), dM, det)
    trace = np.trace(_cofactor_adjugate(M(t), det) @ dM)
    h = 1e-5
    fd = (det(M(t + h)) - det(M(t - h))) / (2 * h)
    scale = max(1.0, abs(rows))
    assert abs(rows - trace) < 1e-12 * scale * n
    assert abs(rows - fd) < 1e-8 * scale


@pytest.mark.parametrize("n", [3, 5])
def test_jacobi_formula_mpmath(n):
    """The same at 40 digits with mpmath: the two formulas agree to 1e-35 relative and with
    ``mpmath.diff`` of ``det M(t)`` (exact to the working precision) to 1e-30."""
    rng = np.random.default_rng(10 + n)
    with mpmath.workdps(40):
        A, B, C = (np.array([[mpmath.mpf(float(x)) for x in row]
                             for row in rng.standard_normal((n, n))], dtype=object)
                   for _ in range(3))
        t = mpmath.mpf(1) / 7

        def M(s):
            return A + s * B + s * s * C

        def det(X):
            return mpmath.det(mpmath.matrix(X.tolist()))

        dM = B + 2 * t * C
        rows = _row_replacement_sum(M(t), dM, det)
        adj = _cofactor_adjugate(M(t), det)
        trace = sum(sum(adj[i, k] * dM[k, i] for k in range(n)) for i in range(n))
        diff = mpmath.diff(lambda s: det(M(s)), t)
        scale = max(1, abs(rows))
        assert abs(rows - trace) < mpmath.mpf(10) ** -35 * scale
        assert abs(rows - diff) < mpmath.mpf(10) ** -30 * scale


# ----------------------------------------------------------------------------- augmented systems


@pytest.fixture(scope="module")
def near_fold():
    """``(aug, y, v)``: the augmented system of the fold and a point near it (the located
    fold moved by 1e-4 relative in y and 1e-3 in the null vector v), in float64."""
    fold = marionet_fold()
    y = np.array([float(t) for t in fold.y]) * (1 + 1e-4)
    v = np.array([float(t) for t in fold.v]) * (1 + 1e-3)
    return fold.aug, y, v


def test_moore_spence_jacobian_matches_differences(near_fold):
    """``MooreSpence.jacobian`` against central differences of its residual (float64,
    steps 1e-5 of each unknown's scale), entries compared in scaled units against the
    largest of their row: 1e-7 (observed ~1e-10; truncation h^2 ~ 1e-10 and rounding
    eps/h ~ 1e-11). And three columns against ``mpmath.diff`` at 30 digits, to 1e-25."""
    aug, y, v = near_fold
    ms = MooreSpence(aug, "x", y, v)
    w = ms.pack(y, v)
    assert ms.is_square and ms.n_unknowns == ms.n_equations == len(w) == 49
    J = ms.jacobian(w)
    scale = ms.unknown_scale(w)
    Jfd = np.zeros_like(J)
    for b in range(len(w)):
        h = 1e-5 * scale[b]
        wp, wm = w.copy(), w.copy()
        wp[b] += h
        wm[b] -= h
        Jfd[:, b] = (ms.residual(wp) - ms.residual(wm)) / (wp[b] - wm[b])
    diff = np.abs(J - Jfd) * scale
    rowmax = (np.abs(Jfd) * scale).max(axis=1, keepdims=True)
    assert (diff <= 1e-7 * rowmax).all(), float((diff / rowmax).max())
    with mpmath.workdps(30):
        wm_ = MPMATH.asarray(w)
        Jm = ms.jacobian(wm_)
        for b in (0, 7, 30):
            def col(t, b=b):
                ww = wm_.copy()
                ww[b] = ww[b] + t
                return np.asarray(ms.residual(ww), dtype=object)

            ref = mpmath.diff(col, mpmath.mpf(0))
            big = max(abs(x) for x in ref)
            assert max(abs(ref[i] - Jm[i, b]) for i in range(len(ref))) < 1e-25 * big


def test_moore_spence_second_derivatives(near_fold):
    """``MooreSpence.derivatives(w, 2)`` are sparse entries ``(row, (a, b), value)`` with
    sorted pairs ``a <= b`` (duplicates add up) of ``d2 G_row / dw_a dw_b``; they match
    central differences of the (analytic) Jacobian: entries in scaled units
    ``H sc_a sc_b`` within 1e-6 of the largest of their row (observed ~1e-9)."""
    aug, y, v = near_fold
    ms = MooreSpence(aug, "x", y, v)
    w = ms.pack(y, v)
    N, E = len(w), ms.n_equations
    rows, cols, vals = ms.derivatives(w, 2)
    cols = np.asarray(cols)
    assert len(rows) == len(cols) == len(vals) > 0
    assert (cols[:, 0] <= cols[:, 1]).all()
    H = np.zeros((E, N, N))
    for i, (a, b), val in zip(rows, cols, vals, strict=True):
        H[i, a, b] += val
        if a != b:
            H[i, b, a] += val
    sc = ms.unknown_scale(w)
    Hs = H * sc[None, :, None] * sc[None, None, :]
    Hfd = np.zeros_like(H)
    for b in range(N):
        h = 1e-5 * sc[b]
        wp, wm = w.copy(), w.copy()
        wp[b] += h
        wm[b] -= h
        Hfd[:, :, b] = (ms.jacobian(wp) - ms.jacobian(wm)) / (wp[b] - wm[b])
    Hfds = Hfd * sc[None, :, None] * sc[None, None, :]
    rowmax = np.abs(Hfds).reshape(E, -1).max(axis=1)
    floor = 1e-12 * rowmax.max()
    bad = np.abs(Hs - Hfds) > (1e-6 * rowmax + floor)[:, None, None]
    assert not bad.any(), np.argwhere(bad)[:5]
    # the last equation (l . v = 1) is linear: no second derivatives
    assert not (np.asarray(rows) == E - 1).any()


def test_determinant_system_gradient(near_fold):
    """The paper's system (F, det J_IK / D_ref): its last Jacobian row (sagedu computes it as
    ``trace(adj(M) dM)``, the row-replacement sum of the paper) matches central differences
    of the determinant residual (float64, 1e-6 of the row's largest scaled entry) and
    ``mpmath.diff`` at 30 digits on three columns (1e-25)."""
    aug, y, _ = near_fold
    ds = DeterminantSystem(aug, "x", y)
    assert ds.is_square and ds.n_unknowns == ds.n_equations == 25
    Jd = ds.jacobian(y)
    Jfd, _ = fd_jacobian(ds.residual, y, rel_step=1e-6)
    s = ds.unknown_scale(y)
    last, ref = Jd[-1] * s, Jfd[-1] * s
    assert np.abs(last - ref).max() < 1e-6 * np.abs(ref).max()
    np.testing.assert_array_equal(Jd[:-1], aug.jacobian(y))
    with mpmath.workdps(30):
        ym = MPMATH.asarray(y)
        Jm = ds.jacobian(ym)
        big = max(abs(x * float(si)) for x, si in zip(Jm[-1], s, strict=True))
        for b in (3, 12, 24):
            def g(t, b=b):
                yy = ym.copy()
                yy[b] = yy[b] + t
                return ds.residual(yy)[-1]

            d = mpmath.diff(g, mpmath.mpf(0))
            assert abs(d - Jm[-1, b]) * float(s[b]) < 1e-25 * big


# ----------------------------------------------------------------------------- symmetric robot


SYM_POSE = (0.0, 0.0, 2.0)


@pytest.fixture(scope="module")
def symmetric():
    """The symmetric robot's equal-tension IK solution at (0, 0, 2), R = I, built here from
    the symmetry alone: every cable has the same chord (4.5 m across, 6 m down), carries
    ``Fz = -m g / 6`` (vertical balance; the horizontal forces and the moments cancel by
    symmetry for any common Fx), and ``(L0, Fx)`` solve the two Irvine equations of one
    cable, here by ``mpmath.findroot`` on eq. 2 at 40 digits (``conftest.irvine_reference``).
    """
    robot = sagedu.model.robots.symmetric_six()
    system = sagedu.ik_system(robot, sagedu.Pose(list(SYM_POSE)))
    EA, mu = float(robot.EA[0]), float(robot.mu[0])
    Fz = -robot.weight / 6

    def eqs(L0, Fx):
        x, z = irvine_reference(Fx, Fz, L0, EA, mu, g=robot.g, dps=40)
        return [x - 4.5, z + 6.0]

    with mpmath.workdps(30):
        L0, Fx = mpmath.findroot(eqs, (mpmath.mpf(7.5), mpmath.mpf(120)))
    u = system.pack(L0=np.full(6, float(L0)), Fx=np.full(6, float(Fx)), Fz=np.full(6, Fz))
    return robot, system, u


def test_symmetric_solution_is_parallel_robot_singular(symmetric):
    """Paper section III.A.1: the equal-tension solution at the symmetric pose is an IK
    *parallel robot* singularity: the cable tangents at the B_i meet at one point of the
    axis, "rank only 3 leading to a rank of 15 for the matrix J_IK instead of 18". The
    state solves the IK (scaled residual < 1e-12), and ``classify`` gives rank J = 3, rank
    J_IK = 15, type "parallel robot". The pose cannot be certified (the root is not isolated):
    the lower bounds rank J >= 3 and rank J_IK >= 15 are proved at the computed point only and
    the deficiencies rest on the SVD, so the evidence is "numerical" and ``confirmed`` is
    False (issue 18: nothing proved at this point is a theorem about a true root)."""
    robot, system, u = symmetric
    res = np.abs(system.residual(u)) / system.equation_scale
    assert res.max() < 1e-12
    st = system.state(u)
    assert np.ptp(st["L0"]) == 0 and np.ptp(st["Fx"]) == 0
    c = sagedu.classify(robot, st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"])
    assert c.rank_J == 3
    assert c.rank_J_IK == 15
    assert c.type == "parallel robot"
    assert not c.confirmed
    assert c.rank_evidence["J"] == c.rank_evidence["J_IK"] == "numerical"
    assert c.evidence == "numerical"
    assert c.proofs["J"].startswith("rank >= 3") and c.proofs["J_IK"].startswith("rank >= 15")
    assert abs(c.det_J) < 1e-12


def test_singular_symmetric_solution_is_refused_by_the_certificate_not_returned(symmetric):
    """At the symmetric pose the equal-tension root is a parallel-robot singularity: J_IK is
    singular there, so no Newton-type certificate can exist, and the search, which returns only
    certified roots, must not return it as a solution (its rejects say why). The root itself,
    built from the symmetry, satisfies the IK equations to rounding level."""
    robot, system, u = symmetric
    F = system.residual(u) / system.equation_scale
    assert np.max(np.abs(F)) < 1e-12
    cert = sagedu.certify(system, u)
    assert not cert.certified
    sols = sagedu.ik_solutions(robot, sagedu.Pose(list(SYM_POSE)), seed=0, patience=30)
    equal = [s for s in sols if np.ptp(s.L0) <= 1e-8 * np.mean(s.L0)]
    assert not equal, "a singular root cannot have been certified"
    assert sols.rejected


def _random_forces_wrench(robot, q, seed):
    rng = np.random.default_rng(seed)
    Fx = rng.uniform(10, 300, robot.n)
    Fz = -rng.uniform(10, 300, robot.n)
    W = sagedu.wrench_matrix(robot, q, Fx, Fz)
    return np.linalg.svd(W, compute_uv=False)


@pytest.mark.parametrize("q", [(0.3, 0.0, 2.0, 0, 0, 0), (0.3, -0.2, 2.5, 0, 0, 0),
                               (-0.1, 0.4, 1.0, 0, 0, 0)])
def test_symmetric_robot_translated_keeps_rank_five(q):
    """Off the axis by a pure translation d, the preset stays singular (rank J = 5), for
    *any* cable forces: the A_i are the B_i scaled by 10 about the axis, so the vertical
    plane of every cable contains the vertical line through (10/9) d_xy; every cable tangent
    lies in its plane, hence meets that line, and the six lines belong to one linear complex
    (no moment about that line). So "x = 0.3 gives rank 6 again" is false for this preset.
    Checked: sigma_6 / sigma_1 < 1e-12, sigma_5 / sigma_1 > 1e-3 (rank exactly 5)."""
    robot = sagedu.model.robots.symmetric_six()
    for seed in range(3):
        sv = _random_forces_wrench(robot, np.array(q, float), seed)
        assert sv[-1] / sv[0] < 1e-12
        assert sv[-2] / sv[0] > 1e-3


@pytest.mark.parametrize("q", [(0.3, 0.0, 2.0, 0.1, 0, 0), (0.3, 0.0, 2.0, 0, 0, 0.2),
                               (0.0, 0.0, 2.0, 0.3, 0, 0)])
def test_symmetric_robot_rotated_has_rank_six(q):
    """Turning the platform (roll or yaw) breaks the common line: rank J = 6 for generic
    cable forces (sigma_6 / sigma_1 > 1e-8, far above rounding and above ``classify``'s
    rank tolerance 1e-10; the matrix stays ill-conditioned, ~1e-6 ... 1e-2, because the
    platform hexagon is still close to similar to the base one)."""
    robot = sagedu.model.robots.symmetric_six()
    for seed in range(3):
        sv = _random_forces_wrench(robot, np.array(q, float), seed)
        assert sv[-1] / sv[0] > 1e-8


def test_symmetric_solution_moved_to_x03(symmetric):
    """The brief's check: Newton from the symmetric solution at ``x = 0.3``. Whatever it
    returns, it must not claim a regular solution there (every IK state at that pose has
    rank J <= 5, previous test), and what it reports must be true: if it says converged, the
    scaled residual is below 1e-10 and ``classify`` says "parallel robot", rank J = 5; if it
    says it did not converge, the residual at its last iterate is indeed not small, and that
    state (with Fx > 0) is classified rank J = 5 too, the lower bound proved."""
    from _helpers_solvers import scaled_residual

    robot, system, u = symmetric
    moved = system.with_values(x=0.3)
    res = sagedu.newton(moved, u)
    last = np.asarray(res.u, dtype=float)
    if res.converged:
        assert scaled_residual(moved, last) < 1e-10
    else:
        assert scaled_residual(moved, last) > 1e-10, res.message
        with pytest.raises(sagedu.ConvergenceError):
            _ = res.solution
    st = moved.state(last)
    assert (st["Fx"] > 0).all()
    c = sagedu.classify(robot, st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"])
    assert c.rank_J == 5 and c.type == "parallel robot"
    assert c.proofs["J"].startswith("rank >= 5")


def test_fold_ranks_not_proved_on_the_enclosure_are_not_confirmed(monkeypatch):
    """When the proof on the whole certified enclosure fails (here forced), the fold's ranks
    keep only the proof at the enclosure's centre: ``proofs`` says so, the evidence is at most
    "proved_at_point" and ``confirmed`` is False (issue 18: it used to stay True)."""
    import copy

    import sagedu.analyses._folds as folds

    fold = marionet_fold()
    f = copy.copy(fold)
    with mpmath.workdps(40):
        qf, L0f, Fxf, Fzf, af = fold.aug.unpack(fold.y)
        f.classification = sagedu.classify(fold.aug.robot, qf, L0f, Fxf, Fzf, af)
    assert f.classification.evidence != "proved" and not f.classification.confirmed
    monkeypatch.setattr(folds, "prove_ranks", lambda *a, **k: {
        m: "not proved: forced by the test" for m in ("J", "J_IK", "J_FK")})
    folds._prove_fold_ranks(f, fold.system, fold.certificate)
    c = f.classification
    assert not c.confirmed
    assert c.evidence in ("proved_at_point", "numerical")
    assert c.rank_evidence["J"] == "proved_at_point"  # full rank at the centre only
    assert c.rank_evidence["J_IK"] == "numerical"  # rank 17 <= 17 rests on the SVD
    assert "computed point" in c.proofs["J"] and "forced by the test" in c.proofs["J"]
    assert "evidence: " in c.summary()


def test_singular_root_and_classify_share_one_rank_rule(symmetric):
    """The singular root at the symmetric pose (section III.A.1): the search's rank of its
    scaled J_IK and ``classify``'s rank of J_IK are one decision (``numerical_rank`` at
    ``RANK_RTOL``, issue 18: they used to be 1e-9 and 1e-10), and the root, a float point whose
    deficiency rests on the SVD, says "numerical"."""
    from sagedu.analyses._singular_roots import singular_root
    from sagedu.solvers import RANK_RTOL, numerical_rank, singular_values

    robot, system, u = symmetric
    root, sing = singular_root(system, u)
    assert root is not None and sing is not None
    assert sing.rank == sing.classification.rank_J_IK == 15
    assert sing.classification.tol == RANK_RTOL
    sv = singular_values(sagedu.systems.scaled_jacobian(system, root))
    assert numerical_rank(sv) == sing.rank
    d = sing.to_dict()
    assert d["evidence"] == "numerical" and d["type_evidence"] == "numerical"
    assert d["rank_evidence"]["J_FK"] == "proved_at_point"

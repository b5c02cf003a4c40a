"""Section IV.A: FK branches followed to their ends, FK folds certified, partners, the CLI.

The fold checked here is the first fold of COGIRO's FK branch through the IK pose (1, 0, 2) as
``L0_1`` decreases (the lengths of :data:`sagedu.paper._paper.COGIRO_L0`), followed with the
suspended model's restriction lifted (``suspended = False``), where it reaches ``Fx ~ 8.5e5 N``:
the high-tension regime of the paper's Table III. The independent checks use mpmath at 50
digits and the FK residual and Jacobian directly, not the Moore-Spence system that certified it.
"""

from __future__ import annotations

import dataclasses
import json

import mpmath
import numpy as np
import pytest

import sagedu.model.robots as robots
from sagedu.analyses._branch_ends import end_diagnostics, follow_to_ends, same_fold
from sagedu.analyses._fk_starts import reduced_fk
from sagedu.analyses._solutions import Solution
from sagedu.continuation._arclength import follow_arclength
from sagedu.continuation._continuation import crossings
from sagedu.errors import Interrupted, InvalidInputError
from sagedu.model._kinematics import cable_geometry, jacobian
from sagedu.model._layout import FK_LAYOUT
from sagedu.numbers._backend import MPMATH
from sagedu.paper._paper import COGIRO_L0
from sagedu.solvers._certify import certify
from sagedu.systems._constructors import fk_system


@pytest.fixture(scope="module")
def cogiro_start():
    """The certified FK solution of COGIRO at its IK lengths near the IK pose (1, 0, 2)."""
    fk = fk_system(robots.cogiro(), list(COGIRO_L0))
    u = reduced_fk(fk, np.array([1.0, 0.0, 2.0, 0.0, 0.0, 0.0]))
    cert = certify(fk, u)
    assert cert.certified
    return Solution(u, fk, cert)


@pytest.fixture(scope="module")
def lifted_end(cogiro_start):
    """Its branch as L0_1 decreases, suspended restriction lifted: first fold located (30
    digits asked for), no partner chain, no perturbation (kept for the slow test)."""
    lifted = dataclasses.replace(cogiro_start.system.robot, suspended=False)
    ends = follow_to_ends([cogiro_start], "L0_1", -1, dps=30, max_folds=1, perturb=False,
                          robot=lifted, certified=False)
    return ends


def _mp_fk(robot, L0, y_state):
    """The FK system at lengths L0 (mpmath) and the state's unknowns in it."""
    fk = fk_system(robot, L0)
    q, _, Fx, Fz, alpha = y_state
    return fk, fk.pack(q=q, Fx=Fx, Fz=Fz, alpha=alpha)


def test_fk_fold_is_certified_and_checked_at_50_digits(lifted_end):
    """The fold: >= 25 certified digits (30 asked), both of the paper's systems agree, J_FK
    corank 1 proved, J regular (a full FK singularity). Independently, at 50 digits: the FK
    residual at the fold's state with L0_1 at the certified value is at the level of its last
    certified digit (scaled),
    and det J_FK (eq. 7, twist columns, the FK Jacobian itself) has opposite signs at two
    points on either side of the fold along its null vector, 1e-12 (scaled) away, far outside
    the certified radius."""
    end = lifted_end.ends[0]
    assert end.end == "fold" and end.certified and end.digits >= 25
    f = end.fold
    assert f.agree, "the paper's determinant system and Moore-Spence disagree"
    assert f.classification.type == "full FK"
    assert f.classification.proofs["J_FK"].startswith("rank = 29 exactly")
    assert f.classification.proofs["J"].startswith("full rank")
    aug = f.aug
    robot = aug.robot
    with mpmath.workdps(50):
        y = MPMATH.asarray(f.y)
        # the lengths as written (decimals), L0_1 at the certified value
        L0 = np.array([mpmath.mpf(x) for x in COGIRO_L0], dtype=object)
        L0[0] = mpmath.mpf(f.value_string)
        q, _, Fx, Fz, alpha = aug.unpack(y, MPMATH)
        fk, u = _mp_fk(robot, L0, (q, None, Fx, Fz, alpha))
        F = fk.residual(u, MPMATH)
        # L0_1 carries the certified digits only: the residual is of the order of that
        # truncation (|dF/dL0_1| L0_1 is O(1) in scaled units), far below 1e-20 either way
        bound = 10.0 ** (2 - end.digits)
        assert max(abs(F[i]) / fk.equation_scale[i] for i in range(len(F))) < bound
        # the null vector of the FK Jacobian at the fold (the pose columns of u), unit
        # scaled: det J_FK along it changes sign through the fold
        v = np.asarray(f.v)
        scale = fk.unknown_scale(u)
        vmax = max(abs(v[k]) / scale[k] for k in range(len(v)))
        signs = []
        for t in (mpmath.mpf("1e-12"), mpmath.mpf("-1e-12")):
            ut = np.array([u[k] + t * v[k] / vmax for k in range(len(u))], dtype=object)
            qt, _, Fxt, Fzt, at = fk.unpack(ut, MPMATH)
            J = jacobian(robot, FK_LAYOUT, qt, fk.L0, Fxt, Fzt, at, MPMATH, wrt="twist")
            signs.append(mpmath.sign(mpmath.det(mpmath.matrix(J.tolist()))))
        assert signs[0] == -signs[1] != 0
    assert 1e-12 > f.radius  # the two points lie outside the certified interval


def test_end_diagnostics_against_cauchy_binet_and_svd(lifted_end):
    """For 8 cables |J| is sqrt(det(J J^T)); by the Cauchy-Binet formula that is the root of
    the sum of the 28 squared 6 x 6 minors, and also the product of J's singular values."""
    st = lifted_end.ends[0].end_state
    robot = lifted_end.robot
    d = end_diagnostics(robot, st)
    assert d.minors.shape == (28,)
    assert np.isclose(d.det_J, np.sqrt(np.sum(d.minors ** 2)), rtol=1e-9)
    from sagedu.model._kinematics import wrench_matrix

    W = wrench_matrix(robot, st["pose"], st["Fx"], st["Fz"])
    assert np.isclose(d.det_J, np.prod(np.linalg.svd(W, compute_uv=False)), rtol=1e-9)
    assert d.max_Fx == pytest.approx(float(np.max(st["Fx"])))
    assert d.max_Fx > 1e5  # the high-tension regime of the paper's Table III
    assert d.cond_J_IK > 1e4


def test_same_fold_proves_equality_and_refuses_a_point_elsewhere(lifted_end):
    """A fold is the same as itself; a point 1 cm away in L0_1 (not a fold: far from any
    root of the Moore-Spence system) is not proved to be the same."""
    f = lifted_end.ends[0].fold
    assert same_fold(f, f)
    other = dataclasses.replace(f, y=f.y.copy())
    other.y[other.aug.index("L0_1")] += mpmath.mpf("0.01")
    assert not same_fold(f, other)


def test_same_fold_proves_b_own_enclosure_too(lifted_end):
    """``same_fold(a, b)`` must prove that ``b``'s own certified enclosure holds the same root,
    not only that ``a``'s box lies near ``b``'s point: a fold whose point is ``a``'s but whose
    certificate encloses a point 1e-6 away in L0_1 (relative to its size: far outside every
    uniqueness radius) is refused, while ``a`` and ``b`` swapped with a consistent
    certificate pass."""
    f = lifted_end.ends[0].fold
    k = f.aug.index("L0_1")
    center = np.array(f.certificate.center, dtype=object)
    with mpmath.workdps(f.dps):
        center[k] = center[k] * (1 + mpmath.mpf("1e-6"))
    elsewhere = dataclasses.replace(f, certificate=dataclasses.replace(f.certificate,
                                                                       center=center))
    assert same_fold(f, f)
    assert not same_fold(f, elsewhere)


def test_fold_and_end_carry_evidence(lifted_end):
    """A certified fold is "proved", its type's evidence that of its classification, and the
    end says so in its JSON (issue 18)."""
    e = lifted_end.ends[0]
    f = e.fold
    assert f.certified and f.evidence == "proved" and e.evidence == "proved"
    c = f.classification
    assert c.rank_evidence["J_FK"] == "proved"  # the corank, from the certificate
    assert c.confirmed == (c.evidence == "proved")
    d = e.to_dict()
    assert d["evidence"] == "proved" and d["type_evidence"] == c.evidence
    assert d["fold"]["rank_evidence"] == c.rank_evidence
    # an end that is not a certified fold is numerical
    assert dataclasses.replace(e, fold=None).evidence == "numerical"
    assert dataclasses.replace(e, end="range", fold=None).to_dict()["evidence"] == "numerical"


def test_same_fold_sees_a_pose_whose_angles_are_two_pi_apart(lifted_end):
    """COGIRO's branches 7 and 11 (preset lengths, lifted model) meet at one fold, reached once
    with yaw 3.58 and once with yaw -2.70 = 3.58 - 2 pi: the same pose. The equations are
    2 pi-periodic in the angles, so the pair must be proved whichever way the yaw ran; a shift
    that is not a whole turn is still refused."""
    f = lifted_end.ends[0].fold
    k = f.aug.index("yaw")
    with mpmath.workdps(f.dps):
        turned = dataclasses.replace(f, y=f.y.copy())
        turned.y[k] = turned.y[k] - 2 * mpmath.pi
        # (only this way round: ``turned`` keeps f's certificate, made for the unturned point)
        assert same_fold(f, turned)
        half = dataclasses.replace(f, y=f.y.copy())
        half.y[k] = half.y[k] + mpmath.pi
        assert not same_fold(f, half)


def test_suspended_branch_ends_at_the_anchor_height(cogiro_start):
    """With the suspended model the same branch stops where an attachment reaches its
    anchor's height (checked on the geometry of the last point), before any fold."""
    ends = follow_to_ends([cogiro_start], "L0_1", -1, perturb=False, max_folds=1,
                          certified=False)
    e = ends.ends[0]
    assert e.end == "model_edge" and e.fold is None and not e.certified
    d, _ = cable_geometry(ends.robot, e.end_state["pose"])
    assert float(np.max(d[:, 2])) > -1e-3 and "height of its anchor" in e.reason
    assert ends.counts()["model_edge"] == 1


def test_interrupt_returns_the_branches_done(cogiro_start):
    calls = []

    def progress(k, total, text):
        calls.append(k)
        if k == 1:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted) as info:
        follow_to_ends([cogiro_start, cogiro_start], "L0_1", -1, perturb=False,
                       progress=progress, certified=False)
    part = info.value.partial
    assert part.interrupted and len(part.ends) == 1 and calls == [0, 1]


@pytest.mark.parametrize("kwargs, fragment", [
    ({"param": "L0_9"}, "L0_9"),
    ({"direction": 2}, "direction must be +1 or -1"),
    ({"bounds": (11.0, 12.0)}, "does not contain the starting L0_1"),
    ({"param": "x"}, "x is an unknown of the system"),
])
def test_bad_input_is_refused(cogiro_start, kwargs, fragment):
    with pytest.raises(InvalidInputError, match=fragment.replace("+", r"\+")):
        follow_to_ends([cogiro_start], **kwargs)


def test_no_solutions_is_refused():
    with pytest.raises(InvalidInputError, match="no solutions"):
        follow_to_ends([])


# ------------------------------------------------------------------ partners


@pytest.fixture(scope="module")
def marionet_search():
    from sagedu.analyses._fk_search import fk_search

    return fk_search(robots.marionet_crane(), [13.97, 19.10, 18.39, 11.31, 8.77, 15.69],
                     max_starts=300, hop=False)


def test_partner_through_the_fold_returns_to_a_solution_of_the_search(marionet_search):
    """On MARIONET-CRANE some FK branch, followed as L0_1 grows, folds and comes back to the
    starting lengths on another solution the search found: the partner branch through the
    fold. Checked: the fold is certified; Newton at the starting lengths from the return
    crossing lands in the certified enclosure of that search solution; and the branch of that
    solution, followed the same way, ends at the same fold: the two are a pair (proved by
    :func:`same_fold`, and their certified values agree)."""
    from sagedu.analyses._solutions import merge_root
    from sagedu.solvers._newton import newton

    sols = marionet_search
    assert len(sols) >= 2
    L1 = float(sols[0].system.L0[0])
    pick = back = None
    for k, s in enumerate(sols):  # which branch comes back (cheap float64 following)
        b = follow_arclength(s.system, s.u, "L0_1", direction=1, bounds=(0.1, 3 * L1),
                             max_steps=1500, returns_to=L1, max_folds=2, rescale=True)
        if b.end == "returned" and len(b.folds) == 1:
            j, new = merge_root(s.system, crossings(b, L1, b.folds[0].index)[-1][1],
                                list(sols), {})
            if j >= 0 and not new and j != k:
                pick, back = k, j
                break
    assert pick is not None, "no MARIONET-CRANE FK branch came back through one fold"
    ends = follow_to_ends(sols, "L0_1", +1, dps=30, max_folds=1, perturb=False,
                          only=[pick, back], certified=False)
    e, e2 = ends.ends
    assert e.end == "fold" and e.certified and e2.end == "fold" and e2.certified
    assert e.returns_to == back and not e.returned_new
    assert ends.counts()["found_by_partners"] == 0
    b = e.branch
    _, guess = crossings(b, L1, b.folds[-1].index)[-1]
    target = sols[back]
    r = newton(target.system, guess)
    assert r.converged
    r = newton(target.system, target.system.canonical(r.u))  # angles in the search's range
    assert r.converged and target.certificate.contains(r.u)
    assert e.pair == back and e2.pair == pick and ends.pairs() == [tuple(sorted((pick, back)))]
    assert abs(e.fold.value - e2.fold.value) <= e.fold.radius + e2.fold.radius


@pytest.mark.slow
def test_perturbation_method_finds_two_branches_at_the_fold(lifted_end):
    """The paper's check (lengths moved by < 0.01 mm, homotopy back): two distinct
    certified FK solutions next to the fold, whose homotopies reach the fold's lengths."""
    from sagedu.analyses._branch_ends import perturbation_partner

    p = perturbation_partner(lifted_end.ends[0].fold)
    assert p.found and len(p.roots) >= 2
    fold = lifted_end.ends[0].fold
    L0s = np.asarray(fold.aug.L0, dtype=float).copy()
    L0s[0] = float(fold.value)
    assert 0 < np.max(np.abs(p.L0n - L0s)) <= 1e-5  # moved by less than 0.01 mm
    assert all(e >= 0.99 for e in p.eps_reached)


# ------------------------------------------------------------------ the CLI


def _run(capsys, *argv):
    from sagedu.cli._cli import main

    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("argv, fragment", [
    (["--L0", *COGIRO_L0, "--along", "L0_9"], "cogiro has 8 cables"),
    (["--L0", *COGIRO_L0[:7], "--along", "L0_1"], "L0 must have 8 values"),
    (["--L0", *COGIRO_L0, "--along", "x"], "with --L0 the pose is unknown"),
    (["--L0", *COGIRO_L0, "--along", "L0_1", "--range", "11", "12"], "does not contain"),
    (["--pose", "1", "0", "2", "--along", "L0_1"], "with --pose the moving parameter"),
])
def test_cli_bad_input_is_refused_before_any_search(capsys, monkeypatch, argv, fragment):
    import sagedu.analyses._fk_search

    def refuse(*a, **k):
        raise AssertionError("a search ran although an option was invalid")

    monkeypatch.setattr(sagedu.analyses._fk_search, "fk_search", refuse)
    status, out, err = _run(capsys, "fold", "cogiro", *argv)
    assert status == 2 and out == "" and fragment in err


def test_cli_fold_fk_json_schema(capsys, monkeypatch, cogiro_start):
    """``sagedu fold cogiro --L0 ... --along L0_1 --direction -1 --json`` (the FK search
    replaced by the one solution of the fixture): one ``branches`` entry with the keys of
    issue 11 item 7, the pose with the keys of ``sagedu fk --json``, and ``folds``."""
    import sagedu.analyses._fk_search
    from sagedu.analyses._solutions import SolutionSet

    def one(robot, L0, **kw):
        s = SolutionSet()
        s.solutions.append(cogiro_start)
        return s

    monkeypatch.setattr(sagedu.analyses._fk_search, "fk_search", one)
    status, out, err = _run(capsys, "fold", "cogiro", "--L0", *COGIRO_L0, "--along", "L0_1",
                            "--direction", "-1", "--max-folds", "1", "--no-perturb",
                            "--past-anchors", "--dps", "20", "--json", "--quiet",
                            "--max-tubes", "40")
    assert status == 0, err
    d = json.loads(out)
    assert {"robot", "folds", "branches", "counts"} <= set(d)
    (b,) = d["branches"]
    for key in ("pose", "end", "value", "digits", "certified", "type", "det_J_FK", "det_J",
                "cond_J_IK", "max_Fx", "pair", "partner_chain"):
        assert key in b, key
    assert set(b["pose"]) == set(cogiro_start.to_dict()["pose"])
    assert b["end"] == "fold" and b["certified"] is True and b["digits"] >= 15
    assert isinstance(b["value"], str) and mpmath.mpf(b["value"]) > 0.1
    assert b["pair"] is None and {"folds", "returns_to"} <= set(b["partner_chain"])
    assert len(d["folds"]) == 1 and d["folds"][0]["value"] == b["value"]
    # evidence on each end, fold, pair and partner entry (issue 18)
    assert b["evidence"] == "proved" and b["pair_evidence"] is None
    assert b["partner_chain"]["evidence"] == "numerical"
    assert d["folds"][0]["evidence"] == "proved" and b["fold"]["evidence"] == "proved"
    assert d["folds"][0]["type_evidence"] in ("proved", "proved_at_point", "numerical")
    # issue 21: how the branch was followed. By default proved parameter tubes from the start
    # (--max-tubes of them: far from the fold at L0_1 = 3.69, so the rest of the branch is
    # the float continuation's, and the whole "numerical")
    fw = b["followed"]
    assert {"evidence", "tubes", "seconds", "pieces"} <= set(fw)
    assert fw["tubes"] == 40 and fw["evidence"] == "numerical"
    assert fw["pieces"][0]["kind"] == "tubes" and fw["pieces"][0]["evidence"] == "proved"
    assert fw["pieces"][0]["from"] == pytest.approx(float(COGIRO_L0[0]), abs=1e-12)
    assert {p["evidence"] for p in fw["pieces"][1:]} == {"numerical"}
    # --fast: the float continuation only, the same end
    status, out, err = _run(capsys, "fold", "cogiro", "--L0", *COGIRO_L0, "--along", "L0_1",
                            "--direction", "-1", "--max-folds", "1", "--no-perturb",
                            "--past-anchors", "--dps", "20", "--json", "--quiet", "--fast")
    assert status == 0, err
    (f,) = json.loads(out)["branches"]
    assert f["followed"]["evidence"] == "numerical" and f["followed"]["tubes"] == 0
    assert f["value"] == b["value"] and f["followed"]["pieces"] == []

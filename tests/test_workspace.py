"""Workspace cross-sections (issue 14), checked against independent computations.

* the traced fold-curve points are folds: refined at 30 digits in mpmath they move by less
  than 1e-9, and there the smallest singular value of J_IK (computed at 30 digits, a different
  computation from the Moore-Spence system) is ~1e-25 of the largest;
* the polylines stay within 1e-6 m of the curves: at the middle of every chord, the curve
  point found by Newton on that line is within 1e-6 of the chord;
* the curves agree with a grid of complete IK searches: at every grid point the branches that
  exist within the limits are those that the curves predict (crossing parity from the anchor).

The cross-section is computed once (a small box around the pose of section III.A.2).
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

import sagedu.model.robots as robots
from sagedu.analyses._cross_sections import cross_section, grid_section
from sagedu.continuation._curves import solve_square
from sagedu.errors import InvalidInputError
from sagedu.numbers._backend import MPMATH
from sagedu.solvers._newton import newton
from sagedu.solvers._rank import singular_values
from sagedu.systems._augmented import Pinned, Plane

#: a detail of Fig. 4 (right): the pose of section III.A.2 and the corner of the sing curve
BOX = (1.1, 1.3, 11.7, 11.95)
POSE = (1.196, 11.83)


@pytest.fixture(scope="module")
def section():
    return cross_section(robots.marionet_crane(), "z=2", BOX, reference=POSE, scan=1)


def test_curves_found(section):
    kinds = {(c.kind, c.cable) for c in section.curves}
    # the sing curve and the limits of cables 3 and 6 bound the two branches (paper Fig. 4)
    assert {("sing", None), ("length", 3), ("length", 6)} <= kinds
    active = {(section.curves[p["curve"]].kind, section.curves[p["curve"]].cable, p["branch"])
              for p in section.pieces if p["active"]}
    assert ("sing", None, "+-") in active
    assert ("length", 3, "+") in active and ("length", 6, "-") in active
    for c in section.curves:
        assert np.max(c.residuals) < 1e-9
        assert c.certificates and all(ct.certified for ct in c.certificates.values())
    # the corner where sing meets L0_3 = 25 is proved (the fold system with L0_3 pinned)
    sing = next(c for c in section.curves if c.kind == "sing")
    corner = [e for e in sing.events if e.kind == "length_limit" and e.located]
    assert corner and all(sing.certificates[e.index].certified for e in corner)
    assert all(abs(sing.L0[e.index, e.cable - 1] - 25.0) < 1e-12 for e in corner)


def test_pose_lies_next_to_the_sing_curve(section):
    """The paper's fold x_g = 1.19895104362427 at y_g = 11.83 is a point of the sing curve."""
    sing = [c for c in section.curves if c.kind == "sing" and
            np.min(np.abs(c.points[:, 1] - 11.83)) < 2e-3 and
            np.min(np.abs(c.points[:, 0] - 1.199)) < 2e-3]
    assert sing
    c = sing[0]
    k = int(np.argmin(np.abs(c.points[:, 1] - 11.83)))
    w = solve_square(Pinned(c.system, 1, 11.83), c.w[k])
    # section III.A.2 (paper: 1.1989510436242703461; the preset as written: ...2695354)
    assert abs(w[0] - 1.1989510436242695) < 1e-10


def test_fold_points_at_high_precision(section):
    c = next(c for c in section.curves if c.kind == "sing")
    for k in np.linspace(0, len(c.w) - 1, 3).round().astype(int):
        sq = c.pinned(int(k))
        with mpmath.workdps(30):
            r = newton(sq, MPMATH.asarray(c.w[k]), dps=30, max_iter=20)
            assert r.converged
            wm = r.u
            scale = sq.unknown_scale(c.w[k])
            moved = max(abs(float(a - b)) / s for a, b, s in zip(wm, c.w[k], scale,
                                                               strict=True))
            assert moved < 1e-9
            y, _ = sq.split(wm)
            aug = sq.aug
            J = aug.jacobian(y, MPMATH)
            rows = [i for i, e in enumerate(aug.equation_names) if not e.startswith("E_alpha")]
            cols = [j for j, n in enumerate(aug.names) if n.startswith(("L0_", "Fx_", "Fz_"))]
            s = np.array([float(v) for v in aug.unknown_scale(y)])[cols]
            M = np.array([[J[i, j] * s[m] / aug.equation_scale[i] for m, j in enumerate(cols)]
                          for i in rows], dtype=object)
            sv = singular_values(M, dps=30)
            assert float(sv[-1] / sv[0]) < 1e-20 and float(sv[-2] / sv[0]) > 1e-8


def test_polyline_within_1e6(section):
    for c in section.curves:
        P = c.points
        for k in range(1, len(c.w)):
            chord = P[k] - P[k - 1]
            if not np.any(chord):
                continue
            pin = int(np.argmax(np.abs(chord)))
            mid = 0.5 * (c.w[k] + c.w[k - 1])
            w = solve_square(Pinned(c.system, pin, float(mid[pin])), mid)
            assert w is not None
            # distance of the curve point from the chord's line
            d = w[:2] - P[k - 1]
            dist = abs(d[0] * chord[1] - d[1] * chord[0]) / np.linalg.norm(chord)
            assert dist < 1e-6, (c.kind, c.cable, k, dist)


@pytest.mark.parametrize("shape", [(6, 6), pytest.param((14, 14), marks=pytest.mark.slow)])
def test_against_grid_of_ik_searches(section, shape):
    robot = robots.marionet_crane()
    grid = grid_section(robot, "z=2", BOX, shape, patience=60)
    pts = grid.points
    pred = section.membership(pts)
    lines = [c.points for c in section.curves]
    checked = 0
    for n, p in enumerate(pts):
        near = min(np.min(np.linalg.norm(P - p, axis=1)) for P in lines)
        if near < 1e-3:
            continue
        j, i = divmod(n, len(grid.a))
        for b in ("+", "-"):
            count = grid.counts[b][j, i]
            assert count <= 1
            assert bool(count) == bool(pred[b][n]), (p, b, count)
        checked += 1
    assert checked >= 0.7 * len(pts)
    # both branches are met on the grid, so the test sees the region of each
    assert grid.counts["+"].any()


def test_json_layout(section):
    d = section.to_dict()
    assert d["curves"] and {"kind", "branch", "points", "cable", "active"} <= set(d["curves"][0])
    kinds = {c["kind"] for c in d["curves"]}
    assert kinds == {"sing", "length"}
    for c in d["curves"]:
        assert (c["cable"] is None) == (c["kind"] == "sing")
        assert len(c["points"][0]) == 2
    # the length-limit curves in proved tubes (issue 21), the fold curves float traces with
    # their certified points proved (issue 18's evidence): the section is as strong as its
    # weakest curve
    assert d["evidence"] == "numerical" and section.evidence == "numerical"
    for t, c in zip(d["traced"], section.curves, strict=True):
        want = "proved" if c.kind == "length" else "numerical"
        assert t["evidence"] == want == c.to_dict()["evidence"]
        fo = t["followed"]
        assert fo["evidence"] == want and {"tubes", "seconds"} <= set(fo)
        assert (fo["tubes"] > 0) == (want == "proved")
        assert t["certified_sample"] and all(
            s["evidence"] == ("proved" if s["certified"] else "numerical")
            for s in t["certified_sample"])
        assert t["types_evidence"] == "numerical"
        assert np.array_equal(np.array(c.to_dict()["points"]), c.points)


def test_bad_input():
    with pytest.raises(InvalidInputError, match="box"):
        cross_section(robots.marionet_crane(), "z=2", (1.3, 1.1, 11.7, 11.95))
    with pytest.raises(InvalidInputError, match="6-cable"):
        cross_section(robots.cogiro(), "z=2", BOX)
    with pytest.raises(InvalidInputError, match="plane"):
        Plane.parse("z")


# ------------------------------------------------------------------ part 3: paths


def test_no_path_between_the_two_solutions_of_section_III_A_2():
    """Section III.A.2: the two IK solutions at (1.196, 11.83, 2) are on the two sides of the
    fold. ik_path proves no path exists; independently, the float64 determinants have opposite
    signs, and the arclength branch of solution 1 reaches solution 2 only through a sign change
    of det J_IK at its fold."""
    from sagedu.analyses._paths import ik_path
    from sagedu.continuation._arclength import follow_arclength
    from sagedu.paper._paper import MARIONET_POSE

    robot = robots.marionet_crane()
    ans = ik_path(robot, MARIONET_POSE, 1, 2)
    assert ans.exists is False and "no path" in ans.reason
    assert ans.evidence == "proved" and ans.to_dict()["evidence"] == "proved"
    dets = [np.linalg.det(s.system.jacobian(s.u)) for s in ans.solutions]
    assert list(np.sign(dets).astype(int)) == ans.signs
    s1, s2 = ans.solutions
    b = follow_arclength(s1.system, s1.u, "x", h=0.005, h_max=0.02, bounds=(1.19, 1.3),
                         max_steps=400)
    kinds = [e.kind for e in b.events if e.kind in ("fold", "det_sign")]
    assert kinds[:2] == ["det_sign", "fold"]
    # back at x = 1.196 on the other side of the fold: solution 2
    back = [k for k in range(b.folds[0].index, len(b.points)) if b.parameters[k] <= 1.196]
    assert back
    k = back[0]
    assert np.max(np.abs(b.state(k)["L0"] - s2.L0)) < 0.05


def test_path_bad_input():
    from sagedu.analyses._paths import ik_path
    from sagedu.paper._paper import MARIONET_POSE

    with pytest.raises(InvalidInputError, match="does not exist"):
        ik_path(robots.marionet_crane(), MARIONET_POSE, 1, 3)
    with pytest.raises(InvalidInputError, match="same solution"):
        ik_path(robots.marionet_crane(), MARIONET_POSE, 2, 2)


def test_cli_path_json(capsys):
    import json

    from sagedu.cli._cli import main

    assert main(["path", "marionet-crane", "--pose", "1.196", "11.83", "2", "--from", "1",
                 "--to", "2", "--json", "-q"]) == 1
    d = json.loads(capsys.readouterr().out)
    assert d["exists"] is False and sorted(d["signs"]) == [-1, 1] and len(d["solutions"]) == 2
    assert d["evidence"] == "proved"


def test_cli_workspace_errors(capsys):
    from sagedu.cli._cli import main

    assert main(["workspace", "marionet-crane", "--box", "1", "0", "11", "12", "-q"]) == 2
    assert "box" in capsys.readouterr().err
    assert main(["workspace", "marionet-crane", "--plane", "w=2", "--box", "0", "1", "11",
                 "12", "-q"]) == 2


# ------------------------------------------------------------------ part 2: combined


def test_combined_system_derivatives(section):
    """The square combined system's Jacobian and second derivatives against central
    differences (of its residual and of its Jacobian), at a point of the sing curve."""
    from sagedu.systems._augmented import full_system
    from sagedu.systems._curve_systems import CombinedSystem

    c = next(c for c in section.curves if c.kind == "sing")
    y, v = c.system.split(c.w[len(c.w) // 2])
    q, L0, Fx, Fz, al = c.system.aug.unpack(y)
    full = full_system(c.system.aug.robot, q)
    y6 = full.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=al)
    rng = np.random.default_rng(1)
    u0 = rng.normal(size=24)
    cs = CombinedSystem(full, section.plane, y6, v, u0)
    w = cs.pack(cs.reduce(y6), v, u0)
    assert cs.is_square and cs.n_unknowns == cs.n_equations == len(w) == 74
    J = cs.jacobian(w)
    s = cs.unknown_scale(w)
    rows, cols, vals = cs.derivatives(w, 2)
    H = {}
    for i, (a, b), val in zip(rows, cols, vals, strict=True):
        H[(int(i), int(a), int(b))] = H.get((int(i), int(a), int(b)), 0.0) + val
    for k in (0, 1, 2, 8, 14, 30, 50, 73):  # plane, L0, Fx, Fz, alpha, v, u columns
        e = np.zeros(74)
        e[k] = 1e-6 * s[k]
        fd = (cs.residual(w + e) - cs.residual(w - e)) / (2 * e[k])
        np.testing.assert_allclose(fd, J[:, k], rtol=1e-5, atol=1e-6 * np.abs(J).max())
        dJ = (cs.jacobian(w + e) - cs.jacobian(w - e)) / (2 * e[k])
        for i in range(74):
            for b in range(74):
                a1, b1 = min(k, b), max(k, b)
                exact = H.get((i, a1, b1), 0.0)
                assert abs(dJ[i, b] - exact) <= 1e-4 * (abs(exact) + 1e-3 * np.abs(dJ).max()), \
                    (k, i, b, dJ[i, b], exact)


def test_no_combined_singularity_on_the_sing_curves(section):
    """No sign change of det J_FK along the fold curves of the box; independently, the smallest
    singular value of the scaled J_FK (classify's SVD) stays far from 0 at sampled points."""
    from sagedu.analyses._classify import classify
    from sagedu.analyses._combined import combined_singularities

    search = combined_singularities(section)
    assert search.brackets == 0 and not search.found
    assert search.evidence == "searched" and search.to_dict()["evidence"] == "searched"
    sing = [c for c in section.curves if c.kind == "sing"]
    assert len(search.extent) == len(sing)
    for c in sing:
        for k in np.linspace(0, len(c.w) - 1, 5).round().astype(int):
            st = c.state(int(k))
            cl = classify(section.robot, st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"],
                          confirm=False)
            assert cl.rank_J_FK == 24 and cl.sv_J_FK[-1] / cl.sv_J_FK[0] > 1e-9


@pytest.mark.slow
def test_planes_on_dask_match_in_process():
    from sagedu.analyses._cross_sections import cross_sections

    robot = robots.marionet_crane()
    box = (1.15, 1.25, 11.78, 11.88)
    here = cross_sections(robot, ["z=1.98", "z=2.02"], box, reference=POSE, scan=0,
                          certify_count=0)
    there = cross_sections(robot, ["z=1.98", "z=2.02"], box, reference=POSE, scan=0,
                           certify_count=0, workers=2)
    for a, b in zip(here, there, strict=True):
        assert [c.kind for c in a.curves] == [c.kind for c in b.curves]
        for ca, cb in zip(a.curves, b.curves, strict=True):
            np.testing.assert_array_equal(ca.w, cb.w)


def test_widget_shows_a_section_and_redraws(section):
    from sagedu.presentation.widgets._workspace import workspace_explorer

    e = workspace_explorer(section=section, dpi=20)
    assert e.section is section and e.image.value[:4] == b"\x89PNG"
    assert "branch" in e.readout.value
    # a move traces again (a tiny box keeps it short)
    small = workspace_explorer(box=(1.195, 1.205, 11.825, 11.85), dpi=20)
    first = small.image.value
    small.max_length.value = 24.5
    assert len(small.sections) == 2 and small.image.value != first
    assert small.section.max_length == 24.5
    assert "sagedu-busy" not in small.readout.value  # the 'tracing ...' notice replaced
    # back to a section seen before: shown as it was drawn, not traced again
    small.max_length.value = 25.0
    assert len(small.sections) == 2 and small.image.value == first


def test_cli_workspace_json(capsys):
    import json

    from sagedu.cli._cli import main

    box = ["1.195", "1.205", "11.825", "11.85"]
    assert main(["workspace", "marionet-crane", "--plane", "z=2", "--box", *box,
                 "--reference", "1.196", "11.83", "--scan", "0", "--json", "-q"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["plane"] == {"fixed": "z", "value": "2", "coordinates": ["x", "y"]}
    kinds = {(c["kind"], c["branch"]) for c in d["curves"]}
    assert ("sing", "+-") in kinds
    for c in d["curves"]:
        P = np.array(c["points"])
        assert P.shape[1] == 2
        assert np.all((P[:, 0] >= 1.195 - 1e-12) & (P[:, 0] <= 1.205 + 1e-12))
        assert np.all((P[:, 1] >= 11.825 - 1e-12) & (P[:, 1] <= 11.85 + 1e-12))


def test_interrupt_returns_the_curves_traced(monkeypatch):
    import sagedu.analyses._cross_sections as ws
    from sagedu.errors import Interrupted

    real = ws.trace_curve
    calls = []

    def second_call_interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(ws, "trace_curve", second_call_interrupted)
    with pytest.raises(Interrupted) as info:
        cross_section(robots.marionet_crane(), "z=2", (1.195, 1.205, 11.825, 11.85),
                      reference=POSE, scan=0, certify_count=0)
    part = info.value.partial
    assert part.partial and len(part.curves) == 1 and part.pieces


# ------------------------------------------------------------------ part 3: the path search


def _check_path(robot, path, sign, spacing):
    """Independent check of a path returned by the search: every point solves the IK at 30
    digits (mpmath residual of the state as printed), consecutive points are at most one grid
    edge apart, every Fx > 0, and det J_IK (float64) has ``sign`` at every point and at every
    midpoint between consecutive points, re-solved there by Newton from the average state."""
    from sagedu.systems._constructors import ik_system

    def system_at(pose):
        return ik_system(robot, pose)

    prev = None
    for p in path:
        sys_ = system_at(p["pose"])
        u = np.concatenate([p["L0"], p["Fx"], p["Fz"]])
        assert min(p["Fx"]) > 0 and p["certified"] and p["det_sign"] == sign
        with mpmath.workdps(30):
            F = sys_.residual(MPMATH.asarray(u), MPMATH)
            assert max(abs(float(f)) / s for f, s in zip(F, sys_.equation_scale,
                                                         strict=True)) < 1e-9
        assert np.sign(np.linalg.det(sys_.jacobian(u))) == sign
        if prev is not None:
            q0, u0 = prev
            assert np.max(np.abs(np.subtract(p["pose"], q0))) <= spacing * (1 + 1e-9)
            mid = [(a + b) / 2 for a, b in zip(q0, p["pose"], strict=True)]
            sm = system_at(mid)
            r = newton(sm, (u0 + u) / 2)
            assert r.converged
            scale = sm.unknown_scale(r.u)
            # the midpoint solution lies between its neighbours (same branch, no jump)
            assert np.max(np.abs(r.u - (u0 + u) / 2) / scale) < 0.1
            assert np.sign(np.linalg.det(sm.jacobian(r.u))) == sign
        prev = (p["pose"], u)


def test_search_path_returns_a_checked_path():
    """search_path with the start as its goal comes back to it through the grid: the path it
    returns (certified by certify_path) passes the independent check above."""
    import math

    from sagedu.analyses._ik_search import ik_solutions
    from sagedu.analyses._paths import certify_path, scaled_conditioning, search_path
    from sagedu.paper._paper import MARIONET_POSE

    robot = robots.marionet_crane()
    s = ik_solutions(robot, MARIONET_POSE)[1]
    sign = int(np.sign(np.linalg.det(s.system.jacobian(s.u))))
    hit, steps, region = search_path(s.system, s.u, [s.u], math.inf, spacing=0.05, radius=2)
    assert hit == 0 and not region["interrupted"] and region["edges"] >= 2
    path = certify_path(s.system, "z", steps)
    assert sum(p["node"] for p in path) >= 3
    assert all(p["evidence"] == "proved" for p in path)  # certified, the sign proved
    assert np.allclose(path[0]["pose"], path[-1]["pose"]) and path[0]["node"]
    _check_path(robot, path, sign, 0.05)
    # the conditioning is that of sagedu.solvers.singular_values at 30 digits
    p = min(path, key=lambda p: p["conditioning"])
    from sagedu.systems._constructors import ik_system
    sys_ = ik_system(robot, p["pose"])
    u = np.concatenate([p["L0"], p["Fx"], p["Fz"]])
    J = sys_.jacobian(u) / sys_.equation_scale[:, None] * sys_.unknown_scale(u)[None, :]
    sv = singular_values(np.array(J, dtype=object), dps=30)
    assert abs(float(sv[-1] / sv[0]) - scaled_conditioning(sys_, u)) < 1e-6 * float(
        sv[-1] / sv[0]) + 1e-12


def test_same_sign_pair_is_searched_not_proved(capsys):
    """MARIONET-CRANE without a length limit has 4 IK solutions at (1.196, 11.83, 2); 1 and 3
    have the same proved sign of det J_IK. The search over a small grid does not join them,
    and the answer says it is no proof (exists None) and names the region; the CLI's JSON
    carries the same."""
    import json

    from sagedu.cli._cli import main

    code = main(["path", "marionet-crane", "--pose", "1.196", "11.83", "2", "--from", "1",
                 "--to", "3", "--no-limit", "--spacing", "0.05", "--radius", "2", "--json",
                 "-q"])
    d = json.loads(capsys.readouterr().out)
    assert code == 1 and d["signs"] == [1, 1]
    assert d["exists"] is None and d["path"] == [] and d["closest_approach"] is None
    assert d["evidence"] == "searched"
    assert "no path within the searched region" in d["reason"] and "not a proof" in d["reason"]
    assert d["region"]["box"]["x"] == pytest.approx([1.096, 1.296])
    assert d["region"]["box"]["y"] == pytest.approx([11.73, 11.93])
    assert d["region"]["states"] >= 1 and not d["interrupted"]


def test_path_search_interrupted():
    """Ctrl-C during the search (raised here by the progress callback after the first node)
    stops ik_path with Interrupted carrying the undecided answer and the region searched."""
    import math

    from sagedu.analyses._paths import ik_path
    from sagedu.errors import Interrupted
    from sagedu.paper._paper import MARIONET_POSE

    calls = []

    def progress(status):
        calls.append(status)
        if len(calls) == 2:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted) as info:
        ik_path(robots.marionet_crane(), MARIONET_POSE, 1, 3, math.inf, spacing=0.05,
                radius=2, progress=progress)
    ans = info.value.partial
    assert ans.interrupted and ans.exists is None and ans.reason.startswith("interrupted")
    assert ans.region["interrupted"] and ans.region["states"] >= 1

"""A path between two IK solutions of the same sign (issue 14, part 3), checked independently.

The case: MARIONET-CRANE at (3.532, 7.1587, 1) with its 25 m limit has three IK solutions, with
proved signs of det J_IK +, -, +. The pose lies in the thin wedge of a cusp of the fold curve of
the plane z_g = 1 (cusp point near (3.53345, 7.15613)); solutions 1 and 3 are its two outer
sheets. ``sagedu path`` joins them by a loop of poses round the cusp point. The answer is checked
without the search's own continuation:

* every point solves the IK at 30 digits (mpmath residual of the state as printed), is
  certified with det J_IK's sign proved, has every Fx > 0 and every L0 within 25 m;
* between consecutive points, a refinement (8 sub-steps, each a fresh Newton solve on the IK
  system at the interpolated pose, from the previous sub-step) stays on one branch: each
  sub-step moves the state by less than 5 % of its scale, keeps det J_IK > 0 (float64),
  Fx > 0 and L0 <= 25 m, and the chain ends at the next point of the path;
* the ends are the two solutions, which differ by metres in L0_4 and L0_6, and the path winds
  once round the cusp point;
* the closest approach reported is recomputed from the points (30-digit singular values).
"""

from __future__ import annotations

import contextlib
import io
import json
import math

import mpmath
import numpy as np
import pytest

import sagedu.model.robots as robots
from sagedu.numbers._backend import MPMATH
from sagedu.solvers._newton import newton
from sagedu.solvers._rank import singular_values
from sagedu.systems._constructors import ik_system

#: the pose (in the wedge of the cusp, 3 mm from the cusp point) and the pair joined
CASE = ["path", "marionet-crane", "--pose", "3.532", "7.1587", "1", "--from", "1", "--to", "3"]


def _run_cli(args):
    from sagedu.cli._cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(args)
    return code, json.loads(out.getvalue())


@pytest.fixture(scope="module")
def found():
    # a small grid (it does not join them: the wedge is 1e-4 m wide), then the cusp loops
    return _run_cli(CASE + ["--spacing", "0.01", "--radius", "1", "--json", "-q"])


def _state(p):
    return np.concatenate([p["L0"], p["Fx"], p["Fz"]])


def _check_refined_path(robot, path, sign, max_length, substeps=8):
    """The independent checks of the module docstring on a path (list of JSON points)."""
    for p in path:
        s = ik_system(robot, p["pose"])
        u = _state(p)
        assert p["certified"] and p["det_sign"] == sign
        assert min(p["Fx"]) > 0 and max(p["L0"]) <= max_length
        with mpmath.workdps(30):
            F = s.residual(MPMATH.asarray(u), MPMATH)
            assert max(abs(float(f)) / e for f, e in zip(F, s.equation_scale,
                                                         strict=True)) < 1e-9
    for a, b in zip(path[:-1], path[1:], strict=True):
        x = _state(a)
        for t in np.linspace(0.0, 1.0, substeps + 1)[1:]:
            q = [qa + t * (qb - qa) for qa, qb in zip(a["pose"], b["pose"], strict=True)]
            s = ik_system(robot, q)
            r = newton(s, x)
            assert r.converged
            scale = s.unknown_scale(r.u)
            assert np.max(np.abs(r.u - x) / scale) < 0.05  # no jump to another sheet
            assert sign * np.linalg.det(s.jacobian(r.u)) > 0
            st = s.state(r.u)
            assert np.min(st["Fx"]) > 0 and np.max(st["L0"]) <= max_length
            x = r.u
        assert np.max(np.abs(x - _state(b)) / s.unknown_scale(x)) < 1e-6


def test_path_found_around_a_cusp_within_the_limits(found):
    code, d = found
    assert code == 0 and d["exists"] is True and d["signs"] == [1, 1]
    assert "cusp" in d["reason"] and d["region"]["cusps"]["found"] is not None
    # followed in proved tubes (issue 21): a certified regular path; each certified point
    # is proved too
    fo = d["followed"]
    assert d["evidence"] == "proved" and fo["evidence"] == "proved" and not fo["failures"]
    assert fo["tubes"] >= fo["legs"] > 32 and fo["seconds"] > 0
    assert "certified regular path" in d["reason"]
    assert all(p["evidence"] == "proved" for p in d["path"])
    s1, s3 = d["solutions"]
    # two distinct solutions at one pose
    assert max(abs(a - b) for a, b in zip(s1["L0"], s3["L0"], strict=True)) > 1.0
    path = d["path"]
    assert len(path) > 30 and path[0]["node"] and path[-1]["node"]
    for p, s in ((path[0], s1), (path[-1], s3)):
        assert np.allclose(p["pose"][:3], [3.532, 7.1587, 1.0], atol=1e-12)
        assert np.allclose(p["L0"], s["L0"], rtol=1e-9)
        assert np.allclose(p["Fx"], s["Fx"], rtol=1e-9)
    _check_refined_path(robots.marionet_crane(), path, 1, 25.0)
    # the loop winds once round the cusp point
    c = d["region"]["cusps"]["found"]["cusp"]
    ang = np.array([math.atan2(p["pose"][1] - c[1], p["pose"][0] - c[0]) for p in path])
    turns = np.sum(np.angle(np.exp(1j * np.diff(ang)))) / (2 * math.pi)
    assert abs(abs(turns) - 1) < 1e-9


def test_fast_path_is_numerical_between_the_points():
    """``--fast``: the float walk only; the JSON says so (issue 21: "followed")."""
    code, d = _run_cli(CASE + ["--spacing", "0.002", "--radius", "3", "--fast", "--json",
                               "-q"])
    assert code == 0 and d["exists"] is True
    assert d["evidence"] == "numerical" and "numerical for the float walk" in d["reason"]
    assert d["followed"]["evidence"] == "numerical" and d["followed"]["tubes"] == 0


def test_closest_approach_recomputed(found):
    """The extremes reported are those of the points; the smallest conditioning is that of
    30-digit singular values of the scaled J_IK at its point."""
    _, d = found
    path, ex = d["path"], d["extremes"]
    assert ex["max_L0"] == max(max(p["L0"]) for p in path) <= 25.0
    assert ex["length_margin"] == pytest.approx(25.0 - ex["max_L0"])
    assert ex["min_Fx"] == min(min(p["Fx"]) for p in path) > 0
    p = path[ex["at"]["min_conditioning"]]
    s = ik_system(robots.marionet_crane(), p["pose"])
    u = _state(p)
    J = s.jacobian(u) / s.equation_scale[:, None] * s.unknown_scale(u)[None, :]
    sv = singular_values(np.array(J, dtype=object), dps=30)
    ratio = float(sv[-1] / sv[0])
    assert ex["min_conditioning"] == d["closest_approach"]
    assert abs(ratio - ex["min_conditioning"]) < 1e-6 * ratio
    assert ex["min_abs_det_J_IK"] == min(abs(q["det_J_IK"]) for q in path) > 0


def test_the_grid_alone_does_not_join_them():
    """Without the cusp loops the same grid does not reach solution 3 (the wedge is far
    thinner than the spacing): the answer is undecided, not a proof."""
    from sagedu.analyses._paths import ik_path

    ans = ik_path(robots.marionet_crane(), [3.532, 7.1587, 1], 1, 3, spacing=0.01, radius=1,
                  cusps=False)
    assert ans.exists is None and "not a proof" in ans.reason and "cusps" not in ans.region
    assert ans.evidence == "searched"


@pytest.mark.slow
def test_path_around_the_cusp_of_z2_without_limit():
    """The cusp of the plane z_g = 2 near (0.34079, 9.98293) (L0_3 about 39 m, beyond the
    25 m limit): without a limit the two outer sheets at (0.35274, 10.01044, 2), solutions
    1 and 2, are joined; the same checks."""
    code, d = _run_cli(["path", "marionet-crane", "--pose", "0.35274", "10.01044", "2",
                        "--from", "1", "--to", "2", "--no-limit", "--spacing", "0.02",
                        "--radius", "2", "--json", "-q"])
    assert code == 0 and d["exists"] is True and d["signs"] == [1, 1]
    _check_refined_path(robots.marionet_crane(), d["path"], 1, math.inf)


def test_fold_cusps_locates_the_cusp_and_its_wedge():
    """fold_cusps on a coarse trace (chord 1e-4 m) of the box around the cusp: one cusp, the
    same point as the fine trace of the README to 1e-7 m; the state there is a fold (scaled
    J_IK singular to float64 precision), and complete IK searches 3 mm from it confirm the
    wedge: along the axis 3 solutions (signs +, -, +), behind the point 1."""
    from sagedu.analyses._cross_sections import cross_section
    from sagedu.analyses._cusps import fold_cusps
    from sagedu.analyses._ik_search import ik_solutions
    from sagedu.analyses._paths import det_J_IK_sign, scaled_conditioning

    robot = robots.marionet_crane()
    sec = cross_section(robot, "z=1", (3.52, 3.545, 7.145, 7.17), reference=(3.532, 7.1587),
                        scan=1, h_max=0.2, chord_tol=1e-4, certify_count=0, classify_count=0)
    cusps = fold_cusps(sec)
    assert len(cusps) == 1
    c = cusps[0]
    assert math.dist(c["point"], (3.5334488, 7.1561346)) < 1e-6
    st = c["state"]
    s = ik_system(robot, st["pose"])
    assert scaled_conditioning(s, np.concatenate([st["L0"], st["Fx"], st["Fz"]])) < 1e-9
    p, e = np.array(c["point"]), np.array(c["axis"])
    inside = ik_solutions(robot, [*(p + 0.003 * e), 1.0])
    behind = ik_solutions(robot, [*(p - 0.003 * e), 1.0])
    assert sorted(det_J_IK_sign(x)[0] for x in inside) == [-1, 1, 1] and len(behind) == 1

"""The robot in 3D (sagedu.plots.plot_robot) and the IK explorer (sagedu.widgets).

Widget callbacks run without a front end: setting a slider's ``value`` fires its observers,
so every test here moves sliders exactly as a student would, and reads the readout.
"""

from __future__ import annotations

import functools
import math
import re

import matplotlib
import numpy as np
import pytest

import sagedu
import sagedu.model._geometry  # not loaded by `import sagedu` (a test run alone needs it)
from sagedu import InvalidInputError

matplotlib.use("Agg")  # the figures are drawn on matplotlib.figure.Figure: no display needed

PNG = b"\x89PNG\r\n\x1a\n"
POSE = (1.196, 11.83, 2.0)  # paper section III.A.2, R = I
#: Past the fold where MARIONET-CRANE's two IK branches meet (x_g = 1.19895...): no IK
#: solution near the two of the paper's pose.
PAST_FOLD = 1.25


@functools.cache
def marionet_solutions():
    """The two IK solutions at the paper's pose (a short search: they come first)."""
    rob = sagedu.model.robots.marionet_crane()
    sols = sagedu.ik_solutions(rob, sagedu.Pose(list(POSE)), patience=10)
    assert len(sols) == 2
    return rob, sols


def text(readout_html: str) -> str:
    """The readout without its HTML tags, whitespace collapsed."""
    return " ".join(re.sub(r"<[^>]+>", " ", readout_html).split())


@pytest.fixture
def ax3d():
    from matplotlib.figure import Figure

    return Figure().add_subplot(projection="3d")


@pytest.fixture
def explorer():
    rob, sols = marionet_solutions()
    return sagedu.widgets.kinematics_explorer(rob, POSE, solutions=sols)


# ------------------------------------------------------------------ robot geometry


def test_geometry_cables_end_at_the_attachments():
    rob, sols = marionet_solutions()
    for sol in sols:
        st = sol.state
        geo = sagedu.model._geometry.robot_geometry(rob, st, num=31)
        # B_i = C + R (b_i - c), R = I here, written without sagedu.model._kinematics
        B = np.array(POSE) + (rob.B - rob.center_of_mass)
        np.testing.assert_allclose(geo.attachments, B, atol=1e-12)
        np.testing.assert_array_equal(geo.anchors, rob.A)
        # a solution of eq. 2: every sagging cable ends at its attachment point
        assert geo.end_gap < 1e-9
        for i, pts in enumerate(geo.cables):
            assert pts.shape == (31, 3)
            np.testing.assert_allclose(pts[0], rob.A[i], atol=1e-12)
            # each cable lies in the vertical plane through A_i at angle alpha_i (eq. 3)
            h = pts[:, :2] - rob.A[i, :2]
            normal = np.array([-math.sin(st["alpha"][i]), math.cos(st["alpha"][i])])
            assert np.max(np.abs(h @ normal)) < 1e-9
            # ... on the side of B (x^r >= 0), and it sags: never above the chord's end A
            across = np.array([math.cos(st["alpha"][i]), math.sin(st["alpha"][i])])
            assert (h @ across >= -1e-12).all()
        # the platform polygon is closed and visits every attachment once
        assert geo.platform.shape == (rob.n + 1, 3)
        np.testing.assert_array_equal(geo.platform[0], geo.platform[-1])
        assert sorted(map(tuple, geo.platform[:-1])) == sorted(map(tuple, geo.attachments))


def test_geometry_of_a_state_that_is_no_solution_shows_the_gap():
    rob, sols = marionet_solutions()
    st = dict(sols[0].state)
    st["L0"] = st["L0"] * 1.01  # longer cables: their ends drop below the platform
    geo = sagedu.model._geometry.robot_geometry(rob, st)
    assert geo.end_gap > 0.05


# ------------------------------------------------------------------ plot_robot


def pieces(line) -> list[np.ndarray]:
    """The point arrays of a 3D line that draws several pieces separated by NaN rows."""
    pts = np.stack(line.get_data_3d(), axis=1)
    gaps = np.flatnonzero(np.isnan(pts[:, 0]))
    return [p[~np.isnan(p[:, 0])] for p in np.split(pts, gaps)]


def test_plot_robot_draws_every_part(ax3d):
    rob, sols = marionet_solutions()
    a = sagedu.presentation.plots.plot_robot(ax3d, rob, sols[0].state, label="solution 1")
    cables, chords = pieces(a.cables), pieces(a.chords)
    assert len(cables) == rob.n and len(chords) == rob.n
    assert a.chords.get_linestyle() == "--" and a.cables.get_linestyle() == "-"
    for i in range(rob.n):
        np.testing.assert_allclose(cables[i], a.geometry.cables[i])
        np.testing.assert_allclose(chords[i], [rob.A[i], a.geometry.attachments[i]])
    x, y, z = a.anchors.get_data_3d()
    np.testing.assert_array_equal(np.stack([x, y, z], axis=1), rob.A)
    # the view holds every drawn point
    pts = a.geometry.points()
    for lim, k in ((ax3d.get_xlim(), 0), (ax3d.get_ylim(), 1), (ax3d.get_zlim(), 2)):
        assert lim[0] <= pts[:, k].min() and pts[:, k].max() <= lim[1]
    labels = [ln.get_label() for ln in ax3d.get_lines()]
    assert "solution 1" in labels and "straight chords" in labels
    ax3d.figure.canvas.draw()  # renders


def test_plot_robot_without_chords_and_overlaid(ax3d):
    rob, sols = marionet_solutions()
    first = sagedu.presentation.plots.plot_robot(ax3d, rob, sols[0].state)
    second = sagedu.plots.plot_robot(ax3d, rob, sols[1].state, chords=False, anchors=False,
                                     color="C1")
    assert second.chords is None
    assert first.anchors.get_visible() and not second.anchors.get_visible()
    # hiding and showing the overlaid robot keeps its anchors hidden
    second.set_visible(False)
    assert not any(ln.get_visible() for ln in second.lines)
    second.set_visible(True)
    assert second.cables.get_visible()
    assert not second.anchors.get_visible()


def test_update_robot_moves_the_artists(ax3d):
    rob, sols = marionet_solutions()
    a = sagedu.presentation.plots.plot_robot(ax3d, rob, sols[0].state)
    a.set_visible(False)
    geo = sagedu.presentation.plots.update_robot(a, rob, sols[1].state)
    assert a.geometry is geo
    for drawn, pts in zip(pieces(a.cables), geo.cables, strict=True):
        np.testing.assert_allclose(drawn, pts)
    assert a.cables.get_visible()
    # solution 2's cable 6 is much longer than solution 1's: the drawings differ
    assert not np.allclose(a.geometry.cables[5][len(geo.cables[5]) // 2],
                           sagedu.model._geometry.robot_geometry(rob, sols[0].state).cables[5][
                               len(geo.cables[5]) // 2])


def test_update_robot_with_an_invalid_state_leaves_the_drawing(ax3d):
    rob, sols = marionet_solutions()
    a = sagedu.presentation.plots.plot_robot(ax3d, rob, sols[0].state)
    before = pieces(a.cables)
    bad = dict(sols[1].state)
    bad["Fx"] = -bad["Fx"]
    with pytest.raises(InvalidInputError):
        sagedu.presentation.plots.update_robot(a, rob, bad)
    for drawn, b in zip(pieces(a.cables), before, strict=True):
        np.testing.assert_array_equal(drawn, b)


# ------------------------------------------------------------------ the explorer


def test_explorer_starts_with_the_certified_solutions(explorer):
    out = text(explorer.readout.value)
    assert "x_g = 1.1960 m, y_g = 11.8300 m, z_g = 2.0000 m" in out
    assert out.count("certified") == 2
    assert bytes(explorer.image.value).startswith(PNG)
    assert [t.ok for t in explorer.tracked] == [True, True]
    assert len(explorer.artists) == 2


def test_moving_x_resolves_and_certifies_every_solution(explorer):
    before = explorer.readout.value
    L0_before = [t.state["L0"].copy() for t in explorer.tracked]
    image_before = explorer.image.value
    explorer.x.value = 1.197
    out = text(explorer.readout.value)
    assert explorer.readout.value != before
    assert "x_g = 1.1970 m" in out and out.count("certified") == 2
    assert explorer.image.value != image_before
    for t, L0 in zip(explorer.tracked, L0_before, strict=True):
        assert t.ok and t.certificate.certified
        assert t.system.q[0] == 1.197 and t.state["pose"][0] == 1.197
        # a solution of the IK at the new pose, checked on the residual itself
        F = t.system.residual(t.u)
        assert np.max(np.abs(F) / t.system.equation_scale) < 1e-9
        assert not np.allclose(t.state["L0"], L0)
        # ... the one the readout prints
        assert f"{t.state['L0'][2]:.4f}" in out
    # the drawing follows: the platform moved by 1 mm along x, the cables still reach it
    rob = explorer.robot
    for a in explorer.artists:
        assert a.geometry.end_gap < 1e-9
        np.testing.assert_allclose(a.geometry.attachments[:, 0],
                                   1.197 + rob.B[:, 0] - rob.center_of_mass[0], atol=1e-12)


def test_y_and_z_sliders_fire(explorer):
    explorer.y.value = 11.835
    assert "y_g = 11.8350 m" in text(explorer.readout.value)
    explorer.z.value = 2.005
    out = text(explorer.readout.value)
    assert "y_g = 11.8350 m, z_g = 2.0050 m" in out
    for t in explorer.tracked:
        assert t.ok
        np.testing.assert_allclose(t.state["pose"][:3], [1.196, 11.835, 2.005])


def test_past_the_fold_newton_fails_and_nothing_is_drawn(explorer):
    explorer.x.value = PAST_FOLD
    out = text(explorer.readout.value)
    assert "certified" not in out
    assert out.count("not drawn: no solution found near the last one: Newton failed") == 2
    for t, a, note in zip(explorer.tracked, explorer.artists, explorer.lost_notes, strict=True):
        assert not t.ok and t.certificate is None
        assert not any(ln.get_visible() for ln in a.lines)
        assert note.get_visible() and "lost" in note.get_text()
    assert bytes(explorer.image.value).startswith(PNG)
    # back where the solutions exist: found again from the last good ones
    explorer.x.value = 1.1965
    out = text(explorer.readout.value)
    assert out.count("certified") == 2
    assert all(t.ok for t in explorer.tracked)
    assert all(a.cables.get_visible() for a in explorer.artists)
    assert not any(note.get_visible() for note in explorer.lost_notes)


def test_just_past_the_fold_both_solutions_are_lost(explorer):
    # the fold is at x_g = 1.19895...: 1 mm further, neither solution exists
    explorer.x.value = 1.1985
    assert all(t.ok for t in explorer.tracked)
    explorer.x.value = 1.2
    assert not any(t.ok for t in explorer.tracked)
    assert "Newton failed" in text(explorer.readout.value)


def test_a_long_move_is_made_in_halved_steps(explorer):
    # 6 mm in one go is too far for one Newton run from solution 1 (sagedu.newton fails),
    # the halved steps get there; the branch of solution 1 ends at a fold near 1.1856
    t1 = explorer.tracked[0]
    direct = sagedu.newton(t1.system.with_values(x=1.19), t1.u,
                           max_iter=sagedu.presentation.widgets.NEWTON_ITERATIONS)
    assert not direct.converged
    explorer.x.value = 1.19
    assert t1.ok and t1.certificate.certified
    assert t1.state["L0"][2] > 25.0  # cable 3 past the robot's limit: flagged, still drawn
    assert "longer than max_length" in text(explorer.readout.value)
    explorer.x.value = 1.18
    assert not t1.ok and explorer.tracked[1].ok


def test_a_lost_solution_keeps_its_last_good_warm_start(explorer):
    t1 = explorer.tracked[0]
    explorer.x.value = 1.1962
    good = t1.u.copy()
    explorer.x.value = PAST_FOLD
    assert not t1.ok
    np.testing.assert_array_equal(t1.u, good)
    assert t1.pose[0] == 1.1962


def test_back_to_start_restores_the_search(explorer):
    first = explorer.readout.value
    explorer.x.value = PAST_FOLD
    explorer.reset.click()
    assert explorer.x.value == POSE[0]
    assert explorer.readout.value == first
    assert all(t.ok for t in explorer.tracked)


def test_a_solution_reaching_another_ones_root_is_not_drawn_twice():
    rob, sols = marionet_solutions()
    e = sagedu.widgets.kinematics_explorer(rob, POSE, solutions=[sols[0], sols[0]])
    e.x.value = 1.1965
    assert e.tracked[0].ok and not e.tracked[1].ok
    assert "same root as solution 1" in text(e.readout.value)
    assert not e.artists[1].cables.get_visible()


def test_slider_callbacks_run_no_search_and_no_sympy(explorer, monkeypatch):
    import sympy

    def forbidden(*args, **kwargs):
        raise AssertionError("the slider callback must not search nor use SymPy")

    monkeypatch.setattr(sagedu.analyses._ik_search, "ik_solutions", forbidden)
    monkeypatch.setattr(sagedu.model._codegen, "generate_source", forbidden)
    for name in ("diff", "cse", "lambdify", "simplify"):
        monkeypatch.setattr(sympy, name, forbidden)
    explorer.x.value = 1.1967
    explorer.x.value = PAST_FOLD
    explorer.x.value = 1.196
    assert all(t.ok for t in explorer.tracked)


def test_readout_flags_a_cable_longer_than_max_length(explorer):
    # moving y lengthens solution 1's cable 3 past the robot's 25 m
    explorer.y.value = 11.84
    out = text(explorer.readout.value)
    assert explorer.tracked[0].state["L0"].max() > 25.0
    assert "longer than max_length = 25 m" in out


def test_explorer_defaults_and_checks():
    rob, sols = marionet_solutions()
    # the search runs when no solutions are given (a short one here)
    e = sagedu.widgets.kinematics_explorer(search={"patience": 5})
    assert len(e.tracked) == 2 and e.x.value == POSE[0] and e.z.value == POSE[2]
    with pytest.raises(InvalidInputError, match="pose"):
        sagedu.widgets.kinematics_explorer(sagedu.model.robots.symmetric_six())
    with pytest.raises(InvalidInputError, match="coordinates"):
        sagedu.widgets.kinematics_explorer(rob, (1.0, 2.0), solutions=sols)
    with pytest.raises(InvalidInputError, match="not IK solutions at the pose"):
        sagedu.widgets.kinematics_explorer(rob, (1.2, 11.83, 2.0), solutions=sols)
    e6 = sagedu.widgets.kinematics_explorer(rob, sagedu.Pose(list(POSE)), solutions=sols,
                                            span=(0.1, 0.2, 0.3))
    assert (e6.x.min, e6.y.max) == (pytest.approx(1.096), pytest.approx(12.03))

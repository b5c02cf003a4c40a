"""Figures (sagedu.plots), the cable explorer widget (sagedu.widgets) and notebook helpers.

Widget callbacks run without a front end: setting a slider's ``value`` fires its observers.
"""

from __future__ import annotations

import math
import subprocess
import sys

import matplotlib
import numpy as np
import pytest

import sagedu
from sagedu import ConvergenceError
from sagedu.model.robots import CABLE_EA, CABLE_MU
from sagedu.presentation._nbutil import ci_mode, naive_irvine, sweep_points

# the widgets draw on matplotlib.figure.Figure (no pyplot), so any backend would do; Agg
# makes sure that nothing here ever needs a display
matplotlib.use("Agg")

PNG = b"\x89PNG\r\n\x1a\n"
EA, MU = CABLE_EA, CABLE_MU


@pytest.fixture
def ax():
    from matplotlib.figure import Figure

    return Figure().add_subplot()


# ------------------------------------------------------------------ lazy imports


def test_import_sagedu_imports_neither_matplotlib_nor_ipywidgets():
    code = ("import sys, sagedu, sagedu.presentation.plots, sagedu.cli._cli; "
            "print('matplotlib' in sys.modules, 'ipywidgets' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.split() == ["False", "False"]


def test_plots_and_widgets_are_attributes_of_the_package():
    assert sagedu.presentation.plots.plot_cable is not None
    assert sagedu.widgets.cable_explorer is not None
    with pytest.raises(AttributeError):
        sagedu.no_such_module  # noqa: B018


# ------------------------------------------------------------------ cable models


def test_cable_models_endpoint_and_straight_lengths():
    m = sagedu.model._cable_models.cable_models(10.0, -2.0, 10.0, EA, MU)
    x, z = sagedu.irvine(10.0, -2.0, 10.0, EA, MU)
    assert (m.x, m.z) == (float(x), float(z))
    assert m.L0_ideal == pytest.approx(math.hypot(x, z))
    # rho = L0 + tau / k with k = EA / L0
    k = EA / m.L0_elastic
    assert m.L0_elastic + m.tension_B / k == pytest.approx(m.chord, rel=1e-14)
    assert m.tension_B == pytest.approx(math.hypot(10.0, -2.0))
    # the anchor carries the cable's weight too
    assert m.tension_A > m.tension_B
    assert m.tension_A - m.tension_B <= MU * 9.81 * 10.0 + 1e-12
    # a sagging cable is longer than its chord
    assert m.chord < m.L0


def test_massless_limit_is_the_straight_elastic_cable():
    # as mu -> 0 the Irvine endpoint lies along (Fx, Fz) at distance L0 (1 + tau / EA)
    Fx, Fz, L0 = 300.0, -400.0, 10.0
    m = sagedu.model._cable_models.cable_models(Fx, Fz, L0, EA, 1e-9)
    assert m.chord == pytest.approx(L0 * (1 + 500.0 / EA), rel=1e-9)
    assert m.L0_elastic == pytest.approx(L0, rel=1e-9)
    assert math.atan2(m.z, m.x) == pytest.approx(math.atan2(Fz, Fx), abs=1e-9)


# ------------------------------------------------------------------ plot_cable


def test_plot_cable_draws_shape_chord_and_pulls(ax):
    a = sagedu.presentation.plots.plot_cable(ax, 10.0, -2.0, 10.0, EA, MU)
    m = a.models
    xs, zs = a.sagging.get_data()
    np.testing.assert_allclose(xs[-1], m.x)
    np.testing.assert_allclose(zs[-1], m.z)
    assert len(xs) == 101 and (xs[0], zs[0]) == (0.0, 0.0)
    np.testing.assert_allclose(np.array(a.chord.get_data()).T, [[0, 0], [m.x, m.z]])
    # the pulls follow cable_ends: on the anchor (Fx, Fz - w L0), on the platform -(Fx, Fz)
    U, V = a.pulls.U, a.pulls.V
    ends = sagedu.cable_ends(10.0, -2.0, 10.0, MU)
    scale = U[1] / ends.force_on_platform_B[0]
    np.testing.assert_allclose([U[0], V[0]], scale * np.array(ends.force_on_anchor_A))
    np.testing.assert_allclose([U[1], V[1]], scale * np.array(ends.force_on_platform_B))
    np.testing.assert_allclose(a.pulls.get_offsets(), [[0, 0], [m.x, m.z]])
    # the straight cable pulls along BA with the tension at B
    su, sv = a.straight_pull.U[0], a.straight_pull.V[0]
    assert math.hypot(su, sv) == pytest.approx(scale * m.tension_B)
    assert su * m.z - sv * m.x == pytest.approx(0.0, abs=1e-12)
    assert su < 0
    assert "sagging 10 m" in a.label.get_text()


def test_update_cable_moves_the_artists(ax):
    a = sagedu.presentation.plots.plot_cable(ax, 10.0, -2.0, 10.0, EA, MU, force_scale=0.01)
    m = sagedu.presentation.plots.update_cable(a, 3.0, -3.0, 12.0, EA, MU)
    assert a.models is m and m.L0 == 12.0
    xs, zs = a.sagging.get_data()
    assert (xs[-1], zs[-1]) == pytest.approx((m.x, m.z), rel=1e-14)
    assert a.pulls.U[1] == pytest.approx(-0.03)  # fixed scale: 0.01 m/N times -Fx
    lo, hi = ax.get_ylim()
    assert lo < m.z - m.tension_A * 0.01 * 0.5 < hi


def test_update_cable_invalid_data_leaves_the_figure(ax):
    a = sagedu.presentation.plots.plot_cable(ax, 10.0, -2.0, 10.0, EA, MU)
    before = a.sagging.get_data()[0].copy()
    with pytest.raises(sagedu.InvalidInputError):
        sagedu.presentation.plots.update_cable(a, -1.0, -2.0, 10.0, EA, MU)
    np.testing.assert_array_equal(a.sagging.get_data()[0], before)


def test_vertical_cable_plots(ax):
    a = sagedu.presentation.plots.plot_cable(ax, 0.0, -50.0, 5.0, EA, MU)
    assert a.models.x == 0.0 and a.models.z < 0


def test_tension_vs_length_elastic_slack_sagging_not(ax):
    x, z = 8.0, -5.0
    rho = math.hypot(x, z)
    L0 = rho * np.array([0.999, 1.0, 1.05, 1.2])
    sag, el = sagedu.model._cable_models.tension_vs_length(x, z, L0, EA, MU)
    assert el[0] > 0 and (el[1:] == 0).all()
    assert (sag > 0).all()
    assert sag[0] == pytest.approx(el[0], rel=0.05)  # taut: the models agree
    lines = sagedu.presentation.plots.plot_tension_vs_length(ax, x, z, EA, MU, num=5)
    assert len(lines["sagging"].get_xdata()) == 5


# ------------------------------------------------------------------ cable explorer


@pytest.fixture
def explorer():
    return sagedu.presentation.widgets.cable_explorer(L0=10.0, Fx=10.0, Fz=-2.0)


def test_explorer_initial_state(explorer):
    e = explorer
    assert bytes(e.image.value).startswith(PNG)
    assert e.error is None
    x, z = sagedu.irvine(10.0, -2.0, 10.0, EA, MU)
    assert (e.x.value, e.z.value) == pytest.approx((float(x), float(z)))
    assert e.x.disabled and e.z.disabled and not e.Fx.disabled
    for text in ("x = ", "z = ", "tension at A", "tension at B", "13.9664", "10.198"):
        assert text in e.readout.value


def test_setting_a_force_slider_redraws(explorer):
    e = explorer
    png = bytes(e.image.value)
    e.Fx.value = 40.0
    assert e.models.Fx == 40.0
    x, z = sagedu.irvine(40.0, -2.0, 10.0, EA, MU)
    assert (e.models.x, e.models.z) == (float(x), float(z))
    assert e.x.value == pytest.approx(float(x))  # the endpoint sliders follow
    assert bytes(e.image.value) != png
    assert f"{float(x):.6g}" in e.readout.value


def test_setting_L0_redraws(explorer):
    explorer.L0.value = 20.0
    assert explorer.models.L0 == 20.0
    assert explorer.artists.sagging.get_data()[0][-1] == pytest.approx(explorer.models.x, rel=1e-14)


def test_a_first_small_move_keeps_the_view(explorer):
    # the first view has the margin of a moved one: one keyboard step of L0 (0.05 m) does
    # not zoom out (it did: the first frame was fitted tight to the cable)
    ax = explorer.artists.ax
    view = (*ax.get_xlim(), *ax.get_ylim())
    explorer.L0.value = 10.05
    assert (*ax.get_xlim(), *ax.get_ylim()) == view
    x = explorer.artists.sagging.get_data()[0]
    assert view[0] < min(x) and max(x) < view[1]


def test_endpoint_mode_calls_cable_forces(explorer):
    e = explorer
    e.mode.value = "endpoint"
    assert e.Fx.disabled and e.Fz.disabled and not e.x.disabled
    # switching keeps the cable: the endpoint sliders hold its endpoint
    assert e.models.Fx == pytest.approx(10.0, rel=1e-9)
    e.x.value = 5.0
    e.z.value = -6.0
    m = e.models
    assert (m.x, m.z) == pytest.approx((5.0, -6.0), abs=1e-12)
    Fx, Fz = sagedu.cable_forces(5.0, -6.0, 10.0, EA, MU)
    assert (e.Fx.value, e.Fz.value) == pytest.approx((float(Fx), float(Fz)))
    assert e.error is None


def test_follow_widens_a_slider_range(explorer):
    e = explorer
    e.mode.value = "endpoint"
    e.L0.value = 0.5
    e.x.value = 30.0  # a 0.5 m cable stretched to 30 m: a huge force
    assert e.error is None
    assert e.Fx.max >= e.models.Fx > 1e6
    assert e.Fx.value == pytest.approx(e.models.Fx)


def test_endpoint_failure_shows_a_message(explorer, monkeypatch):
    e = explorer
    e.mode.value = "endpoint"
    good = bytes(e.image.value), e.models

    def fail(*args, **kwargs):
        raise ConvergenceError("Newton did not reach the tolerance")

    monkeypatch.setattr(sagedu.presentation.widgets._cable, "cable_forces", fail)
    e.x.value = 4.0
    assert "Newton did not reach the tolerance" in e.error
    assert "Cannot draw this cable" in e.readout.value
    assert "cable_forces" in e.readout.value
    assert (bytes(e.image.value), e.models) == good  # the last good figure stays
    monkeypatch.undo()
    e.x.value = 4.5
    assert e.error is None and e.models.x == pytest.approx(4.5)
    assert "Cannot draw" not in e.readout.value


def test_toggling_back_to_forces(explorer):
    e = explorer
    e.mode.value = "endpoint"
    e.x.value = 6.0
    e.mode.value = "forces"
    assert not e.Fx.disabled and e.x.disabled
    assert e.models.x == pytest.approx(6.0, rel=1e-9)


# ------------------------------------------------------------------ notebook helpers


@pytest.mark.parametrize(
    "env, short",
    [
        ({}, False),
        ({"CI": "true"}, True),
        ({"CI": "1"}, True),
        ({"CI": "false"}, False),
        ({"SAGEDU_CI": "1"}, True),
        ({"SAGEDU_CI": "yes"}, True),
        ({"SAGEDU_CI": "0", "CI": "true"}, False),
        ({"SAGEDU_CI": "false"}, False),
    ],
)
def test_ci_mode(monkeypatch, env, short):
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.delenv("SAGEDU_CI", raising=False)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    assert ci_mode() is short
    assert sagedu.ci_mode() is short
    assert sweep_points(400, 20) == (20 if short else 400)


def test_naive_irvine_is_eq2_as_printed():
    Fx, Fz, L0 = 30.0, -20.0, 10.0
    w = MU * 9.81
    x = Fx * L0 / EA + Fx / w * (math.asinh(Fz / Fx) - math.asinh((Fz - w * L0) / Fx))
    z = (Fz * L0 / EA - w * L0**2 / (2 * EA)
         + (math.hypot(Fx, Fz) - math.hypot(Fx, Fz - w * L0)) / w)
    nx, nz = naive_irvine(Fx, Fz, L0, EA, MU)
    assert (nx, nz) == pytest.approx((x, z), rel=1e-13)
    # a well-conditioned cable: the naive and sagedu's formulas agree
    assert (nx, nz) == pytest.approx(tuple(float(v) for v in sagedu.irvine(Fx, Fz, L0, EA, MU)),
                                     rel=1e-12)
    with pytest.raises(ValueError):
        naive_irvine(0.0, Fz, L0, EA, MU)


def test_cancellation_study_orders():
    s = sagedu.presentation._nbutil.cancellation_study(n=40)
    assert s.order(s.naive_x) >= -12 > s.order(s.sagedu_x)
    assert s.order(s.sagedu_x) <= -15 and s.order(s.sagedu_z) <= -15
    assert s.order(np.zeros(3)) == -17


def test_workspace_explorer_refuses_a_section_without_length_limit():
    """The explorer's slider is a length limit: a section traced without one (``max_length``
    None) is refused at once, before anything is traced (it was a TypeError from float(None))."""
    from types import SimpleNamespace

    from sagedu.errors import InvalidInputError
    from sagedu.presentation.widgets._workspace import workspace_explorer
    from sagedu.systems import Plane

    unlimited = SimpleNamespace(plane=Plane.parse("z=2"), max_length=None)
    with pytest.raises(InvalidInputError, match="no length limit"):
        workspace_explorer(section=unlimited, dpi=20)

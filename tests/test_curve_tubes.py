"""A traced cross-section curve in proved pseudo-arclength tubes (issue 21, item 3:
``trace_curve``'s curves certified by default), checked independently.

The case: the length-limit curve ``L0_3 = 25`` of MARIONET-CRANE in the plane ``z_g = 2``
(paper Fig. 4 right, the blue curve), through the point where it crosses ``y_g = 11.83`` from
solution 1 at the pose of section III.A.2, traced in a small box. Checked:

* the tubes cover the traced arclength from the certified first point;
* at points sampled inside six tubes spread along the chain, the true point of the curve on
  the tube's hyperplane (a 40-digit Newton solve of ``F(w) = 0, a . (w - w_ref) = sigma``,
  independent of the tubes) lies in the tube (``ArcTube.contains``, 50 digits), and its
  ``L0_3`` is 25;
* a tube moved off the curve by three of its widths does not contain it (a tampered tube
  fails);
* a fold curve is not put in tubes (its system has first derivatives among its equations):
  its ``followed`` says numerical, with the reason.
"""

from __future__ import annotations

import dataclasses

import mpmath
import numpy as np
import pytest

from sagedu.analyses._cross_sections import length_curve_at
from sagedu.analyses._ik_search import ik_solutions
from sagedu.continuation._curve_tubes import curve_boxes, curve_tubes
from sagedu.continuation._curves import trace_curve
from sagedu.model import robots
from sagedu.numbers._backend import MPMATH
from sagedu.paper import MARIONET_POSE
from sagedu.systems import Plane

BOX = (1.16, 1.2, 11.8, 11.86)


@pytest.fixture(scope="module")
def traced():
    robot = robots.marionet_crane()
    s = max(ik_solutions(robot, MARIONET_POSE), key=lambda s: s.L0[2])
    lc, w = length_curve_at(robot, Plane.parse("z=2"), s.system.state(s.u), 2, 25.0, 1)
    W, _, stopped = trace_curve(lc, w, BOX)
    assert stopped == ("left the box", "left the box")
    return lc, W, curve_tubes(lc, W)


def _point_40(cs, tube, sigma):
    """The curve's point on the tube's hyperplane at ``sigma``, by Newton at 40 digits."""
    with mpmath.workdps(40):
        a = [mpmath.mpf(float(v)) for v in tube.direction]
        o = [mpmath.mpf(float(v)) for v in tube.origin]
        w = [mpmath.mpf(float(v)) for v in tube.center_at(sigma)]
        sig = mpmath.mpf(sigma)
        for _ in range(5):
            F = list(cs.residual(np.array(w, dtype=object), MPMATH))
            F.append(mpmath.fsum(ai * (wi - oi) for ai, wi, oi in zip(a, w, o, strict=True))
                     - sig)
            J = mpmath.matrix([[MPMATH.number(x) for x in row]
                               for row in cs.jacobian(np.array(w, dtype=object), MPMATH)]
                              + [a])
            d = mpmath.lu_solve(J, mpmath.matrix(F))
            w = [wi - di for wi, di in zip(w, d, strict=True)]
        assert max(abs(x) for x in F) < mpmath.mpf(10) ** -20
        return w


def test_length_curve_in_proved_tubes(traced):
    lc, W, ct = traced
    assert ct.evidence == "proved" and ct.reached >= ct.length > 0
    d = ct.to_dict()
    assert {"evidence", "tubes", "seconds"} <= set(d) and d["tubes"] == len(ct.tubes) >= 5
    # the traced points lie in the tubes (float points, within float64 accuracy)
    assert ct.inside >= 0.9 * ct.points
    k3 = lc.aug.index("L0_3")
    picks = sorted(set(np.linspace(0, len(ct.tubes) - 1, 6).round().astype(int).tolist()))
    for tube in (ct.tubes[i] for i in picks):
        for f in (0.1, 0.9):
            sigma = tube.sigma_lo + f * (tube.sigma_hi - tube.sigma_lo)
            w = _point_40(lc, tube, sigma)
            assert tube.contains(w)
            assert abs(w[k3] - 25) < mpmath.mpf(10) ** -30


def test_tampered_curve_tube_fails(traced):
    lc, _, ct = traced
    tube = ct.tubes[len(ct.tubes) // 2]
    sigma = 0.5 * (tube.sigma_lo + tube.sigma_hi)
    w = _point_40(lc, tube, sigma)
    assert tube.contains(w)
    # shift the box's centre by three of its widths in the component where it is widest
    j = int(np.argmax(tube.radii))
    moved = tube.center.copy()
    moved[j] += 3 * tube.radii[j] * tube.scale[j]
    assert not dataclasses.replace(tube, center=moved).contains(w)


def test_fold_curve_not_in_tubes():
    from sagedu.analyses._cross_sections import fold_curve_at
    from sagedu.continuation._curves import Curve

    robot = robots.marionet_crane()
    # a point of the sing curve near the pose of section III.A.2 (doctest of trace_curve)
    from sagedu.continuation import follow_arclength

    s = ik_solutions(robot, MARIONET_POSE)[0]
    b = follow_arclength(s.system, s.u, "x", h=0.005, h_max=0.02, max_folds=1,
                         bounds=(1.1, 1.3))
    fc, w0 = fold_curve_at(robot, Plane.parse("z=2"), b.state(b.folds[0].index))
    assert curve_boxes(fc) is None
    c = Curve("sing", None, fc, None, np.array([w0, w0]), np.zeros(2), {}, np.zeros((2, 6)))
    fo = c.follow_in_tubes()
    assert fo["evidence"] == "numerical" and fo["tubes"] == 0 and "first derivatives" in \
        fo["reason"]
    assert c.evidence == "numerical"

"""The one sign-change bracket (issue 18): every strict sign change and every exact zero of a
sampled function is found, nothing else; the secant point of a bracket lies in it, and is the
sample itself at an exact zero. And the one pseudo-arclength corrector on a curve whose points
are known in closed form.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sagedu.continuation import (
    bordered_tangent,
    bracket_fraction,
    bracket_point,
    correct,
    null_vector,
    sign_brackets,
)

#: samples: ordinary values, tiny ones (whose product underflows) and huge ones
VALUES = st.one_of(st.floats(-1e3, 1e3, allow_nan=False),
                   st.sampled_from([1e-200, -1e-200, 1e200, -1e200, 5e-324, -5e-324]))


@st.composite
def with_planted_zeros(draw):
    g = draw(st.lists(VALUES, min_size=0, max_size=40))
    if g:
        for k in draw(st.lists(st.integers(0, len(g) - 1), max_size=6)):
            g[k] = draw(st.sampled_from([0.0, -0.0]))
    return np.array(g, dtype=float)


@settings(max_examples=400, deadline=None)
@given(with_planted_zeros())
def test_every_sign_change_and_every_zero_is_found(g):
    found = sign_brackets(g).tolist()
    zeros = [k for k in range(len(g)) if g[k] == 0]
    changes = [k for k in range(1, len(g)) if (g[k - 1] > 0 > g[k]) or (g[k - 1] < 0 < g[k])]
    assert found == sorted(set(zeros) | set(changes))
    # between two nonzero samples of opposite signs (whatever lies between) a bracket is found
    nz = [k for k in range(len(g)) if g[k] != 0]
    for i, j in zip(nz[:-1], nz[1:], strict=True):
        if np.sign(g[i]) != np.sign(g[j]):
            assert any(i < k <= j for k in found)
    for k in found:
        if g[k] == 0:
            assert bracket_fraction(g, k) == 1.0
            P = np.arange(2.0 * len(g)).reshape(-1, 2)
            assert np.array_equal(bracket_point(g, P, k), P[k])
        else:
            f = bracket_fraction(g, k)
            assert 0.0 <= f <= 1.0


def test_the_product_rule_missed_an_exact_zero():
    g = np.array([1.0, 0.0, -1.0])
    assert not np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0].size  # the old rule
    assert sign_brackets(g).tolist() == [1]
    assert sign_brackets([3.0, -1.0]).tolist() == [1]
    assert bracket_point([3.0, -1.0], np.array([[0.0], [4.0]]), 1).tolist() == [3.0]


def test_corrector_on_the_unit_circle():
    """Predictor-corrector steps along x^2 + y^2 = 1 stay on it, each corrected point
    orthogonal to the tangent from its prediction, with either Jacobian mode."""
    def F(z):
        return np.array([z @ z - 1.0])

    def J(z):
        return 2.0 * z[None, :]

    z = np.array([1.0, 0.0])
    t = bordered_tangent(J(z), np.array([0.0, 1.0]))
    for _ in range(20):
        zp = z + 0.2 * t
        a = correct(F, zp, t, jacobian=J)
        b = correct(F, zp, t, matrix=np.vstack([J(z), t]), max_iter=30)
        for c in (a, b):
            assert c.converged
            assert abs(c.z @ c.z - 1.0) < 1e-12
            assert abs(t @ (c.z - zp)) < 1e-12
        np.testing.assert_allclose(a.z, b.z, atol=1e-12)
        t = bordered_tangent(J(a.z), t)
        z = a.z
    # each corrected point is 0.2 along the previous tangent: 20 steps of asin(0.2) rad
    assert abs(np.arctan2(z[1], z[0]) % (2 * np.pi) - 20 * np.arcsin(0.2)) < 1e-9
    assert abs(abs(null_vector(J(z)) @ t) - 1.0) < 1e-12
    # a refused correction: no point of the circle on the line through (5, 0) orthogonal to t
    assert not correct(F, np.array([5.0, 0.0]), np.array([1.0, 0.0]), jacobian=J).converged

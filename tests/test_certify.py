"""Kantorovich and Krawczyk certificates (``sagedu.certify``): soundness on random cases,
agreement of the two tests, the certificate's own arithmetic, ``certified_solution``, an FK
case, and uniqueness next to a fold.

Soundness is the property that matters: a certificate that says "a root lies within r of
this point" must never be wrong. The tests take true roots (random 6-cable robots, the root
recomputed at 50 digits and its residual checked), move away from them by a known relative
distance (1e-14 ... 1e-2, log-uniform, random directions) and check every certified ball
against the 50-digit root, componentwise and in exact (60-digit) arithmetic. A refusal is
always allowed by the theorem, but a certificate that refuses everything is useless: the
tests also require acceptance close to the root and refusal far from it.

Slack in the containment checks: only the error of the 50-digit reference root,
``1e-45 * max(|root_k|, scale_k)``; the radii are used as returned (they are outward rounded).
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from _helpers_solvers import (
    marionet_arclength,
    marionet_fold,
    marionet_solution,
    mp_newton,
    random_direction,
    random_roots,
    scaled_distance_mp,
    scaled_residual,
)

import sagedu
from sagedu import InvalidInputError

ROOT_SLACK = mpmath.mpf(10) ** -45


def _reference_root(system, u):
    """The root near the float solution ``u`` at 50 digits (``polish``), checked: scaled
    residual below 1e-45 at 60 digits."""
    res = sagedu.polish(system, u, 50)
    assert res.converged, res.message
    with mpmath.workdps(60):
        assert scaled_residual(system, res.u) < ROOT_SLACK
    return res.u


def _roots_with_references(seed, count):
    return [(s, u, _reference_root(s, u)) for s, u in random_roots(seed, count)]


@pytest.fixture(scope="module")
def fast_roots():
    """8 random robots and poses with a true IK root each (a fraction of a second each)."""
    return _roots_with_references(2019, 8)


def _excess(root, center, radius, scale) -> float:
    """``max_k (|root_k - center_k| - slack_k) / (radius scale_k)``: <= 1 iff the box of
    (scaled) radius ``radius`` around ``center`` contains ``root`` (60-digit arithmetic)."""
    with mpmath.workdps(60):
        worst = mpmath.mpf(0)
        for r, c, s in zip(root, center, scale, strict=True):
            r, c, s = mpmath.mpf(r), mpmath.mpf(float(c)), mpmath.mpf(float(s))
            d = abs(r - c) - ROOT_SLACK * max(abs(r), s)
            bound = mpmath.mpf(float(radius)) * s
            if d > 0:
                worst = max(worst, d / bound if bound > 0 else mpmath.inf)
        return float(worst)


def _check_certificate_arithmetic(c):
    """The documented relations between the bounds of a certified Certificate."""
    assert c.certified
    for v in (c.beta, c.eta, c.gamma, c.h):
        assert math.isfinite(v) and v >= 0
    prod = c.beta * c.gamma * c.eta
    # h is the outward-rounded ball product of the three (float) bounds
    assert prod * (1 - 1e-14) <= c.h <= prod * (1 + 1e-12) + 1e-300, (c.h, prod)
    assert c.h <= 0.5
    t_star = 2 * c.eta / (1 + math.sqrt(1 - 2 * c.h))
    assert c.existence_radius == pytest.approx(t_star, rel=1e-12, abs=1e-300)
    assert c.existence_radius >= c.eta
    assert c.existence_radius <= 2 * c.eta * (1 + 1e-12)
    assert c.uniqueness_radius >= c.existence_radius
    assert c.domain_radius >= c.uniqueness_radius
    assert c.domain_radius >= c.existence_radius


def _soundness(cases, starts_per_root, far_per_root, seed):
    """Run the soundness checks; returns counters for the acceptance/refusal assertions."""
    rng = np.random.default_rng(seed)
    stats = {"cases": 0, "kant": 0, "kraw": 0, "near": 0, "near_kant": 0, "near_kraw": 0,
             "far": 0, "far_kant": 0, "far_kraw": 0}
    worst_k = worst_u = worst_w = 0.0
    for system, u, root in cases:
        scale = system.unknown_scale(u)
        rels = list(10.0 ** rng.uniform(-14, -2, starts_per_root)) + [1e-2] * far_per_root
        for j, rel in enumerate(rels):
            start = u + rel * scale * random_direction(rng, len(u))
            c = sagedu.certify(system, start)
            w = sagedu.krawczyk(system, start)
            far = j >= starts_per_root
            near = rel <= 1e-8
            stats["cases"] += not far
            stats["far"] += far
            stats["near"] += near
            if c.certified:
                _check_certificate_arithmetic(c)
                ek = _excess(root, start, c.existence_radius, c.scale)
                eu = _excess(root, start, c.uniqueness_radius, c.scale)
                assert ek <= 1.0, f"certified ball misses the root: rel {rel:.3g}, {ek}"
                assert eu <= 1.0
                worst_k, worst_u = max(worst_k, ek), max(worst_u, eu)
                stats["kant"] += not far
                stats["far_kant"] += far
                stats["near_kant"] += near
            else:
                assert c.uniqueness_radius == 0.0 and c.reason
            if w.certified:
                ew = _excess(root, start, w.radius, w.scale)
                assert ew <= 1.0, f"Krawczyk box misses the root: rel {rel:.3g}, {ew}"
                assert w.radius > 0 and w.contraction < 1
                worst_w = max(worst_w, ew)
                stats["kraw"] += not far
                stats["far_kraw"] += far
                stats["near_kraw"] += near
                if c.certified:
                    # same centre: both contain the same (50-digit) root, checked above
                    pass
    stats["worst"] = (worst_k, worst_u, worst_w)
    return stats


def _assert_rates(stats):
    # far starts (1e-2 relative) must be refused: a certificate there would be suspicious
    assert stats["far"] > 0
    assert stats["far_kant"] <= 0.1 * stats["far"], stats
    assert stats["far_kraw"] <= 0.1 * stats["far"], stats
    # close starts (<= 1e-8) must be accepted: the tests are not vacuous
    assert stats["near"] > 0
    assert stats["near_kant"] >= 0.95 * stats["near"], stats
    assert stats["near_kraw"] >= 0.95 * stats["near"], stats


def test_soundness_fast(fast_roots):
    """208 random starts (8 robots x 26) plus 40 far starts: NO certified Kantorovich ball
    or Krawczyk box misses the 50-digit root; far starts (1e-2) are refused (>= 90 %); close
    starts (<= 1e-8) are certified (>= 95 %). The certified radii are also tight: the
    distance to the root reaches at least half of them somewhere (a certificate that
    inflated its radii by 1e6 would be sound but would say little)."""
    stats = _soundness(fast_roots, 26, 5, seed=1)
    assert stats["cases"] >= 200
    _assert_rates(stats)
    assert stats["worst"][0] > 0.5 and stats["worst"][2] > 0.3, stats["worst"]


@pytest.mark.slow
def test_soundness_slow():
    """2000 random starts (40 robots x 50) plus 200 far ones; as the fast test."""
    cases = _roots_with_references(777, 40)
    stats = _soundness(cases, 50, 5, seed=2)
    assert stats["cases"] >= 2000
    _assert_rates(stats)


# ----------------------------------------------------------------------------- agreement


def test_kantorovich_and_krawczyk_agree(fast_roots):
    """At two different starts ``a`` and ``b`` near one root (1e-14 ... 1e-3), whenever the
    Kantorovich test certifies at ``a`` and Krawczyk at ``b``: the 50-digit root is in both
    enclosures and the Kantorovich ball intersects the Krawczyk box (componentwise
    intervals overlap); their centres differ, so this is not automatic."""
    rng = np.random.default_rng(5)
    both = 0
    for system, u, root in fast_roots:
        scale = system.unknown_scale(u)
        for _ in range(12):
            ra, rb = 10.0 ** rng.uniform(-14, -3, 2)
            a = u + ra * scale * random_direction(rng, len(u))
            b = u + rb * scale * random_direction(rng, len(u))
            c = sagedu.certify(system, a)
            w = sagedu.krawczyk(system, b)
            if not (c.certified and w.certified):
                continue
            both += 1
            assert _excess(root, a, c.existence_radius, c.scale) <= 1
            assert _excess(root, b, w.radius, w.scale) <= 1
            reach = c.existence_radius * c.scale + w.radius * w.scale
            assert (np.abs(a - b) <= reach * (1 + 1e-12)).all()
    assert both >= 50


def test_same_root_never_distinct(fast_roots):
    """Two certificates of the same root (different starts) must never be declared
    ``distinct_from`` each other (their balls share the root); ``same_root``, when it says
    True, is then consistent."""
    rng = np.random.default_rng(11)
    for system, u, _ in fast_roots:
        scale = system.unknown_scale(u)
        certs = []
        for rel in (1e-13, 1e-10, 1e-7, 1e-5):
            c = sagedu.certify(system, u + rel * scale * random_direction(rng, len(u)))
            if c.certified:
                certs.append(c)
        assert len(certs) >= 3
        for i, ci in enumerate(certs):
            for cj in certs[i + 1:]:
                assert not ci.distinct_from(cj)
                assert not cj.distinct_from(ci)


def test_refusal_reports():
    """A non-square system and domain_factor < 2 are input errors, not refusals."""
    system, u = random_roots(3, 1)[0]
    q, L0, Fx, Fz, alpha = system.unpack(u)
    aug = system.free("z")
    y = aug.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=alpha)
    with pytest.raises(InvalidInputError):
        sagedu.certify(aug, y)
    with pytest.raises(InvalidInputError):
        sagedu.krawczyk(aug, y)
    with pytest.raises(InvalidInputError):
        sagedu.certify(system, u, domain_factor=1.5)


# ----------------------------------------------------------------------------- high precision


@pytest.mark.parametrize("k", [0, 1])
def test_certified_solution_50_digits(fast_roots, k):
    """``certified_solution(system, u, 50)``: certified with ``digits >= 50``; the value
    matches an independent 80-digit Newton (``mp_newton``, not sagedu's) to 1e-49 relative
    (per component, relative to its natural size), and the certificate's ball, of radius
    ``existence_radius * scale``, contains the 80-digit root."""
    system, u, _ = fast_roots[k]
    u50, cert = sagedu.certified_solution(system, u, 50)
    assert cert.certified and cert.digits >= 50
    ref = mp_newton(system, u, 90)
    with mpmath.workdps(90):
        assert scaled_residual(system, ref) < mpmath.mpf(10) ** -75
        for x, r, s in zip(u50, ref, cert.scale, strict=True):
            assert abs(x - r) <= mpmath.mpf(10) ** -49 * max(abs(r), mpmath.mpf(float(s)))
            assert abs(x - r) <= mpmath.mpf(cert.existence_radius) * mpmath.mpf(float(s))


def test_fk_system_certified(fast_roots):
    """The FK system at the lengths of an IK solution, with that solution packed as
    ``(X, Fx, Fz, alpha)``: certified at float64, the ball small (< 1e-10) and containing
    the 50-digit FK root (an independent mpmath Newton on the FK system)."""
    for system, u, _ in fast_roots[:3]:
        st = system.state(u)
        fk = sagedu.fk_system(system.robot, st["L0"])
        v = fk.pack(q=st["pose"], Fx=st["Fx"], Fz=st["Fz"], alpha=st["alpha"])
        assert fk.n_unknowns == 24
        assert scaled_residual(fk, v) < 1e-9
        c = sagedu.certify(fk, v)
        assert c.certified, c.reason
        _check_certificate_arithmetic(c)
        assert c.existence_radius < 1e-10
        ref = mp_newton(fk, v, 60)
        with mpmath.workdps(60):
            assert scaled_residual(fk, ref) < mpmath.mpf(10) ** -45
        assert _excess(ref, v, c.existence_radius, c.scale) <= 1
        w = sagedu.krawczyk(fk, v)
        assert w.certified
        assert _excess(ref, v, w.radius, w.scale) <= 1


def test_fk_marionet_certified():
    """The same on MARIONET-CRANE's IK solution 0 (paper section III.A.2)."""
    system, u = marionet_solution(0)
    st = system.state(u)
    fk = sagedu.fk_system(system.robot, st["L0"])
    v = fk.pack(q=st["pose"], Fx=st["Fx"], Fz=st["Fz"], alpha=st["alpha"])
    c = sagedu.certify(fk, v)
    assert c.certified, c.reason
    ref = mp_newton(fk, v, 60)
    assert _excess(ref, v, c.existence_radius, c.scale) <= 1


# ----------------------------------------------------------------------------- near a fold


def _two_roots_near_fold(delta):
    """MARIONET's two IK roots at ``x = x_fold - delta`` (they meet at the fold).

    Starts ``y* +- sqrt(delta / kappa) v`` from the located fold ``(y*, v)``, ``kappa`` the
    curvature estimated from the arclength point before the fold; Newton then converges to
    each root (the inputs only: the test checks the roots at 50 digits). Returns the system,
    the two float roots and their 50-digit references.
    """
    fold = marionet_fold()
    base, _ = marionet_solution(0)
    aug = fold.aug
    kp = aug.index("x")
    ucols = [i for i in range(aug.n_unknowns) if i != kp]
    vfull = {c: float(fold.v[j]) for j, c in enumerate(ucols)}
    idx = [aug.names.index(nm) for nm in base.names]
    ystar = np.array([float(fold.y[i]) for i in idx])
    v = np.array([vfull[i] for i in idx])
    scale = base.unknown_scale(ystar)
    w = v / scale
    # the arclength point before the fold: x_fold - x = kappa t^2 along the null vector
    branch = marionet_arclength(0)
    pt = branch.points[branch.folds[0].index - 1]
    t1 = ((pt.u - ystar) / scale) @ w / (w @ w)
    kappa = (float(fold.value) - pt.parameter) / t1**2
    system = base.with_values(x=float(fold.value) - delta)
    roots = []
    for sign in (1, -1):
        r = sagedu.newton(system, ystar + sign * math.sqrt(delta / kappa) * v)
        assert r.converged, r.message
        roots.append(np.array(r.u, dtype=float))
    refs = [_reference_root(system, r) for r in roots]
    return system, roots, refs


@pytest.fixture(scope="module", params=[1e-8, 1e-10], ids=["delta1e-8", "delta1e-10"])
def near_fold(request):
    system, roots, refs = _two_roots_near_fold(request.param)
    sep = scaled_distance_mp(refs[0], refs[1], system.unknown_scale(roots[0]))
    assert sep > 1e-5, "the two starts found the same root"
    return system, roots, refs


@pytest.mark.parametrize("domain_factor", [2.0, 1e2, 1e4, 1e6, 1e8, 1e10])
def test_uniqueness_radius_excludes_other_root(near_fold, domain_factor):
    """Close to MARIONET's fold the two IK roots are only ~1e-3 (delta = 1e-8) or ~4e-4
    (delta = 1e-10) apart (scaled). A certificate at one root, whatever the size of its
    domain D, must not claim uniqueness over a ball that holds the other root, and its
    existence ball must hold its own root. The two certificates are also ``distinct_from``
    each other."""
    system, roots, refs = near_fold
    certs = []
    for me, other in ((0, 1), (1, 0)):
        c = sagedu.certify(system, roots[me], domain_factor=domain_factor)
        if not c.certified:
            continue
        _check_certificate_arithmetic(c)
        assert _excess(refs[me], roots[me], c.existence_radius, c.scale) <= 1
        d_other = scaled_distance_mp(refs[other], roots[me], c.scale)
        assert d_other > c.uniqueness_radius, (domain_factor, float(d_other), c)
        certs.append(c)
    if domain_factor <= 1e6:
        assert len(certs) == 2  # at small D both roots are certified
    if len(certs) == 2:
        assert certs[0].distinct_from(certs[1]) and certs[1].distinct_from(certs[0])
        assert not certs[0].same_root(certs[1])


def test_certificates_between_two_close_roots(near_fold):
    """Starts on the segment between the two near-fold roots: whenever certified, the
    existence ball holds a root (found by an independent 50-digit Newton from the start,
    which Kantorovich guarantees to converge to it) and the uniqueness ball does not hold
    both roots."""
    system, roots, refs = near_fold
    certified = 0
    for t in np.linspace(0.0, 1.0, 21):
        start = roots[0] + t * (roots[1] - roots[0])
        c = sagedu.certify(system, start, domain_factor=10.0)
        if not c.certified:
            continue
        certified += 1
        limit = mp_newton(system, start, 60, iterations=40)
        with mpmath.workdps(60):
            assert scaled_residual(system, limit) < mpmath.mpf(10) ** -40
        assert _excess(limit, start, c.existence_radius, c.scale) <= 1
        inside = [_excess(r, start, c.uniqueness_radius, c.scale) <= 1 for r in refs]
        assert not all(inside)
    assert certified >= 2  # at least the two roots themselves

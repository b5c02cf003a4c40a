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
                    # the exact (ball arithmetic) containment test of the certificate must
                    # agree with this independent 60-digit check (both hold the root)
                    assert c.contains(root), (rel, ek)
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
            # and neither inflates its radius: both are within a small factor of the true
            # distance to the root (Kantorovich: t* <= 2 eta, eta ~ the Newton step;
            # Krawczyk: the first of 1.5, 2, 4, 16 Newton steps that works), wherever that
            # distance is well above the float64 noise of the root itself (1e-14)
            da = float(scaled_distance_mp(root, a, c.scale))
            db = float(scaled_distance_mp(root, b, w.scale))
            if ra >= 1e-11:
                assert c.existence_radius <= 3.0 * da, (ra, c.existence_radius, da)
            if rb >= 1e-11:
                assert w.radius <= 20.0 * db, (rb, w.radius, db)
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


# ----------------------------------------------------------------------------- data as written


def _as_written_roots(seed, count):
    """MARIONET-CRANE's two IK roots at the paper's pose as written (decimal strings, the
    preset file's decimals), and ``count`` random robots whose data and poses are short
    decimals; each root recomputed at 50 digits on the decimal data."""
    cases = []
    for k in (0, 1):
        system, u = marionet_solution(k)
        cases.append((system, u, _reference_root(system, u)))
    return cases + _roots_with_references_decimal(seed, count)


def _roots_with_references_decimal(seed, count):
    return [(s, u, _reference_root(s, u)) for s, u in random_roots(seed, count, decimal=True)]


def _unsound_count(cases, starts_per_root, seed):
    """Certify (float64) at starts 1e-13 ... 1e-9 from each root; count the certificates
    whose existence ball misses the 50-digit root of the data as written."""
    rng = np.random.default_rng(seed)
    total = certified = unsound = 0
    for system, u, root in cases:
        scale = system.unknown_scale(u)
        for rel in 10.0 ** rng.uniform(-13, -9, starts_per_root):
            start = u + rel * scale * random_direction(rng, len(u))
            c = sagedu.certify(system, start)
            total += 1
            if c.certified:
                certified += 1
                miss = _excess(root, start, c.existence_radius, c.scale) > 1
                assert c.contains(root) == (not miss)
                unsound += miss
    return total, certified, unsound


def test_soundness_as_written():
    """The robot as written is the robot certified: 204 float64 certificates at starts
    within 1e-13 ... 1e-9 of MARIONET-CRANE's roots (data and pose as decimals) and of random
    decimal robots; none misses the root recomputed at 50 digits on the decimal data (when
    the data were rounded to floats first, about one in six did), and most are certified."""
    total, certified, unsound = _unsound_count(_as_written_roots(31, 4), 34, seed=3)
    assert total >= 200
    assert certified >= 0.9 * total
    assert unsound == 0


@pytest.mark.slow
def test_soundness_as_written_slow():
    """2016 starts (MARIONET-CRANE's two roots and 40 random decimal robots, 48 each)."""
    total, certified, unsound = _unsound_count(_as_written_roots(32, 40), 48, seed=4)
    assert total >= 2000
    assert certified >= 0.9 * total
    assert unsound == 0


def _marionet_roots_at(rng, count):
    """``count`` poses near the paper's, as decimals (x in [1.100, 1.190], y and z within
    5 cm), with MARIONET-CRANE's two IK roots at each (Newton from the two solutions at the
    paper's pose); poses where Newton gives the same root twice or fails are drawn again."""
    (s0, u0), (_, u1) = marionet_solution(0), marionet_solution(1)
    out = []
    while len(out) < count:
        pose = [f"{rng.uniform(1.100, 1.190):.3f}", f"{11.83 + rng.uniform(-0.05, 0.05):.3f}",
                f"{2 + rng.uniform(-0.05, 0.05):.3f}"]
        system = sagedu.ik_system(s0.robot, sagedu.Pose(pose))
        r0, r1 = sagedu.newton(system, u0), sagedu.newton(system, u1)
        if not (r0.converged and r1.converged):
            continue
        a, b = np.array(r0.u, dtype=float), np.array(r1.u, dtype=float)
        if np.max(np.abs(a - b) / system.unknown_scale(a)) < 1e-6:
            continue
        out.append((system, a, b))
    return out


def _pair(system, u, digits):
    cf = sagedu.certify(system, u)
    uh = sagedu.polish(system, u, digits).u
    with mpmath.workdps(digits + 4):
        ch = sagedu.certify(system, uh)
    return cf, ch, uh


def _agreement(pairs, digits, seed):
    rng = np.random.default_rng(seed)
    for system, a, b in _marionet_roots_at(rng, pairs):
        (fa, ha, a50), (fb, hb, b50) = _pair(system, a, digits), _pair(system, b, digits)
        for cf, ch, r50 in ((fa, ha, a50), (fb, hb, b50)):
            assert cf.certified and ch.certified and ch.digits >= digits - 5, \
                (cf.reason, ch.reason)
            assert not cf.distinct_from(ch) and not ch.distinct_from(cf)
            assert cf.same_root(ch)
            assert cf.contains(r50)
        for x, y in ((fa, fb), (fa, hb), (ha, fb), (ha, hb)):
            assert x.distinct_from(y) and y.distinct_from(x)
            assert not x.same_root(y)


def test_float_and_high_precision_certificates_agree():
    """200 random roots (MARIONET-CRANE's two IK roots at 100 random decimal poses): a float64
    certificate and a 30-digit certificate of the same root are never called
    ``distinct_from`` each other, ``same_root`` proves them one root and the float ball holds
    the 30-digit centre; certificates of the two different roots of a system are
    ``distinct_from`` each other (float with float, float with 30-digit), never
    ``same_root``."""
    _agreement(100, 30, seed=8)


@pytest.mark.slow
def test_float_and_50_digit_certificates_agree():
    """The same with 50-digit certificates, 200 more roots."""
    _agreement(100, 50, seed=9)


def test_bounds_rounded_up():
    """Every bound that leaves ball arithmetic is rounded up (down for lower bounds): the float
    is >= (<=) the ball's exact upper (lower) end, including when round-to-nearest would go
    the other way."""
    import flint

    from sagedu.solvers._certify import _lower, arb_precision, upper_bound

    rng = np.random.default_rng(4)
    above = below = 0
    with arb_precision(200):  # balls much narrower than a float's ulp
        for _ in range(500):
            x = flint.arb(1) / int(rng.integers(3, 10**9)) * flint.arb(float(rng.uniform(1, 2)))
            up, lo = upper_bound(x), _lower(x)
            assert flint.arb(up) >= abs(x).upper() and flint.arb(lo) <= x.lower()
            assert up - lo <= 2 * math.ulp(up)  # one float on each side, no more
            nearest = float(x.mid())
            above += nearest > x.upper()
            below += nearest < x.lower()
    assert above > 50 and below > 50  # round-to-nearest would have failed both ways
    # a third: round-to-nearest of 1/3 is below it
    third = flint.arb(1) / 3
    assert upper_bound(third) > 1 / 3 >= _lower(third)


def test_arb_enclosures_contain_sampled_values(fast_roots):
    """The ball evaluation of the residual and the Jacobian over a box contains their 40-digit
    values at points sampled in the box (corners and random points): the enclosures that the
    certificates rely on, exercised directly. The robot's data balls contain the decimals."""
    import flint

    from sagedu.numbers._backend import get_backend

    ARB = get_backend("arb")
    rng = np.random.default_rng(6)
    system, u, _ = fast_roots[0]
    s = system.unknown_scale(u)
    rad = 1e-4
    box = np.array([flint.arb(float(x), rad * float(sk)) for x, sk in zip(u, s, strict=True)],
                   dtype=object)
    F = system.residual(box, ARB)
    J = system.jacobian(box, ARB)
    with mpmath.workdps(40):
        for _ in range(6):
            # corners of the box and random interior points
            t = rng.choice([-1.0, 1.0], len(u)) if _ % 2 else rng.uniform(-1, 1, len(u))
            y = np.array([mpmath.mpf(float(x)) + mpmath.mpf(float(tk)) * rad * float(sk)
                          for x, tk, sk in zip(u, t, s, strict=True)], dtype=object)
            Fy = system.residual(y, sagedu.numbers._backend.MPMATH)
            Jy = system.jacobian(y, sagedu.numbers._backend.MPMATH)
            for a, b in zip(F, Fy, strict=True):
                assert a.contains(ARB.number(b))
            for a, b in zip(J.ravel(), Jy.ravel(), strict=True):
                assert ARB.number(a).contains(ARB.number(b))  # (exact constants may be ints)
    robot = sagedu.model.robots.marionet_crane()
    with mpmath.workdps(50):
        data = robot.numbers(ARB)
        assert data.A[0, 0].contains(flint.arb("-3.259"))
        assert data.A[0, 0].contains(flint.arb(flint.fmpq(-3259, 1000)))
        assert not flint.arb(-3.259).contains(flint.arb(flint.fmpq(-3259, 1000)))


def _JG(system, u, s, rho, Mm, t):
    """``M J(u + rho S t) S`` at the working mpmath precision."""
    from sagedu.numbers._backend import MPMATH

    N = len(u)
    y = np.array([mpmath.mpf(float(u[k])) + mpmath.mpf(float(t[k])) * rho * float(s[k])
                  for k in range(N)], dtype=object)
    J = system.jacobian(y, MPMATH)
    return Mm * mpmath.matrix([[J[i, j] * float(s[j]) for j in range(N)] for i in range(N)])


def test_gamma_is_a_lipschitz_bound(fast_roots):
    """``_gamma`` bounds the Lipschitz constant of ``J_G(y) = M J(S y) S`` on the ball: on
    random balls (radii 1e-8 ... 1e-2) around random roots, the largest ratio
    ``||J_G(y) - J_G(y')||_inf / ||y - y'||_inf`` over sampled pairs of the ball (a lower bound
    of the Lipschitz constant, computed at 30 digits) never exceeds it, and is not absurdly
    below it (a gamma inflated by 1e6 would be sound but useless)."""
    import flint

    from sagedu.numbers._backend import get_backend
    from sagedu.solvers._certify import _gamma, _preconditioned, arb_precision

    ARB = get_backend("arb")
    rng = np.random.default_rng(10)
    ratios = []
    for system, u, _ in fast_roots[:4]:
        N = system.n_unknowns
        for rho in 10.0 ** rng.uniform(-8, -2, 3):
            with arb_precision(64):
                s, S_arb, uc, _, _, M = _preconditioned(system, u, 64)
                box = np.array([flint.arb(uc[k], flint.arb(rho) * S_arb[k]) for k in range(N)],
                               dtype=object)
                gamma = _gamma(system, box, M, S_arb, ARB)
            Mf = np.array([[float(M[i, j].mid()) for j in range(N)] for i in range(N)])
            best = 0.0
            with mpmath.workdps(30):
                Mm = mpmath.matrix(Mf.tolist())
                for _ in range(4):
                    t1, t2 = rng.uniform(-1, 1, N), rng.uniform(-1, 1, N)
                    D = _JG(system, u, s, rho, Mm, t1) - _JG(system, u, s, rho, Mm, t2)
                    num = max(sum(abs(D[i, j]) for j in range(N)) for i in range(N))
                    den = rho * float(np.max(np.abs(t1 - t2)))
                    best = max(best, float(num / den))
            assert best <= gamma, (rho, best, gamma)
            ratios.append(best / gamma)
    assert max(ratios) > 1e-3, ratios


def test_radius_of_is_rounded_up():
    """``Certificate.radius_of`` multiplies the scaled radius by the scale rounded up (issue 18):
    on random pairs, the float returned is >= the exact product, and at most one ulp above;
    round-to-nearest falls below the exact product for many of them."""
    from fractions import Fraction

    rng = np.random.default_rng(7)
    below = 0
    for _ in range(300):
        r, s = float(rng.uniform(1e-12, 1e-8)), float(rng.uniform(0.1, 1e4))
        c = sagedu.Certificate(True, 1.0, r, 1.0, r, r, 1.0, 1.0, np.array([s]), 0,
                               np.array([1.0]), "h <= 1/2")
        got, exact = Fraction(c.radius_of(0)), Fraction(r) * Fraction(s)
        assert exact <= got <= exact + Fraction(math.ulp(float(exact)))
        below += Fraction(r * s) < exact
    assert below > 50


def test_digits_are_exact_where_a_float_log10_is_off_by_one():
    """The certified digits of a value and a radius are ``floor(log10(|x| / r))`` computed
    exactly (issue 18). The float 1e-3 is a little above 1/1000, so ``1 +- 1e-3`` guarantees
    2 digits; the float formula ``log10(1) - log10(1e-3)`` gives 3. Likewise just below a
    power of ten in mpmath (1000 - 2^-60 is not 4 digits' worth of 1000 at radius 1)."""
    from sagedu.analyses._folds import _digits_string
    from sagedu.solvers import certified_digits, floor_log10

    assert math.floor(math.log10(1.0) - math.log10(1e-3)) == 3
    assert certified_digits(mpmath.mpf(1), 1e-3) == 2
    assert _digits_string(mpmath.mpf(1), 1e-3) == ("1.0", 2)
    with mpmath.workdps(40):
        x = mpmath.mpf(1000) - mpmath.mpf(2) ** -60
        assert math.floor(math.log10(float(x)) - math.log10(1.0)) == 3
        assert certified_digits(x, 1.0) == 2
        assert certified_digits(mpmath.mpf(1000), 1.0) == 3
    # floor_log10 against exact powers of ten and their neighbours (mpf(10) ** 23 at 15
    # digits is not 10^23 but just below it: exactly so)
    from fractions import Fraction

    assert floor_log10(mpmath.mpf(10) ** 22) == 22 and floor_log10(mpmath.mpf(10) ** 23) == 22
    for d in range(-20, 21):
        assert floor_log10(Fraction(10) ** d) == d
        assert floor_log10(Fraction(10) ** d * (1 - Fraction(1, 10**40))) == d - 1
    # a certificate's digits: the same exact rule, per component
    c = sagedu.certify(*_sym_fk_point())
    worst = min(math.floor(math.log10(max(abs(float(x)), float(s)) /
                                      (c.existence_radius * float(s))))
                for x, s in zip(c.center, c.scale, strict=True))
    assert abs(c.digits - worst) <= 1 and c.digits >= 10


def _sym_fk_point():
    from sagedu.paper import symmetric_fk

    _, fk, u = symmetric_fk()
    return fk, u

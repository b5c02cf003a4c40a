"""The compiled float64 path (sagedu.compiled._jit) against the numpy path, and the kernel cache.

Both paths run the same algorithms on the same generated kernel source; they may differ in
the last bits (libm against numpy's elementary functions, a hand LU against LAPACK). The
tests hold them to 1e-13, relative to the size of what is compared (for residual rows: the
scale of the terms that cancel in them). The whole suite also runs with ``SAGEDU_JIT=0``
(.ci/run); here a subprocess checks that the variable switches the path off.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sagedu
import sagedu.compiled._jit as jit
import sagedu.model._codegen as codegen

REL = 1e-13

pytestmark = pytest.mark.skipif(not jit.available(), reason="numba is not installed")


@pytest.fixture(scope="module")
def marionet():
    robot = sagedu.model.robots.marionet_crane()
    sols = sagedu.ik_solutions(robot, sagedu.Pose([1.196, 11.83, 2.0]), patience=30,
                               max_length=math.inf)
    return robot, sols


def _close(a, b, scale):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.all(np.abs(a - b) <= REL * np.maximum(np.abs(b), scale))


# ------------------------------------------------------------------ kernel cache


def _toy_build(calls):
    def build():
        import sympy as sp

        calls.append(1)
        x = sp.Symbol("x")
        return [x], [x + sp.Rational(1, 3), sp.sqrt(x)], {"pattern": [[0], [1]]}
    return build


def test_cache_key_changes_with_the_printer_and_a_stale_kernel_is_not_loaded(
        tmp_path, monkeypatch):
    monkeypatch.setenv("SAGEDU_CACHE", str(tmp_path))
    calls = []
    k1 = codegen.Kernel("toy", _toy_build(calls), "toy-key")
    src1, path1 = k1.source, k1.path
    assert path1.exists() and "_q(1, 3)" in src1 and calls == [1]
    # same key, same generator: read back from disk, SymPy not called again, meta kept
    k2 = codegen.Kernel("toy", _toy_build(calls), "toy-key")
    assert k2.source == src1 and calls == [1] and k2.meta == {"pattern": [[0], [1]]}

    old_printer = codegen._printer

    def printer():
        p = old_printer()

        class Other(type(p)):
            def _print_Rational(self, expr):  # rationals as plain divisions
                return f"({expr.p}/{expr.q})"

        return Other({"full_prec": True})

    monkeypatch.setattr(codegen, "_printer", printer)
    codegen._generator_fingerprint.cache_clear()
    try:
        k3 = codegen.Kernel("toy", _toy_build(calls), "toy-key")
        assert k3.path != path1
        assert "(1/3)" in k3.source and "_q(1, 3)" not in k3.source and calls == [1, 1]
    finally:
        monkeypatch.setattr(codegen, "_printer", old_printer)
        codegen._generator_fingerprint.cache_clear()


def test_cache_key_covers_generator_version_and_mode(monkeypatch):
    d = codegen.cache_digest("k", "source")
    assert d != codegen.cache_digest("k", "numba-0.0")
    assert d != codegen.cache_digest("k2", "source")
    monkeypatch.setattr(codegen, "GENERATOR_VERSION", codegen.GENERATOR_VERSION + 1)
    codegen._generator_fingerprint.cache_clear()
    try:
        assert codegen.cache_digest("k", "source") != d
    finally:
        monkeypatch.undo()
        codegen._generator_fingerprint.cache_clear()


def test_derivative_pattern_comes_from_the_cache_without_sympy(tmp_path):
    """A new process with a warm cache derives nothing: SymPy is never imported."""
    code = (
        "import sys, numpy as np, sagedu\n"
        "from sagedu import symbolic\n"
        "k = symbolic.kernel('X', 1, ('L0', 'Fx', 'Fz'))\n"
        "print(len(k.pattern), 'sympy' in sys.modules)\n"
    )
    env = dict(os.environ, SAGEDU_CACHE=str(tmp_path))
    first = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True).stdout.split()
    second = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                            text=True, check=True).stdout.split()
    assert first[0] == second[0] and int(first[0]) > 0
    assert first[1] == "True" and second[1] == "False"


# ------------------------------------------------------------------ eq. 2 inverse


@settings(max_examples=60)
@given(x=st.one_of(st.just(0.0), st.floats(1e-3, 30.0)), z=st.floats(-30.0, 5.0),
       slack=st.floats(-0.01, 3.0))
def test_cable_forces_compiled_equals_numpy(x, z, slack):
    chord = math.hypot(x, z)
    L0 = max(chord * (1 + slack), 0.05)
    args = (x, z, L0, 1.0e5, 0.5)
    with jit.use(True):
        Fx1, Fz1 = sagedu.cable_forces(*args)
    with jit.use(False):
        Fx0, Fz0 = sagedu.cable_forces(*args)
    tension = max(math.hypot(Fx0, Fz0), 1.0)
    # both solve eq. 2 to 1e-15 of the endpoint; the forces agree to the problem's condition
    assert abs(Fx1 - Fx0) <= 1e-9 * tension and abs(Fz1 - Fz0) <= 1e-9 * tension
    for Fx, Fz in ((Fx0, Fz0), (Fx1, Fz1)):
        xe, ze = sagedu.irvine(Fx, Fz, L0, 1.0e5, 0.5)
        assert abs(xe - x) + abs(ze - z) <= 1e-13 * (abs(x) + abs(z) + L0)


def test_cable_forces_compiled_equals_numpy_on_arrays_with_warm_starts():
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 20, 200)
    z = rng.uniform(-20, 2, 200)
    L0 = np.hypot(x, z) * (1 + 10 ** rng.uniform(-5, 0.5, 200))
    x[:3] = 0.0  # vertical cables: Fx = 0
    with jit.use(True):
        a = sagedu.cable_forces(x, z, L0, 2e5, 0.3)
        aw = sagedu.cable_forces(x, z, L0, 2e5, 0.3, start=(a[0] * 1.01, a[1] * 0.99))
    with jit.use(False):
        b = sagedu.cable_forces(x, z, L0, 2e5, 0.3)
        bw = sagedu.cable_forces(x, z, L0, 2e5, 0.3, start=(a[0] * 1.01, a[1] * 0.99))
    T = np.maximum(np.hypot(*b), 1.0)
    for p, q in ((a, b), (aw, bw)):
        assert np.all(np.abs(p[0] - q[0]) <= REL * T * 1e2)
        assert np.all(np.abs(p[1] - q[1]) <= REL * T * 1e2)
    assert (a[0][:3] == 0).all() and (b[0][:3] == 0).all()
    assert a[0].shape == (200,) and np.isscalar(sagedu.cable_forces(1.0, -1.0, 2.0, 1e5, 1)[0])


def test_cable_forces_bad_input_raises_the_same_both_ways():
    for flag in (True, False):
        with jit.use(flag), pytest.raises(sagedu.InvalidInputError, match="x must be >= 0"):
            sagedu.cable_forces(-1.0, -1.0, 2.0, 1e5, 1.0)


# ------------------------------------------------------------------ systems


def _random_states(system, rng, k):
    """Points around a solution: lengths, forces and (FK) pose perturbed."""
    base = system.u
    s = system.system.unknown_scale(base)
    return [base + 1e-2 * s * rng.standard_normal(len(base)) for _ in range(k)]


@pytest.mark.parametrize("which", ["ik", "fk", "ik_free_L0"])
def test_residual_and_jacobian_compiled_equal_numpy(marionet, which):
    robot, sols = marionet
    sol = sols[0]
    system = sol.system
    u = sol.u
    if which == "fk":
        system = sagedu.fk_system(robot, sol.L0)
        u = system.pack(q=sol.state["pose"], Fx=sol.Fx, Fz=sol.Fz, alpha=sol.alpha)
    elif which == "ik_free_L0":
        system = system.free("x")
        u = system.pack(L0=sol.L0, Fx=sol.Fx, Fz=sol.Fz, alpha=sol.alpha)
    rng = np.random.default_rng(0)
    scale = system.unknown_scale(u)
    for _ in range(5):
        v = u + 1e-3 * scale * rng.standard_normal(len(u))
        with jit.use(True):
            F1, J1 = system.residual(v), system.jacobian(v)
        with jit.use(False):
            F0, J0 = system.residual(v), system.jacobian(v)
        # residual rows are differences of terms of the size of the lengths / the weight
        term = np.concatenate([np.full(len(F0) - 6, float(np.max(sol.L0))),
                               np.full(6, robot.weight + float(np.max(np.abs(sol.Fz))))])
        assert np.all(np.abs(F1 - F0) <= REL * term), np.abs(F1 - F0) / term
        assert _close(J1, J0, REL * 0 + np.max(np.abs(J0), axis=1, keepdims=True))


def test_compiled_residual_raises_like_numpy_outside_the_domain(marionet):
    robot, sols = marionet
    sol = sols[0]
    system = sagedu.fk_system(robot, sol.L0)
    q = sol.state["pose"].copy()
    q[2] = 100.0  # above the anchors
    u = system.pack(q=q, Fx=sol.Fx, Fz=sol.Fz, alpha=sol.alpha)
    msgs = []
    for flag in (True, False):
        with jit.use(flag), pytest.raises(sagedu.InvalidInputError) as info:
            system.residual(u)
        msgs.append(str(info.value))
    assert msgs[0] == msgs[1]


# ------------------------------------------------------------------ Newton


@pytest.mark.parametrize("damping", ["residual", "natural", "hybrid"])
@pytest.mark.parametrize("x_new", [1.197, 1.19, 1.25])
def test_newton_compiled_equals_numpy(marionet, damping, x_new):
    robot, sols = marionet
    for sol in sols:
        system = sol.system.with_values(x=x_new)
        with jit.use(True):
            r1 = sagedu.newton(system, sol.u, damping=damping)
        with jit.use(False):
            r0 = sagedu.newton(system, sol.u, damping=damping)
        assert r1.converged == r0.converged, (r1.message, r0.message)
        # the last bits decide whether the final test is "correction below tol" or "residual
        # at rounding level": the message of a converged run may differ, a failure's may not
        assert r0.converged or r1.message == r0.message
        assert abs(r1.iterations - r0.iterations) <= 1
        if r0.converged:
            s = system.unknown_scale(r0.u)
            assert np.max(np.abs(r1.u - r0.u) / s) <= 1e2 * REL


def test_newton_failures_say_the_same_both_ways(marionet):
    robot, sols = marionet
    sol = sols[0]
    system = sagedu.fk_system(robot, sol.L0)
    q = sol.state["pose"].copy()
    q[2] = 100.0
    u = system.pack(q=q, Fx=sol.Fx, Fz=sol.Fz, alpha=sol.alpha)
    out = []
    for flag in (True, False):
        with jit.use(flag):
            r = sagedu.newton(system, u)
            out.append((r.converged, r.message, r.iterations))
            r2 = sagedu.newton(sol.system, sol.u, max_iter=1, tol=1e-30)
            out.append((r2.converged, r2.message, r2.iterations))
    assert out[0] == out[2] and out[1] == out[3]
    assert not out[0][0] and "outside the model's domain" in out[0][1]


# ------------------------------------------------------------------ searches


def test_reduced_ik_compiled_equals_numpy_and_batch_equals_single(marionet):
    robot, sols = marionet
    system = sols[0].system
    rng = np.random.default_rng(5)
    xr = np.hypot(*sagedu.model._kinematics.cable_geometry(robot, system.q)[0][:, :2].T)
    z = sagedu.model._kinematics.cable_geometry(robot, system.q)[0][:, 2]
    starts = np.hypot(xr, z) * (1 + 10 ** rng.uniform(-4, 1.5, (24, 6)))
    with jit.use(True):
        b1 = sagedu.analyses._ik_search.reduced_ik(system, starts)
        single = [sagedu.analyses._ik_search.reduced_ik(system, s) for s in starts[:6]]
    with jit.use(False):
        b0 = sagedu.analyses._ik_search.reduced_ik(system, starts)
    assert [u is None for u in b1] == [u is None for u in b0]
    assert sum(u is not None for u in b1) >= 5
    for u1, u0 in zip(b1, b0, strict=True):
        if u0 is not None:
            s = system.unknown_scale(u0)
            # the reduced Newton stops at 1e-11 of the weight: its end points agree far
            # better than that, but not to the last bit (the full Newton then converges)
            assert np.max(np.abs(u1 - u0) / s) <= 1e-8
    for u, v in zip(single, b1[:6], strict=True):
        assert (u is None and v is None) or np.array_equal(u, v)


def test_ik_solutions_compiled_equals_numpy(marionet):
    robot, sols = marionet
    with jit.use(False):
        ref = sagedu.ik_solutions(robot, sagedu.Pose([1.196, 11.83, 2.0]), patience=30,
                                  max_length=math.inf)
    assert len(sols) == len(ref) and sols.starts == ref.starts
    assert sols.rejected == ref.rejected
    for a, b in zip(sols, ref, strict=True):
        s = b.system.unknown_scale(b.u)
        assert np.max(np.abs(a.u - b.u) / s) <= 1e2 * REL


# ------------------------------------------------------------------ switch and import


def test_sagedu_jit_0_selects_numpy_with_the_same_results(marionet, tmp_path):
    robot, sols = marionet
    sol = sols[0]
    system = sol.system.with_values(x=1.197)
    with jit.use(True):
        r1 = sagedu.newton(system, sol.u)
        F1 = system.residual(sol.u)
    code = (
        "import json, sys, numpy as np, sagedu\n"
        "from sagedu import jit\n"
        "u = np.array(json.loads(sys.argv[1]))\n"
        "rob = sagedu.model.robots.marionet_crane()\n"
        "S = sagedu.ik_system(rob, sagedu.Pose([1.197, 11.83, 2.0]))\n"
        "r = sagedu.newton(S, u)\n"
        "print(json.dumps({'enabled': jit.enabled(), 'numba': 'numba' in sys.modules,\n"
        "                  'u': r.u.tolist(), 'it': r.iterations,\n"
        "                  'F': S.residual(u).tolist()}))\n"
    )
    env = dict(os.environ, SAGEDU_JIT="0", SAGEDU_CACHE=os.environ.get(
        "SAGEDU_CACHE", str(tmp_path)))
    out = subprocess.run([sys.executable, "-c", code, json.dumps(sol.u.tolist())], env=env,
                         capture_output=True, text=True, check=True)
    got = json.loads(out.stdout)
    assert got["enabled"] is False and got["numba"] is False
    s = system.unknown_scale(r1.u)
    assert np.max(np.abs(np.array(got["u"]) - r1.u) / s) <= 1e2 * REL
    assert abs(got["it"] - r1.iterations) <= 1
    term = np.concatenate([np.full(12, 30.0), np.full(6, robot.weight * 10)])
    assert np.all(np.abs(np.array(got["F"]) - F1) <= REL * term)


def test_import_sagedu_compiles_nothing():
    code = ("import sys, time\nt = time.perf_counter()\nimport sagedu\n"
            "print(time.perf_counter() - t, 'numba' in sys.modules, 'sympy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=dict(os.environ, PYTHONPATH=str(
                             Path(sagedu.__file__).parent.parent)))
    _, numba_loaded, sympy_loaded = out.stdout.split()
    assert numba_loaded == "False" and sympy_loaded == "False"


def test_reduced_fk_compiled_equals_numpy():
    robot = sagedu.model.robots.cogiro()
    ik = sagedu.ik_solutions(robot, sagedu.Pose([1.0, 0.0, 2.0]), patience=20,
                             max_length=math.inf)
    target = sagedu.fk_system(robot, ik[0].L0)
    rng = np.random.default_rng(2)
    results = []
    for _ in range(12):
        q = np.concatenate([[1.0, 0.0, 2.0] + rng.uniform(-2, 2, 3), rng.uniform(-0.3, 0.3, 3)])
        with jit.use(True):
            u1 = sagedu.analyses._fk_starts.reduced_fk(target, q)
        with jit.use(False):
            u0 = sagedu.analyses._fk_starts.reduced_fk(target, q)
        assert (u1 is None) == (u0 is None)
        if u0 is not None:
            s = target.unknown_scale(u0)
            assert np.max(np.abs(u1 - u0) / s) <= 1e-8
            results.append(u0)
    assert results


@pytest.mark.parametrize("compiled", [True, False])
def test_default_warm_start_past_a_fold_does_not_jump_to_another_root(compiled):
    """MARIONET-CRANE, the paper's second solution at x_g = 1.196, whose branch turns back at
    a fold near x_g = 1.199: at x_g = 1.206 and 1.216 the branch has no root. The default
    (hybrid) damping fails there, as residual damping does and as a warm start past a fold
    should; natural damping converges, to a root of another branch (far from the start: a
    jump), which is why it is not the default (benchmarks/bench_jit.py --damping: over 42
    warm starts at 0.1 to 5 times the distance to a fold, both presets, natural damping
    reached another root twice, hybrid and residual damping never). Within the branch, the
    default reaches the root that small warm steps follow, in a few iterations where
    residual damping needs many."""
    robot = sagedu.model.robots.marionet_crane()
    sols = sagedu.ik_solutions(robot, sagedu.Pose([1.196, 11.83, 2.0]), seed=0)
    sol = sols[1]
    with jit.use(compiled):
        for dx in (0.010, 0.020):
            target = sol.system.with_values(x=1.196 + dx)
            assert not sagedu.newton(target, sol.u).converged
            assert not sagedu.newton(target, sol.u, damping="residual").converged
            nat = sagedu.newton(target, sol.u, damping="natural")
            assert nat.converged  # the case is meaningful: there is a root to jump to
            assert np.max(np.abs(nat.u - sol.u) / target.unknown_scale(sol.u)) > 0.05
        target = sol.system.with_values(x=1.197)
        res = sagedu.newton(target, sol.u)
        slow = sagedu.newton(target, sol.u, damping="residual")
        v = sol.u
        for x in np.linspace(1.196, 1.197, 11)[1:]:
            v = sagedu.newton(sol.system.with_values(x=float(x)), v).solution
        assert res.converged and slow.converged
        assert res.iterations <= 6 < slow.iterations
        assert np.max(np.abs(res.u - v) / target.unknown_scale(v)) < 1e-10


def test_fk_homotopy_and_deflation_compiled_equal_numpy():
    """The FK search's length homotopy and deflated iteration end at the same points both
    ways (COGIRO: an IK solution at one pose carried to the lengths of another)."""
    from sagedu.analyses._fk_starts import _deflated_newton, _homotopy

    robot = sagedu.model.robots.cogiro()
    a = sagedu.ik_solutions(robot, sagedu.Pose([1.0, 0.0, 2.0]), patience=10,
                            max_length=math.inf)[0]
    b = sagedu.ik_solutions(robot, sagedu.Pose([1.3, 0.2, 2.1]), patience=10,
                            max_length=math.inf)[0]
    st = a.state
    args = (robot, st["L0"], b.L0, st["pose"], st["Fx"], st["Fz"], st["alpha"])
    with jit.use(True):
        u1 = _homotopy(*args)
    with jit.use(False):
        u0 = _homotopy(*args)
    assert u0 is not None and u1 is not None
    target = sagedu.fk_system(robot, b.L0)
    s = target.unknown_scale(u0)
    assert np.max(np.abs(u1 - u0) / s) <= 1e2 * REL
    known = [u0]
    start = target.pack(q=st["pose"], Fx=st["Fx"], Fz=st["Fz"], alpha=st["alpha"])
    with jit.use(True):
        d1 = _deflated_newton(target, start, known)
    with jit.use(False):
        d0 = _deflated_newton(target, start, known)
    assert (d1 is None) == (d0 is None)
    if d0 is not None:
        assert d1.converged == d0.converged
        if d0.converged:
            assert np.max(np.abs(d1.u - d0.u) / target.unknown_scale(d0.u)) <= 1e-8


def _hadamard(M):
    """The product of the row norms of M: the scale of its determinant's rounding errors."""
    return float(np.prod(np.linalg.norm(M, axis=1)))


@pytest.mark.parametrize("preset,k", [("marionet", 0), ("marionet", 1), ("cogiro", 0)])
def test_arclength_compiled_equals_numpy(marionet, preset, k):
    """follow_arclength's compiled step (corrector, tangent, point diagnostics from the same
    Jacobian) against the numpy step: the same points, events and stop, through the fold of
    each MARIONET-CRANE branch (about 90 points); COGIRO (8 cables: the smallest singular
    value of J) for 25 steps. The unknowns agree to 1e-11 of their scale (the corrector
    stops at a 1e-11 correction), determinants to 1e-13 of their Hadamard bound (a near-fold
    determinant has no relative accuracy to compare)."""
    from sagedu.continuation._arclength import follow_arclength

    if preset == "marionet":
        sol = marionet[1][k]
        kw = dict(h=0.002, h_max=0.01, max_steps=300, max_folds=1, bounds=(0.9, 1.5))
    else:
        robot = sagedu.model.robots.cogiro()
        sol = sagedu.ik_solutions(robot, sagedu.Pose([1.0, 0.0, 2.0]), patience=10,
                                  max_length=math.inf)[0]
        kw = dict(h=0.01, h_max=0.05, max_steps=25)
    aug = sol.system.free("x")
    assert jit.arclength_stepper(sol.system, aug, aug.unknown_scale(
        aug.pack(q=sol.state["pose"], L0=sol.L0, Fx=sol.Fx, Fz=sol.Fz,
                 alpha=sol.alpha))) is not None
    with jit.use(True):
        b1 = follow_arclength(sol.system, sol.u, "x", **kw)
    with jit.use(False):
        b0 = follow_arclength(sol.system, sol.u, "x", **kw)
    assert b1.stopped == b0.stopped
    assert len(b1.points) == len(b0.points) > 20
    assert [(e.kind, e.index) for e in b1.events] == [(e.kind, e.index) for e in b0.events]
    if preset == "marionet":
        assert any(e.kind == "fold" for e in b0.events)
    for j, (p1, p0) in enumerate(zip(b1.points, b0.points, strict=True)):
        s = sol.system.unknown_scale(p0.u)
        assert np.max(np.abs(p1.u - p0.u) / s) <= 1e2 * REL
        assert abs(p1.parameter - p0.parameter) <= 1e2 * REL
        assert abs(p1.tangent_p - p0.tangent_p) <= 1e2 * REL
        assert p1.min_Fx == pytest.approx(p0.min_Fx, rel=1e2 * REL)
        if j % 10 == 0 or j == len(b0.points) - 1:
            with jit.use(False):
                S = b0.system_at(j)
                J = S.jacobian(p0.u)
                q, _, Fx, Fz, _ = S.unpack(p0.u)
                W = sagedu.wrench_matrix(S.robot, q, Fx, Fz)
            assert abs(p1.det - p0.det) <= REL * _hadamard(J)
            scale = _hadamard(W) if W.shape == (6, 6) else float(np.linalg.norm(W, 2))
            assert abs(p1.det_J - p0.det_J) <= REL * scale


def test_numba_import_skips_only_the_blas_probe():
    """sagedu.compiled imports numba without numba's scipy.linalg probe (first-call latency), and
    leaves the import system as it was: scipy.linalg still imports, and numba still compiles
    linear algebra afterwards."""
    code = ("import sys\nfrom sagedu import jit\nassert jit.available()\n"
            "print('scipy.linalg' in sys.modules)\n"
            "import numpy as np, scipy.linalg.cython_blas, numba\n"
            "f = numba.njit(lambda a: np.dot(a, a))\n"
            "print(f(np.arange(3.0)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=dict(os.environ, PYTHONPATH=str(
                             Path(sagedu.__file__).parent.parent)))
    assert out.stdout.split() == ["False", "5.0"]

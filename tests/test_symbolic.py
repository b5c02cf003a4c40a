"""The symbolic core: SymPy expressions of eq. 2-4, the blocks of eq. 6, and generated kernels.

The SymPy expressions are checked against REFERENCE.md (eq. 2 and its partials), against
the paper's statements that hold symbolically (zero blocks, Plücker columns, ``V U = J``),
and, substituted with numbers through ``subs``/``evalf`` (an independent path that never runs
generated code), against the numerical blocks and kernels.
"""

from __future__ import annotations

import itertools
import os
import subprocess
import sys

import mpmath
import numpy as np
import pytest
import sympy as sp
from conftest import (
    G,
    assert_rows_close,
    irvine_partials_reference,
    irvine_reference,
    mp_to_float,
    random_pose_coordinates,
    random_robot,
    rotation,
    to_mp,
)
from hypothesis import given, settings
from hypothesis import strategies as st

import sagedu
import sagedu.model._symbolic as symbolic
from sagedu.numbers._backend import get_backend

# ----------------------------------------------------------------------------- helpers


def symbols_of(*matrices):
    """Name -> SymPy symbol for every free symbol of the given expressions/matrices."""
    out = {}
    for M in matrices:
        for s in sp.sympify(M).free_symbols:
            out[str(s)] = s
    return out


def numeric(M, values, dps=40):
    """``M`` with ``values`` (name -> float or mpf) substituted exactly, evaluated at ``dps``
    digits, as a numpy object array of ``mpmath.mpf``."""
    syms = symbols_of(M)
    sub = {}
    for name, s in syms.items():
        v = values[name]
        sub[s] = sp.Rational(v) if isinstance(v, (float, int)) else sp.Float(mpmath.nstr(
            v, dps + 10, strip_zeros=False), dps + 10)
    M = sp.Matrix(M) if not isinstance(M, sp.MatrixBase) else M
    E = M.evalf(dps, subs=sub)
    with mpmath.workdps(dps):
        return np.array([[mpmath.mpf(str(E[i, j])) for j in range(E.shape[1])]
                         for i in range(E.shape[0])], dtype=object)


def irvine_cases(seed, count):
    """Moderate random cables (``Fx / (w L0)`` in [1e-2, 1e2], ``Fz / (w L0)`` in [-3, 3])."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        L0 = float(np.exp(rng.uniform(np.log(0.1), np.log(1e3))))
        EA = float(np.exp(rng.uniform(np.log(1e3), np.log(1e8))))
        mu = float(np.exp(rng.uniform(np.log(1e-3), np.log(5.0))))
        w = mu * G
        out.append((float(np.exp(rng.uniform(np.log(1e-2), np.log(1e2)))) * w * L0,
                    float(rng.uniform(-3, 3)) * w * L0, L0, EA, mu))
    return out


# ----------------------------------------------------------------------------- eq. 2


@pytest.mark.parametrize("case", irvine_cases(21, 10))
def test_irvine_expressions_are_eq2_as_printed(case):
    """SymPy's eq. 2 evaluated at 40 digits equals REFERENCE.md's eq. 2 at 80 digits (to
    1e-30 of ``|x| + |z|``: these moderate cases cancel at most a few digits)."""
    Fx, Fz, L0, EA, mu = case
    x, z = symbolic.irvine_expressions()
    vals = {"F_x": Fx, "F_z": Fz, "L_0": L0, "EA": EA, "w": sp.Rational(mu) * sp.Rational(G)}
    syms = symbols_of(x, z)
    sub = {s: vals[name] if isinstance(vals[name], sp.Expr) else sp.Rational(vals[name])
           for name, s in syms.items()}
    with mpmath.workdps(40):
        xs, zs = (mpmath.mpf(str(e.evalf(40, subs=sub))) for e in (x, z))
    xr, zr = irvine_reference(*case)
    with mpmath.workdps(80):
        assert abs(xs - xr) <= mpmath.mpf("1e-30") * (abs(xr) + abs(zr))
        assert abs(zs - zr) <= mpmath.mpf("1e-30") * (abs(xr) + abs(zr))


def test_irvine_partials_are_symmetric_for_positive_Fx():
    """``dx/dFz = dz/dFx`` exactly (eq. 2 derives from a complementary energy), once ``Fx > 0``
    is known to SymPy: the symbols are only ``real`` and the derivative of ``asinh(Fz/Fx)``
    carries ``|Fx|``."""
    P = symbolic.irvine_partials()
    assert P.shape == (2, 3)
    Fx = symbols_of(P)["F_x"]
    Fp = sp.Symbol("F_x_pos", positive=True)
    assert sp.simplify((P[0, 1] - P[1, 0]).subs(Fx, Fp)) == 0


@pytest.mark.parametrize("case", irvine_cases(22, 10))
def test_irvine_partials_match_reference_analytic_partials(case):
    """SymPy's partials (substituted at 40 digits) equal the partials written in REFERENCE.md
    (an independent derivation) at 80 digits, to 1e-30 of the row's scale."""
    Fx, Fz, L0, EA, mu = case
    P = symbolic.irvine_partials()
    with mpmath.workdps(60):
        w = mpmath.mpf(mu) * mpmath.mpf(G)
    got = numeric(P, {"F_x": Fx, "F_z": Fz, "L_0": L0, "EA": EA, "w": w})
    ref = np.array(irvine_partials_reference(*case).tolist(), dtype=object)
    f = abs(Fx) + abs(Fz) + mu * G * L0
    assert_rows_close(got, ref, [f, f, L0], mpmath.mpf("1e-30"), "irvine_partials")


# ----------------------------------------------------------------------------- paper blocks

SHAPES = {"A'": (2, 1), "B1": (2, 6), "B2": (1, 6), "C1": (2, 1), "C2": (2, 1), "C3": (2, 1),
          "C1^alpha": (1, 1), "C1^s": (6, 1), "C2^s": (6, 1), "C3^s": (6, 1), "B^s": (6, 6)}


@pytest.mark.parametrize("tau_beta", [False, True])
def test_paper_blocks_have_the_documented_shapes(tau_beta):
    pb = symbolic.paper_blocks(tau_beta=tau_beta)
    assert {k: v.shape for k, v in pb.items()} == SHAPES
    assert all(isinstance(v, sp.MatrixBase) for v in pb.values())


def test_paper_blocks_symbolic_statements():
    """Statements of section II that hold identically, per cable (``u = (cos a, sin a, 0)``
    the cable plane's horizontal direction, ``u_perp = (-sin a, cos a, 0)``):

    * ``C1^s = (u, r x u)``, ``C2^s = (e_z, r x e_z)`` (Fx, Fz parameterisation);
    * in (tau, beta): ``C1^s = (n, r x n)``, ``n = cos(beta) u + sin(beta) e_z`` (eq. 5), hence
      ``C1^s cos(beta) + C2^s sin(beta)`` of the (Fx, Fz) blocks is it: ``V U = J``;
    * ``C3^s`` has a zero third row (horizontal lines) in both parameterisations;
    * ``B^s`` is zero in its translation columns and its force rows, and its moment rows are
      ``(e_k x r) x f`` (the arms turn with the platform); eq. 7 prints ``0_{6x6}``;
    * ``B1 = -[(u, r x u); (e_z, r x e_z)]``, ``B2 = (u_perp, r x u_perp)``,
      ``C1^alpha = -(d . u)``, ``C3 = -(d . u_perp, 0)``.
    """
    pb = symbolic.paper_blocks()
    pt = symbolic.paper_blocks(tau_beta=True)
    s = symbols_of(*pb.values(), *pt.values())
    a, beta, tau = s["alpha"], s["beta"], s["tau"]
    r = sp.Matrix([s["r_x"], s["r_y"], s["r_z"]])
    d = sp.Matrix([s["d_x"], s["d_y"], sp.Symbol("d_z", real=True)])  # d_z appears in none
    u = sp.Matrix([sp.cos(a), sp.sin(a), 0])
    up = sp.Matrix([-sp.sin(a), sp.cos(a), 0])
    ez = sp.Matrix([0, 0, 1])
    nvec = sp.cos(beta) * u + sp.sin(beta) * ez

    def plucker(v):
        return sp.Matrix.vstack(v, r.cross(v))

    def zero(M):
        return sp.simplify(sp.Matrix(M)) == sp.zeros(*sp.Matrix(M).shape)

    assert zero(pb["C1^s"] - plucker(u))
    assert zero(pb["C2^s"] - plucker(ez))
    assert zero(pt["C1^s"] - plucker(nvec))
    assert zero(pb["C1^s"] * sp.cos(beta) + pb["C2^s"] * sp.sin(beta) - pt["C1^s"])
    assert pb["C3^s"][2] == 0 and pt["C3^s"][2] == 0
    Fx, Fz = s["F_x"], s["F_z"]
    f = sp.Matrix([Fx * sp.cos(a), Fx * sp.sin(a), Fz])
    Bs = pb["B^s"]
    assert Bs[:, :3] == sp.zeros(6, 3) and Bs[:3, :] == sp.zeros(3, 6)
    for k in range(3):
        e = sp.Matrix([int(k == 0), int(k == 1), int(k == 2)])
        assert zero(Bs[3:, 3 + k] - e.cross(r).cross(f))
    assert any(e != 0 for e in Bs[3:, 3:])
    assert zero(pb["B1"] + sp.Matrix.vstack(plucker(u).T, plucker(ez).T))
    assert zero(pb["B2"] - plucker(up).T)
    assert zero(pb["C1^alpha"] + sp.Matrix([[d.dot(u)]]))
    assert zero(pb["C3"] + sp.Matrix([d.dot(up), 0]))
    # tau-beta C2^s, C3^s: Plücker lines through B, perpendicular to n and to each other
    for key in ("C2^s", "C3^s"):
        v = pt[key][:3, 0]
        assert sp.simplify(v.dot(nvec)) == 0
        assert zero(pt[key][3:, 0] - r.cross(v))
    assert sp.simplify(pt["C2^s"][:3, 0].dot(pt["C3^s"][:3, 0])) == 0
    assert tau in pt["C2^s"].free_symbols


def _exact_mp(x):
    """An exact datum (a Fraction, as sagedu.numbers keeps g = 9.81) at the working precision."""
    from fractions import Fraction

    f = Fraction(x)
    return mpmath.mpf(f.numerator) / f.denominator


def cable_values(robot, q, i, Fx, Fz, L0, alpha, dps=40):
    """The numbers to substitute into paper_blocks for cable ``i``: geometry computed here at
    ``dps`` digits from the definitions, ``w = mu g`` exactly, ``tau``, ``beta`` at ``dps``."""
    with mpmath.workdps(dps):
        R = rotation(*to_mp(q)[3:], lib=mpmath)
        b = to_mp(robot.B[i]) - to_mp(robot.center_of_mass)  # exactly, then rounded once
        r = R @ b
        dvec = to_mp(q[:3]) + r - to_mp(robot.A[i])
        w = mpmath.mpf(robot.mu[i]) * _exact_mp(robot.exact["g"])
        vals = {"F_x": float(Fx[i]), "F_z": float(Fz[i]), "L_0": float(L0[i]),
                "EA": float(robot.EA[i]), "w": w,
                "alpha": float(alpha[i]),
                "tau": mpmath.hypot(Fx[i], Fz[i]), "beta": mpmath.atan2(Fz[i], Fx[i])}
        for k, c in enumerate("xyz"):
            vals[f"d_{c}"] = dvec[k]
            vals[f"r_{c}"] = r[k]
    return vals


ROW_GROUPS = {
    # rows of one cable: (blocks side by side, in the column order W, L0, p1, p2, alpha)
    "E_I": ("B1", "A'", "C1", "C2", "C3"),
    "E_alpha": ("B2", "C1^alpha"),
    "E_s": ("C1^s", "C2^s", "C3^s"),
}


def per_cable_rows(kb, i):
    """Cable i's pieces of the robot's blocks, grouped by equation rows as in ROW_GROUPS
    (``B^s`` is a sum over cables: compared apart)."""
    rows = slice(2 * i, 2 * i + 2)
    col = slice(i, i + 1)
    return {
        "E_I": np.hstack([kb["B1"][rows], kb["A'"][rows, col], kb["C1"][rows, col],
                          kb["C2"][rows, col], kb["C3"][rows, col]]),
        "E_alpha": np.hstack([kb["B2"][i:i + 1], kb["C1^alpha"][i:i + 1, col]]),
        "E_s": np.hstack([kb["C1^s"][:, col], kb["C2^s"][:, col], kb["C3^s"][:, col]]),
    }


def check_paper_blocks_equal_kinematic_blocks(seed, tau_beta, backend):
    """paper_blocks, substituted cable by cable, equal kinematic_blocks: each cable's rows and
    columns, the zero off-diagonal parts of the per-cable blocks, and ``B^s`` = the sum of
    the cables' ``B^s``.

    Compared row by row over all of a cable's blocks, in units of each unknown's size
    (``L0``, the force scale, 1 for twists and angles): the printed partials of eq. 2 cancel
    (``dz/dFz = L0/EA + (Fz/r1 - v/r2)/w`` of a taut cable loses ~5 digits in float64), so an
    entry alone is not accurate to its own size, only to its row's. Tolerance: 1e-12
    (float) or 1e-25 (mpmath at 30 digits) of the row's largest scaled entry. The angles
    ``alpha`` are the pose's own plus up to 0.1 rad (as in FK iterates), so that
    ``C3 = -(d . u_perp)`` is not a cancellation to zero."""
    rng = np.random.default_rng(seed)
    robot = random_robot(rng, int(rng.integers(3, 7)))
    q = random_pose_coordinates(rng)
    n = robot.n
    L0 = rng.uniform(5, 15, n)
    Fx = np.exp(rng.uniform(0, np.log(1e3), n))
    Fz = rng.uniform(-1e3, 5e2, n)
    alpha = sagedu.cable_angles(robot, q) + rng.uniform(-0.1, 0.1, n)
    pb = symbolic.paper_blocks(tau_beta=tau_beta)
    if backend == "float":
        kb = sagedu.kinematic_blocks(robot, q, L0, Fx, Fz, alpha=alpha, tau_beta=tau_beta)
        rtol = 1e-12
    else:
        with mpmath.workdps(30):
            kb = sagedu.kinematic_blocks(robot, to_mp(q), to_mp(L0), to_mp(Fx), to_mp(Fz),
                                         alpha=to_mp(alpha), tau_beta=tau_beta)
        rtol = mpmath.mpf("1e-25")
    Bs = None
    for i in range(n):
        vals = cable_values(robot, q, i, Fx, Fz, L0, alpha)
        force = float(np.hypot(Fx[i], Fz[i]))
        p_scale = [force, 1.0] if tau_beta else [force, force]
        col_scale = {"B1": [1.0] * 6, "A'": [L0[i]], "C1": p_scale[:1], "C2": p_scale[1:],
                     "C3": [1.0], "B2": [1.0] * 6, "C1^alpha": [1.0], "C1^s": p_scale[:1],
                     "C2^s": p_scale[1:], "C3^s": [1.0]}
        mine = per_cable_rows(kb, i)
        for group, keys in ROW_GROUPS.items():
            ref = numeric(sp.Matrix.hstack(*(pb[k] for k in keys)), vals)
            got = mine[group] if backend == "mpmath" else np.asarray(mine[group], dtype=float)
            ref_cmp = ref if backend == "mpmath" else mp_to_float(ref)
            scale = np.concatenate([col_scale[k] for k in keys])
            assert_rows_close(got, ref_cmp, scale, rtol, f"{group} of cable {i + 1}")
        Bi = numeric(pb["B^s"], vals)
        with mpmath.workdps(40):
            Bs = Bi if Bs is None else Bs + Bi
    ref = Bs if backend == "mpmath" else mp_to_float(Bs)
    assert_rows_close(kb["B^s"], ref, np.ones(6), rtol, "B^s")
    # the parts of the per-cable blocks outside cable i's rows/columns are zero
    for key in ("A'", "C1", "C2", "C3"):
        M = np.array(kb[key], dtype=float)
        for i in range(n):
            M[2 * i:2 * i + 2, i] = 0
        assert np.all(M == 0), key
    M = np.array(kb["C1^alpha"], dtype=float)
    assert np.all(M[~np.eye(n, dtype=bool)] == 0)


@pytest.mark.parametrize("backend", ["float", "mpmath"])
@pytest.mark.parametrize("tau_beta", [False, True])
@pytest.mark.parametrize("seed", range(2))
def test_paper_blocks_substituted_equal_kinematic_blocks(seed, tau_beta, backend):
    check_paper_blocks_equal_kinematic_blocks(seed, tau_beta, backend)


@settings(max_examples=10)
@given(st.integers(0, 2**32 - 1), st.booleans())
def test_paper_blocks_substituted_equal_kinematic_blocks_hypothesis(seed, tau_beta):
    check_paper_blocks_equal_kinematic_blocks(seed, tau_beta, "float")


# ----------------------------------------------------------------------------- kernels


def one_cable_point(seed):
    """Values of every argument of the X-family kernels for one random cable."""
    rng = np.random.default_rng(seed)
    robot = random_robot(rng, 3)
    q = random_pose_coordinates(rng)
    vals = {"L_0": float(rng.uniform(5, 15)), "F_x": float(np.exp(rng.uniform(0, 6))),
            "F_z": float(rng.uniform(-500, 300)), "alpha": float(rng.uniform(-3, 3))}
    for name, v in zip(("x_g", "y_g", "z_g", "roll", "pitch", "yaw"), q, strict=True):
        vals[name] = float(v)
    for k, c in enumerate("xyz"):
        vals[f"A_{c}"] = float(robot.A[0, k])
        vals[f"b_{c}"] = float(robot.B[0, k])
    vals["EA"] = float(robot.EA[0])
    vals["w"] = float(robot.mu[0] * G)
    return vals


@pytest.mark.parametrize("order", [1, 2])
def test_generated_kernels_equal_sympy_derivatives(order):
    """The generated (CSE'd, printed, cached) kernel of the X family equals SymPy's own
    derivatives of the 9 per-cable rows substituted with ``evalf``, in float64 (1e-12 of the
    row's scale: the printed partials lose a few digits) and with mpmath at 30 digits (1e-25);
    every derivative missing from the pattern is identically zero; the pattern is sorted
    (``j1 <= j2``)."""
    g, variables, constants = symbolic.cable_residual_X()
    k = symbolic.kernel("X", order)
    assert k.variables == symbolic.VARS_X
    assert k.arguments == tuple(str(a) for a in (*variables, *constants))
    vals = one_cable_point(5 + order)
    args = [vals[a] for a in k.arguments]
    pattern = {p: m for m, p in enumerate(k.pattern)}
    fl = k(get_backend("float"), *[np.array([a]) for a in args])
    with mpmath.workdps(30):
        mp = k(get_backend("mpmath"), *[to_mp([a]) for a in args])
    nv = len(variables)
    combos = list(itertools.combinations_with_replacement(range(nv), order))
    exprs, index = [], []
    for i in range(9):
        for js in combos:
            e = g[i]
            for j in js:
                e = sp.diff(e, variables[j])
            if (i, *js) in pattern:
                exprs.append(e)
                index.append((i, *js))
            else:
                assert e == 0 or sp.simplify(e) == 0, f"derivative {(i, *js)} missing"
    ref = numeric(sp.Matrix([exprs]), vals, dps=40)[0]
    got_f = np.array([float(np.ravel(fl[pattern[p]])[0]) for p in index])
    got_m = [np.ravel(np.asarray(mp[pattern[p]], dtype=object))[0] for p in index]
    # group by row for row-relative scales
    for row in range(9):
        sel = [m for m, p in enumerate(index) if p[0] == row]
        if not sel:
            continue
        scale = max(abs(float(ref[m])) for m in sel)
        for m in sel:
            assert abs(got_f[m] - float(ref[m])) <= 1e-12 * scale, index[m]
            with mpmath.workdps(40):
                assert abs(mpmath.mpf(got_m[m]) - ref[m]) <= mpmath.mpf("1e-25") * scale, index[m]
    assert all(p[1:] == tuple(sorted(p[1:])) for p in k.pattern)


def test_kernels_regenerate_identically_in_an_empty_cache(tmp_path):
    """A fresh cache (``SAGEDU_CACHE``) regenerates the kernel sources from SymPy; they must be
    byte-identical to the cached ones and give the same Jacobian, bit for bit (two
    subprocesses, about 2 s)."""
    code = (
        "import numpy as np, sagedu\n"
        "from sagedu import symbolic\n"
        "r = sagedu.model.robots.marionet_crane()\n"
        "J = sagedu.ik_jacobian(r, [1.196, 11.83, 2, 0, 0, 0], np.full(6, 10.), "
        "np.full(6, 100.), np.full(6, -50.))\n"
        "print(repr(J.tolist()))\n"
        "print(symbolic.kernel('X', 1).kernel.source)\n"
    )
    env = dict(os.environ, SAGEDU_CACHE=str(tmp_path / "fresh"))
    fresh = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True).stdout
    warm = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout
    assert fresh == warm
    assert any((tmp_path / "fresh").iterdir())

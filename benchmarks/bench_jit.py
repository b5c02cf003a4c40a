"""Speed of the compiled float64 path (issue 9), against baselines measured in this process.

Run: ``python benchmarks/bench_jit.py [--quick] [--first-compile] [--damping]``.

Every ratio is of two timings taken here, interleaved (each repetition runs every contender
once, in turn) and summarised by medians. Baselines:

* the numpy path of sagedu itself (``sagedu.compiled.use(False)``, what ``SAGEDU_JIT=0`` runs);
* what a user would write instead: a compact numpy residual of the IK of eq. 2 and eq. 4 with
  its analytic Jacobian (both written below, independently of sagedu) under
  ``scipy.optimize.root(method="hybr")``, and the same with hybr's finite differences.

``--first-compile`` also times a process with an empty kernel cache (SymPy derivation and numba
compilation, what the first use after installation costs). ``--damping`` runs the study of
Newton's damping over warm starts at several distances from a fold, on both presets.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np


def interleaved(fns, repeat: int = 15, number: int = 20) -> list[float]:
    """Median time per call of each function, their runs interleaved."""
    runs = [[] for _ in fns]
    for _ in range(repeat):
        for j, fn in enumerate(fns):
            t = time.perf_counter()
            for _ in range(number):
                fn()
            runs[j].append((time.perf_counter() - t) / number)
    return [statistics.median(r) for r in runs]


# ------------------------------------------------------------------ independent IK model
class CompactIK:
    """The IK of a suspended robot at a pose with R = I: unknowns (L0, Fx, Fz) per cable,
    residual (x_i, z_i of the plain eq. 2 minus the geometry; then the 6 statics) and its
    analytic Jacobian, written from the equations (not from sagedu)."""

    def __init__(self, A, B, EA, mu, g, mass, p):
        d = p + B - A
        self.xr = np.hypot(d[:, 0], d[:, 1])
        self.dz = d[:, 2]
        self.c, self.s = d[:, 0] / self.xr, d[:, 1] / self.xr
        self.r = B
        self.EA, self.w, self.W = EA, mu * g, mass * g
        self.n = len(A)

    def fun_jac(self, u):
        n, EA, w = self.n, self.EA, self.w
        L0, Fx, Fz = u[:n], u[n:2 * n], u[2 * n:]
        v = Fz - w * L0
        r1, r2 = np.hypot(Fx, Fz), np.hypot(Fx, v)
        D = np.arcsinh(Fz / Fx) - np.arcsinh(v / Fx)
        x = Fx * L0 / EA + Fx / w * D
        z = Fz * L0 / EA - w * L0 ** 2 / (2 * EA) + (r1 - r2) / w
        f = np.stack([Fx * self.c, Fx * self.s, Fz])          # (3, n)
        m = np.cross(self.r, f.T).T                            # (3, n)
        F = np.concatenate([x - self.xr, z - self.dz, f.sum(1) + [0, 0, self.W], m.sum(1)])
        J = np.zeros((2 * n + 6, 3 * n))
        i = np.arange(n)
        J[i, i] = Fx / EA + Fx / r2
        J[i, n + i] = L0 / EA + D / w - (Fz / r1 - v / r2) / w
        J[i, 2 * n + i] = Fx / w * (1 / r1 - 1 / r2)
        J[n + i, i] = Fz / EA - w * L0 / EA + v / r2
        J[n + i, n + i] = Fx / w * (1 / r1 - 1 / r2)
        J[n + i, 2 * n + i] = L0 / EA + (Fz / r1 - v / r2) / w
        dfx = np.stack([self.c, self.s, 0 * Fx])               # df/dFx
        dfz = np.stack([0 * Fx, 0 * Fx, 1 + 0 * Fx])           # df/dFz
        J[2 * n:2 * n + 3, n:2 * n] = dfx
        J[2 * n:2 * n + 3, 2 * n:] = dfz
        J[2 * n + 3:, n:2 * n] = np.cross(self.r, dfx.T).T
        J[2 * n + 3:, 2 * n:] = np.cross(self.r, dfz.T).T
        return F, J

    def fun(self, u):
        return self.fun_jac(u)[0]


def compact_state(sol):
    """sagedu's unknowns (L0, Fx, Fz) in the compact model's order (the same one)."""
    return np.array(sol.u, dtype=float)


# ------------------------------------------------------------------ sections
def bench_kernels(sd, jit, rows):
    rob = sd.robots.marionet_crane()
    S = sd.ik_solutions(rob, sd.Pose([1.196, 11.83, 2.0]), seed=0)[0].system
    u = sd.ik_solutions(rob, sd.Pose([1.196, 11.83, 2.0]), seed=0)[0].u.copy()

    def numpy_path():
        with jit.use(False):
            S.residual(u)
            S.jacobian(u)

    t_jit, t_np = interleaved([lambda: jit.residual_jacobian(S, u), numpy_path],
                              repeat=15, number=50)
    rows.append(("residual + Jacobian (18 x 18), MARIONET-CRANE", f"{t_jit * 1e6:.1f} us",
                 f"x{t_np / t_jit:.0f} vs numpy path ({t_np * 1e6:.0f} us)",
                 "targets <= 10 us, >= x30"))
    t_r, = interleaved([lambda: S.residual(u)], repeat=15, number=50)
    rows.append(("  System.residual alone (compiled, via the System method)",
                 f"{t_r * 1e6:.1f} us", "", ""))
    cf_args = (np.abs(rob.A[:, 0] - 1.196) + 1.0, -np.abs(rob.A[:, 2] - 2.0), rob.A[:, 2] * 1.1,
               rob.EA, rob.mu)

    def cf_np():
        with jit.use(False):
            sd.cable_forces(*cf_args)

    t_cf, t_cf_np = interleaved([lambda: sd.cable_forces(*cf_args), cf_np], repeat=9,
                                number=20)
    rows.append((f"cable_forces, {rob.n} cables", f"{t_cf * 1e6:.1f} us",
                 f"x{t_cf_np / t_cf:.0f} vs numpy path ({t_cf_np * 1e6:.0f} us)", ""))


def bench_newton(sd, jit, rows):
    import scipy.optimize

    rob = sd.robots.marionet_crane()
    sols = sd.ik_solutions(rob, sd.Pose([1.196, 11.83, 2.0]), seed=0)
    p = np.array([1.197, 11.83, 2.0])
    model = CompactIK(rob.A, rob.B_rel, rob.EA, rob.mu, rob.g, rob.mass, p)
    for k, sol in enumerate(sols):
        S = sol.system.with_values(x=1.197)
        u0 = sol.u.copy()
        res = sd.newton(S, u0, tol=1e-12)
        hy = scipy.optimize.root(model.fun_jac, compact_state(sol), jac=True, method="hybr",
                                 options={"xtol": 1e-12})
        fd = scipy.optimize.root(model.fun, compact_state(sol), method="hybr",
                                 options={"xtol": 1e-12})
        scale = S.unknown_scale(res.u)
        same = float(np.max(np.abs(hy.x - res.u) / scale))
        same_fd = float(np.max(np.abs(fd.x - res.u) / scale))

        def np_newton(S=S, u0=u0):
            with jit.use(False):
                sd.newton(S, u0, tol=1e-12)

        nat = sd.newton(S, u0, tol=1e-12, damping="natural")
        t_n, t_h, t_fd, t_np, t_nat = interleaved(
            [lambda S=S, u0=u0: sd.newton(S, u0, tol=1e-12),
             lambda u0=u0: scipy.optimize.root(model.fun_jac, u0, jac=True, method="hybr",
                                               options={"xtol": 1e-12}),
             lambda u0=u0: scipy.optimize.root(model.fun, u0, method="hybr",
                                               options={"xtol": 1e-12}),
             np_newton,
             lambda S=S, u0=u0: sd.newton(S, u0, tol=1e-12, damping="natural")],
            repeat=9, number=3)
        rows.append((f"warm IK Newton 1.196 -> 1.197, solution {k + 1} ({res.iterations} it.)",
                     f"{t_n * 1e6:.0f} us",
                     f"x{t_h / t_n:.1f} vs hybr+J ({t_h * 1e6:.0f} us, {hy.nfev} evals)",
                     f"target >= x20; same root: {same:.1e}"))
        rows.append(("", "", f"x{t_fd / t_n:.1f} vs hybr FD ({t_fd * 1e6:.0f} us)",
                     f"same root: {same_fd:.1e}"))
        rows.append(("", "", f"x{t_np / t_n:.0f} vs numpy path ({t_np * 1e3:.2f} ms)", ""))
        rows.append((f"  same with damping='natural' ({nat.iterations} it.)",
                     f"{t_nat * 1e6:.0f} us", f"x{t_h / t_nat:.1f} vs hybr+J", ""))


def bench_searches(sd, jit, rows, quick):
    rob = sd.robots.marionet_crane()
    pose = sd.Pose([1.196, 11.83, 2.0])
    sd.ik_solutions(rob, pose, max_length=math.inf, seed=0)
    times = []
    for _ in range(3):
        t = time.perf_counter()
        full = sd.ik_solutions(rob, pose, max_length=math.inf, seed=0)
        times.append(time.perf_counter() - t)
    t_ik = statistics.median(times)
    with jit.use(False):
        t = time.perf_counter()
        ref = sd.ik_solutions(rob, pose, max_length=math.inf, seed=0)
        t_ik_np = time.perf_counter() - t
    rows.append(("ik_solutions MARIONET-CRANE, no length limit", f"{t_ik:.2f} s",
                 f"{len(full)} solutions, {full.starts} starts; numpy path {t_ik_np:.1f} s "
                 f"({len(ref)} solutions)", "target <= 0.5 s"))

    cog = sd.robots.cogiro()
    ik = sd.ik_solutions(cog, sd.Pose([1.0, 0.0, 2.0]), max_length=math.inf, patience=40)
    L0 = min(ik, key=lambda s: float(np.max(s.L0))).L0
    sd.fk_solutions(cog, L0, max_starts=6, patience=6)
    n_starts = 60 if quick else 200
    fk = sd.fk_solutions(cog, L0, max_starts=n_starts, patience=n_starts)
    rate = fk.starts / fk.seconds
    with jit.use(False):
        fk0 = sd.fk_solutions(cog, L0, max_starts=20, patience=20)
    rate0 = fk0.starts / fk0.seconds
    # the complete search of section IV (sagedu.fk_search: chunked, batched starts), what the
    # CLI's `sagedu fk` runs, at the preset's IK lengths
    from sagedu.paper import COGIRO_L0

    n_full = 500 if quick else 2000
    full_fk = sd.fk_search(cog, list(COGIRO_L0), max_starts=n_full, hop=False)
    rows.append(("COGIRO fk_search (complete search)",
                 f"{full_fk.starts / full_fk.seconds:.0f} starts/s",
                 f"{len(full_fk)} solutions in {full_fk.starts} starts, {full_fk.seconds:.1f} s",
                 "target >= 100"))
    rows.append(("COGIRO FK search (fk_solutions)", f"{rate:.0f} starts/s",
                 f"x{rate / rate0:.0f} vs numpy path ({rate0:.1f} starts/s); "
                 f"{len(fk)} solutions in {fk.starts} starts", "target >= 100"))
    where = {}
    import cProfile
    import pstats

    pr = cProfile.Profile()
    pr.enable()
    sd.fk_solutions(cog, L0, max_starts=40, patience=40)
    pr.disable()
    st = pstats.Stats(pr)
    for (_, _, name), v in st.stats.items():
        if name in ("_homotopy_fk_start", "_direct_fk_start", "_finish", "_homotopy",
                    "_ik_start_at", "certify", "newton"):
            where[name] = where.get(name, 0.0) + v[3]
    total = sum(v[2] for v in st.stats.values())
    rows.append(("  where the FK search time goes (profiled, cumulative)", "",
                 ", ".join(f"{k} {v:.2f} s" for k, v in sorted(where.items())),
                 f"total {total:.2f} s"))


def bench_arclength(sd, jit, rows):
    """The marginal cost of a step: branches of 20 and 60 steps, interleaved; the difference
    of their fastest runs over 40 steps (the branch's set-up, a Newton and the first point,
    cancels; minima, since a branch lasts milliseconds and a loaded machine's pauses are as
    long)."""
    from sagedu.continuation import follow_arclength

    rob = sd.robots.marionet_crane()
    sol = sd.ik_solutions(rob, sd.Pose([1.196, 11.83, 2.0]), seed=0)[0]
    S = sol.system

    def branch(k):
        b = follow_arclength(S, sol.u, "x", h=0.002, h_max=0.002, max_steps=k,
                             bounds=(1.1, 1.3))
        assert len(b.points) == k + 1, b.stopped
        return b.seconds

    def marginal(flag, repeat):
        with jit.use(flag):
            branch(20)
            t20, t60 = [], []
            for _ in range(repeat):
                t20.append(branch(20))
                t60.append(branch(60))
        return (min(t60) - min(t20)) / 40, min(t60)

    t_jit, whole = marginal(True, 15)
    t_np, _ = marginal(False, 3)
    rows.append(("pseudo-arclength step, float64 (with diagnostics)", f"{t_jit * 1e6:.0f} us",
                 f"x{t_np / t_jit:.0f} vs numpy path ({t_np * 1e6:.0f} us); a 60-step branch "
                 f"{whole * 1e3:.1f} ms", "target <= 100 us"))


_LATENCY = r"""
import time, sys
c0, t0 = time.process_time(), time.perf_counter()
import sagedu as sd
c1, t1 = time.process_time(), time.perf_counter()
import numpy as np
rob = sd.robots.marionet_crane()
S = sd.ik_system(rob, sd.Pose([1.197, 11.83, 2.0]))
u = np.array(%s)
r = sd.newton(S, u)
c2, t2 = time.process_time(), time.perf_counter()
sols = sd.ik_solutions(rob, sd.Pose([1.196, 11.83, 2.0]), patience=30)
t3 = time.perf_counter()
print(json.dumps([t1 - t0, t2 - t1, t3 - t2, r.converged, len(sols), c1 - c0, c2 - c1]))
""".replace("import time, sys", "import time, sys, json")


def bench_latency(sd, rows, first_compile):
    sol = sd.ik_solutions(sd.robots.marionet_crane(), sd.Pose([1.196, 11.83, 2.0]), seed=0)[0]
    code = _LATENCY % (sol.u.tolist(),)
    env = dict(os.environ)

    def run(env):
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True)
        return json.loads(out.stdout.strip().splitlines()[-1])

    run(env)
    res = [run(env) for _ in range(3)]
    imp = statistics.median(r[0] for r in res)
    first = statistics.median(r[1] for r in res)
    ik = statistics.median(r[2] for r in res)
    # CPU time of the process beside the wall time: on 2 shared cores the wall time of a
    # new process is mostly waiting for a core (load above 2)
    cpu_imp = statistics.median(r[5] for r in res)
    cpu_first = statistics.median(r[6] for r in res)
    rows.append(("new process, warm cache: import sagedu", f"{imp:.2f} s",
                 f"CPU {cpu_imp:.2f} s", "target < 2 s"))
    rows.append(("  then the first Newton result (numba import + cache load)", f"{first:.2f} s",
                 f"CPU {cpu_first:.2f} s; then ik_solutions {ik:.2f} s", "target <= 1 s"))
    numba_imp = subprocess.run([sys.executable, "-c", "import time; t = time.perf_counter(); "
                                "c = time.process_time(); import numba; "
                                "print(time.perf_counter() - t, time.process_time() - c)"],
                               capture_output=True, text=True, check=True)
    wall, cpu = map(float, numba_imp.stdout.split())
    rows.append(("  of which: import numba alone", f"{wall:.2f} s", f"CPU {cpu:.2f} s", ""))
    res0 = [run(dict(env, SAGEDU_JIT="0")) for _ in range(3)]
    rows.append(("  same with SAGEDU_JIT=0 (numpy path)",
                 f"{statistics.median(r[1] for r in res0):.2f} s",
                 f"then ik_solutions {statistics.median(r[2] for r in res0):.2f} s", ""))
    if first_compile:
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            r = run(dict(env, SAGEDU_CACHE=tmp))
            total = time.perf_counter() - t
        rows.append(("first use after installation (empty cache: SymPy + numba)",
                     f"{r[1]:.0f} s to the first Newton", f"process total {total:.0f} s", ""))


def bench_damping(sd, rows):
    """Warm starts towards and past a fold: each damping's iterations, and whether it reached
    the root of the start's branch (followed in 400 small natural-damped steps; past the fold
    that path ends, and any root reached is another one)."""
    from sagedu.continuation import follow_arclength

    cases = []
    rob = sd.robots.marionet_crane()
    cases.append(("MARIONET-CRANE", sd.ik_solutions(rob, sd.Pose([1.196, 11.83, 2.0]), seed=0)))
    cog = sd.robots.cogiro()
    cases.append(("COGIRO", sd.ik_solutions(cog, sd.Pose([1.0, 0.0, 2.0]),
                                            max_length=math.inf, patience=40)))
    out = []
    from sagedu.solvers import DAMPINGS

    tally = {d: {"same": 0, "other": 0, "fails": 0, "it": []} for d in DAMPINGS}
    for name, sols in cases:
        for k, sol in enumerate(sols):
            S = sol.system
            x0 = float(S.q[0])
            folds = []
            for direction in (-1, 1):
                br = follow_arclength(S, sol.u, "x", direction=direction, h=0.002, h_max=0.01,
                                      max_folds=1, max_steps=300, bounds=(x0 - 0.3, x0 + 0.3))
                folds += [f.parameter for f in br.folds]
            for xf in sorted(set(folds), key=lambda v: abs(v - x0))[:1]:
                dist = xf - x0
                for frac in (0.1, 0.5, 0.9, 0.99, 2.0, 3.0, 5.0):
                    xt = x0 + frac * dist
                    St = S.with_values(x=xt)
                    u = sol.u
                    for xs in np.linspace(x0, xt, 401)[1:]:
                        r = sd.newton(S.with_values(x=float(xs)), u, damping="natural")
                        if not r.converged:
                            u = None
                            break
                        u = r.u
                    row = [name, k + 1, f"{dist:+.4f}", frac]
                    for damping in DAMPINGS:
                        r = sd.newton(St, sol.u, damping=damping)
                        if not r.converged:
                            tally[damping]["fails"] += 1
                            row.append("fails")
                            continue
                        same = u is not None and float(
                            np.max(np.abs(r.u - u) / St.unknown_scale(u))) < 1e-6
                        tally[damping]["same" if same else "other"] += 1
                        tally[damping]["it"].append(r.iterations)
                        row.append(f"{r.iterations:>3} it" + ("" if same else " OTHER ROOT"))
                    out.append(row)
    print("\nNewton damping, warm start from a solution towards its nearest fold in x (frac of "
          "the distance to the fold; > 1: past it, where the branch has no root):")
    print(f"{'robot':<15} {'sol':>3} {'fold dist':>10} {'frac':>5}  "
          + "".join(f"{d:<18}" for d in DAMPINGS))
    for r in out:
        print(f"{r[0]:<15} {r[1]:>3} {r[2]:>10} {r[3]:>5}  " + "".join(f"{c:<18}" for c in r[4:]))
    for d, t in tally.items():
        print(f"{d:>9}: same root {t['same']}, another root {t['other']}, fails {t['fails']}, "
              f"median iterations {statistics.median(t['it']) if t['it'] else math.nan}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter FK search")
    ap.add_argument("--first-compile", action="store_true",
                    help="also time a process with an empty cache")
    ap.add_argument("--damping", action="store_true", help="the Newton damping study")
    ap.add_argument("--only", default="", help="comma-separated sections to run")
    args = ap.parse_args(argv)

    import sagedu as sd
    import sagedu.compiled as jit

    if not jit.enabled():
        print("the compiled path is off (numba missing or SAGEDU_JIT=0): nothing to compare")
        return 1
    rows = []
    only = set(filter(None, args.only.split(",")))

    def want(s):
        return not only or s in only

    if want("kernels"):
        bench_kernels(sd, jit, rows)
    if want("newton"):
        bench_newton(sd, jit, rows)
    if want("searches"):
        bench_searches(sd, jit, rows, args.quick)
    if want("arclength"):
        bench_arclength(sd, jit, rows)
    if want("latency"):
        bench_latency(sd, rows, args.first_compile)
    width = max((len(r[0]) for r in rows), default=0)
    for r in rows:
        print(f"{r[0]:<{width}}  {r[1]:>16}  {r[2]:<48}  {r[3]}")
    if args.damping:
        bench_damping(sd, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

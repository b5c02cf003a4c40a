"""Speed of the solvers, certificates, searches and fold location (issues 3 and 4).

Run: ``python benchmarks/bench_solvers.py [--quick]``. Every number is measured in this one
process; where a target is a ratio, the baseline runs here too. Absolute times are reported
next to a same-process baseline (one float64 IK residual evaluation) so that a slower machine
shows up as such. Exit status 1 if a ratio target is missed (absolute targets are reported
only: they depend on the machine).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import mpmath
import numpy as np


def best_of(fn, repeat: int = 5, number: int = 1) -> float:
    """Best time per call over ``repeat`` runs of ``number`` calls (seconds)."""
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t) / number)
    return best


def best_of_interleaved(fns, repeat: int = 9, number: int = 5) -> list[float]:
    """Best time per call of each function, their runs interleaved so that a change of the
    machine's speed during the measurement affects all of them alike."""
    best = [math.inf] * len(fns)
    for _ in range(repeat):
        for j, fn in enumerate(fns):
            t = time.perf_counter()
            for _ in range(number):
                fn()
            best[j] = min(best[j], (time.perf_counter() - t) / number)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the COGIRO FK search table")
    args = ap.parse_args(argv)

    import scipy.optimize

    import sagedu as sd
    from sagedu.continuation import follow_arclength
    from sagedu.paper import marionet_branches, reproduce

    rob = sd.robots.marionet_crane()
    pose = sd.Pose([1.196, 11.83, 2.0])
    sols = sd.ik_solutions(rob, pose, seed=0, patience=30)
    sol = sols[0]
    S = sol.system
    rng = np.random.default_rng(0)
    start = sol.u * (1 + 1e-4 * rng.standard_normal(len(sol.u)))
    rows = []
    failures = 0

    base = best_of(lambda: S.residual(start), repeat=5, number=200)
    rows.append(("one IK residual, float64 (baseline)", f"{base * 1e6:.0f} us", "", ""))

    # 1. warm-started Newton vs scipy hybr with a finite-difference Jacobian
    def hybr():
        r = scipy.optimize.root(lambda u: S.residual(u), start, method="hybr",
                                options={"xtol": 1e-12})
        return r

    r = hybr()
    assert r.success, r.message
    res = sd.newton(S, start, tol=1e-12)
    assert res.converged, res.message
    t_newton, t_hybr = best_of_interleaved(
        [lambda: sd.newton(S, start, tol=1e-12), hybr])
    ratio = t_hybr / t_newton
    ok = ratio >= 5
    failures += not ok
    rows.append((f"warm IK Newton to 1e-12 vs scipy hybr (FD Jacobian, {r.nfev} residuals)",
                 f"{t_newton * 1e3:.2f} ms vs {t_hybr * 1e3:.2f} ms", f"x{ratio:.1f}",
                 "target >= 5" + ("" if ok else "  MISSED")))

    # 1b. a slider step: the solution at x_g = 1.196 as the start at 1.190, next to the folds
    S6 = S.with_values(x=1.19)
    nat = sd.newton(S6, sol.u, damping="natural")
    r6 = scipy.optimize.root(lambda u: S6.residual(u), sol.u, method="hybr",
                             options={"xtol": 1e-12})
    if nat.converged and r6.success:
        t_nat, t_h6 = best_of_interleaved(
            [lambda: sd.newton(S6, sol.u, damping="natural"),
             lambda: scipy.optimize.root(lambda u: S6.residual(u), sol.u, method="hybr",
                                         options={"xtol": 1e-12})], repeat=5, number=2)
        res_damped = sd.newton(S6, sol.u)
        rows.append(("6 mm slider step: Newton (natural damping) vs hybr",
                     f"{t_nat * 1e3:.2f} ms vs {t_h6 * 1e3:.2f} ms", f"x{t_h6 / t_nat:.1f}",
                     f"{nat.iterations} iterations; residual damping: "
                     f"{'converged' if res_damped.converged else 'fails'}"))

    # 2. certificates
    t_cert = best_of(lambda: sd.certify(S, sol.u), repeat=5, number=3)
    rows.append(("Kantorovich certificate, 18 unknowns, float64 level",
                 f"{t_cert * 1e3:.1f} ms", f"{t_cert / base:.0f} residuals",
                 "target 20 ms"))
    t_kr = best_of(lambda: sd.krawczyk(S, sol.u), repeat=5, number=3)
    rows.append(("Krawczyk test, same point", f"{t_kr * 1e3:.1f} ms",
                 f"{t_kr / base:.0f} residuals", ""))
    t50 = best_of(lambda: sd.certified_solution(S, sol.u, 50), repeat=3)
    rows.append(("50-digit certified solution (polish + certificate)", f"{t50 * 1e3:.0f} ms",
                 f"{t50 / base:.0f} residuals", "target 500 ms"))

    # 3. the all-solutions IK search
    t = time.perf_counter()
    full = sd.ik_solutions(rob, pose, max_length=math.inf, seed=0)
    t_search = time.perf_counter() - t
    rows.append(("MARIONET all-solutions IK search (no length limit)",
                 f"{t_search:.1f} s", f"{len(full)} solutions, {full.starts} starts",
                 "target 5 s"))

    # 4. fold location, arclength step
    branch = follow_arclength(S, sol.u, "x", h=0.01, max_folds=1, bounds=(1.1, 1.3))
    k = branch.folds[0].index
    t = time.perf_counter()
    fold = sd.locate_fold(branch.system_at(k), branch.points[k].u, "x", dps=40)
    t_fold = time.perf_counter() - t
    rows.append(("MARIONET fold to 30+ digits, certified", f"{t_fold:.2f} s",
                 f"{fold.digits} digits", "target 3 s"))
    t_step = math.inf
    for _ in range(5):  # best of 5 runs of 40 steps (each run's time includes its set-up)
        b2 = follow_arclength(S, sol.u, "x", h=0.002, h_max=0.002, max_steps=40,
                              bounds=(1.1, 1.3))
        t_step = min(t_step, b2.seconds / max(1, len(b2.points) - 1))
    rows.append(("pseudo-arclength step, float64 (with diagnostics)",
                 f"{t_step * 1e6:.0f} us", f"{t_step / base:.0f} residuals", "target 1 ms"))

    t = time.perf_counter()
    reproduce(only="III")
    t_rep = time.perf_counter() - t
    rows.append(("sagedu reproduce --only III", f"{t_rep:.1f} s", "", "target 60 s"))
    _ = marionet_branches

    width = max(len(r[0]) for r in rows)
    for r in rows:
        print(f"{r[0]:<{width}}  {r[1]:>22}  {r[2]:>26}  {r[3]}")

    if not args.quick:
        cog = sd.robots.cogiro()
        ik = sd.ik_solutions(cog, sd.Pose([1.0, 0.0, 2.0]), max_length=math.inf, patience=40)
        normal = min(ik, key=lambda s: float(np.max(s.L0)))
        fk = sd.fk_solutions(cog, normal.L0, time_limit=120)
        print("\nCOGIRO FK search at the L0 of its IK at (1, 0, 2): solutions found against time")
        print(f"{'start':>6} {'seconds':>8} {'solutions':>9}")
        for s, sec, cnt in fk.history:
            print(f"{s:>6} {sec:8.1f} {cnt:>9}")
        print(f"total: {len(fk)} solutions, {fk.starts} starts, {fk.seconds:.0f} s, "
              f"stopped: {fk.stopped}; rejected: {fk.rejected}")
    _ = mpmath
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

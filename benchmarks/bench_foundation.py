"""Benchmark of the foundation: analytic Jacobians vs finite differences, and import time.

Run as ``python benchmarks/bench_foundation.py``. Prints a table and exits with status 1 if a
target is missed:

(a) MARIONET-CRANE, IK at the paper's pose (section III.A.2): one residual plus the analytic
    18 x 18 Jacobian (float64) against a forward finite-difference Jacobian of the same
    residual (3n + 1 = 19 residual calls). Target: finite differences at least 10 times
    slower, i.e. the symbolic Jacobian pays for itself.
(b) ``import sagedu`` in a fresh interpreter with a warm kernel cache (one warm-up run
    first), against ``import numpy`` as a baseline. Target: under 2 s.

Timings use ``time.perf_counter``; each figure is the best of several repeats (the median is
printed beside it), each repeat long enough (>= 0.2 s) for the timer's resolution not to
matter.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

import numpy as np

JACOBIAN_RATIO_TARGET = 10.0
IMPORT_TIME_TARGET = 2.0  # seconds


def per_call_interleaved(fns, repeats=7, min_time=0.2):
    """Best and median seconds per call of each of ``fns`` over ``repeats`` timed loops
    (each long enough for the timer's resolution), the loops of the functions alternating so
    that a change of the machine's speed during the measurement affects each alike."""
    numbers = []
    for fn in fns:
        fn()
        number = 1
        while True:
            t0 = time.perf_counter()
            for _ in range(number):
                fn()
            if time.perf_counter() - t0 >= min_time:
                break
            number *= 2
        numbers.append(number)
    times = [[] for _ in fns]
    for _ in range(repeats):
        for fn, number, ts in zip(fns, numbers, times, strict=True):
            t0 = time.perf_counter()
            for _ in range(number):
                fn()
            ts.append((time.perf_counter() - t0) / number)
    return [(min(ts), statistics.median(ts)) for ts in times]


def bench_jacobian():
    import sagedu

    robot = sagedu.robots.marionet_crane()
    n = robot.n
    pose = sagedu.Pose([1.196, 11.83, 2.0])
    q = pose.coordinates
    # a plausible state (not necessarily an IK solution: timing does not depend on it)
    L0 = np.linalg.norm(q[:3] + robot.B_rel - robot.A, axis=1) * 1.01
    Fx = np.full(n, 150.0)
    Fz = np.full(n, -160.0)
    y0 = np.concatenate([L0, Fx, Fz])

    def residual(y):
        return sagedu.ik_residual(robot, q, y[:n], y[n:2 * n], y[2 * n:])

    def analytic():
        r = sagedu.ik_residual(robot, q, L0, Fx, Fz)
        J = sagedu.ik_jacobian(robot, q, L0, Fx, Fz)
        return r, J

    h = 1e-7 * np.maximum(np.abs(y0), 1.0)

    def finite_differences():
        r = residual(y0)
        J = np.empty((r.size, y0.size))
        for j in range(y0.size):
            y = y0.copy()
            y[j] += h[j]
            J[:, j] = (residual(y) - r) / h[j]
        return r, J

    r, J = analytic()
    _, Jfd = finite_differences()
    assert J.shape == (3 * n, 3 * n) == Jfd.shape, J.shape
    scale = np.abs(J).max(axis=1, keepdims=True)
    agreement = float((np.abs(J - Jfd) / scale).max())

    (best_a, med_a), (best_f, med_f), (best_r, med_r) = per_call_interleaved(
        [analytic, finite_differences, lambda: residual(y0)])
    return {
        "residual": (best_r, med_r),
        "analytic": (best_a, med_a),
        "fd": (best_f, med_f),
        "ratio": best_f / best_a,
        "agreement": agreement,
    }


def wall(cmd, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times)


def bench_import(repeats=5):
    py = sys.executable
    warm = ("import numpy as np, sagedu\n"
            "r = sagedu.robots.marionet_crane()\n"
            "sagedu.ik_jacobian(r, [1.196, 11.83, 2, 0, 0, 0], np.full(6, 10.), "
            "np.full(6, 100.), np.full(6, -50.))\n")
    subprocess.run([py, "-c", warm], check=True, capture_output=True)  # warm kernel cache
    subprocess.run([py, "-c", "import sagedu"], check=True, capture_output=True)
    base = wall([py, "-c", "pass"], repeats)
    numpy = wall([py, "-c", "import numpy"], repeats)
    sagedu_t = wall([py, "-c", "import sagedu"], repeats)
    return {"python": base, "numpy": numpy, "sagedu": sagedu_t,
            "ratio": sagedu_t[0] / numpy[0]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="subprocess repeats for (b)")
    args = ap.parse_args(argv)

    jac = bench_jacobian()
    imp = bench_import(args.repeats)

    us = 1e6
    rows = [
        ("(a) ik_residual alone", f"{jac['residual'][0] * us:10.1f} us",
         f"{jac['residual'][1] * us:10.1f} us", ""),
        ("(a) residual + analytic Jacobian 18x18", f"{jac['analytic'][0] * us:10.1f} us",
         f"{jac['analytic'][1] * us:10.1f} us", ""),
        ("(a) forward-difference Jacobian (19 calls)", f"{jac['fd'][0] * us:10.1f} us",
         f"{jac['fd'][1] * us:10.1f} us", ""),
        ("(a) ratio FD / analytic", f"{jac['ratio']:10.2f} x", "",
         f">= {JACOBIAN_RATIO_TARGET:g}"),
        ("(b) python -c pass", f"{imp['python'][0]:10.3f} s", f"{imp['python'][1]:10.3f} s",
         ""),
        ("(b) python -c 'import numpy'", f"{imp['numpy'][0]:10.3f} s",
         f"{imp['numpy'][1]:10.3f} s", ""),
        ("(b) python -c 'import sagedu'", f"{imp['sagedu'][0]:10.3f} s",
         f"{imp['sagedu'][1]:10.3f} s", f"< {IMPORT_TIME_TARGET:g} s"),
        ("(b) ratio sagedu / numpy import", f"{imp['ratio']:10.2f} x", "", ""),
    ]
    w = max(len(r[0]) for r in rows)
    print(f"{'measure':<{w}}  {'best':>13}  {'median':>13}  target")
    print("-" * (w + 40))
    for name, best, med, target in rows:
        print(f"{name:<{w}}  {best:>13}  {med:>13}  {target}")
    print(f"\nanalytic vs forward-difference Jacobian: max row-relative difference "
          f"{jac['agreement']:.1e} (forward differences are accurate to ~1e-7)")

    failures = []
    if jac["ratio"] < JACOBIAN_RATIO_TARGET:
        failures.append(f"Jacobian ratio {jac['ratio']:.2f} < {JACOBIAN_RATIO_TARGET:g}")
    if imp["sagedu"][0] >= IMPORT_TIME_TARGET:
        failures.append(f"import time {imp['sagedu'][0]:.3f} s >= {IMPORT_TIME_TARGET:g} s")
    if jac["agreement"] > 1e-4:
        failures.append(f"analytic and FD Jacobians disagree ({jac['agreement']:.1e})")
    if failures:
        print("\nTARGET MISSED: " + "; ".join(failures))
        return 1
    print("\nall targets met")
    return 0


if __name__ == "__main__":
    sys.exit(main())

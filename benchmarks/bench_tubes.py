"""Speed of certified continuation in proved tubes (issue 21, item 1), against the float
continuation measured in the same run.

Run: ``python benchmarks/bench_tubes.py [--arb-steps N] [--cold]``.

MARIONET-CRANE branch 1 (the IK solution 1 at the paper's pose (1.196, 11.83, 2), followed
along x, as :func:`sagedu.paper.marionet_branches` sets it up) from x = 1.196 towards its fold
x* = 1.198951...: :func:`sagedu.continuation.follow_tubes` with the compiled interval kernels
(default) until the step falls below ``min_step`` (close to the fold), reporting tubes,
tries, seconds and the distance left to x* (target: <= 1e-9 in <= 30 s); the float
pseudo-arclength continuation (:func:`sagedu.follow_arclength`, the paper's Fig. 3 set-up)
over the same stretch (its steps up to the fold); and, with ``--arb-steps N``, the arb
reference over its first N tubes (seconds per tube). ``--cold`` also times a process with
an empty kernel cache (the numba compilation of the interval kernels). The machine's load
average is printed: 2 cores shared, timings vary with it.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--arb-steps", type=int, default=0)
    ap.add_argument("--cold", action="store_true")
    args = ap.parse_args()

    import sagedu
    from sagedu.continuation._tubes import follow_tubes
    from sagedu.paper import MARIONET_POSE_TEXT

    print(f"load average {os.getloadavg()}")
    rob = sagedu.robots.marionet_crane()
    sols = sagedu.ik_solutions(rob, sagedu.Pose(list(MARIONET_POSE_TEXT)), seed=0)
    system, u = sols[0].system, np.array(sols[0].u, dtype=float)

    t = time.perf_counter()
    # as sagedu.paper.marionet_branches follows it
    branch = sagedu.follow_arclength(system, u, "x", h=0.005, h_max=0.02, max_folds=1,
                                     bounds=(1.10, 1.30))
    t_float = time.perf_counter() - t
    k = branch.folds[0].index
    fold = sagedu.locate_fold(branch.system_at(k), branch.points[k].u, "x")
    x_star = float(fold.value)
    print(f"float pseudo-arclength: {k} steps to the fold ({len(branch.points)} in all, through "
          f"it), {t_float:.2f} s; fold x* = {x_star!r}")

    follow_tubes(system, u, "x", step=1e-6, max_points=3)  # load the kernels
    t = time.perf_counter()
    tb = follow_tubes(system, u, "x", step=1e-6, min_step=1e-13, max_points=20_000)
    secs = time.perf_counter() - t
    left = x_star - tb.reached
    print(f"compiled tubes: {tb.steps} tubes ({tb.tries} tests) in {secs:.2f} s, reached "
          f"x = {tb.reached!r}, {left:.3g} before x* ({tb.stopped})")
    print(f"  target <= 30 s and <= 1e-9: {'met' if secs <= 30 and 0 <= left <= 1e-9 else 'MISSED'}"
          f"; tubes / float steps = {tb.steps / max(k, 1):.1f}")
    if len(sols) > 1:
        # branch 2 (the other solution at the pose), towards its own first fold in +x
        s2, u2 = sols[1].system, np.array(sols[1].u, dtype=float)
        t = time.perf_counter()
        b2 = sagedu.follow_arclength(s2, u2, "x", h=0.005, h_max=0.02, max_folds=1,
                                     bounds=(1.10, 1.30))
        t2f = time.perf_counter() - t
        k2 = b2.folds[0].index if b2.folds else len(b2.points)
        x2 = float(sagedu.locate_fold(b2.system_at(k2), b2.points[k2].u, "x").value) \
            if b2.folds else float("nan")
        t = time.perf_counter()
        tb2 = follow_tubes(s2, u2, "x", step=1e-6, min_step=1e-13, max_points=20_000)
        sec2 = time.perf_counter() - t
        print(f"branch 2: float {k2} steps to its fold x* = {x2!r} ({t2f:.2f} s); compiled "
              f"tubes {tb2.steps} ({tb2.tries} tests) in {sec2:.2f} s, reached "
              f"x = {tb2.reached!r}, {x2 - tb2.reached:.3g} before x* ({tb2.stopped}); "
              f"both branches {secs + sec2:.2f} s")
    if args.arb_steps:
        t = time.perf_counter()
        ref = follow_tubes(system, u, "x", step=1e-6, max_points=args.arb_steps, kernels="arb")
        s_arb = time.perf_counter() - t
        print(f"arb reference: {ref.steps} tubes in {s_arb:.2f} s "
              f"({s_arb / max(ref.steps, 1) * 1e3:.1f} ms per tube; compiled "
              f"{secs / max(tb.steps, 1) * 1e3:.1f} ms), reached x = {ref.reached!r}")
    if args.cold:
        with tempfile.TemporaryDirectory() as d:
            code = ("import time, numpy as np; from sagedu.paper import marionet_ik;"
                    "from sagedu.continuation._walk import branch_start;"
                    "from sagedu.compiled._interval import BoxEvaluator;"
                    "_, sy, u = marionet_ik(); _, aug, _, y, _ = branch_start(sy, u, 'x', 1);"
                    "t = time.perf_counter(); ev = BoxEvaluator(aug, jit=True);"
                    "ev.residual(y, y); ev.jacobian(y, y); ev.hessian(y, y);"
                    "print(round(time.perf_counter() - t, 2))")
            env = dict(os.environ, SAGEDU_CACHE=d)
            # the float64 kernels compiled first (not timed), then the interval kernels
            subprocess.run([sys.executable, "-c", "from sagedu.paper import marionet_ik; "
                            "marionet_ik()"], env=env, check=True)
            out = subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                 capture_output=True, text=True).stdout.strip()
            print(f"cold compile of the interval kernels (empty cache): {out} s")


if __name__ == "__main__":
    main()

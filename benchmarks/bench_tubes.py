"""Speed of certified continuation in proved tubes (issue 21, item 1), against the float
continuation measured in the same run.

Run: ``python benchmarks/bench_tubes.py [--arb-steps N] [--cold]``.

MARIONET-CRANE branch 1 (the IK solution 1 at the paper's pose (1.196, 11.83, 2), followed
along x, as :func:`sagedu.paper.marionet_branches` sets it up) from x = 1.196 towards its fold
x* = 1.198951...: :func:`sagedu.continuation.follow_tubes` with the compiled interval kernels
(default) until the step falls below ``min_step`` (close to the fold), reporting tubes,
tries, seconds and the distance left to x* (target: <= 1e-9 in <= 30 s); the float
pseudo-arclength continuation (:func:`sagedu.follow_arclength`, the paper's Fig. 3 set-up)
over the same stretch (its steps up to the fold); :func:`sagedu.continuation.follow_arclength_tubes`
through the fold and back to x = 1.196 (issue 21, item 2: the turn enclosed, solution 2 in the
chain); both branches with the fold certified (:func:`sagedu.paper.marionet_branches` with
``certified=True``, :func:`sagedu.paper.first_fold`, the fold inside a tube; target <= 60 s);
``sagedu fold marionet-crane --pose 1.196 11.83 2 --along x --json`` against the same with
``--fast`` (two fresh processes; target: at most 10 times); and, with ``--arb-steps N``, the arb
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
    # issue 21, item 2: through the fold in pseudo-arclength tubes, from solution 1 back to
    # x = 1.196 (where solution 2 is: the two are then proved one curve)
    from sagedu.continuation import follow_arclength_tubes
    from sagedu.paper import first_fold, marionet_branches

    t = time.perf_counter()
    arc = follow_arclength_tubes(system, u, "x", returns_to=1.196)
    s_arc = time.perf_counter() - t
    turn = arc.turns[0] if arc.turns else None
    aug = system.free("x")
    where = []
    for so in sols:
        q, L0, Fx, Fz, al = so.system.unpack(np.asarray(so.u, dtype=float))
        where.append(arc.locate(aug.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=al).astype(float)))
    print(f"arclength tubes through the fold: {arc.steps} tubes ({arc.tries} tests) in "
          f"{s_arc:.2f} s, {arc.evidence}, {arc.stopped}; x range "
          f"[{arc.parameter_range[0]:.9f}, {arc.parameter_range[1]:.9f}]; turn "
          + ("none" if turn is None else
             f"({turn.evidence}) in tubes {turn.first}-{turn.last}, x* in "
             f"[{turn.value[0]!r}, {turn.value[1]!r}] (width {turn.value[1] - turn.value[0]:.2g},"
             f" contains x*: {turn.value[0] < x_star < turn.value[1]})")
          + f"; the solutions at the pose lie in tubes {where}")
    # issue 21, item 1 target: both branches together with the fold certified (the IK search,
    # the arclength tubes of both branches, the fold located and certified at 40 digits on
    # each, and placed inside a tube of its chain)
    t = time.perf_counter()
    _, proved = marionet_branches(certified=True)
    folds = [first_fold(b) for b in proved]
    inside = []
    for b, f in zip(proved, folds, strict=True):
        n = len(f.aug.names)
        rad = float(f.certificate.existence_radius) * np.asarray(f.certificate.scale)[:n]
        inside.append(b.chain.locate(f.y[:n], radius=rad))
    s_both = time.perf_counter() - t
    ok = all(f.certified for f in folds) and all(k is not None for k in inside) and all(
        b.chain.turns and b.chain.turns[0].evidence == "proved" for b in proved)
    print(f"both branches with the fold certified (search + tubes + folds): {s_both:.2f} s, "
          f"{[len(b.chain.tubes) for b in proved]} tubes, folds "
          f"{[f.value_string[:16] for f in folds]} in tubes {inside}; target <= 60 s: "
          f"{'met' if ok and s_both <= 60 else 'MISSED'}")
    # issue 21, Done when: `sagedu fold marionet-crane --pose 1.196 11.83 2 --along x --json`
    # (proved tubes, the default) in at most 10 times the time of the same with --fast (each
    # a fresh process: the IK search, both branches, the folds at 40 digits, the stability)
    times = {}
    for extra in ([], ["--fast"]):
        cmd = [sys.executable, "-m", "sagedu", "fold", "marionet-crane", "--pose", "1.196",
               "11.83", "2", "--along", "x", "--json", "--quiet", *extra]
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times[" ".join(extra) or "default"] = time.perf_counter() - t
    ratio = times["default"] / times["--fast"]
    print(f"sagedu fold --pose (IK form): default (proved tubes) {times['default']:.2f} s, "
          f"--fast {times['--fast']:.2f} s, ratio {ratio:.2f}; target <= 10: "
          f"{'met' if ratio <= 10 else 'MISSED'}")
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
    print(f"load average at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()

"""Does a homotopy from a lighter cable seed FK solutions that the multistart misses? (the
paper's [27] idea, measured)

For COGIRO at the two length sets of ``bench_search.py``: search the FK of the same robot with
cables ``factor`` times lighter (``mu -> factor mu``: the sagging model closer to the elastic
one), follow each of its solutions as ``mu`` grows back to the target by the step-halving
walk (:func:`sagedu.continuation.walk`, Newton warm-started at each step), certify the end
points and count those that the default search at the target has not found.

Usage::

    python benchmarks/bench_homotopy_seeds.py [--factor 0.1] [--starts 2000] [--above-anchors]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

from sagedu.analyses import StopRule, fk_search, merge_root
from sagedu.continuation import walk
from sagedu.errors import SageduError
from sagedu.model import robots
from sagedu.solvers import newton
from sagedu.systems import fk_system

sys.path.insert(0, os.path.dirname(__file__))
from fk_baseline import LENGTHS  # noqa: E402


def follow_mu(robot, L0, u, factor: float):
    """The FK solution ``u`` of the robot with ``mu`` times ``factor``, followed to ``mu``."""
    mu = np.asarray(robot.exact["mu"], dtype=object)

    def system_at(s):
        return fk_system(robot.replace(mu=mu * s) if s != 1 else robot, L0)

    def advance(s, s_new, v):
        try:
            res = newton(system_at(s_new), v)
        except SageduError:
            return None
        if not res.converged or np.max(np.abs(res.u - v)[:6]) > 0.3:
            return None  # a step that jumps: smaller
        return res.u, 1.5

    w = walk(advance, np.asarray(u, float), factor, 1.0, (1 - factor) / 20, h_min=1e-6,
             max_tries=400)
    return w.u if w.stopped == "reached" else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--factor", type=float, default=0.1)
    ap.add_argument("--starts", type=int, default=2000)
    ap.add_argument("--above-anchors", action="store_true")
    args = ap.parse_args()
    base = robots.cogiro()
    rob = base.replace(suspended=False) if args.above_anchors else base
    print(f"load: {os.getloadavg()}")
    for name, L0 in LENGTHS.items():
        t = time.perf_counter()
        target = fk_search(rob, L0)
        t_target = time.perf_counter() - t
        from fractions import Fraction

        light = rob.replace(mu=np.asarray(rob.exact["mu"], dtype=object)
                            * Fraction(args.factor))
        t = time.perf_counter()
        seeds = fk_search(light, L0, max_starts=args.starts, hop=False,
                          stop=StopRule(min_starts=10**9))
        reached, new = 0, 0
        found = list(target.solutions)
        system = fk_system(rob, L0)
        for s in seeds:
            u = follow_mu(rob, L0, s.u, args.factor)
            if u is None:
                continue
            reached += 1
            k, is_new = merge_root(system, u, found, {})
            new += bool(is_new)
        print(f"{name}: default search {len(target)} solutions ({t_target:.0f} s); cables x"
              f"{args.factor}: {len(seeds)} solutions in {seeds.starts} starts; followed to "
              f"the target mu: {reached}; new among them: {new} "
              f"({time.perf_counter() - t:.0f} s)", flush=True)


if __name__ == "__main__":
    main()

"""The complete FK search (sagedu.fk_search) on COGIRO: solutions found, time, coverage, a long
run's count, starts per second, and a 2-worker Dask LocalCluster against in-process.

Two sets of lengths, both from the IK of COGIRO at the paper's pose (1, 0, 2), R = I:

* ``preset``: sagedu's default tension distribution (cables 7 and 8 at the lengths of
  :func:`sagedu.solutions.default_fixed_lengths`), the lengths of ``sagedu reproduce``;
* ``min-norm``: the member of the IK family with the smallest tension norm
  (:func:`sagedu.tension.min_tension_ik`), a different tension distribution.

Usage::

    python benchmarks/bench_search.py [--quick] [--long-factor 10] [--skip-dask]

``--quick`` runs small versions (a smoke test of the script). The default run takes several
minutes: the long runs are ``--long-factor`` times the starts of the default search.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import sagedu
from sagedu import robots
from sagedu.paper import COGIRO_POSE, cogiro_lengths
from sagedu.search import StopRule, fk_search
from sagedu.tension import min_tension_ik


def lengths() -> dict[str, np.ndarray]:
    normal, _ = cogiro_lengths()
    system, u = min_tension_ik(robots.cogiro(), sagedu.Pose(list(COGIRO_POSE)), normal.L0,
                               normal.Fx, normal.Fz)
    return {"preset": np.asarray(normal.L0, float),
            "min-norm": np.asarray(system.state(u)["L0"], float)}


def describe(name: str, sols, seconds: float) -> str:
    return (f"{name}: {len(sols)} solutions in {sols.starts} starts, {seconds:.1f} s "
            f"({sols.starts / seconds:.0f} starts/s), coverage {sols.coverage:.4f}, "
            f"Chao1 {sols.estimated_total:.1f}, hits {sols.hits}, first found "
            f"{sols.first_found}; stopped: {sols.stopped}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--long-factor", type=int, default=10)
    ap.add_argument("--skip-dask", action="store_true")
    args = ap.parse_args()
    rob = robots.cogiro()
    # warm-up: compile (first use after installation) and load the kernels
    fk_search(rob, [10.0] * 8, max_starts=50, hop=False, stop=StopRule(min_starts=10**9))
    for name, L0 in lengths().items():
        print(f"lengths {name}: {np.array2string(L0, precision=8, separator=', ')}")
        t = time.perf_counter()
        default = fk_search(rob, L0, max_starts=2000 if args.quick else 100_000)
        print("  default  " + describe(name, default, time.perf_counter() - t))
        n_long = max(1, args.long_factor) * default.starts
        t = time.perf_counter()
        long = fk_search(rob, L0, max_starts=n_long, stop=StopRule(min_starts=10**12))
        print("  long     " + describe(name, long, time.perf_counter() - t))
        missed = [k for k, s in enumerate(long) if all(
            s.certificate.distinct_from(d.certificate) for d in default)]
        print(f"  solutions of the long run that the default run missed: {missed}")
    if args.skip_dask:
        return
    L0 = lengths()["preset"]
    never = StopRule(min_starts=10**12)
    n = 500 if args.quick else 5000
    t = time.perf_counter()
    here = fk_search(rob, L0, max_starts=n, stop=never, hop=False)
    t_here = time.perf_counter() - t
    t = time.perf_counter()
    there = fk_search(rob, L0, max_starts=n, stop=never, hop=False, workers=2)
    t_there = time.perf_counter() - t
    same = len(here) == len(there) and all(
        np.array_equal(a.u, b.u) for a, b in zip(here, there, strict=True))
    print(f"Dask, {n} starts: in-process {t_here:.1f} s, 2-worker LocalCluster {t_there:.1f} s "
          f"(ratio {t_here / t_there:.2f}, cluster start included); same solutions: {same}")


if __name__ == "__main__":
    main()

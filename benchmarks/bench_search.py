"""The multistart FK search (sagedu.fk_search) on COGIRO: solutions found, time, coverage, a long
run's count, starts per second, the independent baseline's solutions, a 2-worker Dask
LocalCluster against in-process, and MARIONET-CRANE's FK at its IK solutions' lengths.

Two sets of lengths, both from the IK of COGIRO at the paper's pose (1, 0, 2), R = I:

* ``preset``: sagedu's default tension distribution (cables 7 and 8 at the lengths of
  :func:`sagedu.analyses.default_fixed_lengths`), the lengths of ``sagedu reproduce``;
* ``min-norm``: the member of the IK family with the smallest tension norm
  (:func:`sagedu.analyses.min_tension_ik`), a different tension distribution.

Each is searched in the paper's suspended model (every attachment below its anchor, the
preset's ``suspended = true``) and with ``above_anchors=True`` (that check lifted: eq. 2-4 hold
there too, and the independent baseline of ``benchmarks/fk_baseline.py`` finds such
solutions).

Usage::

    python benchmarks/bench_search.py [--quick] [--long-factor 10] [--baseline 6000]
        [--skip-dask] [--only preset|min-norm]

``--quick`` runs small versions (a smoke test of the script). The long runs are
``--long-factor`` times the starts of the default search, without branch hopping.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

import sagedu
from sagedu.analyses import StopRule, fk_search, min_tension_ik
from sagedu.model import robots
from sagedu.paper import COGIRO_POSE, cogiro_lengths
from sagedu.solvers import certify, newton

sys.path.insert(0, os.path.dirname(__file__))
from fk_baseline import LENGTHS, multistart, to_sagedu  # noqa: E402


def lengths() -> dict[str, np.ndarray]:
    """The two length sets of the FK-search issue (rounded to 1e-8 m: the decimals searched),
    printed beside what the IK gives today."""
    normal, _ = cogiro_lengths()
    system, u = min_tension_ik(robots.cogiro(), sagedu.Pose(list(COGIRO_POSE)), normal.L0,
                               normal.Fx, normal.Fz)
    now = {"preset": np.asarray(normal.L0, float),
           "min-norm": np.asarray(system.state(u)["L0"], float)}
    for k, v in now.items():
        print(f"{k}: IK today {np.array2string(v, precision=8, separator=', ')}, "
              f"max difference to the issue's {np.max(np.abs(v - LENGTHS[k])):.1e} m")
    return dict(LENGTHS)


def describe(name: str, sols, seconds: float) -> str:
    return (f"{name}: {len(sols)} solutions in {sols.starts} starts, {seconds:.1f} s "
            f"({sols.starts / seconds:.0f} starts/s), {sols.hit_summary()}; hits {sols.hits}, "
            f"first found {sols.first_found}; stopped: {sols.stopped}")


def missed_by(found, reference) -> list[int]:
    """Indices of ``reference``'s solutions that no solution of ``found`` provably is."""
    return [k for k, s in enumerate(reference)
            if not any(s.certificate.same_root(d.certificate) for d in found)]


def baseline_check(robot, L0, starts: int, found) -> str:
    """Run the independent baseline; certify each of its solutions with sagedu's certificate
    and say which of them ``found`` has (proved the same root)."""
    sols, info = multistart(robot, L0, starts)
    certified, missing = 0, []
    for k, s in enumerate(sols):
        system, u = to_sagedu(robot, L0, s)
        res = newton(system, system.canonical(newton(system, u).u))
        # a uniqueness ball far larger than the existence balls: proves sameness with
        # sagedu's own certificate of that root (computed from other floats)
        cert = certify(system, res.u, domain_factor=1e6) if res.converged else None
        if cert is None or not cert.certified:
            missing.append((k, "not certified"))
            continue
        certified += 1
        if not any(cert.same_root(d.certificate) for d in found):
            missing.append((k, "not found by sagedu"))
    return (f"baseline: {len(sols)} solutions in {starts} starts ({info['seconds']:.1f} s), "
            f"{certified} certified by sagedu; missing from sagedu's default run: {missing}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--long-factor", type=int, default=10)
    ap.add_argument("--baseline", type=int, default=6000, metavar="STARTS")
    ap.add_argument("--skip-dask", action="store_true")
    ap.add_argument("--only", choices=("preset", "min-norm"), default=None)
    ap.add_argument("--model", choices=("suspended", "above"), default=None,
                    help="only the suspended model, or only with above_anchors=True")
    ap.add_argument("--skip-marionet", action="store_true")
    args = ap.parse_args()
    print(f"load: {os.getloadavg()}", flush=True)
    cogiro = robots.cogiro()
    # warm-up: compile (first use after installation) and load the kernels
    fk_search(cogiro, [10.0] * 8, max_starts=50, hop=False, stop=StopRule(min_starts=10**9))
    for name, L0 in lengths().items():
        if args.only and name != args.only:
            continue
        print(f"lengths {name}: {np.array2string(L0, precision=8, separator=', ')}")
        for above in (False, True):
            if args.model and args.model != ("above" if above else "suspended"):
                continue
            model = "above anchors allowed" if above else "suspended (paper)"
            t = time.perf_counter()
            default = fk_search(cogiro, L0, max_starts=2000 if args.quick else 100_000,
                                above_anchors=above)
            print(f"  [{model}] default  " + describe(name, default, time.perf_counter() - t),
                  flush=True)
            n_long = max(1, args.long_factor) * default.starts
            t = time.perf_counter()
            long = fk_search(cogiro, L0, max_starts=n_long, stop=StopRule(min_starts=10**12),
                             hop=False, above_anchors=above)
            print(f"  [{model}] long     " + describe(name, long, time.perf_counter() - t))
            print(f"  [{model}] solutions of the long run that the default run missed: "
                  f"{missed_by(default, long)}", flush=True)
            if above and args.baseline:
                rob = cogiro.replace(suspended=False)
                print("  [" + model + "] " + baseline_check(
                    rob, L0, 600 if args.quick else args.baseline, default), flush=True)
    if not args.skip_marionet:
        marionet()
    if not args.skip_dask:
        dask(LENGTHS["preset"], 500 if args.quick else 5000)
    print(f"load: {os.getloadavg()}")


def marionet() -> None:
    """MARIONET-CRANE: the FK at each IK solution's lengths at the paper's pose finds that
    pose (within 1e-8)."""
    rob = robots.marionet_crane()
    pose = np.array([1.196, 11.83, 2.0, 0.0, 0.0, 0.0])
    for k, s in enumerate(sagedu.ik_solutions(rob, sagedu.Pose(list(pose[:3])))):
        t = time.perf_counter()
        sols = fk_search(rob, s.L0)
        err = min(np.max(np.abs(f.state["pose"] - pose)) for f in sols)
        print(f"MARIONET-CRANE IK solution {k}: FK finds {len(sols)} solutions in "
              f"{sols.starts} starts, {time.perf_counter() - t:.1f} s; distance of the IK pose "
              f"to the nearest: {err:.1e}", flush=True)


def dask(L0, n: int) -> None:
    rob = robots.cogiro()
    never = StopRule(min_starts=10**12)
    t = time.perf_counter()
    here = fk_search(rob, L0, max_starts=n, stop=never, hop=False)
    t_here = time.perf_counter() - t
    t = time.perf_counter()
    there = fk_search(rob, L0, max_starts=n, stop=never, hop=False, workers=2)
    t_there = time.perf_counter() - t
    same = len(here) == len(there) and all(
        np.array_equal(a.u, b.u) for a, b in zip(here, there, strict=True))
    print(f"Dask, {n} starts: in-process {t_here:.1f} s, 2-worker LocalCluster {t_there:.1f} s "
          f"(ratio {t_here / t_there:.2f}, cluster start included); same solutions: {same}, "
          f"same hits: {here.hits == there.hits}")


if __name__ == "__main__":
    main()

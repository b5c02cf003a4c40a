"""Cross-sections (sagedu.analyses): tracing the curves against a grid of IK solves at the same
resolution, and several planes on a 2-worker Dask LocalCluster against in-process.

The traced curves of MARIONET-CRANE's section at z_g = 2 (box
:data:`sagedu.paper.MARIONET_SECTION_BOX`, L0 <= 25 m) have points a fraction of a millimetre
apart. A grid that resolves the same section at that spacing needs one complete IK search per
grid point; its cost is estimated from the mean time of a sample of such searches, measured in
the same process (ratios, not absolute times, are what this reports).

Usage::

    python benchmarks/bench_workspace.py [--quick] [--samples 20] [--dask]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from sagedu.analyses import cross_section, cross_sections, grid_section
from sagedu.model import robots
from sagedu.paper import MARIONET_POSE, MARIONET_SECTION_BOX


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a smaller box (smoke test)")
    ap.add_argument("--samples", type=int, default=20, help="grid points timed")
    ap.add_argument("--dask", action="store_true", help="also two planes on 2 Dask workers")
    args = ap.parse_args()
    robot = robots.marionet_crane()
    box = (1.15, 1.25, 11.78, 11.88) if args.quick else MARIONET_SECTION_BOX
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    t0 = time.perf_counter()
    sec = cross_section(robot, "z=2", box, reference=MARIONET_POSE[:2], scan=1)
    t_trace = time.perf_counter() - t0
    pts = sum(len(c.w) for c in sec.curves)
    spacing = float(np.median(np.concatenate([np.linalg.norm(np.diff(c.points, axis=0), axis=1)
                                              for c in sec.curves])))
    traced = sum(c.seconds for c in sec.curves)
    print(f"cross-section: {len(sec.curves)} curves, {pts} points, median spacing "
          f"{spacing:.2e} m, {t_trace:.1f} s in all ({traced:.1f} s tracing)")
    side = int(round(np.sqrt(args.samples)))
    t0 = time.perf_counter()
    grid = grid_section(robot, "z=2", box, (side, side), patience=60)
    per_point = (time.perf_counter() - t0) / (side * side)
    n_grid = (box[1] - box[0]) / spacing * (box[3] - box[2]) / spacing
    print(f"grid of IK searches: {per_point:.3f} s per point ({side * side} timed); at the "
          f"curves' spacing the box needs {n_grid:.3g} points: {n_grid * per_point:.3g} s, "
          f"{n_grid * per_point / t_trace:.3g} times the tracing")
    print(f"a grid with as many points as the curves have ({pts}): {pts * per_point:.1f} s, "
          f"{pts * per_point / t_trace:.2f} times the tracing (and it locates no curve)")
    del grid
    if args.dask:
        planes = ["z=1.98", "z=2.02"]
        t0 = time.perf_counter()
        here = cross_sections(robot, planes, box, reference=MARIONET_POSE[:2], scan=0)
        t_here = time.perf_counter() - t0
        t0 = time.perf_counter()
        there = cross_sections(robot, planes, box, reference=MARIONET_POSE[:2], scan=0,
                               workers=2)
        t_dask = time.perf_counter() - t0
        same = all(len(a.curves) == len(b.curves) and all(
            np.array_equal(ca.w, cb.w) for ca, cb in zip(a.curves, b.curves, strict=True))
            for a, b in zip(here, there, strict=True))
        print(f"two planes: in-process {t_here:.1f} s, 2 Dask workers {t_dask:.1f} s "
              f"(ratio {t_here / t_dask:.2f}); identical curves: {same}")


if __name__ == "__main__":
    main()

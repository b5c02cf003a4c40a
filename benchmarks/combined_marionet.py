"""MARIONET-CRANE's fold curves searched for combined singularities in three planes (README,
"Combined singularities"): the numbers that paragraph states, printed.

In each plane z_g = 1.5, 2 and 2.5 of the box x in [0.6, 1.8], y in [10.8, 12.6] (R = I,
L0 <= 25 m) the cross-section's fold curves (sing) are traced
(:func:`sagedu.analyses.cross_section`) and searched for sign changes of det J_FK
(:func:`sagedu.analyses.combined_singularities`). Printed: per fold curve its plane, points,
length and the range of the scaled det J_FK along it; the brackets found and located; the
wall time. A negative result is about the curves traced, within this box (evidence
"searched"): not a proof that no combined singularity exists elsewhere.

Usage::

    python benchmarks/combined_marionet.py [--planes 1.5 2 2.5]

Some minutes on a 2-core machine (142 s at a load average of 5-6).
"""

from __future__ import annotations

import argparse
import time

from sagedu.analyses import combined_singularities, cross_section
from sagedu.model import robots

BOX = (0.6, 1.8, 10.8, 12.6)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planes", nargs="+", type=float, default=[1.5, 2.0, 2.5],
                    help="the heights z_g of the planes (default 1.5 2 2.5)")
    args = ap.parse_args()
    robot = robots.marionet_crane()
    t0 = time.perf_counter()
    sections = [cross_section(robot, f"z={z:g}", BOX, robot.max_length) for z in args.planes]
    search = combined_singularities(sections)
    seconds = time.perf_counter() - t0
    lo = min(e["det_J_FK_range"][0] for e in search.extent)
    hi = max(e["det_J_FK_range"][1] for e in search.extent)
    for e in search.extent:
        a, b = e["det_J_FK_range"]
        print(f"{e['plane']}: fold curve of {e['points']} points, {e['length']:.2f} m, scaled "
              f"det J_FK in [{a:.3g}, {b:.3g}]")
    print(f"{len(search.extent)} fold curves in {len(args.planes)} planes; scaled det J_FK in "
          f"[{lo:.3g}, {hi:.3g}]; {search.brackets} sign change(s), {len(search.found)} "
          f"located; {seconds:.0f} s (evidence of 'none': searched, within this box)")


if __name__ == "__main__":
    main()

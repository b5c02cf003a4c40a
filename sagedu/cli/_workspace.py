"""``sagedu workspace ROBOT --box ...``: the curves bounding a cross-section of the workspace
(paper Fig. 4 right, :func:`sagedu.analyses.cross_section`)."""

from __future__ import annotations

import argparse
import math
from typing import Any

from sagedu.cli._common import (
    add_json,
    add_length_limit,
    add_seed,
    command,
    evidence_words,
    finite_arg,
    print_json,
    reported,
)

__all__ = ["add"]


def _workspace(args: argparse.Namespace) -> int:
    """``sagedu workspace``: the boundary curves of a cross-section (Fig. 4 right)."""
    from sagedu.analyses._cross_sections import cross_section
    from sagedu.analyses._stability_curves import stable_cross_section
    from sagedu.model.robots import load
    from sagedu.systems._augmented import Plane

    robot = load(args.robot)
    plane = Plane.parse(args.plane)
    limit = math.inf if args.no_limit else (args.max_length or robot.max_length)
    if args.no_stability:
        return reported(args, "sagedu workspace", _workspace_report,
                        lambda status: cross_section(
                            robot, plane, args.box, limit, reference=args.reference,
                            scan=args.scan, seed=args.seed, certified=not args.fast,
                            progress=status))
    return reported(args, "sagedu workspace", _workspace_report,
                    lambda status: stable_cross_section(
                        robot, plane, args.box, limit, reference=args.reference,
                        scan=args.scan, seed=args.seed, certified=not args.fast,
                        progress=status))


def _curve_name(c: Any, max_length: float | None) -> str:
    if c.kind == "sing":
        return "sing"
    if c.kind == "stability":
        return "stability (det K = 0)"
    return f"L0_{c.cable} = {max_length:g}"


def _workspace_report(args: argparse.Namespace, cx: Any) -> int:
    import numpy as np

    if args.json:
        print_json(cx.to_dict())
        return 0
    a, b = cx.plane.coords
    print(f"{cx.robot.name}, plane {cx.plane.fixed} = {cx.plane.value}, box {a} in "
          f"[{cx.box[0]:g}, {cx.box[1]:g}], {b} in [{cx.box[2]:g}, {cx.box[3]:g}], "
          f"limit {'none' if cx.max_length is None else f'{cx.max_length:g} m'}: "
          f"{len(cx.curves)} curve(s), {cx.seconds:.1f} s")
    for k, c in enumerate(cx.curves):
        name = _curve_name(c, cx.max_length)
        certs = c.certificates.values()
        ev = getattr(c, "evidence", None)
        print(f"curve {k}: {name}, {len(c.w)} points, max residual "
              f"{float(np.max(c.residuals)):.1e}, {sum(ct.certified for ct in certs)}/"
              f"{len(certs)} sample points certified, types {sorted(set(c.types.values()))}, "
              f"ends: {', '.join(c.stopped)}" + ("" if ev is None else f"; {evidence_words(ev)}")
              + ("" if not c.followed or not c.followed.get("tubes") else
                 f"; {c.followed['tubes']} tubes, {c.followed['seconds']:.2f} s"))
        for e in c.events:
            if e.kind != "box":
                print(f"    {e.kind} at ({e.point[0]:.9f}, {e.point[1]:.9f}): {e.note}")
    for p in cx.pieces:
        c = cx.curves[p["curve"]]
        P = c.points[p["start"]:p["stop"] + 1]
        if c.kind == "stability":
            ix = p.get("indices", [None, None])
            role = (f"det K = 0, index {ix[0]} on one side and {ix[1]} on the other (1 mm "
                    f"off, {p.get('indices_evidence', 'numerical')})"
                    + ("" if p["active"] else ", outside the limits"))
        else:
            role = "bounds the region" if p["active"] else "outside the limits"
        print(f"piece of curve {p['curve']}: branch {p['branch']}, {role}, from "
              f"({P[0, 0]:.6f}, {P[0, 1]:.6f}) to ({P[-1, 0]:.6f}, {P[-1, 1]:.6f})")
    st = getattr(cx, "stability", None)
    if st is not None:
        count = sum(c.kind == "stability" for c in cx.curves)
        print(f"stable workspace: {count} stability curve(s), {len(st.regions)} region(s) on a "
              f"{len(st.a)} x {len(st.b)} grid, {cx.stability_seconds:.1f} s; "
              f"{evidence_words(st.evidence)}")
        for r in st.regions:
            ix = ", ".join(str(v) for v in r["indices"]) or "-"
            print(f"    branch {r['branch']} region {r['id']} ({r['size']} grid points): "
                  f"{r['verdict']} (index {ix}) at its sample point ({r['sample'][0]:.6f}, "
                  f"{r['sample'][1]:.6f}); there {evidence_words(r['sample_evidence'])}")
    return 0


def add(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``workspace`` command."""
    ws = command(subparsers, "workspace",
                 "trace a cross-section's singular, length-limit and stability curves",
                 "Trace the curves that bound a cross-section of the workspace in a plane "
                 "(paper Fig. 4 right): fold curves (sing), where two IK branches meet, and "
                 "length-limit curves L0_i = max_length, and stability curves, where an IK "
                 "branch's stiffness K becomes singular (det K = 0), by pseudo-arclength, "
                 "with events and a certified sample of points; then the regions where each "
                 "branch is stable (K positive definite, proved at a sample point per "
                 "region).", _workspace)
    ws.add_argument("--plane", default="z=2", help="the fixed coordinate: x=V, y=V or z=V "
                                                   "(default z=2; orientation R = I)")
    ws.add_argument("--box", nargs=4, type=finite_arg, required=True,
                    metavar=("AMIN", "AMAX", "BMIN", "BMAX"),
                    help="the part of the plane, in its two free coordinates (m)")
    ws.add_argument("--reference", nargs=2, type=finite_arg, metavar=("A", "B"),
                    help="the anchor point whose IK solutions seed the curves (default: the "
                         "box's centre)")
    ws.add_argument("--scan", type=int, default=2,
                    help="scan lines across the box that seed more curves (default 2)")
    ws.add_argument("--no-stability", action="store_true",
                    help="skip the stability curves (det K = 0 on a branch) and the stable "
                         "regions")
    ws.add_argument("--fast", action="store_true",
                    help="float traces only, instead of putting the length-limit curves in "
                         "proved pseudo-arclength tubes (the default; fold curves stay float "
                         "traces)")
    add_length_limit(ws)
    add_seed(ws, "seed of the IK searches")
    add_json(ws, ": curves (kind sing/length/stability, cable, branch, active, points), "
                 "traced (events, certified sample), reference, stability (regions)")

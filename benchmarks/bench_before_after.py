"""Speed of this tree against an earlier revision of sagedu, measured in one run.

Run: ``python benchmarks/bench_before_after.py [--before REV] [--rounds N]``.

The earlier revision (default: ``d1c5e54``, main before the redesign of issue 18, "One core, one
evidence model") is exported with ``git archive`` to a temporary directory; each round runs a
fresh worker process on the old tree, then one on this tree (``PYTHONPATH`` chooses the tree,
the same interpreter and installed libraries serve both), so that both see the same machine
load. Each worker warms up (kernels compiled and cached before timing) and then times, with the
result cache off (``SAGEDU_MEMO=0``):

* the marginal cost of one pseudo-arclength step on MARIONET-CRANE's IK branch along ``x``
  (branches of 20 and 60 steps; the difference of their fastest runs over 40 steps), compiled
  and on the numpy path;
* a complete IK search of MARIONET-CRANE at the pose (1.196, 11.83, 2) of section III.A.2
  (``sagedu.ik_solutions``, seed 0), its number of solutions and its time.

Only the public names that both trees export are used (``sagedu.ik_solutions``,
``sagedu.follow_arclength``, ``sagedu.robots``, ``sagedu.Pose``). The report is the median over
the rounds of each number, and the ratio after / before (below 1: faster now).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]


def worker() -> dict:
    """The measurements in this process (the tree on ``sys.path`` is the one measured)."""
    import sagedu as sd

    # the switch of the tree measured (an ImportError fallback could pick up another tree's
    # module through the editable install's finder)
    if (Path(sd.__file__).parent / "compiled").is_dir():
        from sagedu.compiled import use
    else:  # the flat layout
        from sagedu.jit import use  # type: ignore[no-redef]

    rob = sd.robots.marionet_crane()
    pose = sd.Pose([1.196, 11.83, 2.0])
    sol = sd.ik_solutions(rob, pose, seed=0)[0]

    def branch(k: int) -> float:
        b = sd.follow_arclength(sol.system, sol.u, "x", h=0.002, h_max=0.002, max_steps=k,
                                bounds=(1.1, 1.3))
        assert len(b.points) == k + 1, b.stopped
        return b.seconds

    def marginal(flag: bool, repeat: int) -> float:
        with use(flag):
            branch(20)
            t20 = [branch(20) for _ in range(repeat)]
            t60 = [branch(60) for _ in range(repeat)]
        return (min(t60) - min(t20)) / 40

    out = {"step_compiled_us": marginal(True, 15) * 1e6,
           "step_numpy_us": marginal(False, 3) * 1e6}
    t = time.perf_counter()
    sols = sd.ik_solutions(rob, pose, seed=0)
    out["ik_search_s"] = time.perf_counter() - t
    out["ik_solutions"] = len(sols)
    out["tree"] = str(Path(sd.__file__).resolve().parent.parent)
    return out


def export(rev: str, dest: Path) -> Path:
    """``git archive`` of ``rev`` unpacked into ``dest``."""
    tar = dest / "tree.tar"
    subprocess.run(["git", "-C", str(HERE), "archive", "-o", str(tar), rev], check=True)
    with tarfile.open(tar) as t:
        t.extractall(dest / "tree", filter="data")
    return dest / "tree"


def run_worker(tree: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree), "SAGEDU_MEMO": "0"}
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker"],
                         env=env, capture_output=True, text=True, cwd=tree, check=False)
    if out.returncode:
        raise SystemExit(f"worker on {tree} failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", default="d1c5e54", help="the earlier revision (git)")
    ap.add_argument("--rounds", type=int, default=3, help="worker pairs, interleaved")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker()))
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        old = export(args.before, Path(tmp))
        runs: dict[str, list[dict]] = {"before": [], "after": []}
        load = os.getloadavg()[0]
        for k in range(args.rounds):
            for name, tree in (("before", old), ("after", HERE)):
                runs[name].append(run_worker(tree))
                print(f"round {k + 1}/{args.rounds} {name}: {runs[name][-1]}", file=sys.stderr)
    print(f"sagedu before ({args.before}) and after (this tree), {args.rounds} interleaved rounds, "
          f"load average {load:.1f} at the start")
    print(f"{'quantity':40s} {'before':>12s} {'after':>12s} {'after/before':>13s}")
    for key, unit in (("step_compiled_us", "us"), ("step_numpy_us", "us"),
                      ("ik_search_s", "s"), ("ik_solutions", "")):
        b = statistics.median(r[key] for r in runs["before"])
        a = statistics.median(r[key] for r in runs["after"])
        print(f"{key:40s} {b:>10.4g}{unit:>2s} {a:>10.4g}{unit:>2s} {a / b:>13.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

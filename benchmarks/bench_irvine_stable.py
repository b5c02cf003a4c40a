"""Cost of the cancellation-free eq. 2 (issue 11, item 4), as ratios measured in this process.

Run: ``python benchmarks/bench_irvine_stable.py``.

Contenders, each evaluating eq. 2 and its six partials (the kernels ``irvine_d0`` and
``irvine_d1``):

* *stable*: the kernels sagedu generates from
  :func:`sagedu.model.irvine_stable_expressions` (what every backend runs now);
* *printed*: the same generator (:func:`sagedu.model.generate_source`) applied to eq. 2
  as printed (:func:`sagedu.model.irvine_expressions`) and its SymPy derivatives, what
  the kernels were before.

Both are timed on the numpy backend over 10^5 cables and compiled by numba (one cable per
call, in a compiled loop over 10^5 cables), interleaved, medians of the repetitions. The
ratio stable / printed is the price of the rewriting (> 1: slower).
"""

from __future__ import annotations

import numpy as np
from bench_jit import interleaved  # this folder is on sys.path when a benchmark runs


def printed_sources():
    """Kernels of eq. 2 as printed and of its SymPy partials, from sagedu's generator."""
    import sympy as sp

    import sagedu.model as codegen
    import sagedu.model as symbolic

    Fx, Fz, L0 = sp.symbols("F_x F_z L_0", real=True)
    EA, w = sp.symbols("EA w", positive=True)
    x, z = symbolic.irvine_expressions(Fx, Fz, L0, EA, w)
    parts = [sp.diff(e, v) for e in (x, z) for v in (Fx, Fz, L0)]
    args = [Fx, Fz, L0, EA, w]
    return (codegen.generate_source("printed_d0", args, [x, z]),
            codegen.generate_source("printed_d1", args, parts))


def main() -> int:
    import math

    from numba import njit

    import sagedu.model as symbolic
    from sagedu.numbers import FLOAT

    rng = np.random.default_rng(1)
    n = 100_000
    Fx = 10.0 ** rng.uniform(0, 7, n)
    Fz = rng.uniform(-3, 3, n) * Fx
    L0 = rng.uniform(0.5, 30, n)
    EA, w = 4e5 * math.pi, 0.079 * 9.81

    src0, src1 = printed_sources()
    ns = dict(FLOAT.namespace)
    exec(src0 + src1, ns)
    k0, k1 = symbolic.irvine_kernel(0), symbolic.irvine_kernel(1)
    stable_np = lambda: (k0(FLOAT, Fx, Fz, L0, EA, w), k1(FLOAT, Fx, Fz, L0, EA, w))  # noqa: E731
    printed_np = lambda: (ns["printed_d0"](Fx, Fz, L0, EA, w),  # noqa: E731
                          ns["printed_d1"](Fx, Fz, L0, EA, w))

    header = "from math import sqrt, asinh\n\ndef _q(p, q):\n    return p / q\n\n" \
             "def Abs(x):\n    return abs(x)\n\n"
    loop = ("\n\ndef run(f0, f1, Fx, Fz, L0, EA, w, out):\n"
            "    for i in range(Fx.shape[0]):\n"
            "        a = f0(Fx[i], Fz[i], L0[i], EA, w)\n"
            "        b = f1(Fx[i], Fz[i], L0[i], EA, w)\n"
            "        out[i] = a[0] + a[1] + b[0] + b[1] + b[2] + b[3] + b[4] + b[5]\n")
    compiled = {}
    for tag, s0, s1 in (("stable", k0.kernel.source, k1.kernel.source), ("printed", src0, src1)):
        g: dict = {}
        exec(header + s0 + "\n" + s1 + loop, g)
        names = [k0.kernel.name, k1.kernel.name] if tag == "stable" else ["printed_d0",
                                                                          "printed_d1"]
        for m in ("Abs", "_q", *names):
            g[m] = njit(g[m])  # the kernels call these: compiled first
        f0, f1 = g[names[0]], g[names[1]]
        run = njit(g["run"])
        out = np.empty(n)
        run(f0, f1, Fx, Fz, L0, EA, w, out)  # compile
        compiled[tag] = (run, f0, f1, out)

    def jit(tag):
        run, f0, f1, out = compiled[tag]
        return lambda: run(f0, f1, Fx, Fz, L0, EA, w, out)

    t = interleaved([stable_np, printed_np, jit("stable"), jit("printed")], number=5)
    print(f"numpy, 1e5 cables: stable {t[0] * 1e3:.2f} ms, printed {t[1] * 1e3:.2f} ms, "
          f"ratio {t[0] / t[1]:.2f}")
    print(f"numba, 1e5 cables: stable {t[2] * 1e3:.2f} ms, printed {t[3] * 1e3:.2f} ms, "
          f"ratio {t[2] / t[3]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

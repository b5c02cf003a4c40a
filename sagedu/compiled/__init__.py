"""Layer 2, the compiled float64 path: the generated kernels and the loops around them, under numba
(``SAGEDU_JIT=0`` turns it off; the numpy path gives the same results); and, beside it, the
interval kernels (``_interval``: the same generated source as intervals rounded outward, for the
proved tubes of :func:`sagedu.continuation.follow_tubes`; plain Python without numba).
"""

from sagedu.compiled._interval import (
    BoxEvaluator,
    arb_interval,
    box_evaluator,
    interval_module,
)
from sagedu.compiled._jit import (
    NEWTON_MESSAGES,
    arclength_stepper,
    attachment_heights,
    available,
    bind_plan,
    cable_forces,
    enabled,
    evaluate,
    jacobian,
    layout_plan,
    newton,
    reduced_ik,
    residual,
    residual_jacobian,
    use,
)

__all__ = [
    "enabled",
    "available",
    "use",
    "cable_forces",
    "newton",
    "residual",
    "jacobian",
    "residual_jacobian",
    "reduced_ik",
    "arclength_stepper",
    "layout_plan",
    "bind_plan",
    "evaluate",
    "attachment_heights",
    "NEWTON_MESSAGES",
    "BoxEvaluator",
    "box_evaluator",
    "interval_module",
    "arb_interval",
]

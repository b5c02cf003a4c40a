"""Layer 2, the compiled float64 path: the generated kernels and the loops around them, under numba
(``SAGEDU_JIT=0`` turns it off; the numpy path gives the same results).
"""

from sagedu.compiled._jit import (
    arclength_stepper,
    available,
    cable_forces,
    enabled,
    jacobian,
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
]

"""Layer 4, solvers: damped Newton in float64 and any precision; Kantorovich and Krawczyk
certificates in ball arithmetic.
"""

from sagedu.solvers._certify import (
    Certificate,
    KrawczykResult,
    certified_solution,
    certify,
    krawczyk,
)
from sagedu.solvers._newton import (
    DAMPINGS,
    HYBRID_STEP,
    THETA,
    NewtonResult,
    linear_solver,
    newton,
    polish,
    solve_linear,
)

__all__ = [
    "Certificate",
    "KrawczykResult",
    "certify",
    "krawczyk",
    "certified_solution",
    "NewtonResult",
    "linear_solver",
    "newton",
    "polish",
    "solve_linear",
    "DAMPINGS",
    "THETA",
    "HYBRID_STEP",
]

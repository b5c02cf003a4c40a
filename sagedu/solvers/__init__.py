"""Layer 4, solvers: damped Newton in float64 and any precision; Kantorovich and Krawczyk
certificates in ball arithmetic; the rank rule (numerical rank, proved lower bound).
"""

from sagedu.solvers._certify import (
    Certificate,
    KrawczykResult,
    certified_digits,
    certified_solution,
    certify,
    floor_log10,
    krawczyk,
)
from sagedu.solvers._inertia import (
    Inertia,
    eigenvalue_enclosures,
    ldl_inertia,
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
from sagedu.solvers._rank import (
    RANK_RTOL,
    certified_minor,
    numerical_rank,
    prove_rank,
    rank_rtol,
    singular_values,
)

__all__ = [
    "Certificate",
    "KrawczykResult",
    "certify",
    "krawczyk",
    "certified_solution",
    "floor_log10",
    "certified_digits",
    "NewtonResult",
    "linear_solver",
    "newton",
    "polish",
    "solve_linear",
    "DAMPINGS",
    "THETA",
    "HYBRID_STEP",
    "RANK_RTOL",
    "rank_rtol",
    "singular_values",
    "numerical_rank",
    "certified_minor",
    "prove_rank",
    "Inertia",
    "ldl_inertia",
    "eigenvalue_enclosures",
]

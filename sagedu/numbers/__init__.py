"""Layer 0, numbers: the three backends (float64, mpmath, arb balls) behind one code path, and
exact data (robot files' decimals kept as written).
"""

from sagedu.numbers._backend import (
    FLOAT,
    MPMATH,
    Backend,
    as_bool,
    backend_of,
    get_backend,
)
from sagedu.numbers._exact import (
    Exact,
    exact_array,
    exact_text,
    is_exact_input,
    to_backend,
    to_exact,
    to_float,
)

__all__ = [
    "Backend",
    "FLOAT",
    "MPMATH",
    "backend_of",
    "get_backend",
    "as_bool",
    "Exact",
    "to_exact",
    "exact_array",
    "to_backend",
    "to_float",
    "exact_text",
    "is_exact_input",
]

"""Layer 0, numbers: the three backends (float64, mpmath, arb balls) behind one code path, and
exact data (robot files' decimals kept as written), and where a compiled float64 path plugs
in.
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
from sagedu.numbers._float64_path import Float64Path, float64_path, register_float64_path
from sagedu.numbers._types import Numbers, PoseLike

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
    "Float64Path",
    "register_float64_path",
    "float64_path",
    "Numbers",
    "PoseLike",
]

"""The physical constants that the model's defaults use (one place, read by the cable and the
robot alike).
"""

__all__ = ["G"]

G = 9.81
"""Default gravitational acceleration, m/s^2 (the paper's value)."""

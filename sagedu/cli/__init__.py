"""Layer 9, the ``sagedu`` command.
"""

from sagedu.cli._cli import (
    COMMANDS,
    build_parser,
    main,
)

__all__ = [
    "COMMANDS",
    "build_parser",
    "main",
]

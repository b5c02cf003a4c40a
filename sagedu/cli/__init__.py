"""Layer 9, the ``sagedu`` command: :func:`main` (the entry point), :func:`build_parser` and
:data:`COMMANDS`, in :mod:`sagedu.cli._cli`; one module per command (``_robot``, ``_ik``,
``_fk``, ``_fold``, ``_reproduce``, ``_figures``, ``_app``, ``_workspace``, ``_path``,
``_combined``), what they share in ``_common`` (option types, common options, JSON, the status
line) and ``_search_report`` (a search's solutions, for ``ik`` and ``fk``).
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

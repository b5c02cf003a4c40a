"""``sagedu app [NOTEBOOK]``: the notebooks as a Voilà app (:mod:`sagedu.presentation`)."""

from __future__ import annotations

import argparse

__all__ = ["add"]


def add(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``app`` command (defined beside the app, in :mod:`sagedu.presentation`)."""
    from sagedu.presentation._app import add_app_command

    add_app_command(subparsers)

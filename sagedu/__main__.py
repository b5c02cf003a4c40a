"""``python -m sagedu``: the same as the ``sagedu`` command."""

import sys

from .cli import main

sys.exit(main())

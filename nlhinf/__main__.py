"""``python -m nlhinf``: see :mod:`nlhinf.cli`."""

import sys

from .cli import main

sys.exit(main())

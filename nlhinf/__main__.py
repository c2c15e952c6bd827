"""``python -m nlhinf``: see :mod:`nlhinf.io.cli`."""

import sys

from .io.cli import main

sys.exit(main())

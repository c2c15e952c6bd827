"""``python -m nlhinf``: see :mod:`nlhinf.app.cli`."""

import sys

from .app.cli import main

sys.exit(main())

"""From a scenario to a checked design: sampled-data stability, the boundary layer, the design cache.

May import :mod:`nlhinf.model` and :mod:`nlhinf.control`. (``tests/test_layers.py`` reads this order
from :data:`nlhinf.LAYERS` and checks every import.)
"""

"""The control laws: the H-infinity PID synthesis, the four controllers, their stacked (batched) forms,
the Section 5 bounds.

May import :mod:`nlhinf.model`. (``tests/test_layers.py`` reads this order from
:data:`nlhinf.LAYERS` and checks every import.)
"""

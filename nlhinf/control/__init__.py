"""The control laws: the controller protocol and registry, the H-infinity PID synthesis, the design and
its Section 5 bounds, the Lyapunov solvers, the four controllers (each law one class, over a batch of
runs) and the loop's batch protocol.

May import :mod:`nlhinf.model`. (``tests/test_layers.py`` reads this order from
:data:`nlhinf.LAYERS` and checks every import.)
"""

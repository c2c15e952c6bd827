"""The sampled-data loop: controllers at the scenario's rate driving MuJoCo, one run or a lockstep
batch, and the per-run metrics.

May import the model, control and design layers. (``tests/test_layers.py`` reads this order from
:data:`nlhinf.LAYERS` and checks every import.)
"""

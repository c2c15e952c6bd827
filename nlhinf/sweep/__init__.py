"""Many runs: the journal and results folder, worker processes, recordings, the benchmark runner, speed
and convergence checks.

May import every layer below: model, control, design, loop. (``tests/test_layers.py`` reads this
order from :data:`nlhinf.LAYERS` and checks every import.)
"""

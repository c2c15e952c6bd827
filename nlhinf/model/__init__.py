"""The robots and what a run is made of: MJCF models and cards, nominal dynamics, references, weights,
the perturbed plant, the scenario.

Imports nothing of nlhinf but :mod:`nlhinf.errors` and :mod:`nlhinf._version`.
(``tests/test_layers.py`` reads this order from :data:`nlhinf.LAYERS` and checks every import.)
"""

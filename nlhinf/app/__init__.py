"""What a user touches: scenario files, the command line, the regression baseline, generated docs, the
Rerun viewer.

May import every layer below it; nothing imports it but :mod:`nlhinf` itself.
(``tests/test_layers.py`` reads this order from :data:`nlhinf.LAYERS` and checks every import.)
"""

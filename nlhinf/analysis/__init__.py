"""What a sweep's results say: statistics, paired comparisons, plots, the report and the robustness
profile.

May import every layer below: model, control, design, loop, sweep. (``tests/test_layers.py`` reads
this order from :data:`nlhinf.LAYERS` and checks every import.)
"""

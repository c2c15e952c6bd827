"""Tests of nlhinf.loop: the sampled-data loop, the batch and the metrics."""

"""Tests of nlhinf.design: the checked design: boundary layer, stability, sanity, the design rule."""

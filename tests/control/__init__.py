"""Tests of nlhinf.control: the control laws, their bounds, synthesis and registry."""

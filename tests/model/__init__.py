"""Tests of nlhinf.model: the robots, their dynamics and plants, the scenario types and trajectories."""

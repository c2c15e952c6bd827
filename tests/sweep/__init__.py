"""Tests of nlhinf.sweep: the bench's sweep: journal, executor, recording, convergence, speed."""

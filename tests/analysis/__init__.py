"""Tests of nlhinf.analysis: statistics, claims, comparisons, reports, tables, plots, robustness."""

"""Tests of nlhinf.app: the application: the command line, scenario files, docs, import-robot, the viewer."""

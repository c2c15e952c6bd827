"""The suite mirrors the package's layers: ``tests/LAYER/`` holds the tests of ``nlhinf/LAYER/``, a file placed by
the module its docstring names as its subject, else by the code it drives (``test_bench.py``, of
``nlhinf/sweep/bench.py``, is ``tests/sweep/test_bench.py``). ``tests/`` itself holds the tests of the whole package
or repository (its layers, imports and docstrings, the README, the scripts of ``benchmarks/``) and of its base
modules, beside ``conftest.py`` and the oracle ``reference/``."""

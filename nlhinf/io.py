"""Deprecated: the application layer is :mod:`nlhinf.app` (it holds the application, not input and output,
and ``io`` shadowed the standard library's name). ``import nlhinf.io.X`` still works for one release: it warns
(``DeprecationWarning``) and gives the module ``nlhinf.app.X`` itself, not a copy. ``python -m nlhinf.io.X``
does not: use ``python -m nlhinf.app.X``.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

__all__: list[str] = []
__path__: list[str] = []  # a package, so that ``import nlhinf.io.X`` asks the finder below for X

warnings.warn("nlhinf.io is deprecated: it is now nlhinf.app", DeprecationWarning, stacklevel=2)


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """``nlhinf.io.X`` -> the module ``nlhinf.app.X``, its own spec kept."""

    def __init__(self) -> None:
        self.specs: dict[str, object] = {}

    def find_spec(self, name, path=None, target=None):
        if not name.startswith(__name__ + "."):
            return None
        new = "nlhinf.app" + name[len(__name__) :]
        if importlib.util.find_spec(new) is None:
            return None
        return importlib.util.spec_from_loader(name, self)

    def create_module(self, spec):
        module = importlib.import_module("nlhinf.app" + spec.name[len(__name__) :])
        self.specs[spec.name] = module.__spec__  # the import system sets __spec__ to the alias's; put it back
        return module

    def exec_module(self, module) -> None:
        module.__spec__ = self.specs.pop(module.__spec__.name, module.__spec__)


sys.meta_path.insert(0, _Alias())


def __getattr__(name: str):
    """``nlhinf.io.cli`` as an attribute: the same module, imported on first use."""
    try:
        return importlib.import_module(f"{__name__}.{name}")
    except ModuleNotFoundError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None

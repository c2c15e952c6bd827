"""The controller registry and plugin loading: every controller, built-in or plugin, by its name.

:func:`register` (a class decorator) files a subclass of
:class:`~nlhinf.control.protocol.Controller` in :data:`CONTROLLERS` under its
``name``, refusing one that breaks the protocol or takes another's name;
:func:`resolve_controller` loads a plugin (``PATH.py:Class``,
``package.module:Class`` or an installed ``nlhinf.controllers`` entry point) on
first use; :func:`capable` reads a capability off the classes. The built-ins
register when :mod:`nlhinf.control.controllers` is imported, which the
package's ``__init__`` does (``docs/architecture.md``, extension points).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.machinery
import importlib.util
import re
import sys
from pathlib import Path

from ..errors import PluginError
from .protocol import LAYER_CONTRACT, Controller

__all__ = [
    "CONTROLLERS",
    "ENTRY_POINTS",
    "capable",
    "controller_code",
    "load_entry_points",
    "plugin_sources",
    "register",
    "resolve_controller",
    "source_digest",
]

CONTROLLERS: dict[str, type[Controller]] = {}


#: Entry-point group through which installed packages add controllers (``name = "module:Class"``).
ENTRY_POINTS = "nlhinf.controllers"
_NAME = re.compile(r"\A[A-Za-z][A-Za-z0-9_-]{0,40}\Z")  # \Z: "$" would let a trailing newline through (K4)


def register(cls: type[Controller]) -> type[Controller]:
    """Class decorator adding a controller to :data:`CONTROLLERS` under ``cls.name``."""
    name = getattr(cls, "name", None)
    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise PluginError(f"{cls!r} is not a subclass of nlhinf.Controller")
    if not isinstance(name, str) or not _NAME.match(name):
        raise PluginError(f"controller class {cls.__name__} needs a name of letters, digits, '_' or '-'")
    if getattr(cls, "boundary_layer", False):  # the checks of its layer call these on the class (Controller)
        missing = [f for f in LAYER_CONTRACT if not callable(getattr(cls, f, None)) or _owner(cls, f) is Controller]
        if missing:
            raise PluginError(
                f"controller class {cls.__name__} sets boundary_layer = True but lacks the classmethods "
                f"{', '.join(missing)} that the boundary-layer check calls (see nlhinf.Controller)"
            )
    # How a controller is named and drawn, and its place in the paper's comparisons, belong to the controller:
    # a subclass of a registered one (a built-in) is another controller and inherits none of them (its
    # behaviour, robust_term and boundary_layer included, it does inherit).
    if not isinstance(getattr(cls, "label", None), str) or not _own(cls, "label"):
        cls.label = name
    for attr in ("colour", "extends", "baseline"):
        if not _own(cls, attr):
            setattr(cls, attr, getattr(Controller, attr))
    known = CONTROLLERS.get(name)
    # The same class loaded twice (one file as a path and as a module) may register again; any other class of
    # the same name, the built-ins' included, is refused: it would file its runs under the other's name.
    if known is not None and known is not cls and _where(known) != _where(cls):
        raise PluginError(
            f"two controllers are named {name!r}: {_where(known)[1]} in {_where(known)[0]} "
            f"and {_where(cls)[1]} in {_where(cls)[0]}"
        )
    if not _builtin(cls):  # the package's own source is in its code version
        cls._digest = source_digest(cls)
    CONTROLLERS[name] = cls
    return cls


def _owner(cls: type, attr: str) -> type | None:
    """The class of ``cls``'s MRO that defines ``attr`` (None if none does)."""
    return next((k for k in cls.__mro__ if attr in vars(k)), None)


def _own(cls: type, attr: str) -> bool:
    """Whether ``cls`` or a base of it that is neither registered nor :class:`Controller` defines ``attr``."""
    for klass in cls.__mro__:
        if attr in vars(klass):
            return klass is cls or not (klass is Controller or CONTROLLERS.get(getattr(klass, "name", None)) is klass)
    return False


def _source_file(cls: type) -> Path | None:
    path = getattr(sys.modules.get(cls.__module__), "__file__", None)
    return Path(path).resolve() if path else None


def _where(cls: type) -> tuple[str, str]:
    """(source file or module, qualified name) of a class: what tells two controller classes apart."""
    path = _source_file(cls)
    return (str(path) if path is not None else cls.__module__), cls.__qualname__


def source_digest(cls: type) -> str:
    """Hash of the source file of a controller class's module (its runs' code key, with the package's).

    Taken when the class registers, so it is the source that runs. Only the module that defines the
    class is covered: a plugin spread over several files is rerun for a change to that one.
    """
    path = _source_file(cls)
    try:
        data = path.read_bytes() if path is not None else cls.__module__.encode()
    except OSError:
        data = cls.__module__.encode()
    return hashlib.sha256(data).hexdigest()[:16]


def controller_code(code: str, name: str) -> str:
    """The code key of a run of controller ``name``: the package's ``code``, and a plugin's source digest."""
    digest = getattr(CONTROLLERS.get(name), "_digest", None)
    return code if digest is None else f"{code}+{digest}"


class _SourceLoader(importlib.machinery.SourceFileLoader):
    """A controller file's loader that compiles its source at every load and writes no bytecode: Python's cache
    keys a file by its size and its mtime in whole seconds, so an edit within the second that keeps the size
    (a gain 400.0 -> 100.0) would run the old code under the new source's digest (its runs' code key)."""

    def get_code(self, fullname: str):
        return compile(self.get_data(self.path), self.path, "exec", dont_inherit=True)


def _load_class(module_spec: str, attr: str) -> type:
    if module_spec.endswith(".py"):
        path = Path(module_spec)
        if not path.is_file():
            raise PluginError(f"controller file {module_spec} not found")
        key = "nlhinf_plugin_" + hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:12]
        module = sys.modules.get(key)
        if module is None:
            spec = importlib.util.spec_from_file_location(key, path, loader=_SourceLoader(key, str(path)))
            module = importlib.util.module_from_spec(spec)
            sys.modules[key] = module
            try:
                spec.loader.exec_module(module)
            except Exception as exc:
                del sys.modules[key]
                raise PluginError(f"controller file {module_spec} does not load: {type(exc).__name__}: {exc}") from None
    else:
        try:
            module = importlib.import_module(module_spec)
        except ImportError as exc:
            raise PluginError(f"controller module {module_spec} cannot be imported: {exc}") from None
    cls = getattr(module, attr, None)
    if cls is None:
        raise PluginError(f"{module_spec} has no {attr!r}")
    return cls


def load_entry_points() -> None:
    """Register the controllers that installed packages declare in the ``nlhinf.controllers`` entry points."""
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINTS):
        if ep.name in CONTROLLERS:
            continue
        try:
            cls = ep.load()
        except Exception as exc:
            raise PluginError(
                f"entry point {ep.name} = {ep.value} does not load: {type(exc).__name__}: {exc}"
            ) from None
        register(cls)._source = ep.value


def resolve_controller(spec: str) -> str:
    """The registry name of a controller given as a name, ``PATH.py:Class``, ``package.module:Class`` or an
    installed entry point, registering it on first use.

    Raises
    ------
    PluginError
        If nothing of that name is known or the class cannot be loaded.
    """
    if spec in CONTROLLERS:
        return spec
    if ":" in spec:
        module_spec, _, attr = spec.rpartition(":")
        cls = register(_load_class(module_spec, attr))
        cls._source = spec
        return cls.name
    load_entry_points()
    if spec in CONTROLLERS:
        return spec
    raise PluginError(
        f"unknown controller {spec!r} (available: {', '.join(CONTROLLERS)}; or PATH.py:Class, module:Class)"
    )


def capable(capability: str, names=None) -> tuple[str, ...]:
    """The registered controllers (of ``names``, default all) whose class sets ``capability``, in registry order.

    ``capability`` is one of the boolean class attributes of :class:`Controller` (``robust_term``,
    ``boundary_layer``, ``baseline``); the built-ins come first, in :data:`~nlhinf.control.controllers.BUILTIN`'s order.
    """
    chosen = CONTROLLERS if names is None else set(names)
    return tuple(c for c, cls in CONTROLLERS.items() if c in chosen and getattr(cls, capability, False))


def plugin_sources(names) -> tuple[str, ...]:
    """How to load again, in another process, the plugins among ``names`` (their ``PATH:Class`` specs): the
    classes from outside the package (the built-ins are its own) that were loaded from a spec."""
    return tuple(
        CONTROLLERS[n]._source for n in names if not _builtin(CONTROLLERS[n]) and hasattr(CONTROLLERS[n], "_source")
    )


def _builtin(cls: type) -> bool:
    """Whether ``cls`` is the package's own (its source is in the package's code version, not a digest)."""
    return cls.__module__.startswith(f"{__package__}.")

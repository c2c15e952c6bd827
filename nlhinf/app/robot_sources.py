"""Where ``nlhinf import-robot`` finds an arm: a file, ``erd:NAME`` or ``menagerie:NAME[/MODEL]``.

- A path: a URDF or an MJCF file (the reader is chosen by the file's root element).
- ``erd:NAME``: any URDF of the Pinocchio team's example-robot-data (the ``[robots]`` extra): its file stem
  (``kinova``, ``baxter``, ``talos_left_arm``), the folder-qualified ``DESCRIPTION/STEM`` where a stem is not
  unique, or one of the six historic short names (``ur3``, ``ur5``, ``ur10``, ``panda``, ``z1``, ``so101``).
- ``menagerie:NAME[/MODEL]``: a model of MuJoCo Menagerie, from a checkout named by ``--menagerie PATH`` or
  ``MENAGERIE_ROOT``, else from the ``mujoco-menagerie`` package (the ``[robots]`` extra), which downloads a
  model on first use. ``MODEL`` picks one of the folder's files (``ufactory_xarm7/xarm7_nohand``); without it
  the package's default model, or the folder's one file that is not a scene.

Every failure is one line (:class:`~nlhinf.errors.ModelError`) that says what to give instead.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from ..errors import ModelError

__all__ = ["ERD_MODELS", "Source", "erd_models", "erd_urdf", "listing", "menagerie_mjcf", "resolve"]

#: The six short names of earlier versions -> the URDF of example-robot-data, relative to its ``robots/`` folder.
ERD_MODELS = {
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "z1": "z1_description/urdf/z1.urdf",
    "so101": "so_arm_description/urdf/so101.urdf",
}
#: A Menagerie folder or model name: no separators, no '..' (it becomes a path under the checkout).
_MENAGERIE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,99}")


@dataclass(frozen=True)
class Source:
    """A resolved source: the file to read and how the written files name it."""

    path: Path
    label: str


def _erd_root() -> tuple[Path, str]:
    """example-robot-data's ``robots/`` folder and the package's version."""
    from importlib.metadata import PackageNotFoundError, distribution

    try:
        dist = distribution("example-robot-data")
    except PackageNotFoundError:
        raise ModelError("erd: models need example-robot-data: pip install 'nlhinf[robots]'") from None
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))), dist.version


@cache
def erd_models() -> dict[str, str]:
    """Every URDF of the installed example-robot-data by its ``erd:`` name -> its path under ``robots/``.

    Each file answers to ``DESCRIPTION/STEM`` (``ur_description/ur3``); a stem that only one file has answers
    alone too (``kinova``), and the six historic short names keep their files.
    """
    root, _ = _erd_root()
    files = sorted(p.relative_to(root).as_posix() for p in root.rglob("*.urdf") if p.is_file())
    stems: dict[str, list[str]] = {}
    for rel in files:
        stems.setdefault(Path(rel).stem, []).append(rel)
    names = {f"{rel.split('/')[0].removesuffix('_description')}/{Path(rel).stem}": rel for rel in files}
    names.update({stem: rels[0] for stem, rels in stems.items() if len(rels) == 1 and stem not in ERD_MODELS})
    names.update(ERD_MODELS)
    return dict(sorted(names.items()))


def _short(names: dict[str, str]) -> list[str]:
    return [n for n in names if "/" not in n]


def erd_urdf(name: str) -> Path:
    """The URDF of ``erd:NAME``; an unknown name is one line listing the known ones and the path form."""
    names = erd_models()
    root, version = _erd_root()
    if name not in names:
        raise ModelError(
            f"erd:{name} is not in example-robot-data {version} (it has: {', '.join(_short(names))}; "
            f"`import-robot --list` shows every name), or give the URDF's path (under {root})"
        )
    path = root / names[name]
    if not path.is_file():
        raise ModelError(f"erd:{name}: {path} is not in the installed example-robot-data {version}")
    return path


def _menagerie_package():
    """The ``mujoco_menagerie`` module, or None when it is not installed."""
    try:
        import mujoco_menagerie
    except ImportError:
        return None
    return mujoco_menagerie


def _checkout_model(folder: Path, name: str, model: str | None) -> Path:
    """The model file in a checkout's folder: ``MODEL.xml``, the package's default, or the one non-scene file."""
    if model is not None:
        path = folder / f"{model.removesuffix('.xml')}.xml"
        if not path.is_file():
            raise ModelError(f"menagerie:{name}/{model}: {path} does not exist ({_variants(folder)})")
        return path
    package = _menagerie_package()
    if package is not None:
        try:
            robot = package.get(name)
            return folder / robot.entry(robot.default_model).file
        except LookupError:  # a folder the package's registry does not know: fall back to the files
            pass
    files = [p for p in sorted(folder.glob("*.xml")) if not p.stem.startswith("scene")]
    if len(files) != 1:
        raise ModelError(f"menagerie:{name} has several models: give menagerie:{name}/MODEL ({_variants(folder)})")
    return files[0]


def _variants(folder: Path) -> str:
    models = [p.stem for p in sorted(folder.glob("*.xml")) if not p.stem.startswith("scene")]
    return f"its models: {', '.join(models)}" if models else "it holds no model"


def _split_menagerie(spec: str) -> tuple[str, str | None]:
    name, sep, model = spec.partition("/")
    for part in (name, model) if sep else (name,):
        if not _MENAGERIE_NAME.fullmatch(part) or ".." in part:
            raise ModelError(f"menagerie:{spec}: give menagerie:NAME or menagerie:NAME/MODEL (letters, digits, _ . -)")
    return name, model if sep else None


def menagerie_mjcf(spec: str, root: str | None = None) -> Path:
    """The MJCF file of ``menagerie:SPEC`` (``NAME`` or ``NAME/MODEL``).

    Parameters
    ----------
    spec : str
        The part after ``menagerie:``.
    root : str, optional
        A checkout of MuJoCo Menagerie (``--menagerie``); default ``MENAGERIE_ROOT``, else the package.
    """
    name, model = _split_menagerie(spec)
    root = root or os.environ.get("MENAGERIE_ROOT")
    if root:
        folder = Path(root) / name
        if not folder.is_dir():
            raise ModelError(f"menagerie:{name}: {folder} is not a folder (the checkout is {root}; see --list)")
        return _checkout_model(folder, name, model)
    package = _menagerie_package()
    if package is None:
        raise ModelError(
            "menagerie: models need a checkout of mujoco_menagerie (set MENAGERIE_ROOT or give --menagerie PATH) "
            "or the mujoco-menagerie package: pip install 'nlhinf[robots]'"
        )
    return _packaged(package, name, model)


def _packaged(package, name: str, model: str | None) -> Path:
    """The model file from the mujoco-menagerie package's cache, downloaded on first use."""
    try:
        robot = package.get(name)
        entry = robot.entry(model or robot.default_model)
    except LookupError as exc:
        raise ModelError(f"menagerie:{name}: {' '.join(str(exc).split())} (`import-robot --list` names them)") from None
    try:
        folder = robot.path(progress=None)
    except Exception as exc:  # the package's download: any network or archive failure means the same to the user
        raise ModelError(
            f"menagerie:{name} is not in the local cache and could not be downloaded "
            f"({' '.join(str(exc).split())[:120]}): set MENAGERIE_ROOT to a checkout of mujoco_menagerie, or "
            "give --menagerie PATH"
        ) from None
    return Path(folder) / entry.file


def resolve(source: str, menagerie: str | None = None) -> Source:
    """The file behind ``source`` (a path, ``erd:NAME`` or ``menagerie:NAME[/MODEL]``) and its label.

    Raises
    ------
    ModelError
        An unknown name, a missing package or checkout, a file that does not exist: one line with the fix.
    """
    if source.startswith("erd:"):
        path = erd_urdf(source.removeprefix("erd:"))
        return Source(path, f"{source} (example-robot-data {path.name})")
    if source.startswith("menagerie:"):
        path = menagerie_mjcf(source.removeprefix("menagerie:"), menagerie)
        return Source(path, f"{source} (MuJoCo Menagerie {path.parent.name}/{path.name})")
    return Source(Path(source), Path(source).name)


def listing(menagerie: str | None = None) -> list[str]:
    """What each source offers, a line each: example-robot-data's names, Menagerie's arms, the path form."""
    lines = ["a file: PATH to a URDF or an MJCF (.xml) file"]
    try:
        lines.append(f"erd:NAME (example-robot-data {_erd_root()[1]}): {', '.join(erd_models())}")
    except ModelError as exc:
        lines.append(f"erd:NAME: {exc}")
    root = menagerie or os.environ.get("MENAGERIE_ROOT")
    package = _menagerie_package()
    if root:
        folders = sorted(p.name for p in Path(root).iterdir() if p.is_dir() and any(p.glob("*.xml")))
        arms = [r.name for r in package.robots("arm")] if package is not None else folders
        lines.append(f"menagerie:NAME[/MODEL] (checkout {root}), arms: {', '.join(a for a in arms if a in folders)}")
    elif package is not None:
        lines.append(
            f"menagerie:NAME[/MODEL] (mujoco-menagerie), arms: {', '.join(r.name for r in package.robots('arm'))}"
        )
    else:
        lines.append(
            "menagerie:NAME[/MODEL]: set MENAGERIE_ROOT, give --menagerie PATH, or pip install 'nlhinf[robots]'"
        )
    return lines

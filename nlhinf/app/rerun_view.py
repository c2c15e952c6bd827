"""Opening recordings in Rerun as a library call: :func:`view_recordings` (what ``python -m nlhinf view`` runs).

:class:`ViewOptions` holds what the command's options mean; :func:`view_recordings` reads one MCAP recording,
or every controller's recording of one (scenario, seed) of a results folder, checks that they can be overlaid
and that their robot's model compiles, checks where an ``.rrd`` is to be written (or that a Rerun viewer can
be spawned) before anything is begun, then logs them (:func:`nlhinf.app.viewer.log_recordings`) to the
``.rrd`` or to a spawned viewer, and returns :class:`ViewOutputs`. It prints nothing: ``note`` gets a line for
each recording skipped for holding no samples (the command's stderr). In the application layer, beside the
viewer whose functions it calls; the viewer's packages (Rerun, mcap-ros2) are imported only when it runs.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import EmptyRecording, RecordingError

if TYPE_CHECKING:
    from .viewer import Recording

__all__ = ["ViewOptions", "ViewOutputs", "view_recordings"]


@dataclasses.dataclass(frozen=True)
class ViewOptions:
    """What ``view``'s options mean (``python -m nlhinf view --help``).

    Parameters
    ----------
    scenario : str, optional
        With a results folder: the scenario whose recordings to view.
    seed : int, optional
        With a results folder: the seed whose recordings to view.
    save : str or path-like, optional
        Write an ``.rrd`` file there instead of spawning the viewer.
    """

    scenario: str | None = None
    seed: int | None = None
    save: str | os.PathLike | None = None


@dataclasses.dataclass(frozen=True)
class ViewOutputs:
    """What :func:`view_recordings` logged.

    Attributes
    ----------
    recordings : tuple of Recording
        The runs logged, one per controller, all of one (scenario, seed).
    saved : Path, optional
        The ``.rrd`` written (None: logged to a spawned viewer).
    """

    recordings: tuple[Recording, ...]
    saved: Path | None = None


def _read_folder_runs(paths: list[Path], note: Callable[[str], object] | None) -> list[Recording]:
    """The recordings of a results folder's (scenario, seed); those without samples (diverged at t = 0) are
    skipped, each with a note, unless every one is."""
    from .viewer import read_recording

    recordings, empty = [], []
    for p in paths:
        try:
            recordings.append(read_recording(p))
        except EmptyRecording as exc:
            empty.append(exc)
    if not recordings:
        raise empty[0]
    for exc in empty if note is not None else ():
        note(f"nlhinf: note: skipped {exc.path.name}, which holds no samples: {exc.why}")
    return recordings


def _read(path: Path, options: ViewOptions, note: Callable[[str], object] | None) -> list[Recording]:
    """The recordings ``path`` names (a file, or a folder with the options' scenario and seed), of one run."""
    from .viewer import find_runs, read_recording

    if path.is_dir():
        if options.scenario is None or options.seed is None:
            raise RecordingError(f"{path} is a results folder: give --scenario and --seed")
        recordings = _read_folder_runs(find_runs(path, options.scenario, options.seed), note)
    else:
        recordings = [read_recording(path)]
    keys = {(r.meta.get("scenario"), r.meta.get("seed")) for r in recordings}
    if len(keys) > 1:
        raise RecordingError(f"recordings of different runs cannot be overlaid: {sorted(keys)}")
    return recordings


def _check_target(save: Path | None) -> None:
    """Refuse an ``.rrd`` that cannot be written, or, without one, a missing viewer (PATH set where Rerun's
    spawn looks when it lies beside this interpreter)."""
    if save is not None:
        if save.is_dir():
            raise RecordingError(f"--save {save} is a directory: give a file name ending in .rrd")
        if not save.parent.is_dir() or not os.access(save.parent, os.W_OK):
            raise RecordingError(f"cannot write {save}: its folder is missing or not writable")
    elif shutil.which("rerun") is None:
        beside = Path(sys.executable).parent  # a virtual environment's bin, not activated
        if not (beside / "rerun").is_file():
            raise RecordingError(
                "no Rerun viewer on PATH (it comes with rerun-sdk); use --save FILE.rrd to write a file"
            )
        os.environ["PATH"] = f"{beside}{os.pathsep}{os.environ.get('PATH', '')}"  # where Rerun's spawn looks


def view_recordings(
    path: str | os.PathLike, options: ViewOptions = ViewOptions(), *, note: Callable[[str], object] | None = None
) -> ViewOutputs:
    """Log the recordings ``path`` names to an ``.rrd`` (``options.save``) or a spawned Rerun viewer.

    Parameters
    ----------
    path : str or path-like
        An MCAP recording, or a results folder (with ``options.scenario`` and ``options.seed``).
    options : ViewOptions
        The run to view in a folder, and where to save.
    note : callable, optional
        Receives a line per recording skipped for holding no samples.

    Returns
    -------
    ViewOutputs

    Raises
    ------
    RecordingError
        If the viewer extra is not installed, a recording cannot be read, recordings of different runs or
        contents would be overlaid, their robot's model does not compile, the ``.rrd`` cannot be written or
        no viewer can be spawned (each before a viewer is spawned or a file begun).
    """
    try:
        import mcap_ros2  # noqa: F401
        import rerun  # noqa: F401
    except ImportError:
        raise RecordingError("the Rerun viewer is an extra: pip install 'nlhinf[viewer]'") from None
    from .viewer import check_recordings, log_recordings

    recordings = _read(Path(path), options, note)
    model = check_recordings(recordings)  # before a viewer is spawned or a file begun
    save = None if options.save is None else Path(options.save)
    _check_target(save)
    import rerun as rr

    first = recordings[0].meta
    stream = rr.RecordingStream("nlhinf", recording_id=f"{first.get('scenario')}-{first.get('seed')}")
    if save is None:
        stream.spawn()
        log_recordings(recordings, rr_stream=stream, model=model)
        return ViewOutputs(tuple(recordings))
    tmp = save.with_name(f".{save.name}.{os.getpid()}.partial")
    try:
        stream.save(str(tmp))
        log_recordings(recordings, rr_stream=stream, model=model)
        stream.flush()
        stream.disconnect()
        tmp.replace(save)
    finally:
        tmp.unlink(missing_ok=True)
    return ViewOutputs(tuple(recordings), save)

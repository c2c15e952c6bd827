"""PNG plots for the benchmark report (matplotlib, no display needed).

* :func:`error_traces`: per-joint tracking error of the four controllers over
  time for one representative seed (the first of the sweep), like the paper's
  Figures 3-5 and 7-9;
* :func:`ratio_boxplots`: the paired peak-error ratios over seeds, per joint;
* :func:`sensitivity_bars`: which plant parameters order each controller's peak error.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from ..atomic import atomic_write
from ..control.registry import CONTROLLERS

__all__ = ["COLOURS", "error_traces", "ratio_boxplots", "sensitivity_bars"]


class _Colours(Mapping):
    """Controller name -> the colour its class declares (:attr:`nlhinf.control.protocol.Controller.colour`),
    read from the registry at each look-up, so a plugin registered later has its own; a controller that
    declares none (or is not registered in this process) is absent, and the caller's default applies."""

    def __getitem__(self, name: str) -> str:
        colour = getattr(CONTROLLERS.get(name), "colour", None)
        if colour is None:
            raise KeyError(name)
        return colour

    def __iter__(self) -> Iterator[str]:
        return iter([c for c, cls in CONTROLLERS.items() if cls.colour is not None])

    def __len__(self) -> int:
        return len(list(iter(self)))


#: Fixed colour per controller, shared with the Rerun view: a read-only view of the registry's colours.
COLOURS: Mapping[str, str] = _Colours()


def save_figure(fig: Figure, path: str | os.PathLike) -> Path:
    # Figure objects draw without pyplot's global state or a backend switch (Agg renders PNGs).
    path = Path(path)
    with atomic_write(path, "wb") as f:
        fig.savefig(f, format="png", dpi=110)
    return path


def error_traces(traces: dict[str, dict], joints: tuple[str, ...], title: str, path: str | os.PathLike) -> Path:
    """Plot ``traces[controller] = {"t": (N,), "e": (N, n)}`` one panel per joint.

    A trace of one sample (a run that diverged at its second) is drawn as a marker; an empty one (diverged
    at its first sample) only in the legend, as "no samples".
    """
    n = len(joints)
    cols = 2 if n > 3 else 1
    rows = int(np.ceil(n / cols))
    fig = Figure(figsize=(6.5 * cols, 2.2 * rows + 0.6))
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    for j, name in enumerate(joints):
        ax = axes[j % rows, j // rows]
        for c, trace in traces.items():
            t = np.asarray(trace["t"], dtype=float).reshape(-1)
            e = np.asarray(trace["e"], dtype=float).reshape(len(t), n)  # an empty trace reads as [] (1-D)
            label = CONTROLLERS[c].label if len(t) else f"{CONTROLLERS[c].label} (no samples)"
            ax.plot(t, e[:, j], color=COLOURS.get(c), lw=1.0, marker="o" if len(t) == 1 else None, label=label)
        ax.set_ylabel(f"e, {name} (rad)")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=8, ncol=2)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def ratio_boxplots(ratios: dict[str, np.ndarray], joints: tuple[str, ...], title: str, path: str | os.PathLike) -> Path:
    """Box plots of per-seed ratios, ``ratios[label] = (seeds, n)``, one group per joint."""
    labels = list(ratios)
    # one group per joint; at most ~9 inches (about 1000 px) wide, to read on a laptop screen
    fig = Figure(figsize=(min(9.0, 1.2 * len(joints) + 3.0), 3.6))
    ax = fig.subplots()
    width = 0.8 / max(1, len(labels))
    for i, label in enumerate(labels):
        data = [v[np.isfinite(v)] for v in ratios[label].T]
        pos = np.arange(len(joints)) + (i - (len(labels) - 1) / 2) * width
        bp = ax.boxplot(
            data, positions=pos, widths=width * 0.9, patch_artist=True, manage_ticks=False, medianprops={"color": "k"}
        )
        colour = colormaps["tab10"](i)
        for box in bp["boxes"]:
            box.set_facecolor(colour)
            box.set_alpha(0.6)
        ax.plot([], [], color=colour, lw=6, alpha=0.6, label=label)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(np.arange(len(joints)), joints)
    ax.set_ylabel("paired peak-error ratio")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def strongest(ranked: dict[str, list[tuple[str, float, float]]], top: int = 8) -> list[str]:
    """The ``top`` parameters by their largest |rho| over the controllers, strongest first."""
    strength: dict[str, float] = {}
    for rows in ranked.values():
        for name, rho, _ in rows:
            if np.isfinite(rho):
                strength[name] = max(strength.get(name, 0.0), abs(rho))
    return sorted(strength, key=lambda k: -strength[k])[:top]


def sensitivity_bars(ranked: dict[str, list[tuple[str, float, float]]], title: str, path: str | os.PathLike) -> Path:
    """Spearman rho of each plant parameter against each controller's peak error, ``ranked[controller] =
    [(parameter, rho, p), ...]`` (``report.sensitivity``); the ``top`` parameters by largest |rho|."""
    names = strongest(ranked)
    fig = Figure(figsize=(min(9.0, 0.9 * len(names) + 3.0), 3.4))
    ax = fig.subplots()
    width = 0.8 / max(1, len(ranked))
    for i, (c, rows) in enumerate(ranked.items()):
        rho = dict((name, r) for name, r, _ in rows)
        pos = np.arange(len(names)) + (i - (len(ranked) - 1) / 2) * width
        ax.bar(
            pos,
            [rho.get(n, np.nan) for n in names],
            width * 0.9,
            color=COLOURS.get(c, "#444444"),
            label=CONTROLLERS[c].label,
        )
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(np.arange(len(names)), names)
    ax.set_ylim(-1.0, 1.0)
    ax.set_ylabel("Spearman ρ: factor vs peak |e|")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8, ncols=min(4, len(ranked)))
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)

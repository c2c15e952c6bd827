"""nlhinf.analysis.plots: the figures' layout, read from the PNG a user opens."""

import struct

import numpy as np
import pytest

from nlhinf.analysis.plots import error_traces


def _png_size(path) -> tuple[int, int]:
    """(width, height) in pixels, from the PNG's IHDR chunk."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


@pytest.mark.parametrize(
    "joints, size",
    [
        (2, (715, 550)),  # one column: 6.5 in wide, 2.2 in per panel and 0.6 in of title, at 110 dpi
        (3, (715, 792)),  # three panels still in one column
        (4, (1430, 550)),  # from four on, two columns of two rows
    ],
)
def test_error_traces_stack_up_to_three_joints_in_one_column_and_use_two_from_four(tmp_path, joints, size):
    """The panels of an arm of up to three joints (the 2-link, a 3-joint import) sit in one column; four joints
    and more (the RM-10's six) take two columns, so that the figure stays about as tall as it is wide."""
    names = tuple(f"j{i}" for i in range(joints))
    t = np.linspace(0.0, 1.0, 11)
    traces = {"pid": {"t": t, "e": np.outer(t, np.arange(1, joints + 1))}}
    path = error_traces(traces, names, "title", tmp_path / "e.png")
    assert _png_size(path) == size

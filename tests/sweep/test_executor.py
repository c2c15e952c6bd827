"""nlhinf.sweep.executor: a Dask scheduler's address is read as HOST:PORT with a port in 1-65535, at each edge."""

import os

import pytest

from nlhinf.errors import SchedulerError
from nlhinf.sweep.executor import check_scheduler


@pytest.mark.parametrize("port, an_address", [(0, False), (1, True), (65535, True), (65536, False)])
def test_a_scheduler_port_is_taken_from_1_to_65535(port, an_address):
    """Ports 1 and 65535 are addresses: the check goes on to connect (nothing listens there, so it refuses
    them for that, after its timeout); 0 and 65536 are refused as no address, before any connection."""
    pytest.importorskip("distributed", reason="the dask extra (in the test extra) is not installed")
    address = f"tcp://127.0.0.1:{port}"
    with pytest.raises(SchedulerError) as info:
        check_scheduler(address, timeout=0.05)
    message = str(info.value)
    assert ("is not a scheduler address" not in message) == an_address and address in message, message
    assert "\n" not in message


def _slow_then_fail(item):
    """Items of :func:`test_ordered_map_...`: ("ok", x) gives x squared; ("fail", s) raises after s seconds."""
    import time

    kind, x = item
    if kind == "fail":
        time.sleep(x)
        raise ValueError(f"item {x}")
    return os.getpid(), x * x


def test_ordered_map_gives_the_items_results_in_their_order_from_other_processes():
    from nlhinf.sweep.executor import ordered_map

    items = [("ok", x) for x in range(5)]
    started = []
    out = ordered_map(_slow_then_fail, items, 2, started.append)
    assert [r[1] for r in out] == [0, 1, 4, 9, 16] and started == items
    assert os.getpid() not in {r[0] for r in out}
    alone = ordered_map(_slow_then_fail, items, 1)
    assert {r[0] for r in alone} == {os.getpid()} and [r[1] for r in alone] == [0, 1, 4, 9, 16]


@pytest.mark.parametrize("workers", [1, 2])
def test_ordered_map_raises_the_first_failing_items_error_in_their_order_as_one_process_would(workers):
    """The first item fails last (after 0.5 s), the second at once: the error is the first's, as in one process."""
    from nlhinf.sweep.executor import ordered_map

    with pytest.raises(ValueError, match=r"^item 0.5$"):
        ordered_map(_slow_then_fail, [("fail", 0.5), ("fail", 0.0), ("ok", 2)], workers)


def test_ordered_map_ends_with_keyboard_interrupt_on_a_stop_noted_before_it():
    """A Ctrl-C whose raise was lost (nlhinf.interrupt): no item starts, and the stop is delivered once."""
    from nlhinf import interrupt
    from nlhinf.sweep.executor import ordered_map

    for workers in (1, 2):
        started = []
        interrupt.request()
        with pytest.raises(KeyboardInterrupt):
            ordered_map(_slow_then_fail, [("ok", 1), ("ok", 2)], workers, started.append)
        assert not interrupt.requested() and started == []


@pytest.mark.parametrize("count, here", [(0, True), (1, True), (2, False)])
def test_ordered_map_runs_a_single_item_in_this_process(count, here):
    """ordered_map's len(items) <= 1: with two workers, no item or one item runs in this process (no pool is
    forked for it), two items run in other processes; the results in the items' order either way."""
    from nlhinf.sweep.executor import ordered_map

    items = [("ok", x) for x in range(count)]
    out = ordered_map(_slow_then_fail, items, 2)
    assert [r[1] for r in out] == [x * x for x in range(count)]
    assert all((pid == os.getpid()) is here for pid, _ in out)

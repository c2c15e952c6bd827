"""nlhinf.sweep.executor: a Dask scheduler's address is read as HOST:PORT with a port in 1-65535, at each edge."""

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

"""Shared fixtures: the shipped 2-link scenarios, the RM-10 rule scenario and their designs (once per session);
around every test, the controller registry as it was (a plugin registered by one test does not leak); and, for
the whole run, a design cache of its own (never the user's ~/.cache/nlhinf)."""

import dataclasses
import os

import numpy as np
import pytest

from nlhinf import Design
from nlhinf.app.scenario_files import load_scenario
from nlhinf.control.controllers import CONTROLLERS
from nlhinf.design.checked import cached, design_key, make_design


@pytest.fixture(scope="session", autouse=True)
def _design_cache_of_this_run(tmp_path_factory, request):
    """$NLHINF_CACHE (nlhinf.design.checked) points into this run's temporary folder, for the test processes and
    every subprocess they start (they inherit the environment).

    So the suite never writes into the user's ~/.cache/nlhinf, and its speed does not depend on what an earlier
    run left there: every design is computed once per run, then read. The xdist workers share one folder (their
    temporary folders have a common parent), so a design one worker computed the other reads; the cache writes
    each entry whole (a rename), so they never read a torn one. A test about the cache sets its own folder.
    """
    base = tmp_path_factory.getbasetemp()
    if hasattr(request.config, "workerinput"):  # a pytest-xdist worker: basetemp is <the run's basetemp>/<worker>
        base = base.parent
    folder = base / "nlhinf-cache"
    saved = os.environ.get("NLHINF_CACHE")
    os.environ["NLHINF_CACHE"] = str(folder)
    yield folder
    if saved is None:
        del os.environ["NLHINF_CACHE"]
    else:
        os.environ["NLHINF_CACHE"] = saved


@pytest.fixture(autouse=True)
def _registry_as_before():
    """The registry is global: each test leaves it as it found it."""
    saved = dict(CONTROLLERS)
    yield
    CONTROLLERS.clear()
    CONTROLLERS.update(saved)


@pytest.fixture(scope="session")
def two_link():
    return load_scenario("two_link")


@pytest.fixture(scope="session")
def two_link_design(two_link):
    return make_design(two_link)


@pytest.fixture(scope="session")
def rm10_rule():
    return load_scenario("rm10_rule")


@pytest.fixture(scope="session")
def rm10_design(rm10_rule, _design_cache_of_this_run):
    """make_design(rm10_rule), kept in this run's design cache: it takes seconds (its bounds over the 6-DOF box),
    and the files that use it may run on either xdist worker; the later one reads it (bit for bit, as cached)."""
    return cached("test-design", design_key(rm10_rule), lambda: make_design(rm10_rule), Design)


@pytest.fixture(scope="session")
def paper():
    return load_scenario("two_link_paper")


def thin_layer(two_link, wu):
    """two_link at 1 kHz with R = wu^2 I and a boundary layer (epsilon = 1e-6) far too thin for the rate, 2 s."""
    return two_link.replace(
        weights=dataclasses.replace(two_link.weights, R=wu**2 * np.eye(2)),
        robust=dataclasses.replace(two_link.robust, epsilon=1e-6),
        timing=dict(duration=2.0),
    )


@pytest.fixture(scope="session")
def bench_folder(tmp_path_factory):
    """A complete bench of this code (``docs`` accepts it): two_link, seeds 0 and 1, the NL PD and the NL PID, no
    recordings, speed or profile (about 2 s). Copy it before changing it."""
    import contextlib
    import io

    from nlhinf.app.cli import main

    out = tmp_path_factory.mktemp("bench") / "results"
    argv = ["bench", "two_link", "--seeds", "2", "--controllers", "nlpd,nlpid", "--no-speed", "--no-record"]
    with contextlib.redirect_stdout(io.StringIO()):
        assert main([*argv, "--no-robustness", "--out", str(out)]) == 0
    return out

"""Shared fixtures: the shipped 2-link scenarios, the RM-10 rule scenario and their designs (once per session);
and, around every test, the controller registry as it was (a plugin registered by one test does not leak)."""

import dataclasses

import numpy as np
import pytest

from nlhinf.control.controllers import CONTROLLERS
from nlhinf.design.checked import make_design
from nlhinf.io.scenario_files import load_scenario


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
def rm10_design(rm10_rule):
    return make_design(rm10_rule)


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

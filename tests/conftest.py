"""Shared fixtures: the shipped 2-link scenarios and their designs (computed once per session)."""

import pytest

from nlhinf.controllers import make_design
from nlhinf.scenarios import load_scenario


@pytest.fixture(scope="session")
def two_link():
    return load_scenario("two_link")


@pytest.fixture(scope="session")
def two_link_design(two_link):
    return make_design(two_link)


@pytest.fixture(scope="session")
def paper():
    return load_scenario("two_link_paper")

"""Shared fixtures of the test suite."""

import pytest


@pytest.fixture(scope="session")
def paper_scenarios():
    import offroad

    return {size: offroad.scenarios.paper(size) for size in (50, 100, 200)}

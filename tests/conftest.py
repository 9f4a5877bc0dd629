"""Shared fixtures: OpenMM platforms, the opt-in ``validate`` marker (pattern of hoomd's
conftest.py and pytest_plugin_validate.py)."""

from __future__ import annotations

import openmm
import pytest

AVAILABLE = {openmm.Platform.getPlatform(i).getName()
             for i in range(openmm.Platform.getNumPlatforms())}


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--validate", action="store_true", default=False,
                     help="also run the long statistical validation tests")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--validate"):
        return
    skip = pytest.mark.skip(reason="long validation test: run with --validate")
    for item in items:
        if "validate" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(params=["Reference", "CPU", "CUDA", "OpenCL", "HIP"])
def platform(request: pytest.FixtureRequest) -> str:
    """Every OpenMM platform present on this machine (GPU ones skip cleanly)."""
    if request.param not in AVAILABLE:
        pytest.skip(f"OpenMM platform {request.param} is not available")
    return request.param

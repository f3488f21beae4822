"""pytest set-up: the sph2d build to test, and the --runslow switch for nightly-only tests."""

import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False, help="run the slow tests too")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long test, run only with --runslow (nightly)")
    # matplotlib 3.8 calls pyparsing names that pyparsing 3.2 deprecates: noise, not ours
    config.addinivalue_line("filterwarnings", "ignore:.*deprecated - use:DeprecationWarning")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="slow: needs --runslow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def build_dir() -> pathlib.Path:
    return pathlib.Path(os.environ.get("SPH2D_BUILD", REPO / "build"))


@pytest.fixture(scope="session")
def sph2d(build_dir) -> str:
    exe = build_dir / "bin" / "sph2d"
    if not exe.exists():
        pytest.fail(f"{exe} is missing: run `make` first")
    return str(exe)


@pytest.fixture(scope="session")
def io_fault(build_dir) -> str:
    """The LD_PRELOAD object that makes writes fail on request (core/tests/preload/io_fault.c)."""
    so = build_dir / "tests" / "preload" / "io_fault.so"
    if not so.exists():
        pytest.fail(f"{so} is missing: run `make test-py`, which builds it")
    return str(so)

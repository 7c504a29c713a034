from pathlib import Path

import pytest

from models import DriveParameters

#: The slow tests, one pytest node id (a module, a test, or one parametrization) per line, each with its
#: measured duration; ``pytest -m "not slow"`` leaves them out (the quick subset), CI runs everything.
SLOW_TESTS = Path(__file__).with_name("slow_tests.txt")


def slow_test_ids() -> set:
    """The entries of ``tests/slow_tests.txt``, comments dropped."""
    entries = (line.split("#", 1)[0].strip() for line in SLOW_TESTS.read_text(encoding="utf-8").splitlines())
    return {e for e in entries if e}


def pytest_collection_modifyitems(config, items):
    """Mark ``slow`` every test that ``tests/slow_tests.txt`` names, by its module, its function (all its
    parametrizations) or its exact node id; a test can also carry ``@pytest.mark.slow`` itself."""
    slow = slow_test_ids()
    for item in items:
        module, _, name = item.nodeid.partition("::")
        if {item.nodeid, f"{module}::{name.split('[', 1)[0]}", module} & slow:
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="session")
def base():
    """The default (paper base case) parameters."""
    return DriveParameters()

import pytest

from models import DriveParameters


@pytest.fixture(scope="session")
def base():
    """The default (paper base case) parameters."""
    return DriveParameters()

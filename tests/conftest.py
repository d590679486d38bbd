import pytest

import tora


@pytest.fixture(scope="session")
def paper():
    """The paper's configuration (Sec. V)."""
    return tora.Config()

"""Small settings so that each test makes its environments in well under a second."""

import pytest

# The validation homes (10) and few episodes per home: quick to make, still varied.
SMALL = dict(scenes="val", episodes_per_scene=4, sounds="train")


@pytest.fixture
def small():
    return dict(SMALL)

"""Fixtures shared by the test modules."""

from __future__ import annotations

import pytest

import idlearn


@pytest.fixture(scope="module")
def model() -> idlearn.Model:
    """The shipped UR5, one per test module; a test that changes a model builds its own."""
    return idlearn.Model.ur5()

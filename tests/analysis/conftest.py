"""Fixtures for the analysis tests."""

from __future__ import annotations

import pandas as pd
import pytest
from analysis_study import build_study


@pytest.fixture
def study() -> tuple[pd.DataFrame, pd.DataFrame]:
    """(handshakes, subjects) of the hand-built four-subject study, fresh for each test."""
    return build_study()

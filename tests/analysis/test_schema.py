from __future__ import annotations

import pytest

from quadshake_cli.analysis.schema import SchemaError, check_handshakes, check_subjects


def test_good_study_passes(study):
    handshakes, subjects = study
    check_handshakes(handshakes, ("dtw_m",))
    check_subjects(subjects)


def test_missing_column_and_unknown_values_are_named(study):
    handshakes, subjects = study
    with pytest.raises(SchemaError, match="slot"):
        check_handshakes(handshakes.drop(columns=["slot"]))
    handshakes.loc[0, "category"] = "warmup"
    with pytest.raises(SchemaError, match="warmup"):
        check_handshakes(handshakes)
    subjects.loc[0, "rating"] = "ecstatic"
    with pytest.raises(SchemaError, match="ecstatic"):
        check_subjects(subjects)

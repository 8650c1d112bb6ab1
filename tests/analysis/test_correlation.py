from __future__ import annotations

import numpy as np
import pytest

from quadshake_cli.analysis.correlation import (
    correlation_matrix,
    correlation_table,
    subject_features,
)


def test_features_are_per_subject_means_of_optimized_handshakes(study):
    handshakes, subjects = study
    feats = subject_features(handshakes, subjects)
    assert feats.loc["01", "amplitude_error_pct"] == pytest.approx(20.0)
    assert feats.loc["03", "amplitude_error_pct"] == pytest.approx(10.0)
    assert feats.loc["04", "satisfaction"] == 0.0 and feats.loc["01", "satisfaction"] == 2.0


def test_pearson_matches_numpy(study, spec):
    handshakes, subjects = study
    corr = correlation_matrix(handshakes, subjects)
    a = [v[1] for v in spec.SUBJECTS.values()]
    k = [v[3] for v in spec.SUBJECTS.values()]
    assert corr.loc["optimum_amplitude_cm", "optimum_stiffness"] == pytest.approx(
        np.corrcoef(a, k)[0, 1]
    )
    assert np.allclose(np.diag(corr.to_numpy()), 1.0)
    table = correlation_table(handshakes, subjects)
    assert len(table.rows) == corr.shape[0] and table.rows[0][1] == "1.00"


def test_constant_columns_are_dropped(study):
    handshakes, subjects = study
    subjects["optimum_stiffness"] = 100.0
    assert "optimum_stiffness" not in correlation_matrix(handshakes, subjects).columns

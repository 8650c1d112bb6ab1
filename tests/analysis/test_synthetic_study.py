from __future__ import annotations

import numpy as np
import pandas as pd
import yaml

from quadshake_cli.analysis.synthetic import ToyHand, synthetic_frame
from quadshake_cli.analysis.synthetic_study import write_synthetic_study
from quadshake_cli.records.recording import Recording, write_recording


def test_layout_and_counts(tmp_path):
    folders = write_synthetic_study(
        tmp_path, 2, np.random.default_rng(0), training_pairs=3, validation_pairs=2
    )
    assert [f.name for f in folders] == ["01", "02"]
    summary = yaml.safe_load((folders[0] / "session.yaml").read_text())
    assert summary["pilot"] is True and summary["simulated"] is True
    assert [t["phase"] for t in summary["trials"]] == ["training"] * 3 + ["optimized"] + [
        "validation"
    ] * 2
    assert len(list((folders[0] / "handshakes").glob("*.csv"))) == 3 * 2 + 1 + 2 * 2
    for t in summary["trials"][4:]:
        opt = t["handshakes"][t["optimized_slot"]]
        assert opt == summary["optimum"]["handshake"]


def test_synthetic_csv_through_the_records_writer_reads_back_like_pandas(tmp_path):
    frame = synthetic_frame(
        3.0, 2.0, 100.0, ToyHand(0.03, 2.0), np.random.default_rng(1), hand_known=False
    )
    write_recording(tmp_path / "a.csv", Recording.from_frame(frame))
    frame.to_csv(tmp_path / "b.csv", index=False, float_format="%.7g")
    assert pd.read_csv(tmp_path / "a.csv").equals(pd.read_csv(tmp_path / "b.csv"))

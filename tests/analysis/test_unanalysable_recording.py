"""A recording whose metrics cannot be computed (the DTW kernel runs out of memory on a CSV far
longer than any handshake) is skipped with one warning naming it; the rest is analysed."""

import io
from pathlib import Path

import pandas as pd
import pytest

from quadshake_cli.analysis import batch
from quadshake_cli.analysis.loader import load_sessions
from quadshake_cli.cli.environment import Environment
from quadshake_cli.cli.main import run

TINY = str(Path(__file__).resolve().parents[1] / "data" / "tiny.yaml")


@pytest.fixture(scope="module")
def sessions(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("sessions")
    env = Environment(stdout=io.StringIO(), stderr=io.StringIO(), stdin=io.StringIO())
    argv = ["session", "start", "--subject", "01", "--protocol", TINY, "--sessions-dir", str(root)]
    assert run([*argv, "--virtual-subject", "2", "--no-input", "--seed", "4"], env) == 0
    return root


def test_a_recording_the_dtw_cannot_hold_is_skipped_with_one_warning(sessions, monkeypatch):
    long_csv = sessions / "01" / "handshakes" / "OPT.csv"
    frame = pd.read_csv(long_csv)
    limit = max(len(pd.read_csv(p)) for p in long_csv.parent.glob("*.csv"))
    later = frame.assign(t_s=frame["t_s"] + frame["t_s"].iloc[-1] + 0.001)
    pd.concat([frame, later, later]).to_csv(long_csv, index=False)  # longer than any other
    real = batch.recording_metrics

    def metrics_that_run_out_of_memory(path, *args):
        """The metrics, with a DTW kernel that cannot hold more rows than the real recordings."""
        if len(pd.read_csv(path)) > limit:
            raise MemoryError("DTW kernel failed with status -1")
        return real(path, *args)

    monkeypatch.setattr(batch, "recording_metrics", metrics_that_run_out_of_memory)
    data = load_sessions(sessions, include_pilot=True, workers=1)
    named = [w for w in data.warnings if "OPT.csv" in w]
    assert len(named) == 1 and "MemoryError" in named[0] and len(data.warnings) == 1
    rows = data.handshakes.set_index("trial_id")
    assert rows.loc["OPT", "dtw_m"] != rows.loc["OPT", "dtw_m"]  # NaN: skipped
    others = data.handshakes[data.handshakes["trial_id"] != "OPT"]
    assert len(others) == 6 and others["dtw_m"].notna().all()
    assert len(data.subjects) == 1

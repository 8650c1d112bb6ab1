"""The records of a deterministic run stay bit-identical: the CSV of one simulated handshake, and
the session.yaml, events.jsonl, CSVs and insilico.jsonl line of a one-subject tiny study (on the
simulator and without physics), hashed with the fields that differ run to run removed.

Renew a hash only in a commit that changes the records on purpose and says why.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
import yaml

TINY = Path(__file__).resolve().parents[1] / "data" / "tiny.yaml"

#: fields that differ run to run (wall-clock times, the tool's version, hashes over those) or that
#: a newer schema adds on purpose (schema_version, checked on its own in test_schema.py)
VOLATILE = {"t", "started_at", "tool_version", "events_log", "schema_version", "elapsed_s"}

EXPECTED = {
    "sim_handshake_csv": "bb97db47de61a669457aa6b67cbe2a7f2f7cfefc27d59d1a27c3cd56c89f0ebe",
    "pybullet_session_yaml": "db4b5aab058663d2682b3c3e204420a206e7ec113af99d2e3df3dabc1ba9ad34",
    "pybullet_events": "a7b4d42418d588db0e98505eefe20fc23323bf005a50dc00a54db390bf224182",
    "pybullet_csvs": "375fc37a6cbce1ec654608a7ba2fb189f53bc6c2244f84396cfd68f448d669ef",
    "none_insilico_line": "804e83f30d6e6b261342ede1a774294e967ae0e076db8c0e48b50ea8401ff797",
}


def _strip(value):
    if isinstance(value, dict):
        return {k: _strip(v) for k, v in value.items() if k not in VOLATILE}
    if isinstance(value, list):
        return [_strip(v) for v in value]
    return value


def _digest(value) -> str:
    text = json.dumps(_strip(value), sort_keys=False, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sim_handshake_csv(tmp_path: Path) -> bytes:
    from quadshake_cli.hal.sim.hand import HandParams
    from quadshake_cli.hal.sim.robot import SimRobot
    from quadshake_cli.handshake.params import Handshake

    with SimRobot(hand=HandParams(), seed=5) as robot:
        recording = robot.perform(Handshake(4.0, 2.0, 120.0, 0.6))
    path = tmp_path / "one.csv"
    recording.save_csv(path)
    return path.read_bytes()


def tiny_study(tmp_path: Path, physics: str) -> Path:
    from quadshake_cli.study.insilico import make_tasks, run_study
    from quadshake_cli.study.protocol import load_protocol
    from quadshake_cli.study.virtual_cohort import load_cohort

    out = tmp_path / physics
    tasks = make_tasks(load_protocol(TINY), load_cohort("default"), 1, 1, out, physics)
    (outcome,) = run_study(tasks, workers=1)
    assert outcome.ok, outcome.error
    return out


def digests(tmp_path: Path) -> dict[str, str]:
    found = {"sim_handshake_csv": _sha(sim_handshake_csv(tmp_path))}
    folder = tiny_study(tmp_path, "pybullet") / "sim001"
    found["pybullet_session_yaml"] = _digest(yaml.safe_load((folder / "session.yaml").read_text()))
    events = [json.loads(line) for line in (folder / "events.jsonl").read_text().splitlines()]
    found["pybullet_events"] = _digest(events)
    csvs = sorted((folder / "handshakes").glob("*.csv"))
    found["pybullet_csvs"] = _digest({p.name: _sha(p.read_bytes()) for p in csvs})
    lines = (tiny_study(tmp_path, "none") / "insilico.jsonl").read_text().splitlines()
    found["none_insilico_line"] = _digest([json.loads(line) for line in lines])
    return found


@pytest.mark.slow
def test_records_of_a_deterministic_run_are_unchanged(tmp_path):
    assert digests(tmp_path) == EXPECTED

"""A subject's summary as its event log says, whatever session.yaml says.

events.jsonl is the truth; session.yaml is a summary of it, stamped with the log's event count and
SHA-256 (records.SessionRecords.write_summary). Readers that must not write (`session show`,
`analyze`) take the summary from here: rebuilt from the events when session.yaml is missing or
disagrees with them, with the belief a crash cut off recomputed from the recorded answers — and a
one-line note saying so. Nothing is written.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from quadshake_cli.study.errors import CorruptRecords
from quadshake_cli.study.records import EVENTS_FILE, SessionRecords
from quadshake_cli.study.session import Session


def missing_belief(session: Session) -> dict[str, Any] | None:
    """The 'belief' event a crash left out after the last training answer (None if none is)."""
    if not session.belief_pending:
        return None
    from quadshake_cli.study.learner import StudyLearner
    from quadshake_cli.study.protocol import protocol_from_mapping

    protocol = protocol_from_mapping(session.started["protocol"], source="protocol snapshot")
    learner = StudyLearner(
        protocol.learner_settings(), protocol.ranges, session.candidates, session.seed
    )
    answers = [
        (t.handshakes["A"], t.handshakes["B"], t.answer) for t in session.answered("training")
    ]
    belief = learner.belief(answers)
    return {"type": "belief", "answers": len(answers), "rebuilt": True, **learner.summary(belief)}


def session_truth(folder: Path) -> tuple[dict[str, Any], list[str]]:
    """(the summary of folder's events, notes): one note naming the folder if session.yaml was
    missing, unreadable or disagreed with the log, one if a belief had to be recomputed.
    A folder without events.jsonl (a synthetic study's) gives its session.yaml as it is.
    Raises CorruptRecords / SessionNotFound (StudyError) if the log itself cannot be read."""
    folder = Path(folder)
    records = SessionRecords(folder.parent, folder.name)
    if not (folder / EVENTS_FILE).exists():  # a summary-only folder (a synthetic study)
        return records.read_summary(), []
    records.require()
    session = Session.from_events(records.events())
    notes: list[str] = []
    try:
        why = records.summary_disagreement()
    except CorruptRecords:
        why = "session.yaml cannot be read"
    belief = missing_belief(session)
    if belief is not None:
        session.apply(belief)
        notes.append(
            f"{folder}: the belief after {belief['answers']} training answer(s) is missing "
            "(a crash); recomputed from the recorded answers"
        )
    if why is not None:
        notes.append(f"{folder}: {why}; the summary was rebuilt from events.jsonl")
    return session.summary(), notes

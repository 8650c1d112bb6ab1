"""Errors of the study layer (their exit statuses: cli/exit_codes.py)."""

from __future__ import annotations


class StudyError(RuntimeError):
    """An expected failure of a study command; str() is one line for the operator."""


class InvalidSubject(StudyError):
    """A subject ID that could escape the sessions folder or is otherwise unusable."""


class SessionExists(StudyError):
    """The subject already has records; they are never overwritten."""


class ResourceLocked(StudyError):
    """Another process holds the subject's records or the robot (study/lock.py)."""


class SessionNotFound(StudyError):
    """No session of that subject in the sessions folder."""


class ResumeMismatch(StudyError):
    """A resume with another backend, robot or responder than the session started with."""


class RecordsUnwritable(StudyError):
    """The records cannot be written (permissions, a full disk, a file where a folder should be);
    nothing was changed."""


class CorruptRecords(StudyError):
    """A session's records cannot be read; they are left untouched."""


class MissingAnswer(StudyError):
    """--no-input was given and an answer was needed."""


class InterruptedSession(StudyError):
    """The operator stopped the session (q or Ctrl-C); it was saved as interrupted."""

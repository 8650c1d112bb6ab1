"""Errors of the study layer, each with the exit status the CLI gives it."""

from __future__ import annotations


class StudyError(RuntimeError):
    """An expected failure of a study command; str() is one line for the operator."""

    exit_code = 1


class InvalidSubject(StudyError):
    """A subject ID that could escape the sessions folder or is otherwise unusable."""

    exit_code = 2


class SessionExists(StudyError):
    """The subject already has records; they are never overwritten."""

    exit_code = 5


class ResourceLocked(StudyError):
    """Another process holds the subject's records or the robot (study/lock.py)."""

    exit_code = 5


class SessionNotFound(StudyError):
    exit_code = 1


class ResumeMismatch(StudyError):
    """A resume with another backend, robot or responder than the session started with."""

    exit_code = 2


class RecordsUnwritable(StudyError):
    """The records cannot be written (permissions, a full disk, a file where a folder should be);
    nothing was changed."""

    exit_code = 1


class CorruptRecords(StudyError):
    """A session's records cannot be read; they are left untouched."""

    exit_code = 1


class MissingAnswer(StudyError):
    """--no-input was given and an answer was needed."""

    exit_code = 1


class InterruptedSession(StudyError):
    """The operator stopped the session (q or Ctrl-C); it was saved as interrupted."""

    exit_code = 130

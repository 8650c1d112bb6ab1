"""Where the data that ships with quadshake lives: robot models, protocols, cohorts.

An installed wheel carries them inside the package (``quadshake_cli/_data/``); a checkout or an
editable install finds them at the repository root.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """The folder ``name`` (robots, protocols or cohorts) from the wheel or the repository."""
    packaged = _PACKAGE / "_data" / name
    if packaged.is_dir():
        return packaged
    return _PACKAGE.parent / name


def robots_dir() -> Path:
    return data_dir("robots")


def protocols_dir() -> Path:
    return data_dir("protocols")


def cohorts_dir() -> Path:
    return data_dir("cohorts")

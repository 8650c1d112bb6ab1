"""One retry for the emulator's known fault, nothing else.

The emulated FR leg sometimes folds to a joint limit under the virtual hand (PositionProtect,
issue 11, seen in about one quiet full run in three). A Go1 test whose failure says exactly that
is run once more, in a fresh tmp_path, with a warning; any other failure fails at once.
"""

from __future__ import annotations

import warnings

import pytest

FOLD = "within 0.087 rad of its limits"  # the PositionProtect message of a folded leg
GO1_TESTS = ("tests/hal/go1/", "tests/cli/test_session_go1.py")


@pytest.hookimpl(tryfirst=True)
def pytest_pyfunc_call(pyfuncitem):
    if not any(part in pyfuncitem.nodeid for part in GO1_TESTS):
        return None
    names = pyfuncitem._fixtureinfo.argnames
    args = {name: pyfuncitem.funcargs[name] for name in names}
    try:
        pyfuncitem.obj(**args)
    except Exception as exc:
        if FOLD not in str(exc):
            raise
        warnings.warn(f"{pyfuncitem.nodeid}: the emulated leg folded; run once more", stacklevel=1)
        if "tmp_path" in args:
            args["tmp_path"] = args["tmp_path"] / "retry"
            args["tmp_path"].mkdir()
        pyfuncitem.obj(**args)
    return True

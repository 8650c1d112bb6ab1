"""The one atomic write and the JSON-lines reader/appender with torn tails."""

from __future__ import annotations

import os

import pytest

from quadshake_cli.records import jsonl
from quadshake_cli.records.atomic import atomic_write_text


def test_a_write_broken_off_half_way_leaves_the_old_file(tmp_path):
    """(A SIGKILL half-way is tested through study.records.atomic_write_text.)"""
    target = tmp_path / "a.txt"
    atomic_write_text(target, "old\n")

    def full_disk() -> None:
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError):
        atomic_write_text(target, "new\n" * 1000, full_disk)
    assert target.read_text() == "old\n"
    assert (tmp_path / ".a.txt.tmp").read_text() == "new\n" * 500  # the half, never renamed
    atomic_write_text(target, "new\n")
    assert target.read_text() == "new\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]


def test_a_torn_last_line_is_ignored_and_a_bad_inner_line_is_an_error(tmp_path):
    path = tmp_path / "e.jsonl"
    path.write_bytes(jsonl.encode_line({"n": 1}) + jsonl.encode_line({"n": 2}) + b'{"n": 3')
    assert [v for _, _, v in jsonl.read_lines(path)] == [{"n": 1}, {"n": 2}]
    path.write_bytes(b'{"n": 1}\n{"n": \n{"n": 3}\n')
    with pytest.raises(jsonl.BadLine, match="line 2 is not valid JSON"):
        list(jsonl.read_lines(path))
    seen = []
    kept = [v for _, _, v in jsonl.read_lines(path, on_bad=seen.append)]
    assert kept == [{"n": 1}, {"n": 3}] and [b.number for b in seen] == [2]
    path.write_bytes(b'{"n": 1}\n\xff\xfe\n')
    with pytest.raises(jsonl.BadLine, match="line 2 is not UTF-8 text"):
        list(jsonl.read_lines(path))


def test_seal_moves_a_torn_tail_aside_and_completes_a_whole_one(tmp_path):
    path = tmp_path / "e.jsonl"
    path.write_bytes(b'{"n":1}\n{"n":')
    sealed = jsonl.seal_tail(path)
    assert path.read_bytes() == b'{"n":1}\n'
    assert sealed.torn.name.startswith("e.jsonl.torn-") and sealed.torn.read_bytes() == b'{"n":'
    assert sealed.torn_bytes == 5 and not sealed.newline
    path.write_bytes(b'{"n":1}\n{"n":2}')
    assert jsonl.seal_tail(path).newline
    assert path.read_bytes() == b'{"n":1}\n{"n":2}\n'
    assert jsonl.seal_tail(path) == jsonl.Sealed()


def test_append_is_whole_lines_and_a_failed_write_is_cut_back(tmp_path):
    path = tmp_path / "e.jsonl"
    path.write_bytes(b'{"n":1}\n')
    fd = os.open(path, os.O_WRONLY | os.O_APPEND)
    try:
        jsonl.append_line(fd, jsonl.encode_line({"n": 2, "t": (1, 2)}))

        def fail() -> None:
            raise OSError(28, "No space left on device")

        with pytest.raises(OSError):
            jsonl.append_line(fd, jsonl.encode_line({"n": 3}), halfway=fail)
    finally:
        os.close(fd)
    assert path.read_bytes() == b'{"n":1}\n{"n":2,"t":[1,2]}\n'

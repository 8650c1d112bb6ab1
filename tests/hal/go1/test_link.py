"""UDP link over real sockets on 127.0.0.1: explicit address, filtering and counting, last state."""

from __future__ import annotations

import re
import socket
import struct
from collections.abc import Iterator
from pathlib import Path

import pytest

import quadshake_cli.hal.go1 as go1_pkg
from quadshake_cli.hal.go1.link import LinkError, RobotAddress, UdpLink
from quadshake_cli.hal.go1.wire import (
    LowCmd,
    LowState,
    MotorCmd,
    crc32_words,
    decode_low_cmd,
    encode_low_state,
    encrypt_crc_word,
)

pytestmark = pytest.mark.udp  # real time against 127.0.0.1: one at a time (tests/conftest.py)

LOOPBACK = "127.0.0.1"
NOT_ROBOTS = {LOOPBACK, "0.0.0.0", "255.255.255.255"}  # loopback, and addresses we refuse


@pytest.fixture
def robot() -> Iterator[socket.socket]:
    """A bare UDP socket playing the robot's side on loopback."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((LOOPBACK, 0))
    sock.settimeout(2.0)
    yield sock
    sock.close()


@pytest.fixture
def link(robot: socket.socket) -> Iterator[UdpLink]:
    with UdpLink(RobotAddress(LOOPBACK, robot.getsockname()[1]), local_host=LOOPBACK) as lnk:
        yield lnk


def state(tick: int) -> LowState:
    return LowState(tick=tick)


def test_commands_arrive_from_the_bound_port(link: UdpLink, robot: socket.socket) -> None:
    cmd = LowCmd()
    cmd.motors[1] = MotorCmd(0x0A, 0.75, 0.0, 1.5, 20.0, 1.0)
    assert link.send(cmd)
    data, source = robot.recvfrom(2048)
    assert len(data) == 614 and source == link.local_address
    assert decode_low_cmd(data) == cmd
    assert link.stats.sent == 1


def test_poll_keeps_newest_good_state_and_counts_drops(link: UdpLink, robot: socket.socket) -> None:
    assert link.poll() is None and link.last_state is None
    to = link.local_address
    good = encode_low_state(state(7))
    robot.sendto(good, to)
    assert link.wait(1.0).tick == 7

    corrupt = bytearray(encode_low_state(state(8)))
    corrupt[100] ^= 0x01
    bad_head = bytearray(encode_low_state(state(9)))
    bad_head[0] = 0x00
    robot.sendto(bytes(corrupt), to)
    robot.sendto(good[:600], to)  # truncated
    robot.sendto(good + b"\0", to)  # too long
    robot.sendto(bytes(bad_head), to)
    robot.sendto(encode_low_state(state(10)), to)  # the only good one
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as stranger:
        stranger.bind((LOOPBACK, 0))
        stranger.sendto(encode_low_state(state(11)), to)  # valid packet, wrong sender
    assert link.wait(1.0).tick == 10
    # the stranger's datagram may arrive after the robot's last one: drain until all six are in
    for _ in range(100):
        if link.stats.received >= 7:
            break
        link.wait(0.01)
    stats = link.stats
    assert (stats.bad_crc, stats.bad_length, stats.bad_head, stats.foreign) == (1, 2, 1, 1)
    assert stats.accepted == 2 and stats.dropped == 5 and stats.received == 7
    assert link.last_state.tick == 10  # the foreign state (tick 11) was not taken


def test_poll_returns_only_the_newest_of_a_burst(link: UdpLink, robot: socket.socket) -> None:
    for tick in range(5):
        robot.sendto(encode_low_state(state(tick)), link.local_address)
    got = None
    for _ in range(100):
        got = link.wait(0.05) or got
        if link.stats.accepted == 5:
            break
    assert got.tick == 4 and link.last_state.tick == 4
    assert link.poll() is None and link.last_state.tick == 4  # kept across empty polls


def test_transformed_crc_is_expected_with_level_flag_ee(
    link: UdpLink, robot: socket.socket
) -> None:
    packet = bytearray(encode_low_state(LowState(level_flag=0xEE, tick=3)))
    robot.sendto(bytes(packet), link.local_address)  # plain CRC with 0xEE: rejected (SDK rule)
    crc = crc32_words(packet, 200)
    struct.pack_into("<I", packet, 803, encrypt_crc_word(crc))
    robot.sendto(bytes(packet), link.local_address)
    assert link.wait(1.0).tick == 3
    assert link.stats.bad_crc == 1


def test_wait_times_out_without_state(link: UdpLink) -> None:
    assert link.wait(0.02) is None


def test_encrypted_crc_option(robot: socket.socket) -> None:
    address = RobotAddress(LOOPBACK, robot.getsockname()[1])
    with UdpLink(address, local_host=LOOPBACK, encrypt_crc=True) as lnk:
        lnk.send(LowCmd())
        data = robot.recv(2048)
    assert decode_low_cmd(data, encrypt_crc=True) == LowCmd()


@pytest.mark.parametrize(
    ("host", "port"),
    [
        ("", 8007),
        ("  ", 8007),
        ("0.0.0.0", 8007),
        (LOOPBACK, 0),
        (LOOPBACK, 70000),
        (LOOPBACK, "8"),
    ],
)
def test_address_must_be_explicit_and_valid(host: str, port: int) -> None:
    with pytest.raises(LinkError):
        RobotAddress(host, port)


def test_link_requires_an_address() -> None:
    with pytest.raises(LinkError):
        UdpLink(None)  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        UdpLink()  # type: ignore[call-arg]


def test_no_robot_address_is_written_in_the_backend() -> None:
    ipv4 = re.compile(r"\b(\d{1,3})\.(\d{1,3})\.(\d{1,3})\.(\d{1,3})\b")
    for path in Path(go1_pkg.__file__).parent.glob("*.py"):
        for match in ipv4.finditer(path.read_text()):
            assert match.group(0) in NOT_ROBOTS, f"{path.name}: {match.group(0)}"


def test_the_link_binds_the_interface_that_reaches_the_robot(robot: socket.socket) -> None:
    """Without a local address the socket binds the route's source (loopback here), never all
    interfaces (0.0.0.0)."""
    from quadshake_cli.hal.go1.link import route_source

    port = robot.getsockname()[1]
    with UdpLink(RobotAddress(LOOPBACK, port)) as lnk:
        assert lnk.local_address[0] == LOOPBACK
    assert route_source((LOOPBACK, port)) == LOOPBACK
    with pytest.raises(LinkError, match="cannot bind"):
        UdpLink(RobotAddress(LOOPBACK, port), local_host="203.0.113.7")  # not ours: refused

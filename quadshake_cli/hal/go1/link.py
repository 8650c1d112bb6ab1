"""The UDP link to a Go1's low-level controller (or to the loopback emulator).

One socket, bound to a local port, talking to exactly one remote (ip, port) that the caller gives:
there is no default robot address anywhere in this package. Commands go out with ``send``;
``poll`` drains every datagram that arrived, without blocking, and keeps the last good LowState.

The socket is deliberately *not* ``connect()``-ed: a connected UDP socket makes the kernel discard
datagrams from other addresses silently, and we want to count them. The link filters on the source
address itself, so the effect is the same (only the robot's packets are used) and the foreign ones
show up in ``LinkStats.foreign``. Packets with a bad length, head or CRC are dropped and counted too.
"""

from __future__ import annotations

import math
import select
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass

from quadshake_cli.hal.go1.wire import (
    BadCrc,
    BadHead,
    BadLength,
    LowCmd,
    LowState,
    decode_low_state,
    encode_low_cmd,
)

_RECV_BUFFER = 4096  # bytes; larger than any valid datagram, so oversize ones are seen as such


class LinkError(RuntimeError):
    """The link cannot be set up (bad address, port in use, ...)."""


@dataclass(frozen=True)
class RobotAddress:
    """Where the robot listens: host (IPv4 address or name) and UDP port. Always explicit."""

    host: str
    port: int

    def __post_init__(self) -> None:
        if not isinstance(self.host, str) or not self.host.strip():
            raise LinkError("robot address missing: give --robot-ip and --robot-port")
        if self.host.strip() in ("0.0.0.0", "255.255.255.255", "*"):
            raise LinkError(f"{self.host!r} is not a robot address")
        if (
            isinstance(self.port, bool)
            or not isinstance(self.port, int)
            or not 0 < self.port < 65536
        ):
            raise LinkError(f"robot port {self.port!r}: expected an integer 1–65535")

    def resolved(self) -> tuple[str, int]:
        """(numeric IPv4 address, port); raises LinkError when the host cannot be resolved."""
        try:
            infos = socket.getaddrinfo(self.host, self.port, socket.AF_INET, socket.SOCK_DGRAM)
        except OSError as exc:
            raise LinkError(f"cannot resolve robot host {self.host!r}: {exc}") from exc
        return infos[0][4][0], self.port

    def __str__(self) -> str:
        return f"{self.host}:{self.port}"


def route_source(peer: tuple[str, int]) -> str:
    """The local IPv4 address the OS would send from to reach peer (ip, port).

    A UDP socket's connect() sends nothing: the kernel only chooses the route, and getsockname()
    tells its source address (127.0.0.1 for the emulator on loopback; the laptop's address on the
    robot's network for a real Go1). LinkError when no route leads there.
    """
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.connect(peer)
        except OSError as exc:
            raise LinkError(f"no route to the robot at {peer[0]}:{peer[1]}: {exc}") from exc
        return probe.getsockname()[0]


@dataclass
class LinkStats:
    """Counters since the link opened. dropped = bad_length + bad_head + bad_crc + foreign."""

    sent: int = 0
    send_errors: int = 0
    received: int = 0
    accepted: int = 0
    bad_length: int = 0
    bad_head: int = 0
    bad_crc: int = 0
    foreign: int = 0

    @property
    def dropped(self) -> int:
        return self.bad_length + self.bad_head + self.bad_crc + self.foreign


class UdpLink:
    """A non-blocking UDP link to one robot.

    remote: the robot's RobotAddress (required); local_port: UDP port to bind (0 = any free one);
    local_host: the interface address to bind ("": the one the OS routes to the robot, see
    :func:`route_source` — never all interfaces); encrypt_crc: send the transformed CRC;
    clock: s, for ``last_state_s``.
    """

    def __init__(
        self,
        remote: RobotAddress,
        local_port: int = 0,
        local_host: str = "",
        encrypt_crc: bool = False,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if not isinstance(remote, RobotAddress):
            raise LinkError("the robot address must be given explicitly (RobotAddress)")
        self.remote = remote
        self._peer = remote.resolved()
        self.encrypt_crc = encrypt_crc
        self.clock = clock
        self.stats = LinkStats()
        self.last_state: LowState | None = None
        self.last_state_s: float = -math.inf
        if not local_host:
            local_host = route_source(self._peer)
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.setblocking(False)
            sock.bind((local_host, local_port))
        except OSError as exc:
            sock.close()
            raise LinkError(f"cannot bind UDP {local_host or '*'}:{local_port}: {exc}") from exc
        self._sock = sock

    @property
    def local_address(self) -> tuple[str, int]:
        return self._sock.getsockname()

    def fileno(self) -> int:
        return self._sock.fileno()

    def send(self, cmd: LowCmd) -> bool:
        """Encode and send one LowCmd; False (and counted) if the kernel refused it."""
        return self.send_packet(encode_low_cmd(cmd, self.encrypt_crc))

    def send_packet(self, packet: bytes) -> bool:
        """Send already-encoded bytes to the robot."""
        try:
            self._sock.sendto(packet, self._peer)
        except OSError:
            self.stats.send_errors += 1
            return False
        self.stats.sent += 1
        return True

    def _accept(self, data: bytes, source: tuple[str, int]) -> LowState | None:
        stats = self.stats
        stats.received += 1
        if source[0] != self._peer[0] or source[1] != self._peer[1]:
            stats.foreign += 1
            return None
        try:
            # as Unitree's SDK: a state with levelFlag 0xEE carries the transformed CRC
            state = decode_low_state(data, encrypt_crc=data[2:3] == b"\xee")
        except BadLength:
            stats.bad_length += 1
            return None
        except BadHead:
            stats.bad_head += 1
            return None
        except BadCrc:
            stats.bad_crc += 1
            return None
        stats.accepted += 1
        return state

    def poll(self) -> LowState | None:
        """Drain the socket without blocking; the newest good LowState that arrived, or None.

        ``last_state`` keeps the last good one across calls (like the SDK's GetRecv).
        """
        newest: LowState | None = None
        recv = self._sock.recvfrom
        while True:
            try:
                data, source = recv(_RECV_BUFFER)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:  # e.g. ICMP errors reported on some platforms; nothing to read
                break
            state = self._accept(data, source)
            if state is not None:
                newest = state
        if newest is not None:
            self.last_state = newest
            self.last_state_s = self.clock()
        return newest

    def wait(self, timeout_s: float) -> LowState | None:
        """Block up to timeout_s (s) for the next good LowState; None on timeout."""
        deadline = time.monotonic() + max(0.0, timeout_s)
        while True:
            state = self.poll()
            if state is not None:
                return state
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            select.select([self._sock], [], [], remaining)

    def close(self) -> None:
        self._sock.close()

    def __enter__(self) -> UdpLink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

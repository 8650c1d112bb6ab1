"""Unitree Go1 low-level UDP wire format: 614-byte LowCmd, 807-byte LowState, their CRC.

Facts from ``docs/specs/go1-lowlevel-udp.md`` (§2–§5). Everything is little-endian and packed. The
fixed-point command fields are formed in float32 and truncated toward zero, like Unitree's SDK, but
*after clamping* to what the field can represent, so wrap-around is impossible (the SDK wraps:
tau = 128 N·m becomes −128 N·m there). Physical limits are not this module's job; see ``safety.py``.

Units: angles rad, rates rad/s, torques N·m, Kp N·m/rad, Kd N·m·s/rad, temperatures °C, currents mA,
cell voltages mV, ``tick`` ms (robot clock).

The CRC is CRC-32/MPEG-2 (poly 0x04C11DB7, init 0xFFFFFFFF, no reflection, no final XOR) over the
packet read as little-endian 32-bit words fed most-significant bit first. ``crc32_words`` computes it
with ``zlib`` (C speed): bit-reversing every 32-bit word turns the non-reflected CRC into zlib's
reflected one. ``crc32_words_reference`` is a plain table-driven version kept to test it against.
"""

from __future__ import annotations

import struct
import zlib
from array import array
from dataclasses import dataclass, field
from typing import NamedTuple

LOW_CMD_LENGTH = 614  #: bytes of a LowCmd datagram
LOW_STATE_LENGTH = 807  #: bytes of a LowState datagram
HEAD = b"\xfe\xef"
LEVEL_LOWLEVEL = 0xFF
LEVEL_HIGHLEVEL = 0xEE
N_MOTORS = 20  #: motor slots on the wire (12 used: FR, FL, RR, RL × hip, thigh, calf)
N_JOINTS = 12
MODE_SERVO = 0x0A
MODE_DAMPING = 0x00
MODE_OVERHEAT = 0x08  #: reported in MotorState.mode only
POS_STOP_F = 2.146e9  #: "no position target" sentinel for MotorCmd.q (exact in float32)
VEL_STOP_F = 16000.0  #: "no velocity target" sentinel for MotorCmd.dq
BMS_OFF_MAGIC = 0xA5  #: would switch the battery off; never sent by this module
CRC_XOR = 0xEDCAB9DE  #: the optional "encryptCRC" transform: ROR32(crc ^ CRC_XOR, 8)

TAU_SCALE = 256.0  #: LSB per N·m in the i16 tau / tauEst fields
KP_SCALE = 32.0  #: LSB per N·m/rad in the u16 Kp field
KD_SCALE = 16.0  #: LSB per N·m·s/rad in the u16 Kd field
TAU_WIRE_MIN = -32768 / TAU_SCALE  #: −128 N·m
TAU_WIRE_MAX = 32767 / TAU_SCALE  #: 127.996 N·m
KP_WIRE_MAX = 65535 / KP_SCALE  #: 2047.97 N·m/rad
KD_WIRE_MAX = 65535 / KD_SCALE  #: 4095.94 N·m·s/rad

LOW_CMD_CRC_WORDS = LOW_CMD_LENGTH // 4 - 1  #: 152 words = bytes 0..607
LOW_STATE_CRC_WORDS = LOW_STATE_LENGTH // 4 - 1  #: 200 words = bytes 0..799

_HEADER = "2sBB2I2IH"  # head, levelFlag, frameReserve, SN[2], version[2], bandWidth: 22 bytes
_CMD_MOTOR = "BffhHH12x"  # mode, q, dq, tau, Kp, Kd, reserve: 27 bytes
_CMD_TAIL = "B3x40x4x"  # bms.off, bms.reserve, wirelessRemote, reserve: 48 bytes
_LOW_CMD = struct.Struct("<" + _HEADER + _CMD_MOTOR * N_MOTORS + _CMD_TAIL)
_LOW_CMD_FRONT = struct.Struct("<" + _HEADER + _CMD_MOTOR * N_JOINTS)  # header + motors 0..11
_LOW_CMD_SLOTS = struct.Struct("<" + _CMD_MOTOR * (N_MOTORS - N_JOINTS))  # reserved slots 12..19
_SLOTS_OFFSET = _LOW_CMD_FRONT.size  # 346
_IMU = "4f3f3f3fb"  # quaternion wxyz, gyroscope, accelerometer, rpy, temperature: 53 bytes
_STATE_MOTOR = "Bffhhffhb8x"  # mode q dq ddq tauEst q_raw dq_raw ddq_raw temperature reserve: 32 B
_BMS = "BBBBiH2b2b10B"  # version_h, version_l, status, SOC, current, cycle, BQ_NTC, MCU_NTC, cells
_STATE_TAIL = "4h4hI40sI"  # footForce, footForceEst, tick, wirelessRemote, reserve
_LOW_STATE = struct.Struct("<" + _HEADER + _IMU + _STATE_MOTOR * N_MOTORS + _BMS + _STATE_TAIL)
_CRC = struct.Struct("<I")
_HEADER_FIELDS = 8
_IMU_FIELDS = 14
_STATE_MOTOR_FIELDS = 9
_BMS_FIELDS = 20

assert _LOW_CMD.size == LOW_CMD_LENGTH - 4
assert _LOW_STATE.size == LOW_STATE_LENGTH - 4

# Every byte value with its 8 bits in reverse order (a constant table, never mutated).
_REVERSE_BITS = bytes(int(f"{i:08b}"[::-1], 2) for i in range(256))


class WireError(ValueError):
    """A datagram or a value that the Go1 wire format cannot carry."""


class BadLength(WireError):
    """The datagram does not have the expected number of bytes."""


class BadHead(WireError):
    """The datagram does not start with FE EF (or carries an unexpected level flag)."""


class BadCrc(WireError):
    """The stored CRC does not match the packet's contents."""


class BatteryOffRequested(WireError):
    """A LowCmd has ``bms.off`` set: it would switch the robot's battery off."""


class MotorCmd(NamedTuple):
    """One motor's command. ``MotorCmd()`` is what InitCmdData writes (servo, stop sentinels, 0 gains).

    mode: 0x0A servo / 0x00 damping; q rad; dq rad/s; tau N·m feed-forward; kp N·m/rad; kd N·m·s/rad.
    The motor driver applies ``tau + kp·(q − q_meas) + kd·(dq − dq_meas)``.
    """

    mode: int = MODE_SERVO
    q: float = POS_STOP_F
    dq: float = VEL_STOP_F
    tau: float = 0.0
    kp: float = 0.0
    kd: float = 0.0


_DEFAULT_SLOTS = (MotorCmd(),) * (N_MOTORS - N_JOINTS)


def _default_motors() -> list[MotorCmd]:
    return [MotorCmd()] * N_MOTORS


@dataclass(slots=True)
class LowCmd:
    """A whole low-level command. ``LowCmd()`` is byte for byte what Unitree's InitCmdData produces.

    motors: 20 MotorCmd in SDK order (FR_0..2, FL_0..2, RR_0..2, RL_0..2, then 8 reserved slots).
    head, level_flag, frame_reserve, sn, version, band_width: header fields, normally left alone.
    ``bms.off`` is not a field: it is always sent as 0.
    """

    motors: list[MotorCmd] = field(default_factory=_default_motors)
    head: bytes = HEAD
    level_flag: int = LEVEL_LOWLEVEL
    frame_reserve: int = 0
    sn: tuple[int, int] = (0, 0)
    version: tuple[int, int] = (0, 0)
    band_width: int = 0


class MotorState(NamedTuple):
    """One motor's state: mode (0x0A servo, 0x00 damping, 0x08 overheat); q rad; dq rad/s;
    ddq (raw i16, unscaled); tau_est N·m (1/256 resolution); temperature °C; reserved raw fields."""

    mode: int = 0
    q: float = 0.0
    dq: float = 0.0
    ddq: float = 0.0
    tau_est: float = 0.0
    temperature: int = 0
    q_raw: float = 0.0
    dq_raw: float = 0.0
    ddq_raw: float = 0.0


class Imu(NamedTuple):
    """quaternion (w, x, y, z); gyroscope rad/s; accelerometer m/s²; rpy rad; temperature °C."""

    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    gyroscope: tuple[float, float, float] = (0.0, 0.0, 0.0)
    accelerometer: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    temperature: int = 0


class BmsState(NamedTuple):
    """Battery: soc %, current mA (negative = discharging), cycle count, NTC temperatures °C,
    cell_vol mV (10 cells, 32 mV resolution on the wire), status code (1 = discharge, 2 = charge...)."""

    version_h: int = 0
    version_l: int = 0
    status: int = 0
    soc: int = 0
    current: int = 0
    cycle: int = 0
    bq_ntc: tuple[int, int] = (0, 0)
    mcu_ntc: tuple[int, int] = (0, 0)
    cell_vol: tuple[int, ...] = (0,) * 10


def _new_motor_state(*fields: float) -> MotorState:
    return tuple.__new__(MotorState, fields)


def _zero_motor_states() -> tuple[MotorState, ...]:
    return (MotorState(),) * N_MOTORS


@dataclass(slots=True)
class LowState:
    """A whole low-level state. motors: 20 MotorState (SDK order); imu; bms; foot_force (4 raw
    pressure readings FR, FL, RR, RL); tick: robot time stamp, ms; the rest are reserved fields."""

    motors: tuple[MotorState, ...] = field(default_factory=_zero_motor_states)
    imu: Imu = Imu()
    bms: BmsState = BmsState()
    foot_force: tuple[int, int, int, int] = (0, 0, 0, 0)
    tick: int = 0
    foot_force_est: tuple[int, int, int, int] = (0, 0, 0, 0)
    wireless_remote: bytes = bytes(40)
    head: bytes = HEAD
    level_flag: int = LEVEL_LOWLEVEL
    frame_reserve: int = 0
    sn: tuple[int, int] = (0, 0)
    version: tuple[int, int] = (0, 0)
    band_width: int = 0
    reserve: int = 0


# --------------------------------------------------------------------------------------------- CRC


def crc32_words(data: bytes | bytearray | memoryview, n_words: int) -> int:
    """CRC-32/MPEG-2 of the first ``n_words`` little-endian u32 words of ``data``, MSB first.

    Fast path: reversing the bits of every word makes zlib's reflected CRC-32 compute exactly this
    (same polynomial and initial value); zlib's final XOR is undone and the result bit-reversed.
    """
    words = array("I")
    if words.itemsize != 4:  # pragma: no cover - no such platform among ours
        return crc32_words_reference(data, n_words)
    words.frombytes(bytes(data[: 4 * n_words]))
    words.byteswap()
    reflected = zlib.crc32(words.tobytes().translate(_REVERSE_BITS)) ^ 0xFFFFFFFF
    return int.from_bytes(reflected.to_bytes(4, "little").translate(_REVERSE_BITS), "big")


def _make_crc_table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte << 24
        for _ in range(8):
            crc = ((crc << 1) ^ 0x04C11DB7) if crc & 0x80000000 else (crc << 1)
        table.append(crc & 0xFFFFFFFF)
    return tuple(table)


_CRC_TABLE = _make_crc_table()


def crc32_mpeg2_bytes(data: bytes, crc: int = 0xFFFFFFFF) -> int:
    """Textbook byte-wise, table-driven CRC-32/MPEG-2 ("123456789" → 0x0376E6E7)."""
    for b in data:
        crc = ((crc << 8) & 0xFFFFFFFF) ^ _CRC_TABLE[(crc >> 24) ^ b]
    return crc


def crc32_words_reference(data: bytes | bytearray | memoryview, n_words: int) -> int:
    """Slow reference for ``crc32_words``: each LE word's bytes reversed, then byte-wise MPEG-2."""
    raw = bytes(data[: 4 * n_words])
    return crc32_mpeg2_bytes(b"".join(raw[i : i + 4][::-1] for i in range(0, len(raw), 4)))


def encrypt_crc_word(crc: int) -> int:
    """The optional "encryptCRC" transform: rotate_right_32(crc XOR 0xEDCAB9DE, 8)."""
    x = (crc ^ CRC_XOR) & 0xFFFFFFFF
    return ((x >> 8) | (x << 24)) & 0xFFFFFFFF


def decrypt_crc_word(stored: int) -> int:
    """Inverse of ``encrypt_crc_word``: rotate left by 8, then XOR."""
    x = ((stored << 8) | (stored >> 24)) & 0xFFFFFFFF
    return x ^ CRC_XOR


# ------------------------------------------------------------------------------------ fixed point


def to_fixed(value: float, scale: float, low: int, high: int) -> int:
    """The wire integer for ``value``: float32(value)·scale clamped to [low, high], truncated
    toward zero. NaN → 0 (no torque, no gain)."""
    x = array("f", (value,))[0] * scale
    if x != x:
        return 0
    if x <= low:
        return low
    if x >= high:
        return high
    return int(x)


def _fixed_list(values: tuple[float, ...], scale: float, low: int, high: int) -> list[int]:
    # float32 rounding of every value in one C call, then clamp and truncate (int() → toward 0).
    return [
        int(x) if low <= (x := v * scale) <= high else (0 if x != x else low if x < low else high)
        for v in array("f", values)
    ]


def _motor_cmd_values(motors: list[MotorCmd] | tuple[MotorCmd, ...]) -> list:
    """The wire values of some motor commands, flattened in wire order (6 per motor)."""
    try:
        modes, q, dq, tau, kp, kd = zip(*motors, strict=True)
        values: list = [0] * (6 * len(motors))
        values[1::6] = array("f", q)
        values[2::6] = array("f", dq)
    except (TypeError, ValueError) as exc:
        raise WireError(f"LowCmd motors must be MotorCmd with numeric fields: {exc}") from exc
    values[0::6] = modes
    values[3::6] = _fixed_list(tau, TAU_SCALE, -32768, 32767)
    values[4::6] = _fixed_list(kp, KP_SCALE, 0, 65535)
    values[5::6] = _fixed_list(kd, KD_SCALE, 0, 65535)
    return values


_DEFAULT_SLOTS_BYTES = _LOW_CMD_SLOTS.pack(*_motor_cmd_values(_DEFAULT_SLOTS))

# ---------------------------------------------------------------------------------------- LowCmd


def encode_low_cmd(cmd: LowCmd, encrypt_crc: bool = False) -> bytes:
    """The 614-byte datagram for ``cmd``; ``encrypt_crc`` stores the transformed CRC.

    q and dq are sent as float32 (values beyond float32 become ±inf); tau, kp, kd are clamped to
    the wire range and truncated toward zero (NaN → 0). Raises WireError for a wrong motor count or
    a mode, header or level flag that does not fit its field. bms.off is always 0.
    """
    motors = cmd.motors
    if len(motors) != N_MOTORS:
        raise WireError(f"LowCmd needs {N_MOTORS} motors, got {len(motors)}")
    if len(cmd.head) != 2:
        raise WireError(f"head must be 2 bytes, got {cmd.head!r}")
    buf = bytearray(LOW_CMD_LENGTH)
    try:
        _LOW_CMD_FRONT.pack_into(
            buf,
            0,
            cmd.head,
            cmd.level_flag,
            cmd.frame_reserve,
            *cmd.sn,
            *cmd.version,
            cmd.band_width,
            *_motor_cmd_values(motors[:N_JOINTS]),
        )
        slots = motors[N_JOINTS:]
        if (
            tuple(slots) == _DEFAULT_SLOTS
        ):  # the usual case: reserved slots as InitCmdData left them
            buf[_SLOTS_OFFSET : _SLOTS_OFFSET + len(_DEFAULT_SLOTS_BYTES)] = _DEFAULT_SLOTS_BYTES
        else:
            _LOW_CMD_SLOTS.pack_into(buf, _SLOTS_OFFSET, *_motor_cmd_values(slots))
    except struct.error as exc:
        raise WireError(f"LowCmd field out of range: {exc}") from exc
    # the tail (bms.off, bms.reserve, wirelessRemote, reserve) stays all zero
    crc = crc32_words(buf, LOW_CMD_CRC_WORDS)
    _CRC.pack_into(buf, LOW_CMD_LENGTH - 4, encrypt_crc_word(crc) if encrypt_crc else crc)
    return bytes(buf)


def _check_crc(data: bytes, n_words: int, encrypt_crc: bool, what: str) -> None:
    stored = _CRC.unpack_from(data, len(data) - 4)[0]
    crc = crc32_words(data, n_words)
    expected = encrypt_crc_word(crc) if encrypt_crc else crc
    if stored != expected:
        raise BadCrc(f"{what} CRC mismatch: stored 0x{stored:08x}, computed 0x{expected:08x}")


def decode_low_cmd(data: bytes, encrypt_crc: bool = False, strict: bool = True) -> LowCmd:
    """Parse a 614-byte LowCmd. Raises BadLength, BadCrc; with ``strict`` (default) also BadHead
    (head ≠ FE EF or level flag ≠ 0xFF) and BatteryOffRequested (bms.off ≠ 0)."""
    if len(data) != LOW_CMD_LENGTH:
        raise BadLength(f"LowCmd must be {LOW_CMD_LENGTH} bytes, got {len(data)}")
    _check_crc(data, LOW_CMD_CRC_WORDS, encrypt_crc, "LowCmd")
    v = _LOW_CMD.unpack_from(data)
    if strict:
        if v[0] != HEAD or v[1] != LEVEL_LOWLEVEL:
            raise BadHead(f"LowCmd head {v[0].hex()} level 0x{v[1]:02x}, expected feef / 0xff")
        if v[-1] != 0:
            raise BatteryOffRequested(f"LowCmd sets bms.off = 0x{v[-1]:02x}")
    motors = []
    for k in range(_HEADER_FIELDS, _HEADER_FIELDS + 6 * N_MOTORS, 6):
        motors.append(
            MotorCmd(
                v[k],
                v[k + 1],
                v[k + 2],
                v[k + 3] / TAU_SCALE,
                v[k + 4] / KP_SCALE,
                v[k + 5] / KD_SCALE,
            )
        )
    return LowCmd(motors, v[0], v[1], v[2], (v[3], v[4]), (v[5], v[6]), v[7])


# -------------------------------------------------------------------------------------- LowState


def _clamp_ints(values, low: int, high: int) -> list[int]:
    """Each value clamped to [low, high] and truncated toward zero; NaN → 0."""
    return [
        int(x) if low <= x <= high else (0 if x != x else low if x < low else high) for x in values
    ]


def _clamp_int(value: float, low: int, high: int) -> int:
    if value != value:
        return 0
    if value <= low:
        return low
    if value >= high:
        return high
    return int(value)


def encode_low_state(state: LowState) -> bytes:
    """The 807-byte datagram for ``state`` (plain CRC). Integers are clamped to their fields;
    floats go out as float32; tau_est is fixed point 1/256 N·m; cell voltages go in 32 mV steps."""
    if len(state.motors) != N_MOTORS:
        raise WireError(f"LowState needs {N_MOTORS} motors, got {len(state.motors)}")
    imu, bms = state.imu, state.bms
    try:
        mode, q, dq, ddq, tau_est, temp, q_raw, dq_raw, ddq_raw = zip(*state.motors, strict=True)
        imu_f = array("f", (*imu.quaternion, *imu.gyroscope, *imu.accelerometer, *imu.rpy))
        floats = [array("f", x) for x in (q, dq, q_raw, dq_raw)]
    except (TypeError, ValueError) as exc:
        raise WireError(f"LowState fields must be numeric: {exc}") from exc
    if len(imu_f) != 13:
        raise WireError("Imu needs 4 quaternion, 3 gyroscope, 3 accelerometer and 3 rpy values")
    motor_values: list = [0] * (_STATE_MOTOR_FIELDS * N_MOTORS)
    motor_values[0::9] = _clamp_ints(mode, 0, 255)
    motor_values[1::9], motor_values[2::9], motor_values[5::9], motor_values[6::9] = floats
    motor_values[3::9] = _clamp_ints(ddq, -32768, 32767)
    motor_values[4::9] = _fixed_list(tau_est, TAU_SCALE, -32768, 32767)
    motor_values[7::9] = _clamp_ints(ddq_raw, -32768, 32767)
    motor_values[8::9] = _clamp_ints(temp, -128, 127)
    buf = bytearray(LOW_STATE_LENGTH)
    try:
        _LOW_STATE.pack_into(
            buf,
            0,
            state.head,
            state.level_flag,
            state.frame_reserve,
            *state.sn,
            *state.version,
            state.band_width,
            *imu_f,
            _clamp_int(imu.temperature, -128, 127),
            *motor_values,
            bms.version_h,
            bms.version_l,
            bms.status,
            _clamp_int(bms.soc, 0, 255),
            _clamp_int(bms.current, -(2**31), 2**31 - 1),
            bms.cycle,
            *_clamp_ints((*bms.bq_ntc, *bms.mcu_ntc), -128, 127),
            *_clamp_ints([mv / 32 for mv in bms.cell_vol], 0, 255),
            *_clamp_ints((*state.foot_force, *state.foot_force_est), -32768, 32767),
            state.tick & 0xFFFFFFFF,
            bytes(state.wireless_remote),
            state.reserve,
        )
    except struct.error as exc:
        raise WireError(f"LowState field out of range: {exc}") from exc
    if len(state.head) != 2:
        raise WireError(f"head must be 2 bytes, got {state.head!r}")
    _CRC.pack_into(buf, LOW_STATE_LENGTH - 4, crc32_words(buf, LOW_STATE_CRC_WORDS))
    return bytes(buf)


def decode_low_state(data: bytes, encrypt_crc: bool = False) -> LowState:
    """Parse an 807-byte LowState, checking length, head (FE EF) and CRC (plain, or transformed
    with ``encrypt_crc``). Raises BadLength, BadHead or BadCrc (all WireError)."""
    if len(data) != LOW_STATE_LENGTH:
        raise BadLength(f"LowState must be {LOW_STATE_LENGTH} bytes, got {len(data)}")
    if data[:2] != HEAD:
        raise BadHead(f"LowState head {bytes(data[:2]).hex()}, expected feef")
    _check_crc(data, LOW_STATE_CRC_WORDS, encrypt_crc, "LowState")
    v = _LOW_STATE.unpack_from(data)
    k = _HEADER_FIELDS
    imu = Imu(v[k : k + 4], v[k + 4 : k + 7], v[k + 7 : k + 10], v[k + 10 : k + 13], v[k + 13])
    k += _IMU_FIELDS
    end = k + _STATE_MOTOR_FIELDS * N_MOTORS
    motors = tuple(
        map(
            _new_motor_state,
            v[k:end:9],
            v[k + 1 : end : 9],
            v[k + 2 : end : 9],
            map(float, v[k + 3 : end : 9]),
            [x / TAU_SCALE for x in v[k + 4 : end : 9]],
            v[k + 8 : end : 9],
            v[k + 5 : end : 9],
            v[k + 6 : end : 9],
            map(float, v[k + 7 : end : 9]),
        )
    )
    k += _STATE_MOTOR_FIELDS * N_MOTORS
    bms = BmsState(
        v[k],
        v[k + 1],
        v[k + 2],
        v[k + 3],
        v[k + 4],
        v[k + 5],
        v[k + 6 : k + 8],
        v[k + 8 : k + 10],
        tuple(c * 32 for c in v[k + 10 : k + 20]),
    )
    k += _BMS_FIELDS
    return LowState(
        motors,
        imu,
        bms,
        v[k : k + 4],
        v[k + 8],
        v[k + 4 : k + 8],
        v[k + 9],
        v[0],
        v[1],
        v[2],
        (v[3], v[4]),
        (v[5], v[6]),
        v[7],
        v[k + 10],
    )

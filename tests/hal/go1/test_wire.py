"""Go1 wire format: Unitree's captured vectors byte for byte, round trips, quantization, CRC."""

from __future__ import annotations

import math
import struct
from array import array

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from support.go1_vectors import VECTORS

from quadshake_cli.hal.go1 import wire
from quadshake_cli.hal.go1.wire import (
    LOW_CMD_LENGTH,
    LOW_STATE_LENGTH,
    POS_STOP_F,
    VEL_STOP_F,
    BadCrc,
    BadHead,
    BadLength,
    BatteryOffRequested,
    BmsState,
    Imu,
    LowCmd,
    LowState,
    MotorCmd,
    MotorState,
    WireError,
    crc32_mpeg2_bytes,
    crc32_words,
    crc32_words_reference,
    decode_low_cmd,
    decode_low_state,
    decrypt_crc_word,
    encode_low_cmd,
    encode_low_state,
    encrypt_crc_word,
)

NAMES = VECTORS["conventions"]["motor_order"]
CMD_VECTORS = {v["name"]: v for v in VECTORS["lowcmd_vectors"]}
STATE_VECTOR = VECTORS["lowstate_vectors"][0]
SCALES = {"tau": 256.0, "kp": 32.0, "kd": 16.0}


def f32(x: float) -> float:
    return array("f", [x])[0]


def cmd_from_vector(vec: dict) -> LowCmd:
    if vec["init_cmd_data_called"]:
        cmd = LowCmd()
    else:
        cmd = LowCmd(motors=[MotorCmd(0, 0.0, 0.0, 0.0, 0.0, 0.0)] * 20, head=b"\0\0", level_flag=0)
    for name, fields in vec["motor_overrides"].items():
        i = NAMES.index(name)
        cmd.motors[i] = cmd.motors[i]._replace(**{k.lower(): v for k, v in fields.items()})
    return cmd


@pytest.mark.parametrize("name", list(CMD_VECTORS))
def test_lowcmd_vector_is_byte_identical(name: str) -> None:
    vec = CMD_VECTORS[name]
    packet = encode_low_cmd(cmd_from_vector(vec), encrypt_crc=vec["crc_word_transformed"])
    assert len(packet) == LOW_CMD_LENGTH == vec["length_bytes"]
    assert packet.hex() == vec["packet_hex"]
    assert packet[-4:].hex() == vec["crc_stored_bytes_hex"]
    for i, motor in enumerate(("FR_0", "FR_1", "FR_2")):
        start = 22 + 27 * i
        assert packet[start : start + 27].hex() == vec["fr_leg_motor_blocks_hex"][motor]


@pytest.mark.parametrize("name", list(CMD_VECTORS))
def test_lowcmd_vector_decodes_to_its_inputs(name: str) -> None:
    vec = CMD_VECTORS[name]
    packet = bytes.fromhex(vec["packet_hex"])
    strict = vec["init_cmd_data_called"]
    decoded = decode_low_cmd(packet, encrypt_crc=vec["crc_word_transformed"], strict=strict)
    wanted = cmd_from_vector(vec)
    assert decoded.head == wanted.head and decoded.level_flag == wanted.level_flag
    for got, want in zip(decoded.motors, wanted.motors, strict=True):
        assert got.mode == want.mode
        assert got.q == f32(want.q) and got.dq == f32(want.dq)
        for field, scale in SCALES.items():
            exact = getattr(want, field)
            assert getattr(got, field) == math.trunc(f32(exact) * scale) / scale
            assert abs(getattr(got, field) - exact) < 1 / scale
    assert encode_low_cmd(decoded, vec["crc_word_transformed"]) == packet


def test_crc_values_of_the_vectors() -> None:
    for vec in CMD_VECTORS.values():
        packet = bytes.fromhex(vec["packet_hex"])
        assert crc32_words(packet, 152) == int(vec["crc_plain_u32"], 16)
        stored = int.from_bytes(packet[-4:], "little")
        assert stored == int(vec["crc_stored_u32"], 16)
        if vec["crc_word_transformed"]:
            assert decrypt_crc_word(stored) == int(vec["crc_plain_u32"], 16)


def test_default_lowcmd_is_init_cmd_data() -> None:
    init = bytes.fromhex(CMD_VECTORS["init_default"]["packet_hex"])
    assert encode_low_cmd(LowCmd()) == init
    assert decode_low_cmd(init) == LowCmd()
    assert LowCmd().motors[0] == MotorCmd(0x0A, POS_STOP_F, VEL_STOP_F, 0.0, 0.0, 0.0)
    assert init[23:27] == bytes.fromhex(VECTORS["conventions"]["PosStopF_float32_hex_le"])
    assert init[27:31] == bytes.fromhex(VECTORS["conventions"]["VelStopF_float32_hex_le"])


def test_wrong_crc_form_is_rejected() -> None:
    plain = bytes.fromhex(CMD_VECTORS["fr_leg_mixed"]["packet_hex"])
    encrypted = bytes.fromhex(CMD_VECTORS["fr_leg_mixed_encrypted_crc"]["packet_hex"])
    with pytest.raises(BadCrc):
        decode_low_cmd(plain, encrypt_crc=True)
    with pytest.raises(BadCrc):
        decode_low_cmd(encrypted)


def test_lowcmd_decoder_rejections() -> None:
    init = bytearray.fromhex(CMD_VECTORS["init_default"]["packet_hex"])
    with pytest.raises(BadLength):
        decode_low_cmd(bytes(init[:-1]))
    with pytest.raises(BadHead):
        decode_low_cmd(bytes.fromhex(CMD_VECTORS["zeroed_struct"]["packet_hex"]))
    init[562] = wire.BMS_OFF_MAGIC
    struct.pack_into("<I", init, 610, crc32_words(init, 152))
    with pytest.raises(BatteryOffRequested):
        decode_low_cmd(bytes(init))
    assert decode_low_cmd(bytes(init), strict=False) == LowCmd()
    assert issubclass(BatteryOffRequested, WireError) and issubclass(BadCrc, WireError)


def test_bad_command_values_raise_wire_error() -> None:
    with pytest.raises(WireError, match="20 motors"):
        encode_low_cmd(LowCmd(motors=[MotorCmd()] * 12))
    cmd = LowCmd()
    cmd.motors[3] = MotorCmd(mode=256)
    with pytest.raises(WireError):
        encode_low_cmd(cmd)
    cmd.motors[3] = MotorCmd(q="up")  # type: ignore[arg-type]
    with pytest.raises(WireError):
        encode_low_cmd(cmd)


# ---------------------------------------------------------------------------------- quantization


@pytest.mark.parametrize("obs", VECTORS["quantization_observations"], ids=lambda o: str(o))
def test_quantization_observations(obs: dict) -> None:
    field = obs["field"].lower()
    cmd = LowCmd()
    cmd.motors[0] = cmd.motors[0]._replace(**{field: obs["input"]})
    offset = 22 + {"tau": 9, "kp": 11, "kd": 13}[field]
    got = encode_low_cmd(cmd)[offset : offset + 2]
    sdk = bytes.fromhex(obs["wire_bytes_le"])
    scale = SCALES[field]
    low, high = (-32768, 32767) if field == "tau" else (0, 65535)
    exact = math.trunc(f32(obs["input"]) * scale)
    if low <= exact <= high:  # representable: byte-identical with Unitree's SDK
        assert got == sdk
    else:  # the SDK wraps around here; we saturate at the end of the range instead
        saturated = low if exact < low else high
        fmt = "<h" if field == "tau" else "<H"
        assert struct.unpack(fmt, got)[0] == saturated
        assert got != sdk or saturated == -32768  # −128 N·m is both the SDK's wrap and our bound


def test_truncation_toward_zero_and_nan() -> None:
    assert wire.to_fixed(-0.65, 256.0, -32768, 32767) == -166
    assert wire.to_fixed(0.65, 256.0, -32768, 32767) == 166
    assert wire.to_fixed(-0.002, 256.0, -32768, 32767) == 0
    assert wire.to_fixed(5.03, 32.0, 0, 65535) == 160
    assert wire.to_fixed(float("nan"), 32.0, 0, 65535) == 0
    assert wire.to_fixed(float("inf"), 256.0, -32768, 32767) == 32767
    assert wire.to_fixed(-1e9, 256.0, -32768, 32767) == -32768
    assert wire.to_fixed(1e300, 16.0, 0, 65535) == 65535  # beyond float32: inf, then saturated
    # float32 rounding first: 1/256 − 1e−12 rounds up to 1/256 in float32, so 1 LSB, like the SDK
    assert wire.to_fixed(0.00390625 - 1e-12, 256.0, -32768, 32767) == 1


# -------------------------------------------------------------------------------------------- CRC


def test_crc_self_tests() -> None:
    for case in VECTORS["crc_self_test"]:
        if case["bytes_hex_le"] is None:  # 152 zero words
            data = bytes(4 * 152)
        else:
            data = bytes.fromhex(case["bytes_hex_le"])
            words = [int(w, 16) for w in case["words_u32"]]
            assert data == struct.pack(f"<{len(words)}I", *words)
        n = len(data) // 4
        assert crc32_words(data, n) == int(case["crc_u32"], 16)
        assert crc32_words_reference(data, n) == int(case["crc_u32"], 16)
        assert encrypt_crc_word(int(case["crc_u32"], 16)) == int(case["transformed_u32"], 16)


def test_crc_mpeg2_check_value() -> None:
    assert crc32_mpeg2_bytes(b"123456789") == 0x0376E6E7


@given(st.binary(min_size=0, max_size=64).map(lambda b: b[: len(b) // 4 * 4]))
def test_fast_crc_equals_table_driven_reference(data: bytes) -> None:
    n = len(data) // 4
    assert crc32_words(data, n) == crc32_words_reference(data, n)


@given(st.integers(0, 2**32 - 1))
def test_crc_transform_inverts(word: int) -> None:
    assert decrypt_crc_word(encrypt_crc_word(word)) == word


# ---------------------------------------------------------------------------------------- LowState


def test_lowstate_vector_decodes_like_the_sdk() -> None:
    packet = bytes.fromhex(STATE_VECTOR["packet_hex"])
    state = decode_low_state(packet)
    sdk = STATE_VECTOR["decoded_by_sdk"]
    used = state.motors[:12]
    assert [m.q for m in used] == [f32(x) for x in sdk["motor_q"]]
    assert [m.dq for m in used] == [f32(x) for x in sdk["motor_dq"]]
    assert [m.tau_est for m in used] == sdk["motor_tauEst"]
    assert [m.temperature for m in used] == sdk["motor_temp"]
    assert [m.mode for m in used] == [0x0A] * 12
    assert list(state.foot_force) == sdk["footForce"]
    assert state.tick == sdk["tick"]
    assert list(state.imu.accelerometer) == [f32(x) for x in sdk["imu_acc"]]
    assert state.imu.quaternion == (1.0, 0.0, 0.0, 0.0)
    assert state.bms.soc == sdk["bms_SOC"]
    assert state.bms.current == sdk["bms_current"]
    assert list(state.bms.cell_vol) == sdk["bms_cell_vol"]
    assert int.from_bytes(packet[-4:], "little") == int(STATE_VECTOR["crc_stored_u32"], 16)
    assert encode_low_state(state) == packet


def test_lowstate_acceptance_like_the_sdk() -> None:
    packet = bytes.fromhex(STATE_VECTOR["packet_hex"])
    assert len(packet) == LOW_STATE_LENGTH

    def flipped(i: int) -> bytes:
        b = bytearray(packet)
        b[i] ^= 0xFF
        return bytes(b)

    with pytest.raises(BadCrc):
        decode_low_state(flipped(799))
    for i in (800, 801, 802):  # not covered by the CRC (200 words = bytes 0..799)
        assert decode_low_state(flipped(i)).tick == 1000
    with pytest.raises(BadHead):
        decode_low_state(flipped(0))
    with pytest.raises(BadCrc):
        decode_low_state(packet, encrypt_crc=True)
    with pytest.raises(BadLength):
        decode_low_state(packet[:-1])
    with pytest.raises(BadLength):
        decode_low_state(packet + b"\0")


# ------------------------------------------------------------------------------- hypothesis round trips

float32s = st.floats(width=32, allow_nan=False)
angles = st.floats(-1e3, 1e3, width=32)


def fixed(scale: float, low: int, high: int):
    return st.integers(low, high).map(lambda i: i / scale)


motor_cmds = st.builds(
    MotorCmd,
    mode=st.integers(0, 255),
    q=float32s,
    dq=float32s,
    tau=fixed(256.0, -32768, 32767),
    kp=fixed(32.0, 0, 65535),
    kd=fixed(16.0, 0, 65535),
)
low_cmds = st.builds(
    LowCmd,
    motors=st.lists(motor_cmds, min_size=20, max_size=20),
    level_flag=st.sampled_from([0xFF]),
)


@settings(max_examples=60, deadline=None)
@given(low_cmds, st.booleans())
def test_lowcmd_round_trip_is_exact(cmd: LowCmd, encrypt: bool) -> None:
    packet = encode_low_cmd(cmd, encrypt_crc=encrypt)
    assert len(packet) == LOW_CMD_LENGTH
    assert packet[562] == 0  # bms.off
    assert decode_low_cmd(packet, encrypt_crc=encrypt) == cmd


any_float = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(any_float, any_float, any_float), min_size=20, max_size=20))
def test_any_float_gain_or_torque_cannot_wrap(values: list[tuple[float, float, float]]) -> None:
    cmd = LowCmd(motors=[MotorCmd(0x0A, 0.0, 0.0, t, p, d) for t, p, d in values])
    decoded = decode_low_cmd(encode_low_cmd(cmd))
    for (tau, kp, kd), m in zip(values, decoded.motors, strict=True):
        for asked, got, low, high in (
            (tau, m.tau, -128.0, 32767 / 256),
            (kp, m.kp, 0.0, 65535 / 32),
            (kd, m.kd, 0.0, 65535 / 16),
        ):
            assert low <= got <= high
            if math.isnan(asked):
                assert got == 0.0
            elif low <= f32(asked) <= high:  # in range: truncated toward zero, within 1 LSB
                assert abs(got) <= abs(f32(asked)) and abs(got - f32(asked)) < 1 / 16
                assert math.copysign(1, got) == math.copysign(1, asked) or got == 0.0
            else:  # out of range: the nearer end, never the other sign
                assert got == (low if asked < low else high)


int8 = st.integers(-128, 127)
motor_states = st.builds(
    MotorState,
    mode=st.integers(0, 255),
    q=float32s,
    dq=float32s,
    ddq=st.integers(-32768, 32767).map(float),
    tau_est=fixed(256.0, -32768, 32767),
    temperature=int8,
    q_raw=float32s,
    dq_raw=float32s,
    ddq_raw=st.integers(-32768, 32767).map(float),
)
tuple3 = st.tuples(float32s, float32s, float32s)
imus = st.builds(
    Imu,
    quaternion=st.tuples(float32s, float32s, float32s, float32s),
    gyroscope=tuple3,
    accelerometer=tuple3,
    rpy=tuple3,
    temperature=int8,
)
bmss = st.builds(
    BmsState,
    version_h=st.integers(0, 255),
    version_l=st.integers(0, 255),
    status=st.integers(0, 8),
    soc=st.integers(0, 100),
    current=st.integers(-(2**31), 2**31 - 1),
    cycle=st.integers(0, 65535),
    bq_ntc=st.tuples(int8, int8),
    mcu_ntc=st.tuples(int8, int8),
    cell_vol=st.lists(st.integers(0, 255).map(lambda c: 32 * c), min_size=10, max_size=10).map(
        tuple
    ),
)
int16x4 = st.tuples(*[st.integers(-32768, 32767)] * 4)
low_states = st.builds(
    LowState,
    motors=st.lists(motor_states, min_size=20, max_size=20).map(tuple),
    imu=imus,
    bms=bmss,
    foot_force=int16x4,
    tick=st.integers(0, 2**32 - 1),
    foot_force_est=int16x4,
    wireless_remote=st.binary(min_size=40, max_size=40),
    frame_reserve=st.integers(0, 255),
    sn=st.tuples(st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1)),
    version=st.tuples(st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1)),
    band_width=st.integers(0, 65535),
    reserve=st.integers(0, 2**32 - 1),
)


@settings(max_examples=50, deadline=None)
@given(low_states)
def test_lowstate_round_trip_is_exact(state: LowState) -> None:
    packet = encode_low_state(state)
    assert len(packet) == LOW_STATE_LENGTH
    assert decode_low_state(packet) == state


@settings(max_examples=100, deadline=None)
@given(st.binary(min_size=LOW_STATE_LENGTH, max_size=LOW_STATE_LENGTH))
def test_any_valid_state_packet_round_trips_byte_for_byte(raw: bytes) -> None:
    b = bytearray(raw)
    b[0:2] = wire.HEAD
    b[800:803] = bytes(3)  # not covered by the CRC and not a field
    for i in range(20):  # the motors' reserve words are not modelled (always sent as 0)
        b[75 + 32 * i + 24 : 75 + 32 * i + 32] = bytes(8)
    struct.pack_into("<I", b, 803, crc32_words(b, 200))
    float_offsets = list(range(22, 74, 4)) + [
        75 + 32 * i + rel for i in range(20) for rel in (1, 5, 13, 17)
    ]
    # a NaN's payload is not guaranteed to survive float32 → float64 → float32
    assume(not any(math.isnan(struct.unpack_from("<f", b, o)[0]) for o in float_offsets))
    assert encode_low_state(decode_low_state(bytes(b))) == bytes(b)

# Unitree Go1 settings used by both backends, read once by quadshake_cli/robot_model.py (every key
# of kinematics:, limits: and poses: is required: there are no defaults in the code). Numbers from
# docs/specs/go1-model.md, which quotes unitreerobotics/unitree_ros (BSD-3-Clause) and
# unitree_legged_sdk go1_const.h (BSD-3-Clause).
name: go1
urdf: go1.urdf

kinematics:
  hip_offset_m: 0.08          # m, hip → thigh lateral offset l1
  thigh_m: 0.213              # m, l2
  calf_m: 0.213               # m, l3
  hip_origin_m: [0.1881, 0.04675, 0.0]   # m, |x|, |y|, z of the hip-roll joints in the trunk frame
  foot_radius_m: 0.02         # m, the foot sphere (go1.urdf's *_foot collision)

limits:
  # SDK Safety limits (rad), per joint (hip, thigh, calf); right-leg hips mirror, same values.
  joint_min_rad: [-1.047, -0.663, -2.721]
  joint_max_rad: [1.047, 2.966, -0.837]
  torque_nm: [23.7, 23.7, 35.55]         # N·m
  speed_radps: [30.1, 30.1, 20.06]       # rad/s
  kp_max: 200.0               # N·m/rad, largest joint Kp we ever send
  kd_max: 10.0                # N·m·s/rad, largest joint Kd we ever send
  # No torque step when a joint leaves damping: its first command may ask for at most this
  # torque (motor law on the measured state), rising linearly to torque_nm over soft_start_s.
  first_torque_nm: 2.0        # N·m
  soft_start_s: 0.5           # s

network:
  # There is deliberately NO default robot address: give --robot-ip/--robot-port or a bench config.
  robot_ip: null
  robot_port: null
  local_port: 0               # 0 = any free port
  rate_hz: 1000               # Hz, 500 also allowed
  watchdog_s: 0.02            # s without a valid LowState before the legs damp
  encrypt_crc: false          # plain CRC as Unitree's SDK sends by default
  tilt_limit_deg: 15.0        # deg, roll/pitch away from the sitting attitude before damping
  # PowerProtect (as Unitree's SDK): damp when Σ|tauEst·dq| over the 12 motors exceeds
  # power_factor × 100 W for 6 consecutive states. Measured on the emulator with a virtual hand
  # (`python bench/bench_go1.py --power`, robots/go1.yaml poses): lying → stand → sit → paw
  # peaks at 40 W (35 W sustained over 6 states), a 5 cm / 2 Hz / k 115 handshake 24 W, the
  # hardest one (10 cm / 3.5 Hz / k 200, the hand shaking 8 cm at 3 Hz) 48 W, passive 21 W.
  # Factor 2 = 200 W is 4× the largest of those: margin for what the emulator leaves out (rotor
  # inertia, friction, tauEst noise, a person shaking harder than the model); factor 1, as in
  # Unitree's examples, would leave only 2×. null disables the guard.
  power_factor: 2.0           # × 100 W
  # PositionProtect: damp when a measured joint comes within this of its SDK limit. Armed only
  # once the robot stands (a Go1 lying down has its calves at the mechanical stop, −2.818 rad,
  # past the SDK's −2.721); joint targets are clamped to the limits from the first command.
  position_margin_rad: 0.087  # rad (5°, the SDK's default); null disables the guard
  overheat_c: 90              # °C, a motor this hot (or reporting mode 0x08) damps the legs
  battery_min_pct: 15         # %, a lower battery charge during the session damps the legs
  # The operator's e-stop on the remote, in low-level mode: these buttons held together damp the
  # legs (Unitree's own damping combination; bits of LowState.wirelessRemote bytes 2–3).
  estop_buttons: [L2, B]

bench_bounds:
  # What a bench config (QUADSHAKE_GO1_CONFIG / --bench-config) may set in network:, [min, max].
  # Its limits: may only tighten the ones above (they are the robot's physical limits).
  watchdog_s: [0.002, 1.0]            # s; 1 s is for a loaded laptop against the emulator
  tilt_limit_deg: [1.0, 30.0]         # deg
  power_factor: [1.0, 10.0]           # × 100 W (null disables the guard)
  position_margin_rad: [0.0, 0.35]    # rad (null disables the guard)
  overheat_c: [40, 90]                # °C
  battery_min_pct: [5, 80]            # %
  rate_hz: [500, 1000]                # Hz, exactly one of the two
  first_torque_nm: [0.0, 5.0]         # N·m
  soft_start_s: [0.0, 2.0]            # s

poses:
  # The sitting pose is designed by inverse kinematics on a chosen base pose (handshake/poses.py), after the
  # pose that a probe of PyBullet's A1 found stable (docs/specs/pybullet-notes.md, "sit30"): the rump rests
  # on both rear thighs, the front-left foot is down near the midline, the FR paw is raised.
  stand:
    q_rad: [0.0, 0.8, -1.6]         # rad, (hip, thigh, calf) of every leg
    trunk_height_m: 0.33            # m, trunk origin above the ground when spawned
    settle_s: 0.5                   # s, standing still before sitting
  sit:
    pitch_deg: 30.0                 # deg, nose-up body pitch the pose is designed for (it settles lower)
    trunk_height_m: 0.24            # m, trunk origin above the ground in the design
    rear_feet_xy_m: [-0.10, 0.13]   # m, rear feet on the ground: x, |y| from the trunk origin
    front_left_foot_xy_m: [0.20, -0.02] # m, front-left foot on the ground: x, y from the trunk origin;
                                    # forward and under the body, so a pull on the paw does not lift the RL knee
    duration_s: 2.0                 # s, smooth-step from standing to sitting
  paw:
    foot_trunk_m: [0.36, -0.16, -0.15]  # m, FR foot in the trunk frame (18.8 cm from the hip-roll axis)
    duration_s: 1.0                 # s, smooth-step of the FR joints to the paw pose
    hold_s: 1.5                     # s, under the Cartesian PD before the robot is ready
  gains:
    kp_nm_per_rad: 100.0            # N·m/rad, joint PD of the supporting legs (and the FR leg while posing)
    kd_nms_per_rad: 2.0             # N·m·s/rad
  min_support_margin_m: 0.04        # m, COM projection inside the contact polygon, checked after sitting

safe_ranges:
  # What a protocol may ask of the shaking leg (study/protocol.py refuses anything outside, exit 3;
  # handshake/controller.py also clamps Kp to the stiffness bound as a second line). At 500 N/m a
  # 10 cm tracking error asks 50 N of the foot: at most 50 N × 0.426 m (thigh + calf) ≈ 21 N·m at a
  # joint, within the 23.7 N·m hip/thigh limit, so the PD tracks instead of saturating (k = 900 000
  # N/m saturates every FR joint). The paper's study uses 30–200 N/m.
  cartesian_stiffness_n_per_m: {min: 1.0, max: 500.0}  # N/m, k of Kp = k·I₃
  damping_ratio_s: {min: 0.0, max: 0.1}                # s, kd_ratio of Kd = kd_ratio·Kp (paper: 0.02)
  control_rate_hz: [500, 1000]                         # Hz, the Go1 low-level rates; nothing else

# Unitree Go1 settings used by both backends. Numbers from ../shared/specs/go1-model.md, which quotes
# unitreerobotics/unitree_ros (BSD-3-Clause) and unitree_legged_sdk go1_const.h (BSD-3-Clause).
name: go1
urdf: go1.urdf

kinematics:
  hip_offset_m: 0.08          # m, hip → thigh lateral offset l1
  thigh_m: 0.213              # m, l2
  calf_m: 0.213               # m, l3
  hip_origin_m: [0.1881, 0.04675, 0.0]   # m, |x|, |y|, z of the hip-roll joints in the trunk frame

limits:
  # SDK Safety limits (rad), per joint (hip, thigh, calf); right-leg hips mirror, same values.
  joint_min_rad: [-1.047, -0.663, -2.721]
  joint_max_rad: [1.047, 2.966, -0.837]
  torque_nm: [23.7, 23.7, 35.55]         # N·m
  speed_radps: [30.1, 30.1, 20.06]       # rad/s
  kp_max: 200.0               # N·m/rad, largest joint Kp we ever send
  kd_max: 10.0                # N·m·s/rad, largest joint Kd we ever send

network:
  # There is deliberately NO default robot address: give --robot-ip/--robot-port or a bench config.
  robot_ip: null
  robot_port: null
  local_port: 0               # 0 = any free port
  rate_hz: 1000               # Hz, 500 also allowed
  watchdog_s: 0.02            # s without a valid LowState before the legs damp
  encrypt_crc: false          # plain CRC as Unitree's SDK sends by default
  tilt_limit_deg: 15.0        # deg, roll/pitch away from the sitting attitude before damping

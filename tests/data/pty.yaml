# For the pseudo-terminal tests: long shakes (keys are typed while the robot moves), few trials.
base: chappuis2024
name: pty-test
handshake:
  duration_s: 8.0          # s, long enough to type a key during the shake on a loaded machine
  return_s: 0.2            # s
  grasp_timeout_s: 20.0    # s
training:
  pairs: 2                 # count
validation:
  pairs: 1                 # count
grasp:
  settle_s: 0.1            # s
  nominal_window_s: 0.2    # s

# A short protocol for tests that run the robot in (simulated or real) time: fewer pairs, shorter
# handshakes. Everything else is the paper's.
base: chappuis2024
name: short-test
handshake:
  duration_s: 1.0          # s
  return_s: 0.3            # s
  grasp_timeout_s: 20.0    # s
training:
  pairs: 3                 # count
validation:
  pairs: 2                 # count
grasp:
  settle_s: 0.2            # s
  nominal_window_s: 0.3    # s

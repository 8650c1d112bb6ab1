# The smallest meaningful study for in-silico tests: 2 training pairs, 1 validation pair, 0.5 s shakes.
base: chappuis2024
name: tiny-test
handshake:
  duration_s: 0.6          # s
  return_s: 0.2            # s
  grasp_timeout_s: 20.0    # s
training:
  pairs: 2                 # count
validation:
  pairs: 1                 # count
grasp:
  settle_s: 0.1            # s
  nominal_window_s: 0.2    # s
